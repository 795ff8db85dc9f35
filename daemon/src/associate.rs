//! Association across radars: which plots of different radars are the same aircraft.
//!
//! Association takes plots in time order and carries its tracks from one window to the next ([`Tracking`]):
//! each solve period associates only the plots new since the last, and a window's association is the tracks'
//! plots within it. The order is the plots' own time (each period's new plots up to the period's end, sorted),
//! so a recording replayed fast gives the tracks it gave live. Every plot is placed in the *system frame* (the
//! ENU frame at the radar sites' centroid, as the core's problem uses), with the current bias estimate taken off
//! its azimuth and its Mode C altitude (or an assumed height) fixing its elevation; gating uses
//! the horizontal distance there.
//!
//! - A plot with a Mode S address joins the track of that address (addresses are unique) if it is within a wide
//!   gate of the track's prediction; far outside it, the address starts a new track (a garbled or reused
//!   address). A Mode S plot whose address has no track yet may take over a code-only track of its Mode 3/A code
//!   in the gate (the same aircraft, seen first by a radar that does not read Mode S).
//! - A plot with only a Mode 3/A code joins the nearest track within the gate whose current code is that code:
//!   codes repeat (2000, 7000, conspicuity codes), so the same code far apart is two aircraft. A Mode S track takes
//!   the codes its own plots carry, so a code change follows the address. Code-only tracks whose code changes
//!   are joined afterwards: a track that ends where and when another (of another code) begins, within the gate,
//!   with no other candidate, is the same aircraft.
//! - A plot with neither is left out. So is every plot of a track only one radar saw: it cannot tie a bias.
//! - A report of a position reference (ADS-B) starts no track and moves none: after the radars' plots are
//!   associated, it joins the track whose radar plots carry its 24-bit address and span its time. A report whose
//!   address no radar track has then is not used (counted). A reference counts as one more radar, so a track one
//!   radar and a reference saw ties that radar's terms.
//!   Nothing is forced: a plot outside every gate starts a track of its own, which stays out unless another radar
//!   joins it.
//!
//! The prediction is a straight line fitted to the track's plots of the last [`FIT_SPAN_S`] seconds (short, so
//! that a turn bends it little), or, while it has too few, the last position with an allowance of the fastest
//! speed per second.
//!
//! Neither search visits every track: a plot's candidates come from a grid of the live tracks of its code, and a
//! code-only track's successors from the tracks' sorted starts (`Indexed` says how, and why it misses nothing).
//!
//! Why this file is longer than most: its steps (joining plots, taking over code-only tracks, joining code
//! changes, attaching references, cutting a window out of the carried tracks) all work on the fields of the
//! tracks being built, which splitting them apart would open to each other. The searches (`index`), the line fit
//! (`fit`) and the tests live in files of their own.

mod fit;
mod index;

use std::collections::VecDeque;

use azbias_core::geo::LocalFrame;
use azbias_core::plot::Altitude;
use azbias_core::problem::{RadarGeometry, ASSUMED_HEIGHT_M};
use azbias_core::radar::{Radar, SensorKind};
use nalgebra::Vector3;
use rustc_hash::FxHashMap;
use serde::{Deserialize, Serialize};

use fit::Fit;
use index::{Candidates, Indexed};

/// Association gate around a track's predicted position when the file does not say (m): the azimuth biases
/// (0.3 degrees is 1 km at 200 km), plot noise and the difference between radars' plot positions fit well within.
pub const DEFAULT_GATE_M: f64 = 3000.0;
/// Longest gap in a track before a plot starts a new one, when the file does not say (s).
pub const DEFAULT_MAX_GAP_S: f64 = 60.0;
/// Fastest aircraft the gate allows for when the file does not say (m/s).
pub const DEFAULT_MAX_SPEED_MPS: f64 = 400.0;

/// How plots are associated into tracks (the `[association]` table of the configuration).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AssociationConfig {
    /// Distance from a track's predicted position within which a plot may join it (m), before the allowance for
    /// speed uncertainty.
    pub gate_m: f64,
    /// A track that has had no plot for this long takes no more (s).
    pub max_gap_s: f64,
    /// Fastest aircraft: the gate grows by this much per second for a track whose velocity is not yet known.
    pub max_speed_mps: f64,
}

impl Default for AssociationConfig {
    fn default() -> Self {
        AssociationConfig {
            gate_m: DEFAULT_GATE_M,
            max_gap_s: DEFAULT_MAX_GAP_S,
            max_speed_mps: DEFAULT_MAX_SPEED_MPS,
        }
    }
}

