//! Residuals of one plot against the track point at its time, with their derivatives.
//!
//! The track point is taken at the plot's time stamp less its radar's time bias, so every residual depends on the
//! time bias through the track's velocity there. Two formulations (see [`Weighting`]):
//! - maximum likelihood, the measurement the radar would report for the track point, less what it reported, over
//!   the noise: `((1 + g) rho + b_r - r) / sigma_r`, `wrap(theta + b_a + a sin(theta) + b cos(theta) - az) /
//!   sigma_a` ([`crate::radar`]) and, with an altitude, `(h_hat - (h + offset)) / sigma_h`;
//! - geometric, the source's: the distance from the point to the measurement circle of the corrected plot (range
//!   `(r - b_r) / (1 + g)`, azimuth `az - b_a - a sin(az) - b cos(az)`). With `l` the point relative
//!   to the radar, `n` the horizontal normal of the circle's vertical plane and `r` the measured range,
//!   `rho^2 = |l|^2 + r^2 - 2 r |n x l| = (|n x l| - r)^2 + (l . n)^2`, so the two components `|n x l| - r` and `l . n`
//!   form a smooth residual vector whose norm is `rho`. The plain formula measures the distance to the full circle,
//!   which also passes through azimuth `a + 180 deg`; here a point behind the radar (`l . d < 0`, `d` the circle's
//!   horizontal direction) is measured to the nearest end of the half circle on the plot's side, the zenith or
//!   nadir point at range `r`. With an altitude, the residual is the vector to the measured 3-D point.
//!
//! A position reference's plot (ADS-B, [`SensorKind::PositionReference`]) is a 3-D point without radar terms:
//! its residual is the track point less the reported point, horizontally and in height, each over its sigma.

use core::cell::OnceCell;
use nalgebra::Vector3;

use crate::geo::SPHERE_RADIUS_M;
use crate::math::{atan2, cos, sin, sqrt, wrap_pi};
use crate::plot::Altitude;
use crate::problem::{norm, Problem, TrackedPlot, Weighting};
use crate::radar::{RadarErrors, SensorKind, Term, TERMS};
use crate::storage::Storage;

/// Where a plot's residual components go as they are computed: with their derivatives ([`PlotResidual`], for
/// the normal equations), as values alone ([`ResidualValues`], for the passes that want the components, where
/// the derivatives would be computed and copied for nothing) or as their squared norm alone ([`SquaredNorm`],
/// for the passes that want only the cost). Inlined, so that a sink's unused arguments leave their arithmetic
/// dead.
pub trait Components: Sized {
    fn empty() -> Self;
    /// Empties `self` for the next plot.
    #[inline(always)]
    fn clear(&mut self) {
        *self = Self::empty();
    }
    /// Appends a component, with its gradient with respect to the track point (system frame), its derivatives
    /// with respect to the radar's terms and the track's altitude offset, and the track's velocity there.
    fn push(
        &mut self,
        value: f64,
        d_point: Vector3<f64>,
        d_terms: [f64; TERMS],
        d_offset: f64,
        velocity: &Vector3<f64>,
    );
    /// The sum of the components' squares, in the order they came.
    fn squared_norm(&self) -> f64;
}

/// The sum of squares of components `values`, in order.
#[inline(always)]
fn squares(values: &[f64]) -> f64 {
    values.iter().map(|v| v * v).sum()
}

/// Up to three residual components of one plot and their derivatives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlotResidual {
    pub len: usize,
    pub values: [f64; 3],
    /// Gradient of each component with respect to the track point (system frame).
    pub d_point: [Vector3<f64>; 3],
    /// Derivative of each component with respect to each of the plot's radar's error terms ([`Term::index`]).
    pub d_terms: [[f64; TERMS]; 3],
    /// Derivative of each component with respect to the track's altitude offset (per m).
    pub d_offset: [f64; 3],
}

