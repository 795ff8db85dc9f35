//! What a solve returns: per radar every error term, its uncertainty and its status, and how the solve ended.

use core::ops::Range;

use heapless::Vec;

use super::fork::{halves, Fork, Halves, Span};
use super::normal::{global_index, observable_covariance, NormalEquations, TermCovariance, TermMatrix};
use super::{Estimate, SegmentHeights, TrackPoint};
use crate::math::{atan2, wrap_pi};
use crate::problem::{norm, Problem, TrackedPlot, Weighting};
use crate::radar::SensorKind;
use crate::radar::{Term, TermSet, TERMS};
use crate::residual::{Components, ResidualValues};
use crate::storage::Storage;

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
    /// The damping grew without bound before the cost converged: no step lowers the cost, but the gradient is
    /// not small either (a bad start, or a model that does not fit the data).
    Stalled,
    /// No radar's terms can be determined from these data (the tracks were still fitted).
    Unobservable,
}

impl Termination {
    pub fn was_successful(&self) -> bool {
        matches!(self, Termination::Converged)
    }
}

/// Which convention fixes the time-stamp biases. Shifting every radar's time stamps by the same amount shifts
/// every track in time and changes no residual, so without an absolute clock only their differences are
/// observable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum TimeBiasGauge {
    /// No radar's time bias is estimated.
    NotEstimated,
    /// The estimated time biases sum to zero: each is relative to the mean clock of those radars.
    MeanZero,
    /// A radar whose time bias is held (a reference radar) sets the clock; the others are relative to it.
    Reference,
}

/// Whether a radar's errors could be determined.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum BiasStatus {
    /// At least one of its estimated terms is determined.
    Ok,
    /// It has plots, but none of its terms is tied down by other radars' plots (one radar alone, no overlap, or
    /// a degenerate geometry).
    Unobservable,
    /// No plot of this radar is in the problem.
    NoData,
    /// A reference radar: none of its terms is estimated, its errors are held at zero.
    Reference,
}

/// One radar's result.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct RadarEstimate {
    pub status: BiasStatus,
    /// Value of each term ([`Term::index`]; angles in rad): `Some` for the estimated, observable terms only.
    pub terms: [Option<f64>; TERMS],
    /// 1-sigma of each term: the marginal covariance, scaled by the residual variance where that exceeds 1.
    pub sigmas: [Option<f64>; TERMS],
    /// The terms that were to be estimated (configured, and the radar has plots).
    pub estimated: TermSet,
    /// Estimated terms that this geometry cannot separate from the others: held at zero, no value.
    pub unobservable: TermSet,
    pub plots: usize,
    /// Plots beyond the outlier threshold at the solution (they do not pull, and are left out of the
    /// statistics here).
    pub outliers: usize,
    /// RMS of the inliers' range residuals (m) and azimuth residuals (rad) after every correction.
    pub range_residual_rms_m: f64,
    pub azimuth_residual_rms_rad: f64,
}

impl RadarEstimate {
    pub fn term(&self, term: Term) -> Option<f64> {
        self.terms[term.index()]
    }

    pub fn sigma(&self, term: Term) -> Option<f64> {
        self.sigmas[term.index()]
    }

    /// `measured - true` constant azimuth error (rad).
    pub fn azimuth_bias_rad(&self) -> Option<f64> {
        self.term(Term::AzimuthBias)
    }

    pub fn azimuth_bias_sigma_rad(&self) -> Option<f64> {
        self.sigma(Term::AzimuthBias)
    }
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
    pub time_bias_gauge: TimeBiasGauge,
    pub radars: Vec<RadarEstimate, R>,
}

/// The terms each radar is to have estimated: its configured terms among `stored` (those the workspace holds
/// columns for) if it has plots, none otherwise.
pub(crate) fn free_terms<const R: usize, S: Storage>(problem: &Problem<R, S>, stored: TermSet) -> [TermSet; R] {
    let plots = problem.plots_per_radar();
    core::array::from_fn(|r| match problem.radars().get(r) {
        Some(radar) if plots[r] > 0 => radar.radar.terms.intersection(stored),
        _ => TermSet::NONE,
    })
}

