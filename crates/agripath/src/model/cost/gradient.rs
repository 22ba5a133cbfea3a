//! The gradient of every cost term with respect to every sample of a path, by hand: the
//! same segment quantities as the cost pass ([`CostModel::evaluate_samples`]), each term's
//! derivative where it is smooth (every term is smooth but on a set of measure zero: the
//! kinks of `max(0, v)` and of the lower or higher of two ends). The fixed cost of an
//! infeasible path (`weights.infeasible`) is a step and has no gradient.

use super::{outside_distance, CostModel, REF_DEPTH_M};
use crate::lanes;
use crate::path::{Point, Samples};

/// The gradient of each weighted term of a [`Breakdown`](crate::report::Breakdown) with
/// respect to each sample, metres⁻¹ (one entry per sample).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SampleGradient {
    /// Of `length`.
    pub length: Vec<Point>,
    /// Of `collision` (terrain, cylinders, scanned obstacles).
    pub collision: Vec<Point>,
    /// Of `threat`.
    pub threat: Vec<Point>,
    /// Of `elevation`.
    pub elevation: Vec<Point>,
    /// Of `penalty`, without its fixed cost for an infeasible path.
    pub penalty: Vec<Point>,
    /// The value of each term, in the order of [`SampleGradient::terms`] (under
    /// [`Penalty::Exact`], the breakdown's, the penalty less its fixed cost).
    pub values: [f64; 5],
}

/// How a rule's violation enters the cost whose gradient is taken.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Penalty {
    /// As the cost model counts it: linear in the violation (what the plan reports).
    Exact,
    /// Squared, `v^2 / scale_m` in place of `v`: smooth at the rule's edge, equal to the
    /// exact penalty at a violation of `scale_m` metres. For descent methods, which stall
    /// at the kink of a linear penalty.
    Squared {
        /// The violation at which the two forms agree, metres.
        scale_m: f64,
    },
}

/// One term's value and gradient, as the segments add to them.
struct Acc<'a> {
    value: &'a mut f64,
    grad: &'a mut [Point],
    pen: Penalty,
}

impl Acc<'_> {
    /// `s l v` for segment `j` of length `l` (gradient `dl`) and a quantity `v` (gradient
    /// `dv`).
    #[inline(always)]
    fn along(&mut self, j: usize, s: f64, l: f64, dl: &Ends, v: f64, dv: &Ends) {
        *self.value += s * l * v;
        add(self.grad, j, &comb(v, dl, l, dv), s);
    }

    /// `s l v` of a violation `v > 0`, or its squared form.
    #[inline(always)]
    fn rule(&mut self, j: usize, s: f64, l: f64, dl: &Ends, v: f64, dv: &Ends) {
        match self.pen {
            Penalty::Exact => self.along(j, s, l, dl, v, dv),
            Penalty::Squared { scale_m: k } => {
                *self.value += s * l * v * v / k;
                add(self.grad, j, &comb(v * v / k, dl, 2.0 * l * v / k, dv), s);
            }
        }
    }

    /// `s v` of a violation `v > 0` not weighted by length, or its squared form.
    fn plain(&mut self, j: usize, s: f64, v: f64, dv: &Ends) {
        let (value, slope) = match self.pen {
            Penalty::Exact => (v, 1.0),
            Penalty::Squared { scale_m: k } => (v * v / k, 2.0 * v / k),
        };
        *self.value += s * value;
        add(self.grad, j, dv, s * slope);
    }
}

impl SampleGradient {
    fn zeros(n: usize) -> Self {
        let z = vec![[0.0; 3]; n];
        Self {
            length: z.clone(),
            collision: z.clone(),
            threat: z.clone(),
            elevation: z.clone(),
            penalty: z,
            values: [0.0; 5],
        }
    }

    /// The terms in the order of a breakdown: length, collision, threat, elevation,
    /// penalty.
    pub fn terms(&self) -> [&[Point]; 5] {
        [
            &self.length,
            &self.collision,
            &self.threat,
            &self.elevation,
            &self.penalty,
        ]
    }

    /// The sum of the values.
    pub fn value(&self) -> f64 {
        self.values.iter().sum()
    }

    /// The sum of the terms: the gradient of the total cost (less its step).
    pub fn total(&self) -> Vec<Point> {
        (0..self.length.len())
            .map(|i| {
                let mut g = [0.0; 3];
                for t in self.terms() {
                    for k in 0..3 {
                        g[k] += t[i][k];
                    }
                }
                g
            })
            .collect()
    }
}

/// The gradient of a quantity of one segment with respect to its two ends.
type Ends = [Point; 2];

