//! The run loop and every optimizer on small functions: budgets, determinism, warm starts,
//! time limits, convergence.

use super::*;

/// A shifted sphere: minimum 0 at (0.3, -0.2, 0.7, ...).
struct Sphere {
    b: Bounds,
}
impl Objective for Sphere {
    fn bounds(&self) -> &Bounds {
        &self.b
    }
    fn cost(&self, x: &[f64]) -> f64 {
        let c = [0.3, -0.2, 0.7];
        x.iter()
            .enumerate()
            .map(|(i, v)| (v - c[i % 3]).powi(2))
            .sum()
    }
}

fn sphere(d: usize) -> Sphere {
    Sphere {
        b: Bounds::new(vec![-5.0; d], vec![5.0; d]),
    }
}

#[test]
fn both_optimizers_solve_a_sphere() {
    let obj = sphere(6);
    let spec = Settings::published(100, 9);
    for alg in Method::ALL {
        let mut opt = build(alg, &spec);
        let limits = RunLimits {
            iterations: 200,
            max_evaluations: None,
            convergence_tol: 1e-3,
            time_limit_s: None,
        };
        let r = run(opt.as_mut(), &obj, limits, 7, &mut ());
        assert!(r.best_cost < 1e-3, "{}: {}", alg.name(), r.best_cost);
        assert!(r.history.windows(2).all(|w| w[1] <= w[0]));
        assert!(r.best_x.iter().all(|v| (-5.0..=5.0).contains(v)));
    }
}

#[test]
fn evaluation_counts_and_budget() {
    let obj = sphere(3);
    let spec = Settings::published(10, 9);
    let mut opt = build(Method::Pso, &spec);
    let limits = RunLimits {
        iterations: 50,
        max_evaluations: Some(105),
        convergence_tol: 1e-3,
        time_limit_s: None,
    };
    let r = run(opt.as_mut(), &obj, limits, 1, &mut ());
    // 10 initial + 9 iterations of 10 = 100; a tenth would reach 110 > 105.
    assert_eq!(r.termination, Termination::MaxEvaluations);
    assert_eq!(r.evaluations, 100);
    assert_eq!(r.iterations, 9);
}

/// A sphere that answers NaN left of 0 and +inf right of 3 in its first coordinate.
struct Poisoned(Sphere);
impl Objective for Poisoned {
    fn bounds(&self) -> &Bounds {
        self.0.bounds()
    }
    fn cost(&self, x: &[f64]) -> f64 {
        if x[0] < 0.0 {
            f64::NAN
        } else if x[0] > 3.0 {
            f64::INFINITY
        } else {
            self.0.cost(x)
        }
    }
}

#[test]
fn non_finite_costs_never_win() {
    let obj = Poisoned(sphere(4));
    for alg in Method::ALL {
        let mut opt = build(alg, &Settings::published(100, 9));
        let limits = RunLimits {
            iterations: 30,
            max_evaluations: None,
            convergence_tol: 1e-3,
            time_limit_s: None,
        };
        let r = run(opt.as_mut(), &obj, limits, 3, &mut ());
        assert!(r.best_cost.is_finite() && r.best_cost < NON_FINITE_COST);
        assert!(
            (0.0..=3.0).contains(&r.best_x[0]),
            "{}: {:?}",
            alg.name(),
            r.best_x
        );
        assert!(r.history.iter().all(|c| c.is_finite()));
    }
}

/// A sphere that takes a millisecond per evaluation.
struct Slow(Sphere);
impl Objective for Slow {
    fn bounds(&self) -> &Bounds {
        self.0.bounds()
    }
    fn cost(&self, x: &[f64]) -> f64 {
        std::thread::sleep(std::time::Duration::from_millis(1));
        self.0.cost(x)
    }
}

