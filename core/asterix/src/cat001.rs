//! CAT001 monoradar plots and tracks, edition 1.4: two UAPs, chosen by the TYP bit of I001/020.

use super::item::{
    CartesianPosition, DataSource, Extended, FlightLevel, FxSequence, OctalCode, PolarPosition, PolarVelocity,
    TruncatedTimeOfDay,
};
use super::uap::{data, special, Format, ItemId, RawRecord, Uap, FX};
use super::Error;

pub const CATEGORY: u8 = 1;

const DESCRIPTOR: Format = Format::Extended {
    max_octets: TargetDescriptor::MAX_OCTETS as u8,
};
const FX_SEQUENCE: Format = Format::Extended { max_octets: 0 };

/// The UAP of plots (TYP = 0).
pub static PLOT_UAP: Uap = Uap {
    category: CATEGORY,
    items: &[
        data(10, Format::Fixed(2)),
        data(20, DESCRIPTOR),
        data(40, Format::Fixed(4)),
        data(70, Format::Fixed(2)),
        data(90, Format::Fixed(2)),
        data(130, FX_SEQUENCE),
        data(141, Format::Fixed(2)),
        data(50, Format::Fixed(2)),
        data(120, Format::Fixed(1)),
        data(131, Format::Fixed(1)),
        data(80, Format::Fixed(2)),
        data(100, Format::Fixed(4)),
        data(60, Format::Fixed(2)),
        data(30, FX_SEQUENCE),
        data(150, Format::Fixed(1)),
        None,
        None,
        None,
        None,
        special(ItemId::SpecialPurpose, Format::Explicit),
        special(ItemId::RandomFieldSequencing, Format::RandomFieldSequencing),
    ],
};

/// The UAP of tracks (TYP = 1).
pub static TRACK_UAP: Uap = Uap {
    category: CATEGORY,
    items: &[
        data(10, Format::Fixed(2)),
        data(20, DESCRIPTOR),
        data(161, Format::Fixed(2)),
        data(40, Format::Fixed(4)),
        data(42, Format::Fixed(4)),
        data(200, Format::Fixed(4)),
        data(70, Format::Fixed(2)),
        data(90, Format::Fixed(2)),
        data(141, Format::Fixed(2)),
        data(130, FX_SEQUENCE),
        data(131, Format::Fixed(1)),
        data(120, Format::Fixed(1)),
        data(
            170,
            Format::Extended {
                max_octets: TrackStatus::MAX_OCTETS as u8,
            },
        ),
        data(210, FX_SEQUENCE),
        data(50, Format::Fixed(2)),
        data(80, Format::Fixed(2)),
        data(100, Format::Fixed(4)),
        data(60, Format::Fixed(2)),
        data(30, FX_SEQUENCE),
        special(ItemId::SpecialPurpose, Format::Explicit),
        special(ItemId::RandomFieldSequencing, Format::RandomFieldSequencing),
        data(150, Format::Fixed(1)),
    ],
};

/// FSPEC bits of I001/010 and I001/020, FRN 1 and 2 in both UAPs.
const DATA_SOURCE_BIT: u8 = 0x80;
const DESCRIPTOR_BIT: u8 = 0x40;
/// TYP in the first octet of I001/020: set for a track.
const TYP_TRACK: u8 = 0x80;

/// A checked view of one CAT001 record, plot or track.
#[derive(Clone, Copy, Debug)]
pub struct Record<'a>(RawRecord<'a>);

impl<'a> Record<'a> {
    /// Chooses the UAP by I001/020 and checks the record at the start of `bytes`.
    pub fn new_checked(bytes: &'a [u8]) -> Result<Self, Error> {
        let fspec_len = bytes
            .iter()
            .position(|octet| octet & FX == 0)
            .ok_or(Error::FspecRunsPastEnd)?
            + 1;
        let first = bytes[0];
        if first & DESCRIPTOR_BIT == 0 {
            return Err(Error::MissingTargetDescriptor);
        }
        let descriptor_at = fspec_len + if first & DATA_SOURCE_BIT != 0 { 2 } else { 0 };
        let descriptor = *bytes.get(descriptor_at).ok_or(Error::TruncatedItem { frn: 2 })?;
        let uap = if descriptor & TYP_TRACK != 0 {
            &TRACK_UAP
        } else {
            &PLOT_UAP
        };
        RawRecord::parse(bytes, uap).map(Record)
    }

