use super::*;
use crate::feed::Framing;
use crate::station::*;
use azbias_core::radar::{Term, TermSet, DEFAULT_RANGE_SIGMA_M};

const GOOD: &str = r#"
[[radar]]
name = "R1"
sac = 0
sic = 1
latitude_deg = 56.7431
longitude_deg = 60.8027
height_m = 300.0
range_sigma_m = 50.0
azimuth_sigma_deg = 0.08

[[radar]]
name = "R2"
sac = 0
sic = 2
latitude_deg = 57.25
longitude_deg = 60.25
height_m = 300.0

[[feed]]
kind = "udp"
address = "127.0.0.1:18600"

[[feed]]
kind = "udp"
address = "0.0.0.0:8600"
group = "239.1.1.1"
interface = "10.0.0.5"

[[feed]]
kind = "serial"
path = "/dev/ttyUSB0"
baud = 115200
framing = "hdlc"

[estimator]
window_s = 1800
period_s = 60

[report]
path = "biases.jsonl"
"#;

fn parse(text: &str) -> Result<Config, ConfigError> {
    Config::parse(text, Path::new("station.toml"))
}

#[test]
fn issue_keys_are_accepted() {
    let config = parse(GOOD).unwrap();
    assert_eq!(config.station.radars.len(), 2);
    assert_eq!(config.station.radars[1].range_sigma_m, DEFAULT_RANGE_SIGMA_M);
    assert_eq!(config.feeds.len(), 3);
    assert_eq!(
        config.feeds[1],
        FeedSpec::Udp {
            name: None,
            bind: "0.0.0.0:8600".parse().unwrap(),
            group: Some("239.1.1.1".parse().unwrap()),
            interface: Some("10.0.0.5".to_owned()),
        }
    );
    assert!(matches!(
        &config.feeds[2],
        FeedSpec::Serial {
            framing: Framing::Hdlc,
            baud: 115_200,
            ..
        }
    ));
    assert_eq!(config.station.estimator.window_s, 1800.0);
    assert_eq!(config.report.path, "biases.jsonl");
    assert_eq!(config.station.radar_index(0, 2), Some(1));
}

#[test]
fn unknown_key_names_line_and_key() {
    let text = GOOD.replace(
        "height_m = 300.0\nrange_sigma_m",
        "height_m = 300.0\nheigth_m = 1\nrange_sigma_m",
    );
    let error = parse(&text).unwrap_err();
    let problem = &error.problems()[0];
    assert_eq!(problem.key.as_deref(), Some("heigth_m"));
    assert_eq!(problem.line, Some(9));
    let message = error.to_string();
    assert!(message.starts_with("station.toml:9:"), "{message}");
    assert!(message.contains("heigth_m"), "{message}");

    let text = GOOD.replace("period_s = 60", "period_s = 60\nsolver_x = 1");
    let error = parse(&text).unwrap_err();
    assert_eq!(error.problems()[0].key.as_deref(), Some("solver_x"), "{error}");
    let text = GOOD.replace("framing = \"hdlc\"", "framing = \"hdlc\"\nparity = \"none\"");
    let error = parse(&text).unwrap_err();
    assert_eq!(error.problems()[0].key.as_deref(), Some("parity"), "{error}");
    let text = format!("{GOOD}\n[bogus]\nx = 1\n");
    let error = parse(&text).unwrap_err();
    assert_eq!(error.problems()[0].key.as_deref(), Some("bogus"), "{error}");
}

#[test]
fn terms_default_to_the_whole_model_and_are_overridden_per_radar() {
    let config = parse(GOOD).unwrap();
    assert_eq!(TermName::set(&config.station.estimator.terms), TermSet::ALL);
    let text = GOOD
        .replace(
            "period_s = 60",
            "period_s = 60\nterms = [\"azimuth_bias\", \"range_bias\"]",
        )
        .replace(
            "height_m = 300.0\nrange_sigma_m",
            "height_m = 300.0\nterms = []\nrange_sigma_m",
        );
    let config = parse(&text).unwrap();
    let radars: Vec<_> = config
        .station
        .radars
        .iter()
        .map(|r| r.to_radar(&config.station.estimator.terms))
        .collect();
    assert_eq!(radars[0].terms, TermSet::NONE);
    assert_eq!(radars[1].terms, TermSet::of(&[Term::AzimuthBias, Term::RangeBias]));
}

#[test]
fn unknown_term_names_line() {
    let text = GOOD.replace(
        "period_s = 60",
        "period_s = 60\nterms = [\"azimuth_bias\", \"range_drift\"]",
    );
    let error = parse(&text).unwrap_err();
    let message = error.to_string();
    let line = text.lines().position(|l| l.starts_with("terms")).unwrap() + 1;
    assert_eq!(error.problems()[0].line, Some(line), "{message}");
    assert!(message.contains("range_drift"), "{message}");
}

#[test]
fn wrong_type_names_key() {
    let text = GOOD.replace("sic = 2", "sic = \"two\"");
    let error = parse(&text).unwrap_err();
    assert_eq!(error.problems()[0].key.as_deref(), Some("sic"), "{error}");
    assert_eq!(error.problems()[0].line, Some(15), "{error}");
}

