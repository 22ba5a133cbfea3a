//! A compass (pattern) search: the local polishing stage of `--algo auto`.
//!
//! From the best point, each iteration polls `x ± step_i e_i` for every variable `i` (all
//! `2 d` points in one parallel batch) and one more point that takes every improving move at
//! once. The best poll point that improves on the best becomes the new best and the steps
//! grow by half; if none improves, the steps halve. Deterministic: it draws no random
//! numbers, so a seed changes nothing and the thread count neither.

use super::{Evaluator, Optimizer, Rng};

/// Parameters of the pattern search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PatternParams {
    /// First step of each variable, as a fraction of its range.
    pub initial_step: f64,
    /// Smallest step, as a fraction of the range: below it a variable is not polled.
    pub min_step: f64,
}

impl Default for PatternParams {
    fn default() -> Self {
        Self {
            initial_step: 0.01,
            min_step: 1e-6,
        }
    }
}

/// Compass search with an extra combined move; see the module documentation.
#[derive(Debug, Clone)]
pub struct PatternSearch {
    params: PatternParams,
    x: Vec<f64>,
    cost: f64,
    step: Vec<f64>,
    poll: Vec<f64>,
    poll_cost: Vec<f64>,
    stalled: bool,
}

impl PatternSearch {
    /// A pattern search with `params`.
    pub fn new(params: PatternParams) -> Self {
        Self {
            params,
            x: Vec::new(),
            cost: f64::INFINITY,
            step: Vec::new(),
            poll: Vec::new(),
            poll_cost: Vec::new(),
            stalled: false,
        }
    }
}

impl Optimizer for PatternSearch {
    fn name(&self) -> &'static str {
        "pattern"
    }

    /// Starts at the first `initial` point of the right length (clamped), else at the
    /// centre of the box.
    fn init(&mut self, eval: &mut Evaluator<'_>, _rng: &mut Rng, initial: &[Vec<f64>]) {
        let b = eval.bounds().clone();
        let d = b.dim();
        self.x = match initial.iter().find(|x| x.len() == d) {
            Some(x) => x.iter().enumerate().map(|(i, &v)| b.clamp(i, v)).collect(),
            None => (0..d).map(|i| 0.5 * (b.lo()[i] + b.hi()[i])).collect(),
        };
        self.step = (0..d)
            .map(|i| self.params.initial_step * b.range(i))
            .collect();
        self.cost = eval.one(&self.x);
    }

    fn step(&mut self, _k: usize, _k_max: usize, eval: &mut Evaluator<'_>, _rng: &mut Rng) {
        let b = eval.bounds().clone();
        let d = b.dim();
        // 2 d compass points, then the combined move.
        self.poll.clear();
        for i in 0..d {
            for sign in [1.0, -1.0] {
                let mut p = self.x.clone();
                p[i] = b.clamp(i, p[i] + sign * self.step[i]);
                self.poll.extend_from_slice(&p);
            }
        }
        self.poll_cost.resize(2 * d, 0.0);
        eval.batch(&self.poll, &mut self.poll_cost);
        let mut combined = self.x.clone();
        for (i, c) in combined.iter_mut().enumerate() {
            let (up, down) = (self.poll_cost[2 * i], self.poll_cost[2 * i + 1]);
            if up < self.cost && up <= down {
                *c = self.poll[(2 * i) * d + i];
            } else if down < self.cost {
                *c = self.poll[(2 * i + 1) * d + i];
            }
        }
        let combined_cost = eval.one(&combined);
        let (mut best, mut best_cost) = (None, self.cost);
        for (j, &c) in self.poll_cost.iter().enumerate() {
            if c < best_cost {
                best = Some(j);
                best_cost = c;
            }
        }
        if combined_cost < best_cost {
            self.x = combined;
            self.cost = combined_cost;
            for (s, i) in self.step.iter_mut().zip(0..) {
                *s = (*s * 1.5).min(0.25 * b.range(i));
            }
        } else if let Some(j) = best {
            self.x.copy_from_slice(&self.poll[j * d..(j + 1) * d]);
            self.cost = best_cost;
            let i = j / 2;
            self.step[i] = (self.step[i] * 1.5).min(0.25 * b.range(i));
        } else {
            let floor = self.params.min_step;
            let at_floor = self
                .step
                .iter()
                .zip(0..)
                .all(|(s, i)| *s <= floor * b.range(i));
            self.stalled = at_floor;
            for (s, i) in self.step.iter_mut().zip(0..) {
                *s = (*s * 0.5).max(floor * b.range(i));
            }
        }
    }

    fn best(&self) -> (&[f64], f64) {
        (&self.x, self.cost)
    }

    fn rescore(&mut self, rescore: &dyn Fn(f64) -> f64) {
        self.cost = rescore(self.cost);
    }

    fn mean_cost(&self) -> f64 {
        self.cost
    }

    fn step_evaluations(&self) -> Option<u64> {
        Some(2 * self.x.len() as u64 + 1)
    }

    /// Every step has reached its floor (`min_step` of its range) and the last poll found
    /// nothing better.
    fn converged(&self) -> bool {
        self.stalled
    }
}
