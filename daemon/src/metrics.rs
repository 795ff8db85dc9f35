//! `[metrics] address`: the daemon's state as OpenMetrics text at `http://ADDRESS/metrics`, for Prometheus and
//! the like (the convention of node_exporter, chrony's and ntpd-rs's exporters). docs/metrics.md lists every metric.
//!
//! The run loop hands each report (and the checkpoints it writes) to [`Metrics`]; a scrape renders the latest of
//! them with `prometheus-client` into a fresh registry, so the answer is a pure function of what the daemon last
//! reported ([`render`]) and scrapes never touch the station.
//!
//! The HTTP side (`http`) is one thread that takes one connection at a time: it reads at most [`MAX_REQUEST_BYTES`] within
//! [`REQUEST_DEADLINE`], parses them with `httparse`, answers and closes. Anything else gets an error answer: `400`
//! for what is not HTTP, `431` for a request too large, `408` for one too slow, `404` elsewhere than `/metrics`,
//! `405` for other methods. Nothing a client sends reaches the feeds or the station, and no request grows memory
//! or holds the endpoint past the deadline. (tiny_http, the obvious server crate, reads a header line without any
//! bound, so one endless line would grow the daemon's memory until it failed.)

use std::net::{SocketAddr, TcpListener};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, PoisonError};
use std::thread::JoinHandle;
use std::time::SystemTime;

use prometheus_client::encoding::text::encode;
use prometheus_client::metrics::counter::Counter;
use prometheus_client::metrics::family::Family;
use prometheus_client::metrics::gauge::Gauge;
use prometheus_client::metrics::info::Info;
use prometheus_client::registry::{Registry, Unit};

use crate::report::{Report, Status, REPORTED_TERMS, WINDOW_AZIMUTH_BIAS};

mod http;
pub use http::{MAX_REQUEST_BYTES, REQUEST_DEADLINE};

/// The content type of OpenMetrics text (what Prometheus asks for first).
pub const CONTENT_TYPE: &str = "application/openmetrics-text; version=1.0.0; charset=utf-8";
/// What a scrape shows: the daemon's latest report and the state around it.
#[derive(Clone, Debug, Default)]
pub struct Snapshot {
    /// The last report written (`None` before the first solve).
    pub report: Option<Report>,
    /// When it was written (wall clock).
    pub reported_at: Option<SystemTime>,
    /// Reports written since the daemon started.
    pub reports: u64,
    /// Plots in the station's buffer when the report was made.
    pub buffered_plots: usize,
    /// When the last checkpoint was written (or when the restored one was), if any.
    pub checkpoint_written: Option<SystemTime>,
}

/// The endpoint: a thread answering scrapes from the shared [`Snapshot`].
#[derive(Debug)]
pub struct Metrics {
    snapshot: Arc<Mutex<Snapshot>>,
    stop: Arc<AtomicBool>,
    address: SocketAddr,
    thread: Option<JoinHandle<()>>,
}

impl Metrics {
    /// Binds `address` and starts answering; an address that cannot be bound is an error (the configuration is
    /// wrong, as for a feed).
    pub fn serve(address: SocketAddr) -> Result<Metrics, String> {
        let bind_error = |error: std::io::Error| format!("metrics address {address}: {error}");
        let listener = TcpListener::bind(address).map_err(bind_error)?;
        listener.set_nonblocking(true).map_err(bind_error)?;
        let address = listener.local_addr().map_err(bind_error)?;
        let snapshot = Arc::new(Mutex::new(Snapshot::default()));
        let stop = Arc::new(AtomicBool::new(false));
        let thread = {
            let (snapshot, stop) = (snapshot.clone(), stop.clone());
            std::thread::Builder::new()
                .name("metrics".to_owned())
                .spawn(move || http::accept(&listener, &snapshot, &stop))
                .map_err(|error| format!("metrics thread: {error}"))?
        };
        Ok(Metrics {
            snapshot,
            stop,
            address,
            thread: Some(thread),
        })
    }

    /// The bound address (the port the system chose for port 0).
    pub fn address(&self) -> SocketAddr {
        self.address
    }