    pub fn raw(&self) -> &RawRecord<'a> {
        &self.0
    }

    #[allow(clippy::len_without_is_empty)] // a record always has an FSPEC and an item
    pub fn len(&self) -> usize {
        self.0.len()
    }

    /// A track (else a plot): which UAP the record was read with.
    pub fn is_track(&self) -> bool {
        core::ptr::eq(self.0.uap(), &TRACK_UAP)
    }

    fn item(&self, number: u16) -> Option<&'a [u8]> {
        self.0.item_by_id(ItemId::Data(number))
    }

    fn fixed<const N: usize>(&self, number: u16) -> Option<[u8; N]> {
        self.item(number)?.try_into().ok()
    }

    /// I001/010 data source identifier.
    pub fn data_source(&self) -> Option<DataSource> {
        self.fixed(10).map(DataSource::from_bytes)
    }
    /// I001/020 target report descriptor (always present: it chose the UAP).
    pub fn target_descriptor(&self) -> Option<TargetDescriptor> {
        self.item(20)
            .map(|bytes| TargetDescriptor(Extended::from_checked(bytes)))
    }
    /// I001/161 track/plot number.
    pub fn track_number(&self) -> Option<u16> {
        self.fixed(161).map(u16::from_be_bytes)
    }
    /// I001/040 measured position in polar co-ordinates (RHO LSB 1/128 NM).
    pub fn measured_position(&self) -> Option<PolarPosition<7>> {
        self.fixed(40).map(PolarPosition::from_bytes)
    }
    /// I001/042 calculated position in Cartesian co-ordinates (LSB 1/64 NM).
    pub fn calculated_position(&self) -> Option<CartesianPosition<6>> {
        self.fixed(42).map(CartesianPosition::from_bytes)
    }
    /// I001/200 calculated track velocity in polar co-ordinates.
    pub fn velocity(&self) -> Option<PolarVelocity> {
        self.fixed(200).map(PolarVelocity::from_bytes)
    }
    /// I001/070 Mode-3/A code.
    pub fn mode3a(&self) -> Option<OctalCode> {
        self.fixed(70).map(OctalCode::from_bytes)
    }
    /// I001/090 Mode-C code in binary (flight level).
    pub fn flight_level(&self) -> Option<FlightLevel> {
        self.fixed(90).map(FlightLevel::from_bytes)
    }
    /// I001/141 truncated time of day.
    pub fn truncated_time(&self) -> Option<TruncatedTimeOfDay> {
        self.fixed(141).map(TruncatedTimeOfDay::from_bytes)
    }
    /// I001/130 radar plot characteristics (application-dependent 7-bit values).
    pub fn plot_characteristics(&self) -> Option<FxSequence<'a>> {
        self.item(130).map(FxSequence::from_checked)
    }
    /// I001/131 received power, dBm.
    pub fn received_power_dbm(&self) -> Option<i8> {
        self.fixed(131).map(i8::from_be_bytes)
    }
    /// I001/120 measured radial Doppler speed, LSB 2^-8 NM/s.
    pub fn radial_doppler(&self) -> Option<i8> {
        self.fixed(120).map(i8::from_be_bytes)
    }
    /// I001/170 track status.
    pub fn track_status(&self) -> Option<TrackStatus> {
        self.item(170).map(|bytes| TrackStatus(Extended::from_checked(bytes)))
    }
    /// I001/210 track quality (7-bit values).
    pub fn track_quality(&self) -> Option<FxSequence<'a>> {
        self.item(210).map(FxSequence::from_checked)
    }
    /// I001/050 Mode-2 code.
    pub fn mode2(&self) -> Option<OctalCode> {
        self.fixed(50).map(OctalCode::from_bytes)
    }
    /// I001/080 Mode-3/A code confidence indicator (bits as sent).
    pub fn mode3a_confidence(&self) -> Option<[u8; 2]> {
        self.fixed(80)
    }
    /// I001/100 Mode-C code in Gray notation and its confidence (bits as sent).
    pub fn mode_c_code(&self) -> Option<[u8; 4]> {
        self.fixed(100)
    }
    /// I001/060 Mode-2 code confidence indicator (bits as sent).
    pub fn mode2_confidence(&self) -> Option<[u8; 2]> {
        self.fixed(60)
    }
    /// I001/030 warning/error conditions (7-bit codes).
    pub fn warnings(&self) -> Option<FxSequence<'a>> {
        self.item(30).map(FxSequence::from_checked)
    }
    /// I001/150 presence of X-pulse (bits as sent: XA spare XC spare(2) X2 spare(2)).
    pub fn x_pulse(&self) -> Option<u8> {
        self.fixed(150).map(u8::from_be_bytes)
    }
    /// Special purpose field: the whole item, LEN octet included.
    pub fn special_purpose(&self) -> Option<&'a [u8]> {
        self.0.item_by_id(ItemId::SpecialPurpose)
    }
}

