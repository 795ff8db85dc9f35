//! The units and least significant bits of the wire, defined once, and the rounding into them.

use crate::Error;

pub const METRES_PER_NAUTICAL_MILE: f64 = 1852.0;
/// The international foot.
pub const METRES_PER_FOOT: f64 = 0.3048;
pub const SECONDS_PER_DAY: u32 = 86_400;
pub const KNOTS_PER_NM_PER_S: f64 = 3600.0;
/// Time of day LSB: 1/128 s (I001/141, I002/030, I021/071-077, I034/030, I048/140, rotation periods).
pub const TIME_TICKS_PER_SECOND: u32 = 128;
/// Time of day LSB in seconds.
pub const TIME_LSB_S: f64 = 1.0 / TIME_TICKS_PER_SECOND as f64;
/// Mode C and flight level LSB: 1/4 FL, i.e. 25 ft (I001/090, I021/145, I048/090, I048/110 height).
pub const FEET_PER_QUARTER_FLIGHT_LEVEL: f64 = 25.0;

/// An angle of `steps` in a turn of `2^bits` steps, in degrees (azimuths, headings, latitudes as fractions of a
/// turn).
pub fn turn_deg(steps: f64, bits: u32) -> f64 {
    steps * 360.0 / (1u64 << bits) as f64
}

/// A length of `steps` of `2^-fraction_bits` NM, in NM.
pub fn binary_nm(steps: f64, fraction_bits: u32) -> f64 {
    steps / (1u64 << fraction_bits) as f64
}

/// The low `bits` bits of `value` as a two's complement number.
pub(crate) fn sign_extend(value: u32, bits: u32) -> i32 {
    let unused = 32 - bits;
    ((value << unused) as i32) >> unused
}

/// `value / lsb` rounded, if it fits in `min..=max`.
pub(crate) fn quantise(value: f64, lsb: f64, min: i64, max: i64) -> Result<i64, Error> {
    let steps = libm::round(value / lsb);
    // NaN fails both comparisons.
    if steps >= min as f64 && steps <= max as f64 {
        Ok(steps as i64)
    } else {
        Err(Error::ValueOutOfRange)
    }
}

/// An angle in degrees as a fraction of the full turn in `bits` bits (wrapping through north).
pub(crate) fn quantise_turn(degrees: f64, bits: u32) -> Result<u32, Error> {
    let steps = 1u64 << bits;
    let turn = libm::round(degrees / 360.0 * steps as f64);
    if !turn.is_finite() {
        return Err(Error::ValueOutOfRange);
    }
    Ok((turn as i64).rem_euclid(steps as i64) as u32)
}

pub(crate) fn flag(set: bool, bit: u8) -> u8 {
    if set {
        bit
    } else {
        0
    }
}
