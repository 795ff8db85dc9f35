//! Problems from simulated scenarios: what the demo, the tests, the benchmarks and the Cortex-M run solve.

use heapless::Vec;
use rand_core::RngCore;

use crate::geo::LocalFrame;
use crate::plot::Plot;
use crate::problem::{Problem, ProblemConfig, ProblemError};
use crate::radar::{Radar, TermSet};
use crate::sim::adsb::AdsbStation;
use crate::sim::{Scenario, SimError};
use crate::storage::{Buffer, Storage};

/// Why a scenario could not become a problem.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ScenarioError {
    Sim(SimError),
    Problem(ProblemError),
}

impl core::fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            ScenarioError::Sim(e) => write!(f, "simulation: {e}"),
            ScenarioError::Problem(e) => write!(f, "problem: {e}"),
        }
    }
}

impl core::error::Error for ScenarioError {}

/// The scenario's radars as the estimator knows them: sites and noise sigmas, no errors, every term to estimate.
pub fn radars<const R: usize, const F: usize, const S: usize>(scenario: &Scenario<R, F, S>) -> Vec<Radar, R> {
    radars_estimating(scenario, TermSet::ALL)
}

/// The scenario's radars as the estimator knows them, each to have `terms` estimated.
pub fn radars_estimating<const R: usize, const F: usize, const S: usize>(
    scenario: &Scenario<R, F, S>,
    terms: TermSet,
) -> Vec<Radar, R> {
    scenario
        .radars()
        .iter()
        .map(|sim| Radar {
            site: sim.site,
            range_sigma_m: sim.sigma_range_m,
            azimuth_sigma_rad: sim.sigma_azimuth_rad,
            terms,
            kind: crate::radar::SensorKind::Radar,
        })
        .collect()
}

/// Simulates `scenario` and gathers each aircraft's plots into one track (association by truth: this is the
/// estimator's problem, not the daemon's). False plots are left out. Aircraft with too few plots are skipped.
///
/// To stay within one aircraft's plots of scratch memory, the scenario is run once per aircraft from a clone of
/// `rng`, so every pass draws the same plots.
pub fn build_problem<const R: usize, const F: usize, const S: usize, Store: Storage, G>(
    scenario: &Scenario<R, F, S>,
    rng: &G,
    config: ProblemConfig,
) -> Result<Problem<R, Store>, ScenarioError>
where
    G: RngCore + Clone,
{
    build_problem_estimating(scenario, rng, config, TermSet::ALL)
}

/// [`build_problem`], every radar to have `terms` estimated.
pub fn build_problem_estimating<const R: usize, const F: usize, const S: usize, Store: Storage, G>(
    scenario: &Scenario<R, F, S>,
    rng: &G,
    config: ProblemConfig,
    terms: TermSet,
) -> Result<Problem<R, Store>, ScenarioError>
where
    G: RngCore + Clone,
{
    let radars = radars_estimating(scenario, terms);
    build(scenario, &radars, rng, None, config)
}

/// [`build_problem_estimating`] with an ADS-B ground station as a position reference: the scenario's radars,
/// then the station (its reports are stored relative to the first radar's site), whose reports join their
/// aircraft's track. The station's noise is drawn from `station_rng`, independent of the radars'. The problem
/// needs room for one sensor more than the scenario has radars (`R2 > R`).
#[allow(clippy::too_many_arguments)]
pub fn build_problem_referenced<const R: usize, const F: usize, const S: usize, const R2: usize, Store: Storage, G>(
    scenario: &Scenario<R, F, S>,
    rng: &G,
    station: &AdsbStation,
    station_rng: &G,
    config: ProblemConfig,
    terms: TermSet,
) -> Result<Problem<R2, Store>, ScenarioError>
where
    G: RngCore + Clone,
{
    let too_many = ScenarioError::Problem(ProblemError::TooManyRadars);
    let mut radars: Vec<Radar, R2> = Vec::new();
    for radar in radars_estimating(scenario, terms) {
        radars.push(radar).map_err(|_| too_many)?;
    }
    let site = radars.first().map(|radar| radar.site).ok_or(too_many)?;
    let reference = Radar::position_reference(site, station.horizontal_sigma_m, station.vertical_sigma_m);
    radars.push(reference).map_err(|_| too_many)?;
    build(scenario, &radars, rng, Some((station, station_rng)), config)
}

/// One track per aircraft, of its radar plots and (with a station) its ADS-B reports as plots of the last sensor.
fn build<const R: usize, const F: usize, const S: usize, const R2: usize, Store: Storage, G>(
    scenario: &Scenario<R, F, S>,
    radars: &[Radar],
    rng: &G,
    station: Option<(&AdsbStation, &G)>,
    config: ProblemConfig,
) -> Result<Problem<R2, Store>, ScenarioError>
where
    G: RngCore + Clone,
{
    let mut problem = Problem::new(radars, config).map_err(ScenarioError::Problem)?;
    // The station is the last sensor, its reports stored relative to the first radar's site (both set up by
    // `build_problem_referenced`, which gives a station only with radars before it).
    let reference = station.map(|(station, station_rng)| {
        let site = LocalFrame::at(radars[0].site);
        (station, station_rng, site, (radars.len() - 1) as u8)
    });
    let mut plots = Store::Plots::<Plot>::default();
    for aircraft in 0..scenario.flights().len() {
        plots.clear();
        let mut overflow = false;
        // What the simulator dropped (misses, coverage) is its business; the tracks take what it emitted.
        let _summary = scenario
            .run(&mut rng.clone(), |sim| {
                if sim.aircraft == Some(aircraft) && plots.push(sim.plot).is_err() {
                    overflow = true;
                }
            })
            .map_err(ScenarioError::Sim)?;
        if let Some((station, station_rng, site, index)) = &reference {
            scenario
                .run_adsb(station, &mut (*station_rng).clone(), |report| {
                    if report.aircraft == aircraft
                        && plots
                            .push(Plot::at_position(*index, site, &report.position, report.time_s))
                            .is_err()
                    {
                        overflow = true;
                    }
                })
                .map_err(ScenarioError::Sim)?;
        }
        if overflow {
            return Err(ScenarioError::Problem(ProblemError::TooManyPlots));
        }
        match problem.add_track(&plots) {
            Ok(_) | Err(ProblemError::TrackTooShort) => {}
            Err(e) => return Err(ScenarioError::Problem(e)),
        }
    }
    Ok(problem)
}
