//! `--algo auto`: the planner a user gets by default. It finds a feasible path whenever the
//! lattice holds one, then improves it, in stages:
//!
//! 0. **Sampling** (the flight model): RRT-Connect over the model's exact segment test
//!    (`sample.rs`), a first feasible path in milliseconds and a candidate of its own; at
//!    most [`SAMPLE_SECONDS`] or 30 % of `--time-limit`.
//! 1. **Lattice.** Lazy A* over the real cost model ([`crate::leg::lattice`]) on a lattice
//!    with the longer horizontal side in [`FINE_CELLS`] cells and the height range in
//!    [`FINE_LEVELS`] levels; one of more than [`COARSE_TO_FINE_NODES`] nodes is searched
//!    coarse to fine (at twice its spacings, then within [`CORRIDOR_CELLS`] coarse cells of
//!    that path). Refined by halving both spacings while it finds no feasible path, down
//!    to the finest lattice of at most [`MAX_LATTICE_NODES`] nodes.
//!    Bounded: the node arrays take at most 14 bytes a node (29 MB at the finest), the open
//!    list at most [`lattice::MAX_OPEN`] entries (24 bytes each), and the stage stops at
//!    [`LATTICE_SECONDS`] or [`LATTICE_SHARE`] of `--time-limit`. Each lattice is searched with a
//!    vertical safety margin (the path the fit follows) and without (a candidate of its
//!    own), side by side. Lattice edges are not path evaluations and do not count against
//!    the evaluation budget; their number is reported.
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
//!    until its steps all reach their floor, it gains less than [`POLISH_GAIN`] over
//!    [`POLISH_WINDOW`] steps ([`crate::optim::GainFloor`]) or the budget is spent; then,
//!    on whatever is left, a local CMA-ES ([`crate::optim::CmaEs`], first step
//!    [`POLISH_SIGMA`], restarts at the best point with the same population) from the
//!    compass search's best, stopped by the same floor over [`POLISH_CMA_WINDOW`] steps'
//!    evaluations. What the floors leave of the budget is not spent.
//!
//! Within a `--time-limit` the order is anytime: after the sampling stage, its path is
//! fitted (stage 2) and polished (stage 4, compass search) until [`QUICK_SHARE`] of the
//! limit, so that the best plan so far is a polished one from the first milliseconds; then
//! the lattice, then the fit and polish of its path, or, when no lattice held one in time,
//! more polish of the quick one. Without a time limit there is no quick stage.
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

mod fit;
mod model;
mod sample;
mod search;

pub use model::{plan_model, ModelPlan, PathModel};

use std::time::Instant;

use fit::fit_candidates;
use search::{explain, refine, spacing};

use crate::leg::lattice;
use crate::leg::LegPlanner;
use crate::model::cost::Penalty;
use crate::model::problem::Problem;
use crate::model::segments::{FlightSegments, Segments, Waived};
use crate::model::spso2021::{Spso2021Model, SpsoSegments};
use crate::optim::{
    self, Bounds, Constraints, Handled, Objective, Observer, PatternParams, PatternSearch,
    RunLimits, Termination,
};
/// Deb's rules as one number, and where infeasible candidates' ranks start: the optimizer
/// crate's.
pub use crate::optim::{rank, RANK_BASE};
use crate::path::Point;
use crate::report::auto::{AutoReport, LatticeTry, NoFeasiblePath, Stage, StageKind};
use crate::report::{Measured, Plan, Progress, RunSummary};
use crate::scenario::Job;

