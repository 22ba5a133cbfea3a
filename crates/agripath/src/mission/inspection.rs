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
use crate::mission::estimate::{
    estimate_pair, estimate_shape, estimates, lazy_estimates, Estimate, Shape,
};
use crate::mission::fuel::{EnergyTable, FlightUse, Fuel};
use crate::mission::join::join;
use crate::mission::tour::{
    estimated_use, flight_places, greedy_split, held_karp_by, order_points, polish, tour_length,
    POLISH_MAX,
};
use crate::optim::Observer;
use crate::path::Point;
use crate::report::mission::{
    EstimateKind, Flight, Leg, LegEnergy, MissionEnergy, MissionPlan, MissionReport, Ordering,
};
use crate::report::Plan;
use crate::scenario::{Job, Loaded};

/// Plans the scenario's inspection mission with `algorithm` from `seed`; `observer` sees
/// every leg's iterations in turn.
pub fn plan(planner: &LegPlanner, job: &Job, observer: &mut dyn Observer) -> MissionPlan {
    let tour = Tour::new(planner, job);
    let (order, shortest, ordering) = tour.order();
    let mut planned = Planned::new();
    let (flights, problem) = tour.split(&order, &mut planned, observer);
    let (legs, report_flights) = tour.legs(&flights, &mut planned, observer);
    let sc = tour.sc;
    let plan = join(planner, job, &legs, &report_flights, tour.range);
    let energy = tour
        .fuel
        .as_ref()
        .zip(tour.table.as_ref())
        .map(|(f, t)| MissionEnergy {
            usable_wh: f.usable_wh,
            reserve_wh: f.reserve_wh,
            estimated_tour_wh: t.tour(f, &order),
            shortest_order_wh: t.tour(f, &shortest),
            shortest_order: shortest.clone(),
            energy_wh: Flight::energy_wh_of(&report_flights),
        });
    MissionPlan {
        plan,
        mission: MissionReport {
            estimated_tour_m: tour_length(&tour.est, &order),
            order,
            ordering,
            ordered_by: if tour.fuel.is_some() {
                "energy"
            } else {
                "length"
            },
            exact_max: sc.mission.exact_max,
            range_m: tour.range,
            split: report_flights.len() > 1,
            flights: report_flights,
            energy,
            problem,
        },
        legs,
        coverage: None,
    }
}

/// Legs planned once per pair of places; a flight's check reads their lengths and the
/// assembly takes each plan out (no pair is flown twice).
type Planned = std::collections::BTreeMap<(usize, usize), Plan>;

/// An inspection tour being planned: its places (0 = start, 1..=n the points, n + 1 the
/// goal, or the start again when returning), their names, the leg estimates (made lazily
/// beyond `exact_max` points), and the range, loiter and energy model flights are split by.
struct Tour<'a> {
    planner: &'a LegPlanner,
    job: &'a Job,
    sc: &'a Loaded,
    n: usize,
    places: Vec<Point>,
    names: Vec<String>,
    range: f64,
    pins: Vec<Option<usize>>,
    loiter: Vec<f64>,
    cruise: f64,
    cargo: f64,
    estimated: std::cell::RefCell<Vec<Vec<Estimate>>>,
    /// The estimates' lengths as first made (the order and the split read these).
    est: Vec<Vec<f64>>,
    fuel: Option<Fuel>,
    table: Option<EnergyTable>,
}

impl<'a> Tour<'a> {
    fn new(planner: &'a LegPlanner, job: &'a Job) -> Self {
        let sc = planner.scenario();
        let points = sc.inspection_positions();
        let n = points.len();
        let home = sc.start.position;
        let back = sc.mission.return_to_start;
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
        // Up to `exact_max` points every pair is estimated (the exact order needs them
        // all); beyond, only the pairs the tour and its flights use (lazy_estimates).
        let estimated = if n <= sc.mission.exact_max {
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
        };
        let est: Vec<Vec<f64>> = estimated
            .iter()
            .map(|row| row.iter().map(|e| e.length_m).collect())
            .collect();
        // With an energy model the order minimises the estimated tour's energy instead.
        let fuel = Fuel::of(sc, &points);
        let table = fuel
            .as_ref()
            .map(|f| EnergyTable::new(f, &estimated, &places));
        Tour {
            planner,
            job,
            sc,
            n,
            places,
            names,
            range,
            pins,
            loiter,
            cruise,
            cargo: sc.uav.cargo_kg,
            estimated: std::cell::RefCell::new(estimated),
            est,
            fuel,
            table,
        }
    }

