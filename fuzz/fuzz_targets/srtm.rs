//! SRTM tiles: read or refused, never a panic. The first 7 bytes are the tile name; byte 8
//! picks the size: 0 a whole 3 arc-second tile (1201 x 1201 samples) whose first samples
//! are the rest of the input (so every input of a few KB reaches the parser with a size it
//! reads), anything else the rest of the input as it is (sizes it refuses).
#![no_main]

use libfuzzer_sys::fuzz_target;

const SIDE: usize = 1201;

fuzz_target!(|data: &[u8]| {
    if data.len() < 8 {
        return;
    }
    let (name, rest) = data.split_at(7);
    let Ok(stem) = std::str::from_utf8(name) else {
        return;
    };
    let (mode, samples) = rest.split_at(1);
    let tile;
    let bytes = if mode[0] == 0 {
        let mut t = vec![0u8; SIDE * SIDE * 2];
        let n = samples.len().min(t.len());
        t[..n].copy_from_slice(&samples[..n]);
        tile = t;
        &tile[..]
    } else {
        samples
    };
    if let Ok(t) = agripath_dem::parse_srtm(bytes, stem, "fuzz.hgt") {
        assert_eq!(t.heights.len(), t.size * t.size);
        let _ = t.height(t.south + 0.5, t.west + 0.5);
    }
});
