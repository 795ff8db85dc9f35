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

/// Reference reports a track keeps per radar plot of it, at most. Measured on one radar with 1 s ADS-B (the mixed
/// scenario, seed 11; 4.7 reports per radar plot): keeping them all gives a time-bias sigma of 6.1 ms, two per
/// radar plot 7.4 ms, one 8.7 ms, and the other terms' sigmas within 5 % (two) or 11 % (one) of all; two keeps
/// most of it while a busy window's 1 Hz reports do not crowd its radar plots out of the problem.
pub(super) const REFERENCE_REPORTS_PER_RADAR_PLOT: usize = 2;

/// Chooses up to [`MAX_AIRCRAFT`] shared tracks (seen by two radars, or by one and a position reference),
/// greedily by what each adds: for radar `r` with `S_r` plots chosen so far, a track with `n_r` of its plots adds
/// `ln(1 + S_r + n_r) - ln(1 + S_r)`, so radars whose overlaps are rare weigh more than a busy pair's thousandth
/// aircraft (references, sensors `radar_count..`, add nothing: they tie no term of their own). A track keeps at
/// most [`REFERENCE_REPORTS_PER_RADAR_PLOT`] reference reports per radar plot, evenly spread: ADS-B comes every second, radar plots
/// every scan, and reports beyond that tie the radars' terms little tighter while they cost solve time and capacity.
/// Tracks are then thinned evenly to fit [`MAX_SOLVE_PLOTS`], and the vertex spacing is widened if the vertices
/// would not fit [`MAX_VERTICES`].
pub(super) fn select(
    association: &Association,
    plots: &[PlotInput],
    radar_count: usize,
    vertex_spacing_s: f64,
) -> Selection {
    // Only the radars' entries: zipped with a track's plots per sensor, the references' counts fall off the end.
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
    let chosen: Vec<(&AssociatedTrack, Vec<usize>)> = chosen
        .into_iter()
        .map(|track| (track, thin_references(&track.plots, plots, radar_count)))
        .collect();
    let total: usize = chosen.iter().map(|(_, kept)| kept.len()).sum();
    // Every track keeps the same fraction of its plots, so that no aircraft is favoured, and the fraction fills
    // the capacity: a whole step (every second plot) would leave up to half of it empty.
    let kept_fraction = (MAX_SOLVE_PLOTS as f64 / total.max(1) as f64).min(1.0);
    let mut tracks = Vec::with_capacity(chosen.len());
    let mut duration = 0.0;
    for (track, track_plots) in &chosen {
        // Sized at once: grown by doubling, the copies of a busy window's plots were copied again and again.
        let mut kept: Vec<Plot> = Vec::with_capacity(track_plots.len());
        kept.extend(
            track_plots
                .iter()
                .enumerate()
                .filter(|(k, _)| is_kept(*k, kept_fraction))
                .map(|(_, &i)| {
                    let p = &plots[i];
                    Plot {
                        radar: p.radar,
                        time_s: p.time_s,
                        range_m: p.range_m,
                        azimuth_rad: p.azimuth_rad,
                        altitude: p.altitude,
                    }
                }),
        );
        over_capacity += track_plots.len() - kept.len();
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

/// Whether plot `k` of a track stays when a fraction `kept_fraction` of its plots is kept evenly spread: where
/// the count `k kept_fraction` passes a whole number. A track of `n` plots keeps `floor(n kept_fraction)` of them,
/// so the chosen tracks together keep at most the capacity.
fn is_kept(k: usize, kept_fraction: f64) -> bool {
    let count = |k: usize| (k as f64 * kept_fraction).floor();
    count(k + 1) > count(k)
}

/// A track's plots (indices into `plots`, in time order) with its reference reports (sensors from `radar_count`
/// on) thinned evenly to at most [`REFERENCE_REPORTS_PER_RADAR_PLOT`] per radar plot.
fn thin_references(track: &[usize], plots: &[PlotInput], radar_count: usize) -> Vec<usize> {
    let is_reference = |i: usize| usize::from(plots[i].radar) >= radar_count;
    let references = track.iter().filter(|&&i| is_reference(i)).count();
    let allowed = (track.len() - references) * REFERENCE_REPORTS_PER_RADAR_PLOT;
    if references <= allowed {
        return track.to_vec();
    }
    // The k-th of n reference reports is kept when k m mod n < m: exactly m of them, evenly spread.
    let mut seen = 0;
    track
        .iter()
        .copied()
        .filter(|&i| {
            if !is_reference(i) {
                return true;
            }
            let keep = (seen * allowed) % references < allowed;
            seen += 1;
            keep
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `radars` radar plots and `references` reports of sensor 1, interleaved in time order.
    fn plots(radars: usize, references: usize) -> Vec<PlotInput> {
        let plot = |radar: u8, time_s: f64| PlotInput {
            radar,
            time_s,
            range_m: 50_000.0,
            azimuth_rad: 1.0,
            altitude: None,
            mode_s: Some(0xABCDEF),
            mode3a: None,
        };
        let mut all: Vec<PlotInput> = (0..radars)
            .map(|k| plot(0, k as f64 * 5.0))
            .chain((0..references).map(|k| plot(1, k as f64 * 5.0 * radars as f64 / references as f64 + 0.1)))
            .collect();
        all.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
        all
    }

    #[test]
    fn references_are_thinned_evenly_to_the_radar_plots() {
        let allowed = 10 * REFERENCE_REPORTS_PER_RADAR_PLOT;
        // 3.5 reports for each one kept.
        let all = plots(10, allowed * 7 / 2);
        let track: Vec<usize> = (0..all.len()).collect();
        let kept = thin_references(&track, &all, 1);
        let kept_references: Vec<usize> = kept.iter().copied().filter(|&i| all[i].radar == 1).collect();
        assert_eq!(kept.len() - kept_references.len(), 10, "every radar plot stays");
        assert_eq!(kept_references.len(), allowed);
        // Evenly: consecutive kept reports are 3 or 4 reports apart.
        let order: Vec<usize> = (0..all.len()).filter(|&i| all[i].radar == 1).collect();
        let ranks: Vec<usize> = kept_references
            .iter()
            .map(|i| order.iter().position(|j| j == i).unwrap())
            .collect();
        assert!(ranks.windows(2).all(|w| (3..=4).contains(&(w[1] - w[0]))), "{ranks:?}");
        // No more reports than allowed: all kept.
        let all = plots(10, allowed);
        let track: Vec<usize> = (0..all.len()).collect();
        assert_eq!(thin_references(&track, &all, 1), track);
    }

    #[test]
    fn thinning_keeps_its_fraction_evenly_spread() {
        for (plots, fraction) in [(1000, 0.7), (999, 0.5), (131, 1.0 / 3.0), (50, 1.0)] {
            let kept: Vec<usize> = (0..plots).filter(|&k| is_kept(k, fraction)).collect();
            let expected = (plots as f64 * fraction).floor() as usize;
            assert_eq!(kept.len(), expected, "{plots} plots at {fraction}");
            // Consecutive kept plots are as far apart as the fraction allows, to one plot.
            let gap = 1.0 / fraction;
            assert!(
                kept.windows(2).all(|w| ((w[1] - w[0]) as f64 - gap).abs() < 1.0),
                "{plots} plots at {fraction}: {kept:?}"
            );
        }
    }
}