/// The terms still free after one more round of holding unobservable terms: per radar with a free term the
/// solution shows unobservable, only one term is held, the lowest in [`HOLD_ORDER`] of the unobservable terms and
/// those collinear with them ([`TermCovariance::collinear`]). Unobservable terms usually come in collinear groups
/// (range bias and gain at a single range, azimuth bias and eccentricity over a narrow sector, azimuth and time
/// bias on a circle round the radar); holding one of the group often makes the rest observable, and holding them
/// all would throw away what the data do determine (the group's combination) and let it leak into the other
/// terms. Which member the test flags is an accident of the data: holding the azimuth bias because it alone
/// fell below the threshold would leave the eccentricity to absorb it, confidently wrong.
pub(crate) fn hold_one_unobservable<const R: usize>(
    free: &[TermSet; R],
    covariance: &TermCovariance<R>,
) -> [TermSet; R] {
    core::array::from_fn(|r| {
        if free[r].without(covariance.observable[r]).is_empty() {
            return free[r];
        }
        let group = covariance.collinear[r].intersection(free[r]);
        match HOLD_ORDER.iter().find(|term| group.contains(**term)) {
            Some(term) => {
                let mut kept = free[r];
                kept.remove(*term);
                kept
            }
            None => free[r],
        }
    })
}

/// Which unobservable term of a group to hold first: the one an engineer would trust least to be there.
const HOLD_ORDER: [Term; TERMS] = [
    Term::RangeGain,
    Term::TimeBias,
    Term::EccentricityCos,
    Term::EccentricitySin,
    Term::RangeBias,
    Term::AzimuthBias,
];

/// The time gauge of a problem whose radars estimate `free` terms, and the radars whose time biases it ties.
pub(crate) fn time_gauge<const R: usize, S: Storage>(
    problem: &Problem<R, S>,
    free: &[TermSet; R],
) -> (TimeBiasGauge, Option<[bool; R]>) {
    let plots = problem.plots_per_radar();
    let with_data = |r: usize| r < problem.radars().len() && plots[r] > 0;
    let estimating: [bool; R] = core::array::from_fn(|r| with_data(r) && free[r].contains(Term::TimeBias));
    if !estimating.iter().any(|e| *e) {
        return (TimeBiasGauge::NotEstimated, None);
    }
    if (0..R).any(|r| with_data(r) && !free[r].contains(Term::TimeBias)) {
        return (TimeBiasGauge::Reference, None);
    }
    (TimeBiasGauge::MeanZero, Some(estimating))
}

/// The covariance of the free terms at the solution, and which of them the data determine: from `information`
/// (the terms' information there, when the caller has it) or else from the system `normal` holds (assembled at
/// the solution).
pub(crate) fn term_covariance<const R: usize, S: Storage, const M: usize>(
    problem: &Problem<R, S>,
    normal: &mut NormalEquations<R, S, M>,
    information: Option<&TermMatrix<R>>,
    free: &[TermSet; R],
    fork: &dyn Fork,
) -> TermCovariance<R> {
    let raw = normal.raw_term_diagonal();
    if let Some(information) = information {
        return observable_covariance(information, &raw, free);
    }
    match normal.reduce(problem, 0.0, fork) {
        Some(reduced) => observable_covariance(&reduced.terms, &raw, free),
        None => observable_covariance(&super::normal::TermMatrix::zeros(), &raw, &[TermSet::NONE; R]),
    }
}

/// The 1-sigma size a term may have when the data cannot determine it ([`Term::index`] order; angles in rad):
/// what radars are seen to carry (azimuth biases of tenths of a degree, eccentricities of 0.02-0.06 degrees,
/// range biases of 20-100 m, gains of 1-5e-4, time-stamp biases of 20-150 ms).
pub const HELD_TERM_SIGMA: [f64; TERMS] = [
    0.2 * core::f64::consts::PI / 180.0,
    0.05 * core::f64::consts::PI / 180.0,
    0.05 * core::f64::consts::PI / 180.0,
    50.0,
    3e-4,
    0.1,
];

