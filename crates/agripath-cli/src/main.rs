//! The `agripath` command line: plan paths, inspect scenarios.
//!
//! Standard output carries the result (a table, or one JSON object with `--format json`);
//! messages and the progress bar go to standard error. Files are written whole or not at all.

mod batch;
mod evaluate;
mod export;
mod figures;
mod new;
mod output;
mod table;
mod view;

use std::path::PathBuf;
use std::process::ExitCode;

/// Largest plan, comparison or results file read, bytes (`evaluate` reads less: [`evaluate`]'s own bound).
pub const MAX_RECORD_BYTES: u64 = 256 << 20;

use agripath::{Algorithm, Job, Planner};
use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};

/// Plans safe, short, flyable 3D inspection paths for agricultural UAVs (PSO and CGPSO).
#[derive(Parser)]
#[command(name = "agripath", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Plan a path for a scenario and report it.
    Plan(PlanArgs),
    /// Run several algorithms many times at equal budgets and compare them statistically
    /// (on a mission, every run plans the whole mission).
    Compare(CompareArgs),
    /// Write an interactive 3D view (one self-contained HTML file) of a plan or a comparison.
    View(view::ViewArgs),
    /// Run many plans from a JSON Lines file of jobs (shardable, resumable).
    Batch(batch::BatchArgs),
    /// Write a plan as a file for a ground station (QGroundControl, Mission Planner)
    /// or a map.
    Export(export::ExportArgs),
    /// Score given decision vectors (control points) with the scenario's cost model, every
    /// term reported: for checking another implementation against this one.
    Evaluate(evaluate::EvaluateArgs),
    /// Inspect scenarios.
    #[command(subcommand)]
    Scenario(ScenarioCommand),
}

#[derive(Subcommand)]
enum ScenarioCommand {
    /// List the built-in scenarios.
    List,
    /// Print a built-in scenario as a TOML file that loads back to the same scenario, or
    /// any scenario with every default filled in as JSON (`--format json`).
    Show {
        /// Built-in scenario name (or, with `--format json`, a scenario file).
        #[arg(default_value = "paper")]
        name: String,
        /// `toml` prints the built-in's TOML text (`table` is read as `toml`); `json` the
        /// resolved scenario.
        #[arg(long, value_enum, default_value = "toml")]
        format: ShowFormat,
        /// Write the built-in's TOML (`NAME.toml`) and the files it names (elevation model,
        /// radar scans) into this folder instead, ready to edit and plan.
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
    },
    /// Write a complete, commented scenario for a field file: `new coverage --field
    /// FIELD.geojson` (GeoJSON, KML, Shapefile or ISOXML), home and space from the
    /// field's extent, heights from `--ground-m`, a spraying multirotor's values to check.
    New {
        /// The kind of mission: `coverage`.
        #[arg(value_enum)]
        kind: NewKind,
        /// The field's outline file (longitude and latitude).
        #[arg(long)]
        field: PathBuf,
        /// The field's ground altitude, metres AMSL (-500 to 9000; the scenario's flat
        /// ground and home altitude: give the true one, or a DEM, before exporting AMSL).
        #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
        ground_m: f64,
        /// Write the scenario to this file (refused if it exists) instead of printing it.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Validate a scenario file (or built-in name) and summarise it.
    Check {
        /// Scenario file or built-in name.
        scenario: String,
    },
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Format {
    Table,
    Json,
}

/// The missions `scenario new` writes.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum NewKind {
    /// Coverage of a field (`--field`).
    Coverage,
}

/// What `scenario show` prints.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum ShowFormat {
    /// The built-in's TOML text.
    #[value(alias = "table")]
    Toml,
    /// The resolved scenario, every default filled in.
    Json,
}

/// Which scenario, and the overrides shared by `plan` and `compare`.
#[derive(clap::Args)]
struct ScenarioArgs {
    #[command(flatten)]
    model: ModelArgs,
    /// Swarm (or population) size.
    #[arg(long)]
    particles: Option<usize>,
    /// Iterations.
    #[arg(long)]
    iterations: Option<usize>,
    /// Wall-clock limit of each run, seconds: no iteration starts after it and the best
    /// plan found so far is returned, with termination `time_limit`.
    #[arg(long, value_name = "SECONDS")]
    time_limit: Option<f64>,
    /// Worker threads, 1 to 256 (default: all cores). Results do not depend on it.
    #[arg(long, value_parser = parse_threads)]
    threads: Option<usize>,
    /// Output on standard output.
    #[arg(long, value_enum, default_value = "table")]
    format: Format,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
}

