//! `azbias demo`: the whole estimation on a built-in simulated scenario, with nothing to set up.

use std::process::ExitCode;
use std::time::Instant;

use azbias_core::problem::{Problem, ProblemConfig};
use azbias_core::scenario::build_problem;
use azbias_core::sim::Scenario;
use azbias_core::solve::hooke_jeeves::{HookeJeeves, HookeJeevesConfig};
use azbias_core::solve::lm::{LevenbergMarquardt, LmConfig};
use azbias_core::solve::{Estimate, SolveReport};
use rand_core::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::Serialize;

/// Capacities of the demo problem: 3 radars, 1 aircraft, room for 20 min of plots.
type DemoProblem = Problem<3, 1, 256, 2048>;

/// Names of the demo's radar sites (see the simulator's presets).
const SITE_NAMES: [&str; 3] = ["A (Koltsovo)", "B (north-west)", "C (south)"];

#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum SolverChoice {
    /// Structured Levenberg–Marquardt (default).
    Lm,
    /// Hooke–Jeeves pattern search with Monte-Carlo perturbations, the source's method.
    HookeJeeves,
}

#[derive(Debug, clap::Args)]
pub struct DemoArgs {
    /// Seed of the simulated noise.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Print the result as JSON.
    #[arg(long)]
    json: bool,
    #[arg(long, value_enum, default_value_t = SolverChoice::Lm)]
    solver: SolverChoice,
}

#[derive(Serialize)]
struct RadarLine {
    name: &'static str,
    status: String,
    plots: usize,
    azimuth_bias_deg: Option<f64>,
    azimuth_bias_sigma_deg: Option<f64>,
    true_azimuth_bias_deg: f64,
}

#[derive(Serialize)]
struct DemoOutput {
    seed: u64,
    solver: String,
    termination: String,
    iterations: usize,
    plots: usize,
    unknowns: usize,
    residual_variance: f64,
    solve_ms: f64,
    radars: Vec<RadarLine>,
}

pub fn run(args: &DemoArgs) -> ExitCode {
    let scenario = match Scenario::<3, 1, 3>::demo() {
        Ok(scenario) => scenario,
        Err(e) => {
            eprintln!("azbias demo: scenario: {e}");
            return ExitCode::FAILURE;
        }
    };
    let rng = Xoshiro256PlusPlus::seed_from_u64(args.seed);
    let problem: Box<DemoProblem> = match build_problem(&scenario, &rng, ProblemConfig::default()) {
        Ok(problem) => Box::new(problem),
        Err(e) => {
            eprintln!("azbias demo: {e}");
            return ExitCode::FAILURE;
        }
    };
    let started = Instant::now();
    let mut estimate = Estimate::from_plots(&*problem);
    let report: SolveReport<3> = match args.solver {
        SolverChoice::Lm => LevenbergMarquardt::new().solve(&problem, &mut estimate, &LmConfig::default()),
        SolverChoice::HookeJeeves => {
            // The search's random perturbations draw from their own stream, seeded from the demo's seed.
            let mut search_rng = Xoshiro256PlusPlus::seed_from_u64(args.seed ^ 0x5eed);
            HookeJeeves::new().solve(&problem, &mut estimate, &HookeJeevesConfig::default(), &mut search_rng)
        }
    };
    let solve_ms = started.elapsed().as_secs_f64() * 1e3;

    let truths = scenario.biases_rad();
    let output = DemoOutput {
        seed: args.seed,
        solver: format!("{:?}", report.solver),
        termination: format!("{:?}", report.termination),
        iterations: report.iterations,
        plots: report.plots,
        unknowns: report.unknowns,
        residual_variance: report.residual_variance,
        solve_ms,
        radars: report
            .radars
            .iter()
            .zip(truths.iter())
            .zip(SITE_NAMES)
            .map(|((radar, truth), name)| RadarLine {
                name,
                status: format!("{:?}", radar.status),
                plots: radar.plots,
                azimuth_bias_deg: radar.azimuth_bias_rad().map(f64::to_degrees),
                azimuth_bias_sigma_deg: radar.azimuth_bias_sigma_rad().map(f64::to_degrees),
                true_azimuth_bias_deg: truth.to_degrees(),
            })
            .collect(),
    };
    if args.json {
        match serde_json::to_string_pretty(&output) {
            Ok(text) => println!("{text}"),
            Err(e) => {
                eprintln!("azbias demo: {e}");
                return ExitCode::FAILURE;
            }
        }
    } else {
        print_table(&output);
    }
    ExitCode::SUCCESS
}

fn print_table(output: &DemoOutput) {
    println!(
        "azbias demo: 3 radars, one aircraft for 20 min (straight, 180 deg turn, straight), seed {}",
        output.seed
    );
    println!(
        "{} plots, {} unknowns; {} {} after {} iterations in {:.2} ms; residual variance {:.3}",
        output.plots,
        output.unknowns,
        output.solver,
        output.termination,
        output.iterations,
        output.solve_ms,
        output.residual_variance
    );
    println!();
    println!(
        "{:<16} {:>6} {:>12} {:>12} {:>12} {:>8}",
        "radar", "plots", "true (deg)", "est. (deg)", "1-sigma", "error/s"
    );
    for radar in &output.radars {
        match (radar.azimuth_bias_deg, radar.azimuth_bias_sigma_deg) {
            (Some(bias), Some(sigma)) => println!(
                "{:<16} {:>6} {:>+12.4} {:>+12.4} {:>12.4} {:>+8.2}",
                radar.name,
                radar.plots,
                radar.true_azimuth_bias_deg,
                bias,
                sigma,
                (bias - radar.true_azimuth_bias_deg) / sigma
            ),
            _ => println!(
                "{:<16} {:>6} {:>+12.4} {:>12}",
                radar.name, radar.plots, radar.true_azimuth_bias_deg, radar.status
            ),
        }
    }
}
