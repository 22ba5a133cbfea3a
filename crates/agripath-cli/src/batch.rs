//! `agripath batch`: many plans from a JSON Lines file of jobs, one result line per job,
//! written as jobs finish; shards for job arrays; resumable.

use std::collections::HashSet;
use std::fs::OpenOptions;
use std::io::{BufRead, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use agripath::{Algorithm, Loaded, Planner};
use anyhow::{bail, Context, Result};
use rayon::prelude::*;
use serde::Deserialize;

/// `agripath batch JOBS.jsonl`.
#[derive(clap::Args)]
pub struct BatchArgs {
    /// One job per line: {"id": "...", "scenario": NAME_OR_PATH or an inline scenario object,
    /// "algorithm": "cgpso", "seed": 1, "set": ["planner.particles=50"]}.
    jobs: PathBuf,
    /// Results, one JSON object per line (default: standard output).
    #[arg(long, short)]
    output: Option<PathBuf>,
    /// Run only jobs i, i + n, i + 2n, ... (0-based): `--shard 3/10`.
    #[arg(long, value_name = "I/N")]
    shard: Option<String>,
    /// Skip the jobs whose results are already whole in the output file.
    #[arg(long, requires = "output")]
    resume: bool,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Job {
    id: String,
    scenario: serde_json::Value,
    #[serde(default)]
    algorithm: Option<String>,
    #[serde(default)]
    seed: Option<u64>,
    #[serde(default)]
    set: Vec<String>,
}

struct Ready {
    id: String,
    planner: Planner,
    job: agripath::Job,
}

fn parse_shard(s: &str) -> Result<(usize, usize)> {
    let (i, n) = s
        .split_once('/')
        .with_context(|| format!("--shard: `{s}` is not I/N"))?;
    let i: usize = i
        .trim()
        .parse()
        .with_context(|| format!("--shard: `{i}` is not a number"))?;
    let n: usize = n
        .trim()
        .parse()
        .with_context(|| format!("--shard: `{n}` is not a number"))?;
    if n == 0 || i >= n {
        bail!(
            "--shard: I must be below N and N at least 1 (0-based: 0/{n} .. {}/{n})",
            n.max(1) - 1
        );
    }
    Ok((i, n))
}

/// Reads and checks every job before any runs: a broken line stops the batch with its
/// number, and nothing is written.
fn read_jobs(path: &Path) -> Result<Vec<Ready>> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("{}: cannot read the jobs", path.display()))?;
    let base = path.parent();
    let mut seen = HashSet::new();
    let mut jobs = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let at = format!("{}:{}", path.display(), i + 1);
        if line.trim().is_empty() {
            continue;
        }
        let job: Job = serde_json::from_str(line).with_context(|| format!("{at}: not a job"))?;
        if !seen.insert(job.id.clone()) {
            bail!("{at}: job id `{}` appears twice", job.id);
        }
        let scenario: Loaded = match &job.scenario {
            serde_json::Value::String(name) => {
                let p = base.map_or_else(|| PathBuf::from(name), |b| b.join(name));
                let arg = if p.exists() {
                    p.display().to_string()
                } else {
                    name.clone()
                };
                agripath_scenario::resolve_sourced(&arg)
                    .with_context(|| format!("{at}: key `scenario`"))?
            }
            serde_json::Value::Object(_) => {
                let toml =
                    toml_of(&job.scenario).with_context(|| format!("{at}: key `scenario`"))?;
                let mut scenario =
                    agripath_scenario::parse_in(&toml, &format!("{at} (inline scenario)"), base)
                        .with_context(|| format!("{at}: key `scenario`"))?;
                scenario.source = Some(agripath_scenario::inline_source(&toml, &at));
                scenario
            }
            _ => bail!("{at}: key `scenario`: a name, a path or an inline scenario object"),
        };
        let mut scenario = agripath_scenario::apply_overrides(&scenario, &job.set)
            .with_context(|| format!("{at}: key `set`"))?;
        if let Some(source) = &mut scenario.source {
            source.overrides = job.set.clone();
        }
        let algorithm = match &job.algorithm {
            Some(a) => Algorithm::from_name(a)
                .with_context(|| format!("{at}: key `algorithm`: unknown algorithm `{a}`"))?,
            None => scenario.planner.algorithm,
        };
        let seed = job.seed.unwrap_or(scenario.planner.seed);
        scenario.planner.algorithm = algorithm;
        scenario.planner.seed = seed;
        let planner = Planner::new(scenario).map_err(|e| anyhow::anyhow!("{at}: {e}"))?;
        jobs.push(Ready {
            id: job.id,
            planner,
            job: agripath::Job::new(algorithm, seed),
        });
    }
    Ok(jobs)
}

