//! The third round of hostile inputs, each kept through the binary: saved plans edited
//! after planning, outputs pointed at what is not a file, bounds on work, long names, and
//! messages that name the key, the file and the fix.

use std::path::Path;
use std::time::{Duration, Instant};

use serde_json::Value;

use crate::common::*;

/// The built-in `fields` plan as JSON, saved in `dir` as `fields.json`.
fn fields_plan(dir: &Path) -> Value {
    let v = plan_json(&["fields", "-q"]);
    std::fs::write(dir.join("fields.json"), v.to_string()).expect("write");
    v
}

/// `export FILE --to wpl -o DIR/out.wpl` must fail naming every one of `want`, writing
/// nothing.
fn export_refused(dir: &Path, plan: &Value, name: &str, want: &[&str]) {
    let file = dir.join(name);
    std::fs::write(&file, plan.to_string()).expect("write");
    let out = dir.join(format!("out-{name}.wpl"));
    let err = cmd("export")
        .arg(&file)
        .args(["--to", "wpl", "-o"])
        .arg(&out)
        .fails();
    for w in want {
        assert!(err.contains(w), "{name}: `{w}` not in: {err}");
    }
    let stem = out
        .file_stem()
        .expect("stem")
        .to_string_lossy()
        .into_owned();
    let left: Vec<String> = std::fs::read_dir(dir)
        .expect("dir")
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with(&stem))
        .collect();
    assert!(left.is_empty(), "{name}: {left:?}");
}

#[test]
fn an_edited_saved_plan_is_not_exported() {
    let dir = tempfile::tempdir().expect("temp dir");
    let d = dir.path();
    let plan = fields_plan(d);
    let flights = plan["mission"]["flights"]
        .as_array()
        .expect("flights")
        .clone();
    assert!(flights.len() >= 3, "{}", flights.len());
    // Two flights merged into one: more battery than it has.
    let mut merged = plan.clone();
    let mut legs: Vec<Value> = flights[0]["legs"].as_array().expect("legs").clone();
    legs.extend(flights[1]["legs"].as_array().expect("legs").iter().cloned());
    merged["mission"]["flights"][0]["legs"] = Value::Array(legs);
    merged["mission"]["flights"]
        .as_array_mut()
        .expect("flights")
        .remove(1);
    export_refused(d, &merged, "merged.json", &["flight 1", "Wh", "reserve"]);
    // A flight flown twice.
    let mut twice = plan.clone();
    twice["mission"]["flights"]
        .as_array_mut()
        .expect("flights")
        .push(flights[0].clone());
    export_refused(
        d,
        &twice,
        "twice.json",
        &["twice.json", "is flown in flight 1"],
    );
    // The last flight dropped, with its legs: its swaths are not sprayed.
    let mut dropped = plan.clone();
    let last: Vec<u64> = flights[flights.len() - 1]["legs"]
        .as_array()
        .expect("legs")
        .iter()
        .map(|l| l.as_u64().expect("index"))
        .collect();
    dropped["mission"]["flights"]
        .as_array_mut()
        .expect("flights")
        .pop();
    let kept: Vec<Value> = plan["legs"]
        .as_array()
        .expect("legs")
        .iter()
        .enumerate()
        .filter(|(i, _)| !last.contains(&(*i as u64)))
        .map(|(_, l)| l.clone())
        .collect();
    dropped["legs"] = Value::Array(kept);
    export_refused(
        d,
        &dropped,
        "dropped.json",
        &["the plan reports", "covered"],
    );
    // An override edited after planning (the ground lowered, every point with it).
    let mut edited = plan.clone();
    edited["source"]["overrides"] = serde_json::json!(["terrain.base_m=0.0"]);
    export_refused(d, &edited, "edited.json", &["source.overrides", "changed"]);
    // A sprayed range written backwards is named as such.
    let mut back = plan.clone();
    let leg = (0..plan["legs"].as_array().expect("legs").len())
        .find(|&i| {
            plan["legs"][i]["spray_segments"]
                .as_array()
                .is_some_and(|s| !s.is_empty())
        })
        .expect("a spraying leg");
    let r = back["legs"][leg]["spray_segments"][0].clone();
    back["legs"][leg]["spray_segments"][0] = serde_json::json!([r[1], r[0]]);
    export_refused(d, &back, "back.json", &["spray_segments", "runs backwards"]);
}

