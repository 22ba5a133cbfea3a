//! Differential evolution, DE/rand/1/bin (Storn and Price 1997).

use rand::Rng as _;

use super::{Evaluator, Optimizer, Rng};

/// Scale factor F of the difference vector.
pub const DE_F: f64 = 0.5;
/// Crossover rate CR.
pub const DE_CR: f64 = 0.9;

/// DE's parameters: the population size (F and CR are the constants above).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DeParams {
    /// Population size (at least 4 are used).
    pub size: usize,
}

/// DE/rand/1/bin with `F = 0.5`, `CR = 0.9` and population size `particles`: for each
/// member a mutant `x_r1 + F (x_r2 - x_r3)` of three distinct others, binomial crossover with
/// one guaranteed mutant variable, variables that leave the box reset midway between the
/// parent and the bound, and greedy one-to-one selection. One evaluation per member per
/// generation, as PSO.
#[derive(Debug, Clone)]
pub struct De {
    size: usize,
    dim: usize,
    pop: Vec<f64>,
    cost: Vec<f64>,
    trial: Vec<f64>,
    trial_cost: Vec<f64>,
    best: usize,
}

impl De {
    /// A DE with population `spec.size` (at least 4).
    pub fn new(spec: DeParams) -> Self {
        Self {
            size: spec.size.max(4),
            dim: 0,
            pop: Vec::new(),
            cost: Vec::new(),
            trial: Vec::new(),
            trial_cost: Vec::new(),
            best: 0,
        }
    }

    fn find_best(&mut self) {
        self.best = (0..self.size)
            .min_by(|&a, &b| self.cost[a].total_cmp(&self.cost[b]))
            .unwrap_or(0);
    }
}

impl Optimizer for De {
    fn name(&self) -> &'static str {
        "de"
    }

    fn init(&mut self, eval: &mut Evaluator<'_>, rng: &mut Rng, initial: &[Vec<f64>]) {
        let b = eval.bounds().clone();
        self.dim = b.dim();
        self.pop = vec![0.0; self.size * self.dim];
        for p in 0..self.size {
            for i in 0..self.dim {
                self.pop[p * self.dim + i] = b.lo()[i] + rng.gen::<f64>() * b.range(i);
            }
        }
        super::place_initial(&mut self.pop, &b, initial);
        self.cost = vec![0.0; self.size];
        eval.batch(&self.pop, &mut self.cost);
        self.trial = vec![0.0; self.size * self.dim];
        self.trial_cost = vec![0.0; self.size];
        self.find_best();
    }

    fn step(&mut self, _k: usize, _k_max: usize, eval: &mut Evaluator<'_>, rng: &mut Rng) {
        let b = eval.bounds().clone();
        let (n, d) = (self.size, self.dim);
        for p in 0..n {
            let mut pick = || loop {
                let r = rng.gen_range(0..n);
                if r != p {
                    break r;
                }
            };
            let r1 = pick();
            let r2 = loop {
                let r = pick();
                if r != r1 {
                    break r;
                }
            };
            let r3 = loop {
                let r = pick();
                if r != r1 && r != r2 {
                    break r;
                }
            };
            let jrand = rng.gen_range(0..d);
            for i in 0..d {
                let parent = self.pop[p * d + i];
                let v = if i == jrand || rng.gen::<f64>() < DE_CR {
                    self.pop[r1 * d + i] + DE_F * (self.pop[r2 * d + i] - self.pop[r3 * d + i])
                } else {
                    parent
                };
                self.trial[p * d + i] = if v < b.lo()[i] {
                    0.5 * (b.lo()[i] + parent)
                } else if v > b.hi()[i] {
                    0.5 * (b.hi()[i] + parent)
                } else {
                    v
                };
            }
        }
        eval.batch(&self.trial, &mut self.trial_cost);
        for p in 0..n {
            if self.trial_cost[p] <= self.cost[p] {
                self.cost[p] = self.trial_cost[p];
                self.pop[p * d..(p + 1) * d].copy_from_slice(&self.trial[p * d..(p + 1) * d]);
            }
        }
        self.find_best();
    }

    fn best(&self) -> (&[f64], f64) {
        let d = self.dim;
        (
            &self.pop[self.best * d..(self.best + 1) * d],
            self.cost[self.best],
        )
    }

    fn rescore(&mut self, rescore: &dyn Fn(f64) -> f64) {
        for c in &mut self.cost {
            *c = rescore(*c);
        }
        self.find_best();
    }

    fn mean_cost(&self) -> f64 {
        self.cost.iter().sum::<f64>() / self.size as f64
    }
}
