//! Coverage missions: the fields of a scenario covered by their patterns
//! ([`crate::mission::pattern`]) at their height above the terrain, joined by transits that the
//! scenario's algorithm (`auto` by default) plans in 3D, split into flights by battery, tank
//! and range (docs/coverage.md).
//!
//! 1. **Fields** in the local frame (outlines given in longitude/latitude converted through
//!    `[geo]`); keep-out cylinders and scanned obstacles within `margin_m` of a field become
//!    its cut-outs (their radius plus the margin).
//! 2. **Patterns**, each entered nearest the start; every swath and turn follows the terrain.
//!    A turn whose straight segment breaks a rule (a keep-out, the terrain) is planned like a
//!    transit instead.
//! 3. **Order** of the fields and the direction each is flown: exhaustive over orders and
//!    directions up to [`EXACT_FIELDS`] fields (the estimated energy of the whole mission as
//!    one flight with `[uav.energy]`, else the transits' straight-line length), nearest first
//!    beyond.
//! 4. **Flights**: swaths are added to a flight while its energy (flown so far, plus the swath,
//!    plus the straight way home), its length and its cargo fit; then the transits are planned
//!    and every flight checked with them: a flight that no longer fits hands its last swath to
//!    the next flight. A flight after the first resumes at the next swath.
//! 5. **Report**: each field's sprayable area, covered and overlap fractions (a raster of the
//!    sprayed strips, [`coverage_stats`]), swaths, turns, sprayed length and the index ranges
//!    of `path` where the sprayer is on.

use crate::mission::pattern;

use crate::world::field::{Field, P2};

use crate::leg::LegPlanner;
use crate::mission::fuel::{FlightUse, Fuel, Step};
use crate::mission::pattern::Pattern;
use crate::model::problem::Problem;
use crate::optim::Observer;
use crate::path::Point;
use crate::report::coverage::{CoverageReport, FieldCoverage};
use crate::report::mission::{EstimateKind, LegEnergy};
use crate::report::mission::{Flight, Leg, MissionEnergy, MissionPlan, MissionReport, Ordering};
use crate::report::{Plan, RunSummary, Violation, ViolationKind};
use crate::scenario::{Job, Loaded};
use crate::world::energy::Use;

/// Up to this many fields the order is found by trying every order and direction.
pub const EXACT_FIELDS: usize = 6;

/// The scenario's fields in the local frame with their cut-outs (module docs, step 1).
pub fn fields(planner: &LegPlanner) -> Vec<Field> {
    let sc = planner.scenario();
    let frame = sc.geo.clone().map(crate::geo::GeoFrame::new);
    let mut obstacles: Vec<(P2, f64)> = sc
        .threats
        .cylinders
        .iter()
        .map(|c| (c.center, c.radius_m))
        .collect();
    if let Some(g) = &sc.data.obstacles {
        obstacles.extend(g.report().clusters.iter().map(|c| (c.center, c.radius_m)));
    }
    sc.fields
        .iter()
        .enumerate()
        .map(|(i, f)| {
            let read = sc.data.field_outlines.get(i).and_then(Option::as_ref);
            let lonlat = !f.polygon_lonlat.is_empty() || read.is_some();
            let local = |pts: &[P2]| -> Vec<P2> {
                if !lonlat {
                    pts.to_vec()
                } else {
                    pts.iter()
                        .map(|p| {
                            let l = frame
                                .as_ref()
                                .map_or([p[0], p[1], 0.0], |fr| fr.to_local([p[1], p[0], 0.0]));
                            [l[0], l[1]]
                        })
                        .collect()
                }
            };
            let (outer, holes): (Vec<P2>, Vec<Vec<P2>>) = match read {
                Some(o) => (local(&o.outer), o.holes.iter().map(|h| local(h)).collect()),
                None if lonlat => (
                    local(&f.polygon_lonlat),
                    f.holes.iter().map(|h| local(h)).collect(),
                ),
                None => (f.polygon.clone(), f.holes.clone()),
            };
            let cutouts = obstacles
                .iter()
                .filter(|(c, r)| {
                    crate::world::field::inside(*c, &outer)
                        || edge_distance(*c, &outer) < r + f.margin_m
                })
                .map(|&(c, r)| (c, r + f.margin_m))
                .collect();
            Field {
                spec: f.clone(),
                outer,
                holes,
                cutouts,
            }
        })
        .collect()
}

