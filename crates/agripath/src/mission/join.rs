//! A mission's legs joined into the plan of the whole flight, and the rules its flights
//! break (range, battery, airspeed, tank).

use crate::leg::LegPlanner;
use crate::mission::fuel::airspeed_violation;
use crate::report::mission::{Flight, Leg};
use crate::report::{Measured, Plan, RunSummary, Violation, ViolationKind};
use crate::scenario::Job;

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
pub(crate) fn flight_violations(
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
