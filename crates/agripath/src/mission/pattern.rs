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

use crate::mission::headland::{self, Headland, Region, Router};
use crate::path::Point;
use crate::world::field::{inside, Field, Heading, LineEnds, P2};

/// Sweep directions the `"auto"` heading search tries over 180 degrees (besides the
/// outline's edge directions): every degree.
pub const HEADINGS: usize = 180;

/// Dense sampling step of terrain following, metres.
pub const FOLLOW_STEP_M: f64 = 1.0;

/// The frame of a sweep direction: `u` along the swaths, `v` across.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// Unit vector along the swaths.
    pub along: P2,
    /// Unit vector across them.
    pub across: P2,
}

impl Frame {
    /// The frame of swaths heading `deg` clockwise from north.
    pub fn new(deg: f64) -> Self {
        let (s, c) = deg.to_radians().sin_cos();
        Self {
            along: [s, c],
            across: [c, -s],
        }
    }

    /// `(u, v)` of a local point.
    pub fn to_uv(&self, p: P2) -> P2 {
        [
            p[0] * self.along[0] + p[1] * self.along[1],
            p[0] * self.across[0] + p[1] * self.across[1],
        ]
    }

    /// The local point of `(u, v)`.
    pub fn to_xy(&self, u: f64, v: f64) -> P2 {
        [
            u * self.along[0] + v * self.across[0],
            u * self.along[1] + v * self.across[1],
        ]
    }
}

/// Where the line `v = c` (in `frame`) runs inside the polygons `polys` by the even-odd
/// rule (the outline and its holes together): sorted `(u0, u1)` intervals.
fn line_inside(polys: &[&[P2]], frame: &Frame, c: f64) -> Vec<(f64, f64)> {
    let mut us: Vec<f64> = Vec::new();
    for poly in polys {
        let n = poly.len();
        for i in 0..n {
            let (a, b) = (frame.to_uv(poly[i]), frame.to_uv(poly[(i + 1) % n]));
            if (a[1] > c) != (b[1] > c) {
                us.push(a[0] + (c - a[1]) * (b[0] - a[0]) / (b[1] - a[1]));
            }
        }
    }
    us.sort_by(f64::total_cmp);
    us.chunks(2)
        .filter(|p| p.len() == 2 && p[1] > p[0])
        .map(|p| (p[0], p[1]))
        .collect()
}

/// `a` less the intervals of `cut` (both sorted, disjoint).
fn subtract(a: &[(f64, f64)], cut: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for &(mut s, e) in a {
        for &(cs, ce) in cut {
            if ce <= s || cs >= e {
                continue;
            }
            if cs > s {
                out.push((s, cs));
            }
            s = s.max(ce);
            if s >= e {
                break;
            }
        }
        if s < e {
            out.push((s, e));
        }
    }
    out
}

/// The union of intervals, merged and sorted.
fn union(mut a: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    a.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut out: Vec<(f64, f64)> = Vec::new();
    for (s, e) in a {
        match out.last_mut() {
            Some(l) if s <= l.1 => l.1 = l.1.max(e),
            _ => out.push((s, e)),
        }
    }
    out
}

/// Where the line `v = c` crosses the cut-out discs: sorted, merged intervals.
fn line_cutouts(field: &Field, frame: &Frame, c: f64) -> Vec<(f64, f64)> {
    union(
        field
            .cutouts
            .iter()
            .filter_map(|(center, r)| {
                let q = frame.to_uv(*center);
                let dv = c - q[1];
                (dv.abs() < *r).then(|| {
                    let h = (r * r - dv * dv).sqrt();
                    (q[0] - h, q[0] + h)
                })
            })
            .collect(),
    )
}

/// One sweep line's run: spray intervals flown in one pass (the gaps between them with the
/// sprayer off), along `u` at `v`.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// The line's position across, metres.
    pub v: f64,
    /// Spray intervals along, sorted.
    pub spray: Vec<(f64, f64)>,
    /// The line's index in its sweep.
    pub line: usize,
    /// The frame of its sweep (`u`, `v` are in it).
    pub frame: Frame,
}

impl Run {
    fn start(&self) -> f64 {
        self.spray[0].0
    }
    fn end(&self) -> f64 {
        self.spray[self.spray.len() - 1].1
    }
}

/// A swath flown: a run in a direction.
#[derive(Debug, Clone, PartialEq)]
pub struct Swath {
    /// The run.
    pub run: Run,
    /// Flown towards decreasing `u`.
    pub reversed: bool,
    /// Headland rings round a hole or keep-out that this swath's line crosses between two
    /// of its spray pieces: each flown, sprayed, from the first point where the line
    /// crosses it, round and back to that point, before the line goes on (each open).
    pub rings: Vec<Vec<P2>>,
}

impl Swath {
    /// The horizontal points where it starts and ends (local frame).
    pub fn ends(&self) -> (P2, P2) {
        let frame = &self.run.frame;
        let (a, b) = (
            frame.to_xy(self.run.start(), self.run.v),
            frame.to_xy(self.run.end(), self.run.v),
        );
        if self.reversed {
            (b, a)
        } else {
            (a, b)
        }
    }

    /// Spray intervals in flying order, as horizontal point pairs (local frame).
    pub fn spray_pieces(&self) -> Vec<(P2, P2)> {
        let frame = &self.run.frame;
        let mut p: Vec<(P2, P2)> = self
            .run
            .spray
            .iter()
            .map(|&(s, e)| (frame.to_xy(s, self.run.v), frame.to_xy(e, self.run.v)))
            .collect();
        if self.reversed {
            p.reverse();
            for x in &mut p {
                *x = (x.1, x.0);
            }
        }
        p
    }

    /// Length along, metres.
    pub fn length(&self) -> f64 {
        self.run.end() - self.run.start()
    }

    /// Sprayed length, metres.
    pub fn spray_length(&self) -> f64 {
        self.run.spray.iter().map(|(s, e)| e - s).sum()
    }
}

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

