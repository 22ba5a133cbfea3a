//! # agripath-optim
//!
//! Derivative-free optimizers over a box and the loop that runs them: PSO, the
//! Cauchy-Gaussian PSO (CGPSO), SPSO's PSO, DE, JADE, L-SHADE, IPOP-CMA-ES and a compass
//! search, with exact evaluation budgets, convergence records and run [`stats`].
//!
//! Optimizers see a box of decision variables and a cost function ([`Objective`]); they know
//! nothing about UAVs. Every evaluation goes through an [`Evaluator`], which counts them and
//! spreads a batch over threads with rayon. Randomness comes only from the [`Rng`] the
//! executor passes in, drawn in a fixed order on the calling thread, so a seed gives the
//! same run on one thread or many.

#![warn(missing_docs)]
#![cfg_attr(
    not(test),
    deny(clippy::unwrap_used, clippy::expect_used, clippy::panic)
)]

mod cgpso;
mod cmaes;
mod constraint;
mod de;
mod evaluator;
mod gain;
mod jade;
mod lbfgs;
mod lshade;
mod pattern;
mod pso;
mod spso;
pub mod stats;
mod swarm;

use std::time::Instant;

pub use evaluator::Evaluator;

use rand::SeedableRng;
use serde::Serialize;

pub use cgpso::{Cgpso, CgpsoParams, MutationMode, MutationTarget};
pub use cmaes::{CmaEs, CmaesParams};
pub use constraint::{
    rank, Constrained, Constraints, Handled, EPSILON_CONTROL, EPSILON_CP_MIN, EPSILON_THETA,
    RANK_BASE,
};
pub use de::{De, DeParams, DE_CR, DE_F};
pub use gain::GainFloor;
pub use jade::{Jade, JadeParams};
pub use lbfgs::{lbfgs, LbfgsParams, LbfgsResult, LbfgsStop};
pub use lshade::{LShade, LShadeParams};
pub use pattern::{PatternParams, PatternSearch};
pub use pso::{Pso, PsoParams};
pub use spso::{Spso, SpsoParams, SPSO_C, SPSO_VELOCITY_LIMIT, SPSO_W0, SPSO_W_DAMP};
pub(crate) use swarm::Swarm;

use serde::Deserialize;

/// Which optimizer runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Standard PSO (eq. 10-12).
    Pso,
    /// Cauchy-Gaussian PSO (eq. 13-17).
    Cgpso,
    /// Spherical-vector PSO (Phung and Ha 2021): PSO on nodes encoded as spherical vectors.
    Spso,
    /// Differential evolution, DE/rand/1/bin.
    De,
    /// JADE (Zhang and Sanderson 2009): DE/current-to-pbest/1 with an archive and adaptive
    /// F and CR.
    Jade,
    /// L-SHADE (Tanabe and Fukunaga 2014): success-history adaptation, an archive and a
    /// linearly shrinking population; the winner of CEC 2014.
    Lshade,
    /// CMA-ES with IPOP restarts (Hansen 2016; Auger and Hansen 2005).
    Cmaes,
}

impl Method {
    /// Every method, in a stable order.
    pub const ALL: [Method; 7] = [
        Method::Pso,
        Method::Cgpso,
        Method::Spso,
        Method::De,
        Method::Jade,
        Method::Lshade,
        Method::Cmaes,
    ];

    /// The name used in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Method::Pso => "pso",
            Method::Cgpso => "cgpso",
            Method::Spso => "spso",
            Method::De => "de",
            Method::Jade => "jade",
            Method::Lshade => "lshade",
            Method::Cmaes => "cmaes",
        }
    }

    /// Parses a name as written by [`Method::name`].
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|a| a.name() == name)
    }

    /// The method named `name`, or an error that lists the names there are.
    pub fn named(name: &str) -> Result<Self, UnknownMethod> {
        Self::from_name(name).ok_or_else(|| UnknownMethod(name.to_string()))
    }
}

/// A name [`Method::named`] does not know.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UnknownMethod(pub String);

impl std::fmt::Display for UnknownMethod {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let names: Vec<&str> = Method::ALL.iter().map(|m| m.name()).collect();
        write!(
            f,
            "no optimizer is called `{}`; there are {}",
            self.0,
            names.join(", ")
        )
    }
}

