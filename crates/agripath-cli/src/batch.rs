//! `agripath batch`: many plans from a JSON Lines file of jobs, one result line per job,
//! written as jobs finish; shards for job arrays; resumable.
//!
//! The jobs file is streamed, never held: a first pass reads every line as a job (ids
//! unique) and loads and checks the scenario of each job of this shard that is still to
//! run, keeping only where its line lies; a second pass runs them, each worker reading its
//! job's line again, building its planner, planning and writing the result line. Memory is
//! bounded by the workers (and the scenarios they share), not by the number of jobs.

use std::collections::{HashMap, HashSet};
use std::fs::{File, OpenOptions};
use std::io::{BufRead, BufReader, Read, Write};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use agripath::{Algorithm, Loaded, Planner};
use agripath_scenario::{Input, Request, RequestError};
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
    /// Worker threads, 1 to 256 (default: all cores).
    #[arg(long, value_parser = crate::parse_threads)]
    threads: Option<usize>,
}

/// The longest line of a jobs file (an inline scenario included), bytes.
pub const MAX_JOB_LINE: usize = 16 << 20;
/// The longest result line read back by `--resume` (a large mission's plan), bytes.
const MAX_RESULT_LINE: usize = crate::MAX_RECORD_BYTES as usize;
/// The most distinct named scenarios (files, built-ins) kept loaded for the jobs sharing them.
const SCENARIO_CACHE: usize = 64;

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

thread_local! {
    /// The planner of the last job this worker ran, whose world the next job may share.
    static LAST: std::cell::RefCell<Option<Planner>> = const { std::cell::RefCell::new(None) };
}

