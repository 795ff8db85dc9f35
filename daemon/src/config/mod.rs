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
//!   dropped and counted). See [`ReferenceConfig`](crate::station::ReferenceConfig).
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
//! The file as written is `file`, its checks `check`, the messages `diagnostic`. The file types are private;
//! what the rest of the daemon sees are the checked [`Config`] values: the station's own configuration
//! ([`StationConfig`], defined by the engine, which never looks back at this module) and the daemon's parts, whose
//! feeds are already the feed threads' [`FeedSpec`]s (a parsed socket address, ...).

mod check;
mod diagnostic;
mod file;

use std::net::SocketAddr;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use self::check::Checker;
use self::diagnostic::syntax_problem;
pub use self::diagnostic::{ConfigError, Problem};
use self::file::File;
use crate::feed::FeedSpec;
use crate::station::StationConfig;

/// Serial speed when the file does not say (baud).
pub const DEFAULT_BAUD: u32 = 115_200;
/// Time between checkpoints when the file does not say (s of wall time).
pub const DEFAULT_CHECKPOINT_INTERVAL_S: f64 = 300.0;

/// A checked configuration.
#[derive(Clone, Debug, PartialEq)]
pub struct Config {
    /// The file it was read from (for messages; empty when parsed from a string without one).
    pub path: PathBuf,
    /// The radars, references, `[estimator]` and `[association]`: what the station is built from.
    pub station: StationConfig,
    pub feeds: Vec<FeedSpec>,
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

    /// The configuration as TOML that [`Config::parse`] reads back to it (`path` aside), every table and default
    /// written out. Fails only for a path that is not UTF-8.
    pub fn to_toml(&self) -> Result<String, toml::ser::Error> {
        toml::to_string(&File::of(self))
    }
}

#[cfg(test)]
mod tests;
