//! Seeded scenario simulator: radars on the WGS-84 ellipsoid, aircraft flights, and the plots the radars would
//! report, with the truth kept beside each plot (feature `sim`).
//!
//! A [`Scenario`] holds up to `R` radars ([`SimRadar`]) and up to `F` flights ([`Flight`], up to `S` segments
//! each). [`Scenario::run`] walks every radar's antenna scan by scan and emits, in time order across all radars,
//! one [`SimPlot`] per beam crossing of an aircraft in coverage (and the false plots), through a callback, so the
//! number of plots has no capacity limit and nothing is allocated. The caller passes the random number generator:
//! the same seed gives the same plots.
//!
//! # Measurement model
//! * Plot time is the instant the beam crosses the moving target: the antenna azimuth `theta(t) = theta_0 +
//!   2 pi t / T` (clockwise) equals the target's true azimuth `alpha(t)` seen from the antenna. It is found by the
//!   fixed-point iteration `t <- t - wrap(theta(t) - alpha(t)) T / (2 pi)`, which contracts because the target's
//!   angular rate is far below the antenna's, to 1e-9 s.
//! * Slant range `rho = |p - s|` plus normal noise `sigma_r`; azimuth `alpha + bias + noise(sigma_az)` wrapped to
//!   [0, 2 pi), with `bias = measured azimuth - true azimuth`. Azimuth is measured in the antenna's local
//!   east-north-up frame, clockwise from true north.
//! * Coverage: slant range up to `max_range_m`, geometric elevation at least `min_elevation_rad`; a target in
//!   coverage is reported with `detection_probability`.
//! * Mode C: pressure altitude `= height above the ellipsoid - weather offset` (the scenario-wide offset by which
//!   true height exceeds pressure altitude), reported when both the radar and the transponder do Mode C.
//! * False plots: a Poisson process of `false_plots_per_scan / T` per second per radar, at the antenna's azimuth
//!   and a range uniform over the covered disc's area; their truth point lies in the antenna's horizontal plane.
//! * Quantisation (on by default) to the ASTERIX LSBs of [`quantise`]: range 1/256 NM, azimuth 360/2^16 degrees,
//!   altitude 25 ft, time of day 1/128 s.

pub mod adsb;
mod flight;
mod presets;
pub mod quantise;
mod radar;

use core::f64::consts::PI;
use core::fmt;

use nalgebra::Vector3;
use rand_core::RngCore;
use rand_distr::{Distribution, Exp1, StandardNormal, StandardUniform};

use crate::geo::{Geodetic, LocalFrame};
use crate::math::{atan2, sqrt, wrap_pi, wrap_two_pi};
use crate::plot::{Altitude, Plot};

pub use flight::{Flight, FlightState, Landing, Segment, TakeOff, Turn, Vertical, STANDARD_GRAVITY_MPS2};
pub use presets::{azimuth_bias_only, TestOptions, BUSY_ERRORS, BUSY_MORE_SITES, STANDARD_ERRORS};
pub use radar::SimRadar;

/// The capacities [`Scenario::demo`] needs.
pub type DemoScenario = Scenario<3, 1, 3>;
/// The capacities [`Scenario::paper_size`] needs.
pub type PaperScenario = Scenario<4, 3, 5>;
/// The capacities [`Scenario::busy`] needs.
pub type BusyScenario = Scenario<8, 60, 3>;
/// The capacities [`Scenario::day`] needs.
pub type DayScenario = Scenario<8, 300, 48>;

/// Fixed-point iterations allowed for one beam crossing before the crossing is given up (and counted).
pub const MAX_CROSSING_ITERATIONS: usize = 64;
/// The beam-crossing iteration stops when its time step is below this (s).
pub const CROSSING_TOLERANCE_S: f64 = 1e-9;

