//! Missions: an inspection tour over points ([`inspection`]) and coverage of fields
//! ([`fields`], with the swath pattern of [`pattern`]), each made of legs planned by
//! [`crate::leg::LegPlanner`] and joined into one flight or several.

mod estimate;
pub mod fields;
mod fuel;
pub mod headland;
pub mod inspection;
mod join;
pub mod pattern;
mod tour;

pub use fuel::{flight_energy, flight_needs, FlightNeeds};
