//! Sweep lines and their runs: where each line of a sweep direction is sprayed, joined
//! across short gaps into runs (docs/coverage.md, "The pattern").

use super::rings::{self, Headland};
use crate::plane::{inside, intersect, line_inside, subtract, union, Frame, Region, P2};
use crate::world::field::{Field, LineEnds};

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
    pub(super) fn start(&self) -> f64 {
        self.spray[0].0
    }
    pub(super) fn end(&self) -> f64 {
        self.spray[self.spray.len() - 1].1
    }
}

/// What a field's sweep lines cover: the rings whose inside (even-odd) their strips spray,
/// the rings over which the line itself does not spray, the rings whose extent across the
/// lines span, and (with a headland) where the vehicle stays.
pub(super) struct Area<'a> {
    pub(super) rings: Vec<&'a [P2]>,
    pub(super) holes: Vec<&'a [P2]>,
    pub(super) extent: Vec<&'a [P2]>,
    pub(super) stay: Option<Vec<&'a [P2]>>,
    /// With `line_ends = "inside"`: what is left to spray and where the sprayer may be on.
    pub(super) demand: Option<Demand<'a>>,
}

/// What the swaths must reach with `line_ends = "inside"` ([`inside_ends`]).
#[derive(Clone)]
pub(super) struct Demand<'a> {
    /// The rings of what is left to spray.
    cover: Vec<&'a [P2]>,
    /// The rings of where the vehicle may be with the sprayer on.
    fly: Vec<&'a [P2]>,
}

/// Without a headland and with `line_ends = "inside"`, the sprayable area and where the
/// sprayer may be on ([`headland::inside_limits`]), computed once per field.
pub(super) type Limits = Option<(Vec<Region>, Vec<Region>)>;

/// The limits of `field` without the headland `h` (none with one, or other line ends).
pub(super) fn limits(field: &Field, h: Option<&Headland>) -> Limits {
    (h.is_none() && field.spec.line_ends == LineEnds::Inside).then(|| rings::inside_limits(field))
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
    pub(super) fn whole(field: &'a Field, limits: &'a Limits) -> Self {
        let holes: Vec<&[P2]> = field.holes.iter().map(Vec::as_slice).collect();
        let mut rings = vec![field.outer.as_slice()];
        rings.extend(holes.iter().copied());
        Area {
            rings,
            holes,
            extent: vec![field.outer.as_slice()],
            stay: None,
            demand: limits.as_ref().map(|(cover, fly)| Demand {
                cover: crate::plane::rings(cover),
                fly: crate::plane::rings(fly),
            }),
        }
    }

    /// The area of `field` the swaths cover: the interior the headland `h` leaves, or
    /// without one the whole field.
    pub(super) fn of(field: &'a Field, h: Option<&'a Headland>, limits: &'a Limits) -> Self {
        match h {
            Some(h) => Area::interior(h, field.spec.line_ends == LineEnds::Inside),
            None => Area::whole(field, limits),
        }
    }

    /// The interior a headland leaves, the vehicle inside the headland's first pass (with
    /// `inside`, the swaths ending where the rings' spray is reached).
    pub(super) fn interior(h: &'a Headland, inside: bool) -> Self {
        Area {
            demand: inside.then(|| Demand {
                cover: crate::plane::rings(&h.unsprayed),
                fly: crate::plane::rings(&h.flyable),
            }),
            rings: crate::plane::rings(&h.inner),
            holes: h
                .inner
                .iter()
                .flat_map(|r| r.holes.iter().map(Vec::as_slice))
                .collect(),
            extent: h.inner.iter().map(|r| r.outer.as_slice()).collect(),
            stay: Some(crate::plane::rings(&h.flyable)),
        }
    }
}

/// The runs of every sweep line of `field` in `frame` (module docs).
pub fn runs(field: &Field, frame: &Frame) -> Vec<Vec<Run>> {
    let lim = limits(field, None);
    runs_in(field, frame, &Area::whole(field, &lim))
}

/// The runs of every sweep line over `area` of `field` in `frame`.
pub(super) fn runs_in(field: &Field, frame: &Frame, area: &Area) -> Vec<Vec<Run>> {
    let s = &field.spec;
    let (w, spacing) = (s.swath_m, s.spacing_m());
    let reach = super::turns::turn_reach(s.turn_radius_m, spacing);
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
