//! `agripath view`: one self-contained HTML file with a rotatable 3D scene (terrain, radar
//! domes, keep-out cylinders, scanned obstacles' voxels, inspection points, paths with hover
//! read-outs), drawn by a vendored plotly.js.

use std::path::{Path, PathBuf};

use agripath::path::Point;
use agripath::Planner;
use anyhow::{bail, Context, Result};
use serde_json::{json, Value};

/// The vendored plotly.js gl3d bundle (npm `plotly.js-gl3d-dist-min` 4.1.1, MIT).
const PLOTLY: &str = include_str!("../vendor/plotly-gl3d.min.js");

/// `agripath view`.
#[derive(clap::Args)]
pub struct ViewArgs {
    /// A plan (`plan --format json` or `plan --out DIR/plan.json`), or a folder written by
    /// `compare --out`.
    input: PathBuf,
    /// The HTML file (default: beside the input).
    #[arg(long, short)]
    output: Option<PathBuf>,
    /// The scenario (default: the name recorded in the input).
    #[arg(long)]
    scenario: Option<String>,
}

/// One path in the scene.
pub struct Shown {
    /// Legend label.
    pub name: String,
    /// Shown on hover.
    pub summary: String,
    /// The flown path.
    pub path: Vec<Point>,
    /// Index ranges `[first, last]` of `path` flown with the sprayer on (a coverage
    /// mission's); empty where nothing is sprayed.
    pub sprayed: Vec<[usize; 2]>,
}

/// The hover line of a plan: its cost terms, length and feasibility.
pub fn summary(p: &agripath::Plan) -> String {
    let c = &p.measured.cost;
    format!(
        "{}, seed {}: cost {:.4} = length {:.4} + collision {:.4} + threat {:.4} + elevation {:.4} + penalty {:.4}; {:.0} m, {}",
        p.algorithm,
        p.seed,
        c.total,
        c.length,
        c.collision,
        c.threat,
        c.elevation,
        c.penalty,
        p.measured.length_m,
        if p.measured.feasible { "feasible" } else { "NOT feasible" }
    )
}

/// A coverage mission's traces: each field's outline and holes (a trace a field) on the
/// ground, and each shown path's sprayed stretches apart from the rest of it.
fn coverage_traces(planner: &Planner, shown: &[Shown]) -> Vec<Value> {
    let Some(problem) = planner.problem() else {
        return Vec::new();
    };
    let world = &problem.cost.world;
    let mut out = Vec::new();
    for f in agripath::mission::coverage::fields(planner.legs()) {
        let (mut x, mut y, mut z) = (Vec::new(), Vec::new(), Vec::new());
        for ring in std::iter::once(&f.outer).chain(&f.holes) {
            for p in ring.iter().chain(ring.first()) {
                x.push(json!(p[0]));
                y.push(json!(p[1]));
                z.push(json!(world.terrain.height(p[0], p[1]) + 0.5));
            }
            // A gap between rings.
            x.push(Value::Null);
            y.push(Value::Null);
            z.push(Value::Null);
        }
        out.push(json!({
            "type": "scatter3d", "mode": "lines", "name": format!("field {}", f.spec.name),
            "x": x, "y": y, "z": z,
            "line": {"color": "rgb(110,70,20)", "width": 4},
            "hoverinfo": "name",
        }));
    }
    for s in shown.iter().filter(|s| !s.sprayed.is_empty()) {
        let (mut x, mut y, mut z) = (Vec::new(), Vec::new(), Vec::new());
        for r in s
            .sprayed
            .iter()
            .filter(|r| r[0] <= r[1] && r[1] < s.path.len())
        {
            for p in &s.path[r[0]..=r[1]] {
                x.push(json!(p[0]));
                y.push(json!(p[1]));
                z.push(json!(p[2]));
            }
            x.push(Value::Null);
            y.push(Value::Null);
            z.push(Value::Null);
        }
        out.push(json!({
            "type": "scatter3d", "mode": "lines", "name": format!("{}: sprayer on", s.name),
            "x": x, "y": y, "z": z,
            "line": {"color": "rgb(0,170,60)", "width": 10},
            "hoverinfo": "name",
        }));
    }
    out
}