    /// The visiting order, the shortest order, and how the order was found: by length, or
    /// with an energy model by the estimated tour's energy (never worse by energy than the
    /// shortest order).
    fn order(&self) -> (Vec<usize>, Vec<usize>, Ordering) {
        let n = self.n;
        let (shortest, ordering) = order_points(&self.est, &self.pins, self.sc.mission.exact_max);
        let order = match (&self.fuel, &self.table) {
            (Some(f), Some(t)) if ordering != Ordering::Fixed => {
                let order = if ordering == Ordering::Exact {
                    held_karp_by(&self.pins, n + 1, f.takeoff_kg, &|a, b, m| {
                        t.step(f, a, b, m)
                    })
                } else {
                    shortest.clone()
                };
                let order = if n <= POLISH_MAX {
                    polish(order, &self.pins, &|o| t.tour(f, o), 20)
                } else {
                    order
                };
                if t.tour(f, &order) <= t.tour(f, &shortest) {
                    order
                } else {
                    shortest.clone()
                }
            }
            _ => shortest.clone(),
        };
        (order, shortest, ordering)
    }

    /// The estimate of a pair, made now if the tour had not needed it before.
    fn ensure(&self, a: usize, b: usize) {
        let missing = self.estimated.borrow()[a][b].kind == EstimateKind::Distance;
        if missing {
            let e = estimate_pair(self.planner, &self.places, self.range, a, b);
            let mut back = e.clone();
            back.path.reverse();
            let mut m = self.estimated.borrow_mut();
            m[b][a] = back;
            m[a][b] = e;
        }
    }

    /// Whether the leg from `a` to `b` starts warm: when asked and its estimate has a path
    /// to start from.
    fn warm(&self, a: usize, b: usize) -> bool {
        self.sc.mission.warm_start && !self.estimated.borrow()[a][b].path.is_empty()
    }

    /// The job of the leg from `a` to `b`: its own seed, fixed by its two places.
    fn leg_job(&self, a: usize, b: usize) -> Job {
        self.ensure(a, b);
        Job {
            algorithm: self.job.algorithm,
            seed: self
                .job
                .seed
                .wrapping_add((a * (self.n + 2) + b) as u64 * 7919),
            budget: self.job.budget,
            initial_paths: if self.warm(a, b) {
                vec![self.estimated.borrow()[a][b].path.clone()]
            } else {
                Vec::new()
            },
        }
    }

    /// Plans the leg from `a` to `b` unless it is planned; its length.
    fn plan_leg(
        &self,
        planned: &mut Planned,
        a: usize,
        b: usize,
        observer: &mut dyn Observer,
    ) -> f64 {
        planned
            .entry((a, b))
            .or_insert_with(|| {
                self.planner
                    .leg(self.places[a], self.places[b], self.range)
                    .plan_leg(&self.leg_job(a, b), observer)
            })
            .measured
            .length_m
    }

    /// Range a flight over `pts` uses for legs of `leg_len`: the length plus, without an
    /// energy model, loiter time at cruise speed.
    fn used(&self, leg_len: f64, pts: &[usize]) -> f64 {
        if self.fuel.is_some() {
            leg_len
        } else {
            leg_len
                + pts
                    .iter()
                    .map(|&p| self.loiter[p] * self.cruise)
                    .sum::<f64>()
        }
    }

    /// Whether a flight over `pts` fits by the estimates.
    fn fits_estimated(&self, pts: &[usize], last: bool) -> bool {
        let n = self.n;
        let seq = flight_places(pts, last, n);
        let length: f64 = seq.windows(2).map(|w| self.est[w[0]][w[1]]).sum();
        match &self.fuel {
            None => estimated_use(&self.est, pts, last, &self.loiter, self.cruise, n) <= self.range,
            Some(f) => {
                let e = self.estimated.borrow();
                let shape =
                    |a: usize, b: usize| estimate_shape(&e[a][b], self.places[a], self.places[b]);
                length <= self.range && f.fits(&f.fly(&seq, &shape), self.cargo)
            }
        }
    }

