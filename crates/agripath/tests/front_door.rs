//! `Planner::run`, the one entry of the core: every kind of scenario through it, budgets
//! kept, thread counts irrelevant, and `compare` pairing with it.

use agripath::compare::{compare, CompareSpec};
use agripath::{Algorithm, Job, Loaded, Outcome, Planner};

fn small(name: &str, particles: usize, iterations: usize) -> Loaded {
    let mut s = agripath_scenario::builtin(name).expect("built-in");
    s.planner.particles = particles;
    s.planner.iterations = iterations;
    s
}

#[test]
fn every_kind_of_scenario_runs_through_the_same_entry() {
    for (name, mission) in [
        ("paper", false),
        ("inspection", true),
        ("spso-christmas", false),
    ] {
        let planner = Planner::new(small(name, 10, 5)).expect("valid");
        let outcome = planner.run(&Job::new(Algorithm::Pso, 3), &mut ());
        assert_eq!(outcome.mission().is_some(), mission, "{name}");
        let plan = outcome.plan();
        assert_eq!(plan.scenario, name);
        assert_eq!((plan.algorithm, plan.seed), ("pso", 3));
        assert!(
            plan.measured.cost.total.is_finite() && plan.measured.path.len() >= 2,
            "{name}"
        );
        // The JSON of a mission is the whole flight's plan with the mission beside it.
        let v = serde_json::to_value(&outcome).expect("encodes");
        assert_eq!(v["mission"].is_object(), mission, "{name}");
        assert_eq!(v["cost"]["total"].as_f64(), Some(plan.measured.cost.total));
    }
}

#[test]
fn a_budget_is_never_overrun() {
    for name in ["paper", "spso-christmas", "inspection"] {
        let planner = Planner::new(small(name, 10, 100)).expect("valid");
        for alg in Algorithm::ALL {
            let outcome = planner.run(&Job::new(alg, 1).with_budget(95), &mut ());
            let legs: Vec<&agripath::Plan> = match &outcome {
                Outcome::Plan(p) => vec![p.as_ref()],
                Outcome::Mission(m) => m.legs.iter().map(|l| &l.plan).collect(),
            };
            for p in legs {
                assert!(
                    p.run.evaluations <= 95,
                    "{name} {alg}: {}",
                    p.run.evaluations
                );
                assert!(p.run.iterations < 100, "{name} {alg}");
            }
        }
    }
}

#[test]
fn a_run_does_not_depend_on_the_thread_count() {
    for name in ["paper", "inspection", "spso-christmas", "fields"] {
        let planner = Planner::new(small(name, 12, 6)).expect("valid");
        let job = Job::new(Algorithm::Cgpso, 5);
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("pool");
            let p = pool.install(|| planner.run(&job, &mut ())).into_plan();
            (
                p.measured.path,
                p.measured.cost.total.to_bits(),
                p.run.history,
            )
        };
        assert_eq!(run(1), run(3), "{name}");
    }
}

#[test]
fn a_comparison_run_is_the_plan_of_its_job() {
    let planner = Planner::new(small("paper", 10, 10)).expect("valid");
    let spec = CompareSpec {
        algorithms: vec![Algorithm::Pso, Algorithm::De],
        runs: 2,
        base_seed: 7,
        budget: 110,
        baseline: Algorithm::Pso,
        reference: None,
    };
    let c = compare(&planner, &spec, &|| {});
    for r in &c.records {
        let alg = Algorithm::from_name(r.algorithm).expect("name");
        let plan = planner
            .run(&Job::new(alg, r.seed).with_budget(spec.budget), &mut ())
            .into_plan();
        assert_eq!(
            r.best_cost.to_bits(),
            plan.measured.cost.total.to_bits(),
            "{alg} {}",
            r.seed
        );
        assert_eq!(r.feasible, plan.measured.feasible);
        assert_eq!(planner.path_of(alg, &r.best_x), plan.measured.path);
    }
}

#[test]
fn a_shared_world_gives_the_plans_of_a_world_of_its_own() {
    let first = Planner::new(small("paper", 10, 5)).expect("valid");
    // Other optimizer settings, UAV and endpoints over the same field: the world is shared.
    let mut other = small("paper", 14, 4);
    other.uav.min_agl_m += 10.0;
    other.start.position[2] += 50.0;
    let shared = Planner::new_sharing(other.clone(), &first).expect("valid");
    let own = Planner::new(other).expect("valid");
    assert!(std::sync::Arc::ptr_eq(
        &shared.problem().expect("flight").cost.world,
        &first.problem().expect("flight").cost.world
    ));
    let job = Job::new(Algorithm::Cgpso, 9);
    let (a, b) = (
        shared.run(&job, &mut ()).into_plan(),
        own.run(&job, &mut ()).into_plan(),
    );
    assert_eq!(
        (a.measured.path, a.measured.cost.total.to_bits()),
        (b.measured.path, b.measured.cost.total.to_bits())
    );
    // Another field (one more cylinder) builds its own world.
    let mut moved = small("paper", 10, 5);
    moved.threats.cylinders.push(agripath::world::Cylinder {
        center: [1000.0, 1000.0],
        radius_m: 10.0,
        top_m: None,
    });
    let fresh = Planner::new_sharing(moved, &first).expect("valid");
    assert!(!std::sync::Arc::ptr_eq(
        &fresh.problem().expect("flight").cost.world,
        &first.problem().expect("flight").cost.world
    ));
}
