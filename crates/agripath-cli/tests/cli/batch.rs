//! `agripath batch`: shards, resume, broken job files.

use serde_json::Value;

use crate::common::*;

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
fn one_batch_runs_a_leg_a_mission_and_the_spso2021_model() {
    let dir = tempfile::tempdir().expect("temp dir");
    let small = r#"["planner.particles=10", "planner.iterations=5"]"#;
    let jobs = format!(
        "{{\"id\": \"leg\", \"scenario\": \"paper\", \"set\": {small}}}\n\
         {{\"id\": \"tour\", \"scenario\": \"inspection\", \"set\": {small}}}\n\
         {{\"id\": \"spso\", \"scenario\": \"spso-christmas\", \"algorithm\": \"pso\", \"set\": {small}}}\n"
    );
    std::fs::write(dir.path().join("jobs.jsonl"), jobs).expect("write");
    let o = cmd("batch")
        .arg(dir.path().join("jobs.jsonl"))
        .args(["--threads", "2"])
        .ok();
    let lines: Vec<Value> = stdout(&o)
        .lines()
        .map(|l| serde_json::from_str(l).expect("one JSON object a line"))
        .collect();
    assert_eq!(lines.len(), 3, "{}", stdout(&o));
    let by = |id: &str| {
        lines
            .iter()
            .find(|v| v["job"] == id)
            .unwrap_or_else(|| panic!("no result for {id}"))
    };
    assert_eq!(by("leg")["scenario"], "paper");
    assert!(by("leg")["mission"].is_null());
    let tour = by("tour");
    assert_eq!(tour["scenario"], "inspection");
    assert!(tour["mission"]["order"].is_array() && tour["legs"].is_array());
    let spso = by("spso");
    assert_eq!(
        (&spso["scenario"], &spso["algorithm"]),
        (&"spso-christmas".into(), &"pso".into())
    );
    assert!(spso["cost"]["total"].as_f64().is_some_and(|c| c > 0.0));
    for v in &lines {
        assert_eq!(v["source"]["kind"], "builtin", "{}", v["job"]);
    }
}

