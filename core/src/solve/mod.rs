//! Solvers: the estimate being refined, the cost they minimise, and their shared report.
//!
//! The unknowns are every track vertex (3 coordinates in the system frame), each radar's error terms
//! ([`crate::radar`]) and, for each track with Mode C plots, the offset between pressure altitude and height. The cost is the sum of
//! squared plot residuals ([`crate::residual`]) plus a weak height prior per vertex
//! ([`crate::problem::HEIGHT_PRIOR_SIGMA_M`]).

pub mod fork;
pub mod hooke_jeeves;
pub mod lm;
mod normal;
pub mod report;

use crate::math::{cos, sin, wrap_pi};
use crate::residual::{Components, PointSeen};
use nalgebra::Vector3;

use crate::plot::Altitude;
use crate::problem::{
    norm, ChordHeights, Loss, Problem, TrackedPlot, Weighting, HEIGHT_PRIOR_SIGMA_M, MAX_INTERPOLATED_CHORD_M,
};
use crate::radar::{RadarErrors, SensorKind, Term, TermSet};
use crate::storage::{Buffer, Storage};

pub use fork::{Fork, InTurn};
pub use normal::stored_terms;
pub use report::{BiasStatus, RadarEstimate, SolveReport, Solver, Termination, TimeBiasGauge};

/// Values of every unknown: track vertices (system frame), radar errors, and per-track altitude offsets.
#[derive(Debug)]
pub struct Estimate<const R: usize, S: Storage> {
    pub vertices: S::Vertices<Vector3<f64>>,
    pub radar_errors: [RadarErrors; R],
    /// Height minus pressure altitude, per track (m); zero for tracks without Mode C.
    pub altitude_offsets_m: S::Tracks<f64>,
}

// By hand for `clone_from`, which the solvers call every step: growable buffers then keep their allocations.
impl<const R: usize, S: Storage> Clone for Estimate<R, S> {
    fn clone(&self) -> Self {
        Estimate {
            vertices: self.vertices.clone(),
            radar_errors: self.radar_errors,
            altitude_offsets_m: self.altitude_offsets_m.clone(),
        }
    }

    fn clone_from(&mut self, source: &Self) {
        self.vertices.clone_from(&source.vertices);
        self.radar_errors = source.radar_errors;
        self.altitude_offsets_m.clone_from(&source.altitude_offsets_m);
    }
}

impl<const R: usize, S: Storage> PartialEq for Estimate<R, S> {
    fn eq(&self, other: &Self) -> bool {
        self.vertices[..] == other.vertices[..]
            && self.radar_errors == other.radar_errors
            && self.altitude_offsets_m[..] == other.altitude_offsets_m[..]
    }
}

impl<const R: usize, S: Storage> Estimate<R, S> {
    /// A first estimate from the plots alone: no bias, no offset, and each track the polyline (on its vertex
    /// times) nearest, in least squares, to the positions its plots give (Mode C, or the track's prior height,
    /// fixes their elevation).
    pub fn from_plots(problem: &Problem<R, S>) -> Self {
        Self::from_corrected_plots(problem, &[RadarErrors::default(); R], &[], &[])
    }

