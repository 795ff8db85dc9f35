//! The straight line a track's prediction follows: fitted to its plots of the last [`FIT_SPAN_S`] seconds.

use std::collections::VecDeque;

use super::{AssociationConfig, FITTED_SPEED_LIMIT_FACTOR, FIT_MIN_PLOTS, FIT_SPAN_S};

/// A straight line through a track's recent plots.
#[derive(Clone, Copy, Debug)]
pub(super) struct Fit {
    pub(super) mean_time_s: f64,
    mean_position: [f64; 2],
    pub(super) velocity: [f64; 2],
}

impl Fit {
    /// The line fitted to the plots of `history` since `FIT_SPAN_S` before `last_time_s`, if they are enough and
    /// its speed is believable.
    ///
    /// Those plots are the tail of `history` (it is in time order). The sums about the means take a second pass
    /// over them: one pass's sums of squares of times of day would cancel most of the velocity's digits.
    pub(super) fn of(history: &VecDeque<(f64, [f64; 2])>, last_time_s: f64, config: &AssociationConfig) -> Option<Fit> {
        // A linear search: most of a track's history is recent (a plot a second or more, HISTORY of them).
        let first = history
            .iter()
            .position(|(t, _)| *t >= last_time_s - FIT_SPAN_S)
            .unwrap_or(history.len());
        let recent = history.range(first..);
        let count = recent.len();
        let span = recent.clone().next_back().map_or(0.0, |l| l.0) - recent.clone().next().map_or(0.0, |f| f.0);
        if count < FIT_MIN_PLOTS || span < FIT_SPAN_S / 2.0 {
            return None;
        }
        let n = count as f64;
        let mut sum_t = 0.0;
        let mut mean_p = [0.0; 2];
        for (t, p) in recent.clone() {
            sum_t += t;
            mean_p[0] += p[0] / n;
            mean_p[1] += p[1] / n;
        }
        let mean_t = sum_t / n;
        let mut stt = 0.0;
        let mut stp = [0.0; 2];
        for (t, p) in recent {
            let dt = t - mean_t;
            stt += dt * dt;
            stp[0] += dt * (p[0] - mean_p[0]);
            stp[1] += dt * (p[1] - mean_p[1]);
        }
        let velocity = [stp[0] / stt, stp[1] / stt];
        let limit = config.max_speed_mps * FITTED_SPEED_LIMIT_FACTOR;
        let speed_squared = velocity[0] * velocity[0] + velocity[1] * velocity[1];
        (speed_squared <= limit * limit).then_some(Fit {
            mean_time_s: mean_t,
            mean_position: mean_p,
            velocity,
        })
    }

    pub(super) fn at(&self, time_s: f64) -> [f64; 2] {
        [
            self.mean_position[0] + self.velocity[0] * (time_s - self.mean_time_s),
            self.mean_position[1] + self.velocity[1] * (time_s - self.mean_time_s),
        ]
    }
}
