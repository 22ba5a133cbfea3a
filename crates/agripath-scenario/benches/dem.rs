//! DEM-size scaling: loading a float32 GeoTIFF of 1,000 x 1,000 to 10,000 x 10,000 cells
//! and building the planner over it (height field, block extremes).
//! `cargo bench -p agripath-scenario --bench dem`; memory: `--example dem_memory`.

use divan::Bencher;

#[path = "support/dem_fixture.rs"]
mod dem_fixture;

fn main() {
    divan::main();
}

fn folder() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("dem-bench")
}

/// Reading the file into the scenario (decode, flip, checks): `agripath_scenario::load`.
#[divan::bench(args = [1000, 3162, 10000], sample_count = 5, sample_size = 1)]
fn load(bencher: Bencher, n: u32) {
    let path = dem_fixture::scenario(&folder(), n);
    bencher.bench(|| agripath_scenario::load(&path).expect("loads"));
}

/// Load plus the planner's height field and block extremes: ready to plan.
#[divan::bench(args = [1000, 3162, 10000], sample_count = 5, sample_size = 1)]
fn load_and_build(bencher: Bencher, n: u32) {
    let path = dem_fixture::scenario(&folder(), n);
    bencher.bench(|| {
        let s = agripath_scenario::load(&path).expect("loads");
        agripath::Planner::new(s).expect("valid")
    });
}