    /// As [`Estimate::from_plots`], with each plot first corrected for its radar's range and azimuth errors
    /// (`radar_errors`) and each Mode C height for its track's altitude offset (`altitude_offsets_m`, per track;
    /// zero for tracks beyond the slice), both from an earlier solve: they start there too, and the vertices start
    /// where the corrected plots put them, so that a warm-started solve begins near its minimum on the segments
    /// the earlier one did not have.
    ///
    /// Vertex `k` with `known_vertices[k]` set takes that position (an earlier solution's), and the others are
    /// fitted with it held: a plot between two known vertices is not even placed, so a warm start pays the
    /// geometry of its new plots only.
    pub fn from_corrected_plots(
        problem: &Problem<R, S>,
        radar_errors: &[RadarErrors; R],
        altitude_offsets_m: &[f64],
        known_vertices: &[Option<Vector3<f64>>],
    ) -> Self {
        let known = |k: usize| known_vertices.get(k).copied().flatten();
        // Per track, the normal equations of the polyline fit: tridiagonal in the vertices (a plot pulls the two
        // ends of its segment with weights 1 - w and w), one right-hand side per coordinate.
        let mut diagonal = S::Vertices::<f64>::default();
        let mut upper = S::Vertices::<f64>::default();
        let mut vertices = S::Vertices::<Vector3<f64>>::default();
        // Cannot fail: the problem's own vertices fit the same storage.
        let _ = diagonal.resize(problem.vertex_count(), 0.0);
        let _ = upper.resize(problem.vertex_count(), 0.0);
        let _ = vertices.resize(problem.vertex_count(), Vector3::zeros());
        let mut offsets = S::Tracks::<f64>::default();
        let _ = offsets.resize(problem.tracks().len(), 0.0);
        for (offset, given) in offsets.iter_mut().zip(altitude_offsets_m) {
            *offset = *given;
        }
        for tracked in problem.plots() {
            let (k, weight) = problem.locate(tracked, 0.0);
            let (start, end) = (known(k), known(k + 1));
            if start.is_some() && end.is_some() {
                continue;
            }
            let radar = &problem.radars()[usize::from(tracked.radar)];
            let offset = offsets[usize::from(tracked.track)];
            let elevation = match tracked.altitude() {
                Some(Altitude::Pressure { metres }) if offset != 0.0 => {
                    radar.elevation_for_height(tracked.range_m, metres + offset)
                }
                Some(_) => f64::from(tracked.elevation_rad),
                None => {
                    let track = &problem.tracks()[usize::from(tracked.track)];
                    radar.elevation_for_height(tracked.range_m, track.prior_height_m)
                }
            };
            let errors = &radar_errors[usize::from(tracked.radar)];
            let position = radar.system_from_polar(
                errors.corrected_range_m(tracked.range_m),
                errors.corrected_azimuth_rad(tracked.azimuth_rad),
                elevation,
            );
            let before = 1.0 - weight;
            // A known end is no unknown: its part of the plot's position moves to the other end's right-hand
            // side, and the coupling between the two goes with it.
            match (start, end) {
                (Some(start), _) => {
                    diagonal[k + 1] += weight * weight;
                    vertices[k + 1] += (position - start * before) * weight;
                }
                (_, Some(end)) => {
                    diagonal[k] += before * before;
                    vertices[k] += (position - end * weight) * before;
                }
                (None, None) => {
                    diagonal[k] += before * before;
                    diagonal[k + 1] += weight * weight;
                    upper[k] += before * weight;
                    vertices[k] += position * before;
                    vertices[k + 1] += position * weight;
                }
            }
        }
        for (k, known) in known_vertices.iter().enumerate().take(problem.vertex_count()) {
            if let Some(position) = known {
                // The equation `x_k = position`, uncoupled: the sweep below carries it through unchanged.
                diagonal[k] = 1.0;
                vertices[k] = *position;
            }
        }
        for track in problem.tracks() {
            // Thomas's algorithm: forward elimination (`upper` becomes the eliminated coupling to the next vertex,
            // `vertices` the eliminated right-hand side), then back substitution.
            let (first, last) = (track.first_vertex, track.first_vertex + track.vertex_count - 1);
            let mut coupling_to_previous = 0.0;
            for k in first..=last {
                let (eliminated, carried) = match k > first {
                    true => (upper[k - 1], vertices[k - 1]),
                    false => (0.0, Vector3::zeros()),
                };
                let pivot = diagonal[k] - coupling_to_previous * eliminated;
                // A vertex only plots at weight zero touch (possible at a segment end) is coupled to nothing; it
                // takes its neighbour's place below.
                let pivot = if pivot > 0.0 { pivot } else { 1.0 };
                vertices[k] = (vertices[k] - carried * coupling_to_previous) / pivot;
                coupling_to_previous = upper[k];
                upper[k] /= pivot;
            }
            for k in (first..last).rev() {
                let next = vertices[k + 1];
                vertices[k] -= next * upper[k];
            }
            for k in track.vertices() {
                if diagonal[k] == 0.0 {
                    let neighbour = if k > first { k - 1 } else { k + 1 };
                    vertices[k] = vertices[neighbour];
                }
            }
        }
        Estimate {
            vertices,
            radar_errors: *radar_errors,
            altitude_offsets_m: offsets,
        }
    }

    /// The largest magnitude of a radar's time bias (s): how far a plot can move from its time stamp.
    pub(crate) fn largest_time_bias_s(&self) -> f64 {
        self.radar_errors
            .iter()
            .map(|errors| libm::fabs(errors.time_bias_s))
            .fold(0.0, f64::max)
    }

