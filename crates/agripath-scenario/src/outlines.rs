//! Field outlines from the farm's files: GeoJSON (RFC 7946), KML 2.2, ESRI Shapefile and
//! ISO 11783-10 (ISOXML) task file polygons, outer ring and holes.
//!
//! What the standards allow is read: a UTF-8 byte order mark, KML in any encoding its XML
//! declaration names (ISO-8859-1, Windows-1252, ...), comments and CDATA sections inside
//! `<coordinates>`, repeated consecutive positions (dropped, with a note), and a
//! MultiPolygon (its largest polygon is the field, with a note naming the others).

use agripath::world::field::{signed_area, Outline};

/// Largest outline file read, bytes.
pub const MAX_OUTLINE_BYTES: u64 = 16 * 1024 * 1024;

/// Most positions an outline file may hold in all (its rings together), counted while it is
/// read: the field's own vertex cap is applied after, with the key named.
pub const MAX_OUTLINE_POSITIONS: usize = 1_000_000;

/// The Polygon of a GeoJSON text (RFC 7946): a Polygon or MultiPolygon geometry, a Feature
/// whose geometry is one, or the first such Feature of a FeatureCollection; `[longitude,
/// latitude]` rings, the first the outline, the others holes, each closed (its last position
/// repeating its first, dropped here). Of a MultiPolygon, the largest polygon (with a note).
pub fn geojson_outline(text: &str) -> Result<Outline, String> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let v: serde_json::Value = serde_json::from_str(text).map_err(|e| format!("not JSON ({e})"))?;
    let mut found: Vec<String> = Vec::new();
    let geometry = find_polygon(&v, &mut found).ok_or_else(|| {
        if found.is_empty() {
            "holds no Polygon (a Polygon or MultiPolygon geometry, a Feature or a FeatureCollection of them)".to_string()
        } else {
            found.dedup();
            format!(
                "holds no Polygon or MultiPolygon, only {}",
                found.join(", ")
            )
        }
    })?;
    let mut notes = Vec::new();
    let (kind, coords) = geometry;
    let polygons: Vec<&serde_json::Value> = if kind == "MultiPolygon" {
        coords
            .as_array()
            .ok_or("the MultiPolygon's coordinates are not a list of polygons")?
            .iter()
            .collect()
    } else {
        vec![coords]
    };
    let mut budget = MAX_OUTLINE_POSITIONS;
    let mut parsed: Vec<Vec<Vec<[f64; 2]>>> = Vec::new();
    for (k, poly) in polygons.iter().enumerate() {
        let rings = poly
            .as_array()
            .ok_or_else(|| format!("polygon {k} is not a list of rings"))?;
        let mut out = Vec::new();
        for (r, ring) in rings.iter().enumerate() {
            let pts = ring
                .as_array()
                .ok_or_else(|| format!("ring {r} is not a list of positions"))?;
            budget = take(budget, pts.len())?;
            let mut ps: Vec<[f64; 2]> = Vec::with_capacity(pts.len());
            for (j, p) in pts.iter().enumerate() {
                let c = p
                    .as_array()
                    .filter(|c| c.len() >= 2)
                    .and_then(|c| Some([c[0].as_f64()?, c[1].as_f64()?]))
                    .ok_or_else(|| {
                        format!("ring {r}, position {j} is not [longitude, latitude]")
                    })?;
                lon_lat(c, r, j)?;
                ps.push(c);
            }
            out.push(closed_ring(ps, r, "RFC 7946 3.1.6", &mut notes)?);
        }
        if out.is_empty() {
            return Err(if polygons.len() > 1 {
                format!("polygon {k} of the MultiPolygon has no ring")
            } else {
                "the Polygon has no ring".into()
            });
        }
        parsed.push(out);
    }
    if parsed.is_empty() {
        return Err("the MultiPolygon holds no polygon".into());
    }
    Ok(the_largest(parsed, notes, |n, pick| {
        format!("a MultiPolygon of {n} polygons: the largest, polygon {pick}, is the field; give each of the others its own [[fields]] entry to cover it")
    }))
}

