//! Radars: where they stand, how well they measure, and the systematic errors the estimator identifies.
//!
//! The error model, with `error = measured - true` throughout (theta the true azimuth, rho the true slant range,
//! t the true detection instant):
//!
//! - measured azimuth = theta + azimuth bias + a sin(theta) + b cos(theta) (a, b: the once-per-revolution
//!   eccentricity of the azimuth encoder or a tilted antenna),
//! - measured range = (1 + gain) rho + range bias,
//! - time stamp of the plot = t + time bias.

use crate::geo::Geodetic;
use crate::math::{cos, sin};

/// Range noise assumed when a site's configuration gives none (1-sigma, m).
pub const DEFAULT_RANGE_SIGMA_M: f64 = 50.0;
/// Azimuth noise assumed when a site's configuration gives none (1-sigma, deg).
pub const DEFAULT_AZIMUTH_SIGMA_DEG: f64 = 0.08;

/// Number of error unknowns per radar (eccentricity counts two: its sine and cosine parts).
pub const TERMS: usize = 6;

/// One unknown of a radar's error model.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Term {
    /// Constant azimuth bias (rad).
    AzimuthBias,
    /// Eccentricity, the `sin(theta)` coefficient (rad).
    EccentricitySin,
    /// Eccentricity, the `cos(theta)` coefficient (rad).
    EccentricityCos,
    /// Range bias (m).
    RangeBias,
    /// Range gain (dimensionless: 1e-4 is 0.1 m per km).
    RangeGain,
    /// Time-stamp bias (s).
    TimeBias,
}

impl Term {
    /// Every term, in the order of their index.
    pub const ALL: [Term; TERMS] = [
        Term::AzimuthBias,
        Term::EccentricitySin,
        Term::EccentricityCos,
        Term::RangeBias,
        Term::RangeGain,
        Term::TimeBias,
    ];

    /// Position of the term in a radar's block of unknowns.
    pub const fn index(self) -> usize {
        self as usize
    }

    /// Whether the term is an angle (reported in degrees, stored in radians).
    pub const fn is_angle(self) -> bool {
        matches!(self, Term::AzimuthBias | Term::EccentricitySin | Term::EccentricityCos)
    }
}

/// A set of [`Term`]s: which of a radar's errors the estimator determines. The others are held at zero.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct TermSet(u8);

impl TermSet {
    /// No term: a reference radar, surveyed and trusted, that the others are tied to.
    pub const NONE: TermSet = TermSet(0);
    /// The whole error model.
    pub const ALL: TermSet = TermSet((1 << TERMS) - 1);

    pub const fn of(terms: &[Term]) -> TermSet {
        let mut bits = 0;
        let mut i = 0;
        while i < terms.len() {
            bits |= 1 << terms[i].index();
            i += 1;
        }
        TermSet(bits)
    }

    /// The first `count` terms of [`Term::ALL`] (all of them from [`TERMS`] on).
    pub const fn first(count: usize) -> TermSet {
        if count >= TERMS {
            TermSet::ALL
        } else {
            TermSet((1 << count) - 1)
        }
    }

    pub const fn contains(self, term: Term) -> bool {
        self.0 & (1 << term.index()) != 0
    }

    pub fn insert(&mut self, term: Term) {
        self.0 |= 1 << term.index();
    }

    pub fn remove(&mut self, term: Term) {
        self.0 &= !(1 << term.index());
    }

    /// The terms not in the set.
    pub const fn complement(self) -> TermSet {
        TermSet(!self.0 & TermSet::ALL.0)
    }

    pub const fn union(self, other: TermSet) -> TermSet {
        TermSet(self.0 | other.0)
    }

    pub const fn intersection(self, other: TermSet) -> TermSet {
        TermSet(self.0 & other.0)
    }

    /// The terms of `self` that are not in `other`.
    pub const fn without(self, other: TermSet) -> TermSet {
        TermSet(self.0 & !other.0)
    }

    pub const fn is_empty(self) -> bool {
        self.0 == 0
    }

    pub fn iter(self) -> impl Iterator<Item = Term> {
        Term::ALL.into_iter().filter(move |term| self.contains(*term))
    }
}

impl Default for TermSet {
    fn default() -> Self {
        TermSet::ALL
    }
}

