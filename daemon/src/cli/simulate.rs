//! `azbias simulate`: the core's seeded simulator as a radar feed.
//!
//! The chosen scenario's plots are encoded as CAT048 target reports (I048/010 SAC/SIC, 140 time of day, 020
//! descriptor, 040 measured polar position, 070 Mode-3/A, 090 flight level, 220 Mode S address, 240 callsign, 161
//! track number) with one CAT034 north marker per antenna revolution, packed as a multiplexer would (every
//! [`FLUSH_S`] of plot time, or when a block is full, the blocks of all radars with pending records go out
//! together as one datagram, one HDLC frame, one pcap packet), and written to any of: a recording (raw `.ast` or
//! pcap), a UDP destination (unicast or multicast), a serial port (HDLC or raw framing). Output is paced by the
//! plots' time of day divided by `--speed`, or as fast as possible with `--fast`.
//!
//! Beside the feed it writes the truth (each radar's site and azimuth bias, as JSON) and a configuration for
//! `azbias run`/`estimate` that names the same radars and a feed matching the output, so a scenario can be run
//! end to end with nothing else to set up.

use std::fmt::Write as _;
use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::net::{IpAddr, SocketAddr, UdpSocket};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

use azbias_core::asterix::cat048::{self, TargetDescriptor, TrackNumber};
use azbias_core::asterix::item::{Extended, RotationPeriod, METRES_PER_NAUTICAL_MILE};
use azbias_core::asterix::{
    cat034, AircraftAddress, BlockWriter, Callsign, DataSource, FlightLevel, OctalCode, PolarPosition, TimeOfDay,
};
use azbias_core::framing::hdlc;
use azbias_core::geo::Geodetic;
use azbias_core::plot::{Altitude, METRES_PER_FOOT};
use azbias_core::sim::{Flight, FlightState, Scenario, SimError, SimPlot, SimRadar, TestOptions};
use rand_core::{RngCore, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::Serialize;

use crate::feed::Framing;

/// Plot time gathered into one datagram/frame before it goes out (s).
pub const FLUSH_S: f64 = 0.5;
/// Records per data block at most (blocks then stay well under 1 kB).
pub const MAX_RECORDS_PER_BLOCK: usize = 20;
const BLOCK_BUFFER: usize = 2048;
const SECONDS_PER_DAY: f64 = 86_400.0;
/// 2024-01-01T00:00:00Z: the day pcap time stamps are put on (the plots carry only a time of day).
const CAPTURE_DAY_UNIX_S: u64 = 1_704_067_200;
const PCAP_SOURCE_PORT: u16 = 40_000;
const PCAP_DESTINATION_PORT: u16 = 8600;

/// The ready-made scenarios.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Preset {
    /// 3 radars, 1 aircraft for 20 min (the demo's).
    Demo,
    /// 4 radars, 3 aircraft for 15 min, one without Mode S (the paper-size problem).
    Paper,
    /// 4 radars, 8 aircraft (5 straight, a 270 degree turn, a take-off, a landing) over 10 min.
    Mixed,
    /// 8 radars, 60 aircraft over an hour, flights drawn from the seed.
    Busy,
}

/// Recording formats `simulate` writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum RecordingFormat {
    /// Data blocks back to back (`.ast`).
    Raw,
    /// Classic pcap of Ethernet/IPv4/UDP packets to port 8600, one per datagram.
    Pcap,
}

