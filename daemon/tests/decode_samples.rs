//! `azbias decode` on the sample recordings in shared/samples, compared record by record with the reference
//! decodes beside them (the text and JSON output of CroatiaControl's `asterix` decoder).
//!
//! Every record of each reference is compared, in order: its bytes, the bytes of every item it prints (which
//! proves every item was found and sized), and each value `decode` prints against the value the reference
//! prints for it. Under CI (env `CI` set) a missing sample fails the test; elsewhere it is skipped with a note.

use std::path::PathBuf;
use std::process::Command;

use serde_json::Value;

fn sample(name: &str) -> Option<PathBuf> {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../shared/samples")
        .join(name);
    if path.exists() {
        return Some(path);
    }
    assert!(
        std::env::var_os("CI").is_none(),
        "sample {} is missing (CI must have shared/ beside the repo)",
        path.display()
    );
    eprintln!("skipping: sample {} not found", path.display());
    None
}

/// Runs `azbias decode --raw FILE` and parses its output lines.
fn decode(path: &PathBuf) -> Vec<Value> {
    let output = Command::new(env!("CARGO_BIN_EXE_azbias"))
        .args(["decode", "--raw"])
        .arg(path)
        .output()
        .expect("azbias runs");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "azbias decode failed: {stderr}");
    assert!(stderr.is_empty(), "the sample decodes without errors, got: {stderr}");
    String::from_utf8(output.stdout)
        .expect("UTF-8 output")
        .lines()
        .map(|line| serde_json::from_str(line).unwrap_or_else(|error| panic!("{error}: {line}")))
        .collect()
}

/// One record as the reference text prints it.
#[derive(Debug)]
struct ReferenceRecord {
    category: u8,
    /// The reference's recorder time stamp: ms of day for captures, seconds of day for GPS recordings.
    timestamp: f64,
    bytes: Vec<u8>,
    items: Vec<ReferenceItem>,
}

#[derive(Debug)]
struct ReferenceItem {
    /// "010", "SP", ...
    id: String,
    bytes: Vec<u8>,
    /// Each printed field: its name and what follows the colon.
    fields: Vec<(String, String)>,
}

impl ReferenceRecord {
    fn item(&self, id: &str) -> Option<&ReferenceItem> {
        self.items.iter().find(|item| item.id == id)
    }
}

impl ReferenceItem {
    fn field(&self, name: &str) -> &str {
        self.fields
            .iter()
            .find(|(field, _)| field == name)
            .map(|(_, value)| value.as_str())
            .unwrap_or_else(|| panic!("item {} has no field {name:?}: {:?}", self.id, self.fields))
    }

    /// The integer the field prints first (`3563`, or the `3501389` of `3501389 (27354.6015625 s)`).
    fn raw(&self, name: &str) -> i64 {
        let value = self.field(name);
        value
            .split_whitespace()
            .next()
            .and_then(|word| word.parse().ok())
            .unwrap_or_else(|| panic!("{name}: {value}"))
    }

    /// The value in parentheses (`27354.6015625` of `3501389 (27354.6015625 s)`).
    fn scaled(&self, name: &str) -> f64 {
        let value = self.field(name);
        let inner = value
            .split_once('(')
            .and_then(|(_, rest)| rest.split_whitespace().next());
        inner
            .and_then(|number| number.trim_end_matches(')').parse().ok())
            .unwrap_or_else(|| panic!("{name}: {value}"))
    }
}

fn hex_bytes(text: &str) -> Vec<u8> {
    let text: String = text.split_whitespace().collect();
    (0..text.len())
        .step_by(2)
        .map(|at| u8::from_str_radix(&text[at..at + 2], 16).expect("hex"))
        .collect()
}