/// Where the segment `a`-`b` first crosses an edge of `ring`: the share of the way along
/// it and the edge's index.
pub fn first_crossing(a: P2, b: P2, ring: &[P2]) -> Option<(f64, usize)> {
    // Computed in one direction whichever way the segment is given (the lesser end first),
    // so that a crossing at an end of the segment is found flown either way: a ring the
    // pattern splices into a swath's gap is then flown in both of its directions.
    let swapped = (b[0], b[1]) < (a[0], a[1]);
    let (p, q) = if swapped { (b, a) } else { (a, b) };
    let n = ring.len();
    let r = [q[0] - p[0], q[1] - p[1]];
    let mut best: Option<(f64, usize)> = None;
    for i in 0..n {
        let (c, d) = (ring[i], ring[(i + 1) % n]);
        let e = [d[0] - c[0], d[1] - c[1]];
        let den = r[0] * e[1] - r[1] * e[0];
        if den.abs() < 1e-12 {
            continue;
        }
        let w = [c[0] - p[0], c[1] - p[1]];
        let t = (w[0] * e[1] - w[1] * e[0]) / den;
        let u = (w[0] * r[1] - w[1] * r[0]) / den;
        if !((0.0..=1.0).contains(&t) && (0.0..1.0).contains(&u)) {
            continue;
        }
        // The share of the way from `a`.
        let t = if swapped { 1.0 - t } else { t };
        if best.is_none_or(|b| t < b.0) {
            best = Some((t, i));
        }
    }
    best
}

/// `ring` flown from the point `t` of the way along `a`-`b` where that segment crosses its
/// edge `edge`: that point, the ring's corners round, and the point again.
pub fn ring_from(a: P2, b: P2, (t, edge): (f64, usize), ring: &[P2]) -> Vec<P2> {
    let c = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
    let n = ring.len();
    let mut out = vec![c];
    out.extend((1..=n).map(|k| ring[(edge + k) % n]));
    out.push(c);
    out
}

/// The length of a closed ring.
fn perimeter(ring: &[P2]) -> f64 {
    let n = ring.len();
    (0..n).map(|i| dist(ring[i], ring[(i + 1) % n])).sum()
}

/// The headland's rings in flying order from `from`: pass by pass from the edge inwards,
/// within a pass the ring with the nearest corner next, each entered at that corner.
fn order_loops(h: &Headland, from: P2) -> Vec<Vec<P2>> {
    let mut at = from;
    let mut out = Vec::new();
    for pass in &h.passes {
        let mut left: Vec<&Vec<P2>> = pass.iter().collect();
        while !left.is_empty() {
            let Some((k, i)) = left
                .iter()
                .enumerate()
                .flat_map(|(k, r)| (0..r.len()).map(move |i| (k, i)))
                .min_by(|&(k1, i1), &(k2, i2)| {
                    dist(at, left[k1][i1]).total_cmp(&dist(at, left[k2][i2]))
                })
            else {
                break;
            };
            let ring = left.remove(k);
            let mut r = ring[i..].to_vec();
            r.extend_from_slice(&ring[..i]);
            at = r[0];
            out.push(r);
        }
    }
    out
}

/// What a field's sweep lines cover: the rings whose inside (even-odd) their strips spray,
/// the rings over which the line itself does not spray, the rings whose extent across the
/// lines span, and (with a headland) where the vehicle stays.
struct Area<'a> {
    rings: Vec<&'a [P2]>,
    holes: Vec<&'a [P2]>,
    extent: Vec<&'a [P2]>,
    stay: Option<Vec<&'a [P2]>>,
    /// With `line_ends = "inside"`: what is left to spray and where the sprayer may be on.
    demand: Option<Demand<'a>>,
}

/// What the swaths must reach with `line_ends = "inside"` ([`inside_ends`]).
#[derive(Clone)]
struct Demand<'a> {
    /// The rings of what is left to spray.
    cover: Vec<&'a [P2]>,
    /// The rings of where the vehicle may be with the sprayer on.
    fly: Vec<&'a [P2]>,
}

/// Without a headland and with `line_ends = "inside"`, the sprayable area and where the
/// sprayer may be on ([`headland::inside_limits`]), computed once per field.
type Limits = Option<(Vec<Region>, Vec<Region>)>;

/// The limits of `field` without the headland `h` (none with one, or other line ends).
fn limits(field: &Field, h: Option<&Headland>) -> Limits {
    (h.is_none() && field.spec.line_ends == LineEnds::Inside)
        .then(|| headland::inside_limits(field))
}

/// With a headland and a turn radius, each run's ends pulled back along its line so that a
/// turn reaching `reach` beyond them stays inside `stay` (the intervals of the line inside
/// the headland's first pass).
fn leave_room(out: &mut Vec<Run>, stay: &[(f64, f64)], reach: f64) {
    for r in out.iter_mut() {
        let (s, e) = (r.start(), r.end());
        let hi = stay
            .iter()
            .find(|&&(a, b)| a <= e && e <= b)
            .map_or(e, |&(_, b)| b - reach);
        let lo = stay
            .iter()
            .find(|&&(a, b)| a <= s && s <= b)
            .map_or(s, |&(a, _)| a + reach);
        r.spray = intersect(&r.spray, &[(lo.max(s), hi.min(e))]);
        r.spray.retain(|(a, b)| b - a > 1e-6);
    }
    out.retain(|r| !r.spray.is_empty());
}

impl<'a> Area<'a> {
    /// The whole field: its outline and holes (with `line_ends = "inside"`, its `limits`).
    fn whole(field: &'a Field, limits: &'a Limits) -> Self {
        let holes: Vec<&[P2]> = field.holes.iter().map(Vec::as_slice).collect();
        let mut rings = vec![field.outer.as_slice()];
        rings.extend(holes.iter().copied());
        Area {
            rings,
            holes,
            extent: vec![field.outer.as_slice()],
            stay: None,
            demand: limits.as_ref().map(|(cover, fly)| Demand {
                cover: headland::rings(cover),
                fly: headland::rings(fly),
            }),
        }
    }

    /// The area of `field` the swaths cover: the interior the headland `h` leaves, or
    /// without one the whole field.
    fn of(field: &'a Field, h: Option<&'a Headland>, limits: &'a Limits) -> Self {
        match h {
            Some(h) => Area::interior(h, field.spec.line_ends == LineEnds::Inside),
            None => Area::whole(field, limits),
        }
    }

    /// The interior a headland leaves, the vehicle inside the headland's first pass (with
    /// `inside`, the swaths ending where the rings' spray is reached).
    fn interior(h: &'a Headland, inside: bool) -> Self {
        Area {
            demand: inside.then(|| Demand {
                cover: headland::rings(&h.unsprayed),
                fly: headland::rings(&h.flyable),
            }),
            rings: headland::rings(&h.inner),
            holes: h
                .inner
                .iter()
                .flat_map(|r| r.holes.iter().map(Vec::as_slice))
                .collect(),
            extent: h.inner.iter().map(|r| r.outer.as_slice()).collect(),
            stay: Some(headland::rings(&h.flyable)),
        }
    }
}

