//! Positions, velocities and windows in polar and Cartesian co-ordinates.

use super::scale::{binary_nm, quantise, quantise_turn, turn_deg, KNOTS_PER_NM_PER_S, METRES_PER_NAUTICAL_MILE};
use crate::uap::encode_by_bytes;
use crate::Error;

/// Polar position (I001/040 with `RHO_FRACTION_BITS` = 7, I048/040 with 8): RHO LSB 2^-bits NM, THETA LSB
/// 360/2^16 degrees clockwise from north.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct PolarPosition<const RHO_FRACTION_BITS: u32> {
    pub rho: u16,
    pub theta: u16,
}

impl<const RHO_FRACTION_BITS: u32> PolarPosition<RHO_FRACTION_BITS> {
    /// The range LSB (NM).
    pub const NM_PER_RHO: f64 = 1.0 / (1u32 << RHO_FRACTION_BITS) as f64;
    /// The azimuth is this many bits of a turn.
    pub const THETA_BITS: u32 = 16;

    pub fn from_bytes(bytes: [u8; 4]) -> Self {
        PolarPosition {
            rho: u16::from_be_bytes([bytes[0], bytes[1]]),
            theta: u16::from_be_bytes([bytes[2], bytes[3]]),
        }
    }
    pub fn to_bytes(&self) -> [u8; 4] {
        let [rho_high, rho_low] = self.rho.to_be_bytes();
        let [theta_high, theta_low] = self.theta.to_be_bytes();
        [rho_high, rho_low, theta_high, theta_low]
    }
    pub fn range_nm(&self) -> f64 {
        f64::from(self.rho) * Self::NM_PER_RHO
    }
    pub fn range_m(&self) -> f64 {
        self.range_nm() * METRES_PER_NAUTICAL_MILE
    }
    pub fn azimuth_deg(&self) -> f64 {
        turn_deg(f64::from(self.theta), Self::THETA_BITS)
    }
    /// The position quantised to the wire LSBs; the azimuth wraps through north, a range beyond the field is an
    /// error.
    pub fn from_range_azimuth(range_nm: f64, azimuth_deg: f64) -> Result<Self, Error> {
        let rho = quantise(range_nm, Self::NM_PER_RHO, 0, i64::from(u16::MAX))? as u16;
        Ok(PolarPosition {
            rho,
            theta: quantise_turn(azimuth_deg, Self::THETA_BITS)? as u16,
        })
    }
}

/// Calculated Cartesian position (I001/042 with `FRACTION_BITS` = 6, I048/042 with 7): X east, Y north, LSB
/// 2^-bits NM.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct CartesianPosition<const FRACTION_BITS: u32> {
    pub x: i16,
    pub y: i16,
}

impl<const FRACTION_BITS: u32> CartesianPosition<FRACTION_BITS> {
    const NM_PER_LSB: f64 = 1.0 / (1u32 << FRACTION_BITS) as f64;

    pub fn from_bytes(bytes: [u8; 4]) -> Self {
        CartesianPosition {
            x: i16::from_be_bytes([bytes[0], bytes[1]]),
            y: i16::from_be_bytes([bytes[2], bytes[3]]),
        }
    }
    pub fn to_bytes(&self) -> [u8; 4] {
        let [x_high, x_low] = self.x.to_be_bytes();
        let [y_high, y_low] = self.y.to_be_bytes();
        [x_high, x_low, y_high, y_low]
    }
    pub fn x_nm(&self) -> f64 {
        f64::from(self.x) * Self::NM_PER_LSB
    }
    pub fn y_nm(&self) -> f64 {
        f64::from(self.y) * Self::NM_PER_LSB
    }
    pub fn from_nm(x_nm: f64, y_nm: f64) -> Result<Self, Error> {
        let to_lsb = |nm| quantise(nm, Self::NM_PER_LSB, i64::from(i16::MIN), i64::from(i16::MAX)).map(|v| v as i16);
        Ok(CartesianPosition {
            x: to_lsb(x_nm)?,
            y: to_lsb(y_nm)?,
        })
    }
}

/// Calculated track velocity in polar co-ordinates (I001/200, I048/200): ground speed LSB 2^-14 NM/s, heading
/// LSB 360/2^16 degrees.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct PolarVelocity {
    pub ground_speed: u16,
    pub heading: u16,
}

impl PolarVelocity {
    const NM_PER_S_PER_LSB: f64 = 1.0 / 16384.0;

