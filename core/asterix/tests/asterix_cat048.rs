//! CAT048 item by item: each byte vector is decoded (typed values), re-encoded, and the typed values built by
//! hand encode to the same bytes.

use azbias_asterix::cat048::{self, Record, Repr};
use azbias_asterix::item::{Extended, FxSequence, Repetitive};
use azbias_asterix::{
    AircraftAddress, Callsign, CartesianPosition, DataSource, Error, FlightLevel, OctalCode, PolarPosition,
    PolarVelocity, TimeOfDay,
};

/// A record announcing only `frn`, with the item's bytes.
fn single_item_record(frn: u8, item: &[u8]) -> Vec<u8> {
    let octet = usize::from(frn - 1) / 7;
    let mut record: Vec<u8> = vec![0x01; octet];
    record.push(0x80 >> ((frn - 1) % 7));
    record.extend_from_slice(item);
    record
}

/// Parses the single-item record, checks the item's bytes, and that the typed record re-encodes identically.
fn parse_single(frn: u8, item: &[u8]) -> Repr<'static> {
    let bytes: &'static [u8] = single_item_record(frn, item).leak();
    let record = Record::new_checked(bytes).unwrap();
    assert_eq!(record.len(), bytes.len());
    assert_eq!(record.raw().item(frn), Some(item));
    let repr = Repr::parse(&record);
    let mut out = [0u8; 64];
    let len = repr.emit(&mut out).unwrap();
    assert_eq!(&out[..len], bytes, "FRN {frn} re-encodes");
    assert_eq!(repr.buffer_len(), len);
    repr
}

/// Encodes a typed record and returns its bytes.
fn emit(repr: &Repr<'_>) -> Vec<u8> {
    let mut out = [0u8; 128];
    let len = repr.emit(&mut out).unwrap();
    out[..len].to_vec()
}

#[test]
fn i010_data_source() {
    let repr = parse_single(1, &[0x19, 0xc9]);
    assert_eq!(repr.data_source, Some(DataSource { sac: 25, sic: 201 }));
    let built = Repr {
        data_source: Some(DataSource { sac: 25, sic: 201 }),
        ..Default::default()
    };
    assert_eq!(emit(&built), [0x80, 0x19, 0xc9]);
}

#[test]
fn i140_time_of_day() {
    let repr = parse_single(2, &[0x35, 0x6d, 0x4d]);
    assert_eq!(repr.time_of_day.unwrap().seconds(), 27_354.601_562_5);
    assert_eq!(
        TimeOfDay::from_seconds(27_354.601_562_5).unwrap().to_bytes(),
        [0x35, 0x6d, 0x4d]
    );
    // Wraps into the day.
    assert_eq!(TimeOfDay::from_seconds(86_400.5).unwrap().seconds(), 0.5);
    assert_eq!(TimeOfDay::from_seconds(f64::NAN), Err(Error::ValueOutOfRange));
}

#[test]
fn i020_target_descriptor_one_octet() {
    let descriptor = parse_single(3, &[0xa0]).target_descriptor.unwrap();
    assert_eq!(descriptor.detection_type(), 5);
    assert!(!descriptor.simulated() && !descriptor.special_position() && !descriptor.extended_range());
}

#[test]
fn i020_target_descriptor_fx_extents() {
    // Octet 1 with FX, extension 1 (ERR, FOE/FRI = 3) with FX, extension 2 (ADSB populated and available).
    let descriptor = parse_single(3, &[0xa1, 0x47, 0xc0]).target_descriptor.unwrap();
    assert_eq!(descriptor.0.octets(), [0xa1, 0x47, 0xc0]);
    assert!(descriptor.extended_range());
    assert_eq!(descriptor.foe_fri(), 3);
    assert_eq!(descriptor.0.octet(2), 0xc0);
    assert_eq!(descriptor.0.octet(3), 0, "an extension not sent reads as zero");
    // Built from data bits: FX is set by the encoder.
    let built = cat048::TargetDescriptor(Extended::new(&[0xa0, 0x46, 0xc0]).unwrap());
    assert_eq!(built, descriptor);
    // Edition 1.32 defines six octets; a seventh is an error, not a silent truncation.
    let too_long = single_item_record(3, &[0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x00]);
    assert_eq!(
        Record::new_checked(&too_long).unwrap_err(),
        Error::InvalidItem { frn: 3 }
    );
    // An FX chain cut off by the end of the block.
    let cut = single_item_record(3, &[0xa1, 0x01]);
    assert_eq!(Record::new_checked(&cut).unwrap_err(), Error::TruncatedItem { frn: 3 });
}