/// Which scenario and the model's own settings: what `evaluate` scores under (no run of
/// an optimizer, so none of its settings).
#[derive(clap::Args)]
struct ModelArgs {
    /// Scenario file or built-in name; the built-in `paper` scenario if omitted.
    scenario: Option<String>,
    /// Free control points between start and goal.
    #[arg(long)]
    control_points: Option<usize>,
    /// Largest spacing of path samples, metres.
    #[arg(long)]
    sample_spacing: Option<f64>,
    /// Set any scenario key, e.g. `--set planner.c1=2.0 --set uav.min_agl_m=60`
    /// (repeatable; values are TOML). The Table 1 parameters are `planner.w_max`, `w_min`,
    /// `w0`, `velocity_limit`, `c1`, `c2`, `alpha`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
}

/// `--algo`'s help, from the algorithm list.
fn algo_help() -> String {
    format!(
        "The algorithm: {} (default: the scenario's; `auto` where it names none)",
        Algorithm::names()
    )
}

/// `--algos`'s help, from the algorithm list.
fn algos_help() -> String {
    format!(
        "Algorithms to compare, comma-separated, of {}",
        Algorithm::names()
    )
}

#[derive(clap::Args)]
struct PlanArgs {
    #[command(flatten)]
    common: ScenarioArgs,
    #[arg(long, help = algo_help())]
    algo: Option<String>,
    /// Seed of all randomness, 0 to 2^64 - 1 (default: the scenario's).
    #[arg(long, value_parser = parse_seed, allow_negative_numbers = true)]
    seed: Option<u64>,
    /// Also write plan.json, path.csv and history.csv, the figures (docs/figures.md) and
    /// view.html (the 3D viewer) into this folder.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Also export the plan: qgc-plan, wpl, kml, geojson or csv (needs a `[geo]` table).
    #[arg(long, value_enum, requires = "export_file")]
    export: Option<export::Format>,
    /// The file the export goes to.
    #[arg(long)]
    export_file: Option<PathBuf>,
    #[command(flatten)]
    file: export::FileArgs,
}

#[derive(clap::Args)]
struct CompareArgs {
    #[command(flatten)]
    common: ScenarioArgs,
    #[arg(long, default_value = "pso,cgpso", value_delimiter = ',', help = algos_help())]
    algos: Vec<String>,
    /// Runs per algorithm.
    #[arg(long, default_value_t = 30)]
    runs: usize,
    /// Seed of run 0; run i uses seed + i, the same for every algorithm (default: the
    /// scenario's seed); 0 to 2^64 - 1.
    #[arg(long, value_parser = parse_seed, allow_negative_numbers = true)]
    seed: Option<u64>,
    /// Evaluations per run, the same for every algorithm (default: particles x (iterations
    /// + 1), what PSO uses at the scenario's settings); per leg on a mission scenario.
    #[arg(long)]
    budget: Option<u64>,
    /// The algorithm the others are tested against.
    #[arg(long, default_value = "pso")]
    baseline: String,
    /// Also write summary.json, runs.csv and histories.csv into this folder.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Skip the deterministic grid reference plan.
    #[arg(long)]
    no_reference: bool,
    /// Horizontal cell of the grid reference lattice, metres.
    #[arg(long, default_value_t = 250.0)]
    reference_cell: f64,
    /// Vertical level spacing of the grid reference lattice, metres.
    #[arg(long, default_value_t = 100.0)]
    reference_level: f64,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    output::clean_up_on_signals();
    let result = match cli.command {
        Command::Plan(args) => plan(args),
        Command::Compare(args) => compare(args),
        Command::Export(args) => export::run(args),
        Command::Batch(args) => batch::run(args),
        Command::View(args) => view::run(args),
        Command::Evaluate(args) => evaluate::evaluate(args),
        Command::Scenario(c) => scenario(c),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", chain(&e));
            ExitCode::FAILURE
        }
    }
}

/// An error and its causes on one line, `: ` between them, each cause left out where the
/// text before it already says it (an error that quotes its cause is not followed by it
/// again, "(os error 2): ... (os error 2)").
fn chain(e: &anyhow::Error) -> String {
    let mut out = String::new();
    for cause in e.chain() {
        let text = cause.to_string();
        if out.contains(&text) {
            continue;
        }
        if !out.is_empty() {
            out.push_str(": ");
        }
        out.push_str(&text);
    }
    out
}

fn load(arg: &str) -> Result<agripath::Loaded> {
    Ok(agripath_scenario::resolve(arg)?)
}

