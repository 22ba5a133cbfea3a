//! Comparisons for the vectorised hot path.
//!
//! `f64::max` and `f64::min` promise IEEE `maxNum` semantics (a NaN operand is ignored),
//! which x86 has no single instruction for: each becomes a compare, a max and a blend.
//! These helpers are plain compare-and-select, which the compiler turns into one `maxpd` or
//! `minpd` per lane. They give the same values as the `f64` methods wherever the first
//! operand is not NaN (the hot path's running extremes and constants), up to the sign of a
//! zero result, which no sum or comparison of the cost model can see.

/// `v.max(0.0)`: `v` where positive, else 0 (NaN gives 0, as `f64::max` does).
#[inline(always)]
pub(crate) fn pos(v: f64) -> f64 {
    if v > 0.0 {
        v
    } else {
        0.0
    }
}

/// `a.min(b)` for `a` not NaN: `b` if it is smaller, else `a` (a NaN `b` gives `a`).
#[inline(always)]
pub(crate) fn min(a: f64, b: f64) -> f64 {
    if b < a {
        b
    } else {
        a
    }
}

/// `a.max(b)` for `a` not NaN: `b` if it is larger, else `a` (a NaN `b` gives `a`).
#[inline(always)]
pub(crate) fn max(a: f64, b: f64) -> f64 {
    if b > a {
        b
    } else {
        a
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn agree_with_the_f64_methods() {
        let values = [
            -3.5,
            -0.0,
            0.0,
            1e-300,
            2.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ];
        for &a in &values {
            assert_eq!(pos(a), a.max(0.0), "pos({a})");
            for &b in &values {
                if a.is_nan() {
                    continue;
                }
                // Equal as numbers (a zero's sign may differ).
                assert!(min(a, b) == a.min(b), "min({a}, {b})");
                assert!(max(a, b) == a.max(b), "max({a}, {b})");
            }
        }
    }
}
