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
