//! A coverage mission's swaths in flying order split into flights: greedily by the
//! estimates, then checked with the planned transits; and the legs of each flight.

use super::order::Choice;
use super::work::{fly_onto, sampled, Work};
use super::{straight, Coverage, NOTHING_TO_SPRAY};
use crate::leg::LegPlanner;
use crate::mission::fuel::{FlightUse, Fuel};
use crate::optim::Observer;
use crate::path::Point;
use crate::report::mission::{EstimateKind, Flight, Leg, LegEnergy};
use crate::report::{Plan, RunSummary};
use crate::scenario::Job;

/// Two ends of a transit: the swath it leaves and the swath it reaches (`None`: the start,
/// or home).
pub(super) type Key = (Option<usize>, Option<usize>);

/// The swaths of a coverage mission in flying order, the transits between them (planned
/// once per pair of ends), and which turns within a field can be flown as they are.
pub(super) struct Swaths<'c, 'a> {
    cov: &'c Coverage<'a>,
    pub(super) all: Vec<Work>,
    turn_ok: Vec<bool>,
    /// Each transit planned once: its plan and the waypoints an export keeps of it.
    transits: std::cell::RefCell<std::collections::BTreeMap<Key, (Plan, Vec<usize>)>>,
}

impl<'c, 'a> Swaths<'c, 'a> {
    pub(super) fn new(cov: &'c Coverage<'a>, order: &[Choice]) -> Self {
        let all: Vec<Work> = order
            .iter()
            .flat_map(|&(f, rev)| cov.works_of(f, rev).to_vec())
            .collect();
        // The way from swath `i - 1` to swath `i` within a field: the turn, unless a
        // straight segment of it breaks a rule, then a transit.
        let spacing = cov.sc.planner.sample_spacing_m;
        let turn_ok: Vec<bool> = (0..all.len())
            .map(|i| {
                if !(i > 0 && all[i - 1].field == all[i].field) {
                    return true;
                }
                let mut scratch = crate::model::cost::Scratch::default();
                let p = all[i].turn_path_from(all[i - 1].end());
                p.windows(2).all(|w| {
                    crate::model::waypoints::segment_ok(
                        &cov.problem.cost,
                        w[0],
                        w[1],
                        spacing,
                        &mut scratch,
                    )
                })
            })
            .collect();
        Swaths {
            cov,
            all,
            turn_ok,
            transits: Default::default(),
        }
    }

    pub(super) fn end_of(&self, k: Option<usize>) -> Point {
        k.map_or(self.cov.home, |i| self.all[i].end())
    }

    pub(super) fn start_of(&self, k: Option<usize>) -> Point {
        k.map_or(self.cov.home, |i| self.all[i].start())
    }

    /// The transit `key`, planned by the scenario's algorithm with a seed of its ends.
    pub(super) fn transit(&self, key: Key, observer: &mut dyn Observer) -> Plan {
        self.planned(key, observer).0
    }

    /// [`Swaths::transit`] and the indices of its path an export keeps: with its own height,
    /// the waypoints its own floor needs, so that an export's straight lines (checked
    /// against `uav.min_agl_m`) keep it too; none otherwise.
    fn planned(&self, key: Key, observer: &mut dyn Observer) -> (Plan, Vec<usize>) {
        self.transits
            .borrow_mut()
            .entry(key)
            .or_insert_with(|| {
                let job = self.cov.job;
                let salt =
                    key.0.map_or(0, |i| i + 1) as u64 * 100_003 + key.1.map_or(0, |i| i + 1) as u64;
                let j = Job {
                    algorithm: job.algorithm,
                    seed: job.seed.wrapping_add(salt.wrapping_mul(7919)),
                    budget: job.budget,
                    initial_paths: Vec::new(),
                };
                let leg = self.transit_planner(key);
                let plan = leg.plan_leg(&j, observer);
                let keep = match leg.problem() {
                    Some(problem)
                        if problem.cost.uav.transit.is_some() && plan.measured.feasible =>
                    {
                        crate::model::waypoints::thin(
                            &problem.cost,
                            &plan.measured.path,
                            self.cov.planner.scenario().planner.sample_spacing_m,
                            crate::model::waypoints::ThinSpec::default(),
                        )
                        .map(|t| t.indices)
                        .unwrap_or_default()
                    }
                    _ => Vec::new(),
                };
                (plan, keep)
            })
            .clone()
    }

