//! `agripath._core`: the Rust side of the Python package. It resolves scenarios and runs the
//! planner through the library's front door (`agripath::Planner`) exactly as the command line
//! does, and hands results over as the JSON of the command line's contract
//! (docs/contract.md); `python/agripath/__init__.py` builds the Python objects on top.
//!
//! No Rust panic crosses into Python: every entry point catches it and raises
//! `RuntimeError`. Long runs release the GIL and check for signals between iterations, so
//! Ctrl-C stops them and raises `KeyboardInterrupt`.

// The code pyo3 0.22's macros generate trips these lints of newer compilers.
#![allow(unexpected_cfgs, clippy::useless_conversion)]

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, Ordering};

use agripath::optim::{IterationState, Objective, Observer};
use agripath::{Algorithm, Job, Planner};
use agripath_scenario::{Input, Request};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray2};
use pyo3::create_exception;
use pyo3::exceptions::{PyKeyboardInterrupt, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use rayon::prelude::*;

create_exception!(
    agripath,
    ScenarioError,
    PyValueError,
    "A scenario that cannot be loaded or is invalid; the message names the file, line and key."
);

/// Runs `f`, turning a Rust panic into `RuntimeError`.
fn guarded<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(p) => {
            let what = p
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown".into());
            Err(PyRuntimeError::new_err(format!(
                "agripath: internal error (a Rust panic): {what}"
            )))
        }
    }
}

fn scenario_error(message: impl std::fmt::Display) -> PyErr {
    ScenarioError::new_err(message.to_string())
}

/// The scenario as the command line resolves it: `source` is a built-in name or a path
/// (`kind == "ref"`), or a JSON object with the keys of the TOML file (`kind == "json"`,
/// relative data paths from `base`). `overrides` are `KEY=VALUE` like `--set`.
fn planner_for(
    source: &str,
    kind: &str,
    base: Option<&str>,
    overrides: &[String],
    algo: Option<&str>,
    seed: Option<u64>,
) -> PyResult<Planner> {
    let input = match kind {
        "ref" => Input::Named(source.to_string()),
        "json" => {
            let value: serde_json::Value =
                serde_json::from_str(source).map_err(|e| scenario_error(format!("<dict>: {e}")))?;
            let table = toml::Value::try_from(value)
                .map_err(|e| scenario_error(format!("<dict>: not a TOML table: {e}")))?;
            let text = toml::to_string(&table)
                .map_err(|e| scenario_error(format!("<dict>: not a TOML table: {e}")))?;
            Input::Inline {
                toml: text,
                name: "<dict>".into(),
                at: "<dict>".into(),
                base: base.map(std::path::PathBuf::from),
            }
        }
        other => {
            return Err(PyValueError::new_err(format!(
                "unknown scenario kind {other}"
            )))
        }
    };
    let algorithm = match algo {
        Some(a) => Some(algorithm(a, "algo")?),
        None => None,
    };
    let request = Request {
        input,
        set: overrides.to_vec(),
        settings: Default::default(),
        algorithm,
        seed,
    };
    request.planner().map_err(scenario_error)
}

fn algorithm(name: &str, arg: &'static str) -> PyResult<Algorithm> {
    agripath::compare::algorithm_named(arg, name)
        .map_err(|e| PyValueError::new_err(format!("{}: {}", e.argument, e.message)))
}

/// Runs `f` on `threads` worker threads (all cores if `None`), the GIL released.
fn on_threads<T: Send>(
    py: Python<'_>,
    threads: Option<usize>,
    f: impl FnOnce() -> T + Send,
) -> PyResult<T> {
    match threads {
        Some(n) => {
            let pool = pool(n)?;
            Ok(py.allow_threads(|| pool.install(f)))
        }
        None => Ok(py.allow_threads(f)),
    }
}

/// `threads=`: from 1 to [`agripath::MAX_THREADS`].
fn check_threads(n: usize) -> PyResult<()> {
    if (1..=agripath::MAX_THREADS).contains(&n) {
        Ok(())
    } else {
        Err(PyValueError::new_err(format!(
            "threads: must be between 1 and {}, got {n}",
            agripath::MAX_THREADS
        )))
    }
}

