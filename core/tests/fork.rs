//! A solve's two halves on two threads: the same solve, to the bit, as on one; Levenberg–Marquardt's and
//! Hooke–Jeeves's.

use azbias_core::problem::{Problem, ProblemConfig};
use azbias_core::scenario::build_problem;
use azbias_core::sim::{Scenario, TestOptions};
#[cfg(feature = "rayon")]
use azbias_core::solve::fork::RayonWithWaiter;
use azbias_core::solve::hooke_jeeves::{HookeJeeves, HookeJeevesConfig};
use azbias_core::solve::lm::{LevenbergMarquardt, LmConfig};
use azbias_core::solve::{Estimate, Fork, InTurn};
use azbias_core::storage::Fixed;
use rand_core::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

/// Each half on a thread of its own, the second on the calling thread, as a host's cores would run them.
#[derive(Debug)]
struct Threads;

impl Fork for Threads {
    fn join(&self, first: &mut (dyn FnMut() + Send), second: &mut (dyn FnMut() + Send)) {
        std::thread::scope(|scope| {
            scope.spawn(first);
            second();
        });
    }
}

/// Six aircraft of the mixed scenario (Mode C and Mode-3/A-only tracks, turns, outliers) seen by four radars
/// with the whole error model: the halves divide tracks of different radars and plot counts.
type TestStorage = Fixed<16, 4096, 16384>;

fn problem(seed: u64) -> Box<Problem<4, TestStorage>> {
    let options = TestOptions {
        radars: 4,
        ..TestOptions::default()
    };
    let scenario = Scenario::<4, 16, 8>::mixed(&options, 6).expect("the scenario fits");
    let problem = build_problem(
        &scenario,
        &Xoshiro256PlusPlus::seed_from_u64(seed),
        ProblemConfig::default(),
    );
    Box::new(problem.expect("fits"))
}

/// Solves seeds 3 and 4 with `fork` and in turn, cold from the plots and then warm from the solution with every
/// azimuth bias moved by a hundredth of a degree (the warm start's first step tried on its cost alone, a pass
/// of its own); the estimates and reports must be equal to the bit.
fn solves_as_in_turn(fork: &'static dyn Fork) {
    for seed in [3, 4] {
        let problem = problem(seed);
        assert!(problem.tracks().len() >= 2, "both halves hold tracks");
        let start = Box::new(Estimate::from_plots(&*problem));
        let solve = |fork: &'static dyn Fork| {
            let mut solver = Box::new(LevenbergMarquardt::<4, TestStorage>::with_fork(fork));
            let mut cold = start.clone();
            let cold_report = solver.solve(&problem, &mut cold, &LmConfig::default());
            let mut warm = cold.clone();
            for errors in &mut warm.radar_errors {
                errors.azimuth_bias_rad += 0.01f64.to_radians();
            }
            let warm_report = solver.solve(&problem, &mut warm, &LmConfig::warm());
            (cold, cold_report, warm, warm_report)
        };
        let alone = solve(&InTurn);
        let forked = solve(fork);
        assert!(alone.1.termination.was_successful(), "{:?}", alone.1);
        assert!(alone.3.termination.was_successful(), "{:?}", alone.3);
        assert_eq!(alone.1, forked.1, "seed {seed}, cold");
        assert!(alone.0 == forked.0, "seed {seed}: the cold estimates differ");
        assert_eq!(alone.3, forked.3, "seed {seed}, warm");
        assert!(alone.2 == forked.2, "seed {seed}: the warm estimates differ");
    }
}

#[test]
fn a_solve_on_two_threads_is_the_solve_on_one() {
    solves_as_in_turn(&Threads);
}

/// On rayon's pool, the whole solve on a worker ([`Fork::run`]).
#[cfg(feature = "rayon")]
#[test]
fn a_solve_on_rayon_is_the_solve_on_one_thread() {
    solves_as_in_turn(&azbias_core::solve::fork::Rayon);
}

