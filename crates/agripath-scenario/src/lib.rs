//! Scenario files for agripath: TOML in, [`agripath::Scenario`] out, with errors that name
//! the file, line and key; printing a scenario back as TOML; and the built-in scenarios.
//!
//! ```
//! let scenario = agripath_scenario::builtin("paper").expect("built in");
//! let text = agripath_scenario::to_toml(&scenario).expect("printable");
//! let again = agripath_scenario::parse(&text, "paper.toml").expect("loads back");
//! assert_eq!(scenario, again);
//! ```

#![warn(missing_docs)]
#![cfg_attr(
    not(test),
    deny(clippy::unwrap_used, clippy::expect_used, clippy::panic)
)]

use std::fmt;
use std::ops::Range;
use std::path::Path;

use agripath::{Data, Loaded, Scenario};

mod outlines;
mod overrides;
mod request;
mod scan;
mod source;
pub use outlines::{
    geojson_outline, isoxml_outline, kml_outline, outline_of, shapefile_outline, MAX_OUTLINE_BYTES,
    MAX_OUTLINE_POSITIONS,
};
pub use overrides::apply_overrides;
pub use request::{Input, Request, RequestError, Settings};
pub use scan::{parse_scan, MAX_DETECTIONS};
pub use source::{digest_with, inline_source, source_of};
use toml_edit::{ImDocument, Item, Table, Value};

/// One problem found in a scenario file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Diagnostic {
    /// 1-based line, when known.
    pub line: Option<usize>,
    /// 1-based column, when known.
    pub column: Option<usize>,
    /// Dotted key path, when known.
    pub key: Option<String>,
    /// What is wrong.
    pub message: String,
}

/// Why a scenario could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    /// The file could not be read.
    #[error("{path}: cannot read the scenario file: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// The file was read but is not a valid scenario.
    #[error("{}", render(.source_name, .diagnostics))]
    Invalid {
        /// The file name as given.
        source_name: String,
        /// Every problem found.
        diagnostics: Vec<Diagnostic>,
    },
    /// Neither a readable file nor a built-in scenario.
    #[error("`{0}` is neither a scenario file nor a built-in scenario (built-ins: {names})", names = builtin_names().join(", "))]
    NotFound(String),
    /// Not a plain file, or larger than the limit for its kind.
    #[error(transparent)]
    Input(agripath_dem::InputError),
}

impl From<agripath_dem::InputError> for LoadError {
    fn from(e: agripath_dem::InputError) -> Self {
        match e {
            agripath_dem::InputError::Io { path, source } => LoadError::Io { path, source },
            other => LoadError::Input(other),
        }
    }
}

fn render(source: &str, diags: &[Diagnostic]) -> String {
    diags
        .iter()
        .map(|d| {
            let mut s = source.to_string();
            if let Some(l) = d.line {
                s.push_str(&format!(":{l}"));
                if let Some(c) = d.column {
                    s.push_str(&format!(":{c}"));
                }
            }
            s.push_str(": ");
            if let Some(k) = &d.key {
                s.push_str(&format!("key `{k}`: "));
            }
            s.push_str(&d.message);
            s
        })
        .collect::<Vec<_>>()
        .join("\n")
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&render("", std::slice::from_ref(self)))
    }
}

/// A built-in scenario: its name, its TOML, and the files it names (elevation model, radar
/// scans), embedded by the names the TOML uses.
struct Builtin {
    name: &'static str,
    text: &'static str,
    files: &'static [(&'static str, &'static [u8])],
}

const BUILTINS: &[Builtin] = &[
    Builtin {
        name: "paper",
        text: include_str!("../builtins/paper.toml"),
        files: &[],
    },
    Builtin {
        name: "inspection",
        text: include_str!("../builtins/inspection.toml"),
        files: &[(
            "inspection-scan.csv",
            include_bytes!("../builtins/inspection-scan.csv"),
        )],
    },
    Builtin {
        name: "fields",
        text: include_str!("../builtins/fields.toml"),
        files: &[],
    },
    Builtin {
        name: "spso-christmas",
        text: include_str!("../builtins/spso-christmas.toml"),
        files: &[(
            "../../../data/spso-christmas/ChrismasTerrain.tif",
            include_bytes!("../../../data/spso-christmas/ChrismasTerrain.tif"),
        )],
    },
];

