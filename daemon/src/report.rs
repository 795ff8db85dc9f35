//! Bias reports: one JSON object per line, the same from `azbias run` and `azbias estimate`.
//!
//! The schema is documented (and stable) in docs/report-schema.md. The fields the issue fixes come first, in its
//! order: `time_utc`, `window` (`start_tod_s`, `end_tod_s`), `radars` (`name`, `sac`, `sic`, `azimuth_bias_deg`,
//! `azimuth_bias_sigma_deg`, `plots`, `status`), `aircraft`, `plots`, `solver`, `converged`, `solve_ms`. The others
//! are extras a reader may ignore. Every field is always present; values that do not exist are `null` (never
//! omitted), so a reader can tell "not estimated" from "missing".

use std::collections::BTreeMap;
use std::time::SystemTime;

use azbias_core::radar::{Term, TermSet};
use azbias_core::solve::{BiasStatus, RadarEstimate, Termination, TimeBiasGauge};
use serde::{Deserialize, Serialize};

use crate::station::BiasFilter;
use crate::station::{RadarConfig, ReferenceConfig, ReferenceKind};

/// One solve's report.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Report {
    /// When the report was made, RFC 3339 UTC with milliseconds (`2024-05-01T10:30:00.000Z`).
    pub time_utc: String,
    pub window: Window,
    /// Every configured radar, in configuration order.
    pub radars: Vec<RadarReport>,
    /// Every configured position reference (`[[reference]]`), in configuration order; empty without one.
    #[serde(default)]
    pub references: Vec<ReferenceReport>,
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
    /// Which convention fixes the time-stamp biases: `mean_zero` (the estimated time biases sum to zero: only
    /// their differences are observable), `reference` (a position reference, or a radar holding its time bias at
    /// zero, sets the clock: the time biases are absolute),
    /// `not_estimated`; `null` without a solve.
    pub time_bias_gauge: Option<String>,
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
    pub time_bias_gauge: TimeBiasGauge,
}

/// What [`Report::assemble`] puts together.
#[derive(Debug)]
pub struct ReportParts<'a> {
    pub now: SystemTime,
    pub window: Window,
    pub radars: Vec<RadarReport>,
    pub references: Vec<ReferenceReport>,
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
        Report {
            time_utc: format_utc(parts.now),
            window: parts.window,
            radars: parts.radars,
            references: parts.references,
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
            time_bias_gauge: parts.solved.map(|s| gauge_name(s.time_bias_gauge).to_owned()),
            association: parts.association,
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

fn gauge_name(gauge: TimeBiasGauge) -> &'static str {
    match gauge {
        TimeBiasGauge::NotEstimated => "not_estimated",
        TimeBiasGauge::MeanZero => "mean_zero",
        TimeBiasGauge::Reference => "reference",
    }
}

/// A term's name in `unobservable_terms`.
pub fn term_name(term: Term) -> &'static str {
    match term {
        Term::AzimuthBias => "azimuth_bias",
        Term::EccentricitySin => "ecc_sin",
        Term::EccentricityCos => "ecc_cos",
        Term::RangeBias => "range_bias",
        Term::RangeGain => "range_gain",
        Term::TimeBias => "time_bias",
    }
}

/// How a term of the error model is read from a radar line, for what shows every term (metrics, pictures).
#[derive(Debug)]
pub struct ReportedTerm {
    /// The term's name (as in `unobservable_terms`).
    pub name: &'static str,
    /// In words.
    pub title: &'static str,
    /// The unit of its value and sigma: `deg`, `m`, `s`, or `""` (dimensionless).
    pub unit: &'static str,
    /// Its value and sigma; `None` when the line leaves them out or has `null`.
    pub value: fn(&RadarReport) -> Option<f64>,
    pub sigma: fn(&RadarReport) -> Option<f64>,
}

/// Every term of the error model as a radar line reports it (the azimuth bias combined over windows).
pub const REPORTED_TERMS: [ReportedTerm; 6] = [
    ReportedTerm {
        name: "azimuth_bias",
        title: "azimuth bias",
        unit: "deg",
        value: |r| r.azimuth_bias_deg,
        sigma: |r| r.azimuth_bias_sigma_deg,
    },
    ReportedTerm {
        name: "ecc_sin",
        title: "eccentricity, sine part",
        unit: "deg",
        value: |r| r.ecc_sin_deg.flatten(),
        sigma: |r| r.ecc_sin_sigma_deg.flatten(),
    },
    ReportedTerm {
        name: "ecc_cos",
        title: "eccentricity, cosine part",
        unit: "deg",
        value: |r| r.ecc_cos_deg.flatten(),
        sigma: |r| r.ecc_cos_sigma_deg.flatten(),
    },
    ReportedTerm {
        name: "range_bias",
        title: "range bias",
        unit: "m",
        value: |r| r.range_bias_m.flatten(),
        sigma: |r| r.range_bias_sigma_m.flatten(),
    },
    ReportedTerm {
        name: "range_gain",
        title: "range gain",
        unit: "",
        value: |r| r.range_gain.flatten(),
        sigma: |r| r.range_gain_sigma.flatten(),
    },
    ReportedTerm {
        name: "time_bias",
        title: "time bias",
        unit: "s",
        value: |r| r.time_bias_s.flatten(),
        sigma: |r| r.time_bias_sigma_s.flatten(),
    },
];

