//! `agripath evaluate`: scoring given decision vectors.

use serde_json::Value;

use crate::common::*;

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
fn evaluate_scores_nodes_under_the_spso2021_model() {
    let dir = tempfile::tempdir().expect("temp dir");
    // spso-christmas: 10 free nodes as [column, row, height above ground]; the height band
    // is 100-200 m, its middle 150 m. The straight line between start and goal, at 150 m.
    let (s, g) = ([200.0, 100.0], [800.0, 800.0]);
    let line: Vec<f64> = (1..=10)
        .flat_map(|i| {
            let t = f64::from(i) / 11.0;
            [s[0] + t * (g[0] - s[0]), s[1] + t * (g[1] - s[1]), 150.0]
        })
        .collect();
    // The same with one node 10 m higher: J3 grows by exactly 10, the cost term by 100.
    let mut higher = line.clone();
    higher[14] = 160.0;
    // A node on a threat's axis: infinite J2 in the reference, INFEASIBLE here.
    let scenario = agripath_scenario_text();
    let axis = threat_centre(&scenario);
    let mut through = line.clone();
    through[12..14].copy_from_slice(&axis);
    let vectors = serde_json::json!([line, higher, through]);
    let file = write(dir.path(), "v.json", &vectors.to_string());
    let o = cmd("evaluate")
        .args(["spso-christmas", "--vectors", &file])
        .ok();
    let out: Vec<Value> = serde_json::from_slice(&o.stdout).expect("JSON");
    assert_eq!(out.len(), 3);
    let term = |v: &Value, k: &str| v["cost"][k].as_f64().expect("term");
    for v in &out[..2] {
        let sum: f64 = ["length", "threat", "elevation", "penalty"]
            .iter()
            .map(|k| term(v, k))
            .sum();
        assert!((term(v, "total") - sum).abs() <= 1e-9 * sum, "{v}");
    }
    assert_eq!(term(&out[0], "elevation"), 0.0);
    assert!(
        (term(&out[1], "elevation") - 100.0).abs() < 1e-9,
        "{}",
        out[1]
    );
    assert_eq!(out[2]["feasible"], false);
    assert_eq!(term(&out[2], "total"), 1e15);
}

/// The built-in spso-christmas scenario's text.
fn agripath_scenario_text() -> String {
    stdout(&cmd("scenario").args(["show", "spso-christmas"]).ok())
}

/// The horizontal centre of the scenario's first threat cylinder.
fn threat_centre(text: &str) -> [f64; 2] {
    let t: toml::Table = text.parse().expect("TOML");
    let c = &t["threats"]["cylinders"][0]["center"];
    [c[0].as_float().expect("x"), c[1].as_float().expect("y")]
}

#[test]
fn evaluate_scores_a_given_polyline_like_the_same_path_planned() {
    let dir = tempfile::tempdir().expect("temp dir");
    // The flown path of an auto plan (its samples as the polyline's corners) scores
    // exactly the plan's cost, term by term.
    let plan = plan_json(&["--algo", "auto", "--quiet"]);
    let path = plan["path"].clone();
    let start = path[0].clone();
    let goal = path[path.as_array().expect("path").len() - 1].clone();
    let file = write(
        dir.path(),
        "paths.json",
        &serde_json::to_string(&vec![path, serde_json::json!([start, goal])]).expect("encodes"),
    );
    let o = agripath(&["evaluate", "--path", &file]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).expect("JSON");
    assert_eq!(v[0]["cost"], plan["cost"]);
    assert_eq!(v[0]["cost_terms"], plan["cost_terms"]);
    assert_eq!(v[0]["feasible"], true);
    // The straight line crosses the wall: infeasible, and dearer.
    assert_eq!(v[1]["feasible"], false);
    assert!(v[1]["cost"]["total"].as_f64() > v[0]["cost"]["total"].as_f64());
    // A polyline that does not start at the start is refused with where it starts.
    let bad = write(dir.path(), "bad.json", "[[[0, 0, 0], [20000, 0, 100]]]");
    let o = agripath(&["evaluate", "--path", &bad]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("bad.json: polyline 0: starts at (0, 0, 0), 16156.7 m from the scenario's start (6000, 15000, 200)"),
        "{}",
        stderr(&o)
    );
    // The spso2021 model scores node vectors, not polylines.
    let o = agripath(&["evaluate", "spso-christmas", "--path", &file]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("scores node vectors"), "{}", stderr(&o));
}

