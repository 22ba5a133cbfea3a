//! CGPSO: PSO with adaptive inertia (eq. 13), Cauchy-Gaussian mutation of the best
//! (eq. 14-16) and stagnation detection with Gaussian local search (eq. 17).
//!
//! `docs/algorithms.md` records every reading of the paper made here.

use rand::Rng as _;
use rand_distr::{Distribution, StandardNormal};

use serde::{Deserialize, Serialize};

use super::{Evaluator, Optimizer, PsoParams, Rng, Swarm};

/// How the Cauchy-Gaussian mutation (eq. 14) perturbs the best position.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MutationMode {
    /// `u' = u + lambda1 C + lambda2 G` in the normalised box: the step does not depend on
    /// where the origin lies.
    Additive,
    /// `u' = u (1 + lambda1 C + lambda2 G)` in the normalised box, eq. 14 as printed.
    Multiplicative,
}

/// Which position eq. 14-16 mutate (docs/algorithms.md, "the two readings of Step 3").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MutationTarget {
    /// The global best, once per iteration, kept only if cheaper (one evaluation).
    GlobalBest,
    /// Every particle's personal best, the particle moved to its mutant (keeping its
    /// velocity) and evaluated with the swarm (one evaluation per particle); the mutant
    /// becomes the personal best when cheaper.
    EachParticle,
}

/// CGPSO's parameters: PSO's, and those of eq. 13-17.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CgpsoParams {
    /// Swarm size, inertia bounds, c1, c2 and the velocity limit.
    pub pso: PsoParams,
    /// Initial inertia weight (the first iteration).
    pub w0: f64,
    /// Stagnation threshold alpha (eq. 17).
    pub alpha: f64,
    /// Generations n of eq. 17.
    pub stagnation_window: usize,
    /// Scale sigma of the Cauchy and Gaussian mutation draws, in normalised units.
    pub mutation_sigma: f64,
    /// How the mutation is applied.
    pub mutation: MutationMode,
    /// Which position the mutation perturbs.
    pub mutation_target: MutationTarget,
    /// Scale of the Gaussian local-search step of stagnant particles, normalised units.
    pub local_search_sigma: f64,
}

impl Default for CgpsoParams {
    /// The paper's: PSO's defaults, `w0 = 1`, `alpha = 1e-4` over 5 generations, mutation
    /// scale 0.1 added to the global best, local-search scale 0.02.
    fn default() -> Self {
        Self {
            pso: PsoParams::default(),
            w0: 1.0,
            alpha: 1e-4,
            stagnation_window: 5,
            mutation_sigma: 0.1,
            mutation: MutationMode::Additive,
            mutation_target: MutationTarget::GlobalBest,
            local_search_sigma: 0.02,
        }
    }
}

/// The improved PSO of the paper.
#[derive(Debug, Clone)]
pub struct Cgpso {
    spec: CgpsoParams,
    swarm: Swarm,
    /// Personal-best cost of each particle over the last `stagnation_window + 1` iterations,
    /// oldest first; cleared when the particle takes a local-search step.
    history: Vec<Vec<f64>>,
    /// Scratch for the mutant.
    mutant: Vec<f64>,
    /// Particles that took a local-search step in the last iteration.
    local_steps: u64,
    /// Mutations accepted so far.
    accepted_mutations: u64,
}

impl Cgpso {
    /// A CGPSO with the settings of `spec`.
    pub fn new(spec: CgpsoParams) -> Self {
        Self {
            spec,
            swarm: Swarm::default(),
            history: Vec::new(),
            mutant: Vec::new(),
            local_steps: 0,
            accepted_mutations: 0,
        }
    }

    /// Mutations of the best accepted so far.
    pub fn accepted_mutations(&self) -> u64 {
        self.accepted_mutations
    }

    /// Eq. 13 as intended for minimisation: `w_min + (w_max - w_min)(f - f_min)/(f_avg -
    /// f_min)` for `f <= f_avg`, else `w_max`; `w0` when all costs are equal.
    fn inertia(&self, f: f64, f_min: f64, f_avg: f64) -> f64 {
        let s = &self.spec;
        if f > f_avg {
            return s.pso.w_max;
        }
        let spread = f_avg - f_min;
        if spread <= f64::EPSILON * f_avg.abs().max(1.0) {
            return s.w0;
        }
        s.pso.w_min + (s.pso.w_max - s.pso.w_min) * (f - f_min) / spread
    }

    /// Eq. 17 on particle `p`'s personal-best history.
    fn stagnant(&self, p: usize) -> bool {
        let h = &self.history[p];
        let n = self.spec.stagnation_window;
        if h.len() <= n {
            return false;
        }
        let now = h[h.len() - 1];
        let then = h[h.len() - 1 - n];
        let scale = now.abs().max(f64::MIN_POSITIVE);
        ((now - then) / scale).abs() <= self.spec.alpha
    }
}

