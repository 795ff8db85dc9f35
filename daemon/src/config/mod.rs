//! The station's configuration: one TOML file, read with serde (`deny_unknown_fields` on every table, so a
//! misspelt key is an error with its file, line and column, not a silently ignored default), then checked as a
//! whole ([`Config::parse`] reports every semantic problem at once, each with the line of its table).
//!
//! The tables (see docs/example-config.toml for a commented file):
//! - `[[radar]]` (one or more): `name`, `sac`, `sic`, `latitude_deg`, `longitude_deg`, `height_m` (antenna, above
//!   the WGS-84 ellipsoid), optional `range_sigma_m`, `azimuth_sigma_deg`, and `terms` (the error terms to
//!   estimate for this radar, overriding `[estimator] terms`; `[]` for a reference radar held at zero error).
//! - `[[reference]]` (any number): a position reference, `kind = "adsb"` (CAT021 ADS-B reports), with `name`,
//!   `sac`, `sic`, optional `horizontal_sigma_m`, `vertical_sigma_m` (1-sigma of its positions, per horizontal
//!   axis and of the geometric height), and the screening floors `min_nic`, `min_nacp` (reports below either are
//!   dropped and counted). See [`ReferenceConfig`].
//! - `[[feed]]` (any number): `kind = "udp"` with `address` (bind address), optional `group` (multicast group to
//!   join) and `interface`; or `kind = "serial"` with `path`, optional `baud` and `framing` (`"hdlc"` or `"raw"`).
//!   Optional `name` for logs.
//! - `[estimator]`: `window_s`, `period_s`, `vertex_spacing_s`, `solver`, `max_plots`, `bias_drift_deg_per_sqrt_h`,
//!   `terms` (default all: `["azimuth_bias", "eccentricity", "range_bias", "range_gain", "time_bias"]`).
//! - `[association]`: `gate_m`, `max_gap_s`, `max_speed_mps`.
//! - `[report]`: `path` (`"-"` for stdout).
//! - `[checkpoint]`: `path`, `interval_s`.
//! - `[metrics]` (optional; absent: no endpoint): `address`, where `azbias run` serves OpenMetrics at `/metrics`.
//!
//! The file as written is [`file`], its checks [`check`], the messages [`diagnostic`]. The file types are private; what the rest of the daemon sees are the checked [`Config`] values, whose feeds are
//! already typed ([`FeedConfig::Udp`] with a parsed socket address, ...).

mod check;
mod diagnostic;
mod file;

use std::net::{IpAddr, SocketAddr};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use self::check::Checker;
use self::diagnostic::syntax_problem;
pub use self::diagnostic::{ConfigError, Problem};
use self::file::File;
pub use crate::associate::{AssociationConfig, DEFAULT_GATE_M, DEFAULT_MAX_GAP_S, DEFAULT_MAX_SPEED_MPS};

use azbias_core::radar::{Term, TermSet, DEFAULT_AZIMUTH_SIGMA_DEG, DEFAULT_RANGE_SIGMA_M};

/// Most radars one station estimates at once: the radar capacity of its problem.
pub const MAX_RADARS: usize = crate::station::MAX_RADARS;

/// Plots kept per solve when the file does not say (s).
pub const DEFAULT_WINDOW_S: f64 = 1800.0;
/// Time between solves when the file does not say (s of plot time).
pub const DEFAULT_PERIOD_S: f64 = 60.0;
/// Serial speed when the file does not say (baud).
pub const DEFAULT_BAUD: u32 = 115_200;
/// Cap on the plots the station holds when the file does not say: one hour of 8 radars seeing 60 aircraft is
/// about 400 000.
pub const DEFAULT_MAX_PLOTS: usize = 1_000_000;
/// Random-walk drift assumed for a radar's bias when the file does not say (deg per square-root hour).
pub const DEFAULT_BIAS_DRIFT_DEG_PER_SQRT_H: f64 = 0.01;
/// Time between checkpoints when the file does not say (s of wall time).
pub const DEFAULT_CHECKPOINT_INTERVAL_S: f64 = 300.0;