/// A track's prediction is fitted to its plots of this many seconds before its last.
pub const FIT_SPAN_S: f64 = 20.0;
/// Fewest plots (spanning at least half [`FIT_SPAN_S`]) a line is fitted to.
const FIT_MIN_PLOTS: usize = 4;
/// Recent plots a track keeps for its prediction.
const HISTORY: usize = 32;
/// Once the velocity is fitted, the gate grows by this much per second of extrapolation (m/s): fit error and
/// manoeuvre.
const FITTED_SPEED_ALLOWANCE_MPS: f64 = 40.0;
/// A fitted velocity above this many times the fastest speed is a bad fit: the prediction falls back to the last
/// position.
const FITTED_SPEED_LIMIT_FACTOR: f64 = 1.5;
/// A Mode S plot joins its address's track within this many gates (the address is strong evidence).
const MODE_S_GATE_FACTOR: f64 = 5.0;
/// A code-only track may end this long after the next one begins and still be joined to it (s): radars report
/// the new code on different scans.
const CODE_CHANGE_OVERLAP_S: f64 = 12.0;
/// Fewest plots of a radar in a track for the radar to count as seeing it.
pub const MIN_PLOTS_PER_RADAR: usize = 3;

/// One plot as association needs it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlotInput {
    /// Index of the radar in the configuration.
    pub radar: u8,
    /// Seconds, continuous across midnight.
    pub time_s: f64,
    pub range_m: f64,
    /// As measured (rad).
    pub azimuth_rad: f64,
    pub altitude: Option<Altitude>,
    pub mode_s: Option<u32>,
    pub mode3a: Option<u16>,
}

/// What identifies a track from one solve to the next (for warm starts): its address, or its first code and
/// first plot time (ms).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum TrackKey {
    ModeS(u32),
    Mode3A { code: u16, start_ms: i64 },
}

/// One aircraft found in a window.
#[derive(Clone, Debug, PartialEq)]
pub struct AssociatedTrack {
    pub key: TrackKey,
    /// Indices of its plots in the input slice, in time order.
    pub plots: Vec<usize>,
    /// Its plots per radar (indexed like the configuration's radars).
    pub plots_per_radar: Vec<usize>,
}

impl AssociatedTrack {
    /// Radars with at least [`MIN_PLOTS_PER_RADAR`] plots of it.
    pub fn radar_count(&self) -> usize {
        self.plots_per_radar
            .iter()
            .filter(|&&n| n >= MIN_PLOTS_PER_RADAR)
            .count()
    }
}

/// The tracks of one window.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Association {
    /// Tracks seen by at least two radars, longest first.
    pub shared: Vec<AssociatedTrack>,
    /// Tracks built in all.
    pub tracks: usize,
    /// Plots with neither address nor code.
    pub unidentified: usize,
    /// Plots of tracks one radar saw.
    pub single_radar: usize,
    /// Reference reports whose address no radar track of the window has at their time.
    pub reference_unmatched: usize,
}

/// Places plots in the system frame and associates them.
#[derive(Clone, Debug)]
pub struct Associator {
    config: AssociationConfig,
    radars: Vec<RadarGeometry>,
}

/// Association carried from one window to the next ([`Associator::extend`], [`Associator::window`]): the tracks
/// built so far, each with the ids of its plots, and the searches' index. [`Tracking::forget`] keeps it to the
/// plots still buffered.
#[derive(Debug)]
pub struct Tracking(Tracks<Indexed>);

impl Tracking {
    /// Forgets the plots whose ids are below `first_id` (no longer buffered), and the tracks left without plots
    /// that can take none at `latest_s` either.
    pub fn forget(&mut self, first_id: usize, latest_s: f64, config: &AssociationConfig) {
        let Tracks {
            tracks,
            by_address,
            candidates,
            ..
        } = &mut self.0;
        for track in tracks.iter_mut() {
            track.plots.retain(|&id| id >= first_id);
        }
        let before = tracks.len();
        tracks.retain(|track| !track.plots.is_empty() || latest_s - track.last_time_s <= config.max_gap_s);
        if tracks.len() == before {
            return;
        }
        // The index and the address map hold track numbers: file the tracks left again. The address map
        // points at each address's latest track, the last of that address in creation order.
        *candidates = Indexed::new(config);
        by_address.clear();
        for t in 0..tracks.len() {
            if let Some(address) = tracks[t].mode_s {
                by_address.insert(address, t);
            }
            candidates.update(tracks, t, tracks[t].last_time_s);
        }
    }

