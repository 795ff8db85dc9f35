//! Bias reports: one JSON object per line, the same from `azbias run` and `azbias estimate`.
//!
//! The schema is documented (and stable) in docs/report-schema.md. The fields the issue fixes come first, in its
//! order: `time_utc`, `window` (`start_tod_s`, `end_tod_s`), `radars` (`name`, `sac`, `sic`, `azimuth_bias_deg`,
//! `azimuth_bias_sigma_deg`, `plots`, `status`), `aircraft`, `plots`, `solver`, `converged`, `solve_ms`. The others
//! are extras a reader may ignore. Every field is always present; values that do not exist are `null` (never
//! omitted), so a reader can tell "not estimated" from "missing".

use std::collections::BTreeMap;
use std::time::SystemTime;

use azbias_core::solve::{BiasStatus, RadarEstimate, Termination};
use serde::{Deserialize, Serialize};

use crate::config::RadarConfig;
use crate::station::BiasFilter;

/// One solve's report.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Report {
    /// When the report was made, RFC 3339 UTC with milliseconds (`2024-05-01T10:30:00.000Z`).
    pub time_utc: String,
    pub window: Window,
    /// Every configured radar, in configuration order.
    pub radars: Vec<RadarReport>,
    /// Aircraft (tracks) in the solve.
    pub aircraft: usize,
    /// Plots in the solve.
    pub plots: usize,
    /// `"lm"` or `"hooke-jeeves"`; `"none"` when there was nothing to solve.
    pub solver: String,
    /// Whether the solver converged (false also when nothing was solved).
    pub converged: bool,
    /// Wall time of association, problem assembly and solve (ms).
    pub solve_ms: f64,
    /// Extras: how the solver ended (`converged`, `iteration_limit`, `diverged`, `unobservable`, `no_aircraft`).
    pub termination: String,
    pub iterations: usize,
    /// Cost per degree of freedom; about 1 when the configured sigmas are right.
    pub residual_variance: Option<f64>,
    /// How the window's plots were used.
    pub association: AssociationSummary,
    /// Counts since the station started (or since its checkpoint was made).
    pub counters: Counters,
    /// Per live feed (`azbias run`), its counters since start: payloads, drops, serial reopens, FCS errors, ...
    /// Empty from `azbias estimate`.
    pub feeds: Vec<FeedReport>,
}

/// One feed's counters in a report.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FeedReport {
    pub name: String,
    #[serde(flatten)]
    pub stats: crate::feed::FeedStats,
}

/// The plot-time window of a solve, seconds of day (UTC). `end_tod_s < start_tod_s` when it spans midnight.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Window {
    pub start_tod_s: f64,
    pub end_tod_s: f64,
}

/// A solve's outcome as the report shows it.
#[derive(Clone, Copy, Debug)]
pub struct SolveSummary {
    pub aircraft: usize,
    pub plots: usize,
    pub termination: Termination,
    pub iterations: usize,
    pub residual_variance: f64,
}

/// What [`Report::assemble`] puts together.
#[derive(Debug)]
pub struct ReportParts<'a> {
    pub now: SystemTime,
    pub window: Window,
    pub radars: Vec<RadarReport>,
    pub solver: &'a str,
    /// `None` when nothing was solved (no aircraft, or the solve failed).
    pub solved: Option<SolveSummary>,
    pub solve_ms: f64,
    pub association: AssociationSummary,
    pub counters: Counters,
}

impl Report {
    /// One window's report (without the feeds' counters, which the run loop adds).
    pub fn assemble(parts: ReportParts<'_>) -> Report {
        let mut association = parts.association;
        if parts.solved.is_none() {
            association.over_capacity = 0;
        }
        Report {
            time_utc: format_utc(parts.now),
            window: parts.window,
            radars: parts.radars,
            aircraft: parts.solved.map_or(0, |s| s.aircraft),
            plots: parts.solved.map_or(0, |s| s.plots),
            solver: parts.solver.to_owned(),
            converged: parts.solved.is_some_and(|s| s.termination.was_successful()),
            solve_ms: parts.solve_ms,
            termination: parts
                .solved
                .map_or("no_aircraft", |s| termination_name(s.termination))
                .to_owned(),
            iterations: parts.solved.map_or(0, |s| s.iterations),
            residual_variance: parts.solved.map(|s| s.residual_variance),
            association,
            counters: parts.counters,
            feeds: Vec::new(),
        }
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

impl RadarReport {
    /// A radar's line for one window: its status and residuals from the solve's `estimate`, and, where the window
    /// estimated its bias, that estimate and the combined one `combine(bias_rad, sigma_rad)` returns.
    pub fn of_window(
        radar: &RadarConfig,
        estimate: Option<&RadarEstimate>,
        combine: impl FnOnce(f64, f64) -> BiasFilter,
    ) -> RadarReport {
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
                let filter = combine(bias, sigma);
                line.azimuth_bias_deg = Some(filter.bias_rad.to_degrees());
                line.azimuth_bias_sigma_deg = Some(filter.variance_rad2.sqrt().to_degrees());
                line.window_azimuth_bias_deg = Some(bias.to_degrees());
                line.window_azimuth_bias_sigma_deg = Some(sigma.to_degrees());
            }
            (Status::Ok, _) => line.status = Status::Unobservable,
            _ => {}
        }
        line
    }
}

