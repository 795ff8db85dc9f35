//! `azbias generate man DIR` and `azbias generate completions SHELL DIR`: the man pages and shell completions,
//! made from the same clap definition the binary parses, so they cannot drift from it.
//!
//! Hidden from `--help`: it is a packaging step (the Debian package and docs/deployment.md run it), not a
//! command for the people who run the daemon.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap_complete::Shell;

/// Arguments of `azbias generate`.
#[derive(Debug, clap::Args)]
pub struct GenerateArgs {
    #[command(subcommand)]
    pub what: Generated,
}

/// What `azbias generate` writes.
#[derive(Debug, clap::Subcommand)]
pub enum Generated {
    /// One man page per command, `azbias.1` and `azbias-COMMAND.1`, into DIR.
    Man {
        /// Directory to write into (created if missing).
        dir: PathBuf,
    },
    /// The completion script for SHELL into DIR (`azbias.bash`, `_azbias`, `azbias.fish`, ...).
    Completions {
        shell: Shell,
        /// Directory to write into (created if missing).
        dir: PathBuf,
    },
}

/// Runs `azbias generate` for `command`, the binary's whole command line.
pub fn run(args: &GenerateArgs, command: clap::Command) -> ExitCode {
    let written = match &args.what {
        Generated::Man { dir } => create(dir).and_then(|()| clap_mangen::generate_to(command, dir)),
        Generated::Completions { shell, dir } => create(dir).and_then(|()| {
            let mut command = command;
            let name = command.get_name().to_owned();
            clap_complete::generate_to(*shell, &mut command, name, dir).map(|_path| ())
        }),
    };
    match written {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("azbias generate: {error}");
            ExitCode::FAILURE
        }
    }
}

fn create(dir: &Path) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)
        .map_err(|error| std::io::Error::new(error.kind(), format!("{}: {error}", dir.display())))
}
