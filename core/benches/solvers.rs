//! Speed of the estimation (docs/performance.md has the numbers and the targets). Every solve starts from the
//! plots-only initial estimate. Cases:
//! - `paper/*`: the paper-size problem of the Cortex-M run (4 radars, ~1 900 plots, azimuth biases only, estimated
//!   alone): one cost evaluation and one Levenberg–Marquardt solve;
//! - `paper_full/*`: the same flights with the whole error model simulated ([`STANDARD_ERRORS`]) and every term
//!   estimated, solved by Levenberg–Marquardt and by Hooke–Jeeves + random search;
//! - `traffic_4x12/*`: 4 radars, 12 aircraft over 30 minutes (~10 000 plots), whole error model;
//! - `traffic_8x60/*`: 8 radars, 60 aircraft over one hour (~150 000 plots, all of them), whole error model.
//!
//! Each solver's case runs twice: `lm_solve` and `hooke_jeeves_solve` with the two halves of the tracks in turn
//! (one core, as on the Cortex-M), `lm_solve_two_cores` and `hooke_jeeves_solve_two_cores` on rayon's pool with
//! a waiter for the solve's length (`RayonWithWaiter`, as the daemon), to the same results.
//!
//! The paper-size problems are in the Cortex-M's fixed storage (boxed: a few hundred kilobytes), the traffic
//! problems in the daemon's growable storage.

