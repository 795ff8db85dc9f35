//! A rush-hour window of the simulated day through `azbias simulate` and `azbias estimate`: 88 aircraft and
//! 179 097 plots in one 30-minute window, beyond the 131 072 plots the solve once held at most. Every plot of
//! every shared track must be solved (none left out as over capacity, none dropped as degenerate), and every term
//! the report gives must be within 3 of its sigmas of the simulated truth.

use std::path::Path;
use std::process::Command;

use serde_json::Value;

// The live tests' helpers: this test runs the binary and reads JSON as they do, and needs no feed.
#[allow(dead_code)]
mod live;

/// The day preset, seed 2, from 09:20:00 for 30.5 minutes, with a period as long as the window: one solve of the
/// window cold, once 30 minutes of plots are in, and the last report's at the recording's end, warm from it.
fn simulate(dir: &Path) {
    let status = Command::new(live::AZBIAS)
        .args([
            "simulate",
            "--scenario",
            "day",
            "--seed",
            "2",
            "--start-s",
            "33600",
            "--end-s",
            "35430",
        ])
        .args([
            "--recording",
            "rush.pcap",
            "--truth",
            "truth.json",
            "--config",
            "rush.toml",
        ])
        .args(["--config-window-s", "1800", "--config-period-s", "1800"])
        .current_dir(dir)
        .status()
        .unwrap();
    assert!(status.success());
}

fn last_report(dir: &Path) -> Value {
    let output = Command::new(live::AZBIAS)
        .args(["estimate", "--config", "rush.toml", "rush.pcap"])
        .current_dir(dir)
        .output()
        .unwrap();
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let stdout = String::from_utf8(output.stdout).unwrap();
    serde_json::from_str(stdout.lines().last().expect("a report")).unwrap()
}

#[test]
fn a_rush_hour_window_is_solved_whole() {
    let dir = tempfile::tempdir().unwrap();
    simulate(dir.path());
    let report = last_report(dir.path());
    let truth = live::read_json(&dir.path().join("truth.json"));

    let association = &report["association"];
    let count = |value: &Value| value.as_u64().unwrap();
    let solved = count(&report["plots"]);
    let of_shared_tracks =
        count(&association["window_plots"]) - count(&association["unidentified"]) - count(&association["single_radar"]);
    assert!(solved > 131_072, "{solved} plots: not beyond the old capacity");
    assert_eq!(solved, of_shared_tracks, "{association}");
    assert_eq!(count(&association["over_capacity"]), 0);
    assert_eq!(report["aircraft"], association["shared_tracks"]);

    let radars = report["radars"].as_array().unwrap();
    let true_radar = |name: &Value| {
        truth["radars"]
            .as_array()
            .unwrap()
            .iter()
            .find(|radar| radar["name"] == *name)
            .expect("radar in the truth")
            .clone()
    };
    // Without a reference only the time biases' differences are observable: the report's are relative to the
    // radars' mean clock.
    assert_eq!(report["time_bias_gauge"], "mean_zero");
    let timed: Vec<f64> = radars
        .iter()
        .filter(|radar| radar["time_bias_s"].is_f64())
        .map(|radar| true_radar(&radar["name"])["time_bias_s"].as_f64().unwrap())
        .collect();
    let mean_time_bias = timed.iter().sum::<f64>() / timed.len() as f64;
    let mut checked = 0;
    for radar in radars {
        let truth = true_radar(&radar["name"]);
        for (key, sigma_key) in live::TERM_KEYS {
            let (Some(value), Some(sigma)) = (radar[key].as_f64(), radar[sigma_key].as_f64()) else {
                continue;
            };
            let gauge = if key == "time_bias_s" { mean_time_bias } else { 0.0 };
            let error = (value - (truth[key].as_f64().unwrap() - gauge)) / sigma;
            assert!(error.abs() < 3.0, "{} {key}: {error:.2} sigma", radar["name"]);
            checked += 1;
        }
    }
    assert_eq!(checked, 6 * radars.len(), "every term of every radar estimated");
}
