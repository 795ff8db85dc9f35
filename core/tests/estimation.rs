//! The source's model on simulated scenarios: radars whose only error is an azimuth bias, estimated alone
//! (`terms = ["azimuth_bias"]`), within 3 reported sigmas of the truth and 0.02 degrees. The whole error model is
//! tested in `full_model.rs`.

use azbias_core::geo::Geodetic;
use azbias_core::problem::{Problem, ProblemConfig, Weighting};
use azbias_core::radar::TermSet;
use azbias_core::radar::{RadarErrors, Term};
use azbias_core::scenario::{build_problem_estimating, radars_estimating};
use azbias_core::sim::{azimuth_bias_only, Flight, FlightState, Scenario, TestOptions, STANDARD_ERRORS};
use azbias_core::solve::hooke_jeeves::{HookeJeeves, HookeJeevesConfig};
use azbias_core::solve::lm::{LevenbergMarquardt, LmConfig};
use azbias_core::solve::{BiasStatus, Estimate, SolveReport, Termination, TimeBiasGauge};
use azbias_core::storage::Fixed;
use rand_core::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

type TestProblem = Problem<4, Fixed<8, 512, 4096>>;

const AZIMUTH_ONLY: TermSet = TermSet::of(&[Term::AzimuthBias]);

/// The test options with radars whose only errors are the standard azimuth biases.
fn options() -> TestOptions {
    TestOptions {
        errors: azimuth_bias_only(STANDARD_ERRORS),
        ..TestOptions::default()
    }
}

fn solve_lm(problem: &TestProblem) -> (SolveReport<4>, Estimate<4, Fixed<8, 512, 4096>>) {
    let mut estimate = Estimate::from_plots(problem);
    let mut solver = Box::new(LevenbergMarquardt::<4, Fixed<8, 512, 4096>>::new());
    let report = solver.solve(problem, &mut estimate, &LmConfig::default());
    (report, estimate)
}

/// Every radar is reported Ok, its azimuth bias determined, and every term it reports within 3 reported sigmas
/// of the truth; the azimuth bias within 0.02 degrees.
fn check_biases(report: &SolveReport<4>, truth: &[RadarErrors], label: &str) {
    assert!(report.termination.was_successful(), "{label}: {report:?}");
    // Only azimuth biases are estimated here, so no time gauge shifts the truth.
    assert_eq!(report.time_bias_gauge, TimeBiasGauge::NotEstimated);
    for (i, (radar, truth)) in report.radars.iter().zip(truth).enumerate() {
        assert_eq!(radar.status, BiasStatus::Ok, "{label} radar {i}");
        assert!(radar.azimuth_bias_rad().is_some(), "{label} radar {i}: {radar:?}");
        for term in Term::ALL {
            let (Some(estimate), Some(sigma)) = (radar.term(term), radar.sigma(term)) else {
                continue;
            };
            let error = estimate - truth.get(term);
            eprintln!("{label} radar {i} {term:?}: error {error:.3e} sigma {sigma:.3e}");
            assert!(sigma > 0.0, "{label} radar {i} {term:?}: sigma {sigma}");
            assert!(
                error.abs() < 3.0 * sigma,
                "{label} radar {i} {term:?}: error {error:e}, sigma {sigma:e}"
            );
        }
        let error = radar.azimuth_bias_rad().unwrap() - truth.azimuth_bias_rad;
        assert!(
            error.abs() < 0.02f64.to_radians(),
            "{label} radar {i}: error {} deg",
            error.to_degrees()
        );
    }
}

fn truth<const F: usize, const S: usize>(scenario: &Scenario<4, F, S>) -> Vec<RadarErrors> {
    scenario.radars().iter().map(|radar| radar.errors).collect()
}

fn run<const F: usize, const S: usize>(
    scenario: &Scenario<4, F, S>,
    seed: u64,
    config: ProblemConfig,
    label: &str,
) -> SolveReport<4> {
    let rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let problem: Box<TestProblem> = Box::new(build_problem_estimating(scenario, &rng, config, AZIMUTH_ONLY).unwrap());
    let (report, _) = solve_lm(&problem);
    check_biases(&report, &truth(scenario), label);
    report
}

