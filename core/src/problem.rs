//! A bias-estimation problem: radars, aircraft tracks and their plots, in bounded storage.
//!
//! Every aircraft is a track: a polyline whose vertices sit at uniformly spaced instants between its first and
//! last plot. All positions live in one *system frame*, the ENU frame at the centroid of the radar sites, so that
//! coordinates stay small and well scaled; each radar keeps the exact rigid transform from the system frame to its
//! own ENU frame. Plots are stored sorted by track, then time, so the plots that touch a vertex (those of its two
//! adjacent segments) form one contiguous run: that is what makes a coordinate move cost O(plots nearby).

use heapless::Vec;

use crate::storage::{Buffer, Storage};
use nalgebra::{Matrix3, Vector3};

use crate::geo::{Geodetic, LocalFrame};
use crate::math::{atan2, cos, sin, sqrt, wrap_pi};
use crate::plot::{Altitude, Plot};
use crate::radar::{Radar, SensorKind};

/// Vertex spacing used when the caller has no better idea (s). About two rotations of a slow radar: coarse enough
/// that each segment holds plots of every radar that sees the aircraft, fine enough for a standard-rate turn.
pub const DEFAULT_VERTEX_SPACING_S: f64 = 20.0;

/// Largest distance (m) a straight segment may leave between itself and a manoeuvring track's arc. A segment of
/// duration `T` under lateral acceleration `a` misses the arc by `a T^2 / 8` at its middle; vertices are spaced
/// so that this stays below a third of the 50 m range noise, and turn plots fit as well as straight ones.
pub const MAX_CHORD_ERROR_M: f64 = 15.0;

/// Half-width (s) of the window over which a track's acceleration is measured from its plots, for vertex
/// placement: long enough that plot noise does not look like a turn.
const ACCELERATION_WINDOW_S: f64 = 20.0;

/// How many standard deviations of the fits' noise a change of velocity must exceed to count as a manoeuvre.
const MANOEUVRE_SIGNIFICANCE: f64 = 3.0;

/// Fewest plots a segment in a manoeuvre may hold (see [`Problem::add_track`]).
pub const MIN_PLOTS_PER_MANOEUVRE_SEGMENT: usize = 2;

/// Fewest plots a track segment may hold: with fewer, a vertex is pinned by too little data.
pub const MIN_PLOTS_PER_SEGMENT: usize = 3;

/// Vertices a problem holds at most, over all its tracks, whatever its storage: a plot names its segment's first
/// vertex in 16 bits (two bytes a plot, which keep the paper-size problem within a radar-site processor's RAM).
/// At the default spacing that is 364 aircraft-hours.
pub const MAX_VERTICES: usize = u16::MAX as usize;
/// Tracks a problem holds at most, whatever its storage: a plot names its track in 16 bits.
pub const MAX_TRACKS: usize = u16::MAX as usize;
/// Plots a problem holds at most, whatever its storage: a segment names its first plot in 32 bits.
pub const MAX_PLOTS: usize = u32::MAX as usize;

/// Height assumed for aircraft that report no altitude (m above the ellipsoid), the centre of a weak prior.
pub const ASSUMED_HEIGHT_M: f64 = 6000.0;

/// Sigma of the weak prior that ties each vertex's height to its track's prior height (m). It only keeps the
/// normal matrix regular where the plots leave a height free (one radar, no Mode C); where two radars or an
/// altitude fix the height it weighs (sigma_data / 10 km)^2 of the data, which moves nothing measurable.
pub const HEIGHT_PRIOR_SIGMA_M: f64 = 10_000.0;

/// Mode C noise and modelling error assumed for the height residual (1-sigma, m): 25 ft quantisation plus
/// altimeter error; the weather offset itself is estimated per track.
pub const DEFAULT_ALTITUDE_SIGMA_M: f64 = 30.0;

/// How residuals are formed and weighted.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Weighting {
    /// Residuals in measurement space, each divided by its noise sigma: range / sigma_r, azimuth / sigma_az,
    /// height / sigma_h. The least-squares minimum is then the maximum-likelihood estimate.
    #[default]
    MaximumLikelihood,
    /// The source's geometric residual: distance (m) from the track point to the measurement circle, or to the
    /// measured 3-D point when the plot has an altitude. Every plot counts the same whatever its radar or range.
    Geometric,
}

/// Plot residual norm (in sigmas) beyond which the Huber loss of the first solve phase turns linear: a convex
/// loss that finds the tracks from a plots-only start without letting gross errors drag them.
pub const DEFAULT_HUBER_THRESHOLD_SIGMA: f64 = 3.0;

/// Plot residual norm (in sigmas) beyond which a plot counts as an outlier in the final cost and stops pulling
/// (reflections, false plots associated to a track, garbled replies). A Gaussian plot with three components lies
/// beyond 6 sigma with probability 5e-8, so clean data lose nothing.
pub const DEFAULT_OUTLIER_THRESHOLD_SIGMA: f64 = 6.0;

/// The loss applied to a plot's squared residual norm `n^2`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Loss {
    /// `n^2`: plain least squares, as the source.
    Squared,
    /// `n^2` up to `c`, then `2 c n - c^2`.
    Huber { threshold: f64 },
    /// `min(n^2, c^2)`: beyond `c` a plot adds a constant and no pull.
    Capped { threshold: f64 },
}

