//! JADE (Zhang and Sanderson, IEEE TEVC 13(5), 2009): DE/current-to-pbest/1/bin with an
//! external archive and adaptive F and CR. Also the mutation L-SHADE shares.

use rand::Rng as _;
use rand_distr::{Distribution, StandardNormal};

use super::{Bounds, Evaluator, Optimizer, Rng};

/// JADE's parameters (the published defaults: `c = 0.1`, `p = 0.05`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JadeParams {
    /// Population size NP (at least 4).
    pub size: usize,
    /// Learning rate c of the means of F and CR.
    pub c: f64,
    /// Share p of the population that `pbest` is drawn from.
    pub p: f64,
}

impl JadeParams {
    /// The published defaults with population `size`.
    pub fn with_size(size: usize) -> Self {
        Self {
            size,
            c: 0.1,
            p: 0.05,
        }
    }
}

/// JADE; see the module documentation. The archive holds at most NP replaced parents
/// (a random one leaves when full); F is drawn from Cauchy(mu_F, 0.1), redrawn while not
/// positive and cut at 1; CR from N(mu_CR, 0.1) clipped to [0, 1]; after each generation
/// mu_CR moves towards the arithmetic mean of the successful CRs and mu_F towards the
/// Lehmer mean of the successful Fs.
#[derive(Debug, Clone)]
pub struct Jade {
    spec: JadeParams,
    pop: Population,
    mu_cr: f64,
    mu_f: f64,
}

impl Jade {
    /// A JADE with `spec`.
    pub fn new(spec: JadeParams) -> Self {
        Self {
            spec,
            pop: Population::default(),
            mu_cr: 0.5,
            mu_f: 0.5,
        }
    }
}

impl Optimizer for Jade {
    fn name(&self) -> &'static str {
        "jade"
    }

    fn init(&mut self, eval: &mut Evaluator<'_>, rng: &mut Rng, initial: &[Vec<f64>]) {
        self.pop = Population::init(self.spec.size.max(4), eval, rng, initial);
    }

    fn step(&mut self, _k: usize, _k_max: usize, eval: &mut Evaluator<'_>, rng: &mut Rng) {
        let n = self.pop.size();
        let (mut cr, mut f) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for _ in 0..n {
            cr.push(normal_clipped(self.mu_cr, rng));
            f.push(cauchy_positive(self.mu_f, rng));
        }
        let pbest = ((self.spec.p * n as f64).round() as usize).max(1);
        let success = self
            .pop
            .generation(&cr, &f, pbest, n, Rules::Jade, eval, rng);
        if !success.is_empty() {
            let c = self.spec.c;
            let mean_cr = success.iter().map(|s| s.cr).sum::<f64>() / success.len() as f64;
            let lehmer = success.iter().map(|s| s.f * s.f).sum::<f64>()
                / success.iter().map(|s| s.f).sum::<f64>();
            self.mu_cr = (1.0 - c) * self.mu_cr + c * mean_cr;
            self.mu_f = (1.0 - c) * self.mu_f + c * lehmer;
        }
    }

    fn best(&self) -> (&[f64], f64) {
        self.pop.best()
    }

    fn rescore(&mut self, rescore: &dyn Fn(f64) -> f64) {
        self.pop.rescore(rescore);
    }

    fn mean_cost(&self) -> f64 {
        self.pop.mean_cost()
    }
}

/// CR from N(mean, 0.1), clipped to [0, 1].
pub(crate) fn normal_clipped(mean: f64, rng: &mut Rng) -> f64 {
    let z: f64 = StandardNormal.sample(rng);
    (mean + 0.1 * z).clamp(0.0, 1.0)
}

/// F from Cauchy(location, 0.1), redrawn while not positive, cut at 1.
pub(crate) fn cauchy_positive(location: f64, rng: &mut Rng) -> f64 {
    loop {
        let u: f64 = rng.gen_range(f64::EPSILON..1.0);
        let v = location + 0.1 * (std::f64::consts::PI * (u - 0.5)).tan();
        if v > 0.0 {
            return v.min(1.0);
        }
    }
}

/// A successful trial: its parameters and how much it improved on its parent.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Success {
    pub cr: f64,
    pub f: f64,
    pub gain: f64,
}

/// The selection rules of a current-to-pbest variant.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rules {
    /// JADE's, as published: a trial replaces its parent only when strictly better, and
    /// members tied with the p-th best share the `pbest` draw with it (on a plateau, a death
    /// penalty say, the population keeps its spread instead of drifting onto the first
    /// members by index).
    Jade,
    /// L-SHADE's, as published: a trial at least as good replaces its parent; `pbest` from
    /// the best p members by cost, then index.
    Lshade,
}

/// The population and archive of the current-to-pbest DE variants.
#[derive(Debug, Clone, Default)]
pub(crate) struct Population {
    pub dim: usize,
    pub x: Vec<f64>,
    pub cost: Vec<f64>,
    pub archive: Vec<f64>,
    trial: Vec<f64>,
    trial_cost: Vec<f64>,
}

impl Population {
    /// `n` members uniform in the box, the first at the `initial` points, evaluated.
    pub fn init(n: usize, eval: &mut Evaluator<'_>, rng: &mut Rng, initial: &[Vec<f64>]) -> Self {
        let b = eval.bounds().clone();
        let d = b.dim();
        let mut x = vec![0.0; n * d];
        for p in 0..n {
            for i in 0..d {
                x[p * d + i] = b.lo()[i] + rng.gen::<f64>() * b.range(i);
            }
        }
        super::place_initial(&mut x, &b, initial);
        let mut cost = vec![0.0; n];
        eval.batch(&x, &mut cost);
        Self {
            dim: d,
            x,
            cost,
            archive: Vec::new(),
            trial: Vec::new(),
            trial_cost: Vec::new(),
        }
    }

