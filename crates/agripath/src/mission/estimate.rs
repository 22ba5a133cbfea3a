//! Leg estimates of an inspection tour: for a pair of places, the length of the straight
//! line if the cost model finds it feasible, else of the lattice's grid reference path, else
//! 20 x the straight line; every pair up to `mission.exact_max` points, beyond only the pairs
//! the tour and its flights use.

use crate::leg::LegPlanner;
use crate::mission::tour::{estimated_use, flight_places, greedy_split, order_points};
use crate::path::Point;
use crate::report::mission::EstimateKind;

/// One pairwise estimate: length, kind and path (start first; empty when unreachable).
#[derive(Debug, Clone)]
pub(crate) struct Estimate {
    pub(crate) length_m: f64,
    pub(crate) kind: EstimateKind,
    pub(crate) path: Vec<Point>,
}

/// The estimate between a place and itself.
pub(crate) const SAME_PLACE: Estimate = Estimate {
    length_m: 0.0,
    kind: EstimateKind::Zero,
    path: Vec::new(),
};

/// Estimates between every two places (see the module docs): `[a][b]` runs from place `a`
/// to place `b`, its path the reverse of `[b][a]`'s.
pub(crate) fn estimates(planner: &LegPlanner, places: &[Point], range: f64) -> Vec<Vec<Estimate>> {
    use rayon::prelude::*;
    let m = places.len();
    let pairs: Vec<(usize, usize)> = (0..m)
        .flat_map(|a| (0..m).map(move |b| (a, b)))
        .filter(|&(a, b)| a < b)
        .collect();
    let found: Vec<Estimate> = pairs
        .par_iter()
        .with_max_len(1)
        .map(|&(a, b)| estimate_pair(planner, places, range, a, b))
        .collect();
    let mut est = vec![vec![SAME_PLACE; m]; m];
    for (&(a, b), e) in pairs.iter().zip(found) {
        let mut back = e.clone();
        back.path.reverse();
        est[b][a] = back;
        est[a][b] = e;
    }
    est
}

/// The estimate from place `a` to place `b` (see the module docs).
pub(crate) fn estimate_pair(
    planner: &LegPlanner,
    places: &[Point],
    range: f64,
    a: usize,
    b: usize,
) -> Estimate {
    let spacing = planner.scenario().planner.sample_spacing_m;
    let (p, q) = (places[a], places[b]);
    let straight = crate::path::length(&[p, q]);
    if straight < 1e-6 {
        return SAME_PLACE;
    }
    let leg = planner.leg(p, q, range.max(straight * 1.01));
    let line = crate::path::Sampler::new()
        .sample(&[p, q], spacing)
        .to_vec();
    let feasible = leg
        .problem()
        .is_some_and(|pr| !pr.cost.evaluate(&line, &mut ()).1.infeasible);
    if feasible {
        return Estimate {
            length_m: straight,
            kind: EstimateKind::StraightLine,
            path: vec![p, q],
        };
    }
    match leg
        .grid_plan(crate::report::auto::GridSpec::default())
        .filter(|g| g.found)
    {
        Some(g) => Estimate {
            length_m: g.length_m,
            kind: EstimateKind::GridReference,
            path: g.waypoints,
        },
        None => Estimate {
            length_m: 20.0 * straight,
            kind: EstimateKind::Unreachable,
            path: Vec::new(),
        },
    }
}

/// Rounds of [`lazy_estimates`] at most.
pub(crate) const LAZY_ROUNDS: usize = 8;

/// Estimates for a mission of many points: every pair starts at its straight-line distance
/// (a lower bound of any estimate); then, round after round, the order and the flights are
/// found on the current estimates and the pairs they use are estimated for real, until they
/// use no pair left unestimated (or after [`LAZY_ROUNDS`]). Work grows with the points the
/// tour visits, not with the square of their number.
pub(crate) fn lazy_estimates(
    planner: &LegPlanner,
    places: &[Point],
    range: f64,
    pins: &[Option<usize>],
    exact_max: usize,
    loiter: &[f64],
    cruise: f64,
) -> Vec<Vec<Estimate>> {
    use rayon::prelude::*;
    let m = places.len();
    let n = m - 2;
    let mut est: Vec<Vec<Estimate>> = (0..m)
        .map(|a| {
            (0..m)
                .map(|b| {
                    let (p, q) = (places[a], places[b]);
                    let d = crate::path::length(&[p, q]);
                    if d < 1e-6 {
                        SAME_PLACE
                    } else {
                        Estimate {
                            length_m: d,
                            kind: EstimateKind::Distance,
                            path: Vec::new(),
                        }
                    }
                })
                .collect()
        })
        .collect();
    for _ in 0..LAZY_ROUNDS {
        let lengths: Vec<Vec<f64>> = est
            .iter()
            .map(|row| row.iter().map(|e| e.length_m).collect())
            .collect();
        let (order, _) = order_points(&lengths, pins, exact_max);
        let fits = |pts: &[usize], last: bool| {
            estimated_use(&lengths, pts, last, loiter, cruise, n) <= range
        };
        let flights = greedy_split(&order, &fits);
        let mut need: Vec<(usize, usize)> = Vec::new();
        for (f, pts) in flights.iter().enumerate() {
            let seq = flight_places(pts, f + 1 == flights.len(), n);
            for w in seq.windows(2) {
                if est[w[0]][w[1]].kind == EstimateKind::Distance {
                    need.push((w[0].min(w[1]), w[0].max(w[1])));
                }
            }
        }
        need.sort_unstable();
        need.dedup();
        if need.is_empty() {
            break;
        }
        let found: Vec<Estimate> = need
            .par_iter()
            .with_max_len(1)
            .map(|&(a, b)| estimate_pair(planner, places, range, a, b))
            .collect();
        for (&(a, b), e) in need.iter().zip(found) {
            let mut back = e.clone();
            back.path.reverse();
            est[b][a] = back;
            est[a][b] = e;
        }
    }
    est
}

/// A leg's shape for energy: its path and a factor on its energy (20 for an unreachable
/// pair, as its estimated length; see the module docs).
pub(crate) type Shape = (Vec<Point>, f64);

/// The shape of a pair's estimate from `p` to `q`.
pub(crate) fn estimate_shape(e: &Estimate, p: Point, q: Point) -> Shape {
    match e.kind {
        EstimateKind::Zero => (Vec::new(), 1.0),
        EstimateKind::Unreachable => (vec![p, q], 20.0),
        EstimateKind::Distance => (vec![p, q], 1.0),
        _ => (e.path.clone(), 1.0),
    }
}