/// Widens `covariance` by what the terms held for want of data may hide (a consider covariance, as orbit
/// determination carries unestimated parameters): a held term is not known to be zero, it is only not
/// determined, and the terms correlated with it absorb whatever value it has. With `S` the information over
/// every `estimated` term at `estimate`, the estimate of the determined terms moves by `-K x` for a held value
/// `x`, `K = C S_oh` (`C` their covariance), so `C + K diag(HELD_TERM_SIGMA^2) K^T` is their covariance whatever
/// the held terms are. One more assembly and elimination, only when some term was held.
pub(crate) fn consider_held_terms<const R: usize, S: Storage, const M: usize>(
    problem: &Problem<R, S>,
    normal: &mut NormalEquations<R, S, M>,
    estimate: &Estimate<R, S>,
    estimated: &[TermSet; R],
    covariance: &mut TermCovariance<R>,
    fork: &dyn Fork,
) {
    let held: [TermSet; R] = core::array::from_fn(|r| estimated[r].without(covariance.observable[r]));
    if held.iter().all(|set| set.is_empty()) || covariance.observable.iter().all(|set| set.is_empty()) {
        return;
    }
    let fixed = normal.fixed;
    normal.fixed = estimated.map(TermSet::complement);
    normal.assemble(problem, estimate, problem.final_loss(), fork);
    let reduced = normal.reduce(problem, 0.0, fork);
    normal.fixed = fixed;
    let Some(reduced) = reduced else {
        return;
    };
    let size = TermMatrix::<R>::SIZE;
    let information = reduced.terms.flat();
    let mut indices = [[0; TERMS]; R];
    let mut count = 0;
    for r in 0..R {
        for term in covariance.observable[r].iter() {
            indices.as_flattened_mut()[count] = global_index(r, term);
            count += 1;
        }
    }
    let determined = &indices.as_flattened()[..count];
    // K comes from the covariance before any held term widened it: each held term is a source of its own.
    let before = covariance.covariance;
    let c0 = before.flat();
    let c = covariance.covariance.flat_mut();
    for (r, terms) in held.iter().enumerate() {
        for term in terms.iter() {
            let h = global_index(r, term);
            // The held term's column of K = C S_oh, over the determined terms.
            let mut column = [[0.0; TERMS]; R];
            let k = column.as_flattened_mut();
            for &i in determined {
                k[i] = determined
                    .iter()
                    .map(|&j| c0[i * size + j] * information[j * size + h])
                    .sum();
            }
            let variance = HELD_TERM_SIGMA[term.index()] * HELD_TERM_SIGMA[term.index()];
            for &i in determined {
                for &j in determined {
                    c[i * size + j] += k[i] * k[j] * variance;
                }
            }
        }
    }
}

/// What the report says of the residuals at an estimate, gathered by each assembly of the normal equations
/// (the report takes its last one's): statistics over the inliers, the plots within the final loss's outlier
/// threshold (all of them without a robust loss). Outliers, which do not pull in the solve, would otherwise
/// inflate the residual variance and so every sigma.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct ResidualStatistics<const R: usize> {
    /// Residual components of the inliers.
    residual_count: usize,
    /// Their sum of squares.
    inlier_squares: f64,
    /// The vertices' height priors' cost.
    prior_cost: f64,
    outliers: [usize; R],
    /// Per radar, the inliers' squared range errors (m^2) and azimuth errors (rad^2).
    range_squares: [f64; R],
    azimuth_squares: [f64; R],
}

impl<const R: usize> ResidualStatistics<R> {
    pub(crate) const ZERO: Self = ResidualStatistics {
        residual_count: 0,
        inlier_squares: 0.0,
        prior_cost: 0.0,
        outliers: [0; R],
        range_squares: [0.0; R],
        azimuth_squares: [0.0; R],
    };

