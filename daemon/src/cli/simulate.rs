//! `azbias simulate`: the core's seeded simulator as a radar feed.
//!
//! The chosen scenario's plots are encoded as CAT048 target reports (I048/010 SAC/SIC, 140 time of day, 020
//! descriptor, 040 measured polar position, 070 Mode-3/A, 090 flight level, 220 Mode S address, 240 callsign, 161
//! track number) with one CAT034 north marker per antenna revolution, packed as a multiplexer would (every
//! [`FLUSH_S`](crate::recording::multiplex::FLUSH_S) of plot time, or when a block is full, the blocks of all radars with pending records go out
//! together as one datagram, one HDLC frame, one pcap packet), and written to any of: a recording (raw `.ast` or
//! pcap), a UDP destination (unicast or multicast), a serial port (HDLC or raw framing). A live output (UDP,
//! serial) is paced by the plots' time of day divided by `--speed`, or as fast as possible with `--fast`; a
//! recording alone is written as fast as possible.
//!
//! With `--adsb`, an ADS-B ground station (SAC/SIC `--sac`/`--adsb-sic`) hears the aircraft that have a Mode S
//! address (`--adsb-equipped-fraction` of them) every `--adsb-period-s`, with the given noise and a fraction of
//! bad reports; its CAT021 reports (I021/010, 040, 161, 071, 131, 080, 140, 090, 210) go out in the same payloads
//! as the radars' plots, and the configuration gets its `[[reference]]`.
//!
//! Beside the feed it writes the truth (each radar's site and errors under the report's keys, as JSON) and a configuration for
//! `azbias run`/`estimate` that names the same radars and a feed matching the output, so a scenario can be run
//! end to end with nothing else to set up. The configuration is built as the checked [`Config`] and written by
//! [`Config::to_toml`], so it is the format the parser reads, whatever the paths or names hold.

use std::io::Write;
use std::net::{IpAddr, SocketAddr, UdpSocket};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

use azbias_core::asterix::DataSource;
use azbias_core::framing::hdlc;
use azbias_core::sim::adsb::AdsbStation;
use azbias_core::sim::{BusyScenario, DayScenario, Scenario, SimError, TestOptions};
use rand_core::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

use crate::associate::AssociationConfig;
use crate::config::{CheckpointConfig, Config, ReportConfig, DEFAULT_CHECKPOINT_INTERVAL_S};
use crate::feed::{FeedSpec, Framing};
use crate::recording::multiplex::{Packer, Packet};
use crate::recording::write::{RecordingWriter, WriteFormat};
use crate::station::{
    EstimatorConfig, RadarConfig, ReferenceConfig, ReferenceKind, StationConfig, DEFAULT_MIN_NACP, DEFAULT_MIN_NIC,
};

mod output;
mod truth;
use self::output::{Outputs, Pacer};
use self::truth::{truth, Played, Truth, TruthAdsb};

/// Mixed into the seed of the ADS-B station's noise, so that adding a station leaves the radars' plots as they were.
const ADSB_SEED: u64 = 0xad5b_0021;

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
    /// 8 radars, 300 aircraft over 24 hours (rush hours, some sharing codes 7000 and 2000), drawn from the seed.
    Day,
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
    /// Emit only from this time of day (s): a part of a long scenario, such as the day's rush hour.
    #[arg(long)]
    start_s: Option<f64>,
    /// Emit only up to this time of day (s).
    #[arg(long)]
    end_s: Option<f64>,
    /// Write a recording here.
    #[arg(long)]
    recording: Option<PathBuf>,
    /// Recording format; by default pcap for a `.pcap` name, raw otherwise.
    #[arg(long, value_enum)]
    recording_format: Option<WriteFormat>,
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
    /// Playback speed of the live outputs (`--udp`, `--serial`): plot time runs this many times faster than wall
    /// time. A recording alone is written as fast as possible: its times are the plots' own.
    #[arg(long, default_value_t = 1.0)]
    speed: f64,
    /// As fast as possible (no pacing), the live outputs too.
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
    #[command(flatten)]
    adsb: AdsbArgs,
}

