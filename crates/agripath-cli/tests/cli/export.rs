//! `agripath export` and `plan --export`: anchors, feasibility, formats, altitude references.

use std::path::Path;

use serde_json::Value;

use crate::common::*;

#[test]
fn export_needs_an_anchor_and_a_feasible_plan() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("m.plan");
    let o = agripath(&[
        "plan",
        "-q",
        "--particles",
        "20",
        "--iterations",
        "5",
        "--export",
        "qgc-plan",
        "--export-file",
        &out.display().to_string(),
    ]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("no [geo] table") && stderr(&o).contains("home ="),
        "{}",
        stderr(&o)
    );
    assert!(!out.exists());
    // An infeasible plan over the real DEM is refused too.
    let file =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/spso-christmas-metres.toml");
    let f = file.to_str().expect("utf-8");
    let plan = dir.path().join("plan.json");
    let o = agripath(&[
        "plan",
        f,
        "-q",
        "--particles",
        "4",
        "--iterations",
        "1",
        "--format",
        "json",
    ]);
    std::fs::write(&plan, &o.stdout).expect("write");
    let v: Value = serde_json::from_slice(&o.stdout).expect("json");
    if v["feasible"] == false {
        let o = agripath(&[
            "export",
            &plan.display().to_string(),
            "--scenario",
            f,
            "--to",
            "wpl",
            "-o",
            &out.display().to_string(),
        ]);
        assert!(!o.status.success());
        assert!(stderr(&o).contains("not feasible"), "{}", stderr(&o));
        assert!(!out.exists());
    }
    // A refused export leaves none of the run's other files behind either.
    let run_dir = dir.path().join("run");
    let o = agripath(&[
        "plan",
        f,
        "-q",
        "--particles",
        "4",
        "--iterations",
        "1",
        "--out",
        run_dir.to_str().expect("utf-8"),
        "--export",
        "wpl",
        "--export-file",
        out.to_str().expect("utf-8"),
    ]);
    if !o.status.success() {
        let left: Vec<_> = std::fs::read_dir(&run_dir)
            .map(|d| d.collect())
            .unwrap_or_default();
        assert!(left.is_empty(), "{left:?}");
        assert!(!out.exists());
    }
    // A plan file that is not one.
    std::fs::write(&plan, "{\"scenario\": \"paper\", \"path\": 3}").expect("write");
    let o = agripath(&[
        "export",
        &plan.display().to_string(),
        "--to",
        "csv",
        "-o",
        &out.display().to_string(),
    ]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("key `path`"), "{}", stderr(&o));
    // The terrain frame is ArduPilot's alone.
    let o = agripath(&[
        "plan",
        f,
        "-q",
        "--export",
        "qgc-plan",
        "--export-file",
        &out.display().to_string(),
        "--firmware",
        "px4",
        "--altitude",
        "terrain",
    ]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("ArduPilot only"), "{}", stderr(&o));
    assert!(!out.exists());
}

#[test]
fn exported_csv_follows_the_plan() {
    let dir = tempfile::tempdir().expect("temp dir");
    let file =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/spso-christmas-metres.toml");
    let out = dir.path().join("m.csv");
    let o = agripath(
        &[file.to_str().expect("utf-8"), "-q"]
            .iter()
            .fold(vec!["plan"], |mut v, a| {
                v.push(a);
                v
            })
            .into_iter()
            .chain([
                "--format",
                "json",
                "--export",
                "csv",
                "--export-file",
                out.to_str().expect("utf-8"),
            ])
            .collect::<Vec<_>>(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).expect("json");
    let csv = std::fs::read_to_string(&out).expect("csv");
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().expect("number")).collect())
        .collect();
    assert_eq!(rows.len(), v["path"].as_array().map_or(0, Vec::len));
    for r in &rows {
        assert!((100.0..=200.0).contains(&r[7]), "AGL {}", r[7]);
        assert!(
            (r[4] + 10.5).abs() < 0.1 && (r[5] - 105.6).abs() < 0.1,
            "Christmas Island: {r:?}"
        );
        assert!((r[6] - r[3]).abs() < 1e-9, "local z is AMSL here");
    }
}