#[test]
fn demo_scenario() {
    run(
        &Scenario::<4, 1, 3>::demo_with(&options()).unwrap(),
        1,
        ProblemConfig::default(),
        "demo",
    );
}

/// The residuals see azimuths modulo a turn, so a start whole turns away from the biases ends whole turns away:
/// both solvers report the bias within half a turn, where the truth is.
#[test]
fn biases_started_whole_turns_away_are_reported_within_half_a_turn() {
    let scenario = Scenario::<4, 1, 3>::demo_with(&options()).unwrap();
    let rng = Xoshiro256PlusPlus::seed_from_u64(1);
    let config = ProblemConfig::default();
    let problem: Box<TestProblem> = Box::new(build_problem_estimating(&scenario, &rng, config, AZIMUTH_ONLY).unwrap());
    let turns_away = |estimate: &mut Estimate<4, Fixed<8, 512, 4096>>| {
        let turn = core::f64::consts::TAU;
        estimate.radar_errors[0].azimuth_bias_rad += 3.0 * turn;
        estimate.radar_errors[1].azimuth_bias_rad -= 2.0 * turn;
    };
    let mut estimate = Estimate::from_plots(&*problem);
    turns_away(&mut estimate);
    let report =
        LevenbergMarquardt::<4, Fixed<8, 512, 4096>>::new().solve(&problem, &mut estimate, &LmConfig::default());
    check_biases(&report, &truth(&scenario), "LM from turns away");

    let mut estimate = Estimate::from_plots(&*problem);
    turns_away(&mut estimate);
    let mut search_rng = Xoshiro256PlusPlus::seed_from_u64(3);
    let report = HookeJeeves::<4, Fixed<8, 512, 4096>>::new().solve(
        &problem,
        &mut estimate,
        &HookeJeevesConfig::default(),
        &mut search_rng,
    );
    check_biases(&report, &truth(&scenario), "Hooke-Jeeves from turns away");
}

#[test]
fn straight_flights_two_to_four_radars() {
    for radars in 2..=4 {
        let options = TestOptions { radars, ..options() };
        let scenario = Scenario::<4, 4, 8>::straight(&options, 3).unwrap();
        run(
            &scenario,
            10 + radars as u64,
            ProblemConfig::default(),
            &format!("straight, {radars} radars"),
        );
    }
}

/// Two aircraft turning 60-150 km from the radars: a full 360 degree orbit, and a dog-leg of a left and a
/// right turn. (The preset `turn` flies near radar A, where range x bias is too small to fix A's bias to 0.02 deg.)
fn turning_scenario(options: &TestOptions) -> Scenario<4, 4, 8> {
    let mut scenario = Scenario::<4, 4, 8>::straight(options, 0).unwrap();
    let state = |lat, lon, height, heading: f64, speed| FlightState {
        time_s: 36_000.0,
        position: Geodetic::from_degrees(lat, lon, height),
        heading_rad: heading.to_radians(),
        speed_mps: speed,
        vertical_rate_mps: 0.0,
    };
    let mut orbit = Flight::new(state(56.35, 60.05, 9000.0, 45.0, 230.0)).with_identity(Some(0x155F01), Some(0o4001));
    orbit
        .straight(500.0)
        .unwrap()
        .turn(360f64.to_radians(), 2f64.to_radians())
        .unwrap()
        .straight(500.0)
        .unwrap();
    let mut dogleg = Flight::new(state(56.95, 61.40, 7000.0, 200.0, 210.0)).with_identity(None, Some(0o4002));
    dogleg
        .straight(400.0)
        .unwrap()
        .turn(-90f64.to_radians(), 1.5f64.to_radians())
        .unwrap()
        .straight(400.0)
        .unwrap()
        .turn_bank(120f64.to_radians(), 25f64.to_radians())
        .unwrap()
        .straight(400.0)
        .unwrap();
    scenario.add_flight(orbit).unwrap();
    scenario.add_flight(dogleg).unwrap();
    scenario
}

