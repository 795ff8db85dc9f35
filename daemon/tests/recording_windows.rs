//! `recording::read_file` over small windows (many window boundaries, records longer than the window, damage
//! across boundaries) gives exactly the chunks and errors of `recording::read` over the whole file, for every
//! format, on the sample recordings and on damaged copies of them.

use std::borrow::Cow;
use std::path::Path;
use std::time::Duration;

use azbias::recording::{self, Format, RecorderTime, RecordingError};
use pcap_file::pcap::PcapReader;
use pcap_file::pcapng::blocks::enhanced_packet::EnhancedPacketBlock;
use pcap_file::pcapng::blocks::interface_description::InterfaceDescriptionBlock;
use pcap_file::pcapng::PcapNgWriter;

/// A chunk or an error, owned, to compare readings.
type Item = Result<(usize, Option<RecorderTime>, Vec<u8>), RecordingError>;

fn owned(item: Result<recording::Chunk<'_>, RecordingError>) -> Item {
    item.map(|chunk| (chunk.offset, chunk.time, chunk.payload.to_vec()))
}

fn sample(name: &str) -> Vec<u8> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../shared/samples")
        .join(name);
    std::fs::read(&path).unwrap_or_else(|error| panic!("{}: {error}", path.display()))
}

/// The data blocks of the sample captures' UDP payloads.
fn blocks() -> Vec<Vec<u8>> {
    let capture = sample("cat_034_048.pcap");
    let mut blocks = Vec::new();
    for chunk in recording::read(&capture, Format::Pcap) {
        let payload = chunk.expect("sample capture").payload;
        blocks.extend(recording::read(payload, Format::Raw).map(|block| block.expect("block").payload.to_vec()));
    }
    blocks
}

fn oradis(blocks: &[Vec<u8>]) -> Vec<u8> {
    let mut bytes = Vec::new();
    for (index, block) in blocks.iter().enumerate() {
        bytes.extend_from_slice(&((block.len() + 6) as u16).to_be_bytes());
        bytes.extend_from_slice(&(45_826_101 + index as u32 * 40).to_be_bytes());
        bytes.extend_from_slice(block);
    }
    bytes
}

fn final_(blocks: &[Vec<u8>]) -> Vec<u8> {
    let mut bytes = Vec::new();
    for (index, block) in blocks.iter().enumerate() {
        bytes.extend_from_slice(&((block.len() + 12) as u16).to_be_bytes());
        bytes.extend_from_slice(&[0, 1, 0]);
        bytes.extend_from_slice(&(360_000 + index as u32 * 4).to_be_bytes()[1..]);
        bytes.extend_from_slice(block);
        bytes.extend_from_slice(&[0xA5; 4]);
    }
    bytes
}

/// A classic capture's packets written again as pcapng (one interface of the same link type).
fn pcapng(classic: &[u8]) -> Vec<u8> {
    let mut reader = PcapReader::new(classic).expect("classic capture");
    let linktype = reader.header().datalink;
    let mut writer = PcapNgWriter::new(Vec::new()).expect("section header");
    writer
        .write_pcapng_block(InterfaceDescriptionBlock::new(linktype, 65_535))
        .expect("interface");
    while let Some(packet) = reader.next_packet() {
        let packet = packet.expect("packet");
        let block = EnhancedPacketBlock {
            interface_id: 0,
            // Microsecond ticks, the interface's default resolution.
            timestamp: Duration::from_nanos(packet.timestamp.as_micros() as u64),
            original_len: packet.orig_len,
            data: Cow::Borrowed(&packet.data),
            options: vec![],
        };
        writer.write_pcapng_block(block).expect("packet block");
    }
    writer.into_inner()
}