    /// Changes what the next scrape shows.
    pub fn update(&self, change: impl FnOnce(&mut Snapshot)) {
        change(&mut self.snapshot.lock().unwrap_or_else(PoisonError::into_inner));
    }
}

impl Drop for Metrics {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

/// Float-valued gauges, by label set.
type Gauges = Family<Vec<(String, String)>, Gauge<f64, AtomicU64>>;
/// Counters, by label set.
type Counters = Family<Vec<(String, String)>, Counter>;

/// The registry being filled for one scrape.
struct Scrape {
    registry: Registry,
}

impl Scrape {
    fn gauges(&mut self, name: &str, help: &str, unit: Option<Unit>) -> Gauges {
        let family = Gauges::default();
        match unit {
            Some(unit) => self.registry.register_with_unit(name, help, unit, family.clone()),
            None => self.registry.register(name, help, family.clone()),
        }
        family
    }

    fn counters(&mut self, name: &str, help: &str, unit: Option<Unit>) -> Counters {
        let family = Counters::default();
        match unit {
            Some(unit) => self.registry.register_with_unit(name, help, unit, family.clone()),
            None => self.registry.register(name, help, family.clone()),
        }
        family
    }
}

fn labels(pairs: &[(&str, String)]) -> Vec<(String, String)> {
    pairs
        .iter()
        .map(|(key, value)| ((*key).to_owned(), value.clone()))
        .collect()
}

fn degrees() -> Option<Unit> {
    Some(Unit::Other("degrees".to_owned()))
}

/// The metric unit of a reported term's unit.
fn term_unit(unit: &str) -> Unit {
    match unit {
        "deg" => Unit::Other("degrees".to_owned()),
        "m" => Unit::Meters,
        "s" => Unit::Seconds,
        // Prometheus names ratios `_ratio` (prometheus-client's `Unit::Ratios` would say `_ratios`).
        _ => Unit::Other("ratio".to_owned()),
    }
}

/// The OpenMetrics text of a snapshot at wall time `now` (which only the ages depend on).
pub fn render(snapshot: &Snapshot, now: SystemTime) -> String {
    let mut scrape = Scrape {
        registry: Registry::with_prefix("azbias"),
    };
    let build = Info::new(vec![
        ("version".to_owned(), env!("CARGO_PKG_VERSION").to_owned()),
        ("commit".to_owned(), env!("AZBIAS_BUILD_COMMIT").to_owned()),
    ]);
    scrape
        .registry
        .register("build", "The azbias version and the commit it was built from", build);
    let age = |time: SystemTime| now.duration_since(time).unwrap_or_default().as_secs_f64();

    scrape
        .counters("reports", "Reports written since the daemon started", None)
        .get_or_create(&Vec::new())
        .inc_by(snapshot.reports);
    if let Some(reported_at) = snapshot.reported_at {
        scrape
            .gauges("report_age", "Time since the last report", Some(Unit::Seconds))
            .get_or_create(&Vec::new())
            .set(age(reported_at));
    }
    if let Some(written) = snapshot.checkpoint_written {
        scrape
            .gauges(
                "checkpoint_age",
                "Time since the last checkpoint was written",
                Some(Unit::Seconds),
            )
            .get_or_create(&Vec::new())
            .set(age(written));
    }
    scrape
        .gauges(
            "plots_buffered",
            "Plots in the station's buffer at the last report",
            None,
        )
        .get_or_create(&Vec::new())
        .set(snapshot.buffered_plots as f64);

    if let Some(report) = &snapshot.report {
        solve_metrics(&mut scrape, report);
        radar_metrics(&mut scrape, report);
        station_counters(&mut scrape, report);
        feed_counters(&mut scrape, report);
    }
    let mut text = String::new();
    // Writing into a String cannot fail.
    let _ = encode(&mut text, &scrape.registry);
    text
}

fn solve_metrics(scrape: &mut Scrape, report: &Report) {
    let none = Vec::new();
    let single = [
        (
            "solve_duration",
            "Association, assembly and solve of the last window",
            Some(Unit::Seconds),
            report.solve_ms / 1000.0,
        ),
        (
            "solve_iterations",
            "Solver iterations of the last solve",
            None,
            report.iterations as f64,
        ),
        (
            "solve_converged",
            "1 if the last solve converged, else 0",
            None,
            f64::from(u8::from(report.converged)),
        ),
        (
            "solve_aircraft",
            "Aircraft (tracks) in the last solve",
            None,
            report.aircraft as f64,
        ),
        ("solve_plots", "Plots in the last solve", None, report.plots as f64),
        (
            "window_end_time_of_day",
            "End of the last window, seconds of day UTC",
            Some(Unit::Seconds),
            report.window.end_tod_s,
        ),
    ];
    for (name, help, unit, value) in single {
        scrape.gauges(name, help, unit).get_or_create(&none).set(value);
    }
    if let Some(variance) = report.residual_variance {
        scrape
            .gauges(
                "solve_residual_variance",
                "Cost per degree of freedom of the last solve (about 1)",
                None,
            )
            .get_or_create(&none)
            .set(variance);
    }
    scrape
        .gauges(
            "solve_termination",
            "1 for how the last solve ended (label termination), with its solver",
            None,
        )
        .get_or_create(&labels(&[
            ("termination", report.termination.clone()),
            ("solver", report.solver.clone()),
        ]))
        .set(1.0);
}

fn radar_metrics(scrape: &mut Scrape, report: &Report) {
    let radar_labels = |radar: &crate::report::RadarReport| {
        labels(&[
            ("radar", radar.name.clone()),
            ("sac", radar.sac.to_string()),
            ("sic", radar.sic.to_string()),
        ])
    };
    for term in REPORTED_TERMS.iter().chain([&WINDOW_AZIMUTH_BIAS]) {
        let name = format!("radar_{}", term.name);
        let help = format!("The radar's {}, measured - true", term.title);
        let sigma_name = format!("{name}_sigma");
        let sigma_help = format!("1-sigma of the radar's {}", term.title);
        for (name, help, value) in [(&name, &help, term.value), (&sigma_name, &sigma_help, term.sigma)] {
            let family = scrape.gauges(name, help, Some(term_unit(term.unit)));
            for radar in &report.radars {
                if let Some(value) = value(radar) {
                    family.get_or_create(&radar_labels(radar)).set(value);
                }
            }
        }
    }
    let status = scrape.gauges(
        "radar_status",
        "1 for the radar's status in the last solve (label status)",
        None,
    );
    let plots = scrape.gauges("radar_plots", "The radar's plots in the last solve", None);
    let outliers = scrape.gauges(
        "radar_outliers",
        "The radar's plots beyond 6 sigma at the last solution",
        None,
    );
    let azimuth_rms = scrape.gauges(
        "radar_azimuth_residual_rms",
        "RMS azimuth residual of the radar's inliers after correction",
        degrees(),
    );
    let range_rms = scrape.gauges(
        "radar_range_residual_rms",
        "RMS range residual of the radar's inliers after correction",
        Some(Unit::Meters),
    );
    for radar in &report.radars {
        let mut with_status = radar_labels(radar);
        with_status.push(("status".to_owned(), status_name(radar.status).to_owned()));
        status.get_or_create(&with_status).set(1.0);
        plots.get_or_create(&radar_labels(radar)).set(radar.plots as f64);
        outliers.get_or_create(&radar_labels(radar)).set(radar.outliers as f64);
        if let Some(rms) = radar.azimuth_residual_rms_deg {
            azimuth_rms.get_or_create(&radar_labels(radar)).set(rms);
        }
        if let Some(rms) = radar.range_residual_rms_m {
            range_rms.get_or_create(&radar_labels(radar)).set(rms);
        }
    }
}

/// The report's name of a status (`ok`, `unobservable`, `reference`, `no_data`).
fn status_name(status: Status) -> &'static str {
    match status {
        Status::Ok => "ok",
        Status::Unobservable => "unobservable",
        Status::Reference => "reference",
        Status::NoData => "no_data",
    }
}

