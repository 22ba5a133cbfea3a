//! Invariants of the cost model on the built-in `paper` scenario, for arbitrary decision
//! vectors: what "feasible" promises, and that the breakdown adds up.

use std::sync::OnceLock;

use agripath::optim::Objective;
use agripath::path::pitch_deg;
use agripath::{Algorithm, Planner};
use proptest::prelude::*;

struct Fixture {
    planner: Planner,
    /// Control points of a feasible plan, to perturb.
    anchor: Vec<f64>,
}

fn fixture() -> &'static Fixture {
    static F: OnceLock<Fixture> = OnceLock::new();
    F.get_or_init(|| {
        let mut s = agripath_scenario::builtin("paper").expect("built-in");
        s.planner.particles = 40;
        s.planner.iterations = 40;
        let planner = Planner::new(s).expect("valid");
        let plan = planner
            .run(&agripath::Job::new(Algorithm::Cgpso, 3), &mut ())
            .into_plan();
        assert!(plan.measured.feasible, "the anchor plan must be feasible");
        let anchor = plan
            .measured
            .control_points
            .iter()
            .flatten()
            .copied()
            .collect();
        Fixture { planner, anchor }
    })
}

/// Checks everything a feasible evaluation promises against the exact terrain, along each
/// segment at 16 intermediate points, not only at the samples.
fn check_feasible_promise(x: &[f64]) -> bool {
    let f = fixture();
    let problem = f.planner.problem().expect("flight model");
    let s = f.planner.scenario();
    let e = problem.evaluate_full(x);
    let b = e.breakdown;
    let sum = b.length + b.collision + b.threat + b.elevation + b.penalty;
    assert!(
        (b.total - sum).abs() <= 1e-9 * b.total.abs().max(1.0),
        "{b:?}"
    );
    assert!((problem.cost(x) - b.total).abs() <= 1e-12 * b.total.abs().max(1.0));
    assert_eq!(
        e.raw.infeasible,
        !e.violations.is_empty(),
        "{:?}",
        e.violations
    );
    if e.raw.infeasible {
        assert!(b.penalty >= s.weights.infeasible);
        return false;
    }
    let terrain = &problem.cost.world.terrain;
    let u = &s.uav;
    for w in e.path.windows(2) {
        let (a, c) = (w[0], w[1]);
        assert!(
            pitch_deg(a, c) <= u.max_pitch_deg + 1e-9,
            "pitch {}",
            pitch_deg(a, c)
        );
        for k in 0..=16 {
            let t = k as f64 / 16.0;
            let p = [
                a[0] + t * (c[0] - a[0]),
                a[1] + t * (c[1] - a[1]),
                a[2] + t * (c[2] - a[2]),
            ];
            let clearance = p[2] - terrain.height(p[0], p[1]);
            assert!(clearance >= u.min_agl_m, "clearance {clearance} at {p:?}");
            assert!(p[2] <= u.max_alt_m + 1e-9, "above ceiling at {p:?}");
            for cy in &s.threats.cylinders {
                assert!(!cy.contains(p), "inside cylinder at {p:?}");
            }
        }
    }
    let len = agripath::path::length(&e.path);
    assert!(len <= u.max_path_m);
    true
}

/// Uniform vectors in the box, and perturbations of a feasible plan (so that both feasible
/// and infeasible cases are exercised).
fn vectors() -> impl Strategy<Value = Vec<f64>> {
    let f = fixture();
    let b = f.planner.problem().expect("flight model").bounds().clone();
    let d = b.dim();
    let (lo, hi) = (b.lo().to_vec(), b.hi().to_vec());
    let uniform = proptest::collection::vec(0.0..1.0f64, d).prop_map({
        let (lo, hi) = (lo.clone(), hi.clone());
        move |u| {
            u.iter()
                .enumerate()
                .map(|(i, t)| lo[i] + t * (hi[i] - lo[i]))
                .collect()
        }
    });
    let anchor = f.anchor.clone();
    let near = proptest::collection::vec(-1.0..1.0f64, d).prop_map(move |u| {
        u.iter()
            .enumerate()
            .map(|(i, t)| {
                // Lift altitude by 0-120 m (the plan hugs the terrain), move up to 150 m
                // across (it threads a narrow corridor).
                let shift = if i % 3 == 2 {
                    60.0 + t * 60.0
                } else {
                    t * 150.0
                };
                (anchor[i] + shift).clamp(lo[i], hi[i])
            })
            .collect()
    });
    prop_oneof![uniform, near]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn feasible_means_clear_along_every_segment(x in vectors()) {
        check_feasible_promise(&x);
    }
}

/// The property above is not vacuous: many perturbed vectors are feasible, and many are not.
#[test]
fn perturbations_cover_both_outcomes() {
    let f = fixture();
    let b = f.planner.problem().expect("flight model").bounds().clone();
    let mut feasible = 0;
    let n = 200;
    for i in 0..n {
        let x: Vec<f64> = f
            .anchor
            .iter()
            .enumerate()
            .map(|(j, v)| {
                // A deterministic spread of offsets: up to 150 m across, -40..+160 m in
                // altitude.
                let t = (((i * 7919 + j * 104_729) % 1000) as f64 / 500.0) - 1.0;
                let shift = if j % 3 == 2 {
                    60.0 + t * 100.0
                } else {
                    t * 150.0
                };
                b.clamp(j, v + shift)
            })
            .collect();
        if check_feasible_promise(&x) {
            feasible += 1;
        }
    }
    assert!(feasible > n / 10, "only {feasible} of {n} feasible");
    assert!(
        feasible < n,
        "all {n} feasible: the check never sees an infeasible path"
    );
}
