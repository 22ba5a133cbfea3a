//! Files written whole or not at all: each goes to a temporary name in the target folder
//! and is renamed into place only after every file was written.

use std::fmt::Write as _;
use std::fs;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use agripath::compare::Comparison;
use agripath::Plan;
use anyhow::{Context, Result};

/// Creates the output folder (and parents) if needed.
pub fn prepare_dir(dir: &Path) -> Result<()> {
    fs::create_dir_all(dir).with_context(|| format!("{}: cannot create the folder", dir.display()))
}

/// Writes every `(name, contents)` into `dir`; on any failure none of them is left.
pub fn write_all(dir: &Path, files: &[(&str, String)]) -> Result<()> {
    let bytes: Vec<(&str, &[u8])> = files.iter().map(|(n, c)| (*n, c.as_bytes())).collect();
    write_all_bytes(dir, &bytes)
}

/// [`write_all`] for bytes.
pub fn write_all_bytes(dir: &Path, files: &[(&str, &[u8])]) -> Result<()> {
    let mut temps: Vec<(PathBuf, PathBuf)> = Vec::new();
    let result = (|| -> Result<()> {
        for (name, contents) in files {
            let target = dir.join(name);
            let temp = dir.join(format!(".{name}.partial"));
            temps.push((temp.clone(), target));
            let mut f = fs::File::create(&temp)
                .with_context(|| format!("{}: cannot create", temp.display()))?;
            f.write_all(contents)
                .and_then(|_| f.sync_all())
                .with_context(|| format!("{}: cannot write", temp.display()))?;
        }
        for (temp, target) in &temps {
            fs::rename(temp, target)
                .with_context(|| format!("{}: cannot move into place", target.display()))?;
        }
        Ok(())
    })();
    if result.is_err() {
        for (temp, _) in &temps {
            let _ = fs::remove_file(temp);
        }
    }
    result
}

/// Writes one file whole: to a temporary name beside it, then renamed into place.
pub fn write_file(path: &Path, contents: &str) -> Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path
        .file_name()
        .and_then(|n| n.to_str())
        .with_context(|| format!("{}: not a file name", path.display()))?;
    prepare_dir(&dir)?;
    write_all(&dir, &[(name, contents.to_string())])
}

/// The sampled path as CSV: index, distance along, x, y, z.
pub fn path_csv(plan: &Plan) -> String {
    let mut s = String::from("index,along_m,x_m,y_m,z_m\n");
    let mut along = 0.0;
    let mut prev = plan.path.first().copied();
    for (i, p) in plan.path.iter().enumerate() {
        if let Some(q) = prev {
            along += ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt();
        }
        prev = Some(*p);
        let _ = writeln!(s, "{i},{along:.3},{:.3},{:.3},{:.3}", p[0], p[1], p[2]);
    }
    s
}

/// Best cost after each iteration as CSV.
pub fn history_csv(plan: &Plan) -> String {
    let mut s = String::from("iteration,best_cost\n");
    for (i, c) in plan.history.iter().enumerate() {
        let _ = writeln!(s, "{},{c}", i + 1);
    }
    s
}

/// One line per run: the run's figures.
pub fn runs_csv(c: &Comparison) -> String {
    let mut s = String::from(
        "algorithm,run,seed,best_cost,length_m,feasible,converged_iteration,converge_evaluations,converge_time_s,time_s,evaluations,iterations\n",
    );
    for r in &c.records {
        let _ = writeln!(
            s,
            "{},{},{},{},{:.3},{},{},{},{:.6},{:.6},{},{}",
            r.algorithm,
            r.run,
            r.seed,
            r.best_cost,
            r.length_m,
            r.feasible,
            r.converged_iteration,
            r.converge_evaluations,
            r.converge_time_s,
            r.time_s,
            r.evaluations,
            r.iterations
        );
    }
    s
}

/// One line per iteration of every run: the convergence histories.
pub fn histories_csv(c: &Comparison) -> String {
    let mut s = String::from("algorithm,run,seed,iteration,evaluations,best_cost\n");
    for r in &c.records {
        for (i, (cost, evals)) in r.history.iter().zip(&r.evaluations_at).enumerate() {
            let _ = writeln!(
                s,
                "{},{},{},{},{evals},{cost}",
                r.algorithm,
                r.run,
                r.seed,
                i + 1
            );
        }
    }
    s
}
