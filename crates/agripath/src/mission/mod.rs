//! Missions: an inspection tour over points ([`inspection`]) and coverage of fields
//! ([`fields`], with the swath pattern of [`pattern`]), each made of legs planned by
//! [`crate::leg::LegPlanner`] and joined into one flight or several.

pub mod fields;
pub mod inspection;
pub mod pattern;
