//! The station: everything between received bytes and bias reports, without I/O (the shape of statime's and
//! ntpd-rs's cores). The run loop and `azbias estimate` feed it payloads and ask it for reports; it never reads a
//! socket, a file or a clock (time comes in as [`Now`]).
//!
//! - [`Station::ingest`] takes one payload (a UDP datagram, a deframed serial frame, a recording chunk: one or
//!   more ASTERIX data blocks), decodes it with the core codec, turns CAT048/CAT001 target reports of configured
//!   radars into plots and buffers them. Plots from unknown SAC/SIC, duplicates (redundant feeds), plots without a
//!   time, and decode errors (by kind) are counted in [`Counters`]; nothing in a payload can make it panic.
//! - [`Station::poll`] says when a solve is due and does it. The schedule runs on the plots' own time of day
//!   (made continuous across midnight), so a recording replayed faster than real time gives the reports it gave
//!   live: a solve is due each `period_s` of plot time, over the `window_s` of plots before that instant. When the
//!   feeds go quiet, `poll` still solves once `period_s` of wall time has passed since the last report, over a
//!   window that moves on with the wall clock (so plots age out and radars end as `no_data`).
//! - [`Station::solve_now`] solves the current window at once (`azbias estimate`, shutdown).
//!
//! Each solve associates the window's plots ([`crate::associate`]), chooses up to [`MAX_AIRCRAFT`] aircraft seen
//! by two or more radars (greedy on the information they add per radar, so that every radar's overlaps are
//! represented), builds a core problem (boxed: megabytes), warm-starts it from the last solution, solves, and
//! combines each radar's window estimate with the combined estimate as of the window's first plot, a scalar
//! Kalman step with a random walk of `bias_drift_deg_per_sqrt_h` ([`BiasFilter::combine`]; only independent
//! estimates are combined, since successive windows share most of their plots).
//!
//! Memory is bounded whatever the input: the plot buffer holds at most `estimator.max_plots` (oldest dropped and
//! counted), the duplicate memory [`DUPLICATE_MEMORY`] keys, the list of unknown SAC/SIC pairs at most [`MAX_SOURCES`] entries.

use std::collections::{BTreeMap, HashMap, HashSet, VecDeque};
use std::time::{Instant, SystemTime};

use azbias_core::asterix::item::METRES_PER_NAUTICAL_MILE;
use azbias_core::asterix::{self, DataSource, Record, TargetReport, TimeOfDay};
use azbias_core::plot::Plot;
use azbias_core::problem::{Problem, ProblemConfig, ProblemError, MIN_PLOTS_PER_SEGMENT};
use azbias_core::radar::Radar;
use azbias_core::solve::hooke_jeeves::{HookeJeeves, HookeJeevesConfig};
use azbias_core::solve::lm::{LevenbergMarquardt, LmConfig};
use azbias_core::solve::{BiasStatus, Estimate, SolveReport, Termination};
use rand_core::SeedableRng;
use serde::{Deserialize, Serialize};

use crate::associate::{AssociatedTrack, Association, Associator, PlotInput, TrackKey, MIN_PLOTS_PER_RADAR};
use crate::config::{Config, SolverKind};
use crate::report::{self, AssociationSummary, Counters, RadarReport, Report, Status, Window};

/// Radar capacity of a station's problem.
pub const MAX_RADARS: usize = 16;
/// Aircraft (tracks) per solve.
pub const MAX_AIRCRAFT: usize = 32;
/// Track vertices per solve, over all tracks.
pub const MAX_VERTICES: usize = 4096;
/// Plots per solve, over all tracks; tracks with more are thinned evenly.
pub const MAX_SOLVE_PLOTS: usize = 16384;
/// Recent plot keys remembered to recognise duplicates from redundant feeds (a few minutes of busy traffic).
pub const DUPLICATE_MEMORY: usize = 1 << 16;
/// Unknown SAC/SIC pairs listed by [`Station::unknown_sources`], and sources counted apart.
pub const MAX_SOURCES: usize = 256;

const SECONDS_PER_DAY: f64 = 86_400.0;
/// Stack for a solve: the core's problem and solver workspaces are fixed-size values of a few megabytes, which
/// unoptimised builds move through the stack on their way into their boxes.
const SOLVE_STACK_BYTES: usize = 256 << 20;
/// Seed of the Hooke–Jeeves perturbations (fixed: the same plots give the same report).
const HOOKE_JEEVES_SEED: u64 = 0x5eed_a2b1;
/// A window estimate this many sigmas from the filter's (both uncertainties combined) restarts the filter: the
/// radar was realigned, or the earlier estimate was wrong.
const FILTER_RESET_SIGMAS: f64 = 5.0;
/// Combined estimates kept per radar for later windows to start from (about `window_s / period_s` are needed).
pub const MAX_FILTER_HISTORY: usize = 4096;

/// The caller's clocks at one instant: monotonic for the quiet-feed schedule, UTC for the report's time stamp.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Now {
    pub instant: Instant,
    pub utc: SystemTime,
}

impl Now {
    /// The system's clocks now.
    pub fn system() -> Now {
        Now {
            instant: Instant::now(),
            utc: SystemTime::now(),
        }
    }
}

/// Where a payload came from: the index of the feed in the configuration (recordings: the file's number). Plots
/// do not depend on it; it is counted in `counters.plots_by_source` (sources from [`MAX_SOURCES`] - 1 on share
/// one entry).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Source(pub u16);

/// What one [`Station::ingest`] did with its payload.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[must_use]
pub struct Ingested {
    /// Plots added to the buffer.
    pub plots: usize,
    /// Target reports dropped (unknown radar, duplicate, no time, invalid, late).
    pub dropped: usize,
    /// Decode errors (each loses the rest of its block or payload).
    pub errors: usize,
}

