//! azbias-core: the `no_std` estimation core of azbias, with no allocator unless its `alloc` feature is on.
//!
//! Several radars observe the same aircraft. Each measures slant range and azimuth with systematic errors of its
//! own (azimuth bias and eccentricity, range bias and gain, time-stamp bias). This crate reconstructs every
//! aircraft's track as a time-stamped 3-D polyline and identifies every radar's errors by minimising the misfit
//! between the tracks and the plots.
//!
//! The data path: [`asterix`] and [`framing`] (the crate `azbias-asterix`, re-exported) turn bytes into plots; [`geo`] places radars on the WGS-84 ellipsoid;
//! [`problem`] gathers radars, tracks and plots into the caller's [`storage`]; [`solve`] minimises the cost and reports the
//! biases with their uncertainty. The crate has no I/O and no clock: time and data come in as arguments.
#![no_std]

#[cfg(feature = "alloc")]
extern crate alloc;

pub mod asterix;
pub use azbias_asterix::framing;
pub mod geo;
#[cfg(feature = "sim")]
pub mod paper;
pub mod plot;
pub mod problem;
pub mod radar;
pub mod residual;
#[cfg(feature = "sim")]
pub mod scenario;
#[cfg(feature = "sim")]
pub mod sim;
pub mod solve;
pub mod storage;

mod math;
