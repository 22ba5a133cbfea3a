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

/// Expansions between looks at the deadline (an expansion takes some microseconds, so that
/// a search ends within a fraction of a millisecond of its deadline).
const DEADLINE_EXPANSIONS: usize = 16;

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

/// An open-list entry: a node reached from `parent` with the cost `g` so far. `exact`
/// says whether the edge from `parent` has been scored; an entry that is not carries the
/// edge's lower bound (its length term) instead, and is scored when it is popped.
#[derive(PartialEq)]
struct Open {
    f: f64,
    g: f64,
    node: u32,
    parent: u32,
    exact: bool,
}

impl Eq for Open {}

impl Ord for Open {
    fn cmp(&self, other: &Self) -> Ordering {
        // Smallest f first; ties broken by node, then parent, then scored first, for
        // determinism.
        other
            .f
            .total_cmp(&self.f)
            .then_with(|| other.node.cmp(&self.node))
            .then_with(|| other.parent.cmp(&self.parent))
            .then_with(|| self.exact.cmp(&other.exact))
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

/// The columns of a lattice a search may enter: those within `radius_m` (horizontally) of
/// a polyline, typically a coarser lattice's path. A search confined to a corridor is the
/// fine step of coarse-to-fine: far fewer nodes, the same edges and costs inside.
#[derive(Debug, Clone)]
pub(crate) struct Corridor {
    grid: GridSpec,
    nx: usize,
    allowed: Vec<bool>,
}

impl Corridor {
    /// The columns of the lattice over `frame` at `grid` within `radius_m` of `path`.
    pub fn around(frame: (Point, Point), grid: GridSpec, path: &[Point], radius_m: f64) -> Self {
        let lat = Lattice::new(frame, grid, [0.0; 3], [0.0; 3]);
        let (nx, ny) = (lat.nx, lat.ny);
        let mut allowed = vec![false; nx * ny];
        let (ox, oy, s) = (lat.origin[0], lat.origin[1], lat.step[0]);
        let cell = |v: f64, o: f64, n: usize| (((v - o) / s).floor().max(0.0) as usize).min(n - 1);
        for w in path.windows(2) {
            let (a, b) = (w[0], w[1]);
            let (i0, i1) = (
                cell(a[0].min(b[0]) - radius_m, ox, nx),
                cell(a[0].max(b[0]) + radius_m, ox, nx) + 1,
            );
            let (j0, j1) = (
                cell(a[1].min(b[1]) - radius_m, oy, ny),
                cell(a[1].max(b[1]) + radius_m, oy, ny) + 1,
            );
            for j in j0..=j1.min(ny - 1) {
                for i in i0..=i1.min(nx - 1) {
                    let c = [ox + i as f64 * s, oy + j as f64 * s];
                    if crate::path::horizontal_distance(a, b, c) <= radius_m {
                        allowed[j * nx + i] = true;
                    }
                }
            }
        }
        Corridor { grid, nx, allowed }
    }

    /// Columns allowed.
    pub fn columns(&self) -> usize {
        self.allowed.iter().filter(|&&a| a).count()
    }
}

/// Lattice nodes (the start and goal aside) of a search over `frame` at `grid`.
pub(crate) fn lattice_nodes(frame: (Point, Point), grid: GridSpec) -> usize {
    Lattice::new(frame, grid, [0.0; 3], [0.0; 3]).count()
}

/// Most entries of a search's open list (24 bytes each): a search that would hold more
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
    /// Edges scored (segments evaluated by the cost model).
    pub edges: usize,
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
    search_within(seg, start, goal, grid, None, deadline)
}

/// [`search`] confined to the columns of `corridor` (a corridor of another lattice is
/// ignored); the start's and goal's cells are always open.
pub(crate) fn search_within(
    seg: &mut dyn Segments,
    start: Point,
    goal: Point,
    grid: GridSpec,
    corridor: Option<&Corridor>,
    deadline: Option<Instant>,
) -> Searched {
    let lat = Lattice::new(seg.frame(), grid, start, goal);
    let corridor = corridor.filter(|c| c.grid == grid && c.nx == lat.nx);
    let column_open = |n: usize| match corridor {
        Some(c) if n < lat.count() => c
            .allowed
            .get(n % (lat.nx * lat.ny))
            .copied()
            .unwrap_or(true),
        _ => true,
    };
    let (nx, ny, nz) = (lat.nx, lat.ny, lat.nz);
    let total = lat.count() + 2;
    if total > u32::MAX as usize {
        return Searched {
            found: None,
            expanded: 0,
            edges: 0,
            timed_out: true,
        };
    }
    let (s_id, g_id) = (lat.start_id(), lat.goal_id());
    let goal_corners = lat.corners(goal);
    // Node validity cache: 0 unknown, 1 clear, 2 blocked.
    let mut valid = vec![0u8; total];
    // The cheapest scored cost to each node so far, and the node it came from.
    let mut g = vec![f64::INFINITY; total];
    let mut parent = vec![u32::MAX; total];
    let mut closed = vec![false; total];
    let mut open = BinaryHeap::new();
    g[s_id] = 0.0;
    open.push(Open {
        f: seg.lower_bound(start, goal),
        g: 0.0,
        node: s_id as u32,
        parent: u32::MAX,
        exact: true,
    });
    let mut expanded = 0;
    let mut edges = 0;
    let mut timed_out = false;
    let mut next: Vec<usize> = Vec::with_capacity(27);
    // Lazy A*: an edge is scored only when the entry it leads to is popped. An entry not
    // yet scored carries the edge's lower bound, so the popped scored entry of a node is
    // its cheapest path, exactly as if every edge had been scored on expansion; most edges
    // of a node are never scored, because a cheaper way reaches their end first.
    while let Some(top) = open.pop() {
        let node = top.node as usize;
        if closed[node] {
            continue;
        }
        if !top.exact {
            // A lower bound no lower than a cost already scored cannot improve on it.
            if top.g >= g[node] {
                continue;
            }
            let from = top.parent as usize;
            if valid[node] == 0 {
                valid[node] = if node == g_id || seg.clear(lat.point(node)) {
                    1
                } else {
                    2
                };
            }
            if valid[node] == 2 {
                continue;
            }
            edges += 1;
            let Some(c) = seg.segment(lat.point(from), lat.point(node)) else {
                continue;
            };
            let cand = g[from] + c;
            if cand < g[node] {
                g[node] = cand;
                parent[node] = from as u32;
                open.push(Open {
                    f: cand + seg.lower_bound(lat.point(node), goal),
                    g: cand,
                    node: node as u32,
                    parent: from as u32,
                    exact: true,
                });
            }
            continue;
        }
        if top.g > g[node] {
            continue;
        }
        closed[node] = true;
        if node == g_id {
            break;
        }
        expanded += 1;
        if open.len() > MAX_OPEN
            || (expanded % DEADLINE_EXPANSIONS == 0
                && deadline.is_some_and(|d| Instant::now() >= d))
        {
            timed_out = true;
            break;
        }
        let p = lat.point(node);
        next.clear();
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
        for &n in &next {
            if closed[n]
                || valid[n] == 2
                || (node != s_id && !column_open(n) && !goal_corners.contains(&n))
            {
                continue;
            }
            let q = lat.point(n);
            // The edge's lower bound: the same bound as the heuristic's, over the edge.
            let est = g[node] + seg.lower_bound(p, q);
            if est < g[n] {
                open.push(Open {
                    f: est + seg.lower_bound(q, goal),
                    g: est,
                    node: n as u32,
                    parent: node as u32,
                    exact: false,
                });
            }
        }
    }
    if timed_out || !g[g_id].is_finite() {
        return Searched {
            found: None,
            expanded,
            edges,
            timed_out,
        };
    }
    let mut chain = vec![g_id];
    while let Some(&last) = chain.last() {
        if last == s_id {
            break;
        }
        chain.push(parent[last] as usize);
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
        edges,
        timed_out: false,
    }
}

pub use crate::path::sample_polyline;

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

#[cfg(test)]
mod tests {
    use super::*;

