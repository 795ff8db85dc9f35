//! Starting a solve where an earlier one left off (the daemon's window sliding on): the start from the plots,
//! vertices kept from an earlier solve, and LM from a solution.

use azbias_core::problem::{Problem, ProblemConfig};
use azbias_core::radar::Term;
use azbias_core::scenario::build_problem;
use azbias_core::sim::{Scenario, TestOptions};
use azbias_core::solve::lm::{LevenbergMarquardt, LmConfig};
use azbias_core::solve::{Estimate, SolveReport};
use azbias_core::storage::Fixed;
use rand_core::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

type TestProblem = Problem<4, Fixed<16, 4096, 16384>>;
type Solver = LevenbergMarquardt<4, Fixed<16, 4096, 16384>>;

fn problem(seed: u64) -> Box<TestProblem> {
    let scenario = Scenario::<4, 16, 8>::mixed(
        &TestOptions {
            radars: 4,
            ..TestOptions::default()
        },
        4,
    )
    .unwrap();
    Box::new(
        build_problem(
            &scenario,
            &Xoshiro256PlusPlus::seed_from_u64(seed),
            ProblemConfig::default(),
        )
        .unwrap(),
    )
}

/// The start from the plots is the least-squares polyline through them: every vertex, the tracks' end vertices
/// included, lies within the plots' cross-range noise of the solved track (a vertex at the weighted mean of its
/// segments' plots, as before, sits a third of a segment inside the track's end: over a kilometre at 230 m/s).
#[test]
fn start_from_the_plots_fits_the_track_ends_too() {
    let problem = problem(51);
    let start = Estimate::from_plots(&*problem);
    let mut solved = start.clone();
    let mut solver = Box::new(Solver::new());
    let report = solver.solve(&problem, &mut solved, &LmConfig::default());
    assert!(report.termination.was_successful(), "{report:?}");
    // The loosest cross-range 1-sigma of any plot: range times the azimuth sigma, plus the largest azimuth
    // error the start leaves uncorrected (the standard errors' 0.1 degree bias and eccentricity together).
    let azimuth_sigma = problem
        .radars()
        .iter()
        .map(|r| r.radar.azimuth_sigma_rad)
        .fold(0.0, f64::max);
    let farthest = problem.plots().iter().map(|p| p.range_m).fold(0.0, f64::max);
    let bound_m = farthest * (3.0 * azimuth_sigma + 0.15f64.to_radians());
    let mut worst_end: f64 = 0.0;
    let mut worst_interior: f64 = 0.0;
    for track in problem.tracks() {
        for k in track.vertices() {
            let distance = (start.vertices[k] - solved.vertices[k]).norm();
            let end = k == track.first_vertex || k == track.first_vertex + track.vertex_count - 1;
            let worst = if end { &mut worst_end } else { &mut worst_interior };
            *worst = worst.max(distance);
        }
    }
    eprintln!("start to solution: ends {worst_end:.0} m, interior {worst_interior:.0} m, bound {bound_m:.0} m");
    assert!(worst_end < bound_m && worst_interior < bound_m, "bound {bound_m} m");
}

