//! Field coverage: the parallel-swath (boustrophedon) pattern that sprays or surveys a field
//! polygon, its cellular decomposition around concavities, holes and obstacles, the sweep
//! direction, and terrain following along every swath and turn (docs/coverage.md).
//!
//! Geometry is in the horizontal plane of the local frame. A pattern is computed in a frame
//! turned to the sweep direction: `u` along the swaths, `v` across them. Sweep lines lie
//! `swath_m x (1 - overlap)` apart, the outermost half a swath inside the field's extent
//! across. On each line the **spray intervals** are where the swath's strip (the line ± half
//! a swath) meets the sprayable area (the polygon less its holes and the cut-outs around
//! obstacles), less where the line itself crosses a hole or a cut-out. Intervals on a line
//! joined by short gaps (at most two swaths, no cut-out between) form one **run**, flown
//! with the sprayer off over the gap. Runs of consecutive lines that overlap one to one form
//! a **cell** (the boustrophedon decomposition), flown back and forth; cells are visited
//! nearest first. Turns are stop-and-turn (a multirotor's), a straight segment from one
//! run's end to the next run's start.
//!
//! **Terrain following.** Every horizontal piece is sampled densely (`FOLLOW_STEP_M`) at
//! `agl_m` above the terrain and simplified, keeping a point wherever the straight segment
//! between kept points would leave the band `agl_m ± tolerance_m / 2` at a dense sample.

use crate::plane::dist;
use crate::plane::{Frame, Region, P2};
use crate::world::field::{Field, Heading, LineEnds};
use lines::{limits, runs_in, Area};
use rings::{order_loops, perimeter};

mod cells;
mod lines;
pub mod rings;
#[cfg(test)]
mod tests;
mod turns;

pub use cells::{cells, order_cells, order_cells_shortest, Swath, EXACT_CELLS};
pub use lines::{runs, Run};
pub use rings::{first_crossing, ring_from, Headland};
pub use turns::{turn, turn_reach};

/// Sweep directions the `"auto"` heading search tries over 180 degrees (besides the
/// outline's edge directions): every degree.
pub const HEADINGS: usize = 180;

/// The coverage pattern of a field.
#[derive(Debug, Clone, PartialEq)]
pub struct Pattern {
    /// The sweep direction, degrees clockwise from north.
    pub heading_deg: f64,
    /// The swaths in flying order (each in its run's frame).
    pub swaths: Vec<Swath>,
    /// Cells of the decomposition.
    pub cells: usize,
    /// Each cell's sweep direction, degrees (all `heading_deg` unless the cells are swept
    /// each in its own direction).
    pub cell_headings: Vec<f64>,
    /// Turns: from one swath's end to the next swath's start.
    pub turns: usize,
    /// Horizontal length of swaths and turns, metres.
    pub length_m: f64,
    /// Headland rings in flying order, sprayed: each open, flown from its first point round
    /// to it again (none without a headland).
    pub loops: Vec<Vec<P2>>,
    /// The rings are flown before the swaths (else after them: the pattern flown from its
    /// end).
    pub loops_first: bool,
    /// Where the vehicle stays with a headland (its first pass's area), connections routed
    /// inside it; empty without one.
    pub flyable: Vec<Region>,
}

impl Pattern {
    /// Where the pattern starts.
    pub fn start(&self) -> P2 {
        match (self.loops_first, self.loops.first(), self.swaths.first()) {
            (true, Some(l), _) | (false, Some(l), None) => l[0],
            (_, _, Some(s)) => s.ends().0,
            (_, None, None) => [0.0, 0.0],
        }
    }

    /// Where it ends.
    pub fn end(&self) -> P2 {
        match (self.loops_first, self.loops.last(), self.swaths.last()) {
            (false, Some(l), _) | (true, Some(l), None) => l[0],
            (_, _, Some(s)) => s.ends().1,
            (_, None, None) => [0.0, 0.0],
        }
    }

