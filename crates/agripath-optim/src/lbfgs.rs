//! L-BFGS (Nocedal and Wright, *Numerical Optimization*, 2nd ed., algorithm 7.4 and 7.5)
//! inside a box, for a cost with a gradient and a rule that a point may break: every step is
//! a backtracking (Armijo) line search along the two-loop direction, projected onto the box,
//! and a trial point that breaks the rule is refused like one that gains too little, so the
//! iterates never leave the set of points that keep it. Where even a steepest-descent step
//! finds no point, the search has stalled and stops.

use crate::Bounds;

/// Settings of [`lbfgs`].
#[derive(Debug, Clone, Copy)]
pub struct LbfgsParams {
    /// Curvature pairs kept.
    pub memory: usize,
    /// Armijo's sufficient-decrease constant.
    pub armijo: f64,
    /// Halvings of a step before the line search gives up.
    pub backtracks: usize,
    /// The first trust radius (how far a step may move any one variable), as a fraction of
    /// the box's mean range; it doubles after a step taken whole and shrinks to a cut one.
    pub first_step: f64,
    /// The search stops when an accepted step gains less than this fraction of the cost.
    pub gain: f64,
}

impl Default for LbfgsParams {
    fn default() -> Self {
        Self {
            memory: 8,
            armijo: 1e-4,
            backtracks: 24,
            first_step: 1e-3,
            gain: 1e-9,
        }
    }
}

/// Why [`lbfgs`] stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LbfgsStop {
    /// No trial point along the steepest descent gained enough and kept the rule.
    Stalled,
    /// An accepted step gained less than [`LbfgsParams::gain`].
    Converged,
    /// The evaluation budget is spent.
    Budget,
    /// The caller's clock ran out.
    TimeLimit,
}

/// What [`lbfgs`] found.
#[derive(Debug, Clone)]
pub struct LbfgsResult {
    /// The best point (the start when no step was accepted).
    pub x: Vec<f64>,
    /// Its cost.
    pub cost: f64,
    /// Accepted steps.
    pub iterations: u64,
    /// Trial points evaluated.
    pub evaluations: u64,
    /// Trial points that kept the rule, whose cost and gradient were taken.
    pub gradients: u64,
    /// Why it stopped.
    pub stop: LbfgsStop,
}

/// Minimises from `x0` (a point that keeps the rule, of cost and gradient `start`) within
/// `bounds`. `trial(x)` gives the cost of `x` and its gradient, or `None` where `x` breaks
/// the rule. At most `max_evaluations` trials; `out_of_time()` is asked before each step and
/// each trial point after the first.
pub fn lbfgs(
    bounds: &Bounds,
    x0: &[f64],
    start: (f64, Vec<f64>),
    params: LbfgsParams,
    max_evaluations: u64,
    mut trial: impl FnMut(&[f64]) -> Option<(f64, Vec<f64>)>,
    mut out_of_time: impl FnMut() -> bool,
) -> LbfgsResult {
    let n = x0.len();
    let (cost, mut g) = start;
    // `out.x` and `out.cost` are the current point: every accepted step gains.
    let mut out = LbfgsResult {
        x: x0.to_vec(),
        cost,
        iterations: 0,
        evaluations: 0,
        gradients: 0,
        stop: LbfgsStop::Stalled,
    };
    let mean_range = (0..n).map(|i| bounds.range(i)).sum::<f64>() / n.max(1) as f64;
    let mut search = Search {
        bounds,
        params,
        max_evaluations,
        mean_range,
        radius: params.first_step * mean_range,
    };
    let mut pairs: Pairs = std::collections::VecDeque::new();
    loop {
        if out_of_time() {
            out.stop = LbfgsStop::TimeLimit;
            break;
        }
        if !g.iter().all(|v| v.is_finite()) || g.iter().all(|&v| v == 0.0) {
            out.stop = LbfgsStop::Stalled;
            break;
        }
        let mut accepted = None;
        // The quasi-Newton direction, then (with the memory cleared) the steepest descent.
        for steepest in [false, true] {
            if steepest {
                if pairs.is_empty() {
                    // The direction tried was the steepest descent already.
                    break;
                }
                pairs.clear();
            }
            let d = direction(&g, &pairs);
            let slope: f64 = d.iter().zip(&g).map(|(a, b)| a * b).sum();
            if slope >= 0.0 {
                continue;
            }
            accepted = search.along(
                &d,
                &g,
                pairs.is_empty(),
                &mut out,
                &mut trial,
                &mut out_of_time,
            );
            if accepted.is_some() || matches!(out.stop, LbfgsStop::Budget | LbfgsStop::TimeLimit) {
                break;
            }
        }
        let Some((y, fy, gy)) = accepted else {
            if !matches!(out.stop, LbfgsStop::Budget | LbfgsStop::TimeLimit) {
                out.stop = LbfgsStop::Stalled;
            }
            break;
        };
        out.iterations += 1;
        let s: Vec<f64> = (0..n).map(|i| y[i] - out.x[i]).collect();
        let yk: Vec<f64> = (0..n).map(|i| gy[i] - g[i]).collect();
        let sy: f64 = s.iter().zip(&yk).map(|(a, b)| a * b).sum();
        if sy > 1e-12 * s.iter().map(|v| v * v).sum::<f64>().sqrt() {
            if pairs.len() == params.memory {
                pairs.pop_front();
            }
            pairs.push_back((s, yk, 1.0 / sy));
        }
        let gain = out.cost - fy;
        (out.x, out.cost, g) = (y, fy, gy);
        if gain <= params.gain * out.cost.abs() {
            out.stop = LbfgsStop::Converged;
            break;
        }
    }
    out
}

