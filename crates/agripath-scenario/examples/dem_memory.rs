//! Memory of a loaded elevation model against its raw samples (cells x 4 bytes of f32):
//! the peak while loading and building the planner, and what stays allocated after.
//!
//! `cargo run --release -p agripath-scenario --example dem_memory -- 1000 3162 10000`

use peak_alloc::PeakAlloc;

#[global_allocator]
static ALLOC: PeakAlloc = PeakAlloc;

#[path = "../benches/support/dem_fixture.rs"]
mod dem_fixture;

fn main() {
    let dir = std::env::temp_dir().join("agripath-dem-bench");
    let sizes: Vec<u32> = std::env::args()
        .skip(1)
        .map(|a| a.parse().expect("a grid size"))
        .collect();
    println!("| cells | raw samples | peak while loading | kept after loading | peak / raw | kept / raw | load + build |");
    println!("|---|---|---|---|---|---|---|");
    for n in sizes {
        let path = dem_fixture::scenario(&dir, n);
        let mib = |b: usize| b as f64 / (1024.0 * 1024.0);
        let before = ALLOC.current_usage();
        ALLOC.reset_peak_usage();
        let t = std::time::Instant::now();
        let s = agripath_scenario::load(&path).expect("loads");
        let planner = agripath::Planner::new(s).expect("valid");
        let secs = t.elapsed().as_secs_f64();
        let peak = ALLOC.peak_usage() - before;
        let kept = ALLOC.current_usage() - before;
        let raw = n as usize * n as usize * 4;
        println!(
            "| {n} x {n} | {:.0} MiB | {:.0} MiB | {:.0} MiB | {:.2} | {:.2} | {secs:.2} s |",
            mib(raw),
            mib(peak),
            mib(kept),
            peak as f64 / raw as f64,
            kept as f64 / raw as f64,
        );
        drop(planner);
    }
}
