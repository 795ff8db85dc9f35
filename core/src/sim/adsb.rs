//! An ADS-B ground station: the GNSS positions equipped aircraft broadcast, as a position reference hears them.
//!
//! Each equipped aircraft reports every `period_s`, at a phase of its own, its true position plus independent
//! Gaussian noise per horizontal axis (east, north) and in height above the ellipsoid. A fraction of reports is
//! bad, as from a transponder with a faulty position source: moved horizontally by `bad_offset_m` in a random
//! direction. Times of applicability are exact (an ADS-B position carries its own time), quantised like the
//! radars' plots when the scenario quantises.

use core::f64::consts::PI;

use nalgebra::Vector3;
use rand_core::RngCore;
use rand_distr::{Distribution, StandardNormal, StandardUniform};

use super::{quantise, Scenario, SimError};
use crate::geo::{Geodetic, LocalFrame};
use crate::math::{cos, sin};

/// I021/140 geometric height LSB (6.25 ft).
const HEIGHT_LSB_M: f64 = azbias_asterix::cat021::GeometricHeight::FEET_PER_LSB * crate::plot::METRES_PER_FOOT;

/// What an ADS-B ground station receives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdsbStation {
    /// Interval between two position reports of one aircraft (s).
    pub period_s: f64,
    /// Fraction of the aircraft with a Mode S address that broadcast positions, in [0, 1]; which ones is a
    /// function of the address, so the same aircraft are equipped whatever the rest of the scenario.
    pub equipped_fraction: f64,
    /// Position noise, 1-sigma per horizontal axis (m).
    pub horizontal_sigma_m: f64,
    /// Height noise, 1-sigma (m).
    pub vertical_sigma_m: f64,
    /// Fraction of reports with a wrong position, in [0, 1].
    pub bad_fraction: f64,
    /// How far a bad report is from the truth, horizontally (m).
    pub bad_offset_m: f64,
    /// Navigation integrity category (I021/090) every report declares.
    pub nic: u8,
    /// Navigation accuracy category for position (I021/090) every report declares.
    pub nacp: u8,
}

impl Default for AdsbStation {
    fn default() -> Self {
        AdsbStation {
            period_s: 1.0,
            equipped_fraction: 1.0,
            horizontal_sigma_m: 10.0,
            vertical_sigma_m: 15.0,
            bad_fraction: 0.0,
            bad_offset_m: 2000.0,
            nic: 8,
            nacp: 9,
        }
    }
}

impl AdsbStation {
    fn is_valid(&self) -> bool {
        let fraction = |value: f64| (0.0..=1.0).contains(&value);
        self.period_s > 0.0
            && self.period_s.is_finite()
            && fraction(self.equipped_fraction)
            && fraction(self.bad_fraction)
            && self.horizontal_sigma_m >= 0.0
            && self.horizontal_sigma_m.is_finite()
            && self.vertical_sigma_m >= 0.0
            && self.vertical_sigma_m.is_finite()
            && self.bad_offset_m.is_finite()
    }

    /// Whether the aircraft with this address broadcasts: a hash of the address, uniform in [0, 1), below the
    /// equipped fraction.
    pub fn equips(&self, address: u32) -> bool {
        unit_hash(address) < self.equipped_fraction
    }
}

/// A number in [0, 1) that looks random in `address` (Knuth's multiplicative hash, top 24 bits).
fn unit_hash(address: u32) -> f64 {
    f64::from(address.wrapping_mul(2_654_435_761) >> 8) / f64::from(1u32 << 24)
}

/// One position report with its truth.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdsbReport {
    /// Index of the flight in the scenario.
    pub aircraft: usize,
    /// The 24-bit ICAO address.
    pub address: u32,
    /// Time of applicability of the position (s of day).
    pub time_s: f64,
    /// The reported position; height above the WGS-84 ellipsoid.
    pub position: Geodetic,
    pub true_position_ecef: Vector3<f64>,
    pub nic: u8,
    pub nacp: u8,
    /// Whether this report's position was made wrong on purpose.
    pub bad: bool,
}

impl<const R: usize, const F: usize, const S: usize> Scenario<R, F, S> {
    /// Simulate what `station` receives over the scenario's window and hand the reports to `emit` in time order.
    /// Returns how many were emitted.
    pub fn run_adsb<G, C>(&self, station: &AdsbStation, rng: &mut G, mut emit: C) -> Result<usize, SimError>
    where
        G: RngCore + ?Sized,
        C: FnMut(AdsbReport),
    {
        if !station.is_valid() {
            return Err(SimError::InvalidStation);
        }
        let (window_start, window_end) = self.window();
        if !(window_start.is_finite() && window_end.is_finite()) {
            return Ok(0);
        }
        // The equipped flights in the order of their phase within a period, so that reports come out in time
        // order tick by tick.
        let mut equipped: heapless::Vec<(f64, usize, u32), F> = heapless::Vec::new();
        for (index, flight) in self.flights().iter().enumerate() {
            if let Some(address) = flight.mode_s_address.filter(|address| station.equips(*address)) {
                // Cannot fail: at most one entry per flight.
                let _ = equipped.push((unit_hash(address.rotate_left(16)), index, address));
            }
        }
        equipped.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));

        let mut emitted = 0;
        let ticks = libm::ceil((window_end - window_start) / station.period_s) as u64;
        for tick in 0..=ticks {
            for &(phase, index, address) in equipped.iter() {
                let time_s = window_start + (tick as f64 + phase) * station.period_s;
                let flight = &self.flights()[index];
                if time_s > window_end || time_s < flight.start_s() || time_s > flight.end_s() {
                    continue;
                }
                let time_s = if self.quantise {
                    quantise::time_s(time_s)
                } else {
                    time_s
                };
                emit(self.adsb_report(station, index, address, time_s, rng));
                emitted += 1;
            }
        }
        Ok(emitted)
    }

    fn adsb_report<G: RngCore + ?Sized>(
        &self,
        station: &AdsbStation,
        aircraft: usize,
        address: u32,
        time_s: f64,
        rng: &mut G,
    ) -> AdsbReport {
        let true_position_ecef = self.flights()[aircraft].position_ecef(time_s);
        let mut gaussian = || -> f64 { StandardNormal.sample(rng) };
        let mut noise = Vector3::new(
            station.horizontal_sigma_m * gaussian(),
            station.horizontal_sigma_m * gaussian(),
            station.vertical_sigma_m * gaussian(),
        );
        // Both draws are made for every report, so that the bad fraction changes which reports are bad and
        // nothing else: the same seed gives the same noise with and without bad reports.
        let draw: f64 = StandardUniform.sample(rng);
        let turn: f64 = StandardUniform.sample(rng);
        let bad = draw < station.bad_fraction;
        if bad {
            let direction = 2.0 * PI * turn;
            noise += Vector3::new(sin(direction), cos(direction), 0.0) * station.bad_offset_m;
        }
        let at_truth = LocalFrame::at(Geodetic::from_ecef(&true_position_ecef));
        let mut position = Geodetic::from_ecef(&at_truth.ecef_from_enu(&noise));
        if self.quantise {
            position.height_m = libm::round(position.height_m / HEIGHT_LSB_M) * HEIGHT_LSB_M;
        }
        AdsbReport {
            aircraft,
            address,
            time_s,
            position,
            true_position_ecef,
            nic: station.nic,
            nacp: station.nacp,
            bad,
        }
    }
}
