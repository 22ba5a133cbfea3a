//! Field outlines from GeoJSON and KML files: the rings read, the holes, and what is refused.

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
    assert_eq!(o.outer.len(), 4, "closed ring, last position dropped");
    assert_eq!(o.outer[1], [10.41, 52.30]);
    assert_eq!(o.holes.len(), 1, "the first Polygon only");
    assert_eq!(o.holes[0].len(), 3);
    // A prefixed namespace reads the same.
    let prefixed = kml
        .replace("<kml xmlns=", "<k:kml xmlns:k=")
        .replace("</kml>", "</k:kml>")
        .replace("<Polygon>", "<k:Polygon>")
        .replace("</Polygon>", "</k:Polygon>");
    assert_eq!(
        kml_outline(prefixed.as_bytes()).expect("prefixed").outer,
        o.outer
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
            .outer,
        plain.outer
    );
    // ISO-8859-1, declared: a name with a byte above 127 before the coordinates.
    let mut latin1 = b"<?xml version=\"1.0\" encoding=\"ISO-8859-1\"?>".to_vec();
    let body = kml_with(RING).replace("<Placemark>", "<Placemark><name>Gro\u{df}feld</name>");
    latin1.extend(body.chars().map(|c| c as u32 as u8));
    assert!(std::str::from_utf8(&latin1).is_err(), "not UTF-8");
    assert_eq!(kml_outline(&latin1).expect("latin-1").outer, plain.outer);
    // A UTF-8 byte order mark, in both formats.
    let bom = format!("\u{feff}{}", kml_with(RING));
    assert_eq!(kml_outline(bom.as_bytes()).expect("BOM").outer, plain.outer);
    let g = r#"{"type": "Polygon", "coordinates": [[[10.4, 52.3], [10.41, 52.3], [10.41, 52.31], [10.4, 52.31], [10.4, 52.3]]]}"#;
    let o = geojson_outline(&format!("\u{feff}{g}")).expect("BOM");
    assert_eq!(o.outer, plain.outer);
    assert!(o.notes.is_empty());
    // A repeated consecutive vertex is dropped, with a note.
    let repeated = g.replace("[10.41, 52.3],", "[10.41, 52.3], [10.41, 52.3],");
    let o = geojson_outline(&repeated).expect("repeated vertex");
    assert_eq!(o.outer, plain.outer);
    assert_eq!(o.notes, ["ring 0: 1 repeated consecutive position dropped"]);
    // A MultiPolygon: the largest polygon is the field, with a note.
    let multi = r#"{"type": "Feature", "geometry": {"type": "MultiPolygon", "coordinates": [
        [[[10.5, 52.5], [10.501, 52.5], [10.501, 52.501], [10.5, 52.5]]],
        [[[10.4, 52.3], [10.41, 52.3], [10.41, 52.31], [10.4, 52.31], [10.4, 52.3]]]]}}"#;
    let o = geojson_outline(multi).expect("MultiPolygon");
    assert_eq!(o.outer, plain.outer);
    assert!(
        o.notes[0].contains("MultiPolygon of 2 polygons: the largest, polygon 1"),
        "{:?}",
        o.notes
    );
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