/// Cells along the longer horizontal side of the first lattice that serves a path (the
/// coarse-to-fine corridor refines down to it when it starts coarser).
pub const FINE_CELLS: f64 = 80.0;
/// Levels over the height range of that lattice.
pub const FINE_LEVELS: f64 = 20.0;
/// A lattice of more nodes than this is searched coarse to fine: first at twice its
/// spacings, then within a corridor around that path.
pub const COARSE_TO_FINE_NODES: usize = 1 << 15;
/// Half-width of the corridor of the coarse-to-fine step, in cells of the coarse lattice.
pub const CORRIDOR_CELLS: f64 = 1.0;
/// Most nodes of a lattice: refinement stops before a finer one would have more.
pub const MAX_LATTICE_NODES: usize = 1 << 21;
/// Longest time of the sampling stage without a `--time-limit` (with one, 30 % of it),
/// seconds.
pub const SAMPLE_SECONDS: f64 = 0.25;
/// Longest time of the lattice stage without a `--time-limit`, seconds.
pub const LATTICE_SECONDS: f64 = 20.0;
/// Least time the searches that explain an infeasible lattice get beyond the lattice
/// stage's bound, without a `--time-limit`.
const EXPLAIN_SECONDS: std::time::Duration = std::time::Duration::from_secs(5);
/// Share of the evaluation budget left after the fit that the global stage spends.
pub const GLOBAL_SHARE: f64 = 0.5;
/// First step size of the polish's CMA-ES, as a fraction of each variable's range.
pub const POLISH_SIGMA: f64 = 0.003;
/// The polish stops when its best cost gains less than this fraction of itself over the
/// evaluations of [`POLISH_WINDOW`] compass steps (`2 d + 1` each).
pub const POLISH_GAIN: f64 = 1e-5;
/// The compass search's window, in its steps.
pub const POLISH_WINDOW: u64 = 20;
/// The polish's CMA-ES window, in the evaluations of as many compass steps.
pub const POLISH_CMA_WINDOW: u64 = 40;
/// Standard deviation of the perturbed copies of the warm start in the global stage, as a
/// fraction of each variable's range.
pub const SPREAD: f64 = 0.02;
/// Share of `--time-limit` up to which the sampled path is polished before the lattice
/// (the anytime order; without a time limit there is none).
pub const QUICK_SHARE: f64 = 0.4;
/// Share of `--time-limit` by which the lattice stage ends (counted from the plan's
/// start).
pub const LATTICE_SHARE: f64 = 0.75;
/// Share of `--time-limit` by which the searches that explain an infeasible lattice end.
const EXPLAIN_SHARE: f64 = 0.85;
/// The band along each rule's edge in which the gradient polish's penalties grow, metres
/// ([`Problem::with_margin`]).
pub const GRADIENT_MARGIN_M: f64 = 2.0;
/// Most candidates the fit stage evaluates.
const MAX_FIT_CANDIDATES: usize = 48;

/// The model a stage works on: the flight model with some number of control points, or the
/// `spso2021` model.
#[derive(Clone)]
pub(crate) enum Subject<'a> {
    Flight(Problem),
    Spso(&'a Spso2021Model),
    /// A model of one's own ([`plan_model`]).
    Model(&'a dyn PathModel),
}

impl Subject<'_> {
    fn bounds(&self) -> &Bounds {
        match self {
            Subject::Flight(p) => p.bounds(),
            Subject::Spso(m) => m.bounds(),
            Subject::Model(m) => m.bounds(),
        }
    }
    fn graded(&self, x: &[f64]) -> (f64, f64) {
        match self {
            Subject::Flight(p) => p.graded(x),
            Subject::Spso(m) => m.graded(x),
            Subject::Model(m) => m.graded(x),
        }
    }
    fn measure(&self, x: &[f64]) -> Measured {
        match self {
            Subject::Flight(p) => p.measure(x),
            Subject::Spso(m) => m.measure(x),
            Subject::Model(m) => model::measured_of(*m, x),
        }
    }
    fn control_points(&self) -> usize {
        match self {
            Subject::Flight(p) => p.control_points(),
            Subject::Spso(m) => m.node_count(),
            Subject::Model(m) => m.control_points(),
        }
    }
}

impl optim::Constrained for Subject<'_> {
    fn bounds(&self) -> &Bounds {
        Subject::bounds(self)
    }
    fn graded(&self, x: &[f64]) -> (f64, f64) {
        Subject::graded(self, x)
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
    let done = run(&planner.scenario().planner, job, base, observer);
    let sc = planner.scenario();
    let summary = RunSummary::from_progress(
        sc.planner.particles,
        sc.planner.convergence_tol,
        done.progress,
    );
    Plan::assemble(
        sc,
        sc.source.clone(),
        job,
        done.measured,
        summary,
        done.decision,
    )
    .with_auto(done.report)
}

/// What an `auto` run ends with: the best candidate, measured, its decision vector (empty
/// for a lattice or sampled path), the run's progress and the stages' report.
struct Concluded {
    measured: Measured,
    decision: Vec<f64>,
    progress: Progress,
    report: AutoReport,
}

