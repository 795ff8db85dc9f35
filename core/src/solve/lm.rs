//! Levenberg–Marquardt on the structured normal equations (`solve/normal.rs`): one iteration costs
//! O(plots + vertices), in the caller's storage ([`crate::storage`]).

use super::fork::{Fork, InTurn};
use super::normal::{stored_terms, CapSides, NormalEquations, TermMatrix};
use super::report::{
    consider_held_terms, finish, free_terms, hold_one_unobservable, term_covariance, time_gauge, ResidualStatistics,
    SolveReport, Solver, Termination,
};
use super::{drop_held_from_gauge, hold_at_zero, wrap_azimuth_biases, Estimate};
use crate::problem::{Loss, Problem};
use crate::radar::{Term, TermSet, TERMS};
use crate::storage::Storage;

/// Settings of a Levenberg–Marquardt solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LmConfig {
    pub max_iterations: usize,
    /// Converged when an accepted step lowers the cost by less than this fraction of it...
    pub relative_cost_tolerance: f64,
    /// ... or by less than this many units of chi-square (squared plot sigmas; under the geometric weighting,
    /// of the 50 m unit's square). Near the minimum the cost is quadratic, so a step that gains `d` leaves the
    /// estimate within about `sqrt(2 d)` sigmas of it along any direction: 1e-4 is 1.4 % of a sigma, where
    /// further iterations change nothing a report shows.
    pub absolute_cost_tolerance: f64,
    /// ... or when the accepted step moved no estimated radar term by more than this many of its standard
    /// deviations: what a report shows has stopped changing, whatever the vertices still do.
    pub term_step_tolerance_sigmas: f64,
    /// After an accepted step, a nearly undamped step that moves no estimated term by more than this many of
    /// its standard deviations is taken without a trial, and ends the phase. The Gauss–Newton model it was
    /// solved from is then exact to second order over the move, so a trial would only confirm it, at the cost
    /// of an assembly over every plot: a third of a warm solve.
    pub untried_step_sigmas: f64,
    /// Initial Marquardt damping (relative to the normal matrix's diagonal).
    pub initial_damping: f64,
    /// The estimate starts at an earlier solution of nearly the same data (the daemon's sliding window), where
    /// the final loss already tells outliers apart: the first, convex phase is skipped. It still runs after terms
    /// found unobservable were held at zero, since what they had absorbed then moves every residual.
    pub warm_start: bool,
}

impl Default for LmConfig {
    fn default() -> Self {
        LmConfig {
            max_iterations: 500,
            relative_cost_tolerance: 1e-10,
            absolute_cost_tolerance: 1e-4,
            term_step_tolerance_sigmas: 0.01,
            untried_step_sigmas: 0.1,
            initial_damping: 1e-4,
            warm_start: false,
        }
    }
}

impl LmConfig {
    /// The settings that stop on the relative cost tolerance alone: no absolute rule, no term-step rule, no
    /// untried step. Slower, and where the default's rules are checked against.
    pub fn strict() -> Self {
        LmConfig {
            absolute_cost_tolerance: 0.0,
            term_step_tolerance_sigmas: 0.0,
            untried_step_sigmas: 0.0,
            ..LmConfig::default()
        }
    }

    /// The settings for a start at an earlier solution of nearly the same data: no first phase, and damping
    /// small enough (1e-5 or less) that steps are solved undamped until one is rejected. Damping that starts at
    /// the cold start's 1e-4 of the diagonal and falls by a third per accepted step holds back the directions the
    /// data determine least, so a start already at the minimum would take a step per factor of three it gains
    /// there.
    pub fn warm() -> Self {
        LmConfig {
            warm_start: true,
            initial_damping: 1e-8,
            ..LmConfig::default()
        }
    }
}

/// Relative cost tolerance of the first (Huber) phase of a solve.
const FIRST_PHASE_TOLERANCE: f64 = 1e-6;

