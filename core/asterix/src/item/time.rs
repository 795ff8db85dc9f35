//! Times of day and periods, LSB 1/128 s.

use super::scale::{quantise, SECONDS_PER_DAY, TIME_LSB_S, TIME_TICKS_PER_SECOND};
use crate::uap::encode_by_bytes;
use crate::Error;

/// Time of day (I002/030, I034/030, I048/140): UTC, LSB 1/128 s, reset to 0 at midnight.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct TimeOfDay {
    /// 1/128 s since midnight (24 bits).
    pub raw: u32,
}

impl TimeOfDay {
    pub const TICKS_PER_SECOND: u32 = TIME_TICKS_PER_SECOND;

    pub fn from_bytes(bytes: [u8; 3]) -> Self {
        TimeOfDay {
            raw: u32::from_be_bytes([0, bytes[0], bytes[1], bytes[2]]),
        }
    }
    pub fn to_bytes(&self) -> [u8; 3] {
        let [_, high, middle, low] = self.raw.to_be_bytes();
        [high, middle, low]
    }
    pub fn seconds(&self) -> f64 {
        f64::from(self.raw) / f64::from(Self::TICKS_PER_SECOND)
    }
    /// The time of day of `seconds` since midnight, rounded to the LSB and brought into one day.
    pub fn from_seconds(seconds: f64) -> Result<Self, Error> {
        let ticks_per_day = i64::from(SECONDS_PER_DAY * Self::TICKS_PER_SECOND);
        let ticks = quantise(seconds, TIME_LSB_S, i64::MIN / 2, i64::MAX / 2)?;
        Ok(TimeOfDay {
            raw: ticks.rem_euclid(ticks_per_day) as u32,
        })
    }
}

/// Truncated time of day (I001/141): the low 16 bits of the time of day in 1/128 s, so it repeats every 512 s.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct TruncatedTimeOfDay {
    pub raw: u16,
}

impl TruncatedTimeOfDay {
    pub fn from_bytes(bytes: [u8; 2]) -> Self {
        TruncatedTimeOfDay {
            raw: u16::from_be_bytes(bytes),
        }
    }
    pub fn to_bytes(&self) -> [u8; 2] {
        self.raw.to_be_bytes()
    }
    /// The time of day with these low bits that is closest to `reference` (e.g. the time of the last CAT002
    /// north marker, or the clock of the recording), within 256 s of it.
    pub fn resolve(&self, reference: TimeOfDay) -> TimeOfDay {
        let reference_ticks = i64::from(reference.raw);
        let offset = i64::from(self.raw.wrapping_sub(reference.raw as u16) as i16);
        let ticks_per_day = i64::from(SECONDS_PER_DAY * TimeOfDay::TICKS_PER_SECOND);
        TimeOfDay {
            raw: (reference_ticks + offset).rem_euclid(ticks_per_day) as u32,
        }
    }
}

/// I002/041 and I034/041 antenna rotation period, LSB 1/128 s.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct RotationPeriod(pub u16);

impl RotationPeriod {
    pub fn from_bytes(bytes: [u8; 2]) -> Self {
        RotationPeriod(u16::from_be_bytes(bytes))
    }
    pub fn to_bytes(&self) -> [u8; 2] {
        self.0.to_be_bytes()
    }
    pub fn seconds(&self) -> f64 {
        f64::from(self.0) * TIME_LSB_S
    }
}

encode_by_bytes!(TimeOfDay, TruncatedTimeOfDay, RotationPeriod);
