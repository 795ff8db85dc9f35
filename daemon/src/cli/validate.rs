//! `azbias validate FILE`: checks a configuration and explains each problem.

use std::path::PathBuf;
use std::process::ExitCode;

use crate::config::Config;

/// Arguments of `azbias validate`.
#[derive(Debug, clap::Args)]
pub struct ValidateArgs {
    /// The configuration file to check.
    pub config: PathBuf,
}

/// Runs `azbias validate`: prints each problem (stderr) and fails if there is any.
pub fn run(args: &ValidateArgs) -> ExitCode {
    match Config::load(&args.config) {
        Ok(config) => {
            println!(
                "{}: ok ({} radars, {} references, {} feeds, window {} s, period {} s)",
                args.config.display(),
                config.station.radars.len(),
                config.station.references.len(),
                config.feeds.len(),
                config.station.estimator.window_s,
                config.station.estimator.period_s
            );
            ExitCode::SUCCESS
        }
        Err(error) => {
            eprintln!("{error}");
            if !error.problems().is_empty() {
                eprintln!("{}: {} problem(s)", args.config.display(), error.problems().len());
            }
            ExitCode::FAILURE
        }
    }
}
