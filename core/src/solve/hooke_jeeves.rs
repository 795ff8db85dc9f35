//! Hooke–Jeeves pattern search with Monte-Carlo perturbations, the source's method, made O(plots) per sweep.
//!
//! An exploratory sweep tries `+step` then `-step` on every unknown in turn and keeps what lowers the cost. A vertex
//! coordinate only changes the residuals of the plots in its two adjacent segments (a contiguous run, see
//! [`crate::problem`]) and its own height prior, and a bias only its radar's plots, so each trial re-evaluates just
//! those plots against a cache of per-plot costs: a sweep over all unknowns costs O(plots), not O(plots x unknowns).
//! The heights of the vertices and segment middles are cached too: a vertex's trial computes the three its move changes
//! (its own and its segments' middles), a term's none. After a successful sweep the pattern move jumps along the
//! direction of progress; when a sweep finds nothing, or near the minimum gains little next to what its step size
//! has, the steps shrink. Two kinds of move, each tried as one more unknown, go along valleys that single unknowns
//! could only crawl along: a Mode C track's lift (its vertices and its altitude offset together, `Unknown::Lift`)
//! and a radar's eccentricity coefficient or gain moved about its mean over the radar's plots
//! (`CostCaches::bias_shares`); on the paper-size problem with the whole error
//! model they halve the exploratory sweeps (docs/algorithm.md). A move tried both ways and failed is not tried
//! again until something its cost depends on moves, a random perturbation pays or the steps change
//! (`FailedMoves`): late in a step size a sweep and its pattern jumps move a few vertices, and the rest would
//! only repeat their failures. Before each reduction a few random perturbations drawn from the caller's RNG
//! (scaled to the current steps) are tried, which is what gets the search along the narrow valleys where
//! single-coordinate moves all fail. Seed in, same answer out. The search stops once two step sizes in a row have
//! each left less than [`HookeJeevesConfig::converged_cost_decrease`] for the smaller steps to gain, as their own
//! gain foretells, a cost a small fraction of one sigma squared from the minimum's (one step size, where the
//! gains before it fell as near a quadratic minimum), or at the step reduction limit (docs/algorithm.md). A
//! sweep's tracks' moves run in two halves that touch disjoint plots (`SweepHalves`), and a term's trial passes
//! over two halves of the plots (`PlotHalves`): at once on two cores (`HookeJeeves::with_fork`, with the `alloc`
//! feature), in turn on one, to the same bits. Such a workspace also keeps what each radar sees of each plot for
//! its terms' trials (`SeenPlots`).

use crate::storage::{Buffer, Storage};
use core::ops::Range;
use nalgebra::Vector3;
use rand_core::RngCore;

use super::fork::{halves, Fork, Halves, InTurn};
use super::normal::{stored_terms, NormalEquations};
use super::report::{
    consider_held_terms, finish, free_terms, hold_one_unobservable, term_covariance, time_gauge, SolveReport, Solver,
    Termination,
};
use super::{bias_shares, drop_held_from_gauge, hold_at_zero, wrap_azimuth_biases, Estimate, PlotHeights, TrackPoint};
use crate::problem::{ChordHeights, Problem};
use crate::radar::{RadarErrors, Term, TermSet, TERMS};
use crate::residual::PointSeen;

/// Settings of a Hooke–Jeeves solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HookeJeevesConfig {
    /// First step of vertex coordinates (m): a few of a paper-size vertex's sigmas (15-40 m), as far as the
    /// plots-only start is typically off.
    pub position_step_m: f64,
    /// First step of the azimuth bias and of each eccentricity coefficient (rad).
    pub bias_step_rad: f64,
    /// First step of range biases (m).
    pub range_bias_step_m: f64,
    /// First step of range gains: a few of a paper-size problem's sigmas (1.0e-4 to 1.5e-4) and the size of real
    /// radars' largest gains, as the other first steps are a few to twenty of their sigmas. At 1e-4 the gain
    /// crawled: it was kept three times an exploratory sweep, more than any other term, and the search took 26 %
    /// more of them (docs/algorithm.md).
    pub range_gain_step: f64,
    /// First step of time-stamp biases (s).
    pub time_bias_step_s: f64,
    /// First step of altitude offsets, and of the lifts that move a track with its offset (m): Mode C is tens to
    /// hundreds of metres from the height above the ellipsoid. With the lifts, 100 m for this and for the vertices
    /// took 11 % fewer exploratory sweeps than 50 m and 200 m on the azimuth-only paper problem and 23 % fewer on
    /// the whole model, fewer on each of five noise seeds (docs/algorithm.md).
    pub offset_step_m: f64,
    /// What the steps are multiplied by when a sweep and the random trials found nothing. A fifth rather than
    /// the usual half: 19 % fewer exploratory sweeps over six noise seeds of the whole-model paper problem and
    /// 22 % fewer of the azimuth-only one, and a minimum closer to LM's (docs/algorithm.md).
    pub step_reduction: f64,
    /// Stop once the steps have shrunk by this factor.
    pub step_reduction_limit: f64,
    /// Stop, before that, once two step sizes in a row have each left less than this for the smaller steps to
    /// gain. The cost is a sum of squared residuals in sigmas: near the minimum, a point whose cost exceeds the
    /// minimum's by `e` has every unknown within `sqrt(e)` of its standard deviation from the minimum's. What is
    /// left after a step size is foretold by what it gained: near the minimum the cost is quadratic, so each step
    /// size gains `step_reduction²` of what the one before gained, and all the smaller ones together
    /// `step_reduction² / (1 - step_reduction²)` of it (seen on the paper-size problem: 0.03 to 0.09 a step
    /// size, for 0.04). Two in a row, since a step too large for the distance left can gain a sliver by hopping
    /// across the minimum; the next, smaller, then gains the rest. One is enough where the last three step sizes'
    /// gains fell as a quadratic cost's do, which a hop's sliver does not (docs/algorithm.md).
    pub converged_cost_decrease: f64,
    /// Once the step sizes' gains have fallen as near a quadratic minimum (as for
    /// [`Self::converged_cost_decrease`]), a sweep that gains less than this fraction of what its step size has
    /// gained ends the step size, as one that finds nothing does. There a step size's first sweep, pattern jumps
    /// included, gains most of what it will (seen on the paper-size problem: each later sweep under a tenth of
    /// it), and the smaller steps gain the rest at no more sweeps: 29 % fewer explorations over 40 noise seeds of
    /// the whole-model paper problem. Before that, far from the minimum, a step size cut short can leave a track
    /// among its outliers (seen when every step size could be cut short: the azimuth-only paper problem's seed
    /// 100 ended 61 above LM's cost), so it is searched until a sweep finds nothing (docs/algorithm.md).
    pub continuing_sweep_gain: f64,
    pub max_sweeps: usize,
    /// Random perturbations tried before each step reduction.
    pub random_trials: usize,
}

impl Default for HookeJeevesConfig {
    fn default() -> Self {
        HookeJeevesConfig {
            position_step_m: 100.0,
            bias_step_rad: 0.1f64.to_radians(),
            range_bias_step_m: 50.0,
            range_gain_step: 5e-4,
            time_bias_step_s: 0.1,
            offset_step_m: 100.0,
            step_reduction: 0.2,
            step_reduction_limit: 1e-6,
            converged_cost_decrease: 1e-3,
            continuing_sweep_gain: 0.1,
            max_sweeps: 20_000,
            random_trials: 8,
        }
    }
}

/// Which unknown a move changes.
#[derive(Clone, Copy, Debug)]
enum Unknown {
    Vertex {
        track: usize,
        vertex: usize,
        axis: usize,
    },
    Term {
        radar: usize,
        term: Term,
    },
    Offset {
        track: usize,
    },
    /// Every vertex of a Mode C track raised along the system frame's up, and its altitude offset with them: the
    /// track's Mode C residuals stay nearly as they were (the frame's up leans from the local vertical away from
    /// its origin; the trial's cost is exact anyway). Alone, the offset and the vertices' heights each pull against
    /// all of the track's altitudes, so single moves could only crawl along the valley where they change together.
    Lift {
        track: usize,
    },
}

impl Unknown {
    /// A move of a radar's term other than its time bias, or of a track's altitude offset, changes how plots are
    /// measured or what their Mode C says, not where the tracks are at their times.
    fn leaves_track_points(self) -> bool {
        match self {
            Unknown::Term { term, .. } => term != Term::TimeBias,
            Unknown::Offset { .. } => true,
            Unknown::Vertex { .. } | Unknown::Lift { .. } => false,
        }
    }
}

/// Workspace: the cost caches, the base point of the pattern moves and the normal equations used for the final
/// uncertainty, in the buffers of `S`.
#[derive(Clone, Debug)]
pub struct HookeJeeves<const R: usize, S: Storage, const M: usize = TERMS> {
    caches: CostCaches<R, S>,
    /// The point a sweep started from; while the pattern moves are tried, the pattern point itself (the base is
    /// needed again only once a jump has paid, and then it is the point the jump was made from).
    base: Estimate<R, S>,
    normal: NormalEquations<R, S, M>,
    /// How a sweep's two halves of the tracks' moves ([`SweepHalves`]), a trial's and a refresh's two halves of
    /// the plots ([`PlotHalves`]) and the covariance's passes run.
    fork: &'static dyn Fork,
    /// The second half's own caches and point, where the halves run as the fork has them; without one, they run
    /// in turn on the first's, to the same bits.
    #[cfg(feature = "alloc")]
    second: Option<alloc::boxed::Box<SecondHalf<R, S>>>,
}

/// What a sweep's second half explores on, while the first explores on the workspace's own caches and point.
#[cfg(feature = "alloc")]
#[derive(Clone, Debug)]
struct SecondHalf<const R: usize, S: Storage> {
    caches: CostCaches<R, S>,
    estimate: Estimate<R, S>,
}

/// Per-plot and per-vertex costs at the point being explored, and the trial's.
#[derive(Clone, Debug)]
struct CostCaches<const R: usize, S: Storage> {
    plot_costs: S::Plots<f64>,
    trial_costs: S::Plots<f64>,
    prior_costs: S::Vertices<f64>,
    trial_prior: f64,
    heights: ChordCache<S>,
    /// A vertex trial's heights, those it changes.
    trial_heights: MovedHeights,
    /// With the mean-zero time gauge, the radar whose time bias is minus the sum of the others' (so every move
    /// keeps the gauge); its own time bias is not searched.
    gauge_dependent: Option<usize>,
    /// Per radar, what a move of its eccentricity coefficients or range gain takes from its azimuth or range bias
    /// per unit ([`super::bias_shares`]). The move then changes the radar's plots by the term's deviation from its
    /// mean, which the bias cannot absorb, rather than mostly by what the bias would.
    bias_shares: [[f64; 3]; R],
    /// The moves known to fail at the point being explored, and at the point a pattern jump was made from while
    /// the jump's point is explored.
    failed: FailedMoves<R, S>,
    failed_before_jump: FailedMoves<R, S>,
    plot_halves: PlotHalves,
    /// In the workspaces of [`HookeJeeves::with_fork`], what each radar sees of each plot's track point.
    #[cfg(feature = "alloc")]
    seen: Option<SeenPlots<R>>,
}

