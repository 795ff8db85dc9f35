//! `azbias estimate` on a busy hour: throughput (plots per second through decode, association and solve) and peak
//! memory, measured on the real binary.
//!
//! The recording is the `busy` preset of `azbias simulate` (8 radars, 60 aircraft, one hour, CAT048 with CAT034
//! north markers), written once to a temporary directory. Then `azbias estimate` runs over it twice, under
//! `/usr/bin/time -v` where it exists (for the peak resident set):
//! - `whole`: the whole hour as one window, one solve (what `estimate` does by default);
//! - `live`: `--window-s 1800` with the configured 60 s period, the daemon's schedule (a solve a minute).
//!
//! Throughput is the report's `counters.plots` over the command's wall time, process start and file read included.
//! The biases are checked against the simulation's truth (within 3 reported sigmas) so the numbers are of a run
//! that worked. `cargo bench -p azbias --bench estimate`; the numbers go to docs/performance.md.

use std::path::Path;
use std::process::Command;
use std::time::Instant;

use serde_json::Value;

const BINARY: &str = env!("CARGO_BIN_EXE_azbias");

fn main() {
    // `cargo bench` passes `--bench`; `cargo test --benches` passes nothing: then only check that it runs.
    let quick = !std::env::args().any(|arg| arg == "--bench");
    let dir = tempfile::tempdir().expect("temp dir");
    // pcap: recognised by its magic number (raw blocks are recognised by shape, which an hour of them can fool).
    let recording = dir.path().join("busy.pcap");
    let config = dir.path().join("busy.toml");
    let truth = dir.path().join("truth.json");
    let scenario = if quick { "mixed" } else { "busy" };
    let started = Instant::now();
    let status = Command::new(BINARY)
        .args([
            "simulate",
            "--scenario",
            scenario,
            "--fast",
            "--seed",
            "1",
            "--recording",
        ])
        .arg(&recording)
        .arg("--config")
        .arg(&config)
        .arg("--truth")
        .arg(&truth)
        .status()
        .expect("azbias simulate runs");
    assert!(status.success(), "azbias simulate failed");
    let bytes = std::fs::metadata(&recording).expect("recording").len();
    println!(
        "recording: {scenario} preset, {:.1} MB, simulated in {:.1} s",
        bytes as f64 / 1e6,
        started.elapsed().as_secs_f64()
    );
    let truth: Value = serde_json::from_slice(&std::fs::read(&truth).expect("truth")).expect("truth JSON");

    for (name, extra) in [("whole", &[][..]), ("live", &["--window-s", "1800"][..])] {
        if quick && name == "live" {
            continue;
        }
        let run = estimate(&config, &recording, extra);
        check(&run.report, &truth);
        let plots = run.report["counters"]["plots"].as_u64().expect("plots");
        println!(
            "estimate {name}: {plots} plots in {:.2} s = {:.0} plots/s; {} reports, last: {} aircraft, {} plots solved in {:.0} ms ({}); peak RSS {}",
            run.seconds,
            plots as f64 / run.seconds,
            run.reports,
            run.report["aircraft"],
            run.report["plots"],
            run.report["solve_ms"].as_f64().unwrap_or(f64::NAN),
            run.report["termination"].as_str().unwrap_or("?"),
            run.peak_rss_kb.map_or_else(|| "not measured (no /usr/bin/time)".to_owned(), |kb| format!("{:.1} MB", kb as f64 / 1e3)),
        );
    }
}

struct Run {
    report: Value,
    reports: usize,
    seconds: f64,
    peak_rss_kb: Option<u64>,
}

fn estimate(config: &Path, recording: &Path, extra: &[&str]) -> Run {
    let time = Path::new("/usr/bin/time");
    let mut command = if time.exists() {
        let mut command = Command::new(time);
        command.arg("-v").arg(BINARY);
        command
    } else {
        Command::new(BINARY)
    };
    command
        .arg("estimate")
        .arg("--config")
        .arg(config)
        .args(extra)
        .arg(recording);
    let started = Instant::now();
    let output = command.output().expect("azbias estimate runs");
    let seconds = started.elapsed().as_secs_f64();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "azbias estimate failed: {stderr}");
    let peak_rss_kb = stderr
        .lines()
        .find_map(|line| line.trim().strip_prefix("Maximum resident set size (kbytes):"))
        .and_then(|kb| kb.trim().parse().ok());
    let stdout = String::from_utf8(output.stdout).expect("utf-8");
    let reports = stdout.lines().count();
    let report = serde_json::from_str(stdout.lines().last().expect("a report")).expect("report JSON");
    Run {
        report,
        reports,
        seconds,
        peak_rss_kb,
    }
}

/// Every radar's bias within 3 reported sigmas of the truth.
fn check(report: &Value, truth: &Value) {
    for (radar, true_radar) in report["radars"]
        .as_array()
        .expect("radars")
        .iter()
        .zip(truth["radars"].as_array().expect("truth radars"))
    {
        let (Some(bias), Some(sigma)) = (
            radar["azimuth_bias_deg"].as_f64(),
            radar["azimuth_bias_sigma_deg"].as_f64(),
        ) else {
            panic!("{}: {}", radar["name"], radar["status"]);
        };
        let true_bias = true_radar["azimuth_bias_deg"].as_f64().expect("true bias");
        assert!(
            (bias - true_bias).abs() <= 3.0 * sigma,
            "{}: {bias:.4} +- {sigma:.4} deg, truth {true_bias:.4}",
            radar["name"]
        );
    }
}
