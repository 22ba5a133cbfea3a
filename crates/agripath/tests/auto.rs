//! `--algo auto`: what it promises. A feasible path whenever its lattice holds one, a plan
//! never dearer than the best any stage found, the stage that produced it named, one plan
//! per seed on any thread count, the budget kept, and a reason when nothing is feasible.

use std::path::Path;

use agripath::report::auto::StageKind;
use agripath::{Algorithm, Job, Loaded, Planner, ViolationKind};

fn hard_field() -> Loaded {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/hard-field.toml");
    agripath_scenario::load(&p).expect("the hard field loads")
}

fn auto_plan(s: Loaded, seed: u64) -> agripath::Plan {
    Planner::new(s)
        .expect("valid")
        .run(&Job::new(Algorithm::Auto, seed), &mut ())
        .into_plan()
}

#[test]
fn a_scenario_naming_no_algorithm_plans_with_auto() {
    let s = hard_field();
    assert_eq!(s.planner.algorithm, Algorithm::Auto);
}

#[test]
fn the_hard_field_is_feasible_where_the_swarms_are_not() {
    let plan = auto_plan(hard_field(), 1);
    assert!(plan.measured.feasible, "{:?}", plan.measured.violations);
    let a = plan.auto.as_ref().expect("an auto report");
    assert!(a.lattices.iter().any(|l| l.found));
    assert!(a.no_feasible_path.is_none());
    // The sampling stage in front of the lattice already holds a feasible path.
    let sample = a.stages.first().expect("stages");
    assert_eq!(sample.stage, StageKind::Sample);
    assert!(sample.feasible, "{}", sample.detail);
    assert!(a.first_feasible_time_s.is_some());
    // A path through two gaps at opposite ends needs more than the scenario's 3 points.
    assert!(a.control_points > 3, "{}", a.control_points);
    // The best cost never rises from stage to stage, and the plan is the last one's best.
    let costs: Vec<f64> = a
        .stages
        .iter()
        .filter(|s| s.best_cost.is_finite())
        .map(|s| s.best_cost)
        .collect();
    assert!(costs.windows(2).all(|w| w[1] <= w[0]), "{costs:?}");
    assert_eq!(costs.last().copied(), Some(plan.measured.cost.total));
    assert!(a.stages.iter().any(|s| s.stage == a.produced_by));
    // The paper's CGPSO at the same budget lands on an infeasible path here.
    let cgpso = Planner::new(hard_field())
        .expect("valid")
        .run(&Job::new(Algorithm::Cgpso, 1), &mut ())
        .into_plan();
    assert!(!cgpso.measured.feasible);
}

#[test]
fn the_plan_is_never_dearer_than_the_lattice_path() {
    for name in ["paper", "spso-christmas"] {
        let mut s = agripath_scenario::builtin(name).expect("built-in");
        s.planner.particles = 20;
        s.planner.iterations = 20;
        let plan = auto_plan(s, 2);
        let a = plan.auto.as_ref().expect("report");
        let lattice = a
            .stages
            .iter()
            .find(|s| s.stage == StageKind::Lattice)
            .expect("a lattice stage");
        assert!(plan.measured.feasible, "{name}");
        if lattice.best_cost.is_finite() {
            assert!(plan.measured.cost.total <= lattice.best_cost, "{name}");
        }
        assert!(
            plan.run.evaluations <= 20 * 21,
            "{name}: {}",
            plan.run.evaluations
        );
    }
}

#[test]
fn one_seed_gives_one_plan_on_any_thread_count() {
    let mut s = hard_field();
    s.planner.particles = 20;
    s.planner.iterations = 10;
    // A ceiling at which no spline fit of the lattice path is feasible, so that the
    // seeded global stage runs too.
    s.uav.max_alt_m = 440.0;
    let planner = Planner::new(s).expect("valid");
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool")
            .install(|| {
                planner
                    .run(&Job::new(Algorithm::Auto, 4), &mut ())
                    .into_plan()
            })
    };
    let (one, two) = (run(1), run(2));
    assert_eq!(one.measured.path, two.measured.path);
    assert_eq!(one.measured.cost, two.measured.cost);
    assert_eq!(one.run.evaluations, two.run.evaluations);
    let a = one.auto.as_ref().expect("report");
    assert!(a.stages.iter().any(|s| s.stage == StageKind::Global));
}