#[derive(Debug, clap::Args)]
pub struct SimulateArgs {
    #[arg(long, value_enum, default_value_t = Preset::Paper)]
    scenario: Preset,
    /// Seed of the simulated noise (and of the busy scenario's flights).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// SAC of every radar; SICs are 1, 2, ... in scenario order.
    #[arg(long, default_value_t = 0)]
    sac: u8,
    /// Mean false plots per radar and revolution (clutter).
    #[arg(long, default_value_t = 0.0)]
    false_plots_per_scan: f64,
    /// Write a recording here.
    #[arg(long)]
    recording: Option<PathBuf>,
    /// Recording format; by default pcap for a `.pcap` name, raw otherwise.
    #[arg(long, value_enum)]
    recording_format: Option<RecordingFormat>,
    /// Send datagrams to this address (a multicast group too: TTL 1, loopback on).
    #[arg(long)]
    udp: Option<SocketAddr>,
    /// Write to this serial port.
    #[arg(long)]
    serial: Option<PathBuf>,
    #[arg(long, default_value_t = 115_200)]
    baud: u32,
    #[arg(long, value_enum, default_value_t = Framing::Hdlc)]
    framing: Framing,
    /// Playback speed: plot time runs this many times faster than wall time.
    #[arg(long, default_value_t = 1.0)]
    speed: f64,
    /// As fast as possible (no pacing).
    #[arg(long)]
    fast: bool,
    /// Leave out the CAT034 north markers.
    #[arg(long)]
    no_north_markers: bool,
    /// Write the truth (radars, sites, biases) as JSON here.
    #[arg(long)]
    truth: Option<PathBuf>,
    /// Write a matching configuration for `azbias run`/`estimate` here.
    #[arg(long)]
    config: Option<PathBuf>,
    /// The configuration's UDP feed binds here (default: the `--udp` address).
    #[arg(long)]
    config_feed_address: Option<SocketAddr>,
    /// The configuration's serial feed reads this port (default: the `--serial` path; a null-modem's other end).
    #[arg(long)]
    config_feed_path: Option<PathBuf>,
    /// The configuration's report path ("-" for stdout).
    #[arg(long, default_value = "-")]
    config_report: String,
    /// The configuration's `[checkpoint]` path (no checkpoint table without it).
    #[arg(long)]
    config_checkpoint: Option<PathBuf>,
    /// The configuration's `[estimator]` window (s).
    #[arg(long, default_value_t = 1800.0)]
    config_window_s: f64,
    /// The configuration's `[estimator]` period (s).
    #[arg(long, default_value_t = 60.0)]
    config_period_s: f64,
}

/// One radar of the truth file.
#[derive(Debug, Serialize)]
struct TruthRadar {
    name: String,
    sac: u8,
    sic: u8,
    latitude_deg: f64,
    longitude_deg: f64,
    height_m: f64,
    rotation_period_s: f64,
    azimuth_bias_deg: f64,
    range_sigma_m: f64,
    azimuth_sigma_deg: f64,
    plots: usize,
}

#[derive(Debug, Serialize)]
struct Truth {
    scenario: String,
    seed: u64,
    aircraft: usize,
    plots: usize,
    false_plots: usize,
    north_markers: usize,
    start_tod_s: Option<f64>,
    end_tod_s: Option<f64>,
    radars: Vec<TruthRadar>,
}

