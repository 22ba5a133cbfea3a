//! `--algo auto`: the planner a user gets by default. It finds a feasible path whenever the
//! lattice holds one, then improves it, in four stages:
//!
//! 1. **Lattice.** A* over the real cost model ([`crate::leg::lattice`]) on a coarse lattice (the
//!    longer horizontal side in [`COARSE_CELLS`] cells, the height range in
//!    [`COARSE_LEVELS`] levels), refined by halving both spacings while it finds no
//!    feasible path, down to the finest lattice of at most [`MAX_LATTICE_NODES`] nodes.
//!    Bounded: the node arrays take at most 18 bytes a node (38 MB at the finest), the open
//!    list at most [`lattice::MAX_OPEN`] entries (16 bytes each), and the stage stops at
//!    [`LATTICE_SECONDS`] or 40 % of `--time-limit`. Each lattice is searched with a
//!    vertical safety margin (the path the fit follows) and without (a candidate of its
//!    own). Lattice edges are not path evaluations and do not count against the evaluation
//!    budget; their number is reported.
//! 2. **Fit.** The lattice path expressed in the optimizer's encoding: control points at even
//!    fractions of its length, or at its corners with points between, the count grown from
//!    the scenario's until the spline through them is feasible (a path through two gaps
//!    needs more than three). Each candidate costs one evaluation.
//! 3. **Global**, only while no fit is feasible (the lattice found nothing, or no spline
//!    through it keeps the rules): PSO warm-started from the fitted members, perturbed
//!    copies of them and a mission leg's own warm start, on [`GLOBAL_SHARE`] of the
//!    remaining budget. When a fit is feasible it is skipped: measured on four scenarios
//!    (docs/results.md), a warm-started PSO or DE on 20 or 50 % of the budget never did
//!    better than the compass search given all of it.
//! 4. **Polish.** A compass search ([`crate::optim::PatternSearch`]) from the best so far,
//!    until its steps all reach their floor or the budget is spent; then, on whatever is
//!    left, a local CMA-ES ([`crate::optim::CmaEs`], first step [`POLISH_SIGMA`], restarts
//!    at the best point with the same population) from the compass search's best.
//!
//! Every stage ranks candidates by feasibility rules ([`rank`]): any feasible path beats any
//! infeasible one, feasible ones by their cost, infeasible ones by how far they break the
//! rules. The plan is the best path of any stage by the same rules, so it is feasible when
//! any stage found a feasible path and never costs more than the best one found; it says
//! which stage produced it and the best cost after each stage. Everything is deterministic:
//! one seed gives one plan on any thread count.
//!
//! When the finest lattice holds no feasible path, the search says why: it searches again
//! with one rule waived at a time and reports the rules whose waiving opens a route, and
//! where the cheapest such route breaks them. The least-bad plan (warm-started from that
//! route) is returned marked infeasible.
//!
//! Under the `spso2021` model the lattice is two-dimensional (nodes at the middle of the
//! height band), the path keeps the scenario's node count (its cost depends on it) and the
//! reported cost stays the reference's.

use std::time::Instant;

use crate::leg::lattice;
use crate::leg::LegPlanner;
use crate::model::problem::Problem;
use crate::model::segments::{FlightSegments, Segments, Waived};
use crate::model::spso2021::{Spso2021Model, SpsoSegments};
use crate::optim::{
    self, Bounds, Objective, Observer, PatternParams, PatternSearch, RunLimits, Termination,
};
use crate::path::Point;
use crate::report::auto::GridSpec;
use crate::report::auto::{AutoReport, LatticeTry, NoFeasiblePath, Stage, StageKind};
use crate::report::ViolationKind;
use crate::report::{Measured, Plan, Progress, RunSummary};
use crate::scenario::Job;

/// Cells along the longer horizontal side of the coarsest lattice.
pub const COARSE_CELLS: f64 = 80.0;
/// Levels over the height range of the coarsest lattice.
pub const COARSE_LEVELS: f64 = 20.0;
/// Most nodes of a lattice: refinement stops before a finer one would have more.
pub const MAX_LATTICE_NODES: usize = 1 << 21;
/// Longest time of the lattice stage without a `--time-limit`, seconds.
pub const LATTICE_SECONDS: f64 = 20.0;
/// Least time the searches that explain an infeasible lattice get beyond the lattice
/// stage's bound, without a `--time-limit`.
const EXPLAIN_SECONDS: std::time::Duration = std::time::Duration::from_secs(5);
/// Share of the evaluation budget left after the fit that the global stage spends.
pub const GLOBAL_SHARE: f64 = 0.5;
/// First step size of the polish's CMA-ES, as a fraction of each variable's range.
pub const POLISH_SIGMA: f64 = 0.003;
/// Standard deviation of the perturbed copies of the warm start in the global stage, as a
/// fraction of each variable's range.
pub const SPREAD: f64 = 0.02;
/// Costs of infeasible candidates start here in [`rank`].
pub const RANK_BASE: f64 = 1e9;
/// Most candidates the fit stage evaluates.
const MAX_FIT_CANDIDATES: usize = 48;