/// What each radar sees of each plot's track point ([`PointSeen`]), for the trials of its terms that leave the track
/// points, so that each evaluates only the residuals: most of such a trial's work, sixteen times a sweep on the
/// paper-size problem. Filled for a radar's plots at its first such trial of a sweep: after every move of the
/// sweep that moves its plots (of the tracks, of the time biases of the radars before it, and with the mean-zero
/// gauge the dependent radar, the last of the gauge's, moves with theirs), and before its own time bias's, its
/// last. It takes 80 bytes a plot, which the Cortex-M's RAM cannot spare, for the same arithmetic.
#[cfg(feature = "alloc")]
#[derive(Clone, Debug)]
struct SeenPlots<const R: usize> {
    plots: alloc::vec::Vec<Option<PointSeen>>,
    /// Per radar, whether its plots' entries are those of the point explored.
    current: [bool; R],
}

#[cfg(feature = "alloc")]
impl<const R: usize> SeenPlots<R> {
    fn new() -> Self {
        SeenPlots {
            plots: alloc::vec::Vec::new(),
            current: [false; R],
        }
    }

    /// The entries of every plot, those of `radar`'s plots at `estimate`, filled first, in the plot halves
    /// `halves`, if they are not current.
    fn of_radar<S: Storage>(
        &mut self,
        problem: &Problem<R, S>,
        estimate: &Estimate<R, S>,
        radar: usize,
        heights: TrialHeights<'_, S>,
        halves: PlotHalves,
    ) -> &[Option<PointSeen>] {
        if !self.current[radar] {
            self.plots.resize(problem.plots().len(), None);
            let any_term = Unknown::Term {
                radar,
                term: Term::AzimuthBias,
            };
            halves.fill(&mut self.plots, |first, entries| {
                let mut heights = heights;
                let among = first..first + entries.len();
                for_each_touched_among(problem, estimate, any_term, None, among, |j| {
                    entries[j - first] = problem.plot_point_seen(estimate, j, &mut heights);
                });
            });
            self.current[radar] = true;
        }
        &self.plots
    }
}

impl<const R: usize, S: Storage, const M: usize> Default for HookeJeeves<R, S, M> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const R: usize, S: Storage, const M: usize> HookeJeeves<R, S, M> {
    /// A workspace whose searches run on the calling thread alone.
    pub fn new() -> Self {
        HookeJeeves {
            caches: CostCaches::new(),
            base: Estimate {
                vertices: Default::default(),
                radar_errors: [Default::default(); R],
                altitude_offsets_m: Default::default(),
            },
            normal: NormalEquations::new(),
            fork: &InTurn,
            #[cfg(feature = "alloc")]
            second: None,
        }
    }

    /// A workspace whose sweeps run their two halves of the tracks' moves, the second on caches and a point of its
    /// own, and their trials' and refreshes' two halves of the plots as `fork` does (on two cores with
    /// [`super::fork::Rayon`]); the results are those of [`Self::new`]'s to the bit.
    #[cfg(feature = "alloc")]
    pub fn with_fork(fork: &'static dyn Fork) -> Self {
        let mut workspace = Self::new();
        workspace.fork = fork;
        workspace.caches.seen = Some(SeenPlots::new());
        workspace.second = Some(alloc::boxed::Box::new(SecondHalf {
            caches: CostCaches::new(),
            estimate: workspace.base.clone(),
        }));
        workspace
    }

    /// Minimises the cost from `estimate`, leaving the best point found in it. Terms a radar does not estimate,
    /// or without plots, are held at zero; terms the solution shows to be unobservable are then held at zero too
    /// and the search repeated from there. The RNG is `Send`: the fork may run the whole search on a thread of
    /// its own ([`Fork::run`]).
    pub fn solve<G: RngCore + Send>(
        &mut self,
        problem: &Problem<R, S>,
        estimate: &mut Estimate<R, S>,
        config: &HookeJeevesConfig,
        rng: &mut G,
    ) -> SolveReport<R> {
        let fork = self.fork;
        let mut report = None;
        fork.run(&mut || report = Some(self.solve_here(problem, estimate, config, rng)));
        report.expect("the fork ran the solve")
    }

    /// [`Self::solve`], on the thread the fork runs it on.
    fn solve_here<G: RngCore>(
        &mut self,
        problem: &Problem<R, S>,
        estimate: &mut Estimate<R, S>,
        config: &HookeJeevesConfig,
        rng: &mut G,
    ) -> SolveReport<R> {
        let estimated = free_terms(problem, stored_terms::<M>());
        let mut free = estimated;
        let (gauge, mut members) = time_gauge(problem, &free);
        let mut sweeps = 0;
        let (termination, cost, mut covariance) = loop {
            hold_at_zero(problem, estimate, &free);
            let (termination, search_sweeps) = self.search(problem, estimate, config, &free, members.as_ref(), rng);
            sweeps += search_sweeps;
            self.normal.fixed = free.map(TermSet::complement);
            self.normal.time_gauge = members;
            let cost = self.normal.assemble(problem, estimate, problem.final_loss(), self.fork);
            let covariance = term_covariance(problem, &mut self.normal, None, &free, self.fork);
            if termination == Termination::Diverged || covariance.observable == free {
                break (termination, cost, covariance);
            }
            free = hold_one_unobservable(&free, &covariance);
            drop_held_from_gauge(&mut members, &free);
        };
        consider_held_terms(
            problem,
            &mut self.normal,
            estimate,
            &estimated,
            &mut covariance,
            self.fork,
        );
        wrap_azimuth_biases(estimate);
        finish(
            problem,
            estimate,
            covariance,
            self.normal.statistics(),
            &estimated,
            gauge,
            cost,
            Solver::HookeJeeves,
            termination,
            sweeps,
        )
    }

    /// The pattern search itself over the vertices, offsets and the `free` terms, the time biases of `gauge`
    /// radars kept summing to zero.
    fn search<G: RngCore>(
        &mut self,
        problem: &Problem<R, S>,
        estimate: &mut Estimate<R, S>,
        config: &HookeJeevesConfig,
        free: &[TermSet; R],
        gauge: Option<&[bool; R]>,
        rng: &mut G,
    ) -> (Termination, usize) {
        #[cfg(feature = "alloc")]
        let second = self
            .second
            .as_deref_mut()
            .map(|half| (&mut half.caches, &mut half.estimate));
        #[cfg(not(feature = "alloc"))]
        let second = None;
        let mut sweeper = Sweeper {
            fork: self.fork,
            halves: halves(problem),
            second,
        };
        let caches = &mut self.caches;
        caches.gauge_dependent = gauge.and_then(|members| (0..R).rev().find(|r| members[*r]));
        caches.share_biases(problem, free);
        let mut scale = 1.0;
        let mut cost = caches.start(problem, estimate, sweeper.plot_halves());
        if let Some((second_caches, second_estimate)) = &mut sweeper.second {
            // Sized as the first's, with its gauge and bias shares, which hold for the search; each sweep then
            // hands over what its half reads.
            second_caches.clone_from(caches);
            second_estimate.clone_from(estimate);
        }
        let mut termination = if cost.is_finite() {
            Termination::IterationLimit
        } else {
            Termination::Diverged
        };
        let mut sweeps = 0;
        let mut small_gains = SmallGains::new(config.converged_cost_decrease, config.step_reduction, cost);
        debug_assert!(
            0.0 < config.step_reduction && config.step_reduction < 1.0,
            "steps that do not shrink never converge"
        );
        while termination == Termination::IterationLimit && sweeps < config.max_sweeps {
            sweeps += 1;
            let steps = Steps::scaled(config, scale);
            self.base.clone_from(estimate);
            let base_cost = cost;
            cost = caches.explore(problem, estimate, cost, &steps, free, &mut sweeper);
            if cost < base_cost {
                // Pattern moves: keep jumping along (new - base) while exploring around the jump pays.
                let mut best_cost = cost;
                loop {
                    let pattern = &mut self.base;
                    to_pattern_point(pattern, estimate);
                    caches.failed_before_jump.clone_from(&caches.failed);
                    caches.failed.forget_jump(problem, estimate, pattern);
                    let jumped_cost = caches.refresh(problem, pattern);
                    let explored = caches.explore(problem, pattern, jumped_cost, &steps, free, &mut sweeper);
                    if explored >= best_cost {
                        core::mem::swap(&mut caches.failed, &mut caches.failed_before_jump);
                        break;
                    }
                    // The explored pattern point is the new point, the one the jump was made from the new base.
                    core::mem::swap(pattern, estimate);
                    best_cost = explored;
                }
                cost = caches.refresh(problem, estimate);
                if !small_gains.sweep_ends_step_size(base_cost - cost, cost, config.continuing_sweep_gain) {
                    continue;
                }
            }
            // No move paid, or near the minimum the sweep gained little: random trials, then smaller steps. The next
            // sweep starts from the point: the base's storage holds the random trials.
            let trial = &mut self.base;
            let before_trials = cost;
            cost = caches.random_search(problem, estimate, trial, cost, &steps, free, config.random_trials, rng);
            if cost < before_trials {
                continue;
            }
            let gained_little = small_gains.end_step_size(cost);
            scale *= config.step_reduction;
            caches.failed.forget_all(problem);
            if scale < config.step_reduction_limit || gained_little {
                termination = Termination::Converged;
            }
        }
        if !cost.is_finite() {
            termination = Termination::Diverged;
        }
        (termination, sweeps)
    }
}

impl<const R: usize, S: Storage> CostCaches<R, S> {
    fn new() -> Self {
        CostCaches {
            plot_costs: Default::default(),
            trial_costs: Default::default(),
            prior_costs: Default::default(),
            trial_prior: 0.0,
            heights: ChordCache {
                vertices: Default::default(),
                middles: Default::default(),
            },
            trial_heights: MovedHeights {
                vertex: 0,
                height_m: 0.0,
                middles: [None; 2],
            },
            gauge_dependent: None,
            bias_shares: [[0.0; 3]; R],
            failed: FailedMoves::new(),
            failed_before_jump: FailedMoves::new(),
            plot_halves: PlotHalves {
                fork: &InTurn,
                second_plots: 0,
            },
            #[cfg(feature = "alloc")]
            seen: None,
        }
    }

    /// Marks what every radar sees of its plots as no longer current: the track points have moved.
    fn forget_seen(&mut self) {
        #[cfg(feature = "alloc")]
        if let Some(seen) = &mut self.seen {
            seen.current = [false; R];
        }
    }

    /// Sets [`Self::bias_shares`] for the `free` terms.
    fn share_biases(&mut self, problem: &Problem<R, S>, free: &[TermSet; R]) {
        for (radar, shares) in self.bias_shares.iter_mut().enumerate().take(problem.radars().len()) {
            *shares = bias_shares(problem, radar, free[radar]);
        }
    }

    /// Sets the prior costs of track `track`'s vertices from their cached heights.
    fn prior_costs_from_heights(&mut self, problem: &Problem<R, S>, track: usize) {
        for k in problem.tracks()[track].vertices() {
            self.prior_costs[k] = problem.vertex_prior_cost_at_height(track, self.heights.vertices[k]);
        }
    }

    /// Starts a search at `estimate`, no move known to fail, its terms' passes over the plots in `plot_halves`;
    /// returns the cost.
    fn start(&mut self, problem: &Problem<R, S>, estimate: &Estimate<R, S>, plot_halves: PlotHalves) -> f64 {
        self.plot_halves = plot_halves;
        self.failed.forget_all(problem);
        self.refresh(problem, estimate)
    }