/// A pool of `n` worker threads, kept for the next call: starting threads on every
/// `Problem.cost` call would cost more than a batch's evaluations. One pool per process:
/// a call with another count replaces it (its threads end when its last user is done), so
/// however many counts a program tries, at most one pool of at most
/// [`agripath::MAX_THREADS`] threads is kept.
fn pool(n: usize) -> PyResult<std::sync::Arc<rayon::ThreadPool>> {
    use std::sync::{Arc, Mutex, OnceLock};
    type Pool = Mutex<Option<(usize, Arc<rayon::ThreadPool>)>>;
    static POOL: OnceLock<Pool> = OnceLock::new();
    check_threads(n)?;
    let mut kept = POOL
        .get_or_init(|| Mutex::new(None))
        .lock()
        .unwrap_or_else(|e| e.into_inner());
    if let Some((k, p)) = kept.as_ref() {
        if *k == n {
            return Ok(p.clone());
        }
    }
    // The old pool goes first, so two are never kept at once.
    *kept = None;
    let p = Arc::new(
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map_err(|e| PyRuntimeError::new_err(format!("cannot start threads: {e}")))?,
    );
    *kept = Some((n, p.clone()));
    Ok(p)
}

/// Runs `f` with the GIL released on a worker thread (on `threads` workers, all cores if
/// `None`) while this thread, the caller's, checks for signals every 20 ms: Python runs its
/// signal handlers only there. A signal sets the flag `f` is given (runs stop at their next
/// iteration) and comes back as `true`.
fn interruptible<T: Send>(
    py: Python<'_>,
    threads: Option<usize>,
    f: impl FnOnce(&AtomicBool) -> T + Send,
) -> PyResult<(T, bool)> {
    let pool = match threads {
        Some(n) => Some(pool(n)?),
        None => None,
    };
    let stop = AtomicBool::new(false);
    let mut signalled = false;
    let out = py.allow_threads(|| {
        std::thread::scope(|s| {
            let (tx, rx) = std::sync::mpsc::channel();
            let stop = &stop;
            let worker = s.spawn(move || {
                let out = match &pool {
                    Some(p) => p.install(|| f(stop)),
                    None => f(stop),
                };
                let _ = tx.send(());
                out
            });
            while let Err(std::sync::mpsc::RecvTimeoutError::Timeout) =
                rx.recv_timeout(std::time::Duration::from_millis(20))
            {
                if !signalled && Python::with_gil(|py| py.check_signals().is_err()) {
                    signalled = true;
                    stop.store(true, Ordering::Relaxed);
                }
            }
            worker.join()
        })
    });
    match out {
        Ok(v) => Ok((v, signalled)),
        Err(p) => std::panic::resume_unwind(p),
    }
}

/// Prints progress when asked; stops the run once `stop` is set.
struct Watch<'a> {
    progress: bool,
    label: String,
    stop: &'a AtomicBool,
}

impl Observer for Watch<'_> {
    fn observe(&mut self, s: &IterationState) {
        if self.progress {
            let done = s.iteration.min(s.max_iterations);
            let width = 30;
            let filled = (done * width)
                .checked_div(s.max_iterations)
                .unwrap_or(width);
            eprint!(
                "\r{} [{}{}] {}/{} it  best {:.5}  {:.1} s",
                self.label,
                "=".repeat(filled),
                " ".repeat(width - filled.min(width)),
                s.iteration,
                s.max_iterations,
                s.best_cost,
                s.elapsed_s
            );
        }
    }

    fn interrupted(&mut self) -> bool {
        self.stop.load(Ordering::Relaxed)
    }
}

/// `agripath plan` as JSON text (the command line's `--format json`).
#[pyfunction]
#[pyo3(signature = (source, kind, base, overrides, algo=None, seed=None, threads=None, progress=false))]
#[allow(clippy::too_many_arguments)]
fn plan_json(
    py: Python<'_>,
    source: &str,
    kind: &str,
    base: Option<&str>,
    overrides: Vec<String>,
    algo: Option<&str>,
    seed: Option<u64>,
    threads: Option<usize>,
    progress: bool,
) -> PyResult<String> {
    guarded(|| {
        let planner = planner_for(source, kind, base, &overrides, algo, seed)?;
        let job = Job::of(planner.scenario());
        let label = planner.scenario().planner.algorithm.name().to_string();
        let (outcome, signalled) = interruptible(py, threads, |stop| {
            let mut watch = Watch {
                progress,
                label,
                stop,
            };
            planner.run(&job, &mut watch)
        })?;
        if progress {
            eprintln!();
        }
        if signalled {
            return Err(PyKeyboardInterrupt::new_err("agripath: plan interrupted"));
        }
        serde_json::to_string_pretty(&outcome)
            .map_err(|e| PyRuntimeError::new_err(format!("cannot encode the plan: {e}")))
    })
}

