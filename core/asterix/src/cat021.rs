//! CAT021 ADS-B target reports, UAP of editions 2.1 to 2.6 (the same 49 FRNs in all of them).
//!
//! The items a reference position needs have typed values: source, times of applicability and of reception,
//! WGS-84 position (normal and high resolution), geometric height, flight level, the 24-bit address, the
//! callsign, the quality indicators (NUCp/NIC, NACp, SIL, ...), the MOPS version, speeds, heading and vertical
//! rates. Every other item is walked by its structure and kept as checked bytes. Layouts and LSBs are those of
//! the EUROCONTROL specification (Part 12, edition 2.6), as published in zoranbosnjak/asterix-specs.

use super::cat048::{BdsRegister, BdsRegisters, TrackNumber};
use super::item::{
    quantise, sign_extend, turn_deg, AircraftAddress, Callsign, DataSource, Extended, OctalCode, TimeOfDay,
    METRES_PER_FOOT,
};
use super::uap::{data, encode_by_bytes, special, typed_record, EncodeItem, Format, ItemId, Uap};
use super::Error;

pub const CATEGORY: u8 = 21;

/// Subfields of I021/110 trajectory intent: TIS (extended), TID (REP x 15 octets).
const TRAJECTORY_INTENT: &[Option<Format>] = &[
    Some(Format::Extended { max_octets: 0 }),
    Some(Format::Repetitive { element_len: 15 }),
];
/// Subfields of I021/220 met information: wind speed, wind direction, temperature (2 octets each), turbulence.
const MET_INFORMATION: &[Option<Format>] = &[
    Some(Format::Fixed(2)),
    Some(Format::Fixed(2)),
    Some(Format::Fixed(2)),
    Some(Format::Fixed(1)),
];
/// Subfields of I021/295 data ages: 23 ages of one octet each (AOS, TRD, M3A, QI, TI1, MAM, GH, FL, SAL, FSA, AS,
/// TAS, MH, BVR, GVR, GV, TAR, TI2, TS, MET, ROA, ARA, SCC).
const DATA_AGES: &[Option<Format>] = &[Some(Format::Fixed(1)); 23];

/// The UAP, FRN 1 to 49 (43 to 47 spare).
pub static UAP: Uap = Uap {
    category: CATEGORY,
    items: &[
        data(10, Format::Fixed(2)),
        data(
            40,
            Format::Extended {
                max_octets: TargetDescriptor::MAX_OCTETS as u8,
            },
        ),
        data(161, Format::Fixed(2)),
        data(15, Format::Fixed(1)),
        data(71, Format::Fixed(3)),
        data(130, Format::Fixed(6)),
        data(131, Format::Fixed(8)),
        data(72, Format::Fixed(3)),
        data(150, Format::Fixed(2)),
        data(151, Format::Fixed(2)),
        data(80, Format::Fixed(3)),
        data(73, Format::Fixed(3)),
        data(74, Format::Fixed(4)),
        data(75, Format::Fixed(3)),
        data(76, Format::Fixed(4)),
        data(140, Format::Fixed(2)),
        data(
            90,
            Format::Extended {
                max_octets: QualityIndicators::MAX_OCTETS as u8,
            },
        ),
        data(210, Format::Fixed(1)),
        data(70, Format::Fixed(2)),
        data(230, Format::Fixed(2)),
        data(145, Format::Fixed(2)),
        data(152, Format::Fixed(2)),
        data(200, Format::Fixed(1)),
        data(155, Format::Fixed(2)),
        data(157, Format::Fixed(2)),
        data(160, Format::Fixed(4)),
        data(165, Format::Fixed(2)),
        data(77, Format::Fixed(3)),
        data(170, Format::Fixed(6)),
        data(20, Format::Fixed(1)),
        data(220, Format::Compound(MET_INFORMATION)),
        data(146, Format::Fixed(2)),
        data(148, Format::Fixed(2)),
        data(110, Format::Compound(TRAJECTORY_INTENT)),
        data(16, Format::Fixed(1)),
        data(8, Format::Fixed(1)),
        // Edition 2.1 ends the second octet without FX, later ones with it: sized by the FX chain.
        data(271, Format::Extended { max_octets: 0 }),
        data(132, Format::Fixed(1)),
        data(
            250,
            Format::Repetitive {
                element_len: BdsRegister::LEN as u8,
            },
        ),
        data(260, Format::Fixed(7)),
        data(400, Format::Fixed(1)),
        data(295, Format::Compound(DATA_AGES)),
        None,
        None,
        None,
        None,
        None,
        special(ItemId::ReservedExpansion, Format::Explicit),
        special(ItemId::SpecialPurpose, Format::Explicit),
    ],
};