/// Why a scenario could not be built or run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum SimError {
    /// More radars than the scenario's capacity `R` (or than the 256 a plot's `u8` radar index can name).
    TooManyRadars,
    /// More flights than the scenario's capacity `F`.
    TooManyFlights,
    /// More segments than the flight's capacity `S`.
    TooManySegments,
    /// A segment with a non-positive or non-finite duration, a negative speed, a turn with a speed change or at
    /// zero speed, or a bank angle of 85 degrees or more.
    InvalidSegment,
    /// A radar with a non-positive rotation period, a negative sigma, range or false plot rate, a detection
    /// probability outside [0, 1], or a non-finite value.
    InvalidRadar,
    /// An ADS-B station with a non-positive period, a fraction outside [0, 1], a negative sigma or a non-finite
    /// value.
    InvalidStation,
}

impl fmt::Display for SimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            SimError::TooManyRadars => "too many radars for the scenario's capacity",
            SimError::TooManyFlights => "too many flights for the scenario's capacity",
            SimError::TooManySegments => "too many segments for the flight's capacity",
            SimError::InvalidSegment => "invalid flight segment",
            SimError::InvalidRadar => "invalid radar parameters",
            SimError::InvalidStation => "invalid ADS-B station parameters",
        })
    }
}

impl core::error::Error for SimError {}

/// One simulated plot with its truth.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimPlot {
    /// What the radar reports (noisy, biased, quantised).
    pub plot: Plot,
    /// Index of the flight in the scenario, or `None` for a false plot.
    pub aircraft: Option<usize>,
    pub mode_s_address: Option<u32>,
    pub mode3a: Option<u16>,
    /// The exact beam-crossing instant (`plot.time_s` is this plus the radar's time bias, quantised).
    pub true_time_s: f64,
    /// The aircraft's true position at `true_time_s` (ECEF, m); for a false plot, the clutter point.
    pub true_position_ecef: Vector3<f64>,
    /// True slant range (m) and azimuth (rad, in [0, 2 pi)) from the antenna at `true_time_s`.
    pub true_range_m: f64,
    pub true_azimuth_rad: f64,
}

/// What one run produced and dropped.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[must_use]
pub struct RunSummary {
    /// Plots emitted, false plots included.
    pub plots: usize,
    pub false_plots: usize,
    /// Beam crossings of a target in coverage that the detection probability dropped.
    pub missed: usize,
    /// Beam crossings of a target beyond range or below the minimum elevation.
    pub out_of_coverage: usize,
    /// Beam crossings the fixed-point iteration did not resolve (a target passing almost over the antenna).
    pub unconverged: usize,
}

/// A scenario: radars, flights, the weather offset and the plot window. Capacities are const generics: `R` radars,
/// `F` flights, `S` segments per flight.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario<const R: usize, const F: usize, const S: usize> {
    radars: heapless::Vec<SimRadar, R>,
    flights: heapless::Vec<Flight<S>, F>,
    /// True height above the ellipsoid minus Mode C pressure altitude (m), the same for the whole scenario.
    pub weather_offset_m: f64,
    /// Plots are emitted only in this window (seconds of day); the flights' own spans also bound it.
    pub start_s: f64,
    pub end_s: f64,
    /// Quantise plots to the ASTERIX LSBs (default true).
    pub quantise: bool,
}

impl<const R: usize, const F: usize, const S: usize> Default for Scenario<R, F, S> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const R: usize, const F: usize, const S: usize> Scenario<R, F, S> {
    /// An empty scenario: no weather offset, unbounded window, quantisation on.
    pub fn new() -> Self {
        Scenario {
            radars: heapless::Vec::new(),
            flights: heapless::Vec::new(),
            weather_offset_m: 0.0,
            start_s: f64::NEG_INFINITY,
            end_s: f64::INFINITY,
            quantise: true,
        }
    }

    /// Add a radar; its index in plots is its position in this order.
    pub fn add_radar(&mut self, radar: SimRadar) -> Result<usize, SimError> {
        if self.radars.len() >= 256 {
            return Err(SimError::TooManyRadars);
        }
        if !radar.is_valid() {
            return Err(SimError::InvalidRadar);
        }
        self.radars.push(radar).map_err(|_| SimError::TooManyRadars)?;
        Ok(self.radars.len() - 1)
    }

