//! Times one evaluation of the cost against one gradient (`Problem::cost_gradient`), and the
//! gradient's two parts, on a scenario's straight line: `cargo run --release --example
//! grad_cost -- paper`.
use agripath::model::cost::Penalty;
use agripath::optim::Objective;
use std::time::Instant;

fn main() {
    let name = std::env::args().nth(1).unwrap_or_else(|| "paper".into());
    let loaded = if name.ends_with(".toml") {
        agripath_scenario::load(std::path::Path::new(&name)).expect("loads")
    } else {
        agripath_scenario::builtin(&name).expect("built-in")
    };
    let p = agripath::model::problem::Problem::new(&loaded).expect("valid");
    let x = p.straight_line();
    let time = |n: usize, f: &mut dyn FnMut() -> f64| {
        let t = Instant::now();
        let mut s = 0.0;
        for _ in 0..n {
            s += f();
        }
        std::hint::black_box(s);
        t.elapsed().as_secs_f64() / n as f64 * 1e6
    };
    let ev = time(5000, &mut || p.cost(&x));
    let gr = time(1000, &mut || p.cost_gradient(&x, Penalty::Exact).0);
    let knots = p.knots(&x);
    let mut sampler = agripath::path::Sampler::new();
    let samples = sampler.sample_arrays(&knots, p.sample_spacing()).clone();
    let sg = time(1000, &mut || p.cost.sample_gradient(&samples).value());
    let g = p.cost.sample_gradient(&samples).total();
    let pb = time(1000, &mut || {
        sampler.sample_arrays(&knots, p.sample_spacing());
        sampler.pullback(&knots, &g)[1][0]
    });
    println!(
        "{name}: {} samples; evaluation {ev:.2} us, gradient {gr:.2} us ({:.1} x): per-sample gradient {sg:.2} us, pullback {pb:.2} us",
        samples.len(),
        gr / ev
    );
}
