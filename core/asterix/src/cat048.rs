//! CAT048 monoradar target reports, UAP of edition 1.32 (the same FRN order since edition 1.27).

use super::item::{
    sign_extend, AircraftAddress, Callsign, CartesianPosition, DataSource, Extended, FlightLevel, FxSequence,
    OctalCode, PolarPosition, PolarVelocity, Repetitive, TimeOfDay,
};
use super::uap::{
    compound_subfield, data, encode_by_bytes, encode_octet_compound, octet_compound_len, special, typed_record,
    EncodeItem, Format, ItemId, Uap,
};

pub const CATEGORY: u8 = 48;

/// Subfields of I048/130, each one octet: SRL SRR SAM PRL PAM RPD APD.
const PLOT_CHARACTERISTICS: &[Option<Format>] = &[Some(Format::Fixed(1)); 7];
/// Subfields of I048/120: CAL (2 octets), RDS (REP x 6 octets).
const RADIAL_DOPPLER: &[Option<Format>] = &[Some(Format::Fixed(2)), Some(Format::Repetitive { element_len: 6 })];

/// The UAP, FRN 1 to 28.
pub static UAP: Uap = Uap {
    category: CATEGORY,
    items: &[
        data(10, Format::Fixed(2)),
        data(140, Format::Fixed(3)),
        data(
            20,
            Format::Extended {
                max_octets: TargetDescriptor::MAX_OCTETS as u8,
            },
        ),
        data(40, Format::Fixed(4)),
        data(70, Format::Fixed(2)),
        data(90, Format::Fixed(2)),
        data(130, Format::Compound(PLOT_CHARACTERISTICS)),
        data(220, Format::Fixed(3)),
        data(240, Format::Fixed(6)),
        data(
            250,
            Format::Repetitive {
                element_len: BdsRegister::LEN as u8,
            },
        ),
        data(161, Format::Fixed(2)),
        data(42, Format::Fixed(4)),
        data(200, Format::Fixed(4)),
        data(
            170,
            Format::Extended {
                max_octets: TrackStatus::MAX_OCTETS as u8,
            },
        ),
        data(210, Format::Fixed(4)),
        data(30, Format::Extended { max_octets: 0 }),
        data(80, Format::Fixed(2)),
        data(100, Format::Fixed(4)),
        data(110, Format::Fixed(2)),
        data(120, Format::Compound(RADIAL_DOPPLER)),
        data(230, Format::Fixed(2)),
        data(260, Format::Fixed(7)),
        data(55, Format::Fixed(1)),
        data(50, Format::Fixed(2)),
        data(65, Format::Fixed(1)),
        data(60, Format::Fixed(2)),
        special(ItemId::SpecialPurpose, Format::Explicit),
        special(ItemId::ReservedExpansion, Format::Explicit),
    ],
};

