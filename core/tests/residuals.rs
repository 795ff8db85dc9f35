//! Residual derivatives against central finite differences, and the geometric residual against a brute-force
//! distance to the measurement half-circle.

use azbias_core::geo::Geodetic;
use azbias_core::plot::{Altitude, Plot};
use azbias_core::problem::{Problem, ProblemConfig, Weighting};
use azbias_core::radar::{Radar, RadarErrors, Term};
use azbias_core::residual::Components;
use azbias_core::solve::Estimate;
use azbias_core::storage::Fixed;
use nalgebra::Vector3;

type Small = Problem<2, Fixed<1, 16, 32>>;

fn radars() -> [Radar; 2] {
    [
        Radar::new(Geodetic::from_degrees(56.74, 60.80, 300.0)),
        Radar::new(Geodetic::from_degrees(56.10, 61.95, 180.0)),
    ]
}

/// A problem with one track of plots around a point ~80 km from both radars, some with altitudes.
fn problem(weighting: Weighting) -> Small {
    let config = ProblemConfig {
        weighting,
        ..ProblemConfig::default()
    };
    let mut problem = Small::new(&radars(), config).unwrap();
    let mut plots = heapless::Vec::<Plot, 32>::new();
    for i in 0..12 {
        let altitude = match i % 3 {
            0 => None,
            1 => Some(Altitude::Pressure {
                metres: 9000.0 + 10.0 * i as f64,
            }),
            _ => Some(Altitude::Geometric { metres: 9100.0 }),
        };
        let plot = Plot {
            radar: (i % 2) as u8,
            time_s: 1000.0 + 5.0 * i as f64,
            range_m: 80_000.0 + 300.0 * i as f64,
            azimuth_rad: if i % 2 == 0 {
                2.1 + 0.002 * i as f64
            } else {
                5.5 - 0.002 * i as f64
            },
            altitude,
        };
        plots.push(plot).unwrap();
    }
    problem.add_track(&plots).unwrap();
    problem
}

/// Errors of every term, large enough that every derivative is exercised.
fn errors() -> RadarErrors {
    RadarErrors {
        azimuth_bias_rad: 0.004,
        ecc_sin_rad: 0.002,
        ecc_cos_rad: -0.003,
        range_bias_m: 80.0,
        range_gain: 3e-4,
        time_bias_s: 0.4,
    }
}

fn check_derivatives(weighting: Weighting) {
    let problem = problem(weighting);
    let errors = errors();
    let offset = 75.0;
    let velocity = Vector3::new(180.0, -120.0, 6.0);
    for tracked in problem.plots() {
        let radar = &problem.radars()[usize::from(tracked.radar)];
        // A point near the plot's measured position, off the circle so no component is at a kink.
        let point = radar.system_from_polar(tracked.range_m + 420.0, tracked.azimuth_rad + 0.01, 0.1)
            + Vector3::new(120.0, -80.0, 60.0);
        let at = problem.residual(tracked, &point, &velocity, &errors, offset);
        for c in 0..at.len {
            let scale = at.d_point[c].norm().max(1e-9);
            for axis in 0..3 {
                let h = 0.05;
                let step = Vector3::ith(axis, h);
                let plus = problem
                    .residual(tracked, &(point + step), &velocity, &errors, offset)
                    .values[c];
                let minus = problem
                    .residual(tracked, &(point - step), &velocity, &errors, offset)
                    .values[c];
                let numeric = (plus - minus) / (2.0 * h);
                assert!(
                    (numeric - at.d_point[c][axis]).abs() < 1e-5 * scale,
                    "{weighting:?} component {c} axis {axis}: analytic {} numeric {numeric}",
                    at.d_point[c][axis]
                );
            }
            for term in Term::ALL {
                let analytic = at.d_terms[c][term.index()];
                let numeric = if term == Term::TimeBias {
                    // The point is p(t - b_t): moving the bias by h moves the point by -h velocity.
                    let h = 1e-3;
                    let plus = problem.residual(tracked, &(point - velocity * h), &velocity, &errors, offset);
                    let minus = problem.residual(tracked, &(point + velocity * h), &velocity, &errors, offset);
                    (plus.values[c] - minus.values[c]) / (2.0 * h)
                } else {
                    let h = if term == Term::RangeBias { 1e-3 } else { 1e-8 };
                    let (mut up, mut down) = (errors, errors);
                    *up.get_mut(term) += h;
                    *down.get_mut(term) -= h;
                    let plus = problem.residual(tracked, &point, &velocity, &up, offset).values[c];
                    let minus = problem.residual(tracked, &point, &velocity, &down, offset).values[c];
                    (plus - minus) / (2.0 * h)
                };
                let tolerance = 1e-5 * analytic.abs().max(1.0);
                assert!(
                    (numeric - analytic).abs() < tolerance,
                    "{weighting:?} component {c} {term:?}: analytic {analytic} numeric {numeric}"
                );
            }
            let h = 0.1;
            let plus = problem.residual(tracked, &point, &velocity, &errors, offset + h).values[c];
            let minus = problem.residual(tracked, &point, &velocity, &errors, offset - h).values[c];
            let numeric = (plus - minus) / (2.0 * h);
            assert!(
                (numeric - at.d_offset[c]).abs() < 1e-8,
                "{weighting:?} offset: {} vs {numeric}",
                at.d_offset[c]
            );
        }
    }
}

