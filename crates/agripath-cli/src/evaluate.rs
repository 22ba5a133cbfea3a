//! `agripath evaluate`: decision vectors or polylines scored under a scenario's model, each
//! input bounded (its file's size, its rows, its samples) before anything is scored.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};

use crate::{model_planner, ModelArgs, Run};

/// `agripath evaluate`'s arguments.
#[derive(clap::Args)]
pub(crate) struct EvaluateArgs {
    #[command(flatten)]
    pub(crate) common: ModelArgs,
    /// JSON file holding an array of decision vectors: each `3 x control_points` numbers,
    /// the control points' x, y, z one after another.
    #[arg(long, required_unless_present = "path", conflicts_with = "path")]
    pub(crate) vectors: Option<PathBuf>,
    /// JSON file holding an array of 3D polylines (each an array of `[x, y, z]` points in
    /// the scenario's local frame, metres, from the start to the goal): paths of another
    /// planner, scored by every term and rule of the flight model, sampled at the
    /// scenario's spacing.
    #[arg(long)]
    pub(crate) path: Option<PathBuf>,
    /// With `--vectors`: add each vector's gradient (`gradient`: the total's, less the fixed
    /// cost of an infeasible path, one number per element of the vector) and each term's
    /// (`gradient_terms`), under the flight model.
    #[arg(long, requires = "vectors")]
    pub(crate) gradient: bool,
}

/// `agripath evaluate`: the full evaluation of each given decision vector, as JSON, under
/// the scenario's cost model (agripath's, or `spso2021`: then each vector holds the free
/// nodes as `[column, row, height above ground]`).
pub(crate) fn evaluate(args: EvaluateArgs) -> Result<()> {
    let planner = model_planner(&args.common, None, None, None, Run::default())?;
    if planner.is_mission() {
        // A path from the start to the goal is not the mission's job (its fields or
        // points, its flights): scored as one, it would look like a plan that does nothing.
        bail!(
            "scenario `{}` is a {} mission: `evaluate` scores one path from the start to the goal, which is not what this mission flies; plan it (agripath plan) to score the whole mission",
            planner.scenario().name,
            if planner.is_coverage() { "coverage" } else { "inspection" }
        );
    }
    let row = |m: &agripath::Measured| {
        serde_json::json!({
            "cost": m.cost,
            "cost_terms": m.cost_terms,
            "feasible": m.feasible,
            "length_m": m.length_m,
            "samples": m.path.len(),
            "min_clearance_bound_m": m.min_clearance_bound_m,
            "violations": m.violations.len(),
        })
    };
    fn read(file: &std::path::Path, what: &'static str) -> Result<String> {
        agripath_dem::read_text_limited(file, MAX_EVALUATE_BYTES, what)
            .with_context(|| format!("{}: cannot read the {what}", file.display()))
    }
    let mut out = Vec::new();
    if let Some(file) = &args.path {
        let shown = file.display();
        let text = read(file, "polylines")?;
        let polylines: Vec<Vec<[f64; 3]>> = match serde_json::from_str(&text) {
            Ok(p) => p,
            Err(e) => {
                // Which point is not [x, y, z], where the text is an array of arrays of numbers.
                if let Ok(loose) = serde_json::from_str::<Vec<Vec<Vec<f64>>>>(&text) {
                    for (i, p) in loose.iter().enumerate() {
                        if let Some(j) = p.iter().position(|q| q.len() != 3) {
                            bail!(
                                "{shown}: polyline {i}, point {j}: has {} numbers; a point is [x, y, z] in the scenario's local frame, metres",
                                p[j].len()
                            );
                        }
                    }
                }
                return Err(e).with_context(|| {
                    format!("{shown}: not a JSON array of polylines (arrays of [x, y, z] points)")
                });
            }
        };
        drop(text);
        check_rows(&shown, polylines.len(), "polylines")?;
        // The work of all of them bounded before any is scored.
        let spacing = planner.scenario().planner.sample_spacing_m;
        let mut total = 0.0;
        for (i, p) in polylines.iter().enumerate() {
            agripath::path::check_knots(p, spacing)
                .map_err(|e| anyhow::anyhow!("{shown}: polyline {i}: {e}"))?;
            total += agripath::path::samples_bound(p, spacing);
        }
        if total > MAX_EVALUATE_SAMPLES {
            bail!(
                "{shown}: the polylines make {} samples at the scenario's spacing of {} m, more than the {} one `evaluate` scores; give them in several files",
                agripath::fmt::num(total.round()),
                agripath::fmt::num(spacing),
                agripath::fmt::num(MAX_EVALUATE_SAMPLES)
            );
        }
        // One row each as it is measured (a row keeps no path); nothing is printed before
        // every polyline has been scored.
        for (i, p) in polylines.iter().enumerate() {
            match planner.measure_polyline(p) {
                Ok(m) => out.push(row(&m)),
                Err(why) => bail!("{shown}: polyline {i}: {why}"),
            }
        }
    } else if let Some(file) = &args.vectors {
        let shown = file.display();
        let text = read(file, "vectors")?;
        let vectors: Vec<Vec<f64>> = serde_json::from_str(&text)
            .with_context(|| format!("{shown}: not a JSON array of arrays of numbers"))?;
        drop(text);
        check_rows(&shown, vectors.len(), "vectors")?;
        let encoding = agripath::model::problem::Encoding::Cartesian;
        for (i, x) in vectors.iter().enumerate() {
            if let Err(why) = planner.check_vector(encoding, x) {
                bail!("{shown}: vector {i}: {why}");
            }
        }
        for (i, x) in vectors.iter().enumerate() {
            let mut r = row(&planner.measure(encoding, x));
            if args.gradient {
                let g = planner
                    .gradient(x)
                    .map_err(|why| anyhow::anyhow!("{shown}: vector {i}: --gradient: {why}"))?;
                r["gradient"] = serde_json::json!(g.total);
                r["gradient_terms"] = serde_json::json!({
                    "length": g.terms[0],
                    "collision": g.terms[1],
                    "threat": g.terms[2],
                    "elevation": g.terms[3],
                    "penalty": g.terms[4],
                });
            }
            out.push(r);
        }
    }
    crate::output::print(&format!("{}\n", serde_json::to_string_pretty(&out)?))?;
    Ok(())
}

/// Largest file of polylines or vectors `evaluate` reads (a million points of text; read
/// into memory, with what it parses to, well under a gigabyte).
const MAX_EVALUATE_BYTES: u64 = 64 << 20;

/// Most polylines or vectors one `evaluate` scores (each a row of its output).
const MAX_EVALUATE_ROWS: usize = 100_000;

/// Most path samples one `evaluate --path` scores, all its polylines together (about a
/// second of work on one core).
const MAX_EVALUATE_SAMPLES: f64 = 2_000_000.0;

/// Refuses more than [`MAX_EVALUATE_ROWS`] inputs to `evaluate`.
fn check_rows(shown: &std::path::Display<'_>, rows: usize, what: &str) -> Result<()> {
    if rows > MAX_EVALUATE_ROWS {
        bail!(
            "{shown}: {rows} {what}, more than the {MAX_EVALUATE_ROWS} one `evaluate` scores; give them in several files"
        );
    }
    Ok(())
}
