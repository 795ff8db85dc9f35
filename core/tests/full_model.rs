//! The whole error model (azimuth bias, eccentricity, range bias and gain, time-stamp bias) on simulated radars
//! that have all of it: every reported term within 3 sigmas of the truth, sigmas that match the spread over noise
//! draws, a reference radar, and a term the geometry cannot separate reported as such.

use azbias_core::geo::Geodetic;
use azbias_core::problem::{Problem, ProblemConfig, DEFAULT_VERTEX_SPACING_S};
use azbias_core::radar::{RadarErrors, Term, TermSet, TERMS};
use azbias_core::residual::Components;
use azbias_core::scenario::{build_problem, radars};
use azbias_core::sim::{Flight, FlightState, Scenario, TestOptions};
use azbias_core::solve::lm::{LevenbergMarquardt, LmConfig};
use azbias_core::solve::{BiasStatus, Estimate, SolveReport, TimeBiasGauge};
use azbias_core::storage::Fixed;
use rand_core::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

type BusyProblem = Problem<4, Fixed<16, 4096, 16384>>;
type Solver = LevenbergMarquardt<4, Fixed<16, 4096, 16384>>;

/// Four radars and eight aircraft: straight legs across the area, turns, a take-off and a landing.
fn scenario(options: &TestOptions) -> Scenario<4, 16, 8> {
    Scenario::mixed(&TestOptions { radars: 4, ..*options }, 4).unwrap()
}

fn solve(problem: &BusyProblem, solver: &mut Solver) -> SolveReport<4> {
    let mut estimate = Estimate::from_plots(problem);
    solver.solve(problem, &mut estimate, &LmConfig::default())
}

/// The truth in the report's time gauge: with `mean_zero`, each time bias less the mean of those estimated.
fn in_gauge(report: &SolveReport<4>, truth: &[RadarErrors]) -> Vec<RadarErrors> {
    let mut truth = truth.to_vec();
    if report.time_bias_gauge == TimeBiasGauge::MeanZero {
        let members: Vec<usize> = (0..truth.len())
            .filter(|i| report.radars[*i].estimated.contains(Term::TimeBias))
            .collect();
        let mean = members.iter().map(|i| truth[*i].time_bias_s).sum::<f64>() / members.len() as f64;
        for i in members {
            truth[i].time_bias_s -= mean;
        }
    }
    truth
}

fn truth(scenario: &Scenario<4, 16, 8>) -> Vec<RadarErrors> {
    scenario.radars().iter().map(|radar| radar.errors).collect()
}

/// Normalised errors (estimate - truth) / sigma of every reported term, by term.
fn normalised_errors(report: &SolveReport<4>, truth: &[RadarErrors]) -> Vec<(usize, Term, f64)> {
    let truth = in_gauge(report, truth);
    let mut out = Vec::new();
    for (i, radar) in report.radars.iter().enumerate() {
        for term in Term::ALL {
            if let (Some(value), Some(sigma)) = (radar.term(term), radar.sigma(term)) {
                out.push((i, term, (value - truth[i].get(term)) / sigma));
            }
        }
    }
    out
}

#[test]
fn every_term_within_three_sigma() {
    let scenario = scenario(&TestOptions::default());
    let problem: Box<BusyProblem> = Box::new(
        build_problem(
            &scenario,
            &Xoshiro256PlusPlus::seed_from_u64(31),
            ProblemConfig::default(),
        )
        .unwrap(),
    );
    let report = solve(&problem, &mut Box::new(Solver::new()));
    assert!(report.termination.was_successful(), "{report:?}");
    assert_eq!(report.time_bias_gauge, TimeBiasGauge::MeanZero);
    for radar in &report.radars {
        assert_eq!(radar.status, BiasStatus::Ok);
        assert_eq!(radar.unobservable, TermSet::NONE, "{radar:?}");
    }
    let errors = normalised_errors(&report, &truth(&scenario));
    assert_eq!(errors.len(), 4 * TERMS);
    for (radar, term, error) in errors {
        assert!(error.abs() < 3.0, "radar {radar} {term:?}: {error} sigma");
    }
}