/// The stages of `auto` on `base` under `spec`'s settings.
fn run(
    spec: &crate::scenario::PlannerSpec,
    job: &Job,
    base: Subject<'_>,
    observer: &mut dyn Observer,
) -> Concluded {
    let mut ctx = Ctx::new(spec, job);
    ctx.sample_stage(&base);
    // Within a time limit, the anytime order: the sampled path fitted and polished at once
    // (until QUICK_SHARE of the limit), so that the plan is a polished one from the first
    // milliseconds, then the lattice, then the polish of the best.
    let mut run = Progress {
        termination: Termination::MaxEvaluations,
        ..Progress::default()
    };
    let quick = ctx.quick_stage(&base, &mut run, observer);
    let lattice = ctx.lattice_stage(&base);
    let (subject, mut warm, fit_feasible, start) = match quick {
        // The lattice found nothing in its time: the polish goes on from the quick one's.
        Some((f, x)) if !lattice.found => (f.subject, f.warm, f.feasible, Some(x)),
        _ => {
            let f = ctx.fit_stage(&base, lattice.seed_waypoints.as_deref());
            run.evaluations += f.evaluations;
            (f.subject, f.warm, f.feasible, None)
        }
    };
    // 3. Global, then 4. polish, on what is left of the budget.
    let objective = Handled::new(&subject, Constraints::Feasibility);
    let global = ctx.global_stage(
        &subject,
        &objective,
        &mut warm,
        fit_feasible,
        &mut run,
        observer,
    );
    let start = global.or(start).or_else(|| warm.first().cloned());
    ctx.polish_stages(&subject, &objective, start, None, &mut run, observer);
    ctx.conclude(&subject, &warm, run, lattice)
}

/// What the lattice stage leaves the later ones: every lattice searched, the waypoints the
/// fit follows, and why no path is feasible when none is.
struct LatticeOutcome {
    /// Whether a lattice held a path (feasible or not, the one the fit follows).
    found: bool,
    lattices: Vec<LatticeTry>,
    seed_waypoints: Option<Vec<Point>>,
    no_path: Option<NoFeasiblePath>,
}

/// What the fit stage chose: the subject of the later stages (its control points), the
/// warm start, the evaluations spent and whether a fit is feasible.
struct Fitted<'a> {
    subject: Subject<'a>,
    warm: Vec<Vec<f64>>,
    evaluations: u64,
    feasible: bool,
}

/// What the stages of one `auto` plan share: the clock, the budget, the best candidate so
/// far by the feasibility rule, and the stages' reports.
struct Ctx<'p> {
    job: &'p Job,
    spec: &'p crate::scenario::PlannerSpec,
    t0: Instant,
    budget: u64,
    lattice_deadline: Instant,
    stages: Vec<Stage>,
    best: Option<Best>,
    /// Seconds from the start to the end of the first stage that held a feasible path.
    first_feasible_time_s: Option<f64>,
    /// The sampling stage's shortcut path, when it found one.
    sampled: Option<Vec<Point>>,
}

impl<'p> Ctx<'p> {
    fn new(spec: &'p crate::scenario::PlannerSpec, job: &'p Job) -> Self {
        let t0 = Instant::now();
        let lattice_deadline = t0
            + std::time::Duration::from_secs_f64(spec.time_limit_s.map_or(LATTICE_SECONDS, |l| {
                (LATTICE_SHARE * l).min(LATTICE_SECONDS)
            }));
        Ctx {
            job,
            spec,
            t0,
            budget: job.budget.unwrap_or_else(|| spec.default_budget()),
            lattice_deadline,
            stages: Vec::new(),
            best: None,
            first_feasible_time_s: None,
            sampled: None,
        }
    }

    /// Seconds left of the time limit, if there is one.
    fn remaining(&self) -> Option<f64> {
        self.remaining_until(None)
    }

    /// Seconds left until `share` of the time limit (the whole of it with `None`), if there
    /// is one.
    fn remaining_until(&self, share: Option<f64>) -> Option<f64> {
        self.spec
            .time_limit_s
            .map(|l| (l * share.unwrap_or(1.0) - self.t0.elapsed().as_secs_f64()).max(0.0))
    }

