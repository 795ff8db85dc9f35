//! Radars: where they stand, how well they measure, and the systematic errors the estimator identifies.

use crate::geo::Geodetic;

/// Range noise assumed when a site's configuration gives none (1-sigma, m).
pub const DEFAULT_RANGE_SIGMA_M: f64 = 50.0;
/// Azimuth noise assumed when a site's configuration gives none (1-sigma, deg).
pub const DEFAULT_AZIMUTH_SIGMA_DEG: f64 = 0.08;

/// One radar: its antenna position and its measurement noise.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Radar {
    /// Antenna position; height above the WGS-84 ellipsoid.
    pub site: Geodetic,
    pub range_sigma_m: f64,
    pub azimuth_sigma_rad: f64,
}

impl Radar {
    pub fn new(site: Geodetic) -> Self {
        Radar {
            site,
            range_sigma_m: DEFAULT_RANGE_SIGMA_M,
            azimuth_sigma_rad: DEFAULT_AZIMUTH_SIGMA_DEG.to_radians(),
        }
    }
}

/// A radar's systematic errors, as the estimator models them.
///
/// Today one term, the constant azimuth bias. The solvers treat a radar's errors as its block of global unknowns
/// (the dense block of the normal matrix that the track vertices are eliminated into), so a range bias or gain, a
/// time-stamp bias or a direction-dependent azimuth term joins as another field here, another column of that block
/// and another derivative in [`crate::residual`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct RadarErrors {
    /// `measured azimuth - true azimuth` (rad).
    pub azimuth_bias_rad: f64,
}
