//! `auto` on any model: the [`PathModel`] trait a researcher's model implements, and
//! [`plan_model`], which runs `auto`'s lattice, fit, global and polish stages on it.
//!
//! The flight model ([`Problem`]) and the `spso2021` model ([`Spso2021Model`]) implement the
//! trait too. The command line's plans of them go through the same stages with two extras of
//! the flight model (the sampling stage and the lattice search with a safety margin, both
//! of which need the flight model's rule set); a model of one's own gets the stages every
//! model shares.

use crate::model::problem::Problem;
use crate::model::segments::{FlightSegments, Segments, Waived};
use crate::model::spso2021::{Spso2021Model, SpsoSegments};
use crate::optim::Constrained;
use crate::path::Point;
use crate::report::auto::AutoReport;
use crate::report::{Breakdown, Measured, RawTerms};
use crate::scenario::{Algorithm, Job, PlannerSpec};

/// What `auto` needs of a path model, beyond its cost and violation degree
/// ([`Constrained`]): its endpoints, the lattice's view of it ([`Segments`]: the box, which
/// nodes are clear, the cost of a straight segment or `None` where it breaks a rule, and an
/// admissible lower bound of a path's cost), the fit of a polyline into its decision
/// vectors, and the path a decision vector stands for.
///
/// For the lattice's path to lead anywhere, a segment the lattice allows should break no
/// rule of [`Constrained::graded`], and a polyline's fit should follow the polyline.
pub trait PathModel: Constrained + Send + Sync {
    /// Start and goal, in the model's coordinates.
    fn endpoints(&self) -> (Point, Point);
    /// Free control points (nodes) a decision vector holds.
    fn control_points(&self) -> usize;
    /// The lattice's view of the model.
    fn segments(&self) -> Box<dyn Segments + '_>;
    /// Decision vectors that follow the polyline `waypoints` (start first, goal last), the
    /// closest first.
    fn fit(&self, waypoints: &[Point]) -> Vec<Vec<f64>>;
    /// The path decision vector `x` stands for, start first, goal last.
    fn path(&self, x: &[f64]) -> Vec<Point>;
}

/// An `auto` plan of a [`PathModel`].
#[derive(Debug, Clone)]
pub struct ModelPlan {
    /// The best decision vector.
    pub decision: Vec<f64>,
    /// Its cost and violation degree ([`Constrained::graded`]).
    pub cost: f64,
    /// 0 when it breaks no rule.
    pub violation: f64,
    /// Whether it breaks no rule.
    pub feasible: bool,
    /// The path it stands for.
    pub path: Vec<Point>,
    /// Evaluations of the model spent (lattice edges not counted).
    pub evaluations: u64,
    /// Every stage and lattice, as in a plan's `auto` object.
    pub report: AutoReport,
}

/// Plans `model` with `auto` under `spec`'s planner settings (its `particles`,
/// `convergence_tol` and `time_limit_s`; the budget is `budget`, or `spec`'s default
/// budget), from `seed`.
pub fn plan_model(
    model: &dyn PathModel,
    spec: &PlannerSpec,
    seed: u64,
    budget: Option<u64>,
) -> ModelPlan {
    let mut job = Job::new(Algorithm::Auto, seed);
    job.budget = budget;
    let done = super::run(spec, &job, super::Subject::Model(model), &mut ());
    // The best candidate was measured by `measured_of`: its cost and violation degree are
    // the model's own, not scored again.
    let m = done.measured;
    ModelPlan {
        feasible: m.feasible,
        cost: m.cost.total,
        violation: m.cost_terms.violation,
        path: m.path,
        evaluations: done.progress.evaluations,
        decision: done.decision,
        report: done.report,
    }
}

/// What the stages keep of a model's decision vector: its cost, violation degree and
/// path (the flight model's detailed measures are its own).
pub(super) fn measured_of(model: &dyn PathModel, x: &[f64]) -> Measured {
    let (c, v) = model.graded(x);
    let path = model.path(x);
    let (start, goal) = model.endpoints();
    Measured {
        feasible: v == 0.0,
        violations: Vec::new(),
        cost: Breakdown {
            total: c,
            ..Breakdown::default()
        },
        cost_terms: RawTerms {
            violation: v,
            ..RawTerms::default()
        },
        length_m: crate::path::length(&path),
        straight_line_m: crate::path::length(&[start, goal]),
        min_clearance_m: f64::NAN,
        min_clearance_bound_m: f64::NAN,
        max_agl_m: f64::NAN,
        max_pitch_deg: f64::NAN,
        max_altitude_m: path.iter().map(|p| p[2]).fold(f64::NEG_INFINITY, f64::max),
        sample_spacing_m: f64::NAN,
        terrain_error_bound_m: f64::NAN,
        // A model's own encoding need not be points of three coordinates.
        control_points: Vec::new(),
        path,
    }
}

/// The flight model at its own count of control points.
impl PathModel for Problem {
    fn endpoints(&self) -> (Point, Point) {
        Problem::endpoints(self)
    }
    fn control_points(&self) -> usize {
        Problem::control_points(self)
    }
    fn segments(&self) -> Box<dyn Segments + '_> {
        Box::new(FlightSegments::new(
            &self.cost,
            self.sample_spacing(),
            Waived::NONE,
        ))
    }
    fn fit(&self, waypoints: &[Point]) -> Vec<Vec<f64>> {
        vec![self.encode_polyline(waypoints)]
    }
    fn path(&self, x: &[f64]) -> Vec<Point> {
        Problem::path(self, x)
    }
}

/// The `spso2021` model (its nodes `[column, row, height above ground]`).
impl PathModel for Spso2021Model {
    fn endpoints(&self) -> (Point, Point) {
        Spso2021Model::endpoints(self)
    }
    fn control_points(&self) -> usize {
        self.node_count()
    }
    fn segments(&self) -> Box<dyn Segments + '_> {
        Box::new(SpsoSegments(self))
    }
    fn fit(&self, waypoints: &[Point]) -> Vec<Vec<f64>> {
        super::fit::spso_fits(self, waypoints)
    }
    fn path(&self, x: &[f64]) -> Vec<Point> {
        Spso2021Model::path(self, x)
    }
}
