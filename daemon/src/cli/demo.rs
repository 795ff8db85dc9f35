//! `azbias demo`: the whole estimation on a built-in simulated scenario, with nothing to set up.

use std::process::ExitCode;
use std::time::Instant;

use azbias_core::problem::{Problem, ProblemConfig};
use azbias_core::radar::{RadarErrors, Term};
use azbias_core::scenario::build_problem;
use azbias_core::sim::Scenario;
use azbias_core::solve::hooke_jeeves::{HookeJeeves, HookeJeevesConfig};
use azbias_core::solve::lm::{LevenbergMarquardt, LmConfig};
use azbias_core::solve::{Estimate, SolveReport, TimeBiasGauge};
use azbias_core::storage::Growable;
use rand_core::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::Serialize;

/// The demo problem: 3 radars, in storage as large as its aircraft's plots need.
type DemoProblem = Problem<3, Growable>;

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
    /// Every term of the error model: the truth (time biases in the report's gauge), the estimate and its sigma.
    terms: Vec<TermLine>,
}

#[derive(Serialize)]
struct TermLine {
    /// The report key's stem (`range_bias`, ...).
    term: &'static str,
    /// `deg`, `m`, `s` or `1`.
    unit: &'static str,
    truth: f64,
    estimate: Option<f64>,
    sigma: Option<f64>,
}

/// A term's unit in reports, and the factor from the core's unit to it.
fn unit(term: Term) -> (&'static str, f64) {
    match term {
        Term::AzimuthBias | Term::EccentricitySin | Term::EccentricityCos => ("deg", 180.0 / std::f64::consts::PI),
        Term::RangeBias => ("m", 1.0),
        Term::RangeGain => ("1", 1.0),
        Term::TimeBias => ("s", 1.0),
    }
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
    let problem: DemoProblem = match build_problem(&scenario, &rng, ProblemConfig::default()) {
        Ok(problem) => problem,
        Err(e) => {
            eprintln!("azbias demo: {e}");
            return ExitCode::FAILURE;
        }
    };
    let started = Instant::now();
    let mut estimate = Estimate::from_plots(&problem);
    let report: SolveReport<3> = match args.solver {
        SolverChoice::Lm => {
            LevenbergMarquardt::<3, Growable>::new().solve(&problem, &mut estimate, &LmConfig::default())
        }
        SolverChoice::HookeJeeves => {
            // The search's random perturbations draw from their own stream, seeded from the demo's seed.
            let mut search_rng = Xoshiro256PlusPlus::seed_from_u64(args.seed ^ 0x5eed);
            HookeJeeves::<3, Growable>::new().solve(
                &problem,
                &mut estimate,
                &HookeJeevesConfig::default(),
                &mut search_rng,
            )
        }
    };
    let solve_ms = started.elapsed().as_secs_f64() * 1e3;

    let truths: Vec<RadarErrors> = scenario.radars().iter().map(|radar| radar.errors).collect();
    // Without a reference the time biases are known up to a common shift: the truth in the same gauge.
    let mean_time_bias = match report.time_bias_gauge {
        TimeBiasGauge::MeanZero => truths.iter().map(|t| t.time_bias_s).sum::<f64>() / truths.len() as f64,
        TimeBiasGauge::Reference | TimeBiasGauge::NotEstimated => 0.0,
    };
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
                true_azimuth_bias_deg: truth.azimuth_bias_rad.to_degrees(),
                terms: Term::ALL
                    .iter()
                    .map(|&term| {
                        let (unit, factor) = unit(term);
                        let shift = if term == Term::TimeBias { mean_time_bias } else { 0.0 };
                        TermLine {
                            term: crate::report::term_name(term),
                            unit,
                            truth: (truth.get(term) - shift) * factor,
                            estimate: radar.term(term).map(|v| v * factor),
                            sigma: radar.sigma(term).map(|v| v * factor),
                        }
                    })
                    .collect(),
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
        "{:<16} {:>6} {:<16} {:>12} {:>12} {:>12} {:>8}",
        "radar", "plots", "term", "true", "estimate", "1-sigma", "error/s"
    );
    for radar in &output.radars {
        for line in &radar.terms {
            let term = format!("{} ({})", line.term, line.unit);
            match (line.estimate, line.sigma) {
                (Some(estimate), Some(sigma)) => println!(
                    "{:<16} {:>6} {:<16} {:>+12.5} {:>+12.5} {:>12.5} {:>+8.2}",
                    radar.name,
                    radar.plots,
                    term,
                    line.truth,
                    estimate,
                    sigma,
                    (estimate - line.truth) / sigma
                ),
                _ => println!(
                    "{:<16} {:>6} {:<16} {:>+12.5} {:>12}",
                    radar.name, radar.plots, term, line.truth, "unobservable"
                ),
            }
        }
    }
}
