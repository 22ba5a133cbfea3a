//! The path model: a chord-length natural cubic spline through start, control points and
//! goal, sampled so that no two consecutive samples are more than a given distance apart.
//!
//! The *flown path* is the polyline of the samples: constraints are checked on its segments,
//! exports thin it, and the spline itself is never flown between samples.

/// A point in the local frame: x east, y north, z altitude, metres.
pub type Point = [f64; 3];

/// Path samples as three coordinate arrays (structure of arrays), the layout the cost
/// model's vectorised passes read.
#[derive(Debug, Default, Clone, PartialEq)]
pub struct Samples {
    /// East coordinates, metres.
    pub x: Vec<f64>,
    /// North coordinates, metres.
    pub y: Vec<f64>,
    /// Altitudes, metres.
    pub z: Vec<f64>,
}

impl Samples {
    /// Number of samples.
    #[inline]
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Sample `i` as a point.
    #[inline(always)]
    pub fn point(&self, i: usize) -> Point {
        [self.x[i], self.y[i], self.z[i]]
    }

    /// Empties the arrays, keeping their capacity.
    pub fn clear(&mut self) {
        self.x.clear();
        self.y.clear();
        self.z.clear();
    }

    /// Appends one point.
    #[inline]
    pub fn push(&mut self, p: Point) {
        self.x.push(p[0]);
        self.y.push(p[1]);
        self.z.push(p[2]);
    }

    fn truncate(&mut self, n: usize) {
        self.x.truncate(n);
        self.y.truncate(n);
        self.z.truncate(n);
    }

    /// Replaces the samples with `points`.
    pub fn set_points(&mut self, points: &[Point]) {
        self.clear();
        for &p in points {
            self.push(p);
        }
    }

    /// The samples as points, in order.
    pub fn to_points(&self) -> Vec<Point> {
        (0..self.len()).map(|i| self.point(i)).collect()
    }
}

/// Reusable buffers for building and sampling a spline without allocating per call.
#[derive(Debug, Default, Clone)]
pub struct Sampler {
    t: Vec<f64>,
    m: Vec<Point>,
    c: Vec<f64>,
    d: Vec<Point>,
    samples: Samples,
    points: Vec<Point>,
    /// One past the last sample of each piece (its end knot), in the last sampling.
    ends: Vec<usize>,
}

/// Most samples of one spline piece: past this a piece stops growing (its samples may then
/// lie farther apart than asked; [`check_knots`] keeps every path from outside short
/// enough that this never happens, and every path of the space has far fewer).
pub const MAX_PIECE_SAMPLES: usize = 1_000_000;

/// Most samples a whole path may need at its spacing, judged by its knots' polyline:
/// [`check_knots`] refuses a longer one before anything is allocated for it (about 12 MB of
/// samples, with room for the spline's overshoot of its knots).
pub const MAX_PATH_SAMPLES: f64 = 500_000.0;

/// Why a path cannot be sampled.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PathError {
    /// A knot coordinate is NaN or infinite.
    #[error("knot {knot} is not finite")]
    NotFinite {
        /// The knot (0: the start).
        knot: usize,
    },
    /// The knots' polyline is longer than [`MAX_PATH_SAMPLES`] samples at the spacing.
    #[error("its knots make a path {}, more than the {} m ({} samples of {} m) a path may be", if length_m.is_finite() { format!("of at least {} m", crate::fmt::num(*length_m)) } else { "too long to measure".to_string() }, crate::fmt::num(*longest_m), MAX_PATH_SAMPLES, crate::fmt::num(*spacing_m))]
    TooLong {
        /// The knots' polyline length, metres.
        length_m: f64,
        /// The longest path accepted at this spacing, metres.
        longest_m: f64,
        /// The sample spacing, metres.
        spacing_m: f64,
    },
    /// More knots than [`MAX_PATH_SAMPLES`]: each is a sample of its own.
    #[error("{} points, more than the {} samples a path may have", .knots, MAX_PATH_SAMPLES)]
    TooManyKnots {
        /// How many knots were given.
        knots: usize,
    },
}

/// How many samples the polyline `knots` gives at `spacing` at most: each knot, and a
/// sample every `spacing` metres between them ([`check_knots`] keeps it bounded).
pub fn samples_bound(knots: &[Point], spacing: f64) -> f64 {
    knots.len() as f64 + length(knots) / spacing
}