/// The HTML page of a scenario and its paths.
pub fn page(planner: &Planner, shown: &[Shown]) -> Result<String> {
    let sc = planner.scenario();
    let world = &planner
        .problem()
        .context("the 3D view shows the flight model only")?
        .cost
        .world;
    let sp = &sc.space;
    let n = 80;
    let xs: Vec<f64> = (0..=n)
        .map(|i| sp.x[0] + (sp.x[1] - sp.x[0]) * i as f64 / n as f64)
        .collect();
    let ys: Vec<f64> = (0..=n)
        .map(|j| sp.y[0] + (sp.y[1] - sp.y[0]) * j as f64 / n as f64)
        .collect();
    let zs: Vec<Vec<f64>> = ys
        .iter()
        .map(|&y| xs.iter().map(|&x| world.terrain.height(x, y)).collect())
        .collect();
    let mut traces = vec![json!({
        "type": "surface", "name": "terrain", "x": xs, "y": ys, "z": zs,
        "colorscale": "Earth", "showscale": true, "opacity": 0.95,
        "colorbar": {"title": {"text": "terrain (m)"}, "x": 0.0, "xanchor": "left", "len": 0.5},
        "hovertemplate": "x %{x:.0f} m<br>y %{y:.0f} m<br>terrain %{z:.0f} m<extra>terrain</extra>",
    })];
    for (i, r) in world.radars.iter().enumerate() {
        let (m, k) = (24, 48);
        let mut x = Vec::new();
        let mut y = Vec::new();
        let mut z = Vec::new();
        for a in 0..=m {
            let rho = r.range_m * a as f64 / m as f64;
            let (mut rx, mut ry, mut rz) = (Vec::new(), Vec::new(), Vec::new());
            for b in 0..=k {
                let t = std::f64::consts::TAU * b as f64 / k as f64;
                let (px, py) = (r.center[0] + rho * t.cos(), r.center[1] + rho * t.sin());
                rx.push(px);
                ry.push(py);
                rz.push(r.dome_altitude(px, py).unwrap_or(0.0));
            }
            x.push(rx);
            y.push(ry);
            z.push(rz);
        }
        traces.push(json!({
            "type": "surface", "name": format!("radar {i}"), "x": x, "y": y, "z": z,
            "opacity": 0.3, "showscale": false, "showlegend": true,
            "colorscale": [[0, "rgb(200,0,200)"], [1, "rgb(200,0,200)"]],
            "hovertemplate": format!("radar {i}: detection dome %{{z:.0f}} m<extra></extra>"),
        }));
    }
    for (i, c) in world.cylinders.iter().enumerate() {
        let top = c.top_m.unwrap_or(sp.z[1]);
        let (mut x, mut y, mut z) = (Vec::new(), Vec::new(), Vec::new());
        for level in [world.terrain.height(c.center[0], c.center[1]), top] {
            for b in 0..=48 {
                let t = std::f64::consts::TAU * b as f64 / 48.0;
                x.push(Value::from(c.center[0] + c.radius_m * t.cos()));
                y.push(Value::from(c.center[1] + c.radius_m * t.sin()));
                z.push(Value::from(level));
            }
            x.push(Value::Null);
            y.push(Value::Null);
            z.push(Value::Null);
        }
        for b in 0..8 {
            let t = std::f64::consts::TAU * b as f64 / 8.0;
            let (px, py) = (
                c.center[0] + c.radius_m * t.cos(),
                c.center[1] + c.radius_m * t.sin(),
            );
            for zz in [world.terrain.height(px, py), top] {
                x.push(Value::from(px));
                y.push(Value::from(py));
                z.push(Value::from(zz));
            }
            x.push(Value::Null);
            y.push(Value::Null);
            z.push(Value::Null);
        }
        traces.push(json!({
            "type": "scatter3d", "mode": "lines", "name": format!("keep-out {i}"),
            "x": x, "y": y, "z": z, "line": {"color": "rgb(180,0,0)", "width": 3},
            "hovertemplate": format!("keep-out {i}: radius {:.0} m, top {}<extra></extra>", c.radius_m,
                c.top_m.map_or("none".to_string(), |t| format!("{t:.0} m"))),
        }));
    }
    if let Some(g) = &sc.data.obstacles {
        let occ = g.occupied_centres();
        if !occ.is_empty() {
            let r = g.report();
            traces.push(json!({
                "type": "scatter3d", "mode": "markers", "name": "scanned obstacles",
                "x": occ.iter().map(|p| p[0]).collect::<Vec<_>>(),
                "y": occ.iter().map(|p| p[1]).collect::<Vec<_>>(),
                "z": occ.iter().map(|p| p[2]).collect::<Vec<_>>(),
                "marker": {"size": 2, "symbol": "square", "color": "rgb(110,40,20)"},
                "hovertemplate": format!(
                    "occupied voxel of {} m<br>x %{{x:.0f}} m, y %{{y:.0f}} m, z %{{z:.0f}} m<extra>{} voxels in {} clusters; paths keep the margin</extra>",
                    g.voxel_m(), r.occupied_voxels, r.clusters.len()
                ),
            }));
        }
    }
    let points = sc.inspection_positions();
    if !points.is_empty() {
        let names: Vec<String> = sc
            .inspection_points
            .iter()
            .enumerate()
            .map(|(i, p)| p.name.clone().unwrap_or_else(|| format!("point {i}")))
            .collect();
        traces.push(json!({
            "type": "scatter3d", "mode": "markers+text", "name": "inspection points",
            "x": points.iter().map(|p| p[0]).collect::<Vec<_>>(),
            "y": points.iter().map(|p| p[1]).collect::<Vec<_>>(),
            "z": points.iter().map(|p| p[2]).collect::<Vec<_>>(),
            "text": names,
            "marker": {"size": 5, "color": "rgb(250,200,0)", "line": {"color": "black", "width": 1}},
            "hovertemplate": "%{text}<br>x %{x:.0f} m, y %{y:.0f} m, altitude %{z:.0f} m<extra></extra>",
        }));
    }
    let palette = [
        "rgb(220,20,60)",
        "rgb(30,90,230)",
        "rgb(255,140,0)",
        "rgb(150,40,200)",
        "rgb(0,150,120)",
        "rgb(20,20,20)",
    ];
    for (k, s) in shown.iter().enumerate() {
        let agl: Vec<f64> = s
            .path
            .iter()
            .map(|p| p[2] - world.terrain.height(p[0], p[1]))
            .collect();
        traces.push(json!({
            "type": "scatter3d", "mode": "lines", "name": s.name,
            "x": s.path.iter().map(|p| p[0]).collect::<Vec<_>>(),
            "y": s.path.iter().map(|p| p[1]).collect::<Vec<_>>(),
            "z": s.path.iter().map(|p| p[2]).collect::<Vec<_>>(),
            "customdata": agl,
            "line": {"color": palette[k % palette.len()], "width": 7},
            "hovertemplate": format!("x %{{x:.0f}} m<br>y %{{y:.0f}} m<br>altitude %{{z:.0f}} m<br>AGL %{{customdata:.0f}} m<extra>{}</extra>", s.summary),
        }));
    }
    traces.extend(coverage_traces(planner, shown));
    let (st, go) = (sc.start.position, sc.goal.position);
    // A start that is the goal (a coverage mission's) is one mark with one label.
    traces.push(if st == go {
        json!({
            "type": "scatter3d", "mode": "markers+text", "name": "start and goal",
            "x": [st[0]], "y": [st[1]], "z": [st[2]],
            "text": ["start and goal"], "marker": {"size": 6, "color": ["green"]},
        })
    } else {
        json!({
            "type": "scatter3d", "mode": "markers+text", "name": "start and goal",
            "x": [st[0], go[0]], "y": [st[1], go[1]], "z": [st[2], go[2]],
            "text": ["start", "goal"], "marker": {"size": 6, "color": ["green", "black"]},
        })
    });
    let span = ((sp.x[1] - sp.x[0]).max(sp.y[1] - sp.y[0])).max(1.0);
    let layout = json!({
        "title": {"text": format!("agripath: {}", sc.name)},
        "scene": {
            "xaxis": {"title": {"text": "x east (m)"}},
            "yaxis": {"title": {"text": "y north (m)"}},
            "zaxis": {"title": {"text": "altitude (m)"}},
            "aspectmode": "manual",
            "aspectratio": {"x": (sp.x[1] - sp.x[0]) / span, "y": (sp.y[1] - sp.y[0]) / span, "z": 0.35},
        },
        "legend": {"title": {"text": "click to show or hide"}},
        "margin": {"l": 0, "r": 0, "t": 40, "b": 0},
    });
    let data = serde_json::to_string(&traces).unwrap_or_else(|_| "[]".into());
    let layout = serde_json::to_string(&layout).unwrap_or_else(|_| "{}".into());
    Ok(format!(
        r#"<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>agripath view: loading</title>
<style>html,body{{margin:0;height:100%}}#view{{width:100%;height:100%}}</style>
<script>window.onerror=function(m){{document.title='agripath view error: '+m;}};</script>
<script>{plotly}</script>
</head><body><div id="view"></div>
<script>
Plotly.newPlot('view', {data}, {layout}, {{responsive: true}}).then(function (gd) {{
  document.title = 'agripath view: ' + gd.data.length + ' traces';
}}).catch(function (e) {{ document.title = 'agripath view error: ' + e; }});
</script></body></html>
"#,
        plotly = PLOTLY.replace("</script", "<\\/script"),
    ))
}

