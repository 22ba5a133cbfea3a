//! The optimizer of SPSO (Phung and Ha, "Safety-enhanced UAV path planning with spherical
//! vector-based particle swarm optimization", Applied Soft Computing 107, 2021).
//!
//! SPSO's strength is its encoding: each path node is a spherical vector (length, elevation,
//! azimuth) relative to the previous node, with the angles kept near the start-goal
//! direction. That encoding lives in the planning problem (agripath's `Encoding::Spherical`), outside the
//! optimizer; the optimizer itself is a global-best PSO with the SPSO code's settings.

use super::{Evaluator, Optimizer, Rng, Swarm};

/// Initial inertia of the SPSO code.
pub const SPSO_W0: f64 = 1.0;
/// Inertia damping per iteration.
pub const SPSO_W_DAMP: f64 = 0.98;
/// Cognitive and social weights.
pub const SPSO_C: f64 = 1.5;
/// Velocity limit as a fraction of each variable's range.
pub const SPSO_VELOCITY_LIMIT: f64 = 0.5;

/// SPSO's parameters: only the swarm size; the rest are the SPSO code's constants above.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpsoParams {
    /// Swarm size.
    pub particles: usize,
}

/// Global-best PSO with inertia `1.0 x 0.98^k`, `c1 = c2 = 1.5` and velocity limit 0.5 of
/// the range, the settings of the SPSO authors' code; swarm size from `spec.particles`.
#[derive(Debug, Clone)]
pub struct Spso {
    particles: usize,
    swarm: Swarm,
}

impl Spso {
    /// An SPSO optimizer with `spec.particles` particles.
    pub fn new(spec: SpsoParams) -> Self {
        Self {
            particles: spec.particles,
            swarm: Swarm::default(),
        }
    }
}

impl Optimizer for Spso {
    fn name(&self) -> &'static str {
        "spso"
    }

    fn init(&mut self, eval: &mut Evaluator<'_>, rng: &mut Rng, initial: &[Vec<f64>]) {
        self.swarm = Swarm::init(self.particles, SPSO_VELOCITY_LIMIT, eval, rng, initial);
    }

    fn step(&mut self, k: usize, _k_max: usize, eval: &mut Evaluator<'_>, rng: &mut Rng) {
        let w = SPSO_W0 * SPSO_W_DAMP.powi(k as i32 - 1);
        let b = eval.bounds().clone();
        for p in 0..self.swarm.n {
            self.swarm.move_particle(p, w, SPSO_C, SPSO_C, &b, rng);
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
