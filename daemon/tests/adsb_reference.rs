//! ADS-B as a position reference, through the station: simulated radars and an ADS-B ground station, their plots
//! and reports encoded as CAT048 and CAT021 and packed into payloads as `azbias simulate` packs them
//! (`recording::multiplex`), ingested by a station configured with the radars and a `[[reference]]`, solved.
//!
//! - One radar and ADS-B: every term of the radar within 3 of its reported sigmas of the truth (without the
//!   reference the same radar is `no_data`).
//! - Four radars, ADS-B, and aircraft without ADS-B (Mode-3/A only) in one problem: every term of every radar.
//! - 1 % bad ADS-B reports: each one in the solve is an outlier, and the estimates move well inside a sigma (half
//!   of one).
//! - The same recording without `[[reference]]`: radar-only estimates, time-bias gauge `mean_zero`, the CAT021
//!   reports counted as an unknown source.
//! - Screening: reports below the NIC/NACp floors, without height or address, or from an unknown SAC/SIC are
//!   dropped and counted, each under its own counter.
//! - `azbias simulate --adsb` and `azbias estimate` end to end.
//!
//! Tolerances are the reported sigmas; the truth is the simulator's.

// The live tests' helpers; this one runs `azbias simulate` with them and leaves the daemon ones unused.
#[allow(dead_code)]
mod live;

use std::path::PathBuf;
use std::process::Command;

use azbias::config::Config;
use azbias::recording::multiplex::Packer;
use azbias::recording::write;
use azbias::report::{Report, Status};
use azbias::station::{
    Now, RadarConfig, ReferenceConfig, ReferenceKind, Source, Station, DEFAULT_MIN_NACP, DEFAULT_MIN_NIC,
};
use azbias_core::asterix::{cat021, BlockWriter, DataSource};
use azbias_core::radar::Term;
use azbias_core::sim::adsb::{AdsbReport, AdsbStation};
use azbias_core::sim::{Scenario, TestOptions};
use rand_core::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use serde_json::Value;

type Mixed = Scenario<4, 16, 8>;

const SAC: u8 = 7;
const ADSB: DataSource = DataSource { sac: SAC, sic: 200 };
/// The ADS-B station's noise seed is the radars' plus this.
const ADSB_SEED_OFFSET: u64 = 1_000_000;

/// The mixed scenario (straight legs, turns, a take-off, a landing; one aircraft without Mode S) over the first
/// `radars` standard sites, every error term of the model on each.
fn mixed(radars: usize) -> Mixed {
    Scenario::mixed(
        &TestOptions {
            radars,
            ..TestOptions::default()
        },
        4,
    )
    .expect("mixed scenario")
}

fn station(bad_fraction: f64) -> AdsbStation {
    AdsbStation {
        bad_fraction,
        ..AdsbStation::default()
    }
}

fn adsb_reports(scenario: &Mixed, seed: u64, station: &AdsbStation) -> Vec<AdsbReport> {
    let mut reports = Vec::new();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed + ADSB_SEED_OFFSET);
    scenario
        .run_adsb(station, &mut rng, |report| reports.push(report))
        .expect("ADS-B runs");
    reports
}

/// The scenario's plots (and the station's reports) as payloads, packed as a multiplexer packs them.
fn payloads(scenario: &Mixed, seed: u64, station: Option<&AdsbStation>) -> Vec<Vec<u8>> {
    let sources: Vec<DataSource> = (0..scenario.radars().len())
        .map(|r| DataSource {
            sac: SAC,
            sic: r as u8 + 1,
        })
        .collect();
    let reports = station.map_or_else(Vec::new, |station| adsb_reports(scenario, seed, station));
    let mut packer = Packer::new(scenario, &sources, true).with_adsb(ADSB, reports);
    let mut payloads = Vec::new();
    let mut collect = |packet: azbias::recording::multiplex::Packet<'_>| {
        payloads.push(packet.blocks.to_vec());
        Ok(())
    };
    let mut failure = None;
    let _summary = scenario
        .run(&mut Xoshiro256PlusPlus::seed_from_u64(seed), |plot| {
            if let Err(e) = packer.plot(&plot, &mut collect) {
                failure = Some(e);
            }
        })
        .expect("scenario runs");
    assert_eq!(failure, None);
    packer.finish(&mut collect).expect("packs");
    payloads
}