    /// Tracks held.
    pub fn len(&self) -> usize {
        self.0.tracks.len()
    }

    pub fn is_empty(&self) -> bool {
        self.0.tracks.is_empty()
    }
}

/// What association builds on, with the searches `C`.
#[derive(Debug)]
struct Tracks<C> {
    tracks: Vec<Building>,
    /// Each address's latest track.
    by_address: FxHashMap<u32, usize>,
    candidates: C,
    /// Codes taken by tracks so far (for [`Building::code_since`]).
    codes_taken: u64,
}

impl<C> Tracks<C> {
    fn new(candidates: C) -> Self {
        Tracks {
            tracks: Vec::new(),
            by_address: FxHashMap::default(),
            candidates,
            codes_taken: 0,
        }
    }
}

#[derive(Debug)]
struct Building {
    key: TrackKey,
    mode_s: Option<u32>,
    code: Option<u16>,
    /// When (in the order tracks took codes) the track took its current code: of tracks equally near a plot, the
    /// one that has had the code longest wins.
    code_since: u64,
    /// Its plots: their ids in a [`Tracking`], their indices in the window in [`Associator::window`].
    plots: Vec<usize>,
    /// Recent (time, horizontal position) for the prediction, in time order, at most [`HISTORY`]: the oldest
    /// leaves as a plot joins.
    history: VecDeque<(f64, [f64; 2])>,
    /// The line fitted to `history`, refitted when a plot joins: a track is asked for its prediction far more
    /// often than it takes a plot.
    fit: Option<Fit>,
    first_time_s: f64,
    first_position: [f64; 2],
    last_time_s: f64,
    /// Set when this track was joined into another.
    merged: bool,
}

impl Building {
    fn new(id: usize, plot: &PlotInput, position: [f64; 2], code_since: u64) -> Self {
        let key = match (plot.mode_s, plot.mode3a) {
            (Some(address), _) => TrackKey::ModeS(address),
            (None, code) => TrackKey::Mode3A {
                code: code.unwrap_or(0),
                start_ms: (plot.time_s * 1e3).round() as i64,
            },
        };
        Building {
            key,
            mode_s: plot.mode_s,
            code: plot.mode3a,
            code_since,
            plots: vec![id],
            history: VecDeque::from([(plot.time_s, position)]),
            fit: None,
            first_time_s: plot.time_s,
            first_position: position,
            last_time_s: plot.time_s,
            merged: false,
        }
    }

    /// Adds a plot (by its id); true if it changed the track's code.
    fn push(&mut self, id: usize, plot: &PlotInput, position: [f64; 2], config: &AssociationConfig) -> bool {
        self.plots.push(id);
        if self.history.len() == HISTORY {
            self.history.pop_front();
        }
        // In time order, which a late plot (older than the track's last) would break at the back.
        let at = self.history.len() - self.history.iter().rev().take_while(|(t, _)| *t > plot.time_s).count();
        self.history.insert(at, (plot.time_s, position));
        self.last_time_s = self.last_time_s.max(plot.time_s);
        self.fit = Fit::of(&self.history, self.last_time_s, config);
        let changed = plot.mode3a.is_some() && plot.mode3a != self.code;
        if plot.mode3a.is_some() {
            self.code = plot.mode3a;
        }
        changed
    }

    /// The time and position of the plot the track took last.
    fn last_plot(&self) -> (f64, [f64; 2]) {
        self.history
            .back()
            .copied()
            .unwrap_or((self.last_time_s, self.first_position))
    }

    /// Predicted horizontal position at `time_s` and the gate's allowance for the prediction's error (m).
    fn predict(&self, time_s: f64, config: &AssociationConfig) -> ([f64; 2], f64) {
        let (last_t, last_p) = self.last_plot();
        let dt = (time_s - last_t).abs();
        match &self.fit {
            Some(fit) => (fit.at(time_s), FITTED_SPEED_ALLOWANCE_MPS * dt),
            None => (last_p, config.max_speed_mps * dt),
        }
    }

    /// The prediction at the last plot, from which every later prediction is at most the prediction's speed away.
    fn anchor(&self) -> [f64; 2] {
        let (last_t, last_p) = self.last_plot();
        self.fit.map_or(last_p, |fit| fit.at(last_t))
    }