fn parse_algorithm(flag: &str, name: &str) -> Result<Algorithm> {
    Algorithm::from_name(name.trim()).with_context(|| {
        format!(
            "{flag}: unknown algorithm `{name}` (known: {})",
            Algorithm::ALL.map(Algorithm::name).join(", ")
        )
    })
}

/// The planner for the scenario named on the command line with its overrides (`--set`,
/// then the flags that stand for keys, then `edit`); it records where the scenario came
/// from and those overrides, so that a saved plan can be exported alone.
fn planner_from(args: &ScenarioArgs, run: Run) -> Result<Planner> {
    model_planner(
        &args.model,
        args.particles,
        args.iterations,
        args.time_limit,
        run,
    )
}

/// The planner of `model`'s scenario with the run's settings (none for `evaluate`).
fn model_planner(
    model: &ModelArgs,
    particles: Option<usize>,
    iterations: Option<usize>,
    time_limit_s: Option<f64>,
    run: Run,
) -> Result<Planner> {
    let request = agripath_scenario::Request {
        input: agripath_scenario::Input::Named(
            model.scenario.as_deref().unwrap_or("paper").to_string(),
        ),
        set: model.set.clone(),
        settings: agripath_scenario::Settings {
            particles,
            iterations,
            control_points: model.control_points,
            sample_spacing_m: model.sample_spacing,
            time_limit_s,
        },
        algorithm: run.algorithm,
        seed: run.seed,
    };
    Ok(request.planner()?)
}

/// The algorithm and seed a command asks for instead of the scenario's.
#[derive(Debug, Clone, Copy, Default)]
struct Run {
    algorithm: Option<Algorithm>,
    seed: Option<u64>,
}

/// A progress bar on standard error (drawn only on a terminal), or none with `--quiet`.
fn progress_bar(quiet: bool, len: u64, template: &str) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    let b = ProgressBar::new(len);
    b.set_style(
        ProgressStyle::with_template(template)
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    b
}

/// `--threads`: a whole number from 1 to [`agripath::MAX_THREADS`].
pub fn parse_threads(s: &str) -> Result<usize, String> {
    let n: i128 = s
        .trim()
        .parse()
        .map_err(|_| format!("`{s}` is not a whole number of threads"))?;
    let cores = std::thread::available_parallelism().map_or(1, usize::from);
    if (1..=agripath::MAX_THREADS as i128).contains(&n) {
        Ok(n as usize)
    } else {
        Err(format!(
            "must be between 1 and {} (this machine has {cores} cores), got {}",
            agripath::MAX_THREADS,
            if s.len() > 24 { "a longer number" } else { s }
        ))
    }
}

/// `--seed`: a whole number from 0 to 2^64 - 1.
fn parse_seed(s: &str) -> Result<u64, String> {
    s.trim().parse::<u64>().map_err(|_| {
        format!(
            "must be a whole number from 0 to {}, got `{}`",
            u64::MAX,
            s.chars().take(24).collect::<String>()
        )
    })
}

/// Runs `f` on a pool of `threads` workers, or on the default pool.
fn with_threads<T: Send>(threads: Option<usize>, f: impl FnOnce() -> T + Send) -> Result<T> {
    Ok(match threads {
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .context("cannot start the worker threads")?
            .install(f),
        None => f(),
    })
}