fn points(v: &Value, at: &str) -> Result<Vec<Point>> {
    serde_json::from_value(v.clone())
        .with_context(|| format!("{at}: not a list of [x, y, z] points"))
}

/// `agripath view INPUT`.
pub fn run(args: ViewArgs) -> Result<()> {
    let input = &args.input;
    let (record, record_file, shown, default_out) = if input.is_dir() {
        let summary: Value = serde_json::from_str(
            &agripath_dem::read_text_limited(
                &input.join("summary.json"),
                crate::MAX_RECORD_BYTES,
                "a comparison",
            )
            .with_context(|| {
                format!(
                    "{}: no summary.json (written by compare --out)",
                    input.display()
                )
            })?,
        )
        .with_context(|| format!("{}: summary.json is not JSON", input.display()))?;
        let best: Value = serde_json::from_str(
            &agripath_dem::read_text_limited(
                &input.join("best-paths.json"),
                crate::MAX_RECORD_BYTES,
                "a comparison",
            )
            .with_context(|| {
                format!(
                    "{}: no best-paths.json (written by compare --out)",
                    input.display()
                )
            })?,
        )
        .with_context(|| format!("{}: best-paths.json is not JSON", input.display()))?;
        let mut shown = Vec::new();
        let order: Vec<String> =
            serde_json::from_value(summary["order"].clone()).unwrap_or_default();
        for name in order {
            let b = &best[&name];
            if b.is_null() {
                continue;
            }
            shown.push(Shown {
                summary: format!(
                    "{name}: best of {} runs, cost {:.4}, seed {}",
                    summary["runs"],
                    b["cost"].as_f64().unwrap_or(f64::NAN),
                    b["seed"]
                ),
                path: points(
                    &b["path"],
                    &format!("{}: best-paths.json `{name}.path`", input.display()),
                )?,
                sprayed: Vec::new(),
                name,
            });
        }
        (
            summary,
            input.join("summary.json"),
            shown,
            input.join("view.html"),
        )
    } else {
        let text = agripath_dem::read_text_limited(input, crate::MAX_RECORD_BYTES, "a plan")
            .with_context(|| format!("{}: cannot read", input.display()))?;
        let plan: Value = serde_json::from_str(&text)
            .with_context(|| format!("{}: not a plan (JSON)", input.display()))?;
        let algo = plan["algorithm"].as_str().unwrap_or("plan").to_string();
        let c = &plan["cost"];
        let term = |k: &str| c[k].as_f64().unwrap_or(f64::NAN);
        let shown = vec![Shown {
            summary: format!(
                "{algo}, seed {}: cost {:.4} = length {:.4} + collision {:.4} + threat {:.4} + elevation {:.4} + penalty {:.4}; {:.0} m, {}",
                plan["seed"],
                term("total"),
                term("length"),
                term("collision"),
                term("threat"),
                term("elevation"),
                term("penalty"),
                plan["length_m"].as_f64().unwrap_or(f64::NAN),
                if plan["feasible"] == true { "feasible" } else { "NOT feasible" }
            ),
            path: points(&plan["path"], &format!("{}: key `path`", input.display()))?,
            sprayed: plan["coverage"]["fields"]
                .as_array()
                .into_iter()
                .flatten()
                .flat_map(|f| f["spray_segments"].as_array().cloned().unwrap_or_default())
                .filter_map(|r| Some([r[0].as_u64()? as usize, r[1].as_u64()? as usize]))
                .collect(),
            name: algo,
        }];
        (plan, input.clone(), shown, input.with_extension("html"))
    };
    let planner = crate::export::saved_planner(&record_file, &record, args.scenario.as_deref())?;
    if planner.problem().is_none() {
        bail!(
            "{}: spso2021 scenarios are in pixel units and have no 3D view",
            planner.scenario().name
        );
    }
    let path = args.output.unwrap_or(default_out);
    let mut out = crate::output::Outputs::new();
    write(&mut out, &path, &planner, &shown)?;
    out.commit()?;
    eprintln!("wrote {}", path.display());
    Ok(())
}

/// Stages the page as `path` among the run's outputs.
pub fn write(
    out: &mut crate::output::Outputs,
    path: &Path,
    planner: &Planner,
    shown: &[Shown],
) -> Result<()> {
    out.write_path(path, page(planner, shown)?.as_bytes())
}
