//! End-to-end test (c) of issue 4: a simulated recording through the real `azbias estimate` binary.
//!
//! Four radars (the standard sites A-D, biases +0.30/-0.20/+0.15/-0.10 degrees) watch seven aircraft (the mixed
//! preset: four straight flights, one without Mode S, a 270 degree turn, a take-off and a landing). Their plots are
//! encoded with the recording encoder (`recording::write`) and packed here into a raw recording, independently of
//! how `azbias simulate` packs them, with a matching configuration; the binary's report must put every bias within
//! 3 of its reported sigmas of the truth.
//! Then the same with damage (a pcap of datagrams with garbage, truncated and undecodable blocks, an unknown radar,
//! duplicated blocks: all counted, exactly, and every good plot used), across midnight, packed differently (the
//! same reports), with a damaged checkpoint, and with a bad configuration.
//!
//! These tests run the binary, so they live in the daemon crate (`CARGO_BIN_EXE_azbias`).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::Duration;

use azbias::recording::write::{self, UdpCapture};
use azbias_core::asterix::{cat048, BlockWriter, DataSource};
use azbias_core::sim::{azimuth_bias_only, Scenario, SimPlot, TestOptions, STANDARD_ERRORS};
use rand_core::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use serde_json::Value;

const SAC: u8 = 9;
const RECORDS_PER_BLOCK: usize = 12;
type Mixed = Scenario<4, 8, 4>;

/// Radars whose only errors are azimuth biases, estimated alone (the source's model, as configured by
/// [`config`]).
fn scenario() -> Mixed {
    scenario_with(azimuth_bias_only(STANDARD_ERRORS))
}

fn scenario_with(errors: [azbias_core::radar::RadarErrors; 4]) -> Mixed {
    Mixed::mixed(
        &TestOptions {
            radars: 4,
            errors,
            ..TestOptions::default()
        },
        4,
    )
    .expect("mixed scenario")
}

fn plots(scenario: &Mixed, seed: u64) -> Vec<SimPlot> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut plots = Vec::new();
    let _summary = scenario
        .run(&mut rng, |plot| plots.push(plot))
        .expect("simulation runs");
    plots
}

/// One plot as a CAT048 record of radar SAC/`sic`, its time shifted by `shift_s` (mod one day).
fn record(plot: &SimPlot, sic: u8, shift_s: f64) -> cat048::Repr<'static> {
    let mut shifted = *plot;
    shifted.plot.time_s += shift_s;
    write::target_report(DataSource { sac: SAC, sic }, &shifted).expect("plot encodes")
}

