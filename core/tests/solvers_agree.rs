//! Hooke–Jeeves and Levenberg–Marquardt minimise the same cost: on the paper-size problem they must reach the
//! same minimum.

use azbias_core::paper::PAPER_VERTEX_SPACING_S;
use azbias_core::problem::{Problem, ProblemConfig};
use azbias_core::radar::Term;
use azbias_core::scenario::build_problem;
use azbias_core::sim::{PaperScenario, STANDARD_ERRORS};
use azbias_core::solve::hooke_jeeves::{HookeJeeves, HookeJeevesConfig};
use azbias_core::solve::lm::{LevenbergMarquardt, LmConfig};
use azbias_core::solve::Estimate;
use azbias_core::storage::Fixed;
use rand_core::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

type PaperProblem = Problem<4, Fixed<3, 256, 2048>>;

/// Solves `problem` from the plots with both solvers and asserts they reached the same minimum: the costs to a
/// relative 1e-6 and every term to 5 % of its sigma. Returns the worst term difference, in sigmas.
fn assert_same_minimum(problem: &PaperProblem, what: &str) -> f64 {
    let mut lm_estimate = Estimate::from_plots(problem);
    let lm = LevenbergMarquardt::<4, Fixed<3, 256, 2048>>::new().solve(problem, &mut lm_estimate, &LmConfig::default());
    assert!(lm.termination.was_successful(), "{what}: {lm:?}");

    let mut hj_estimate = Estimate::from_plots(problem);
    let mut search_rng = Xoshiro256PlusPlus::seed_from_u64(7);
    let hj = HookeJeeves::<4, Fixed<3, 256, 2048>>::new().solve(
        problem,
        &mut hj_estimate,
        &HookeJeevesConfig::default(),
        &mut search_rng,
    );
    assert!(hj.termination.was_successful(), "{what}: {hj:?}");

    let relative = (hj.cost - lm.cost).abs() / lm.cost;
    eprintln!(
        "{what}: unknowns {}, plots {}: LM cost {} ({} iterations), HJ cost {} ({} sweeps), relative difference \
         {relative:e}",
        lm.unknowns, lm.plots, lm.cost, lm.iterations, hj.cost, hj.iterations
    );
    assert!(
        relative < 1e-6,
        "{what}: LM {} vs HJ {}: relative {relative:e}",
        lm.cost,
        hj.cost
    );
    let mut worst_sigmas: f64 = 0.0;
    for (i, (a, b)) in lm.radars.iter().zip(hj.radars.iter()).enumerate() {
        assert!(a.azimuth_bias_rad().is_some(), "{what}, radar {i}: {a:?}");
        assert_eq!(a.unobservable, b.unobservable, "{what}, radar {i}");
        for term in Term::ALL {
            if let (Some(x), Some(y), Some(sigma)) = (a.term(term), b.term(term), a.sigma(term)) {
                // Same minimum: every term agrees to a small fraction of its uncertainty.
                assert!(
                    (x - y).abs() < 0.05 * sigma,
                    "{what}, radar {i} {term:?}: LM {x} vs HJ {y}, sigma {sigma}"
                );
                worst_sigmas = worst_sigmas.max((x - y).abs() / sigma);
            }
        }
    }
    worst_sigmas
}

#[test]
fn hooke_jeeves_reaches_the_levenberg_marquardt_minimum() {
    let scenario = PaperScenario::paper_size().unwrap();
    let config = ProblemConfig {
        vertex_spacing_s: 14.0,
        ..ProblemConfig::default()
    };
    let problem: Box<PaperProblem> =
        Box::new(build_problem(&scenario, &Xoshiro256PlusPlus::seed_from_u64(42), config).unwrap());
    let worst_sigmas = assert_same_minimum(&problem, "seed 42");
    eprintln!("every term within {worst_sigmas:e} of its sigma of LM's");
}

/// Where Hooke–Jeeves cuts its step sizes short, it must still end at LM's minimum: the whole error model on the
/// paper-size flights over eight noise seeds, and the azimuth-only errors at noise seed 100, where cutting the
/// first step sizes short too (before the gains fell as near a quadratic minimum) left a track among its
/// outliers, 61 above LM's cost.
#[test]
fn hooke_jeeves_reaches_the_levenberg_marquardt_minimum_where_it_cuts_step_sizes_short() {
    let whole_model = || {
        let mut scenario = PaperScenario::paper_size().unwrap();
        for (radar, errors) in scenario.radars_mut().iter_mut().zip(STANDARD_ERRORS) {
            radar.errors = errors;
        }
        scenario
    };
    let cases = (1..=8).map(|seed| (whole_model(), seed, "whole model")).chain([(
        PaperScenario::paper_size().unwrap(),
        100,
        "azimuth only",
    )]);
    let config = ProblemConfig {
        vertex_spacing_s: PAPER_VERTEX_SPACING_S,
        ..ProblemConfig::default()
    };
    let mut worst_sigmas: f64 = 0.0;
    for (scenario, seed, errors) in cases {
        let noise = Xoshiro256PlusPlus::seed_from_u64(seed);
        let problem: Box<PaperProblem> = Box::new(build_problem(&scenario, &noise, config).unwrap());
        worst_sigmas = worst_sigmas.max(assert_same_minimum(&problem, &format!("{errors}, seed {seed}")));
    }
    eprintln!("every term within {worst_sigmas:e} of its sigma of LM's");
}