/// Over 40 noise draws, the RMS of (error / reported sigma) of each kind of term lies in [0.8, 1.25].
#[test]
fn reported_sigmas_match_the_spread_over_noise_draws() {
    const SEEDS: u64 = 40;
    let scenario = scenario(&TestOptions::default());
    let truth = truth(&scenario);
    let mut solver = Box::new(Solver::new());
    let mut sums = [(0.0, 0usize); TERMS];
    for seed in 0..SEEDS {
        let rng = Xoshiro256PlusPlus::seed_from_u64(5000 + seed);
        let problem: Box<BusyProblem> = Box::new(build_problem(&scenario, &rng, ProblemConfig::default()).unwrap());
        let report = solve(&problem, &mut solver);
        assert!(report.termination.was_successful(), "seed {seed}: {report:?}");
        for (_, term, error) in normalised_errors(&report, &truth) {
            sums[term.index()].0 += error * error;
            sums[term.index()].1 += 1;
        }
    }
    for term in Term::ALL {
        let (sum, count) = sums[term.index()];
        let ratio = (sum / count as f64).sqrt();
        eprintln!("{term:?}: RMS(error / sigma) = {ratio:.3} over {count}");
        assert!((0.8..=1.25).contains(&ratio), "{term:?}: RMS(error / sigma) = {ratio}");
    }
}

/// A surveyed radar (`terms = []`) ties the others: its errors are held at zero, theirs come out absolute,
/// time biases included.
#[test]
fn reference_radar_ties_the_others_absolutely() {
    let mut scenario = scenario(&TestOptions::default());
    scenario.radars_mut()[0].errors = RadarErrors::default();
    let mut radars = radars(&scenario);
    radars[0].terms = TermSet::NONE;
    let mut problem: Box<BusyProblem> = Box::new(Problem::new(&radars, ProblemConfig::default()).unwrap());
    let truth_problem: Box<BusyProblem> = Box::new(
        build_problem(
            &scenario,
            &Xoshiro256PlusPlus::seed_from_u64(32),
            ProblemConfig::default(),
        )
        .unwrap(),
    );
    for track in truth_problem.tracks() {
        let plots: Vec<_> = truth_problem.plots()[track.plots()].iter().map(|p| p.plot()).collect();
        problem.add_track(&plots).unwrap();
    }
    let report = solve(&problem, &mut Box::new(Solver::new()));
    assert!(report.termination.was_successful(), "{report:?}");
    assert_eq!(report.time_bias_gauge, TimeBiasGauge::Reference);
    assert_eq!(report.radars[0].status, BiasStatus::Reference);
    assert!(report.radars[0].terms.iter().all(Option::is_none));
    let errors = normalised_errors(&report, &truth(&scenario));
    assert_eq!(errors.len(), 3 * TERMS);
    for (radar, term, error) in errors {
        assert!(error.abs() < 3.0, "radar {radar} {term:?}: {error} sigma");
    }
}