    /// Recomputes the cost caches at `estimate`; returns the whole cost.
    fn refresh(&mut self, problem: &Problem<R, S>, estimate: &Estimate<R, S>) -> f64 {
        // Cannot fail: the problem's vertices fit the same storage.
        let _ = self.heights.vertices.resize(problem.vertex_count(), 0.0);
        let _ = self.heights.middles.resize(problem.vertex_count(), None);
        let _ = self.prior_costs.resize(problem.vertex_count(), 0.0);
        for t in 0..problem.tracks().len() {
            self.heights.compute_track(problem, estimate, t);
            self.prior_costs_from_heights(problem, t);
        }
        let plots = problem.plots().len();
        let _ = self.plot_costs.resize(plots, 0.0);
        let _ = self.trial_costs.resize(plots, 0.0);
        let heights = TrialHeights {
            cache: &self.heights,
            moved: None,
        };
        // Every plot's cost, in the halves of the plots that a term's trial passes over.
        self.plot_halves.fill(&mut self.plot_costs, |first, costs| {
            let mut heights = heights;
            for (j, cost) in (first..).zip(costs) {
                *cost = problem.plot_cost(estimate, j, &mut heights);
            }
        });
        self.plot_costs.iter().sum::<f64>() + self.prior_costs.iter().sum::<f64>()
    }

    /// One exploratory sweep over every unknown; returns the new cost. The tracks' moves come first, in the two
    /// halves of [`SweepHalves`] where the division allows, then the terms'.
    fn explore(
        &mut self,
        problem: &Problem<R, S>,
        estimate: &mut Estimate<R, S>,
        mut cost: f64,
        steps: &Steps,
        free: &[TermSet; R],
        sweeper: &mut Sweeper<'_, R, S>,
    ) -> f64 {
        match SweepHalves::of(problem, &sweeper.halves, estimate.largest_time_bias_s()) {
            None => cost += self.explore_tracks(problem, estimate, &TrackMoves::all(problem), steps),
            Some(division) => {
                let [first, second] = match &mut sweeper.second {
                    Some((second_caches, second_estimate)) => {
                        division.hand_over(self, estimate, second_caches, second_estimate);
                        let mut changes = [0.0; 2];
                        let [first_change, second_change] = &mut changes;
                        sweeper.fork.join(
                            &mut || *first_change = self.explore_tracks(problem, estimate, &division.first, steps),
                            &mut || {
                                *second_change =
                                    second_caches.explore_tracks(problem, second_estimate, &division.second, steps)
                            },
                        );
                        division.take_back(self, estimate, second_caches, second_estimate);
                        changes
                    }
                    None => [
                        self.explore_tracks(problem, estimate, &division.first, steps),
                        self.explore_tracks(problem, estimate, &division.second, steps),
                    ],
                };
                cost += first;
                cost += second;
                if let Some(fence) = &division.fence {
                    cost += self.explore_track(problem, estimate, fence.track, fence.vertices.clone(), true, steps);
                }
            }
        }
        self.forget_seen();
        for (radar, terms) in free.iter().enumerate().take(problem.radars().len()) {
            for term in terms.iter() {
                if term == Term::TimeBias && self.gauge_dependent == Some(radar) {
                    continue;
                }
                cost += self.explore_move(problem, estimate, Unknown::Term { radar, term }, steps.of(term));
            }
        }
        cost
    }

    /// The moves of `moves` in their order; returns the change in cost.
    fn explore_tracks(
        &mut self,
        problem: &Problem<R, S>,
        estimate: &mut Estimate<R, S>,
        moves: &TrackMoves,
        steps: &Steps,
    ) -> f64 {
        let mut change = 0.0;
        for run in &moves.0 {
            match run {
                TrackRun::Whole(tracks) => {
                    for track in tracks.clone() {
                        let vertices = problem.tracks()[track].vertices();
                        change += self.explore_track(problem, estimate, track, vertices, true, steps);
                    }
                }
                TrackRun::Vertices(part) => {
                    change += self.explore_track(problem, estimate, part.track, part.vertices.clone(), false, steps);
                }
            }
        }
        change
    }

    /// The moves of track `track`'s `vertices`, then, with `whole_track`, of its offset and lift; returns the
    /// change in cost.
    fn explore_track(
        &mut self,
        problem: &Problem<R, S>,
        estimate: &mut Estimate<R, S>,
        track: usize,
        vertices: Range<usize>,
        whole_track: bool,
        steps: &Steps,
    ) -> f64 {
        let mut change = 0.0;
        for vertex in vertices {
            for axis in 0..3 {
                let unknown = Unknown::Vertex { track, vertex, axis };
                change += self.explore_move(problem, estimate, unknown, steps.position_m);
            }
        }
        if whole_track && problem.tracks()[track].has_pressure_altitude {
            change += self.explore_move(problem, estimate, Unknown::Offset { track }, steps.offset_m);
            change += self.explore_move(problem, estimate, Unknown::Lift { track }, steps.offset_m);
        }
        change
    }

    /// [`Self::try_move`], unless the move is known to fail; returns the change in cost.
    fn explore_move(
        &mut self,
        problem: &Problem<R, S>,
        estimate: &mut Estimate<R, S>,
        unknown: Unknown,
        step: f64,
    ) -> f64 {
        if self.failed.contains(unknown) {
            return 0.0;
        }
        let change = self.try_move(problem, estimate, unknown, step);
        if change < 0.0 {
            self.failed.forget_moved(problem, unknown);
        } else {
            self.failed.insert(unknown);
        }
        change
    }

    /// Tries `+step` then `-step` on one unknown, keeps the first that lowers the cost; returns the change in
    /// cost (zero or negative).
    fn try_move(&mut self, problem: &Problem<R, S>, estimate: &mut Estimate<R, S>, unknown: Unknown, step: f64) -> f64 {
        if unknown.leaves_track_points() {
            return self.try_both_signs(problem, estimate, unknown, step);
        }
        for signed_step in [step, -step] {
            self.shift(problem, estimate, unknown, signed_step);
            let change = self.change_in_cost(problem, estimate, unknown);
            if change < 0.0 {
                self.commit(problem, estimate, unknown);
                return change;
            }
            self.shift(problem, estimate, unknown, -signed_step);
            if let Unknown::Lift { track } = unknown {
                // Its trial computed the track's heights into the cache.
                self.heights.compute_track(problem, estimate, track);
            }
        }
        0.0
    }

    /// [`Self::try_move`] for a move that leaves every track point where it is: both signs evaluated in one pass
    /// over the plots it touches, which computes each plot's track point and what its radar sees of it once. The
    /// signs' points are those that trying one after the other reaches (the minus sign's from the plus sign's
    /// moved back), and so are the outcome and the point left.
    fn try_both_signs(
        &mut self,
        problem: &Problem<R, S>,
        estimate: &mut Estimate<R, S>,
        unknown: Unknown,
        step: f64,
    ) -> f64 {
        self.shift(problem, estimate, unknown, step);
        let plus = SignPoint::of(estimate, unknown);
        self.shift(problem, estimate, unknown, -step);
        self.shift(problem, estimate, unknown, -step);
        let minus = SignPoint::of(estimate, unknown);
        self.shift(problem, estimate, unknown, step);

        let heights = TrialHeights {
            cache: &self.heights,
            moved: None,
        };
        let estimate_seen: &Estimate<R, S> = estimate;
        // A term's trial takes what the radar sees of its plots from the workspace's cache, where it keeps one.
        #[cfg(feature = "alloc")]
        let seen = match (&mut self.seen, unknown) {
            (Some(seen), Unknown::Term { radar, .. }) => {
                Some(seen.of_radar(problem, estimate_seen, radar, heights, self.plot_halves))
            }
            _ => None,
        };
        #[cfg(not(feature = "alloc"))]
        let seen: Option<&[Option<PointSeen>]> = None;
        let [plus_change, minus_change] = touched_changes(
            problem,
            estimate_seen,
            unknown,
            self.gauge_dependent,
            self.plot_halves,
            (&self.plot_costs, &mut self.trial_costs),
            heights,
            [0.0; 2],
            |j, heights| {
                let tracked = &problem.plots()[j];
                let (radar, track) = (usize::from(tracked.radar), usize::from(tracked.track));
                let errors = [plus.errors(estimate_seen, radar), minus.errors(estimate_seen, radar)];
                let offsets_m = [
                    plus.offset_m(estimate_seen, track),
                    minus.offset_m(estimate_seen, track),
                ];
                match seen.and_then(|plots| plots[j].as_ref()) {
                    Some(seen) => problem.plot_costs_seen(j, seen, errors, offsets_m),
                    None => problem.plot_costs(estimate_seen, j, heights, errors, offsets_m),
                }
            },
        );
        if plus_change < 0.0 {
            plus.set(estimate);
            self.commit(problem, estimate, unknown);
            plus_change
        } else if minus_change < 0.0 {
            minus.set(estimate);
            // The pass kept the plus sign's costs.
            let change = match seen {
                Some(seen) => {
                    let estimate: &Estimate<R, S> = estimate;
                    let [change] = touched_changes(
                        problem,
                        estimate,
                        unknown,
                        self.gauge_dependent,
                        self.plot_halves,
                        (&self.plot_costs, &mut self.trial_costs),
                        heights,
                        [0.0],
                        |j, heights| match &seen[j] {
                            Some(seen) => {
                                let tracked = &problem.plots()[j];
                                let errors = &estimate.radar_errors[usize::from(tracked.radar)];
                                let offset_m = estimate.altitude_offsets_m[usize::from(tracked.track)];
                                problem.plot_costs_seen(j, seen, [errors], [offset_m])
                            }
                            None => [problem.plot_cost(estimate, j, heights)],
                        },
                    );
                    change
                }
                None => self.change_in_cost(problem, estimate, unknown),
            };
            self.commit(problem, estimate, unknown);
            change
        } else {
            0.0
        }
    }

    /// Cost change of the plots (and prior) that `unknown` touches, with their new costs left in the trial cache.
    fn change_in_cost(&mut self, problem: &Problem<R, S>, estimate: &Estimate<R, S>, unknown: Unknown) -> f64 {
        let mut change = 0.0;
        let moved = match unknown {
            Unknown::Vertex { track, vertex, .. } => {
                let vertices = problem.tracks()[track].vertices();
                let position = &estimate.vertices[vertex];
                let middle = |start: &Vector3<f64>, end: &Vector3<f64>| problem.chord_middle_height(start, end);
                self.trial_heights = MovedHeights {
                    vertex,
                    height_m: problem.height_and_gradient(position).0,
                    middles: [
                        (vertex > vertices.start)
                            .then(|| middle(&estimate.vertices[vertex - 1], position))
                            .flatten(),
                        (vertex + 1 < vertices.end)
                            .then(|| middle(position, &estimate.vertices[vertex + 1]))
                            .flatten(),
                    ],
                };
                self.trial_prior = problem.vertex_prior_cost_at_height(track, self.trial_heights.height_m);
                change += self.trial_prior - self.prior_costs[vertex];
                Some(&self.trial_heights)
            }
            Unknown::Lift { track } => {
                // Every height of the track changes: computed into the cache, and again there if the move fails.
                self.heights.compute_track(problem, estimate, track);
                for k in problem.tracks()[track].vertices() {
                    change +=
                        problem.vertex_prior_cost_at_height(track, self.heights.vertices[k]) - self.prior_costs[k];
                }
                None
            }
            Unknown::Term { .. } | Unknown::Offset { .. } => None,
        };
        let heights = TrialHeights {
            cache: &self.heights,
            moved,
        };
        let [change] = touched_changes(
            problem,
            estimate,
            unknown,
            self.gauge_dependent,
            self.plot_halves,
            (&self.plot_costs, &mut self.trial_costs),
            heights,
            [change],
            |j, heights| [problem.plot_cost(estimate, j, heights)],
        );
        change
    }