#[test]
fn with_no_feasible_path_it_says_which_rule_blocks_and_where() {
    let mut s = hard_field();
    // Below the lowest gap: every route must cross a ridge above the ceiling.
    s.uav.max_alt_m = 250.0;
    s.planner.particles = 20;
    s.planner.iterations = 20;
    // A generous time limit: the searches that tell why get 70 % of it rather than 5 s
    // past the lattice stage, which a loaded machine can overrun.
    s.planner.time_limit_s = Some(300.0);
    let plan = auto_plan(s, 1);
    assert!(!plan.measured.feasible);
    let why = plan
        .auto
        .as_ref()
        .and_then(|a| a.no_feasible_path.as_ref())
        .expect("a reason");
    assert!(why.blocking.contains(&ViolationKind::Ceiling), "{why:?}");
    assert!(why.message.contains("ceiling"), "{}", why.message);
    let at = why.at.expect("where");
    // Where it breaks the ceiling is on one of the ridges (x = 7 km or 13 km).
    assert!(
        (at[0] - 7000.0).abs() < 1500.0 || (at[0] - 13000.0).abs() < 1500.0,
        "{at:?}"
    );
    assert!(!plan.measured.violations.is_empty());
}

/// A random field: Gaussian hills (some above the ceiling) and keep-out cylinders between a
/// start and a goal 9 km apart.
fn random_field(hills: &[(f64, f64, f64, f64)], towers: &[(f64, f64, f64)]) -> agripath::Scenario {
    use agripath::world::{Cylinder, Mountain};
    let mut s = agripath::Scenario {
        name: "random-field".into(),
        description: None,
        space: agripath::Space {
            x: [0.0, 10_000.0],
            y: [0.0, 10_000.0],
            z: [0.0, 1500.0],
        },
        start: agripath::Endpoint {
            position: [500.0, 5000.0, 150.0],
        },
        goal: agripath::Endpoint {
            position: [9500.0, 5000.0, 150.0],
        },
        uav: agripath::UavSpec {
            mass_kg: 20.0,
            cargo_kg: 5.0,
            max_cargo_kg: 10.0,
            max_path_m: 40_000.0,
            min_agl_m: 50.0,
            max_alt_m: 1200.0,
            max_agl_m: None,
            max_pitch_deg: 30.0,
            energy: None,
        },
        terrain: Default::default(),
        threats: Default::default(),
        planner: Default::default(),
        weights: Default::default(),
        cost: Default::default(),
        geo: None,
        obstacles: None,
        inspection_points: Vec::new(),
        mission: Default::default(),
        wind: None,
        fields: Vec::new(),
    };
    for &(x, y, h, spread) in hills {
        s.terrain.mountains.push(Mountain {
            center: [x, y],
            height_m: h,
            spread_m: [spread, spread],
        });
    }
    for &(x, y, r) in towers {
        s.threats.cylinders.push(Cylinder {
            center: [x, y],
            radius_m: r,
            top_m: None,
        });
    }
    s.planner.particles = 20;
    s.planner.iterations = 20;
    s
}