/// `g[j] += s ga`, `g[j + 1] += s gb`.
#[inline(always)]
fn add(g: &mut [Point], j: usize, d: &Ends, s: f64) {
    if s == 0.0 {
        return;
    }
    for k in 0..3 {
        g[j][k] += s * d[0][k];
        g[j + 1][k] += s * d[1][k];
    }
}

/// `s a + t b`, end by end.
#[inline(always)]
fn comb(s: f64, a: &Ends, t: f64, b: &Ends) -> Ends {
    let mut out = [[0.0; 3]; 2];
    for e in 0..2 {
        for k in 0..3 {
            out[e][k] = s * a[e][k] + t * b[e][k];
        }
    }
    out
}

const NONE: Ends = [[0.0; 3]; 2];

/// A value of one end only, as the gradient of a segment quantity.
#[inline(always)]
fn at_end(end: usize, g: Point) -> Ends {
    let mut out = NONE;
    out[end] = g;
    out
}

impl CostModel {
    /// The gradient of each weighted term of the cost of the polyline `path` (its samples)
    /// with respect to each sample. Matches [`CostModel::evaluate_samples`] term by term:
    /// wherever every term is smooth, a small move of the samples changes each term of the
    /// breakdown by the gradient's inner product with the move (to first order).
    pub fn sample_gradient(&self, path: &Samples) -> SampleGradient {
        self.sample_gradient_with(path, Penalty::Exact)
    }

    /// [`CostModel::sample_gradient`] with the rules' violations counted as `pen` says:
    /// the values and gradients of a cost that differs from the model's in its penalties.
    pub fn sample_gradient_with(&self, path: &Samples, pen: Penalty) -> SampleGradient {
        let n = path.len();
        let mut out = SampleGradient::zeros(n);
        if n < 2 {
            return out;
        }
        let w = &self.weights;
        let l0 = self.straight_m;
        let depth_norm = l0 * REF_DEPTH_M;
        let z_extent = (self.space.z[1] - self.space.z[0]).max(1.0);
        let scale = Scales {
            length: w.length / l0,
            collision: w.collision / depth_norm,
            threat: w.threat / l0,
            elevation: w.elevation / (l0 * z_extent),
            violation: w.penalty / depth_norm,
        };
        let at = self.at_samples(path);
        let mut length = 0.0;
        let mut d_length = vec![[0.0; 3]; n];
        let SampleGradient {
            length: g_len,
            collision: g_col,
            threat: g_thr,
            elevation: g_elev,
            penalty: g_pen,
            values: [v_len, v_col, v_thr, v_elev, v_pen],
        } = &mut out;
        let acc = |value, grad| Acc { value, grad, pen };
        let mut t = Terms {
            length: acc(v_len, g_len),
            collision: acc(v_col, g_col),
            threat: acc(v_thr, g_thr),
            elevation: acc(v_elev, g_elev),
            penalty: acc(v_pen, g_pen),
        };
        for j in 0..n - 1 {
            let (a, b) = (path.point(j), path.point(j + 1));
            let (dx, dy, dz) = (b[0] - a[0], b[1] - a[1], b[2] - a[2]);
            let h2 = dx * dx + dy * dy;
            let l = (h2 + dz * dz).sqrt();
            if l == 0.0 {
                continue;
            }
            length += l;
            let u = [dx / l, dy / l, dz / l];
            let dl: Ends = [[-u[0], -u[1], -u[2]], u];
            add(&mut d_length, j, &dl, 1.0);
            t.length.along(j, scale.length, l, &dl, 1.0, &NONE);
            let seg = Seg { j, a, b, l, dl };
            self.terrain_terms(&seg, &at, &scale, &mut t);
            self.flight_terms(&seg, &at, &scale, &mut t);
            self.object_terms(&seg, &scale, &mut t);
        }
        // Longer than the longest path: (length - d_max) / d_max.
        if length > self.uav.max_path_m {
            let s = w.penalty / self.uav.max_path_m;
            *t.penalty.value += s * (length - self.uav.max_path_m);
            for (g, d) in t.penalty.grad.iter_mut().zip(&d_length) {
                for k in 0..3 {
                    g[k] += s * d[k];
                }
            }
        }
        out
    }

