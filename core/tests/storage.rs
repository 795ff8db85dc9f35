//! The storage is where the buffers live, not what is computed: the same plots in fixed and in growable storage
//! give the same estimate and report, bit for bit, from both solvers; and fixed storage refuses what it cannot
//! hold while growable storage takes it.
#![cfg(feature = "alloc")]

use azbias_core::problem::{Problem, ProblemConfig, ProblemError};
use azbias_core::scenario::{build_problem, ScenarioError};
use azbias_core::sim::{Scenario, TestOptions};
use azbias_core::solve::hooke_jeeves::{HookeJeeves, HookeJeevesConfig};
use azbias_core::solve::lm::{LevenbergMarquardt, LmConfig};
use azbias_core::solve::{Estimate, SolveReport};
use azbias_core::storage::{Fixed, Growable, Storage};
use rand_core::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

type Roomy = Fixed<4, 1024, 4096>;

fn scenario() -> Scenario<3, 4, 8> {
    Scenario::straight(
        &TestOptions {
            radars: 3,
            ..TestOptions::default()
        },
        2,
    )
    .unwrap()
}

fn problem<S: Storage>() -> Result<Problem<3, S>, ScenarioError> {
    build_problem(
        &scenario(),
        &Xoshiro256PlusPlus::seed_from_u64(5),
        ProblemConfig::default(),
    )
}

fn solve_lm<S: Storage>(problem: &Problem<3, S>) -> (SolveReport<3>, Estimate<3, S>) {
    let mut estimate = Estimate::from_plots(problem);
    let report = LevenbergMarquardt::<3, S>::new().solve(problem, &mut estimate, &LmConfig::default());
    (report, estimate)
}

fn solve_hooke_jeeves<S: Storage>(problem: &Problem<3, S>) -> (SolveReport<3>, Estimate<3, S>) {
    let mut estimate = Estimate::from_plots(problem);
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(9);
    let report = HookeJeeves::<3, S>::new().solve(problem, &mut estimate, &HookeJeevesConfig::default(), &mut rng);
    (report, estimate)
}

/// Both estimates' unknowns as one list, for a bitwise comparison.
fn unknowns<S: Storage>(estimate: &Estimate<3, S>) -> Vec<f64> {
    let vertices = estimate.vertices.iter().flat_map(|v| v.iter().copied());
    let terms = estimate
        .radar_errors
        .iter()
        .flat_map(|e| azbias_core::radar::Term::ALL.map(|t| e.get(t)));
    vertices
        .chain(terms)
        .chain(estimate.altitude_offsets_m.iter().copied())
        .collect()
}

#[test]
fn fixed_and_growable_storage_solve_alike() {
    let fixed: Box<Problem<3, Roomy>> = Box::new(problem().unwrap());
    let growable: Problem<3, Growable> = problem().unwrap();
    assert_eq!(fixed.plots(), growable.plots());
    assert_eq!(fixed.vertex_times(), growable.vertex_times());
    assert!(fixed.tracks().len() >= 2, "{} tracks", fixed.tracks().len());

    let (fixed_report, fixed_estimate) = solve_lm(&*fixed);
    let (growable_report, growable_estimate) = solve_lm(&growable);
    assert!(fixed_report.termination.was_successful(), "{fixed_report:?}");
    assert_eq!(fixed_report, growable_report);
    assert_eq!(unknowns(&fixed_estimate), unknowns(&growable_estimate));

    let (fixed_report, fixed_estimate) = solve_hooke_jeeves(&*fixed);
    let (growable_report, growable_estimate) = solve_hooke_jeeves(&growable);
    assert!(fixed_report.termination.was_successful(), "{fixed_report:?}");
    assert_eq!(fixed_report, growable_report);
    assert_eq!(unknowns(&fixed_estimate), unknowns(&growable_estimate));
}

#[test]
fn fixed_storage_refuses_what_growable_storage_takes() {
    let growable: Problem<3, Growable> = problem().unwrap();
    let plots = growable.plots().len();
    let vertices = growable.vertex_count();
    // Too few plots (an aircraft has more than 64), vertices or tracks for the scenario.
    let refused = [
        problem::<Fixed<4, 1024, 64>>().err(),
        problem::<Fixed<4, 8, 4096>>().err(),
        problem::<Fixed<1, 1024, 4096>>().err(),
    ];
    assert!(plots > 64 && vertices > 8, "{plots} plots, {vertices} vertices");
    let expected = [
        ProblemError::TooManyPlots,
        ProblemError::TooManyVertices,
        ProblemError::TooManyTracks,
    ];
    for (refused, expected) in refused.into_iter().zip(expected) {
        assert!(
            matches!(refused, Some(ScenarioError::Problem(error)) if error == expected),
            "{refused:?}, expected {expected:?}"
        );
    }
}