pub fn run(args: &SimulateArgs) -> ExitCode {
    match simulate(args) {
        Ok(truth) => {
            eprintln!(
                "azbias simulate: {} scenario, seed {}: {} plots of {} aircraft from {} radars, {} north markers",
                truth.scenario,
                truth.seed,
                truth.plots,
                truth.aircraft,
                truth.radars.len(),
                truth.north_markers
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("azbias simulate: {e}");
            ExitCode::FAILURE
        }
    }
}

fn simulate(args: &SimulateArgs) -> Result<Truth, String> {
    if !(args.fast || args.speed.is_finite() && args.speed > 0.0) {
        return Err(format!("--speed must be positive (or use --fast), not {}", args.speed));
    }
    let sim = |e: SimError| format!("scenario: {e}");
    match args.scenario {
        Preset::Demo => emit(args, &Scenario::<3, 1, 3>::demo().map_err(sim)?),
        Preset::Paper => emit(args, &Scenario::<4, 3, 5>::paper_size().map_err(sim)?),
        Preset::Mixed => {
            let options = TestOptions {
                radars: 4,
                ..TestOptions::default()
            };
            emit(args, &Scenario::<4, 8, 4>::mixed(&options, 5).map_err(sim)?)
        }
        Preset::Busy => emit(args, &busy(args.seed).map_err(sim)?),
    }
}

/// Radar names: letters for the presets' standard sites (as in the simulator's documentation), R1.. beyond four.
fn radar_name(index: usize, count: usize) -> String {
    if count <= 4 {
        char::from(b'A' + index as u8).to_string()
    } else {
        format!("R{}", index + 1)
    }
}

fn emit<const R: usize, const F: usize, const S: usize>(
    args: &SimulateArgs,
    scenario: &Scenario<R, F, S>,
) -> Result<Truth, String> {
    let mut scenario = scenario.clone();
    for radar in scenario.radars_mut() {
        radar.false_plots_per_scan = args.false_plots_per_scan;
    }
    let radar_count = scenario.radars().len();
    if radar_count > 255 {
        return Err("more than 255 radars".into());
    }
    let sources: Vec<DataSource> = (0..radar_count)
        .map(|index| DataSource {
            sac: args.sac,
            sic: index as u8 + 1,
        })
        .collect();

    let mut outputs = Outputs::open(args)?;
    if let Some(path) = &args.config {
        write_text(path, &config_text(args, &scenario, &sources))?;
    }

    let mut packer = Packer::new(&scenario, &sources, !args.no_north_markers);
    let mut pacer = Pacer::new(if args.fast { None } else { Some(args.speed) });
    let mut failure: Option<String> = None;
    let mut per_radar = vec![0usize; radar_count];
    let mut first_time: Option<f64> = None;
    let mut last_time: Option<f64> = None;
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(args.seed);
    let summary = scenario
        .run(&mut rng, |plot| {
            if failure.is_some() {
                return;
            }
            per_radar[usize::from(plot.plot.radar)] += 1;
            first_time.get_or_insert(plot.plot.time_s);
            last_time = Some(plot.plot.time_s);
            let result = packer.plot(&plot, &mut |packet| {
                pacer.wait_for(packet.time_s);
                outputs.write(&packet)
            });
            if let Err(e) = result {
                failure = Some(e);
            }
        })
        .map_err(|e| format!("scenario: {e}"))?;
    if let Some(e) = failure {
        return Err(e);
    }
    packer.flush(&mut |packet| outputs.write(&packet))?;
    outputs.finish()?;

    let truth = Truth {
        scenario: format!("{:?}", args.scenario).to_lowercase(),
        seed: args.seed,
        aircraft: scenario.flights().len(),
        plots: summary.plots,
        false_plots: summary.false_plots,
        north_markers: packer.north_markers,
        start_tod_s: first_time,
        end_tod_s: last_time,
        radars: scenario
            .radars()
            .iter()
            .zip(&sources)
            .zip(&per_radar)
            .enumerate()
            .map(|(index, ((radar, source), &plots))| TruthRadar {
                name: radar_name(index, radar_count),
                sac: source.sac,
                sic: source.sic,
                latitude_deg: radar.site.latitude_deg(),
                longitude_deg: radar.site.longitude_deg(),
                height_m: radar.site.height_m,
                rotation_period_s: radar.rotation_period_s,
                azimuth_bias_deg: radar.errors.azimuth_bias_rad.to_degrees(),
                range_sigma_m: radar.sigma_range_m,
                azimuth_sigma_deg: radar.sigma_azimuth_rad.to_degrees(),
                plots,
            })
            .collect(),
    };
    if let Some(path) = &args.truth {
        let text = serde_json::to_string_pretty(&truth).map_err(|e| format!("truth: {e}"))?;
        write_text(path, &(text + "\n"))?;
    }
    Ok(truth)
}

fn write_text(path: &Path, text: &str) -> Result<(), String> {
    std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))
}