    /// A lattice world of pseudo-random edge costs (length plus a hashed surcharge, some
    /// edges and nodes forbidden), the same for a segment in either direction.
    struct Random {
        seed: u64,
        scored: usize,
    }

    fn hash(mut h: u64) -> u64 {
        h ^= h >> 33;
        h = h.wrapping_mul(0xff51_afd7_ed55_8ccd);
        h ^= h >> 33;
        h = h.wrapping_mul(0xc4ce_b9fe_1a85_ec53);
        h ^ (h >> 33)
    }

    fn key(p: Point) -> u64 {
        p.iter()
            .fold(0u64, |h, &v| hash(h ^ (v * 8.0).round() as i64 as u64))
    }

    fn length(a: Point, b: Point) -> f64 {
        ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + (b[2] - a[2]).powi(2)).sqrt()
    }

    impl Segments for Random {
        fn frame(&self) -> (Point, Point) {
            ([0.0; 3], [9.0, 7.0, 3.0])
        }
        fn clear(&mut self, p: Point) -> bool {
            !hash(key(p) ^ self.seed).is_multiple_of(7)
        }
        fn segment(&mut self, a: Point, b: Point) -> Option<f64> {
            self.scored += 1;
            let h = hash(key(a).wrapping_add(key(b)) ^ self.seed);
            (!h.is_multiple_of(11)).then(|| length(a, b) * (1.0 + (h % 1000) as f64 / 250.0))
        }
        fn lower_bound(&self, a: Point, b: Point) -> f64 {
            length(a, b)
        }
    }

