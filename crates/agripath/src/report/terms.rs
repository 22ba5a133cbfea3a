//! The cost terms of a path and the rules it breaks.

use serde::Serialize;

use crate::path::Point;

/// Weighted cost terms; `total` is their sum.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Breakdown {
    /// Sum of the other five.
    pub total: f64,
    /// `w_length * length / straight-line distance`.
    pub length: f64,
    /// `w_collision *` terrain, cylinder and scanned-obstacle penetration integral.
    pub collision: f64,
    /// `w_threat *` radar exposure integral.
    pub threat: f64,
    /// `w_elevation *` mean height above the minimum clearance.
    pub elevation: f64,
    /// `w_penalty *` constraint-violation magnitudes `+ w_infeasible` if infeasible.
    pub penalty: f64,
}

/// The unweighted terms behind a [`Breakdown`], each unit-free.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct RawTerms {
    /// Path length over the straight start-goal distance (>= 1 for any path).
    pub length_ratio: f64,
    /// Integral of penetration depth into terrain and cylinders along the path,
    /// over (straight distance x 100 m).
    pub collision: f64,
    /// Integral of radar exposure density (0..1) along the path over the straight distance.
    pub threat: f64,
    /// Integral of the height above the minimum clearance, over (straight distance x
    /// vertical extent of the space).
    pub elevation: f64,
    /// Sum of the normalised constraint-violation magnitudes (clearance, height band,
    /// ceiling, space, pitch, length).
    pub violation: f64,
    /// Whether any hard rule is broken.
    pub infeasible: bool,
}

impl RawTerms {
    /// How far the path breaks the rules, as one number: 0 when feasible, else the
    /// collision integral plus the violation magnitudes (then > 0). The measure by which
    /// `auto`'s feasibility rules rank infeasible paths.
    pub fn violation_degree(&self) -> f64 {
        if self.infeasible {
            (self.collision + self.violation).max(f64::MIN_POSITIVE)
        } else {
            0.0
        }
    }
}

/// What kind of rule a violation breaks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ViolationKind {
    /// Below the terrain surface.
    TerrainCollision,
    /// Inside a keep-out cylinder.
    CylinderCollision,
    /// Through an obstacle of the radar scan (or its safety margin).
    ObstacleCollision,
    /// Above the terrain but closer than the minimum clearance.
    Clearance,
    /// Higher above the terrain than the optional maximum.
    MaxAgl,
    /// Above the absolute ceiling.
    Ceiling,
    /// Outside the planning space.
    OutsideSpace,
    /// Steeper than the pitch limit.
    Pitch,
    /// Longer than the longest path.
    Length,
    /// A mission's flight needs more energy than the battery holds above its reserve.
    Energy,
    /// A mission's flight sprays or drops more than the cargo it takes off with.
    Tank,
    /// A coverage mission has no swath to fly: every field is wholly cut out.
    Coverage,
}

impl ViolationKind {
    /// Unit of the violation's amount.
    pub fn unit(self) -> &'static str {
        match self {
            ViolationKind::Pitch => "deg",
            ViolationKind::Energy => "Wh",
            ViolationKind::Tank => "kg",
            _ => "m",
        }
    }
}

/// One broken rule over a run of consecutive segments, with where it was worst.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Violation {
    /// The rule.
    pub kind: ViolationKind,
    /// Index of the cylinder, for cylinder collisions.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub object: Option<usize>,
    /// Distance along the path where the run starts, metres.
    pub from_m: f64,
    /// Distance along the path where the run ends, metres.
    pub to_m: f64,
    /// Where the violation is worst.
    pub at: Point,
    /// By how much, at its worst (metres or degrees, see `unit`).
    pub amount: f64,
    /// `m` or `deg`.
    pub unit: &'static str,
    /// Sentence for a person.
    pub message: String,
}