/// The first phase's [`LmConfig::untried_step_sigmas`]: after an accepted step, a nearly undamped one that moves
/// no term by more than this many of its standard deviations ends the phase untried. The phase only has to bring
/// the estimate where the final loss tells outliers apart, and a term's standard deviation is a small fraction
/// of a plot's (the plots it is estimated from average theirs down): three of them move a plot's residual by a
/// fraction of its own sigma, and the final phase's first assembly, at the step's end, is the trial the phase would
/// have made. On the whole-model paper problem's noise seeds 1 to 8: 4 iterations a solve instead of 6, every
/// term within 1.5e-3 of its sigma of the strict settings' solution (4.2e-3 before). With the paper scenario's
/// own errors (`solvers_agree`, seeds 42, 1, 2, 3) 4 instead of 5, but ending 1.0e-4 to 1.4e-4 of chi-square
/// above the strict solution, every term within 9.2e-3 of its sigma (1.3e-3 before): the final phase then stops
/// on the absolute tolerance (1e-4, about 1.4 % of a sigma) one step sooner (docs/performance.md).
const FIRST_PHASE_UNTRIED_STEP_SIGMAS: f64 = 3.0;

/// How closely a warm start's first step must lower the cost as the Gauss–Newton model predicts, in units of
/// chi-square (squared plot sigmas), to be taken without an assembly at its end, the plots it carried across the
/// outlier cap counted on the side the model kept them ([`CapSides`]). Set on the day benchmark before crossings
/// were counted so: steps taken on it moved no term by more than 0.056 sigma from where assembling and stepping
/// on would have ended, no more than the solves' own differences carried over from earlier windows (0.058).
/// With crossings counted, the steps that still disagree are few and barely beyond it (0.1 to 0.4 over the rush
/// hours), while a step that sorted plots differently can end a few tenths of a sigma from where sorting them
/// again would have, as far from the truth on average (docs/algorithm.md has the figures).
const MODEL_AGREEMENT: f64 = 0.1;

/// Damping beyond which no step can lower the cost: the estimate is at the minimum to rounding, or stalled.
const MAX_DAMPING: f64 = 1e14;

/// Gauss–Newton decrease, relative to the cost, below which a solve whose damping ran away counts as converged
/// (rounding, not a stall, stopped it).
const STALL_TOLERANCE: f64 = 1e-9;

/// Rounds of re-solving after terms were found unobservable and held at zero (one term per radar a round).
const MAX_OBSERVABILITY_ROUNDS: usize = TERMS;

/// Workspace of the solver: normal equations, the step and the trial estimate, in the buffers of `S`, for the first
/// `M` terms of the error model (all by default; 1 for the azimuth bias alone, see
/// [`super::stored_terms`]).
#[derive(Clone, Debug)]
pub struct LevenbergMarquardt<const R: usize, S: Storage, const M: usize = TERMS> {
    normal: NormalEquations<R, S, M>,
    step: Estimate<R, S>,
    trial: Estimate<R, S>,
    /// The reduced term matrix of the last solve since the last assembly, when it was undamped (see
    /// [`NEGLIGIBLE_DAMPING`]): the covariance's information at the estimate, without assembling and eliminating
    /// the same system again.
    information: Option<TermMatrix<R>>,
    /// The plots beyond the outlier cap or near it at the last assembly, with their sides.
    cap_sides: CapSides,
    /// How the passes over the plots and the elimination run their two halves ([`super::fork`]).
    fork: &'static dyn Fork,
}

/// Damping at or below which a step is solved undamped (Gauss–Newton). Such damping holds back no direction the
/// data determine, but it does bias the solve's reduced term matrix, which could otherwise serve the
/// covariance and save an assembly and elimination at the solution: damping every pivot, the vertices' too,
/// lowers each term's variance by far more than its own pivot's share (on the whole-model paper problem a
/// damping of 3.7e-6 gave sigmas 0.72 % small, 1.1e-5 gave 2.1 %). Undamped, the matrix is the covariance's
/// information exactly.
const NEGLIGIBLE_DAMPING: f64 = 1e-5;

impl<const R: usize, S: Storage, const M: usize> Default for LevenbergMarquardt<R, S, M> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const R: usize, S: Storage, const M: usize> LevenbergMarquardt<R, S, M> {
    /// A workspace whose solves run on the calling thread alone.
    pub fn new() -> Self {
        Self::with_fork(&InTurn)
    }

