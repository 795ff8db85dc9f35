//! `azbias run` on a serial feed with HDLC framing, through pseudo-terminals: `azbias simulate` writes the
//! paper-size scenario (4 radars, 3 aircraft) at 200 times real time to one pty pair; this test relays the frames
//! to a second pair, whose slave the daemon reads through a symlink, and spoils some on the way: FCS errors,
//! noise between frames, frames holding a truncated block, plots of an unknown radar. Half way through, the
//! daemon's port disappears (pty closed, symlink removed) and comes back 1.5 s later as a new pty; it is also
//! missing when the daemon starts. The daemon must
//! keep running, count what it dropped, reopen the port, and report biases within 3 reported sigmas of the truth.

mod live;

use std::io::{Read, Write};
use std::path::Path;
use std::time::{Duration, Instant};

use azbias_core::framing::hdlc;
use live::*;
use serialport::{SerialPort, TTYPort};

const FCS_ERROR_EVERY: usize = 20;
const NOISE_EVERY: usize = 23;
const TRUNCATED_EVERY: usize = 29;
const UNKNOWN_RADAR_EVERY: usize = 31;

/// A pty pair whose slave is reachable at `link`.
struct Port {
    master: TTYPort,
    _slave: TTYPort,
}

impl Port {
    fn new(link: &Path) -> Port {
        let (master, slave) = TTYPort::pair().expect("pty pair");
        let name = slave.name().expect("slave name");
        let _ = std::fs::remove_file(link);
        std::os::unix::fs::symlink(&name, link).expect("symlink to the pty");
        Port { master, _slave: slave }
    }
}

fn encode(payload: &[u8]) -> Vec<u8> {
    let mut frame = vec![0u8; hdlc::max_encoded_len(payload.len())];
    let len = hdlc::encode_frame(payload, &mut frame).expect("frame");
    frame.truncate(len);
    frame
}