impl Loss {
    /// The same loss with its threshold multiplied by `factor`.
    pub fn scaled(self, factor: f64) -> Loss {
        match self {
            Loss::Squared => Loss::Squared,
            Loss::Huber { threshold } => Loss::Huber {
                threshold: threshold * factor,
            },
            Loss::Capped { threshold } => Loss::Capped {
                threshold: threshold * factor,
            },
        }
    }

    /// The loss of squared norm `squared`, and the weight the residual takes in the Gauss–Newton normal
    /// equations there (iteratively reweighted least squares).
    pub fn apply(&self, squared: f64) -> (f64, f64) {
        match *self {
            Loss::Squared => (squared, 1.0),
            Loss::Huber { threshold } if squared > threshold * threshold => {
                let norm = libm::sqrt(squared);
                (2.0 * threshold * norm - threshold * threshold, threshold / norm)
            }
            Loss::Capped { threshold } if squared > threshold * threshold => (threshold * threshold, 0.0),
            Loss::Huber { .. } | Loss::Capped { .. } => (squared, 1.0),
        }
    }
}

/// Settings of a problem.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ProblemConfig {
    pub weighting: Weighting,
    pub vertex_spacing_s: f64,
    pub altitude_sigma_m: f64,
    /// Robust estimation, thresholds in sigmas of the plot residual norm (for the geometric residual, times the
    /// default 50 m range sigma). The solvers first converge under a Huber loss at `huber_threshold_sigma`,
    /// then under the final cost, in which plots beyond `outlier_threshold_sigma` stop pulling
    /// ([`Loss::Capped`]). `None` for both: plain least squares, as the source.
    pub huber_threshold_sigma: Option<f64>,
    pub outlier_threshold_sigma: Option<f64>,
}

impl Default for ProblemConfig {
    fn default() -> Self {
        ProblemConfig {
            weighting: Weighting::MaximumLikelihood,
            vertex_spacing_s: DEFAULT_VERTEX_SPACING_S,
            altitude_sigma_m: DEFAULT_ALTITUDE_SIGMA_M,
            huber_threshold_sigma: Some(DEFAULT_HUBER_THRESHOLD_SIGMA),
            outlier_threshold_sigma: Some(DEFAULT_OUTLIER_THRESHOLD_SIGMA),
        }
    }
}

/// Why a problem could not take what it was given.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum ProblemError {
    TooManyRadars,
    TooManyTracks,
    TooManyVertices,
    TooManyPlots,
    /// A plot names a radar index the problem does not have.
    UnknownRadar,
    /// A track needs at least `2 * MIN_PLOTS_PER_SEGMENT` plots spanning some time.
    TrackTooShort,
    /// A plot carries a NaN or infinite value, or a non-positive range.
    InvalidPlot,
    InvalidConfig,
    /// A radar's noise sigmas, or a position reference's, are not positive and finite.
    InvalidSensor,
}

impl core::fmt::Display for ProblemError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            ProblemError::TooManyRadars => "more radars than the problem's capacity",
            ProblemError::TooManyTracks => "more tracks than the problem's capacity",
            ProblemError::TooManyVertices => "more track vertices than the problem's capacity",
            ProblemError::TooManyPlots => "more plots than the problem's capacity",
            ProblemError::UnknownRadar => "plot from a radar the problem does not know",
            ProblemError::TrackTooShort => "track needs at least two segments of plots spanning some time",
            ProblemError::InvalidPlot => "plot with a non-finite value or non-positive range",
            ProblemError::InvalidSensor => "a sensor's noise sigmas must be positive and finite",
            ProblemError::InvalidConfig => {
                "vertex spacing, altitude sigma and robust thresholds must be positive and finite"
            }
        })
    }
}

impl core::error::Error for ProblemError {}

/// A radar as the problem sees it: its noise, and where it stands in the system frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RadarGeometry {
    pub radar: Radar,
    /// Rotation from system-frame ENU to this radar's ENU.
    pub rotation: Matrix3<f64>,
    /// The radar's ENU coordinates of the system origin: `radar_enu = rotation * system + offset`.
    pub offset: Vector3<f64>,
}

impl RadarGeometry {
    /// A system-frame point in this radar's ENU frame. Inlined: every plot evaluation calls it.
    #[inline(always)]
    pub fn local(&self, system: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * system + self.offset
    }

    /// The system-frame point seen at `range`, `azimuth` and `elevation` (rad) from this radar.
    pub fn system_from_polar(&self, range_m: f64, azimuth_rad: f64, elevation_rad: f64) -> Vector3<f64> {
        let horizontal = range_m * cos(elevation_rad);
        let local = Vector3::new(
            horizontal * sin(azimuth_rad),
            horizontal * cos(azimuth_rad),
            range_m * sin(elevation_rad),
        );
        self.rotation.transpose() * (local - self.offset)
    }

    /// Elevation (rad) at which a target at slant range `range_m` has height `height_m` above the ellipsoid, on a
    /// sphere of the earth's local radius; used to place plots before the solvers refine everything.
    pub fn elevation_for_height(&self, range_m: f64, height_m: f64) -> f64 {
        let earth_radius = crate::geo::SPHERE_RADIUS_M;
        let site_radius = earth_radius + self.radar.site.height_m;
        let target_radius = earth_radius + height_m;
        let sin_elevation = (target_radius * target_radius - site_radius * site_radius - range_m * range_m)
            / (2.0 * range_m * site_radius);
        libm::asin(sin_elevation.clamp(-1.0, 1.0))
    }
}