/// One radar's combined bias estimate, as of one solve.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BiasFilter {
    pub bias_rad: f64,
    pub variance_rad2: f64,
    /// Plot time (continuous s) of the solve.
    pub time_s: f64,
}

impl BiasFilter {
    /// Combines a window's estimate `bias_rad` +- `sigma_rad`, ending at `time_s`, with `prior`: the combined
    /// estimate as of a solve at or before the window's first plot, so that it holds none of the window's plots
    /// and the two are independent (successive windows overlap: adding each to the last combined estimate would
    /// count the shared plots over and over). The prior's variance grows by the random walk
    /// `drift_rad2_per_s * dt` first. Without a prior the window's estimate stands alone; one beyond
    /// [`FILTER_RESET_SIGMAS`] of the prior restarts from it (the radar was realigned, or the prior was wrong).
    pub fn combine(
        prior: Option<BiasFilter>,
        bias_rad: f64,
        sigma_rad: f64,
        time_s: f64,
        drift_rad2_per_s: f64,
    ) -> BiasFilter {
        let measurement = sigma_rad * sigma_rad;
        let alone = BiasFilter {
            bias_rad,
            variance_rad2: measurement,
            time_s,
        };
        let Some(prior) = prior else {
            return alone;
        };
        let predicted = prior.variance_rad2 + drift_rad2_per_s * (time_s - prior.time_s).max(0.0);
        let innovation = bias_rad - prior.bias_rad;
        if innovation.abs() > FILTER_RESET_SIGMAS * (predicted + measurement).sqrt() {
            return alone;
        }
        let gain = predicted / (predicted + measurement);
        BiasFilter {
            bias_rad: prior.bias_rad + gain * innovation,
            variance_rad2: (1.0 - gain) * predicted,
            time_s,
        }
    }
}

/// What a station keeps of its last solve: for warm starts and for drawing (`estimate --svg`). Positions are in
/// the system frame (ENU at the radar sites' centroid, m).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Solution {
    pub tracks: Vec<SolvedTrack>,
    /// The window's estimate per radar (rad), where it was observable.
    pub biases_rad: Vec<Option<f64>>,
    /// Radar sites in the system frame.
    pub sites: Vec<[f64; 3]>,
}

/// One aircraft of a solve.
#[derive(Clone, Debug, PartialEq)]
pub struct SolvedTrack {
    pub key: TrackKey,
    pub vertex_times_s: Vec<f64>,
    pub vertices: Vec<[f64; 3]>,
    pub altitude_offset_m: f64,
    pub plots: Vec<SolvedPlot>,
}

/// One plot of a solve, placed where its radar measured it and where it lies after bias correction (both at the
/// elevation of the reconstructed track).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolvedPlot {
    pub radar: u8,
    pub time_s: f64,
    pub measured: [f64; 3],
    pub corrected: [f64; 3],
}

/// Everything a checkpoint restores (see [`crate::checkpoint`]).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct StationState {
    /// Buffered plots, oldest first; radar indices refer to `radars`.
    pub plots: Vec<PlotInput>,
    /// (SAC, SIC) of each radar index the plots and filters use, to map them onto a changed configuration.
    pub radars: Vec<(u8, u8)>,
    pub filters: Vec<Option<BiasFilter>>,
    /// Per radar index, the combined estimates later windows may start from, oldest first.
    pub filter_history: Vec<Vec<BiasFilter>>,
    pub latest_s: Option<f64>,
    pub next_solve_s: Option<f64>,
    pub counters: Counters,
}

/// The station. See the module documentation.
#[derive(Debug)]
pub struct Station {
    config: Config,
    radars: Vec<Radar>,
    associator: Associator,
    plots: VecDeque<PlotInput>,
    duplicates: HashSet<PlotKey>,
    duplicate_order: VecDeque<PlotKey>,
    /// Latest plot time seen (continuous s), and the wall instant it was seen at.
    latest_s: Option<f64>,
    latest_wall: Option<Instant>,
    next_solve_s: Option<f64>,
    last_report_wall: Option<Instant>,
    /// Last CAT002 time of day per radar index, to resolve CAT001's truncated times.
    cat002_time: HashMap<u8, TimeOfDay>,
    filters: Vec<Option<BiasFilter>>,
    /// Per radar, combined estimates of recent solves, oldest first: the priors of later windows.
    history: Vec<VecDeque<BiasFilter>>,
    counters: Counters,
    unknown_sources: BTreeMap<(u8, u8), u64>,
    last_solution: Option<Solution>,
}

/// A plot as the wire quantises it: radar, time (1/128 s), range (1/256 NM), azimuth (2^-16 turn).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
struct PlotKey {
    radar: u8,
    time: i64,
    range: i64,
    azimuth: i64,
}

impl PlotKey {
    fn of(plot: &PlotInput) -> PlotKey {
        PlotKey {
            radar: plot.radar,
            time: (plot.time_s.rem_euclid(SECONDS_PER_DAY) * 128.0).round() as i64,
            range: (plot.range_m / METRES_PER_NAUTICAL_MILE * 256.0).round() as i64,
            azimuth: (plot.azimuth_rad / std::f64::consts::TAU * 65_536.0).round() as i64,
        }
    }
}

impl Station {
    /// A station for a checked configuration, with nothing buffered.
    pub fn new(config: Config) -> Station {
        let radars: Vec<Radar> = config.radars.iter().map(|radar| radar.to_radar()).collect();
        let associator = Associator::new(&radars, config.association.clone());
        let filters = vec![None; radars.len()];
        let history = vec![VecDeque::new(); radars.len()];
        Station {
            config,
            radars,
            associator,
            plots: VecDeque::new(),
            duplicates: HashSet::new(),
            duplicate_order: VecDeque::new(),
            latest_s: None,
            latest_wall: None,
            next_solve_s: None,
            last_report_wall: None,
            cat002_time: HashMap::new(),
            filters,
            history,
            counters: Counters::default(),
            unknown_sources: BTreeMap::new(),
            last_solution: None,
        }
    }