impl std::error::Error for UnknownMethod {}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The parameters of every optimizer, each owned by its optimizer's module; [`build`] picks
/// the one an method needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// PSO's.
    pub pso: PsoParams,
    /// CGPSO's.
    pub cgpso: CgpsoParams,
    /// SPSO's.
    pub spso: SpsoParams,
    /// DE's.
    pub de: DeParams,
    /// JADE's.
    pub jade: JadeParams,
    /// L-SHADE's.
    pub lshade: LShadeParams,
    /// CMA-ES's.
    pub cmaes: CmaesParams,
}

impl Settings {
    /// Every optimizer's published defaults, with `particles` as the population size of
    /// the population methods (PSO, CGPSO, SPSO, DE, JADE) and L-SHADE's and CMA-ES's
    /// sizes from the problem's dimension `dim`.
    pub fn published(particles: usize, dim: usize) -> Self {
        let pso = PsoParams {
            particles,
            ..PsoParams::default()
        };
        Self {
            pso,
            cgpso: CgpsoParams {
                pso,
                ..CgpsoParams::default()
            },
            spso: SpsoParams { particles },
            de: DeParams { size: particles },
            jade: JadeParams::with_size(particles),
            lshade: LShadeParams::published(dim),
            cmaes: CmaesParams::published(dim),
        }
    }
}

/// The random number generator of every run.
pub type Rng = rand_chacha::ChaCha8Rng;

/// Lower and upper bounds of each decision variable.
#[derive(Debug, Clone, PartialEq)]
pub struct Bounds {
    lo: Vec<f64>,
    hi: Vec<f64>,
}

impl Bounds {
    /// Bounds from parallel vectors; `lo[i] <= hi[i]`.
    pub fn new(lo: Vec<f64>, hi: Vec<f64>) -> Self {
        debug_assert_eq!(lo.len(), hi.len(), "bounds of unequal length");
        Self { lo, hi }
    }
    /// Number of variables.
    pub fn dim(&self) -> usize {
        self.lo.len()
    }
    /// Lower bounds.
    pub fn lo(&self) -> &[f64] {
        &self.lo
    }
    /// Upper bounds.
    pub fn hi(&self) -> &[f64] {
        &self.hi
    }
    /// `hi - lo` of variable `i`.
    pub fn range(&self, i: usize) -> f64 {
        self.hi[i] - self.lo[i]
    }
    /// Clamps `v` into the bounds of variable `i`.
    pub fn clamp(&self, i: usize, v: f64) -> f64 {
        v.clamp(self.lo[i], self.hi[i])
    }
}

/// A cost function over a box: what every optimizer minimises.
pub trait Objective: Sync {
    /// The box.
    fn bounds(&self) -> &Bounds;
    /// The cost of `x` (length `bounds().dim()`); lower is better, always finite.
    fn cost(&self, x: &[f64]) -> f64;
    /// Told by the run loop after the initial population and after every step, with the
    /// share of the run done (iterations over the planned ones when they all fit the
    /// budget, else evaluations over the budget); `true` when the costs it has handed out have changed meaning (the ε level of
    /// [`Handled`] moved): the optimizer then re-scores what it holds through
    /// [`Objective::rescore`]. Never, by default.
    fn advance(&self, _done: f64) -> bool {
        false
    }
    /// The cost, now, of a point this objective once scored `cost`. The same, by default.
    fn rescore(&self, cost: f64) -> f64 {
        cost
    }
}

/// What a NaN or infinite cost becomes: worse than any infeasible path's cost, and finite,
/// so that no optimizer ever prefers such a point and no sum or mean overflows.
pub const NON_FINITE_COST: f64 = 1e300;

/// `cost`, or [`NON_FINITE_COST`] when it is NaN or infinite.
#[inline(always)]
pub fn finite_cost(cost: f64) -> f64 {
    if cost.is_finite() {
        cost
    } else {
        NON_FINITE_COST
    }
}

/// Overwrites the first members of the population `flat` (each `bounds.dim()` long) with
/// the `initial` points, clamped to the box; points of the wrong length are skipped.
pub fn place_initial(flat: &mut [f64], bounds: &Bounds, initial: &[Vec<f64>]) {
    let d = bounds.dim();
    let fitting = initial.iter().filter(|x| x.len() == d);
    for (member, x) in flat.chunks_exact_mut(d).zip(fitting) {
        for (i, (m, &v)) in member.iter_mut().zip(x).enumerate() {
            *m = bounds.clamp(i, v);
        }
    }
}

