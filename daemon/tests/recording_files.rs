//! `azbias decode` on recordings written here in every supported format from the same encoded data blocks: each
//! is recognised, decodes to the same records as the raw blocks, with offsets that point at the records and the
//! recorder's time stamps; damaged files give errors at the damaged byte and decoding resumes after them.

use std::borrow::Cow;
use std::path::PathBuf;
use std::process::Command;
use std::time::Duration;

use azbias_core::asterix::cat034::{self, MessageType};
use azbias_core::asterix::cat048::{self, TrackNumber};
use azbias_core::asterix::{BlockWriter, DataSource, FlightLevel, OctalCode, PolarPosition, TimeOfDay};
use etherparse::{LinuxSllPacketType, PacketBuilder};
use pcap_file::pcap::{PcapHeader, PcapPacket, PcapWriter};
use pcap_file::pcapng::blocks::enhanced_packet::EnhancedPacketBlock;
use pcap_file::pcapng::blocks::interface_description::{InterfaceDescriptionBlock, InterfaceDescriptionOption};
use pcap_file::pcapng::PcapNgWriter;
use pcap_file::{DataLink, TsResolution};
use serde_json::Value;

/// The time of day of block `index`: 10:00:00 plus `index` seconds.
fn block_time_s(index: usize) -> f64 {
    36_000.0 + index as f64
}

/// What [`blocks`] holds: 3 north markers and 9 plots.
const RECORDS: usize = 12;

/// 2016-05-05T00:00:00Z, the day of the captures.
const CAPTURE_DAY: Duration = Duration::from_secs(1_462_406_400);

/// Nine data blocks: CAT048 blocks of one or two plots, every third block a CAT034 north marker.
fn blocks() -> Vec<Vec<u8>> {
    (0..9)
        .map(|index| {
            let time = Some(TimeOfDay::from_seconds(block_time_s(index)).expect("time"));
            let source = Some(DataSource { sac: 25, sic: 201 });
            let mut buffer = [0u8; 256];
            if index % 3 == 2 {
                let mut block = BlockWriter::new(&mut buffer, cat034::CATEGORY).expect("block");
                let north = cat034::Repr {
                    data_source: source,
                    message_type: Some(MessageType::NORTH_MARKER),
                    time_of_day: time,
                    ..Default::default()
                };
                block.push(&north).expect("record");
                return block.finish().to_vec();
            }
            let mut block = BlockWriter::new(&mut buffer, cat048::CATEGORY).expect("block");
            for plot in 0..=index % 3 {
                let step = (index * 3 + plot) as f64;
                let record = cat048::Repr {
                    data_source: source,
                    time_of_day: time,
                    measured_position: Some(PolarPosition::from_range_azimuth(20.0 + step, 11.25 * step).expect("pos")),
                    mode3a: Some(OctalCode::new(0o1200 + plot as u16)),
                    flight_level: Some(FlightLevel::from_flight_level(100.0 + step).expect("level")),
                    track_number: Some(TrackNumber(index as u16)),
                    ..Default::default()
                };
                block.push(&record).expect("record");
            }
            block.finish().to_vec()
        })
        .collect()
}

fn raw_file(blocks: &[Vec<u8>]) -> Vec<u8> {
    blocks.concat()
}

/// FINAL: u16 length of the whole record, error/board, line, day, time of day in 10 ms, the block, `A5A5A5A5`.
fn final_file(blocks: &[Vec<u8>]) -> Vec<u8> {
    let mut file = Vec::new();
    for (index, block) in blocks.iter().enumerate() {
        let centiseconds = (block_time_s(index) * 100.0) as u32;
        file.extend_from_slice(&((block.len() + 12) as u16).to_be_bytes());
        file.extend_from_slice(&[0, 1, 5]);
        file.extend_from_slice(&centiseconds.to_be_bytes()[1..]);
        file.extend_from_slice(block);
        file.extend_from_slice(&[0xA5; 4]);
    }
    file
}