    pub fn config(&self) -> &Config {
        &self.config
    }

    pub fn counters(&self) -> &Counters {
        &self.counters
    }

    /// Plots from SAC/SIC pairs not in the configuration, by pair (at most [`MAX_SOURCES`] pairs listed).
    pub fn unknown_sources(&self) -> &BTreeMap<(u8, u8), u64> {
        &self.unknown_sources
    }

    /// Plots in the buffer.
    pub fn buffered_plots(&self) -> usize {
        self.plots.len()
    }

    /// The combined bias estimate per radar (configuration order).
    #[cfg_attr(not(test), allow(dead_code))]
    pub fn filters(&self) -> &[Option<BiasFilter>] {
        &self.filters
    }

    /// The last solve's tracks and plots, if there was one with aircraft.
    pub fn last_solution(&self) -> Option<&Solution> {
        self.last_solution.as_ref()
    }

    /// Counts an error found before the station saw the bytes (a recording's framing, a feed's deframer) under
    /// `kind` in `counters.decode_errors`.
    pub fn count_error(&mut self, kind: &str) {
        self.counters.decode_error(kind);
    }

    /// Decodes one payload (one or more ASTERIX data blocks) from `source` and buffers its plots.
    pub fn ingest(&mut self, payload: &[u8], source: Source) -> Ingested {
        let mut ingested = Ingested::default();
        self.counters.payloads += 1;
        let plots_before = self.counters.plots;
        for block in asterix::blocks(payload) {
            let block = match block {
                Ok(block) => block,
                Err(error) => {
                    // A bad header: block LEN is the only way to the next block, so the payload ends here.
                    self.counters.decode_error(error.name());
                    ingested.errors += 1;
                    break;
                }
            };
            self.counters.blocks += 1;
            for record in block.records() {
                match record {
                    Ok(record) => {
                        self.counters.records += 1;
                        match self.record(&record) {
                            Some(true) => ingested.plots += 1,
                            Some(false) => ingested.dropped += 1,
                            None => {}
                        }
                    }
                    Err(error) => {
                        // Records carry no length: the rest of the block is lost.
                        self.counters.decode_error(error.name());
                        ingested.errors += 1;
                        break;
                    }
                }
            }
        }
        let slot = source.0.min(MAX_SOURCES as u16 - 1);
        *self.counters.plots_by_source.entry(slot).or_default() += self.counters.plots - plots_before;
        ingested
    }

    /// One record: `Some(true)` if it became a plot, `Some(false)` if a target report was dropped, `None` for a
    /// service message.
    fn record(&mut self, record: &Record<'_>) -> Option<bool> {
        let report = match record {
            Record::Cat048(record) => TargetReport::from_cat048(record),
            Record::Cat001(record) => {
                let reference = record
                    .data_source()
                    .and_then(|source| self.radar_index(source))
                    .and_then(|index| self.cat002_time.get(&index).copied())
                    .or_else(|| {
                        self.latest_s
                            .and_then(|t| TimeOfDay::from_seconds(t.rem_euclid(SECONDS_PER_DAY)).ok())
                    });
                TargetReport::from_cat001(record, reference)
            }
            Record::Cat002(record) => {
                if let (Some(source), Some(time)) = (record.data_source(), record.time_of_day()) {
                    if let Some(index) = self.radar_index(source) {
                        self.cat002_time.insert(index, time);
                    }
                }
                self.counters.service_messages += 1;
                return None;
            }
            _ => {
                self.counters.service_messages += 1;
                return None;
            }
        };
        let report = match report {
            Ok(report) => report,
            Err(_) => {
                // A CAT048/CAT001 record without position or source: a track message or status, not a plot.
                self.counters.service_messages += 1;
                return None;
            }
        };
        Some(self.target_report(&report))
    }

    fn radar_index(&self, source: DataSource) -> Option<u8> {
        self.config.radar_index(source.sac, source.sic).map(|index| index as u8)
    }

    /// Buffers a target report as a plot; false if it was dropped (and counted).
    fn target_report(&mut self, report: &TargetReport) -> bool {
        let Some(radar) = self.radar_index(report.source) else {
            self.counters.unknown_radar += 1;
            let key = (report.source.sac, report.source.sic);
            if self.unknown_sources.len() < MAX_SOURCES || self.unknown_sources.contains_key(&key) {
                *self.unknown_sources.entry(key).or_default() += 1;
            }
            return false;
        };
        let Some(tod) = report.time_of_day_s else {
            self.counters.no_time += 1;
            return false;
        };
        let azimuth_rad = report.azimuth_deg.to_radians();
        if !(report.range_m > 0.0 && report.range_m.is_finite() && azimuth_rad.is_finite() && tod.is_finite()) {
            self.counters.invalid += 1;
            return false;
        }
        let plot = PlotInput {
            radar,
            time_s: self.continuous_time(tod),
            range_m: report.range_m,
            azimuth_rad,
            altitude: report.altitude(),
            mode_s: report.aircraft_address.map(|address| address.0),
            mode3a: report.mode3a.map(|code| code.code),
        };
        self.buffer(plot)
    }

    /// A time of day made continuous with the latest plot time: the nearest `tod + k * 86400`.
    fn continuous_time(&self, tod: f64) -> f64 {
        match self.latest_s {
            None => tod,
            Some(latest) => tod + ((latest - tod) / SECONDS_PER_DAY).round() * SECONDS_PER_DAY,
        }
    }