fn station_counters(scrape: &mut Scrape, report: &Report) {
    let counters = &report.counters;
    let none = Vec::new();
    let totals = [
        (
            "payloads",
            "Payloads (datagrams, frames, recording packets) the station took",
            counters.payloads,
        ),
        ("blocks", "ASTERIX data blocks decoded", counters.blocks),
        ("records", "ASTERIX records decoded", counters.records),
        (
            "plots",
            "Target reports that became plots in the buffer",
            counters.plots,
        ),
        (
            "service_messages",
            "CAT034/CAT002 service messages and records that are no target report",
            counters.service_messages,
        ),
    ];
    for (name, help, value) in totals {
        scrape.counters(name, help, None).get_or_create(&none).inc_by(value);
    }
    let dropped = scrape.counters("plots_dropped", "Plots dropped, by reason", None);
    for (reason, value) in [
        ("unknown_radar", counters.unknown_radar),
        ("duplicate", counters.duplicates),
        ("no_time", counters.no_time),
        ("invalid", counters.invalid),
        ("buffer_full", counters.dropped_full),
        ("late", counters.dropped_late),
    ] {
        dropped
            .get_or_create(&labels(&[("reason", reason.to_owned())]))
            .inc_by(value);
    }
    let by_kind = |scrape: &mut Scrape, name: &str, help: &str, label: &str, values: Vec<(String, u64)>| {
        let family = scrape.counters(name, help, None);
        for (key, value) in values {
            family.get_or_create(&labels(&[(label, key)])).inc_by(value);
        }
    };
    let owned = |map: &std::collections::BTreeMap<String, u64>| map.iter().map(|(k, v)| (k.clone(), *v)).collect();
    by_kind(
        scrape,
        "decode_errors",
        "Decode errors, by kind",
        "kind",
        owned(&counters.decode_errors),
    );
    by_kind(
        scrape,
        "solve_errors",
        "Solves that could not run, by reason",
        "reason",
        owned(&counters.solve_errors),
    );
    by_kind(
        scrape,
        "skipped_blocks",
        "Data blocks of categories azbias does not decode, by category",
        "category",
        counters
            .skipped_blocks_by_category
            .iter()
            .map(|(k, v)| (k.to_string(), *v))
            .collect(),
    );
    by_kind(
        scrape,
        "source_plots",
        "Plots by source (feed index)",
        "source",
        counters
            .plots_by_source
            .iter()
            .map(|(k, v)| (k.to_string(), *v))
            .collect(),
    );
}

