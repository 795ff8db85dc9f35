use super::*;
use azbias_core::geo::Geodetic;

fn radars() -> Vec<Radar> {
    vec![
        Radar::new(Geodetic::from_degrees(56.745, 60.8, 280.0)),
        Radar::new(Geodetic::from_degrees(57.25, 60.25, 300.0)),
    ]
}

/// Plots of an aircraft flying east at 200 m/s along y = `north_m` in radar 0's frame, seen by both radars
/// every 5 s, as (radar, time) pairs.
fn flight(
    associator: &Associator,
    north_m: f64,
    mode_s: Option<u32>,
    code: Option<u16>,
    t0: f64,
    n: usize,
) -> Vec<PlotInput> {
    let mut plots = Vec::new();
    for k in 0..n {
        let t = t0 + 5.0 * k as f64;
        let system = Vector3::new(-40_000.0 + 200.0 * (t - t0), north_m, 9000.0);
        for (r, geometry) in associator.radars().iter().enumerate() {
            let local = geometry.local(&system);
            plots.push(PlotInput {
                radar: r as u8,
                time_s: t + r as f64,
                range_m: local.norm(),
                azimuth_rad: local.x.atan2(local.y).rem_euclid(std::f64::consts::TAU),
                altitude: Some(Altitude::Pressure { metres: 9000.0 }),
                mode_s,
                mode3a: code,
            });
        }
    }
    plots
}

#[test]
fn repeated_code_far_apart_is_two_aircraft() {
    let associator = Associator::new(&radars(), AssociationConfig::default());
    let mut plots = flight(&associator, 0.0, None, Some(0o7000), 100.0, 40);
    plots.extend(flight(&associator, 60_000.0, None, Some(0o7000), 100.0, 40));
    let association = associator.associate(&plots, &[]);
    assert_eq!(association.shared.len(), 2, "{association:?}");
    assert!(association.shared.iter().all(|t| t.plots.len() == 80));
}

#[test]
fn mode_s_and_code_only_radars_meet() {
    let associator = Associator::new(&radars(), AssociationConfig::default());
    let mut plots = flight(&associator, 0.0, Some(0xABCDEF), Some(0o1234), 100.0, 40);
    // Radar 1 does not read Mode S.
    for plot in plots.iter_mut().filter(|p| p.radar == 1) {
        plot.mode_s = None;
    }
    let association = associator.associate(&plots, &[]);
    assert_eq!(association.shared.len(), 1, "{association:?}");
    assert_eq!(association.shared[0].plots.len(), 80);
    assert_eq!(association.shared[0].key, TrackKey::ModeS(0xABCDEF));
}

#[test]
fn code_change_without_mode_s_is_followed() {
    let associator = Associator::new(&radars(), AssociationConfig::default());
    let mut plots = flight(&associator, 0.0, None, Some(0o1234), 100.0, 60);
    for plot in plots.iter_mut().filter(|p| p.time_s >= 250.0) {
        plot.mode3a = Some(0o4321);
    }
    let association = associator.associate(&plots, &[]);
    assert_eq!(association.shared.len(), 1, "{association:?}");
    assert_eq!(association.shared[0].plots.len(), 120);
}

