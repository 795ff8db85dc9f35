//! One module per `azbias` command: its arguments (clap) and its `run`.

pub mod decode;
pub mod demo;
pub mod estimate;
pub mod generate;
pub mod plot;
mod progress;
pub mod run;
pub mod simulate;
pub mod validate;

use std::path::Path;

use crate::recording::{Detection, Format};

/// The format `estimate` and `decode` read a recording in: the one given, else the one detected, else raw data
/// blocks (said on stderr).
fn format_to_read(path: &Path, given: Option<Format>, detection: Option<&Detection>) -> Format {
    given
        .or(detection.map(|detection| detection.format))
        .unwrap_or_else(|| {
            eprintln!(
                "{}: format not recognised, reading it as raw data blocks (see --format)",
                path.display()
            );
            Format::Raw
        })
}
