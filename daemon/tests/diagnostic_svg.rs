//! The diagnostic pictures: `azbias estimate --svg` and `azbias plot`, on a simulated recording whose truth is
//! known. The SVG files are parsed (roxmltree) and checked for their panels, series and legends, never compared
//! byte for byte; the residuals they draw are checked against the simulated truth through the library.

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;

use azbias::config::Config;
use azbias::recording::{self, Format};
use azbias::station::{Now, Source, Station};
use serde_json::Value;

const AZBIAS: &str = env!("CARGO_BIN_EXE_azbias");

fn azbias(args: &[&str]) -> String {
    let output = Command::new(AZBIAS).args(args).output().expect("azbias runs");
    assert!(
        output.status.success(),
        "azbias {args:?}: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    String::from_utf8(output.stdout).expect("utf-8 output")
}

/// The paper-size scenario (4 radars, 3 aircraft, 15 min) as a recording, its truth and its configuration.
fn simulated(dir: &Path) -> (String, String, Value) {
    let (recording, truth, config) = (dir.join("paper.ast"), dir.join("truth.json"), dir.join("paper.toml"));
    azbias(&[
        "simulate",
        "--scenario",
        "paper",
        "--seed",
        "3",
        "--fast",
        "--recording",
        recording.to_str().unwrap(),
        "--truth",
        truth.to_str().unwrap(),
        "--config",
        config.to_str().unwrap(),
    ]);
    let truth = serde_json::from_str(&std::fs::read_to_string(truth).unwrap()).unwrap();
    (
        recording.to_str().unwrap().to_owned(),
        config.to_str().unwrap().to_owned(),
        truth,
    )
}

/// An SVG file's text: every `<text>` (trimmed) with how often it occurs, and the count of each element.
struct Picture {
    texts: BTreeMap<String, usize>,
    elements: BTreeMap<String, usize>,
}

impl Picture {
    fn read(path: &Path) -> Picture {
        let text = std::fs::read_to_string(path).unwrap();
        let document = roxmltree::Document::parse(&text).unwrap_or_else(|e| panic!("{}: not XML: {e}", path.display()));
        let root = document.root_element();
        assert_eq!(root.tag_name().name(), "svg");
        assert_eq!(root.tag_name().namespace(), Some("http://www.w3.org/2000/svg"));
        let mut picture = Picture {
            texts: BTreeMap::new(),
            elements: BTreeMap::new(),
        };
        for node in root.descendants().filter(|node| node.is_element()) {
            *picture.elements.entry(node.tag_name().name().to_owned()).or_default() += 1;
            if node.tag_name().name() == "text" {
                let text: String = node
                    .descendants()
                    .filter(|n| n.is_text())
                    .filter_map(|n| n.text())
                    .collect();
                *picture.texts.entry(text.trim().to_owned()).or_default() += 1;
            }
        }
        picture
    }

    fn count(&self, text: &str) -> usize {
        self.texts.get(text).copied().unwrap_or(0)
    }

    fn assert_text(&self, text: &str) {
        assert!(self.count(text) > 0, "no text {text:?} among {:?}", self.texts.keys());
    }
}

#[test]
fn estimate_svg_has_the_map_and_every_radars_residual_panels() {
    let dir = tempfile::tempdir().unwrap();
    let (recording, config, truth) = simulated(dir.path());
    let svg = dir.path().join("paper.svg");
    let report: Value = serde_json::from_str(&azbias(&[
        "estimate",
        "--config",
        &config,
        &recording,
        "--svg",
        svg.to_str().unwrap(),
    ]))
    .unwrap();
    let picture = Picture::read(&svg);
    let size = std::fs::metadata(&svg).unwrap().len();
    eprintln!("{}: {size} bytes, elements {:?}", svg.display(), picture.elements);

    picture.assert_text("Map: plots as measured and after correction, solved tracks");
    let radars = truth["radars"].as_array().unwrap();
    for radar in radars {
        let name = radar["name"].as_str().unwrap();
        for panel in [
            "azimuth residual against azimuth",
            "range residual against range",
            "residuals after correction against time",
        ] {
            picture.assert_text(&format!("{name}: {panel}"));
        }
        picture.assert_text(&format!("{name} as measured"));
        picture.assert_text(&format!("{name} corrected"));
        // The term list beside the map shows the report's own numbers.
        let line = report["radars"]
            .as_array()
            .unwrap()
            .iter()
            .find(|r| r["name"] == name)
            .unwrap();
        let bias = line["azimuth_bias_deg"].as_f64().unwrap();
        let sigma = line["azimuth_bias_sigma_deg"].as_f64().unwrap();
        picture.assert_text(&format!("azimuth bias: {bias:+.5} ± {sigma:.5} deg"));
    }
    // Two series in each of the two residual panels of every radar, two in its time panel.
    assert_eq!(picture.count("before correction"), 2 * radars.len());
    assert_eq!(picture.count("after correction"), 2 * radars.len());
    assert_eq!(picture.count("azimuth"), radars.len());
    assert_eq!(picture.count("range"), radars.len());
    assert!(picture.count("solved tracks") == 1);
    // Thinned: the recording has about 1900 plots, each drawn 4 times over (map twice, two panels) plus its
    // residuals in time; the picture draws a fixed budget of points.
    let circles = picture.elements.get("circle").copied().unwrap_or(0);
    let plots = report["plots"].as_u64().unwrap() as usize;
    assert!(circles > 20 * radars.len(), "{circles} points drawn");
    assert!(
        circles < 2 * plots,
        "{circles} points drawn for {plots} plots: not thinned"
    );
    assert!(size < 400_000, "{size} bytes");
}

#[test]
fn residuals_drawn_carry_the_true_azimuth_bias_before_correction_and_none_after() {
    let dir = tempfile::tempdir().unwrap();
    let (recording, config, truth) = simulated(dir.path());
    let mut config = Config::load(Path::new(&config)).unwrap();
    config.station.estimator.window_s = 1e12;
    let mut station = Station::new(config.station);
    station.keep_solved_plots();
    let bytes = std::fs::read(&recording).unwrap();
    for chunk in recording::read(&bytes, Format::detect(&bytes).unwrap()) {
        let _ingested = station.ingest(chunk.unwrap().payload, Source(0));
    }
    let report = station.solve_now(Now::system());
    let solution = station.last_solution().expect("a solve with aircraft");
    for (index, radar) in truth["radars"].as_array().unwrap().iter().enumerate() {
        let residuals: Vec<_> = solution
            .tracks
            .iter()
            .flat_map(|track| &track.plots)
            .filter(|plot| usize::from(plot.radar) == index)
            .collect();
        let n = residuals.len() as f64;
        let mean = |value: &dyn Fn(&&azbias::station::SolvedPlot) -> f64| residuals.iter().map(value).sum::<f64>() / n;
        let before_deg = mean(&|plot| plot.before.azimuth_rad.to_degrees());
        let after_deg = mean(&|plot| plot.after.azimuth_rad.to_degrees());
        // The paper scenario has azimuth biases only: before correction the residuals sit at the true bias (to
        // the noise and the estimate's own uncertainty), after it at zero.
        let true_deg = radar["azimuth_bias_deg"].as_f64().unwrap();
        let noise_deg = radar["azimuth_sigma_deg"].as_f64().unwrap() / n.sqrt();
        let sigma_deg = report.radars[index].azimuth_bias_sigma_deg.unwrap();
        let tolerance = 4.0 * (noise_deg + sigma_deg);
        eprintln!(
            "radar {index}: before {before_deg:+.4}, after {after_deg:+.4}, true {true_deg:+.4} ± {tolerance:.4}"
        );
        assert!(
            (before_deg - true_deg).abs() < tolerance,
            "radar {index}: before {before_deg}, true {true_deg}"
        );
        assert!(after_deg.abs() < tolerance, "radar {index}: after {after_deg}");
        let range_after_m = mean(&|plot| plot.after.range_m);
        assert!(
            range_after_m.abs() < 4.0 * 50.0 / n.sqrt() + 30.0,
            "radar {index}: range {range_after_m}"
        );
    }
}

#[test]
fn plot_draws_every_term_of_every_radar_over_the_report_history() {
    let dir = tempfile::tempdir().unwrap();
    let (recording, config, truth) = simulated(dir.path());
    // A report every 60 s over the last 300 s: a history like a daemon's.
    let history = azbias(&["estimate", "--config", &config, &recording, "--window-s", "300"]);
    let reports: Vec<Value> = history
        .lines()
        .map(|line| serde_json::from_str(line).unwrap())
        .collect();
    assert!(reports.len() >= 10, "{} reports", reports.len());
    // One line that is no report, as a truncated last line would be: named and left out.
    let jsonl = dir.path().join("biases.jsonl");
    std::fs::write(&jsonl, format!("{history}{{\"time_utc\": \"2024-0")).unwrap();
    let svg = dir.path().join("history.svg");
    let output = Command::new(AZBIAS)
        .args(["plot", jsonl.to_str().unwrap(), "--svg", svg.to_str().unwrap()])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{stderr}");
    assert!(
        stderr.contains(&format!("biases.jsonl:{}: not a report", reports.len() + 1)),
        "{stderr}"
    );
    assert!(stderr.contains(&format!("{} reports drawn", reports.len())), "{stderr}");

    let picture = Picture::read(&svg);
    eprintln!("{}: {} bytes", svg.display(), std::fs::metadata(&svg).unwrap().len());
    let panels = [
        "azimuth bias (deg)",
        "eccentricity, sine part (deg)",
        "eccentricity, cosine part (deg)",
        "range bias (m)",
        "range gain",
        "time bias (s)",
    ];
    for panel in panels {
        picture.assert_text(panel);
    }
    // Each panel has one line (and its band) per radar, named in its legend.
    for radar in truth["radars"].as_array().unwrap() {
        assert_eq!(
            picture.count(radar["name"].as_str().unwrap()),
            panels.len(),
            "{:?}",
            picture.texts
        );
    }
    let bands = picture.elements.get("polygon").copied().unwrap_or(0);
    assert!(
        bands >= panels.len() * truth["radars"].as_array().unwrap().len(),
        "{bands} bands"
    );

    // Nothing to draw is an error, not an empty picture.
    let empty = dir.path().join("empty.jsonl");
    std::fs::write(&empty, "").unwrap();
    let output = Command::new(AZBIAS)
        .args(["plot", empty.to_str().unwrap(), "--svg", svg.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(!output.status.success());
    assert!(String::from_utf8_lossy(&output.stderr).contains("no reports"));
}