    /// Why a flight over `pts` does not fit by its planned legs' `length` and paths, if
    /// not.
    fn over(&self, planned: &Planned, pts: &[usize], last: bool, length: f64) -> Option<String> {
        let (range, cargo) = (self.range, self.cargo);
        if self.used(length, pts) > range {
            return Some(format!(
                "needs {:.0} m of range (flight there and back plus loiter), more than the {:.0} m the UAV has with {} kg of cargo",
                self.used(length, pts),
                range,
                cargo
            ));
        }
        let f = self.fuel.as_ref()?;
        let seq = flight_places(pts, last, self.n);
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
    }

    /// The order split into flights: greedily by the estimates, then checked with the
    /// planned legs (a flight they overrun hands its last point on); the problem of a
    /// point that cannot be flown alone.
    fn split(
        &self,
        order: &[usize],
        planned: &mut Planned,
        observer: &mut dyn Observer,
    ) -> (Vec<Vec<usize>>, Option<String>) {
        let n = self.n;
        let mut flights: Vec<Vec<usize>> = greedy_split(order, &|pts: &[usize], last: bool| {
            self.fits_estimated(pts, last)
        });
        if n > self.sc.mission.exact_max {
            self.plan_side_by_side(&flights, planned);
        }
        let mut problems: Vec<String> = Vec::new();
        loop {
            let mut moved = false;
            // The points that cannot be flown alone, as the last pass finds them.
            problems.clear();
            for f in 0..flights.len() {
                let legs = flight_places(&flights[f], f + 1 == flights.len(), n);
                let len: f64 = legs
                    .windows(2)
                    .map(|w| self.plan_leg(planned, w[0], w[1], observer))
                    .sum();
                if let Some(why) = self.over(planned, &flights[f], f + 1 == flights.len(), len) {
                    if flights[f].len() > 1 {
                        // Move the last point to the front of the next flight if that still
                        // fits by the estimates, else to a flight of its own right after
                        // this one. Points only move to later flights, keeping the order:
                        // this ends.
                        let last = flights[f].pop().unwrap_or_default();
                        let mut with = vec![last];
                        with.extend_from_slice(flights.get(f + 1).map_or(&[][..], |v| v));
                        let fits = f + 1 < flights.len()
                            && self.fits_estimated(&with, f + 2 == flights.len());
                        if fits {
                            flights[f + 1] = with;
                        } else {
                            flights.insert(f + 1, vec![last]);
                        }
                        moved = true;
                        break;
                    }
                    // One point, no other split: its legs again, held to the range.
                    let last = f + 1 == flights.len();
                    if self.tighten(planned, &flights[f], last, len, observer) {
                        moved = true;
                        break;
                    }
                    problems.push(format!("{} alone {why}", self.names[flights[f][0] + 1]));
                }
            }
            if !moved {
                break;
            }
        }
        let problem = (!problems.is_empty()).then(|| problems.join("; "));
        (flights, problem)
    }

    /// A flight over its range by its planned legs (of `length` in all): each leg planned
    /// again with its path limit cut by the flight's share over the range, so that the
    /// length rule, not the cost's balance of length and height, shapes it; kept when every
    /// new leg is feasible and the flight then fits (by [`Tour::over`]). Whether it does.
    /// Only the range is held this way: a flight over its battery or tank is not.
    fn tighten(
        &self,
        planned: &mut Planned,
        pts: &[usize],
        last: bool,
        length: f64,
        observer: &mut dyn Observer,
    ) -> bool {
        let loiter = self.used(length, pts) - length;
        let allowed = self.range - loiter;
        if allowed <= 0.0 || length <= 0.0 || length <= allowed {
            return false;
        }
        let scale = allowed / length;
        let seq = flight_places(pts, last, self.n);
        let mut again: Vec<((usize, usize), Plan)> = Vec::new();
        for w in seq.windows(2) {
            let (a, b) = (w[0], w[1]);
            let Some(old) = planned.get(&(a, b)) else {
                return false;
            };
            let limit = old.measured.length_m * scale;
            let plan = self
                .planner
                .leg(self.places[a], self.places[b], limit)
                .plan_leg(&self.leg_job(a, b), observer);
            if !plan.measured.feasible {
                return false;
            }
            again.push(((a, b), plan));
        }
        // In place, the old legs put back when the flight still does not fit.
        let total: f64 = again.iter().map(|(_, p)| p.measured.length_m).sum();
        let old: Vec<((usize, usize), Option<Plan>)> = again
            .into_iter()
            .map(|(key, plan)| (key, planned.insert(key, plan)))
            .collect();
        if self.over(planned, pts, last, total).is_none() {
            return true;
        }
        for (key, plan) in old {
            if let Some(p) = plan {
                planned.insert(key, p);
            }
        }
        false
    }

