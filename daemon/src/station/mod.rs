//! The station: everything between received bytes and bias reports, without I/O (the shape of statime's and
//! ntpd-rs's cores). The run loop and `azbias estimate` feed it payloads and ask it for reports; it never reads a
//! socket, a file or a clock (time comes in as [`Now`]).
//!
//! - [`Station::ingest`] takes one payload (a UDP datagram, a deframed serial frame, a recording chunk: one or
//!   more ASTERIX data blocks), decodes it with the core codec, turns CAT048/CAT001 target reports of configured
//!   radars into plots, and CAT021 ADS-B reports of configured references into the references' plots
//!   (`ingest`), and buffers them. Plots from unknown SAC/SIC, duplicates (redundant feeds), plots without a
//!   time, and decode errors (by kind) are counted in [`Counters`]; nothing in a payload can make it panic.
//! - [`Station::poll`] says when a solve is due and does it. The schedule runs on the plots' own time of day
//!   (made continuous across midnight), so a recording replayed faster than real time gives the reports it gave
//!   live: a solve is due each `period_s` of plot time, over the `window_s` of plots before that instant. When the
//!   feeds go quiet, `poll` still solves once `period_s` of wall time has passed since the last report, over a
//!   window that moves on with the wall clock (so plots age out and radars end as `no_data`).
//! - [`Station::solve_now`] solves the current window at once (`azbias estimate`, shutdown).
//!
//! Each solve associates the plots new since the last one into the tracks carried over and takes the window's
//! tracks ([`crate::associate`]), takes every aircraft seen by two or more radars, or by one radar and a
//! reference, builds a core problem in storage grown to the window (kept from one solve to the next),
//! warm-starts it from the last solution, solves, and combines each radar's window estimate with the combined
//! estimate as of the window's first plot, a scalar
//! Kalman step with a random walk of `bias_drift_deg_per_sqrt_h` ([`BiasFilter::combine`]; only independent
//! estimates are combined, since successive windows share most of their plots).
//!
//! Memory is bounded whatever the input: the plot buffer holds at most `estimator.max_plots` (oldest dropped and
//! counted), the duplicate memory [`DUPLICATE_MEMORY`] keys, the list of unknown SAC/SIC pairs at most [`MAX_SOURCES`] entries.

mod config;
mod filter;
mod ingest;
mod solve;
mod state;
mod window;

use std::collections::{BTreeMap, HashSet, VecDeque};
use std::time::{Instant, SystemTime};

use azbias_core::asterix::item::SECONDS_PER_DAY;
use azbias_core::geo::{Geodetic, LocalFrame};
#[cfg(doc)]
use azbias_core::plot::Plot;
use azbias_core::radar::Radar;

use crate::associate::{Associator, PlotInput, Tracking};
use crate::decode::PayloadWalk;
use crate::report::{
    AssociationSummary, Counters, RadarReport, ReferenceReport, Report, ReportParts, SolveSummary, Window,
};

pub use self::config::{
    EstimatorConfig, RadarConfig, ReferenceConfig, ReferenceKind, SolverKind, StationConfig, TermName,
    DEFAULT_BIAS_DRIFT_DEG_PER_SQRT_H, DEFAULT_MAX_PLOTS, DEFAULT_MIN_NACP, DEFAULT_MIN_NIC, DEFAULT_PERIOD_S,
    DEFAULT_REFERENCE_HORIZONTAL_SIGMA_M, DEFAULT_REFERENCE_VERTICAL_SIGMA_M, DEFAULT_WINDOW_S, MAX_QUALITY_CATEGORY,
};
pub use self::filter::{BiasFilter, MAX_FILTER_HISTORY};
use self::ingest::PlotKey;
use self::solve::SolveInput;
pub use self::solve::{PlotResiduals, Solution, SolvedPlot, SolvedTrack};
pub use self::state::StationState;

/// Radar capacity of a station's problem: the most radars and references one station estimates at once.
pub const MAX_RADARS: usize = 16;
/// Recent plot keys remembered to recognise duplicates from redundant feeds (a few minutes of busy traffic).
pub const DUPLICATE_MEMORY: usize = 1 << 16;
/// Unknown SAC/SIC pairs listed by [`Station::unknown_sources`], and sources counted apart.
pub const MAX_SOURCES: usize = 256;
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

