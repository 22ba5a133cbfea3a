//! The cost's gradient against central finite differences of the cost itself, term by term,
//! on random decision vectors of every kind of world: Gaussian mountains with radars and
//! cylinders (`paper`), a DEM with cylinders, scanned obstacles (`inspection`), a transit's
//! own height floor, and both encodings.
//!
//! Every term is smooth but on a set of measure zero (the kinks of `max(0, v)`, a DEM
//! block's edge, a change in a piece's sample count), so a difference that straddles one
//! can disagree: a check that fails at one step is tried at a step ten and a hundred times
//! smaller, and only a disagreement at all three fails the test. A wrong derivative
//! disagrees at every step.

use agripath::model::problem::{Encoding, Problem};
use agripath::optim::Objective;
use agripath::path::Point;
use rand::{Rng, SeedableRng};

fn scenario(name: &str) -> Problem {
    let loaded = if name.ends_with(".toml") {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../..")
            .join(name);
        agripath_scenario::load(&path).expect("loads")
    } else {
        agripath_scenario::builtin(name).expect("built-in")
    };
    Problem::new(&loaded).expect("valid")
}

/// The five terms of the breakdown at `x`, the penalty without its fixed step.
fn terms(p: &Problem, x: &[f64]) -> [f64; 5] {
    let e = p.evaluate_full(x);
    let b = e.breakdown;
    let w = p.cost.weights;
    [
        b.length,
        b.collision,
        b.threat,
        b.elevation,
        w.penalty * e.raw.violation,
    ]
}

const NAMES: [&str; 5] = ["length", "collision", "threat", "elevation", "penalty"];

/// Checks every term's directional derivative along random directions at `x`; returns how
/// many (term, direction) pairs had a non-zero derivative (what the test covered).
fn check(p: &Problem, x: &[f64], rng: &mut impl Rng, what: &str) -> [usize; 5] {
    let g = p.gradient(x);
    let lo = p.bounds().lo().to_vec();
    let hi = p.bounds().hi().to_vec();
    let mut covered = [0usize; 5];
    for _ in 0..4 {
        // A direction scaled to each variable's range.
        let v: Vec<f64> = (0..x.len())
            .map(|i| rng.gen_range(-1.0..1.0) * (hi[i] - lo[i]))
            .collect();
        for t in 0..5 {
            let analytic: f64 = g.terms[t].iter().zip(&v).map(|(a, b)| a * b).sum();
            let mut ok = false;
            let mut seen = Vec::new();
            for h in [1e-7, 1e-8, 1e-9] {
                let at =
                    |s: f64| -> Vec<f64> { x.iter().zip(&v).map(|(a, b)| a + s * b).collect() };
                let fd = (terms(p, &at(h))[t] - terms(p, &at(-h))[t]) / (2.0 * h);
                // Below 1e-3 (per unit of the direction), rounding of the cost dominates.
                let scale = analytic.abs().max(fd.abs()).max(1e-3);
                seen.push(fd);
                if (fd - analytic).abs() <= 5e-5 * scale {
                    ok = true;
                    break;
                }
            }
            assert!(
                ok,
                "{what}: the {} term's derivative {analytic} against finite differences {seen:?}",
                NAMES[t]
            );
            if analytic != 0.0 {
                covered[t] += 1;
            }
        }
    }
    covered
}

/// Random vectors within the bounds, and vectors near the straight line (the first kind
/// breaks many rules, the second follows the ground).
fn vectors(p: &Problem, rng: &mut impl Rng, n: usize) -> Vec<Vec<f64>> {
    let (lo, hi) = (p.bounds().lo().to_vec(), p.bounds().hi().to_vec());
    let line = p.straight_line();
    (0..n)
        .map(|k| {
            (0..lo.len())
                .map(|i| {
                    if k % 2 == 0 {
                        rng.gen_range(lo[i]..hi[i])
                    } else {
                        let r = 0.05 * (hi[i] - lo[i]);
                        (line[i] + rng.gen_range(-r..r)).clamp(lo[i], hi[i])
                    }
                })
                .collect()
        })
        .collect()
}

fn run(p: &Problem, what: &str, seed: u64, n: usize) -> [usize; 5] {
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let mut covered = [0usize; 5];
    for x in vectors(p, &mut rng, n) {
        let c = check(p, &x, &mut rng, what);
        for t in 0..5 {
            covered[t] += c[t];
        }
    }
    covered
}

#[test]
fn gaussian_mountains_radars_and_cylinders() {
    let p = scenario("paper");
    let c = run(&p, "paper", 1, 12);
    // Every term was exercised somewhere.
    assert!(
        c.iter().all(|&n| n > 0),
        "terms with a non-zero derivative: {c:?}"
    );
}

#[test]
fn spherical_encoding() {
    let p = scenario("paper").with_encoding(Encoding::Spherical);
    let c = run(&p, "paper, spherical", 2, 10);
    assert!(c[0] > 0 && c[4] > 0, "{c:?}");
}

