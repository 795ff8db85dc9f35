//! `azbias plot REPORTS.jsonl --svg FILE`: a daemon's report history as a picture, every term of every radar over
//! time with its 1-sigma band ([`crate::svg::history`]). Lines that are not reports (a truncated last line, a
//! foreign line) are named on stderr and left out.

use std::path::PathBuf;
use std::process::ExitCode;

use crate::report::Report;

/// Arguments of `azbias plot`.
#[derive(Debug, clap::Args)]
pub struct PlotArgs {
    /// Report lines (JSON lines, as `azbias run` appends them to `[report] path`).
    pub reports: PathBuf,
    /// Write the picture here (SVG).
    #[arg(long)]
    pub svg: PathBuf,
}

/// Runs `azbias plot`: exit 1 when the file cannot be read, holds no report, or the picture cannot be written.
pub fn run(args: &PlotArgs) -> ExitCode {
    let text = match std::fs::read_to_string(&args.reports) {
        Ok(text) => text,
        Err(error) => {
            eprintln!("{}: {error}", args.reports.display());
            return ExitCode::FAILURE;
        }
    };
    let mut reports = Vec::new();
    let mut times = Vec::new();
    for (index, line) in text.lines().enumerate().filter(|(_, line)| !line.trim().is_empty()) {
        let parsed = serde_json::from_str::<Report>(line)
            .map_err(|error| error.to_string())
            .and_then(|report| match humantime::parse_rfc3339(&report.time_utc) {
                Ok(time) => Ok((report, time)),
                Err(error) => Err(format!("time_utc {:?}: {error}", report.time_utc)),
            });
        match parsed {
            Ok((report, time)) => {
                reports.push(report);
                times.push(time);
            }
            Err(error) => eprintln!(
                "{}:{}: not a report, left out: {error}",
                args.reports.display(),
                index + 1
            ),
        }
    }
    let svg = match crate::svg::history(&reports, &times) {
        Ok(svg) => svg,
        Err(error) => {
            eprintln!("{}: {error}", args.reports.display());
            return ExitCode::FAILURE;
        }
    };
    match std::fs::write(&args.svg, svg) {
        Ok(()) => {
            eprintln!(
                "azbias plot: {} reports drawn into {}",
                reports.len(),
                args.svg.display()
            );
            ExitCode::SUCCESS
        }
        Err(error) => {
            eprintln!("{}: {error}", args.svg.display());
            ExitCode::FAILURE
        }
    }
}
