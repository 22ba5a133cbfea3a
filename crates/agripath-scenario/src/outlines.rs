//! Field outlines from the farm's files: GeoJSON (RFC 7946), KML 2.2, ESRI Shapefile and
//! ISO 11783-10 (ISOXML) task file polygons, outer ring and holes.
//!
//! What the standards allow is read: a UTF-8 byte order mark, KML in any encoding its XML
//! declaration names (ISO-8859-1, Windows-1252, ...), comments and CDATA sections inside
//! `<coordinates>`, repeated consecutive positions (dropped, with a note), and several
//! polygons in one file (a MultiPolygon, a FeatureCollection, several Placemarks, polygon
//! records, parts or partfields): each is a field of its own, named by the file where it
//! names them ([`OutlinePart::name`]), with a note saying how many there are.

use agripath::world::field::{Outline, OutlinePart};

/// Largest outline file read, bytes.
pub const MAX_OUTLINE_BYTES: u64 = 16 * 1024 * 1024;

/// Most positions an outline file may hold in all (its rings together), counted while it is
/// read: the field's own vertex cap is applied after, with the key named.
pub const MAX_OUTLINE_POSITIONS: usize = 1_000_000;

/// The outline in `bytes` of a file with the extension `ext` (lower case: `geojson` or
/// `json`, `kml`, `shp` with its `.prj` text `prj`, `xml`), read as the loader reads a
/// field's `file`.
pub fn outline_of(ext: &str, bytes: &[u8], prj: Option<&str>) -> Result<Outline, String> {
    match ext {
        "kml" => kml_outline(bytes),
        "xml" => isoxml_outline(bytes),
        "shp" => shapefile_outline(bytes, prj),
        _ => std::str::from_utf8(bytes)
            .map_err(|e| {
                format!(
                    "not UTF-8 text (byte {}); GeoJSON is UTF-8 (RFC 8259)",
                    e.valid_up_to()
                )
            })
            .and_then(geojson_outline),
    }
}

/// The polygons of a GeoJSON text (RFC 7946): every Polygon and MultiPolygon geometry of
/// the document (a geometry, a Feature, a FeatureCollection or a GeometryCollection of
/// them), in document order, each named by its Feature's `name` property where it has one;
/// `[longitude, latitude]` rings, the first the outline, the others holes, each closed (its
/// last position repeating its first, dropped here).
pub fn geojson_outline(text: &str) -> Result<Outline, String> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let v: serde_json::Value = serde_json::from_str(text).map_err(|e| format!("not JSON ({e})"))?;
    let mut found: Vec<String> = Vec::new();
    let mut geometries = Vec::new();
    find_polygons(&v, None, &mut found, &mut geometries);
    if geometries.is_empty() {
        return Err(if found.is_empty() {
            "holds no Polygon (a Polygon or MultiPolygon geometry, a Feature or a FeatureCollection of them)".to_string()
        } else {
            found.dedup();
            format!(
                "holds no Polygon or MultiPolygon, only {}",
                found.join(", ")
            )
        });
    }
    let mut notes = Vec::new();
    let mut budget = MAX_OUTLINE_POSITIONS;
    let mut parts: Vec<Part> = Vec::new();
    for (name, kind, coords) in geometries {
        let polygons: Vec<&serde_json::Value> = if kind == "MultiPolygon" {
            coords
                .as_array()
                .ok_or("a MultiPolygon's coordinates are not a list of polygons")?
                .iter()
                .collect()
        } else {
            vec![coords]
        };
        for poly in polygons {
            let k = parts.len();
            let rings = poly
                .as_array()
                .ok_or_else(|| format!("polygon {} is not a list of rings", k + 1))?;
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
                return Err(format!("polygon {} has no ring", k + 1));
            }
            parts.push((name.clone(), out));
        }
    }
    outline(parts, notes)
}

/// A polygon read from a file: the name the file gives it, its outer ring and its holes.
type Part = (Option<String>, Vec<Vec<[f64; 2]>>);