#[test]
fn i040_measured_position() {
    let position = parse_single(4, &[0xc5, 0xaf, 0xf1, 0xe0]).measured_position.unwrap();
    assert_eq!(position.range_nm(), 50_607.0 / 256.0);
    assert_eq!(position.range_m(), 50_607.0 / 256.0 * 1852.0);
    assert_eq!(position.azimuth_deg(), 61_920.0 * 360.0 / 65_536.0);
    let built = PolarPosition::<8>::from_range_azimuth(50_607.0 / 256.0, 61_920.0 * 360.0 / 65_536.0).unwrap();
    assert_eq!(built, position);
    assert_eq!(
        PolarPosition::<8>::from_range_azimuth(10.0, -90.0).unwrap().theta,
        49_152
    );
    assert_eq!(
        PolarPosition::<8>::from_range_azimuth(256.0, 0.0),
        Err(Error::ValueOutOfRange)
    );
}

#[test]
fn i070_mode3a_code() {
    let code = parse_single(5, &[0x02, 0x00]).mode3a.unwrap();
    assert_eq!((code.code, code.to_string()), (0o1000, "1000".to_string()));
    let flagged = parse_single(5, &[0xef, 0xff]).mode3a.unwrap();
    assert!(flagged.not_validated && flagged.garbled && flagged.not_from_reply);
    assert_eq!(flagged.to_string(), "7777");
    assert_eq!(OctalCode::new(0o7500).to_bytes(), [0x0f, 0x40]);
}

#[test]
fn i090_flight_level_positive_and_negative() {
    assert_eq!(
        parse_single(6, &[0x05, 0x28]).flight_level.unwrap().flight_level(),
        330.0
    );
    // 14-bit two's complement, LSB 1/4 FL: 0x3FFC is -4 quarters, FL -1 (Wireshark 4.0.17 reads it unsigned).
    let minus_one = parse_single(6, &[0x3f, 0xfc]).flight_level.unwrap();
    assert_eq!(
        (minus_one.quarters, minus_one.flight_level(), minus_one.feet()),
        (-4, -1.0, -100.0)
    );
    assert_eq!(
        parse_single(6, &[0x3f, 0xff]).flight_level.unwrap().flight_level(),
        -0.25
    );
    assert_eq!(parse_single(6, &[0x20, 0x00]).flight_level.unwrap().quarters, -8192);
    let flagged = parse_single(6, &[0xc0, 0x04]).flight_level.unwrap();
    assert!(flagged.not_validated && flagged.garbled);
    assert_eq!(flagged.flight_level(), 1.0);
    assert_eq!(FlightLevel::from_flight_level(-1.0).unwrap().to_bytes(), [0x3f, 0xfc]);
    assert_eq!(FlightLevel::from_flight_level(2048.0), Err(Error::ValueOutOfRange));
}

#[test]
fn i130_plot_characteristics_compound() {
    let characteristics = parse_single(7, &[0xe0, 0x20, 0x05, 0xb0]).plot_characteristics.unwrap();
    assert_eq!(characteristics.ssr_runlength, Some(0x20));
    assert_eq!(characteristics.ssr_replies, Some(5));
    assert_eq!(characteristics.ssr_amplitude_dbm, Some(-80));
    assert_eq!(characteristics.psr_runlength, None);
    // The last subfield alone.
    let apd = parse_single(7, &[0x02, 0xff]).plot_characteristics.unwrap();
    assert_eq!(
        apd,
        cat048::PlotCharacteristics {
            azimuth_difference: Some(-1),
            ..Default::default()
        }
    );
    // A primary octet with FX announcing a subfield the item does not define.
    let undefined = single_item_record(7, &[0x01, 0x80, 0x00]);
    assert_eq!(
        Record::new_checked(&undefined).unwrap_err(),
        Error::InvalidItem { frn: 7 }
    );
}

#[test]
fn i220_aircraft_address_and_i240_identification() {
    assert_eq!(
        parse_single(8, &[0x3c, 0x66, 0x0c]).aircraft_address,
        Some(AircraftAddress(0x3c660c))
    );
    let callsign = parse_single(9, &[0x10, 0xc2, 0x36, 0xd4, 0x18, 0x20])
        .aircraft_identification
        .unwrap();
    assert_eq!(callsign.to_string(), "DLH65A");
    assert_eq!(&callsign.ascii(), b"DLH65A  ");
    assert_eq!(Callsign::new("DLH65A").unwrap(), callsign);
    assert_eq!(Callsign::new("dlh65a"), Err(Error::ValueOutOfRange));
    assert_eq!(Callsign::new("TOOLONGID"), Err(Error::ValueOutOfRange));
}

