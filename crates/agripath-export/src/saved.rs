//! A saved plan (`plan --format json`) read back into the flights an export writes: each
//! flight's path with its spray ranges and kept samples, by the same rule as a plan in
//! memory ([`agripath::report::mission::flights_of`]).

use agripath::path::Point;
use agripath::report::mission::{flights_of, FlightPath, LegPart};
use serde_json::Value;

/// Why a saved plan gives no flights: the message names the file (`shown`) and the key.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct SavedPlanError(pub String);

fn fail<T>(message: String) -> Result<T, SavedPlanError> {
    Err(SavedPlanError(message))
}

/// One leg as saved: its path, sprayed ranges and kept samples.
type Part = (Vec<Point>, Vec<[usize; 2]>, Vec<usize>);

fn leg_part(l: &Value) -> Result<Part, serde_json::Error> {
    let path: Vec<Point> = serde_json::from_value(l["plan"]["path"].clone())?;
    let spray: Vec<[usize; 2]> = match l.get("spray_segments") {
        Some(v) => serde_json::from_value(v.clone())?,
        None => Vec::new(),
    };
    let keep: Vec<usize> = match l.get("keep") {
        Some(v) => serde_json::from_value(v.clone())?,
        None => Vec::new(),
    };
    Ok((path, spray, keep))
}

/// The flights of the saved plan `plan` (the JSON of `plan --format json`, read from the
/// file `shown`): a single plan is one flight; a mission split into flights, or a coverage
/// mission, gives each flight's legs joined with their spray ranges and kept waypoints.
/// Every index the file gives is checked against what it holds, and every leg is flown by
/// exactly one flight.
pub fn saved_flights(plan: &Value, shown: &str) -> Result<Vec<FlightPath>, SavedPlanError> {
    let Ok(path) = serde_json::from_value::<Vec<Point>>(plan["path"].clone()) else {
        return fail(format!(
            "{shown}: key `path`: not a list of [x, y, z] points"
        ));
    };
    if path.len() < 2 {
        return fail(format!("{shown}: key `path`: fewer than two points"));
    }
    let coverage = plan.get("coverage").is_some_and(|c| !c.is_null());
    let Some(fl) = plan["mission"]["flights"]
        .as_array()
        .filter(|fl| fl.len() > 1 || coverage)
    else {
        return Ok(flights_of(&path, &[], false, &[]));
    };
    let legs: Option<Vec<Part>> = plan["legs"]
        .as_array()
        .and_then(|ls| ls.iter().map(leg_part).collect::<Result<_, _>>().ok());
    let Some(legs) = legs else {
        return fail(format!(
            "{shown}: key `legs`: each leg needs `plan.path`, a list of [x, y, z] points (and `spray_segments`, `keep` lists of indices where given)"
        ));
    };
    for (i, (p, spray, keep)) in legs.iter().enumerate() {
        if let Some(r) = spray.iter().find(|r| r[0] > r[1]) {
            return fail(format!(
                "{shown}: key `legs[{i}].spray_segments`: [{}, {}] runs backwards; a sprayed range is [first, last] with first <= last",
                r[0], r[1]
            ));
        }
        let bad = spray.iter().flatten().chain(keep).any(|&k| k >= p.len());
        if bad {
            return fail(format!(
                "{shown}: key `legs[{i}]`: `spray_segments` or `keep` names a point past the leg's {} points",
                p.len()
            ));
        }
    }
    let mut flights: Vec<Vec<usize>> = Vec::new();
    for (k, f) in fl.iter().enumerate() {
        let key = format!("{shown}: key `mission.flights[{k}].legs`");
        let Some(idx) = serde_json::from_value::<Vec<usize>>(f["legs"].clone())
            .ok()
            .filter(|v| !v.is_empty())
        else {
            return fail(format!("{key}: not a list of leg numbers"));
        };
        if let Some(i) = idx.iter().find(|&&i| i >= legs.len()) {
            return fail(format!(
                "{key}: names leg {i}, but `legs` holds {}",
                legs.len()
            ));
        }
        flights.push(idx);
    }
    // Each leg flown once: a flight listed twice, or two merged into one that repeats a
    // leg, would fly (and spray) it twice; a leg in no flight is not flown at all.
    let mut flown: Vec<Option<usize>> = vec![None; legs.len()];
    for (k, idx) in flights.iter().enumerate() {
        for &i in idx {
            if let Some(j) = flown[i] {
                return fail(format!(
                    "{shown}: key `mission.flights[{k}].legs`: leg {i} is flown in flight {} already; each leg is flown once (plan again rather than edit the flights)",
                    j + 1
                ));
            }
            flown[i] = Some(k);
        }
    }
    if let Some(i) = flown.iter().position(Option::is_none) {
        return fail(format!(
            "{shown}: key `legs[{i}]`: in no flight of `mission.flights`; every leg is flown (plan again rather than drop flights)"
        ));
    }
    let parts: Vec<LegPart<'_>> = legs
        .iter()
        .map(|(p, s, k)| (p.as_slice(), s.as_slice(), k.as_slice()))
        .collect();
    let flights: Vec<&[usize]> = flights.iter().map(Vec::as_slice).collect();
    Ok(flights_of(&path, &flights, coverage, &parts))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_single_plan_is_one_flight_and_bad_indices_are_named() {
        let one = serde_json::json!({"path": [[0.0, 0.0, 10.0], [5.0, 0.0, 10.0]]});
        let f = saved_flights(&one, "p.json").expect("one flight");
        assert_eq!(f.len(), 1);
        assert_eq!(f[0].path.len(), 2);
        let two = serde_json::json!({
            "path": [[0.0, 0.0, 10.0], [5.0, 0.0, 10.0], [0.0, 0.0, 10.0]],
            "mission": {"flights": [{"legs": [0]}, {"legs": [3]}]},
            "legs": [{"plan": {"path": [[0.0, 0.0, 10.0], [5.0, 0.0, 10.0]]}}]
        });
        let e = saved_flights(&two, "p.json").expect_err("leg 3");
        assert_eq!(
            e.0,
            "p.json: key `mission.flights[1].legs`: names leg 3, but `legs` holds 1"
        );
    }
}
