use std::time::Duration;

use azbias_core::asterix::{cat021, cat048, BlockWriter, DataSource, PolarPosition, TimeOfDay};
use azbias_core::radar::{DEFAULT_AZIMUTH_SIGMA_DEG, DEFAULT_RANGE_SIGMA_M};

use crate::report::Status;

use super::*;

/// Radars `a` (0/1 at 56 N 60 E) and `b` (0/2 at 57 N 60 E) with the default sigmas, terms and settings.
fn two_radars() -> StationConfig {
    let radar = |name: &str, sic: u8, latitude_deg: f64| RadarConfig {
        name: name.to_owned(),
        sac: 0,
        sic,
        latitude_deg,
        longitude_deg: 60.0,
        height_m: 0.0,
        range_sigma_m: DEFAULT_RANGE_SIGMA_M,
        azimuth_sigma_deg: DEFAULT_AZIMUTH_SIGMA_DEG,
        terms: None,
    };
    StationConfig {
        radars: vec![radar("a", 1, 56.0), radar("b", 2, 57.0)],
        ..StationConfig::default()
    }
}

/// [`two_radars`] with a window and period of these lengths (s).
fn windowed(window_s: f64, period_s: f64) -> StationConfig {
    let mut config = two_radars();
    config.estimator.window_s = window_s;
    config.estimator.period_s = period_s;
    config
}

/// A CAT048 block of plots (SIC, time of day, range NM, azimuth deg).
fn payload(plots: &[(u8, f64, f64, f64)]) -> Vec<u8> {
    let mut buffer = vec![0u8; 60_000];
    let mut writer = BlockWriter::new(&mut buffer, cat048::CATEGORY).unwrap();
    for &(sic, tod, range_nm, azimuth_deg) in plots {
        writer
            .push(&cat048::Repr {
                data_source: Some(DataSource { sac: 0, sic }),
                time_of_day: Some(TimeOfDay::from_seconds(tod).unwrap()),
                measured_position: Some(PolarPosition::from_range_azimuth(range_nm, azimuth_deg).unwrap()),
                mode3a: Some(azbias_core::asterix::OctalCode::new(0o1234)),
                ..Default::default()
            })
            .unwrap();
    }
    writer.finish().to_vec()
}

#[test]
fn filter_combines_independent_windows_only() {
    let sigma = 1e-4;
    let mut station = Station::new(windowed(1800.0, 60.0));
    // Thirty windows a minute apart, all overlapping the first: each stands alone.
    for k in 0..30 {
        let t = 1800.0 + 60.0 * k as f64;
        let filter = station.combine(0, 0.005, sigma, 0.0 + 60.0 * k as f64, t, 0.0);
        assert_eq!(filter.variance_rad2, sigma * sigma);
    }
    // A window whose plots all follow the first solve combines with it: half the variance.
    let filter = station.combine(0, 0.0052, sigma, 1800.0, 3600.0, 0.0);
    assert!((filter.variance_rad2 / (sigma * sigma) - 0.5).abs() < 1e-12);
    assert!((filter.bias_rad - 0.0051).abs() < 1e-12);
    // The same window again gives the same, and replaces its entry.
    assert_eq!(station.combine(0, 0.0052, sigma, 1800.0, 3600.0, 0.0), filter);
    assert!(station.history[0].len() <= 32, "{}", station.history[0].len());
    // Drift makes the prior count less.
    let drifting = BiasFilter::combine(Some(filter), 0.0051, sigma, 3600.0 + 36_000.0, 1e-9);
    assert!(drifting.variance_rad2 > 0.9 * sigma * sigma);
    // A jump far beyond both sigmas restarts at the new estimate.
    let jumped = BiasFilter::combine(Some(filter), 0.02, sigma, 5400.0, 0.0);
    assert_eq!(jumped.bias_rad, 0.02);
}

#[test]
fn midnight_unknown_radars_duplicates_and_garbage_are_handled() {
    let mut station = Station::new(two_radars());
    let before = payload(&[(1, 86_399.0, 50.0, 10.0), (2, 86_399.5, 60.0, 20.0)]);
    let after = payload(&[(1, 1.0, 50.1, 10.1), (9, 1.5, 60.0, 20.0)]);
    assert_eq!(station.ingest(&before, Source(0)).plots, 2);
    let ingested = station.ingest(&after, Source(1));
    assert_eq!((ingested.plots, ingested.dropped), (1, 1));
    assert_eq!(station.latest_s, Some(86_401.0));
    assert_eq!(station.ingest(&before, Source(1)).dropped, 2);
    assert_eq!(station.counters().duplicates, 2);
    assert_eq!(station.counters().unknown_radar, 1);
    assert_eq!(station.unknown_sources().get(&(0, 9)), Some(&1));
    // Garbage and truncated blocks: counted, never a panic.
    let mut cut = before.clone();
    cut.truncate(before.len() - 3);
    let _ = station.ingest(&cut, Source(0));
    let _ = station.ingest(&[0xFF; 40], Source(0));
    let _ = station.ingest(&[], Source(0));
    let _ = station.ingest(&[48, 0, 5, 0x80, 0x00], Source(0));
    assert_eq!(
        station.counters().decode_error_total(),
        3,
        "{:?}",
        station.counters().decode_errors
    );
    assert_eq!(station.counters().plots_by_source.get(&0), Some(&2));
    // Weather and tracker blocks on the same LAN are counted by category, not as errors.
    let _ = station.ingest(&[8, 0, 5, 0xAA, 0xBB, 62, 0, 4, 0x00, 8, 0, 3], Source(0));
    assert_eq!(station.counters().decode_error_total(), 3);
    let skipped = &station.counters().skipped_blocks_by_category;
    assert_eq!((skipped.get(&8), skipped.get(&62)), (Some(&2), Some(&1)), "{skipped:?}");
}

