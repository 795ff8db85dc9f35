//! Ready-made scenarios for the demo, the paper-size benchmark and the tests. All are built in place without
//! allocation, generic over the capacities (an error if the capacities are too small), and cheap enough for a
//! microcontroller.
//!
//! The sites lie around Yekaterinburg (Koltsovo airport, 56.74 N 60.80 E), heights above the WGS-84 ellipsoid:
//!
//! | site | latitude | longitude | height | period | antenna at midnight |
//! | --- | --- | --- | --- | --- | --- |
//! | A (Koltsovo) | 56.745 | 60.800 | 280 m | 4.8 s | 0 |
//! | B (north-west) | 57.250 | 60.250 | 300 m | 6 s | 1.0 rad |
//! | C (south) | 56.000 | 61.100 | 320 m | 10 s | 2.5 rad |
//! | D (east) | 56.500 | 62.000 | 260 m | 8 s | 4.0 rad |
//!
//! A-B 65 km, A-C 85 km, B-C 148 km, A-D 78 km.

use core::f64::consts::PI;

use rand_core::{RngCore, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

use crate::geo::Geodetic;
use crate::radar::RadarErrors;

use super::{Flight, FlightState, Landing, Scenario, SimError, SimRadar, TakeOff};

const fn deg(degrees: f64) -> f64 {
    degrees * PI / 180.0
}

/// The four standard sites: (latitude deg, longitude deg, height m, rotation period s, antenna azimuth at 0 s).
const SITES: [(f64, f64, f64, f64, f64); 4] = [
    (56.745, 60.800, 280.0, 4.8, 0.0),
    (57.250, 60.250, 300.0, 6.0, 1.0),
    (56.000, 61.100, 320.0, 10.0, 2.5),
    (56.500, 62.000, 260.0, 8.0, 4.0),
];

/// The busy preset's four sites beyond the standard ones: (latitude deg, longitude deg, height m, period s).
pub const BUSY_MORE_SITES: [(f64, f64, f64, f64); 4] = [
    (57.300, 61.600, 290.0, 5.0),
    (56.200, 60.000, 310.0, 12.0),
    (57.700, 60.900, 270.0, 4.0),
    (55.900, 62.400, 250.0, 6.5),
];
/// The busy preset's errors, radar by radar: the [`STANDARD_ERRORS`] for the four standard sites, and four more
/// of the same sizes.
pub const BUSY_ERRORS: [RadarErrors; 8] = [
    STANDARD_ERRORS[0],
    STANDARD_ERRORS[1],
    STANDARD_ERRORS[2],
    STANDARD_ERRORS[3],
    RadarErrors {
        azimuth_bias_rad: deg(0.25),
        ecc_sin_rad: deg(0.03),
        ecc_cos_rad: deg(0.02),
        range_bias_m: 30.0,
        range_gain: 1e-4,
        time_bias_s: 0.08,
    },
    RadarErrors {
        azimuth_bias_rad: deg(-0.05),
        ecc_sin_rad: deg(-0.02),
        ecc_cos_rad: deg(0.04),
        range_bias_m: -70.0,
        range_gain: 4e-4,
        time_bias_s: -0.10,
    },
    RadarErrors {
        azimuth_bias_rad: deg(0.10),
        ecc_sin_rad: deg(0.05),
        ecc_cos_rad: deg(-0.03),
        range_bias_m: 90.0,
        range_gain: -2e-4,
        time_bias_s: 0.03,
    },
    RadarErrors {
        azimuth_bias_rad: deg(-0.30),
        ecc_sin_rad: deg(-0.04),
        ecc_cos_rad: deg(-0.05),
        range_bias_m: -25.0,
        range_gain: 2e-4,
        time_bias_s: -0.12,
    },
];
/// How many aircraft the busy preset flies.
const BUSY_AIRCRAFT: u32 = 60;
/// Aircraft of [`Scenario::day`] over its 24 hours.
const DAY_AIRCRAFT: u32 = 300;
/// Of them, how many fly with only a shared conspicuity code (7000 or 2000), no Mode S address.
const DAY_SHARED_CODE_AIRCRAFT: u32 = 30;

/// Koltsovo runway 08R/26L: the western end, its true heading, and the field's height above the ellipsoid.
const RUNWAY_WEST: (f64, f64) = (56.7380, 60.7650);
const RUNWAY_HEADING_DEG: f64 = 76.0;
const RUNWAY_HEIGHT_M: f64 = 230.0;

/// Ten o'clock, seconds of day: when the preset flights start.
const TEN_OCLOCK_S: f64 = 36_000.0;

/// The standard sites' systematic errors: azimuth biases +0.30/-0.20/+0.15/-0.10 degrees, eccentricities of
/// 0.02-0.06 degrees, range biases of 20-100 m, gains of 1-5e-4 and time-stamp biases of 20-150 ms, the sizes
/// seen on real radars.
pub const STANDARD_ERRORS: [RadarErrors; 4] = [
    RadarErrors {
        azimuth_bias_rad: deg(0.30),
        ecc_sin_rad: deg(0.04),
        ecc_cos_rad: deg(-0.02),
        range_bias_m: 60.0,
        range_gain: 2e-4,
        time_bias_s: 0.12,
    },
    RadarErrors {
        azimuth_bias_rad: deg(-0.20),
        ecc_sin_rad: deg(-0.03),
        ecc_cos_rad: deg(0.05),
        range_bias_m: -40.0,
        range_gain: 5e-4,
        time_bias_s: -0.05,
    },
    RadarErrors {
        azimuth_bias_rad: deg(0.15),
        ecc_sin_rad: deg(0.02),
        ecc_cos_rad: deg(0.03),
        range_bias_m: 100.0,
        range_gain: -1e-4,
        time_bias_s: 0.02,
    },
    RadarErrors {
        azimuth_bias_rad: deg(-0.10),
        ecc_sin_rad: deg(-0.06),
        ecc_cos_rad: deg(-0.01),
        range_bias_m: -20.0,
        range_gain: 3e-4,
        time_bias_s: -0.15,
    },
];

/// Only the azimuth biases of [`STANDARD_ERRORS`]: the source's model.
pub const fn azimuth_bias_only(errors: [RadarErrors; 4]) -> [RadarErrors; 4] {
    let mut only = [RadarErrors {
        azimuth_bias_rad: 0.0,
        ecc_sin_rad: 0.0,
        ecc_cos_rad: 0.0,
        range_bias_m: 0.0,
        range_gain: 0.0,
        time_bias_s: 0.0,
    }; 4];
    let mut i = 0;
    while i < 4 {
        only[i].azimuth_bias_rad = errors[i].azimuth_bias_rad;
        i += 1;
    }
    only
}

/// The busy and day presets' flights, drawn from a seeded stream of their own (apart from the noise's).
struct FlightDraws(Xoshiro256PlusPlus);

impl FlightDraws {
    fn new(seed: u64) -> Self {
        FlightDraws(Xoshiro256PlusPlus::seed_from_u64(seed))
    }

    /// Uniform in `[low, high)`.
    fn uniform(&mut self, low: f64, high: f64) -> f64 {
        low + (high - low) * (self.0.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// An aircraft of the sector at `time_s`: anywhere over 56-57.5 N, 60-62.2 E, at 6 to 12 km, any heading,
    /// 180 to 250 m/s, level.
    fn sector_start(&mut self, time_s: f64) -> FlightState {
        FlightState {
            time_s,
            position: Geodetic::from_degrees(
                self.uniform(56.0, 57.5),
                self.uniform(60.0, 62.2),
                self.uniform(6000.0, 12_000.0),
            ),
            heading_rad: self.uniform(0.0, 360.0).to_radians(),
            speed_mps: self.uniform(180.0, 250.0),
            vertical_rate_mps: 0.0,
        }
    }
}

/// Options shared by the test scenarios.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TestOptions {
    /// How many of the four standard sites to use (1 to 4; the tests use 2 to 4), in order A, B, C, D.
    pub radars: usize,
    pub sigma_range_m: f64,
    pub sigma_azimuth_rad: f64,
    /// Systematic errors of each site (only the first `radars` are used).
    pub errors: [RadarErrors; 4],
    /// Whether the radars report Mode C.
    pub mode_c: bool,
    pub quantise: bool,
    pub weather_offset_m: f64,
}

impl Default for TestOptions {
    /// Three radars, 50 m and 0.08 degree noise, the [`STANDARD_ERRORS`], Mode C, quantised, weather offset
    /// +120 m.
    fn default() -> Self {
        TestOptions {
            radars: 3,
            sigma_range_m: 50.0,
            sigma_azimuth_rad: deg(0.08),
            errors: STANDARD_ERRORS,
            mode_c: true,
            quantise: true,
            weather_offset_m: 120.0,
        }
    }
}

fn start(
    time_s: f64,
    latitude_deg: f64,
    longitude_deg: f64,
    height_m: f64,
    heading_deg: f64,
    speed_mps: f64,
) -> FlightState {
    FlightState {
        time_s,
        position: Geodetic::from_degrees(latitude_deg, longitude_deg, height_m),
        heading_rad: deg(heading_deg),
        speed_mps,
        vertical_rate_mps: 0.0,
    }
}

fn runway_west() -> Geodetic {
    Geodetic::from_degrees(RUNWAY_WEST.0, RUNWAY_WEST.1, RUNWAY_HEIGHT_M)
}

/// The eastern end of the runway, 3 km along it: where landings on 26L touch down.
fn runway_touchdown_26() -> Geodetic {
    let frame = crate::geo::LocalFrame::at(runway_west());
    let heading = deg(RUNWAY_HEADING_DEG);
    let mut point = frame.geodetic_from_enu(&nalgebra::Vector3::new(
        3000.0 * libm::sin(heading),
        3000.0 * libm::cos(heading),
        0.0,
    ));
    point.height_m = RUNWAY_HEIGHT_M;
    point
}

impl<const R: usize, const F: usize, const S: usize> Scenario<R, F, S> {
    /// The first `count` standard sites with the given noise and biases.
    fn with_sites(
        count: usize,
        periods_s: Option<[f64; 4]>,
        sigma_range_m: f64,
        sigma_azimuth_rad: f64,
        errors: &[RadarErrors; 4],
        mode_c: bool,
    ) -> Result<Self, SimError> {
        let mut scenario = Scenario::new();
        if !(1..=4).contains(&count) {
            return Err(SimError::TooManyRadars);
        }
        for (i, &(latitude, longitude, height, period, initial_azimuth_rad)) in SITES[..count].iter().enumerate() {
            let period = periods_s.map_or(period, |periods| periods[i]);
            scenario.add_radar(SimRadar {
                initial_azimuth_rad,
                sigma_range_m,
                sigma_azimuth_rad,
                errors: errors[i],
                mode_c,
                ..SimRadar::new(Geodetic::from_degrees(latitude, longitude, height), period)
            })?;
        }
        Ok(scenario)
    }

    fn with_test_sites(options: &TestOptions) -> Result<Self, SimError> {
        let mut scenario = Self::with_sites(
            options.radars,
            None,
            options.sigma_range_m,
            options.sigma_azimuth_rad,
            &options.errors,
            options.mode_c,
        )?;
        scenario.quantise = options.quantise;
        scenario.weather_offset_m = options.weather_offset_m;
        Ok(scenario)
    }

    /// The demo: radars A, B, C (4.8, 6 and 10 s), sigma 50 m and 0.08 degrees, the [`STANDARD_ERRORS`], Mode C, weather offset +120 m, quantised. One aircraft (Mode S 0x155A01, 3/A 2301) from 10:00:00
    /// for 20 minutes at 9000 m and 230 m/s: 480 s on heading 045 from 56.35 N 60.05 E, a 180 degree left turn
    /// at 1.5 deg/s (120 s, radius 8.8 km), 600 s on heading 225. All three radars see it throughout (70 to
    /// 150 km): about 250 + 200 + 120 = 570 plots. Needs `R >= 3, F >= 1, S >= 3` ([`super::DemoScenario`]).
    pub fn demo() -> Result<Self, SimError> {
        Self::demo_with(&TestOptions::default())
    }

    /// [`Self::demo`] with other noise and errors (three radars whatever `options.radars` says).
    pub fn demo_with(options: &TestOptions) -> Result<Self, SimError> {
        let options = TestOptions { radars: 3, ..*options };
        let mut scenario = Self::with_test_sites(&options)?;
        let mut flight = Flight::new(start(TEN_OCLOCK_S, 56.35, 60.05, 9000.0, 45.0, 230.0))
            .with_identity(Some(0x155A01), Some(0o2301));
        flight.straight(480.0)?.turn(deg(-180.0), deg(1.5))?.straight(600.0)?;
        scenario.add_flight(flight)?;
        Ok(scenario)
    }

    /// The paper-size problem: radars A, B, C, D turning in 4, 5, 6 and 10 s, sigma 50 m and 0.08 degrees,
    /// biases +0.30, -0.20, +0.15, -0.10 degrees, Mode C, weather +120 m, quantised. Three aircraft of 15 min each
    /// (starting 10:00:00, 10:01:00, 10:02:00):
    /// 1. Mode S 0x155A02, 10 000 m, 240 m/s: 400 s on 070 from 56.40 N 60.20 E, 90 degrees right at 1.5 deg/s,
    ///    440 s straight.
    /// 2. Mode S 0x155A03, 11 000 m, 220 m/s: 300 s on 220 from 57.10 N 61.40 E, 300 s descending at 8 m/s (to
    ///    8600 m), 120 degrees left at 2 deg/s, 240 s straight.
    /// 3. Mode 3/A 4521 only (no Mode S), 7000 m, 200 m/s: 200 s on 320 from 56.30 N 61.60 E, 60 degrees right
    ///    at 1 deg/s, 180 s, 120 degrees left at 1 deg/s, 340 s.
    ///
    /// Each aircraft gives 225 + 180 + 150 + 90 = 645 plots, about 1935 in all; with a track vertex every 14 s
    /// that is 3 x 65 vertices, 3 x 3 x 65 + 4 = 589 unknowns. Needs `R >= 4, F >= 3, S >= 5`
    /// ([`super::PaperScenario`]).
    pub fn paper_size() -> Result<Self, SimError> {
        let defaults = TestOptions::default();
        let mut scenario = Self::with_sites(
            4,
            Some([4.0, 5.0, 6.0, 10.0]),
            defaults.sigma_range_m,
            defaults.sigma_azimuth_rad,
            // The source's configuration: radars whose only error is an azimuth bias.
            &azimuth_bias_only(defaults.errors),
            true,
        )?;
        scenario.weather_offset_m = defaults.weather_offset_m;

        let mut first = Flight::new(start(TEN_OCLOCK_S, 56.40, 60.20, 10_000.0, 70.0, 240.0))
            .with_identity(Some(0x155A02), Some(0o2302));
        first.straight(400.0)?.turn(deg(90.0), deg(1.5))?.straight(440.0)?;
        scenario.add_flight(first)?;

        let mut second = Flight::new(start(TEN_OCLOCK_S + 60.0, 57.10, 61.40, 11_000.0, 220.0, 220.0))
            .with_identity(Some(0x155A03), Some(0o2303));
        second
            .straight(300.0)?
            .climb(300.0, -8.0)?
            .turn(deg(-120.0), deg(2.0))?
            .straight(240.0)?;
        scenario.add_flight(second)?;

        let mut third = Flight::new(start(TEN_OCLOCK_S + 120.0, 56.30, 61.60, 7000.0, 320.0, 200.0))
            .with_identity(None, Some(0o4521));
        third
            .straight(200.0)?
            .turn(deg(60.0), deg(1.0))?
            .straight(180.0)?
            .turn(deg(-120.0), deg(1.0))?
            .straight(340.0)?;
        scenario.add_flight(third)?;
        Ok(scenario)
    }

    /// `aircraft` straight, level flights for 600 s from 10:00:00, 220 m/s on heading 060, the i-th from
    /// (56.30 + 0.1 i) N 60.30 E at (8000 + 500 i) m with Mode S 0x155B00 + i and 3/A 1000 + i (octal), except
    /// that every third (i = 2, 5, ...) has no Mode S address. Needs `F >= aircraft, S >= 1`.
    pub fn straight(options: &TestOptions, aircraft: usize) -> Result<Self, SimError> {
        let mut scenario = Self::with_test_sites(options)?;
        for i in 0..aircraft {
            let offset = i as f64;
            let address = (i % 3 != 2).then_some(0x155B00 + i as u32);
            let mut flight = Flight::new(start(
                TEN_OCLOCK_S,
                56.30 + 0.1 * offset,
                60.30,
                8000.0 + 500.0 * offset,
                60.0,
                220.0,
            ))
            .with_identity(address, Some(0o1000 + i as u16));
            flight.straight(600.0)?;
            scenario.add_flight(flight)?;
        }
        Ok(scenario)
    }

    /// One aircraft (Mode S 0x155C01) from 10:00:00 at 8000 m and 200 m/s near 56.60 N 60.80 E: 120 s on heading
    /// 010, a 270 degree right turn at 3 deg/s (90 s, radius 3.8 km), 120 s straight. Needs `F >= 1, S >= 3`.
    pub fn turn(options: &TestOptions) -> Result<Self, SimError> {
        let mut scenario = Self::with_test_sites(options)?;
        let mut flight = Flight::new(start(TEN_OCLOCK_S, 56.60, 60.80, 8000.0, 10.0, 200.0))
            .with_identity(Some(0x155C01), Some(0o3001));
        flight.straight(120.0)?.turn(deg(270.0), deg(3.0))?.straight(120.0)?;
        scenario.add_flight(flight)?;
        Ok(scenario)
    }

    /// One take-off (Mode S 0x155D01) from Koltsovo runway 08R (56.7380 N 60.7650 E, 230 m above the ellipsoid,
    /// true heading 076) at 10:00:00 with [`TakeOff::default`], then 300 s climbing straight at 10 m/s. The
    /// Koltsovo radar (A) sees it only once it is above -0.01 rad elevation. Needs `F >= 1, S >= 4`.
    pub fn takeoff(options: &TestOptions) -> Result<Self, SimError> {
        let mut scenario = Self::with_test_sites(options)?;
        let mut flight = Flight::takeoff(
            runway_west(),
            deg(RUNWAY_HEADING_DEG),
            TEN_OCLOCK_S,
            &TakeOff::default(),
        )?
        .with_identity(Some(0x155D01), Some(0o3002));
        flight.climb(300.0, 10.0)?;
        scenario.add_flight(flight)?;
        Ok(scenario)
    }

    /// One landing (Mode S 0x155E01) on Koltsovo runway 26L, touching down 3 km east of the 08R brake-release
    /// point at 10:05:00 with [`Landing::default`] (the approach starts at 09:59:54, 13 km out at 681 m above
    /// the runway). Needs `F >= 1, S >= 3`.
    pub fn landing(options: &TestOptions) -> Result<Self, SimError> {
        let mut scenario = Self::with_test_sites(options)?;
        let heading = deg(RUNWAY_HEADING_DEG + 180.0);
        let flight = Flight::landing(
            runway_touchdown_26(),
            heading,
            TEN_OCLOCK_S + 300.0,
            &Landing::default(),
        )?
        .with_identity(Some(0x155E01), Some(0o3003));
        scenario.add_flight(flight)?;
        Ok(scenario)
    }

    /// Several aircraft at once: the [`Scenario::straight`] flights (`straight_aircraft` of them), the
    /// [`Scenario::turn`] flight, the take-off and the landing, in that order. Needs
    /// `F >= straight_aircraft + 3, S >= 4`.
    pub fn mixed(options: &TestOptions, straight_aircraft: usize) -> Result<Self, SimError> {
        let mut scenario = Self::straight(options, straight_aircraft)?;
        let turn: Scenario<1, 1, S> = Scenario::turn(&TestOptions { radars: 1, ..*options })?;
        let takeoff: Scenario<1, 1, S> = Scenario::takeoff(&TestOptions { radars: 1, ..*options })?;
        let landing: Scenario<1, 1, S> = Scenario::landing(&TestOptions { radars: 1, ..*options })?;
        for source in [turn, takeoff, landing] {
            for flight in source.flights() {
                scenario.add_flight(flight.clone())?;
            }
        }
        Ok(scenario)
    }

    /// A day of a busy sector: the eight radars of [`Scenario::busy`] and `DAY_AIRCRAFT` aircraft over 24 hours
    /// from midnight. Seven in ten take off in one of two rush periods (07:00-10:00 and 16:00-19:00), the rest at
    /// any time; each flies 60 to 180 minutes at 6 to 12 km and 180 to 250 m/s, in legs of 4 to 12 minutes joined
    /// by turns at 1.5 degrees a second (of up to 120 degrees, or back towards the area's centre once it is more
    /// than 120 km away), and lands before midnight. Two in three have a Mode S address; `DAY_SHARED_CODE_AIRCRAFT`
    /// of the others share the codes 7000 and 2000, the rest have codes of their own. Needs `R >= 8, F >= 300,
    /// S >= 48` ([`super::DayScenario`]).
    pub fn day(seed: u64) -> Result<Self, SimError> {
        let mut scenario = Self::busy_radars()?;
        let centre = Geodetic::from_degrees(56.75, 61.1, 0.0);
        let frame = crate::geo::LocalFrame::at(centre);
        let mut draws = FlightDraws::new(seed ^ 0xda75_eed5);
        let day_s = 86_400.0;
        for index in 0..DAY_AIRCRAFT {
            let duration_s = draws.uniform(3600.0, 10_800.0);
            let rush = draws.uniform(0.0, 1.0);
            let start_s = if rush < 0.35 {
                draws.uniform(7.0 * 3600.0, 10.0 * 3600.0)
            } else if rush < 0.7 {
                draws.uniform(16.0 * 3600.0, 19.0 * 3600.0)
            } else {
                draws.uniform(0.0, day_s - duration_s)
            }
            .min(day_s - 60.0 - duration_s);
            let state = draws.sector_start(start_s);
            let (address, code) = match index % 3 {
                0 | 1 => (Some(0x156000 + index), 0o3000 + index as u16),
                _ if index / 3 < DAY_SHARED_CODE_AIRCRAFT => (None, if index % 2 == 0 { 0o7000 } else { 0o2000 }),
                _ => (None, 0o3000 + index as u16),
            };
            let mut flight = Flight::new(state).with_identity(address, Some(code));
            let end_s = start_s + duration_s;
            let mut segments = 0;
            while flight.end().time_s < end_s - 60.0 && segments + 2 <= S {
                let leg_s = draws.uniform(240.0, 720.0).min(end_s - flight.end().time_s);
                flight.straight(leg_s)?;
                segments += 1;
                if flight.end().time_s >= end_s - 60.0 {
                    break;
                }
                let end = flight.end();
                let enu = frame.enu_from_geodetic(&end.position);
                let turn_rad = if libm::hypot(enu.x, enu.y) > 120_000.0 {
                    let home = libm::atan2(-enu.x, -enu.y);
                    let mut turn = home - end.heading_rad;
                    turn -= 2.0 * PI * libm::round(turn / (2.0 * PI));
                    turn
                } else {
                    draws.uniform(-120.0, 120.0).to_radians()
                };
                flight.turn(turn_rad, 1.5f64.to_radians())?;
                segments += 1;
            }
            scenario.add_flight(flight)?;
        }
        Ok(scenario)
    }

    /// The eight radars of [`Scenario::busy`] and [`Scenario::day`], no flights yet.
    fn busy_radars() -> Result<Self, SimError> {
        let sites = SITES
            .iter()
            .map(|&(latitude, longitude, height, period, _)| (latitude, longitude, height, period))
            .chain(BUSY_MORE_SITES);
        let mut scenario = Scenario::new();
        scenario.weather_offset_m = 120.0;
        for (index, (latitude, longitude, height, period)) in sites.enumerate() {
            scenario.add_radar(SimRadar {
                initial_azimuth_rad: index as f64 * 0.8,
                errors: BUSY_ERRORS[index],
                ..SimRadar::new(Geodetic::from_degrees(latitude, longitude, height), period)
            })?;
        }
        Ok(scenario)
    }

    /// A busy hour: eight radars around Yekaterinburg (the four standard sites, with the antennas at
    /// `0.8 * index` rad at midnight, and four more: [`BUSY_MORE_SITES`]) with the errors [`BUSY_ERRORS`],
    /// and 60 aircraft over one hour from 10:00: each flies 10 to 25 minutes at 6 to 12 km and 180 to 250 m/s,
    /// straight, a turn of up to 120 degrees, straight again, from a start drawn from `seed`; two in three have a
    /// Mode S address, all a Mode-3/A code. Needs `R >= 8, F >= 60, S >= 3` ([`super::BusyScenario`]).
    pub fn busy(seed: u64) -> Result<Self, SimError> {
        let mut scenario = Self::busy_radars()?;
        // The flights' own stream, apart from the noise's.
        let mut draws = FlightDraws::new(seed ^ 0xb05e_5eed);
        for index in 0..BUSY_AIRCRAFT {
            let start_s = TEN_OCLOCK_S + draws.uniform(0.0, 2400.0);
            let duration_s = draws.uniform(600.0, 1500.0);
            let state = draws.sector_start(start_s);
            let address = (index % 3 != 2).then_some(0x155F00 + index);
            let mut flight = Flight::new(state).with_identity(address, Some(0o2000 + index as u16));
            let turn_deg = draws.uniform(-120.0, 120.0);
            let first_s = duration_s * draws.uniform(0.3, 0.6);
            let turn_s = turn_deg.abs() / 1.5;
            flight
                .straight(first_s)?
                .turn(turn_deg.to_radians(), 1.5f64.to_radians())?
                .straight((duration_s - first_s - turn_s).max(60.0))?;
            scenario.add_flight(flight)?;
        }
        Ok(scenario)
    }
}