/// A track added with an earlier solve's vertex times keeps every interior one its plots still allow, and still
/// gives each segment its plots: the first segment (pinned on one side only) the full three.
#[test]
fn continuing_track_keeps_the_earlier_vertices() {
    let whole = problem(52);
    let track = &whole.tracks()[0];
    let plots: Vec<_> = whole.plots()[track.plots()]
        .iter()
        .map(|tracked| tracked.plot())
        .collect();
    let (first, last) = (plots[0].time_s, plots[plots.len() - 1].time_s);
    let cut = first + 0.3 * (last - first);
    let earlier: Vec<_> = plots
        .iter()
        .filter(|plot| plot.time_s <= last - 60.0)
        .copied()
        .collect();
    let later: Vec<_> = plots.iter().filter(|plot| plot.time_s >= cut).copied().collect();

    let radars: Vec<_> = whole.radars().iter().map(|geometry| geometry.radar).collect();
    let mut problem = Box::new(TestProblem::new(&radars, ProblemConfig::default()).unwrap());
    let before = problem.add_track(&earlier).unwrap();
    let before_times = problem.vertex_times()[problem.tracks()[before].vertices()].to_vec();
    let after = problem.add_continuing_track(&later, &before_times).unwrap();
    let after_track = problem.tracks()[after];
    let after_times = &problem.vertex_times()[after_track.vertices()];

    let later_first = later[0].time_s;
    let earlier_end = before_times[before_times.len() - 1];
    let kept = before_times[1..before_times.len() - 1]
        .iter()
        .filter(|t| **t > later_first)
        .filter(|t| after_times.contains(t))
        .count();
    let keepable = before_times[1..before_times.len() - 1]
        .iter()
        .filter(|t| **t > later_first)
        .count();
    eprintln!("kept {kept} of {keepable} earlier vertices in the later span");
    assert!(kept + 1 >= keepable && kept > 3, "kept {kept} of {keepable}");
    assert!(
        after_times.iter().any(|t| *t > earlier_end),
        "placement resumes after the earlier track"
    );
    let plots_in = |k: usize| {
        problem.plots()[after_track.plots()]
            .iter()
            .filter(|tracked| tracked.time_s >= after_times[k] && tracked.time_s < after_times[k + 1])
            .count()
    };
    assert!(plots_in(0) >= 3, "first segment: {} plots", plots_in(0));
    for k in 1..after_times.len() - 1 {
        assert!(plots_in(k) >= 2, "segment {k}: {} plots", plots_in(k));
    }
}

/// A cold LM solve of seed `seed`'s problem from the plots, then a solve under `warm` from its solution.
fn cold_then_warm(seed: u64, warm: &LmConfig) -> (SolveReport<4>, SolveReport<4>) {
    let problem = problem(seed);
    let mut solver = Box::new(Solver::new());
    let mut estimate = Estimate::from_plots(&*problem);
    let cold = solver.solve(&problem, &mut estimate, &LmConfig::default());
    let warm = solver.solve(&problem, &mut estimate, warm);
    (cold, warm)
}

/// From its own solution, a warm-started LM solve (no Huber phase) stops at once, where it was.
#[test]
fn warm_start_at_the_solution_stops_at_once() {
    let warm_config = LmConfig {
        warm_start: true,
        ..LmConfig::default()
    };
    let (cold, warm) = cold_then_warm(53, &warm_config);
    assert!(warm.termination.was_successful(), "{warm:?}");
    eprintln!("iterations: {} cold, {} warm", cold.iterations, warm.iterations);
    assert!(warm.iterations <= 1, "{} iterations", warm.iterations);
    for (a, b) in cold.radars.iter().zip(&warm.radars) {
        for term in Term::ALL {
            if let (Some(x), Some(y), Some(sigma)) = (a.term(term), b.term(term), a.sigma(term)) {
                assert!(((x - y) / sigma).abs() < 0.02, "{term:?}: {x} vs {y} (sigma {sigma})");
            }
        }
    }
}

/// The reported sigmas are the covariance's at the solution whatever damping the solve came down with: a cold
/// solve (damping from 1e-4, falling by a third a step) and a warm one restarted at its solution (damping 1e-8)
/// report the same sigmas to 1e-4 of each. A solve's reduced term matrix serves the covariance only when it was
/// solved undamped; the same matrix damped by 3.7e-6 gave sigmas 0.7 % small on the paper problem.
#[test]
fn sigmas_do_not_depend_on_the_damping_a_solve_ended_with() {
    let (cold, warm) = cold_then_warm(33, &LmConfig::warm());
    assert!(cold.termination.was_successful() && warm.termination.was_successful());
    let mut compared = 0;
    for (i, (a, b)) in cold.radars.iter().zip(&warm.radars).enumerate() {
        for term in Term::ALL {
            if let (Some(x), Some(y)) = (a.sigma(term), b.sigma(term)) {
                assert!(
                    (x / y - 1.0).abs() < 1e-4,
                    "radar {i} {term:?}: sigma {x} cold, {y} warm"
                );
                compared += 1;
            }
        }
    }
    assert!(compared >= 20, "{compared} sigmas compared");
}

