//! Inspection missions: several points visited in one flight (or several, when one battery
//! cannot do it), each leg planned by the chosen optimizer, joined into one flown path.
//!
//! 1. **Leg estimates.** For every pair of places (start, the points, the goal), the length
//!    of the straight line if the cost model finds it feasible, else of the deterministic A*
//!    grid reference path ([`crate::grid`]); 20 x the straight line if neither exists.
//! 2. **Order.** The visiting order minimising the sum of estimated lengths, respecting
//!    points pinned to a place (`order`): exact (Held-Karp dynamic programming) for up to
//!    `mission.exact_max` points, else nearest neighbour improved by 2-opt and Or-opt moves.
//! 3. **Legs.** Each leg is planned by the optimizer with its own seed (the base seed plus
//!    a number fixed by the leg's two places, so a leg's plan does not depend on the order
//!    legs are planned in). With `mission.warm_start` one member of its initial population
//!    starts on the estimate path, so a leg never costs more than its feasible straight line.
//! 4. **Flights.** The flight range is `uav.max_path_m`, or with `mission.range_empty_m` the
//!    smaller of that and `range_empty_m (m / (m + n))^1.5` (rotor power grows as take-off
//!    mass to the 1.5: heavier cargo, shorter range); loiter time at a point uses
//!    `cruise_speed_mps x loiter_s` metres of it. If the tour is longer, it is split along
//!    the order into flights that return to the start, each within the range (greedily by
//!    the estimates, then a flight that the planned legs overrun hands its last point to
//!    the next flight, or to a new one); a point whose
//!    out-and-back flight alone exceeds it makes the mission infeasible, said so.

use serde::Serialize;

use crate::cost::{Breakdown, RawTerms, Violation, ViolationKind};
use crate::optim::{Observer, Termination};
use crate::path::Point;
use crate::plan::{Job, Measured, Plan, Planner, RunSummary};

/// How the visiting order was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Ordering {
    /// Every point pinned by `order` (or just one point).
    Fixed,
    /// Held-Karp: the optimum of the estimates.
    Exact,
    /// Nearest neighbour, then 2-opt and Or-opt.
    Heuristic,
}

/// One flight: from the start over some points and back (or on to the goal).
#[derive(Debug, Clone, Serialize)]
pub struct Flight {
    /// Indices into `legs`.
    pub legs: Vec<usize>,
    /// Inspection points visited, as indices into the scenario's `inspection_points`.
    pub points: Vec<usize>,
    /// Flown length, metres.
    pub length_m: f64,
    /// Loiter time at its points, seconds.
    pub loiter_s: f64,
    /// Range used: length plus loiter time at cruise speed, metres.
    pub range_used_m: f64,
    /// Whether it stays within the range.
    pub within_range: bool,
}

/// One leg: a plan between two places.
#[derive(Debug, Clone, Serialize)]
pub struct Leg {
    /// Where it starts: `start` or the point's name (or `inspection_points[i]`).
    pub from: String,
    /// Where it ends: a point, `start` or `goal`.
    pub to: String,
    /// Which flight it belongs to.
    pub flight: usize,
    /// Estimated length used for ordering, metres.
    pub estimate_m: f64,
    /// What the estimate is.
    pub estimate: EstimateKind,
    /// Whether the leg's optimizer started with one member on the estimate path.
    pub warm_start: bool,
    /// The leg's plan, in the plan JSON contract.
    pub plan: Plan,
}

/// What a leg's estimate is (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EstimateKind {
    /// The two places are the same.
    Zero,
    /// The straight line, feasible by the cost model.
    StraightLine,
    /// The A* grid reference path.
    GridReference,
    /// Neither exists: 20 x the straight line, and no path to start from.
    Unreachable,
    /// Not estimated: the straight-line distance, unchecked (a large mission estimates only
    /// the pairs its tour and flights use; a planned leg always has a real estimate).
    Distance,
}

/// One pairwise estimate: length, kind and path (start first; empty when unreachable).
#[derive(Debug, Clone)]
struct Estimate {
    length_m: f64,
    kind: EstimateKind,
    path: Vec<Point>,
}

/// The estimate between a place and itself.
const SAME_PLACE: Estimate = Estimate {
    length_m: 0.0,
    kind: EstimateKind::Zero,
    path: Vec::new(),
};

