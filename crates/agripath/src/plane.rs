//! Geometry in the horizontal plane, at the bottom of the layers: points, polygons and
//! their tests, a sweep direction's frame and the intervals a line runs inside polygons,
//! and regions (polygons with holes) to and from the `geo` crate's polygons, whose buffer
//! and boolean operations the coverage wing uses (docs/coverage.md). Local metres.

use geo::{Area, BooleanOps, Coord, LineString, MultiPolygon, Polygon};

/// A 2D point, metres.
pub type P2 = [f64; 2];

/// The corners of the box around `poly`: lowest x and y, highest x and y.
pub fn bounds(poly: &[P2]) -> (P2, P2) {
    poly.iter().fold(
        ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]),
        |(lo, hi), p| {
            (
                [lo[0].min(p[0]), lo[1].min(p[1])],
                [hi[0].max(p[0]), hi[1].max(p[1])],
            )
        },
    )
}

/// The distance between two points.
pub fn dist(a: P2, b: P2) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// Distance from `p` to the segment `a`-`b`.
pub fn segment_distance(p: P2, a: P2, b: P2) -> f64 {
    let ab = [b[0] - a[0], b[1] - a[1]];
    let l2 = ab[0] * ab[0] + ab[1] * ab[1];
    let t = if l2 > 0.0 {
        (((p[0] - a[0]) * ab[0] + (p[1] - a[1]) * ab[1]) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p[0] - a[0] - t * ab[0]).hypot(p[1] - a[1] - t * ab[1])
}

/// Distance from `p` to the edges of the closed ring `ring`.
pub fn ring_distance(p: P2, ring: &[P2]) -> f64 {
    let n = ring.len();
    (0..n)
        .map(|i| segment_distance(p, ring[i], ring[(i + 1) % n]))
        .fold(f64::INFINITY, f64::min)
}

/// Whether `p` lies inside `poly` (even-odd rule).
pub fn inside(p: P2, poly: &[P2]) -> bool {
    let mut c = false;
    let n = poly.len();
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1]);
            if p[0] < x {
                c = !c;
            }
        }
    }
    c
}

/// Signed area of `poly` (shoelace), m².
pub fn signed_area(poly: &[P2]) -> f64 {
    let n = poly.len();
    (0..n)
        .map(|i| {
            let (a, b) = (poly[i], poly[(i + 1) % n]);
            a[0] * b[1] - b[0] * a[1]
        })
        .sum::<f64>()
        / 2.0
}
/// The z component of `(a - o) x (b - o)`: positive when `o`, `a`, `b` turn left.
pub fn cross(o: P2, a: P2, b: P2) -> f64 {
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
}
/// Whether segments `a`-`b` and `c`-`d` cross or touch.
pub fn segments_meet(a: P2, b: P2, c: P2, d: P2) -> bool {
    let (d1, d2) = (cross(c, d, a), cross(c, d, b));
    let (d3, d4) = (cross(a, b, c), cross(a, b, d));
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    let on = |p: P2, q: P2, r: P2| {
        cross(p, q, r).abs() <= 1e-12
            && r[0] >= p[0].min(q[0])
            && r[0] <= p[0].max(q[0])
            && r[1] >= p[1].min(q[1])
            && r[1] <= p[1].max(q[1])
    };
    on(c, d, a) || on(c, d, b) || on(a, b, c) || on(a, b, d)
}

