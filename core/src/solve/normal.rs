//! The Gauss–Newton normal equations `(J^T J + damping) step = -J^T e`, assembled and solved by structure.
//!
//! Ordering the unknowns as (vertices of track 1, ..., vertices of track n, altitude offsets, radar terms), the
//! normal matrix is block-tridiagonal in each track's vertices (a plot touches the two vertices of its segment),
//! each track's offset couples only to that track's vertices and to the radar terms, and the radar terms form a
//! small dense block of `R x TERMS` unknowns. Each track's vertices are eliminated by a block LDL^T sweep,
//! carrying the offset, term and right-hand-side columns along (`Z = L^-1 [F | f_o | r]`); the Schur complement
//! over offset and terms is `H - Z^T D^-1 Z`, each offset is then eliminated into the term block, the term system
//! is solved by Cholesky, and the vertex steps come from one back substitution. A vertex couples only to the
//! radars whose plots touch it and, through the sweep, to those of the track's earlier vertices; the products run
//! over those radars only. The cost is O(plots + vertices (k TERMS)^2 + (R TERMS)^3), k the radars a track sees,
//! every block in the caller's storage ([`crate::storage`]), sized to the problem. The vertex blocks hold
//! term columns for the first `M` terms only ([`stored_terms`]), so a workspace for the azimuth bias alone is a
//! sixth of the whole model's size.

use core::ops::Range;

use nalgebra::{Cholesky, Matrix3, Vector3};

use super::fork::{halves, Fork, Halves, SharedVertex, Span};
use super::report::ResidualStatistics;
use super::{Estimate, SegmentHeights};
use crate::problem::{Loss, Problem, Track};
use crate::radar::{Term, TermSet, TERMS};
use crate::residual::{Components, SquaredNorm};
use crate::storage::{Buffer, Storage};

/// Information a term keeps once every other unknown is free, as a fraction of what its plots hold on their
/// own, below which it is reported unobservable: the geometry cannot tell it from the tracks and the other terms
/// (it is collinear with them to 99.95 %), so any value it took would be the others' errors, not its own.
pub const OBSERVABILITY_THRESHOLD: f64 = 1e-3;

/// Regularisation used only to probe which terms are unobservable: small enough to change no observable term.
const OBSERVABILITY_PROBE: f64 = 1e-12;

/// Weight of the pseudo-observation `sum of time biases = 0` that fixes the time gauge, relative to the mean
/// information of a time bias: large enough that the gauge adds no visible variance, small enough for Cholesky.
const GAUGE_WEIGHT: f64 = 1e3;

/// Index of `term` of radar `radar` in the flattened block of radar unknowns.
pub(crate) const fn global_index(radar: usize, term: Term) -> usize {
    radar * TERMS + term.index()
}

/// Per radar, per term: one value for each unknown of the radar block.
pub(crate) type TermValues<T, const R: usize> = [[T; TERMS]; R];

/// A dense square matrix over the radar unknowns, `R TERMS` on a side, stored row-major.
#[derive(Clone, Copy, Debug)]
pub struct TermMatrix<const R: usize>([[TermValues<f64, R>; TERMS]; R]);

impl<const R: usize> TermMatrix<R> {
    pub(crate) const SIZE: usize = R * TERMS;

    pub(crate) fn zeros() -> Self {
        TermMatrix([[[[0.0; TERMS]; R]; TERMS]; R])
    }

    pub(crate) fn flat(&self) -> &[f64] {
        self.0.as_flattened().as_flattened().as_flattened()
    }

    pub(crate) fn flat_mut(&mut self) -> &mut [f64] {
        self.0.as_flattened_mut().as_flattened_mut().as_flattened_mut()
    }

    pub(crate) fn get(&self, i: usize, j: usize) -> f64 {
        self.flat()[i * Self::SIZE + j]
    }

    fn add(&mut self, i: usize, j: usize, value: f64) {
        self.flat_mut()[i * Self::SIZE + j] += value;
    }
}

#[derive(Clone, Copy, Debug)]
struct VertexBlock<const R: usize, const M: usize> {
    /// Diagonal block; after elimination, the inverse of the pivot block.
    diagonal: Matrix3<f64>,
    /// Coupling to the next vertex of the same track.
    upper: Matrix3<f64>,
    /// Term columns (coupling to each radar's first `M` terms); after elimination, `L^-1` applied to them.
    terms: [[Vector3<f64>; M]; R],
    /// Radars whose term columns are not zero here (after elimination: here or at an earlier vertex).
    radars: [bool; R],
    /// Altitude-offset column of the vertex's track, likewise.
    offset: Vector3<f64>,
    /// Right-hand side `-J^T e`, likewise.
    rhs: Vector3<f64>,
    /// `-J^T e` as assembled, kept through the elimination.
    gradient: Vector3<f64>,
}

impl<const R: usize, const M: usize> VertexBlock<R, M> {
    const ZERO: Self = VertexBlock {
        diagonal: Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        upper: Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        terms: [[Vector3::new(0.0, 0.0, 0.0); M]; R],
        radars: [false; R],
        offset: Vector3::new(0.0, 0.0, 0.0),
        rhs: Vector3::new(0.0, 0.0, 0.0),
        gradient: Vector3::new(0.0, 0.0, 0.0),
    };

    /// Zeroes what assembly accumulates into. Only the flagged radars' term columns can be nonzero (assembly and
    /// elimination flag a radar before writing its columns), and with every radar's capacity they are most of
    /// the block: clearing the others too was most of an assembly's memory traffic. The gradient is overwritten.
    fn clear(&mut self) {
        self.diagonal = Matrix3::zeros();
        self.upper = Matrix3::zeros();
        for (columns, flagged) in self.terms.iter_mut().zip(&mut self.radars) {
            if *flagged {
                *columns = [Vector3::zeros(); M];
                *flagged = false;
            }
        }
        self.offset = Vector3::zeros();
        self.rhs = Vector3::zeros();
    }

    /// Adds the other half's assembly of the same vertex.
    fn add(&mut self, other: &Self) {
        self.diagonal += other.diagonal;
        self.upper += other.upper;
        for r in (0..R).filter(|r| other.radars[*r]) {
            self.radars[r] = true;
            for (value, other) in self.terms[r].iter_mut().zip(&other.terms[r]) {
                *value += other;
            }
        }
        self.offset += other.offset;
        self.rhs += other.rhs;
    }
}

#[derive(Clone, Copy, Debug)]
struct TrackBlock<const R: usize> {
    offset_diagonal: f64,
    offset_terms: TermValues<f64, R>,
    offset_rhs: f64,
}

impl<const R: usize> TrackBlock<R> {
    const ZERO: Self = TrackBlock {
        offset_diagonal: 0.0,
        offset_terms: [[0.0; TERMS]; R],
        offset_rhs: 0.0,
    };

    /// Adds the other half's assembly of the same track.
    fn add(&mut self, other: &Self) {
        self.offset_diagonal += other.offset_diagonal;
        for (value, other) in self
            .offset_terms
            .as_flattened_mut()
            .iter_mut()
            .zip(other.offset_terms.as_flattened())
        {
            *value += other;
        }
        self.offset_rhs += other.offset_rhs;
    }
}

/// Index of the time bias among a radar's terms: the last, so that the other terms are `0..TIME`.
const TIME: usize = Term::TimeBias.index();
const _: () = assert!(TIME == TERMS - 1);

/// One plot's contribution `J^T J`, `J^T e` to the normal equations before its robust weight (which needs the
/// whole residual), gathered as the residual computes its components: the blocks of its track point (3) and of
/// its track's altitude offset, and their coupling to its radar's terms. Pushed inline, a component's zero term
/// derivatives are constants, so no product with them is formed (a range component has two terms, an azimuth
/// component three, a height none), and no component is stored to be read back.
struct PlotBlocks {
    len: usize,
    values: [f64; 3],
    point: Matrix3<f64>,
    point_rhs: Vector3<f64>,
    /// The time bias's column is formed by [`Self::add_terms`].
    point_terms: [Vector3<f64>; TERMS],
    /// Products of the terms before the time bias, upper triangle.
    terms: [[f64; TIME]; TIME],
    terms_rhs: [f64; TIME],
    point_offset: Vector3<f64>,
    /// The time bias's entry is formed by [`Self::add_terms`].
    offset_terms: [f64; TERMS],
    offset: f64,
    offset_rhs: f64,
    /// Whether any component depends on the altitude offset.
    has_offset: bool,
}

impl Components for PlotBlocks {
    #[inline(always)]
    fn empty() -> Self {
        PlotBlocks {
            len: 0,
            values: [0.0; 3],
            point: Matrix3::zeros(),
            point_rhs: Vector3::zeros(),
            point_terms: [Vector3::zeros(); TERMS],
            terms: [[0.0; TIME]; TIME],
            terms_rhs: [0.0; TIME],
            point_offset: Vector3::zeros(),
            offset_terms: [0.0; TERMS],
            offset: 0.0,
            offset_rhs: 0.0,
            has_offset: false,
        }
    }

    /// Field by field: assigning [`Self::empty`] built it on the stack and copied it, 5 % of an LM solve.
    #[inline(always)]
    fn clear(&mut self) {
        self.len = 0;
        self.values = [0.0; 3];
        self.point = Matrix3::zeros();
        self.point_rhs = Vector3::zeros();
        self.point_terms = [Vector3::zeros(); TERMS];
        self.terms = [[0.0; TIME]; TIME];
        self.terms_rhs = [0.0; TIME];
        self.point_offset = Vector3::zeros();
        self.offset_terms = [0.0; TERMS];
        self.offset = 0.0;
        self.offset_rhs = 0.0;
        self.has_offset = false;
    }

