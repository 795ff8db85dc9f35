//! Where a problem and its solvers keep what grows with the window: per-track, per-vertex and per-plot values.
//!
//! Every type that holds such values takes its buffers from a [`Storage`] chosen by the caller. [`Fixed`] gives
//! heapless vectors of capacities fixed at compile time, for a processor without an allocator (the Cortex-M
//! proof's paper-size problem, of a size known when it is built). With the `alloc` feature, `Growable` gives
//! `alloc` vectors that grow with the window, for a host (the daemon): memory in proportion to the window's plots
//! and vertices, and no limit on tracks, vertices or plots but the caller's own and the index widths of
//! [`crate::problem::MAX_VERTICES`] and its neighbours. Without the feature the crate links no allocator.

use core::fmt::Debug;
use core::ops::{Deref, DerefMut};

pub use heapless::CapacityError;

/// A vector of `X` with a length and, perhaps, a capacity it cannot grow past.
pub trait Buffer<X>: Deref<Target = [X]> + DerefMut + Clone + Debug + Default {
    /// The most values it can ever hold.
    fn max_len(&self) -> usize;
    /// Appends `value`, or gives it back when the buffer is at [`Buffer::max_len`].
    fn push(&mut self, value: X) -> Result<(), X>;
    /// Grows to `len` values by appending copies of `value`, or shrinks to `len`.
    fn resize(&mut self, len: usize, value: X) -> Result<(), CapacityError>;
    /// Shortens to `len` values (nothing when it holds fewer).
    fn truncate(&mut self, len: usize);

    fn clear(&mut self) {
        self.truncate(0);
    }
}

/// The buffers of a problem and its solvers: one kind per thing counted (tracks, track vertices, plots), so that
/// [`Fixed`] can give each its own capacity.
///
/// A storage is a marker type, never a value; its bounds only let the types it parametrises derive `Clone` and
/// `Debug`.
///
/// The buffers can be shared between threads (`Send + Sync`), so that a caller with the cores can run a solve's
/// independent halves at once ([`crate::solve::Fork`]).
pub trait Storage: Clone + Debug {
    type Tracks<X: Clone + Debug + Send + Sync>: Buffer<X> + Send + Sync;
    type Vertices<X: Clone + Debug + Send + Sync>: Buffer<X> + Send + Sync;
    type Plots<X: Clone + Debug + Send + Sync>: Buffer<X> + Send + Sync;
}

/// Heapless vectors of at most `TRACKS` tracks, `VERTICES` vertices (over all tracks) and `PLOTS` plots: the
/// whole workspace has a size known at compile time.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Fixed<const TRACKS: usize, const VERTICES: usize, const PLOTS: usize>;

impl<const TRACKS: usize, const VERTICES: usize, const PLOTS: usize> Storage for Fixed<TRACKS, VERTICES, PLOTS> {
    type Tracks<X: Clone + Debug + Send + Sync> = heapless::Vec<X, TRACKS>;
    type Vertices<X: Clone + Debug + Send + Sync> = heapless::Vec<X, VERTICES>;
    type Plots<X: Clone + Debug + Send + Sync> = heapless::Vec<X, PLOTS>;
}

impl<X: Clone + Debug, const N: usize> Buffer<X> for heapless::Vec<X, N> {
    fn max_len(&self) -> usize {
        N
    }

    fn push(&mut self, value: X) -> Result<(), X> {
        heapless::Vec::push(self, value)
    }

    fn resize(&mut self, len: usize, value: X) -> Result<(), CapacityError> {
        heapless::Vec::resize(self, len, value)
    }

    fn truncate(&mut self, len: usize) {
        heapless::Vec::truncate(self, len);
    }
}

/// `alloc` vectors, as long as the window needs.
#[cfg(feature = "alloc")]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Growable;

#[cfg(feature = "alloc")]
impl Storage for Growable {
    type Tracks<X: Clone + Debug + Send + Sync> = alloc::vec::Vec<X>;
    type Vertices<X: Clone + Debug + Send + Sync> = alloc::vec::Vec<X>;
    type Plots<X: Clone + Debug + Send + Sync> = alloc::vec::Vec<X>;
}

#[cfg(feature = "alloc")]
impl<X: Clone + Debug> Buffer<X> for alloc::vec::Vec<X> {
    fn max_len(&self) -> usize {
        usize::MAX
    }

    fn push(&mut self, value: X) -> Result<(), X> {
        alloc::vec::Vec::push(self, value);
        Ok(())
    }

    fn resize(&mut self, len: usize, value: X) -> Result<(), CapacityError> {
        alloc::vec::Vec::resize(self, len, value);
        Ok(())
    }

    fn truncate(&mut self, len: usize) {
        alloc::vec::Vec::truncate(self, len);
    }
}