    /// Takes the trial costs of the move just evaluated into the cache.
    fn commit(&mut self, problem: &Problem<R, S>, estimate: &Estimate<R, S>, unknown: Unknown) {
        let (plot_costs, trial_costs) = (&mut self.plot_costs, &self.trial_costs);
        for_each_touched(problem, estimate, unknown, self.gauge_dependent, |j| {
            plot_costs[j] = trial_costs[j]
        });
        if let Unknown::Lift { track } = unknown {
            self.prior_costs_from_heights(problem, track);
        }
        if let Unknown::Vertex { track, vertex, .. } = unknown {
            self.prior_costs[vertex] = self.trial_prior;
            let vertices = problem.tracks()[track].vertices();
            let (heights, moved) = (&mut self.heights, &self.trial_heights);
            heights.vertices[vertex] = moved.height_m;
            if vertex > vertices.start {
                heights.middles[vertex - 1] = moved.middles[0];
            }
            if vertex + 1 < vertices.end {
                heights.middles[vertex] = moved.middles[1];
            }
        }
    }

    /// The cost at `estimate` ([`Problem::cost`]), its plots summed in the two halves of [`Self::plot_halves`] as
    /// their fork runs them, the first's then the second's: a random trial's, which moves every plot.
    fn cost_in_halves(&self, problem: &Problem<R, S>, estimate: &Estimate<R, S>) -> f64 {
        let sum = |plots: Range<usize>| problem.plots_cost(estimate, plots);
        let plots = problem.plots().len();
        let divide = self.plot_halves.second_plots.min(plots);
        let mut halves = [0.0; 2];
        let [first, second] = &mut halves;
        self.plot_halves
            .fork
            .join(&mut || *first = sum(0..divide), &mut || *second = sum(divide..plots));
        halves[0] + halves[1] + problem.height_prior_cost(estimate)
    }

    /// Monte-Carlo search: `trials` random points around `estimate`, built in `trial`, every unknown moved by a
    /// uniform draw within its current step; the best that lowers the cost is kept. Returns the (possibly lower)
    /// cost.
    #[allow(clippy::too_many_arguments)]
    fn random_search<G: RngCore>(
        &mut self,
        problem: &Problem<R, S>,
        estimate: &mut Estimate<R, S>,
        trial: &mut Estimate<R, S>,
        cost: f64,
        steps: &Steps,
        free: &[TermSet; R],
        trials: usize,
        rng: &mut G,
    ) -> f64 {
        let mut best_cost = cost;
        for _ in 0..trials {
            trial.clone_from(estimate);
            for vertex in trial.vertices.iter_mut() {
                for axis in 0..3 {
                    vertex[axis] += steps.position_m * symmetric_unit(rng);
                }
            }
            for (errors, terms) in trial.radar_errors.iter_mut().zip(free) {
                for term in terms.iter() {
                    *errors.get_mut(term) += steps.of(term) * symmetric_unit(rng);
                }
            }
            if let Some(dependent) = self.gauge_dependent {
                let others: f64 = (0..R)
                    .filter(|r| *r != dependent && free[*r].contains(Term::TimeBias))
                    .map(|r| trial.radar_errors[r].time_bias_s)
                    .sum();
                trial.radar_errors[dependent].time_bias_s = -others;
            }
            for (track, offset) in problem.tracks().iter().zip(trial.altitude_offsets_m.iter_mut()) {
                if track.has_pressure_altitude {
                    *offset += steps.offset_m * symmetric_unit(rng);
                }
            }
            let trial_cost = self.cost_in_halves(problem, trial);
            if trial_cost < best_cost {
                best_cost = trial_cost;
                estimate.clone_from(trial);
            }
        }
        if best_cost < cost {
            self.failed.forget_all(problem);
            self.refresh(problem, estimate)
        } else {
            cost
        }
    }
}

/// One sign's point of a move that leaves the track points where they are: what the move changes.
#[derive(Clone, Copy, Debug)]
enum SignPoint {
    /// A term's move: the radar's errors (the term and the bias share it moves).
    Errors { radar: usize, errors: RadarErrors },
    /// An offset's move: the track's altitude offset.
    Offset { track: usize, offset_m: f64 },
}

impl SignPoint {
    /// The point `estimate` is at, for a move of `unknown`, one of those [`Unknown::leaves_track_points`].
    fn of<const R: usize, S: Storage>(estimate: &Estimate<R, S>, unknown: Unknown) -> Self {
        match unknown {
            Unknown::Term { radar, .. } => SignPoint::Errors {
                radar,
                errors: estimate.radar_errors[radar],
            },
            Unknown::Offset { track } => SignPoint::Offset {
                track,
                offset_m: estimate.altitude_offsets_m[track],
            },
            Unknown::Vertex { .. } | Unknown::Lift { .. } => unreachable!("the move moves track points"),
        }
    }

    /// Radar `radar`'s errors at this point; `estimate`'s where the move leaves them.
    fn errors<'a, const R: usize, S: Storage>(&'a self, estimate: &'a Estimate<R, S>, radar: usize) -> &'a RadarErrors {
        match self {
            SignPoint::Errors { radar: moved, errors } if *moved == radar => errors,
            _ => &estimate.radar_errors[radar],
        }
    }

    /// Track `track`'s altitude offset at this point; `estimate`'s where the move leaves it.
    fn offset_m<const R: usize, S: Storage>(&self, estimate: &Estimate<R, S>, track: usize) -> f64 {
        match self {
            SignPoint::Offset { track: moved, offset_m } if *moved == track => *offset_m,
            _ => estimate.altitude_offsets_m[track],
        }
    }

    /// Moves `estimate` to this point.
    fn set<const R: usize, S: Storage>(&self, estimate: &mut Estimate<R, S>) {
        match *self {
            SignPoint::Errors { radar, errors } => estimate.radar_errors[radar] = errors,
            SignPoint::Offset { track, offset_m } => estimate.altitude_offsets_m[track] = offset_m,
        }
    }
}

/// Exact heights at the point explored of every vertex and of the middle of every segment (`middles[k]` for the
/// segment from vertex `k` to `k + 1`; `None` where that is longer than [`crate::problem::MAX_INTERPOLATED_CHORD_M`],
/// its heights exact, and after a track's last vertex): the chords of [`ChordHeights`], less the gradients, which
/// the costs do not want. A trial computes only the heights its move changes, and a term's or an offset's none,
/// where building each segment's chord again cost a term's trial three heights per segment.
#[derive(Clone, Debug)]
struct ChordCache<S: Storage> {
    vertices: S::Vertices<f64>,
    middles: S::Vertices<Option<f64>>,
}

/// The heights a vertex's trial changes: the vertex's own and the middles of the segments before and after it.
#[derive(Clone, Copy, Debug)]
struct MovedHeights {
    vertex: usize,
    height_m: f64,
    middles: [Option<f64>; 2],
}

impl<S: Storage> ChordCache<S> {
    /// Computes the heights of track `track`'s vertices and segment middles at `estimate`.
    fn compute_track<const R: usize>(&mut self, problem: &Problem<R, S>, estimate: &Estimate<R, S>, track: usize) {
        let vertices = problem.tracks()[track].vertices();
        for k in vertices.clone() {
            self.vertices[k] = problem.height_and_gradient(&estimate.vertices[k]).0;
            self.middles[k] = if k + 1 < vertices.end {
                problem.chord_middle_height(&estimate.vertices[k], &estimate.vertices[k + 1])
            } else {
                None
            };
        }
    }
}

/// A trial's heights: those of `cache`, but what the `moved` vertex changes.
struct TrialHeights<'a, S: Storage> {
    cache: &'a ChordCache<S>,
    moved: Option<&'a MovedHeights>,
}

// References only, whatever the storage: not derived, which would ask the storage to be `Copy`.
impl<S: Storage> Clone for TrialHeights<'_, S> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<S: Storage> Copy for TrialHeights<'_, S> {}

impl<const R: usize, S: Storage> PlotHeights<R, S> for TrialHeights<'_, S> {
    #[inline(always)]
    fn height_at(&mut self, problem: &Problem<R, S>, _: &Estimate<R, S>, point: &TrackPoint) -> f64 {
        let k = point.vertex;
        let (mut start, mut end, mut middle) = (
            self.cache.vertices[k],
            self.cache.vertices[k + 1],
            self.cache.middles[k],
        );
        match self.moved {
            Some(moved) if moved.vertex == k => (start, middle) = (moved.height_m, moved.middles[1]),
            Some(moved) if moved.vertex == k + 1 => (end, middle) = (moved.height_m, moved.middles[0]),
            _ => {}
        }
        match middle {
            Some(middle_height_m) => {
                let chord = ChordHeights {
                    start: (start, Vector3::zeros()),
                    end: (end, Vector3::zeros()),
                    middle_height_m,
                };
                chord.at(point.weight).0
            }
            None => problem.height_and_gradient(&point.position).0,
        }
    }
}

/// What a search's sweeps divide their tracks' moves with: the fork the halves run on, the problem's halves
/// ([`super::fork::halves`]) and, where the workspace has them, the second half's own caches and point.
struct Sweeper<'a, const R: usize, S: Storage> {
    fork: &'static dyn Fork,
    halves: Halves,
    second: Option<(&'a mut CostCaches<R, S>, &'a mut Estimate<R, S>)>,
}

impl<const R: usize, S: Storage> Sweeper<'_, R, S> {
    /// Where a term's trial divides the plots: the problem's halves'.
    fn plot_halves(&self) -> PlotHalves {
        PlotHalves {
            fork: self.fork,
            second_plots: self.halves.spans[1].plots.start,
        }
    }
}

/// A run of one track's vertices, whose moves are made without the track's offset and lift.
#[derive(Clone, Debug, PartialEq, Eq)]
struct TrackPart {
    track: usize,
    vertices: Range<usize>,
}

/// Moves of the tracks: every move of some tracks (vertices, offset, lift), or those of a run of one track's
/// vertices.
#[derive(Clone, Debug, PartialEq, Eq)]
enum TrackRun {
    Whole(Range<usize>),
    Vertices(TrackPart),
}

/// Two runs of the tracks' moves, the first's then the second's.
#[derive(Clone, Debug, PartialEq, Eq)]
struct TrackMoves([TrackRun; 2]);

impl TrackMoves {
    /// Every track's moves, track by track.
    fn all<const R: usize, S: Storage>(problem: &Problem<R, S>) -> Self {
        let tracks = problem.tracks().len();
        TrackMoves([TrackRun::Whole(0..tracks), TrackRun::Whole(tracks..tracks)])
    }
}

/// A sweep's tracks' moves in two halves that touch disjoint plots and unknowns, so that they can run at once:
/// a vertex's move re-evaluates the plots of its two segments (and those a time bias could bring there), a
/// whole track's offset and lift its plots, and a plot's cost depends only on its own track's vertices and
/// offset besides the terms, which no track's move changes. Inside a track, the fence between the halves is
/// the division's vertex and the next ([`super::fork::SharedVertex`]): a vertex before it touches no plot that
/// one after it touches, so long as the largest time bias is under half their segment's time. The fence's
/// vertices and the track's offset and lift are moved after both halves, in turn.
///
/// Each half sums its own changes, and the cost takes the first's then the second's, whichever way they run.
/// Every plot cost, vertex and track that the second half writes lies at or beyond `second_plots`,
/// `second_vertices` and `second_tracks` (the divided track's failures excepted: both halves forget some), and
/// the first half reads none of it (of the fence's second vertex, which it reads, neither writes anything); the
/// second half reads from `second_plots`, `second_tracks` and the fence's first vertex on, where the first
/// writes only that vertex's failures, which the second does not read: in turn on one set of caches the halves
/// give the bits they give at once on two, failures included.
#[derive(Clone, Debug, PartialEq, Eq)]
struct SweepHalves {
    first: TrackMoves,
    second: TrackMoves,
    fence: Option<TrackPart>,
    second_plots: usize,
    /// The first vertex whose position, heights or failures the second half reads: the fence's first, whose
    /// segment holds plots of its windows.
    second_reads_vertices: usize,
    second_vertices: usize,
    second_tracks: usize,
}

