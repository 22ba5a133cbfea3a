//! Figures for `plan --out` and `compare --out`, written under temporary names and renamed
//! into place once all are drawn.

use std::path::{Path, PathBuf};

use agripath::compare::Comparison;
use agripath::{Plan, Planner};
use agripath_plot::{Convergence, Track};
use anyhow::{Context, Result};

use crate::output::Outputs;

/// Draws with `draw(stem)` for each figure name into `dir`, then renames the files.
fn publish(
    out: &mut Outputs,
    dir: &Path,
    names: &[&str],
    draw: impl Fn(&str, &Path) -> Result<Vec<PathBuf>>,
) -> Result<()> {
    for name in names {
        // Each figure is drawn as STEM.png and STEM.svg inside the staging folder; the
        // commit checks that both were made.
        let png = out.stage(dir, &format!("{name}.png"))?;
        out.stage(dir, &format!("{name}.svg"))?;
        draw(name, &png.with_extension(""))?;
    }
    Ok(())
}

/// A named ring of a field (its outline or a hole), closed.
type Ring = (String, Vec<agripath::path::Point>);

/// Every field's outline and holes, closed: at height 0 (for the top view) and on the
/// ground, half a metre up (for the environment).
fn field_rings(planner: &Planner, world: &agripath::world::World) -> (Vec<Ring>, Vec<Ring>) {
    let flat: Vec<Ring> = planner
        .field_outlines()
        .iter()
        .flat_map(|f| {
            let ring = |poly: &[[f64; 2]]| -> Vec<agripath::path::Point> {
                let mut r: Vec<_> = poly.iter().map(|p| [p[0], p[1], 0.0]).collect();
                r.extend(r.first().copied());
                r
            };
            let mut v = vec![(format!("field {}", f.spec.name), ring(&f.outer))];
            v.extend(
                f.holes
                    .iter()
                    .map(|h| (format!("{} hole", f.spec.name), ring(h))),
            );
            v
        })
        .collect();
    let grounded = flat
        .iter()
        .map(|(n, r)| {
            let on = r
                .iter()
                .map(|p| [p[0], p[1], world.terrain.height(p[0], p[1]) + 0.5])
                .collect();
            (n.clone(), on)
        })
        .collect();
    (flat, grounded)
}

/// Figures of one plan: environment, 3D path, top view, profile, convergence.
pub fn plan(
    out: &mut Outputs,
    dir: &Path,
    planner: &Planner,
    plan: &Plan,
    mission: Option<&agripath::report::mission::MissionPlan>,
) -> Result<()> {
    let sc = planner.scenario();
    let order = mission.map(|m| m.mission.order.as_slice());
    // With the energy model: the battery over the mission, each flight from a full one.
    let mut battery: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut reserve = 0.0;
    if let Some(m) = mission.filter(|m| m.mission.energy.is_some()) {
        let mut t = 0.0;
        for f in &m.mission.flights {
            reserve = f.energy.as_ref().map_or(0.0, |e| e.reserve_pct);
            let mut line = vec![(t, 100.0)];
            for &l in &f.legs {
                if let Some(e) = &m.legs[l].energy {
                    t += e.time_s / 60.0;
                    line.push((t, e.battery_left_pct));
                }
            }
            battery.push(line);
        }
    }
    // Inspection points, numbered in visiting order.
    let positions = sc.inspection_positions();
    let marks: Vec<(String, agripath::path::Point)> = match order {
        Some(order) if sc.fields.is_empty() => order
            .iter()
            .enumerate()
            .map(|(k, &i)| (format!("{}", k + 1), positions[i]))
            .collect(),
        _ => Vec::new(),
    };
    let world = &planner
        .problem()
        .context("figures are drawn for the flight model only")?
        .cost
        .world;
    let (start, goal) = (sc.start.position, sc.goal.position);
    let title = format!("{} — {} (seed {})", sc.name, plan.algorithm, plan.seed);
    let track = [Track {
        name: plan.algorithm,
        path: &plan.measured.path,
    }];
    // On a coverage mission the top view outlines every field and its holes, and the
    // environment shows them on the ground.
    let (outlines, grounded) = field_rings(planner, world);
    let mut top_tracks = track.to_vec();
    top_tracks.extend(outlines.iter().map(|(n, p)| Track { name: n, path: p }));
    let field_tracks: Vec<Track<'_>> = grounded
        .iter()
        .map(|(n, p)| Track { name: n, path: p })
        .collect();
    let conv = [Convergence {
        name: plan.algorithm,
        points: plan
            .run
            .history
            .iter()
            .enumerate()
            .map(|(i, &c)| ((i + 1) as f64, c, c, c))
            .collect(),
    }];
    let mut names = vec![
        "environment",
        "path-3d",
        "top-view",
        "profile",
        "convergence",
    ];
    if !battery.is_empty() {
        names.push("battery");
    }
    publish(out, dir, &names, |name, stem| {
        Ok(match name {
            "environment" => agripath_plot::view_3d(
                stem,
                &format!("{}: environment", sc.name),
                world,
                &sc.space,
                start,
                goal,
                &field_tracks,
            )?,
            "path-3d" => {
                agripath_plot::view_3d(stem, &title, world, &sc.space, start, goal, &track)?
            }
            "top-view" => agripath_plot::top_view(
                stem,
                &title,
                world,
                &sc.space,
                start,
                goal,
                &top_tracks,
                &marks,
            )?,
            "profile" => agripath_plot::profile(
                stem,
                &format!("{title}: altitude profile"),
                world,
                &plan.measured.path,
                sc.uav.min_agl_m,
                sc.uav.max_alt_m,
            )?,
            "battery" => {
                agripath_plot::battery(stem, &format!("{title}: battery"), &battery, reserve)?
            }
            _ => agripath_plot::convergence(stem, &format!("{title}: convergence"), &conv)?,
        })
    })
}