    /// Adds a plot to the buffer (dropping the oldest when full), unless it is a duplicate or too old.
    fn buffer(&mut self, plot: PlotInput) -> bool {
        let key = PlotKey::of(&plot);
        if self.duplicates.contains(&key) {
            self.counters.duplicates += 1;
            return false;
        }
        if let Some(latest) = self.latest_s {
            if plot.time_s < latest - self.config.estimator.window_s {
                self.counters.dropped_late += 1;
                return false;
            }
        }
        if self.duplicate_order.len() == DUPLICATE_MEMORY {
            if let Some(old) = self.duplicate_order.pop_front() {
                self.duplicates.remove(&old);
            }
        }
        self.duplicates.insert(key);
        self.duplicate_order.push_back(key);
        if self.plots.len() >= self.config.estimator.max_plots {
            self.plots.pop_front();
            self.counters.dropped_full += 1;
        }
        if self.latest_s.is_none_or(|latest| plot.time_s > latest) {
            self.latest_s = Some(plot.time_s);
            self.latest_wall = None;
        }
        if self.next_solve_s.is_none() {
            self.next_solve_s = Some(plot.time_s + self.config.estimator.period_s);
        }
        self.plots.push_back(plot);
        self.counters.plots += 1;
        true
    }

    /// Drops plots older than the window before `end_s` from the front of the buffer.
    fn trim(&mut self, end_s: f64) {
        let oldest = end_s - self.config.estimator.window_s;
        while self.plots.front().is_some_and(|plot| plot.time_s < oldest) {
            self.plots.pop_front();
        }
    }

    /// Solves if one is due: each `period_s` of plot time, or after `period_s` of wall time without a report
    /// when the feeds have gone quiet. Call it after every [`Station::ingest`] and now and then when idle.
    pub fn poll(&mut self, now: Now) -> Option<Report> {
        let last_report = *self.last_report_wall.get_or_insert(now.instant);
        if self.latest_s.is_some() && self.latest_wall.is_none() {
            self.latest_wall = Some(now.instant);
        }
        let period = self.config.estimator.period_s;
        if let (Some(latest), Some(next)) = (self.latest_s, self.next_solve_s) {
            if latest > next {
                // Solve at the boundary, not at the latest plot, once a plot past it has come: the window does not
                // depend on how plots were batched into payloads. Boundaries passed without a solve (a jump in
                // time) are skipped.
                let skipped = ((latest - next) / period).floor();
                let boundary = next + skipped * period;
                self.next_solve_s = Some(boundary + period);
                return Some(self.solve_at(boundary, now));
            }
        }
        let quiet = now.instant.saturating_duration_since(last_report).as_secs_f64();
        if quiet >= period {
            let latest = self.latest_s?;
            let since_latest = self
                .latest_wall
                .map_or(0.0, |wall| now.instant.saturating_duration_since(wall).as_secs_f64());
            return Some(self.solve_at(latest + since_latest, now));
        }
        None
    }

    /// Solves the window ending at the latest plot now, whatever the schedule.
    pub fn solve_now(&mut self, now: Now) -> Report {
        let end = self.latest_s.unwrap_or(0.0);
        self.solve_at(end, now)
    }

    /// The solve over plots in `[end_s - window_s, end_s]`.
    fn solve_at(&mut self, end_s: f64, now: Now) -> Report {
        let started = Instant::now();
        self.last_report_wall = Some(now.instant);
        self.trim(end_s);
        let window_s = self.config.estimator.window_s;
        let start_s = end_s - window_s;
        let window: Vec<PlotInput> = self
            .plots
            .iter()
            .filter(|plot| plot.time_s >= start_s && plot.time_s <= end_s)
            .copied()
            .collect();
        let biases: Vec<f64> = self.filters.iter().map(|f| f.map_or(0.0, |f| f.bias_rad)).collect();
        let association = self.associator.associate(&window, &biases);
        let selection = select(
            &association,
            &window,
            self.radars.len(),
            self.config.estimator.vertex_spacing_s,
        );
        let mut summary = AssociationSummary {
            window_plots: window.len(),
            tracks: association.tracks,
            shared_tracks: association.shared.len(),
            unidentified: association.unidentified,
            single_radar: association.single_radar,
            over_capacity: selection.over_capacity,
        };

        let outcome = if selection.tracks.is_empty() {
            None
        } else {
            let input = SolveInput {
                radars: &self.radars,
                tracks: &selection.tracks,
                vertex_spacing_s: selection.vertex_spacing_s,
                solver: self.config.estimator.solver,
                initial_biases_rad: &biases,
                warm: self.last_solution.as_ref(),
            };
            match solve_dispatch(&input) {
                Ok(outcome) => Some(outcome),
                Err(error) => {
                    *self.counters.solve_errors.entry(format!("{error:?}")).or_default() += 1;
                    None
                }
            }
        };

        // Where the window's plots really start (later than the window's start just after start-up).
        let covered_s = window.iter().map(|plot| plot.time_s).fold(end_s, f64::min);
        let drift = self.config.estimator.bias_drift_deg_per_sqrt_h.to_radians();
        let drift_rad2_per_s = drift * drift / 3600.0;
        let mut radars = Vec::with_capacity(self.radars.len());
        let configured = self.config.radars.clone();
        for (index, radar) in configured.iter().enumerate() {
            let estimate = outcome.as_ref().and_then(|o| o.radars.get(index));
            let status = match estimate.map(|e| e.status) {
                Some(BiasStatus::Ok) => Status::Ok,
                Some(BiasStatus::Unobservable) => Status::Unobservable,
                Some(BiasStatus::NoData | BiasStatus::Reference) | None => Status::NoData,
            };
            let window_estimate = estimate.and_then(|e| e.azimuth_bias_rad().zip(e.azimuth_bias_sigma_rad()));
            let mut line = RadarReport {
                name: radar.name.clone(),
                sac: radar.sac,
                sic: radar.sic,
                azimuth_bias_deg: None,
                azimuth_bias_sigma_deg: None,
                plots: estimate.map_or(0, |e| e.plots),
                status,
                window_azimuth_bias_deg: None,
                window_azimuth_bias_sigma_deg: None,
                azimuth_residual_rms_deg: estimate
                    .filter(|e| e.plots > 0)
                    .map(|e| e.azimuth_residual_rms_rad.to_degrees()),
                range_residual_rms_m: estimate.filter(|e| e.plots > 0).map(|e| e.range_residual_rms_m),
                outliers: estimate.map_or(0, |e| e.outliers),
            };
            match (status, window_estimate) {
                (Status::Ok, Some((bias, sigma))) if sigma.is_finite() && sigma > 0.0 => {
                    let filter = self.combine(index, bias, sigma, covered_s, end_s, drift_rad2_per_s);
                    line.azimuth_bias_deg = Some(filter.bias_rad.to_degrees());
                    line.azimuth_bias_sigma_deg = Some(filter.variance_rad2.sqrt().to_degrees());
                    line.window_azimuth_bias_deg = Some(bias.to_degrees());
                    line.window_azimuth_bias_sigma_deg = Some(sigma.to_degrees());
                }
                (Status::Ok, _) => line.status = Status::Unobservable,
                _ => {}
            }
            radars.push(line);
        }

        let (aircraft, plots, termination, iterations, residual_variance) = match &outcome {
            Some(o) => (
                o.aircraft,
                o.plots,
                termination_name(o.termination),
                o.iterations,
                Some(o.residual_variance),
            ),
            None => (0, 0, "no_aircraft", 0, None),
        };
        if outcome.is_none() {
            summary.over_capacity = 0;
        }
        let converged = outcome.as_ref().is_some_and(|o| o.termination.was_successful());
        if let Some(outcome) = outcome {
            self.last_solution = Some(outcome.solution);
        }
        Report {
            time_utc: report::format_utc(now.utc),
            window: Window {
                start_tod_s: start_s.max(covered_s).rem_euclid(SECONDS_PER_DAY),
                end_tod_s: end_s.rem_euclid(SECONDS_PER_DAY),
            },
            radars,
            aircraft,
            plots,
            solver: self.config.estimator.solver.name().to_owned(),
            converged,
            solve_ms: started.elapsed().as_secs_f64() * 1e3,
            termination: termination.to_owned(),
            iterations,
            residual_variance,
            association: summary,
            counters: self.counters.clone(),
            feeds: Vec::new(),
        }
    }

