//! `agripath compare`: the comparison contract, thread independence, refusals.

use crate::common::*;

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