#[test]
fn dem_with_cylinders() {
    let p = scenario("scenarios/spso-christmas-metres.toml");
    assert!(p.cost.world.terrain.dem().is_some(), "a DEM world");
    let c = run(&p, "spso-christmas-metres", 3, 10);
    assert!(c[0] > 0 && c[1] > 0 && c[4] > 0, "{c:?}");
}

#[test]
fn scanned_obstacles() {
    let base = scenario("inspection");
    let grid = base.cost.world.obstacles.clone().expect("a scan");
    // A leg straight through an occupied voxel, 300 m each side of it.
    let centres = grid.occupied_centres();
    let c = centres[centres.len() / 2];
    let start: Point = [c[0] - 300.0, c[1] - 40.0, c[2]];
    let goal: Point = [c[0] + 300.0, c[1] + 40.0, c[2]];
    let p = base.with_endpoints(start, goal, 1e6);
    let mut rng = rand::rngs::StdRng::seed_from_u64(4);
    let (mut hits, mut hits_checked) = (0, 0);
    for k in 0..12 {
        // Control points on the line, jittered by up to 6 m: through the obstacle.
        let n = p.control_points();
        let x: Vec<f64> = (0..n)
            .flat_map(|i| {
                let f = (i + 1) as f64 / (n + 1) as f64;
                let j = if k == 0 { 0.0 } else { 6.0 };
                let mut q = [0.0; 3];
                for c in 0..3 {
                    q[c] = start[c] + f * (goal[c] - start[c]) + rng.gen_range(-j..=j);
                }
                q
            })
            .collect();
        let path = p.path(&x);
        let touches = path
            .windows(2)
            .any(|w| grid.segment_penetration(w[0], w[1]).0 > 0.0);
        hits += usize::from(touches);
        let covered = check(&p, &x, &mut rng, "inspection scan");
        hits_checked += usize::from(touches && covered[1] > 0);
    }
    assert!(
        hits >= 6 && hits_checked >= 6,
        "{hits} paths met the obstacle, {hits_checked} checked"
    );
}

#[test]
fn transit_floor() {
    let p = scenario("paper").with_transit_floor(150.0);
    let c = run(&p, "paper, transit floor", 5, 8);
    assert!(c[3] > 0 && c[4] > 0, "{c:?}");
}

#[test]
fn the_gradient_of_the_total_is_the_sum_of_the_terms() {
    let p = scenario("paper");
    let mut rng = rand::rngs::StdRng::seed_from_u64(6);
    for x in vectors(&p, &mut rng, 4) {
        let g = p.gradient(&x);
        for i in 0..x.len() {
            let sum: f64 = g.terms.iter().map(|t| t[i]).sum();
            assert!((sum - g.total[i]).abs() <= 1e-9 * sum.abs().max(1.0));
        }
        assert_eq!(g.breakdown.total.to_bits(), p.cost(&x).to_bits());
        // The gradient's pass counts each term as the cost model does.
        let b = g.breakdown;
        let infeasible = p.evaluate_full(&x).raw.infeasible;
        let step = if infeasible {
            p.cost.weights.infeasible
        } else {
            0.0
        };
        let want = [
            b.length,
            b.collision,
            b.threat,
            b.elevation,
            b.penalty - step,
        ];
        for (v, w) in g.values.iter().zip(want) {
            assert!(
                (v - w).abs() <= 1e-9 * w.abs().max(1.0),
                "{:?} vs {want:?}",
                g.values
            );
        }
    }
}

/// The gradient polish's cost (the model with margins, its penalties squared): its value
/// and gradient against central differences of the value.
#[test]
fn the_squared_penalty_with_margins() {
    use agripath::model::cost::Penalty;
    let p = scenario("paper").with_margin(2.0);
    let pen = Penalty::Squared { scale_m: 2.0 };
    let mut rng = rand::rngs::StdRng::seed_from_u64(7);
    let (lo, hi) = (p.bounds().lo().to_vec(), p.bounds().hi().to_vec());
    for x in vectors(&p, &mut rng, 8) {
        let (_, g) = p.cost_gradient(&x, pen);
        let v: Vec<f64> = (0..x.len())
            .map(|i| rng.gen_range(-1.0..1.0) * (hi[i] - lo[i]))
            .collect();
        let analytic: f64 = g.iter().zip(&v).map(|(a, b)| a * b).sum();
        let ok = [1e-7, 1e-8, 1e-9].iter().any(|&h| {
            let at = |s: f64| -> Vec<f64> { x.iter().zip(&v).map(|(a, b)| a + s * b).collect() };
            let fd = (p.cost_gradient(&at(h), pen).0 - p.cost_gradient(&at(-h), pen).0) / (2.0 * h);
            (fd - analytic).abs() <= 5e-5 * analytic.abs().max(fd.abs()).max(1e-3)
        });
        assert!(ok, "the squared penalty's derivative {analytic}");
    }
}