/// The ADS-B ground station of `azbias simulate --adsb`.
#[derive(Debug, clap::Args)]
struct AdsbArgs {
    /// Add an ADS-B ground station: CAT021 reports of the equipped aircraft, and a `[[reference]]` for it.
    #[arg(long)]
    adsb: bool,
    /// SIC of the ADS-B station (its SAC is `--sac`).
    #[arg(long, default_value_t = 200)]
    adsb_sic: u8,
    /// Fraction of the aircraft with a Mode S address that broadcast ADS-B (chosen by address).
    #[arg(long, default_value_t = 1.0)]
    adsb_equipped_fraction: f64,
    /// Interval between two reports of one aircraft (s).
    #[arg(long, default_value_t = 1.0)]
    adsb_period_s: f64,
    /// Position noise, 1-sigma per horizontal axis (m).
    #[arg(long, default_value_t = 10.0)]
    adsb_horizontal_sigma_m: f64,
    /// Geometric height noise, 1-sigma (m).
    #[arg(long, default_value_t = 15.0)]
    adsb_vertical_sigma_m: f64,
    /// Fraction of reports with a wrong position (a faulty position source), moved by `--adsb-bad-offset-m`.
    #[arg(long, default_value_t = 0.0)]
    adsb_bad_fraction: f64,
    /// How far a bad report is from the truth, horizontally (m).
    #[arg(long, default_value_t = 2000.0)]
    adsb_bad_offset_m: f64,
}

impl AdsbArgs {
    /// The station, if `--adsb` was given.
    fn station(&self) -> Option<AdsbStation> {
        self.adsb.then(|| AdsbStation {
            period_s: self.adsb_period_s,
            equipped_fraction: self.adsb_equipped_fraction,
            horizontal_sigma_m: self.adsb_horizontal_sigma_m,
            vertical_sigma_m: self.adsb_vertical_sigma_m,
            bad_fraction: self.adsb_bad_fraction,
            bad_offset_m: self.adsb_bad_offset_m,
            ..AdsbStation::default()
        })
    }
}

/// Stack for a simulation: scenarios are fixed-capacity values, megabytes for the day preset's 300 flights, built
/// and copied on the stack.
const SIMULATION_STACK_BYTES: usize = 64 << 20;