/// What a mission adds to the plan JSON contract.
#[derive(Debug, Clone, Serialize)]
pub struct MissionReport {
    /// The visiting order, as indices into the scenario's `inspection_points`.
    pub order: Vec<usize>,
    /// How the order was found.
    pub ordering: Ordering,
    /// Free points up to which the order is exact.
    pub exact_max: usize,
    /// Sum of estimated leg lengths of the chosen order (one flight), metres.
    pub estimated_tour_m: f64,
    /// The flight range for the cargo carried, metres.
    pub range_m: f64,
    /// Whether the tour had to be split into several flights.
    pub split: bool,
    /// The flights.
    pub flights: Vec<Flight>,
    /// Why the mission cannot be flown, if it cannot.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub problem: Option<String>,
}

/// A planned mission: the whole flight in the plan contract (`path` joins every leg),
/// with the mission report and every leg.
#[derive(Debug, Clone, Serialize)]
pub struct MissionPlan {
    /// The joined flight: totals over the legs (cost terms summed, extremes over legs).
    #[serde(flatten)]
    pub plan: Plan,
    /// Order, flights and range.
    pub mission: MissionReport,
    /// Every leg, in flying order.
    pub legs: Vec<Leg>,
}

/// The flight range for the scenario's cargo, metres (module docs).
pub fn range_m(s: &crate::Scenario) -> f64 {
    let u = &s.uav;
    match s.mission.range_empty_m {
        Some(r) => u
            .max_path_m
            .min(r * (u.mass_kg / (u.mass_kg + u.cargo_kg)).powf(1.5)),
        None => u.max_path_m,
    }
}

