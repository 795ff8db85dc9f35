//! `azbias estimate --config FILE RECORDING...`: the station's pipeline over recordings.
//!
//! Every payload of every recording (in the order given) goes through [`Station::ingest`], exactly as a live
//! feed's would. Without `--window-s` the whole of the recordings is one window and one report is printed; with
//! `--window-s N` the station runs its live schedule (a report every `period_s` of plot time over the last `N` s,
//! `period_s` from the configuration, at most `N`) and prints each report as a JSON line, the last one over the
//! window at the end of the recordings. Damaged parts of recordings are reported on stderr and counted in the
//! report (`counters.decode_errors`, `recording_*` kinds for the recording's framing).
//!
//! `--resume` starts from the configuration's `[checkpoint]` (a damaged one is reported and ignored) and writes
//! it back at the end, so recordings split over several files can be processed one run at a time.

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Instant, SystemTime};

use super::progress;
use crate::checkpoint::{self, Restored};
use crate::config::Config;
use crate::recording::{self, Format};
use crate::station::{Now, SolverKind, Source, Station};

/// The whole recording as one window: longer than any recording (s).
const WHOLE_RECORDING_S: f64 = 1e12;

/// Arguments of `azbias estimate`.
#[derive(Debug, clap::Args)]
pub struct EstimateArgs {
    /// The station's configuration (radars; feeds are ignored).
    #[arg(long)]
    pub config: PathBuf,
    /// Solve every `period_s` over the last N seconds of plots (one JSON line each), instead of one report over
    /// the whole recording.
    #[arg(long)]
    pub window_s: Option<f64>,
    /// Draw the (last) solve into this SVG file: the map, and per radar its residuals against azimuth, range and
    /// time, before and after correction.
    #[arg(long)]
    pub svg: Option<PathBuf>,
    /// How the recordings store ASTERIX; detected from their first bytes when not given.
    #[arg(long, value_enum)]
    pub format: Option<Format>,
    /// Solver, overriding the configuration's `estimator.solver`.
    #[arg(long, value_enum)]
    pub solver: Option<SolverKind>,
    /// Start from the configuration's checkpoint and write it back at the end.
    #[arg(long)]
    pub resume: bool,
    /// Recordings: raw blocks, pcap, pcapng, FINAL, GPS or ORADIS.
    #[arg(required = true)]
    pub recordings: Vec<PathBuf>,
}

/// Runs `azbias estimate`. Exit 2 for a bad configuration, 1 when no recording could be read.
pub fn run(args: &EstimateArgs) -> ExitCode {
    let mut config = match Config::load(&args.config) {
        Ok(config) => config,
        Err(error) => {
            eprintln!("{error}");
            return ExitCode::from(2);
        }
    };
    if let Some(solver) = args.solver {
        config.station.estimator.solver = solver;
    }
    match args.window_s {
        Some(window_s) if window_s > 0.0 && window_s.is_finite() => {
            config.station.estimator.window_s = window_s;
            config.station.estimator.period_s = config.station.estimator.period_s.min(window_s);
        }
        Some(window_s) => {
            eprintln!("azbias estimate: --window-s must be positive, not {window_s}");
            return ExitCode::from(2);
        }
        None => config.station.estimator.window_s = WHOLE_RECORDING_S,
    }
    let checkpoint = config.checkpoint.clone();
    let mut station = Station::new(config.station);
    if args.svg.is_some() {
        station.keep_solved_plots();
    }
    if args.resume {
        match &checkpoint {
            Some(checkpoint) => match checkpoint::restore(&mut station, &checkpoint.path, SystemTime::now()) {
                Restored::Missing => eprintln!("{}: no checkpoint yet, starting empty", checkpoint.path.display()),
                Restored::Restored { plots, age } => {
                    eprintln!(
                        "{}: restored {plots} plots ({} s old)",
                        checkpoint.path.display(),
                        age.as_secs()
                    )
                }
                Restored::Ignored(error) => eprintln!("{error}; ignored, starting empty"),
            },
            None => eprintln!(
                "azbias estimate: --resume needs a [checkpoint] in {}",
                args.config.display()
            ),
        }
    }

    // A fixed instant: the quiet-feed fallback runs on wall time, which has no meaning for a recording.
    let started = Instant::now();
    let now = || Now {
        instant: started,
        utc: SystemTime::now(),
    };
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    let mut readable = 0;
    let progress = progress::over_files(&args.recordings);
    let mut bytes_done = 0u64;
    for (index, path) in args.recordings.iter().enumerate() {
        let (file, detection) = match recording::open(path, args.format) {
            Ok(opened) => opened,
            Err(error) => {
                progress.suspend(|| eprintln!("{}: {error}", path.display()));
                continue;
            }
        };
        readable += 1;
        let format = super::format_to_read(path, args.format, detection.as_ref());
        let source = Source(index.min(usize::from(u16::MAX)) as u16);
        // In windows, so that memory does not grow with the recording (see recording::read_file).
        let file_len = recording::read_file(file, format, recording::WINDOW, |chunk| match chunk {
            Ok(chunk) => {
                progress.set_position(bytes_done + chunk.offset as u64);
                let _ingested = station.ingest(chunk.payload, source);
                if args.window_s.is_some() {
                    if let Some(report) = station.poll(now()) {
                        let _ = writeln!(out, "{}", report.to_json_line());
                    }
                }
            }
            Err(error) => {
                progress.suspend(|| eprintln!("{}: {error}", path.display()));
                station.count_error(&format!("recording_{}", error.kind.name()));
            }
        });
        match file_len {
            Ok(file_len) => bytes_done += file_len,
            Err(error) => progress.suspend(|| eprintln!("{}: {error}", path.display())),
        }
    }
    progress.finish_and_clear();
    if readable == 0 {
        return ExitCode::FAILURE;
    }
    let counters = station.counters();
    eprintln!(
        "azbias estimate: {} plots from {} records; dropped: {} unknown radar, {} duplicate, {} without time; {} decode errors",
        counters.plots,
        counters.records,
        counters.unknown_radar,
        counters.duplicates,
        counters.no_time,
        counters.decode_error_total()
    );
    if !station.config().references.is_empty() {
        eprintln!(
            "azbias estimate: {} ADS-B reports; dropped: {} below the NIC/NACp floors, {} without geometric height, {} without address",
            counters.reference_reports,
            counters.reference_screened,
            counters.reference_no_height,
            counters.reference_no_address
        );
    }
    for ((sac, sic), plots) in station.unknown_sources() {
        eprintln!("azbias estimate: {plots} plots from SAC/SIC {sac}/{sic}, which the configuration does not name");
    }
    let report = station.solve_now(now());
    let _ = writeln!(out, "{}", report.to_json_line());
    let _ = out.flush();

    if let Some(path) = &args.svg {
        match station.last_solution() {
            Some(solution) => {
                let written = crate::svg::draw(solution, station.config(), &report)
                    .and_then(|svg| std::fs::write(path, svg).map_err(|error| error.to_string()));
                if let Err(error) = written {
                    eprintln!("{}: {error}", path.display());
                }
            }
            None => eprintln!("{}: nothing to draw (no aircraft seen by two radars)", path.display()),
        }
    }
    if args.resume {
        if let Some(checkpoint) = &checkpoint {
            if let Err(error) = checkpoint::save(&checkpoint.path, &station, SystemTime::now()) {
                eprintln!("{error}");
            }
        }
    }
    ExitCode::SUCCESS
}