/// `a` within the intervals of `keep` (both sorted, disjoint).
fn intersect(a: &[(f64, f64)], keep: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for &(s, e) in a {
        for &(ks, ke) in keep {
            let (lo, hi) = (s.max(ks), e.min(ke));
            if hi > lo {
                out.push((lo, hi));
            }
        }
    }
    out
}

/// The runs of every sweep line of `field` in `frame` (module docs).
pub fn runs(field: &Field, frame: &Frame) -> Vec<Vec<Run>> {
    let lim = limits(field, None);
    runs_in(field, frame, &Area::whole(field, &lim))
}

/// The runs of every sweep line over `area` of `field` in `frame`.
fn runs_in(field: &Field, frame: &Frame, area: &Area) -> Vec<Vec<Run>> {
    let s = &field.spec;
    let (w, spacing) = (s.swath_m, s.spacing_m());
    let reach = headland::turn_reach(s.turn_radius_m, spacing);
    let (vmin, vmax) = area
        .extent
        .iter()
        .flat_map(|r| r.iter())
        .map(|p| frame.to_uv(*p)[1])
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !vmin.is_finite() {
        return Vec::new();
    }
    let height = vmax - vmin;
    let n = if height <= w {
        1
    } else {
        ((height - w) / spacing).ceil() as usize + 1
    };
    // With `line_ends = "inside"` the lines are spread evenly, the outermost strips
    // reaching the extent's edges (no thin last swath, nothing past the edge); else
    // `spacing` apart, the span centred.
    let spacing = if s.line_ends == LineEnds::Inside && n > 1 {
        (height - w) / (n - 1) as f64
    } else {
        spacing
    };
    let span = (n - 1) as f64 * spacing + w;
    let first = vmin + (height - span) / 2.0 + w / 2.0;
    let (polys, holes) = (&area.rings, &area.holes);
    let outline: [&[P2]; 1] = [&field.outer];
    (0..n)
        .map(|k| {
            let c = first + k as f64 * spacing;
            // The strip's extent: the sprayable area met by sub-lines across the strip
            // (any of them, or the line's own: `line_ends`).
            let sub = |t: f64| {
                let cv = c + t * w / 2.0;
                subtract(
                    &line_inside(polys, frame, cv),
                    &line_cutouts(field, frame, cv),
                )
            };
            let across = [-0.999, -0.75, -0.5, -0.25, 0.0, 0.25, 0.5, 0.75, 0.999];
            let strip = match (s.line_ends, &area.demand) {
                (LineEnds::Centre, _) => sub(0.0),
                (LineEnds::Inside, Some(d)) => {
                    inside_ends(polys, &d.cover, &d.fly, frame, c, w, spacing)
                }
                _ => union(across.iter().flat_map(|&t| sub(t)).collect()),
            };
            // Not over the holes or cut-outs the line itself crosses (with `"inside"` the
            // footprint's own limit already keeps half a swath from them; the interior's
            // holes, wider than that, would cut a line that passes a pond's ring).
            let mut spray = if area.demand.is_some() {
                strip
            } else {
                let mut off = line_inside(holes, frame, c);
                off.extend(line_cutouts(field, frame, c));
                subtract(&strip, &union(off))
            };
            // With a headland, the vehicle stays inside its first pass; with a turn radius
            // too, a band a spacing wide about the line.
            let stay = area.stay.as_ref().map(|r| {
                let mut keep = line_inside(r, frame, c);
                if reach > 0.0 {
                    for dv in [-0.5 * spacing, 0.5 * spacing] {
                        keep = intersect(&keep, &line_inside(r, frame, c + dv));
                    }
                }
                keep
            });
            if let Some(keep) = &stay {
                spray = intersect(&spray, keep);
            }
            spray.retain(|(a, b)| b - a > 1e-6);
            // With a headland, gaps are flown only where the line stays inside the outline.
            let in_outline = stay.as_ref().map(|_| line_inside(&outline, frame, c));
            // Runs: intervals joined across a gap of at most two swaths, or across a hole or
            // a cut-out inside the outline (flown over, or around, with the sprayer off);
            // a longer gap outside the outline (a concavity) starts another run.
            let mut out: Vec<Run> = Vec::new();
            for iv in spray {
                let join = out.last().is_some_and(|r| {
                    let gap = (r.end(), iv.0);
                    match &in_outline {
                        Some(ins) => ins.iter().any(|&(a, b)| a <= gap.0 && gap.1 <= b),
                        None => {
                            let middle = frame.to_xy(0.5 * (gap.0 + gap.1), c);
                            gap.1 - gap.0 <= 2.0 * w || inside(middle, &field.outer)
                        }
                    }
                });
                match out.last_mut() {
                    Some(r) if join => r.spray.push(iv),
                    _ => out.push(Run {
                        v: c,
                        spray: vec![iv],
                        line: k,
                        frame: *frame,
                    }),
                }
            }
            if let (Some(keep), true) = (&stay, reach > 0.0) {
                leave_room(&mut out, keep, reach);
            }
            out
        })
        .collect()
}

/// The spray intervals of the line `v = c` (in `frame`) with `line_ends = "inside"`: the
/// sprayer's footprint (a disc `w` across, swept along the line) reaches every point of
/// `cover` (within `polys`) in the line's band (half a `spacing` either side), and the line
/// is sprayed only inside `fly`. A point `y` across the line and `x` beyond a spray end is
/// under the footprint while `x² + y² <= (w/2)²`, so that an end stops short of the edge
/// of `cover` by `sqrt((w/2)² - y²)` at the band's probe `y`, and the ends of neighbouring
/// lines close the gap between them.
fn inside_ends(
    polys: &[&[P2]],
    cover: &[&[P2]],
    fly: &[&[P2]],
    frame: &Frame,
    c: f64,
    w: f64,
    spacing: f64,
) -> Vec<(f64, f64)> {
    const PROBES: usize = 9;
    // Half the shortest stretch sprayed, metres.
    const MIN_SPRAY_M: f64 = 0.5;
    let r = w / 2.0;
    let mut need = Vec::new();
    for k in 0..PROBES {
        let y = spacing * (k as f64 / (PROBES - 1) as f64 - 0.5);
        let reach = (r * r - y * y).max(0.0).sqrt();
        let there = intersect(
            &line_inside(cover, frame, c + y),
            &line_inside(polys, frame, c + y),
        );
        for (a, b) in there {
            // A piece shorter than the footprint is reached from its middle.
            let m = 0.5 * (a + b);
            need.push((
                (a + reach).min(m - MIN_SPRAY_M),
                (b - reach).max(m + MIN_SPRAY_M),
            ));
        }
    }
    intersect(&union(need), &line_inside(fly, frame, c))
}