#[test]
fn reference_reports_join_the_radar_track_of_their_address_at_their_time() {
    let mut sensors = radars();
    sensors.truncate(1);
    sensors.push(Radar::position_reference(sensors[0].site, 10.0, 15.0));
    let associator = Associator::new(&sensors, AssociationConfig::default());
    // Radar 0 plots at t, the reference reports at t + 1 s: its last report comes after the track's last plot.
    let mut plots = flight(&associator, 0.0, Some(0xABCDEF), Some(0o1234), 100.0, 40);
    let mut stray = flight(&associator, 30_000.0, Some(0x123456), None, 100.0, 10);
    stray.retain(|plot| plot.radar == 1);
    plots.extend(stray);
    let mut early = flight(&associator, 0.0, Some(0xABCDEF), None, 50.0, 1);
    early.retain(|plot| plot.radar == 1);
    plots.extend(early);
    // A Mode-3/A-only aircraft the radar alone sees.
    let mut lonely = flight(&associator, 60_000.0, None, Some(0o5555), 100.0, 10);
    lonely.retain(|plot| plot.radar == 0);
    plots.extend(lonely);
    let association = associator.associate(&plots, &[]);
    assert_eq!(association.shared.len(), 1, "{association:?}");
    let track = &association.shared[0];
    assert_eq!(track.key, TrackKey::ModeS(0xABCDEF));
    assert_eq!(track.plots_per_radar, vec![40, 39]);
    assert!(track.plots.windows(2).all(|w| plots[w[0]].time_s <= plots[w[1]].time_s));
    assert_eq!(association.reference_unmatched, 1 + 10 + 1);
    assert_eq!(association.single_radar, 10);
    // The same radar plots without their reference reports: one radar, nothing shared.
    let radar_only: Vec<PlotInput> = plots.iter().filter(|plot| plot.radar == 0).copied().collect();
    let association = associator.associate(&radar_only, &[]);
    assert!(association.shared.is_empty(), "{association:?}");
    assert_eq!(association.single_radar, 50);
}

#[test]
fn unidentified_and_single_radar_plots_are_left_out() {
    let associator = Associator::new(&radars(), AssociationConfig::default());
    let mut plots = flight(&associator, 0.0, None, None, 100.0, 10);
    let mut lonely = flight(&associator, 30_000.0, None, Some(0o5555), 100.0, 10);
    lonely.retain(|p| p.radar == 0);
    plots.extend(lonely);
    let association = associator.associate(&plots, &[]);
    assert!(association.shared.is_empty());
    assert_eq!(association.unidentified, 20);
    assert_eq!(association.single_radar, 10);
}

#[test]
fn fit_is_the_line_through_the_recent_plots_only() {
    let config = AssociationConfig::default();
    // Older than FIT_SPAN_S before the last plot: far off the line, so a fit that used them would show it.
    let mut history: VecDeque<(f64, [f64; 2])> = (0..4).map(|k| (36_000.0 + k as f64, [9e4, -9e4])).collect();
    // At times of day (cancellation would show), on a line at (120, -50) m/s, and 10 km out.
    let line = |t: f64| [10_000.0 + 120.0 * (t - 36_100.0), 10_000.0 - 50.0 * (t - 36_100.0)];
    history.extend((0..11).map(|k| 36_100.0 + 2.0 * k as f64).map(|t| (t, line(t))));
    let fit = Fit::of(&history, 36_120.0, &config).expect("eleven plots over 20 s");
    assert!(
        (fit.velocity[0] - 120.0).abs() < 1e-9 && (fit.velocity[1] + 50.0).abs() < 1e-9,
        "{fit:?}"
    );
    assert!((fit.mean_time_s - 36_110.0).abs() < 1e-9, "{fit:?}");
    for t in [36_100.0, 36_125.0] {
        let (at, expected) = (fit.at(t), line(t));
        assert!(
            (at[0] - expected[0]).abs() < 1e-6 && (at[1] - expected[1]).abs() < 1e-6,
            "{at:?} at {t}"
        );
    }
    // Fewer than FIT_MIN_PLOTS recent plots, or too short a span: no line.
    assert!(Fit::of(&history, 36_137.0, &config).is_none());
    let short: VecDeque<_> = history.iter().copied().filter(|(t, _)| *t >= 36_114.0).collect();
    assert!(Fit::of(&short, 36_120.0, &config).is_none());
}