/// The feasibility rule as one number: a feasible candidate's `cost` (kept below half of
/// [`RANK_BASE`]), an infeasible one's `RANK_BASE + violation`. Lower is better.
pub fn rank(cost: f64, violation: f64) -> f64 {
    if violation > 0.0 {
        RANK_BASE + violation
    } else {
        cost.min(0.5 * RANK_BASE)
    }
}

/// The model a stage works on: the flight model with some number of control points, or the
/// `spso2021` model.
#[derive(Clone)]
pub(crate) enum Subject<'a> {
    Flight(Problem),
    Spso(&'a Spso2021Model),
}

impl Subject<'_> {
    fn bounds(&self) -> &Bounds {
        match self {
            Subject::Flight(p) => p.bounds(),
            Subject::Spso(m) => m.bounds(),
        }
    }
    fn graded(&self, x: &[f64]) -> (f64, f64) {
        match self {
            Subject::Flight(p) => p.graded(x),
            Subject::Spso(m) => m.graded(x),
        }
    }
    fn measure(&self, x: &[f64]) -> Measured {
        match self {
            Subject::Flight(p) => p.measure(x),
            Subject::Spso(m) => m.measure(x),
        }
    }
    fn control_points(&self) -> usize {
        match self {
            Subject::Flight(p) => p.control_points(),
            Subject::Spso(m) => m.node_count(),
        }
    }
}

/// A subject's cost under the feasibility rule: what the optimizers of `auto` minimise.
/// It remembers the model's cost of the best-ranked point it has scored, so that a plan's
/// history is in the model's units rather than in ranks.
struct Ruled<'a, 'b> {
    subject: &'a Subject<'b>,
    /// Rank and model cost of the best point scored so far.
    best: std::sync::Mutex<(f64, f64)>,
    /// The bits of that rank (ranks are never negative, so their bits order as they do),
    /// read without the lock: only a point at least as good takes it.
    best_rank: std::sync::atomic::AtomicU64,
}

impl<'a, 'b> Ruled<'a, 'b> {
    fn new(subject: &'a Subject<'b>) -> Self {
        Self {
            subject,
            best: std::sync::Mutex::new((f64::INFINITY, f64::INFINITY)),
            best_rank: std::sync::atomic::AtomicU64::new(f64::INFINITY.to_bits()),
        }
    }

    /// The model's cost of the best-ranked point scored so far.
    fn best_cost(&self) -> f64 {
        match self.best.lock() {
            Ok(b) => b.1,
            Err(poisoned) => poisoned.into_inner().1,
        }
    }
}

impl Objective for Ruled<'_, '_> {
    fn bounds(&self) -> &Bounds {
        self.subject.bounds()
    }
    fn cost(&self, x: &[f64]) -> f64 {
        let (c, v) = self.subject.graded(x);
        let c = optim::finite_cost(c);
        let r = rank(c, v);
        use std::sync::atomic::Ordering::Relaxed;
        if r.to_bits() <= self.best_rank.load(Relaxed) {
            let mut b = match self.best.lock() {
                Ok(b) => b,
                Err(poisoned) => poisoned.into_inner(),
            };
            // Ties by the model's cost, so that the result does not depend on the order in
            // which parallel evaluations arrive.
            if r < b.0 || (r == b.0 && c < b.1) {
                *b = (r, c);
                self.best_rank.store(r.to_bits(), Relaxed);
            }
        }
        r
    }
}

/// The best candidate so far, by the feasibility rule.
struct Best {
    rank: f64,
    measured: Measured,
    decision: Vec<f64>,
    stage: StageKind,
}

impl Best {
    /// Keeps `measured` if its rank `r` ([`rank`]) beats the best so far.
    fn offer(
        slot: &mut Option<Best>,
        r: f64,
        measured: Measured,
        decision: Vec<f64>,
        stage: StageKind,
    ) {
        if slot.as_ref().is_none_or(|b| r < b.rank) {
            *slot = Some(Best {
                rank: r,
                measured,
                decision,
                stage,
            });
        }
    }

    /// [`Best::offer`] of the decision vector `x` of `subject`, whose rank `r` the stage
    /// has already computed (no evaluation is repeated).
    fn offer_x(
        slot: &mut Option<Best>,
        subject: &Subject<'_>,
        x: &[f64],
        r: f64,
        stage: StageKind,
    ) {
        Best::offer(slot, r, subject.measure(x), x.to_vec(), stage);
    }
}