typed_record! {
    category: CATEGORY, uap: UAP;
    /// I048/010 data source identifier.
    1 data_source: DataSource = fixed;
    /// I048/140 time of day.
    2 time_of_day: TimeOfDay = fixed;
    /// I048/020 target report descriptor.
    3 target_descriptor: TargetDescriptor = view;
    /// I048/040 measured position in polar co-ordinates (RHO LSB 1/256 NM).
    4 measured_position: PolarPosition<8> = fixed;
    /// I048/070 Mode-3/A code.
    5 mode3a: OctalCode = fixed;
    /// I048/090 flight level.
    6 flight_level: FlightLevel = fixed;
    /// I048/130 radar plot characteristics.
    7 plot_characteristics: PlotCharacteristics = view;
    /// I048/220 Mode S aircraft address.
    8 aircraft_address: AircraftAddress = fixed;
    /// I048/240 aircraft identification.
    9 aircraft_identification: Callsign = fixed;
    /// I048/250 BDS register data (Mode S Comm-B).
    10 bds_registers: BdsRegisters<'a> = view;
    /// I048/161 track number (12 bits).
    11 track_number: TrackNumber = fixed;
    /// I048/042 calculated position in Cartesian co-ordinates (LSB 1/128 NM).
    12 calculated_position: CartesianPosition<7> = fixed;
    /// I048/200 calculated track velocity in polar co-ordinates.
    13 velocity: PolarVelocity = fixed;
    /// I048/170 track status.
    14 track_status: TrackStatus = view;
    /// I048/210 track quality.
    15 track_quality: TrackQuality = fixed;
    /// I048/030 warning/error conditions and target classification (7-bit codes).
    16 warnings: FxSequence<'a> = view;
    /// I048/080 Mode-3/A code confidence indicator (bits as sent).
    17 mode3a_confidence: [u8; 2] = array;
    /// I048/100 Mode-C code in Gray notation and its confidence (bits as sent).
    18 mode_c_code: [u8; 4] = array;
    /// I048/110 height measured by a 3-D radar.
    19 measured_height: MeasuredHeight = fixed;
    /// I048/120 radial Doppler speed.
    20 radial_doppler: RadialDoppler<'a> = view;
    /// I048/230 communications/ACAS capability and flight status.
    21 communications: Communications = fixed;
    /// I048/260 ACAS resolution advisory report (56 bits as sent).
    22 acas_advisory: [u8; 7] = array;
    /// I048/055 Mode-1 code (bits as sent).
    23 mode1: [u8; 1] = array;
    /// I048/050 Mode-2 code.
    24 mode2: OctalCode = fixed;
    /// I048/065 Mode-1 code confidence indicator (bits as sent).
    25 mode1_confidence: [u8; 1] = array;
    /// I048/060 Mode-2 code confidence indicator (bits as sent).
    26 mode2_confidence: [u8; 2] = array;
    /// Special purpose field: the whole item, LEN octet included.
    27 special_purpose: &'a [u8] = bytes;
    /// Reserved expansion field (content per ref-1.13): the whole item, LEN octet included.
    28 reserved_expansion: &'a [u8] = bytes;
}

/// I048/020 target report descriptor: the first octet and up to five extensions.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct TargetDescriptor(pub Extended<{ TargetDescriptor::MAX_OCTETS }>);

impl TargetDescriptor {
    /// Edition 1.32 defines the first octet and five extensions.
    pub const MAX_OCTETS: usize = 6;

    fn from_checked(bytes: &[u8]) -> Self {
        TargetDescriptor(Extended::from_checked(bytes))
    }
    /// Detection type: 0 no detection, 1 PSR, 2 SSR, 3 SSR + PSR, 4 Mode S all-call, 5 Mode S roll-call,
    /// 6 all-call + PSR, 7 roll-call + PSR.
    pub fn detection_type(&self) -> u8 {
        self.0.field(0, 0xe0)
    }
    pub fn simulated(&self) -> bool {
        self.0.field(0, 0x10) != 0
    }
    /// RDP: the report comes from RDP chain 2.
    pub fn rdp_chain_2(&self) -> bool {
        self.0.field(0, 0x08) != 0
    }
    /// SPI: special position identification.
    pub fn special_position(&self) -> bool {
        self.0.field(0, 0x04) != 0
    }
    /// RAB: report from a field monitor (fixed transponder).
    pub fn field_monitor(&self) -> bool {
        self.0.field(0, 0x02) != 0
    }
    /// TST: test target report.
    pub fn test_target(&self) -> bool {
        self.0.field(1, 0x80) != 0
    }
    /// ERR: the range is beyond I048/040 and is in the reserved expansion field.
    pub fn extended_range(&self) -> bool {
        self.0.field(1, 0x40) != 0
    }
    /// XPP: X-pulse present.
    pub fn x_pulse(&self) -> bool {
        self.0.field(1, 0x20) != 0
    }
    /// ME: military emergency.
    pub fn military_emergency(&self) -> bool {
        self.0.field(1, 0x10) != 0
    }
    /// MI: military identification.
    pub fn military_identification(&self) -> bool {
        self.0.field(1, 0x08) != 0
    }
    /// FOE/FRI: 0 no Mode 4 interrogation, 1 friendly, 2 unknown, 3 no reply.
    pub fn foe_fri(&self) -> u8 {
        self.0.field(1, 0x06)
    }
}

/// I048/170 track status.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct TrackStatus(pub Extended<{ TrackStatus::MAX_OCTETS }>);

