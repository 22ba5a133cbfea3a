//! Human-readable reports.

use std::fmt::Write as _;

mod coverage;

use agripath::compare::Comparison;
use agripath::optim::stats::Summary;
use agripath::optim::Objective;
use agripath::{Plan, Planner, Scenario};

/// The plan report: breakdown, path figures, convergence, violations.
pub fn plan(p: &Plan, scenario: &Scenario) -> String {
    let mut s = String::new();
    let u = &scenario.uav;
    let _ = writeln!(
        s,
        "agripath plan: scenario {}, algorithm {}, seed {}",
        p.scenario, p.algorithm, p.seed
    );
    let _ = writeln!(
        s,
        "feasible: {}",
        if p.measured.feasible { "yes" } else { "NO" }
    );
    if p.run.termination == agripath::optim::Termination::TimeLimit {
        let _ = writeln!(
            s,
            "stopped at the time limit after {} of {} iterations: the best plan found so far",
            p.run.iterations, scenario.planner.iterations
        );
    }
    let _ = writeln!(s);
    let _ = writeln!(s, "cost term     weighted   unweighted  meaning");
    let t = &p.measured.cost_terms;
    let spso = scenario.cost.model == agripath::CostKind::Spso2021;
    let meanings = if spso {
        [
            "5 J1 (unweighted: J1 / straight line)",
            "(not a term of spso2021)",
            "J2, threat proximity",
            "10 J3, distance from mid-band",
            "J4, sharp turns and climbs",
        ]
    } else {
        [
            "path length / straight line",
            "terrain + cylinder penetration",
            "radar exposure",
            "height above min clearance",
            "constraint violations",
        ]
    };
    let rows = [
        (
            "length",
            p.measured.cost.length,
            t.length_ratio,
            meanings[0],
        ),
        (
            "collision",
            p.measured.cost.collision,
            t.collision,
            meanings[1],
        ),
        ("threat", p.measured.cost.threat, t.threat, meanings[2]),
        (
            "elevation",
            p.measured.cost.elevation,
            t.elevation,
            meanings[3],
        ),
        ("penalty", p.measured.cost.penalty, t.violation, meanings[4]),
    ];
    for (name, w, raw, meaning) in rows {
        let _ = writeln!(s, "  {name:<11} {w:>9.4}   {raw:>9.4}   {meaning}");
    }
    let _ = writeln!(s, "  {:<11} {:>9.4}", "total", p.measured.cost.total);
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "length        {:.1} m (straight line {:.1} m, limit {:.0} m)",
        p.measured.length_m, p.measured.straight_line_m, u.max_path_m
    );
    let _ = writeln!(
        s,
        "clearance     min {:.1} m at the samples, at least {:.1} m along every segment (limit {:.0} m)",
        p.measured.min_clearance_m, p.measured.min_clearance_bound_m, u.min_agl_m
    );
    let agl_limit = u
        .max_agl_m
        .map_or("no limit".to_string(), |m| format!("limit {m:.0} m"));
    let _ = writeln!(
        s,
        "height AGL    max {:.1} m ({agl_limit})",
        p.measured.max_agl_m
    );
    let _ = writeln!(
        s,
        "altitude      max {:.1} m (ceiling {:.0} m)",
        p.measured.max_altitude_m, u.max_alt_m
    );
    let _ = writeln!(
        s,
        "pitch         max {:.2} deg (limit {:.1} deg)",
        p.measured.max_pitch_deg, u.max_pitch_deg
    );
    if let Some(e) = &p.energy {
        let _ = writeln!(
            s,
            "energy        {:.0} Wh over {:.1} min, lands with {:.1} % of the battery (reserve {:.0} %){}; airspeed up to {:.1} m/s",
            e.energy_wh,
            e.time_s / 60.0,
            e.landing_battery_pct,
            e.reserve_pct,
            if e.within_battery { "" } else { "  BELOW THE RESERVE" },
            e.max_airspeed_mps
        );
    }
    if spso {
        let _ = writeln!(
            s,
            "nodes         {} (straight segments; spso2021 units: columns, rows, metres; terrain checked at nodes only)",
            p.measured.path.len()
        );
    } else {
        let _ = writeln!(
            s,
            "samples       {} (spacing at most {:.0} m; terrain grid error at most {:.2} m)",
            p.measured.path.len(),
            p.measured.sample_spacing_m,
            p.measured.terrain_error_bound_m
        );
    }
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "convergence   iteration {} of {} ({} evaluations, {:.3} s); total {} evaluations, {:.3} s",
        p.run.converged_iteration,
        p.run.iterations,
        p.run.converge_evaluations,
        p.run.converge_time_s,
        p.run.evaluations,
        p.run.time_s
    );
    if let Some(a) = &p.auto {
        auto_stages(&mut s, a);
    }
    let _ = writeln!(s);
    violations(&mut s, &p.measured.violations);
    s
}

