use agripath::optim::Objective;
use agripath::{Algorithm, Planner};
use std::time::Instant;
fn main() {
    let s = agripath_scenario::builtin("paper").unwrap();
    let planner = Planner::new(s).unwrap();
    let plan = planner.plan_with(Algorithm::Cgpso, 1, &mut ());
    let pr = planner.problem();
    let x: Vec<f64> = plan.control_points.iter().flatten().copied().collect();
    let path = pr.path(&x);
    let n = 20000;
    let f = &pr.cost.world.field;
    let t0 = Instant::now();
    let mut acc = 0.0;
    for _ in 0..n {
        for p in &path {
            acc += f.height(std::hint::black_box(p[0]), p[1]);
        }
    }
    println!(
        "height: {:.2} ns/sample",
        t0.elapsed().as_secs_f64() / (n * path.len()) as f64 * 1e9
    );
    let t0 = Instant::now();
    for _ in 0..n {
        acc += pr
            .cost
            .evaluate(std::hint::black_box(&path), &mut ())
            .0
            .total;
    }
    println!(
        "evaluate: {:.2} us ({} samples)",
        t0.elapsed().as_secs_f64() / n as f64 * 1e6,
        path.len()
    );
    let mut sm = agripath::path::Sampler::new();
    let knots = pr.knots(&x);
    let t0 = Instant::now();
    for _ in 0..n {
        acc += sm.sample(std::hint::black_box(&knots), 50.0).len() as f64;
    }
    println!(
        "sample: {:.2} us",
        t0.elapsed().as_secs_f64() / n as f64 * 1e6
    );
    let t0 = Instant::now();
    for _ in 0..n {
        acc += pr.cost(std::hint::black_box(&x));
    }
    println!(
        "cost: {:.2} us",
        t0.elapsed().as_secs_f64() / n as f64 * 1e6
    );
    println!("{acc}");
}