    /// The planner of transit `key`: transits to and from the start and between fields
    /// keep their own height (`mission.transit_agl_m`); a way between two swaths of one
    /// field keeps the field's.
    fn transit_planner(&self, key: Key) -> LegPlanner {
        let (a, b) = (self.end_of(key.0), self.start_of(key.1));
        let leg = self.cov.planner.leg(a, b, self.cov.range);
        let field = |k: Option<usize>| k.map(|i| self.all[i].field);
        let between = key.0.is_none() || key.1.is_none() || field(key.0) != field(key.1);
        match self.cov.planner.scenario().mission.transit_agl_m {
            Some(h) if between => leg.with_transit_floor(h),
            _ => leg,
        }
    }

    /// Whether a swath follows its field's previous swath in the same flight.
    pub(super) fn same_field(&self, i: usize) -> bool {
        i > 0 && self.all[i - 1].field == self.all[i].field
    }

    /// Whether swath `i` is reached from swath `prev` of the same flight by its turn (else
    /// by a transit).
    pub(super) fn joined(&self, prev: Option<usize>, i: usize) -> bool {
        prev.is_some_and(|p| p + 1 == i && self.same_field(i) && self.turn_ok[i])
    }

    pub(super) fn kg_of(&self, i: usize) -> f64 {
        self.cov.fields[self.all[i].field].spec.kg_per_m()
    }

    pub(super) fn ff(&self, i: usize) -> Option<&Fuel> {
        self.cov.field_fuel[self.all[i].field].as_ref()
    }

    /// Swath `i` flown after `prev` onto a flight's use and length: the turn there, or the
    /// way `way` gives, then the swath.
    pub(super) fn add_swath(
        &self,
        u: &mut FlightUse,
        length: &mut f64,
        prev: Option<usize>,
        i: usize,
        way: &mut dyn FnMut(Key) -> Vec<Point>,
    ) {
        let all = &self.all;
        let (p, fu) = if self.joined(prev, i) {
            (all[i].turn_path_from(all[i - 1].end()), self.ff(i))
        } else {
            (way((prev, Some(i))), self.cov.fuel.as_ref())
        };
        fly_onto(u, fu, &p, &[], 0.0);
        *length += crate::path::length(&p);
        fly_onto(u, self.ff(i), &all[i].path, &all[i].spray, self.kg_of(i));
        *length += crate::path::length(&all[i].path);
    }

    /// The way home from `prev` onto a flight's use and length.
    pub(super) fn add_home(
        &self,
        u: &mut FlightUse,
        length: &mut f64,
        prev: Option<usize>,
        way: &mut dyn FnMut(Key) -> Vec<Point>,
    ) {
        let p = way((prev, None));
        fly_onto(u, self.cov.fuel.as_ref(), &p, &[], 0.0);
        *length += crate::path::length(&p);
    }

    pub(super) fn fresh(&self) -> FlightUse {
        FlightUse {
            landing_kg: self.cov.fuel.as_ref().map_or(0.0, |f| f.takeoff_kg),
            ..Default::default()
        }
    }

    /// What flying the swaths `seq` (one flight) takes, the ways out, between fields and
    /// home from `way`.
    pub(super) fn fly(
        &self,
        seq: &[usize],
        way: &mut dyn FnMut(Key) -> Vec<Point>,
    ) -> (FlightUse, f64) {
        let (mut u, mut length) = (self.fresh(), 0.0);
        let mut prev: Option<usize> = None;
        for &i in seq {
            self.add_swath(&mut u, &mut length, prev, i, way);
            prev = Some(i);
        }
        self.add_home(&mut u, &mut length, prev, way);
        (u, length)
    }

    pub(super) fn fits(&self, u: &FlightUse, length: f64) -> bool {
        let (range, cargo) = (self.cov.range, self.cov.cargo);
        length <= range * (1.0 + 1e-9)
            && u.payload_kg <= cargo + 1e-9
            && self.cov.fuel.as_ref().is_none_or(|f| f.fits(u, cargo))
    }