    pub fn size(&self) -> usize {
        self.cost.len()
    }

    /// One generation of DE/current-to-pbest/1/bin with member `i`'s `cr[i]` and `f[i]`,
    /// `pbest` drawn from the best `top` members, the archive holding at most `archive_max`
    /// vectors, selection by `rules`; returns the successful trials (strictly better than
    /// their parents).
    #[allow(clippy::too_many_arguments)]
    pub fn generation(
        &mut self,
        cr: &[f64],
        f: &[f64],
        top: usize,
        archive_max: usize,
        rules: Rules,
        eval: &mut Evaluator<'_>,
        rng: &mut Rng,
    ) -> Vec<Success> {
        let b: Bounds = eval.bounds().clone();
        let (n, d) = (self.size(), self.dim);
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&a, &c| self.cost[a].total_cmp(&self.cost[c]).then(a.cmp(&c)));
        let mut top = top.clamp(1, n);
        if rules == Rules::Jade {
            // Every member tied with the top-th best is as good a pbest as it.
            let bar = self.cost[order[top - 1]];
            while top < n && self.cost[order[top]].total_cmp(&bar).is_le() {
                top += 1;
            }
        }
        let archived = self.archive.len() / d.max(1);
        self.trial.resize(n * d, 0.0);
        self.trial_cost.resize(n, 0.0);
        for p in 0..n {
            let best = order[rng.gen_range(0..top)];
            let r1 = loop {
                let r = rng.gen_range(0..n);
                if r != p {
                    break r;
                }
            };
            // r2 from the population and the archive together, neither p nor r1.
            let r2 = loop {
                let r = rng.gen_range(0..n + archived);
                if r != p && r != r1 {
                    break r;
                }
            };
            let jrand = rng.gen_range(0..d);
            for i in 0..d {
                let xi = self.x[p * d + i];
                let x2 = if r2 < n {
                    self.x[r2 * d + i]
                } else {
                    self.archive[(r2 - n) * d + i]
                };
                let v = if i == jrand || rng.gen::<f64>() < cr[p] {
                    xi + f[p] * (self.x[best * d + i] - xi) + f[p] * (self.x[r1 * d + i] - x2)
                } else {
                    xi
                };
                self.trial[p * d + i] = if v < b.lo()[i] {
                    0.5 * (b.lo()[i] + xi)
                } else if v > b.hi()[i] {
                    0.5 * (b.hi()[i] + xi)
                } else {
                    v
                };
            }
        }
        eval.batch(&self.trial, &mut self.trial_cost);
        let mut success = Vec::new();
        for p in 0..n {
            if self.trial_cost[p] < self.cost[p] {
                self.archive.extend_from_slice(&self.x[p * d..(p + 1) * d]);
                success.push(Success {
                    cr: cr[p],
                    f: f[p],
                    gain: self.cost[p] - self.trial_cost[p],
                });
            }
            let replaces = match rules {
                Rules::Jade => self.trial_cost[p] < self.cost[p],
                Rules::Lshade => self.trial_cost[p] <= self.cost[p],
            };
            if replaces {
                self.cost[p] = self.trial_cost[p];
                self.x[p * d..(p + 1) * d].copy_from_slice(&self.trial[p * d..(p + 1) * d]);
            }
        }
        self.trim_archive(archive_max, rng);
        success
    }

    /// Removes random archive members until at most `max` remain.
    pub fn trim_archive(&mut self, max: usize, rng: &mut Rng) {
        let d = self.dim.max(1);
        while self.archive.len() / d > max {
            let k = rng.gen_range(0..self.archive.len() / d);
            let last = self.archive.len() / d - 1;
            if k != last {
                let (head, tail) = self.archive.split_at_mut(last * d);
                head[k * d..(k + 1) * d].copy_from_slice(&tail[..d]);
            }
            self.archive.truncate(last * d);
        }
    }

    /// Keeps the best `n` members.
    pub fn shrink(&mut self, n: usize) {
        let d = self.dim;
        if n >= self.size() {
            return;
        }
        let mut order: Vec<usize> = (0..self.size()).collect();
        order.sort_by(|&a, &c| self.cost[a].total_cmp(&self.cost[c]).then(a.cmp(&c)));
        order.truncate(n);
        order.sort_unstable();
        let x: Vec<f64> = order
            .iter()
            .flat_map(|&p| self.x[p * d..(p + 1) * d].iter().copied())
            .collect();
        let cost = order.iter().map(|&p| self.cost[p]).collect();
        self.x = x;
        self.cost = cost;
    }

    pub fn best(&self) -> (&[f64], f64) {
        let d = self.dim;
        let b = (0..self.size())
            .min_by(|&a, &c| self.cost[a].total_cmp(&self.cost[c]))
            .unwrap_or(0);
        (&self.x[b * d..(b + 1) * d], self.cost[b])
    }

    /// Maps every member's cost through `f`.
    pub fn rescore(&mut self, f: &dyn Fn(f64) -> f64) {
        for c in &mut self.cost {
            *c = f(*c);
        }
    }

    pub fn mean_cost(&self) -> f64 {
        self.cost.iter().sum::<f64>() / self.size().max(1) as f64
    }
}
