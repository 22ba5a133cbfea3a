//! Hostile inputs through the binary: devices, pipes, lying sizes, decompression bombs and
//! blow-ups are refused quickly with the file, key and reason, and nothing is written.

use std::path::Path;
use std::time::{Duration, Instant};

use crate::common::*;

/// A small scenario over the DEM file `dem` (100 m square).
fn dem_scenario(dir: &Path, dem: &str) -> String {
    let text = format!(
        "name = \"d\"\n[space]\nx = [0.0, 100.0]\ny = [0.0, 100.0]\nz = [0.0, 500.0]\n[start]\nposition = [10.0, 10.0, 400.0]\n[goal]\nposition = [90.0, 90.0, 400.0]\n[uav]\nmass_kg = 1.0\ncargo_kg = 0.0\nmax_cargo_kg = 1.0\nmax_path_m = 1000.0\nmin_agl_m = 10.0\nmax_alt_m = 500.0\nmax_pitch_deg = 30.0\n[terrain]\ndem = {{ path = \"{dem}\" }}\n"
    );
    write(dir, "s.toml", &text)
}

/// Runs `plan SCENARIO --out DIR/out`, which must fail within `limit` naming `want`, leaving
/// no output.
fn refused(dir: &Path, scenario: &str, want: &[&str], limit: Duration) {
    let t0 = Instant::now();
    let out = dir.join("out");
    let err = cmd("plan")
        .args([scenario, "-q", "--out"])
        .arg(&out)
        .current_dir(dir)
        .fails();
    assert!(t0.elapsed() < limit, "took {:?}: {err}", t0.elapsed());
    for w in want {
        assert!(err.contains(w), "`{w}` not in: {err}");
    }
    assert!(!err.contains("panicked"), "{err}");
    let left: Vec<_> = std::fs::read_dir(&out)
        .map(|r| r.flatten().map(|e| e.file_name()).collect())
        .unwrap_or_default();
    assert!(left.is_empty(), "{left:?}");
}

#[test]
fn devices_and_pipes_are_refused_not_read() {
    let dir = tempfile::tempdir().expect("temp dir");
    let d = dir.path();
    std::os::unix::fs::symlink("/dev/zero", d.join("zero.toml")).expect("link");
    refused(
        d,
        "zero.toml",
        &["zero.toml", "not a plain file", "device"],
        Duration::from_secs(10),
    );
    let fifo = d.join("fifo.toml");
    let made = std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .expect("mkfifo");
    assert!(made.success());
    refused(
        d,
        "fifo.toml",
        &["fifo.toml", "pipe"],
        Duration::from_secs(10),
    );
    std::os::unix::fs::symlink("/dev/urandom", d.join("random.tif")).expect("link");
    dem_scenario(d, "random.tif");
    refused(
        d,
        "s.toml",
        &["terrain.dem.path", "random.tif", "device"],
        Duration::from_secs(10),
    );
}

