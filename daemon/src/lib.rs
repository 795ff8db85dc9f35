//! The azbias station daemon as a library: the pipeline config -> feed -> recording -> decode -> associate ->
//! station -> report (and checkpoint), which the `azbias` binary, its tests and its benchmarks call directly.
//! [`cli`] holds one module per command; `main.rs` only parses arguments and dispatches.

pub mod associate;
pub mod checkpoint;
pub mod cli;
pub mod config;
pub mod decode;
pub mod feed;
pub mod metrics;
pub mod recording;
pub mod report;
pub mod station;
pub mod svg;
