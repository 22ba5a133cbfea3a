//! Benchmarks of the hot path on the built-in `paper` scenario at its default sampling:
//! one cost evaluation, and a full 100 x 100 CGPSO and PSO run.

use agripath::optim::Objective;
use agripath::{Algorithm, Planner};
use divan::Bencher;

fn main() {
    divan::main();
}

fn planner() -> Planner {
    let s = agripath_scenario::builtin("paper").expect("built-in scenario");
    Planner::new(s).expect("valid")
}

/// One evaluation of a feasible path found by CGPSO (seed 1), the typical late-run case.
#[divan::bench]
fn evaluate_planned_path(bencher: Bencher) {
    let planner = planner();
    let plan = planner.plan_with(Algorithm::Cgpso, 1, &mut ());
    let x: Vec<f64> = plan.control_points.iter().flatten().copied().collect();
    let problem = planner.problem();
    bencher.bench(|| problem.cost(divan::black_box(&x)));
}

/// One evaluation of the straight start-goal line (infeasible: crosses terrain and cylinders).
#[divan::bench]
fn evaluate_straight_line(bencher: Bencher) {
    let planner = planner();
    let x = planner.problem().straight_line();
    let problem = planner.problem();
    bencher.bench(|| problem.cost(divan::black_box(&x)));
}

/// A full run at the paper's budget: 100 particles x 100 iterations, all threads.
#[divan::bench(args = [Algorithm::Cgpso, Algorithm::Pso], sample_count = 10)]
fn full_run(bencher: Bencher, algorithm: Algorithm) {
    let planner = planner();
    bencher.bench(|| planner.plan_with(algorithm, 1, &mut ()).cost.total);
}

/// Building the world and its height field from the scenario.
#[divan::bench(sample_count = 10)]
fn build_problem(bencher: Bencher) {
    let s = agripath_scenario::builtin("paper").expect("built-in scenario");
    bencher.bench(|| Planner::new(s.clone()).expect("valid"));
}

/// Sampling the spline of the planned path alone (no cost).
#[divan::bench]
fn sample_planned_path(bencher: Bencher) {
    let planner = planner();
    let plan = planner.plan_with(Algorithm::Cgpso, 1, &mut ());
    let x: Vec<f64> = plan.control_points.iter().flatten().copied().collect();
    let knots = planner.problem().knots(&x);
    let spacing = planner.problem().sample_spacing();
    let mut sampler = agripath::path::Sampler::new();
    bencher.bench_local(|| sampler.sample(divan::black_box(&knots), spacing).len());
}
