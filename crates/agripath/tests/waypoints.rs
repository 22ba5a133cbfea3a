//! Thinned waypoints keep what made the path feasible, along every straight segment.

use agripath::model::waypoints::{thin, ThinError, ThinSpec};
use agripath::path::pitch_deg;
use agripath::{Algorithm, Planner};

#[test]
fn thinned_segments_stay_clear_and_within_pitch() {
    let planner =
        Planner::new(agripath_scenario::builtin("paper").expect("built-in")).expect("valid");
    let plan = planner
        .run(&agripath::Job::new(Algorithm::Cgpso, 4), &mut ())
        .into_plan();
    assert!(plan.measured.feasible);
    let cost = &planner.problem().expect("flight model").cost;
    let spacing = planner.scenario().planner.sample_spacing_m;
    let u = &planner.scenario().uav;
    let terrain = &cost.world.terrain;
    let mut added_somewhere = false;
    for tol in [1.0, 10.0, 100.0, 1000.0] {
        let t = thin(
            cost,
            &plan.measured.path,
            spacing,
            ThinSpec {
                tolerance_m: tol,
                max_waypoints: 1000,
            },
        )
        .expect("thins");
        added_somewhere |= t.added_for_safety > 0;
        assert_eq!(t.points.first(), plan.measured.path.first());
        assert_eq!(t.points.last(), plan.measured.path.last());
        assert!(t.points.len() < plan.measured.path.len());
        for w in t.points.windows(2) {
            assert!(pitch_deg(w[0], w[1]) <= u.max_pitch_deg + 1e-9);
            for k in 0..=200 {
                let s = k as f64 / 200.0;
                let p: Vec<f64> = (0..3).map(|i| w[0][i] + s * (w[1][i] - w[0][i])).collect();
                let agl = p[2] - terrain.height(p[0], p[1]);
                assert!(agl >= u.min_agl_m, "tolerance {tol}: {agl} m at {p:?}");
                for c in &planner.scenario().threats.cylinders {
                    assert!(!c.contains([p[0], p[1], p[2]]));
                }
            }
        }
    }
    assert!(
        added_somewhere,
        "a coarse tolerance must need safety waypoints on this terrain"
    );
    let few = thin(
        cost,
        &plan.measured.path,
        spacing,
        ThinSpec {
            tolerance_m: 1.0,
            max_waypoints: 3,
        },
    );
    assert!(matches!(few, Err(ThinError::TooMany { .. })));
    // A path through the wall is refused, not exported.
    let straight = planner
        .problem()
        .expect("flight model")
        .path(&planner.problem().expect("flight model").straight_line());
    let bad = thin(cost, &straight, spacing, ThinSpec::default());
    assert!(matches!(bad, Err(ThinError::Infeasible(..))));
}