proptest::proptest! {
    #![proptest_config(proptest::test_runner::Config { cases: 96, ..Default::default() })]

    /// Whenever the grid reference (on its own 250 m x 100 m lattice) finds a feasible
    /// path, `auto` (on lattices of its own spacing) returns a feasible plan, at a small
    /// budget (420 evaluations); when it returns an infeasible one, it says why.
    #[test]
    fn auto_is_feasible_wherever_the_grid_reference_is(
        hills in proptest::collection::vec(
            (1500.0..8500.0f64, 0.0..10_000.0f64, 300.0..3000.0f64, 500.0..2500.0f64), 0..16),
        towers in proptest::collection::vec(
            (2000.0..8000.0f64, 1000.0..9000.0f64, 100.0..1500.0f64), 0..6),
    ) {
        let s = random_field(&hills, &towers);
        let Ok(planner) = Planner::new(s) else {
            // Start or goal inside a hill or a tower: not a field to plan.
            return Ok(());
        };
        let reference = planner.grid_plan(Default::default()).expect("flight model");
        let plan = planner.run(&Job::new(Algorithm::Auto, 1), &mut ()).into_plan();
        proptest::prop_assert!(plan.run.evaluations <= 420);
        if reference.found {
            proptest::prop_assert!(plan.measured.feasible, "{:?}", plan.measured.violations);
        }
        if !plan.measured.feasible {
            let a = plan.auto.as_ref().expect("report");
            proptest::prop_assert!(a.no_feasible_path.is_some());
        }
    }
}

#[test]
fn within_a_time_limit_the_sampled_path_is_polished_before_the_lattice() {
    // The anytime order: sample, the sampled path's fit and polish, then the lattice. What
    // the stages hold does not depend on the clock; only how far each gets does.
    let mut s = hard_field();
    s.planner.time_limit_s = Some(0.5);
    let plan = auto_plan(s, 1);
    let a = plan.auto.as_ref().expect("an auto report");
    let kinds: Vec<StageKind> = a.stages.iter().map(|s| s.stage).collect();
    // Sample, fit, the compass search (and a CMA-ES when it stopped early), the lattice.
    let lattice = kinds
        .iter()
        .position(|&k| k == StageKind::Lattice)
        .expect("a lattice stage");
    assert_eq!(
        &kinds[..2],
        &[StageKind::Sample, StageKind::Fit],
        "{kinds:?}"
    );
    assert!(lattice >= 3, "{kinds:?}");
    assert!(
        kinds[2..lattice].iter().all(|&k| k == StageKind::Polish),
        "{kinds:?}"
    );
    assert!(a.stages[0].feasible, "{}", a.stages[0].detail);
    // The quick polish holds a path no dearer than the sampled one, and the stages' ends
    // are in order, each after its own time.
    assert!(a.stages[2].best_cost <= a.stages[0].best_cost);
    for w in a.stages.windows(2) {
        assert!(w[1].end_time_s >= w[0].end_time_s, "{:?}", a.stages);
    }
    assert!(a.stages.iter().all(|s| s.end_time_s >= s.time_s));
    // Without a limit there is no quick stage: the lattice follows the sampling.
    let plain = auto_plan(hard_field(), 1);
    let a = plain.auto.as_ref().expect("an auto report");
    assert_eq!(a.stages[1].stage, StageKind::Lattice);
}

/// The plan's history (the best cost after each iteration of its optimizer stages, the
/// gradient polish one entry) never rises, and where a polish stage produced the plan, it
/// ends at the plan's cost: the gradient's point is in it, also where the budget ends in
/// the gradient polish (5,600 evaluations on `paper`: the compass search takes some 5,250)
/// and no CMA-ES comes after it.
#[test]
fn the_history_ends_at_the_polished_plan() {
    for (s, budget) in [
        (agripath_scenario::builtin("paper").expect("built-in"), None),
        (
            agripath_scenario::builtin("paper").expect("built-in"),
            Some(5_600),
        ),
        (hard_field(), None),
    ] {
        for seed in [1, 2] {
            let mut job = Job::new(Algorithm::Auto, seed);
            job.budget = budget;
            let plan = Planner::new(s.clone())
                .expect("valid")
                .run(&job, &mut ())
                .into_plan();
            let h = &plan.run.history;
            assert!(h.windows(2).all(|w| w[1] <= w[0]), "{h:?}");
            let a = plan.auto.as_ref().expect("report");
            assert!(
                a.stages.iter().any(|s| s.detail.starts_with("L-BFGS")),
                "the gradient polish ran"
            );
            if a.produced_by == StageKind::Polish {
                assert_eq!(
                    h.last().copied(),
                    Some(plan.measured.cost.total),
                    "{budget:?}"
                );
            }
        }
    }
}