/// An inline scenario object as TOML text, so that it is read and checked like a file.
fn toml_of(v: &serde_json::Value) -> Result<String> {
    let value: toml::Value = serde_json::from_value(v.clone()).context("not a scenario object")?;
    toml::to_string(&value).context("not expressible as a scenario")
}

/// Ids of the whole result lines already in `path`; a partial last line (a killed run) is
/// cut off so that appending starts on a fresh line.
fn finished(path: &Path) -> Result<HashSet<String>> {
    let mut done = HashSet::new();
    let Ok(file) = std::fs::File::open(path) else {
        return Ok(done);
    };
    let mut whole = 0u64;
    let mut reader = std::io::BufReader::new(file);
    let mut line = String::new();
    loop {
        line.clear();
        let n = reader
            .read_line(&mut line)
            .context("cannot read the results")?;
        if n == 0 {
            break;
        }
        let complete = line.ends_with('\n');
        match serde_json::from_str::<serde_json::Value>(line.trim_end()) {
            Ok(v) if complete => {
                if let Some(id) = v["job"].as_str() {
                    done.insert(id.to_string());
                }
                whole += n as u64;
            }
            _ => break,
        }
    }
    let file = OpenOptions::new()
        .write(true)
        .open(path)
        .context("cannot open the results")?;
    file.set_len(whole)
        .context("cannot cut a partial result line")?;
    Ok(done)
}

/// Runs the batch.
pub fn run(args: BatchArgs) -> Result<()> {
    let shard = args.shard.as_deref().map(parse_shard).transpose()?;
    if args.threads == Some(0) {
        bail!("--threads: must be at least 1");
    }
    let mut jobs = read_jobs(&args.jobs)?;
    if let Some((i, n)) = shard {
        jobs = jobs
            .into_iter()
            .enumerate()
            .filter(|(k, _)| k % n == i)
            .map(|(_, j)| j)
            .collect();
    }
    let done = match (&args.output, args.resume) {
        (Some(p), true) => finished(p)?,
        _ => HashSet::new(),
    };
    jobs.retain(|j| !done.contains(&j.id));
    let sink: Box<dyn Write + Send> = match &args.output {
        Some(p) => Box::new(
            OpenOptions::new()
                .create(true)
                .append(args.resume)
                .write(true)
                .truncate(!args.resume)
                .open(p)
                .with_context(|| format!("{}: cannot open the results", p.display()))?,
        ),
        None => Box::new(std::io::stdout()),
    };
    let sink = Mutex::new(sink);
    let total = jobs.len();
    let run_all = || {
        jobs.par_iter()
            .with_max_len(1)
            .try_for_each(|job| -> Result<()> {
                let outcome = job.planner.run(&job.job, &mut ());
                let mut v = serde_json::to_value(&outcome).context("cannot encode a result")?;
                v["job"] = serde_json::Value::String(job.id.clone());
                let mut line = serde_json::to_string(&v).context("cannot encode a result")?;
                line.push('\n');
                // One write per line, flushed at once: a killed batch leaves whole lines.
                let mut w = sink
                    .lock()
                    .map_err(|_| anyhow::anyhow!("result writer poisoned"))?;
                w.write_all(line.as_bytes())
                    .context("cannot write a result")?;
                w.flush().context("cannot write a result")
            })
    };
    match args.threads {
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .context("cannot start the worker threads")?
            .install(run_all)?,
        None => run_all()?,
    }
    eprintln!("batch: {total} jobs run, {} already done", done.len());
    Ok(())
}