/// Refuses knots that cannot be sampled at `spacing` with bounded work: a coordinate not
/// finite, or a polyline longer than [`MAX_PATH_SAMPLES`] samples. The one length limit of
/// the library: `evaluate`, the Python package and the planners share it.
pub fn check_knots(knots: &[Point], spacing: f64) -> Result<(), PathError> {
    if let Some(k) = knots.iter().position(|p| p.iter().any(|v| !v.is_finite())) {
        return Err(PathError::NotFinite { knot: k });
    }
    if knots.len() as f64 > MAX_PATH_SAMPLES {
        return Err(PathError::TooManyKnots { knots: knots.len() });
    }
    let length = length(knots);
    let longest = MAX_PATH_SAMPLES * spacing;
    if length.is_finite() && length <= longest {
        Ok(())
    } else {
        Err(PathError::TooLong {
            length_m: length,
            longest_m: longest,
            spacing_m: spacing,
        })
    }
}

/// Chords per spline piece used to estimate and even out arc length.
const ARC_CHORDS: usize = 8;

/// Smallest knot spacing in the spline parameter; coincident knots are pulled this far apart.
const MIN_CHORD: f64 = 1e-3;

impl Sampler {
    /// A sampler with empty buffers.
    pub fn new() -> Self {
        Self::default()
    }

    /// Samples the spline through `knots` (at least 2) so that consecutive samples are at
    /// most `spacing` apart. The knots themselves are samples; the first sample is
    /// `knots[0]` and the last is the last knot.
    pub fn sample(&mut self, knots: &[Point], spacing: f64) -> &[Point] {
        self.sample_arrays(knots, spacing);
        let s = &self.samples;
        self.points.clear();
        self.points
            .extend((0..s.len()).map(|i| [s.x[i], s.y[i], s.z[i]]));
        &self.points
    }

    /// The samples of the last [`Sampler::sample_arrays`] (or [`Sampler::sample`]).
    pub fn samples(&self) -> &Samples {
        &self.samples
    }

