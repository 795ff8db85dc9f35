//! What the tshark cross-checks share: finding tshark, writing a UDP capture, running tshark, reading its JSON.

use std::borrow::Cow;
use std::path::Path;
use std::process::Command;
use std::time::Duration;

use etherparse::PacketBuilder;
use pcap_file::pcap::{PcapPacket, PcapWriter};
use serde_json::Value;

/// Wireshark's default ASTERIX port: datagrams sent to it are dissected without `-d`.
pub const ASTERIX_PORT: u16 = 8600;
/// 2016-05-05T00:00:00Z: the capture's day (any day would do; the time of day comes from the records).
pub const CAPTURE_DAY_UNIX_S: u64 = 1_462_406_400;

pub fn tshark_present() -> bool {
    if Command::new("tshark")
        .arg("--version")
        .output()
        .is_ok_and(|output| output.status.success())
    {
        return true;
    }
    assert!(
        std::env::var_os("CI").is_none(),
        "tshark is not installed (CI must install it)"
    );
    eprintln!("skipping: tshark is not installed");
    false
}

/// Writes Ethernet/IPv4/UDP frames to `ASTERIX_PORT`, one per `(time of day in s, datagram)`.
pub fn write_capture(path: &Path, datagrams: &[(f64, Vec<u8>)]) {
    let mut writer = PcapWriter::new(std::fs::File::create(path).expect("capture file")).expect("pcap header");
    for (time_of_day, datagram) in datagrams {
        let builder = PacketBuilder::ethernet2([2, 0, 0, 0, 0, 1], [1, 0, 0x5e, 0, 0, 1])
            .ipv4([10, 0, 0, 1], [239, 0, 0, 1], 16)
            .udp(40_000, ASTERIX_PORT);
        let mut frame = Vec::with_capacity(builder.size(datagram.len()));
        builder.write(&mut frame, datagram).expect("frame");
        let timestamp = Duration::from_secs(CAPTURE_DAY_UNIX_S) + Duration::from_secs_f64(*time_of_day);
        let packet = PcapPacket {
            timestamp,
            orig_len: frame.len() as u32,
            data: Cow::Borrowed(&frame),
        };
        writer.write_packet(&packet).expect("packet written");
    }
}

/// tshark's JSON of the capture: one value per frame.
pub fn tshark_frames(path: &Path) -> Vec<Value> {
    let output = Command::new("tshark")
        .arg("-r")
        .arg(path)
        .args(["-T", "json", "-J", "frame asterix", "--no-duplicate-keys"])
        .output()
        .expect("tshark runs");
    assert!(
        output.status.success(),
        "tshark failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    let frames: Value = serde_json::from_slice(&output.stdout).expect("tshark JSON");
    frames.as_array().expect("a list of frames").clone()
}

/// Every ASTERIX record (`asterix.message`) of the capture, in order, with its block's category.
pub fn tshark_messages(path: &Path) -> Vec<(String, Value)> {
    let mut messages = Vec::new();
    for frame in tshark_frames(path) {
        for block in one_or_many(&frame["_source"]["layers"]["asterix"]) {
            let category = block["asterix.category"].as_str().unwrap_or_default().to_owned();
            for message in one_or_many(&block["asterix.message"]) {
                messages.push((category.clone(), message.clone()));
            }
        }
    }
    messages
}

/// A JSON value tshark gives as a list when it repeats and as a single value otherwise.
pub fn one_or_many(value: &Value) -> Vec<&Value> {
    match value {
        Value::Array(values) => values.iter().collect(),
        Value::Null => Vec::new(),
        value => vec![value],
    }
}

pub fn integer(text: &str) -> u64 {
    match text.strip_prefix("0x") {
        Some(hex) => u64::from_str_radix(hex, 16),
        None => text.parse(),
    }
    .unwrap_or_else(|error| panic!("{text}: {error}"))
}

pub fn decimal(text: &str) -> f64 {
    text.parse().unwrap_or_else(|error| panic!("{text}: {error}"))
}
