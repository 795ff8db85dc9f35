//! A simulated rotating surveillance radar: its site, antenna rotation and measurement errors.

use core::f64::consts::PI;

use crate::geo::Geodetic;
use crate::radar::{RadarErrors, Term};

/// One simulated radar. All fields are public so a scenario can be written as a struct literal with
/// `..SimRadar::new(site, period)` for the rest.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimRadar {
    /// The antenna's position; `height_m` is the antenna height above the WGS-84 ellipsoid.
    pub site: Geodetic,
    /// Time of one antenna revolution (s); real secondary radars turn in 4 to 12 s.
    pub rotation_period_s: f64,
    /// Antenna azimuth at time 0 (midnight) (rad, clockwise from true north). The antenna turns clockwise.
    pub initial_azimuth_rad: f64,
    /// Standard deviation of the slant-range error (m).
    pub sigma_range_m: f64,
    /// Standard deviation of the azimuth error (rad).
    pub sigma_azimuth_rad: f64,
    /// Systematic errors, `error = measured - true` ([`crate::radar`] for the model).
    pub errors: RadarErrors,
    /// Plots farther than this slant range are not reported (m).
    pub max_range_m: f64,
    /// Targets below this geometric elevation at the antenna (rad) are hidden by the earth and terrain.
    pub min_elevation_rad: f64,
    /// Probability of reporting a plot when the beam crosses a target in coverage, in [0, 1].
    pub detection_probability: f64,
    /// Whether the radar reports Mode C altitudes (for transponders that send them).
    pub mode_c: bool,
    /// Mean number of false plots (clutter, no aircraft) per revolution, spread uniformly over the covered area.
    pub false_plots_per_scan: f64,
}

impl SimRadar {
    /// A radar at `site` turning once in `rotation_period_s`, with antenna at north at midnight, 50 m and
    /// 0.08 degree noise, no systematic error, 250 km range, -0.01 rad minimum elevation, detection probability 1, Mode C, and
    /// no false plots.
    pub fn new(site: Geodetic, rotation_period_s: f64) -> Self {
        SimRadar {
            site,
            rotation_period_s,
            initial_azimuth_rad: 0.0,
            sigma_range_m: 50.0,
            sigma_azimuth_rad: 0.08 * PI / 180.0,
            errors: RadarErrors::default(),
            max_range_m: 250_000.0,
            min_elevation_rad: -0.01,
            detection_probability: 1.0,
            mode_c: true,
            false_plots_per_scan: 0.0,
        }
    }

    /// Antenna azimuth (rad, in [0, 2 pi)) at `time_s` seconds of day.
    pub fn antenna_azimuth_rad(&self, time_s: f64) -> f64 {
        crate::math::wrap_two_pi(self.unwrapped_azimuth_rad(time_s))
    }

    /// The antenna azimuth without wrapping: it grows by 2 pi per revolution.
    pub(super) fn unwrapped_azimuth_rad(&self, time_s: f64) -> f64 {
        self.initial_azimuth_rad + 2.0 * PI * time_s / self.rotation_period_s
    }

    pub(super) fn is_valid(&self) -> bool {
        let non_negative = |x: f64| x.is_finite() && x >= 0.0;
        self.rotation_period_s.is_finite()
            && self.rotation_period_s > 0.0
            && self.initial_azimuth_rad.is_finite()
            && non_negative(self.sigma_range_m)
            && non_negative(self.sigma_azimuth_rad)
            && Term::ALL.iter().all(|term| self.errors.get(*term).is_finite())
            && self.errors.range_gain > -1.0
            && non_negative(self.max_range_m)
            && self.min_elevation_rad.is_finite()
            && (0.0..=1.0).contains(&self.detection_probability)
            && non_negative(self.false_plots_per_scan)
            && self.site.latitude_rad.is_finite()
            && self.site.longitude_rad.is_finite()
            && self.site.height_m.is_finite()
    }
}