typed_record! {
    category: CATEGORY, uap: UAP;
    /// I021/010 data source identifier.
    1 data_source: DataSource = fixed;
    /// I021/040 target report descriptor.
    2 target_descriptor: TargetDescriptor = view;
    /// I021/161 track number (12 bits).
    3 track_number: TrackNumber = fixed;
    /// I021/015 service identification.
    4 service_identification: [u8; 1] = array;
    /// I021/071 time of applicability for position.
    5 time_of_applicability_position: TimeOfDay = fixed;
    /// I021/130 position in WGS-84 co-ordinates (LSB 180/2^23 degrees).
    6 position: WgsPosition = fixed;
    /// I021/131 high-resolution position in WGS-84 co-ordinates (LSB 180/2^30 degrees).
    7 high_resolution_position: HighResolutionPosition = fixed;
    /// I021/072 time of applicability for velocity.
    8 time_of_applicability_velocity: TimeOfDay = fixed;
    /// I021/150 air speed (IAS or Mach).
    9 air_speed: AirSpeed = fixed;
    /// I021/151 true airspeed.
    10 true_airspeed: TrueAirspeed = fixed;
    /// I021/080 target address (24 bits).
    11 target_address: AircraftAddress = fixed;
    /// I021/073 time of message reception for position.
    12 time_of_reception_position: TimeOfDay = fixed;
    /// I021/074 time of message reception of position, high precision.
    13 time_of_reception_position_high_precision: HighPrecisionTime = fixed;
    /// I021/075 time of message reception for velocity.
    14 time_of_reception_velocity: TimeOfDay = fixed;
    /// I021/076 time of message reception of velocity, high precision.
    15 time_of_reception_velocity_high_precision: HighPrecisionTime = fixed;
    /// I021/140 geometric height (above the WGS-84 ellipsoid).
    16 geometric_height: GeometricHeight = fixed;
    /// I021/090 quality indicators.
    17 quality_indicators: QualityIndicators = view;
    /// I021/210 MOPS version.
    18 mops_version: MopsVersion = fixed;
    /// I021/070 Mode-3/A code (the four top bits are spare).
    19 mode3a: OctalCode = fixed;
    /// I021/230 roll angle (bits as sent).
    20 roll_angle: [u8; 2] = array;
    /// I021/145 flight level.
    21 flight_level: FlightLevel = fixed;
    /// I021/152 magnetic heading.
    22 magnetic_heading: MagneticHeading = fixed;
    /// I021/200 target status (bits as sent).
    23 target_status: [u8; 1] = array;
    /// I021/155 barometric vertical rate.
    24 barometric_vertical_rate: VerticalRate = fixed;
    /// I021/157 geometric vertical rate.
    25 geometric_vertical_rate: VerticalRate = fixed;
    /// I021/160 airborne ground vector (bits as sent).
    26 ground_vector: [u8; 4] = array;
    /// I021/165 track angle rate (bits as sent).
    27 track_angle_rate: [u8; 2] = array;
    /// I021/077 time of ASTERIX report transmission.
    28 time_of_report_transmission: TimeOfDay = fixed;
    /// I021/170 target identification.
    29 target_identification: Callsign = fixed;
    /// I021/020 emitter category.
    30 emitter_category: [u8; 1] = array;
    /// I021/220 met information: the whole compound item.
    31 met_information: &'a [u8] = bytes;
    /// I021/146 selected altitude (bits as sent).
    32 selected_altitude: [u8; 2] = array;
    /// I021/148 final state selected altitude (bits as sent).
    33 final_state_selected_altitude: [u8; 2] = array;
    /// I021/110 trajectory intent: the whole compound item.
    34 trajectory_intent: &'a [u8] = bytes;
    /// I021/016 service management.
    35 service_management: [u8; 1] = array;
    /// I021/008 aircraft operational status.
    36 operational_status: [u8; 1] = array;
    /// I021/271 surface capabilities and characteristics: the whole extended item.
    37 surface_capabilities: &'a [u8] = bytes;
    /// I021/132 message amplitude (dBm, two's complement).
    38 message_amplitude: [u8; 1] = array;
    /// I021/250 Mode S MB data; read each with `BdsRegister::from_bytes`.
    39 bds_registers: BdsRegisters<'a> = view;
    /// I021/260 ACAS resolution advisory report (bits as sent).
    40 acas_advisory: [u8; 7] = array;
    /// I021/400 receiver ID.
    41 receiver_id: [u8; 1] = array;
    /// I021/295 data ages: the whole compound item.
    42 data_ages: &'a [u8] = bytes;
    /// Reserved expansion field: the whole item, LEN octet included.
    48 reserved_expansion: &'a [u8] = bytes;
    /// Special purpose field: the whole item, LEN octet included.
    49 special_purpose: &'a [u8] = bytes;
}