    /// Counts one plot, whose residual at track point `point` has the component `values` and the squared norm
    /// `squared`, and is an `outlier` under the final loss (its weight there below one) or not.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn add_plot<S: Storage>(
        &mut self,
        problem: &Problem<R, S>,
        estimate: &Estimate<R, S>,
        tracked: &TrackedPlot,
        point: &TrackPoint,
        values: &[f64; 3],
        squared: f64,
        outlier: bool,
    ) {
        let radar_index = usize::from(tracked.radar);
        if outlier {
            self.outliers[radar_index] += 1;
            return;
        }
        let radar = &problem.radars()[radar_index];
        let (range_error, azimuth_error) = match (radar.radar.kind, problem.config().weighting) {
            // The residual's first two components are these errors over their sigmas.
            (SensorKind::Radar, Weighting::MaximumLikelihood) => (
                values[0] * radar.radar.range_sigma_m,
                values[1] * radar.radar.azimuth_sigma_rad,
            ),
            _ => {
                let errors = &estimate.radar_errors[radar_index];
                let local = radar.local(&point.position);
                let theta = atan2(local.x, local.y);
                (
                    errors.measured_range_m(norm(&local)) - tracked.range_m,
                    wrap_pi(theta + errors.azimuth_error_rad(theta) - tracked.azimuth_rad),
                )
            }
        };
        self.range_squares[radar_index] += range_error * range_error;
        self.azimuth_squares[radar_index] += azimuth_error * azimuth_error;
        self.inlier_squares += squared;
        self.residual_count += 2 + usize::from(tracked.altitude().is_some());
    }

    pub(crate) fn add_prior(&mut self, cost: f64) {
        self.prior_cost += cost;
    }

    /// Adds what `other` counted (another span of the same estimate's tracks).
    pub(crate) fn add(&mut self, other: &Self) {
        self.residual_count += other.residual_count;
        self.inlier_squares += other.inlier_squares;
        self.prior_cost += other.prior_cost;
        for r in 0..R {
            self.outliers[r] += other.outliers[r];
            self.range_squares[r] += other.range_squares[r];
            self.azimuth_squares[r] += other.azimuth_squares[r];
        }
    }

    /// The cost at `estimate` under the final loss, with the height priors (without the time gauge's
    /// pseudo-observation), and the statistics there: one pass over the plots, without derivatives, in the two
    /// halves of the problem as `fork` runs them.
    pub(crate) fn at<S: Storage>(problem: &Problem<R, S>, estimate: &Estimate<R, S>, fork: &dyn Fork) -> (f64, Self) {
        Self::at_divided(problem, estimate, fork, &halves(problem))
    }

    /// [`Self::at`] over the halves `halves`.
    pub(crate) fn at_divided<S: Storage>(
        problem: &Problem<R, S>,
        estimate: &Estimate<R, S>,
        fork: &dyn Fork,
        halves: &Halves,
    ) -> (f64, Self) {
        let fork = halves.fork(fork);
        let [first_window, second_window] = halves.windows(problem, estimate);
        let [first_span, second_span] = &halves.spans;
        let mut halves = [
            (first_span, first_window, 0.0, Self::ZERO),
            (second_span, second_window, 0.0, Self::ZERO),
        ];
        let [first, second] = &mut halves;
        fork.join(&mut || Self::add_span(problem, estimate, first), &mut || {
            Self::add_span(problem, estimate, second)
        });
        let mut statistics = Self::ZERO;
        let mut cost = 0.0;
        for (_, _, half_cost, half_statistics) in &halves {
            cost += half_cost;
            statistics.add(half_statistics);
        }
        (cost, statistics)
    }

    /// Adds the cost and statistics at `estimate` of the plots of `span`'s segments among those of `window`,
    /// and of the height priors of its vertices.
    fn add_span<S: Storage>(
        problem: &Problem<R, S>,
        estimate: &Estimate<R, S>,
        (span, window, cost, statistics): &mut (&Span, Range<usize>, f64, Self),
    ) {
        let mut heights = SegmentHeights::new();
        for tracked in &problem.plots()[window.clone()] {
            let point = estimate.track_point(problem, tracked);
            if !span.segments.contains(&point.vertex) {
                continue;
            }
            let mut residual = ResidualValues::empty();
            problem.chord_residual(estimate, tracked, &point, &mut heights, &mut residual);
            let squared = residual.squared_norm();
            let (plot_cost, weight) = problem.final_loss().scaled(problem.plot_scale(tracked)).apply(squared);
            *cost += plot_cost;
            statistics.add_plot(
                problem,
                estimate,
                tracked,
                &point,
                &residual.values,
                squared,
                weight < 1.0,
            );
        }
        let prior = problem.height_prior_cost_of(estimate, span);
        statistics.add_prior(prior);
        *cost += prior;
    }
}

