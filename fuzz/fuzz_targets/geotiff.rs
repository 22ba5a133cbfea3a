//! GeoTIFF bytes: read into a consistent grid or refused, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(dem) = agripath_dem::read_geotiff_bytes(data, "fuzz.tif") {
        let grid = dem.to_local(None);
        assert_eq!(grid.heights.len(), grid.cols * grid.rows);
    }
});