/// Plans one leg with `auto`; see the module documentation.
pub(crate) fn plan(
    planner: &LegPlanner,
    base: Subject<'_>,
    job: &Job,
    observer: &mut dyn Observer,
) -> Plan {
    let t0 = Instant::now();
    let sc = planner.scenario();
    let spec = &sc.planner;
    let time_limit = spec.time_limit_s;
    let remaining = |t0: Instant| time_limit.map(|l| (l - t0.elapsed().as_secs_f64()).max(0.0));
    let budget = job.budget.unwrap_or_else(|| spec.default_budget());
    let mut stages = Vec::new();
    let mut best: Option<Best> = None;

    // 1. Lattice.
    let lattice_deadline = t0
        + std::time::Duration::from_secs_f64(
            time_limit.map_or(LATTICE_SECONDS, |l| (0.4 * l).min(LATTICE_SECONDS)),
        );
    let (start, goal) = base.endpoints();
    let (lattices, margined, plain) = refine(&base, start, goal, lattice_deadline);
    // The shortcut lattice paths themselves are candidates of the flight model (a polyline
    // the spline may not reproduce); the spso2021 model's path is a polyline of nodes,
    // which the fit reproduces exactly when it has few enough corners.
    for f in [&margined, &plain].into_iter().flatten() {
        let Subject::Flight(problem) = &base else {
            break;
        };
        let path = lattice::sample_polyline(&f.waypoints, problem.sample_spacing());
        let corners = f.waypoints[1..f.waypoints.len() - 1].to_vec();
        let m = problem.measure_path(path, corners);
        let r = rank(m.cost.total, m.cost_terms.violation_degree());
        Best::offer(&mut best, r, m, Vec::new(), StageKind::Lattice);
    }
    // The fit follows the margin's path, which leaves the spline room.
    let found = margined.or(plain);
    let finest = lattices.last().map(|l| l.grid);
    let lattice_time = t0.elapsed().as_secs_f64();
    let detail = match (&found, lattices.last()) {
        (Some(f), Some(l)) => format!(
            "feasible path on the {} lattice ({} nodes, {} expanded), {} corners after shortcuts",
            spacing(l.grid),
            l.nodes,
            l.expanded,
            f.waypoints.len().saturating_sub(2)
        ),
        (None, Some(l)) => format!(
            "no feasible path down to the {} lattice ({} nodes){}",
            spacing(l.grid),
            l.nodes,
            if l.timed_out {
                ", stopped by its time bound"
            } else {
                ""
            }
        ),
        _ => "no lattice".into(),
    };
    push_stage(
        &mut stages,
        &best,
        StageKind::Lattice,
        0,
        lattice_time,
        detail,
    );

    // Why not, when the lattice holds no feasible route; the route that breaks the
    // blocking rule least seeds the later stages.
    let mut no_path = None;
    let mut seed_waypoints = found.as_ref().map(|f| f.waypoints.clone());
    let out_of_time = lattices.last().is_some_and(|l| l.timed_out);
    if found.is_none() {
        if let (Some(grid), false) = (finest, out_of_time) {
            // The waived searches get until the lattice stage's bound or 5 s more,
            // whichever is later; within a time limit, until 70 % of it.
            let deadline = match time_limit {
                Some(l) => t0 + std::time::Duration::from_secs_f64(0.7 * l),
                None => lattice_deadline.max(Instant::now() + EXPLAIN_SECONDS),
            };
            let (why, route) = explain(&base, start, goal, grid, deadline);
            no_path = Some(why);
            seed_waypoints = route;
        } else if let Some(l) = lattices.last() {
            no_path = Some(NoFeasiblePath {
                blocking: Vec::new(),
                at: None,
                message: format!(
                    "the lattice search ran out of time on the {} lattice after {:.2} s, before it found a route or could tell there is none",
                    spacing(l.grid),
                    t0.elapsed().as_secs_f64()
                ),
            });
        }
    }

    // 2. Fit.
    let t_fit = Instant::now();
    let mut candidates: Vec<(Subject, Vec<f64>)> = Vec::new();
    if let Some(w) = &seed_waypoints {
        candidates = fit_candidates(&base, w);
    }
    let mut fit_evals = 0u64;
    let mut scored: Vec<(f64, usize)> = Vec::new();
    for (i, (s, x)) in candidates.iter().enumerate() {
        if fit_evals >= budget / 4 {
            break;
        }
        let (c, v) = s.graded(x);
        fit_evals += 1;
        scored.push((rank(optim::finite_cost(c), v), i));
    }
    // The subject of the later stages: the fewest control points whose fit is feasible
    // (the cheapest of those with up to two more), else the least-violating fit, else the
    // scenario's own.
    let feasible_fit = scored.iter().filter(|(r, _)| *r < RANK_BASE);
    let fewest = feasible_fit
        .clone()
        .map(|&(_, i)| candidates[i].0.control_points())
        .min();
    let chosen = match fewest {
        Some(n) => feasible_fit
            .filter(|&&(_, i)| candidates[i].0.control_points() <= n + 2)
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map(|&(_, i)| i),
        None => scored
            .iter()
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map(|&(_, i)| i),
    };
    let (subject, mut warm) = match chosen {
        Some(i) => {
            let n = candidates[i].0.control_points();
            // Other feasible fits of the same count join the warm start.
            let mut warm = vec![candidates[i].1.clone()];
            for &(r, j) in &scored {
                let (t, y) = &candidates[j];
                if j != i && r < RANK_BASE && t.control_points() == n && warm.len() < 8 {
                    warm.push(y.clone());
                }
            }
            (candidates[i].0.clone(), warm)
        }
        None => (base.clone(), Vec::new()),
    };
    if let Some(i) = chosen {
        let r = scored
            .iter()
            .find(|s| s.1 == i)
            .map_or(f64::INFINITY, |s| s.0);
        Best::offer_x(&mut best, &subject, &candidates[i].1, r, StageKind::Fit);
    }
    // A mission leg's own warm start (paths of the flight model).
    if let Subject::Flight(p) = &subject {
        warm.extend(job.initial_paths.iter().map(|path| p.encode_polyline(path)));
    }
    push_stage(
        &mut stages,
        &best,
        StageKind::Fit,
        fit_evals,
        t_fit.elapsed().as_secs_f64(),
        format!(
            "{} candidate fits, {} control points chosen",
            scored.len(),
            subject.control_points()
        ),
    );

    // 3. Global, then 4. polish, on what is left of the budget.
    let objective = Ruled::new(&subject);
    let settings = spec.optimizer_settings();
    let mut run = Progress {
        evaluations: fit_evals,
        termination: Termination::MaxEvaluations,
        ..Progress::default()
    };
    // The global stage runs only while no fit is feasible: measured on paper, the hard
    // field, spso-christmas and spso-christmas-metres (docs/results.md), a warm-started PSO
    // or DE on 20 or 50 % of the budget never beat the compass search given all of it.
    let fit_feasible = scored.iter().any(|&(r, _)| r < RANK_BASE);
    let global_budget = if fit_feasible {
        0
    } else {
        (budget.saturating_sub(fit_evals) as f64 * GLOBAL_SHARE) as u64
    };
    let global_iters = optim::iterations_for_budget(optim::Method::Pso, &settings, global_budget);
    let mut start = warm.first().cloned();
    if global_iters > 0 {
        if !warm.is_empty() {
            spread_warm(&mut warm, subject.bounds(), spec.particles / 2, job.seed);
        }
        let t = Instant::now();
        let mut opt = optim::build(optim::Method::Pso, &settings);
        let limits = RunLimits {
            iterations: global_iters,
            max_evaluations: Some(global_budget),
            convergence_tol: spec.convergence_tol,
            time_limit_s: remaining(t0),
        };
        let r = stage(
            &mut run,
            opt.as_mut(),
            &objective,
            limits,
            job.seed,
            &warm,
            observer,
            t0,
        );
        Best::offer_x(
            &mut best,
            &subject,
            &r.best_x,
            r.best_cost,
            StageKind::Global,
        );
        push_stage(
            &mut stages,
            &best,
            StageKind::Global,
            r.evaluations,
            t.elapsed().as_secs_f64(),
            format!(
                "PSO, {} particles, {} iterations",
                spec.particles, r.iterations
            ),
        );
        start = Some(r.best_x);
    }
    // The polish: the compass search until its steps all reach their floor, then a local
    // CMA-ES from its best on whatever budget is left (measured in docs/algorithms.md).
    for use_cma in [false, true] {
        let t = Instant::now();
        let polish_budget = budget.saturating_sub(run.evaluations);
        let dim = subject.bounds().dim() as u64;
        if run.termination == Termination::TimeLimit || polish_budget <= 2 * dim + 1 {
            break;
        }
        let (mut opt, iterations): (Box<dyn optim::Optimizer>, u64) = if use_cma {
            let params = optim::CmaesParams {
                dim: dim as usize,
                sigma0: POLISH_SIGMA,
                growth: 1.0,
                restart_at_best: true,
            };
            (Box::new(optim::CmaEs::new(params)), polish_budget)
        } else {
            let opt = PatternSearch::new(PatternParams::default());
            (Box::new(opt), polish_budget / (2 * dim + 1))
        };
        let limits = RunLimits {
            iterations: iterations as usize,
            max_evaluations: Some(polish_budget),
            convergence_tol: spec.convergence_tol,
            time_limit_s: remaining(t0),
        };
        let initial: Vec<Vec<f64>> = start.take().into_iter().collect();
        let r = stage(
            &mut run,
            opt.as_mut(),
            &objective,
            limits,
            job.seed,
            &initial,
            observer,
            t0,
        );
        Best::offer_x(
            &mut best,
            &subject,
            &r.best_x,
            r.best_cost,
            StageKind::Polish,
        );
        push_stage(
            &mut stages,
            &best,
            StageKind::Polish,
            r.evaluations,
            t.elapsed().as_secs_f64(),
            format!(
                "{}, {} iterations",
                if use_cma { "CMA-ES" } else { "compass search" },
                r.iterations
            ),
        );
        start = Some(r.best_x);
    }

    let Some(best) = best else {
        // No stage produced a candidate (no budget at all): the fitted or straight start.
        let x = warm
            .first()
            .cloned()
            .unwrap_or_else(|| centre(subject.bounds()));
        return finish(
            planner,
            job,
            t0,
            subject.measure(&x),
            x,
            run,
            AutoReport {
                produced_by: StageKind::Fit,
                control_points: subject.control_points(),
                stages,
                lattices,
                no_feasible_path: no_path,
            },
        );
    };
    if best.measured.feasible {
        no_path = None;
    } else if no_path.is_none() {
        no_path = Some(NoFeasiblePath {
            blocking: Vec::new(),
            at: best.measured.violations.first().map(|v| v.at),
            message: format!(
                "the lattice holds a route that keeps every rule segment by segment, but no path found keeps them all: {}",
                best.measured
                    .violations
                    .iter()
                    .map(|v| v.message.as_str())
                    .collect::<Vec<_>>()
                    .join("; ")
            ),
        });
    }
    let control_points = match best.stage {
        StageKind::Lattice => best.measured.control_points.len(),
        _ => subject.control_points(),
    };
    finish(
        planner,
        job,
        t0,
        best.measured,
        best.decision,
        run,
        AutoReport {
            produced_by: best.stage,
            control_points,
            stages,
            lattices,
            no_feasible_path: no_path,
        },
    )
}

