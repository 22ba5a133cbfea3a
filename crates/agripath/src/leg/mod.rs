//! Planning one leg: a [`LegPlanner`] holds one scenario under its cost model (the flight
//! model of [`crate::model::cost`], or the `spso2021` comparison model) in both encodings,
//! built once, and plans a leg between two endpoints with an optimizer of [`crate::optim`]
//! or with the `auto` pipeline ([`auto`]); [`lattice`] is the lattice search both use.

pub mod auto;
pub mod lattice;

use crate::algorithm::Algorithm;
use crate::error::InvalidScenario;
use crate::model::problem::{Encoding, Problem};
use crate::model::spso2021::Spso2021Model;
use crate::optim::{self, Objective, Observer};
use crate::path::Point;
use crate::report::{Measured, Plan, Progress, RunSummary};
use crate::scenario::{Constraints, CostKind, Job, Loaded, ScenarioSource};

/// Plans for one scenario; the world (or the `spso2021` model's DEM) is built once and
/// shared by every run (the planner is `Sync`: runs may go on in parallel).
#[derive(Debug, Clone)]
pub struct LegPlanner {
    scenario: Loaded,
    model: Model,
}

/// The cost model a scenario is planned under, in both encodings.
#[derive(Debug, Clone)]
enum Model {
    /// agripath's flight model.
    Flight {
        cartesian: Box<Problem>,
        spherical: Box<Problem>,
    },
    /// The SPSO comparison model (`cost.model = "spso2021"`).
    Spso2021 {
        cartesian: Box<Spso2021Model>,
        spherical: Box<Spso2021Model>,
    },
}

