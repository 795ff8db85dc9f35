//! ADS-B as a position reference: its residual against closed forms and finite differences, and on simulated
//! radars with every error term, a reference that makes one radar's terms and every absolute time bias
//! observable, that Mode-3/A-only aircraft do not disturb, and that bad reports do not move.

use azbias_core::geo::{Geodetic, LocalFrame};
use azbias_core::plot::Plot;
use azbias_core::problem::{Problem, ProblemConfig, Weighting};
use azbias_core::radar::{Radar, RadarErrors, Term, TermSet};
use azbias_core::residual::Components;
use azbias_core::scenario::build_problem_referenced;
use azbias_core::sim::adsb::AdsbStation;
use azbias_core::sim::{Scenario, TestOptions};
use azbias_core::solve::lm::{LevenbergMarquardt, LmConfig};
use azbias_core::solve::{BiasStatus, Estimate, SolveReport, TimeBiasGauge};
use azbias_core::storage::Fixed;
use nalgebra::Vector3;
use rand_core::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

/// Up to four radars and the ADS-B station.
type ReferencedProblem = Problem<5, Fixed<16, 4096, 32768>>;
type Solver = LevenbergMarquardt<5, Fixed<16, 4096, 32768>>;

const HORIZONTAL_SIGMA_M: f64 = 10.0;
const VERTICAL_SIGMA_M: f64 = 15.0;

/// A radar, and a position reference whose plots are stored relative to a site 40 km from the point it reports.
fn sensors() -> [Radar; 2] {
    [
        Radar::new(Geodetic::from_degrees(41.30, 2.10, 50.0)),
        Radar::position_reference(
            Geodetic::from_degrees(41.60, 2.30, 20.0),
            HORIZONTAL_SIGMA_M,
            VERTICAL_SIGMA_M,
        ),
    ]
}

/// A problem with one track whose plots are the reference's reports of positions 150-200 km from its site.
fn reference_problem(weighting: Weighting) -> (Problem<2, Fixed<1, 16, 32>>, LocalFrame, Vec<Geodetic>) {
    let sensors = sensors();
    let config = ProblemConfig {
        weighting,
        ..ProblemConfig::default()
    };
    let mut problem = Problem::new(&sensors, config).unwrap();
    let site = LocalFrame::at(sensors[1].site);
    let positions: Vec<Geodetic> = (0..8)
        .map(|i| Geodetic::from_degrees(42.9 + 0.05 * i as f64, 3.1 + 0.04 * i as f64, 9000.0 + 20.0 * i as f64))
        .collect();
    let plots: Vec<Plot> = positions
        .iter()
        .enumerate()
        .map(|(i, position)| Plot::at_position(1, &site, position, 1000.0 + 4.0 * i as f64))
        .collect();
    problem.add_track(&plots).unwrap();
    (problem, site, positions)
}

/// At the reported point the residual vanishes (to a millimetre: the stored elevation is single precision, and
/// CAT021's finest position LSB is 2 cm); moved along the ellipsoid's normal there, only the height
/// component moves, by the distance over the vertical sigma; moved horizontally, the horizontal ones, by the
/// distance over the horizontal sigma. The reported point and its normal come from the geodesy, not the residual.
#[test]
fn reference_residual_measures_distance_from_the_reported_point() {
    let (problem, _, positions) = reference_problem(Weighting::MaximumLikelihood);
    let errors = RadarErrors::default();
    let velocity = Vector3::zeros();
    for (tracked, position) in problem.plots().iter().zip(&positions) {
        let at_report = problem.frame().enu_from_geodetic(position);
        let up = problem.frame().ecef_to_enu() * position.up();
        let residual = |point: &Vector3<f64>| problem.residual(tracked, point, &velocity, &errors, 0.0);

        let zero = residual(&at_report);
        assert_eq!(zero.len, 3);
        assert!(
            zero.squared_norm().sqrt() * HORIZONTAL_SIGMA_M.min(VERTICAL_SIGMA_M) < 2e-3,
            "{:?}",
            zero.values
        );

        let raised = residual(&(at_report + up * 30.0));
        assert!(
            (raised.values[2] - 30.0 / VERTICAL_SIGMA_M).abs() < 1e-6,
            "{:?}",
            raised.values
        );
        let horizontal = (raised.values[0].powi(2) + raised.values[1].powi(2)).sqrt();
        assert!(horizontal < 1e-3, "{:?}", raised.values);

        let across = up.cross(&Vector3::z()).normalize();
        let moved = residual(&(at_report + across * 50.0));
        let horizontal = (moved.values[0].powi(2) + moved.values[1].powi(2)).sqrt();
        assert!(
            (horizontal - 50.0 / HORIZONTAL_SIGMA_M).abs() < 1e-4,
            "{:?}",
            moved.values
        );
        assert!(moved.values[2].abs() < 1e-3, "{:?}", moved.values);
    }
}

