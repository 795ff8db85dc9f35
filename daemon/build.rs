//! Stamps the binary with the git commit it is built from, for `azbias --version`.
//!
//! A source tree without git (a packaged tarball, a vendored crate) or without `.git` still builds: the commit is
//! then `AZBIAS_BUILD_COMMIT` if the packager sets it, else the marker `unknown`.

use std::process::Command;

/// What `--version` shows when the commit cannot be known.
const UNKNOWN_COMMIT: &str = "unknown";

fn main() {
    println!("cargo:rerun-if-env-changed=AZBIAS_BUILD_COMMIT");
    let commit = std::env::var("AZBIAS_BUILD_COMMIT")
        .ok()
        .filter(|commit| !commit.is_empty())
        .or_else(git_commit)
        .unwrap_or_else(|| UNKNOWN_COMMIT.to_owned());
    println!("cargo:rustc-env=AZBIAS_BUILD_COMMIT={commit}");
}

/// The short hash of HEAD, and the files whose change means a new commit (so that cargo reruns this script).
fn git_commit() -> Option<String> {
    let commit = git(&["rev-parse", "--short", "HEAD"])?;
    // HEAD moves on checkout; the branch it names moves on commit. Paths asked of git because a worktree's `.git`
    // is a file pointing elsewhere; only existing files, since cargo reruns the script every build for a missing one.
    for path in [git(&["rev-parse", "--git-path", "HEAD"]), branch_ref_path()]
        .into_iter()
        .flatten()
    {
        if std::path::Path::new(&path).exists() {
            println!("cargo:rerun-if-changed={path}");
        }
    }
    Some(commit)
}

/// Where the branch HEAD names is stored: its loose ref, or `packed-refs` when it has none.
fn branch_ref_path() -> Option<String> {
    let branch = git(&["symbolic-ref", "-q", "HEAD"])?;
    let loose = git(&["rev-parse", "--git-path", &branch])?;
    if std::path::Path::new(&loose).exists() {
        Some(loose)
    } else {
        git(&["rev-parse", "--git-path", "packed-refs"])
    }
}

/// The trimmed stdout of a successful git command; `None` when git is missing, fails or this is no git tree.
fn git(args: &[&str]) -> Option<String> {
    let output = Command::new("git").args(args).output().ok()?;
    let text = String::from_utf8(output.stdout).ok()?;
    let text = text.trim();
    (output.status.success() && !text.is_empty()).then(|| text.to_owned())
}