    /// The track point at a plot's time, corrected by its radar's time bias in this estimate. Inlined into the
    /// passes over the plots, which call it once a plot: the call returned the point through memory.
    #[inline(always)]
    pub fn track_point(&self, problem: &Problem<R, S>, tracked: &TrackedPlot) -> TrackPoint {
        let time_bias = self.radar_errors[usize::from(tracked.radar)].time_bias_s;
        let (vertex, weight) = problem.locate(tracked, time_bias);
        let (start, end) = (self.vertices[vertex], self.vertices[vertex + 1]);
        let times = problem.vertex_times();
        TrackPoint {
            vertex,
            weight,
            position: start * (1.0 - weight) + end * weight,
            velocity: (end - start) / (times[vertex + 1] - times[vertex]),
        }
    }
}

/// Brings every azimuth bias into (-pi, pi]. The residuals see azimuths modulo a turn, so a bias whole turns
/// away costs the same, and a solve can end there: on one aircraft seen over a narrow sector the bias and the
/// eccentricity first absorb each other, then the eccentricity is held as unobservable and the bias settles on
/// the equivalent of its value nearest where it had wandered (seen on the day's lone aircraft: -7 560 degrees).
pub(crate) fn wrap_azimuth_biases<const R: usize, S: Storage>(estimate: &mut Estimate<R, S>) {
    for errors in estimate.radar_errors.iter_mut() {
        errors.azimuth_bias_rad = wrap_pi(errors.azimuth_bias_rad);
    }
}

/// Holds every term outside `free` at zero. What a held eccentricity or gain still contributes on average over
/// its radar's plots (unweighted: exact for the likelihood residual, whose sigmas are the radar's) first moves
/// into the azimuth or range bias, when that is free: the two are what it is
/// collinear with when it is found unobservable, and together they may have wandered far (a lone aircraft's
/// azimuth bias and eccentricity by tens of radians), so that zeroing the held term alone started the next round
/// at a cost of 218 000 where the minimum was 1 600, and its first phase took 327 iterations to crawl back.
pub(crate) fn hold_at_zero<const R: usize, S: Storage>(
    problem: &Problem<R, S>,
    estimate: &mut Estimate<R, S>,
    free: &[TermSet; R],
) {
    for (radar, (errors, free)) in estimate.radar_errors.iter_mut().zip(free).enumerate() {
        let held = |term: Term| !free.contains(term) && errors.get(term) != 0.0;
        let moves_into_azimuth =
            (held(Term::EccentricitySin) || held(Term::EccentricityCos)) && free.contains(Term::AzimuthBias);
        let moves_into_range = held(Term::RangeGain) && free.contains(Term::RangeBias);
        if moves_into_azimuth || moves_into_range {
            let [sin_share, cos_share, range_share] = bias_shares(problem, radar, *free);
            // A free term keeps its part.
            let held_part = |term: Term, share: f64| {
                if free.contains(term) {
                    0.0
                } else {
                    errors.get(term) * share
                }
            };
            let into_azimuth =
                held_part(Term::EccentricitySin, sin_share) + held_part(Term::EccentricityCos, cos_share);
            let into_range = held_part(Term::RangeGain, range_share);
            if moves_into_azimuth {
                errors.azimuth_bias_rad += into_azimuth;
            }
            if moves_into_range {
                errors.range_bias_m += into_range;
            }
        }
        for term in free.complement().iter() {
            *errors.get_mut(term) = 0.0;
        }
    }
}

/// What `radar`'s azimuth and range biases take of a unit of its eccentricity coefficients and of its gain: the
/// part of each that the bias is collinear with, the means of sin and cos of its plots' measured azimuths and of
/// their ranges; zero where the bias is not among the `free` terms. Held terms leave it in the bias
/// ([`hold_at_zero`]), and Hooke–Jeeves moves the terms about it.
pub(crate) fn bias_shares<const R: usize, S: Storage>(
    problem: &Problem<R, S>,
    radar: usize,
    free: TermSet,
) -> [f64; 3] {
    let [sin_mean, cos_mean, range_mean] = plot_means(problem, radar);
    let (azimuth_free, range_free) = (free.contains(Term::AzimuthBias), free.contains(Term::RangeBias));
    [
        if azimuth_free { sin_mean } else { 0.0 },
        if azimuth_free { cos_mean } else { 0.0 },
        if range_free { range_mean } else { 0.0 },
    ]
}

/// The means of sin and cos of the measured azimuth and of the measured range over `radar`'s plots.
fn plot_means<const R: usize, S: Storage>(problem: &Problem<R, S>, radar: usize) -> [f64; 3] {
    let mut sums = [0.0; 3];
    let mut count = 0usize;
    for tracked in problem.plots().iter().filter(|p| usize::from(p.radar) == radar) {
        sums[0] += sin(tracked.azimuth_rad);
        sums[1] += cos(tracked.azimuth_rad);
        sums[2] += tracked.range_m;
        count += 1;
    }
    sums.map(|sum| sum / count.max(1) as f64)
}

