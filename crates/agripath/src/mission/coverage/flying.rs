//! Flying a pattern: terrain following along every piece, detours round cut-outs, and
//! the shortest ways inside a headland's first pass ([`Router`]).

use geo::Simplify;

use crate::mission::coverage::pattern::Pattern;
use crate::path::Point;
use crate::plane::{cross, dist, inside, open, ring_of, segment_distance, Region, P2};

/// Dense sampling step of terrain following, metres.
pub const FOLLOW_STEP_M: f64 = 1.0;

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
/// Tolerance of the router's simplified rings, metres (within it of the first pass's rings,
/// so at least `swath_m / 2 - ROUTE_TOLERANCE_M` inside the field).
pub const ROUTE_TOLERANCE_M: f64 = 0.25;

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
                let area = crate::plane::signed_area(&simple);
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
    use crate::mission::coverage::pattern::rings::headland;
    use crate::world::field::Field;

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
        let a = crate::plane::signed_area(&h.inner[0].outer).abs();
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