/// The outline of the largest of `parts` (each its outer ring first, then its holes; at
/// least one), with `notes` and, when there are several, the note `several(count, pick)`.
fn the_largest(
    mut parts: Vec<Vec<Vec<[f64; 2]>>>,
    mut notes: Vec<String>,
    several: impl FnOnce(usize, usize) -> String,
) -> Outline {
    let pick = largest(&parts);
    if parts.len() > 1 {
        notes.push(several(parts.len(), pick));
    }
    let mut rings = parts.swap_remove(pick);
    let outer = rings.remove(0);
    Outline {
        outer,
        holes: rings,
        notes,
    }
}

/// The first Polygon or MultiPolygon geometry in `v` (its type and coordinates), and the
/// types of the other geometries met on the way.
fn find_polygon<'a>(
    v: &'a serde_json::Value,
    found: &mut Vec<String>,
) -> Option<(&'a str, &'a serde_json::Value)> {
    let kind = v.get("type")?.as_str()?;
    match kind {
        "Polygon" | "MultiPolygon" => Some((kind, v.get("coordinates")?)),
        "Feature" => find_polygon(v.get("geometry")?, found),
        "FeatureCollection" => v
            .get("features")?
            .as_array()?
            .iter()
            .find_map(|f| find_polygon(f, found)),
        "GeometryCollection" => v
            .get("geometries")?
            .as_array()?
            .iter()
            .find_map(|g| find_polygon(g, found)),
        other => {
            found.push(format!("a {}", other.chars().take(40).collect::<String>()));
            None
        }
    }
}

/// The polygon of the largest outer ring (by area in degrees squared: ranks alike).
fn largest(polys: &[Vec<Vec<[f64; 2]>>]) -> usize {
    let mut best = (0, f64::NEG_INFINITY);
    for (k, p) in polys.iter().enumerate() {
        let a = signed_area(&p[0]).abs();
        if a > best.1 {
            best = (k, a);
        }
    }
    best.0
}

/// `budget` less `n` positions, or the reason the file holds too many.
fn take(budget: usize, n: usize) -> Result<usize, String> {
    budget.checked_sub(n).ok_or_else(|| {
        format!("holds more than {MAX_OUTLINE_POSITIONS} positions; a field's outline has at most a few thousand")
    })
}

/// A longitude and latitude, or the reason not.
fn lon_lat(c: [f64; 2], r: usize, k: usize) -> Result<(), String> {
    if c[0].abs() <= 180.0 && c[1].abs() <= 90.0 {
        Ok(())
    } else {
        Err(format!(
            "ring {r}, position {k}: ({}, {}) is not a longitude and latitude",
            agripath::fmt::num(c[0]),
            agripath::fmt::num(c[1])
        ))
    }
}

/// A ring's positions, closed (its last repeating its first, dropped here), repeated
/// consecutive positions dropped (with a note), at least 3 distinct ones left.
fn closed_ring(
    ps: Vec<[f64; 2]>,
    r: usize,
    spec: &str,
    notes: &mut Vec<String>,
) -> Result<Vec<[f64; 2]>, String> {
    if ps.len() < 4 || ps.first() != ps.last() {
        return Err(format!(
            "ring {r} is not a closed ring of at least 4 positions ({spec})"
        ));
    }
    let given = ps.len();
    let mut out: Vec<[f64; 2]> = Vec::with_capacity(given);
    for p in ps {
        if out.last() != Some(&p) {
            out.push(p);
        }
    }
    // The closing position, and any repeat of the first at the end.
    while out.len() > 1 && out.first() == out.last() {
        out.pop();
    }
    let repeats = given - 1 - out.len();
    if repeats > 0 {
        notes.push(format!(
            "ring {r}: {repeats} repeated consecutive position{} dropped",
            if repeats == 1 { "" } else { "s" }
        ));
    }
    if out.len() < 3 {
        return Err(format!(
            "ring {r} has {} distinct positions; a ring needs at least 3",
            out.len()
        ));
    }
    Ok(out)
}

