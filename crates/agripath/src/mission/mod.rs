//! Missions: an inspection tour over points ([`inspection`]) and coverage of fields
//! ([`coverage`]: its pattern in the plane, the flying of it, the flights), each made of
//! legs planned by [`crate::leg::LegPlanner`] and joined into one flight or several.

pub mod coverage;
mod estimate;
mod fuel;
pub mod inspection;
mod join;
mod tour;

pub use fuel::{flight_energy, flight_needs, FlightNeeds};