/// Parses the reference text: blocks ("Data Block", "Category", "Timestamp") holding records ("Data Record",
/// "HexData"), each holding items ("Item NNN : name", "[ bytes ]", then tab-indented "field: value" lines).
fn parse_reference(text: &str) -> Vec<ReferenceRecord> {
    let mut records: Vec<ReferenceRecord> = Vec::new();
    let (mut category, mut timestamp, mut in_record) = (0u8, 0f64, false);
    for line in text.lines() {
        if let Some(value) = line.strip_prefix("Category: ") {
            category = value.trim().parse().expect("category");
        } else if let Some(value) = line.strip_prefix("Timestamp: ") {
            timestamp = value.trim().parse().expect("timestamp");
        } else if line.starts_with("Data Block") {
            in_record = false;
        } else if line.starts_with("Data Record") {
            in_record = true;
            records.push(ReferenceRecord {
                category,
                timestamp,
                bytes: Vec::new(),
                items: Vec::new(),
            });
        } else if let (true, Some(record)) = (in_record, records.last_mut()) {
            if let Some(hex) = line.strip_prefix("HexData: ") {
                record.bytes = hex_bytes(hex);
            } else if let Some(rest) = line.strip_prefix("Item ") {
                let id = rest.split_whitespace().next().expect("item id").to_owned();
                record.items.push(ReferenceItem {
                    id,
                    bytes: Vec::new(),
                    fields: Vec::new(),
                });
            } else if let (Some(hex), Some(item)) = (line.strip_prefix('['), record.items.last_mut()) {
                item.bytes = hex_bytes(hex.trim_end_matches(']'));
            } else if let (Some(field), Some(item)) = (line.strip_prefix('\t'), record.items.last_mut()) {
                let (name, value) = field.split_once(": ").unwrap_or((field, ""));
                item.fields.push((name.to_owned(), value.to_owned()));
            }
        }
    }
    records
}

fn number(record: &Value, key: &str) -> f64 {
    record[key]
        .as_f64()
        .unwrap_or_else(|| panic!("no number {key:?} in {record}"))
}

fn text<'a>(record: &'a Value, key: &str) -> &'a str {
    record[key]
        .as_str()
        .unwrap_or_else(|| panic!("no string {key:?} in {record}"))
}

/// The reference prints scaled values with 7 decimals (time stamps with 6); ours are exact binary fractions.
fn assert_close(ours: f64, reference: f64, what: &str, index: usize) {
    assert!(
        (ours - reference).abs() <= 5e-7,
        "record {index}: {what} {ours} vs reference {reference}"
    );
}

/// How a printed field is read: the integer it starts with, or the scaled value in parentheses.
#[derive(Clone, Copy)]
enum Reading {
    Raw,
    Scaled,
}

/// The numeric values `decode` prints for a category: (JSON key, reference item, reference field, reading).
fn numeric_values(category: u8) -> Vec<(&'static str, &'static str, &'static str, Reading)> {
    let mut values = vec![
        ("rho_nm", "040", "RHO", Reading::Scaled),
        ("theta_deg", "040", "THETA", Reading::Scaled),
        ("x_nm", "042", "X component", Reading::Scaled),
        ("y_nm", "042", "Y component", Reading::Scaled),
        ("heading_deg", "200", "Calculated heading", Reading::Scaled),
        ("height_ft", "110", "3D_Height", Reading::Scaled),
    ];
    values.extend(match category {
        48 => vec![
            ("tod_s", "140", "Time Of Day", Reading::Scaled),
            ("fl", "090", "FlightLevel", Reading::Scaled),
            ("track_number", "161", "Track Number", Reading::Raw),
        ],
        1 => vec![
            ("truncated_tod_s", "141", "Time", Reading::Scaled),
            ("fl", "090", "Mode-C reply code", Reading::Scaled),
            ("track_number", "161", "Track Plot Number", Reading::Raw),
        ],
        _ => vec![
            ("tod_s", "030", "Time of day", Reading::Scaled),
            ("msg_type", "000", "Message Type", Reading::Raw),
            ("sector_deg", "020", "Antenna azimuth", Reading::Scaled),
            ("rotation_period_s", "041", "Antenna rotation speed", Reading::Scaled),
        ],
    });
    values
}