#[test]
fn a_time_limit_returns_the_best_so_far() {
    let obj = Slow(sphere(3));
    let spec = Settings::published(10, 9);
    let mut opt = build(Method::Pso, &spec);
    let limits = RunLimits {
        iterations: 100_000,
        max_evaluations: None,
        convergence_tol: 1e-3,
        time_limit_s: Some(0.05),
    };
    let r = run(opt.as_mut(), &obj, limits, 1, &mut ());
    assert_eq!(r.termination, Termination::TimeLimit);
    assert!(r.iterations < 100_000);
    assert_eq!(r.history.len(), r.iterations);
    assert_eq!(r.best_cost, *r.history.last().unwrap_or(&r.best_cost));
}

#[test]
fn zero_iterations_return_the_initial_best() {
    let obj = sphere(3);
    let mut opt = build(Method::Cgpso, &Settings::published(100, 9));
    let limits = RunLimits {
        iterations: 0,
        max_evaluations: None,
        convergence_tol: 1e-3,
        time_limit_s: None,
    };
    let r = run(opt.as_mut(), &obj, limits, 1, &mut ());
    assert_eq!(r.iterations, 0);
    assert_eq!(r.converged_iteration, 0);
    assert_eq!(r.evaluations, 100);
    assert!(r.best_cost.is_finite());
}

