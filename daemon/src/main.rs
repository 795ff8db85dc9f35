//! `azbias`: radar azimuth bias estimation from ASTERIX plots.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod decode;
mod demo;
mod recording;

#[derive(Debug, Parser)]
#[command(name = "azbias", version, about = "Finds radars' azimuth biases from their plots of shared aircraft")]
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
}

fn main() -> ExitCode {
    match Cli::parse().command {
        Command::Demo(args) => demo::run(&args),
        Command::Decode(args) => decode::run(&args),
    }
}
