//! CAT021 (ADS-B target reports) against byte vectors laid out by hand from the specification (edition 2.6),
//! and round trips through the typed representation.

use azbias_asterix::cat021::{
    self, FlightLevel, GeometricHeight, HighResolutionPosition, QualityIndicators, Record, Repr, TargetDescriptor,
    VerticalRate, WgsPosition,
};
use azbias_asterix::cat048::TrackNumber;
use azbias_asterix::item::Extended;
use azbias_asterix::{
    blocks, AircraftAddress, BlockWriter, Callsign, DataSource, Error, OctalCode, Record as AnyRecord, TimeOfDay,
};
use proptest::prelude::*;

/// FRN 1 (010), 2 (040), 3 (161), 5 (071), 7 (131), 11 (080), 16 (140), 17 (090), 21 (145), 29 (170).
const REPORT: [u8; 37] = [
    0xeb, 0x11, 0x63, 0x01, 0x80, // FSPEC, five octets
    0x00, 0xc8, // 010: SAC 0, SIC 200
    0x01, 0x08, // 040: ATP 0 (ICAO address), ARC 0, FX; then SAA set
    0x01, 0x23, // 161: track number 0x123
    0x46, 0x50, 0x40, // 071: 4 608 064 / 128 s = 36 000.5 s
    0x10, 0x00, 0x00, 0x00, 0xe0, 0x00, 0x00, 0x00, // 131: 2^28 and -2^29 of 180/2^30 degrees: 45, -90
    0x34, 0x11, 0x70, // 080: address 341170
    0x01, 0xe0, // 140: 480 x 6.25 ft = 3 000 ft
    0x51, 0xf2, // 090: NUCr/NACv 2, NIC 8, FX; NICbaro 1, SIL 3, NACp 9
    0x05, 0x79, // 145: 1 401 quarters = FL 350.25
    0x34, 0x11, 0x70, 0xc7, 0x90, 0x00, // 170: "MAE019" padded with code 0
];

#[test]
fn deconstruct_a_report() {
    let record = Record::new_checked(&REPORT).unwrap();
    assert_eq!(record.len(), REPORT.len());
    assert_eq!(record.data_source(), Some(DataSource { sac: 0, sic: 200 }));
    let descriptor = record.target_descriptor().unwrap();
    assert_eq!(descriptor.address_type(), 0);
    assert!(!descriptor.simulated() && !descriptor.on_ground());
    assert_eq!(record.track_number(), Some(TrackNumber(0x123)));
    assert_eq!(record.time_of_applicability_position().unwrap().seconds(), 36_000.5);
    let position = record.high_resolution_position().unwrap();
    assert_eq!((position.latitude_deg(), position.longitude_deg()), (45.0, -90.0));
    assert_eq!(record.position(), None);
    assert_eq!(record.target_address(), Some(AircraftAddress(0x341170)));
    assert_eq!(record.geometric_height().unwrap().feet(), 3_000.0);
    let quality = record.quality_indicators().unwrap();
    assert_eq!((quality.nac_velocity(), quality.nic()), (2, 8));
    assert_eq!((quality.nic_baro(), quality.sil(), quality.nacp()), (1, 3, Some(9)));
    assert_eq!(record.flight_level().unwrap().flight_level(), 350.25);
    assert_eq!(record.target_identification().unwrap().to_string(), "MAE019");
}

#[test]
fn parse_then_emit_gives_the_same_bytes() {
    let record = Record::new_checked(&REPORT).unwrap();
    let repr = Repr::parse(&record);
    assert_eq!(repr.buffer_len(), REPORT.len());
    let mut buf = [0u8; 64];
    let len = repr.emit(&mut buf).unwrap();
    assert_eq!(&buf[..len], &REPORT[..]);
}

#[test]
fn construct_then_emit_gives_the_byte_vector() {
    let repr = Repr {
        data_source: Some(DataSource { sac: 0, sic: 200 }),
        target_descriptor: Some(TargetDescriptor(Extended::new(&[0x00, 0x08]).unwrap())),
        track_number: Some(TrackNumber(0x123)),
        time_of_applicability_position: Some(TimeOfDay::from_seconds(36_000.5).unwrap()),
        high_resolution_position: Some(HighResolutionPosition::from_degrees(45.0, -90.0).unwrap()),
        target_address: Some(AircraftAddress(0x341170)),
        geometric_height: Some(GeometricHeight::from_feet(3_000.0).unwrap()),
        quality_indicators: Some(QualityIndicators(Extended::new(&[0x50, 0xf2]).unwrap())),
        flight_level: Some(FlightLevel::from_flight_level(350.25).unwrap()),
        target_identification: Some(Callsign::from_bytes([0x34, 0x11, 0x70, 0xc7, 0x90, 0x00])),
        ..Default::default()
    };
    let mut buf = [0u8; 64];
    let len = repr.emit(&mut buf).unwrap();
    assert_eq!(&buf[..len], &REPORT[..]);
}

#[test]
fn signed_fields_and_the_normal_resolution_position() {
    // 130: 2^21 and -2^22 of 180/2^23 degrees; 145: -40 quarters; 157: RE 0, -32 x 6.25 ft/min.
    let record = [0x04, 0x20, 0x00, 0x00, 0xc0, 0x00, 0x00];
    let position = Record::new_checked(&record).unwrap().position().unwrap();
    assert_eq!((position.latitude_deg(), position.longitude_deg()), (45.0, -90.0));
    assert_eq!(WgsPosition::from_degrees(45.0, -90.0).unwrap(), position);
    assert_eq!(FlightLevel::from_bytes([0xff, 0xd8]).flight_level(), -10.0);
    let rate = VerticalRate::from_bytes([0x7f, 0xe0]);
    assert_eq!((rate.range_exceeded, rate.feet_per_minute()), (false, -200.0));
    assert_eq!(rate.to_bytes(), [0x7f, 0xe0]);
    // +180 degrees is the same meridian as -180 and the only one the field cannot hold as such.
    assert_eq!(WgsPosition::from_degrees(0.0, 180.0).unwrap().longitude, -(1 << 23));
    assert_eq!(WgsPosition::from_degrees(90.5, 0.0), Err(Error::ValueOutOfRange));
}