    /// A large mission plans the legs of its first split side by side (each leg's plan is
    /// fixed by its seed, so the same as one by one); the observer sees only legs planned
    /// after them. Up to `exact_max` points legs are planned one by one, observed.
    fn plan_side_by_side(&self, flights: &[Vec<usize>], planned: &mut Planned) {
        use rayon::prelude::*;
        let mut pairs: Vec<(usize, usize)> = Vec::new();
        for (f, pts) in flights.iter().enumerate() {
            for w in flight_places(pts, f + 1 == flights.len(), self.n).windows(2) {
                if !pairs.contains(&(w[0], w[1])) {
                    pairs.push((w[0], w[1]));
                }
            }
        }
        let jobs: Vec<((usize, usize), Job)> = pairs
            .iter()
            .map(|&(a, b)| ((a, b), self.leg_job(a, b)))
            .collect();
        let (planner, places, range) = (self.planner, &self.places, self.range);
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

    /// The legs in flying order and each flight's report.
    fn legs(
        &self,
        flights: &[Vec<usize>],
        planned: &mut Planned,
        observer: &mut dyn Observer,
    ) -> (Vec<Leg>, Vec<Flight>) {
        let mut legs = Vec::new();
        let mut report_flights = Vec::new();
        for (f, pts) in flights.iter().enumerate() {
            let seq = flight_places(pts, f + 1 == flights.len(), self.n);
            let mut idx = Vec::new();
            let mut length = 0.0;
            let mut flown = FlightUse::default();
            let mut mass = self.fuel.as_ref().map_or(0.0, |f| f.takeoff_kg);
            for w in seq.windows(2) {
                self.plan_leg(planned, w[0], w[1], observer);
                let Some(p) = planned.remove(&(w[0], w[1])) else {
                    continue;
                };
                length += p.measured.length_m;
                let energy = self
                    .fuel
                    .as_ref()
                    .map(|fl| self.leg_energy(fl, &p, w[1], &mut mass, &mut flown));
                idx.push(legs.len());
                legs.push(Leg {
                    from: self.names[w[0]].clone(),
                    to: self.names[w[1]].clone(),
                    flight: f,
                    estimate_m: self.est[w[0]][w[1]],
                    estimate: self.estimated.borrow()[w[0]][w[1]].kind,
                    warm_start: self.warm(w[0], w[1]),
                    energy,
                    field: None,
                    spray_segments: Vec::new(),
                    keep: Vec::new(),
                    plan: p,
                });
            }
            flown.landing_kg = mass;
            let loiter_s: f64 = pts.iter().map(|&p| self.loiter[p]).sum();
            let range_used_m = self.used(length, pts);
            let energy = self.fuel.as_ref().map(|fl| fl.report(&flown, self.cargo));
            report_flights.push(Flight {
                legs: idx,
                points: pts.clone(),
                length_m: length,
                loiter_s,
                range_used_m,
                within_range: range_used_m <= self.range,
                energy,
                resumes_at: (f > 0)
                    .then(|| pts.first().map(|&p| self.names[p + 1].clone()))
                    .flatten(),
            });
        }
        (legs, report_flights)
    }

    /// The energy of a leg flown to place `to` with `mass` aboard (then what is left),
    /// added to the flight so far.
    fn leg_energy(
        &self,
        f: &Fuel,
        p: &Plan,
        to: usize,
        mass: &mut f64,
        flown: &mut FlightUse,
    ) -> LegEnergy {
        let (st, m) = f.step(&(p.measured.path.clone(), 1.0), to, *mass);
        *mass = m;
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
    }
}