    /// [`Sampler::sample`] into coordinate arrays, the hot path's layout: the same samples.
    #[inline(always)]
    pub fn sample_arrays(&mut self, knots: &[Point], spacing: f64) -> &Samples {
        self.fit(knots);
        // The arrays keep their length from call to call (stale values past `len` are never
        // read): growing them fills zeros, so they only grow, and are cut to `len` at the end.
        let mut len = 1;
        self.ends.clear();
        for (v, c) in [
            &mut self.samples.x,
            &mut self.samples.y,
            &mut self.samples.z,
        ]
        .into_iter()
        .zip(knots[0])
        {
            grow_to(v, 1);
            v[0] = c;
        }
        for i in 0..knots.len() - 1 {
            let poly = self.power_basis(knots, i);
            let at = |b: f64| -> Point {
                let mut p = [0.0; 3];
                for (c, q) in poly.iter().zip(p.iter_mut()) {
                    *q = c[0] + b * (c[1] + b * (c[2] + b * c[3]));
                }
                p
            };
            // Arc length along the piece from an 8-chord polyline: `cum[k]` is the length up
            // to b = k / 8. Samples are placed at even steps of this length, mapped back to
            // the parameter piecewise linearly, so their spacing is nearly uniform.
            let mut cum = [0.0f64; ARC_CHORDS + 1];
            // Parameter per unit length on each chord.
            let mut slope = [0.0f64; ARC_CHORDS + 1];
            let mut q = knots[i];
            for k in 1..=ARC_CHORDS {
                let p = at(k as f64 / ARC_CHORDS as f64);
                let len = dist2(q, p).sqrt();
                cum[k] = cum[k - 1] + len;
                slope[k] = if len > 0.0 {
                    1.0 / (len * ARC_CHORDS as f64)
                } else {
                    0.0
                };
                q = p;
            }
            let arc = cum[ARC_CHORDS];
            // At most one past the piece's limit: a non-finite or huge arc allocates no
            // more than that (and stops growing at once).
            let mut n = ((arc * 1.04 / spacing)
                .ceil()
                .min((MAX_PIECE_SAMPLES + 1) as f64) as usize)
                .max(1);
            let start = len;
            loop {
                // Samples 1..n-1 of the piece, chord by chord: sample j lies on the first
                // chord whose end is not short of its target length (the last chord takes
                // the rest); then the piece's end knot exactly. Counters are kept as floats
                // (whole numbers, exact) so that the loops vectorise.
                let step = arc / n as f64;
                let s = &mut self.samples;
                for v in [&mut s.x, &mut s.y, &mut s.z] {
                    grow_to(v, start + n);
                }
                let (xs, ys, zs) = (
                    &mut s.x[start..start + n - 1],
                    &mut s.y[start..start + n - 1],
                    &mut s.z[start..start + n - 1],
                );
                let mut j = 1;
                for seg in 1..=ARC_CHORDS {
                    let end = chord_end(&cum, seg, step, j, n);
                    let b0 = (seg - 1) as f64 / ARC_CHORDS as f64;
                    let (c0, sl) = (cum[seg - 1], slope[seg]);
                    let first = j as f64;
                    let (px, py, pz) = (&poly[0], &poly[1], &poly[2]);
                    for (k, ((x, y), z)) in xs[j - 1..end - 1]
                        .iter_mut()
                        .zip(ys[j - 1..end - 1].iter_mut())
                        .zip(zs[j - 1..end - 1].iter_mut())
                        .enumerate()
                    {
                        // Fewer than 2^31 samples a piece (at most about a million).
                        let b = b0 + (step * (first + k as i32 as f64) - c0) * sl;
                        *x = px[0] + b * (px[1] + b * (px[2] + b * px[3]));
                        *y = py[0] + b * (py[1] + b * (py[2] + b * py[3]));
                        *z = pz[0] + b * (pz[1] + b * (pz[2] + b * pz[3]));
                    }
                    j = end;
                }
                let last = start + n - 1;
                (s.x[last], s.y[last], s.z[last]) =
                    (knots[i + 1][0], knots[i + 1][1], knots[i + 1][2]);
                // The longest gap, from the knot before the piece on, four lanes at a time
                // (a maximum is the same in any order).
                let from = start - 1;
                let (x, y, z) = (
                    &s.x[from..from + n + 1],
                    &s.y[from..from + n + 1],
                    &s.z[from..from + n + 1],
                );
                let gap = |k: usize| {
                    (x[k] - x[k + 1]).powi(2)
                        + (y[k] - y[k + 1]).powi(2)
                        + (z[k] - z[k + 1]).powi(2)
                };
                let mut lanes = [0.0f64; 4];
                let full = n / 4 * 4;
                for k0 in (0..full).step_by(4) {
                    for (l, lane) in lanes.iter_mut().enumerate() {
                        *lane = crate::lanes::max(*lane, gap(k0 + l));
                    }
                }
                for k in full..n {
                    lanes[0] = crate::lanes::max(lanes[0], gap(k));
                }
                let longest = crate::lanes::max(
                    crate::lanes::max(lanes[0], lanes[1]),
                    crate::lanes::max(lanes[2], lanes[3]),
                );
                if longest <= spacing * spacing || n > MAX_PIECE_SAMPLES {
                    len = start + n;
                    self.ends.push(len);
                    break;
                }
                // Grow by the overshoot of the longest gap, and at least by one.
                let grow = (n as f64 * (longest.sqrt() / spacing) * 1.01).ceil() as usize;
                n = grow.max(n + 1);
            }
        }
        self.samples.truncate(len);
        &self.samples
    }

    /// Solves for the second derivatives of the natural spline (Thomas algorithm).
    #[inline(always)]
    fn fit(&mut self, knots: &[Point]) {
        let n = knots.len();
        self.t.clear();
        self.t.push(0.0);
        for i in 1..n {
            let chord = dist2(knots[i - 1], knots[i]).sqrt().max(MIN_CHORD);
            let last = self.t[i - 1];
            self.t.push(last + chord);
        }
        self.m.clear();
        self.m.resize(n, [0.0; 3]);
        if n < 3 {
            return;
        }
        // Interior equations i = 1..n-2:
        // h_{i-1} M_{i-1} + 2 (h_{i-1} + h_i) M_i + h_i M_{i+1} = 6 (s_i - s_{i-1}).
        self.c.clear();
        self.c.resize(n, 0.0);
        self.d.clear();
        self.d.resize(n, [0.0; 3]);
        for i in 1..n - 1 {
            let h0 = self.t[i] - self.t[i - 1];
            let h1 = self.t[i + 1] - self.t[i];
            let diag = 2.0 * (h0 + h1);
            let denom = diag - h0 * self.c[i - 1];
            self.c[i] = h1 / denom;
            let (prev, here, next) = (knots[i - 1], knots[i], knots[i + 1]);
            let d_prev = self.d[i - 1];
            for (k, d) in self.d[i].iter_mut().enumerate() {
                let rhs = 6.0 * ((next[k] - here[k]) / h1 - (here[k] - prev[k]) / h0);
                *d = (rhs - h0 * d_prev[k]) / denom;
            }
        }
        for i in (1..n - 1).rev() {
            for k in 0..3 {
                self.m[i][k] = self.d[i][k] - self.c[i] * self.m[i + 1][k];
            }
        }
    }