/// Quantile `q` of sorted values.
fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let pos = q * (sorted.len() - 1) as f64;
    let (i, t) = (pos.floor() as usize, pos - pos.floor());
    let j = (i + 1).min(sorted.len() - 1);
    sorted[i] + t * (sorted[j] - sorted[i])
}

/// The best run of each algorithm: name, cost, seed and flown path.
pub fn best_paths(
    planner: &Planner,
    c: &Comparison,
) -> Vec<(&'static str, f64, u64, Vec<agripath::path::Point>)> {
    c.order
        .iter()
        .filter_map(|name| {
            let alg = agripath::Algorithm::from_name(name)?;
            let best = c
                .records
                .iter()
                .filter(|r| r.algorithm == *name)
                .min_by(|a, b| a.best_cost.total_cmp(&b.best_cost))?;
            let path = if best.path.is_empty() {
                planner.path_of(alg, &best.best_x)
            } else {
                best.path.clone()
            };
            Some((*name, best.best_cost, best.seed, path))
        })
        .collect()
}

/// Figures of a comparison: best path of each algorithm (top view, 3D), convergence
/// median and interquartile band, box plots of cost and length.
pub fn compare(out: &mut Outputs, dir: &Path, planner: &Planner, c: &Comparison) -> Result<()> {
    let sc = planner.scenario();
    let world = &planner
        .problem()
        .context("figures are drawn for the flight model only")?
        .cost
        .world;
    let (start, goal) = (sc.start.position, sc.goal.position);
    let best_paths: Vec<(&str, Vec<agripath::path::Point>)> = best_paths(planner, c)
        .into_iter()
        .map(|(n, _, _, p)| (n, p))
        .collect();
    let mut conv = Vec::new();
    let mut costs = Vec::new();
    let mut lengths = Vec::new();
    for name in &c.order {
        let runs: Vec<_> = c.records.iter().filter(|r| r.algorithm == *name).collect();
        let iters = runs.iter().map(|r| r.history.len()).max().unwrap_or(0);
        let points = (0..iters)
            .map(|k| {
                let mut v: Vec<f64> = runs
                    .iter()
                    .filter_map(|r| r.history.get(k).copied())
                    .collect();
                v.sort_by(f64::total_cmp);
                (
                    (k + 1) as f64,
                    quantile(&v, 0.25),
                    quantile(&v, 0.5),
                    quantile(&v, 0.75),
                )
            })
            .collect();
        conv.push(Convergence { name, points });
        costs.push((*name, runs.iter().map(|r| r.best_cost).collect::<Vec<_>>()));
        lengths.push((
            *name,
            runs.iter().map(|r| r.length_m / 1000.0).collect::<Vec<_>>(),
        ));
    }
    let tracks: Vec<Track> = best_paths
        .iter()
        .map(|(n, p)| Track { name: n, path: p })
        .collect();
    let title = format!("{}: best path of each algorithm ({} runs)", sc.name, c.runs);
    // A mission's points, numbered in the visiting order (the same for every run: it
    // depends on the estimates only).
    let positions = sc.inspection_positions();
    let marks: Vec<(String, agripath::path::Point)> = c
        .records
        .first()
        .map(|r| {
            r.order
                .iter()
                .enumerate()
                .filter_map(|(k, &i)| Some((format!("{}", k + 1), *positions.get(i)?)))
                .collect()
        })
        .unwrap_or_default();
    publish(
        out,
        dir,
        &[
            "paths-top-view",
            "paths-3d",
            "convergence",
            "cost-boxplot",
            "length-boxplot",
        ],
        |name, stem| {
            Ok(match name {
                "paths-top-view" => agripath_plot::top_view(
                    stem, &title, world, &sc.space, start, goal, &tracks, &marks,
                )?,
                "paths-3d" => {
                    agripath_plot::view_3d(stem, &title, world, &sc.space, start, goal, &tracks)?
                }
                "convergence" => agripath_plot::convergence(
                    stem,
                    &format!("{}: median best cost, 25-75 % band", sc.name),
                    &conv,
                )?,
                "cost-boxplot" => agripath_plot::boxplots(
                    stem,
                    &format!("{}: best cost over {} runs", sc.name, c.runs),
                    "best cost",
                    &costs,
                )?,
                _ => agripath_plot::boxplots(
                    stem,
                    &format!("{}: path length over {} runs", sc.name, c.runs),
                    "path length (km)",
                    &lengths,
                )?,
            })
        },
    )
}
