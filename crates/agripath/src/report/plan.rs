//! The plan of one flight, and its assembly from what the path measures and how the run
//! went.

use serde::ser::{SerializeStruct, Serializer};
use serde::Serialize;

use crate::optim::{self, RunResult, Termination};
use crate::path::Point;
use crate::report::auto::AutoReport;
use crate::report::mission::FlightEnergy;
use crate::report::{Breakdown, RawTerms, Violation};
use crate::scenario::{Job, Scenario, ScenarioSource};

/// The result of planning, in the shape of the `plan --format json` contract
/// (docs/contract.md): whose plan it is, what its path measures ([`Measured`]), how the run
/// went ([`RunSummary`]), and the reports of `auto` and of the energy model.
///
/// Put together only by [`Plan::assemble`]; it becomes infeasible only through
/// [`Plan::add_violation`], so `feasible` is always "no violation".
#[derive(Debug, Clone)]
pub struct Plan {
    /// Scenario name.
    pub scenario: String,
    /// Where the scenario came from, when it was loaded from a file or a built-in.
    pub source: Option<ScenarioSource>,
    /// Algorithm name.
    pub algorithm: &'static str,
    /// Seed of the run.
    pub seed: u64,
    /// What the path measures: feasibility, violations, cost terms, length, clearance,
    /// the control points and the sampled path.
    pub measured: Measured,
    /// How the run went: iterations, evaluations, termination, convergence, history.
    pub run: RunSummary,
    /// The best decision vector (in the algorithm's encoding; empty for a mission).
    pub decision: Vec<f64>,
    /// How `auto` found the plan: its stages, lattices and, when no feasible path was
    /// found, why; absent for the other algorithms.
    pub auto: Option<AutoReport>,
    /// With `[uav.energy]`, a single flight's energy, battery and cargo (a mission reports
    /// them per leg and flight instead).
    pub energy: Option<FlightEnergy>,
}

/// The JSON of a plan keeps the contract's key order, which interleaves what the path
/// measures with how the run went (docs/contract.md).
impl Serialize for Plan {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let (m, r) = (&self.measured, &self.run);
        let mut st = serializer.serialize_struct("Plan", 31)?;
        st.serialize_field("scenario", &self.scenario)?;
        match &self.source {
            Some(source) => st.serialize_field("source", source)?,
            None => st.skip_field("source")?,
        }
        st.serialize_field("algorithm", self.algorithm)?;
        st.serialize_field("seed", &self.seed)?;
        st.serialize_field("feasible", &m.feasible)?;
        st.serialize_field("violations", &m.violations)?;
        st.serialize_field("cost", &m.cost)?;
        st.serialize_field("cost_terms", &m.cost_terms)?;
        st.serialize_field("length_m", &m.length_m)?;
        st.serialize_field("straight_line_m", &m.straight_line_m)?;
        st.serialize_field("min_clearance_m", &m.min_clearance_m)?;
        st.serialize_field("min_clearance_bound_m", &m.min_clearance_bound_m)?;
        st.serialize_field("max_agl_m", &m.max_agl_m)?;
        st.serialize_field("max_pitch_deg", &m.max_pitch_deg)?;
        st.serialize_field("max_altitude_m", &m.max_altitude_m)?;
        st.serialize_field("particles", &r.particles)?;
        st.serialize_field("iterations", &r.iterations)?;
        st.serialize_field("evaluations", &r.evaluations)?;
        st.serialize_field("termination", &r.termination)?;
        st.serialize_field("converged_iteration", &r.converged_iteration)?;
        st.serialize_field("converge_evaluations", &r.converge_evaluations)?;
        st.serialize_field("convergence_tol", &r.convergence_tol)?;
        st.serialize_field("time_s", &r.time_s)?;
        st.serialize_field("converge_time_s", &r.converge_time_s)?;
        st.serialize_field("sample_spacing_m", &m.sample_spacing_m)?;
        st.serialize_field("terrain_error_bound_m", &m.terrain_error_bound_m)?;
        st.serialize_field("history", &r.history)?;
        st.serialize_field("control_points", &m.control_points)?;
        st.serialize_field("path", &m.path)?;
        match &self.auto {
            Some(auto) => st.serialize_field("auto", auto)?,
            None => st.skip_field("auto")?,
        }
        match &self.energy {
            Some(energy) => st.serialize_field("energy", energy)?,
            None => st.skip_field("energy")?,
        }
        st.end()
    }
}

/// What a path measures under a cost model: the part of a [`Plan`] that depends on the
/// path alone (and what `agripath evaluate` reports of a decision vector).
#[derive(Debug, Clone, Serialize)]
pub struct Measured {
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
    /// Largest spacing of path samples, metres.
    pub sample_spacing_m: f64,
    /// Bound of the height field's error against the exact terrain, metres.
    pub terrain_error_bound_m: f64,
    /// The optimised control points.
    pub control_points: Vec<Point>,
    /// The sampled flown path, start first, goal last.
    pub path: Vec<Point>,
}

