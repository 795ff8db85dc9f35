//! The solve: a window's selected tracks as a core problem in storage sized to the window, warm-started, solved
//! by LM or Hooke–Jeeves; and what the station keeps of it ([`Solution`]).

use azbias_core::plot::Plot;
use azbias_core::problem::{Problem, ProblemConfig, ProblemError, RadarGeometry};
use azbias_core::radar::{Radar, RadarErrors, SensorKind};
use azbias_core::solve::fork::RayonWithWaiter;
use azbias_core::solve::hooke_jeeves::{HookeJeeves, HookeJeevesConfig};
use azbias_core::solve::lm::{LevenbergMarquardt, LmConfig};
use azbias_core::solve::{Estimate, SolveReport, Termination};
use azbias_core::storage::Growable;
use rand_core::SeedableRng;

use super::SolverKind;
use super::MAX_RADARS;
use crate::associate::TrackKey;
/// Seed of the Hooke–Jeeves perturbations (fixed: the same plots give the same report).
const HOOKE_JEEVES_SEED: u64 = 0x5eed_a2b1;

/// What a station keeps of its last solve: for warm starts and for drawing (`estimate --svg`). Positions are in
/// the system frame (ENU at the radar sites' centroid, m).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Solution {
    pub tracks: Vec<SolvedTrack>,
    /// The window's azimuth bias per radar (rad), where it was observable.
    pub biases_rad: Vec<Option<f64>>,
    /// The window's whole error estimate per radar (unobservable and unestimated terms zero): the next solve of
    /// the same window starts from it.
    pub errors: Vec<azbias_core::radar::RadarErrors>,
    /// Radar sites in the system frame (the references, which have none of their own, are left out).
    pub sites: Vec<[f64; 3]>,
}

/// One aircraft of a solve.
#[derive(Clone, Debug, PartialEq)]
pub struct SolvedTrack {
    pub key: TrackKey,
    pub vertex_times_s: Vec<f64>,
    pub vertices: Vec<[f64; 3]>,
    pub altitude_offset_m: f64,
    /// Its plots, radars' and position references' (whose range and azimuth residuals are from the reference's
    /// arbitrary site: `estimate --svg` draws them on the map only); empty unless the station was asked to keep
    /// them ([`super::Station::keep_solved_plots`]).
    pub plots: Vec<SolvedPlot>,
}

/// One plot of a solve, placed where its radar measured it and where it lies after bias correction (both at the
/// elevation of the reconstructed track), with its residuals against the solved track.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolvedPlot {
    pub radar: u8,
    pub time_s: f64,
    pub measured: [f64; 3],
    pub corrected: [f64; 3],
    /// The plot's own slant range (m) and azimuth (rad, clockwise from north), as measured.
    pub range_m: f64,
    pub azimuth_rad: f64,
    /// Measured minus the solved track's point as the radar sees it: the radar's whole error plus noise.
    pub before: PlotResiduals,
    /// The same after correcting the measurement for the radar's estimated errors: noise, and what the model
    /// misses.
    pub after: PlotResiduals,
}

/// A plot's residuals in the radar's own terms.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PlotResiduals {
    /// Azimuth (rad, wrapped to (-pi, pi]).
    pub azimuth_rad: f64,
    /// Slant range (m).
    pub range_m: f64,
}

impl PlotResiduals {
    /// The residuals of a measured `range_m`, `azimuth_rad` against the point `local` (the radar's ENU frame).
    fn of(range_m: f64, azimuth_rad: f64, local: &nalgebra::Vector3<f64>) -> PlotResiduals {
        let predicted_azimuth = local.x.atan2(local.y);
        let turn = std::f64::consts::TAU;
        let mut azimuth = (azimuth_rad - predicted_azimuth).rem_euclid(turn);
        if azimuth > std::f64::consts::PI {
            azimuth -= turn;
        }
        PlotResiduals {
            azimuth_rad: azimuth,
            range_m: range_m - local.norm(),
        }
    }
}