impl TrackStatus {
    pub const MAX_OCTETS: usize = 2;

    fn from_checked(bytes: &[u8]) -> Self {
        TrackStatus(Extended::from_checked(bytes))
    }
    /// CNF: tentative (not yet confirmed) track.
    pub fn tentative(&self) -> bool {
        self.0.field(0, 0x80) != 0
    }
    /// RAD: 0 combined, 1 PSR, 2 SSR/Mode S, 3 invalid.
    pub fn sensor_type(&self) -> u8 {
        self.0.field(0, 0x60)
    }
    /// DOU: low confidence in plot-to-track association.
    pub fn doubtful(&self) -> bool {
        self.0.field(0, 0x10) != 0
    }
    /// MAH: horizontal manoeuvre sensed.
    pub fn manoeuvre(&self) -> bool {
        self.0.field(0, 0x08) != 0
    }
    /// CDM: 0 maintaining, 1 climbing, 2 descending, 3 unknown.
    pub fn climb_descent(&self) -> u8 {
        self.0.field(0, 0x06)
    }
    /// TRE: end of track.
    pub fn end_of_track(&self) -> bool {
        self.0.field(1, 0x80) != 0
    }
    /// GHO: ghost target track.
    pub fn ghost(&self) -> bool {
        self.0.field(1, 0x40) != 0
    }
    /// SUP: maintained with track information from a neighbouring node.
    pub fn supported_by_network(&self) -> bool {
        self.0.field(1, 0x20) != 0
    }
    /// TCC: slant range corrected with a ground-plane transformation (0: radar plane).
    pub fn slant_range_corrected(&self) -> bool {
        self.0.field(1, 0x10) != 0
    }
}

/// I048/161 track number (12 bits).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct TrackNumber(pub u16);

impl TrackNumber {
    pub const MASK: u16 = 0x0fff;

    pub fn from_bytes(bytes: [u8; 2]) -> Self {
        TrackNumber(u16::from_be_bytes(bytes) & Self::MASK)
    }
    pub fn to_bytes(&self) -> [u8; 2] {
        (self.0 & Self::MASK).to_be_bytes()
    }
}

/// I048/130 radar plot characteristics; each subfield is optional.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct PlotCharacteristics {
    /// SRL: SSR plot runlength, LSB 360/2^13 degrees.
    pub ssr_runlength: Option<u8>,
    /// SRR: number of (M)SSR replies received.
    pub ssr_replies: Option<u8>,
    /// SAM: amplitude of the (M)SSR reply, dBm.
    pub ssr_amplitude_dbm: Option<i8>,
    /// PRL: primary plot runlength, LSB 360/2^13 degrees.
    pub psr_runlength: Option<u8>,
    /// PAM: amplitude of the primary plot, dBm.
    pub psr_amplitude_dbm: Option<i8>,
    /// RPD: range of the PSR plot minus that of the SSR plot, LSB 1/256 NM.
    pub range_difference: Option<i8>,
    /// APD: azimuth of the PSR plot minus that of the SSR plot, LSB 360/2^14 degrees.
    pub azimuth_difference: Option<i8>,
}

impl PlotCharacteristics {
    pub const RUNLENGTH_DEG_PER_LSB: f64 = 360.0 / 8192.0;
    pub const RANGE_DIFFERENCE_NM_PER_LSB: f64 = 1.0 / 256.0;
    pub const AZIMUTH_DIFFERENCE_DEG_PER_LSB: f64 = 360.0 / 16384.0;

    fn from_checked(item: &[u8]) -> Self {
        let subfield = |index| compound_subfield(item, PLOT_CHARACTERISTICS, index).map(|bytes| bytes[0]);
        PlotCharacteristics {
            ssr_runlength: subfield(0),
            ssr_replies: subfield(1),
            ssr_amplitude_dbm: subfield(2).map(|octet| octet as i8),
            psr_runlength: subfield(3),
            psr_amplitude_dbm: subfield(4).map(|octet| octet as i8),
            range_difference: subfield(5).map(|octet| octet as i8),
            azimuth_difference: subfield(6).map(|octet| octet as i8),
        }
    }

