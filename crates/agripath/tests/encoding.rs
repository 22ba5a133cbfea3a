//! The spherical-vector encoding of SPSO against the Cartesian one.

use std::f64::consts::FRAC_PI_4;

use agripath::model::problem::{Encoding, Problem};
use agripath::optim::Objective;

fn paper() -> Problem {
    Problem::new(&agripath_scenario::builtin("paper").expect("built-in")).expect("valid")
}

#[test]
fn spherical_straight_line_decodes_onto_the_straight_line() {
    let cart = paper();
    let sph = cart.with_encoding(Encoding::Spherical);
    let a = cart.knots(&cart.straight_line());
    let b = sph.knots(&sph.straight_line());
    for (p, q) in a.iter().zip(&b) {
        for k in 0..3 {
            assert!((p[k] - q[k]).abs() < 1e-6, "{p:?} vs {q:?}");
        }
    }
    assert!((cart.cost(&cart.straight_line()) - sph.cost(&sph.straight_line())).abs() < 1e-6);
}

#[test]
fn spherical_bounds_follow_the_reference_code() {
    let sph = paper().with_encoding(Encoding::Spherical);
    let b = sph.bounds();
    let sg = (14_000.0f64.powi(2) + 5_000.0f64.powi(2) + 800.0f64.powi(2)).sqrt();
    let az = (-5_000.0f64).atan2(14_000.0);
    assert!((b.hi()[0] - 2.0 * sg / 3.0).abs() < 1e-9);
    assert_eq!(b.lo()[0], 0.0);
    assert!((b.hi()[1] - FRAC_PI_4).abs() < 1e-12 && (b.lo()[1] + FRAC_PI_4).abs() < 1e-12);
    assert!((b.lo()[2] - (az - FRAC_PI_4)).abs() < 1e-12);
    // One node of length r at elevation e and azimuth a from the start.
    let x = [1000.0, 0.3, az, 0.0, 0.0, az, 0.0, 0.0, az];
    let k = sph.knots(&x);
    let s = [6000.0, 15000.0, 200.0];
    let h = 1000.0 * 0.3f64.cos();
    assert!((k[1][0] - (s[0] + h * az.cos())).abs() < 1e-9);
    assert!((k[1][1] - (s[1] + h * az.sin())).abs() < 1e-9);
    assert!((k[1][2] - (s[2] + 1000.0 * 0.3f64.sin())).abs() < 1e-9);
    // Zero-length nodes stay at the previous point.
    assert_eq!(k[2], k[1]);
}

#[test]
fn a_polyline_encodes_to_control_points_at_even_fractions_of_its_length() {
    let cart = paper();
    let sph = cart.with_encoding(Encoding::Spherical);
    let s = [6000.0, 15000.0, 200.0];
    let g = [20000.0, 10000.0, 1000.0];
    // The straight line as a two-point polyline is the straight line.
    for p in [&cart, &sph] {
        let a = p.knots(&p.straight_line());
        let b = p.knots(&p.encode_polyline(&[s, g]));
        for (u, v) in a.iter().zip(&b) {
            for k in 0..3 {
                assert!((u[k] - v[k]).abs() < 1e-6, "{u:?} vs {v:?}");
            }
        }
    }
    // A dog-leg through a corner: three control points at 1/4, 2/4, 3/4 of its length.
    let c = [6000.0, 5000.0, 200.0];
    let l1 = 10_000.0;
    let l2 = (14_000.0f64.powi(2) + 5_000.0f64.powi(2) + 800.0f64.powi(2)).sqrt();
    let total = l1 + l2;
    let on = |at: f64| -> [f64; 3] {
        if at <= l1 {
            [6000.0, 15000.0 - at, 200.0]
        } else {
            let t = (at - l1) / l2;
            [
                c[0] + t * (g[0] - c[0]),
                c[1] + t * (g[1] - c[1]),
                c[2] + t * (g[2] - c[2]),
            ]
        }
    };
    for p in [&cart, &sph] {
        let k = p.knots(&p.encode_polyline(&[s, c, g]));
        for (i, got) in k[1..4].iter().enumerate() {
            let want = on(total * (i + 1) as f64 / 4.0);
            for d in 0..3 {
                assert!((got[d] - want[d]).abs() < 1e-6, "{i}: {got:?} vs {want:?}");
            }
        }
    }
}
