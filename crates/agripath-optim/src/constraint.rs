//! Constraint handling: how an optimizer that sees one number treats a problem with rules.
//!
//! A [`Constrained`] problem gives, for each point, a cost and a violation degree (0 where
//! every rule holds). [`Handled`] turns the pair into the one number the optimizers
//! minimise, by one of three [`Constraints`] methods:
//!
//! - **penalty**: the problem's cost as it is (where the problem's cost already carries its
//!   own penalties, as agripath's flight model does, this is the model's one number);
//! - **feasibility**: Deb's rules (Deb 2000): a feasible point beats an infeasible one,
//!   feasible points compare by cost, infeasible ones by violation degree ([`rank`]);
//! - **epsilon**: the ε-constrained method (Takahama and Sakai): points whose violation is
//!   within the level ε compare by cost, others by violation; ε starts at the violation of
//!   the `θ = 0.2 N`-th least violating member of the initial population and falls as
//!   `ε(0) (1 - t / T_c)^cp` to 0 at `T_c` = 20 % of the run (its iterations, or its
//!   evaluation budget for a method that plans by the budget), with `cp` such that ε reaches
//!   1e-5 at `0.95 T_c` (and at least 3): the εDEag schedule (Takahama and Sakai 2010).
//!
//! The run loop ([`crate::run_warm`]) tells the objective how far the run has gone after
//! every step ([`Objective::advance`]); when ε has moved, each optimizer re-scores the costs
//! it holds ([`crate::Optimizer::rescore`]), so that a point admitted under an older, wider
//! level is not kept ahead of better ones under the new level.

use std::collections::HashMap;
use std::sync::atomic::{AtomicU64, Ordering::Relaxed};
use std::sync::Mutex;

use serde::{Deserialize, Serialize};

use crate::{finite_cost, Bounds, Objective};

/// A problem with rules: a cost and a violation degree for every point of the box.
pub trait Constrained: Sync {
    /// The box.
    fn bounds(&self) -> &Bounds;
    /// The cost of `x` and how far it breaks the problem's rules: 0 when it breaks none,
    /// more the further it is from doing so.
    fn graded(&self, x: &[f64]) -> (f64, f64);
}

/// How the optimizers treat a problem's rules.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Constraints {
    /// The problem's cost as one number (its own penalties included).
    Penalty,
    /// Deb's feasibility rules.
    Feasibility,
    /// The ε-constrained method with the εDEag level schedule: the default, chosen by
    /// measurement (docs/results.md, "Constraint handling").
    #[default]
    Epsilon,
}

impl Constraints {
    /// Every method, in a stable order.
    pub const ALL: [Constraints; 3] = [
        Constraints::Penalty,
        Constraints::Feasibility,
        Constraints::Epsilon,
    ];

    /// The name used in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Constraints::Penalty => "penalty",
            Constraints::Feasibility => "feasibility",
            Constraints::Epsilon => "epsilon",
        }
    }
}

impl std::fmt::Display for Constraints {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Scores of infeasible points start here in [`rank`]; feasible points' costs are kept
/// below half of it.
pub const RANK_BASE: f64 = 1e9;

/// Deb's rules as one number: a feasible point's `cost` (kept below half of [`RANK_BASE`]),
/// an infeasible one's `RANK_BASE + violation`. Lower is better.
pub fn rank(cost: f64, violation: f64) -> f64 {
    if violation > 0.0 {
        RANK_BASE + violation
    } else {
        cost.min(0.5 * RANK_BASE)
    }
}

/// Share of the population whose violation sets the first ε level (θ = 0.2 N).
pub const EPSILON_THETA: f64 = 0.2;
/// Share of the run after which ε is 0 (T_c = 0.2 T_max).
pub const EPSILON_CONTROL: f64 = 0.2;
/// Least exponent of the ε schedule.
pub const EPSILON_CP_MIN: f64 = 3.0;

/// The ε level's state.
#[derive(Debug, Default)]
struct Level {
    /// Violations of the points scored before the first `advance` (the initial population).
    first: Vec<f64>,
    /// ε(0) and the exponent, once the initial population is known.
    schedule: Option<(f64, f64)>,
    /// The current level.
    epsilon: f64,
    /// Steps so far (stamps of `relaxed`).
    generation: u64,
    /// Points admitted under the level although infeasible: their score's bits, violation
    /// and the generation they were last scored or re-scored in.
    relaxed: HashMap<u64, (f64, u64)>,
}

/// A [`Constrained`] problem as the one number of an [`Objective`], by a [`Constraints`]
/// method. It remembers the problem's cost of the best point it has scored under Deb's
/// rules (whatever the method), so that a run's history can be told in the problem's units.
pub struct Handled<'a> {
    problem: &'a dyn Constrained,
    method: Constraints,
    level: Mutex<Level>,
    /// The bits of the current ε level: infinite (every point admitted) until the initial
    /// population is known.
    epsilon_bits: AtomicU64,
    /// Deb rank, cost and decision vector of the best point scored so far.
    best: Mutex<(f64, f64, Vec<f64>)>,
    /// The bits of that rank (ranks are never negative, so their bits order as they do),
    /// read without the lock: only a point at least as good takes it.
    best_rank: AtomicU64,
}

fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    match m.lock() {
        Ok(g) => g,
        Err(poisoned) => poisoned.into_inner(),
    }
}

impl<'a> Handled<'a> {
    /// `problem` under `method`.
    pub fn new(problem: &'a dyn Constrained, method: Constraints) -> Self {
        Self {
            problem,
            method,
            level: Mutex::new(Level::default()),
            epsilon_bits: AtomicU64::new(f64::INFINITY.to_bits()),
            best: Mutex::new((f64::INFINITY, f64::INFINITY, Vec::new())),
            best_rank: AtomicU64::new(f64::INFINITY.to_bits()),
        }
    }

    /// The problem's cost of the best point scored so far by Deb's rules.
    pub fn best_cost(&self) -> f64 {
        lock(&self.best).1
    }

    /// The best point scored so far by Deb's rules (under `epsilon`, possibly one the
    /// optimizer no longer holds); `None` before the first.
    pub fn best_x(&self) -> Option<Vec<f64>> {
        let b = lock(&self.best);
        (!b.2.is_empty()).then(|| b.2.clone())
    }

    /// Whether the best point scored so far breaks no rule.
    pub fn best_feasible(&self) -> bool {
        lock(&self.best).0 < RANK_BASE
    }

    /// The current ε level (0 under the other methods).
    pub fn epsilon(&self) -> f64 {
        lock(&self.level).epsilon
    }

    fn remember(&self, x: &[f64], c: f64, v: f64) {
        let r = rank(c, v);
        if r.to_bits() <= self.best_rank.load(Relaxed) {
            let mut b = lock(&self.best);
            // Ties by the problem's cost, so that the result does not depend on the order
            // in which parallel evaluations arrive.
            if r < b.0 || (r == b.0 && c < b.1) {
                b.0 = r;
                b.1 = c;
                b.2.clear();
                b.2.extend_from_slice(x);
                self.best_rank.store(r.to_bits(), Relaxed);
            }
        }
    }
}

