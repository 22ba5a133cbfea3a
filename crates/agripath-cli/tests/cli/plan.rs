//! `agripath plan`: the plan contract, tables, overrides, output files, time limits.

use std::path::Path;

use serde_json::Value;

use crate::common::*;

#[test]
fn plan_json_follows_the_contract() {
    let v = plan_json(&[]);
    assert_eq!(v["scenario"], "paper");
    assert_eq!(v["algorithm"], "cgpso");
    assert_eq!(v["seed"], 1);
    assert_eq!(v["feasible"], true, "{}", v["violations"]);
    assert_eq!(v["violations"].as_array().map(Vec::len), Some(0));
    let cost = &v["cost"];
    let mut sum = 0.0;
    for k in ["length", "collision", "threat", "elevation", "penalty"] {
        sum += cost[k].as_f64().unwrap_or_else(|| panic!("cost.{k}"));
    }
    let total = cost["total"].as_f64().expect("cost.total");
    assert!((total - sum).abs() < 1e-9 * total.abs().max(1.0));
    for k in [
        "length_m",
        "min_clearance_m",
        "max_pitch_deg",
        "time_s",
        "converge_time_s",
    ] {
        assert!(v[k].as_f64().is_some(), "{k} missing");
    }
    assert_eq!(v["iterations"], 100);
    let evals = v["evaluations"].as_u64().expect("evaluations");
    assert!(evals >= 10_100, "{evals}");
    let conv = v["converged_iteration"]
        .as_u64()
        .expect("converged_iteration");
    assert!((1..=100).contains(&conv));
    let history = v["history"].as_array().expect("history");
    assert_eq!(history.len(), 100);
    let h: Vec<f64> = history
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect();
    assert!(
        h.windows(2).all(|w| w[1] <= w[0]),
        "history must not increase"
    );
    assert!((h[99] - total).abs() < 1e-9 * total.max(1.0));
    assert_eq!(v["control_points"].as_array().map(Vec::len), Some(3));
    let path = v["path"].as_array().expect("path");
    let first: Vec<f64> = serde_json::from_value(path[0].clone()).expect("point");
    let last: Vec<f64> = serde_json::from_value(path[path.len() - 1].clone()).expect("point");
    assert_eq!(first, vec![6000.0, 15000.0, 200.0]);
    assert_eq!(last, vec![20000.0, 10000.0, 1000.0]);
    assert!(v["min_clearance_m"].as_f64().unwrap_or(0.0) >= 50.0);
    assert!(v["max_pitch_deg"].as_f64().unwrap_or(90.0) <= 30.0);
}

#[test]
fn same_seed_same_plan_on_one_thread_or_many() {
    let args = ["--particles", "40", "--iterations", "30", "--seed", "11"];
    let one = without_timings(plan_json(&[&args[..], &["--threads", "1"]].concat()));
    let two = without_timings(plan_json(&[&args[..], &["--threads", "2"]].concat()));
    let four = without_timings(plan_json(&[&args[..], &["--threads", "4"]].concat()));
    let again = without_timings(plan_json(&[&args[..], &["--threads", "1"]].concat()));
    assert_eq!(one, two);
    assert_eq!(one, four);
    assert_eq!(one, again);
    let other = without_timings(plan_json(&[
        "--particles",
        "40",
        "--iterations",
        "30",
        "--seed",
        "12",
    ]));
    assert_ne!(one, other, "a different seed should give a different run");
    for algo in ["pso", "cgpso"] {
        let a = without_timings(plan_json(
            &[&args[..], &["--algo", algo, "--threads", "1"]].concat(),
        ));
        let b = without_timings(plan_json(
            &[&args[..], &["--algo", algo, "--threads", "2"]].concat(),
        ));
        assert_eq!(a, b, "{algo}");
    }
}

