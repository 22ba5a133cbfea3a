//! `agripath scenario new coverage --field FILE`: a complete, commented coverage scenario
//! for a field outline file (GeoJSON, KML, Shapefile or ISOXML), ready for `scenario check`
//! and `plan`: home at the field's middle, the planning space round it, the start beside
//! it, heights from the ground's altitude, a spraying multirotor's values to check.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};

use agripath::geo::{GeoFrame, GeoSpec};

/// Metres of planning space round the field's extent.
const MARGIN_M: f64 = 300.0;

/// Writes the scenario of [`coverage`] to `out` (refused if it exists; whole or not at all),
/// or prints it.
pub fn write_coverage(field: &Path, ground_m: f64, out: Option<&Path>) -> Result<()> {
    let text = coverage(field, ground_m, out)?;
    let Some(file) = out else {
        return crate::output::print(&text);
    };
    if file.exists() {
        bail!("{}: exists already; give another --out", file.display());
    }
    let (dir, name) = crate::output::split(file)?;
    crate::output::write_all_bytes(&dir, &[(name.as_str(), text.as_bytes())])?;
    eprintln!("wrote {}", file.display());
    Ok(())
}

/// The longitude/latitude vertices of every outline in the file `field` (its `.prj` beside
/// a shapefile), each file read within its size limit.
fn field_vertices(field: &Path) -> Result<Vec<[f64; 2]>> {
    let shown = field.display().to_string();
    let ext = field
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .unwrap_or_default();
    if !["geojson", "json", "kml", "shp", "xml"].contains(&ext.as_str()) {
        bail!("{shown}: an outline file is GeoJSON (.geojson, .json), KML (.kml), an ESRI Shapefile (.shp, with its .prj) or an ISO 11783-10 task file (.xml)");
    }
    let limit = agripath_scenario::MAX_OUTLINE_BYTES;
    let bytes = agripath_dem::read_limited(field, limit, "an outline file")
        .with_context(|| format!("{shown}: cannot read the outline"))?;
    let prj = match field.with_extension("prj") {
        p if ext == "shp" && p.exists() => Some(
            agripath_dem::read_text_limited(&p, limit, "a .prj file")
                .with_context(|| format!("{}: cannot read the .prj", p.display()))?,
        ),
        _ => None,
    };
    let outline = agripath_scenario::outline_of(&ext, &bytes, prj.as_deref())
        .map_err(|why| anyhow::anyhow!("{shown}: {why}"))?;
    // Home at the mean of the outlines' vertices ([longitude, latitude] in the file).
    let pts: Vec<[f64; 2]> = outline.parts.iter().flat_map(|p| p.outer.clone()).collect();
    if pts.is_empty() {
        bail!("{shown}: no outline in it");
    }
    Ok(pts)
}

