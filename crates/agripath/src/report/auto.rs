//! How `auto` found its plan: stages, lattices and, when no path was feasible, why.

use serde::Serialize;

use crate::path::Point;
use crate::report::ViolationKind;

/// Lattice spacing.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GridSpec {
    /// Horizontal cell size, metres.
    pub cell_m: f64,
    /// Vertical level spacing, metres.
    pub level_m: f64,
}

impl Default for GridSpec {
    fn default() -> Self {
        Self {
            cell_m: 250.0,
            level_m: 100.0,
        }
    }
}

/// A stage of [`Algorithm::Auto`](crate::Algorithm::Auto).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum StageKind {
    /// The sampling planner (RRT-Connect) in front of the lattice.
    Sample,
    /// The lattice search.
    Lattice,
    /// The lattice path fitted with control points.
    Fit,
    /// The warm-started global optimizer.
    Global,
    /// The local compass search.
    Polish,
}

/// How one stage went.
#[derive(Debug, Clone, Serialize)]
pub struct Stage {
    /// Which stage.
    pub stage: StageKind,
    /// Whether the best path after this stage (of this and every earlier stage) is
    /// feasible.
    pub feasible: bool,
    /// Its cost by the scenario's model.
    pub best_cost: f64,
    /// Path evaluations the stage spent (lattice edges aside).
    pub evaluations: u64,
    /// Seconds the stage took.
    pub time_s: f64,
    /// Seconds from the plan's start to the stage's end: with `best_cost`, the plan's
    /// cost over time (the best so far is the plan a time limit then would have returned).
    pub end_time_s: f64,
    /// What the stage did, for a person.
    pub detail: String,
}

/// Why no feasible path was found, from the lattice search itself.
#[derive(Debug, Clone, Serialize)]
pub struct NoFeasiblePath {
    /// Rules each of which, waived alone, opens a route through the finest lattice; empty
    /// when no single rule does.
    pub blocking: Vec<ViolationKind>,
    /// Where the cheapest route that breaks only a waived rule breaks it worst.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub at: Option<Point>,
    /// The explanation, for a person.
    pub message: String,
}

/// What `auto` adds to a plan.
#[derive(Debug, Clone, Serialize)]
pub struct AutoReport {
    /// The stage whose path the plan is.
    pub produced_by: StageKind,
    /// Seconds from the plan's start to the end of the first stage that held a feasible
    /// path; none when no stage did.
    pub first_feasible_time_s: Option<f64>,
    /// Every stage in order.
    pub stages: Vec<Stage>,
    /// The lattices searched, coarsest first.
    pub lattices: Vec<LatticeTry>,
    /// Control points of the plan's encoding (the scenario's count, or more when the
    /// fitted lattice path needed more).
    pub control_points: usize,
    /// Set when no stage found a feasible path.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub no_feasible_path: Option<NoFeasiblePath>,
}

/// One lattice the first stage searched.
#[derive(Debug, Clone, Serialize)]
pub struct LatticeTry {
    /// Its spacing.
    pub grid: GridSpec,
    /// Its nodes.
    pub nodes: usize,
    /// Set on a corridor search (coarse to fine): the columns of the lattice it could
    /// enter, of `nodes / levels`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub corridor_columns: Option<usize>,
    /// Nodes A* expanded.
    pub expanded: usize,
    /// Lattice edges scored by the cost model (each once, when A* reached it).
    pub edges: usize,
    /// Whether it held a feasible path.
    pub found: bool,
    /// Whether the stage's time ran out during it.
    pub timed_out: bool,
    /// Seconds.
    pub time_s: f64,
}
