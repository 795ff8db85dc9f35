//! Decodes the sample recordings in ../shared/samples and compares with the reference dumps printed by
//! CroatiaControl's decoder (cat_034_048.txt, cat_001_002.txt).

use azbias_core::asterix::{blocks, cat001, cat002, cat034, cat048, Error, Record, TargetReport, TimeOfDay};
use std::path::Path;

/// The bytes of a sample file, or `None` (with a message) when the samples are not checked out beside the
/// workspace. With `CI` set a missing sample fails the test instead: CI must run these.
fn sample(name: &str) -> Option<Vec<u8>> {
    let candidates = [
        concat!(env!("CARGO_MANIFEST_DIR"), "/../../shared/samples"),
        concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/samples"),
    ];
    for directory in candidates {
        if let Ok(bytes) = std::fs::read(Path::new(directory).join(name)) {
            return Some(bytes);
        }
    }
    if std::env::var_os("CI").is_some() {
        panic!("sample {name} not found in {candidates:?}, and CI is set");
    }
    eprintln!("skipping: sample {name} not found in {candidates:?}");
    None
}

/// The record hex strings of a reference dump, in order.
fn dumped_records(dump: &str) -> Vec<Vec<u8>> {
    let mut records = Vec::new();
    let mut in_record = false;
    for line in dump.lines() {
        if line.starts_with("Data Record") {
            in_record = true;
        } else if line.starts_with("Data Block") {
            in_record = false;
        } else if let (true, Some(hex)) = (in_record, line.strip_prefix("HexData: ")) {
            records.push(hex_bytes(hex));
            in_record = false;
        }
    }
    records
}

fn hex_bytes(hex: &str) -> Vec<u8> {
    (0..hex.len())
        .step_by(2)
        .map(|i| u8::from_str_radix(&hex[i..i + 2], 16).unwrap())
        .collect()
}

/// The UDP payloads of a classic little-endian pcap of Ethernet/IPv4/UDP frames.
fn udp_payloads(pcap: &[u8]) -> Vec<&[u8]> {
    const GLOBAL_HEADER: usize = 24;
    const RECORD_HEADER: usize = 16;
    const ETHERNET: usize = 14;
    const UDP_HEADER: usize = 8;
    let mut payloads = Vec::new();
    let mut offset = GLOBAL_HEADER;
    while offset + RECORD_HEADER <= pcap.len() {
        let captured = u32::from_le_bytes(pcap[offset + 8..offset + 12].try_into().unwrap()) as usize;
        let frame = &pcap[offset + RECORD_HEADER..offset + RECORD_HEADER + captured];
        let ip = &frame[ETHERNET..];
        let ip_header = usize::from(ip[0] & 0x0f) * 4;
        let udp = &ip[ip_header..];
        let udp_len = usize::from(u16::from_be_bytes([udp[4], udp[5]]));
        payloads.push(&udp[UDP_HEADER..udp_len]);
        offset += RECORD_HEADER + captured;
    }
    payloads
}

#[test]
fn cat048_raw_is_the_dumped_dlh65a_record() {
    let Some(bytes) = sample("cat048.raw") else {
        return;
    };
    let mut blocks = blocks(&bytes);
    let block = blocks.next().unwrap().unwrap();
    assert!(blocks.next().is_none());
    assert_eq!((block.category(), block.length()), (48, 48));
    let mut records = block.records();
    let Some(Ok(Record::Cat048(record))) = records.next() else {
        panic!("no CAT048 record")
    };
    assert!(records.next().is_none());
    assert_eq!(record.len(), 45);

    let source = record.data_source().unwrap();
    assert_eq!((source.sac, source.sic), (25, 201));
    assert_eq!(record.time_of_day().unwrap().raw, 3_501_389);
    assert_eq!(record.time_of_day().unwrap().seconds(), 27_354.601_562_5);
    assert_eq!(record.target_descriptor().unwrap().detection_type(), 5);
    let position = record.measured_position().unwrap();
    assert_eq!((position.rho, position.theta), (50_607, 61_920));
    assert!((position.range_nm() - 197.683_593_8).abs() < 1e-7);
    assert!((position.azimuth_deg() - 340.136_718_8).abs() < 1e-7);
    assert_eq!(record.mode3a().unwrap().to_string(), "1000");
    assert_eq!(record.flight_level().unwrap().flight_level(), 330.0);
    assert_eq!(record.aircraft_address().unwrap().to_string(), "3C660C");
    assert_eq!(record.aircraft_identification().unwrap().to_string(), "DLH65A");
    let registers = record.bds_registers().unwrap();
    let register = cat048::BdsRegister::from_bytes(registers.elements().next().unwrap());
    assert_eq!(register.address, 0x40);
    assert_eq!(record.track_number().unwrap().0, 3563);
    let velocity = record.velocity().unwrap();
    assert!((velocity.ground_speed_kt() - 434.399_414_1).abs() < 1e-6);
    assert!((velocity.heading_deg() - 124.002_685_5).abs() < 1e-6);
    let status = record.track_status().unwrap();
    assert_eq!(
        (status.tentative(), status.sensor_type(), status.0.octets().len()),
        (false, 2, 2)
    );
    let communications = record.communications().unwrap();
    assert_eq!((communications.capability(), communications.bds10_bits37_40()), (1, 5));

    let report = TargetReport::from_cat048(&record).unwrap();
    assert_eq!(report.time_of_day_s, Some(27_354.601_562_5));
    assert!((report.range_m - 197.683_593_75 * 1852.0).abs() < 1e-6);
    assert_eq!(report.callsign.unwrap().to_string(), "DLH65A");

    // Re-encoding the typed record gives the same bytes.
    let repr = cat048::Repr::parse(&record);
    let mut buf = [0u8; 64];
    let len = repr.emit(&mut buf).unwrap();
    assert_eq!(&buf[..len], record.raw().bytes());
}

