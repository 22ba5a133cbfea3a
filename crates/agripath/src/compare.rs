//! Many runs (one seed each) of several algorithms at equal evaluation budgets, with statistics:
//! the paper's Table 2 done with a distribution instead of one run.

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, Ordering};

use rayon::prelude::*;
use serde::Serialize;

use crate::leg::lattice::GridPlan;

use crate::optim::stats::{rank_sum, Summary};
use crate::planner::Planner;
use crate::report::auto::GridSpec;
use crate::scenario::Algorithm;
use crate::scenario::Job;

/// What to compare.
#[derive(Debug, Clone)]
pub struct CompareSpec {
    /// The algorithms, in report order.
    pub algorithms: Vec<Algorithm>,
    /// Runs per algorithm.
    pub runs: usize,
    /// Run `i` (from 0) of every algorithm uses seed `base_seed + i`: the same seeds for
    /// all, so runs pair up.
    pub base_seed: u64,
    /// Evaluations each run may spend (the initial population included).
    pub budget: u64,
    /// The algorithm the others are tested against.
    pub baseline: Algorithm,
    /// Lattice of the grid reference plan; `None` for no reference.
    pub reference: Option<GridSpec>,
}

/// A bad argument of a comparison: which one (`algos`, `baseline`, `runs`, `budget`) and
/// why; front ends name it their way (`--algos` on the command line).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BadArgument {
    /// The argument.
    pub argument: &'static str,
    /// Why it is refused.
    pub message: String,
}

fn bad(argument: &'static str, message: String) -> BadArgument {
    BadArgument { argument, message }
}

/// The algorithm called `name`, or why not (`argument` names where it was given).
pub fn algorithm_named(argument: &'static str, name: &str) -> Result<Algorithm, BadArgument> {
    Algorithm::from_name(name.trim()).ok_or_else(|| {
        bad(
            argument,
            format!(
                "unknown algorithm `{name}` (known: {})",
                Algorithm::ALL.map(Algorithm::name).join(", ")
            ),
        )
    })
}

/// The algorithms of a comparison, by name: none twice, at least one, the baseline first
/// when it is not listed; and the baseline.
pub fn algorithms_named(
    names: &[impl AsRef<str>],
    baseline: &str,
) -> Result<(Vec<Algorithm>, Algorithm), BadArgument> {
    let mut algorithms = Vec::new();
    for a in names {
        let alg = algorithm_named("algos", a.as_ref())?;
        if algorithms.contains(&alg) {
            return Err(bad("algos", format!("`{}` is listed twice", a.as_ref())));
        }
        algorithms.push(alg);
    }
    if algorithms.is_empty() {
        return Err(bad("algos", "name at least one algorithm".into()));
    }
    let baseline = algorithm_named("baseline", baseline)?;
    if !algorithms.contains(&baseline) {
        algorithms.insert(0, baseline);
    }
    Ok((algorithms, baseline))
}

/// Runs per algorithm: 1 to 100,000.
pub fn check_runs(runs: usize) -> Result<(), BadArgument> {
    if runs == 0 || runs > 100_000 {
        return Err(bad(
            "runs",
            format!("must be between 1 and 100000, got {runs}"),
        ));
    }
    Ok(())
}

/// Largest evaluation budget of one run (about a day of evaluations on one core).
pub const MAX_BUDGET: u64 = 1_000_000_000;

/// Each run's evaluation budget: `budget`, or the scenario's particles x (iterations + 1);
/// refused when it does not cover one iteration of every algorithm.
pub fn budget_for(
    planner: &Planner,
    algorithms: &[Algorithm],
    budget: Option<u64>,
) -> Result<u64, BadArgument> {
    let settings = planner.scenario().planner;
    let budget = budget.unwrap_or_else(|| settings.default_budget());
    if budget > MAX_BUDGET {
        return Err(bad(
            "budget",
            format!("must be at most {MAX_BUDGET} evaluations a run, got {budget}"),
        ));
    }
    let optimizer_settings = settings.optimizer_settings();
    let smallest = algorithms
        .iter()
        .map(|&a| a.evaluation_plan(&optimizer_settings))
        .map(|(init, per)| init + per)
        .max()
        .unwrap_or(0);
    if budget < smallest {
        return Err(bad(
            "budget",
            format!(
                "{budget} evaluations do not cover one iteration of every algorithm (at least {smallest} at {} particles)",
                settings.particles
            ),
        ));
    }
    Ok(budget)
}