/// Two aircraft circle radar A at a constant 60 km, one each way round, while radars B and C see them at changing
/// ranges: A's gain is indistinguishable from its range bias and is reported unobservable, held at zero, while
/// A's other terms and the other radars' still come out (flying both ways round, the aircraft tell A's time bias
/// from its azimuth bias).
#[test]
fn a_gain_the_geometry_cannot_separate_is_reported_unobservable() {
    let options = TestOptions {
        radars: 3,
        ..TestOptions::default()
    };
    let mut scenario = Scenario::<4, 16, 8>::straight(&options, 0).unwrap();
    scenario.radars_mut()[0].errors.range_gain = 0.0;
    let frame = azbias_core::geo::LocalFrame::at(scenario.radars()[0].site);
    let radius = 60_000.0;
    for (direction, speed, height, address) in [(1.0, 230.0, 9000.0, 0x155F09), (-1.0, 180.0, 7000.0, 0x155F0A)] {
        let start = frame.geodetic_from_enu(&nalgebra::Vector3::new(0.0, radius, height));
        let state = FlightState {
            time_s: 36_000.0,
            position: Geodetic {
                height_m: height,
                ..start
            },
            heading_rad: direction * std::f64::consts::FRAC_PI_2,
            speed_mps: speed,
            vertical_rate_mps: 0.0,
        };
        let mut orbit = Flight::new(state).with_identity(Some(address), None);
        orbit
            .turn(direction * 2.0 * std::f64::consts::PI, speed / radius)
            .unwrap();
        scenario.add_flight(orbit).unwrap();
    }
    let problem: Box<BusyProblem> = Box::new(
        build_problem(
            &scenario,
            &Xoshiro256PlusPlus::seed_from_u64(35),
            ProblemConfig::default(),
        )
        .unwrap(),
    );
    let report = solve(&problem, &mut Box::new(Solver::new()));
    assert!(report.termination.was_successful(), "{report:?}");
    let a = &report.radars[0];
    assert_eq!(a.unobservable, TermSet::of(&[Term::RangeGain]), "{a:?}");
    assert_eq!(a.term(Term::RangeGain), None);
    assert!(a.term(Term::RangeBias).is_some(), "{a:?}");
    for (radar, term, error) in normalised_errors(&report, &truth(&scenario)) {
        assert!(error.abs() < 3.0, "radar {radar} {term:?}: {error} sigma");
    }
}

/// Start and end (s) of the turn of [`turning_flight`].
const TURN_S: (f64, f64) = (36_400.0, 36_460.0);

/// An aircraft flying straight for 400 s from 10:00, then a standard-rate (3 deg/s) turn through 180 degrees
/// ([`TURN_S`]), then straight again for 400 s, seen by three radars.
fn turning_flight() -> Box<BusyProblem> {
    let options = TestOptions {
        radars: 3,
        ..TestOptions::default()
    };
    let mut scenario = Scenario::<4, 16, 8>::straight(&options, 0).unwrap();
    let state = FlightState {
        time_s: 36_000.0,
        position: Geodetic::from_degrees(56.45, 60.35, 8000.0),
        heading_rad: 80f64.to_radians(),
        speed_mps: 230.0,
        vertical_rate_mps: 0.0,
    };
    let mut flight = Flight::new(state).with_identity(Some(0x155F0B), None);
    flight
        .straight(TURN_S.0 - state.time_s)
        .unwrap()
        .turn(180f64.to_radians(), 3f64.to_radians())
        .unwrap()
        .straight(400.0)
        .unwrap();
    scenario.add_flight(flight).unwrap();
    Box::new(
        build_problem(
            &scenario,
            &Xoshiro256PlusPlus::seed_from_u64(36),
            ProblemConfig::default(),
        )
        .unwrap(),
    )
}

/// Vertices are placed closer where the track turns, and only there: on the straight legs the plots' noise,
/// which alone gives an apparent acceleration of half a m/s^2 between 20 s velocity fits, does not shorten the
/// segments (it did, to 13 s at the median, half again as many vertices as the track needs).
#[test]
fn vertices_are_closer_in_the_turn_only() {
    let problem = turning_flight();
    let times = problem.vertex_times();
    let (mut straight, mut straight_full, mut in_turn) = (0, 0, Vec::new());
    for k in 0..problem.vertex_count() - 1 {
        let (start, end) = (times[k], times[k + 1]);
        // Well away from the turn (the manoeuvre test looks 20 s beyond a segment's middle).
        if end < TURN_S.0 - 60.0 || start > TURN_S.1 + 60.0 {
            straight += 1;
            straight_full += usize::from(end - start >= 0.9 * DEFAULT_VERTEX_SPACING_S);
        } else if start >= TURN_S.0 && end <= TURN_S.1 {
            in_turn.push(end - start);
        }
    }
    eprintln!("{straight_full} of {straight} straight segments at full spacing; in the turn: {in_turn:.1?}");
    assert!(straight_full * 10 >= straight * 9, "{straight_full} of {straight}");
    assert!(
        in_turn.len() >= 4 && in_turn.iter().all(|s| *s < 0.5 * DEFAULT_VERTEX_SPACING_S),
        "{in_turn:?}"
    );
}