/// The time bias moves each plot along the polyline, across vertices where it must: the residual through the
/// estimate's track point changes with the bias as its derivative says, on either side of a vertex.
#[test]
fn time_bias_moves_plots_along_the_track() {
    let problem = problem(Weighting::MaximumLikelihood);
    let mut estimate = Estimate::from_plots(&problem);
    for (k, vertex) in estimate.vertices.iter_mut().enumerate() {
        *vertex += Vector3::new(40.0 * k as f64, -25.0 * (k * k) as f64, 3.0);
    }
    let vertex_times = problem.vertex_times().to_vec();
    for tracked in problem.plots() {
        // Biases that keep each plot in its segment and that move it across a vertex (never onto one, a kink).
        for bias in [0.3, -2.2, 7.3] {
            estimate.radar_errors[usize::from(tracked.radar)].time_bias_s = bias;
            let point = estimate.track_point(&problem, tracked);
            let corrected = tracked.time_s - bias;
            let (start, end) = (vertex_times[point.vertex], vertex_times[point.vertex + 1]);
            let inside = corrected >= start && corrected <= end;
            let at_an_end = point.vertex == 0 || point.vertex + 2 == vertex_times.len();
            assert!(inside || at_an_end, "time {corrected} outside segment {start}..{end}");
            let analytic = problem.plot_residual(&estimate, tracked);
            let h = 1e-4;
            let mut at = |b: f64| {
                estimate.radar_errors[usize::from(tracked.radar)].time_bias_s = b;
                problem.plot_residual(&estimate, tracked)
            };
            let (plus, minus) = (at(bias + h), at(bias - h));
            for c in 0..analytic.len {
                let numeric = (plus.values[c] - minus.values[c]) / (2.0 * h);
                let derivative = analytic.d_terms[c][Term::TimeBias.index()];
                assert!(
                    (numeric - derivative).abs() < 1e-4 * derivative.abs().max(1.0),
                    "component {c}: analytic {derivative} numeric {numeric}"
                );
            }
        }
    }
}

#[test]
fn likelihood_jacobian_matches_finite_differences() {
    check_derivatives(Weighting::MaximumLikelihood);
}

#[test]
fn geometric_jacobian_matches_finite_differences() {
    check_derivatives(Weighting::Geometric);
}

/// A geometric-residual problem with one track of six radar-0 plots at 90 km, the i-th at `azimuth(i)` (rad).
fn geometric_problem_of(azimuth: impl Fn(usize) -> f64) -> Small {
    let mut problem = Small::new(
        &radars(),
        ProblemConfig {
            weighting: Weighting::Geometric,
            ..Default::default()
        },
    )
    .unwrap();
    let plots: Vec<Plot> = (0..6)
        .map(|i| Plot {
            radar: 0,
            time_s: i as f64,
            range_m: 90_000.0,
            azimuth_rad: azimuth(i),
            altitude: None,
        })
        .collect();
    problem.add_track(&plots).unwrap();
    problem
}