#[test]
fn reference_residual_derivatives_match_finite_differences() {
    for weighting in [Weighting::MaximumLikelihood, Weighting::Geometric] {
        let (problem, _, positions) = reference_problem(weighting);
        let errors = RadarErrors::default();
        let velocity = Vector3::new(200.0, 30.0, -4.0);
        for (tracked, position) in problem.plots().iter().zip(&positions) {
            let point = problem.frame().enu_from_geodetic(position) + Vector3::new(80.0, -60.0, 45.0);
            let at = problem.residual(tracked, &point, &velocity, &errors, 0.0);
            for c in 0..at.len {
                for axis in 0..3 {
                    let step = Vector3::ith(axis, 0.5);
                    let plus = problem
                        .residual(tracked, &(point + step), &velocity, &errors, 0.0)
                        .values[c];
                    let minus = problem
                        .residual(tracked, &(point - step), &velocity, &errors, 0.0)
                        .values[c];
                    let numeric = (plus - minus) / 1.0;
                    let scale = at.d_point[c].norm();
                    assert!(
                        (numeric - at.d_point[c][axis]).abs() < 1e-6 * scale,
                        "{weighting:?} component {c} axis {axis}: analytic {} numeric {numeric}",
                        at.d_point[c][axis]
                    );
                }
                // A reference has no error terms; its time derivative is the point gradient along the velocity.
                for term in [Term::AzimuthBias, Term::RangeBias, Term::RangeGain] {
                    assert_eq!(at.d_terms[c][term.index()], 0.0);
                }
            }
        }
    }
}

/// The plot of a position and the problem's reading of it agree: the stored range, azimuth and height give back
/// the reported point to a centimetre (the elevation is stored in single precision), 200 km from the site.
#[test]
fn reference_plot_round_trips_to_its_position() {
    let (problem, _, positions) = reference_problem(Weighting::MaximumLikelihood);
    let estimate = Estimate::from_plots(&problem);
    for (tracked, position) in problem.plots().iter().zip(&positions) {
        let reference = &problem.radars()[1];
        let stored =
            reference.system_from_polar(tracked.range_m, tracked.azimuth_rad, f64::from(tracked.elevation_rad));
        let truth = problem.frame().enu_from_geodetic(position);
        assert!((stored - truth).norm() < 1e-2, "{} m off", (stored - truth).norm());
    }
    assert_eq!(estimate.vertices.len(), problem.vertex_count());
}

/// The mixed scenario (straight legs, turns, a take-off, a landing; some aircraft Mode-3/A only) over the
/// first `radars` standard sites.
fn mixed(radars: usize) -> Scenario<4, 16, 8> {
    Scenario::mixed(
        &TestOptions {
            radars,
            ..TestOptions::default()
        },
        4,
    )
    .unwrap()
}

fn station(bad_fraction: f64) -> AdsbStation {
    AdsbStation {
        horizontal_sigma_m: HORIZONTAL_SIGMA_M,
        vertical_sigma_m: VERTICAL_SIGMA_M,
        bad_fraction,
        ..AdsbStation::default()
    }
}

fn solve_referenced(
    scenario: &Scenario<4, 16, 8>,
    seed: u64,
    station: &AdsbStation,
) -> (Box<ReferencedProblem>, SolveReport<5>) {
    let problem: Box<ReferencedProblem> = Box::new(
        build_problem_referenced(
            scenario,
            &Xoshiro256PlusPlus::seed_from_u64(seed),
            station,
            &Xoshiro256PlusPlus::seed_from_u64(seed + 1_000_000),
            ProblemConfig::default(),
            TermSet::ALL,
        )
        .unwrap(),
    );
    let mut estimate = Estimate::from_plots(&*problem);
    let mut solver = Box::new(Solver::new());
    let report = solver.solve(&*problem, &mut estimate, &LmConfig::default());
    (problem, report)
}

/// Every estimated, observable term of every radar within 3 sigma of the truth, absolutely (the reference sets
/// the clock, so time biases carry no gauge shift). Returns how many terms were checked.
fn assert_within_three_sigma(report: &SolveReport<5>, scenario: &Scenario<4, 16, 8>) -> usize {
    let mut checked = 0;
    for (i, radar) in scenario.radars().iter().enumerate() {
        let estimate = &report.radars[i];
        assert_eq!(estimate.status, BiasStatus::Ok, "radar {i}: {estimate:?}");
        for term in Term::ALL {
            if let (Some(value), Some(sigma)) = (estimate.term(term), estimate.sigma(term)) {
                let error = (value - radar.errors.get(term)) / sigma;
                eprintln!("radar {i} {term:?}: {error:+.2} sigma");
                assert!(error.abs() < 3.0, "radar {i} {term:?}: {error} sigma");
                checked += 1;
            }
        }
    }
    checked
}

