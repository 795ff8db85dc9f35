//! Records into data blocks and blocks into payloads, as a radar multiplexer packs them: every [`FLUSH_S`] of plot
//! time, or when a radar's block is full, the blocks of all radars with pending records go out together as one
//! payload (one datagram, one HDLC frame, one pcap packet), with one CAT034 north marker per antenna revolution
//! of each radar ahead of them. An ADS-B ground station's CAT021 reports, when there are any, go out in the same
//! payloads, as a block of their own (one LAN carrying radars and ADS-B).

use std::collections::VecDeque;

use azbias_core::asterix::item::{RotationPeriod, TIME_TICKS_PER_SECOND};
use azbias_core::asterix::{cat021, cat034, cat048, BlockWriter, DataSource};
use azbias_core::sim::adsb::AdsbReport;
use azbias_core::sim::{Scenario, SimPlot, SimRadar};

use super::write::{adsb_report, target_report, time_of_day};

/// Plot time gathered into one payload before it goes out (s).
pub const FLUSH_S: f64 = 0.5;
/// Records per data block at most (blocks then stay well under 1 kB).
pub const MAX_RECORDS_PER_BLOCK: usize = 20;
const BLOCK_BUFFER: usize = 2048;

/// One unit of output: whole data blocks, at the plot time of its latest record.
#[derive(Clone, Copy, Debug)]
pub struct Packet<'a> {
    pub time_s: f64,
    pub blocks: &'a [u8],
}

/// Gathers a scenario's plots into per-radar blocks and blocks into packets.
#[derive(Debug)]
pub struct Packer<'s> {
    sources: &'s [DataSource],
    radars: Vec<SimRadar>,
    /// Pending CAT048 records per radar.
    pending: Vec<Vec<cat048::Repr<'static>>>,
    /// The ADS-B ground station's SAC/SIC and its reports not yet packed, in time order ([`Packer::with_adsb`]).
    adsb_source: DataSource,
    adsb_queue: VecDeque<AdsbReport>,
    /// Pending CAT021 records.
    pending_adsb: Vec<cat021::Repr<'static>>,
    /// Pending CAT034 north markers (radar, time).
    markers: Vec<(usize, f64)>,
    /// The next north crossing of each radar's antenna, when markers are on.
    next_north: Vec<Option<f64>>,
    /// Plot time of the packet's first record.
    opened_s: Option<f64>,
    latest_s: f64,
    bytes: Vec<u8>,
    markers_on: bool,
    north_markers: usize,
}

impl<'s> Packer<'s> {
    /// `sources[r]` is the SAC/SIC of the scenario's radar `r`.
    pub fn new<const R: usize, const F: usize, const S: usize>(
        scenario: &Scenario<R, F, S>,
        sources: &'s [DataSource],
        north_markers: bool,
    ) -> Self {
        let count = scenario.radars().len();
        Packer {
            sources,
            radars: scenario.radars().to_vec(),
            pending: vec![Vec::new(); count],
            adsb_source: DataSource { sac: 0, sic: 0 },
            adsb_queue: VecDeque::new(),
            pending_adsb: Vec::new(),
            markers: Vec::new(),
            next_north: vec![None; count],
            opened_s: None,
            latest_s: f64::NEG_INFINITY,
            bytes: Vec::new(),
            markers_on: north_markers,
            north_markers: 0,
        }
    }

    /// Adds an ADS-B ground station `source` whose `reports` (in time order) go out with the plots, each in the
    /// payload of the plots of its time.
    pub fn with_adsb(mut self, source: DataSource, reports: impl IntoIterator<Item = AdsbReport>) -> Self {
        self.adsb_source = source;
        self.adsb_queue = reports.into_iter().collect();
        self
    }

    /// North markers packed so far.
    pub fn north_markers(&self) -> usize {
        self.north_markers
    }

    /// The first north crossing of the radar's antenna at or after `time_s`.
    fn north_after(radar: &SimRadar, time_s: f64) -> f64 {
        let turns = radar.initial_azimuth_rad / core::f64::consts::TAU + time_s / radar.rotation_period_s;
        (turns.ceil() - radar.initial_azimuth_rad / core::f64::consts::TAU) * radar.rotation_period_s
    }

