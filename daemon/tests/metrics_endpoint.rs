//! `azbias run` with `[metrics]`: the endpoint is scraped over loopback while `azbias simulate` feeds the daemon
//! by UDP, and every metric is checked (name, type, unit, value) against the report line the daemon wrote. Bad
//! HTTP (garbage, a request of several megabytes, a wrong method or path) gets an error answer while the feed
//! goes on: the daemon keeps reporting, and the endpoint keeps answering. Every loop is bounded in time.

// The live-feed tests' helpers; this test needs only some of them.
#[allow(dead_code)]
mod live;

use std::collections::BTreeMap;
use std::io::{Read, Write};
use std::net::{SocketAddr, TcpListener, TcpStream, UdpSocket};
use std::time::{Duration, Instant};

use live::*;
use serde_json::Value;

/// One sample of a scrape: its labels and value.
#[derive(Debug)]
struct Sample {
    labels: BTreeMap<String, String>,
    value: f64,
}

/// A scrape: samples by metric name, and the `# TYPE` and `# UNIT` of each family.
#[derive(Debug, Default)]
struct Scrape {
    samples: BTreeMap<String, Vec<Sample>>,
    types: BTreeMap<String, String>,
    units: BTreeMap<String, String>,
    text: String,
}

impl Scrape {
    fn parse(text: &str) -> Scrape {
        let mut scrape = Scrape {
            text: text.to_owned(),
            ..Scrape::default()
        };
        assert!(text.ends_with("# EOF\n"), "OpenMetrics text ends with # EOF: {text}");
        for line in text.lines() {
            if let Some(rest) = line.strip_prefix("# TYPE ") {
                let (name, kind) = rest.split_once(' ').unwrap();
                scrape.types.insert(name.to_owned(), kind.to_owned());
            } else if let Some(rest) = line.strip_prefix("# UNIT ") {
                let (name, unit) = rest.split_once(' ').unwrap();
                scrape.units.insert(name.to_owned(), unit.to_owned());
            } else if !line.starts_with('#') {
                let (series, value) = line.rsplit_once(' ').unwrap();
                let (name, labels) = match series.split_once('{') {
                    Some((name, labels)) => (name, parse_labels(labels.strip_suffix('}').unwrap())),
                    None => (series, BTreeMap::new()),
                };
                let value = value.parse().unwrap_or_else(|e| panic!("{line}: {e}"));
                scrape
                    .samples
                    .entry(name.to_owned())
                    .or_default()
                    .push(Sample { labels, value });
            }
        }
        scrape
    }

    /// The value of `name` whose labels include `labels`; panics unless exactly one matches.
    fn value(&self, name: &str, labels: &[(&str, &str)]) -> f64 {
        let matching: Vec<&Sample> = self
            .samples
            .get(name)
            .into_iter()
            .flatten()
            .filter(|sample| {
                labels
                    .iter()
                    .all(|(k, v)| sample.labels.get(*k).map(String::as_str) == Some(*v))
            })
            .collect();
        assert_eq!(matching.len(), 1, "{name}{labels:?}: {matching:?} in\n{}", self.text);
        matching[0].value
    }

    fn has(&self, name: &str, labels: &[(&str, &str)]) -> bool {
        self.samples.get(name).into_iter().flatten().any(|sample| {
            labels
                .iter()
                .all(|(k, v)| sample.labels.get(*k).map(String::as_str) == Some(*v))
        })
    }

    /// The family `family` is of `kind` with `unit` (`""` for none).
    fn assert_family(&self, family: &str, kind: &str, unit: &str) {
        assert_eq!(
            self.types.get(family).map(String::as_str),
            Some(kind),
            "type of {family}"
        );
        assert_eq!(
            self.units.get(family).map(String::as_str).unwrap_or(""),
            unit,
            "unit of {family}"
        );
    }
}

fn parse_labels(text: &str) -> BTreeMap<String, String> {
    let mut labels = BTreeMap::new();
    let mut rest = text;
    while let Some((key, after)) = rest.split_once("=\"") {
        let end = after.find('"').unwrap();
        labels.insert(key.trim_start_matches(',').to_owned(), after[..end].to_owned());
        rest = &after[end + 1..];
    }
    labels
}

