//! ESRI ASCII grids: read into a consistent grid or refused naming the file, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match agripath_dem::parse_ascii_grid(text, "fuzz.asc") {
        Ok(g) => assert_eq!(g.heights.len(), g.cols * g.rows),
        Err(e) => assert!(e.to_string().starts_with("fuzz.asc")),
    }
});