/// Names of the built-in scenarios.
pub fn builtin_names() -> Vec<&'static str> {
    BUILTINS.iter().map(|b| b.name).collect()
}

/// The TOML text of a built-in scenario, comments included.
pub fn builtin_text(name: &str) -> Option<&'static str> {
    BUILTINS.iter().find(|b| b.name == name).map(|b| b.text)
}

/// The files a built-in scenario names (elevation model, radar scans), each as the path its
/// TOML gives and the embedded bytes.
pub fn builtin_files(name: &str) -> Option<&'static [(&'static str, &'static [u8])]> {
    BUILTINS.iter().find(|b| b.name == name).map(|b| b.files)
}

/// A built-in scenario by name (its elevation model, if any, is embedded in the program).
pub fn builtin(name: &str) -> Option<Loaded> {
    let b = BUILTINS.iter().find(|b| b.name == name)?;
    let files = Files::Embedded(b.files);
    parse_source(b.text, &format!("<built-in {name}>"), &files).ok()
}

/// Largest scenario file read, bytes.
pub const MAX_SCENARIO_BYTES: u64 = 16 << 20;

/// Most radar scan files a scenario may list (each is read whole before planning).
pub const MAX_SCANS: usize = 64;
/// Largest radar-scan file read, bytes.
pub const MAX_SCAN_BYTES: u64 = 1 << 30;

/// Reads and validates a scenario file and the files it names.
pub fn load(path: &Path) -> Result<Loaded, LoadError> {
    let text = agripath_dem::read_text_limited(path, MAX_SCENARIO_BYTES, "a scenario file")
        .map_err(LoadError::from)?;
    parse_in(&text, &path.display().to_string(), path.parent())
}

/// A scenario file path if one exists there, else a built-in scenario of that name.
pub fn resolve(arg: &str) -> Result<Loaded, LoadError> {
    let path = Path::new(arg);
    if path.exists() {
        return load(path);
    }
    builtin(arg).ok_or_else(|| LoadError::NotFound(arg.to_string()))
}

/// [`resolve`], with where the scenario came from: the file's absolute path or the
/// built-in's name, and the digest of its content ([`source_of`]).
pub fn resolve_sourced(arg: &str) -> Result<Loaded, LoadError> {
    let mut loaded = resolve(arg)?;
    loaded.source = Some(source_of(arg)?);
    Ok(loaded)
}

/// Prints a scenario as TOML that [`parse`] reads back to the same scenario.
pub fn to_toml(scenario: &Scenario) -> Result<String, toml::ser::Error> {
    toml::to_string(scenario)
}

/// Parses and validates scenario TOML; `source_name` names it in errors. Files it names
/// (an elevation model) are read relative to the current directory.
pub fn parse(text: &str, source_name: &str) -> Result<Loaded, LoadError> {
    parse_in(text, source_name, None)
}

/// [`parse`], reading the files the scenario names relative to `base`.
pub fn parse_in(text: &str, source_name: &str, base: Option<&Path>) -> Result<Loaded, LoadError> {
    parse_source(text, source_name, &Files::Disk(base))
}

/// Where the files a scenario names come from.
enum Files<'a> {
    /// Read from disk, relative to this folder (the current one if none).
    Disk(Option<&'a Path>),
    /// Embedded in the program, by the names the scenario uses.
    Embedded(&'static [(&'static str, &'static [u8])]),
    /// Already read for this scenario: the data of unchanged keys is carried over, the rest
    /// read relative to `base` (or from `embedded`, a built-in's files).
    Carried {
        /// The scenario before the edit.
        old: &'a Loaded,
        /// Its folder.
        base: Option<&'a Path>,
        /// Its built-in files, by name.
        embedded: &'static [(&'static str, &'static [u8])],
    },
}

impl Files<'_> {
    /// The bytes of `name`, if embedded.
    fn embedded(&self, name: &str) -> Option<&'static [u8]> {
        let list = match self {
            Files::Embedded(list) => list,
            Files::Carried { embedded, .. } => embedded,
            Files::Disk(_) => return None,
        };
        list.iter().find(|(n, _)| *n == name).map(|(_, b)| *b)
    }

    fn path(&self, name: &str) -> std::path::PathBuf {
        match self {
            Files::Disk(Some(b)) | Files::Carried { base: Some(b), .. } => b.join(name),
            _ => Path::new(name).to_path_buf(),
        }
    }

    /// The scenario before an edit, whose data may be carried over.
    fn old(&self) -> Option<&Loaded> {
        match self {
            Files::Carried { old, .. } => Some(old),
            _ => None,
        }
    }
}

