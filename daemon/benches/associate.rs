//! Association alone (`Associator::associate`) on one solve window of the daemon: the last 1 800 s of the busy
//! preset (8 radars, 60 aircraft over an hour, two in three with a Mode S address), as the station associates it
//! at every solve period.
//!
//! Two cases, the same plots:
//! - `busy_1800s`: identities as simulated (every aircraft its own code, two in three an address);
//! - `busy_1800s_shared_codes`: as radars that read no Mode S see them, every aircraft squawking 7000 or 2000
//!   (alternately): every plot is searched for by code among the aircraft that share it, and every track is a
//!   candidate for a code change.
//!
//! `cargo bench -p azbias --bench associate`

use azbias::associate::{AssociationConfig, Associator, PlotInput};
use azbias_core::radar::Radar;
use azbias_core::sim::{BusyScenario, SimPlot};
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use rand_core::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

/// The window the station solves over (s), ending at 10:50, when most of the hour's aircraft have flown.
const WINDOW_S: f64 = 1800.0;
const WINDOW_END_S: f64 = 36_000.0 + 3000.0;
const CONSPICUITY: u16 = 0o7000;
const VFR: u16 = 0o2000;

fn plot_input(plot: &SimPlot) -> PlotInput {
    PlotInput {
        radar: plot.plot.radar,
        time_s: plot.plot.time_s,
        range_m: plot.plot.range_m,
        azimuth_rad: plot.plot.azimuth_rad,
        altitude: plot.plot.altitude,
        mode_s: plot.mode_s_address,
        mode3a: plot.mode3a,
    }
}

/// The code an aircraft squawks in the shared-codes case (false plots keep theirs).
fn shared_code(plot: &SimPlot) -> Option<u16> {
    match plot.aircraft {
        Some(aircraft) if aircraft % 2 == 0 => Some(CONSPICUITY),
        Some(_) => Some(VFR),
        None => plot.mode3a,
    }
}

fn association_benchmarks(criterion: &mut Criterion) {
    let scenario = BusyScenario::busy(1).expect("busy scenario");
    let mut simulated = Vec::new();
    let summary = scenario.run(&mut Xoshiro256PlusPlus::seed_from_u64(1), |plot| {
        if (WINDOW_END_S - WINDOW_S..=WINDOW_END_S).contains(&plot.plot.time_s) {
            simulated.push(plot);
        }
    });
    let summary = summary.expect("simulation runs");
    eprintln!("busy hour: {} plots, {} in the window", summary.plots, simulated.len());
    let radars: Vec<Radar> = scenario.radars().iter().map(|radar| Radar::new(radar.site)).collect();
    let associator = Associator::new(&radars, AssociationConfig::default());
    let biases = vec![0.0; radars.len()];

    let as_simulated: Vec<PlotInput> = simulated.iter().map(plot_input).collect();
    let shared_codes: Vec<PlotInput> = simulated
        .iter()
        .map(|plot| PlotInput {
            mode_s: None,
            mode3a: shared_code(plot),
            ..plot_input(plot)
        })
        .collect();

    let mut group = criterion.benchmark_group("association");
    group.sample_size(10);
    group.throughput(Throughput::Elements(as_simulated.len() as u64));
    for (name, plots) in [
        ("busy_1800s", &as_simulated),
        ("busy_1800s_shared_codes", &shared_codes),
    ] {
        let association = associator.associate(plots, &biases);
        eprintln!(
            "{name}: {} plots, {} tracks, {} shared by radars",
            plots.len(),
            association.tracks,
            association.shared.len()
        );
        group.bench_function(name, |bench| bench.iter(|| associator.associate(plots, &biases)));
    }
    group.finish();
}

criterion_group!(benches, association_benchmarks);
criterion_main!(benches);
