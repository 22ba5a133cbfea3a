//! Radar scan CSV: parsed into finite detections and binned into a grid, or refused naming
//! the file, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match agripath_scenario::parse_scan(text, "fuzz.csv", Some([0.0, 0.0, 10.0]), 30.0) {
        Ok(d) => {
            assert!(d.iter().all(|x| x.position.iter().all(|v| v.is_finite())));
            let settings = agripath::world::GridSettings {
                voxel_m: 2.0,
                min_hits: 1,
                min_strength: None,
                inflate_m: 4.0,
                ground_filter_m: 1.0,
            };
            // Over the voxel limit is an error, not a crash.
            if let Ok(g) = agripath::world::VoxelGrid::build(&d, settings, [-1e4; 3], [1e4; 3]) {
                let _ = g.segment_penetration([-50.0, -50.0, 0.0], [50.0, 50.0, 20.0]);
            }
        }
        Err(e) => assert!(e.starts_with("fuzz.csv")),
    }
});
