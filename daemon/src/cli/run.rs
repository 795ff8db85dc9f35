//! `azbias run --config FILE`: the station daemon.
//!
//! Order of things: logging starts first (so a bad configuration is logged like everything else), then the
//! configuration is read and checked, the checkpoint (if configured) restored, the feeds started, and the loop runs
//! until SIGINT or SIGTERM:
//!
//! - payloads from the feeds' bounded queue go to [`Station::ingest`], and [`Station::poll`] is asked after each
//!   one and at least every [`TICK`] when the feeds are quiet; the station solves on the plots' own time of day,
//!   or after `period_s` of wall time when no plots arrive. Each report is one JSON line appended to
//!   `report.path` (`"-"`: stdout), flushed at once.
//! - every `checkpoint.interval_s` of wall time the station's state is written atomically.
//! - on SIGINT/SIGTERM: the feeds stop (within [`feed::POLL_INTERVAL`]), the payloads already queued are
//!   ingested, a final report is made over the current window, the final checkpoint is written, and the feeds'
//!   counters are logged. The exit status is 0.
//!
//! With `[metrics] address`, the last report, the buffered plots and the checkpoint's age are also served as
//! OpenMetrics text at `/metrics` ([`crate::metrics`]), from a thread of its own.
//!
//! Logs go to stderr through `tracing` (level from `RUST_LOG`, default `info`); under systemd the journal keeps
//! them (docs/deployment.md).

use std::fs::OpenOptions;
use std::io::{self, IsTerminal, Write};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError};
use std::sync::Arc;
use std::time::{Duration, Instant, SystemTime};

use crate::config::Config;
use crate::feed::{self, Feeds, Payload};
use crate::metrics::Metrics;
use crate::report::Report;
use crate::station::{Now, Source, Station};

/// Longest wait for a payload before the loop looks at the schedule and the stop flag.
pub const TICK: Duration = Duration::from_millis(250);
/// Feed counters are logged with every report, and at least this often.
const STATS_INTERVAL: Duration = Duration::from_secs(600);

#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// The station's configuration (TOML; `azbias validate` checks it).
    #[arg(long)]
    config: PathBuf,
}

/// Starts `tracing` on stderr: `RUST_LOG` filters (default `info`), colours only on a terminal.
pub fn init_logging() {
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info"));
    let _ = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(io::stderr)
        .with_ansi(io::stderr().is_terminal())
        .try_init();
}

pub fn run(args: &RunArgs) -> ExitCode {
    init_logging();
    match daemon(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            for line in message.lines() {
                tracing::error!("{line}");
            }
            ExitCode::FAILURE
        }
    }
}

/// Where reports go: the report file, and the metrics endpoint if there is one.
struct ReportOut {
    out: ReportFile,
    metrics: Option<Metrics>,
}

impl ReportOut {
    /// Writes one report line (a failure, such as a full disk, is logged and the daemon goes on), then shows the
    /// report on the metrics endpoint with the station's `buffered_plots`.
    fn write(&mut self, report: &Report, buffered_plots: usize) {
        self.out.write(report);
        if let Some(metrics) = &self.metrics {
            metrics.update(|snapshot| {
                snapshot.report = Some(report.clone());
                snapshot.reported_at = Some(SystemTime::now());
                snapshot.reports += 1;
                snapshot.buffered_plots = buffered_plots;
            });
        }
    }

    fn checkpoint_written(&self) {
        if let Some(metrics) = &self.metrics {
            metrics.update(|snapshot| snapshot.checkpoint_written = Some(SystemTime::now()));
        }
    }
}

/// Where report lines go.
enum ReportFile {
    Stdout(io::Stdout),
    File(PathBuf, std::fs::File),
}

impl ReportFile {
    fn open(path: &str) -> Result<ReportFile, String> {
        if path == "-" {
            return Ok(ReportFile::Stdout(io::stdout()));
        }
        let path = PathBuf::from(path);
        let file = OpenOptions::new()
            .create(true)
            .append(true)
            .open(&path)
            .map_err(|e| format!("report file {}: {e}", path.display()))?;
        Ok(ReportFile::File(path, file))
    }

