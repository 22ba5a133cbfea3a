//! The gradient of the flight model's cost with respect to a decision vector: the cost
//! model's gradient at every sample ([`CostModel::sample_gradient`]), carried through the
//! sampler to the knots ([`Sampler::pullback`]) and through the encoding to the vector.
//!
//! [`CostModel::sample_gradient`]: crate::model::cost::CostModel::sample_gradient

use super::{Encoding, Problem, Sampler};
use crate::path::Point;

/// The cost of a decision vector and its gradient, term by term.
#[derive(Debug, Clone)]
pub struct Gradient {
    /// The weighted terms at the vector.
    pub breakdown: crate::report::Breakdown,
    /// The gradient of the total (less the fixed cost of an infeasible path, a step).
    pub total: Vec<f64>,
    /// The gradient of each term, in the order length, collision, threat, elevation,
    /// penalty ([`crate::model::cost::SampleGradient::terms`]).
    pub terms: [Vec<f64>; 5],
}

impl Problem {
    /// The cost of `x` and its gradient with respect to `x`, term by term. The count of
    /// samples on each spline piece is held at `x`'s (the derivative is that of the
    /// branch `x` is on); every term is smooth but on a set of measure zero.
    pub fn gradient(&self, x: &[f64]) -> Gradient {
        let knots = self.knots(x);
        let mut sampler = Sampler::new();
        let samples = sampler.sample_arrays(&knots, self.spacing).clone();
        let (breakdown, _, _) = self.cost.evaluate_samples(
            &samples,
            &mut crate::model::cost::Scratch::default(),
            &mut (),
        );
        let g = self.cost.sample_gradient(&samples);
        let mut pull = |per_sample: &[Point]| {
            let g_k = sampler.pullback(&knots, self.spacing, per_sample);
            self.decode_pullback(x, &knots, &g_k)
        };
        let terms = g.terms().map(&mut pull);
        let total = pull(&g.total());
        Gradient {
            breakdown,
            total,
            terms,
        }
    }

    /// The gradient with respect to `x` of a function of its knots `knots`, given the
    /// function's gradient `g_k` with respect to each knot (start and goal included; they
    /// are fixed).
    fn decode_pullback(&self, x: &[f64], knots: &[Point], g_k: &[Point]) -> Vec<f64> {
        let n = self.control_points;
        let mut out = vec![0.0; 3 * n];
        match self.encoding {
            Encoding::Cartesian => {
                for i in 0..n {
                    out[3 * i..3 * i + 3].copy_from_slice(&g_k[i + 1]);
                }
            }
            Encoding::Spherical => {
                // p_i = clamp(p_{i-1} + r (cos e cos a, cos e sin a, sin e)): backwards,
                // each point's gradient passes to its parameters and to the point before,
                // but not along a coordinate its clamp holds.
                let mut carry = [0.0; 3];
                for i in (0..n).rev() {
                    let (r, e, a) = (x[3 * i], x[3 * i + 1], x[3 * i + 2]);
                    let prev = knots[i];
                    let h = r * e.cos();
                    let free = [
                        prev[0] + h * a.cos(),
                        prev[1] + h * a.sin(),
                        prev[2] + r * e.sin(),
                    ];
                    let mut g = [0.0; 3];
                    for k in 0..3 {
                        let held = free[k] < self.point_lo[k] || free[k] > self.point_hi[k];
                        g[k] = if held { 0.0 } else { g_k[i + 1][k] + carry[k] };
                    }
                    let (ce, se, ca, sa) = (e.cos(), e.sin(), a.cos(), a.sin());
                    out[3 * i] = g[0] * ce * ca + g[1] * ce * sa + g[2] * se;
                    out[3 * i + 1] = -r * se * (g[0] * ca + g[1] * sa) + g[2] * r * ce;
                    out[3 * i + 2] = h * (-g[0] * sa + g[1] * ca);
                    carry = g;
                }
            }
        }
        out
    }
}
