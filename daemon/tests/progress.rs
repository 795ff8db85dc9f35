//! `azbias estimate` and `azbias decode` draw a progress bar (bytes, throughput, ETA) on stderr only when stderr
//! is a terminal: piped, stderr carries no bar at all; under a pseudo-terminal (util-linux `script`), it does.

use std::path::Path;
use std::process::{Command, Output};

const AZBIAS: &str = env!("CARGO_BIN_EXE_azbias");

fn succeeded(output: Output) -> Output {
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    output
}

/// A simulated recording and its matching configuration in `dir`.
fn simulated(dir: &Path) -> (String, String) {
    let recording = dir.join("sim.raw").to_str().unwrap().to_owned();
    let config = dir.join("sim.toml").to_str().unwrap().to_owned();
    succeeded(
        Command::new(AZBIAS)
            .args(["simulate", "--fast", "--recording", &recording, "--config", &config])
            .output()
            .unwrap(),
    );
    (recording, config)
}

/// What a bar draws: its ETA field, or the carriage returns and escapes that redraw it.
fn has_bar(stderr: &str) -> bool {
    stderr.contains("ETA") || stderr.contains('\r') || stderr.contains('\u{1b}')
}

#[test]
fn progress_only_on_a_terminal() {
    let dir = tempfile::tempdir().unwrap();
    let (recording, config) = simulated(dir.path());
    let commands: [Vec<&str>; 2] = [
        vec!["estimate", "--config", &config, &recording],
        vec!["decode", "--stats", &recording],
    ];
    for args in &commands {
        let piped = succeeded(Command::new(AZBIAS).args(args).output().unwrap());
        let stderr = String::from_utf8_lossy(&piped.stderr);
        assert!(!has_bar(&stderr), "{args:?} drew a bar on a pipe: {stderr:?}");

        if Command::new("script").arg("--version").output().is_err() {
            eprintln!("no `script` (util-linux): the terminal half of the test is skipped");
            continue;
        }
        // stdout to a file keeps the terminal's capture to stderr's bar.
        let shell_line = format!("{AZBIAS} {} > {}/out", args.join(" "), dir.path().display());
        let on_terminal = succeeded(
            Command::new("script")
                .args(["--quiet", "--return", "--command", &shell_line, "/dev/null"])
                .output()
                .unwrap(),
        );
        let terminal = String::from_utf8_lossy(&on_terminal.stdout);
        assert!(
            terminal.contains("ETA"),
            "{args:?} drew no bar on a terminal: {terminal:?}"
        );
    }
}