    /// Add a flight; its index in plots is its position in this order.
    pub fn add_flight(&mut self, flight: Flight<S>) -> Result<usize, SimError> {
        self.flights.push(flight).map_err(|_| SimError::TooManyFlights)?;
        Ok(self.flights.len() - 1)
    }

    pub fn radars(&self) -> &[SimRadar] {
        &self.radars
    }

    /// The radars, to change noise, biases or coverage (checked again by [`Scenario::run`]).
    pub fn radars_mut(&mut self) -> &mut [SimRadar] {
        &mut self.radars
    }

    pub fn flights(&self) -> &[Flight<S>] {
        &self.flights
    }

    pub fn flights_mut(&mut self) -> &mut [Flight<S>] {
        &mut self.flights
    }

    /// The true azimuth biases, by radar index.
    pub fn biases_rad(&self) -> heapless::Vec<f64, R> {
        self.radars.iter().map(|radar| radar.errors.azimuth_bias_rad).collect()
    }

    /// Set every radar's range and azimuth sigma to zero (biases stay).
    pub fn without_noise(&mut self) -> &mut Self {
        for radar in self.radars.iter_mut() {
            radar.sigma_range_m = 0.0;
            radar.sigma_azimuth_rad = 0.0;
        }
        self
    }

    /// True azimuth (rad, in [0, 2 pi)) and slant range (m) of flight `flight` from radar `radar` at `time_s`.
    /// Panics if either index is out of range.
    pub fn true_azimuth_range(&self, radar: usize, flight: usize, time_s: f64) -> (f64, f64) {
        let frame = LocalFrame::at(self.radars[radar].site);
        let enu = frame.enu_from_ecef(&self.flights[flight].position_ecef(time_s));
        (wrap_two_pi(atan2(enu.x, enu.y)), enu.norm())
    }

    /// The window plots are emitted in: `[start_s, end_s]` cut to the flights' spans.
    fn window(&self) -> (f64, f64) {
        let first = self.flights.iter().map(Flight::start_s).fold(f64::INFINITY, f64::min);
        let last = self.flights.iter().map(Flight::end_s).fold(f64::NEG_INFINITY, f64::max);
        (self.start_s.max(first), self.end_s.min(last))
    }

    /// Simulate every radar's plots over the window and hand them to `emit` in time order (ties broken by radar,
    /// then aircraft, false plots last).
    pub fn run<G, C>(&self, rng: &mut G, mut emit: C) -> Result<RunSummary, SimError>
    where
        G: RngCore + ?Sized,
        C: FnMut(SimPlot),
    {
        if self.radars.iter().any(|radar| !radar.is_valid()) {
            return Err(SimError::InvalidRadar);
        }
        let mut summary = RunSummary::default();
        let (window_start, window_end) = self.window();
        let placeholder = LocalFrame::at(Geodetic {
            latitude_rad: 0.0,
            longitude_rad: 0.0,
            height_m: 0.0,
        });
        let mut frames = [placeholder; R];
        for (frame, radar) in frames.iter_mut().zip(self.radars.iter()) {
            *frame = LocalFrame::at(radar.site);
        }

        // The next beam crossing of each (radar, flight) pair, and the next false plot of each radar.
        let mut next = [[None::<f64>; F]; R];
        let mut next_false = [None::<f64>; R];
        for (r, radar) in self.radars.iter().enumerate() {
            for (f, flight) in self.flights.iter().enumerate() {
                let from = flight.start_s().max(window_start);
                let end = flight.end_s().min(window_end);
                let alpha = azimuth_of(&frames[r], flight, from);
                let guess = from
                    + wrap_two_pi(alpha - radar.unwrapped_azimuth_rad(from)) * radar.rotation_period_s / (2.0 * PI);
                next[r][f] = crossing(radar, &frames[r], flight, guess, from, end, &mut summary);
            }
            next_false[r] = false_plot_after(radar, window_start, window_end, rng);
        }

        loop {
            // The earliest pending event; strict `<` keeps the first in (radar, flight, false) order on ties.
            let mut earliest: Option<(f64, usize, Option<usize>)> = None;
            for (r, (row, pending_false)) in next.iter().zip(&next_false).enumerate() {
                for (f, pending) in row.iter().enumerate() {
                    if let Some(t) = *pending {
                        if earliest.is_none_or(|(best, _, _)| t < best) {
                            earliest = Some((t, r, Some(f)));
                        }
                    }
                }
                if let Some(t) = *pending_false {
                    if earliest.is_none_or(|(best, _, _)| t < best) {
                        earliest = Some((t, r, None));
                    }
                }
            }
            let Some((time_s, r, aircraft)) = earliest else {
                break;
            };
            let radar = &self.radars[r];
            match aircraft {
                Some(f) => {
                    let flight = &self.flights[f];
                    if let Some(plot) = self.aircraft_plot(r, radar, &frames[r], f, flight, time_s, rng, &mut summary) {
                        summary.plots += 1;
                        emit(plot);
                    }
                    let period = radar.rotation_period_s;
                    let end = flight.end_s().min(window_end);
                    next[r][f] = crossing(
                        radar,
                        &frames[r],
                        flight,
                        time_s + period,
                        time_s + 0.5 * period,
                        end,
                        &mut summary,
                    );
                }
                None => {
                    let plot = self.false_plot(r, radar, &frames[r], time_s, rng);
                    summary.plots += 1;
                    summary.false_plots += 1;
                    emit(plot);
                    next_false[r] = false_plot_after(radar, time_s, window_end, rng);
                }
            }
        }
        Ok(summary)
    }