#[test]
fn batch_never_overwrites_what_is_not_its_results() {
    let dir = tempfile::tempdir().expect("temp dir");
    let small = r#"["planner.particles=6", "planner.iterations=2"]"#;
    let jobs = format!(
        "{{\"id\": \"a\", \"scenario\": \"paper\", \"set\": {small}}}\n{{\"id\": \"b\", \"scenario\": \"paper\", \"seed\": 2, \"set\": {small}}}\n"
    );
    let jobs_file = write(dir.path(), "jobs.jsonl", &jobs);
    let run = |args: &[&str]| cmd("batch").args(args).current_dir(dir.path()).output();
    // The jobs file itself, by any name.
    for o in ["jobs.jsonl", "./jobs.jsonl", jobs_file.as_str()] {
        for resume in [false, true] {
            let mut args = vec!["jobs.jsonl", "-o", o];
            if resume {
                args.push("--resume");
            }
            let out = run(&args);
            assert!(!out.status.success(), "-o {o}");
            assert!(stderr(&out).contains("jobs file"), "{}", stderr(&out));
            assert_eq!(std::fs::read_to_string(&jobs_file).expect("jobs"), jobs);
        }
    }
    // An unrelated file is never cut or appended to by --resume.
    let notes = "my notes\nthe second line, no newline at the end";
    write(dir.path(), "notes.txt", notes);
    let out = run(&["jobs.jsonl", "-o", "notes.txt", "--resume"]);
    assert!(!out.status.success());
    let err = stderr(&out);
    assert!(
        err.contains("notes.txt:1") && err.contains("not a result line"),
        "{err}"
    );
    assert_eq!(
        std::fs::read_to_string(dir.path().join("notes.txt")).expect("notes"),
        notes
    );
    // Nor is a results file of other jobs.
    let other = "{\"job\": \"zz\", \"cost\": {}}\n";
    write(dir.path(), "other.jsonl", other);
    let out = run(&["jobs.jsonl", "-o", "other.jsonl", "--resume"]);
    assert!(!out.status.success(), "{}", stderr(&out));
    assert_eq!(
        std::fs::read_to_string(dir.path().join("other.jsonl")).expect("kept"),
        other
    );
    // Its own results are resumed.
    assert!(run(&["jobs.jsonl", "-o", "r.jsonl"]).status.success());
    let out = run(&["jobs.jsonl", "-o", "r.jsonl", "--resume"]);
    assert!(
        stderr(&out).contains("0 jobs run, 2 already done"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn a_shard_loads_only_its_own_jobs() {
    let dir = tempfile::tempdir().expect("temp dir");
    let small = r#"["planner.particles=6", "planner.iterations=2"]"#;
    // Job 1 (shard 1 of 2) names a scenario that is not there.
    let jobs = format!(
        "{{\"id\": \"a\", \"scenario\": \"paper\", \"set\": {small}}}\n{{\"id\": \"b\", \"scenario\": \"missing.toml\"}}\n{{\"id\": \"c\", \"scenario\": \"paper\", \"seed\": 3, \"set\": {small}}}\n"
    );
    write(dir.path(), "jobs.jsonl", &jobs);
    let o = cmd("batch")
        .args(["jobs.jsonl", "--shard", "0/2"])
        .current_dir(dir.path())
        .ok();
    assert_eq!(stdout(&o).lines().count(), 2);
    assert!(
        stderr(&o).contains("2 jobs run, 0 already done, 1 in other shards"),
        "{}",
        stderr(&o)
    );
    let err = cmd("batch")
        .args(["jobs.jsonl", "--shard", "1/2", "-o", "r.jsonl"])
        .current_dir(dir.path())
        .fails();
    assert!(
        err.contains("jobs.jsonl:2") && err.contains("missing.toml"),
        "{err}"
    );
    assert!(!dir.path().join("r.jsonl").exists());
    // A line that is no job at all stops every shard: ids must be unique across the file.
    write(dir.path(), "bad.jsonl", &format!("{jobs}not json\n"));
    let err = cmd("batch")
        .args(["bad.jsonl", "--shard", "0/2"])
        .current_dir(dir.path())
        .fails();
    assert!(err.contains("bad.jsonl:4"), "{err}");
}

/// The research baselines, `auto` and CGPSO's second reading run from a jobs file as from
/// `plan`, within their budgets.
#[test]
fn batch_runs_every_algorithm() {
    let dir = tempfile::tempdir().expect("temp dir");
    let algos = ["jade", "lshade", "cmaes", "auto", "cgpso"];
    let jobs: String = algos
        .iter()
        .enumerate()
        .map(|(i, algo)| {
            let target = if *algo == "cgpso" { ", \"planner.mutation_target=each-particle\"" } else { "" };
            format!(
                "{{\"id\": \"{algo}\", \"scenario\": \"paper\", \"algorithm\": \"{algo}\", \"seed\": {i}, \"set\": [\"planner.particles=20\", \"planner.iterations=10\"{target}]}}\n"
            )
        })
        .collect();
    let jobs_file = write(dir.path(), "jobs.jsonl", &jobs);
    let out = dir.path().join("out.jsonl");
    let o = agripath(&["batch", &jobs_file, "-o", out.to_str().expect("utf-8")]);
    assert!(o.status.success(), "{}", stderr(&o));
    let all = results(&out);
    assert_eq!(all.len(), algos.len());
    for (algo, line) in &all {
        let v: Value = serde_json::from_str(line).expect("JSON");
        let plan = &v;
        assert_eq!(plan["algorithm"], algo.as_str(), "{line}");
        let evals = plan["evaluations"].as_u64().expect("evaluations");
        // 20 particles x (10 + 1) for the budget-driven ones and auto, 20 + 10 x 40 for
        // CGPSO's each-particle reading.
        let most = if algo == "cgpso" { 420 } else { 220 };
        assert!(evals <= most && evals > 20, "{algo}: {evals}");
    }
}