/// A generated window of `aircraft` straight flights over 240 km by 240 km, seen by three radars (the third reads no
/// Mode S): in every four aircraft, one with an address on 7000, one code-only on 7000, one code-only and one with
/// an address changing code midway (each radar reads the new code within two of its scans). Some plots carry
/// neither, and stray plots on 7000 appear all over. Range and azimuth noise, one scan in ten missed.
fn crowded_window(associator: &Associator, aircraft: usize, seed: u64) -> Vec<PlotInput> {
    use rand_core::{RngCore, SeedableRng};
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut uniform =
        move |low: f64, high: f64| low + (high - low) * (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
    const SCAN_PERIODS_S: [f64; 3] = [4.0, 5.0, 10.0];
    const CODE_ONLY_RADAR: usize = 2;
    let polar = |geometry: &RadarGeometry, system: Vector3<f64>| {
        let local = geometry.local(&system);
        (local.norm(), local.x.atan2(local.y).rem_euclid(std::f64::consts::TAU))
    };
    let mut plots = Vec::new();
    for index in 0..aircraft {
        let start = [uniform(-120e3, 120e3), uniform(-120e3, 120e3)];
        let heading = uniform(0.0, std::f64::consts::TAU);
        let speed = uniform(150.0, 250.0);
        let height = uniform(6000.0, 12_000.0);
        let start_s = uniform(0.0, 1200.0);
        let end_s = start_s + uniform(300.0, 900.0);
        let change_s = uniform(start_s, end_s);
        let address = matches!(index % 4, 0 | 3).then_some(0x400000 + index as u32);
        let (first_code, second_code) = match index % 4 {
            0 | 1 => (0o7000, 0o7000),
            _ => (0o1000 + index as u16, 0o4000 + index as u16),
        };
        for (radar, geometry) in associator.radars().iter().enumerate() {
            let phase = uniform(0.0, SCAN_PERIODS_S[radar]);
            let radar_change_s = change_s + uniform(0.0, 2.0 * SCAN_PERIODS_S[radar]);
            let mut time_s = start_s + phase;
            while time_s < end_s {
                let flown = speed * (time_s - start_s);
                let system = Vector3::new(
                    start[0] + flown * heading.sin(),
                    start[1] + flown * heading.cos(),
                    height,
                );
                let (range_m, azimuth_rad) = polar(geometry, system);
                let code = if time_s < radar_change_s {
                    first_code
                } else {
                    second_code
                };
                let unreadable = uniform(0.0, 1.0) < 0.02;
                if uniform(0.0, 1.0) < 0.9 {
                    plots.push(PlotInput {
                        radar: radar as u8,
                        time_s,
                        range_m: range_m + uniform(-60.0, 60.0),
                        azimuth_rad: azimuth_rad + uniform(-0.001, 0.001),
                        altitude: Some(Altitude::Pressure { metres: height }),
                        mode_s: address.filter(|_| radar != CODE_ONLY_RADAR && !unreadable),
                        mode3a: Some(code).filter(|_| !unreadable),
                    });
                }
                time_s += SCAN_PERIODS_S[radar];
            }
        }
    }
    for radar in 0..associator.radars().len() {
        for stray in 0..60 {
            let system = Vector3::new(uniform(-120e3, 120e3), uniform(-120e3, 120e3), 3000.0);
            let (range_m, azimuth_rad) = polar(&associator.radars()[radar], system);
            plots.push(PlotInput {
                radar: radar as u8,
                time_s: 30.0 * stray as f64 + uniform(0.0, 30.0),
                range_m,
                azimuth_rad,
                altitude: None,
                mode_s: None,
                mode3a: Some(0o7000),
            });
        }
    }
    plots
}

fn three_radars() -> Vec<Radar> {
    let mut sensors = radars();
    sensors.push(Radar::new(Geodetic::from_degrees(56.9, 61.4, 250.0)));
    sensors
}

/// The searches the index replaced: every track of the code for a plot, every pair of tracks for a code change.
struct Exhaustive;

impl Candidates for Exhaustive {
    fn update(&mut self, _tracks: &[Building], _t: usize, _time_s: f64) {}

    fn for_each_near(&self, tracks: &[Building], code: u16, _position: [f64; 2], mut offer: impl FnMut(usize)) {
        for t in (0..tracks.len()).filter(|&t| tracks[t].code == Some(code)) {
            offer(t);
        }
    }

    fn for_each_successor(&self, tracks: &[Building], mut offer: impl FnMut(usize, usize)) {
        for a in 0..tracks.len() {
            for b in 0..tracks.len() {
                offer(a, b);
            }
        }
    }
}

#[test]
fn indexed_search_associates_as_the_exhaustive_one() {
    let associator = Associator::new(&three_radars(), AssociationConfig::default());
    for (aircraft, seed) in [(40, 7), (120, 11)] {
        let plots = crowded_window(&associator, aircraft, seed);
        let biases = [0.001, -0.002, 0.0];
        let indexed = associator.associate(&plots, &biases);
        assert_eq!(indexed, associator.associate_with(&plots, &biases, Exhaustive));
        // The window holds what the searches are for: shared tracks of 7000 without an address, code-only
        // tracks joined across a code change, and addresses that met a code-only track.
        let codes = |track: &AssociatedTrack| {
            let mut codes: Vec<u16> = track.plots.iter().filter_map(|&i| plots[i].mode3a).collect();
            codes.sort_unstable();
            codes.dedup();
            codes
        };
        let code_only = |track: &&AssociatedTrack| matches!(track.key, TrackKey::Mode3A { .. });
        assert!(
            indexed
                .shared
                .iter()
                .filter(code_only)
                .filter(|t| codes(t) == [0o7000])
                .count()
                >= aircraft / 8
        );
        assert!(indexed.shared.iter().filter(code_only).any(|t| codes(t).len() == 2));
        assert!(indexed
            .shared
            .iter()
            .any(|t| !code_only(&t) && t.plots.iter().any(|&i| plots[i].mode_s.is_none())));
    }
}

/// `plots`' ids (their indices) whose times are in `(after_s, until_s]`, with the plots.
fn batch(plots: &[PlotInput], after_s: f64, until_s: f64) -> impl Iterator<Item = (usize, &PlotInput)> {
    plots
        .iter()
        .enumerate()
        .filter(move |(_, plot)| plot.time_s > after_s && plot.time_s <= until_s)
}

#[test]
fn tracks_carried_minute_by_minute_are_the_whole_windows() {
    let associator = Associator::new(&three_radars(), AssociationConfig::default());
    let plots = crowded_window(&associator, 120, 11);
    let biases = [0.001, -0.002, 0.0];
    let mut tracking = associator.tracking();
    let mut end_s = f64::NEG_INFINITY;
    for minute in 1..=40 {
        let until_s = 60.0 * f64::from(minute);
        associator.extend(&mut tracking, batch(&plots, end_s, until_s), &biases);
        end_s = until_s;
    }
    assert!(plots.iter().all(|plot| plot.time_s <= end_s));
    let ids: Vec<usize> = (0..plots.len()).collect();
    let carried = associator.window(&tracking, &plots, &ids);
    assert_eq!(carried, associator.associate(&plots, &biases));
    assert!(carried.shared.len() >= 60, "{}", carried.shared.len());
}

#[test]
fn forgotten_plots_leave_the_windows_and_the_later_tracks_unchanged() {
    let associator = Associator::new(&three_radars(), AssociationConfig::default());
    let config = AssociationConfig::default();
    let plots = crowded_window(&associator, 120, 7);
    let biases = [0.0; 3];
    // Ids in time order, as the station buffers them, so that forgetting the first ids forgets the oldest plots.
    let mut sorted = plots.clone();
    sorted.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
    let (split_s, forget_s) = (1200.0, 900.0);
    let first_kept = sorted.partition_point(|plot| plot.time_s < forget_s);

    let mut kept = associator.tracking();
    associator.extend(&mut kept, batch(&sorted, f64::NEG_INFINITY, split_s), &biases);
    let mut forgetting = associator.tracking();
    associator.extend(&mut forgetting, batch(&sorted, f64::NEG_INFINITY, split_s), &biases);
    let before = forgetting.len();
    forgetting.forget(first_kept, split_s, &config);
    assert!(
        forgetting.len() < before,
        "tracks that ended before {forget_s} s are gone"
    );
    for tracking in [&mut kept, &mut forgetting] {
        associator.extend(tracking, batch(&sorted, split_s, f64::INFINITY), &biases);
    }
    // The index and address map filed again after forgetting give the later plots the same tracks.
    let ids: Vec<usize> = (first_kept..sorted.len()).collect();
    let window = &sorted[first_kept..];
    let from_forgetting = associator.window(&forgetting, window, &ids);
    assert_eq!(from_forgetting, associator.window(&kept, window, &ids));
    assert!(from_forgetting
        .shared
        .iter()
        .all(|track| track.plots.iter().all(|&i| i < window.len())));
    assert!(from_forgetting.shared.len() >= 40, "{}", from_forgetting.shared.len());
}
