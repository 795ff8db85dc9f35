//! The paper-size problem (4 radars, about 2000 plots, about 600 unknowns) with the capacities it needs, shared
//! by the host example, the benchmarks and the Cortex-M run so that all of them solve exactly the same thing.

use rand_core::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

use crate::problem::{Problem, ProblemConfig};
use crate::radar::{Term, TermSet};
use crate::scenario::{build_problem_estimating, ScenarioError};
use crate::sim::PaperScenario;
use crate::storage::Fixed;

/// Capacities of the paper-size problem: 3 tracks, 256 vertices, 2048 plots (and 4 radars).
pub type PaperStorage = Fixed<3, 256, 2048>;
pub type PaperProblem = Problem<4, PaperStorage>;

/// The solvers' workspaces for it: the azimuth bias is the only term estimated, so they store that term's
/// columns alone ([`crate::solve::stored_terms`]), a sixth of the whole model's per-vertex memory.
pub type PaperLm = crate::solve::lm::LevenbergMarquardt<4, PaperStorage, 1>;
pub type PaperHookeJeeves = crate::solve::hooke_jeeves::HookeJeeves<4, PaperStorage, 1>;

/// Vertex spacing that gives the paper's ~600 unknowns on [`PaperScenario::paper_size`].
pub const PAPER_VERTEX_SPACING_S: f64 = 12.5;

/// The paper-size problem simulated with noise seed `seed`: the source's configuration, radars whose only error is
/// an azimuth bias, estimated alone. (The whole error model on the Cortex-M is not measured yet.)
pub fn paper_problem(seed: u64) -> Result<PaperProblem, ScenarioError> {
    let scenario = PaperScenario::paper_size().map_err(ScenarioError::Sim)?;
    let config = ProblemConfig {
        vertex_spacing_s: PAPER_VERTEX_SPACING_S,
        ..ProblemConfig::default()
    };
    build_problem_estimating(
        &scenario,
        &Xoshiro256PlusPlus::seed_from_u64(seed),
        config,
        TermSet::of(&[Term::AzimuthBias]),
    )
}

/// Solves the paper-size problem with both solvers and writes one line per solver, radar and term:
/// `<solver> radar <i> <term> <value> sigma <value>` (angles in degrees), then each solver's termination and cost. The
/// Cortex-M run and the host example print this same text, and CI compares the two.
pub fn write_paper_results<W: core::fmt::Write>(out: &mut W, seed: u64) -> core::fmt::Result {
    use crate::radar::Term;
    use crate::solve::hooke_jeeves::HookeJeevesConfig;
    use crate::solve::lm::LmConfig;
    use crate::solve::{Estimate, SolveReport};

    let problem = match paper_problem(seed) {
        Ok(problem) => problem,
        Err(e) => return writeln!(out, "error {e}"),
    };
    writeln!(
        out,
        "problem plots {} vertices {} radars {}",
        problem.plots().len(),
        problem.vertex_count(),
        4
    )?;
    let write_report = |out: &mut W, name: &str, report: &SolveReport<4>| -> core::fmt::Result {
        for (i, radar) in report.radars.iter().enumerate() {
            writeln!(out, "{name} radar {i} {:?}", radar.status)?;
            for term in Term::ALL {
                let unit = if term.is_angle() {
                    180.0 / core::f64::consts::PI
                } else {
                    1.0
                };
                if let (Some(value), Some(sigma)) = (radar.term(term), radar.sigma(term)) {
                    writeln!(
                        out,
                        "{name} radar {i} {term:?} {:.6e} sigma {:.3e}",
                        value * unit,
                        sigma * unit
                    )?;
                }
            }
        }
        writeln!(
            out,
            "{name} {:?} iterations {} cost {:.6}",
            report.termination, report.iterations, report.cost
        )
    };

    let mut estimate = Estimate::from_plots(&problem);
    let report = PaperLm::new().solve(&problem, &mut estimate, &LmConfig::default());
    write_report(out, "lm", &report)?;

    let mut estimate = Estimate::from_plots(&problem);
    let mut search_rng = Xoshiro256PlusPlus::seed_from_u64(seed ^ 0x5eed);
    let report = PaperHookeJeeves::new().solve(&problem, &mut estimate, &HookeJeevesConfig::default(), &mut search_rng);
    write_report(out, "hj", &report)
}