    fn distance(&self, time_s: f64, position: [f64; 2], config: &AssociationConfig) -> (f64, f64) {
        let (predicted, allowance) = self.predict(time_s, config);
        let (east, north) = (position[0] - predicted[0], position[1] - predicted[1]);
        // Not `hypot`: distances of metres to hundreds of kilometres cannot overflow a square, and libm's
        // careful `hypot` was a sixth of association's time.
        let distance = (east * east + north * north).sqrt();
        (distance, config.gate_m + allowance)
    }
}

impl Associator {
    /// An associator for these sensors (configuration order: radars, then position references), in the same
    /// system frame as the core's problem.
    pub fn new(radars: &[Radar], config: AssociationConfig) -> Self {
        let frame = azbias_core::problem::system_frame(radars);
        let radars = radars
            .iter()
            .map(|radar| {
                let (rotation, offset) = frame.transform_to(&LocalFrame::at(radar.site));
                RadarGeometry {
                    radar: *radar,
                    rotation,
                    offset,
                }
            })
            .collect();
        Associator { config, radars }
    }

    /// The radars, placed in the system frame.
    pub fn radars(&self) -> &[RadarGeometry] {
        &self.radars
    }

    fn is_reference(&self, sensor: usize) -> bool {
        self.radars
            .get(sensor)
            .is_some_and(|geometry| matches!(geometry.radar.kind, SensorKind::PositionReference { .. }))
    }

    /// A plot's position in the system frame, with `bias_rad` taken off its azimuth.
    pub fn position(&self, plot: &PlotInput, bias_rad: f64) -> Vector3<f64> {
        let radar = &self.radars[usize::from(plot.radar)];
        let height = plot.altitude.map_or(ASSUMED_HEIGHT_M, |altitude| altitude.metres());
        let elevation = radar.elevation_for_height(plot.range_m, height);
        radar.system_from_polar(plot.range_m, plot.azimuth_rad - bias_rad, elevation)
    }

    /// Associates `plots` (any order; radar indices must be below the radar count), with the current bias
    /// estimate of each radar (rad, by radar index; missing ones count as zero): [`Self::extend`] from nothing,
    /// then [`Self::window`] over all of them.
    pub fn associate(&self, plots: &[PlotInput], biases_rad: &[f64]) -> Association {
        self.associate_with(plots, biases_rad, Indexed::new(&self.config))
    }

    /// [`Self::associate`], with `candidates` narrowing the searches.
    fn associate_with(&self, plots: &[PlotInput], biases_rad: &[f64], candidates: impl Candidates) -> Association {
        let mut tracks = Tracks::new(candidates);
        self.extend_tracks(&mut tracks, plots.iter().enumerate(), biases_rad);
        let ids: Vec<usize> = (0..plots.len()).collect();
        self.window_of(&tracks, plots, &ids)
    }

    /// No tracks yet.
    pub fn tracking(&self) -> Tracking {
        Tracking(Tracks::new(Indexed::new(&self.config)))
    }

    /// Takes `plots` (each with its id: a number no other plot of `tracking` has, the same in every later
    /// window) into `tracking`, in time order (ties by id), with the current bias estimates. Position
    /// references' plots and plots with neither address nor code are left for [`Self::window`].
    ///
    /// Taking a later batch after an earlier one whose plots are all older is taking both at once: the daemon
    /// takes each period's new plots, not the whole window again. A plot older than what its track already has
    /// (a late one) joins its history in time order.
    pub fn extend<'a>(
        &self,
        tracking: &mut Tracking,
        plots: impl IntoIterator<Item = (usize, &'a PlotInput)>,
        biases_rad: &[f64],
    ) {
        self.extend_tracks(&mut tracking.0, plots, biases_rad);
    }