/// Parses and validates, attaching the files the scenario names.
/// A coverage mission returns to its start: its `[goal]` may be left out and is then the
/// start; any other scenario must give it.
fn fill_goal(scenario: &mut Scenario) -> Result<(), String> {
    if scenario.goal.is_unset() {
        if scenario.fields.is_empty() {
            return Err("missing: give `[goal] position = [x, y, z]` (only a coverage mission, which returns to its start, may leave it out)".into());
        }
        scenario.goal = scenario.start;
    }
    Ok(())
}

fn parse_source(text: &str, source_name: &str, files: &Files<'_>) -> Result<Loaded, LoadError> {
    let invalid = |diagnostics| LoadError::Invalid {
        source_name: source_name.to_string(),
        diagnostics,
    };
    let doc = match ImDocument::parse(text) {
        Ok(d) => d,
        Err(e) => {
            let (line, column) = e
                .span()
                .map(|s| line_col(text, s.start))
                .map_or((None, None), |(l, c)| (Some(l), Some(c)));
            return Err(invalid(vec![Diagnostic {
                line,
                column,
                key: None,
                message: format!("not valid TOML: {}", e.message()),
            }]));
        }
    };
    let mut entries = Vec::new();
    walk_table(doc.as_table(), "", &mut entries);
    let mut scenario: Scenario = match toml::from_str(text) {
        Ok(s) => s,
        Err(e) => {
            let (mut line, mut column, mut key) = (None, None, None);
            if let Some(span) = e.span() {
                let (l, c) = line_col(text, span.start);
                line = Some(l);
                column = Some(c);
                key = innermost(&entries, span.start).map(|en| en.path.clone());
            }
            return Err(invalid(vec![Diagnostic {
                line,
                column,
                key,
                message: e.message().trim().to_string(),
            }]));
        }
    };
    let at = |key: &str, message: String| {
        let (line, column) = locate(&entries, key)
            .map(|s| line_col(text, s.start))
            .map_or((None, None), |(l, c)| (Some(l), Some(c)));
        invalid(vec![Diagnostic {
            line,
            column,
            key: Some(key.to_string()),
            message,
        }])
    };
    fill_goal(&mut scenario).map_err(|why| at("goal", why))?;
    let mut data = Data::default();
    if let Some(dem) = &mut scenario.terrain.dem {
        // The same keys as before an edit: the same grid, not read again.
        let carried = files
            .old()
            .filter(|old| old.terrain.dem.as_ref() == Some(&*dem))
            .and_then(|old| old.data.dem.clone());
        match carried {
            Some(grid) => data.dem = Some(grid),
            None => {
                let file = files.path(&dem.path);
                let geo = scenario.geo.clone();
                let space = scenario.space;
                let bytes = files.embedded(&dem.path);
                match load_dem(dem, &file, bytes, geo, space) {
                    Ok(grid) => data.dem = Some(std::sync::Arc::new(grid)),
                    Err(message) => return Err(at("terrain.dem.path", message)),
                }
            }
        }
    }
    // Ground returns are told from obstacles by the terrain model (analytic and DEM).
    let terrain = data.terrain_model(&scenario);
    if let Some(obstacles) = &scenario.obstacles {
        if obstacles.scans.len() > MAX_SCANS {
            return Err(at(
                "obstacles.scans",
                format!("at most {MAX_SCANS} scans, got {}", obstacles.scans.len()),
            ));
        }
        // The same scans as before an edit: the same detections, not read again.
        let carried = files
            .old()
            .filter(|old| old.obstacles.as_ref().map(|o| &o.scans) == Some(&obstacles.scans))
            .and_then(|old| old.data.detections.clone());
        let detections = match carried {
            Some(d) => d,
            None => {
                let mut all = Vec::new();
                for (i, sc) in obstacles.scans.iter().enumerate() {
                    let key = format!("obstacles.scans[{i}].path");
                    let bytes = match files.embedded(&sc.path) {
                        Some(b) => b.to_vec(),
                        None => agripath_dem::read_limited(
                            &files.path(&sc.path),
                            MAX_SCAN_BYTES,
                            "a radar scan",
                        )
                        .map_err(|e| at(&key, e.to_string()))?,
                    };
                    let text = String::from_utf8(bytes)
                        .map_err(|_| at(&key, format!("{}: not UTF-8 text", sc.path)))?;
                    let d = parse_scan(&text, &sc.path, sc.sensor, sc.heading_deg)
                        .map_err(|m| at(&key, m))?;
                    all.extend(d);
                }
                std::sync::Arc::new(all)
            }
        };
        // The grid is built only from settings that make sense; validation names the rest.
        let settings = obstacles.settings();
        let sp = scenario.space;
        let space_ok = [sp.x, sp.y, sp.z]
            .iter()
            .all(|r| r[0].is_finite() && r[1].is_finite() && r[0] < r[1]);
        if space_ok && obstacles.grid_problems(&sp).is_empty() {
            let grid = agripath::world::VoxelGrid::build_above(
                &detections,
                settings,
                [sp.x[0], sp.y[0], sp.z[0]],
                [sp.x[1], sp.y[1], sp.z[1]],
                &|x, y| terrain.height(x, y),
            )
            .map_err(|e| at("obstacles.inflate_m", e.to_string()))?;
            data.obstacles = Some(std::sync::Arc::new(grid));
        }
        data.detections = Some(detections);
    }
    // Field outlines from GeoJSON files.
    if scenario.fields.iter().any(|f| f.file.is_some()) {
        for (i, f) in scenario.fields.iter().enumerate() {
            let Some(name) = &f.file else {
                data.field_outlines.push(None);
                continue;
            };
            let key = format!("fields[{i}].file");
            let file = files.path(name);
            let ext = Path::new(name)
                .extension()
                .and_then(|e| e.to_str())
                .map(str::to_ascii_lowercase)
                .unwrap_or_default();
            let what = match ext.as_str() {
                "geojson" | "json" => "a GeoJSON file",
                "kml" => "a KML file",
                "shp" => "an ESRI Shapefile",
                "xml" => "an ISO 11783-10 task file",
                _ => {
                    return Err(at(
                        &key,
                        format!(
                            "{}: an outline file is GeoJSON (.geojson, .json), KML (.kml), an ESRI Shapefile (.shp, with its .prj) or an ISO 11783-10 task file (TASKDATA.XML)",
                            file.display()
                        ),
                    ))
                }
            };
            let read = |name: &str, what: &'static str| -> Result<Vec<u8>, LoadError> {
                match files.embedded(name) {
                    Some(b) => Ok(b.to_vec()),
                    None => agripath_dem::read_limited(&files.path(name), MAX_OUTLINE_BYTES, what)
                        .map_err(|e| at(&key, e.to_string())),
                }
            };
            let bytes = read(name, what)?;
            let prj = if ext == "shp" {
                // The .prj beside it, by the same stem (either case of the extension).
                let stem = &name[..name.len() - 4];
                let prj = [format!("{stem}.prj"), format!("{stem}.PRJ")]
                    .into_iter()
                    // Anything there by that name is read (and refused by name if it is a
                    // device, a pipe or a folder), not taken for a missing .prj.
                    .find(|n| {
                        files.embedded(n).is_some()
                            || std::fs::symlink_metadata(files.path(n)).is_ok()
                    });
                let prj = match prj {
                    Some(n) => Some(read(&n, "a .prj file")?),
                    None => None,
                };
                prj.as_deref()
                    .map(|b| String::from_utf8_lossy(b).into_owned())
            } else {
                None
            };
            let outline = outline_of(&ext, &bytes, prj.as_deref())
                .map_err(|why| at(&key, format!("{}: {why}", file.display())))?;
            data.field_outlines.push(Some(outline));
        }
    }
    let loaded = Loaded {
        scenario,
        data,
        source: None,
    };
    loaded.validate().map_err(|inv| {
        invalid(
            inv.errors
                .into_iter()
                .map(|err| {
                    let (line, column) = locate(&entries, &err.key)
                        .map(|s| line_col(text, s.start))
                        .map_or((None, None), |(l, c)| (Some(l), Some(c)));
                    Diagnostic {
                        line,
                        column,
                        key: Some(err.key),
                        message: err.reason,
                    }
                })
                .collect(),
        )
    })?;
    Ok(loaded)
}

