#!/usr/bin/env python3
"""Accuracy of `azbias estimate` on busy hours: for each seed given, simulate the `busy` preset (8 radars, 60
aircraft, every error term), estimate, and compare every reported term with the simulated truth (time biases in
the report's gauge). Prints each seed's solve and, per term, RMS(error / reported sigma).

Usage: tests/scripts/busy_accuracy.py SEED... (after `cargo build --release -p azbias`; AZBIAS=path overrides
the binary). The numbers go to docs/performance.md."""
import json
import math
import os
import subprocess
import sys
import tempfile

TERMS = [
    ("azimuth_bias_deg", "azimuth_bias_sigma_deg"),
    ("ecc_sin_deg", "ecc_sin_sigma_deg"),
    ("ecc_cos_deg", "ecc_cos_sigma_deg"),
    ("range_bias_m", "range_bias_sigma_m"),
    ("range_gain", "range_gain_sigma"),
    ("time_bias_s", "time_bias_sigma_s"),
]
BINARY = os.environ.get("AZBIAS", os.path.join(os.path.dirname(__file__), "../../target/release/azbias"))


def normalised_errors(report, truth):
    """(term, (estimate - truth) / sigma) for every reported term."""
    by_name = {radar["name"]: radar for radar in truth["radars"]}
    timed = [radar for radar in report["radars"] if radar.get("time_bias_s") is not None]
    mean = 0.0
    if report.get("time_bias_gauge") == "mean_zero" and timed:
        mean = sum(by_name[radar["name"]]["time_bias_s"] for radar in timed) / len(timed)
    for radar in report["radars"]:
        for key, sigma_key in TERMS:
            if radar.get(key) is None or radar.get(sigma_key) is None:
                continue
            true = by_name[radar["name"]][key] - (mean if key == "time_bias_s" else 0.0)
            yield key, (radar[key] - true) / radar[sigma_key]


def main(seeds):
    sums = {key: [0.0, 0] for key, _ in TERMS}
    worst = 0.0
    with tempfile.TemporaryDirectory() as directory:
        for seed in seeds:
            recording, config, truth = (os.path.join(directory, name) for name in ("r.pcap", "c.toml", "t.json"))
            subprocess.run(
                [BINARY, "simulate", "--scenario", "busy", "--fast", "--seed", str(seed), "--recording", recording,
                 "--config", config, "--truth", truth],
                check=True, capture_output=True)
            output = subprocess.run([BINARY, "estimate", "--config", config, recording], check=True,
                                    capture_output=True, text=True).stdout
            report = json.loads(output.strip().splitlines()[-1])
            with open(truth) as file:
                for key, error in normalised_errors(report, json.load(file)):
                    sums[key][0] += error * error
                    sums[key][1] += 1
                    worst = max(worst, abs(error))
            print(f"seed {seed}: {report['aircraft']} aircraft, {report['plots']} plots, {report['solve_ms']:.0f} ms, "
                  f"{report['termination']}, gauge {report.get('time_bias_gauge')}", flush=True)
    for key, (total, count) in sums.items():
        if count:
            print(f"{key}: RMS(error / sigma) {math.sqrt(total / count):.3f} over {count}")
    print(f"worst {worst:.2f} sigma")


if __name__ == "__main__":
    main([int(seed) for seed in sys.argv[1:]])
