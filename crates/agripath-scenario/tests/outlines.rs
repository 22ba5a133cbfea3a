//! Field outlines from GeoJSON, KML, shapefile and ISOXML files: the rings read, the holes,
//! every polygon of a file, and what is refused.

use agripath_scenario::{geojson_outline, kml_outline};

const RING: &str = "10.40,52.30 10.41,52.30 10.41,52.31 10.40,52.31 10.40,52.30";

#[test]
fn kml_polygons_read_their_outline_and_holes() {
    let kml = format!(
        r#"<?xml version="1.0" encoding="UTF-8"?>
<kml xmlns="http://www.opengis.net/kml/2.2"><Document><Placemark><name>north</name>
<Polygon><outerBoundaryIs><LinearRing><coordinates>
  {RING}
</coordinates></LinearRing></outerBoundaryIs>
<innerBoundaryIs><LinearRing><coordinates>10.402,52.302,0 10.404,52.302,0 10.404,52.304,0 10.402,52.302,0</coordinates></LinearRing></innerBoundaryIs>
</Polygon></Placemark>
<Placemark><Polygon><outerBoundaryIs><LinearRing><coordinates>0,0 1,0 1,1 0,0</coordinates></LinearRing></outerBoundaryIs></Polygon></Placemark>
</Document></kml>"#
    );
    let o = kml_outline(kml.as_bytes()).expect("a polygon");
    assert_eq!(o.parts.len(), 2, "every Polygon");
    let p = &o.parts[0];
    assert_eq!(p.outer.len(), 4, "closed ring, last position dropped");
    assert_eq!(p.outer[1], [10.41, 52.30]);
    assert_eq!(p.holes.len(), 1, "the hole goes with its own Polygon");
    assert_eq!(p.holes[0].len(), 3);
    assert_eq!(p.name.as_deref(), Some("north"), "named by its Placemark");
    assert_eq!(o.parts[1].outer, vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]);
    assert_eq!(
        (o.parts[1].holes.len(), o.parts[1].name.as_ref()),
        (0, None)
    );
    assert!(
        o.notes.iter().any(|n| n.contains("2 polygons")),
        "{:?}",
        o.notes
    );
    // A prefixed namespace reads the same.
    let prefixed = kml
        .replace("<kml xmlns=", "<k:kml xmlns:k=")
        .replace("</kml>", "</k:kml>")
        .replace("<Polygon>", "<k:Polygon>")
        .replace("</Polygon>", "</k:Polygon>");
    assert_eq!(
        kml_outline(prefixed.as_bytes()).expect("prefixed").parts,
        o.parts
    );
}

