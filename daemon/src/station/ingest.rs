//! Ingest: payloads -> checked records (the shared [`crate::decode::PayloadWalk`]) -> plots of configured
//! radars and reports of configured references, made continuous across midnight, de-duplicated and buffered
//! within bounds.
//!
//! A CAT021 ADS-B report of a `[[reference]]` becomes a plot of that reference (a sensor after the radars; see
//! [`Plot::at_position`]): its time of applicability for position (I021/071, else the time of reception,
//! I021/073), its position (I021/131, else I021/130) and its geometric height (I021/140, above the WGS-84
//! ellipsoid), with its 24-bit address (I021/080) to match it to radar plots. Reports below the reference's NIC
//! or NACp floor (I021/090), or without a height, an address, a time or a position are dropped and counted: a
//! report without geometric height would need its pressure altitude and the weather offset, which is what the
//! estimator measures.

use azbias_core::asterix::item::{METRES_PER_NAUTICAL_MILE, SECONDS_PER_DAY};
use azbias_core::asterix::{cat021, DataSource, Record, TargetReport, TimeOfDay};
use azbias_core::geo::Geodetic;
use azbias_core::plot::Plot;

use super::{Ingested, Source, Station, DUPLICATE_MEMORY, MAX_SOURCES};
use crate::associate::PlotInput;
use crate::decode::Walked;

/// A plot as the wire quantises it: radar, time (1/128 s), range (1/256 NM), azimuth (2^-16 turn).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(super) struct PlotKey {
    radar: u8,
    time: i64,
    range: i64,
    azimuth: i64,
}

impl PlotKey {
    pub(super) fn of(plot: &PlotInput) -> PlotKey {
        PlotKey {
            radar: plot.radar,
            time: (plot.time_s.rem_euclid(f64::from(SECONDS_PER_DAY)) * 128.0).round() as i64,
            range: (plot.range_m / METRES_PER_NAUTICAL_MILE * 256.0).round() as i64,
            azimuth: (plot.azimuth_rad / std::f64::consts::TAU * 65_536.0).round() as i64,
        }
    }
}

impl Station {
    /// Decodes one payload (one or more ASTERIX data blocks) from `source` and buffers its plots.
    pub fn ingest(&mut self, payload: &[u8], source: Source) -> Ingested {
        let mut ingested = Ingested::default();
        self.counters.payloads += 1;
        let plots_before = self.counters.plots;
        // The walk lives in the station across payloads; taken out for the walk so the sink may borrow the station.
        let mut walk = std::mem::take(&mut self.walk);
        walk.payload(payload, 0, |walked| match walked {
            Walked::Block => self.counters.blocks += 1,
            Walked::SkippedBlock { category, .. } => {
                self.counters.blocks += 1;
                *self.counters.skipped_blocks_by_category.entry(category).or_default() += 1;
            }
            Walked::Record {
                record, cat002_time, ..
            } => {
                self.counters.records += 1;
                match self.record(&record, cat002_time) {
                    Some(true) => ingested.plots += 1,
                    Some(false) => ingested.dropped += 1,
                    None => {}
                }
            }
            Walked::BlockError { error, .. } | Walked::RecordError { error, .. } => {
                self.counters.decode_error(error.name());
                ingested.errors += 1;
            }
        });
        self.walk = walk;
        let slot = source.0.min(MAX_SOURCES as u16 - 1);
        *self.counters.plots_by_source.entry(slot).or_default() += self.counters.plots - plots_before;
        ingested
    }

    /// One record: `Some(true)` if it became a plot, `Some(false)` if a target report was dropped, `None` for a
    /// service message. A CAT001 time resolves against `cat002_time`, else against the latest plot's time.
    fn record(&mut self, record: &Record<'_>, cat002_time: Option<TimeOfDay>) -> Option<bool> {
        let report = match record {
            Record::Cat021(record) => return Some(self.reference_report(record)),
            Record::Cat048(record) => TargetReport::from_cat048(record),
            Record::Cat001(record) => {
                let reference = cat002_time.or_else(|| {
                    self.latest_s
                        .and_then(|t| TimeOfDay::from_seconds(t.rem_euclid(f64::from(SECONDS_PER_DAY))).ok())
                });
                TargetReport::from_cat001(record, reference)
            }
            _ => {
                self.counters.service_messages += 1;
                return None;
            }
        };
        let report = match report {
            Ok(report) => report,
            Err(_) => {
                // A CAT048/CAT001 record without position or source: a track message or status, not a plot.
                self.counters.service_messages += 1;
                return None;
            }
        };
        Some(self.target_report(&report))
    }

    fn radar_index(&self, source: DataSource) -> Option<u8> {
        self.config.radar_index(source.sac, source.sic).map(|index| index as u8)
    }

    /// Counts a report from a SAC/SIC the configuration does not name.
    fn unknown_source(&mut self, source: DataSource) {
        self.counters.unknown_radar += 1;
        let key = (source.sac, source.sic);
        if self.unknown_sources.len() < MAX_SOURCES || self.unknown_sources.contains_key(&key) {
            *self.unknown_sources.entry(key).or_default() += 1;
        }
    }

