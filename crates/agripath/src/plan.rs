//! The front door of the core: a [`Planner`] holds one scenario under its cost model (the
//! flight model of [`crate::cost`], or the `spso2021` comparison model), and
//! [`Planner::run`] turns a [`Job`] into an [`Outcome`]: one [`Plan`], or an inspection
//! mission with its legs and flights. `plan`, `compare`, `batch`, `evaluate` and `export`
//! all go through it, and a [`Plan`] is assembled only here ([`Plan::assemble`]).

use serde::{Deserialize, Serialize};

use crate::cost::{Breakdown, RawTerms, Violation};
use crate::error::InvalidScenario;
use crate::mission::MissionPlan;
use crate::optim::{self, Objective, Observer, RunResult, Termination};
use crate::path::Point;
use crate::problem::{Encoding, Problem};
use crate::scenario::{Algorithm, CostKind, Loaded, Scenario};
use crate::spso2021::Spso2021Model;

/// Where a scenario came from, recorded in every plan so that the plan alone is enough to
/// export it later (the loader fills it in; the core only carries it).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct ScenarioSource {
    /// What `location` is.
    pub kind: SourceKind,
    /// The file's absolute path, the built-in's name, or where an inline scenario was
    /// given (`jobs.jsonl:3`).
    pub location: String,
    /// SHA-256 (hex) of the scenario's text followed by every data file it read (elevation
    /// model, radar scans), in the order read.
    pub digest: String,
    /// The `KEY=VALUE` edits applied after loading (`--set` and the flags that stand for
    /// keys), in order.
    #[serde(default)]
    pub overrides: Vec<String>,
}

/// The kinds of [`ScenarioSource`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SourceKind {
    /// A scenario file on disk.
    File,
    /// A built-in scenario, by name.
    Builtin,
    /// A scenario given inline (a batch job's object); it cannot be read again.
    Inline,
}

/// One planning job on a planner's scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct Job {
    /// The optimizer.
    pub algorithm: Algorithm,
    /// Seed of all randomness.
    pub seed: u64,
    /// Evaluations a run may spend (each leg's run, on a mission): the iterations that fit
    /// it, and never more evaluations. `None`: the scenario's iterations.
    pub budget: Option<u64>,
    /// Warm start: paths (start first, goal last) whose control points become the first
    /// members of the initial population (single legs only).
    pub initial_paths: Vec<Vec<Point>>,
}

impl Job {
    /// `algorithm` from `seed`, at the scenario's iterations, cold.
    pub fn new(algorithm: Algorithm, seed: u64) -> Self {
        Self {
            algorithm,
            seed,
            budget: None,
            initial_paths: Vec::new(),
        }
    }

    /// The job a scenario names: its algorithm and seed.
    pub fn of(scenario: &Scenario) -> Self {
        Self::new(scenario.planner.algorithm, scenario.planner.seed)
    }

    /// The same job within `budget` evaluations per run.
    pub fn with_budget(mut self, budget: u64) -> Self {
        self.budget = Some(budget);
        self
    }
}

/// What a job gives.
#[derive(Debug, Clone, Serialize)]
#[serde(untagged)]
pub enum Outcome {
    /// One leg from start to goal.
    Plan(Box<Plan>),
    /// An inspection mission: the whole flight as one plan, the tour, the legs.
    Mission(Box<MissionPlan>),
}

impl Outcome {
    /// The plan of the whole flight.
    pub fn plan(&self) -> &Plan {
        match self {
            Outcome::Plan(p) => p,
            Outcome::Mission(m) => &m.plan,
        }
    }

    /// The plan of the whole flight, by value.
    pub fn into_plan(self) -> Plan {
        match self {
            Outcome::Plan(p) => *p,
            Outcome::Mission(m) => m.plan,
        }
    }

    /// The mission, if the scenario is one.
    pub fn mission(&self) -> Option<&MissionPlan> {
        match self {
            Outcome::Plan(_) => None,
            Outcome::Mission(m) => Some(m),
        }
    }

    /// The paths of the flights (one file each when exported): a single plan is one
    /// flight; a mission split into flights gives each flight's legs joined.
    pub fn flight_paths(&self) -> Vec<Vec<Point>> {
        self.flights().into_iter().map(|f| f.path).collect()
    }