/// One aircraft's polyline: where its vertices and plots are in the problem's storage.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Track {
    pub first_vertex: usize,
    pub vertex_count: usize,
    pub first_plot: usize,
    pub plot_count: usize,
    /// Whether any plot carries a pressure altitude, so the track has a weather offset to estimate.
    pub has_pressure_altitude: bool,
    /// Centre of the weak height prior on the track's vertices (m above the ellipsoid): the mean altitude of its
    /// plots, or [`ASSUMED_HEIGHT_M`] when none has one.
    pub prior_height_m: f64,
}

impl Track {
    pub fn vertices(&self) -> core::ops::Range<usize> {
        self.first_vertex..self.first_vertex + self.vertex_count
    }

    pub fn plots(&self) -> core::ops::Range<usize> {
        self.first_plot..self.first_plot + self.plot_count
    }
}

/// A stored plot with where its time stamp falls on its track: in the segment from vertex `vertex` to
/// `vertex + 1`. A radar's time-stamp bias moves the plot along the track, possibly into a neighbouring segment:
/// [`Problem::locate`] finds where it falls for a given bias.
///
/// The plot's fields are laid out flat rather than as a [`Plot`], whose altitude and radar index take 14 bytes
/// of padding between them: 56 bytes a plot with the azimuth's direction below, as many as a [`Plot`] and the
/// track fields took without it, which keeps the paper-size problem and a solver's workspace within a radar-site
/// processor's 256 KiB.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackedPlot {
    pub time_s: f64,
    pub range_m: f64,
    /// Set with the plot, like the direction derived from it below: a copy changed here would keep the old
    /// azimuth in its maximum-likelihood residual.
    pub azimuth_rad: f64,
    /// The altitude's metres, when `altitude_kind` says there is one.
    altitude_m: f64,
    altitude_kind: AltitudeKind,
    pub radar: u8,
    pub track: u16,
    pub vertex: u16,
    /// Elevation of the measured 3-D point for the geometric residual and a position reference's plots (plots
    /// with an altitude only). Single precision: 3 cm at 300 km, far below any plot's noise.
    pub elevation_rad: f32,
    /// Sine and cosine of the azimuth rounded to single precision: a direction `a0` within 6e-8 rad of the
    /// azimuth, from which the residual's azimuth difference is a small angle (see
    /// [`Self::azimuth_from_direction_rad`]).
    azimuth_direction: [f32; 2],
    /// The azimuth less the direction's angle `a0` (within 6e-8 rad, so single precision keeps it to 4e-15 rad).
    azimuth_less_direction_rad: f32,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum AltitudeKind {
    None,
    Pressure,
    Geometric,
}

impl TrackedPlot {
    /// `plot` on track `track`, with the elevation of its measured point; its segment is set once the track's
    /// vertices are placed.
    fn new(plot: &Plot, track: u16, elevation_rad: f64) -> Self {
        let (altitude_kind, altitude_m) = match plot.altitude {
            None => (AltitudeKind::None, 0.0),
            Some(Altitude::Pressure { metres }) => (AltitudeKind::Pressure, metres),
            Some(Altitude::Geometric { metres }) => (AltitudeKind::Geometric, metres),
        };
        let direction = [sin(plot.azimuth_rad) as f32, cos(plot.azimuth_rad) as f32];
        let direction_rad = atan2(f64::from(direction[0]), f64::from(direction[1]));
        TrackedPlot {
            time_s: plot.time_s,
            range_m: plot.range_m,
            azimuth_rad: plot.azimuth_rad,
            altitude_m,
            altitude_kind,
            radar: plot.radar,
            track,
            vertex: 0,
            elevation_rad: elevation_rad as f32,
            azimuth_direction: direction,
            azimuth_less_direction_rad: wrap_pi(plot.azimuth_rad - direction_rad) as f32,
        }
    }

    #[inline(always)]
    pub fn altitude(&self) -> Option<Altitude> {
        match self.altitude_kind {
            AltitudeKind::None => None,
            AltitudeKind::Pressure => Some(Altitude::Pressure {
                metres: self.altitude_m,
            }),
            AltitudeKind::Geometric => Some(Altitude::Geometric {
                metres: self.altitude_m,
            }),
        }
    }

    /// The plot as it was given.
    pub fn plot(&self) -> Plot {
        Plot {
            radar: self.radar,
            time_s: self.time_s,
            range_m: self.range_m,
            azimuth_rad: self.azimuth_rad,
            altitude: self.altitude(),
        }
    }

    /// The azimuth of local horizontal coordinates `(east, north)` less the plot's azimuth, in (-pi, pi]: the
    /// residual's angle without a full `atan2` where it is small. Rotated by the direction `a0`, the point's
    /// angle from `a0` is `atan(across / along)`, which for a tangent within 1/64 (0.9 degrees: every plot near
    /// its track) the odd series to the ninth power gives to rounding (the next term is below 1e-19 of it);
    /// beyond, `atan2` does. Both are exact in the direction's own angle `a0`, whatever its single
    /// precision did to its length, and the stored difference to the azimuth adds the rest.
    #[inline(always)]
    pub fn azimuth_from_direction_rad(&self, east: f64, north: f64) -> f64 {
        let [sin_a, cos_a] = self.azimuth_direction.map(f64::from);
        let along = north * cos_a + east * sin_a;
        let across = east * cos_a - north * sin_a;
        let from_direction = if along > 0.0 && libm::fabs(across) <= along * (1.0 / 64.0) {
            let t = across / along;
            let t2 = t * t;
            t * (1.0 + t2 * (-1.0 / 3.0 + t2 * (1.0 / 5.0 + t2 * (-1.0 / 7.0 + t2 * (1.0 / 9.0)))))
        } else {
            atan2(across, along)
        };
        wrap_pi(from_direction - f64::from(self.azimuth_less_direction_rad))
    }
}

