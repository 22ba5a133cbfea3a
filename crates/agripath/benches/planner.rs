//! Benchmarks of the hot path on the built-in `paper` scenario at its default sampling:
//! one cost evaluation and one gradient, a full 100 x 100 CGPSO and PSO run, and `auto` end
//! to end.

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

/// Control points of a feasible path round the southern end of the wall, like those the
/// planners find (about 23 km, 490 samples); fixed so that the benchmark measures the same
/// work whatever the optimizers do.
const DETOUR: [f64; 9] = [
    9869.2, 7565.0, 793.6, 11658.3, 3569.0, 1207.2, 15894.7, 5416.8, 1290.3,
];

/// One evaluation of a feasible detour, the typical late-run case.
#[divan::bench]
fn evaluate_detour(bencher: Bencher) {
    let planner = planner();
    let x = DETOUR.to_vec();
    let problem = planner.problem().expect("flight model");
    bencher.bench(|| problem.cost(divan::black_box(&x)));
}

/// One evaluation of the straight start-goal line (infeasible: crosses terrain and cylinders).
#[divan::bench]
fn evaluate_straight_line(bencher: Bencher) {
    let planner = planner();
    let x = planner.problem().expect("flight model").straight_line();
    let problem = planner.problem().expect("flight model");
    bencher.bench(|| problem.cost(divan::black_box(&x)));
}

/// The gradient of the detour's cost (every term, through the spline), one thread: what
/// one step of `auto`'s gradient polish pays at a feasible point, against
/// `evaluate_detour`.
#[divan::bench]
fn gradient_detour(bencher: Bencher) {
    let planner = planner();
    let x = DETOUR.to_vec();
    let problem = planner.problem().expect("flight model");
    bencher.bench(|| {
        problem.cost_gradient(divan::black_box(&x), agripath::model::cost::Penalty::Exact)
    });
}

/// A full run at the paper's budget: 100 particles x 100 iterations, all threads.
#[divan::bench(args = [Algorithm::Cgpso, Algorithm::Pso], sample_count = 10)]
fn full_run(bencher: Bencher, algorithm: Algorithm) {
    let planner = planner();
    let e = planner
        .problem()
        .expect("flight model")
        .evaluate_full(&DETOUR);
    assert!(
        !e.raw.infeasible,
        "the benchmark detour must be feasible: {:?}",
        e.violations
    );
    bencher.bench(|| {
        planner
            .run(&agripath::Job::new(algorithm, 1), &mut ())
            .into_plan()
            .measured
            .cost
            .total
    });
}

/// The same PSO run under each constraint method (`planner.constraints`): what Deb's rules
/// and the ε level cost beside the penalty's one number.
#[divan::bench(args = ["penalty", "feasibility", "epsilon"], sample_count = 10)]
fn full_run_constraints(bencher: Bencher, method: &str) {
    let mut s = agripath_scenario::builtin("paper").expect("built-in scenario");
    s.planner.constraints = match method {
        "penalty" => agripath::Constraints::Penalty,
        "feasibility" => agripath::Constraints::Feasibility,
        _ => agripath::Constraints::Epsilon,
    };
    let planner = Planner::new(s).expect("valid");
    bencher.bench(|| {
        planner
            .run(&agripath::Job::new(Algorithm::Pso, 1), &mut ())
            .into_plan()
            .measured
            .cost
            .total
    });
}

/// One `auto` plan, in-process on all threads (the figure of docs/performance.md's
/// "auto, end to end"): `paper`, the hard field and `spso-christmas` at their budgets.
#[divan::bench(args = ["paper", "hard-field", "spso-christmas"], sample_count = 10)]
fn auto_plan(bencher: Bencher, name: &str) {
    let s = match name {
        "hard-field" => {
            let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../../scenarios/hard-field.toml");
            agripath_scenario::load(&p).expect("the hard field loads")
        }
        _ => agripath_scenario::builtin(name).expect("built-in scenario"),
    };
    let planner = Planner::new(s).expect("valid");
    let job = agripath::Job::new(Algorithm::Auto, 1);
    bencher.bench(|| {
        let plan = planner.run(&job, &mut ()).into_plan();
        assert!(plan.measured.feasible);
        plan.measured.cost.total
    });
}

/// Building the world and its height field from the scenario.
#[divan::bench(sample_count = 10)]
fn build_problem(bencher: Bencher) {
    let s = agripath_scenario::builtin("paper").expect("built-in scenario");
    bencher.bench(|| Planner::new(s.clone()).expect("valid"));
}

