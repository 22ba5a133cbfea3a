//! L-SHADE (Tanabe and Fukunaga, CEC 2014): SHADE's success-history parameter adaptation
//! with DE/current-to-pbest/1/bin, an external archive, and linear population size
//! reduction from `18 D` members to 4 over the evaluation budget. The published settings
//! are the defaults: 6 memory slots, archive rate 2.6, p = 0.11.

use rand::Rng as _;

use super::jade::{cauchy_positive, normal_clipped, Population};
use super::{Evaluator, Optimizer, Rng};

/// L-SHADE's parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LShadeParams {
    /// The decision vector's length the initial population is sized for (the problem's is
    /// used when it differs).
    pub dim: usize,
    /// Initial population per dimension (18).
    pub size_per_dim: f64,
    /// Smallest population (4).
    pub min_size: usize,
    /// Memory slots H (6).
    pub memory: usize,
    /// Archive size over the population size (2.6).
    pub archive_rate: f64,
    /// Share p of the population that `pbest` is drawn from (0.11).
    pub p: f64,
}

impl LShadeParams {
    /// The published settings for decision vectors of length `dim`.
    pub fn published(dim: usize) -> Self {
        Self {
            dim,
            size_per_dim: 18.0,
            min_size: 4,
            memory: 6,
            archive_rate: 2.6,
            p: 0.11,
        }
    }

    /// Initial population for decision vectors of length `dim`.
    pub fn initial_size(&self, dim: usize) -> usize {
        ((self.size_per_dim * dim as f64).round() as usize).max(self.min_size.max(4))
    }
}

/// A memory slot that holds the "terminal" value of CR (all successful CRs were 0).
const TERMINAL: f64 = -1.0;

/// L-SHADE; see the module documentation. Without an evaluation budget the population
/// shrinks over the iterations instead.
#[derive(Debug, Clone)]
pub struct LShade {
    spec: LShadeParams,
    pop: Population,
    m_cr: Vec<f64>,
    m_f: Vec<f64>,
    slot: usize,
    initial: usize,
}

impl LShade {
    /// An L-SHADE with `spec`.
    pub fn new(spec: LShadeParams) -> Self {
        Self {
            spec,
            pop: Population::default(),
            m_cr: Vec::new(),
            m_f: Vec::new(),
            slot: 0,
            initial: 0,
        }
    }
}

impl Optimizer for LShade {
    fn name(&self) -> &'static str {
        "lshade"
    }

    /// The initial population is `18 D`, or half the budget when that is less (so that a
    /// small budget still leaves room for generations).
    fn init(&mut self, eval: &mut Evaluator<'_>, rng: &mut Rng, initial: &[Vec<f64>]) {
        let mut n = self.spec.initial_size(eval.bounds().dim());
        if let Some(m) = eval.budget() {
            n = n.min((m / 2) as usize).max(self.spec.min_size.max(4));
        }
        self.initial = n;
        self.pop = Population::init(n, eval, rng, initial);
        let h = self.spec.memory.max(1);
        self.m_cr = vec![0.5; h];
        self.m_f = vec![0.5; h];
        self.slot = 0;
    }

    fn step(&mut self, k: usize, k_max: usize, eval: &mut Evaluator<'_>, rng: &mut Rng) {
        let n = self.pop.size();
        let h = self.m_cr.len();
        let (mut cr, mut f) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for _ in 0..n {
            let r = rng.gen_range(0..h);
            cr.push(if self.m_cr[r] == TERMINAL {
                0.0
            } else {
                normal_clipped(self.m_cr[r], rng)
            });
            f.push(cauchy_positive(self.m_f[r], rng));
        }
        let top = ((self.spec.p * n as f64).round() as usize).max(2);
        let archive_max = (self.spec.archive_rate * n as f64).round() as usize;
        let success = self.pop.generation(
            &cr,
            &f,
            top,
            archive_max,
            super::jade::Rules::Lshade,
            eval,
            rng,
        );
        if !success.is_empty() {
            let total: f64 = success.iter().map(|s| s.gain).sum();
            let w = |s: &super::jade::Success| {
                if total > 0.0 {
                    s.gain / total
                } else {
                    1.0 / success.len() as f64
                }
            };
            let lehmer = |v: &dyn Fn(&super::jade::Success) -> f64| {
                let num: f64 = success.iter().map(|s| w(s) * v(s) * v(s)).sum();
                let den: f64 = success.iter().map(|s| w(s) * v(s)).sum();
                if den > 0.0 {
                    num / den
                } else {
                    0.0
                }
            };
            let max_cr = success.iter().map(|s| s.cr).fold(0.0, f64::max);
            self.m_cr[self.slot] = if self.m_cr[self.slot] == TERMINAL || max_cr == 0.0 {
                TERMINAL
            } else {
                lehmer(&|s| s.cr)
            };
            self.m_f[self.slot] = lehmer(&|s| s.f);
            self.slot = (self.slot + 1) % h;
        }
        // Linear population size reduction over the budget (or the iterations).
        let progress = match eval.budget() {
            Some(m) if m > 0 => eval.evaluations() as f64 / m as f64,
            _ => k as f64 / k_max.max(1) as f64,
        };
        let min = self.spec.min_size.max(4) as f64;
        let next = (self.initial as f64 + (min - self.initial as f64) * progress.min(1.0))
            .round()
            .max(min) as usize;
        if next < self.pop.size() {
            self.pop.shrink(next);
            let archive_max = (self.spec.archive_rate * next as f64).round() as usize;
            self.pop.trim_archive(archive_max, rng);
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

    fn step_evaluations(&self) -> Option<u64> {
        Some(self.pop.size() as u64)
    }
}