/// Distance from `p` to the outline of `poly`.
fn edge_distance(p: P2, poly: &[P2]) -> f64 {
    let n = poly.len();
    (0..n)
        .map(|i| {
            let (a, b) = (poly[i], poly[(i + 1) % n]);
            let ab = [b[0] - a[0], b[1] - a[1]];
            let l2 = ab[0] * ab[0] + ab[1] * ab[1];
            let t = if l2 > 0.0 {
                (((p[0] - a[0]) * ab[0] + (p[1] - a[1]) * ab[1]) / l2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            (p[0] - a[0] - t * ab[0]).hypot(p[1] - a[1] - t * ab[1])
        })
        .fold(f64::INFINITY, f64::min)
}

/// One swath ready to fly: its 3D path (start first) and where the sprayer is on.
#[derive(Debug, Clone)]
struct Work {
    field: usize,
    /// The swath's number in its field's flying order (0-based).
    swath: usize,
    path: Vec<Point>,
    /// Index ranges into `path` sprayed.
    spray: Vec<[usize; 2]>,
    /// The way here from the previous swath of the same field (its points after that
    /// swath's end, this swath's start last); empty for a field's first swath.
    turn: Vec<Point>,
}

impl Work {
    fn start(&self) -> Point {
        self.path[0]
    }
    fn end(&self) -> Point {
        self.path[self.path.len() - 1]
    }
}

/// Cargo sprayed along `path` where `spray` says, flown from `mass`: the energy use (with
/// the model), the mass after and the cargo sprayed as asked.
fn fly_sprayed(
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
fn fly_onto(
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

/// The swaths of one field's pattern, terrain-followed (module docs, step 2).
fn works(problem: &Problem, field: &Field, index: usize, p: &Pattern) -> Vec<Work> {
    let terrain = &problem.cost.world.terrain;
    let height = |x: f64, y: f64| terrain.height(x, y);
    let s = &field.spec;
    // Follow within half the tolerance at the dense samples: the rest is the terrain's
    // curvature between them.
    let (agl, tol) = (s.agl_m, s.tolerance_m / 2.0);
    let at = |q: P2| -> Point { [q[0], q[1], height(q[0], q[1]) + agl] };
    let mut out: Vec<Work> = Vec::new();
    for (k, sw) in p.swaths.iter().enumerate() {
        let pieces = sw.spray_pieces(&p.frame);
        let mut path = vec![at(pieces[0].0)];
        let mut spray = Vec::new();
        let mut last = pieces[0].0;
        for (a, b) in pieces {
            if a != last {
                // The gap, with the sprayer off: straight, or around the cut-outs on the way.
                let mut from = last;
                for q in pattern::detour(last, a, &field.cutouts) {
                    path.extend(pattern::follow(from, q, agl, tol, &height));
                    from = q;
                }
            }
            let first = path.len() - 1;
            path.extend(pattern::follow(a, b, agl, tol, &height));
            spray.push([first, path.len() - 1]);
            last = b;
        }
        // From the previous swath's end, turning on the spot or on arcs of the turn radius.
        let turn = match (out.last(), k.checked_sub(1).map(|j| &p.swaths[j])) {
            (Some(prev), Some(prev_swath)) => {
                let e = prev.end();
                let (a, b) = prev_swath.ends(&p.frame);
                let len = (b[0] - a[0]).hypot(b[1] - a[1]).max(1e-9);
                let heading = [(b[0] - a[0]) / len, (b[1] - a[1]) / len];
                let mut from = [e[0], e[1]];
                let mut pts = Vec::new();
                for q in pattern::turn(from, heading, [path[0][0], path[0][1]], s.turn_radius_m) {
                    pts.extend(pattern::follow(from, q, agl, tol, &height));
                    from = q;
                }
                pts
            }
            _ => Vec::new(),
        };
        out.push(Work {
            field: index,
            swath: k,
            path,
            spray,
            turn,
        });
    }
    out
}

/// The same pattern flown from its end: swaths in reverse order, each reversed.
fn reversed(mut p: Pattern) -> Pattern {
    p.swaths.reverse();
    for s in &mut p.swaths {
        s.reversed = !s.reversed;
    }
    p
}

/// A field and whether it is flown from its pattern's end.
type Choice = (usize, bool);

/// The fields' order and directions (module docs, step 3): indices and whether each is flown
/// reversed; how it was found.
fn order_fields(
    patterns: &[(Pattern, Pattern)],
    home: P2,
    cost: &dyn Fn(&[Choice]) -> f64,
) -> (Vec<Choice>, Ordering) {
    let n = patterns.len();
    if n == 0 {
        return (Vec::new(), Ordering::Fixed);
    }
    if n <= EXACT_FIELDS {
        let mut best: (f64, Vec<Choice>) = (f64::INFINITY, Vec::new());
        let mut perm: Vec<usize> = (0..n).collect();
        permutations(&mut perm, 0, &mut |order: &[usize]| {
            for dirs in 0..(1usize << n) {
                let cand: Vec<Choice> = order
                    .iter()
                    .enumerate()
                    .map(|(k, &f)| (f, dirs >> k & 1 == 1))
                    .collect();
                let c = cost(&cand);
                if c < best.0 - 1e-9 {
                    best = (c, cand);
                }
            }
        });
        let how = if n == 1 {
            Ordering::Fixed
        } else {
            Ordering::Exact
        };
        return (best.1, how);
    }
    // Nearest first.
    let ends = |f: usize, rev: bool| -> (P2, P2) {
        let p = if rev { &patterns[f].1 } else { &patterns[f].0 };
        let (a, b) = (
            p.swaths[0].ends(&p.frame).0,
            p.swaths[p.swaths.len() - 1].ends(&p.frame).1,
        );
        (a, b)
    };
    let mut left: Vec<usize> = (0..n).collect();
    let mut at = home;
    let mut out = Vec::new();
    while !left.is_empty() {
        let mut best = (f64::INFINITY, 0, false);
        for (k, &f) in left.iter().enumerate() {
            for rev in [false, true] {
                let d = dist2(at, ends(f, rev).0);
                if d < best.0 {
                    best = (d, k, rev);
                }
            }
        }
        let f = left.remove(best.1);
        at = ends(f, best.2).1;
        out.push((f, best.2));
    }
    (out, Ordering::Heuristic)
}

fn permutations(v: &mut Vec<usize>, k: usize, visit: &mut dyn FnMut(&[usize])) {
    if k == v.len() {
        visit(v);
        return;
    }
    for i in k..v.len() {
        v.swap(k, i);
        permutations(v, k + 1, visit);
        v.swap(k, i);
    }
}

fn dist2(a: P2, b: P2) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// Plans a coverage mission (module docs) with `problem`, the planner's flight model.
pub fn plan(
    planner: &LegPlanner,
    problem: &Problem,
    job: &Job,
    observer: &mut dyn Observer,
) -> MissionPlan {
    let cov = Coverage::new(planner, problem, job);
    let (order, shortest, ordering) = cov.order();
    let swaths = Swaths::new(&cov, &order);
    let (mut flights, mut problem_text) = swaths.greedy_flights();
    swaths.check_flights(&mut flights, &mut problem_text, observer);
    let (legs, report_flights, flight_payload) = swaths.legs(&flights);
    let range = cov.range;
    let mut plan = crate::mission::join::join(planner, job, &legs, &report_flights, range);
    for v in cov.tank_violations(swaths.all.is_empty(), &flight_payload, &plan) {
        plan.add_violation(v);
    }
    let reports = cov.field_reports(&legs, &plan);
    let energy = cov.fuel.as_ref().map(|f| MissionEnergy {
        usable_wh: f.usable_wh,
        reserve_wh: f.reserve_wh,
        estimated_tour_wh: cov.estimate(&order),
        shortest_order_wh: cov.estimate(&shortest),
        shortest_order: shortest.iter().map(|x| x.0).collect(),
        energy_wh: report_flights
            .iter()
            .filter_map(|x| x.energy.as_ref())
            .map(|e| e.energy_wh)
            .sum(),
    });
    MissionPlan {
        plan,
        mission: MissionReport {
            order: order.iter().map(|x| x.0).collect(),
            ordering,
            ordered_by: if cov.fuel.is_some() {
                "energy"
            } else {
                "length"
            },
            exact_max: EXACT_FIELDS,
            estimated_tour_m: swaths.estimated_tour_m(),
            range_m: range,
            split: report_flights.len() > 1,
            flights: report_flights,
            energy,
            problem: problem_text,
        },
        legs,
        coverage: Some(CoverageReport { fields: reports }),
    }
}

/// A coverage mission being planned: its fields in the local frame, each field's pattern
/// entered nearest the start and the same flown from its end, and every field's swaths in
/// both directions with the energy model at the field's ground speed.
struct Coverage<'a> {
    planner: &'a LegPlanner,
    problem: &'a Problem,
    job: &'a Job,
    sc: &'a Loaded,
    home: Point,
    range: f64,
    cargo: f64,
    fuel: Option<Fuel>,
    fields: Vec<Field>,
    patterns: Vec<(Pattern, Pattern)>,
    field_fuel: Vec<Option<Fuel>>,
    built: Vec<(Vec<Work>, Vec<Work>)>,
}

fn straight(a: Point, b: Point) -> f64 {
    crate::path::length(&[a, b])
}

impl<'a> Coverage<'a> {
    fn new(planner: &'a LegPlanner, problem: &'a Problem, job: &'a Job) -> Self {
        let sc = planner.scenario();
        let home = sc.start.position;
        let fields = fields(planner);
        let h2 = [home[0], home[1]];
        let patterns: Vec<(Pattern, Pattern)> = fields
            .iter()
            .map(|f| {
                let p = pattern::pattern(f, h2);
                (p.clone(), reversed(p))
            })
            .collect();
        let field_fuel: Vec<Option<Fuel>> = fields
            .iter()
            .map(|f| {
                Fuel::of(sc, &[]).map(|mut fu| {
                    fu.model.ground_speed_mps =
                        f.spec.speed_mps.unwrap_or(sc.mission.cruise_speed_mps);
                    fu
                })
            })
            .collect();
        let built: Vec<(Vec<Work>, Vec<Work>)> = fields
            .iter()
            .enumerate()
            .map(|(i, f)| {
                (
                    works(problem, f, i, &patterns[i].0),
                    works(problem, f, i, &patterns[i].1),
                )
            })
            .collect();
        Coverage {
            planner,
            problem,
            job,
            sc,
            home,
            range: sc.flight_range_m(),
            cargo: sc.uav.cargo_kg,
            fuel: Fuel::of(sc, &[]),
            fields,
            patterns,
            field_fuel,
            built,
        }
    }

    /// The swaths of field `f`, flown from its end when `rev`.
    fn works_of(&self, f: usize, rev: bool) -> &[Work] {
        if rev {
            &self.built[f].1
        } else {
            &self.built[f].0
        }
    }

    /// The estimated energy (or transit length) of flying the fields in `order` as one
    /// flight.
    fn estimate(&self, order: &[Choice]) -> f64 {
        let home = self.home;
        let mut at = home;
        let mut total = 0.0;
        let mut mass = self.fuel.as_ref().map_or(0.0, |f| f.takeoff_kg);
        for &(f, rev) in order {
            let w = self.works_of(f, rev);
            let (first, last) = (w[0].start(), w[w.len() - 1].end());
            match &self.fuel {
                None => total += straight(at, first),
                Some(fu) => {
                    let (u, m) = fu.model.path(&[at, first], mass, 0.0, fu.empty_kg);
                    total += u.energy_wh;
                    mass = m;
                    let ff = self.field_fuel[f].as_ref();
                    let kg = self.fields[f].spec.kg_per_m();
                    for (k, x) in w.iter().enumerate() {
                        if k > 0 {
                            let turn = x.turn_path_from(w[k - 1].end());
                            let (u1, m1, _) = fly_sprayed(ff, &turn, &[], 0.0, mass);
                            total += u1.energy_wh;
                            mass = m1;
                        }
                        let (u2, m2, _) = fly_sprayed(ff, &x.path, &x.spray, kg, mass);
                        total += u2.energy_wh;
                        mass = m2;
                    }
                }
            }
            at = last;
        }
        total
            + match &self.fuel {
                None => straight(at, home),
                Some(fu) => {
                    fu.model
                        .path(&[at, home], mass, 0.0, fu.empty_kg)
                        .0
                        .energy_wh
                }
            }
    }

    /// The order of the fields and their directions (only fields with something to spray
    /// take part: a field wholly cut out has no swath), the shortest order by transit
    /// length, and how the order was found.
    fn order(&self) -> (Vec<Choice>, Vec<Choice>, Ordering) {
        let home = self.home;
        let h2 = [home[0], home[1]];
        let active: Vec<usize> = (0..self.fields.len())
            .filter(|&i| !self.built[i].0.is_empty())
            .collect();
        let active_patterns: Vec<(Pattern, Pattern)> =
            active.iter().map(|&i| self.patterns[i].clone()).collect();
        let to_fields =
            |o: &[Choice]| -> Vec<Choice> { o.iter().map(|&(k, r)| (active[k], r)).collect() };
        let (order, ordering) = order_fields(&active_patterns, h2, &|o: &[Choice]| {
            self.estimate(&to_fields(o))
        });
        let order = to_fields(&order);
        let shortest = if self.fuel.is_some() {
            let length_only = |o: &[Choice]| -> f64 {
                let mut at = home;
                let mut t = 0.0;
                for &(f, rev) in o {
                    let w = self.works_of(f, rev);
                    t += straight(at, w[0].start());
                    at = w[w.len() - 1].end();
                }
                t + straight(at, home)
            };
            to_fields(
                &order_fields(&active_patterns, h2, &|o: &[Choice]| {
                    length_only(&to_fields(o))
                })
                .0,
            )
        } else {
            order.clone()
        };
        (order, shortest, ordering)
    }

    /// The rules the joined plan breaks that its legs do not say: nothing to spray at all,
    /// and without an energy model (with one, `join` checks it) a flight that sprays more
    /// than its tank.
    fn tank_violations(
        &self,
        nothing: bool,
        flight_payload: &[f64],
        plan: &Plan,
    ) -> Vec<Violation> {
        let (home, cargo) = (self.home, self.cargo);
        let mut out = Vec::new();
        if nothing {
            out.push(Violation {
                kind: ViolationKind::Coverage,
                object: None,
                from_m: 0.0,
                to_m: 0.0,
                at: home,
                amount: 0.0,
                unit: "m",
                message: "no field has anything to spray (every swath is cut out)".into(),
            });
        }
        for (k, kg) in flight_payload.iter().enumerate() {
            if self.fuel.is_none() && *kg > cargo + 1e-9 {
                out.push(Violation {
                    kind: ViolationKind::Tank,
                    object: None,
                    from_m: 0.0,
                    to_m: plan.measured.length_m,
                    at: home,
                    amount: kg - cargo,
                    unit: "kg",
                    message: format!(
                        "flight {} sprays {kg:.2} kg, more than the {cargo} kg of cargo it takes off with",
                        k + 1
                    ),
                });
            }
        }
        out
    }

    /// Each field's report: area, covered and overlap fractions (a raster of the sprayed
    /// strips), swaths, turns, the sprayed length along the joined path and its ranges, the
    /// flights that spray it.
    fn field_reports(&self, legs: &[Leg], plan: &Plan) -> Vec<FieldCoverage> {
        let (by_field, in_flights) = spray_by_field(&self.fields, legs);
        self.fields
            .iter()
            .enumerate()
            .map(|(fi, f)| {
                let (p, _) = &self.patterns[fi];
                let pieces: Vec<(P2, P2)> = p
                    .swaths
                    .iter()
                    .flat_map(|s| s.spray_pieces(&p.frame))
                    .collect();
                let (area, covered, overlap) = coverage_stats(f, &pieces);
                // Flown with the sprayer on (3D, along the terrain).
                let spray_length: f64 = by_field[fi]
                    .iter()
                    .map(|r| crate::path::length(&plan.measured.path[r[0]..=r[1]]))
                    .sum();
                FieldCoverage {
                    name: f.spec.name.clone(),
                    area_m2: area,
                    covered_fraction: covered,
                    overlap_fraction: overlap,
                    requested_overlap: f.spec.overlap,
                    heading_deg: p.heading_deg,
                    swaths: p.swaths.len(),
                    turns: p.turns,
                    cells: p.cells,
                    spray_length_m: spray_length,
                    sprayed_kg: spray_length * f.spec.kg_per_m(),
                    agl_m: f.spec.agl_m,
                    tolerance_m: f.spec.tolerance_m,
                    spray_segments: by_field[fi].clone(),
                    flights: in_flights[fi].clone(),
                }
            })
            .collect()
    }
}

/// Spray ranges in the joined path, by field, and the flights that spray each field.
fn spray_by_field(fields: &[Field], legs: &[Leg]) -> (Vec<Vec<[usize; 2]>>, Vec<Vec<usize>>) {
    let mut by_field: Vec<Vec<[usize; 2]>> = vec![Vec::new(); fields.len()];
    let mut in_flights: Vec<Vec<usize>> = vec![Vec::new(); fields.len()];
    let mut joined_len = 0usize;
    let mut last: Option<Point> = None;
    for leg in legs {
        let p = &leg.plan.measured.path;
        // `join` drops a leg's first point where it repeats the previous leg's last.
        let base = if last.is_some() && last == p.first().copied() {
            joined_len - 1
        } else {
            joined_len
        };
        if let Some(name) = &leg.field {
            if let Some(fi) = fields.iter().position(|f| &f.spec.name == name) {
                by_field[fi].extend(
                    leg.spray_segments
                        .iter()
                        .map(|r| [r[0] + base, r[1] + base]),
                );
                if !in_flights[fi].contains(&leg.flight) {
                    in_flights[fi].push(leg.flight);
                }
            }
        }
        joined_len = base + p.len();
        last = p.last().copied();
    }
    (by_field, in_flights)
}

/// Two ends of a transit: the swath it leaves and the swath it reaches (`None`: the start,
/// or home).
type Key = (Option<usize>, Option<usize>);

/// The swaths of a coverage mission in flying order, the transits between them (planned
/// once per pair of ends), and which turns within a field can be flown as they are.
struct Swaths<'c, 'a> {
    cov: &'c Coverage<'a>,
    all: Vec<Work>,
    turn_ok: Vec<bool>,
    transits: std::cell::RefCell<std::collections::BTreeMap<Key, Plan>>,
}

impl<'c, 'a> Swaths<'c, 'a> {
    fn new(cov: &'c Coverage<'a>, order: &[Choice]) -> Self {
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

    fn end_of(&self, k: Option<usize>) -> Point {
        k.map_or(self.cov.home, |i| self.all[i].end())
    }

    fn start_of(&self, k: Option<usize>) -> Point {
        k.map_or(self.cov.home, |i| self.all[i].start())
    }

    /// The transit `key`, planned by the scenario's algorithm with a seed of its ends.
    fn transit(&self, key: Key, observer: &mut dyn Observer) -> Plan {
        let (a, b) = (self.end_of(key.0), self.start_of(key.1));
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
                self.cov
                    .planner
                    .leg(a, b, self.cov.range)
                    .plan_leg(&j, observer)
            })
            .clone()
    }

    /// Whether a swath follows its field's previous swath in the same flight.
    fn same_field(&self, i: usize) -> bool {
        i > 0 && self.all[i - 1].field == self.all[i].field
    }

    /// Whether swath `i` is reached from swath `prev` of the same flight by its turn (else
    /// by a transit).
    fn joined(&self, prev: Option<usize>, i: usize) -> bool {
        prev.is_some_and(|p| p + 1 == i && self.same_field(i) && self.turn_ok[i])
    }

    fn kg_of(&self, i: usize) -> f64 {
        self.cov.fields[self.all[i].field].spec.kg_per_m()
    }

    fn ff(&self, i: usize) -> Option<&Fuel> {
        self.cov.field_fuel[self.all[i].field].as_ref()
    }

    /// Swath `i` flown after `prev` onto a flight's use and length: the turn there, or the
    /// way `way` gives, then the swath.
    fn add_swath(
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
    fn add_home(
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

    fn fresh(&self) -> FlightUse {
        FlightUse {
            landing_kg: self.cov.fuel.as_ref().map_or(0.0, |f| f.takeoff_kg),
            ..Default::default()
        }
    }

    /// What flying the swaths `seq` (one flight) takes, the ways out, between fields and
    /// home from `way`.
    fn fly(&self, seq: &[usize], way: &mut dyn FnMut(Key) -> Vec<Point>) -> (FlightUse, f64) {
        let (mut u, mut length) = (self.fresh(), 0.0);
        let mut prev: Option<usize> = None;
        for &i in seq {
            self.add_swath(&mut u, &mut length, prev, i, way);
            prev = Some(i);
        }
        self.add_home(&mut u, &mut length, prev, way);
        (u, length)
    }

    fn fits(&self, u: &FlightUse, length: f64) -> bool {
        let (range, cargo) = (self.cov.range, self.cov.cargo);
        length <= range * (1.0 + 1e-9)
            && u.payload_kg <= cargo + 1e-9
            && self.cov.fuel.as_ref().is_none_or(|f| f.fits(u, cargo))
    }

    /// Greedy flights by the estimates (module docs, step 4): a swath joins the current
    /// flight while the flight with it and the straight way home fits.
    fn greedy_flights(&self) -> (Vec<Vec<usize>>, Option<String>) {
        let mut by_line = |key: Key| vec![self.end_of(key.0), self.start_of(key.1)];
        let mut flights: Vec<Vec<usize>> = Vec::new();
        // The current flight: its swaths, and what they take without the way home (extended
        // a swath at a time, not flown again from the start).
        let mut cur: Vec<usize> = Vec::new();
        let (mut cur_use, mut cur_len) = (self.fresh(), 0.0);
        let problem_text: Option<String> = self
            .all
            .is_empty()
            .then(|| "no field has anything to spray (every swath is cut out)".to_string());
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
    fn ways(&self, f: &[usize]) -> Vec<Key> {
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
    fn check_flights(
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
                        "swath {} of {} alone does not fit one flight (there and back: {:.0} m of {:.0} m range, {:.2} kg of {} kg cargo{})",
                        w.swath + 1,
                        cov.fields[w.field].spec.name,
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
    fn name(&self, i: Option<usize>) -> String {
        i.map_or("start".to_string(), |i| {
            format!(
                "{} swath {}",
                self.cov.fields[self.all[i].field].spec.name,
                self.all[i].swath + 1
            )
        })
    }

    /// The energy of a leg along `path` onto a flight's use.
    fn energy_leg(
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
    fn swath_leg(&self, chunk: &[usize], k: usize, u: &mut FlightUse) -> Leg {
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
            to: format!(
                "{} swath {}",
                spec.name,
                all[chunk[chunk.len() - 1]].swath + 1
            ),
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
    fn transit_leg(
        &self,
        from: Option<usize>,
        to: Option<usize>,
        k: usize,
        u: &mut FlightUse,
    ) -> Leg {
        let p = self.transit((from, to), &mut ());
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
            keep: Vec::new(),
            plan: p,
        }
    }

    /// The legs in flying order (module docs, step 5): per flight, a transit to each run of
    /// a field's consecutive swaths, the run as one leg, and the transit home; each
    /// flight's report and the cargo it sprays.
    fn legs(&self, flights: &[Vec<usize>]) -> (Vec<Leg>, Vec<Flight>, Vec<f64>) {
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
    fn estimated_tour_m(&self) -> f64 {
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

/// `points` sampled so that no two samples are more than `spacing` apart, and the index of
/// each point among the samples.
fn sampled(points: &[Point], spacing: f64) -> (Vec<Point>, Vec<usize>) {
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
    fn turn_path_from(&self, from: Point) -> Vec<Point> {
        let mut p = vec![from];
        p.extend(self.turn.iter().copied());
        p
    }
}

/// A field's sprayable area (m²), the share of it under the sprayed strips `pieces` (each
/// a centre line, `swath_m` wide), and the share of the strips' area within the field that
/// is sprayed twice: a raster of at most about 4 million cells.
pub fn coverage_stats(field: &Field, pieces: &[(P2, P2)]) -> (f64, f64, f64) {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in &field.outer {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let area_box = (hi[0] - lo[0]) * (hi[1] - lo[1]);
    let cell = (area_box / 4.0e6).sqrt().max(0.25);
    let (nx, ny) = (
        ((hi[0] - lo[0]) / cell).ceil() as usize,
        ((hi[1] - lo[1]) / cell).ceil() as usize,
    );
    let mut count = vec![0u16; nx * ny];
    let half = field.spec.swath_m / 2.0;
    for &(a, b) in pieces {
        let d = [b[0] - a[0], b[1] - a[1]];
        let len = d[0].hypot(d[1]);
        if len <= 0.0 {
            continue;
        }
        let (t, nrm) = ([d[0] / len, d[1] / len], [-d[1] / len, d[0] / len]);
        let bx = [
            a[0].min(b[0]) - half,
            a[0].max(b[0]) + half,
            a[1].min(b[1]) - half,
            a[1].max(b[1]) + half,
        ];
        let i0 = (((bx[0] - lo[0]) / cell).floor().max(0.0)) as usize;
        let i1 = (((bx[1] - lo[0]) / cell).ceil() as usize).min(nx);
        let j0 = (((bx[2] - lo[1]) / cell).floor().max(0.0)) as usize;
        let j1 = (((bx[3] - lo[1]) / cell).ceil() as usize).min(ny);
        for j in j0..j1 {
            for i in i0..i1 {
                let c = [
                    lo[0] + (i as f64 + 0.5) * cell,
                    lo[1] + (j as f64 + 0.5) * cell,
                ];
                let r = [c[0] - a[0], c[1] - a[1]];
                let along = r[0] * t[0] + r[1] * t[1];
                let across = r[0] * nrm[0] + r[1] * nrm[1];
                if (0.0..=len).contains(&along) && across.abs() <= half {
                    count[j * nx + i] = count[j * nx + i].saturating_add(1);
                }
            }
        }
    }
    let (mut area, mut covered, mut strips) = (0usize, 0usize, 0usize);
    for j in 0..ny {
        for i in 0..nx {
            let c = [
                lo[0] + (i as f64 + 0.5) * cell,
                lo[1] + (j as f64 + 0.5) * cell,
            ];
            if !field.sprayable(c) {
                continue;
            }
            area += 1;
            let k = count[j * nx + i] as usize;
            if k > 0 {
                covered += 1;
                strips += k;
            }
        }
    }
    let a = area as f64 * cell * cell;
    let covered_fraction = if area > 0 {
        covered as f64 / area as f64
    } else {
        0.0
    };
    let overlap = if strips > 0 {
        1.0 - covered as f64 / strips as f64
    } else {
        0.0
    };
    (a, covered_fraction, overlap)
}
