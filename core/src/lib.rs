//! azbias-core: the `no_std`, allocation-free estimation core of azbias.
//!
//! Several radars observe the same aircraft. Each measures slant range (trusted) and azimuth (with an unknown
//! constant bias per radar). This crate reconstructs every aircraft's track as a time-stamped 3-D polyline and
//! identifies every radar's azimuth bias by minimising the misfit between the tracks and the plots.
//!
//! The data path: [`asterix`] and [`framing`] (the crate `azbias-asterix`, re-exported) turn bytes into plots; [`geo`] places radars on the WGS-84 ellipsoid;
//! [`problem`] gathers radars, tracks and plots into bounded storage; [`solve`] minimises the cost and reports the
//! biases with their uncertainty. The crate has no I/O and no clock: time and data come in as arguments.
#![no_std]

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

mod math;