/// The station. See the module documentation.
#[derive(Debug)]
pub struct Station {
    config: StationConfig,
    /// The problem's sensors: the configured radars, then the references.
    radars: Vec<Radar>,
    /// Where reference reports are placed as range, azimuth and height ([`Plot::at_position`]): the first
    /// radar's site, the site of every reference of the problem.
    reference_frame: LocalFrame,
    associator: Associator,
    /// The tracks association has built, carried from one solve to the next.
    tracking: Tracking,
    plots: VecDeque<PlotInput>,
    /// The id of the buffer's first plot: plots are numbered in the order they were buffered.
    first_id: usize,
    /// Plots from this id on have not been looked at by association yet...
    unassociated_from: usize,
    /// ... and these were, but were later than that solve's end (ids ascending).
    deferred: Vec<usize>,
    /// A solve's window: its plots and their ids.
    window_buffers: (Vec<PlotInput>, Vec<usize>),
    duplicates: HashSet<PlotKey>,
    duplicate_order: VecDeque<PlotKey>,
    /// Latest plot time seen (continuous s), and the wall instant it was seen at.
    latest_s: Option<f64>,
    latest_wall: Option<Instant>,
    next_solve_s: Option<f64>,
    last_report_wall: Option<Instant>,
    /// The decode walk, with each radar's last CAT002 time of day (CAT001's truncated times resolve against it).
    walk: PayloadWalk,
    filters: Vec<Option<BiasFilter>>,
    /// Per radar, combined estimates of recent solves, oldest first: the priors of later windows.
    history: Vec<VecDeque<BiasFilter>>,
    counters: Counters,
    unknown_sources: BTreeMap<(u8, u8), u64>,
    last_solution: Option<Solution>,
    /// Whether [`Station::last_solution`] keeps its plots (see [`Station::keep_solved_plots`]).
    keep_solved_plots: bool,
    /// The solves' storage, kept between periods.
    workspace: solve::Workspace,
}

impl Station {
    /// A station for a checked configuration, with nothing buffered.
    pub fn new(config: StationConfig) -> Station {
        let mut radars: Vec<Radar> = config
            .radars
            .iter()
            .map(|radar| radar.to_radar(&config.estimator.terms))
            .collect();
        let filters = vec![None; radars.len()];
        let history = vec![VecDeque::new(); radars.len()];
        // A checked configuration has a radar; the origin would do as well (the estimator does not care where
        // the references' site is, only that it is theirs).
        let site = radars
            .first()
            .map_or(Geodetic::from_degrees(0.0, 0.0, 0.0), |radar| radar.site);
        radars.extend(config.references.iter().map(|reference| {
            Radar::position_reference(site, reference.horizontal_sigma_m, reference.vertical_sigma_m)
        }));
        let associator = Associator::new(&radars, config.association.clone());
        Station {
            config,
            radars,
            reference_frame: LocalFrame::at(site),
            tracking: associator.tracking(),
            associator,
            plots: VecDeque::new(),
            first_id: 0,
            unassociated_from: 0,
            deferred: Vec::new(),
            window_buffers: Default::default(),
            duplicates: HashSet::new(),
            duplicate_order: VecDeque::new(),
            latest_s: None,
            latest_wall: None,
            next_solve_s: None,
            last_report_wall: None,
            walk: PayloadWalk::default(),
            filters,
            history,
            counters: Counters::default(),
            unknown_sources: BTreeMap::new(),
            last_solution: None,
            keep_solved_plots: false,
            workspace: solve::Workspace::default(),
        }
    }

