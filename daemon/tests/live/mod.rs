//! Helpers of the live-feed tests: scratch directories, the `azbias` binary as simulator and as daemon, and the
//! check of reported biases against the simulated truth.

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

use azbias_core::asterix::cat048;
use azbias_core::asterix::{BlockWriter, DataSource, OctalCode, PolarPosition, TimeOfDay};
use serde_json::Value;

pub const AZBIAS: &str = env!("CARGO_BIN_EXE_azbias");

/// The report's keys of a radar's error terms, each with its sigma's (docs/report-schema.md).
// Used by the end-to-end accuracy tests; the feed tests include this module too.
#[allow(dead_code)]
pub const TERM_KEYS: [(&str, &str); 6] = [
    ("azimuth_bias_deg", "azimuth_bias_sigma_deg"),
    ("ecc_sin_deg", "ecc_sin_sigma_deg"),
    ("ecc_cos_deg", "ecc_cos_sigma_deg"),
    ("range_bias_m", "range_bias_sigma_m"),
    ("range_gain", "range_gain_sigma"),
    ("time_bias_s", "time_bias_sigma_s"),
];

/// A scratch directory, removed when dropped (kept if the test fails, for a look at the daemon's log).
pub struct Scratch {
    pub path: PathBuf,
}

impl Scratch {
    pub fn new(name: &str) -> Self {
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |elapsed| elapsed.subsec_nanos());
        let path = std::env::temp_dir().join(format!("azbias-{name}-{}-{nanos}", std::process::id()));
        std::fs::create_dir_all(&path).expect("scratch directory");
        Scratch { path }
    }

    pub fn join(&self, name: &str) -> PathBuf {
        self.path.join(name)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        if !std::thread::panicking() {
            let _ = std::fs::remove_dir_all(&self.path);
        } else {
            eprintln!("kept {} for inspection", self.path.display());
        }
    }
}

