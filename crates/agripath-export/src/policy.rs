//! The export policy: what may be written, and how a plan becomes files. Only feasible plans
//! of the flight model with a geographic anchor are exported; every flight's path is
//! thinned to waypoints and every straight segment between them re-checked by the cost
//! model (waypoints added until each passes) before anything is rendered; inspection points
//! and returns to the start stay waypoints and hold for their loiter time; the scenario's
//! keep-out cylinders and the scanned obstacles' clusters become keep-out zones; a mission
//! split into flights becomes one file per flight. The CLI writes what [`render`] returns
//! and nothing else, so a library user cannot write a file the CLI would refuse.

use std::fmt::Write as _;

use agripath::geo::GeoFrame;
use agripath::model::waypoints;
use agripath::model::waypoints::{ThinError, ThinSpec};
use agripath::path::Point;
use agripath::report::mission::FlightPath;
use agripath::{Outcome, Planner, Scenario};

use crate::{AltitudeFrame, ExportError, FileOptions, FlightFile};

/// The file formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// QGroundControl `.plan` (JSON).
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

/// Which position is written as home, and that relative altitudes are measured from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Home {
    /// `[geo] home`, the local frame's origin.
    Geo,
    /// The ground under the start, where the vehicle takes off.
    Start,
}

/// Everything an export is asked for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExportOptions {
    /// The file format.
    pub format: Format,
    /// Autopilot, airframe, altitude frame, speeds, takeoff and return.
    pub file: FileOptions,
    /// The home position.
    pub home: Home,
    /// Largest distance of a dropped path sample from the waypoint line, metres.
    pub tolerance_m: f64,
    /// Most waypoints per flight.
    pub max_waypoints: usize,
    /// Write relative altitudes even when the ground under the start is not at home's
    /// altitude (the vehicle, armed there, then flies every item that much off).
    pub allow_home_offset: bool,
    /// Write the file even when `[geo] home`'s altitude disagrees with the modelled ground
    /// under it by more than [`DATUM_TOLERANCE_M`] (refused otherwise: the terrain model's
    /// datum is then wrong, and the file's altitudes with it).
    pub allow_datum_mismatch: bool,
}

/// Largest disagreement between `[geo] home`'s altitude and the modelled ground under it
/// (metres) that an export accepts without `allow_datum_mismatch`.
pub const DATUM_TOLERANCE_M: f64 = 5.0;

/// Where the modelled ground was compared with `[geo] home`'s altitude.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DatumAt {
    /// Under home itself, the local frame's origin (inside the planning space).
    Home,
    /// Under the start (home's position lies outside the planning space).
    Start,
}

/// `[geo] home`'s altitude against the modelled ground: the evidence that the terrain
/// model's altitudes (`terrain.base_m`, the mountains or a DEM, plus `geo.datum_amsl_m`)
/// are altitudes above mean sea level.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Datum {
    /// `[geo] home`'s altitude, metres AMSL.
    pub home_amsl_m: f64,
    /// `geo.datum_amsl_m`: the AMSL altitude of local z = 0.
    pub datum_amsl_m: f64,
    /// The modelled ground (local z) where it was compared.
    pub ground_z_m: f64,
    /// The modelled ground in AMSL (`ground_z_m + datum_amsl_m`).
    pub ground_amsl_m: f64,
    /// Where.
    pub at: DatumAt,
    /// The modelled ground under the start, metres AMSL.
    pub start_ground_amsl_m: f64,
}

impl Datum {
    /// `[geo] home`'s altitude less the modelled ground: how much higher the real ground is
    /// than the model says (when home's altitude is right).
    pub fn offset_m(&self) -> f64 {
        self.home_amsl_m - self.ground_amsl_m
    }

    /// Whether the two agree within [`DATUM_TOLERANCE_M`].
    pub fn agrees(&self) -> bool {
        self.offset_m().abs() <= DATUM_TOLERANCE_M
    }

