//! The plan of one flight, and its assembly from what the path measures and how the run
//! went.

use serde::Serialize;

use crate::optim::{RunResult, Termination};
use crate::path::Point;
use crate::report::{Breakdown, RawTerms, Violation};
use crate::scenario::{Job, Scenario, ScenarioSource};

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
    pub auto: Option<crate::report::auto::AutoReport>,
    /// With `[uav.energy]`, a single flight's energy, battery and cargo (a mission reports
    /// them per leg and flight instead).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub energy: Option<crate::report::mission::FlightEnergy>,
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
