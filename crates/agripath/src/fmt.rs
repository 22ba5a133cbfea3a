//! Numbers in messages and tables: short enough to read whatever a user typed.
//!
//! A scenario value echoed back in an error (`got 1e308`) or a table cell must not print
//! 309 digits; [`num`] keeps ordinary values as typed and writes the rest in scientific
//! notation with four significant digits.

/// `v` for a person: as Rust prints it when that is short (`30`, `0.25`, `-450`), else
/// rounded to six significant digits (`0.333333`), else in scientific notation (`1e308`,
/// `1.235e-7`); non-finite values as `NaN`, `inf`, `-inf`.
pub fn num(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    let plain = format!("{v}");
    if plain.len() <= 12 {
        return plain;
    }
    let a = v.abs();
    if (1e-4..1e9).contains(&a) {
        // Six significant digits, trailing zeros dropped.
        let decimals = (5 - a.log10().floor() as i32).max(0) as usize;
        let s = format!("{v:.decimals$}");
        let s = if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        };
        return s;
    }
    let s = format!("{v:.3e}");
    // 1.000e308 -> 1e308, 1.230e-7 -> 1.23e-7.
    match s.split_once('e') {
        Some((m, e)) if m.contains('.') => {
            format!("{}e{e}", m.trim_end_matches('0').trim_end_matches('.'))
        }
        _ => s,
    }
}

/// `v` for a message that sets it beside `bound`: as [`num`], with as many digits as it
/// takes to tell them apart where [`num`] would print both alike ("at most 1e12, got
/// 1.0000001e12", not "got 1e12").
pub fn num_beside(v: f64, bound: f64) -> String {
    let short = num(v);
    if v == bound || short != num(bound) || !v.is_finite() {
        return short;
    }
    let digits = format!("{v:e}");
    match digits.split_once('e') {
        Some((m, "0")) => m.to_string(),
        _ => digits,
    }
}

/// An angle in degrees reduced to `[0, 360)`, for messages and reports.
pub fn heading(deg: f64) -> f64 {
    let r = deg.rem_euclid(360.0);
    // rem_euclid can round up to 360 for tiny negative inputs.
    if r >= 360.0 {
        0.0
    } else {
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_values_stay_as_typed_and_long_ones_shrink() {
        assert_eq!(num(30.0), "30");
        assert_eq!(num(-450.0), "-450");
        assert_eq!(num(0.25), "0.25");
        assert_eq!(num(1e308), "1e308");
        assert_eq!(num(-1.0e200), "-1e200");
        assert_eq!(num(1.0 / 3.0), "0.333333");
        assert_eq!(num(123456.789012), "123457");
        assert_eq!(num(1.234567e-7), "1.235e-7");
        assert_eq!(num(f64::NAN), "NaN");
        assert_eq!(num(f64::INFINITY), "inf");
        assert!(num(f64::MAX).len() < 12);
    }

    #[test]
    fn headings_are_reduced_modulo_360() {
        assert_eq!(heading(370.0), 10.0);
        assert_eq!(heading(-90.0), 270.0);
        assert_eq!(heading(720.0), 0.0);
        assert!(heading(-1e-20) < 360.0);
        assert!((0.0..360.0).contains(&heading(1e300)));
    }
}