/// Sampling the spline of the detour alone (no cost), into the hot path's coordinate
/// arrays (baseline instruction set: the hot path's own copy is compiled for AVX2 too).
#[divan::bench]
fn sample_detour(bencher: Bencher) {
    let planner = planner();
    let knots = planner.problem().expect("flight model").knots(&DETOUR);
    let spacing = planner.problem().expect("flight model").sample_spacing();
    let mut sampler = agripath::path::Sampler::new();
    bencher.bench_local(|| {
        sampler
            .sample_arrays(divan::black_box(&knots), spacing)
            .len()
    });
}

/// One SPSO run on the SPSO scenario at the SPSO budget (500 particles x
/// 200 iterations, 100,500 evaluations of the SPSO cost).
#[divan::bench(sample_count = 5)]
fn spso_christmas_run(bencher: Bencher) {
    let s = agripath_scenario::builtin("spso-christmas").expect("built-in scenario");
    let planner = Planner::new(s).expect("valid");
    let job = agripath::Job::new(Algorithm::Spso, 1);
    bencher.bench(|| planner.run(&job, &mut ()).plan().measured.cost.total);
}

/// The paper scenario with `n` extra keep-out cylinders of 20 m spread over the space.
fn with_cylinders(n: usize) -> Planner {
    let mut s = agripath_scenario::builtin("paper").expect("built-in scenario");
    let mut state: u64 = 0x2545_f491_4f6c_dd1d;
    while s.threats.cylinders.len() < 3 + n {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        let u = (state >> 11) as f64 / (1u64 << 53) as f64;
        let v = ((state >> 3) % 1_000_003) as f64 / 1_000_003.0;
        let c = agripath::world::Cylinder {
            center: [20_000.0 * u, 20_000.0 * v],
            radius_m: 20.0,
            top_m: None,
        };
        if !c.contains(s.start.position) && !c.contains(s.goal.position) {
            s.threats.cylinders.push(c);
        }
    }
    Planner::new(s).expect("valid")
}

/// One evaluation of the detour against 1 to 10,000 extra cylinders (spatial index).
#[divan::bench(args = [1, 10, 100, 1000, 10000])]
fn scaling_cylinders(bencher: Bencher, n: usize) {
    let planner = with_cylinders(n);
    let x = DETOUR.to_vec();
    let problem = planner.problem().expect("flight model");
    bencher.bench(|| problem.cost(divan::black_box(&x)));
}

/// One evaluation of the detour sampled from 240 m to 2.4 m apart (about 100 to 10,000
/// samples).
#[divan::bench(args = [240.0, 48.0, 24.0, 4.8, 2.4])]
fn scaling_samples(bencher: Bencher, spacing: f64) {
    let mut s = agripath_scenario::builtin("paper").expect("built-in scenario");
    s.planner.sample_spacing_m = spacing;
    let planner = Planner::new(s).expect("valid");
    let x = DETOUR.to_vec();
    let problem = planner.problem().expect("flight model");
    bencher.bench(|| problem.cost(divan::black_box(&x)));
}

/// One evaluation with 3 to 30 control points (on the straight line).
#[divan::bench(args = [3, 10, 30])]
fn scaling_control_points(bencher: Bencher, n: usize) {
    let mut s = agripath_scenario::builtin("paper").expect("built-in scenario");
    s.planner.control_points = n;
    let planner = Planner::new(s).expect("valid");
    let x = planner.problem().expect("flight model").straight_line();
    let problem = planner.problem().expect("flight model");
    bencher.bench(|| problem.cost(divan::black_box(&x)));
}

/// A CGPSO run of 20 iterations with 10 to 1,000 particles.
#[divan::bench(args = [10, 100, 1000], sample_count = 5)]
fn scaling_particles(bencher: Bencher, n: usize) {
    let mut s = agripath_scenario::builtin("paper").expect("built-in scenario");
    s.planner.particles = n;
    s.planner.iterations = 20;
    let planner = Planner::new(s).expect("valid");
    bencher.bench(|| {
        planner
            .run(&agripath::Job::new(Algorithm::Cgpso, 1), &mut ())
            .into_plan()
            .measured
            .cost
            .total
    });
}