fn feed_counters(scrape: &mut Scrape, report: &Report) {
    type FeedValue = fn(&crate::feed::FeedStats) -> u64;
    let counters: [(&str, &str, Option<Unit>, FeedValue); 10] = [
        ("feed_payloads", "Payloads received", None, |s| s.payloads),
        ("feed_received", "Bytes received", Some(Unit::Bytes), |s| s.bytes),
        (
            "feed_dropped_queue_full",
            "Payloads dropped: the queue to the station was full",
            None,
            |s| s.dropped_queue_full,
        ),
        ("feed_read_errors", "Read errors", None, |s| s.read_errors),
        ("feed_reopened", "Serial ports reopened after a loss", None, |s| {
            s.reopened
        }),
        (
            "feed_open_failures",
            "Failed attempts to open a serial port",
            None,
            |s| s.open_failures,
        ),
        ("feed_fcs_errors", "HDLC frames with a bad FCS", None, |s| s.fcs_errors),
        ("feed_malformed_frames", "Malformed frames", None, |s| {
            s.malformed_frames
        }),
        (
            "feed_overruns",
            "Deframer overruns (frames longer than its buffer)",
            None,
            |s| s.overruns,
        ),
        ("feed_discarded", "Bytes the deframer skipped", Some(Unit::Bytes), |s| {
            s.discarded_bytes
        }),
    ];
    for (name, help, unit, value) in counters {
        let family = scrape.counters(name, help, unit);
        for feed in &report.feeds {
            family
                .get_or_create(&labels(&[("feed", feed.name.clone())]))
                .inc_by(value(&feed.stats));
        }
    }
}