    /// Packs one plot (plots come in time order); `write` gets each packet that is complete.
    pub fn plot(
        &mut self,
        simulated: &SimPlot,
        write: &mut dyn FnMut(Packet<'_>) -> Result<(), String>,
    ) -> Result<(), String> {
        let time_s = simulated.plot.time_s;
        while let Some(report) = self
            .adsb_queue
            .front()
            .copied()
            .filter(|report| report.time_s <= time_s)
        {
            self.adsb_queue.pop_front();
            self.adsb(&report, write)?;
        }
        self.advance(time_s, write)?;
        if self.markers_on {
            for (r, radar) in self.radars.iter().enumerate() {
                let next = self.next_north[r].get_or_insert_with(|| Self::north_after(radar, time_s));
                while *next <= time_s {
                    self.markers.push((r, *next));
                    *next += radar.rotation_period_s;
                }
            }
        }
        let r = usize::from(simulated.plot.radar);
        self.pending[r].push(target_report(self.sources[r], simulated).map_err(|e| e.to_string())?);
        self.opened(time_s);
        if self.pending[r].len() >= MAX_RECORDS_PER_BLOCK {
            self.flush(write)?;
        }
        Ok(())
    }

    /// Packs one ADS-B report of the station.
    fn adsb(
        &mut self,
        report: &AdsbReport,
        write: &mut dyn FnMut(Packet<'_>) -> Result<(), String>,
    ) -> Result<(), String> {
        self.advance(report.time_s, write)?;
        self.pending_adsb
            .push(adsb_report(self.adsb_source, report).map_err(|e| e.to_string())?);
        self.opened(report.time_s);
        if self.pending_adsb.len() >= MAX_RECORDS_PER_BLOCK {
            self.flush(write)?;
        }
        Ok(())
    }

    /// Sends the open packet if a record at `time_s` is [`FLUSH_S`] or more after its first.
    fn advance(&mut self, time_s: f64, write: &mut dyn FnMut(Packet<'_>) -> Result<(), String>) -> Result<(), String> {
        if self.opened_s.is_some_and(|opened| time_s - opened >= FLUSH_S) {
            self.flush(write)?;
        }
        Ok(())
    }

    /// A record at `time_s` is pending.
    fn opened(&mut self, time_s: f64) {
        self.opened_s.get_or_insert(time_s);
        self.latest_s = self.latest_s.max(time_s);
    }

    /// Packs the ADS-B reports after the last plot and sends what is pending: the end of the scenario.
    pub fn finish(&mut self, write: &mut dyn FnMut(Packet<'_>) -> Result<(), String>) -> Result<(), String> {
        while let Some(report) = self.adsb_queue.pop_front() {
            self.adsb(&report, write)?;
        }
        self.flush(write)
    }

    /// Sends what is pending as one packet.
    pub fn flush(&mut self, write: &mut dyn FnMut(Packet<'_>) -> Result<(), String>) -> Result<(), String> {
        self.bytes.clear();
        let mut buffer = [0u8; BLOCK_BUFFER];
        let encode = |e| format!("encoding: {e}");
        for (r, time_s) in self.markers.drain(..) {
            let ticks = (self.radars[r].rotation_period_s * f64::from(TIME_TICKS_PER_SECOND)).round() as u16;
            let marker = cat034::Repr {
                data_source: Some(self.sources[r]),
                message_type: Some(cat034::MessageType::NORTH_MARKER),
                time_of_day: Some(time_of_day(time_s).map_err(|e| e.to_string())?),
                rotation_period: Some(RotationPeriod(ticks)),
                ..Default::default()
            };
            let mut block = BlockWriter::new(&mut buffer, cat034::CATEGORY).map_err(encode)?;
            block.push(&marker).map_err(encode)?;
            self.bytes.extend_from_slice(block.finish());
            self.north_markers += 1;
        }
        for records in &mut self.pending {
            if records.is_empty() {
                continue;
            }
            let mut block = BlockWriter::new(&mut buffer, cat048::CATEGORY).map_err(encode)?;
            for record in records.drain(..) {
                block.push(&record).map_err(encode)?;
            }
            self.bytes.extend_from_slice(block.finish());
        }
        if !self.pending_adsb.is_empty() {
            let mut block = BlockWriter::new(&mut buffer, cat021::CATEGORY).map_err(encode)?;
            for record in self.pending_adsb.drain(..) {
                block.push(&record).map_err(encode)?;
            }
            self.bytes.extend_from_slice(block.finish());
        }
        self.opened_s = None;
        if self.bytes.is_empty() {
            return Ok(());
        }
        write(Packet {
            time_s: self.latest_s,
            blocks: &self.bytes,
        })
    }
}
