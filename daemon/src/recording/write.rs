//! Writing what the readers read: simulated plots as CAT048 target reports, simulated ADS-B positions as CAT021
//! reports, and recordings of data blocks (raw,
//! or a classic pcap of Ethernet/IPv4/UDP datagrams). `azbias simulate`, the benchmarks and the tests all write
//! through here, so a recording made by any of them is made the same way.

use std::borrow::Cow;
use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::time::Duration;

use azbias_core::asterix::cat021;
use azbias_core::asterix::cat048::{self, TargetDescriptor, TrackNumber};
use azbias_core::asterix::item::{Extended, METRES_PER_NAUTICAL_MILE, SECONDS_PER_DAY};
use azbias_core::asterix::{
    self, AircraftAddress, Callsign, DataSource, FlightLevel, OctalCode, PolarPosition, TimeOfDay,
};
use azbias_core::plot::{Altitude, METRES_PER_FOOT};
use azbias_core::sim::adsb::AdsbReport;
use azbias_core::sim::SimPlot;

/// 2024-01-01T00:00:00Z: the day capture time stamps are put on (the plots carry only a time of day).
pub const CAPTURE_DAY_UNIX_S: u64 = 1_704_067_200;
/// The UDP port captured datagrams go to: Wireshark's default for ASTERIX, so it dissects them unasked.
pub const CAPTURE_DESTINATION_PORT: u16 = 8600;
const CAPTURE_SOURCE_PORT: u16 = 40_000;

/// Why a plot could not be encoded.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum EncodeError {
    #[error("plot at {time_s} s: {what}: {error}")]
    Item {
        time_s: f64,
        what: &'static str,
        error: asterix::Error,
    },
    #[error("time of day {time_s}: {error}")]
    TimeOfDay { time_s: f64, error: asterix::Error },
}

/// A time in seconds (of day, or continuing past midnight) as the time of day it is.
pub fn time_of_day(time_s: f64) -> Result<TimeOfDay, EncodeError> {
    TimeOfDay::from_seconds(time_s.rem_euclid(f64::from(SECONDS_PER_DAY)))
        .map_err(|error| EncodeError::TimeOfDay { time_s, error })
}

/// The CAT048 target report of one simulated plot from radar `source`: I048/010 SAC/SIC, 140 time of day, 020
/// descriptor (Mode S roll-call, single SSR, or single PSR for a false plot), 040 measured polar position, 070
/// Mode-3/A, 090 flight level, 220 Mode S address, 240 callsign (`AZB0001`, ... by aircraft, Mode S only), 161
/// track number (by aircraft).
pub fn target_report(source: DataSource, simulated: &SimPlot) -> Result<cat048::Repr<'static>, EncodeError> {
    let plot = &simulated.plot;
    let bad = |what: &'static str| {
        move |error| EncodeError::Item {
            time_s: plot.time_s,
            what,
            error,
        }
    };
    // I048/020 TYP: 5 Mode S roll-call, 2 single SSR detection, 1 single PSR detection (a false plot).
    let detection: u8 = match (simulated.aircraft, simulated.mode_s_address) {
        (None, _) => 1,
        (Some(_), Some(_)) => 5,
        (Some(_), None) => 2,
    };
    let descriptor = TargetDescriptor(Extended::new(&[detection << 5]).map_err(bad("descriptor"))?);
    let flight_level = match plot.altitude {
        Some(Altitude::Pressure { metres }) => {
            Some(FlightLevel::from_flight_level(metres / METRES_PER_FOOT / 100.0).map_err(bad("flight level"))?)
        }
        _ => None,
    };
    let callsign = match (simulated.aircraft, simulated.mode_s_address) {
        (Some(index), Some(_)) => Some(Callsign::new(&format!("AZB{:04}", index + 1)).map_err(bad("callsign"))?),
        _ => None,
    };
    Ok(cat048::Repr {
        data_source: Some(source),
        time_of_day: Some(time_of_day(plot.time_s)?),
        target_descriptor: Some(descriptor),
        measured_position: Some(
            PolarPosition::from_range_azimuth(plot.range_m / METRES_PER_NAUTICAL_MILE, plot.azimuth_rad.to_degrees())
                .map_err(bad("position"))?,
        ),
        mode3a: simulated.mode3a.map(OctalCode::new),
        flight_level,
        aircraft_address: simulated.mode_s_address.map(AircraftAddress),
        aircraft_identification: callsign,
        track_number: simulated
            .aircraft
            .map(|index| TrackNumber((index as u16 + 1) & TrackNumber::MASK)),
        ..Default::default()
    })
}

/// The CAT021 report of one simulated ADS-B position from ground station `source`: I021/010 SAC/SIC, 040
/// descriptor (24-bit ICAO address), 161 track number (by aircraft), 071 time of applicability for position, 131
/// high-resolution position, 080 target address, 140 geometric height, 090 quality indicators (NIC, NACp), 210
/// MOPS version 2 (DO-260B, whose NIC and NACp these are).
pub fn adsb_report(source: DataSource, report: &AdsbReport) -> Result<cat021::Repr<'static>, EncodeError> {
    let bad = |what: &'static str| {
        move |error| EncodeError::Item {
            time_s: report.time_s,
            what,
            error,
        }
    };
    let category = |value: u8| (value & 0x0f) << 1;
    Ok(cat021::Repr {
        data_source: Some(source),
        target_descriptor: Some(cat021::TargetDescriptor(
            Extended::new(&[0x00]).map_err(bad("descriptor"))?,
        )),
        track_number: Some(TrackNumber((report.aircraft as u16 + 1) & TrackNumber::MASK)),
        time_of_applicability_position: Some(time_of_day(report.time_s)?),
        high_resolution_position: Some(
            cat021::HighResolutionPosition::from_degrees(
                report.position.latitude_deg(),
                report.position.longitude_deg(),
            )
            .map_err(bad("position"))?,
        ),
        target_address: Some(AircraftAddress(report.address)),
        geometric_height: Some(
            cat021::GeometricHeight::from_feet(report.position.height_m / METRES_PER_FOOT)
                .map_err(bad("geometric height"))?,
        ),
        quality_indicators: Some(cat021::QualityIndicators(
            Extended::new(&[category(report.nic), category(report.nacp)]).map_err(bad("quality indicators"))?,
        )),
        mops_version: Some(cat021::MopsVersion(MOPS_VERSION_2)),
        ..Default::default()
    })
}