/// Compares one decoded record with the reference's: bytes, every item's bytes, and every value we print.
fn compare(index: usize, ours: &Value, reference: &ReferenceRecord) {
    let context = format!("record {index} ({ours})");
    assert_eq!(ours["cat"], u64::from(reference.category), "{context}");
    assert_eq!(hex_bytes(text(ours, "record_hex")), reference.bytes, "{context}");
    // `items` is a list of [id, hex] pairs in FSPEC order.
    let our_items: Vec<(&str, Vec<u8>)> = ours["items"]
        .as_array()
        .unwrap_or_else(|| panic!("{context}: no items"))
        .iter()
        .map(|pair| {
            (
                pair[0].as_str().expect("item id"),
                hex_bytes(pair[1].as_str().expect("item hex")),
            )
        })
        .collect();
    let reference_items: Vec<(&str, Vec<u8>)> = reference
        .items
        .iter()
        .map(|item| (item.id.as_str(), item.bytes.clone()))
        .collect();
    assert_eq!(our_items, reference_items, "{context}: items");

    let source = reference.item("010").expect("every record has I010");
    assert_eq!(number(ours, "sac") as i64, source.raw("System Area Code"), "{context}");
    assert_eq!(
        number(ours, "sic") as i64,
        source.raw("System Identification Code"),
        "{context}"
    );
    for (key, item, field, reading) in numeric_values(reference.category) {
        let expected = reference.item(item).map(|item| match reading {
            Reading::Raw => item.raw(field) as f64,
            Reading::Scaled => item.scaled(field),
        });
        compare_optional(index, ours, key, expected);
    }
    // The CAT001 reference scales ground speed by an approximate 0.22 kt; the wire LSB is 2^-14 NM/s.
    let ground_speed_lsb = ours
        .get("ground_speed_kt")
        .and_then(Value::as_f64)
        .map(|knots| knots / 3600.0 * 16384.0);
    let reference_speed = reference
        .item("200")
        .map(|item| item.raw("Calculated groundspeed") as f64);
    assert_eq!(ground_speed_lsb, reference_speed, "{context}: ground speed in LSB");

    let mode3a = reference
        .item("070")
        .map(|item| format!("{:0>4}", item.field("Mode-3/A reply code")));
    assert_eq!(
        ours.get("mode3a").and_then(Value::as_str),
        mode3a.as_deref(),
        "{context}"
    );
    let address = reference
        .item("220")
        .map(|item| item.field("AircraftAddress").to_lowercase());
    assert_eq!(
        ours.get("address").and_then(Value::as_str),
        address.as_deref(),
        "{context}"
    );
    let callsign = reference.item("240").map(|item| {
        item.field("Characters 1-8 (coded on 6 bits each) defining target identification")
            .trim_end()
    });
    assert_eq!(ours.get("callsign").and_then(Value::as_str), callsign, "{context}");
}

fn compare_optional(index: usize, ours: &Value, key: &str, reference: Option<f64>) {
    match (ours.get(key).and_then(Value::as_f64), reference) {
        (Some(ours), Some(reference)) => assert_close(ours, reference, key, index),
        (ours, reference) => assert_eq!(ours, reference, "record {index}: {key}"),
    }
}

fn compare_with_text_reference(recording: &str, reference: &str) -> Option<(Vec<Value>, Vec<ReferenceRecord>)> {
    let recording = sample(recording)?;
    let reference = parse_reference(&std::fs::read_to_string(sample(reference)?).expect("reference readable"));
    let ours = decode(&recording);
    assert_eq!(ours.len(), reference.len(), "record count");
    for (index, (ours, reference)) in ours.iter().zip(&reference).enumerate() {
        compare(index, ours, reference);
    }
    Some((ours, reference))
}

#[test]
fn cat_034_048_pcap_matches_reference_text() {
    let Some((ours, reference)) = compare_with_text_reference("cat_034_048.pcap", "cat_034_048.txt") else {
        return;
    };
    assert_eq!(reference.len(), 162);
    assert_eq!(ours.iter().filter(|record| record["cat"] == 48).count(), 128);
    assert_eq!(ours.iter().filter(|record| record["cat"] == 34).count(), 34);
    // The reference's time stamp is the capture time of day in whole milliseconds.
    for (index, (ours, reference)) in ours.iter().zip(&reference).enumerate() {
        let capture_ms = (number(ours, "recorded_unix_s") % 86_400.0 * 1000.0).floor();
        assert_eq!(capture_ms, reference.timestamp, "record {index}: capture time");
    }
}