    /// Within a time limit only: the sampled path fitted (as the fit stage fits a lattice
    /// path) and polished by the compass search (no CMA-ES) until [`QUICK_SHARE`] of the
    /// limit or its gain floor, its best a candidate. The fit and the polished point, when it ran.
    fn quick_stage<'a>(
        &mut self,
        base: &Subject<'a>,
        run: &mut Progress,
        observer: &mut dyn Observer,
    ) -> Option<(Fitted<'a>, Vec<f64>)> {
        self.spec.time_limit_s?;
        let sampled = self.sampled.take()?;
        let fit = self.fit_stage(base, Some(&sampled));
        run.evaluations += fit.evaluations;
        let objective = Handled::new(&fit.subject, Constraints::Feasibility);
        let start = fit.warm.first().cloned();
        let x = self.polish_stages(
            &fit.subject,
            &objective,
            start,
            Some(QUICK_SHARE),
            run,
            observer,
        )?;
        // The later stages have the rest of the limit.
        run.termination = Termination::MaxEvaluations;
        Some((fit, x))
    }

    /// An optimizer stage's best point offered as a candidate, and the stage reported.
    fn record(
        &mut self,
        kind: StageKind,
        subject: &Subject<'_>,
        r: &optim::RunResult,
        t: Instant,
        detail: String,
    ) {
        Best::offer_x(&mut self.best, subject, &r.best_x, r.best_cost, kind);
        self.push_stage(kind, r.evaluations, t.elapsed().as_secs_f64(), detail);
    }

    /// Records when the best path first became feasible.
    fn note_feasible(&mut self) {
        if self.first_feasible_time_s.is_none()
            && self.best.as_ref().is_some_and(|b| b.measured.feasible)
        {
            self.first_feasible_time_s = Some(self.t0.elapsed().as_secs_f64());
        }
    }

    fn push_stage(&mut self, stage: StageKind, evaluations: u64, time_s: f64, detail: String) {
        self.note_feasible();
        push_stage(
            &mut self.stages,
            &self.best,
            stage,
            evaluations,
            [time_s, self.t0.elapsed().as_secs_f64()],
            detail,
        );
    }

    /// Stage 0, sampling (flight model only): RRT-Connect over the exact segment test for a
    /// first feasible path in milliseconds, a candidate of its own.
    fn sample_stage(&mut self, base: &Subject<'_>) {
        let Subject::Flight(p) = base else {
            return;
        };
        let t = Instant::now();
        let bound = self
            .spec
            .time_limit_s
            .map_or(SAMPLE_SECONDS, |l| (0.3 * l).min(SAMPLE_SECONDS));
        let deadline = t + std::time::Duration::from_secs_f64(bound);
        let (start, goal) = p.endpoints();
        let mut seg = FlightSegments::new(&p.cost, p.sample_spacing(), Waived::NONE);
        let s = sample::rrt_connect(&mut seg, start, goal, self.job.seed, deadline);
        let detail = match &s.waypoints {
            Some(raw) => {
                // The trees' path first (every segment allowed: the first feasible path),
                // then its shortcut.
                let offer = |ctx: &mut Self, seg: &mut FlightSegments<'_>, w: &[Point]| {
                    let path = crate::path::sample_polyline(w, p.sample_spacing());
                    // The model's verdict first (the optimizers' evaluation, the same
                    // `infeasible` the full measurement reports): a feasible path is held
                    // from this moment; the report's measurement follows.
                    if ctx.first_feasible_time_s.is_none() && seg.path_feasible(&path) {
                        ctx.first_feasible_time_s = Some(ctx.t0.elapsed().as_secs_f64());
                    }
                    let m = p.measure_path(path, w[1..w.len() - 1].to_vec());
                    let r = rank(m.cost.total, m.cost_terms.violation_degree());
                    Best::offer(&mut ctx.best, r, m, Vec::new(), StageKind::Sample);
                };
                offer(self, &mut seg, raw);
                let (short, tests) = sample::shortcut(&mut seg, raw);
                offer(self, &mut seg, &short);
                self.sampled = Some(short.clone());
                format!(
                    "RRT-Connect: feasible path of {} corners ({} nodes, {} segments tested), {} after shortcuts ({} segments)",
                    raw.len() - 2,
                    s.nodes,
                    s.segments,
                    short.len() - 2,
                    tests
                )
            }
            None => format!(
                "RRT-Connect: no path within {} nodes or {} s ({} segments tested)",
                s.nodes,
                crate::fmt::num(bound),
                s.segments
            ),
        };
        self.push_stage(StageKind::Sample, 0, t.elapsed().as_secs_f64(), detail);
    }

    /// Stage 1, the lattice, coarse to fine; its shortcut paths are candidates themselves. When
    /// it holds no feasible route, why not, and the route that breaks the blocking rule
    /// least seeds the later stages.
    fn lattice_stage(&mut self, base: &Subject<'_>) -> LatticeOutcome {
        let (start, goal) = base.endpoints();
        let t_lattice = Instant::now();
        let (lattices, margined, plain) = refine(base, start, goal, self.lattice_deadline);
        // The shortcut lattice paths themselves are candidates of the flight model (a
        // polyline the spline may not reproduce); the spso2021 model's path is a polyline
        // of nodes, which the fit reproduces exactly when it has few enough corners.
        for f in [&margined, &plain].into_iter().flatten() {
            let Subject::Flight(problem) = base else {
                break;
            };
            let path = crate::path::sample_polyline(&f.waypoints, problem.sample_spacing());
            let corners = f.waypoints[1..f.waypoints.len() - 1].to_vec();
            let m = problem.measure_path(path, corners);
            let r = rank(m.cost.total, m.cost_terms.violation_degree());
            Best::offer(&mut self.best, r, m, Vec::new(), StageKind::Lattice);
        }
        // The fit follows the margin's path, which leaves the spline room.
        let found = margined.or(plain);
        let lattice_time = t_lattice.elapsed().as_secs_f64();
        let detail = lattice_detail(found.as_ref(), lattices.last());
        self.push_stage(StageKind::Lattice, 0, lattice_time, detail);
        let mut no_path = None;
        let mut seed_waypoints = found.as_ref().map(|f| f.waypoints.clone());
        let out_of_time = lattices.last().is_some_and(|l| l.timed_out);
        if found.is_none() {
            if let (Some(grid), false) = (lattices.last().map(|l| l.grid), out_of_time) {
                // The waived searches get until the lattice stage's bound or 5 s more,
                // whichever is later; within a time limit, until EXPLAIN_SHARE of it.
                let deadline = match self.spec.time_limit_s {
                    Some(l) => self.t0 + std::time::Duration::from_secs_f64(EXPLAIN_SHARE * l),
                    None => self.lattice_deadline.max(Instant::now() + EXPLAIN_SECONDS),
                };
                let (why, route) = explain(base, start, goal, grid, deadline);
                no_path = Some(why);
                seed_waypoints = route;
            } else if let Some(l) = lattices.last() {
                no_path = Some(NoFeasiblePath {
                    blocking: Vec::new(),
                    at: None,
                    message: format!(
                        "the lattice search ran out of time on the {} lattice after {:.2} s, before it found a route or could tell there is none",
                        spacing(l.grid),
                        self.t0.elapsed().as_secs_f64()
                    ),
                });
            }
        }
        LatticeOutcome {
            found: found.is_some(),
            lattices,
            seed_waypoints,
            no_path,
        }
    }

    /// Stage 2, the fit: the lattice path in the optimizer's encoding, the count of control
    /// points grown from the scenario's until the spline through them is feasible; each
    /// candidate costs one evaluation.
    fn fit_stage<'a>(&mut self, base: &Subject<'a>, waypoints: Option<&[Point]>) -> Fitted<'a> {
        let t_fit = Instant::now();
        let candidates = waypoints.map_or_else(Vec::new, |w| fit_candidates(base, w));
        let mut fit_evals = 0u64;
        let mut scored: Vec<(f64, usize)> = Vec::new();
        for (i, (s, x)) in candidates.iter().enumerate() {
            // Within the budget's quarter and the time limit (one candidate at least).
            if fit_evals >= self.budget / 4 || (fit_evals > 0 && self.remaining() == Some(0.0)) {
                break;
            }
            let (c, v) = s.graded(x);
            fit_evals += 1;
            scored.push((rank(optim::finite_cost(c), v), i));
        }
        let chosen = choose_fit(&candidates, &scored);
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
            Best::offer_x(
                &mut self.best,
                &subject,
                &candidates[i].1,
                r,
                StageKind::Fit,
            );
        }
        // A mission leg's own warm start (paths of the flight model).
        if let Subject::Flight(p) = &subject {
            warm.extend(
                self.job
                    .initial_paths
                    .iter()
                    .map(|path| p.encode_polyline(path)),
            );
        }
        self.push_stage(
            StageKind::Fit,
            fit_evals,
            t_fit.elapsed().as_secs_f64(),
            format!(
                "{} candidate fits, {} control points chosen",
                scored.len(),
                subject.control_points()
            ),
        );
        Fitted {
            subject,
            warm,
            evaluations: fit_evals,
            feasible: scored.iter().any(|&(r, _)| r < RANK_BASE),
        }
    }

    /// Stage 3, the global stage, only while no fit is feasible: measured on paper, the hard
    /// field, spso-christmas and spso-christmas-metres (docs/results.md), a warm-started
    /// PSO or DE on 20 or 50 % of the budget never beat the compass search given all of
    /// it. Its best point, when it ran.
    fn global_stage(
        &mut self,
        subject: &Subject<'_>,
        objective: &Handled<'_>,
        warm: &mut Vec<Vec<f64>>,
        fit_feasible: bool,
        run: &mut Progress,
        observer: &mut dyn Observer,
    ) -> Option<Vec<f64>> {
        let spec = self.spec;
        let settings = spec.optimizer_settings();
        let global_budget = if fit_feasible {
            0
        } else {
            (self.budget.saturating_sub(run.evaluations) as f64 * GLOBAL_SHARE) as u64
        };
        let global_iters =
            optim::iterations_for_budget(optim::Method::Pso, &settings, global_budget);
        if global_iters == 0 || self.remaining() == Some(0.0) {
            return None;
        }
        if !warm.is_empty() {
            spread_warm(warm, subject.bounds(), spec.particles / 2, self.job.seed);
        }
        let t = Instant::now();
        let mut opt = optim::build(optim::Method::Pso, &settings);
        let limits = RunLimits {
            iterations: global_iters,
            max_evaluations: Some(global_budget),
            convergence_tol: spec.convergence_tol,
            time_limit_s: self.remaining(),
        };
        let r = stage(
            run,
            opt.as_mut(),
            objective,
            limits,
            self.job.seed,
            warm,
            observer,
            self.t0,
        );
        let detail = format!(
            "PSO, {} particles, {} iterations",
            spec.particles, r.iterations
        );
        self.record(StageKind::Global, subject, &r, t, detail);
        Some(r.best_x)
    }

    /// Stage 4, the polish: the compass search until its steps all reach their floor, then
    /// (flight model) L-BFGS on the cost's gradient until it stalls, then a local CMA-ES
    /// from the best on whatever budget is left (measured in docs/algorithms.md).
    fn polish_stages(
        &mut self,
        subject: &Subject<'_>,
        objective: &Handled<'_>,
        mut start: Option<Vec<f64>>,
        until: Option<f64>,
        run: &mut Progress,
        observer: &mut dyn Observer,
    ) -> Option<Vec<f64>> {
        // The quick polish (with `until`) is the compass search and the gradient alone: the
        // CMA-ES after them gains little for its time, which the lattice then lacks.
        let stages: &[bool] = if until.is_some() {
            &[false]
        } else {
            &[false, true]
        };
        for &use_cma in stages {
            let t = Instant::now();
            let polish_budget = self.budget.saturating_sub(run.evaluations);
            let dim = subject.bounds().dim() as u64;
            if run.termination == Termination::TimeLimit || polish_budget <= 2 * dim + 1 {
                break;
            }
            // Both stop once they gain less than POLISH_GAIN over a window of evaluations
            // (POLISH_WINDOW compass steps, POLISH_CMA_WINDOW for the CMA-ES, which needs
            // time to adapt its steps), and hand what is left on.
            let steps = if use_cma {
                POLISH_CMA_WINDOW
            } else {
                POLISH_WINDOW
            };
            let window = steps * (2 * dim + 1);
            let below = 0.5 * RANK_BASE;
            let (mut opt, iterations): (Box<dyn optim::Optimizer>, u64) = if use_cma {
                let params = optim::CmaesParams {
                    dim: dim as usize,
                    sigma0: POLISH_SIGMA,
                    growth: 1.0,
                    restart_at_best: true,
                };
                let opt = optim::CmaEs::new(params);
                let opt = optim::GainFloor::new(opt, window, POLISH_GAIN, below);
                (Box::new(opt), polish_budget)
            } else {
                let opt = PatternSearch::new(PatternParams::default());
                let opt = optim::GainFloor::new(opt, window, POLISH_GAIN, below);
                (Box::new(opt), polish_budget / (2 * dim + 1))
            };
            let limits = RunLimits {
                iterations: iterations as usize,
                max_evaluations: Some(polish_budget),
                convergence_tol: self.spec.convergence_tol,
                time_limit_s: self.remaining_until(until),
            };
            let initial: Vec<Vec<f64>> = start.take().into_iter().collect();
            let r = stage(
                run,
                opt.as_mut(),
                objective,
                limits,
                self.job.seed,
                &initial,
                observer,
                self.t0,
            );
            let detail = format!(
                "{}, {} iterations",
                if use_cma { "CMA-ES" } else { "compass search" },
                r.iterations
            );
            self.record(StageKind::Polish, subject, &r, t, detail);
            start = Some(r.best_x);
            // The flight model's gradient after the compass search, from its best when
            // feasible (see `gradient_stage`): measured on paper, from the lattice's fit it
            // gained less than the compass search; after it, it gains more than the CMA-ES.
            if !use_cma {
                if let (Subject::Flight(p), Some(x0)) = (subject, start.as_ref()) {
                    if let Some(x) = self.gradient_stage(p, subject, objective, x0, until, run) {
                        start = Some(x);
                    }
                }
            }
        }
        start
    }

    /// The gradient polish (flight model only): L-BFGS on the cost from the feasible point
    /// `x0`, every trial point scored by the exact segment tests and refused where it
    /// breaks a rule ([`optim::lbfgs`]), until it stalls at a rule's edge, gains less than
    /// its floor, or the budget or `until` share of the time limit runs out. Its best point
    /// is a candidate; `None` when `x0` is not feasible or nothing is left to spend.
    fn gradient_stage(
        &mut self,
        p: &Problem,
        subject: &Subject<'_>,
        objective: &Handled<'_>,
        x0: &[f64],
        until: Option<f64>,
        run: &mut Progress,
    ) -> Option<Vec<f64>> {
        let budget = self.budget.saturating_sub(run.evaluations);
        if run.termination == Termination::TimeLimit || budget < 4 {
            return None;
        }
        let t = Instant::now();
        let (c0, v0) = p.graded(x0);
        if v0 > 0.0 || !c0.is_finite() {
            return None;
        }
        let deadline = self
            .remaining_until(until)
            .map(|s| t + std::time::Duration::from_secs_f64(s));
        // L-BFGS descends the cost of the model with margins (GRADIENT_MARGIN_M): its
        // penalties grow inside the band along each rule's edge, so the steps slide along
        // the edge instead of running into it; the exact model judges each trial point.
        let soft = p.with_margin(GRADIENT_MARGIN_M);
        let pen = Penalty::Squared {
            scale_m: GRADIENT_MARGIN_M,
        };
        let r = optim::lbfgs(
            p.bounds(),
            x0,
            soft.cost_gradient(x0, pen),
            optim::LbfgsParams::default(),
            // Each trial point at most one evaluation and one gradient, after the start's.
            (budget - 2) / 2,
            |x| {
                let (c, v) = p.graded(x);
                (v == 0.0 && c.is_finite()).then(|| soft.cost_gradient(x, pen))
            },
            || deadline.is_some_and(|d| Instant::now() >= d),
        );
        // The start's evaluation and gradient, then each trial point's evaluation and (where
        // it keeps the rules) gradient, one evaluation each; a gradient takes some 8
        // evaluations' time (docs/performance.md).
        let spent = 2 + r.evaluations + r.gradients;
        run.evaluations += spent;
        if r.stop == optim::LbfgsStop::TimeLimit {
            run.termination = Termination::TimeLimit;
        }
        // Scored through the stages' objective, which keeps the best point the plan's
        // history shows (the later stages' entries start from it); one entry for the stage.
        let cost = objective.cost(&r.x);
        run.iterations += 1;
        run.history.push(objective.best_cost());
        run.evaluations_at.push(run.evaluations);
        run.elapsed_at.push(self.t0.elapsed().as_secs_f64());
        Best::offer_x(
            &mut self.best,
            subject,
            &r.x,
            rank(cost, 0.0),
            StageKind::Polish,
        );
        let detail = format!(
            "L-BFGS, {} steps, {} trial points, {} gradients, {}",
            r.iterations,
            r.evaluations,
            r.gradients,
            match r.stop {
                optim::LbfgsStop::Stalled => "stalled at a rule's edge",
                optim::LbfgsStop::Converged => "converged",
                optim::LbfgsStop::Budget => "budget spent",
                optim::LbfgsStop::TimeLimit => "time limit",
            }
        );
        self.push_stage(StageKind::Polish, spent, t.elapsed().as_secs_f64(), detail);
        Some(r.x)
    }

    /// The plan: the best candidate of any stage by the feasibility rule (with no
    /// candidate at all, the fitted or straight start), and why no path is feasible when
    /// the best is not.
    fn conclude(
        self,
        subject: &Subject<'_>,
        warm: &[Vec<f64>],
        run: Progress,
        lattice: LatticeOutcome,
    ) -> Concluded {
        let LatticeOutcome {
            lattices,
            mut no_path,
            ..
        } = lattice;
        let Some(best) = self.best else {
            // No stage produced a candidate (no budget at all): the fitted or straight start.
            let x = warm
                .first()
                .cloned()
                .unwrap_or_else(|| centre(subject.bounds()));
            let report = AutoReport {
                produced_by: StageKind::Fit,
                control_points: subject.control_points(),
                first_feasible_time_s: self.first_feasible_time_s,
                stages: self.stages,
                lattices,
                no_feasible_path: no_path,
            };
            let m = subject.measure(&x);
            return finish(self.t0, m, x, run, report);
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
            StageKind::Lattice | StageKind::Sample => best.measured.control_points.len(),
            _ => subject.control_points(),
        };
        let report = AutoReport {
            produced_by: best.stage,
            control_points,
            first_feasible_time_s: self.first_feasible_time_s,
            stages: self.stages,
            lattices,
            no_feasible_path: no_path,
        };
        finish(self.t0, best.measured, best.decision, run, report)
    }
}