/// Radars, tracks and plots: at most `R` radars, and tracks, vertices and plots in the buffers of `S`.
#[derive(Clone, Debug)]
pub struct Problem<const R: usize, S: Storage> {
    config: ProblemConfig,
    frame: LocalFrame,
    radars: Vec<RadarGeometry, R>,
    tracks: S::Tracks<Track>,
    plots: S::Plots<TrackedPlot>,
    /// Per vertex: the time it stands for (s of day).
    vertex_times: S::Vertices<f64>,
    /// Per vertex: index of the first plot of the segment that starts at it (the track's end for its last vertex).
    first_plot_of_segment: S::Vertices<u32>,
}

impl<const R: usize, S: Storage> Problem<R, S> {
    /// A problem over these radars, with no tracks yet. The system frame is the tangent frame at the sites'
    /// centroid.
    pub fn new(radars: &[Radar], config: ProblemConfig) -> Result<Self, ProblemError> {
        if radars.len() > R || radars.len() > usize::from(u8::MAX) {
            return Err(ProblemError::TooManyRadars);
        }
        let positive = |value: f64| value > 0.0 && value.is_finite();
        let sensor_ok = |radar: &Radar| match radar.kind {
            SensorKind::Radar => positive(radar.range_sigma_m) && positive(radar.azimuth_sigma_rad),
            SensorKind::PositionReference {
                horizontal_sigma_m,
                vertical_sigma_m,
            } => positive(horizontal_sigma_m) && positive(vertical_sigma_m),
        };
        if !radars.iter().all(sensor_ok) {
            return Err(ProblemError::InvalidSensor);
        }
        let threshold_ok =
            config.huber_threshold_sigma.is_none_or(positive) && config.outlier_threshold_sigma.is_none_or(positive);
        if !positive(config.vertex_spacing_s) || !positive(config.altitude_sigma_m) || !threshold_ok {
            return Err(ProblemError::InvalidConfig);
        }
        let frame = system_frame(radars);
        let mut geometries = Vec::new();
        for radar in radars {
            let (rotation, offset) = frame.transform_to(&LocalFrame::at(radar.site));
            // Cannot fail: the length was checked above.
            let _ = geometries.push(RadarGeometry {
                radar: *radar,
                rotation,
                offset,
            });
        }
        Ok(Problem {
            config,
            frame,
            radars: geometries,
            tracks: Default::default(),
            plots: Default::default(),
            vertex_times: Default::default(),
            first_plot_of_segment: Default::default(),
        })
    }

    /// Removes every track and plot, keeping the radars and the configuration: a caller that solves again and again
    /// (the daemon, each period) reuses the storage instead of building a new problem.
    pub fn clear(&mut self) {
        self.tracks.clear();
        self.plots.clear();
        self.vertex_times.clear();
        self.first_plot_of_segment.clear();
    }

    /// Adds one aircraft's plots (any order, any radars) as a new track and returns its index. On error nothing
    /// was added.
    ///
    /// Vertices are placed from the data: a new segment starts once the current one spans the configured spacing
    /// and holds at least [`MIN_PLOTS_PER_SEGMENT`] plots, so a gap in coverage becomes one long straight segment
    /// rather than vertices with nothing to pin them.
    pub fn add_track(&mut self, plots: &[Plot]) -> Result<usize, ProblemError> {
        self.add_continuing_track(plots, &[])
    }

