//! The gradient through the sampler: from a gradient with respect to every sample of a
//! spline's path to the gradient with respect to its knots (reverse mode, by hand).
//!
//! The samples are a function of the knots through the chord-length parameter, the natural
//! spline's second derivatives (a tridiagonal solve), each piece's cubic, and the placement
//! of samples at even steps of each piece's 8-chord arc length. The count of samples on each
//! piece and the chord each sample falls on are held fixed (they are whole numbers: the
//! derivative is that of the branch the samples are on); every other dependence is followed.

use super::{chord_end, dist2, Point, Sampler, ARC_CHORDS, MIN_CHORD};

impl Sampler {
    /// The gradient with respect to `knots` of a function of the samples of `knots`, given
    /// its gradient `grad` with respect to each sample. The sampler's last sampling
    /// ([`Sampler::sample_arrays`]) must be of `knots`.
    ///
    /// # Panics
    /// If `grad` has not one entry per sample of the last sampling, or that sampling was of
    /// another number of knots.
    pub fn pullback(&self, knots: &[Point], grad: &[Point]) -> Vec<Point> {
        assert_eq!(grad.len(), self.samples.len(), "one gradient per sample");
        assert_eq!(
            self.ends.len() + 1,
            knots.len(),
            "the last sampling's knots"
        );
        let nk = knots.len();
        let mut g_k = vec![[0.0; 3]; nk];
        let mut g_m = vec![[0.0; 3]; nk];
        let mut g_h = vec![0.0; nk - 1];
        add(&mut g_k[0], grad[0], 1.0);
        let mut start = 1;
        for i in 0..nk - 1 {
            let end = self.ends[i];
            let n = end - start;
            let poly = self.power_basis(knots, i);
            let g_poly = piece_pullback(&poly, knots[i], n, &grad[start..end]);
            // The piece's end sample is its end knot.
            add(&mut g_k[i + 1], grad[end - 1], 1.0);
            // poly[c] = [p0, p1 - p0 - 2 m0 k - m1 k, 3 m0 k, -m0 k + m1 k], k = h^2 / 6.
            let h = self.t[i + 1] - self.t[i];
            let kk = h * h / 6.0;
            for c in 0..3 {
                let [g0, g1, g2, g3] = g_poly[c];
                g_k[i][c] += g0 - g1;
                g_k[i + 1][c] += g1;
                let g_m0 = -2.0 * g1 + 3.0 * g2 - g3;
                let g_m1 = -g1 + g3;
                g_m[i][c] += g_m0 * kk;
                g_m[i + 1][c] += g_m1 * kk;
                g_h[i] += (g_m0 * self.m[i][c] + g_m1 * self.m[i + 1][c]) * h / 3.0;
            }
            start = end;
        }
        if nk >= 3 {
            self.solve_pullback(knots, &g_m, &mut g_k, &mut g_h);
        }
        // h_i = max(|k_{i+1} - k_i|, MIN_CHORD).
        for i in 0..nk - 1 {
            let chord = dist2(knots[i], knots[i + 1]).sqrt();
            if chord > MIN_CHORD {
                let u: Point = [0, 1, 2].map(|c| (knots[i + 1][c] - knots[i][c]) / chord);
                add(&mut g_k[i + 1], u, g_h[i]);
                add(&mut g_k[i], u, -g_h[i]);
            }
        }
        g_k
    }

