//! Inspection missions on the built-in `inspection` scenario: the joined path passes every
//! point and is feasible along every segment; too little range splits the tour; the scanned
//! obstacles are avoided where the straight line would hit them.

use agripath::mission::inspection;
use agripath::{Algorithm, Planner, ViolationKind};

fn scenario() -> agripath::Loaded {
    agripath_scenario::builtin("inspection").expect("built-in")
}

fn quick(mut s: agripath::Loaded) -> Planner {
    s.planner.particles = 40;
    s.planner.iterations = 40;
    Planner::new(s).expect("valid")
}

#[test]
fn joined_path_passes_every_point_and_is_feasible_everywhere() {
    let planner = quick(scenario());
    let m = inspection::plan(
        planner.legs(),
        &agripath::Job::new(Algorithm::Cgpso, 3),
        &mut (),
    );
    assert!(m.plan.measured.feasible, "{:?}", m.plan.measured.violations);
    assert_eq!(m.mission.order.len(), 6);
    assert_eq!(
        m.mission.ordering,
        agripath::report::mission::Ordering::Exact
    );
    let path = &m.plan.measured.path;
    for p in planner.scenario().inspection_positions() {
        assert!(path.contains(&p), "the path misses {p:?}");
    }
    let home = planner.scenario().start.position;
    assert_eq!((path.first(), path.last()), (Some(&home), Some(&home)));
    // The whole joined path, scored again by the cost model: no rule broken anywhere.
    let (_, raw, stats) = planner
        .problem()
        .expect("flight model")
        .cost
        .evaluate(path, &mut ());
    assert!(!raw.infeasible);
    assert!((stats.length_m - m.plan.measured.length_m).abs() < 1e-6 * m.plan.measured.length_m);
    let legs_length: f64 = m.legs.iter().map(|l| l.plan.measured.length_m).sum();
    assert!((legs_length - m.plan.measured.length_m).abs() < 1e-6);
    assert!(m
        .mission
        .flights
        .iter()
        .all(|f| f.within_range && f.range_used_m <= m.mission.range_m));
}

#[test]
fn heavier_cargo_splits_the_tour_into_feasible_flights() {
    let mut s = scenario();
    s.uav.cargo_kg = 10.0;
    let planner = quick(s);
    let range = planner.scenario().flight_range_m();
    // 60 km x (25 / 35)^1.5.
    assert!((range - 60_000.0 * (25.0f64 / 35.0).powf(1.5)).abs() < 1e-6);
    let m = inspection::plan(
        planner.legs(),
        &agripath::Job::new(Algorithm::Cgpso, 3),
        &mut (),
    );
    assert!(m.mission.split && m.mission.flights.len() >= 2);
    assert!(m.plan.measured.feasible, "{:?}", m.plan.measured.violations);
    let mut visited: Vec<usize> = Vec::new();
    for f in &m.mission.flights {
        assert!(f.within_range && f.range_used_m <= range, "{f:?}");
        let first = &m.legs[f.legs[0]];
        let last = &m.legs[*f.legs.last().expect("legs")];
        assert_eq!((first.from.as_str(), last.to.as_str()), ("start", "start"));
        assert!(f.legs.iter().all(|&l| m.legs[l].plan.measured.feasible));
        visited.extend(&f.points);
    }
    visited.sort_unstable();
    assert_eq!(visited, (0..6).collect::<Vec<_>>());
}

#[test]
fn a_point_out_of_range_is_reported_not_hidden() {
    let mut s = scenario();
    s.mission.range_empty_m = Some(12_000.0);
    let planner = quick(s);
    let m = inspection::plan(
        planner.legs(),
        &agripath::Job::new(Algorithm::Pso, 1),
        &mut (),
    );
    assert!(!m.plan.measured.feasible);
    let why = m.mission.problem.as_deref().expect("a reason");
    assert!(why.contains("alone needs"), "{why}");
    assert!(m
        .plan
        .measured
        .violations
        .iter()
        .any(|v| v.kind == ViolationKind::Length));
}