    /// How much of the tightest limit (range, tank, battery above its reserve) a flight
    /// takes.
    fn share(&self, u: &FlightUse, length: f64) -> f64 {
        let (range, cargo) = (self.cov.range, self.cov.cargo);
        let mut s = length / range;
        if cargo > 0.0 {
            s = s.max(u.payload_kg / cargo);
        }
        if let Some(f) = &self.cov.fuel {
            let room = f.usable_wh - f.reserve_wh;
            if room > 0.0 {
                s = s.max(u.energy_wh / room);
            }
        }
        s
    }

    /// The flights made even (module docs, step 4): swaths moved across each split, from
    /// the end of one flight to the start of the next or back, while the larger share of the
    /// two (by the estimates) falls and both still fit. The number of flights is kept.
    pub(super) fn balance(&self, flights: &mut [Vec<usize>]) {
        let mut way = |key: Key| vec![self.end_of(key.0), self.start_of(key.1)];
        let mut share = |seq: &[usize]| -> Option<f64> {
            let (u, l) = self.fly(seq, &mut way);
            self.fits(&u, l).then(|| self.share(&u, l))
        };
        let n = flights.len();
        for _ in 0..4 * n {
            let mut moved = false;
            for k in (0..n.saturating_sub(1)).rev() {
                while let (Some(a), Some(b)) = (share(&flights[k]), share(&flights[k + 1])) {
                    let now = a.max(b);
                    let mut best: Option<(f64, bool)> = None;
                    // Forward: the last swath of flight k becomes the first of k + 1.
                    if flights[k].len() > 1 {
                        let mut x = flights[k].clone();
                        let last = x.pop().unwrap_or_default();
                        let mut y = vec![last];
                        y.extend_from_slice(&flights[k + 1]);
                        if let (Some(sa), Some(sb)) = (share(&x), share(&y)) {
                            best = Some((sa.max(sb), true));
                        }
                    }
                    // Back: the first swath of flight k + 1 becomes the last of k.
                    if flights[k + 1].len() > 1 {
                        let mut x = flights[k].clone();
                        x.push(flights[k + 1][0]);
                        let y = flights[k + 1][1..].to_vec();
                        if let (Some(sa), Some(sb)) = (share(&x), share(&y)) {
                            if best.is_none_or(|(m, _)| sa.max(sb) < m) {
                                best = Some((sa.max(sb), false));
                            }
                        }
                    }
                    match best {
                        Some((m, forward)) if m < now - 1e-9 => {
                            if forward {
                                if let Some(last) = flights[k].pop() {
                                    flights[k + 1].insert(0, last);
                                }
                            } else {
                                let first = flights[k + 1].remove(0);
                                flights[k].push(first);
                            }
                            moved = true;
                        }
                        _ => break,
                    }
                }
            }
            if !moved {
                break;
            }
        }
    }

    /// Greedy flights by the estimates (module docs, step 4): a swath joins the current
    /// flight while the flight with it and the straight way home fits.
    pub(super) fn greedy_flights(&self) -> (Vec<Vec<usize>>, Option<String>) {
        let mut by_line = |key: Key| vec![self.end_of(key.0), self.start_of(key.1)];
        let mut flights: Vec<Vec<usize>> = Vec::new();
        // The current flight: its swaths, and what they take without the way home (extended
        // a swath at a time, not flown again from the start).
        let mut cur: Vec<usize> = Vec::new();
        let (mut cur_use, mut cur_len) = (self.fresh(), 0.0);
        let problem_text: Option<String> =
            self.all.is_empty().then(|| NOTHING_TO_SPRAY.to_string());
        for i in 0..self.all.len() {
            let (mut with, mut with_len) = (cur_use.clone(), cur_len);
            let prev = cur.last().copied();
            self.add_swath(&mut with, &mut with_len, prev, i, &mut by_line);
            let (mut back, mut back_len) = (with.clone(), with_len);
            self.add_home(&mut back, &mut back_len, Some(i), &mut by_line);
            if cur.is_empty() || self.fits(&back, back_len) {
                cur.push(i);
                (cur_use, cur_len) = (with, with_len);
            } else {
                flights.push(std::mem::take(&mut cur));
                (cur_use, cur_len) = (self.fresh(), 0.0);
                self.add_swath(&mut cur_use, &mut cur_len, None, i, &mut by_line);
                cur.push(i);
            }
        }
        if !cur.is_empty() {
            flights.push(cur);
        }
        (flights, problem_text)
    }