    /// Each flight's path with its spray ranges and the samples an export keeps (a single
    /// plan is one flight).
    pub fn flights(&self) -> Vec<crate::mission::FlightPath> {
        match self {
            Outcome::Mission(m) if m.mission.flights.len() > 1 || m.coverage.is_some() => m
                .mission
                .flights
                .iter()
                .map(|f| {
                    crate::mission::join_parts(f.legs.iter().filter_map(|&i| m.legs.get(i)).map(
                        |l| {
                            (
                                l.plan.path.as_slice(),
                                l.spray_segments.as_slice(),
                                l.keep.as_slice(),
                            )
                        },
                    ))
                })
                .collect(),
            _ => vec![crate::mission::FlightPath {
                path: self.plan().path.clone(),
                ..Default::default()
            }],
        }
    }
}

/// Plans for one scenario; the world (or the `spso2021` model's DEM) is built once and
/// shared by every run (the planner is `Sync`: runs may go on in parallel).
#[derive(Debug, Clone)]
pub struct Planner {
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

/// The result of planning, in the shape of the `plan --format json` contract
/// (docs/contract.md).
#[derive(Debug, Clone, Serialize)]
pub struct Plan {
    /// Scenario name.
    pub scenario: String,
    /// Where the scenario came from, when it was loaded from a file or a built-in.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub source: Option<ScenarioSource>,
    /// Algorithm name.
    pub algorithm: &'static str,
    /// Seed of the run.
    pub seed: u64,
    /// No collision; clearance, height band, ceiling, space and pitch respected along every
    /// segment; length within the maximum.
    pub feasible: bool,
    /// Every broken rule, with where and by how much.
    pub violations: Vec<Violation>,
    /// Weighted cost terms.
    pub cost: Breakdown,
    /// The unweighted terms behind `cost`.
    pub cost_terms: RawTerms,
    /// Flown length, metres.
    pub length_m: f64,
    /// Straight start-goal distance, metres.
    pub straight_line_m: f64,
    /// Smallest clearance above the exact terrain over the samples, metres.
    pub min_clearance_m: f64,
    /// Proven lower bound of the clearance along every segment, metres.
    pub min_clearance_bound_m: f64,
    /// Largest height above the exact terrain over the samples, metres.
    pub max_agl_m: f64,
    /// Steepest segment, degrees.
    pub max_pitch_deg: f64,
    /// Highest sample, metres.
    pub max_altitude_m: f64,
    /// Swarm size.
    pub particles: usize,
    /// Iterations run.
    pub iterations: usize,
    /// Evaluations used, the initial population included.
    pub evaluations: u64,
    /// Why the run stopped.
    pub termination: Termination,
    /// First iteration after which the best cost stays within the convergence tolerance.
    pub converged_iteration: usize,
    /// Evaluations up to the converged iteration.
    pub converge_evaluations: u64,
    /// Relative tolerance of convergence.
    pub convergence_tol: f64,
    /// Wall time of the run, seconds.
    pub time_s: f64,
    /// Wall time up to the converged iteration, seconds.
    pub converge_time_s: f64,
    /// Largest spacing of path samples, metres.
    pub sample_spacing_m: f64,
    /// Bound of the height field's error against the exact terrain, metres.
    pub terrain_error_bound_m: f64,
    /// Best total cost after each iteration.
    pub history: Vec<f64>,
    /// Evaluations used by the end of each iteration.
    #[serde(skip)]
    pub evaluations_at: Vec<u64>,
    /// The optimised control points.
    pub control_points: Vec<Point>,
    /// The sampled flown path, start first, goal last.
    pub path: Vec<Point>,
    /// The best decision vector (in the algorithm's encoding; empty for a mission).
    #[serde(skip)]
    pub decision: Vec<f64>,
    /// How `auto` found the plan: its stages, lattices and, when no feasible path was
    /// found, why; absent for the other algorithms.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub auto: Option<crate::auto::AutoReport>,
    /// With `[uav.energy]`, a single flight's energy, battery and cargo (a mission reports
    /// them per leg and flight instead).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub energy: Option<crate::mission::FlightEnergy>,
}

/// What a path measures under a cost model: the part of a [`Plan`] that depends on the
/// path alone (and what `agripath evaluate` reports of a decision vector).
#[derive(Debug, Clone, Serialize)]
pub struct Measured {
    /// See [`Plan::feasible`].
    pub feasible: bool,
    /// See [`Plan::violations`].
    pub violations: Vec<Violation>,
    /// See [`Plan::cost`].
    pub cost: Breakdown,
    /// See [`Plan::cost_terms`].
    pub cost_terms: RawTerms,
    /// See [`Plan::length_m`].
    pub length_m: f64,
    /// See [`Plan::straight_line_m`].
    pub straight_line_m: f64,
    /// See [`Plan::min_clearance_m`].
    pub min_clearance_m: f64,
    /// See [`Plan::min_clearance_bound_m`].
    pub min_clearance_bound_m: f64,
    /// See [`Plan::max_agl_m`].
    pub max_agl_m: f64,
    /// See [`Plan::max_pitch_deg`].
    pub max_pitch_deg: f64,
    /// See [`Plan::max_altitude_m`].
    pub max_altitude_m: f64,
    /// See [`Plan::sample_spacing_m`].
    pub sample_spacing_m: f64,
    /// See [`Plan::terrain_error_bound_m`].
    pub terrain_error_bound_m: f64,
    /// See [`Plan::control_points`].
    pub control_points: Vec<Point>,
    /// See [`Plan::path`].
    pub path: Vec<Point>,
}

/// How a run went: the part of a [`Plan`] that comes from the optimizer's run.
#[derive(Debug, Clone)]
pub struct RunSummary {
    /// See [`Plan::particles`].
    pub particles: usize,
    /// See [`Plan::iterations`].
    pub iterations: usize,
    /// See [`Plan::evaluations`].
    pub evaluations: u64,
    /// See [`Plan::termination`].
    pub termination: Termination,
    /// See [`Plan::converged_iteration`].
    pub converged_iteration: usize,
    /// See [`Plan::converge_evaluations`].
    pub converge_evaluations: u64,
    /// See [`Plan::convergence_tol`].
    pub convergence_tol: f64,
    /// See [`Plan::time_s`].
    pub time_s: f64,
    /// See [`Plan::converge_time_s`].
    pub converge_time_s: f64,
    /// See [`Plan::history`].
    pub history: Vec<f64>,
    /// See [`Plan::evaluations_at`].
    pub evaluations_at: Vec<u64>,
}

impl RunSummary {
    /// The summary of a path no optimizer searched (a coverage pattern): no iterations, no
    /// evaluations.
    pub fn none(scenario: &Scenario) -> Self {
        Self {
            particles: 0,
            iterations: 0,
            evaluations: 0,
            termination: Termination::MaxIterations,
            converged_iteration: 0,
            converge_evaluations: 0,
            convergence_tol: scenario.planner.convergence_tol,
            time_s: 0.0,
            converge_time_s: 0.0,
            history: Vec::new(),
            evaluations_at: Vec::new(),
        }
    }