/// One run's outcome.
#[derive(Debug, Clone, Serialize)]
pub struct RunRecord {
    /// Algorithm name.
    pub algorithm: &'static str,
    /// Run index from 0.
    pub run: usize,
    /// Its seed.
    pub seed: u64,
    /// Best total cost.
    pub best_cost: f64,
    /// Length of the best path, metres.
    pub length_m: f64,
    /// Whether the best path is feasible.
    pub feasible: bool,
    /// Converged iteration.
    pub converged_iteration: usize,
    /// Evaluations up to it.
    pub converge_evaluations: u64,
    /// Seconds up to it.
    pub converge_time_s: f64,
    /// Seconds for the run.
    pub time_s: f64,
    /// Evaluations used.
    pub evaluations: u64,
    /// Iterations run.
    pub iterations: usize,
    /// Best cost after each iteration.
    pub history: Vec<f64>,
    /// Evaluations used by the end of each iteration.
    pub evaluations_at: Vec<u64>,
    /// The best decision vector (empty for a mission).
    #[serde(skip)]
    pub best_x: Vec<f64>,
    /// The flown path, for a mission (its legs joined); empty for a single leg, whose path
    /// is [`Planner::path_of`] of `best_x`.
    #[serde(skip)]
    pub path: Vec<crate::path::Point>,
    /// The mission's visiting order (indices into `inspection_points`); empty for a leg.
    #[serde(skip)]
    pub order: Vec<usize>,
}

/// The rank-sum test of one algorithm's best costs against the baseline's.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Versus {
    /// Two-sided p-value.
    pub p: f64,
    /// Standardised statistic; negative when this algorithm's costs tend to be lower.
    pub z: f64,
    /// `+` significantly lower cost than the baseline at 0.05, `-` higher, `=` neither.
    pub verdict: &'static str,
}

/// Statistics of one algorithm over its runs.
#[derive(Debug, Clone, Serialize)]
pub struct AlgorithmSummary {
    /// Best total cost.
    pub cost: Summary,
    /// Path length, metres.
    pub length_m: Summary,
    /// Seconds to convergence.
    pub converge_time_s: Summary,
    /// Converged iteration.
    pub converged_iteration: Summary,
    /// Seconds per run.
    pub time_s: Summary,
    /// Evaluations per run.
    pub evaluations: Summary,
    /// Fraction of runs whose best path is feasible.
    pub feasible_rate: f64,
    /// Iterations that fit the budget.
    pub iterations: usize,
    /// Against the baseline; `None` for the baseline itself.
    pub versus_baseline: Option<Versus>,
    /// `mean cost / reference cost - 1`: how far above the grid reference the algorithm
    /// lands on average (negative where it beats the reference).
    pub gap_to_reference: Option<f64>,
}

/// The outcome of a comparison, in the shape of the `compare --format json` contract.
#[derive(Debug, Clone, Serialize)]
pub struct Comparison {
    /// Scenario name.
    pub scenario: String,
    /// Where the scenario came from, when the loader said.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub source: Option<crate::scenario::ScenarioSource>,
    /// Runs per algorithm.
    pub runs: usize,
    /// Seed of run 0.
    pub base_seed: u64,
    /// Evaluation budget of every run.
    pub budget: u64,
    /// Whether every run planned a mission (the budget is then per leg, costs and lengths
    /// are the whole mission's).
    pub mission: bool,
    /// The baseline's name.
    pub baseline: &'static str,
    /// Names in report order.
    pub order: Vec<&'static str>,
    /// The deterministic grid reference plan, when asked for.
    pub reference: Option<GridPlan>,
    /// Statistics per algorithm name.
    pub algorithms: BTreeMap<&'static str, AlgorithmSummary>,
    /// Every run, grouped by algorithm in report order, then by run.
    #[serde(skip)]
    pub records: Vec<RunRecord>,
}

/// Runs every algorithm `spec.runs` times through [`Planner::run`] at `spec.budget`
/// evaluations a run, in parallel on the current rayon pool, calling `progress` after each
/// run. The result does not depend on the number of threads.
///
/// On a mission (a scenario with inspection points) every run plans the whole mission,
/// each leg's optimizer on `spec.budget` evaluations (the budget is per leg, the same for
/// every algorithm). A run's cost is then the sum of its legs' costs, its length the joined
/// path's, its history the sum of the legs' best costs after each iteration, and it is
/// feasible when the whole mission is (every leg, every flight within range). Legs are
/// warm-started as `mission.warm_start` says, alike for every algorithm. There is no grid
/// reference for a mission.
pub fn compare(planner: &Planner, spec: &CompareSpec, progress: &(dyn Fn() + Sync)) -> Comparison {
    compare_until(planner, spec, progress, &AtomicBool::new(false))
}