    /// A workspace whose passes over the plots and elimination of the tracks run their two halves as `fork`
    /// does (on two cores with [`super::fork::Rayon`]); the results are the same to the bit.
    pub fn with_fork(fork: &'static dyn Fork) -> Self {
        let empty = Estimate {
            vertices: Default::default(),
            radar_errors: [Default::default(); R],
            altitude_offsets_m: Default::default(),
        };
        LevenbergMarquardt {
            normal: NormalEquations::new(),
            step: empty.clone(),
            trial: empty,
            information: None,
            cap_sides: CapSides::new(),
            fork,
        }
    }

    /// Refines `estimate` (from [`Estimate::from_plots`] or a previous solution) to the cost's minimum: first
    /// under the problem's convex first-phase loss (Huber), when it has one, then under its final loss.
    ///
    /// Terms a radar does not estimate, or without plots, are held at zero. Terms the solution shows to be
    /// unobservable are then held at zero too, one per radar at a time, and the solve repeated from there, so that
    /// what they absorbed returns to the terms the data do determine.
    pub fn solve(
        &mut self,
        problem: &Problem<R, S>,
        estimate: &mut Estimate<R, S>,
        config: &LmConfig,
    ) -> SolveReport<R> {
        let fork = self.fork;
        let mut report = None;
        fork.run(&mut || report = Some(self.solve_here(problem, estimate, config)));
        report.expect("the fork ran the solve")
    }

    /// [`Self::solve`], on the thread the fork runs it on.
    fn solve_here(
        &mut self,
        problem: &Problem<R, S>,
        estimate: &mut Estimate<R, S>,
        config: &LmConfig,
    ) -> SolveReport<R> {
        self.step.clone_from(estimate);
        let estimated = free_terms(problem, stored_terms::<M>());
        let mut free = estimated;
        let (gauge, members) = time_gauge(problem, &free);
        self.normal.time_gauge = members;
        let mut iterations = 0;
        let mut rounds = 0;
        let (termination, cost, mut covariance) = loop {
            hold_at_zero(problem, estimate, &free);
            self.normal.fixed = free.map(TermSet::complement);
            let phase = self.phases(problem, estimate, config, config.warm_start && rounds == 0);
            iterations += phase.iterations;
            // The last phase leaves the system assembled at the estimate under the final loss, unless its last
            // solve eliminated it: solved undamped, that solve's term information serves (only a solve since the
            // last assembly leaves any), taken at the point before a step taken untried or on its cost alone,
            // which moved no term by more than the untried step's sigmas or agreed with the model.
            let information = self.information.take();
            let cost = if self.normal.is_consumed() && information.is_none() {
                self.assemble(problem, estimate, problem.final_loss())
            } else {
                phase.cost
            };
            let covariance = term_covariance(problem, &mut self.normal, information.as_ref(), &free, self.fork);
            let done = phase.termination == Termination::Diverged || rounds == MAX_OBSERVABILITY_ROUNDS;
            if done || free == covariance.observable {
                break (phase.termination, cost, covariance);
            }
            free = hold_one_unobservable(&free, &covariance);
            drop_held_from_gauge(&mut self.normal.time_gauge, &free);
            rounds += 1;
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
            Solver::LevenbergMarquardt,
            termination,
            iterations,
        )
    }

    /// The first (Huber) phase, when the problem has one and the start is not `near_minimum`, then the final
    /// loss.
    fn phases(
        &mut self,
        problem: &Problem<R, S>,
        estimate: &mut Estimate<R, S>,
        config: &LmConfig,
        near_minimum: bool,
    ) -> Phase {
        let mut iterations = 0;
        let mut final_config = *config;
        if let Some(loss) = problem.first_phase_loss().filter(|_| !near_minimum) {
            // The first phase only has to bring the estimate where the final loss tells outliers apart.
            let rough = LmConfig {
                relative_cost_tolerance: FIRST_PHASE_TOLERANCE.max(config.relative_cost_tolerance),
                untried_step_sigmas: FIRST_PHASE_UNTRIED_STEP_SIGMAS.max(config.untried_step_sigmas),
                ..*config
            };
            let phase = self.minimise(problem, estimate, &rough, loss, false);
            iterations += phase.iterations;
            if phase.termination == Termination::Diverged {
                return Phase { iterations, ..phase };
            }
            // The final phase starts where the first left off, at the damping its steps had earned: starting
            // over at the initial damping would hold the least determined directions back again.
            final_config.initial_damping = phase.damping.min(config.initial_damping);
        }
        let phase = self.minimise(problem, estimate, &final_config, problem.final_loss(), near_minimum);
        Phase {
            iterations: iterations + phase.iterations,
            ..phase
        }
    }