    #[allow(clippy::too_many_arguments)]
    fn aircraft_plot<G: RngCore + ?Sized>(
        &self,
        r: usize,
        radar: &SimRadar,
        frame: &LocalFrame,
        f: usize,
        flight: &Flight<S>,
        time_s: f64,
        rng: &mut G,
        summary: &mut RunSummary,
    ) -> Option<SimPlot> {
        let position = flight.position_ecef(time_s);
        let enu = frame.enu_from_ecef(&position);
        let range_m = enu.norm();
        let elevation = atan2(enu.z, sqrt(enu.x * enu.x + enu.y * enu.y));
        if range_m > radar.max_range_m || elevation < radar.min_elevation_rad {
            summary.out_of_coverage += 1;
            return None;
        }
        if radar.detection_probability < 1.0 {
            let draw: f64 = StandardUniform.sample(rng);
            if draw >= radar.detection_probability {
                summary.missed += 1;
                return None;
            }
        }
        let azimuth_rad = wrap_two_pi(atan2(enu.x, enu.y));
        let altitude = (radar.mode_c && flight.mode_c).then(|| {
            let pressure = Geodetic::from_ecef(&position).height_m - self.weather_offset_m;
            Altitude::Pressure {
                metres: if self.quantise {
                    quantise::altitude_m(pressure)
                } else {
                    pressure
                },
            }
        });
        Some(SimPlot {
            plot: self.measure(r, radar, time_s, range_m, azimuth_rad, altitude, rng),
            aircraft: Some(f),
            mode_s_address: flight.mode_s_address,
            mode3a: flight.mode3a,
            true_time_s: time_s,
            true_position_ecef: position,
            true_range_m: range_m,
            true_azimuth_rad: azimuth_rad,
        })
    }

    fn false_plot<G: RngCore + ?Sized>(
        &self,
        r: usize,
        radar: &SimRadar,
        frame: &LocalFrame,
        time_s: f64,
        rng: &mut G,
    ) -> SimPlot {
        let azimuth_rad = radar.antenna_azimuth_rad(time_s);
        let area_fraction: f64 = StandardUniform.sample(rng);
        let range_m = radar.max_range_m * sqrt(area_fraction);
        let (sin_az, cos_az) = (libm::sin(azimuth_rad), libm::cos(azimuth_rad));
        let position = frame.ecef_from_enu(&Vector3::new(range_m * sin_az, range_m * cos_az, 0.0));
        SimPlot {
            plot: self.measure(r, radar, time_s, range_m, azimuth_rad, None, rng),
            aircraft: None,
            mode_s_address: None,
            mode3a: None,
            true_time_s: time_s,
            true_position_ecef: position,
            true_range_m: range_m,
            true_azimuth_rad: azimuth_rad,
        }
    }

