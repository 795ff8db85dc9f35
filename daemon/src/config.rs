//! The station's configuration: one TOML file, read with serde (`deny_unknown_fields` on every table, so a
//! misspelt key is an error with its file, line and column, not a silently ignored default), then checked as a
//! whole ([`Config::parse`] reports every semantic problem at once, each with the line of its table).
//!
//! The tables (see docs/example-config.toml for a commented file):
//! - `[[radar]]` (one or more): `name`, `sac`, `sic`, `latitude_deg`, `longitude_deg`, `height_m` (antenna, above
//!   the WGS-84 ellipsoid), optional `range_sigma_m`, `azimuth_sigma_deg`.
//! - `[[feed]]` (any number): `kind = "udp"` with `address` (bind address), optional `group` (multicast group to
//!   join) and `interface`; or `kind = "serial"` with `path`, optional `baud` and `framing` (`"hdlc"` or `"raw"`).
//!   Optional `name` for logs.
//! - `[estimator]`: `window_s`, `period_s`, `vertex_spacing_s`, `solver`, `max_plots`, `bias_drift_deg_per_sqrt_h`.
//! - `[association]`: `gate_m`, `max_gap_s`, `max_speed_mps`.
//! - `[report]`: `path` (`"-"` for stdout).
//! - `[checkpoint]`: `path`, `interval_s`.
//!
//! The file types are private; what the rest of the daemon sees are the checked [`Config`] values, whose feeds are
//! already typed ([`FeedConfig::Udp`] with a parsed socket address, ...).

use std::collections::HashMap;
use std::fmt;
use std::net::{IpAddr, SocketAddr};
use std::ops::Range;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use toml::Spanned;

use azbias_core::radar::{DEFAULT_AZIMUTH_SIGMA_DEG, DEFAULT_RANGE_SIGMA_M};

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
/// Association gate around a track's predicted position when the file does not say (m): the azimuth biases
/// (0.3 degrees is 1 km at 200 km), plot noise and the difference between radars' plot positions fit well within.
pub const DEFAULT_GATE_M: f64 = 3000.0;
/// Longest gap in a track before a plot starts a new one, when the file does not say (s).
pub const DEFAULT_MAX_GAP_S: f64 = 60.0;
/// Fastest aircraft the gate allows for when the file does not say (m/s).
pub const DEFAULT_MAX_SPEED_MPS: f64 = 400.0;
/// Time between checkpoints when the file does not say (s of wall time).
pub const DEFAULT_CHECKPOINT_INTERVAL_S: f64 = 300.0;

/// A checked configuration.
#[derive(Clone, Debug, PartialEq)]
pub struct Config {
    /// The file it was read from (for messages; empty when parsed from a string without one).
    pub path: PathBuf,
    pub radars: Vec<RadarConfig>,
    pub feeds: Vec<FeedConfig>,
    pub estimator: EstimatorConfig,
    pub association: AssociationConfig,
    pub report: ReportConfig,
    pub checkpoint: Option<CheckpointConfig>,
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
}

impl RadarConfig {
    /// The radar as the core's estimator knows it.
    pub fn to_radar(&self) -> azbias_core::radar::Radar {
        azbias_core::radar::Radar {
            site: azbias_core::geo::Geodetic::from_degrees(self.latitude_deg, self.longitude_deg, self.height_m),
            range_sigma_m: self.range_sigma_m,
            azimuth_sigma_rad: self.azimuth_sigma_deg.to_radians(),
        }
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
        }
    }
}

/// `[association]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AssociationConfig {
    /// Distance from a track's predicted position within which a plot may join it (m), before the allowance for
    /// speed uncertainty.
    pub gate_m: f64,
    /// A track that has had no plot for this long takes no more (s).
    pub max_gap_s: f64,
    /// Fastest aircraft: the gate grows by this much per second for a track whose velocity is not yet known.
    pub max_speed_mps: f64,
}

