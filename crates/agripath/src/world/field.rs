//! Field outlines: the `[[fields]]` document ([`FieldSpec`]), an outline read from a file
//! ([`Outline`]), a field in the local frame ([`Field`]) with its sprayable rows, and the
//! bounds that keep a field's work finite. Their geometry in the plane is
//! [`crate::plane`]'s.

use serde::{Deserialize, Serialize};

use crate::plane::{inside, P2};

/// Most fields a scenario may hold.
pub const MAX_FIELDS: usize = 50;

/// Most vertices of one field (outline and holes together).
pub const MAX_FIELD_VERTICES: usize = 5_000;

/// Widest swath, metres (a spray boom is at most tens of metres, a camera's footprint a few
/// hundred).
pub const MAX_SWATH_WIDTH_M: f64 = 1_000.0;

/// Largest turn radius, metres (and never more than the field is across).
pub const MAX_TURN_RADIUS_M: f64 = 1_000.0;

/// Most swath length of one field (its area over the swath spacing), metres.
pub const MAX_SWATH_M: f64 = 1.0e6;

/// Largest weight of a turn, metres (a turn worth more than 100 km of swath is no
/// different from fewest turns first).
pub const MAX_TURN_WEIGHT_M: f64 = 1.0e5;

/// Most headland passes of one field.
pub const MAX_HEADLAND_PASSES: u32 = 10;

/// Most sweep lines of one field times its vertices (the work of one pattern).
pub const MAX_LINE_VERTICES: f64 = 2.0e6;

/// The sweep direction of a field.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Heading {
    /// Degrees clockwise from north (+y) along the swaths.
    Degrees(f64),
    /// `"auto"`: the direction with the fewest turns, then the shortest pattern.
    Named(String),
}

impl Default for Heading {
    fn default() -> Self {
        Heading::Named("auto".into())
    }
}

/// `[[fields]]`: a field to cover.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FieldSpec {
    /// Label in reports.
    pub name: String,
    /// Outline `[[x, y], ...]`, local metres (or give `polygon_lonlat`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub polygon: Vec<P2>,
    /// Outline `[[longitude, latitude], ...]`, degrees (needs `[geo]`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub polygon_lonlat: Vec<P2>,
    /// A file holding the outline, longitude and latitude (needs `[geo]`), read by the
    /// loader: GeoJSON (RFC 7946, `.geojson`/`.json`: every Polygon and MultiPolygon of its
    /// geometries, Features and FeatureCollections; the first ring the outline, the others
    /// holes), KML (`.kml`: every Polygon, `outerBoundaryIs` and `innerBoundaryIs`), an ESRI
    /// Shapefile (`.shp` with its `.prj`) or an ISO 11783-10 task file (`.xml`). Each
    /// polygon the file holds is a field of its own (`parts` picks some).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub file: Option<String>,
    /// Areas inside the outline not to spray (a pond, a yard), in the outline's units.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub holes: Vec<Vec<P2>>,
    /// Spray or sensor width, metres.
    pub swath_m: f64,
    /// Share of a swath its neighbour covers again.
    #[serde(default = "default_overlap")]
    pub overlap: f64,
    /// Height above the ground while covering, metres.
    pub agl_m: f64,
    /// Ground speed while covering, m/s (none: `mission.cruise_speed_mps`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed_mps: Option<f64>,
    /// Sweep direction, degrees clockwise from north, or `"auto"`.
    #[serde(default)]
    pub heading_deg: Heading,
    /// Application rate, litres per hectare of swath flown (0: a survey, nothing sprayed).
    #[serde(default)]
    pub rate_l_per_ha: f64,
    /// The liquid's density, kg per litre.
    #[serde(default = "one")]
    pub density_kg_per_l: f64,
    /// Terrain following: the height above the terrain stays within `agl_m ± tolerance_m`.
    #[serde(default = "one")]
    pub tolerance_m: f64,
    /// Smallest turn radius, metres: 0 (the default) turns on the spot (stop-and-turn, a
    /// multirotor's); more flies each turn as arcs of this radius beyond the swath ends (a
    /// U-turn where the swaths lie at least two radii apart, else a bulb turn).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub turn_radius_m: f64,
    /// Clearance kept around keep-out cylinders and scanned obstacles inside the field,
    /// metres (their cut-outs are not sprayed, and no swath flies through them).
    #[serde(default = "default_margin")]
    pub margin_m: f64,
    /// Headland passes: rings flown and sprayed round the field's edge (and round its holes
    /// and keep-outs) before the interior swaths, which then end inside them and connect
    /// inside the field (default 1; 0: none; at most [`MAX_HEADLAND_PASSES`]). A field too
    /// narrow for a ring is planned without one, and its report says so.
    #[serde(default = "default_passes", skip_serializing_if = "is_one_u32")]
    pub headland_passes: u32,
    /// What a turn is worth in metres when `heading_deg = "auto"` weighs directions: the
    /// pattern with the least length plus this per turn is flown (default 30 m: a
    /// multirotor's stop-and-turn at 6 m/s, braking and accelerating at 2 m/s² and yawing
    /// half a turn at 90 degrees/s, loses about 5 s; 0: the shortest; at most
    /// [`MAX_TURN_WEIGHT_M`]).
    #[serde(default = "default_turn_weight")]
    pub turn_weight_m: f64,
    /// Where the spray (and the line) ends at the field's edge: `"inside"` (the default:
    /// nothing sprayed outside the sprayable area), `"cover"` or `"centre"` ([`LineEnds`]).
    #[serde(default, skip_serializing_if = "is_inside")]
    pub line_ends: LineEnds,
    /// Which polygons of `file` to cover, numbered from 1 in the file's order (the numbers
    /// the fields' names carry); empty (the default): every polygon, each as a field of
    /// its own.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub parts: Vec<u32>,
}

