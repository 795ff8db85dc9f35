//! `azbias run` on a UDP feed on loopback: `azbias simulate` sends the paper-size scenario (4 radars, 3 aircraft)
//! at 200 times real time to a relay in this test, which forwards every datagram to the daemon and adds bad ones:
//! garbage, truncated blocks, plots of an unknown radar. The daemon must keep running, count what it dropped, and
//! report biases within 3 reported sigmas of the simulated truth. Every loop here is bounded in count and time.

mod live;

use std::net::UdpSocket;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use live::*;

/// Injections, one per this many forwarded datagrams.
const GARBAGE_EVERY: usize = 10;
const TRUNCATED_EVERY: usize = 13;
const UNKNOWN_RADAR_EVERY: usize = 17;

/// Writes the scenario's truth and a configuration whose feed is `daemon_address`, solving every `period_s`
/// (with `extra` arguments of `azbias simulate`), sending nothing yet, and starts the daemon on it. Returns the
/// truth's and the reports' paths and the daemon, its feed started.
fn start(
    scratch: &Scratch,
    scenario: &[&str],
    daemon_address: &str,
    period_s: &str,
    extra: &[&str],
) -> (PathBuf, PathBuf, Daemon) {
    let (truth, config, report_path) = (
        scratch.join("truth.json"),
        scratch.join("azbias.toml"),
        scratch.join("biases.jsonl"),
    );
    simulate_udp_config(scenario, &truth, &config, daemon_address, &report_path, period_s, extra);
    let mut daemon = Daemon::start(&config, &scratch.join("azbias.log"));
    daemon.wait_for_log("feed started", 1, Duration::from_secs(20));
    (truth, report_path, daemon)
}

#[test]
fn udp_feed_with_bad_datagrams_gives_true_biases() {
    let scratch = Scratch::new("udp");
    let checkpoint = scratch.join("state.ckpt");

    // The daemon's port: a free one, found by binding and letting go.
    let daemon_address = UdpSocket::bind("127.0.0.1:0").unwrap().local_addr().unwrap();
    let relay = UdpSocket::bind("127.0.0.1:0").unwrap();
    relay.set_read_timeout(Some(Duration::from_millis(200))).unwrap();
    let relay_address = relay.local_addr().unwrap().to_string();
    let daemon_text = daemon_address.to_string();
    let scenario = ["--scenario", "paper", "--seed", "11"];

    let (truth, report_path, mut daemon) = start(
        &scratch,
        &scenario,
        &daemon_text,
        "120",
        &["--config-checkpoint", checkpoint.to_str().unwrap()],
    );

    let mut sim_args = scenario.to_vec();
    sim_args.extend(["--udp", relay_address.as_str(), "--speed", "200"]);
    let mut simulator = spawn_simulate(&sim_args);

    let sender = UdpSocket::bind("127.0.0.1:0").unwrap();
    let mut buffer = vec![0u8; 65_536];
    let (mut forwarded, mut garbage_sent, mut truncated_sent, mut unknown_sent) = (0usize, 0u64, 0u64, 0u64);
    let mut last_time_s = 36_000.0;
    let mut quiet_since: Option<Instant> = None;
    let started = Instant::now();
    // Until the simulator has finished and a second has passed without a datagram; at most 60 s.
    loop {
        assert!(started.elapsed() < Duration::from_secs(60), "relay ran over a minute");
        match relay.recv_from(&mut buffer) {
            Ok((len, _)) => {
                quiet_since = None;
                let datagram = &buffer[..len];
                last_time_s = first_time_of_day(datagram).unwrap_or(last_time_s);
                sender.send_to(datagram, daemon_address).unwrap();
                forwarded += 1;
                if forwarded % GARBAGE_EVERY == 0 {
                    sender
                        .send_to(&garbage(forwarded as u64, 40 + forwarded % 50), daemon_address)
                        .unwrap();
                    garbage_sent += 1;
                }
                if forwarded % TRUNCATED_EVERY == 0 {
                    // Cut half way into the first block (whose LEN then claims more than there is).
                    let first_len = usize::from(u16::from_be_bytes([datagram[1], datagram[2]]));
                    sender
                        .send_to(&datagram[..3 + (first_len - 3) / 2], daemon_address)
                        .unwrap();
                    truncated_sent += 1;
                }
                if forwarded % UNKNOWN_RADAR_EVERY == 0 {
                    sender
                        .send_to(&unknown_radar_block(last_time_s), daemon_address)
                        .unwrap();
                    unknown_sent += 1;
                }
            }
            Err(_) => {
                if simulator.try_wait().unwrap().is_some() {
                    let since = *quiet_since.get_or_insert_with(Instant::now);
                    if since.elapsed() > Duration::from_secs(1) {
                        break;
                    }
                }
            }
        }
    }
    let status = wait_with_deadline(&mut simulator, Duration::from_secs(5), "azbias simulate");
    assert!(status.success(), "azbias simulate failed");
    assert!(forwarded > 100, "only {forwarded} datagrams came from the simulator");
    daemon.assert_running();

    // Let the station take in the last datagrams, then stop it: the final report covers everything.
    std::thread::sleep(Duration::from_millis(500));
    let log = daemon.terminate();
    let lines = reports(&report_path);
    let last = lines.last().unwrap_or_else(|| panic!("no report written; log:\n{log}"));
    eprintln!(
        "forwarded {forwarded}, garbage {garbage_sent}, truncated {truncated_sent}, unknown radar {unknown_sent}; {} reports",
        lines.len()
    );
    eprintln!("final report: {last}");

    assert_biases_match(last, &read_json(&truth));
    let payloads = counter(last, "payloads");
    assert_eq!(
        payloads,
        forwarded as u64 + garbage_sent + truncated_sent + unknown_sent,
        "every datagram reaches the station"
    );
    assert_eq!(
        last["feeds"][0]["payloads"].as_u64(),
        Some(payloads),
        "the report carries the feed's own count: {}",
        last["feeds"]
    );
    assert_eq!(
        counter(last, "unknown_radar"),
        unknown_sent,
        "unknown radar plots are counted"
    );
    assert!(
        decode_errors(last) >= garbage_sent + truncated_sent,
        "garbage and truncated datagrams are counted as decode errors: {}",
        last["counters"]
    );
    // Several solves on the plots' own schedule (17 min of plots, a solve every 120 s of plot time).
    assert!(
        lines.len() >= 5,
        "{} reports for 17 min of plots with period 120 s",
        lines.len()
    );
    assert!(checkpoint.exists(), "a final checkpoint is written");
}

