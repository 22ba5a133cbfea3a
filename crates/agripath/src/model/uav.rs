//! The UAV and its limits (paper section 3.1).

use crate::scenario::UavSpec;

/// Flight limits in the form the cost model uses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Uav {
    /// Take-off mass M = m + n (eq. 3), kg.
    pub total_mass_kg: f64,
    /// Longest path d_max (eq. 2), metres.
    pub max_path_m: f64,
    /// Minimum clearance above the terrain, metres (eq. 5, lower bound).
    pub min_agl_m: f64,
    /// Absolute ceiling, metres (eq. 5, upper bound).
    pub max_alt_m: f64,
    /// Optional largest height above the terrain, metres.
    pub max_agl_m: Option<f64>,
    /// Largest pitch angle b (eq. 6), radians.
    pub max_pitch_rad: f64,
}

impl Uav {
    /// Limits from a validated spec. The cargo rule (eq. 4) is enforced by
    /// [`crate::Loaded::validate`], so a `Uav` always carries an allowed load.
    pub fn from_spec(s: &UavSpec) -> Self {
        Self {
            total_mass_kg: s.mass_kg + s.cargo_kg,
            max_path_m: s.max_path_m,
            min_agl_m: s.min_agl_m,
            max_alt_m: s.max_alt_m,
            max_agl_m: s.max_agl_m,
            max_pitch_rad: s.max_pitch_deg.to_radians(),
        }
    }
}
