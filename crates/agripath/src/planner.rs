//! The front door of the core: a [`Planner`] holds one scenario under its cost model and
//! [`Planner::run`] turns a [`Job`] into an [`Outcome`]: one [`Plan`](crate::report::Plan) from start to goal, an
//! inspection mission over points ([`crate::mission::inspection`]) or a coverage mission
//! over fields ([`crate::mission::coverage`]). `plan`, `compare`, `batch`, `evaluate` and
//! `export` all go through it; it sits above everything it dispatches to.

use crate::error::InvalidScenario;
use crate::leg::LegPlanner;
use crate::model::problem::{Encoding, Problem};
use crate::model::spso2021::Spso2021Model;
use crate::optim::{Objective, Observer};
use crate::path::Point;
use crate::report::{Measured, Outcome};
use crate::scenario::{Algorithm, Job, Loaded, ScenarioSource};

/// Plans for one scenario; the world (or the `spso2021` model's DEM) is built once and
/// shared by every run (the planner is `Sync`: runs may go on in parallel).
#[derive(Debug, Clone)]
pub struct Planner {
    legs: LegPlanner,
}

impl Planner {
    /// Validates the scenario (a document alone, or one loaded with its files' data) and
    /// builds its cost model: agripath's flight model, or the `spso2021` comparison model
    /// when `cost.model` says so.
    pub fn new(scenario: impl Into<Loaded>) -> Result<Self, InvalidScenario> {
        Ok(Self {
            legs: LegPlanner::new(scenario)?,
        })
    }

    /// [`Planner::new`], sharing `other`'s world when both scenarios describe the same one
    /// ([`LegPlanner::new_sharing`]); the plans are the same as with [`Planner::new`].
    pub fn new_sharing(
        scenario: impl Into<Loaded>,
        other: &Planner,
    ) -> Result<Self, InvalidScenario> {
        Ok(Self {
            legs: LegPlanner::new_sharing(scenario, &other.legs)?,
        })
    }

    /// The planner of single legs this front door dispatches to.
    pub fn legs(&self) -> &LegPlanner {
        &self.legs
    }

    /// Where the scenario came from, if the loader said.
    pub fn source(&self) -> Option<&ScenarioSource> {
        self.legs.source()
    }

    /// The scenario planned for, with its files' data.
    pub fn scenario(&self) -> &Loaded {
        self.legs.scenario()
    }

    /// The flight model's problem (Cartesian control points); `None` under `spso2021`.
    pub fn problem(&self) -> Option<&Problem> {
        self.legs.problem()
    }

    /// The `spso2021` model (Cartesian nodes); `None` under the flight model.
    pub fn spso2021(&self) -> Option<&Spso2021Model> {
        self.legs.spso2021()
    }

    /// A planner for one leg between `start` and `goal` ([`LegPlanner::leg`]).
    pub fn leg(&self, start: Point, goal: Point, max_path_m: f64) -> LegPlanner {
        self.legs.leg(start, goal, max_path_m)
    }

    /// The objective `algorithm` minimises, in its encoding.
    pub fn objective(&self, algorithm: Algorithm) -> &dyn Objective {
        self.legs.objective(algorithm)
    }

    /// Whether decision vector `x` (in `encoding`, from a file or Python) can be evaluated
    /// with bounded work: its length, finite numbers, and (flight model) a path no longer
    /// than [`crate::path::MAX_PATH_SAMPLES`] samples; the reason when not.
    pub fn check_vector(&self, encoding: Encoding, x: &[f64]) -> Result<(), String> {
        self.legs.check_vector(encoding, x)
    }

    /// The measured plan of decision vector `x` under `encoding` (check a vector from
    /// outside with [`Planner::check_vector`] first).
    pub fn measure(&self, encoding: Encoding, x: &[f64]) -> Measured {
        self.legs.measure(encoding, x)
    }

    /// What a given 3D polyline (start first, goal last, in the local frame) measures
    /// under the scenario's flight model ([`Problem::measure_polyline`]); refused, with the
    /// reason, under the `spso2021` model (which scores node vectors) or when the polyline
    /// does not join start and goal.
    pub fn measure_polyline(&self, polyline: &[Point]) -> Result<Measured, String> {
        match self.problem() {
            Some(p) => p.measure_polyline(polyline),
            None => Err("the spso2021 model scores node vectors (--vectors), not polylines".into()),
        }
    }

    /// The cost of decision vector `x` (Cartesian encoding) and its gradient, term by term
    /// ([`Problem::gradient`]); refused, with the reason, under the `spso2021` model,
    /// which has none (check a vector from outside with [`Planner::check_vector`] first).
    pub fn gradient(&self, x: &[f64]) -> Result<crate::model::problem::Gradient, String> {
        match self.problem() {
            Some(p) => Ok(p.gradient(x)),
            None => Err("the spso2021 model has no gradient (only the flight model has)".into()),
        }
    }

    /// The flown path of decision vector `x` of `algorithm`.
    pub fn path_of(&self, algorithm: Algorithm, x: &[f64]) -> Vec<Point> {
        self.legs.path_of(algorithm, x)
    }

    /// The deterministic lattice plan ([`crate::leg::lattice`]); `None` under `spso2021`.
    pub fn grid_plan(
        &self,
        grid: crate::report::auto::GridSpec,
    ) -> Option<crate::leg::lattice::GridPlan> {
        self.legs.grid_plan(grid)
    }

    /// The scenario's fields in the local frame, with their cut-outs (what a coverage
    /// mission covers; [`crate::mission::coverage::fields`]); none on other scenarios.
    pub fn field_outlines(&self) -> Vec<crate::world::field::Field> {
        crate::mission::coverage::fields(&self.legs)
    }

    /// Whether planning the scenario plans a mission (inspection points or fields).
    pub fn is_mission(&self) -> bool {
        self.problem().is_some()
            && !(self.scenario().inspection_points.is_empty() && self.scenario().fields.is_empty())
    }

    /// Whether the scenario covers fields (a coverage mission, [`crate::mission::coverage`]).
    pub fn is_coverage(&self) -> bool {
        self.problem().is_some() && !self.scenario().fields.is_empty()
    }

    /// Runs a job: the whole mission when the scenario has inspection points, else one
    /// plan from start to goal. `observer` sees every iteration (of every leg in turn).
    pub fn run(&self, job: &Job, observer: &mut dyn Observer) -> Outcome {
        if let (true, Some(problem)) = (self.is_coverage(), self.problem()) {
            Outcome::Mission(Box::new(crate::mission::coverage::plan(
                &self.legs, problem, job, observer,
            )))
        } else if self.is_mission() {
            Outcome::Mission(Box::new(crate::mission::inspection::plan(
                &self.legs, job, observer,
            )))
        } else {
            let mut plan = self.legs.plan_leg(job, observer);
            if let Some((energy, violations)) = crate::mission::flight_energy(&self.legs, &plan) {
                plan = plan.with_energy(energy, violations);
            }
            Outcome::Plan(Box::new(plan))
        }
    }

    /// Plans the scenario's job (its algorithm and seed).
    pub fn plan(&self, observer: &mut dyn Observer) -> Outcome {
        self.run(&Job::of(self.scenario()), observer)
    }
}
