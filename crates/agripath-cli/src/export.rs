//! `agripath export` and `plan --export`: thinned waypoints checked segment by segment, then
//! written in a ground station's format.

use std::path::{Path, PathBuf};

use agripath::{Outcome, Planner, SourceKind};
use agripath_export::{
    AltitudeFrame, End, ExportOptions, FileOptions, Firmware, Rendered, Sprayer, Vehicle,
};
use agripath_scenario::{Input, Request, RequestError};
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
enum EndArg {
    Auto,
    Rtl,
    Land,
    None,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum SprayerArg {
    Auto,
    DoSprayer,
    Servo,
    None,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Airframe {
    Multirotor,
    FixedWing,
}

/// How the file is written.
#[derive(clap::Args)]
pub struct FileArgs {
    /// Altitude frame of mission items: amsl (frame 0), relative to home (3) or terrain
    /// (10, ArduPilot only).
    #[arg(long, value_enum, default_value = "amsl")]
    altitude: Altitude,
    /// The home position written (planned home, WPL item 0) and that relative altitudes
    /// are measured from: `geo` (`[geo] home`) or `start` (the ground under the start,
    /// where the vehicle is armed).
    #[arg(long, value_enum, default_value = "geo")]
    home: Home,
    /// Autopilot of the ground-station file.
    #[arg(long, value_enum, default_value = "ardupilot")]
    firmware: Autopilot,
    /// Airframe.
    #[arg(long, value_enum, default_value = "multirotor")]
    vehicle: Airframe,
    /// The `.plan`'s cruise speed, m/s (default: the scenario's `mission.cruise_speed_mps`).
    /// The items themselves set the planned ground speed of every part (DO_CHANGE_SPEED:
    /// a field's `speed_mps` along its swaths, the cruise speed elsewhere).
    #[arg(long)]
    cruise_speed: Option<f64>,
    /// The `.plan`'s hover speed, m/s (default: the scenario's `mission.cruise_speed_mps`).
    #[arg(long)]
    hover_speed: Option<f64>,
    /// Leave out the takeoff item that starts every flight file.
    #[arg(long)]
    no_takeoff: bool,
    /// What follows the last waypoint: `auto` (return-to-launch where the flight ends over
    /// its start, else land), `rtl`, `land` or `none`.
    #[arg(long, value_enum, default_value = "auto")]
    end: EndArg,
    /// The sprayer's commands where the mission sprays: `auto` (DO_SPRAYER on ArduPilot;
    /// PX4 has none and is refused), `do-sprayer`, `servo` (DO_SET_SERVO on
    /// --servo-channel) or `none`.
    #[arg(long, value_enum, default_value = "auto")]
    sprayer: SprayerArg,
    /// Servo output of `--sprayer servo`.
    #[arg(long, default_value_t = 9)]
    servo_channel: u16,
    /// PWM that opens the sprayer, µs (`--sprayer servo`).
    #[arg(long, default_value_t = 1900)]
    servo_on_pwm: u16,
    /// PWM that closes the sprayer, µs (`--sprayer servo`).
    #[arg(long, default_value_t = 1100)]
    servo_off_pwm: u16,
    /// Write relative altitudes even when the ground under the start is not at home's
    /// altitude (refused otherwise: every item would be flown off by the difference).
    #[arg(long)]
    allow_home_offset: bool,
    /// Write the file even when `[geo] home`'s altitude disagrees with the modelled ground
    /// under it by more than 5 m (refused otherwise: the terrain's datum is then wrong, and
    /// with it every altitude in the file); the altitudes then follow the model.
    #[arg(long)]
    allow_datum_mismatch: bool,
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
    /// The plan's scenario file or built-in name (default: the one the plan records, which
    /// must not have changed since).
    #[arg(long)]
    scenario: Option<String>,
    #[command(flatten)]
    file: FileArgs,
}

impl Format {
    fn core(self) -> agripath_export::Format {
        match self {
            Format::QgcPlan => agripath_export::Format::QgcPlan,
            Format::Wpl => agripath_export::Format::Wpl,
            Format::Kml => agripath_export::Format::Kml,
            Format::Geojson => agripath_export::Format::Geojson,
            Format::Csv => agripath_export::Format::Csv,
        }
    }
}

impl FileArgs {
    /// The export options these arguments ask for, in `format`, the speeds not given the
    /// scenario's cruise speed `cruise_mps`.
    pub fn options(&self, format: Format, cruise_mps: f64) -> ExportOptions {
        ExportOptions {
            format: format.core(),
            file: FileOptions {
                firmware: match self.firmware {
                    Autopilot::Ardupilot => Firmware::ArduPilot,
                    Autopilot::Px4 => Firmware::Px4,
                },
                vehicle: match self.vehicle {
                    Airframe::Multirotor => Vehicle::Multirotor,
                    Airframe::FixedWing => Vehicle::FixedWing,
                },
                altitude: match self.altitude {
                    Altitude::Amsl => AltitudeFrame::Amsl,
                    Altitude::Relative => AltitudeFrame::RelativeHome,
                    Altitude::Terrain => AltitudeFrame::Terrain,
                },
                cruise_speed: self.cruise_speed.unwrap_or(cruise_mps),
                hover_speed: self.hover_speed.unwrap_or(cruise_mps),
                takeoff: !self.no_takeoff,
                end: match self.end {
                    EndArg::Auto => End::Auto,
                    EndArg::Rtl => End::Rtl,
                    EndArg::Land => End::Land,
                    EndArg::None => End::None,
                },
                sprayer: match self.sprayer {
                    SprayerArg::Auto => Sprayer::Auto,
                    SprayerArg::DoSprayer => Sprayer::DoSprayer,
                    SprayerArg::Servo => Sprayer::Servo {
                        channel: self.servo_channel,
                        on_pwm: self.servo_on_pwm,
                        off_pwm: self.servo_off_pwm,
                    },
                    SprayerArg::None => Sprayer::None,
                },
            },
            home: match self.home {
                Home::Geo => agripath_export::Home::Geo,
                Home::Start => agripath_export::Home::Start,
            },
            tolerance_m: self.tolerance,
            max_waypoints: self.max_waypoints,
            allow_home_offset: self.allow_home_offset,
            allow_datum_mismatch: self.allow_datum_mismatch,
        }
    }
}

/// The files of one export, rendered and checked: one per flight (a mission split into
/// flights is flown one battery at a time, each flight a mission of its own from the start
/// back to it).
pub struct Flights(Vec<Rendered>);

impl Flights {
    /// Renders a planned outcome as `format` (every refusal happens here, before any file
    /// of the run is written).
    pub fn of(planner: &Planner, outcome: &Outcome, format: Format, o: &FileArgs) -> Result<Self> {
        Ok(Self(agripath_export::render(
            planner,
            outcome,
            &o.options(format, planner.scenario().mission.cruise_speed_mps),
        )?))
    }

    /// Stages the files among the run's outputs: `file` itself for one flight, else
    /// `STEM-flight-K.EXT` beside it for flight K = 1, 2, ...; returns what each holds, to
    /// say once they are in place.
    pub fn stage(&self, out: &mut crate::output::Outputs, file: &Path) -> Result<Vec<String>> {
        let (dir, name) = crate::output::split(file)?;
        let names = agripath_export::flight_file_names(&name, self.0.len());
        let mut said = Vec::new();
        for (n, r) in names.iter().zip(&self.0) {
            out.write(&dir, n, r.text.as_bytes())?;
            said.push(format!("wrote {}: {}", dir.join(n).display(), r.summary));
        }
        Ok(said)
    }

    /// Writes the files whole (all or none) and says what each holds.
    pub fn write(&self, file: &Path) -> Result<()> {
        let mut out = crate::output::Outputs::new();
        let said = self.stage(&mut out, file)?;
        out.commit()?;
        for line in said {
            eprintln!("{line}");
        }
        Ok(())
    }
}

/// The planner a saved plan (or comparison) `file` was made with: `scenario` (the
/// `--scenario` flag) if given, else the scenario the record's `source` names, refused if it
/// moved or changed since; the recorded overrides re-applied.
pub fn saved_planner(
    file: &Path,
    plan: &serde_json::Value,
    scenario: Option<&str>,
) -> Result<Planner> {
    let shown = file.display();
    let source: Option<agripath::ScenarioSource> = match plan.get("source") {
        Some(v) => Some(serde_json::from_value(v.clone()).with_context(|| {
            format!("{shown}: key `source`: not a scenario source (kind, location, digest)")
        })?),
        None => None,
    };
    let overrides = source
        .as_ref()
        .map(|s| s.overrides.clone())
        .unwrap_or_default();
    let name = match (scenario, &source) {
        (Some(s), _) => s.to_string(),
        (None, Some(src)) => {
            if src.kind == SourceKind::Inline {
                bail!(
                    "{shown}: the plan's scenario was given inline at {}; give its file with --scenario",
                    src.location
                );
            }
            let now = agripath_scenario::source_of(&src.location).map_err(|e| {
                anyhow::anyhow!(
                    "{shown}: the plan's scenario {} cannot be read ({e}); if it moved, give it with --scenario",
                    src.location
                )
            })?;
            if agripath_scenario::digest_with(&now.digest, &src.overrides) != src.digest {
                bail!(
                    "{shown}: the plan's scenario {} (or a file it names){} changed since the plan was made; plan again, or give the scenario it was planned with by --scenario",
                    src.location,
                    if src.overrides.is_empty() {
                        ""
                    } else {
                        ", or the edits recorded in `source.overrides`,"
                    }
                );
            }
            src.location.clone()
        }
        (None, None) => plan["scenario"]
            .as_str()
            .map(str::to_string)
            .with_context(|| format!("{shown}: no `source` or `scenario` key; give --scenario"))?,
    };
    let scenario = agripath_scenario::resolve(&name).map_err(|e| match &source {
        None => anyhow::anyhow!(
            "{e}\n{shown} names its scenario `{name}` without where it came from; give the scenario file with --scenario"
        ),
        Some(_) => e.into(),
    })?;
    let mut request = Request::new(Input::Loaded(Box::new(scenario)));
    request.set = overrides;
    request.planner().map_err(|e| match e {
        RequestError::Invalid { error, .. } => anyhow::anyhow!("{name}: {error}"),
        e => anyhow::Error::new(e).context(format!("{shown}: key `source.overrides`")),
    })
}

/// A saved coverage plan's flights against its report: each field's covered share, as the
/// flights spray it, no more than half a point below what the plan's `coverage` reports
/// (a flight dropped from the file leaves its swaths unsprayed).
fn check_coverage(
    file: &Path,
    plan: &serde_json::Value,
    planner: &Planner,
    flights: &[agripath::report::mission::FlightPath],
) -> Result<()> {
    let Some(reported) = plan["coverage"]["fields"].as_array() else {
        return Ok(());
    };
    let flown = agripath::mission::coverage::covered_by(planner.legs(), flights);
    for (i, r) in reported.iter().enumerate() {
        let (Some(name), Some(said)) = (r["name"].as_str(), r["covered_fraction"].as_f64()) else {
            bail!(
                "{}: key `coverage.fields[{i}]`: needs `name` and `covered_fraction`",
                file.display()
            );
        };
        let Some((_, got)) = flown.iter().find(|(n, _)| n == name) else {
            bail!(
                "{}: key `coverage.fields[{i}].name`: the scenario has no field `{name}`",
                file.display()
            );
        };
        if *got < said - 0.005 {
            bail!(
                "{}: key `mission.flights`: the flights spray {:.2} % of field `{name}`, but the plan reports {:.2} % covered; a flight was dropped or edited: plan again",
                file.display(),
                100.0 * got,
                100.0 * said
            );
        }
    }
    Ok(())
}

/// `agripath export PLAN.json --to FORMAT -o FILE`.
pub fn run(args: ExportArgs) -> Result<()> {
    let text = agripath_dem::read_text_limited(&args.plan, crate::MAX_RECORD_BYTES, "a plan")
        .with_context(|| format!("{}: cannot read the plan", args.plan.display()))?;
    let plan: serde_json::Value = serde_json::from_str(&text)
        .with_context(|| format!("{}: not a plan (JSON)", args.plan.display()))?;
    let feasible = plan["feasible"].as_bool().unwrap_or(false);
    let flights = agripath_export::saved_flights(&plan, &args.plan.display().to_string())?;
    let planner = saved_planner(&args.plan, &plan, args.scenario.as_deref())?;
    agripath_export::check_exportable(planner.scenario())?;
    check_coverage(&args.plan, &plan, &planner, &flights)?;
    let rendered = agripath_export::render_flights(
        &planner,
        &flights,
        feasible,
        &args
            .file
            .options(args.to, planner.scenario().mission.cruise_speed_mps),
    )?;
    Flights(rendered).write(&args.output)
}
