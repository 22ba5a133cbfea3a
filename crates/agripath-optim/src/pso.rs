//! Standard PSO, paper eq. 10-12.

use super::{Evaluator, Optimizer, Rng, Swarm};

/// PSO's parameters (Table 1 of the paper gives the defaults, `PlannerSpec` the keys).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PsoParams {
    /// Swarm size m.
    pub particles: usize,
    /// Largest inertia weight.
    pub w_max: f64,
    /// Smallest inertia weight.
    pub w_min: f64,
    /// Cognitive weight c1.
    pub c1: f64,
    /// Social weight c2.
    pub c2: f64,
    /// Velocity limit as a fraction of each variable's range.
    pub velocity_limit: f64,
}

impl Default for PsoParams {
    /// Table 1 of the paper: 100 particles, inertia 1.1 down to 0.4, `c1 = 2.2`,
    /// `c2 = 1.8`, velocities at most 0.2 of each variable's range.
    fn default() -> Self {
        Self {
            particles: 100,
            w_max: 1.1,
            w_min: 0.4,
            c1: 2.2,
            c2: 1.8,
            velocity_limit: 0.2,
        }
    }
}

/// Global-best PSO with inertia decreasing linearly from `w_max` to `w_min` (eq. 12),
/// velocity clamping and positions kept in the box.
#[derive(Debug, Clone)]
pub struct Pso {
    particles: usize,
    w_max: f64,
    w_min: f64,
    c1: f64,
    c2: f64,
    velocity_limit: f64,
    swarm: Swarm,
}

impl Pso {
    /// A PSO with the swarm size, weights and velocity limit of `spec`.
    pub fn new(spec: PsoParams) -> Self {
        Self {
            particles: spec.particles,
            w_max: spec.w_max,
            w_min: spec.w_min,
            c1: spec.c1,
            c2: spec.c2,
            velocity_limit: spec.velocity_limit,
            swarm: Swarm::default(),
        }
    }
}

impl Optimizer for Pso {
    fn name(&self) -> &'static str {
        "pso"
    }

    fn init(&mut self, eval: &mut Evaluator<'_>, rng: &mut Rng, initial: &[Vec<f64>]) {
        self.swarm = Swarm::init(self.particles, self.velocity_limit, eval, rng, initial);
    }

    fn step(&mut self, k: usize, k_max: usize, eval: &mut Evaluator<'_>, rng: &mut Rng) {
        // Eq. 12 with k counted from 0 at the first move: w_max first, w_min at k_max.
        let frac = if k_max > 1 {
            (k - 1) as f64 / (k_max - 1) as f64
        } else {
            1.0
        };
        let w = self.w_max - (self.w_max - self.w_min) * frac;
        let b = eval.bounds().clone();
        for p in 0..self.swarm.n {
            self.swarm.move_particle(p, w, self.c1, self.c2, &b, rng);
        }
        self.swarm.evaluate(eval);
    }

    fn best(&self) -> (&[f64], f64) {
        (&self.swarm.gbest, self.swarm.gbest_cost)
    }

    fn rescore(&mut self, rescore: &dyn Fn(f64) -> f64) {
        self.swarm.rescore(rescore);
    }

    fn mean_cost(&self) -> f64 {
        self.swarm.mean_cost()
    }
}