/// Hooke–Jeeves's sweeps divide the tracks' moves in two halves, the second on caches and a point of its own
/// where the fork has them: seeds 3 and 4, searched from the plots with every radar's time bias started at
/// `time_biases_s` (the halves' windows of plots reach as far), must end where the search in turn on one set of
/// caches ends, to the bit.
fn searches_as_in_turn(fork: &'static dyn Fork, time_biases_s: [f64; 4]) {
    for seed in [3, 4] {
        let problem = problem(seed);
        let mut start = Box::new(Estimate::from_plots(&*problem));
        for (errors, time_bias_s) in start.radar_errors.iter_mut().zip(time_biases_s) {
            errors.time_bias_s = time_bias_s;
        }
        let search = |mut solver: Box<HookeJeeves<4, TestStorage>>| {
            let mut estimate = start.clone();
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
            let report = solver.solve(&problem, &mut estimate, &HookeJeevesConfig::default(), &mut rng);
            (estimate, report)
        };
        let alone = search(Box::new(HookeJeeves::new()));
        let forked = search(Box::new(HookeJeeves::with_fork(fork)));
        assert!(alone.1.termination.was_successful(), "{:?}", alone.1);
        assert_eq!(alone.1, forked.1, "seed {seed}");
        assert!(alone.0 == forked.0, "seed {seed}: the estimates differ");
    }
}

/// Time biases of up to 2 s (summing to zero, as the mean-zero gauge keeps them), well under half a segment's
/// time: the sweeps divide inside a track.
#[test]
fn a_search_on_two_threads_is_the_search_on_one() {
    searches_as_in_turn(&Threads, [2.0, -1.5, 0.7, -1.2]);
}

/// Time biases of 12 s, over half a segment's time at first: the sweeps do not divide until the search has
/// brought them down.
#[test]
fn a_search_on_two_threads_from_large_time_biases_is_the_search_on_one() {
    searches_as_in_turn(&Threads, [12.0, -12.0, 0.0, 0.0]);
}

/// On rayon's pool, the whole search on a worker ([`Fork::run`]).
#[cfg(feature = "rayon")]
#[test]
fn a_search_on_rayon_is_the_search_on_one_thread() {
    searches_as_in_turn(&azbias_core::solve::fork::Rayon, [2.0, -1.5, 0.7, -1.2]);
}

/// With a waiter for the solve's length on another worker ([`RayonWithWaiter`]).
#[cfg(feature = "rayon")]
#[test]
fn a_solve_on_rayon_with_a_waiter_is_the_solve_on_one_thread() {
    solves_as_in_turn(&RayonWithWaiter);
}

#[cfg(feature = "rayon")]
#[test]
fn a_search_on_rayon_with_a_waiter_is_the_search_on_one_thread() {
    searches_as_in_turn(&RayonWithWaiter, [2.0, -1.5, 0.7, -1.2]);
}

/// Runs `work` on a thread of its own and fails if it has not returned within two minutes: a solve that waits
/// on its own waiter never returns.
#[cfg(feature = "rayon")]
fn returns_in_time(work: impl FnOnce() + Send + 'static) {
    let (done, finished) = std::sync::mpsc::channel();
    let worker = std::thread::spawn(move || {
        work();
        let _ = done.send(());
    });
    if finished.recv_timeout(std::time::Duration::from_secs(120)).is_err() {
        panic!("the solves did not return within two minutes");
    }
    worker.join().expect("the solves passed");
}

/// A pool of one thread that runs its jobs in the order they came: the solve's first join takes its waiter on
/// the solve's own worker, where the waiter must do nothing; the solves return, and are the solves in turn.
#[cfg(feature = "rayon")]
#[test]
fn a_solve_with_a_waiter_on_one_thread_taking_jobs_in_order_returns() {
    returns_in_time(|| {
        #[allow(deprecated)]
        let pool = rayon_core::ThreadPoolBuilder::new()
            .num_threads(1)
            .breadth_first()
            .build()
            .expect("a pool of one thread");
        pool.install(|| solves_as_in_turn(&RayonWithWaiter));
    });
}

/// A solve that panics ends its waiter too (on a pool of two threads, where the waiter runs beside it): the panic
/// reaches the caller rather than the caller waiting for ever.
#[cfg(feature = "rayon")]
#[test]
fn a_panic_in_a_solve_with_a_waiter_reaches_the_caller() {
    returns_in_time(|| {
        let pool = rayon_core::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .expect("a pool of two threads");
        let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            pool.install(|| RayonWithWaiter.run(&mut || panic!("a solve's own failure")));
        }));
        assert!(outcome.is_err(), "the panic reached the caller");
    });
}
