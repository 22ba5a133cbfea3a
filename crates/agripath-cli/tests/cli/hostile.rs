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
    // A thousand radar scans are refused before one is read.
    let o = cmd("scenario").args(["show", "inspection"]).ok();
    let inspection = stdout(&o);
    let scan = "[[obstacles.scans]]\npath = \"inspection-scan.csv\"\n";
    let at = inspection.find(scan).expect("a scan entry");
    let end = at + inspection[at..].find("\n\n").expect("entry end") + 1;
    let entry = &inspection[at..end];
    let many = inspection.replacen(entry, &entry.repeat(1000), 1);
    write(d, "scans.toml", &many);
    refused(
        d,
        "scans.toml",
        &["obstacles.scans", "at most 64 scans, got 1000"],
        Duration::from_secs(10),
    );
}

/// The built-in `fields` scenario with `edit` applied to its text.
fn fields_with(edit: impl Fn(String) -> String) -> String {
    let o = cmd("scenario").args(["show", "fields"]).ok();
    edit(stdout(&o))
}

/// No number in `text` is written out in 20 or more digits.
fn numbers_are_short(text: &str) -> bool {
    let mut run = 0;
    for c in text.chars() {
        run = if c.is_ascii_digit() { run + 1 } else { 0 };
        if run >= 20 {
            return false;
        }
    }
    true
}

#[test]
fn numbers_past_their_ranges_are_refused_with_the_key() {
    let dir = tempfile::tempdir().expect("temp dir");
    let d = dir.path();
    let north = "swath_m = 12.0\noverlap = 0.1\nagl_m = 4.0\nspeed_mps = 6.0";
    let cases: Vec<(String, &str)> = vec![
        (
            north.replace("swath_m = 12.0", "swath_m = 12.0\nturn_radius_m = 1e308"),
            "fields[0].turn_radius_m",
        ),
        (
            north.replace("swath_m = 12.0", "swath_m = 12.0\nturn_radius_m = 1e12"),
            "fields[0].turn_radius_m",
        ),
        (
            north.replace("swath_m = 12.0", "swath_m = 12.0\nturn_radius_m = 900.0"),
            "larger than the field",
        ),
        (
            north.replace("swath_m = 12.0", "swath_m = 12.0\nheadland_passes = 11"),
            "fields[0].headland_passes",
        ),
        (
            north.replace("swath_m = 12.0", "swath_m = 12.0\nheadland_passes = -1"),
            "headland_passes",
        ),
        (
            north.replace("swath_m = 12.0", "swath_m = 12.0\nheadland_passes = 1.5"),
            "headland_passes",
        ),
        (
            north.replace("swath_m = 12.0", "swath_m = 12.0\nturn_weight_m = -5.0"),
            "fields[0].turn_weight_m",
        ),
        (
            north.replace("swath_m = 12.0", "swath_m = 12.0\nline_ends = \"edge\""),
            "line_ends",
        ),
        (
            north.replace("speed_mps = 6.0", "speed_mps = 1e308"),
            "fields[0].speed_mps",
        ),
        (
            north.replace("speed_mps = 6.0", "speed_mps = 1e-300"),
            "fields[0].speed_mps",
        ),
        (
            north.replace("swath_m = 12.0", "swath_m = 12.0\ntolerance_m = 1e-300"),
            "fields[0].tolerance_m",
        ),
        (
            north.replace("swath_m = 12.0", "swath_m = 1e308"),
            "fields[0].swath_m",
        ),
        (
            north.replace("swath_m = 12.0", "swath_m = 250.0"),
            "wider than the field",
        ),
        (
            north.replace("swath_m = 12.0", "swath_m = 12.0\ndensity_kg_per_l = 1e308"),
            "fields[0].density_kg_per_l",
        ),
    ];
    for (k, (replacement, key)) in cases.iter().enumerate() {
        let text = fields_with(|t| t.replacen(north, replacement, 1));
        assert!(text.contains(replacement.as_str()));
        let file = write(d, &format!("f{k}.toml"), &text);
        let t0 = Instant::now();
        let err = cmd("plan").args([&file, "-q"]).fails();
        assert!(
            t0.elapsed() < Duration::from_secs(10),
            "{key}: {:?}",
            t0.elapsed()
        );
        assert!(err.contains(key) && numbers_are_short(&err), "{key}: {err}");
    }
    let energy: Vec<(&str, &str)> = vec![
        ("battery_wh = 2000.0", "battery_wh = 1e308"),
        (
            "battery_wh = 2000.0",
            "battery_wh = 2000.0\nair_density = 1e308",
        ),
        (
            "battery_wh = 2000.0",
            "battery_wh = 2000.0\ndrag_area_m2 = 1e308",
        ),
        ("cruise_speed_mps = 8.0", "cruise_speed_mps = 1e308"),
    ];
    for (k, (from, to)) in energy.iter().enumerate() {
        let text = fields_with(|t| t.replacen(from, to, 1));
        let file = write(d, &format!("e{k}.toml"), &text);
        let err = cmd("plan").args([&file, "-q"]).fails();
        let key = to
            .rsplit('\n')
            .next()
            .and_then(|l| l.split(' ').next())
            .expect("key");
        assert!(
            err.contains(key) && err.contains("1e308") && numbers_are_short(&err),
            "{key}: {err}"
        );
    }
    // A transit height past any height, below the UAV's floor, or on a scenario with no
    // fields: refused naming the key.
    for (k, (scenario, to, why)) in [
        ("fields", "transit_agl_m = 1e308", "1e308"),
        ("fields", "transit_agl_m = -3.0", "-3"),
        ("fields", "transit_agl_m = 1.0", "below uav.min_agl_m"),
        ("inspection", "transit_agl_m=30", "covers no fields"),
    ]
    .iter()
    .enumerate()
    {
        let err = if *scenario == "fields" {
            let text =
                fields_with(|t| t.replacen("\n[mission]\n", &format!("\n[mission]\n{to}\n"), 1));
            assert!(text.contains(to), "{to}");
            cmd("plan")
                .args([&write(d, &format!("t{k}.toml"), &text), "-q"])
                .fails()
        } else {
            cmd("plan")
                .args([scenario, "--set", format!("mission.{to}").as_str(), "-q"])
                .fails()
        };
        assert!(
            err.contains("mission.transit_agl_m") && err.contains(why) && numbers_are_short(&err),
            "{to}: {err}"
        );
    }
    // Wind: a speed past any gale, and 100,000 layers refused before they are checked.
    let windy = fields_with(|t| {
        t.replacen(
            "[mission]",
            "[wind]\nspeed_mps = 1e308\nfrom_deg = 270.0\n\n[mission]",
            1,
        )
    });
    let err = cmd("plan")
        .args([&write(d, "w.toml", &windy), "-q"])
        .fails();
    assert!(
        err.contains("wind.speed_mps") && numbers_are_short(&err),
        "{err}"
    );
    let mut layers = String::from("[wind]\nspeed_mps = 5.0\nfrom_deg = 270.0\n");
    for i in 0..100_000 {
        layers.push_str(&format!(
            "[[wind.layers]]\nabove_m = {i}.0\nspeed_mps = 6.0\nfrom_deg = 270.0\n"
        ));
    }
    let text = fields_with(|t| t.replacen("[mission]", &format!("{layers}\n[mission]"), 1));
    let t0 = Instant::now();
    let err = cmd("plan")
        .args([&write(d, "layers.toml", &text), "-q"])
        .fails();
    assert!(err.contains("at most 64 layers, got 100000"), "{err}");
    assert!(t0.elapsed() < Duration::from_secs(10), "{:?}", t0.elapsed());
}

