//! The lattice stage of `auto`: lattices coarse to fine, each with a vertical safety margin
//! and without, and when the finest holds no feasible route, searches with one rule group
//! waived at a time that say which rules block every route and where.

use std::time::Instant;

use super::{
    Subject, COARSE_TO_FINE_NODES, CORRIDOR_CELLS, FINE_CELLS, FINE_LEVELS, MAX_LATTICE_NODES,
};
use crate::leg::lattice;
use crate::model::problem::Problem;
use crate::model::segments::{FlightSegments, Waived};
use crate::path::Point;
use crate::report::auto::{GridSpec, LatticeTry, NoFeasiblePath};
use crate::report::{Measured, ViolationKind};

/// The two searches of one lattice: the flight model with a vertical safety margin of half
/// a level (the minimum clearance raised and the ceiling lowered by it, away from the
/// endpoints), whose path leaves a fitted spline room, and without it; side by side, each
/// confined to its own corridor when one is given. The `spso2021` model has no margined
/// search.
fn search_pair(
    base: &Subject<'_>,
    start: Point,
    goal: Point,
    spec: GridSpec,
    corridors: [Option<&lattice::Corridor>; 2],
    deadline: Instant,
) -> (Option<lattice::Searched>, lattice::Searched) {
    let with_margin = || {
        let Subject::Flight(p) = base else {
            return None;
        };
        let margin = 0.5 * spec.level_m;
        let c = &p.cost;
        let mut uav = c.uav;
        match &mut uav.transit {
            // A transit's floor takes the margin where it keeps its own height; its ramps
            // keep their slope from the ends' floor, or a node near a swath end would need
            // a height between the raised ramp and the steepest way down (a few metres).
            Some(t) => t.top_agl_m += margin,
            None => uav.min_agl_m += margin,
        }
        uav.max_alt_m -= margin;
        let strict = crate::model::cost::CostModel::new(
            c.world.clone(),
            uav,
            c.weights,
            c.space,
            start,
            goal,
        );
        let mut seg = FlightSegments::new(&strict, p.sample_spacing(), Waived::NONE)
            .relaxed_at(c, start, goal);
        Some(lattice::search_within(
            &mut seg,
            start,
            goal,
            spec,
            corridors[0],
            Some(deadline),
        ))
    };
    let without = || {
        let mut seg = base.segments(Waived::NONE);
        lattice::search_within(
            seg.as_mut(),
            start,
            goal,
            spec,
            corridors[1],
            Some(deadline),
        )
    };
    rayon::join(with_margin, without)
}

/// One lattice's pair of searches as the report's [`LatticeTry`], and its paths (the
/// margin's, then the plain one; a plain path is dropped when the margined search ran out
/// of time, so that the outcome does not depend on which finished first).
fn tried(
    spec: GridSpec,
    nodes: usize,
    columns: Option<usize>,
    pair: (Option<lattice::Searched>, lattice::Searched),
    t: Instant,
) -> (LatticeTry, Option<lattice::Found>, Option<lattice::Found>) {
    let (m, s) = pair;
    let mut expanded = s.expanded;
    let mut edges = s.edges;
    let mut timed_out = s.timed_out;
    let mut margined = None;
    if let Some(m) = m {
        expanded += m.expanded;
        edges += m.edges;
        timed_out |= m.timed_out;
        margined = m.found;
    }
    let plain = if timed_out { None } else { s.found };
    let report = LatticeTry {
        grid: spec,
        nodes,
        corridor_columns: columns,
        expanded,
        edges,
        found: margined.is_some() || plain.is_some(),
        timed_out,
        time_s: t.elapsed().as_secs_f64(),
    };
    (report, margined, plain)
}

