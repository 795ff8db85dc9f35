use clap::Parser;

use super::*;

/// `azbias simulate`'s arguments as the command line gives them.
#[derive(Parser)]
struct Command {
    #[command(flatten)]
    simulate: SimulateArgs,
}

/// The configuration simulate writes for `arguments` and the paper-size scenario, as it parses back.
fn written_and_read(arguments: &[&str]) -> (Config, Config, String) {
    let args = Command::try_parse_from(std::iter::once("simulate").chain(arguments.iter().copied()))
        .unwrap()
        .simulate;
    let scenario = Scenario::<4, 3, 5>::paper_size().unwrap();
    let config = simulated_config(&args, &scenario, &radar_sources(args.sac, scenario.radars().len()));
    let text = config_file(&args, &config).unwrap();
    let read = Config::parse(&text, &config.path).unwrap_or_else(|e| panic!("{e}\n{text}"));
    (config, read, text)
}

#[test]
fn the_written_configuration_reads_back_to_the_same_values() {
    let (config, read, text) = written_and_read(&[
        "--adsb",
        "--udp",
        "239.1.2.3:8600",
        "--serial",
        "/dev/ttyS9",
        "--framing",
        "raw",
        "--baud",
        "9600",
        "--config",
        "sim.toml",
        "--config-report",
        "reports \"quoted\" \\ here.jsonl",
        "--config-checkpoint",
        "state.bin",
        "--config-window-s",
        "600",
        "--config-period-s",
        "30",
    ]);
    assert!(
        text.starts_with("# Written by `azbias simulate --scenario paper --seed 1`"),
        "{text}"
    );
    assert_eq!((config.station.radars.len(), config.station.references.len()), (4, 1));
    assert_eq!(config.feeds.len(), 2);
    assert!(
        matches!(config.feeds[0], FeedSpec::Udp { group: Some(_), .. }),
        "{:?}",
        config.feeds
    );
    assert_eq!(read, config);
}

#[test]
fn a_unicast_feed_alone_reads_back_too() {
    let (config, read, _) = written_and_read(&["--udp", "127.0.0.1:18600", "--config", "sim.toml"]);
    assert_eq!(
        config.feeds,
        vec![FeedSpec::Udp {
            name: None,
            bind: "127.0.0.1:18600".parse().unwrap(),
            group: None,
            interface: None,
        }]
    );
    assert_eq!(read, config);
}

/// Only a live output is paced: a recording alone is written as fast as possible, at any `--speed`.
#[test]
fn only_live_outputs_are_paced() {
    let pacing_of = |arguments: &[&str]| {
        let args = Command::try_parse_from(std::iter::once("simulate").chain(arguments.iter().copied()))
            .unwrap()
            .simulate;
        pacing(&args)
    };
    assert_eq!(pacing_of(&["--recording", "a.pcap"]), None);
    assert_eq!(pacing_of(&["--recording", "a.pcap", "--speed", "5"]), None);
    assert_eq!(pacing_of(&["--udp", "127.0.0.1:8600"]), Some(1.0));
    assert_eq!(
        pacing_of(&["--serial", "/dev/ttyS9", "--recording", "a.pcap", "--speed", "5"]),
        Some(5.0)
    );
    assert_eq!(pacing_of(&["--udp", "127.0.0.1:8600", "--fast"]), None);
}
