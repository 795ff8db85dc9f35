//! CAT002 monoradar service messages (north marker, sector crossing, south marker, blind zone filtering),
//! edition 1.2.

use super::item::{
    CollimationError, DataSource, FxSequence, PolarWindow, Repetitive, RotationPeriod, Sector, TimeOfDay,
};
use super::uap::{data, encode_by_bytes, special, typed_record, Format, ItemId, Uap};

pub const CATEGORY: u8 = 2;

const FX_SEQUENCE: Format = Format::Extended { max_octets: 0 };

/// The UAP, FRN 1 to 14.
pub static UAP: Uap = Uap {
    category: CATEGORY,
    items: &[
        data(10, Format::Fixed(2)),
        data(0, Format::Fixed(1)),
        data(20, Format::Fixed(1)),
        data(30, Format::Fixed(3)),
        data(41, Format::Fixed(2)),
        data(50, FX_SEQUENCE),
        data(60, FX_SEQUENCE),
        data(70, Format::Repetitive { element_len: 2 }),
        data(100, Format::Fixed(8)),
        data(90, Format::Fixed(2)),
        data(80, FX_SEQUENCE),
        None,
        special(ItemId::SpecialPurpose, Format::Explicit),
        special(ItemId::RandomFieldSequencing, Format::RandomFieldSequencing),
    ],
};

typed_record! {
    category: CATEGORY, uap: UAP;
    /// I002/010 data source identifier.
    1 data_source: DataSource = fixed;
    /// I002/000 message type.
    2 message_type: MessageType = fixed;
    /// I002/020 sector number.
    3 sector: Sector = fixed;
    /// I002/030 time of day.
    4 time_of_day: TimeOfDay = fixed;
    /// I002/041 antenna rotation period.
    5 rotation_period: RotationPeriod = fixed;
    /// I002/050 station configuration status (7-bit values).
    6 station_status: FxSequence<'a> = view;
    /// I002/060 station processing mode (7-bit values).
    7 processing_mode: FxSequence<'a> = view;
    /// I002/070 plot count values; read each with `PlotCount::from_bytes`.
    8 plot_counts: Repetitive<'a, 2> = view;
    /// I002/100 dynamic window type 1 (RHO LSB 1/128 NM).
    9 dynamic_window: PolarWindow<7> = fixed;
    /// I002/090 collimation error.
    10 collimation_error: CollimationError = fixed;
    /// I002/080 warning/error conditions (7-bit values).
    11 warnings: FxSequence<'a> = view;
    /// Special purpose field: the whole item, LEN octet included.
    13 special_purpose: &'a [u8] = bytes;
}

/// I002/000 message type.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct MessageType(pub u8);

impl MessageType {
    pub const NORTH_MARKER: MessageType = MessageType(1);
    pub const SECTOR_CROSSING: MessageType = MessageType(2);
    pub const SOUTH_MARKER: MessageType = MessageType(3);
    pub const BLIND_ZONE_FILTERING_ON: MessageType = MessageType(8);
    pub const BLIND_ZONE_FILTERING_OFF: MessageType = MessageType(9);

    pub fn from_bytes(bytes: [u8; 1]) -> Self {
        MessageType(bytes[0])
    }
    pub fn to_bytes(&self) -> [u8; 1] {
        [self.0]
    }
}

/// One I002/070 counter.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct PlotCount {
    /// A: counter for antenna 2.
    pub antenna_2: bool,
    /// IDENT (5 bits): 1 sole primary, 2 sole SSR, 3 combined.
    pub kind: u8,
    /// COUNTER (10 bits).
    pub count: u16,
}

impl PlotCount {
    pub fn from_bytes(bytes: [u8; 2]) -> Self {
        let word = u16::from_be_bytes(bytes);
        PlotCount {
            antenna_2: word & 0x8000 != 0,
            kind: (word >> 10) as u8 & 0x1f,
            count: word & 0x03ff,
        }
    }
    pub fn to_bytes(&self) -> [u8; 2] {
        let word = u16::from(self.antenna_2) << 15 | u16::from(self.kind & 0x1f) << 10 | (self.count & 0x03ff);
        word.to_be_bytes()
    }
}

encode_by_bytes!(MessageType);