#[test]
fn every_semantic_problem_is_reported() {
    let text = GOOD
        .replace("sic = 2", "sic = 1")
        .replace("latitude_deg = 57.25", "latitude_deg = 97.25")
        .replace("range_sigma_m = 50.0", "range_sigma_m = -5.0")
        .replace("window_s = 1800", "window_s = 30")
        .replace("group = \"239.1.1.1\"", "group = \"10.1.1.1\"")
        .replace(
            "path = \"/dev/ttyUSB0\"",
            "path = \"/dev/ttyUSB0\"\naddress = \"1.2.3.4:5\"",
        );
    let error = parse(&text).unwrap_err();
    let keys: Vec<_> = error.problems().iter().filter_map(|p| p.key.clone()).collect();
    for key in ["sic", "latitude_deg", "range_sigma_m", "window_s", "group", "address"] {
        assert!(keys.iter().any(|k| k == key), "{key} missing from {keys:?}:\n{error}");
    }
    assert!(error.problems().iter().all(|p| p.line.is_some()), "{error}");
}

const REFERENCE: &str = r#"
[[reference]]
name = "ADS-B Barcelona"
kind = "adsb"
sac = 0
sic = 200
horizontal_sigma_m = 10.0
vertical_sigma_m = 15.0
"#;

/// `GOOD` with `reference` after its radars (before the feeds), and the 1-based line of `key` in it.
fn with_reference(reference: &str) -> String {
    GOOD.replacen("\n[[feed]]", &format!("{reference}\n[[feed]]"), 1)
}

fn line_of(text: &str, key: &str) -> usize {
    text.lines().position(|line| line.starts_with(key)).unwrap() + 1
}

/// The one problem of `text`, which must be at `key` on the line of `[[reference]]` number `table`.
fn reference_problem(text: &str, key: &str, table: usize) -> Problem {
    let error = parse(text).unwrap_err();
    assert_eq!(error.problems().len(), 1, "{error}");
    let problem = error.problems()[0].clone();
    assert_eq!(problem.key.as_deref(), Some(key), "{error}");
    let line = text
        .lines()
        .enumerate()
        .filter(|(_, line)| *line == "[[reference]]")
        .nth(table)
        .unwrap()
        .0
        + 1;
    assert_eq!(problem.line, Some(line), "{error}");
    problem
}

#[test]
fn reference_keys_are_accepted_with_documented_defaults() {
    let config = parse(&with_reference(REFERENCE)).unwrap();
    assert_eq!(config.station.references.len(), 1);
    let reference = &config.station.references[0];
    assert_eq!(reference.kind, ReferenceKind::Adsb);
    assert_eq!((reference.sac, reference.sic), (0, 200));
    assert_eq!(reference.horizontal_sigma_m, 10.0);
    assert_eq!(reference.min_nic, DEFAULT_MIN_NIC);
    assert_eq!(reference.min_nacp, DEFAULT_MIN_NACP);
    assert_eq!(config.station.sensor_index(0, 200), Some(2));
    assert_eq!(config.station.sensor_index(0, 2), Some(1));
    assert_eq!(config.station.reference_index(0, 1), None);
    let text = with_reference(
        &REFERENCE
            .replace("horizontal_sigma_m = 10.0\n", "min_nic = 5\nmin_nacp = 0\n")
            .replace("vertical_sigma_m = 15.0\n", ""),
    );
    let config = parse(&text).unwrap();
    let reference = &config.station.references[0];
    assert_eq!(reference.horizontal_sigma_m, DEFAULT_REFERENCE_HORIZONTAL_SIGMA_M);
    assert_eq!(reference.vertical_sigma_m, DEFAULT_REFERENCE_VERTICAL_SIGMA_M);
    assert_eq!((reference.min_nic, reference.min_nacp), (5, 0));
    // Without the table the same file is radar-only.
    assert!(parse(GOOD).unwrap().station.references.is_empty());
}

#[test]
fn reference_unknown_key_and_kind_name_their_line() {
    let text = with_reference(&REFERENCE.replace("sic = 200", "sic = 200\nnacp_floor = 8"));
    let error = parse(&text).unwrap_err();
    assert_eq!(error.problems()[0].key.as_deref(), Some("nacp_floor"), "{error}");
    assert_eq!(error.problems()[0].line, Some(line_of(&text, "nacp_floor")), "{error}");
    let text = with_reference(&REFERENCE.replace("\"adsb\"", "\"mlat\""));
    let error = parse(&text).unwrap_err();
    assert!(error.to_string().contains("mlat"), "{error}");
    assert_eq!(
        error.problems()[0].line,
        Some(line_of(&text, "kind = \"mlat\"")),
        "{error}"
    );
    let text = with_reference(&REFERENCE.replace("kind = \"adsb\"\n", ""));
    let error = parse(&text).unwrap_err();
    assert_eq!(error.problems()[0].key.as_deref(), Some("kind"), "{error}");
}