/// One radar's line.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RadarReport {
    pub name: String,
    pub sac: u8,
    pub sic: u8,
    /// `measured - true` azimuth (deg), combined over successive windows; `null` unless `status` is `ok`.
    pub azimuth_bias_deg: Option<f64>,
    /// Its 1-sigma (deg); `null` unless `status` is `ok`.
    pub azimuth_bias_sigma_deg: Option<f64>,
    /// Plots of this radar in the solve.
    pub plots: usize,
    pub status: Status,
    /// Extras: this window's own estimate, before combining with earlier windows (`null` unless `ok`).
    pub window_azimuth_bias_deg: Option<f64>,
    pub window_azimuth_bias_sigma_deg: Option<f64>,
    /// RMS azimuth residual after bias correction (deg) and RMS range residual (m), over its inlier plots.
    pub azimuth_residual_rms_deg: Option<f64>,
    pub range_residual_rms_m: Option<f64>,
    /// Plots of this radar beyond the outlier threshold at the solution (reflections, false plots on a track):
    /// they do not pull the estimate.
    pub outliers: usize,
}

/// Whether a radar's bias could be estimated in this window.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    Ok,
    /// It has plots in the solve, but none that another radar's plots tie down.
    Unobservable,
    /// No plot of it is in the solve.
    NoData,
}

/// What happened to the plots of one window.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct AssociationSummary {
    /// Plots in the window.
    pub window_plots: usize,
    /// Tracks built, and those seen by at least two radars (the candidates for the solve).
    pub tracks: usize,
    pub shared_tracks: usize,
    /// Plots with neither Mode S address nor Mode 3/A code: left out.
    pub unidentified: usize,
    /// Plots in tracks only one radar saw, or too short to solve: left out.
    pub single_radar: usize,
    /// Plots of shared tracks left out because the problem was full (aircraft, plot or vertex capacity).
    pub over_capacity: usize,
}

/// What the station took in and dropped, since it started.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Counters {
    pub payloads: u64,
    pub blocks: u64,
    pub records: u64,
    /// Target reports that became plots in the buffer.
    pub plots: u64,
    /// Plots from a SAC/SIC not in the configuration.
    pub unknown_radar: u64,
    /// Plots already received (redundant feeds).
    pub duplicates: u64,
    /// Target reports without a time of day (CAT001 without I001/141 or a time reference).
    pub no_time: u64,
    /// Target reports with a range or azimuth that cannot be a plot (zero range, non-finite).
    pub invalid: u64,
    /// Plots dropped because the buffer was full (`estimator.max_plots`), oldest first.
    pub dropped_full: u64,
    /// Plots older than the window when they arrived.
    pub dropped_late: u64,
    /// CAT034/CAT002 service messages and CAT048/CAT001 records that are not target reports.
    pub service_messages: u64,
    /// Decode errors by kind (`truncated_block`, `unknown_category`, ...), each ending the rest of its block or
    /// payload.
    pub decode_errors: BTreeMap<String, u64>,
    /// Plots by source (feed index in the configuration, or recording number).
    pub plots_by_source: BTreeMap<u16, u64>,
    /// Solves that failed to run (problem could not be built), by reason.
    pub solve_errors: BTreeMap<String, u64>,
}

impl Counters {
    pub fn decode_error(&mut self, kind: &str) {
        *self.decode_errors.entry(kind.to_owned()).or_default() += 1;
    }

    /// Decode errors of every kind.
    pub fn decode_error_total(&self) -> u64 {
        self.decode_errors.values().sum()
    }
}

impl Report {
    /// The report as one JSON line, without the newline.
    pub fn to_json_line(&self) -> String {
        // A struct of plain fields with string keys always serialises.
        serde_json::to_string(self).unwrap_or_else(|error| format!("{{\"error\":\"{error}\"}}"))
    }
}

/// RFC 3339 UTC text of a wall-clock time, to the millisecond.
pub fn format_utc(time: SystemTime) -> String {
    humantime::format_rfc3339_millis(time).to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schema_field_names_and_nulls() {
        let report = Report {
            time_utc: format_utc(SystemTime::UNIX_EPOCH),
            window: Window {
                start_tod_s: 86_000.0,
                end_tod_s: 100.0,
            },
            radars: vec![RadarReport {
                name: "R1".into(),
                sac: 0,
                sic: 1,
                azimuth_bias_deg: None,
                azimuth_bias_sigma_deg: None,
                plots: 0,
                status: Status::NoData,
                window_azimuth_bias_deg: None,
                window_azimuth_bias_sigma_deg: None,
                azimuth_residual_rms_deg: None,
                range_residual_rms_m: None,
                outliers: 0,
            }],
            aircraft: 0,
            plots: 0,
            solver: "lm".into(),
            converged: false,
            solve_ms: 0.5,
            termination: "no_aircraft".into(),
            iterations: 0,
            residual_variance: None,
            association: AssociationSummary::default(),
            counters: Counters::default(),
            feeds: Vec::new(),
        };
        let value: serde_json::Value = serde_json::from_str(&report.to_json_line()).unwrap();
        assert_eq!(value["time_utc"], "1970-01-01T00:00:00.000Z");
        assert_eq!(value["window"]["start_tod_s"], 86_000.0);
        let radar = &value["radars"][0];
        for key in [
            "name",
            "sac",
            "sic",
            "azimuth_bias_deg",
            "azimuth_bias_sigma_deg",
            "plots",
            "status",
        ] {
            assert!(radar.get(key).is_some(), "{key}");
        }
        assert!(radar["azimuth_bias_deg"].is_null());
        assert_eq!(radar["status"], "no_data");
        for key in ["aircraft", "plots", "solver", "converged", "solve_ms"] {
            assert!(value.get(key).is_some(), "{key}");
        }
    }
}
