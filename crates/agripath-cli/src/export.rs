//! `agripath export` and `plan --export`: thinned waypoints checked segment by segment, then
//! written in a ground station's format.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use agripath::geo::GeoFrame;
use agripath::path::Point;
use agripath::waypoints::{self, ThinSpec};
use agripath::{Planner, Scenario};
use agripath_export::{AltitudeFrame, Firmware, Mission, MissionOptions, Vehicle};
use anyhow::{bail, Context, Result};
use clap::ValueEnum;

/// Export formats.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// QGroundControl .plan (JSON).
    QgcPlan,
    /// QGC WPL 110 text (Mission Planner, MAVProxy).
    Wpl,
    /// KML 2.2.
    Kml,
    /// GeoJSON (RFC 7946).
    Geojson,
    /// CSV of every path sample.
    Csv,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Altitude {
    Amsl,
    Relative,
    Terrain,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Home {
    /// `[geo] home`, the local frame's origin.
    Geo,
    /// The ground under the start, where the vehicle takes off.
    Start,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Autopilot {
    Ardupilot,
    Px4,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Airframe {
    Multirotor,
    FixedWing,
}

/// How the mission is written.
#[derive(clap::Args)]
pub struct MissionArgs {
    /// Altitude frame of mission items: amsl (frame 0), relative to home (3) or terrain
    /// (10, ArduPilot only).
    #[arg(long, value_enum, default_value = "amsl")]
    altitude: Altitude,
    /// The home position written (planned home, WPL item 0) and that relative altitudes
    /// are measured from: `geo` (`[geo] home`) or `start` (the ground under the start,
    /// where the vehicle is armed).
    #[arg(long, value_enum, default_value = "geo")]
    home: Home,
    /// Autopilot of the mission file.
    #[arg(long, value_enum, default_value = "ardupilot")]
    firmware: Autopilot,
    /// Airframe.
    #[arg(long, value_enum, default_value = "multirotor")]
    vehicle: Airframe,
    /// Cruise speed, m/s.
    #[arg(long, default_value_t = 10.0)]
    cruise_speed: f64,
    /// Hover speed, m/s.
    #[arg(long, default_value_t = 5.0)]
    hover_speed: f64,
    /// Start with a takeoff item.
    #[arg(long)]
    takeoff: bool,
    /// End with return-to-launch.
    #[arg(long)]
    rtl: bool,
    /// Largest distance of a dropped path sample from the waypoint line, metres.
    #[arg(long, default_value_t = 5.0)]
    tolerance: f64,
    /// Most waypoints.
    #[arg(long, default_value_t = 500)]
    max_waypoints: usize,
}

/// `agripath export`.
#[derive(clap::Args)]
pub struct ExportArgs {
    /// A plan written by `agripath plan --format json` or `--out`.
    plan: PathBuf,
    /// The format.
    #[arg(long, value_enum)]
    to: Format,
    /// The output file.
    #[arg(long, short)]
    output: PathBuf,
    /// The plan's scenario file or built-in name (default: the name in the plan).
    #[arg(long)]
    scenario: Option<String>,
    #[command(flatten)]
    mission: MissionArgs,
}

/// Refuses scenarios without a geographic anchor, saying what to add.
pub fn check_exportable(s: &Scenario) -> Result<()> {
    if s.geo.is_none() {
        bail!(
            "scenario `{}` has no [geo] table, so its local frame has no place on the Earth; add\n  [geo]\n  home = [latitude, longitude, altitude_amsl_m]\nto export it",
            s.name
        );
    }
    Ok(())
}

/// A mission file rendered in memory, ready to write.
pub struct Rendered {
    text: String,
    summary: String,
}

/// The files of one export: one per flight (a mission split into flights is flown one
/// battery at a time, each flight a mission of its own from the start back to it).
pub struct Flights(Vec<Rendered>);

impl Flights {
    /// Writes the files whole (all or none): `file` itself for one flight, else
    /// `STEM-flight-K.EXT` beside it for flight K = 1, 2, ...; says what each holds.
    pub fn write(&self, file: &Path) -> Result<()> {
        let names = flight_files(file, self.0.len())?;
        let dir = match file.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => std::path::PathBuf::from("."),
        };
        crate::output::prepare_dir(&dir)?;
        let all: Vec<(&str, &[u8])> = names
            .iter()
            .zip(&self.0)
            .map(|(n, r)| (n.as_str(), r.text.as_bytes()))
            .collect();
        crate::output::write_all_bytes(&dir, &all)?;
        for (n, r) in names.iter().zip(&self.0) {
            eprintln!("wrote {}: {}", dir.join(n).display(), r.summary);
        }
        Ok(())
    }
}

/// The file names of `count` flights exported to `file` (see [`Flights::write`]).
fn flight_files(file: &Path, count: usize) -> Result<Vec<String>> {
    let name = file
        .file_name()
        .and_then(|n| n.to_str())
        .with_context(|| format!("{}: not a file name", file.display()))?;
    if count == 1 {
        return Ok(vec![name.to_string()]);
    }
    let (stem, ext) = match name.rsplit_once('.') {
        Some((s, e)) if !s.is_empty() => (s, format!(".{e}")),
        _ => (name, String::new()),
    };
    Ok((1..=count)
        .map(|k| format!("{stem}-flight-{k}{ext}"))
        .collect())
}

/// Joins consecutive legs' paths (each starting where the last ended) into one.
pub fn join_paths<'a>(paths: impl IntoIterator<Item = &'a [Point]>) -> Vec<Point> {
    let mut out: Vec<Point> = Vec::new();
    for p in paths {
        let skip = usize::from(!out.is_empty() && out.last() == p.first());
        out.extend_from_slice(&p[skip..]);
    }
    out
}

/// Thins, checks and renders each flight's path (a single plan is one flight), writing
/// nothing: every way an export can be refused is met here, for every flight.
pub fn render_flights(
    planner: &Planner,
    flights: &[Vec<Point>],
    feasible: bool,
    format: Format,
    o: &MissionArgs,
) -> Result<Flights> {
    let mut out = Vec::with_capacity(flights.len());
    for (k, path) in flights.iter().enumerate() {
        let r = render(planner, path, feasible, format, o).map_err(|e| {
            if flights.len() > 1 {
                e.context(format!("flight {} of {}", k + 1, flights.len()))
            } else {
                e
            }
        })?;
        out.push(r);
    }
    Ok(Flights(out))
}

/// Thins and checks `path` and renders it as `format`, writing nothing: every way an export
/// can be refused is met here, before any file of a run is written.
pub fn render(
    planner: &Planner,
    path: &[Point],
    feasible: bool,
    format: Format,
    o: &MissionArgs,
) -> Result<Rendered> {
    let sc = planner.scenario();
    check_exportable(sc)?;
    if !feasible {
        bail!("the plan is not feasible; only feasible plans are exported (see its violations)");
    }
    if !(o.tolerance.is_finite() && o.tolerance >= 0.0) {
        bail!("--tolerance: must be 0 or more metres");
    }
    if o.max_waypoints < 2 {
        bail!("--max-waypoints: must be at least 2");
    }
    let geo = sc.geo.clone().context("no [geo] table")?;
    let frame = GeoFrame::new(geo);
    let cost = &planner.problem().cost;
    let spacing = sc.planner.sample_spacing_m;
    // A mission's inspection points and returns to the start stay waypoints.
    let mut marks = sc.inspection_positions();
    marks.push(sc.start.position);
    let pinned: Vec<usize> = (0..path.len())
        .filter(|&i| marks.contains(&path[i]))
        .collect();
    let thinned = waypoints::thin_keeping(
        cost,
        path,
        spacing,
        ThinSpec {
            tolerance_m: o.tolerance,
            max_waypoints: o.max_waypoints,
        },
        &pinned,
    )?;
    let terrain = &cost.world.terrain;
    let ground = |p: &Point| terrain.height(p[0], p[1]);
    let waypoint_ground: Vec<f64> = thinned.points.iter().map(ground).collect();
    let sample_ground: Vec<f64> = path.iter().map(ground).collect();
    // Keep-out zones: the scenario's cylinders and the scanned obstacles' clusters.
    let mut keep_out = sc.threats.cylinders.clone();
    if let Some(g) = sc.obstacles.as_ref().and_then(|o| o.grid.as_ref()) {
        keep_out.extend(
            g.report()
                .clusters
                .iter()
                .map(|c| agripath::world::Cylinder {
                    center: c.center,
                    radius_m: c.radius_m,
                    top_m: Some(c.top_m),
                }),
        );
    }
    // An inspection point's loiter time becomes a hold there.
    let holds: Vec<(Point, f64)> = sc
        .inspection_positions()
        .into_iter()
        .zip(sc.inspection_points.iter().map(|p| p.loiter_s))
        .filter(|&(_, s)| s > 0.0)
        .collect();
    let hold_s: Vec<f64> = thinned
        .points
        .iter()
        .map(|w| holds.iter().find(|(p, _)| p == w).map_or(0.0, |&(_, s)| s))
        .collect();
    let start = sc.start.position;
    let home = match o.home {
        Home::Geo => frame.spec().home,
        Home::Start => frame.to_wgs84([start[0], start[1], ground(&start)]),
    };
    let mission = Mission {
        name: &sc.name,
        frame: &frame,
        home,
        waypoints: &thinned.points,
        waypoint_ground: &waypoint_ground,
        hold_s: &hold_s,
        samples: path,
        sample_ground: &sample_ground,
        cylinders: &keep_out,
    };
    let options = MissionOptions {
        firmware: match o.firmware {
            Autopilot::Ardupilot => Firmware::ArduPilot,
            Autopilot::Px4 => Firmware::Px4,
        },
        vehicle: match o.vehicle {
            Airframe::Multirotor => Vehicle::Multirotor,
            Airframe::FixedWing => Vehicle::FixedWing,
        },
        altitude: match o.altitude {
            Altitude::Amsl => AltitudeFrame::Amsl,
            Altitude::Relative => AltitudeFrame::RelativeHome,
            Altitude::Terrain => AltitudeFrame::Terrain,
        },
        cruise_speed: o.cruise_speed,
        hover_speed: o.hover_speed,
        takeoff: o.takeoff,
        rtl: o.rtl,
    };
    let text = match format {
        Format::QgcPlan => agripath_export::qgc_plan(&mission, &options)?,
        Format::Wpl => agripath_export::wpl(&mission, &options)?,
        Format::Kml => agripath_export::kml(&mission),
        Format::Geojson => agripath_export::geojson(&mission),
        Format::Csv => agripath_export::csv(&mission),
    };
    let mut summary = format!(
        "{} waypoints from {} samples ({} added so that every straight segment keeps the clearance and pitch limits)",
        thinned.points.len(),
        path.len(),
        thinned.added_for_safety
    );
    // Relative altitudes are above home's altitude: an autopilot armed on ground at
    // another altitude flies them that much higher or lower. Say so when the launch point
    // under the start is not at home's altitude.
    if options.altitude == AltitudeFrame::RelativeHome
        && matches!(format, Format::QgcPlan | Format::Wpl)
    {
        let launch_amsl = frame.amsl(ground(&start));
        let home_amsl = home[2];
        if (launch_amsl - home_amsl).abs() > 1.0 {
            let _ = write!(
                summary,
                "; note: altitudes are relative to [geo] home at {home_amsl:.1} m AMSL, but the ground under the start is at {launch_amsl:.1} m AMSL: arm the vehicle at home's altitude, or use --home start, --altitude amsl or terrain"
            );
        }
    }
    Ok(Rendered { text, summary })
}

/// `agripath export PLAN.json --to FORMAT -o FILE`.
pub fn run(args: ExportArgs) -> Result<()> {
    let text = std::fs::read_to_string(&args.plan)
        .with_context(|| format!("{}: cannot read the plan", args.plan.display()))?;
    let plan: serde_json::Value = serde_json::from_str(&text)
        .with_context(|| format!("{}: not a plan (JSON)", args.plan.display()))?;
    let name = match &args.scenario {
        Some(s) => s.clone(),
        None => plan["scenario"]
            .as_str()
            .map(str::to_string)
            .with_context(|| {
                format!(
                    "{}: no `scenario` key; give --scenario",
                    args.plan.display()
                )
            })?,
    };
    let path: Vec<Point> = serde_json::from_value(plan["path"].clone()).with_context(|| {
        format!(
            "{}: key `path`: not a list of [x, y, z] points",
            args.plan.display()
        )
    })?;
    if path.len() < 2 {
        bail!("{}: key `path`: fewer than two points", args.plan.display());
    }
    let feasible = plan["feasible"].as_bool().unwrap_or(false);
    // A mission split into flights: each flight's legs, joined.
    let flights: Vec<Vec<Point>> = match plan["mission"]["flights"].as_array() {
        Some(fl) if fl.len() > 1 => {
            let legs: Vec<Vec<Point>> = plan["legs"]
                .as_array()
                .map(|ls| {
                    ls.iter()
                        .map(|l| serde_json::from_value(l["plan"]["path"].clone()))
                        .collect::<Result<_, _>>()
                })
                .transpose()
                .ok()
                .flatten()
                .with_context(|| {
                    format!(
                        "{}: key `legs`: each leg needs `plan.path`, a list of [x, y, z] points",
                        args.plan.display()
                    )
                })?;
            let mut out = Vec::new();
            for (k, f) in fl.iter().enumerate() {
                let key = format!("{}: key `mission.flights[{k}].legs`", args.plan.display());
                let idx: Vec<usize> = serde_json::from_value(f["legs"].clone())
                    .ok()
                    .filter(|v: &Vec<usize>| !v.is_empty())
                    .with_context(|| format!("{key}: not a list of leg numbers"))?;
                if let Some(i) = idx.iter().find(|&&i| i >= legs.len()) {
                    bail!("{key}: names leg {i}, but `legs` holds {}", legs.len());
                }
                out.push(join_paths(idx.iter().map(|&i| legs[i].as_slice())));
            }
            out
        }
        _ => vec![path],
    };
    let scenario = agripath_scenario::resolve(&name)?;
    if scenario.cost.model == agripath::CostKind::Spso2021 {
        bail!("{name}: spso2021 scenarios are in pixel units and cannot be exported");
    }
    let planner = Planner::new(scenario).map_err(|e| anyhow::anyhow!("{name}: {e}"))?;
    render_flights(&planner, &flights, feasible, args.to, &args.mission)?.write(&args.output)
}
