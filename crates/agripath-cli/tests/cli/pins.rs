//! Pins plans and comparisons by a digest of their path and cost: a refactor must not change a result.

use serde_json::Value;

use crate::common::cmd;

/// FNV-1a over the bits of every number of the path and cost, and feasibility.
fn digest(v: &Value) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |x: u64| {
        for b in x.to_le_bytes() {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    };
    for p in v["path"].as_array().expect("path") {
        for c in p.as_array().expect("point") {
            eat(c.as_f64().expect("number").to_bits());
        }
    }
    for k in [
        "total",
        "length",
        "collision",
        "threat",
        "elevation",
        "penalty",
    ] {
        eat(v["cost"][k].as_f64().expect("cost term").to_bits());
    }
    eat(u64::from(v["feasible"].as_bool().expect("feasible")));
    format!("{h:016x}")
}

fn plan(args: &[&str]) -> Value {
    cmd("plan").arg("--quiet").args(args).json()
}

#[test]
fn plans_are_pinned() {
    let cases: &[(&str, &[&str], [&str; 3])] = &[
        (
            "paper",
            &["--particles", "30", "--iterations", "20", "--algo", "pso"],
            ["f2f4ad33f22405e4", "ec9a60583563b65d", "575b6cb1a953d09e"],
        ),
        (
            "paper",
            &[],
            ["0099ab36ee803fa9", "f2dacca2beabe454", "2c6dbf01197a5c91"],
        ),
        (
            "inspection",
            &["--particles", "10", "--iterations", "5"],
            ["004d513e150f0e98", "004d513e150f0e98", "004d513e150f0e98"],
        ),
        (
            "inspection",
            &[
                "--particles",
                "10",
                "--iterations",
                "5",
                "--set",
                "mission.warm_start=false",
            ],
            ["419072e627c7ac9c", "dba68f221a2f015e", "78ecda98eef36a51"],
        ),
        (
            "spso-christmas",
            &["--particles", "40", "--iterations", "20"],
            ["ce566f4891369bfa", "0dda349ad561904c", "48a555e7f91d5aac"],
        ),
        (
            "spso-christmas",
            &["--particles", "40", "--iterations", "20", "--algo", "cgpso"],
            ["a445a3bf2db8fa7d", "158e72808dd750dd", "5ff2e3211abbff55"],
        ),
        (
            "paper",
            &["--particles", "20", "--iterations", "20", "--algo", "auto"],
            ["dd0112de01369a70", "dd0112de01369a70", "dd0112de01369a70"],
        ),
        (
            "spso-christmas",
            &["--particles", "40", "--iterations", "20", "--algo", "auto"],
            ["d506ee237de0145c", "d506ee237de0145c", "d506ee237de0145c"],
        ),
        (
            concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/../../scenarios/hard-field.toml"
            ),
            &[
                "--particles",
                "20",
                "--iterations",
                "20",
                "--set",
                "uav.max_alt_m=450",
            ],
            ["9879ae7505362c03", "9879ae7505362c03", "9879ae7505362c03"],
        ),
    ];
    let mut got = Vec::new();
    for (name, args, want) in cases {
        for (k, seed) in ["1", "2", "3"].iter().enumerate() {
            let mut all = vec![*name, "--seed", seed];
            all.extend_from_slice(args);
            let d = digest(&plan(&all));
            got.push(format!("{name} {args:?} seed {seed}: {d}"));
            if d != want[k] {
                got.push("  ^ differs".into());
            }
        }
    }
    let text = got.join("\n");
    assert!(!text.contains("differs"), "{text}");
}

/// FNV-1a over every number in the cost, length and feasibility statistics of a comparison.
fn compare_digest(v: &Value) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |x: f64| {
        for b in x.to_bits().to_le_bytes() {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    };
    for name in v["order"].as_array().expect("order") {
        let a = &v["algorithms"][name.as_str().expect("name")];
        for part in ["cost", "length_m"] {
            for k in ["mean", "std", "best", "worst", "median"] {
                eat(a[part][k].as_f64().expect("statistic"));
            }
        }
        eat(a["feasible_rate"].as_f64().expect("rate"));
        eat(a["versus_baseline"]["p"].as_f64().unwrap_or(-1.0));
    }
    eat(v["reference"]["cost"]["total"].as_f64().unwrap_or(-1.0));
    format!("{h:016x}")
}

#[test]
fn comparisons_are_pinned() {
    let cases: &[(&str, &[&str], &str)] = &[
        (
            "paper",
            &["--particles", "20", "--budget", "620", "--runs", "3"],
            "9c319c86e217c424",
        ),
        (
            "spso-christmas",
            &["--particles", "20", "--budget", "620", "--runs", "3"],
            "1480098a2b608742",
        ),
        (
            "inspection",
            &["--particles", "10", "--budget", "60", "--runs", "2"],
            "d41a719006156018",
        ),
    ];
    let mut got = Vec::new();
    for (name, args, want) in cases {
        let v = cmd("compare")
            .args([name, "--quiet", "--algos", "pso,cgpso,spso,de"])
            .args(*args)
            .json();
        let d = compare_digest(&v);
        got.push(format!("{name} {args:?}: {d}"));
        if d != *want {
            got.push("  ^ differs".into());
        }
    }
    let text = got.join("\n");
    assert!(!text.contains("differs"), "{text}");
}