impl SweepHalves {
    /// The sweep halves of `halves` when no time bias exceeds `largest_time_bias` in magnitude; `None` where a
    /// half would have no moves, or a time bias could bring a plot within reach of both.
    fn of<const R: usize, S: Storage>(
        problem: &Problem<R, S>,
        halves: &Halves,
        largest_time_bias: f64,
    ) -> Option<Self> {
        let tracks = problem.tracks();
        let [first, second] = &halves.spans;
        if first.tracks.is_empty() || second.tracks.is_empty() {
            return None;
        }
        let Some(shared) = halves.shared else {
            let track = &tracks[second.tracks.start];
            return Some(SweepHalves {
                first: TrackMoves([TrackRun::Whole(first.tracks.clone()), TrackRun::Whole(0..0)]),
                second: TrackMoves([TrackRun::Whole(second.tracks.clone()), TrackRun::Whole(0..0)]),
                fence: None,
                second_plots: track.first_plot,
                second_reads_vertices: track.first_vertex,
                second_vertices: track.first_vertex,
                second_tracks: second.tracks.start,
            });
        };
        let track = &tracks[shared.track];
        let vertices = track.vertices();
        // A shared vertex has a vertex before it and one after.
        let fence = shared.vertex..shared.vertex + 2;
        let second_moves_vertices = fence.end < vertices.end;
        if !second_moves_vertices && shared.track + 1 == tracks.len() {
            return None;
        }
        // The plots the first half's last vertex and the second half's first touch.
        let first_end = problem
            .plots_near_vertex(track, shared.vertex - 1, largest_time_bias)
            .end;
        let second_start = match second_moves_vertices {
            true => problem.plots_near_vertex(track, fence.end, largest_time_bias).start,
            false => track.plots().end,
        };
        if first_end > second_start {
            return None;
        }
        Some(SweepHalves {
            first: TrackMoves([
                TrackRun::Whole(0..shared.track),
                TrackRun::Vertices(TrackPart {
                    track: shared.track,
                    vertices: vertices.start..shared.vertex,
                }),
            ]),
            second: TrackMoves([
                TrackRun::Vertices(TrackPart {
                    track: shared.track,
                    vertices: fence.end..vertices.end,
                }),
                TrackRun::Whole(shared.track + 1..tracks.len()),
            ]),
            fence: Some(TrackPart {
                track: shared.track,
                vertices: fence,
            }),
            second_plots: second_start,
            second_reads_vertices: shared.vertex,
            second_vertices: shared.vertex + 1,
            second_tracks: shared.track,
        })
    }

    /// Gives the second half's caches and point what it reads of the first's.
    fn hand_over<const R: usize, S: Storage>(
        &self,
        caches: &CostCaches<R, S>,
        estimate: &Estimate<R, S>,
        second_caches: &mut CostCaches<R, S>,
        second_estimate: &mut Estimate<R, S>,
    ) {
        self.copy_second_half(
            self.second_reads_vertices,
            caches,
            estimate,
            second_caches,
            second_estimate,
        );
        second_caches.failed.terms = caches.failed.terms;
        second_estimate.radar_errors = estimate.radar_errors;
    }

    /// Takes into the first half's caches and point what the second half wrote in its own. A failure either half
    /// forgot, of a term or of the divided track's offset or lift, is forgotten.
    fn take_back<const R: usize, S: Storage>(
        &self,
        caches: &mut CostCaches<R, S>,
        estimate: &mut Estimate<R, S>,
        second_caches: &CostCaches<R, S>,
        second_estimate: &Estimate<R, S>,
    ) {
        // The divided track's offset and lift are tried after the halves: in them, its failures are only forgotten.
        let divided_failures = self.fence.as_ref().map(|fence| {
            (
                fence.track,
                caches.failed.tracks[fence.track] & second_caches.failed.tracks[fence.track],
            )
        });
        self.copy_second_half(self.second_vertices, second_caches, second_estimate, caches, estimate);
        if let Some((track, failures)) = divided_failures {
            caches.failed.tracks[track] = failures;
        }
        caches.failed.terms =
            core::array::from_fn(|r| caches.failed.terms[r].intersection(second_caches.failed.terms[r]));
    }

    /// Copies the second half's plot costs, vertices from `first_vertex` and tracks from `from` to `to`.
    fn copy_second_half<const R: usize, S: Storage>(
        &self,
        first_vertex: usize,
        from: &CostCaches<R, S>,
        from_estimate: &Estimate<R, S>,
        to: &mut CostCaches<R, S>,
        to_estimate: &mut Estimate<R, S>,
    ) {
        let (plots, vertices, tracks) = (self.second_plots.., first_vertex.., self.second_tracks..);
        to.plot_costs[plots.clone()].copy_from_slice(&from.plot_costs[plots]);
        to.prior_costs[vertices.clone()].copy_from_slice(&from.prior_costs[vertices.clone()]);
        to.heights.vertices[vertices.clone()].copy_from_slice(&from.heights.vertices[vertices.clone()]);
        to.heights.middles[vertices.clone()].copy_from_slice(&from.heights.middles[vertices.clone()]);
        to.failed.vertices[vertices.clone()].copy_from_slice(&from.failed.vertices[vertices.clone()]);
        to.failed.tracks[tracks.clone()].copy_from_slice(&from.failed.tracks[tracks.clone()]);
        to_estimate.vertices[vertices.clone()].copy_from_slice(&from_estimate.vertices[vertices]);
        to_estimate.altitude_offsets_m[tracks.clone()].copy_from_slice(&from_estimate.altitude_offsets_m[tracks]);
    }
}

/// Calls `f` with the index of every plot whose residual `unknown` changes (with the mean-zero time gauge, a time
/// bias moves the `gauge_dependent` radar's too).
fn for_each_touched<const R: usize, S: Storage>(
    problem: &Problem<R, S>,
    estimate: &Estimate<R, S>,
    unknown: Unknown,
    gauge_dependent: Option<usize>,
    f: impl FnMut(usize),
) {
    for_each_touched_among(problem, estimate, unknown, gauge_dependent, 0..problem.plots().len(), f);
}

/// [`for_each_touched`] for the plots `among`.
fn for_each_touched_among<const R: usize, S: Storage>(
    problem: &Problem<R, S>,
    estimate: &Estimate<R, S>,
    unknown: Unknown,
    gauge_dependent: Option<usize>,
    among: Range<usize>,
    mut f: impl FnMut(usize),
) {
    let within = |plots: Range<usize>| plots.start.max(among.start)..plots.end.min(among.end);
    match unknown {
        Unknown::Vertex { track, vertex, .. } => {
            // A time bias moves plots along the track: those a little beyond the adjacent segments may touch it.
            within(problem.plots_near_vertex(&problem.tracks()[track], vertex, estimate.largest_time_bias_s()))
                .for_each(f);
        }
        Unknown::Term { radar, term } => {
            let dependent = gauge_dependent.filter(|_| term == Term::TimeBias);
            for (j, tracked) in problem.plots()[among.clone()].iter().enumerate() {
                let plot_radar = usize::from(tracked.radar);
                if plot_radar == radar || Some(plot_radar) == dependent {
                    f(among.start + j);
                }
            }
        }
        Unknown::Offset { track } => {
            for j in within(problem.tracks()[track].plots()) {
                if problem.plots()[j].altitude().is_some() {
                    f(j);
                }
            }
        }
        Unknown::Lift { track } => within(problem.tracks()[track].plots()).for_each(f),
    }
}

/// How a trial divides its pass over the plots: a plot's cost depends on nothing the others' do, so the two halves
/// of the plots at `second_plots` are passed over as `fork` runs them, each summing its own changes, the first's
/// then the second's added.
#[derive(Clone, Copy, Debug)]
struct PlotHalves {
    fork: &'static dyn Fork,
    second_plots: usize,
}

impl PlotHalves {
    /// Fills `values`, one a plot, in the two halves as the fork runs them: `fill` takes the index of a half's
    /// first plot and its values.
    fn fill<T: Send>(&self, values: &mut [T], fill: impl Fn(usize, &mut [T]) + Sync) {
        let divide = self.second_plots.min(values.len());
        let (first, second) = values.split_at_mut(divide);
        self.fork.join(&mut || fill(0, first), &mut || fill(divide, second));
    }
}