/// The inspection scenario's start-to-pump-station leg with the scan replaced by `n`
/// detections on 30 towers along the leg (the same voxels whatever `n`).
fn with_detections(n: usize) -> (agripath::leg::LegPlanner, Vec<f64>) {
    let mut s = agripath_scenario::builtin("inspection").expect("built-in scenario");
    let (a, b) = (s.start.position, s.inspection_positions()[1]);
    let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut rnd = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let detections: Vec<agripath::world::Detection> = (0..n)
        .map(|i| {
            let t = (i % 30) as f64 / 30.0 + 0.01;
            let c = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]) + 60.0];
            agripath::world::Detection {
                position: [c[0] + 6.0 * rnd(), c[1] + 6.0 * rnd(), 60.0 * rnd()],
                strength: None,
            }
        })
        .collect();
    let sp = s.space;
    let o = s.scenario.obstacles.as_mut().expect("obstacles");
    o.min_hits = 1;
    let settings = o.settings();
    s.data.obstacles = Some(std::sync::Arc::new(
        agripath::world::VoxelGrid::build(
            &detections,
            settings,
            [sp.x[0], sp.y[0], sp.z[0]],
            [sp.x[1], sp.y[1], sp.z[1]],
        )
        .expect("within the limit"),
    ));
    let planner = Planner::new(s).expect("valid");
    let leg = planner.leg(a, b, 60_000.0);
    let x = leg.problem().expect("flight model").straight_line();
    // Shift the control points onto the towers' line, low enough to cross them.
    let x = x
        .chunks(3)
        .flat_map(|c| [c[0], c[1] + 60.0, c[2]])
        .collect::<Vec<f64>>();
    // The benchmark measures real work only if the path does cross the towers.
    let e = leg.problem().expect("flight model").evaluate_full(&x);
    let crossings = e
        .violations
        .iter()
        .filter(|v| v.kind == agripath::ViolationKind::ObstacleCollision)
        .count();
    assert!(crossings > 0, "the leg must cross the towers");
    (leg, x)
}

/// One evaluation of a leg through 30 scanned towers built from 1,000 to 1,000,000
/// detections: the voxel walk costs the same whatever the number of detections.
#[divan::bench(args = [1_000, 10_000, 100_000, 1_000_000], sample_count = 50)]
fn scaling_detections(bencher: Bencher, n: usize) {
    let (leg, x) = with_detections(n);
    let problem = leg.problem().expect("flight model");
    bencher.bench(|| problem.cost(divan::black_box(&x)));
}

/// The pattern of the built-in `fields` scenario's concave east field (a pond, a pylon),
/// heading searched at every degree, without a headland and with one or two passes.
#[divan::bench(args = [0, 1, 2], sample_count = 10)]
fn coverage_pattern(bencher: Bencher, passes: u32) {
    let mut s = agripath_scenario::builtin("fields").expect("built-in scenario");
    for f in &mut s.fields {
        f.headland_passes = passes;
    }
    let planner = Planner::new(s).expect("valid");
    let fields = agripath::mission::coverage::fields(planner.legs());
    let east = fields
        .iter()
        .find(|f| f.spec.name == "east")
        .expect("east field");
    bencher.bench(|| {
        agripath::mission::coverage::pattern::pattern(divan::black_box(east), [200.0, 1300.0])
    });
}

/// A field of `n` vertices (a 250 m ellipse with every other vertex 30 m out: the most a
/// field may have is 5,000), its pattern's sprayed pieces rasterised for the coverage report
/// (up to 4 million cells, each tested against the outline).
#[divan::bench(args = [100, 1_000, 5_000], sample_count = 10)]
fn coverage_stats(bencher: Bencher, n: usize) {
    let mut s = agripath_scenario::builtin("fields").expect("built-in scenario");
    s.fields.truncate(1);
    s.fields[0].polygon = (0..n)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            let r = if k % 2 == 1 { 280.0 } else { 250.0 };
            [875.0 + r * a.cos(), 1700.0 + 0.8 * r * a.sin()]
        })
        .collect();
    s.fields[0].heading_deg = agripath::world::field::Heading::Degrees(90.0);
    let planner = Planner::new(s).expect("valid");
    let fields = agripath::mission::coverage::fields(planner.legs());
    let pieces: Vec<Vec<[f64; 2]>> =
        agripath::mission::coverage::pattern::pattern(&fields[0], [200.0, 1300.0])
            .spray_pieces()
            .iter()
            .map(|&(a, b)| vec![a, b])
            .collect();
    bencher.bench(|| {
        agripath::mission::coverage::coverage_stats(divan::black_box(&fields[0]), &pieces)
    });
}

/// The pattern of a U-shaped field (a 400 x 60 m base, two 60 m arms 400 m up): the single
/// best direction, then each cell of the decompositions tried swept its own way.
#[divan::bench(sample_count = 10)]
fn coverage_pattern_per_cell(bencher: Bencher) {
    let mut s = agripath_scenario::builtin("fields").expect("built-in scenario");
    s.fields.truncate(1);
    s.fields[0].polygon = [
        [0.0, 0.0],
        [400.0, 0.0],
        [400.0, 460.0],
        [340.0, 460.0],
        [340.0, 60.0],
        [60.0, 60.0],
        [60.0, 460.0],
        [0.0, 460.0],
    ]
    .iter()
    .map(|p| [p[0] + 700.0, p[1] + 1500.0])
    .collect();
    let planner = Planner::new(s).expect("valid");
    let fields = agripath::mission::coverage::fields(planner.legs());
    bencher.bench(|| {
        agripath::mission::coverage::pattern::pattern(divan::black_box(&fields[0]), [200.0, 1300.0])
    });
}