    /// The summary of one optimizer run under `scenario`'s settings.
    pub fn of(run: &RunResult, scenario: &Scenario) -> Self {
        Self {
            particles: scenario.planner.particles,
            iterations: run.iterations,
            evaluations: run.evaluations,
            termination: run.termination,
            converged_iteration: run.converged_iteration,
            converge_evaluations: run.converge_evaluations,
            convergence_tol: scenario.planner.convergence_tol,
            time_s: run.time_s,
            converge_time_s: run.converge_time_s,
            history: run.history.clone(),
            evaluations_at: run.evaluations_at.clone(),
        }
    }
}

impl Plan {
    /// The one place a plan is put together: whose it is, what its path measures, how the
    /// run went, and the decision vector it came from.
    pub fn assemble(
        scenario: &Scenario,
        source: Option<ScenarioSource>,
        job: &Job,
        m: Measured,
        r: RunSummary,
        decision: Vec<f64>,
    ) -> Plan {
        Plan {
            scenario: scenario.name.clone(),
            source,
            algorithm: job.algorithm.name(),
            seed: job.seed,
            feasible: m.feasible,
            violations: m.violations,
            cost: m.cost,
            cost_terms: m.cost_terms,
            length_m: m.length_m,
            straight_line_m: m.straight_line_m,
            min_clearance_m: m.min_clearance_m,
            min_clearance_bound_m: m.min_clearance_bound_m,
            max_agl_m: m.max_agl_m,
            max_pitch_deg: m.max_pitch_deg,
            max_altitude_m: m.max_altitude_m,
            particles: r.particles,
            iterations: r.iterations,
            evaluations: r.evaluations,
            termination: r.termination,
            converged_iteration: r.converged_iteration,
            converge_evaluations: r.converge_evaluations,
            convergence_tol: r.convergence_tol,
            time_s: r.time_s,
            converge_time_s: r.converge_time_s,
            sample_spacing_m: m.sample_spacing_m,
            terrain_error_bound_m: m.terrain_error_bound_m,
            history: r.history,
            evaluations_at: r.evaluations_at,
            control_points: m.control_points,
            path: m.path,
            decision,
            auto: None,
            energy: None,
        }
    }
}

/// The encoding `algorithm`'s decision vector uses: SPSO's spherical vectors, or Cartesian
/// control points.
pub fn encoding_of(algorithm: Algorithm) -> Encoding {
    match algorithm {
        Algorithm::Spso => Encoding::Spherical,
        _ => Encoding::Cartesian,
    }
}

impl Planner {
    /// Validates the scenario (a document alone, or one loaded with its files' data) and
    /// builds its cost model: agripath's flight model, or the `spso2021` comparison model
    /// when `cost.model` says so.
    pub fn new(scenario: impl Into<Loaded>) -> Result<Self, InvalidScenario> {
        Self::build(scenario.into(), None)
    }