/// Searches the coarse lattice, then finer ones while none holds a feasible path, the
/// nodes stay within [`MAX_LATTICE_NODES`] and the deadline has not passed; each lattice
/// with the safety margin and without ([`search_pair`]). A lattice of more than
/// [`COARSE_TO_FINE_NODES`] nodes is first searched at twice its spacings; when that one
/// holds a path, the lattice itself is searched only within [`CORRIDOR_CELLS`] coarse
/// cells around each coarse path (where the corridor holds no path, the coarse one stays).
/// Returns both paths (the margin's first).
pub(super) fn refine(
    base: &Subject<'_>,
    start: Point,
    goal: Point,
    deadline: Instant,
) -> (
    Vec<LatticeTry>,
    Option<lattice::Found>,
    Option<lattice::Found>,
) {
    let frame = base.segments(Waived::NONE).frame();
    let (lo, hi) = frame;
    let extent = (hi[0] - lo[0]).max(hi[1] - lo[1]).max(1e-6);
    let height = hi[2] - lo[2];
    let fine = GridSpec {
        cell_m: extent / FINE_CELLS,
        level_m: if height > 0.0 {
            height / FINE_LEVELS
        } else {
            1.0
        },
    };
    let finer = |g: GridSpec| GridSpec {
        cell_m: 0.5 * g.cell_m,
        level_m: if height > 0.0 {
            0.5 * g.level_m
        } else {
            g.level_m
        },
    };
    let mut spec = if lattice::lattice_nodes(frame, fine) > COARSE_TO_FINE_NODES {
        GridSpec {
            cell_m: 2.0 * fine.cell_m,
            level_m: if height > 0.0 {
                2.0 * fine.level_m
            } else {
                fine.level_m
            },
        }
    } else {
        fine
    };
    let mut tries: Vec<LatticeTry> = Vec::new();
    loop {
        let nodes = lattice::lattice_nodes(frame, spec);
        if nodes > MAX_LATTICE_NODES && !tries.is_empty() {
            return (tries, None, None);
        }
        let t = Instant::now();
        let pair = search_pair(base, start, goal, spec, [None, None], deadline);
        let (report, margined, plain) = tried(spec, nodes, None, pair, t);
        let (found, timed_out) = (report.found, report.timed_out);
        tries.push(report);
        if timed_out {
            return (tries, margined, plain);
        }
        if found && spec.cell_m > fine.cell_m * (1.0 + 1e-9) {
            // Coarse to fine: a corridor around each path on the lattice that serves it
            // (half this one's spacings), where the corridor holds one.
            if Instant::now() >= deadline {
                return (tries, margined, plain);
            }
            let radius = CORRIDOR_CELLS * spec.cell_m;
            let corridor = |f: &Option<lattice::Found>| {
                f.as_ref()
                    .map(|f| lattice::Corridor::around(frame, fine, &f.waypoints, radius))
            };
            let (cm, cp) = (corridor(&margined), corridor(&plain));
            let columns = cm.iter().chain(cp.iter()).map(|c| c.columns()).max();
            let t = Instant::now();
            let pair = search_pair(
                base,
                start,
                goal,
                fine,
                [cm.as_ref(), cp.as_ref()],
                deadline,
            );
            let fine_nodes = lattice::lattice_nodes(frame, fine);
            let (report, m, p) = tried(fine, fine_nodes, columns, pair, t);
            let timed_out = report.timed_out;
            tries.push(report);
            if timed_out {
                return (tries, margined, plain);
            }
            return (tries, m.or(margined), p.or(plain));
        }
        if found {
            return (tries, margined, plain);
        }
        spec = finer(spec);
    }
}

/// The rules a flight's lattice route can break, grouped as a person names them.
pub(super) fn rule_groups(p: &Problem) -> Vec<(&'static str, Vec<ViolationKind>)> {
    let c = &p.cost;
    let mut g = vec![
        ("the ceiling (uav.max_alt_m)", vec![ViolationKind::Ceiling]),
        (
            "the minimum clearance above the terrain (uav.min_agl_m)",
            vec![ViolationKind::Clearance, ViolationKind::TerrainCollision],
        ),
    ];
    if !c.world.cylinders.is_empty() {
        g.push((
            "the keep-out cylinders (threats.cylinders)",
            vec![ViolationKind::CylinderCollision],
        ));
    }
    if c.world.obstacles.is_some() {
        g.push((
            "the scanned obstacles (obstacles)",
            vec![ViolationKind::ObstacleCollision],
        ));
    }
    if c.uav.max_agl_m.is_some() {
        g.push((
            "the maximum height above ground (uav.max_agl_m)",
            vec![ViolationKind::MaxAgl],
        ));
    }
    g.push((
        "the pitch limit (uav.max_pitch_deg)",
        vec![ViolationKind::Pitch],
    ));
    g
}