    fn extend_tracks<'a>(
        &self,
        tracking: &mut Tracks<impl Candidates>,
        plots: impl IntoIterator<Item = (usize, &'a PlotInput)>,
        biases_rad: &[f64],
    ) {
        let mut timed: Vec<(f64, usize, &PlotInput)> = plots
            .into_iter()
            .filter(|(_, plot)| {
                !self.is_reference(usize::from(plot.radar)) && (plot.mode_s.is_some() || plot.mode3a.is_some())
            })
            .map(|(id, plot)| (plot.time_s, id, plot))
            .collect();
        timed.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let config = &self.config;
        let Tracks {
            tracks,
            by_address,
            candidates,
            codes_taken,
        } = tracking;
        for (_, id, plot) in timed {
            let position = {
                let p = self.position(plot, biases_rad.get(usize::from(plot.radar)).copied().unwrap_or(0.0));
                [p.x, p.y]
            };
            let mut chosen = None;
            if let Some(address) = plot.mode_s {
                if let Some(&t) = by_address.get(&address) {
                    let (distance, gate) = tracks[t].distance(plot.time_s, position, config);
                    if self.is_live(&tracks[t], plot.time_s) && distance <= MODE_S_GATE_FACTOR * gate {
                        chosen = Some(t);
                    }
                } else if let Some(code) = plot.mode3a {
                    // A code-only track of this code, begun by a radar that does not read Mode S.
                    chosen = self.nearest(tracks, candidates, code, plot, position, |t| t.mode_s.is_none());
                    if let Some(t) = chosen {
                        tracks[t].mode_s = Some(address);
                        tracks[t].key = TrackKey::ModeS(address);
                    }
                }
            } else if let Some(code) = plot.mode3a {
                chosen = self.nearest(tracks, candidates, code, plot, position, |_| true);
            }
            let t = match chosen {
                Some(t) => {
                    if tracks[t].push(id, plot, position, config) {
                        tracks[t].code_since = *codes_taken;
                        *codes_taken += 1;
                    }
                    t
                }
                None => {
                    tracks.push(Building::new(id, plot, position, *codes_taken));
                    *codes_taken += 1;
                    tracks.len() - 1
                }
            };
            if let Some(address) = tracks[t].mode_s {
                by_address.insert(address, t);
            }
            candidates.update(tracks, t, plot.time_s);
        }
    }

    /// The association of one window: `plots` and their `ids` (ascending, as [`Self::extend`] took them), whose
    /// radar plots `tracking` has taken. Each track of `tracking` counts with its plots in the window; code
    /// changes are joined and references attached over those.
    pub fn window(&self, tracking: &Tracking, plots: &[PlotInput], ids: &[usize]) -> Association {
        self.window_of(&tracking.0, plots, ids)
    }

    fn window_of(&self, tracking: &Tracks<impl Candidates>, plots: &[PlotInput], ids: &[usize]) -> Association {
        let first_id = ids.first().copied().unwrap_or(0);
        let span = ids.last().map_or(0, |last| last - first_id + 1);
        // Window index by id - first_id.
        let mut index_of = vec![usize::MAX; span];
        for (index, id) in ids.iter().enumerate() {
            index_of[id - first_id] = index;
        }
        let in_window = |id: usize| {
            id.checked_sub(first_id)
                .and_then(|offset| index_of.get(offset))
                .copied()
                .filter(|&index| index != usize::MAX)
        };
        let mut tracks: Vec<Building> = tracking
            .tracks
            .iter()
            .filter_map(|track| {
                let mut plots = Vec::with_capacity(track.plots.len());
                plots.extend(track.plots.iter().filter_map(|&id| in_window(id)));
                (!plots.is_empty()).then(|| Building {
                    plots,
                    history: track.history.clone(),
                    ..*track
                })
            })
            .collect();
        let mut unidentified = 0;
        let mut references = Vec::new();
        for (index, plot) in plots.iter().enumerate() {
            if self.is_reference(usize::from(plot.radar)) {
                references.push(index);
            } else if plot.mode_s.is_none() && plot.mode3a.is_none() {
                unidentified += 1;
            }
        }
        self.join_code_changes(&mut tracks, &tracking.candidates);
        let reference_unmatched = attach_references(&mut tracks, plots, &references);

        let mut association = Association {
            unidentified,
            reference_unmatched,
            ..Association::default()
        };
        for track in tracks.into_iter().filter(|track| !track.merged) {
            association.tracks += 1;
            let mut plots_per_radar = vec![0; self.radars.len()];
            for &i in &track.plots {
                plots_per_radar[usize::from(plots[i].radar)] += 1;
            }
            let mut sorted = track.plots;
            sorted.sort_unstable_by(|&a, &b| plots[a].time_s.total_cmp(&plots[b].time_s).then(a.cmp(&b)));
            let built = AssociatedTrack {
                key: track.key,
                plots: sorted,
                plots_per_radar,
            };
            let seen_by_a_radar = built
                .plots_per_radar
                .iter()
                .enumerate()
                .any(|(sensor, &n)| n >= MIN_PLOTS_PER_RADAR && !self.is_reference(sensor));
            if built.radar_count() >= 2 && seen_by_a_radar {
                association.shared.push(built);
            } else {
                association.single_radar += built.plots.len();
            }
        }
        association
            .shared
            .sort_by(|a, b| b.plots.len().cmp(&a.plots.len()).then(a.key.cmp(&b.key)));
        association
    }

