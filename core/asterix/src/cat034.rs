//! CAT034 monoradar service messages (north marker, sector crossing, filters, jamming strobes), edition 1.29.

use super::item::{
    sign_extend, CollimationError, DataSource, PolarWindow, Repetitive, RotationPeriod, Sector, TimeOfDay,
};
use super::uap::{
    compound_subfield, data, encode_by_bytes, encode_octet_compound, fspec_len, octet_compound_len, presence, special,
    typed_record, write_fspec, EncodeItem, Format, ItemId, Uap,
};

pub const CATEGORY: u8 = 34;

/// Subfields of I034/050: COM, two spare positions, PSR, SSR, MDS (two octets).
const SYSTEM_STATUS: &[Option<Format>] = &[
    Some(Format::Fixed(1)),
    None,
    None,
    Some(Format::Fixed(1)),
    Some(Format::Fixed(1)),
    Some(Format::Fixed(2)),
];
/// Subfields of I034/060: COM, two spare positions, PSR, SSR, MDS (one octet each).
const PROCESSING_MODE: &[Option<Format>] = &[
    Some(Format::Fixed(1)),
    None,
    None,
    Some(Format::Fixed(1)),
    Some(Format::Fixed(1)),
    Some(Format::Fixed(1)),
];

/// The UAP, FRN 1 to 14.
pub static UAP: Uap = Uap {
    category: CATEGORY,
    items: &[
        data(10, Format::Fixed(2)),
        data(0, Format::Fixed(1)),
        data(30, Format::Fixed(3)),
        data(20, Format::Fixed(1)),
        data(41, Format::Fixed(2)),
        data(50, Format::Compound(SYSTEM_STATUS)),
        data(60, Format::Compound(PROCESSING_MODE)),
        data(70, Format::Repetitive { element_len: 2 }),
        data(100, Format::Fixed(8)),
        data(110, Format::Fixed(1)),
        data(120, Format::Fixed(8)),
        data(90, Format::Fixed(2)),
        special(ItemId::ReservedExpansion, Format::Explicit),
        special(ItemId::SpecialPurpose, Format::Explicit),
    ],
};

typed_record! {
    category: CATEGORY, uap: UAP;
    /// I034/010 data source identifier.
    1 data_source: DataSource = fixed;
    /// I034/000 message type.
    2 message_type: MessageType = fixed;
    /// I034/030 time of day.
    3 time_of_day: TimeOfDay = fixed;
    /// I034/020 sector number.
    4 sector: Sector = fixed;
    /// I034/041 antenna rotation period.
    5 rotation_period: RotationPeriod = fixed;
    /// I034/050 system configuration and status.
    6 system_status: SystemStatus = view;
    /// I034/060 system processing mode.
    7 processing_mode: ProcessingMode = view;
    /// I034/070 message count values.
    8 message_counts: MessageCounts<'a> = view;
    /// I034/100 generic polar window (RHO LSB 1/256 NM).
    9 polar_window: PolarWindow<8> = fixed;
    /// I034/110 data filter.
    10 data_filter: DataFilter = fixed;
    /// I034/120 3-D position of the data source.
    11 source_position: SourcePosition = fixed;
    /// I034/090 collimation error.
    12 collimation_error: CollimationError = fixed;
    /// Reserved expansion field: the whole item, LEN octet included.
    13 reserved_expansion: &'a [u8] = bytes;
    /// Special purpose field: the whole item, LEN octet included.
    14 special_purpose: &'a [u8] = bytes;
}

/// I034/000 message type.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct MessageType(pub u8);

impl MessageType {
    pub const NORTH_MARKER: MessageType = MessageType(1);
    pub const SECTOR_CROSSING: MessageType = MessageType(2);
    pub const GEOGRAPHICAL_FILTER: MessageType = MessageType(3);
    pub const JAMMING_STROBE: MessageType = MessageType(4);
    pub const SOLAR_STORM: MessageType = MessageType(5);
    pub const SSR_JAMMING_STROBE: MessageType = MessageType(6);
    pub const MODE_S_JAMMING_STROBE: MessageType = MessageType(7);

    pub fn from_bytes(bytes: [u8; 1]) -> Self {
        MessageType(bytes[0])
    }
    pub fn to_bytes(&self) -> [u8; 1] {
        [self.0]
    }
}

/// I034/050 system configuration and status: the octets of each sensor part that was sent.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct SystemStatus {
    /// COM: NOGO RDPC RDPR OVLRDP OVLXMT MSC TSV spare.
    pub common: Option<u8>,
    /// PSR: ANT CHAB(2) OVL MSC spare(3).
    pub psr: Option<u8>,
    /// SSR: ANT CHAB(2) OVL MSC spare(3).
    pub ssr: Option<u8>,
    /// MDS: ANT CHAB(2) OVLSUR MSC SCF DLF OVLSCF OVLDLF spare(7).
    pub mode_s: Option<[u8; 2]>,
}

