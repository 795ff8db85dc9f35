//! Running a solve's two independent halves at once, where the caller has the cores.
//!
//! Levenberg–Marquardt's passes over the plots and its elimination of the tracks divide the problem in two halves
//! of about half the plots each, at a vertex: a track's plots touch only its own vertices and offset, and what
//! each half adds to the small radar-term system is kept apart and the two summed in a fixed order. Inside a
//! track the division's vertex is shared (`SharedVertex`): each half eliminates its side of the track towards
//! it, and it is eliminated last. Hooke–Jeeves's sweeps divide the tracks' moves at the same vertex
//! (`hooke_jeeves::SweepHalves`), and its terms' passes over the plots at the same plot
//! (`hooke_jeeves::PlotHalves`). A [`Fork`] decides whether the
//! halves run one after the other or on two threads; the arithmetic is the same either way, so a solve gives
//! the same bits on a one-core radar-site processor as on a host's two cores.

use core::fmt::Debug;
use core::ops::Range;
#[cfg(feature = "rayon")]
use core::sync::atomic::{AtomicBool, Ordering};

use super::Estimate;
use crate::problem::{Problem, Track};
use crate::storage::Storage;

/// Runs two pieces of work that touch disjoint data; both have returned when [`Fork::join`] does.
pub trait Fork: Debug + Sync {
    fn join(&self, first: &mut (dyn FnMut() + Send), second: &mut (dyn FnMut() + Send));

    /// Runs `solve`, a whole solve whose work it will join, where joining costs least.
    fn run(&self, solve: &mut (dyn FnMut() + Send)) {
        solve();
    }
}

/// One after the other on the calling thread: a single core, or a caller keeping its other cores.
#[derive(Clone, Copy, Debug, Default)]
pub struct InTurn;

impl Fork for InTurn {
    fn join(&self, first: &mut (dyn FnMut() + Send), second: &mut (dyn FnMut() + Send)) {
        first();
        second();
    }
}

/// On rayon's thread pool: the two halves at once when a second core is free.
#[cfg(feature = "rayon")]
#[derive(Clone, Copy, Debug, Default)]
pub struct Rayon;

#[cfg(feature = "rayon")]
impl Fork for Rayon {
    fn join(&self, first: &mut (dyn FnMut() + Send), second: &mut (dyn FnMut() + Send)) {
        rayon_core::join(first, second);
    }

    /// On a worker thread of the pool: a join from outside the pool hands both halves to the workers and waits,
    /// a few microseconds each time; from a worker, the first half stays where it is.
    fn run(&self, solve: &mut (dyn FnMut() + Send)) {
        rayon_core::scope(|_| solve());
    }
}

/// As [`Rayon`], with another worker kept waiting for the solve's second halves for its length: for a caller
/// that runs one solve at a time on the pool, as the daemon's solving thread does.
///
/// An idle rayon worker looks for work between naps in `sched_yield` and then sleeps: on this project's
/// two-core machine a join took 5 to 12 microseconds more than its longer half. The waiter spins instead (on
/// rayon's own `yield_now`, which runs whatever job it finds, and the CPU's spin hint), and a join takes about 2
/// more. It keeps its core fully busy for the solve's length. Since it runs whatever it finds, a solve handed
/// to the same pool meanwhile by another thread may run on top of it, and this solve then returns only once
/// that one is done: hence one solve at a time.
#[cfg(feature = "rayon")]
#[derive(Clone, Copy, Debug, Default)]
pub struct RayonWithWaiter;

#[cfg(feature = "rayon")]
impl Fork for RayonWithWaiter {
    fn join(&self, first: &mut (dyn FnMut() + Send), second: &mut (dyn FnMut() + Send)) {
        rayon_core::join(first, second);
    }

    /// On a worker thread of the pool, as [`Rayon::run`], beside the waiter. The waiter does nothing where it
    /// runs on the solve's own worker (a pool of one thread that runs jobs in the order they came, where the
    /// solve's first join would take it), and the solve ends it however the solve ends.
    fn run(&self, solve: &mut (dyn FnMut() + Send)) {
        let solved = AtomicBool::new(false);
        rayon_core::scope(|scope| {
            let solving_worker = rayon_core::current_thread_index();
            let solved = &solved;
            scope.spawn(move |_| {
                if rayon_core::current_thread_index() == solving_worker {
                    return;
                }
                while !solved.load(Ordering::Relaxed) {
                    if rayon_core::yield_now() != Some(rayon_core::Yield::Executed) {
                        core::hint::spin_loop();
                    }
                }
            });
            // Set however the solve ends: a panic waits in the scope for the waiter to return, then goes on.
            let _ends_the_wait = SetOnDrop(solved);
            solve();
        });
    }
}

/// Sets its flag when dropped: on return and on unwinding alike.
#[cfg(feature = "rayon")]
struct SetOnDrop<'a>(&'a AtomicBool);

#[cfg(feature = "rayon")]
impl Drop for SetOnDrop<'_> {
    fn drop(&mut self) {
        self.0.store(true, Ordering::Relaxed);
    }
}

