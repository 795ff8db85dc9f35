//! Quantisation to the least significant bits of ASTERIX CAT048 (the same LSBs as CAT001/CAT034 where those carry
//! the field): what a real feed can deliver, so simulated plots are no finer than recorded ones.

use core::f64::consts::PI;

pub use crate::asterix::item::METRES_PER_NAUTICAL_MILE;
/// I048/140 time of day LSB: 1/128 s.
pub use crate::asterix::item::TIME_LSB_S;
use crate::asterix::item::{FEET_PER_QUARTER_FLIGHT_LEVEL, METRES_PER_FOOT};
use crate::asterix::PolarPosition;

/// Steps of the I048/040 azimuth in a turn.
const AZIMUTH_STEPS: f64 = (1u32 << PolarPosition::<8>::THETA_BITS) as f64;
/// I048/040 slant range LSB: 1/256 NM (about 7.23 m).
pub const RANGE_LSB_M: f64 = METRES_PER_NAUTICAL_MILE * PolarPosition::<8>::NM_PER_RHO;
/// I048/040 azimuth LSB: 360/2^16 degrees (about 9.59e-5 rad).
pub const AZIMUTH_LSB_RAD: f64 = 2.0 * PI / AZIMUTH_STEPS;
/// I048/090 flight level LSB: 1/4 FL = 25 ft = 7.62 m.
pub const ALTITUDE_LSB_M: f64 = FEET_PER_QUARTER_FLIGHT_LEVEL * METRES_PER_FOOT;

/// The nearest multiple of `lsb`.
fn to_lsb(value: f64, lsb: f64) -> f64 {
    libm::round(value / lsb) * lsb
}

/// Slant range to the nearest 1/256 NM.
pub fn range_m(range_m: f64) -> f64 {
    to_lsb(range_m, RANGE_LSB_M)
}

/// Azimuth to the nearest 360/2^16 degrees, in [0, 2 pi) (a value that rounds up to 2 pi becomes 0, as the 16-bit
/// field wraps).
pub fn azimuth_rad(azimuth_rad: f64) -> f64 {
    let counts = libm::round(crate::math::wrap_two_pi(azimuth_rad) / AZIMUTH_LSB_RAD) % AZIMUTH_STEPS;
    counts * AZIMUTH_LSB_RAD
}

/// Altitude (pressure altitude for Mode C) to the nearest 25 ft.
pub fn altitude_m(altitude_m: f64) -> f64 {
    to_lsb(altitude_m, ALTITUDE_LSB_M)
}

/// Time of day to the nearest 1/128 s.
pub fn time_s(time_s: f64) -> f64 {
    to_lsb(time_s, TIME_LSB_S)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_and_rounding() {
        assert!((RANGE_LSB_M - 7.234_375).abs() < 1e-12);
        assert!((ALTITUDE_LSB_M - 7.62).abs() < 1e-12);
        assert_eq!(range_m(100.0 * RANGE_LSB_M + 0.49 * RANGE_LSB_M), 100.0 * RANGE_LSB_M);
        assert_eq!(range_m(100.0 * RANGE_LSB_M + 0.51 * RANGE_LSB_M), 101.0 * RANGE_LSB_M);
        assert_eq!(time_s(10.0 + 0.6 / 128.0), 10.0 + 1.0 / 128.0);
        assert_eq!(altitude_m(3.7), 0.0);
        assert_eq!(altitude_m(3.9), ALTITUDE_LSB_M);
        // Just below north rounds to north, which the 16-bit field writes as 0.
        assert_eq!(azimuth_rad(2.0 * PI - 0.2 * AZIMUTH_LSB_RAD), 0.0);
        assert_eq!(azimuth_rad(-0.2 * AZIMUTH_LSB_RAD), 0.0);
        assert!((azimuth_rad(1.0) - 1.0).abs() <= 0.5 * AZIMUTH_LSB_RAD);
    }
}