impl Default for AssociationConfig {
    fn default() -> Self {
        AssociationConfig {
            gate_m: DEFAULT_GATE_M,
            max_gap_s: DEFAULT_MAX_GAP_S,
            max_speed_mps: DEFAULT_MAX_SPEED_MPS,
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

fn default_checkpoint_interval_s() -> f64 {
    DEFAULT_CHECKPOINT_INTERVAL_S
}

/// The file as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    #[serde(default)]
    radar: Vec<Spanned<RadarConfig>>,
    #[serde(default)]
    feed: Vec<Spanned<FeedFile>>,
    estimator: Option<Spanned<EstimatorConfig>>,
    association: Option<Spanned<AssociationConfig>>,
    report: Option<Spanned<ReportConfig>>,
    checkpoint: Option<Spanned<CheckpointConfig>>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
enum FeedKind {
    Udp,
    Serial,
}

/// One `[[feed]]` as written: every key of either kind, checked against `kind` afterwards (an internally tagged
/// enum would lose the unknown key's position).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FeedFile {
    kind: FeedKind,
    name: Option<String>,
    address: Option<String>,
    group: Option<String>,
    interface: Option<String>,
    path: Option<PathBuf>,
    baud: Option<u32>,
    framing: Option<SerialFraming>,
}

/// One thing wrong with a configuration file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Problem {
    /// 1-based line and column in the file, where known.
    pub line: Option<usize>,
    pub column: Option<usize>,
    /// The key at fault, where there is one (`sac`, `window_s`, an unknown key).
    pub key: Option<String>,
    pub message: String,
}

/// Why a configuration could not be used.
#[derive(Debug)]
pub enum ConfigError {
    Read {
        path: PathBuf,
        error: std::io::Error,
    },
    /// The file was read; these are its problems (at least one), in file order where lines are known.
    Invalid {
        path: PathBuf,
        problems: Vec<Problem>,
    },
}

impl ConfigError {
    /// The problems found (empty for a read error).
    pub fn problems(&self) -> &[Problem] {
        match self {
            ConfigError::Read { .. } => &[],
            ConfigError::Invalid { problems, .. } => problems,
        }
    }
}

impl fmt::Display for ConfigError {
    /// One line per problem: `FILE:LINE:COLUMN: key `KEY`: MESSAGE`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ConfigError::Read { path, error } => write!(f, "{}: {error}", path.display()),
            ConfigError::Invalid { path, problems } => {
                for (i, problem) in problems.iter().enumerate() {
                    if i > 0 {
                        writeln!(f)?;
                    }
                    write!(f, "{}", path.display())?;
                    if let Some(line) = problem.line {
                        write!(f, ":{line}")?;
                        if let Some(column) = problem.column {
                            write!(f, ":{column}")?;
                        }
                    }
                    f.write_str(": ")?;
                    if let Some(key) = &problem.key {
                        write!(f, "key `{key}`: ")?;
                    }
                    f.write_str(&problem.message)?;
                }
                Ok(())
            }
        }
    }
}

impl std::error::Error for ConfigError {}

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
}

/// 1-based line and column of a byte offset.
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before
        .rfind('\n')
        .map_or(before.len(), |newline| before.len() - newline - 1)
        + 1;
    (line, column)
}

/// A parse error (syntax, wrong type, unknown or missing key) as a problem at its position.
fn syntax_problem(text: &str, error: &toml::de::Error) -> Problem {
    let (line, column) = match error.span() {
        Some(span) => {
            let (line, column) = line_column(text, span.start);
            (Some(line), Some(column))
        }
        None => (None, None),
    };
    let message = error.message().trim().to_owned();
    // serde's messages name the key in backticks: "unknown field `x`, expected ...", "missing field `x`".
    let key = ["unknown field `", "missing field `", "duplicate field `"]
        .iter()
        .find_map(|prefix| {
            let rest = message.strip_prefix(prefix)?;
            Some(rest[..rest.find('`')?].to_owned())
        });
    let key = key.or_else(|| {
        // For a wrong value, the key is the text the span starts on the line of (`sac = "x"` -> `sac`).
        let span = error.span()?;
        let line_start = text[..span.start.min(text.len())].rfind('\n').map_or(0, |i| i + 1);
        let line = &text[line_start..];
        let (key, _) = line.split_once('=')?;
        let key = key.trim();
        (!key.is_empty() && !key.starts_with('[') && !key.contains(char::is_whitespace)).then(|| key.to_owned())
    });
    Problem {
        line,
        column,
        key,
        message,
    }
}