impl Optimizer for Cgpso {
    fn name(&self) -> &'static str {
        "cgpso"
    }

    fn init(&mut self, eval: &mut Evaluator<'_>, rng: &mut Rng, initial: &[Vec<f64>]) {
        self.swarm = Swarm::init(
            self.spec.pso.particles,
            self.spec.pso.velocity_limit,
            eval,
            rng,
            initial,
        );
        self.history = self.swarm.pbest_cost.iter().map(|&c| vec![c]).collect();
        self.mutant = vec![0.0; self.swarm.dim];
    }

    fn step(&mut self, k: usize, k_max: usize, eval: &mut Evaluator<'_>, rng: &mut Rng) {
        let b = eval.bounds().clone();
        let d = self.swarm.dim;
        let s = self.spec;
        // Eq. 13: per-particle inertia from the current costs (w0 on the first move).
        let f_min = self
            .swarm
            .cost
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        let f_avg = self.swarm.mean_cost();
        self.local_steps = 0;
        for p in 0..self.swarm.n {
            if self.stagnant(p) {
                // Eq. 17 fired: a Gaussian local-search step around the personal best
                // replaces this particle's velocity move for this iteration.
                for i in 0..d {
                    let j = p * d + i;
                    let z: f64 = StandardNormal.sample(rng);
                    let step = s.local_search_sigma * z * b.range(i);
                    self.swarm.x[j] = b.clamp(i, self.swarm.pbest[j] + step);
                    self.swarm.v[j] = 0.0;
                }
                self.history[p].clear();
                self.local_steps += 1;
            } else {
                let w = if k == 1 {
                    s.w0
                } else {
                    self.inertia(self.swarm.cost[p], f_min, f_avg)
                };
                self.swarm.move_particle(p, w, s.pso.c1, s.pso.c2, &b, rng);
            }
        }
        self.swarm.evaluate(eval);
        for p in 0..self.swarm.n {
            let h = &mut self.history[p];
            h.push(self.swarm.pbest_cost[p]);
            if h.len() > s.stagnation_window + 1 {
                h.remove(0);
            }
        }

        // Eq. 14-16: Cauchy-Gaussian mutation, lambda1 = 1 - (k/k_max)^2, lambda2 = (k/k_max)^2.
        let kk = (k as f64 / k_max as f64).powi(2);
        let (l1, l2) = (1.0 - kk, kk);
        match s.mutation_target {
            MutationTarget::GlobalBest => {
                let gbest = self.swarm.gbest.clone();
                mutate(&gbest, &mut self.mutant, (l1, l2), &s, &b, rng);
                let c = eval.one(&self.mutant);
                if c < self.swarm.gbest_cost {
                    self.swarm.gbest_cost = c;
                    self.swarm.gbest.copy_from_slice(&self.mutant);
                    self.accepted_mutations += 1;
                }
            }
            MutationTarget::EachParticle => {
                for p in 0..self.swarm.n {
                    let pbest = self.swarm.pbest[p * d..(p + 1) * d].to_vec();
                    mutate(&pbest, &mut self.mutant, (l1, l2), &s, &b, rng);
                    self.swarm.x[p * d..(p + 1) * d].copy_from_slice(&self.mutant);
                }
                let before = self.swarm.pbest_cost.clone();
                self.swarm.evaluate(eval);
                for ((now, was), h) in self
                    .swarm
                    .pbest_cost
                    .iter()
                    .zip(&before)
                    .zip(&mut self.history)
                {
                    if now < was {
                        self.accepted_mutations += 1;
                    }
                    if let Some(last) = h.last_mut() {
                        *last = *now;
                    }
                }
            }
        }
    }

    fn best(&self) -> (&[f64], f64) {
        (&self.swarm.gbest, self.swarm.gbest_cost)
    }

    fn rescore(&mut self, rescore: &dyn Fn(f64) -> f64) {
        self.swarm.rescore(rescore);
        for c in self.history.iter_mut().flatten() {
            *c = rescore(*c);
        }
    }

    fn mean_cost(&self) -> f64 {
        self.swarm.mean_cost()
    }
}

/// Eq. 14-16 on `from` into `out`: in the normalised box, `u + lambda1 sigma C + lambda2
/// sigma G` (additive) or `u (1 + ...)` (multiplicative), per variable, clamped to the box.
fn mutate(
    from: &[f64],
    out: &mut [f64],
    (l1, l2): (f64, f64),
    s: &CgpsoParams,
    b: &super::Bounds,
    rng: &mut Rng,
) {
    for (i, (o, &x)) in out.iter_mut().zip(from).enumerate() {
        let range = b.range(i);
        let u = if range > 0.0 {
            (x - b.lo()[i]) / range
        } else {
            0.0
        };
        let cauchy = s.mutation_sigma * standard_cauchy(rng);
        let gauss: f64 = StandardNormal.sample(rng);
        let noise = l1 * cauchy + l2 * s.mutation_sigma * gauss;
        let u2 = match s.mutation {
            MutationMode::Additive => u + noise,
            MutationMode::Multiplicative => u * (1.0 + noise),
        };
        *o = b.clamp(i, b.lo()[i] + u2.clamp(0.0, 1.0) * range);
    }
}

/// A draw from the standard Cauchy distribution by inversion: `tan(pi (u - 1/2))`.
fn standard_cauchy(rng: &mut Rng) -> f64 {
    // u in (0, 1): never exactly 0, where the tangent would be infinite.
    let u: f64 = rng.gen_range(f64::EPSILON..1.0);
    (std::f64::consts::PI * (u - 0.5)).tan()
}
