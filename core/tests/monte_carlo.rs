//! Honest uncertainty of the source's model: over many noise draws of radars whose only error is an azimuth bias,
//! estimated alone, the spread of the estimates around the truth matches the 1-sigma the solver reports. The
//! whole error model's Monte-Carlo test is in `full_model.rs`.

use azbias_core::problem::{Problem, ProblemConfig};
use azbias_core::radar::{Term, TermSet};
use azbias_core::scenario::build_problem_estimating;
use azbias_core::sim::{azimuth_bias_only, Scenario, TestOptions, STANDARD_ERRORS};
use azbias_core::solve::lm::{LevenbergMarquardt, LmConfig};
use azbias_core::solve::Estimate;
use azbias_core::storage::Fixed;
use rand_core::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

const SEEDS: u64 = 60;

#[test]
fn reported_sigma_matches_empirical_spread() {
    let options = TestOptions {
        errors: azimuth_bias_only(STANDARD_ERRORS),
        ..TestOptions::default()
    };
    let scenario = Scenario::<3, 1, 3>::demo_with(&options).unwrap();
    let azimuth_only = TermSet::of(&[Term::AzimuthBias]);
    let truth = scenario.biases_rad();
    let mut squared_errors = [0.0; 3];
    let mut squared_sigmas = [0.0; 3];
    let mut solver = LevenbergMarquardt::<3, Fixed<1, 256, 2048>>::new();
    for seed in 0..SEEDS {
        let rng = Xoshiro256PlusPlus::seed_from_u64(1000 + seed);
        let problem: Problem<3, Fixed<1, 256, 2048>> =
            build_problem_estimating(&scenario, &rng, ProblemConfig::default(), azimuth_only).unwrap();
        let mut estimate = Estimate::from_plots(&problem);
        let report = solver.solve(&problem, &mut estimate, &LmConfig::default());
        assert!(report.termination.was_successful(), "seed {seed}: {report:?}");
        for (i, radar) in report.radars.iter().enumerate() {
            let error = radar.azimuth_bias_rad().unwrap() - truth[i];
            squared_errors[i] += error * error;
            squared_sigmas[i] += radar.azimuth_bias_sigma_rad().unwrap().powi(2);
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