#[test]
fn a_coverage_goal_away_from_the_start_is_refused_and_headings_wrap() {
    let dir = tempfile::tempdir().expect("temp dir");
    let away = fields_with(|t| {
        t.replacen(
            "[goal]\nposition = [200.0, 1300.0, 70.0]",
            "[goal]\nposition = [900.0, 1300.0, 70.0]",
            1,
        )
    });
    let err = cmd("plan")
        .args([&write(dir.path(), "away.toml", &away), "-q"])
        .fails();
    assert!(
        err.contains("goal.position") && err.contains("set goal.position to the start"),
        "{err}"
    );
    // A heading of 370 degrees is 10: the same pattern, reported as 10.
    let plan = |heading: &str, name: &str| {
        let text = fields_with(|t| {
            t.replacen(
                "swath_m = 12.0",
                &format!("swath_m = 12.0\nheading_deg = {heading}"),
                1,
            )
        });
        cmd("plan")
            .args([&write(dir.path(), name, &text)])
            .args(["--particles", "4", "--iterations", "2", "-q"])
            .json()
    };
    let (a, b) = (plan("370.0", "h370.toml"), plan("10.0", "h10.toml"));
    let heading = |v: &serde_json::Value| v["coverage"]["fields"][0]["heading_deg"].as_f64();
    assert_eq!(heading(&a), Some(10.0), "{}", a["coverage"]["fields"][0]);
    assert_eq!(heading(&a), heading(&b));
    assert_eq!(
        a["coverage"]["fields"][0]["swaths"],
        b["coverage"]["fields"][0]["swaths"]
    );
}