/// I021/040 target report descriptor: the first octet and up to four extensions (edition 2.6).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct TargetDescriptor(pub Extended<{ TargetDescriptor::MAX_OCTETS }>);

impl TargetDescriptor {
    pub const MAX_OCTETS: usize = 5;

    fn from_checked(bytes: &[u8]) -> Self {
        TargetDescriptor(Extended::from_checked(bytes))
    }
    /// ATP address type: 0 24-bit ICAO address, 1 duplicate address, 2 surface vehicle, 3 anonymous.
    pub fn address_type(&self) -> u8 {
        self.0.field(0, 0xe0)
    }
    /// ARC altitude reporting capability: 0 25 ft, 1 100 ft, 2 unknown, 3 invalid.
    pub fn altitude_reporting(&self) -> u8 {
        self.0.field(0, 0x18)
    }
    /// SIM: a simulated target report.
    pub fn simulated(&self) -> bool {
        self.0.field(1, 0x20) != 0
    }
    /// TST: a test target.
    pub fn test_target(&self) -> bool {
        self.0.field(1, 0x10) != 0
    }
    /// GBS: the ground bit is set (the aircraft reports being on the ground).
    pub fn on_ground(&self) -> bool {
        self.0.field(1, 0x40) != 0
    }
}

/// I021/090 quality indicators: the first octet and up to three extensions.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct QualityIndicators(pub Extended<{ QualityIndicators::MAX_OCTETS }>);

impl QualityIndicators {
    pub const MAX_OCTETS: usize = 4;

    fn from_checked(bytes: &[u8]) -> Self {
        QualityIndicators(Extended::from_checked(bytes))
    }
    /// NUCr or NACv: velocity uncertainty or accuracy category.
    pub fn nac_velocity(&self) -> u8 {
        self.0.field(0, 0xe0)
    }
    /// NUCp (MOPS version 0) or NIC (versions 1 and 2): position uncertainty or integrity category.
    pub fn nic(&self) -> u8 {
        self.0.field(0, 0x1e)
    }
    /// NIC for barometric altitude (first extension; 0 when not sent).
    pub fn nic_baro(&self) -> u8 {
        self.0.field(1, 0x80)
    }
    /// SIL: surveillance (version 1) or source (version 2) integrity level (first extension).
    pub fn sil(&self) -> u8 {
        self.0.field(1, 0x60)
    }
    /// NACp: navigation accuracy category for position (first extension; `None` when not sent, since 0 means
    /// "unknown accuracy" and must not be mistaken for it).
    pub fn nacp(&self) -> Option<u8> {
        (self.0.octets().len() > 1).then(|| self.0.field(1, 0x1e))
    }
    /// SDA: system design assurance (second extension).
    pub fn sda(&self) -> u8 {
        self.0.field(2, 0x18)
    }
    /// GVA: geometric altitude accuracy (second extension).
    pub fn gva(&self) -> u8 {
        self.0.field(2, 0x06)
    }
    /// PIC: position integrity category (third extension).
    pub fn pic(&self) -> u8 {
        self.0.field(3, 0xf0)
    }
}