/// One optimizer: set up once, then stepped once per iteration.
pub trait Optimizer {
    /// Name as on the command line.
    fn name(&self) -> &'static str;
    /// Creates and evaluates the initial population. The first members start at the
    /// `initial` points (clamped to the box; extra points beyond the population are
    /// ignored), the others at random; the random draws are the same with or without them.
    fn init(&mut self, eval: &mut Evaluator<'_>, rng: &mut Rng, initial: &[Vec<f64>]);
    /// Runs iteration `k` of `k_max` (1-based).
    fn step(&mut self, k: usize, k_max: usize, eval: &mut Evaluator<'_>, rng: &mut Rng);
    /// Best point found so far and its cost.
    fn best(&self) -> (&[f64], f64);
    /// Mean cost of the current population (for observers).
    fn mean_cost(&self) -> f64;
    /// Evaluations every step takes, when the optimizer knows it beforehand (the run loop
    /// then never starts a step that would overrun a budget); `None`: as many as the last
    /// step took (the initial population's, before the first).
    fn step_evaluations(&self) -> Option<u64> {
        None
    }
    /// Maps every cost the optimizer holds (its members', personal bests', best's, the
    /// records its stopping rules keep) through `rescore`, and picks its bests again: the
    /// objective's costs have changed meaning (see [`Objective::advance`]).
    fn rescore(&mut self, rescore: &dyn Fn(f64) -> f64);
    /// Whether the optimizer has stopped by its own rule (the run then ends with
    /// [`Termination::Converged`]); never, for the population methods.
    fn converged(&self) -> bool {
        false
    }
}

/// Evaluations `method` spends on its initial population and on each iteration under
/// `settings`. For the [`budget_driven`] methods, whose populations change, the least:
/// L-SHADE's smallest population (its first is `18 D` or half the budget, whichever is
/// less), CMA-ES's first run's.
pub fn evaluation_plan(method: Method, settings: &Settings) -> (u64, u64) {
    let m = settings.pso.particles as u64;
    match method {
        Method::Cgpso => match settings.cgpso.mutation_target {
            MutationTarget::GlobalBest => (m, m + 1),
            MutationTarget::EachParticle => (m, 2 * m),
        },
        Method::Pso | Method::Spso => (m, m),
        Method::De => (m.max(4), m.max(4)),
        Method::Jade => {
            let n = settings.jade.size.max(4) as u64;
            (n, n)
        }
        Method::Lshade => {
            let n = settings.lshade.min_size.max(4) as u64;
            (n, n)
        }
        Method::Cmaes => {
            let l = settings.cmaes.lambda(settings.cmaes.dim) as u64;
            (l, l)
        }
    }
}

/// Whether `method` plans its run by the evaluation budget rather than by iterations
/// (L-SHADE's population shrinks towards the budget's end; CMA-ES restarts with larger
/// populations): it always runs with one (the planner gives it its default budget when
/// the caller gives none).
pub fn budget_driven(method: Method) -> bool {
    matches!(method, Method::Lshade | Method::Cmaes)
}

/// The number of iterations `method` can run within `budget` evaluations under
/// `settings` (for a [`budget_driven`] method, an upper bound: the run stops at the
/// budget).
pub fn iterations_for_budget(method: Method, settings: &Settings, budget: u64) -> usize {
    let (init, per) = evaluation_plan(method, settings);
    let per = if budget_driven(method) { 1 } else { per.max(1) };
    (budget.saturating_sub(init) / per) as usize
}

/// Builds the optimizer `method` names with its parameters from `settings`.
pub fn build(method: Method, settings: &Settings) -> Box<dyn Optimizer + Send> {
    match method {
        Method::Pso => Box::new(Pso::new(settings.pso)),
        Method::Cgpso => Box::new(Cgpso::new(settings.cgpso)),
        Method::Spso => Box::new(Spso::new(settings.spso)),
        Method::De => Box::new(De::new(settings.de)),
        Method::Jade => Box::new(Jade::new(settings.jade)),
        Method::Lshade => Box::new(LShade::new(settings.lshade)),
        Method::Cmaes => Box::new(CmaEs::new(settings.cmaes)),
    }
}

/// What an observer sees after each iteration.
#[derive(Debug, Clone, Copy)]
pub struct IterationState {
    /// Iteration just finished (1-based).
    pub iteration: usize,
    /// Iterations planned.
    pub max_iterations: usize,
    /// Evaluations so far.
    pub evaluations: u64,
    /// Best cost so far.
    pub best_cost: f64,
    /// Mean cost of the population.
    pub mean_cost: f64,
    /// Seconds since the run started.
    pub elapsed_s: f64,
}

/// Called after every iteration (progress bars, logs, live plots).
pub trait Observer {
    /// One iteration finished.
    fn observe(&mut self, state: &IterationState);

    /// Asked after every iteration: `true` stops the run there, with
    /// [`Termination::Interrupted`] (a library caller's Ctrl-C). Never, by default.
    fn interrupted(&mut self) -> bool {
        false
    }
}

impl Observer for () {
    fn observe(&mut self, _: &IterationState) {}
}

impl<F: FnMut(&IterationState)> Observer for F {
    fn observe(&mut self, state: &IterationState) {
        self(state)
    }
}

/// Why a run stopped.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Termination {
    /// All iterations ran.
    #[default]
    MaxIterations,
    /// The evaluation budget was spent.
    MaxEvaluations,
    /// The wall-clock limit passed: the result is the best found so far.
    TimeLimit,
    /// The optimizer's own stopping rule held (the compass search's steps all reached
    /// their floor): more evaluations would not move it.
    Converged,
    /// The caller's observer asked to stop (a library user's Ctrl-C); the command line
    /// never stops this way.
    Interrupted,
}

/// Limits of one run.
#[derive(Debug, Clone, Copy)]
pub struct RunLimits {
    /// Iterations k_max.
    pub iterations: usize,
    /// Optional evaluation budget: no iteration starts that would overrun it.
    pub max_evaluations: Option<u64>,
    /// Relative tolerance of convergence.
    pub convergence_tol: f64,
    /// Optional wall-clock limit, seconds: no iteration starts after it.
    pub time_limit_s: Option<f64>,
}

impl RunLimits {
    /// The instant `time_limit_s` after `t0`, if there is a limit (and it can be told).
    pub fn deadline_from(&self, t0: Instant) -> Option<Instant> {
        self.time_limit_s
            .and_then(|t| std::time::Duration::try_from_secs_f64(t).ok())
            .and_then(|t| t0.checked_add(t))
    }
}

/// The outcome of one run.
#[derive(Debug, Clone, Serialize)]
pub struct RunResult {
    /// Best decision vector.
    pub best_x: Vec<f64>,
    /// Its cost.
    pub best_cost: f64,
    /// Best cost after each iteration (index 0 is iteration 1).
    pub history: Vec<f64>,
    /// Evaluations used by the end of each iteration.
    pub evaluations_at: Vec<u64>,
    /// Seconds elapsed at the end of each iteration.
    pub elapsed_at: Vec<f64>,
    /// Iterations run.
    pub iterations: usize,
    /// Evaluations used in all (the initial population included).
    pub evaluations: u64,
    /// Why it stopped.
    pub termination: Termination,
    /// First iteration after which the best cost stays within `convergence_tol` (relative)
    /// of the final best cost.
    pub converged_iteration: usize,
    /// Evaluations used up to the converged iteration.
    pub converge_evaluations: u64,
    /// Seconds up to the converged iteration.
    pub converge_time_s: f64,
    /// Seconds for the whole run.
    pub time_s: f64,
}

/// Runs `optimizer` on `objective` from `seed` until the limits, calling `observer` after
/// every iteration.
pub fn run(
    optimizer: &mut dyn Optimizer,
    objective: &dyn Objective,
    limits: RunLimits,
    seed: u64,
    observer: &mut dyn Observer,
) -> RunResult {
    run_warm(optimizer, objective, limits, seed, &[], observer)
}

/// [`run`] with the first members of the initial population at the `initial` points (a
/// warm start): the result is never worse than the best of them.
pub fn run_warm(
    optimizer: &mut dyn Optimizer,
    objective: &dyn Objective,
    limits: RunLimits,
    seed: u64,
    initial: &[Vec<f64>],
    observer: &mut dyn Observer,
) -> RunResult {
    let t0 = Instant::now();
    let mut rng = Rng::seed_from_u64(seed);
    let mut eval = Evaluator::new(objective)
        .with_budget(limits.max_evaluations)
        .with_deadline(limits.deadline_from(t0));
    optimizer.init(&mut eval, &mut rng, initial);
    if objective.advance(0.0) {
        optimizer.rescore(&|c| objective.rescore(c));
    }
    // Room for the usual run; a run to an evaluation budget may be given far more
    // iterations than it will take, so the records grow as it goes instead.
    let room = limits.iterations.min(4_096);
    let mut history = Vec::with_capacity(room);
    let mut evaluations_at = Vec::with_capacity(room);
    let mut elapsed_at = Vec::with_capacity(room);
    let mut termination = Termination::MaxIterations;
    // Evaluations the next step will take, estimated from the last one (the initial
    // population before the first): a step that would overrun the budget is not started.
    let mut per_step = eval.evaluations();
    // The share of the run done, as the objective is told it: by iterations when every
    // planned iteration fits the budget at the initial population's size (so that a run
    // to a budget and the same run to the iterations that fit it are told the same), else
    // by evaluations over the budget (the budget-driven methods).
    let by_iterations = limits
        .max_evaluations
        .is_none_or(|m| per_step.saturating_mul(1 + limits.iterations as u64) <= m);
    for k in 1..=limits.iterations {
        if limits
            .time_limit_s
            .is_some_and(|t| t0.elapsed().as_secs_f64() >= t)
        {
            termination = Termination::TimeLimit;
            break;
        }
        if optimizer.converged() {
            termination = Termination::Converged;
            break;
        }
        if let Some(n) = optimizer.step_evaluations() {
            per_step = n;
        }
        if limits
            .max_evaluations
            .is_some_and(|m| eval.evaluations() + per_step > m)
        {
            termination = Termination::MaxEvaluations;
            break;
        }
        let before = eval.evaluations();
        optimizer.step(k, limits.iterations, &mut eval, &mut rng);
        per_step = eval.evaluations() - before;
        let done = match limits.max_evaluations {
            Some(m) if !by_iterations => eval.evaluations() as f64 / m.max(1) as f64,
            _ => k as f64 / limits.iterations as f64,
        };
        if objective.advance(done) {
            optimizer.rescore(&|c| objective.rescore(c));
        }
        let best = optimizer.best().1;
        let elapsed = t0.elapsed().as_secs_f64();
        history.push(best);
        evaluations_at.push(eval.evaluations());
        elapsed_at.push(elapsed);
        observer.observe(&IterationState {
            iteration: k,
            max_iterations: limits.iterations,
            evaluations: eval.evaluations(),
            best_cost: best,
            mean_cost: optimizer.mean_cost(),
            elapsed_s: elapsed,
        });
        if observer.interrupted() {
            termination = Termination::Interrupted;
            break;
        }
        if limits
            .max_evaluations
            .is_some_and(|m| eval.evaluations() >= m)
        {
            termination = Termination::MaxEvaluations;
            break;
        }
    }
    let (best_x, best_cost) = optimizer.best();
    let converged = converged_index(&history, limits.convergence_tol);
    // With zero iterations the initial population is the result: converged at 0.
    let (converged_iteration, converge_evaluations, converge_time_s) = if history.is_empty() {
        (0, eval.evaluations(), t0.elapsed().as_secs_f64())
    } else {
        (
            converged + 1,
            evaluations_at[converged],
            elapsed_at[converged],
        )
    };
    RunResult {
        best_x: best_x.to_vec(),
        best_cost,
        iterations: history.len(),
        converged_iteration,
        converge_evaluations,
        converge_time_s,
        time_s: t0.elapsed().as_secs_f64(),
        history,
        evaluations_at,
        elapsed_at,
        evaluations: eval.evaluations(),
        termination,
    }
}

/// Index of the first entry of a non-increasing history after which every entry is within
/// `tol` (relative to the final value's magnitude) of the final value.
pub fn converged_index(history: &[f64], tol: f64) -> usize {
    let Some(&last) = history.last() else {
        return 0;
    };
    let slack = tol * last.abs().max(f64::MIN_POSITIVE);
    let mut idx = history.len() - 1;
    while idx > 0 && history[idx - 1] - last <= slack {
        idx -= 1;
    }
    idx
}

#[cfg(test)]
mod benchmarks;

#[cfg(test)]
mod tests;