#[test]
fn reference_source_may_not_clash_with_a_radar_or_another_reference() {
    let text = with_reference(&REFERENCE.replace("sic = 200", "sic = 2"));
    let problem = reference_problem(&text, "sic", 0);
    assert!(problem.message.contains("0/2"), "{problem:?}");
    assert!(
        problem
            .message
            .contains(&format!("line {}", line_of(&text, "sic = 2") - 3)),
        "{problem:?}"
    );
    let second = REFERENCE.replace("ADS-B Barcelona", "ADS-B Girona");
    let text = with_reference(&format!("{REFERENCE}{second}"));
    reference_problem(&text, "sic", 1);
    let text = with_reference(&format!("{REFERENCE}{}", REFERENCE.replace("sic = 200", "sic = 201")));
    reference_problem(&text, "name", 1);
    let text = with_reference(&REFERENCE.replace("ADS-B Barcelona", "R2"));
    reference_problem(&text, "name", 0);
    let text = with_reference(&REFERENCE.replace("ADS-B Barcelona", " "));
    reference_problem(&text, "name", 0);
}

#[test]
fn reference_bad_values_name_their_key() {
    for (from, to, key) in [
        (
            "horizontal_sigma_m = 10.0",
            "horizontal_sigma_m = 0.0",
            "horizontal_sigma_m",
        ),
        (
            "horizontal_sigma_m = 10.0",
            "horizontal_sigma_m = nan",
            "horizontal_sigma_m",
        ),
        ("vertical_sigma_m = 15.0", "vertical_sigma_m = -1.0", "vertical_sigma_m"),
        (
            "vertical_sigma_m = 15.0",
            "vertical_sigma_m = 15.0\nmin_nic = 12",
            "min_nic",
        ),
        (
            "vertical_sigma_m = 15.0",
            "vertical_sigma_m = 15.0\nmin_nacp = 200",
            "min_nacp",
        ),
    ] {
        let text = with_reference(&REFERENCE.replace(from, to));
        reference_problem(&text, key, 0);
    }
    // A floor that is not a byte is a type error at its own line.
    let text = with_reference(&REFERENCE.replace("sic = 200", "sic = 200\nmin_nacp = -1"));
    let error = parse(&text).unwrap_err();
    assert_eq!(error.problems()[0].key.as_deref(), Some("min_nacp"), "{error}");
    assert_eq!(error.problems()[0].line, Some(line_of(&text, "min_nacp")), "{error}");
}

#[test]
fn one_radar_with_a_reference_is_enough_and_the_capacity_counts_both() {
    let one_radar = "[[radar]]\nname = \"R1\"\nsac = 0\nsic = 1\nlatitude_deg = 56\nlongitude_deg = 60\nheight_m = 0\n";
    let config = parse(&format!("{one_radar}{REFERENCE}")).unwrap();
    assert_eq!((config.station.radars.len(), config.station.references.len()), (1, 1));
    let error = parse(REFERENCE).unwrap_err();
    assert_eq!(error.problems()[0].key.as_deref(), Some("radar"), "{error}");
    let mut text = String::new();
    for sic in 0..MAX_RADARS {
        text.push_str(&format!(
            "[[radar]]\nname = \"R{sic}\"\nsac = 1\nsic = {sic}\nlatitude_deg = 56\nlongitude_deg = 60\nheight_m = 0\n"
        ));
    }
    let config = parse(&text).unwrap();
    assert_eq!(config.station.radars.len(), MAX_RADARS);
    let error = parse(&format!("{text}{REFERENCE}")).unwrap_err();
    let problem = &error.problems()[0];
    assert!(problem.message.contains("1 references"), "{error}");
    assert_eq!(
        problem.line,
        Some(line_of(&format!("{text}{REFERENCE}"), "[[reference]]"))
    );
}

#[test]
fn metrics_section_is_optional_and_checked() {
    assert_eq!(parse(GOOD).unwrap().metrics, None);
    let text = format!("{GOOD}\n[metrics]\naddress = \"127.0.0.1:9975\"\n");
    let address = parse(&text).unwrap().metrics.map(|metrics| metrics.address);
    assert_eq!(address, Some(SocketAddr::from(([127, 0, 0, 1], 9975))));

    let metrics_line = GOOD.lines().count() + 2;
    let text = format!("{GOOD}\n[metrics]\naddress = \"127.0.0.1:9975\"\nport = 9975\n");
    let error = parse(&text).unwrap_err();
    assert_eq!(error.problems()[0].key.as_deref(), Some("port"), "{error}");
    assert_eq!(error.problems()[0].line, Some(metrics_line + 2), "{error}");

    let text = format!("{GOOD}\n[metrics]\naddress = \"localhost\"\n");
    let error = parse(&text).unwrap_err();
    assert_eq!(error.problems()[0].key.as_deref(), Some("address"), "{error}");
    assert_eq!(error.problems()[0].line, Some(metrics_line), "{error}");
    assert!(error.to_string().contains("localhost"), "{error}");
}

#[test]
fn example_config_validates() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/example-config.toml");
    let config = Config::load(&path).unwrap_or_else(|e| panic!("{e}"));
    assert!(config.station.radars.len() >= 2);
    assert!(config.checkpoint.is_some());
}