/// Bits of a WGS-84 co-ordinate on a turn of 360 degrees: 180/2^23 degrees is 2^-24 of a turn.
const POSITION_TURN_BITS: u32 = 24;
/// Bits of a high-resolution co-ordinate: 180/2^30 degrees is 2^-31 of a turn.
const HIGH_RESOLUTION_TURN_BITS: u32 = 31;

/// I021/130 position in WGS-84 co-ordinates: latitude and longitude as 24-bit two's complement, LSB 180/2^23
/// degrees.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct WgsPosition {
    pub latitude: i32,
    pub longitude: i32,
}

impl WgsPosition {
    const BITS: u32 = 24;

    pub fn from_bytes(bytes: [u8; 6]) -> Self {
        let field = |offset: usize| {
            let raw = u32::from_be_bytes([0, bytes[offset], bytes[offset + 1], bytes[offset + 2]]);
            sign_extend(raw, Self::BITS)
        };
        WgsPosition {
            latitude: field(0),
            longitude: field(3),
        }
    }
    pub fn to_bytes(&self) -> [u8; 6] {
        let [_, a, b, c] = self.latitude.to_be_bytes();
        let [_, d, e, f] = self.longitude.to_be_bytes();
        [a, b, c, d, e, f]
    }
    pub fn latitude_deg(&self) -> f64 {
        turn_deg(f64::from(self.latitude), POSITION_TURN_BITS)
    }
    pub fn longitude_deg(&self) -> f64 {
        turn_deg(f64::from(self.longitude), POSITION_TURN_BITS)
    }
    /// The position quantised to the LSB; latitudes beyond +-90 and longitudes beyond +-180 degrees are errors.
    pub fn from_degrees(latitude_deg: f64, longitude_deg: f64) -> Result<Self, Error> {
        Ok(WgsPosition {
            latitude: quantise_coordinate(latitude_deg, 90.0, POSITION_TURN_BITS, Self::BITS)?,
            longitude: quantise_coordinate(longitude_deg, 180.0, POSITION_TURN_BITS, Self::BITS)?,
        })
    }
}

/// I021/131 high-resolution position in WGS-84 co-ordinates: latitude and longitude as 32-bit two's complement,
/// LSB 180/2^30 degrees.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct HighResolutionPosition {
    pub latitude: i32,
    pub longitude: i32,
}

impl HighResolutionPosition {
    pub fn from_bytes(bytes: [u8; 8]) -> Self {
        HighResolutionPosition {
            latitude: i32::from_be_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]),
            longitude: i32::from_be_bytes([bytes[4], bytes[5], bytes[6], bytes[7]]),
        }
    }
    pub fn to_bytes(&self) -> [u8; 8] {
        let [a, b, c, d] = self.latitude.to_be_bytes();
        let [e, f, g, h] = self.longitude.to_be_bytes();
        [a, b, c, d, e, f, g, h]
    }
    pub fn latitude_deg(&self) -> f64 {
        turn_deg(f64::from(self.latitude), HIGH_RESOLUTION_TURN_BITS)
    }
    pub fn longitude_deg(&self) -> f64 {
        turn_deg(f64::from(self.longitude), HIGH_RESOLUTION_TURN_BITS)
    }
    /// The position quantised to the LSB; latitudes beyond +-90 and longitudes beyond +-180 degrees are errors
    /// (+180 itself does not fit the field and is written as -180).
    pub fn from_degrees(latitude_deg: f64, longitude_deg: f64) -> Result<Self, Error> {
        Ok(HighResolutionPosition {
            latitude: quantise_coordinate(latitude_deg, 90.0, HIGH_RESOLUTION_TURN_BITS, 32)?,
            longitude: quantise_coordinate(longitude_deg, 180.0, HIGH_RESOLUTION_TURN_BITS, 32)?,
        })
    }
}

/// `degrees` in steps of 2^-turn_bits of a turn, as a `field_bits` two's complement number; `limit_deg` bounds
/// the magnitude. A value of exactly +180 degrees wraps to -180 (the same meridian).
fn quantise_coordinate(degrees: f64, limit_deg: f64, turn_bits: u32, field_bits: u32) -> Result<i32, Error> {
    // NaN is out of range too.
    if degrees.is_nan() || degrees.abs() > limit_deg {
        return Err(Error::ValueOutOfRange);
    }
    let steps = libm::round(degrees / 360.0 * (1u64 << turn_bits) as f64) as i64;
    let modulus = 1i64 << field_bits;
    let wrapped = (steps + modulus / 2).rem_euclid(modulus) - modulus / 2;
    Ok(wrapped as i32)
}