    pub fn config(&self) -> &StationConfig {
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
    pub fn filters(&self) -> &[Option<BiasFilter>] {
        &self.filters
    }

    /// Makes every later solution keep its plots with their residuals ([`SolvedTrack::plots`], for drawing it);
    /// otherwise they are left out, since a busy window's are tens of megabytes no report needs.
    pub fn keep_solved_plots(&mut self) {
        self.keep_solved_plots = true;
    }

    /// The last solve's tracks (and plots, after [`Station::keep_solved_plots`]), if there was one with aircraft.
    pub fn last_solution(&self) -> Option<&Solution> {
        self.last_solution.as_ref()
    }

    /// Counts an error found before the station saw the bytes (a recording's framing, a feed's deframer) under
    /// `kind` in `counters.decode_errors`.
    pub fn count_error(&mut self, kind: &str) {
        self.counters.decode_error(kind);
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

    /// Association takes the plots buffered since the last solve up to `end_s` (the later ones wait for the next
    /// solve), with the current bias estimates, and forgets what is no longer buffered.
    fn associate_new(&mut self, end_s: f64, biases: &[f64]) {
        let first_id = self.first_id;
        let next_id = first_id + self.plots.len();
        let looked_at: Vec<usize> = self
            .deferred
            .iter()
            .copied()
            .chain(self.unassociated_from.max(first_id)..next_id)
            .filter(|&id| id >= first_id)
            .collect();
        let (now, later): (Vec<usize>, Vec<usize>) = looked_at
            .into_iter()
            .partition(|&id| self.plots[id - first_id].time_s <= end_s);
        let plots = &self.plots;
        self.associator.extend(
            &mut self.tracking,
            now.iter().map(|&id| (id, &plots[id - first_id])),
            biases,
        );
        self.deferred = later;
        self.unassociated_from = next_id;
        self.tracking.forget(first_id, end_s, &self.config.association);
    }

    /// Solves the window ending at the latest plot now, whatever the schedule.
    pub fn solve_now(&mut self, now: Now) -> Report {
        let end = self.latest_s.unwrap_or(0.0);
        self.solve_at(end, now)
    }

    /// The solve over plots in `[end_s - window_s, end_s]`: association, track selection, the solve, each
    /// radar's filter; the report is assembled by [`crate::report`].
    fn solve_at(&mut self, end_s: f64, now: Now) -> Report {
        let started = Instant::now();
        self.last_report_wall = Some(now.instant);
        self.trim(end_s);
        let window_s = self.config.estimator.window_s;
        let start_s = end_s - window_s;
        let biases: Vec<f64> = self.filters.iter().map(|f| f.map_or(0.0, |f| f.bias_rad)).collect();
        self.associate_new(end_s, &biases);
        // The window's plots and their ids, in buffers kept from one solve to the next: a busy window's are
        // megabytes, and allocating them afresh each period left the heap's peak to chance.
        let (mut window, mut ids) = std::mem::take(&mut self.window_buffers);
        window.clear();
        ids.clear();
        for (id, plot) in (self.first_id..).zip(&self.plots) {
            if plot.time_s >= start_s && plot.time_s <= end_s {
                window.push(*plot);
                ids.push(id);
            }
        }
        let association = self.associator.window(&self.tracking, &window, &ids);
        let selection = window::select(
            &association,
            &window,
            self.config.radars.len(),
            self.config.estimator.vertex_spacing_s,
        );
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
                keep_plots: self.keep_solved_plots,
            };
            match solve::solve_dispatch(&input, &mut self.workspace) {
                Ok(outcome) => Some(outcome),
                Err(error) => {
                    *self.counters.solve_errors.entry(error.counter_name()).or_default() += 1;
                    // A bug met in a warm start would be met again from the same start: the next solve
                    // starts cold, from the plots and the filters' biases.
                    if error == solve::SolveError::Panicked {
                        self.last_solution = None;
                    }
                    None
                }
            }
        };
        let summary = AssociationSummary {
            window_plots: window.len(),
            tracks: association.tracks,
            shared_tracks: association.shared.len(),
            unidentified: association.unidentified,
            single_radar: association.single_radar,
            over_capacity: outcome.as_ref().map_or(0, |o| o.left_out_plots),
            reference_unmatched: association.reference_unmatched,
        };

        // Where the window's plots really start (later than the window's start just after start-up).
        let covered_s = window.iter().map(|plot| plot.time_s).fold(end_s, f64::min);
        self.window_buffers = (window, ids);
        let drift = self.config.estimator.bias_drift_deg_per_sqrt_h.to_radians();
        let drift_rad2_per_s = drift * drift / 3600.0;
        let configured = self.config.radars.clone();
        let radars = configured
            .iter()
            .enumerate()
            .map(|(index, radar)| {
                let estimate = outcome.as_ref().and_then(|o| o.radars.get(index));
                let configured = self.radars[index].terms;
                RadarReport::of_window(radar, configured, estimate, |bias, sigma| {
                    self.combine(index, bias, sigma, covered_s, end_s, drift_rad2_per_s)
                })
            })
            .collect();
        let references = self
            .config
            .references
            .iter()
            .enumerate()
            .map(|(index, reference)| {
                let estimate = outcome.as_ref().and_then(|o| o.radars.get(configured.len() + index));
                ReferenceReport::of_window(reference, estimate)
            })
            .collect();
        let solved = outcome.as_ref().map(|o| SolveSummary {
            aircraft: o.aircraft,
            plots: o.plots,
            termination: o.termination,
            iterations: o.iterations,
            residual_variance: o.residual_variance,
            time_bias_gauge: o.time_bias_gauge,
        });
        if let Some(outcome) = outcome {
            self.last_solution = Some(outcome.solution);
        }
        Report::assemble(ReportParts {
            now: now.utc,
            window: Window {
                start_tod_s: start_s.max(covered_s).rem_euclid(f64::from(SECONDS_PER_DAY)),
                end_tod_s: end_s.rem_euclid(f64::from(SECONDS_PER_DAY)),
            },
            radars,
            references,
            solver: self.config.estimator.solver.name(),
            solved,
            solve_ms: started.elapsed().as_secs_f64() * 1e3,
            association: summary,
            counters: self.counters.clone(),
        })
    }
}

#[cfg(test)]
mod tests;