/// The stages of an `auto` plan, and why no feasible path was found when none was.
fn auto_stages(s: &mut String, a: &agripath::report::auto::AutoReport) {
    let name = |k: agripath::report::auto::StageKind| match k {
        agripath::report::auto::StageKind::Sample => "sample",
        agripath::report::auto::StageKind::Lattice => "lattice",
        agripath::report::auto::StageKind::Fit => "fit",
        agripath::report::auto::StageKind::Global => "global",
        agripath::report::auto::StageKind::Polish => "polish",
    };
    let _ = writeln!(
        s,
        "stages        plan from the {} stage, {} control points",
        name(a.produced_by),
        a.control_points
    );
    for st in &a.stages {
        let best = if st.best_cost.is_finite() {
            format!(
                "best {:.4}{}",
                st.best_cost,
                if st.feasible { "" } else { " (infeasible)" }
            )
        } else {
            "nothing yet".to_string()
        };
        let _ = writeln!(
            s,
            "  {:<8} {best}, {} evaluations, {:.3} s (ends at {:.3} s): {}",
            name(st.stage),
            st.evaluations,
            st.time_s,
            st.end_time_s,
            st.detail
        );
    }
    if let Some(why) = &a.no_feasible_path {
        let _ = writeln!(s, "no feasible path: {}", why.message);
    }
}

