//! Format detection on what `azbias simulate` writes: a long raw recording of the busy hour must read as raw
//! blocks (it once read as a GPS recording, whose test looks only past a 2200-byte header), and decode whole.

use std::process::Command;

#[test]
fn busy_raw_recording_is_detected_as_raw_and_decodes_every_record() {
    let dir = tempfile::tempdir().unwrap();
    let recording = dir.path().join("busy.ast");
    let status = Command::new(env!("CARGO_BIN_EXE_azbias"))
        .args(["simulate", "--scenario", "busy", "--fast", "--recording"])
        .arg(&recording)
        .current_dir(dir.path())
        .status()
        .unwrap();
    assert!(status.success());
    let detected = Command::new(env!("CARGO_BIN_EXE_azbias"))
        .arg("decode")
        .arg("--stats")
        .arg(&recording)
        .output()
        .unwrap();
    let forced = Command::new(env!("CARGO_BIN_EXE_azbias"))
        .args(["decode", "--stats", "--format", "raw"])
        .arg(&recording)
        .output()
        .unwrap();
    assert!(detected.status.success() && forced.status.success());
    let detected = String::from_utf8(detected.stdout).unwrap();
    let forced = String::from_utf8(forced.stdout).unwrap();
    assert_eq!(detected, forced, "auto-detected decode differs from --format raw");
    assert!(detected.contains("48"), "{detected}");
}