fn plan(args: PlanArgs) -> Result<()> {
    let algorithm = match &args.algo {
        Some(a) => Some(parse_algorithm("--algo", a)?),
        None => None,
    };
    let run = Run {
        algorithm,
        seed: args.seed,
    };
    let planner = planner_from(&args.common, run)?;
    let sc = planner.scenario();
    if !args.common.quiet {
        for (i, o) in sc.data.field_outlines.iter().enumerate() {
            for note in o.iter().flat_map(|o| o.notes.iter()) {
                eprintln!("note: fields[{i}].file: {note}");
            }
        }
    }
    if let Some(format) = args.export {
        // Refuse before planning (and before any folder is made) what cannot be exported.
        agripath_export::check_exportable(sc).context("--export")?;
        agripath_export::check_options(&args.file.options(format, sc.mission.cruise_speed_mps))
            .context("--export")?;
    }
    // Lock the folders written before planning: a folder in use is refused at once.
    let mut out = output::Outputs::new();
    if let Some(dir) = &args.out {
        out.reserve(dir)?;
    }
    if let Some(file) = &args.export_file {
        out.reserve(&output::split(file)?.0)?;
    }

    let bar = progress_bar(
        args.common.quiet,
        sc.planner.iterations as u64,
        "{spinner} {prefix} [{bar:30}] {pos}/{len} it  best {msg}  {elapsed}",
    );
    bar.set_prefix(sc.planner.algorithm.name());
    let mut observer = |s: &agripath::optim::IterationState| {
        bar.set_position(s.iteration as u64);
        bar.set_message(format!("{:.5}", s.best_cost));
    };
    let job = Job::of(sc);
    let outcome = with_threads(args.common.threads, || planner.run(&job, &mut observer))?;
    bar.finish_and_clear();
    let plan = outcome.plan();

    // Render the export first: a refused export (infeasible plan, too many waypoints) must
    // leave no figure, page or file of this run behind.
    let exported = match args.export {
        Some(format) => Some(export::Flights::of(&planner, &outcome, format, &args.file)?),
        None => None,
    };
    if let (Some(dir), Some(_)) = (&args.out, planner.problem()) {
        figures::plan(&mut out, dir, &planner, plan, outcome.mission())?;
        let shown = [view::Shown {
            name: plan.algorithm.to_string(),
            summary: view::summary(plan),
            path: plan.measured.path.clone(),
            sprayed: outcome
                .mission()
                .and_then(|m| m.coverage.as_ref())
                .map(|c| {
                    c.fields
                        .iter()
                        .flat_map(|f| f.spray_segments.clone())
                        .collect()
                })
                .unwrap_or_default(),
        }];
        view::write(&mut out, &dir.join("view.html"), &planner, &shown)?;
    }
    let mut said = Vec::new();
    if let (Some(m), Some(file)) = (&exported, &args.export_file) {
        said = m.stage(&mut out, file)?;
    }
    let json = serde_json::to_string_pretty(&outcome).context("cannot encode the plan as JSON")?;
    emit(
        out,
        said,
        args.out.as_deref(),
        args.common.format,
        &json,
        || {
            vec![
                ("plan.json", format!("{json}\n")),
                ("path.csv", output::path_csv(plan)),
                ("history.csv", output::history_csv(plan)),
            ]
        },
        || match outcome.mission() {
            Some(m) => table::mission(m, sc),
            None => table::plan(plan, sc),
        },
    )
}

