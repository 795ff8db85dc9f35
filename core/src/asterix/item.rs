//! Item values shared by several categories.
//!
//! Every value keeps the integers of the wire (so that decode then encode gives the same bytes) and converts to
//! plain units on request. Fixed-length values have `from_bytes` and `to_bytes`.

use super::uap::EncodeItem;
use super::Error;
use core::fmt;

pub const METRES_PER_NAUTICAL_MILE: f64 = 1852.0;
pub const SECONDS_PER_DAY: u32 = 86_400;
const KNOTS_PER_NM_PER_S: f64 = 3600.0;

/// Writes a fixed-length value through its `to_bytes`.
macro_rules! encode_by_bytes {
    ($($value:ty),+ $(,)?) => {$(
        impl $crate::asterix::uap::EncodeItem for $value {
            fn encoded_len(&self) -> usize {
                self.to_bytes().len()
            }
            fn encode(&self, out: &mut [u8]) {
                out.copy_from_slice(&self.to_bytes());
            }
        }
    )+};
}
pub(crate) use encode_by_bytes;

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

/// Time of day (I002/030, I034/030, I048/140): UTC, LSB 1/128 s, reset to 0 at midnight.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct TimeOfDay {
    /// 1/128 s since midnight (24 bits).
    pub raw: u32,
}

impl TimeOfDay {
    pub const TICKS_PER_SECOND: u32 = 128;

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
        let ticks = quantise(
            seconds,
            1.0 / f64::from(Self::TICKS_PER_SECOND),
            i64::MIN / 2,
            i64::MAX / 2,
        )?;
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

/// Polar position (I001/040 with `RHO_FRACTION_BITS` = 7, I048/040 with 8): RHO LSB 2^-bits NM, THETA LSB
/// 360/2^16 degrees clockwise from north.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct PolarPosition<const RHO_FRACTION_BITS: u32> {
    pub rho: u16,
    pub theta: u16,
}

impl<const RHO_FRACTION_BITS: u32> PolarPosition<RHO_FRACTION_BITS> {
    const NM_PER_RHO: f64 = 1.0 / (1u32 << RHO_FRACTION_BITS) as f64;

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
        f64::from(self.theta) * 360.0 / 65536.0
    }
    /// The position quantised to the wire LSBs; the azimuth wraps through north, a range beyond the field is an
    /// error.
    pub fn from_range_azimuth(range_nm: f64, azimuth_deg: f64) -> Result<Self, Error> {
        let rho = quantise(range_nm, Self::NM_PER_RHO, 0, i64::from(u16::MAX))? as u16;
        Ok(PolarPosition {
            rho,
            theta: quantise_turn(azimuth_deg, 16)? as u16,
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

pub(crate) fn flag(set: bool, bit: u8) -> u8 {
    if set {
        bit
    } else {
        0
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
        f64::from(self.quarters) * 25.0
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

    /// The characters in ASCII; a code outside the ICAO alphabet reads as `?`.
    pub fn ascii(&self) -> [u8; Self::LEN] {
        self.codes().map(|code| match code {
            1..=26 => b'A' + code - 1,
            32 => b' ',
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
                b' ' => 32,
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
    /// The characters without trailing spaces.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let ascii = self.ascii();
        let len = ascii.iter().rposition(|&c| c != b' ').map_or(0, |last| last + 1);
        ascii[..len]
            .iter()
            .try_for_each(|&c| fmt::Write::write_char(f, char::from(c)))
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
        f64::from(self.heading) * 360.0 / 65536.0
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

/// A sequence of 7-bit values chained by FX (I001/030, I048/030 warning codes; I001/130, I001/210, ...), as
/// checked bytes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FxSequence<'a> {
    bytes: &'a [u8],
}

impl<'a> FxSequence<'a> {
    /// `bytes` must be exactly one FX chain: every octet but the last has FX set.
    pub fn new_checked(bytes: &'a [u8]) -> Result<Self, Error> {
        match bytes.split_last() {
            Some((last, init)) if last & 1 == 0 && init.iter().all(|octet| octet & 1 != 0) => Ok(FxSequence { bytes }),
            _ => Err(Error::ValueOutOfRange),
        }
    }
    pub(crate) fn from_checked(bytes: &'a [u8]) -> Self {
        FxSequence { bytes }
    }
    pub fn bytes(&self) -> &'a [u8] {
        self.bytes
    }
    /// The 7-bit values (bits 8..2 of each octet).
    pub fn values(&self) -> impl Iterator<Item = u8> + 'a {
        self.bytes.iter().map(|octet| octet >> 1)
    }
}

impl EncodeItem for FxSequence<'_> {
    fn encoded_len(&self) -> usize {
        self.bytes.len()
    }
    fn encode(&self, out: &mut [u8]) {
        out.copy_from_slice(self.bytes);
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
        f64::from(self.0) * 360.0 / 256.0
    }
    pub fn from_azimuth_deg(azimuth_deg: f64) -> Result<Self, Error> {
        Ok(Sector(quantise_turn(azimuth_deg, 8)? as u8))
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
        f64::from(self.0) / 128.0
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
        f64::from(self.rho_start) / f64::from(1u32 << RHO_FRACTION_BITS)
    }
    pub fn rho_end_nm(&self) -> f64 {
        f64::from(self.rho_end) / f64::from(1u32 << RHO_FRACTION_BITS)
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
        f64::from(self.range) / 128.0
    }
    pub fn azimuth_deg(&self) -> f64 {
        f64::from(self.azimuth) * 360.0 / 16384.0
    }
}

/// A repetitive item (REP, then REP elements of `N` octets), as checked bytes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Repetitive<'a, const N: usize> {
    bytes: &'a [u8],
}

impl<'a, const N: usize> Repetitive<'a, N> {
    /// `bytes` must be the whole item: REP, then REP elements.
    pub fn new_checked(bytes: &'a [u8]) -> Result<Self, Error> {
        match bytes.split_first() {
            Some((&count, elements)) if elements.len() == usize::from(count) * N => Ok(Repetitive { bytes }),
            _ => Err(Error::ValueOutOfRange),
        }
    }
    pub(crate) fn from_checked(bytes: &'a [u8]) -> Self {
        Repetitive { bytes }
    }
    pub fn bytes(&self) -> &'a [u8] {
        self.bytes
    }
    /// REP.
    pub fn len(&self) -> usize {
        self.bytes.len() / N
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// The elements' bytes, to be read by the element type's `from_bytes`.
    pub fn elements(&self) -> impl Iterator<Item = [u8; N]> + 'a {
        let elements = self.bytes.get(1..).unwrap_or_default().chunks_exact(N);
        elements.map(|element| core::array::from_fn(|index| element[index]))
    }
}

impl<const N: usize> EncodeItem for Repetitive<'_, N> {
    fn encoded_len(&self) -> usize {
        self.bytes.len()
    }
    fn encode(&self, out: &mut [u8]) {
        out.copy_from_slice(self.bytes);
    }
}

/// An extended item of at most `N` octets chained by FX, as on the wire (FX bits included).
///
/// An extension that is not sent reads as all zero bits, which every edition defines as the default.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Extended<const N: usize> {
    octets: [u8; N],
    len: u8,
}