/// How a run went: the part of a [`Plan`] that comes from the optimizer's run.
#[derive(Debug, Clone, Serialize)]
pub struct RunSummary {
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
    /// Best total cost after each iteration.
    pub history: Vec<f64>,
    /// Evaluations used by the end of each iteration.
    #[serde(skip)]
    pub evaluations_at: Vec<u64>,
}

impl RunSummary {
    /// The summary of a path no optimizer searched (a coverage pattern): no iterations, no
    /// evaluations.
    pub fn none(scenario: &Scenario) -> Self {
        Self::from_progress(0, scenario.planner.convergence_tol, Progress::default())
    }

    /// The summary of one optimizer run under `scenario`'s settings.
    pub fn of(run: &RunResult, scenario: &Scenario) -> Self {
        let progress = Progress {
            iterations: run.iterations,
            evaluations: run.evaluations,
            termination: run.termination,
            time_s: run.time_s,
            history: run.history.clone(),
            evaluations_at: run.evaluations_at.clone(),
            elapsed_at: run.elapsed_at.clone(),
        };
        let p = &scenario.planner;
        Self::from_progress(p.particles, p.convergence_tol, progress)
    }

    /// The summary of a run from what it recorded (one optimizer's run, or `auto`'s
    /// stages): the convergence point is found in the history as the optimizer crate's run
    /// finds it ([`optim::converged_index`]); with no history, the run converged at its
    /// end. Every summary but a mission's ([`RunSummary::joined`]) is made here.
    pub fn from_progress(particles: usize, convergence_tol: f64, p: Progress) -> Self {
        let (converged_iteration, converge_evaluations, converge_time_s) = if p.history.is_empty() {
            (0, p.evaluations, p.time_s)
        } else {
            let c = optim::converged_index(&p.history, convergence_tol);
            (c + 1, p.evaluations_at[c], p.elapsed_at[c])
        };
        Self {
            particles,
            iterations: p.iterations,
            evaluations: p.evaluations,
            termination: p.termination,
            converged_iteration,
            converge_evaluations,
            convergence_tol,
            time_s: p.time_s,
            converge_time_s,
            history: p.history,
            evaluations_at: p.evaluations_at,
        }
    }

    /// The summary of a mission whose legs ran one after another: the history is the sum
    /// of the legs' best costs after each iteration (a leg that stopped early keeps its
    /// last value), the evaluations by each iteration likewise; iterations and the
    /// converged iteration are the legs' largest, evaluations and times their sums; a leg
    /// stopped by the time limit stops the mission by it.
    pub fn joined<'a>(
        particles: usize,
        convergence_tol: f64,
        legs: impl Iterator<Item = &'a RunSummary> + Clone,
    ) -> Self {
        let rounds = legs.clone().map(|l| l.history.len()).max().unwrap_or(0);
        let history: Vec<f64> = (0..rounds)
            .map(|i| {
                legs.clone()
                    .filter_map(|l| l.history.get(i).or(l.history.last()))
                    .sum()
            })
            .collect();
        let evaluations_at: Vec<u64> = (0..rounds)
            .map(|i| {
                legs.clone()
                    .map(|l| {
                        l.evaluations_at
                            .get(i)
                            .or(l.evaluations_at.last())
                            .copied()
                            .unwrap_or(l.evaluations)
                    })
                    .sum()
            })
            .collect();
        let mut s = Self {
            particles,
            iterations: 0,
            evaluations: 0,
            termination: Termination::MaxIterations,
            converged_iteration: 0,
            converge_evaluations: 0,
            convergence_tol,
            time_s: 0.0,
            converge_time_s: 0.0,
            history,
            evaluations_at,
        };
        for l in legs {
            s.evaluations += l.evaluations;
            s.time_s += l.time_s;
            s.iterations = s.iterations.max(l.iterations);
            s.converged_iteration = s.converged_iteration.max(l.converged_iteration);
            s.converge_evaluations += l.converge_evaluations;
            s.converge_time_s += l.converge_time_s;
            if l.termination == Termination::TimeLimit {
                s.termination = Termination::TimeLimit;
            }
        }
        s
    }
}

/// What a run made of stages records as it goes (see [`RunSummary::from_progress`]).
#[derive(Debug, Clone, Default)]
pub struct Progress {
    /// Iterations run.
    pub iterations: usize,
    /// Evaluations used.
    pub evaluations: u64,
    /// Why the run stopped.
    pub termination: Termination,
    /// Wall time of the run, seconds.
    pub time_s: f64,
    /// Best cost after each iteration.
    pub history: Vec<f64>,
    /// Evaluations by the end of each iteration.
    pub evaluations_at: Vec<u64>,
    /// Seconds elapsed at the end of each iteration.
    pub elapsed_at: Vec<f64>,
}