    /// Levenberg–Marquardt iterations under `loss`. Leaves `normal` assembled at `estimate` under `loss`, unless
    /// the damping ran away (the stall check solves it), the last solved step promised nothing, or it was taken
    /// untried or on its cost alone; after any of these, `information` holds that solve's term matrix when it
    /// was solved undamped.
    ///
    /// From a start `near_minimum` (a warm start, under the final loss), the first step is tried on its cost
    /// alone, a pass over the plots without an assembly, and taken, ending the phase, when that cost is what the
    /// Gauss–Newton model predicted to within [`MODEL_AGREEMENT`], with the plots it carried across the outlier
    /// cap counted on the side the model kept them: the model is then exact over the step, and the step's end
    /// the minimum of the cost with the plots sorted into inliers and outliers as at its start. Otherwise the
    /// trial is assembled as any other.
    fn minimise(
        &mut self,
        problem: &Problem<R, S>,
        estimate: &mut Estimate<R, S>,
        config: &LmConfig,
        loss: Loss,
        near_minimum: bool,
    ) -> Phase {
        let mut cost = self.assemble(problem, estimate, loss);
        let mut termination = if cost.is_finite() {
            Termination::IterationLimit
        } else {
            Termination::Diverged
        };
        let mut damping = config.initial_damping;
        let mut iterations = 0;
        let mut accepted = false;
        // Whether a step solved undamped was rejected in this phase: the damping's own steps decide from then on,
        // from above the undamped range, since at the same point an undamped or barely damped solve would give
        // much the same step again.
        let mut undamped_rejected = false;
        while termination == Termination::IterationLimit && iterations < config.max_iterations {
            iterations += 1;
            let solved_at = if undamped_rejected {
                damping
            } else {
                solving_damping(damping)
            };
            let undamped = solved_at == 0.0;
            let solved = self.solve_step(problem, solved_at);
            // At the minimum every step is lost to rounding and would be rejected until the damping ran away:
            // an undamped step that promises no decrease worth a trial ends the phase here.
            let unit = problem.sigma_unit();
            let nearly_undamped = solved && damping <= config.initial_damping;
            let predicted = self.normal.predicted_decrease(problem, &self.step);
            if nearly_undamped
                && predicted
                    <= (config.relative_cost_tolerance * cost).max(config.absolute_cost_tolerance * unit * unit)
            {
                termination = Termination::Converged;
                break;
            }
            if solved {
                add_step(&mut self.trial, estimate, &self.step);
            }
            if nearly_undamped && accepted && self.normal.term_step_sigmas() <= config.untried_step_sigmas {
                core::mem::swap(estimate, &mut self.trial);
                // The model's decrease, twice `predicted` (see `predicted_decrease`) for a step this nearly
                // undamped.
                cost -= 2.0 * predicted;
                // Taken on the model's word, the step counts as accepted: the damping falls as after any, and
                // a next phase starts from there.
                damping = after_accepted_step(damping);
                termination = Termination::Converged;
                break;
            }
            if near_minimum && nearly_undamped && !accepted {
                // The model kept every plot on its side of the outlier cap, so the cost it is compared with is
                // the one with those sides kept; the next period sorts the plots again at its start.
                if let Some(excess) = self.cap_sides.excess_of_kept_sides(problem, &self.trial) {
                    let (plots_cost, statistics) = ResidualStatistics::at(problem, &self.trial, self.fork);
                    let trial_cost = plots_cost + self.normal.gauge_cost(&self.trial);
                    let model_error = libm::fabs(cost - (trial_cost + excess) - 2.0 * predicted);
                    if trial_cost < cost && model_error <= MODEL_AGREEMENT * unit * unit {
                        core::mem::swap(estimate, &mut self.trial);
                        self.normal.take_statistics(statistics);
                        cost = trial_cost;
                        termination = Termination::Converged;
                        break;
                    }
                }
            }
            let trial_cost = if solved {
                self.information = None;
                self.normal
                    .assemble_noting(problem, &self.trial, loss, self.fork, &mut self.cap_sides)
            } else {
                f64::INFINITY
            };
            if trial_cost < cost {
                let decrease = cost - trial_cost;
                let term_step_sigmas = self.normal.term_step_sigmas();
                core::mem::swap(estimate, &mut self.trial);
                cost = trial_cost;
                accepted = true;
                damping = after_accepted_step(damping);
                if decrease <= config.relative_cost_tolerance * cost
                    || decrease <= config.absolute_cost_tolerance * unit * unit
                    || term_step_sigmas <= config.term_step_tolerance_sigmas
                {
                    termination = Termination::Converged;
                }
            } else {
                if undamped {
                    undamped_rejected = true;
                    damping = damping.max(NEGLIGIBLE_DAMPING);
                }
                damping *= 8.0;
                self.assemble(problem, estimate, loss);
                if damping > MAX_DAMPING {
                    termination = self.runaway_verdict(problem, config, cost);
                }
            }
        }
        if !cost.is_finite() {
            termination = Termination::Diverged;
        }
        Phase {
            termination,
            iterations,
            cost,
            damping,
        }
    }
}

