//! Honest uncertainty: over many noise draws, the spread of the estimated biases around the truth matches the
//! 1-sigma the solver reports.

use azbias_core::problem::{Problem, ProblemConfig};
use azbias_core::scenario::build_problem;
use azbias_core::sim::Scenario;
use azbias_core::solve::lm::{LevenbergMarquardt, LmConfig};
use azbias_core::solve::Estimate;
use rand_core::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

const SEEDS: u64 = 60;

#[test]
fn reported_sigma_matches_empirical_spread() {
    let scenario = Scenario::<3, 1, 3>::demo().unwrap();
    let truth = scenario.biases_rad();
    let mut squared_errors = [0.0; 3];
    let mut squared_sigmas = [0.0; 3];
    let mut solver = LevenbergMarquardt::<3, 1, 256>::new();
    for seed in 0..SEEDS {
        let rng = Xoshiro256PlusPlus::seed_from_u64(1000 + seed);
        let problem: Problem<3, 1, 256, 2048> = build_problem(&scenario, &rng, ProblemConfig::default()).unwrap();
        let mut estimate = Estimate::from_plots(&problem);
        let report = solver.solve(&problem, &mut estimate, &LmConfig::default());
        assert!(report.termination.was_successful(), "seed {seed}: {report:?}");
        for (i, radar) in report.radars.iter().enumerate() {
            let error = radar.azimuth_bias_rad.unwrap() - truth[i];
            squared_errors[i] += error * error;
            squared_sigmas[i] += radar.azimuth_bias_sigma_rad.unwrap().powi(2);
        }
    }
    for i in 0..3 {
        let empirical = (squared_errors[i] / SEEDS as f64).sqrt();
        let reported = (squared_sigmas[i] / SEEDS as f64).sqrt();
        let ratio = empirical / reported;
        eprintln!(
            "radar {i}: empirical RMS error {:.5} deg, reported sigma {:.5} deg, ratio {ratio:.3}",
            empirical.to_degrees(),
            reported.to_degrees()
        );
        assert!(
            (1.0 / 1.5..1.5).contains(&ratio),
            "radar {i}: empirical/reported = {ratio}"
        );
    }
}