#[test]
fn parsegps_matches_reference_text() {
    let Some((ours, reference)) = compare_with_text_reference("parsegps.gps", "parsegps.txt") else {
        return;
    };
    // The reference prints the GPS trailer's time of day in seconds, with 6 decimals.
    for (index, (ours, reference)) in ours.iter().zip(&reference).enumerate() {
        let ours = number(ours, "recorded_tod_s");
        assert!(
            (ours - reference.timestamp).abs() <= 1e-6,
            "record {index}: recorder time {ours}"
        );
    }
}

#[test]
fn cat_001_002_pcap_matches_reference_text() {
    let Some((ours, _)) = compare_with_text_reference("cat_001_002.pcap", "cat_001_002.txt") else {
        return;
    };
    // ORADIS time stamps are ms of day: each lies within a few seconds of the radar's own time of day.
    for record in &ours {
        assert!(
            (number(record, "recorded_tod_s") - number(record, "tod_s")).abs() < 5.0,
            "{record}"
        );
    }
}

#[test]
fn cat_001_002_pcap_matches_reference_json() {
    let (Some(recording), Some(reference)) = (sample("cat_001_002.pcap"), sample("cat_001_002_json.txt")) else {
        return;
    };
    let reference: Vec<Value> = std::fs::read_to_string(reference)
        .expect("reference readable")
        .lines()
        .map(|line| serde_json::from_str(line).expect("reference JSON"))
        .collect();
    let ours = decode(&recording);
    assert_eq!(ours.len(), reference.len(), "record count");
    for (index, (ours, reference)) in ours.iter().zip(&reference).enumerate() {
        let context = format!("record {index}: {ours} vs {reference}");
        assert_eq!(ours["cat"], reference["cat"], "{context}");
        assert_eq!(
            text(ours, "record_hex").to_uppercase(),
            text(reference, "hexdata"),
            "{context}"
        );
        let items = &reference[format!("CAT{:03}", number(reference, "cat") as u8)];
        assert_eq!(ours["sac"], items["I010"]["SAC"], "{context}");
        assert_eq!(ours["sic"], items["I010"]["SIC"], "{context}");
        match number(reference, "cat") as u8 {
            1 => {
                assert_close(number(ours, "rho_nm"), number(&items["I040"], "RHO"), "rho_nm", index);
                assert_close(
                    number(ours, "theta_deg"),
                    number(&items["I040"], "THETA"),
                    "theta_deg",
                    index,
                );
                assert_eq!(ours["mode3a"], items["I070"]["Mode3A"], "{context}");
                assert_close(number(ours, "fl"), number(&items["I090"], "ModeC"), "fl", index);
                assert_eq!(ours["track_number"], items["I161"]["tpn"], "{context}");
                assert_close(
                    number(ours, "truncated_tod_s"),
                    number(&items["I141"], "Time"),
                    "tod",
                    index,
                );
            }
            2 => {
                assert_eq!(ours["msg_type"], items["I000"]["type"], "{context}");
                assert_close(
                    number(ours, "sector_deg"),
                    number(&items["I020"], "Azi"),
                    "sector_deg",
                    index,
                );
                assert_close(number(ours, "tod_s"), number(&items["I030"], "ToD"), "tod_s", index);
            }
            other => panic!("unexpected category {other}"),
        }
    }
}

/// Runs `azbias decode ARGS FILE`: stdout lines as JSON, and stderr.
fn decode_with(arguments: &[&str], path: &PathBuf) -> (Vec<Value>, String) {
    let output = Command::new(env!("CARGO_BIN_EXE_azbias"))
        .arg("decode")
        .args(arguments)
        .arg(path)
        .output()
        .expect("azbias runs");
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    assert!(output.status.success(), "azbias decode failed: {stderr}");
    let lines = String::from_utf8(output.stdout)
        .expect("UTF-8 output")
        .lines()
        .map(|line| serde_json::from_str(line).unwrap_or_else(|error| panic!("{error}: {line}")))
        .collect();
    (lines, stderr)
}

