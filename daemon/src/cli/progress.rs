//! Progress of the commands that read whole recordings (`estimate`, `decode`): a bar over the recordings' bytes
//! with throughput and ETA on stderr when stderr is a terminal, and nothing at all when it is not, so logs, pipes
//! and the journal stay clean.

use std::io::IsTerminal;
use std::path::PathBuf;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// The bar's line: done/total, throughput, time left.
const TEMPLATE: &str = "{wide_bar} {bytes}/{total_bytes} {binary_bytes_per_sec} ETA {eta}";

/// A bar over the total size of `paths` (unreadable ones count zero: their error is reported when read), hidden
/// unless stderr is a terminal.
pub fn over_files(paths: &[PathBuf]) -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let total = paths
        .iter()
        .filter_map(|path| std::fs::metadata(path).ok())
        .map(|metadata| metadata.len())
        .sum();
    let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
    if let Ok(style) = ProgressStyle::with_template(TEMPLATE) {
        bar.set_style(style);
    }
    bar
}