    /// The same pattern flown from its end: everything in reverse order, each piece flown
    /// the other way (a ring from the same point).
    pub fn reversed(mut self) -> Self {
        self.swaths.reverse();
        for s in &mut self.swaths {
            s.reversed = !s.reversed;
        }
        self.loops.reverse();
        for l in &mut self.loops {
            l[1..].reverse();
        }
        self.loops_first = !self.loops_first;
        self
    }

    /// The spray centre lines: swath pieces and ring edges (local frame).
    pub fn spray_pieces(&self) -> Vec<(P2, P2)> {
        let mut out: Vec<(P2, P2)> = self.swaths.iter().flat_map(|s| s.spray_pieces()).collect();
        for l in self
            .loops
            .iter()
            .chain(self.swaths.iter().flat_map(|s| &s.rings))
        {
            let n = l.len();
            out.extend((0..n).map(|i| (l[i], l[(i + 1) % n])));
        }
        out
    }

    /// Headland rings: those flown before (or after) the swaths and those flown from a
    /// swath that crosses them.
    pub fn rings(&self) -> usize {
        self.loops.len() + self.swaths.iter().map(|s| s.rings.len()).sum::<usize>()
    }
}

/// The gaps of a run's line between its spray pieces (in increasing `u`), as horizontal
/// point pairs.
fn gaps(run: &Run) -> impl Iterator<Item = (P2, P2)> + '_ {
    let frame = run.frame;
    run.spray
        .windows(2)
        .filter(|w| w[1].0 > w[0].1)
        .map(move |w| (frame.to_xy(w[0].1, run.v), frame.to_xy(w[1].0, run.v)))
}

/// The pattern of `field` in direction `heading_deg`, entered nearest `from`.
pub fn pattern_at(field: &Field, heading_deg: f64, from: P2) -> Pattern {
    let h = rings::headland(field);
    let loops = h.as_ref().map(|h| order_loops(h, from)).unwrap_or_default();
    pattern_in(field, heading_deg, from, h.as_ref(), &loops)
}

/// The pattern in direction `heading_deg` with the headland `h` (its rings `loops` in
/// flying order, flown first), entered nearest `from`.
fn pattern_in(
    field: &Field,
    heading_deg: f64,
    from: P2,
    h: Option<&Headland>,
    loops: &[Vec<P2>],
) -> Pattern {
    let frame = Frame::new(heading_deg);
    let lim = limits(field, h);
    let area = Area::of(field, h, &lim);
    compose(
        heading_deg,
        cells(&runs_in(field, &frame, &area)),
        from,
        h,
        loops,
    )
}

/// The pattern of the cells `cs` (each swept in its runs' own frame; decomposed in
/// direction `heading_deg`) with the headland `h` (its rings `loops` in flying order),
/// entered nearest `from`.
fn compose(
    heading_deg: f64,
    cs: Vec<Vec<Run>>,
    from: P2,
    h: Option<&Headland>,
    loops: &[Vec<P2>],
) -> Pattern {
    let cell_headings = cs
        .iter()
        .filter_map(|c| c.first())
        .map(|r| crate::fmt::heading(r.frame.along[0].atan2(r.frame.along[1]).to_degrees()))
        .collect();
    // A ring that a swath's line crosses between two spray pieces (round a hole or a
    // keep-out the swath flies over) is flown from there: no way to it and back. The
    // others are flown first, in their order.
    let crossed = |ring: &[P2]| {
        cs.iter()
            .flatten()
            .any(|r| gaps(r).any(|(a, b)| first_crossing(a, b, ring).is_some()))
    };
    let (spliced, loops): (Vec<Vec<P2>>, Vec<Vec<P2>>) =
        loops.iter().cloned().partition(|l| crossed(l));
    let loops = &loops[..];
    let entry = loops.last().map_or(from, |l| l[0]);
    let mut swaths = order_cells_shortest(&cs, entry);
    let mut length: f64 = loops.iter().map(|l| perimeter(l)).sum();
    for ring in spliced {
        if let Some(s) = swaths
            .iter_mut()
            .find(|s| gaps(&s.run).any(|(a, b)| first_crossing(a, b, &ring).is_some()))
        {
            length += perimeter(&ring);
            s.rings.push(ring);
        }
    }
    for w in loops.windows(2) {
        length += dist(w[0][0], w[1][0]);
    }
    if let (Some(l), Some(s)) = (loops.last(), swaths.first()) {
        length += dist(l[0], s.ends().0);
    }
    for (i, s) in swaths.iter().enumerate() {
        length += s.length();
        if i > 0 {
            length += dist(swaths[i - 1].ends().1, s.ends().0);
        }
    }
    let rings_spliced: usize = swaths.iter().map(|s| s.rings.len()).sum();
    Pattern {
        heading_deg,
        // A ring flown from a swath is a connection in and one out.
        turns: (loops.len() + swaths.len()).saturating_sub(1) + 2 * rings_spliced,
        cells: cs.len(),
        cell_headings,
        swaths,
        length_m: length,
        loops: loops.to_vec(),
        loops_first: true,
        flyable: h.map(|h| h.flyable.clone()).unwrap_or_default(),
    }
}

