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