    /// As [`Problem::add_track`], for an aircraft an earlier solve placed vertices on at `earlier_vertex_times`
    /// (the daemon's window sliding on): its interior vertices are kept wherever the plots still allow a segment
    /// there, and placement from the data resumes after the last of them. The earlier solution is then a start
    /// at its own minimum on every segment the windows share, where vertices placed afresh from the new first plot
    /// would all move and the earlier polyline would only approximate the new one.
    pub fn add_continuing_track(
        &mut self,
        plots: &[Plot],
        earlier_vertex_times: &[f64],
    ) -> Result<usize, ProblemError> {
        if self.tracks.len() >= self.tracks.max_len().min(MAX_TRACKS) {
            return Err(ProblemError::TooManyTracks);
        }
        if self.plots.len() + plots.len() > self.plots.max_len().min(MAX_PLOTS) {
            return Err(ProblemError::TooManyPlots);
        }
        for plot in plots {
            if usize::from(plot.radar) >= self.radars.len() {
                return Err(ProblemError::UnknownRadar);
            }
            let altitude_ok = match (self.radars[usize::from(plot.radar)].radar.kind, plot.altitude) {
                (SensorKind::PositionReference { .. }, Some(Altitude::Geometric { metres })) => metres.is_finite(),
                (SensorKind::PositionReference { .. }, _) => false,
                (SensorKind::Radar, altitude) => altitude.is_none_or(|a| a.metres().is_finite()),
            };
            let finite = plot.time_s.is_finite() && plot.azimuth_rad.is_finite() && plot.range_m.is_finite();
            if !finite || plot.range_m <= 0.0 || !altitude_ok {
                return Err(ProblemError::InvalidPlot);
            }
        }
        if plots.len() < 2 * MIN_PLOTS_PER_SEGMENT {
            return Err(ProblemError::TrackTooShort);
        }
        let track_index = self.tracks.len();
        let first_plot = self.plots.len();
        let first_vertex = self.vertex_times.len();
        for plot in plots {
            let radar = &self.radars[usize::from(plot.radar)];
            let elevation_rad = match (radar.radar.kind, plot.altitude) {
                (SensorKind::PositionReference { .. }, Some(altitude)) => {
                    self.exact_elevation(radar, plot.range_m, plot.azimuth_rad, altitude.metres())
                }
                (_, Some(altitude)) => radar.elevation_for_height(plot.range_m, altitude.metres()),
                (_, None) => 0.0,
            };
            // Cannot fail: capacity was checked above. Segment and weight are set once vertices are placed.
            let _ = self
                .plots
                .push(TrackedPlot::new(plot, track_index as u16, elevation_rad));
        }
        self.plots[first_plot..].sort_unstable_by(|a, b| a.time_s.total_cmp(&b.time_s));
        let stored = &self.plots[first_plot..];
        if stored[stored.len() - 1].time_s <= stored[0].time_s {
            self.plots.truncate(first_plot);
            return Err(ProblemError::TrackTooShort);
        }

        // Place vertices: the first at the first plot, the last at the last plot, and in between halfway between
        // the plot that completes a segment and the next one; segments are shorter where the track manoeuvres.
        let mut times: S::Vertices<f64> = Default::default();
        let push_time = |times: &mut S::Vertices<f64>, t: f64| times.push(t).map_err(|_| ProblemError::TooManyVertices);
        let chord_allowance_m = self.chord_allowance_m(stored);
        let (first_time, last_time) = (stored[0].time_s, stored[stored.len() - 1].time_s);
        // The earlier first and last vertices sat at that window's end plots, not where the track needed them.
        let mut earlier = earlier_vertex_times
            .get(1..earlier_vertex_times.len().saturating_sub(1))
            .unwrap_or_default()
            .iter()
            .copied()
            .filter(|t| *t > first_time && *t < last_time)
            .peekable();
        // The spacing depends only on where the segment starts: measured once per segment.
        let mut spacing_from: Option<(f64, f64)> = None;
        let result = (|| {
            push_time(&mut times, first_time)?;
            let mut in_segment = 0;
            for i in 0..stored.len() - 1 {
                in_segment += 1;
                let remaining = stored.len() - 1 - i;
                let segment_start = times[times.len() - 1];
                let (time, next_time) = (stored[i].time_s, stored[i + 1].time_s);
                let may_end = remaining >= MIN_PLOTS_PER_SEGMENT && next_time > time;
                let boundary = if earlier.peek().is_some() {
                    // An earlier vertex between this plot and the next, if its segment still holds enough plots
                    // (the first segment, pinned on one side only, the full number); otherwise it is dropped.
                    let mut passed = None;
                    while let Some(t) = earlier.next_if(|t| *t <= next_time) {
                        passed = Some(t).filter(|t| *t > time);
                    }
                    let fewest = if times.len() == 1 {
                        MIN_PLOTS_PER_SEGMENT
                    } else {
                        MIN_PLOTS_PER_MANOEUVRE_SEGMENT
                    };
                    passed.filter(|_| may_end && in_segment >= fewest)
                } else {
                    let spacing = match spacing_from {
                        Some((start, spacing)) if start == segment_start => spacing,
                        _ => {
                            let spacing = self.spacing_at(stored, segment_start, chord_allowance_m);
                            spacing_from = Some((segment_start, spacing));
                            spacing
                        }
                    };
                    // In a manoeuvre a segment may hold fewer plots: its vertices are still pinned by the plots of
                    // the segments on either side, and a longer chord would miss the arc.
                    let fewest = if spacing < self.config.vertex_spacing_s {
                        MIN_PLOTS_PER_MANOEUVRE_SEGMENT
                    } else {
                        MIN_PLOTS_PER_SEGMENT
                    };
                    let spans = time - segment_start >= spacing;
                    (spans && may_end && in_segment >= fewest).then_some(0.5 * (time + next_time))
                };
                if let Some(boundary) = boundary {
                    push_time(&mut times, boundary)?;
                    in_segment = 0;
                }
            }
            push_time(&mut times, last_time)
        })();
        if result.is_err() || first_vertex + times.len() > self.vertex_times.max_len().min(MAX_VERTICES) {
            self.plots.truncate(first_plot);
            return Err(ProblemError::TooManyVertices);
        }
        let segments = times.len() - 1;
        let mut segment = 0;
        for tracked in self.plots[first_plot..].iter_mut() {
            while segment + 1 < segments && tracked.time_s >= times[segment + 1] {
                segment += 1;
            }
            tracked.vertex = (first_vertex + segment) as u16;
        }
        let mut next_plot = first_plot;
        for k in 0..times.len() {
            while next_plot < self.plots.len() && usize::from(self.plots[next_plot].vertex) < first_vertex + k {
                next_plot += 1;
            }
            // Cannot fail: same length as the vertex times, checked above.
            let _ = self.first_plot_of_segment.push(next_plot as u32);
            let _ = self.vertex_times.push(times[k]);
        }
        let track_plots = &self.plots[first_plot..];
        let mut altitude_sum = 0.0;
        let mut altitude_count = 0;
        for tracked in track_plots {
            if let Some(altitude) = tracked.altitude() {
                altitude_sum += altitude.metres();
                altitude_count += 1;
            }
        }
        let has_pressure_altitude = track_plots
            .iter()
            .any(|p| matches!(p.altitude(), Some(Altitude::Pressure { .. })));
        let _ = self.tracks.push(Track {
            first_vertex,
            vertex_count: times.len(),
            first_plot,
            plot_count: plots.len(),
            has_pressure_altitude,
            prior_height_m: if altitude_count > 0 {
                altitude_sum / altitude_count as f64
            } else {
                ASSUMED_HEIGHT_M
            },
        });
        Ok(track_index)
    }