    fn write(&mut self, report: &Report) {
        let line = report.to_json_line() + "\n";
        let written = match self {
            ReportFile::Stdout(stdout) => {
                let mut lock = stdout.lock();
                lock.write_all(line.as_bytes()).and_then(|()| lock.flush())
            }
            ReportFile::File(_, file) => file.write_all(line.as_bytes()),
        };
        if let Err(e) = written {
            let target = match self {
                ReportFile::Stdout(_) => "stdout".to_owned(),
                ReportFile::File(path, _) => path.display().to_string(),
            };
            tracing::error!("cannot write the report to {target}: {e}");
        }
    }
}

fn daemon(args: &RunArgs) -> Result<(), String> {
    tracing::info!(config = %args.config.display(), version = env!("CARGO_PKG_VERSION"), "azbias run starting");
    let config = Config::load(&args.config).map_err(|e| e.to_string())?;
    tracing::info!(
        radars = config.station.radars.len(),
        references = config.station.references.len(),
        feeds = config.feeds.len(),
        "configuration loaded"
    );

    let stop = Arc::new(AtomicBool::new(false));
    for signal in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register(signal, stop.clone()).map_err(|e| format!("signal handler: {e}"))?;
    }

    let mut station = Station::new(config.station.clone());
    let checkpoint = config.checkpoint.clone();
    let restored_age = checkpoint
        .as_ref()
        .and_then(|checkpoint| restore_checkpoint(&mut station, checkpoint));
    let mut reports = ReportOut {
        out: ReportFile::open(&config.report.path)?,
        metrics: match config.metrics {
            Some(metrics) => {
                let metrics = Metrics::serve(metrics.address)?;
                tracing::info!(address = %metrics.address(), "metrics endpoint at /metrics");
                Some(metrics)
            }
            None => None,
        },
    };
    if let (Some(metrics), Some(age)) = (&reports.metrics, restored_age) {
        metrics.update(|snapshot| snapshot.checkpoint_written = SystemTime::now().checked_sub(age));
    }

    let (mut feeds, queue) = Feeds::start(&config.feeds, feed::QUEUE_CAPACITY).map_err(|e| e.to_string())?;
    if feeds.is_empty() {
        tracing::warn!("no [[feed]] configured: only the quiet-feed schedule will report");
    }

    let mut last_checkpoint = Instant::now();
    let mut last_stats = Instant::now();
    while !stop.load(Ordering::Relaxed) {
        match queue.recv_timeout(TICK) {
            Ok(payload) => {
                ingest(&mut station, &payload);
                // Take what else is queued before looking at the clocks.
                for payload in queue.try_iter().take(feed::QUEUE_CAPACITY) {
                    ingest(&mut station, &payload);
                    poll(&mut station, &mut reports, &feeds, &mut last_stats);
                }
            }
            Err(RecvTimeoutError::Timeout) => {}
            // No feed threads (none configured): only the clock drives the loop.
            Err(RecvTimeoutError::Disconnected) => std::thread::sleep(TICK),
        }
        poll(&mut station, &mut reports, &feeds, &mut last_stats);
        if last_stats.elapsed() >= STATS_INTERVAL {
            log_feed_stats(&feeds);
            last_stats = Instant::now();
        }
        if let Some(checkpoint) = &checkpoint {
            if last_checkpoint.elapsed().as_secs_f64() >= checkpoint.interval_s {
                if save_checkpoint(&station, checkpoint) {
                    reports.checkpoint_written();
                }
                last_checkpoint = Instant::now();
            }
        }
    }

    tracing::info!("signal received: stopping");
    feeds.stop();
    drain(&mut station, &queue);
    let report = with_feed_stats(station.solve_now(Now::system()), &feeds);
    reports.write(&report, station.buffered_plots());
    log_report(&report);
    if let Some(checkpoint) = &checkpoint {
        if save_checkpoint(&station, checkpoint) {
            reports.checkpoint_written();
            tracing::info!(path = %checkpoint.path.display(), "final checkpoint written");
        }
    }
    log_feed_stats(&feeds);
    tracing::info!("azbias run stopped");
    Ok(())
}

