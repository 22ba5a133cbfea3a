//! Planning over the real SPSO elevation model: loading, refusals, and what "feasible"
//! promises along every segment against the DEM itself.

use std::path::{Path, PathBuf};

use agripath::{Algorithm, Planner};

fn scenario_file() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/spso-christmas-metres.toml")
}

#[test]
fn feasible_plans_clear_the_dem_along_every_segment() {
    let mut s = agripath_scenario::load(&scenario_file()).expect("loads");
    s.planner.particles = 60;
    s.planner.iterations = 60;
    let planner = Planner::new(s).expect("valid");
    let straight = planner
        .problem()
        .expect("flight model")
        .evaluate_full(&planner.problem().expect("flight model").straight_line());
    assert!(
        straight.raw.infeasible,
        "the straight line crosses the threat cylinders"
    );
    let terrain = &planner.problem().expect("flight model").cost.world.terrain;
    let sc = planner.scenario();
    let mut feasible_plans = 0;
    for (alg, seed) in [
        (Algorithm::Pso, 1),
        (Algorithm::Cgpso, 2),
        (Algorithm::De, 3),
    ] {
        let plan = planner
            .run(&agripath::Job::new(alg, seed), &mut ())
            .into_plan();
        if !plan.measured.feasible {
            continue;
        }
        feasible_plans += 1;
        for w in plan.measured.path.windows(2) {
            for k in 0..=16 {
                let t = k as f64 / 16.0;
                let p: Vec<f64> = (0..3).map(|i| w[0][i] + t * (w[1][i] - w[0][i])).collect();
                let agl = p[2] - terrain.height(p[0], p[1]);
                assert!(
                    agl >= sc.uav.min_agl_m,
                    "{}: {agl} m above ground at {p:?}",
                    alg.name()
                );
                assert!(
                    agl <= 200.0,
                    "{}: {agl} m above ground at {p:?}",
                    alg.name()
                );
                for c in &sc.threats.cylinders {
                    assert!(!c.contains([p[0], p[1], p[2]]));
                }
            }
        }
    }
    assert!(feasible_plans >= 2, "only {feasible_plans} feasible plans");
}

#[test]
fn dem_problems_are_named() {
    let text = std::fs::read_to_string(scenario_file()).expect("read");
    let dir = scenario_file().parent().expect("dir").to_path_buf();
    // A space larger than the DEM.
    let big = text.replacen("x = [0.0, 5220.0]", "x = [0.0, 6000.0]", 1);
    let e = agripath_scenario::parse_in(&big, "big.toml", Some(&dir)).expect_err("refused");
    let msg = e.to_string();
    assert!(
        msg.contains("key `space`") && msg.contains("outside the elevation model"),
        "{msg}"
    );
    // A missing file, named with its line.
    let gone = text.replacen("ChrismasTerrain.tif", "Nowhere.tif", 1);
    let e = agripath_scenario::parse_in(&gone, "gone.toml", Some(&dir)).expect_err("refused");
    let msg = e.to_string();
    let line = gone
        .lines()
        .position(|l| l.contains("Nowhere.tif"))
        .expect("line")
        + 1;
    assert!(msg.starts_with(&format!("gone.toml:{line}:")), "{msg}");
    assert!(
        msg.contains("terrain.dem.path") && msg.contains("cannot open"),
        "{msg}"
    );
    // Printing and reading back keeps the DEM reference.
    let s = agripath_scenario::parse_in(&text, "ok.toml", Some(&dir)).expect("loads");
    let again = agripath_scenario::parse_in(
        &agripath_scenario::to_toml(&s).expect("toml"),
        "x",
        Some(&dir),
    )
    .expect("loads back");
    assert_eq!(s, again);
}

#[test]
fn thinned_waypoints_clear_the_dem() {
    let mut s = agripath_scenario::load(&scenario_file()).expect("loads");
    s.planner.particles = 60;
    s.planner.iterations = 60;
    let planner = Planner::new(s).expect("valid");
    let plan = planner
        .run(&agripath::Job::new(Algorithm::Pso, 1), &mut ())
        .into_plan();
    assert!(plan.measured.feasible);
    let cost = &planner.problem().expect("flight model").cost;
    let terrain = &cost.world.terrain;
    let sc = planner.scenario();
    for tol in [5.0, 50.0, 500.0] {
        let t = agripath::model::waypoints::thin(
            cost,
            &plan.measured.path,
            sc.planner.sample_spacing_m,
            agripath::model::waypoints::ThinSpec {
                tolerance_m: tol,
                max_waypoints: 1000,
            },
        )
        .expect("thins");
        for w in t.points.windows(2) {
            assert!(agripath::path::pitch_deg(w[0], w[1]) <= sc.uav.max_pitch_deg + 1e-9);
            for k in 0..=100 {
                let u = k as f64 / 100.0;
                let p: Vec<f64> = (0..3).map(|i| w[0][i] + u * (w[1][i] - w[0][i])).collect();
                let agl = p[2] - terrain.height(p[0], p[1]);
                assert!(
                    (sc.uav.min_agl_m..=200.0).contains(&agl),
                    "tolerance {tol}: {agl} at {p:?}"
                );
            }
        }
    }
}

#[test]
fn dem_and_mountains_add_up() {
    let text = std::fs::read_to_string(scenario_file()).expect("read");
    let dir = scenario_file().parent().expect("dir").to_path_buf();
    let plain = agripath_scenario::parse_in(&text, "a.toml", Some(&dir)).expect("loads");
    let hill = text.replacen(
        "[geo]",
        "[[terrain.mountains]]\ncenter = [2600.0, 2000.0]\nheight_m = 40.0\nspread_m = [300.0, 300.0]\n\n[geo]",
        1,
    );
    let with = agripath_scenario::parse_in(&hill, "b.toml", Some(&dir)).expect("loads");
    let a = Planner::new(plain).expect("valid");
    let b = Planner::new(with).expect("valid");
    let (ta, tb) = (
        &a.problem().expect("flight model").cost.world.terrain,
        &b.problem().expect("flight model").cost.world.terrain,
    );
    assert!((tb.height(2600.0, 2000.0) - ta.height(2600.0, 2000.0) - 40.0).abs() < 1e-9);
    assert!((tb.height(500.0, 500.0) - ta.height(500.0, 500.0)).abs() < 1e-6);
    // The height field the cost model reads agrees within its bound.
    let fb = &b.problem().expect("flight model").cost.world.field;
    for (x, y) in [(2600.0, 2000.0), (2612.5, 1987.5), (100.0, 4000.0)] {
        assert!((fb.height(x, y) - tb.height(x, y)).abs() <= fb.error_bound() + 1e-9);
    }
}