/// The pattern of `field`: its heading, or with `"auto"` the least length plus
/// `turn_weight_m` per turn (ties: fewer turns), over every degree ([`HEADINGS`]) and the
/// directions of the 36 longest outline edges. With a headland, its rings first.
pub fn pattern(field: &Field, from: P2) -> Pattern {
    let h = rings::headland(field);
    let loops = h.as_ref().map(|h| order_loops(h, from)).unwrap_or_default();
    let at = |deg: f64| pattern_in(field, deg, from, h.as_ref(), &loops);
    if let Heading::Degrees(d) = field.spec.heading_deg {
        // Any angle is read modulo 360, and reported so.
        return at(crate::fmt::heading(d));
    }
    let mut headings: Vec<f64> = (0..HEADINGS)
        .map(|k| k as f64 * 180.0 / HEADINGS as f64)
        .collect();
    // The directions of the 36 longest outline edges.
    headings.extend(longest_edges(&field.outer, 36));
    let weight = field.spec.turn_weight_m;
    let score = |p: &Pattern| p.length_m + weight * p.turns as f64;
    let better = |p: &Pattern, b: &Pattern| {
        score(p) < score(b) - 1e-9 || (score(p) <= score(b) + 1e-9 && p.turns < b.turns)
    };
    let mut best: Option<Pattern> = None;
    for deg in headings {
        let p = at(deg);
        if best.as_ref().is_none_or(|b| better(&p, b)) {
            best = Some(p);
        }
    }
    let mut best = best.unwrap_or_else(|| at(0.0));
    // Each cell in a direction of its own, where that is better still.
    for p in per_cell(field, from, h.as_ref(), &loops, best.heading_deg) {
        if better(&p, &best) {
            best = p;
        }
    }
    best
}

/// Most vertices (outline and holes) of a field whose cells are searched each for a
/// direction of its own (the work grows with the cells, the directions and the vertices).
pub const PER_CELL_MAX_VERTICES: usize = 1_000;

/// Directions a cell of its own tries over 180 degrees (besides its 8 longest edges').
pub const CELL_HEADINGS: usize = 90;