    /// Noise, bias and quantisation: the plot the radar reports for a true range and azimuth.
    #[allow(clippy::too_many_arguments)]
    fn measure<G: RngCore + ?Sized>(
        &self,
        r: usize,
        radar: &SimRadar,
        time_s: f64,
        range_m: f64,
        azimuth_rad: f64,
        altitude: Option<Altitude>,
        rng: &mut G,
    ) -> Plot {
        let range_noise: f64 = StandardNormal.sample(rng);
        let azimuth_noise: f64 = StandardNormal.sample(rng);
        let errors = &radar.errors;
        let range = errors.measured_range_m(range_m) + radar.sigma_range_m * range_noise;
        let azimuth =
            wrap_two_pi(azimuth_rad + errors.azimuth_error_rad(azimuth_rad) + radar.sigma_azimuth_rad * azimuth_noise);
        let time_s = time_s + errors.time_bias_s;
        let (time_s, range_m, azimuth_rad) = if self.quantise {
            (
                quantise::time_s(time_s),
                quantise::range_m(range),
                quantise::azimuth_rad(azimuth),
            )
        } else {
            (time_s, range, azimuth)
        };
        // add_radar keeps the radar count at or below 256.
        Plot {
            radar: r as u8,
            time_s,
            range_m,
            azimuth_rad,
            altitude,
        }
    }
}

/// True azimuth (rad, unwrapped in (-pi, pi]) of the flight from the radar frame's origin at `time_s`.
fn azimuth_of<const S: usize>(frame: &LocalFrame, flight: &Flight<S>, time_s: f64) -> f64 {
    let enu = frame.enu_from_ecef(&flight.position_ecef(time_s));
    atan2(enu.x, enu.y)
}

/// The beam crossing nearest `guess` (within half a revolution): `theta(t) = alpha(t)`.
fn solve_crossing<const S: usize>(radar: &SimRadar, frame: &LocalFrame, flight: &Flight<S>, guess: f64) -> Option<f64> {
    let seconds_per_radian = radar.rotation_period_s / (2.0 * PI);
    let mut time_s = guess;
    for _ in 0..MAX_CROSSING_ITERATIONS {
        let step =
            wrap_pi(radar.unwrapped_azimuth_rad(time_s) - azimuth_of(frame, flight, time_s)) * seconds_per_radian;
        time_s -= step;
        if step.abs() < CROSSING_TOLERANCE_S {
            return Some(time_s);
        }
    }
    None
}

/// The first beam crossing at or after `not_before`, starting the search at `guess`, or `None` past `end`.
fn crossing<const S: usize>(
    radar: &SimRadar,
    frame: &LocalFrame,
    flight: &Flight<S>,
    mut guess: f64,
    not_before: f64,
    end: f64,
    summary: &mut RunSummary,
) -> Option<f64> {
    let period = radar.rotation_period_s;
    while guess <= end + period {
        match solve_crossing(radar, frame, flight, guess) {
            Some(time_s) if time_s >= not_before => return (time_s <= end).then_some(time_s),
            Some(time_s) => guess = time_s.max(guess) + period,
            None => {
                summary.unconverged += 1;
                guess += period;
            }
        }
    }
    None
}

/// The next false plot of a radar after `time_s`, or `None` past `end`.
fn false_plot_after<G: RngCore + ?Sized>(radar: &SimRadar, time_s: f64, end: f64, rng: &mut G) -> Option<f64> {
    if radar.false_plots_per_scan <= 0.0 || !time_s.is_finite() {
        return None;
    }
    let gap: f64 = Exp1.sample(rng);
    let next = time_s + gap * radar.rotation_period_s / radar.false_plots_per_scan;
    (next <= end).then_some(next)
}