/// The window's own azimuth bias, before combining, read like [`REPORTED_TERMS`].
pub const WINDOW_AZIMUTH_BIAS: ReportedTerm = ReportedTerm {
    name: "window_azimuth_bias",
    title: "the window's own azimuth bias",
    unit: "deg",
    value: |r| r.window_azimuth_bias_deg,
    sigma: |r| r.window_azimuth_bias_sigma_deg,
};

/// A term's value and sigma in report units (angles in degrees): absent (`None`) when the radar does not
/// estimate it, `Some(None)` when it is estimated but this window does not determine it.
fn reported(estimate: &RadarEstimate, configured: TermSet, term: Term) -> (Option<Option<f64>>, Option<Option<f64>>) {
    if !configured.contains(term) {
        return (None, None);
    }
    let unit = |value: f64| if term.is_angle() { value.to_degrees() } else { value };
    (
        Some(estimate.term(term).map(unit)),
        Some(estimate.sigma(term).map(unit)),
    )
}

impl RadarReport {
    /// A radar's line for one window: its status and residuals from the solve's `estimate`, and, where the window
    /// estimated its bias, that estimate and the combined one `combine(bias_rad, sigma_rad)` returns.
    ///
    /// `configured` are the terms the radar estimates: the keys of the others are absent from its line. The terms
    /// other than the azimuth bias are the window's own estimates (not yet combined over windows).
    pub fn of_window(
        radar: &RadarConfig,
        configured: TermSet,
        estimate: Option<&RadarEstimate>,
        combine: impl FnOnce(f64, f64) -> BiasFilter,
    ) -> RadarReport {
        let status = match estimate.map(|e| e.status) {
            Some(BiasStatus::Ok) => Status::Ok,
            Some(BiasStatus::Unobservable) => Status::Unobservable,
            Some(BiasStatus::Reference) if estimate.is_some_and(|e| e.plots > 0) => Status::Reference,
            Some(BiasStatus::NoData | BiasStatus::Reference) | None => Status::NoData,
        };
        let solved = estimate.filter(|_| status == Status::Ok);
        let term = |term: Term| solved.map_or((None, None), |e| reported(e, configured, term));
        let (ecc_sin_deg, ecc_sin_sigma_deg) = term(Term::EccentricitySin);
        let (ecc_cos_deg, ecc_cos_sigma_deg) = term(Term::EccentricityCos);
        let (range_bias_m, range_bias_sigma_m) = term(Term::RangeBias);
        let (range_gain, range_gain_sigma) = term(Term::RangeGain);
        let (time_bias_s, time_bias_sigma_s) = term(Term::TimeBias);
        let unobservable_terms = estimate
            .map(|e| e.unobservable.iter().map(|t| term_name(t).to_owned()).collect())
            .unwrap_or_default();
        let window_estimate = estimate.and_then(|e| e.azimuth_bias_rad().zip(e.azimuth_bias_sigma_rad()));
        let mut line = RadarReport {
            name: radar.name.clone(),
            sac: radar.sac,
            sic: radar.sic,
            azimuth_bias_deg: None,
            azimuth_bias_sigma_deg: None,
            plots: estimate.map_or(0, |e| e.plots),
            status,
            ecc_sin_deg,
            ecc_sin_sigma_deg,
            ecc_cos_deg,
            ecc_cos_sigma_deg,
            range_bias_m,
            range_bias_sigma_m,
            range_gain,
            range_gain_sigma,
            time_bias_s,
            time_bias_sigma_s,
            unobservable_terms,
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
            // Another term is determined, the azimuth bias is not (or is not estimated).
            (Status::Ok, _) => {}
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
    /// The other terms of the error model, this window's estimates (see docs/report-schema.md): absent when the
    /// radar does not estimate the term, `null` when it does but the window does not determine it.
    #[serde(default, deserialize_with = "present", skip_serializing_if = "Option::is_none")]
    pub ecc_sin_deg: Option<Option<f64>>,
    #[serde(default, deserialize_with = "present", skip_serializing_if = "Option::is_none")]
    pub ecc_sin_sigma_deg: Option<Option<f64>>,
    #[serde(default, deserialize_with = "present", skip_serializing_if = "Option::is_none")]
    pub ecc_cos_deg: Option<Option<f64>>,
    #[serde(default, deserialize_with = "present", skip_serializing_if = "Option::is_none")]
    pub ecc_cos_sigma_deg: Option<Option<f64>>,
    #[serde(default, deserialize_with = "present", skip_serializing_if = "Option::is_none")]
    pub range_bias_m: Option<Option<f64>>,
    #[serde(default, deserialize_with = "present", skip_serializing_if = "Option::is_none")]
    pub range_bias_sigma_m: Option<Option<f64>>,
    #[serde(default, deserialize_with = "present", skip_serializing_if = "Option::is_none")]
    pub range_gain: Option<Option<f64>>,
    #[serde(default, deserialize_with = "present", skip_serializing_if = "Option::is_none")]
    pub range_gain_sigma: Option<Option<f64>>,
    #[serde(default, deserialize_with = "present", skip_serializing_if = "Option::is_none")]
    pub time_bias_s: Option<Option<f64>>,
    #[serde(default, deserialize_with = "present", skip_serializing_if = "Option::is_none")]
    pub time_bias_sigma_s: Option<Option<f64>>,
    /// Estimated terms this window's geometry cannot separate from the others: held at zero, `null` above.
    #[serde(default)]
    pub unobservable_terms: Vec<String>,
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

/// One position reference's line: how many of its reports the solve used and how many it found to be outliers.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReferenceReport {
    pub name: String,
    /// `"adsb"`.
    pub kind: ReferenceKind,
    pub sac: u8,
    pub sic: u8,
    /// Its reports in the solve (matched to a radar track, after thinning).
    pub reports: usize,
    /// Reports beyond the outlier threshold at the solution (a bad transponder's position jumps): they do not
    /// pull the tracks.
    pub outliers: usize,
}

impl ReferenceReport {
    /// A reference's line for one window, from its entry of the solve (`None` without a solve).
    pub fn of_window(reference: &ReferenceConfig, estimate: Option<&RadarEstimate>) -> ReferenceReport {
        ReferenceReport {
            name: reference.name.clone(),
            kind: reference.kind,
            sac: reference.sac,
            sic: reference.sic,
            reports: estimate.map_or(0, |estimate| estimate.plots),
            outliers: estimate.map_or(0, |estimate| estimate.outliers),
        }
    }
}

/// Whether a radar's bias could be estimated in this window.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    Ok,
    /// It has plots in the solve, but none that another radar's plots tie down.
    Unobservable,
    /// A reference radar (`terms = []`): its errors are held at zero, the others are tied to it.
    Reference,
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
    /// Plots of shared tracks the solve could not take (beyond the problem's 16-bit vertex or track index).
    pub over_capacity: usize,
    /// Reference reports whose address no radar track of the window has at their time: not used.
    #[serde(default)]
    pub reference_unmatched: usize,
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
    /// ADS-B reports of configured references that became plots in the buffer (counted in `plots` too).
    #[serde(default)]
    pub reference_reports: u64,
    /// ADS-B reports dropped for a NIC or NACp below their reference's `min_nic`/`min_nacp` (or none sent).
    #[serde(default)]
    pub reference_screened: u64,
    /// ADS-B reports dropped for want of a geometric height (I021/140).
    #[serde(default)]
    pub reference_no_height: u64,
    /// ADS-B reports dropped for want of a 24-bit address (I021/080): nothing to match them to.
    #[serde(default)]
    pub reference_no_address: u64,
    /// Decode errors by kind (`truncated_block`, `unknown_category`, ...), each ending the rest of its block or
    /// payload.
    pub decode_errors: BTreeMap<String, u64>,
    /// Data blocks of categories azbias does not decode (weather, surface movement, tracker output, ...), by
    /// category: skipped whole, not errors.
    #[serde(default)]
    pub skipped_blocks_by_category: BTreeMap<u8, u64>,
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

/// A key that is present, with a value or `null`: `Some(value)` (a missing key is `None` by `#[serde(default)]`).
fn present<'de, D: serde::Deserializer<'de>>(deserializer: D) -> Result<Option<Option<f64>>, D::Error> {
    Option::<f64>::deserialize(deserializer).map(Some)
}

/// RFC 3339 UTC text of a wall-clock time, to the millisecond.
pub fn format_utc(time: SystemTime) -> String {
    humantime::format_rfc3339_millis(time).to_string()
}

#[cfg(test)]
mod tests;
