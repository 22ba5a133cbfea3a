//! Energy use on a mission: the battery, reserve and tank of `[uav.energy]` ([`Fuel`]),
//! a flight flown leg by leg with the mass it sprays or drops, the table of leg and hover
//! energies the ordering reads, and a single flight's energy report.

use crate::leg::LegPlanner;
use crate::mission::estimate::{estimate_shape, Estimate, Shape};
use crate::path::Point;
use crate::report::mission::FlightEnergy;
use crate::report::{Plan, Violation, ViolationKind};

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
pub(crate) fn airspeed_violation(
    who: String,
    needed: f64,
    max: f64,
    length: f64,
    at: Point,
) -> Violation {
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
    pub(crate) dose: Vec<f64>,
    pub(crate) spray: Vec<f64>,
    pub(crate) loiter: Vec<f64>,
    pub(crate) z: Vec<f64>,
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
    pub(crate) fn step(&self, shape: &Shape, to: usize, mass: f64) -> (Step, f64) {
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
    pub(crate) fn fly(&self, seq: &[usize], shape: &dyn Fn(usize, usize) -> Shape) -> FlightUse {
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
pub(crate) struct EnergyTable {
    pub(crate) masses: [f64; 3],
    /// `[a][b]`: energy at each of `masses`, Wh, and the spray on the leg, kg.
    pub(crate) legs: Vec<Vec<([f64; 3], f64)>>,
    /// Per point: the energy of its hover at each of `masses`, Wh.
    pub(crate) hover: Vec<[f64; 3]>,
}

impl EnergyTable {
    pub(crate) fn new(fuel: &Fuel, est: &[Vec<Estimate>], places: &[Point]) -> Self {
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
    pub(crate) fn at(&self, e: [f64; 3], mass: f64) -> f64 {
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
    pub(crate) fn leg(&self, a: usize, b: usize, mass: f64, empty: f64) -> (f64, f64) {
        let (e, sprayed) = self.legs[a][b];
        (self.at(e, mass), (mass - sprayed).max(empty))
    }

    /// One step of the tour, place `a` to place `b` with `mass` (for [`held_karp`] and the
    /// local search): leg, hover and dose at `b`.
    pub(crate) fn step(&self, fuel: &Fuel, a: usize, b: usize, mass: f64) -> (f64, f64) {
        let (mut wh, mut m) = self.leg(a, b, mass, fuel.empty_kg);
        if (1..=fuel.dose.len()).contains(&b) {
            let p = b - 1;
            wh += self.at(self.hover[p], m);
            m = (m - fuel.dose[p]).max(fuel.empty_kg);
        }
        (wh, m)
    }

    /// The estimated energy of visiting `order` as one flight (no refills).
    pub(crate) fn tour(&self, fuel: &Fuel, order: &[usize]) -> f64 {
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

/// What one flight's path takes, re-counted from the path alone (an export re-checks a
/// saved plan's flights with it: a plan file may have been edited): the battery energy it
/// needs with the energy model and what it may use above the reserve, and the cargo it
/// sprays and drops against what it takes off with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlightNeeds {
    /// Energy flown and hovered, Wh (with `[uav.energy]`).
    pub energy_wh: Option<f64>,
    /// Usable energy above the reserve, Wh (with `[uav.energy]`).
    pub budget_wh: Option<f64>,
    /// Cargo sprayed along the path and dropped at its inspection points, kg.
    pub payload_kg: f64,
    /// Cargo at take-off, kg.
    pub cargo_kg: f64,
}

/// [`FlightNeeds`] of `flight` in `planner`'s scenario: each sprayed range at the rate of
/// the field it lies in ([`crate::mission::coverage::field_of`]; a range outside every
/// field is an error naming where), each way into an inspection point that
/// is sprayed on the way in at its rate, and at every visit of an inspection point its dose
/// dropped and its loiter hovered, the mass falling as the cargo goes.
pub fn flight_needs(
    planner: &LegPlanner,
    flight: &crate::report::mission::FlightPath,
) -> Result<FlightNeeds, String> {
    let sc = planner.scenario();
    let path = &flight.path;
    let fields = if sc.fields.is_empty() {
        Vec::new()
    } else {
        crate::mission::coverage::fields(planner)
    };
    let mut rate = vec![0.0; path.len().saturating_sub(1)];
    for r in &flight.spray {
        if r[1] <= r[0] || r[1] >= path.len() {
            continue;
        }
        let Some(fi) = crate::mission::coverage::field_of(&fields, path, *r) else {
            let (a, b) = (path[r[0]], path[r[0] + 1]);
            let mid = [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0];
            return Err(format!(
                "sprays at ({}, {}), outside every field",
                crate::fmt::num(mid[0]),
                crate::fmt::num(mid[1])
            ));
        };
        rate[r[0]..r[1]].fill(fields[fi].spec.kg_per_m());
    }
    let places = sc.inspection_positions();
    let point_at = |p: &Point| places.iter().position(|q| q == p);
    // The way into a point sprayed on the way in: from the place before it.
    let mut from = 0;
    for i in 1..path.len() {
        let at = point_at(&path[i]);
        if at.is_none() && path[i] != sc.start.position && i + 1 < path.len() {
            continue;
        }
        if let Some(p) = at {
            let kg = sc.inspection_points[p].spray_kg_per_km / 1000.0;
            if kg > 0.0 {
                for r in &mut rate[from..i] {
                    *r += kg;
                }
            }
        }
        from = i;
    }
    let fuel = Fuel::of(sc, &[]);
    let empty = sc.uav.mass_kg;
    let mut mass = empty + sc.uav.cargo_kg;
    let (mut energy, mut payload) = (0.0, 0.0);
    for i in 0..rate.len() {
        let seg = &path[i..i + 2];
        payload += rate[i] * crate::path::length(seg);
        match &fuel {
            Some(f) => {
                let (u, after) = f.model.path(seg, mass, rate[i], empty);
                energy += u.energy_wh;
                mass = after;
            }
            None => mass = (mass - rate[i] * crate::path::length(seg)).max(empty),
        }
        if let Some(p) = point_at(&path[i + 1]) {
            let ip = &sc.inspection_points[p];
            if let Some(f) = &fuel {
                energy += f.model.hover(ip.loiter_s, path[i + 1][2], mass).energy_wh;
            }
            payload += ip.payload_kg;
            mass = (mass - ip.payload_kg).max(empty);
        }
    }
    Ok(FlightNeeds {
        energy_wh: fuel.as_ref().map(|_| energy),
        budget_wh: fuel.as_ref().map(|f| f.usable_wh - f.reserve_wh),
        payload_kg: payload,
        cargo_kg: sc.uav.cargo_kg,
    })
}
