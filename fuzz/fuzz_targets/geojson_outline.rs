//! GeoJSON field outlines: read into polygons of finite longitude/latitude rings of at least 3 distinct
//! positions, or refused with the reason, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(o) = agripath_scenario::geojson_outline(text) {
        assert!(!o.parts.is_empty());
        for ring in o.parts.iter().flat_map(|p| std::iter::once(&p.outer).chain(&p.holes)) {
            assert!(ring.len() >= 3);
            assert!(ring.iter().all(|p| p[0].abs() <= 180.0 && p[1].abs() <= 90.0));
            assert!(ring.windows(2).all(|w| w[0] != w[1]));
        }
    }
});
