//! A finished plan: the path, its cost breakdown, constraint report and convergence.

use serde::Serialize;

use crate::cost::{Breakdown, RawTerms, Violation};
use crate::error::InvalidScenario;
use crate::optim::{self, Observer, RunLimits, Termination};
use crate::path::Point;
use crate::problem::{Encoding, Problem};
use crate::scenario::{Algorithm, Scenario};

/// Builds plans for one scenario; the world and its height field are built once and shared
/// by every run (the planner is `Sync`: runs may go on in parallel).
#[derive(Debug, Clone)]
pub struct Planner {
    scenario: Scenario,
    problem: Problem,
    spherical: Problem,
}

/// The result of planning, in the shape of the `plan --format json` contract.
#[derive(Debug, Clone, Serialize)]
pub struct Plan {
    /// Scenario name.
    pub scenario: String,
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
    /// The optimised control points.
    pub control_points: Vec<Point>,
    /// The sampled flown path, start first, goal last.
    pub path: Vec<Point>,
}

impl Planner {
    /// Validates the scenario and builds its problem. A scenario of the `spso2021` cost
    /// model is refused: plan it with [`crate::spso2021::ReferenceStudy`].
    pub fn new(scenario: Scenario) -> Result<Self, InvalidScenario> {
        if scenario.cost.model == crate::scenario::CostKind::Spso2021 {
            return Err(InvalidScenario {
                errors: vec![crate::error::Invalid {
                    key: "cost.model".into(),
                    reason: "`spso2021` scenarios are planned with spso2021::ReferenceStudy".into(),
                }],
            });
        }
        let problem = Problem::new(&scenario)?;
        let spherical = problem.with_encoding(Encoding::Spherical);
        Ok(Self {
            scenario,
            problem,
            spherical,
        })
    }

    /// A planner for one leg of a mission: the same world and settings between `start` and
    /// `goal`, with the longest path `max_path_m`; the world is shared, not rebuilt.
    pub fn leg(&self, start: Point, goal: Point, max_path_m: f64) -> Planner {
        let mut scenario = self.scenario.clone();
        scenario.start.position = start;
        scenario.goal.position = goal;
        scenario.uav.max_path_m = max_path_m;
        scenario.inspection_points.clear();
        let problem = self.problem.with_endpoints(start, goal, max_path_m);
        let spherical = problem.with_encoding(Encoding::Spherical);
        Planner {
            scenario,
            problem,
            spherical,
        }
    }

    /// The same planner running `iterations` iterations (the world is shared, not rebuilt).
    pub fn with_iterations(&self, iterations: usize) -> Planner {
        let mut p = self.clone();
        p.scenario.planner.iterations = iterations;
        p
    }

    /// The scenario planned for.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// The optimisation problem (Cartesian control points).
    pub fn problem(&self) -> &Problem {
        &self.problem
    }

    /// The problem in the encoding `algorithm` optimises.
    pub fn problem_for(&self, algorithm: Algorithm) -> &Problem {
        match algorithm.encoding() {
            Encoding::Cartesian => &self.problem,
            Encoding::Spherical => &self.spherical,
        }
    }

    /// The deterministic lattice reference plan (see [`crate::grid`]).
    pub fn reference(&self, grid: crate::grid::GridSpec) -> crate::grid::GridPlan {
        crate::grid::plan(
            &self.problem.cost,
            self.scenario.start.position,
            self.scenario.goal.position,
            self.scenario.planner.sample_spacing_m,
            grid,
        )
    }

    /// Plans with the scenario's algorithm and seed.
    pub fn plan(&self, observer: &mut dyn Observer) -> Plan {
        let p = &self.scenario.planner;
        self.plan_with(p.algorithm, p.seed, observer)
    }

    /// Plans with the given algorithm and seed, the other settings from the scenario.
    pub fn plan_with(&self, algorithm: Algorithm, seed: u64, observer: &mut dyn Observer) -> Plan {
        self.plan_seeded(algorithm, seed, &[], observer)
    }

    /// [`Planner::plan_with`] with a warm start: the first members of the initial population
    /// at the control points of the given paths (each start first, goal last; see
    /// [`Problem::encode_polyline`]), so the plan costs no more than the best of them.
    pub fn plan_seeded(
        &self,
        algorithm: Algorithm,
        seed: u64,
        initial_paths: &[Vec<Point>],
        observer: &mut dyn Observer,
    ) -> Plan {
        let spec = &self.scenario.planner;
        let mut opt = optim::build(algorithm, spec);
        let limits = RunLimits::from_spec(spec, spec.iterations, None);
        let problem = self.problem_for(algorithm);
        let initial: Vec<Vec<f64>> = initial_paths
            .iter()
            .map(|p| problem.encode_polyline(p))
            .collect();
        let run = optim::run_seeded(opt.as_mut(), problem, limits, seed, &initial, observer);
        let e = problem.evaluate_full(&run.best_x);
        Plan {
            scenario: self.scenario.name.clone(),
            algorithm: algorithm.name(),
            seed,
            feasible: !e.raw.infeasible,
            violations: e.violations,
            cost: e.breakdown,
            cost_terms: e.raw,
            length_m: e.stats.length_m,
            straight_line_m: self.problem.cost.straight_m,
            min_clearance_m: e.min_clearance_m,
            min_clearance_bound_m: e.stats.min_clearance_bound_m,
            max_agl_m: e.max_agl_m,
            max_pitch_deg: e.stats.max_pitch_deg,
            max_altitude_m: e.stats.max_altitude_m,
            particles: spec.particles,
            iterations: run.iterations,
            evaluations: run.evaluations,
            termination: run.termination,
            converged_iteration: run.converged_iteration,
            converge_evaluations: run.converge_evaluations,
            convergence_tol: spec.convergence_tol,
            time_s: run.time_s,
            converge_time_s: run.converge_time_s,
            sample_spacing_m: self.problem.sample_spacing(),
            terrain_error_bound_m: self.problem.cost.world.field.error_bound(),
            history: run.history,
            control_points: e.control_points,
            path: e.path,
        }
    }
}
