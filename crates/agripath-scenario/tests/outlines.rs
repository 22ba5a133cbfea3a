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
    let o = kml_outline(&kml).expect("a polygon");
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
    assert_eq!(kml_outline(&prefixed).expect("prefixed").outer, o.outer);
}

#[test]
fn broken_outlines_are_refused_with_the_reason() {
    let open = format!(
        "<kml><Polygon><outerBoundaryIs><LinearRing><coordinates>{}</coordinates></LinearRing></outerBoundaryIs></Polygon></kml>",
        "10.40,52.30 10.41,52.30 10.41,52.31 10.40,52.31"
    );
    assert!(kml_outline(&open)
        .unwrap_err()
        .contains("not a closed ring"));
    let bad = "<kml><Polygon><outerBoundaryIs><LinearRing><coordinates>10.4;52.3 1,2 3,4 10.4;52.3</coordinates></LinearRing></outerBoundaryIs></Polygon></kml>";
    assert!(kml_outline(bad)
        .unwrap_err()
        .contains("not longitude,latitude"));
    assert!(kml_outline("<kml><Document/></kml>")
        .unwrap_err()
        .contains("no Polygon"));
    assert!(kml_outline("<kml><Polygon></kml>")
        .unwrap_err()
        .contains("not KML"));
    let far = "<kml><Polygon><outerBoundaryIs><LinearRing><coordinates>200,0 1,0 1,1 200,0</coordinates></LinearRing></outerBoundaryIs></Polygon></kml>";
    assert!(kml_outline(far)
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