#[test]
fn broken_outlines_are_refused_with_the_reason() {
    let open = format!(
        "<kml><Polygon><outerBoundaryIs><LinearRing><coordinates>{}</coordinates></LinearRing></outerBoundaryIs></Polygon></kml>",
        "10.40,52.30 10.41,52.30 10.41,52.31 10.40,52.31"
    );
    assert!(kml_outline(open.as_bytes())
        .unwrap_err()
        .contains("not a closed ring"));
    let bad = "<kml><Polygon><outerBoundaryIs><LinearRing><coordinates>10.4;52.3 1,2 3,4 10.4;52.3</coordinates></LinearRing></outerBoundaryIs></Polygon></kml>";
    assert!(kml_outline(bad.as_bytes())
        .unwrap_err()
        .contains("not longitude,latitude"));
    assert!(kml_outline(b"<kml><Document/></kml>")
        .unwrap_err()
        .contains("no Polygon"));
    assert!(kml_outline(b"<kml><Polygon></kml>")
        .unwrap_err()
        .contains("not KML"));
    let far = "<kml><Polygon><outerBoundaryIs><LinearRing><coordinates>200,0 1,0 1,1 200,0</coordinates></LinearRing></outerBoundaryIs></Polygon></kml>";
    assert!(kml_outline(far.as_bytes())
        .unwrap_err()
        .contains("not a longitude and latitude"));
    // GeoJSON likewise.
    let g =
        r#"{"type": "Polygon", "coordinates": [[[10.4, 52.3], [10.41, 52.3], [10.41, 52.31]]]}"#;
    assert!(geojson_outline(g).unwrap_err().contains("closed ring"));
    assert!(
        geojson_outline(r#"{"type": "Point", "coordinates": [1, 2]}"#)
            .unwrap_err()
            .contains("no Polygon")
    );
    assert!(geojson_outline("{").unwrap_err().contains("not JSON"));
}

/// A KML polygon around `coordinates` (the text inside the element, as given).
fn kml_with(coordinates: &str) -> String {
    format!(
        "<kml><Placemark><Polygon><outerBoundaryIs><LinearRing><coordinates>{coordinates}</coordinates></LinearRing></outerBoundaryIs></Polygon></Placemark></kml>"
    )
}

#[test]
fn what_the_standards_allow_is_read() {
    let plain = kml_outline(kml_with(RING).as_bytes()).expect("plain");
    // A comment and a CDATA section inside <coordinates> (XML allows both in text).
    let commented = kml_with(
        "10.40,52.30 <!-- corner --> 10.41,52.30 <![CDATA[10.41,52.31 10.40,52.31]]> 10.40,52.30",
    );
    assert_eq!(
        kml_outline(commented.as_bytes())
            .expect("comment and CDATA")
            .parts[0]
            .outer,
        plain.parts[0].outer
    );
    // ISO-8859-1, declared: a name with a byte above 127 before the coordinates.
    let mut latin1 = b"<?xml version=\"1.0\" encoding=\"ISO-8859-1\"?>".to_vec();
    let body = kml_with(RING).replace("<Placemark>", "<Placemark><name>Gro\u{df}feld</name>");
    latin1.extend(body.chars().map(|c| c as u32 as u8));
    assert!(std::str::from_utf8(&latin1).is_err(), "not UTF-8");
    let named = kml_outline(&latin1).expect("latin-1");
    assert_eq!(named.parts[0].outer, plain.parts[0].outer);
    assert_eq!(named.parts[0].name.as_deref(), Some("Gro\u{df}feld"));
    // A UTF-8 byte order mark, in both formats.
    let bom = format!("\u{feff}{}", kml_with(RING));
    assert_eq!(kml_outline(bom.as_bytes()).expect("BOM").parts, plain.parts);
    let g = r#"{"type": "Polygon", "coordinates": [[[10.4, 52.3], [10.41, 52.3], [10.41, 52.31], [10.4, 52.31], [10.4, 52.3]]]}"#;
    let o = geojson_outline(&format!("\u{feff}{g}")).expect("BOM");
    assert_eq!(o.parts, plain.parts);
    assert!(o.notes.is_empty());
    // A repeated consecutive vertex is dropped, with a note.
    let repeated = g.replace("[10.41, 52.3],", "[10.41, 52.3], [10.41, 52.3],");
    let o = geojson_outline(&repeated).expect("repeated vertex");
    assert_eq!(o.parts, plain.parts);
    assert_eq!(o.notes, ["ring 0: 1 repeated consecutive position dropped"]);
    // A MultiPolygon: each polygon a field of its own, named by its Feature, with a note;
    // a FeatureCollection: every Feature's polygons, in order.
    let multi = r#"{"type": "Feature", "properties": {"name": "farm"}, "geometry": {"type": "MultiPolygon", "coordinates": [
        [[[10.5, 52.5], [10.501, 52.5], [10.501, 52.501], [10.5, 52.5]]],
        [[[10.4, 52.3], [10.41, 52.3], [10.41, 52.31], [10.4, 52.31], [10.4, 52.3]]]]}}"#;
    let o = geojson_outline(multi).expect("MultiPolygon");
    assert_eq!(o.parts.len(), 2);
    assert_eq!(o.parts[1].outer, plain.parts[0].outer);
    assert_eq!(o.parts[0].outer.len(), 3);
    assert!(o.parts.iter().all(|p| p.name.as_deref() == Some("farm")));
    assert!(o.notes[0].contains("2 polygons"), "{:?}", o.notes);
    let collection = format!(
        r#"{{"type": "FeatureCollection", "features": [{multi}, {{"type": "Feature", "properties": {{"Name": "meadow"}}, "geometry": {g}}}, {{"type": "Feature", "properties": null, "geometry": {g}}}]}}"#
    );
    let o = geojson_outline(&collection).expect("FeatureCollection");
    let names: Vec<Option<&str>> = o.parts.iter().map(|p| p.name.as_deref()).collect();
    assert_eq!(names, [Some("farm"), Some("farm"), Some("meadow"), None]);
    assert_eq!(o.parts[3].outer, plain.parts[0].outer);
}