/// Takes the radars whose time bias is no longer free out of the time gauge's members.
pub(crate) fn drop_held_from_gauge<const R: usize>(members: &mut Option<[bool; R]>, free: &[TermSet; R]) {
    if let Some(members) = members.as_mut() {
        for (member, free) in members.iter_mut().zip(free) {
            *member &= free.contains(crate::radar::Term::TimeBias);
        }
    }
}

/// Where a plot falls on its track: between vertices `vertex` and `vertex + 1`, `weight` of the way.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackPoint {
    pub vertex: usize,
    pub weight: f64,
    /// System frame (m).
    pub position: Vector3<f64>,
    /// Velocity of the segment (m/s).
    pub velocity: Vector3<f64>,
}

/// Heights above the ellipsoid along the segment of the last track point asked for, as a [`ChordHeights`]: a
/// pass over a track's plots in time order computes two exact heights per segment (its start is the end of the
/// segment before), where one per plot took 13 % of the daemon's schedule on the busy hour. Segments longer than
/// [`MAX_INTERPOLATED_CHORD_M`] stay exact.
pub(crate) struct SegmentHeights {
    vertex: usize,
    chord: Option<ChordHeights>,
}

impl SegmentHeights {
    pub(crate) fn new() -> Self {
        SegmentHeights {
            vertex: usize::MAX,
            chord: None,
        }
    }

    /// The height of `point` of `estimate`'s tracks and its gradient (system frame). Inlined into the passes
    /// over the plots, where most plots fall on the segment of the one before: that path is a few multiplications,
    /// less than the call was.
    #[inline(always)]
    pub(crate) fn at<const R: usize, S: Storage>(
        &mut self,
        problem: &Problem<R, S>,
        estimate: &Estimate<R, S>,
        point: &TrackPoint,
    ) -> (f64, Vector3<f64>) {
        if self.vertex != point.vertex {
            self.start_segment(problem, estimate, point.vertex);
        }
        match &self.chord {
            Some(chord) => chord.at(point.weight),
            None => problem.height_and_gradient(&point.position),
        }
    }

    /// Takes the segment from vertex `vertex` to the next.
    #[inline(never)]
    fn start_segment<const R: usize, S: Storage>(
        &mut self,
        problem: &Problem<R, S>,
        estimate: &Estimate<R, S>,
        vertex: usize,
    ) {
        // A pass in time order comes to this segment from the one before it, whose end vertex is this start.
        let previous_end = match &self.chord {
            Some(chord) if vertex == self.vertex.wrapping_add(1) => Some(chord.end),
            _ => None,
        };
        self.vertex = vertex;
        let (start, end) = (&estimate.vertices[vertex], &estimate.vertices[vertex + 1]);
        self.chord = problem
            .chord_middle_height(start, end)
            .map(|middle_height_m| ChordHeights {
                start: previous_end.unwrap_or_else(|| problem.height_and_gradient(start)),
                end: problem.height_and_gradient(end),
                middle_height_m,
            });
    }
}

/// Where a pass that wants the plots' costs alone ([`Problem::plot_cost`]) takes the height of a track point
/// from: the heights only, not their gradients.
pub(crate) trait PlotHeights<const R: usize, S: Storage> {
    fn height_at(&mut self, problem: &Problem<R, S>, estimate: &Estimate<R, S>, point: &TrackPoint) -> f64;
}

impl<const R: usize, S: Storage> PlotHeights<R, S> for SegmentHeights {
    #[inline(always)]
    fn height_at(&mut self, problem: &Problem<R, S>, estimate: &Estimate<R, S>, point: &TrackPoint) -> f64 {
        self.at(problem, estimate, point).0
    }
}

impl<const R: usize, S: Storage> Problem<R, S> {
    /// Cost of plot `index` at `estimate` under the final loss ([`Self::final_loss`]), its height taken from
    /// `heights`, a pass's chord heights at this same estimate: the assembly's heights, so that every solver
    /// minimises the same cost.
    pub(crate) fn plot_cost(
        &self,
        estimate: &Estimate<R, S>,
        index: usize,
        heights: &mut impl PlotHeights<R, S>,
    ) -> f64 {
        let tracked = &self.plots()[index];
        let errors = &estimate.radar_errors[usize::from(tracked.radar)];
        let offset_m = estimate.altitude_offsets_m[usize::from(tracked.track)];
        let [cost] = self.plot_costs(estimate, index, heights, [errors], [offset_m]);
        cost
    }

