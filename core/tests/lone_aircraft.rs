//! A few aircraft alone in the window, seen by eight radars with the whole error model: the last half hour of the
//! day preset (`Scenario::day`), where the daemon reported an eccentricity 11 sigma off (its azimuth bias had
//! been held, the eccentricity left to absorb it), and the day's first minutes, where azimuth biases came out up
//! to 6 sigma off (the eccentricity held, its true value absorbed). Whatever this geometry leaves undetermined
//! must be held and listed, and considered in the sigmas of what it correlates with; no reported term may be
//! further from the truth than its sigma allows.

use azbias_core::problem::{Problem, ProblemConfig};
use azbias_core::radar::Term;
use azbias_core::scenario::build_problem;
use azbias_core::sim::{DayScenario, Scenario};
use azbias_core::solve::lm::{LevenbergMarquardt, LmConfig};
use azbias_core::solve::report::HELD_TERM_SIGMA;
use azbias_core::solve::{Estimate, TimeBiasGauge};
use azbias_core::storage::Fixed;
use rand_core::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

type LoneProblem = Problem<8, Fixed<4, 2048, 8192>>;
type LoneScenario = Scenario<8, 4, 48>;

/// The day's radars and the flights in the air over `[start_s, end_s]`, plots in that span only.
fn window_of_the_day(start_s: f64, end_s: f64) -> LoneScenario {
    let day = Box::new(DayScenario::day(1).unwrap());
    let mut scenario = LoneScenario::new();
    scenario.weather_offset_m = day.weather_offset_m;
    for radar in day.radars() {
        scenario.add_radar(*radar).unwrap();
    }
    for flight in day
        .flights()
        .iter()
        .filter(|f| f.start_s() < end_s && f.end_s() > start_s)
    {
        scenario.add_flight(flight.clone()).unwrap();
    }
    scenario.start_s = start_s;
    scenario.end_s = end_s;
    scenario
}

/// The windows: the night's last half hours (one aircraft), and the day's first minutes (one to three aircraft,
/// where the eccentricity is undetermined and held, and the azimuth bias absorbs its true value unless its
/// sigma considers it).
const WINDOWS: [(f64, f64, u64); 8] = [
    (81_597.0, 83_397.0, 1),
    (81_597.0, 83_397.0, 2),
    (81_597.0, 83_397.0, 3),
    (81_800.0, 83_600.0, 4),
    (82_000.0, 83_800.0, 5),
    (0.0, 1_300.0, 6),
    (0.0, 1_550.0, 7),
    (0.0, 1_650.0, 8),
];

fn lone_aircraft_reports_only_what_it_determines() {
    let mut worst: f64 = 0.0;
    let mut widest: f64 = 0.0;
    for (start_s, end_s, seed) in WINDOWS {
        let scenario = window_of_the_day(start_s, end_s);
        assert!(!scenario.flights().is_empty(), "no aircraft from {start_s} to {end_s}");
        let problem: Box<LoneProblem> = Box::new(
            build_problem(
                &scenario,
                &Xoshiro256PlusPlus::seed_from_u64(seed),
                ProblemConfig::default(),
            )
            .unwrap(),
        );
        let mut estimate = Estimate::from_plots(&*problem);
        let mut solver = Box::new(LevenbergMarquardt::<8, Fixed<4, 2048, 8192>>::new());
        let report = solver.solve(&problem, &mut estimate, &LmConfig::default());
        assert!(report.termination.was_successful(), "{report:?}");
        let truth: Vec<_> = scenario.radars().iter().map(|radar| radar.errors).collect();
        let timed: Vec<usize> = (0..truth.len())
            .filter(|r| report.radars[*r].term(Term::TimeBias).is_some())
            .collect();
        let mean_time_bias = match report.time_bias_gauge {
            TimeBiasGauge::MeanZero => timed.iter().map(|r| truth[*r].time_bias_s).sum::<f64>() / timed.len() as f64,
            _ => 0.0,
        };
        for (r, radar) in report.radars.iter().enumerate() {
            for term in Term::ALL {
                if let (Some(value), Some(sigma)) = (radar.term(term), radar.sigma(term)) {
                    let gauge = if term == Term::TimeBias { mean_time_bias } else { 0.0 };
                    let error = (value - (truth[r].get(term) - gauge)) / sigma;
                    eprintln!("{start_s}-{end_s}: radar {r} {term:?} {error:.2} sigma");
                    worst = worst.max(error.abs());
                    // Considered held terms widen a sigma, but by what they may hide, not without bound.
                    let typical = HELD_TERM_SIGMA[term.index()];
                    assert!(
                        sigma < 10.0 * typical,
                        "{term:?} sigma {sigma} against a typical size {typical}"
                    );
                    widest = widest.max(sigma / typical);
                }
            }
        }
    }
    eprintln!("worst {worst:.2} sigma; widest sigma {widest:.2} of its term's typical size");
    assert!(worst < 4.0, "worst {worst:.2} sigma");
}

/// The day preset and eight-radar problems are megabytes: built on a thread with room for them.
#[test]
fn lone_aircraft_over_eight_radars() {
    std::thread::Builder::new()
        .stack_size(256 << 20)
        .spawn(lone_aircraft_reports_only_what_it_determines)
        .unwrap()
        .join()
        .unwrap();
}