    /// The time-bias derivative is left out: it is `-d_point . velocity` in every component.
    #[inline(always)]
    fn push(&mut self, value: f64, d_point: Vector3<f64>, d_terms: [f64; TERMS], d_offset: f64, _: &Vector3<f64>) {
        self.values[self.len] = value;
        self.len += 1;
        self.point += d_point * d_point.transpose();
        self.point_rhs += d_point * value;
        for i in 0..TIME {
            if d_terms[i] == 0.0 {
                continue;
            }
            self.point_terms[i] += d_point * d_terms[i];
            self.terms_rhs[i] += d_terms[i] * value;
            self.offset_terms[i] += d_offset * d_terms[i];
            for j in (i..TIME).filter(|j| d_terms[*j] != 0.0) {
                self.terms[i][j] += d_terms[i] * d_terms[j];
            }
        }
        if d_offset != 0.0 {
            self.has_offset = true;
            self.point_offset += d_point * d_offset;
            self.offset += d_offset * d_offset;
            self.offset_rhs += d_offset * value;
        }
    }

    #[inline(always)]
    fn squared_norm(&self) -> f64 {
        self.values[..self.len].iter().map(|v| v * v).sum()
    }
}

impl PlotBlocks {
    /// Adds the plot's term block with robust weight `weight` to `block` (its radar's own block of the term
    /// matrix, the upper triangle only) and its term right-hand side to `rhs`, and forms the time bias's columns:
    /// every component's time-bias derivative is `-g . velocity` ([`crate::residual::PlotResidual`]), `velocity`
    /// the track point's, so they are the point blocks times the velocity, once per plot rather than a dense
    /// column per component.
    #[inline(always)]
    fn add_terms(
        &mut self,
        weight: f64,
        velocity: &Vector3<f64>,
        block: &mut [[f64; TERMS]; TERMS],
        rhs: &mut [f64; TERMS],
    ) {
        self.point_terms[TIME] = -(self.point * velocity);
        self.offset_terms[TIME] = -self.point_offset.dot(velocity);
        for i in 0..TIME {
            let row = &mut block[i];
            for (value, product) in row[i..TIME].iter_mut().zip(&self.terms[i][i..]) {
                *value += weight * product;
            }
            row[TIME] -= weight * self.point_terms[i].dot(velocity);
            rhs[i] -= weight * self.terms_rhs[i];
        }
        block[TIME][TIME] -= weight * self.point_terms[TIME].dot(velocity);
        rhs[TIME] += weight * self.point_rhs.dot(velocity);
    }
}

/// The Schur complement `Z^T D^-1 Z` of a run of vertices whose free term columns are the same (along a track
/// they change only where a radar's plots begin), summed densely over those columns: each vertex adds a rank-3
/// update over contiguous memory, and the sum goes to the term matrix's upper triangle once per run.
struct Complement<const R: usize, const M: usize> {
    /// Global term indices of the run's columns, ascending.
    columns: [[usize; M]; R],
    count: usize,
    /// Which radars' columns the run holds.
    radars: [bool; R],
    /// The summed complement, `count x count`, row-major with stride `R M`.
    sum: [[[[f64; M]; R]; M]; R],
}

impl<const R: usize, const M: usize> Complement<R, M> {
    fn new() -> Self {
        Complement {
            columns: [[0; M]; R],
            count: 0,
            radars: [false; R],
            sum: [[[[0.0; M]; R]; M]; R],
        }
    }

    fn columns_differ(&self, radars: &[bool; R], free: &[[bool; M]; R]) -> bool {
        (0..R).any(|r| (radars[r] && free[r].contains(&true)) != self.radars[r])
    }

    /// Starts an empty run over the free columns of `radars`.
    fn start(&mut self, radars: &[bool; R], free: &[[bool; M]; R]) {
        self.count = 0;
        for r in 0..R {
            self.radars[r] = radars[r] && free[r].contains(&true);
            for i in (0..M).filter(|i| self.radars[r] && free[r][*i]) {
                self.columns.as_flattened_mut()[self.count] = r * TERMS + i;
                self.count += 1;
            }
        }
        let stride = R * M;
        let sum = self.sum.as_flattened_mut().as_flattened_mut().as_flattened_mut();
        for a in 0..self.count {
            sum[a * stride..a * stride + self.count].fill(0.0);
        }
    }

    /// Adds one eliminated vertex (its diagonal holding `D^-1`): the complement to the run, `Z^T D^-1 (rhs,
    /// offset)` to the term right-hand side and the offset coupling.
    fn subtract(
        &mut self,
        block: &VertexBlock<R, M>,
        rhs: &mut TermValues<f64, R>,
        offset_terms: &mut TermValues<f64, R>,
    ) {
        let stride = R * M;
        let mut z = [[[0.0; M]; R]; 3];
        let mut scaled = [[[0.0; M]; R]; 3];
        for c in 0..self.count {
            let column = self.columns.as_flattened()[c];
            let (r, i) = (column / TERMS, column % TERMS);
            let stored = block.terms[r][i];
            let weighted = block.diagonal * stored;
            for axis in 0..3 {
                z[axis].as_flattened_mut()[c] = stored[axis];
                scaled[axis].as_flattened_mut()[c] = weighted[axis];
            }
            rhs[r][i] -= weighted.dot(&block.rhs);
            offset_terms[r][i] -= weighted.dot(&block.offset);
        }
        let [zx, zy, zz] = z.each_ref().map(|axis| axis.as_flattened());
        let sum = self.sum.as_flattened_mut().as_flattened_mut().as_flattened_mut();
        for a in 0..self.count {
            let (wx, wy, wz) = (
                scaled[0].as_flattened()[a],
                scaled[1].as_flattened()[a],
                scaled[2].as_flattened()[a],
            );
            let row = &mut sum[a * stride + a..a * stride + self.count];
            for (((value, x), y), z) in row.iter_mut().zip(&zx[a..]).zip(&zy[a..]).zip(&zz[a..]) {
                *value += wx * x + wy * y + wz * z;
            }
        }
    }

    /// Subtracts the run's sum from the upper triangle of `terms` and ends the run.
    fn flush(&mut self, terms: &mut TermMatrix<R>) {
        let size = TermMatrix::<R>::SIZE;
        let stride = R * M;
        let flat = terms.flat_mut();
        let sum = self.sum.as_flattened().as_flattened().as_flattened();
        let columns = self.columns.as_flattened();
        for a in 0..self.count {
            for b in a..self.count {
                flat[columns[a] * size + columns[b]] -= sum[a * stride + b];
            }
        }
        self.count = 0;
        self.radars = [false; R];
    }
}

/// Normal-equation storage for a problem of at most `R` radars, with its vertex and track blocks in the buffers
/// of `S`, for the first `M` terms of the error model ([`Term::ALL`] order; see [`stored_terms`]).
#[derive(Clone, Debug)]
pub struct NormalEquations<const R: usize, S: Storage, const M: usize = TERMS> {
    vertices: S::Vertices<VertexBlock<R, M>>,
    tracks: S::Tracks<TrackBlock<R>>,
    terms: TermMatrix<R>,
    terms_rhs: TermValues<f64, R>,
    /// Diagonal of `terms` from the plots alone (before the time gauge).
    raw_diagonal: TermValues<f64, R>,
    /// Per radar, the terms held at their current value: not estimated, without data, or unobservable.
    pub(crate) fixed: [TermSet; R],
    /// Radars whose time biases sum to zero (the time gauge), when no radar holds its time bias fixed.
    pub(crate) time_gauge: Option<[bool; R]>,
    /// Whether [`Self::reduce`] has eliminated the vertex blocks in place since the last assembly.
    consumed: bool,
    /// The largest step of a free term in the last [`Self::solve`], in that term's standard deviations under the
    /// damped system; infinite when no term is free.
    term_step_sigmas: f64,
    /// The residuals at the last assembly's estimate, for the report.
    statistics: ResidualStatistics<R>,
    /// The weight of the time gauge's pseudo-observation in the last assembly (zero without the gauge).
    gauge_weight: f64,
    /// How the last assembly divided the problem in halves, which its elimination follows.
    halves: Option<Halves>,
}

/// The plots an assembly found beyond the capped loss's threshold or within [`CAP_SIDES_MARGIN`] sigmas inside
/// it, with which side they were on. The Gauss–Newton model of that assembly keeps every plot on its side (one
/// inside pulls with its quadratic, one beyond adds a constant and no pull), so the cost a step's end should be
/// compared with is the one with those sides kept ([`Self::excess_of_kept_sides`]). Kept by the solver that uses
/// it (LM), not by the normal equations Hooke–Jeeves shares: on the Cortex-M its 4 KiB would take Hooke–Jeeves's
/// path over the RAM budget. Noted per half of the tracks ([`halves`]), so that the halves can be assembled at
/// once: either half's overflow leaves the notes unable to tell.
#[derive(Clone, Debug)]
pub(crate) struct CapSides {
    /// `None` when the loss has no cap (or there are more plots than the indices hold): none can be said to
    /// cross.
    limits: Option<CapLimits>,
    halves: [NotedPlots; 2],
}

/// The capped loss's threshold and the margin inside it within which plots are noted (in residual units, before
/// a plot's scale).
#[derive(Clone, Copy, Debug)]
struct CapLimits {
    threshold: f64,
    margin: f64,
}

/// One half's noted plots.
#[derive(Clone, Debug)]
struct NotedPlots {
    /// Plot index, with the top bit set for a plot beyond the threshold.
    plots: heapless::Vec<u32, { CAP_SIDES_CAPACITY / 2 }>,
    /// More plots were noted than fit: which ones crossed cannot be told.
    overflowed: bool,
}

