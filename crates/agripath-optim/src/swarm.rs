//! State shared by the PSO variants: positions, velocities, personal and global bests.

use crate::{place_initial, Bounds, Evaluator, Rng};

/// State shared by the PSO variants: positions, velocities, personal and global bests.
#[derive(Debug, Clone, Default)]
pub(crate) struct Swarm {
    pub dim: usize,
    pub n: usize,
    pub x: Vec<f64>,
    pub v: Vec<f64>,
    pub cost: Vec<f64>,
    pub pbest: Vec<f64>,
    pub pbest_cost: Vec<f64>,
    pub gbest: Vec<f64>,
    pub gbest_cost: f64,
    /// Velocity limit of each variable.
    pub vmax: Vec<f64>,
}

impl Swarm {
    /// Uniform random positions in the box, velocities uniform in `[-vmax, vmax]`; the
    /// first particles then moved to the `initial` points (see [`Optimizer::init`]).
    pub fn init(
        n: usize,
        velocity_limit: f64,
        eval: &mut Evaluator<'_>,
        rng: &mut Rng,
        initial: &[Vec<f64>],
    ) -> Self {
        use rand::Rng as _;
        let b = eval.bounds().clone();
        let dim = b.dim();
        let vmax: Vec<f64> = (0..dim).map(|i| velocity_limit * b.range(i)).collect();
        let mut x = vec![0.0; n * dim];
        let mut v = vec![0.0; n * dim];
        for p in 0..n {
            for i in 0..dim {
                x[p * dim + i] = b.lo()[i] + rng.gen::<f64>() * b.range(i);
                v[p * dim + i] = (2.0 * rng.gen::<f64>() - 1.0) * vmax[i];
            }
        }
        place_initial(&mut x, &b, initial);
        let mut cost = vec![0.0; n];
        eval.batch(&x, &mut cost);
        let mut s = Self {
            dim,
            n,
            pbest: x.clone(),
            pbest_cost: cost.clone(),
            x,
            v,
            cost,
            gbest: vec![0.0; dim],
            gbest_cost: f64::INFINITY,
            vmax,
        };
        s.update_global();
        s
    }

    /// Eq. 10-11 for particle `p` with inertia `w`, velocity clamping, and positions kept in
    /// the box (a variable that hits a bound stops there and loses its velocity).
    pub fn move_particle(&mut self, p: usize, w: f64, c1: f64, c2: f64, b: &Bounds, rng: &mut Rng) {
        use rand::Rng as _;
        let d = self.dim;
        for i in 0..d {
            let j = p * d + i;
            let r1: f64 = rng.gen();
            let r2: f64 = rng.gen();
            let mut v = w * self.v[j]
                + c1 * r1 * (self.pbest[j] - self.x[j])
                + c2 * r2 * (self.gbest[i] - self.x[j]);
            v = v.clamp(-self.vmax[i], self.vmax[i]);
            let mut x = self.x[j] + v;
            if x < b.lo()[i] || x > b.hi()[i] {
                x = b.clamp(i, x);
                v = 0.0;
            }
            self.v[j] = v;
            self.x[j] = x;
        }
    }

    /// Evaluates all current positions and updates personal bests. Returns whether any
    /// personal best improved.
    pub fn evaluate(&mut self, eval: &mut Evaluator<'_>) {
        eval.batch(&self.x, &mut self.cost);
        let d = self.dim;
        for p in 0..self.n {
            if self.cost[p] < self.pbest_cost[p] {
                self.pbest_cost[p] = self.cost[p];
                self.pbest[p * d..(p + 1) * d].copy_from_slice(&self.x[p * d..(p + 1) * d]);
            }
        }
        self.update_global();
    }

    /// Takes the best personal best as global best if it improves on it.
    pub fn update_global(&mut self) {
        let d = self.dim;
        for p in 0..self.n {
            if self.pbest_cost[p] < self.gbest_cost {
                self.gbest_cost = self.pbest_cost[p];
                self.gbest.copy_from_slice(&self.pbest[p * d..(p + 1) * d]);
            }
        }
    }

    /// Maps every held cost through `f` and picks the global best again.
    pub fn rescore(&mut self, f: &dyn Fn(f64) -> f64) {
        for c in self.cost.iter_mut().chain(self.pbest_cost.iter_mut()) {
            *c = f(*c);
        }
        self.gbest_cost = f(self.gbest_cost);
        self.update_global();
    }

    pub fn mean_cost(&self) -> f64 {
        self.cost.iter().sum::<f64>() / self.n as f64
    }
}