pub(super) struct SolveInput<'a> {
    pub(super) radars: &'a [Radar],
    pub(super) tracks: &'a [(TrackKey, Vec<Plot>)],
    pub(super) vertex_spacing_s: f64,
    pub(super) solver: SolverKind,
    pub(super) initial_biases_rad: &'a [f64],
    pub(super) warm: Option<&'a Solution>,
    /// Whether the solution keeps every plot with its residuals (for drawing; megabytes on a busy window).
    pub(super) keep_plots: bool,
}

pub(super) struct SolveOutcome {
    pub(super) radars: Vec<azbias_core::solve::RadarEstimate>,
    pub(super) termination: Termination,
    pub(super) iterations: usize,
    pub(super) residual_variance: f64,
    pub(super) time_bias_gauge: azbias_core::solve::TimeBiasGauge,
    pub(super) aircraft: usize,
    pub(super) plots: usize,
    /// Plots of tracks the problem could not take (beyond its 16-bit track or vertex index).
    pub(super) left_out_plots: usize,
    pub(super) solution: Solution,
}

/// The storage of a station's solves, kept from one period to the next: its buffers grow to the largest window
/// solved, and a busy window's are tens of megabytes, which a new allocation per solve would have the kernel
/// fault in and zero again.
#[derive(Default)]
pub struct Workspace(Option<Capacity>);

impl std::fmt::Debug for Workspace {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Workspace")
    }
}

/// A workspace of the smallest radar capacity that fits (the dense term blocks cost R^2 per vertex).
enum Capacity {
    Four(Box<Parts<4>>),
    Eight(Box<Parts<8>>),
    Sixteen(Box<Parts<MAX_RADARS>>),
}

struct Parts<const R: usize> {
    problem: Problem<R, Growable>,
    lm: LevenbergMarquardt<R, Growable>,
    hooke_jeeves: Option<HookeJeeves<R, Growable>>,
}

impl<const R: usize> Parts<R> {
    fn new(radars: &[Radar], config: ProblemConfig) -> Result<Box<Self>, ProblemError> {
        let problem = Problem::new(radars, config)?;
        Ok(Box::new(Parts {
            problem,
            // The passes over the plots and the tracks' elimination in two halves on rayon's pool (RAYON_NUM_THREADS
            // sets its size; 1 keeps a solve on one core). The results do not depend on it. The station solves one
            // window at a time, so a waiter may hold the second core for each solve's length.
            lm: LevenbergMarquardt::with_fork(&RayonWithWaiter),
            hooke_jeeves: None,
        }))
    }

    /// Whether these parts' problem is over `radars` and `config`.
    fn fits(&self, radars: &[Radar], config: ProblemConfig) -> bool {
        *self.problem.config() == config && self.problem.radars().iter().map(|geometry| &geometry.radar).eq(radars)
    }

    /// These parts with an empty problem over `radars` and `config`: the kept one if it is of the same.
    fn reset(parts: &mut Option<Box<Self>>, radars: &[Radar], config: ProblemConfig) -> Result<(), ProblemError> {
        match parts {
            Some(kept) if kept.fits(radars, config) => kept.problem.clear(),
            _ => *parts = Some(Parts::new(radars, config)?),
        }
        Ok(())
    }
}

/// The configuration of the problem `input` is solved in.
fn problem_config(input: &SolveInput<'_>) -> ProblemConfig {
    ProblemConfig {
        vertex_spacing_s: input.vertex_spacing_s,
        ..ProblemConfig::default()
    }
}

/// Solves `input` in `workspace`; a panic in the solve is contained (see [`contained`]).
pub(super) fn solve_dispatch(input: &SolveInput<'_>, workspace: &mut Workspace) -> Result<SolveOutcome, SolveError> {
    contained(workspace, |workspace| solve_in_capacity(input, workspace))
}

/// Why a window was not solved.
#[derive(Debug, PartialEq)]
pub(super) enum SolveError {
    /// The core refused the problem.
    Problem(ProblemError),
    /// The solve panicked: a bug, reported on standard error by the panic hook.
    Panicked,
}