/// The cells of the boustrophedon decomposition: runs of consecutive lines that overlap one
/// to one, each cell its runs line by line.
pub fn cells(lines: &[Vec<Run>]) -> Vec<Vec<Run>> {
    let overlaps = |a: &Run, b: &Run| a.start() < b.end() && b.start() < a.end();
    let mut cells: Vec<Vec<Run>> = Vec::new();
    // For each run of the previous line, the cell it ends (if still open).
    let mut open: Vec<Option<usize>> = Vec::new();
    let mut prev: &[Run] = &[];
    for line in lines {
        let mut next_open = vec![None; line.len()];
        for (j, r) in line.iter().enumerate() {
            let ups: Vec<usize> = (0..prev.len()).filter(|&i| overlaps(&prev[i], r)).collect();
            let linked = match ups.as_slice() {
                [i] => {
                    let downs = line.iter().filter(|q| overlaps(&prev[*i], q)).count();
                    (downs == 1).then_some(open[*i]).flatten()
                }
                _ => None,
            };
            let cell = match linked {
                Some(c) => {
                    cells[c].push(r.clone());
                    c
                }
                None => {
                    cells.push(vec![r.clone()]);
                    cells.len() - 1
                }
            };
            next_open[j] = Some(cell);
        }
        open = next_open;
        prev = line;
    }
    cells
}

fn dist(a: P2, b: P2) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// The swaths of `cells` flown back and forth, cells nearest first from `from`: each cell
/// entered at whichever of its four corners is nearest.
pub fn order_cells(cells: &[Vec<Run>], from: P2) -> Vec<Swath> {
    let mut left: Vec<usize> = (0..cells.len()).collect();
    let mut at = from;
    let mut out = Vec::new();
    while !left.is_empty() {
        // (distance, position in `left`, from the last line, reversed first).
        let mut best = (f64::INFINITY, 0, false, false);
        for (k, &c) in left.iter().enumerate() {
            let cell = &cells[c];
            for bottom_up in [true, false] {
                let first = if bottom_up {
                    &cell[0]
                } else {
                    &cell[cell.len() - 1]
                };
                for rev in [false, true] {
                    let start = if rev { first.end() } else { first.start() };
                    let d = dist(at, first.frame.to_xy(start, first.v));
                    if d < best.0 {
                        best = (d, k, !bottom_up, rev);
                    }
                }
            }
        }
        let c = left.remove(best.1);
        let mut runs = cells[c].clone();
        if best.2 {
            runs.reverse();
        }
        let mut rev = best.3;
        for r in runs {
            let s = Swath {
                run: r,
                reversed: rev,
                rings: Vec::new(),
            };
            at = s.ends().1;
            out.push(s);
            rev = !rev;
        }
    }
    out
}

/// Up to this many cells a pattern's cell order and entry corners are found exactly (every
/// order by dynamic programming over subsets); beyond, nearest first.
pub const EXACT_CELLS: usize = 8;

/// A cell flown one way: its swaths, where they start and end, their length.
type CellWay = (Vec<Swath>, P2, P2, f64);

/// A cell flown one of four ways: its swaths (first line first when `bottom_up`, the first
/// swath reversed when `rev`), where it starts and ends, and its length inside.
fn cell_way(cell: &[Run], bottom_up: bool, rev: bool) -> CellWay {
    let mut runs = cell.to_vec();
    if !bottom_up {
        runs.reverse();
    }
    let mut r = rev;
    let swaths: Vec<Swath> = runs
        .into_iter()
        .map(|run| {
            let s = Swath {
                run,
                reversed: r,
                rings: Vec::new(),
            };
            r = !r;
            s
        })
        .collect();
    let mut length = 0.0;
    for (i, s) in swaths.iter().enumerate() {
        length += s.length();
        if i > 0 {
            length += dist(swaths[i - 1].ends().1, s.ends().0);
        }
    }
    let start = swaths[0].ends().0;
    let end = swaths[swaths.len() - 1].ends().1;
    (swaths, start, end, length)
}

/// The swaths of `cells` in the order and entry corners that make the way from `from`
/// through all of them shortest (straight connections): exact up to [`EXACT_CELLS`]
/// cells, else [`order_cells`].
pub fn order_cells_shortest(cells: &[Vec<Run>], from: P2) -> Vec<Swath> {
    let n = cells.len();
    if n == 0 || n > EXACT_CELLS {
        return order_cells(cells, from);
    }
    // Ways: cell c flown as way 2 * bottom_up + rev.
    let ways: Vec<Vec<CellWay>> = cells
        .iter()
        .map(|c| {
            [(true, false), (true, true), (false, false), (false, true)]
                .iter()
                .map(|&(b, r)| cell_way(c, b, r))
                .collect()
        })
        .collect();
    let states = 1usize << n;
    // best[mask][c * 4 + w]: the shortest way through `mask` ending with cell c flown way w.
    let mut best = vec![f64::INFINITY; states * n * 4];
    let mut back = vec![usize::MAX; states * n * 4];
    for (c, cw) in ways.iter().enumerate() {
        for (w, (_, st, _, len)) in cw.iter().enumerate() {
            best[(1 << c) * n * 4 + c * 4 + w] = dist(from, *st) + len;
        }
    }
    for mask in 1..states {
        for c in 0..n {
            if mask & (1 << c) == 0 {
                continue;
            }
            for w in 0..4 {
                let here = best[mask * n * 4 + c * 4 + w];
                if !here.is_finite() {
                    continue;
                }
                let end = ways[c][w].2;
                for (d, dw) in ways.iter().enumerate() {
                    if mask & (1 << d) != 0 {
                        continue;
                    }
                    let m2 = mask | (1 << d);
                    for (v, (_, st, _, len)) in dw.iter().enumerate() {
                        let cand = here + dist(end, *st) + len;
                        let k = m2 * n * 4 + d * 4 + v;
                        if cand < best[k] - 1e-9 {
                            best[k] = cand;
                            back[k] = c * 4 + w;
                        }
                    }
                }
            }
        }
    }
    let full = states - 1;
    let mut last = (0..n * 4)
        .min_by(|&a, &b| best[full * n * 4 + a].total_cmp(&best[full * n * 4 + b]))
        .unwrap_or(0);
    let mut mask = full;
    let mut chain = Vec::with_capacity(n);
    loop {
        chain.push(last);
        let prev = back[mask * n * 4 + last];
        mask &= !(1 << (last / 4));
        if prev == usize::MAX || mask == 0 {
            break;
        }
        last = prev;
    }
    chain.reverse();
    chain
        .into_iter()
        .flat_map(|k| ways[k / 4][k % 4].0.clone())
        .collect()
}