pub fn mission(m: &agripath::report::mission::MissionPlan, scenario: &Scenario) -> String {
    let mut s = String::new();
    let p = &m.plan;
    let r = &m.mission;
    let _ = writeln!(
        s,
        "agripath plan: mission {}, algorithm {}, seed {}",
        p.scenario, p.algorithm, p.seed
    );
    let _ = writeln!(
        s,
        "feasible: {}",
        if p.measured.feasible { "yes" } else { "NO" }
    );
    if let Some(why) = &r.problem {
        let _ = writeln!(s, "cannot be flown: {why}");
    }
    // The order is of fields on a coverage mission (one for each polygon of an outline
    // file, as the coverage report names them), of inspection points otherwise.
    let names: Vec<String> = match &m.coverage {
        Some(c) => c.fields.iter().map(|f| f.name.clone()).collect(),
        None => scenario
            .inspection_points
            .iter()
            .enumerate()
            .map(|(i, ip)| ip.name.clone().unwrap_or_else(|| format!("point {i}")))
            .collect(),
    };
    let names = |i: usize| names.get(i).map_or("?", String::as_str);
    let how = match r.ordering {
        agripath::report::mission::Ordering::Exact if m.coverage.is_some() => {
            "exact (every order and direction of the fields)"
        }
        agripath::report::mission::Ordering::Heuristic if m.coverage.is_some() => {
            "nearest field first"
        }
        agripath::report::mission::Ordering::Exact => "exact (Held-Karp over the leg estimates)",
        agripath::report::mission::Ordering::Heuristic => "nearest neighbour + 2-opt + Or-opt",
        agripath::report::mission::Ordering::Fixed => "fixed",
    };
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "order         {} ({how}; estimated tour {:.1} km)",
        r.order
            .iter()
            .map(|&i| names(i))
            .collect::<Vec<_>>()
            .join(" -> "),
        r.estimated_tour_m / 1000.0
    );
    let order_names = |o: &[usize]| o.iter().map(|&i| names(i)).collect::<Vec<_>>().join(" -> ");
    if let Some(e) = &r.energy {
        let _ = writeln!(
            s,
            "energy        ordered by energy: estimated {:.0} Wh as one flight{}",
            e.estimated_tour_wh,
            if e.shortest_order == r.order {
                " (the shortest order too)".to_string()
            } else {
                format!(
                    "; the shortest order {} would take {:.0} Wh",
                    order_names(&e.shortest_order),
                    e.shortest_order_wh
                )
            }
        );
        let _ = writeln!(
            s,
            "battery       {:.0} Wh usable, {:.0} Wh reserve at landing; the mission takes {:.0} Wh",
            e.usable_wh, e.reserve_wh, e.energy_wh
        );
    }
    let _ = writeln!(
        s,
        "range         {:.1} km for {} kg of cargo; {} flight{}",
        r.range_m / 1000.0,
        scenario.uav.cargo_kg,
        r.flights.len(),
        if r.split {
            format!(
                "s (split by {}; back to the start in between)",
                coverage::split_reason(m, scenario)
            )
        } else {
            String::new()
        }
    );
    for (i, f) in r.flights.iter().enumerate() {
        if m.coverage.is_some() {
            let stretches = f
                .legs
                .iter()
                .filter(|&&l| m.legs[l].field.is_some())
                .map(|&l| m.legs[l].spray_segments.len())
                .sum::<usize>();
            let _ = writeln!(
                s,
                "  flight {}: {} sprayed stretch{} over {} legs, {:.1} km flown{}",
                i + 1,
                stretches,
                if stretches == 1 { "" } else { "es" },
                f.legs.len(),
                f.length_m / 1000.0,
                if f.within_range {
                    ""
                } else {
                    "  OVER THE RANGE"
                }
            );
        } else if f.energy.is_some() {
            // With the energy model loiter costs energy, not range.
            let _ = writeln!(
                s,
                "  flight {}: {} point{}, {:.1} km flown{}, {:.0} s hovering",
                i + 1,
                f.points.len(),
                if f.points.len() == 1 { "" } else { "s" },
                f.length_m / 1000.0,
                if f.within_range {
                    ""
                } else {
                    "  OVER THE RANGE"
                },
                f.loiter_s
            );
        } else {
            let _ = writeln!(
                s,
                "  flight {}: {} point{}, {:.1} km flown + {:.0} s loiter = {:.1} km of range{}",
                i + 1,
                f.points.len(),
                if f.points.len() == 1 { "" } else { "s" },
                f.length_m / 1000.0,
                f.loiter_s,
                f.range_used_m / 1000.0,
                if f.within_range {
                    ""
                } else {
                    "  OVER THE RANGE"
                }
            );
        }
        if let Some(e) = &f.energy {
            let _ = writeln!(
                s,
                "            {:.0} Wh ({:.0} Wh hovering), lands with {:.1} % of the battery (reserve {:.0} %){}; {:.1} of {} kg of cargo used{}; {:.1} min, airspeed up to {:.1} m/s",
                e.energy_wh,
                e.hover_wh,
                e.landing_battery_pct,
                e.reserve_pct,
                if e.within_battery { "" } else { "  BELOW THE RESERVE" },
                e.payload_used_kg,
                e.payload_kg,
                if e.within_tank { "" } else { "  MORE THAN THE TANK" },
                e.time_s / 60.0,
                e.max_airspeed_mps
            );
            if !e.within_airspeed {
                let _ = writeln!(s, "            ABOVE THE UAV'S LARGEST AIRSPEED");
            }
        }
        if let Some(at) = &f.resumes_at {
            let _ = writeln!(s, "            resumes the mission at {at}");
        }
    }
    if let Some(c) = &m.coverage {
        coverage::fields(&mut s, c);
    }
    let _ = writeln!(s);
    if m.coverage.is_some() {
        coverage::legs(&mut s, m);
    } else {
        let _ = writeln!(
            s,
            "leg  flight  from -> to                               length   estimate (of)       cost  feasible  min clearance  swarm started{}",
            if r.energy.is_some() { "       energy  mass at start  battery after" } else { "" }
        );
        for (i, l) in m.legs.iter().enumerate() {
            use agripath::report::mission::EstimateKind;
            let kind = match l.estimate {
                EstimateKind::Zero => "same",
                EstimateKind::StraightLine => "line",
                EstimateKind::GridReference => "A*",
                EstimateKind::Unreachable => "none",
                EstimateKind::Distance => "distance",
            };
            let started = if l.warm_start {
                "with the estimate"
            } else {
                "at random"
            };
            let _ = writeln!(
                s,
                "{:>3}  {:>6}  {:<38} {:>6.2} km {:>7.2} km {:<6} {:>9.4}  {:<8}  {:>6.1} m       {started}",
                i + 1,
                l.flight + 1,
                format!("{} -> {}", l.from, l.to),
                l.plan.measured.length_m / 1000.0,
                l.estimate_m / 1000.0,
                format!("({kind})"),
                l.plan.measured.cost.total,
                if l.plan.measured.feasible { "yes" } else { "NO" },
                l.plan.measured.min_clearance_bound_m
            );
            if let Some(e) = &l.energy {
                s.pop();
                let _ = writeln!(
                    s,
                    "{:>13.0} Wh {:>11.1} kg {:>12.1} %",
                    e.energy_wh + e.hover_wh,
                    e.mass_kg,
                    e.battery_left_pct
                );
            }
        }
    }
    let _ = writeln!(s);
    if m.coverage.is_some() {
        let _ = writeln!(
            s,
            "total         {:.2} km over {} legs (the cost model's terms: --format json)",
            p.measured.length_m / 1000.0,
            m.legs.len()
        );
    } else {
        let _ = writeln!(
            s,
            "total         {:.2} km over {} legs, cost {:.4} (sum of the legs: length {:.4}, collision {:.4}, threat {:.4}, elevation {:.4}, penalty {:.4})",
            p.measured.length_m / 1000.0,
            m.legs.len(),
            p.measured.cost.total,
            p.measured.cost.length,
            p.measured.cost.collision,
            p.measured.cost.threat,
            p.measured.cost.elevation,
            p.measured.cost.penalty
        );
    }
    let _ = writeln!(
        s,
        "clearance     at least {:.1} m along every segment (limit {:.0} m); pitch max {:.2} deg",
        p.measured.min_clearance_bound_m, scenario.uav.min_agl_m, p.measured.max_pitch_deg
    );
    let _ = writeln!(
        s,
        "planning      {} evaluations, {:.3} s of optimisation",
        p.run.evaluations, p.run.time_s
    );
    let _ = writeln!(s);
    violations(&mut s, &p.measured.violations);
    s
}

