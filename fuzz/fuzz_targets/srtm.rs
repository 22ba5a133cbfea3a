//! SRTM tiles: the first 7 bytes are the tile name, the rest the samples; read or refused,
//! never a panic. (Only inputs of exactly a tile's size are read; the fuzzer finds them
//! with `-max_len=2884410`.)
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if data.len() < 7 {
        return;
    }
    let (name, bytes) = data.split_at(7);
    let Ok(stem) = std::str::from_utf8(name) else {
        return;
    };
    if let Ok(t) = agripath_dem::parse_srtm(bytes, stem, "fuzz.hgt") {
        assert_eq!(t.heights.len(), t.size * t.size);
        let _ = t.height(t.south + 0.5, t.west + 0.5);
    }
});