/// One half of a problem's unknowns and plots.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Span {
    /// The tracks with vertices in this half (a shared track is in both).
    pub tracks: Range<usize>,
    /// The vertices whose blocks this half alone writes; a shared vertex is the first half's.
    pub vertices: Range<usize>,
    /// The segments (by their first vertex) whose plots this half takes: a plot belongs to the half of the
    /// segment its time stamp falls in, once its radar's time bias is taken off.
    pub segments: Range<usize>,
    /// The plots whose segment before any time bias ([`crate::problem::TrackedPlot::vertex`]) is among
    /// `segments`.
    pub plots: Range<usize>,
}

impl Span {
    /// All of `problem`: what one half holds when the other is empty.
    pub fn whole<const R: usize, S: Storage>(problem: &Problem<R, S>) -> Self {
        Span {
            tracks: 0..problem.tracks().len(),
            vertices: 0..problem.vertex_count(),
            segments: 0..problem.vertex_count(),
            plots: 0..problem.plots().len(),
        }
    }

    /// The vertices of `track` that this half owns.
    pub fn own_vertices(&self, track: &Track) -> Range<usize> {
        let all = track.vertices();
        all.start.max(self.vertices.start)..all.end.min(self.vertices.end)
    }
}

/// Where two halves meet inside a track: its vertex `vertex`, which both halves' plots touch. The first half
/// eliminates the track's vertices before it, the second those after it, each towards it, and the vertex itself
/// is eliminated last, from both sides.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct SharedVertex {
    pub track: usize,
    pub vertex: usize,
}

/// A problem divided in two halves at a vertex: between two tracks, or inside one ([`SharedVertex`]).
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Halves {
    pub spans: [Span; 2],
    pub shared: Option<SharedVertex>,
}

impl Halves {
    /// `fork`, or [`InTurn`] where one half is empty: a second thread would be woken for nothing.
    pub fn fork<'a>(&self, fork: &'a dyn Fork) -> &'a dyn Fork {
        if self.spans.iter().any(|span| span.tracks.is_empty()) {
            &InTurn
        } else {
            fork
        }
    }

    /// The plots each half scans at `estimate`: its own, and near a shared vertex also those of the other half
    /// that a time bias could move onto its side (each half then takes only the plots of its segments).
    pub fn windows<const R: usize, S: Storage>(
        &self,
        problem: &Problem<R, S>,
        estimate: &Estimate<R, S>,
    ) -> [Range<usize>; 2] {
        let [first, second] = &self.spans;
        let Some(shared) = self.shared else {
            return [first.plots.clone(), second.plots.clone()];
        };
        // A second beyond the largest time bias: which half a plot is in is decided by its segment, so the
        // margin only has to make the window large enough, with room for rounding.
        let reach = estimate.largest_time_bias_s() + 1.0;
        let track = &problem.tracks()[shared.track];
        let plots = &problem.plots()[track.plots()];
        let time = problem.vertex_times()[shared.vertex];
        let first_end = track.first_plot + plots.partition_point(|p| p.time_s <= time + reach);
        let second_start = track.first_plot + plots.partition_point(|p| p.time_s < time - reach);
        [
            first.plots.start..first_end.max(first.plots.end),
            second_start.min(second.plots.start)..second.plots.end,
        ]
    }
}

/// A problem divided at vertex `vertex` (from 0 to the vertex count): between tracks where it is a track's
/// first vertex or the end, inside the track otherwise.
pub(crate) fn halves_at<const R: usize, S: Storage>(problem: &Problem<R, S>, vertex: usize) -> Halves {
    let tracks = problem.tracks();
    let vertices = problem.vertex_count();
    let plots = problem.plots().len();
    let plot = problem.plots().partition_point(|p| usize::from(p.vertex) < vertex);
    // The track holding `vertex`; where it is that track's first, the division is between tracks.
    let track = tracks.partition_point(|t| t.first_vertex + t.vertex_count <= vertex);
    let shared = tracks
        .get(track)
        .filter(|t| vertex > t.first_vertex && vertex + 1 < t.first_vertex + t.vertex_count)
        .map(|_| SharedVertex { track, vertex });
    let (first_tracks, second_tracks, first_vertices) = match shared {
        Some(_) => (0..track + 1, track..tracks.len(), 0..vertex + 1),
        // At a track's last vertex, the whole track is the first half's.
        None if tracks.get(track).is_some_and(|t| vertex > t.first_vertex) => {
            let end = tracks[track].first_vertex + tracks[track].vertex_count;
            return halves_at(problem, end);
        }
        None => (0..track, track..tracks.len(), 0..vertex),
    };
    Halves {
        spans: [
            Span {
                tracks: first_tracks,
                vertices: first_vertices.clone(),
                segments: 0..vertex,
                plots: 0..plot,
            },
            Span {
                tracks: second_tracks,
                vertices: first_vertices.end..vertices,
                segments: vertex..vertices,
                plots: plot..plots,
            },
        ],
        shared,
    }
}