/// A configuration naming the scenario's radars (their simulated sigmas) and, with `reference`, the station;
/// its tables written from the configuration's own types.
fn config_text(scenario: &Mixed, reference: Option<&AdsbStation>) -> String {
    let mut text = String::new();
    for (r, radar) in scenario.radars().iter().enumerate() {
        let radar = RadarConfig {
            name: format!("R{}", r + 1),
            sac: SAC,
            sic: r as u8 + 1,
            latitude_deg: radar.site.latitude_deg(),
            longitude_deg: radar.site.longitude_deg(),
            height_m: radar.site.height_m,
            range_sigma_m: radar.sigma_range_m,
            azimuth_sigma_deg: radar.sigma_azimuth_rad.to_degrees(),
            terms: None,
        };
        text += &table("radar", &radar);
    }
    if let Some(station) = reference {
        let reference = ReferenceConfig {
            name: "ADS-B".to_owned(),
            kind: ReferenceKind::Adsb,
            sac: ADSB.sac,
            sic: ADSB.sic,
            horizontal_sigma_m: station.horizontal_sigma_m,
            vertical_sigma_m: station.vertical_sigma_m,
            min_nic: DEFAULT_MIN_NIC,
            min_nacp: DEFAULT_MIN_NACP,
        };
        text += &table("reference", &reference);
    }
    // One window over the whole simulation.
    text + "[estimator]\nwindow_s = 100000\nperiod_s = 100000\n"
}

/// One `[[name]]` table of a configuration, as TOML: each key of the value's JSON object (scalars, which JSON
/// and TOML write alike), `null` ones left out.
fn table(name: &str, value: &impl serde::Serialize) -> String {
    let Value::Object(keys) = serde_json::to_value(value).expect("a table serialises") else {
        panic!("not a table");
    };
    let mut text = format!("[[{name}]]\n");
    for (key, value) in keys.iter().filter(|(_, value)| !value.is_null()) {
        text += &format!("{key} = {value}\n");
    }
    text + "\n"
}

/// The station's one report over all payloads, and the station.
fn estimate(config: &str, payloads: &[Vec<u8>]) -> (Report, Station) {
    let config = Config::parse(config, std::path::Path::new("adsb.toml")).unwrap_or_else(|e| panic!("{e}"));
    let mut station = Station::new(config.station);
    station.keep_solved_plots();
    for payload in payloads {
        let ingested = station.ingest(payload, Source(0));
        assert_eq!(ingested.errors, 0);
    }
    let report = station.solve_now(Now::system());
    (report, station)
}

/// A term's estimate and sigma in a radar's line, in the units of the truth (the core's, radians for angles).
fn term(line: &azbias::report::RadarReport, term: Term) -> Option<(f64, f64)> {
    let unit = |value: f64| if term.is_angle() { value.to_radians() } else { value };
    let (value, sigma) = match term {
        Term::AzimuthBias => (line.window_azimuth_bias_deg, line.window_azimuth_bias_sigma_deg),
        Term::EccentricitySin => (line.ecc_sin_deg.flatten(), line.ecc_sin_sigma_deg.flatten()),
        Term::EccentricityCos => (line.ecc_cos_deg.flatten(), line.ecc_cos_sigma_deg.flatten()),
        Term::RangeBias => (line.range_bias_m.flatten(), line.range_bias_sigma_m.flatten()),
        Term::RangeGain => (line.range_gain.flatten(), line.range_gain_sigma.flatten()),
        Term::TimeBias => (line.time_bias_s.flatten(), line.time_bias_sigma_s.flatten()),
    };
    Some((unit(value?), unit(sigma?)))
}

