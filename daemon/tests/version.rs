//! `azbias --version` names the crate's version and the commit the binary was built from, as git reports it now
//! (the test is built from the same tree), or the `unknown` marker when the tree is not a git checkout.

use std::process::Command;

#[test]
fn version_names_the_release_and_the_commit() {
    let output = Command::new(env!("CARGO_BIN_EXE_azbias"))
        .arg("--version")
        .output()
        .unwrap();
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let printed = String::from_utf8(output.stdout).unwrap();
    let head = Command::new("git")
        .args(["rev-parse", "--short", "HEAD"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .ok()
        .filter(|output| output.status.success())
        .map(|output| String::from_utf8(output.stdout).unwrap().trim().to_owned());
    let commit = std::env::var("AZBIAS_BUILD_COMMIT")
        .ok()
        .filter(|commit| !commit.is_empty())
        .or(head)
        .unwrap_or_else(|| "unknown".to_owned());
    let expected = format!("azbias {} (commit {commit})\n", env!("CARGO_PKG_VERSION"));
    assert_eq!(printed, expected);
}