/// One encoding of a [`Model`].
enum Encoded<'a> {
    Flight(&'a Problem),
    Spso2021(&'a Spso2021Model),
}

/// The encoding `algorithm`'s decision vector uses: SPSO's spherical vectors, or Cartesian
/// control points.
pub fn encoding_of(algorithm: Algorithm) -> Encoding {
    match algorithm {
        Algorithm::Spso => Encoding::Spherical,
        _ => Encoding::Cartesian,
    }
}

impl LegPlanner {
    /// Validates the scenario (a document alone, or one loaded with its files' data) and
    /// builds its cost model: agripath's flight model, or the `spso2021` comparison model
    /// when `cost.model` says so.
    pub fn new(scenario: impl Into<Loaded>) -> Result<Self, InvalidScenario> {
        Self::build(scenario.into(), None)
    }

    /// [`LegPlanner::new`], sharing `other`'s world (terrain, height field, threats, obstacle
    /// grid) when both scenarios describe the same one ([`crate::model::problem::same_world`]),
    /// instead of building it again: many jobs over one field differing in UAV, endpoints,
    /// weights or optimizer settings build their world once. The plans are the same as with
    /// [`LegPlanner::new`].
    pub fn new_sharing(
        scenario: impl Into<Loaded>,
        other: &LegPlanner,
    ) -> Result<Self, InvalidScenario> {
        let scenario: Loaded = scenario.into();
        let world = match &other.model {
            Model::Flight { cartesian, .. }
                if crate::model::problem::same_world(&scenario, &other.scenario) =>
            {
                Some(cartesian.cost.world.clone())
            }
            _ => None,
        };
        Self::build(scenario, world)
    }

    /// Validates the scenario and builds its cost model, the flight model's on `world`
    /// when given (else on a world of its own).
    fn build(
        scenario: Loaded,
        world: Option<std::sync::Arc<crate::world::World>>,
    ) -> Result<Self, InvalidScenario> {
        let model = match scenario.cost.model {
            CostKind::Agripath => {
                let cartesian = Problem::sharing(&scenario, world)?;
                let spherical = cartesian.with_encoding(Encoding::Spherical);
                Model::Flight {
                    cartesian: Box::new(cartesian),
                    spherical: Box::new(spherical),
                }
            }
            CostKind::Spso2021 => {
                let cartesian = Spso2021Model::of(&scenario)?;
                let spherical = cartesian.with_encoding(Encoding::Spherical);
                Model::Spso2021 {
                    cartesian: Box::new(cartesian),
                    spherical: Box::new(spherical),
                }
            }
        };
        Ok(Self { scenario, model })
    }

    /// Where the scenario came from, if the loader said.
    pub fn source(&self) -> Option<&ScenarioSource> {
        self.scenario.source.as_ref()
    }

    /// A planner for one leg of a mission: the same world and settings between `start` and
    /// `goal`, with the longest path `max_path_m`; the world is shared, not rebuilt. A
    /// `spso2021` planner has no legs and is returned as it is.
    pub fn leg(&self, start: Point, goal: Point, max_path_m: f64) -> LegPlanner {
        let Model::Flight { cartesian, .. } = &self.model else {
            return self.clone();
        };
        let mut scenario = self.scenario.clone();
        scenario.source = None;
        scenario.start.position = start;
        scenario.goal.position = goal;
        scenario.uav.max_path_m = max_path_m;
        scenario.inspection_points.clear();
        let cartesian = cartesian.with_endpoints(start, goal, max_path_m);
        let spherical = cartesian.with_encoding(Encoding::Spherical);
        LegPlanner {
            scenario,
            model: Model::Flight {
                cartesian: Box::new(cartesian),
                spherical: Box::new(spherical),
            },
        }
    }

    /// The same leg planner with a transit's own height floor (`top_agl_m` above the
    /// terrain away from the leg's ends; [`Problem::with_transit_floor`]); unchanged under
    /// the `spso2021` model.
    pub fn with_transit_floor(mut self, top_agl_m: f64) -> LegPlanner {
        if let Model::Flight {
            cartesian,
            spherical,
        } = &mut self.model
        {
            **cartesian = cartesian.with_transit_floor(top_agl_m);
            **spherical = spherical.with_transit_floor(top_agl_m);
        }
        self
    }

    /// The scenario planned for, with its files' data.
    pub fn scenario(&self) -> &Loaded {
        &self.scenario
    }

    /// The flight model's problem (Cartesian control points); `None` under `spso2021`.
    pub fn problem(&self) -> Option<&Problem> {
        match &self.model {
            Model::Flight { cartesian, .. } => Some(cartesian),
            Model::Spso2021 { .. } => None,
        }
    }

    /// The `spso2021` model (Cartesian nodes); `None` under the flight model.
    pub fn spso2021(&self) -> Option<&Spso2021Model> {
        match &self.model {
            Model::Flight { .. } => None,
            Model::Spso2021 { cartesian, .. } => Some(cartesian),
        }
    }

    /// The model in `encoding`.
    fn encoded(&self, encoding: Encoding) -> Encoded<'_> {
        match (&self.model, encoding) {
            (Model::Flight { cartesian, .. }, Encoding::Cartesian) => Encoded::Flight(cartesian),
            (Model::Flight { spherical, .. }, Encoding::Spherical) => Encoded::Flight(spherical),
            (Model::Spso2021 { cartesian, .. }, Encoding::Cartesian) => {
                Encoded::Spso2021(cartesian)
            }
            (Model::Spso2021 { spherical, .. }, Encoding::Spherical) => {
                Encoded::Spso2021(spherical)
            }
        }
    }

    /// The objective `algorithm` minimises, in its encoding.
    pub fn objective(&self, algorithm: Algorithm) -> &dyn Objective {
        match self.encoded(encoding_of(algorithm)) {
            Encoded::Flight(p) => p,
            Encoded::Spso2021(m) => m,
        }
    }

    /// Whether decision vector `x` (in `encoding`, from a file or Python) can be evaluated
    /// with bounded work: its length, finite numbers, and (flight model) a path no longer
    /// than [`crate::path::MAX_PATH_SAMPLES`] samples; the reason when not.
    pub fn check_vector(&self, encoding: Encoding, x: &[f64]) -> Result<(), String> {
        match self.encoded(encoding) {
            Encoded::Flight(p) => p.check_vector(x),
            // Its nodes are clamped to the DEM: nothing grows with a coordinate.
            Encoded::Spso2021(m) => crate::model::problem::check_shape(m.bounds().dim(), x),
        }
    }

    /// The measured plan of decision vector `x` under `encoding`.
    pub fn measure(&self, encoding: Encoding, x: &[f64]) -> Measured {
        match self.encoded(encoding) {
            Encoded::Flight(p) => p.measure(x),
            Encoded::Spso2021(m) => m.measure(x),
        }
    }

    /// The flown path of decision vector `x` of `algorithm`.
    pub fn path_of(&self, algorithm: Algorithm, x: &[f64]) -> Vec<Point> {
        match self.encoded(encoding_of(algorithm)) {
            Encoded::Flight(p) => p.path(x),
            Encoded::Spso2021(m) => m.path(x),
        }
    }

    /// The deterministic lattice plan (see [`crate::leg::lattice`]); `None` under `spso2021`.
    pub fn grid_plan(
        &self,
        grid: crate::report::auto::GridSpec,
    ) -> Option<crate::leg::lattice::GridPlan> {
        let problem = self.problem()?;
        Some(crate::leg::lattice::plan(
            &problem.cost,
            self.scenario.start.position,
            self.scenario.goal.position,
            self.scenario.planner.sample_spacing_m,
            grid,
        ))
    }

    /// One plan from start to goal (inspection points aside).
    pub fn plan_leg(&self, job: &Job, observer: &mut dyn Observer) -> Plan {
        let Some(method) = job.algorithm.optimizer() else {
            let base = match &self.model {
                Model::Flight { cartesian, .. } => {
                    crate::leg::auto::Subject::Flight(Problem::clone(cartesian))
                }
                Model::Spso2021 { cartesian, .. } => crate::leg::auto::Subject::Spso(cartesian),
            };
            return crate::leg::auto::plan(self, base, job, observer);
        };
        let spec = &self.scenario.planner;
        let algorithm = job.algorithm;
        let settings = spec.optimizer_settings();
        let mut opt = optim::build(method, &settings);
        // Budget-driven optimizers always run to a budget: the scenario's default budget
        // when the job gives none.
        let budget = job
            .budget
            .or_else(|| optim::budget_driven(method).then(|| spec.default_budget()));
        let limits = match budget {
            Some(b) => spec.run_limits(optim::iterations_for_budget(method, &settings, b), Some(b)),
            None => spec.run_limits(spec.iterations, None),
        };
        let encoding = encoding_of(algorithm);
        // Warm starts are paths of the flight model; the spso2021 model has none.
        let initial: Vec<Vec<f64>> = match self.encoded(encoding) {
            Encoded::Flight(problem) => job
                .initial_paths
                .iter()
                .map(|p| problem.encode_polyline(p))
                .collect(),
            Encoded::Spso2021(_) => Vec::new(),
        };
        let (best_x, summary) = match spec.constraints {
            Constraints::Penalty => {
                let run = optim::run_warm(
                    opt.as_mut(),
                    self.objective(algorithm),
                    limits,
                    job.seed,
                    &initial,
                    observer,
                );
                let summary = RunSummary::of(&run, &self.scenario);
                (run.best_x, summary)
            }
            method => {
                // The optimizer follows the method's one number; the plan's history is
                // told in the model's units (the cost of the best point by Deb's rules).
                let problem: &dyn optim::Constrained = match self.encoded(encoding) {
                    Encoded::Flight(p) => p,
                    Encoded::Spso2021(m) => m,
                };
                let handled = optim::Handled::new(problem, method);
                let t0 = std::time::Instant::now();
                let mut progress = Progress::default();
                let run = crate::leg::auto::stage(
                    &mut progress,
                    opt.as_mut(),
                    &handled,
                    limits,
                    job.seed,
                    &initial,
                    observer,
                    t0,
                );
                progress.time_s = t0.elapsed().as_secs_f64();
                let summary =
                    RunSummary::from_progress(spec.particles, spec.convergence_tol, progress);
                // Under `epsilon` the optimizer may have let go of a better point by Deb's
                // rules while the level was wide; the plan is the best by Deb's rules.
                (handled.best_x().unwrap_or(run.best_x), summary)
            }
        };
        let measured = self.measure(encoding, &best_x);
        Plan::assemble(
            &self.scenario,
            self.scenario.source.clone(),
            job,
            measured,
            summary,
            best_x,
        )
    }
}