fn is_inside(v: &LineEnds) -> bool {
    *v == LineEnds::Inside
}

/// Where a sweep line's spray ends at the field's edge. The sprayer's footprint is a disc
/// `swath_m` across under the vehicle, swept along the sprayed stretches (docs/coverage.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LineEnds {
    /// Where the footprint would leave the sprayable area (the outline less holes and
    /// cut-outs), or with a headland where it has reached what the rings spray: nothing
    /// sprayed outside the field, the lines spaced evenly across it, and each end placed
    /// where the footprints of neighbouring lines close the gap between them.
    #[default]
    Inside,
    /// Until the boom's strip leaves the field: every part of the field under the strip is
    /// sprayed, and at an edge oblique to the swaths the boom's outer end sprays past it.
    Cover,
    /// Where the line itself crosses the edge: of the triangle an oblique edge cuts from
    /// the strip's end, half is sprayed past the edge and half left unsprayed.
    Centre,
}

fn default_turn_weight() -> f64 {
    30.0
}

fn is_one_u32(v: &u32) -> bool {
    *v == 1
}

fn default_passes() -> u32 {
    1
}

fn default_overlap() -> f64 {
    0.1
}

fn one() -> f64 {
    1.0
}

fn default_margin() -> f64 {
    5.0
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

impl FieldSpec {
    /// Cargo sprayed per metre of swath, kg.
    pub fn kg_per_m(&self) -> f64 {
        self.rate_l_per_ha * self.density_kg_per_l * self.swath_m / 10_000.0
    }

    /// Ground speed while covering, m/s: `speed_mps`, else the mission's `cruise_mps`.
    pub fn speed_or(&self, cruise_mps: f64) -> f64 {
        self.speed_mps.unwrap_or(cruise_mps)
    }

    /// The sprayer's flow that lays `rate_l_per_ha` over the swath at `speed_mps` m/s,
    /// litres per minute.
    pub fn flow_l_per_min(&self, speed_mps: f64) -> f64 {
        self.rate_l_per_ha * self.swath_m * speed_mps * 60.0 / 10_000.0
    }

    /// Distance between neighbouring swaths, metres.
    pub fn spacing_m(&self) -> f64 {
        self.swath_m * (1.0 - self.overlap)
    }
}

/// What an outline file holds: its polygons in file order (at least one), each covered as a
/// field of its own, and what the reader changed.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Outline {
    /// The polygons, in the order the file gives them.
    pub parts: Vec<OutlinePart>,
    /// What the reader changed or chose, for a person (repeated positions dropped, how
    /// many polygons the file holds).
    pub notes: Vec<String>,
}

/// One polygon of an outline file: longitude/latitude rings, the outline and its holes.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct OutlinePart {
    /// The outline, `[longitude, latitude]`.
    pub outer: Vec<P2>,
    /// Holes, `[longitude, latitude]`.
    pub holes: Vec<Vec<P2>>,
    /// The name the file gives it (a Feature's `name` property, a KML Placemark's `name`,
    /// an ISOXML partfield's designator), if any.
    pub name: Option<String>,
}

/// Longest name of a polygon taken from a file, characters.
pub const MAX_PART_NAME_CHARS: usize = 60;

/// The polygons (indices into the file's, from 0) that `spec` covers of a file holding
/// `count`: those `spec.parts` numbers (from 1) in range, in the order given, or all.
pub fn chosen_parts(spec: &FieldSpec, count: usize) -> Vec<usize> {
    if spec.parts.is_empty() {
        (0..count).collect()
    } else {
        spec.parts
            .iter()
            .filter_map(|&k| (k as usize).checked_sub(1).filter(|&i| i < count))
            .collect()
    }
}