    /// [`Self::plot_cost`] for each of `N` radar errors and altitude offsets of the plot's track (a trial's
    /// signs), where its track point does not depend on them: the track point, its height and what the plot's
    /// radar sees of it are computed once.
    #[inline(always)]
    pub(crate) fn plot_costs<const N: usize>(
        &self,
        estimate: &Estimate<R, S>,
        index: usize,
        heights: &mut impl PlotHeights<R, S>,
        errors: [&RadarErrors; N],
        offsets_m: [f64; N],
    ) -> [f64; N] {
        let tracked = &self.plots()[index];
        let point = estimate.track_point(self, tracked);
        let height_m = || heights.height_at(self, estimate, &point);
        let squared = self.squared_norms(tracked, &point.position, &point.velocity, errors, offsets_m, height_m);
        let loss = self.final_loss().scaled(self.plot_scale(tracked));
        squared.map(|squared| loss.apply(squared).0)
    }

    /// What the radar of plot `index` sees of its track point in `estimate` ([`Problem::radar_point_seen`]), its height
    /// from `heights`: what the workspaces that can spare the memory cache for the trials of its radar's terms.
    #[cfg(feature = "alloc")]
    pub(crate) fn plot_point_seen(
        &self,
        estimate: &Estimate<R, S>,
        index: usize,
        heights: &mut impl PlotHeights<R, S>,
    ) -> Option<PointSeen> {
        let tracked = &self.plots()[index];
        let point = estimate.track_point(self, tracked);
        self.sees_from_radar(tracked)
            .then(|| self.radar_point_seen(tracked, &point.position, || heights.height_at(self, estimate, &point)))
    }

    /// [`Self::plot_cost`] for each of `N` radar errors and altitude offsets of the plot's track, from what the
    /// plot's radar sees of its track point, `seen`: to the bit.
    pub(crate) fn plot_costs_seen<const N: usize>(
        &self,
        index: usize,
        seen: &PointSeen,
        errors: [&RadarErrors; N],
        offsets_m: [f64; N],
    ) -> [f64; N] {
        let tracked = &self.plots()[index];
        let loss = self.final_loss().scaled(self.plot_scale(tracked));
        self.squared_norms_seen(tracked, seen, errors, offsets_m)
            .map(|squared| loss.apply(squared).0)
    }

    /// Height at the middle of the chord from `start` to `end` (system frame), for [`ChordHeights`]; `None` for a
    /// chord longer than [`MAX_INTERPOLATED_CHORD_M`], along which heights stay exact.
    pub(crate) fn chord_middle_height(&self, start: &Vector3<f64>, end: &Vector3<f64>) -> Option<f64> {
        (norm(&(end - start)) <= MAX_INTERPOLATED_CHORD_M).then(|| self.height_and_gradient(&((start + end) / 2.0)).0)
    }

    /// The residual of `tracked` at its track point `point` of `estimate` into `residual`, its height taken from
    /// `heights` (a pass's segment cache at this same estimate): what every solver's pass over the plots
    /// evaluates. Inlined into those few passes, as the residual is; the caller keeps the track point, since
    /// returning it with the residual copied the residual out (3 % more instructions on the busy hour).
    #[inline(always)]
    pub(crate) fn chord_residual<C: Components>(
        &self,
        estimate: &Estimate<R, S>,
        tracked: &TrackedPlot,
        point: &TrackPoint,
        heights: &mut SegmentHeights,
        residual: &mut C,
    ) {
        self.track_point_residual(estimate, tracked, point, || heights.at(self, estimate, point), residual);
    }

    /// The residual of `tracked` at its track point `point` of `estimate` into `residual`, with the height and
    /// its gradient there from `height`.
    #[inline(always)]
    fn track_point_residual<C: Components>(
        &self,
        estimate: &Estimate<R, S>,
        tracked: &TrackedPlot,
        point: &TrackPoint,
        height: impl FnOnce() -> (f64, Vector3<f64>),
        residual: &mut C,
    ) {
        let errors = &estimate.radar_errors[usize::from(tracked.radar)];
        let offset = estimate.altitude_offsets_m[usize::from(tracked.track)];
        self.residual_with_height(
            tracked,
            &point.position,
            &point.velocity,
            errors,
            offset,
            height,
            residual,
        );
    }

