//! Residuals of one plot against the track point at its time, with their derivatives.
//!
//! Two formulations (see [`Weighting`]):
//! - maximum likelihood: `(r_hat - r) / sigma_r`, `wrap(a_hat - (a - b)) / sigma_a` and, with an altitude,
//!   `(h_hat - (h + offset)) / sigma_h`;
//! - geometric, the source's: the distance from the point to the measurement circle. With `l` the point relative
//!   to the radar, `n` the horizontal normal of the circle's vertical plane and `r` the measured range,
//!   `rho^2 = |l|^2 + r^2 - 2 r |n x l| = (|n x l| - r)^2 + (l . n)^2`, so the two components `|n x l| - r` and `l . n`
//!   form a smooth residual vector whose norm is `rho`. The plain formula measures the distance to the full circle,
//!   which also passes through azimuth `a + 180 deg`; here a point behind the radar (`l . d < 0`, `d` the circle's
//!   horizontal direction) is measured to the nearest end of the half circle on the plot's side, the zenith or
//!   nadir point at range `r`. With an altitude, the residual is the vector to the measured 3-D point.

use nalgebra::Vector3;

use crate::math::{atan2, cos, sin, sqrt, wrap_pi};
use crate::plot::Altitude;
use crate::problem::{norm, Problem, TrackedPlot, Weighting};

/// Up to three residual components of one plot and their derivatives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlotResidual {
    pub len: usize,
    pub values: [f64; 3],
    /// Gradient of each component with respect to the track point (system frame).
    pub d_point: [Vector3<f64>; 3],
    /// Derivative of each component with respect to the plot's radar azimuth bias (per rad).
    pub d_bias: [f64; 3],
    /// Derivative of each component with respect to the track's altitude offset (per m).
    pub d_offset: [f64; 3],
}

impl PlotResidual {
    fn new() -> Self {
        PlotResidual {
            len: 0,
            values: [0.0; 3],
            d_point: [Vector3::zeros(); 3],
            d_bias: [0.0; 3],
            d_offset: [0.0; 3],
        }
    }

    fn push(&mut self, value: f64, d_point: Vector3<f64>, d_bias: f64, d_offset: f64) {
        self.values[self.len] = value;
        self.d_point[self.len] = d_point;
        self.d_bias[self.len] = d_bias;
        self.d_offset[self.len] = d_offset;
        self.len += 1;
    }

    pub fn squared_norm(&self) -> f64 {
        self.values[..self.len].iter().map(|v| v * v).sum()
    }
}

impl<const R: usize, const T: usize, const V: usize, const P: usize> Problem<R, T, V, P> {
    /// The residual of `tracked` against the track point `point` (system frame), for its radar's azimuth bias
    /// `bias_rad` and its track's altitude offset `offset_m` (pressure altitude + offset = height).
    pub fn residual(&self, tracked: &TrackedPlot, point: &Vector3<f64>, bias_rad: f64, offset_m: f64) -> PlotResidual {
        match self.config().weighting {
            Weighting::MaximumLikelihood => self.likelihood_residual(tracked, point, bias_rad, offset_m),
            Weighting::Geometric => self.geometric_residual(tracked, point, bias_rad),
        }
    }

    fn likelihood_residual(
        &self,
        tracked: &TrackedPlot,
        point: &Vector3<f64>,
        bias_rad: f64,
        offset_m: f64,
    ) -> PlotResidual {
        let plot = &tracked.plot;
        let radar = &self.radars()[usize::from(plot.radar)];
        let to_system = radar.rotation.transpose();
        let local = radar.local(point);
        let mut residual = PlotResidual::new();

        let range = norm(&local);
        let sigma_r = radar.radar.range_sigma_m;
        residual.push(
            (range - plot.range_m) / sigma_r,
            to_system * (local / (range * sigma_r)),
            0.0,
            0.0,
        );

        let horizontal_squared = local.x * local.x + local.y * local.y;
        let azimuth = atan2(local.x, local.y);
        let sigma_a = radar.radar.azimuth_sigma_rad;
        let d_azimuth = Vector3::new(local.y, -local.x, 0.0) / (horizontal_squared * sigma_a);
        residual.push(
            wrap_pi(azimuth - (plot.azimuth_rad - bias_rad)) / sigma_a,
            to_system * d_azimuth,
            1.0 / sigma_a,
            0.0,
        );

        if let Some(altitude) = plot.altitude {
            let sigma_h = self.config().altitude_sigma_m;
            let (height, d_height) = self.height_and_gradient(point);
            let (target, d_offset) = match altitude {
                Altitude::Pressure { metres } => (metres + offset_m, -1.0 / sigma_h),
                Altitude::Geometric { metres } => (metres, 0.0),
            };
            residual.push((height - target) / sigma_h, d_height / sigma_h, 0.0, d_offset);
        }
        residual
    }

    fn geometric_residual(&self, tracked: &TrackedPlot, point: &Vector3<f64>, bias_rad: f64) -> PlotResidual {
        let plot = &tracked.plot;
        let radar = &self.radars()[usize::from(plot.radar)];
        let to_system = radar.rotation.transpose();
        let l = radar.local(point);
        let corrected = plot.azimuth_rad - bias_rad;
        let (sin_a, cos_a) = (sin(corrected), cos(corrected));
        let direction = Vector3::new(sin_a, cos_a, 0.0);
        let normal = Vector3::new(cos_a, -sin_a, 0.0);
        let along = l.dot(&direction);
        let across = l.dot(&normal);
        let mut residual = PlotResidual::new();

        if plot.altitude.is_some() {
            let (sin_e, cos_e) = (sin(tracked.elevation_rad), cos(tracked.elevation_rad));
            let measured = (direction * cos_e + Vector3::z() * sin_e) * plot.range_m;
            let difference = l - measured;
            // d(measured)/d(bias) = -range cos(e) normal, since d(direction)/d(azimuth) = normal.
            let d_bias = normal * (plot.range_m * cos_e);
            for axis in 0..3 {
                residual.push(difference[axis], to_system * Vector3::ith(axis, 1.0), d_bias[axis], 0.0);
            }
            return residual;
        }

        if along >= 0.0 {
            let in_plane = sqrt((l.dot(&l) - across * across).max(0.0));
            let d_in_plane = (l - normal * across) / in_plane;
            // d(across)/d(bias) = l . d(normal)/d(azimuth) * d(azimuth)/d(bias) = (l . -direction) * -1 = along.
            residual.push(
                in_plane - plot.range_m,
                to_system * d_in_plane,
                -across * along / in_plane,
                0.0,
            );
            residual.push(across, to_system * normal, along, 0.0);
        } else {
            // Behind the radar: the nearest point of the half circle is its zenith or nadir end.
            let end = Vector3::new(0.0, 0.0, if l.z >= 0.0 { plot.range_m } else { -plot.range_m });
            let difference = l - end;
            let distance = norm(&difference);
            residual.push(distance, to_system * (difference / distance), 0.0, 0.0);
            residual.push(0.0, Vector3::zeros(), 0.0, 0.0);
        }
        residual
    }
}