impl<const R: usize, S: Storage, const M: usize> LevenbergMarquardt<R, S, M> {
    /// Assembles the system at `estimate`; the last solve's term information is then of another system.
    fn assemble(&mut self, problem: &Problem<R, S>, estimate: &Estimate<R, S>, loss: Loss) -> f64 {
        self.information = None;
        self.normal
            .assemble_noting(problem, estimate, loss, self.fork, &mut self.cap_sides)
    }

    /// Solves the assembled system for `self.step` at `damping`, and keeps the reduced term matrix of an undamped
    /// solve as the covariance's information. False when the system is not positive definite.
    fn solve_step(&mut self, problem: &Problem<R, S>, damping: f64) -> bool {
        let information = self.normal.solve(problem, damping, self.fork, &mut self.step);
        let solved = information.is_some();
        self.information = information.filter(|_| damping == 0.0);
        solved
    }

    /// Why the damping ran away, with `normal` assembled at the estimate: converged when even the step at the
    /// initial damping (undamped at 1e-5 or less) promises no decrease beyond rounding, stalled otherwise.
    fn runaway_verdict(&mut self, problem: &Problem<R, S>, config: &LmConfig, cost: f64) -> Termination {
        if !self.solve_step(problem, solving_damping(config.initial_damping)) {
            return Termination::Stalled;
        }
        let predicted = self.normal.predicted_decrease(problem, &self.step);
        if predicted <= STALL_TOLERANCE * cost.max(f64::MIN_POSITIVE) + config.relative_cost_tolerance * cost {
            Termination::Converged
        } else {
            Termination::Stalled
        }
    }
}

/// How one phase of a solve ended.
#[derive(Clone, Copy, Debug)]
struct Phase {
    termination: Termination,
    iterations: usize,
    /// The cost at the estimate it ended at, under its loss.
    cost: f64,
    /// The damping it ended with.
    damping: f64,
}

/// The damping a step at `damping` is solved with: none at or below [`NEGLIGIBLE_DAMPING`].
fn solving_damping(damping: f64) -> f64 {
    if damping <= NEGLIGIBLE_DAMPING {
        0.0
    } else {
        damping
    }
}

/// The damping after an accepted step at `damping`.
fn after_accepted_step(damping: f64) -> f64 {
    (damping / 3.0).max(1e-15)
}

/// `trial = base + step`, over every unknown.
fn add_step<const R: usize, S: Storage>(trial: &mut Estimate<R, S>, base: &Estimate<R, S>, step: &Estimate<R, S>) {
    trial.clone_from(base);
    for (vertex, delta) in trial.vertices.iter_mut().zip(step.vertices.iter()) {
        *vertex += delta;
    }
    for (errors, delta) in trial.radar_errors.iter_mut().zip(step.radar_errors.iter()) {
        for term in Term::ALL {
            *errors.get_mut(term) += delta.get(term);
        }
    }
    for (offset, delta) in trial.altitude_offsets_m.iter_mut().zip(step.altitude_offsets_m.iter()) {
        *offset += delta;
    }
}