    /// Combines radar `index`'s estimate from the window of plots `[first_s, end_s]` with the newest combined
    /// estimate made no later than `first_s`, and keeps the result for later windows.
    fn combine(&mut self, index: usize, bias: f64, sigma: f64, first_s: f64, end_s: f64, drift: f64) -> BiasFilter {
        let history = &mut self.history[index];
        // Entries older than the newest one before this window can serve no later window either.
        while history.len() >= 2 && history[1].time_s <= first_s {
            history.pop_front();
        }
        let prior = history.front().filter(|prior| prior.time_s <= first_s).copied();
        let filter = BiasFilter::combine(prior, bias, sigma, end_s, drift);
        // A solve of the same window again replaces its own entry.
        if history.back().is_some_and(|last| last.time_s >= end_s) {
            history.pop_back();
        }
        if history.len() >= MAX_FILTER_HISTORY {
            history.pop_front();
        }
        history.push_back(filter);
        self.filters[index] = Some(filter);
        filter
    }

    /// The state a checkpoint keeps.
    pub fn state(&self) -> StationState {
        StationState {
            plots: self.plots.iter().copied().collect(),
            radars: self.config.radars.iter().map(|radar| (radar.sac, radar.sic)).collect(),
            filters: self.filters.clone(),
            filter_history: self
                .history
                .iter()
                .map(|history| history.iter().copied().collect())
                .collect(),
            latest_s: self.latest_s,
            next_solve_s: self.next_solve_s,
            counters: self.counters.clone(),
        }
    }

    /// Restores a checkpoint's state onto this (fresh) station. Radars are matched by SAC/SIC, so a changed
    /// configuration keeps what still applies; plots of radars no longer configured are dropped. If the
    /// checkpoint's plots are older than a window (`age_s` of wall time since it was written), only the filters
    /// are kept, their variance grown by the drift over that time.
    pub fn restore(&mut self, state: StationState, age_s: f64) {
        let map: Vec<Option<u8>> = state
            .radars
            .iter()
            .map(|&(sac, sic)| self.config.radar_index(sac, sic).map(|i| i as u8))
            .collect();
        let drift = self.config.estimator.bias_drift_deg_per_sqrt_h.to_radians();
        for (old, filter) in state.filters.iter().enumerate() {
            if let (Some(Some(new)), Some(filter)) = (map.get(old), filter) {
                let mut filter = *filter;
                filter.variance_rad2 += drift * drift / 3600.0 * age_s.max(0.0);
                self.filters[usize::from(*new)] = Some(filter);
            }
        }
        for (old, history) in state.filter_history.into_iter().enumerate() {
            if let Some(Some(new)) = map.get(old) {
                let kept = history.len().saturating_sub(MAX_FILTER_HISTORY);
                self.history[usize::from(*new)] = history.into_iter().skip(kept).collect();
            }
        }
        self.counters = state.counters;
        if age_s > self.config.estimator.window_s || state.latest_s.is_none() {
            return;
        }
        for mut plot in state.plots {
            if let Some(Some(new)) = map.get(usize::from(plot.radar)) {
                plot.radar = *new;
                let key = PlotKey::of(&plot);
                if self.duplicates.insert(key) {
                    self.duplicate_order.push_back(key);
                }
                if self.duplicate_order.len() > DUPLICATE_MEMORY {
                    if let Some(old) = self.duplicate_order.pop_front() {
                        self.duplicates.remove(&old);
                    }
                }
                if self.plots.len() < self.config.estimator.max_plots {
                    self.plots.push_back(plot);
                }
            }
        }
        self.latest_s = state.latest_s;
        self.next_solve_s = state.next_solve_s;
    }
}

