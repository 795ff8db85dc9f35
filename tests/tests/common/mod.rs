//! What the tshark cross-checks share: finding tshark, writing a UDP capture, running tshark, reading its JSON.

use std::io::{BufWriter, Write};
use std::path::Path;
use std::process::Command;

use azbias::recording::write::{capture_timestamp, UdpCapture};
use serde_json::Value;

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

/// Writes Ethernet/IPv4/UDP frames to Wireshark's default ASTERIX port (dissected without `-d`), one per `(time of day in s, datagram)`.
pub fn write_capture(path: &Path, datagrams: &[(f64, Vec<u8>)]) {
    let file = std::fs::File::create(path).expect("capture file");
    let mut capture = UdpCapture::new(BufWriter::new(file)).expect("pcap header");
    for (time_of_day, datagram) in datagrams {
        capture
            .write(capture_timestamp(*time_of_day), datagram)
            .expect("packet written");
    }
    capture.into_inner().flush().expect("capture written");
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
