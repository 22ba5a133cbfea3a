//! Field outlines from the farm's files: GeoJSON (RFC 7946) and KML 2.2 polygons, outer
//! ring and holes.

/// Largest GeoJSON outline file read, bytes.
pub const MAX_OUTLINE_BYTES: u64 = 16 * 1024 * 1024;

/// The first Polygon of a GeoJSON text (RFC 7946): a Polygon geometry, a Feature whose
/// geometry is one, or the first such Feature of a FeatureCollection; `[longitude,
/// latitude]` rings, the first the outline, the others holes, each closed (its last position
/// repeating its first, dropped here).
pub fn geojson_outline(text: &str) -> Result<agripath::world::field::Outline, String> {
    let v: serde_json::Value = serde_json::from_str(text).map_err(|e| format!("not JSON ({e})"))?;
    fn polygon(v: &serde_json::Value) -> Option<&serde_json::Value> {
        match v.get("type")?.as_str()? {
            "Polygon" => v.get("coordinates"),
            "Feature" => polygon(v.get("geometry")?),
            "FeatureCollection" => v.get("features")?.as_array()?.iter().find_map(polygon),
            _ => None,
        }
    }
    let rings = polygon(&v)
        .and_then(serde_json::Value::as_array)
        .ok_or("holds no Polygon (a Polygon geometry, a Feature or a FeatureCollection of them)")?;
    let mut out: Vec<Vec<[f64; 2]>> = Vec::new();
    for (r, ring) in rings.iter().enumerate() {
        let pts = ring
            .as_array()
            .ok_or_else(|| format!("ring {r} is not a list of positions"))?;
        let mut ps: Vec<[f64; 2]> = Vec::with_capacity(pts.len());
        for (k, p) in pts.iter().enumerate() {
            let c = p
                .as_array()
                .filter(|c| c.len() >= 2)
                .and_then(|c| Some([c[0].as_f64()?, c[1].as_f64()?]))
                .ok_or_else(|| format!("ring {r}, position {k} is not [longitude, latitude]"))?;
            if !(c[0].abs() <= 180.0 && c[1].abs() <= 90.0) {
                return Err(format!(
                    "ring {r}, position {k}: ({}, {}) is not a longitude and latitude",
                    c[0], c[1]
                ));
            }
            ps.push(c);
        }
        out.push(closed_ring(ps, r, "RFC 7946 3.1.6")?);
    }
    if out.is_empty() {
        return Err("the Polygon has no ring".into());
    }
    let outer = out.remove(0);
    Ok(agripath::world::field::Outline { outer, holes: out })
}

/// A ring's positions, closed (its last repeating its first, dropped here), at least 4.
fn closed_ring(mut ps: Vec<[f64; 2]>, r: usize, spec: &str) -> Result<Vec<[f64; 2]>, String> {
    if ps.len() < 4 || ps.first() != ps.last() {
        return Err(format!(
            "ring {r} is not a closed ring of at least 4 positions ({spec})"
        ));
    }
    ps.pop();
    Ok(ps)
}

/// The first Polygon of a KML 2.2 text: `outerBoundaryIs` the outline, each
/// `innerBoundaryIs` a hole, `coordinates` as `longitude,latitude[,altitude]` tuples.
pub fn kml_outline(text: &str) -> Result<agripath::world::field::Outline, String> {
    use quick_xml::events::Event;
    let mut reader = quick_xml::Reader::from_str(text);
    reader.config_mut().trim_text(true);
    // Where we are: inside the first Polygon, and in which boundary.
    let (mut in_polygon, mut done) = (false, false);
    let mut boundary: Option<bool> = None; // Some(true): outer.
    let mut in_coords = false;
    let mut rings: Vec<(bool, Vec<[f64; 2]>)> = Vec::new();
    loop {
        let ev = reader.read_event().map_err(|e| {
            format!(
                "not KML (XML error at byte {}: {e})",
                reader.buffer_position()
            )
        })?;
        match ev {
            Event::Start(e) => match e.local_name().as_ref() {
                b"Polygon" if !done => in_polygon = true,
                b"outerBoundaryIs" if in_polygon => boundary = Some(true),
                b"innerBoundaryIs" if in_polygon => boundary = Some(false),
                b"coordinates" if boundary.is_some() => in_coords = true,
                _ => {}
            },
            Event::End(e) => match e.local_name().as_ref() {
                b"Polygon" if in_polygon => {
                    in_polygon = false;
                    done = true;
                }
                b"outerBoundaryIs" | b"innerBoundaryIs" => boundary = None,
                b"coordinates" => in_coords = false,
                _ => {}
            },
            Event::Text(t) if in_coords => {
                let s = t
                    .unescape()
                    .map_err(|e| format!("not KML (bad text in coordinates: {e})"))?;
                let r = rings.len();
                let mut ps = Vec::new();
                for (k, tuple) in s.split_whitespace().enumerate() {
                    let mut it = tuple.split(',').map(|v| v.trim().parse::<f64>());
                    let c = match (it.next(), it.next()) {
                        (Some(Ok(lon)), Some(Ok(lat))) => [lon, lat],
                        _ => {
                            return Err(format!(
                                "ring {r}, position {k}: `{tuple}` is not longitude,latitude"
                            ))
                        }
                    };
                    if !(c[0].abs() <= 180.0 && c[1].abs() <= 90.0) {
                        return Err(format!(
                            "ring {r}, position {k}: ({}, {}) is not a longitude and latitude",
                            c[0], c[1]
                        ));
                    }
                    ps.push(c);
                }
                rings.push((
                    boundary == Some(true),
                    closed_ring(ps, r, "KML 2.2 LinearRing")?,
                ));
            }
            Event::Eof => break,
            _ => {}
        }
    }
    let mut outer = None;
    let mut holes = Vec::new();
    for (is_outer, ring) in rings {
        if is_outer && outer.is_none() {
            outer = Some(ring);
        } else {
            holes.push(ring);
        }
    }
    let outer = outer.ok_or("holds no Polygon with an outerBoundaryIs")?;
    Ok(agripath::world::field::Outline { outer, holes })
}