/// GPS: a 2200-byte header, then each block and a 10-byte trailer with the time of day (1/128 s) at bytes 6..9.
fn gps_file(blocks: &[Vec<u8>]) -> Vec<u8> {
    let mut file = vec![0xCD; 2200];
    for (index, block) in blocks.iter().enumerate() {
        let ticks = (block_time_s(index) * 128.0) as u32;
        file.extend_from_slice(block);
        file.extend_from_slice(&[0x11, 0xD2, 0x8F, 0x0A, 0, 0]);
        file.extend_from_slice(&ticks.to_be_bytes()[1..]);
        file.push(0);
    }
    file
}

/// ORADIS: u16 byte count (6-byte header included), u32 time of day in ms, the block.
fn oradis_frames(blocks: &[Vec<u8>], first_index: usize) -> Vec<u8> {
    let mut frames = Vec::new();
    for (index, block) in blocks.iter().enumerate() {
        let millis = (block_time_s(first_index + index) * 1000.0) as u32;
        frames.extend_from_slice(&((block.len() + 6) as u16).to_be_bytes());
        frames.extend_from_slice(&millis.to_be_bytes());
        frames.extend_from_slice(block);
    }
    frames
}

#[derive(Clone, Copy)]
enum Link {
    Ethernet,
    LinuxCooked,
}

/// One UDP frame (IPv4) carrying `payload`.
fn udp_frame(link: Link, payload: &[u8]) -> Vec<u8> {
    let (source, destination) = ([10, 0, 0, 1], [239, 0, 0, 1]);
    let mut frame = Vec::new();
    match link {
        Link::Ethernet => PacketBuilder::ethernet2([2, 0, 0, 0, 0, 1], [1, 0, 0x5e, 0, 0, 1])
            .ipv4(source, destination, 16)
            .udp(40_000, 8600)
            .write(&mut frame, payload),
        Link::LinuxCooked => PacketBuilder::linux_sll(LinuxSllPacketType::HOST, 6, [2, 0, 0, 0, 0, 1, 0, 0])
            .ipv4(source, destination, 16)
            .udp(40_000, 8600)
            .write(&mut frame, payload),
    }
    .expect("frame");
    frame
}

/// A TCP segment: captures have other traffic, which the reader passes over.
fn tcp_frame() -> Vec<u8> {
    let builder = PacketBuilder::ethernet2([2, 0, 0, 0, 0, 1], [2, 0, 0, 0, 0, 2])
        .ipv4([10, 0, 0, 1], [10, 0, 0, 2], 64)
        .tcp(22, 50_000, 1, 1024);
    let mut frame = Vec::new();
    builder.write(&mut frame, b"not asterix").expect("frame");
    frame
}

/// The capture time of datagram `index`: block time plus 250 ms (to see the fraction).
fn capture_time(first_block: usize) -> Duration {
    CAPTURE_DAY + Duration::from_secs_f64(block_time_s(first_block) + 0.25)
}

/// UDP payloads of two blocks each (several blocks per datagram), as data blocks or as ORADIS frames.
fn datagrams(blocks: &[Vec<u8>], oradis: bool) -> Vec<(Duration, Vec<u8>)> {
    let pairs = blocks.chunks(2).enumerate();
    pairs
        .map(|(pair, two)| {
            let payload = if oradis {
                oradis_frames(two, pair * 2)
            } else {
                two.concat()
            };
            (capture_time(pair * 2), payload)
        })
        .collect()
}

fn pcap_file(link: Link, resolution: TsResolution, datagrams: &[(Duration, Vec<u8>)]) -> Vec<u8> {
    let datalink = match link {
        Link::Ethernet => DataLink::ETHERNET,
        Link::LinuxCooked => DataLink::LINUX_SLL,
    };
    let header = PcapHeader {
        datalink,
        ts_resolution: resolution,
        ..Default::default()
    };
    let mut writer = PcapWriter::with_header(Vec::new(), header).expect("pcap header");
    let mut write = |timestamp: Duration, frame: &[u8]| {
        let packet = PcapPacket {
            timestamp,
            orig_len: frame.len() as u32,
            data: Cow::Borrowed(frame),
        };
        writer.write_packet(&packet).expect("packet");
    };
    for (timestamp, payload) in datagrams {
        if matches!(link, Link::Ethernet) {
            write(*timestamp, &tcp_frame());
        }
        write(*timestamp, &udp_frame(link, payload));
    }
    writer.into_writer()
}