/// Reads the DEM a scenario names (GeoTIFF, ESRI ASCII grid or SRTM tile, by extension),
/// places it in the local frame and fills voids as asked.
fn load_dem(
    dem: &mut agripath::DemSpec,
    file: &Path,
    bytes: Option<&[u8]>,
    geo: Option<agripath::geo::GeoSpec>,
    space: agripath::Space,
) -> Result<agripath::world::DemGrid, String> {
    let ext = file
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    let mut grid = match (bytes, ext.as_str()) {
        (Some(b), _) => agripath_dem::read_geotiff_bytes(b, &dem.path)
            .map_err(|e| e.to_string())?
            .into_local(dem.origin),
        (None, "tif" | "tiff") => agripath_dem::read_geotiff(file)
            .map_err(|e| e.to_string())?
            .into_local(dem.origin),
        (None, "asc") => agripath_dem::read_ascii_grid(file)
            .map_err(|e| e.to_string())?
            .into_local(dem.origin),
        (None, "hgt") => {
            let Some(geo) = geo else {
                return Err(format!(
                    "{}: an SRTM tile is in latitude and longitude; add a [geo] table (home = [lat, lon, amsl]) to place it",
                    file.display()
                ));
            };
            if dem.origin.is_some() {
                return Err("`origin` does not apply to an SRTM tile: [geo] places it".into());
            }
            let tile = agripath_dem::read_srtm(file).map_err(|e| e.to_string())?;
            if dem.vertical_datum.is_none() {
                dem.vertical_datum = Some("EGM96 (SRTM)".into());
            }
            let step_m = tile.step_deg().to_radians() * 6_371_000.0;
            let spacing = dem.resample_m.unwrap_or(step_m / 2.0);
            if !(spacing.is_finite() && spacing >= 1.0) {
                return Err(format!("resample_m must be at least 1 m, got {spacing}"));
            }
            let frame = agripath::geo::GeoFrame::new(geo);
            tile.resample(space.x, space.y, spacing, |p| frame.to_wgs84(p))
                .ok_or_else(|| {
                    format!(
                        "{}: the planning space reaches outside this tile (latitude {} to {}, longitude {} to {})",
                        file.display(),
                        tile.south,
                        tile.south + 1.0,
                        tile.west,
                        tile.west + 1.0
                    )
                })?
        }
        (None, "") => {
            return Err(format!(
                "{}: no file extension, so no elevation format (GeoTIFF .tif, ESRI ASCII grid .asc, SRTM .hgt)",
                file.display()
            ))
        }
        _ => {
            return Err(format!(
                "{}: unknown elevation format `.{ext}` (GeoTIFF .tif, ESRI ASCII grid .asc, SRTM .hgt)",
                file.display()
            ))
        }
    };
    if dem.fill == agripath::VoidFill::Highest {
        grid.fill_voids_with_highest();
    }
    Ok(grid)
}