fn termination_name(termination: Termination) -> &'static str {
    match termination {
        Termination::Converged => "converged",
        Termination::IterationLimit => "iteration_limit",
        Termination::Diverged => "diverged",
        Termination::Stalled => "stalled",
        Termination::Unobservable => "unobservable",
    }
}

/// The aircraft chosen for one solve, with their plots.
#[derive(Debug)]
struct Selection {
    tracks: Vec<(TrackKey, Vec<Plot>)>,
    vertex_spacing_s: f64,
    over_capacity: usize,
}

/// Chooses up to [`MAX_AIRCRAFT`] shared tracks, greedily by what each adds: for radar `r` with `S_r` plots
/// chosen so far, a track with `n_r` of its plots adds `ln(1 + S_r + n_r) - ln(1 + S_r)`, so radars whose overlaps
/// are rare weigh more than a busy pair's thousandth aircraft. Tracks are thinned evenly to fit
/// [`MAX_SOLVE_PLOTS`], and the vertex spacing is widened if the vertices would not fit [`MAX_VERTICES`].
fn select(association: &Association, plots: &[PlotInput], radar_count: usize, vertex_spacing_s: f64) -> Selection {
    let mut chosen_per_radar = vec![0.0f64; radar_count];
    let mut remaining: Vec<&AssociatedTrack> = association.shared.iter().collect();
    let mut chosen: Vec<&AssociatedTrack> = Vec::new();
    while chosen.len() < MAX_AIRCRAFT && !remaining.is_empty() {
        let gain = |track: &AssociatedTrack| -> f64 {
            track
                .plots_per_radar
                .iter()
                .zip(&chosen_per_radar)
                .filter(|(n, _)| **n >= MIN_PLOTS_PER_RADAR)
                .map(|(&n, &s)| (1.0 + s + n as f64).ln() - (1.0 + s).ln())
                .sum()
        };
        let (best, _) = remaining.iter().enumerate().map(|(i, track)| (i, gain(track))).fold(
            (0, f64::NEG_INFINITY),
            |best, next| if next.1 > best.1 { next } else { best },
        );
        let track = remaining.swap_remove(best);
        for (s, &n) in chosen_per_radar.iter_mut().zip(&track.plots_per_radar) {
            *s += n as f64;
        }
        chosen.push(track);
    }
    let mut over_capacity: usize = remaining.iter().map(|track| track.plots.len()).sum();
    let total: usize = chosen.iter().map(|track| track.plots.len()).sum();
    // Every track keeps at least its share of the plot capacity; the step is the same for all so that no
    // aircraft is favoured.
    let step = total.div_ceil(MAX_SOLVE_PLOTS).max(1);
    let mut tracks = Vec::with_capacity(chosen.len());
    let mut duration = 0.0;
    for track in chosen {
        let kept: Vec<Plot> = track
            .plots
            .iter()
            .enumerate()
            .filter(|(k, _)| k % step == 0)
            .map(|(_, &i)| {
                let p = &plots[i];
                Plot {
                    radar: p.radar,
                    time_s: p.time_s,
                    range_m: p.range_m,
                    azimuth_rad: p.azimuth_rad,
                    altitude: p.altitude,
                }
            })
            .collect();
        over_capacity += track.plots.len() - kept.len();
        if kept.len() >= 2 * MIN_PLOTS_PER_SEGMENT {
            duration += kept[kept.len() - 1].time_s - kept[0].time_s;
            tracks.push((track.key, kept));
        }
    }
    let usable_vertices = MAX_VERTICES.saturating_sub(3 * tracks.len()).max(1) as f64;
    let vertex_spacing_s = vertex_spacing_s.max(duration / usable_vertices);
    Selection {
        tracks,
        vertex_spacing_s,
        over_capacity,
    }
}

struct SolveInput<'a> {
    radars: &'a [Radar],
    tracks: &'a [(TrackKey, Vec<Plot>)],
    vertex_spacing_s: f64,
    solver: SolverKind,
    initial_biases_rad: &'a [f64],
    warm: Option<&'a Solution>,
}

struct SolveOutcome {
    radars: Vec<azbias_core::solve::RadarEstimate>,
    termination: Termination,
    iterations: usize,
    residual_variance: f64,
    aircraft: usize,
    plots: usize,
    solution: Solution,
}

/// Runs the solve with the smallest radar capacity that fits (the dense bias blocks cost R^2 per vertex), on a
/// thread with a stack large enough for the core's fixed-size values.
fn solve_dispatch(input: &SolveInput<'_>) -> Result<SolveOutcome, ProblemError> {
    std::thread::scope(|scope| {
        let handle = std::thread::Builder::new()
            .stack_size(SOLVE_STACK_BYTES)
            .spawn_scoped(scope, || match input.radars.len() {
                0..=4 => solve::<4>(input),
                5..=8 => solve::<8>(input),
                _ => solve::<MAX_RADARS>(input),
            });
        match handle {
            Ok(handle) => handle.join().unwrap_or(Err(ProblemError::InvalidConfig)),
            // No thread: solve here (fine in optimised builds).
            Err(_) => match input.radars.len() {
                0..=4 => solve::<4>(input),
                5..=8 => solve::<8>(input),
                _ => solve::<MAX_RADARS>(input),
            },
        }
    })
}

