//! A loop for profilers: `cargo build --profile bench -p agripath --example profile_eval`, then
//! `perf record -g target/release/examples/profile_eval [evaluations]`. Builds the built-in
//! `paper` planner once and evaluates the benchmark detour (the control points of
//! `benches/planner.rs`) over and over on one thread, so that a profile sees only the hot path.

use agripath::optim::Objective;
use agripath::Planner;

const DETOUR: [f64; 9] = [
    9869.2, 7565.0, 793.6, 11658.3, 3569.0, 1207.2, 15894.7, 5416.8, 1290.3,
];

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(200_000);
    let s = agripath_scenario::builtin("paper").expect("built-in scenario");
    let planner = Planner::new(s).expect("valid");
    let problem = planner.problem().expect("flight model");
    let mut x = DETOUR;
    let mut sum = 0.0;
    let t = std::time::Instant::now();
    for i in 0..n {
        // A nudge too small to change the samples' count, so the work stays the same.
        x[0] = DETOUR[0] + (i % 7) as f64 * 1e-6;
        sum += problem.cost(std::hint::black_box(&x));
    }
    let dt = t.elapsed();
    println!(
        "{n} evaluations, {:.3} us each (checksum {sum:.6})",
        dt.as_secs_f64() * 1e6 / n as f64
    );
}