impl<const N: usize> Extended<N> {
    /// From the checked bytes of the item (1 to `N` octets).
    pub(crate) fn from_checked(bytes: &[u8]) -> Self {
        let mut octets = [0; N];
        let len = bytes.len().min(N);
        octets[..len].copy_from_slice(&bytes[..len]);
        Extended { octets, len: len as u8 }
    }

    /// From the octets' data bits (bit 1 of each is replaced by FX); at least 1 and at most `N` octets.
    pub fn new(octets: &[u8]) -> Result<Self, Error> {
        if octets.is_empty() || octets.len() > N {
            return Err(Error::ValueOutOfRange);
        }
        let mut extended = Extended::from_checked(octets);
        let last = octets.len() - 1;
        for (index, octet) in extended.octets[..octets.len()].iter_mut().enumerate() {
            *octet = (*octet & !1) | u8::from(index < last);
        }
        Ok(extended)
    }

    /// The octets sent, FX bits included.
    pub fn octets(&self) -> &[u8] {
        &self.octets[..usize::from(self.len)]
    }

    /// Octet `index` (0 = the first), 0 if that extension was not sent.
    pub fn octet(&self, index: usize) -> u8 {
        if index < usize::from(self.len) {
            self.octets[index]
        } else {
            0
        }
    }

    /// The field of octet `index` under `mask`, shifted down to bit 0.
    pub fn field(&self, index: usize, mask: u8) -> u8 {
        (self.octet(index) & mask)
            .checked_shr(mask.trailing_zeros())
            .unwrap_or(0)
    }
}

impl<const N: usize> EncodeItem for Extended<N> {
    fn encoded_len(&self) -> usize {
        usize::from(self.len)
    }
    fn encode(&self, out: &mut [u8]) {
        out.copy_from_slice(self.octets());
    }
}

encode_by_bytes!(
    DataSource,
    TimeOfDay,
    TruncatedTimeOfDay,
    OctalCode,
    FlightLevel,
    AircraftAddress,
    Callsign,
    PolarVelocity,
    PolarPosition<7>,
    PolarPosition<8>,
    CartesianPosition<6>,
    CartesianPosition<7>,
    Sector,
    RotationPeriod,
    PolarWindow<7>,
    PolarWindow<8>,
    CollimationError,
);