impl SolveError {
    /// Its key in the report's `counters.solve_errors`.
    pub(super) fn counter_name(&self) -> String {
        match self {
            SolveError::Problem(error) => format!("{error:?}"),
            SolveError::Panicked => "Panicked".to_owned(),
        }
    }
}

/// Runs `solve` in `workspace`. A panic becomes [`SolveError::Panicked`] and leaves a new workspace (the solve
/// takes its parts out while it runs, so this is only a guard against one that did not), so that a bug costs the
/// station the window it struck: the plots stay buffered, and the station starts the next solve cold.
fn contained(
    workspace: &mut Workspace,
    solve: impl FnOnce(&mut Workspace) -> Result<SolveOutcome, ProblemError>,
) -> Result<SolveOutcome, SolveError> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| solve(workspace))) {
        Ok(outcome) => outcome.map_err(SolveError::Problem),
        Err(_) => {
            *workspace = Workspace::default();
            Err(SolveError::Panicked)
        }
    }
}

/// The solve in the parts of the smallest radar capacity that holds `input`'s radars.
fn solve_in_capacity(input: &SolveInput<'_>, workspace: &mut Workspace) -> Result<SolveOutcome, ProblemError> {
    let config = problem_config(input);
    macro_rules! in_capacity {
        ($variant:ident, $radars:expr) => {{
            let mut parts = match workspace.0.take() {
                Some(Capacity::$variant(parts)) => Some(parts),
                _ => None,
            };
            let result = Parts::<$radars>::reset(&mut parts, input.radars, config);
            let outcome = result.and_then(|()| solve(input, parts.as_deref_mut().expect("reset parts")));
            workspace.0 = parts.map(Capacity::$variant);
            outcome
        }};
    }
    match input.radars.len() {
        0..=4 => in_capacity!(Four, 4),
        5..=8 => in_capacity!(Eight, 8),
        _ => in_capacity!(Sixteen, MAX_RADARS),
    }
}

fn solve<const R: usize>(input: &SolveInput<'_>, parts: &mut Parts<R>) -> Result<SolveOutcome, ProblemError> {
    let problem = &mut parts.problem;
    let warm = warm_solution(input, input.radars.len());
    let earlier = warm.map_or(&[][..], |warm| &warm.tracks[..]);
    let mut keys = Vec::new();
    // Per track of the problem, the earlier solve's track it continues.
    let mut continuing = Vec::new();
    let mut left_out_plots = 0;
    for (key, plots) in input.tracks {
        // Two tracks of this window never continue the same one.
        let continued = continued_track(earlier, *key, plots, problem.radars())
            .filter(|track| track.key == *key || !keys.contains(&track.key));
        let earlier_vertex_times = continued.map_or(&[][..], |track| &track.vertex_times_s[..]);
        match problem.add_continuing_track(plots, earlier_vertex_times) {
            // A continuing Mode-3/A track keeps its earlier key, so that the next solve finds it again.
            Ok(_) => {
                keys.push(continued.map_or(*key, |track| track.key));
                continuing.push(continued);
            }
            // A degenerate track is left out, and one that does not fit is counted; the others are still solved.
            Err(ProblemError::TrackTooShort) => {}
            Err(ProblemError::TooManyTracks | ProblemError::TooManyVertices | ProblemError::TooManyPlots) => {
                left_out_plots += plots.len();
            }
            Err(error) => return Err(error),
        }
    }
    let problem = &parts.problem;
    let mut estimate = match warm {
        Some(warm) => warm_start(problem, warm, &continuing),
        None => cold_start(problem, input.initial_biases_rad),
    };
    let report: SolveReport<R> = match input.solver {
        SolverKind::Lm => {
            let config = if warm.is_some() {
                LmConfig::warm()
            } else {
                LmConfig::default()
            };
            parts.lm.solve(problem, &mut estimate, &config)
        }
        SolverKind::HookeJeeves => {
            let solver = parts
                .hooke_jeeves
                .get_or_insert_with(|| HookeJeeves::with_fork(&RayonWithWaiter));
            let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(HOOKE_JEEVES_SEED);
            solver.solve(problem, &mut estimate, &HookeJeevesConfig::default(), &mut rng)
        }
    };
    let solution = solution_of(problem, &estimate, &keys, &report, input.keep_plots);
    Ok(SolveOutcome {
        radars: report.radars.iter().copied().collect(),
        termination: report.termination,
        iterations: report.iterations,
        residual_variance: report.residual_variance,
        time_bias_gauge: report.time_bias_gauge,
        aircraft: problem.tracks().len(),
        plots: problem.plots().len(),
        left_out_plots,
        solution,
    })
}