impl Components for PlotResidual {
    #[inline(always)]
    fn empty() -> Self {
        PlotResidual {
            len: 0,
            values: [0.0; 3],
            d_point: [Vector3::zeros(); 3],
            d_terms: [[0.0; TERMS]; 3],
            d_offset: [0.0; 3],
        }
    }

    /// The time-bias derivative follows from the point gradient and the track velocity.
    #[inline(always)]
    fn push(
        &mut self,
        value: f64,
        d_point: Vector3<f64>,
        mut d_terms: [f64; TERMS],
        d_offset: f64,
        velocity: &Vector3<f64>,
    ) {
        // The point is p(t - b_t), so d/d(b_t) = -grad . velocity.
        d_terms[Term::TimeBias.index()] = -d_point.dot(velocity);
        self.values[self.len] = value;
        self.d_point[self.len] = d_point;
        self.d_terms[self.len] = d_terms;
        self.d_offset[self.len] = d_offset;
        self.len += 1;
    }

    #[inline(always)]
    fn squared_norm(&self) -> f64 {
        squares(&self.values[..self.len])
    }
}

/// Up to three residual components of one plot, without derivatives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ResidualValues {
    pub len: usize,
    /// Unused components are zero.
    pub values: [f64; 3],
}

impl Components for ResidualValues {
    #[inline(always)]
    fn empty() -> Self {
        ResidualValues {
            len: 0,
            values: [0.0; 3],
        }
    }

    #[inline(always)]
    fn push(&mut self, value: f64, _: Vector3<f64>, _: [f64; TERMS], _: f64, _: &Vector3<f64>) {
        self.values[self.len] = value;
        self.len += 1;
    }

    #[inline(always)]
    fn squared_norm(&self) -> f64 {
        squares(&self.values[..self.len])
    }
}

/// The squared norm of one plot's residual, summed as its components come: what a cost wants of them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SquaredNorm(f64);

impl Components for SquaredNorm {
    #[inline(always)]
    fn empty() -> Self {
        SquaredNorm(0.0)
    }

    #[inline(always)]
    fn push(&mut self, value: f64, _: Vector3<f64>, _: [f64; TERMS], _: f64, _: &Vector3<f64>) {
        self.0 += value * value;
    }

    #[inline(always)]
    fn squared_norm(&self) -> f64 {
        self.0
    }
}

/// The track point in the plot's radar's frame, its range from the radar and its azimuth `theta` less the plot's,
/// with the sine and cosine of `theta`: what the maximum-likelihood residual takes from the point.
#[derive(Clone, Copy, Debug)]
struct SeenFromRadar {
    local: Vector3<f64>,
    range: f64,
    horizontal_squared: f64,
    /// `theta` less the plot's azimuth, in (-pi, pi].
    theta_from_plot: f64,
    sin_t: f64,
    cos_t: f64,
}

/// What a radar's plot's maximum-likelihood residual takes from its track point: what the radar sees of it and, for
/// a plot with an altitude, the point's height. It holds as long as the track point does, through every move of
/// the radar's terms but its time bias and of the track's altitude offset.
#[derive(Clone, Copy, Debug)]
pub(crate) struct PointSeen {
    seen: SeenFromRadar,
    /// Above the ellipsoid (m); zero, and unused, for a plot without an altitude.
    height_m: f64,
}

/// Derivatives of one component with respect to the terms, all zero but the listed ones.
fn terms_with(entries: &[(Term, f64)]) -> [f64; TERMS] {
    let mut d = [0.0; TERMS];
    for (term, value) in entries {
        d[term.index()] = *value;
    }
    d
}

impl<const R: usize, S: Storage> Problem<R, S> {
    /// The residual of `tracked` against the track point `point` (system frame) moving at `velocity` (m/s), for
    /// its radar's `errors` and its track's altitude offset `offset_m` (pressure altitude + offset = height).
    pub fn residual(
        &self,
        tracked: &TrackedPlot,
        point: &Vector3<f64>,
        velocity: &Vector3<f64>,
        errors: &RadarErrors,
        offset_m: f64,
    ) -> PlotResidual {
        let mut residual = PlotResidual::empty();
        let height = || self.height_and_gradient(point);
        self.residual_with_height(tracked, point, velocity, errors, offset_m, height, &mut residual);
        residual
    }

