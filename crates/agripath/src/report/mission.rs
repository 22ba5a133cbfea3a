//! An inspection or coverage mission's report: the order, the legs, the flights and their
//! energy, and the joining of legs into the path of each flight.

use serde::Serialize;

use crate::path::Point;
use crate::report::Plan;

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
    /// Energy, battery and cargo, with `[uav.energy]`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub energy: Option<FlightEnergy>,
    /// Where a flight after the first picks the mission up: its first inspection point.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub resumes_at: Option<String>,
}

impl Flight {
    /// The energy the flights take, Wh (those with an energy report).
    pub fn energy_wh_of(flights: &[Flight]) -> f64 {
        flights
            .iter()
            .filter_map(|x| x.energy.as_ref())
            .map(|e| e.energy_wh)
            .sum()
    }
}

/// A flight's energy, battery and cargo (with `[uav.energy]`).
#[derive(Debug, Clone, Serialize)]
pub struct FlightEnergy {
    /// Energy flown and hovered, Wh.
    pub energy_wh: f64,
    /// Of it, hovering at the points, Wh.
    pub hover_wh: f64,
    /// Battery left at landing, % of the usable capacity.
    pub landing_battery_pct: f64,
    /// Battery that must be left at landing, % of the usable capacity.
    pub reserve_pct: f64,
    /// Whether the landing battery keeps the reserve.
    pub within_battery: bool,
    /// Cargo sprayed or dropped, kg.
    pub payload_used_kg: f64,
    /// Cargo taken off with, kg (`uav.cargo_kg`: the tank is filled for every flight).
    pub payload_kg: f64,
    /// Whether the cargo suffices.
    pub within_tank: bool,
    /// Mass at take-off and at landing, kg.
    pub mass_kg: [f64; 2],
    /// Highest airspeed flown, m/s.
    pub max_airspeed_mps: f64,
    /// Whether it stays within the UAV's largest airspeed (`uav.energy.max_airspeed_mps`:
    /// above it the UAV cannot hold its ground track against the wind).
    pub within_airspeed: bool,
    /// Flight time, seconds.
    pub time_s: f64,
}

/// A leg's energy (with `[uav.energy]`).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct LegEnergy {
    /// Energy of flying the leg, Wh.
    pub energy_wh: f64,
    /// Energy of hovering at its end (the point's loiter), Wh.
    pub hover_wh: f64,
    /// Mass at the leg's start, kg.
    pub mass_kg: f64,
    /// Cargo sprayed on the leg and dropped at its end, kg.
    pub payload_used_kg: f64,
    /// Battery left after the leg and its hover, % of the usable capacity.
    pub battery_left_pct: f64,
    /// Highest airspeed flown, m/s.
    pub max_airspeed_mps: f64,
    /// Time flying and hovering, seconds.
    pub time_s: f64,
}

/// The energy side of a mission report (with `[uav.energy]`).
#[derive(Debug, Clone, Serialize)]
pub struct MissionEnergy {
    /// Usable battery energy, Wh.
    pub usable_wh: f64,
    /// Energy that must be left at landing, Wh.
    pub reserve_wh: f64,
    /// Estimated energy of the chosen order as one flight (no refills), Wh.
    pub estimated_tour_wh: f64,
    /// Estimated energy of the shortest order (by length) as one flight, Wh.
    pub shortest_order_wh: f64,
    /// The shortest order by the estimates (the order flown if energy were ignored).
    pub shortest_order: Vec<usize>,
    /// Energy of the whole mission as planned, Wh.
    pub energy_wh: f64,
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
    /// Energy, mass and battery (with `[uav.energy]`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub energy: Option<LegEnergy>,
    /// On a coverage mission, the field this leg covers (none: a transit).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub field: Option<String>,
    /// Index ranges `[first, last]` into the leg's `plan.path` where the sprayer is on (the
    /// segments between them sprayed).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub spray_segments: Vec<[usize; 2]>,
    /// Indices into `plan.path` that an export keeps as waypoints (a coverage pattern's
    /// points: swath ends and the points that follow the terrain).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub keep: Vec<usize>,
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

/// What a mission adds to the plan JSON contract.
#[derive(Debug, Clone, Serialize)]
pub struct MissionReport {
    /// The visiting order, as indices into the scenario's `inspection_points`.
    pub order: Vec<usize>,
    /// How the order was found.
    pub ordering: Ordering,
    /// What the order minimises: `length` (the estimated tour), or `energy` with
    /// `[uav.energy]` (the estimated tour's energy as one flight, mass falling as it sprays).
    pub ordered_by: &'static str,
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
    /// Energy totals (with `[uav.energy]`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub energy: Option<MissionEnergy>,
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
    /// On a coverage mission, what each field's pattern covers.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub coverage: Option<crate::report::coverage::CoverageReport>,
}

/// One flight's path with what an export must know of it: where the sprayer is on and
/// which samples stay waypoints.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FlightPath {
    /// The path, start first.
    pub path: Vec<Point>,
    /// Index ranges `[first, last]` into `path` sprayed.
    pub spray: Vec<[usize; 2]>,
    /// Indices into `path` kept as waypoints.
    pub keep: Vec<usize>,
}

/// Joins consecutive parts (a path, its spray ranges and kept indices) into one flight, the
/// shared points once (as [`crate::path::join`]).
pub fn join_parts<'a>(
    parts: impl IntoIterator<Item = (&'a [Point], &'a [[usize; 2]], &'a [usize])>,
) -> FlightPath {
    let mut out = FlightPath::default();
    for (p, spray, keep) in parts {
        let skip = usize::from(!out.path.is_empty() && out.path.last() == p.first());
        let base = out.path.len() - skip;
        out.path.extend_from_slice(&p[skip..]);
        out.spray
            .extend(spray.iter().map(|r| [r[0] + base, r[1] + base]));
        out.keep.extend(keep.iter().map(|&i| i + base));
    }
    out
}

/// One leg's share of a flight: its path, its sprayed ranges and the samples an export
/// keeps (indices into the path).
pub type LegPart<'a> = (&'a [Point], &'a [[usize; 2]], &'a [usize]);

/// The paths of a plan's flights, one file each when exported: with more than one flight,
/// or on a coverage mission (whose legs carry spray ranges and kept points), each flight's
/// legs (`flights`, indices into `legs`) joined; else one flight, the `whole` path. The one
/// rule for a plan in memory ([`crate::report::Outcome::flights`]) and a saved plan read
/// back (`agripath-export`).
pub fn flights_of(
    whole: &[Point],
    flights: &[&[usize]],
    coverage: bool,
    legs: &[LegPart<'_>],
) -> Vec<FlightPath> {
    if flights.len() > 1 || coverage {
        flights
            .iter()
            .map(|f| join_parts(f.iter().filter_map(|&i| legs.get(i)).copied()))
            .collect()
    } else {
        vec![FlightPath {
            path: whole.to_vec(),
            ..Default::default()
        }]
    }
}