/// Where a job's line lies in the jobs file.
#[derive(Clone, Copy)]
struct Line {
    number: usize,
    offset: u64,
    len: usize,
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

/// Reads one line of at most `max` bytes (without its newline) into `buf`; `Ok(None)` at
/// the end of the file.
fn next_line(
    r: &mut impl BufRead,
    buf: &mut Vec<u8>,
    max: usize,
    at: &str,
) -> Result<Option<usize>> {
    buf.clear();
    let n = r
        .take(max as u64 + 1)
        .read_until(b'\n', buf)
        .with_context(|| format!("{at}: cannot read"))?;
    if n == 0 {
        return Ok(None);
    }
    if buf.last() == Some(&b'\n') {
        buf.pop();
    } else if n > max {
        bail!("{at}: a line is longer than {max} bytes");
    }
    Ok(Some(n))
}

/// The jobs file, opened after checking that it is a plain file.
fn open_jobs(path: &Path) -> Result<File> {
    let shown = path.display();
    let meta = std::fs::metadata(path).with_context(|| format!("{shown}: cannot read the jobs"))?;
    if !meta.is_file() {
        bail!("{shown}: not a plain file (a folder, device or pipe cannot hold jobs)");
    }
    File::open(path).with_context(|| format!("{shown}: cannot read the jobs"))
}

/// A job id as 128 bits (two keyed hashes, fixed for this process): the index keeps these,
/// not the ids, so its memory is 40 bytes a job whatever the ids.
#[derive(Clone)]
struct IdHasher(std::hash::RandomState, std::hash::RandomState);

impl IdHasher {
    fn new() -> Self {
        Self(std::hash::RandomState::new(), std::hash::RandomState::new())
    }
    fn of(&self, id: &str) -> u128 {
        use std::hash::BuildHasher;
        (u128::from(self.0.hash_one(id)) << 64) | u128::from(self.1.hash_one(id))
    }
}

/// First pass: every line is read as a job, ids unique; returns each job's id and line.
fn index_jobs(path: &Path, ids: &IdHasher) -> Result<Vec<(u128, Line)>> {
    let mut r = BufReader::new(open_jobs(path)?);
    let (mut seen, mut out) = (HashSet::new(), Vec::new());
    let (mut buf, mut offset, mut number) = (Vec::new(), 0u64, 0usize);
    loop {
        number += 1;
        let at = format!("{}:{number}", path.display());
        let Some(n) = next_line(&mut r, &mut buf, MAX_JOB_LINE, &at)? else {
            break;
        };
        let line = Line {
            number,
            offset,
            len: buf.len(),
        };
        offset += n as u64;
        if buf.iter().all(u8::is_ascii_whitespace) {
            continue;
        }
        let job: Job = serde_json::from_slice(&buf).with_context(|| format!("{at}: not a job"))?;
        let id = ids.of(&job.id);
        if !seen.insert(id) {
            bail!("{at}: job id `{}` appears twice", job.id);
        }
        out.push((id, line));
    }
    Ok(out)
}

/// Named scenarios (files and built-ins) loaded once for every job that names them.
#[derive(Default)]
struct Scenarios {
    loaded: Mutex<HashMap<String, Arc<Loaded>>>,
}

impl Scenarios {
    fn get(&self, arg: &str) -> Result<Arc<Loaded>> {
        if let Some(l) = self.loaded.lock().ok().and_then(|m| m.get(arg).cloned()) {
            return Ok(l);
        }
        let l = Arc::new(agripath_scenario::resolve_sourced(arg)?);
        if let Ok(mut m) = self.loaded.lock() {
            if m.len() < SCENARIO_CACHE {
                m.insert(arg.to_string(), l.clone());
            }
        }
        Ok(l)
    }
}

/// The job on `line`: its scenario loaded with the job's overrides, and what to run.
fn load_job(
    path: &Path,
    file: &File,
    line: Line,
    scenarios: &Scenarios,
) -> Result<(String, Loaded, agripath::Job)> {
    use std::os::unix::fs::FileExt;
    let at = format!("{}:{}", path.display(), line.number);
    let mut buf = vec![0u8; line.len];
    file.read_exact_at(&mut buf, line.offset)
        .with_context(|| format!("{at}: cannot read the jobs"))?;
    let job: Job = serde_json::from_slice(&buf).with_context(|| format!("{at}: not a job"))?;
    let base = path.parent();
    let input = match &job.scenario {
        serde_json::Value::String(name) => {
            let p = base.map_or_else(|| PathBuf::from(name), |b| b.join(name));
            let arg = if p.exists() {
                p.display().to_string()
            } else {
                name.clone()
            };
            let shared = scenarios
                .get(&arg)
                .with_context(|| format!("{at}: key `scenario`"))?;
            Input::Loaded(Box::new(Loaded::clone(&shared)))
        }
        serde_json::Value::Object(_) => Input::Inline {
            toml: toml_of(&job.scenario).with_context(|| format!("{at}: key `scenario`"))?,
            name: format!("{at} (inline scenario)"),
            at: at.clone(),
            base: base.map(Path::to_path_buf),
        },
        _ => bail!("{at}: key `scenario`: a name, a path or an inline scenario object"),
    };
    let algorithm = match &job.algorithm {
        Some(a) => Some(
            Algorithm::from_name(a)
                .with_context(|| format!("{at}: key `algorithm`: unknown algorithm `{a}`"))?,
        ),
        None => None,
    };
    let request = Request {
        input,
        set: job.set.clone(),
        settings: Default::default(),
        algorithm,
        seed: job.seed,
    };
    let scenario = request.loaded().map_err(|e| match e {
        RequestError::Set(e) => anyhow::Error::new(e).context(format!("{at}: key `set`")),
        e => anyhow::Error::new(e).context(format!("{at}: key `scenario`")),
    })?;
    let (algorithm, seed) = (scenario.planner.algorithm, scenario.planner.seed);
    scenario
        .validate()
        .map_err(|e| anyhow::anyhow!("{at}: {e}"))?;
    Ok((job.id, scenario, agripath::Job::new(algorithm, seed)))
}

/// An inline scenario object as TOML text, so that it is read and checked like a file.
fn toml_of(v: &serde_json::Value) -> Result<String> {
    let value: toml::Value = serde_json::from_value(v.clone()).context("not a scenario object")?;
    toml::to_string(&value).context("not expressible as a scenario")
}

/// Ids of the whole result lines already in `path`, which must be a results file of these
/// jobs; a partial last line (a killed run) is cut off so that appending starts on a fresh
/// line. Anything else is refused and left as it is.
fn finished(path: &Path, ids: &HashSet<u128>, hasher: &IdHasher) -> Result<HashSet<u128>> {
    let mut done = HashSet::new();
    let shown = path.display();
    let file = match File::open(path) {
        Ok(f) => f,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(done),
        Err(e) => return Err(e).with_context(|| format!("{shown}: cannot read the results")),
    };
    if !file.metadata().map(|m| m.is_file()).unwrap_or(false) {
        bail!("{shown}: not a plain file; results go to a plain file");
    }
    let not_results = |n: usize| {
        anyhow::anyhow!(
            "{shown}:{n}: not a result line of these jobs; --resume appends only to a results file of this jobs file, so {shown} is left as it is (choose another -o)"
        )
    };
    let (mut whole, mut number) = (0u64, 0usize);
    let mut reader = BufReader::new(file);
    let mut buf = Vec::new();
    loop {
        number += 1;
        let at = format!("{shown}:{number}");
        let Some(n) = next_line(&mut reader, &mut buf, MAX_RESULT_LINE, &at)? else {
            break;
        };
        let complete = (n as u64) > buf.len() as u64;
        match serde_json::from_slice::<serde_json::Value>(&buf) {
            Ok(v) if complete => {
                // A result is a whole plan of one of these jobs: its `job`, and the plan's
                // `feasible` and `path` (a line of only `{"job": ...}` is not a result).
                let plan = v["feasible"].is_boolean() && v["path"].is_array();
                let id = v["job"]
                    .as_str()
                    .map(|id| hasher.of(id))
                    .filter(|id| plan && ids.contains(id))
                    .ok_or_else(|| not_results(number))?;
                if !done.insert(id) {
                    bail!(
                        "{shown}:{number}: a second result of job `{}`; --resume appends only to a results file with one line a job, so {shown} is left as it is (remove the repeated line or choose another -o)",
                        v["job"].as_str().unwrap_or_default()
                    );
                }
                whole += n as u64;
            }
            // A killed batch's last line: the start of a result object, cut off.
            _ if !complete && buf.starts_with(b"{\"") => break,
            _ => return Err(not_results(number)),
        }
    }
    let file = OpenOptions::new()
        .write(true)
        .open(path)
        .with_context(|| format!("{shown}: cannot open the results"))?;
    file.set_len(whole)
        .with_context(|| format!("{shown}: cannot cut a partial result line"))?;
    Ok(done)
}

/// Whether `a` and `b` name the same existing file.
fn same_file(a: &Path, b: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (std::fs::metadata(a), std::fs::metadata(b)) {
        (Ok(x), Ok(y)) => x.dev() == y.dev() && x.ino() == y.ino(),
        _ => false,
    }
}

/// Runs the batch.
pub fn run(args: BatchArgs) -> Result<()> {
    let shard = args.shard.as_deref().map(parse_shard).transpose()?;
    if let Some(out) = &args.output {
        // A pipe would block the resume's read (and a device or folder is no results file).
        crate::output::refuse_unplain(out).with_context(|| format!("-o {}", out.display()))?;
        if same_file(out, &args.jobs) {
            bail!(
                "-o {}: that is the jobs file; results go to another file",
                out.display()
            );
        }
    }
    let hasher = IdHasher::new();
    let all = index_jobs(&args.jobs, &hasher)?;
    let ids: HashSet<u128> = all.iter().map(|(id, _)| *id).collect();
    let done = match (&args.output, args.resume) {
        (Some(p), true) => finished(p, &ids, &hasher)?,
        _ => HashSet::new(),
    };
    let in_shard: Vec<&(u128, Line)> = all
        .iter()
        .enumerate()
        .filter(|(k, _)| shard.is_none_or(|(i, n)| k % n == i))
        .map(|(_, job)| job)
        .collect();
    let elsewhere = all.len() - in_shard.len();
    let mine: Vec<Line> = in_shard
        .iter()
        .filter(|(id, _)| !done.contains(id))
        .map(|(_, line)| *line)
        .collect();
    let already = in_shard.len() - mine.len();
    drop(in_shard);
    drop(ids);
    drop(all);
    // Every job to run is loaded and checked before any runs: a broken one stops the batch
    // with its file, line and key, and nothing is written.
    let scenarios = Scenarios::default();
    let file = open_jobs(&args.jobs)?;
    for line in &mine {
        load_job(&args.jobs, &file, *line, &scenarios)?;
    }
    // The workers start before the results file is opened: a pool that cannot start
    // leaves no file behind.
    let pool = match args.threads {
        Some(n) => Some(
            rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .context("cannot start the worker threads")?,
        ),
        None => None,
    };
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
    let total = mine.len();
    let run_all = || {
        mine.par_iter()
            .with_max_len(1)
            .try_for_each(|line| -> Result<()> {
                let (id, scenario, job) = load_job(&args.jobs, &file, *line, &scenarios)?;
                // Consecutive jobs over the same field share the world this worker built.
                let planner = LAST
                    .with_borrow(|last| match last {
                        Some(prev) => Planner::new_sharing(scenario, prev),
                        None => Planner::new(scenario),
                    })
                    .map_err(|e| anyhow::anyhow!("{}:{}: {e}", args.jobs.display(), line.number))?;
                let outcome = planner.run(&job, &mut ());
                let mut v = serde_json::to_value(&outcome).context("cannot encode a result")?;
                v["job"] = serde_json::Value::String(id);
                let mut out = serde_json::to_string(&v).context("cannot encode a result")?;
                out.push('\n');
                // One write per line, flushed at once: a killed batch leaves whole lines.
                let mut w = sink
                    .lock()
                    .map_err(|_| anyhow::anyhow!("result writer poisoned"))?;
                w.write_all(out.as_bytes())
                    .context("cannot write a result")?;
                w.flush().context("cannot write a result")?;
                drop(w);
                LAST.set(Some(planner));
                Ok(())
            })
    };
    match pool {
        Some(pool) => pool.install(run_all)?,
        None => run_all()?,
    }
    eprintln!("batch: {total} jobs run, {already} already done, {elsewhere} in other shards");
    Ok(())
}