#[test]
fn messages_name_the_geometry_found() {
    let e = geojson_outline(
        r#"{"type": "FeatureCollection", "features": [{"type": "Feature", "geometry": {"type": "LineString", "coordinates": [[1, 2], [3, 4]]}}]}"#,
    )
    .unwrap_err();
    assert!(e.contains("only a LineString"), "{e}");
    let e = kml_outline(b"<kml><Placemark><LineString><coordinates>1,2 3,4</coordinates></LineString></Placemark></kml>").unwrap_err();
    assert!(e.contains("only a LineString"), "{e}");
    // A ring of one point repeated is not a ring.
    let e = geojson_outline(
        r#"{"type": "Polygon", "coordinates": [[[1, 2], [1, 2], [1, 2], [1, 2]]]}"#,
    )
    .unwrap_err();
    assert!(e.contains("1 distinct positions"), "{e}");
}

/// A shapefile's bytes holding `polygons`, written by the `shapefile` crate.
fn shp(polygons: &[shapefile::Polygon]) -> Vec<u8> {
    let mut out = std::io::Cursor::new(Vec::new());
    {
        let mut w = shapefile::ShapeWriter::new(&mut out);
        for p in polygons {
            w.write_shape(p).expect("written");
        }
        w.finalize().expect("finalized");
    }
    out.into_inner()
}

fn ring(points: &[[f64; 2]]) -> Vec<shapefile::Point> {
    points
        .iter()
        .map(|p| shapefile::Point::new(p[0], p[1]))
        .collect()
}

const WGS84_PRJ: &str = r#"GEOGCS["GCS_WGS_1984",DATUM["D_WGS_1984",SPHEROID["WGS_1984",6378137.0,298.257223563]],PRIMEM["Greenwich",0.0],UNIT["Degree",0.0174532925199433]]"#;