/// `agripath compare` as JSON text.
#[pyfunction]
#[pyo3(signature = (source, kind, base, overrides, algos, runs, baseline, seed=None, budget=None, reference=true, threads=None, progress=false))]
#[allow(clippy::too_many_arguments)]
fn compare_json(
    py: Python<'_>,
    source: &str,
    kind: &str,
    base: Option<&str>,
    overrides: Vec<String>,
    algos: Vec<String>,
    runs: usize,
    baseline: &str,
    seed: Option<u64>,
    budget: Option<u64>,
    reference: bool,
    threads: Option<usize>,
    progress: bool,
) -> PyResult<String> {
    guarded(|| {
        let plain = |e: agripath::compare::BadArgument| {
            PyValueError::new_err(format!("{}: {}", e.argument, e.message))
        };
        let (algorithms, baseline) =
            agripath::compare::algorithms_named(&algos, baseline).map_err(plain)?;
        agripath::compare::check_runs(runs).map_err(plain)?;
        let planner = planner_for(source, kind, base, &overrides, None, seed)?;
        let settings = planner.scenario().planner;
        let budget = agripath::compare::budget_for(&planner, &algorithms, budget).map_err(plain)?;
        let spec = agripath::compare::CompareSpec {
            algorithms,
            runs,
            base_seed: settings.seed,
            budget,
            baseline,
            reference: reference.then(agripath::report::auto::GridSpec::default),
        };
        let total = spec.algorithms.len() * spec.runs;
        let done = std::sync::atomic::AtomicUsize::new(0);
        let tick = || {
            let k = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            if progress {
                eprint!("\rcompare {k}/{total} runs");
            }
        };
        let (result, signalled) = interruptible(py, threads, |stop| {
            agripath::compare::compare_until(&planner, &spec, &tick, stop)
        })?;
        if progress {
            eprintln!();
        }
        if signalled {
            return Err(PyKeyboardInterrupt::new_err(
                "agripath: compare interrupted",
            ));
        }
        serde_json::to_string_pretty(&result)
            .map_err(|e| PyRuntimeError::new_err(format!("cannot encode the comparison: {e}")))
    })
}

/// A scenario's flight-model objective over Cartesian control points.
#[pyclass(module = "agripath._core", name = "Problem")]
struct PyProblem {
    planner: Planner,
}

#[pymethods]
impl PyProblem {
    #[new]
    #[pyo3(signature = (source, kind, base, overrides))]
    fn new(source: &str, kind: &str, base: Option<&str>, overrides: Vec<String>) -> PyResult<Self> {
        guarded(|| {
            let planner = planner_for(source, kind, base, &overrides, None, None)?;
            if planner.problem().is_none() {
                return Err(ScenarioError::new_err(
                    "this scenario is scored by the spso2021 cost model; Problem covers agripath's flight model",
                ));
            }
            Ok(Self { planner })
        })
    }

    /// Length of a decision vector: 3 x control points.
    #[getter]
    fn dim(&self) -> usize {
        self.problem().bounds().lo().len()
    }