#[test]
fn scanned_obstacles_are_avoided_where_the_straight_line_hits_them() {
    let planner = quick(scenario());
    let sc = planner.scenario();
    // Start to the pump station: the straight line runs into the 90 m tower at (3600, 9740).
    let pump = sc.inspection_positions()[1];
    let leg = planner.leg(sc.start.position, pump, 60_000.0);
    let line = agripath::path::Sampler::new()
        .sample(&[sc.start.position, pump], 50.0)
        .to_vec();
    let mut log = agripath::model::violations::ViolationLog::default();
    leg.problem()
        .expect("flight model")
        .cost
        .evaluate(&line, &mut log);
    let hit = log.finish();
    assert!(
        hit.iter()
            .any(|v| v.kind == ViolationKind::ObstacleCollision),
        "{hit:?}"
    );
    let plan = leg.plan_leg(&agripath::Job::new(Algorithm::Cgpso, 5), &mut ());
    assert!(plan.measured.feasible, "{:?}", plan.measured.violations);
    let grid = sc.data.obstacles.as_ref().expect("grid");
    for w in plan.measured.path.windows(2) {
        assert_eq!(grid.segment_penetration(w[0], w[1]).0, 0.0);
    }
}

#[test]
fn pinned_points_keep_their_place() {
    let mut s = scenario();
    s.inspection_points[5].order = Some(1); // north plot first
    s.inspection_points[0].order = Some(6); // south field last
    let planner = quick(s);
    let m = inspection::plan(
        planner.legs(),
        &agripath::Job::new(Algorithm::Pso, 2),
        &mut (),
    );
    assert_eq!(m.mission.order[0], 5);
    assert_eq!(m.mission.order[5], 0);
}

#[test]
fn warm_started_legs_never_cost_more_than_their_feasible_straight_line() {
    let planner = quick(scenario());
    let warm = inspection::plan(
        planner.legs(),
        &agripath::Job::new(Algorithm::Cgpso, 2),
        &mut (),
    );
    let mut cold_sc = planner.scenario().clone();
    cold_sc.mission.warm_start = false;
    let cold = inspection::plan(
        Planner::new(cold_sc).expect("valid").legs(),
        &agripath::Job::new(Algorithm::Cgpso, 2),
        &mut (),
    );
    let mut straight_legs = 0;
    for leg in &warm.legs {
        assert!(leg.warm_start, "{} -> {}", leg.from, leg.to);
        if leg.estimate != agripath::report::mission::EstimateKind::StraightLine {
            continue;
        }
        straight_legs += 1;
        let (a, b) = (
            leg.plan.measured.path[0],
            *leg.plan.measured.path.last().expect("a path"),
        );
        let p = planner.leg(a, b, warm.mission.range_m);
        let line = p.problem().expect("flight model").straight_line();
        let line_cost = agripath::optim::Objective::cost(p.problem().expect("flight model"), &line);
        assert!(
            leg.plan.measured.cost.total <= line_cost,
            "{} -> {}: {} > {}",
            leg.from,
            leg.to,
            leg.plan.measured.cost.total,
            line_cost
        );
        assert!(
            leg.plan.measured.length_m <= leg.estimate_m * 1.01,
            "{} -> {}",
            leg.from,
            leg.to
        );
    }
    assert!(straight_legs >= 3);
    assert!(cold.legs.iter().all(|l| !l.warm_start));
    let total = |m: &agripath::report::mission::MissionPlan| {
        m.legs
            .iter()
            .map(|l| l.plan.measured.cost.total)
            .sum::<f64>()
    };
    assert!(
        total(&warm) < total(&cold),
        "{} vs {}",
        total(&warm),
        total(&cold)
    );
}

#[test]
fn missions_compare_at_equal_budgets_per_leg_on_any_thread_count() {
    use agripath::compare::{compare, CompareSpec};
    let mut sc = scenario();
    sc.planner.particles = 20;
    let planner = Planner::new(sc).expect("valid");
    let spec = CompareSpec {
        algorithms: vec![Algorithm::Pso, Algorithm::Cgpso],
        runs: 2,
        base_seed: 4,
        budget: 20 * 16,
        baseline: Algorithm::Pso,
        reference: None,
    };
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool")
            .install(|| compare(&planner, &spec, &|| {}))
    };
    let (one, two) = (run(1), run(2));
    assert!(one.mission && one.reference.is_none());
    assert_eq!(one.records.len(), 4);
    let points = planner.scenario().inspection_positions();
    for (a, b) in one.records.iter().zip(&two.records) {
        assert_eq!(
            (a.best_cost, a.length_m, &a.path),
            (b.best_cost, b.length_m, &b.path)
        );
        // Every leg within the budget; the whole mission flown.
        let legs = 7;
        assert!(a.evaluations <= legs * spec.budget, "{}", a.evaluations);
        assert_eq!(a.evaluations_at.last(), Some(&a.evaluations));
        for p in &points {
            assert!(a.path.contains(p));
        }
        // The record is the mission's plan for that algorithm and seed.
        let alg = Algorithm::from_name(a.algorithm).expect("an algorithm");
        let mut sc = planner.scenario().clone();
        sc.planner.iterations = alg.iterations_for_budget(
            &agripath::PlannerSpec {
                particles: 20,
                ..sc.planner
            }
            .optimizer_settings(),
            spec.budget,
        );
        // Built afresh: the shared-world copy the comparison uses plans exactly as this.
        let m = inspection::plan(
            Planner::new(sc).expect("valid").legs(),
            &agripath::Job::new(alg, a.seed),
            &mut (),
        );
        assert_eq!(
            (m.plan.measured.cost.total, m.plan.measured.feasible),
            (a.best_cost, a.feasible)
        );
    }
    assert!(one.algorithms["cgpso"].versus_baseline.is_some());
}