/// Sigmas inside the outlier threshold within which an assembly notes a plot. A warm start's first step moves
/// the residuals of the new minute's plots by up to a sigma or two; a plot it carries out from farther inside
/// makes the cost disagree with the model, and the step is assembled (a plot beyond can come back from any
/// distance: a new plot far from its track's extrapolated segment, so every one beyond is noted).
const CAP_SIDES_MARGIN: f64 = 2.0;
/// Plots noted, at most, half in each half of the tracks: a rush-hour window of the simulated day (up to
/// 188 000 plots) has about a hundred within two sigmas inside the cap and a few tens beyond it.
const CAP_SIDES_CAPACITY: usize = 1024;
const BEYOND_CAP: u32 = 1 << 31;

impl CapSides {
    pub(crate) const fn new() -> Self {
        CapSides {
            limits: None,
            halves: [NotedPlots::new(), NotedPlots::new()],
        }
    }

    /// Forgets the last assembly's notes, for one under `loss`; returns where each half notes, if anywhere.
    fn start<const R: usize, S: Storage>(
        &mut self,
        problem: &Problem<R, S>,
        loss: Loss,
    ) -> [Option<(&mut NotedPlots, CapLimits)>; 2] {
        self.limits = match loss {
            Loss::Capped { threshold } if problem.plots().len() < BEYOND_CAP as usize => Some(CapLimits {
                threshold,
                margin: CAP_SIDES_MARGIN * problem.sigma_unit(),
            }),
            _ => None,
        };
        for half in &mut self.halves {
            half.plots.clear();
            half.overflowed = false;
        }
        let limits = self.limits;
        let [first, second] = &mut self.halves;
        [first, second].map(|half| limits.map(|limits| (half, limits)))
    }

    /// How much the cost at `estimate` would exceed the capped loss's if every noted plot stayed on the side of
    /// the cap the assembly had it (a plot inside keeping its quadratic, one beyond its constant), which is the
    /// cost the Gauss–Newton model of that assembly describes. Zero when no noted plot crossed; `None` when the
    /// notes cannot tell.
    pub(crate) fn excess_of_kept_sides<const R: usize, S: Storage>(
        &self,
        problem: &Problem<R, S>,
        estimate: &Estimate<R, S>,
    ) -> Option<f64> {
        if self.limits.is_none() || self.halves.iter().any(|half| half.overflowed) {
            return None;
        }
        let loss = problem.final_loss();
        let mut heights = SegmentHeights::new();
        let excess = self
            .halves
            .iter()
            .flat_map(|half| &half.plots)
            .map(|&noted| {
                let tracked = &problem.plots()[(noted & !BEYOND_CAP) as usize];
                let point = estimate.track_point(problem, tracked);
                let mut residual = SquaredNorm::empty();
                problem.chord_residual(estimate, tracked, &point, &mut heights, &mut residual);
                let squared = residual.squared_norm();
                let plot_loss = loss.scaled(problem.plot_scale(tracked));
                let (capped, weight) = plot_loss.apply(squared);
                match (noted & BEYOND_CAP != 0, weight == 0.0) {
                    (false, true) => squared - capped,
                    // Kept beyond: the constant any norm beyond the cap costs.
                    (true, false) => plot_loss.apply(f64::INFINITY).0 - capped,
                    _ => 0.0,
                }
            })
            .sum();
        Some(excess)
    }
}

impl NotedPlots {
    const fn new() -> Self {
        NotedPlots {
            plots: heapless::Vec::new(),
            overflowed: false,
        }
    }

    /// Notes plot `index` if its squared norm `squared` (its loss scaled by `scale`, `beyond` the cap or not) is
    /// beyond the cap or near it.
    #[inline(always)]
    fn note(&mut self, limits: CapLimits, index: usize, squared: f64, scale: f64, beyond: bool) {
        if self.overflowed {
            return;
        }
        let low = ((limits.threshold - limits.margin) * scale).max(0.0);
        if squared > low * low {
            let side = if beyond { BEYOND_CAP } else { 0 };
            self.overflowed = self.plots.push(index as u32 | side).is_err();
        }
    }
}

/// What one span of tracks adds to the system besides its own vertex and track blocks, kept apart so that the
/// spans can be assembled at once and summed in a fixed order.
#[derive(Clone, Copy, Debug)]
struct SpanSums<const R: usize> {
    /// Per radar, its own term block (upper triangle; a plot couples only its radar's terms) and right-hand side.
    terms: [[[f64; TERMS]; TERMS]; R],
    rhs: TermValues<f64, R>,
    cost: f64,
    statistics: ResidualStatistics<R>,
}

impl<const R: usize> SpanSums<R> {
    const ZERO: Self = SpanSums {
        terms: [[[0.0; TERMS]; TERMS]; R],
        rhs: [[0.0; TERMS]; R],
        cost: 0.0,
        statistics: ResidualStatistics::ZERO,
    };
}

/// A half's share of a run of blocks (of vertices or of tracks): the run it owns, from index `first` on, and in
/// the second half of a shared track its own block for the shared vertex or track, added to the first half's
/// once both are assembled.
struct SpanBlocks<'a, T> {
    first: usize,
    owned: &'a mut [T],
    shared: Option<(usize, &'a mut T)>,
}

impl<T> SpanBlocks<'_, T> {
    fn get_mut(&mut self, index: usize) -> &mut T {
        match &mut self.shared {
            Some((shared, block)) if *shared == index => block,
            _ => &mut self.owned[index - self.first],
        }
    }

    /// The blocks of `index` and `index + 1`.
    fn pair_mut(&mut self, index: usize) -> (&mut T, &mut T) {
        let SpanBlocks { first, owned, shared } = self;
        match shared {
            // The owned run starts right after the shared block.
            Some((shared, block)) if *shared == index => (block, &mut owned[0]),
            _ => {
                let (head, tail) = owned.split_at_mut(index + 1 - *first);
                (&mut head[index - *first], &mut tail[0])
            }
        }
    }
}

/// One half's share of an assembly: the plots it scans, its vertex and track blocks, what it adds to the rest
/// of the system, and where it notes the plots near the outlier cap.
struct SpanAssembly<'a, const R: usize, const M: usize> {
    span: &'a Span,
    window: Range<usize>,
    vertices: SpanBlocks<'a, VertexBlock<R, M>>,
    track_blocks: SpanBlocks<'a, TrackBlock<R>>,
    sums: SpanSums<R>,
    notes: Option<(&'a mut NotedPlots, CapLimits)>,
}

impl<const R: usize, const M: usize> SpanAssembly<'_, R, M> {
    /// Assembles the plots of the span's segments and the height priors of its vertices.
    fn assemble<S: Storage>(&mut self, problem: &Problem<R, S>, estimate: &Estimate<R, S>, loss: Loss) {
        let SpanAssembly {
            span,
            window,
            vertices,
            track_blocks,
            sums,
            notes,
        } = self;
        for block in vertices.owned.iter_mut() {
            block.clear();
        }
        for block in track_blocks.owned.iter_mut() {
            *block = TrackBlock::ZERO;
        }
        let mut heights = SegmentHeights::new();
        let mut plot = PlotBlocks::empty();
        for index in window.clone() {
            let tracked = &problem.plots()[index];
            let point = estimate.track_point(problem, tracked);
            // A time bias can move the point into other segments of its track (never off it); near a shared
            // vertex, into the other half's.
            if !span.segments.contains(&point.vertex) {
                continue;
            }
            let radar = usize::from(tracked.radar);
            problem.chord_residual(estimate, tracked, &point, &mut heights, &mut plot);
            let squared = plot.squared_norm();
            let scale = problem.plot_scale(tracked);
            let (plot_cost, robust_weight) = loss.scaled(scale).apply(squared);
            if let Some((notes, limits)) = notes {
                notes.note(*limits, index, squared, scale, robust_weight == 0.0);
            }
            sums.cost += plot_cost;
            let outlier = problem.final_loss().scaled(scale).apply(squared).1 < 1.0;
            sums.statistics
                .add_plot(problem, estimate, tracked, &point, &plot.values, squared, outlier);
            if robust_weight == 0.0 {
                continue;
            }
            // The plot's own blocks, summed over its components, then spread with the robust weight w (rows
            // scaled by sqrt(w)) over its segment's two vertices: the point blocks once per plot rather than once
            // per component and vertex.
            plot.add_terms(
                robust_weight,
                &point.velocity,
                &mut sums.terms[radar],
                &mut sums.rhs[radar],
            );
            let (before, after) = (1.0 - point.weight, point.weight);
            let (weighted_before, weighted_after) = (robust_weight * before, robust_weight * after);
            let (first, second) = vertices.pair_mut(point.vertex);
            first.radars[radar] = true;
            second.radars[radar] = true;
            first.diagonal += plot.point * (weighted_before * before);
            second.diagonal += plot.point * (weighted_after * after);
            first.upper += plot.point * (weighted_before * after);
            first.rhs -= plot.point_rhs * weighted_before;
            second.rhs -= plot.point_rhs * weighted_after;
            for i in 0..M {
                first.terms[radar][i] += plot.point_terms[i] * weighted_before;
                second.terms[radar][i] += plot.point_terms[i] * weighted_after;
            }
            if plot.has_offset {
                first.offset += plot.point_offset * weighted_before;
                second.offset += plot.point_offset * weighted_after;
                let block = track_blocks.get_mut(usize::from(tracked.track));
                block.offset_diagonal += plot.offset * robust_weight;
                block.offset_rhs -= plot.offset_rhs * robust_weight;
                for i in 0..TERMS {
                    block.offset_terms[radar][i] += plot.offset_terms[i] * robust_weight;
                }
            }
        }
        for t in span.tracks.clone() {
            for k in span.own_vertices(&problem.tracks()[t]) {
                let (e, g) = problem.height_prior_residual(t, &estimate.vertices[k]);
                sums.cost += e * e;
                sums.statistics.add_prior(e * e);
                let block = vertices.get_mut(k);
                block.diagonal += g * g.transpose();
                block.rhs -= g * e;
            }
        }
    }
}