    /// The residual of `tracked` at `estimate`.
    pub fn plot_residual(&self, estimate: &Estimate<R, S>, tracked: &TrackedPlot) -> crate::residual::PlotResidual {
        let point = estimate.track_point(self, tracked);
        let errors = &estimate.radar_errors[usize::from(tracked.radar)];
        let offset = estimate.altitude_offsets_m[usize::from(tracked.track)];
        self.residual(tracked, &point.position, &point.velocity, errors, offset)
    }

    /// The loss of the cost the solvers minimise in the end: outliers capped, or Huber, or plain squares.
    pub fn final_loss(&self) -> Loss {
        match (
            self.config().outlier_threshold_sigma,
            self.config().huber_threshold_sigma,
        ) {
            (Some(threshold), _) => Loss::Capped {
                threshold: threshold * self.sigma_unit(),
            },
            (None, Some(threshold)) => Loss::Huber {
                threshold: threshold * self.sigma_unit(),
            },
            (None, None) => Loss::Squared,
        }
    }

    /// The loss of the first, convex phase of a solve, when there is one before the final loss.
    pub fn first_phase_loss(&self) -> Option<Loss> {
        match (
            self.config().outlier_threshold_sigma,
            self.config().huber_threshold_sigma,
        ) {
            (Some(_), Some(threshold)) => Some(Loss::Huber {
                threshold: threshold * self.sigma_unit(),
            }),
            _ => None,
        }
    }

    /// One sigma in residual units: 1 for maximum likelihood, the default range sigma for the geometric residual.
    /// How much larger than one sigma unit this plot's noise is, for its robust thresholds: 1 for maximum
    /// likelihood (residuals are already in sigmas); for the geometric residual (metres) the larger of the range
    /// sigma and the cross-range sigma `range * azimuth sigma`, over the 50 m unit, so that a plot at 200 km
    /// (cross-range 280 m at 0.08 degrees) is not an outlier for being far away.
    pub fn plot_scale(&self, tracked: &TrackedPlot) -> f64 {
        match self.config().weighting {
            Weighting::MaximumLikelihood => 1.0,
            Weighting::Geometric => {
                let radar = &self.radars()[usize::from(tracked.radar)].radar;
                let sigma = match radar.kind {
                    SensorKind::Radar => radar.range_sigma_m.max(tracked.range_m * radar.azimuth_sigma_rad),
                    SensorKind::PositionReference {
                        horizontal_sigma_m,
                        vertical_sigma_m,
                    } => horizontal_sigma_m.max(vertical_sigma_m),
                };
                sigma / crate::radar::DEFAULT_RANGE_SIGMA_M
            }
        }
    }

    fn sigma_unit(&self) -> f64 {
        match self.config().weighting {
            Weighting::MaximumLikelihood => 1.0,
            Weighting::Geometric => crate::radar::DEFAULT_RANGE_SIGMA_M,
        }
    }

    /// The height prior's residual for vertex `vertex` of track `track` at `position`, and its gradient.
    pub fn height_prior_residual(&self, track: usize, position: &Vector3<f64>) -> (f64, Vector3<f64>) {
        let (height, gradient) = self.height_and_gradient(position);
        let scale = self.prior_scale();
        ((height - self.tracks()[track].prior_height_m) * scale, gradient * scale)
    }

    /// Squared height-prior residual of one vertex.
    pub fn vertex_prior_cost(&self, track: usize, position: &Vector3<f64>) -> f64 {
        self.vertex_prior_cost_at_height(track, self.height_and_gradient(position).0)
    }

    /// Squared height-prior residual of a vertex of track `track` at height `height_m`.
    pub(crate) fn vertex_prior_cost_at_height(&self, track: usize, height_m: f64) -> f64 {
        let residual = (height_m - self.tracks()[track].prior_height_m) * self.prior_scale();
        residual * residual
    }

    /// The height priors' cost at `estimate`, over every vertex.
    pub fn height_prior_cost(&self, estimate: &Estimate<R, S>) -> f64 {
        self.height_prior_cost_of(estimate, &fork::Span::whole(self))
    }

    /// The height priors' cost at `estimate`, over the vertices `span` owns.
    pub(crate) fn height_prior_cost_of(&self, estimate: &Estimate<R, S>, span: &fork::Span) -> f64 {
        let mut prior = 0.0;
        for t in span.tracks.clone() {
            for k in span.own_vertices(&self.tracks()[t]) {
                prior += self.vertex_prior_cost(t, &estimate.vertices[k]);
            }
        }
        prior
    }