/// TOML for `azbias run`/`estimate`: the scenario's radars and a feed matching the output.
fn config_text<const R: usize, const F: usize, const S: usize>(
    args: &SimulateArgs,
    scenario: &Scenario<R, F, S>,
    sources: &[DataSource],
) -> String {
    let mut text = format!(
        "# Written by `azbias simulate --scenario {:?} --seed {}`: the simulated radars and a matching feed.\n",
        args.scenario, args.seed
    )
    .to_lowercase();
    let count = scenario.radars().len();
    for (index, (radar, source)) in scenario.radars().iter().zip(sources).enumerate() {
        let _ = write!(
            text,
            "\n[[radar]]\nname = \"{}\"\nsac = {}\nsic = {}\nlatitude_deg = {:?}\nlongitude_deg = {:?}\nheight_m = {:?}\n\
             range_sigma_m = {:?}\nazimuth_sigma_deg = {:?}\n",
            radar_name(index, count),
            source.sac,
            source.sic,
            radar.site.latitude_deg(),
            radar.site.longitude_deg(),
            radar.site.height_m,
            radar.sigma_range_m.max(1.0),
            // A noiseless scenario still needs a positive sigma to weigh plots by.
            radar.sigma_azimuth_rad.to_degrees().max(0.001),
        );
    }
    if let Some(address) = args.config_feed_address.or(args.udp) {
        let _ = write!(text, "\n[[feed]]\nkind = \"udp\"\n");
        match address.ip() {
            group if group.is_multicast() => {
                let any: IpAddr = if group.is_ipv4() {
                    [0, 0, 0, 0].into()
                } else {
                    [0u16; 8].into()
                };
                let _ = writeln!(
                    text,
                    "address = \"{}\"\ngroup = \"{group}\"",
                    SocketAddr::new(any, address.port())
                );
            }
            _ => {
                let _ = writeln!(text, "address = \"{address}\"");
            }
        }
    }
    if let Some(path) = args.config_feed_path.as_ref().or(args.serial.as_ref()) {
        let _ = write!(
            text,
            "\n[[feed]]\nkind = \"serial\"\npath = {}\nbaud = {}\nframing = \"{}\"\n",
            toml_string(&path.to_string_lossy()),
            args.baud,
            args.framing
        );
    }
    let _ = write!(
        text,
        "\n[estimator]\nwindow_s = {:?}\nperiod_s = {:?}\n\n[report]\npath = {}\n",
        args.config_window_s,
        args.config_period_s,
        toml_string(&args.config_report)
    );
    if let Some(path) = &args.config_checkpoint {
        let _ = write!(
            text,
            "\n[checkpoint]\npath = {}\n",
            toml_string(&path.to_string_lossy())
        );
    }
    text
}

/// A TOML basic string.
fn toml_string(value: &str) -> String {
    let mut quoted = String::from("\"");
    for c in value.chars() {
        match c {
            '"' => quoted.push_str("\\\""),
            '\\' => quoted.push_str("\\\\"),
            c if c.is_control() => {
                let _ = write!(quoted, "\\u{:04X}", u32::from(c));
            }
            c => quoted.push(c),
        }
    }
    quoted.push('"');
    quoted
}

/// One unit of output: whole data blocks, at the plot time of its latest record.
struct Packet<'a> {
    time_s: f64,
    blocks: &'a [u8],
}