    /// Buffers an ADS-B report of a configured reference as its plot; false if it was dropped (and counted).
    fn reference_report(&mut self, record: &cat021::Record<'_>) -> bool {
        let Some(source) = record.data_source() else {
            self.counters.invalid += 1;
            return false;
        };
        let Some(index) = self.config.reference_index(source.sac, source.sic) else {
            self.unknown_source(source);
            return false;
        };
        let reference = &self.config.references[index];
        let quality = record.quality_indicators();
        let nic = quality.map_or(0, |quality| quality.nic());
        let nacp = quality.and_then(|quality| quality.nacp()).unwrap_or(0);
        if nic < reference.min_nic || nacp < reference.min_nacp {
            self.counters.reference_screened += 1;
            return false;
        }
        let Some(tod) = record
            .time_of_applicability_position()
            .or(record.time_of_reception_position())
            .map(|time| time.seconds())
        else {
            self.counters.no_time += 1;
            return false;
        };
        let position = match (record.high_resolution_position(), record.position()) {
            (Some(position), _) => Some((position.latitude_deg(), position.longitude_deg())),
            (None, Some(position)) => Some((position.latitude_deg(), position.longitude_deg())),
            (None, None) => None,
        };
        // 0x7fff is "above 203 937.5 ft", not a height.
        let height_m = record
            .geometric_height()
            .filter(|height| height.0 != i16::MAX)
            .map(|height| height.metres());
        let Some(height_m) = height_m else {
            self.counters.reference_no_height += 1;
            return false;
        };
        let Some(address) = record.target_address() else {
            self.counters.reference_no_address += 1;
            return false;
        };
        let Some((latitude_deg, longitude_deg)) = position.filter(|(latitude, longitude)| {
            (-90.0..=90.0).contains(latitude) && longitude.is_finite() && tod.is_finite() && height_m.is_finite()
        }) else {
            self.counters.invalid += 1;
            return false;
        };
        let sensor = (self.config.radars.len() + index) as u8;
        let plot = Plot::at_position(
            sensor,
            &self.reference_frame,
            &Geodetic::from_degrees(latitude_deg, longitude_deg, height_m),
            self.continuous_time(tod),
        );
        let buffered = self.buffer(PlotInput {
            radar: plot.radar,
            time_s: plot.time_s,
            range_m: plot.range_m,
            azimuth_rad: plot.azimuth_rad,
            altitude: plot.altitude,
            mode_s: Some(address.0),
            mode3a: record.mode3a().map(|code| code.code),
        });
        if buffered {
            self.counters.reference_reports += 1;
        }
        buffered
    }

    /// Buffers a target report as a plot; false if it was dropped (and counted).
    fn target_report(&mut self, report: &TargetReport) -> bool {
        let Some(radar) = self.radar_index(report.source) else {
            self.unknown_source(report.source);
            return false;
        };
        let Some(tod) = report.time_of_day_s else {
            self.counters.no_time += 1;
            return false;
        };
        let azimuth_rad = report.azimuth_deg.to_radians();
        if !(report.range_m > 0.0 && report.range_m.is_finite() && azimuth_rad.is_finite() && tod.is_finite()) {
            self.counters.invalid += 1;
            return false;
        }
        let plot = PlotInput {
            radar,
            time_s: self.continuous_time(tod),
            range_m: report.range_m,
            azimuth_rad,
            altitude: report.altitude(),
            mode_s: report.aircraft_address.map(|address| address.0),
            mode3a: report.mode3a.map(|code| code.code),
        };
        self.buffer(plot)
    }

    /// A time of day made continuous with the latest plot time: the nearest `tod + k * 86400`.
    fn continuous_time(&self, tod: f64) -> f64 {
        match self.latest_s {
            None => tod,
            Some(latest) => tod + ((latest - tod) / f64::from(SECONDS_PER_DAY)).round() * f64::from(SECONDS_PER_DAY),
        }
    }

    /// Adds a plot to the buffer (dropping the oldest when full), unless it is a duplicate or too old.
    fn buffer(&mut self, plot: PlotInput) -> bool {
        let key = PlotKey::of(&plot);
        if self.duplicates.contains(&key) {
            self.counters.duplicates += 1;
            return false;
        }
        if let Some(latest) = self.latest_s {
            if plot.time_s < latest - self.config.estimator.window_s {
                self.counters.dropped_late += 1;
                return false;
            }
        }
        if self.duplicate_order.len() == DUPLICATE_MEMORY {
            if let Some(old) = self.duplicate_order.pop_front() {
                self.duplicates.remove(&old);
            }
        }
        self.duplicates.insert(key);
        self.duplicate_order.push_back(key);
        if self.plots.len() >= self.config.estimator.max_plots {
            self.plots.pop_front();
            self.first_id += 1;
            self.counters.dropped_full += 1;
        }
        if self.latest_s.is_none_or(|latest| plot.time_s > latest) {
            self.latest_s = Some(plot.time_s);
            self.latest_wall = None;
        }
        if self.next_solve_s.is_none() {
            self.next_solve_s = Some(plot.time_s + self.config.estimator.period_s);
        }
        self.plots.push_back(plot);
        self.counters.plots += 1;
        true
    }

    /// Drops plots older than the window before `end_s` from the front of the buffer.
    pub(super) fn trim(&mut self, end_s: f64) {
        let oldest = end_s - self.config.estimator.window_s;
        while self.plots.front().is_some_and(|plot| plot.time_s < oldest) {
            self.plots.pop_front();
            self.first_id += 1;
        }
    }
}
