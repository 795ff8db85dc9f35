//! What `azbias simulate` writes beside the feed: the truth, each radar's site and errors under the report's
//! keys, and the ADS-B station's, as JSON.

use azbias_core::asterix::DataSource;
use azbias_core::sim::Scenario;
use serde::Serialize;

use super::{radar_name, SimulateArgs};

/// The ADS-B station of the truth file.
#[derive(Debug, Serialize)]
pub(super) struct TruthAdsb {
    pub(super) sac: u8,
    pub(super) sic: u8,
    pub(super) period_s: f64,
    pub(super) equipped_fraction: f64,
    pub(super) horizontal_sigma_m: f64,
    pub(super) vertical_sigma_m: f64,
    pub(super) nic: u8,
    pub(super) nacp: u8,
    /// Reports emitted, and those made bad.
    pub(super) reports: usize,
    pub(super) bad_reports: usize,
    /// Aircraft that broadcast.
    pub(super) equipped_aircraft: usize,
}

/// One radar of the truth file.
#[derive(Debug, Serialize)]
pub(super) struct TruthRadar {
    pub(super) name: String,
    pub(super) sac: u8,
    pub(super) sic: u8,
    pub(super) latitude_deg: f64,
    pub(super) longitude_deg: f64,
    pub(super) height_m: f64,
    pub(super) rotation_period_s: f64,
    /// The simulated errors, under the report's keys.
    pub(super) azimuth_bias_deg: f64,
    pub(super) ecc_sin_deg: f64,
    pub(super) ecc_cos_deg: f64,
    pub(super) range_bias_m: f64,
    pub(super) range_gain: f64,
    pub(super) time_bias_s: f64,
    pub(super) range_sigma_m: f64,
    pub(super) azimuth_sigma_deg: f64,
    pub(super) plots: usize,
}

#[derive(Debug, Serialize)]
pub(super) struct Truth {
    pub(super) scenario: String,
    pub(super) seed: u64,
    pub(super) aircraft: usize,
    pub(super) plots: usize,
    pub(super) false_plots: usize,
    pub(super) north_markers: usize,
    pub(super) start_tod_s: Option<f64>,
    pub(super) end_tod_s: Option<f64>,
    pub(super) radars: Vec<TruthRadar>,
    /// The ADS-B station (`--adsb`), or `null`.
    pub(super) adsb: Option<TruthAdsb>,
}

/// What a run of the scenario emitted.
pub(super) struct Played {
    /// Aircraft with at least one plot emitted.
    pub(super) aircraft: usize,
    pub(super) plots: usize,
    pub(super) false_plots: usize,
    pub(super) north_markers: usize,
    /// Plots of each radar.
    pub(super) per_radar: Vec<usize>,
    pub(super) start_tod_s: Option<f64>,
    pub(super) end_tod_s: Option<f64>,
}

/// The truth file's content: the scenario, its radars as simulated, and what the run emitted.
pub(super) fn truth<const R: usize, const F: usize, const S: usize>(
    args: &SimulateArgs,
    scenario: &Scenario<R, F, S>,
    sources: &[DataSource],
    played: &Played,
) -> Truth {
    let radar_count = scenario.radars().len();
    Truth {
        scenario: format!("{:?}", args.scenario).to_lowercase(),
        seed: args.seed,
        aircraft: played.aircraft,
        plots: played.plots,
        false_plots: played.false_plots,
        north_markers: played.north_markers,
        start_tod_s: played.start_tod_s,
        end_tod_s: played.end_tod_s,
        radars: scenario
            .radars()
            .iter()
            .zip(sources)
            .zip(&played.per_radar)
            .enumerate()
            .map(|(index, ((radar, source), &plots))| TruthRadar {
                name: radar_name(index, radar_count),
                sac: source.sac,
                sic: source.sic,
                latitude_deg: radar.site.latitude_deg(),
                longitude_deg: radar.site.longitude_deg(),
                height_m: radar.site.height_m,
                rotation_period_s: radar.rotation_period_s,
                azimuth_bias_deg: radar.errors.azimuth_bias_rad.to_degrees(),
                ecc_sin_deg: radar.errors.ecc_sin_rad.to_degrees(),
                ecc_cos_deg: radar.errors.ecc_cos_rad.to_degrees(),
                range_bias_m: radar.errors.range_bias_m,
                range_gain: radar.errors.range_gain,
                time_bias_s: radar.errors.time_bias_s,
                range_sigma_m: radar.sigma_range_m,
                azimuth_sigma_deg: radar.sigma_azimuth_rad.to_degrees(),
                plots,
            })
            .collect(),
        adsb: None,
    }
}