    /// Piece `i` as a cubic in `b` in `[0, 1]` per coordinate: `c0 + c1 b + c2 b^2 + c3 b^3`.
    ///
    /// With `a = 1 - b`: `S = a p0 + b p1 + (a^3 - a) m0 h^2/6 + (b^3 - b) m1 h^2/6`, and
    /// `a^3 - a = -2b + 3b^2 - b^3`.
    #[inline(always)]
    fn power_basis(&self, knots: &[Point], i: usize) -> [[f64; 4]; 3] {
        let h = self.t[i + 1] - self.t[i];
        let k = h * h / 6.0;
        let mut out = [[0.0; 4]; 3];
        for (c, o) in out.iter_mut().enumerate() {
            let (p0, p1) = (knots[i][c], knots[i + 1][c]);
            let (m0, m1) = (self.m[i][c] * k, self.m[i + 1][c] * k);
            *o = [p0, p1 - p0 - 2.0 * m0 - m1, 3.0 * m0, -m0 + m1];
        }
        out
    }
}

mod pullback;

/// One past the last of samples `j..` of a piece of `n` that fall on chord `seg` (1-8) of
/// its arc, whose cumulative lengths are `cum`, at even steps of `step`: the first sample
/// whose target length lies past the chord's end; the last chord takes the rest.
#[inline(always)]
fn chord_end(cum: &[f64; ARC_CHORDS + 1], seg: usize, step: f64, j: usize, n: usize) -> usize {
    let mut end = j;
    if seg == ARC_CHORDS {
        return n.max(j);
    }
    let mut e = end as f64;
    // "Not short of", not "at least": a NaN length stays on its chord, as the
    // sample-by-sample walk kept it.
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    while end < n && !(cum[seg] < step * e) {
        end += 1;
        e += 1.0;
    }
    end
}

/// Lengthens `v` to at least `n` elements (zeros), never shortens it.
#[inline(always)]
fn grow_to(v: &mut Vec<f64>, n: usize) {
    if v.len() < n {
        v.resize(n, 0.0);
    }
}

#[inline]
fn dist2(a: Point, b: Point) -> f64 {
    (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)
}

/// The polyline through `waypoints` sampled so that no two samples are more than
/// `spacing` apart (each corner is a sample).
pub fn sample_polyline(waypoints: &[Point], spacing: f64) -> Vec<Point> {
    let mut out = vec![waypoints[0]];
    for w in waypoints.windows(2) {
        let (a, b) = (w[0], w[1]);
        let d = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + (b[2] - a[2]).powi(2)).sqrt();
        let n = ((d / spacing).ceil() as usize).max(1);
        for s in 1..=n {
            let t = s as f64 / n as f64;
            out.push([
                a[0] + t * (b[0] - a[0]),
                a[1] + t * (b[1] - a[1]),
                a[2] + t * (b[2] - a[2]),
            ]);
        }
    }
    out
}