/// Every term of every radar determined, each within 3 of its sigmas of the truth. With `absolute_time` false
/// (gauge `mean_zero`), the time biases are compared with the truth less its mean. Returns the errors in sigmas,
/// radar by radar, term by term.
fn assert_every_term_within_three_sigma(report: &Report, scenario: &Mixed, absolute_time: bool) -> Vec<[f64; 6]> {
    let radars = scenario.radars();
    let mean_time_bias = radars.iter().map(|radar| radar.errors.time_bias_s).sum::<f64>() / radars.len() as f64;
    let mut errors = Vec::new();
    for (r, (line, radar)) in report.radars.iter().zip(radars).enumerate() {
        assert_eq!(line.status, Status::Ok, "radar {r}: {line:?}");
        assert!(line.unobservable_terms.is_empty(), "radar {r}: {line:?}");
        let mut in_sigmas = [0.0; 6];
        for t in Term::ALL {
            let (value, sigma) = term(line, t).unwrap_or_else(|| panic!("radar {r} {t:?} not determined: {line:?}"));
            let mut truth = radar.errors.get(t);
            if t == Term::TimeBias && !absolute_time {
                truth -= mean_time_bias;
            }
            let error = (value - truth) / sigma;
            eprintln!("radar {r} {t:?}: estimate {value:.6e} truth {truth:.6e} sigma {sigma:.3e}: {error:+.2} sigma");
            assert!(error.abs() < 3.0, "radar {r} {t:?}: {error:+.2} sigma");
            in_sigmas[t.index()] = error;
        }
        errors.push(in_sigmas);
    }
    errors
}

#[test]
fn one_radar_and_adsb_give_every_term_of_the_radar() {
    let scenario = mixed(1);
    let adsb = station(0.0);
    let payloads = payloads(&scenario, 11, Some(&adsb));
    let (report, station) = estimate(&config_text(&scenario, Some(&adsb)), &payloads);
    assert!(report.converged, "{report:?}");
    assert_eq!(report.time_bias_gauge.as_deref(), Some("reference"));
    assert_every_term_within_three_sigma(&report, &scenario, true);
    let reference = &report.references[0];
    assert_eq!(
        (reference.name.as_str(), reference.sac, reference.sic),
        ("ADS-B", ADSB.sac, ADSB.sic)
    );
    assert!(reference.reports > 100, "{reference:?}");
    assert_eq!(station.counters().reference_screened, 0);
    assert_eq!(station.counters().unknown_radar, 0);

    // Without the reference, one radar has no second view: nothing to solve.
    let (alone, _) = estimate(&config_text(&scenario, None), &payloads);
    assert_eq!(alone.radars[0].status, Status::NoData, "{alone:?}");
    assert!(alone.references.is_empty());
}

#[test]
fn radars_adsb_and_mode_3a_only_aircraft_in_one_problem() {
    let scenario = mixed(4);
    let without_mode_s = scenario
        .flights()
        .iter()
        .filter(|flight| flight.mode_s_address.is_none())
        .count();
    assert!(without_mode_s > 0);
    let adsb = station(0.0);
    let (report, station) = estimate(
        &config_text(&scenario, Some(&adsb)),
        &payloads(&scenario, 12, Some(&adsb)),
    );
    assert!(report.converged, "{report:?}");
    assert_eq!(report.time_bias_gauge.as_deref(), Some("reference"));
    assert_eq!(report.aircraft, scenario.flights().len(), "{report:?}");
    let solution = station.last_solution().expect("a solve");
    let reference_sensor = scenario.radars().len() as u8;
    let radar_only = solution
        .tracks
        .iter()
        .filter(|track| track.plots.iter().all(|plot| plot.radar != reference_sensor))
        .count();
    assert_eq!(
        radar_only, without_mode_s,
        "the aircraft without Mode S have no ADS-B; every other one has"
    );
    assert_every_term_within_three_sigma(&report, &scenario, true);
}

