//! CMA-ES (Hansen, "The CMA Evolution Strategy: A Tutorial", 2016) with IPOP restarts
//! (Auger and Hansen, CEC 2005): the population doubles at each restart.
//!
//! It works in the box normalised to `[0, 1]^d`, with the tutorial's default strategy
//! parameters. A sampled point outside the box is projected onto it, and the projected
//! point is both evaluated and used in the update. A restart (a new random mean, the first
//! step size, twice the population) happens when the step size times the largest axis
//! falls below 1e-12, the condition number of C passes 1e14, the best cost of the restart
//! has not improved for `10 + 30 d / lambda` generations, or the best costs of those
//! generations and all of the last one's lie within 1e-12 (TolFun).

use nalgebra::{DMatrix, DVector, SymmetricEigen};
use rand::Rng as _;
use rand_distr::{Distribution, StandardNormal};

use super::{Evaluator, Optimizer, Rng};

/// CMA-ES's parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CmaesParams {
    /// The decision vector's length the first population is sized for (the problem's is
    /// used when it differs).
    pub dim: usize,
    /// First step size, as a fraction of each variable's range (0.3).
    pub sigma0: f64,
    /// Population growth at each restart (2, IPOP).
    pub growth: f64,
    /// Whether a restart starts at the best point so far (a local search) rather than at a
    /// uniform random point (IPOP's global restarts).
    pub restart_at_best: bool,
}

impl CmaesParams {
    /// The published settings for decision vectors of length `dim`.
    pub fn published(dim: usize) -> Self {
        Self {
            dim,
            sigma0: 0.3,
            growth: 2.0,
            restart_at_best: false,
        }
    }

    /// The default population `4 + floor(3 ln d)` of the first run.
    pub fn lambda(&self, dim: usize) -> usize {
        4 + (3.0 * (dim.max(1) as f64).ln()).floor() as usize
    }
}

/// One run of CMA-ES between restarts.
#[derive(Debug, Clone)]
struct Run {
    lambda: usize,
    mu: usize,
    weights: Vec<f64>,
    mu_eff: f64,
    c_sigma: f64,
    d_sigma: f64,
    c_c: f64,
    c_1: f64,
    c_mu: f64,
    chi_n: f64,
    mean: DVector<f64>,
    sigma: f64,
    c: DMatrix<f64>,
    b: DMatrix<f64>,
    d: DVector<f64>,
    p_sigma: DVector<f64>,
    p_c: DVector<f64>,
    generation: usize,
    best: f64,
    best_generation: usize,
    /// Best cost of each generation, most recent last.
    recent: Vec<f64>,
}

impl Run {
    fn new(n: usize, lambda: usize, mean: DVector<f64>, sigma: f64) -> Self {
        let nf = n as f64;
        let mu = lambda / 2;
        let raw: Vec<f64> = (0..mu)
            .map(|i| ((lambda as f64 + 1.0) / 2.0).ln() - ((i + 1) as f64).ln())
            .collect();
        let sum: f64 = raw.iter().sum();
        let weights: Vec<f64> = raw.iter().map(|w| w / sum).collect();
        let mu_eff = 1.0 / weights.iter().map(|w| w * w).sum::<f64>();
        let c_sigma = (mu_eff + 2.0) / (nf + mu_eff + 5.0);
        let d_sigma = 1.0 + 2.0 * (((mu_eff - 1.0) / (nf + 1.0)).sqrt() - 1.0).max(0.0) + c_sigma;
        let c_c = (4.0 + mu_eff / nf) / (nf + 4.0 + 2.0 * mu_eff / nf);
        let c_1 = 2.0 / ((nf + 1.3).powi(2) + mu_eff);
        let c_mu =
            (1.0 - c_1).min(2.0 * (mu_eff - 2.0 + 1.0 / mu_eff) / ((nf + 2.0).powi(2) + mu_eff));
        let chi_n = nf.sqrt() * (1.0 - 1.0 / (4.0 * nf) + 1.0 / (21.0 * nf * nf));
        Self {
            lambda,
            mu,
            weights,
            mu_eff,
            c_sigma,
            d_sigma,
            c_c,
            c_1,
            c_mu,
            chi_n,
            mean,
            sigma,
            c: DMatrix::identity(n, n),
            b: DMatrix::identity(n, n),
            d: DVector::from_element(n, 1.0),
            p_sigma: DVector::zeros(n),
            p_c: DVector::zeros(n),
            generation: 0,
            best: f64::INFINITY,
            best_generation: 0,
            recent: Vec::new(),
        }
    }
}