/// Sends `request` as is and returns the whole answer (the server closes or the read times out).
fn exchange(address: SocketAddr, request: &[u8]) -> String {
    let mut stream = TcpStream::connect(address).expect("connect to the metrics endpoint");
    stream.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
    stream.set_write_timeout(Some(Duration::from_secs(10))).unwrap();
    // The server may answer and close before a huge request is all written: that is an answer too.
    let _ = stream.write_all(request);
    let _ = stream.shutdown(std::net::Shutdown::Write);
    let mut answer = Vec::new();
    let _ = stream.read_to_end(&mut answer);
    String::from_utf8_lossy(&answer).into_owned()
}

/// `GET /metrics`: the status line, content type and body.
fn scrape(address: SocketAddr) -> Scrape {
    let answer = exchange(
        address,
        b"GET /metrics HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\n\r\n",
    );
    let (head, body) = answer
        .split_once("\r\n\r\n")
        .unwrap_or_else(|| panic!("no HTTP answer: {answer:?}"));
    assert!(head.starts_with("HTTP/1.1 200"), "{head}");
    assert!(
        head.to_ascii_lowercase()
            .contains("content-type: application/openmetrics-text; version=1.0.0"),
        "{head}"
    );
    Scrape::parse(body)
}

fn free_tcp_port() -> SocketAddr {
    TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap()
}

/// Bad requests each get their error answer.
fn assert_bad_requests_answered(address: SocketAddr) {
    let garbage = exchange(address, b"\x16\x03\x01 this is no HTTP at all\r\n\r\n");
    assert!(garbage.starts_with("HTTP/1.1 400 "), "garbage: {garbage:?}");
    let mut huge = b"GET /metrics HTTP/1.1\r\nHost: localhost\r\nX-Filler: ".to_vec();
    huge.extend(std::iter::repeat_n(b'a', 8 << 20));
    huge.extend(b"\r\n\r\n");
    let answer = exchange(address, &huge);
    assert!(
        answer.starts_with("HTTP/1.1 431 "),
        "8 MiB header: {:?}",
        &answer[..answer.len().min(200)]
    );
    let post = exchange(
        address,
        b"POST /metrics HTTP/1.1\r\nHost: x\r\nContent-Length: 0\r\n\r\n",
    );
    assert!(post.starts_with("HTTP/1.1 405"), "{post}");
    let elsewhere = exchange(
        address,
        b"GET /secrets HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n",
    );
    assert!(elsewhere.starts_with("HTTP/1.1 404"), "{elsewhere}");
}