/// The outline of `parts` (each its outer ring first, then its holes), with `notes` and,
/// when there are several, a note saying each is a field of its own.
fn outline(parts: Vec<Part>, mut notes: Vec<String>) -> Result<Outline, String> {
    if parts.is_empty() {
        return Err("holds no polygon".into());
    }
    if parts.len() > 1 {
        notes.push(format!(
            "{} polygons: each is covered as a field of its own, named by its number (from 1, in the file's order); `parts = [..]` picks some",
            parts.len()
        ));
    }
    Ok(Outline {
        parts: parts
            .into_iter()
            .map(|(name, mut rings)| {
                let outer = rings.remove(0);
                OutlinePart {
                    outer,
                    holes: rings,
                    name,
                }
            })
            .collect(),
        notes,
    })
}

/// Every Polygon and MultiPolygon geometry in `v` (the name of the Feature that holds it,
/// its type and coordinates), into `out`, and the types of the other geometries met on the
/// way into `found`.
fn find_polygons<'a>(
    v: &'a serde_json::Value,
    name: Option<&str>,
    found: &mut Vec<String>,
    out: &mut Vec<(Option<String>, &'a str, &'a serde_json::Value)>,
) {
    let Some(kind) = v.get("type").and_then(|t| t.as_str()) else {
        return;
    };
    let list = |key: &str| v.get(key).and_then(|l| l.as_array()).into_iter().flatten();
    match kind {
        "Polygon" | "MultiPolygon" => {
            if let Some(c) = v.get("coordinates") {
                out.push((name.map(str::to_string), kind, c));
            }
        }
        "Feature" => {
            let own = v
                .get("properties")
                .and_then(|p| ["name", "Name", "NAME"].iter().find_map(|k| p.get(*k)))
                .and_then(|n| n.as_str());
            if let Some(g) = v.get("geometry") {
                find_polygons(g, own.or(name), found, out);
            }
        }
        "FeatureCollection" => {
            for f in list("features") {
                find_polygons(f, name, found, out);
            }
        }
        "GeometryCollection" => {
            for g in list("geometries") {
                find_polygons(g, name, found, out);
            }
        }
        other => found.push(format!("a {}", other.chars().take(40).collect::<String>())),
    }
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

/// Every Polygon of a KML 2.2 document (bytes in the encoding its XML declaration names,
/// UTF-8 by default, a byte order mark allowed), in document order, each named by its
/// Placemark's `name`: `outerBoundaryIs` the outline, each `innerBoundaryIs` a hole,
/// `coordinates` as `longitude,latitude[,altitude]` tuples, their text gathered across
/// comments and CDATA sections.
pub fn kml_outline(bytes: &[u8]) -> Result<Outline, String> {
    use quick_xml::events::Event;
    let mut reader = quick_xml::Reader::from_reader(bytes);
    reader.config_mut().trim_text(true);
    let mut buf = Vec::new();
    // Where we are: inside a Polygon, and in which boundary; the Placemark's name.
    let mut in_polygon = false;
    let mut boundary: Option<bool> = None; // Some(true): outer.
    let mut coords: Option<String> = None;
    let (mut in_placemark, mut placemark): (bool, Option<String>) = (false, None);
    let mut name_text: Option<String> = None;
    let mut rings: Vec<(bool, Vec<[f64; 2]>)> = Vec::new();
    let mut parts: Vec<Part> = Vec::new();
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
        let text = |t: String, into: &mut Option<String>| {
            if let Some(c) = into.as_mut() {
                c.push(' ');
                c.push_str(&t);
            }
        };
        match ev {
            Event::Start(e) => match e.local_name().as_ref() {
                b"Placemark" => (in_placemark, placemark) = (true, None),
                b"name" if in_placemark && !in_polygon => name_text = Some(String::new()),
                b"Polygon" => {
                    in_polygon = true;
                    rings.clear();
                }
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
                b"Placemark" => (in_placemark, placemark) = (false, None),
                b"name" => {
                    if let Some(n) = name_text.take() {
                        placemark = Some(n.trim().to_string());
                    }
                }
                b"Polygon" if in_polygon => {
                    in_polygon = false;
                    let k = parts.len() + 1;
                    let mut outer = None;
                    let mut holes = Vec::new();
                    for (is_outer, ring) in rings.drain(..) {
                        if is_outer && outer.is_none() {
                            outer = Some(ring);
                        } else {
                            holes.push(ring);
                        }
                    }
                    let outer =
                        outer.ok_or_else(|| format!("polygon {k} has no outerBoundaryIs"))?;
                    let mut all = vec![outer];
                    all.extend(holes);
                    parts.push((placemark.clone(), all));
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
            Event::Text(t) if coords.is_some() || name_text.is_some() => {
                let s = t
                    .unescape()
                    .map_err(|e| format!("not KML (bad text: {e})"))?
                    .into_owned();
                text(s.clone(), &mut coords);
                text(s, &mut name_text);
            }
            Event::CData(t) if coords.is_some() || name_text.is_some() => {
                let s = reader
                    .decoder()
                    .decode(&t)
                    .map_err(|e| format!("not KML (bad CDATA: {e})"))?
                    .into_owned();
                text(s.clone(), &mut coords);
                text(s, &mut name_text);
            }
            Event::Eof => break,
            _ => {}
        }
    }
    if parts.is_empty() {
        return Err(if others.is_empty() {
            "holds no Polygon with an outerBoundaryIs".to_string()
        } else {
            others.dedup();
            format!(
                "holds no Polygon with an outerBoundaryIs, only {}",
                others.join(", ")
            )
        });
    }
    outline(parts, notes)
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

/// The polygons of an ESRI Shapefile (the `.shp` file's bytes, read with the `shapefile`
/// crate) whose `.prj` (its text, `prj`) declares WGS 84 longitude and latitude: of every
/// polygon record (Polygon, PolygonM or PolygonZ; heights and measures ignored), in file
/// order, every part (an outer ring, clockwise in the file, with the inner rings that
/// follow it, its holes). Without a `.prj`, or with one of another coordinate system (a
/// projected one, say UTM), the file is refused: its coordinates would be read as the
/// wrong place.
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
        // Only printable characters of it, and few (it may be anything).
        let shown = super_short(prj.trim());
        return Err(format!(
            "its .prj declares another coordinate system ({shown}); agripath reads shapefiles in WGS 84 longitude and latitude: reproject the file (EPSG:4326) first"
        ));
    }
    let mut reader = shapefile::ShapeReader::new(std::io::Cursor::new(shp))
        .map_err(|e| format!("not an ESRI Shapefile ({e})"))?;
    let mut notes = Vec::new();
    let mut kinds: Vec<String> = Vec::new();
    let mut budget = MAX_OUTLINE_POSITIONS;
    let mut parts: Vec<Part> = Vec::new();
    let mut records = 0usize;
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
        records += 1;
        // Parts: each outer ring with the inner rings that follow it. A record whose first
        // ring runs counter-clockwise was written the other way round (outer rings
        // counter-clockwise, as GeoJSON's): its rings are read with their roles swapped,
        // and the validation then checks that every hole lies inside its outline.
        let first = parts.len();
        let swapped = matches!(rings.first(), Some(shapefile::PolygonRing::Inner(_)));
        if swapped {
            notes.push(format!(
                "record {k}: its rings run the other way (the outline counter-clockwise): read with outlines and holes swapped"
            ));
        }
        for (r, ring) in rings.into_iter().enumerate() {
            let (outer, pts) = match ring {
                shapefile::PolygonRing::Outer(p) => (!swapped, p),
                shapefile::PolygonRing::Inner(p) => (swapped, p),
            };
            budget = take(budget, pts.len())?;
            for (j, c) in pts.iter().enumerate() {
                lon_lat(*c, r, j).map_err(|e| format!("record {k}: {e}"))?;
            }
            let ring = closed_ring(pts, r, "ESRI Shapefile Technical Description", &mut notes)
                .map_err(|e| format!("record {k}: {e}"))?;
            let begun = first < parts.len();
            if outer {
                parts.push((None, vec![ring]));
            } else if let Some(part) = parts.last_mut().filter(|_| begun) {
                part.1.push(ring);
            } else {
                return Err(format!(
                    "record {k}: ring {r} is a hole before any outer ring (a shapefile's outer rings run clockwise, its holes counter-clockwise)"
                ));
            }
        }
        if parts.len() == first {
            return Err(format!("record {k}: the polygon record has no ring"));
        }
    }
    if records == 0 {
        kinds.dedup();
        return Err(if kinds.is_empty() {
            "holds no polygon record".to_string()
        } else {
            format!("holds no polygon record, only {}", kinds.join(", "))
        });
    }
    outline(parts, notes)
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

/// The field boundaries of an ISO 11783-10 task file (ISOXML, `TASKDATA.XML`, the format
/// farm management systems and terminals exchange): of every partfield (`PFD`) that has a
/// boundary polygon (`PLN` of type `A="1"`), in file order and named by the partfield's
/// designator, each exterior line string (`LSG A="1"`) an outline and the interior ones
/// (`A="2"`) its holes, points (`PNT`) as `C` latitude and `D` longitude in degrees. A
/// ring's closing point is implicit in ISOXML (the first point may or may not be repeated
/// at the end). Of several exterior line strings in one polygon (ISOXML 3's quasi
/// multipolygon), the holes go with the first.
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
    // Boundary polygons of the partfield being read: (exterior, interior) rings.
    type Rings = Vec<Vec<[f64; 2]>>;
    let mut polygons: Vec<(Rings, Rings)> = Vec::new();
    let mut parts: Vec<Part> = Vec::new();
    let mut external = false;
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
                        // Every exterior ring with the interior rings of its polygon.
                        for (exteriors, interiors) in polygons.drain(..) {
                            let n = exteriors.len();
                            for (k, ext) in exteriors.into_iter().enumerate() {
                                let mut part = vec![ext];
                                // Of a quasi multipolygon, the holes go with its first
                                // exterior.
                                if k == 0 || n == 1 {
                                    part.extend(interiors.iter().cloned());
                                }
                                parts.push((partfield.clone(), part));
                            }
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
                if let Some(outer) = &partfield {
                    // Partfields are children of the task data, never of each other: the
                    // outer one's boundary would be lost.
                    return Err(format!(
                        "a partfield (PFD) starts inside partfield `{}` before that one ends; ISO 11783-10 partfields are not nested",
                        super_short(outer)
                    ));
                }
                polygons.clear();
                partfield = Some(
                    attr(&e, b"C", d)
                        .or_else(|| attr(&e, b"A", d))
                        .unwrap_or_default(),
                );
            }
            b"PLN" if !empty && partfield.is_some() => {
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
    if external && !parts.is_empty() {
        notes.push(
            "the file also refers to external files (XFR) whose partfields are not read here; name each such file as a field of its own".to_string(),
        );
    }
    if parts.is_empty() {
        return Err(if external {
            "holds no partfield boundary here; its partfields are in external files (XFR): name the file that holds the PFD".to_string()
        } else {
            "holds no partfield boundary (a PFD with a PLN of type 1 and an exterior LSG)"
                .to_string()
        });
    }
    outline(parts, notes)
}

/// A name from a file, for a message: at most 24 printable characters.
fn super_short(name: &str) -> String {
    let clean: String = name
        .chars()
        .take(24)
        .map(|c| if c.is_control() { ' ' } else { c })
        .collect();
    if name.chars().count() > 24 {
        format!("{clean}…")
    } else {
        clean
    }
}