/// An observer that sees the global and polish stages as one run: iterations and
/// evaluations counted from the start of the plan, and the best cost in the model's units
/// (recorded as the plan's history).
struct Shifted<'a, 'o, 's> {
    inner: &'a mut dyn Observer,
    iterations: usize,
    evaluations: u64,
    objective: &'o Ruled<'o, 's>,
    history: Vec<f64>,
}

impl Observer for Shifted<'_, '_, '_> {
    fn observe(&mut self, s: &optim::IterationState) {
        let best = self.objective.best_cost();
        self.history.push(best);
        self.inner.observe(&optim::IterationState {
            iteration: s.iteration + self.iterations,
            max_iterations: s.max_iterations + self.iterations,
            evaluations: s.evaluations + self.evaluations,
            best_cost: best,
            ..*s
        });
    }

    fn interrupted(&mut self) -> bool {
        self.inner.interrupted()
    }
}

/// Runs one optimizer stage on `objective` and appends it to the plan's run (`run`): its
/// iterations, evaluations and times counted from the plan's start (`t0`), its history in
/// the model's units.
#[allow(clippy::too_many_arguments)]
fn stage(
    run: &mut Progress,
    opt: &mut dyn optim::Optimizer,
    objective: &Ruled<'_, '_>,
    limits: RunLimits,
    seed: u64,
    initial: &[Vec<f64>],
    observer: &mut dyn Observer,
    t0: Instant,
) -> optim::RunResult {
    let offset = t0.elapsed().as_secs_f64();
    let mut shifted = Shifted {
        inner: observer,
        iterations: run.iterations,
        evaluations: run.evaluations,
        objective,
        history: Vec::new(),
    };
    let r = optim::run_warm(opt, objective, limits, seed, initial, &mut shifted);
    run.history.append(&mut shifted.history);
    let spent = run.evaluations;
    run.evaluations_at
        .extend(r.evaluations_at.iter().map(|e| e + spent));
    run.elapsed_at
        .extend(r.elapsed_at.iter().map(|e| e + offset));
    run.iterations += r.iterations;
    run.evaluations += r.evaluations;
    run.termination = r.termination;
    r
}
fn finish(
    planner: &LegPlanner,
    job: &Job,
    t0: Instant,
    measured: Measured,
    decision: Vec<f64>,
    s: Progress,
    report: AutoReport,
) -> Plan {
    let sc = planner.scenario();
    let progress = Progress {
        time_s: t0.elapsed().as_secs_f64(),
        ..s
    };
    let summary =
        RunSummary::from_progress(sc.planner.particles, sc.planner.convergence_tol, progress);
    Plan::assemble(sc, sc.source.clone(), job, measured, summary, decision).with_auto(report)
}

