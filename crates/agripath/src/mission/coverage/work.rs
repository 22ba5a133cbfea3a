//! A field's swaths as flown: each swath's terrain-following path with its sprayed
//! ranges, the turn into it, and the energy of flying them with the mass the sprayer
//! leaves.

use crate::mission::coverage::flying;
use crate::mission::coverage::pattern::{self, Pattern};
use crate::mission::fuel::{FlightUse, Fuel, Step};
use crate::model::problem::Problem;
use crate::path::Point;
use crate::plane::P2;
use crate::world::energy::Use;
use crate::world::field::Field;

/// One swath ready to fly: its 3D path (start first) and where the sprayer is on.
#[derive(Debug, Clone)]
pub(super) struct Work {
    pub(super) field: usize,
    /// Its number in its field's flying order (0-based), swaths and headland rings counted
    /// apart.
    pub(super) swath: usize,
    /// A headland ring (flown round, not along a line).
    pub(super) ring: bool,
    pub(super) path: Vec<Point>,
    /// Index ranges into `path` sprayed.
    pub(super) spray: Vec<[usize; 2]>,
    /// The way here from the previous swath of the same field (its points after that
    /// swath's end, this swath's start last); empty for a field's first swath.
    pub(super) turn: Vec<Point>,
}

impl Work {
    /// Its name in reports, in field `field`: "east swath 3", "east ring 1".
    pub(super) fn label(&self, field: &str) -> String {
        let kind = if self.ring { "ring" } else { "swath" };
        format!("{field} {kind} {}", self.swath + 1)
    }

    pub(super) fn start(&self) -> Point {
        self.path[0]
    }
    pub(super) fn end(&self) -> Point {
        self.path[self.path.len() - 1]
    }
}

/// Cargo sprayed along `path` where `spray` says, flown from `mass`: the energy use (with
/// the model), the mass after and the cargo sprayed as asked.
pub(super) fn fly_sprayed(
    fuel: Option<&Fuel>,
    path: &[Point],
    spray: &[[usize; 2]],
    kg_per_m: f64,
    mass: f64,
) -> (Use, f64, f64) {
    let mut u = Use::default();
    let mut m = mass;
    let mut asked = 0.0;
    for i in 0..path.len().saturating_sub(1) {
        let on = spray.iter().any(|r| r[0] <= i && i < r[1]);
        let rate = if on { kg_per_m } else { 0.0 };
        asked += rate * crate::path::length(&path[i..i + 2]);
        if let Some(f) = fuel {
            let (s, after) = f.model.path(&path[i..i + 2], m, rate, f.empty_kg);
            u.energy_wh += s.energy_wh;
            u.time_s += s.time_s;
            u.max_airspeed_mps = u.max_airspeed_mps.max(s.max_airspeed_mps);
            m = after;
        }
    }
    (u, m, asked)
}

/// [`fly_sprayed`] onto a flight's use: the step recorded, its energy, cargo and (with the
/// model) the mass after it.
pub(super) fn fly_onto(
    u: &mut FlightUse,
    fuel: Option<&Fuel>,
    path: &[Point],
    spray: &[[usize; 2]],
    kg_per_m: f64,
) -> Step {
    let (e, m, asked) = fly_sprayed(fuel, path, spray, kg_per_m, u.landing_kg);
    let st = Step {
        fly: e,
        hover: Use::default(),
        mass_kg: u.landing_kg,
        payload_kg: asked,
    };
    u.steps.push(st);
    u.energy_wh += e.energy_wh;
    u.payload_kg += asked;
    if fuel.is_some() {
        u.landing_kg = m;
    }
    st
}

