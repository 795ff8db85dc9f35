//! WGS-84 conversions against PROJ's (reference/geodesy_vectors.py) and round trips.

use azbias_core::geo::{Geodetic, LocalFrame};
use azbias_core::problem::{ChordHeights, MAX_INTERPOLATED_CHORD_M};
use nalgebra::Vector3;

const REFERENCE: &str = include_str!("reference/geodesy_vectors.txt");

fn reference_points() -> impl Iterator<Item = (Geodetic, Vector3<f64>)> {
    REFERENCE.lines().map(|line| {
        let v: Vec<f64> = line.split_whitespace().map(|f| f.parse().unwrap()).collect();
        (Geodetic::from_degrees(v[0], v[1], v[2]), Vector3::new(v[3], v[4], v[5]))
    })
}

#[test]
fn geodetic_to_ecef_matches_proj() {
    for (geodetic, expected) in reference_points() {
        let error = (geodetic.to_ecef() - expected).norm();
        assert!(error < 1e-5, "{geodetic:?}: {error} m from PROJ");
    }
}

#[test]
fn ecef_to_geodetic_matches_proj() {
    for (expected, ecef) in reference_points() {
        let got = Geodetic::from_ecef(&ecef);
        // 1e-10 rad is 0.6 mm on the ground.
        assert!(
            (got.latitude_rad - expected.latitude_rad).abs() < 1e-10,
            "{expected:?} -> {got:?}"
        );
        assert!(
            (got.height_m - expected.height_m).abs() < 1e-4,
            "{expected:?} -> {got:?}"
        );
        if expected.latitude_deg().abs() < 90.0 {
            assert!(
                (got.longitude_rad - expected.longitude_rad).abs() < 1e-10,
                "{expected:?} -> {got:?}"
            );
        }
    }
}

#[test]
fn round_trip_below_a_millimetre() {
    for lat in (-89..=89).step_by(7) {
        for lon in (-180..180).step_by(23) {
            for height in [-100.0, 0.0, 300.0, 12_000.0, 40_000.0] {
                let start = Geodetic::from_degrees(lat as f64 + 0.37, lon as f64 + 0.11, height);
                let ecef = start.to_ecef();
                let back = Geodetic::from_ecef(&ecef).to_ecef();
                assert!((back - ecef).norm() < 1e-3, "{start:?}");
            }
        }
    }
}

#[test]
fn local_frame_axes_and_round_trip() {
    let site = Geodetic::from_degrees(56.7431, 60.8027, 300.0);
    let frame = LocalFrame::at(site);
    // The site itself is the origin, and a point straight up the ellipsoid normal is along +U.
    assert!(frame.enu_from_geodetic(&site).norm() < 1e-6);
    let above = Geodetic {
        height_m: 1300.0,
        ..site
    };
    let enu = frame.enu_from_geodetic(&above);
    assert!((enu - Vector3::new(0.0, 0.0, 1000.0)).norm() < 1e-6, "{enu}");
    // A point slightly north has positive N and (earth curvature) negative U.
    let north = Geodetic::from_degrees(57.7431, 60.8027, 300.0);
    let enu = frame.enu_from_geodetic(&north);
    assert!(enu.x.abs() < 1e-6 && enu.y > 111_000.0 && enu.z < -900.0, "{enu}");
    let back = frame.geodetic_from_enu(&enu).to_ecef();
    assert!((back - north.to_ecef()).norm() < 1e-3);
}

#[test]
fn transform_between_frames_is_the_ecef_path() {
    let a = LocalFrame::at(Geodetic::from_degrees(56.7431, 60.8027, 300.0));
    let b = LocalFrame::at(Geodetic::from_degrees(56.1, 62.0, 150.0));
    let (rotation, offset) = a.transform_to(&b);
    let point_in_a = Vector3::new(35_000.0, -80_000.0, 9_000.0);
    let direct = rotation * point_in_a + offset;
    let via_ecef = b.enu_from_ecef(&a.ecef_from_enu(&point_in_a));
    assert!((direct - via_ecef).norm() < 1e-6);
}

#[test]
fn height_and_up_agree_with_the_full_inverse() {
    for (geodetic, ecef) in reference_points() {
        let (height, up) = Geodetic::height_and_up_from_ecef(&ecef);
        assert!((height - geodetic.height_m).abs() < 1e-4, "{geodetic:?}: {height}");
        if geodetic.latitude_deg().abs() < 90.0 {
            assert!((up - geodetic.up()).norm() < 1e-10, "{geodetic:?}: {up}");
        }
    }
}

#[test]
fn fast_height_agrees_with_the_closed_form_at_aircraft_heights() {
    for lat in (-88..=88).step_by(4) {
        for height in [-500.0, 0.0, 3000.0, 12_000.0, 40_000.0] {
            let geodetic = Geodetic::from_degrees(lat as f64 + 0.3, 60.8, height);
            let (fast, up) = Geodetic::height_and_up_from_ecef(&geodetic.to_ecef());
            assert!((fast - height).abs() < 1e-6, "{geodetic:?}: {fast}");
            assert!((up - geodetic.up()).norm() < 1e-12, "{geodetic:?}");
        }
    }
}

#[test]
fn up_is_the_gradient_of_height() {
    let position = Geodetic::from_degrees(56.2, 61.9, 11_000.0).to_ecef();
    let (_, up) = Geodetic::height_and_up_from_ecef(&position);
    for axis in 0..3 {
        let step = Vector3::ith(axis, 1.0);
        let plus = Geodetic::height_and_up_from_ecef(&(position + step)).0;
        let minus = Geodetic::height_and_up_from_ecef(&(position - step)).0;
        assert!(((plus - minus) / 2.0 - up[axis]).abs() < 1e-6, "axis {axis}");
    }
}

#[test]
fn heights_interpolated_along_a_chord_agree_with_the_exact_ones() {
    let exact = |position: &Vector3<f64>| Geodetic::height_and_up_from_ecef(position);
    let mut worst_height: f64 = 0.0;
    let mut worst_up: f64 = 0.0;
    for lat in (-80..=80).step_by(10) {
        for height in [0.0, 3000.0, 12_000.0] {
            let start = Geodetic::from_degrees(lat as f64 + 0.3, 60.8, height);
            let frame = LocalFrame::at(start);
            // Level, diagonal and steep chords (up to a climb of one in four), all of the longest length.
            for (east, north, up) in [(1.0, 0.0, 0.0), (0.6, -0.8, 0.0), (0.0, 1.0, 0.1), (-0.7, 0.7, -0.25)] {
                let direction = Vector3::new(east, north, up).normalize();
                let end = frame.ecef_from_enu(&(direction * MAX_INTERPOLATED_CHORD_M));
                let origin = start.to_ecef();
                let chord = ChordHeights {
                    start: exact(&origin),
                    end: exact(&end),
                    middle_height_m: exact(&((origin + end) / 2.0)).0,
                };
                for weight in [0.1, 0.25, 0.4, 0.6, 0.8, 0.95] {
                    let (height, gradient) = chord.at(weight);
                    let (expected, expected_up) = exact(&(origin * (1.0 - weight) + end * weight));
                    worst_height = worst_height.max((height - expected).abs());
                    worst_up = worst_up.max((gradient - expected_up).norm());
                }
            }
        }
    }
    eprintln!("worst: {worst_height:.2e} m in height, {worst_up:.2e} in the gradient");
    assert!(worst_height < 2e-3, "{worst_height} m");
    // The gradient's linear interpolation is off by about (chord / earth radius)^2 / 8.
    assert!(worst_up < 2e-6, "{worst_up}");
}