    /// Vertex spacing (s) for a segment starting at `time_s` of a track with `plots` (sorted by time): the
    /// configured spacing, shortened where the track manoeuvres so that the chord error stays within
    /// `chord_allowance_m` (the track's [`Self::chord_allowance_m`]).
    fn spacing_at(&self, plots: &[TrackedPlot], time_s: f64, chord_allowance_m: f64) -> f64 {
        // Measured at the start and at the middle of the longest segment, whose window reaches past its end: a
        // segment that starts on a straight leg must not run into a turn.
        let middle = time_s + 0.5 * self.config.vertex_spacing_s;
        let acceleration = self
            .acceleration_at(plots, time_s)
            .max(self.acceleration_at(plots, middle));
        if acceleration <= 0.0 {
            return self.config.vertex_spacing_s;
        }
        sqrt(8.0 * chord_allowance_m / acceleration).min(self.config.vertex_spacing_s)
    }

    /// How far a track's chords may leave its arc (m): [`MAX_CHORD_ERROR_M`], or a third of a position
    /// reference's horizontal sigma when the track has its reports (an ADS-B position is finer than the chord a
    /// radar's noise allows, and a turn's arc would then be off the polyline by more than a report's sigma).
    fn chord_allowance_m(&self, plots: &[TrackedPlot]) -> f64 {
        let mut allowance = MAX_CHORD_ERROR_M;
        for tracked in plots {
            if let SensorKind::PositionReference { horizontal_sigma_m, .. } =
                self.radars[usize::from(tracked.radar)].radar.kind
            {
                allowance = allowance.min(horizontal_sigma_m / 3.0);
            }
        }
        allowance
    }

    /// The magnitude of a track's acceleration around `time_s` (m/s^2), from its plots: the change between the
    /// velocities fitted to the plots before and after, using one radar's plots (each radar's bias offsets its
    /// plots, and mixing radars would look like a jump). Zero when no radar has enough plots on both sides.
    /// Position references are not used: their bad reports (a faulty position source, kilometres off, at 1 Hz)
    /// would make vertices where there is no manoeuvre, so that a few bad reports changed the whole track model.
    fn acceleration_at(&self, plots: &[TrackedPlot], time_s: f64) -> f64 {
        let from = plots.partition_point(|p| p.time_s < time_s - ACCELERATION_WINDOW_S);
        let to = plots.partition_point(|p| p.time_s <= time_s + ACCELERATION_WINDOW_S);
        let window = &plots[from..to];
        let mut counts = [0usize; R];
        for tracked in window {
            counts[usize::from(tracked.radar)] += 1;
        }
        let is_radar = |r: &usize| self.radars.get(*r).is_some_and(|g| g.radar.kind == SensorKind::Radar);
        let Some(radar) = (0..R).filter(is_radar).max_by_key(|r| counts[*r]) else {
            return 0.0;
        };
        let geometry = &self.radars[radar].radar;
        let velocity = |before: bool| {
            let mut fit = LineFit::default();
            let mut noise_squares = 0.0;
            for tracked in window
                .iter()
                .filter(|p| usize::from(p.radar) == radar && (p.time_s < time_s) == before)
            {
                fit.add(tracked.time_s - time_s, self.rough_position(tracked));
                let cross_range = tracked.range_m * geometry.azimuth_sigma_rad;
                noise_squares += geometry.range_sigma_m * geometry.range_sigma_m + cross_range * cross_range;
            }
            // The fitted velocity's variance from the plots' own noise (summed over the horizontal axes):
            // sigma^2 / sum (t - mean t)^2, with the plots' mean squared noise.
            fit.slope()
                .map(|slope| (slope, noise_squares / fit.count / fit.time_spread()))
        };
        match (velocity(true), velocity(false)) {
            (Some((before, before_variance)), Some((after, after_variance))) => {
                // A change of velocity within the fits' noise is no manoeuvre: plot noise alone would put an
                // apparent acceleration of half a m/s^2 on every straight leg, and a vertex every 13 s.
                let change_squared = (after - before).norm_squared();
                let noise_squared = before_variance + after_variance;
                if change_squared <= MANOEUVRE_SIGNIFICANCE * MANOEUVRE_SIGNIFICANCE * noise_squared {
                    0.0
                } else {
                    sqrt(change_squared - noise_squared) / ACCELERATION_WINDOW_S
                }
            }
            _ => 0.0,
        }
    }