    /// The start position `[x, y, z]`, local metres (a path from it to the goal is what
    /// `evaluate_path` scores).
    #[getter]
    fn start<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.planner
            .scenario()
            .start
            .position
            .to_vec()
            .into_pyarray_bound(py)
    }

    /// The goal position `[x, y, z]`, local metres.
    #[getter]
    fn goal<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.planner
            .scenario()
            .goal
            .position
            .to_vec()
            .into_pyarray_bound(py)
    }

    /// Lower and upper bounds of each coordinate.
    #[getter]
    fn bounds<'py>(
        &self,
        py: Python<'py>,
    ) -> (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>) {
        let b = self.problem().bounds();
        (
            b.lo().to_vec().into_pyarray_bound(py),
            b.hi().to_vec().into_pyarray_bound(py),
        )
    }

    /// Total cost of each row of `x` (n x dim), in parallel with the GIL released.
    #[pyo3(signature = (x, threads=None))]
    fn cost<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray2<'py, f64>,
        threads: Option<usize>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let rows = self.rows(&x)?;
        let problem = self.problem();
        let out = guarded(|| {
            on_threads(py, threads, || {
                rows.par_iter()
                    .map(|r| problem.cost(r))
                    .collect::<Vec<f64>>()
            })
        })?;
        Ok(out.into_pyarray_bound(py))
    }

    /// The gradient of the total cost (less the fixed cost of an infeasible path) at each
    /// row of `x` (n x dim), shape (n, dim), in parallel with the GIL released.
    #[pyo3(signature = (x, threads=None))]
    fn gradient<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray2<'py, f64>,
        threads: Option<usize>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let rows = self.rows(&x)?;
        let problem = self.problem();
        let out = guarded(|| {
            on_threads(py, threads, || {
                rows.par_iter()
                    .map(|r| {
                        problem
                            .cost_gradient(r, agripath::model::cost::Penalty::Exact)
                            .1
                    })
                    .collect::<Vec<Vec<f64>>>()
            })
        })?;
        let flat: Vec<f64> = out.into_iter().flatten().collect();
        numpy::ndarray::Array2::from_shape_vec((rows.len(), self.dim()), flat)
            .map(|a| a.into_pyarray_bound(py))
            .map_err(|e| PyRuntimeError::new_err(format!("cannot shape the gradient: {e}")))
    }

    /// Every cost term, the violations and the path of one decision vector, as JSON text.
    fn evaluate_json(&self, x: Vec<f64>) -> PyResult<String> {
        guarded(|| {
            self.problem()
                .check_vector(&x)
                .map_err(|why| PyValueError::new_err(format!("x: {why}")))?;
            let m = self
                .planner
                .measure(agripath::model::problem::Encoding::Cartesian, &x);
            serde_json::to_string(&m)
                .map_err(|e| PyRuntimeError::new_err(format!("cannot encode: {e}")))
        })
    }

    /// Every cost term, the violations and the sampled path of a given 3D polyline (start
    /// first, goal last, local frame), as JSON text: `agripath evaluate --path`.
    fn evaluate_path_json(&self, polyline: Vec<[f64; 3]>) -> PyResult<String> {
        guarded(|| {
            let m = self
                .planner
                .measure_polyline(&polyline)
                .map_err(|why| PyValueError::new_err(format!("polyline: {why}")))?;
            serde_json::to_string(&m)
                .map_err(|e| PyRuntimeError::new_err(format!("cannot encode: {e}")))
        })
    }
}

impl PyProblem {
    /// The rows of `x` (n x dim), each a decision vector checked as `evaluate` checks one.
    fn rows(&self, x: &PyReadonlyArray2<'_, f64>) -> PyResult<Vec<Vec<f64>>> {
        let view = x.as_array();
        let dim = self.dim();
        if view.ncols() != dim {
            return Err(PyValueError::new_err(format!(
                "x: needs {dim} columns (3 x planner.control_points), got {}",
                view.ncols()
            )));
        }
        let rows: Vec<Vec<f64>> = view.outer_iter().map(|r| r.to_vec()).collect();
        for (i, r) in rows.iter().enumerate() {
            self.problem()
                .check_vector(r)
                .map_err(|why| PyValueError::new_err(format!("x: row {i}: {why}")))?;
        }
        Ok(rows)
    }

    fn problem(&self) -> &agripath::model::problem::Problem {
        // Checked in `new`.
        self.planner.problem().expect("a flight-model scenario")
    }
}

/// The built-in scenario names.
#[pyfunction]
fn builtin_names() -> Vec<&'static str> {
    agripath_scenario::builtin_names()
}

/// Panics on purpose: the test that a Rust panic reaches Python as `RuntimeError`.
#[pyfunction]
fn _panic_for_test() -> PyResult<()> {
    guarded(|| panic!("a panic raised on purpose"))
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("ScenarioError", m.py().get_type_bound::<ScenarioError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(plan_json, m)?)?;
    m.add_function(wrap_pyfunction!(compare_json, m)?)?;
    m.add_function(wrap_pyfunction!(builtin_names, m)?)?;
    m.add_function(wrap_pyfunction!(_panic_for_test, m)?)?;
    m.add_class::<PyProblem>()?;
    Ok(())
}