#[test]
fn turns_without_altitude() {
    let options = TestOptions {
        mode_c: false,
        ..options()
    };
    run(
        &turning_scenario(&options),
        3,
        ProblemConfig::default(),
        "turns, no Mode C",
    );
}

#[test]
fn turns_with_altitude() {
    run(&turning_scenario(&options()), 4, ProblemConfig::default(), "turns");
}

/// A take-off and a landing at Koltsovo, with one aircraft passing by at cruise height: the airport
/// manoeuvres alone stay within 20 km of radar A, too close for its bias to show.
#[test]
fn takeoff_and_landing() {
    let options = options();
    let mut scenario = Scenario::<4, 4, 8>::straight(&options, 1).unwrap();
    let takeoff = Scenario::<4, 1, 8>::takeoff(&options).unwrap();
    let landing = Scenario::<4, 1, 8>::landing(&options).unwrap();
    scenario.add_flight(takeoff.flights()[0].clone()).unwrap();
    scenario.add_flight(landing.flights()[0].clone()).unwrap();
    run(&scenario, 5, ProblemConfig::default(), "take-off and landing");
}

#[test]
fn several_aircraft_mixed_manoeuvres() {
    let options = TestOptions { radars: 4, ..options() };
    run(
        &Scenario::<4, 8, 8>::mixed(&options, 2).unwrap(),
        7,
        ProblemConfig::default(),
        "mixed",
    );
}

#[test]
fn geometric_weighting_also_finds_the_biases() {
    let config = ProblemConfig {
        weighting: Weighting::Geometric,
        ..ProblemConfig::default()
    };
    run(
        &Scenario::<4, 1, 3>::demo_with(&options()).unwrap(),
        8,
        config,
        "demo, geometric residual",
    );
}

/// The geometric residual's outlier threshold follows each plot's cross-range noise: an aircraft 160-250 km
/// from the radars (cross-range noise 220-350 m at 0.08 degrees) loses next to no clean plot, where a fixed
/// 6 x 50 m = 300 m would cut off many of them.
#[test]
fn geometric_weighting_keeps_far_plots() {
    let config = ProblemConfig {
        weighting: Weighting::Geometric,
        ..ProblemConfig::default()
    };
    let mut scenario = Scenario::<4, 4, 8>::straight(&TestOptions { radars: 2, ..options() }, 0).unwrap();
    let state = FlightState {
        time_s: 36_000.0,
        position: Geodetic::from_degrees(55.3, 59.6, 9000.0),
        heading_rad: 90f64.to_radians(),
        speed_mps: 230.0,
        vertical_rate_mps: 0.0,
    };
    let mut far = Flight::new(state).with_identity(Some(0x155F0C), None);
    far.straight(900.0).unwrap();
    scenario.add_flight(far).unwrap();
    let rng = Xoshiro256PlusPlus::seed_from_u64(9);
    let problem: Box<TestProblem> = Box::new(build_problem_estimating(&scenario, &rng, config, AZIMUTH_ONLY).unwrap());
    let (report, _) = solve_lm(&problem);
    assert!(report.termination.was_successful(), "{report:?}");
    for (radar, truth) in report.radars.iter().zip(truth(&scenario)) {
        let error = radar.azimuth_bias_rad().unwrap() - truth.azimuth_bias_rad;
        assert!(error.abs() < 3.0 * radar.azimuth_bias_sigma_rad().unwrap(), "{radar:?}");
    }
    let outliers: usize = report.radars.iter().map(|r| r.outliers).sum();
    assert!(
        outliers * 50 < report.plots,
        "{outliers} outliers of {} plots",
        report.plots
    );
}

#[test]
fn one_radar_alone_is_unobservable() {
    let options = TestOptions { radars: 1, ..options() };
    let scenario = Scenario::<4, 4, 8>::straight(&options, 2).unwrap();
    let rng = Xoshiro256PlusPlus::seed_from_u64(9);
    let problem: Box<TestProblem> =
        Box::new(build_problem_estimating(&scenario, &rng, ProblemConfig::default(), AZIMUTH_ONLY).unwrap());
    let (report, _) = solve_lm(&problem);
    assert_eq!(report.radars[0].status, BiasStatus::Unobservable);
    assert_eq!(report.radars[0].azimuth_bias_rad(), None);
    assert_eq!(report.termination, Termination::Unobservable);
}

