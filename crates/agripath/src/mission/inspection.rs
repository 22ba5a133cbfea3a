//! Inspection missions: several points visited in one flight (or several, when one battery
//! cannot do it), each leg planned by the chosen optimizer, joined into one flown path.
//!
//! 1. **Leg estimates.** For every pair of places (start, the points, the goal), the length
//!    of the straight line if the cost model finds it feasible, else of the deterministic A*
//!    grid reference path ([`crate::leg::lattice`]); 20 x the straight line if neither exists.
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

use crate::leg::LegPlanner;
use crate::optim::Observer;
use crate::path::Point;
use crate::report::mission::{
    EstimateKind, Flight, FlightEnergy, Leg, LegEnergy, MissionEnergy, MissionPlan, MissionReport,
    Ordering,
};
use crate::report::{Measured, Plan, RunSummary};
use crate::report::{Violation, ViolationKind};
use crate::scenario::Job;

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

/// Plans the scenario's inspection mission with `algorithm` from `seed`; `observer` sees
/// every leg's iterations in turn.
pub fn plan(planner: &LegPlanner, job: &Job, observer: &mut dyn Observer) -> MissionPlan {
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
    let range = sc.flight_range_m();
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
    let (shortest, ordering) = order_points(&est, &pins, sc.mission.exact_max);
    // With an energy model the order minimises the estimated tour's energy instead.
    let fuel = Fuel::of(sc, &points);
    let table = fuel
        .as_ref()
        .map(|f| EnergyTable::new(f, &estimated.borrow(), &places));
    let order = match (&fuel, &table) {
        (Some(f), Some(t)) if ordering != Ordering::Fixed => {
            let order = if ordering == Ordering::Exact {
                held_karp_by(&pins, n + 1, f.takeoff_kg, &|a, b, m| t.step(f, a, b, m))
            } else {
                shortest.clone()
            };
            let order = if n <= POLISH_MAX {
                polish(order, &pins, &|o| t.tour(f, o), 20)
            } else {
                order
            };
            // Never worse by energy than the shortest order.
            if t.tour(f, &order) <= t.tour(f, &shortest) {
                order
            } else {
                shortest.clone()
            }
        }
        _ => shortest.clone(),
    };
    let tour_estimate = tour_length(&est, &order);
    let cargo = sc.uav.cargo_kg;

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
            .measured
            .length_m
    };

    // Split into flights along the order: estimates first, then the planned legs. Range
    // used is the length plus, without an energy model, loiter time at cruise speed.
    let used = |leg_len: f64, pts: &[usize]| -> f64 {
        if fuel.is_some() {
            leg_len
        } else {
            leg_len + pts.iter().map(|&p| loiter[p] * cruise).sum::<f64>()
        }
    };
    // Whether a flight over `pts` fits by the estimates.
    let fits_estimated = |pts: &[usize], last: bool| -> bool {
        let seq = flight_places(pts, last, n);
        let length: f64 = seq.windows(2).map(|w| est[w[0]][w[1]]).sum();
        match &fuel {
            None => estimated_use(&est, pts, last, &loiter, cruise, n) <= range,
            Some(f) => {
                let e = estimated.borrow();
                let shape = |a: usize, b: usize| estimate_shape(&e[a][b], places[a], places[b]);
                length <= range && f.fits(&f.fly(&seq, &shape), cargo)
            }
        }
    };
    // Why a flight over `pts` does not fit by its planned legs' `length` and paths, if not.
    let over = |planned: &Planned, pts: &[usize], last: bool, length: f64| -> Option<String> {
        if used(length, pts) > range {
            return Some(format!(
                "needs {:.0} m of range (flight there and back plus loiter), more than the {:.0} m the UAV has with {} kg of cargo",
                used(length, pts),
                range,
                cargo
            ));
        }
        let f = fuel.as_ref()?;
        let seq = flight_places(pts, last, n);
        let shape = |a: usize, b: usize| -> Shape {
            planned
                .get(&(a, b))
                .map_or((Vec::new(), 1.0), |p| (p.measured.path.clone(), 1.0))
        };
        let u = f.fly(&seq, &shape);
        let e = f.report(&u, cargo);
        if !e.within_battery {
            return Some(format!(
                "needs {:.0} Wh (flight there and back plus hover), more than the {:.0} Wh the battery gives above its {:.0} % reserve",
                u.energy_wh,
                f.usable_wh - f.reserve_wh,
                e.reserve_pct
            ));
        }
        if !e.within_airspeed {
            return Some(format!(
                "needs an airspeed of {:.1} m/s against the wind, more than the UAV's {:.1} m/s",
                e.max_airspeed_mps, f.model.spec.max_airspeed_mps
            ));
        }
        (!e.within_tank).then(|| {
            format!(
                "sprays or drops {:.2} kg, more than the {} kg of cargo it takes off with",
                u.payload_kg, cargo
            )
        })
    };
    let mut flights: Vec<Vec<usize>> = greedy_split(&order, &fits_estimated);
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
            if let Some(why) = over(&planned, &flights[f], f + 1 == flights.len(), len) {
                if flights[f].len() > 1 {
                    // Move the last point to the front of the next flight if that still fits
                    // by the estimates, else to a flight of its own right after this one.
                    // Points only move to later flights, keeping the order: this ends.
                    let last = flights[f].pop().unwrap_or_default();
                    let mut with = vec![last];
                    with.extend_from_slice(flights.get(f + 1).map_or(&[][..], |v| v));
                    let fits =
                        f + 1 < flights.len() && fits_estimated(&with, f + 2 == flights.len());
                    if fits {
                        flights[f + 1] = with;
                    } else {
                        flights.insert(f + 1, vec![last]);
                    }
                    moved = true;
                    break;
                }
                problem = Some(format!("{} alone {why}", names[flights[f][0] + 1]));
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
        let mut flown = FlightUse::default();
        let mut mass = fuel.as_ref().map_or(0.0, |f| f.takeoff_kg);
        for w in seq.windows(2) {
            plan_leg(&mut planned, w[0], w[1], observer);
            let Some(p) = planned.remove(&(w[0], w[1])) else {
                continue;
            };
            length += p.measured.length_m;
            let energy = fuel.as_ref().map(|f| {
                let (st, m) = f.step(&(p.measured.path.clone(), 1.0), w[1], mass);
                mass = m;
                flown.energy_wh += st.fly.energy_wh + st.hover.energy_wh;
                flown.payload_kg += st.payload_kg;
                flown.steps.push(st);
                LegEnergy {
                    energy_wh: st.fly.energy_wh,
                    hover_wh: st.hover.energy_wh,
                    mass_kg: st.mass_kg,
                    payload_used_kg: st.payload_kg,
                    battery_left_pct: f.pct(f.usable_wh - flown.energy_wh),
                    max_airspeed_mps: st.fly.max_airspeed_mps.max(st.hover.max_airspeed_mps),
                    time_s: st.fly.time_s + st.hover.time_s,
                }
            });
            idx.push(legs.len());
            legs.push(Leg {
                from: names[w[0]].clone(),
                to: names[w[1]].clone(),
                flight: f,
                estimate_m: est[w[0]][w[1]],
                estimate: estimated.borrow()[w[0]][w[1]].kind,
                warm_start: warm(w[0], w[1]),
                energy,
                field: None,
                spray_segments: Vec::new(),
                keep: Vec::new(),
                plan: p,
            });
        }
        flown.landing_kg = mass;
        let loiter_s: f64 = pts.iter().map(|&p| loiter[p]).sum();
        let range_used_m = used(length, pts);
        let energy = fuel.as_ref().map(|fl| fl.report(&flown, cargo));
        report_flights.push(Flight {
            legs: idx,
            points: pts.clone(),
            length_m: length,
            loiter_s,
            range_used_m,
            within_range: range_used_m <= range,
            energy,
            resumes_at: (f > 0)
                .then(|| pts.first().map(|&p| names[p + 1].clone()))
                .flatten(),
        });
    }
    let plan = join(planner, job, &legs, &report_flights, range);
    let energy = fuel
        .as_ref()
        .zip(table.as_ref())
        .map(|(f, t)| MissionEnergy {
            usable_wh: f.usable_wh,
            reserve_wh: f.reserve_wh,
            estimated_tour_wh: t.tour(f, &order),
            shortest_order_wh: t.tour(f, &shortest),
            shortest_order: shortest.clone(),
            energy_wh: report_flights
                .iter()
                .filter_map(|x| x.energy.as_ref())
                .map(|e| e.energy_wh)
                .sum(),
        });
    MissionPlan {
        plan,
        mission: MissionReport {
            order,
            ordering,
            ordered_by: if fuel.is_some() { "energy" } else { "length" },
            exact_max: sc.mission.exact_max,
            estimated_tour_m: tour_estimate,
            range_m: range,
            split: report_flights.len() > 1,
            flights: report_flights,
            energy,
            problem,
        },
        legs,
        coverage: None,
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
fn estimates(planner: &LegPlanner, places: &[Point], range: f64) -> Vec<Vec<Estimate>> {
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
fn estimate_pair(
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
const LAZY_ROUNDS: usize = 8;

/// Estimates for a mission of many points: every pair starts at its straight-line distance
/// (a lower bound of any estimate); then, round after round, the order and the flights are
/// found on the current estimates and the pairs they use are estimated for real, until they
/// use no pair left unestimated (or after [`LAZY_ROUNDS`]). Work grows with the points the
/// tour visits, not with the square of their number.
fn lazy_estimates(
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
    held_karp_by(pins, est.len() - 1, 0.0, &|a, b, _| (est[a][b], 0.0))
}

/// [`held_karp`] over steps: `step(a, b, state)` is the cost of going from place `a` to
/// place `b` and the state after it (the mass on board, for energy), `start` the state at
/// the start, `end` the last place. Each subset and last point keeps its cheapest way and
/// that way's state: exact when the state after a subset does not depend on the way (length;
/// energy with doses only), a heuristic otherwise (leg spraying).
fn held_karp_by(
    pins: &[Option<usize>],
    end: usize,
    start: f64,
    step: &dyn Fn(usize, usize, f64) -> (f64, f64),
) -> Vec<usize> {
    let n = pins.len();
    // The point pinned at each position, if any.
    let mut at_pos = vec![None; n + 1];
    for (p, o) in pins.iter().enumerate() {
        if let Some(o) = o {
            at_pos[*o] = Some(p);
        }
    }
    let full = 1usize << n;
    let mut best = vec![f64::INFINITY; full * n];
    let mut state = vec![start; full * n];
    let mut from = vec![usize::MAX; full * n];
    let allowed = |p: usize, pos: usize| match (pins[p], at_pos[pos]) {
        (Some(o), _) => o == pos,
        (None, Some(_)) => false,
        (None, None) => true,
    };
    for p in 0..n {
        if allowed(p, 1) {
            let (c, st) = step(0, p + 1, start);
            best[(1 << p) * n + p] = c;
            state[(1 << p) * n + p] = st;
        }
    }
    for mask in 1..full {
        let pos = mask.count_ones() as usize;
        for last in 0..n {
            let cur = best[mask * n + last];
            if mask & (1 << last) == 0 || !cur.is_finite() {
                continue;
            }
            let here = state[mask * n + last];
            for next in 0..n {
                if mask & (1 << next) != 0 || !allowed(next, pos + 1) {
                    continue;
                }
                let m2 = mask | (1 << next);
                let (d, st) = step(last + 1, next + 1, here);
                let c = cur + d;
                if c < best[m2 * n + next] {
                    best[m2 * n + next] = c;
                    state[m2 * n + next] = st;
                    from[m2 * n + next] = last;
                }
            }
        }
    }
    let mask = full - 1;
    let total = |a: usize| best[mask * n + a] + step(a + 1, end, state[mask * n + a]).0;
    let mut last = (0..n)
        .min_by(|&a, &b| total(a).total_cmp(&total(b)))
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

/// Splits the order into flights that return to the start, each one that `fits` (given
/// its points and whether it is the last flight, which ends at the end place).
fn greedy_split(order: &[usize], fits: &dyn Fn(&[usize], bool) -> bool) -> Vec<Vec<usize>> {
    let mut flights: Vec<Vec<usize>> = Vec::new();
    let mut cur: Vec<usize> = Vec::new();
    for (k, &p) in order.iter().enumerate() {
        let last = k + 1 == order.len();
        let mut with = cur.clone();
        with.push(p);
        if cur.is_empty() || fits(&with, last) {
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

/// With `[uav.energy]`, a single plan's energy: its path flown from start to goal with the
/// take-off mass, and the rules it breaks (a landing below the reserve is an `energy`
/// violation, more airspeed than the UAV has an `airspeed` one); `None` without an energy
/// model.
pub fn flight_energy(planner: &LegPlanner, plan: &Plan) -> Option<(FlightEnergy, Vec<Violation>)> {
    let sc = planner.scenario();
    let fuel = Fuel::of(sc, &[])?;
    let path = &plan.measured.path;
    if planner.problem().is_none() || path.len() < 2 {
        return None;
    }
    let shape = |_: usize, _: usize| -> Shape { (path.clone(), 1.0) };
    let u = fuel.fly(&[0, 1], &shape);
    let e = fuel.report(&u, sc.uav.cargo_kg);
    let mut violations = Vec::new();
    let length = plan.measured.length_m;
    let end = path[path.len() - 1];
    if !e.within_battery {
        let wh = u.energy_wh - (fuel.usable_wh - fuel.reserve_wh);
        violations.push(Violation {
            kind: ViolationKind::Energy,
            object: None,
            from_m: 0.0,
            to_m: length,
            at: end,
            amount: wh,
            unit: "Wh",
            message: format!(
                "the flight lands with {:.1} % of the battery, below the {:.0} % reserve ({wh:.0} Wh short)",
                e.landing_battery_pct, e.reserve_pct
            ),
        });
    }
    if !e.within_airspeed {
        violations.push(airspeed_violation(
            "the flight".into(),
            e.max_airspeed_mps,
            fuel.model.spec.max_airspeed_mps,
            length,
            end,
        ));
    }
    Some((e, violations))
}

/// A flight (`who`) that needs more airspeed than the UAV has.
fn airspeed_violation(who: String, needed: f64, max: f64, length: f64, at: Point) -> Violation {
    Violation {
        kind: ViolationKind::Energy,
        object: None,
        from_m: 0.0,
        to_m: length,
        at,
        amount: needed - max,
        unit: "m/s",
        message: format!(
            "{who} needs an airspeed of {needed:.1} m/s to hold its track against the wind, more than the UAV's {max:.1} m/s"
        ),
    }
}

/// A leg's shape for energy: its path and a factor on its energy (20 for an unreachable
/// pair, as its estimated length; see the module docs).
type Shape = (Vec<Point>, f64);

/// The shape of a pair's estimate from `p` to `q`.
fn estimate_shape(e: &Estimate, p: Point, q: Point) -> Shape {
    match e.kind {
        EstimateKind::Zero => (Vec::new(), 1.0),
        EstimateKind::Unreachable => (vec![p, q], 20.0),
        EstimateKind::Distance => (vec![p, q], 1.0),
        _ => (e.path.clone(), 1.0),
    }
}

/// The energy side of a mission (with `[uav.energy]`): what each leg and stop costs with
/// the mass the UAV carries there.
pub(crate) struct Fuel {
    pub(crate) model: crate::world::energy::EnergyModel,
    /// Usable battery energy and what must be left at landing, Wh.
    pub(crate) usable_wh: f64,
    pub(crate) reserve_wh: f64,
    /// Mass empty and at take-off (the tank filled for every flight), kg.
    pub(crate) empty_kg: f64,
    pub(crate) takeoff_kg: f64,
    /// Per point: dose, spray rate on the leg to it (kg/m), loiter, altitude.
    dose: Vec<f64>,
    spray: Vec<f64>,
    loiter: Vec<f64>,
    z: Vec<f64>,
}

/// What one leg and the stop at its end take.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Step {
    pub(crate) fly: crate::world::energy::Use,
    pub(crate) hover: crate::world::energy::Use,
    /// Mass at the leg's start, kg.
    pub(crate) mass_kg: f64,
    /// Cargo sprayed on the leg and dropped at the stop, as asked (not clamped), kg.
    pub(crate) payload_kg: f64,
}

/// What a flight takes, step by step.
#[derive(Debug, Clone, Default)]
pub(crate) struct FlightUse {
    pub(crate) steps: Vec<Step>,
    pub(crate) energy_wh: f64,
    pub(crate) payload_kg: f64,
    pub(crate) landing_kg: f64,
}

impl Fuel {
    pub(crate) fn of(sc: &crate::scenario::Scenario, points: &[Point]) -> Option<Self> {
        let model = crate::world::energy::EnergyModel::new(
            sc.uav.energy?,
            sc.wind.clone(),
            sc.mission.cruise_speed_mps,
        );
        let spec = model.spec;
        Some(Self {
            usable_wh: spec.usable_wh(),
            reserve_wh: spec.reserve_wh(),
            empty_kg: sc.uav.mass_kg,
            takeoff_kg: sc.uav.mass_kg + sc.uav.cargo_kg,
            dose: sc.inspection_points.iter().map(|p| p.payload_kg).collect(),
            spray: sc
                .inspection_points
                .iter()
                .map(|p| p.spray_kg_per_km / 1000.0)
                .collect(),
            loiter: sc.inspection_points.iter().map(|p| p.loiter_s).collect(),
            z: points.iter().map(|p| p[2]).collect(),
            model,
        })
    }

    /// Flying to place `to` over `shape` from mass `mass`, then its stop (hover, dose).
    /// Returns the step and the mass after it.
    fn step(&self, shape: &Shape, to: usize, mass: f64) -> (Step, f64) {
        let point = (1..=self.dose.len()).contains(&to).then(|| to - 1);
        let rate = point.map_or(0.0, |p| self.spray[p]);
        let (mut fly, mut m) = self.model.path(&shape.0, mass, rate, self.empty_kg);
        fly.energy_wh *= shape.1;
        fly.time_s *= shape.1;
        let mut payload = rate * crate::path::length(&shape.0);
        let mut hover = crate::world::energy::Use::default();
        if let Some(p) = point {
            hover = self.model.hover(self.loiter[p], self.z[p], m);
            payload += self.dose[p];
            m = (m - self.dose[p]).max(self.empty_kg);
        }
        (
            Step {
                fly,
                hover,
                mass_kg: mass,
                payload_kg: payload,
            },
            m,
        )
    }

    /// A flight over the places `seq` (start first), each leg's shape from `shape`.
    fn fly(&self, seq: &[usize], shape: &dyn Fn(usize, usize) -> Shape) -> FlightUse {
        let mut u = FlightUse {
            landing_kg: self.takeoff_kg,
            ..Default::default()
        };
        for w in seq.windows(2) {
            let (st, m) = self.step(&shape(w[0], w[1]), w[1], u.landing_kg);
            u.energy_wh += st.fly.energy_wh + st.hover.energy_wh;
            u.payload_kg += st.payload_kg;
            u.landing_kg = m;
            u.steps.push(st);
        }
        u
    }

    /// Whether a flight's use keeps the reserve, the cargo and the largest airspeed.
    pub(crate) fn fits(&self, u: &FlightUse, cargo_kg: f64) -> bool {
        let e = self.report(u, cargo_kg);
        e.within_battery && e.within_tank && e.within_airspeed
    }

    pub(crate) fn pct(&self, wh: f64) -> f64 {
        100.0 * wh / self.usable_wh
    }

    /// A flight's report of what it took.
    pub(crate) fn report(&self, u: &FlightUse, cargo_kg: f64) -> FlightEnergy {
        let airspeed = u
            .steps
            .iter()
            .map(|s| s.fly.max_airspeed_mps.max(s.hover.max_airspeed_mps))
            .fold(0.0, f64::max);
        FlightEnergy {
            energy_wh: u.energy_wh,
            hover_wh: u.steps.iter().map(|s| s.hover.energy_wh).sum(),
            landing_battery_pct: self.pct(self.usable_wh - u.energy_wh),
            reserve_pct: self.pct(self.reserve_wh),
            within_battery: u.energy_wh <= self.usable_wh - self.reserve_wh,
            payload_used_kg: u.payload_kg,
            payload_kg: cargo_kg,
            within_tank: u.payload_kg <= cargo_kg + 1e-9,
            mass_kg: [self.takeoff_kg, u.landing_kg],
            max_airspeed_mps: airspeed,
            within_airspeed: airspeed <= self.model.spec.max_airspeed_mps,
            time_s: u.steps.iter().map(|s| s.fly.time_s + s.hover.time_s).sum(),
        }
    }
}

/// Leg energies by the estimates as functions of the mass at the leg's start, for ordering:
/// each pair's energy at the take-off, mid and empty mass, interpolated by the quadratic
/// through them (exact at those masses; the final numbers are computed along the paths).
struct EnergyTable {
    masses: [f64; 3],
    /// `[a][b]`: energy at each of `masses`, Wh, and the spray on the leg, kg.
    legs: Vec<Vec<([f64; 3], f64)>>,
    /// Per point: the energy of its hover at each of `masses`, Wh.
    hover: Vec<[f64; 3]>,
}

impl EnergyTable {
    fn new(fuel: &Fuel, est: &[Vec<Estimate>], places: &[Point]) -> Self {
        let (hi, lo) = (fuel.takeoff_kg, fuel.empty_kg);
        let masses = [hi, 0.5 * (hi + lo), lo];
        let legs = (0..places.len())
            .map(|a| {
                (0..places.len())
                    .map(|b| {
                        let shape = estimate_shape(&est[a][b], places[a], places[b]);
                        let rate = if (1..=fuel.dose.len()).contains(&b) {
                            fuel.spray[b - 1]
                        } else {
                            0.0
                        };
                        let e = masses
                            .map(|m| fuel.model.path(&shape.0, m, rate, lo).0.energy_wh * shape.1);
                        (e, rate * crate::path::length(&shape.0))
                    })
                    .collect()
            })
            .collect();
        let hover = (0..fuel.dose.len())
            .map(|p| masses.map(|m| fuel.model.hover(fuel.loiter[p], fuel.z[p], m).energy_wh))
            .collect();
        Self {
            masses,
            legs,
            hover,
        }
    }

    /// The quadratic through `e` at `masses`, at `mass`.
    fn at(&self, e: [f64; 3], mass: f64) -> f64 {
        let [m0, m1, m2] = self.masses;
        if m0 - m2 > 1e-9 {
            let l0 = (mass - m1) * (mass - m2) / ((m0 - m1) * (m0 - m2));
            let l1 = (mass - m0) * (mass - m2) / ((m1 - m0) * (m1 - m2));
            let l2 = (mass - m0) * (mass - m1) / ((m2 - m0) * (m2 - m1));
            e[0] * l0 + e[1] * l1 + e[2] * l2
        } else {
            e[0]
        }
    }

    /// Energy from `a` to `b` starting with `mass`, and the mass on arrival.
    fn leg(&self, a: usize, b: usize, mass: f64, empty: f64) -> (f64, f64) {
        let (e, sprayed) = self.legs[a][b];
        (self.at(e, mass), (mass - sprayed).max(empty))
    }

    /// One step of the tour, place `a` to place `b` with `mass` (for [`held_karp`] and the
    /// local search): leg, hover and dose at `b`.
    fn step(&self, fuel: &Fuel, a: usize, b: usize, mass: f64) -> (f64, f64) {
        let (mut wh, mut m) = self.leg(a, b, mass, fuel.empty_kg);
        if (1..=fuel.dose.len()).contains(&b) {
            let p = b - 1;
            wh += self.at(self.hover[p], m);
            m = (m - fuel.dose[p]).max(fuel.empty_kg);
        }
        (wh, m)
    }

    /// The estimated energy of visiting `order` as one flight (no refills).
    fn tour(&self, fuel: &Fuel, order: &[usize]) -> f64 {
        let end = self.legs.len() - 1;
        let (mut at, mut mass, mut total) = (0, fuel.takeoff_kg, 0.0);
        for &p in order.iter().chain(std::iter::once(&usize::MAX)) {
            let to = if p == usize::MAX { end } else { p + 1 };
            let (wh, m) = self.step(fuel, at, to, mass);
            total += wh;
            mass = m;
            at = to;
        }
        total
    }
}

/// Improves `order` by 2-opt and Or-opt moves (chains of 1-3 points) while one lowers
/// `cost` of the whole order and keeps the pins, each move scored by the whole order (the
/// energy of a leg depends on what was sprayed before it, so moves are not scored by the
/// edges they change). At most `passes` passes.
fn polish(
    mut order: Vec<usize>,
    pins: &[Option<usize>],
    cost: &dyn Fn(&[usize]) -> f64,
    passes: usize,
) -> Vec<usize> {
    let n = order.len();
    let mut best = cost(&order);
    for _ in 0..passes {
        let mut improved = false;
        let try_move = |cand: Vec<usize>, order: &mut Vec<usize>, best: &mut f64| {
            if respects(&cand, pins) {
                let c = cost(&cand);
                if c < *best - 1e-9 {
                    *order = cand;
                    *best = c;
                    return true;
                }
            }
            false
        };
        for i in 0..n {
            for j in i + 1..n {
                let mut cand = order.clone();
                cand[i..=j].reverse();
                improved |= try_move(cand, &mut order, &mut best);
            }
        }
        for len in 1..=3.min(n) {
            for i in 0..=n - len {
                for j in 0..=n - len {
                    if j == i {
                        continue;
                    }
                    let mut cand = order.clone();
                    let chain: Vec<usize> = cand.drain(i..i + len).collect();
                    let at = j.min(cand.len());
                    cand.splice(at..at, chain);
                    improved |= try_move(cand, &mut order, &mut best);
                }
            }
        }
        if !improved {
            break;
        }
    }
    order
}

/// Most points whose energy order is polished by [`polish`] (a pass costs O(n³) steps:
/// 60 points, 13 million).
const POLISH_MAX: usize = 60;

/// The whole flight as one plan: legs joined in order, terms summed, then every flight
/// checked against the range, the battery and the tank.
pub(crate) fn join(
    planner: &LegPlanner,
    job: &Job,
    legs: &[Leg],
    flights: &[Flight],
    range: f64,
) -> Plan {
    let sc = planner.scenario();
    let mut measured = Measured::joined(
        legs.iter()
            .map(|l| (&l.plan.measured, format!("leg {} -> {}", l.from, l.to))),
        sc.planner.sample_spacing_m,
    );
    for v in flight_violations(sc, flights, &measured, range) {
        measured.add_violation(v);
    }
    let summary = RunSummary::joined(
        sc.planner.particles,
        sc.planner.convergence_tol,
        legs.iter().map(|l| &l.plan.run),
    );
    Plan::assemble(
        sc,
        planner.source().cloned(),
        job,
        measured,
        summary,
        Vec::new(),
    )
}

/// The rules the mission's flights break: a flight longer than the range, one that lands
/// below the battery's reserve, needs more airspeed than the UAV has, or sprays more than
/// its tank; `m` is the joined path.
fn flight_violations(
    sc: &crate::scenario::Scenario,
    flights: &[Flight],
    m: &Measured,
    range: f64,
) -> Vec<Violation> {
    let mut out = Vec::new();
    for (i, f) in flights.iter().enumerate() {
        if !f.within_range {
            let at = m.path.last().copied().unwrap_or(sc.start.position);
            out.push(Violation {
                kind: ViolationKind::Length,
                object: None,
                from_m: 0.0,
                to_m: m.length_m,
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
        }
        let Some(e) = &f.energy else { continue };
        let at = m.path.last().copied().unwrap_or(sc.start.position);
        if !e.within_battery {
            let short = e.reserve_pct - e.landing_battery_pct;
            let wh = sc.uav.energy.map_or(0.0, |s| s.usable_wh()) * short / 100.0;
            out.push(Violation {
                kind: ViolationKind::Energy,
                object: None,
                from_m: 0.0,
                to_m: m.length_m,
                at,
                amount: wh,
                unit: "Wh",
                message: format!(
                    "flight {} lands with {:.1} % of the battery, below the {:.0} % reserve ({wh:.0} Wh short)",
                    i + 1,
                    e.landing_battery_pct,
                    e.reserve_pct
                ),
            });
        }
        if !e.within_airspeed {
            let max = sc.uav.energy.map_or(0.0, |s| s.max_airspeed_mps);
            out.push(airspeed_violation(
                format!("flight {}", i + 1),
                e.max_airspeed_mps,
                max,
                m.length_m,
                at,
            ));
        }
        if !e.within_tank {
            out.push(Violation {
                kind: ViolationKind::Tank,
                object: None,
                from_m: 0.0,
                to_m: m.length_m,
                at,
                amount: e.payload_used_kg - e.payload_kg,
                unit: "kg",
                message: format!(
                    "flight {} sprays or drops {:.2} kg, more than the {} kg of cargo it takes off with",
                    i + 1,
                    e.payload_used_kg,
                    e.payload_kg
                ),
            });
        }
    }
    out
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
        let split = |loiter: &[f64], range: f64| {
            greedy_split(&order, &|pts: &[usize], last: bool| {
                estimated_use(&est, pts, last, loiter, 10.0, 3) <= range
            })
        };
        // 0 -> 1000 -> 2000 -> 0 is 4000; adding the third point makes 2000 + 3606 + 3000.
        assert_eq!(split(&[0.0; 3], 6500.0), vec![vec![0, 1], vec![2]]);
        // Loiter uses range too: 300 s at 10 m/s at the second point makes 7000 m.
        assert_eq!(
            split(&[0.0, 300.0, 0.0], 6500.0),
            vec![vec![0], vec![1], vec![2]]
        );
        assert_eq!(split(&[0.0, 300.0, 0.0], 7500.0), vec![vec![0, 1], vec![2]]);
        assert_eq!(split(&[0.0; 3], 100_000.0), vec![vec![0, 1, 2]]);
    }
}