/// Stages the files into `dir` if given, moves every staged file of the run into place
/// (whole, all or none), then prints the JSON or the table on standard output.
fn emit(
    mut out: output::Outputs,
    said: Vec<String>,
    dir: Option<&std::path::Path>,
    format: Format,
    json: &str,
    files: impl FnOnce() -> Vec<(&'static str, String)>,
    table: impl FnOnce() -> String,
) -> Result<()> {
    if let Some(dir) = dir {
        for (name, contents) in files() {
            out.write(dir, name, contents.as_bytes())?;
        }
    }
    out.commit()?;
    for line in said {
        eprintln!("{line}");
    }
    if let Some(dir) = dir {
        eprintln!("wrote {}", dir.display());
    }
    match format {
        Format::Json => output::print(&format!("{json}\n"))?,
        Format::Table => output::print(&table())?,
    }
    Ok(())
}

fn compare(args: CompareArgs) -> Result<()> {
    use agripath::compare::BadArgument;
    let flag = |e: BadArgument| anyhow::anyhow!("--{}: {}", e.argument, e.message);
    let (algorithms, baseline) =
        agripath::compare::algorithms_named(&args.algos, &args.baseline).map_err(flag)?;
    agripath::compare::check_runs(args.runs).map_err(flag)?;
    let run = Run {
        algorithm: None,
        seed: args.seed,
    };
    let planner = planner_from(&args.common, run)?;
    let settings = planner.scenario().planner;
    let budget = agripath::compare::budget_for(&planner, &algorithms, args.budget).map_err(flag)?;
    let mut out = output::Outputs::new();
    if let Some(dir) = &args.out {
        out.reserve(dir)?;
    }
    let lattice_ok = (10.0..=100_000.0).contains(&args.reference_cell)
        && (5.0..=100_000.0).contains(&args.reference_level);
    if !lattice_ok {
        bail!(
            "--reference-cell must be 10 to 100000 m and --reference-level 5 to 100000 m, got {} and {}",
            agripath::fmt::num(args.reference_cell),
            agripath::fmt::num(args.reference_level)
        );
    }
    let reference = (!args.no_reference).then_some(agripath::report::auto::GridSpec {
        cell_m: args.reference_cell,
        level_m: args.reference_level,
    });
    let spec = agripath::compare::CompareSpec {
        algorithms,
        runs: args.runs,
        base_seed: settings.seed,
        budget,
        baseline,
        reference,
    };
    let bar = progress_bar(
        args.common.quiet,
        (spec.algorithms.len() * spec.runs) as u64,
        "{spinner} compare [{bar:30}] {pos}/{len} runs  {elapsed} (eta {eta})",
    );
    let progress = || bar.inc(1);
    let result = with_threads(args.common.threads, || {
        agripath::compare::compare(&planner, &spec, &progress)
    })?;
    bar.finish_and_clear();
    if let (Some(dir), Some(_)) = (&args.out, planner.problem()) {
        let p = &planner;
        figures::compare(&mut out, dir, p, &result)?;
        let best = figures::best_paths(p, &result);
        let json: serde_json::Map<String, serde_json::Value> = best
            .iter()
            .map(|(n, c, seed, path)| {
                (
                    n.to_string(),
                    serde_json::json!({"cost": c, "seed": seed, "path": path}),
                )
            })
            .collect();
        out.write(
            dir,
            "best-paths.json",
            serde_json::to_string(&json)?.as_bytes(),
        )?;
        let shown: Vec<view::Shown> = best
            .into_iter()
            .map(|(n, c, seed, path)| view::Shown {
                name: n.to_string(),
                summary: format!(
                    "{n}: best of {} runs, cost {c:.4}, seed {seed}",
                    result.runs
                ),
                path,
                sprayed: Vec::new(),
            })
            .collect();
        view::write(&mut out, &dir.join("view.html"), p, &shown)?;
    }
    let json = serde_json::to_string_pretty(&result).context("cannot encode the comparison")?;
    emit(
        out,
        Vec::new(),
        args.out.as_deref(),
        args.common.format,
        &json,
        || {
            vec![
                ("summary.json", format!("{json}\n")),
                ("runs.csv", output::runs_csv(&result)),
                ("histories.csv", output::histories_csv(&result)),
            ]
        },
        || table::comparison(&result),
    )
}

fn scenario(cmd: ScenarioCommand) -> Result<()> {
    match cmd {
        ScenarioCommand::List => {
            let mut text = String::new();
            for name in agripath_scenario::builtin_names() {
                let desc = agripath_scenario::builtin(name)
                    .and_then(|s| s.scenario.description)
                    .unwrap_or_default();
                text.push_str(&format!("{name:<16} {desc}\n"));
            }
            output::print(&text)?;
        }
        ScenarioCommand::Show {
            name,
            format: ShowFormat::Json,
            out: None,
        } => {
            let s = load(&name)?;
            output::print(&format!("{}\n", serde_json::to_string_pretty(&s.scenario)?))?;
        }
        ScenarioCommand::Show { name, out, format } => {
            let (Some(text), Some(files)) = (
                agripath_scenario::builtin_text(&name),
                agripath_scenario::builtin_files(&name),
            ) else {
                bail!(
                    "no built-in scenario `{name}` (built-ins: {})",
                    agripath_scenario::builtin_names().join(", ")
                );
            };
            match out {
                None => output::print(text)?,
                Some(dir) => {
                    if matches!(format, ShowFormat::Json) {
                        bail!("--out writes the TOML file and its data; leave out --format json");
                    }
                    // Every named file goes beside the TOML, which names it by its file name.
                    let mut text = text.to_string();
                    let mut written: Vec<(String, &[u8])> = Vec::new();
                    for (path, bytes) in files {
                        let base = std::path::Path::new(path)
                            .file_name()
                            .and_then(|n| n.to_str())
                            .with_context(|| format!("built-in file {path}: no file name"))?;
                        text = text.replace(&format!("\"{path}\""), &format!("\"{base}\""));
                        written.push((base.to_string(), bytes));
                    }
                    let toml_name = format!("{name}.toml");
                    let mut all: Vec<(&str, &[u8])> = vec![(toml_name.as_str(), text.as_bytes())];
                    all.extend(written.iter().map(|(n, b)| (n.as_str(), *b)));
                    output::prepare_dir(&dir)?;
                    output::write_all_bytes(&dir, &all)?;
                    eprintln!(
                        "wrote {} ({} file{} beside it)",
                        dir.join(&toml_name).display(),
                        written.len(),
                        if written.len() == 1 { "" } else { "s" }
                    );
                }
            }
        }
        ScenarioCommand::New {
            kind: NewKind::Coverage,
            field,
            ground_m,
            out,
        } => {
            new::write_coverage(&field, ground_m, out.as_deref())?;
        }
        ScenarioCommand::Check { scenario } => {
            let s = load(&scenario)?;
            let planner = Planner::new(s).map_err(|e| anyhow::anyhow!("{scenario}: {e}"))?;
            output::print(&table::check(&planner))?;
        }
    }
    Ok(())
}