/// I021/210 of a DO-260B transponder: VN 2 (bits 6-4), LTT 2 (1090 ES, bits 3-1).
const MOPS_VERSION_2: u8 = (2 << 3) | 2;

/// The capture time stamp of a time of day: on [`CAPTURE_DAY_UNIX_S`].
pub fn capture_timestamp(time_of_day_s: f64) -> Duration {
    Duration::from_secs(CAPTURE_DAY_UNIX_S)
        + Duration::from_secs_f64(time_of_day_s.rem_euclid(f64::from(SECONDS_PER_DAY)))
}

/// A classic pcap of datagrams, each as an Ethernet/IPv4/UDP frame to port [`CAPTURE_DESTINATION_PORT`] of a
/// multicast group, as a capture on a radar network's segment shows them.
#[derive(Debug)]
pub struct UdpCapture<W: Write> {
    pcap: pcap_file::pcap::PcapWriter<W>,
    frame: Vec<u8>,
}

impl<W: Write> UdpCapture<W> {
    /// Writes the pcap file header.
    pub fn new(writer: W) -> io::Result<Self> {
        Ok(UdpCapture {
            pcap: pcap_file::pcap::PcapWriter::new(writer).map_err(io::Error::other)?,
            frame: Vec::new(),
        })
    }

    /// One datagram, captured at `timestamp` (since the Unix epoch).
    pub fn write(&mut self, timestamp: Duration, datagram: &[u8]) -> io::Result<()> {
        let builder = etherparse::PacketBuilder::ethernet2([2, 0, 0, 0, 0, 1], [1, 0, 0x5e, 1, 1, 1])
            .ipv4([10, 0, 0, 1], [239, 1, 1, 1], 16)
            .udp(CAPTURE_SOURCE_PORT, CAPTURE_DESTINATION_PORT);
        self.frame.clear();
        builder
            .write(&mut self.frame, datagram)
            .map_err(|e| io::Error::new(io::ErrorKind::InvalidData, e.to_string()))?;
        let packet = pcap_file::pcap::PcapPacket {
            timestamp,
            orig_len: self.frame.len() as u32,
            data: Cow::Borrowed(&self.frame),
        };
        self.pcap.write_packet(&packet).map_err(io::Error::other)?;
        Ok(())
    }

    pub fn into_inner(self) -> W {
        self.pcap.into_writer()
    }
}

/// Recording formats [`RecordingWriter`] writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum WriteFormat {
    /// Data blocks back to back (`.ast`).
    Raw,
    /// Classic pcap of Ethernet/IPv4/UDP packets to port 8600, one per datagram.
    Pcap,
}

impl WriteFormat {
    /// Pcap for a `.pcap` name, raw otherwise.
    pub fn of_path(path: &Path) -> Self {
        match path.extension().and_then(|extension| extension.to_str()) {
            Some("pcap") => WriteFormat::Pcap,
            _ => WriteFormat::Raw,
        }
    }
}

/// A recording file being written, one payload (whole data blocks) at a time.
#[derive(Debug)]
pub struct RecordingWriter {
    path: PathBuf,
    file: RecordingFile,
}

#[derive(Debug)]
enum RecordingFile {
    Raw(BufWriter<File>),
    Pcap(UdpCapture<BufWriter<File>>),
}

impl RecordingWriter {
    /// Errors name the path.
    pub fn create(path: &Path, format: WriteFormat) -> Result<Self, String> {
        let failed = |e: io::Error| format!("{}: {e}", path.display());
        let file = BufWriter::new(File::create(path).map_err(failed)?);
        let file = match format {
            WriteFormat::Raw => RecordingFile::Raw(file),
            WriteFormat::Pcap => RecordingFile::Pcap(UdpCapture::new(file).map_err(failed)?),
        };
        Ok(RecordingWriter {
            path: path.to_owned(),
            file,
        })
    }

    /// One payload at plot time `time_s` (the pcap time stamp; a raw recording has none).
    pub fn write(&mut self, time_s: f64, blocks: &[u8]) -> Result<(), String> {
        match &mut self.file {
            RecordingFile::Raw(file) => file.write_all(blocks),
            RecordingFile::Pcap(capture) => capture.write(capture_timestamp(time_s), blocks),
        }
        .map_err(|e| format!("{}: {e}", self.path.display()))
    }

    pub fn finish(self) -> Result<(), String> {
        match self.file {
            RecordingFile::Raw(mut file) => file.flush(),
            RecordingFile::Pcap(capture) => capture.into_inner().flush(),
        }
        .map_err(|e| format!("{}: {e}", self.path.display()))
    }
}