fn ingest(station: &mut Station, payload: &Payload) {
    let source = Source(u16::try_from(payload.feed).unwrap_or(u16::MAX));
    let ingested = station.ingest(&payload.bytes, source);
    if ingested.errors > 0 {
        tracing::debug!(
            feed = payload.feed,
            errors = ingested.errors,
            "payload with decode errors"
        );
    }
}

/// Ingests every payload still queued (the feeds have stopped, so this ends).
fn drain(station: &mut Station, queue: &Receiver<Payload>) {
    let mut drained = 0usize;
    while let Ok(payload) = queue.try_recv() {
        ingest(station, &payload);
        drained += 1;
    }
    if drained > 0 {
        tracing::info!(payloads = drained, "queued payloads ingested before the final report");
    }
}

fn poll(station: &mut Station, reports: &mut ReportOut, feeds: &Feeds, last_stats: &mut Instant) {
    if let Some(report) = station.poll(Now::system()) {
        let report = with_feed_stats(report, feeds);
        reports.write(&report, station.buffered_plots());
        log_report(&report);
        log_feed_stats(feeds);
        *last_stats = Instant::now();
    }
}

/// The report with every feed's counters, which only the run loop knows.
fn with_feed_stats(mut report: Report, feeds: &Feeds) -> Report {
    report.feeds = feeds
        .stats()
        .into_iter()
        .map(|(name, stats)| crate::report::FeedReport {
            name: name.to_string(),
            stats,
        })
        .collect();
    report
}

fn log_report(report: &Report) {
    let ok = report
        .radars
        .iter()
        .filter(|radar| radar.status == crate::report::Status::Ok)
        .count();
    tracing::info!(
        window_end_tod_s = report.window.end_tod_s,
        plots = report.plots,
        aircraft = report.aircraft,
        radars_ok = ok,
        reference_reports = report
            .references
            .iter()
            .map(|reference| reference.reports)
            .sum::<usize>(),
        converged = report.converged,
        solve_ms = report.solve_ms,
        unknown_radar = report.counters.unknown_radar,
        decode_errors = report.counters.decode_error_total(),
        "report"
    );
}

fn log_feed_stats(feeds: &Feeds) {
    for (name, stats) in feeds.stats() {
        tracing::info!(
            feed = %name,
            payloads = stats.payloads,
            bytes = stats.bytes,
            dropped_queue_full = stats.dropped_queue_full,
            read_errors = stats.read_errors,
            reopened = stats.reopened,
            open_failures = stats.open_failures,
            fcs_errors = stats.fcs_errors,
            malformed_frames = stats.malformed_frames,
            overruns = stats.overruns,
            discarded_bytes = stats.discarded_bytes,
            "feed stats"
        );
    }
}

/// Restores the checkpoint if there is a good one, and returns its age.
fn restore_checkpoint(station: &mut Station, checkpoint: &crate::config::CheckpointConfig) -> Option<Duration> {
    use crate::checkpoint::Restored;
    match crate::checkpoint::restore(station, &checkpoint.path, SystemTime::now()) {
        Restored::Missing => {
            tracing::info!(path = %checkpoint.path.display(), "no checkpoint yet: starting empty");
            None
        }
        Restored::Restored { plots, age } => {
            tracing::info!(path = %checkpoint.path.display(), plots, age_s = age.as_secs(), "checkpoint restored");
            Some(age)
        }
        Restored::Ignored(e) => {
            tracing::warn!(path = %checkpoint.path.display(), "checkpoint ignored, starting empty: {e}");
            None
        }
    }
}

/// Writes the checkpoint; a failure is logged and the daemon goes on (the next interval tries again).
fn save_checkpoint(station: &Station, checkpoint: &crate::config::CheckpointConfig) -> bool {
    match crate::checkpoint::save(&checkpoint.path, station, SystemTime::now()) {
        Ok(()) => {
            tracing::debug!(path = %checkpoint.path.display(), "checkpoint written");
            true
        }
        Err(e) => {
            tracing::error!(path = %checkpoint.path.display(), "cannot write the checkpoint: {e}");
            false
        }
    }
}