impl Measured {
    /// Paths joined end to end (a path that starts where the last ended drops its first
    /// point): control points and violations in order (each violation's stretch moved
    /// along the joined path, its message prefixed by its part's label), cost terms and
    /// lengths summed, clearances the least, heights and pitch the largest; the terrain's
    /// error bound is the first part's.
    pub fn joined<'a>(parts: impl Iterator<Item = (&'a Measured, String)>, spacing: f64) -> Self {
        let mut path: Vec<Point> = Vec::new();
        let mut control_points = Vec::new();
        let mut violations: Vec<Violation> = Vec::new();
        let mut cost = Breakdown::default();
        let mut terms = RawTerms::default();
        let (mut length, mut straight) = (0.0, 0.0);
        let (mut min_clr, mut min_bound) = (f64::INFINITY, f64::INFINITY);
        let (mut max_agl, mut max_pitch, mut max_alt) =
            (f64::NEG_INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY);
        let mut terrain_error_bound_m = None;
        for (p, label) in parts {
            terrain_error_bound_m.get_or_insert(p.terrain_error_bound_m);
            if path.last() == p.path.first() {
                path.extend_from_slice(&p.path[1..]);
            } else {
                path.extend_from_slice(&p.path);
            }
            control_points.extend_from_slice(&p.control_points);
            for v in &p.violations {
                let mut v = v.clone();
                v.from_m += length;
                v.to_m += length;
                v.message = format!("{label}: {}", v.message);
                violations.push(v);
            }
            for (t, s) in [
                (&mut cost.total, p.cost.total),
                (&mut cost.length, p.cost.length),
                (&mut cost.collision, p.cost.collision),
                (&mut cost.threat, p.cost.threat),
                (&mut cost.elevation, p.cost.elevation),
                (&mut cost.penalty, p.cost.penalty),
                (&mut terms.collision, p.cost_terms.collision),
                (&mut terms.threat, p.cost_terms.threat),
                (&mut terms.elevation, p.cost_terms.elevation),
                (&mut terms.violation, p.cost_terms.violation),
            ] {
                *t += s;
            }
            terms.infeasible |= p.cost_terms.infeasible;
            length += p.length_m;
            straight += p.straight_line_m;
            min_clr = min_clr.min(p.min_clearance_m);
            min_bound = min_bound.min(p.min_clearance_bound_m);
            max_agl = max_agl.max(p.max_agl_m);
            max_pitch = max_pitch.max(p.max_pitch_deg);
            max_alt = max_alt.max(p.max_altitude_m);
        }
        terms.length_ratio = if straight > 0.0 {
            length / straight
        } else {
            1.0
        };
        Measured {
            feasible: !terms.infeasible && violations.is_empty(),
            violations,
            cost,
            cost_terms: terms,
            length_m: length,
            straight_line_m: straight,
            min_clearance_m: min_clr,
            min_clearance_bound_m: min_bound,
            max_agl_m: max_agl,
            max_pitch_deg: max_pitch,
            max_altitude_m: max_alt,
            sample_spacing_m: spacing,
            terrain_error_bound_m: terrain_error_bound_m.unwrap_or(0.0),
            control_points,
            path,
        }
    }

    /// Adds a rule the path breaks: the path is then infeasible (the one way a measured
    /// path or a plan becomes so, keeping `feasible` exactly "no violation").
    pub fn add_violation(&mut self, v: Violation) {
        self.violations.push(v);
        self.feasible = false;
        self.cost_terms.infeasible = true;
    }
}

impl Plan {
    /// The one place a plan is put together: whose it is, what its path measures, how the
    /// run went, and the decision vector it came from.
    pub fn assemble(
        scenario: &Scenario,
        source: Option<ScenarioSource>,
        job: &Job,
        measured: Measured,
        run: RunSummary,
        decision: Vec<f64>,
    ) -> Plan {
        Plan {
            scenario: scenario.name.clone(),
            source,
            algorithm: job.algorithm.name(),
            seed: job.seed,
            measured,
            run,
            decision,
            auto: None,
            energy: None,
        }
    }

    /// The plan with `auto`'s report of how it was found.
    pub fn with_auto(mut self, report: AutoReport) -> Plan {
        self.auto = Some(report);
        self
    }

    /// The plan with a single flight's energy report and the rules the energy model says
    /// it breaks.
    pub fn with_energy(mut self, energy: FlightEnergy, violations: Vec<Violation>) -> Plan {
        for v in violations {
            self.add_violation(v);
        }
        self.energy = Some(energy);
        self
    }

    /// Adds a rule the plan breaks ([`Measured::add_violation`]).
    pub fn add_violation(&mut self, v: Violation) {
        self.measured.add_violation(v);
    }
}