/// Runs `azbias simulate` with these arguments to completion; panics unless it succeeds.
pub fn simulate(args: &[&str]) {
    let output = Command::new(AZBIAS)
        .arg("simulate")
        .args(args)
        .output()
        .expect("azbias simulate runs");
    assert!(
        output.status.success(),
        "azbias simulate {args:?} failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
}

// Used by the UDP tests; the serial test includes this module too.
#[allow(dead_code)]
/// `azbias simulate` of `scenario` (as fast as it goes, nothing sent) writing its `truth` and a `config` whose
/// UDP feed binds `feed` and whose reports go to `report` every `period_s` of plot time; `extra` arguments after.
pub fn simulate_udp_config(
    scenario: &[&str],
    truth: &Path,
    config: &Path,
    feed: &str,
    report: &Path,
    period_s: &str,
    extra: &[&str],
) {
    let mut args = scenario.to_vec();
    args.extend([
        "--truth",
        truth.to_str().expect("truth path"),
        "--config",
        config.to_str().expect("config path"),
        "--config-feed-address",
        feed,
        "--config-report",
        report.to_str().expect("report path"),
        "--config-period-s",
        period_s,
        "--fast",
    ]);
    args.extend(extra);
    simulate(&args);
}

/// Starts `azbias simulate` in the background.
pub fn spawn_simulate(args: &[&str]) -> Child {
    Command::new(AZBIAS)
        .arg("simulate")
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("azbias simulate starts")
}

/// Waits for a child with a deadline; kills it and panics past the deadline.
pub fn wait_with_deadline(child: &mut Child, deadline: Duration, what: &str) -> ExitStatus {
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().expect("try_wait") {
            return status;
        }
        if start.elapsed() > deadline {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{what} did not finish within {deadline:?}");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// `azbias run --config FILE` with its log in `log`.
pub struct Daemon {
    child: Child,
    pub log: PathBuf,
}

impl Daemon {
    pub fn start(config: &Path, log: &Path) -> Daemon {
        let file = std::fs::File::create(log).expect("log file");
        let child = Command::new(AZBIAS)
            .args(["run", "--config"])
            .arg(config)
            .env("RUST_LOG", "info")
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(file)
            .spawn()
            .expect("azbias run starts");
        Daemon {
            child,
            log: log.to_owned(),
        }
    }

    pub fn log_text(&self) -> String {
        std::fs::read_to_string(&self.log).unwrap_or_default()
    }

    /// Waits until the log holds `needle` `count` times; panics after `deadline` or if the daemon exits.
    pub fn wait_for_log(&mut self, needle: &str, count: usize, deadline: Duration) {
        let start = Instant::now();
        loop {
            if self.log_text().matches(needle).count() >= count {
                return;
            }
            if let Some(status) = self.child.try_wait().expect("try_wait") {
                panic!(
                    "azbias run exited ({status}) before logging {needle:?}:\n{}",
                    self.log_text()
                );
            }
            assert!(
                start.elapsed() < deadline,
                "azbias run did not log {needle:?} {count} times within {deadline:?}:\n{}",
                self.log_text()
            );
            std::thread::sleep(Duration::from_millis(50));
        }
    }

    pub fn assert_running(&mut self) {
        if let Some(status) = self.child.try_wait().expect("try_wait") {
            panic!("azbias run exited ({status}):\n{}", self.log_text());
        }
    }

    /// SIGTERM, then waits (at most 20 s) for a clean exit.
    pub fn terminate(mut self) -> String {
        self.assert_running();
        let status = Command::new("kill")
            .args(["-TERM", &self.child.id().to_string()])
            .status()
            .expect("kill runs");
        assert!(status.success(), "kill -TERM failed");
        let status = wait_with_deadline(&mut self.child, Duration::from_secs(20), "azbias run after SIGTERM");
        let log = self.log_text();
        assert!(
            status.success(),
            "azbias run exited with {status} after SIGTERM:\n{log}"
        );
        log
    }
}

impl Drop for Daemon {
    fn drop(&mut self) {
        if let Ok(None) = self.child.try_wait() {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}

pub fn read_json(path: &Path) -> Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Every report line of a JSON-lines file.
pub fn reports(path: &Path) -> Vec<Value> {
    let mut text = String::new();
    std::fs::File::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .read_to_string(&mut text)
        .expect("report text");
    text.lines()
        .filter(|line| !line.trim().is_empty())
        .map(|line| serde_json::from_str(line).unwrap_or_else(|e| panic!("report line {line:?}: {e}")))
        .collect()
}

/// Each truth radar must be `ok` in the report with its bias within 3 reported sigmas of the truth.
pub fn assert_biases_match(report: &Value, truth: &Value) {
    let radars = report["radars"].as_array().expect("report radars");
    let mut table = String::new();
    let mut failures = Vec::new();
    for expected in truth["radars"].as_array().expect("truth radars") {
        let (sac, sic) = (&expected["sac"], &expected["sic"]);
        let reported = radars
            .iter()
            .find(|radar| &radar["sac"] == sac && &radar["sic"] == sic)
            .unwrap_or_else(|| panic!("radar {sac}/{sic} missing from {report}"));
        let truth_deg = expected["azimuth_bias_deg"].as_f64().expect("true bias");
        let (Some(bias), Some(sigma)) = (
            reported["azimuth_bias_deg"].as_f64(),
            reported["azimuth_bias_sigma_deg"].as_f64(),
        ) else {
            failures.push(format!("radar {sac}/{sic}: status {} and no bias", reported["status"]));
            continue;
        };
        let z = (bias - truth_deg) / sigma;
        table += &format!(
            "radar {sac}/{sic}: true {truth_deg:+.4} reported {bias:+.4} sigma {sigma:.4} ({z:+.2} sigma), {} plots\n",
            reported["plots"]
        );
        if reported["status"] != "ok" || z.abs() > 3.0 || sigma.is_nan() || sigma <= 0.0 {
            failures.push(format!(
                "radar {sac}/{sic}: {z:+.2} sigma, status {}",
                reported["status"]
            ));
        }
    }
    eprint!("{table}");
    assert!(failures.is_empty(), "{failures:?}\n{table}report: {report}");
}

/// A data block of one CAT048 plot from a radar no configuration names (SAC/SIC 99/99).
pub fn unknown_radar_block(time_s: f64) -> Vec<u8> {
    let record = cat048::Repr {
        data_source: Some(DataSource { sac: 99, sic: 99 }),
        time_of_day: Some(TimeOfDay::from_seconds(time_s).expect("time")),
        measured_position: Some(PolarPosition::from_range_azimuth(60.0, 45.0).expect("position")),
        mode3a: Some(OctalCode::new(0o7001)),
        ..Default::default()
    };
    let mut buffer = [0u8; 256];
    let mut block = BlockWriter::new(&mut buffer, cat048::CATEGORY).expect("block");
    block.push(&record).expect("record");
    block.finish().to_vec()
}

/// Deterministic garbage: `len` bytes of xorshift noise.
pub fn garbage(seed: u64, len: usize) -> Vec<u8> {
    let mut state = seed | 1;
    (0..len)
        .map(|_| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 24) as u8
        })
        .collect()
}

/// The time of day of the first CAT048 record in a payload, if its first block is CAT048 with I048/140.
pub fn first_time_of_day(payload: &[u8]) -> Option<f64> {
    for block in azbias_core::asterix::blocks(payload).flatten() {
        for record in block.records().flatten() {
            if let azbias_core::asterix::Record::Cat048(record) = record {
                return record.time_of_day().map(|time| time.seconds());
            }
        }
    }
    None
}

/// The counter `name` of a report (`counters.NAME`), 0 if absent.
pub fn counter(report: &Value, name: &str) -> u64 {
    report["counters"][name].as_u64().unwrap_or(0)
}

/// All decode errors a report counts.
pub fn decode_errors(report: &Value) -> u64 {
    report["counters"]["decode_errors"]
        .as_object()
        .map_or(0, |errors| errors.values().filter_map(Value::as_u64).sum())
}