/// Plans the scenario's inspection mission with `algorithm` from `seed`; `observer` sees
/// every leg's iterations in turn.
pub fn plan(planner: &Planner, job: &Job, observer: &mut dyn Observer) -> MissionPlan {
    let (algorithm, seed) = (job.algorithm, job.seed);
    let sc = planner.scenario();
    let points = sc.inspection_positions();
    let n = points.len();
    let home = sc.start.position;
    let back = sc.mission.return_to_start;
    // Places: 0 = start, 1..=n the points, n + 1 the goal (the start again if returning).
    let mut places = vec![home];
    places.extend(points.iter().copied());
    places.push(if back { home } else { sc.goal.position });
    let names: Vec<String> = (0..places.len())
        .map(|i| match i {
            0 => "start".to_string(),
            i if i == n + 1 => if back { "start" } else { "goal" }.to_string(),
            i => sc.inspection_points[i - 1]
                .name
                .clone()
                .unwrap_or_else(|| format!("inspection_points[{}]", i - 1)),
        })
        .collect();
    let range = range_m(sc);
    let pins: Vec<Option<usize>> = sc.inspection_points.iter().map(|p| p.order).collect();
    let loiter: Vec<f64> = sc.inspection_points.iter().map(|p| p.loiter_s).collect();
    let cruise = sc.mission.cruise_speed_mps;
    // Up to `exact_max` points every pair is estimated (the exact order needs them all);
    // beyond, only the pairs the tour and its flights use (lazy_estimates).
    let estimated = std::cell::RefCell::new(if n <= sc.mission.exact_max {
        estimates(planner, &places, range)
    } else {
        lazy_estimates(
            planner,
            &places,
            range,
            &pins,
            sc.mission.exact_max,
            &loiter,
            cruise,
        )
    });
    // The estimate of a pair, made now if the tour had not needed it before.
    let ensure = |a: usize, b: usize| {
        let missing = estimated.borrow()[a][b].kind == EstimateKind::Distance;
        if missing {
            let e = estimate_pair(planner, &places, range, a, b);
            let mut back = e.clone();
            back.path.reverse();
            let mut m = estimated.borrow_mut();
            m[b][a] = back;
            m[a][b] = e;
        }
    };
    let est: Vec<Vec<f64>> = estimated
        .borrow()
        .iter()
        .map(|row| row.iter().map(|e| e.length_m).collect())
        .collect();
    // A leg starts warm when asked and its estimate has a path to start from.
    let warm =
        |a: usize, b: usize| sc.mission.warm_start && !estimated.borrow()[a][b].path.is_empty();
    let (order, ordering) = order_points(&est, &pins, sc.mission.exact_max);
    let tour_estimate = tour_length(&est, &order);

    // Legs are planned once per pair of places; a flight's check reads their lengths and
    // the assembly below takes each plan out (no pair is flown twice).
    type Planned = std::collections::BTreeMap<(usize, usize), Plan>;
    let mut planned = Planned::new();
    let leg_job = |a: usize, b: usize| {
        ensure(a, b);
        Job {
            algorithm,
            seed: seed.wrapping_add((a * (n + 2) + b) as u64 * 7919),
            budget: job.budget,
            initial_paths: if warm(a, b) {
                vec![estimated.borrow()[a][b].path.clone()]
            } else {
                Vec::new()
            },
        }
    };
    let plan_leg = |planned: &mut Planned, a: usize, b: usize, observer: &mut dyn Observer| {
        planned
            .entry((a, b))
            .or_insert_with(|| {
                planner
                    .leg(places[a], places[b], range)
                    .plan_leg(&leg_job(a, b), observer)
            })
            .length_m
    };

    // Split into flights along the order: estimates first, then the planned lengths.
    let used = |leg_len: f64, pts: &[usize]| -> f64 {
        leg_len + pts.iter().map(|&p| loiter[p] * cruise).sum::<f64>()
    };
    let mut flights: Vec<Vec<usize>> = greedy_split(&est, &order, &loiter, cruise, range, n);
    // A large mission plans the legs of its first split side by side (each leg's plan is
    // fixed by its seed, so the same as one by one); the observer sees only legs planned
    // after them. Up to `exact_max` points legs are planned one by one, observed.
    if n > sc.mission.exact_max {
        use rayon::prelude::*;
        let mut pairs: Vec<(usize, usize)> = Vec::new();
        for (f, pts) in flights.iter().enumerate() {
            for w in flight_places(pts, f + 1 == flights.len(), n).windows(2) {
                if !pairs.contains(&(w[0], w[1])) {
                    pairs.push((w[0], w[1]));
                }
            }
        }
        let jobs: Vec<((usize, usize), Job)> = pairs
            .iter()
            .map(|&(a, b)| ((a, b), leg_job(a, b)))
            .collect();
        let plans: Vec<Plan> = jobs
            .par_iter()
            .with_max_len(1)
            .map(|&((a, b), ref j)| {
                planner
                    .leg(places[a], places[b], range)
                    .plan_leg(j, &mut ())
            })
            .collect();
        for ((key, _), p) in jobs.into_iter().zip(plans) {
            planned.insert(key, p);
        }
    }
    let mut problem = None;
    loop {
        let mut moved = false;
        for f in 0..flights.len() {
            let legs = flight_places(&flights[f], f + 1 == flights.len(), n);
            let len: f64 = legs
                .windows(2)
                .map(|w| plan_leg(&mut planned, w[0], w[1], observer))
                .sum();
            if used(len, &flights[f]) > range {
                if flights[f].len() > 1 {
                    // Move the last point to the front of the next flight if that still fits
                    // by the estimates, else to a flight of its own right after this one.
                    // Points only move to later flights, keeping the order: this ends.
                    let last = flights[f].pop().unwrap_or_default();
                    let mut with = vec![last];
                    with.extend_from_slice(flights.get(f + 1).map_or(&[][..], |v| v));
                    let fits = f + 1 < flights.len()
                        && estimated_use(&est, &with, f + 2 == flights.len(), &loiter, cruise, n)
                            <= range;
                    if fits {
                        flights[f + 1] = with;
                    } else {
                        flights.insert(f + 1, vec![last]);
                    }
                    moved = true;
                    break;
                }
                problem = Some(format!(
                    "{} alone needs {:.0} m of range (flight there and back plus loiter), more than the {:.0} m the UAV has with {} kg of cargo",
                    names[flights[f][0] + 1],
                    used(len, &flights[f]),
                    range,
                    sc.uav.cargo_kg
                ));
            }
        }
        if !moved {
            break;
        }
    }

    // Assemble the legs in flying order.
    let mut legs = Vec::new();
    let mut report_flights = Vec::new();
    for (f, pts) in flights.iter().enumerate() {
        let seq = flight_places(pts, f + 1 == flights.len(), n);
        let mut idx = Vec::new();
        let mut length = 0.0;
        for w in seq.windows(2) {
            plan_leg(&mut planned, w[0], w[1], observer);
            let Some(p) = planned.remove(&(w[0], w[1])) else {
                continue;
            };
            length += p.length_m;
            idx.push(legs.len());
            legs.push(Leg {
                from: names[w[0]].clone(),
                to: names[w[1]].clone(),
                flight: f,
                estimate_m: est[w[0]][w[1]],
                estimate: estimated.borrow()[w[0]][w[1]].kind,
                warm_start: warm(w[0], w[1]),
                plan: p,
            });
        }
        let loiter_s: f64 = pts.iter().map(|&p| loiter[p]).sum();
        let range_used_m = used(length, pts);
        report_flights.push(Flight {
            legs: idx,
            points: pts.clone(),
            length_m: length,
            loiter_s,
            range_used_m,
            within_range: range_used_m <= range,
        });
    }
    let plan = join(planner, job, &legs, &report_flights, range);
    MissionPlan {
        plan,
        mission: MissionReport {
            order,
            ordering,
            exact_max: sc.mission.exact_max,
            estimated_tour_m: tour_estimate,
            range_m: range,
            split: report_flights.len() > 1,
            flights: report_flights,
            problem,
        },
        legs,
    }
}

