//! A deterministic lattice planner: A* on a 3D lattice of the world, scored by the same
//! cost model as the optimizers, then shortcut where a straight segment is feasible and
//! cheaper. It is the grid reference of `compare` and the first stage of `--algo auto`
//! ([`crate::leg::auto`]).
//!
//! Every edge is a straight segment sampled like a flown path and scored with
//! [`CostModel::evaluate_in`]; an edge that breaks any rule is not in the graph. On feasible
//! segments every cost term is an integral along the path, so the cost of a lattice path is
//! exactly the sum of its edge costs and A* finds the cheapest path of the lattice. The
//! heuristic, `w_length x distance to goal / L0`, never overestimates, since every edge costs
//! at least its length term.
//!
//! The search itself (`search`) sees the world only through `Segments`: which lattice
//! nodes are clear and what a straight segment costs, if it is allowed. The flight model's
//! segments (`FlightSegments`) may waive some rules, which is how `auto` finds out which
//! rule blocks every route when none is feasible.

use std::cmp::Ordering;
use std::collections::BinaryHeap;
use std::time::Instant;

use serde::Serialize;

use crate::report::Breakdown;

use crate::model::cost::CostModel;
use crate::model::segments::{FlightSegments, Segments, Waived};
use crate::path::Point;
use crate::report::auto::GridSpec;

/// The reference plan.
#[derive(Debug, Clone, Serialize)]
pub struct GridPlan {
    /// Whether a feasible lattice path exists.
    pub found: bool,
    /// Cost of the shortcut path (the reference), by the cost model.
    pub cost: Breakdown,
    /// Cost of the lattice path before shortcutting.
    pub lattice_cost: f64,
    /// Flown length, metres.
    pub length_m: f64,
    /// Lattice nodes expanded by A*.
    pub expanded: usize,
    /// Seconds for search and shortcutting.
    pub time_s: f64,
    /// The lattice spacing.
    pub grid: GridSpec,
    /// The path's corner points, start first, goal last.
    pub waypoints: Vec<Point>,
    /// The path sampled at the scenario's spacing.
    #[serde(skip)]
    pub path: Vec<Point>,
}

#[derive(PartialEq)]
struct Open {
    f: f64,
    node: usize,
}

impl Eq for Open {}

impl Ord for Open {
    fn cmp(&self, other: &Self) -> Ordering {
        // Smallest f first; ties broken by node index for determinism.
        other
            .f
            .total_cmp(&self.f)
            .then_with(|| other.node.cmp(&self.node))
    }
}