/// A checked configuration.
#[derive(Clone, Debug, PartialEq)]
pub struct Config {
    /// The file it was read from (for messages; empty when parsed from a string without one).
    pub path: PathBuf,
    pub radars: Vec<RadarConfig>,
    /// Position references (ADS-B), in file order: in the problem they follow the radars.
    pub references: Vec<ReferenceConfig>,
    pub feeds: Vec<FeedConfig>,
    pub estimator: EstimatorConfig,
    pub association: AssociationConfig,
    pub report: ReportConfig,
    pub checkpoint: Option<CheckpointConfig>,
    pub metrics: Option<MetricsConfig>,
}

/// `[metrics]`: the OpenMetrics endpoint of `azbias run` (docs/metrics.md).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MetricsConfig {
    /// Address to bind the HTTP endpoint to (`127.0.0.1:9975` keeps it on the host).
    pub address: SocketAddr,
}

/// One `[[radar]]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RadarConfig {
    pub name: String,
    pub sac: u8,
    pub sic: u8,
    pub latitude_deg: f64,
    pub longitude_deg: f64,
    /// Antenna height above the WGS-84 ellipsoid (m).
    pub height_m: f64,
    #[serde(default = "default_range_sigma_m")]
    pub range_sigma_m: f64,
    #[serde(default = "default_azimuth_sigma_deg")]
    pub azimuth_sigma_deg: f64,
    /// The error terms to estimate for this radar; `None`: those of `[estimator] terms`. `[]`: a reference radar.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub terms: Option<Vec<TermName>>,
}

impl RadarConfig {
    /// The radar as the core's estimator knows it, estimating its own `terms` or else `default_terms`.
    pub fn to_radar(&self, default_terms: &[TermName]) -> azbias_core::radar::Radar {
        azbias_core::radar::Radar {
            site: azbias_core::geo::Geodetic::from_degrees(self.latitude_deg, self.longitude_deg, self.height_m),
            range_sigma_m: self.range_sigma_m,
            azimuth_sigma_rad: self.azimuth_sigma_deg.to_radians(),
            terms: TermName::set(self.terms.as_deref().unwrap_or(default_terms)),
            kind: azbias_core::radar::SensorKind::Radar,
        }
    }
}

/// 1-sigma per horizontal axis of an ADS-B position when the file does not say (m): NACp 9 bounds the 95 %
/// horizontal error by 30 m, that is about 12 m per axis; GNSS receivers of the fleet do better than their bound.
pub const DEFAULT_REFERENCE_HORIZONTAL_SIGMA_M: f64 = 10.0;
/// 1-sigma of an ADS-B geometric height when the file does not say (m): GNSS heights are about 1.5 times worse
/// than horizontal positions, and I021/140 is quantised to 6.25 ft (1.9 m).
pub const DEFAULT_REFERENCE_VERTICAL_SIGMA_M: f64 = 15.0;
/// Lowest NIC (I021/090) of a report used when the file does not say: 7, a containment radius below 0.2 NM, the
/// floor 14 CFR 91.227 sets for ADS-B Out. Below it the position source itself doubts the fix.
pub const DEFAULT_MIN_NIC: u8 = 7;
/// Lowest NACp (I021/090) of a report used when the file does not say: 9, a 95 % accuracy bound of 30 m, the
/// accuracy [`DEFAULT_REFERENCE_HORIZONTAL_SIGMA_M`] assumes. Lower it only with a larger `horizontal_sigma_m`
/// (NACp 8: 93 m, about 40 m per axis).
pub const DEFAULT_MIN_NACP: u8 = 9;
/// Largest NIC and NACp (DO-260B): both are 4-bit categories 0 to 11.
pub const MAX_QUALITY_CATEGORY: u8 = 11;

/// What kind of position reference a `[[reference]]` is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ReferenceKind {
    /// ADS-B reports (CAT021) from a ground station or a network's ADS-B server: GNSS positions broadcast by the
    /// aircraft, matched to radar plots through the 24-bit address.
    Adsb,
}