/// [`compare`] that a caller can cut short: once `stop` is set, every run stops at its next
/// iteration boundary ([`crate::optim::Termination::Interrupted`]) and the comparison is of
/// no use (a Python caller's Ctrl-C).
pub fn compare_until(
    planner: &Planner,
    spec: &CompareSpec,
    progress: &(dyn Fn() + Sync),
    stop: &AtomicBool,
) -> Comparison {
    let mission = planner.is_mission();
    let records = run_all(spec, progress, |algorithm, run, seed| {
        let job = Job::new(algorithm, seed).with_budget(spec.budget);
        let outcome = planner.run(&job, &mut Until(stop));
        let order = outcome
            .mission()
            .map(|m| m.mission.order.clone())
            .unwrap_or_default();
        let plan = outcome.into_plan();
        RunRecord {
            algorithm: algorithm.name(),
            run,
            seed,
            best_cost: plan.measured.cost.total,
            length_m: plan.measured.length_m,
            feasible: plan.measured.feasible,
            converged_iteration: plan.run.converged_iteration,
            converge_evaluations: plan.run.converge_evaluations,
            converge_time_s: plan.run.converge_time_s,
            time_s: plan.run.time_s,
            evaluations: plan.run.evaluations,
            iterations: plan.run.iterations,
            history: plan.run.history,
            evaluations_at: plan.run.evaluations_at,
            best_x: plan.decision,
            path: if mission {
                plan.measured.path
            } else {
                Vec::new()
            },
            order,
        }
    });
    let reference = match mission {
        false => spec
            .reference
            .and_then(|g| planner.grid_plan(g))
            .filter(|r| r.found),
        true => None,
    };
    let mut c = summarise(planner.scenario(), spec, records, reference, mission);
    c.source = planner.source().cloned();
    c
}

/// Stops a run once the flag is set.
struct Until<'a>(&'a AtomicBool);

impl crate::optim::Observer for Until<'_> {
    fn observe(&mut self, _: &crate::optim::IterationState) {}

    fn interrupted(&mut self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
}

/// Runs `one(algorithm, run, seed)` for every algorithm and run of `spec`, in parallel on
/// the current rayon pool, calling `progress` after each; records in algorithm, then run
/// order, whatever the number of threads.
fn run_all(
    spec: &CompareSpec,
    progress: &(dyn Fn() + Sync),
    one: impl Fn(Algorithm, usize, u64) -> RunRecord + Sync,
) -> Vec<RunRecord> {
    let jobs: Vec<(Algorithm, usize)> = spec
        .algorithms
        .iter()
        .flat_map(|&a| (0..spec.runs).map(move |r| (a, r)))
        .collect();
    jobs.par_iter()
        .with_max_len(1)
        .map(|&(algorithm, run)| {
            let record = one(algorithm, run, spec.base_seed.wrapping_add(run as u64));
            progress();
            record
        })
        .collect()
}

/// Statistics of the runs, per algorithm and against the baseline.
fn summarise(
    scenario: &crate::scenario::Scenario,
    spec: &CompareSpec,
    records: Vec<RunRecord>,
    reference: Option<GridPlan>,
    mission: bool,
) -> Comparison {
    let of = |name: &str, f: &dyn Fn(&RunRecord) -> f64| -> Vec<f64> {
        records
            .iter()
            .filter(|r| r.algorithm == name)
            .map(f)
            .collect()
    };
    let baseline_costs = of(spec.baseline.name(), &|r| r.best_cost);
    let mut algorithms = BTreeMap::new();
    for &a in &spec.algorithms {
        let name = a.name();
        let costs = of(name, &|r| r.best_cost);
        let summary = |v: Vec<f64>| Summary::of(&v).unwrap_or(EMPTY);
        let cost = summary(costs.clone());
        let gap_to_reference = reference.as_ref().map(|r| cost.mean / r.cost.total - 1.0);
        let feasible = of(name, &|r| f64::from(u8::from(r.feasible)));
        let versus_baseline = (a != spec.baseline)
            .then(|| rank_sum(&costs, &baseline_costs))
            .flatten()
            .map(|t| Versus {
                p: t.p,
                z: t.z,
                verdict: if t.p >= 0.05 {
                    "="
                } else if t.z < 0.0 {
                    "+"
                } else {
                    "-"
                },
            });
        algorithms.insert(
            name,
            AlgorithmSummary {
                cost,
                length_m: summary(of(name, &|r| r.length_m)),
                converge_time_s: summary(of(name, &|r| r.converge_time_s)),
                converged_iteration: summary(of(name, &|r| r.converged_iteration as f64)),
                time_s: summary(of(name, &|r| r.time_s)),
                evaluations: summary(of(name, &|r| r.evaluations as f64)),
                feasible_rate: feasible.iter().sum::<f64>() / feasible.len().max(1) as f64,
                // The most any run took (budget-driven algorithms vary).
                iterations: records
                    .iter()
                    .filter(|r| r.algorithm == name)
                    .map(|r| r.iterations)
                    .max()
                    .unwrap_or(0),
                versus_baseline,
                gap_to_reference,
            },
        );
    }
    Comparison {
        scenario: scenario.name.clone(),
        source: None,
        runs: spec.runs,
        base_seed: spec.base_seed,
        budget: spec.budget,
        mission,
        baseline: spec.baseline.name(),
        order: spec.algorithms.iter().map(|a| a.name()).collect(),
        reference,
        algorithms,
        records,
    }
}

const EMPTY: Summary = Summary {
    mean: f64::NAN,
    std: f64::NAN,
    best: f64::NAN,
    worst: f64::NAN,
    median: f64::NAN,
};