/// Every format, from the samples.
fn recordings() -> Vec<(&'static str, Format, Vec<u8>)> {
    let blocks = blocks();
    vec![
        ("cat048.raw", Format::Raw, sample("cat048.raw")),
        ("blocks.raw", Format::Raw, blocks.concat()),
        ("blocks.oradis", Format::Oradis, oradis(&blocks)),
        ("blocks.final", Format::Final, final_(&blocks)),
        ("parsegps.gps", Format::Gps, sample("parsegps.gps")),
        ("canalA.gps", Format::Gps, sample("canalA.gps")),
        ("cat_034_048.pcap", Format::Pcap, sample("cat_034_048.pcap")),
        ("cat_001_002.pcap", Format::PcapOradis, sample("cat_001_002.pcap")),
        (
            "cat_034_048.pcapng",
            Format::Pcapng,
            pcapng(&sample("cat_034_048.pcap")),
        ),
        (
            "cat_001_002.pcapng",
            Format::PcapngOradis,
            pcapng(&sample("cat_001_002.pcap")),
        ),
    ]
}

/// Damaged copies: cut short, garbage inserted, bytes overwritten, at places spread over the file.
fn damaged(bytes: &[u8]) -> Vec<(String, Vec<u8>)> {
    let mut state = 0x9E37_79B9_7F4A_7C15u64 ^ bytes.len() as u64;
    let mut random = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let mut copies = Vec::new();
    for cut in [1, 7, 30, bytes.len() / 3, bytes.len() - 1] {
        let cut = cut.min(bytes.len());
        copies.push((format!("cut at {cut}"), bytes[..cut].to_vec()));
    }
    for round in 0..6 {
        let mut copy = bytes.to_vec();
        for _ in 0..3 {
            let at = random() as usize % copy.len();
            let len = 1 + random() as usize % 40;
            let garbage: Vec<u8> = (0..len)
                .map(|index| {
                    if round % 2 == 0 && index < 4 {
                        0xFF
                    } else {
                        random() as u8
                    }
                })
                .collect();
            if round < 3 {
                copy.splice(at..at, garbage);
            } else {
                let end = (at + len).min(copy.len());
                copy[at..end].copy_from_slice(&garbage[..end - at]);
            }
        }
        copies.push((format!("garbage round {round}"), copy));
    }
    copies
}

fn assert_windows_read_as_whole(name: &str, format: Format, bytes: &[u8], windows: &[usize]) {
    let whole: Vec<Item> = recording::read(bytes, format).map(owned).collect();
    for &window in windows {
        let mut windowed = Vec::new();
        let len = recording::read_file(bytes, format, window, |item| windowed.push(owned(item))).expect("read");
        assert_eq!(len, bytes.len() as u64, "{name}, window {window}: length");
        assert_eq!(windowed.len(), whole.len(), "{name}, window {window}: item count");
        for (index, (windowed, whole)) in windowed.iter().zip(&whole).enumerate() {
            assert_eq!(windowed, whole, "{name}, window {window}: item {index}");
        }
    }
}

#[test]
fn small_windows_read_every_format_as_the_whole_file() {
    for (name, format, bytes) in recordings() {
        let windows: &[usize] = if bytes.len() > 100_000 {
            &[300, 4_096, 65_536]
        } else {
            &[1, 7, 64, 300, 1_000, 4_096]
        };
        let payloads = recording::read(&bytes, format).filter(Result::is_ok).count();
        assert!(payloads > 0, "{name}: no payloads");
        assert_windows_read_as_whole(name, format, &bytes, windows);
    }
}

#[test]
fn small_windows_read_damaged_recordings_as_the_whole_file() {
    for (name, format, bytes) in recordings() {
        let windows: &[usize] = if bytes.len() > 100_000 {
            &[4_096, 65_536]
        } else {
            &[7, 64, 300, 1_000]
        };
        for (damage, copy) in damaged(&bytes) {
            assert_windows_read_as_whole(&format!("{name} {damage}"), format, &copy, windows);
        }
    }
}

#[test]
fn damage_is_found_in_the_whole_file_readings_compared() {
    // The comparison means something only if the damaged copies do have errors for the windows to get right.
    let errors: usize = recordings()
        .iter()
        .flat_map(|(_, format, bytes)| damaged(bytes).into_iter().map(move |(_, copy)| (*format, copy)))
        .map(|(format, copy)| recording::read(&copy, format).filter(Result::is_err).count())
        .sum();
    assert!(errors > 50, "{errors} errors");
}
