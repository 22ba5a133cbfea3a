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
//!    evaluations. Between the two, on the flight model, L-BFGS on the cost's gradient
//!    ([`crate::optim::lbfgs`], limits drawn in by [`GRADIENT_MARGIN_M`]), every trial point
//!    judged by the exact model. What the floors leave of the budget is not spent.
//!
//! Within a `--time-limit` the order is anytime: after the sampling stage, its path is
//! fitted (stage 2) and polished (stage 4, compass search and gradient) until [`QUICK_SHARE`] of the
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
mod improve;
mod model;
mod sample;
mod search;
mod subject;

pub use model::{plan_model, ModelPlan, PathModel};

use std::time::Instant;

pub(crate) use improve::stage;
use search::{explain, refine, spacing};
pub(crate) use subject::Subject;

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

fn centre(b: &Bounds) -> Vec<f64> {
    (0..b.dim())
        .map(|i| 0.5 * (b.lo()[i] + b.hi()[i]))
        .collect()
}
