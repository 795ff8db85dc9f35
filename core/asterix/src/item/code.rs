//! Identities: data sources, Mode-3/A and Mode-2 codes, Mode C flight levels, Mode S addresses, callsigns.

use super::scale::{flag, quantise, sign_extend, FEET_PER_QUARTER_FLIGHT_LEVEL};
use crate::uap::encode_by_bytes;
use crate::Error;
use core::fmt;

/// Data source identifier (I001/010, I002/010, I034/010, I048/010).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct DataSource {
    /// System area code.
    pub sac: u8,
    /// System identification code.
    pub sic: u8,
}

impl DataSource {
    pub fn from_bytes(bytes: [u8; 2]) -> Self {
        DataSource {
            sac: bytes[0],
            sic: bytes[1],
        }
    }
    pub fn to_bytes(&self) -> [u8; 2] {
        [self.sac, self.sic]
    }
}

const V_BIT: u8 = 0x80;
const G_BIT: u8 = 0x40;
const L_BIT: u8 = 0x20;

/// A Mode-3/A or Mode-2 code in octal representation (I001/050, I001/070, I048/050, I048/070).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct OctalCode {
    /// The 12-bit code: four octal digits A B C D, A in the top three bits.
    pub code: u16,
    /// V: the code was not validated.
    pub not_validated: bool,
    /// G: garbled code (for Mode S: an error correction was attempted).
    pub garbled: bool,
    /// L: not the code of this scan's reply (smoothed by a tracker, or not extracted during the last scan).
    pub not_from_reply: bool,
}

impl OctalCode {
    pub const CODE_MASK: u16 = 0x0fff;

    pub fn from_bytes(bytes: [u8; 2]) -> Self {
        OctalCode {
            code: u16::from_be_bytes(bytes) & Self::CODE_MASK,
            not_validated: bytes[0] & V_BIT != 0,
            garbled: bytes[0] & G_BIT != 0,
            not_from_reply: bytes[0] & L_BIT != 0,
        }
    }
    pub fn to_bytes(&self) -> [u8; 2] {
        let [high, low] = (self.code & Self::CODE_MASK).to_be_bytes();
        let flags = flag(self.not_validated, V_BIT) | flag(self.garbled, G_BIT) | flag(self.not_from_reply, L_BIT);
        [high | flags, low]
    }
    /// A validated code from the reply, from its octal digits as written (e.g. `0o7000`).
    pub fn new(code: u16) -> Self {
        OctalCode {
            code: code & Self::CODE_MASK,
            not_validated: false,
            garbled: false,
            not_from_reply: false,
        }
    }
}

impl fmt::Display for OctalCode {
    /// The four octal digits, as a controller reads them (e.g. `7000`).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:04o}", self.code)
    }
}

/// Flight level in binary (I001/090 Mode-C code, I048/090): 14-bit two's complement, LSB 1/4 FL.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct FlightLevel {
    /// Quarter flight levels (25 ft), in -8192..=8191.
    pub quarters: i16,
    pub not_validated: bool,
    pub garbled: bool,
}

impl FlightLevel {
    const BITS: u32 = 14;

    pub fn from_bytes(bytes: [u8; 2]) -> Self {
        FlightLevel {
            quarters: sign_extend(u32::from(u16::from_be_bytes(bytes)), Self::BITS) as i16,
            not_validated: bytes[0] & V_BIT != 0,
            garbled: bytes[0] & G_BIT != 0,
        }
    }
    pub fn to_bytes(&self) -> [u8; 2] {
        let [high, low] = ((self.quarters as u16) & 0x3fff).to_be_bytes();
        [high | flag(self.not_validated, V_BIT) | flag(self.garbled, G_BIT), low]
    }
    /// Flight level (hundreds of feet).
    pub fn flight_level(&self) -> f64 {
        f64::from(self.quarters) / 4.0
    }
    pub fn feet(&self) -> f64 {
        f64::from(self.quarters) * FEET_PER_QUARTER_FLIGHT_LEVEL
    }
    /// A validated flight level, quantised to 1/4 FL.
    pub fn from_flight_level(flight_level: f64) -> Result<Self, Error> {
        let limit = 1 << (Self::BITS - 1);
        let quarters = quantise(flight_level, 0.25, -limit, limit - 1)? as i16;
        Ok(FlightLevel {
            quarters,
            not_validated: false,
            garbled: false,
        })
    }
}

/// Mode S 24-bit aircraft address (I048/220).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct AircraftAddress(pub u32);

impl AircraftAddress {
    pub fn from_bytes(bytes: [u8; 3]) -> Self {
        AircraftAddress(u32::from_be_bytes([0, bytes[0], bytes[1], bytes[2]]))
    }
    pub fn to_bytes(&self) -> [u8; 3] {
        let [_, high, middle, low] = self.0.to_be_bytes();
        [high, middle, low]
    }
}

impl fmt::Display for AircraftAddress {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:06X}", self.0 & 0x00ff_ffff)
    }
}

/// Aircraft identification (I048/240): 8 characters of the ICAO 6-bit alphabet, kept as the 6 wire bytes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Callsign {
    pub packed: [u8; 6],
}

impl Callsign {
    pub const LEN: usize = 8;
    /// The 6-bit code of a space.
    const SPACE: u8 = 32;
    /// The code some transponders and radars pad with instead of a space.
    const NUL_PADDING: u8 = 0;

    pub fn from_bytes(bytes: [u8; 6]) -> Self {
        Callsign { packed: bytes }
    }
    pub fn to_bytes(&self) -> [u8; 6] {
        self.packed
    }

    /// The 8 six-bit codes.
    fn codes(&self) -> [u8; Self::LEN] {
        let bits = self.packed.iter().fold(0u64, |bits, &byte| bits << 8 | u64::from(byte));
        core::array::from_fn(|index| (bits >> (42 - 6 * index)) as u8 & 0x3f)
    }

    /// The characters in ASCII; a code outside the ICAO alphabet reads as `?`. Code 0 reads as a space: several
    /// radars pad I048/240 with it (Wireshark shows those callsigns without the padding too).
    pub fn ascii(&self) -> [u8; Self::LEN] {
        self.codes().map(|code| match code {
            1..=26 => b'A' + code - 1,
            Self::NUL_PADDING | Self::SPACE => b' ',
            48..=57 => code,
            _ => b'?',
        })
    }

    /// Up to 8 characters of A-Z, 0-9 and space (padded with spaces on the right).
    pub fn new(text: &str) -> Result<Self, Error> {
        if text.len() > Self::LEN {
            return Err(Error::ValueOutOfRange);
        }
        let mut bits = 0u64;
        for index in 0..Self::LEN {
            let code = match text.as_bytes().get(index).copied().unwrap_or(b' ') {
                letter @ b'A'..=b'Z' => letter - b'A' + 1,
                b' ' => Self::SPACE,
                digit @ b'0'..=b'9' => digit,
                _ => return Err(Error::ValueOutOfRange),
            };
            bits = bits << 6 | u64::from(code);
        }
        let bytes = bits.to_be_bytes();
        Ok(Callsign {
            packed: [bytes[2], bytes[3], bytes[4], bytes[5], bytes[6], bytes[7]],
        })
    }
}

impl fmt::Display for Callsign {
    /// The characters without leading or trailing spaces (padding).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let ascii = self.ascii();
        let text = ascii.trim_ascii();
        text.iter().try_for_each(|&c| fmt::Write::write_char(f, char::from(c)))
    }
}

encode_by_bytes!(DataSource, OctalCode, FlightLevel, AircraftAddress, Callsign);