    /// The ends of the transits a flight over swaths `f` needs.
    pub(super) fn ways(&self, f: &[usize]) -> Vec<Key> {
        let mut keys = Vec::new();
        let mut prev: Option<usize> = None;
        for &i in f {
            if !self.joined(prev, i) {
                keys.push((prev, Some(i)));
            }
            prev = Some(i);
        }
        keys.push((prev, None));
        keys
    }

    /// Plans the transits and checks every flight with them; a flight that does not fit
    /// hands its last swath to the next flight; a swath that alone does not fit is the
    /// mission's problem.
    pub(super) fn check_flights(
        &self,
        flights: &mut Vec<Vec<usize>>,
        problem_text: &mut Option<String>,
        observer: &mut dyn Observer,
    ) {
        let cov = self.cov;
        let mut rounds = 0;
        loop {
            rounds += 1;
            let mut moved = false;
            for k in 0..flights.len() {
                for key in self.ways(&flights[k]) {
                    self.transit(key, observer);
                }
                let (u, l) = self.fly(&flights[k], &mut |key| {
                    self.transit(key, &mut ()).measured.path
                });
                if self.fits(&u, l) {
                    continue;
                }
                if flights[k].len() > 1 && rounds < 4 * self.all.len() + 4 {
                    let last = flights[k].pop().unwrap_or_default();
                    if k + 1 < flights.len() {
                        flights[k + 1].insert(0, last);
                    } else {
                        flights.push(vec![last]);
                    }
                    moved = true;
                    break;
                }
                let w = &self.all[flights[k][0]];
                problem_text.get_or_insert_with(|| {
                    format!(
                        "{} alone does not fit one flight (there and back: {:.0} m of {:.0} m range, {:.2} kg of {} kg cargo{})",
                        w.label(&cov.fields[w.field].spec.name),
                        l,
                        cov.range,
                        u.payload_kg,
                        cov.cargo,
                        cov.fuel.as_ref().map_or(String::new(), |f| format!(
                            ", {:.0} Wh of the {:.0} Wh above the reserve",
                            u.energy_wh,
                            f.usable_wh - f.reserve_wh
                        ))
                    )
                });
            }
            if !moved {
                break;
            }
        }
    }

    /// A leg's or a transit's name end: a swath of a field, or the start.
    pub(super) fn name(&self, i: Option<usize>) -> String {
        i.map_or("start".to_string(), |i| {
            self.all[i].label(&self.cov.fields[self.all[i].field].spec.name)
        })
    }

    /// The energy of a leg along `path` onto a flight's use.
    pub(super) fn energy_leg(
        &self,
        path: &[Point],
        spray: &[[usize; 2]],
        kg: f64,
        fu: Option<&Fuel>,
        u: &mut FlightUse,
    ) -> Option<LegEnergy> {
        let before = u.energy_wh;
        let st = fly_onto(u, fu, path, spray, kg);
        self.cov.fuel.as_ref().map(|fl| LegEnergy {
            energy_wh: st.fly.energy_wh,
            hover_wh: 0.0,
            mass_kg: st.mass_kg,
            payload_used_kg: st.payload_kg,
            battery_left_pct: fl.pct(fl.usable_wh - before - st.fly.energy_wh),
            max_airspeed_mps: st.fly.max_airspeed_mps,
            time_s: st.fly.time_s,
        })
    }

    /// The leg that sprays the consecutive swaths `chunk` of one field in flight `k`: the
    /// swaths and their turns, sampled at the scenario's spacing (the cost model's bounds
    /// hold between samples that close), the pattern's points kept as the waypoints an
    /// export writes.
    pub(super) fn swath_leg(&self, chunk: &[usize], k: usize, u: &mut FlightUse) -> Leg {
        let (all, cov) = (&self.all, self.cov);
        let mut path: Vec<Point> = all[chunk[0]].path.clone();
        let mut spray: Vec<[usize; 2]> = all[chunk[0]].spray.clone();
        for &i in &chunk[1..] {
            path.extend(all[i].turn_path_from(all[i - 1].end()).into_iter().skip(1));
            let off = path.len() - 1;
            spray.extend(all[i].spray.iter().map(|r| [r[0] + off, r[1] + off]));
            path.extend(all[i].path.iter().skip(1).copied());
        }
        let fi = all[chunk[0]].field;
        let (path, keep) = sampled(&path, cov.sc.planner.sample_spacing_m);
        let spray: Vec<[usize; 2]> = spray.iter().map(|r| [keep[r[0]], keep[r[1]]]).collect();
        let spec = &cov.fields[fi].spec;
        let energy = self.energy_leg(
            &path,
            &spray,
            spec.kg_per_m(),
            cov.field_fuel[fi].as_ref(),
            u,
        );
        let measured = cov
            .problem
            .with_endpoints(path[0], path[path.len() - 1], cov.range)
            .measure_path(path.clone(), Vec::new());
        let sc = cov.sc;
        let plan = Plan::assemble(
            sc,
            cov.planner.source().cloned(),
            cov.job,
            measured,
            RunSummary::none(sc),
            Vec::new(),
        );
        Leg {
            from: self.name(Some(chunk[0])),
            to: all[chunk[chunk.len() - 1]].label(&spec.name),
            flight: k,
            estimate_m: plan.measured.length_m,
            estimate: EstimateKind::Distance,
            warm_start: false,
            energy,
            field: Some(spec.name.clone()),
            spray_segments: spray,
            keep,
            plan,
        }
    }