fn push_stage(
    stages: &mut Vec<Stage>,
    best: &Option<Best>,
    stage: StageKind,
    evaluations: u64,
    time_s: f64,
    detail: String,
) {
    stages.push(Stage {
        stage,
        feasible: best.as_ref().is_some_and(|b| b.measured.feasible),
        best_cost: best.as_ref().map_or(f64::NAN, |b| b.measured.cost.total),
        evaluations,
        time_s,
        detail,
    });
}

/// Fills the warm start up to `size` members with copies of its members perturbed by
/// Gaussian noise of [`SPREAD`] of each range (drawn from `seed`), so that the global stage
/// starts around the fitted path rather than from one point among random ones.
fn spread_warm(warm: &mut Vec<Vec<f64>>, b: &Bounds, size: usize, seed: u64) {
    use rand::{Rng as _, SeedableRng};
    let mut rng = optim::Rng::seed_from_u64(seed ^ 0x5eed_a070);
    let k = warm.len();
    while warm.len() < size {
        let base = warm[warm.len() % k].clone();
        let x = base
            .iter()
            .enumerate()
            .map(|(i, &v)| {
                let g: f64 = rng.sample(rand_distr::StandardNormal);
                b.clamp(i, v + SPREAD * b.range(i) * g)
            })
            .collect();
        warm.push(x);
    }
}

