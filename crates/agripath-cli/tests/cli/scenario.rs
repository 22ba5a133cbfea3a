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
        .filter(|f| !f.ends_with("Cargo.toml") && !f.starts_with("fuzz/"))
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