#[test]
fn nacp_is_absent_without_the_first_extension() {
    let quality = QualityIndicators(Extended::new(&[0x50]).unwrap());
    assert_eq!((quality.nic(), quality.nacp()), (8, None));
}

#[test]
fn items_without_a_typed_value_are_walked_by_structure() {
    // FRN 31 (220 met information: WS and TRB), FRN 34 (110 trajectory intent: TID with one 15-octet point),
    // FRN 42 (295 data ages: AOS), FRN 49 (SP, 3 octets).
    let record = [
        0x01, 0x01, 0x01, 0x01, 0x25, 0x03, 0x02, // FSPEC: FRN 31, 34 | 42 | 49
        0x90, 0x00, 0x64, 0x07, // 220: WS 100 kt, TRB 7
        0x40, 0x01, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, // 110: TID, REP 1
        0x80, 0x05, // 295: AOS 0.5 s
        0x03, 0xaa, 0xbb, // SP
    ];
    let parsed = Record::new_checked(&record).unwrap();
    assert_eq!(parsed.len(), record.len());
    assert_eq!(parsed.met_information(), Some(&record[7..11]));
    assert_eq!(parsed.trajectory_intent().map(<[u8]>::len), Some(17));
    assert_eq!(parsed.data_ages(), Some(&record[28..30]));
    assert_eq!(parsed.special_purpose(), Some(&record[30..]));
    let repr = Repr::parse(&parsed);
    let mut buf = [0u8; 64];
    let len = repr.emit(&mut buf).unwrap();
    assert_eq!(&buf[..len], &record[..]);
}

#[test]
fn bad_structure_is_an_error() {
    // FRN 43 is spare.
    assert_eq!(
        Record::new_checked(&[0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x80]).unwrap_err(),
        Error::UndefinedItem { frn: 43 }
    );
    // I021/040 with FX set in its fifth octet: longer than edition 2.6 defines.
    assert_eq!(
        Record::new_checked(&[0x40, 0x01, 0x01, 0x01, 0x01, 0x01, 0x00]).unwrap_err(),
        Error::InvalidItem { frn: 2 }
    );
    // I021/131 cut short.
    assert_eq!(
        Record::new_checked(&[0x02, 0x10, 0x00]).unwrap_err(),
        Error::TruncatedItem { frn: 7 }
    );
    // An SP that walks is written as given; one that does not is refused.
    let repr = Repr {
        special_purpose: Some(&[0x05, 0xaa]),
        ..Default::default()
    };
    assert_eq!(repr.emit(&mut [0u8; 16]).unwrap_err(), Error::TruncatedItem { frn: 49 });
}

#[test]
fn a_cat021_block_decodes_through_the_block_iterator() {
    let mut buf = [0u8; 128];
    let mut block = BlockWriter::new(&mut buf, cat021::CATEGORY).unwrap();
    let repr = Repr::parse(&Record::new_checked(&REPORT).unwrap());
    block.push(&repr).unwrap();
    block.push(&repr).unwrap();
    let bytes = block.finish().to_vec();
    let records: Vec<_> = blocks(&bytes).flat_map(|block| block.unwrap().records()).collect();
    assert_eq!(records.len(), 2);
    for record in records {
        let AnyRecord::Cat021(record) = record.unwrap() else {
            panic!("not CAT021")
        };
        assert_eq!(Repr::parse(&record), repr);
    }
}

proptest! {
    #[test]
    fn typed_values_survive_emit_then_parse(
        sac in any::<u8>(), sic in any::<u8>(), time in 0u32..(86_400 * 128), latitude in -(1i32 << 30)..=(1 << 30),
        longitude in any::<i32>(), height in any::<i16>(), quarters in any::<i16>(), address in 0u32..(1 << 24),
        descriptor in proptest::collection::vec(any::<u8>(), 1..=5), nacp in proptest::option::of(0u8..16),
        code in 0u16..0o10000, rate in -(1i16 << 14)..(1 << 14), range_exceeded in any::<bool>(),
    ) {
        let quality = match nacp {
            Some(nacp) => Extended::new(&[0x50, nacp << 1]).unwrap(),
            None => Extended::new(&[0x50]).unwrap(),
        };
        let repr = Repr {
            data_source: Some(DataSource { sac, sic }),
            target_descriptor: Some(TargetDescriptor(Extended::new(&descriptor).unwrap())),
            time_of_applicability_position: Some(TimeOfDay { raw: time }),
            high_resolution_position: Some(HighResolutionPosition { latitude, longitude }),
            geometric_height: Some(GeometricHeight(height)),
            flight_level: Some(FlightLevel { quarters }),
            target_address: Some(AircraftAddress(address)),
            quality_indicators: Some(QualityIndicators(quality)),
            mode3a: Some(OctalCode::new(code)),
            geometric_vertical_rate: Some(VerticalRate { range_exceeded, raw: rate }),
            ..Default::default()
        };
        let mut buf = [0u8; 128];
        let len = repr.emit(&mut buf).unwrap();
        let record = Record::new_checked(&buf[..len]).unwrap();
        prop_assert_eq!(record.len(), len);
        prop_assert_eq!(Repr::parse(&record), repr);
        prop_assert_eq!(record.quality_indicators().unwrap().nacp(), nacp);
    }
}