#[test]
fn cat034_raw_is_a_sector_crossing_with_status_and_mode() {
    let Some(bytes) = sample("cat034.raw") else {
        return;
    };
    let block = blocks(&bytes).next().unwrap().unwrap();
    let Some(Ok(Record::Cat034(record))) = block.records().next() else {
        panic!("no CAT034 record")
    };
    assert_eq!(record.len(), 13);
    assert_eq!(record.data_source().unwrap().sic, 14);
    assert_eq!(record.message_type(), Some(cat034::MessageType::SECTOR_CROSSING));
    assert_eq!(record.sector().unwrap().azimuth_deg(), 90.0);
    let status = record.system_status().unwrap();
    assert_eq!(
        (status.common, status.psr, status.ssr, status.mode_s),
        (Some(0x40), None, Some(0x40), None)
    );
    let mode = record.processing_mode().unwrap();
    assert_eq!(
        mode,
        cat034::ProcessingMode {
            common: Some(0),
            ..Default::default()
        }
    );
    let mut buf = [0u8; 32];
    let len = cat034::Repr::parse(&record).emit(&mut buf).unwrap();
    assert_eq!(&buf[..len], record.raw().bytes());
}

/// Every record of the pcap decodes, with the boundaries the reference decoder found, and re-encodes to the
/// same bytes.
#[test]
fn cat034_048_pcap_records_match_the_dump() {
    let (Some(pcap), Some(dump)) = (sample("cat_034_048.pcap"), sample("cat_034_048.txt")) else {
        return;
    };
    let expected = dumped_records(&String::from_utf8(dump).unwrap());
    let mut decoded = Vec::new();
    let (mut cat048_count, mut cat034_count, mut block_count) = (0, 0, 0);
    let mut buf = [0u8; 256];
    for datagram in udp_payloads(&pcap) {
        for block in blocks(datagram) {
            let block = block.unwrap();
            block_count += 1;
            for record in block.records() {
                let record = record.unwrap();
                let len = match record {
                    Record::Cat048(record) => {
                        cat048_count += 1;
                        // Records without a measured position (track-only updates) give no report.
                        match TargetReport::from_cat048(&record) {
                            Ok(report) => assert_eq!(report.source.sac, 25),
                            Err(error) => assert_eq!(error, Error::MissingItem { item: 40 }),
                        }
                        cat048::Repr::parse(&record).emit(&mut buf).unwrap()
                    }
                    Record::Cat034(record) => {
                        cat034_count += 1;
                        cat034::Repr::parse(&record).emit(&mut buf).unwrap()
                    }
                    other => panic!("unexpected {other:?}"),
                };
                assert_eq!(&buf[..len], record.raw().bytes());
                decoded.push(record.raw().bytes().to_vec());
            }
        }
    }
    assert_eq!((block_count, cat048_count, cat034_count), (120, 128, 34));
    assert_eq!(decoded, expected);
}

/// ORADIS framing inside UDP: each block after a u16 count (header included) and a 4-byte time.
#[test]
fn cat001_002_pcap_records_match_the_dump() {
    let (Some(pcap), Some(dump)) = (sample("cat_001_002.pcap"), sample("cat_001_002.txt")) else {
        return;
    };
    const ORADIS_HEADER: usize = 6;
    let expected = dumped_records(&String::from_utf8(dump).unwrap());
    let mut decoded = Vec::new();
    let mut last_full_time = None;
    for datagram in udp_payloads(&pcap) {
        let mut rest = datagram;
        while !rest.is_empty() {
            let count = usize::from(u16::from_be_bytes([rest[0], rest[1]]));
            for block in blocks(&rest[ORADIS_HEADER..count]) {
                for record in block.unwrap().records() {
                    let record = record.unwrap();
                    match record {
                        Record::Cat001(record) => check_cat001(&record, last_full_time),
                        Record::Cat002(record) => last_full_time = Some(check_cat002(&record)),
                        other => panic!("unexpected {other:?}"),
                    }
                    decoded.push(record.raw().bytes().to_vec());
                }
            }
            rest = &rest[count..];
        }
    }
    assert_eq!(decoded, expected);
}

fn check_cat001(record: &cat001::Record<'_>, time_reference: Option<TimeOfDay>) {
    assert!(record.is_track());
    let source = record.data_source().unwrap();
    assert_eq!((source.sac, source.sic), (25, 201));
    let report = TargetReport::from_cat001(record, time_reference).unwrap();
    if record.track_number() == Some(3762) {
        // The first record of the dump.
        assert_eq!(record.measured_position().unwrap().range_nm(), 236.992_187_5);
        assert!((report.azimuth_deg - 34.562_988_3).abs() < 1e-6);
        assert_eq!(record.mode3a().unwrap().to_string(), "1464");
        assert_eq!(report.flight_level, Some(370.0));
        assert_eq!(record.truncated_time().unwrap().raw, 32_781);
        assert_eq!(record.track_quality().unwrap().values().collect::<Vec<_>>(), [7]);
        assert!(record.track_status().unwrap().secondary());
    }
    if let Some(reference) = time_reference {
        let time = report.time_of_day_s.unwrap();
        assert!(
            (time - reference.seconds()).abs() < 256.0,
            "{time} far from {reference:?}"
        );
    }
}

fn check_cat002(record: &cat002::Record<'_>) -> TimeOfDay {
    assert_eq!(record.message_type(), Some(cat002::MessageType::SECTOR_CROSSING));
    assert_eq!(record.sector().unwrap().azimuth_deg(), 112.5);
    let time = record.time_of_day().unwrap();
    assert_eq!(time.seconds(), 45_826.179_687_5);
    time
}
