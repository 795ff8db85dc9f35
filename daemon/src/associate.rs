//! Association across radars: which plots of different radars are the same aircraft.
//!
//! Association runs over one window's plots at a time, in time order, so that the same plots always give the
//! same tracks (a recording replayed fast gives the tracks it gave live). Every plot is placed in the *system
//! frame* (the ENU frame at the radar sites' centroid, as the core's problem uses), with the current bias
//! estimate taken off its azimuth and its Mode C altitude (or an assumed height) fixing its elevation; gating uses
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

use std::collections::HashMap;

use azbias_core::geo::LocalFrame;
use azbias_core::plot::Altitude;
use azbias_core::problem::{RadarGeometry, ASSUMED_HEIGHT_M};
use azbias_core::radar::{Radar, SensorKind};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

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

#[derive(Debug)]
struct Building {
    key: TrackKey,
    mode_s: Option<u32>,
    code: Option<u16>,
    plots: Vec<usize>,
    /// Recent (time, horizontal position) for the prediction.
    history: Vec<(f64, [f64; 2])>,
    first_time_s: f64,
    first_position: [f64; 2],
    last_time_s: f64,
    /// Set when this track was joined into another.
    merged: bool,
}

impl Building {
    fn new(index: usize, plot: &PlotInput, position: [f64; 2]) -> Self {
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
            plots: vec![index],
            history: vec![(plot.time_s, position)],
            first_time_s: plot.time_s,
            first_position: position,
            last_time_s: plot.time_s,
            merged: false,
        }
    }

    fn push(&mut self, index: usize, plot: &PlotInput, position: [f64; 2]) {
        self.plots.push(index);
        if self.history.len() == HISTORY {
            self.history.remove(0);
        }
        self.history.push((plot.time_s, position));
        self.last_time_s = self.last_time_s.max(plot.time_s);
        if plot.mode3a.is_some() {
            self.code = plot.mode3a;
        }
    }

    /// Predicted horizontal position at `time_s` and the gate's allowance for the prediction's error (m).
    fn predict(&self, time_s: f64, config: &AssociationConfig) -> ([f64; 2], f64) {
        let recent: Vec<&(f64, [f64; 2])> = self
            .history
            .iter()
            .filter(|(t, _)| *t >= self.last_time_s - FIT_SPAN_S)
            .collect();
        let (last_t, last_p) = *self.history.last().unwrap_or(&(time_s, [0.0; 2]));
        let span = recent.last().map_or(0.0, |l| l.0) - recent.first().map_or(0.0, |f| f.0);
        let dt = (time_s - last_t).abs();
        if recent.len() >= FIT_MIN_PLOTS && span >= FIT_SPAN_S / 2.0 {
            let n = recent.len() as f64;
            let mean_t = recent.iter().map(|(t, _)| t).sum::<f64>() / n;
            let mut mean_p = [0.0; 2];
            for (_, p) in &recent {
                mean_p[0] += p[0] / n;
                mean_p[1] += p[1] / n;
            }
            let stt: f64 = recent.iter().map(|(t, _)| (t - mean_t) * (t - mean_t)).sum();
            let mut velocity = [0.0; 2];
            for axis in 0..2 {
                velocity[axis] = recent
                    .iter()
                    .map(|(t, p)| (t - mean_t) * (p[axis] - mean_p[axis]))
                    .sum::<f64>()
                    / stt;
            }
            let speed = velocity[0].hypot(velocity[1]);
            if speed <= config.max_speed_mps * 1.5 {
                let at = [
                    mean_p[0] + velocity[0] * (time_s - mean_t),
                    mean_p[1] + velocity[1] * (time_s - mean_t),
                ];
                return (at, FITTED_SPEED_ALLOWANCE_MPS * dt);
            }
        }
        (last_p, config.max_speed_mps * dt)
    }

    fn distance(&self, time_s: f64, position: [f64; 2], config: &AssociationConfig) -> (f64, f64) {
        let (predicted, allowance) = self.predict(time_s, config);
        let distance = (position[0] - predicted[0]).hypot(position[1] - predicted[1]);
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
    /// estimate of each radar (rad, by radar index; missing ones count as zero).
    pub fn associate(&self, plots: &[PlotInput], biases_rad: &[f64]) -> Association {
        let mut order: Vec<usize> = (0..plots.len()).collect();
        order.sort_by(|&a, &b| plots[a].time_s.total_cmp(&plots[b].time_s).then(a.cmp(&b)));
        let positions: Vec<[f64; 2]> = plots
            .iter()
            .map(|plot| {
                let p = self.position(plot, biases_rad.get(usize::from(plot.radar)).copied().unwrap_or(0.0));
                [p.x, p.y]
            })
            .collect();

        let config = &self.config;
        let mut tracks: Vec<Building> = Vec::new();
        let mut by_address: HashMap<u32, usize> = HashMap::new();
        // Live tracks by code (indices into `tracks`), pruned of stale ones as time goes on.
        let mut by_code: HashMap<u16, Vec<usize>> = HashMap::new();
        let mut unidentified = 0;
        let mut references = Vec::new();
        for &index in &order {
            let plot = &plots[index];
            let position = positions[index];
            if self.is_reference(usize::from(plot.radar)) {
                references.push(index);
                continue;
            }
            if plot.mode_s.is_none() && plot.mode3a.is_none() {
                unidentified += 1;
                continue;
            }
            let live = |track: &Building| plot.time_s - track.last_time_s <= config.max_gap_s;
            let mut chosen = None;
            if let Some(address) = plot.mode_s {
                if let Some(&t) = by_address.get(&address) {
                    let (distance, gate) = tracks[t].distance(plot.time_s, position, config);
                    if live(&tracks[t]) && distance <= MODE_S_GATE_FACTOR * gate {
                        chosen = Some(t);
                    }
                } else if let Some(code) = plot.mode3a {
                    // A code-only track of this code, begun by a radar that does not read Mode S.
                    chosen = self.nearest(&tracks, by_code.get(&code), plot, position, |t| t.mode_s.is_none());
                    if let Some(t) = chosen {
                        tracks[t].mode_s = Some(address);
                        tracks[t].key = TrackKey::ModeS(address);
                    }
                }
            } else if let Some(code) = plot.mode3a {
                chosen = self.nearest(&tracks, by_code.get(&code), plot, position, |_| true);
            }
            let t = match chosen {
                Some(t) => {
                    let old_code = tracks[t].code;
                    tracks[t].push(index, plot, position);
                    if tracks[t].code != old_code {
                        if let Some(old) = old_code {
                            if let Some(list) = by_code.get_mut(&old) {
                                list.retain(|&x| x != t);
                            }
                        }
                    }
                    t
                }
                None => {
                    tracks.push(Building::new(index, plot, position));
                    tracks.len() - 1
                }
            };
            if let Some(address) = tracks[t].mode_s {
                by_address.insert(address, t);
            }
            if let Some(code) = tracks[t].code {
                let list = by_code.entry(code).or_default();
                list.retain(|&x| plot.time_s - tracks[x].last_time_s <= config.max_gap_s);
                if !list.contains(&t) {
                    list.push(t);
                }
            }
        }

        self.join_code_changes(&mut tracks);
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
            sorted.sort_by(|&a, &b| plots[a].time_s.total_cmp(&plots[b].time_s).then(a.cmp(&b)));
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

    /// The live track among `candidates` nearest the plot within its gate, if any.
    fn nearest(
        &self,
        tracks: &[Building],
        candidates: Option<&Vec<usize>>,
        plot: &PlotInput,
        position: [f64; 2],
        accept: impl Fn(&Building) -> bool,
    ) -> Option<usize> {
        let mut best: Option<(f64, usize)> = None;
        for &t in candidates.into_iter().flatten() {
            let track = &tracks[t];
            if plot.time_s - track.last_time_s > self.config.max_gap_s || !accept(track) {
                continue;
            }
            // A Mode S track may take a code-only plot only if the plot does not carry another address.
            let (distance, gate) = track.distance(plot.time_s, position, &self.config);
            if distance <= gate && best.is_none_or(|(d, _)| distance < d) {
                best = Some((distance, t));
            }
        }
        best.map(|(_, t)| t)
    }

    /// Joins code-only tracks across a code change: `a` ends where (within the gate of its prediction) and when
    /// (within the gap) `b` begins, `b` has another code, and neither has another such partner.
    fn join_code_changes(&self, tracks: &mut [Building]) {
        let config = &self.config;
        let candidates: Vec<usize> = (0..tracks.len()).filter(|&t| tracks[t].mode_s.is_none()).collect();
        let mut pairs: Vec<(usize, usize)> = Vec::new();
        for &a in &candidates {
            for &b in &candidates {
                let (ta, tb) = (&tracks[a], &tracks[b]);
                if a == b || ta.code == tb.code {
                    continue;
                }
                let gap = tb.first_time_s - ta.last_time_s;
                if gap > config.max_gap_s || gap < -CODE_CHANGE_OVERLAP_S || tb.first_time_s <= ta.first_time_s {
                    continue;
                }
                let (distance, gate) = ta.distance(tb.first_time_s, tb.first_position, config);
                if distance <= gate {
                    pairs.push((a, b));
                }
            }
        }
        for &(a, b) in &pairs {
            let unique = pairs.iter().filter(|&&(x, y)| x == a || y == b).count() == 1;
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
    let mut by_address: HashMap<u32, Vec<usize>> = HashMap::new();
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
