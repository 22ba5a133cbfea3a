//! Coverage missions, the coverage wing: the fields of a scenario covered by their patterns
//! at their height above the terrain, joined by transits that the scenario's algorithm
//! (`auto` by default) plans in 3D, split into flights by battery, tank and range
//! (docs/coverage.md). Three layers, each using only those below it:
//!
//! - [`pattern`]: the pattern in the plane, no heights (sweep lines and their runs, cells
//!   and their order, headland rings, turns, the heading search), over [`crate::plane`]'s
//!   geometry;
//! - [`flying`]: flying a pattern (terrain following, detours round cut-outs, ways inside
//!   the headland) and `work`, each swath as flown with its turn and sprayed ranges;
//! - this module with `order` and `flights`: the fields' order, the flights, the transits
//!   and the report.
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
//!    plus the straight way home), its length and its cargo fit; the flights are then made
//!    even, swaths moved across each split while the larger share of the two flights' tightest
//!    limit falls (as few flights, none longer than it must be); then the transits are planned
//!    and every flight checked with them: a flight that no longer fits hands its last swath to
//!    the next flight. A flight after the first resumes at the next swath.
//! 5. **Report**: each field's sprayable area, covered and overlap fractions (a raster of the
//!    sprayed strips, [`coverage_stats`]), swaths, turns, sprayed length and the index ranges
//!    of `path` where the sprayer is on.

mod flights;
pub mod flying;
mod order;
pub mod pattern;
mod work;

use flights::Swaths;
use order::{order_fields, Choice};
use work::{fly_sprayed, works, Work};

use crate::plane::P2;
use crate::world::field::Field;

use crate::leg::LegPlanner;
use crate::mission::coverage::pattern::Pattern;
use crate::mission::fuel::Fuel;
use crate::model::problem::Problem;
use crate::optim::Observer;
use crate::path::Point;
use crate::report::coverage::{CoverageReport, FieldCoverage};
use crate::report::mission::{Flight, Leg, MissionEnergy, MissionPlan, MissionReport, Ordering};
use crate::report::{Plan, Violation, ViolationKind};
use crate::scenario::{Job, Loaded};

/// Up to this many fields the order is found by trying every order and direction.
pub const EXACT_FIELDS: usize = 6;

/// Why a coverage mission whose every field is wholly cut out (or too narrow to spray
/// inside) has nothing to fly.
const NOTHING_TO_SPRAY: &str =
    "no field has anything to spray (every swath is cut out, or kept inside a field too narrow for it: see coverage.fields[i].notes)";

