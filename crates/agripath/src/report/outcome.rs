//! What a job gives: one plan, or a mission.

use serde::Serialize;

use crate::path::Point;
use crate::report::mission::MissionPlan;
use crate::report::Plan;

/// What a job gives.
#[derive(Debug, Clone, Serialize)]
#[serde(untagged)]
pub enum Outcome {
    /// One leg from start to goal.
    Plan(Box<Plan>),
    /// An inspection mission: the whole flight as one plan, the tour, the legs.
    Mission(Box<MissionPlan>),
}

impl Outcome {
    /// The plan of the whole flight.
    pub fn plan(&self) -> &Plan {
        match self {
            Outcome::Plan(p) => p,
            Outcome::Mission(m) => &m.plan,
        }
    }

    /// The plan of the whole flight, by value.
    pub fn into_plan(self) -> Plan {
        match self {
            Outcome::Plan(p) => *p,
            Outcome::Mission(m) => m.plan,
        }
    }

    /// The mission, if the scenario is one.
    pub fn mission(&self) -> Option<&MissionPlan> {
        match self {
            Outcome::Plan(_) => None,
            Outcome::Mission(m) => Some(m),
        }
    }

    /// The paths of the flights (one file each when exported): a single plan is one
    /// flight; a mission split into flights gives each flight's legs joined.
    pub fn flight_paths(&self) -> Vec<Vec<Point>> {
        self.flights().into_iter().map(|f| f.path).collect()
    }

    /// Each flight's path with its spray ranges and the samples an export keeps (a single
    /// plan is one flight).
    pub fn flights(&self) -> Vec<crate::report::mission::FlightPath> {
        match self {
            Outcome::Mission(m) if m.mission.flights.len() > 1 || m.coverage.is_some() => m
                .mission
                .flights
                .iter()
                .map(|f| {
                    crate::report::mission::join_parts(
                        f.legs.iter().filter_map(|&i| m.legs.get(i)).map(|l| {
                            (
                                l.plan.path.as_slice(),
                                l.spray_segments.as_slice(),
                                l.keep.as_slice(),
                            )
                        }),
                    )
                })
                .collect(),
            _ => vec![crate::report::mission::FlightPath {
                path: self.plan().path.clone(),
                ..Default::default()
            }],
        }
    }
}