    /// The place compared, for messages.
    pub fn place(&self) -> &'static str {
        match self.at {
            DatumAt::Home => "under [geo] home (the local origin)",
            DatumAt::Start => "under the start ([geo] home lies outside the planning space)",
        }
    }

    /// What a person should set, for messages.
    pub fn remedy(&self) -> String {
        let set = self.datum_amsl_m + self.offset_m();
        format!(
            "set geo.datum_amsl_m = {} (local z 0 at that altitude AMSL), shift terrain.base_m by {:+.1} m, or give a DEM in metres AMSL, so that the ground {} is at home's altitude",
            agripath::fmt::num(round1(set)),
            self.offset_m(),
            match self.at {
                DatumAt::Home => "under home",
                DatumAt::Start => "under the start",
            }
        )
    }
}

/// The datum of a scenario with `[geo]`: `[geo] home`'s altitude against the modelled
/// ground under home (or under the start, where home lies outside the planning space);
/// `None` without `[geo]` or for the pixel-unit `spso2021` model.
pub fn datum(planner: &Planner) -> Option<Datum> {
    let sc = planner.scenario();
    let geo = sc.geo.as_ref()?;
    let terrain = &planner.problem()?.cost.world.terrain;
    let sp = sc.space;
    let inside = sp.x[0] <= 0.0 && 0.0 <= sp.x[1] && sp.y[0] <= 0.0 && 0.0 <= sp.y[1];
    let start = sc.start.position;
    let (at, ground_z_m) = if inside {
        (DatumAt::Home, terrain.height(0.0, 0.0))
    } else {
        (DatumAt::Start, terrain.height(start[0], start[1]))
    };
    Some(Datum {
        home_amsl_m: geo.home[2],
        datum_amsl_m: geo.datum_amsl_m,
        ground_z_m,
        ground_amsl_m: ground_z_m + geo.datum_amsl_m,
        at,
        start_ground_amsl_m: terrain.height(start[0], start[1]) + geo.datum_amsl_m,
    })
}

impl Default for ExportOptions {
    fn default() -> Self {
        Self {
            format: Format::QgcPlan,
            file: FileOptions::default(),
            home: Home::Geo,
            tolerance_m: 5.0,
            max_waypoints: 500,
            allow_home_offset: false,
            allow_datum_mismatch: false,
        }
    }
}