/// Forty points spread over the lowlands (drawn once at random, clear of every obstacle).
const FORTY: [[f64; 2]; 40] = [
    [2904.0, 10708.0],
    [3960.0, 11663.0],
    [6006.0, 3048.0],
    [1105.0, 15400.0],
    [3075.0, 5749.0],
    [8965.0, 9524.0],
    [7692.0, 9622.0],
    [6113.0, 4410.0],
    [6079.0, 15889.0],
    [5185.0, 13860.0],
    [6371.0, 3025.0],
    [7066.0, 11458.0],
    [3410.0, 2496.0],
    [7924.0, 9564.0],
    [6751.0, 16061.0],
    [6713.0, 16738.0],
    [4160.0, 14815.0],
    [4557.0, 16969.0],
    [8031.0, 3559.0],
    [2088.0, 5472.0],
    [8724.0, 8979.0],
    [6013.0, 6816.0],
    [5058.0, 8174.0],
    [3807.0, 11361.0],
    [5674.0, 16467.0],
    [6456.0, 16863.0],
    [7851.0, 17856.0],
    [6370.0, 4610.0],
    [7885.0, 17434.0],
    [8238.0, 11106.0],
    [6711.0, 5378.0],
    [7653.0, 11177.0],
    [3280.0, 3015.0],
    [7832.0, 17837.0],
    [1708.0, 14810.0],
    [4284.0, 4412.0],
    [3351.0, 14301.0],
    [7982.0, 2707.0],
    [5916.0, 2719.0],
    [6748.0, 7295.0],
];

#[test]
fn a_long_tour_is_split_into_no_more_flights_than_its_length_needs() {
    let mut sc = scenario();
    sc.inspection_points = FORTY
        .iter()
        .enumerate()
        .map(|(i, p)| agripath::scenario::InspectionPoint {
            payload_kg: 0.0,
            spray_kg_per_km: 0.0,
            name: Some(format!("p{i}")),
            position: p.to_vec(),
            agl_m: Some(30.0),
            loiter_s: 0.0,
            order: None,
        })
        .collect();
    sc.planner.particles = 20;
    sc.planner.iterations = 20;
    let planner = Planner::new(sc).expect("valid");
    let m = inspection::plan(
        planner.legs(),
        &agripath::Job::new(Algorithm::Cgpso, 1),
        &mut (),
    );
    assert_eq!(
        m.mission.ordering,
        agripath::report::mission::Ordering::Heuristic
    );
    let r = &m.mission;
    assert!(r.split && r.problem.is_none());
    let used: f64 = r.flights.iter().map(|f| f.range_used_m).sum();
    assert!(r.flights.iter().all(|f| f.within_range), "{:?}", r.flights);
    assert!(m.plan.measured.feasible, "{:?}", m.plan.measured.violations);
    // As few flights as the range the whole tour uses allows.
    assert_eq!(
        r.flights.len(),
        (used / r.range_m).ceil() as usize,
        "{:?}",
        r.flights
    );
    let mut visited: Vec<usize> = r.flights.iter().flat_map(|f| f.points.clone()).collect();
    visited.sort_unstable();
    assert_eq!(visited, (0..40).collect::<Vec<_>>());
}

/// The spraying mission of docs/missions.md (energy model, wind, doses and spraying).
fn spraying() -> agripath::Loaded {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/spraying.toml");
    agripath_scenario::load(std::path::Path::new(path)).expect("scenarios/spraying.toml")
}

