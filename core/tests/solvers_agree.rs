//! Hooke–Jeeves and Levenberg–Marquardt minimise the same cost: on the paper-size problem they must reach the
//! same minimum.

use azbias_core::problem::{Problem, ProblemConfig};
use azbias_core::radar::Term;
use azbias_core::scenario::build_problem;
use azbias_core::sim::PaperScenario;
use azbias_core::solve::hooke_jeeves::{HookeJeeves, HookeJeevesConfig};
use azbias_core::solve::lm::{LevenbergMarquardt, LmConfig};
use azbias_core::solve::Estimate;
use azbias_core::storage::Fixed;
use rand_core::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

type PaperProblem = Problem<4, Fixed<3, 256, 2048>>;

#[test]
fn hooke_jeeves_reaches_the_levenberg_marquardt_minimum() {
    let scenario = PaperScenario::paper_size().unwrap();
    let config = ProblemConfig {
        vertex_spacing_s: 14.0,
        ..ProblemConfig::default()
    };
    let problem: Box<PaperProblem> =
        Box::new(build_problem(&scenario, &Xoshiro256PlusPlus::seed_from_u64(42), config).unwrap());

    let mut lm_estimate = Estimate::from_plots(&*problem);
    let lm =
        LevenbergMarquardt::<4, Fixed<3, 256, 2048>>::new().solve(&problem, &mut lm_estimate, &LmConfig::default());
    assert!(lm.termination.was_successful(), "{lm:?}");

    let mut hj_estimate = Estimate::from_plots(&*problem);
    let mut search_rng = Xoshiro256PlusPlus::seed_from_u64(7);
    let hj = HookeJeeves::<4, Fixed<3, 256, 2048>>::new().solve(
        &problem,
        &mut hj_estimate,
        &HookeJeevesConfig::default(),
        &mut search_rng,
    );
    assert!(hj.termination.was_successful(), "{hj:?}");

    let relative = (hj.cost - lm.cost).abs() / lm.cost;
    eprintln!(
        "unknowns {}, plots {}: LM cost {} ({} iterations), HJ cost {} ({} sweeps), relative difference {relative:e}",
        lm.unknowns, lm.plots, lm.cost, lm.iterations, hj.cost, hj.iterations
    );
    assert!(
        relative < 1e-6,
        "LM {} vs HJ {}: relative {relative:e}",
        lm.cost,
        hj.cost
    );
    let mut worst_sigmas: f64 = 0.0;
    for (i, (a, b)) in lm.radars.iter().zip(hj.radars.iter()).enumerate() {
        assert!(a.azimuth_bias_rad().is_some(), "radar {i}: {a:?}");
        assert_eq!(a.unobservable, b.unobservable, "radar {i}");
        for term in Term::ALL {
            if let (Some(x), Some(y), Some(sigma)) = (a.term(term), b.term(term), a.sigma(term)) {
                // Same minimum: every term agrees to a small fraction of its uncertainty.
                assert!(
                    (x - y).abs() < 0.05 * sigma,
                    "radar {i} {term:?}: LM {x} vs HJ {y}, sigma {sigma}"
                );
                worst_sigmas = worst_sigmas.max((x - y).abs() / sigma);
            }
        }
    }
    eprintln!("every term within {worst_sigmas:e} of its sigma of LM's");
}
