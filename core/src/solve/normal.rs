//! The Gauss–Newton normal equations `(J^T J + damping) step = -J^T e`, assembled and solved by structure.
//!
//! Ordering the unknowns as (vertices of track 1, ..., vertices of track n, altitude offsets, radar biases), the
//! normal matrix is block-tridiagonal in each track's vertices (a plot touches the two vertices of its segment),
//! each track's offset couples only to that track's vertices and to the biases, and the biases form a small
//! dense block. Each track's vertices are eliminated by a block LDL^T sweep, carrying the offset, bias and
//! right-hand-side columns along (`Z = L^-1 [F | f_o | r]`); the Schur complement over offset and biases is
//! `H - Z^T D^-1 Z`, each offset is then eliminated into the bias block, the bias system is solved by Cholesky,
//! and the vertex steps come from one back substitution. The cost is O(plots + vertices R^2 + R^3), with no
//! allocation: every block lives in fixed arrays sized by the problem's capacities.

use nalgebra::{Cholesky, Matrix3, SMatrix, SVector, Vector3};

use super::Estimate;
use crate::problem::{Loss, Problem};

/// Information a bias keeps after the tracks are eliminated, as a fraction of what its plots hold, below which
/// it is reported unobservable (no overlap with another radar, or a geometry that cannot tell bias from track).
pub const OBSERVABILITY_THRESHOLD: f64 = 1e-7;

/// Regularisation used only to probe which biases are unobservable: small enough to change no observable bias.
const OBSERVABILITY_PROBE: f64 = 1e-12;

#[derive(Clone, Copy, Debug)]
struct VertexBlock<const R: usize> {
    /// Diagonal block; after elimination, the inverse of the pivot block.
    diagonal: Matrix3<f64>,
    /// Coupling to the next vertex of the same track.
    upper: Matrix3<f64>,
    /// Bias columns (coupling to each radar's bias); after elimination, `L^-1` applied to them.
    bias: SMatrix<f64, 3, R>,
    /// Altitude-offset column of the vertex's track, likewise.
    offset: Vector3<f64>,
    /// Right-hand side `-J^T e`, likewise.
    rhs: Vector3<f64>,
}

#[derive(Clone, Copy, Debug)]
struct TrackBlock<const R: usize> {
    offset_diagonal: f64,
    offset_bias: SVector<f64, R>,
    offset_rhs: f64,
}

/// Normal-equation storage for a problem with capacities `R` radars, `T` tracks and `V` vertices.
#[derive(Clone, Debug)]
pub struct NormalEquations<const R: usize, const T: usize, const V: usize> {
    vertices: [VertexBlock<R>; V],
    tracks: [TrackBlock<R>; T],
    bias: SMatrix<f64, R, R>,
    bias_rhs: SVector<f64, R>,
    /// Unknowns held at their current value: radars without data or observability, tracks without Mode C.
    pub(crate) fixed_bias: [bool; R],
}

/// The step solved for, in the layout of an [`Estimate`].
pub(crate) type Step<const R: usize, const T: usize, const V: usize> = Estimate<R, T, V>;

impl<const R: usize, const T: usize, const V: usize> NormalEquations<R, T, V> {
    pub fn new() -> Self {
        let vertex = VertexBlock {
            diagonal: Matrix3::zeros(),
            upper: Matrix3::zeros(),
            bias: SMatrix::zeros(),
            offset: Vector3::zeros(),
            rhs: Vector3::zeros(),
        };
        let track = TrackBlock {
            offset_diagonal: 0.0,
            offset_bias: SVector::zeros(),
            offset_rhs: 0.0,
        };
        NormalEquations {
            vertices: [vertex; V],
            tracks: [track; T],
            bias: SMatrix::zeros(),
            bias_rhs: SVector::zeros(),
            fixed_bias: [false; R],
        }
    }

