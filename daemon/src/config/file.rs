//! The file format: the TOML tables as written, with their spans, before any check.

use std::path::PathBuf;

use serde::Deserialize;
use toml::Spanned;

use super::{CheckpointConfig, ReportConfig};
use crate::associate::AssociationConfig;
use crate::feed::Framing;
use crate::station::{EstimatorConfig, RadarConfig, ReferenceConfig};

/// The file as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct File {
    #[serde(default)]
    pub(super) radar: Vec<Spanned<RadarConfig>>,
    #[serde(default)]
    pub(super) reference: Vec<Spanned<ReferenceConfig>>,
    #[serde(default)]
    pub(super) feed: Vec<Spanned<FeedFile>>,
    pub(super) estimator: Option<Spanned<EstimatorConfig>>,
    pub(super) association: Option<Spanned<AssociationConfig>>,
    pub(super) report: Option<Spanned<ReportConfig>>,
    pub(super) checkpoint: Option<Spanned<CheckpointConfig>>,
    pub(super) metrics: Option<Spanned<MetricsFile>>,
}

/// `[metrics]` as written: the address is parsed in the checks, so a bad one is reported with its line.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct MetricsFile {
    pub(super) address: String,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub(super) enum FeedKind {
    Udp,
    Serial,
}

/// One `[[feed]]` as written: every key of either kind, checked against `kind` afterwards (an internally tagged
/// enum would lose the unknown key's position).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct FeedFile {
    pub(super) kind: FeedKind,
    pub(super) name: Option<String>,
    pub(super) address: Option<String>,
    pub(super) group: Option<String>,
    pub(super) interface: Option<String>,
    pub(super) path: Option<PathBuf>,
    pub(super) baud: Option<u32>,
    pub(super) framing: Option<Framing>,
}