#[test]
fn table_report_by_default() {
    let o = agripath(&["plan", "--particles", "30", "--iterations", "20"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    for needle in [
        "scenario paper",
        "cost term",
        "total",
        "clearance",
        "pitch",
        "convergence",
    ] {
        assert!(out.contains(needle), "{needle} missing from\n{out}");
    }
}

#[test]
fn broken_scenario_names_the_key_and_writes_nothing() {
    let dir = tempfile::tempdir().expect("temp dir");
    let cases = [
        (
            "max_pitch_deg = 30.0",
            "max_pitch_deg = 95.0",
            "uav.max_pitch_deg",
        ),
        (
            "max_pitch_deg = 30.0",
            "max_pitch_deg = 30.0\nturbo = true",
            "uav.turbo",
        ),
        ("cargo_kg = 5.0", "cargo_kg = 50.0", "uav.cargo_kg"),
        ("particles = 100", "particles = 0", "planner.particles"),
        ("k_h = 0.00015", "k_h = -1.0", "threats.radars[0].k_h"),
        (
            "radius_m = 450.0",
            "radius_m = nan",
            "threats.cylinders[0].radius_m",
        ),
    ];
    for (i, (old, new, key)) in cases.iter().enumerate() {
        let text = paper_text().replacen(old, new, 1);
        let line = text
            .lines()
            .position(|l| l.contains(new.lines().last().unwrap_or(new)))
            .expect("line")
            + 1;
        let file = write(dir.path(), &format!("bad{i}.toml"), &text);
        let out = dir.path().join(format!("out{i}"));
        let o = agripath(&["plan", &file, "--out", &out.display().to_string()]);
        assert!(!o.status.success(), "{key}: accepted");
        let err = stderr(&o);
        assert!(
            err.contains(&format!("bad{i}.toml:{line}")),
            "{key}: no file:line in {err}"
        );
        assert!(err.contains(key), "{key} not named in {err}");
        assert!(stdout(&o).is_empty(), "{key}: wrote to stdout");
        assert!(!out.exists(), "{key}: created the output folder");
        let o = agripath(&["scenario", "check", &file]);
        assert!(!o.status.success());
        assert!(stderr(&o).contains(key));
    }
}

#[test]
fn out_dir_gets_whole_files() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("run");
    let o = agripath(&[
        "plan",
        "--particles",
        "20",
        "--iterations",
        "10",
        "--out",
        &out.display().to_string(),
        "--format",
        "json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let printed: Value = serde_json::from_slice(&o.stdout).expect("json");
    let saved: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("plan.json")).expect("plan.json"))
            .expect("json");
    assert_eq!(without_timings(printed), without_timings(saved.clone()));
    let csv = std::fs::read_to_string(out.join("path.csv")).expect("path.csv");
    assert_eq!(
        csv.lines().count(),
        saved["path"].as_array().map_or(0, Vec::len) + 1
    );
    let names: Vec<String> = std::fs::read_dir(&out)
        .expect("dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !n.contains("partial")), "{names:?}");
}

#[test]
fn set_overrides_any_key() {
    let v = plan_json(&[
        "--set",
        "planner.particles=12",
        "--set",
        "planner.iterations=5",
        "--set",
        "uav.min_agl_m=80",
    ]);
    assert_eq!(v["particles"], 12);
    assert_eq!(v["iterations"], 5);
    let o = agripath(&["plan", "--set", "planner.c2=-3"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("planner.c2"), "{}", stderr(&o));
    let o = agripath(&["plan", "--set", "uav.cargo_kg=11"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("maximum cargo"), "{}", stderr(&o));
}

#[test]
fn bad_arguments_are_refused() {
    let o = agripath(&["plan", "--algo", "sgd"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("unknown algorithm `sgd`"));
    let o = agripath(&["plan", "no-such-scenario"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("neither a scenario file nor a built-in"));
    let o = agripath(&["plan", "--particles", "1"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("planner.particles"));
    let o = agripath(&["plan", "--threads", "0"]);
    assert!(!o.status.success());
    let o = agripath(&["scenario", "list"]);
    assert!(stdout(&o).starts_with("paper"));
}

#[test]
fn plans_over_the_real_spso_dem() {
    let file =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/spso-christmas-metres.toml");
    let v = plan_json(&[
        file.to_str().expect("utf-8 path"),
        "--particles",
        "50",
        "--iterations",
        "50",
    ]);
    assert_eq!(v["scenario"], "spso-christmas-metres");
    assert_eq!(v["feasible"], true, "{}", v["violations"]);
    let clearance = v["min_clearance_m"].as_f64().expect("clearance");
    assert!((100.0..=200.0).contains(&clearance), "{clearance}");
    assert!(v["max_agl_m"].as_f64().unwrap_or(f64::MAX) <= 200.0);
}

#[test]
fn spso_reference_scenario_at_the_reference_budget() {
    let v = plan_json(&["spso-christmas"]);
    assert_eq!(v["scenario"], "spso-christmas");
    assert_eq!(v["algorithm"], "spso");
    assert_eq!(v["evaluations"], 500 * 201);
    assert_eq!(v["feasible"], true, "{}", v["violations"]);
    let cost = v["cost"]["total"].as_f64().expect("cost");
    // The reference code reached 4702 and 4741 in two Octave runs; 5 J1 alone is at least
    // 5 x 922 = 4610 for any path.
    assert!((4610.0..4900.0).contains(&cost), "{cost}");
    let path = v["path"].as_array().expect("path");
    assert_eq!(path.len(), 12, "start, 10 nodes, goal");
    let o = agripath(&["scenario", "check", "spso-christmas"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("216.9 m there"));
    let c = compare_json(&[
        "spso-christmas",
        "--algos",
        "spso,pso",
        "--baseline",
        "spso",
        "--runs",
        "2",
        "--particles",
        "50",
        "--iterations",
        "20",
    ]);
    assert!(c["reference"].is_null());
    assert_eq!(c["budget"], 50 * 21);
    assert!(c["algorithms"]["spso"]["cost"]["best"].as_f64().is_some());
}

#[test]
fn spso_cost_model_needs_a_dem() {
    let text = paper_text() + "\n[cost]\nmodel = \"spso2021\"\n";
    let dir = tempfile::tempdir().expect("temp dir");
    let file = write(dir.path(), "x.toml", &text);
    let o = agripath(&["plan", &file]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("cost.model"), "{}", stderr(&o));
}

#[test]
fn time_limit_returns_the_best_plan_so_far() {
    let v = plan_json(&["--iterations", "100000", "--time-limit", "0.3", "--quiet"]);
    assert_eq!(v["termination"], "time_limit");
    let iterations = v["iterations"].as_u64().expect("iterations");
    assert!(iterations > 0 && iterations < 100_000, "{iterations}");
    assert_eq!(
        v["history"].as_array().map(Vec::len),
        Some(iterations as usize)
    );
    assert!(v["time_s"].as_f64().expect("time_s") < 5.0);
    let o = agripath(&["plan", "--time-limit=0"]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("planner.time_limit_s"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn a_killed_run_leaves_no_partial_file() {
    let bin = assert_cmd::cargo::cargo_bin("agripath");
    let tmp = tempfile::tempdir().expect("tempdir");
    // Kill runs at moments spread over the whole run, the writing of the files included.
    for (i, delay_ms) in (0..400).step_by(20).enumerate() {
        let dir = tmp.path().join(format!("run{i}"));
        let mut child = std::process::Command::new(&bin)
            .args(["plan", "--iterations", "20", "--quiet", "--out"])
            .arg(&dir)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .expect("starts");
        std::thread::sleep(std::time::Duration::from_millis(delay_ms));
        let _ = child.kill();
        let _ = child.wait();
        assert_whole_files(&dir);
    }
}

#[test]
fn plans_and_exports_over_an_srtm_tile() {
    let dir = tempfile::tempdir().expect("temp dir");
    srtm_tile(dir.path());
    // The void at the tile's centre (47.5 N, 8.5 E) lies under the planning space.
    let file = write(dir.path(), "hills.toml", &srtm_scenario(""));
    let o = agripath(&["scenario", "check", &file]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("void"), "{}", stderr(&o));
    let file = write(
        dir.path(),
        "hills.toml",
        &srtm_scenario(", fill = \"highest\""),
    );
    let out = dir.path().join("hills.plan");
    let v = plan_json(&[
        file.as_str(),
        "--export",
        "qgc-plan",
        "--export-file",
        out.to_str().expect("utf-8"),
        "--end",
        "rtl",
    ]);
    assert_eq!(v["feasible"], true, "{}", v["violations"]);
    let plan: Value =
        serde_json::from_str(&std::fs::read_to_string(&out).expect("plan file")).expect("json");
    let items = plan["mission"]["items"].as_array().expect("items");
    assert_eq!(items[0]["command"], 22);
    assert_eq!(items[items.len() - 1]["command"], 20);
    let home = plan["mission"]["plannedHomePosition"]
        .as_array()
        .expect("home");
    assert_eq!(home[0], 47.5);
    for it in items[1..items.len() - 1]
        .iter()
        .filter(|it| it["command"] != 178)
    {
        let lat = it["params"][4].as_f64().expect("lat");
        let lon = it["params"][5].as_f64().expect("lon");
        assert!(
            (lat - 47.5).abs() < 0.03 && (lon - 8.5).abs() < 0.05,
            "{lat} {lon}"
        );
        assert_eq!(it["frame"], 0);
    }
    // A tile too small for the space is refused with the reason.
    let far = srtm_scenario(", fill = \"highest\"")
        .replace("home = [47.5, 8.5, 700.0]", "home = [47.999, 8.5, 700.0]");
    let file = write(dir.path(), "far.toml", &far);
    let o = agripath(&["scenario", "check", &file]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("outside this tile"), "{}", stderr(&o));
}

/// Names in `dir`, sorted (hidden ones included).
fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .map(|r| {
            r.flatten()
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

#[test]
fn a_planted_link_is_replaced_never_followed() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("out");
    std::fs::create_dir(&out).expect("folder");
    let victim = write(dir.path(), "victim.txt", "precious\n");
    // Links where the run writes its files, and where it used to stage them.
    for name in ["plan.json", ".plan.json.partial", "path.csv"] {
        std::os::unix::fs::symlink(&victim, out.join(name)).expect("link");
    }
    cmd("plan").quick().arg("--out").arg(&out).ok();
    assert_eq!(
        std::fs::read_to_string(&victim).expect("victim"),
        "precious\n"
    );
    for name in ["plan.json", "path.csv"] {
        let meta = std::fs::symlink_metadata(out.join(name)).expect("written");
        assert!(meta.file_type().is_file(), "{name} is still a link");
    }
    assert!(
        !listing(&out).iter().any(|n| n.starts_with(".agripath")),
        "{:?}",
        listing(&out)
    );
    // A link planted as the lock file is refused, and not followed either.
    let out2 = dir.path().join("out2");
    std::fs::create_dir(&out2).expect("folder");
    std::os::unix::fs::symlink(&victim, out2.join(".agripath.lock")).expect("link");
    let err = cmd("plan").quick().arg("--out").arg(&out2).fails();
    assert!(err.contains(".agripath.lock"), "{err}");
    assert_eq!(
        std::fs::read_to_string(&victim).expect("victim"),
        "precious\n"
    );
    assert_eq!(listing(&out2), [".agripath.lock"]);
}

#[test]
fn a_folder_in_use_by_another_run_is_refused() {
    let dir = tempfile::tempdir().expect("temp dir");
    // Another run holds the folder's lock.
    let lock = std::fs::File::create(dir.path().join(".agripath.lock")).expect("lock file");
    lock.lock().expect("locked");
    let err = cmd("plan").quick().arg("--out").arg(dir.path()).fails();
    assert!(err.contains("another agripath run"), "{err}");
    assert_eq!(listing(dir.path()), [".agripath.lock"]);
    drop(lock);
    cmd("plan").quick().arg("--out").arg(dir.path()).ok();
    assert!(dir.path().join("plan.json").is_file());
    assert!(
        !dir.path().join(".agripath.lock").exists(),
        "the lock is removed after the run"
    );
}

#[test]
fn a_failed_run_leaves_nothing_behind() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("out");
    // The export file's folder cannot be made (a file stands there): nothing of the run
    // may be left in `out`, neither results nor staging folders nor the lock.
    write(dir.path(), "blocker", "x");
    let scenario =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/spso-christmas-metres.toml");
    let o = cmd("plan")
        .arg(&scenario)
        .quick()
        .arg("--out")
        .arg(&out)
        .args(["--export", "csv", "--export-file"])
        .arg(dir.path().join("blocker/f.csv"))
        .output();
    assert!(!o.status.success());
    assert!(listing(&out).is_empty(), "{:?}", listing(&out));
    assert_eq!(listing(dir.path()), ["blocker", "out"]);
}

#[test]
fn an_interrupted_run_leaves_nothing() {
    let bin = assert_cmd::cargo::cargo_bin("agripath");
    let dir = tempfile::tempdir().expect("temp dir");
    for (i, signal) in ["-INT", "-TERM"].iter().enumerate() {
        let out = dir.path().join(format!("run{i}"));
        let mut child = std::process::Command::new(&bin)
            .args(["plan", "--iterations", "100000", "--quiet", "--out"])
            .arg(&out)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .expect("starts");
        // Wait until the run has locked its folder and staged, then interrupt it.
        let t0 = std::time::Instant::now();
        while !listing(&out).iter().any(|n| n.starts_with(".agripath-")) {
            assert!(t0.elapsed().as_secs() < 20, "the run never started");
            std::thread::sleep(std::time::Duration::from_millis(10));
        }
        let killed = std::process::Command::new("kill")
            .arg(signal)
            .arg(child.id().to_string())
            .status()
            .expect("kill runs");
        assert!(killed.success());
        let status = child.wait().expect("ends");
        assert_eq!(status.code(), Some(130), "{signal}");
        assert!(listing(&out).is_empty(), "{signal}: {:?}", listing(&out));
    }
}

/// `agripath plan FIELD.toml` with no algorithm named plans with `auto` and finds the path
/// through the hard field's two gaps that the swarms miss; checked here on its own, every
/// 2 m along every segment of the flown path: above the terrain by the minimum clearance,
/// under the ceiling, outside both keep-out cylinders.
#[test]
fn plan_with_no_algorithm_finds_the_hard_fields_path() {
    let file = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/hard-field.toml"
    );
    let v = cmd("plan").args([file, "--quiet"]).json();
    assert_eq!(v["algorithm"], "auto");
    assert_eq!(v["feasible"], true, "{}", v["violations"]);
    assert!(v["auto"]["stages"].as_array().expect("stages").len() >= 3);
    let s = agripath_scenario::load(std::path::Path::new(file)).expect("loads");
    let ground = |x: f64, y: f64| -> f64 {
        s.terrain.base_m
            + s.terrain
                .mountains
                .iter()
                .map(|m| m.height(x, y))
                .sum::<f64>()
    };
    let path: Vec<[f64; 3]> = v["path"]
        .as_array()
        .expect("path")
        .iter()
        .map(|p| {
            let p = p.as_array().expect("point");
            [0, 1, 2].map(|k| p[k].as_f64().expect("number"))
        })
        .collect();
    assert_eq!(path[0], s.start.position);
    assert_eq!(path[path.len() - 1], s.goal.position);
    let mut checked = 0;
    for w in path.windows(2) {
        let (a, b) = (w[0], w[1]);
        let d = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + (b[2] - a[2]).powi(2)).sqrt();
        let n = (d / 2.0).ceil().max(1.0) as usize;
        for k in 0..=n {
            let t = k as f64 / n as f64;
            let p = [0, 1, 2].map(|i| a[i] + t * (b[i] - a[i]));
            assert!(
                p[2] - ground(p[0], p[1]) >= s.uav.min_agl_m - 1e-6,
                "clearance at {p:?}"
            );
            assert!(p[2] <= s.uav.max_alt_m + 1e-6, "ceiling at {p:?}");
            for c in &s.threats.cylinders {
                let r = ((p[0] - c.center[0]).powi(2) + (p[1] - c.center[1]).powi(2)).sqrt();
                assert!(r >= c.radius_m, "inside a cylinder at {p:?}");
            }
            checked += 1;
        }
    }
    assert!(checked > 10_000, "{checked}");
}
