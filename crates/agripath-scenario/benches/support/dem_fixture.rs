//! Generated elevation models for the DEM-size benchmarks: an `n` x `n` float32 GeoTIFF of
//! rolling hills at 1 m pixels, and a scenario that plans across it.

use std::path::{Path, PathBuf};

use tiff::encoder::{colortype, TiffEncoder};
use tiff::tags::Tag;

/// Writes (once) `dem-N.tif` and `dem-N.toml` under `dir`; returns the scenario's path.
pub fn scenario(dir: &Path, n: u32) -> PathBuf {
    let tif = dir.join(format!("dem-{n}.tif"));
    let toml = dir.join(format!("dem-{n}.toml"));
    if !tif.exists() {
        std::fs::create_dir_all(dir).expect("bench folder");
        let partial = dir.join(format!(".dem-{n}.tif.partial"));
        let file = std::fs::File::create(&partial).expect("create");
        let mut enc = TiffEncoder::new(std::io::BufWriter::new(file)).expect("encoder");
        let mut img = enc
            .new_image::<colortype::Gray32Float>(n, n)
            .expect("image");
        let e = img.encoder();
        e.write_tag(Tag::ModelPixelScaleTag, &[1.0f64, 1.0, 0.0][..])
            .expect("tag");
        e.write_tag(
            Tag::ModelTiepointTag,
            &[0.0f64, 0.0, 0.0, 0.0, n as f64, 0.0][..],
        )
        .expect("tag");
        e.write_tag(Tag::GeoKeyDirectoryTag, &[1u16, 1, 0, 1, 1025, 0, 1, 1][..])
            .expect("tag");
        let k = 2.0 * std::f64::consts::PI / n as f64;
        let data: Vec<f32> = (0..n)
            .flat_map(|r| (0..n).map(move |c| (c as f64, r as f64)))
            .map(|(c, r)| (100.0 + 60.0 * (3.0 * k * c).sin() * (2.0 * k * r).cos()) as f32)
            .collect();
        img.write_data(&data).expect("data");
        drop(enc);
        std::fs::rename(&partial, &tif).expect("rename");
    }
    let top = n as f64 - 1.0;
    let text = format!(
        "name = \"dem-{n}\"\n[space]\nx = [1.0, {x1}]\ny = [1.0, {x1}]\nz = [0.0, 600.0]\n\
         [start]\nposition = [10.0, 10.0, 300.0]\n[goal]\nposition = [{g}, {g}, 300.0]\n\
         [uav]\nmass_kg = 1.0\ncargo_kg = 0.0\nmax_cargo_kg = 1.0\nmax_path_m = {path}\n\
         min_agl_m = 20.0\nmax_alt_m = 590.0\nmax_pitch_deg = 30.0\n\
         [terrain]\ndem = {{ path = \"dem-{n}.tif\" }}\n",
        x1 = top - 1.0,
        g = top - 10.0,
        path = 4.0 * top,
    );
    std::fs::write(&toml, text).expect("scenario");
    toml
}