/// Curvature pairs `s`, `y` and `1 / s.y`, the oldest first.
type Pairs = std::collections::VecDeque<(Vec<f64>, Vec<f64>, f64)>;

/// The line search's settings and its trust radius, carried from step to step.
struct Search<'a> {
    bounds: &'a Bounds,
    params: LbfgsParams,
    max_evaluations: u64,
    mean_range: f64,
    radius: f64,
}

impl Search<'_> {
    /// Backtracking along `d` from the current point `out.x` (gradient `g`): the first
    /// trial point that keeps the rule and gains enough (Armijo, on the projected move),
    /// with its cost and gradient; `None` when none does within the halvings, the budget
    /// (`out.stop` says) or the clock. `unscaled`: `d` has no curvature behind it.
    fn along(
        &mut self,
        d: &[f64],
        g: &[f64],
        unscaled: bool,
        out: &mut LbfgsResult,
        trial: &mut impl FnMut(&[f64]) -> Option<(f64, Vec<f64>)>,
        out_of_time: &mut impl FnMut() -> bool,
    ) -> Option<(Vec<f64>, f64, Vec<f64>)> {
        let n = d.len();
        // The step moves no variable farther than the trust radius: at once the full
        // quasi-Newton step where that is shorter, a radius-long one without curvature
        // pairs (the direction has no scale then).
        let longest = d.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let mut alpha = if unscaled {
            self.radius / longest
        } else {
            (self.radius / longest).min(1.0)
        };
        for halvings in 0..self.params.backtracks {
            if out.evaluations >= self.max_evaluations {
                out.stop = LbfgsStop::Budget;
                return None;
            }
            // The clock between trial points too: a cut step may take many.
            if out.evaluations > 0 && out_of_time() {
                out.stop = LbfgsStop::TimeLimit;
                return None;
            }
            let x = &out.x;
            let y: Vec<f64> = (0..n)
                .map(|i| self.bounds.clamp(i, x[i] + alpha * d[i]))
                .collect();
            out.evaluations += 1;
            let moved: f64 = (0..n).map(|i| (y[i] - x[i]) * g[i]).sum();
            if let Some((fy, gy)) = trial(&y) {
                out.gradients += 1;
                if moved < 0.0 && fy <= out.cost + self.params.armijo * moved {
                    // A step taken whole widens the radius; a cut one sets it to what was
                    // taken.
                    let taken = alpha * longest;
                    self.radius = if halvings == 0 {
                        (2.0 * taken).min(self.mean_range)
                    } else {
                        taken
                    };
                    return Some((y, fy, gy));
                }
            }
            alpha *= 0.5;
        }
        None
    }
}