    /// [`Planner::new`], sharing `other`'s world (terrain, height field, threats, obstacle
    /// grid) when both scenarios describe the same one ([`crate::problem::same_world`]),
    /// instead of building it again: many jobs over one field differing in UAV, endpoints,
    /// weights or optimizer settings build their world once. The plans are the same as with
    /// [`Planner::new`].
    pub fn new_sharing(
        scenario: impl Into<Loaded>,
        other: &Planner,
    ) -> Result<Self, InvalidScenario> {
        let scenario: Loaded = scenario.into();
        let world = match &other.model {
            Model::Flight { cartesian, .. }
                if crate::problem::same_world(&scenario, &other.scenario) =>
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
    pub fn leg(&self, start: Point, goal: Point, max_path_m: f64) -> Planner {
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
        Planner {
            scenario,
            model: Model::Flight {
                cartesian: Box::new(cartesian),
                spherical: Box::new(spherical),
            },
        }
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

    /// Whether planning the scenario plans an inspection mission.
    pub fn is_mission(&self) -> bool {
        self.problem().is_some()
            && !(self.scenario.inspection_points.is_empty() && self.scenario.fields.is_empty())
    }

    /// Whether the scenario covers fields (a coverage mission, [`crate::fieldwork`]).
    pub fn is_coverage(&self) -> bool {
        self.problem().is_some() && !self.scenario.fields.is_empty()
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

    /// What the path of decision vector `x` (in `encoding`) measures.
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

    /// The deterministic lattice plan (see [`crate::grid`]); `None` under `spso2021`.
    pub fn grid_plan(&self, grid: crate::grid::GridSpec) -> Option<crate::grid::GridPlan> {
        let problem = self.problem()?;
        Some(crate::grid::plan(
            &problem.cost,
            self.scenario.start.position,
            self.scenario.goal.position,
            self.scenario.planner.sample_spacing_m,
            grid,
        ))
    }

    /// Runs a job: the whole mission when the scenario has inspection points, else one
    /// plan from start to goal. `observer` sees every iteration (of every leg in turn).
    pub fn run(&self, job: &Job, observer: &mut dyn Observer) -> Outcome {
        if let (true, Some(problem)) = (self.is_coverage(), self.problem()) {
            Outcome::Mission(Box::new(crate::fieldwork::plan(
                self, problem, job, observer,
            )))
        } else if self.is_mission() {
            Outcome::Mission(Box::new(crate::mission::plan(self, job, observer)))
        } else {
            let mut plan = self.plan_leg(job, observer);
            crate::mission::flight_energy(self, &mut plan);
            Outcome::Plan(Box::new(plan))
        }
    }

    /// Plans the scenario's job (its algorithm and seed).
    pub fn plan(&self, observer: &mut dyn Observer) -> Outcome {
        self.run(&Job::of(&self.scenario), observer)
    }

    /// One plan from start to goal (inspection points aside).
    pub(crate) fn plan_leg(&self, job: &Job, observer: &mut dyn Observer) -> Plan {
        let Some(method) = job.algorithm.optimizer() else {
            let base = match &self.model {
                Model::Flight { cartesian, .. } => {
                    crate::auto::Subject::Flight(Problem::clone(cartesian))
                }
                Model::Spso2021 { cartesian, .. } => crate::auto::Subject::Spso(cartesian),
            };
            return crate::auto::plan(self, base, job, observer);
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
        let objective = self.objective(algorithm);
        let run = optim::run_warm(
            opt.as_mut(),
            objective,
            limits,
            job.seed,
            &initial,
            observer,
        );
        let measured = self.measure(encoding, &run.best_x);
        let summary = RunSummary::of(&run, &self.scenario);
        Plan::assemble(
            &self.scenario,
            self.scenario.source.clone(),
            job,
            measured,
            summary,
            run.best_x,
        )
    }
}
