//! GeoTIFF reading: the real SPSO elevation model, small files written here with known
//! heights, and broken files.

use std::path::{Path, PathBuf};

use agripath_dem::{read_geotiff, DemError};
use tiff::encoder::{colortype, compression::DeflateLevel, Compression, TiffEncoder};
use tiff::tags::Tag;

fn real() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/spso-christmas/ChrismasTerrain.tif")
}

#[test]
fn reads_the_spso_christmas_dem() {
    let d = read_geotiff(&real()).expect("reads");
    assert_eq!((d.cols, d.rows), (1045, 879));
    assert!((d.dx - 5.0).abs() < 1e-9 && (d.dy - 5.0).abs() < 1e-9);
    assert!(!d.pixel_is_point);
    assert!(d.nodata.is_some_and(|n| n < -3.0e38));
    assert!(d.citation.is_some());
    let (lo, hi) = d.range().expect("heights");
    assert!((lo - 48.9).abs() < 0.05, "{lo}");
    assert!((hi - 296.0).abs() < 0.05, "{hi}");
    let mean = d.heights.iter().map(|&h| h as f64).sum::<f64>() / d.heights.len() as f64;
    assert!((mean - 198.6).abs() < 0.05, "{mean}");
    assert!(
        d.heights.iter().all(|h| h.is_finite()),
        "no nodata pixel in this file"
    );
    // PixelIsArea: the first pixel centre is half a pixel inside the tie point.
    assert!((d.x_first - (566_710.0 + 2.5)).abs() < 1e-6);
    assert!((d.y_first - (8_842_640.0 - 2.5)).abs() < 1e-6);
    let g = d.to_local(None);
    assert_eq!((g.x0, g.y0), (0.0, 0.0));
    assert!((g.x1() - 1044.0 * 5.0).abs() < 1e-6);
    assert!((g.y1() - 878.0 * 5.0).abs() < 1e-6);
    // The local grid's south-west node is the file's last row, first column.
    assert_eq!(g.height(0.0, 0.0) as f32, d.heights[878 * 1045]);
    assert_eq!(g.height(0.0, g.y1()) as f32, d.heights[0]);
}

/// Writes a small GeoTIFF: `f(col, row)` at each pixel, rows from the top.
#[allow(clippy::too_many_arguments)]
fn write(
    path: &Path,
    cols: u32,
    rows: u32,
    compression: Compression,
    pixel_is_point: bool,
    nodata: Option<&str>,
    f: impl Fn(u32, u32) -> f64,
    int16: bool,
) {
    let file = std::fs::File::create(path).expect("create");
    let mut enc = TiffEncoder::new(file)
        .expect("encoder")
        .with_compression(compression);
    let keys: [u16; 8] = [1, 1, 0, 1, 1025, 0, 1, if pixel_is_point { 2 } else { 1 }];
    macro_rules! body {
        ($img:expr, $data:expr) => {{
            let mut img = $img;
            let e = img.encoder();
            e.write_tag(Tag::ModelPixelScaleTag, &[10.0f64, 20.0, 0.0][..])
                .expect("tag");
            e.write_tag(
                Tag::ModelTiepointTag,
                &[0.0f64, 0.0, 0.0, 1000.0, 5000.0, 0.0][..],
            )
            .expect("tag");
            e.write_tag(Tag::GeoKeyDirectoryTag, &keys[..])
                .expect("tag");
            if let Some(n) = nodata {
                e.write_tag(Tag::GdalNodata, n).expect("tag");
            }
            img.write_data($data).expect("data");
        }};
    }
    if int16 {
        let data: Vec<i16> = (0..rows)
            .flat_map(|r| (0..cols).map(move |c| (c, r)))
            .map(|(c, r)| f(c, r) as i16)
            .collect();
        body!(
            enc.new_image::<colortype::GrayI16>(cols, rows)
                .expect("image"),
            &data
        );
    } else {
        let data: Vec<f32> = (0..rows)
            .flat_map(|r| (0..cols).map(move |c| (c, r)))
            .map(|(c, r)| f(c, r) as f32)
            .collect();
        body!(
            enc.new_image::<colortype::Gray32Float>(cols, rows)
                .expect("image"),
            &data
        );
    }
}

#[test]
fn float32_lzw_pixel_is_area() {
    let dir = tempfile::tempdir().expect("dir");
    let p = dir.path().join("a.tif");
    write(
        &p,
        6,
        4,
        Compression::Lzw,
        false,
        None,
        |c, r| 100.0 + c as f64 + 10.0 * r as f64,
        false,
    );
    let d = read_geotiff(&p).expect("reads");
    assert_eq!((d.cols, d.rows, d.dx, d.dy), (6, 4, 10.0, 20.0));
    assert_eq!((d.x_first, d.y_first), (1005.0, 4990.0));
    let g = d.to_local(Some([1000.0, 4900.0]));
    // South-west node: pixel (0, 3) at projected (1005, 4930), local (5, 30).
    assert_eq!((g.x0, g.y0), (5.0, 30.0));
    assert_eq!(g.height(5.0, 30.0), 130.0);
    // Half-way between columns 2 and 3 of the top row (local y = 90): 100.0 + 2.5.
    assert!((g.height(5.0 + 25.0, 90.0) - 102.5).abs() < 1e-9);
    // Bilinear in both directions: columns 1-2, rows 2-1 from the top.
    assert!((g.height(20.0, 60.0) - (100.0 + 1.5 + 15.0)).abs() < 1e-9);
}