    /// Builds `J^T W J` and `-J^T W e` at `estimate`, `W` the weights of `loss`; returns the cost there.
    pub fn assemble<const P: usize>(
        &mut self,
        problem: &Problem<R, T, V, P>,
        estimate: &Estimate<R, T, V>,
        loss: Loss,
    ) -> f64 {
        for block in self.vertices[..problem.vertex_count()].iter_mut() {
            block.diagonal = Matrix3::zeros();
            block.upper = Matrix3::zeros();
            block.bias = SMatrix::zeros();
            block.offset = Vector3::zeros();
            block.rhs = Vector3::zeros();
        }
        for block in self.tracks.iter_mut() {
            *block = TrackBlock {
                offset_diagonal: 0.0,
                offset_bias: SVector::zeros(),
                offset_rhs: 0.0,
            };
        }
        self.bias = SMatrix::zeros();
        self.bias_rhs = SVector::zeros();
        let mut cost = 0.0;

        for tracked in problem.plots() {
            let radar = usize::from(tracked.plot.radar);
            let track = usize::from(tracked.track);
            let k = usize::from(tracked.vertex);
            let point = estimate.point_at(tracked);
            let residual = problem.residual(
                tracked,
                &point,
                estimate.radar_errors[radar].azimuth_bias_rad,
                estimate.altitude_offsets_m[track],
            );
            let (before, after) = (1.0 - tracked.weight, tracked.weight);
            let (plot_cost, robust_weight) = loss.apply(residual.squared_norm());
            cost += plot_cost;
            let row_scale = libm::sqrt(robust_weight);
            for c in 0..residual.len {
                // The robust weight w enters as residual and Jacobian rows scaled by sqrt(w).
                let (e, g, b, o) = (
                    residual.values[c] * row_scale,
                    residual.d_point[c] * row_scale,
                    residual.d_bias[c] * row_scale,
                    residual.d_offset[c] * row_scale,
                );
                let outer = g * g.transpose();
                self.vertices[k].diagonal += outer * (before * before);
                self.vertices[k + 1].diagonal += outer * (after * after);
                self.vertices[k].upper += outer * (before * after);
                self.vertices[k].rhs -= g * (before * e);
                self.vertices[k + 1].rhs -= g * (after * e);
                if b != 0.0 {
                    let mut column = self.vertices[k].bias.column_mut(radar);
                    column += g * (before * b);
                    let mut column = self.vertices[k + 1].bias.column_mut(radar);
                    column += g * (after * b);
                    self.bias[(radar, radar)] += b * b;
                    self.bias_rhs[radar] -= b * e;
                }
                if o != 0.0 {
                    self.vertices[k].offset += g * (before * o);
                    self.vertices[k + 1].offset += g * (after * o);
                    let block = &mut self.tracks[track];
                    block.offset_diagonal += o * o;
                    block.offset_bias[radar] += o * b;
                    block.offset_rhs -= o * e;
                }
            }
        }
        for (t, track) in problem.tracks().iter().enumerate() {
            for k in track.vertices() {
                let (e, g) = problem.height_prior_residual(t, &estimate.vertices[k]);
                cost += e * e;
                self.vertices[k].diagonal += g * g.transpose();
                self.vertices[k].rhs -= g * e;
            }
        }
        cost
    }

    /// Eliminates every track unknown from the damped system `N + lambda diag N` (in place: the vertex blocks
    /// are consumed) and returns the reduced bias system. `None` when a pivot is not positive definite.
    pub fn reduce<const P: usize>(&mut self, problem: &Problem<R, T, V, P>, lambda: f64) -> Option<Reduced<R, T>> {
        let mut reduced = Reduced {
            bias: self.bias,
            rhs: self.bias_rhs,
            offset_pivot: [0.0; T],
            offset_rhs: [0.0; T],
            offset_bias: [SVector::zeros(); T],
        };
        for i in 0..R {
            reduced.bias[(i, i)] *= 1.0 + lambda;
        }
        for (t, track) in problem.tracks().iter().enumerate() {
            let mut offset_pivot = self.tracks[t].offset_diagonal * (1.0 + lambda);
            let mut offset_bias = self.tracks[t].offset_bias;
            let mut offset_rhs = self.tracks[t].offset_rhs;
            // Forward block LDL^T sweep along the track.
            for k in track.vertices() {
                if k > track.first_vertex {
                    let previous = self.vertices[k - 1];
                    // L_k = U_{k-1}^T D_{k-1}^-1; the previous block's diagonal already holds D_{k-1}^-1.
                    let lower = previous.upper.transpose() * previous.diagonal;
                    let block = &mut self.vertices[k];
                    block.diagonal -= lower * previous.upper;
                    block.bias -= lower * previous.bias;
                    block.offset -= lower * previous.offset;
                    block.rhs -= lower * previous.rhs;
                }
                let block = &mut self.vertices[k];
                damp(&mut block.diagonal, lambda);
                block.diagonal = Cholesky::new(block.diagonal)?.inverse();
                // Schur complement contributions Z^T D^-1 Z.
                let bias_scaled = block.diagonal * block.bias;
                let offset_scaled = block.diagonal * block.offset;
                reduced.bias -= block.bias.transpose() * bias_scaled;
                reduced.rhs -= bias_scaled.transpose() * block.rhs;
                offset_pivot -= block.offset.dot(&offset_scaled);
                offset_bias -= bias_scaled.transpose() * block.offset;
                offset_rhs -= offset_scaled.dot(&block.rhs);
            }
            if track.has_pressure_altitude && offset_pivot > 0.0 {
                reduced.bias -= offset_bias * offset_bias.transpose() / offset_pivot;
                reduced.rhs -= offset_bias * (offset_rhs / offset_pivot);
                reduced.offset_pivot[t] = offset_pivot;
                reduced.offset_rhs[t] = offset_rhs;
                reduced.offset_bias[t] = offset_bias;
            }
        }
        Some(reduced)
    }

