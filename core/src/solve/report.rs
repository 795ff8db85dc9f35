//! What a solve returns: per radar the bias, its uncertainty and its status, and how the solve ended.

use heapless::Vec;

use super::normal::{observable_covariance, NormalEquations};
use super::Estimate;
use crate::math::{atan2, wrap_pi};
use crate::problem::{norm, Problem};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Solver {
    LevenbergMarquardt,
    HookeJeeves,
}

/// Why a solver stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Termination {
    /// The cost stopped decreasing to within the tolerance.
    Converged,
    /// The iteration (or sweep) budget ran out first.
    IterationLimit,
    /// The cost or the estimate became non-finite.
    Diverged,
    /// No radar's bias can be determined from these data (the tracks were still fitted).
    Unobservable,
}

impl Termination {
    pub fn was_successful(&self) -> bool {
        matches!(self, Termination::Converged)
    }
}

/// Whether a radar's bias could be determined.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum BiasStatus {
    Ok,
    /// It has plots, but none that another radar's plots tie down (one radar alone, no overlap, or a
    /// degenerate geometry).
    Unobservable,
    /// No plot of this radar is in the problem.
    NoData,
}

/// One radar's result.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct RadarEstimate {
    pub status: BiasStatus,
    /// `measured - true` azimuth (rad); `None` unless `status` is `Ok`.
    pub azimuth_bias_rad: Option<f64>,
    /// 1-sigma of the bias (rad): the marginal covariance, scaled by the residual variance where that exceeds 1.
    pub azimuth_bias_sigma_rad: Option<f64>,
    pub plots: usize,
    /// Plots beyond the Huber threshold at the solution (down-weighted, left out of the statistics here).
    pub outliers: usize,
    /// RMS of the inliers' range residuals (m) and azimuth residuals after bias correction (rad).
    pub range_residual_rms_m: f64,
    pub azimuth_residual_rms_rad: f64,
}

/// The outcome of one solve.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SolveReport<const R: usize> {
    pub solver: Solver,
    pub termination: Termination,
    pub iterations: usize,
    pub cost: f64,
    /// Inliers' squared residuals over their degrees of freedom; about 1 when the maximum-likelihood sigmas are
    /// right.
    pub residual_variance: f64,
    pub plots: usize,
    pub unknowns: usize,
    pub radars: Vec<RadarEstimate, R>,
}

/// Builds the report at the solver's final estimate from `normal`, which must hold the system assembled there,
/// and the `cost` there: covariance from the normal matrix, scaled by the residual variance where that exceeds 1,
/// and residual statistics per radar.
pub(crate) fn finish<const R: usize, const T: usize, const V: usize, const P: usize>(
    problem: &Problem<R, T, V, P>,
    estimate: &Estimate<R, T, V>,
    normal: &mut NormalEquations<R, T, V>,
    cost: f64,
    solver: Solver,
    termination: Termination,
    iterations: usize,
) -> SolveReport<R> {
    let raw = normal.raw_bias_diagonal();
    let plots_per_radar = problem.plots_per_radar();
    let has_data: [bool; R] = core::array::from_fn(|i| i < problem.radars().len() && plots_per_radar[i] > 0);
    let (covariance, observable) = match normal.reduce(problem, 0.0) {
        Some(reduced) => observable_covariance(&reduced.bias, &raw, &has_data),
        None => (nalgebra::SMatrix::zeros(), [false; R]),
    };

    // Statistics over the inliers: plots within the Huber threshold (all of them without a robust loss).
    // Outliers, down-weighted in the solve, would otherwise inflate the residual variance and so every sigma.
    let mut residual_count = 0;
    let mut inlier_squares = 0.0;
    let mut outliers = [0; R];
    let mut range_squares = [0.0; R];
    let mut azimuth_squares = [0.0; R];
    for tracked in problem.plots() {
        let radar_index = usize::from(tracked.plot.radar);
        let radar = &problem.radars()[radar_index];
        let point = estimate.point_at(tracked);
        let bias = estimate.radar_errors[radar_index].azimuth_bias_rad;
        let offset = estimate.altitude_offsets_m[usize::from(tracked.track)];
        let squared = problem.residual(tracked, &point, bias, offset).squared_norm();
        if problem.final_loss().apply(squared).1 < 1.0 {
            outliers[radar_index] += 1;
            continue;
        }
        let local = radar.local(&point);
        let range_error = norm(&local) - tracked.plot.range_m;
        let azimuth_error = wrap_pi(atan2(local.x, local.y) - (tracked.plot.azimuth_rad - bias));
        range_squares[radar_index] += range_error * range_error;
        azimuth_squares[radar_index] += azimuth_error * azimuth_error;
        inlier_squares += squared;
        residual_count += 2 + usize::from(tracked.plot.altitude.is_some());
    }
    let mut prior_cost = 0.0;
    for (t, track) in problem.tracks().iter().enumerate() {
        for k in track.vertices() {
            prior_cost += problem.vertex_prior_cost(t, &estimate.vertices[k]);
        }
    }
    let offsets = problem.tracks().iter().filter(|t| t.has_pressure_altitude).count();
    let unknowns = 3 * problem.vertex_count() + offsets + observable.iter().filter(|o| **o).count();
    // The height priors add one pseudo-residual per vertex.
    let degrees_of_freedom = (residual_count + problem.vertex_count())
        .saturating_sub(unknowns)
        .max(1);
    let residual_variance = (inlier_squares + prior_cost) / degrees_of_freedom as f64;
    // Data noisier than their sigmas say (variance above 1) widen the uncertainty; quieter data do not narrow it
    // below what the sigmas give, since a small variance usually means one conservative sigma (Mode C, say)
    // rather than better biases.
    let variance_scale = residual_variance.max(1.0);

    let mut radars = Vec::new();
    for i in 0..problem.radars().len() {
        let count = plots_per_radar[i];
        let status = if count == 0 {
            BiasStatus::NoData
        } else if observable[i] {
            BiasStatus::Ok
        } else {
            BiasStatus::Unobservable
        };
        let ok = status == BiasStatus::Ok;
        let inliers = count - outliers[i];
        let mean = |sum: f64| {
            if inliers > 0 {
                libm::sqrt(sum / inliers as f64)
            } else {
                0.0
            }
        };
        let _ = radars.push(RadarEstimate {
            status,
            azimuth_bias_rad: ok.then(|| estimate.radar_errors[i].azimuth_bias_rad),
            azimuth_bias_sigma_rad: ok.then(|| libm::sqrt(covariance[(i, i)] * variance_scale)),
            plots: count,
            outliers: outliers[i],
            range_residual_rms_m: mean(range_squares[i]),
            azimuth_residual_rms_rad: mean(azimuth_squares[i]),
        });
    }
    let termination = if termination == Termination::Converged && !observable.iter().any(|o| *o) {
        Termination::Unobservable
    } else {
        termination
    };
    SolveReport {
        solver,
        termination,
        iterations,
        cost,
        residual_variance,
        plots: problem.plots().len(),
        unknowns,
        radars,
    }
}