/// A key of the document: its path, the span of the key and the span of key plus value.
#[derive(Debug)]
struct Entry {
    path: String,
    key: Range<usize>,
    whole: Range<usize>,
}

fn join(prefix: &str, name: &str) -> String {
    if prefix.is_empty() {
        name.to_string()
    } else {
        format!("{prefix}.{name}")
    }
}

fn push(out: &mut Vec<Entry>, path: String, key: Option<Range<usize>>, val: Option<Range<usize>>) {
    let Some(key) = key.or_else(|| val.clone()) else {
        return;
    };
    let end = val.as_ref().map_or(key.end, |v| v.end.max(key.end));
    out.push(Entry {
        path,
        whole: key.start..end,
        key,
    });
}

fn walk_table(t: &Table, prefix: &str, out: &mut Vec<Entry>) {
    for (name, _) in t.iter() {
        let Some((key, item)) = t.get_key_value(name) else {
            continue;
        };
        walk_item(item, join(prefix, name), key.span(), out);
    }
}

fn walk_item(item: &Item, path: String, key: Option<Range<usize>>, out: &mut Vec<Entry>) {
    match item {
        Item::Value(v) => walk_value(v, path, key, out),
        Item::Table(t) => {
            push(out, path.clone(), key.or_else(|| t.span()), t.span());
            walk_table(t, &path, out);
        }
        Item::ArrayOfTables(a) => {
            for (i, t) in a.iter().enumerate() {
                let p = format!("{path}[{i}]");
                push(out, p.clone(), t.span(), t.span());
                walk_table(t, &p, out);
            }
        }
        Item::None => {}
    }
}