struct Checker<'a> {
    text: &'a str,
    problems: Vec<Problem>,
}

impl Checker<'_> {
    fn at(&mut self, span: &Range<usize>, key: Option<&str>, message: String) {
        let (line, column) = line_column(self.text, span.start);
        self.problems.push(Problem {
            line: Some(line),
            column: Some(column),
            key: key.map(str::to_owned),
            message,
        });
    }

    fn check(&mut self, file: File, path: &Path) -> Config {
        let mut radars = Vec::new();
        if file.radar.is_empty() {
            self.problems.push(Problem {
                line: None,
                column: None,
                key: Some("radar".to_owned()),
                message: "no [[radar]]: at least two radars that see the same aircraft are needed".to_owned(),
            });
        }
        if file.radar.len() > MAX_RADARS {
            let span = file.radar[MAX_RADARS].span();
            self.at(
                &span,
                None,
                format!("{} radars; a station estimates at most {MAX_RADARS}", file.radar.len()),
            );
        }
        let mut names: HashMap<String, usize> = HashMap::new();
        let mut sources: HashMap<(u8, u8), usize> = HashMap::new();
        for (index, spanned) in file.radar.into_iter().enumerate() {
            let span = spanned.span();
            let radar = spanned.into_inner();
            let (line, _) = line_column(self.text, span.start);
            let which = format!("[[radar]] {index} (`{}`)", radar.name);
            if radar.name.trim().is_empty() {
                self.at(&span, Some("name"), format!("[[radar]] {index}: name is empty"));
            } else if let Some(first) = names.insert(radar.name.clone(), line) {
                self.at(
                    &span,
                    Some("name"),
                    format!("{which}: name already used by the radar at line {first}"),
                );
            }
            if let Some(first) = sources.insert((radar.sac, radar.sic), line) {
                self.at(
                    &span,
                    Some("sic"),
                    format!(
                        "{which}: SAC/SIC {}/{} already used by the radar at line {first}",
                        radar.sac, radar.sic
                    ),
                );
            }
            if !(-90.0..=90.0).contains(&radar.latitude_deg) {
                self.at(
                    &span,
                    Some("latitude_deg"),
                    format!("{which}: {} is outside [-90, 90]", radar.latitude_deg),
                );
            }
            if !(-180.0..=360.0).contains(&radar.longitude_deg) {
                self.at(
                    &span,
                    Some("longitude_deg"),
                    format!("{which}: {} is outside [-180, 360]", radar.longitude_deg),
                );
            }
            if !(-500.0..=10_000.0).contains(&radar.height_m) {
                self.at(
                    &span,
                    Some("height_m"),
                    format!(
                        "{which}: {} m is not an antenna height above the ellipsoid (-500 to 10 000 m)",
                        radar.height_m
                    ),
                );
            }
            if !(radar.range_sigma_m > 0.0 && radar.range_sigma_m < 10_000.0) {
                self.at(
                    &span,
                    Some("range_sigma_m"),
                    format!("{which}: {} must be positive (m)", radar.range_sigma_m),
                );
            }
            if !(radar.azimuth_sigma_deg > 0.0 && radar.azimuth_sigma_deg < 10.0) {
                self.at(
                    &span,
                    Some("azimuth_sigma_deg"),
                    format!(
                        "{which}: {} must be positive and below 10 degrees",
                        radar.azimuth_sigma_deg
                    ),
                );
            }
            radars.push(radar);
        }

        let mut feeds = Vec::new();
        for (index, spanned) in file.feed.into_iter().enumerate() {
            let span = spanned.span();
            if let Some(feed) = self.check_feed(index, &span, spanned.into_inner()) {
                feeds.push(feed);
            }
        }

        let estimator = match file.estimator {
            Some(spanned) => {
                let span = spanned.span();
                let estimator = spanned.into_inner();
                self.check_estimator(&span, &estimator);
                estimator
            }
            None => EstimatorConfig::default(),
        };
        let association = match file.association {
            Some(spanned) => {
                let span = spanned.span();
                let association = spanned.into_inner();
                let positive = [
                    ("gate_m", association.gate_m),
                    ("max_gap_s", association.max_gap_s),
                    ("max_speed_mps", association.max_speed_mps),
                ];
                for (key, value) in positive {
                    if !(value > 0.0 && value.is_finite()) {
                        self.at(&span, Some(key), format!("[association]: {value} must be positive"));
                    }
                }
                association
            }
            None => AssociationConfig::default(),
        };
        let report = match file.report {
            Some(spanned) => {
                let span = spanned.span();
                let report = spanned.into_inner();
                if report.path.trim().is_empty() {
                    self.at(
                        &span,
                        Some("path"),
                        "[report]: path is empty (use \"-\" for stdout)".to_owned(),
                    );
                }
                report
            }
            None => ReportConfig::default(),
        };
        let checkpoint = file.checkpoint.map(|spanned| {
            let span = spanned.span();
            let checkpoint = spanned.into_inner();
            if checkpoint.path.as_os_str().is_empty() {
                self.at(&span, Some("path"), "[checkpoint]: path is empty".to_owned());
            }
            if !(checkpoint.interval_s > 0.0 && checkpoint.interval_s.is_finite()) {
                self.at(
                    &span,
                    Some("interval_s"),
                    format!("[checkpoint]: {} must be positive", checkpoint.interval_s),
                );
            }
            checkpoint
        });
        Config {
            path: path.to_owned(),
            radars,
            feeds,
            estimator,
            association,
            report,
            checkpoint,
        }
    }

    fn check_estimator(&mut self, span: &Range<usize>, estimator: &EstimatorConfig) {
        let positive = |value: f64| value > 0.0 && value.is_finite();
        if !positive(estimator.window_s) {
            self.at(
                span,
                Some("window_s"),
                format!("[estimator]: {} must be positive", estimator.window_s),
            );
        }
        if !positive(estimator.period_s) {
            self.at(
                span,
                Some("period_s"),
                format!("[estimator]: {} must be positive", estimator.period_s),
            );
        }
        if positive(estimator.window_s) && positive(estimator.period_s) && estimator.window_s < estimator.period_s {
            self.at(
                span,
                Some("window_s"),
                format!(
                    "[estimator]: window_s ({}) is shorter than period_s ({}): plots between windows would never be used",
                    estimator.window_s, estimator.period_s
                ),
            );
        }
        if !positive(estimator.vertex_spacing_s) {
            self.at(
                span,
                Some("vertex_spacing_s"),
                format!("[estimator]: {} must be positive", estimator.vertex_spacing_s),
            );
        } else if positive(estimator.window_s) && estimator.vertex_spacing_s > estimator.window_s / 2.0 {
            self.at(
                span,
                Some("vertex_spacing_s"),
                format!(
                    "[estimator]: {} s leaves fewer than two track segments in a window of {} s",
                    estimator.vertex_spacing_s, estimator.window_s
                ),
            );
        }
        if estimator.max_plots < 1000 {
            self.at(
                span,
                Some("max_plots"),
                format!("[estimator]: {} is too few (at least 1000)", estimator.max_plots),
            );
        }
        if !(estimator.bias_drift_deg_per_sqrt_h >= 0.0 && estimator.bias_drift_deg_per_sqrt_h.is_finite()) {
            self.at(
                span,
                Some("bias_drift_deg_per_sqrt_h"),
                format!(
                    "[estimator]: {} must be zero or positive",
                    estimator.bias_drift_deg_per_sqrt_h
                ),
            );
        }
    }

    fn check_feed(&mut self, index: usize, span: &Range<usize>, feed: FeedFile) -> Option<FeedConfig> {
        let which = format!("[[feed]] {index}");
        let misplaced = |present: bool, key: &'static str| present.then_some(key);
        match feed.kind {
            FeedKind::Udp => {
                for key in [
                    misplaced(feed.path.is_some(), "path"),
                    misplaced(feed.baud.is_some(), "baud"),
                    misplaced(feed.framing.is_some(), "framing"),
                ]
                .into_iter()
                .flatten()
                {
                    self.at(
                        span,
                        Some(key),
                        format!("{which}: `{key}` is for serial feeds, this one is udp"),
                    );
                }
                let address = match feed.address.as_deref().map(str::parse::<SocketAddr>) {
                    Some(Ok(address)) => Some(address),
                    Some(Err(_)) => {
                        self.at(
                            span,
                            Some("address"),
                            format!(
                                "{which}: {:?} is not an IP address and port",
                                feed.address.unwrap_or_default()
                            ),
                        );
                        None
                    }
                    None => {
                        self.at(
                            span,
                            Some("address"),
                            format!("{which}: udp feed needs an address to bind"),
                        );
                        None
                    }
                };
                let group = match feed.group.as_deref().map(str::parse::<IpAddr>) {
                    Some(Ok(group)) if group.is_multicast() => {
                        if address.is_some_and(|address| address.is_ipv4() != group.is_ipv4()) {
                            self.at(
                                span,
                                Some("group"),
                                format!("{which}: group and address are of different IP versions"),
                            );
                        }
                        Some(group)
                    }
                    Some(_) => {
                        let written = feed.group.clone().unwrap_or_default();
                        self.at(
                            span,
                            Some("group"),
                            format!("{which}: {written:?} is not a multicast group address"),
                        );
                        None
                    }
                    None => None,
                };
                if feed.interface.is_some() && feed.group.is_none() {
                    self.at(
                        span,
                        Some("interface"),
                        format!("{which}: `interface` only applies with `group`"),
                    );
                }
                Some(FeedConfig::Udp(UdpFeed {
                    name: feed.name,
                    address: address?,
                    group,
                    interface: feed.interface,
                }))
            }
            FeedKind::Serial => {
                for key in [
                    misplaced(feed.address.is_some(), "address"),
                    misplaced(feed.group.is_some(), "group"),
                    misplaced(feed.interface.is_some(), "interface"),
                ]
                .into_iter()
                .flatten()
                {
                    self.at(
                        span,
                        Some(key),
                        format!("{which}: `{key}` is for udp feeds, this one is serial"),
                    );
                }
                let baud = feed.baud.unwrap_or(DEFAULT_BAUD);
                if baud == 0 {
                    self.at(span, Some("baud"), format!("{which}: baud must be positive"));
                }
                match feed.path {
                    Some(path) if !path.as_os_str().is_empty() => Some(FeedConfig::Serial(SerialFeed {
                        name: feed.name,
                        path,
                        baud,
                        framing: feed.framing.unwrap_or_default(),
                    })),
                    _ => {
                        self.at(
                            span,
                            Some("path"),
                            format!("{which}: serial feed needs the device path"),
                        );
                        None
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = r#"
[[radar]]
name = "R1"
sac = 0
sic = 1
latitude_deg = 56.7431
longitude_deg = 60.8027
height_m = 300.0
range_sigma_m = 50.0
azimuth_sigma_deg = 0.08

[[radar]]
name = "R2"
sac = 0
sic = 2
latitude_deg = 57.25
longitude_deg = 60.25
height_m = 300.0

[[feed]]
kind = "udp"
address = "127.0.0.1:18600"

[[feed]]
kind = "udp"
address = "0.0.0.0:8600"
group = "239.1.1.1"
interface = "10.0.0.5"

[[feed]]
kind = "serial"
path = "/dev/ttyUSB0"
baud = 115200
framing = "hdlc"

[estimator]
window_s = 1800
period_s = 60

[report]
path = "biases.jsonl"
"#;

    fn parse(text: &str) -> Result<Config, ConfigError> {
        Config::parse(text, Path::new("station.toml"))
    }

    #[test]
    fn issue_keys_are_accepted() {
        let config = parse(GOOD).unwrap();
        assert_eq!(config.radars.len(), 2);
        assert_eq!(config.radars[1].range_sigma_m, DEFAULT_RANGE_SIGMA_M);
        assert_eq!(config.feeds.len(), 3);
        assert_eq!(
            config.feeds[1],
            FeedConfig::Udp(UdpFeed {
                name: None,
                address: "0.0.0.0:8600".parse().unwrap(),
                group: Some("239.1.1.1".parse().unwrap()),
                interface: Some("10.0.0.5".to_owned()),
            })
        );
        assert!(
            matches!(&config.feeds[2], FeedConfig::Serial(s) if s.framing == SerialFraming::Hdlc && s.baud == 115_200)
        );
        assert_eq!(config.estimator.window_s, 1800.0);
        assert_eq!(config.report.path, "biases.jsonl");
        assert_eq!(config.radar_index(0, 2), Some(1));
    }

    #[test]
    fn unknown_key_names_line_and_key() {
        let text = GOOD.replace(
            "height_m = 300.0\nrange_sigma_m",
            "height_m = 300.0\nheigth_m = 1\nrange_sigma_m",
        );
        let error = parse(&text).unwrap_err();
        let problem = &error.problems()[0];
        assert_eq!(problem.key.as_deref(), Some("heigth_m"));
        assert_eq!(problem.line, Some(9));
        let message = error.to_string();
        assert!(message.starts_with("station.toml:9:"), "{message}");
        assert!(message.contains("heigth_m"), "{message}");

        let text = GOOD.replace("period_s = 60", "period_s = 60\nsolver_x = 1");
        let error = parse(&text).unwrap_err();
        assert_eq!(error.problems()[0].key.as_deref(), Some("solver_x"), "{error}");
        let text = GOOD.replace("framing = \"hdlc\"", "framing = \"hdlc\"\nparity = \"none\"");
        let error = parse(&text).unwrap_err();
        assert_eq!(error.problems()[0].key.as_deref(), Some("parity"), "{error}");
        let text = format!("{GOOD}\n[bogus]\nx = 1\n");
        let error = parse(&text).unwrap_err();
        assert_eq!(error.problems()[0].key.as_deref(), Some("bogus"), "{error}");
    }

    #[test]
    fn wrong_type_names_key() {
        let text = GOOD.replace("sic = 2", "sic = \"two\"");
        let error = parse(&text).unwrap_err();
        assert_eq!(error.problems()[0].key.as_deref(), Some("sic"), "{error}");
        assert_eq!(error.problems()[0].line, Some(15), "{error}");
    }

    #[test]
    fn every_semantic_problem_is_reported() {
        let text = GOOD
            .replace("sic = 2", "sic = 1")
            .replace("latitude_deg = 57.25", "latitude_deg = 97.25")
            .replace("range_sigma_m = 50.0", "range_sigma_m = -5.0")
            .replace("window_s = 1800", "window_s = 30")
            .replace("group = \"239.1.1.1\"", "group = \"10.1.1.1\"")
            .replace(
                "path = \"/dev/ttyUSB0\"",
                "path = \"/dev/ttyUSB0\"\naddress = \"1.2.3.4:5\"",
            );
        let error = parse(&text).unwrap_err();
        let keys: Vec<_> = error.problems().iter().filter_map(|p| p.key.clone()).collect();
        for key in ["sic", "latitude_deg", "range_sigma_m", "window_s", "group", "address"] {
            assert!(keys.iter().any(|k| k == key), "{key} missing from {keys:?}:\n{error}");
        }
        assert!(error.problems().iter().all(|p| p.line.is_some()), "{error}");
    }

    #[test]
    fn example_config_validates() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/example-config.toml");
        let config = Config::load(&path).unwrap_or_else(|e| panic!("{e}"));
        assert!(config.radars.len() >= 2);
        assert!(config.checkpoint.is_some());
    }
}
