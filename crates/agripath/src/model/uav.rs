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
    /// A transit's own height floor (`mission.transit_agl_m`), on a coverage mission's
    /// transits only; none: the floor is `min_agl_m` everywhere.
    pub transit: Option<TransitFloor>,
}

/// A transit's height floor: `top_agl_m` above the terrain, except near the leg's ends,
/// where it ramps down to the UAV's `min_agl_m` at the ends (rising `slope` metres a metre
/// of ground distance from the nearer end), so that a climb within the pitch limit meets it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TransitFloor {
    /// The leg's ends, ground position.
    pub ends: [[f64; 2]; 2],
    /// The floor away from the ends, metres above the terrain.
    pub top_agl_m: f64,
    /// Metres of floor a metre of ground distance from the nearer end.
    pub slope: f64,
}

impl TransitFloor {
    /// The floor of a transit from `a` to `b` at `top_agl_m` for a UAV whose pitch limit is
    /// `max_pitch_rad`: its ramps rise at half the limit's slope.
    pub fn new(a: [f64; 2], b: [f64; 2], top_agl_m: f64, max_pitch_rad: f64) -> Self {
        Self {
            ends: [a, b],
            top_agl_m,
            slope: 0.5 * max_pitch_rad.tan(),
        }
    }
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
            transit: None,
        }
    }

    /// The lowest height above the terrain allowed over ground position `(x, y)`:
    /// `min_agl_m`, or on a transit with its own floor that floor there.
    #[inline(always)]
    pub fn floor_at(&self, x: f64, y: f64) -> f64 {
        match &self.transit {
            None => self.min_agl_m,
            Some(t) => {
                let d2 = |e: [f64; 2]| (x - e[0]) * (x - e[0]) + (y - e[1]) * (y - e[1]);
                let d = crate::lanes::min(d2(t.ends[0]), d2(t.ends[1])).sqrt();
                crate::lanes::min(t.top_agl_m, self.min_agl_m + t.slope * d)
            }
        }
    }

    /// The gradient `[d/dx, d/dy]` of [`Uav::floor_at`]: along the ramp, `slope` away from
    /// the nearer end; 0 on the flat top, at an end, and without a transit.
    pub fn floor_gradient_at(&self, x: f64, y: f64) -> [f64; 2] {
        let Some(t) = &self.transit else {
            return [0.0, 0.0];
        };
        let d2 = |e: [f64; 2]| (x - e[0]) * (x - e[0]) + (y - e[1]) * (y - e[1]);
        // The nearer end as `floor_at` picks it.
        let near = if d2(t.ends[1]) < d2(t.ends[0]) {
            t.ends[1]
        } else {
            t.ends[0]
        };
        let d = d2(near).sqrt();
        if d > 0.0 && self.min_agl_m + t.slope * d < t.top_agl_m {
            [t.slope * (x - near[0]) / d, t.slope * (y - near[1]) / d]
        } else {
            [0.0, 0.0]
        }
    }
}
