//! `azbias`: radar azimuth bias estimation from ASTERIX plots.

use std::process::ExitCode;

use azbias::cli::{decode, demo, estimate, generate, plot, run, simulate, validate};
use clap::{CommandFactory, Parser, Subcommand};

/// `azbias --version`: the crate's version and the commit it was built from (`unknown` outside a git tree).
const VERSION: &str = concat!(env!("CARGO_PKG_VERSION"), " (commit ", env!("AZBIAS_BUILD_COMMIT"), ")");

#[derive(Debug, Parser)]
#[command(
    name = "azbias",
    version = VERSION,
    about = "Finds radars' azimuth biases from their plots of shared aircraft"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Simulate three radars watching one aircraft, estimate their biases, and compare with the truth.
    Demo(demo::DemoArgs),
    /// Print the records of ASTERIX recordings (raw, pcap, pcapng, FINAL, GPS, ORADIS) as JSON lines.
    Decode(decode::DecodeArgs),
    /// Simulate a scenario as a radar feed: to a recording, UDP or a serial port, with its truth and a config.
    // Boxed: its arguments (the ADS-B station's too) outweigh every other command's.
    Simulate(Box<simulate::SimulateArgs>),
    /// The station daemon: live feeds, periodic solves, bias reports (stops cleanly on SIGINT/SIGTERM).
    Run(run::RunArgs),
    /// Check a configuration file and explain each problem.
    Validate(validate::ValidateArgs),
    /// Estimate the biases from recordings with the station's pipeline; prints the report (JSON) to stdout.
    Estimate(estimate::EstimateArgs),
    /// Draw a daemon's report history (JSON lines): every term of every radar over time, with its 1-sigma band.
    Plot(plot::PlotArgs),
    /// Write the man pages or a shell's completions (a packaging step).
    #[command(hide = true)]
    Generate(generate::GenerateArgs),
}

/// Stack of rayon's workers, which run every solve ([`azbias_core::solve::Fork::run`]): the main thread's,
/// where solves ran before, rather than rayon's 2 MiB. A window of sixteen radars keeps several dense term
/// matrices of 50 KB on the stack.
const SOLVE_STACK_BYTES: usize = 8 << 20;

fn main() -> ExitCode {
    if let Err(error) = rayon_core::ThreadPoolBuilder::new()
        .stack_size(SOLVE_STACK_BYTES)
        .build_global()
    {
        eprintln!("azbias: the solve threads keep rayon's default stack: {error}");
    }
    match Cli::parse().command {
        Command::Demo(args) => demo::run(&args),
        Command::Decode(args) => decode::run(&args),
        Command::Simulate(args) => simulate::run(&args),
        Command::Run(args) => run::run(&args),
        Command::Validate(args) => validate::run(&args),
        Command::Estimate(args) => estimate::run(&args),
        Command::Plot(args) => plot::run(&args),
        Command::Generate(args) => generate::run(&args, Cli::command()),
    }
}
