//! Inspection missions through the binary: planning, errors, exports per flight.

use std::path::Path;

use serde_json::Value;

use crate::common::*;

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
                    .join("../agripath-scenario/builtins/inspection-scan.csv"),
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
            .join("../agripath-scenario/builtins/inspection-scan.csv"),
    )
    .expect("scan");
    std::fs::write(dir.path().join("inspection-scan.csv"), scan).expect("write");
    let f = write(
        dir.path(),
        "geo.toml",
        &format!("{text}\n[geo]\nhome = [45.0, 7.0, 300.0]\ndatum_amsl_m = 300.0\n"),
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
            .filter(|it| it["command"] != 178)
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
        // A takeoff first, return-to-launch last, waypoints between.
        assert_eq!(items[0]["command"], 22);
        assert_eq!(items[items.len() - 1]["command"], 20);
        assert!(items[1..items.len() - 1]
            .iter()
            .filter(|it| it["params"][0].as_f64() == Some(0.0))
            .all(|it| it["command"] == 16));
    }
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
    std::fs::write(
        &toml,
        format!("{text}\n[geo]\nhome = [45.0, 7.0, 300.0]\ndatum_amsl_m = 300.0\n"),
    )
    .expect("write");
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
        // The waypoints (command 16), between the takeoff and the return-to-launch.
        let rows: Vec<Vec<&str>> = w
            .lines()
            .skip(2)
            .map(|l| l.split('\t').collect::<Vec<_>>())
            .filter(|r| r[3] == "16")
            .collect();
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

/// A mission whose scenario names no algorithm plans every leg with `auto`, each leg
/// reporting its stages, and the whole flight is feasible.
#[test]
fn a_mission_naming_no_algorithm_plans_every_leg_with_auto() {
    let dir = tempfile::tempdir().expect("temp dir");
    let d = dir.path().to_str().expect("utf-8");
    let o = agripath(&["scenario", "show", "inspection", "--out", d]);
    assert!(o.status.success(), "{}", stderr(&o));
    let file = dir.path().join("inspection.toml");
    let text = std::fs::read_to_string(&file).expect("written");
    assert!(text.contains("algorithm = \"cgpso\""));
    let text: String = text
        .lines()
        .filter(|l| !l.starts_with("algorithm = "))
        .map(|l| format!("{l}\n"))
        .collect();
    std::fs::write(&file, text).expect("rewrite");
    let v = cmd("plan")
        .args([file.to_str().expect("utf-8"), "--quiet"])
        .args(["--particles", "10", "--iterations", "5"])
        .json();
    assert_eq!(v["algorithm"], "auto");
    assert_eq!(v["feasible"], true, "{}", v["violations"]);
    let legs = v["legs"].as_array().expect("legs");
    assert!(legs.len() >= 6);
    for leg in legs {
        assert_eq!(leg["plan"]["algorithm"], "auto");
        assert!(leg["plan"]["auto"]["stages"].is_array(), "{}", leg["plan"]);
    }
}

