//! Running a solve's two independent halves at once, where the caller has the cores.
//!
//! Levenberg–Marquardt's passes over the plots and its elimination of the tracks split the tracks in two spans
//! of whole tracks, about half the plots each: a track's plots touch only its own vertices and offset, and what
//! each span adds to the small radar-term system is kept apart and the two summed in a fixed order. A [`Fork`]
//! decides whether the spans run one after the other or on two threads; the arithmetic is the same either way,
//! so a solve gives the same bits on a one-core radar-site processor as on a host's two cores. A problem of few
//! tracks divides unevenly (the paper-size problem's three: a third and two thirds of the plots).

use core::fmt::Debug;
use core::ops::Range;

use crate::problem::Problem;
use crate::storage::Storage;

/// Runs two pieces of work that touch disjoint data; both have returned when [`Fork::join`] does.
pub trait Fork: Debug + Sync {
    fn join(&self, first: &mut (dyn FnMut() + Send), second: &mut (dyn FnMut() + Send));

    /// Runs `solve`, a whole solve whose work it will join, where joining costs least.
    fn run(&self, solve: &mut (dyn FnMut() + Send)) {
        solve();
    }
}

/// One after the other on the calling thread: a single core, or a caller keeping its other cores.
#[derive(Clone, Copy, Debug, Default)]
pub struct InTurn;

impl Fork for InTurn {
    fn join(&self, first: &mut (dyn FnMut() + Send), second: &mut (dyn FnMut() + Send)) {
        first();
        second();
    }
}

/// On rayon's thread pool: the two halves at once when a second core is free.
#[cfg(feature = "rayon")]
#[derive(Clone, Copy, Debug, Default)]
pub struct Rayon;

#[cfg(feature = "rayon")]
impl Fork for Rayon {
    fn join(&self, first: &mut (dyn FnMut() + Send), second: &mut (dyn FnMut() + Send)) {
        rayon_core::join(first, second);
    }

    /// On a worker thread of the pool: a join from outside the pool hands both halves to the workers and waits,
    /// a few microseconds each time; from a worker, the first half stays where it is.
    fn run(&self, solve: &mut (dyn FnMut() + Send)) {
        rayon_core::scope(|_| solve());
    }
}

/// A run of whole tracks: their indices, and where their vertices and plots are in the problem's storage.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Span {
    pub tracks: Range<usize>,
    pub vertices: Range<usize>,
    pub plots: Range<usize>,
}

/// `fork`, or [`InTurn`] where one of `spans` is empty: a second thread would be woken for nothing.
pub(crate) fn fork_for<'a>(fork: &'a dyn Fork, spans: [&Span; 2]) -> &'a dyn Fork {
    if spans.iter().any(|span| span.tracks.is_empty()) {
        &InTurn
    } else {
        fork
    }
}

/// A problem's tracks in two spans holding about half its plots each (one of them empty for a single track).
pub(crate) fn halves<const R: usize, S: Storage>(problem: &Problem<R, S>) -> [Span; 2] {
    let tracks = problem.tracks();
    let half = problem.plots().len() / 2;
    // Before or after the track holding the middle plot, whichever divides the plots more evenly.
    let split = tracks
        .iter()
        .position(|track| track.first_plot + track.plot_count > half)
        .map_or(tracks.len(), |t| {
            let track = &tracks[t];
            if half - track.first_plot < track.first_plot + track.plot_count - half {
                t
            } else {
                t + 1
            }
        });
    let (vertex, plot) = tracks
        .get(split)
        .map_or((problem.vertex_count(), problem.plots().len()), |track| {
            (track.first_vertex, track.first_plot)
        });
    [
        Span {
            tracks: 0..split,
            vertices: 0..vertex,
            plots: 0..plot,
        },
        Span {
            tracks: split..tracks.len(),
            vertices: vertex..problem.vertex_count(),
            plots: plot..problem.plots().len(),
        },
    ]
}

#[cfg(all(test, feature = "sim"))]
mod tests {
    use super::*;
    use crate::problem::ProblemConfig;
    use crate::scenario::build_problem;
    use crate::sim::{Scenario, TestOptions};
    use crate::storage::Fixed;
    use rand_core::SeedableRng;
    use rand_xoshiro::Xoshiro256PlusPlus;

    #[test]
    fn the_halves_cover_the_tracks_and_divide_the_plots_most_evenly() {
        for aircraft in 1..=7 {
            let scenario = Scenario::<4, 16, 8>::mixed(&TestOptions::default(), aircraft).expect("fits");
            let seed = Xoshiro256PlusPlus::seed_from_u64(aircraft as u64);
            let problem: Problem<4, Fixed<16, 2048, 8192>> =
                build_problem(&scenario, &seed, ProblemConfig::default()).expect("fits");
            let tracks = problem.tracks();
            let [first, second] = halves(&problem);
            assert_eq!((first.tracks.start, first.tracks.end), (0, second.tracks.start));
            assert_eq!(second.tracks.end, tracks.len());
            assert_eq!((first.vertices.start, first.vertices.end), (0, second.vertices.start));
            assert_eq!(second.vertices.end, problem.vertex_count());
            assert_eq!((first.plots.start, first.plots.end), (0, second.plots.start));
            assert_eq!(second.plots.end, problem.plots().len());
            let in_first: usize = tracks[first.tracks.clone()].iter().map(|t| t.plot_count).sum();
            let in_first_vertices: usize = tracks[first.tracks.clone()].iter().map(|t| t.vertex_count).sum();
            assert_eq!((in_first, in_first_vertices), (first.plots.len(), first.vertices.len()));
            // No other division at a track boundary is more even.
            let imbalance = |plots: usize| plots.abs_diff(problem.plots().len() - plots);
            let best = (0..=tracks.len())
                .map(|split| imbalance(tracks[..split].iter().map(|t| t.plot_count).sum()))
                .min();
            assert_eq!(Some(imbalance(first.plots.len())), best, "{aircraft} aircraft");
        }
    }
}