/// A warm start a step from the minimum (every term moved by half its sigma) takes the
/// Gauss–Newton step on its cost alone, which matches the model there, and so ends in one iteration, at the
/// minimum a fully converged solve finds.
#[test]
fn warm_start_near_the_solution_takes_its_first_step_on_the_cost_alone() {
    let problem = problem(54);
    let mut solver = Box::new(Solver::new());
    let tight = LmConfig::strict();
    let mut estimate = Estimate::from_plots(&*problem);
    let exact = solver.solve(&problem, &mut estimate, &tight);
    assert!(exact.termination.was_successful(), "{exact:?}");
    for (r, (errors, radar)) in estimate.radar_errors.iter_mut().zip(&exact.radars).enumerate() {
        for (i, term) in Term::ALL.into_iter().enumerate() {
            if let Some(sigma) = radar.sigma(term) {
                let sign = if (r + i) % 2 == 0 { 1.0 } else { -1.0 };
                *errors.get_mut(term) += 0.5 * sign * sigma;
            }
        }
    }
    let warm = solver.solve(&problem, &mut estimate, &LmConfig::warm());
    assert!(warm.termination.was_successful(), "{warm:?}");
    assert_eq!(warm.iterations, 1, "the first step was assembled at its end");
    for (a, b) in exact.radars.iter().zip(&warm.radars) {
        for term in Term::ALL {
            if let (Some(x), Some(y), Some(sigma)) = (a.term(term), b.term(term), a.sigma(term)) {
                assert!(((x - y) / sigma).abs() < 0.05, "{term:?}: {x} vs {y} (sigma {sigma})");
            }
        }
    }
}

/// Vertices known from an earlier solve hold the fit of the others: holding some of the least-squares
/// polyline's vertices at its own values leaves the rest where the free fit put them (a least-squares
/// minimum is also the minimum over any subset with the rest held at it), and known vertices come out as given.
#[test]
fn known_vertices_hold_the_fit_of_the_others() {
    let problem = problem(52);
    let free = Estimate::from_plots(&*problem);
    let errors = free.radar_errors;
    let offsets = free.altitude_offsets_m;
    // Every other track keeps all its vertices but its last two, as a continuing track whose new minute has two
    // new vertices; the others are new.
    let mut known: Vec<Option<nalgebra::Vector3<f64>>> = vec![None; problem.vertex_count()];
    let mut held = 0;
    for (t, track) in problem.tracks().iter().enumerate().filter(|(t, _)| t % 2 == 0) {
        let kept = track.first_vertex..track.first_vertex + track.vertex_count - 2;
        for (slot, vertex) in known[kept.clone()].iter_mut().zip(&free.vertices[kept]) {
            *slot = Some(*vertex);
            held += 1;
        }
        assert!(track.vertex_count > 3, "track {t} too short for the test");
    }
    assert!(held > 20);
    let start = Estimate::from_corrected_plots(&*problem, &errors, &offsets, &known);
    let mut worst: f64 = 0.0;
    for k in 0..problem.vertex_count() {
        worst = worst.max((start.vertices[k] - free.vertices[k]).norm());
    }
    eprintln!("{held} vertices held; the others within {worst:.2e} m of the free fit");
    assert!(worst < 1e-6, "{worst} m");
    // Held elsewhere than at the free fit, a known vertex stays where it is put, and its neighbours follow it.
    let track = problem.tracks()[0];
    let moved = track.first_vertex + 1;
    let shift = nalgebra::Vector3::new(500.0, 0.0, 0.0);
    let mut known = vec![None; problem.vertex_count()];
    known[moved] = Some(free.vertices[moved] + shift);
    let start = Estimate::from_corrected_plots(&*problem, &errors, &offsets, &known);
    assert_eq!(start.vertices[moved], free.vertices[moved] + shift);
    let neighbour = (start.vertices[moved + 1] - free.vertices[moved + 1]).x;
    assert!(
        neighbour < -1.0,
        "the next vertex leans back against the shift: {neighbour} m"
    );
}