#[test]
fn a_warm_start_is_never_lost_and_changes_nothing_else() {
    let obj = sphere(6);
    let spec = Settings::published(100, 9);
    let limits = RunLimits {
        iterations: 3,
        max_evaluations: None,
        convergence_tol: 1e-3,
        time_limit_s: None,
    };
    // A point near the optimum, one outside the box (clamped) and one of the wrong
    // length (skipped).
    let good = vec![0.31, -0.2, 0.7, 0.3, -0.21, 0.7];
    let far = vec![9.0; 6];
    let initial = [vec![1.0; 4], far, good.clone()];
    for alg in Method::ALL {
        let cold = run(build(alg, &spec).as_mut(), &obj, limits, 5, &mut ());
        let none = run_warm(build(alg, &spec).as_mut(), &obj, limits, 5, &[], &mut ());
        assert_eq!(cold.best_x, none.best_x, "{}", alg.name());
        let warm = run_warm(
            build(alg, &spec).as_mut(),
            &obj,
            limits,
            5,
            &initial,
            &mut (),
        );
        assert!(
            warm.best_cost <= obj.cost(&good),
            "{}: {} > {}",
            alg.name(),
            warm.best_cost,
            obj.cost(&good)
        );
        assert!(cold.best_cost > obj.cost(&good), "{}", alg.name());
        assert_eq!(warm.evaluations, cold.evaluations);
    }
    let mut flat = vec![0.0; 12];
    place_initial(&mut flat, obj.bounds(), &[vec![9.0; 6]]);
    assert_eq!(
        flat,
        [5.0, 5.0, 5.0, 5.0, 5.0, 5.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    );
}

#[test]
fn the_compass_search_stops_by_its_own_rule() {
    let obj = sphere(6);
    let mut opt = PatternSearch::new(PatternParams::default());
    let limits = RunLimits {
        iterations: 100_000,
        max_evaluations: Some(1_000_000),
        convergence_tol: 1e-3,
        time_limit_s: None,
    };
    let r = run(&mut opt, &obj, limits, 1, &mut ());
    assert_eq!(r.termination, Termination::Converged);
    assert!(r.evaluations < 1_000_000);
    // Steps of 1e-6 of the range 10: within about 1e-5 of the optimum per variable.
    assert!(r.best_cost < 1e-9, "{}", r.best_cost);
    assert!(
        r.evaluations % 13 == 1,
        "whole polls of 2 d + 1 = 13 after the start"
    );
}

#[test]
fn convergence_index() {
    let h = [10.0, 5.0, 2.0, 1.0005, 1.0002, 1.0];
    assert_eq!(converged_index(&h, 1e-3), 3);
    assert_eq!(converged_index(&h, 1e-5), 5);
    assert_eq!(converged_index(&[3.0, 3.0, 3.0], 1e-3), 0);
}

/// A death penalty: 1e10 everywhere but a corner where the first two coordinates exceed
/// 4.5 (a 0.25 % chance for a uniform point), a sphere there.
struct Corner(Sphere);
impl Objective for Corner {
    fn bounds(&self) -> &Bounds {
        &self.0.b
    }
    fn cost(&self, x: &[f64]) -> f64 {
        if x[0] > 4.5 && x[1] > 4.5 {
            x.iter().map(|v| (v - 4.8).powi(2)).sum()
        } else {
            1e10
        }
    }
}

#[test]
fn jade_keeps_its_spread_on_a_plateau_and_finds_the_feasible_corner() {
    let obj = Corner(sphere(6));
    let spec = Settings::published(20, 9);
    let limits = RunLimits {
        iterations: 300,
        max_evaluations: None,
        convergence_tol: 0.0,
        time_limit_s: None,
    };
    let mut found = 0;
    for seed in 1..=10 {
        let mut opt = build(Method::Jade, &spec);
        let r = run(opt.as_mut(), &obj, limits, seed, &mut ());
        // No initial member is feasible on these seeds: the first entry is the initial best.
        assert_eq!(
            r.history[0], 1e10,
            "seed {seed}: an initial member was feasible"
        );
        if r.best_cost < 1e10 {
            found += 1;
        }
    }
    assert!(found >= 9, "feasible on {found} of 10 seeds");
}

/// The corner again, as a problem with a rule: the sphere's cost everywhere, and the
/// violation `(4.5 - x0)+ + (4.5 - x1)+`; the penalty method sees the death penalty.
struct RuledCorner(Sphere);
impl crate::Constrained for RuledCorner {
    fn bounds(&self) -> &Bounds {
        &self.0.b
    }
    fn graded(&self, x: &[f64]) -> (f64, f64) {
        let v = (4.5 - x[0]).max(0.0) + (4.5 - x[1]).max(0.0);
        let c = x.iter().map(|v| (v - 4.8).powi(2)).sum::<f64>();
        (if v > 0.0 { 1e10 } else { c }, v)
    }
}

#[test]
fn every_optimizer_finds_the_corner_under_the_rules_where_the_penalty_leaves_a_plateau() {
    use crate::{Constraints, Handled};
    let problem = RuledCorner(sphere(6));
    let spec = Settings::published(20, 6);
    let limits = RunLimits {
        iterations: 200,
        max_evaluations: Some(4_000),
        convergence_tol: 0.0,
        time_limit_s: None,
    };
    let mut under_penalty = 0;
    for method in Method::ALL {
        let mut found = [0; 3];
        for (k, constraints) in Constraints::ALL.into_iter().enumerate() {
            for seed in 1..=10 {
                let handled = Handled::new(&problem, constraints);
                let mut opt = build(method, &spec);
                let r = run(opt.as_mut(), &handled, limits, seed, &mut ());
                assert!(r.evaluations <= 4_000);
                // The best point by Deb's rules is remembered whatever the method.
                let best = handled.best_x().expect("scored");
                let (c, v) = crate::Constrained::graded(&problem, &best);
                assert_eq!(c, handled.best_cost(), "{method} {constraints}");
                if v == 0.0 {
                    found[k] += 1;
                }
            }
        }
        // Under either rule every optimizer walks down the violation into the corner.
        assert_eq!(found[1], 10, "{method} under feasibility: {found:?}");
        assert_eq!(found[2], 10, "{method} under epsilon: {found:?}");
        assert!(found[0] <= found[1], "{method}: {found:?}");
        under_penalty += found[0];
    }
    // The plateau stops the penalty method on some seeds (48 of the 70 runs found the
    // corner when this was written: PSO 3, CGPSO 4, SPSO 6, L-SHADE 6 of 10).
    assert!(
        under_penalty < 60,
        "{under_penalty} of 70 under the penalty"
    );
}