/// canalA.gps (ENAIRE recorder) starts with a 2200-byte header of 0xCD bytes, which reads as a raw block of
/// category 205: detection must weigh the whole file and pick GPS, which decodes its 30 651 CAT001 and 716
/// CAT002 records without an error.
#[test]
fn a_gps_file_with_a_0xcd_header_is_detected_as_gps() {
    let Some(path) = sample("canalA.gps") else {
        return;
    };
    let (lines, stderr) = decode_with(&["--stats", "--verbose"], &path);
    let stats = &lines[0];
    assert_eq!(stats["format"], "gps", "{stats}");
    assert_eq!(stats["errors"], 0, "{stats}");
    assert_eq!(stats["records_by_category"]["1"], 30_651, "{stats}");
    assert_eq!(stats["records_by_category"]["2"], 716, "{stats}");
    assert!(
        stderr.contains("detected gps:") && stderr.contains("categories 001 002"),
        "{stderr}"
    );
}

/// Every other sample keeps the framing it has.
#[test]
fn the_other_samples_keep_their_detection() {
    for (name, format) in [
        ("cat048.raw", "raw"),
        ("cat034.raw", "raw"),
        ("parsegps.gps", "gps"),
        ("cat_034_048.pcap", "pcap"),
        ("cat_001_002.pcap", "pcap-oradis"),
    ] {
        let Some(path) = sample(name) else {
            return;
        };
        let (lines, _) = decode_with(&["--stats"], &path);
        assert_eq!(lines[0]["format"], format, "{name}: {}", lines[0]);
        assert_eq!(lines[0]["errors"], 0, "{name}: {}", lines[0]);
    }
}

/// A LAN carries many categories besides radar plots: blocks of categories azbias does not decode are skipped
/// whole, counted by category in `--stats`, and summed up on one stderr line, never an error line per block.
#[test]
fn other_categories_are_counted_not_printed() {
    // A CAT048 block with one record (FSPEC 0x80: I048/010 only, SAC 1 SIC 2), then weather (CAT008) and tracker
    // (CAT062) blocks whose contents azbias never looks at.
    let plot_block = [48u8, 0x00, 0x06, 0x80, 0x01, 0x02];
    let weather_block = [8u8, 0x00, 0x05, 0xAA, 0xBB];
    let tracker_block = [62u8, 0x00, 0x04, 0x00];
    let mut bytes = Vec::new();
    for i in 0..300 {
        bytes.extend_from_slice(&plot_block);
        bytes.extend_from_slice(if i % 3 == 0 {
            &tracker_block[..]
        } else {
            &weather_block[..]
        });
    }
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("lan.raw");
    std::fs::write(&path, &bytes).unwrap();
    let run = |extra: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_azbias"))
            .args(["decode", "--format", "raw"])
            .args(extra)
            .arg(&path)
            .output()
            .unwrap()
    };

    let output = run(&[]);
    assert!(output.status.success());
    let lines: Vec<Value> = output
        .stdout
        .split(|b| *b == b'\n')
        .filter(|l| !l.is_empty())
        .map(|l| serde_json::from_slice(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 300);
    assert!(lines.iter().all(|line| line["cat"] == 48 && line["sic"] == 2));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(
        stderr.contains("300 blocks") && stderr.contains("CAT008 x200") && stderr.contains("CAT062 x100"),
        "{stderr}"
    );

    let output = run(&["--stats"]);
    let stats: Value = serde_json::from_slice(&output.stdout).unwrap();
    assert_eq!(stats["records"], 300);
    assert_eq!(stats["errors"], 0);
    assert_eq!(stats["skipped_blocks_by_category"]["8"], 200);
    assert_eq!(stats["skipped_blocks_by_category"]["62"], 100);
    assert!(output.stderr.is_empty(), "{}", String::from_utf8_lossy(&output.stderr));
}