fn solve<const R: usize>(input: &SolveInput<'_>) -> Result<SolveOutcome, ProblemError> {
    type Capacity<const R: usize> = Problem<R, MAX_AIRCRAFT, MAX_VERTICES, MAX_SOLVE_PLOTS>;
    let config = ProblemConfig {
        vertex_spacing_s: input.vertex_spacing_s,
        ..ProblemConfig::default()
    };
    let mut problem: Box<Capacity<R>> = Box::new(Problem::new(input.radars, config)?);
    let mut keys = Vec::new();
    for (key, plots) in input.tracks {
        match problem.add_track(plots) {
            Ok(_) => keys.push(*key),
            // A track that does not fit (or is degenerate) is left out; the others are still solved.
            Err(ProblemError::TrackTooShort | ProblemError::TooManyVertices | ProblemError::TooManyPlots) => {}
            Err(error) => return Err(error),
        }
    }
    let mut estimate = Box::new(warm_start(&problem, &keys, input));
    let report: SolveReport<R> = match input.solver {
        SolverKind::Lm => {
            let mut solver = Box::new(LevenbergMarquardt::<R, MAX_AIRCRAFT, MAX_VERTICES>::new());
            solver.solve(&problem, &mut estimate, &LmConfig::default())
        }
        SolverKind::HookeJeeves => {
            let mut solver = Box::new(HookeJeeves::<R, MAX_AIRCRAFT, MAX_VERTICES, MAX_SOLVE_PLOTS>::new());
            let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(HOOKE_JEEVES_SEED);
            solver.solve(&problem, &mut estimate, &HookeJeevesConfig::default(), &mut rng)
        }
    };
    let solution = solution_of(&problem, &estimate, &keys, &report);
    Ok(SolveOutcome {
        radars: report.radars.iter().copied().collect(),
        termination: report.termination,
        iterations: report.iterations,
        residual_variance: report.residual_variance,
        aircraft: problem.tracks().len(),
        plots: problem.plots().len(),
        solution,
    })
}

/// The last solution itself when it solved the same tracks with the same vertices (the same window again);
/// otherwise the estimate from the plots, with the current bias estimates (the window has slid, so the old
/// vertices stand at other times).
fn warm_start<const R: usize>(
    problem: &Problem<R, MAX_AIRCRAFT, MAX_VERTICES, MAX_SOLVE_PLOTS>,
    keys: &[TrackKey],
    input: &SolveInput<'_>,
) -> Estimate<R, MAX_AIRCRAFT, MAX_VERTICES> {
    let mut estimate = Estimate::from_plots(problem);
    if let Some(warm) = input.warm {
        let same = warm.tracks.len() == keys.len()
            && warm
                .tracks
                .iter()
                .zip(keys)
                .zip(problem.tracks())
                .all(|((old, key), track)| {
                    old.key == *key && old.vertex_times_s.as_slice() == &problem.vertex_times()[track.vertices()]
                });
        if same {
            for (old, track) in warm.tracks.iter().zip(problem.tracks()) {
                for (k, vertex) in track.vertices().zip(&old.vertices) {
                    estimate.vertices[k] = nalgebra::Vector3::from(*vertex);
                }
            }
            for (t, old) in warm.tracks.iter().enumerate() {
                estimate.altitude_offsets_m[t] = old.altitude_offset_m;
            }
            for (i, bias) in warm.biases_rad.iter().enumerate().take(R) {
                estimate.radar_errors[i].azimuth_bias_rad = bias.unwrap_or(0.0);
            }
            return estimate;
        }
    }
    for (i, bias) in input.initial_biases_rad.iter().enumerate().take(R) {
        estimate.radar_errors[i].azimuth_bias_rad = *bias;
    }
    estimate
}