/// The spraying mission of docs/missions.md through the binary: energy in the JSON and
/// the figures, sprayer items in every flight file, PX4 refused without a servo.
#[test]
fn a_spraying_mission_reports_energy_and_exports_sprayer_items() {
    let dir = tempfile::tempdir().expect("temp dir");
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/spraying.toml");
    let file = file.to_str().expect("utf-8");
    let out = dir.path().join("run");
    let plan = dir.path().join("plan.json");
    let o = agripath(&[
        "plan",
        file,
        "-q",
        "--particles",
        "30",
        "--iterations",
        "30",
        "--format",
        "json",
        "--out",
        out.to_str().expect("utf-8"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    std::fs::write(&plan, &o.stdout).expect("write");
    let v: Value = serde_json::from_slice(&o.stdout).expect("JSON");
    assert_eq!(v["mission"]["ordered_by"], "energy");
    assert_eq!(v["feasible"], true, "{}", v["violations"]);
    let flights = v["mission"]["flights"].as_array().expect("flights");
    for f in flights {
        let e = &f["energy"];
        assert!(e["energy_wh"].as_f64().expect("Wh") > 0.0);
        assert!(e["landing_battery_pct"].as_f64() >= e["reserve_pct"].as_f64());
    }
    for leg in v["legs"].as_array().expect("legs") {
        assert!(
            leg["energy"]["battery_left_pct"].as_f64().is_some(),
            "{leg}"
        );
    }
    assert!(out.join("battery.svg").exists() && out.join("battery.png").exists());
    let export = |name: &str, more: &[&str]| {
        let mut args = vec![
            "export",
            plan.to_str().expect("utf-8"),
            "--to",
            "qgc-plan",
            "-o",
        ];
        let target = dir.path().join(name);
        let target = target.to_str().expect("utf-8").to_string();
        args.push(&target);
        args.extend_from_slice(more);
        agripath(&args)
    };
    let o = export("spray.plan", &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let mut sprayer = 0;
    for k in 1..=flights.len() {
        let name = if flights.len() == 1 {
            "spray.plan".to_string()
        } else {
            format!("spray-flight-{k}.plan")
        };
        let p: Value = serde_json::from_str(
            &std::fs::read_to_string(dir.path().join(&name)).expect("a flight file"),
        )
        .expect("JSON");
        let items = p["mission"]["items"].as_array().expect("items");
        assert_eq!(items[0]["command"], 22, "{name}: takeoff first");
        assert_eq!(items[items.len() - 1]["command"], 20, "{name}: RTL last");
        // The sprayer alternates on and off, and ends off.
        let states: Vec<f64> = items
            .iter()
            .filter(|it| it["command"] == 216)
            .map(|it| it["params"][0].as_f64().expect("param 1"))
            .collect();
        assert!(
            states.chunks(2).all(|c| c == [1.0, 0.0]),
            "{name}: {states:?}"
        );
        sprayer += states.len();
    }
    assert!(sprayer >= 2, "the mission sprays");
    assert!(
        stderr(&o).contains("picks the mission up at item"),
        "{}",
        stderr(&o)
    );
    // PX4 has no sprayer command: refused, no file.
    let o = export("px4.plan", &["--firmware", "px4"]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("PX4 has no sprayer command"),
        "{}",
        stderr(&o)
    );
    assert!(std::fs::read_dir(dir.path()).expect("dir").all(|e| !e
        .expect("entry")
        .file_name()
        .to_string_lossy()
        .starts_with("px4")));
    let o = export("servo.plan", &["--firmware", "px4", "--sprayer", "servo"]);
    assert!(o.status.success(), "{}", stderr(&o));
}

/// A single flight (no inspection points) with the energy model reports its energy, and a
/// battery too small for it makes the plan infeasible with an energy violation.
#[test]
fn a_single_flight_reports_energy_and_a_small_battery_fails_it() {
    let base = [
        "paper",
        "--particles",
        "20",
        "--iterations",
        "20",
        "--set",
        "uav.energy.battery_wh=3000",
    ];
    let v = plan_json(&base);
    let e = &v["energy"];
    assert!(e["energy_wh"].as_f64().expect("Wh") > 0.0, "{v}");
    assert_eq!(e["within_battery"], true);
    let mut small = base.to_vec();
    small[6] = "uav.energy.battery_wh=100";
    let v = plan_json(&small);
    assert_eq!(v["feasible"], false);
    assert!(v["violations"]
        .as_array()
        .expect("violations")
        .iter()
        .any(|x| x["kind"] == "energy"));
}

/// The built-in coverage mission through the binary: the coverage report, one flight file
/// per flight with the sprayer switched at every sprayed stretch, the same files from the
/// saved plan.
#[test]
fn the_fields_mission_reports_coverage_and_exports_sprayer_items_per_flight() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("run");
    let files = dir.path().join("files");
    let o = agripath(&[
        "plan",
        "fields",
        "-q",
        "--particles",
        "20",
        "--iterations",
        "20",
        "--format",
        "json",
        "--out",
        out.to_str().expect("utf-8"),
        "--export",
        "qgc-plan",
        "--export-file",
        files.join("f.plan").to_str().expect("utf-8"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).expect("JSON");
    assert_eq!(v["feasible"], true, "{}", v["violations"]);
    let fields = v["coverage"]["fields"].as_array().expect("coverage");
    assert_eq!(fields.len(), 2);
    let mut stretches = 0;
    for f in fields {
        assert!(f["covered_fraction"].as_f64() >= Some(0.99), "{f}");
        stretches += f["spray_segments"].as_array().expect("ranges").len();
    }
    let flights = v["mission"]["flights"].as_array().expect("flights").len();
    assert!(flights >= 2, "the tank needs a refill");
    let mut on = 0;
    for k in 1..=flights {
        let p: Value = serde_json::from_str(
            &std::fs::read_to_string(files.join(format!("f-flight-{k}.plan"))).expect("a flight"),
        )
        .expect("JSON");
        let items = p["mission"]["items"].as_array().expect("items");
        assert_eq!(items[0]["command"], 22);
        assert_eq!(items[items.len() - 1]["command"], 20);
        let states: Vec<f64> = items
            .iter()
            .filter(|it| it["command"] == 216)
            .map(|it| it["params"][0].as_f64().expect("param 1"))
            .collect();
        assert!(
            states.chunks(2).all(|c| c == [1.0, 0.0]),
            "flight {k}: {states:?}"
        );
        on += states.len() / 2;
        // Speeds as planned: the cruise speed (8 m/s) out and home, the fields' 6 m/s from
        // before the sprayer first goes on to after it last goes off; the .plan's speeds
        // the scenario's, not a tool's default.
        assert_eq!(p["mission"]["cruiseSpeed"], 8.0);
        assert_eq!(p["mission"]["hoverSpeed"], 8.0);
        let mut speed = f64::NAN;
        for it in items {
            match it["command"].as_u64() {
                Some(178) => {
                    assert_eq!(it["params"][0], 1.0, "ground speed: {it}");
                    speed = it["params"][1].as_f64().expect("m/s");
                }
                Some(216) if it["params"][0] == 1.0 => {
                    assert_eq!(speed, 6.0, "flight {k}: sprayed at {speed} m/s");
                }
                _ => {}
            }
        }
        assert_eq!(speed, 8.0, "flight {k}: home at {speed} m/s");
    }
    // The report names the speed and the flow that lays the rate there.
    for f in fields {
        assert_eq!(f["speed_mps"], 6.0, "{f}");
        let flow = 3.0 * 12.0 * 6.0 * 60.0 / 10_000.0;
        assert!(
            (f["flow_l_per_min"].as_f64().expect("l/min") - flow).abs() < 1e-9,
            "{f}"
        );
    }
    // The sprayer goes on once per sprayed stretch (joined stretches excepted).
    assert!(on >= 1 && on <= stretches, "{on} of {stretches}");
    for name in ["plan.json", "top-view.png", "battery.svg", "view.html"] {
        assert!(out.join(name).exists(), "{name}");
    }
    // The viewer shows the fields and where the sprayer is on, one start-and-goal mark.
    let page = std::fs::read_to_string(out.join("view.html")).expect("view.html");
    for trace in [
        "\"field north\"",
        "\"field east\"",
        ": sprayer on\"",
        "\"start and goal\"]",
    ] {
        assert!(page.contains(trace), "{trace} not in view.html");
    }
    // The saved plan exports to the same files.
    let again = dir.path().join("again");
    let o = agripath(&[
        "export",
        out.join("plan.json").to_str().expect("utf-8"),
        "--to",
        "qgc-plan",
        "-o",
        again.join("f.plan").to_str().expect("utf-8"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    for k in 1..=flights {
        let name = format!("f-flight-{k}.plan");
        assert_eq!(
            std::fs::read(files.join(&name)).expect("first"),
            std::fs::read(again.join(&name)).expect("again"),
            "{name}"
        );
    }
    // The table shows the coverage.
    let o = agripath(&["plan", "fields", "--particles", "20", "--iterations", "20"]);
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(
        table.contains("covered") && table.contains("east"),
        "{table}"
    );
}

/// The plan `o` printed covers a field of 7 ha (the built-in `north`).
fn assert_planned_area(o: &std::process::Output) {
    assert!(o.status.success(), "{}", stderr(o));
    let v: Value = serde_json::from_slice(&o.stdout).expect("JSON");
    let area = v["coverage"]["fields"][0]["area_m2"]
        .as_f64()
        .expect("area");
    assert!((area - 70_000.0).abs() < 100.0, "{area}");
}

/// A field outline from a GeoJSON, a KML, an ESRI Shapefile or an ISOXML task file: the same
/// field as its local polygon; a broken file (or a shapefile without its .prj) is refused naming the key and
/// the file.
#[test]
fn a_field_outline_reads_from_a_geojson_file() {
    let dir = tempfile::tempdir().expect("temp dir");
    let (toml, text, line) = fields_file(dir.path());
    let frame = fields_frame();
    let mut ring: Vec<Value> = [
        [700.0, 1600.0],
        [1050.0, 1600.0],
        [1050.0, 1800.0],
        [700.0, 1800.0],
    ]
    .iter()
    .map(|p| {
        let g = frame.to_wgs84([p[0], p[1], 0.0]);
        serde_json::json!([g[1], g[0]])
    })
    .collect();
    ring.push(ring[0].clone());
    let doc = serde_json::json!({"type": "FeatureCollection", "features": [
        {"type": "Feature", "properties": {"name": "north"},
         "geometry": {"type": "Polygon", "coordinates": [ring]}}]});
    std::fs::write(dir.path().join("north.geojson"), doc.to_string()).expect("write");
    std::fs::write(&toml, text.replace(line, "file = \"north.geojson\"")).expect("write");
    let plan = |extra: &[&str]| {
        let mut args = vec![
            "plan",
            toml.to_str().expect("utf-8"),
            "-q",
            "--particles",
            "10",
            "--iterations",
            "10",
            "--format",
            "json",
        ];
        args.extend_from_slice(extra);
        agripath(&args)
    };
    let o = plan(&[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).expect("JSON");
    let north = &v["coverage"]["fields"][0];
    assert!(
        (north["area_m2"].as_f64().expect("area") - 70_000.0).abs() < 100.0,
        "{north}"
    );
    // An open ring: refused with the key, the file and the reason.
    let mut open = doc.clone();
    open["features"][0]["geometry"]["coordinates"][0]
        .as_array_mut()
        .expect("ring")
        .pop();
    std::fs::write(dir.path().join("north.geojson"), open.to_string()).expect("write");
    let o = plan(&[]);
    let err = stderr(&o);
    assert!(!o.status.success());
    assert!(
        err.contains("fields[0].file")
            && err.contains("north.geojson")
            && err.contains("closed ring"),
        "{err}"
    );
    // The same outline as KML.
    let coords: Vec<String> = doc["features"][0]["geometry"]["coordinates"][0]
        .as_array()
        .expect("ring")
        .iter()
        .map(|p| format!("{},{}", p[0], p[1]))
        .collect();
    let kml = format!(
        "<?xml version=\"1.0\"?><kml xmlns=\"http://www.opengis.net/kml/2.2\"><Placemark><Polygon><outerBoundaryIs><LinearRing><coordinates>{}</coordinates></LinearRing></outerBoundaryIs></Polygon></Placemark></kml>",
        coords.join(" ")
    );
    std::fs::write(dir.path().join("north.kml"), kml).expect("write");
    let text = std::fs::read_to_string(&toml).expect("toml");
    std::fs::write(&toml, text.replace("north.geojson", "north.kml")).expect("write");
    assert_planned_area(&plan(&[]));
    // The same outline as an ESRI Shapefile with its .prj (WGS 84).
    let points: Vec<shapefile::Point> = doc["features"][0]["geometry"]["coordinates"][0]
        .as_array()
        .expect("ring")
        .iter()
        .map(|p| shapefile::Point::new(p[0].as_f64().expect("lon"), p[1].as_f64().expect("lat")))
        .collect();
    let polygon = shapefile::Polygon::new(shapefile::PolygonRing::Outer(points));
    let mut bytes = std::io::Cursor::new(Vec::new());
    {
        let mut w = shapefile::ShapeWriter::new(&mut bytes);
        w.write_shape(&polygon).expect("written");
        w.finalize().expect("finalized");
    }
    std::fs::write(dir.path().join("north.shp"), bytes.into_inner()).expect("write");
    let text = std::fs::read_to_string(&toml).expect("toml");
    std::fs::write(&toml, text.replace("north.kml", "north.shp")).expect("write");
    // Without its .prj: refused, naming the key, the file and the missing system.
    let o = plan(&[]);
    let err = stderr(&o);
    assert!(!o.status.success());
    assert!(
        err.contains("fields[0].file") && err.contains("north.shp") && err.contains(".prj"),
        "{err}"
    );
    std::fs::write(
        dir.path().join("north.prj"),
        r#"GEOGCS["GCS_WGS_1984",DATUM["D_WGS_1984",SPHEROID["WGS_1984",6378137.0,298.257223563]],PRIMEM["Greenwich",0.0],UNIT["Degree",0.0174532925199433]]"#,
    )
    .expect("write");
    assert_planned_area(&plan(&[]));
    // The same outline as an ISO 11783-10 task file's partfield boundary (ring not closed).
    let points: String = doc["features"][0]["geometry"]["coordinates"][0]
        .as_array()
        .expect("ring")
        .iter()
        .take(4)
        .map(|p| format!("<PNT A=\"2\" C=\"{}\" D=\"{}\"/>", p[1], p[0]))
        .collect();
    let task = format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?><ISO11783_TaskData VersionMajor=\"4\" VersionMinor=\"2\"><PFD A=\"PFD1\" C=\"north\"><PLN A=\"1\"><LSG A=\"1\">{points}</LSG></PLN></PFD></ISO11783_TaskData>"
    );
    std::fs::write(dir.path().join("TASKDATA.XML"), task).expect("write");
    let text = std::fs::read_to_string(&toml).expect("toml");
    std::fs::write(&toml, text.replace("north.shp", "TASKDATA.XML")).expect("write");
    assert_planned_area(&plan(&[]));
}

/// Every polygon of an outline file is a field of its own, named by its number and the
/// file's name for it; `parts` picks some; a number not in the file, or a name two fields
/// would share, is refused naming the key.
#[test]
fn every_polygon_of_an_outline_file_is_a_field_of_its_own() {
    let dir = tempfile::tempdir().expect("temp dir");
    let (toml, text, line) = fields_file(dir.path());
    let frame = fields_frame();
    // The built-in `north` (350 x 200 m) as two halves 10 m apart: a MultiPolygon of one
    // named Feature, then a second Feature with a name of its own.
    let ring = |x0: f64, x1: f64| -> Value {
        let mut r: Vec<Value> = [[x0, 1600.0], [x1, 1600.0], [x1, 1800.0], [x0, 1800.0]]
            .iter()
            .map(|p| {
                let g = frame.to_wgs84([p[0], p[1], 0.0]);
                serde_json::json!([g[1], g[0]])
            })
            .collect();
        r.push(r[0].clone());
        Value::Array(r)
    };
    let doc = serde_json::json!({"type": "FeatureCollection", "features": [
        {"type": "Feature", "properties": {"name": "west"},
         "geometry": {"type": "MultiPolygon", "coordinates": [[ring(700.0, 800.0)], [ring(810.0, 920.0)]]}},
        {"type": "Feature", "properties": {"name": "by the road"},
         "geometry": {"type": "Polygon", "coordinates": [ring(930.0, 1050.0)]}}]});
    std::fs::write(dir.path().join("farm.geojson"), doc.to_string()).expect("write");
    let with_file = text.replace(line, "file = \"farm.geojson\"");
    let plan = |toml_text: &str| {
        std::fs::write(&toml, toml_text).expect("write");
        agripath(&[
            "plan",
            toml.to_str().expect("utf-8"),
            "--particles",
            "10",
            "--iterations",
            "10",
            "--format",
            "json",
        ])
    };
    let o = plan(&with_file);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("3 polygons"), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).expect("JSON");
    let fields = v["coverage"]["fields"].as_array().expect("fields");
    let names: Vec<&str> = fields
        .iter()
        .map(|f| f["name"].as_str().expect("name"))
        .collect();
    assert_eq!(
        names,
        [
            "north 1 (west)",
            "north 2 (west)",
            "north 3 (by the road)",
            "east"
        ]
    );
    let areas: Vec<f64> = fields
        .iter()
        .map(|f| f["area_m2"].as_f64().expect("area"))
        .collect();
    for (a, want) in areas.iter().zip([20_000.0, 22_000.0, 24_000.0]) {
        assert!((a - want).abs() < 50.0, "{areas:?}");
    }
    // Each is covered: sprayed swaths in every field.
    assert!(
        fields
            .iter()
            .all(|f| f["covered_fraction"].as_f64().expect("covered") > 0.95),
        "{fields:?}"
    );
    assert_eq!(v["feasible"], true, "{}", v["violations"]);
    // `parts` picks polygons by their numbers.
    let picked = with_file.replace(
        "file = \"farm.geojson\"",
        "file = \"farm.geojson\"\nparts = [3, 1]",
    );
    let o = plan(&picked);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).expect("JSON");
    let names: Vec<&str> = v["coverage"]["fields"]
        .as_array()
        .expect("fields")
        .iter()
        .map(|f| f["name"].as_str().expect("name"))
        .collect();
    assert_eq!(names, ["north 3 (by the road)", "north 1 (west)", "east"]);
    // A polygon the file does not hold, a name two fields would share: refused, no plan.
    for (bad, key, why) in [
        (
            with_file.replace(
                "file = \"farm.geojson\"",
                "file = \"farm.geojson\"\nparts = [4]",
            ),
            "fields[0].parts[0]",
            "numbered from 1 to 3",
        ),
        (
            with_file.replace("name = \"east\"", "name = \"north 2 (west)\""),
            "fields[1].name",
            "already the name of a field",
        ),
        (
            text.replace(line, &format!("{line}\nparts = [1]")),
            "fields[0].parts",
            "give fields[i].file",
        ),
    ] {
        let o = plan(&bad);
        let err = stderr(&o);
        assert!(!o.status.success() && o.stdout.is_empty(), "{err}");
        assert!(err.contains(key) && err.contains(why), "{key}: {err}");
    }
}

/// The lowest height above the terrain, metres, of the exported waypoints' straight lines
/// (every 2 m along each) over ground at least `away` metres from every field and from the
/// start, over the flights of `plan fields` with `extra` arguments (QGC WPL, AMSL).
fn lowest_exported_transit(extra: &[&str], away: f64) -> f64 {
    let dir = tempfile::tempdir().expect("temp dir");
    let file = dir.path().join("f.wpl");
    let mut args = vec![
        "plan",
        "fields",
        "-q",
        "--export",
        "wpl",
        "--export-file",
        file.to_str().expect("utf-8"),
    ];
    args.extend_from_slice(extra);
    let o = agripath(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let loaded = agripath_scenario::builtin("fields").expect("built-in");
    let frame = agripath::geo::GeoFrame::new(loaded.geo.clone().expect("geo"));
    let start = loaded.start.position;
    let boxes: Vec<([f64; 2], [f64; 2])> = loaded
        .fields
        .iter()
        .map(|f| agripath::plane::bounds(&f.polygon))
        .collect();
    let terrain = loaded.data.terrain_model(&loaded);
    let away_from_all = |x: f64, y: f64| {
        (x - start[0]).hypot(y - start[1]) > away
            && boxes.iter().all(|(lo, hi)| {
                let dx = (lo[0] - x).max(x - hi[0]).max(0.0);
                let dy = (lo[1] - y).max(y - hi[1]).max(0.0);
                dx.hypot(dy) > away
            })
    };
    let mut lowest = f64::INFINITY;
    let mut flights = 0;
    for k in 1.. {
        let Ok(text) = std::fs::read_to_string(dir.path().join(format!("f-flight-{k}.wpl"))) else {
            break;
        };
        flights += 1;
        // Waypoints (command 16) after home: latitude, longitude, altitude AMSL.
        let pts: Vec<[f64; 3]> = text
            .lines()
            .skip(2)
            .filter_map(|l| {
                let c: Vec<&str> = l.split('\t').collect();
                (c.len() == 12 && c[3] == "16").then(|| {
                    let n = |i: usize| c[i].parse::<f64>().expect("number");
                    frame.to_local([n(8), n(9), n(10)])
                })
            })
            .collect();
        for w in pts.windows(2) {
            let d = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
            let n = (d / 2.0).ceil().max(1.0) as usize;
            for s in 0..=n {
                let t = s as f64 / n as f64;
                let q: Vec<f64> = (0..3).map(|i| w[0][i] + t * (w[1][i] - w[0][i])).collect();
                if away_from_all(q[0], q[1]) {
                    lowest = lowest.min(q[2] - terrain.height(q[0], q[1]));
                }
            }
        }
    }
    assert!(flights >= 2, "{flights} flights");
    lowest
}

/// `mission.transit_agl_m`: the exported straight lines of the transits keep that height
/// away from the fields and the start, as planned; without it they fly lower.
#[test]
fn exported_transits_keep_their_own_height() {
    // 25 m with a 30 degree limit ramps over (25 - 2) / (tan 30 / 2) = 80 m.
    let high = lowest_exported_transit(&["--set", "mission.transit_agl_m=25"], 100.0);
    assert!(high >= 24.5, "{high}");
    let plain = lowest_exported_transit(&[], 100.0);
    assert!(plain < 15.0, "{plain}");
}

/// A U-shaped field through the binary: its cells swept each its own way (reported), the
/// field covered, the plan feasible and exported.
#[test]
fn a_u_shaped_field_is_swept_cell_by_cell() {
    let dir = tempfile::tempdir().expect("temp dir");
    let (toml, text, line) = fields_file(dir.path());
    // A 400 x 60 m base and two 60 m arms 400 m up (the east field stays as it is).
    let u = "polygon = [[700.0, 1500.0], [1100.0, 1500.0], [1100.0, 1960.0], [1040.0, 1960.0], [1040.0, 1560.0], [760.0, 1560.0], [760.0, 1960.0], [700.0, 1960.0]]";
    std::fs::write(&toml, text.replace(line, u)).expect("write");
    let file = dir.path().join("u.plan");
    let o = agripath(&[
        "plan",
        toml.to_str().expect("utf-8"),
        "-q",
        "--format",
        "json",
        "--export",
        "qgc-plan",
        "--export-file",
        file.to_str().expect("utf-8"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).expect("JSON");
    assert_eq!(v["feasible"], true, "{}", v["violations"]);
    let f = &v["coverage"]["fields"][0];
    let mut dirs: Vec<i64> = f["cell_headings_deg"]
        .as_array()
        .expect("cell headings")
        .iter()
        .map(|h| h.as_f64().expect("degrees").rem_euclid(180.0).round() as i64)
        .collect();
    assert!(dirs.len() >= 3, "{f}");
    dirs.sort_unstable();
    dirs.dedup();
    assert!(dirs.len() >= 2, "{f}");
    assert!(
        f["covered_fraction"].as_f64().expect("covered") > 0.999,
        "{f}"
    );
    // Every flight exported.
    assert!(dir.path().join("u-flight-1.plan").exists());
}

/// The local polygon of the built-in `fields` scenario's north field, as its file writes it.
const NORTH: &str =
    "polygon = [[700.0, 1600.0], [1050.0, 1600.0], [1050.0, 1800.0], [700.0, 1800.0]]";

/// The built-in `fields` scenario written into `dir` by `scenario show --out`: the file,
/// its text and the north field's polygon line in it.
fn fields_file(dir: &Path) -> (std::path::PathBuf, String, &'static str) {
    let o = agripath(&[
        "scenario",
        "show",
        "fields",
        "--out",
        dir.to_str().expect("utf-8"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let toml = dir.join("fields.toml");
    let text = std::fs::read_to_string(&toml).expect("written");
    assert!(text.contains(NORTH), "{text}");
    (toml, text, NORTH)
}

/// A frame at the built-in `fields` scenario's `[geo]` home (its longitude and latitude).
fn fields_frame() -> agripath::geo::GeoFrame {
    agripath::geo::GeoFrame::new(agripath::geo::GeoSpec {
        home: [52.3, 10.4, 60.0],
        datum_amsl_m: 0.0,
        vertical_datum: "EGM96".into(),
    })
}

/// A field too narrow for a headland ring is planned without one and says so, in the JSON
/// and the table; a 20 m strip is covered by its ring alone; neither sprays outside.
#[test]
fn a_field_too_narrow_for_a_headland_is_planned_without_one_and_says_so() {
    let dir = tempfile::tempdir().expect("temp dir");
    let (toml, text, line) = fields_file(dir.path());
    for (wide, note, swaths) in [(12.0, true, 0), (20.0, false, 0)] {
        let strip = format!(
            "polygon = [[700.0, 1600.0], [1050.0, 1600.0], [1050.0, {}], [700.0, {}]]",
            1600.0 + wide,
            1600.0 + wide
        );
        std::fs::write(&toml, text.replace(line, &strip)).expect("write");
        let v = plan_json(&[toml.to_str().expect("utf-8"), "-q"]);
        let f = &v["coverage"]["fields"][0];
        assert_eq!(f["name"], "north", "{f}");
        let notes = f["notes"].as_array().cloned().unwrap_or_default();
        assert_eq!(!notes.is_empty(), note, "{wide} m: {f}");
        if note {
            let n = notes[0].as_str().expect("a note");
            assert!(n.contains("too narrow for a headland"), "{n}");
            // The table says it too.
            let o = agripath(&["plan", toml.to_str().expect("utf-8")]);
            assert!(o.status.success(), "{}", stderr(&o));
            let table = String::from_utf8_lossy(&o.stdout);
            assert!(
                table.contains("north: too narrow for a headland"),
                "{table}"
            );
        } else {
            assert!(f["headland_rings"].as_u64().expect("rings") >= 1, "{f}");
            assert!(f["covered_fraction"].as_f64().expect("share") > 0.99, "{f}");
        }
        assert_eq!(f["swaths"].as_u64(), Some(swaths), "{f}");
        assert!(f["sprayed_outside_m2"].as_f64().expect("m²") < 1.0, "{f}");
    }
}

/// The coverage table speaks a farmer's words: why the mission is split (the tank and the
/// battery, with their numbers), litres needed beside litres sprayed with the share sprayed
/// twice, the speed and flow, and legs without the optimiser's costs or starts.
#[test]
fn the_coverage_table_says_why_it_splits_and_what_it_sprays() {
    let o = agripath(&["plan", "fields", "--particles", "20", "--iterations", "20"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let t = String::from_utf8_lossy(&o.stdout);
    assert!(
        t.contains("split by the tank (") && t.contains("kg to carry, 30 kg a fill)"),
        "{t}"
    );
    assert!(t.contains("and the battery ("), "{t}");
    assert!(
        t.contains("north: 21.0 l needed (7.00 ha at the rate)"),
        "{t}"
    );
    assert!(t.contains("% of the field is sprayed twice"), "{t}");
    assert!(
        t.contains("a flow of 1.30 l/min gives the planned rate"),
        "{t}"
    );
    for word in [
        "swarm started",
        "estimate (of)",
        "legs, cost",
        "cost  feasible",
    ] {
        assert!(!t.contains(word), "{word:?} in the coverage table:\n{t}");
    }
    let v = plan_json(&["fields", "-q", "--particles", "20", "--iterations", "20"]);
    for f in v["coverage"]["fields"].as_array().expect("fields") {
        let (needed, sprayed) = (
            f["needed_l"].as_f64().expect("l"),
            f["sprayed_l"].as_f64().expect("l"),
        );
        // 3 l/ha over the sprayable area; more sprayed, by the share sprayed twice at most.
        assert!((needed - f["area_m2"].as_f64().expect("m²") / 10_000.0 * 3.0).abs() < 1e-9);
        let twice = f["sprayed_twice_fraction"].as_f64().expect("share");
        assert!(
            sprayed > needed && sprayed < needed * (1.0 + twice + 0.02),
            "{f}"
        );
        // The fields' density is 1 kg/l: litres are the kilograms.
        assert!(
            (sprayed - f["sprayed_kg"].as_f64().expect("kg")).abs() < 1e-6,
            "{f}"
        );
    }
}
