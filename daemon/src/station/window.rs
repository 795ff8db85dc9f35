//! Track selection: which of a window's associated aircraft go into the solve, and with which plots.

use azbias_core::plot::Plot;
use azbias_core::problem::MIN_PLOTS_PER_SEGMENT;

use super::{MAX_AIRCRAFT, MAX_SOLVE_PLOTS, MAX_VERTICES};
use crate::associate::{AssociatedTrack, Association, PlotInput, TrackKey, MIN_PLOTS_PER_RADAR};

/// The aircraft chosen for one solve, with their plots.
#[derive(Debug)]
pub(super) struct Selection {
    pub(super) tracks: Vec<(TrackKey, Vec<Plot>)>,
    pub(super) vertex_spacing_s: f64,
    pub(super) over_capacity: usize,
}

/// Chooses up to [`MAX_AIRCRAFT`] shared tracks, greedily by what each adds: for radar `r` with `S_r` plots
/// chosen so far, a track with `n_r` of its plots adds `ln(1 + S_r + n_r) - ln(1 + S_r)`, so radars whose overlaps
/// are rare weigh more than a busy pair's thousandth aircraft. Tracks are thinned evenly to fit
/// [`MAX_SOLVE_PLOTS`], and the vertex spacing is widened if the vertices would not fit [`MAX_VERTICES`].
pub(super) fn select(
    association: &Association,
    plots: &[PlotInput],
    radar_count: usize,
    vertex_spacing_s: f64,
) -> Selection {
    let mut chosen_per_radar = vec![0.0f64; radar_count];
    let mut remaining: Vec<&AssociatedTrack> = association.shared.iter().collect();
    let mut chosen: Vec<&AssociatedTrack> = Vec::new();
    while chosen.len() < MAX_AIRCRAFT && !remaining.is_empty() {
        let gain = |track: &AssociatedTrack| -> f64 {
            track
                .plots_per_radar
                .iter()
                .zip(&chosen_per_radar)
                .filter(|(n, _)| **n >= MIN_PLOTS_PER_RADAR)
                .map(|(&n, &s)| (1.0 + s + n as f64).ln() - (1.0 + s).ln())
                .sum()
        };
        let (best, _) = remaining.iter().enumerate().map(|(i, track)| (i, gain(track))).fold(
            (0, f64::NEG_INFINITY),
            |best, next| if next.1 > best.1 { next } else { best },
        );
        let track = remaining.swap_remove(best);
        for (s, &n) in chosen_per_radar.iter_mut().zip(&track.plots_per_radar) {
            *s += n as f64;
        }
        chosen.push(track);
    }
    let mut over_capacity: usize = remaining.iter().map(|track| track.plots.len()).sum();
    let total: usize = chosen.iter().map(|track| track.plots.len()).sum();
    // Every track keeps at least its share of the plot capacity; the step is the same for all so that no
    // aircraft is favoured.
    let step = total.div_ceil(MAX_SOLVE_PLOTS).max(1);
    let mut tracks = Vec::with_capacity(chosen.len());
    let mut duration = 0.0;
    for track in chosen {
        let kept: Vec<Plot> = track
            .plots
            .iter()
            .enumerate()
            .filter(|(k, _)| k % step == 0)
            .map(|(_, &i)| {
                let p = &plots[i];
                Plot {
                    radar: p.radar,
                    time_s: p.time_s,
                    range_m: p.range_m,
                    azimuth_rad: p.azimuth_rad,
                    altitude: p.altitude,
                }
            })
            .collect();
        over_capacity += track.plots.len() - kept.len();
        if kept.len() >= 2 * MIN_PLOTS_PER_SEGMENT {
            duration += kept[kept.len() - 1].time_s - kept[0].time_s;
            tracks.push((track.key, kept));
        }
    }
    let usable_vertices = MAX_VERTICES.saturating_sub(3 * tracks.len()).max(1) as f64;
    let vertex_spacing_s = vertex_spacing_s.max(duration / usable_vertices);
    Selection {
        tracks,
        vertex_spacing_s,
        over_capacity,
    }
}