/// The step solved for, in the layout of an [`Estimate`].
pub(crate) type Step<const R: usize, S> = Estimate<R, S>;

/// The terms a workspace of `M` stored terms can estimate: the first `M` of [`Term::ALL`] (all of them for
/// [`TERMS`]; the azimuth bias alone for 1, the source's model, at a sixth of the per-vertex memory). A radar's
/// other terms are held at zero and reported as not estimated.
pub const fn stored_terms<const M: usize>() -> TermSet {
    TermSet::first(M)
}

impl<const R: usize, S: Storage, const M: usize> Default for NormalEquations<R, S, M> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const R: usize, S: Storage, const M: usize> NormalEquations<R, S, M> {
    pub fn new() -> Self {
        NormalEquations {
            vertices: Default::default(),
            tracks: Default::default(),
            terms: TermMatrix::zeros(),
            terms_rhs: [[0.0; TERMS]; R],
            raw_diagonal: [[0.0; TERMS]; R],
            fixed: [TermSet::NONE; R],
            time_gauge: None,
            consumed: true,
            term_step_sigmas: f64::INFINITY,
            statistics: ResidualStatistics::ZERO,
            gauge_weight: 0.0,
            halves: None,
        }
    }

    /// Builds `J^T W J` and `-J^T W e` at `estimate`, `W` the weights of `loss`, the two halves of the problem as
    /// `fork` runs them; returns the cost there.
    pub fn assemble(&mut self, problem: &Problem<R, S>, estimate: &Estimate<R, S>, loss: Loss, fork: &dyn Fork) -> f64 {
        self.assemble_into(problem, estimate, loss, fork, None, halves(problem))
    }

    /// [`Self::assemble`], noting in `cap_sides` the plots beyond the outlier cap or near it.
    pub(crate) fn assemble_noting(
        &mut self,
        problem: &Problem<R, S>,
        estimate: &Estimate<R, S>,
        loss: Loss,
        fork: &dyn Fork,
        cap_sides: &mut CapSides,
    ) -> f64 {
        self.assemble_into(problem, estimate, loss, fork, Some(cap_sides), halves(problem))
    }

    fn assemble_into(
        &mut self,
        problem: &Problem<R, S>,
        estimate: &Estimate<R, S>,
        loss: Loss,
        fork: &dyn Fork,
        cap_sides: Option<&mut CapSides>,
        halves: Halves,
    ) -> f64 {
        // Cannot fail: the problem's vertices and tracks fit the same storage.
        let _ = self.vertices.resize(problem.vertex_count(), VertexBlock::ZERO);
        let _ = self.tracks.resize(problem.tracks().len(), TrackBlock::ZERO);
        let fork = halves.fork(fork);
        let [first_window, second_window] = halves.windows(problem, estimate);
        let [first_span, second_span] = &halves.spans;
        let (first_vertices, second_vertices) = self.vertices.split_at_mut(first_span.vertices.end);
        let (first_tracks, second_tracks) = self.tracks.split_at_mut(first_span.tracks.end);
        let [first_notes, second_notes] = match cap_sides {
            Some(cap_sides) => cap_sides.start(problem, loss),
            None => [None, None],
        };
        // The second half's blocks of a shared vertex and its track.
        let mut shared_vertex = VertexBlock::ZERO;
        let mut shared_track = TrackBlock::ZERO;
        let mut spans = [
            SpanAssembly {
                span: first_span,
                window: first_window,
                vertices: SpanBlocks {
                    first: 0,
                    owned: first_vertices,
                    shared: None,
                },
                track_blocks: SpanBlocks {
                    first: 0,
                    owned: first_tracks,
                    shared: None,
                },
                sums: SpanSums::ZERO,
                notes: first_notes,
            },
            SpanAssembly {
                span: second_span,
                window: second_window,
                vertices: SpanBlocks {
                    first: first_span.vertices.end,
                    owned: second_vertices,
                    shared: halves.shared.map(|shared| (shared.vertex, &mut shared_vertex)),
                },
                track_blocks: SpanBlocks {
                    first: first_span.tracks.end,
                    owned: second_tracks,
                    shared: halves.shared.map(|shared| (shared.track, &mut shared_track)),
                },
                sums: SpanSums::ZERO,
                notes: second_notes,
            },
        ];
        let [first, second] = &mut spans;
        fork.join(&mut || first.assemble(problem, estimate, loss), &mut || {
            second.assemble(problem, estimate, loss)
        });
        let sums = spans.map(|span| span.sums);
        if let Some(shared) = halves.shared {
            self.vertices[shared.vertex].add(&shared_vertex);
            self.tracks[shared.track].add(&shared_track);
        }
        self.halves = Some(halves);

        self.terms = TermMatrix::zeros();
        self.terms_rhs = [[0.0; TERMS]; R];
        self.statistics = ResidualStatistics::ZERO;
        let mut cost = 0.0;
        for sums in &sums {
            cost += sums.cost;
            self.statistics.add(&sums.statistics);
            for (r, (block, rhs)) in sums.terms.iter().zip(&sums.rhs).enumerate() {
                for i in 0..TERMS {
                    self.terms_rhs[r][i] += rhs[i];
                    for (j, value) in block[i].iter().enumerate().skip(i) {
                        self.terms.add(r * TERMS + i, r * TERMS + j, *value);
                    }
                }
            }
        }
        // The plots filled the upper triangle of each radar's own block.
        let size = TermMatrix::<R>::SIZE;
        let flat = self.terms.flat_mut();
        for first in (0..R).map(|r| r * TERMS) {
            for i in first..first + TERMS {
                for j in i + 1..first + TERMS {
                    flat[j * size + i] = flat[i * size + j];
                }
            }
        }
        self.raw_diagonal =
            core::array::from_fn(|r| core::array::from_fn(|i| self.terms.get(r * TERMS + i, r * TERMS + i)));
        self.gauge_weight = 0.0;
        if let Some(members) = self.time_gauge {
            cost += self.add_time_gauge(&members, estimate);
        }
        for block in self.vertices.iter_mut() {
            block.gradient = block.rhs;
        }
        self.consumed = false;
        cost
    }

    /// The residuals at the estimate of the last assembly, or those [`Self::take_statistics`] took since.
    pub(crate) fn statistics(&self) -> &ResidualStatistics<R> {
        &self.statistics
    }

    /// Takes `statistics` (of the estimate a solve moved to without assembling there) for the report.
    pub(crate) fn take_statistics(&mut self, statistics: ResidualStatistics<R>) {
        self.statistics = statistics;
    }

    /// The cost of the time gauge's pseudo-observation at `estimate`, with the last assembly's weight.
    pub(crate) fn gauge_cost(&self, estimate: &Estimate<R, S>) -> f64 {
        let Some(members) = self.time_gauge else {
            return 0.0;
        };
        let sum: f64 = (0..R)
            .filter(|r| members[*r])
            .map(|r| estimate.radar_errors[r].time_bias_s)
            .sum();
        self.gauge_weight * sum * sum
    }

    /// Whether the system is no longer as assembled: [`Self::reduce`] (and so [`Self::solve`]) eliminates in place.
    pub fn is_consumed(&self) -> bool {
        self.consumed
    }

    /// Half the decrease of the cost's Gauss–Newton model along `step` solved from this system, `step . (-J^T e)
    /// / 2`: the cost is a sum of squares, whose model falls by `step . (-J^T e)` along an undamped step; the
    /// tolerances this is compared with were set on the half. Valid after [`Self::solve`], which keeps the
    /// assembled gradient.
    pub fn predicted_decrease(&self, problem: &Problem<R, S>, step: &Step<R, S>) -> f64 {
        let vertices: f64 = (0..problem.vertex_count())
            .map(|k| self.vertices[k].gradient.dot(&step.vertices[k]))
            .sum();
        let offsets: f64 = (0..problem.tracks().len())
            .map(|t| self.tracks[t].offset_rhs * step.altitude_offsets_m[t])
            .sum();
        let terms: f64 = (0..R)
            .flat_map(|r| Term::ALL.map(|term| self.terms_rhs[r][term.index()] * step.radar_errors[r].get(term)))
            .sum();
        0.5 * (vertices + offsets + terms)
    }

    /// Adds the pseudo-observation `sum of the members' time biases = 0`; returns its cost.
    fn add_time_gauge(&mut self, members: &[bool; R], estimate: &Estimate<R, S>) -> f64 {
        let indices = || (0..R).filter(|r| members[*r]).map(|r| global_index(r, Term::TimeBias));
        let count = indices().count();
        if count == 0 {
            return 0.0;
        }
        let information: f64 = indices().map(|i| self.terms.get(i, i)).sum::<f64>() / count as f64;
        let weight = GAUGE_WEIGHT * information.max(f64::MIN_POSITIVE);
        self.gauge_weight = weight;
        let sum: f64 = (0..R)
            .filter(|r| members[*r])
            .map(|r| estimate.radar_errors[r].time_bias_s)
            .sum();
        for i in indices() {
            for j in indices() {
                self.terms.add(i, j, weight);
            }
            self.terms_rhs[i / TERMS][Term::TimeBias.index()] -= weight * sum;
        }
        weight * sum * sum
    }

