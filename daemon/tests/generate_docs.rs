//! `azbias generate`: the man pages and the shells' completions name every command `azbias --help` lists, and
//! the man pages leave the hidden packaging command out.

use std::path::Path;
use std::process::Command;

fn azbias(args: &[&str]) -> String {
    let output = Command::new(env!("CARGO_BIN_EXE_azbias")).args(args).output().unwrap();
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    String::from_utf8(output.stdout).unwrap()
}

/// The commands of `azbias --help`, read from its "Commands:" section (so a new command is checked too).
fn listed_commands() -> Vec<String> {
    let help = azbias(&["--help"]);
    let section = help.split("Commands:").nth(1).unwrap().split("\n\n").next().unwrap();
    let commands: Vec<String> = section
        .lines()
        .filter_map(|line| line.split_whitespace().next())
        .filter(|name| *name != "help")
        .map(str::to_owned)
        .collect();
    for expected in ["decode", "demo", "estimate", "run", "simulate", "validate"] {
        assert!(
            commands.iter().any(|name| name == expected),
            "{expected} missing from --help: {help}"
        );
    }
    assert!(
        !commands.iter().any(|name| name == "generate"),
        "generate is a hidden packaging step: {help}"
    );
    commands
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|error| panic!("{}: {error}", path.display()))
}

#[test]
fn man_pages_cover_every_command() {
    let commands = listed_commands();
    let dir = tempfile::tempdir().unwrap();
    azbias(&["generate", "man", dir.path().to_str().unwrap()]);
    let main_page = read(&dir.path().join("azbias.1"));
    assert!(main_page.starts_with(".ie"), "not roff: {main_page}");
    assert!(main_page.contains(".TH azbias 1"), "{main_page}");
    for command in &commands {
        assert!(
            main_page.contains(&format!("azbias\\-{command}(1)")),
            "azbias.1 lacks {command}"
        );
        let page = read(&dir.path().join(format!("azbias-{command}.1")));
        assert!(page.contains(&format!(".TH azbias-{command} 1")), "{page}");
    }
    assert!(!main_page.contains("generate"), "{main_page}");
}

#[test]
fn completions_cover_every_command() {
    let commands = listed_commands();
    for (shell, file) in [("bash", "azbias.bash"), ("zsh", "_azbias"), ("fish", "azbias.fish")] {
        let dir = tempfile::tempdir().unwrap();
        azbias(&["generate", "completions", shell, dir.path().to_str().unwrap()]);
        let script = read(&dir.path().join(file));
        for command in &commands {
            assert!(script.contains(command.as_str()), "{shell} completions lack {command}");
        }
    }
}