#[test]
fn evaluate_gives_the_gradient_on_request() {
    let dir = tempfile::tempdir().expect("temp dir");
    // paper: 3 control points; a vector off the straight line, and the same vector moved
    // a little along a direction, scored through the binary. (Off the height field's
    // nodes: a control point is a sample, and the field's slope jumps across a node's line.)
    let x: Vec<f64> = vec![
        9013.7, 12021.3, 600.0, 13007.9, 10493.1, 700.0, 16011.3, 9004.9, 650.0,
    ];
    let dir_v: Vec<f64> = vec![1.0, -2.0, 0.5, -1.0, 1.5, 2.0, 0.5, 1.0, -1.0];
    let h = 1e-3;
    let moved = |s: f64| -> Vec<f64> { x.iter().zip(&dir_v).map(|(a, b)| a + s * b).collect() };
    let file = write(
        dir.path(),
        "x.json",
        &serde_json::json!([x, moved(h), moved(-h)]).to_string(),
    );
    let o = agripath(&["evaluate", "--vectors", &file, "--gradient"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).expect("JSON");
    let g: Vec<f64> = serde_json::from_value(v[0]["gradient"].clone()).expect("a gradient");
    assert_eq!(g.len(), 9);
    // Each term's gradient is there and they add up to the total's.
    let terms = &v[0]["gradient_terms"];
    for i in 0..9 {
        let sum: f64 = ["length", "collision", "threat", "elevation", "penalty"]
            .iter()
            .map(|k| terms[k][i].as_f64().expect("a number"))
            .sum();
        assert!(
            (sum - g[i]).abs() <= 1e-9 * g[i].abs().max(1.0),
            "{sum} vs {}",
            g[i]
        );
    }
    // The gradient predicts the change of the cost (its smooth part: both moved vectors are
    // as feasible as the first) along the direction.
    let cost = |k: usize| {
        let c = &v[k]["cost"];
        c["total"].as_f64().expect("total")
    };
    assert_eq!(v[1]["feasible"], v[0]["feasible"]);
    assert_eq!(v[2]["feasible"], v[0]["feasible"]);
    let fd = (cost(1) - cost(2)) / (2.0 * h);
    let along: f64 = g.iter().zip(&dir_v).map(|(a, b)| a * b).sum();
    assert!(
        (fd - along).abs() <= 1e-4 * fd.abs().max(1e-3),
        "{fd} vs {along}"
    );
    // Not with --path, and not under the spso2021 model.
    let o = agripath(&["evaluate", "--path", &file, "--gradient"]);
    assert!(!o.status.success());
    let spso = write(
        dir.path(),
        "s.json",
        &serde_json::json!([vec![150.0; 30]]).to_string(),
    );
    let o = agripath(&[
        "evaluate",
        "spso-christmas",
        "--vectors",
        &spso,
        "--gradient",
    ]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("s.json: vector 0: --gradient: the spso2021 model has no gradient"),
        "{}",
        stderr(&o)
    );
}

/// `evaluate` offers only what it uses: no optimizer's settings, no table, no progress bar
/// (before, its help listed `--particles`, `--iterations`, `--time-limit`, `--format` and
/// `--quiet`, and `--format table` printed JSON).
#[test]
fn evaluate_offers_only_the_options_it_uses() {
    let o = agripath(&["evaluate", "--help"]);
    assert!(o.status.success());
    let help = String::from_utf8_lossy(&o.stdout);
    for gone in [
        "--particles",
        "--iterations",
        "--time-limit",
        "--format",
        "--quiet",
    ] {
        assert!(!help.contains(gone), "{gone} in:\n{help}");
    }
    for kept in [
        "--vectors",
        "--path",
        "--gradient",
        "--set",
        "--control-points",
        "--sample-spacing",
    ] {
        assert!(help.contains(kept), "{kept} missing from:\n{help}");
    }
    let o = agripath(&["evaluate", "--particles", "5", "--vectors", "x.json"]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--particles"));
}

/// `scenario show` prints TOML by that name (`table`, its old name, still works).
#[test]
fn scenario_show_names_its_format_toml() {
    for f in ["toml", "table"] {
        let o = agripath(&["scenario", "show", "paper", "--format", f]);
        assert!(o.status.success(), "{f}");
        let text = String::from_utf8_lossy(&o.stdout);
        assert!(text.contains("[planner]"), "{f}: {text}");
    }
    let o = agripath(&["scenario", "show", "--help"]);
    assert!(String::from_utf8_lossy(&o.stdout).contains("toml"));
}