/// I021/074 and I021/076 high-precision time of message reception: the fraction of the second, LSB 2^-30 s, and
/// FSI, which says how the whole second relates to the one of I021/073 or I021/075 (0 the same, 1 one more,
/// 2 one less).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct HighPrecisionTime {
    pub full_second_indication: u8,
    /// 30 bits.
    pub fraction: u32,
}

impl HighPrecisionTime {
    const FRACTION_MASK: u32 = (1 << 30) - 1;

    pub fn from_bytes(bytes: [u8; 4]) -> Self {
        let word = u32::from_be_bytes(bytes);
        HighPrecisionTime {
            full_second_indication: (word >> 30) as u8,
            fraction: word & Self::FRACTION_MASK,
        }
    }
    pub fn to_bytes(&self) -> [u8; 4] {
        (u32::from(self.full_second_indication & 0x03) << 30 | self.fraction & Self::FRACTION_MASK).to_be_bytes()
    }
    pub fn fraction_s(&self) -> f64 {
        f64::from(self.fraction) / f64::from(1u32 << 30)
    }
}

/// I021/140 geometric height above the WGS-84 ellipsoid: 16-bit two's complement, LSB 6.25 ft.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct GeometricHeight(pub i16);

impl GeometricHeight {
    pub const FEET_PER_LSB: f64 = 6.25;

    pub fn from_bytes(bytes: [u8; 2]) -> Self {
        GeometricHeight(i16::from_be_bytes(bytes))
    }
    pub fn to_bytes(&self) -> [u8; 2] {
        self.0.to_be_bytes()
    }
    pub fn feet(&self) -> f64 {
        f64::from(self.0) * Self::FEET_PER_LSB
    }
    pub fn metres(&self) -> f64 {
        self.feet() * METRES_PER_FOOT
    }
    pub fn from_feet(feet: f64) -> Result<Self, Error> {
        let steps = quantise(feet, Self::FEET_PER_LSB, i64::from(i16::MIN), i64::from(i16::MAX))?;
        Ok(GeometricHeight(steps as i16))
    }
}

/// I021/145 flight level: 16-bit two's complement, LSB 1/4 FL (unlike I048/090, no V and G bits).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct FlightLevel {
    pub quarters: i16,
}

impl FlightLevel {
    pub fn from_bytes(bytes: [u8; 2]) -> Self {
        FlightLevel {
            quarters: i16::from_be_bytes(bytes),
        }
    }
    pub fn to_bytes(&self) -> [u8; 2] {
        self.quarters.to_be_bytes()
    }
    /// Flight level (hundreds of feet).
    pub fn flight_level(&self) -> f64 {
        f64::from(self.quarters) / 4.0
    }
    pub fn from_flight_level(flight_level: f64) -> Result<Self, Error> {
        let quarters = quantise(flight_level, 0.25, i64::from(i16::MIN), i64::from(i16::MAX))?;
        Ok(FlightLevel {
            quarters: quarters as i16,
        })
    }
}

/// I021/210 MOPS version.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct MopsVersion(pub u8);

impl MopsVersion {
    pub fn from_bytes(bytes: [u8; 1]) -> Self {
        MopsVersion(bytes[0])
    }
    pub fn to_bytes(&self) -> [u8; 1] {
        [self.0]
    }
    /// VNS: the version is not supported by the ground station.
    pub fn not_supported(&self) -> bool {
        self.0 & 0x40 != 0
    }
    /// VN: 0 ED102/DO-260, 1 DO-260A, 2 ED102A/DO-260B, 3 ED-102B/DO-260C.
    pub fn version(&self) -> u8 {
        (self.0 >> 3) & 0x07
    }
    /// LTT: link technology type: 0 other, 1 UAT, 2 1090 ES, 3 VDL 4.
    pub fn link_technology(&self) -> u8 {
        self.0 & 0x07
    }
}