    /// Dijkstra scoring every edge, over the same graph as `search` (26 neighbours, the
    /// start's and goal's cell corners): the cheapest lattice cost, for comparison.
    fn eager(seg: &mut Random, start: Point, goal: Point, grid: GridSpec) -> Option<f64> {
        let lat = Lattice::new(seg.frame(), grid, start, goal);
        let n = lat.count() + 2;
        let (s, g) = (lat.start_id(), lat.goal_id());
        let mut dist = vec![f64::INFINITY; n];
        let mut done = vec![false; n];
        dist[s] = 0.0;
        let goal_corners = lat.corners(goal);
        loop {
            let u = (0..n)
                .filter(|&i| !done[i] && dist[i].is_finite())
                .min_by(|&a, &b| dist[a].total_cmp(&dist[b]))?;
            if u == g {
                return Some(dist[g]);
            }
            done[u] = true;
            let mut next: Vec<usize> = Vec::new();
            if u == s {
                next.extend(lat.corners(start));
            } else {
                let (i, j, k) = (u % lat.nx, (u / lat.nx) % lat.ny, u / (lat.nx * lat.ny));
                for c in k.saturating_sub(1)..=(k + 1).min(lat.nz - 1) {
                    for b in j.saturating_sub(1)..=(j + 1).min(lat.ny - 1) {
                        for a in i.saturating_sub(1)..=(i + 1).min(lat.nx - 1) {
                            if (a, b, c) != (i, j, k) {
                                next.push(lat.id(a, b, c));
                            }
                        }
                    }
                }
                if goal_corners.contains(&u) {
                    next.push(g);
                }
            }
            for v in next {
                if done[v] || (v != g && !seg.clear(lat.point(v))) {
                    continue;
                }
                if let Some(c) = seg.segment(lat.point(u), lat.point(v)) {
                    dist[v] = dist[v].min(dist[u] + c);
                }
            }
        }
    }

    #[test]
    fn lazy_search_finds_the_cheapest_lattice_path_scoring_fewer_edges() {
        let grid = GridSpec {
            cell_m: 1.0,
            level_m: 1.0,
        };
        let (start, goal) = ([0.3, 0.4, 0.5], [8.6, 6.5, 2.5]);
        let mut fewer = 0;
        for seed in 0..40 {
            let mut lazy = Random { seed, scored: 0 };
            let got = search(&mut lazy, start, goal, grid, None);
            let mut full = Random { seed, scored: 0 };
            let want = eager(&mut full, start, goal, grid);
            match (got.found, want) {
                (Some(f), Some(w)) => {
                    assert!(
                        (f.lattice_cost - w).abs() <= 1e-9 * w,
                        "seed {seed}: {} against {w}",
                        f.lattice_cost
                    );
                    // The shortcuts score segments too; the search's own count is less.
                    assert!(got.edges <= lazy.scored);
                }
                (None, None) => {}
                (f, w) => panic!(
                    "seed {seed}: lazy {:?}, eager {w:?}",
                    f.map(|f| f.lattice_cost)
                ),
            }
            if lazy.scored < full.scored {
                fewer += 1;
            }
        }
        assert!(fewer >= 30, "{fewer}");
    }

    #[test]
    fn a_corridor_confines_the_search_to_its_columns() {
        let grid = GridSpec {
            cell_m: 1.0,
            level_m: 1.0,
        };
        let frame = ([0.0; 3], [9.0, 7.0, 3.0]);
        let (start, goal) = ([0.3, 0.4, 0.5], [8.6, 6.5, 2.5]);
        // A corridor along the bottom edge and up the right one: the path must keep to it.
        let c = Corridor::around(frame, grid, &[start, [8.6, 0.4, 0.5], goal], 1.0);
        assert!(c.columns() < 80 / 2, "{}", c.columns());
        let mut seg = Random { seed: 3, scored: 0 };
        let found = search_within(&mut seg, start, goal, grid, Some(&c), None)
            .found
            .expect("a path in the corridor");
        for w in &found.waypoints[1..found.waypoints.len() - 1] {
            let (i, j) = (w[0].round() as usize, w[1].round() as usize);
            assert!(c.allowed[j * c.nx + i], "{w:?} is outside the corridor");
        }
        let mut seg = Random { seed: 3, scored: 0 };
        let free = search(&mut seg, start, goal, grid, None)
            .found
            .expect("a path");
        assert!(found.lattice_cost >= free.lattice_cost);
    }
}