    /// The whole cost at `estimate`.
    pub fn cost(&self, estimate: &Estimate<R, S>) -> f64 {
        self.plots_cost(estimate, 0..self.plots().len()) + self.height_prior_cost(estimate)
    }

    /// The sum of the costs of the plots `plots` at `estimate`, in order.
    pub(crate) fn plots_cost(&self, estimate: &Estimate<R, S>, plots: core::ops::Range<usize>) -> f64 {
        let mut heights = SegmentHeights::new();
        plots.map(|j| self.plot_cost(estimate, j, &mut heights)).sum()
    }

    /// Converts a height error into the units of the plot residuals: per sigma for maximum likelihood, and in
    /// metres scaled to a typical 50 m measurement sigma for the geometric residual.
    fn prior_scale(&self) -> f64 {
        self.sigma_unit() / HEIGHT_PRIOR_SIGMA_M
    }
}

#[cfg(all(test, feature = "sim"))]
pub(crate) mod tests {
    use super::*;
    use crate::problem::ProblemConfig;
    use crate::scenario::build_problem;
    use crate::sim::{Scenario, TestOptions};
    use crate::storage::Fixed;
    use rand_core::SeedableRng;

    pub(crate) type StraightProblem = Problem<4, Fixed<1, 256, 2048>>;

    /// One straight flight over the test sites, noise seed 5, and its scenario (for the truth).
    pub(crate) fn straight_flight() -> (Scenario<4, 1, 4>, StraightProblem) {
        let scenario = Scenario::<4, 1, 4>::straight(&TestOptions::default(), 1).expect("scenario");
        let problem = build_problem(
            &scenario,
            &rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(5),
            ProblemConfig::default(),
        )
        .expect("problem");
        (scenario, problem)
    }

    /// A trial's two signs evaluated in one pass cost each what the plot costs at that sign's point, to the bit:
    /// Hooke–Jeeves's cost caches rely on it. Under maximum likelihood (the geometry shared) and the geometric
    /// weighting (evaluated twice); under maximum likelihood, from what the radar sees of the track point too, as
    /// the term trials of a workspace that keeps it take it.
    #[test]
    fn the_costs_of_both_signs_are_each_signs_own() {
        let scenario = Scenario::<4, 1, 4>::straight(&TestOptions::default(), 1).expect("scenario");
        for weighting in [Weighting::MaximumLikelihood, Weighting::Geometric] {
            let config = ProblemConfig {
                weighting,
                ..ProblemConfig::default()
            };
            let noise = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(5);
            let problem: StraightProblem = build_problem(&scenario, &noise, config).expect("problem");
            let estimate = Estimate::from_plots(&problem);
            let mut signs = [estimate.clone(), estimate.clone()];
            for (sign, delta) in signs.iter_mut().zip([1.0, -2.0]) {
                for errors in sign.radar_errors.iter_mut() {
                    errors.azimuth_bias_rad += 1e-4 * delta;
                    errors.ecc_sin_rad += 2e-4 * delta;
                    errors.ecc_cos_rad -= 1e-4 * delta;
                    errors.range_bias_m += 20.0 * delta;
                    errors.range_gain += 1e-4 * delta;
                }
                sign.altitude_offsets_m[0] += 30.0 * delta;
            }
            let (mut mode_c, mut apart, mut seen_plots) = (0, 0, 0);
            for (j, tracked) in problem.plots().iter().enumerate() {
                let radar = usize::from(tracked.radar);
                let both = problem.plot_costs(
                    &estimate,
                    j,
                    &mut SegmentHeights::new(),
                    [&signs[0].radar_errors[radar], &signs[1].radar_errors[radar]],
                    [signs[0].altitude_offsets_m[0], signs[1].altitude_offsets_m[0]],
                );
                let each = signs
                    .each_ref()
                    .map(|sign| problem.plot_cost(sign, j, &mut SegmentHeights::new()));
                assert_eq!(both, each, "{weighting:?} plot {j}");
                // From what the radar sees of the track point, where that is what the residual is computed from.
                #[cfg(feature = "alloc")]
                match problem.plot_point_seen(&estimate, j, &mut SegmentHeights::new()) {
                    Some(seen) => {
                        let from_seen = problem.plot_costs_seen(
                            j,
                            &seen,
                            [&signs[0].radar_errors[radar], &signs[1].radar_errors[radar]],
                            [signs[0].altitude_offsets_m[0], signs[1].altitude_offsets_m[0]],
                        );
                        assert_eq!(from_seen, each, "{weighting:?} plot {j}, from what its radar sees");
                        seen_plots += 1;
                    }
                    None => assert_eq!(weighting, Weighting::Geometric, "plot {j}"),
                }
                apart += usize::from(both[0] != both[1]);
                mode_c += usize::from(tracked.altitude().is_some());
            }
            assert!(mode_c > 0, "no Mode C plot to move the offset of");
            if cfg!(feature = "alloc") && weighting == Weighting::MaximumLikelihood {
                assert_eq!(
                    seen_plots,
                    problem.plots().len(),
                    "every radar plot is seen from its radar"
                );
            }
            assert!(
                apart > problem.plots().len() / 2,
                "{weighting:?}: {apart} plots' signs cost differently"
            );
        }
    }

