//! Scenario files: any text is refused with a message naming the file, or loads into a
//! scenario that validates and plans (with a tiny budget) to a finite cost.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match agripath_scenario::parse(text, "fuzz.toml") {
        Ok(mut s) => {
            assert!(s.validate().is_ok());
            s.planner.particles = 4;
            s.planner.iterations = 1;
            s.terrain.grid_m = s.terrain.grid_m.max(200.0);
            if let Ok(planner) = agripath::Planner::new(s) {
                assert!(planner.plan(&mut ()).plan().measured.cost.total.is_finite());
            }
        }
        Err(e) => assert!(e.to_string().starts_with("fuzz.toml")),
    }
});