    pub fn from_bytes(bytes: [u8; 4]) -> Self {
        PolarVelocity {
            ground_speed: u16::from_be_bytes([bytes[0], bytes[1]]),
            heading: u16::from_be_bytes([bytes[2], bytes[3]]),
        }
    }
    pub fn to_bytes(&self) -> [u8; 4] {
        let [speed_high, speed_low] = self.ground_speed.to_be_bytes();
        let [heading_high, heading_low] = self.heading.to_be_bytes();
        [speed_high, speed_low, heading_high, heading_low]
    }
    pub fn ground_speed_nm_per_s(&self) -> f64 {
        f64::from(self.ground_speed) * Self::NM_PER_S_PER_LSB
    }
    pub fn ground_speed_kt(&self) -> f64 {
        self.ground_speed_nm_per_s() * KNOTS_PER_NM_PER_S
    }
    pub fn ground_speed_m_per_s(&self) -> f64 {
        self.ground_speed_nm_per_s() * METRES_PER_NAUTICAL_MILE
    }
    pub fn heading_deg(&self) -> f64 {
        turn_deg(f64::from(self.heading), 16)
    }
    pub fn from_speed_heading(ground_speed_kt: f64, heading_deg: f64) -> Result<Self, Error> {
        let lsb_kt = Self::NM_PER_S_PER_LSB * KNOTS_PER_NM_PER_S;
        let ground_speed = quantise(ground_speed_kt, lsb_kt, 0, i64::from(u16::MAX))? as u16;
        Ok(PolarVelocity {
            ground_speed,
            heading: quantise_turn(heading_deg, 16)? as u16,
        })
    }
}

/// I002/020 and I034/020 sector number: the eight most significant bits of the antenna azimuth.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Sector(pub u8);

impl Sector {
    pub fn from_bytes(bytes: [u8; 1]) -> Self {
        Sector(bytes[0])
    }
    pub fn to_bytes(&self) -> [u8; 1] {
        [self.0]
    }
    pub fn azimuth_deg(&self) -> f64 {
        turn_deg(f64::from(self.0), 8)
    }
    pub fn from_azimuth_deg(azimuth_deg: f64) -> Result<Self, Error> {
        Ok(Sector(quantise_turn(azimuth_deg, 8)? as u8))
    }
}

/// Polar window (I002/100 with `RHO_FRACTION_BITS` = 7, I034/100 with 8): RHO LSB 2^-bits NM, THETA LSB
/// 360/2^16 degrees.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct PolarWindow<const RHO_FRACTION_BITS: u32> {
    pub rho_start: u16,
    pub rho_end: u16,
    pub theta_start: u16,
    pub theta_end: u16,
}

impl<const RHO_FRACTION_BITS: u32> PolarWindow<RHO_FRACTION_BITS> {
    pub fn from_bytes(bytes: [u8; 8]) -> Self {
        let word = |index: usize| u16::from_be_bytes([bytes[index], bytes[index + 1]]);
        PolarWindow {
            rho_start: word(0),
            rho_end: word(2),
            theta_start: word(4),
            theta_end: word(6),
        }
    }
    pub fn rho_start_nm(&self) -> f64 {
        binary_nm(f64::from(self.rho_start), RHO_FRACTION_BITS)
    }
    pub fn rho_end_nm(&self) -> f64 {
        binary_nm(f64::from(self.rho_end), RHO_FRACTION_BITS)
    }
    pub fn to_bytes(&self) -> [u8; 8] {
        let mut bytes = [0; 8];
        for (chunk, word) in
            bytes
                .chunks_exact_mut(2)
                .zip([self.rho_start, self.rho_end, self.theta_start, self.theta_end])
        {
            chunk.copy_from_slice(&word.to_be_bytes());
        }
        bytes
    }
}

/// I002/090 and I034/090 collimation error: range LSB 1/128 NM, azimuth LSB 360/2^14 degrees.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct CollimationError {
    pub range: i8,
    pub azimuth: i8,
}

impl CollimationError {
    pub fn from_bytes(bytes: [u8; 2]) -> Self {
        CollimationError {
            range: bytes[0] as i8,
            azimuth: bytes[1] as i8,
        }
    }
    pub fn to_bytes(&self) -> [u8; 2] {
        [self.range as u8, self.azimuth as u8]
    }
    pub fn range_nm(&self) -> f64 {
        binary_nm(f64::from(self.range), 7)
    }
    pub fn azimuth_deg(&self) -> f64 {
        turn_deg(f64::from(self.azimuth), 14)
    }
}

encode_by_bytes!(
    PolarVelocity,
    PolarPosition<7>,
    PolarPosition<8>,
    CartesianPosition<6>,
    CartesianPosition<7>,
    Sector,
    PolarWindow<7>,
    PolarWindow<8>,
    CollimationError,
);
