//! The paper's experiment (Table 2) over many seeds: PSO against CGPSO (both mutation
//! readings of eq. 14) on the built-in `paper` scenario at the Table 1 settings, with
//! mean/std/best/worst/median and a rank-sum test against PSO.
//!
//! Run with `cargo run --release -p agripath --example paper_experiment -- [RUNS]`
//! (default 30 runs per algorithm, seeds 1..=RUNS). The output is a Markdown table.

use agripath::optim::{self, Cgpso, Optimizer, Pso, RunLimits};
use agripath::stats::{rank_sum, Summary};
use agripath::{MutationMode, Planner};

struct Row {
    name: &'static str,
    cost: Vec<f64>,
    length_km: Vec<f64>,
    conv_it: Vec<f64>,
    conv_s: Vec<f64>,
    total_s: Vec<f64>,
    evaluations: u64,
    feasible: usize,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let runs: u64 = std::env::args().nth(1).map_or(Ok(30), |a| a.parse())?;
    let scenario = agripath_scenario::builtin("paper").ok_or("no built-in `paper`")?;
    let spec = scenario.planner;
    let planner = Planner::new(scenario)?;
    let problem = planner.problem();
    let limits = RunLimits {
        iterations: spec.iterations,
        max_evaluations: None,
        convergence_tol: spec.convergence_tol,
    };
    let mut multiplicative = spec;
    multiplicative.mutation = MutationMode::Multiplicative;
    type Make = Box<dyn Fn() -> Box<dyn Optimizer>>;
    let variants: Vec<(&'static str, Make)> = vec![
        ("pso", Box::new(move || Box::new(Pso::new(&spec)))),
        ("cgpso", Box::new(move || Box::new(Cgpso::new(&spec)))),
        (
            "cgpso (eq. 14 multiplicative)",
            Box::new(move || Box::new(Cgpso::new(&multiplicative))),
        ),
    ];
    let mut rows = Vec::new();
    for (name, make) in &variants {
        let mut row = Row {
            name,
            cost: vec![],
            length_km: vec![],
            conv_it: vec![],
            conv_s: vec![],
            total_s: vec![],
            evaluations: 0,
            feasible: 0,
        };
        for seed in 1..=runs {
            let mut opt = make();
            let r = optim::run(opt.as_mut(), problem, limits, seed, &mut ());
            let e = problem.evaluate_full(&r.best_x);
            row.cost.push(r.best_cost);
            row.length_km.push(e.stats.length_m / 1000.0);
            row.conv_it.push(r.converged_iteration as f64);
            row.conv_s.push(r.converge_time_s);
            row.total_s.push(r.time_s);
            row.evaluations = r.evaluations;
            row.feasible += usize::from(!e.raw.infeasible);
        }
        rows.push(row);
    }
    let fmt = |v: &[f64], digits: usize| -> String {
        let s = Summary::of(v).unwrap_or(Summary {
            mean: f64::NAN,
            std: f64::NAN,
            best: f64::NAN,
            worst: f64::NAN,
            median: f64::NAN,
        });
        format!(
            "{:.d$} ± {:.d$} ({:.d$} / {:.d$} / {:.d$})",
            s.mean,
            s.std,
            s.best,
            s.median,
            s.worst,
            d = digits
        )
    };
    println!(
        "{runs} runs per algorithm, seeds 1..={runs}, {} particles x {} iterations; mean ± std (best / median / worst)\n",
        spec.particles, spec.iterations
    );
    println!("| algorithm | best cost | path length (km) | converged iteration | time to converge (s) | time per run (s) | evaluations | feasible | cost vs pso (rank-sum) |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for row in &rows {
        let test = rank_sum(&row.cost, &rows[0].cost).map_or("-".to_string(), |t| {
            let verdict = if t.p >= 0.05 {
                "="
            } else if t.z < 0.0 {
                "+"
            } else {
                "-"
            };
            format!("p = {:.3} ({verdict})", t.p)
        });
        println!(
            "| {} | {} | {} | {} | {} | {} | {} | {}/{runs} | {} |",
            row.name,
            fmt(&row.cost, 4),
            fmt(&row.length_km, 2),
            fmt(&row.conv_it, 1),
            fmt(&row.conv_s, 3),
            fmt(&row.total_s, 3),
            row.evaluations,
            row.feasible,
            if row.name == "pso" {
                "baseline".to_string()
            } else {
                test
            }
        );
    }
    Ok(())
}