/// I001/020 target report descriptor.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct TargetDescriptor(pub Extended<{ TargetDescriptor::MAX_OCTETS }>);

impl TargetDescriptor {
    /// Edition 1.4 defines the first octet and one extension.
    pub const MAX_OCTETS: usize = 2;

    /// TYP: a track (else a plot).
    pub fn track(&self) -> bool {
        self.0.field(0, 0x80) != 0
    }
    pub fn simulated(&self) -> bool {
        self.0.field(0, 0x40) != 0
    }
    /// SSR/PSR: 0 no detection, 1 sole primary, 2 sole secondary, 3 combined.
    pub fn detection(&self) -> u8 {
        self.0.field(0, 0x30)
    }
    /// ANT: from antenna 2.
    pub fn antenna_2(&self) -> bool {
        self.0.field(0, 0x08) != 0
    }
    /// SPI: special position identification.
    pub fn special_position(&self) -> bool {
        self.0.field(0, 0x04) != 0
    }
    /// RAB: from a field monitor.
    pub fn field_monitor(&self) -> bool {
        self.0.field(0, 0x02) != 0
    }
    /// TST: test target.
    pub fn test_target(&self) -> bool {
        self.0.field(1, 0x80) != 0
    }
    /// DS1/DS2: 0 default, 1 unlawful interference (7500), 2 radio failure (7600), 3 emergency (7700).
    pub fn special_code(&self) -> u8 {
        self.0.field(1, 0x60)
    }
    /// ME: military emergency.
    pub fn military_emergency(&self) -> bool {
        self.0.field(1, 0x10) != 0
    }
    /// MI: military identification.
    pub fn military_identification(&self) -> bool {
        self.0.field(1, 0x08) != 0
    }
}

/// I001/170 track status.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct TrackStatus(pub Extended<{ TrackStatus::MAX_OCTETS }>);

impl TrackStatus {
    pub const MAX_OCTETS: usize = 2;

    /// CON: tentative track (else confirmed).
    pub fn tentative(&self) -> bool {
        self.0.field(0, 0x80) != 0
    }
    /// RAD: SSR/combined track (else primary).
    pub fn secondary(&self) -> bool {
        self.0.field(0, 0x40) != 0
    }
    /// MAN: aircraft manoeuvring.
    pub fn manoeuvre(&self) -> bool {
        self.0.field(0, 0x20) != 0
    }
    /// DOU: doubtful plot-to-track association.
    pub fn doubtful(&self) -> bool {
        self.0.field(0, 0x10) != 0
    }
    /// RDPC: radar data processing chain 2.
    pub fn rdp_chain_2(&self) -> bool {
        self.0.field(0, 0x08) != 0
    }
    /// GHO: ghost track.
    pub fn ghost(&self) -> bool {
        self.0.field(0, 0x02) != 0
    }
    /// TRE: last report of the track.
    pub fn end_of_track(&self) -> bool {
        self.0.field(1, 0x80) != 0
    }
}