use azbias_core::geo::Geodetic;
use azbias_core::paper::{paper_problem, PaperProblem, PAPER_VERTEX_SPACING_S};
use azbias_core::problem::{Problem, ProblemConfig};
use azbias_core::scenario::build_problem;
use azbias_core::sim::{Flight, FlightState, PaperScenario, Scenario, SimRadar, STANDARD_ERRORS};
use azbias_core::solve::fork::RayonWithWaiter;
use azbias_core::solve::hooke_jeeves::{HookeJeeves, HookeJeevesConfig};
use azbias_core::solve::lm::{LevenbergMarquardt, LmConfig};
use azbias_core::solve::Estimate;
use azbias_core::storage::{Fixed, Growable, Storage};
use criterion::{criterion_group, criterion_main, Criterion};
use rand_core::{RngCore, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

/// The paper-size flights with every radar carrying the whole error model, every term estimated.
type PaperFull = Problem<4, Fixed<3, 256, 2048>>;
/// 4 radars, 12 aircraft, 30 minutes, in the daemon's storage.
type Traffic4x12 = Problem<4, Growable>;
/// 8 radars, 60 aircraft, one hour, in the daemon's storage.
type Traffic8x60 = Problem<8, Growable>;

fn paper() -> Box<PaperProblem> {
    Box::new(paper_problem(1).expect("the paper scenario fits its capacities"))
}

fn paper_full() -> Box<PaperFull> {
    let mut scenario = PaperScenario::paper_size().expect("the paper scenario fits its capacities");
    for (radar, errors) in scenario.radars_mut().iter_mut().zip(STANDARD_ERRORS) {
        radar.errors = errors;
    }
    let config = ProblemConfig {
        vertex_spacing_s: PAPER_VERTEX_SPACING_S,
        ..ProblemConfig::default()
    };
    Box::new(build_problem(&scenario, &Xoshiro256PlusPlus::seed_from_u64(1), config).expect("fits"))
}

/// Rotation periods of the simulated radars (s), real radars' 4 to 12 s.
const PERIODS_S: [f64; 8] = [4.8, 6.0, 10.0, 8.0, 5.0, 12.0, 4.0, 6.5];

/// Site of radar `index`: the first at Koltsovo (56.745 N 60.800 E), the others on a ring 70 to 100 km around
/// it, 280 m above the ellipsoid.
fn site(index: usize) -> Geodetic {
    const KOLTSOVO: (f64, f64) = (56.745, 60.800);
    const METRES_PER_DEGREE: f64 = 111_200.0;
    if index == 0 {
        return Geodetic::from_degrees(KOLTSOVO.0, KOLTSOVO.1, 280.0);
    }
    let bearing = (index as f64 * 360.0 / 7.0 + 20.0).to_radians();
    let distance_m = 70_000.0 + 10_000.0 * (index % 4) as f64;
    let latitude = KOLTSOVO.0 + distance_m * bearing.cos() / METRES_PER_DEGREE;
    let longitude = KOLTSOVO.1 + distance_m * bearing.sin() / (METRES_PER_DEGREE * latitude.to_radians().cos());
    Geodetic::from_degrees(latitude, longitude, 280.0)
}

/// `R` radars ([`site`], each with the whole error model of a standard site) and `F` aircraft
/// flying within `span_s` from 10:00: each 60 to 100 % of the span at 6 to 12 km and 180 to 250 m/s, straight,
/// a turn of up to 120 degrees at 1.5 deg/s, straight again, drawn from a fixed seed.
fn traffic<const R: usize, const F: usize>(span_s: f64) -> Scenario<R, F, 3> {
    let mut scenario = Scenario::new();
    scenario.weather_offset_m = 120.0;
    for (index, period) in PERIODS_S[..R].iter().enumerate() {
        let radar = SimRadar {
            initial_azimuth_rad: index as f64 * 0.8,
            errors: STANDARD_ERRORS[index % STANDARD_ERRORS.len()],
            ..SimRadar::new(site(index), *period)
        };
        scenario.add_radar(radar).expect("radar capacity");
    }
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(0x7aff1c);
    let mut uniform = |low: f64, high: f64| low + (high - low) * (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
    for index in 0..F {
        let duration_s = span_s * uniform(0.6, 1.0);
        let start = FlightState {
            time_s: 36_000.0 + uniform(0.0, span_s - duration_s),
            position: Geodetic::from_degrees(uniform(56.0, 57.5), uniform(60.0, 62.2), uniform(6000.0, 12_000.0)),
            heading_rad: uniform(0.0, 360.0).to_radians(),
            speed_mps: uniform(180.0, 250.0),
            vertical_rate_mps: 0.0,
        };
        let turn_deg = uniform(-120.0, 120.0);
        let before_turn_s = duration_s * uniform(0.3, 0.6);
        let turn_s = turn_deg.abs() / 1.5;
        let mut flight = Flight::new(start).with_identity(Some(0x155F00 + index as u32), None);
        flight
            .straight(before_turn_s)
            .and_then(|f| f.turn(turn_deg.to_radians(), 1.5f64.to_radians()))
            .and_then(|f| f.straight((duration_s - before_turn_s - turn_s).max(60.0)))
            .expect("segment capacity");
        scenario.add_flight(flight).expect("flight capacity");
    }
    scenario
}

fn traffic_problem<const R: usize, const F: usize>(span_s: f64) -> Problem<R, Growable> {
    let scenario = traffic::<R, F>(span_s);
    build_problem(
        &scenario,
        &Xoshiro256PlusPlus::seed_from_u64(1),
        ProblemConfig::default(),
    )
    .expect("fits")
}

fn describe<const R: usize, S: Storage>(name: &str, problem: &Problem<R, S>) {
    eprintln!(
        "{name}: {} radars, {} tracks, {} vertices, {} plots",
        problem.radars().len(),
        problem.tracks().len(),
        problem.vertex_count(),
        problem.plots().len()
    );
}

fn bench_lm<const R: usize, S: Storage>(c: &mut Criterion, name: &str, problem: &Problem<R, S>, samples: usize) {
    describe(name, problem);
    let initial = Box::new(Estimate::from_plots(problem));
    let mut estimate = initial.clone();
    let mut solver = Box::new(LevenbergMarquardt::<R, S>::new());
    let report = solver.solve(problem, &mut estimate, &LmConfig::default());
    eprintln!(
        "{name}: {:?} after {} iterations",
        report.termination, report.iterations
    );
    let mut group = c.benchmark_group(name);
    group.sample_size(samples);
    group.bench_function("lm_solve", |b| {
        b.iter(|| {
            estimate.clone_from(&initial);
            solver.solve(problem, &mut estimate, &LmConfig::default())
        })
    });
    let mut solver = Box::new(LevenbergMarquardt::<R, S>::with_fork(&RayonWithWaiter));
    group.bench_function("lm_solve_two_cores", |b| {
        b.iter(|| {
            estimate.clone_from(&initial);
            solver.solve(problem, &mut estimate, &LmConfig::default())
        })
    });
    group.finish();
}

fn paper_cost(c: &mut Criterion) {
    let problem = paper();
    let estimate = Estimate::from_plots(&*problem);
    c.bench_function("paper/cost", |b| {
        b.iter(|| problem.cost(std::hint::black_box(&estimate)))
    });
}

fn paper_lm(c: &mut Criterion) {
    bench_lm(c, "paper", &*paper(), 100);
}

fn paper_full_lm(c: &mut Criterion) {
    bench_lm(c, "paper_full", &*paper_full(), 100);
}

fn paper_full_hooke_jeeves(c: &mut Criterion) {
    let problem = paper_full();
    let initial = Estimate::from_plots(&*problem);
    let mut solver = Box::new(HookeJeeves::<4, Fixed<3, 256, 2048>>::new());
    let mut two_cores = Box::new(HookeJeeves::<4, Fixed<3, 256, 2048>>::with_fork(&RayonWithWaiter));
    let solve = |solver: &mut HookeJeeves<4, Fixed<3, 256, 2048>>| {
        let mut estimate = initial.clone();
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
        solver.solve(&problem, &mut estimate, &HookeJeevesConfig::default(), &mut rng)
    };
    let started = std::time::Instant::now();
    let report = solve(&mut solver);
    eprintln!(
        "paper_full/hooke_jeeves: {:?} after {} sweeps, one solve {:?}",
        report.termination,
        report.iterations,
        started.elapsed()
    );
    let mut group = c.benchmark_group("paper_full");
    group.sample_size(10);
    group.bench_function("hooke_jeeves_solve", |b| b.iter(|| solve(&mut solver)));
    group.bench_function("hooke_jeeves_solve_two_cores", |b| b.iter(|| solve(&mut two_cores)));
    group.finish();
}

fn traffic_4x12_lm(c: &mut Criterion) {
    let problem: Traffic4x12 = traffic_problem::<4, 12>(1800.0);
    bench_lm(c, "traffic_4x12", &problem, 20);
}

fn traffic_8x60_lm(c: &mut Criterion) {
    let problem: Traffic8x60 = traffic_problem::<8, 60>(3600.0);
    bench_lm(c, "traffic_8x60", &problem, 10);
}

criterion_group!(
    benches,
    paper_cost,
    paper_lm,
    paper_full_lm,
    paper_full_hooke_jeeves,
    traffic_4x12_lm,
    traffic_8x60_lm
);

criterion_main!(benches);