/// The start of a solve without an earlier one: from the plots, the radars at the configured initial azimuth
/// biases.
fn cold_start<const R: usize>(problem: &Problem<R, Growable>, initial_biases_rad: &[f64]) -> Estimate<R, Growable> {
    let mut estimate = Estimate::from_plots(problem);
    for (i, bias) in initial_biases_rad.iter().enumerate().take(R) {
        estimate.radar_errors[i].azimuth_bias_rad = *bias;
    }
    estimate
}

/// The start of a solve from what the `warm` solution knew, and the plots for the rest. The window has usually
/// slid by a period since: every radar starts from its last errors and each track that is `continuing` an
/// earlier one from its altitude offset; the vertices start on the least-squares polyline through the plots
/// corrected by both, and those the old track spanned (its kept vertices, see `Problem::add_continuing_track`)
/// at the old polyline's position. LM then needs only a few iterations.
fn warm_start<const R: usize>(
    problem: &Problem<R, Growable>,
    warm: &Solution,
    continuing: &[Option<&SolvedTrack>],
) -> Estimate<R, Growable> {
    let mut errors = [RadarErrors::default(); R];
    errors[..warm.errors.len()].copy_from_slice(&warm.errors);
    // A new aircraft's Mode C starts at the mean offset of the others: most of it is the weather, common to all.
    let measured: Vec<f64> = warm
        .tracks
        .iter()
        .map(|track| track.altitude_offset_m)
        .filter(|o| *o != 0.0)
        .collect();
    let typical_offset = measured.iter().sum::<f64>() / measured.len().max(1) as f64;
    let offsets: Vec<f64> = continuing
        .iter()
        .zip(problem.tracks())
        .map(|(old, track)| match old {
            Some(old) => old.altitude_offset_m,
            None if track.has_pressure_altitude => typical_offset,
            None => 0.0,
        })
        .collect();
    // Vertices within an earlier track's span take the earlier polyline's position there.
    let mut known = vec![None; problem.vertex_count()];
    for (track, old) in problem.tracks().iter().zip(continuing) {
        if let Some(old) = old {
            for k in track.vertices() {
                known[k] = old.position_at(problem.vertex_times()[k]);
            }
        }
    }
    Estimate::from_corrected_plots(problem, &errors, &offsets, &known)
}

/// How far (m, horizontally) a Mode-3/A-only track's plot may lie from an earlier track of the same code, at the
/// plot's time, for the two to be the same aircraft: radar biases and noise are hundreds of metres, aircraft
/// sharing a code (7000, 2000) are usually tens of kilometres apart.
const CONTINUATION_GATE_M: f64 = 3000.0;

/// The earlier solve's track of the same aircraft: by its Mode S address, or, for a Mode-3/A-only track (whose
/// key names its first plot in the window, which moves as the window slides on), the earlier track of the same
/// code that passes within [`CONTINUATION_GATE_M`] of its first plot inside the earlier track's span.
fn continued_track<'a>(
    earlier: &'a [SolvedTrack],
    key: TrackKey,
    plots: &[Plot],
    geometries: &[RadarGeometry],
) -> Option<&'a SolvedTrack> {
    let TrackKey::Mode3A { code, .. } = key else {
        return earlier.iter().find(|track| track.key == key);
    };
    let candidates = earlier
        .iter()
        .filter(|track| matches!(track.key, TrackKey::Mode3A { code: earlier_code, .. } if earlier_code == code));
    let mut nearest: Option<(f64, &SolvedTrack)> = None;
    for track in candidates {
        let Some((plot, position)) = plots
            .iter()
            .find_map(|plot| track.position_at(plot.time_s).map(|position| (plot, position)))
        else {
            continue;
        };
        let geometry = &geometries[usize::from(plot.radar)];
        let elevation = plot.altitude.map_or(0.0, |altitude| {
            geometry.elevation_for_height(plot.range_m, altitude.metres())
        });
        let measured = geometry.system_from_polar(plot.range_m, plot.azimuth_rad, elevation);
        let distance = (measured - position).xy().norm();
        if distance < CONTINUATION_GATE_M && nearest.is_none_or(|(best, _)| distance < best) {
            nearest = Some((distance, track));
        }
    }
    nearest.map(|(_, track)| track)
}