/// Why the lattice at `spec` holds no feasible route, found by searching it again with one
/// rule group waived at a time (then all at once); and the cheapest route found that way,
/// to seed the later stages.
pub(super) fn explain(
    base: &Subject<'_>,
    start: Point,
    goal: Point,
    spec: GridSpec,
    deadline: Instant,
) -> (NoFeasiblePath, Option<Vec<Point>>) {
    let lattice = format!("{} lattice", spacing(spec));
    let p = match base {
        Subject::Spso(_) => {
            return (
                NoFeasiblePath {
                    blocking: vec![ViolationKind::CylinderCollision],
                    at: None,
                    message: format!(
                        "no route of the {lattice} keeps R + 1 pixels from every threat's axis"
                    ),
                },
                None,
            )
        }
        Subject::Model(_) => {
            return (
                NoFeasiblePath {
                    blocking: Vec::new(),
                    at: None,
                    message: format!("no route of the {lattice} keeps the model's rules"),
                },
                None,
            )
        }
        Subject::Flight(p) => p,
    };
    let groups = rule_groups(p);
    let mut opened: Vec<(usize, Measured, Vec<Point>)> = Vec::new();
    let mut timed_out = false;
    let route_of = |kinds: &[ViolationKind]| {
        let mut seg = FlightSegments::new(&p.cost, p.sample_spacing(), Waived::of(kinds));
        let s = lattice::search(&mut seg, start, goal, spec, Some(deadline));
        let measured = s.found.as_ref().map(|f| {
            let path = crate::path::sample_polyline(&f.waypoints, p.sample_spacing());
            p.measure_path(path, f.waypoints[1..f.waypoints.len() - 1].to_vec())
        });
        (s, measured)
    };
    for (i, (_, kinds)) in groups.iter().enumerate() {
        let (s, measured) = route_of(kinds);
        timed_out |= s.timed_out;
        if let (Some(f), Some(m)) = (s.found, measured) {
            opened.push((i, m, f.waypoints));
        }
    }
    if let Some(k) =
        (0..opened.len()).min_by(|&a, &b| opened[a].1.cost.total.total_cmp(&opened[b].1.cost.total))
    {
        let blocking: Vec<ViolationKind> = opened
            .iter()
            .flat_map(|(i, _, _)| groups[*i].1.iter().copied())
            .collect();
        let names: Vec<&str> = opened.iter().map(|(i, _, _)| groups[*i].0).collect();
        let (i, m, w) = opened.swap_remove(k);
        let worst = m
            .violations
            .iter()
            .filter(|v| groups[i].1.contains(&v.kind))
            .max_by(|a, b| a.amount.total_cmp(&b.amount));
        let message = format!(
            "no route of the {lattice} keeps every rule: every route breaks {}; the route that breaks {} least is {}",
            names.join(" or "),
            groups[i].0,
            worst.map_or("not far off".to_string(), |v| v.message.clone())
        );
        return (
            NoFeasiblePath {
                blocking,
                at: worst.map(|v| v.at),
                message,
            },
            Some(w),
        );
    }
    let all: Vec<ViolationKind> = groups.iter().flat_map(|g| g.1.iter().copied()).collect();
    let (s, measured) = route_of(&all);
    if let (Some(f), Some(m)) = (s.found, measured) {
        let broken: Vec<&str> = m.violations.iter().map(|v| v.message.as_str()).collect();
        return (
            NoFeasiblePath {
                blocking: Vec::new(),
                at: m.violations.first().map(|v| v.at),
                message: format!(
                    "no route of the {lattice} keeps every rule, and waiving any one rule is not enough; the cheapest route that may break them all: {}",
                    broken.join("; ")
                ),
            },
            Some(f.waypoints),
        );
    }
    (
        NoFeasiblePath {
            blocking: Vec::new(),
            at: None,
            message: if timed_out || s.timed_out {
                format!("no route of the {lattice} keeps every rule; the search for the rule that blocks them ran out of time")
            } else {
                format!(
                    "no route of the {lattice} joins start and goal even with every rule waived"
                )
            },
        },
        None,
    )
}

/// A lattice's spacing for a person: `125 m x 6.25 m`.
pub(super) fn spacing(g: GridSpec) -> String {
    let num = |v: f64| {
        let t = format!("{v:.2}");
        t.trim_end_matches('0').trim_end_matches('.').to_string()
    };
    format!("{} m x {} m", num(g.cell_m), num(g.level_m))
}