fn centre(b: &Bounds) -> Vec<f64> {
    (0..b.dim())
        .map(|i| 0.5 * (b.lo()[i] + b.hi()[i]))
        .collect()
}

impl Subject<'_> {
    fn endpoints(&self) -> (Point, Point) {
        match self {
            Subject::Flight(p) => p.endpoints(),
            Subject::Spso(m) => m.endpoints(),
        }
    }

    /// The lattice's view of the model, breaking none of the rules but `waived` (the
    /// `spso2021` model waives nothing).
    fn segments(&self, waived: Waived) -> Box<dyn Segments + '_> {
        match self {
            Subject::Flight(p) => {
                Box::new(FlightSegments::new(&p.cost, p.sample_spacing(), waived))
            }
            Subject::Spso(m) => Box::new(SpsoSegments(m)),
        }
    }
}

/// Searches the coarse lattice, then finer ones while none holds a feasible path, the
/// nodes stay within [`MAX_LATTICE_NODES`] and the deadline has not passed. On each lattice
/// the flight model is searched with a vertical safety margin of half a level (the
/// minimum clearance raised and the ceiling lowered by it, away from the endpoints), whose
/// path leaves a fitted spline room, and without it; returns both paths of the lattice that
/// held one (the margin's first).
fn refine(
    base: &Subject<'_>,
    start: Point,
    goal: Point,
    deadline: Instant,
) -> (
    Vec<LatticeTry>,
    Option<lattice::Found>,
    Option<lattice::Found>,
) {
    let frame = base.segments(Waived::NONE).frame();
    let (lo, hi) = frame;
    let extent = (hi[0] - lo[0]).max(hi[1] - lo[1]).max(1e-6);
    let height = hi[2] - lo[2];
    let mut spec = GridSpec {
        cell_m: extent / COARSE_CELLS,
        level_m: if height > 0.0 {
            height / COARSE_LEVELS
        } else {
            1.0
        },
    };
    let mut tries: Vec<LatticeTry> = Vec::new();
    loop {
        let nodes = lattice::lattice_nodes(frame, spec);
        if nodes > MAX_LATTICE_NODES && !tries.is_empty() {
            return (tries, None, None);
        }
        let t = Instant::now();
        let mut expanded = 0;
        let mut margined = None;
        let mut timed_out = false;
        if let Subject::Flight(p) = base {
            let margin = 0.5 * spec.level_m;
            let c = &p.cost;
            let mut uav = c.uav;
            uav.min_agl_m += margin;
            uav.max_alt_m -= margin;
            let strict = crate::model::cost::CostModel::new(
                c.world.clone(),
                uav,
                c.weights,
                c.space,
                start,
                goal,
            );
            let mut seg = FlightSegments::new(&strict, p.sample_spacing(), Waived::NONE)
                .relaxed_at(c, start, goal);
            let s = lattice::search(&mut seg, start, goal, spec, Some(deadline));
            expanded += s.expanded;
            timed_out |= s.timed_out;
            margined = s.found;
        }
        // Without the margin too: its path is a candidate of its own, cheaper than the
        // margin's as a rule.
        let mut plain = None;
        if !timed_out {
            let mut seg = base.segments(Waived::NONE);
            let s = lattice::search(seg.as_mut(), start, goal, spec, Some(deadline));
            expanded += s.expanded;
            timed_out |= s.timed_out;
            plain = s.found;
        }
        let found = margined.is_some() || plain.is_some();
        tries.push(LatticeTry {
            grid: spec,
            nodes,
            expanded,
            found,
            timed_out,
            time_s: t.elapsed().as_secs_f64(),
        });
        if found || timed_out {
            return (tries, margined, plain);
        }
        spec.cell_m *= 0.5;
        if height > 0.0 {
            spec.level_m *= 0.5;
        }
    }
}

/// The rules a flight's lattice route can break, grouped as a person names them.
fn rule_groups(p: &Problem) -> Vec<(&'static str, Vec<ViolationKind>)> {
    let c = &p.cost;
    let mut g = vec![
        ("the ceiling (uav.max_alt_m)", vec![ViolationKind::Ceiling]),
        (
            "the minimum clearance above the terrain (uav.min_agl_m)",
            vec![ViolationKind::Clearance, ViolationKind::TerrainCollision],
        ),
    ];
    if !c.world.cylinders.is_empty() {
        g.push((
            "the keep-out cylinders (threats.cylinders)",
            vec![ViolationKind::CylinderCollision],
        ));
    }
    if c.world.obstacles.is_some() {
        g.push((
            "the scanned obstacles (obstacles)",
            vec![ViolationKind::ObstacleCollision],
        ));
    }
    if c.uav.max_agl_m.is_some() {
        g.push((
            "the maximum height above ground (uav.max_agl_m)",
            vec![ViolationKind::MaxAgl],
        ));
    }
    g.push((
        "the pitch limit (uav.max_pitch_deg)",
        vec![ViolationKind::Pitch],
    ));
    g
}