/// The two-loop recursion: `-H g` for the inverse Hessian estimate of `pairs` (`s`, `y`,
/// `1 / s.y`), scaled by `s.y / y.y` of the newest pair.
fn direction(g: &[f64], pairs: &Pairs) -> Vec<f64> {
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    let mut q: Vec<f64> = g.to_vec();
    let mut alphas = Vec::with_capacity(pairs.len());
    for (s, y, rho) in pairs.iter().rev() {
        let a = rho * dot(s, &q);
        for (qi, yi) in q.iter_mut().zip(y) {
            *qi -= a * yi;
        }
        alphas.push(a);
    }
    if let Some((s, y, _)) = pairs.back() {
        let gamma = dot(s, y) / dot(y, y);
        for qi in q.iter_mut() {
            *qi *= gamma;
        }
    }
    for ((s, y, rho), a) in pairs.iter().zip(alphas.iter().rev()) {
        let b = rho * dot(y, &q);
        for (qi, si) in q.iter_mut().zip(s) {
            *qi += (a - b) * si;
        }
    }
    q.iter().map(|v| -v).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rosenbrock's function in 4 dimensions, with no rule: L-BFGS reaches its minimum.
    #[test]
    fn minimises_rosenbrock() {
        let f = |x: &[f64]| -> f64 {
            (0..x.len() - 1)
                .map(|i| 100.0 * (x[i + 1] - x[i] * x[i]).powi(2) + (1.0 - x[i]).powi(2))
                .sum()
        };
        let grad = |x: &[f64]| -> Vec<f64> {
            let n = x.len();
            let mut g = vec![0.0; n];
            for i in 0..n - 1 {
                let a = x[i + 1] - x[i] * x[i];
                g[i] += -400.0 * x[i] * a - 2.0 * (1.0 - x[i]);
                g[i + 1] += 200.0 * a;
            }
            g
        };
        let b = Bounds::new(vec![-5.0; 4], vec![5.0; 4]);
        let x0 = vec![-1.2, 1.0, -1.2, 1.0];
        let p = LbfgsParams {
            gain: 1e-9,
            first_step: 0.01,
            ..LbfgsParams::default()
        };
        let r = lbfgs(
            &b,
            &x0,
            (f(&x0), grad(&x0)),
            p,
            20_000,
            |x| Some((f(x), grad(x))),
            || false,
        );
        assert!(r.cost < 1e-8, "{r:?}");
        for v in &r.x {
            assert!((v - 1.0).abs() < 1e-3, "{r:?}");
        }
    }

    /// A rule that keeps x0 >= 1 on a bowl centred at 0: the iterates never break it, and
    /// the search goes as far as the rule's edge, where it stops (the descent points out of
    /// the rule: what the caller's fallback is for).
    #[test]
    fn never_accepts_a_point_that_breaks_the_rule() {
        let f = |x: &[f64]| x.iter().map(|v| v * v).sum::<f64>();
        let b = Bounds::new(vec![-10.0; 3], vec![10.0; 3]);
        let x0 = vec![5.0, 3.0, -2.0];
        let r = lbfgs(
            &b,
            &x0,
            (f(&x0), x0.iter().map(|v| 2.0 * v).collect()),
            LbfgsParams::default(),
            10_000,
            |x| (x[0] >= 1.0).then(|| (f(x), x.iter().map(|v| 2.0 * v).collect())),
            || false,
        );
        assert!(r.x[0] >= 1.0 && r.x[0] < 1.05, "{r:?}");
        assert!(r.cost < 0.1 * f(&x0), "{r:?}");
        assert!(
            matches!(r.stop, LbfgsStop::Stalled | LbfgsStop::Converged),
            "{r:?}"
        );
    }
}