/// The scenario's fields in the local frame with their cut-outs (module docs, step 1): one
/// for each polygon of an entry's outline file.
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
    let mut out = Vec::new();
    for (i, f) in sc.fields.iter().enumerate() {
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
        // Each polygon of a file is a field of its own (named by its number when the file
        // holds several).
        let polygons: Vec<(String, Vec<P2>, Vec<Vec<P2>>)> = match read {
            Some(o) => crate::world::field::chosen_parts(f, o.parts.len())
                .into_iter()
                .map(|k| {
                    let part = &o.parts[k];
                    (
                        crate::world::field::part_name(
                            &f.name,
                            k,
                            o.parts.len(),
                            part.name.as_deref(),
                        ),
                        local(&part.outer),
                        part.holes.iter().map(|h| local(h)).collect(),
                    )
                })
                .collect(),
            None if lonlat => vec![(
                f.name.clone(),
                local(&f.polygon_lonlat),
                f.holes.iter().map(|h| local(h)).collect(),
            )],
            None => vec![(f.name.clone(), f.polygon.clone(), f.holes.clone())],
        };
        for (name, outer, holes) in polygons {
            let cutouts = obstacles
                .iter()
                .filter(|(c, r)| {
                    crate::plane::inside(*c, &outer)
                        || crate::plane::ring_distance(*c, &outer) < r + f.margin_m
                })
                .map(|&(c, r)| (c, r + f.margin_m))
                .collect();
            let mut spec = f.clone();
            spec.name = name;
            out.push(Field {
                spec,
                outer,
                holes,
                cutouts,
            });
        }
    }
    out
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
    swaths.balance(&mut flights);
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
        energy_wh: Flight::energy_wh_of(&report_flights),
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
                (p.clone(), p.reversed())
            })
            .collect();
        let field_fuel: Vec<Option<Fuel>> = fields
            .iter()
            .map(|f| {
                Fuel::of(sc, &[]).map(|mut fu| {
                    fu.model.ground_speed_mps = f.spec.speed_or(sc.mission.cruise_speed_mps);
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
                message: NOTHING_TO_SPRAY.into(),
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

    /// Each field's report: area, covered and overlap fractions (a raster of the strips
    /// under the joined path where the sprayer is on: the ranges the export switches it on
    /// for, not the pattern it was meant to fly), swaths, turns, the sprayed length along
    /// the joined path and its ranges, the flights that spray it.
    fn field_reports(&self, legs: &[Leg], plan: &Plan) -> Vec<FieldCoverage> {
        let cruise = self.planner.scenario().mission.cruise_speed_mps;
        let (by_field, in_flights) = spray_by_field(&self.fields, legs);
        self.fields
            .iter()
            .enumerate()
            .map(|(fi, f)| {
                let (p, _) = &self.patterns[fi];
                let path = &plan.measured.path;
                let runs: Vec<Vec<P2>> = by_field[fi]
                    .iter()
                    .map(|r| path[r[0]..=r[1]].iter().map(|p| [p[0], p[1]]).collect())
                    .collect();
                let sprayed = coverage_stats(f, &runs);
                // Flown with the sprayer on (3D, along the terrain).
                // (`+ 0.0`: an empty sum is -0.0, which prints as "-0.00".)
                let spray_length: f64 = by_field[fi]
                    .iter()
                    .map(|r| crate::path::length(&plan.measured.path[r[0]..=r[1]]))
                    .sum::<f64>()
                    + 0.0;
                FieldCoverage {
                    name: f.spec.name.clone(),
                    area_m2: sprayed.area_m2,
                    covered_fraction: sprayed.covered,
                    overlap_fraction: sprayed.overlap,
                    sprayed_twice_fraction: sprayed.twice,
                    sprayed_outside_m2: sprayed.outside_m2,
                    notes: notes(f),
                    requested_overlap: f.spec.overlap,
                    heading_deg: p.heading_deg,
                    swaths: p.swaths.len(),
                    headland_rings: p.rings(),
                    turns: p.turns,
                    cells: p.cells,
                    cell_headings_deg: if p
                        .cell_headings
                        .iter()
                        .all(|h| ((h - p.heading_deg + 90.0).rem_euclid(180.0) - 90.0).abs() < 1e-6)
                    {
                        Vec::new()
                    } else {
                        p.cell_headings.clone()
                    },
                    spray_length_m: spray_length,
                    sprayed_kg: spray_length * f.spec.kg_per_m(),
                    needed_l: sprayed.area_m2 / 10_000.0 * f.spec.rate_l_per_ha,
                    sprayed_l: spray_length * f.spec.swath_m / 10_000.0 * f.spec.rate_l_per_ha,
                    speed_mps: f.spec.speed_or(cruise),
                    flow_l_per_min: f.spec.flow_l_per_min(f.spec.speed_or(cruise)),
                    agl_m: f.spec.agl_m,
                    tolerance_m: f.spec.tolerance_m,
                    spray_segments: by_field[fi].clone(),
                    flights: in_flights[fi].clone(),
                }
            })
            .collect()
    }
}

/// What a person should know of how `field` was planned: a headland asked for that does
/// not fit.
fn notes(field: &Field) -> Vec<String> {
    let mut out = Vec::new();
    if pattern::rings::too_narrow(field) {
        let inside = if field.spec.line_ends == crate::world::field::LineEnds::Inside {
            "; the spray is kept half a swath inside its edges (line_ends = \"cover\" sprays up to them and past)"
        } else {
            ""
        };
        out.push(format!(
            "too narrow for a headland pass ({} m swaths): planned without one{inside}",
            field.spec.swath_m
        ));
    }
    out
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

/// The field that the sprayed range `r` of `path` sprays: the one whose outline holds the
/// middle of its middle segment, else the one whose edge is nearest that point within a
/// swath (a swath's spray may reach past the edge with `line_ends = "cover"`); none when
/// the range lies away from every field.
pub fn field_of(fields: &[Field], path: &[Point], r: [usize; 2]) -> Option<usize> {
    let k = (r[0] + r[1]) / 2;
    let (a, b) = (path[k], path[(k + 1).min(path.len() - 1)]);
    let mid = [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0];
    if let Some(i) = fields
        .iter()
        .position(|f| crate::plane::inside(mid, &f.outer))
    {
        return Some(i);
    }
    fields
        .iter()
        .enumerate()
        .map(|(i, f)| {
            (
                i,
                crate::plane::ring_distance(mid, &f.outer),
                f.spec.swath_m,
            )
        })
        .filter(|&(_, d, w)| d <= w)
        .min_by(|x, y| x.1.total_cmp(&y.1))
        .map(|(i, _, _)| i)
}

/// Each field of the scenario (name, covered share) as `flights` spray it: every sprayed
/// range counted for the field [`field_of`] finds ([`coverage_stats`] of its segments). An
/// export compares it with a saved plan's report.
pub fn covered_by(
    planner: &LegPlanner,
    flights: &[crate::report::mission::FlightPath],
) -> Vec<(String, f64)> {
    let fields = fields(planner);
    let mut runs: Vec<Vec<Vec<P2>>> = vec![Vec::new(); fields.len()];
    for fl in flights {
        let p = &fl.path;
        for r in fl.spray.iter().filter(|r| r[0] < r[1] && r[1] < p.len()) {
            if let Some(fi) = field_of(&fields, p, *r) {
                runs[fi].push(p[r[0]..=r[1]].iter().map(|q| [q[0], q[1]]).collect());
            }
        }
    }
    fields
        .iter()
        .zip(&runs)
        .map(|(f, rs)| (f.spec.name.clone(), coverage_stats(f, rs).covered))
        .collect()
}

/// What the sprayer does to a field ([`coverage_stats`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sprayed {
    /// The sprayable area: the outline less holes and cut-outs, m².
    pub area_m2: f64,
    /// The share of it under the footprint of some sprayed stretch.
    pub covered: f64,
    /// The share of the footprints' area within the field that another stretch sprays
    /// again (`1 - covered / sum of each stretch's own`).
    pub overlap: f64,
    /// The share of the field's sprayable area that two or more stretches reach.
    pub twice: f64,
    /// Area sprayed outside the sprayable area (beyond the outline, in holes and
    /// cut-outs), m².
    pub outside_m2: f64,
}

/// What the sprayed stretches `runs` (each a polyline flown with the sprayer on) do to
/// `field`: the sprayer's footprint is a disc `swath_m` across under the vehicle, so that a
/// stretch sprays every point within half a swath of it (each stretch counted once where it
/// reaches a point, however often it passes). A raster of at most about 4 million cells over
/// the outline's bounds and half a swath around them.
pub fn coverage_stats(field: &Field, runs: &[Vec<P2>]) -> Sprayed {
    let half = field.spec.swath_m / 2.0;
    let (lo, hi) = crate::plane::bounds(&field.outer);
    let (lo, hi) = ([lo[0] - half, lo[1] - half], [hi[0] + half, hi[1] + half]);
    let area_box = (hi[0] - lo[0]) * (hi[1] - lo[1]);
    let cell = (area_box / 4.0e6).sqrt().max(0.25);
    let (nx, ny) = (
        ((hi[0] - lo[0]) / cell).ceil() as usize,
        ((hi[1] - lo[1]) / cell).ceil() as usize,
    );
    let mut count = vec![0u16; nx * ny];
    // The last stretch that reached each cell, so that a stretch counts a cell once.
    let mut last = vec![u32::MAX; nx * ny];
    for (k, run) in runs.iter().enumerate() {
        let segments: Vec<(P2, P2)> = match run.as_slice() {
            [p] => vec![(*p, *p)],
            _ => run.windows(2).map(|w| (w[0], w[1])).collect(),
        };
        for (a, b) in segments {
            let d = [b[0] - a[0], b[1] - a[1]];
            let l2 = d[0] * d[0] + d[1] * d[1];
            let i0 = (((a[0].min(b[0]) - half - lo[0]) / cell).floor().max(0.0)) as usize;
            let i1 = (((a[0].max(b[0]) + half - lo[0]) / cell).ceil().max(0.0) as usize).min(nx);
            let j0 = (((a[1].min(b[1]) - half - lo[1]) / cell).floor().max(0.0)) as usize;
            let j1 = (((a[1].max(b[1]) + half - lo[1]) / cell).ceil().max(0.0) as usize).min(ny);
            for j in j0..j1 {
                for i in i0..i1 {
                    let c = [
                        lo[0] + (i as f64 + 0.5) * cell,
                        lo[1] + (j as f64 + 0.5) * cell,
                    ];
                    let r = [c[0] - a[0], c[1] - a[1]];
                    let t = if l2 > 0.0 {
                        ((r[0] * d[0] + r[1] * d[1]) / l2).clamp(0.0, 1.0)
                    } else {
                        0.0
                    };
                    let q = [r[0] - t * d[0], r[1] - t * d[1]];
                    let at = j * nx + i;
                    if q[0] * q[0] + q[1] * q[1] <= half * half && last[at] != k as u32 {
                        last[at] = k as u32;
                        count[at] = count[at].saturating_add(1);
                    }
                }
            }
        }
    }
    let (mut area, mut covered, mut twice, mut strips, mut outside) = (0usize, 0, 0, 0, 0);
    for j in 0..ny {
        // The row's crossings once: a raster of a 5,000-vertex outline took seconds.
        let row = field.row(lo[1] + (j as f64 + 0.5) * cell);
        for i in 0..nx {
            let k = count[j * nx + i] as usize;
            if !field.sprayable_on(&row, lo[0] + (i as f64 + 0.5) * cell) {
                outside += usize::from(k > 0);
                continue;
            }
            area += 1;
            if k > 0 {
                covered += 1;
                strips += k;
                twice += usize::from(k > 1);
            }
        }
    }
    let share = |n: usize, of: usize| if of > 0 { n as f64 / of as f64 } else { 0.0 };
    Sprayed {
        area_m2: area as f64 * cell * cell,
        covered: share(covered, area),
        overlap: if strips > 0 {
            1.0 - covered as f64 / strips as f64
        } else {
            0.0
        },
        twice: share(twice, area),
        outside_m2: outside as f64 * cell * cell,
    }
}