/// The last solution, if it is of the same sensors.
fn warm_solution<'a>(input: &SolveInput<'a>, sensors: usize) -> Option<&'a Solution> {
    input.warm.filter(|warm| warm.errors.len() == sensors)
}

impl SolvedTrack {
    /// The polyline's position at `time_s` (system frame), if the track spans that time.
    fn position_at(&self, time_s: f64) -> Option<nalgebra::Vector3<f64>> {
        let times = &self.vertex_times_s;
        let after = times.partition_point(|t| *t < time_s);
        if after == times.len() || (after == 0 && times.first() != Some(&time_s)) {
            return None;
        }
        let end = nalgebra::Vector3::from(self.vertices[after]);
        if after == 0 || times[after] == time_s {
            return Some(end);
        }
        let start = nalgebra::Vector3::from(self.vertices[after - 1]);
        let weight = (time_s - times[after - 1]) / (times[after] - times[after - 1]);
        Some(start + (end - start) * weight)
    }
}

fn solution_of<const R: usize>(
    problem: &Problem<R, Growable>,
    estimate: &Estimate<R, Growable>,
    keys: &[TrackKey],
    report: &SolveReport<R>,
    keep_plots: bool,
) -> Solution {
    let geometries = problem.radars();
    let tracks = problem
        .tracks()
        .iter()
        .zip(keys)
        .enumerate()
        .map(|(t, (track, key))| SolvedTrack {
            key: *key,
            vertex_times_s: problem.vertex_times()[track.vertices()].to_vec(),
            vertices: track.vertices().map(|k| estimate.vertices[k].into()).collect(),
            altitude_offset_m: estimate.altitude_offsets_m[t],
            plots: problem.plots()[track.plots()]
                .iter()
                .filter(|_| keep_plots)
                .map(|tracked| {
                    let radar = &geometries[usize::from(tracked.radar)];
                    let local = radar.local(&estimate.track_point(problem, tracked).position);
                    let elevation = local.z.atan2(local.x.hypot(local.y));
                    let errors = &estimate.radar_errors[usize::from(tracked.radar)];
                    let (corrected_range_m, corrected_azimuth_rad) = (
                        errors.corrected_range_m(tracked.range_m),
                        errors.corrected_azimuth_rad(tracked.azimuth_rad),
                    );
                    SolvedPlot {
                        radar: tracked.radar,
                        time_s: tracked.time_s,
                        measured: radar
                            .system_from_polar(tracked.range_m, tracked.azimuth_rad, elevation)
                            .into(),
                        corrected: radar
                            .system_from_polar(corrected_range_m, corrected_azimuth_rad, elevation)
                            .into(),
                        range_m: tracked.range_m,
                        azimuth_rad: tracked.azimuth_rad,
                        before: PlotResiduals::of(tracked.range_m, tracked.azimuth_rad, &local),
                        after: PlotResiduals::of(corrected_range_m, corrected_azimuth_rad, &local),
                    }
                })
                .collect(),
        })
        .collect();
    Solution {
        tracks,
        biases_rad: report.radars.iter().map(|radar| radar.azimuth_bias_rad()).collect(),
        errors: estimate.radar_errors[..geometries.len()].to_vec(),
        sites: geometries
            .iter()
            .filter(|geometry| geometry.radar.kind == SensorKind::Radar)
            .map(|radar| radar.system_from_polar(0.0, 0.0, 0.0).into())
            .collect(),
    }
}

#[cfg(test)]
mod tests;