    fn subfields(&self) -> [Option<u8>; 7] {
        [
            self.ssr_runlength,
            self.ssr_replies,
            self.ssr_amplitude_dbm.map(|value| value as u8),
            self.psr_runlength,
            self.psr_amplitude_dbm.map(|value| value as u8),
            self.range_difference.map(|value| value as u8),
            self.azimuth_difference.map(|value| value as u8),
        ]
    }
}

impl EncodeItem for PlotCharacteristics {
    fn encoded_len(&self) -> usize {
        octet_compound_len(&self.subfields())
    }
    fn encode(&self, out: &mut [u8]) {
        encode_octet_compound(&self.subfields(), out);
    }
}

/// One I048/250 BDS register: 56 bits of Comm-B data and the register address.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct BdsRegister {
    pub data: [u8; 7],
    /// BDS1 (high nibble) and BDS2 (low nibble), e.g. 0x40 for register 4,0.
    pub address: u8,
}

impl BdsRegister {
    pub const LEN: usize = 8;

    pub fn from_bytes(bytes: [u8; 8]) -> Self {
        BdsRegister {
            data: [bytes[0], bytes[1], bytes[2], bytes[3], bytes[4], bytes[5], bytes[6]],
            address: bytes[7],
        }
    }
    pub fn to_bytes(&self) -> [u8; 8] {
        let [d0, d1, d2, d3, d4, d5, d6] = self.data;
        [d0, d1, d2, d3, d4, d5, d6, self.address]
    }
}

/// I048/250 BDS register data; read each with `BdsRegister::from_bytes`.
pub type BdsRegisters<'a> = Repetitive<'a, { BdsRegister::LEN }>;

/// I048/210 track quality: standard deviations.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct TrackQuality {
    /// SIGX, LSB 1/128 NM.
    pub sigma_x: u8,
    /// SIGY, LSB 1/128 NM.
    pub sigma_y: u8,
    /// SIGV, LSB 2^-14 NM/s.
    pub sigma_ground_speed: u8,
    /// SIGH, LSB 360/2^12 degrees.
    pub sigma_heading: u8,
}

impl TrackQuality {
    pub fn from_bytes(bytes: [u8; 4]) -> Self {
        TrackQuality {
            sigma_x: bytes[0],
            sigma_y: bytes[1],
            sigma_ground_speed: bytes[2],
            sigma_heading: bytes[3],
        }
    }
    pub fn to_bytes(&self) -> [u8; 4] {
        [self.sigma_x, self.sigma_y, self.sigma_ground_speed, self.sigma_heading]
    }
    pub fn sigma_x_nm(&self) -> f64 {
        f64::from(self.sigma_x) / 128.0
    }
    pub fn sigma_y_nm(&self) -> f64 {
        f64::from(self.sigma_y) / 128.0
    }
    pub fn sigma_ground_speed_nm_per_s(&self) -> f64 {
        f64::from(self.sigma_ground_speed) / 16384.0
    }
    pub fn sigma_heading_deg(&self) -> f64 {
        f64::from(self.sigma_heading) * 360.0 / 4096.0
    }
}

/// I048/110 height measured by a 3-D radar: 14-bit two's complement, LSB 25 ft, above mean sea level.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct MeasuredHeight {
    /// Units of 25 ft, in -8192..=8191.
    pub raw: i16,
}

impl MeasuredHeight {
    pub const FEET_PER_LSB: f64 = 25.0;

    pub fn from_bytes(bytes: [u8; 2]) -> Self {
        MeasuredHeight {
            raw: sign_extend(u32::from(u16::from_be_bytes(bytes)), 14) as i16,
        }
    }
    pub fn to_bytes(&self) -> [u8; 2] {
        ((self.raw as u16) & 0x3fff).to_be_bytes()
    }
    pub fn feet(&self) -> f64 {
        f64::from(self.raw) * Self::FEET_PER_LSB
    }
    pub fn metres(&self) -> f64 {
        self.feet() * crate::item::METRES_PER_FOOT
    }
}