fn walk_value(v: &Value, path: String, key: Option<Range<usize>>, out: &mut Vec<Entry>) {
    push(out, path.clone(), key, v.span());
    match v {
        Value::InlineTable(it) => {
            for (name, _) in it.iter() {
                if let Some((k, item)) = it.get_key_value(name) {
                    walk_item(item, join(&path, name), k.span(), out);
                }
            }
        }
        Value::Array(arr) => {
            for (i, el) in arr.iter().enumerate() {
                walk_value(el, format!("{path}[{i}]"), None, out);
            }
        }
        _ => {}
    }
}

/// The smallest entry containing `offset`.
fn innermost(entries: &[Entry], offset: usize) -> Option<&Entry> {
    entries
        .iter()
        .filter(|e| e.whole.contains(&offset) || e.key.start == offset)
        .min_by_key(|e| e.whole.len())
}

/// The span of a key path, or of its nearest ancestor present in the file.
fn locate(entries: &[Entry], path: &str) -> Option<Range<usize>> {
    let mut p = path;
    loop {
        if let Some(e) = entries.iter().find(|e| e.path == p) {
            return Some(e.key.clone());
        }
        let cut = p.rfind(['.', '['])?;
        p = &p[..cut];
    }
}

fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text.as_bytes()[..offset];
    let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
    let col = offset
        - before
            .iter()
            .rposition(|&b| b == b'\n')
            .map_or(0, |p| p + 1)
        + 1;
    (line, col)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn diags(text: &str) -> Vec<Diagnostic> {
        match parse(text, "t.toml") {
            Err(LoadError::Invalid { diagnostics, .. }) => diagnostics,
            other => panic!("expected invalid, got {other:?}"),
        }
    }

    fn paper() -> &'static str {
        builtin_text("paper").unwrap()
    }

    /// The paper scenario with one line replaced.
    fn with(old: &str, new: &str) -> String {
        assert!(paper().contains(old), "{old}");
        paper().replacen(old, new, 1)
    }

    fn line_of(text: &str, needle: &str) -> usize {
        text.lines().position(|l| l.contains(needle)).unwrap() + 1
    }

    #[test]
    fn overrides_apply_and_are_checked() {
        let s = builtin("paper").unwrap();
        let o = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();
        let t = apply_overrides(
            &s,
            &o(&[
                "planner.c1=2.0",
                "planner.mutation=multiplicative",
                "uav.max_agl_m=900",
            ]),
        )
        .unwrap();
        assert_eq!(t.planner.c1, 2.0);
        assert_eq!(t.planner.mutation, agripath::MutationMode::Multiplicative);
        assert_eq!(t.uav.max_agl_m, Some(900.0));
        assert_eq!(t.terrain, s.terrain);
        let e = apply_overrides(&s, &o(&["planner.w_min=3.0"]))
            .unwrap_err()
            .to_string();
        assert!(e.contains("planner.w_min"), "{e}");
        let e = apply_overrides(&s, &o(&["planner.warp=9"]))
            .unwrap_err()
            .to_string();
        assert!(e.contains("unknown field"), "{e}");
        let e = apply_overrides(&s, &o(&["planner.c1"]))
            .unwrap_err()
            .to_string();
        assert!(e.contains("KEY=VALUE"), "{e}");
        let e = apply_overrides(&s, &o(&["planner.c1=fast"]))
            .unwrap_err()
            .to_string();
        assert!(e.contains("planner.c1"), "{e}");
    }

    #[test]
    fn builtin_round_trips() {
        let s = builtin("paper").unwrap();
        let again = parse(&to_toml(&s).unwrap(), "x").unwrap();
        assert_eq!(s, again);
    }

    #[test]
    fn unknown_key_named_with_line() {
        let t = with(
            "max_pitch_deg = 30.0",
            "max_pitch_deg = 30.0\nmax_speed = 3.0",
        );
        let d = diags(&t);
        assert_eq!(d[0].key.as_deref(), Some("uav.max_speed"));
        assert_eq!(d[0].line, Some(line_of(&t, "max_speed")));
        assert!(d[0].message.contains("unknown field"), "{}", d[0].message);
    }

    #[test]
    fn wrong_type_named() {
        let t = with("particles = 100", "particles = \"many\"");
        let d = diags(&t);
        assert_eq!(d[0].key.as_deref(), Some("planner.particles"));
        assert_eq!(d[0].line, Some(line_of(&t, "\"many\"")));
    }

    #[test]
    fn nan_and_infinity_refused() {
        let t = with("max_pitch_deg = 30.0", "max_pitch_deg = nan");
        let d = diags(&t);
        assert_eq!(d[0].key.as_deref(), Some("uav.max_pitch_deg"));
        assert_eq!(d[0].line, Some(line_of(&t, "= nan")));
        let t = with("height_m = 600.0", "height_m = inf");
        let d = diags(&t);
        assert_eq!(d[0].key.as_deref(), Some("terrain.mountains[10].height_m"));
        assert_eq!(d[0].line, Some(line_of(&t, "= inf")));
    }

    #[test]
    fn inverted_range_and_negative_spread() {
        let t = with("y = [0.0, 20000.0]", "y = [20000.0, 0.0]");
        let d = diags(&t);
        assert_eq!(d[0].key.as_deref(), Some("space.y"));
        assert_eq!(d[0].line, Some(line_of(&t, "y = [20000.0, 0.0]")));
        let t = with("spread_m = [1100.0, 900.0]", "spread_m = [-1100.0, 900.0]");
        let d = diags(&t);
        assert_eq!(d[0].key.as_deref(), Some("terrain.mountains[7].spread_m"));
    }

    #[test]
    fn endpoints_outside_or_under_terrain() {
        let t = with("[6000.0, 15000.0, 200.0]", "[26000.0, 15000.0, 200.0]");
        let d = diags(&t);
        assert_eq!(d[0].key.as_deref(), Some("start.position"));
        assert!(d[0].message.contains("outside the space"));
        // Under the horseshoe's back wall.
        let t = with("[20000.0, 10000.0, 1000.0]", "[14600.0, 12300.0, 1000.0]");
        let d = diags(&t);
        assert_eq!(d[0].key.as_deref(), Some("goal.position"));
        assert!(
            d[0].message.contains("under the terrain"),
            "{}",
            d[0].message
        );
        assert_eq!(d[0].line, Some(line_of(&t, "[14600.0, 12300.0, 1000.0]")));
    }

    #[test]
    fn cargo_over_the_limit() {
        let t = with("cargo_kg = 5.0", "cargo_kg = 12.5");
        let d = diags(&t);
        assert_eq!(d[0].key.as_deref(), Some("uav.cargo_kg"));
        assert!(d[0].message.contains("maximum cargo"), "{}", d[0].message);
    }

    #[test]
    fn syntax_error_has_a_line() {
        let t = with("[uav]", "[uav");
        let d = diags(&t);
        assert_eq!(d[0].line, Some(line_of(&t, "[uav")));
        assert!(d[0].message.contains("not valid TOML"));
    }

    #[test]
    fn missing_key_named() {
        let t = with("min_agl_m = 50.0\n", "");
        let d = diags(&t);
        assert!(d[0].message.contains("min_agl_m"), "{:?}", d[0]);
    }

    #[test]
    fn rendered_error_names_file_line_and_key() {
        let t = with("max_pitch_deg = 30.0", "max_pitch_deg = 95.0");
        let e = parse(&t, "field.toml").unwrap_err().to_string();
        let l = line_of(&t, "95.0");
        assert!(e.starts_with(&format!("field.toml:{l}:")), "{e}");
        assert!(e.contains("key `uav.max_pitch_deg`"), "{e}");
    }
}