/// Horizontal distance from `c` to the segment `a`-`b`.
pub fn horizontal_distance(a: Point, b: Point, c: [f64; 2]) -> f64 {
    let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
    let len2 = ex * ex + ey * ey;
    let t = if len2 > 0.0 {
        (((c[0] - a[0]) * ex + (c[1] - a[1]) * ey) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    ((a[0] + t * ex - c[0]).powi(2) + (a[1] + t * ey - c[1]).powi(2)).sqrt()
}

/// Total 3D length of a polyline, eq. 1.
pub fn length(path: &[Point]) -> f64 {
    path.windows(2).map(|w| dist2(w[0], w[1]).sqrt()).sum()
}

/// Pitch angle of the segment `a`-`b` in degrees, eq. 6: `atan(|dz| / horizontal step)`.
/// A vertical segment has pitch 90.
pub fn pitch_deg(a: Point, b: Point) -> f64 {
    let h = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
    (b[2] - a[2]).abs().atan2(h).to_degrees()
}

/// Joins consecutive paths (each starting where the last ended) into one, the shared
/// points once.
pub fn join<'a>(paths: impl IntoIterator<Item = &'a [Point]>) -> Vec<Point> {
    let mut out: Vec<Point> = Vec::new();
    for p in paths {
        let skip = usize::from(!out.is_empty() && out.last() == p.first());
        out.extend_from_slice(&p[skip..]);
    }
    out
}

/// `n` points on `polyline` (start first, goal last) at fractions `1/(n+1) .. n/(n+1)` of
/// its length; a polyline of fewer than two points gives its one point (or the origin)
/// `n` times.
pub fn points_along(polyline: &[Point], n: usize) -> Vec<Point> {
    let seg = |a: &Point, b: &Point| {
        ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + (b[2] - a[2]).powi(2)).sqrt()
    };
    let total: f64 = polyline.windows(2).map(|w| seg(&w[0], &w[1])).sum();
    let mut points = Vec::with_capacity(n);
    let (mut j, mut before) = (0, 0.0);
    for i in 1..=n {
        let at = total * i as f64 / (n + 1) as f64;
        while j + 2 < polyline.len() && before + seg(&polyline[j], &polyline[j + 1]) < at {
            before += seg(&polyline[j], &polyline[j + 1]);
            j += 1;
        }
        let (a, b) = match (polyline.get(j), polyline.get(j + 1)) {
            (Some(a), Some(b)) => (*a, *b),
            (Some(a), None) => (*a, *a),
            _ => ([0.0; 3], [0.0; 3]),
        };
        let len = seg(&a, &b);
        let t = if len > 0.0 {
            ((at - before) / len).clamp(0.0, 1.0)
        } else {
            0.0
        };
        points.push([
            a[0] + t * (b[0] - a[0]),
            a[1] + t * (b[1] - a[1]),
            a[2] + t * (b[2] - a[2]),
        ]);
    }
    points
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn passes_through_knots_and_respects_spacing() {
        let knots = [
            [0.0, 0.0, 100.0],
            [3000.0, 1000.0, 400.0],
            [5000.0, -2000.0, 250.0],
            [9000.0, 0.0, 800.0],
        ];
        let mut s = Sampler::new();
        let path = s.sample(&knots, 50.0).to_vec();
        for k in &knots {
            assert!(path.iter().any(|p| p == k), "knot {k:?} missing");
        }
        assert_eq!(path[0], knots[0]);
        assert_eq!(*path.last().unwrap(), knots[3]);
        for w in path.windows(2) {
            assert!(dist2(w[0], w[1]).sqrt() <= 50.0 + 1e-9);
        }
        // Smooth: consecutive segment directions turn gently at this density.
        for w in path.windows(3) {
            let u = [w[1][0] - w[0][0], w[1][1] - w[0][1], w[1][2] - w[0][2]];
            let v = [w[2][0] - w[1][0], w[2][1] - w[1][1], w[2][2] - w[1][2]];
            let dot = u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
            let cos = dot / (dist2(w[0], w[1]).sqrt() * dist2(w[1], w[2]).sqrt());
            assert!(cos > 0.95, "sharp turn: cos {cos}");
        }
    }

    #[test]
    fn straight_knots_give_a_straight_line() {
        let knots = [[0.0, 0.0, 0.0], [100.0, 0.0, 0.0], [300.0, 0.0, 0.0]];
        let mut s = Sampler::new();
        let path = s.sample(&knots, 10.0);
        assert!((length(path) - 300.0).abs() < 1e-9);
        assert!(path
            .iter()
            .all(|p| p[1].abs() < 1e-12 && p[2].abs() < 1e-12));
    }

    #[test]
    fn pitch_and_length_of_known_segments() {
        assert!((pitch_deg([0.0, 0.0, 0.0], [100.0, 0.0, 100.0]) - 45.0).abs() < 1e-12);
        assert!((pitch_deg([0.0, 0.0, 50.0], [30.0, 40.0, 50.0])).abs() < 1e-12);
        assert!((pitch_deg([0.0, 0.0, 0.0], [0.0, 0.0, 10.0]) - 90.0).abs() < 1e-12);
        let sq = [[0.0, 0.0, 0.0], [3.0, 4.0, 0.0], [3.0, 4.0, 12.0]];
        assert!((length(&sq) - 17.0).abs() < 1e-12);
    }

    #[test]
    fn coincident_knots_do_not_break_it() {
        let knots = [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [100.0, 0.0, 0.0]];
        let mut s = Sampler::new();
        let path = s.sample(&knots, 10.0);
        assert!(path.iter().all(|p| p.iter().all(|v| v.is_finite())));
    }
}
