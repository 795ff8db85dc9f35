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

/// `simulate` of `scenario` with these arguments, writing nothing but its truth.
fn simulated(scenario: &str, arguments: &[&str]) -> Result<Truth, String> {
    let args = Command::try_parse_from(
        ["simulate", "--scenario", scenario]
            .into_iter()
            .chain(arguments.iter().copied()),
    )
    .unwrap()
    .simulate;
    simulate(&args)
}

#[test]
fn a_span_emits_that_part_of_the_scenario_only() {
    // The paper-size scenario: 3 aircraft of 15 minutes from 10:00.
    let whole = simulated("paper", &[]).unwrap();
    let part = simulated("paper", &["--start-s", "36300", "--end-s", "36600"]).unwrap();
    let (start, end) = (part.start_tod_s.unwrap(), part.end_tod_s.unwrap());
    assert!(start >= 36_300.0 && end <= 36_600.0, "{start} to {end}");
    assert!(whole.start_tod_s.unwrap() < 36_300.0 && whole.end_tod_s.unwrap() > 36_600.0);
    assert!(
        part.plots > 0 && part.plots < whole.plots / 2,
        "{} of {}",
        part.plots,
        whole.plots
    );
    let per_radar: usize = part.radars.iter().map(|radar| radar.plots).sum();
    assert_eq!(per_radar, part.plots);
    // The day's first 20 minutes: the few of its 300 aircraft flying then.
    let night = simulated("day", &["--end-s", "1200"]).unwrap();
    assert!((1..10).contains(&night.aircraft), "{} aircraft", night.aircraft);
    // Outside the flights there is nothing to emit; a reversed span is refused before anything runs.
    assert!(simulated("paper", &["--start-s", "80000"])
        .unwrap_err()
        .contains("no plot"));
    assert!(simulated("paper", &["--start-s", "36600", "--end-s", "36300"])
        .unwrap_err()
        .contains("empty span"));
}