    /// Per sample: the height above the field, the radar exposure and the height floor,
    /// each with its gradient.
    fn at_samples(&self, path: &Samples) -> AtSamples {
        let n = path.len();
        let field = &self.world.field;
        let mut at = AtSamples {
            agl: vec![0.0; n],
            d_agl: vec![[0.0; 3]; n],
            exposure: vec![0.0; n],
            d_exposure: vec![[0.0; 3]; n],
            floor: vec![self.uav.min_agl_m; n],
            d_floor: vec![[0.0; 3]; n],
        };
        for i in 0..n {
            let p = path.point(i);
            at.agl[i] = p[2] - field.height(p[0], p[1]);
            let gh = field.gradient(p[0], p[1]);
            at.d_agl[i] = [-gh[0], -gh[1], 1.0];
            for r in &self.world.radars {
                let (e, g) = r.exposure_gradient(p[0], p[1], p[2]);
                at.exposure[i] += e;
                for (d, gk) in at.d_exposure[i].iter_mut().zip(g) {
                    *d += gk;
                }
            }
            if self.uav.transit.is_some() {
                at.floor[i] = self.uav.floor_at(p[0], p[1]);
                let [fx, fy] = self.uav.floor_gradient_at(p[0], p[1]);
                at.d_floor[i] = [fx, fy, 0.0];
            }
        }
        at
    }

    /// The terms that read the terrain under a segment: collision, clearance deficit,
    /// height excess and elevation.
    fn terrain_terms(&self, seg: &Seg, at: &AtSamples, scale: &Scales, t: &mut Terms<'_>) {
        let Seg { j, a, b, l, dl } = *seg;
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let h2 = dx * dx + dy * dy;
        let err = self.world.field.error_bound();
        // Guaranteed clearance and highest height above the terrain along the segment.
        let ends_agl: Ends = [at.d_agl[j], at.d_agl[j + 1]];
        let (clr, d_clr, high, d_high) = match self.world.field.range_under(a, b) {
            Some((lo, hi)) => {
                let low_end = usize::from(b[2] < a[2]);
                let high_end = usize::from(b[2] > a[2]);
                (
                    lanes::min(a[2], b[2]) - hi - err,
                    at_end(low_end, [0.0, 0.0, 1.0]),
                    lanes::max(a[2], b[2]) - lo + err,
                    at_end(high_end, [0.0, 0.0, 1.0]),
                )
            }
            None => {
                let bend = self.curvature * h2 / 8.0 + err;
                let c = self.curvature / 4.0;
                let d_bend: Ends = [[-c * dx, -c * dy, 0.0], [c * dx, c * dy, 0.0]];
                let (ga, gb) = (at.agl[j], at.agl[j + 1]);
                let low_end = usize::from(gb < ga);
                let high_end = usize::from(gb > ga);
                (
                    lanes::min(ga, gb) - bend,
                    comb(1.0, &at_end(low_end, ends_agl[low_end]), -1.0, &d_bend),
                    lanes::max(ga, gb) + bend,
                    comb(1.0, &at_end(high_end, ends_agl[high_end]), 1.0, &d_bend),
                )
            }
        };
        // Terrain collision: l max(0, -clr).
        if clr < 0.0 {
            let d = comb(-1.0, &d_clr, 0.0, &NONE);
            t.collision.rule(j, scale.collision, l, &dl, -clr, &d);
        }
        // Clearance deficit: l max(0, f - max(0, clr)).
        let (f, d_f) = if self.uav.transit.is_some() {
            let e = usize::from(at.floor[j + 1] < at.floor[j]);
            (at.floor[j + e], at_end(e, at.d_floor[j + e]))
        } else {
            (self.uav.min_agl_m, NONE)
        };
        let def = f - lanes::pos(clr);
        if def > 0.0 {
            let d_def = if clr > 0.0 {
                comb(1.0, &d_f, -1.0, &d_clr)
            } else {
                d_f
            };
            t.penalty.rule(j, scale.violation, l, &dl, def, &d_def);
        }
        // Height excess: l max(0, high - max_agl).
        let max_agl = self.uav.max_agl_m.unwrap_or(f64::INFINITY);
        if high - max_agl > 0.0 {
            t.penalty
                .rule(j, scale.violation, l, &dl, high - max_agl, &d_high);
        }
        // Elevation: l (max(0, agl_a - f_a) + max(0, agl_b - f_b)) / 2.
        let mut v = 0.0;
        let mut d_v = NONE;
        for (e, dv) in d_v.iter_mut().enumerate() {
            let above = at.agl[j + e] - at.floor[j + e];
            if above > 0.0 {
                v += 0.5 * above;
                for (k, c) in dv.iter_mut().enumerate() {
                    *c += 0.5 * (at.d_agl[j + e][k] - at.d_floor[j + e][k]);
                }
            }
        }
        // (Where no end is above its floor, the term and its gradient are 0.)
        if v > 0.0 {
            t.elevation.along(j, scale.elevation, l, &dl, v, &d_v);
        }
    }

