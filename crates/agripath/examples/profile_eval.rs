//! A loop for profilers: `cargo build --profile bench -p agripath --example profile_eval`, then
//! `perf record -g target/release/examples/profile_eval [evaluations]`. Builds the built-in
//! `paper` planner once and evaluates the benchmark detour (the control points of
//! `benches/planner.rs`) over and over on one thread, so that a profile sees only the hot path.
//!
//! `profile_eval EVALUATIONS spread [GRID_M]` evaluates 1,000 fixed random paths in turn
//! instead (as a swarm spreads over the map), on the paper's terrain sampled every `GRID_M`
//! metres (20 by default): the same samples whatever the grid, so comparing grids shows what
//! the height field's size costs in cache misses.

use agripath::optim::Objective;
use agripath::Planner;

const DETOUR: [f64; 9] = [
    9869.2, 7565.0, 793.6, 11658.3, 3569.0, 1207.2, 15894.7, 5416.8, 1290.3,
];

fn main() {
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(200_000);
    let spread = args.next().is_some_and(|a| a == "spread");
    let grid: f64 = args.next().and_then(|a| a.parse().ok()).unwrap_or(20.0);
    let mut s = agripath_scenario::builtin("paper").expect("built-in scenario");
    s.terrain.grid_m = grid;
    let planner = Planner::new(s).expect("valid");
    let problem = planner.problem().expect("flight model");
    // Fixed random vectors (xorshift), uniform over the box.
    let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
    let (lo, hi) = (
        problem.bounds().lo().to_vec(),
        problem.bounds().hi().to_vec(),
    );
    let vectors: Vec<Vec<f64>> = if spread {
        (0..1000)
            .map(|_| {
                lo.iter()
                    .zip(&hi)
                    .map(|(l, h)| {
                        state ^= state << 13;
                        state ^= state >> 7;
                        state ^= state << 17;
                        l + (h - l) * ((state >> 11) as f64 / (1u64 << 53) as f64)
                    })
                    .collect()
            })
            .collect()
    } else {
        vec![DETOUR.to_vec()]
    };
    let samples: usize = vectors.iter().map(|x| problem.path(x).len()).sum();
    let mut sum = 0.0;
    let t = std::time::Instant::now();
    for i in 0..n {
        sum += problem.cost(std::hint::black_box(&vectors[i % vectors.len()]));
    }
    let dt = t.elapsed().as_secs_f64();
    let per_sample = dt * 1e9 / (n as f64 * samples as f64 / vectors.len() as f64);
    println!(
        "{n} evaluations, {:.3} us each, {per_sample:.2} ns a sample (grid {grid} m; checksum {sum:.6})",
        dt * 1e6 / n as f64
    );
}
