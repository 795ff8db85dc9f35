//! Speed of the estimation on the paper-size problem (4 radars, 1936 plots, 577 unknowns): one cost evaluation,
//! one Levenberg–Marquardt solve and one Hooke–Jeeves solve, each from the plots-only initial estimate.
//! Targets on one core of the 2-core development machine: LM <= 2 ms, Hooke–Jeeves + random search <= 100 ms.

use azbias_core::paper::{paper_problem, PaperProblem};
use azbias_core::solve::hooke_jeeves::{HookeJeeves, HookeJeevesConfig};
use azbias_core::solve::lm::{LevenbergMarquardt, LmConfig};
use azbias_core::solve::Estimate;
use criterion::{criterion_group, criterion_main, Criterion};
use rand_core::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

fn paper() -> Box<PaperProblem> {
    Box::new(paper_problem(1).expect("the paper scenario fits its capacities"))
}

fn cost(c: &mut Criterion) {
    let problem = paper();
    let estimate = Estimate::from_plots(&*problem);
    c.bench_function("paper/cost", |b| {
        b.iter(|| problem.cost(std::hint::black_box(&estimate)))
    });
}

fn levenberg_marquardt(c: &mut Criterion) {
    let problem = paper();
    let initial = Estimate::from_plots(&*problem);
    let mut solver = Box::new(LevenbergMarquardt::new());
    c.bench_function("paper/lm_solve", |b| {
        b.iter(|| {
            let mut estimate = initial.clone();
            solver.solve(&problem, &mut estimate, &LmConfig::default())
        })
    });
}

fn hooke_jeeves(c: &mut Criterion) {
    let problem = paper();
    let initial = Estimate::from_plots(&*problem);
    let mut solver = Box::new(HookeJeeves::new());
    let mut group = c.benchmark_group("paper");
    group.sample_size(10);
    group.bench_function("hooke_jeeves_solve", |b| {
        b.iter(|| {
            let mut estimate = initial.clone();
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
            solver.solve(&problem, &mut estimate, &HookeJeevesConfig::default(), &mut rng)
        })
    });
    group.finish();
}

criterion_group!(benches, cost, levenberg_marquardt, hooke_jeeves);
criterion_main!(benches);