/// What a sensor of the problem measures.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum SensorKind {
    /// A rotating radar: slant range and azimuth, with the noise of [`Radar::range_sigma_m`] and
    /// [`Radar::azimuth_sigma_rad`], and Mode C or a 3-D radar's height.
    #[default]
    Radar,
    /// A position reference, such as an ADS-B ground station: each of its plots is a GNSS position of the aircraft
    /// at its time of applicability, unbiased, with these 1-sigma errors per horizontal axis and in height above
    /// the ellipsoid. Its plots are stored as range, azimuth and geometric height from its `site`
    /// ([`crate::plot::Plot::at_position`]), a point the caller chooses; the residual is the 3-D distance.
    PositionReference {
        horizontal_sigma_m: f64,
        vertical_sigma_m: f64,
    },
}

/// One sensor of the problem, most often a radar: its antenna position, its measurement noise, and which of its
/// errors are to be estimated.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Radar {
    /// Antenna position; height above the WGS-84 ellipsoid.
    pub site: Geodetic,
    pub range_sigma_m: f64,
    pub azimuth_sigma_rad: f64,
    /// The terms the estimator determines; [`TermSet::NONE`] for a reference radar.
    pub terms: TermSet,
    pub kind: SensorKind,
}

impl Radar {
    pub fn new(site: Geodetic) -> Self {
        Radar {
            site,
            range_sigma_m: DEFAULT_RANGE_SIGMA_M,
            azimuth_sigma_rad: DEFAULT_AZIMUTH_SIGMA_DEG.to_radians(),
            terms: TermSet::ALL,
            kind: SensorKind::Radar,
        }
    }

    /// A position reference whose plots are stored relative to `site`. It has no error terms, so it also sets
    /// the clock: every radar's time bias becomes absolute.
    pub fn position_reference(site: Geodetic, horizontal_sigma_m: f64, vertical_sigma_m: f64) -> Self {
        Radar {
            terms: TermSet::NONE,
            kind: SensorKind::PositionReference {
                horizontal_sigma_m,
                vertical_sigma_m,
            },
            ..Radar::new(site)
        }
    }
}

/// A radar's systematic errors ([module docs](self) for the model).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct RadarErrors {
    /// Constant part of `measured azimuth - true azimuth` (rad).
    pub azimuth_bias_rad: f64,
    /// Eccentricity: coefficient of `sin(theta)` in the azimuth error (rad).
    pub ecc_sin_rad: f64,
    /// Eccentricity: coefficient of `cos(theta)` in the azimuth error (rad).
    pub ecc_cos_rad: f64,
    pub range_bias_m: f64,
    pub range_gain: f64,
    pub time_bias_s: f64,
}

impl RadarErrors {
    pub fn get(&self, term: Term) -> f64 {
        match term {
            Term::AzimuthBias => self.azimuth_bias_rad,
            Term::EccentricitySin => self.ecc_sin_rad,
            Term::EccentricityCos => self.ecc_cos_rad,
            Term::RangeBias => self.range_bias_m,
            Term::RangeGain => self.range_gain,
            Term::TimeBias => self.time_bias_s,
        }
    }

    pub fn get_mut(&mut self, term: Term) -> &mut f64 {
        match term {
            Term::AzimuthBias => &mut self.azimuth_bias_rad,
            Term::EccentricitySin => &mut self.ecc_sin_rad,
            Term::EccentricityCos => &mut self.ecc_cos_rad,
            Term::RangeBias => &mut self.range_bias_m,
            Term::RangeGain => &mut self.range_gain,
            Term::TimeBias => &mut self.time_bias_s,
        }
    }

    /// Azimuth error (rad) at true azimuth `theta_rad`: bias plus eccentricity.
    pub fn azimuth_error_rad(&self, theta_rad: f64) -> f64 {
        self.azimuth_bias_rad + self.ecc_sin_rad * sin(theta_rad) + self.ecc_cos_rad * cos(theta_rad)
    }

    /// A measured azimuth corrected for bias and eccentricity, the eccentricity taken at the measured azimuth
    /// (it differs from the true one by the error itself, a second-order change).
    pub fn corrected_azimuth_rad(&self, measured_rad: f64) -> f64 {
        measured_rad - self.azimuth_error_rad(measured_rad)
    }

    /// A measured range corrected for bias and gain.
    pub fn corrected_range_m(&self, measured_m: f64) -> f64 {
        (measured_m - self.range_bias_m) / (1.0 + self.range_gain)
    }

    /// The range this radar reports for true slant range `range_m`.
    pub fn measured_range_m(&self, range_m: f64) -> f64 {
        (1.0 + self.range_gain) * range_m + self.range_bias_m
    }
}
