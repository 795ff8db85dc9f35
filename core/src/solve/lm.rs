//! Levenberg–Marquardt on the structured normal equations ([`super::normal`]): one iteration costs
//! O(plots + vertices), without allocation.

use super::normal::NormalEquations;
use super::report::{finish, SolveReport, Solver, Termination};
use super::Estimate;
use crate::problem::{Loss, Problem};

/// Settings of a Levenberg–Marquardt solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LmConfig {
    pub max_iterations: usize,
    /// Converged when an accepted step lowers the cost by less than this fraction of it.
    pub relative_cost_tolerance: f64,
    /// Initial Marquardt damping (relative to the normal matrix's diagonal).
    pub initial_damping: f64,
}

impl Default for LmConfig {
    fn default() -> Self {
        LmConfig {
            max_iterations: 500,
            relative_cost_tolerance: 1e-12,
            initial_damping: 1e-4,
        }
    }
}

/// Relative cost tolerance of the first (Huber) phase of a solve.
const FIRST_PHASE_TOLERANCE: f64 = 1e-6;

/// Damping beyond which no step can lower the cost: the estimate is at the minimum to rounding.
const MAX_DAMPING: f64 = 1e14;

/// Workspace of the solver: normal equations, the step and the trial estimate, all of fixed size.
#[derive(Clone, Debug)]
pub struct LevenbergMarquardt<const R: usize, const T: usize, const V: usize> {
    normal: NormalEquations<R, T, V>,
    step: Estimate<R, T, V>,
    trial: Estimate<R, T, V>,
}

impl<const R: usize, const T: usize, const V: usize> Default for LevenbergMarquardt<R, T, V> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const R: usize, const T: usize, const V: usize> LevenbergMarquardt<R, T, V> {
    pub fn new() -> Self {
        let empty = Estimate {
            vertices: heapless::Vec::new(),
            radar_errors: [Default::default(); R],
            altitude_offsets_m: [0.0; T],
        };
        LevenbergMarquardt {
            normal: NormalEquations::new(),
            step: empty.clone(),
            trial: empty,
        }
    }

    /// Refines `estimate` (from [`Estimate::from_plots`] or a previous solution) to the cost's minimum: first
    /// under the problem's convex first-phase loss (Huber), when it has one, then under its final loss.
    ///
    /// Biases without plots are held fixed. An unobservable bias needs no special case here: the damping keeps
    /// its pivot definite and its gradient is zero, so it stays where it is, and the report marks it.
    pub fn solve<const P: usize>(
        &mut self,
        problem: &Problem<R, T, V, P>,
        estimate: &mut Estimate<R, T, V>,
        config: &LmConfig,
    ) -> SolveReport<R> {
        self.step.clone_from(estimate);
        let plots = problem.plots_per_radar();
        self.normal.fixed_bias = core::array::from_fn(|i| plots[i] == 0);
        let mut iterations = 0;
        let mut termination = Termination::Converged;
        if let Some(loss) = problem.first_phase_loss() {
            // The first phase only has to bring the estimate where the final loss tells outliers apart.
            let rough = LmConfig {
                relative_cost_tolerance: FIRST_PHASE_TOLERANCE.max(config.relative_cost_tolerance),
                ..*config
            };
            let phase = self.minimise(problem, estimate, &rough, loss);
            iterations += phase.iterations;
            termination = phase.termination;
        }
        let mut cost = f64::NAN;
        if termination != Termination::Diverged {
            let phase = self.minimise(problem, estimate, config, problem.final_loss());
            iterations += phase.iterations;
            termination = phase.termination;
            cost = phase.cost;
        }
        if termination == Termination::Diverged {
            cost = self.normal.assemble(problem, estimate, problem.final_loss());
        }
        finish(
            problem,
            estimate,
            &mut self.normal,
            cost,
            Solver::LevenbergMarquardt,
            termination,
            iterations,
        )
    }

    /// Levenberg–Marquardt iterations under `loss`. Leaves `normal` assembled at `estimate` under `loss`.
    fn minimise<const P: usize>(
        &mut self,
        problem: &Problem<R, T, V, P>,
        estimate: &mut Estimate<R, T, V>,
        config: &LmConfig,
        loss: Loss,
    ) -> Phase {
        let mut cost = self.normal.assemble(problem, estimate, loss);
        // Whether `normal` holds the system at `estimate`, not yet consumed by a solve.
        let mut assembled_at_estimate = true;
        let mut termination = if cost.is_finite() {
            Termination::IterationLimit
        } else {
            Termination::Diverged
        };
        let mut damping = config.initial_damping;
        let mut iterations = 0;
        while termination == Termination::IterationLimit && iterations < config.max_iterations {
            iterations += 1;
            let solved = self.normal.solve(problem, damping, &mut self.step);
            let trial_cost = if solved {
                add_step(&mut self.trial, estimate, &self.step);
                self.normal.assemble(problem, &self.trial, loss)
            } else {
                f64::INFINITY
            };
            if trial_cost < cost {
                let decrease = cost - trial_cost;
                core::mem::swap(estimate, &mut self.trial);
                cost = trial_cost;
                assembled_at_estimate = true;
                damping = (damping / 3.0).max(1e-15);
                if decrease <= config.relative_cost_tolerance * cost {
                    termination = Termination::Converged;
                }
            } else {
                damping *= 8.0;
                assembled_at_estimate = false;
                if damping > MAX_DAMPING {
                    termination = Termination::Converged;
                } else {
                    self.normal.assemble(problem, estimate, loss);
                    assembled_at_estimate = true;
                }
            }
        }
        if !cost.is_finite() {
            termination = Termination::Diverged;
        }
        if !assembled_at_estimate {
            cost = self.normal.assemble(problem, estimate, loss);
        }
        Phase {
            termination,
            iterations,
            cost,
        }
    }
}

/// How one phase of a solve ended.
#[derive(Clone, Copy, Debug)]
struct Phase {
    termination: Termination,
    iterations: usize,
    cost: f64,
}

/// `trial = base + step`, over every unknown.
fn add_step<const R: usize, const T: usize, const V: usize>(
    trial: &mut Estimate<R, T, V>,
    base: &Estimate<R, T, V>,
    step: &Estimate<R, T, V>,
) {
    trial.clone_from(base);
    for (vertex, delta) in trial.vertices.iter_mut().zip(step.vertices.iter()) {
        *vertex += delta;
    }
    for (errors, delta) in trial.radar_errors.iter_mut().zip(step.radar_errors.iter()) {
        errors.azimuth_bias_rad += delta.azimuth_bias_rad;
    }
    for (offset, delta) in trial.altitude_offsets_m.iter_mut().zip(step.altitude_offsets_m.iter()) {
        *offset += delta;
    }
}
