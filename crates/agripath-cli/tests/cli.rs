//! End-to-end tests through the real `agripath` binary.

use std::path::Path;
use std::process::Output;

use assert_cmd::Command;
use serde_json::Value;

fn agripath(args: &[&str]) -> Output {
    Command::cargo_bin("agripath")
        .expect("binary built")
        .args(args)
        .output()
        .expect("runs")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn plan_json(args: &[&str]) -> Value {
    let mut all = vec!["plan", "--format", "json"];
    all.extend_from_slice(args);
    let o = agripath(&all);
    assert!(o.status.success(), "{}", stderr(&o));
    serde_json::from_slice(&o.stdout).expect("stdout is one JSON object")
}

/// The plan JSON without its wall-clock fields.
fn without_timings(mut v: Value) -> String {
    let obj = v.as_object_mut().expect("object");
    obj.remove("time_s");
    obj.remove("converge_time_s");
    // Where the scenario came from differs by design.
    obj.remove("source");
    serde_json::to_string(&v).expect("encodes")
}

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

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).expect("write");
    p.display().to_string()
}

fn paper_text() -> String {
    let o = agripath(&["scenario", "show", "paper"]);
    assert!(o.status.success());
    stdout(&o)
}

#[test]
fn shown_scenario_loads_back_and_plans_the_same() {
    let dir = tempfile::tempdir().expect("temp dir");
    let file = write(dir.path(), "paper.toml", &paper_text());
    let o = agripath(&["scenario", "check", &file]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("valid"));
    let args = ["--particles", "20", "--iterations", "10"];
    let from_file = without_timings(plan_json(&[&[file.as_str()][..], &args[..]].concat()));
    let built_in = without_timings(plan_json(&args));
    assert_eq!(from_file, built_in);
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

/// Drops every timing field, at any depth.
fn strip_times(v: &mut Value) {
    match v {
        Value::Object(m) => {
            m.retain(|k, _| !k.contains("time"));
            m.values_mut().for_each(strip_times);
        }
        Value::Array(a) => a.iter_mut().for_each(strip_times),
        _ => {}
    }
}

fn compare_json(args: &[&str]) -> Value {
    let mut all = vec!["compare", "--format", "json", "-q"];
    all.extend_from_slice(args);
    let o = agripath(&all);
    assert!(o.status.success(), "{}", stderr(&o));
    serde_json::from_slice(&o.stdout).expect("stdout is one JSON object")
}

const SMALL: [&str; 6] = ["--particles", "20", "--iterations", "15", "--runs", "4"];

#[test]
fn compare_json_follows_the_contract() {
    let v = compare_json(&[&SMALL[..], &["--algos", "pso,cgpso,spso,de"]].concat());
    assert_eq!(v["scenario"], "paper");
    assert_eq!(v["runs"], 4);
    assert_eq!(v["budget"], 20 * 16);
    let reference = v["reference"]["cost"]["total"]
        .as_f64()
        .expect("grid reference cost");
    assert!(reference > 1.0 && reference < 5.0, "{reference}");
    for name in ["pso", "cgpso", "spso", "de"] {
        let a = &v["algorithms"][name];
        for stat in ["cost", "length_m", "converge_time_s", "converged_iteration"] {
            for k in ["mean", "std", "best", "worst", "median"] {
                assert!(a[stat][k].as_f64().is_some(), "{name}.{stat}.{k}");
            }
            assert!(a[stat]["best"].as_f64() <= a[stat]["median"].as_f64());
            assert!(a[stat]["median"].as_f64() <= a[stat]["worst"].as_f64());
        }
        let gap = a["gap_to_reference"].as_f64().expect("gap");
        let mean = a["cost"]["mean"].as_f64().expect("mean");
        assert!((gap - (mean / reference - 1.0)).abs() < 1e-12);
        let rate = a["feasible_rate"].as_f64().expect("feasible_rate");
        assert!((0.0..=1.0).contains(&rate));
        assert!(
            a["evaluations"]["worst"].as_f64().unwrap_or(f64::MAX) <= 320.0,
            "{name} over budget"
        );
        if name == "pso" {
            assert!(a["versus_baseline"].is_null());
        } else {
            let p = a["versus_baseline"]["p"].as_f64().expect("p");
            assert!((0.0..=1.0).contains(&p));
            assert!(
                ["+", "=", "-"].contains(&a["versus_baseline"]["verdict"].as_str().unwrap_or(""))
            );
        }
    }
}

#[test]
fn compare_does_not_depend_on_threads_and_pairs_with_plan() {
    let args = [&SMALL[..], &["--algos", "cgpso,spso,de", "--seed", "5"]].concat();
    let mut one = compare_json(&[&args[..], &["--threads", "1"]].concat());
    let mut two = compare_json(&[&args[..], &["--threads", "2"]].concat());
    strip_times(&mut one);
    strip_times(&mut two);
    assert_eq!(one, two);
    // Run 0 of each algorithm is the plan of the same seed at the same budget.
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("cmp");
    let o = agripath(
        &[
            &["compare", "-q", "--out", &out.display().to_string()][..],
            &args[..],
        ]
        .concat(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let runs = std::fs::read_to_string(out.join("runs.csv")).expect("runs.csv");
    assert_eq!(
        runs.lines().count(),
        1 + 4 * 4,
        "baseline pso is added to the list"
    );
    let histories = std::fs::read_to_string(out.join("histories.csv")).expect("histories.csv");
    assert!(histories.lines().count() > 4 * 4 * 10);
    for algo in ["pso", "cgpso", "spso", "de"] {
        let line = runs
            .lines()
            .find(|l| l.starts_with(&format!("{algo},0,5,")))
            .unwrap_or_else(|| panic!("no run 0 of {algo}"));
        let cost: f64 = line
            .split(',')
            .nth(3)
            .and_then(|c| c.parse().ok())
            .expect("cost");
        let budget_iterations = if algo == "cgpso" { "14" } else { "15" };
        let plan = plan_json(&[
            "--algo",
            algo,
            "--seed",
            "5",
            "--particles",
            "20",
            "--iterations",
            budget_iterations,
        ]);
        let planned = plan["cost"]["total"].as_f64().expect("cost");
        assert!(
            (cost - planned).abs() <= 1e-12 * cost.abs(),
            "{algo}: {cost} vs {planned}"
        );
    }
}

#[test]
fn compare_refuses_bad_arguments() {
    for (args, needle) in [
        (vec!["--algos", "pso,warp"], "unknown algorithm `warp`"),
        (vec!["--algos", "pso,pso"], "listed twice"),
        (vec!["--runs", "0"], "--runs"),
        (vec!["--budget", "10"], "--budget"),
        (vec!["--baseline", "x"], "--baseline"),
    ] {
        let o = agripath(&[&["compare", "-q"][..], &args[..]].concat());
        assert!(!o.status.success(), "{args:?} accepted");
        assert!(stderr(&o).contains(needle), "{args:?}: {}", stderr(&o));
        assert!(stdout(&o).is_empty());
    }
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

/// A 3 arc-second SRTM tile N47E008 of rolling hills (500 +- 200 m), with one void.
fn srtm_tile(dir: &Path) {
    use std::f64::consts::TAU;
    let mut bytes = Vec::with_capacity(1201 * 1201 * 2);
    for j in 0..1201 {
        let lat = 48.0 - j as f64 / 1200.0;
        for i in 0..1201 {
            let lon = 8.0 + i as f64 / 1200.0;
            let h = 500.0
                + 200.0 * (TAU * (lat - 47.0) * 37.0).sin() * (TAU * (lon - 8.0) * 25.0).cos();
            let v = if j == 600 && i == 600 {
                -32768
            } else {
                h.round() as i16
            };
            bytes.extend_from_slice(&v.to_be_bytes());
        }
    }
    std::fs::write(dir.join("N47E008.hgt"), bytes).expect("write tile");
}

fn srtm_scenario(extra: &str) -> String {
    format!(
        r#"name = "srtm-hills"
[space]
x = [-3000.0, 3000.0]
y = [-3000.0, 3000.0]
z = [0.0, 1500.0]
[start]
position = [-2500.0, -2500.0, 900.0]
[goal]
position = [2500.0, 2500.0, 900.0]
[uav]
mass_kg = 5.0
cargo_kg = 0.0
max_cargo_kg = 1.0
max_path_m = 20000.0
min_agl_m = 60.0
max_alt_m = 1500.0
max_pitch_deg = 30.0
[terrain]
dem = {{ path = "N47E008.hgt"{extra} }}
[geo]
home = [47.5, 8.5, 650.0]
[planner]
particles = 40
iterations = 40
"#
    )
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
        "--takeoff",
        "--rtl",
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
    for it in &items[1..items.len() - 1] {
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
        .replace("home = [47.5, 8.5, 650.0]", "home = [47.999, 8.5, 650.0]");
    let file = write(dir.path(), "far.toml", &far);
    let o = agripath(&["scenario", "check", &file]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("outside this tile"), "{}", stderr(&o));
}

/// Result lines keyed by job id, timings dropped.
fn results(path: &Path) -> std::collections::BTreeMap<String, String> {
    std::fs::read_to_string(path)
        .expect("results")
        .lines()
        .map(|l| {
            let mut v: Value = serde_json::from_str(l).expect("whole JSON line");
            let id = v["job"].as_str().expect("job id").to_string();
            strip_times(&mut v);
            (id, v.to_string())
        })
        .collect()
}

#[test]
fn batch_shards_add_up_and_resume_skips_finished_jobs() {
    let dir = tempfile::tempdir().expect("temp dir");
    let jobs: String = (0..6)
        .map(|i| {
            let algo = ["pso", "cgpso", "spso", "de"][i % 4];
            format!(
                "{{\"id\": \"j{i}\", \"scenario\": \"paper\", \"algorithm\": \"{algo}\", \"seed\": {i}, \"set\": [\"planner.particles=16\", \"planner.iterations=8\"]}}\n"
            )
        })
        .collect();
    let jobs_file = write(dir.path(), "jobs.jsonl", &jobs);
    let out = |name: &str| dir.path().join(name);
    let run = |extra: &[&str]| {
        let o = agripath(&[&["batch", jobs_file.as_str()][..], extra].concat());
        assert!(o.status.success(), "{}", stderr(&o));
    };
    run(&["-o", out("all.jsonl").to_str().expect("utf-8")]);
    let all = results(&out("all.jsonl"));
    assert_eq!(all.len(), 6);
    run(&[
        "-o",
        out("s0.jsonl").to_str().expect("utf-8"),
        "--shard",
        "0/3",
    ]);
    run(&[
        "-o",
        out("s1.jsonl").to_str().expect("utf-8"),
        "--shard",
        "1/3",
    ]);
    run(&[
        "-o",
        out("s2.jsonl").to_str().expect("utf-8"),
        "--shard",
        "2/3",
    ]);
    let mut merged = results(&out("s0.jsonl"));
    assert_eq!(merged.len(), 2);
    merged.extend(results(&out("s1.jsonl")));
    merged.extend(results(&out("s2.jsonl")));
    assert_eq!(merged, all, "shards give the same results as one run");
    // A killed run: keep two whole lines and half of the third, then resume.
    let text = std::fs::read_to_string(out("all.jsonl")).expect("read");
    let lines: Vec<&str> = text.lines().collect();
    let partial = format!(
        "{}\n{}\n{}",
        lines[0],
        lines[1],
        &lines[2][..lines[2].len() / 2]
    );
    std::fs::write(out("part.jsonl"), partial).expect("write");
    let o = agripath(&[
        "batch",
        &jobs_file,
        "-o",
        out("part.jsonl").to_str().expect("utf-8"),
        "--resume",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("4 jobs run, 2 already done"),
        "{}",
        stderr(&o)
    );
    assert_eq!(results(&out("part.jsonl")), all);
    // A broken line: its number in the message, nothing written.
    let broken = jobs.replacen("\"seed\": 3", "\"seed\": \"three\"", 1);
    let bad = write(dir.path(), "bad.jsonl", &broken);
    let o = agripath(&[
        "batch",
        &bad,
        "-o",
        out("bad-results.jsonl").to_str().expect("utf-8"),
    ]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("bad.jsonl:4"), "{}", stderr(&o));
    assert!(!out("bad-results.jsonl").exists());
    let o = agripath(&["batch", &jobs_file, "--shard", "3/3"]);
    assert!(!o.status.success());
}

/// Decodes a PNG figure and checks it is the right size and not blank; returns its pixels.
fn figure(path: &Path) -> image::RgbImage {
    let img = image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgb8();
    assert_eq!(img.dimensions(), (1200, 900), "{}", path.display());
    let mut colours = std::collections::HashSet::new();
    for p in img.pixels() {
        colours.insert(p.0);
    }
    assert!(
        colours.len() > 50,
        "{}: only {} colours",
        path.display(),
        colours.len()
    );
    let svg = std::fs::read_to_string(path.with_extension("svg")).expect("svg");
    assert!(
        svg.contains("<svg") && svg.trim_end().ends_with("</svg>"),
        "{}",
        path.display()
    );
    img
}

fn has_colour(img: &image::RgbImage, rgb: [u8; 3]) -> bool {
    img.pixels().any(|p| p.0 == rgb)
}

#[test]
fn plan_and_compare_draw_their_figures() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("plan");
    let o = agripath(&[
        "plan",
        "-q",
        "--particles",
        "30",
        "--iterations",
        "30",
        "--out",
        out.to_str().expect("utf-8"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let track = [220, 20, 60];
    for name in [
        "environment",
        "path-3d",
        "top-view",
        "profile",
        "convergence",
    ] {
        let img = figure(&out.join(format!("{name}.png")));
        if name != "environment" {
            assert!(
                has_colour(&img, track) || name == "profile",
                "{name}: the path's colour is missing"
            );
        }
    }
    // The environment figure has no path; the profile draws the path in the second colour.
    assert!(!has_colour(&figure(&out.join("environment.png")), track));
    assert!(has_colour(&figure(&out.join("profile.png")), [30, 90, 230]));
    let names: Vec<String> = std::fs::read_dir(&out)
        .expect("dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !n.contains("partial")), "{names:?}");

    let cmp = dir.path().join("cmp");
    let o = agripath(&[
        "compare",
        "-q",
        "--algos",
        "pso,cgpso",
        "--runs",
        "3",
        "--particles",
        "20",
        "--iterations",
        "15",
        "--no-reference",
        "--out",
        cmp.to_str().expect("utf-8"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    for name in [
        "paths-top-view",
        "paths-3d",
        "convergence",
        "cost-boxplot",
        "length-boxplot",
    ] {
        let img = figure(&cmp.join(format!("{name}.png")));
        // One colour per algorithm: the first two of the palette.
        assert!(has_colour(&img, track), "{name}: pso's colour missing");
        assert!(
            has_colour(&img, [30, 90, 230]),
            "{name}: cgpso's colour missing"
        );
    }
}

#[test]
fn view_pages_are_self_contained_and_carry_the_scene() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("plan");
    let o = agripath(&[
        "plan",
        "-q",
        "--particles",
        "20",
        "--iterations",
        "10",
        "--out",
        out.to_str().expect("utf-8"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let html = std::fs::read_to_string(out.join("view.html")).expect("view.html");
    assert!(
        !html.contains("<script src"),
        "the page must not load anything"
    );
    assert!(
        html.contains("Plotly.newPlot") && html.len() > 1_000_000,
        "plotly is embedded"
    );
    for needle in [
        "\"terrain\"",
        "\"radar 0\"",
        "\"keep-out 2\"",
        "\"cgpso\"",
        "AGL %{customdata",
        "elevation",
    ] {
        assert!(html.contains(needle), "{needle} missing");
    }
    // From a plan file, and from a comparison folder.
    let again = dir.path().join("again.html");
    let o = agripath(&[
        "view",
        out.join("plan.json").to_str().expect("utf-8"),
        "-o",
        again.to_str().expect("utf-8"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let cmp = dir.path().join("cmp");
    let o = agripath(&[
        "compare",
        "-q",
        "--algos",
        "pso,de",
        "--runs",
        "2",
        "--particles",
        "12",
        "--iterations",
        "5",
        "--no-reference",
        "--out",
        cmp.to_str().expect("utf-8"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let page = std::fs::read_to_string(cmp.join("view.html")).expect("view.html");
    assert!(page.contains("\"pso\"") && page.contains("\"de\""));
    let o = agripath(&[
        "view",
        cmp.to_str().expect("utf-8"),
        "-o",
        dir.path().join("c.html").to_str().expect("utf-8"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = agripath(&[
        "view",
        dir.path().join("nothing.json").to_str().expect("utf-8"),
    ]);
    assert!(!o.status.success());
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

/// Each file under its final name in `dir` must be whole: it parses as what it claims to be.
fn assert_whole_files(dir: &Path) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries {
        let path = e.expect("entry").path();
        let name = path
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or_default();
        if name.starts_with('.') {
            continue; // a temporary name, never a result
        }
        let bytes = std::fs::read(&path).expect("readable");
        match path.extension().and_then(|x| x.to_str()) {
            Some("json") => {
                serde_json::from_slice::<Value>(&bytes).unwrap_or_else(|e| panic!("{name}: {e}"));
            }
            Some("png") => {
                image::load_from_memory(&bytes).unwrap_or_else(|e| panic!("{name}: {e}"));
            }
            Some("svg") => assert!(bytes.ends_with(b"</svg>\n") || bytes.ends_with(b"</svg>")),
            Some("html") => assert!(String::from_utf8_lossy(&bytes)
                .trim_end()
                .ends_with("</html>")),
            Some("csv") => assert!(bytes.ends_with(b"\n"), "{name}"),
            _ => panic!("unexpected file {name}"),
        }
    }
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

/// Random mutations of a valid jobs file: each is run whole or refused with the file and
/// line named, a non-zero exit and no results file; never a panic.
#[test]
fn mutated_batch_files_are_run_or_refused() {
    let dir = tempfile::tempdir().expect("temp dir");
    let valid = "{\"id\": \"a\", \"scenario\": \"paper\", \"algorithm\": \"pso\", \"seed\": 3, \"set\": [\"planner.particles=6\", \"planner.iterations=2\"]}\n{\"id\": \"b\", \"scenario\": \"paper\", \"seed\": 4, \"set\": [\"planner.particles=6\", \"planner.iterations=2\", \"uav.min_agl_m=40\"]}\n";
    let alphabet = b"{}[]\":,. 0123456789-abcdefinlprstuxyz=\n\\";
    let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let (mut ran, mut refused) = (0, 0);
    for case in 0..60 {
        let mut bytes = valid.as_bytes().to_vec();
        for _ in 0..1 + next() % 3 {
            let at = (next() as usize) % bytes.len();
            let c = alphabet[(next() as usize) % alphabet.len()];
            match next() % 3 {
                0 => bytes.insert(at, c),
                1 => {
                    bytes.remove(at);
                }
                _ => bytes[at] = c,
            }
        }
        let jobs = dir.path().join(format!("jobs{case}.jsonl"));
        std::fs::write(&jobs, &bytes).expect("write");
        let out = dir.path().join(format!("out{case}.jsonl"));
        let o = agripath(&[
            "batch",
            jobs.to_str().expect("utf-8"),
            "-o",
            out.to_str().expect("utf-8"),
        ]);
        let err = stderr(&o);
        assert!(!err.contains("panicked"), "case {case}: {err}");
        if o.status.success() {
            ran += 1;
            let text = std::fs::read_to_string(&out).expect("results");
            for line in text.lines() {
                let v: Value = serde_json::from_str(line).expect("whole result line");
                assert!(v["job"].is_string(), "result without its job id");
            }
        } else {
            refused += 1;
            assert_eq!(o.status.code(), Some(1), "case {case}: {err}");
            assert!(
                err.contains(&format!("jobs{case}.jsonl:")),
                "case {case} names the file and line: {err}"
            );
            assert!(
                !out.exists(),
                "case {case}: refused but wrote {}",
                out.display()
            );
        }
    }
    assert!(ran > 0 && refused > 0, "ran {ran}, refused {refused}");
}

#[test]
fn evaluate_scores_given_vectors_like_the_planner() {
    let dir = tempfile::tempdir().expect("temp dir");
    // The best control points of a plan, scored again, give the plan's cost exactly.
    let plan = plan_json(&["--iterations", "5", "--particles", "20", "--quiet"]);
    let x: Vec<f64> = plan["control_points"]
        .as_array()
        .expect("control points")
        .iter()
        .flat_map(|p| {
            p.as_array()
                .expect("point")
                .iter()
                .map(|v| v.as_f64().expect("number"))
        })
        .collect();
    let vectors = write(
        dir.path(),
        "x.json",
        &serde_json::to_string(&vec![x.clone(), x]).expect("encodes"),
    );
    let o = agripath(&["evaluate", "--vectors", &vectors]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).expect("JSON");
    assert_eq!(v.as_array().map(Vec::len), Some(2));
    assert_eq!(v[0]["cost"], plan["cost"]);
    assert_eq!(v[0]["feasible"], plan["feasible"]);
    // A vector of the wrong length names the file and the vector.
    let bad = write(dir.path(), "bad.json", "[[1.0, 2.0]]");
    let o = agripath(&["evaluate", "--vectors", &bad]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("bad.json: vector 0: needs 9"),
        "{}",
        stderr(&o)
    );
    // The resolved scenario carries every default.
    let o = agripath(&["scenario", "show", "paper", "--format", "json"]);
    let s: Value = serde_json::from_slice(&o.stdout).expect("JSON");
    assert_eq!(s["weights"]["collision"], 100.0);
    assert_eq!(s["planner"]["sample_spacing_m"], 50.0);
}

#[test]
fn inspection_mission_plans_end_to_end() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("run");
    let v = plan_json(&[
        "inspection",
        "--particles",
        "40",
        "--iterations",
        "40",
        "--quiet",
        "--out",
        out.to_str().expect("utf-8"),
    ]);
    assert_eq!(v["scenario"], "inspection");
    let legs = v["legs"].as_array().expect("legs");
    let order = v["mission"]["order"].as_array().expect("order");
    assert_eq!(order.len(), 6);
    let flights = v["mission"]["flights"].as_array().expect("flights");
    assert_eq!(legs.len(), 6 + flights.len(), "a flight more, a leg more");
    assert_eq!(v["feasible"], true, "{}", v["violations"]);
    // The joined path is the legs' paths end to end.
    let joined: usize = legs
        .iter()
        .map(|l| l["plan"]["path"].as_array().map_or(0, Vec::len) - 1)
        .sum();
    assert_eq!(v["path"].as_array().map(Vec::len), Some(joined + 1));
    for name in ["plan.json", "top-view.png", "profile.png", "view.html"] {
        assert!(out.join(name).exists(), "{name}");
    }
    // The table names the order and every leg.
    let o = agripath(&[
        "plan",
        "inspection",
        "--particles",
        "20",
        "--iterations",
        "10",
        "-q",
    ]);
    let text = stdout(&o);
    assert!(
        text.contains("order ") && text.contains("start -> "),
        "{text}"
    );
    // compare plans the whole mission in every run, at a budget per leg.
    let cmp = dir.path().join("cmp");
    let o = agripath(&[
        "compare",
        "inspection",
        "--runs",
        "2",
        "--algos",
        "pso,spso",
        "--particles",
        "20",
        "--iterations",
        "10",
        "-q",
        "--format",
        "json",
        "--out",
        cmp.to_str().expect("utf-8"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let c: Value = serde_json::from_slice(&o.stdout).expect("JSON");
    assert_eq!(c["mission"], true);
    assert_eq!(c["budget"], 220);
    assert!(c["reference"].is_null());
    for a in ["pso", "spso"] {
        let length = c["algorithms"][a]["length_m"]["mean"]
            .as_f64()
            .unwrap_or(0.0);
        assert!(
            length > 38_000.0,
            "{a}: the whole mission is flown, got {length} m"
        );
    }
    for name in [
        "paths-top-view.png",
        "convergence.png",
        "runs.csv",
        "view.html",
    ] {
        assert!(cmp.join(name).exists(), "{name}");
    }
}

#[test]
fn scan_and_mission_errors_name_file_line_and_key() {
    let dir = tempfile::tempdir().expect("temp dir");
    let base = agripath(&["scenario", "show", "inspection"]);
    let text = stdout(&base);
    write(
        dir.path(),
        "bad-scan.csv",
        "x_m,y_m,z_m\n3600,9740,30\n3600,oops,31\n",
    );
    let broken = text.replace("inspection-scan.csv", "bad-scan.csv");
    let f = write(dir.path(), "broken.toml", &broken);
    let o = agripath(&["plan", &f, "-q"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        err.contains("broken.toml:")
            && err.contains("obstacles.scans[0].path")
            && err.contains("bad-scan.csv:3: y `oops` is not a number"),
        "{err}"
    );
    // An inspection point inside a scanned tower's margin.
    write(
        dir.path(),
        "inspection-scan.csv",
        &String::from_utf8_lossy(
            &std::fs::read(
                Path::new(env!("CARGO_MANIFEST_DIR"))
                    .join("../agripath-scenario/scenarios/inspection-scan.csv"),
            )
            .expect("scan"),
        ),
    );
    let inside = text.replace(
        "position = [5500.0, 9500.0]\nagl_m = 30.0",
        "position = [3600.0, 9740.0]\nagl_m = 30.0",
    );
    let f = write(dir.path(), "inside.toml", &inside);
    let o = agripath(&["plan", &f, "-q"]);
    let err = stderr(&o);
    assert!(
        err.contains("inspection_points[1].position") && err.contains("obstacle of the radar scan"),
        "{err}"
    );
    // A point given as [x, y] without agl_m.
    let f = write(
        dir.path(),
        "noagl.toml",
        &text.replacen("agl_m = 30.0\n", "", 1),
    );
    let err = stderr(&agripath(&["plan", &f, "-q"]));
    assert!(
        err.contains("inspection_points[0].position") && err.contains("needs agl_m"),
        "{err}"
    );
    // What the scan became, in scenario check.
    let o = agripath(&["scenario", "check", "inspection"]);
    let text = stdout(&o);
    assert!(
        text.contains("obstacles") && text.contains("4 clusters") && text.contains("mission"),
        "{text}"
    );
}

#[test]
fn a_mission_does_not_depend_on_threads() {
    let run = |threads: &str| {
        let mut v = plan_json(&[
            "inspection",
            "--particles",
            "16",
            "--iterations",
            "8",
            "--threads",
            threads,
            "--quiet",
        ]);
        strip_times(&mut v);
        serde_json::to_string(&v).expect("encodes")
    };
    assert_eq!(run("1"), run("2"));
}

#[test]
fn a_mission_export_holds_at_each_inspection_point_for_its_loiter_time() {
    let dir = tempfile::tempdir().expect("temp dir");
    let text = stdout(&agripath(&["scenario", "show", "inspection"]));
    let scan = std::fs::read(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../agripath-scenario/scenarios/inspection-scan.csv"),
    )
    .expect("scan");
    std::fs::write(dir.path().join("inspection-scan.csv"), scan).expect("write");
    let f = write(
        dir.path(),
        "geo.toml",
        &format!("{text}\n[geo]\nhome = [45.0, 7.0, 300.0]\n"),
    );
    let loiters: Vec<f64> = text
        .lines()
        .filter_map(|l| l.strip_prefix("loiter_s = "))
        .map(|v| v.parse().expect("a number"))
        .filter(|&v| v > 0.0)
        .collect();
    assert_eq!(loiters.len(), 4, "{text}");
    for (vehicle, command) in [("multirotor", 16), ("fixed-wing", 19)] {
        let out = dir.path().join(format!("{vehicle}.plan"));
        let o = agripath(&[
            "plan",
            &f,
            "-q",
            "--particles",
            "20",
            "--iterations",
            "10",
            "--export",
            "qgc-plan",
            "--export-file",
            out.to_str().expect("utf-8"),
            "--vehicle",
            vehicle,
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let v: Value =
            serde_json::from_str(&std::fs::read_to_string(&out).expect("written")).expect("JSON");
        let items = v["mission"]["items"].as_array().expect("items");
        let held: Vec<(u64, f64)> = items
            .iter()
            .map(|it| {
                (
                    it["command"].as_u64().unwrap_or(0),
                    it["params"][0].as_f64().unwrap_or(0.0),
                )
            })
            .filter(|&(_, h)| h > 0.0)
            .collect();
        let mut got: Vec<f64> = held.iter().map(|h| h.1).collect();
        let mut want = loiters.clone();
        got.sort_by(f64::total_cmp);
        want.sort_by(f64::total_cmp);
        assert_eq!(got, want, "{vehicle}");
        assert!(held.iter().all(|h| h.0 == command), "{vehicle}: {held:?}");
        assert!(items
            .iter()
            .filter(|it| it["params"][0].as_f64() == Some(0.0))
            .all(|it| it["command"] == 16));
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
    let export = |altitude: &str, home: &str, out: &Path| {
        agripath(&[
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
        ])
    };
    // Home is at 82.4 m AMSL; the ground under the start at 216.9 m.
    for (altitude, noted) in [("relative", true), ("amsl", false), ("terrain", false)] {
        let out = dir.path().join(format!("{altitude}.wpl"));
        let o = export(altitude, "geo", &out);
        assert!(o.status.success(), "{}", stderr(&o));
        let err = stderr(&o);
        assert_eq!(
            err.contains("relative to [geo] home at 82.4 m AMSL")
                && err.contains("ground under the start is at 216.9 m AMSL"),
            noted,
            "{altitude}: {err}"
        );
        assert!(out.exists());
    }
    // Home at the launch point: no note, and the altitudes measured from there.
    let out = dir.path().join("start.wpl");
    let o = export("relative", "start", &out);
    assert!(
        o.status.success() && !stderr(&o).contains("note:"),
        "{}",
        stderr(&o)
    );
    let geo = dir.path().join("geo.wpl");
    assert!(export("relative", "geo", &geo).status.success());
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
    for (a, b) in s[1..].iter().zip(&g[1..]) {
        // The same waypoints, 134.5 m lower relative to the higher home (3 decimals each).
        assert!(
            (b[10] - a[10] - (s[0][10] - 82.4)).abs() < 2e-3,
            "{a:?} vs {b:?}"
        );
    }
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
        let quick = ["--particles", "20", "--iterations", "10", "-q"];
        let built_in = strip(plan_json(&[&[name][..], &quick].concat()));
        let written = strip(plan_json(
            &[&[file.to_str().expect("utf-8")][..], &quick].concat(),
        ));
        assert_eq!(built_in, written, "{name}");
    }
    let o = agripath(&["scenario", "show", "nope", "--out", "x"]);
    assert!(!o.status.success() && stderr(&o).contains("no built-in scenario `nope`"));
}

#[test]
fn a_mission_split_into_flights_exports_one_file_per_flight() {
    let dir = tempfile::tempdir().expect("temp dir");
    let o = agripath(&[
        "scenario",
        "show",
        "inspection",
        "--out",
        dir.path().to_str().expect("utf-8"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let toml = dir.path().join("inspection.toml");
    let text = std::fs::read_to_string(&toml).expect("written");
    assert!(text.contains("\ncargo_kg = 5.0"), "{text}");
    let text = text.replace("\ncargo_kg = 5.0", "\ncargo_kg = 10.0");
    std::fs::write(&toml, format!("{text}\n[geo]\nhome = [45.0, 7.0, 300.0]\n")).expect("write");
    let toml = toml.to_str().expect("utf-8");
    let out = dir.path().join("out");
    let o = agripath(&[
        "plan",
        toml,
        "-q",
        "--particles",
        "30",
        "--iterations",
        "30",
        "--format",
        "json",
        "--export",
        "wpl",
        "--export-file",
        out.join("m.wpl").to_str().expect("utf-8"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let plan: Value = serde_json::from_slice(&o.stdout).expect("JSON");
    let flights = plan["mission"]["flights"]
        .as_array()
        .expect("flights")
        .len();
    assert_eq!(flights, 2, "10 kg of cargo splits the tour");
    assert!(!out.join("m.wpl").exists(), "no file of the whole tour");
    let mut holds = 0.0;
    let mut first_and_last = Vec::new();
    for k in 1..=flights {
        let w = std::fs::read_to_string(out.join(format!("m-flight-{k}.wpl"))).expect("a flight");
        let rows: Vec<Vec<&str>> = w.lines().skip(2).map(|l| l.split('\t').collect()).collect();
        holds += rows
            .iter()
            .map(|r| r[4].parse::<f64>().unwrap_or(0.0))
            .sum::<f64>();
        let at = |r: &Vec<&str>| (r[8].to_string(), r[9].to_string());
        first_and_last.push((at(&rows[0]), at(&rows[rows.len() - 1])));
    }
    assert_eq!(holds, 180.0, "every loiter, once");
    // Each flight starts and ends at the start.
    let home = first_and_last[0].0.clone();
    assert!(first_and_last.iter().all(|(a, b)| *a == home && *b == home));
    // The plan file exports to the same files.
    let plan_file = dir.path().join("plan.json");
    std::fs::write(&plan_file, &o.stdout).expect("write");
    let again = dir.path().join("again");
    let o = agripath(&[
        "export",
        plan_file.to_str().expect("utf-8"),
        "--scenario",
        toml,
        "--to",
        "wpl",
        "-o",
        again.join("m.wpl").to_str().expect("utf-8"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    for k in 1..=flights {
        let name = format!("m-flight-{k}.wpl");
        assert_eq!(
            std::fs::read(out.join(&name)).expect("first"),
            std::fs::read(again.join(&name)).expect("again"),
            "{name}"
        );
    }
}
