//! A stop rule for local searches that keep finding ever smaller gains: [`GainFloor`] wraps
//! any optimizer and reports it converged once its best cost has improved by less than a
//! relative floor over a window of evaluations.

use std::collections::VecDeque;

use super::{Evaluator, Optimizer, Rng};

/// An optimizer that stops (as converged) when its best cost gains less than `rel` of its
/// magnitude over the last `window` evaluations, once the best is below `below` (a cost
/// above it, an infeasible rank say, never stops it), or when the inner optimizer says so.
/// It draws nothing and changes no step: until it stops, the run is the inner one's.
#[derive(Debug, Clone)]
pub struct GainFloor<O> {
    inner: O,
    window: u64,
    rel: f64,
    below: f64,
    /// (evaluations, best cost) after each step, oldest first, spanning at most `window`.
    trail: VecDeque<(u64, f64)>,
    stalled: bool,
}

impl<O: Optimizer> GainFloor<O> {
    /// `inner`, stopped when it gains less than `rel` (relative) over `window` evaluations
    /// while its best is below `below`.
    pub fn new(inner: O, window: u64, rel: f64, below: f64) -> Self {
        Self {
            inner,
            window: window.max(1),
            rel,
            below,
            trail: VecDeque::new(),
            stalled: false,
        }
    }

    fn record(&mut self, evaluations: u64) {
        let best = self.inner.best().1;
        self.trail.push_back((evaluations, best));
        // Drop the oldest entry while the next one is already `window` evaluations old: the
        // oldest kept is the newest at least that old (once there is one).
        while self.trail.len() > 1 && evaluations - self.trail[1].0 >= self.window {
            self.trail.pop_front();
        }
        let &(then, old) = &self.trail[0];
        self.stalled = best < self.below
            && evaluations - then >= self.window
            && old - best <= self.rel * best.abs();
    }
}

impl<O: Optimizer> Optimizer for GainFloor<O> {
    fn name(&self) -> &'static str {
        self.inner.name()
    }

    fn init(&mut self, eval: &mut Evaluator<'_>, rng: &mut Rng, initial: &[Vec<f64>]) {
        self.inner.init(eval, rng, initial);
        self.trail.clear();
        self.stalled = false;
        self.record(eval.evaluations());
    }

    fn step(&mut self, k: usize, k_max: usize, eval: &mut Evaluator<'_>, rng: &mut Rng) {
        self.inner.step(k, k_max, eval, rng);
        self.record(eval.evaluations());
    }

    fn best(&self) -> (&[f64], f64) {
        self.inner.best()
    }

    fn rescore(&mut self, rescore: &dyn Fn(f64) -> f64) {
        self.inner.rescore(rescore);
        for (_, c) in &mut self.trail {
            *c = rescore(*c);
        }
    }

    fn mean_cost(&self) -> f64 {
        self.inner.mean_cost()
    }

    fn step_evaluations(&self) -> Option<u64> {
        self.inner.step_evaluations()
    }

    fn converged(&self) -> bool {
        self.stalled || self.inner.converged()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{run, Bounds, Objective, PatternParams, PatternSearch, RunLimits, Termination};

    struct Sphere(Bounds);

    impl Objective for Sphere {
        fn bounds(&self) -> &Bounds {
            &self.0
        }
        fn cost(&self, x: &[f64]) -> f64 {
            1.0 + x.iter().map(|v| v * v).sum::<f64>()
        }
    }

    fn limits() -> RunLimits {
        RunLimits {
            iterations: 100_000,
            max_evaluations: Some(1_000_000),
            convergence_tol: 1e-3,
            time_limit_s: None,
        }
    }

    #[test]
    fn stops_a_search_that_has_stopped_gaining_and_not_one_that_gains() {
        let f = Sphere(Bounds::new(vec![-5.0; 4], vec![5.0; 4]));
        let params = PatternParams {
            initial_step: 0.01,
            min_step: 1e-12,
        };
        let mut plain = PatternSearch::new(params);
        let full = run(&mut plain, &f, limits(), 1, &mut ());
        let mut floored = GainFloor::new(PatternSearch::new(params), 90, 1e-6, f64::INFINITY);
        let cut = run(&mut floored, &f, limits(), 1, &mut ());
        assert_eq!(cut.termination, Termination::Converged);
        assert!(
            cut.evaluations < full.evaluations,
            "{} {}",
            cut.evaluations,
            full.evaluations
        );
        // Stopped within the floor of the full run's optimum: the last window gained less.
        assert!(
            cut.best_cost - full.best_cost <= 1e-4,
            "{} {}",
            cut.best_cost,
            full.best_cost
        );
        // Until it stops, the run is the inner one's, step for step.
        assert_eq!(cut.history[..], full.history[..cut.history.len()]);
        // A floor that only applies below a cost never reached never stops it.
        let mut never = GainFloor::new(PatternSearch::new(params), 90, 1e-6, 0.5);
        let same = run(&mut never, &f, limits(), 1, &mut ());
        assert_eq!(same.evaluations, full.evaluations);
    }
}
