//! The checks of a parsed file as a whole: every semantic problem at once, each at the line of its table.

use std::collections::HashMap;
use std::net::{IpAddr, SocketAddr};
use std::ops::Range;
use std::path::Path;

use super::diagnostic::line_column;
use super::file::{FeedFile, FeedKind, File};
use super::*;
use crate::associate::AssociationConfig;
use crate::feed::FeedSpec;
use crate::station::{EstimatorConfig, MAX_QUALITY_CATEGORY, MAX_RADARS};

/// What identifies a `[[radar]]` or `[[reference]]`.
struct Identity<'a> {
    table: &'static str,
    index: usize,
    name: &'a str,
    source: (u8, u8),
}

pub(super) struct Checker<'a> {
    pub(super) text: &'a str,
    pub(super) problems: Vec<Problem>,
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

    pub(super) fn check(&mut self, file: File, path: &Path) -> Config {
        let mut radars = Vec::new();
        if file.radar.is_empty() {
            self.problems.push(Problem {
                line: None,
                column: None,
                key: Some("radar".to_owned()),
                message: "no [[radar]]: at least two radars that see the same aircraft, or one and a [[reference]], \
                          are needed"
                    .to_owned(),
            });
        }
        if file.radar.len() + file.reference.len() > MAX_RADARS {
            let span = match file.radar.get(MAX_RADARS) {
                Some(radar) => radar.span(),
                None => file.reference[MAX_RADARS - file.radar.len()].span(),
            };
            self.at(
                &span,
                None,
                format!(
                    "{} radars and {} references; a station estimates at most {MAX_RADARS} in all",
                    file.radar.len(),
                    file.reference.len()
                ),
            );
        }
        let mut names: HashMap<String, usize> = HashMap::new();
        let mut sources: HashMap<(u8, u8), usize> = HashMap::new();
        for (index, spanned) in file.radar.into_iter().enumerate() {
            let span = spanned.span();
            let radar = spanned.into_inner();
            let which = format!("[[radar]] {index} (`{}`)", radar.name);
            let identity = Identity {
                table: "[[radar]]",
                index,
                name: &radar.name,
                source: (radar.sac, radar.sic),
            };
            self.check_identity(&span, &identity, &mut names, &mut sources);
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

        let mut references = Vec::new();
        for (index, spanned) in file.reference.into_iter().enumerate() {
            let span = spanned.span();
            let reference = spanned.into_inner();
            let which = format!("[[reference]] {index} (`{}`)", reference.name);
            let identity = Identity {
                table: "[[reference]]",
                index,
                name: &reference.name,
                source: (reference.sac, reference.sic),
            };
            self.check_identity(&span, &identity, &mut names, &mut sources);
            let sigmas = [
                ("horizontal_sigma_m", reference.horizontal_sigma_m),
                ("vertical_sigma_m", reference.vertical_sigma_m),
            ];
            for (key, sigma) in sigmas {
                if !(sigma > 0.0 && sigma < 10_000.0) {
                    self.at(
                        &span,
                        Some(key),
                        format!("{which}: {sigma} must be positive and below 10 000 m"),
                    );
                }
            }
            for (key, floor) in [("min_nic", reference.min_nic), ("min_nacp", reference.min_nacp)] {
                if floor > MAX_QUALITY_CATEGORY {
                    self.at(
                        &span,
                        Some(key),
                        format!("{which}: {floor} is not a category (0 to {MAX_QUALITY_CATEGORY})"),
                    );
                }
            }
            references.push(reference);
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
        let metrics = file.metrics.and_then(|spanned| {
            let span = spanned.span();
            let address = spanned.into_inner().address;
            match address.parse() {
                Ok(address) => Some(MetricsConfig { address }),
                Err(error) => {
                    self.at(
                        &span,
                        Some("address"),
                        format!("[metrics]: {address:?} is not an IP address and port ({error})"),
                    );
                    None
                }
            }
        });
        Config {
            path: path.to_owned(),
            station: StationConfig {
                radars,
                references,
                estimator,
                association,
            },
            feeds,
            report,
            checkpoint,
            metrics,
        }
    }

    /// A radar's or reference's name and SAC/SIC: present, and unique among all radars and references (`names`
    /// and `sources` hold the line of each one seen so far).
    fn check_identity(
        &mut self,
        span: &Range<usize>,
        identity: &Identity<'_>,
        names: &mut HashMap<String, usize>,
        sources: &mut HashMap<(u8, u8), usize>,
    ) {
        let Identity {
            table,
            index,
            name,
            source: (sac, sic),
        } = *identity;
        let (line, _) = line_column(self.text, span.start);
        let which = format!("{table} {index} (`{name}`)");
        if name.trim().is_empty() {
            self.at(span, Some("name"), format!("{table} {index}: name is empty"));
        } else if let Some(first) = names.insert(name.to_owned(), line) {
            self.at(
                span,
                Some("name"),
                format!("{which}: name already used by the radar or reference at line {first}"),
            );
        }
        if let Some(first) = sources.insert((sac, sic), line) {
            self.at(
                span,
                Some("sic"),
                format!("{which}: SAC/SIC {sac}/{sic} already used by the radar or reference at line {first}"),
            );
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

    fn check_feed(&mut self, index: usize, span: &Range<usize>, feed: FeedFile) -> Option<FeedSpec> {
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
                Some(FeedSpec::Udp {
                    name: feed.name,
                    bind: address?,
                    group,
                    interface: feed.interface,
                })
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
                    Some(path) if !path.as_os_str().is_empty() => Some(FeedSpec::Serial {
                        name: feed.name,
                        path,
                        baud,
                        framing: feed.framing.unwrap_or_default(),
                    }),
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