    /// Eliminates every track unknown from the damped system `N + lambda diag N` (in place: the vertex blocks
    /// are consumed), the two halves of the problem as `fork` runs them, and returns the reduced term system.
    /// `None` when a pivot is not positive definite.
    pub fn reduce(&mut self, problem: &Problem<R, S>, lambda: f64, fork: &dyn Fork) -> Option<Reduced<R, S>> {
        debug_assert_eq!(
            self.vertices.len(),
            problem.vertex_count(),
            "reduced before assembling this problem"
        );
        self.consumed = true;
        let mut reduced: Reduced<R, S> = Reduced {
            terms: self.terms,
            rhs: self.terms_rhs,
            offsets: Default::default(),
        };
        // Cannot fail: the problem's tracks fit the same storage.
        let _ = reduced.offsets.resize(problem.tracks().len(), EliminatedOffset::NONE);
        for i in 0..R * TERMS {
            let diagonal = reduced.terms.get(i, i);
            reduced.terms.add(i, i, lambda * diagonal);
        }
        // Held terms are replaced by identity rows before any solve, so their columns need no elimination: an
        // azimuth-only problem costs what it did before the other terms existed.
        // Terms beyond the first M are held (see `stored_terms`), so every free term has a stored column.
        let free: [[bool; M]; R] =
            core::array::from_fn(|r| core::array::from_fn(|i| !self.fixed[r].contains(Term::ALL[i])));
        let halves = self.halves.as_ref().expect("reduced after an assembly");
        let fork = halves.fork(fork);
        let [first_span, second_span] = &halves.spans;
        let (first_vertices, second_vertices) = self.vertices.split_at_mut(first_span.vertices.end);
        let (first_offsets, second_offsets) = reduced.offsets.split_at_mut(first_span.tracks.end);
        let mut spans = [
            SpanElimination::new(
                first_span,
                halves.shared,
                false,
                first_vertices,
                SpanBlocks {
                    first: 0,
                    owned: first_offsets,
                    shared: None,
                },
            ),
            SpanElimination::new(
                second_span,
                halves.shared,
                true,
                second_vertices,
                SpanBlocks {
                    first: first_span.tracks.end,
                    owned: second_offsets,
                    shared: None,
                },
            ),
        ];
        let [first, second] = &mut spans;
        let tracks = &self.tracks[..];
        fork.join(&mut || first.eliminate(problem, tracks, lambda, &free), &mut || {
            second.eliminate(problem, tracks, lambda, &free)
        });
        if !spans.iter().all(|span| span.solved) {
            return None;
        }
        for span in &spans {
            for (value, change) in reduced.terms.flat_mut().iter_mut().zip(span.terms.flat()) {
                *value += change;
            }
            for (value, change) in reduced.rhs.as_flattened_mut().iter_mut().zip(span.rhs.as_flattened()) {
                *value += change;
            }
        }
        if let Some(shared) = halves.shared {
            let [first_offset, second_offset] = spans.map(|span| span.shared_offset);
            let mut offset = first_offset;
            offset.add(&second_offset);
            if !self.eliminate_shared(problem, shared, offset, lambda, &free, &mut reduced) {
                return None;
            }
        }
        // The vertices' complement went to the upper triangle only; the rest of the matrix is symmetric.
        let flat = reduced.terms.flat_mut();
        let size = TermMatrix::<R>::SIZE;
        for row in 0..size {
            for column in row + 1..size {
                flat[column * size + row] = flat[row * size + column];
            }
        }
        Some(reduced)
    }

    /// Eliminates the shared vertex, damped and filled from both sides, and then its track's offset (`offset`,
    /// as far as both halves took it) into `reduced`; false when the pivot is not positive definite. Out of line,
    /// so that its complement's buffer is not on the stack while the halves run.
    #[inline(never)]
    fn eliminate_shared(
        &mut self,
        problem: &Problem<R, S>,
        shared: SharedVertex,
        mut offset: EliminatedOffset<R>,
        lambda: f64,
        free: &[[bool; M]; R],
        reduced: &mut Reduced<R, S>,
    ) -> bool {
        let vertex = shared.vertex;
        let (before, rest) = self.vertices.split_at_mut(vertex);
        let (block, after) = rest.split_at_mut(1);
        let (previous, block, next) = (&before[vertex - 1], &mut block[0], &after[0]);
        damp(&mut block.diagonal, lambda);
        block.fill_from_previous(previous, free);
        block.fill_from_next(next, free);
        let mut complement = Complement::<R, M>::new();
        if !block.eliminate(&mut complement, &mut offset, free, &mut reduced.terms, &mut reduced.rhs) {
            return false;
        }
        complement.flush(&mut reduced.terms);
        reduced.offsets[shared.track] =
            offset.eliminate(&problem.tracks()[shared.track], &mut reduced.terms, &mut reduced.rhs);
        true
    }

    /// Solves the damped system into `step`, holding fixed terms at a zero step. Consumes the assembled
    /// system, and returns its reduced term matrix (the terms' information with every track unknown eliminated,
    /// damped by `lambda`); `None` when a pivot is not positive definite.
    pub fn solve(
        &mut self,
        problem: &Problem<R, S>,
        lambda: f64,
        fork: &dyn Fork,
        step: &mut Step<R, S>,
    ) -> Option<TermMatrix<R>> {
        let mut reduced = self.reduce(problem, lambda, fork)?;
        let information = reduced.terms;
        // Cannot fail: the problem's vertices and tracks fit the same storage.
        let _ = step.vertices.resize(problem.vertex_count(), Vector3::zeros());
        let _ = step.altitude_offsets_m.resize(problem.tracks().len(), 0.0);
        hold_fixed(&mut reduced.terms, &mut reduced.rhs, &self.fixed);
        let mut solution = reduced.rhs;
        if !cholesky_solve(&mut reduced.terms, solution.as_flattened_mut()) {
            return None;
        }
        self.term_step_sigmas = largest_step_in_sigmas(&reduced.terms, &solution, &self.fixed);
        for (r, errors) in step.radar_errors.iter_mut().enumerate() {
            for term in Term::ALL {
                *errors.get_mut(term) = solution[r][term.index()];
            }
        }
        let flat_solution = solution.as_flattened();
        let shared = self.halves.as_ref().and_then(|halves| halves.shared);
        for (t, track) in problem.tracks().iter().enumerate() {
            let offset = &reduced.offsets[t];
            let offset_step = if offset.pivot > 0.0 {
                let coupling: f64 = offset
                    .terms
                    .as_flattened()
                    .iter()
                    .zip(flat_solution)
                    .map(|(a, b)| a * b)
                    .sum();
                (offset.rhs - coupling) / offset.pivot
            } else {
                0.0
            };
            step.altitude_offsets_m[t] = offset_step;
            // Back substitution: x_k = D_k^-1 (z_k - U_k x_{k+1}) for a vertex eliminated before the next one,
            // x_k = D_k^-1 (z_k - U_{k-1}^T x_{k-1}) for one eliminated after it (a shared track's second
            // half), z_k the eliminated rhs less the eliminated offset and term columns times their steps.
            let vertices = &self.vertices;
            let eliminated_rhs = |k: usize| {
                let block = &vertices[k];
                let mut z = block.rhs - block.offset * offset_step;
                for r in (0..R).filter(|r| block.radars[*r]) {
                    for (column, value) in block.terms[r].iter().zip(&solution[r]) {
                        z -= column * *value;
                    }
                }
                z
            };
            // The vertex eliminated last: the shared one, or the track's last.
            let last = shared
                .filter(|shared| shared.track == t)
                .map_or(track.first_vertex + track.vertex_count - 1, |shared| shared.vertex);
            let at_last = vertices[last].diagonal * eliminated_rhs(last);
            step.vertices[last] = at_last;
            let mut next = at_last;
            for k in (track.first_vertex..last).rev() {
                next = vertices[k].diagonal * (eliminated_rhs(k) - vertices[k].upper * next);
                step.vertices[k] = next;
            }
            let mut previous = at_last;
            for k in last + 1..track.first_vertex + track.vertex_count {
                previous = vertices[k].diagonal * (eliminated_rhs(k) - vertices[k - 1].upper.transpose() * previous);
                step.vertices[k] = previous;
            }
        }
        Some(information)
    }

    /// The largest free-term step of the last [`Self::solve`] in standard deviations of that term (under the
    /// damped system, so close to the covariance's once the damping is small); infinite when no term is free.
    pub fn term_step_sigmas(&self) -> f64 {
        self.term_step_sigmas
    }

    /// Diagonal of the term block before elimination: the information each term's plots hold on their own.
    pub fn raw_term_diagonal(&self) -> TermValues<f64, R> {
        self.raw_diagonal
    }
}

/// The term system left once the track unknowns are eliminated, and what back substitution needs of the
/// offsets.
#[derive(Clone, Debug)]
pub struct Reduced<const R: usize, S: Storage> {
    /// Schur complement over the radar terms: their information with every track unknown marginalised.
    pub terms: TermMatrix<R>,
    pub rhs: TermValues<f64, R>,
    offsets: S::Tracks<EliminatedOffset<R>>,
}

/// A track's altitude offset once its vertices are eliminated: its pivot, right-hand side and coupling to the
/// terms, what back substitution needs of it. A zero pivot for a track without one (no Mode C). While the
/// vertices are being eliminated, the same sums so far.
#[derive(Clone, Copy, Debug)]
struct EliminatedOffset<const R: usize> {
    pivot: f64,
    rhs: f64,
    terms: TermValues<f64, R>,
}