#[test]
fn lying_sizes_are_refused_before_allocating() {
    let dir = tempfile::tempdir().expect("temp dir");
    let d = dir.path();
    // An ASCII grid header declaring 4 x 10^8 cells in a few bytes.
    write(
        d,
        "liar.asc",
        "ncols 20000\nnrows 20000\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2 3\n",
    );
    dem_scenario(d, "liar.asc");
    refused(
        d,
        "s.toml",
        &["liar.asc", "declares 20000 x 20000 cells"],
        Duration::from_secs(10),
    );
    // A deflate GeoTIFF of a few hundred bytes declaring 3.2 GB of float64 samples.
    let strip = [
        0x78u8, 0x9c, 0x63, 0x60, 0x18, 0x05, 0x00, 0x00, 0x00, 0x00, 0x01,
    ];
    let entries: [(u16, u16, u32, u32); 10] = [
        (256, 4, 1, 20_000),
        (257, 4, 1, 20_000),
        (258, 3, 1, 64),
        (259, 3, 1, 8),
        (262, 3, 1, 1),
        (273, 4, 1, 8),
        (277, 3, 1, 1),
        (278, 4, 1, 20_000),
        (279, 4, 1, strip.len() as u32),
        (339, 3, 1, 3),
    ];
    let mut tif = b"II*\0".to_vec();
    tif.extend_from_slice(&(8 + strip.len() as u32).to_le_bytes());
    tif.extend_from_slice(&strip);
    tif.extend_from_slice(&(entries.len() as u16).to_le_bytes());
    for (tag, kind, count, value) in entries {
        tif.extend_from_slice(&tag.to_le_bytes());
        tif.extend_from_slice(&kind.to_le_bytes());
        tif.extend_from_slice(&count.to_le_bytes());
        if kind == 3 {
            tif.extend_from_slice(&(value as u16).to_le_bytes());
            tif.extend_from_slice(&[0, 0]);
        } else {
            tif.extend_from_slice(&value.to_le_bytes());
        }
    }
    tif.extend_from_slice(&0u32.to_le_bytes());
    std::fs::write(d.join("bomb.tif"), &tif).expect("write");
    dem_scenario(d, "bomb.tif");
    refused(
        d,
        "s.toml",
        &["bomb.tif", "decode to 3200000000 bytes"],
        Duration::from_secs(10),
    );
    // A DEM without an extension is named so.
    write(d, "noext", "x");
    dem_scenario(d, "noext");
    refused(
        d,
        "s.toml",
        &["noext", "no file extension"],
        Duration::from_secs(10),
    );
}

#[test]
fn a_scan_that_would_block_too_many_voxels_is_refused() {
    let dir = tempfile::tempdir().expect("temp dir");
    let d = dir.path();
    cmd("scenario")
        .args(["show", "inspection", "--out"])
        .arg(d)
        .ok();
    // 150,000 returns spread over the field, each its own voxel once min_hits is 1: the
    // 12 m margin would block some 50 million voxels.
    let mut scan = String::from("x_m,y_m,z_m\n");
    let mut state: u64 = 0x2545_f491_4f6c_dd1d;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    for _ in 0..150_000 {
        let (x, y, z) = (
            next() * 20_000.0,
            next() * 20_000.0,
            200.0 + next() * 1700.0,
        );
        scan.push_str(&format!("{x:.1},{y:.1},{z:.1}\n"));
    }
    write(d, "spread.csv", &scan);
    let text = std::fs::read_to_string(d.join("inspection.toml"))
        .expect("written")
        .replace("inspection-scan.csv", "spread.csv")
        .replace("min_hits = 3", "min_hits = 1");
    write(d, "spread.toml", &text);
    refused(
        d,
        "spread.toml",
        &["obstacles.inflate_m", "block more than 2000000 voxels"],
        Duration::from_secs(60),
    );
    // A scan that is no scan: its text is not echoed.
    write(
        d,
        "passwd.csv",
        "root:x:0:0:root:/root:/bin/bash\nsecret line two\n",
    );
    write(d, "passwd.toml", &text.replace("spread.csv", "passwd.csv"));
    let err = cmd("plan")
        .args(["passwd.toml", "-q"])
        .current_dir(d)
        .fails();
    assert!(
        err.contains("passwd.csv:1") && !err.contains("root:x"),
        "{err}"
    );
}

#[test]
fn counts_past_their_limits_are_refused() {
    let dir = tempfile::tempdir().expect("temp dir");
    let d = dir.path();
    let mut text = paper_text();
    for i in 0..10_001 {
        text.push_str(&format!(
            "\n[[terrain.mountains]]\ncenter = [{}.0, 500.0]\nheight_m = 0.1\nspread_m = [100.0, 100.0]\n",
            i % 20_000
        ));
    }
    write(d, "m.toml", &text);
    refused(
        d,
        "m.toml",
        &["terrain.mountains", "more than the limit of 10000"],
        Duration::from_secs(20),
    );
}