    /// Whether `track` may still take a plot at `time_s`.
    fn is_live(&self, track: &Building, time_s: f64) -> bool {
        time_s - track.last_time_s <= self.config.max_gap_s
    }

    /// The live track of code `code` nearest the plot within its gate, if any; of equally near ones, the one
    /// that has had the code longest.
    fn nearest(
        &self,
        tracks: &[Building],
        candidates: &impl Candidates,
        code: u16,
        plot: &PlotInput,
        position: [f64; 2],
        accept: impl Fn(&Building) -> bool,
    ) -> Option<usize> {
        let mut best: Option<(f64, u64, usize)> = None;
        candidates.for_each_near(tracks, code, position, |t| {
            let track = &tracks[t];
            if track.code != Some(code) || !self.is_live(track, plot.time_s) || !accept(track) {
                return;
            }
            let (distance, gate) = track.distance(plot.time_s, position, &self.config);
            let nearer = |(d, since, _): (f64, u64, usize)| distance < d || distance == d && track.code_since < since;
            if distance <= gate && best.is_none_or(nearer) {
                best = Some((distance, track.code_since, t));
            }
        });
        best.map(|(_, _, t)| t)
    }

    /// Joins code-only tracks across a code change: `a` ends where (within the gate of its prediction) and when
    /// (within the gap) `b` begins, `b` has another code, and neither has another such partner. Pairs are joined in
    /// track order, which decides how much of a chain of them is joined.
    fn join_code_changes(&self, tracks: &mut [Building], candidates: &impl Candidates) {
        let config = &self.config;
        let mut pairs: Vec<(usize, usize)> = Vec::new();
        candidates.for_each_successor(tracks, |a, b| {
            let (ta, tb) = (&tracks[a], &tracks[b]);
            if a == b || ta.mode_s.is_some() || tb.mode_s.is_some() || ta.code == tb.code {
                return;
            }
            let gap = tb.first_time_s - ta.last_time_s;
            if gap > config.max_gap_s || gap < -CODE_CHANGE_OVERLAP_S || tb.first_time_s <= ta.first_time_s {
                return;
            }
            let (distance, gate) = ta.distance(tb.first_time_s, tb.first_position, config);
            if distance <= gate {
                pairs.push((a, b));
            }
        });
        pairs.sort_unstable();
        // How often each track is the first of a pair and the second of one.
        let mut as_first = vec![0u32; tracks.len()];
        let mut as_second = vec![0u32; tracks.len()];
        for &(a, b) in &pairs {
            as_first[a] += 1;
            as_second[b] += 1;
        }
        for &(a, b) in &pairs {
            let unique = as_first[a] + as_second[b] == 2;
            if !unique || tracks[a].merged || tracks[b].merged {
                continue;
            }
            let moved = std::mem::take(&mut tracks[b].plots);
            tracks[b].merged = true;
            let last = tracks[b].last_time_s;
            tracks[a].plots.extend(moved);
            tracks[a].last_time_s = tracks[a].last_time_s.max(last);
        }
    }
}

/// Attaches each reference report (`references`: indices into `plots`) to the track of its address whose radar
/// plots span its time; returns how many found none. Tracks are looked up by address once (a split address has a
/// few tracks, each spanning its own time).
fn attach_references(tracks: &mut [Building], plots: &[PlotInput], references: &[usize]) -> usize {
    let mut by_address: FxHashMap<u32, Vec<usize>> = FxHashMap::default();
    for (t, track) in tracks.iter().enumerate().filter(|(_, track)| !track.merged) {
        if let Some(address) = track.mode_s {
            by_address.entry(address).or_default().push(t);
        }
    }
    let mut unmatched = 0;
    for &index in references {
        let plot = &plots[index];
        let track = plot.mode_s.and_then(|address| {
            by_address.get(&address)?.iter().copied().find(|&t| {
                let track = &tracks[t];
                (track.first_time_s..=track.last_time_s).contains(&plot.time_s)
            })
        });
        match track {
            // Appended, not pushed: a reference report does not move the track's prediction.
            Some(t) => tracks[t].plots.push(index),
            None => unmatched += 1,
        }
    }
    unmatched
}

#[cfg(test)]
mod tests;
