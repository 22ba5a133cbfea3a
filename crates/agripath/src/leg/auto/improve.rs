//! The improve stages of `auto`: the global stage while no fit is feasible, and the polish
//! (the compass search, the flight model's gradient, the CMA-ES), each an optimizer run
//! appended to the plan's one run.

use std::time::Instant;

use super::*;

impl Ctx<'_> {
    /// [`stage`] from the job's seed, its times counted from the plan's start.
    fn optimize(
        &self,
        run: &mut Progress,
        opt: &mut dyn optim::Optimizer,
        objective: &Handled<'_>,
        limits: RunLimits,
        initial: &[Vec<f64>],
        observer: &mut dyn Observer,
    ) -> optim::RunResult {
        stage(
            run,
            opt,
            objective,
            limits,
            self.job.seed,
            initial,
            observer,
            self.t0,
        )
    }

    /// Stage 3, the global stage, only while no fit is feasible: measured on paper, the hard
    /// field, spso-christmas and spso-christmas-metres (docs/results.md), a warm-started
    /// PSO or DE on 20 or 50 % of the budget never beat the compass search given all of
    /// it. Its best point, when it ran.
    pub(super) fn global_stage(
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
        let r = self.optimize(run, opt.as_mut(), objective, limits, warm, observer);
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
    pub(super) fn polish_stages(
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
            let r = self.optimize(run, opt.as_mut(), objective, limits, &initial, observer);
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
    pub(super) fn gradient_stage(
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
