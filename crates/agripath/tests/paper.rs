//! The paper's experiment at its Table 1 settings on the built-in `paper` scenario, over 10
//! seeds: what holds for this implementation (see docs/results.md for 30 seeds).

use agripath::optim::stats::Summary;
use agripath::{Algorithm, Planner};

#[test]
fn both_find_feasible_paths_and_cgpso_converges_sooner() {
    let scenario = agripath_scenario::builtin("paper").expect("built-in");
    let planner = Planner::new(scenario).expect("valid");
    let straight = planner
        .problem()
        .expect("flight model")
        .evaluate_full(&planner.problem().expect("flight model").straight_line());
    assert!(
        straight.raw.infeasible,
        "the straight line must be infeasible"
    );
    let mut conv = [Vec::new(), Vec::new()];
    for (i, alg) in [Algorithm::Pso, Algorithm::Cgpso].into_iter().enumerate() {
        for seed in 1..=10 {
            let plan = planner
                .run(&agripath::Job::new(alg, seed), &mut ())
                .into_plan();
            assert!(
                plan.measured.feasible,
                "{} seed {seed}: {:?}",
                alg.name(),
                plan.measured.violations
            );
            // Much better than any infeasible path, and longer than the blocked straight line.
            assert!(plan.measured.cost.total < 5.0);
            assert!(plan.measured.length_m > plan.measured.straight_line_m * 1.1);
            conv[i].push(plan.run.converged_iteration as f64);
        }
    }
    let pso = Summary::of(&conv[0]).expect("runs");
    let cgpso = Summary::of(&conv[1]).expect("runs");
    // The paper's claim of faster convergence (38 against 45 iterations) holds here too.
    assert!(
        cgpso.mean < pso.mean,
        "cgpso converged at {:.1} on average, pso at {:.1}",
        cgpso.mean,
        pso.mean
    );
}

#[test]
fn grid_reference_is_feasible_and_beats_the_straight_line_detours() {
    let scenario = agripath_scenario::builtin("paper").expect("built-in");
    let planner = Planner::new(scenario).expect("valid");
    let r = planner
        .grid_plan(agripath::report::auto::GridSpec::default())
        .expect("flight model");
    assert!(r.found);
    let mut log = agripath::model::violations::ViolationLog::default();
    let (bd, raw, stats) = planner
        .problem()
        .expect("flight model")
        .cost
        .evaluate(&r.path, &mut log);
    assert!(!raw.infeasible, "{:?}", log.finish());
    assert_eq!(bd.total, r.cost.total);
    assert_eq!(r.path.first(), Some(&[6000.0, 15000.0, 200.0]));
    assert_eq!(r.path.last(), Some(&[20000.0, 10000.0, 1000.0]));
    // Shortcutting never makes it worse than the lattice path it came from.
    assert!(r.cost.total <= r.lattice_cost + 1e-9);
    // A real detour round the wall, and no worse than what the swarms reach.
    assert!(stats.length_m > 1.1 * planner.problem().expect("flight model").cost.straight_m);
    let plan = planner
        .run(&agripath::Job::new(Algorithm::Cgpso, 1), &mut ())
        .into_plan();
    assert!(
        r.cost.total < plan.measured.cost.total,
        "{} vs {}",
        r.cost.total,
        plan.measured.cost.total
    );
}