    /// The second derivatives solve `A(h) M = R(knots, h)` on the interior knots: given the
    /// gradient `g_m` with respect to `M`, `A λ = g_m` (A is symmetric), and `λ` carried to
    /// the knots and the chords.
    fn solve_pullback(&self, knots: &[Point], g_m: &[Point], g_k: &mut [Point], g_h: &mut [f64]) {
        let nk = knots.len();
        let h = |i: usize| self.t[i + 1] - self.t[i];
        // Thomas algorithm on the interior rows 1..nk-2.
        let mut c = vec![0.0; nk];
        let mut d = vec![[0.0; 3]; nk];
        for i in 1..nk - 1 {
            let (h0, h1) = (h(i - 1), h(i));
            let below = if i > 1 { h0 } else { 0.0 };
            let denom = 2.0 * (h0 + h1) - below * c[i - 1];
            c[i] = h1 / denom;
            for k in 0..3 {
                d[i][k] = (g_m[i][k] - below * d[i - 1][k]) / denom;
            }
        }
        let mut lam = vec![[0.0; 3]; nk];
        for i in (1..nk - 1).rev() {
            for k in 0..3 {
                let next = if i + 1 < nk - 1 { lam[i + 1][k] } else { 0.0 };
                lam[i][k] = d[i][k] - c[i] * next;
            }
        }
        let m = &self.m;
        for i in 1..nk - 1 {
            let (h0, h1) = (h(i - 1), h(i));
            for k in 0..3 {
                let l = lam[i][k];
                // Row i: h0 M_{i-1} + 2 (h0 + h1) M_i + h1 M_{i+1}.
                g_h[i - 1] -= l * (m[i - 1][k] + 2.0 * m[i][k]);
                g_h[i] -= l * (2.0 * m[i][k] + m[i + 1][k]);
                // R_i = 6 ((k_{i+1} - k_i) / h1 - (k_i - k_{i-1}) / h0).
                let (s1, s0) = (knots[i + 1][k] - knots[i][k], knots[i][k] - knots[i - 1][k]);
                g_k[i + 1][k] += 6.0 * l / h1;
                g_k[i][k] -= 6.0 * l * (1.0 / h1 + 1.0 / h0);
                g_k[i - 1][k] += 6.0 * l / h0;
                g_h[i] -= 6.0 * l * s1 / (h1 * h1);
                g_h[i - 1] += 6.0 * l * s0 / (h0 * h0);
            }
        }
    }
}

/// `g += s v`.
fn add(g: &mut Point, v: Point, s: f64) {
    for k in 0..3 {
        g[k] += s * v[k];
    }
}