#[test]
fn shapefile_polygons_read_their_outline_and_holes() {
    use agripath_scenario::shapefile_outline;
    let outer = [
        [10.40, 52.30],
        [10.41, 52.30],
        [10.41, 52.31],
        [10.40, 52.31],
    ];
    let hole = [[10.402, 52.302], [10.404, 52.302], [10.404, 52.304]];
    let field = shapefile::Polygon::with_rings(vec![
        shapefile::PolygonRing::Outer(ring(&outer)),
        shapefile::PolygonRing::Inner(ring(&hole)),
    ]);
    let bytes = shp(&[field]);
    let o = shapefile_outline(&bytes, Some(WGS84_PRJ)).expect("a polygon");
    assert_eq!(o.parts.len(), 1);
    let part = &o.parts[0];
    assert_eq!(part.outer.len(), 4);
    assert_eq!(part.holes.len(), 1);
    assert_eq!(part.holes[0].len(), 3);
    for p in &outer {
        assert!(part.outer.contains(p), "{p:?} in {:?}", part.outer);
    }
    assert!(o.notes.is_empty(), "{:?}", o.notes);

    // Without a .prj, or in a projected system, the place is unknown: refused.
    let e = shapefile_outline(&bytes, None).expect_err("no .prj");
    assert!(e.contains(".prj") && e.contains("WGS 84"), "{e}");
    let utm = r#"PROJCS["WGS_1984_UTM_Zone_32N",GEOGCS["GCS_WGS_1984",DATUM["D_WGS_1984",SPHEROID["WGS_1984",6378137.0,298.257223563]]],PROJECTION["Transverse_Mercator"]]"#;
    let e = shapefile_outline(&bytes, Some(utm)).expect_err("projected");
    assert!(
        e.contains("another coordinate system") && e.contains("PROJCS"),
        "{e}"
    );

    // Two parts and a second record: three polygons, in file order, with a note.
    let small = shapefile::Polygon::new(shapefile::PolygonRing::Outer(ring(&[
        [10.50, 52.30],
        [10.501, 52.30],
        [10.501, 52.301],
    ])));
    let two = shapefile::Polygon::with_rings(vec![
        shapefile::PolygonRing::Outer(ring(&[[10.50, 52.30], [10.501, 52.30], [10.501, 52.301]])),
        shapefile::PolygonRing::Outer(ring(&outer)),
        shapefile::PolygonRing::Inner(ring(&hole)),
    ]);
    let o = shapefile_outline(&shp(&[two, small]), Some(WGS84_PRJ)).expect("a polygon");
    assert_eq!(o.parts.len(), 3);
    assert!(o.parts[1].outer.contains(&[10.41, 52.31]), "{:?}", o.parts);
    let holes: Vec<usize> = o.parts.iter().map(|p| p.holes.len()).collect();
    assert_eq!(
        holes,
        [0, 1, 0],
        "an inner ring goes with the outer ring before it"
    );
    assert!(
        o.notes.iter().any(|n| n.contains("3 polygons")),
        "{:?}",
        o.notes
    );

    // The fuzz target's seed (written by hand to the format's description) reads too.
    let seed = include_bytes!("../../../fuzz/seeds/field.shp");
    let o = shapefile_outline(seed, Some(WGS84_PRJ)).expect("the seed");
    assert_eq!((o.parts[0].outer.len(), o.parts[0].holes.len()), (4, 0));

    // Not a shapefile, or outside longitude/latitude: refused with the reason.
    let e = shapefile_outline(b"not a shapefile at all, just text", Some(WGS84_PRJ))
        .expect_err("garbage");
    assert!(e.contains("not an ESRI Shapefile"), "{e}");
    let metres = shapefile::Polygon::new(shapefile::PolygonRing::Outer(ring(&[
        [500_000.0, 5_800_000.0],
        [501_000.0, 5_800_000.0],
        [501_000.0, 5_801_000.0],
    ])));
    let e = shapefile_outline(&shp(&[metres]), Some(WGS84_PRJ)).expect_err("metres");
    assert!(e.contains("ring 0"), "{e}");
}