#[test]
fn a_land_item_is_written_at_the_ground_in_every_frame() {
    let dir = tempfile::tempdir().expect("temp dir");
    let d = dir.path();
    fields_plan(d);
    for frame in ["amsl", "relative", "terrain"] {
        let out = d.join(format!("{frame}.wpl"));
        let o = agripath(&[
            "export",
            d.join("fields.json").to_str().expect("utf-8"),
            "--to",
            "wpl",
            "--end",
            "land",
            "--home",
            "start",
            "--altitude",
            frame,
            "-o",
            out.to_str().expect("utf-8"),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let text = std::fs::read_to_string(d.join(format!("{frame}-flight-1.wpl"))).expect("file");
        let land: Vec<f64> = text
            .lines()
            .filter_map(|l| {
                let c: Vec<&str> = l.split('\t').collect();
                (c.len() == 12 && c[3] == "21").then(|| c[10].parse().expect("altitude"))
            })
            .collect();
        assert_eq!(land.len(), 1, "{text}");
        // The start's ground is about 41.7 m above the sea; relative to it and above the
        // terrain, 0.
        let want = if frame == "amsl" { 41.7 } else { 0.0 };
        assert!((land[0] - want).abs() < 0.5, "{frame}: LAND at {}", land[0]);
    }
}

#[test]
fn outputs_go_only_to_a_plain_file_or_a_new_path() {
    let dir = tempfile::tempdir().expect("temp dir");
    let d = dir.path();
    fields_plan(d);
    let plan = d.join("fields.json");
    // A folder: no DIR-flight-K files beside it.
    let folder = d.join("out");
    std::fs::create_dir(&folder).expect("mkdir");
    let err = cmd("export")
        .arg(&plan)
        .args(["--to", "wpl", "-o"])
        .arg(&folder)
        .fails();
    assert!(err.contains("is a folder"), "{err}");
    assert!(!d.join("out-flight-1").exists());
    // A device is not replaced by a file (the test may run as root).
    let err = cmd("export")
        .arg(&plan)
        .args(["--to", "wpl", "-o", "/dev/null"])
        .fails();
    assert!(err.contains("/dev/null") && err.contains("device"), "{err}");
    let err = cmd("view").arg(&plan).args(["-o", "/dev/null"]).fails();
    assert!(err.contains("device"), "{err}");
    use std::os::unix::fs::FileTypeExt;
    let kind = std::fs::metadata("/dev/null").expect("null").file_type();
    assert!(kind.is_char_device());
    // A pipe as the results of a batch (with and without --resume) is refused at once.
    let fifo = d.join("results.fifo");
    let made = std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .expect("mkfifo");
    assert!(made.success());
    let jobs = write(
        d,
        "jobs.jsonl",
        "{\"id\": \"a\", \"scenario\": \"paper\"}\n",
    );
    for resume in [false, true] {
        let t0 = Instant::now();
        let mut c = cmd("batch").arg(&jobs).arg("-o").arg(&fifo);
        if resume {
            c = c.arg("--resume");
        }
        let err = c.timeout(Duration::from_secs(30)).fails();
        assert!(err.contains("pipe"), "{err}");
        assert!(t0.elapsed() < Duration::from_secs(10), "{:?}", t0.elapsed());
    }
}

#[test]
fn evaluate_bounds_its_work_and_scores_no_mission_as_a_path() {
    let dir = tempfile::tempdir().expect("temp dir");
    let d = dir.path();
    // 600,000 points in one short polyline: each a sample of its own.
    let mut s = String::from("[[[6000, 15000, 200]");
    for _ in 0..600_000 {
        s.push_str(",[6000, 15000, 200]");
    }
    s.push_str(",[20000, 5000, 200]]]");
    let file = write(d, "many.json", &s);
    let t0 = Instant::now();
    let err = cmd("evaluate").args(["--path", &file]).fails();
    assert!(err.contains("more than the 500000 samples"), "{err}");
    assert!(t0.elapsed() < Duration::from_secs(10), "{:?}", t0.elapsed());
    // 100,001 polylines.
    let one = "[[6000, 15000, 200], [20000, 5000, 200]]";
    let many = format!("[{}]", vec![one; 100_001].join(","));
    let file = write(d, "rows.json", &many);
    let err = cmd("evaluate").args(["--path", &file]).fails();
    assert!(
        err.contains("100001 polylines, more than the 100000"),
        "{err}"
    );
    // 10,000 polylines of 300 samples each: more samples in all than one run scores.
    let bulk = format!("[{}]", vec![one; 10_000].join(","));
    let file = write(d, "bulk.json", &bulk);
    let err = cmd("evaluate").args(["--path", &file]).fails();
    assert!(err.contains("samples at the scenario's spacing"), "{err}");
    // A point of four numbers is named.
    let file = write(
        d,
        "four.json",
        "[[[6000, 15000, 200, 1], [20000, 5000, 200]]]",
    );
    let err = cmd("evaluate").args(["--path", &file]).fails();
    assert!(err.contains("polyline 0, point 0: has 4 numbers"), "{err}");
    // A coverage mission is not a path from start to goal.
    let file = write(d, "home.json", "[[[200, 1300, 70], [200, 1300, 70]]]");
    let err = cmd("evaluate").args(["fields", "--path", &file]).fails();
    assert!(err.contains("coverage mission"), "{err}");
}

#[test]
fn the_time_limit_holds_while_a_first_population_is_scored() {
    for algo in ["pso", "de"] {
        let t0 = Instant::now();
        let o = agripath(&[
            "plan",
            "paper",
            "--algo",
            algo,
            "--particles",
            "100000",
            "--control-points",
            "64",
            "--sample-spacing",
            "5",
            "--time-limit",
            "1",
            "-q",
            "--format",
            "json",
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let v: Value = serde_json::from_slice(&o.stdout).expect("JSON");
        assert_eq!(v["termination"], "time_limit", "{algo}");
        // Far fewer than the 100,000 of the first population were scored.
        let evaluations = v["evaluations"].as_u64().expect("evaluations");
        assert!((1..100_000).contains(&evaluations), "{algo}: {evaluations}");
        assert!(
            t0.elapsed() < Duration::from_secs(20),
            "{algo}: {:?}",
            t0.elapsed()
        );
    }
}

/// The built-in `fields` scenario written into `dir` with `edit` applied to its text.
fn fields_edited(dir: &Path, edit: impl Fn(String) -> String) -> String {
    let o = agripath(&["scenario", "show", "fields"]);
    assert!(o.status.success());
    write(dir, "f.toml", &edit(stdout(&o)))
}

#[test]
fn scenarios_that_cannot_be_flown_as_written_are_refused_with_the_key() {
    let dir = tempfile::tempdir().expect("temp dir");
    let d = dir.path();
    // A field name too long for any table column: planned, printed, no panic.
    let long = "n".repeat(65_600);
    let f = fields_edited(d, |t| {
        t.replace("name = \"north\"", &format!("name = \"{long}\""))
    });
    let o = agripath(&["plan", &f, "-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains('…'));
    // Transits above the ceiling at the start.
    let f = fields_edited(d, |t| t + "\n");
    let err = cmd("plan")
        .args([
            &f,
            "-q",
            "--set",
            "mission.transit_agl_m=361",
            "--set",
            "uav.max_agl_m=400",
        ])
        .fails();
    assert!(
        err.contains("mission.transit_agl_m") && err.contains("ceiling"),
        "{err}"
    );
    // The same outline twice.
    let north = "polygon = [[700.0, 1600.0], [1050.0, 1600.0], [1050.0, 1800.0], [700.0, 1800.0]]";
    let f = fields_edited(d, |t| {
        t.replace(
            "polygon = [[1200.0, 500.0], [1700.0, 500.0], [1700.0, 750.0], [1450.0, 750.0], [1450.0, 950.0], [1200.0, 950.0]]",
            north,
        )
        .replace("holes = [[[1260.0, 800.0], [1320.0, 800.0], [1330.0, 860.0], [1270.0, 880.0]]]", "")
    });
    let err = cmd("plan").args([&f, "-q"]).fails();
    assert!(
        err.contains("fields[1].polygon") && err.contains("sprayed twice"),
        "{err}"
    );
    // A mountain narrower than the height field's cell.
    let f = fields_edited(d, |t| {
        t.replace("spread_m = [350.0, 300.0]", "spread_m = [0.1, 300.0]")
    });
    let t0 = Instant::now();
    let err = cmd("plan").args([&f, "-q"]).fails();
    assert!(
        err.contains("terrain.mountains[0].spread_m") && err.contains("terrain.grid_m"),
        "{err}"
    );
    assert!(t0.elapsed() < Duration::from_secs(10));
    // Longitude and latitude swapped.
    let f = fields_edited(d, |t| {
        t.replace(
            north,
            "polygon_lonlat = [[52.31, 10.41], [52.312, 10.41], [52.312, 10.412], [52.31, 10.412]]",
        )
    });
    let err = cmd("plan").args([&f, "-q"]).fails();
    assert!(
        err.contains("fields[0].polygon_lonlat") && err.contains("swapped"),
        "{err}"
    );
}

#[test]
fn messages_name_the_table_tell_numbers_apart_and_say_a_cause_once() {
    let err = cmd("plan")
        .args(["paper", "-q", "--set", "geo.datum_amsl_m=3"])
        .fails();
    assert!(err.contains("[geo]") && err.contains("home"), "{err}");
    let err = cmd("plan")
        .args([
            "paper",
            "-q",
            "--set",
            "planner.convergence_tol=1.0000001e12",
        ])
        .fails();
    assert!(err.contains("got 1.0000001e12"), "{err}");
    let err = cmd("export")
        .args(["nowhere.json", "--to", "wpl", "-o", "x.wpl"])
        .fails();
    assert_eq!(err.matches("os error 2").count(), 1, "{err}");
}

#[test]
fn resume_takes_only_whole_results_once_each() {
    let dir = tempfile::tempdir().expect("temp dir");
    let d = dir.path();
    let jobs = write(
        d,
        "jobs.jsonl",
        "{\"id\": \"j0\", \"scenario\": \"paper\", \"algorithm\": \"pso\", \"set\": [\"planner.particles=4\", \"planner.iterations=2\"]}\n{\"id\": \"j1\", \"scenario\": \"paper\", \"algorithm\": \"pso\", \"set\": [\"planner.particles=4\", \"planner.iterations=2\"]}\n",
    );
    let results = d.join("r.jsonl");
    std::fs::write(&results, "{\"job\": \"j0\"}\n").expect("write");
    let resume = || {
        cmd("batch")
            .arg(&jobs)
            .arg("-o")
            .arg(&results)
            .arg("--resume")
            .fails()
    };
    let err = resume();
    assert!(
        err.contains("r.jsonl:1") && err.contains("not a result line"),
        "{err}"
    );
    // A whole result, then the same again.
    let o = agripath(&["batch", &jobs, "-o", results.to_str().expect("utf-8")]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&results).expect("results");
    let first = text.lines().next().expect("a line").to_string();
    std::fs::write(&results, format!("{text}{first}\n")).expect("write");
    let err = resume();
    assert!(
        err.contains("r.jsonl:3") && err.contains("a second result"),
        "{err}"
    );
}