#[test]
fn radars_without_overlap_are_unobservable_but_shared_ones_are_not() {
    // Three radars, two aircraft: radar 0 and 1 share aircraft 0; radar 2 alone sees aircraft 1.
    let options = TestOptions { radars: 3, ..options() };
    let scenario = Scenario::<4, 4, 8>::straight(&options, 2).unwrap();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(12);
    let mut tracks: [Vec<azbias_core::plot::Plot>; 2] = [Vec::new(), Vec::new()];
    let _ = scenario
        .run(&mut rng, |sim| match (sim.aircraft, sim.plot.radar) {
            (Some(0), 0 | 1) => tracks[0].push(sim.plot),
            (Some(1), 2) => tracks[1].push(sim.plot),
            _ => {}
        })
        .unwrap();
    let radars = radars_estimating(&scenario, AZIMUTH_ONLY);
    let mut problem: Box<TestProblem> = Box::new(Problem::new(&radars, ProblemConfig::default()).unwrap());
    for plots in &tracks {
        problem.add_track(plots).unwrap();
    }
    let (report, _) = solve_lm(&problem);
    assert_eq!(report.radars[0].status, BiasStatus::Ok);
    assert_eq!(report.radars[1].status, BiasStatus::Ok);
    assert_eq!(report.radars[2].status, BiasStatus::Unobservable);
    let truth = truth(&scenario);
    for (i, (radar, truth)) in report.radars.iter().zip(&truth).take(2).enumerate() {
        let error = radar.azimuth_bias_rad().unwrap() - truth.azimuth_bias_rad;
        assert!(
            error.abs() < 3.0 * radar.azimuth_bias_sigma_rad().unwrap(),
            "radar {i}: {radar:?}"
        );
    }
}

/// Reflections: one plot in 25 of the demo aircraft moved 2 km out and 1.5 deg round (what multipath does to a
/// Mode S reply, which association then rightly puts on the aircraft's track).
fn demo_with_reflections(config: ProblemConfig) -> (SolveReport<4>, Vec<RadarErrors>) {
    let scenario = Scenario::<4, 1, 3>::demo_with(&options()).unwrap();
    let mut plots = Vec::new();
    let _ = scenario
        .run(&mut Xoshiro256PlusPlus::seed_from_u64(21), |sim| plots.push(sim.plot))
        .unwrap();
    for plot in plots.iter_mut().step_by(25) {
        plot.range_m += 2000.0;
        plot.azimuth_rad += 1.5f64.to_radians();
    }
    let radars = radars_estimating(&scenario, AZIMUTH_ONLY);
    let mut problem: Box<TestProblem> = Box::new(Problem::new(&radars, config).unwrap());
    problem.add_track(&plots).unwrap();
    (solve_lm(&problem).0, truth(&scenario))
}

#[test]
fn robust_loss_keeps_the_biases_right_through_reflections() {
    let (report, truth) = demo_with_reflections(ProblemConfig::default());
    check_biases(&report, &truth, "demo with reflections, robust loss");
    let outliers: usize = report.radars.iter().map(|r| r.outliers).sum();
    // 23 plots were moved; every one of them, and next to no good plot, is an outlier at the solution.
    assert!((23..=25).contains(&outliers), "{outliers} outliers");
    // The same data through plain least squares go wrong: the test tells the two apart.
    let plain = ProblemConfig {
        huber_threshold_sigma: None,
        outlier_threshold_sigma: None,
        ..ProblemConfig::default()
    };
    let (report, truth) = demo_with_reflections(plain);
    let worst = report
        .radars
        .iter()
        .zip(&truth)
        .map(|(radar, truth)| {
            ((radar.azimuth_bias_rad().unwrap() - truth.azimuth_bias_rad) / radar.azimuth_bias_sigma_rad().unwrap())
                .abs()
        })
        .fold(0.0, f64::max);
    assert!(worst > 3.0, "plain least squares stayed within {worst} sigma");
}
