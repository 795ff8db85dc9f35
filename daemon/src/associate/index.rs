//! The searches association makes without visiting every track: a plot's candidate tracks from a grid of the
//! live tracks of its code, and a code-only track's successors from the tracks' sorted starts.

use rustc_hash::FxHashMap;

use super::{
    AssociationConfig, Building, CODE_CHANGE_OVERLAP_S, FITTED_SPEED_ALLOWANCE_MPS, FITTED_SPEED_LIMIT_FACTOR,
};

/// Where association looks for tracks: a plot's candidate tracks, and the tracks a code-only track may continue
/// as. Each search may offer more than qualify (association checks every offer exactly), never fewer.
pub(super) trait Candidates {
    /// Track `t` of `tracks` has just taken a plot at `time_s` (or begun with it).
    fn update(&mut self, tracks: &[Building], t: usize, time_s: f64);
    /// Offers every live track whose code is `code` and whose gate may hold `position`.
    fn for_each_near(&self, tracks: &[Building], code: u16, position: [f64; 2], offer: impl FnMut(usize));
    /// Offers (a, b) for every code-only track `a` and every code-only track `b` that begins within the time
    /// limits of a code change after `a`'s end, each pair once.
    fn for_each_successor(&self, tracks: &[Building], offer: impl FnMut(usize, usize));
}

/// A grid cell of one code: (code, east index, north index).
type Cell = (u16, i64, i64);

/// The searches of [`Associator::associate`](super::Associator::associate), neither of them quadratic.
///
/// Plots: live tracks with a code are filed by code and by the grid cell of their anchor (the prediction at
/// their last plot); a plot's candidates are the tracks of its code in the 3x3 cells around it. A cell is as wide
/// as a track's reach: the farthest a plot it may take can be from its anchor (over the longest gap, the gate
/// plus the fastest the prediction moves and the gate grows). So the search misses no track, and association
/// stays what an exhaustive search gives, which a grid of gate-wide cells would not: the gate of a track without
/// a fitted velocity grows by the fastest speed per second of gap (24 km after a minute). Only plots of a code
/// come here (an address finds its track by itself), and a cell holds the few aircraft of that code within some
/// 40 km: codes that many aircraft share (2000, 7000) no longer make every plot visit every track of the code.
///
/// Code changes: a code-only track's successor must begin within a short time of its end; the tracks' starts,
/// sorted once, give those by two binary searches.
#[derive(Debug)]
pub(super) struct Indexed {
    cell_m: f64,
    max_gap_s: f64,
    cells: FxHashMap<Cell, Vec<usize>>,
    /// The cell each track is filed in, by track (none: no code, or found dead).
    filed: Vec<Option<Cell>>,
}

/// Added to a track's reach: far more than the rounding of the distances.
const REACH_MARGIN_M: f64 = 1.0;

impl Indexed {
    pub(super) fn new(config: &AssociationConfig) -> Self {
        let fastest_mps =
            (FITTED_SPEED_LIMIT_FACTOR * config.max_speed_mps + FITTED_SPEED_ALLOWANCE_MPS).max(config.max_speed_mps);
        let reach_m = config.gate_m + fastest_mps * config.max_gap_s + REACH_MARGIN_M;
        Indexed {
            // The configuration check keeps the reach positive and finite; anything else files all in one cell.
            cell_m: if reach_m > 0.0 && reach_m.is_finite() {
                reach_m
            } else {
                f64::INFINITY
            },
            max_gap_s: config.max_gap_s,
            cells: FxHashMap::default(),
            filed: Vec::new(),
        }
    }

    fn cell_index(&self, metres: f64) -> i64 {
        (metres / self.cell_m).floor() as i64
    }
}

impl Candidates for Indexed {
    fn update(&mut self, tracks: &[Building], t: usize, time_s: f64) {
        let track = &tracks[t];
        let cell = track.code.map(|code| {
            let anchor = track.anchor();
            (code, self.cell_index(anchor[0]), self.cell_index(anchor[1]))
        });
        if self.filed.len() < tracks.len() {
            self.filed.resize(tracks.len(), None);
        }
        if self.filed[t] == cell {
            return;
        }
        if let Some(old) = self.filed[t].take() {
            if let Some(filed) = self.cells.get_mut(&old) {
                filed.retain(|&x| x != t);
                if filed.is_empty() {
                    self.cells.remove(&old);
                }
            }
        }
        if let Some(cell) = cell {
            let Indexed {
                cells,
                filed,
                max_gap_s,
                ..
            } = self;
            let tracks_there = cells.entry(cell).or_default();
            // Tracks dead by now never take a plot again: they leave the index as a live track comes by.
            tracks_there.retain(|&x| {
                let live = time_s - tracks[x].last_time_s <= *max_gap_s;
                if !live {
                    filed[x] = None;
                }
                live
            });
            tracks_there.push(t);
            filed[t] = Some(cell);
        }
    }

    fn for_each_near(&self, _tracks: &[Building], code: u16, position: [f64; 2], mut offer: impl FnMut(usize)) {
        let (east, north) = (self.cell_index(position[0]), self.cell_index(position[1]));
        for de in -1..=1 {
            for dn in -1..=1 {
                let cell = (code, east.saturating_add(de), north.saturating_add(dn));
                for &t in self.cells.get(&cell).into_iter().flatten() {
                    offer(t);
                }
            }
        }
    }

    fn for_each_successor(&self, tracks: &[Building], mut offer: impl FnMut(usize, usize)) {
        // Starts that are not finite never make a pair (the gap's tests fail), and would unsort the list.
        let mut starts: Vec<(f64, usize)> = (0..tracks.len())
            .filter(|&t| tracks[t].mode_s.is_none() && tracks[t].first_time_s.is_finite())
            .map(|t| (tracks[t].first_time_s, t))
            .collect();
        starts.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        for (a, track) in tracks.iter().enumerate().filter(|(_, track)| track.mode_s.is_none()) {
            let end = track.last_time_s;
            let from = starts.partition_point(|&(start, _)| start - end < -CODE_CHANGE_OVERLAP_S);
            let to = starts.partition_point(|&(start, _)| start - end <= self.max_gap_s);
            for &(_, b) in starts.get(from..to).unwrap_or_default() {
                offer(a, b);
            }
        }
    }
}