/// Distance from `local` (radar ENU) to the half circle of radius `range` in the vertical half-plane at
/// `azimuth`, by dense sampling of the elevation and golden-section refinement.
fn brute_force_distance(local: &Vector3<f64>, range: f64, azimuth: f64) -> f64 {
    let at = |elevation: f64| {
        let point = Vector3::new(
            range * elevation.cos() * azimuth.sin(),
            range * elevation.cos() * azimuth.cos(),
            range * elevation.sin(),
        );
        (point - local).norm()
    };
    let half_pi = std::f64::consts::FRAC_PI_2;
    let samples = 20_000;
    let best = (0..=samples)
        .map(|i| -half_pi + std::f64::consts::PI * i as f64 / samples as f64)
        .min_by(|a, b| at(*a).total_cmp(&at(*b)))
        .unwrap();
    let (mut lo, mut hi) = ((best - 2e-4).max(-half_pi), (best + 2e-4).min(half_pi));
    let ratio = (5f64.sqrt() - 1.0) / 2.0;
    for _ in 0..100 {
        let a = hi - ratio * (hi - lo);
        let b = lo + ratio * (hi - lo);
        if at(a) < at(b) {
            hi = b;
        } else {
            lo = a;
        }
    }
    at(0.5 * (lo + hi))
}

#[test]
fn geometric_residual_is_the_distance_to_the_half_circle() {
    let problem = geometric_problem_of(|i| 1.0 + 0.5 * i as f64);
    let radar = problem.radars()[0];
    let bias = 0.003;
    for tracked in problem.plots() {
        let corrected = tracked.azimuth_rad - bias;
        // Points in front, beside, above and behind the radar relative to this plot's azimuth.
        for (range, azimuth_offset, elevation) in [
            (91_000.0, 0.01, 0.05),
            (70_000.0, 0.4, 0.6),
            (95_000.0, 1.4, -0.2),
            (60_000.0, 3.0, 0.3),
            (88_000.0, 2.0, 1.2),
        ] {
            let system = radar.system_from_polar(range, corrected + azimuth_offset, elevation);
            let local = radar.local(&system);
            let rho = residual(&problem, tracked, &system, bias).squared_norm().sqrt();
            let expected = brute_force_distance(&local, tracked.range_m, corrected);
            assert!((rho - expected).abs() < 1e-4, "rho {rho} vs brute force {expected}");
        }
    }
}

#[test]
fn geometric_residual_tells_azimuth_from_its_reciprocal() {
    let problem = geometric_problem_of(|_| 1.0);
    let radar = problem.radars()[0];
    let tracked = &problem.plots()[0];
    let on_circle = radar.system_from_polar(90_000.0, 1.0, 0.1);
    let reciprocal = radar.system_from_polar(90_000.0, 1.0 + std::f64::consts::PI, 0.1);
    assert!(residual(&problem, tracked, &on_circle, 0.0).squared_norm().sqrt() < 1e-6);
    // The plain formula gives 0 here; the half circle puts it ~ r * sqrt(2 - 2 sin 0.1) away.
    let rho = residual(&problem, tracked, &reciprocal, 0.0).squared_norm().sqrt();
    assert!(rho > 80_000.0, "{rho}");
}

/// The residual of a still target at `point` for an azimuth bias alone.
fn residual(
    problem: &Small,
    tracked: &azbias_core::problem::TrackedPlot,
    point: &Vector3<f64>,
    azimuth_bias_rad: f64,
) -> azbias_core::residual::PlotResidual {
    let errors = RadarErrors {
        azimuth_bias_rad,
        ..RadarErrors::default()
    };
    problem.residual(tracked, point, &Vector3::zeros(), &errors, 0.0)
}