#[test]
fn spraying_changes_the_order_and_every_flight_keeps_battery_and_tank() {
    let planner = quick(spraying());
    let m = inspection::plan(
        planner.legs(),
        &agripath::Job::new(Algorithm::Cgpso, 2),
        &mut (),
    );
    let r = &m.mission;
    assert_eq!(r.ordered_by, "energy");
    let e = r.energy.as_ref().expect("energy report");
    // Heavy doses early lighten every later leg: the energy-best order is not the shortest.
    assert_ne!(r.order, e.shortest_order);
    assert!(e.estimated_tour_wh < e.shortest_order_wh, "{e:?}");
    assert!(m.plan.measured.feasible, "{:?}", m.plan.measured.violations);
    let sc = planner.scenario();
    let spec = sc.uav.energy.expect("energy");
    let mut total = 0.0;
    for f in &r.flights {
        let fe = f.energy.as_ref().expect("flight energy");
        assert!(fe.within_battery && fe.within_tank, "{fe:?}");
        assert!(fe.landing_battery_pct >= 100.0 * spec.reserve_fraction);
        assert!(fe.payload_used_kg <= sc.uav.cargo_kg + 1e-9);
        // The flight's energy is the sum of its legs' flying and hovering.
        let legs: f64 = f
            .legs
            .iter()
            .map(|&l| m.legs[l].energy.map_or(0.0, |e| e.energy_wh + e.hover_wh))
            .sum();
        assert!((legs - fe.energy_wh).abs() < 1e-9 * fe.energy_wh);
        // Mass falls along the flight by exactly what was sprayed and dropped.
        assert!((fe.mass_kg[0] - fe.mass_kg[1] - fe.payload_used_kg).abs() < 1e-9);
        total += fe.energy_wh;
    }
    assert!((total - e.energy_wh).abs() < 1e-9 * total);
    // Each flight after the first resumes at its first point.
    for f in r.flights.iter().skip(1) {
        let first = &m.legs[f.legs[0]].to;
        assert_eq!(f.resumes_at.as_ref(), Some(first));
    }
}

#[test]
fn a_calm_wind_gives_the_still_air_mission_to_the_bit() {
    let mut still = spraying();
    still.wind = None;
    let mut calm = spraying();
    if let Some(w) = calm.wind.as_mut() {
        w.speed_mps = 0.0;
        w.layers.clear();
    }
    let job = agripath::Job::new(Algorithm::Pso, 1);
    let a = inspection::plan(quick(still).legs(), &job, &mut ());
    let b = inspection::plan(quick(calm).legs(), &job, &mut ());
    let (ea, eb) = (
        a.mission.energy.expect("energy"),
        b.mission.energy.expect("energy"),
    );
    assert_eq!(ea.energy_wh.to_bits(), eb.energy_wh.to_bits());
    assert_eq!(a.mission.order, b.mission.order);
    // And the wind of the scenario costs energy over the same order.
    let windy = inspection::plan(quick(spraying()).legs(), &job, &mut ());
    let ew = windy.mission.energy.expect("energy");
    assert!(
        ew.estimated_tour_wh > ea.estimated_tour_wh,
        "{ew:?} vs {ea:?}"
    );
}

#[test]
fn a_small_battery_splits_by_energy_and_an_impossible_point_is_named() {
    let mut s = spraying();
    let spec = s.uav.energy.as_mut().expect("energy");
    spec.battery_wh = 700.0;
    let planner = quick(s.clone());
    let m = inspection::plan(
        planner.legs(),
        &agripath::Job::new(Algorithm::Pso, 1),
        &mut (),
    );
    // 700 Wh x 0.9 usable x 0.8 above the reserve = 504 Wh a flight.
    let budget = 700.0 * 0.9 * 0.8;
    if m.plan.measured.feasible {
        for f in &m.mission.flights {
            assert!(f.energy.as_ref().expect("energy").energy_wh <= budget + 1e-9);
        }
    } else {
        let why = m.mission.problem.as_deref().expect("a reason");
        assert!(why.contains("Wh"), "{why}");
        assert!(m
            .plan
            .measured
            .violations
            .iter()
            .any(|v| v.kind == ViolationKind::Energy));
    }
    assert!(
        m.mission.flights.len() >= 3,
        "{:?}",
        m.mission.flights.len()
    );
    // A battery too small for any point alone: infeasible, with the point named.
    s.uav.energy.as_mut().expect("energy").battery_wh = 100.0;
    let m = inspection::plan(
        quick(s).legs(),
        &agripath::Job::new(Algorithm::Pso, 1),
        &mut (),
    );
    assert!(!m.plan.measured.feasible);
    let why = m.mission.problem.as_deref().expect("a reason");
    assert!(why.contains("alone needs") && why.contains("Wh"), "{why}");
}