impl<const R: usize> EliminatedOffset<R> {
    const NONE: Self = EliminatedOffset {
        pivot: 0.0,
        rhs: 0.0,
        terms: [[0.0; TERMS]; R],
    };

    /// The offset's sums before any vertex is eliminated: as assembled, damped by `lambda`.
    fn damped(block: &TrackBlock<R>, lambda: f64) -> Self {
        EliminatedOffset {
            pivot: block.offset_diagonal * (1.0 + lambda),
            rhs: block.offset_rhs,
            terms: block.offset_terms,
        }
    }

    /// Adds what the other half's vertices took from the same offset.
    fn add(&mut self, other: &Self) {
        self.pivot += other.pivot;
        self.rhs += other.rhs;
        for (value, other) in self.terms.as_flattened_mut().iter_mut().zip(other.terms.as_flattened()) {
            *value += other;
        }
    }

    /// Eliminates the offset of `track`, its vertices eliminated, into the term system; returns what back
    /// substitution needs of it ([`Self::NONE`] for a track without an offset to estimate).
    fn eliminate(self, track: &Track, terms: &mut TermMatrix<R>, rhs: &mut TermValues<f64, R>) -> Self {
        if !track.has_pressure_altitude || self.pivot <= 0.0 {
            return Self::NONE;
        }
        let flat = self.terms.as_flattened();
        for i in 0..R * TERMS {
            if flat[i] == 0.0 {
                continue;
            }
            for j in 0..R * TERMS {
                terms.add(i, j, -flat[i] * flat[j] / self.pivot);
            }
            rhs[i / TERMS][i % TERMS] -= flat[i] * (self.rhs / self.pivot);
        }
        self
    }
}

impl<const R: usize, const M: usize> VertexBlock<R, M> {
    /// Carries the eliminated previous vertex of the track into this one: `L = U_prev^T D_prev^-1` (the previous
    /// block's diagonal already holds `D_prev^-1`).
    fn fill_from_previous(&mut self, previous: &Self, free: &[[bool; M]; R]) {
        let lower = previous.upper.transpose() * previous.diagonal;
        self.fill(previous, &lower, &previous.upper, free);
    }

    /// Carries the eliminated next vertex of the track into this one, the mirror of
    /// [`Self::fill_from_previous`]: `L = U D_next^-1`, `U` this block's coupling to the next vertex.
    fn fill_from_next(&mut self, next: &Self, free: &[[bool; M]; R]) {
        let lower = self.upper * next.diagonal;
        let coupling = self.upper.transpose();
        self.fill(next, &lower, &coupling, free);
    }

    /// Subtracts `lower` times the eliminated neighbour's columns, and `lower coupling` (`coupling` the
    /// neighbour's coupling to this vertex) from the diagonal.
    fn fill(&mut self, neighbour: &Self, lower: &Matrix3<f64>, coupling: &Matrix3<f64>, free: &[[bool; M]; R]) {
        self.diagonal -= lower * coupling;
        for r in (0..R).filter(|r| neighbour.radars[*r]) {
            self.radars[r] = true;
            for i in (0..M).filter(|i| free[r][*i]) {
                self.terms[r][i] -= lower * neighbour.terms[r][i];
            }
        }
        self.offset -= lower * neighbour.offset;
        self.rhs -= lower * neighbour.rhs;
    }

    /// Eliminates this vertex, damped and filled from its eliminated neighbours: its diagonal becomes `D^-1`,
    /// and its Schur complement goes to `complement` (and through it to `terms`), `offset` and `rhs`. False when
    /// the pivot is not positive definite.
    fn eliminate(
        &mut self,
        complement: &mut Complement<R, M>,
        offset: &mut EliminatedOffset<R>,
        free: &[[bool; M]; R],
        terms: &mut TermMatrix<R>,
        rhs: &mut TermValues<f64, R>,
    ) -> bool {
        let Some(pivot) = Cholesky::new(self.diagonal) else {
            return false;
        };
        self.diagonal = pivot.inverse();
        let offset_scaled = self.diagonal * self.offset;
        offset.pivot -= self.offset.dot(&offset_scaled);
        offset.rhs -= offset_scaled.dot(&self.rhs);
        if complement.columns_differ(&self.radars, free) {
            complement.flush(terms);
            complement.start(&self.radars, free);
        }
        complement.subtract(self, rhs, &mut offset.terms);
        true
    }
}

/// One half's share of an elimination: its tracks, the vertex blocks it owns (consumed in place) and its tracks'
/// eliminated offsets, and what eliminating them changes in the term system. A shared track's vertices are
/// eliminated towards the shared vertex, forwards in the first half and backwards in the second; the shared
/// vertex and the track's offset are left for when both are done.
struct SpanElimination<'a, const R: usize, const M: usize> {
    span: &'a Span,
    shared: Option<SharedVertex>,
    /// Whether this is the second half, which sweeps a shared track backwards.
    second: bool,
    vertices: &'a mut [VertexBlock<R, M>],
    offsets: SpanBlocks<'a, EliminatedOffset<R>>,
    /// The change to the term matrix (the vertices' part in its upper triangle only) and right-hand side.
    terms: TermMatrix<R>,
    rhs: TermValues<f64, R>,
    /// The shared track's offset as far as this half's vertices took it.
    shared_offset: EliminatedOffset<R>,
    /// False when a pivot was not positive definite.
    solved: bool,
}

impl<'a, const R: usize, const M: usize> SpanElimination<'a, R, M> {
    fn new(
        span: &'a Span,
        shared: Option<SharedVertex>,
        second: bool,
        vertices: &'a mut [VertexBlock<R, M>],
        offsets: SpanBlocks<'a, EliminatedOffset<R>>,
    ) -> Self {
        SpanElimination {
            span,
            shared,
            second,
            vertices,
            offsets,
            terms: TermMatrix::zeros(),
            rhs: [[0.0; TERMS]; R],
            shared_offset: EliminatedOffset::NONE,
            solved: false,
        }
    }

    /// Eliminates the span's vertices and offsets from the system damped by `lambda`, over the `free` term
    /// columns; `track_blocks` are every track's.
    fn eliminate<S: Storage>(
        &mut self,
        problem: &Problem<R, S>,
        track_blocks: &[TrackBlock<R>],
        lambda: f64,
        free: &[[bool; M]; R],
    ) {
        let mut complement = Complement::<R, M>::new();
        for t in self.span.tracks.clone() {
            let track = &problem.tracks()[t];
            let shared = self.shared.filter(|shared| shared.track == t);
            let own = self.span.own_vertices(track);
            let damped = || EliminatedOffset::damped(&track_blocks[t], lambda);
            let (mut offset, vertices, backwards) = match (shared, self.second) {
                (None, _) => (damped(), own, false),
                // The shared vertex is the first half's, but eliminated last.
                (Some(shared), false) => (damped(), own.start..shared.vertex, false),
                // The first half's share of the offset holds its assembled sums.
                (Some(_), true) => (EliminatedOffset::NONE, own, true),
            };
            if !self.sweep(vertices, backwards, &mut complement, &mut offset, lambda, free) {
                return;
            }
            complement.flush(&mut self.terms);
            if shared.is_some() {
                self.shared_offset = offset;
            } else {
                *self.offsets.get_mut(t) = offset.eliminate(track, &mut self.terms, &mut self.rhs);
            }
        }
        self.solved = true;
    }

    /// Eliminates the vertices `vertices` of one track in turn, forwards (each filled from the one before) or
    /// backwards (from the one after); false when a pivot is not positive definite.
    fn sweep(
        &mut self,
        vertices: Range<usize>,
        backwards: bool,
        complement: &mut Complement<R, M>,
        offset: &mut EliminatedOffset<R>,
        lambda: f64,
        free: &[[bool; M]; R],
    ) -> bool {
        let local = vertices.start - self.span.vertices.start..vertices.end - self.span.vertices.start;
        let blocks = &mut self.vertices[local];
        let count = blocks.len();
        for step in 0..count {
            let index = if backwards { count - 1 - step } else { step };
            // Damped as assembled: the system solved is `N + lambda diag N` whichever way it is eliminated.
            damp(&mut blocks[index].diagonal, lambda);
            if step > 0 {
                if backwards {
                    let (head, tail) = blocks.split_at_mut(index + 1);
                    head[index].fill_from_next(&tail[0], free);
                } else {
                    let (head, tail) = blocks.split_at_mut(index);
                    tail[0].fill_from_previous(&head[index - 1], free);
                }
            }
            if !blocks[index].eliminate(complement, offset, free, &mut self.terms, &mut self.rhs) {
                return false;
            }
        }
        true
    }
}

/// The marginal covariance of the radar terms and which of them the data determine.
#[derive(Clone, Copy, Debug)]
pub struct TermCovariance<const R: usize> {
    /// Covariance over the observable free terms (unit residual variance); zero rows and columns elsewhere.
    pub covariance: TermMatrix<R>,
    /// Per radar, the free terms the data determine.
    pub observable: [TermSet; R],
    /// Per radar, its undetermined free terms and the free terms sharing their undetermined direction (correlated
    /// with one by at least [`COLLINEAR_CORRELATION`]): which term of such a group absorbs the others' errors is
    /// the data's accident, so the one to hold is chosen among all of them.
    pub collinear: [TermSet; R],
}

/// Correlation (under the probe's tiny ridge) from which a free term counts as sharing an undetermined term's
/// direction: an azimuth bias undetermined beside an eccentricity that only just passes, when every aircraft is
/// seen over a narrow sector, correlates with it near one; independent terms stay far below.
pub const COLLINEAR_CORRELATION: f64 = 0.5;