/// The first two edges of `poly` that cross (not neighbours), if any.
pub fn self_crossing(poly: &[P2]) -> Option<(usize, usize)> {
    let n = poly.len();
    for i in 0..n {
        for j in i + 1..n {
            if j == i + 1 || (i == 0 && j == n - 1) {
                continue;
            }
            let (a, b) = (poly[i], poly[(i + 1) % n]);
            let (c, d) = (poly[j], poly[(j + 1) % n]);
            if segments_meet(a, b, c, d) {
                return Some((i, j));
            }
        }
    }
    None
}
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
pub fn line_inside(polys: &[&[P2]], frame: &Frame, c: f64) -> Vec<(f64, f64)> {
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
pub fn subtract(a: &[(f64, f64)], cut: &[(f64, f64)]) -> Vec<(f64, f64)> {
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
pub fn union(mut a: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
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

/// `a` within the intervals of `keep` (both sorted, disjoint).
pub fn intersect(a: &[(f64, f64)], keep: &[(f64, f64)]) -> Vec<(f64, f64)> {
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
/// Pieces of an offset smaller than this are dropped, m².
const MIN_AREA_M2: f64 = 1.0;

/// A polygon with holes, local metres (rings open: the first point not repeated).
#[derive(Debug, Clone, PartialEq)]
pub struct Region {
    /// The outline.
    pub outer: Vec<P2>,
    /// Holes.
    pub holes: Vec<Vec<P2>>,
}

impl Region {
    /// Every ring, the outline first.
    pub fn rings(&self) -> impl Iterator<Item = &[P2]> {
        std::iter::once(self.outer.as_slice()).chain(self.holes.iter().map(Vec::as_slice))
    }
}

/// Every ring of `regions`, for the even-odd rule.
pub fn rings(regions: &[Region]) -> Vec<&[P2]> {
    regions.iter().flat_map(Region::rings).collect()
}

/// The `geo` line string of an open ring (not closed: `geo`'s polygons close it).
pub fn ring_of(pts: &[P2]) -> LineString<f64> {
    LineString::from(
        pts.iter()
            .map(|p| Coord { x: p[0], y: p[1] })
            .collect::<Vec<_>>(),
    )
}

/// An open ring of a `geo` line string (its closing point dropped).
pub fn open(ls: &LineString<f64>) -> Vec<P2> {
    let mut v: Vec<P2> = ls.0.iter().map(|c| [c.x, c.y]).collect();
    if v.len() > 1 && v.first() == v.last() {
        v.pop();
    }
    v
}

/// The regions of a `geo` multipolygon, pieces under `MIN_AREA_M2` dropped.
pub fn regions(mp: &MultiPolygon<f64>) -> Vec<Region> {
    mp.0.iter()
        .filter(|p| p.unsigned_area() >= MIN_AREA_M2)
        .map(|p| Region {
            outer: open(p.exterior()),
            holes: p
                .interiors()
                .iter()
                .map(open)
                .filter(|h| h.len() >= 3)
                .collect(),
        })
        .filter(|r| r.outer.len() >= 3)
        .collect()
}

/// A polygon around the disc `(centre, radius)`: its 36 edges touch the circle from outside.
pub fn disc(c: P2, r: f64) -> Polygon<f64> {
    let n = 36;
    let reach = r / (std::f64::consts::PI / n as f64).cos();
    let pts: Vec<P2> = (0..n)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            [c[0] + reach * a.cos(), c[1] + reach * a.sin()]
        })
        .collect();
    Polygon::new(ring_of(&pts), Vec::new())
}
/// The polygon of an outline and its holes.
pub fn polygon(outer: &[P2], holes: &[Vec<P2>]) -> MultiPolygon<f64> {
    MultiPolygon(vec![Polygon::new(
        ring_of(outer),
        holes.iter().map(|h| ring_of(h)).collect(),
    )])
}

/// The polygons of `regions`.
pub fn multi(regions: &[Region]) -> MultiPolygon<f64> {
    MultiPolygon(
        regions
            .iter()
            .map(|r| {
                Polygon::new(
                    ring_of(&r.outer),
                    r.holes.iter().map(|h| ring_of(h)).collect(),
                )
            })
            .collect(),
    )
}

/// The union of the polygons `parts` (each a ring) within `area`.
pub fn clip(parts: &[Vec<P2>], area: &MultiPolygon<f64>) -> Vec<Region> {
    let mut union = MultiPolygon::<f64>(Vec::new());
    for p in parts {
        union = union.union(&Polygon::new(ring_of(p), Vec::new()));
    }
    regions(&union.intersection(area))
}