/// The violations block of a plan report.
fn violations(s: &mut String, list: &[agripath::Violation]) {
    if list.is_empty() {
        let _ = writeln!(s, "violations    none");
    } else {
        let _ = writeln!(s, "violations    {}", list.len());
        for v in list {
            let _ = writeln!(s, "  - {}", v.message);
        }
    }
}

/// The `scenario check` summary.
pub fn check(planner: &Planner) -> String {
    let Some(pr) = planner.problem() else {
        return check_spso2021(planner);
    };
    let sc = planner.scenario();
    let world = &pr.cost.world;
    let mut s = String::new();
    let _ = writeln!(s, "scenario {}: valid", sc.name);
    if let Some(d) = &sc.description {
        let _ = writeln!(s, "  {d}");
    }
    let sp = &sc.space;
    let _ = writeln!(
        s,
        "space         x {:?} m, y {:?} m, z {:?} m",
        sp.x, sp.y, sp.z
    );
    for (name, p) in [("start", sc.start.position), ("goal", sc.goal.position)] {
        let ground = world.terrain.height(p[0], p[1]);
        let _ = writeln!(
            s,
            "{name:<13} ({:.0}, {:.0}, {:.0}), {:.1} m above the terrain",
            p[0],
            p[1],
            p[2],
            p[2] - ground
        );
    }
    let u = &sc.uav;
    let _ = writeln!(
        s,
        "uav           M = m + n = {} + {} = {} kg (cargo limit {} kg); path <= {} m; {} m AGL .. {} m altitude; pitch <= {} deg",
        u.mass_kg,
        u.cargo_kg,
        u.mass_kg + u.cargo_kg,
        u.max_cargo_kg,
        u.max_path_m,
        u.min_agl_m,
        u.max_alt_m,
        u.max_pitch_deg
    );
    let (nx, ny) = world.field.dims();
    let _ = writeln!(
        s,
        "terrain       {} mountains, base {} m; height field {nx} x {ny} nodes, error at most {:.3} m",
        sc.terrain.mountains.len(),
        sc.terrain.base_m,
        world.field.error_bound()
    );
    if let Some(d) = &sc.terrain.dem {
        if let Some(g) = &sc.data.dem {
            let (lo, hi) = g
                .heights
                .iter()
                .filter(|h| h.is_finite())
                .fold((f32::MAX, f32::MIN), |(a, b), &h| (a.min(h), b.max(h)));
            let _ = writeln!(
                s,
                "dem           {}: {} x {} nodes {:.1} m apart, heights {lo:.1} .. {hi:.1} m, datum {}{}",
                d.path,
                g.cols,
                g.rows,
                g.dx,
                d.vertical_datum.as_deref().unwrap_or("not stated"),
                if g.resample_error_m > 0.0 {
                    format!(", resampled (measured error {:.2} m)", g.resample_error_m)
                } else {
                    String::new()
                }
            );
        }
    }
    if let Some(geo) = &sc.geo {
        let _ = writeln!(
            s,
            "geo           home {:.8}, {:.8}, {:.1} m AMSL ({}); local z 0 is {} m AMSL (geo.datum_amsl_m)",
            geo.home[0],
            geo.home[1],
            geo.home[2],
            geo.vertical_datum,
            agripath::fmt::num(geo.datum_amsl_m)
        );
        if let Some(d) = agripath_export::datum(planner) {
            let _ = writeln!(
                s,
                "ground        {:.1} m AMSL {}, {:.1} m AMSL under the start: {}",
                d.ground_amsl_m,
                d.place(),
                d.start_ground_amsl_m,
                if d.agrees() {
                    format!(
                        "agrees with home's altitude ({:+.1} m, within {} m)",
                        0.0 - d.offset_m() + 0.0,
                        agripath_export::DATUM_TOLERANCE_M
                    )
                } else {
                    format!(
                        "WARNING: {:.1} m {} home's altitude, so exports are refused; {}",
                        d.offset_m().abs(),
                        if d.offset_m() > 0.0 { "below" } else { "above" },
                        d.remedy()
                    )
                }
            );
        }
    }
    for (i, o) in sc.data.field_outlines.iter().enumerate() {
        for note in o.iter().flat_map(|o| o.notes.iter()) {
            let _ = writeln!(s, "note          fields[{i}].file: {note}");
        }
    }
    for f in planner.field_outlines() {
        let (lo, hi) = agripath::plane::bounds(&f.outer);
        let area = agripath::plane::signed_area(&f.outer).abs()
            - f.holes
                .iter()
                .map(|h| agripath::plane::signed_area(h).abs())
                .sum::<f64>();
        let _ = writeln!(
            s,
            "field         {}: {:.2} ha, {} vertices, {} holes; local x {:.0} .. {:.0} m, y {:.0} .. {:.0} m ({:.0} x {:.0} m)",
            f.spec.name,
            area / 10_000.0,
            f.outer.len() + f.holes.iter().map(Vec::len).sum::<usize>(),
            f.holes.len(),
            lo[0],
            hi[0],
            lo[1],
            hi[1],
            hi[0] - lo[0],
            hi[1] - lo[1]
        );
    }
    let _ = writeln!(
        s,
        "threats       {} radars, {} keep-out cylinders",
        world.radars.len(),
        world.cylinders.len()
    );
    if let Some(o) = &sc.obstacles {
        if let Some(g) = &sc.data.obstacles {
            let r = g.report();
            let _ = writeln!(
                s,
                "obstacles     {} scan(s), {} detections: {} dropped as weak, {} as ground (less than {} m above the terrain), {} as noise (fewer than {} in a voxel), {} outside the space",
                o.scans.len(),
                r.detections,
                r.rejected_weak,
                r.rejected_ground,
                o.ground_filter_m,
                r.rejected_sparse,
                o.min_hits,
                r.rejected_outside
            );
            let _ = writeln!(
                s,
                "              {} voxels of {} m occupied, {} blocked with the {} m margin; {} clusters",
                r.occupied_voxels,
                o.voxel_m,
                r.blocked_voxels,
                o.inflate_m,
                r.clusters.len()
            );
            for (i, c) in r.clusters.iter().enumerate() {
                let _ = writeln!(
                    s,
                    "              cluster {i}: {} voxels, within a cylinder at ({:.0}, {:.0}) of radius {:.1} m up to {:.0} m",
                    c.voxels, c.center[0], c.center[1], c.radius_m, c.top_m
                );
            }
        }
    }
    if !sc.inspection_points.is_empty() {
        let terrain = &world.terrain;
        let _ = writeln!(
            s,
            "mission       {} inspection points, {}; range {:.0} m for {} kg of cargo{}",
            sc.inspection_points.len(),
            if sc.mission.return_to_start {
                "back to the start"
            } else {
                "then to the goal"
            },
            sc.flight_range_m(),
            sc.uav.cargo_kg,
            if sc.inspection_points.len() > sc.mission.exact_max {
                format!(
                    "; heuristic order (more than {} points)",
                    sc.mission.exact_max
                )
            } else {
                "; exact order".to_string()
            }
        );
        for (i, (ip, p)) in sc
            .inspection_points
            .iter()
            .zip(sc.inspection_positions())
            .enumerate()
        {
            let _ = writeln!(
                s,
                "              {i}: {} ({:.0}, {:.0}, {:.0}), {:.1} m above the terrain{}{}",
                ip.name.as_deref().unwrap_or("-"),
                p[0],
                p[1],
                p[2],
                p[2] - terrain.height(p[0], p[1]),
                if ip.loiter_s > 0.0 {
                    format!(", loiter {} s", ip.loiter_s)
                } else {
                    String::new()
                },
                ip.order
                    .map_or(String::new(), |o| format!(", fixed place {o}"))
            );
        }
    }
    let p = &sc.planner;
    let _ = writeln!(
        s,
        "planner       {} with {} particles x {} iterations, {} control points, seed {}",
        p.algorithm.name(),
        p.particles,
        p.iterations,
        p.control_points,
        p.seed
    );
    if !sc.inspection_points.is_empty() {
        // A mission has no single start-goal line: its legs are estimated when planned.
        return s;
    }
    let straight = pr.evaluate_full(&pr.straight_line());
    let _ = writeln!(
        s,
        "straight line {} (cost {:.3}, {} violations)",
        if straight.raw.infeasible {
            "infeasible"
        } else {
            "feasible"
        },
        pr.cost(&pr.straight_line()),
        straight.violations.len()
    );
    s
}

