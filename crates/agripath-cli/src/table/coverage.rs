//! The coverage mission's parts of the table: each field's figures in a farmer's words, why
//! the mission splits, and its legs.

use std::fmt::Write as _;

use agripath::report::coverage::CoverageReport;
use agripath::Scenario;

use super::{cut, NAME_COLUMN};

/// Each field's line (area, covered, overlap, sprayed twice and outside, heading, swaths,
/// turns, cells, sprayed, flights), then its speed and flow, litres, and notes.
pub(super) fn fields(s: &mut String, c: &CoverageReport) {
    let _ = writeln!(s);
    // The name column as wide as the longest name (a file's polygons carry theirs), up
    // to NAME_COLUMN characters: a longer name is cut there, with an ellipsis (the JSON
    // keeps it whole).
    let w = c
        .fields
        .iter()
        .map(|f| f.name.chars().count())
        .max()
        .unwrap_or(0)
        .clamp(11, NAME_COLUMN);
    let _ = writeln!(
        s,
        "{:<pad$}area      covered  overlap (asked)  twice    outside  heading  swaths  turns  cells  sprayed         flights",
        "field",
        pad = w + 3
    );
    for f in &c.fields {
        let _ = writeln!(
            s,
            "  {:<w$} {:>6.2} ha  {:>6.2} %  {:>5.1} % ({:>4.1} %)  {:>5.1} %  {:>5.0} m²  {:>5.1}°  {:>6}  {:>5}  {:>5}  {:>5.2} km {:>5.1} kg  {}",
            cut(&f.name, NAME_COLUMN),
            f.area_m2 / 10_000.0,
            100.0 * f.covered_fraction,
            100.0 * f.overlap_fraction,
            100.0 * f.requested_overlap,
            100.0 * f.sprayed_twice_fraction,
            f.sprayed_outside_m2,
            f.heading_deg,
            f.swaths,
            f.turns,
            f.cells,
            f.spray_length_m / 1000.0,
            f.sprayed_kg,
            f.flights
                .iter()
                .map(|k| (k + 1).to_string())
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    for f in &c.fields {
        if f.flow_l_per_min > 0.0 {
            let _ = writeln!(
                s,
                "  {}: sprayed at {:.1} m/s ground speed (the exports command it): a flow of {:.2} l/min gives the planned rate",
                f.name, f.speed_mps, f.flow_l_per_min
            );
            let _ = writeln!(
                s,
                "  {}: {:.1} l needed ({:.2} ha at the rate), {:.1} l sprayed: {:.1} % of the field is sprayed twice (the overlap asked and the headland's junctions)",
                f.name,
                f.needed_l,
                f.area_m2 / 10_000.0,
                f.sprayed_l,
                100.0 * f.sprayed_twice_fraction
            );
        }
        for n in &f.notes {
            let _ = writeln!(s, "  {}: {n}", f.name);
        }
    }
    let _ = writeln!(
        s,
        "              every swath {:.0} m above the ground (within {:.1} m)",
        c.fields.first().map_or(0.0, |f| f.agl_m),
        c.fields.first().map_or(0.0, |f| f.tolerance_m)
    );
}

/// Why a mission is flown in several flights: each limit that flying it all at once would
/// break (the tank, the battery, the range), with its numbers.
pub(super) fn split_reason(
    m: &agripath::report::mission::MissionPlan,
    scenario: &Scenario,
) -> String {
    let r = &m.mission;
    let mut why = Vec::new();
    let cargo: f64 = match &m.coverage {
        Some(c) => c.fields.iter().map(|f| f.sprayed_kg).sum(),
        None => r
            .flights
            .iter()
            .filter_map(|f| f.energy.as_ref())
            .map(|e| e.payload_used_kg)
            .sum(),
    };
    if cargo > scenario.uav.cargo_kg + 1e-9 {
        why.push(format!(
            "the tank ({cargo:.1} kg to carry, {} kg a fill)",
            scenario.uav.cargo_kg
        ));
    }
    if let Some(e) = &r.energy {
        if e.energy_wh > e.usable_wh {
            why.push(format!(
                "the battery ({:.0} Wh in all, {:.0} Wh usable a flight)",
                e.energy_wh, e.usable_wh
            ));
        }
    }
    // The mission as one flight: the order's estimated tour.
    if r.estimated_tour_m > r.range_m {
        why.push(format!(
            "the range ({:.1} km as one flight, {:.1} km a flight)",
            r.estimated_tour_m / 1000.0,
            r.range_m / 1000.0
        ));
    }
    if why.is_empty() {
        "the flights' limits together".into()
    } else {
        why.join(" and ")
    }
}

/// The report of an inspection mission: order, flights, every leg, totals, violations.
/// A coverage mission's legs in a farmer's words: where each goes, how far, whether it may
/// be flown, its lowest clearance, and with an energy model the battery it leaves (the
/// optimiser's costs and starts stay in the JSON).
pub(super) fn legs(s: &mut String, m: &agripath::report::mission::MissionPlan) {
    let energy = m.mission.energy.is_some();
    let _ = writeln!(
        s,
        "leg  flight  from -> to                               length  sprayed  flyable  min clearance{}",
        if energy { "  battery after" } else { "" }
    );
    for (i, l) in m.legs.iter().enumerate() {
        let sprayed: f64 = l
            .spray_segments
            .iter()
            .map(|r| agripath::path::length(&l.plan.measured.path[r[0]..=r[1]]))
            .sum::<f64>()
            + 0.0;
        let _ = write!(
            s,
            "{:>3}  {:>6}  {:<38} {:>6.2} km {:>5.2} km  {:<7}  {:>8.1} m",
            i + 1,
            l.flight + 1,
            format!("{} -> {}", l.from, l.to),
            l.plan.measured.length_m / 1000.0,
            sprayed / 1000.0,
            if l.plan.measured.feasible {
                "yes"
            } else {
                "NO"
            },
            l.plan.measured.min_clearance_bound_m
        );
        if let Some(e) = &l.energy {
            let _ = write!(s, "  {:>11.1} %", e.battery_left_pct);
        }
        let _ = writeln!(s);
    }
}