/// The first Polygon of a KML 2.2 document (bytes in the encoding its XML declaration names,
/// UTF-8 by default, a byte order mark allowed): `outerBoundaryIs` the outline, each
/// `innerBoundaryIs` a hole, `coordinates` as `longitude,latitude[,altitude]` tuples, their
/// text gathered across comments and CDATA sections.
pub fn kml_outline(bytes: &[u8]) -> Result<Outline, String> {
    use quick_xml::events::Event;
    let mut reader = quick_xml::Reader::from_reader(bytes);
    reader.config_mut().trim_text(true);
    let mut buf = Vec::new();
    // Where we are: inside the first Polygon, and in which boundary.
    let (mut in_polygon, mut done) = (false, false);
    let mut boundary: Option<bool> = None; // Some(true): outer.
    let mut coords: Option<String> = None;
    let mut rings: Vec<(bool, Vec<[f64; 2]>)> = Vec::new();
    let mut notes = Vec::new();
    let mut budget = MAX_OUTLINE_POSITIONS;
    let mut others: Vec<String> = Vec::new();
    loop {
        buf.clear();
        let ev = reader.read_event_into(&mut buf).map_err(|e| {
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
                b"coordinates" if boundary.is_some() => coords = Some(String::new()),
                name @ (b"LineString" | b"Point" | b"LinearRing" | b"Model" | b"Track")
                    if !in_polygon =>
                {
                    others.push(format!("a {}", String::from_utf8_lossy(name)));
                }
                _ => {}
            },
            Event::End(e) => match e.local_name().as_ref() {
                b"Polygon" if in_polygon => {
                    in_polygon = false;
                    done = true;
                }
                b"outerBoundaryIs" | b"innerBoundaryIs" => boundary = None,
                b"coordinates" => {
                    if let Some(text) = coords.take() {
                        let r = rings.len();
                        let ps = kml_tuples(&text, r, &mut budget)?;
                        rings.push((
                            boundary == Some(true),
                            closed_ring(ps, r, "KML 2.2 LinearRing", &mut notes)?,
                        ));
                    }
                }
                _ => {}
            },
            Event::Text(t) => {
                if let Some(c) = coords.as_mut() {
                    let s = t
                        .unescape()
                        .map_err(|e| format!("not KML (bad text in coordinates: {e})"))?;
                    c.push(' ');
                    c.push_str(&s);
                }
            }
            Event::CData(t) => {
                if let Some(c) = coords.as_mut() {
                    let s = reader
                        .decoder()
                        .decode(&t)
                        .map_err(|e| format!("not KML (bad CDATA in coordinates: {e})"))?;
                    c.push(' ');
                    c.push_str(&s);
                }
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
    let outer = outer.ok_or_else(|| {
        if others.is_empty() {
            "holds no Polygon with an outerBoundaryIs".to_string()
        } else {
            others.dedup();
            format!(
                "holds no Polygon with an outerBoundaryIs, only {}",
                others.join(", ")
            )
        }
    })?;
    Ok(Outline {
        outer,
        holes,
        notes,
    })
}

/// The `longitude,latitude[,altitude]` tuples of a `coordinates` text.
fn kml_tuples(text: &str, r: usize, budget: &mut usize) -> Result<Vec<[f64; 2]>, String> {
    let mut ps = Vec::new();
    for (k, tuple) in text.split_whitespace().enumerate() {
        *budget = take(*budget, 1)?;
        let mut it = tuple.split(',').map(|v| v.trim().parse::<f64>());
        let c = match (it.next(), it.next()) {
            (Some(Ok(lon)), Some(Ok(lat))) => [lon, lat],
            _ => {
                let shown: String = tuple.chars().take(40).collect();
                return Err(format!(
                    "ring {r}, position {k}: `{shown}` is not longitude,latitude"
                ));
            }
        };
        lon_lat(c, r, k)?;
        ps.push(c);
    }
    Ok(ps)
}

/// The Polygon of an ESRI Shapefile (the `.shp` file's bytes, read with the `shapefile`
/// crate) whose `.prj` (its text, `prj`) declares WGS 84 longitude and latitude: the first
/// polygon record (Polygon, PolygonM or PolygonZ; heights and measures ignored), its largest
/// part (an outer ring, clockwise in the file, with the inner rings that follow it) the
/// field and that part's inner rings its holes. Without a `.prj`, or with one of another
/// coordinate system (a projected one, say UTM), the file is refused: its coordinates would
/// be read as the wrong place.
pub fn shapefile_outline(shp: &[u8], prj: Option<&str>) -> Result<Outline, String> {
    let prj = prj.ok_or(
        "no .prj file beside it: its coordinate system is unknown; agripath reads shapefiles in WGS 84 longitude and latitude (a .prj with GEOGCS[\"GCS_WGS_1984\", ...])",
    )?;
    let squeezed: String = prj
        .chars()
        .filter(|c| !c.is_whitespace())
        .collect::<String>()
        .to_ascii_uppercase();
    let wgs84 = squeezed.starts_with("GEOGCS[")
        && (squeezed.contains("WGS_1984")
            || squeezed.contains("WGS84")
            || squeezed.contains("WGS1984"));
    if !wgs84 {
        let shown: String = prj.trim().chars().take(60).collect();
        return Err(format!(
            "its .prj declares another coordinate system ({shown}...); agripath reads shapefiles in WGS 84 longitude and latitude: reproject the file (EPSG:4326) first"
        ));
    }
    let mut reader = shapefile::ShapeReader::new(std::io::Cursor::new(shp))
        .map_err(|e| format!("not an ESRI Shapefile ({e})"))?;
    let mut notes = Vec::new();
    let mut polygons: Vec<Vec<shapefile::PolygonRing<[f64; 2]>>> = Vec::new();
    let mut others = 0usize;
    let mut kinds: Vec<String> = Vec::new();
    for (k, shape) in reader.iter_shapes().enumerate() {
        let shape = shape.map_err(|e| format!("record {k}: {e}"))?;
        let rings: Vec<shapefile::PolygonRing<[f64; 2]>> = match &shape {
            shapefile::Shape::Polygon(p) => p
                .rings()
                .iter()
                .map(|r| ring_xy(r.points().iter().map(|q| [q.x, q.y]), r))
                .collect(),
            shapefile::Shape::PolygonM(p) => p
                .rings()
                .iter()
                .map(|r| ring_xy(r.points().iter().map(|q| [q.x, q.y]), r))
                .collect(),
            shapefile::Shape::PolygonZ(p) => p
                .rings()
                .iter()
                .map(|r| ring_xy(r.points().iter().map(|q| [q.x, q.y]), r))
                .collect(),
            other => {
                kinds.push(other.shapetype().to_string());
                continue;
            }
        };
        if polygons.is_empty() {
            polygons.push(rings);
        } else {
            others += 1;
        }
    }
    let Some(rings) = polygons.pop() else {
        kinds.dedup();
        return Err(if kinds.is_empty() {
            "holds no polygon record".to_string()
        } else {
            format!("holds no polygon record, only {}", kinds.join(", "))
        });
    };
    if others > 0 {
        notes.push(format!(
            "{} polygon records: the first is the field; give each of the others its own [[fields]] entry to cover it",
            others + 1
        ));
    }
    // Parts: each outer ring with the inner rings that follow it.
    let mut budget = MAX_OUTLINE_POSITIONS;
    let mut parts: Vec<Vec<Vec<[f64; 2]>>> = Vec::new();
    for (r, ring) in rings.into_iter().enumerate() {
        let (outer, pts) = match ring {
            shapefile::PolygonRing::Outer(p) => (true, p),
            shapefile::PolygonRing::Inner(p) => (false, p),
        };
        budget = take(budget, pts.len())?;
        for (j, c) in pts.iter().enumerate() {
            lon_lat(*c, r, j)?;
        }
        let ring = closed_ring(pts, r, "ESRI Shapefile Technical Description", &mut notes)?;
        match (outer, parts.last_mut()) {
            (true, _) => parts.push(vec![ring]),
            (false, Some(part)) => part.push(ring),
            (false, None) => {
                return Err(format!(
                    "ring {r} is a hole (counter-clockwise) before any outer ring"
                ))
            }
        }
    }
    if parts.is_empty() {
        return Err("the polygon record has no ring".into());
    }
    Ok(the_largest(parts, notes, |n, pick| {
        format!("a polygon of {n} parts: the largest, part {pick}, is the field; give each of the others its own [[fields]] entry to cover it")
    }))
}

/// A ring of `points` of the kind (outer or inner) of `like`.
fn ring_xy<P>(
    points: impl Iterator<Item = [f64; 2]>,
    like: &shapefile::PolygonRing<P>,
) -> shapefile::PolygonRing<[f64; 2]> {
    let pts = points.collect();
    match like {
        shapefile::PolygonRing::Outer(_) => shapefile::PolygonRing::Outer(pts),
        shapefile::PolygonRing::Inner(_) => shapefile::PolygonRing::Inner(pts),
    }
}

/// The field boundary of an ISO 11783-10 task file (ISOXML, `TASKDATA.XML`, the format farm
/// management systems and terminals exchange): the first partfield (`PFD`) that has a
/// boundary polygon (`PLN` of type `A="1"`), its exterior line string (`LSG A="1"`) the
/// outline and its interior ones (`A="2"`) holes, points (`PNT`) as `C` latitude and `D`
/// longitude in degrees. A ring's closing point is implicit in ISOXML (the first point may
/// or may not be repeated at the end). Of several exterior line strings in one polygon
/// (ISOXML 3's quasi multipolygon), or several boundary polygons, the largest is the field,
/// with a note.
pub fn isoxml_outline(bytes: &[u8]) -> Result<Outline, String> {
    use quick_xml::events::{BytesStart, Event};
    let mut reader = quick_xml::Reader::from_reader(bytes);
    reader.config_mut().trim_text(true);
    let attr = |e: &BytesStart<'_>, key: &[u8], d: quick_xml::Decoder| -> Option<String> {
        e.attributes()
            .flatten()
            .find(|a| a.key.as_ref() == key)
            .and_then(|a| a.decode_and_unescape_value(d).ok().map(|v| v.into_owned()))
    };
    let mut buf = Vec::new();
    let mut budget = MAX_OUTLINE_POSITIONS;
    let mut notes = Vec::new();
    // The partfield being read (its name), whether in a boundary polygon, the kind of the
    // line string being read (Some(true): exterior) and its points.
    let mut partfield: Option<String> = None;
    let mut in_boundary = false;
    let mut line: Option<(bool, Vec<[f64; 2]>)> = None;
    // Boundary polygons of the first partfield that has one: (exterior, interior) rings.
    type Rings = Vec<Vec<[f64; 2]>>;
    let mut polygons: Vec<(Rings, Rings)> = Vec::new();
    let mut chosen: Option<String> = None;
    let mut external = false;
    let mut partfields = 0usize;
    loop {
        buf.clear();
        let ev = reader.read_event_into(&mut buf).map_err(|e| {
            format!(
                "not ISOXML (XML error at byte {}: {e})",
                reader.buffer_position()
            )
        })?;
        let (e, empty) = match &ev {
            Event::Start(e) => (Some(e.clone()), false),
            Event::Empty(e) => (Some(e.clone()), true),
            Event::End(end) => {
                match end.local_name().as_ref() {
                    b"LSG" => {
                        if let (Some((exterior, pts)), Some(poly)) =
                            (line.take(), polygons.last_mut())
                        {
                            let r = poly.0.len() + poly.1.len();
                            let mut pts = pts;
                            if pts.len() >= 3 && pts.first() != pts.last() {
                                pts.push(pts[0]);
                            }
                            let ring = closed_ring(pts, r, "ISO 11783-10 LSG", &mut notes)?;
                            if exterior {
                                poly.0.push(ring);
                            } else {
                                poly.1.push(ring);
                            }
                        }
                    }
                    b"PLN" => in_boundary = false,
                    b"PFD" => {
                        if chosen.is_none() && !polygons.is_empty() {
                            chosen = Some(partfield.clone().unwrap_or_default());
                        }
                        if chosen.is_none() {
                            polygons.clear();
                        }
                        partfield = None;
                    }
                    _ => {}
                }
                (None, false)
            }
            Event::Eof => break,
            _ => (None, false),
        };
        let Some(e) = e else { continue };
        let d = reader.decoder();
        match e.local_name().as_ref() {
            b"XFR" => external = true,
            b"PFD" if !empty => {
                partfields += 1;
                if chosen.is_none() {
                    partfield = Some(attr(&e, b"C", d).unwrap_or_else(|| {
                        attr(&e, b"A", d).unwrap_or_else(|| "unnamed".to_string())
                    }));
                }
            }
            b"PLN" if !empty && partfield.is_some() && chosen.is_none() => {
                in_boundary = attr(&e, b"A", d).as_deref() == Some("1");
                if in_boundary {
                    polygons.push((Vec::new(), Vec::new()));
                }
            }
            b"LSG" if !empty && in_boundary => {
                line = match attr(&e, b"A", d).as_deref() {
                    Some("1") => Some((true, Vec::new())),
                    Some("2") => Some((false, Vec::new())),
                    _ => None,
                };
            }
            b"PNT" => {
                if let Some((_, pts)) = line.as_mut() {
                    let r = polygons.last().map_or(0, |p| p.0.len() + p.1.len());
                    let j = pts.len();
                    budget = take(budget, 1)?;
                    let num =
                        |key: &[u8]| attr(&e, key, d).and_then(|v| v.trim().parse::<f64>().ok());
                    let c = match (num(b"D"), num(b"C")) {
                        (Some(lon), Some(lat)) => [lon, lat],
                        _ => {
                            return Err(format!(
                            "ring {r}, point {j}: no PointEast (D) and PointNorth (C) in degrees"
                        ))
                        }
                    };
                    lon_lat(c, r, j)?;
                    pts.push(c);
                }
            }
            _ => {}
        }
    }
    if chosen.is_none() {
        return Err(if external {
            "holds no partfield boundary here; its partfields are in external files (XFR): name the file that holds the PFD".to_string()
        } else {
            "holds no partfield boundary (a PFD with a PLN of type 1 and an exterior LSG)"
                .to_string()
        });
    }
    // Every exterior ring with the interior rings of its polygon; the largest is the field.
    let mut parts: Vec<Vec<Vec<[f64; 2]>>> = Vec::new();
    for (exteriors, interiors) in polygons {
        let n = exteriors.len();
        for (k, ext) in exteriors.into_iter().enumerate() {
            let mut part = vec![ext];
            // Of a quasi multipolygon, the holes go with its first exterior.
            if k == 0 || n == 1 {
                part.extend(interiors.iter().cloned());
            }
            parts.push(part);
        }
    }
    if parts.is_empty() {
        return Err("its boundary polygon has no exterior line string (LSG A=\"1\")".into());
    }
    if partfields > 1 {
        notes.push(format!(
            "{partfields} partfields: the first with a boundary, {}, is the field; give each of the others its own [[fields]] entry to cover it",
            chosen.unwrap_or_default()
        ));
    }
    Ok(the_largest(parts, notes, |n, pick| {
        format!("a boundary of {n} exterior rings: the largest, ring {pick}, is the field")
    }))
}
