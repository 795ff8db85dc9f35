//! The station: everything between received bytes and bias reports, without I/O (the shape of statime's and
//! ntpd-rs's cores). The run loop and `azbias estimate` feed it payloads and ask it for reports; it never reads a
//! socket, a file or a clock (time comes in as [`Now`]).
//!
//! - [`Station::ingest`] takes one payload (a UDP datagram, a deframed serial frame, a recording chunk: one or
//!   more ASTERIX data blocks), decodes it with the core codec, turns CAT048/CAT001 target reports of configured
//!   radars into plots, and CAT021 ADS-B reports of configured references into the references' plots
//!   ([`ingest`]), and buffers them. Plots from unknown SAC/SIC, duplicates (redundant feeds), plots without a
//!   time, and decode errors (by kind) are counted in [`Counters`]; nothing in a payload can make it panic.
//! - [`Station::poll`] says when a solve is due and does it. The schedule runs on the plots' own time of day
//!   (made continuous across midnight), so a recording replayed faster than real time gives the reports it gave
//!   live: a solve is due each `period_s` of plot time, over the `window_s` of plots before that instant. When the
//!   feeds go quiet, `poll` still solves once `period_s` of wall time has passed since the last report, over a
//!   window that moves on with the wall clock (so plots age out and radars end as `no_data`).
//! - [`Station::solve_now`] solves the current window at once (`azbias estimate`, shutdown).
//!
//! Each solve associates the window's plots ([`crate::associate`]), chooses up to [`MAX_AIRCRAFT`] aircraft seen
//! by two or more radars, or by one radar and a reference, (greedy on the information they add per radar, so that every radar's overlaps are
//! represented), builds a core problem (boxed: megabytes), warm-starts it from the last solution, solves, and
//! combines each radar's window estimate with the combined estimate as of the window's first plot, a scalar
//! Kalman step with a random walk of `bias_drift_deg_per_sqrt_h` ([`BiasFilter::combine`]; only independent
//! estimates are combined, since successive windows share most of their plots).
//!
//! Memory is bounded whatever the input: the plot buffer holds at most `estimator.max_plots` (oldest dropped and
//! counted), the duplicate memory [`DUPLICATE_MEMORY`] keys, the list of unknown SAC/SIC pairs at most [`MAX_SOURCES`] entries.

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

use crate::associate::{Associator, PlotInput};
use crate::config::Config;
use crate::decode::PayloadWalk;
use crate::report::{
    AssociationSummary, Counters, RadarReport, ReferenceReport, Report, ReportParts, SolveSummary, Window,
};

pub use self::filter::{BiasFilter, MAX_FILTER_HISTORY};
use self::ingest::PlotKey;
use self::solve::SolveInput;
pub use self::solve::{PlotResiduals, Solution, SolvedPlot, SolvedTrack};
pub use self::state::StationState;

/// Radar capacity of a station's problem.
pub const MAX_RADARS: usize = 16;
/// Aircraft (tracks) per solve: four times the 60 aircraft of a busy sector's peak, so that a busy window is
/// solved with every aircraft (the information of all plots, not the first 32's).
pub const MAX_AIRCRAFT: usize = 256;
/// Track vertices per solve, over all tracks: a busy sector's 60 aircraft at 20 s spacing for 1.5 hours. The LM
/// normal equations hold `(150 + 144 R)` bytes a vertex (22 MB at 8 radars), allocated per solve.
pub const MAX_VERTICES: usize = 16_384;
/// Plots per solve, over all tracks (56 bytes each); tracks with more are thinned evenly. A busy sector's hour (8
/// radars, 60 aircraft) has 70 000 to 150 000.
pub const MAX_SOLVE_PLOTS: usize = 131_072;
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
    config: Config,
    /// The problem's sensors: the configured radars, then the references.
    radars: Vec<Radar>,
    /// Where reference reports are placed as range, azimuth and height ([`Plot::at_position`]): the first
    /// radar's site, the site of every reference of the problem.
    reference_frame: LocalFrame,
    associator: Associator,
    plots: VecDeque<PlotInput>,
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
}