/// The scenario for the outline file `field` with its ground at `ground_m` metres AMSL,
/// its `file` key naming the outline as seen from `out`'s folder (the current one when
/// printed).
pub fn coverage(field: &Path, ground_m: f64, out: Option<&Path>) -> Result<String> {
    if !(ground_m.is_finite() && (-500.0..=9_000.0).contains(&ground_m)) {
        bail!(
            "--ground-m: the field's ground altitude must be between -500 and 9000 m AMSL, got {}",
            agripath::fmt::num(ground_m)
        );
    }
    let shown = field.display().to_string();
    let pts = field_vertices(field)?;
    let n = pts.len() as f64;
    let (lon, lat) = (
        pts.iter().map(|p| p[0]).sum::<f64>() / n,
        pts.iter().map(|p| p[1]).sum::<f64>() / n,
    );
    let frame = GeoFrame::new(GeoSpec {
        home: [lat, lon, ground_m],
        datum_amsl_m: 0.0,
        vertical_datum: "EGM96".into(),
    });
    let local: Vec<[f64; 3]> = pts
        .iter()
        .map(|p| frame.to_local([p[1], p[0], ground_m]))
        .collect();
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for q in &local {
        for k in 0..2 {
            lo[k] = lo[k].min(q[k]);
            hi[k] = hi[k].max(q[k]);
        }
    }
    let round = |v: f64, up: bool| {
        if up {
            (v / 10.0).ceil() * 10.0
        } else {
            (v / 10.0).floor() * 10.0
        }
    };
    let (x0, x1) = (
        round(lo[0] - MARGIN_M, false),
        round(hi[0] + MARGIN_M, true),
    );
    let (y0, y1) = (
        round(lo[1] - MARGIN_M, false),
        round(hi[1] + MARGIN_M, true),
    );
    // The start 30 m beyond the field's south-west corner, 5 m above the ground.
    let start = [lo[0] - 30.0, lo[1] - 30.0, ground_m + 5.0];
    let name = field
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("field")
        .replace('"', "");
    let file = file_key(field, out)?;
    let g = ground_m;
    Ok(format!(
        r#"# A coverage mission for {shown}, written by `agripath scenario new coverage`.
# Check the values marked CHECK against your vehicle and sprayer, then
#   agripath scenario check THIS.toml && agripath plan THIS.toml
name = "{name}"
description = "coverage of {name}"

# The planning box in local metres round [geo] home (the field's middle): the field's
# extent and {MARGIN_M:.0} m round it; heights are altitudes (m AMSL).
[space]
x = [{x0:.1}, {x1:.1}]
y = [{y0:.1}, {y1:.1}]
z = [{z0:.1}, {z1:.1}]

# Where the vehicle takes off and lands (a coverage mission returns here after every
# flight, so no [goal] is needed): 30 m beyond the field's south-west corner, 5 m up.
[start]
position = [{sx:.1}, {sy:.1}, {sz:.1}]

# CHECK: a spraying multirotor of 25 kg with a 10 l tank and 15 km of range a battery
# (give your vehicle's: mass without cargo, tank, range at cruise speed).
[uav]
mass_kg = 25.0
cargo_kg = 10.0
max_cargo_kg = 10.0
max_path_m = 15000.0
min_agl_m = 2.0
max_agl_m = 30.0
max_alt_m = {alt:.1}
max_pitch_deg = 30.0

[mission]
cruise_speed_mps = 6.0     # transits to and from the field

# Flat ground at {g:.1} m AMSL (`--ground-m`). CHECK: give the field's true ground altitude,
# or a DEM (`dem = {{ path = "...", kind = "geotiff" }}`), before exporting AMSL altitudes.
[terrain]
base_m = {g:.1}
grid_m = 5.0

[planner]
algorithm = "auto"
seed = 1
sample_spacing_m = 5.0     # fields are flown close to the ground: sample every 5 m

# The local frame's anchor: home is the field's middle at the ground's altitude.
[geo]
home = [{lat:.7}, {lon:.7}, {g:.1}]

# CHECK: your sprayer's width, height, speed and rate. The defaults spray the whole field
# and nothing outside it: a headland ring first, the spray kept inside (docs/coverage.md).
[[fields]]
name = "{name}"
file = "{file}"
swath_m = 5.0              # spray width, metres
agl_m = 3.0                # height above the crop while spraying
speed_mps = 5.0            # ground speed while spraying (the exports command it)
rate_l_per_ha = 10.0       # litres per hectare (the flow the sprayer needs is reported)
"#,
        z0 = g - 20.0,
        z1 = g + 150.0,
        sx = start[0],
        sy = start[1],
        sz = start[2],
        alt = g + 120.0,
    ))
}

/// The outline's path as the scenario names it: its file name where the scenario is
/// written beside it (or printed in its folder), else its absolute path.
fn file_key(field: &Path, out: Option<&Path>) -> Result<String> {
    let abs = |p: &Path| -> Result<PathBuf> {
        std::fs::canonicalize(p).with_context(|| format!("{}: cannot resolve", p.display()))
    };
    let field_dir = abs(field)?
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_default();
    let out_dir = match out
        .and_then(Path::parent)
        .filter(|d| !d.as_os_str().is_empty())
    {
        Some(d) => abs(d)?,
        None => abs(Path::new("."))?,
    };
    let path = if field_dir == out_dir {
        PathBuf::from(field.file_name().unwrap_or_default())
    } else {
        abs(field)?
    };
    let text = path
        .to_str()
        .with_context(|| format!("{}: not a UTF-8 path", field.display()))?;
    if text.contains('"') || text.contains('\\') {
        bail!("{}: a path with quotes or backslashes cannot be named in the scenario; move or rename the file", field.display());
    }
    Ok(text.to_string())
}