pub fn run(args: &SimulateArgs) -> ExitCode {
    let simulated = std::thread::scope(|scope| {
        std::thread::Builder::new()
            .stack_size(SIMULATION_STACK_BYTES)
            .spawn_scoped(scope, || simulate(args))
            .map_err(|e| format!("cannot start the simulation: {e}"))?
            .join()
            .unwrap_or_else(|_| Err("the simulation panicked".into()))
    });
    match simulated {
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
            if let Some(adsb) = &truth.adsb {
                eprintln!(
                    "azbias simulate: ADS-B SAC/SIC {}/{}: {} reports ({} bad) of {} equipped aircraft",
                    adsb.sac, adsb.sic, adsb.reports, adsb.bad_reports, adsb.equipped_aircraft
                );
            }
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
        Preset::Busy => emit(args, &BusyScenario::busy(args.seed).map_err(sim)?),
        Preset::Day => emit(args, &DayScenario::day(args.seed).map_err(sim)?),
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

/// The radars' data sources: SAC `sac`, SIC 1, 2, ... in scenario order (at most 255 radars).
fn radar_sources(sac: u8, count: usize) -> Vec<DataSource> {
    (0..count)
        .map(|index| DataSource {
            sac,
            sic: index as u8 + 1,
        })
        .collect()
}

fn emit<const R: usize, const F: usize, const S: usize>(
    args: &SimulateArgs,
    scenario: &Scenario<R, F, S>,
) -> Result<Truth, String> {
    let mut scenario = scenario.clone();
    for radar in scenario.radars_mut() {
        radar.false_plots_per_scan = args.false_plots_per_scan;
    }
    let (start_s, end_s) = (
        args.start_s.unwrap_or(f64::NEG_INFINITY),
        args.end_s.unwrap_or(f64::INFINITY),
    );
    if start_s.is_nan() || end_s.is_nan() || start_s >= end_s {
        return Err(format!(
            "empty span ({}): --start-s must be before --end-s",
            span_options(args)
        ));
    }
    scenario.start_s = scenario.start_s.max(start_s);
    scenario.end_s = scenario.end_s.min(end_s);
    let radar_count = scenario.radars().len();
    if radar_count > 255 {
        return Err("more than 255 radars".into());
    }
    let sources = radar_sources(args.sac, radar_count);

    let mut outputs = Outputs::open(args)?;
    if let Some(path) = &args.config {
        write_text(path, &config_file(args, &simulated_config(args, &scenario, &sources))?)?;
    }

    let adsb_source = DataSource {
        sac: args.sac,
        sic: args.adsb.adsb_sic,
    };
    let station = args.adsb.station();
    if station.is_some() && sources.contains(&adsb_source) {
        return Err(format!(
            "--adsb-sic {} is the SIC of a radar; radars are SIC 1 to {radar_count}",
            adsb_source.sic
        ));
    }
    // The station's reports, in time order, to be interleaved with the radars' plots as they come.
    let mut adsb_reports = Vec::new();
    if let Some(station) = &station {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(args.seed ^ ADSB_SEED);
        scenario
            .run_adsb(station, &mut rng, |report| adsb_reports.push(report))
            .map_err(|e| format!("ADS-B: {e}"))?;
    }

    let mut packer =
        Packer::new(&scenario, &sources, !args.no_north_markers).with_adsb(adsb_source, adsb_reports.iter().copied());
    let mut pacer = Pacer::new(pacing(args));
    let mut failure: Option<String> = None;
    let mut per_radar = vec![0usize; radar_count];
    let mut seen = vec![false; scenario.flights().len()];
    let mut first_time: Option<f64> = None;
    let mut last_time: Option<f64> = None;
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(args.seed);
    let summary = scenario
        .run(&mut rng, |plot| {
            if failure.is_some() {
                return;
            }
            per_radar[usize::from(plot.plot.radar)] += 1;
            if let Some(aircraft) = plot.aircraft {
                seen[aircraft] = true;
            }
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
    if summary.plots == 0 && (args.start_s.is_some() || args.end_s.is_some()) {
        return Err(format!("no plot of the scenario falls within {}", span_options(args)));
    }
    packer.finish(&mut |packet| outputs.write(&packet))?;
    outputs.finish()?;

    let played = Played {
        aircraft: seen.iter().filter(|seen| **seen).count(),
        plots: summary.plots,
        false_plots: summary.false_plots,
        north_markers: packer.north_markers(),
        per_radar,
        start_tod_s: first_time,
        end_tod_s: last_time,
    };
    let mut truth = truth(args, &scenario, &sources, &played);
    truth.adsb = station.map(|station| TruthAdsb {
        sac: adsb_source.sac,
        sic: adsb_source.sic,
        period_s: station.period_s,
        equipped_fraction: station.equipped_fraction,
        horizontal_sigma_m: station.horizontal_sigma_m,
        vertical_sigma_m: station.vertical_sigma_m,
        nic: station.nic,
        nacp: station.nacp,
        reports: adsb_reports.len(),
        bad_reports: adsb_reports.iter().filter(|report| report.bad).count(),
        equipped_aircraft: scenario
            .flights()
            .iter()
            .zip(&seen)
            .filter(|(flight, seen)| **seen && flight.mode_s_address.is_some_and(|address| station.equips(address)))
            .count(),
    });
    if let Some(path) = &args.truth {
        let text = serde_json::to_string_pretty(&truth).map_err(|e| format!("truth: {e}"))?;
        write_text(path, &(text + "\n"))?;
    }
    Ok(truth)
}

/// How many times faster than wall time plot time runs, or `None` for as fast as possible: only a live output
/// is paced, since a recording keeps the plots' own times however fast it is written.
fn pacing(args: &SimulateArgs) -> Option<f64> {
    let live = args.udp.is_some() || args.serial.is_some();
    (live && !args.fast).then_some(args.speed)
}

/// The span options as given, for messages and the configuration's header.
fn span_options(args: &SimulateArgs) -> String {
    let given = [("--start-s", args.start_s), ("--end-s", args.end_s)];
    let given: Vec<String> = given
        .iter()
        .filter_map(|(option, value)| value.map(|value| format!("{option} {value}")))
        .collect();
    given.join(" ")
}

fn write_text(path: &Path, text: &str) -> Result<(), String> {
    std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))
}

/// The configuration for `azbias run`/`estimate`: the scenario's radars (and ADS-B station), a feed matching the
/// output, and the `--config-*` settings.
fn simulated_config<const R: usize, const F: usize, const S: usize>(
    args: &SimulateArgs,
    scenario: &Scenario<R, F, S>,
    sources: &[DataSource],
) -> Config {
    let count = scenario.radars().len();
    let radars = scenario
        .radars()
        .iter()
        .zip(sources)
        .enumerate()
        .map(|(index, (radar, source))| RadarConfig {
            name: radar_name(index, count),
            sac: source.sac,
            sic: source.sic,
            latitude_deg: radar.site.latitude_deg(),
            longitude_deg: radar.site.longitude_deg(),
            height_m: radar.site.height_m,
            // A noiseless scenario still needs positive sigmas to weigh plots by.
            range_sigma_m: radar.sigma_range_m.max(1.0),
            azimuth_sigma_deg: radar.sigma_azimuth_rad.to_degrees().max(0.001),
            terms: None,
        })
        .collect();
    // The configured sigmas may not be zero; a noiseless station is still weighed as a precise one.
    let references = args
        .adsb
        .station()
        .map(|station| ReferenceConfig {
            name: "ADS-B".to_owned(),
            kind: ReferenceKind::Adsb,
            sac: args.sac,
            sic: args.adsb.adsb_sic,
            horizontal_sigma_m: station.horizontal_sigma_m.max(1.0),
            vertical_sigma_m: station.vertical_sigma_m.max(1.0),
            min_nic: DEFAULT_MIN_NIC,
            min_nacp: DEFAULT_MIN_NACP,
        })
        .into_iter()
        .collect();
    let udp = args.config_feed_address.or(args.udp).map(|address| {
        let (bind, group) = match address.ip() {
            group if group.is_multicast() => {
                let any: IpAddr = if group.is_ipv4() {
                    [0, 0, 0, 0].into()
                } else {
                    [0u16; 8].into()
                };
                (SocketAddr::new(any, address.port()), Some(group))
            }
            _ => (address, None),
        };
        FeedSpec::Udp {
            name: None,
            bind,
            group,
            interface: None,
        }
    });
    let serial = args
        .config_feed_path
        .as_ref()
        .or(args.serial.as_ref())
        .map(|path| FeedSpec::Serial {
            name: None,
            path: path.clone(),
            baud: args.baud,
            framing: args.framing,
        });
    Config {
        path: args.config.clone().unwrap_or_default(),
        station: StationConfig {
            radars,
            references,
            estimator: EstimatorConfig {
                window_s: args.config_window_s,
                period_s: args.config_period_s,
                ..EstimatorConfig::default()
            },
            association: AssociationConfig::default(),
        },
        feeds: udp.into_iter().chain(serial).collect(),
        report: ReportConfig {
            path: args.config_report.clone(),
        },
        checkpoint: args.config_checkpoint.clone().map(|path| CheckpointConfig {
            path,
            interval_s: DEFAULT_CHECKPOINT_INTERVAL_S,
        }),
        metrics: None,
    }
}

/// [`simulated_config`] as the file `azbias simulate --config` writes, with a line saying where it came from.
fn config_file(args: &SimulateArgs, config: &Config) -> Result<String, String> {
    let scenario = format!("{:?}", args.scenario).to_lowercase();
    let span = if args.start_s.is_some() || args.end_s.is_some() {
        format!(" {}", span_options(args))
    } else {
        String::new()
    };
    let header = format!(
        "# Written by `azbias simulate --scenario {scenario} --seed {}{span}`: the simulated radars and a matching \
         feed.\n\n",
        args.seed
    );
    let tables = config.to_toml().map_err(|e| format!("configuration: {e}"))?;
    Ok(header + &tables)
}

#[cfg(test)]
mod tests;