impl Station {
    /// A station for a checked configuration, with nothing buffered.
    pub fn new(config: Config) -> Station {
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
            associator,
            plots: VecDeque::new(),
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

    /// The solve over plots in `[end_s - window_s, end_s]`: association, track selection, the solve, each
    /// radar's filter; the report is assembled by [`crate::report`].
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
        let selection = window::select(
            &association,
            &window,
            self.config.radars.len(),
            self.config.estimator.vertex_spacing_s,
        );
        let summary = AssociationSummary {
            window_plots: window.len(),
            tracks: association.tracks,
            shared_tracks: association.shared.len(),
            unidentified: association.unidentified,
            single_radar: association.single_radar,
            over_capacity: selection.over_capacity,
            reference_unmatched: association.reference_unmatched,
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
            match solve::solve_dispatch(&input) {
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
mod tests {
    use std::path::Path;
    use std::time::Duration;

    use azbias_core::asterix::{cat021, cat048, BlockWriter, DataSource, PolarPosition, TimeOfDay};

    use crate::report::Status;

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
        // Weather and tracker blocks on the same LAN are counted by category, not as errors.
        let _ = station.ingest(&[8, 0, 5, 0xAA, 0xBB, 62, 0, 4, 0x00, 8, 0, 3], Source(0));
        assert_eq!(station.counters().decode_error_total(), 3);
        let skipped = &station.counters().skipped_blocks_by_category;
        assert_eq!((skipped.get(&8), skipped.get(&62)), (Some(&2), Some(&1)), "{skipped:?}");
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

    /// One CAT021 report of SAC/SIC 0/200 at `tod` s: address 0xABCDEF over 56.5 N 60.3 E at 9000 m, without
    /// quality indicators.
    fn adsb_payload(tod: f64) -> Vec<u8> {
        let mut buffer = vec![0u8; 512];
        let mut writer = BlockWriter::new(&mut buffer, cat021::CATEGORY).unwrap();
        writer
            .push(&cat021::Repr {
                data_source: Some(DataSource { sac: 0, sic: 200 }),
                time_of_applicability_position: Some(TimeOfDay::from_seconds(tod).unwrap()),
                high_resolution_position: Some(cat021::HighResolutionPosition::from_degrees(56.5, 60.3).unwrap()),
                geometric_height: Some(
                    cat021::GeometricHeight::from_feet(9000.0 / azbias_core::plot::METRES_PER_FOOT).unwrap(),
                ),
                target_address: Some(azbias_core::asterix::AircraftAddress(0xABCDEF)),
                ..Default::default()
            })
            .unwrap();
        writer.finish().to_vec()
    }

    #[test]
    fn reference_plots_survive_a_checkpoint_and_follow_their_sac_sic() {
        // Floors of 0 take a report without I021/090.
        let reference = "[[reference]]\nname='adsb'\nkind='adsb'\nsac=0\nsic=200\nmin_nic=0\nmin_nacp=0\n";
        let mut station = Station::new(config(reference));
        let _ = station.ingest(&payload(&[(1, 1000.0, 50.0, 10.0)]), Source(0));
        let ingested = station.ingest(&adsb_payload(1000.5), Source(0));
        assert_eq!((ingested.plots, ingested.dropped), (1, 0));
        assert_eq!(station.counters().reference_reports, 1);
        // The report is placed from the first radar's site: 56 N 60 E to 56.5 N 60.3 E is about 60 km.
        let report = station.plots.back().copied().unwrap();
        assert_eq!((report.radar, report.mode_s), (2, Some(0xABCDEF)));
        assert!((55_000.0..65_000.0).contains(&report.range_m), "{report:?}");
        let state = station.state();
        assert_eq!(state.radars, vec![(0, 1), (0, 2), (0, 200)]);

        let mut restored = Station::new(config(reference));
        restored.restore(state.clone(), 0.0);
        assert_eq!(restored.buffered_plots(), 2);
        assert_eq!(restored.plots.back(), Some(&report));
        // A configuration without the reference keeps the radar's plot only, and takes the station's CAT021 as
        // an unknown source.
        let mut radar_only = Station::new(config(""));
        radar_only.restore(state, 0.0);
        assert_eq!(radar_only.buffered_plots(), 1);
        let _ = radar_only.ingest(&adsb_payload(1001.5), Source(0));
        assert_eq!(radar_only.unknown_sources().get(&(0, 200)), Some(&1));
        assert_eq!(radar_only.buffered_plots(), 1);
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