#[test]
fn serial_hdlc_feed_with_errors_and_a_lost_port_gives_true_biases() {
    let scratch = Scratch::new("serial");
    let (truth, config, report_path) = (
        scratch.join("truth.json"),
        scratch.join("azbias.toml"),
        scratch.join("biases.jsonl"),
    );
    let link = scratch.join("ttyRADAR");
    let checkpoint = scratch.join("state.ckpt");

    // The simulator's side: it writes to this pair's slave; the test reads the master.
    let (mut from_simulator, simulator_slave) = TTYPort::pair().expect("pty pair");
    from_simulator.set_timeout(Duration::from_millis(200)).unwrap();
    let simulator_path = simulator_slave.name().expect("slave name");

    simulate(&[
        "--scenario",
        "paper",
        "--seed",
        "5",
        "--truth",
        truth.to_str().unwrap(),
        "--config",
        config.to_str().unwrap(),
        "--config-feed-path",
        link.to_str().unwrap(),
        "--framing",
        "hdlc",
        "--config-report",
        report_path.to_str().unwrap(),
        "--config-checkpoint",
        checkpoint.to_str().unwrap(),
        "--config-period-s",
        "120",
        // No output on this first run: the scenario is only described.
        "--fast",
    ]);
    let mut sink = [0u8; 4096];

    // Both children start before the daemon's pty exists: a child inherits the pty master (serialport does not
    // open it close-on-exec), and a master held open by a child would never hang up. So the daemon starts with
    // its port missing (a warning, and retries), and the port appears a moment later.
    let mut daemon = Daemon::start(&config, &scratch.join("azbias.log"));
    let mut simulator = spawn_simulate(&[
        "--scenario",
        "paper",
        "--seed",
        "5",
        "--serial",
        simulator_path.as_str(),
        "--framing",
        "hdlc",
        "--speed",
        "200",
    ]);
    let mut port = Some(Port::new(&link));
    daemon.wait_for_log("serial port open", 1, Duration::from_secs(20));

    let mut pending = Vec::new();
    let mut frames = 0usize;
    let (mut fcs_spoilt, mut noise_bursts, mut truncated, mut unknown) = (0u64, 0u64, 0u64, 0u64);
    let mut lost_frames = 0usize;
    let mut gone_since: Option<Instant> = None;
    let mut outage_done = false;
    let mut last_time_s = 36_000.0;
    let mut quiet_since: Option<Instant> = None;
    let started = Instant::now();
    loop {
        assert!(started.elapsed() < Duration::from_secs(60), "relay ran over a minute");
        // The outage: half way through the scenario's frames, for 1.5 s.
        if !outage_done && gone_since.is_none() && frames == 250 {
            port = None;
            std::fs::remove_file(&link).expect("remove the symlink");
            gone_since = Some(Instant::now());
        }
        if gone_since.is_some_and(|since| since.elapsed() > Duration::from_millis(1500)) {
            port = Some(Port::new(&link));
            gone_since = None;
            outage_done = true;
        }
        // A read error (the pty has no writer yet, or a timeout) counts as nothing read.
        let len = from_simulator.read(&mut sink).unwrap_or_default();
        if len == 0 {
            if simulator.try_wait().unwrap().is_some() && gone_since.is_none() {
                let since = *quiet_since.get_or_insert_with(Instant::now);
                if since.elapsed() > Duration::from_secs(1) {
                    break;
                }
            }
            continue;
        }
        quiet_since = None;
        pending.extend_from_slice(&sink[..len]);
        // Whole frames: from a flag to the next flag.
        while let Some(start) = pending.iter().position(|&byte| byte == hdlc::FLAG) {
            let Some(end) = pending[start + 1..]
                .iter()
                .position(|&byte| byte == hdlc::FLAG)
                .map(|at| start + 1 + at)
            else {
                break;
            };
            let frame: Vec<u8> = pending.drain(..=end).skip(start).collect();
            if frame.len() <= 2 {
                // Two flags back to back: the second opens the next frame.
                pending.insert(0, hdlc::FLAG);
                continue;
            }
            frames += 1;
            let Some(port) = port.as_mut() else {
                lost_frames += 1;
                continue;
            };
            let mut out = Vec::new();
            if frames % NOISE_EVERY == 0 {
                out.extend(
                    garbage(frames as u64, 30)
                        .into_iter()
                        .filter(|&byte| byte != hdlc::FLAG),
                );
                noise_bursts += 1;
            }
            let mut relayed = frame.clone();
            if frames % FCS_ERROR_EVERY == 0 {
                let middle = relayed.len() / 2;
                relayed[middle] ^= 0x10;
                if relayed[middle] == hdlc::FLAG || relayed[middle] == hdlc::ESCAPE {
                    relayed[middle] ^= 0x01;
                }
                fcs_spoilt += 1;
            }
            out.extend_from_slice(&relayed);
            if frames % TRUNCATED_EVERY == 0 {
                // A frame with a good FCS whose data block is cut short.
                let block = unknown_radar_block(last_time_s);
                out.extend(encode(&block[..block.len() - 3]));
                truncated += 1;
            }
            if frames % UNKNOWN_RADAR_EVERY == 0 {
                out.extend(encode(&unknown_radar_block(last_time_s)));
                unknown += 1;
            }
            if let Some(time_s) = decode_frame_time(&frame) {
                last_time_s = time_s;
            }
            // A full pty (daemon not reading) would block: the write times out and the bytes are lost.
            let _ = port.master.write_all(&out);
        }
    }
    let status = wait_with_deadline(&mut simulator, Duration::from_secs(5), "azbias simulate");
    assert!(status.success(), "azbias simulate failed");
    assert!(outage_done, "the port outage happened ({frames} frames)");
    assert!(frames > 400, "only {frames} frames from the simulator");
    daemon.assert_running();
    std::thread::sleep(Duration::from_millis(500));
    let log = daemon.terminate();
    drop(port);

    let lines = reports(&report_path);
    let last = lines.last().unwrap_or_else(|| panic!("no report written; log:\n{log}"));
    eprintln!(
        "frames {frames} (lost in the outage {lost_frames}), FCS spoilt {fcs_spoilt}, noise {noise_bursts}, \
         truncated {truncated}, unknown radar {unknown}; {} reports",
        lines.len()
    );
    eprintln!("final report: {last}");
    assert_biases_match(last, &read_json(&truth));

    assert_eq!(
        counter(last, "unknown_radar"),
        unknown,
        "unknown radar plots are counted"
    );
    assert!(
        decode_errors(last) >= truncated,
        "truncated blocks are counted: {}",
        last["counters"]
    );
    // The feed's own counters, as the daemon logs them when it stops.
    let stats = log
        .lines()
        .rev()
        .find(|line| line.contains("feed stats"))
        .unwrap_or_else(|| panic!("no feed stats:\n{log}"));
    let field = |name: &str| -> u64 {
        let at = stats
            .find(&format!("{name}="))
            .unwrap_or_else(|| panic!("no {name} in {stats}"))
            + name.len()
            + 1;
        stats[at..]
            .chars()
            .take_while(char::is_ascii_digit)
            .collect::<String>()
            .parse()
            .unwrap()
    };
    // Noise after a frame's closing flag reads as the start of a frame, which then fails its FCS or its shape;
    // noise that a reopened port sees first is skipped while hunting for a flag instead.
    let (fcs, malformed) = (field("fcs_errors"), field("malformed_frames"));
    assert!(fcs >= fcs_spoilt, "{stats}");
    assert!(fcs + malformed <= fcs_spoilt + noise_bursts, "{stats}");
    assert!(fcs + malformed + 1 >= fcs_spoilt + noise_bursts, "{stats}");
    assert!(field("reopened") >= 1, "{stats}");
    assert!(field("read_errors") >= 1, "{stats}");
    // The final report carries the same counters, feeds stopped before it was made.
    let feed = &last["feeds"][0];
    for name in ["fcs_errors", "malformed_frames", "reopened", "read_errors"] {
        assert_eq!(
            feed[name].as_u64(),
            Some(field(name)),
            "report feed counter {name}: {feed}"
        );
    }
    assert!(log.contains("serial port lost"), "the loss is a warning:\n{log}");
    assert!(checkpoint.exists(), "a final checkpoint is written");
}

/// The time of day of the first CAT048 record of an HDLC frame (flags included, good FCS).
fn decode_frame_time(frame: &[u8]) -> Option<f64> {
    let mut deframer = hdlc::HdlcDeframer::<4096>::new();
    match deframer.feed(frame) {
        azbias_core::framing::Feed::Frame { payload, .. } => first_time_of_day(payload),
        azbias_core::framing::Feed::Consumed => None,
    }
}
