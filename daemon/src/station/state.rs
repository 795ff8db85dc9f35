//! What a checkpoint keeps of a station, and how a station takes it back.

use serde::{Deserialize, Serialize};

use super::ingest::PlotKey;
use super::{BiasFilter, Station, DUPLICATE_MEMORY, MAX_FILTER_HISTORY};
use crate::associate::PlotInput;
use crate::report::Counters;

/// Everything a checkpoint restores (see [`crate::checkpoint`]).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct StationState {
    /// Buffered plots, oldest first; radar indices refer to `radars`.
    pub plots: Vec<PlotInput>,
    /// (SAC, SIC) of each sensor index the plots and filters use (radars, then references), to map them onto a
    /// changed configuration.
    pub radars: Vec<(u8, u8)>,
    pub filters: Vec<Option<BiasFilter>>,
    /// Per radar index, the combined estimates later windows may start from, oldest first.
    pub filter_history: Vec<Vec<BiasFilter>>,
    pub latest_s: Option<f64>,
    pub next_solve_s: Option<f64>,
    pub counters: Counters,
}

impl Station {
    /// The state a checkpoint keeps.
    pub fn state(&self) -> StationState {
        StationState {
            plots: self.plots.iter().copied().collect(),
            radars: (self.config.radars.iter().map(|radar| (radar.sac, radar.sic)))
                .chain(
                    self.config
                        .references
                        .iter()
                        .map(|reference| (reference.sac, reference.sic)),
                )
                .collect(),
            filters: self.filters.clone(),
            filter_history: self
                .history
                .iter()
                .map(|history| history.iter().copied().collect())
                .collect(),
            latest_s: self.latest_s,
            next_solve_s: self.next_solve_s,
            counters: self.counters.clone(),
        }
    }

    /// Restores a checkpoint's state onto this (fresh) station. Radars are matched by SAC/SIC, so a changed
    /// configuration keeps what still applies; plots of radars no longer configured are dropped. If the
    /// checkpoint's plots are older than a window (`age_s` of wall time since it was written), only the filters
    /// are kept, their variance grown by the drift over that time.
    pub fn restore(&mut self, state: StationState, age_s: f64) {
        let map: Vec<Option<u8>> = state
            .radars
            .iter()
            .map(|&(sac, sic)| self.config.sensor_index(sac, sic).map(|i| i as u8))
            .collect();
        let drift = self.config.estimator.bias_drift_deg_per_sqrt_h.to_radians();
        for (old, filter) in state.filters.iter().enumerate() {
            if let (Some(Some(new)), Some(filter)) = (map.get(old), filter) {
                let mut filter = *filter;
                filter.variance_rad2 += drift * drift / 3600.0 * age_s.max(0.0);
                // A radar's filter only: a SAC/SIC that is a reference now has none.
                if let Some(slot) = self.filters.get_mut(usize::from(*new)) {
                    *slot = Some(filter);
                }
            }
        }
        for (old, history) in state.filter_history.into_iter().enumerate() {
            if let Some(Some(new)) = map.get(old) {
                let kept = history.len().saturating_sub(MAX_FILTER_HISTORY);
                if let Some(slot) = self.history.get_mut(usize::from(*new)) {
                    *slot = history.into_iter().skip(kept).collect();
                }
            }
        }
        self.counters = state.counters;
        if age_s > self.config.estimator.window_s || state.latest_s.is_none() {
            return;
        }
        for mut plot in state.plots {
            if let Some(Some(new)) = map.get(usize::from(plot.radar)) {
                plot.radar = *new;
                let key = PlotKey::of(&plot);
                if self.duplicates.insert(key) {
                    self.duplicate_order.push_back(key);
                }
                if self.duplicate_order.len() > DUPLICATE_MEMORY {
                    if let Some(old) = self.duplicate_order.pop_front() {
                        self.duplicates.remove(&old);
                    }
                }
                if self.plots.len() < self.config.estimator.max_plots {
                    self.plots.push_back(plot);
                }
            }
        }
        self.latest_s = state.latest_s;
        self.next_solve_s = state.next_solve_s;
    }
}