/// Why the lattice at `spec` holds no feasible route, found by searching it again with one
/// rule group waived at a time (then all at once); and the cheapest route found that way,
/// to seed the later stages.
fn explain(
    base: &Subject<'_>,
    start: Point,
    goal: Point,
    spec: GridSpec,
    deadline: Instant,
) -> (NoFeasiblePath, Option<Vec<Point>>) {
    let lattice = format!("{} lattice", spacing(spec));
    let p = match base {
        Subject::Spso(_) => {
            return (
                NoFeasiblePath {
                    blocking: vec![ViolationKind::CylinderCollision],
                    at: None,
                    message: format!(
                        "no route of the {lattice} keeps R + 1 pixels from every threat's axis"
                    ),
                },
                None,
            )
        }
        Subject::Flight(p) => p,
    };
    let groups = rule_groups(p);
    let mut opened: Vec<(usize, Measured, Vec<Point>)> = Vec::new();
    let mut timed_out = false;
    let route_of = |kinds: &[ViolationKind]| {
        let mut seg = FlightSegments::new(&p.cost, p.sample_spacing(), Waived::of(kinds));
        let s = lattice::search(&mut seg, start, goal, spec, Some(deadline));
        let measured = s.found.as_ref().map(|f| {
            let path = lattice::sample_polyline(&f.waypoints, p.sample_spacing());
            p.measure_path(path, f.waypoints[1..f.waypoints.len() - 1].to_vec())
        });
        (s, measured)
    };
    for (i, (_, kinds)) in groups.iter().enumerate() {
        let (s, measured) = route_of(kinds);
        timed_out |= s.timed_out;
        if let (Some(f), Some(m)) = (s.found, measured) {
            opened.push((i, m, f.waypoints));
        }
    }
    if let Some(k) =
        (0..opened.len()).min_by(|&a, &b| opened[a].1.cost.total.total_cmp(&opened[b].1.cost.total))
    {
        let blocking: Vec<ViolationKind> = opened
            .iter()
            .flat_map(|(i, _, _)| groups[*i].1.iter().copied())
            .collect();
        let names: Vec<&str> = opened.iter().map(|(i, _, _)| groups[*i].0).collect();
        let (i, m, w) = opened.swap_remove(k);
        let worst = m
            .violations
            .iter()
            .filter(|v| groups[i].1.contains(&v.kind))
            .max_by(|a, b| a.amount.total_cmp(&b.amount));
        let message = format!(
            "no route of the {lattice} keeps every rule: every route breaks {}; the route that breaks {} least is {}",
            names.join(" or "),
            groups[i].0,
            worst.map_or("not far off".to_string(), |v| v.message.clone())
        );
        return (
            NoFeasiblePath {
                blocking,
                at: worst.map(|v| v.at),
                message,
            },
            Some(w),
        );
    }
    let all: Vec<ViolationKind> = groups.iter().flat_map(|g| g.1.iter().copied()).collect();
    let (s, measured) = route_of(&all);
    if let (Some(f), Some(m)) = (s.found, measured) {
        let broken: Vec<&str> = m.violations.iter().map(|v| v.message.as_str()).collect();
        return (
            NoFeasiblePath {
                blocking: Vec::new(),
                at: m.violations.first().map(|v| v.at),
                message: format!(
                    "no route of the {lattice} keeps every rule, and waiving any one rule is not enough; the cheapest route that may break them all: {}",
                    broken.join("; ")
                ),
            },
            Some(f.waypoints),
        );
    }
    (
        NoFeasiblePath {
            blocking: Vec::new(),
            at: None,
            message: if timed_out || s.timed_out {
                format!("no route of the {lattice} keeps every rule; the search for the rule that blocks them ran out of time")
            } else {
                format!(
                    "no route of the {lattice} joins start and goal even with every rule waived"
                )
            },
        },
        None,
    )
}

