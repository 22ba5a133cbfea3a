//! Headlands: the rings flown and sprayed around a field's edge (its outline, its holes and
//! the cut-outs round keep-outs) before its interior swaths, and the interior left to the
//! swaths (docs/coverage.md).
//!
//! With `headland_passes = p` and swath spacing `s` (`swath_m x (1 - overlap)`), the
//! sprayable area (the outline less its holes and cut-outs) is offset inwards: pass `k`
//! flies the rings at `swath_m / 2 + k s` from the edge, so the first pass's footprint
//! reaches the edge and no further; the interior swaths cover what lies more than `p s`
//! inside (the last pass's spray overlaps it as neighbouring swaths overlap). The area of
//! the first pass's rings is where the vehicle may fly: interior swaths end inside it and
//! connections are routed inside it ([`crate::mission::coverage::flying::Router`]).
//! Offsets are `geo`'s polygon buffer (round joins).

use geo::{BooleanOps, Buffer, MultiPolygon, Polygon};

use crate::plane::{disc, dist, regions, ring_of, Region, P2};
use crate::world::field::Field;

/// A field's headland (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Headland {
    /// The rings of each pass, outermost pass first; each ring open.
    pub passes: Vec<Vec<Vec<P2>>>,
    /// What the interior swaths cover.
    pub inner: Vec<Region>,
    /// What the rings leave unsprayed: the sprayable area more than `(p - 1) s + swath_m`
    /// inside (the last pass's spray reaches that far). Swaths with `line_ends =
    /// "inside"` end where their footprints have reached it.
    pub unsprayed: Vec<Region>,
    /// Where the vehicle flies: the first pass's area.
    pub flyable: Vec<Region>,
}

/// The sprayable area of `field`: its outline less its holes and cut-outs.
pub fn sprayable(field: &Field) -> MultiPolygon<f64> {
    let outline = Polygon::new(
        ring_of(&field.outer),
        field.holes.iter().map(|h| ring_of(h)).collect(),
    );
    let mut area = MultiPolygon(vec![outline]);
    for &(c, r) in &field.cutouts {
        area = area.difference(&disc(c, r));
    }
    area
}

/// The headland of `field`, or `None` without one: `headland_passes = 0`, or a field too
/// narrow for a ring (no part of it more than half a swath wide inside: [`too_narrow`]).
pub fn headland(field: &Field) -> Option<Headland> {
    let s = &field.spec;
    if s.headland_passes == 0 {
        return None;
    }
    let area = sprayable(field);
    let (w, sp) = (s.swath_m, s.spacing_m());
    let flyable = regions(&area.buffer(-w / 2.0));
    if flyable.is_empty() {
        return None;
    }
    let passes: Vec<Vec<Vec<P2>>> = (0..s.headland_passes)
        .map(|k| {
            regions(&area.buffer(-(w / 2.0 + k as f64 * sp)))
                .iter()
                .flat_map(|r| r.rings().map(<[P2]>::to_vec).collect::<Vec<_>>())
                .collect()
        })
        .collect();
    let inner = regions(&area.buffer(-(s.headland_passes as f64 * sp)));
    let unsprayed = regions(&area.buffer(-((s.headland_passes - 1) as f64 * sp + w)));
    Some(Headland {
        passes,
        inner,
        unsprayed,
        flyable,
    })
}

/// Whether `field` asks for a headland but is too narrow for one: nowhere more than a
/// swath wide, so that no ring fits inside it (it is then planned without one).
pub fn too_narrow(field: &Field) -> bool {
    field.spec.headland_passes > 0
        && regions(&sprayable(field).buffer(-field.spec.swath_m / 2.0)).is_empty()
}

/// Where a sprayer without a headland may be with the sprayer on and spray nothing outside
/// the field (`line_ends = "inside"`): the sprayable area and that area half a swath
/// inside.
pub fn inside_limits(field: &Field) -> (Vec<Region>, Vec<Region>) {
    let area = sprayable(field);
    let fly = regions(&area.buffer(-field.spec.swath_m / 2.0));
    (regions(&area), fly)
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
pub(super) fn perimeter(ring: &[P2]) -> f64 {
    let n = ring.len();
    (0..n).map(|i| dist(ring[i], ring[(i + 1) % n])).sum()
}

/// The headland's rings in flying order from `from`: pass by pass from the edge inwards,
/// within a pass the ring with the nearest corner next, each entered at that corner.
pub(super) fn order_loops(h: &Headland, from: P2) -> Vec<Vec<P2>> {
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