#[test]
fn bad_adsb_reports_are_outliers_and_leave_the_estimates() {
    let scenario = mixed(2);
    let seed = 13;
    let clean_station = station(0.0);
    let bad_station = station(0.01);
    let config = config_text(&scenario, Some(&clean_station));
    let (clean, _) = estimate(&config, &payloads(&scenario, seed, Some(&clean_station)));
    let (dirty, dirty_station) = estimate(&config, &payloads(&scenario, seed, Some(&bad_station)));
    assert!(clean.converged && dirty.converged, "{clean:?}\n{dirty:?}");

    // The bad reports the solve took (the station keeps an even share of each track's reports).
    let solution = dirty_station.last_solution().expect("a solve");
    let reference_sensor = scenario.radars().len() as u8;
    let solved: Vec<(u32, f64)> = solution
        .tracks
        .iter()
        .flat_map(|track| {
            let azbias::associate::TrackKey::ModeS(address) = track.key else {
                return Vec::new();
            };
            (track.plots.iter())
                .filter(|plot| plot.radar == reference_sensor)
                .map(|plot| (address, plot.time_s))
                .collect()
        })
        .collect();
    let bad_in_solve = adsb_reports(&scenario, seed, &bad_station)
        .iter()
        .filter(|report| report.bad)
        .filter(|report| {
            solved
                .iter()
                .any(|&(address, time_s)| address == report.address && (time_s - report.time_s).abs() < 1e-3)
        })
        .count();
    assert!(bad_in_solve >= 5, "only {bad_in_solve} bad reports in the solve");
    let outliers = dirty.references[0].outliers;
    assert!(
        outliers >= bad_in_solve,
        "{outliers} outliers, {bad_in_solve} bad reports in the solve"
    );
    assert!(
        outliers <= bad_in_solve + clean.references[0].outliers + 3,
        "{outliers} outliers"
    );

    // Set aside, the bad reports only take their own information with them (about 1 % of the reports); a 2 km
    // jump left to pull would move the estimates by hundreds of sigmas. Well inside a sigma: a fifth of one
    // (over seeds 13 and 20-31 the worst term moved 0.085 sigma).
    let bound = 0.2;
    for (r, (a, b)) in clean.radars.iter().zip(&dirty.radars).enumerate() {
        for t in Term::ALL {
            let ((clean_value, sigma), (dirty_value, _)) = (term(a, t).expect("clean"), term(b, t).expect("dirty"));
            let shift = (dirty_value - clean_value) / sigma;
            eprintln!("radar {r} {t:?}: moved {shift:+.3} sigma (bound {bound:.3})");
            assert!(
                shift.abs() < bound,
                "radar {r} {t:?}: moved {shift:+.3} sigma (bound {bound:.3})"
            );
        }
    }
    assert_every_term_within_three_sigma(&dirty, &scenario, true);
}

#[test]
fn without_the_reference_table_the_same_recording_is_radar_only() {
    let scenario = mixed(4);
    let adsb = station(0.0);
    let payloads = payloads(&scenario, 14, Some(&adsb));
    let (report, station) = estimate(&config_text(&scenario, None), &payloads);
    assert!(report.converged, "{report:?}");
    assert_eq!(report.time_bias_gauge.as_deref(), Some("mean_zero"));
    assert!(report.references.is_empty());
    let reports = adsb_reports(&scenario, 14, &adsb).len() as u64;
    assert_eq!(station.counters().unknown_radar, reports);
    assert_eq!(station.unknown_sources().get(&(ADSB.sac, ADSB.sic)), Some(&reports));
    assert_eq!(station.counters().reference_reports, 0);
    assert_every_term_within_three_sigma(&report, &scenario, false);
}

/// One CAT021 record as a payload.
fn cat021_payload(record: &cat021::Repr<'_>) -> Vec<u8> {
    let mut buffer = [0u8; 512];
    let mut block = BlockWriter::new(&mut buffer, cat021::CATEGORY).expect("block");
    block.push(record).expect("record fits");
    block.finish().to_vec()
}