/// The places a flight visits: start, its points (as place numbers), then the start again,
/// or the goal for the last flight of a mission that does not return.
fn flight_places(points: &[usize], last: bool, n: usize) -> Vec<usize> {
    let mut seq = vec![0];
    seq.extend(points.iter().map(|&p| p + 1));
    seq.push(if last { n + 1 } else { 0 });
    seq
}

/// Estimates between every two places (see the module docs): `[a][b]` runs from place `a`
/// to place `b`, its path the reverse of `[b][a]`'s.
fn estimates(planner: &Planner, places: &[Point], range: f64) -> Vec<Vec<Estimate>> {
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
fn estimate_pair(planner: &Planner, places: &[Point], range: f64, a: usize, b: usize) -> Estimate {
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
        .grid_plan(crate::grid::GridSpec::default())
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
const LAZY_ROUNDS: usize = 8;

/// Estimates for a mission of many points: every pair starts at its straight-line distance
/// (a lower bound of any estimate); then, round after round, the order and the flights are
/// found on the current estimates and the pairs they use are estimated for real, until they
/// use no pair left unestimated (or after [`LAZY_ROUNDS`]). Work grows with the points the
/// tour visits, not with the square of their number.
fn lazy_estimates(
    planner: &Planner,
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
        let flights = greedy_split(&lengths, &order, loiter, cruise, range, n);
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

/// Sum of estimated leg lengths of visiting `order` (point indices) from place 0 to the
/// last place.
fn tour_length(est: &[Vec<f64>], order: &[usize]) -> f64 {
    let end = est.len() - 1;
    let mut at = 0;
    let mut total = 0.0;
    for &p in order {
        total += est[at][p + 1];
        at = p + 1;
    }
    total + est[at][end]
}

/// Whether `order` puts every pinned point at its place.
fn respects(order: &[usize], pins: &[Option<usize>]) -> bool {
    order
        .iter()
        .enumerate()
        .all(|(pos, &p)| pins[p].is_none_or(|o| o == pos + 1))
}

/// The visiting order of the points (indices) and how it was found.
pub fn order_points(
    est: &[Vec<f64>],
    pins: &[Option<usize>],
    exact_max: usize,
) -> (Vec<usize>, Ordering) {
    let n = pins.len();
    if n == 0 {
        return (Vec::new(), Ordering::Fixed);
    }
    if n == 1 || pins.iter().all(Option::is_some) {
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by_key(|&p| pins[p].unwrap_or(0));
        return (order, Ordering::Fixed);
    }
    if n <= exact_max {
        (held_karp(est, pins), Ordering::Exact)
    } else {
        (heuristic(est, pins), Ordering::Heuristic)
    }
}

/// Exact minimum of the estimated tour (start, every point, end) over the orders that
/// respect the pins: dynamic programming over subsets, O(2^n n^2).
fn held_karp(est: &[Vec<f64>], pins: &[Option<usize>]) -> Vec<usize> {
    let n = pins.len();
    let end = n + 1;
    // The point pinned at each position, if any.
    let mut at_pos = vec![None; n + 1];
    for (p, o) in pins.iter().enumerate() {
        if let Some(o) = o {
            at_pos[*o] = Some(p);
        }
    }
    let full = 1usize << n;
    let mut best = vec![f64::INFINITY; full * n];
    let mut from = vec![usize::MAX; full * n];
    let allowed = |p: usize, pos: usize| match (pins[p], at_pos[pos]) {
        (Some(o), _) => o == pos,
        (None, Some(_)) => false,
        (None, None) => true,
    };
    for p in 0..n {
        if allowed(p, 1) {
            best[(1 << p) * n + p] = est[0][p + 1];
        }
    }
    for mask in 1..full {
        let pos = mask.count_ones() as usize;
        for last in 0..n {
            let cur = best[mask * n + last];
            if mask & (1 << last) == 0 || !cur.is_finite() {
                continue;
            }
            for next in 0..n {
                if mask & (1 << next) != 0 || !allowed(next, pos + 1) {
                    continue;
                }
                let m2 = mask | (1 << next);
                let c = cur + est[last + 1][next + 1];
                if c < best[m2 * n + next] {
                    best[m2 * n + next] = c;
                    from[m2 * n + next] = last;
                }
            }
        }
    }
    let mask = full - 1;
    let mut last = (0..n)
        .min_by(|&a, &b| {
            (best[mask * n + a] + est[a + 1][end])
                .total_cmp(&(best[mask * n + b] + est[b + 1][end]))
        })
        .unwrap_or(0);
    let mut order = Vec::with_capacity(n);
    let mut m = mask;
    while order.len() < n {
        order.push(last);
        let prev = from[m * n + last];
        m &= !(1 << last);
        if prev == usize::MAX {
            break;
        }
        last = prev;
    }
    order.reverse();
    order
}

/// Nearest neighbour respecting the pins, then 2-opt and Or-opt (chains of 1 to 3 points)
/// while any move shortens the estimated tour and keeps the pins.
fn heuristic(est: &[Vec<f64>], pins: &[Option<usize>]) -> Vec<usize> {
    let n = pins.len();
    let mut order = Vec::with_capacity(n);
    let mut used = vec![false; n];
    let mut at = 0;
    for pos in 1..=n {
        let pinned = (0..n).find(|&p| pins[p] == Some(pos));
        let next = pinned.unwrap_or_else(|| {
            (0..n)
                .filter(|&p| !used[p] && pins[p].is_none())
                .min_by(|&a, &b| est[at][a + 1].total_cmp(&est[at][b + 1]))
                .unwrap_or(0)
        });
        used[next] = true;
        order.push(next);
        at = next + 1;
    }
    // Moves are scored by the edges they change (the estimates are symmetric: a pair's
    // estimate back is its path reversed), so a pass costs O(n^2), not O(n^3).
    let end = n + 1;
    // Place of position k of `o` (k = -1 the start, k = len the end).
    let place = |o: &[usize], k: isize| -> usize {
        if k < 0 {
            0
        } else if k as usize >= o.len() {
            end
        } else {
            o[k as usize] + 1
        }
    };
    let d = |a: usize, b: usize| est[a][b];
    let mut best = tour_length(est, &order);
    let mut improved = true;
    while improved {
        improved = false;
        // 2-opt: reverse order[i..=j].
        for i in 0..n {
            for j in i + 1..n {
                let (a, b) = (place(&order, i as isize - 1), place(&order, i as isize));
                let (c, e) = (place(&order, j as isize), place(&order, j as isize + 1));
                let cost = best + d(a, c) + d(b, e) - d(a, b) - d(c, e);
                if cost < best - 1e-9 {
                    let mut cand = order.clone();
                    cand[i..=j].reverse();
                    if respects(&cand, pins) {
                        order = cand;
                        best = tour_length(est, &order);
                        improved = true;
                    }
                }
            }
        }
        // Or-opt: move a chain of 1-3 points elsewhere.
        for len in 1..=3.min(n) {
            for i in 0..=n - len {
                for j in 0..=n - len {
                    if j == i {
                        continue;
                    }
                    let (a, first) = (place(&order, i as isize - 1), place(&order, i as isize));
                    let last = place(&order, (i + len) as isize - 1);
                    let b = place(&order, (i + len) as isize);
                    let removed = d(a, b) - d(a, first) - d(last, b);
                    // Position k of the order without the chain.
                    let rest = |k: isize| -> usize {
                        if k < 0 || k as usize >= n - len {
                            place(&order, if k < 0 { -1 } else { n as isize })
                        } else if (k as usize) < i {
                            order[k as usize] + 1
                        } else {
                            order[k as usize + len] + 1
                        }
                    };
                    let at = j.min(n - len) as isize;
                    let (p, q) = (rest(at - 1), rest(at));
                    let inserted = d(p, first) + d(last, q) - d(p, q);
                    let cost = best + removed + inserted;
                    if cost < best - 1e-9 {
                        let mut cand = order.clone();
                        let chain: Vec<usize> = cand.drain(i..i + len).collect();
                        let at = j.min(cand.len());
                        cand.splice(at..at, chain);
                        if respects(&cand, pins) {
                            order = cand;
                            best = tour_length(est, &order);
                            improved = true;
                        }
                    }
                }
            }
        }
    }
    order
}

/// Splits the order into flights that return to the start, each within the range by the
/// estimates (the last one ends at the end place).
fn greedy_split(
    est: &[Vec<f64>],
    order: &[usize],
    loiter: &[f64],
    cruise: f64,
    range: f64,
    n: usize,
) -> Vec<Vec<usize>> {
    let mut flights: Vec<Vec<usize>> = Vec::new();
    let mut cur: Vec<usize> = Vec::new();
    let cost = |pts: &[usize], last: bool| estimated_use(est, pts, last, loiter, cruise, n);
    for (k, &p) in order.iter().enumerate() {
        let last = k + 1 == order.len();
        let mut with = cur.clone();
        with.push(p);
        if cur.is_empty() || cost(&with, last) <= range {
            cur = with;
        } else {
            flights.push(std::mem::take(&mut cur));
            cur.push(p);
        }
    }
    flights.push(cur);
    flights
}

/// Range a flight visiting `pts` uses by the estimates: legs plus loiter, metres.
fn estimated_use(
    est: &[Vec<f64>],
    pts: &[usize],
    last: bool,
    loiter: &[f64],
    cruise: f64,
    n: usize,
) -> f64 {
    let seq = flight_places(pts, last, n);
    seq.windows(2).map(|w| est[w[0]][w[1]]).sum::<f64>()
        + pts.iter().map(|&p| loiter[p] * cruise).sum::<f64>()
}

/// The whole flight as one plan: legs joined in order, terms summed.
fn join(planner: &Planner, job: &Job, legs: &[Leg], flights: &[Flight], range: f64) -> Plan {
    let sc = planner.scenario();
    let mut path: Vec<Point> = Vec::new();
    let mut control_points = Vec::new();
    let mut violations: Vec<Violation> = Vec::new();
    let mut cost = Breakdown::default();
    let mut terms = RawTerms::default();
    let (mut length, mut straight, mut evaluations, mut time) = (0.0, 0.0, 0, 0.0);
    let (mut min_clr, mut min_bound) = (f64::INFINITY, f64::INFINITY);
    let (mut max_agl, mut max_pitch, mut max_alt) =
        (f64::NEG_INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY);
    // The mission's convergence: the sum of the legs' best costs after each iteration (a
    // leg that stopped early keeps its last value).
    let rounds = legs.iter().map(|l| l.plan.history.len()).max().unwrap_or(0);
    let history: Vec<f64> = (0..rounds)
        .map(|i| {
            legs.iter()
                .filter_map(|l| l.plan.history.get(i).or(l.plan.history.last()))
                .sum()
        })
        .collect();
    // Evaluations by the end of each iteration, over the legs (a leg that stopped early
    // counts what it used).
    let evaluations_at: Vec<u64> = (0..rounds)
        .map(|i| {
            legs.iter()
                .map(|l| {
                    l.plan
                        .evaluations_at
                        .get(i)
                        .or(l.plan.evaluations_at.last())
                        .copied()
                        .unwrap_or(l.plan.evaluations)
                })
                .sum()
        })
        .collect();
    let (mut iterations, mut converged, mut converge_evals, mut converge_time) = (0, 0, 0, 0.0);
    let mut termination = Termination::MaxIterations;
    for leg in legs {
        let p = &leg.plan;
        if path.last() == p.path.first() {
            path.extend_from_slice(&p.path[1..]);
        } else {
            path.extend_from_slice(&p.path);
        }
        control_points.extend_from_slice(&p.control_points);
        for v in &p.violations {
            let mut v = v.clone();
            v.from_m += length;
            v.to_m += length;
            v.message = format!("leg {} -> {}: {}", leg.from, leg.to, v.message);
            violations.push(v);
        }
        for (t, s) in [
            (&mut cost.total, p.cost.total),
            (&mut cost.length, p.cost.length),
            (&mut cost.collision, p.cost.collision),
            (&mut cost.threat, p.cost.threat),
            (&mut cost.elevation, p.cost.elevation),
            (&mut cost.penalty, p.cost.penalty),
            (&mut terms.collision, p.cost_terms.collision),
            (&mut terms.threat, p.cost_terms.threat),
            (&mut terms.elevation, p.cost_terms.elevation),
            (&mut terms.violation, p.cost_terms.violation),
        ] {
            *t += s;
        }
        terms.infeasible |= p.cost_terms.infeasible;
        length += p.length_m;
        straight += p.straight_line_m;
        evaluations += p.evaluations;
        time += p.time_s;
        min_clr = min_clr.min(p.min_clearance_m);
        min_bound = min_bound.min(p.min_clearance_bound_m);
        max_agl = max_agl.max(p.max_agl_m);
        max_pitch = max_pitch.max(p.max_pitch_deg);
        max_alt = max_alt.max(p.max_altitude_m);
        iterations = iterations.max(p.iterations);
        converged = converged.max(p.converged_iteration);
        converge_evals += p.converge_evaluations;
        converge_time += p.converge_time_s;
        if p.termination == Termination::TimeLimit {
            termination = Termination::TimeLimit;
        }
    }
    for (i, f) in flights.iter().enumerate() {
        if !f.within_range {
            let at = path.last().copied().unwrap_or(sc.start.position);
            violations.push(Violation {
                kind: ViolationKind::Length,
                object: None,
                from_m: 0.0,
                to_m: length,
                at,
                amount: f.range_used_m - range,
                unit: "m",
                message: format!(
                    "flight {} needs {:.0} m of range, {:.0} m more than the {:.0} m available",
                    i + 1,
                    f.range_used_m,
                    f.range_used_m - range,
                    range
                ),
            });
            terms.infeasible = true;
        }
    }
    terms.length_ratio = if straight > 0.0 {
        length / straight
    } else {
        1.0
    };
    let first = legs.first().map(|l| &l.plan);
    let measured = Measured {
        feasible: !terms.infeasible && violations.is_empty(),
        violations,
        cost,
        cost_terms: terms,
        length_m: length,
        straight_line_m: straight,
        min_clearance_m: min_clr,
        min_clearance_bound_m: min_bound,
        max_agl_m: max_agl,
        max_pitch_deg: max_pitch,
        max_altitude_m: max_alt,
        sample_spacing_m: sc.planner.sample_spacing_m,
        terrain_error_bound_m: first.map_or(0.0, |p| p.terrain_error_bound_m),
        control_points,
        path,
    };
    let summary = RunSummary {
        particles: sc.planner.particles,
        iterations,
        evaluations,
        termination,
        converged_iteration: converged,
        converge_evaluations: converge_evals,
        convergence_tol: sc.planner.convergence_tol,
        time_s: time,
        converge_time_s: converge_time,
        history,
        evaluations_at,
    };
    Plan::assemble(
        sc,
        planner.source().cloned(),
        job,
        measured,
        summary,
        Vec::new(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Estimates from points in the plane: place 0 and the last are the origin.
    fn plane(points: &[[f64; 2]]) -> Vec<Vec<f64>> {
        let mut places = vec![[0.0, 0.0]];
        places.extend_from_slice(points);
        places.push([0.0, 0.0]);
        places
            .iter()
            .map(|a| {
                places
                    .iter()
                    .map(|b| ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt())
                    .collect()
            })
            .collect()
    }

    /// Every permutation's length, the smallest (brute force).
    fn brute(est: &[Vec<f64>], pins: &[Option<usize>]) -> f64 {
        fn rec(
            est: &[Vec<f64>],
            pins: &[Option<usize>],
            order: &mut Vec<usize>,
            used: &mut Vec<bool>,
            best: &mut f64,
        ) {
            if order.len() == pins.len() {
                if respects(order, pins) {
                    *best = best.min(tour_length(est, order));
                }
                return;
            }
            for p in 0..pins.len() {
                if !used[p] {
                    used[p] = true;
                    order.push(p);
                    rec(est, pins, order, used, best);
                    order.pop();
                    used[p] = false;
                }
            }
        }
        let mut best = f64::INFINITY;
        rec(
            est,
            pins,
            &mut Vec::new(),
            &mut vec![false; pins.len()],
            &mut best,
        );
        best
    }

    fn random_points(seed: u64, n: usize) -> Vec<[f64; 2]> {
        let mut s = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let mut r = move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s % 100_000) as f64 / 10.0
        };
        (0..n).map(|_| [r() - 5000.0, r() - 5000.0]).collect()
    }

    #[test]
    fn exact_order_is_the_optimum() {
        for seed in 0..30 {
            let n = 3 + (seed as usize % 6);
            let est = plane(&random_points(seed, n));
            let mut pins = vec![None; n];
            if seed % 3 == 0 {
                pins[1] = Some(1);
            }
            if seed % 5 == 0 {
                pins[0] = Some(n);
            }
            let (order, how) = order_points(&est, &pins, 10);
            assert_eq!(how, Ordering::Exact);
            assert!(respects(&order, &pins));
            let mut sorted = order.clone();
            sorted.sort_unstable();
            assert_eq!(sorted, (0..n).collect::<Vec<_>>());
            let b = brute(&est, &pins);
            assert!((tour_length(&est, &order) - b).abs() < 1e-6, "seed {seed}");
        }
    }

    /// The heuristic against the exact optimum on random instances of 9 points: stated in
    /// docs/missions.md as within 5 % on average and 15 % at worst (measured here).
    #[test]
    fn heuristic_is_close_to_the_optimum() {
        let (mut sum, mut worst) = (0.0, 0.0f64);
        let runs = 40;
        for seed in 0..runs {
            let est = plane(&random_points(1000 + seed, 9));
            let pins = vec![None; 9];
            let exact = tour_length(&est, &held_karp(&est, &pins));
            let h = tour_length(&est, &heuristic(&est, &pins));
            assert!(h >= exact - 1e-6);
            let gap = h / exact - 1.0;
            sum += gap;
            worst = worst.max(gap);
        }
        let mean = sum / runs as f64;
        assert!(mean < 0.05 && worst < 0.15, "mean {mean}, worst {worst}");
    }

    #[test]
    fn split_keeps_each_flight_within_range() {
        let est = plane(&[[1000.0, 0.0], [2000.0, 0.0], [0.0, 3000.0]]);
        let order = [0, 1, 2];
        let f = greedy_split(&est, &order, &[0.0; 3], 10.0, 6500.0, 3);
        // 0 -> 1000 -> 2000 -> 0 is 4000; adding the third point makes 2000 + 3606 + 3000.
        assert_eq!(f, vec![vec![0, 1], vec![2]]);
        // Loiter uses range too: 300 s at 10 m/s at the second point makes 7000 m.
        let f = greedy_split(&est, &order, &[0.0, 300.0, 0.0], 10.0, 6500.0, 3);
        assert_eq!(f, vec![vec![0], vec![1], vec![2]]);
        let f = greedy_split(&est, &order, &[0.0, 300.0, 0.0], 10.0, 7500.0, 3);
        assert_eq!(f, vec![vec![0, 1], vec![2]]);
        let f = greedy_split(&est, &order, &[0.0; 3], 10.0, 100_000.0, 3);
        assert_eq!(f, vec![vec![0, 1, 2]]);
    }
}
