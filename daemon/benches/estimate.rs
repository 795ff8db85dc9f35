//! `azbias estimate` on a busy hour and on a day: throughput (plots per second through decode, association and
//! solve) and peak memory, measured on the real binary.
//!
//! The recordings are presets of `azbias simulate`, written once to a temporary directory (pcap, CAT048 with
//! CAT034 north markers):
//! - `busy`: 8 radars, 60 aircraft, one hour. `azbias estimate` runs over it twice: `whole`, the hour as one window
//!   and one solve (what `estimate` does by default), and `live`, `--window-s 1800` with the configured 60 s
//!   period (the daemon's schedule, a solve a minute);
//! - `day`: 8 radars, 300 aircraft over 24 hours, `live` only: 1 440 solves, issue 9's day benchmark.
//!
//! Each run is under `/usr/bin/time -v` where it exists (for the peak resident set). Throughput is the report's
//! `counters.plots` over the command's wall time, process start and file read included. Every term of the last
//! report is checked against the simulation's truth (within 3 reported sigmas), so the numbers are of a run that
//! worked; RMS(error / sigma) over all the run's reports is printed. `cargo bench -p azbias --bench estimate
//! [busy|day]` (no name: both); the numbers go to docs/performance.md.

use std::path::Path;
use std::process::Command;
use std::time::Instant;

use azbias::report::{Report, ReportedTerm, REPORTED_TERMS};
use serde_json::Value;

const BINARY: &str = env!("CARGO_BIN_EXE_azbias");

/// A preset and its runs: a name and the extra `estimate` arguments of each.
type Case = (&'static str, &'static [(&'static str, &'static [&'static str])]);

fn main() {
    // `cargo bench` passes `--bench`; `cargo test --benches` passes nothing: then only check that it runs.
    let quick = !std::env::args().any(|arg| arg == "--bench");
    let names: Vec<String> = std::env::args().skip(1).filter(|arg| !arg.starts_with("--")).collect();
    let chosen = |name: &str| names.is_empty() || names.iter().any(|wanted| wanted == name);
    let dir = tempfile::tempdir().expect("temp dir");
    let cases: &[Case] = if quick {
        &[("mixed", &[("whole", &[])])]
    } else {
        &[
            ("busy", &[("whole", &[]), ("live", &["--window-s", "1800"])]),
            ("day", &[("live", &["--window-s", "1800"])]),
        ]
    };
    for (scenario, runs) in cases.iter().filter(|(scenario, _)| quick || chosen(scenario)) {
        // pcap: recognised by its magic number (raw blocks are recognised by shape, which hours of them can fool).
        let recording = dir.path().join(format!("{scenario}.pcap"));
        let config = dir.path().join(format!("{scenario}.toml"));
        let truth = dir.path().join(format!("{scenario}.json"));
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
        for (name, extra) in runs.iter() {
            let run = estimate(&config, &recording, extra);
            let last = run.reports.last().expect("a report");
            let (rms, worst) = normalised_errors(&run.reports, &truth);
            assert!(
                worst_of(last, &truth) <= 3.0,
                "a term of the last report is beyond 3 sigma"
            );
            let plots = last["counters"]["plots"].as_u64().expect("plots");
            let solve_ms: Vec<f64> = run.reports.iter().filter_map(|r| r["solve_ms"].as_f64()).collect();
            println!(
                "estimate {scenario} {name}: {plots} plots in {:.2} s = {:.0} plots/s; {} reports, solve {:.0} ms mean, \
                 {:.0} ms longest; last: {} aircraft, {} plots ({}); RMS(error/sigma) {rms:.3} over all reports, \
                 worst {worst:.2}; peak RSS {}",
                run.seconds,
                plots as f64 / run.seconds,
                run.reports.len(),
                solve_ms.iter().sum::<f64>() / solve_ms.len().max(1) as f64,
                solve_ms.iter().copied().fold(0.0, f64::max),
                last["aircraft"],
                last["plots"],
                last["termination"].as_str().unwrap_or("?"),
                run.peak_rss_kb.map_or_else(
                    || "not measured (no /usr/bin/time)".to_owned(),
                    |kb| format!("{:.1} MB", kb as f64 / 1e3)
                ),
            );
        }
    }
}

struct Run {
    /// Every report printed, in order.
    reports: Vec<Value>,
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
    let reports = stdout
        .lines()
        .map(|line| serde_json::from_str(line).expect("report JSON"))
        .collect();
    Run {
        reports,
        seconds,
        peak_rss_kb,
    }
}

/// `(estimate - truth) / sigma` of every term a report gives, time biases in the report's gauge.
fn report_errors(report: &Value, truth: &Value) -> Vec<f64> {
    let report: Report = serde_json::from_value(report.clone()).expect("a report");
    let truth_of = |name: &str| {
        truth["radars"]
            .as_array()
            .expect("truth radars")
            .iter()
            .find(|radar| radar["name"] == name)
            .expect("radar in the truth")
    };
    // The truth file names each term as the report does: name, then unit.
    let true_value = |name: &str, term: &ReportedTerm| {
        let key = match term.unit {
            "" => term.name.to_owned(),
            unit => format!("{}_{unit}", term.name),
        };
        truth_of(name)[key.as_str()].as_f64().expect("true term")
    };
    let time_bias = REPORTED_TERMS
        .iter()
        .find(|term| term.name == "time_bias")
        .expect("the time bias");
    let timed: Vec<&str> = report
        .radars
        .iter()
        .filter(|radar| (time_bias.value)(radar).is_some())
        .map(|radar| radar.name.as_str())
        .collect();
    let mean_time_bias = match report.time_bias_gauge.as_deref() {
        Some("mean_zero") if !timed.is_empty() => {
            timed.iter().map(|name| true_value(name, time_bias)).sum::<f64>() / timed.len() as f64
        }
        _ => 0.0,
    };
    let mut errors = Vec::new();
    for radar in &report.radars {
        for term in &REPORTED_TERMS {
            if let (Some(value), Some(sigma)) = ((term.value)(radar), (term.sigma)(radar)) {
                let gauge = if term.name == time_bias.name {
                    mean_time_bias
                } else {
                    0.0
                };
                errors.push((value - (true_value(&radar.name, term) - gauge)) / sigma);
            }
        }
    }
    errors
}

/// The largest |error / sigma| of a report's terms.
fn worst_of(report: &Value, truth: &Value) -> f64 {
    report_errors(report, truth).iter().map(|e| e.abs()).fold(0.0, f64::max)
}

/// RMS and largest |error / sigma| over every term of every report.
fn normalised_errors(reports: &[Value], truth: &Value) -> (f64, f64) {
    let errors: Vec<f64> = reports.iter().flat_map(|report| report_errors(report, truth)).collect();
    let rms = (errors.iter().map(|e| e * e).sum::<f64>() / errors.len().max(1) as f64).sqrt();
    (rms, errors.iter().map(|e| e.abs()).fold(0.0, f64::max))
}
