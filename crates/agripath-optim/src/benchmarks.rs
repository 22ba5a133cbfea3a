//! The research baselines (JADE, L-SHADE, IPOP-CMA-ES) against the behaviour their papers
//! report on the standard test functions, at stated budgets: shifted sphere, Rosenbrock
//! and Rastrigin in 10 dimensions over `[-5, 5]^10`, seeds 1 to 3.

use super::*;

#[derive(Clone, Copy)]
enum F {
    Sphere,
    Rosenbrock,
    Rastrigin,
}

struct Function {
    f: F,
    b: Bounds,
}

/// The optimum's offset from the origin, so that no optimizer gains from the centre.
const SHIFT: [f64; 10] = [1.2, -0.7, 2.1, 0.4, -1.9, 0.8, -0.3, 1.6, -2.4, 0.5];

impl Objective for Function {
    fn bounds(&self) -> &Bounds {
        &self.b
    }
    fn cost(&self, x: &[f64]) -> f64 {
        let z: Vec<f64> = x.iter().zip(SHIFT).map(|(v, s)| v - s).collect();
        match self.f {
            F::Sphere => z.iter().map(|v| v * v).sum(),
            // Minimum 0 at z = (1, ..., 1), i.e. x = shift + 1.
            F::Rosenbrock => z
                .windows(2)
                .map(|w| {
                    let (a, b) = (w[0] + 1.0, w[1] + 1.0);
                    100.0 * (b - a * a).powi(2) + (1.0 - a).powi(2)
                })
                .sum(),
            F::Rastrigin => {
                10.0 * z.len() as f64
                    + z.iter()
                        .map(|v| v * v - 10.0 * (2.0 * std::f64::consts::PI * v).cos())
                        .sum::<f64>()
            }
        }
    }
}

fn best_of(alg: Method, f: F, budget: u64, seed: u64) -> f64 {
    let obj = Function {
        f,
        b: Bounds::new(vec![-5.0; 10], vec![5.0; 10]),
    };
    // 10 variables, read as 4 control points of 3 (as the planner sizes L-SHADE and
    // CMA-ES): the published population sizes follow from the dimension.
    let settings = Settings::published(100, 3 * 10usize.div_ceil(3));
    let mut opt = build(alg, &settings);
    let limits = RunLimits {
        iterations: iterations_for_budget(alg, &settings, budget),
        max_evaluations: Some(budget),
        convergence_tol: 1e-3,
        time_limit_s: None,
    };
    let r = run(opt.as_mut(), &obj, limits, seed, &mut ());
    assert!(
        r.evaluations <= budget,
        "{alg}: {} > {budget}",
        r.evaluations
    );
    r.best_cost
}

fn check(alg: Method, f: F, budget: u64, below: f64) {
    for seed in 1..=3 {
        let c = best_of(alg, f, budget, seed);
        assert!(
            c < below,
            "{alg} seed {seed}: {c} >= {below} at {budget} evaluations"
        );
    }
}

#[test]
fn cmaes_is_fast_on_smooth_functions_and_restarts_on_rastrigin() {
    // The tutorial's CMA-ES reaches 1e-10 on the 10-D sphere in about 1,500 evaluations
    // and on Rosenbrock in under 10,000 (Hansen 2016, Fig. 4 and its tables).
    check(Method::Cmaes, F::Sphere, 3_000, 1e-10);
    check(Method::Cmaes, F::Rosenbrock, 20_000, 1e-8);
    // IPOP's growing populations find Rastrigin's global basin (Auger and Hansen 2005).
    check(Method::Cmaes, F::Rastrigin, 100_000, 1e-6);
}

#[test]
fn lshade_solves_the_three_at_the_cec_budget() {
    // CEC 2014 budget: 10,000 x D evaluations; L-SHADE's reported errors on the sphere
    // and Rastrigin in 10 D are 0.
    check(Method::Lshade, F::Sphere, 100_000, 1e-8);
    check(Method::Lshade, F::Rastrigin, 100_000, 1e-6);
    check(Method::Lshade, F::Rosenbrock, 100_000, 1e-6);
}

#[test]
fn jade_solves_sphere_and_rastrigin() {
    check(Method::Jade, F::Sphere, 50_000, 1e-8);
    check(Method::Jade, F::Rastrigin, 100_000, 1e-6);
    check(Method::Jade, F::Rosenbrock, 100_000, 1e-6);
}

#[test]
fn every_baseline_is_deterministic_and_counts_every_evaluation() {
    for alg in [Method::Jade, Method::Lshade, Method::Cmaes] {
        let a = best_of(alg, F::Rastrigin, 5_000, 9);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .expect("pool");
        let b = pool.install(|| best_of(alg, F::Rastrigin, 5_000, 9));
        assert_eq!(a.to_bits(), b.to_bits(), "{alg}");
    }
}