/// A speed or rate of 15 bits with a flag in bit 16 (I021/150 IM, I021/151 and I021/155/157 RE).
fn flag_and_15_bits(bytes: [u8; 2]) -> (bool, u16) {
    let word = u16::from_be_bytes(bytes);
    (word & 0x8000 != 0, word & 0x7fff)
}

fn to_flag_and_15_bits(flag: bool, value: u16) -> [u8; 2] {
    (u16::from(flag) << 15 | value & 0x7fff).to_be_bytes()
}

/// I021/150 air speed: IAS (LSB 2^-14 NM/s) or, when `mach` is set, Mach (LSB 0.001).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct AirSpeed {
    pub mach: bool,
    pub raw: u16,
}

impl AirSpeed {
    pub fn from_bytes(bytes: [u8; 2]) -> Self {
        let (mach, raw) = flag_and_15_bits(bytes);
        AirSpeed { mach, raw }
    }
    pub fn to_bytes(&self) -> [u8; 2] {
        to_flag_and_15_bits(self.mach, self.raw)
    }
    /// Indicated airspeed in NM/s, if this is one.
    pub fn indicated_nm_per_s(&self) -> Option<f64> {
        (!self.mach).then(|| f64::from(self.raw) / 16384.0)
    }
    /// Mach number, if this is one.
    pub fn mach_number(&self) -> Option<f64> {
        self.mach.then(|| f64::from(self.raw) / 1000.0)
    }
}

/// I021/151 true airspeed, knots; `range_exceeded` when it is beyond what the field holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct TrueAirspeed {
    pub range_exceeded: bool,
    pub knots: u16,
}

impl TrueAirspeed {
    pub fn from_bytes(bytes: [u8; 2]) -> Self {
        let (range_exceeded, knots) = flag_and_15_bits(bytes);
        TrueAirspeed { range_exceeded, knots }
    }
    pub fn to_bytes(&self) -> [u8; 2] {
        to_flag_and_15_bits(self.range_exceeded, self.knots)
    }
}

/// I021/152 magnetic heading, LSB 360/2^16 degrees.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct MagneticHeading(pub u16);

impl MagneticHeading {
    pub fn from_bytes(bytes: [u8; 2]) -> Self {
        MagneticHeading(u16::from_be_bytes(bytes))
    }
    pub fn to_bytes(&self) -> [u8; 2] {
        self.0.to_be_bytes()
    }
    pub fn degrees(&self) -> f64 {
        turn_deg(f64::from(self.0), 16)
    }
}

/// I021/155 barometric and I021/157 geometric vertical rate: 15-bit two's complement, LSB 6.25 ft/min.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct VerticalRate {
    pub range_exceeded: bool,
    /// In -16384..=16383.
    pub raw: i16,
}

impl VerticalRate {
    pub const FEET_PER_MINUTE_PER_LSB: f64 = 6.25;

    pub fn from_bytes(bytes: [u8; 2]) -> Self {
        let (range_exceeded, bits) = flag_and_15_bits(bytes);
        VerticalRate {
            range_exceeded,
            raw: sign_extend(u32::from(bits), 15) as i16,
        }
    }
    pub fn to_bytes(&self) -> [u8; 2] {
        to_flag_and_15_bits(self.range_exceeded, self.raw as u16)
    }
    pub fn feet_per_minute(&self) -> f64 {
        f64::from(self.raw) * Self::FEET_PER_MINUTE_PER_LSB
    }
}

encode_by_bytes!(
    WgsPosition,
    HighResolutionPosition,
    HighPrecisionTime,
    GeometricHeight,
    FlightLevel,
    MopsVersion,
    AirSpeed,
    TrueAirspeed,
    MagneticHeading,
    VerticalRate,
);

impl EncodeItem for TargetDescriptor {
    fn encoded_len(&self) -> usize {
        self.0.encoded_len()
    }
    fn encode(&self, out: &mut [u8]) {
        self.0.encode(out)
    }
}

impl EncodeItem for QualityIndicators {
    fn encoded_len(&self) -> usize {
        self.0.encoded_len()
    }
    fn encode(&self, out: &mut [u8]) {
        self.0.encode(out)
    }
}
