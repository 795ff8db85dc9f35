use super::*;

#[test]
fn schema_field_names_and_nulls() {
    let report = Report {
        time_utc: format_utc(SystemTime::UNIX_EPOCH),
        window: Window {
            start_tod_s: 86_000.0,
            end_tod_s: 100.0,
        },
        radars: vec![RadarReport {
            name: "R1".into(),
            sac: 0,
            sic: 1,
            azimuth_bias_deg: None,
            azimuth_bias_sigma_deg: None,
            plots: 0,
            status: Status::NoData,
            ecc_sin_deg: None,
            ecc_sin_sigma_deg: None,
            ecc_cos_deg: None,
            ecc_cos_sigma_deg: None,
            range_bias_m: Some(None),
            range_bias_sigma_m: Some(None),
            range_gain: None,
            range_gain_sigma: None,
            time_bias_s: None,
            time_bias_sigma_s: None,
            unobservable_terms: vec!["range_bias".into()],
            window_azimuth_bias_deg: None,
            window_azimuth_bias_sigma_deg: None,
            azimuth_residual_rms_deg: None,
            range_residual_rms_m: None,
            outliers: 0,
        }],
        references: Vec::new(),
        aircraft: 0,
        plots: 0,
        solver: "lm".into(),
        converged: false,
        solve_ms: 0.5,
        termination: "no_aircraft".into(),
        iterations: 0,
        residual_variance: None,
        time_bias_gauge: None,
        association: AssociationSummary::default(),
        counters: Counters::default(),
        feeds: Vec::new(),
    };
    let value: serde_json::Value = serde_json::from_str(&report.to_json_line()).unwrap();
    assert_eq!(value["time_utc"], "1970-01-01T00:00:00.000Z");
    assert_eq!(value["window"]["start_tod_s"], 86_000.0);
    let radar = &value["radars"][0];
    for key in [
        "name",
        "sac",
        "sic",
        "azimuth_bias_deg",
        "azimuth_bias_sigma_deg",
        "plots",
        "status",
    ] {
        assert!(radar.get(key).is_some(), "{key}");
    }
    assert!(radar["azimuth_bias_deg"].is_null());
    assert_eq!(radar["status"], "no_data");
    // A term the radar estimates but the window does not determine is null; one it does not estimate is absent.
    assert!(radar["range_bias_m"].is_null() && radar.get("range_bias_m").is_some());
    assert!(radar.get("range_gain").is_none());
    assert_eq!(radar["unobservable_terms"][0], "range_bias");
    let back: Report = serde_json::from_value(value.clone()).unwrap();
    assert_eq!(back, report);
    for key in ["aircraft", "plots", "solver", "converged", "solve_ms"] {
        assert!(value.get(key).is_some(), "{key}");
    }
}