/// pcapng with two Ethernet interfaces: 0 stamps in nanoseconds (if_tsresol 9), 1 in the default microseconds.
/// Datagrams alternate between them.
fn pcapng_file(datagrams: &[(Duration, Vec<u8>)]) -> Vec<u8> {
    let mut writer = PcapNgWriter::new(Vec::new()).expect("section header");
    let nanosecond_interface = InterfaceDescriptionBlock {
        linktype: DataLink::ETHERNET,
        snaplen: 65_535,
        options: vec![InterfaceDescriptionOption::IfTsResol(9)],
    };
    writer.write_pcapng_block(nanosecond_interface).expect("interface");
    writer
        .write_pcapng_block(InterfaceDescriptionBlock::new(DataLink::ETHERNET, 65_535))
        .expect("interface");
    for (index, (timestamp, payload)) in datagrams.iter().enumerate() {
        let interface = (index % 2) as u32;
        // pcap-file 2.0 writes the Duration's nanoseconds as the raw tick count: give it the interface's ticks.
        let ticks = if interface == 0 {
            timestamp.as_nanos()
        } else {
            timestamp.as_micros()
        };
        let frame = udp_frame(Link::Ethernet, payload);
        let packet = EnhancedPacketBlock {
            interface_id: interface,
            timestamp: Duration::from_nanos(ticks as u64),
            original_len: frame.len() as u32,
            data: Cow::Borrowed(&frame),
            options: vec![],
        };
        writer.write_pcapng_block(packet).expect("packet");
    }
    writer.into_inner()
}

fn write_temporary(name: &str, bytes: &[u8]) -> PathBuf {
    let path = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    std::fs::write(&path, bytes).expect("temporary file");
    path
}

struct Run {
    success: bool,
    lines: Vec<Value>,
    stderr: String,
}

fn azbias_decode(arguments: &[&str], path: &PathBuf) -> Run {
    let output = Command::new(env!("CARGO_BIN_EXE_azbias"))
        .arg("decode")
        .args(arguments)
        .arg(path)
        .output();
    let output = output.expect("azbias runs");
    let lines = String::from_utf8(output.stdout).expect("UTF-8 output");
    Run {
        success: output.status.success(),
        lines: lines
            .lines()
            .map(|line| serde_json::from_str(line).expect("JSON line"))
            .collect(),
        stderr: String::from_utf8(output.stderr).expect("UTF-8 errors"),
    }
}

/// A record line without what depends on the carriage (offset, recorder time).
fn carried_values(line: &Value) -> Value {
    let mut values = line.clone();
    let object = values.as_object_mut().expect("a JSON object");
    for carriage in ["offset", "recorded_unix_s", "recorded_tod_s"] {
        object.remove(carriage);
    }
    values
}

fn every_format(blocks: &[Vec<u8>]) -> Vec<(&'static str, Vec<u8>)> {
    vec![
        ("raw", raw_file(blocks)),
        ("final", final_file(blocks)),
        ("gps", gps_file(blocks)),
        ("oradis", oradis_frames(blocks, 0)),
        (
            "pcap",
            pcap_file(Link::Ethernet, TsResolution::MicroSecond, &datagrams(blocks, false)),
        ),
        (
            "pcap-oradis",
            pcap_file(Link::Ethernet, TsResolution::NanoSecond, &datagrams(blocks, true)),
        ),
        ("pcapng", pcapng_file(&datagrams(blocks, false))),
        ("pcapng-oradis", pcapng_file(&datagrams(blocks, true))),
    ]
}

