//! ESRI ASCII grids and SRTM tiles, with known heights, and broken ones.

use std::path::Path;

use agripath_dem::{parse_ascii_grid, read_srtm, DemError};

const ASC: &str = "ncols 4\nnrows 3\nxllcorner 1000\nyllcorner 2000\ncellsize 10\nNODATA_value -9999\n1 2 3 4\n5 6 -9999 8\n9 10 11 12\n";

#[test]
fn ascii_grid_with_corner_origin_and_nodata() {
    let g = parse_ascii_grid(ASC, "t.asc").expect("parses");
    assert_eq!((g.cols, g.rows, g.cell), (4, 3, 10.0));
    assert_eq!((g.x_center, g.y_center), (1005.0, 2005.0));
    assert!(g.heights[6].is_nan());
    let local = g.to_local(None);
    // Bottom row (south) is the file's last row.
    assert_eq!(local.height(0.0, 0.0), 9.0);
    assert_eq!(local.height(0.0, 20.0), 1.0);
    // Next to a void the surface is void too (NaN), so voids are never planned over.
    assert!(local.height(30.0, 20.0).is_nan());
    assert!((local.height(5.0, 0.0) - 9.5).abs() < 1e-9);
    assert_eq!(local.voids_in([0.0, 30.0], [0.0, 20.0]), 1);
    let centered = ASC
        .replace("xllcorner", "xllcenter")
        .replace("yllcorner", "yllcenter");
    let c = parse_ascii_grid(&centered, "c.asc").expect("parses");
    assert_eq!((c.x_center, c.y_center), (1000.0, 2000.0));
}

#[test]
fn ascii_grid_errors_name_the_line() {
    let cases = [
        (ASC.replace("11 12\n", "11\n"), "t.asc:9", "11 values"),
        (
            ASC.replace("9 10", "9 10 77"),
            "t.asc:9",
            "more than the declared",
        ),
        (
            ASC.replace("cellsize 10", "cellsize -1"),
            "t.asc",
            "cellsize",
        ),
        (
            ASC.replace("ncols 4", "ncols 1000000\nnrows_extra 1"),
            "t.asc:2",
            "unknown header",
        ),
        (
            ASC.replace("ncols 4", "ncols 1000000")
                .replace("nrows 3", "nrows 1000000"),
            "t.asc",
            "more than the limit",
        ),
        (ASC.replace("5 6", "5 x"), "t.asc:8", "`x` is not a number"),
        (ASC.replace("xllcorner 1000\n", ""), "t.asc", "xllcorner"),
    ];
    for (text, at, needle) in cases {
        let e = parse_ascii_grid(&text, "t.asc")
            .expect_err(needle)
            .to_string();
        assert!(e.starts_with(at) && e.contains(needle), "{e}");
    }
}

/// Writes a 3 arc-second tile with heights from `f(lat, lon)`.
fn write_tile(dir: &Path, name: &str, f: impl Fn(f64, f64) -> i16) -> std::path::PathBuf {
    let (south, west) = (47.0, 8.0);
    let mut bytes = Vec::with_capacity(1201 * 1201 * 2);
    for j in 0..1201 {
        let lat = south + 1.0 - j as f64 / 1200.0;
        for i in 0..1201 {
            let lon = west + i as f64 / 1200.0;
            bytes.extend_from_slice(&f(lat, lon).to_be_bytes());
        }
    }
    let p = dir.join(name);
    std::fs::write(&p, bytes).expect("write");
    p
}

#[test]
fn srtm_tile_read_and_resampled() {
    let dir = tempfile::tempdir().expect("dir");
    let plane =
        |lat: f64, lon: f64| (100.0 + 1000.0 * (lat - 47.0) + 500.0 * (lon - 8.0)).round() as i16;
    let p = write_tile(dir.path(), "N47E008.hgt", |lat, lon| {
        if (lat - 47.9).abs() < 1e-9 && (lon - 8.1).abs() < 1e-9 {
            -32768
        } else {
            plane(lat, lon)
        }
    });
    let t = read_srtm(&p).expect("reads");
    assert_eq!((t.size, t.south, t.west), (1201, 47.0, 8.0));
    assert!((t.height(47.5, 8.5).unwrap() - 850.0).abs() < 0.6);
    assert_eq!(t.height(46.9, 8.5), None);
    assert!(t.height(47.9, 8.1).unwrap().is_nan());
    // Resample onto a local frame at (47.5, 8.5) with a simple equirectangular stand-in.
    let to_wgs84 = |q: [f64; 3]| {
        [
            47.5 + q[1] / 111_132.0,
            8.5 + q[0] / (111_320.0 * 47.5f64.to_radians().cos()),
            q[2],
        ]
    };
    let g = t
        .resample([0.0, 2000.0], [0.0, 1000.0], 45.0, to_wgs84)
        .expect("inside");
    let at = |x: f64, y: f64| {
        let w = to_wgs84([x, y, 0.0]);
        100.0 + 1000.0 * (w[0] - 47.0) + 500.0 * (w[1] - 8.0)
    };
    for (x, y) in [
        (0.0, 0.0),
        (1000.0, 500.0),
        (2000.0, 1000.0),
        (777.0, 333.0),
    ] {
        assert!((g.height(x, y) - at(x, y)).abs() < 1.0, "{x}, {y}");
    }
    assert!(g.resample_error_m < 1.0, "{}", g.resample_error_m);
    assert!(t
        .resample([0.0, 200_000.0], [0.0, 1000.0], 100.0, to_wgs84)
        .is_none());
}

#[test]
fn srtm_names_and_sizes_are_checked() {
    let dir = tempfile::tempdir().expect("dir");
    let wrong = dir.path().join("N47E008.hgt");
    std::fs::write(&wrong, vec![0u8; 1000]).expect("write");
    let e = read_srtm(&wrong).expect_err("size").to_string();
    assert!(e.contains("1000 bytes"), "{e}");
    let bad = dir.path().join("tile.hgt");
    std::fs::write(&bad, vec![0u8; 1201 * 1201 * 2]).expect("write");
    assert!(matches!(
        read_srtm(&bad),
        Err(DemError::Georeference { .. })
    ));
    let south = dir.path().join("S11E105.hgt");
    std::fs::write(&south, vec![0u8; 1201 * 1201 * 2]).expect("write");
    let t = read_srtm(&south).expect("reads");
    assert_eq!((t.south, t.west), (-11.0, 105.0));
}
