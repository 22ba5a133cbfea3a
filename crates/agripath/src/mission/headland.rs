//! Headlands: the rings flown and sprayed around a field's edge (its outline, its holes and
//! the cut-outs round keep-outs) before its interior swaths, the interior left to the
//! swaths, and the way between two points that stays inside the field (docs/coverage.md).
//!
//! With `headland_passes = p` and swath spacing `s` (`swath_m x (1 - overlap)`), the
//! sprayable area (the outline less its holes and cut-outs) is offset inwards: pass `k`
//! flies the rings at `swath_m / 2 + k s` from the edge, so the first pass's boom reaches the
//! edge and no further; the interior swaths cover what lies more than `p s` inside (the last
//! pass's strip overlaps it as neighbouring swaths overlap). The area of the first pass's
//! rings is where the vehicle may fly: interior swaths end inside it and connections are
//! routed inside it ([`Router`]). Offsets are `geo`'s polygon buffer (round joins).

use geo::{Area, BooleanOps, Buffer, Coord, LineString, MultiPolygon, Polygon, Simplify};

use crate::world::field::{cross, inside, segment_distance, Field, P2};

/// Tolerance of the router's simplified rings, metres (within it of the first pass's rings,
/// so at least `swath_m / 2 - ROUTE_TOLERANCE_M` inside the field).
pub const ROUTE_TOLERANCE_M: f64 = 0.25;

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

/// How far along the swaths beyond the later of two neighbouring swath ends, `spacing`
/// apart, a turn of radius `r` between them reaches (0 without a radius).
pub fn turn_reach(r: f64, spacing: f64) -> f64 {
    if r <= 0.0 {
        return 0.0;
    }
    [spacing, -spacing]
        .iter()
        .flat_map(|&d| crate::mission::pattern::turn([0.0, 0.0], [1.0, 0.0], [0.0, d], r))
        .map(|q| q[0])
        .fold(0.0, f64::max)
}

fn ring_of(pts: &[P2]) -> LineString<f64> {
    LineString::from(
        pts.iter()
            .map(|p| Coord { x: p[0], y: p[1] })
            .collect::<Vec<_>>(),
    )
}

fn open(ls: &LineString<f64>) -> Vec<P2> {
    let mut v: Vec<P2> = ls.0.iter().map(|c| [c.x, c.y]).collect();
    if v.len() > 1 && v.first() == v.last() {
        v.pop();
    }
    v
}