/// Candidate fits of the lattice path `waypoints` (start first, goal last), fewest control
/// points first: control points at even fractions of its length, the scenario's count and
/// more; and at its corners, with points between them. Under `spso2021` the node count is
/// the scenario's: nodes at the corners with the rest spread along the segments (the
/// polyline exactly) when there are few enough corners, and at even fractions.
fn fit_candidates<'a>(base: &Subject<'a>, waypoints: &[Point]) -> Vec<(Subject<'a>, Vec<f64>)> {
    let corners = waypoints.len().saturating_sub(2);
    let mut out: Vec<(Subject<'a>, Vec<f64>)> = Vec::new();
    match base {
        Subject::Flight(p) => {
            let max = crate::scenario::MAX_CONTROL_POINTS;
            let n0 = p.control_points();
            for n in n0..=(n0 + 2 * corners + 4).min(max) {
                let q = p.with_control_points(n);
                let x = q.encode_polyline(waypoints);
                out.push((Subject::Flight(q), x));
            }
            for between in 0..=3 {
                let pts = corners_with(waypoints, between);
                if !pts.is_empty() && pts.len() <= max {
                    let q = p.with_control_points(pts.len());
                    if q.encoding() == crate::model::problem::Encoding::Cartesian {
                        out.push((Subject::Flight(q), pts.concat()));
                    }
                }
            }
            let flanked = flanked_corners(waypoints);
            if !flanked.is_empty() && flanked.len() <= max {
                let q = p.with_control_points(flanked.len());
                out.push((Subject::Flight(q), flanked.concat()));
            }
            out.sort_by_key(|(s, _)| s.control_points());
            out.truncate(MAX_FIT_CANDIDATES);
        }
        Subject::Spso(m) => {
            let n = m.node_count();
            let h = m.mid_height();
            let at_mid = |pts: Vec<Point>| -> Vec<f64> {
                pts.into_iter().flat_map(|q| [q[0], q[1], h]).collect()
            };
            if corners <= n {
                out.push((Subject::Spso(m), at_mid(spread_nodes(waypoints, n))));
            }
            out.push((
                Subject::Spso(m),
                at_mid(crate::path::points_along(waypoints, n)),
            ));
        }
    }
    out
}

/// The interior corners of `w` with `between` points evenly inside every segment.
fn corners_with(w: &[Point], between: usize) -> Vec<Point> {
    let mut out = Vec::new();
    for (s, pair) in w.windows(2).enumerate() {
        if s > 0 {
            out.push(pair[0]);
        }
        for k in 1..=between {
            out.push(lerp(pair[0], pair[1], k as f64 / (between + 1) as f64));
        }
    }
    out
}

/// Each interior corner of `w` flanked by points a fifth of the shorter adjacent segment
/// before and after it, so the spline turns close to the corner.
fn flanked_corners(w: &[Point]) -> Vec<Point> {
    let mut out = Vec::new();
    for i in 1..w.len().saturating_sub(1) {
        let (a, c, b) = (w[i - 1], w[i], w[i + 1]);
        let (la, lb) = (dist(a, c), dist(c, b));
        let d = 0.2 * la.min(lb);
        if la > 0.0 && lb > 0.0 {
            out.push(lerp(c, a, d / la));
            out.push(c);
            out.push(lerp(c, b, d / lb));
        } else {
            out.push(c);
        }
    }
    out
}

/// `n` nodes on the polyline `w`: its interior corners (at most `n`), the others spread
/// over the segments in proportion to their lengths, so that the nodes joined by straight
/// segments are the polyline itself.
fn spread_nodes(w: &[Point], n: usize) -> Vec<Point> {
    let segs = w.len() - 1;
    let extra = n.saturating_sub(segs - 1);
    let lens: Vec<f64> = w.windows(2).map(|p| dist(p[0], p[1])).collect();
    let total: f64 = lens.iter().sum::<f64>().max(f64::MIN_POSITIVE);
    // Largest remainders.
    let exact: Vec<f64> = lens.iter().map(|l| extra as f64 * l / total).collect();
    let mut per: Vec<usize> = exact.iter().map(|e| e.floor() as usize).collect();
    let mut order: Vec<usize> = (0..segs).collect();
    order.sort_by(|&a, &b| (exact[b] - exact[b].floor()).total_cmp(&(exact[a] - exact[a].floor())));
    let mut left = extra - per.iter().sum::<usize>();
    for &s in &order {
        if left == 0 {
            break;
        }
        per[s] += 1;
        left -= 1;
    }
    let mut out = Vec::with_capacity(n);
    for (s, pair) in w.windows(2).enumerate() {
        if s > 0 {
            out.push(pair[0]);
        }
        for k in 1..=per[s] {
            out.push(lerp(pair[0], pair[1], k as f64 / (per[s] + 1) as f64));
        }
    }
    out
}

/// A lattice's spacing for a person: `125 m x 6.25 m`.
fn spacing(g: GridSpec) -> String {
    let num = |v: f64| {
        let t = format!("{v:.2}");
        t.trim_end_matches('0').trim_end_matches('.').to_string()
    };
    format!("{} m x {} m", num(g.cell_m), num(g.level_m))
}

fn lerp(a: Point, b: Point, t: f64) -> Point {
    [
        a[0] + t * (b[0] - a[0]),
        a[1] + t * (b[1] - a[1]),
        a[2] + t * (b[2] - a[2]),
    ]
}

fn dist(a: Point, b: Point) -> f64 {
    ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + (b[2] - a[2]).powi(2)).sqrt()
}