/// One radar alone has no second view to compare with; with ADS-B every one of its terms comes out.
#[test]
fn one_radar_with_adsb_gives_every_term() {
    let scenario = mixed(1);
    let (_, report) = solve_referenced(&scenario, 41, &station(0.0));
    assert!(report.termination.was_successful(), "{report:?}");
    assert_eq!(report.time_bias_gauge, TimeBiasGauge::Reference);
    assert_eq!(report.radars[1].status, BiasStatus::Reference);
    assert_eq!(report.radars[0].unobservable, TermSet::NONE, "{:?}", report.radars[0]);
    assert_eq!(assert_within_three_sigma(&report, &scenario), 6);
}

/// Four radars, ADS-B on the aircraft with a Mode S address and none on the others (the mixed scenario has
/// Mode-3/A-only aircraft): every term of every radar, time biases absolute.
#[test]
fn radars_and_adsb_and_mode_3a_only_aircraft_in_one_problem() {
    let scenario = mixed(4);
    assert!(scenario.flights().iter().any(|flight| flight.mode_s_address.is_none()));
    let (problem, report) = solve_referenced(&scenario, 42, &station(0.0));
    assert!(report.termination.was_successful(), "{report:?}");
    assert_eq!(report.time_bias_gauge, TimeBiasGauge::Reference);
    let radar_only_tracks = problem
        .tracks()
        .iter()
        .filter(|track| problem.plots()[track.plots()].iter().all(|tracked| tracked.radar < 4))
        .count();
    assert!(radar_only_tracks > 0, "every track has ADS-B");
    assert_eq!(assert_within_three_sigma(&report, &scenario), 4 * 6);
}

/// One report in a hundred two kilometres off (a faulty position source): the vertices are placed as without
/// them, the robust loss sets them aside, and the estimates stay where the clean reports put them, well inside
/// their sigma.
#[test]
fn bad_adsb_reports_do_not_move_the_estimates() {
    let scenario = mixed(2);
    let (clean_problem, clean) = solve_referenced(&scenario, 43, &station(0.0));
    let bad_station = station(0.01);
    let mut bad_reports = 0;
    scenario
        .run_adsb(
            &bad_station,
            &mut Xoshiro256PlusPlus::seed_from_u64(43 + 1_000_000),
            |report| {
                bad_reports += usize::from(report.bad);
            },
        )
        .unwrap();
    assert!(bad_reports > 10, "only {bad_reports} bad reports");
    let (dirty_problem, dirty) = solve_referenced(&scenario, 43, &bad_station);
    // A bad position must not read as a manoeuvre: the vertices stand where the clean reports put them.
    assert_eq!(clean_problem.vertex_times(), dirty_problem.vertex_times());
    assert!(dirty.termination.was_successful(), "{dirty:?}");
    assert!(
        dirty.radars[2].outliers >= bad_reports,
        "{} outliers of {bad_reports} bad",
        dirty.radars[2].outliers
    );
    for i in 0..2 {
        for term in Term::ALL {
            let (Some(a), Some(b), Some(sigma)) = (
                clean.radars[i].term(term),
                dirty.radars[i].term(term),
                clean.radars[i].sigma(term),
            ) else {
                continue;
            };
            let shift = (b - a) / sigma;
            assert!(shift.abs() < 0.2, "radar {i} {term:?} moved {shift} sigma");
        }
    }
    assert_within_three_sigma(&dirty, &scenario);
}

/// Over 30 noise draws of one radar with ADS-B, the RMS of (error / reported sigma) of each term lies in
/// [0.75, 1.3]: the sigmas a referenced solve reports are the spread it has.
#[test]
fn referenced_sigmas_match_the_spread_over_noise_draws() {
    const SEEDS: u64 = 30;
    let scenario = mixed(1);
    let mut sums = [0.0; 6];
    for seed in 0..SEEDS {
        let (_, report) = solve_referenced(&scenario, 7000 + seed, &station(0.0));
        assert!(report.termination.was_successful(), "seed {seed}: {report:?}");
        for term in Term::ALL {
            let value = report.radars[0].term(term).expect("observable");
            let sigma = report.radars[0].sigma(term).expect("observable");
            sums[term.index()] += ((value - scenario.radars()[0].errors.get(term)) / sigma).powi(2);
        }
    }
    for term in Term::ALL {
        let ratio = (sums[term.index()] / SEEDS as f64).sqrt();
        eprintln!("{term:?}: RMS(error / sigma) = {ratio:.3}");
        assert!((0.75..=1.3).contains(&ratio), "{term:?}: RMS(error / sigma) = {ratio}");
    }
}
