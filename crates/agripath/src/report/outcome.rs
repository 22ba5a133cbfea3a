//! What a job gives: one plan, or a mission.

use serde::Serialize;

use crate::path::Point;
use crate::report::mission::{flights_of, FlightPath, LegPart, MissionPlan};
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
    /// plan is one flight; [`flights_of`]).
    pub fn flights(&self) -> Vec<FlightPath> {
        match self {
            Outcome::Mission(m) => {
                let legs: Vec<LegPart<'_>> = m
                    .legs
                    .iter()
                    .map(|l| {
                        (
                            l.plan.measured.path.as_slice(),
                            l.spray_segments.as_slice(),
                            l.keep.as_slice(),
                        )
                    })
                    .collect();
                let flights: Vec<&[usize]> = m
                    .mission
                    .flights
                    .iter()
                    .map(|f| f.legs.as_slice())
                    .collect();
                flights_of(&m.plan.measured.path, &flights, m.coverage.is_some(), &legs)
            }
            Outcome::Plan(p) => flights_of(&p.measured.path, &[], false, &[]),
        }
    }
}
