//! CAT001 (plot and track UAPs) and CAT002, including items sent in a random-field sequence.

use azbias_core::asterix::{cat001, cat002, Error, ItemId, TargetReport, TimeOfDay};

#[test]
fn cat001_plot_uap_is_chosen_by_typ() {
    // FRN 1 010, 2 020 (TYP 0: plot, sole SSR), 3 040, 4 070, 5 090 of the plot UAP.
    let bytes = [0xf8, 0x19, 0xc9, 0x20, 0x76, 0x7f, 0x18, 0x94, 0x03, 0x34, 0x05, 0xc8];
    let record = cat001::Record::new_checked(&bytes).unwrap();
    assert!(!record.is_track());
    assert_eq!(record.len(), bytes.len());
    let descriptor = record.target_descriptor().unwrap();
    assert_eq!((descriptor.track(), descriptor.detection()), (false, 2));
    assert_eq!(record.measured_position().unwrap().range_nm(), 30_335.0 / 128.0);
    assert_eq!(record.mode3a().unwrap().to_string(), "1464");
    assert_eq!(record.flight_level().unwrap().flight_level(), 370.0);
    assert_eq!(record.track_number(), None, "I001/161 is not in the plot UAP");
    let report = TargetReport::from_cat001(&record, None).unwrap();
    assert_eq!((report.time_of_day_s, report.flight_level), (None, Some(370.0)));
}

#[test]
fn cat001_truncated_time_resolves_near_the_reference() {
    // FRN 1 010, 2 020 (plot), 3 040, 7 141.
    let bytes = [0xe2, 0x19, 0xc9, 0x20, 0x76, 0x7f, 0x18, 0x94, 0x80, 0x0d];
    let record = cat001::Record::new_checked(&bytes).unwrap();
    let truncated = record.truncated_time().unwrap();
    // 45 826.18 s is 0x598117 ticks; the nearest time ending in 0x800D is 0x10A ticks (2.08 s) earlier.
    let reference = TimeOfDay::from_seconds(45_826.179_687_5).unwrap();
    let resolved = truncated.resolve(reference);
    assert_eq!(resolved.raw, 0x59800d);
    assert_eq!(resolved.seconds(), reference.seconds() - 266.0 / 128.0);
    let report = TargetReport::from_cat001(&record, Some(reference)).unwrap();
    assert_eq!(report.time_of_day_s, Some(resolved.seconds()));
}

#[test]
fn cat001_without_target_descriptor_is_an_error() {
    assert_eq!(
        cat001::Record::new_checked(&[0x80, 0x19, 0xc9]).unwrap_err(),
        Error::MissingTargetDescriptor
    );
    assert_eq!(
        cat001::Record::new_checked(&[0xc0, 0x19, 0xc9]).unwrap_err(),
        Error::TruncatedItem { frn: 2 }
    );
}

#[test]
fn cat002_sector_crossing_as_dumped() {
    let bytes = [0xf0, 0x19, 0xc9, 0x02, 0x50, 0x59, 0x81, 0x17];
    let record = cat002::Record::new_checked(&bytes).unwrap();
    assert_eq!(record.message_type(), Some(cat002::MessageType::SECTOR_CROSSING));
    assert_eq!(record.sector().unwrap().azimuth_deg(), 112.5);
    assert_eq!(record.time_of_day().unwrap().seconds(), 45_826.179_687_5);
    let mut out = [0u8; 16];
    let len = cat002::Repr::parse(&record).emit(&mut out).unwrap();
    assert_eq!(&out[..len], bytes);
}

#[test]
fn cat002_items_in_the_random_field_sequence_are_found() {
    // FSPEC: FRN 1 (010) and FRN 14 (RFS); the sequence carries FRN 2 (000) and FRN 4 (030).
    let bytes = [0x81, 0x02, 0x19, 0xc9, 0x02, 0x02, 0x01, 0x04, 0x59, 0x81, 0x17];
    let record = cat002::Record::new_checked(&bytes).unwrap();
    assert_eq!(record.len(), bytes.len());
    assert_eq!(record.message_type(), Some(cat002::MessageType::NORTH_MARKER));
    assert_eq!(record.time_of_day().unwrap().seconds(), 45_826.179_687_5);
    assert_eq!(record.raw().item_by_id(ItemId::RandomFieldSequencing).unwrap().len(), 7);
    // Re-encoded, the fields take their FSPEC positions.
    let mut out = [0u8; 16];
    let len = cat002::Repr::parse(&record).emit(&mut out).unwrap();
    assert_eq!(&out[..len], [0xd0, 0x19, 0xc9, 0x01, 0x59, 0x81, 0x17]);
    // An item sent twice (FSPEC and sequence) is an error.
    let twice = [0x81, 0x02, 0x19, 0xc9, 0x01, 0x01, 0x19, 0xc9];
    assert_eq!(
        cat002::Record::new_checked(&twice).unwrap_err(),
        Error::InvalidItem { frn: 14 }
    );
}