    /// The transit leg of flight `k` from swath `from` (none: the start) to swath `to`
    /// (none: home).
    pub(super) fn transit_leg(
        &self,
        from: Option<usize>,
        to: Option<usize>,
        k: usize,
        u: &mut FlightUse,
    ) -> Leg {
        let (p, keep) = self.planned((from, to), &mut ());
        let energy = self.energy_leg(&p.measured.path, &[], 0.0, self.cov.fuel.as_ref(), u);
        Leg {
            from: self.name(from),
            to: self.name(to),
            flight: k,
            estimate_m: straight(self.end_of(from), self.start_of(to)),
            estimate: EstimateKind::Distance,
            warm_start: false,
            energy,
            field: None,
            spray_segments: Vec::new(),
            keep,
            plan: p,
        }
    }

    /// The legs in flying order (module docs, step 5): per flight, a transit to each run of
    /// a field's consecutive swaths, the run as one leg, and the transit home; each
    /// flight's report and the cargo it sprays.
    pub(super) fn legs(&self, flights: &[Vec<usize>]) -> (Vec<Leg>, Vec<Flight>, Vec<f64>) {
        let mut legs: Vec<Leg> = Vec::new();
        let mut report_flights: Vec<Flight> = Vec::new();
        let mut flight_payload: Vec<f64> = Vec::new();
        for (k, f) in flights.iter().enumerate() {
            let mut idx = Vec::new();
            let mut u = self.fresh();
            let mut length = 0.0;
            let mut push = |leg: Leg, legs: &mut Vec<Leg>| {
                length += leg.plan.measured.length_m;
                idx.push(legs.len());
                legs.push(leg);
            };
            let mut prev: Option<usize> = None;
            let mut chunk: Vec<usize> = Vec::new();
            for &i in f {
                if !self.joined(prev, i) {
                    if !chunk.is_empty() {
                        push(self.swath_leg(&chunk, k, &mut u), &mut legs);
                        chunk.clear();
                    }
                    push(self.transit_leg(prev, Some(i), k, &mut u), &mut legs);
                }
                chunk.push(i);
                prev = Some(i);
            }
            if !chunk.is_empty() {
                push(self.swath_leg(&chunk, k, &mut u), &mut legs);
            }
            push(self.transit_leg(prev, None, k, &mut u), &mut legs);
            let range = self.cov.range;
            let energy = self
                .cov
                .fuel
                .as_ref()
                .map(|fl| fl.report(&u, self.cov.cargo));
            flight_payload.push(u.payload_kg);
            report_flights.push(Flight {
                legs: idx,
                points: Vec::new(),
                length_m: length,
                loiter_s: 0.0,
                range_used_m: length,
                within_range: length <= range * (1.0 + 1e-9),
                energy,
                resumes_at: (k > 0).then(|| self.name(f.first().copied())),
            });
        }
        (legs, report_flights, flight_payload)
    }

    /// The tour's estimated length: straight transits and the swaths.
    pub(super) fn estimated_tour_m(&self) -> f64 {
        let home = self.cov.home;
        let mut at = home;
        let mut t = 0.0;
        for w in &self.all {
            t += straight(at, w.start()) + crate::path::length(&w.path);
            at = w.end();
        }
        t + straight(at, home)
    }
}