#[test]
fn metrics_match_the_report_and_bad_requests_do_not_stop_the_feed() {
    let scratch = Scratch::new("metrics");
    let (truth, config, report_path, checkpoint) = (
        scratch.join("truth.json"),
        scratch.join("azbias.toml"),
        scratch.join("biases.jsonl"),
        scratch.join("state.ckpt"),
    );
    let daemon_address = UdpSocket::bind("127.0.0.1:0").unwrap().local_addr().unwrap();
    let metrics_address = free_tcp_port();
    let daemon_text = daemon_address.to_string();
    let scenario = ["--scenario", "paper", "--seed", "11"];
    simulate_udp_config(&scenario, &truth, &config, &daemon_text, &report_path, "120", &[]);
    let mut text = std::fs::read_to_string(&config).unwrap();
    text += &format!(
        "\n[checkpoint]\npath = {:?}\ninterval_s = 1\n\n[metrics]\naddress = \"{metrics_address}\"\n",
        checkpoint.to_str().unwrap()
    );
    std::fs::write(&config, text).unwrap();

    let mut daemon = Daemon::start(&config, &scratch.join("azbias.log"));
    daemon.wait_for_log("metrics endpoint at /metrics", 1, Duration::from_secs(20));
    daemon.wait_for_log("feed started", 1, Duration::from_secs(20));

    // Before the first report: the daemon's own metrics only.
    let empty = scrape(metrics_address);
    assert_eq!(empty.value("azbias_reports_total", &[]), 0.0);
    assert!(
        !empty.samples.contains_key("azbias_radar_azimuth_bias_degrees"),
        "{}",
        empty.text
    );
    let build = &empty.samples["azbias_build_info"][0];
    assert_eq!(build.labels["version"], env!("CARGO_PKG_VERSION"));

    // Garbage datagrams for the decode-error counters, then the scenario at 200 times real time.
    let sender = UdpSocket::bind("127.0.0.1:0").unwrap();
    for seed in 1..=5 {
        sender.send_to(&garbage(seed, 60), daemon_address).unwrap();
    }
    let mut sim_args = scenario.to_vec();
    sim_args.extend(["--udp", daemon_text.as_str(), "--speed", "200"]);
    let mut simulator = spawn_simulate(&sim_args);
    // While the feed runs, bad requests, twice over.
    assert_bad_requests_answered(metrics_address);
    assert_bad_requests_answered(metrics_address);
    let status = wait_with_deadline(&mut simulator, Duration::from_secs(60), "azbias simulate");
    assert!(status.success(), "azbias simulate failed");
    daemon.assert_running();
    // Let the last datagrams in.
    std::thread::sleep(Duration::from_millis(1500));

    // A scrape between two report lines shows the last of them.
    let started = Instant::now();
    let (metrics, report, report_count) = loop {
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "no scrape between two reports"
        );
        let before = reports(&report_path);
        let metrics = scrape(metrics_address);
        let after = reports(&report_path);
        if before.len() == after.len() && !after.is_empty() {
            break (metrics, after.last().unwrap().clone(), after.len());
        }
    };
    assert!(
        report_count >= 5,
        "{report_count} reports for 17 min of plots with period 120 s"
    );
    check_against_report(&metrics, &report, report_count);
    assert_bad_requests_answered(metrics_address);
    daemon.assert_running();

    let log = daemon.terminate();
    assert!(log.contains("azbias run stopped"), "{log}");
    assert_biases_match(reports(&report_path).last().unwrap(), &read_json(&truth));
}

/// Equal to the last bits serde_json's float parsing may get wrong (it does not round-trip every last digit).
fn assert_close(scraped: f64, reported: f64, what: &str) {
    let tolerance = 4.0 * f64::EPSILON * scraped.abs().max(reported.abs());
    assert!(
        (scraped - reported).abs() <= tolerance,
        "{what}: scraped {scraped}, reported {reported}"
    );
}