/// A problem divided in two halves of about half its plots each, at whichever end of the middle plot's segment
/// divides them more evenly (one half empty for a single segment).
pub(crate) fn halves<const R: usize, S: Storage>(problem: &Problem<R, S>) -> Halves {
    let plots = problem.plots();
    let Some(middle) = plots.get(plots.len() / 2) else {
        return halves_at(problem, problem.vertex_count());
    };
    let segment = usize::from(middle.vertex);
    let before = |vertex: usize| plots.partition_point(|p| usize::from(p.vertex) < vertex);
    let imbalance = |vertex: usize| before(vertex).abs_diff(plots.len() - before(vertex));
    let vertex = if imbalance(segment) <= imbalance(segment + 1) {
        segment
    } else {
        segment + 1
    };
    halves_at(problem, vertex)
}

#[cfg(all(test, feature = "sim"))]
mod tests {
    use super::*;
    use crate::problem::ProblemConfig;
    use crate::scenario::build_problem;
    use crate::sim::{Scenario, TestOptions};
    use crate::storage::Fixed;
    use rand_core::SeedableRng;
    use rand_xoshiro::Xoshiro256PlusPlus;

    /// Wherever the division falls and whatever the time biases (up to a hundred seconds, past several
    /// vertices), each plot is taken by one half exactly: in that half's window and of its segments.
    #[test]
    fn every_plot_is_one_halfs_whatever_the_time_biases() {
        let scenario = Scenario::<4, 16, 8>::mixed(&TestOptions::default(), 3).expect("fits");
        let seed = Xoshiro256PlusPlus::seed_from_u64(3);
        let problem: Problem<4, Fixed<16, 2048, 8192>> =
            build_problem(&scenario, &seed, ProblemConfig::default()).expect("fits");
        let mut estimate = Estimate::from_plots(&problem);
        for biases in [
            [0.0; 4],
            [0.3, -0.2, 0.1, -0.05],
            [3.0, -2.5, 0.7, -1.2],
            [-100.0, 30.0, 0.0, 10.0],
        ] {
            for (errors, bias) in estimate.radar_errors.iter_mut().zip(biases) {
                errors.time_bias_s = bias;
            }
            for vertex in 0..=problem.vertex_count() {
                let halves = halves_at(&problem, vertex);
                let windows = halves.windows(&problem, &estimate);
                for (index, tracked) in problem.plots().iter().enumerate() {
                    let (segment, _) = problem.locate(tracked, biases[usize::from(tracked.radar)]);
                    let takers = (0..2)
                        .filter(|&half| {
                            windows[half].contains(&index) && halves.spans[half].segments.contains(&segment)
                        })
                        .count();
                    assert_eq!(takers, 1, "plot {index} at division {vertex}, biases {biases:?}");
                }
            }
        }
    }

    #[test]
    fn the_halves_cover_the_problem_and_divide_the_plots_most_evenly() {
        for aircraft in 1..=7 {
            let scenario = Scenario::<4, 16, 8>::mixed(&TestOptions::default(), aircraft).expect("fits");
            let seed = Xoshiro256PlusPlus::seed_from_u64(aircraft as u64);
            let problem: Problem<4, Fixed<16, 2048, 8192>> =
                build_problem(&scenario, &seed, ProblemConfig::default()).expect("fits");
            let (plots, vertices, tracks) = (problem.plots(), problem.vertex_count(), problem.tracks());
            let halves = halves(&problem);
            let [first, second] = &halves.spans;
            let division = first.segments.end;
            assert_eq!((first.segments.start, second.segments.clone()), (0, division..vertices));
            assert_eq!((first.plots.start, first.plots.end), (0, second.plots.start));
            assert_eq!(second.plots.end, plots.len());
            assert!(plots[first.plots.clone()]
                .iter()
                .all(|p| usize::from(p.vertex) < division));
            assert!(plots[second.plots.clone()]
                .iter()
                .all(|p| usize::from(p.vertex) >= division));
            // The vertices are owned once each, the shared one by the first half.
            assert_eq!((first.vertices.start, first.vertices.end), (0, second.vertices.start));
            assert_eq!(second.vertices.end, vertices);
            match halves.shared {
                Some(shared) => {
                    let track = &tracks[shared.track];
                    assert_eq!(shared.vertex, division);
                    assert!(track.first_vertex < division && division + 1 < track.first_vertex + track.vertex_count);
                    assert_eq!(first.vertices.end, division + 1);
                    assert_eq!(
                        (first.tracks.end, second.tracks.start),
                        (shared.track + 1, shared.track)
                    );
                }
                None => {
                    assert_eq!(first.vertices.end, division);
                    assert_eq!(first.tracks.end, second.tracks.start);
                    assert!(tracks.iter().any(|t| t.first_vertex == division) || division == vertices);
                }
            }
            // No division at another vertex is more even.
            let imbalance = |vertex: usize| {
                let before = plots.iter().filter(|p| usize::from(p.vertex) < vertex).count();
                before.abs_diff(plots.len() - before)
            };
            let best = (0..=vertices).map(imbalance).min();
            assert_eq!(Some(imbalance(division)), best, "{aircraft} aircraft");
        }
    }
}