    /// A cost's squared norm, summed as the components come, is the sum of the squares of the components
    /// stored, to the bit, for every plot of a flight with the whole error model away from the truth.
    #[test]
    fn a_squared_norm_summed_as_it_comes_is_the_stored_components() {
        use crate::residual::{ResidualValues, SquaredNorm};

        let (_, problem) = straight_flight();
        let mut estimate = Estimate::from_plots(&problem);
        for (radar, errors) in estimate.radar_errors.iter_mut().enumerate() {
            let shift = 1.0 + radar as f64;
            errors.azimuth_bias_rad = 1e-3 * shift;
            errors.ecc_sin_rad = -2e-4 * shift;
            errors.range_bias_m = 30.0 * shift;
            errors.range_gain = 1e-4 * shift;
            errors.time_bias_s = 0.1 * shift;
        }
        let mut heights = SegmentHeights::new();
        for tracked in problem.plots() {
            let point = estimate.track_point(&problem, tracked);
            let mut stored = ResidualValues::empty();
            problem.chord_residual(&estimate, tracked, &point, &mut heights, &mut stored);
            let mut summed = SquaredNorm::empty();
            problem.chord_residual(&estimate, tracked, &point, &mut heights, &mut summed);
            let squares: f64 = stored.values[..stored.len].iter().map(|v| v * v).sum();
            assert!(stored.len >= 2 && squares > 0.0, "{stored:?}");
            assert_eq!(summed.squared_norm().to_bits(), squares.to_bits(), "{stored:?}");
        }
    }

    /// A held eccentricity or gain leaves its mean contribution in the azimuth or range bias: the held estimate
    /// costs a small fraction over the truth of what zeroing the terms alone costs.
    #[test]
    fn a_held_term_leaves_its_mean_in_the_bias() {
        let (scenario, problem) = straight_flight();
        let truth: [RadarErrors; 4] = core::array::from_fn(|i| {
            scenario
                .radars()
                .get(i)
                .map_or(RadarErrors::default(), |radar| radar.errors)
        });
        let at_truth = Estimate::from_corrected_plots(&problem, &truth, &[], &[]);
        // Radar 0's eccentricity and gain have taken values that its azimuth and range biases compensate on
        // average over its plots.
        let [sin_mean, cos_mean, range_mean] = plot_means(&problem, 0);
        let mut wandered = at_truth.clone();
        let errors = &mut wandered.radar_errors[0];
        errors.ecc_sin_rad += 0.003;
        errors.ecc_cos_rad -= 0.002;
        errors.azimuth_bias_rad -= 0.003 * sin_mean - 0.002 * cos_mean;
        errors.range_gain += 0.001;
        errors.range_bias_m -= 0.001 * range_mean;
        let held_terms = TermSet::of(&[Term::EccentricitySin, Term::EccentricityCos, Term::RangeGain]);
        let mut free = [TermSet::ALL; 4];
        free[0] = free[0].without(held_terms);

        let mut held = wandered.clone();
        hold_at_zero(&problem, &mut held, &free);
        let mut zeroed = wandered.clone();
        for term in held_terms.iter() {
            *zeroed.radar_errors[0].get_mut(term) = 0.0;
        }
        assert!(held_terms.iter().all(|term| held.radar_errors[0].get(term) == 0.0));
        let truth_cost = problem.cost(&at_truth);
        let (held_cost, zeroed_cost) = (problem.cost(&held), problem.cost(&zeroed));
        assert!(
            held_cost - truth_cost < 0.05 * (zeroed_cost - truth_cost),
            "costs: truth {truth_cost}, held {held_cost}, zeroed {zeroed_cost}"
        );
    }
}
