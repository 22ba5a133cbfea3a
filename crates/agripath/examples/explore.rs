//! Scratch exploration of CGPSO settings on the paper scenario (not shipped).
use agripath::{Algorithm, MutationMode, Planner};

fn env(name: &str, default: f64) -> f64 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn main() {
    let mut s = agripath_scenario::builtin("paper").unwrap();
    let p = &mut s.planner;
    p.mutation_sigma = env("MS", p.mutation_sigma);
    p.local_search_sigma = env("LS", p.local_search_sigma);
    p.stagnation_window = env("SW", p.stagnation_window as f64) as usize;
    p.alpha = env("ALPHA", p.alpha);
    if std::env::var("MULT").is_ok() {
        p.mutation = MutationMode::Multiplicative;
    }
    let seeds = env("SEEDS", 10.0) as u64;
    let planner = Planner::new(s).unwrap();
    let algs: Vec<Algorithm> = std::env::var("ALGS")
        .unwrap_or("pso,cgpso".into())
        .split(',')
        .map(|a| Algorithm::from_name(a).unwrap())
        .collect();
    for alg in algs {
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
        println!("{}: cost mean {:.4} std {:.4} best {:.4} worst {:.4} med {:.4} | len {:.0} | feas {}/{} | conv it {:.1} | {:.1} ms/run", alg.name(), c.mean, c.std, c.best, c.worst, c.median, l.mean, feas, seeds, cv.mean, tt/seeds as f64*1e3);
    }
}
