use super::*;

fn track() -> SolvedTrack {
    SolvedTrack {
        key: TrackKey::ModeS(0x155A01),
        vertex_times_s: vec![100.0, 110.0, 130.0],
        vertices: vec![[0.0, 0.0, 9000.0], [1000.0, 0.0, 9000.0], [1000.0, 4000.0, 9100.0]],
        altitude_offset_m: 0.0,
        plots: Vec::new(),
    }
}

/// A Mode-3/A-only track continues the earlier track of its code that passes by its first plot in the
/// earlier span, whatever its key's start; one of another code, far away, or outside every span continues none.
#[test]
fn mode_3a_track_continues_the_earlier_track_of_its_code_nearby() {
    let geometry = RadarGeometry {
        radar: Radar {
            site: azbias_core::geo::Geodetic::from_degrees(56.7, 60.8, 300.0),
            range_sigma_m: 50.0,
            azimuth_sigma_rad: 0.001,
            terms: azbias_core::radar::TermSet::NONE,
            kind: SensorKind::Radar,
        },
        rotation: nalgebra::Matrix3::identity(),
        offset: nalgebra::Vector3::zeros(),
    };
    let along = |key: TrackKey, north_m: f64| SolvedTrack {
        key,
        vertex_times_s: vec![0.0, 100.0, 200.0],
        vertices: vec![
            [0.0, north_m, 9000.0],
            [23_000.0, north_m, 9000.0],
            [46_000.0, north_m, 9000.0],
        ],
        altitude_offset_m: 0.0,
        plots: Vec::new(),
    };
    let north = TrackKey::Mode3A {
        code: 0o7000,
        start_ms: 0,
    };
    let south = TrackKey::Mode3A {
        code: 0o7000,
        start_ms: 20_000,
    };
    let earlier = [
        along(north, 50_000.0),
        along(south, -50_000.0),
        along(TrackKey::ModeS(0x4840D6), 50_000.0),
    ];
    let plot_at = |time_s: f64, east_m: f64, north_m: f64| Plot {
        radar: 0,
        time_s,
        range_m: east_m.hypot(north_m),
        azimuth_rad: east_m.atan2(north_m).rem_euclid(std::f64::consts::TAU),
        altitude: None,
    };
    let continued = |code: u16, plots: &[Plot]| {
        continued_track(
            &earlier,
            TrackKey::Mode3A {
                code,
                start_ms: 150_000,
            },
            plots,
            &[geometry],
        )
        .map(|track| track.key)
    };
    assert_eq!(continued(0o7000, &[plot_at(150.0, 35_000.0, 50_400.0)]), Some(north));
    assert_eq!(continued(0o7000, &[plot_at(150.0, 34_000.0, -49_000.0)]), Some(south));
    assert_eq!(continued(0o2000, &[plot_at(150.0, 35_000.0, 50_400.0)]), None);
    assert_eq!(continued(0o7000, &[plot_at(150.0, 35_000.0, 60_000.0)]), None);
    assert_eq!(continued(0o7000, &[plot_at(250.0, 57_500.0, 50_000.0)]), None);
    let by_address = continued_track(&earlier, TrackKey::ModeS(0x4840D6), &[], &[geometry]);
    assert_eq!(by_address.map(|track| track.key), Some(TrackKey::ModeS(0x4840D6)));
}

#[test]
fn old_polyline_is_interpolated_inside_its_span_only() {
    let track = track();
    let at = |time_s: f64| track.position_at(time_s).map(|p| [p.x, p.y, p.z]);
    assert_eq!(at(100.0), Some([0.0, 0.0, 9000.0]));
    assert_eq!(at(105.0), Some([500.0, 0.0, 9000.0]));
    assert_eq!(at(110.0), Some([1000.0, 0.0, 9000.0]));
    assert_eq!(at(125.0), Some([1000.0, 3000.0, 9075.0]));
    assert_eq!(at(130.0), Some([1000.0, 4000.0, 9100.0]));
    assert_eq!(at(99.9), None);
    assert_eq!(at(130.1), None);
}

#[test]
fn a_panicking_solve_costs_its_window_only() {
    let radars = [Radar::new(azbias_core::geo::Geodetic::from_degrees(56.7, 60.8, 280.0))];
    let mut workspace = Workspace::default();
    // A solve that built its parts, then hit a bug (the panic hook prints the message).
    let panicked = contained(&mut workspace, |workspace| {
        workspace.0 = Some(Capacity::Four(Parts::new(&radars, ProblemConfig::default())?));
        panic!("a bug in the solve")
    });
    assert_eq!(panicked.err(), Some(SolveError::Panicked));
    assert!(workspace.0.is_none(), "the half-written parts are dropped");
    let refused = contained(&mut workspace, |_| Err(ProblemError::TooManyRadars));
    assert_eq!(refused.err(), Some(SolveError::Problem(ProblemError::TooManyRadars)));
    assert_eq!(
        SolveError::Problem(ProblemError::TooManyRadars).counter_name(),
        "TooManyRadars"
    );
}