/// One `[[reference]]`: a source of unbiased 3-D aircraft positions. With one, a single radar's terms become
/// observable and the time-stamp biases absolute (gauge `reference`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceConfig {
    pub name: String,
    pub kind: ReferenceKind,
    /// The data source of its reports (I021/010).
    pub sac: u8,
    pub sic: u8,
    /// 1-sigma per horizontal axis (east, north) of its positions (m).
    #[serde(default = "default_reference_horizontal_sigma_m")]
    pub horizontal_sigma_m: f64,
    /// 1-sigma of its geometric heights (I021/140, above the WGS-84 ellipsoid) (m).
    #[serde(default = "default_reference_vertical_sigma_m")]
    pub vertical_sigma_m: f64,
    /// Reports whose NIC is below this are dropped (and counted). From MOPS version 0 transponders the field is
    /// NUCp (NUCp 7: protection limit below 0.1 NM), taken against the same floor; they send no NACp, so the
    /// default `min_nacp` drops them anyway.
    #[serde(default = "default_min_nic")]
    pub min_nic: u8,
    /// Reports whose NACp is below this, or that carry none, are dropped (and counted); 0 takes reports without
    /// NACp too.
    #[serde(default = "default_min_nacp")]
    pub min_nacp: u8,
}

/// An error term as the configuration names it. `eccentricity` is the once-per-revolution azimuth error, two
/// unknowns (its sine and cosine parts).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TermName {
    AzimuthBias,
    Eccentricity,
    RangeBias,
    RangeGain,
    TimeBias,
}

impl TermName {
    /// The whole error model, the default.
    pub const ALL: [TermName; 5] = [
        TermName::AzimuthBias,
        TermName::Eccentricity,
        TermName::RangeBias,
        TermName::RangeGain,
        TermName::TimeBias,
    ];

    /// The core's terms for these names.
    pub fn set(names: &[TermName]) -> TermSet {
        let mut set = TermSet::NONE;
        for name in names {
            match name {
                TermName::AzimuthBias => set.insert(Term::AzimuthBias),
                TermName::Eccentricity => {
                    set.insert(Term::EccentricitySin);
                    set.insert(Term::EccentricityCos);
                }
                TermName::RangeBias => set.insert(Term::RangeBias),
                TermName::RangeGain => set.insert(Term::RangeGain),
                TermName::TimeBias => set.insert(Term::TimeBias),
            }
        }
        set
    }
}

/// One `[[feed]]`, checked and typed.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum FeedConfig {
    Udp(UdpFeed),
    Serial(SerialFeed),
}

/// `kind = "udp"`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UdpFeed {
    pub name: Option<String>,
    /// Address to bind.
    pub address: SocketAddr,
    /// Multicast group to join (checked to be a multicast address of the bind address's family).
    pub group: Option<IpAddr>,
    /// Interface to join the group on: an interface address or name, as written (only with `group`).
    pub interface: Option<String>,
}

/// `kind = "serial"`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SerialFeed {
    pub name: Option<String>,
    pub path: PathBuf,
    pub baud: u32,
    pub framing: SerialFraming,
}

/// How ASTERIX blocks are framed on a serial line.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SerialFraming {
    /// HDLC frames with CRC-16 FCS (core `framing::hdlc`).
    #[default]
    Hdlc,
    /// Data blocks back to back (core `framing::raw`).
    Raw,
}

/// Which core solver a station uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum SolverKind {
    /// Structured Levenberg–Marquardt.
    #[default]
    Lm,
    /// Hooke–Jeeves pattern search with Monte-Carlo perturbations (the source's method; slower).
    HookeJeeves,
}

impl SolverKind {
    /// The name reports carry (`"lm"`, `"hooke-jeeves"`).
    pub fn name(&self) -> &'static str {
        match self {
            SolverKind::Lm => "lm",
            SolverKind::HookeJeeves => "hooke-jeeves",
        }
    }
}

/// `[estimator]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EstimatorConfig {
    /// Plots kept per solve (s of plot time).
    pub window_s: f64,
    /// How often to solve (s of plot time; also of wall time when the feeds go quiet).
    pub period_s: f64,
    /// Spacing of track vertices (s); see `azbias_core::problem::DEFAULT_VERTEX_SPACING_S`.
    pub vertex_spacing_s: f64,
    pub solver: SolverKind,
    /// Most plots held at once; past it the oldest are dropped and counted.
    pub max_plots: usize,
    /// How fast a radar's bias may drift: the random walk of the filter that combines successive solves
    /// (deg per square-root hour).
    pub bias_drift_deg_per_sqrt_h: f64,
    /// The error terms estimated for every radar that does not name its own.
    pub terms: Vec<TermName>,
}