/// Why a plan cannot be exported.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Refused {
    /// No `[geo]` table: the local frame has no place on the Earth.
    #[error("scenario `{0}` has no [geo] table, so its local frame has no place on the Earth; add\n  [geo]\n  home = [latitude, longitude, altitude_amsl_m]\nto export it")]
    NoAnchor(String),
    /// The `spso2021` model works in DEM pixels.
    #[error("spso2021 scenarios are in pixel units and cannot be exported")]
    PixelUnits,
    /// Only feasible plans are exported.
    #[error("the plan is not feasible; only feasible plans are exported (see its violations)")]
    Infeasible,
    /// An option out of range.
    #[error("{0}")]
    Option(String),
    /// Thinning could not keep every segment within the rules.
    #[error(transparent)]
    Thin(#[from] ThinError),
    /// The writer refused.
    #[error(transparent)]
    File(#[from] ExportError),
    /// The path itself breaks a rule of the scenario (a saved plan that does not match it).
    #[error("the path {0}; only a path that keeps every rule of its scenario is exported")]
    Path(String),
    /// The file's altitudes disagree with the ground: `[geo] home`'s altitude is not the
    /// modelled ground's, or a waypoint would lie below the ground.
    #[error("{0}")]
    Ground(String),
    /// One flight of several was refused.
    #[error("flight {flight} of {flights}: {reason}")]
    Flight {
        /// 1-based flight.
        flight: usize,
        /// Flights in all.
        flights: usize,
        /// Why.
        reason: Box<Refused>,
    },
}

/// A file rendered in memory, ready to write.
#[derive(Debug, Clone, PartialEq)]
pub struct Rendered {
    /// The file's text.
    pub text: String,
    /// What it holds, for a person.
    pub summary: String,
}

/// Refuses a scenario that cannot be exported at all (before planning it, say).
pub fn check_exportable(s: &Scenario) -> Result<(), Refused> {
    if s.cost.model == agripath::CostKind::Spso2021 {
        return Err(Refused::PixelUnits);
    }
    if s.geo.is_none() {
        return Err(Refused::NoAnchor(s.name.clone()));
    }
    Ok(())
}

/// Renders a planned outcome: one file per flight (a single plan is one flight).
pub fn render(
    planner: &Planner,
    outcome: &Outcome,
    o: &ExportOptions,
) -> Result<Vec<Rendered>, Refused> {
    render_flights(
        planner,
        &outcome.flights(),
        outcome.plan().measured.feasible,
        o,
    )
}

/// Renders the given flights' paths of a plan whose feasibility is `feasible` (a saved
/// plan read back), writing nothing: every way an export can be refused is met here, for
/// every flight, before any file is written.
pub fn render_flights(
    planner: &Planner,
    flights: &[FlightPath],
    feasible: bool,
    o: &ExportOptions,
) -> Result<Vec<Rendered>, Refused> {
    let mut out = Vec::with_capacity(flights.len());
    check_exportable(planner.scenario())?;
    check_options(o)?;
    if !feasible {
        return Err(Refused::Infeasible);
    }
    // A mission's flights must visit every inspection point between them.
    let sc = planner.scenario();
    for (i, p) in sc.inspection_positions().iter().enumerate() {
        if !flights.iter().any(|f| f.path.contains(p)) {
            return Err(Refused::Path(format!(
                "does not pass through inspection_points[{i}] at ({:.1}, {:.1}, {:.1})",
                p[0], p[1], p[2]
            )));
        }
    }
    let datum = home_check(planner, flights, o)?;
    for (k, flight) in flights.iter().enumerate() {
        let last = k + 1 == flights.len();
        let r = check_flight(planner, &flight.path, last)
            .and_then(|()| check_needs(planner, flight))
            .and_then(|()| render_one(planner, flight, feasible, &datum, o))
            .map_err(|e| {
                if flights.len() > 1 {
                    Refused::Flight {
                        flight: k + 1,
                        flights: flights.len(),
                        reason: Box::new(e),
                    }
                } else {
                    e
                }
            })?;
        out.push(r);
    }
    Ok(out)
}

/// The file names of `count` flights exported to a file named `name`: `name` itself for
/// one flight, else `STEM-flight-K.EXT` for flight K = 1, 2, ...
pub fn flight_file_names(name: &str, count: usize) -> Vec<String> {
    if count == 1 {
        return vec![name.to_string()];
    }
    let (stem, ext) = match name.rsplit_once('.') {
        Some((s, e)) if !s.is_empty() => (s, format!(".{e}")),
        _ => (name, String::new()),
    };
    (1..=count)
        .map(|k| format!("{stem}-flight-{k}{ext}"))
        .collect()
}

/// Checks a flight's whole path against every rule, with bounded work per segment (a
/// saved plan may be forged or belong to another scenario): at least two points, every
/// coordinate finite and inside the space, from the start to the goal (or back to the start,
/// for a mission's flight), no longer than a flight's range, and every straight segment
/// between consecutive points feasible by the cost model.
pub fn check_flight(planner: &Planner, path: &[Point], last: bool) -> Result<(), Refused> {
    let sc = planner.scenario();
    let bad = |why: String| Err(Refused::Path(why));
    if path.len() < 2 {
        return bad("has fewer than two points".into());
    }
    // A point for a message, every coordinate through the number formatter (a forged
    // plan's 1e308 is not printed in 309 digits).
    let at = |p: &Point| {
        use agripath::fmt::num;
        format!(
            "({}, {}, {})",
            num(round1(p[0])),
            num(round1(p[1])),
            num(round1(p[2]))
        )
    };
    let sp = sc.space;
    for (i, p) in path.iter().enumerate() {
        if p.iter().any(|v| !v.is_finite()) {
            return bad(format!("point {i} is not finite"));
        }
        let inside = (0..3).all(|k| {
            let r = [sp.x, sp.y, sp.z][k];
            p[k] >= r[0] && p[k] <= r[1]
        });
        if !inside {
            return bad(format!(
                "point {i} {} lies outside the planning space",
                at(p)
            ));
        }
    }
    let near = |a: Point, b: Point| (0..3).all(|k| (a[k] - b[k]).abs() <= 1e-6);
    let (start, goal) = (sc.start.position, sc.goal.position);
    if !near(path[0], start) {
        return bad(format!(
            "starts at {}, not at the scenario's start {}",
            at(&path[0]),
            at(&start)
        ));
    }
    let end = path[path.len() - 1];
    let mission = !sc.inspection_points.is_empty();
    let ends_ok = if mission {
        near(end, start) || (last && !sc.mission.return_to_start && near(end, goal))
    } else {
        near(end, goal)
    };
    if !ends_ok {
        return bad(format!(
            "ends at {}, not at the {}",
            at(&end),
            if mission {
                "start (or the goal)"
            } else {
                "goal"
            }
        ));
    }
    let length = agripath::path::length(path);
    let range = if mission {
        sc.flight_range_m()
    } else {
        sc.uav.max_path_m
    };
    if length > range * (1.0 + 1e-9) {
        return bad(format!(
            "is {length:.0} m long, more than the {range:.0} m a flight may fly"
        ));
    }
    let Some(problem) = planner.problem() else {
        return Err(Refused::PixelUnits);
    };
    let spacing = sc.planner.sample_spacing_m;
    let mut scratch = agripath::model::cost::Scratch::default();
    for (i, w) in path.windows(2).enumerate() {
        // Inside the space, a segment holds at most diagonal / spacing samples.
        if !waypoints::segment_ok(&problem.cost, w[0], w[1], spacing, &mut scratch) {
            return bad(format!(
                "breaks a rule between points {i} and {} (terrain, height band, ceiling, keep-out zones, obstacles or pitch)",
                i + 1
            ));
        }
    }
    Ok(())
}

/// A flight's battery and tank, re-counted from its path ([`agripath::mission::flight_needs`]):
/// refused when it needs more energy than the battery holds above its reserve, or sprays
/// and drops more cargo than it takes off with (a saved plan's flights may have been
/// merged, repeated or edited since planning).
fn check_needs(planner: &Planner, flight: &FlightPath) -> Result<(), Refused> {
    use agripath::fmt::num;
    let n = agripath::mission::flight_needs(planner.legs(), flight).map_err(Refused::Path)?;
    if let (Some(e), Some(b)) = (n.energy_wh, n.budget_wh) {
        if e > b * (1.0 + 1e-6) + 1e-3 {
            return Err(Refused::Path(format!(
                "needs {} Wh of the battery, more than the {} Wh it may use above its reserve ([uav.energy]); plan again rather than merge or edit flights",
                num(e.round()),
                num(b.round())
            )));
        }
    }
    if n.payload_kg > n.cargo_kg * (1.0 + 1e-6) + 1e-6 {
        return Err(Refused::Path(format!(
            "sprays and drops {} kg, more than the {} kg of cargo it takes off with (uav.cargo_kg); plan again rather than merge or edit flights",
            num((n.payload_kg * 100.0).round() / 100.0),
            num(n.cargo_kg)
        )));
    }
    Ok(())
}

/// Most waypoints a flight file may be asked for (a ground station's mission holds a few
/// thousand items at most).
pub const MAX_WAYPOINTS: usize = 10_000;

/// Every number of the export options within its range: the thinning tolerance 0 to
/// 1,000 m, 2 to [`MAX_WAYPOINTS`] waypoints, speeds above 0 and at most 150 m/s, a servo
/// output 1 to 32 with pulses of 500 to 2,500 µs.
pub fn check_options(o: &ExportOptions) -> Result<(), Refused> {
    use agripath::fmt::num;
    let bad = |text: String| Err(Refused::Option(text));
    if !(o.tolerance_m.is_finite() && (0.0..=1_000.0).contains(&o.tolerance_m)) {
        return bad(format!(
            "--tolerance: must be between 0 and 1000 metres, got {}",
            num(o.tolerance_m)
        ));
    }
    if !(2..=MAX_WAYPOINTS).contains(&o.max_waypoints) {
        return bad(format!(
            "--max-waypoints: must be between 2 and {MAX_WAYPOINTS}, got {}",
            o.max_waypoints
        ));
    }
    for (flag, v) in [
        ("--cruise-speed", o.file.cruise_speed),
        ("--hover-speed", o.file.hover_speed),
    ] {
        if !(v.is_finite() && v > 0.0 && v <= 150.0) {
            return bad(format!(
                "{flag}: must be greater than 0 and at most 150 m/s, got {}",
                num(v)
            ));
        }
    }
    if let crate::Sprayer::Servo {
        channel,
        on_pwm,
        off_pwm,
    } = o.file.sprayer
    {
        if !(1..=32).contains(&channel) {
            return bad(format!(
                "--servo-channel: must be between 1 and 32, got {channel}"
            ));
        }
        for (flag, v) in [("--servo-on-pwm", on_pwm), ("--servo-off-pwm", off_pwm)] {
            if !(500..=2500).contains(&v) {
                return bad(format!("{flag}: must be between 500 and 2500 µs, got {v}"));
            }
        }
    }
    Ok(())
}

/// The ground speed from each kept waypoint (`kept`: indices into the flight's path) to the
/// next: a field's spraying speed (`speed_mps`, else the cruise speed) along its sprayed
/// ranges and the turns and connections between two of them (its in-field leg, flown at
/// that speed as the energy model flies it), the cruise speed on the transits.
fn planned_speeds(planner: &Planner, flight: &FlightPath, kept: &[usize]) -> Vec<f64> {
    let path = flight.path.as_slice();
    let cruise = planner.scenario().mission.cruise_speed_mps;
    let fields = agripath::mission::coverage::fields(planner.legs());
    let mut ranges: Vec<([usize; 2], Option<usize>)> = flight
        .spray
        .iter()
        .filter(|r| r[0] < r[1] && r[1] < path.len())
        .map(|&r| (r, agripath::mission::coverage::field_of(&fields, path, r)))
        .collect();
    ranges.sort_by_key(|(r, _)| r[0]);
    let field_speed = |f: Option<usize>| f.map_or(cruise, |f| fields[f].spec.speed_or(cruise));
    let speed_at = |a: usize, b: usize| -> f64 {
        if let Some((_, f)) = ranges.iter().find(|(r, _)| r[0] <= a && b <= r[1]) {
            return field_speed(*f);
        }
        // Between two sprayed ranges of one field: a turn or a way inside it.
        ranges
            .windows(2)
            .find(|w| w[0].0[1] <= a && b <= w[1].0[0])
            .filter(|w| w[0].1.is_some() && w[0].1 == w[1].1)
            .map_or(cruise, |w| field_speed(w[0].1))
    };
    (0..kept.len())
        .map(|i| match kept.get(i + 1) {
            Some(&b) => speed_at(kept[i], b),
            None => cruise,
        })
        .collect()
}

fn render_one(
    planner: &Planner,
    flight: &FlightPath,
    feasible: bool,
    datum: &Datum,
    o: &ExportOptions,
) -> Result<Rendered, Refused> {
    let path = flight.path.as_slice();
    let sc = planner.scenario();
    check_exportable(sc)?;
    let Some(problem) = planner.problem() else {
        return Err(Refused::PixelUnits);
    };
    if !feasible {
        return Err(Refused::Infeasible);
    }
    let Some(geo) = sc.geo.clone() else {
        return Err(Refused::NoAnchor(sc.name.clone()));
    };
    let frame = GeoFrame::new(geo);
    let cost = &problem.cost;
    let spacing = sc.planner.sample_spacing_m;
    // A mission's inspection points and returns to the start stay waypoints.
    let mut marks = sc.inspection_positions();
    marks.push(sc.start.position);
    // So do a coverage pattern's points (swath ends, the points that follow the terrain).
    let mut pinned: Vec<usize> = (0..path.len())
        .filter(|&i| marks.contains(&path[i]))
        .collect();
    pinned.extend(flight.keep.iter().copied().filter(|&i| i < path.len()));
    for r in &flight.spray {
        pinned.extend(r.iter().copied().filter(|&i| i < path.len()));
    }
    pinned.sort_unstable();
    pinned.dedup();
    let thinned = waypoints::thin_keeping(
        cost,
        path,
        spacing,
        ThinSpec {
            tolerance_m: o.tolerance_m,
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
    if let Some(g) = &sc.data.obstacles {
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
    // The sprayer: on for a point's hold where it takes a dose, and along a leg flown to a
    // point that is sprayed on the way in (from the waypoint before, up to the next place).
    let positions = sc.inspection_positions();
    let point_at = |w: &Point| positions.iter().position(|p| p == w);
    let spray: Vec<crate::Spray> = (0..thinned.points.len())
        .map(|i| {
            let w = &thinned.points[i];
            let next_place = thinned.points[i + 1..]
                .iter()
                .find(|q| marks.contains(q))
                .and_then(point_at);
            // A coverage swath: the path from this waypoint to the next lies in a spray range.
            let swath = i + 1 < thinned.indices.len() && {
                let (a, b) = (thinned.indices[i], thinned.indices[i + 1]);
                flight.spray.iter().any(|r| r[0] <= a && b <= r[1])
            };
            crate::Spray {
                during_hold: point_at(w).is_some_and(|p| sc.inspection_points[p].payload_kg > 0.0),
                after: swath
                    || next_place.is_some_and(|p| sc.inspection_points[p].spray_kg_per_km > 0.0),
            }
        })
        .collect();
    let spray = if spray.iter().any(|s| s.during_hold || s.after) {
        spray
    } else {
        Vec::new()
    };
    let speed_mps = planned_speeds(planner, flight, &thinned.indices);
    let start = sc.start.position;
    let home = match o.home {
        Home::Geo => frame.spec().home,
        Home::Start => frame.to_wgs84([start[0], start[1], ground(&start)]),
    };
    let file = FlightFile {
        name: &sc.name,
        frame: &frame,
        home,
        waypoints: &thinned.points,
        waypoint_ground: &waypoint_ground,
        hold_s: &hold_s,
        samples: path,
        sample_ground: &sample_ground,
        cylinders: &keep_out,
        spray: &spray,
        speed_mps: &speed_mps,
    };
    // Relative altitudes are above home's altitude: an autopilot armed on ground at
    // another altitude flies every item that much higher or lower. Refused unless asked.
    let relative = o.file.altitude == AltitudeFrame::RelativeHome
        && matches!(o.format, Format::QgcPlan | Format::Wpl);
    let launch_amsl = frame.amsl(ground(&start));
    let offset = launch_amsl - home[2];
    if relative && offset.abs() > 1.0 && !o.allow_home_offset {
        return Err(Refused::Option(format!(
            "--altitude relative: the altitudes would be above [geo] home at {:.1} m AMSL, but the vehicle is armed on the ground under the start at {launch_amsl:.1} m AMSL, {:.1} m {}: every item would be flown {:.1} m {} than planned; use --home start (relative to the start's ground), --altitude amsl or terrain, or --allow-home-offset to write it anyway",
            home[2],
            offset.abs(),
            if offset > 0.0 { "higher" } else { "lower" },
            offset.abs(),
            if offset > 0.0 { "higher" } else { "lower" },
        )));
    }
    below_ground(datum, &file, o, ground(&start))?;
    let text = match o.format {
        Format::QgcPlan => crate::qgc_plan(&file, &o.file)?,
        Format::Wpl => crate::wpl(&file, &o.file)?,
        Format::Kml => crate::kml(&file),
        Format::Geojson => crate::geojson(&file),
        Format::Csv => crate::csv(&file),
    };
    let mut summary = format!(
        "{} waypoints from {} samples ({} added so that every straight segment keeps the clearance and pitch limits)",
        thinned.points.len(),
        path.len(),
        thinned.added_for_safety
    );
    if relative && offset.abs() > 1.0 {
        let _ = write!(
            summary,
            "; WARNING (--allow-home-offset): altitudes are relative to [geo] home at {:.1} m AMSL, but the ground under the start is at {launch_amsl:.1} m AMSL: arm the vehicle at home's altitude",
            home[2]
        );
    }
    if !datum.agrees() {
        let _ = write!(
            summary,
            "; WARNING (--allow-datum-mismatch): [geo] home is at {} m AMSL but the modelled ground {} at {} m AMSL; altitudes follow the model",
            agripath::fmt::num(datum.home_amsl_m),
            datum.place(),
            agripath::fmt::num(datum.ground_amsl_m)
        );
    }
    // Where this flight picks the mission up: the item of its first inspection point.
    if let Some((k, first)) = thinned
        .points
        .iter()
        .enumerate()
        .find_map(|(k, w)| point_at(w).map(|p| (k, p)))
    {
        if matches!(o.format, Format::QgcPlan | Format::Wpl) {
            let item = crate::waypoint_items(&file, &o.file)?[k];
            let name = sc.inspection_points[first]
                .name
                .clone()
                .unwrap_or_else(|| format!("inspection_points[{first}]"));
            let _ = write!(summary, "; picks the mission up at item {item} ({name})");
        }
    }
    Ok(Rendered { text, summary })
}

/// `[geo] home`'s altitude against the modelled ground under it: refused when they are
/// more than [`DATUM_TOLERANCE_M`] apart (unless `allow_datum_mismatch`), naming both
/// numbers, what the lowest point of the flights would then be, and the keys that fix it;
/// the datum when accepted.
fn home_check(
    planner: &Planner,
    flights: &[FlightPath],
    o: &ExportOptions,
) -> Result<Datum, Refused> {
    use agripath::fmt::num;
    let Some(d) = datum(planner) else {
        return Err(Refused::NoAnchor(planner.scenario().name.clone()));
    };
    if d.agrees() || o.allow_datum_mismatch {
        return Ok(d);
    }
    let Some(problem) = planner.problem() else {
        return Err(Refused::PixelUnits);
    };
    let terrain = &problem.cost.world.terrain;
    let agl = flights
        .iter()
        .flat_map(|f| f.path.iter())
        .map(|p| p[2] - terrain.height(p[0], p[1]))
        .fold(f64::INFINITY, f64::min);
    let off = d.offset_m();
    let real = agl - off;
    // To a tenth, unless that rounds onto the tolerance it is past.
    let apart = match round1(off.abs()) {
        r if r <= DATUM_TOLERANCE_M => agripath::fmt::num_beside(off.abs(), DATUM_TOLERANCE_M),
        r => num(r),
    };
    Err(Refused::Ground(format!(
        "[geo] home is at {} m AMSL, but the modelled ground {} is at {} m AMSL (local z {} + geo.datum_amsl_m {}): {} m apart, more than the {} m an export accepts; if home's altitude is right, every altitude in the file is {} m too {} (the lowest point, planned {} m above the ground, would be {} m {} it); {}; or --allow-datum-mismatch if the model is right and home's altitude is not",
        num(d.home_amsl_m),
        d.place(),
        num(round1(d.ground_amsl_m)),
        num(round1(d.ground_z_m)),
        num(d.datum_amsl_m),
        apart,
        num(DATUM_TOLERANCE_M),
        apart,
        if off > 0.0 { "low" } else { "high" },
        num(round1(agl)),
        num(round1(real.abs())),
        if real < 0.0 { "below" } else { "above" },
        d.remedy()
    )))
}

/// No waypoint below the ground, in the file's own frame, as the vehicle would fly it: AMSL
/// as written; relative, above the ground it is armed on at the start; above the terrain,
/// over the real ground. The real ground is the model shifted by `[geo] home`'s
/// disagreement with it (within the tolerance, or none where the override says the model is
/// right).
fn below_ground(
    d: &Datum,
    file: &crate::FlightFile<'_>,
    o: &ExportOptions,
    start_ground_z: f64,
) -> Result<(), Refused> {
    use agripath::fmt::num;
    let real_off = if o.allow_datum_mismatch {
        0.0
    } else {
        d.offset_m()
    };
    let real_ground = |z: f64| file.frame.amsl(z) + real_off;
    for (i, (p, &g)) in file.waypoints.iter().zip(file.waypoint_ground).enumerate() {
        let flown = match o.file.altitude {
            crate::AltitudeFrame::Amsl => file.frame.amsl(p[2]),
            crate::AltitudeFrame::RelativeHome => {
                file.frame.amsl(p[2]) - file.home[2] + real_ground(start_ground_z)
            }
            crate::AltitudeFrame::Terrain => real_ground(g) + (p[2] - g),
        };
        let under = real_ground(g);
        if flown.is_nan() || flown < under {
            return Err(Refused::Ground(format!(
                "waypoint {i} would be flown at {} m AMSL, {} m below the ground under it ({} m AMSL) in the {} frame; nothing below the ground is written",
                num(round1(flown)),
                num(round1(under - flown)),
                num(round1(under)),
                match o.file.altitude {
                    crate::AltitudeFrame::Amsl => "AMSL",
                    crate::AltitudeFrame::RelativeHome => "relative",
                    crate::AltitudeFrame::Terrain => "terrain",
                }
            )));
        }
    }
    Ok(())
}

/// `v` to one decimal, for messages.
fn round1(v: f64) -> f64 {
    (v * 10.0).round() / 10.0
}