#[test]
fn outline_files_meet_the_vertex_cap_in_bounded_time() {
    let dir = tempfile::tempdir().expect("temp dir");
    let d = dir.path();
    // 300,000 distinct vertices on a ring around home (about 8 MB of either format).
    let n = 300_000;
    let ring: Vec<[f64; 2]> = (0..=n)
        .map(|k| {
            let a = std::f64::consts::TAU * (k % n) as f64 / n as f64;
            [10.404 + 0.003 * a.cos(), 52.3165 + 0.002 * a.sin()]
        })
        .collect();
    let geojson = serde_json::json!({"type": "Polygon", "coordinates": [ring]}).to_string();
    std::fs::write(d.join("big.geojson"), geojson).expect("write");
    let coords: Vec<String> = ring.iter().map(|p| format!("{},{}", p[0], p[1])).collect();
    let kml = format!(
        "<kml><Placemark><Polygon><outerBoundaryIs><LinearRing><coordinates>{}</coordinates></LinearRing></outerBoundaryIs></Polygon></Placemark></kml>",
        coords.join(" ")
    );
    std::fs::write(d.join("big.kml"), kml).expect("write");
    for file in ["big.geojson", "big.kml"] {
        let text = fields_with(|t| {
            t.replacen(
                "polygon = [[700.0, 1600.0], [1050.0, 1600.0], [1050.0, 1800.0], [700.0, 1800.0]]",
                &format!("file = \"{file}\""),
                1,
            )
        });
        let scenario = write(d, "big.toml", &text);
        let t0 = Instant::now();
        let err = cmd("scenario")
            .args(["check", &scenario])
            .current_dir(d)
            .fails();
        assert!(
            t0.elapsed() < Duration::from_secs(10),
            "{file}: {:?}",
            t0.elapsed()
        );
        assert!(
            err.contains("fields[0].file")
                && err.contains("at most 5000 vertices (outline and holes), got 300000"),
            "{file}: {err}"
        );
    }
    // The KML reader's own limit names KML.
    let huge = d.join("huge.kml");
    let f = std::fs::File::create(&huge).expect("create");
    f.set_len(17 << 20).expect("size");
    let text = fields_with(|t| {
        t.replacen(
            "polygon = [[700.0, 1600.0], [1050.0, 1600.0], [1050.0, 1800.0], [700.0, 1800.0]]",
            "file = \"huge.kml\"",
            1,
        )
    });
    let err = cmd("scenario")
        .args(["check", &write(d, "huge.toml", &text)])
        .current_dir(d)
        .fails();
    assert!(err.contains("KML") && !err.contains("GeoJSON"), "{err}");
}

#[test]
fn evaluate_refuses_vectors_too_long_to_sample() {
    let dir = tempfile::tempdir().expect("temp dir");
    for v in ["1e9", "1e12", "1e200", "1e308"] {
        let vectors = write(dir.path(), "v.json", &format!("[[{}]]", [v; 9].join(", ")));
        let t0 = Instant::now();
        let err = cmd("evaluate")
            .args(["paper", "--vectors", &vectors])
            .fails();
        assert!(
            t0.elapsed() < Duration::from_secs(10),
            "{v}: {:?}",
            t0.elapsed()
        );
        assert!(
            err.contains("vector 0") && err.contains("a path may be") && numbers_are_short(&err),
            "{v}: {err}"
        );
    }
}

#[test]
fn thread_counts_and_seeds_out_of_range_are_named() {
    let dir = tempfile::tempdir().expect("temp dir");
    let t0 = Instant::now();
    let err = cmd("plan").args(["--threads", "100000", "-q"]).fails();
    assert!(
        err.contains("--threads") && err.contains("between 1 and 256"),
        "{err}"
    );
    let jobs = write(
        dir.path(),
        "jobs.jsonl",
        "{\"id\": \"a\", \"scenario\": \"paper\"}\n",
    );
    let out = dir.path().join("r.jsonl");
    let err = cmd("batch")
        .args([&jobs, "--threads", "100000", "-o"])
        .arg(&out)
        .fails();
    assert!(err.contains("between 1 and 256") && !out.exists(), "{err}");
    assert!(t0.elapsed() < Duration::from_secs(10), "{:?}", t0.elapsed());
    // A budget that would size its records past memory is refused, not aborted.
    let err = cmd("compare")
        .args(["--budget", "1000000000000", "--runs", "2", "--no-reference"])
        .fails();
    assert!(
        err.contains("--budget: must be at most 1000000000"),
        "{err}"
    );
    for sub in ["plan", "compare"] {
        let err = cmd(sub).args(["--seed", "-1"]).fails();
        assert!(
            err.contains("--seed") && err.contains("must be a whole number from 0"),
            "{sub}: {err}"
        );
    }
}

/// A reader that goes away before the output is written (`agripath ... | head`) gets no
/// panic and no backtrace: the output is dropped and the command ends as it would have.
#[test]
fn a_closed_pipe_is_no_panic() {
    for args in [
        &[
            "plan",
            "paper",
            "--quiet",
            "--format",
            "json",
            "--iterations",
            "2",
        ][..],
        &["scenario", "show", "paper"][..],
        &["scenario", "list"][..],
    ] {
        let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_agripath"))
            .args(args)
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .expect("runs");
        // The read end closed before anything is written.
        drop(child.stdout.take());
        let out = child.wait_with_output().expect("ends");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert!(out.status.success(), "{args:?}: {err}");
    }
}