impl Default for EstimatorConfig {
    fn default() -> Self {
        EstimatorConfig {
            window_s: DEFAULT_WINDOW_S,
            period_s: DEFAULT_PERIOD_S,
            vertex_spacing_s: azbias_core::problem::DEFAULT_VERTEX_SPACING_S,
            solver: SolverKind::Lm,
            max_plots: DEFAULT_MAX_PLOTS,
            bias_drift_deg_per_sqrt_h: DEFAULT_BIAS_DRIFT_DEG_PER_SQRT_H,
            terms: TermName::ALL.to_vec(),
        }
    }
}

/// `[report]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ReportConfig {
    /// JSON lines are appended here; `"-"` is stdout.
    pub path: String,
}

impl Default for ReportConfig {
    fn default() -> Self {
        ReportConfig { path: "-".to_owned() }
    }
}

/// `[checkpoint]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CheckpointConfig {
    pub path: PathBuf,
    /// Time between checkpoints (s of wall time).
    #[serde(default = "default_checkpoint_interval_s")]
    pub interval_s: f64,
}

fn default_range_sigma_m() -> f64 {
    DEFAULT_RANGE_SIGMA_M
}

fn default_azimuth_sigma_deg() -> f64 {
    DEFAULT_AZIMUTH_SIGMA_DEG
}

fn default_reference_horizontal_sigma_m() -> f64 {
    DEFAULT_REFERENCE_HORIZONTAL_SIGMA_M
}

fn default_reference_vertical_sigma_m() -> f64 {
    DEFAULT_REFERENCE_VERTICAL_SIGMA_M
}

fn default_min_nic() -> u8 {
    DEFAULT_MIN_NIC
}

fn default_min_nacp() -> u8 {
    DEFAULT_MIN_NACP
}

fn default_checkpoint_interval_s() -> f64 {
    DEFAULT_CHECKPOINT_INTERVAL_S
}

impl Config {
    /// Reads and checks a configuration file.
    pub fn load(path: &Path) -> Result<Config, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|error| ConfigError::Read {
            path: path.to_owned(),
            error,
        })?;
        Config::parse(&text, path)
    }

    /// Parses and checks configuration text; `path` only names it in messages.
    pub fn parse(text: &str, path: &Path) -> Result<Config, ConfigError> {
        let invalid = |problems| ConfigError::Invalid {
            path: path.to_owned(),
            problems,
        };
        let file: File = toml::from_str(text).map_err(|error| invalid(vec![syntax_problem(text, &error)]))?;
        let mut checker = Checker {
            text,
            problems: Vec::new(),
        };
        let config = checker.check(file, path);
        if checker.problems.is_empty() {
            Ok(config)
        } else {
            checker
                .problems
                .sort_by_key(|problem| problem.line.unwrap_or(usize::MAX));
            Err(invalid(checker.problems))
        }
    }

    /// The radar with this SAC/SIC and its index in [`Config::radars`].
    pub fn radar_index(&self, sac: u8, sic: u8) -> Option<usize> {
        self.radars
            .iter()
            .position(|radar| radar.sac == sac && radar.sic == sic)
    }

    /// The reference with this SAC/SIC and its index in [`Config::references`].
    pub fn reference_index(&self, sac: u8, sic: u8) -> Option<usize> {
        self.references
            .iter()
            .position(|reference| reference.sac == sac && reference.sic == sic)
    }

    /// The index in the problem's sensor list (radars, then references) of the radar or reference with this
    /// SAC/SIC.
    pub fn sensor_index(&self, sac: u8, sic: u8) -> Option<usize> {
        self.radar_index(sac, sic)
            .or_else(|| self.reference_index(sac, sic).map(|index| self.radars.len() + index))
    }
}

#[cfg(test)]
mod tests;