fn regions(mp: &MultiPolygon<f64>) -> Vec<Region> {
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
fn disc(c: P2, r: f64) -> Polygon<f64> {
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

/// Whether the open segment `a`-`b` crosses an edge of `ring` (touching does not count).
fn crosses(a: P2, b: P2, ring: &[P2]) -> bool {
    let n = ring.len();
    (0..n).any(|i| {
        let (c, d) = (ring[i], ring[(i + 1) % n]);
        let (d1, d2) = (cross(c, d, a), cross(c, d, b));
        let (d3, d4) = (cross(a, b, c), cross(a, b, d));
        let eps = 1e-9 * (1.0 + (b[0] - a[0]).abs() + (b[1] - a[1]).abs());
        ((d1 > eps && d2 < -eps) || (d1 < -eps && d2 > eps))
            && ((d3 > eps && d4 < -eps) || (d3 < -eps && d4 > eps))
    })
}

/// Shortest ways inside a region: a visibility graph over the reflex corners of its
/// simplified rings (a shortest way inside a polygon bends only there), each corner's
/// sight lines tested only when a route first needs them.
#[derive(Debug, Clone)]
pub struct Router {
    rings: Vec<Vec<P2>>,
    nodes: Vec<P2>,
    /// Per node, the distances to the nodes it sees, once a route needed them.
    sight: std::cell::RefCell<Vec<Option<std::rc::Rc<[f64]>>>>,
}

impl Router {
    /// The router of `regions` (their rings simplified by [`ROUTE_TOLERANCE_M`]).
    pub fn new(regions: &[Region]) -> Self {
        let mut rings_out = Vec::new();
        let mut nodes = Vec::new();
        for r in regions {
            for (k, ring) in r.rings().enumerate() {
                let mut ls = ring_of(ring);
                ls.close();
                let simple = open(&ls.simplify(ROUTE_TOLERANCE_M));
                if simple.len() < 3 {
                    continue;
                }
                let area = crate::world::field::signed_area(&simple);
                let n = simple.len();
                for i in 0..n {
                    let turn = cross(simple[(i + n - 1) % n], simple[i], simple[(i + 1) % n]);
                    // The outline's free side is inside it, a hole's outside.
                    let reflex = if k == 0 {
                        turn * area < 0.0
                    } else {
                        turn * area > 0.0
                    };
                    if reflex {
                        nodes.push(simple[i]);
                    }
                }
                rings_out.push(simple);
            }
        }
        let n = nodes.len();
        Router {
            rings: rings_out,
            nodes,
            sight: std::cell::RefCell::new(vec![None; n]),
        }
    }

    /// The distances from node `u` to every node it sees (`INFINITY` where not), computed
    /// the first time a route expands `u`.
    fn row(&self, u: usize) -> std::rc::Rc<[f64]> {
        if let Some(r) = &self.sight.borrow()[u] {
            return r.clone();
        }
        let a = self.nodes[u];
        let row: std::rc::Rc<[f64]> = self
            .nodes
            .iter()
            .map(|&b| {
                if a == b {
                    0.0
                } else if self.clear(a, b) {
                    (b[0] - a[0]).hypot(b[1] - a[1])
                } else {
                    f64::INFINITY
                }
            })
            .collect();
        self.sight.borrow_mut()[u] = Some(row.clone());
        row
    }

    /// Whether the straight way `a`-`b` stays inside the region.
    pub fn clear(&self, a: P2, b: P2) -> bool {
        if self.rings.iter().any(|r| crosses(a, b, r)) {
            return false;
        }
        let m = [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0];
        let inside_all = self.rings.iter().filter(|r| inside(m, r)).count() % 2 == 1;
        inside_all || self.on_edge(m)
    }

    fn on_edge(&self, p: P2) -> bool {
        self.rings.iter().any(|r| {
            let n = r.len();
            (0..n).any(|i| segment_distance(p, r[i], r[(i + 1) % n]) < 1e-6)
        })
    }

    /// The shortest way from `a` to `b` inside the region: its points after `a`, `b` last.
    /// The straight segment where it stays inside, or where no way inside is found (`a` or
    /// `b` outside the region).
    pub fn route(&self, a: P2, b: P2) -> Vec<P2> {
        if self.clear(a, b) {
            return vec![b];
        }
        let n = self.nodes.len();
        let len = |p: P2, q: P2| (q[0] - p[0]).hypot(q[1] - p[1]);
        // Dijkstra over the nodes from `a`; `b` reached from any node that sees it.
        let sight = |p: P2| -> Vec<f64> {
            self.nodes
                .iter()
                .map(|&q| {
                    if self.clear(p, q) {
                        len(p, q)
                    } else {
                        f64::INFINITY
                    }
                })
                .collect()
        };
        let (from_a, to_b) = (sight(a), sight(b));
        let mut d = from_a;
        let mut prev = vec![usize::MAX; n];
        let mut done = vec![false; n];
        loop {
            let next = (0..n)
                .filter(|&i| !done[i] && d[i].is_finite())
                .min_by(|&i, &j| d[i].total_cmp(&d[j]));
            let Some(u) = next else { break };
            done[u] = true;
            let row = self.row(u);
            for v in 0..n {
                let w = row[v];
                if !done[v] && d[u] + w < d[v] {
                    d[v] = d[u] + w;
                    prev[v] = u;
                }
            }
        }
        let last = (0..n)
            .filter(|&i| (d[i] + to_b[i]).is_finite())
            .min_by(|&i, &j| (d[i] + to_b[i]).total_cmp(&(d[j] + to_b[j])));
        let Some(mut at) = last else {
            return vec![b];
        };
        let mut way = vec![b];
        loop {
            way.push(self.nodes[at]);
            if prev[at] == usize::MAX {
                break;
            }
            at = prev[at];
        }
        way.reverse();
        way
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn field(outer: Vec<P2>, passes: u32) -> Field {
        let mut spec = crate::world::field::fixtures::spec();
        spec.headland_passes = passes;
        Field {
            spec,
            outer,
            holes: Vec::new(),
            cutouts: Vec::new(),
        }
    }

    #[test]
    fn the_passes_lie_half_a_swath_and_a_spacing_apart_inside_the_edge() {
        let f = field(
            vec![[0.0, 0.0], [200.0, 0.0], [200.0, 100.0], [0.0, 100.0]],
            2,
        );
        let h = headland(&f).unwrap();
        assert_eq!(h.passes.len(), 2);
        // Pass 0 at 5 m, pass 1 at 5 + 9 = 14 m: a rectangle's corners stay sharp inwards.
        for (k, off) in [(0, 5.0), (1, 14.0)] {
            assert_eq!(h.passes[k].len(), 1);
            for p in &h.passes[k][0] {
                let d = p[0].min(200.0 - p[0]).min(p[1]).min(100.0 - p[1]);
                assert!((d - off).abs() < 1e-6, "pass {k}: {p:?}");
            }
        }
        // The interior is 18 m inside.
        assert_eq!(h.inner.len(), 1);
        let a = crate::world::field::signed_area(&h.inner[0].outer).abs();
        assert!((a - 164.0 * 64.0).abs() < 1.0, "{a}");
        assert!(headland(&field(f.outer.clone(), 0)).is_none());
    }

    #[test]
    fn a_keep_out_gets_its_own_ring_and_the_router_goes_round_a_notch() {
        let mut f = field(
            vec![[0.0, 0.0], [300.0, 0.0], [300.0, 100.0], [0.0, 100.0]],
            1,
        );
        f.cutouts.push(([150.0, 50.0], 20.0));
        let h = headland(&f).unwrap();
        // The outline's ring and the keep-out's, each 5 m from the edge.
        assert_eq!(h.passes[0].len(), 2);
        for p in &h.passes[0][1] {
            let d = (p[0] - 150.0).hypot(p[1] - 50.0);
            assert!((25.0 - 1e-6..25.0 * 1.02).contains(&d), "{d}");
        }
        // A U: the way from one arm's top to the other's stays inside it.
        let u = field(crate::world::field::fixtures::u_outline(), 1);
        let hu = headland(&u).unwrap();
        let router = Router::new(&hu.flyable);
        let (a, b) = ([50.0, 180.0], [250.0, 180.0]);
        assert!(!router.clear(a, b));
        let way = router.route(a, b);
        assert_eq!(*way.last().unwrap(), b);
        let mut at = a;
        let mut length = 0.0;
        for q in &way {
            for k in 0..=50 {
                let t = k as f64 / 50.0;
                let m = [at[0] + t * (q[0] - at[0]), at[1] + t * (q[1] - at[1])];
                assert!(inside(m, &u.outer), "{m:?} outside");
            }
            length += (q[0] - at[0]).hypot(q[1] - at[1]);
            at = *q;
        }
        // Down to round the notch's corners (5 m from them) and up again.
        assert!(
            length > 2.0 * 120.0 + 100.0 && length < 2.0 * 135.0 + 115.0,
            "{length}"
        );
    }
}
