//! CAT034 item by item: decode, encode and round trip of each item's byte vector.

use azbias_asterix::cat034::{self, Record, Repr};
use azbias_asterix::item::Repetitive;
use azbias_asterix::{DataSource, Error};

/// Parses a record of `fspec` then `items`, and checks that its typed form re-encodes to the same bytes.
fn parse(record: &'static [u8]) -> Repr<'static> {
    let view = Record::new_checked(record).unwrap();
    assert_eq!(view.len(), record.len());
    let repr = Repr::parse(&view);
    let mut out = [0u8; 64];
    let len = repr.emit(&mut out).unwrap();
    assert_eq!(&out[..len], record);
    repr
}

#[test]
fn north_marker_with_rotation_period() {
    // FRN 1 010, 2 000, 3 030, 5 041.
    let repr = parse(&[0xe8, 0x19, 0x0e, 0x01, 0x3a, 0x69, 0x2b, 0x02, 0x00]);
    assert_eq!(repr.data_source, Some(DataSource { sac: 25, sic: 14 }));
    assert_eq!(repr.message_type, Some(cat034::MessageType::NORTH_MARKER));
    assert_eq!(repr.time_of_day.unwrap().raw, 0x3a692b);
    assert_eq!(repr.rotation_period.unwrap().seconds(), 4.0);
}

#[test]
fn sector_number_i020() {
    let repr = parse(&[0x10, 0xc0]);
    assert_eq!(repr.sector.unwrap().azimuth_deg(), 270.0);
    assert_eq!(azbias_asterix::item::Sector::from_azimuth_deg(-90.0).unwrap().0, 0xc0);
}

#[test]
fn system_status_i050_compound_with_two_octet_mode_s_part() {
    let status = parse(&[0x04, 0x84, 0x44, 0x4e, 0x00]).system_status.unwrap();
    assert_eq!(
        status,
        cat034::SystemStatus {
            common: Some(0x44),
            mode_s: Some([0x4e, 0x00]),
            ..Default::default()
        }
    );
    assert!(!status.inhibited());
    // A primary bit in a spare position is an error.
    assert_eq!(
        Record::new_checked(&[0x04, 0x40, 0x00]).unwrap_err(),
        Error::InvalidItem { frn: 6 }
    );
}

#[test]
fn processing_mode_i060_compound() {
    let mode = parse(&[0x02, 0x94, 0x10, 0x20, 0x40]).processing_mode.unwrap();
    assert_eq!(
        mode,
        cat034::ProcessingMode {
            common: Some(0x10),
            psr: Some(0x20),
            mode_s: Some(0x40),
            ssr: None
        }
    );
}

#[test]
fn message_counts_i070_repetitive() {
    let counts = parse(&[0x01, 0x80, 0x02, 0x08, 0x05, 0x28, 0x0a])
        .message_counts
        .unwrap();
    let decoded: Vec<_> = counts.elements().map(cat034::MessageCount::from_bytes).collect();
    assert_eq!(
        decoded.iter().map(|c| (c.kind, c.count)).collect::<Vec<_>>(),
        [(1, 5), (5, 10)]
    );
    assert_eq!(decoded[1].to_bytes(), [0x28, 0x0a]);
    assert_eq!(
        Repetitive::<2>::new_checked(&[0x02, 0x08, 0x05]),
        Err(Error::ValueOutOfRange)
    );
}

#[test]
fn polar_window_i100_data_filter_i110_and_position_i120() {
    let repr = parse(&[
        0x01, 0x70, 0x00, 0x80, 0x01, 0x00, 0x40, 0x00, 0x80, 0x00, 0x04, 0x03, 0x0c, 0x1e, 0xfb, 0xdd, 0x0b, 0xaa,
        0xa2,
    ]);
    let window = repr.polar_window.unwrap();
    assert_eq!(
        (window.rho_start_nm(), window.rho_end_nm(), window.theta_start),
        (0.5, 1.0, 0x4000)
    );
    assert_eq!(repr.data_filter, Some(cat034::DataFilter(4)));
    let position = repr.source_position.unwrap();
    assert_eq!(
        (position.height_m, position.latitude, position.longitude),
        (780, 2_030_557, 764_578)
    );
    // The reference dump prints 43.5710220 and 16.4060624: its LSB is 180/2^23 rounded to 2.1457e-5.
    assert_eq!(position.latitude_deg(), 2_030_557.0 * 180.0 / 8_388_608.0);
    assert!((position.latitude_deg() - 43.571_022_0).abs() < 1e-5);
    assert!((position.longitude_deg() - 16.406_062_4).abs() < 1e-5);
}

#[test]
fn collimation_error_i090_signed() {
    let error = parse(&[0x01, 0x08, 0xff, 0x80]).collimation_error.unwrap();
    assert_eq!(
        (error.range_nm(), error.azimuth_deg()),
        (-1.0 / 128.0, -128.0 * 360.0 / 16384.0)
    );
}

#[test]
fn reserved_expansion_and_special_purpose_skipped_by_len() {
    let repr = parse(&[0x01, 0x06, 0x02, 0xaa, 0x03, 0xbb, 0xcc]);
    assert_eq!(repr.reserved_expansion, Some(&[0x02, 0xaa][..]));
    assert_eq!(repr.special_purpose, Some(&[0x03, 0xbb, 0xcc][..]));
}