fn block(records: &[cat048::Repr<'_>]) -> Vec<u8> {
    let mut buffer = [0u8; 4096];
    let mut writer = BlockWriter::new(&mut buffer, cat048::CATEGORY).expect("block");
    for record in records {
        writer.push(record).expect("record fits");
    }
    writer.finish().to_vec()
}

/// The recording's data blocks: the radars' plots in time order, `RECORDS_PER_BLOCK` to a block.
fn blocks(plots: &[SimPlot], shift_s: f64) -> Vec<Vec<u8>> {
    let records: Vec<_> = plots
        .iter()
        .map(|plot| record(plot, 1 + plot.plot.radar, shift_s))
        .collect();
    records.chunks(RECORDS_PER_BLOCK).map(block).collect()
}

/// The scenario's radars estimating their azimuth bias alone (`terms = ["azimuth_bias"]`), then `extra`.
fn config(scenario: &Mixed, extra: &str) -> String {
    config_estimating(scenario, "terms = [\"azimuth_bias\"]\n", extra)
}

/// The scenario's radars, each table ending with `radar_keys`, then `extra`.
fn config_estimating(scenario: &Mixed, radar_keys: &str, extra: &str) -> String {
    let mut text = String::new();
    for (i, radar) in scenario.radars().iter().enumerate() {
        text += &format!(
            "[[radar]]\nname = \"{}\"\nsac = {SAC}\nsic = {}\nlatitude_deg = {}\nlongitude_deg = {}\nheight_m = {}\n\
             range_sigma_m = {}\nazimuth_sigma_deg = {}\n{radar_keys}\n",
            ["A", "B", "C", "D"][i],
            i + 1,
            radar.site.latitude_deg(),
            radar.site.longitude_deg(),
            radar.site.height_m,
            radar.sigma_range_m,
            radar.sigma_azimuth_rad.to_degrees(),
        );
    }
    text + extra
}

struct Files {
    _dir: tempfile::TempDir,
    root: PathBuf,
}

impl Files {
    fn new() -> Files {
        let dir = tempfile::tempdir().expect("temp dir");
        let root = dir.path().to_owned();
        Files { _dir: dir, root }
    }

    fn write(&self, name: &str, bytes: &[u8]) -> PathBuf {
        let path = self.root.join(name);
        std::fs::write(&path, bytes).expect("write");
        path
    }
}

fn azbias(args: &[&Path]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_azbias"))
        .args(args)
        .output()
        .expect("azbias runs")
}

fn estimate(config: &Path, recordings: &[&Path], extra: &[&str]) -> (Value, String) {
    let mut command = Command::new(env!("CARGO_BIN_EXE_azbias"));
    command
        .arg("estimate")
        .arg("--config")
        .arg(config)
        .args(extra)
        .args(recordings);
    let output = command.output().expect("azbias runs");
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    assert!(output.status.success(), "estimate failed: {stderr}");
    let stdout = String::from_utf8(output.stdout).expect("utf-8");
    let last = stdout
        .lines()
        .last()
        .unwrap_or_else(|| panic!("no report; stderr: {stderr}"));
    (serde_json::from_str(last).expect("report is JSON"), stderr)
}

/// Every radar's reported bias within 3 reported sigmas of the truth (and the sigma a sensible size).
fn assert_biases(report: &Value, scenario: &Mixed) {
    let radars = report["radars"].as_array().expect("radars");
    assert_eq!(radars.len(), 4, "{report}");
    for (radar, truth) in radars.iter().zip(scenario.biases_rad()) {
        let truth_deg = truth.to_degrees();
        assert_eq!(radar["status"], "ok", "{report}");
        let bias = radar["azimuth_bias_deg"].as_f64().expect("bias");
        let sigma = radar["azimuth_bias_sigma_deg"].as_f64().expect("sigma");
        assert!(sigma > 0.0 && sigma < 0.02, "{}: sigma {sigma}", radar["name"]);
        assert!(
            (bias - truth_deg).abs() <= 3.0 * sigma,
            "{}: {bias:.4} +- {sigma:.4} deg, truth {truth_deg:.4}",
            radar["name"]
        );
    }
    assert_eq!(report["converged"], true, "{report}");
}

#[test]
fn recording_gives_the_simulated_biases() {
    let scenario = scenario();
    let plots = plots(&scenario, 7);
    let files = Files::new();
    let recording = files.write("mixed.ast", &blocks(&plots, 0.0).concat());
    let config = files.write("station.toml", config(&scenario, "").as_bytes());
    let svg = files.root.join("map.svg");
    let (report, _) = estimate(&config, &[&recording], &["--svg", svg.to_str().expect("utf-8 path")]);
    assert_biases(&report, &scenario);
    assert_eq!(
        report["plots"].as_u64(),
        Some(plots.len() as u64),
        "every plot used: {report}"
    );
    assert_eq!(report["aircraft"].as_u64(), Some(7), "{report}");
    let picture = std::fs::read_to_string(&svg).expect("svg written");
    // The picture's panels are checked in diagnostic_svg.rs; here only that it was written.
    assert!(picture.starts_with("<svg") && picture.contains("solved tracks"));
}

/// Radars with the whole error model, estimated whole (the default `terms`): every term the report gives is within
/// 3 reported sigmas of the truth (time biases in the report's gauge), under the report keys.
#[test]
fn recording_gives_every_simulated_term() {
    let scenario = scenario_with(STANDARD_ERRORS);
    let plots = plots(&scenario, 7);
    let files = Files::new();
    let recording = files.write("mixed.ast", &blocks(&plots, 0.0).concat());
    let config = files.write("station.toml", config_estimating(&scenario, "", "").as_bytes());
    let (report, _) = estimate(&config, &[&recording], &[]);
    assert_eq!(report["converged"], true, "{report}");
    assert_eq!(report["time_bias_gauge"], "mean_zero", "{report}");
    let truth: Vec<_> = scenario.radars().iter().map(|radar| radar.errors).collect();
    let mean_time_bias = truth.iter().map(|t| t.time_bias_s).sum::<f64>() / truth.len() as f64;
    // Report key, its sigma's key, its name in `unobservable_terms`, and the truth's shift into the gauge.
    let keys: [(&str, &str, &str, f64); 6] = [
        ("azimuth_bias_deg", "azimuth_bias_sigma_deg", "azimuth_bias", 0.0),
        ("ecc_sin_deg", "ecc_sin_sigma_deg", "ecc_sin", 0.0),
        ("ecc_cos_deg", "ecc_cos_sigma_deg", "ecc_cos", 0.0),
        ("range_bias_m", "range_bias_sigma_m", "range_bias", 0.0),
        ("range_gain", "range_gain_sigma", "range_gain", 0.0),
        ("time_bias_s", "time_bias_sigma_s", "time_bias", mean_time_bias),
    ];
    let mut checked = 0;
    for (radar, truth) in report["radars"].as_array().expect("radars").iter().zip(&truth) {
        assert_eq!(radar["status"], "ok", "{radar}");
        let truths = [
            truth.azimuth_bias_rad.to_degrees(),
            truth.ecc_sin_rad.to_degrees(),
            truth.ecc_cos_rad.to_degrees(),
            truth.range_bias_m,
            truth.range_gain,
            truth.time_bias_s,
        ];
        for ((key, sigma_key, name, shift), truth) in keys.iter().zip(truths) {
            // Every term is estimated, so every key is present; null only where the window cannot tell it.
            let value = radar.get(*key).unwrap_or_else(|| panic!("{key} missing: {radar}"));
            let truth = truth - shift;
            if let (Some(value), Some(sigma)) = (value.as_f64(), radar[*sigma_key].as_f64()) {
                assert!(
                    (value - truth).abs() < 3.0 * sigma,
                    "{}: {key} {value} +- {sigma}, truth {truth}",
                    radar["name"]
                );
                checked += 1;
            } else {
                let listed = radar["unobservable_terms"]
                    .as_array()
                    .expect("list")
                    .iter()
                    .any(|t| t == name);
                assert!(listed, "{key}: {radar}");
            }
        }
    }
    assert!(checked >= 20, "{checked} terms checked: {report}");
}

#[test]
fn damage_is_counted_and_the_good_plots_still_give_the_biases() {
    let scenario = scenario();
    let plots = plots(&scenario, 8);
    let good = blocks(&plots, 0.0);
    // The first few plots of an unknown radar (SIC 77), as a block of their own, every 40th block.
    let stranger = block(&plots[..5].iter().map(|plot| record(plot, 77, 0.0)).collect::<Vec<_>>());
    // A block whose records do not decode: FSPEC announcing FRN 1-7 and then running out.
    let undecodable = vec![48u8, 0, 8, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF];
    let garbage = b"\x00\x13\x37 garbage datagram \xff\xfe".to_vec();
    // Datagrams as a UDP feed would bring them, captured to pcap.
    let mut datagrams: Vec<Vec<u8>> = Vec::new();
    let (mut strangers, mut duplicated, mut undecodables, mut garbages, mut truncated) = (0, 0, 0, 0, 0);
    for (i, block) in good.iter().enumerate() {
        datagrams.push(block.clone());
        if i % 40 == 20 {
            datagrams.push(stranger.clone());
            strangers += 5;
        }
        if i % 10 == 3 {
            // A redundant feed: the same block again.
            datagrams.push(block.clone());
            duplicated += block_records(block);
        }
        if i % 50 == 33 {
            datagrams.push(undecodable.clone());
            undecodables += 1;
        }
        if i % 30 == 7 {
            datagrams.push(garbage.clone());
            garbages += 1;
        }
        if i % 45 == 11 {
            // A block cut short (its LEN says more than the datagram holds).
            datagrams.push(good[i][..good[i].len() / 2].to_vec());
            truncated += 1;
        }
    }
    let files = Files::new();
    let recording = files.root.join("damaged.pcap");
    write_pcap(&recording, &datagrams);
    let config = files.write("station.toml", config(&scenario, "").as_bytes());
    let (report, stderr) = estimate(&config, &[&recording], &[]);
    assert_biases(&report, &scenario);
    let counters = &report["counters"];
    assert_eq!(counters["unknown_radar"].as_u64(), Some(strangers), "{counters}");
    assert!(stderr.contains("SAC/SIC 9/77"), "{stderr}");
    assert_eq!(counters["duplicates"].as_u64(), Some(duplicated), "{counters}");
    let errors = &counters["decode_errors"];
    // The garbage's first bytes read as a block header whose LEN runs past the datagram, like a cut block.
    assert_eq!(
        errors["truncated_block"].as_u64(),
        Some(garbages + truncated),
        "{counters}"
    );
    let record_errors: u64 = errors
        .as_object()
        .expect("map")
        .iter()
        .filter(|(kind, _)| kind.as_str() != "truncated_block")
        .filter_map(|(_, n)| n.as_u64())
        .sum();
    assert_eq!(record_errors, undecodables, "{counters}");
    assert_eq!(
        report["plots"].as_u64(),
        Some(plots.len() as u64),
        "every good plot used: {report}"
    );
}

/// Ethernet/IPv4/UDP packets to port 8600, one per datagram, a millisecond apart.
fn write_pcap(path: &Path, datagrams: &[Vec<u8>]) {
    let file = std::fs::File::create(path).expect("pcap file");
    let mut capture = UdpCapture::new(std::io::BufWriter::new(file)).expect("pcap header");
    for (i, datagram) in datagrams.iter().enumerate() {
        let timestamp = Duration::from_secs(write::CAPTURE_DAY_UNIX_S) + Duration::from_millis(i as u64);
        capture.write(timestamp, datagram).expect("packet");
    }
    capture.into_inner().flush().expect("pcap written");
}

fn block_records(block: &[u8]) -> u64 {
    azbias_core::asterix::Records::new(cat048::CATEGORY, &block[3..])
        .filter(Result::is_ok)
        .count() as u64
}

#[test]
fn a_recording_across_midnight_is_one_window() {
    let scenario = scenario();
    let plots = plots(&scenario, 9);
    // The flights start at 10:00:00; shifted, they start five minutes before midnight.
    let shift = 86_400.0 - 36_000.0 - 300.0;
    let files = Files::new();
    let recording = files.write("midnight.ast", &blocks(&plots, shift).concat());
    let config = files.write("station.toml", config(&scenario, "").as_bytes());
    let (report, _) = estimate(&config, &[&recording], &[]);
    assert_biases(&report, &scenario);
    let window = &report["window"];
    let (start, end) = (
        window["start_tod_s"].as_f64().expect("start"),
        window["end_tod_s"].as_f64().expect("end"),
    );
    assert!(start > 86_000.0 && end < 400.0, "{window}");
}

#[test]
fn the_schedule_does_not_depend_on_how_plots_are_packed() {
    let scenario = scenario();
    let plots = plots(&scenario, 10);
    let files = Files::new();
    let records: Vec<_> = plots
        .iter()
        .map(|plot| record(plot, 1 + plot.plot.radar, 0.0))
        .collect();
    let one_per_block: Vec<u8> = records.chunks(1).map(block).collect::<Vec<_>>().concat();
    let big_blocks: Vec<u8> = records.chunks(40).map(block).collect::<Vec<_>>().concat();
    let a = files.write("a.ast", &one_per_block);
    let b = files.write("b.ast", &big_blocks);
    let config = files.write(
        "station.toml",
        config(&scenario, "[estimator]\nwindow_s = 300\nperiod_s = 60\n").as_bytes(),
    );
    let lines = |recording: &Path| -> Vec<Value> {
        let output = Command::new(env!("CARGO_BIN_EXE_azbias"))
            .args(["estimate", "--window-s", "300", "--config"])
            .arg(&config)
            .arg(recording)
            .output()
            .expect("azbias runs");
        assert!(output.status.success());
        String::from_utf8(output.stdout)
            .expect("utf-8")
            .lines()
            .map(|line| {
                let mut value: Value = serde_json::from_str(line).expect("JSON");
                // What differs by nature: the wall clock, and the packing itself.
                for key in ["time_utc", "solve_ms", "counters"] {
                    value.as_object_mut().expect("object").remove(key);
                }
                value
            })
            .collect()
    };
    let (from_a, from_b) = (lines(&a), lines(&b));
    assert!(
        from_a.len() >= 9,
        "a report a minute over ten minutes, and the final one: {}",
        from_a.len()
    );
    assert_eq!(from_a, from_b);
    // Successive windows combined: the last report's biases are right.
    let last = from_a.last().expect("reports");
    assert_biases(last, &scenario);
}

#[test]
fn a_damaged_checkpoint_is_reported_and_ignored() {
    let scenario = scenario();
    let plots = plots(&scenario, 11);
    let files = Files::new();
    let recording = files.write("mixed.ast", &blocks(&plots, 0.0).concat());
    let checkpoint = files.root.join("state.bin");
    let table = format!("[checkpoint]\npath = {:?}\n", checkpoint.to_str().expect("utf-8 path"));
    let config = files.write("station.toml", config(&scenario, &table).as_bytes());

    let (first, _) = estimate(&config, &[&recording], &["--resume"]);
    assert_biases(&first, &scenario);
    assert!(checkpoint.exists(), "checkpoint written");

    // Intact: the plots come back, so the recording's plots are all duplicates the second time.
    let (second, stderr) = estimate(&config, &[&recording], &["--resume"]);
    assert!(stderr.contains("restored"), "{stderr}");
    assert_eq!(
        second["counters"]["duplicates"].as_u64(),
        Some(plots.len() as u64),
        "{}",
        second["counters"]
    );
    assert_biases(&second, &scenario);

    // Damaged: reported, ignored, and the recording alone still gives the biases.
    let mut bytes = std::fs::read(&checkpoint).expect("checkpoint");
    let middle = bytes.len() / 2;
    bytes[middle] ^= 0x5a;
    std::fs::write(&checkpoint, &bytes).expect("damage");
    let (third, stderr) = estimate(&config, &[&recording], &["--resume"]);
    assert!(
        stderr.contains("damaged checkpoint") && stderr.contains("ignored"),
        "{stderr}"
    );
    assert_eq!(
        third["counters"]["duplicates"].as_u64(),
        Some(0),
        "{}",
        third["counters"]
    );
    assert_eq!(third["plots"].as_u64(), Some(plots.len() as u64));
    assert_biases(&third, &scenario);

    // Not a checkpoint at all.
    std::fs::write(&checkpoint, b"hello").expect("overwrite");
    let (_, stderr) = estimate(&config, &[&recording], &["--resume"]);
    assert!(stderr.contains("not an azbias checkpoint"), "{stderr}");
}

#[test]
fn a_bad_config_names_file_line_and_key() {
    let scenario = scenario();
    let files = Files::new();
    let text = config(&scenario, "[estimator]\nwindow_s = 600\nperiod_sec = 60\n");
    let line = text.lines().position(|l| l.starts_with("period_sec")).expect("line") + 1;
    let bad = files.write("bad.toml", text.as_bytes());
    let recording = files.write("empty.ast", b"");
    for args in [
        vec![Path::new("validate"), &bad],
        vec![Path::new("estimate"), Path::new("--config"), &bad, &recording],
    ] {
        let output = azbias(&args);
        assert!(!output.status.success());
        let stderr = String::from_utf8_lossy(&output.stderr);
        let expected = format!("{}:{line}:", bad.display());
        assert!(stderr.contains(&expected), "{expected} not in {stderr}");
        assert!(stderr.contains("period_sec"), "{stderr}");
    }

    // Semantic problems: each one reported, with its line.
    let text = config(&scenario, "[estimator]\nwindow_s = 30\nperiod_s = 60\n").replace("sic = 2\n", "sic = 1\n");
    let bad = files.write("bad2.toml", text.as_bytes());
    let output = azbias(&[Path::new("validate"), &bad]);
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("SAC/SIC 9/1 already used"), "{stderr}");
    assert!(stderr.contains("window_s"), "{stderr}");

    let good = files.write("good.toml", config_text_ok(&scenario).as_bytes());
    let output = azbias(&[Path::new("validate"), &good]);
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
}

fn config_text_ok(scenario: &Mixed) -> String {
    config(scenario, "[[feed]]\nkind = \"udp\"\naddress = \"127.0.0.1:18600\"\n")
}

#[test]
fn the_example_config_validates() {
    let example = Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/example-config.toml");
    let output = azbias(&[Path::new("validate"), &example]);
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
}