/// Costs at or above this are the spso2021 model's infinities (`spso2021::INFEASIBLE`).
const INFINITE: f64 = agripath::model::spso2021::INFEASIBLE / 10.0;

fn pm(s: &Summary, digits: usize) -> String {
    if s.worst >= INFINITE {
        return "inf (some runs infeasible)".to_string();
    }
    format!("{:.d$} ± {:.d$}", s.mean, s.std, d = digits)
}

fn num(v: f64) -> String {
    if v >= INFINITE {
        "inf".to_string()
    } else {
        format!("{v:.4}")
    }
}

/// The `compare` report: the paper's Table 2 columns as mean ± std over the runs, then the
/// cost distribution, feasibility and the test against the baseline.
pub fn comparison(c: &Comparison) -> String {
    let mut s = String::new();
    let last_seed = c.base_seed + c.runs as u64 - 1;
    let _ = writeln!(
        s,
        "agripath compare: {} {}, {} runs per algorithm (seeds {}..={last_seed}), budget {} evaluations per {}, baseline {}",
        if c.mission { "mission" } else { "scenario" },
        c.scenario,
        c.runs,
        c.base_seed,
        c.budget,
        if c.mission { "leg" } else { "run" },
        c.baseline
    );
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "{:<8} {:>22} {:>18} {:>22} {:>14} {:>16}",
        "",
        "convergence time (s)",
        "path length (km)",
        "fitness (best cost)",
        "converged it.",
        "time per run (s)"
    );
    for name in &c.order {
        let Some(a) = c.algorithms.get(name) else {
            continue;
        };
        let km = Summary {
            mean: a.length_m.mean / 1000.0,
            std: a.length_m.std / 1000.0,
            ..a.length_m
        };
        let _ = writeln!(
            s,
            "{name:<8} {:>22} {:>18} {:>26} {:>14} {:>16}",
            pm(&a.converge_time_s, 3),
            pm(&km, 2),
            pm(&a.cost, 4),
            pm(&a.converged_iteration, 1),
            pm(&a.time_s, 3)
        );
    }
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "{:<8} {:>10} {:>10} {:>10} {:>9} {:>12} {:>11}  vs {}",
        "", "best", "median", "worst", "feasible", "evaluations", "iterations", c.baseline
    );
    for name in &c.order {
        let Some(a) = c.algorithms.get(name) else {
            continue;
        };
        let versus = a.versus_baseline.map_or("baseline".to_string(), |v| {
            format!("{} (p = {:.3})", v.verdict, v.p)
        });
        let _ = writeln!(
            s,
            "{name:<8} {:>10} {:>10} {:>10} {:>8.0}% {:>12.0} {:>11}  {versus}",
            num(a.cost.best),
            num(a.cost.median),
            num(a.cost.worst),
            a.feasible_rate * 100.0,
            a.evaluations.mean,
            a.iterations
        );
    }
    let _ = writeln!(s);
    if let Some(r) = &c.reference {
        {
            let _ = writeln!(
                s,
                "grid reference (A* on a {:.0} m x {:.0} m lattice, shortcut): cost {:.4}, length {:.2} km, {:.2} s",
                r.grid.cell_m,
                r.grid.level_m,
                r.cost.total,
                r.length_m / 1000.0,
                r.time_s
            );
            for name in &c.order {
                if let Some(gap) = c.algorithms.get(name).and_then(|a| a.gap_to_reference) {
                    let _ = writeln!(
                        s,
                        "  {name:<8} mean cost {:+.1}% from the grid reference",
                        gap * 100.0
                    );
                }
            }
            let _ = writeln!(s);
        }
    }
    let _ = writeln!(
        s,
        "vs {}: two-sided Wilcoxon rank-sum test of best costs; + lower, - higher, = no significant difference at 0.05.",
        c.baseline
    );
    let _ = writeln!(
        s,
        "Times are wall-clock with runs in parallel on the worker threads; use --threads 1 for unshared timings."
    );
    if c.mission {
        let _ = writeln!(
            s,
            "Mission: each run plans every leg; cost = the sum of the legs' costs, length = the whole flight, feasible = every leg and flight; convergence and times summed over the legs."
        );
    }
    s
}