/// Gathers records into per-radar blocks and blocks into packets.
struct Packer<'s> {
    sources: &'s [DataSource],
    radars: Vec<SimRadar>,
    /// Pending CAT048 records per radar.
    pending: Vec<Vec<cat048::Repr<'static>>>,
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
    fn new<const R: usize, const F: usize, const S: usize>(
        scenario: &Scenario<R, F, S>,
        sources: &'s [DataSource],
        north_markers: bool,
    ) -> Self {
        let count = scenario.radars().len();
        Packer {
            sources,
            radars: scenario.radars().to_vec(),
            pending: vec![Vec::new(); count],
            markers: Vec::new(),
            next_north: vec![None; count],
            opened_s: None,
            latest_s: f64::NEG_INFINITY,
            bytes: Vec::new(),
            markers_on: north_markers,
            north_markers: 0,
        }
    }

    /// The first north crossing of the radar's antenna at or after `time_s`.
    fn north_after(radar: &SimRadar, time_s: f64) -> f64 {
        let turns = radar.initial_azimuth_rad / core::f64::consts::TAU + time_s / radar.rotation_period_s;
        (turns.ceil() - radar.initial_azimuth_rad / core::f64::consts::TAU) * radar.rotation_period_s
    }

    fn plot(
        &mut self,
        simulated: &SimPlot,
        write: &mut dyn FnMut(Packet<'_>) -> Result<(), String>,
    ) -> Result<(), String> {
        let time_s = simulated.plot.time_s;
        if self.opened_s.is_some_and(|opened| time_s - opened >= FLUSH_S) {
            self.flush(write)?;
        }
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
        self.pending[r].push(record(self.sources[r], simulated)?);
        self.opened_s.get_or_insert(time_s);
        self.latest_s = self.latest_s.max(time_s);
        if self.pending[r].len() >= MAX_RECORDS_PER_BLOCK {
            self.flush(write)?;
        }
        Ok(())
    }

    fn flush(&mut self, write: &mut dyn FnMut(Packet<'_>) -> Result<(), String>) -> Result<(), String> {
        self.bytes.clear();
        let mut buffer = [0u8; BLOCK_BUFFER];
        let encode = |e| format!("encoding: {e}");
        for (r, time_s) in self.markers.drain(..) {
            let marker = cat034::Repr {
                data_source: Some(self.sources[r]),
                message_type: Some(cat034::MessageType::NORTH_MARKER),
                time_of_day: Some(time_of_day(time_s)?),
                rotation_period: Some(RotationPeriod((self.radars[r].rotation_period_s * 128.0).round() as u16)),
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

fn time_of_day(time_s: f64) -> Result<TimeOfDay, String> {
    TimeOfDay::from_seconds(time_s.rem_euclid(SECONDS_PER_DAY)).map_err(|e| format!("time of day {time_s}: {e}"))
}

/// The CAT048 record of one simulated plot.
fn record(source: DataSource, simulated: &SimPlot) -> Result<cat048::Repr<'static>, String> {
    let plot = &simulated.plot;
    let bad = |what: &str| {
        let what = what.to_owned();
        move |e| format!("plot at {} s: {what}: {e}", plot.time_s)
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

/// Paces packets by plot time: packet at plot time `t` goes out at `start + (t - t0) / speed`.
struct Pacer {
    speed: Option<f64>,
    origin: Option<(f64, Instant)>,
}

impl Pacer {
    fn new(speed: Option<f64>) -> Self {
        Pacer { speed, origin: None }
    }

    fn wait_for(&mut self, time_s: f64) {
        let Some(speed) = self.speed else { return };
        let (t0, start) = *self.origin.get_or_insert((time_s, Instant::now()));
        let due = start + Duration::from_secs_f64(((time_s - t0) / speed).max(0.0));
        let now = Instant::now();
        if due > now {
            std::thread::sleep(due - now);
        }
    }
}

/// Every output the arguments asked for.
struct Outputs {
    recording: Option<(PathBuf, Recording)>,
    udp: Option<(UdpSocket, SocketAddr)>,
    serial: Option<(PathBuf, Box<dyn serialport::SerialPort>, Framing)>,
    frame: Vec<u8>,
}

enum Recording {
    Raw(BufWriter<File>),
    Pcap(pcap_file::pcap::PcapWriter<BufWriter<File>>),
}

impl Outputs {
    fn open(args: &SimulateArgs) -> Result<Self, String> {
        let recording = match &args.recording {
            None => None,
            Some(path) => {
                let format = args.recording_format.unwrap_or_else(|| {
                    match path.extension().and_then(|extension| extension.to_str()) {
                        Some("pcap") => RecordingFormat::Pcap,
                        _ => RecordingFormat::Raw,
                    }
                });
                let file = BufWriter::new(File::create(path).map_err(|e| format!("{}: {e}", path.display()))?);
                let recording = match format {
                    RecordingFormat::Raw => Recording::Raw(file),
                    RecordingFormat::Pcap => Recording::Pcap(
                        pcap_file::pcap::PcapWriter::new(file).map_err(|e| format!("{}: {e}", path.display()))?,
                    ),
                };
                Some((path.clone(), recording))
            }
        };
        let udp = match args.udp {
            None => None,
            Some(destination) => {
                let local: SocketAddr = if destination.is_ipv4() {
                    ([0, 0, 0, 0], 0).into()
                } else {
                    ([0u16; 8], 0).into()
                };
                let socket = UdpSocket::bind(local).map_err(|e| format!("udp: {e}"))?;
                if destination.ip().is_multicast() {
                    let setup = if destination.is_ipv4() {
                        socket.set_multicast_ttl_v4(1).and(socket.set_multicast_loop_v4(true))
                    } else {
                        socket.set_multicast_loop_v6(true)
                    };
                    setup.map_err(|e| format!("udp multicast: {e}"))?;
                }
                Some((socket, destination))
            }
        };
        let serial = match &args.serial {
            None => None,
            Some(path) => {
                let port = serialport::new(path.to_string_lossy(), args.baud)
                    .timeout(Duration::from_secs(5))
                    .open()
                    .map_err(|e| format!("{}: {e}", path.display()))?;
                Some((path.clone(), port, args.framing))
            }
        };
        Ok(Outputs {
            recording,
            udp,
            serial,
            frame: Vec::new(),
        })
    }

    fn write(&mut self, packet: &Packet<'_>) -> Result<(), String> {
        if let Some((path, recording)) = &mut self.recording {
            let failed = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
            match recording {
                Recording::Raw(file) => file.write_all(packet.blocks).map_err(|e| failed(&e))?,
                Recording::Pcap(writer) => {
                    let frame = ethernet_frame(packet.blocks).map_err(|e| failed(&e))?;
                    let timestamp = Duration::from_secs(CAPTURE_DAY_UNIX_S)
                        + Duration::from_secs_f64(packet.time_s.rem_euclid(SECONDS_PER_DAY));
                    let packet = pcap_file::pcap::PcapPacket {
                        timestamp,
                        orig_len: frame.len() as u32,
                        data: std::borrow::Cow::Borrowed(&frame),
                    };
                    writer.write_packet(&packet).map_err(|e| failed(&e))?;
                }
            }
        }
        if let Some((socket, destination)) = &self.udp {
            socket
                .send_to(packet.blocks, *destination)
                .map_err(|e| format!("udp {destination}: {e}"))?;
        }
        if let Some((path, port, framing)) = &mut self.serial {
            let bytes = match framing {
                Framing::Raw => packet.blocks,
                Framing::Hdlc => {
                    self.frame.resize(hdlc::max_encoded_len(packet.blocks.len()), 0);
                    let len = hdlc::encode_frame(packet.blocks, &mut self.frame).map_err(|e| format!("hdlc: {e}"))?;
                    &self.frame[..len]
                }
            };
            port.write_all(bytes).map_err(|e| format!("{}: {e}", path.display()))?;
        }
        Ok(())
    }

    fn finish(self) -> Result<(), String> {
        if let Some((path, recording)) = self.recording {
            let flushed = match recording {
                Recording::Raw(mut file) => file.flush(),
                Recording::Pcap(writer) => writer.into_writer().flush(),
            };
            flushed.map_err(|e| format!("{}: {e}", path.display()))?;
        }
        if let Some((path, mut port, _)) = self.serial {
            port.flush().map_err(|e| format!("{}: {e}", path.display()))?;
        }
        Ok(())
    }
}

/// An Ethernet/IPv4/UDP frame carrying `payload` to port 8600 of a multicast group.
fn ethernet_frame(payload: &[u8]) -> io::Result<Vec<u8>> {
    let builder = etherparse::PacketBuilder::ethernet2([2, 0, 0, 0, 0, 1], [1, 0, 0x5e, 1, 1, 1])
        .ipv4([10, 0, 0, 1], [239, 1, 1, 1], 16)
        .udp(PCAP_SOURCE_PORT, PCAP_DESTINATION_PORT);
    let mut frame = Vec::with_capacity(builder.size(payload.len()));
    builder
        .write(&mut frame, payload)
        .map_err(|e| io::Error::new(io::ErrorKind::InvalidData, e.to_string()))?;
    Ok(frame)
}

/// Capacities of the busy scenario.
pub type BusyScenario = Scenario<8, 60, 3>;

/// Eight radars around Yekaterinburg (the four standard sites and four more) and 60 aircraft over one hour from
/// 10:00: each flies 10 to 25 minutes at 6 to 12 km and 180 to 250 m/s, straight, a turn of up to 120 degrees,
/// straight again, from a start drawn from `seed`; two in three have a Mode S address, all a Mode-3/A code.
pub fn busy(seed: u64) -> Result<BusyScenario, SimError> {
    const SITES: [(f64, f64, f64, f64); 8] = [
        (56.745, 60.800, 280.0, 4.8),
        (57.250, 60.250, 300.0, 6.0),
        (56.000, 61.100, 320.0, 10.0),
        (56.500, 62.000, 260.0, 8.0),
        (57.300, 61.600, 290.0, 5.0),
        (56.200, 60.000, 310.0, 12.0),
        (57.700, 60.900, 270.0, 4.0),
        (55.900, 62.400, 250.0, 6.5),
    ];
    const BIASES_DEG: [f64; 8] = [0.30, -0.20, 0.15, -0.10, 0.25, -0.05, 0.10, -0.30];
    let mut scenario = BusyScenario::new();
    scenario.weather_offset_m = 120.0;
    for (index, &(latitude, longitude, height, period)) in SITES.iter().enumerate() {
        scenario.add_radar(SimRadar {
            initial_azimuth_rad: index as f64 * 0.8,
            errors: azbias_core::radar::RadarErrors {
                azimuth_bias_rad: BIASES_DEG[index].to_radians(),
                ..Default::default()
            },
            ..SimRadar::new(Geodetic::from_degrees(latitude, longitude, height), period)
        })?;
    }
    // The flights' own stream, apart from the noise's.
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed ^ 0xb05e_5eed);
    let mut uniform = |low: f64, high: f64| low + (high - low) * (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
    for index in 0..60u32 {
        let start_s = 36_000.0 + uniform(0.0, 2400.0);
        let duration_s = uniform(600.0, 1500.0);
        let state = FlightState {
            time_s: start_s,
            position: Geodetic::from_degrees(uniform(56.0, 57.5), uniform(60.0, 62.2), uniform(6000.0, 12_000.0)),
            heading_rad: uniform(0.0, 360.0).to_radians(),
            speed_mps: uniform(180.0, 250.0),
            vertical_rate_mps: 0.0,
        };
        let address = (index % 3 != 2).then_some(0x155F00 + index);
        let mut flight = Flight::new(state).with_identity(address, Some(0o2000 + index as u16));
        let turn_deg = uniform(-120.0, 120.0);
        let first_s = duration_s * uniform(0.3, 0.6);
        let turn_s = turn_deg.abs() / 1.5;
        flight
            .straight(first_s)?
            .turn(turn_deg.to_radians(), 1.5f64.to_radians())?
            .straight((duration_s - first_s - turn_s).max(60.0))?;
        scenario.add_flight(flight)?;
    }
    Ok(scenario)
}