/// The swaths and headland rings of one field's pattern, terrain-followed (module docs,
/// step 2), in flying order.
pub(super) fn works(problem: &Problem, field: &Field, index: usize, p: &Pattern) -> Vec<Work> {
    let terrain = &problem.cost.world.terrain;
    let height = |x: f64, y: f64| terrain.height(x, y);
    let s = &field.spec;
    // Follow within half the tolerance at the dense samples: the rest is the terrain's
    // curvature between them.
    let (agl, tol) = (s.agl_m, s.tolerance_m / 2.0);
    let at = |q: P2| -> Point { [q[0], q[1], height(q[0], q[1]) + agl] };
    // The horizontal way through `pts` after `from`, terrain-followed.
    let along = |from: P2, pts: &[P2]| -> Vec<Point> {
        let mut out = Vec::new();
        let mut a = from;
        for &q in pts {
            out.extend(flying::follow(a, q, agl, tol, &height));
            a = q;
        }
        out
    };
    let router = flying::router(p);
    // The way from `e` to `b`: inside the headland's first pass where there is one.
    let connect = |e: Point, b: P2| -> Vec<Point> {
        let from = [e[0], e[1]];
        match &router {
            Some(r) => along(from, &r.route(from, b)),
            None => along(from, &[b]),
        }
    };
    // A ring flown round from its first point, sprayed all the way.
    let ring_work = |ring: &Vec<P2>| -> Work {
        let mut closed = ring[1..].to_vec();
        closed.push(ring[0]);
        let mut path = vec![at(ring[0])];
        path.extend(along(ring[0], &closed));
        let last = path.len() - 1;
        Work {
            field: index,
            swath: 0,
            ring: true,
            path,
            spray: vec![[0, last]],
            turn: Vec::new(),
        }
    };
    let mut rings: Vec<Work> = p.loops.iter().map(ring_work).collect();
    let mut swaths: Vec<Work> = Vec::new();
    for (k, sw) in p.swaths.iter().enumerate() {
        let pieces = sw.spray_pieces();
        let mut path = vec![at(pieces[0].0)];
        let mut spray = Vec::new();
        let mut last = pieces[0].0;
        let mut flown = vec![false; sw.rings.len()];
        for (a, b) in pieces {
            if a != last {
                // The gap, with the sprayer off: straight, or around the cut-outs on the way;
                // a headland ring the line crosses here flown, sprayed, where it first does.
                let mut crossings: Vec<(f64, usize, &Vec<P2>)> = Vec::new();
                for (j, r) in sw.rings.iter().enumerate() {
                    if let Some((t, e)) = pattern::first_crossing(last, a, r).filter(|_| !flown[j])
                    {
                        flown[j] = true;
                        crossings.push((t, e, r));
                    }
                }
                crossings.sort_by(|x, y| x.0.total_cmp(&y.0));
                for (t, e, ring) in crossings {
                    let round = pattern::ring_from(last, a, (t, e), ring);
                    path.extend(along(last, &flying::detour(last, round[0], &field.cutouts)));
                    let first = path.len() - 1;
                    path.extend(along(round[0], &round[1..]));
                    spray.push([first, path.len() - 1]);
                    last = round[0];
                }
                path.extend(along(last, &flying::detour(last, a, &field.cutouts)));
            }
            let first = path.len() - 1;
            path.extend(flying::follow(a, b, agl, tol, &height));
            spray.push([first, path.len() - 1]);
            last = b;
        }
        // A ring the pattern gave this swath that no gap of it crossed as flown is not left
        // out: it is flown after the swaths, as the rings no swath crosses are.
        rings.extend(
            sw.rings
                .iter()
                .zip(&flown)
                .filter(|(_, &f)| !f)
                .map(|(r, _)| ring_work(r)),
        );
        // From the previous swath's end, turning on the spot (inside the headland where
        // there is one) or on arcs of the turn radius (with a headland, only into the
        // neighbouring line: a way to another cell is routed inside the headland).
        let turn = match (swaths.last(), k.checked_sub(1).map(|j| &p.swaths[j])) {
            (Some(prev), Some(ps))
                if s.turn_radius_m <= 0.0
                    || (router.is_some() && ps.run.line.abs_diff(sw.run.line) != 1) =>
            {
                connect(prev.end(), [path[0][0], path[0][1]])
            }
            (Some(prev), Some(prev_swath)) => {
                let e = prev.end();
                let (a, b) = prev_swath.ends();
                let len = (b[0] - a[0]).hypot(b[1] - a[1]).max(1e-9);
                let heading = [(b[0] - a[0]) / len, (b[1] - a[1]) / len];
                let from = [e[0], e[1]];
                along(
                    from,
                    &pattern::turn(from, heading, [path[0][0], path[0][1]], s.turn_radius_m),
                )
            }
            _ => Vec::new(),
        };
        swaths.push(Work {
            field: index,
            swath: 0,
            ring: false,
            path,
            spray,
            turn,
        });
    }
    let mut out = if p.loops_first {
        rings.into_iter().chain(swaths).collect::<Vec<Work>>()
    } else {
        swaths.into_iter().chain(rings).collect()
    };
    let mut counted = [0usize; 2];
    for k in 0..out.len() {
        let kind = usize::from(out[k].ring);
        out[k].swath = counted[kind];
        counted[kind] += 1;
        if k > 0 && out[k].turn.is_empty() {
            let b = out[k].start();
            out[k].turn = connect(out[k - 1].end(), [b[0], b[1]]);
        }
    }
    out
}

/// `points` sampled so that no two samples are more than `spacing` apart, and the index of
/// each point among the samples.
pub(super) fn sampled(points: &[Point], spacing: f64) -> (Vec<Point>, Vec<usize>) {
    let mut out = vec![points[0]];
    let mut at = vec![0];
    for w in points.windows(2) {
        let n = ((crate::path::length(w) / spacing).ceil() as usize).max(1);
        for k in 1..=n {
            let t = k as f64 / n as f64;
            out.push([
                w[0][0] + t * (w[1][0] - w[0][0]),
                w[0][1] + t * (w[1][1] - w[0][1]),
                w[0][2] + t * (w[1][2] - w[0][2]),
            ]);
        }
        // The last sample is the point itself, exactly.
        let last = out.len() - 1;
        out[last] = w[1];
        at.push(last);
    }
    (out, at)
}

impl Work {
    /// The turn from the previous swath's end `from` to this swath's start, `from` first.
    pub(super) fn turn_path_from(&self, from: Point) -> Vec<Point> {
        let mut p = vec![from];
        p.extend(self.turn.iter().copied());
        p
    }
}