#[test]
fn screening_drops_and_counts_each_kind_of_unusable_report() {
    let scenario = mixed(1);
    let adsb = station(0.0);
    let config = config_text(&scenario, Some(&adsb));
    let config = Config::parse(&config, std::path::Path::new("adsb.toml")).unwrap_or_else(|e| panic!("{e}"));
    let mut station = Station::new(config.station);
    station.keep_solved_plots();
    let report = adsb_reports(&scenario, 15, &adsb)[0];
    let good = write::adsb_report(ADSB, &report).expect("encodes");
    let quality = |nic: u8, nacp: Option<u8>| {
        let octets: Vec<u8> = std::iter::once(nic << 1).chain(nacp.map(|nacp| nacp << 1)).collect();
        Some(cat021::QualityIndicators(
            azbias_core::asterix::item::Extended::new(&octets).expect("octets"),
        ))
    };
    let mut expected = [0u64; 6];
    let mut send = |record: cat021::Repr<'_>, counter: usize| {
        let ingested = station.ingest(&cat021_payload(&record), Source(0));
        assert_eq!(ingested.errors, 0);
        expected[counter] += 1;
    };
    // Counters: 0 buffered, 1 screened, 2 no height, 3 no address, 4 unknown source, 5 no time.
    send(good, 0);
    send(
        cat021::Repr {
            quality_indicators: quality(6, Some(9)),
            ..good
        },
        1,
    );
    send(
        cat021::Repr {
            quality_indicators: quality(8, Some(8)),
            ..good
        },
        1,
    );
    send(
        cat021::Repr {
            quality_indicators: quality(8, None),
            ..good
        },
        1,
    );
    send(
        cat021::Repr {
            quality_indicators: None,
            ..good
        },
        1,
    );
    send(
        cat021::Repr {
            geometric_height: None,
            time_of_applicability_position: write::time_of_day(report.time_s + 1.0).ok(),
            ..good
        },
        2,
    );
    send(
        cat021::Repr {
            target_address: None,
            ..good
        },
        3,
    );
    send(
        cat021::Repr {
            data_source: Some(DataSource { sac: SAC, sic: 201 }),
            ..good
        },
        4,
    );
    send(
        cat021::Repr {
            time_of_applicability_position: None,
            time_of_reception_position: None,
            ..good
        },
        5,
    );
    // Without a time of applicability, the time of reception stands in.
    send(
        cat021::Repr {
            time_of_applicability_position: None,
            time_of_reception_position: write::time_of_day(report.time_s + 2.0).ok(),
            ..good
        },
        0,
    );
    let counters = station.counters();
    assert_eq!(
        [
            counters.reference_reports,
            counters.reference_screened,
            counters.reference_no_height,
            counters.reference_no_address,
            counters.unknown_radar,
            counters.no_time,
        ],
        expected,
        "{counters:?}"
    );
    assert_eq!(station.buffered_plots() as u64, expected[0]);
}

#[test]
fn simulate_with_adsb_and_estimate_end_to_end() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("adsb_end_to_end");
    std::fs::create_dir_all(&dir).expect("directory");
    let path = |name: &str| dir.join(name).to_string_lossy().into_owned();
    let (recording, truth, config) = (path("mixed.pcap"), path("truth.json"), path("mixed.toml"));
    live::simulate(&[
        "--scenario",
        "mixed",
        "--seed",
        "5",
        "--fast",
        "--recording",
        &recording,
        "--truth",
        &truth,
        "--config",
        &config,
        "--adsb",
        "--adsb-bad-fraction",
        "0.01",
        "--adsb-equipped-fraction",
        "0.8",
    ]);
    let truth: Value = serde_json::from_str(&std::fs::read_to_string(&truth).expect("truth")).expect("JSON");
    let adsb = &truth["adsb"];
    assert!(adsb["bad_reports"].as_u64().expect("bad reports") > 0, "{adsb}");
    let equipped = adsb["equipped_aircraft"].as_u64().expect("equipped");
    assert!(
        equipped > 0 && equipped < truth["aircraft"].as_u64().expect("aircraft"),
        "{adsb}"
    );
    let text = std::fs::read_to_string(&config).expect("config");
    assert!(
        text.contains("[[reference]]") && text.contains("kind = \"adsb\""),
        "{text}"
    );

    let output = Command::new(live::AZBIAS)
        .args(["estimate", "--config", &config, &recording])
        .output()
        .expect("azbias estimate runs");
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let report: Value = serde_json::from_slice(&output.stdout).expect("one JSON report");
    assert_eq!(report["time_bias_gauge"], "reference", "{report}");
    assert_eq!(report["references"][0]["sic"], adsb["sic"]);
    assert!(
        report["references"][0]["outliers"].as_u64().expect("outliers") > 0,
        "{report}"
    );
    assert_eq!(report["counters"]["unknown_radar"], 0);
    for (line, radar) in report["radars"]
        .as_array()
        .expect("radars")
        .iter()
        .zip(truth["radars"].as_array().expect("radars"))
    {
        assert_eq!(line["status"], "ok", "{line}");
        for (key, sigma_key) in live::TERM_KEYS {
            let value = line[key].as_f64().unwrap_or_else(|| panic!("{key}: {line}"));
            let sigma = line[sigma_key]
                .as_f64()
                .unwrap_or_else(|| panic!("{sigma_key}: {line}"));
            let error = (value - radar[key].as_f64().expect("truth")) / sigma;
            eprintln!("{} {key}: {error:+.2} sigma", line["name"]);
            assert!(error.abs() < 3.0, "{} {key}: {error:+.2} sigma", line["name"]);
        }
    }
}