impl SystemStatus {
    fn from_checked(item: &[u8]) -> Self {
        let octet = |index| compound_subfield(item, SYSTEM_STATUS, index).map(|bytes| bytes[0]);
        SystemStatus {
            common: octet(0),
            psr: octet(3),
            ssr: octet(4),
            mode_s: compound_subfield(item, SYSTEM_STATUS, 5).and_then(|bytes| bytes.try_into().ok()),
        }
    }
    /// NOGO: operational use of the system is inhibited.
    pub fn inhibited(&self) -> bool {
        self.common.is_some_and(|octet| octet & 0x80 != 0)
    }
    fn present(&self) -> u64 {
        presence(&[
            self.common.map(|_| ()),
            None,
            None,
            self.psr.map(|_| ()),
            self.ssr.map(|_| ()),
            self.mode_s.map(|_| ()),
        ])
    }
}

impl EncodeItem for SystemStatus {
    fn encoded_len(&self) -> usize {
        let octets = [self.common, self.psr, self.ssr].iter().flatten().count();
        fspec_len(self.present()) + octets + self.mode_s.map_or(0, |bytes| bytes.len())
    }
    fn encode(&self, out: &mut [u8]) {
        let present = self.present();
        let primary_len = fspec_len(present);
        write_fspec(present, &mut out[..primary_len]);
        let subfields = [self.common, self.psr, self.ssr].into_iter().flatten();
        let values = subfields.chain(self.mode_s.into_iter().flatten());
        for (slot, value) in out[primary_len..].iter_mut().zip(values) {
            *slot = value;
        }
    }
}

/// I034/060 system processing mode: the octet of each sensor part that was sent.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct ProcessingMode {
    /// COM: spare REDRDP(3) REDXMT(3) spare.
    pub common: Option<u8>,
    /// PSR: POL REDRAD(3) STC(2) spare(2).
    pub psr: Option<u8>,
    /// SSR: REDRAD(3) spare(5).
    pub ssr: Option<u8>,
    /// MDS: REDRAD(3) CLU spare(4).
    pub mode_s: Option<u8>,
}

impl ProcessingMode {
    fn from_checked(item: &[u8]) -> Self {
        let octet = |index| compound_subfield(item, PROCESSING_MODE, index).map(|bytes| bytes[0]);
        ProcessingMode {
            common: octet(0),
            psr: octet(3),
            ssr: octet(4),
            mode_s: octet(5),
        }
    }
    fn subfields(&self) -> [Option<u8>; 6] {
        [self.common, None, None, self.psr, self.ssr, self.mode_s]
    }
}

impl EncodeItem for ProcessingMode {
    fn encoded_len(&self) -> usize {
        octet_compound_len(&self.subfields())
    }
    fn encode(&self, out: &mut [u8]) {
        encode_octet_compound(&self.subfields(), out);
    }
}

/// One I034/070 counter.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct MessageCount {
    /// TYP (5 bits): what is counted (1 single PSR reports, 2 single SSR, ...).
    pub kind: u8,
    /// COUNT (11 bits).
    pub count: u16,
}

impl MessageCount {
    pub fn from_bytes(bytes: [u8; 2]) -> Self {
        let word = u16::from_be_bytes(bytes);
        MessageCount {
            kind: (word >> 11) as u8,
            count: word & 0x07ff,
        }
    }
    pub fn to_bytes(&self) -> [u8; 2] {
        (u16::from(self.kind & 0x1f) << 11 | (self.count & 0x07ff)).to_be_bytes()
    }
}

/// I034/070 message count values; read each with `MessageCount::from_bytes`.
pub type MessageCounts<'a> = Repetitive<'a, 2>;

/// I034/110 data filter type.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct DataFilter(pub u8);

impl DataFilter {
    pub fn from_bytes(bytes: [u8; 1]) -> Self {
        DataFilter(bytes[0])
    }
    pub fn to_bytes(&self) -> [u8; 1] {
        [self.0]
    }
}

/// I034/120 3-D position of the data source: WGS-84, LSB 180/2^23 degrees.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct SourcePosition {
    /// HGT, metres.
    pub height_m: i16,
    /// LAT, 24-bit two's complement.
    pub latitude: i32,
    /// LON, 24-bit two's complement.
    pub longitude: i32,
}

impl SourcePosition {
    const DEG_PER_LSB: f64 = 180.0 / 8_388_608.0;

    pub fn from_bytes(bytes: [u8; 8]) -> Self {
        let signed24 = |index: usize| {
            sign_extend(
                u32::from_be_bytes([0, bytes[index], bytes[index + 1], bytes[index + 2]]),
                24,
            )
        };
        SourcePosition {
            height_m: i16::from_be_bytes([bytes[0], bytes[1]]),
            latitude: signed24(2),
            longitude: signed24(5),
        }
    }
    pub fn to_bytes(&self) -> [u8; 8] {
        let [height_high, height_low] = self.height_m.to_be_bytes();
        let [_, lat0, lat1, lat2] = self.latitude.to_be_bytes();
        let [_, lon0, lon1, lon2] = self.longitude.to_be_bytes();
        [height_high, height_low, lat0, lat1, lat2, lon0, lon1, lon2]
    }
    pub fn latitude_deg(&self) -> f64 {
        f64::from(self.latitude) * Self::DEG_PER_LSB
    }
    pub fn longitude_deg(&self) -> f64 {
        f64::from(self.longitude) * Self::DEG_PER_LSB
    }
}

encode_by_bytes!(MessageType, DataFilter, SourcePosition);