#[test]
fn int16_deflate_pixel_is_point_with_nodata() {
    let dir = tempfile::tempdir().expect("dir");
    let p = dir.path().join("b.tif");
    write(
        &p,
        5,
        3,
        Compression::Deflate(DeflateLevel::Balanced),
        true,
        Some("-32768"),
        |c, r| {
            if (c, r) == (4, 0) {
                -32768.0
            } else {
                (c * 7 + r) as f64
            }
        },
        true,
    );
    let d = read_geotiff(&p).expect("reads");
    assert!(d.pixel_is_point);
    assert_eq!((d.x_first, d.y_first), (1000.0, 5000.0));
    assert_eq!(d.nodata, Some(-32768.0));
    assert!(d.heights[4].is_nan());
    assert_eq!(d.heights[5 + 2], 15.0);
    let g = d.to_local(None);
    assert_eq!(g.voids_in([0.0, 40.0], [0.0, 40.0]), 1);
    assert_eq!(g.voids_in([0.0, 20.0], [0.0, 20.0]), 0);
}

#[test]
fn broken_files_are_errors() {
    let dir = tempfile::tempdir().expect("dir");
    let p = dir.path().join("c.tif");
    write(
        &p,
        8,
        8,
        Compression::Uncompressed,
        false,
        None,
        |c, r| (c + r) as f64,
        false,
    );
    let bytes = std::fs::read(&p).expect("read");
    for cut in [0, 4, 8, 40, bytes.len() / 2, bytes.len() - 3] {
        let t = dir.path().join(format!("cut{cut}.tif"));
        std::fs::write(&t, &bytes[..cut]).expect("write");
        assert!(read_geotiff(&t).is_err(), "truncated at {cut} accepted");
    }
    let g = dir.path().join("garbage.tif");
    std::fs::write(&g, b"II*\0this is not a tiff at all, just bytes").expect("write");
    assert!(matches!(read_geotiff(&g), Err(DemError::Tiff { .. })));
    assert!(matches!(
        read_geotiff(&dir.path().join("missing.tif")),
        Err(DemError::Io { .. })
    ));
    // A plain TIFF without georeferencing.
    let plain = dir.path().join("plain.tif");
    let file = std::fs::File::create(&plain).expect("create");
    let mut enc = TiffEncoder::new(file).expect("encoder");
    enc.write_image::<colortype::Gray32Float>(3, 3, &[0.0; 9])
        .expect("image");
    let e = read_geotiff(&plain).expect_err("no georeferencing");
    assert!(e.to_string().contains("no georeferencing"), "{e}");
}

/// Thousands of corrupted copies of a valid file: each is read or refused, never a panic.
#[test]
fn mutated_files_never_panic() {
    let dir = tempfile::tempdir().expect("dir");
    let p = dir.path().join("m.tif");
    write(
        &p,
        16,
        12,
        Compression::Lzw,
        false,
        Some("-9999"),
        |c, r| (c * r) as f64,
        false,
    );
    let original = std::fs::read(&p).expect("read");
    let mut state: u64 = 0x2545_f491_4f6c_dd1d;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let target = dir.path().join("x.tif");
    let mut refused = 0;
    for _ in 0..2000 {
        let mut bytes = original.clone();
        for _ in 0..1 + next() % 4 {
            let at = (next() as usize) % bytes.len();
            bytes[at] = next() as u8;
        }
        std::fs::write(&target, &bytes).expect("write");
        if read_geotiff(&target).is_err() {
            refused += 1;
        }
    }
    assert!(refused > 0, "some corruptions must be refused");
}

#[test]
fn model_transformation_georeferencing() {
    let dir = tempfile::tempdir().expect("dir");
    let p = dir.path().join("t.tif");
    let file = std::fs::File::create(&p).expect("create");
    let mut enc = TiffEncoder::new(file).expect("encoder");
    let mut img = enc
        .new_image::<colortype::Gray32Float>(3, 2)
        .expect("image");
    // x = 2000 + 4 i, y = 9000 - 8 j (pixel corners), PixelIsArea by default.
    let m: [f64; 16] = [
        4.0, 0.0, 0.0, 2000.0, 0.0, -8.0, 0.0, 9000.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0,
    ];
    img.encoder()
        .write_tag(Tag::ModelTransformationTag, &m[..])
        .expect("tag");
    img.write_data(&[1.0f32, 2.0, 3.0, 4.0, 5.0, 6.0])
        .expect("data");
    let d = read_geotiff(&p).expect("reads");
    assert_eq!((d.dx, d.dy), (4.0, 8.0));
    assert_eq!((d.x_first, d.y_first), (2002.0, 8996.0));
    // A rotated transformation is refused.
    let q = dir.path().join("r.tif");
    let file = std::fs::File::create(&q).expect("create");
    let mut enc = TiffEncoder::new(file).expect("encoder");
    let mut img = enc
        .new_image::<colortype::Gray32Float>(3, 2)
        .expect("image");
    let r: [f64; 16] = [
        4.0, 1.0, 0.0, 2000.0, 1.0, -8.0, 0.0, 9000.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0,
    ];
    img.encoder()
        .write_tag(Tag::ModelTransformationTag, &r[..])
        .expect("tag");
    img.write_data(&[0.0f32; 6]).expect("data");
    assert!(read_geotiff(&q)
        .expect_err("rotated")
        .to_string()
        .contains("rotation"));
}