/// CMA-ES with IPOP restarts; see the module documentation.
#[derive(Debug, Clone)]
pub struct CmaEs {
    spec: CmaesParams,
    run: Option<Run>,
    restarts: usize,
    best_x: Vec<f64>,
    best_cost: f64,
    last_mean_cost: f64,
}

impl CmaEs {
    /// A CMA-ES with `spec`.
    pub fn new(spec: CmaesParams) -> Self {
        Self {
            spec,
            run: None,
            restarts: 0,
            best_x: Vec::new(),
            best_cost: f64::INFINITY,
            last_mean_cost: f64::INFINITY,
        }
    }

    /// Restarts so far.
    pub fn restarts(&self) -> usize {
        self.restarts
    }

    fn lambda(&self, n: usize) -> usize {
        let base = self.spec.lambda(n) as f64;
        (base * self.spec.growth.powi(self.restarts as i32)).round() as usize
    }
}

impl Optimizer for CmaEs {
    fn name(&self) -> &'static str {
        "cmaes"
    }

    /// Evaluates `lambda` points, uniform in the box except the first at the `initial`
    /// points, and starts the first run at the best of them.
    fn init(&mut self, eval: &mut Evaluator<'_>, rng: &mut Rng, initial: &[Vec<f64>]) {
        let b = eval.bounds().clone();
        let n = b.dim();
        let lambda = self.spec.lambda(n);
        let mut flat = vec![0.0; lambda * n];
        for p in 0..lambda {
            for i in 0..n {
                flat[p * n + i] = b.lo()[i] + rng.gen::<f64>() * b.range(i);
            }
        }
        super::place_initial(&mut flat, &b, initial);
        let mut cost = vec![0.0; lambda];
        eval.batch(&flat, &mut cost);
        let k = (0..cost.len())
            .min_by(|&a, &c| cost[a].total_cmp(&cost[c]))
            .unwrap_or(0);
        self.best_x = flat[k * n..(k + 1) * n].to_vec();
        self.best_cost = cost[k];
        self.last_mean_cost = cost.iter().sum::<f64>() / lambda as f64;
        let mean = normalise(&b, &self.best_x);
        self.restarts = 0;
        self.run = Some(Run::new(n, lambda, mean, self.spec.sigma0));
    }

    fn step(&mut self, _k: usize, _k_max: usize, eval: &mut Evaluator<'_>, rng: &mut Rng) {
        let b = eval.bounds().clone();
        let n = b.dim();
        let Some(mut r) = self.run.take() else {
            return;
        };
        // Sample lambda points, projected onto the box.
        let mut ys = Vec::with_capacity(r.lambda);
        let mut flat = Vec::with_capacity(r.lambda * n);
        for _ in 0..r.lambda {
            let z = DVector::from_fn(n, |_, _| {
                let g: f64 = StandardNormal.sample(rng);
                g
            });
            let y = &r.b * r.d.component_mul(&z);
            let u = (&r.mean + r.sigma * &y).map(|v| v.clamp(0.0, 1.0));
            flat.extend(denormalise(&b, &u));
            ys.push(u);
        }
        let mut cost = vec![0.0; r.lambda];
        eval.batch(&flat, &mut cost);
        let mut order: Vec<usize> = (0..r.lambda).collect();
        order.sort_by(|&a, &c| cost[a].total_cmp(&cost[c]).then(a.cmp(&c)));
        self.last_mean_cost = cost.iter().sum::<f64>() / cost.len() as f64;
        let top = order[0];
        if cost[top] < self.best_cost {
            self.best_cost = cost[top];
            self.best_x = flat[top * n..(top + 1) * n].to_vec();
        }
        r.generation += 1;
        if cost[top] < r.best {
            r.best = cost[top];
            r.best_generation = r.generation;
        }
        // Update (the tutorial's equations, with the projected points).
        let old = r.mean.clone();
        let mut mean = DVector::zeros(n);
        for (w, &i) in r.weights.iter().zip(&order[..r.mu]) {
            mean += *w * &ys[i];
        }
        let y_w = (&mean - &old) / r.sigma;
        let inv_sqrt =
            &r.b * DMatrix::from_diagonal(&r.d.map(|v| 1.0 / v.max(1e-300))) * r.b.transpose();
        r.p_sigma = (1.0 - r.c_sigma) * &r.p_sigma
            + (r.c_sigma * (2.0 - r.c_sigma) * r.mu_eff).sqrt() * (&inv_sqrt * &y_w);
        let ps_norm = r.p_sigma.norm();
        let h_sigma = ps_norm / (1.0 - (1.0 - r.c_sigma).powi(2 * r.generation as i32)).sqrt()
            < (1.4 + 2.0 / (n as f64 + 1.0)) * r.chi_n;
        let h = if h_sigma { 1.0 } else { 0.0 };
        r.p_c = (1.0 - r.c_c) * &r.p_c + h * (r.c_c * (2.0 - r.c_c) * r.mu_eff).sqrt() * &y_w;
        let mut rank_mu = DMatrix::zeros(n, n);
        for (w, &i) in r.weights.iter().zip(&order[..r.mu]) {
            let yi = (&ys[i] - &old) / r.sigma;
            rank_mu += *w * &yi * yi.transpose();
        }
        let delta = (1.0 - h) * r.c_c * (2.0 - r.c_c);
        r.c = (1.0 - r.c_1 - r.c_mu) * &r.c
            + r.c_1 * (&r.p_c * r.p_c.transpose() + delta * &r.c)
            + r.c_mu * rank_mu;
        r.sigma *= ((r.c_sigma / r.d_sigma) * (ps_norm / r.chi_n - 1.0)).exp();
        r.mean = mean;
        // C = B D^2 B^T, kept symmetric.
        let sym = (&r.c + r.c.transpose()) * 0.5;
        let eig = SymmetricEigen::new(sym.clone());
        r.c = sym;
        let min_ev = eig.eigenvalues.min();
        let max_ev = eig.eigenvalues.max();
        let broken = !min_ev.is_finite() || !max_ev.is_finite() || min_ev <= 0.0;
        if !broken {
            r.b = eig.eigenvectors;
            r.d = eig.eigenvalues.map(f64::sqrt);
        }
        let window = 10 + (30 * n).div_ceil(r.lambda);
        r.recent.push(cost[top]);
        if r.recent.len() > window {
            r.recent.remove(0);
        }
        // TolFun: the generation bests of the window and this generation's costs all lie
        // within 1e-12.
        let spread = |v: &mut dyn Iterator<Item = f64>| {
            let (lo, hi) = v.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), c| {
                (a.min(c), b.max(c))
            });
            hi - lo
        };
        let flat_costs = r.recent.len() == window
            && spread(&mut r.recent.iter().copied()) < 1e-12
            && spread(&mut cost.iter().copied()) < 1e-12;
        let stalled = r.generation - r.best_generation > window || flat_costs;
        let tiny = r.sigma * r.d.max() < 1e-12;
        let ill = broken || max_ev / min_ev.max(f64::MIN_POSITIVE) > 1e14;
        if stalled || tiny || ill || !r.sigma.is_finite() {
            self.restarts += 1;
            let mean = if self.spec.restart_at_best {
                normalise(&b, &self.best_x)
            } else {
                DVector::from_fn(n, |_, _| rng.gen::<f64>())
            };
            self.run = Some(Run::new(n, self.lambda(n), mean, self.spec.sigma0));
        } else {
            self.run = Some(r);
        }
    }

    fn best(&self) -> (&[f64], f64) {
        (&self.best_x, self.best_cost)
    }

    fn rescore(&mut self, rescore: &dyn Fn(f64) -> f64) {
        self.best_cost = rescore(self.best_cost);
        if let Some(r) = &mut self.run {
            r.best = rescore(r.best);
            for c in &mut r.recent {
                *c = rescore(*c);
            }
        }
    }

    fn mean_cost(&self) -> f64 {
        self.last_mean_cost
    }

    fn step_evaluations(&self) -> Option<u64> {
        self.run.as_ref().map(|r| r.lambda as u64)
    }
}

fn normalise(b: &super::Bounds, x: &[f64]) -> DVector<f64> {
    DVector::from_fn(b.dim(), |i, _| {
        let r = b.range(i);
        if r > 0.0 {
            (x[i] - b.lo()[i]) / r
        } else {
            0.0
        }
    })
}

fn denormalise(b: &super::Bounds, u: &DVector<f64>) -> Vec<f64> {
    (0..b.dim())
        .map(|i| b.clamp(i, b.lo()[i] + u[i] * b.range(i)))
        .collect()
}