#[test]
fn a_wind_stronger_than_the_uav_can_fly_against_is_refused() {
    let mut s = spraying();
    // 8 m/s ground speed into a 6 m/s wind needs 14 m/s of airspeed.
    s.uav.energy.as_mut().expect("energy").max_airspeed_mps = 12.0;
    let m = inspection::plan(
        quick(s).legs(),
        &agripath::Job::new(Algorithm::Pso, 1),
        &mut (),
    );
    assert!(!m.plan.measured.feasible);
    let why = m.mission.problem.as_deref().expect("a reason");
    assert!(
        why.contains("airspeed") && why.contains("12.0 m/s"),
        "{why}"
    );
    assert!(m
        .plan
        .measured
        .violations
        .iter()
        .any(|v| v.kind == ViolationKind::Energy && v.unit == "m/s"));
}

#[test]
fn a_point_just_within_reach_is_flown_within_the_range() {
    // One point beyond the ridge of the inspection world: the legs the cost balances best
    // (length against height) come to 45,885 m there and back, over the 45,644 m range;
    // planned again with their path limits cut to the range, they fit. No other split
    // exists (one point), so the flight must be held to the range by its legs.
    let mut s = scenario();
    let mut p = s.inspection_points[0].clone();
    p.name = Some("far east".into());
    p.position = vec![19078.1, 10401.4];
    p.agl_m = Some(120.0);
    p.loiter_s = 0.0;
    s.inspection_points = vec![p];
    s.planner.algorithm = Algorithm::Auto;
    let planner = Planner::new(s).expect("valid");
    let m = inspection::plan(
        planner.legs(),
        &agripath::Job::new(Algorithm::Auto, 1),
        &mut (),
    );
    let range = m.mission.range_m;
    assert_eq!(m.mission.flights.len(), 1);
    let f = &m.mission.flights[0];
    assert!(f.within_range, "{} m of {range} m", f.range_used_m);
    assert!(f.range_used_m <= range);
    assert!(m.mission.problem.is_none(), "{:?}", m.mission.problem);
    assert!(m.plan.measured.feasible, "{:?}", m.plan.measured.violations);
}

#[test]
fn no_flight_ends_over_its_range_where_another_split_exists() {
    // Random points over the whole inspection world (its terrain, cylinder and scan), as
    // bench/missions.sh places them: uniform at least 500 m inside the space, 120 m above
    // the ground, 200 m clear of the cylinder's edge, 150 m below the ceiling. Every
    // flight is within its range, or is a single point (no other split exists) that the
    // mission names.
    use rand::{Rng as _, SeedableRng};
    // Seed 6 holds a point behind the ridge that no split brings within range.
    for seed in [1u64, 6] {
        let mut s = scenario();
        let probe = Planner::new(s.clone()).expect("valid");
        let terrain = &probe.problem().expect("flight model").cost.world.terrain;
        let mut rng = agripath::optim::Rng::seed_from_u64(seed);
        let template = s.inspection_points[0].clone();
        let mut points = Vec::new();
        while points.len() < 24 {
            let (x, y) = (rng.gen_range(500.0..19500.0), rng.gen_range(500.0..19500.0));
            let near_cylinder = s.threats.cylinders.iter().any(|c| {
                ((x - c.center[0]).powi(2) + (y - c.center[1]).powi(2)).sqrt() < c.radius_m + 200.0
            });
            if near_cylinder || terrain.height(x, y) + 120.0 > s.uav.max_alt_m - 150.0 {
                continue;
            }
            let mut p = template.clone();
            p.name = Some(format!("p{}", points.len()));
            p.position = vec![x, y];
            p.agl_m = Some(120.0);
            p.loiter_s = 0.0;
            p.order = None;
            points.push(p);
        }
        s.inspection_points = points;
        s.planner.algorithm = Algorithm::Auto;
        let planner = Planner::new(s).expect("valid");
        let m = inspection::plan(
            planner.legs(),
            &agripath::Job::new(Algorithm::Auto, seed),
            &mut (),
        );
        for (i, f) in m.mission.flights.iter().enumerate() {
            if f.within_range {
                continue;
            }
            assert_eq!(
                f.points.len(),
                1,
                "seed {seed}: flight {} over its range",
                i + 1
            );
            // A flight's points are indices of the scenario's points, named p0, p1, ...
            let name = format!("p{}", f.points[0]);
            let problem = m.mission.problem.as_deref().unwrap_or("");
            assert!(
                problem.contains(&format!("{name} alone")),
                "seed {seed}: {problem}"
            );
        }
    }
}