    /// Solves the damped system into `step`, holding fixed biases at a zero step. Consumes the assembled
    /// system. Returns false when a pivot is not positive definite.
    pub fn solve<const P: usize>(
        &mut self,
        problem: &Problem<R, T, V, P>,
        lambda: f64,
        step: &mut Step<R, T, V>,
    ) -> bool {
        let Some(mut reduced) = self.reduce(problem, lambda) else {
            return false;
        };
        hold_fixed(&mut reduced.bias, &mut reduced.rhs, &self.fixed_bias);
        let Some(cholesky) = Cholesky::new(reduced.bias) else {
            return false;
        };
        let bias_step = cholesky.solve(&reduced.rhs);
        for i in 0..R {
            step.radar_errors[i].azimuth_bias_rad = bias_step[i];
        }
        for (t, track) in problem.tracks().iter().enumerate() {
            let offset_step = if reduced.offset_pivot[t] > 0.0 {
                (reduced.offset_rhs[t] - reduced.offset_bias[t].dot(&bias_step)) / reduced.offset_pivot[t]
            } else {
                0.0
            };
            step.altitude_offsets_m[t] = offset_step;
            // Back substitution: x_k = D_k^-1 (z_k - U_k x_{k+1}), z_k the eliminated rhs less the eliminated
            // offset and bias columns times their steps.
            let last = track.first_vertex + track.vertex_count - 1;
            let mut next = Vector3::zeros();
            for k in track.vertices().rev() {
                let block = &self.vertices[k];
                let z = block.rhs - block.bias * bias_step - block.offset * offset_step;
                next = if k == last {
                    block.diagonal * z
                } else {
                    block.diagonal * (z - block.upper * next)
                };
                step.vertices[k] = next;
            }
        }
        true
    }
}

/// The bias system left once the track unknowns are eliminated, and what back substitution needs of the
/// offsets.
#[derive(Clone, Copy, Debug)]
pub struct Reduced<const R: usize, const T: usize> {
    /// Schur complement over the biases: their information with every track unknown marginalised.
    pub bias: SMatrix<f64, R, R>,
    pub rhs: SVector<f64, R>,
    offset_pivot: [f64; T],
    offset_rhs: [f64; T],
    offset_bias: [SVector<f64, R>; T],
}

/// Which biases the information matrix `reduced` (undamped Schur complement) determines, judged against `raw`,
/// the information their plots hold before the tracks are eliminated. Returns the marginal covariance of the
/// observable biases (unit residual variance) with unobservable entries zero, and the per-radar verdict.
pub fn observable_covariance<const R: usize>(
    reduced: &SMatrix<f64, R, R>,
    raw_diagonal: &[f64; R],
    has_data: &[bool; R],
) -> (SMatrix<f64, R, R>, [bool; R]) {
    // Probe: a tiny ridge keeps the matrix invertible; a bias whose variance the ridge alone bounds is
    // unobservable. Then invert again over the observable biases only.
    let mut probe = *reduced;
    let mut rhs = SVector::<f64, R>::zeros();
    for i in 0..R {
        probe[(i, i)] += OBSERVABILITY_PROBE * raw_diagonal[i];
    }
    let no_data: [bool; R] = core::array::from_fn(|i| !has_data[i]);
    hold_fixed(&mut probe, &mut rhs, &no_data);
    let mut observable = [false; R];
    if let Some(inverse) = Cholesky::new(probe).map(|c| c.inverse()) {
        for i in 0..R {
            observable[i] = has_data[i] && inverse[(i, i)] * raw_diagonal[i] < 1.0 / OBSERVABILITY_THRESHOLD;
        }
    }
    let unobservable: [bool; R] = core::array::from_fn(|i| !observable[i]);
    let mut matrix = *reduced;
    hold_fixed(&mut matrix, &mut rhs, &unobservable);
    let mut covariance = Cholesky::new(matrix).map(|c| c.inverse()).unwrap_or(SMatrix::zeros());
    for i in 0..R {
        if !observable[i] {
            covariance[(i, i)] = 0.0;
        }
    }
    (covariance, observable)
}

impl<const R: usize, const T: usize, const V: usize> NormalEquations<R, T, V> {
    /// Diagonal of the bias block before elimination: the information each bias's plots hold on their own.
    pub fn raw_bias_diagonal(&self) -> [f64; R] {
        core::array::from_fn(|i| self.bias[(i, i)])
    }
}

/// Marquardt damping `D + lambda diag(D)`, with a floor so that a vertex pinned in only two directions still
/// gets a definite pivot.
fn damp(block: &mut Matrix3<f64>, lambda: f64) {
    let floor = 1e-12 * (block[(0, 0)] + block[(1, 1)] + block[(2, 2)]);
    for i in 0..3 {
        block[(i, i)] += lambda * block[(i, i)].max(floor) + floor;
    }
}

/// Replaces the rows and columns of fixed biases by identity rows, so their step is zero.
fn hold_fixed<const R: usize>(matrix: &mut SMatrix<f64, R, R>, rhs: &mut SVector<f64, R>, fixed: &[bool; R]) {
    for i in 0..R {
        if fixed[i] {
            for j in 0..R {
                matrix[(i, j)] = 0.0;
                matrix[(j, i)] = 0.0;
            }
            matrix[(i, i)] = 1.0;
            rhs[i] = 0.0;
        }
    }
}
