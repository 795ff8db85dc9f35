//! The bias filter: each radar's window estimates combined over time, a scalar Kalman step with a random walk,
//! combining only independent (non-overlapping) windows. See docs/algorithm.md.

use serde::{Deserialize, Serialize};

use super::Station;

/// A window estimate this many sigmas from the filter's (both uncertainties combined) restarts the filter: the
/// radar was realigned, or the earlier estimate was wrong.
const FILTER_RESET_SIGMAS: f64 = 5.0;
/// Combined estimates kept per radar for later windows to start from (about `window_s / period_s` are needed).
pub const MAX_FILTER_HISTORY: usize = 4096;

/// One radar's combined bias estimate, as of one solve.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BiasFilter {
    pub bias_rad: f64,
    pub variance_rad2: f64,
    /// Plot time (continuous s) of the solve.
    pub time_s: f64,
}

impl BiasFilter {
    /// Combines a window's estimate `bias_rad` +- `sigma_rad`, ending at `time_s`, with `prior`: the combined
    /// estimate as of a solve at or before the window's first plot, so that it holds none of the window's plots
    /// and the two are independent (successive windows overlap: adding each to the last combined estimate would
    /// count the shared plots over and over). The prior's variance grows by the random walk
    /// `drift_rad2_per_s * dt` first. Without a prior the window's estimate stands alone; one beyond
    /// `FILTER_RESET_SIGMAS` of the prior restarts from it (the radar was realigned, or the prior was wrong).
    pub fn combine(
        prior: Option<BiasFilter>,
        bias_rad: f64,
        sigma_rad: f64,
        time_s: f64,
        drift_rad2_per_s: f64,
    ) -> BiasFilter {
        let measurement = sigma_rad * sigma_rad;
        let alone = BiasFilter {
            bias_rad,
            variance_rad2: measurement,
            time_s,
        };
        let Some(prior) = prior else {
            return alone;
        };
        let predicted = prior.variance_rad2 + drift_rad2_per_s * (time_s - prior.time_s).max(0.0);
        let innovation = bias_rad - prior.bias_rad;
        if innovation.abs() > FILTER_RESET_SIGMAS * (predicted + measurement).sqrt() {
            return alone;
        }
        let gain = predicted / (predicted + measurement);
        BiasFilter {
            bias_rad: prior.bias_rad + gain * innovation,
            // (1 - gain) * predicted, in the form that stays exact when one variance dwarfs the other (1 - gain
            // would round to zero).
            variance_rad2: predicted * measurement / (predicted + measurement),
            time_s,
        }
    }
}

impl Station {
    /// Combines radar `index`'s estimate from the window of plots `[first_s, end_s]` with the newest combined
    /// estimate made no later than `first_s`, and keeps the result for later windows.
    pub(super) fn combine(
        &mut self,
        index: usize,
        bias: f64,
        sigma: f64,
        first_s: f64,
        end_s: f64,
        drift: f64,
    ) -> BiasFilter {
        let history = &mut self.history[index];
        // Entries older than the newest one before this window can serve no later window either.
        while history.len() >= 2 && history[1].time_s <= first_s {
            history.pop_front();
        }
        let prior = history.front().filter(|prior| prior.time_s <= first_s).copied();
        let filter = BiasFilter::combine(prior, bias, sigma, end_s, drift);
        // A solve of the same window again replaces its own entry.
        if history.back().is_some_and(|last| last.time_s >= end_s) {
            history.pop_back();
        }
        if history.len() >= MAX_FILTER_HISTORY {
            history.pop_front();
        }
        history.push_back(filter);
        self.filters[index] = Some(filter);
        filter
    }
}
