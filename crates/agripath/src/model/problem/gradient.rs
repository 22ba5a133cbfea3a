//! The gradient of the flight model's cost with respect to a decision vector: the cost
//! model's gradient at every sample ([`CostModel::sample_gradient`]), carried through the
//! sampler to the knots ([`Sampler::pullback`]) and through the encoding to the vector.
//!
//! [`CostModel::sample_gradient`]: crate::model::cost::CostModel::sample_gradient

use super::{Encoding, Problem, Sampler};
use crate::model::cost::Penalty;
use crate::path::Point;

/// The cost of a decision vector and its gradient, term by term.
#[derive(Debug, Clone)]
pub struct Gradient {
    /// The weighted terms at the vector.
    pub breakdown: crate::report::Breakdown,
    /// The terms as the gradient's pass counts them (the breakdown's, the penalty less its
    /// fixed cost for an infeasible path).
    pub values: [f64; 5],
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
        sampler.sample_arrays(&knots, self.spacing);
        let samples = sampler.samples();
        let (breakdown, _, _) = self.cost.evaluate_samples(
            samples,
            &mut crate::model::cost::Scratch::default(),
            &mut (),
        );
        let g = self.cost.sample_gradient(samples);
        let pull = |per_sample: &[Point]| {
            let g_k = sampler.pullback(&knots, per_sample);
            self.decode_pullback(x, &knots, &g_k)
        };
        let terms = g.terms().map(pull);
        let total = pull(&g.total());
        Gradient {
            breakdown,
            values: g.values,
            total,
            terms,
        }
    }

    /// The value at `x` of the cost with the rules' violations counted as `pen` says
    /// (less the fixed cost of an infeasible path), and its gradient, with one pass
    /// through the sampler.
    pub fn cost_gradient(&self, x: &[f64], pen: Penalty) -> (f64, Vec<f64>) {
        let knots = self.knots(x);
        let mut sampler = Sampler::new();
        sampler.sample_arrays(&knots, self.spacing);
        let g = self.cost.sample_gradient_with(sampler.samples(), pen);
        let g_k = sampler.pullback(&knots, &g.total());
        (g.value(), self.decode_pullback(x, &knots, &g_k))
    }

    /// The same problem with every limit of the UAV drawn in by `margin_m` metres (the
    /// height floor raised, the ceiling and height limit lowered, the longest path
    /// shortened) and the pitch limit by `margin_m` thousandths of a radian: the smooth
    /// penalty whose gradient holds the gradient polish back from the rules' edges. Shares
    /// the world.
    pub fn with_margin(&self, margin_m: f64) -> Self {
        let mut uav = self.cost.uav;
        uav.min_agl_m += margin_m;
        uav.max_alt_m -= margin_m;
        uav.max_agl_m = uav.max_agl_m.map(|h| h - margin_m);
        uav.max_path_m -= margin_m;
        uav.max_pitch_rad = (uav.max_pitch_rad - 1e-3 * margin_m).max(1e-3);
        if let Some(t) = uav.transit.as_mut() {
            t.top_agl_m += margin_m;
        }
        self.with_uav(uav)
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
