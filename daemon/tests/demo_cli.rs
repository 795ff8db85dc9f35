//! `azbias demo --json` on the built-in scenario: every printed estimate (all five error terms) is within 3
//! printed sigmas of the printed truth, for both solvers, and the seed changes the draw.

use std::process::Command;

fn demo(args: &[&str]) -> serde_json::Value {
    let output = Command::new(env!("CARGO_BIN_EXE_azbias"))
        .arg("demo")
        .arg("--json")
        .args(args)
        .output()
        .unwrap();
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    serde_json::from_slice(&output.stdout).unwrap()
}

fn check(result: &serde_json::Value) {
    let radars = result["radars"].as_array().unwrap();
    assert_eq!(radars.len(), 3);
    for radar in radars {
        let estimate = radar["azimuth_bias_deg"].as_f64().unwrap();
        let sigma = radar["azimuth_bias_sigma_deg"].as_f64().unwrap();
        let truth = radar["true_azimuth_bias_deg"].as_f64().unwrap();
        assert!(sigma > 0.0 && (estimate - truth).abs() < 3.0 * sigma, "{radar}");
        let terms = radar["terms"].as_array().unwrap();
        assert_eq!(terms.len(), 6, "{radar}");
        for term in terms {
            if let (Some(estimate), Some(sigma)) = (term["estimate"].as_f64(), term["sigma"].as_f64()) {
                let truth = term["truth"].as_f64().unwrap();
                assert!(sigma > 0.0 && (estimate - truth).abs() < 3.0 * sigma, "{term}");
            }
        }
    }
    assert_eq!(result["termination"], "Converged");
}

#[test]
fn demo_estimates_match_the_truth() {
    check(&demo(&[]));
    check(&demo(&["--solver", "hooke-jeeves", "--seed", "3"]));
}

#[test]
fn seed_changes_the_draw() {
    let first = demo(&["--seed", "5"]);
    let second = demo(&["--seed", "6"]);
    assert_ne!(
        first["radars"][0]["azimuth_bias_deg"],
        second["radars"][0]["azimuth_bias_deg"]
    );
    assert_eq!(
        first["radars"][0]["azimuth_bias_deg"],
        demo(&["--seed", "5"])["radars"][0]["azimuth_bias_deg"]
    );
}