/// I048/120 radial Doppler speed: checked bytes of the compound item.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RadialDoppler<'a> {
    bytes: &'a [u8],
}

/// One raw Doppler measurement of I048/120 RDS.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct RawDoppler {
    /// DOP, m/s.
    pub speed: u16,
    /// AMB: ambiguity range, m/s.
    pub ambiguity: u16,
    /// FRQ: transmitter frequency, MHz.
    pub frequency_mhz: u16,
}

impl<'a> RadialDoppler<'a> {
    fn from_checked(bytes: &'a [u8]) -> Self {
        RadialDoppler { bytes }
    }
    pub fn bytes(&self) -> &'a [u8] {
        self.bytes
    }
    /// CAL: the calculated Doppler speed in m/s (10-bit two's complement) and whether it is doubtful.
    pub fn calculated(&self) -> Option<(i16, bool)> {
        let cal = compound_subfield(self.bytes, RADIAL_DOPPLER, 0)?;
        let word = u16::from_be_bytes([cal[0], cal[1]]);
        Some((sign_extend(u32::from(word), 10) as i16, word & 0x8000 != 0))
    }
    /// RDS: the raw Doppler speeds.
    pub fn raw_speeds(&self) -> impl Iterator<Item = RawDoppler> + 'a {
        let elements = compound_subfield(self.bytes, RADIAL_DOPPLER, 1).and_then(|rds| rds.get(1..));
        elements.unwrap_or_default().chunks_exact(6).map(|element| RawDoppler {
            speed: u16::from_be_bytes([element[0], element[1]]),
            ambiguity: u16::from_be_bytes([element[2], element[3]]),
            frequency_mhz: u16::from_be_bytes([element[4], element[5]]),
        })
    }
}

impl EncodeItem for RadialDoppler<'_> {
    fn encoded_len(&self) -> usize {
        self.bytes.len()
    }
    fn encode(&self, out: &mut [u8]) {
        out.copy_from_slice(self.bytes);
    }
}

/// I048/230 communications/ACAS capability and flight status.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Communications {
    pub raw: u16,
}

impl Communications {
    pub fn from_bytes(bytes: [u8; 2]) -> Self {
        Communications {
            raw: u16::from_be_bytes(bytes),
        }
    }
    pub fn to_bytes(&self) -> [u8; 2] {
        self.raw.to_be_bytes()
    }
    fn field(&self, mask: u16) -> u8 {
        ((self.raw & mask) >> mask.trailing_zeros()) as u8
    }
    /// COM: communications capability of the transponder.
    pub fn capability(&self) -> u8 {
        self.field(0xe000)
    }
    /// STAT: flight status.
    pub fn flight_status(&self) -> u8 {
        self.field(0x1c00)
    }
    /// SI: SI/II transponder capability (true: II only).
    pub fn ii_code_only(&self) -> bool {
        self.raw & 0x0200 != 0
    }
    /// MSSC: Mode S specific service capability.
    pub fn specific_services(&self) -> bool {
        self.raw & 0x0080 != 0
    }
    /// ARC: altitude reporting in 25 ft (else 100 ft).
    pub fn altitude_25ft(&self) -> bool {
        self.raw & 0x0040 != 0
    }
    /// AIC: aircraft identification capability.
    pub fn identification_capable(&self) -> bool {
        self.raw & 0x0020 != 0
    }
    /// B1A: BDS 1,0 bit 16.
    pub fn bds10_bit16(&self) -> bool {
        self.raw & 0x0010 != 0
    }
    /// B1B: BDS 1,0 bits 37/40.
    pub fn bds10_bits37_40(&self) -> u8 {
        self.field(0x000f)
    }
}

encode_by_bytes!(TrackNumber, TrackQuality, MeasuredHeight, Communications);

impl EncodeItem for TargetDescriptor {
    fn encoded_len(&self) -> usize {
        self.0.encoded_len()
    }
    fn encode(&self, out: &mut [u8]) {
        self.0.encode(out)
    }
}

impl EncodeItem for TrackStatus {
    fn encoded_len(&self) -> usize {
        self.0.encoded_len()
    }
    fn encode(&self, out: &mut [u8]) {
        self.0.encode(out)
    }
}
