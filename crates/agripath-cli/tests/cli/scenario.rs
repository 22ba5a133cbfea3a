//! `agripath scenario`: show, check, built-ins written out.

use serde_json::Value;

use std::path::Path;

use crate::common::*;

#[test]
fn shown_scenario_loads_back_and_plans_the_same() {
    let dir = tempfile::tempdir().expect("temp dir");
    let file = write(dir.path(), "paper.toml", &paper_text());
    let o = agripath(&["scenario", "check", &file]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("valid"));
    let from_file = without_timings(cmd("plan").arg(&file).quick().json());
    let built_in = without_timings(cmd("plan").quick().json());
    assert_eq!(from_file, built_in);
}

#[test]
fn a_built_in_written_out_plans_exactly_as_the_built_in() {
    let dir = tempfile::tempdir().expect("temp dir");
    let strip = |mut v: Value| {
        fn walk(v: &mut Value) {
            match v {
                Value::Object(m) => {
                    m.retain(|k, _| !k.ends_with("time_s") && k != "source");
                    m.values_mut().for_each(walk);
                }
                Value::Array(a) => a.iter_mut().for_each(walk),
                _ => {}
            }
        }
        walk(&mut v);
        v
    };
    for (name, files) in [
        ("inspection", vec!["inspection-scan.csv"]),
        ("spso-christmas", vec!["ChrismasTerrain.tif"]),
    ] {
        let out = dir.path().join(name);
        let o = agripath(&[
            "scenario",
            "show",
            name,
            "--out",
            out.to_str().expect("utf-8"),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        for f in files.iter().chain(&[format!("{name}.toml").as_str()]) {
            assert!(out.join(f).is_file(), "{name}: {f}");
        }
        let file = out.join(format!("{name}.toml"));
        let built_in = strip(cmd("plan").arg(name).quick().json());
        let written = strip(cmd("plan").arg(&file).quick().json());
        assert_eq!(built_in, written, "{name}");
    }
    let o = agripath(&["scenario", "show", "nope", "--out", "x"]);
    assert!(!o.status.success() && stderr(&o).contains("no built-in scenario `nope`"));
}

#[test]
fn every_scenario_file_in_the_repository_checks_where_it_lies() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let listed = std::process::Command::new("git")
        .args(["ls-files", "*.toml"])
        .current_dir(&root)
        .output()
        .expect("git runs");
    let files: Vec<String> = String::from_utf8_lossy(&listed.stdout)
        .lines()
        .filter(|f| {
            // The fuzz seeds are scenario files too; the fuzz workspace's manifests are not.
            !f.ends_with("Cargo.toml")
                && !f.ends_with("pyproject.toml")
                && (!f.starts_with("fuzz/") || f.starts_with("fuzz/seeds/"))
        })
        .map(str::to_string)
        .collect();
    assert!(files.len() >= 4, "{files:?}");
    for f in &files {
        let path = root.join(f);
        let folder = path.parent().expect("folder");
        let name = path.file_name().expect("name");
        let o = cmd("scenario")
            .arg("check")
            .arg(name)
            .current_dir(folder)
            .output();
        assert!(o.status.success(), "{f}: {}", stderr(&o));
        assert!(stdout(&o).contains(": valid"), "{f}");
    }
}

#[test]
fn set_edits_the_document_and_reads_a_dem_it_names_anew() {
    let dir = tempfile::tempdir().expect("temp dir");
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let text = std::fs::read_to_string(root.join("scenarios/spso-christmas-metres.toml"))
        .expect("scenario")
        .replace(
            "../data/spso-christmas/ChrismasTerrain.tif",
            "christmas.tif",
        );
    write(dir.path(), "s.toml", &text);
    std::fs::copy(
        root.join("data/spso-christmas/ChrismasTerrain.tif"),
        dir.path().join("christmas.tif"),
    )
    .expect("copy");
    // A flat 200 m ground in 100 m cells over the whole space, beside the scenario.
    let mut grid = String::from(
        "ncols 54\nnrows 45\nxllcorner 0\nyllcorner 0\ncellsize 100\nNODATA_value -9999\n",
    );
    for _ in 0..45 {
        grid.push_str(&vec!["200"; 54].join(" "));
        grid.push('\n');
    }
    write(dir.path(), "flat.asc", &grid);
    let plan = |set: &[&str]| {
        cmd("plan")
            .arg("s.toml")
            .args(set)
            .quick()
            .current_dir(dir.path())
            .json()
    };
    let real = plan(&[]);
    // The DEM read anew, relative to the scenario's folder: heights are those of the
    // flat ground, 200 m everywhere.
    let flat = plan(&["--set", "terrain.dem.path=\"flat.asc\""]);
    let agl = |v: &Value| {
        v["path"]
            .as_array()
            .expect("path")
            .iter()
            .map(|p| p[2].as_f64().expect("z") - 200.0)
            .fold(f64::INFINITY, f64::min)
    };
    let min = flat["min_clearance_m"].as_f64().expect("clearance");
    assert!((agl(&flat) - min).abs() < 1e-6, "{} vs {min}", agl(&flat));
    assert_ne!(real["path"], flat["path"]);
    assert_eq!(
        flat["source"]["overrides"][0], "terrain.dem.path=\"flat.asc\"",
        "{}",
        flat["source"]
    );
    // A DEM that is not there: the key and the file are named.
    let err = cmd("plan")
        .args(["s.toml", "--set", "terrain.dem.path=\"gone.tif\""])
        .quick()
        .current_dir(dir.path())
        .fails();
    assert!(
        err.contains("terrain.dem.path") && err.contains("gone.tif"),
        "{err}"
    );
}

/// `scenario new coverage --field FILE` writes a scenario that passes `scenario check` and
/// plans: home at the field's middle, the space round it, no `[goal]` (a coverage mission
/// returns to its start), the field file named beside it; refused where it would overwrite.
#[test]
fn a_new_coverage_scenario_for_a_field_file_checks_and_plans() {
    let dir = tempfile::tempdir().expect("temp dir");
    let field = dir.path().join("l-pond.geojson");
    std::fs::write(
        &field,
        r#"{"type": "Polygon", "coordinates": [
  [[10.400, 52.300], [10.404, 52.300], [10.404, 52.3015], [10.402, 52.3015], [10.402, 52.303], [10.400, 52.303], [10.400, 52.300]],
  [[10.4005, 52.3005], [10.4010, 52.3005], [10.4010, 52.3009], [10.4005, 52.3009], [10.4005, 52.3005]]]}"#,
    )
    .expect("write");
    let toml = dir.path().join("l-pond.toml");
    let args = [
        "scenario",
        "new",
        "coverage",
        "--field",
        field.to_str().expect("utf-8"),
        "--ground-m",
        "80",
        "--out",
        toml.to_str().expect("utf-8"),
    ];
    let o = agripath(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&toml).expect("written");
    assert!(!text.lines().any(|l| l.trim() == "[goal]"), "{text}");
    assert!(text.contains("file = \"l-pond.geojson\""), "{text}");
    assert!(text.contains("home = [52.30"), "{text}");
    let o = agripath(&["scenario", "check", toml.to_str().expect("utf-8")]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v = plan_json(&[toml.to_str().expect("utf-8"), "-q"]);
    assert_eq!(v["feasible"], true, "{}", v["violations"]);
    let f = &v["coverage"]["fields"][0];
    assert!(f["covered_fraction"].as_f64().expect("share") > 0.99, "{f}");
    assert!(f["sprayed_outside_m2"].as_f64().expect("m²") < 1.0, "{f}");
    // Not over an existing file; a bad ground altitude named.
    let o = agripath(&args);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("exists already"), "{}", stderr(&o));
    let o = agripath(&[
        "scenario",
        "new",
        "coverage",
        "--field",
        field.to_str().expect("utf-8"),
        "--ground-m",
        "1e9",
    ]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("--ground-m"), "{}", stderr(&o));
}
