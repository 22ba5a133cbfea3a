//! Summary statistics over repeated runs.

use serde::Serialize;

/// Mean, standard deviation (sample, n - 1), best (smallest), worst (largest) and median.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Summary {
    /// Arithmetic mean.
    pub mean: f64,
    /// Sample standard deviation; 0 for one value.
    pub std: f64,
    /// Smallest value.
    pub best: f64,
    /// Largest value.
    pub worst: f64,
    /// Median.
    pub median: f64,
}

impl Summary {
    /// Summarises `values`; `None` when empty.
    pub fn of(values: &[f64]) -> Option<Self> {
        if values.is_empty() {
            return None;
        }
        let n = values.len() as f64;
        let mean = values.iter().sum::<f64>() / n;
        let var = if values.len() > 1 {
            values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)
        } else {
            0.0
        };
        let mut sorted = values.to_vec();
        sorted.sort_by(f64::total_cmp);
        let mid = sorted.len() / 2;
        let median = if sorted.len().is_multiple_of(2) {
            0.5 * (sorted[mid - 1] + sorted[mid])
        } else {
            sorted[mid]
        };
        Some(Self {
            mean,
            std: var.sqrt(),
            best: sorted[0],
            worst: sorted[sorted.len() - 1],
            median,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_values() {
        let s = Summary::of(&[4.0, 1.0, 3.0, 2.0]).unwrap();
        assert_eq!(s.mean, 2.5);
        assert_eq!(s.median, 2.5);
        assert_eq!(s.best, 1.0);
        assert_eq!(s.worst, 4.0);
        assert!((s.std - (5.0f64 / 3.0).sqrt()).abs() < 1e-12);
        assert!(Summary::of(&[]).is_none());
    }
}

/// Result of a two-sided Wilcoxon rank-sum (Mann-Whitney U) test of `a` against `b`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RankSum {
    /// U statistic of `a`: pairs (a_i, b_j) with a_i > b_j, ties counting one half.
    pub u: f64,
    /// Standardised statistic (normal approximation, tie and continuity corrected);
    /// negative when `a` tends to be smaller.
    pub z: f64,
    /// Two-sided p-value.
    pub p: f64,
}

/// Two-sided Wilcoxon rank-sum test by the normal approximation (good for samples of about
/// 8 or more each); `None` if either sample is empty.
pub fn rank_sum(a: &[f64], b: &[f64]) -> Option<RankSum> {
    if a.is_empty() || b.is_empty() {
        return None;
    }
    let (n1, n2) = (a.len() as f64, b.len() as f64);
    let mut all: Vec<(f64, bool)> = a
        .iter()
        .map(|&v| (v, true))
        .chain(b.iter().map(|&v| (v, false)))
        .collect();
    all.sort_by(|x, y| x.0.total_cmp(&y.0));
    // Average ranks over ties; collect the tie correction sum of (t^3 - t).
    let mut rank_sum_a = 0.0;
    let mut ties = 0.0;
    let mut i = 0;
    while i < all.len() {
        let mut j = i;
        while j + 1 < all.len() && all[j + 1].0 == all[i].0 {
            j += 1;
        }
        let avg = (i + j) as f64 / 2.0 + 1.0;
        let t = (j - i + 1) as f64;
        ties += t * t * t - t;
        rank_sum_a += all[i..=j].iter().filter(|x| x.1).count() as f64 * avg;
        i = j + 1;
    }
    let u = rank_sum_a - n1 * (n1 + 1.0) / 2.0;
    let mean = n1 * n2 / 2.0;
    let n = n1 + n2;
    let var = n1 * n2 / 12.0 * ((n + 1.0) - ties / (n * (n - 1.0)));
    if var <= 0.0 {
        return Some(RankSum { u, z: 0.0, p: 1.0 });
    }
    let diff = u - mean;
    let corrected = (diff.abs() - 0.5).max(0.0).copysign(diff);
    let z = corrected / var.sqrt();
    let p = erfc(z.abs() / std::f64::consts::SQRT_2).min(1.0);
    Some(RankSum { u, z, p })
}

/// Complementary error function, Chebyshev fit with fractional error below 1.2e-7
/// everywhere (Press et al., Numerical Recipes, section 6.2).
fn erfc(x: f64) -> f64 {
    let z = x.abs();
    let t = 1.0 / (1.0 + 0.5 * z);
    let poly = -z * z - 1.265_512_23
        + t * (1.000_023_68
            + t * (0.374_091_96
                + t * (0.096_784_18
                    + t * (-0.186_288_06
                        + t * (0.278_868_07
                            + t * (-1.135_203_98
                                + t * (1.488_515_87 + t * (-0.822_152_23 + t * 0.170_872_77))))))));
    let r = t * poly.exp();
    if x >= 0.0 {
        r
    } else {
        2.0 - r
    }
}

#[cfg(test)]
mod rank_sum_tests {
    use super::*;

    #[test]
    fn erfc_known_values() {
        assert!((erfc(0.0) - 1.0).abs() < 1e-7);
        assert!((erfc(1.0) - 0.157_299_207_050_285).abs() < 1e-7);
        assert!((erfc(1.959_963_984_540_054 / std::f64::consts::SQRT_2) - 0.05).abs() < 1e-7);
    }

    #[test]
    fn separated_samples_are_significant() {
        let a: Vec<f64> = (0..10).map(|i| i as f64).collect();
        let b: Vec<f64> = (0..10).map(|i| 100.0 + i as f64).collect();
        let r = rank_sum(&a, &b).unwrap();
        assert_eq!(r.u, 0.0);
        assert!(r.z < 0.0);
        // Exact two-sided p for complete separation of 10 vs 10 is 1.08e-5; the normal
        // approximation gives about 1.8e-4.
        assert!(r.p < 5e-4, "{}", r.p);
        let same = rank_sum(&a, &a).unwrap();
        assert!(same.p > 0.9);
    }

    #[test]
    fn textbook_example() {
        // U = 5 (5 > 4; 9 > 4, 6, 7, 8); with continuity correction
        // z = (5 - 12.5 + 0.5) / sqrt(5 * 5 * 11 / 12) = -1.46225 and p = 0.143672.
        let a = [1.0, 2.0, 3.0, 5.0, 9.0];
        let b = [4.0, 6.0, 7.0, 8.0, 10.0];
        let r = rank_sum(&a, &b).unwrap();
        assert_eq!(r.u, 5.0);
        assert!((r.z + 1.462_25).abs() < 1e-5, "{}", r.z);
        assert!((r.p - 0.143_672).abs() < 1e-6, "{}", r.p);
    }
}