/// The name a field takes for polygon `k` (from 0) of a file of `count` polygons: the
/// entry's own name for the only polygon, else the name with the polygon's number (from
/// 1) and the file's name for it, if any (`"farm 2 (North paddock)"`).
pub fn part_name(spec_name: &str, k: usize, count: usize, name: Option<&str>) -> String {
    if count <= 1 {
        return spec_name.to_string();
    }
    let given: String = name
        .unwrap_or("")
        .chars()
        .filter(|c| !c.is_control())
        .take(MAX_PART_NAME_CHARS)
        .collect();
    match given.trim() {
        "" => format!("{spec_name} {}", k + 1),
        g => format!("{spec_name} {} ({g})", k + 1),
    }
}

/// A field in the local frame, ready to cover.
#[derive(Debug, Clone, PartialEq)]
pub struct Field {
    /// Its scenario entry.
    pub spec: FieldSpec,
    /// Outline, local metres.
    pub outer: Vec<P2>,
    /// Holes, local metres.
    pub holes: Vec<Vec<P2>>,
    /// Cut-outs: centre and radius (obstacle plus margin).
    pub cutouts: Vec<(P2, f64)>,
}

impl Field {
    /// Whether `p` is sprayable: inside the outline, outside every hole and cut-out.
    pub fn sprayable(&self, p: P2) -> bool {
        inside(p, &self.outer) && !self.holes.iter().any(|h| inside(p, h)) && !self.cut_out(p)
    }

    fn cut_out(&self, p: P2) -> bool {
        self.cutouts
            .iter()
            .any(|(c, r)| (p[0] - c[0]).hypot(p[1] - c[1]) < *r)
    }

    /// The crossings of the line across at `y` with the outline and the holes, for
    /// [`Field::sprayable_on`] along it: each vertex once a row, not once a point.
    pub fn row(&self, y: f64) -> Row {
        Row {
            y,
            outer: crossings(y, &self.outer),
            holes: self.holes.iter().map(|h| crossings(y, h)).collect(),
        }
    }

    /// [`Field::sprayable`] at `(x, row.y)`, the same answer.
    pub fn sprayable_on(&self, row: &Row, x: f64) -> bool {
        odd_beyond(x, &row.outer)
            && !row.holes.iter().any(|h| odd_beyond(x, h))
            && !self.cut_out([x, row.y])
    }
}

/// A line across a field at `y`: where it crosses the outline and each hole ([`Field::row`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    y: f64,
    outer: Vec<f64>,
    holes: Vec<Vec<f64>>,
}

/// Where the line at `y` crosses the edges of `poly`, sorted: the crossings [`inside`] counts
/// for a point on that line, by the same arithmetic.
fn crossings(y: f64, poly: &[P2]) -> Vec<f64> {
    let n = poly.len();
    let mut xs: Vec<f64> = (0..n)
        .filter_map(|i| {
            let (a, b) = (poly[i], poly[(i + 1) % n]);
            ((a[1] > y) != (b[1] > y)).then(|| a[0] + (y - a[1]) * (b[0] - a[0]) / (b[1] - a[1]))
        })
        .collect();
    xs.sort_by(f64::total_cmp);
    xs
}

/// Whether an odd number of the sorted crossings `xs` lie beyond `x` ([`inside`]'s rule).
fn odd_beyond(x: f64, xs: &[f64]) -> bool {
    (xs.len() - xs.partition_point(|&c| c <= x)) % 2 == 1
}

#[cfg(test)]
/// Test fixtures shared by the geometry's unit tests.
pub(crate) mod fixtures {
    use super::{FieldSpec, Heading, LineEnds, P2};

    /// A field entry: 10 m swaths, 10 % overlap, 5 m up, no headland.
    pub(crate) fn spec() -> FieldSpec {
        FieldSpec {
            name: "t".into(),
            polygon: Vec::new(),
            polygon_lonlat: Vec::new(),
            file: None,
            holes: Vec::new(),
            swath_m: 10.0,
            overlap: 0.1,
            agl_m: 5.0,
            speed_mps: None,
            heading_deg: Heading::default(),
            rate_l_per_ha: 0.0,
            density_kg_per_l: 1.0,
            tolerance_m: 1.0,
            turn_radius_m: 0.0,
            margin_m: 5.0,
            headland_passes: 0,
            turn_weight_m: 30.0,
            line_ends: LineEnds::Cover,
            parts: Vec::new(),
        }
    }

    /// A U: 300 x 200 m with a 100 m wide notch from the top down to 60 m.
    pub(crate) fn u_outline() -> Vec<P2> {
        vec![
            [0.0, 0.0],
            [300.0, 0.0],
            [300.0, 200.0],
            [200.0, 200.0],
            [200.0, 60.0],
            [100.0, 60.0],
            [100.0, 200.0],
            [0.0, 200.0],
        ]
    }
}