/// Patterns whose cells are each swept in a direction of its own: the field decomposed in
/// direction `best_deg` (the best single direction), at right angles to it, and along and
/// across its 4 longest outline edges; each cell of a decomposition into 2 to
/// [`EXACT_CELLS`] cells (the strips of its runs within the field) swept in the direction,
/// of every 2 degrees and its 8 longest edges', with the least length plus the turn weight
/// per turn, its own included; the cells then ordered as any. None for a fixed heading or a
/// field of more than [`PER_CELL_MAX_VERTICES`] vertices.
fn per_cell(
    field: &Field,
    from: P2,
    h: Option<&Headland>,
    loops: &[Vec<P2>],
    best_deg: f64,
) -> Vec<Pattern> {
    let vertices = field.outer.len() + field.holes.iter().map(Vec::len).sum::<usize>();
    if matches!(field.spec.heading_deg, Heading::Degrees(_)) || vertices > PER_CELL_MAX_VERTICES {
        return Vec::new();
    }
    let lim = limits(field, h);
    let area = Area::of(field, h, &lim);
    let covered = h.map_or_else(
        || crate::plane::polygon(&field.outer, &field.holes),
        |h| crate::plane::multi(&h.inner),
    );
    let weight = field.spec.turn_weight_m;
    let w = field.spec.swath_m;
    let mut ways: Vec<f64> = vec![best_deg, best_deg + 90.0];
    for d in longest_edges(&field.outer, 4) {
        ways.extend([d, d + 90.0]);
    }
    let mut seen: Vec<f64> = Vec::new();
    let mut out = Vec::new();
    for d in ways {
        let d = d.rem_euclid(180.0);
        if seen
            .iter()
            .any(|&e| ((d - e).rem_euclid(180.0)).min((e - d).rem_euclid(180.0)) < 0.5)
        {
            continue;
        }
        seen.push(d);
        let cs = cells(&runs_in(field, &Frame::new(d), &area));
        if !(2..=EXACT_CELLS).contains(&cs.len()) {
            continue;
        }
        let mut mixed: Vec<Vec<Run>> = Vec::new();
        let mut changed = false;
        for cell in cs {
            // The cell's own area: its runs' strips within what the swaths cover (with
            // `line_ends = "inside"` as far as their footprints reach, half a swath on).
            let reach = if field.spec.line_ends == LineEnds::Inside {
                w / 2.0
            } else {
                0.0
            };
            let strips: Vec<Vec<P2>> = cell
                .iter()
                .map(|r| {
                    let f = &r.frame;
                    let (s, e) = (r.start() - reach, r.end() + reach);
                    let (lo, hi) = (r.v - w / 2.0, r.v + w / 2.0);
                    vec![
                        f.to_xy(s, lo),
                        f.to_xy(e, lo),
                        f.to_xy(e, hi),
                        f.to_xy(s, hi),
                    ]
                })
                .collect();
            let own = crate::plane::clip(&strips, &covered);
            let Some(entry) = own.first().map(|r| r.outer[0]) else {
                mixed.push(cell);
                continue;
            };
            let sub = Area {
                rings: crate::plane::rings(&own),
                holes: area.holes.clone(),
                extent: own.iter().map(|r| r.outer.as_slice()).collect(),
                stay: area.stay.clone(),
                demand: area.demand.clone(),
            };
            let cost = |cs: &[Vec<Run>]| {
                let sw = order_cells_shortest(cs, entry);
                let mut l = 0.0;
                for (i, x) in sw.iter().enumerate() {
                    l += x.length();
                    if i > 0 {
                        l += dist(sw[i - 1].ends().1, x.ends().0);
                    }
                }
                l + weight * sw.len().saturating_sub(1) as f64
            };
            let mut pick = (cost(std::slice::from_ref(&cell)), vec![cell]);
            let mut dirs: Vec<f64> = (0..CELL_HEADINGS)
                .map(|k| k as f64 * 180.0 / CELL_HEADINGS as f64)
                .collect();
            for r in &own {
                dirs.extend(longest_edges(&r.outer, 8));
            }
            for phi in dirs {
                let sub_cells = cells(&runs_in(field, &Frame::new(phi), &sub));
                if sub_cells.is_empty() {
                    continue;
                }
                let c = cost(&sub_cells);
                if c < pick.0 - 1e-9 {
                    pick = (c, sub_cells);
                    changed = true;
                }
            }
            mixed.extend(pick.1);
        }
        if changed {
            out.push(compose(best_deg, mixed, from, h, loops));
        }
    }
    out
}

/// The directions (degrees, modulo 180) of the `k` longest edges of the ring `ring`.
fn longest_edges(ring: &[P2], k: usize) -> Vec<f64> {
    let n = ring.len();
    let mut edges: Vec<usize> = (0..n).collect();
    let edge_len = |i: usize| dist(ring[i], ring[(i + 1) % n]);
    edges.sort_by(|&x, &y| edge_len(y).total_cmp(&edge_len(x)));
    edges.truncate(k);
    edges
        .into_iter()
        .map(|i| {
            let (a, b) = (ring[i], ring[(i + 1) % n]);
            (b[0] - a[0])
                .atan2(b[1] - a[1])
                .to_degrees()
                .rem_euclid(180.0)
        })
        .collect()
}