    /// The terms of the flight itself: the ceiling, the climb excess and the radar threat.
    fn flight_terms(&self, seg: &Seg, at: &AtSamples, scale: &Scales, t: &mut Terms<'_>) {
        let Seg { j, a, b, l, dl } = *seg;
        let (dx, dy, dz) = (b[0] - a[0], b[1] - a[1], b[2] - a[2]);
        let h2 = dx * dx + dy * dy;
        // Ceiling: l max(0, max(z_a, z_b) - ceiling).
        let top = lanes::max(a[2], b[2]);
        let ceiling = self.uav.max_alt_m;
        if top - ceiling > 0.0 {
            let d_top = at_end(usize::from(b[2] > a[2]), [0.0, 0.0, 1.0]);
            t.penalty
                .rule(j, scale.violation, l, &dl, top - ceiling, &d_top);
        }
        // Pitch: |dz| - tan(b) sqrt(h2) where the limit is broken (not times l).
        let climb = self.climb_excess(dz, h2);
        if climb > 0.0 {
            let s = dz.signum();
            let h = h2.sqrt();
            let (cx, cy) = if h > 0.0 {
                (self.tan_pitch * dx / h, self.tan_pitch * dy / h)
            } else {
                (0.0, 0.0)
            };
            let d: Ends = [[cx, cy, -s], [-cx, -cy, s]];
            t.penalty
                .plain(j, self.weights.penalty / REF_DEPTH_M, climb, &d);
        }
        // Threat: l (e_a + e_b) / 2.
        let v = 0.5 * (at.exposure[j] + at.exposure[j + 1]);
        if v > 0.0 {
            let d_v: Ends = [at.d_exposure[j], at.d_exposure[j + 1]].map(|g| g.map(|c| 0.5 * c));
            t.threat.along(j, scale.threat, l, &dl, v, &d_v);
        }
    }

    /// The terms of what the segment may enter: keep-out cylinders, scanned obstacles and
    /// the space's outside.
    fn object_terms(&self, seg: &Seg, scale: &Scales, t: &mut Terms<'_>) {
        let Seg { j, a, b, l, dl } = *seg;
        // Cylinders: l depth.
        for c in &self.world.cylinders {
            let (d, d_d) = c.segment_penetration_gradient(a, b);
            if d > 0.0 {
                t.collision.rule(j, scale.collision, l, &dl, d, &d_d);
            }
        }
        // Scanned obstacles: their depth integral itself.
        if let Some(g) = &self.world.obstacles {
            let (v, d_v) = g.segment_penetration_gradient(a, b);
            if v > 0.0 {
                t.collision.plain(j, scale.collision, v, &d_v);
            }
        }
        // Outside the space: l max(out_a, out_b).
        let sp = &self.space;
        let (oa, ob) = (
            outside_distance(sp, a[0], a[1], a[2]),
            outside_distance(sp, b[0], b[1], b[2]),
        );
        let o = lanes::max(oa, ob);
        if o > 0.0 {
            let e = usize::from(ob > oa);
            let d_o = at_end(e, outside_gradient(sp, [a, b][e]));
            t.penalty.rule(j, scale.violation, l, &dl, o, &d_o);
        }
    }
}

/// What [`CostModel::at_samples`] finds at each sample.
struct AtSamples {
    agl: Vec<f64>,
    d_agl: Vec<Point>,
    exposure: Vec<f64>,
    d_exposure: Vec<Point>,
    floor: Vec<f64>,
    d_floor: Vec<Point>,
}

/// One segment `j` from `a` to `b`, its length `l` and the length's gradient `dl`.
#[derive(Clone, Copy)]
struct Seg {
    j: usize,
    a: Point,
    b: Point,
    l: f64,
    dl: Ends,
}

/// Each term's weight over its normaliser (per metre of path).
struct Scales {
    length: f64,
    collision: f64,
    threat: f64,
    elevation: f64,
    violation: f64,
}

/// The five terms' accumulators.
struct Terms<'a> {
    length: Acc<'a>,
    collision: Acc<'a>,
    threat: Acc<'a>,
    elevation: Acc<'a>,
    penalty: Acc<'a>,
}

/// The gradient of [`outside_distance`] at `p`: the axis it is farthest out along.
fn outside_gradient(sp: &crate::scenario::Space, p: Point) -> Point {
    let mut best = (0.0, [0.0; 3]);
    for (k, (lo, hi)) in [(sp.x[0], sp.x[1]), (sp.y[0], sp.y[1]), (sp.z[0], sp.z[1])]
        .into_iter()
        .enumerate()
    {
        let (below, above) = (lo - p[k], p[k] - hi);
        let (v, s) = if above > below {
            (above, 1.0)
        } else {
            (below, -1.0)
        };
        if v > best.0 {
            let mut g = [0.0; 3];
            g[k] = s;
            best = (v, g);
        }
    }
    best.1
}