fn check_against_report(metrics: &Scrape, report: &Value, report_count: usize) {
    assert_eq!(metrics.value("azbias_reports_total", &[]), report_count as f64);
    metrics.assert_family("azbias_reports", "counter", "");
    let age = metrics.value("azbias_checkpoint_age_seconds", &[]);
    assert!((0.0..30.0).contains(&age), "checkpoint every second, age {age}");
    metrics.assert_family("azbias_checkpoint_age_seconds", "gauge", "seconds");
    assert!(metrics.value("azbias_report_age_seconds", &[]) >= 0.0);

    // Every term of every radar, as the report has it (absent and null terms have no sample).
    let terms = [
        ("azimuth_bias_deg", "azbias_radar_azimuth_bias_degrees", "degrees"),
        (
            "azimuth_bias_sigma_deg",
            "azbias_radar_azimuth_bias_sigma_degrees",
            "degrees",
        ),
        (
            "window_azimuth_bias_deg",
            "azbias_radar_window_azimuth_bias_degrees",
            "degrees",
        ),
        ("ecc_sin_deg", "azbias_radar_ecc_sin_degrees", "degrees"),
        ("ecc_cos_sigma_deg", "azbias_radar_ecc_cos_sigma_degrees", "degrees"),
        ("range_bias_m", "azbias_radar_range_bias_meters", "meters"),
        ("range_bias_sigma_m", "azbias_radar_range_bias_sigma_meters", "meters"),
        ("range_gain", "azbias_radar_range_gain_ratio", "ratio"),
        ("range_gain_sigma", "azbias_radar_range_gain_sigma_ratio", "ratio"),
        ("time_bias_s", "azbias_radar_time_bias_seconds", "seconds"),
        ("time_bias_sigma_s", "azbias_radar_time_bias_sigma_seconds", "seconds"),
        (
            "azimuth_residual_rms_deg",
            "azbias_radar_azimuth_residual_rms_degrees",
            "degrees",
        ),
        (
            "range_residual_rms_m",
            "azbias_radar_range_residual_rms_meters",
            "meters",
        ),
        ("plots", "azbias_radar_plots", ""),
        ("outliers", "azbias_radar_outliers", ""),
    ];
    let mut compared = 0;
    for radar in report["radars"].as_array().unwrap() {
        let name = radar["name"].as_str().unwrap();
        let labels = [("radar", name)];
        for (key, metric, unit) in terms {
            metrics.assert_family(metric, "gauge", unit);
            match radar[key].as_f64() {
                Some(value) => {
                    assert_close(metrics.value(metric, &labels), value, &format!("{metric} of {name}"));
                    compared += 1;
                }
                None => assert!(!metrics.has(metric, &labels), "{metric} of {name}: {key} is null"),
            }
        }
        let status = radar["status"].as_str().unwrap();
        assert_eq!(
            metrics.value("azbias_radar_status", &[("radar", name), ("status", status)]),
            1.0
        );
    }
    assert!(compared >= 4 * 10, "only {compared} radar values compared: {report}");

    let solve = [
        ("azbias_solve_iterations", report["iterations"].as_f64().unwrap()),
        ("azbias_solve_aircraft", report["aircraft"].as_f64().unwrap()),
        ("azbias_solve_plots", report["plots"].as_f64().unwrap()),
        (
            "azbias_solve_converged",
            f64::from(u8::from(report["converged"].as_bool().unwrap())),
        ),
        (
            "azbias_solve_duration_seconds",
            report["solve_ms"].as_f64().unwrap() / 1000.0,
        ),
        (
            "azbias_solve_residual_variance",
            report["residual_variance"].as_f64().unwrap(),
        ),
    ];
    for (metric, value) in solve {
        assert_close(metrics.value(metric, &[]), value, metric);
    }
    metrics.assert_family("azbias_solve_duration_seconds", "gauge", "seconds");
    let termination = report["termination"].as_str().unwrap();
    assert_eq!(
        metrics.value("azbias_solve_termination", &[("termination", termination)]),
        1.0
    );

    // The station's counters, and the decode errors by kind.
    let counters = &report["counters"];
    for (key, metric) in [
        ("payloads", "azbias_payloads_total"),
        ("records", "azbias_records_total"),
        ("plots", "azbias_plots_total"),
    ] {
        assert_eq!(metrics.value(metric, &[]), counters[key].as_f64().unwrap(), "{metric}");
    }
    metrics.assert_family("azbias_payloads", "counter", "");
    for (key, reason) in [("unknown_radar", "unknown_radar"), ("dropped_full", "buffer_full")] {
        let value = metrics.value("azbias_plots_dropped_total", &[("reason", reason)]);
        assert_eq!(value, counters[key].as_f64().unwrap(), "{reason}");
    }
    let decode_errors = counters["decode_errors"].as_object().unwrap();
    assert!(
        !decode_errors.is_empty(),
        "the garbage datagrams are counted: {counters}"
    );
    for (kind, count) in decode_errors {
        assert_eq!(
            metrics.value("azbias_decode_errors_total", &[("kind", kind)]),
            count.as_f64().unwrap()
        );
    }
    assert!(metrics.value("azbias_plots_buffered", &[]) > 0.0);

    // The feed's counters, as the report carries them.
    let feed = &report["feeds"][0];
    let labels = [("feed", feed["name"].as_str().unwrap())];
    assert_eq!(
        metrics.value("azbias_feed_payloads_total", &labels),
        feed["payloads"].as_f64().unwrap()
    );
    assert_eq!(
        metrics.value("azbias_feed_received_bytes_total", &labels),
        feed["bytes"].as_f64().unwrap()
    );
    metrics.assert_family("azbias_feed_received_bytes", "counter", "bytes");
    assert_eq!(
        metrics.value("azbias_feed_dropped_queue_full_total", &labels),
        feed["dropped_queue_full"].as_f64().unwrap()
    );
}
