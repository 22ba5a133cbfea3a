//! Radar scan files: CSV with a header naming the columns, `#` comments allowed.
//!
//! - Cartesian, local frame: `x_m, y_m, z_m` (or `x, y, z`), metres.
//! - Polar, from the scan's `sensor` position: `range_m, azimuth_deg, elevation_deg`
//!   (or `range, azimuth, elevation`). The azimuth is measured clockwise from the sensor's
//!   `heading_deg` (a compass bearing, clockwise from north = +y); the elevation upwards
//!   from the horizontal. A return at range r lies at
//!   `sensor + r (cos e sin b, cos e cos b, sin e)` with bearing `b = heading + azimuth`.
//! - Either may carry a `strength` column.

use agripath::world::Detection;

/// Most detections one scan file may hold.
pub const MAX_DETECTIONS: usize = 20_000_000;

enum Layout {
    Cartesian([usize; 3]),
    Polar([usize; 3]),
}

/// Parses scan text; `name` names it in errors (`name:line: reason`).
pub fn parse_scan(
    text: &str,
    name: &str,
    sensor: Option<[f64; 3]>,
    heading_deg: f64,
) -> Result<Vec<Detection>, String> {
    let mut reader = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let headers = reader
        .headers()
        .map_err(|e| format!("{name}: cannot read the header: {e}"))?
        .clone();
    let col = |names: &[&str]| {
        headers
            .iter()
            .position(|h| names.iter().any(|n| h.eq_ignore_ascii_case(n)))
    };
    let xyz = [col(&["x_m", "x"]), col(&["y_m", "y"]), col(&["z_m", "z"])];
    let polar = [
        col(&["range_m", "range"]),
        col(&["azimuth_deg", "azimuth"]),
        col(&["elevation_deg", "elevation"]),
    ];
    let layout = match (xyz, polar) {
        ([Some(x), Some(y), Some(z)], _) => Layout::Cartesian([x, y, z]),
        (_, [Some(r), Some(a), Some(e)]) => Layout::Polar([r, a, e]),
        _ => {
            return Err(format!(
                "{name}:1: the header ({} columns) names neither x_m, y_m, z_m nor range_m, azimuth_deg, elevation_deg",
                headers.len()
            ))
        }
    };
    let sensor = match (&layout, sensor) {
        (Layout::Polar(_), None) => {
            return Err(format!(
            "{name}: a polar scan (range, azimuth, elevation) needs the scan's `sensor` position"
        ))
        }
        (_, s) => s.unwrap_or([0.0; 3]),
    };
    let strength = col(&["strength"]);
    let heading = heading_deg.to_radians();
    let mut out = Vec::new();
    for record in reader.records() {
        let record = record.map_err(|e| {
            let line = e.position().map_or(0, |p| p.line());
            format!("{name}:{line}: {e}")
        })?;
        let line = record.position().map_or(0, |p| p.line());
        let num = |i: usize, what: &str| -> Result<f64, String> {
            let field = record.get(i).unwrap_or("");
            let v: f64 = field
                .parse()
                .map_err(|_| format!("{name}:{line}: {what} `{}` is not a number", shown(field)))?;
            if v.is_finite() {
                Ok(v)
            } else {
                Err(format!(
                    "{name}:{line}: {what} must be finite, got {}",
                    shown(field)
                ))
            }
        };
        let position = match layout {
            Layout::Cartesian([x, y, z]) => [num(x, "x")?, num(y, "y")?, num(z, "z")?],
            Layout::Polar([r, a, e]) => {
                let range = num(r, "range")?;
                let azimuth = num(a, "azimuth")?;
                let elevation = num(e, "elevation")?;
                if range < 0.0 {
                    return Err(format!(
                        "{name}:{line}: range must be 0 or more, got {range}"
                    ));
                }
                if !(-90.0..=90.0).contains(&elevation) {
                    return Err(format!(
                        "{name}:{line}: elevation must be between -90 and 90 degrees, got {elevation}"
                    ));
                }
                let b = heading + azimuth.to_radians();
                let e = elevation.to_radians();
                let h = range * e.cos();
                [
                    sensor[0] + h * b.sin(),
                    sensor[1] + h * b.cos(),
                    sensor[2] + range * e.sin(),
                ]
            }
        };
        let strength = match strength {
            Some(i) => Some(num(i, "strength")?),
            None => None,
        };
        if out.len() == MAX_DETECTIONS {
            return Err(format!(
                "{name}:{line}: more than {MAX_DETECTIONS} detections"
            ));
        }
        out.push(Detection { position, strength });
    }
    Ok(out)
}

/// A field of the file as an error message shows it: at most 24 characters, so that a
/// message identifies the problem without echoing the file.
fn shown(field: &str) -> String {
    let mut out: String = field.chars().take(24).collect();
    if field.chars().count() > 24 {
        out.push_str("...");
    }
    out
}