/// Builds the report at the solver's final estimate from `covariance` ([`term_covariance`] of the system
/// assembled there), the `statistics` of its last assembly and the `cost` there: covariance from the normal
/// matrix, scaled by the residual variance where that exceeds 1, and residual statistics per radar. The last
/// assembly is at the final estimate, or one untried step before it (a step of at most
/// [`super::lm::LmConfig::untried_step_sigmas`]), whose effect on the residuals is of second order: a pass of its
/// own over every plot cost as much as an assembly. `estimated` are the terms that were to be estimated (those
/// the covariance does not find observable were held at zero), `gauge` the time gauge.
#[allow(clippy::too_many_arguments)]
pub(crate) fn finish<const R: usize, S: Storage>(
    problem: &Problem<R, S>,
    estimate: &Estimate<R, S>,
    covariance: TermCovariance<R>,
    statistics: &ResidualStatistics<R>,
    estimated: &[TermSet; R],
    gauge: TimeBiasGauge,
    cost: f64,
    solver: Solver,
    termination: Termination,
    iterations: usize,
) -> SolveReport<R> {
    let plots_per_radar = problem.plots_per_radar();
    let TermCovariance {
        covariance, observable, ..
    } = covariance;

    let ResidualStatistics {
        residual_count,
        inlier_squares,
        prior_cost,
        outliers,
        range_squares,
        azimuth_squares,
    } = *statistics;
    let offsets = problem.tracks().iter().filter(|t| t.has_pressure_altitude).count();
    let observable_terms: usize = observable.iter().map(|set| set.iter().count()).sum();
    let gauge_constraints = usize::from(gauge == TimeBiasGauge::MeanZero);
    let unknowns = 3 * problem.vertex_count() + offsets + observable_terms;
    // The height priors add one pseudo-residual per vertex, the time gauge one.
    let degrees_of_freedom = (residual_count + problem.vertex_count() + gauge_constraints)
        .saturating_sub(unknowns)
        .max(1);
    let residual_variance = (inlier_squares + prior_cost) / degrees_of_freedom as f64;
    // Data noisier than their sigmas say (variance above 1) widen the uncertainty; quieter data do not narrow it
    // below what the sigmas give, since a small variance usually means one conservative sigma (Mode C, say)
    // rather than better estimates.
    let variance_scale = residual_variance.max(1.0);

    let mut radars = Vec::new();
    for i in 0..problem.radars().len() {
        let count = plots_per_radar[i];
        let configured = problem.radars()[i].radar.terms;
        let status = if count == 0 {
            BiasStatus::NoData
        } else if configured.is_empty() {
            BiasStatus::Reference
        } else if observable[i].is_empty() {
            BiasStatus::Unobservable
        } else {
            BiasStatus::Ok
        };
        let inliers = count - outliers[i];
        let mean = |sum: f64| {
            if inliers > 0 {
                libm::sqrt(sum / inliers as f64)
            } else {
                0.0
            }
        };
        let observable_here = |term: Term| observable[i].contains(term);
        let _ = radars.push(RadarEstimate {
            status,
            terms: Term::ALL.map(|term| observable_here(term).then(|| estimate.radar_errors[i].get(term))),
            sigmas: Term::ALL.map(|term| {
                let g = global_index(i, term);
                observable_here(term).then(|| libm::sqrt(covariance.get(g, g) * variance_scale))
            }),
            estimated: estimated[i],
            unobservable: estimated[i].without(observable[i]),
            plots: count,
            outliers: outliers[i],
            range_residual_rms_m: mean(range_squares[i]),
            azimuth_residual_rms_rad: mean(azimuth_squares[i]),
        });
    }
    let termination = if termination == Termination::Converged && observable_terms == 0 {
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
        time_bias_gauge: gauge,
        radars,
    }
}
