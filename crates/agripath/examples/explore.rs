//! Scratch exploration of the paper scenario (not shipped).
use agripath::optim::Objective;
use agripath::{Algorithm, Planner};
use std::time::Instant;

fn main() {
    let s = agripath_scenario::builtin("paper").unwrap();
    let planner = Planner::new(s).unwrap();
    let pr = planner.problem();
    let e = pr.evaluate_full(&pr.straight_line());
    println!(
        "straight: feasible {} cost {:?}",
        !e.raw.infeasible, e.breakdown
    );
    for v in &e.violations {
        println!("  {}", v.message);
    }
    let t = &pr.cost.world.terrain;
    println!(
        "ground start {:.1} goal {:.1} bound {:.3}",
        t.height(6000., 15000.),
        t.height(20000., 10000.),
        pr.cost.world.field.error_bound()
    );
    // time one evaluation
    let x = pr.straight_line();
    let n = 20000;
    let t0 = Instant::now();
    let mut acc = 0.0;
    for _ in 0..n {
        acc += pr.cost(&x);
    }
    println!(
        "eval {:.2} us ({} samples)",
        t0.elapsed().as_secs_f64() / n as f64 * 1e6,
        pr.path(&x).len()
    );
    let seeds: u64 = std::env::args()
        .nth(1)
        .map(|a| a.parse().unwrap())
        .unwrap_or(10);
    for alg in [Algorithm::Pso, Algorithm::Cgpso] {
        let mut costs = vec![];
        let mut feas = 0;
        let mut lens = vec![];
        let mut tt = 0.0;
        let mut conv = vec![];
        for seed in 1..=seeds {
            let p = planner.plan_with(alg, seed, &mut ());
            costs.push(p.cost.total);
            lens.push(p.length_m);
            if p.feasible {
                feas += 1;
            }
            tt += p.time_s;
            conv.push(p.converged_iteration as f64);
        }
        let c = agripath::stats::Summary::of(&costs).unwrap();
        let l = agripath::stats::Summary::of(&lens).unwrap();
        let cv = agripath::stats::Summary::of(&conv).unwrap();
        let p = planner.plan_with(alg, 1, &mut ());
        ascii(&planner, &p.path);
        println!(
            "cp {:?} maxalt {:.0} samples {}",
            p.control_points,
            p.max_altitude_m,
            p.path.len()
        );
        println!("{}: cost mean {:.4} std {:.4} best {:.4} worst {:.4} | len {:.0} | feas {}/{} | conv it {:.1} | {:.1} ms/run", alg.name(), c.mean, c.std, c.best, c.worst, l.mean, feas, seeds, cv.mean, tt/seeds as f64*1e3);
    }
    let _ = acc;
}

#[allow(dead_code)]
pub fn ascii(planner: &Planner, path: &[[f64; 3]]) {
    let pr = planner.problem();
    let t = &pr.cost.world.terrain;
    let cols = 80;
    let rows = 40;
    let mut grid = vec![vec![' '; cols]; rows];
    for r in 0..rows {
        for c in 0..cols {
            let x = (c as f64 + 0.5) * 20000.0 / cols as f64;
            let y = 20000.0 - (r as f64 + 0.5) * 20000.0 / rows as f64;
            let h = t.height(x, y);
            grid[r][c] = if h > 1950.0 {
                '#'
            } else if h > 1500.0 {
                '%'
            } else if h > 1000.0 {
                '+'
            } else if h > 500.0 {
                '-'
            } else if h > 200.0 {
                '.'
            } else {
                ' '
            };
            for cy in &pr.cost.world.cylinders {
                if ((x - cy.center[0]).powi(2) + (y - cy.center[1]).powi(2)).sqrt() < cy.radius_m {
                    grid[r][c] = 'C';
                }
            }
            for ra in &pr.cost.world.radars {
                let d = ((x - ra.center[0]).powi(2) + (y - ra.center[1]).powi(2)).sqrt();
                if (d - ra.range_m).abs() < 150.0 {
                    grid[r][c] = 'r';
                }
            }
        }
    }
    for p in path {
        let c = (p[0] / 20000.0 * cols as f64) as usize;
        let r = ((20000.0 - p[1]) / 20000.0 * rows as f64) as usize;
        if c < cols && r < rows {
            grid[r][c] = '*';
        }
    }
    for row in grid {
        println!("|{}|", row.into_iter().collect::<String>());
    }
}