impl Objective for Handled<'_> {
    fn bounds(&self) -> &Bounds {
        self.problem.bounds()
    }

    fn cost(&self, x: &[f64]) -> f64 {
        let (c, v) = self.problem.graded(x);
        let c = finite_cost(c);
        let v = if v.is_finite() { v.max(0.0) } else { 1e300 };
        self.remember(x, c, v);
        match self.method {
            Constraints::Penalty => c,
            Constraints::Feasibility => rank(c, v),
            Constraints::Epsilon => {
                // The level is read without the lock (it moves only between steps); the
                // lock is taken to note the initial population's violations and a point
                // admitted although infeasible.
                let epsilon = f64::from_bits(self.epsilon_bits.load(Relaxed));
                if v > epsilon {
                    return RANK_BASE + v;
                }
                let s = c.min(0.5 * RANK_BASE);
                if v > 0.0 || epsilon == f64::INFINITY {
                    let mut level = lock(&self.level);
                    if level.schedule.is_none() {
                        level.first.push(v);
                    }
                    if v > 0.0 {
                        let g = level.generation;
                        level.relaxed.insert(s.to_bits(), (v, g));
                    }
                }
                s
            }
        }
    }

    fn advance(&self, done: f64) -> bool {
        if self.method != Constraints::Epsilon {
            return false;
        }
        let mut guard = lock(&self.level);
        let level = &mut *guard;
        let first = &mut level.first;
        let (e0, cp) = *level.schedule.get_or_insert_with(|| {
            let mut first = std::mem::take(first);
            first.sort_by(f64::total_cmp);
            let theta = ((EPSILON_THETA * first.len() as f64) as usize).min(first.len().max(1) - 1);
            let e0 = first.get(theta).copied().unwrap_or(0.0);
            let cp = if e0 > 0.0 {
                ((-5.0 - e0.log10()) / 0.05f64.log10()).max(EPSILON_CP_MIN)
            } else {
                EPSILON_CP_MIN
            };
            (e0, cp)
        });
        let before = if level.generation == 0 {
            f64::INFINITY
        } else {
            level.epsilon
        };
        let t = (done / EPSILON_CONTROL).clamp(0.0, 1.0);
        level.epsilon = if t < 1.0 {
            e0 * (1.0 - t).powf(cp)
        } else {
            0.0
        };
        self.epsilon_bits.store(level.epsilon.to_bits(), Relaxed);
        // Points neither scored nor re-scored in the last generation are held by no
        // optimizer any more.
        let g = level.generation;
        level.relaxed.retain(|_, (_, stamp)| *stamp >= g);
        level.generation += 1;
        level.epsilon != before
    }

    fn rescore(&self, score: f64) -> f64 {
        if self.method != Constraints::Epsilon {
            return score;
        }
        let mut level = lock(&self.level);
        let (epsilon, g) = (level.epsilon, level.generation);
        match level.relaxed.get_mut(&score.to_bits()) {
            Some((v, _)) if *v > epsilon => RANK_BASE + *v,
            Some((_, stamp)) => {
                *stamp = g;
                score
            }
            None => score,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Minimise x0 + x1 subject to x0 >= 0.8 (violation 0.8 - x0).
    struct Corner(Bounds);
    impl Constrained for Corner {
        fn bounds(&self) -> &Bounds {
            &self.0
        }
        fn graded(&self, x: &[f64]) -> (f64, f64) {
            (x[0] + x[1], (0.8 - x[0]).max(0.0))
        }
    }

    #[test]
    fn deb_rules_put_every_feasible_point_first() {
        assert!(rank(4e8, 0.0) < rank(0.0, 1e-12));
        assert!(rank(1.0, 0.5) < rank(0.0, 0.6));
        assert_eq!(rank(2.0, 0.0), 2.0);
    }

    #[test]
    fn the_epsilon_level_falls_to_zero_at_a_fifth_of_the_run() {
        let p = Corner(Bounds::new(vec![0.0; 2], vec![1.0; 2]));
        let h = Handled::new(&p, Constraints::Epsilon);
        // An initial population with violations 0.0 .. 0.8 (ten points).
        for i in 0..10 {
            h.cost(&[0.08 * i as f64, 0.0]);
        }
        assert!(h.advance(0.0));
        let e0 = h.epsilon();
        // θ = 0.2 N: the third least violation of 0.08, 0.16, ..., 0.8 .
        assert!((e0 - (0.8 - 0.08 * 7.0)).abs() < 1e-12, "{e0}");
        assert!(h.advance(0.1));
        let half = h.epsilon();
        assert!(half > 0.0 && half < e0);
        assert!(h.advance(0.19) && h.epsilon() < half);
        assert!(h.advance(0.2));
        assert_eq!(h.epsilon(), 0.0);
        assert!(!h.advance(0.5), "no change once at zero");
    }

    #[test]
    fn a_point_admitted_under_a_wider_level_is_re_scored_when_it_narrows() {
        let p = Corner(Bounds::new(vec![0.0; 2], vec![1.0; 2]));
        let h = Handled::new(&p, Constraints::Epsilon);
        for i in 0..10 {
            h.cost(&[0.08 * i as f64, 0.0]);
        }
        h.advance(0.0);
        // Violation 0.1 is within ε(0) = 0.24: scored by its cost.
        let s = h.cost(&[0.7, 0.0]);
        assert_eq!(s, 0.7);
        assert_eq!(h.rescore(s), 0.7);
        h.advance(0.2);
        // Now ε = 0: the same point is scored by its violation, behind every feasible one.
        let r = h.rescore(s);
        assert!((r - (RANK_BASE + 0.1)).abs() < 1e-3, "{r}");
        assert!(r > h.cost(&[1.0, 1.0]));
        // Deb's best is remembered whatever the level: the feasible (1, 1) of cost 2.
        assert_eq!(h.best_cost(), 2.0);
        assert!(h.best_feasible());
    }
}