/// Which of the free terms (`free`) the information matrix `reduced` (undamped Schur complement) determines,
/// judged against `raw`, the information their plots hold before the other unknowns are eliminated.
pub fn observable_covariance<const R: usize>(
    reduced: &TermMatrix<R>,
    raw: &TermValues<f64, R>,
    free: &[TermSet; R],
) -> TermCovariance<R> {
    // Probe: a tiny ridge keeps the matrix invertible; a term whose variance the ridge alone bounds, or that keeps
    // too little of its own information, is unobservable. Then invert again over the observable terms only.
    let mut probe = *reduced;
    let mut rhs = [[0.0; TERMS]; R];
    for (i, information) in raw.as_flattened().iter().enumerate() {
        probe.add(i, i, OBSERVABILITY_PROBE * information);
    }
    let fixed: [TermSet; R] = core::array::from_fn(|r| free[r].complement());
    hold_fixed(&mut probe, &mut rhs, &fixed);
    let mut observable = [TermSet::NONE; R];
    let mut inverse = probe;
    if cholesky_invert(&mut inverse) {
        for r in 0..R {
            for term in free[r].iter() {
                let i = global_index(r, term);
                if raw[r][term.index()] > 0.0
                    && inverse.get(i, i) * raw[r][term.index()] < 1.0 / OBSERVABILITY_THRESHOLD
                {
                    observable[r].insert(term);
                }
            }
        }
    }
    let unobservable: [TermSet; R] = core::array::from_fn(|r| observable[r].complement());
    let collinear: [TermSet; R] = core::array::from_fn(|r| {
        let flagged = free[r].without(observable[r]);
        let mut group = flagged;
        for term in free[r].iter() {
            let i = global_index(r, term);
            let shares = flagged.iter().any(|other| {
                let j = global_index(r, other);
                let product = inverse.get(i, i) * inverse.get(j, j);
                product > 0.0 && libm::fabs(inverse.get(i, j)) >= COLLINEAR_CORRELATION * libm::sqrt(product)
            });
            if shares {
                group.insert(term);
            }
        }
        group
    });
    let mut covariance = *reduced;
    hold_fixed(&mut covariance, &mut rhs, &unobservable);
    if !cholesky_invert(&mut covariance) {
        covariance = TermMatrix::zeros();
    }
    for (r, held) in unobservable.iter().enumerate() {
        for term in held.iter() {
            let i = global_index(r, term);
            covariance.flat_mut()[i * TermMatrix::<R>::SIZE + i] = 0.0;
        }
    }
    TermCovariance {
        covariance,
        observable,
        collinear,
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

/// Replaces the rows and columns of fixed terms by identity rows, so their step is zero.
fn hold_fixed<const R: usize>(matrix: &mut TermMatrix<R>, rhs: &mut TermValues<f64, R>, fixed: &[TermSet; R]) {
    let size = TermMatrix::<R>::SIZE;
    let flat = matrix.flat_mut();
    for r in 0..R {
        for term in fixed[r].iter() {
            let i = global_index(r, term);
            for j in 0..size {
                flat[i * size + j] = 0.0;
                flat[j * size + i] = 0.0;
            }
            flat[i * size + i] = 1.0;
            rhs[r][term.index()] = 0.0;
        }
    }
}

/// In-place Cholesky factorisation `A = L L^T` of the dense term matrix (lower triangle of `matrix` becomes L).
/// nalgebra's dense decompositions need a compile-time size or an allocator; the term block's size `R TERMS` is
/// neither in a generic `no_std` context. Returns false when the matrix is not positive definite.
fn cholesky_factor<const R: usize>(matrix: &mut TermMatrix<R>) -> bool {
    let n = TermMatrix::<R>::SIZE;
    let a = matrix.flat_mut();
    for j in 0..n {
        let mut diagonal = a[j * n + j];
        for k in 0..j {
            diagonal -= a[j * n + k] * a[j * n + k];
        }
        if !diagonal.is_finite() || diagonal <= 0.0 {
            return false;
        }
        let pivot = libm::sqrt(diagonal);
        a[j * n + j] = pivot;
        for i in j + 1..n {
            let mut value = a[i * n + j];
            for k in 0..j {
                value -= a[i * n + k] * a[j * n + k];
            }
            a[i * n + j] = value / pivot;
        }
    }
    true
}

/// Forward and back substitution with the factor from [`cholesky_factor`].
fn cholesky_substitute(factor: &[f64], n: usize, x: &mut [f64]) {
    for i in 0..n {
        let mut value = x[i];
        for k in 0..i {
            value -= factor[i * n + k] * x[k];
        }
        x[i] = value / factor[i * n + i];
    }
    for i in (0..n).rev() {
        let mut value = x[i];
        for k in i + 1..n {
            value -= factor[k * n + i] * x[k];
        }
        x[i] = value / factor[i * n + i];
    }
}

/// The largest `|step_i| / sqrt((A^-1)_ii)` over the free terms, from the factor `L` of `A` (lower triangle of
/// `factor`, from [`cholesky_factor`]): `(A^-1)_ii` is the squared norm of `L^-1 e_i`, one forward substitution
/// that starts at row `i`. Infinite when no term is free.
fn largest_step_in_sigmas<const R: usize>(
    factor: &TermMatrix<R>,
    step: &TermValues<f64, R>,
    fixed: &[TermSet; R],
) -> f64 {
    let n = TermMatrix::<R>::SIZE;
    let l = factor.flat();
    let mut largest = f64::NEG_INFINITY;
    let mut column = [[0.0; TERMS]; R];
    for r in 0..R {
        for term in Term::ALL.into_iter().filter(|term| !fixed[r].contains(*term)) {
            let i = global_index(r, term);
            let y = column.as_flattened_mut();
            let mut variance = 0.0;
            for row in i..n {
                let mut value = if row == i { 1.0 } else { 0.0 };
                for k in i..row {
                    value -= l[row * n + k] * y[k];
                }
                y[row] = value / l[row * n + row];
                variance += y[row] * y[row];
            }
            largest = largest.max(libm::fabs(step[r][term.index()]) / libm::sqrt(variance));
        }
    }
    if largest == f64::NEG_INFINITY {
        f64::INFINITY
    } else {
        largest
    }
}

/// Solves `matrix x = rhs` in place of `rhs` (the matrix is consumed).
fn cholesky_solve<const R: usize>(matrix: &mut TermMatrix<R>, rhs: &mut [f64]) -> bool {
    if !cholesky_factor(matrix) {
        return false;
    }
    cholesky_substitute(matrix.flat(), TermMatrix::<R>::SIZE, rhs);
    rhs.iter().all(|x| x.is_finite())
}

/// Replaces a symmetric positive definite matrix by its inverse.
fn cholesky_invert<const R: usize>(matrix: &mut TermMatrix<R>) -> bool {
    let n = TermMatrix::<R>::SIZE;
    let mut factor = *matrix;
    if !cholesky_factor(&mut factor) {
        return false;
    }
    let inverse = matrix.flat_mut();
    let mut column = [[0.0; TERMS]; R];
    for j in 0..n {
        let x = column.as_flattened_mut();
        x.fill(0.0);
        x[j] = 1.0;
        cholesky_substitute(factor.flat(), n, x);
        for i in 0..n {
            inverse[i * n + j] = x[i];
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solve::InTurn;

    /// Dividing the tracks in halves anywhere, between tracks or inside one, solves the same system as not
    /// dividing them: the same cost, steps and term information to rounding, damped and undamped. With time
    /// biases of seconds, plots near a shared vertex fall in the other half's segments.
    #[cfg(feature = "sim")]
    #[test]
    fn a_division_anywhere_solves_the_undivided_system() {
        extern crate std;
        use crate::problem::ProblemConfig;
        use crate::scenario::build_problem;
        use crate::sim::{Scenario, TestOptions};
        use crate::solve::fork::halves_at;
        use crate::solve::report::{free_terms, time_gauge, ResidualStatistics};
        use crate::storage::Fixed;
        use rand_core::SeedableRng;
        use std::boxed::Box;

        type Mixed = Fixed<16, 512, 4096>;
        let scenario = Scenario::<4, 16, 8>::mixed(&TestOptions::default(), 3).expect("fits");
        let noise = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(5);
        let problem: Box<Problem<4, Mixed>> =
            Box::new(build_problem(&scenario, &noise, ProblemConfig::default()).expect("fits"));
        let mut estimate = Box::new(Estimate::from_plots(&*problem));
        for (r, errors) in estimate.radar_errors.iter_mut().enumerate() {
            errors.time_bias_s = [2.5, -3.0, 0.7, -1.2][r];
            errors.azimuth_bias_rad = 1e-3 * r as f64;
            errors.range_bias_m = 30.0;
        }
        // One workspace throughout, as a solver keeps it: each assembly clears what the one before left.
        let mut normal = Box::new(NormalEquations::<4, Mixed>::new());
        // As a solve sets them: the terms the plots can determine, and the time gauge.
        let free = free_terms(&*problem, TermSet::ALL);
        normal.fixed = free.map(TermSet::complement);
        normal.time_gauge = time_gauge(&*problem, &free).1;
        let mut solve = |vertex: usize, lambda: f64| {
            let loss = problem.final_loss();
            let halves = halves_at(&*problem, vertex);
            let cost = normal.assemble_into(&problem, &estimate, loss, &InTurn, None, halves.clone());
            // Assembled couplings to the next vertex are symmetric (sums of `g g^T`); made not, so that a
            // transposition in the mirrored sweep or its back substitution shows. A coupling `P` added with
            // `|P| I` on both vertices' diagonals adds a positive semi-definite matrix: the system stays definite.
            for k in 1..normal.vertices.len() {
                let (head, tail) = normal.vertices.split_at_mut(k);
                let (block, next) = (&mut head[k - 1], &mut tail[0]);
                let size = 1e-3 * block.diagonal.amax();
                let (east_north, north_east) = (size * (1.0 + (k % 3) as f64), -size);
                block.upper[(0, 1)] += east_north;
                block.upper[(1, 0)] += north_east;
                let bound = libm::fabs(east_north) + libm::fabs(north_east);
                for axis in 0..3 {
                    block.diagonal[(axis, axis)] += bound;
                    next.diagonal[(axis, axis)] += bound;
                }
            }
            let (pass_cost, _) = ResidualStatistics::at_divided(&problem, &estimate, &InTurn, &halves);
            let mut step = estimate.clone();
            let information = normal
                .solve(&problem, lambda, &InTurn, &mut step)
                .unwrap_or_else(|| panic!("definite at {vertex} {lambda}"));
            (halves, cost, pass_cost, step, information)
        };
        let tracks = problem.tracks();
        let mut shared_tracks = 0;
        for lambda in [1e-6, 1e-3] {
            let (_, whole_cost, whole_pass_cost, whole_step, whole_information) = solve(problem.vertex_count(), lambda);
            // The cost-alone pass against the whole problem's own sum (the assembly adds the time gauge's).
            assert!((whole_pass_cost - problem.cost(&estimate)).abs() <= 1e-12 * whole_pass_cost);
            let largest = |values: &mut dyn Iterator<Item = f64>| values.fold(0.0, |a: f64, b| a.max(b.abs()));
            let vertex_scale = largest(&mut whole_step.vertices.iter().flat_map(|v| v.iter().copied()));
            let offset_scale = largest(&mut whole_step.altitude_offsets_m.iter().copied());
            let divisions = tracks.iter().flat_map(|track| {
                let last = track.first_vertex + track.vertex_count - 1;
                [
                    track.first_vertex,
                    track.first_vertex + 1,
                    (track.first_vertex + last) / 2,
                    last - 1,
                    last,
                ]
            });
            for vertex in divisions {
                let (halves, cost, pass_cost, step, information) = solve(vertex, lambda);
                shared_tracks += usize::from(halves.shared.is_some());
                assert!(
                    (cost - whole_cost).abs() <= 1e-9 * whole_cost,
                    "at {vertex}: {cost} vs {whole_cost}"
                );
                assert!(
                    (pass_cost - whole_pass_cost).abs() <= 1e-9 * whole_pass_cost,
                    "at {vertex}: {pass_cost}"
                );
                for (got, want) in step.vertices.iter().zip(whole_step.vertices.iter()) {
                    assert!(
                        (got - want).amax() <= 1e-9 * vertex_scale,
                        "at {vertex}: {got} vs {want}"
                    );
                }
                for (got, want) in step.altitude_offsets_m.iter().zip(whole_step.altitude_offsets_m.iter()) {
                    assert!(
                        (got - want).abs() <= 1e-9 * offset_scale,
                        "at {vertex}: {got} vs {want}"
                    );
                }
                for (got, want) in step.radar_errors.iter().zip(&whole_step.radar_errors) {
                    for term in Term::ALL {
                        let (got, want) = (got.get(term), want.get(term));
                        assert!(
                            (got - want).abs() <= 1e-9 * want.abs(),
                            "at {vertex}: {term:?} {got} vs {want}"
                        );
                    }
                }
                let size = TermMatrix::<4>::SIZE;
                for i in 0..size {
                    for j in 0..size {
                        let scale = libm::sqrt(whole_information.get(i, i) * whole_information.get(j, j));
                        let difference = information.get(i, j) - whole_information.get(i, j);
                        assert!(
                            difference.abs() <= 1e-9 * scale,
                            "at {vertex}: ({i}, {j}) off by {difference}"
                        );
                    }
                }
            }
        }
        assert!(
            shared_tracks >= 2 * 2 * tracks.len(),
            "divisions inside tracks: {shared_tracks}"
        );
    }

    #[test]
    fn cholesky_inverse_of_a_known_matrix() {
        // A = M M^T + n I for a fixed M is symmetric positive definite; A A^-1 must be the identity.
        let mut matrix = TermMatrix::<2>::zeros();
        let n = TermMatrix::<2>::SIZE;
        let m = |i: usize, j: usize| ((i * 7 + j * 3) % 5) as f64 - 2.0;
        for i in 0..n {
            for j in 0..n {
                let value: f64 = (0..n).map(|k| m(i, k) * m(j, k)).sum::<f64>() + if i == j { n as f64 } else { 0.0 };
                matrix.add(i, j, value);
            }
        }
        let mut inverse = matrix;
        assert!(cholesky_invert(&mut inverse));
        for i in 0..n {
            for j in 0..n {
                let product: f64 = (0..n).map(|k| matrix.get(i, k) * inverse.get(k, j)).sum();
                let identity = if i == j { 1.0 } else { 0.0 };
                assert!((product - identity).abs() < 1e-12, "({i},{j}) = {product}");
            }
        }
        let mut rhs: [f64; 12] = core::array::from_fn(|i| i as f64 - 3.0);
        let expected: [f64; 12] = core::array::from_fn(|i| (0..n).map(|k| inverse.get(i, k) * rhs[k]).sum());
        let mut factor = matrix;
        assert!(cholesky_solve(&mut factor, &mut rhs));
        for (x, e) in rhs.iter().zip(&expected) {
            assert!((x - e).abs() < 1e-12);
        }
    }

    /// The excess of the kept sides over the capped cost is, summed over every plot, the loss of the side the
    /// assembly had the plot on less its loss at the estimate: zero for plots that stay on their side, and counted
    /// for a plot carried out from near the cap and for one brought back from far beyond it.
    #[cfg(feature = "sim")]
    #[test]
    fn the_kept_sides_cost_what_the_assembly_saw() {
        use crate::storage::Fixed;

        let (_, problem) = crate::solve::tests::straight_flight();
        let solved = Estimate::from_plots(&problem);
        // Plot 0's segment moved east by `shift_m`, and the plot's residual norm (sigmas) there.
        let tracked = &problem.plots()[0];
        let moved = |shift_m: f64| {
            let mut estimate = solved.clone();
            let (k, _) = problem.locate(tracked, 0.0);
            estimate.vertices[k].x += shift_m;
            estimate.vertices[k + 1].x += shift_m;
            estimate
        };
        let norm_at = |shift_m: f64| libm::sqrt(problem.plot_residual(&moved(shift_m), tracked).squared_norm());
        let shift_for = |norm: f64| {
            let (mut low, mut high) = (0.0, 50_000.0);
            for _ in 0..60 {
                let middle = 0.5 * (low + high);
                if norm_at(middle) < norm {
                    low = middle;
                } else {
                    high = middle;
                }
            }
            low
        };
        let threshold = crate::problem::DEFAULT_OUTLIER_THRESHOLD_SIGMA;
        let (inside, outside) = (shift_for(threshold - 1.0), shift_for(threshold + 1.0));
        let far_beyond = shift_for(threshold + 6.0);
        assert!(norm_at(0.0) < threshold - CAP_SIDES_MARGIN && inside < outside && outside < far_beyond);
        // Every plot's kept-side loss less its loss at `estimate`, its side taken at `assembled`.
        let reference =
            |assembled: &Estimate<4, Fixed<1, 256, 2048>>, estimate: &Estimate<4, Fixed<1, 256, 2048>>| -> f64 {
                problem
                    .plots()
                    .iter()
                    .map(|plot| {
                        let loss = problem.final_loss().scaled(problem.plot_scale(plot));
                        let before = loss.apply(problem.plot_residual(assembled, plot).squared_norm());
                        let squared = problem.plot_residual(estimate, plot).squared_norm();
                        let (now, weight) = loss.apply(squared);
                        match (before.1 == 0.0, weight == 0.0) {
                            (false, true) => squared - now,
                            (true, false) => loss.apply(f64::INFINITY).0 - now,
                            _ => 0.0,
                        }
                    })
                    .sum()
            };

        let mut normal = NormalEquations::<4, Fixed<1, 256, 2048>>::new();
        let mut cap_sides = CapSides::new();
        let excess = |cap_sides: &CapSides, shift_m: f64| cap_sides.excess_of_kept_sides(&problem, &moved(shift_m));
        for (assembled, evaluated) in [
            (inside, inside),
            (inside, outside),
            (outside, inside),
            (far_beyond, inside),
        ] {
            normal.assemble_noting(
                &problem,
                &moved(assembled),
                problem.final_loss(),
                &InTurn,
                &mut cap_sides,
            );
            let expected = reference(&moved(assembled), &moved(evaluated));
            let got = excess(&cap_sides, evaluated).expect("a few plots noted");
            // The reference takes exact heights, the pass its chord heights: millimetres apart.
            assert!(
                (got - expected).abs() <= 1e-3,
                "{assembled} -> {evaluated}: {got} vs {expected}"
            );
            assert_eq!(got > 0.0, assembled != evaluated, "{assembled} -> {evaluated}: {got}");
        }
        // Without a cap, nothing can be said.
        normal.assemble_noting(
            &problem,
            &moved(inside),
            crate::problem::Loss::Squared,
            &InTurn,
            &mut cap_sides,
        );
        assert_eq!(excess(&cap_sides, outside), None);
    }
}
