//! Track selection: which of a window's associated aircraft go into the solve, and with which plots.

use azbias_core::plot::Plot;
use azbias_core::problem::{MAX_VERTICES, MIN_PLOTS_PER_SEGMENT};

use crate::associate::{Association, PlotInput, TrackKey};

/// The aircraft of one solve, with their plots.
#[derive(Debug)]
pub(super) struct Selection {
    pub(super) tracks: Vec<(TrackKey, Vec<Plot>)>,
    pub(super) vertex_spacing_s: f64,
}

/// Reference reports a track keeps per radar plot of it, at most. Measured on one radar with 1 s ADS-B (the mixed
/// scenario, seed 11; 4.7 reports per radar plot): keeping them all gives a time-bias sigma of 6.1 ms, two per
/// radar plot 7.4 ms, one 8.7 ms, and the other terms' sigmas within 5 % (two) or 11 % (one) of all; two keeps
/// most of it while a busy window's 1 Hz reports do not outnumber its radar plots in the solve.
pub(super) const REFERENCE_REPORTS_PER_RADAR_PLOT: usize = 2;

/// Every shared track (seen by two radars, or by one and a position reference) with all its radar plots: the
/// station's plot buffer (`estimator.max_plots`) is the only bound. A track keeps at most
/// [`REFERENCE_REPORTS_PER_RADAR_PLOT`] reference reports per radar plot, evenly spread: ADS-B comes every second,
/// radar plots every scan, and reports beyond that tie the radars' terms little tighter while they cost solve
/// time. The vertex spacing is widened only if the vertices would not fit the problem's 16-bit vertex index
/// ([`MAX_VERTICES`]; at the default 20 s spacing that is 364 aircraft-hours in one window).
pub(super) fn select(
    association: &Association,
    plots: &[PlotInput],
    radar_count: usize,
    vertex_spacing_s: f64,
) -> Selection {
    let mut tracks = Vec::with_capacity(association.shared.len());
    let mut duration = 0.0;
    for track in &association.shared {
        let track_plots = thin_references(&track.plots, plots, radar_count);
        if track_plots.len() < 2 * MIN_PLOTS_PER_SEGMENT {
            continue;
        }
        let kept: Vec<Plot> = track_plots
            .iter()
            .map(|&i| {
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
        duration += kept[kept.len() - 1].time_s - kept[0].time_s;
        tracks.push((track.key, kept));
    }
    // Every track has two vertices more than its duration over the spacing, and one for rounding.
    let usable_vertices = MAX_VERTICES.saturating_sub(3 * tracks.len()).max(1) as f64;
    let vertex_spacing_s = vertex_spacing_s.max(duration / usable_vertices);
    Selection {
        tracks,
        vertex_spacing_s,
    }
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
    use crate::associate::AssociatedTrack;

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

    /// `count` shared tracks of `per_track` plots each, alternating between radars 0 and 1, `step_s` apart.
    fn shared_tracks(count: usize, per_track: usize, step_s: f64) -> (Association, Vec<PlotInput>) {
        let mut all = Vec::new();
        let mut shared = Vec::new();
        for track in 0..count {
            let first = all.len();
            all.extend((0..per_track).map(|k| PlotInput {
                radar: (k % 2) as u8,
                time_s: k as f64 * step_s,
                range_m: 50_000.0 + track as f64,
                azimuth_rad: 1.0,
                altitude: None,
                mode_s: Some(track as u32),
                mode3a: None,
            }));
            shared.push(AssociatedTrack {
                key: TrackKey::ModeS(track as u32),
                plots: (first..all.len()).collect(),
                plots_per_radar: vec![per_track.div_ceil(2), per_track / 2],
            });
        }
        let association = Association {
            shared,
            tracks: count,
            unidentified: 0,
            single_radar: 0,
            reference_unmatched: 0,
        };
        (association, all)
    }

    #[test]
    fn every_shared_track_goes_in_with_all_its_plots() {
        // More aircraft and plots than the solve's capacities were (256 aircraft, 131 072 plots).
        let (association, all) = shared_tracks(300, 500, 5.0);
        let selection = select(&association, &all, 2, 20.0);
        assert_eq!(selection.tracks.len(), 300);
        assert!(selection.tracks.iter().all(|(_, plots)| plots.len() == 500));
        let keys: Vec<TrackKey> = selection.tracks.iter().map(|(key, _)| *key).collect();
        let expected: Vec<TrackKey> = association.shared.iter().map(|track| track.key).collect();
        assert_eq!(keys, expected);
        // 300 tracks of 2 495 s need 37 425 vertices at 20 s: they fit the vertex index.
        assert_eq!(selection.vertex_spacing_s, 20.0);
    }

    #[test]
    fn the_spacing_widens_only_when_the_vertices_would_not_fit() {
        // 40 tracks of 100 000 s: 200 000 vertices at 20 s.
        let (association, all) = shared_tracks(40, 11, 10_000.0);
        let selection = select(&association, &all, 2, 20.0);
        assert_eq!(selection.tracks.len(), 40);
        let duration = 40.0 * 100_000.0;
        let vertices = duration / selection.vertex_spacing_s + 3.0 * 40.0;
        assert!(selection.vertex_spacing_s > 20.0, "{}", selection.vertex_spacing_s);
        assert!(vertices <= MAX_VERTICES as f64 * (1.0 + 1e-12), "{vertices} vertices");
        assert!(
            vertices > 0.99 * MAX_VERTICES as f64,
            "{vertices} vertices: widened more than needed"
        );
    }
}