fn solution_of<const R: usize>(
    problem: &Problem<R, MAX_AIRCRAFT, MAX_VERTICES, MAX_SOLVE_PLOTS>,
    estimate: &Estimate<R, MAX_AIRCRAFT, MAX_VERTICES>,
    keys: &[TrackKey],
    report: &SolveReport<R>,
) -> Solution {
    let geometries = problem.radars();
    let tracks = problem
        .tracks()
        .iter()
        .zip(keys)
        .enumerate()
        .map(|(t, (track, key))| SolvedTrack {
            key: *key,
            vertex_times_s: problem.vertex_times()[track.vertices()].to_vec(),
            vertices: track.vertices().map(|k| estimate.vertices[k].into()).collect(),
            altitude_offset_m: estimate.altitude_offsets_m[t],
            plots: problem.plots()[track.plots()]
                .iter()
                .map(|tracked| {
                    let plot = &tracked.plot;
                    let radar = &geometries[usize::from(plot.radar)];
                    let local = radar.local(&estimate.track_point(problem, tracked).position);
                    let elevation = local.z.atan2(local.x.hypot(local.y));
                    let errors = &estimate.radar_errors[usize::from(plot.radar)];
                    SolvedPlot {
                        radar: plot.radar,
                        time_s: plot.time_s,
                        measured: radar
                            .system_from_polar(plot.range_m, plot.azimuth_rad, elevation)
                            .into(),
                        corrected: radar
                            .system_from_polar(
                                errors.corrected_range_m(plot.range_m),
                                errors.corrected_azimuth_rad(plot.azimuth_rad),
                                elevation,
                            )
                            .into(),
                    }
                })
                .collect(),
        })
        .collect();
    Solution {
        tracks,
        biases_rad: report.radars.iter().map(|radar| radar.azimuth_bias_rad()).collect(),
        sites: geometries
            .iter()
            .map(|radar| radar.system_from_polar(0.0, 0.0, 0.0).into())
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use std::path::Path;
    use std::time::Duration;

    use azbias_core::asterix::{cat048, BlockWriter, PolarPosition};

    use super::*;

    fn config(extra: &str) -> Config {
        Config::parse(
            &format!(
                "[[radar]]\nname='a'\nsac=0\nsic=1\nlatitude_deg=56\nlongitude_deg=60\nheight_m=0\n\
                 [[radar]]\nname='b'\nsac=0\nsic=2\nlatitude_deg=57\nlongitude_deg=60\nheight_m=0\n{extra}"
            ),
            Path::new("t.toml"),
        )
        .unwrap()
    }

    /// A CAT048 block of plots (SIC, time of day, range NM, azimuth deg).
    fn payload(plots: &[(u8, f64, f64, f64)]) -> Vec<u8> {
        let mut buffer = vec![0u8; 60_000];
        let mut writer = BlockWriter::new(&mut buffer, cat048::CATEGORY).unwrap();
        for &(sic, tod, range_nm, azimuth_deg) in plots {
            writer
                .push(&cat048::Repr {
                    data_source: Some(DataSource { sac: 0, sic }),
                    time_of_day: Some(TimeOfDay::from_seconds(tod).unwrap()),
                    measured_position: Some(PolarPosition::from_range_azimuth(range_nm, azimuth_deg).unwrap()),
                    mode3a: Some(azbias_core::asterix::OctalCode::new(0o1234)),
                    ..Default::default()
                })
                .unwrap();
        }
        writer.finish().to_vec()
    }

    #[test]
    fn filter_combines_independent_windows_only() {
        let sigma = 1e-4;
        let mut station = Station::new(config("[estimator]\nwindow_s = 1800\nperiod_s = 60\n"));
        // Thirty windows a minute apart, all overlapping the first: each stands alone.
        for k in 0..30 {
            let t = 1800.0 + 60.0 * k as f64;
            let filter = station.combine(0, 0.005, sigma, 0.0 + 60.0 * k as f64, t, 0.0);
            assert_eq!(filter.variance_rad2, sigma * sigma);
        }
        // A window whose plots all follow the first solve combines with it: half the variance.
        let filter = station.combine(0, 0.0052, sigma, 1800.0, 3600.0, 0.0);
        assert!((filter.variance_rad2 / (sigma * sigma) - 0.5).abs() < 1e-12);
        assert!((filter.bias_rad - 0.0051).abs() < 1e-12);
        // The same window again gives the same, and replaces its entry.
        assert_eq!(station.combine(0, 0.0052, sigma, 1800.0, 3600.0, 0.0), filter);
        assert!(station.history[0].len() <= 32, "{}", station.history[0].len());
        // Drift makes the prior count less.
        let drifting = BiasFilter::combine(Some(filter), 0.0051, sigma, 3600.0 + 36_000.0, 1e-9);
        assert!(drifting.variance_rad2 > 0.9 * sigma * sigma);
        // A jump far beyond both sigmas restarts at the new estimate.
        let jumped = BiasFilter::combine(Some(filter), 0.02, sigma, 5400.0, 0.0);
        assert_eq!(jumped.bias_rad, 0.02);
    }

    #[test]
    fn midnight_unknown_radars_duplicates_and_garbage_are_handled() {
        let mut station = Station::new(config(""));
        let before = payload(&[(1, 86_399.0, 50.0, 10.0), (2, 86_399.5, 60.0, 20.0)]);
        let after = payload(&[(1, 1.0, 50.1, 10.1), (9, 1.5, 60.0, 20.0)]);
        assert_eq!(station.ingest(&before, Source(0)).plots, 2);
        let ingested = station.ingest(&after, Source(1));
        assert_eq!((ingested.plots, ingested.dropped), (1, 1));
        assert_eq!(station.latest_s, Some(86_401.0));
        assert_eq!(station.ingest(&before, Source(1)).dropped, 2);
        assert_eq!(station.counters().duplicates, 2);
        assert_eq!(station.counters().unknown_radar, 1);
        assert_eq!(station.unknown_sources().get(&(0, 9)), Some(&1));
        // Garbage and truncated blocks: counted, never a panic.
        let mut cut = before.clone();
        cut.truncate(before.len() - 3);
        let _ = station.ingest(&cut, Source(0));
        let _ = station.ingest(&[0xFF; 40], Source(0));
        let _ = station.ingest(&[], Source(0));
        let _ = station.ingest(&[48, 0, 5, 0x80, 0x00], Source(0));
        assert_eq!(
            station.counters().decode_error_total(),
            3,
            "{:?}",
            station.counters().decode_errors
        );
        assert_eq!(station.counters().plots_by_source.get(&0), Some(&2));
    }

    #[test]
    fn the_buffer_is_bounded() {
        let mut station = Station::new(config("[estimator]\nmax_plots = 1000\n"));
        for k in 0..15 {
            let plots: Vec<_> = (0..100)
                .map(|i| (1, 1000.0 + k as f64 * 10.0 + i as f64 * 0.05, 50.0, i as f64))
                .collect();
            let _ = station.ingest(&payload(&plots), Source(0));
        }
        assert_eq!(station.buffered_plots(), 1000);
        assert_eq!(station.counters().dropped_full, 500);
    }

    #[test]
    fn quiet_feeds_still_get_a_report_after_a_period_of_wall_time() {
        let mut station = Station::new(config("[estimator]\nwindow_s = 600\nperiod_s = 60\n"));
        let _ = station.ingest(&payload(&[(1, 1000.0, 50.0, 10.0), (2, 1001.0, 60.0, 20.0)]), Source(0));
        let start = Now::system();
        assert!(station.poll(start).is_none());
        let later = |s: u64| Now {
            instant: start.instant + Duration::from_secs(s),
            utc: start.utc,
        };
        assert!(station.poll(later(30)).is_none());
        let report = station.poll(later(61)).expect("a report after a quiet period");
        assert_eq!(report.radars[0].status, Status::NoData);
        assert_eq!(report.termination, "no_aircraft");
        // Plot time drives the schedule: a plot past the next boundary gives a report at once.
        let _ = station.ingest(&payload(&[(1, 1061.0, 50.0, 10.0)]), Source(0));
        let report = station.poll(later(62)).expect("a report on plot time");
        assert_eq!(report.window.end_tod_s, 1060.0);
    }
}