#[test]
fn isoxml_task_files_read_the_partfield_boundary() {
    use agripath_scenario::isoxml_outline;
    let doc = r#"<?xml version="1.0" encoding="UTF-8"?>
<ISO11783_TaskData VersionMajor="4" VersionMinor="2" DataTransferOrigin="1">
  <CTR A="CTR1" B="A farm"/>
  <PFD A="PFD1" C="Gro&#223;er Schlag" D="70000">
    <PLN A="6" B="pylon">
      <LSG A="1"><PNT A="2" C="52.3005" D="10.4005"/><PNT A="2" C="52.3006" D="10.4005"/><PNT A="2" C="52.3006" D="10.4006"/></LSG>
    </PLN>
    <PLN A="1" B="boundary">
      <LSG A="1">
        <PNT A="2" C="52.30" D="10.40"/>
        <PNT A="2" C="52.30" D="10.41"/>
        <PNT A="2" C="52.31" D="10.41"/>
        <PNT A="2" C="52.31" D="10.40"/>
      </LSG>
      <LSG A="2">
        <PNT A="2" C="52.302" D="10.402"/>
        <PNT A="2" C="52.302" D="10.404"/>
        <PNT A="2" C="52.304" D="10.404"/>
        <PNT A="2" C="52.302" D="10.402"/>
      </LSG>
    </PLN>
  </PFD>
  <PFD A="PFD2" C="Second"><PLN A="1"><LSG A="1"><PNT A="2" C="52.5" D="10.5"/><PNT A="2" C="52.5" D="10.51"/><PNT A="2" C="52.51" D="10.51"/></LSG></PLN></PFD>
</ISO11783_TaskData>"#;
    let o = isoxml_outline(doc.as_bytes()).expect("a boundary");
    // Every partfield with a boundary, named by its designator.
    let names: Vec<Option<&str>> = o.parts.iter().map(|p| p.name.as_deref()).collect();
    assert_eq!(names, [Some("Großer Schlag"), Some("Second")]);
    // Longitude first; the implicit closing point added and dropped like any other.
    assert_eq!(
        o.parts[0].outer,
        vec![
            [10.40, 52.30],
            [10.41, 52.30],
            [10.41, 52.31],
            [10.40, 52.31]
        ]
    );
    assert_eq!(o.parts[0].holes.len(), 1);
    assert_eq!(o.parts[0].holes[0].len(), 3);
    assert_eq!((o.parts[1].outer.len(), o.parts[1].holes.len()), (3, 0));
    assert!(
        o.notes.iter().any(|n| n.contains("2 polygons")),
        "{:?}",
        o.notes
    );

    // Partfields in external files, no boundary, a point without coordinates: refused.
    let e = isoxml_outline(br#"<ISO11783_TaskData><XFR A="PFD00001" B="1"/></ISO11783_TaskData>"#)
        .expect_err("external");
    assert!(e.contains("external files"), "{e}");
    let e = isoxml_outline(br#"<ISO11783_TaskData><PFD A="PFD1"><PLN A="6"><LSG A="1"/></PLN></PFD></ISO11783_TaskData>"#)
        .expect_err("no boundary");
    assert!(e.contains("no partfield boundary"), "{e}");
    let e = isoxml_outline(br#"<ISO11783_TaskData><PFD A="PFD1"><PLN A="1"><LSG A="1"><PNT A="2" C="52.3"/></LSG></PLN></PFD></ISO11783_TaskData>"#)
        .expect_err("no longitude");
    assert!(e.contains("PointEast"), "{e}");
    let e = isoxml_outline(b"<ISO11783_TaskData><PFD>").expect_err("truncated");
    assert!(
        e.contains("no partfield boundary") || e.contains("not ISOXML"),
        "{e}"
    );
}

/// A shapefile whose rings run the other way (the outline counter-clockwise, its hole
/// clockwise, as a tool following GeoJSON's convention writes them) reads as the same
/// field, with a note; before, it was refused ("ring 0 is a hole").
#[test]
fn a_shapefile_with_its_rings_the_other_way_reads_as_the_same_field() {
    use agripath_scenario::shapefile_outline;
    // Counter-clockwise outline, clockwise hole: written as the crate reads them back.
    let outer = [
        [10.40, 52.30],
        [10.41, 52.30],
        [10.41, 52.31],
        [10.40, 52.31],
    ];
    let hole = [[10.402, 52.302], [10.402, 52.304], [10.404, 52.304]];
    let field = shapefile::Polygon::with_rings(vec![
        shapefile::PolygonRing::Inner(ring(&outer)),
        shapefile::PolygonRing::Outer(ring(&hole)),
    ]);
    let o = shapefile_outline(&shp(&[field]), Some(WGS84_PRJ)).expect("read the other way");
    assert_eq!(o.parts.len(), 1, "{:?}", o.parts);
    let part = &o.parts[0];
    assert_eq!((part.outer.len(), part.holes.len()), (4, 1), "{part:?}");
    for p in &outer {
        assert!(part.outer.contains(p), "{p:?} in {:?}", part.outer);
    }
    assert!(
        o.notes.iter().any(|n| n.contains("the other way")),
        "{:?}",
        o.notes
    );
}