/// A real radar pads I048/240 with code 0 instead of spaces (`M A E 0 1 9` then two zero codes); Wireshark shows
/// `MAE019`. An unknown code still reads as `?`.
#[test]
fn i240_zero_padding_reads_as_spaces_and_is_trimmed() {
    let callsign = parse_single(9, &[0x34, 0x11, 0x70, 0xc7, 0x90, 0x00])
        .aircraft_identification
        .unwrap();
    assert_eq!(&callsign.ascii(), b"MAE019  ");
    assert_eq!(callsign.to_string(), "MAE019");
    // The same callsign padded with real spaces (code 32) is the one the encoder writes.
    assert_eq!(
        Callsign::new("MAE019").unwrap().to_bytes(),
        [0x34, 0x11, 0x70, 0xc7, 0x98, 0x20]
    );
    // Code 27 (between Z and space) is outside the alphabet.
    let unknown = parse_single(9, &[0x6c, 0x00, 0x00, 0x00, 0x00, 0x00])
        .aircraft_identification
        .unwrap();
    assert_eq!(&unknown.ascii(), b"?       ");
}

#[test]
fn i250_bds_registers() {
    let item = [
        0x02, 0xc0, 0x78, 0x00, 0x31, 0xbc, 0x00, 0x00, 0x40, 1, 2, 3, 4, 5, 6, 7, 0x50,
    ];
    let registers = parse_single(10, &item).bds_registers.unwrap();
    let addresses: Vec<u8> = registers
        .elements()
        .map(|r| cat048::BdsRegister::from_bytes(r).address)
        .collect();
    assert_eq!((registers.len(), addresses), (2, vec![0x40, 0x50]));
    assert_eq!(Repetitive::<8>::new_checked(&item[..9]), Err(Error::ValueOutOfRange));
    let cut = single_item_record(10, &item[..12]);
    assert_eq!(Record::new_checked(&cut).unwrap_err(), Error::TruncatedItem { frn: 10 });
}

#[test]
fn i161_track_number_ignores_spare_bits() {
    assert_eq!(
        parse_single(11, &[0x0d, 0xeb]).track_number,
        Some(cat048::TrackNumber(3563))
    );
    let record = Record::new_checked(&[0x01, 0x10, 0xfd, 0xeb]).unwrap();
    assert_eq!(record.track_number(), Some(cat048::TrackNumber(0xdeb)));
}

#[test]
fn i042_calculated_position_signed() {
    let position = parse_single(12, &[0xff, 0x80, 0x00, 0x80]).calculated_position.unwrap();
    assert_eq!((position.x_nm(), position.y_nm()), (-1.0, 1.0));
    assert_eq!(CartesianPosition::<7>::from_nm(-1.0, 1.0).unwrap(), position);
}

#[test]
fn i200_velocity() {
    let velocity = parse_single(13, &[0x07, 0xb9, 0x58, 0x2e]).velocity.unwrap();
    assert!((velocity.ground_speed_kt() - 434.399_414_1).abs() < 1e-6);
    assert!((velocity.heading_deg() - 124.002_685_5).abs() < 1e-6);
    let built = PolarVelocity::from_speed_heading(velocity.ground_speed_kt(), velocity.heading_deg()).unwrap();
    assert_eq!(built, velocity);
}

#[test]
fn i170_track_status_one_and_two_octets() {
    let short = parse_single(14, &[0x40]).track_status.unwrap();
    assert_eq!((short.sensor_type(), short.end_of_track()), (2, false));
    let long = parse_single(14, &[0x41, 0x80]).track_status.unwrap();
    assert!(long.end_of_track());
}

#[test]
fn i210_track_quality() {
    let quality = parse_single(15, &[0x80, 0x40, 0x10, 0x20]).track_quality.unwrap();
    assert_eq!((quality.sigma_x_nm(), quality.sigma_y_nm()), (1.0, 0.5));
    assert_eq!(quality.sigma_heading_deg(), 32.0 * 360.0 / 4096.0);
}

#[test]
fn i030_warnings_fx_extents() {
    let warnings = parse_single(16, &[0x03, 0x05, 0x08]).warnings.unwrap();
    assert_eq!(warnings.values().collect::<Vec<_>>(), [1, 2, 4]);
    assert_eq!(FxSequence::new_checked(&[0x03, 0x05, 0x08]).unwrap(), warnings);
    assert_eq!(FxSequence::new_checked(&[0x03]), Err(Error::ValueOutOfRange));
}

#[test]
fn i080_i100_confidence_items_kept_as_sent() {
    assert_eq!(parse_single(17, &[0x0f, 0xff]).mode3a_confidence, Some([0x0f, 0xff]));
    assert_eq!(
        parse_single(18, &[0xc3, 0x21, 0x0a, 0xbc]).mode_c_code,
        Some([0xc3, 0x21, 0x0a, 0xbc])
    );
}