/// One piece: the gradient with respect to its cubic's coefficients `poly[c][p]` of a
/// function whose gradient at the piece's samples `1..n` is `grad` (the last, the end knot,
/// is not the cubic's and is left to the caller). Follows the placement of
/// [`Sampler::sample_arrays`] step for step.
fn piece_pullback(poly: &[[f64; 4]; 3], first: Point, n: usize, grad: &[Point]) -> [[f64; 4]; 3] {
    let at = |b: f64| -> Point {
        let mut p = [0.0; 3];
        for (c, q) in poly.iter().zip(p.iter_mut()) {
            *q = c[0] + b * (c[1] + b * (c[2] + b * c[3]));
        }
        p
    };
    let mut cum = [0.0f64; ARC_CHORDS + 1];
    let mut slope = [0.0f64; ARC_CHORDS + 1];
    let mut lens = [0.0f64; ARC_CHORDS + 1];
    let mut units = [[0.0f64; 3]; ARC_CHORDS + 1];
    let mut q = first;
    for k in 1..=ARC_CHORDS {
        let p = at(k as f64 / ARC_CHORDS as f64);
        let len = dist2(q, p).sqrt();
        cum[k] = cum[k - 1] + len;
        lens[k] = len;
        if len > 0.0 {
            slope[k] = 1.0 / (len * ARC_CHORDS as f64);
            units[k] = [0, 1, 2].map(|c| (p[c] - q[c]) / len);
        }
        q = p;
    }
    let arc = cum[ARC_CHORDS];
    let step = arc / n as f64;
    let mut g = [[0.0f64; 4]; 3];
    // Adjoints of the step, of each cumulative length and of each chord's slope.
    let (mut a_step, mut a_cum, mut a_sl) =
        (0.0, [0.0f64; ARC_CHORDS + 1], [0.0f64; ARC_CHORDS + 1]);
    let mut j = 1;
    for seg in 1..=ARC_CHORDS {
        let end = chord_end(&cum, seg, step, j, n);
        let b0 = (seg - 1) as f64 / ARC_CHORDS as f64;
        let (c0, sl) = (cum[seg - 1], slope[seg]);
        for jj in j..end {
            let idx = jj as f64;
            let b = b0 + (step * idx - c0) * sl;
            let gs = grad[jj - 1];
            let mut s_b = 0.0;
            for c in 0..3 {
                let pc = &poly[c];
                g[c][0] += gs[c];
                g[c][1] += gs[c] * b;
                g[c][2] += gs[c] * b * b;
                g[c][3] += gs[c] * b * b * b;
                s_b += gs[c] * (pc[1] + b * (2.0 * pc[2] + 3.0 * b * pc[3]));
            }
            a_step += s_b * idx * sl;
            a_cum[seg - 1] -= s_b * sl;
            a_sl[seg] += s_b * (step * idx - c0);
        }
        j = end;
    }
    // Each chord length feeds the step (through the arc), every later cumulative length,
    // and its own slope.
    let mut later = 0.0;
    let mut a_len = [0.0f64; ARC_CHORDS + 1];
    for k in (1..=ARC_CHORDS).rev() {
        // cum[s] for s >= k holds lens[k]; a_cum[ARC_CHORDS] is never read.
        if k < ARC_CHORDS {
            later += a_cum[k];
        }
        a_len[k] = a_step / n as f64 + later;
        if lens[k] > 0.0 {
            a_len[k] -= slope[k] / lens[k] * a_sl[k];
        }
    }
    for k in 1..=ARC_CHORDS {
        let (b1, b0) = (
            k as f64 / ARC_CHORDS as f64,
            (k - 1) as f64 / ARC_CHORDS as f64,
        );
        // d(q_k - q_{k-1}) / d poly[c][p] = b1^p - b0^p (0 for the constant term).
        let w = [0.0, b1 - b0, b1 * b1 - b0 * b0, b1 * b1 * b1 - b0 * b0 * b0];
        for c in 0..3 {
            for p in 0..4 {
                g[c][p] += a_len[k] * units[k][c] * w[p];
            }
        }
    }
    g
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// A linear function of the samples, `sum_j w_j . S_j` with random weights: its
    /// gradient with respect to the knots against central differences, every knot
    /// coordinate, where no piece's sample count changes.
    #[test]
    fn matches_central_differences() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(11);
        for _ in 0..20 {
            let n = rng.gen_range(2..8);
            let knots: Vec<Point> = (0..n)
                .map(|i| {
                    [
                        i as f64 * 1000.0 + rng.gen_range(-300.0..300.0),
                        rng.gen_range(-800.0..800.0),
                        rng.gen_range(0.0..400.0),
                    ]
                })
                .collect();
            let spacing = rng.gen_range(20.0..120.0);
            let mut s = Sampler::new();
            let count = s.sample_arrays(&knots, spacing).len();
            let w: Vec<Point> = (0..count)
                .map(|_| [0, 1, 2].map(|_| rng.gen_range(-1.0..1.0)))
                .collect();
            let f = |s: &mut Sampler, k: &[Point]| -> Option<f64> {
                let out = s.sample_arrays(k, spacing);
                (out.len() == count).then(|| {
                    (0..count)
                        .map(|j| {
                            let p = out.point(j);
                            (0..3).map(|c| w[j][c] * p[c]).sum::<f64>()
                        })
                        .sum()
                })
            };
            s.sample_arrays(&knots, spacing);
            let g = s.pullback(&knots, &w);
            for i in 0..n {
                for c in 0..3 {
                    let h = 1e-4;
                    let mut up = knots.clone();
                    up[i][c] += h;
                    let mut down = knots.clone();
                    down[i][c] -= h;
                    let (Some(a), Some(b)) = (f(&mut s, &up), f(&mut s, &down)) else {
                        continue;
                    };
                    let fd = (a - b) / (2.0 * h);
                    assert!(
                        (fd - g[i][c]).abs() <= 1e-6 * fd.abs().max(1.0),
                        "knot {i} coordinate {c}: {} against {fd}",
                        g[i][c]
                    );
                }
            }
        }
    }
}