/// The `scenario check` summary of a `spso2021` scenario.
fn check_spso2021(planner: &Planner) -> String {
    let sc = planner.scenario();
    let mut s = String::new();
    let _ = writeln!(
        s,
        "scenario {}: valid (cost model spso2021, pixel units)",
        sc.name
    );
    if let Some(d) = &sc.description {
        let _ = writeln!(s, "  {d}");
    }
    if let Some(p) = planner.spso2021() {
        for (name, q) in [("start", sc.start.position), ("goal", sc.goal.position)] {
            let _ = writeln!(
                s,
                "{name:<13} column {}, row {}, {} m above the ground ({:.1} m there)",
                q[0],
                q[1],
                q[2],
                p.ground(q[0], q[1])
            );
        }
    }
    let _ = writeln!(
        s,
        "threats       {} cylinders; height band {} .. {} m above ground",
        sc.threats.cylinders.len(),
        sc.uav.min_agl_m,
        sc.uav.max_agl_m.unwrap_or(sc.uav.min_agl_m)
    );
    let pl = &sc.planner;
    let _ = writeln!(
        s,
        "planner       {} with {} particles x {} iterations ({} evaluations), {} free nodes, seed {}",
        pl.algorithm.name(),
        pl.particles,
        pl.iterations,
        pl.particles * (pl.iterations + 1),
        pl.control_points,
        pl.seed
    );
    s
}

/// The widest a name column of a table grows, characters.
const NAME_COLUMN: usize = 48;

/// `name` cut to `most` characters, the last an ellipsis where it was longer.
fn cut(name: &str, most: usize) -> String {
    if name.chars().count() <= most {
        return name.to_string();
    }
    let mut s: String = name.chars().take(most.saturating_sub(1)).collect();
    s.push('…');
    s
}