/// `azbias simulate --adsb` sends the radars' plots and an ADS-B station's CAT021 reports on the same socket; the
/// daemon's configuration names the station as a `[[reference]]`: every ADS-B report is taken in, the biases
/// match the truth and the time biases are absolute (gauge `reference`).
#[test]
fn udp_feed_carrying_adsb_gives_referenced_biases() {
    let scratch = Scratch::new("udp-adsb");
    let daemon_address = UdpSocket::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .to_string();
    let scenario = ["--scenario", "paper", "--seed", "12", "--adsb"];
    let (truth, report_path, daemon) = start(&scratch, &scenario, &daemon_address, "60", &[]);
    let mut sim_args = scenario.to_vec();
    sim_args.extend(["--udp", daemon_address.as_str(), "--speed", "200"]);
    let mut simulator = spawn_simulate(&sim_args);
    let status = wait_with_deadline(&mut simulator, Duration::from_secs(60), "azbias simulate");
    assert!(status.success(), "azbias simulate failed");
    std::thread::sleep(Duration::from_millis(500));
    let log = daemon.terminate();
    let lines = reports(&report_path);
    let last = lines.last().unwrap_or_else(|| panic!("no report written; log:\n{log}"));
    eprintln!("final report: {last}");

    let truth = read_json(&truth);
    assert_biases_match(last, &truth);
    assert_eq!(last["time_bias_gauge"], "reference", "{last}");
    assert_eq!(
        counter(last, "reference_reports"),
        truth["adsb"]["reports"].as_u64().expect("ADS-B reports in the truth"),
        "every ADS-B report reaches the station"
    );
    assert!(
        last["references"][0]["reports"].as_u64().expect("reports") > 0,
        "{last}"
    );
}