    /// [`Self::residual`], overwriting `residual`, with the track point's height above the ellipsoid and its gradient
    /// from `height`, called only for the plots that need it (Mode C, position references). Inlined, with the
    /// maximum-likelihood residual (the usual weighting), into each of its few callers: the calls that returned the
    /// whole residual cost more than the code they save (1.4 % of a busy hour's instructions). Written in place:
    /// returned by value, the assembly's residual with its blocks (600 bytes) was copied twice a plot (3.3 % of the
    /// rush hours' instructions).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn residual_with_height<C: Components>(
        &self,
        tracked: &TrackedPlot,
        point: &Vector3<f64>,
        velocity: &Vector3<f64>,
        errors: &RadarErrors,
        offset_m: f64,
        height: impl FnOnce() -> (f64, Vector3<f64>),
        residual: &mut C,
    ) {
        residual.clear();
        match (
            self.radars()[usize::from(tracked.radar)].radar.kind,
            self.config().weighting,
        ) {
            (
                SensorKind::PositionReference {
                    horizontal_sigma_m,
                    vertical_sigma_m,
                },
                Weighting::MaximumLikelihood,
            ) => self.position_residual(
                tracked,
                point,
                velocity,
                (horizontal_sigma_m, vertical_sigma_m),
                height,
                residual,
            ),
            // The geometric weighting counts every plot in metres.
            (SensorKind::PositionReference { .. }, Weighting::Geometric) => {
                self.position_residual(tracked, point, velocity, (1.0, 1.0), height, residual)
            }
            (SensorKind::Radar, Weighting::MaximumLikelihood) => {
                self.likelihood_residual(tracked, point, velocity, errors, offset_m, height, residual)
            }
            (SensorKind::Radar, Weighting::Geometric) => {
                self.geometric_residual(tracked, point, velocity, errors, residual)
            }
        }
    }

    /// The residual of a position reference's plot: the track point less the reported position, along two
    /// horizontal axes and the height at the reported point, over `horizontal_sigma` and `vertical_sigma`. No
    /// radar term enters; the reference's own time bias is zero by construction.
    fn position_residual<C: Components>(
        &self,
        tracked: &TrackedPlot,
        point: &Vector3<f64>,
        velocity: &Vector3<f64>,
        (horizontal_sigma, vertical_sigma): (f64, f64),
        height_and_gradient: impl FnOnce() -> (f64, Vector3<f64>),
        residual: &mut C,
    ) {
        let reference = &self.radars()[usize::from(tracked.radar)];
        let to_system = reference.rotation.transpose();
        let (sin_a, cos_a) = (sin(tracked.azimuth_rad), cos(tracked.azimuth_rad));
        let (sin_e, cos_e) = {
            let elevation = f64::from(tracked.elevation_rad);
            (sin(elevation), cos(elevation))
        };
        let ground = tracked.range_m * cos_e;
        let measured = Vector3::new(ground * sin_a, ground * cos_a, tracked.range_m * sin_e);
        let difference = reference.local(point) - measured;
        // The horizontal plane at the reported point is the site's tilted by the central angle between them
        // (on a sphere: a basis off the ellipsoid's by 1e-4 rad at most, which only mixes a sliver of the
        // already small difference between axes); the height is exact.
        let central = atan2(
            ground,
            SPHERE_RADIUS_M + reference.radar.site.height_m + tracked.range_m * sin_e,
        );
        let (sin_c, cos_c) = (sin(central), cos(central));
        let outward = Vector3::new(cos_c * sin_a, cos_c * cos_a, -sin_c);
        let across = Vector3::new(cos_a, -sin_a, 0.0);
        for axis in [outward, across] {
            residual.push(
                difference.dot(&axis) / horizontal_sigma,
                to_system * (axis / horizontal_sigma),
                [0.0; TERMS],
                0.0,
                velocity,
            );
        }
        let reported_height = tracked.altitude().map_or(0.0, |altitude| altitude.metres());
        let (height, d_height) = height_and_gradient();
        residual.push(
            (height - reported_height) / vertical_sigma,
            d_height / vertical_sigma,
            [0.0; TERMS],
            0.0,
            velocity,
        );
    }

    /// The squared norms of `tracked`'s residual at `point` for each of `N` radar errors and altitude offsets (a
    /// trial's signs), the track point's height from `height_m`, asked for once and only if a residual needs it:
    /// each equal to what [`Self::residual_with_height`] gives. Under maximum likelihood what the radar sees of the
    /// point, most of the work, is computed once ([`Self::radar_point_seen`]), and the height where the plot has an
    /// altitude, before the residuals: asked for from within them, through a closure the compiler kept as a
    /// call, it took 1.7 % more of a Hooke–Jeeves solve's instructions.
    #[inline(always)]
    pub(crate) fn squared_norms<const N: usize>(
        &self,
        tracked: &TrackedPlot,
        point: &Vector3<f64>,
        velocity: &Vector3<f64>,
        errors: [&RadarErrors; N],
        offsets_m: [f64; N],
        mut height_m: impl FnMut() -> f64,
    ) -> [f64; N] {
        if self.sees_from_radar(tracked) {
            let seen = self.radar_point_seen(tracked, point, height_m);
            return self.squared_norms_seen(tracked, &seen, errors, offsets_m);
        }
        let known_height_m = OnceCell::new();
        let mut height = || (*known_height_m.get_or_init(&mut height_m), Vector3::zeros());
        let mut residuals = [SquaredNorm::empty(); N];
        for ((residual, errors), offset_m) in residuals.iter_mut().zip(errors).zip(offsets_m) {
            self.residual_with_height(tracked, point, velocity, errors, offset_m, &mut height, residual);
        }
        residuals.map(|residual| residual.squared_norm())
    }

    /// Whether `tracked`'s residual is computed from what its radar sees of the track point: a radar's plot under
    /// maximum likelihood.
    #[inline(always)]
    pub(crate) fn sees_from_radar(&self, tracked: &TrackedPlot) -> bool {
        matches!(
            (
                self.radars()[usize::from(tracked.radar)].radar.kind,
                self.config().weighting
            ),
            (SensorKind::Radar, Weighting::MaximumLikelihood)
        )
    }

    /// What the radar of `tracked`, a plot it sees ([`Self::sees_from_radar`]), sees of the track point `point`, with
    /// the point's height from `height_m`, asked for only if the plot has an altitude.
    #[inline(always)]
    pub(crate) fn radar_point_seen(
        &self,
        tracked: &TrackedPlot,
        point: &Vector3<f64>,
        height_m: impl FnOnce() -> f64,
    ) -> PointSeen {
        PointSeen {
            seen: self.seen_from_radar(tracked, point),
            height_m: if tracked.altitude().is_some() { height_m() } else { 0.0 },
        }
    }

    /// The squared norms of `tracked`'s maximum-likelihood residual for each of `N` radar errors and altitude
    /// offsets, from what its radar sees of the track point: each equal to what [`Self::residual_with_height`]
    /// gives at that point.
    #[inline(always)]
    pub(crate) fn squared_norms_seen<const N: usize>(
        &self,
        tracked: &TrackedPlot,
        seen: &PointSeen,
        errors: [&RadarErrors; N],
        offsets_m: [f64; N],
    ) -> [f64; N] {
        let mut residuals = [SquaredNorm::empty(); N];
        for ((residual, errors), offset_m) in residuals.iter_mut().zip(errors).zip(offsets_m) {
            // A squared norm takes neither the velocity nor the height's gradient.
            let height = || (seen.height_m, Vector3::zeros());
            self.likelihood_residual_seen(
                tracked,
                &seen.seen,
                &Vector3::zeros(),
                errors,
                offset_m,
                height,
                residual,
            );
        }
        residuals.map(|residual| residual.squared_norm())
    }

    /// Inlined: see [`Self::residual_with_height`].
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn likelihood_residual<C: Components>(
        &self,
        tracked: &TrackedPlot,
        point: &Vector3<f64>,
        velocity: &Vector3<f64>,
        errors: &RadarErrors,
        offset_m: f64,
        height_and_gradient: impl FnOnce() -> (f64, Vector3<f64>),
        residual: &mut C,
    ) {
        let seen = self.seen_from_radar(tracked, point);
        self.likelihood_residual_seen(
            tracked,
            &seen,
            velocity,
            errors,
            offset_m,
            height_and_gradient,
            residual,
        );
    }

    /// Where the plot's radar sees the track point, whatever its errors.
    #[inline(always)]
    fn seen_from_radar(&self, tracked: &TrackedPlot, point: &Vector3<f64>) -> SeenFromRadar {
        let local = self.radars()[usize::from(tracked.radar)].local(point);
        let horizontal_squared = local.x * local.x + local.y * local.y;
        // sin and cos of the azimuth straight from the position: equal to sin(theta), cos(theta) to rounding, and
        // two transcendental calls fewer on the hottest path of both solvers.
        let inverse_horizontal = 1.0 / sqrt(horizontal_squared);
        SeenFromRadar {
            local,
            range: norm(&local),
            horizontal_squared,
            theta_from_plot: tracked.azimuth_from_direction_rad(local.x, local.y),
            sin_t: local.x * inverse_horizontal,
            cos_t: local.y * inverse_horizontal,
        }
    }

    /// The maximum-likelihood residual of the track point `seen` from the plot's radar.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn likelihood_residual_seen<C: Components>(
        &self,
        tracked: &TrackedPlot,
        seen: &SeenFromRadar,
        velocity: &Vector3<f64>,
        errors: &RadarErrors,
        offset_m: f64,
        height_and_gradient: impl FnOnce() -> (f64, Vector3<f64>),
        residual: &mut C,
    ) {
        let radar = &self.radars()[usize::from(tracked.radar)];
        let to_system = radar.rotation.transpose();
        let SeenFromRadar {
            local,
            range,
            horizontal_squared,
            theta_from_plot,
            sin_t,
            cos_t,
        } = *seen;
        let per_sigma_r = 1.0 / radar.radar.range_sigma_m;
        let gain = 1.0 + errors.range_gain;
        residual.push(
            (gain * range + errors.range_bias_m - tracked.range_m) * per_sigma_r,
            to_system * (local * (gain * per_sigma_r / range)),
            terms_with(&[(Term::RangeBias, per_sigma_r), (Term::RangeGain, range * per_sigma_r)]),
            0.0,
            velocity,
        );

        let per_sigma_a = 1.0 / radar.radar.azimuth_sigma_rad;
        let azimuth_error = errors.azimuth_bias_rad + errors.ecc_sin_rad * sin_t + errors.ecc_cos_rad * cos_t;
        // d(theta + azimuth error)/d(theta): the eccentricity turns with the azimuth.
        let slope = 1.0 + errors.ecc_sin_rad * cos_t - errors.ecc_cos_rad * sin_t;
        let d_theta = Vector3::new(local.y, -local.x, 0.0) * (slope * per_sigma_a / horizontal_squared);
        residual.push(
            wrap_pi(theta_from_plot + azimuth_error) * per_sigma_a,
            to_system * d_theta,
            terms_with(&[
                (Term::AzimuthBias, per_sigma_a),
                (Term::EccentricitySin, sin_t * per_sigma_a),
                (Term::EccentricityCos, cos_t * per_sigma_a),
            ]),
            0.0,
            velocity,
        );

        if let Some(altitude) = tracked.altitude() {
            let per_sigma_h = 1.0 / self.config().altitude_sigma_m;
            let (height, d_height) = height_and_gradient();
            let (target, d_offset) = match altitude {
                Altitude::Pressure { metres } => (metres + offset_m, -per_sigma_h),
                Altitude::Geometric { metres } => (metres, 0.0),
            };
            residual.push(
                (height - target) * per_sigma_h,
                d_height * per_sigma_h,
                [0.0; TERMS],
                d_offset,
                velocity,
            );
        }
    }

    fn geometric_residual<C: Components>(
        &self,
        tracked: &TrackedPlot,
        point: &Vector3<f64>,
        velocity: &Vector3<f64>,
        errors: &RadarErrors,
        residual: &mut C,
    ) {
        let radar = &self.radars()[usize::from(tracked.radar)];
        let to_system = radar.rotation.transpose();
        let l = radar.local(point);
        let (sin_m, cos_m) = (sin(tracked.azimuth_rad), cos(tracked.azimuth_rad));
        let corrected = errors.corrected_azimuth_rad(tracked.azimuth_rad);
        let gain = 1.0 + errors.range_gain;
        let range = errors.corrected_range_m(tracked.range_m);
        // d(corrected azimuth)/d(term) and d(corrected range)/d(term).
        let d_azimuth = terms_with(&[
            (Term::AzimuthBias, -1.0),
            (Term::EccentricitySin, -sin_m),
            (Term::EccentricityCos, -cos_m),
        ]);
        let d_range = terms_with(&[(Term::RangeBias, -1.0 / gain), (Term::RangeGain, -range / gain)]);
        let combine = |per_azimuth: f64, per_range: f64| -> [f64; TERMS] {
            core::array::from_fn(|i| per_azimuth * d_azimuth[i] + per_range * d_range[i])
        };
        let (sin_a, cos_a) = (sin(corrected), cos(corrected));
        let direction = Vector3::new(sin_a, cos_a, 0.0);
        let normal = Vector3::new(cos_a, -sin_a, 0.0);
        let along = l.dot(&direction);
        let across = l.dot(&normal);

        if tracked.altitude().is_some() {
            let (sin_e, cos_e) = {
                let elevation = f64::from(tracked.elevation_rad);
                (sin(elevation), cos(elevation))
            };
            let unit = direction * cos_e + Vector3::z() * sin_e;
            let difference = l - unit * range;
            // The measured point moves by range cos(e) normal per radian of azimuth (d(direction)/d(azimuth) =
            // normal) and along `unit` per metre of range; the residual is l minus it.
            for axis in 0..3 {
                residual.push(
                    difference[axis],
                    to_system * Vector3::ith(axis, 1.0),
                    combine(-range * cos_e * normal[axis], -unit[axis]),
                    0.0,
                    velocity,
                );
            }
            return;
        }

        if along >= 0.0 {
            let in_plane = sqrt((l.dot(&l) - across * across).max(0.0));
            let d_in_plane = (l - normal * across) / in_plane;
            // d(across)/d(azimuth) = l . d(normal)/d(azimuth) = -along; d(in_plane)/d(azimuth) = across along /
            // in_plane, since in_plane^2 = |l|^2 - across^2.
            residual.push(
                in_plane - range,
                to_system * d_in_plane,
                combine(across * along / in_plane, -1.0),
                0.0,
                velocity,
            );
            residual.push(across, to_system * normal, combine(-along, 0.0), 0.0, velocity);
        } else {
            // Behind the radar: the nearest point of the half circle is its zenith or nadir end.
            let sign = if l.z >= 0.0 { 1.0 } else { -1.0 };
            let difference = l - Vector3::new(0.0, 0.0, sign * range);
            let distance = norm(&difference);
            let gradient = difference / distance;
            residual.push(
                distance,
                to_system * gradient,
                combine(0.0, -sign * gradient.z),
                0.0,
                velocity,
            );
            residual.push(0.0, Vector3::zeros(), [0.0; TERMS], 0.0, &Vector3::zeros());
        }
    }
}