impl PartialOrd for Open {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

struct Lattice {
    nx: usize,
    ny: usize,
    nz: usize,
    origin: Point,
    step: Point,
    start: Point,
    goal: Point,
}

impl Lattice {
    fn new(frame: (Point, Point), grid: GridSpec, start: Point, goal: Point) -> Self {
        let (lo, hi) = frame;
        let n_of = |lo: f64, hi: f64, s: f64| ((hi - lo) / s).floor().max(0.0) as usize + 1;
        Lattice {
            nx: n_of(lo[0], hi[0], grid.cell_m),
            ny: n_of(lo[1], hi[1], grid.cell_m),
            nz: n_of(lo[2], hi[2], grid.level_m),
            origin: lo,
            step: [grid.cell_m, grid.cell_m, grid.level_m],
            start,
            goal,
        }
    }
    fn count(&self) -> usize {
        self.nx * self.ny * self.nz
    }
    fn start_id(&self) -> usize {
        self.count()
    }
    fn goal_id(&self) -> usize {
        self.count() + 1
    }
    fn point(&self, id: usize) -> Point {
        if id == self.start_id() {
            return self.start;
        }
        if id == self.goal_id() {
            return self.goal;
        }
        let k = id / (self.nx * self.ny);
        let j = (id / self.nx) % self.ny;
        let i = id % self.nx;
        [
            self.origin[0] + i as f64 * self.step[0],
            self.origin[1] + j as f64 * self.step[1],
            self.origin[2] + k as f64 * self.step[2],
        ]
    }
    fn id(&self, i: usize, j: usize, k: usize) -> usize {
        (k * self.ny + j) * self.nx + i
    }
    /// The lattice nodes at the corners of the cell holding `p`.
    fn corners(&self, p: Point) -> Vec<usize> {
        let idx = |v: f64, o: f64, s: f64, n: usize| -> (usize, usize) {
            let f = ((v - o) / s).max(0.0);
            let lo = (f.floor() as usize).min(n - 1);
            (lo, (lo + 1).min(n - 1))
        };
        let (i0, i1) = idx(p[0], self.origin[0], self.step[0], self.nx);
        let (j0, j1) = idx(p[1], self.origin[1], self.step[1], self.ny);
        let (k0, k1) = idx(p[2], self.origin[2], self.step[2], self.nz);
        let mut out = Vec::with_capacity(8);
        for k in [k0, k1] {
            for j in [j0, j1] {
                for i in [i0, i1] {
                    let id = self.id(i, j, k);
                    if !out.contains(&id) {
                        out.push(id);
                    }
                }
            }
        }
        out
    }
}

/// Lattice nodes (the start and goal aside) of a search over `frame` at `grid`.
pub(crate) fn lattice_nodes(frame: (Point, Point), grid: GridSpec) -> usize {
    Lattice::new(frame, grid, [0.0; 3], [0.0; 3]).count()
}

/// Most entries of a search's open list (16 bytes each): a search that would hold more
/// stops as if its deadline had passed.
pub const MAX_OPEN: usize = 1 << 23;

/// What a [`search`] found.
#[derive(Debug, Clone)]
pub(crate) struct Found {
    /// The shortcut path's corners, start first, goal last.
    pub waypoints: Vec<Point>,
    /// Cost of the lattice path before shortcutting.
    pub lattice_cost: f64,
}

/// How a [`search`] went.
#[derive(Debug, Clone)]
pub(crate) struct Searched {
    /// The path, if the lattice holds one.
    pub found: Option<Found>,
    /// Nodes expanded.
    pub expanded: usize,
    /// Whether the deadline (or the open list's bound) stopped it before it could tell.
    pub timed_out: bool,
}

/// The cheapest lattice path from `start` to `goal` through `seg`, shortcut: from each kept
/// corner, a jump to the farthest later corner whose straight segment is allowed and no
/// dearer than the lattice path it replaces. Stops, found nothing, at `deadline`.
pub(crate) fn search(
    seg: &mut dyn Segments,
    start: Point,
    goal: Point,
    grid: GridSpec,
    deadline: Option<Instant>,
) -> Searched {
    let lat = Lattice::new(seg.frame(), grid, start, goal);
    let (nx, ny, nz) = (lat.nx, lat.ny, lat.nz);
    let total = lat.count() + 2;
    let (s_id, g_id) = (lat.start_id(), lat.goal_id());
    let goal_corners = lat.corners(goal);
    // Node validity cache: 0 unknown, 1 clear, 2 blocked.
    let mut valid = vec![0u8; total];
    let mut g = vec![f64::INFINITY; total];
    let mut parent = vec![usize::MAX; total];
    let mut closed = vec![false; total];
    let mut open = BinaryHeap::new();
    g[s_id] = 0.0;
    open.push(Open {
        f: seg.lower_bound(start, goal),
        node: s_id,
    });
    let mut expanded = 0;
    let mut timed_out = false;
    while let Some(Open { node, .. }) = open.pop() {
        if closed[node] {
            continue;
        }
        closed[node] = true;
        if node == g_id {
            break;
        }
        expanded += 1;
        if open.len() > MAX_OPEN
            || (expanded % 256 == 0 && deadline.is_some_and(|d| Instant::now() >= d))
        {
            timed_out = true;
            break;
        }
        let p = lat.point(node);
        let mut next: Vec<usize> = Vec::with_capacity(27);
        if node == s_id {
            next.extend(lat.corners(start));
        } else {
            let k = node / (nx * ny);
            let j = (node / nx) % ny;
            let i = node % nx;
            for dk in -1i64..=1 {
                for dj in -1i64..=1 {
                    for di in -1i64..=1 {
                        if di == 0 && dj == 0 && dk == 0 {
                            continue;
                        }
                        let (a, b, c) = (i as i64 + di, j as i64 + dj, k as i64 + dk);
                        if a < 0
                            || b < 0
                            || c < 0
                            || a >= nx as i64
                            || b >= ny as i64
                            || c >= nz as i64
                        {
                            continue;
                        }
                        next.push(lat.id(a as usize, b as usize, c as usize));
                    }
                }
            }
            if goal_corners.contains(&node) {
                next.push(g_id);
            }
        }
        for n in next {
            if closed[n] {
                continue;
            }
            if valid[n] == 0 {
                valid[n] = if n == g_id || seg.clear(lat.point(n)) {
                    1
                } else {
                    2
                };
            }
            if valid[n] == 2 {
                continue;
            }
            let q = lat.point(n);
            let Some(c) = seg.segment(p, q) else {
                continue;
            };
            let cand = g[node] + c;
            if cand < g[n] {
                g[n] = cand;
                parent[n] = node;
                open.push(Open {
                    f: cand + seg.lower_bound(q, goal),
                    node: n,
                });
            }
        }
    }
    if timed_out || !g[g_id].is_finite() {
        return Searched {
            found: None,
            expanded,
            timed_out,
        };
    }
    let mut chain = vec![g_id];
    while let Some(&last) = chain.last() {
        if last == s_id {
            break;
        }
        chain.push(parent[last]);
    }
    chain.reverse();
    let lattice_cost = g[g_id];
    let pts: Vec<Point> = chain.iter().map(|&id| lat.point(id)).collect();
    // Edge costs along the chain, for the shortcut test.
    let mut prefix = vec![0.0; pts.len()];
    for i in 1..pts.len() {
        prefix[i] = g[chain[i]];
    }
    let mut kept = vec![pts[0]];
    let mut i = 0;
    while i + 1 < pts.len() {
        let mut best = i + 1;
        for j in (i + 2..pts.len()).rev() {
            if seg
                .segment(pts[i], pts[j])
                .is_some_and(|c| c <= prefix[j] - prefix[i])
            {
                best = j;
                break;
            }
        }
        kept.push(pts[best]);
        i = best;
    }
    Searched {
        found: Some(Found {
            waypoints: kept,
            lattice_cost,
        }),
        expanded,
        timed_out: false,
    }
}

/// The polyline through `waypoints` sampled so that no two samples are more than
/// `spacing` apart (each corner is a sample).
pub fn sample_polyline(waypoints: &[Point], spacing: f64) -> Vec<Point> {
    let mut out = vec![waypoints[0]];
    for w in waypoints.windows(2) {
        let (a, b) = (w[0], w[1]);
        let d = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + (b[2] - a[2]).powi(2)).sqrt();
        let n = ((d / spacing).ceil() as usize).max(1);
        for s in 1..=n {
            let t = s as f64 / n as f64;
            out.push([
                a[0] + t * (b[0] - a[0]),
                a[1] + t * (b[1] - a[1]),
                a[2] + t * (b[2] - a[2]),
            ]);
        }
    }
    out
}

/// Plans the cheapest lattice path from `start` to `goal` under `cost`, then shortcuts it.
pub fn plan(cost: &CostModel, start: Point, goal: Point, spacing: f64, grid: GridSpec) -> GridPlan {
    let t0 = Instant::now();
    let mut seg = FlightSegments::new(cost, spacing, Waived::NONE);
    let s = search(&mut seg, start, goal, grid, None);
    let Some(found) = s.found else {
        return GridPlan {
            found: false,
            cost: Breakdown::default(),
            lattice_cost: f64::INFINITY,
            length_m: 0.0,
            expanded: s.expanded,
            time_s: t0.elapsed().as_secs_f64(),
            grid,
            waypoints: Vec::new(),
            path: Vec::new(),
        };
    };
    let path = sample_polyline(&found.waypoints, spacing);
    let (bd, _, stats) = cost.evaluate(&path, &mut ());
    GridPlan {
        found: true,
        cost: bd,
        lattice_cost: found.lattice_cost,
        length_m: stats.length_m,
        expanded: s.expanded,
        time_s: t0.elapsed().as_secs_f64(),
        grid,
        waypoints: found.waypoints,
        path,
    }
}