#[test]
fn every_format_is_recognised_and_decodes_like_the_raw_blocks() {
    let blocks = blocks();
    let raw = azbias_decode(&["--raw"], &write_temporary("formats.raw", &raw_file(&blocks)));
    assert!(raw.success && raw.stderr.is_empty(), "{}", raw.stderr);
    assert_eq!(raw.lines.len(), RECORDS);
    let expected: Vec<Value> = raw.lines.iter().map(carried_values).collect();

    for (format, bytes) in every_format(&blocks) {
        let path = write_temporary(&format!("formats.{format}"), &bytes);
        let stats = azbias_decode(&["--stats"], &path);
        assert_eq!(stats.lines[0]["format"], format, "{format}: recognised as");
        assert_eq!(
            stats.lines[0]["records_by_category"],
            serde_json::json!({"34": 3, "48": 9}),
            "{format}"
        );

        let decoded = azbias_decode(&["--raw"], &path);
        assert!(
            decoded.success && decoded.stderr.is_empty(),
            "{format}: {}",
            decoded.stderr
        );
        let values: Vec<Value> = decoded.lines.iter().map(carried_values).collect();
        assert_eq!(values, expected, "{format}");
        for line in &decoded.lines {
            let offset = line["offset"].as_u64().expect("offset") as usize;
            let record = line["record_hex"].as_str().expect("record bytes");
            let at_offset: String = bytes[offset..offset + record.len() / 2]
                .iter()
                .map(|b| format!("{b:02x}"))
                .collect();
            assert_eq!(at_offset, record, "{format}: the offset points at the record");
        }
    }
}

#[test]
fn recorder_time_stamps_are_reported() {
    let blocks = blocks();
    for (format, bytes) in every_format(&blocks) {
        let decoded = azbias_decode(&[], &write_temporary(&format!("times.{format}"), &bytes));
        for line in &decoded.lines {
            let tod = line["tod_s"].as_f64().expect("tod_s");
            match format {
                "raw" => assert!(line.get("recorded_unix_s").is_none() && line.get("recorded_tod_s").is_none()),
                // Captures of data blocks carry the capture time: 250 ms after the first block of the datagram.
                "pcap" | "pcapng" => {
                    let capture = line["recorded_unix_s"].as_f64().expect("capture time") - CAPTURE_DAY.as_secs_f64();
                    assert!(
                        [0.25, -0.75].iter().any(|lag| (capture - tod - lag).abs() < 1e-6),
                        "{format}: {line}"
                    );
                }
                // Recorders stamp each block with its time.
                _ => assert_eq!(line["recorded_tod_s"].as_f64(), Some(tod), "{format}: {line}"),
            }
        }
    }
}

#[test]
fn linux_cooked_capture_decodes() {
    let blocks = blocks();
    let path = write_temporary(
        "sll.pcap",
        &pcap_file(Link::LinuxCooked, TsResolution::MicroSecond, &datagrams(&blocks, false)),
    );
    let decoded = azbias_decode(&[], &path);
    assert!(decoded.success && decoded.stderr.is_empty(), "{}", decoded.stderr);
    assert_eq!(decoded.lines.len(), RECORDS);
}

#[test]
fn format_option_overrides_detection() {
    let path = write_temporary("override.final", &final_file(&blocks()));
    let as_oradis = azbias_decode(&["--stats", "--format", "oradis"], &path);
    assert_eq!(as_oradis.lines[0]["format"], "oradis");
    assert_ne!(as_oradis.lines[0]["errors"], 0, "FINAL records are not ORADIS frames");
}

/// Offsets of each block in a FINAL file.
fn final_record_offsets(blocks: &[Vec<u8>]) -> Vec<usize> {
    blocks
        .iter()
        .scan(0, |offset, block| {
            Some(std::mem::replace(offset, *offset + block.len() + 12))
        })
        .collect()
}