/// The changes in cost over the cached plot costs when each plot that `unknown` touches costs what `cost_of`
/// gives (`N` costs a plot: a trial's signs), the first half's starting from `start`; each plot's first cost is
/// left in `trial_costs`. Plots on both sides of the `halves` (a term's, and the offset's or lift's of the track
/// they divide) are passed over in the two halves, others in one pass.
#[allow(clippy::too_many_arguments)]
fn touched_changes<const R: usize, S: Storage, const N: usize>(
    problem: &Problem<R, S>,
    estimate: &Estimate<R, S>,
    unknown: Unknown,
    gauge_dependent: Option<usize>,
    halves: PlotHalves,
    (plot_costs, trial_costs): (&[f64], &mut [f64]),
    heights: TrialHeights<'_, S>,
    start: [f64; N],
    cost_of: impl Fn(usize, &mut TrialHeights<'_, S>) -> [f64; N] + Sync,
) -> [f64; N] {
    let pass = |among: Range<usize>, trials: &mut [f64], start: [f64; N]| {
        let mut heights = heights;
        let mut changes = start;
        for_each_touched_among(problem, estimate, unknown, gauge_dependent, among.clone(), |j| {
            let costs = cost_of(j, &mut heights);
            trials[j - among.start] = costs[0];
            for (change, cost) in changes.iter_mut().zip(costs) {
                *change += cost - plot_costs[j];
            }
        });
        changes
    };
    let plots = trial_costs.len();
    let reach = match unknown {
        Unknown::Term { .. } => 0..plots,
        Unknown::Offset { track } | Unknown::Lift { track } => problem.tracks()[track].plots(),
        // A few segments' plots: fewer than a join costs.
        Unknown::Vertex { .. } => 0..0,
    };
    let divide = halves.second_plots;
    if !(reach.start < divide && divide < reach.end) {
        return pass(0..plots, trial_costs, start);
    }
    let (first_trials, second_trials) = trial_costs.split_at_mut(divide);
    let mut changes = [start, [0.0; N]];
    let [first, second] = &mut changes;
    halves
        .fork
        .join(&mut || *first = pass(0..divide, first_trials, *first), &mut || {
            *second = pass(divide..plots, second_trials, *second)
        });
    core::array::from_fn(|i| first[i] + second[i])
}

/// The moves tried both ways with the current steps and failed, since nothing their cost depends on moved: trying
/// one again would evaluate the same plots at the same point, so a sweep passes it by. (The same point to
/// rounding: a failed trial moves back in rounded arithmetic, `(x + s) - s`, which a move passed by does not.)
/// Late in a step size a sweep and its pattern jumps move a few vertices, and every other move is known to fail.
///
/// What a move's cost depends on: a vertex's, on its track's neighbouring vertices (its segments' plots and
/// heights), the track's altitude offset and every radar's terms (the plots it touches, and with a time bias which
/// they are); an offset's or a lift's, on its track and every term; a term's, on everything. A move forgets the
/// failures that depend on what it moved.
#[derive(Clone, Debug)]
struct FailedMoves<const R: usize, S: Storage> {
    /// Per vertex, a bit per axis.
    vertices: S::Vertices<u8>,
    /// Per track, [`Self::OFFSET`] and [`Self::LIFT`].
    tracks: S::Tracks<u8>,
    terms: [TermSet; R],
}

impl<const R: usize, S: Storage> FailedMoves<R, S> {
    const OFFSET: u8 = 1;
    const LIFT: u8 = 2;

    fn new() -> Self {
        FailedMoves {
            vertices: Default::default(),
            tracks: Default::default(),
            terms: [TermSet::NONE; R],
        }
    }

    fn forget_all(&mut self, problem: &Problem<R, S>) {
        // Cannot fail: the problem's vertices and tracks fit the same storage.
        self.vertices.clear();
        let _ = self.vertices.resize(problem.vertex_count(), 0);
        self.tracks.clear();
        let _ = self.tracks.resize(problem.tracks().len(), 0);
        self.terms = [TermSet::NONE; R];
    }

    fn contains(&self, unknown: Unknown) -> bool {
        match unknown {
            Unknown::Vertex { vertex, axis, .. } => self.vertices[vertex] & (1 << axis) != 0,
            Unknown::Offset { track } => self.tracks[track] & Self::OFFSET != 0,
            Unknown::Lift { track } => self.tracks[track] & Self::LIFT != 0,
            Unknown::Term { radar, term } => self.terms[radar].contains(term),
        }
    }

    fn insert(&mut self, unknown: Unknown) {
        match unknown {
            Unknown::Vertex { vertex, axis, .. } => self.vertices[vertex] |= 1 << axis,
            Unknown::Offset { track } => self.tracks[track] |= Self::OFFSET,
            Unknown::Lift { track } => self.tracks[track] |= Self::LIFT,
            Unknown::Term { radar, term } => self.terms[radar].insert(term),
        }
    }

    /// Forgets the failures that depend on `unknown`, which has just moved.
    fn forget_moved(&mut self, problem: &Problem<R, S>, unknown: Unknown) {
        match unknown {
            Unknown::Vertex { track, vertex, .. } => {
                let vertices = problem.tracks()[track].vertices();
                let neighbours = vertex.saturating_sub(1).max(vertices.start)..(vertex + 2).min(vertices.end);
                self.vertices[neighbours].fill(0);
                self.forget_track(track);
            }
            Unknown::Offset { track } | Unknown::Lift { track } => {
                self.vertices[problem.tracks()[track].vertices()].fill(0);
                self.forget_track(track);
            }
            Unknown::Term { .. } => self.forget_all(problem),
        }
    }

    /// What every move of `track` forgets beyond the vertices: its offset's and lift's failures and every term's.
    fn forget_track(&mut self, track: usize) {
        self.tracks[track] = 0;
        self.terms = [TermSet::NONE; R];
    }

    /// Forgets the failures that depend on what differs between `from` and the point `to` jumped to from it.
    fn forget_jump(&mut self, problem: &Problem<R, S>, from: &Estimate<R, S>, to: &Estimate<R, S>) {
        if from.radar_errors != to.radar_errors {
            self.forget_all(problem);
            return;
        }
        for (track, entry) in problem.tracks().iter().enumerate() {
            if from.altitude_offsets_m[track] != to.altitude_offsets_m[track] {
                self.forget_moved(problem, Unknown::Offset { track });
                continue;
            }
            for vertex in entry.vertices() {
                if from.vertices[vertex] != to.vertices[vertex] {
                    self.forget_moved(problem, Unknown::Vertex { track, vertex, axis: 0 });
                }
            }
        }
    }
}

/// The stop of [`HookeJeevesConfig::converged_cost_decrease`]: how many step sizes in a row have each left less than
/// `threshold` for the smaller steps to gain, as foretold by their own gain, and whether the last three gains fell
/// as a quadratic cost's do, each within a factor three of `step_reduction²` of the one before. Then one step size
/// leaving little is enough, what it leaves foretold by the slower of the two falls seen: a step size that hopped
/// across the minimum for a sliver gains less than a quadratic cost's fall foretells, so it cannot end the search
/// alone.
#[derive(Clone, Copy, Debug)]
struct SmallGains {
    threshold: f64,
    /// What each step size gains of what the one before did, near the minimum: `step_reduction²`.
    decay: f64,
    start_cost: f64,
    /// The gains of the last two step sizes, the latest first.
    gains: [f64; 2],
    in_a_row: usize,
}

impl SmallGains {
    /// The first step size starts at `cost`; each is `step_reduction` of the one before.
    fn new(threshold: f64, step_reduction: f64, cost: f64) -> Self {
        SmallGains {
            threshold,
            decay: step_reduction * step_reduction,
            start_cost: cost,
            gains: [f64::NAN; 2],
            in_a_row: 0,
        }
    }

    /// Ends the current step size at `cost`, the next starting there; true once two in a row left less than the
    /// threshold, or once one did where the last three gains fell as a quadratic cost's do. A step size that
    /// gained nothing says only that it was too large, and breaks the run.
    fn end_step_size(&mut self, cost: f64) -> bool {
        let gain = self.start_cost - cost;
        self.start_cost = cost;
        // What the smaller step sizes together gain, each `decay` of the one before.
        let left = |decay: f64| gain * decay / (1.0 - decay);
        let small = gain > 0.0 && left(self.decay) < self.threshold;
        self.in_a_row = if small { self.in_a_row + 1 } else { 0 };
        let decays = [gain / self.gains[0], self.gains[0] / self.gains[1]];
        let quadratic = decays.iter().all(|seen| self.falls_as_quadratic(*seen));
        self.gains = [gain, self.gains[0]];
        self.in_a_row >= 2 || (small && quadratic && left(decays[0].max(decays[1])) < self.threshold)
    }

    /// Whether a sweep of the current step size that gained `sweep_gain`, leaving `cost`, ends the step size:
    /// where the last two step sizes' gains fell as near a quadratic minimum, when it gained less than `fraction`
    /// of what the step size has.
    fn sweep_ends_step_size(&self, sweep_gain: f64, cost: f64, fraction: f64) -> bool {
        self.falls_as_quadratic(self.gains[0] / self.gains[1]) && sweep_gain < fraction * (self.start_cost - cost)
    }

    /// Whether a step size's gain `fall` times the one before's is a quadratic cost's, within a factor three.
    fn falls_as_quadratic(&self, fall: f64) -> bool {
        (self.decay / 3.0..=self.decay * 3.0).contains(&fall)
    }
}

/// The current step of each kind of unknown.
#[derive(Clone, Copy, Debug)]
struct Steps {
    position_m: f64,
    bias_rad: f64,
    range_bias_m: f64,
    range_gain: f64,
    time_bias_s: f64,
    offset_m: f64,
}

impl Steps {
    fn scaled(config: &HookeJeevesConfig, scale: f64) -> Self {
        Steps {
            position_m: config.position_step_m * scale,
            bias_rad: config.bias_step_rad * scale,
            range_bias_m: config.range_bias_step_m * scale,
            range_gain: config.range_gain_step * scale,
            time_bias_s: config.time_bias_step_s * scale,
            offset_m: config.offset_step_m * scale,
        }
    }

    fn of(&self, term: Term) -> f64 {
        match term {
            Term::AzimuthBias | Term::EccentricitySin | Term::EccentricityCos => self.bias_rad,
            Term::RangeBias => self.range_bias_m,
            Term::RangeGain => self.range_gain,
            Term::TimeBias => self.time_bias_s,
        }
    }
}

impl<const R: usize, S: Storage> CostCaches<R, S> {
    /// Moves `unknown` by `delta` (a gauged time bias moves the dependent radar's the other way; an eccentricity
    /// coefficient or a gain takes its [`Self::bias_shares`] from the bias).
    fn shift(&self, problem: &Problem<R, S>, estimate: &mut Estimate<R, S>, unknown: Unknown, delta: f64) {
        match unknown {
            Unknown::Vertex { vertex, axis, .. } => estimate.vertices[vertex][axis] += delta,
            Unknown::Term { radar, term } => {
                let errors = &mut estimate.radar_errors[radar];
                *errors.get_mut(term) += delta;
                let [sin_share, cos_share, range_share] = self.bias_shares[radar];
                match term {
                    Term::EccentricitySin => errors.azimuth_bias_rad -= delta * sin_share,
                    Term::EccentricityCos => errors.azimuth_bias_rad -= delta * cos_share,
                    Term::RangeGain => errors.range_bias_m -= delta * range_share,
                    Term::AzimuthBias | Term::RangeBias | Term::TimeBias => {}
                }
                if let (Term::TimeBias, Some(dependent)) = (term, self.gauge_dependent) {
                    estimate.radar_errors[dependent].time_bias_s -= delta;
                }
            }
            Unknown::Offset { track } => estimate.altitude_offsets_m[track] += delta,
            Unknown::Lift { track } => {
                for vertex in &mut estimate.vertices[problem.tracks()[track].vertices()] {
                    vertex.z += delta;
                }
                estimate.altitude_offsets_m[track] += delta;
            }
        }
    }
}

/// `base := current + (current - base)`: the Hooke–Jeeves pattern move, made over the base.
fn to_pattern_point<const R: usize, S: Storage>(base: &mut Estimate<R, S>, current: &Estimate<R, S>) {
    for (b, c) in base.vertices.iter_mut().zip(current.vertices.iter()) {
        *b = c + (c - *b);
    }
    for (b, c) in base.radar_errors.iter_mut().zip(current.radar_errors.iter()) {
        for term in Term::ALL {
            *b.get_mut(term) = c.get(term) + (c.get(term) - b.get(term));
        }
    }
    for (b, c) in base
        .altitude_offsets_m
        .iter_mut()
        .zip(current.altitude_offsets_m.iter())
    {
        *b = c + (c - *b);
    }
}

/// A uniform draw in [-1, 1) from 53 random bits.
fn symmetric_unit<G: RngCore>(rng: &mut G) -> f64 {
    (rng.next_u64() >> 11) as f64 * (2.0 / (1u64 << 53) as f64) - 1.0
}

#[cfg(test)]
mod tests {
    extern crate std;

    use super::*;

    #[test]
    fn two_step_sizes_in_a_row_leaving_little_stop_the_search() {
        // Steps shrinking to a fifth: each step size is foretold to gain a 25th of the one before, and all the
        // smaller ones together a 24th, so a gain leaves less than 1e-3 below 0.024.
        let mut gains = SmallGains::new(1e-3, 0.2, 100.0);
        // Large, small, large (a hop across the minimum, then the rest), nothing (steps too large), small, just
        // too large, small, small.
        let ends = [90.0, 89.98, 80.0, 80.0, 79.98, 79.955, 79.935, 79.934];
        let stops: [bool; 8] = core::array::from_fn(|i| gains.end_step_size(ends[i]));
        assert_eq!(stops, [false, false, false, false, false, false, false, true]);
    }

    #[test]
    fn near_the_minimum_a_sweep_gaining_little_ends_its_step_size() {
        let mut gains = SmallGains::new(1e-3, 0.2, 100.0);
        // Far from the minimum no sweep ends its step size, however little it gains: no fall seen yet, then a
        // fall by half, slower than a quadratic cost's.
        assert!(!gains.sweep_ends_step_size(1e-3, 90.0, 0.1));
        gains.end_step_size(90.0);
        gains.end_step_size(85.0);
        assert!(!gains.sweep_ends_step_size(1e-3, 84.0, 0.1));
        // A fall to a 25th, as near a quadratic minimum: a sweep gaining under a tenth of its step size's gain ends
        // it, one gaining more does not.
        gains.end_step_size(84.8);
        assert!(gains.sweep_ends_step_size(0.0009, 84.79, 0.1));
        assert!(!gains.sweep_ends_step_size(0.0011, 84.79, 0.1));
    }

    /// Whether the search stops at the end of each step size, the step sizes gaining `gains` in turn from a cost
    /// of 100, steps shrinking to a fifth.
    fn stops_for_gains<const N: usize>(gains: [f64; N]) -> [bool; N] {
        let mut small_gains = SmallGains::new(1e-3, 0.2, 100.0);
        let mut cost = 100.0;
        gains.map(|gain| {
            cost -= gain;
            small_gains.end_step_size(cost)
        })
    }

    #[test]
    fn one_step_size_leaving_little_stops_the_search_where_the_gains_fell_as_near_a_quadratic_minimum() {
        // Each gain a 25th of the one before, as near a quadratic minimum: 0.0032 leaves about 1.3e-4, and the
        // search stops there rather than a step size later.
        assert_eq!(stops_for_gains([2.0, 0.08, 0.0032]), [false, false, true]);
        // A sliver after such falls, far less than a quadratic cost's fall foretells (a hop across the minimum),
        // does not stop it alone; the rest, gained by the next step size, does, the second in a row.
        assert_eq!(stops_for_gains([2.0, 0.08, 0.0005, 0.003]), [false, false, false, true]);
        // Gains falling by a fifth only leave more than a quadratic cost's would: 0.02 leaves about 5e-3, not
        // the 8e-4 foretold.
        assert_eq!(stops_for_gains([0.5, 0.1, 0.02]), [false, false, false]);
    }

    /// Sweeps of `problem` in turn on the caches explored, as [`HookeJeeves::new`]'s.
    fn in_turn<const R: usize, S: Storage>(problem: &Problem<R, S>) -> Sweeper<'static, R, S> {
        Sweeper {
            fork: &InTurn,
            halves: halves(problem),
            second: None,
        }
    }

    /// The paper-size problem (boxed: a few hundred kilobytes) and LM's minimum of it.
    #[cfg(feature = "sim")]
    fn paper_minimum() -> (
        std::boxed::Box<crate::paper::PaperProblem>,
        Estimate<4, crate::paper::PaperStorage>,
    ) {
        use crate::paper::{paper_problem, PaperLm};
        use crate::solve::lm::LmConfig;

        let problem = std::boxed::Box::new(paper_problem(1).expect("problem"));
        let mut estimate = Estimate::from_plots(&*problem);
        PaperLm::new().solve(&problem, &mut estimate, &LmConfig::default());
        (problem, estimate)
    }

    /// A Mode C track raised 40 m together with its altitude offset keeps its Mode C residuals, so that a single
    /// vertex or the offset moved back alone pulls against all of them and fails: only the lift brings it down.
    #[cfg(feature = "sim")]
    #[test]
    fn a_lift_brings_a_raised_track_back_down() {
        use crate::paper::PaperHookeJeeves;
        use std::boxed::Box;

        let (problem, mut estimate) = paper_minimum();
        let minimum = estimate.clone();
        let track = problem
            .tracks()
            .iter()
            .position(|t| t.has_pressure_altitude)
            .expect("a Mode C track");
        let raised_m = 40.0;
        for vertex in &mut estimate.vertices[problem.tracks()[track].vertices()] {
            vertex.z += raised_m;
        }
        estimate.altitude_offsets_m[track] += raised_m;
        let search = &mut Box::new(PaperHookeJeeves::new()).caches;
        let free = free_terms(&*problem, stored_terms::<1>());
        let mut cost = search.start(&problem, &estimate, in_turn(&problem).plot_halves());
        // Lifts and vertex moves of 10 m.
        let steps = Steps::scaled(&HookeJeevesConfig::default(), 0.1);
        for _ in 0..6 {
            cost = search.explore(&problem, &mut estimate, cost, &steps, &free, &mut in_turn(&problem));
        }
        let left_m = estimate.altitude_offsets_m[track] - minimum.altitude_offsets_m[track];
        assert!(libm::fabs(left_m) < 10.0, "{left_m} m of the {raised_m} m left");
    }

    /// An eccentricity coefficient or a gain moves about its mean: the bias takes its share, so that the mean
    /// correction over the radar's plots stays.
    #[cfg(feature = "sim")]
    #[test]
    fn a_term_moved_about_its_mean_leaves_the_mean_correction() {
        use crate::solve::tests::straight_flight;

        let (_, problem) = straight_flight();
        let mut estimate = Estimate::from_plots(&problem);
        let mut caches = HookeJeeves::<4, _>::new().caches;
        caches.share_biases(&problem, &free_terms(&problem, TermSet::ALL));
        let radar = 1;
        let mean_corrections = |estimate: &Estimate<4, _>| {
            let errors = &estimate.radar_errors[radar];
            let plots = || problem.plots().iter().filter(|p| usize::from(p.radar) == radar);
            let count = plots().count() as f64;
            let azimuth: f64 = plots().map(|p| errors.azimuth_error_rad(p.azimuth_rad)).sum();
            let range: f64 = plots()
                .map(|p| errors.range_bias_m + errors.range_gain * p.range_m)
                .sum();
            (azimuth / count, range / count)
        };
        let before = mean_corrections(&estimate);
        for (term, step) in [
            (Term::EccentricitySin, 1e-3),
            (Term::EccentricityCos, -2e-3),
            (Term::RangeGain, 3e-4),
        ] {
            caches.shift(&problem, &mut estimate, Unknown::Term { radar, term }, step);
        }
        let after = mean_corrections(&estimate);
        assert!(
            libm::fabs(after.0 - before.0) < 1e-15,
            "azimuth {before:?} -> {after:?}"
        );
        assert!(libm::fabs(after.1 - before.1) < 1e-9, "range {before:?} -> {after:?}");
        assert_ne!(estimate.radar_errors[radar].azimuth_bias_rad, 0.0);
    }

    /// The trials take the heights they do not change from a cache. Near the minimum, where a sweep moves some
    /// vertices and not their neighbours, it must still leave every cached height and cost as a fresh evaluation
    /// at its estimate finds them.
    #[cfg(feature = "sim")]
    #[test]
    fn a_sweep_leaves_the_cost_caches_as_a_refresh_finds_them() {
        use crate::paper::PaperHookeJeeves;
        use std::boxed::Box;

        let (problem, mut estimate) = paper_minimum();
        let minimum = estimate.clone();
        let search = &mut Box::new(PaperHookeJeeves::new()).caches;
        let free = free_terms(&*problem, stored_terms::<1>());
        let cost = search.start(&problem, &estimate, in_turn(&problem).plot_halves());
        let steps = Steps::scaled(&HookeJeevesConfig::default(), 1e-5);
        let explored = search.explore(&problem, &mut estimate, cost, &steps, &free, &mut in_turn(&problem));
        let moved = (minimum.vertices.iter().zip(&estimate.vertices))
            .filter(|(a, b)| a != b)
            .count();
        assert!(
            explored < cost && 0 < moved && moved < minimum.vertices.len(),
            "{moved} vertices moved"
        );
        let explored_caches = search.clone();
        search.refresh(&problem, &estimate);
        assert_eq!(explored_caches.heights.vertices, search.heights.vertices);
        assert_eq!(explored_caches.heights.middles, search.heights.middles);
        assert_eq!(explored_caches.plot_costs, search.plot_costs);
        assert_eq!(explored_caches.prior_costs, search.prior_costs);
    }

    /// A sweep passes by the moves found to fail since nothing they depend on moved: over sweeps of one step
    /// size, each followed by a pattern jump, every one must end where a sweep trying every move ends. The biases
    /// are held, since a bias that moves makes every failure forgotten: the vertices, offsets and lifts decide
    /// what is.
    #[cfg(feature = "sim")]
    #[test]
    fn sweeps_passing_by_known_failures_end_where_full_sweeps_do() {
        use crate::paper::PaperHookeJeeves;
        use std::boxed::Box;

        let (problem, _) = paper_minimum();
        let mut estimate = Estimate::from_plots(&*problem);
        let search = &mut Box::new(PaperHookeJeeves::new()).caches;
        let free = [TermSet::NONE; 4];
        let steps = Steps::scaled(&HookeJeevesConfig::default(), 0.2);
        let mut cost = search.start(&problem, &estimate, in_turn(&problem).plot_halves());
        let mut passed_by = 0;
        for sweep in 0..12 {
            let mut base = estimate.clone();
            passed_by += search.failed.vertices.iter().map(|bits| bits.count_ones()).sum::<u32>();
            let mut full = (search.clone(), estimate.clone());
            let full_cost = full.0.start(&problem, &full.1, in_turn(&problem).plot_halves());
            let full_cost = full
                .0
                .explore(&problem, &mut full.1, full_cost, &steps, &free, &mut in_turn(&problem));
            cost = search.explore(&problem, &mut estimate, cost, &steps, &free, &mut in_turn(&problem));
            let farthest_m = (full.1.vertices.iter().zip(&estimate.vertices))
                .map(|(a, b)| (a - b).norm())
                .fold(0.0, f64::max);
            assert!(farthest_m < 1e-9, "sweep {sweep}: vertices up to {farthest_m} m apart");
            assert!(
                libm::fabs(full_cost - cost) < 1e-9,
                "sweep {sweep}: {full_cost} against {cost}"
            );
            to_pattern_point(&mut base, &estimate);
            search.failed.forget_jump(&problem, &estimate, &base);
            estimate = base;
            cost = search.refresh(&problem, &estimate);
        }
        assert!(0 < passed_by, "no move passed by");
    }

    /// Storage of [`mixed_problem_and_divisions`].
    #[cfg(feature = "sim")]
    type MixedStorage = crate::storage::Fixed<16, 2048, 8192>;

    /// Three aircraft of the mixed scenario (Mode C and Mode-3/A-only tracks, turns) seen by four radars with the
    /// whole error model, boxed, and divisions of it at every track's first (between tracks), second, middle and
    /// second-to-last vertex, each with its vertex.
    #[cfg(feature = "sim")]
    fn mixed_problem_and_divisions() -> (
        std::boxed::Box<Problem<4, MixedStorage>>,
        std::vec::Vec<(usize, Halves)>,
    ) {
        use crate::problem::ProblemConfig;
        use crate::scenario::build_problem;
        use crate::sim::{Scenario, TestOptions};
        use crate::solve::fork::halves_at;
        use rand_core::SeedableRng;
        use rand_xoshiro::Xoshiro256PlusPlus;

        let options = TestOptions {
            radars: 4,
            ..TestOptions::default()
        };
        let scenario = Scenario::<4, 16, 8>::mixed(&options, 3).expect("fits");
        let seed = Xoshiro256PlusPlus::seed_from_u64(3);
        let problem = std::boxed::Box::new(build_problem(&scenario, &seed, ProblemConfig::default()).expect("fits"));
        let divisions = (problem.tracks().iter())
            .flat_map(|track| {
                let vertices = track.vertices();
                [
                    vertices.start,
                    vertices.start + 1,
                    (vertices.start + vertices.end) / 2,
                    vertices.end - 2,
                ]
            })
            .map(|vertex| (vertex, halves_at(&*problem, vertex)))
            .collect();
        (problem, divisions)
    }

    /// A search compared sweep by sweep with another: its caches, point and cost.
    struct Search {
        caches: std::boxed::Box<CostCaches<4, MixedStorage>>,
        estimate: Estimate<4, MixedStorage>,
        cost: f64,
    }

    impl Search {
        fn new(start: &Estimate<4, MixedStorage>) -> Self {
            Search {
                caches: std::boxed::Box::new(CostCaches::new()),
                estimate: start.clone(),
                cost: f64::NAN,
            }
        }

        /// Starts the search at its point, its terms' passes divided as `sweeper`'s.
        fn start(&mut self, problem: &Problem<4, MixedStorage>, sweeper: &Sweeper<'_, 4, MixedStorage>) {
            self.cost = self.caches.start(problem, &self.estimate, sweeper.plot_halves());
        }

        fn sweep(
            &mut self,
            problem: &Problem<4, MixedStorage>,
            steps: &Steps,
            free: &[TermSet; 4],
            sweeper: &mut Sweeper<'_, 4, MixedStorage>,
        ) {
            self.cost = (self.caches).explore(problem, &mut self.estimate, self.cost, steps, free, sweeper);
        }
    }

    /// Asserts that two searches are at the same cost, point and plot costs, to the bit.
    fn assert_alike(a: &Search, b: &Search, at: &str) {
        assert_eq!(a.cost.to_bits(), b.cost.to_bits(), "{at}: {} {}", a.cost, b.cost);
        assert!(a.estimate == b.estimate, "{at}: the points differ");
        assert_eq!(a.caches.plot_costs, b.caches.plot_costs, "{at}");
    }

    /// The plots-only start with the radars' time biases `time_biases_s`.
    fn plots_start_with_time_biases(
        problem: &Problem<4, MixedStorage>,
        time_biases_s: [f64; 4],
    ) -> Estimate<4, MixedStorage> {
        let mut start = Estimate::from_plots(problem);
        for (errors, time_bias_s) in start.radar_errors.iter_mut().zip(time_biases_s) {
            errors.time_bias_s = time_bias_s;
        }
        start
    }

    /// Sweeps whose term trials take what each radar sees of its plots from the cache ([`SeenPlots`]) leave the
    /// cost, the point and the plot costs where sweeps computing it from the track points leave them, to the bit,
    /// sweep after sweep over three step sizes: every term free, with the mean-zero time gauge, whose dependent
    /// radar's plots move with every other radar's time bias.
    #[cfg(feature = "sim")]
    #[test]
    fn term_trials_from_what_radars_see_leave_what_trials_from_the_points_leave() {
        let (problem, _) = mixed_problem_and_divisions();
        let free = [TermSet::ALL; 4];
        let start = plots_start_with_time_biases(&problem, [0.2, -0.15, 0.07, -0.12]);
        let (mut from_points, mut from_seen) = (Search::new(&start), Search::new(&start));
        from_seen.caches.seen = Some(SeenPlots::new());
        let (mut on_points, mut on_seen) = (in_turn(&problem), in_turn(&problem));
        for (search, sweeper) in [(&mut from_points, &on_points), (&mut from_seen, &on_seen)] {
            search.caches.gauge_dependent = Some(3);
            search.start(&problem, sweeper);
        }
        let (mut time_moves, mut other_moves) = (0, 0);
        for (sweep, scale) in [1.0, 0.2, 0.04].into_iter().flat_map(|scale| [scale; 4]).enumerate() {
            let steps = Steps::scaled(&HookeJeevesConfig::default(), scale);
            let before = from_points.estimate.radar_errors;
            from_points.sweep(&problem, &steps, &free, &mut on_points);
            from_seen.sweep(&problem, &steps, &free, &mut on_seen);
            assert_alike(&from_points, &from_seen, &std::format!("sweep {sweep}"));
            for (was, is) in before.iter().zip(&from_points.estimate.radar_errors).take(3) {
                time_moves += usize::from(was.time_bias_s != is.time_bias_s);
                other_moves += usize::from(Term::ALL[..5].iter().any(|term| was.get(*term) != is.get(*term)));
            }
        }
        assert!(
            time_moves > 0 && other_moves > 0,
            "{time_moves} time bias moves, {other_moves} others"
        );
    }

    /// Sweeps with the second half on caches and a point of its own, divided between tracks or inside one, leave
    /// the cost, the point, the plot costs and the failures where sweeps in turn on one set of caches leave them,
    /// to the bit, sweep after sweep over three step sizes; with time biases of seconds, so that the halves' plot
    /// windows reach wide.
    #[cfg(feature = "sim")]
    #[test]
    fn sweeps_with_a_second_workspace_leave_what_sweeps_on_one_leave() {
        let (problem, divisions) = mixed_problem_and_divisions();
        // The terms held: a term that moves makes every failure forgotten.
        let free = [TermSet::NONE; 4];
        let start = plots_start_with_time_biases(&problem, [2.0, -1.5, 0.7, -1.2]);
        let (mut between, mut inside) = (0, 0);
        for (vertex, halves) in divisions {
            match SweepHalves::of(&*problem, &halves, 2.0) {
                Some(SweepHalves { fence: None, .. }) => between += 1,
                Some(_) => inside += 1,
                None => continue,
            }
            let (mut one, mut two, mut second) = (Search::new(&start), Search::new(&start), Search::new(&start));
            let mut on_one = Sweeper {
                fork: &InTurn,
                halves: halves.clone(),
                second: None,
            };
            one.start(&problem, &on_one);
            two.start(&problem, &on_one);
            second.caches.clone_from(&two.caches);
            let mut on_two = Sweeper {
                fork: &InTurn,
                halves,
                second: Some((&mut *second.caches, &mut second.estimate)),
            };
            // Late in a step size most moves fail, and their failures are kept from sweep to sweep.
            for (sweep, scale) in [0.2, 0.04, 0.008].into_iter().flat_map(|scale| [scale; 8]).enumerate() {
                let steps = Steps::scaled(&HookeJeevesConfig::default(), scale);
                one.sweep(&problem, &steps, &free, &mut on_one);
                two.sweep(&problem, &steps, &free, &mut on_two);
                let at = std::format!("{:?}", (vertex, sweep));
                assert_alike(&one, &two, &at);
                let (one, two) = (&one.caches.failed, &two.caches.failed);
                assert_eq!(one.vertices, two.vertices, "{at}");
                assert_eq!(one.tracks, two.tracks, "{at}");
                assert_eq!(one.terms, two.terms, "{at}");
            }
        }
        assert!(
            between > 0 && inside > 0,
            "{between} divisions between tracks, {inside} inside"
        );
    }

    /// Wherever the problem is divided and whatever the time biases, a divided sweep moves every vertex once and
    /// every track's offset and lift once, and the plots the first half's moves touch all lie before
    /// `second_plots`, those of the second's from there on; where a time bias could bring a plot within reach of
    /// both, the sweep is not divided.
    #[cfg(feature = "sim")]
    #[test]
    fn a_divided_sweep_moves_everything_once_and_its_halves_touch_plots_apart() {
        let (problem, divisions) = mixed_problem_and_divisions();
        let tracks = problem.tracks();
        let (mut divided, mut undivided) = (0, 0);
        for (vertex, halves) in divisions {
            for largest_time_bias in [0.0, 0.5, 3.0, 30.0] {
                let Some(sweep) = SweepHalves::of(&problem, &halves, largest_time_bias) else {
                    undivided += 1;
                    continue;
                };
                divided += 1;
                let mut moved = std::vec![0; problem.vertex_count()];
                let mut track_moves = std::vec![0; tracks.len()];
                // The first and last plot (past it) each half's moves touch.
                let mut touched = [(usize::MAX, 0); 2];
                let mut add = |half: Option<usize>, track: usize, vertices: Range<usize>, whole: bool| {
                    for k in vertices {
                        moved[k] += 1;
                        if let Some(half) = half {
                            let plots = problem.plots_near_vertex(&tracks[track], k, largest_time_bias);
                            let (start, end) = &mut touched[half];
                            (*start, *end) = ((*start).min(plots.start), (*end).max(plots.end));
                        }
                    }
                    if whole {
                        track_moves[track] += 1;
                        if let Some(half) = half {
                            let plots = tracks[track].plots();
                            let (start, end) = &mut touched[half];
                            (*start, *end) = ((*start).min(plots.start), (*end).max(plots.end));
                        }
                    }
                };
                for (half, moves) in [&sweep.first, &sweep.second].into_iter().enumerate() {
                    for run in &moves.0 {
                        match run {
                            TrackRun::Whole(whole) => {
                                for t in whole.clone() {
                                    add(Some(half), t, tracks[t].vertices(), true);
                                }
                            }
                            TrackRun::Vertices(part) => add(Some(half), part.track, part.vertices.clone(), false),
                        }
                    }
                }
                if let Some(fence) = &sweep.fence {
                    add(None, fence.track, fence.vertices.clone(), true);
                }
                assert!(
                    moved.iter().all(|m| *m == 1),
                    "at {vertex}, {largest_time_bias} s: {moved:?}"
                );
                assert!(track_moves.iter().all(|m| *m == 1), "at {vertex}: {track_moves:?}");
                assert!(
                    touched[0].1 <= sweep.second_plots && sweep.second_plots <= touched[1].0,
                    "at {vertex}, {largest_time_bias} s: {touched:?}, second from {}",
                    sweep.second_plots
                );
            }
        }
        assert!(divided > 0 && undivided > 0, "{divided} divided, {undivided} not");
    }

    /// A pattern jump forgets the failures that depend on what it moved, and only those.
    #[cfg(feature = "sim")]
    #[test]
    fn a_jump_forgets_the_failures_around_what_it_moved() {
        let (problem, from) = paper_minimum();
        let mut failed = FailedMoves::new();
        failed.forget_all(&problem);
        let every_move = || {
            let tracks = problem.tracks().iter().enumerate();
            tracks.flat_map(|(track, t)| {
                let vertices = t
                    .vertices()
                    .flat_map(move |vertex| (0..3).map(move |axis| Unknown::Vertex { track, vertex, axis }));
                vertices.chain([Unknown::Offset { track }, Unknown::Lift { track }])
            })
        };
        every_move().for_each(|unknown| failed.insert(unknown));
        failed.insert(Unknown::Term {
            radar: 0,
            term: Term::AzimuthBias,
        });
        let (track, vertices) = (1, problem.tracks()[1].vertices());
        let moved = vertices.start + 5;
        let mut to = from.clone();
        to.vertices[moved].y += 1.0;
        failed.forget_jump(&problem, &from, &to);

        for unknown in every_move() {
            let forgotten = match unknown {
                Unknown::Vertex { vertex, .. } => vertex + 1 >= moved && vertex <= moved + 1,
                Unknown::Offset { track: t } | Unknown::Lift { track: t } => t == track,
                Unknown::Term { .. } => unreachable!(),
            };
            assert_eq!(failed.contains(unknown), !forgotten, "{unknown:?}");
        }
        assert!(failed.terms.iter().all(|terms| terms.is_empty()));

        to.radar_errors[2].azimuth_bias_rad += 1e-6;
        failed.forget_jump(&problem, &from, &to);
        assert!(every_move().all(|unknown| !failed.contains(unknown)));
    }
}
