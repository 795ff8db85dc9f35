//! The file format: the TOML tables as written, with their spans, before any check; and a checked configuration
//! written back out in the same tables ([`File::of`]).

use std::path::PathBuf;

use serde::{Deserialize, Serialize};
use toml::Spanned;

use super::{CheckpointConfig, Config, ReportConfig};
use crate::associate::AssociationConfig;
use crate::feed::{FeedSpec, Framing};
use crate::station::{EstimatorConfig, RadarConfig, ReferenceConfig};

/// The file as written.
#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(super) struct File {
    #[serde(default)]
    pub(super) radar: Vec<Spanned<RadarConfig>>,
    // Written only when there are any: an empty `reference = []` would read as a key of its own.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub(super) reference: Vec<Spanned<ReferenceConfig>>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub(super) feed: Vec<Spanned<FeedFile>>,
    pub(super) estimator: Option<Spanned<EstimatorConfig>>,
    pub(super) association: Option<Spanned<AssociationConfig>>,
    pub(super) report: Option<Spanned<ReportConfig>>,
    pub(super) checkpoint: Option<Spanned<CheckpointConfig>>,
    pub(super) metrics: Option<Spanned<MetricsFile>>,
}

/// `[metrics]` as written: the address is parsed in the checks, so a bad one is reported with its line.
#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(super) struct MetricsFile {
    pub(super) address: String,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub(super) enum FeedKind {
    Udp,
    Serial,
}

/// One `[[feed]]` as written: every key of either kind, checked against `kind` afterwards (an internally tagged
/// enum would lose the unknown key's position).
#[derive(Debug, Deserialize, Serialize)]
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

impl File {
    /// A checked configuration as a file that reads back to it: every table written out, its defaults too, so that
    /// the reader sees every setting. The spans are empty (only parsing reads them).
    pub(super) fn of(config: &Config) -> File {
        let station = &config.station;
        File {
            radar: station.radars.iter().cloned().map(unspanned).collect(),
            reference: station.references.iter().cloned().map(unspanned).collect(),
            feed: config.feeds.iter().map(|feed| unspanned(FeedFile::of(feed))).collect(),
            estimator: Some(unspanned(station.estimator.clone())),
            association: Some(unspanned(station.association.clone())),
            report: Some(unspanned(config.report.clone())),
            checkpoint: config.checkpoint.clone().map(unspanned),
            metrics: config.metrics.map(|metrics| {
                unspanned(MetricsFile {
                    address: metrics.address.to_string(),
                })
            }),
        }
    }
}

impl FeedFile {
    fn of(feed: &FeedSpec) -> FeedFile {
        let keys_of_neither = FeedFile {
            kind: FeedKind::Udp,
            name: None,
            address: None,
            group: None,
            interface: None,
            path: None,
            baud: None,
            framing: None,
        };
        match feed {
            FeedSpec::Udp {
                name,
                bind,
                group,
                interface,
            } => FeedFile {
                kind: FeedKind::Udp,
                name: name.clone(),
                address: Some(bind.to_string()),
                group: group.map(|group| group.to_string()),
                interface: interface.clone(),
                ..keys_of_neither
            },
            FeedSpec::Serial {
                name,
                path,
                baud,
                framing,
            } => FeedFile {
                kind: FeedKind::Serial,
                name: name.clone(),
                path: Some(path.clone()),
                baud: Some(*baud),
                framing: Some(*framing),
                ..keys_of_neither
            },
        }
    }
}

fn unspanned<T>(value: T) -> Spanned<T> {
    Spanned::new(0..0, value)
}