#[test]
fn relative_altitudes_away_from_home_altitude_are_pointed_out() {
    let dir = tempfile::tempdir().expect("temp dir");
    let file =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/spso-christmas-metres.toml");
    let plan = dir.path().join("plan.json");
    let o = agripath(&[
        "plan",
        file.to_str().expect("utf-8"),
        "-q",
        "--particles",
        "30",
        "--iterations",
        "30",
        "--format",
        "json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    std::fs::write(&plan, &o.stdout).expect("write");
    let export = |altitude: &str, home: &str, out: &Path, more: &[&str]| {
        let mut args = vec![
            "export",
            plan.to_str().expect("utf-8"),
            "--scenario",
            file.to_str().expect("utf-8"),
            "--to",
            "wpl",
            "-o",
            out.to_str().expect("utf-8"),
            "--altitude",
            altitude,
            "--home",
            home,
        ];
        args.extend_from_slice(more);
        agripath(&args)
    };
    // Home is at 82.4 m AMSL; the ground under the start at 216.9 m: relative altitudes
    // would all be flown 134.5 m off. Refused, no file, unless asked for.
    let refused = dir.path().join("refused.wpl");
    let o = export("relative", "geo", &refused, &[]);
    let err = stderr(&o);
    assert!(!o.status.success() && !refused.exists(), "{err}");
    assert!(
        err.contains("above [geo] home at 82.4 m AMSL")
            && err.contains("216.9 m AMSL, 134.5 m higher")
            && err.contains("--allow-home-offset"),
        "{err}"
    );
    for (altitude, warned) in [("relative", true), ("amsl", false), ("terrain", false)] {
        let out = dir.path().join(format!("{altitude}.wpl"));
        let o = export(altitude, "geo", &out, &["--allow-home-offset"]);
        assert!(o.status.success(), "{}", stderr(&o));
        let err = stderr(&o);
        assert_eq!(
            err.contains("WARNING (--allow-home-offset): altitudes are relative to [geo] home at 82.4 m AMSL")
                && err.contains("ground under the start is at 216.9 m AMSL"),
            warned,
            "{altitude}: {err}"
        );
        assert!(out.exists());
    }
    // Home at the launch point: no warning, and the altitudes measured from there.
    let out = dir.path().join("start.wpl");
    let o = export("relative", "start", &out, &[]);
    assert!(
        o.status.success() && !stderr(&o).contains("WARNING"),
        "{}",
        stderr(&o)
    );
    let geo = dir.path().join("geo.wpl");
    assert!(export("relative", "geo", &geo, &["--allow-home-offset"])
        .status
        .success());
    let rows = |f: &Path| -> Vec<Vec<f64>> {
        std::fs::read_to_string(f)
            .expect("written")
            .lines()
            .skip(1)
            .map(|l| {
                l.split('\t')
                    .map(|x| x.parse().unwrap_or(f64::NAN))
                    .collect()
            })
            .collect()
    };
    let (s, g) = (rows(&out), rows(&geo));
    assert!(
        (s[0][10] - 216.9).abs() < 0.05,
        "home is the ground under the start: {:?}",
        s[0]
    );
    assert!((g[0][10] - 82.4).abs() < 1e-9);
    // The positioned items (not the landing, whose altitude is not used, nor the speed
    // items, which have no position).
    for (a, b) in s[1..]
        .iter()
        .zip(&g[1..])
        .filter(|(a, _)| a[3] != 21.0 && a[3] != 178.0)
    {
        // The same waypoints, 134.5 m lower relative to the higher home (3 decimals each).
        assert!(
            (b[10] - a[10] - (s[0][10] - 82.4)).abs() < 2e-3,
            "{a:?} vs {b:?}"
        );
    }
}

/// The repository's root, where `scenarios/` lies.
fn repo() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

#[test]
fn a_saved_plan_exports_from_any_folder_and_a_changed_scenario_is_refused() {
    let dir = tempfile::tempdir().expect("temp dir");
    let elsewhere = dir.path().join("elsewhere");
    std::fs::create_dir(&elsewhere).expect("folder");

    // Planned from the repository root with a relative path, exported from another folder.
    let o = cmd("plan")
        .args([
            "scenarios/spso-christmas-metres.toml",
            "--format",
            "json",
            "-q",
        ])
        .args(["--set", "planner.sample_spacing_m=40.0"])
        .current_dir(&repo())
        .ok();
    let plan: Value = serde_json::from_slice(&o.stdout).expect("JSON");
    assert_eq!(plan["source"]["kind"], "file");
    let location = plan["source"]["location"].as_str().expect("location");
    assert!(Path::new(location).is_absolute(), "{location}");
    assert!(
        location.ends_with("spso-christmas-metres.toml"),
        "{location}"
    );
    assert_eq!(plan["source"]["digest"].as_str().map(str::len), Some(64));
    assert_eq!(
        plan["source"]["overrides"],
        serde_json::json!(["planner.sample_spacing_m=40.0"])
    );
    std::fs::write(dir.path().join("plan.json"), &o.stdout).expect("write");
    cmd("export")
        .args(["../plan.json", "--to", "qgc-plan", "-o", "f.plan"])
        .current_dir(&elsewhere)
        .ok();
    assert!(elsewhere.join("f.plan").is_file());

    // A scenario file that changed since planning is refused, naming it and the remedy.
    let scen = dir.path().join("s.toml");
    let dem = repo().join("data/spso-christmas/ChrismasTerrain.tif");
    let text = std::fs::read_to_string(repo().join("scenarios/spso-christmas-metres.toml"))
        .expect("scenario")
        .replace(
            "../data/spso-christmas/ChrismasTerrain.tif",
            dem.to_str().expect("utf-8"),
        );
    std::fs::write(&scen, &text).expect("write");
    let o = cmd("plan")
        .args(["s.toml", "--format", "json", "-q"])
        .current_dir(dir.path())
        .ok();
    std::fs::write(dir.path().join("plan2.json"), &o.stdout).expect("write");
    std::fs::write(&scen, format!("{text}\n# edited after planning\n")).expect("edit");
    let err = cmd("export")
        .args(["../plan2.json", "--to", "wpl", "-o", "g.waypoints"])
        .current_dir(&elsewhere)
        .fails();
    assert!(err.contains("s.toml"), "{err}");
    assert!(err.contains("changed since the plan was made"), "{err}");
    assert!(err.contains("--scenario"), "{err}");
    assert!(!elsewhere.join("g.waypoints").exists());
    // Naming the scenario takes the user's word for it.
    cmd("export")
        .args([
            "../plan2.json",
            "--to",
            "wpl",
            "-o",
            "g.waypoints",
            "--scenario",
        ])
        .arg(&scen)
        .current_dir(&elsewhere)
        .ok();
    assert!(elsewhere.join("g.waypoints").is_file());
    // A scenario that moved away is refused the same way.
    std::fs::rename(&scen, dir.path().join("moved.toml")).expect("move");
    let err = cmd("export")
        .args(["../plan2.json", "--to", "kml", "-o", "h.kml"])
        .current_dir(&elsewhere)
        .fails();
    assert!(
        err.contains("s.toml") && err.contains("cannot be read"),
        "{err}"
    );
    assert!(err.contains("--scenario"), "{err}");
    assert!(!elsewhere.join("h.kml").exists());
}

#[test]
fn a_plan_of_an_inline_scenario_asks_for_the_scenario_file() {
    let dir = tempfile::tempdir().expect("temp dir");
    let text = std::fs::read_to_string(repo().join("scenarios/spso-christmas-metres.toml"))
        .expect("scenario");
    let dem = repo().join("data/spso-christmas/ChrismasTerrain.tif");
    let mut scenario: toml::Table = text
        .replace(
            "../data/spso-christmas/ChrismasTerrain.tif",
            dem.to_str().expect("utf-8"),
        )
        .parse()
        .expect("TOML");
    scenario.insert("planner".into(), toml::Value::Table(toml::Table::new()));
    let job = serde_json::json!({"id": "inline", "scenario": scenario, "set": ["planner.particles=20", "planner.iterations=10"]});
    std::fs::write(dir.path().join("jobs.jsonl"), format!("{job}\n")).expect("write");
    cmd("batch")
        .args(["jobs.jsonl", "-o", "out.jsonl"])
        .current_dir(dir.path())
        .ok();
    let line = std::fs::read_to_string(dir.path().join("out.jsonl")).expect("results");
    let plan: Value = serde_json::from_str(line.trim()).expect("JSON");
    assert_eq!(plan["source"]["kind"], "inline");
    std::fs::write(dir.path().join("plan.json"), line.trim()).expect("write");
    let err = cmd("export")
        .args(["plan.json", "--to", "csv", "-o", "p.csv"])
        .current_dir(dir.path())
        .fails();
    assert!(
        err.contains("inline") && err.contains("--scenario"),
        "{err}"
    );
}

#[test]
fn a_forged_saved_plan_is_checked_along_its_whole_path() {
    let dir = tempfile::tempdir().expect("temp dir");
    let v = cmd("plan")
        .arg(repo().join("scenarios/spso-christmas-metres.toml"))
        .arg("-q")
        .json();
    assert_eq!(v["feasible"], true, "{}", v["violations"]);
    let path: Vec<Value> = v["path"].as_array().expect("path").clone();
    let forge = |name: &str, path: Vec<Value>| {
        let mut f = v.clone();
        f["path"] = Value::Array(path);
        write(dir.path(), name, &f.to_string())
    };
    let mut back = path.clone();
    back.reverse();
    let thrice: Vec<Value> = path
        .iter()
        .chain(&back[1..])
        .chain(&path[1..])
        .cloned()
        .collect();
    let mut far = path.clone();
    far[3] = serde_json::json!([1e12, 1e12, 300.0]);
    let mut huge = path.clone();
    huge[3] = serde_json::json!([1e308, 2000.0, 300.0]);
    let cases = [
        ("thrice.json", thrice, "more than the 15000 m"),
        (
            "mid-air.json",
            path[5..].to_vec(),
            "not at the scenario's start",
        ),
        ("far.json", far, "point 3"),
        ("huge.json", huge, "outside the planning space"),
    ];
    for (name, p, why) in cases {
        let plan = forge(name, p);
        let out = dir.path().join(format!("{name}.plan"));
        let err = cmd("export")
            .args([plan.as_str(), "--to", "qgc-plan", "-o"])
            .arg(&out)
            .fails();
        assert!(err.contains(why), "{name}: {err}");
        assert!(!err.contains("panicked"), "{name}: {err}");
        assert!(!out.exists(), "{name}");
    }
    // The plan as it was exports.
    let plan = forge("as-is.json", path);
    cmd("export")
        .args([plan.as_str(), "--to", "csv", "-o"])
        .arg(dir.path().join("ok.csv"))
        .ok();
}

/// A spraying field in longitude and latitude, flat ground at 0 (no DEM, `terrain.base_m`
/// left at 0) under a `[geo] home` at 60 m AMSL: the new user's case.
fn datum_scenario(datum: &str) -> String {
    format!(
        r#"name = "datum"
[space]
x = [-200.0, 1000.0]
y = [-200.0, 1000.0]
z = [0.0, 200.0]
[start]
position = [0.0, 0.0, 5.0]
[goal]
position = [0.0, 0.0, 5.0]
[uav]
mass_kg = 20.0
cargo_kg = 10.0
max_cargo_kg = 20.0
max_path_m = 20000.0
min_agl_m = 2.0
max_alt_m = 200.0
max_pitch_deg = 30.0
[uav.energy]
battery_wh = 2000.0
[mission]
cruise_speed_mps = 8.0
[[fields]]
name = "plot"
polygon_lonlat = [[10.4029, 52.3018], [10.4059, 52.3018], [10.4059, 52.3036], [10.4029, 52.3036]]
swath_m = 12.0
agl_m = 3.0
rate_l_per_ha = 10.0
[geo]
home = [52.3, 10.4, 60.0]
{datum}
"#
    )
}

#[test]
fn a_home_above_the_modelled_ground_is_refused_in_every_frame() {
    let dir = tempfile::tempdir().expect("temp dir");
    let file = write(dir.path(), "datum.toml", &datum_scenario(""));
    let run = dir.path().join("run");
    cmd("plan")
        .args([&file, "-q", "--out", run.to_str().expect("utf-8")])
        .ok();
    let plan = run.join("plan.json");
    let export = |altitude: &str, home: &str, out: &Path, more: &[&str]| {
        let mut c = cmd("export")
            .arg(&plan)
            .args(["--to", "wpl", "--altitude", altitude, "--home", home, "-o"])
            .arg(out);
        c = c.args(more);
        c.output()
    };
    for altitude in ["amsl", "relative", "terrain"] {
        for home in ["geo", "start"] {
            let out = dir.path().join(format!("{altitude}-{home}.wpl"));
            let o = export(altitude, home, &out, &[]);
            let err = stderr(&o);
            assert!(!o.status.success(), "{altitude} {home}: written");
            assert!(
                std::fs::read_dir(dir.path()).expect("dir").all(|e| !e
                    .expect("entry")
                    .path()
                    .to_string_lossy()
                    .ends_with(".wpl")),
                "{altitude} {home}: a file was left"
            );
            assert!(
                err.contains("[geo] home is at 60 m AMSL")
                    && err.contains("is at 0 m AMSL")
                    && err.contains("would be 58 m below it")
                    && err.contains("geo.datum_amsl_m = 60")
                    && err.contains("terrain.base_m")
                    && err.contains("--allow-datum-mismatch"),
                "{altitude} {home}: {err}"
            );
        }
    }
    // The override writes the model's altitudes, and says so.
    let out = dir.path().join("forced.wpl");
    let o = export("amsl", "geo", &out, &["--allow-datum-mismatch"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("WARNING (--allow-datum-mismatch)"),
        "{}",
        stderr(&o)
    );
    // `scenario check` shows the datum, home and the ground under both.
    let o = cmd("scenario").args(["check", &file]).ok();
    let text = stdout(&o);
    assert!(
        text.contains("local z 0 is 0 m AMSL (geo.datum_amsl_m)")
            && text.contains("0.0 m AMSL under [geo] home")
            && text.contains("0.0 m AMSL under the start")
            && text.contains("WARNING: 60.0 m below home's altitude")
            && text.contains("field         plot: "),
        "{text}"
    );
    // With the datum set, every item lies at least the lowest planned height above the
    // ground, now at 60 m AMSL.
    let fixed = write(
        dir.path(),
        "fixed.toml",
        &datum_scenario("datum_amsl_m = 60.0"),
    );
    let out = dir.path().join("fixed.wpl");
    cmd("plan")
        .args([&fixed, "-q", "--export", "wpl", "--export-file"])
        .arg(&out)
        .ok();
    let mut items = 0;
    for entry in std::fs::read_dir(dir.path()).expect("dir") {
        let path = entry.expect("entry").path();
        let name = path
            .file_name()
            .expect("name")
            .to_string_lossy()
            .to_string();
        if !name.starts_with("fixed-flight-") {
            continue;
        }
        for line in std::fs::read_to_string(&path)
            .expect("read")
            .lines()
            .skip(2)
        {
            let f: Vec<&str> = line.split('\t').collect();
            // Takeoff (22) and waypoints (16) carry positions.
            if f[3] == "16" || f[3] == "22" {
                let alt: f64 = f[10].parse().expect("altitude");
                assert!(alt >= 60.0 + 1.99, "{name}: {line}");
                items += 1;
            }
        }
    }
    assert!(items > 10, "{items} positioned items");
}

#[test]
fn export_options_past_their_ranges_are_refused_before_planning() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("x.plan");
    let scenario = repo().join("scenarios/spso-christmas-metres.toml");
    for (flag, value, want) in [
        (
            "--cruise-speed",
            "1e308",
            "--cruise-speed: must be greater than 0 and at most 150 m/s, got 1e308",
        ),
        (
            "--hover-speed",
            "0",
            "--hover-speed: must be greater than 0",
        ),
        (
            "--tolerance",
            "1e9",
            "--tolerance: must be between 0 and 1000 metres, got 1000000000",
        ),
        (
            "--max-waypoints",
            "1000000",
            "--max-waypoints: must be between 2 and 10000",
        ),
        (
            "--servo-channel",
            "999",
            "--servo-channel: must be between 1 and 32, got 999",
        ),
        (
            "--servo-on-pwm",
            "60000",
            "--servo-on-pwm: must be between 500 and 2500",
        ),
    ] {
        let t0 = std::time::Instant::now();
        let err = cmd("plan")
            .arg(&scenario)
            .args([
                "-q",
                "--export",
                "qgc-plan",
                "--sprayer",
                "servo",
                flag,
                value,
            ])
            .arg("--export-file")
            .arg(&out)
            .arg("--out")
            .arg(dir.path().join("run"))
            .fails();
        assert!(err.contains(want), "{flag}: {err}");
        // Nothing made: not the file, not the run's folder.
        assert!(!out.exists() && !dir.path().join("run").exists());
        // Refused before planning, not after.
        assert!(t0.elapsed() < std::time::Duration::from_secs(5), "{flag}");
    }
}