#[test]
fn damaged_final_record_is_reported_at_its_offset_and_the_rest_decodes() {
    let blocks = blocks();
    let mut file = final_file(&blocks);
    let offsets = final_record_offsets(&blocks);
    // Break the trailer of record 4 (a CAT048 block of two plots).
    let damaged = offsets[4];
    file[offsets[5] - 1] = 0;
    let decoded = azbias_decode(&[], &write_temporary("damaged.final", &file));
    assert!(decoded.success, "records were read, so the exit code is 0");
    assert_eq!(
        decoded.lines.len(),
        RECORDS - 2,
        "all but the two plots of the damaged record"
    );
    let expected = format!(
        "byte {damaged}: FINAL trailer is [A5, A5, A5, 00], expected [A5, A5, A5, A5] (resumed at byte {})",
        offsets[5]
    );
    assert!(decoded.stderr.contains(&expected), "{}", decoded.stderr);
}

#[test]
fn garbage_between_raw_blocks_is_skipped() {
    let blocks = blocks();
    let garbage = [0xFF, 0x00, 0x00, 0x01];
    let mut file = blocks[..3].concat();
    let garbage_at = file.len();
    file.extend_from_slice(&garbage);
    file.extend_from_slice(&blocks[3..].concat());
    let decoded = azbias_decode(&[], &write_temporary("garbage.raw", &file));
    assert_eq!(decoded.lines.len(), RECORDS, "{}", decoded.stderr);
    let resumed = garbage_at + garbage.len();
    assert!(
        decoded.stderr.contains(&format!("byte {garbage_at}: ")),
        "{}",
        decoded.stderr
    );
    assert!(
        decoded.stderr.contains(&format!("(resumed at byte {resumed})")),
        "{}",
        decoded.stderr
    );
}

#[test]
fn damaged_pcap_record_header_is_skipped() {
    let blocks = blocks();
    let mut file = pcap_file(Link::Ethernet, TsResolution::MicroSecond, &datagrams(&blocks, false));
    // The second record is the first UDP frame (after a TCP frame): give it an impossible captured length.
    let tcp_record = 16 + tcp_frame().len();
    let damaged = 24 + tcp_record;
    file[damaged + 8..damaged + 12].copy_from_slice(&u32::MAX.to_le_bytes());
    let run = azbias_decode(&[], &write_temporary("damaged.pcap", &file));
    assert!(
        run.stderr.contains(&format!("byte {damaged}: capture: pcap record")),
        "{}",
        run.stderr
    );
    assert_eq!(
        run.lines.len(),
        RECORDS - 3,
        "the first datagram (blocks 0 and 1: three plots) is lost"
    );
}

#[test]
fn a_bad_record_loses_the_rest_of_its_block_only() {
    let mut blocks = blocks();
    // The first record of block 1 gets an FSPEC that announces nothing; without it, the record after it cannot
    // be found either.
    let record_offset = 3;
    blocks[1][record_offset] = 0;
    let file = raw_file(&blocks);
    let decoded = azbias_decode(&["--stats"], &write_temporary("bad_record.raw", &file));
    assert_eq!(decoded.lines[0]["records"], RECORDS - 2, "block 1's two plots are lost");
    assert_eq!(
        decoded.lines[0]["errors_by_kind"],
        serde_json::json!({"empty_record": 1})
    );
    assert_eq!(decoded.lines[0]["errors"], 1);
    let block_1_at = blocks[0].len();
    assert!(
        decoded
            .stderr
            .contains(&format!("byte {}: CAT048 record", block_1_at + record_offset)),
        "{}",
        decoded.stderr
    );
}

#[test]
fn truncated_recording_reads_up_to_the_cut() {
    let file = raw_file(&blocks());
    let cut = file.len() - 5;
    let decoded = azbias_decode(&[], &write_temporary("truncated.raw", &file[..cut]));
    assert!(decoded.success);
    assert_eq!(
        decoded.lines.len(),
        RECORDS - 1,
        "the last block (a north marker) is cut"
    );
    assert!(
        decoded.stderr.contains("(nothing readable after it)"),
        "{}",
        decoded.stderr
    );
}

#[test]
fn nothing_readable_fails() {
    let decoded = azbias_decode(&[], &write_temporary("nothing.raw", &[0xFF; 64]));
    assert!(!decoded.success, "no record could be read: the exit code says so");
    assert!(decoded.lines.is_empty());
    assert!(decoded.stderr.contains("byte 0: "), "{}", decoded.stderr);
}