/// The lattice stage's detail line.
fn lattice_detail(found: Option<&lattice::Found>, last: Option<&LatticeTry>) -> String {
    match (found, last) {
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
    }
}

/// The subject of the later stages: the fewest control points whose fit is feasible (the
/// cheapest of those with up to two more), else the least-violating fit, else none (the
/// scenario's own).
fn choose_fit(candidates: &[(Subject<'_>, Vec<f64>)], scored: &[(f64, usize)]) -> Option<usize> {
    let feasible_fit = scored.iter().filter(|(r, _)| *r < RANK_BASE);
    let fewest = feasible_fit
        .clone()
        .map(|&(_, i)| candidates[i].0.control_points())
        .min();
    match fewest {
        Some(n) => feasible_fit
            .filter(|&&(_, i)| candidates[i].0.control_points() <= n + 2)
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map(|&(_, i)| i),
        None => scored
            .iter()
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map(|&(_, i)| i),
    }
}

/// An observer that sees the global and polish stages as one run: iterations and
/// evaluations counted from the start of the plan, and the best cost in the model's units
/// (recorded as the plan's history).
struct Shifted<'a, 'o> {
    inner: &'a mut dyn Observer,
    iterations: usize,
    evaluations: u64,
    objective: &'o Handled<'o>,
    history: Vec<f64>,
}

impl Observer for Shifted<'_, '_> {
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
pub(crate) fn stage(
    run: &mut Progress,
    opt: &mut dyn optim::Optimizer,
    objective: &Handled<'_>,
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
    t0: Instant,
    measured: Measured,
    decision: Vec<f64>,
    s: Progress,
    report: AutoReport,
) -> Concluded {
    let progress = Progress {
        time_s: t0.elapsed().as_secs_f64(),
        ..s
    };
    Concluded {
        measured,
        decision,
        progress,
        report,
    }
}

fn push_stage(
    stages: &mut Vec<Stage>,
    best: &Option<Best>,
    stage: StageKind,
    evaluations: u64,
    [time_s, end_time_s]: [f64; 2],
    detail: String,
) {
    stages.push(Stage {
        stage,
        feasible: best.as_ref().is_some_and(|b| b.measured.feasible),
        best_cost: best.as_ref().map_or(f64::NAN, |b| b.measured.cost.total),
        evaluations,
        time_s,
        end_time_s,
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
            Subject::Model(m) => m.endpoints(),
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
            Subject::Model(m) => m.segments(),
        }
    }
}