/// The pattern of `field` in direction `heading_deg`, entered nearest `from`.
pub fn pattern_at(field: &Field, heading_deg: f64, from: P2) -> Pattern {
    let h = headland::headland(field);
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
    let h = headland::headland(field);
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
        || headland::polygon(&field.outer, &field.holes),
        |h| headland::multi(&h.inner),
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
            let own = headland::clip(&strips, &covered);
            let Some(entry) = own.first().map(|r| r.outer[0]) else {
                mixed.push(cell);
                continue;
            };
            let sub = Area {
                rings: headland::rings(&own),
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

/// The router of a pattern's flyable area, or `None` without a headland.
pub fn router(p: &Pattern) -> Option<Router> {
    (!p.flyable.is_empty()).then(|| Router::new(&p.flyable))
}

/// The horizontal way from `a` to `b` (its points after `a`, `b` last) around every disc
/// `(centre, radius)` the straight segment would enter: an arc at the radius, on the side of
/// the disc the segment passes (chords of 10 degrees: within 0.4 % of the radius inside it).
pub fn detour(a: P2, b: P2, discs: &[(P2, f64)]) -> Vec<P2> {
    let d = [b[0] - a[0], b[1] - a[1]];
    let len = d[0].hypot(d[1]);
    if len <= 0.0 {
        return vec![b];
    }
    let t = [d[0] / len, d[1] / len];
    let n = [-t[1], t[0]];
    // Discs the segment enters, by where along it.
    let mut hit: Vec<(f64, P2, f64)> = discs
        .iter()
        .filter_map(|&(c, r)| {
            let rel = [c[0] - a[0], c[1] - a[1]];
            let along = rel[0] * t[0] + rel[1] * t[1];
            let off = rel[0] * n[0] + rel[1] * n[1];
            (off.abs() < r && along > -r && along < len + r).then_some((along, c, r))
        })
        .collect();
    hit.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut out = Vec::new();
    for (along, c, rr) in hit {
        let off = (c[0] - a[0]) * n[0] + (c[1] - a[1]) * n[1];
        let h = (rr * rr - off * off).sqrt();
        // A segment that starts or ends on the circle (a swath piece ends there) enters it
        // at its end.
        let (u_in, u_out) = ((along - h).max(0.0), (along + h).min(len));
        // Angles of the entry and exit points around the centre, in the (t, n) frame.
        let ang = |u: f64| -> f64 {
            let rel = [u - along, -off];
            rel[1].atan2(rel[0])
        };
        let (th0, th1) = (ang(u_in), ang(u_out));
        // Around the side the line passes (the line lies at -off from the centre).
        let side = if off > 0.0 { -1.0 } else { 1.0 };
        let mut sweep = th1 - th0;
        if side > 0.0 && sweep < 0.0 {
            sweep += std::f64::consts::TAU;
        }
        if side < 0.0 && sweep > 0.0 {
            sweep -= std::f64::consts::TAU;
        }
        let steps = ((sweep.abs() / 10f64.to_radians()).ceil() as usize).max(1);
        for k in 0..=steps {
            let th = th0 + sweep * k as f64 / steps as f64;
            let (cu, cn) = (along + rr * th.cos(), off + rr * th.sin());
            out.push([a[0] + cu * t[0] + cn * n[0], a[1] + cu * t[1] + cn * n[1]]);
        }
    }
    out.push(b);
    out
}

/// A turn of radius at least `r` from `e`, heading along the unit vector `t`, to `s`, where
/// the next swath leaves heading `-t`: its horizontal points after `e`, `s` last (module
/// docs of `FieldSpec::turn_radius_m`). With `r = 0`, the straight segment.
pub fn turn(e: P2, t: P2, s: P2, r: f64) -> Vec<P2> {
    if r <= 0.0 {
        return vec![s];
    }
    let n0 = [-t[1], t[0]];
    let rel = [s[0] - e[0], s[1] - e[1]];
    let along = rel[0] * t[0] + rel[1] * t[1];
    let off = rel[0] * n0[0] + rel[1] * n0[1];
    let side = if off < 0.0 { -1.0 } else { 1.0 };
    let n = [n0[0] * side, n0[1] * side];
    let d = off.abs();
    let at = |x: f64, y: f64| -> P2 { [e[0] + x * t[0] + y * n[0], e[1] + x * t[1] + y * n[1]] };
    // Both swath ends reach the apex line.
    let a = along.max(0.0);
    let mut out: Vec<P2> = Vec::new();
    if a > 0.0 {
        out.push(at(a, 0.0));
    }
    // An arc around `c` from angle `from` to `to` (radians, signed sweep), its points after
    // the first, in chords of at most 10 degrees.
    let arc = |c: [f64; 2], from: f64, to: f64, out: &mut Vec<P2>| {
        let steps = (((to - from).abs() / 10f64.to_radians()).ceil() as usize).max(1);
        for k in 1..=steps {
            let th = from + (to - from) * k as f64 / steps as f64;
            out.push(at(c[0] + r * th.cos(), c[1] + r * th.sin()));
        }
    };
    use std::f64::consts::{FRAC_PI_2, PI, TAU};
    if d >= 2.0 * r {
        // U-turn: a quarter circle, straight across, a quarter circle.
        arc([a, r], -FRAC_PI_2, 0.0, &mut out);
        arc([a, d - r], 0.0, FRAC_PI_2, &mut out);
    } else {
        // Bulb: away from the next swath, round a circle tangent to both, back in.
        let (c1, c3) = ([a, -r], [a, d + r]);
        let x = (4.0 * r * r - (d / 2.0 + r).powi(2)).max(0.0).sqrt();
        let c2 = [a + x, d / 2.0];
        let t1 = [(c1[0] + c2[0]) / 2.0, (c1[1] + c2[1]) / 2.0];
        let t2 = [(c3[0] + c2[0]) / 2.0, (c3[1] + c2[1]) / 2.0];
        let th1 = (t1[1] - c1[1]).atan2(t1[0] - c1[0]);
        arc(c1, FRAC_PI_2, th1, &mut out);
        let th2s = th1 + PI;
        let mut th2e = (t2[1] - c2[1]).atan2(t2[0] - c2[0]);
        while th2e <= th2s {
            th2e += TAU;
        }
        arc(c2, th2s, th2e, &mut out);
        let mut th3s = th2e + PI;
        while th3s > -FRAC_PI_2 + TAU {
            th3s -= TAU;
        }
        while th3s < -FRAC_PI_2 {
            th3s += TAU;
        }
        arc(c3, th3s, -FRAC_PI_2, &mut out);
    }
    if a > along + 1e-9 {
        out.push(s);
    } else if let Some(last) = out.last_mut() {
        *last = s;
    }
    out
}

/// `agl_m` above `height` along the horizontal segment `a`-`b`, within `tol` at every
/// dense sample (module docs): the points after `a` (the caller has `a` already).
pub fn follow(a: P2, b: P2, agl: f64, tol: f64, height: &dyn Fn(f64, f64) -> f64) -> Vec<Point> {
    let len = dist(a, b);
    let n = ((len / FOLLOW_STEP_M).ceil() as usize).max(1);
    let dense: Vec<Point> = (0..=n)
        .map(|i| {
            let t = i as f64 / n as f64;
            let (x, y) = (a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]));
            [x, y, height(x, y) + agl]
        })
        .collect();
    let mut out = Vec::new();
    let mut anchor = 0;
    while anchor < n {
        // The farthest end whose chord keeps every dense sample in between within tol: the
        // chord's slope (per sample) must lie in every sample's allowed interval, kept as
        // their intersection as the end moves on (linear in the samples).
        let za = dense[anchor][2];
        let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
        let mut end = anchor + 1;
        while end < n {
            let k = (end - anchor) as f64;
            lo = lo.max((dense[end][2] - tol - za) / k);
            hi = hi.min((dense[end][2] + tol - za) / k);
            let next = end + 1;
            let slope = (dense[next][2] - za) / (next - anchor) as f64;
            if slope < lo || slope > hi {
                break;
            }
            end = next;
        }
        out.push(dense[end]);
        anchor = end;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::field::{cross, self_crossing, signed_area, FieldSpec};

    fn spec() -> FieldSpec {
        crate::world::field::fixtures::spec()
    }

    fn field(outer: Vec<P2>) -> Field {
        Field {
            spec: spec(),
            outer,
            holes: Vec::new(),
            cutouts: Vec::new(),
        }
    }

    #[test]
    fn polygon_basics() {
        let sq = vec![[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]];
        assert_eq!(signed_area(&sq), 100.0);
        assert!(inside([5.0, 5.0], &sq) && !inside([15.0, 5.0], &sq));
        assert_eq!(self_crossing(&sq), None);
        let bow = vec![[0.0, 0.0], [10.0, 10.0], [10.0, 0.0], [0.0, 10.0]];
        assert!(self_crossing(&bow).is_some());
    }

    #[test]
    fn a_row_answers_as_the_point_test() {
        // A jagged outline (every other vertex out, some on the rows), a hole, a cut-out.
        let n = 200;
        let mut f = field(
            (0..n)
                .map(|k| {
                    let a = std::f64::consts::TAU * k as f64 / n as f64;
                    let r = if k % 2 == 1 { 60.0 } else { 50.0 };
                    [(100.0 + r * a.cos()).round(), (100.0 + r * a.sin()).round()]
                })
                .collect(),
        );
        f.holes.push(vec![
            [90.0, 90.0],
            [110.0, 90.0],
            [110.0, 110.0],
            [90.0, 110.0],
        ]);
        f.cutouts.push(([70.0, 100.0], 8.0));
        for j in 0..=80 {
            let y = 40.0 + 1.5 * j as f64;
            let row = f.row(y);
            for i in 0..=160 {
                let x = 38.0 + 0.77 * i as f64;
                assert_eq!(f.sprayable_on(&row, x), f.sprayable([x, y]), "({x}, {y})");
            }
        }
    }

    #[test]
    fn a_rectangle_is_one_cell_of_evenly_spaced_swaths() {
        // 200 m along x, 95 m across: swaths heading east (90 degrees).
        let f = field(vec![[0.0, 0.0], [200.0, 0.0], [200.0, 95.0], [0.0, 95.0]]);
        let p = pattern_at(&f, 90.0, [0.0, 0.0]);
        assert_eq!(p.cells, 1);
        // ceil((95 - 10) / 9) + 1 = 11 lines, 9 m apart.
        assert_eq!(p.swaths.len(), 11);
        for w in p.swaths.windows(2) {
            assert!(((w[1].run.v - w[0].run.v).abs() - 9.0).abs() < 1e-9);
            assert_ne!(w[0].reversed, w[1].reversed, "back and forth");
        }
        // Each swath spans the field along.
        for s in &p.swaths {
            assert!((s.length() - 200.0).abs() < 1e-6, "{}", s.length());
        }
        // Auto picks the long direction: fewer turns.
        let a = pattern(&f, [0.0, 0.0]);
        assert_eq!(a.turns, 10);
        assert!((a.heading_deg - 90.0).abs() < 1e-9 || (a.heading_deg - 270.0).abs() < 1e-9);
    }

    #[test]
    fn a_hole_or_an_obstacle_stops_the_spray_not_the_swath() {
        let mut f = field(vec![[0.0, 0.0], [300.0, 0.0], [300.0, 100.0], [0.0, 100.0]]);
        f.cutouts.push(([150.0, 50.0], 20.0));
        let p = pattern_at(&f, 90.0, [0.0, 0.0]);
        // No spray interval enters the cut-out; the lines through it spray on both sides.
        for s in &p.swaths {
            for (x, y) in s.spray_pieces() {
                for t in 0..=100 {
                    let t = t as f64 / 100.0;
                    let q = [x[0] + t * (y[0] - x[0]), x[1] + t * (y[1] - x[1])];
                    assert!(dist(q, [150.0, 50.0]) >= 20.0 - 1e-6, "{q:?}");
                }
            }
        }
        assert_eq!(p.cells, 1, "flown around, not split");
        assert!(p.swaths.iter().any(|s| s.run.spray.len() == 2));
        // The way around: on the circle (within its chords' sagitta), never inside it.
        let around = detour([100.0, 55.0], [200.0, 55.0], &f.cutouts);
        assert_eq!(*around.last().unwrap(), [200.0, 55.0]);
        let mut prev = [100.0, 55.0];
        for q in &around {
            for k in 0..=20 {
                let t = k as f64 / 20.0;
                let m = [
                    prev[0] + t * (q[0] - prev[0]),
                    prev[1] + t * (q[1] - prev[1]),
                ];
                assert!(dist(m, [150.0, 50.0]) >= 20.0 * 0.996, "{m:?}");
            }
            prev = *q;
        }
        // A hole: the sprayer is off over it, the swath flies on across it.
        let mut g = field(vec![[0.0, 0.0], [300.0, 0.0], [300.0, 100.0], [0.0, 100.0]]);
        g.holes.push(vec![
            [140.0, 40.0],
            [195.0, 40.0],
            [195.0, 60.0],
            [140.0, 60.0],
        ]);
        let q = pattern_at(&g, 90.0, [0.0, 0.0]);
        assert_eq!(q.cells, 1, "a hole is crossed");
        assert!(q.swaths.iter().any(|s| s.run.spray.len() == 2));
        // A notch wider than two swaths outside the outline starts cells of their own.
        let u = field(crate::world::field::fixtures::u_outline());
        assert_eq!(pattern_at(&u, 90.0, [0.0, 0.0]).cells, 3);
    }

    #[test]
    fn a_headland_ring_round_a_hole_is_flown_from_a_swath_that_crosses_it() {
        let mut g = field(vec![[0.0, 0.0], [300.0, 0.0], [300.0, 120.0], [0.0, 120.0]]);
        g.holes.push(vec![
            [140.0, 40.0],
            [195.0, 40.0],
            [195.0, 80.0],
            [140.0, 80.0],
        ]);
        g.spec.headland_passes = 1;
        let p = pattern_at(&g, 90.0, [0.0, 0.0]);
        // The outline's ring first; the hole's from the first swath that crosses it.
        assert_eq!((p.loops.len(), p.rings()), (1, 2));
        let (k, s) = p
            .swaths
            .iter()
            .enumerate()
            .find(|(_, s)| !s.rings.is_empty())
            .expect("a swath flies the hole's ring");
        assert!(
            p.swaths[..k].iter().all(|s| s.run.spray.len() == 1),
            "the first"
        );
        assert_eq!(s.run.spray.len(), 2, "it crosses the hole");
        assert_eq!(p.turns, p.loops.len() + p.swaths.len() - 1 + 2);
        // Flown from the line: where the gap crosses the ring, round it and back.
        let (a, b) = gaps(&s.run).next().expect("a gap");
        let at = first_crossing(a, b, &s.rings[0]).expect("crossed");
        let round = ring_from(a, b, at, &s.rings[0]);
        assert_eq!(round.first(), round.last());
        let c = round[0];
        assert!((c[1] - a[1]).abs() < 1e-6 && c[0] > a[0].min(b[0]) && c[0] < a[0].max(b[0]));
        // The pattern's length is the rings', the swaths' and the ways between them: the
        // hole's ring adds its perimeter, no way to it and back.
        let mut want = perimeter(&p.loops[0]) + perimeter(&s.rings[0]);
        want += dist(p.loops[0][0], p.swaths[0].ends().0);
        for (i, w) in p.swaths.iter().enumerate() {
            want += w.length();
            if i > 0 {
                want += dist(p.swaths[i - 1].ends().1, w.ends().0);
            }
        }
        assert!((p.length_m - want).abs() < 1e-6, "{} {want}", p.length_m);
    }

    #[test]
    fn the_cells_of_a_u_are_swept_each_its_own_way() {
        // A U: a 400 x 60 m base and two 60 m wide arms 400 m up. One direction either
        // sweeps the arms across (many short lines) or the base across; each cell its own
        // way sweeps all three along.
        let mut u = field(vec![
            [0.0, 0.0],
            [400.0, 0.0],
            [400.0, 460.0],
            [340.0, 460.0],
            [340.0, 60.0],
            [60.0, 60.0],
            [60.0, 460.0],
            [0.0, 460.0],
        ]);
        u.spec.turn_weight_m = 30.0;
        let p = pattern(&u, [0.0, 0.0]);
        let score = |p: &Pattern| p.length_m + 30.0 * p.turns as f64;
        let single = (0..180)
            .map(|d| pattern_at(&u, d as f64, [0.0, 0.0]))
            .min_by(|a, b| score(a).total_cmp(&score(b)))
            .expect("a direction");
        assert!(
            score(&p) < score(&single) - 100.0,
            "{} against {} at {} degrees",
            score(&p),
            score(&single),
            single.heading_deg
        );
        // The arms along their length, the base along its own.
        let mut dirs: Vec<i64> = p
            .cell_headings
            .iter()
            .map(|h| (h.rem_euclid(180.0)).round() as i64)
            .collect();
        dirs.sort_unstable();
        dirs.dedup();
        assert!(dirs.len() >= 2, "{:?}", p.cell_headings);
        // The whole U covered, nothing sprayed outside it.
        let pieces: Vec<Vec<P2>> = p.spray_pieces().iter().map(|&(a, b)| vec![a, b]).collect();
        let covered = crate::mission::fields::coverage_stats(&u, &pieces).covered;
        assert!(covered > 0.999, "{covered}");
        for (a, b) in p.spray_pieces() {
            for t in [0.0, 0.5, 1.0] {
                let q = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
                assert!(
                    inside(q, &u.outer)
                        || crate::world::field::ring_distance(q, &u.outer) < u.spec.swath_m,
                    "{q:?}"
                );
            }
        }
        // A rectangle is one cell: nothing to sweep its own way.
        let r = field(vec![[0.0, 0.0], [300.0, 0.0], [300.0, 100.0], [0.0, 100.0]]);
        let q = pattern(&r, [0.0, 0.0]);
        assert!(q
            .cell_headings
            .iter()
            .all(|h| (h - q.heading_deg).abs() < 1e-6));
    }

    #[test]
    fn the_exact_cell_order_is_never_longer_than_nearest_first() {
        let u = field(crate::world::field::fixtures::u_outline());
        let from = [150.0, 250.0];
        for deg in [0.0, 30.0, 90.0, 135.0] {
            let frame = Frame::new(deg);
            let cs = cells(&runs(&u, &frame));
            let way = |sw: &[Swath]| -> f64 {
                let mut l = dist(from, sw[0].ends().0);
                for (i, s) in sw.iter().enumerate() {
                    l += s.length();
                    if i > 0 {
                        l += dist(sw[i - 1].ends().1, s.ends().0);
                    }
                }
                l
            };
            let (exact, near) = (order_cells_shortest(&cs, from), order_cells(&cs, from));
            assert_eq!(exact.len(), cs.iter().map(Vec::len).sum::<usize>());
            assert!(
                way(&exact) <= way(&near) + 1e-9,
                "{deg}: {} > {}",
                way(&exact),
                way(&near)
            );
        }
    }

    #[test]
    fn centre_line_ends_stop_where_the_line_crosses_the_edge() {
        // A parallelogram whose ends slant at 45 degrees to the swaths (heading east).
        let mut f = field(vec![
            [0.0, 0.0],
            [200.0, 0.0],
            [300.0, 100.0],
            [100.0, 100.0],
        ]);
        let cover = pattern_at(&f, 90.0, [0.0, 0.0]);
        f.spec.line_ends = LineEnds::Centre;
        let centre = pattern_at(&f, 90.0, [0.0, 0.0]);
        assert_eq!(cover.swaths.len(), centre.swaths.len());
        for (a, b) in cover.swaths.iter().zip(&centre.swaths) {
            let v = b.run.v;
            // The line y = v crosses the slanted ends at x = v and x = 200 + v.
            let (s, e) = (b.run.spray[0].0, b.run.spray[b.run.spray.len() - 1].1);
            let frame = Frame::new(centre.heading_deg);
            let (x0, x1) = (frame_x(&frame, s, v), frame_x(&frame, e, v));
            let (lo, hi) = (x0.min(x1), x0.max(x1));
            let y = frame_y(&frame, s, v);
            assert!(
                (lo - y).abs() < 1e-6 && (hi - 200.0 - y).abs() < 1e-6,
                "{lo} {hi} at {y}"
            );
            // Cover reaches half a swath further at each end (the strip's far corner),
            // where the strip lies wholly between the field's bottom and top.
            let extra = a.length() - b.length();
            if (5.0..=95.0).contains(&y) {
                assert!((extra - 10.0).abs() < 0.2, "{extra} at {y}");
            } else {
                assert!((-1e-9..=10.2).contains(&extra), "{extra} at {y}");
            }
        }
    }

    fn frame_x(frame: &Frame, u: f64, v: f64) -> f64 {
        frame.to_xy(u, v)[0]
    }

    fn frame_y(frame: &Frame, u: f64, v: f64) -> f64 {
        frame.to_xy(u, v)[1]
    }

    /// The radius of the circle through three points (infinite when they are in line).
    fn circumradius(a: P2, b: P2, c: P2) -> f64 {
        let (ab, bc, ca) = (dist(a, b), dist(b, c), dist(c, a));
        let area2 = cross(a, b, c).abs();
        if area2 < 1e-12 {
            f64::INFINITY
        } else {
            ab * bc * ca / (2.0 * area2)
        }
    }

    #[test]
    fn turns_keep_their_radius_and_join_the_swaths() {
        // Swaths heading east; the next one 10.8 m (bulb) or 40 m (U-turn) north, its start
        // 7 m short of or 12 m past this one's end.
        for (d, shift) in [
            (10.8, -7.0),
            (10.8, 12.0),
            (40.0, 0.0),
            (40.0, 5.0),
            (-25.0, 3.0),
        ] {
            let e = [100.0, 50.0];
            let s = [100.0 + shift, 50.0 + d];
            let r = 15.0;
            let pts = turn(e, [1.0, 0.0], s, r);
            let mut all = vec![[e[0] - 1.0, e[1]], e];
            all.extend(pts.iter().copied());
            all.push([s[0] - 1.0, s[1]]);
            assert_eq!(*pts.last().unwrap(), s);
            for w in all.windows(3) {
                let rad = circumradius(w[0], w[1], w[2]);
                assert!(
                    rad >= r * 0.99,
                    "radius {rad} at {w:?} (d {d}, shift {shift})"
                );
            }
            // Never closer to the swath's side than the turn needs: the apex beyond both ends.
            let apex = pts.iter().map(|p| p[0]).fold(f64::NEG_INFINITY, f64::max);
            assert!(apex >= e[0].max(s[0]) + r * 0.99, "{apex}");
        }
        assert_eq!(
            turn([0.0, 0.0], [1.0, 0.0], [0.0, 10.0], 0.0),
            vec![[0.0, 10.0]]
        );
    }

    #[test]
    fn following_keeps_the_band_at_every_sample() {
        let h = |x: f64, y: f64| 20.0 * (x / 50.0).sin() + 0.1 * y;
        let pts = follow([0.0, 0.0], [400.0, 30.0], 5.0, 0.5, &h);
        let mut prev = [0.0, 0.0, h(0.0, 0.0) + 5.0];
        for p in &pts {
            for k in 0..=40 {
                let t = k as f64 / 40.0;
                let q = [
                    prev[0] + t * (p[0] - prev[0]),
                    prev[1] + t * (p[1] - prev[1]),
                    prev[2] + t * (p[2] - prev[2]),
                ];
                let agl = q[2] - h(q[0], q[1]);
                assert!((agl - 5.0).abs() <= 0.5 + 0.01, "{agl} at {q:?}");
            }
            prev = *p;
        }
        // Far fewer points than dense samples on gentle stretches.
        assert!(pts.len() < 200, "{}", pts.len());
        let flat = follow([0.0, 0.0], [400.0, 0.0], 5.0, 0.5, &|_, _| 10.0);
        assert_eq!(flat, vec![[400.0, 0.0, 15.0]]);
    }
}