    /// Elevation (rad) at which the point at `range_m`, `azimuth_rad` from `radar` has exactly `height_m` above
    /// the ellipsoid. The sphere of [`RadarGeometry::elevation_for_height`] is off by up to tens of metres of
    /// height at 300 km, more than a GNSS position's error, so a position reference's plots refine it: height
    /// grows with elevation at about `range` metres per radian, and three Newton steps reach a millimetre.
    fn exact_elevation(&self, radar: &RadarGeometry, range_m: f64, azimuth_rad: f64, height_m: f64) -> f64 {
        let mut elevation = radar.elevation_for_height(range_m, height_m);
        for _ in 0..3 {
            let point = radar.system_from_polar(range_m, azimuth_rad, elevation);
            let (height, _) = self.height_and_gradient(&point);
            elevation -= (height - height_m) / (range_m * cos(elevation));
        }
        elevation
    }

    /// Where a plot puts its aircraft before any estimation: its altitude, or the assumed height, fixes the
    /// elevation.
    fn rough_position(&self, tracked: &TrackedPlot) -> Vector3<f64> {
        let radar = &self.radars[usize::from(tracked.radar)];
        let height = tracked.altitude().map_or(ASSUMED_HEIGHT_M, |a| a.metres());
        radar.system_from_polar(
            tracked.range_m,
            tracked.azimuth_rad,
            radar.elevation_for_height(tracked.range_m, height),
        )
    }

    pub fn config(&self) -> &ProblemConfig {
        &self.config
    }

    /// The system frame all track positions are expressed in.
    pub fn frame(&self) -> &LocalFrame {
        &self.frame
    }

    pub fn radars(&self) -> &[RadarGeometry] {
        &self.radars
    }

    pub fn tracks(&self) -> &[Track] {
        &self.tracks
    }

    pub fn plots(&self) -> &[TrackedPlot] {
        &self.plots
    }

    pub fn vertex_count(&self) -> usize {
        self.vertex_times.len()
    }

    pub fn vertex_times(&self) -> &[f64] {
        &self.vertex_times
    }

    /// The plots whose residuals depend on vertex `vertex` of `track`: those of the segments on either side.
    pub fn plots_touching_vertex(&self, track: &Track, vertex: usize) -> core::ops::Range<usize> {
        let start = if vertex == track.first_vertex {
            track.first_plot
        } else {
            self.first_plot_of_segment[vertex - 1] as usize
        };
        let end = if vertex + 1 >= track.first_vertex + track.vertex_count {
            track.first_plot + track.plot_count
        } else {
            self.first_plot_of_segment[vertex + 1] as usize
        };
        start..end
    }

    /// Where `tracked` falls on its track once its time stamp is corrected by its radar's `time_bias_s`: the
    /// segment's first vertex `k` and the fraction `w` of the way to `k + 1` (the track point is
    /// `(1 - w) p[k] + w p[k + 1]`). Before the track's first vertex or after its last, `w` extrapolates the end
    /// segment, so the point moves on smoothly with the bias. Always inlined: with Hooke–Jeeves's two kinds of
    /// height source the compiler kept it out of line, a call per plot evaluation (3.5 % of its instructions).
    #[inline(always)]
    pub fn locate(&self, tracked: &TrackedPlot, time_bias_s: f64) -> (usize, f64) {
        let track = &self.tracks[usize::from(tracked.track)];
        let time = tracked.time_s - time_bias_s;
        let last_segment = track.first_vertex + track.vertex_count - 2;
        let mut k = usize::from(tracked.vertex);
        while k > track.first_vertex && time < self.vertex_times[k] {
            k -= 1;
        }
        while k < last_segment && time >= self.vertex_times[k + 1] {
            k += 1;
        }
        let (start, end) = (self.vertex_times[k], self.vertex_times[k + 1]);
        (k, (time - start) / (end - start))
    }

    /// The plots whose residuals depend on vertex `vertex` of `track` when no radar's time bias exceeds
    /// `max_time_bias_s` in magnitude: a contiguous run, since a track's plots are sorted by time stamp.
    pub fn plots_near_vertex(&self, track: &Track, vertex: usize, max_time_bias_s: f64) -> core::ops::Range<usize> {
        if max_time_bias_s == 0.0 {
            return self.plots_touching_vertex(track, vertex);
        }
        let plots = &self.plots[track.plots()];
        let last = track.first_vertex + track.vertex_count - 1;
        let start = if vertex == track.first_vertex {
            0
        } else {
            let from = self.vertex_times[vertex - 1] - max_time_bias_s;
            plots.partition_point(|p| p.time_s < from)
        };
        let end = if vertex == last {
            plots.len()
        } else {
            let to = self.vertex_times[vertex + 1] + max_time_bias_s;
            plots.partition_point(|p| p.time_s <= to)
        };
        track.first_plot + start..track.first_plot + end
    }

    /// Number of plots of each radar.
    pub fn plots_per_radar(&self) -> [usize; R] {
        let mut counts = [0; R];
        for tracked in self.plots.iter() {
            counts[usize::from(tracked.radar)] += 1;
        }
        counts
    }

    /// Geodetic height of a system-frame point, and its gradient with respect to that point.
    pub fn height_and_gradient(&self, system: &Vector3<f64>) -> (f64, Vector3<f64>) {
        let (height, up) = Geodetic::height_and_up_from_ecef(&self.frame.ecef_from_enu(system));
        (height, self.frame.ecef_to_enu() * up)
    }
}

/// Longest chord (m) along which [`ChordHeights`] interpolates: there its height is within 2 mm of the exact one
/// for any direction, climbs included (the error grows as the cube of the length: 0.03 mm at 5 km, 28 mm at
/// 50 km), a thousandth of a Mode C or GNSS height's sigma.
pub const MAX_INTERPOLATED_CHORD_M: f64 = 20_000.0;

