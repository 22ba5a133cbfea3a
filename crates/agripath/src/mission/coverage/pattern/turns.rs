//! Turns between swaths in the plane: a U-turn or a bulb turn of a radius, and how far
//! along the swaths a turn reaches beyond their ends.

use crate::plane::P2;

/// A turn of radius at least `r` from `e`, heading along the unit vector `t`, to `s`, where
/// the next swath leaves heading `-t`: its horizontal points after `e`, `s` last (module
/// docs of `FieldSpec::turn_radius_m`). With `r = 0`, the straight segment.
pub fn turn(e: P2, t: P2, s: P2, r: f64) -> Vec<P2> {
    if r <= 0.0 {
        return vec![s];
    }
    let n0 = [-t[1], t[0]];
    let rel = [s[0] - e[0], s[1] - e[1]];
    let along = rel[0] * t[0] + rel[1] * t[1];
    let off = rel[0] * n0[0] + rel[1] * n0[1];
    let side = if off < 0.0 { -1.0 } else { 1.0 };
    let n = [n0[0] * side, n0[1] * side];
    let d = off.abs();
    let at = |x: f64, y: f64| -> P2 { [e[0] + x * t[0] + y * n[0], e[1] + x * t[1] + y * n[1]] };
    // Both swath ends reach the apex line.
    let a = along.max(0.0);
    let mut out: Vec<P2> = Vec::new();
    if a > 0.0 {
        out.push(at(a, 0.0));
    }
    // An arc around `c` from angle `from` to `to` (radians, signed sweep), its points after
    // the first, in chords of at most 10 degrees.
    let arc = |c: [f64; 2], from: f64, to: f64, out: &mut Vec<P2>| {
        let steps = (((to - from).abs() / 10f64.to_radians()).ceil() as usize).max(1);
        for k in 1..=steps {
            let th = from + (to - from) * k as f64 / steps as f64;
            out.push(at(c[0] + r * th.cos(), c[1] + r * th.sin()));
        }
    };
    use std::f64::consts::{FRAC_PI_2, PI, TAU};
    if d >= 2.0 * r {
        // U-turn: a quarter circle, straight across, a quarter circle.
        arc([a, r], -FRAC_PI_2, 0.0, &mut out);
        arc([a, d - r], 0.0, FRAC_PI_2, &mut out);
    } else {
        // Bulb: away from the next swath, round a circle tangent to both, back in.
        let (c1, c3) = ([a, -r], [a, d + r]);
        let x = (4.0 * r * r - (d / 2.0 + r).powi(2)).max(0.0).sqrt();
        let c2 = [a + x, d / 2.0];
        let t1 = [(c1[0] + c2[0]) / 2.0, (c1[1] + c2[1]) / 2.0];
        let t2 = [(c3[0] + c2[0]) / 2.0, (c3[1] + c2[1]) / 2.0];
        let th1 = (t1[1] - c1[1]).atan2(t1[0] - c1[0]);
        arc(c1, FRAC_PI_2, th1, &mut out);
        let th2s = th1 + PI;
        let mut th2e = (t2[1] - c2[1]).atan2(t2[0] - c2[0]);
        while th2e <= th2s {
            th2e += TAU;
        }
        arc(c2, th2s, th2e, &mut out);
        let mut th3s = th2e + PI;
        while th3s > -FRAC_PI_2 + TAU {
            th3s -= TAU;
        }
        while th3s < -FRAC_PI_2 {
            th3s += TAU;
        }
        arc(c3, th3s, -FRAC_PI_2, &mut out);
    }
    if a > along + 1e-9 {
        out.push(s);
    } else if let Some(last) = out.last_mut() {
        *last = s;
    }
    out
}
/// How far along the swaths beyond the later of two neighbouring swath ends, `spacing`
/// apart, a turn of radius `r` between them reaches (0 without a radius).
pub fn turn_reach(r: f64, spacing: f64) -> f64 {
    if r <= 0.0 {
        return 0.0;
    }
    [spacing, -spacing]
        .iter()
        .flat_map(|&d| crate::mission::coverage::pattern::turn([0.0, 0.0], [1.0, 0.0], [0.0, d], r))
        .map(|q| q[0])
        .fold(0.0, f64::max)
}