#[test]
fn i110_measured_height_signed() {
    assert_eq!(parse_single(19, &[0x00, 0x64]).measured_height.unwrap().feet(), 2_500.0);
    assert_eq!(parse_single(19, &[0x3f, 0xff]).measured_height.unwrap().feet(), -25.0);
}

#[test]
fn i120_radial_doppler_compound() {
    let calculated = parse_single(20, &[0x80, 0x83, 0xff]).radial_doppler.unwrap();
    assert_eq!(calculated.calculated(), Some((-1, true)));
    assert_eq!(calculated.raw_speeds().count(), 0);
    let raw = parse_single(20, &[0x40, 0x01, 0x00, 0x10, 0x00, 0x20, 0x0b, 0xb8])
        .radial_doppler
        .unwrap();
    assert_eq!(raw.calculated(), None);
    let speeds: Vec<_> = raw
        .raw_speeds()
        .map(|s| (s.speed, s.ambiguity, s.frequency_mhz))
        .collect();
    assert_eq!(speeds, [(16, 32, 3000)]);
}

#[test]
fn i230_communications() {
    let communications = parse_single(21, &[0x20, 0xf5]).communications.unwrap();
    assert_eq!((communications.capability(), communications.flight_status()), (1, 0));
    assert!(communications.specific_services() && communications.altitude_25ft());
    assert_eq!(communications.bds10_bits37_40(), 5);
}

#[test]
fn i260_i055_i050_i065_i060_kept_or_typed() {
    assert_eq!(
        parse_single(22, &[1, 2, 3, 4, 5, 6, 7]).acas_advisory,
        Some([1, 2, 3, 4, 5, 6, 7])
    );
    assert_eq!(parse_single(23, &[0x1f]).mode1, Some([0x1f]));
    assert_eq!(parse_single(24, &[0x07, 0x77]).mode2.unwrap().to_string(), "3567");
    assert_eq!(parse_single(25, &[0x1f]).mode1_confidence, Some([0x1f]));
    assert_eq!(parse_single(26, &[0x0f, 0xff]).mode2_confidence, Some([0x0f, 0xff]));
}

#[test]
fn special_purpose_and_reserved_expansion_skipped_by_len() {
    assert_eq!(
        parse_single(27, &[0x03, 0xaa, 0xbb]).special_purpose,
        Some(&[0x03, 0xaa, 0xbb][..])
    );
    assert_eq!(parse_single(28, &[0x01]).reserved_expansion, Some(&[0x01][..]));
    // A LEN of zero cannot count itself.
    let zero = single_item_record(28, &[0x00]);
    assert_eq!(Record::new_checked(&zero).unwrap_err(), Error::InvalidItem { frn: 28 });
    // Items after RE and SP still decode: two records back to back, the first ending in SP and RE.
    let mut two = single_item_record(27, &[0x04, 1, 2, 3]);
    two[3] |= 0x02; // announce RE as well
    two.extend_from_slice(&[0x02, 0x99]);
    two.extend_from_slice(&[0x80, 0x19, 0xc9]);
    let first = Record::new_checked(&two).unwrap();
    assert_eq!(first.reserved_expansion(), Some(&[0x02, 0x99][..]));
    let second = Record::new_checked(&two[first.len()..]).unwrap();
    assert_eq!(second.data_source(), Some(DataSource { sac: 25, sic: 201 }));
}

#[test]
fn emit_checks_items_given_as_bytes() {
    let bad_len = Repr {
        special_purpose: Some(&[0x05, 0x01]),
        ..Default::default()
    };
    assert!(bad_len.emit(&mut [0u8; 16]).is_err());
    let short = Repr {
        special_purpose: Some(&[0x03, 0x01]),
        data_source: Some(DataSource { sac: 1, sic: 2 }),
        ..Default::default()
    };
    assert!(short.emit(&mut [0u8; 16]).is_err());
    let fits = Repr {
        special_purpose: Some(&[0x02, 0x01]),
        ..Default::default()
    };
    assert_eq!(
        fits.emit(&mut [0u8; 2]),
        Err(Error::BufferTooSmall {
            needed: 6,
            available: 2
        })
    );
}

#[test]
fn encoder_writes_the_shortest_fspec() {
    let repr = Repr {
        data_source: Some(DataSource { sac: 1, sic: 2 }),
        track_number: Some(cat048::TrackNumber(7)),
        ..Default::default()
    };
    // FRN 1 in octet 1, FRN 11 in octet 2: two FSPEC octets.
    assert_eq!(emit(&repr), [0x81, 0x10, 0x01, 0x02, 0x00, 0x07]);
}