/// Heights above the ellipsoid along a straight chord between two track vertices (system frame), from the exact
/// height and its gradient at both ends and the height at the middle: quadratic in the height, linear in the
/// gradient. The chord is straight in space, so its height is a smooth curve of the position along it, and three
/// heights fix it to the cube of the chord's length over the earth's radius squared. A segment's plots, tens of
/// them, then cost the assembly no geodesy of their own.
#[derive(Clone, Copy, Debug)]
pub struct ChordHeights {
    pub start: (f64, Vector3<f64>),
    pub end: (f64, Vector3<f64>),
    pub middle_height_m: f64,
}

impl ChordHeights {
    /// The height and its gradient `weight` of the way from the start to the end.
    #[inline]
    pub fn at(&self, weight: f64) -> (f64, Vector3<f64>) {
        let ((start, start_up), (end, end_up)) = (self.start, self.end);
        let before = 1.0 - weight;
        let height = start * before * (1.0 - 2.0 * weight)
            + self.middle_height_m * 4.0 * weight * before
            + end * weight * (2.0 * weight - 1.0);
        (height, start_up * before + end_up * weight)
    }
}

/// Least-squares straight line through points over time: its slope is the velocity.
#[derive(Clone, Copy, Debug, Default)]
struct LineFit {
    count: f64,
    time_sum: f64,
    time_squares: f64,
    position_sum: Vector3<f64>,
    product_sum: Vector3<f64>,
}

impl LineFit {
    fn add(&mut self, time_s: f64, position: Vector3<f64>) {
        self.count += 1.0;
        self.time_sum += time_s;
        self.time_squares += time_s * time_s;
        self.position_sum += position;
        self.product_sum += position * time_s;
    }

    /// `n sum (t - mean t)^2`, `n` the count.
    fn scaled_time_spread(&self) -> f64 {
        self.count * self.time_squares - self.time_sum * self.time_sum
    }

    /// `sum (t - mean t)^2`.
    fn time_spread(&self) -> f64 {
        self.scaled_time_spread() / self.count
    }

    /// The fitted velocity, with at least three points spread in time.
    fn slope(&self) -> Option<Vector3<f64>> {
        let spread = self.scaled_time_spread();
        (self.count >= MIN_PLOTS_PER_SEGMENT as f64 && spread > 0.0)
            .then(|| (self.product_sum * self.count - self.position_sum * self.time_sum) / spread)
    }
}

/// The system frame of a set of radars: the ENU frame on the ellipsoid below the centroid of their sites. The
/// daemon's association works in the same frame as the problems it builds.
pub fn system_frame(radars: &[Radar]) -> LocalFrame {
    let mut centroid = Vector3::zeros();
    for radar in radars {
        centroid += radar.site.to_ecef();
    }
    centroid /= radars.len().max(1) as f64;
    LocalFrame::at(Geodetic {
        height_m: 0.0,
        ..Geodetic::from_ecef(&centroid)
    })
}

/// Norm of a 3-vector without nalgebra's `ComplexField` dispatch (which is slow in unoptimised builds).
pub(crate) fn norm(v: &Vector3<f64>) -> f64 {
    sqrt(v.x * v.x + v.y * v.y + v.z * v.z)
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::f64::consts::PI;

    /// The azimuth difference from the plot's single-precision direction equals `atan2` less the azimuth to
    /// rounding, near the plot and far from it (where `atan2` takes over), through north and behind the radar.
    #[test]
    fn azimuth_from_the_direction_is_atan2_less_the_azimuth() {
        let mut worst: f64 = 0.0;
        for i in 0..720 {
            // Azimuths off the single-precision grid, and both ends of [0, 2 pi).
            let azimuth = match i {
                0 => 0.0,
                1 => 2.0 * PI - 1e-12,
                _ => f64::from(i) * (2.0 * PI / 720.0) + 1e-3 * libm::sin(f64::from(i)),
            };
            let plot = Plot {
                radar: 0,
                time_s: 0.0,
                range_m: 1e5,
                azimuth_rad: azimuth,
                altitude: None,
            };
            let tracked = TrackedPlot::new(&plot, 0, 0.0);
            for offset in [0.0, 1e-6, -3e-4, 0.01, -0.0155, 0.0157, 0.2, -1.5, 3.0, PI] {
                let theta = azimuth + offset;
                let range = 1.5e5;
                let (east, north) = (range * sin(theta), range * cos(theta));
                let expected = wrap_pi(atan2(east, north) - azimuth);
                let error = (tracked.azimuth_from_direction_rad(east, north) - expected).abs();
                // The same angle either side of the half turn.
                worst = worst.max(error.min((error - 2.0 * PI).abs()));
            }
        }
        assert!(worst < 1e-14, "worst {worst:e} rad");
    }

    #[test]
    fn a_tracked_plot_keeps_its_plot_in_as_many_bytes_as_before() {
        for altitude in [
            None,
            Some(Altitude::Pressure { metres: 9144.0 }),
            Some(Altitude::Geometric { metres: 10_100.5 }),
        ] {
            let plot = Plot {
                radar: 3,
                time_s: 43_200.125,
                range_m: 123_456.5,
                azimuth_rad: 1.25,
                altitude,
            };
            assert_eq!(TrackedPlot::new(&plot, 7, 0.01).plot(), plot);
        }
        assert_eq!(core::mem::size_of::<TrackedPlot>(), 56);
    }
}