/// The turn's plots fit the track as well as its straight ones (residual RMS within 10 %), since vertices are
/// placed closer where the track turns; with the plain 20 s spacing the turn would miss the arc by hundreds of
/// metres.
#[test]
fn turn_plots_fit_as_well_as_straight_ones() {
    let problem = turning_flight();
    let mut estimate = Estimate::from_plots(&*problem);
    let mut solver = Box::new(Solver::new());
    let report = solver.solve(&problem, &mut estimate, &LmConfig::default());
    assert!(report.termination.was_successful(), "{report:?}");
    let (turn_from, turn_to) = TURN_S;
    let (mut turn, mut straight) = ((0.0, 0), (0.0, 0));
    for tracked in problem.plots() {
        let squared = problem.plot_residual(&estimate, tracked).squared_norm();
        // Stamps carry the time bias (at most 0.15 s here): a margin keeps the classification on the truth's side.
        let time = tracked.time_s;
        let sum = if time > turn_from + 1.0 && time < turn_to - 1.0 {
            &mut turn
        } else if time < turn_from - 1.0 || time > turn_to + 1.0 {
            &mut straight
        } else {
            continue;
        };
        sum.0 += squared;
        sum.1 += 1;
    }
    assert!(turn.1 > 20, "{} turn plots", turn.1);
    let (turn_rms, straight_rms) = ((turn.0 / turn.1 as f64).sqrt(), (straight.0 / straight.1 as f64).sqrt());
    eprintln!(
        "residual RMS (sigmas): turn {turn_rms:.3} over {}, straight {straight_rms:.3} over {}",
        turn.1, straight.1
    );
    assert!(
        turn_rms <= 1.1 * straight_rms,
        "turn {turn_rms} vs straight {straight_rms}"
    );
}

/// The absolute stopping rule (a step gaining less than 1e-4 of chi-square) stops where the estimate no longer
/// moves what a report shows: every term within 0.05 of its sigma of the solve run to the relative tolerance
/// alone, in no more iterations.
#[test]
fn absolute_stopping_rule_stops_at_the_same_estimate() {
    let scenario = scenario(&TestOptions::default());
    let problem: Box<BusyProblem> = Box::new(
        build_problem(
            &scenario,
            &Xoshiro256PlusPlus::seed_from_u64(32),
            ProblemConfig::default(),
        )
        .unwrap(),
    );
    let mut solver = Box::new(Solver::new());
    let tight = LmConfig::strict();
    let mut estimate = Estimate::from_plots(&*problem);
    let exact = solver.solve(&problem, &mut estimate, &tight);
    let mut estimate = Estimate::from_plots(&*problem);
    let stopped = solver.solve(&problem, &mut estimate, &LmConfig::default());
    assert!(exact.termination.was_successful() && stopped.termination.was_successful());
    assert!(
        stopped.iterations <= exact.iterations,
        "{} > {}",
        stopped.iterations,
        exact.iterations
    );
    eprintln!(
        "iterations: {} to the relative tolerance, {} with the absolute rule",
        exact.iterations, stopped.iterations
    );
    for (i, (a, b)) in exact.radars.iter().zip(&stopped.radars).enumerate() {
        for term in Term::ALL {
            if let (Some(x), Some(y), Some(sigma)) = (a.term(term), b.term(term), a.sigma(term)) {
                assert!(
                    (x - y).abs() < 0.05 * sigma,
                    "radar {i} {term:?}: {x} vs {y}, sigma {sigma}"
                );
            }
        }
    }
}