#[test]
fn the_buffer_is_bounded() {
    let mut config = two_radars();
    config.estimator.max_plots = 1000;
    let mut station = Station::new(config);
    for k in 0..15 {
        let plots: Vec<_> = (0..100)
            .map(|i| (1, 1000.0 + k as f64 * 10.0 + i as f64 * 0.05, 50.0, i as f64))
            .collect();
        let _ = station.ingest(&payload(&plots), Source(0));
    }
    assert_eq!(station.buffered_plots(), 1000);
    assert_eq!(station.counters().dropped_full, 500);
}

/// One CAT021 report of SAC/SIC 0/200 at `tod` s: address 0xABCDEF over 56.5 N 60.3 E at 9000 m, without
/// quality indicators.
fn adsb_payload(tod: f64) -> Vec<u8> {
    let mut buffer = vec![0u8; 512];
    let mut writer = BlockWriter::new(&mut buffer, cat021::CATEGORY).unwrap();
    writer
        .push(&cat021::Repr {
            data_source: Some(DataSource { sac: 0, sic: 200 }),
            time_of_applicability_position: Some(TimeOfDay::from_seconds(tod).unwrap()),
            high_resolution_position: Some(cat021::HighResolutionPosition::from_degrees(56.5, 60.3).unwrap()),
            geometric_height: Some(
                cat021::GeometricHeight::from_feet(9000.0 / azbias_core::plot::METRES_PER_FOOT).unwrap(),
            ),
            target_address: Some(azbias_core::asterix::AircraftAddress(0xABCDEF)),
            ..Default::default()
        })
        .unwrap();
    writer.finish().to_vec()
}

#[test]
fn reference_plots_survive_a_checkpoint_and_follow_their_sac_sic() {
    // Floors of 0 take a report without I021/090.
    let mut with_reference = two_radars();
    with_reference.references.push(ReferenceConfig {
        name: "adsb".to_owned(),
        kind: ReferenceKind::Adsb,
        sac: 0,
        sic: 200,
        horizontal_sigma_m: DEFAULT_REFERENCE_HORIZONTAL_SIGMA_M,
        vertical_sigma_m: DEFAULT_REFERENCE_VERTICAL_SIGMA_M,
        min_nic: 0,
        min_nacp: 0,
    });
    let mut station = Station::new(with_reference.clone());
    let _ = station.ingest(&payload(&[(1, 1000.0, 50.0, 10.0)]), Source(0));
    let ingested = station.ingest(&adsb_payload(1000.5), Source(0));
    assert_eq!((ingested.plots, ingested.dropped), (1, 0));
    assert_eq!(station.counters().reference_reports, 1);
    // The report is placed from the first radar's site: 56 N 60 E to 56.5 N 60.3 E is about 60 km.
    let report = station.plots.back().copied().unwrap();
    assert_eq!((report.radar, report.mode_s), (2, Some(0xABCDEF)));
    assert!((55_000.0..65_000.0).contains(&report.range_m), "{report:?}");
    let state = station.state();
    assert_eq!(state.radars, vec![(0, 1), (0, 2), (0, 200)]);

    let mut restored = Station::new(with_reference);
    restored.restore(state.clone(), 0.0);
    assert_eq!(restored.buffered_plots(), 2);
    assert_eq!(restored.plots.back(), Some(&report));
    // A configuration without the reference keeps the radar's plot only, and takes the station's CAT021 as
    // an unknown source.
    let mut radar_only = Station::new(two_radars());
    radar_only.restore(state, 0.0);
    assert_eq!(radar_only.buffered_plots(), 1);
    let _ = radar_only.ingest(&adsb_payload(1001.5), Source(0));
    assert_eq!(radar_only.unknown_sources().get(&(0, 200)), Some(&1));
    assert_eq!(radar_only.buffered_plots(), 1);
}

#[test]
fn quiet_feeds_still_get_a_report_after_a_period_of_wall_time() {
    let mut station = Station::new(windowed(600.0, 60.0));
    let _ = station.ingest(&payload(&[(1, 1000.0, 50.0, 10.0), (2, 1001.0, 60.0, 20.0)]), Source(0));
    let start = Now::system();
    assert!(station.poll(start).is_none());
    let later = |s: u64| Now {
        instant: start.instant + Duration::from_secs(s),
        utc: start.utc,
    };
    assert!(station.poll(later(30)).is_none());
    let report = station.poll(later(61)).expect("a report after a quiet period");
    assert_eq!(report.radars[0].status, Status::NoData);
    assert_eq!(report.termination, "no_aircraft");
    // Plot time drives the schedule: a plot past the next boundary gives a report at once.
    let _ = station.ingest(&payload(&[(1, 1061.0, 50.0, 10.0)]), Source(0));
    let report = station.poll(later(62)).expect("a report on plot time");
    assert_eq!(report.window.end_tod_s, 1060.0);
}
