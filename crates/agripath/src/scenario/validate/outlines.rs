//! `[[fields]]`: outlines, holes, swath, overlap, height band, speed, heading, rate, and
//! the bounds that keep a field's work finite.

use super::Checker;
use crate::fmt::num;
use crate::geo::GeoFrame;
use crate::plane::{self, P2};
use crate::scenario::{Data, Scenario};
use crate::world::field::{self, FieldSpec, Heading};

/// `[[fields]]`: outlines (simple polygons inside the space, holes inside them), swath,
/// overlap, height band, speed, heading, rate.
pub(super) fn fields(s: &Scenario, d: &Data, c: &mut Checker) {
    if s.fields.is_empty() {
        return;
    }
    if s.fields.len() > field::MAX_FIELDS {
        c.fail(
            "fields",
            format!(
                "at most {} fields, got {}",
                field::MAX_FIELDS,
                s.fields.len()
            ),
        );
        return;
    }
    if !s.inspection_points.is_empty() {
        c.fail(
            "fields",
            "a scenario covers fields or visits inspection points, not both (yet)",
        );
    }
    if !s.mission.return_to_start {
        c.fail(
            "mission.return_to_start",
            "a coverage mission returns to the start after every flight",
        );
    }
    let (a, g) = (s.start.position, s.goal.position);
    if a != g && a.iter().chain(&g).all(|v| v.is_finite()) {
        c.fail(
            "goal.position",
            format!(
                "a coverage mission ends every flight back at its start ({}, {}, {}), so a goal elsewhere ({}, {}, {}) would never be flown to; set goal.position to the start",
                num(a[0]),
                num(a[1]),
                num(a[2]),
                num(g[0]),
                num(g[1]),
                num(g[2])
            ),
        );
    }
    let frame = s.geo.clone().map(crate::geo::GeoFrame::new);
    for (i, f) in s.fields.iter().enumerate() {
        one_field(s, d, c, i, f, frame.as_ref());
    }
    // Every polygon of a file is a field: as many in all, and every name once (reports,
    // exports and the spray of each field go by it).
    let mut names: Vec<(String, usize)> = Vec::new();
    for (i, f) in s.fields.iter().enumerate() {
        match d.field_outlines.get(i).and_then(Option::as_ref) {
            Some(o) if f.file.is_some() => {
                let n = o.parts.len();
                for k in field::chosen_parts(f, n) {
                    let name = field::part_name(&f.name, k, n, o.parts[k].name.as_deref());
                    names.push((name, i));
                }
            }
            _ => names.push((f.name.clone(), i)),
        }
    }
    if names.len() > field::MAX_FIELDS {
        c.fail(
            "fields",
            format!(
                "at most {} fields, got {} (each polygon of an outline file is a field; fields[i].parts picks some)",
                field::MAX_FIELDS,
                names.len()
            ),
        );
        return;
    }
    // The same outline twice would be sprayed twice, once as each field.
    let mut outlines: Vec<(Vec<[u64; 2]>, String, &str)> = Vec::new();
    for (i, f) in s.fields.iter().enumerate() {
        let key = format!("fields[{i}]");
        // The ring as a sequence from its least vertex, in the direction whose second
        // vertex is the lesser: the same ring whatever its first vertex and orientation.
        let mut add = |pts: &[P2], at: String, kind: &'static str| {
            let v: Vec<[u64; 2]> = pts
                .iter()
                .map(|p| [p[0].to_bits(), p[1].to_bits()])
                .collect();
            let n = v.len();
            let Some(k) = (0..n).min_by_key(|&k| v[k]) else {
                return;
            };
            let fwd: Vec<[u64; 2]> = (0..n).map(|j| v[(k + j) % n]).collect();
            let back: Vec<[u64; 2]> = (0..n).map(|j| v[(k + n - j) % n]).collect();
            outlines.push((fwd.min(back), at, kind));
        };
        if !f.polygon.is_empty() {
            add(&f.polygon, format!("{key}.polygon"), "local");
        }
        if !f.polygon_lonlat.is_empty() {
            add(&f.polygon_lonlat, format!("{key}.polygon_lonlat"), "lonlat");
        }
        if let (Some(o), true) = (
            d.field_outlines.get(i).and_then(Option::as_ref),
            f.file.is_some(),
        ) {
            let n = o.parts.len();
            for k in field::chosen_parts(f, n) {
                add(
                    &o.parts[k].outer,
                    format!("{key}.file (polygon {})", k + 1),
                    "lonlat",
                );
            }
        }
    }
    // Only among fields otherwise valid (a broken one is reported for what breaks it).
    for (j, (v, at, kind)) in outlines.iter().enumerate() {
        if v.len() < 3 || !c.errors.is_empty() {
            continue;
        }
        if let Some((_, first, _)) = outlines[..j].iter().find(|(w, _, k)| w == v && k == kind) {
            c.fail(
                at.clone(),
                format!(
                    "the same outline as {first}: it would be sprayed twice, once as each field; list each field once"
                ),
            );
            return;
        }
    }
    for (j, (name, i)) in names.iter().enumerate() {
        if let Some((_, first)) = names[..j].iter().find(|(n, _)| n == name) {
            c.fail(
                format!("fields[{i}].name"),
                format!(
                    "\"{name}\" is already the name of a field (fields[{first}]): every field needs a name of its own"
                ),
            );
            return;
        }
    }
}

/// Field `i`: its name, outline and holes (each polygon of its file), then its work bound
/// and settings.
fn one_field(
    s: &Scenario,
    d: &Data,
    c: &mut Checker,
    i: usize,
    f: &FieldSpec,
    frame: Option<&GeoFrame>,
) {
    let key = format!("fields[{i}]");
    if f.name.trim().is_empty() {
        c.fail(format!("{key}.name"), "must not be empty");
    }
    let Some(polygons) = outline_of(s, d, c, i, f, frame) else {
        return;
    };
    // A polygon of a file of several is checked on its own: its problems say which.
    let mut ok = true;
    let mut sizes = Vec::new();
    for (label, rings) in &polygons {
        let mut own = Checker { errors: Vec::new() };
        let size = geometry(s, &mut own, &key, f, rings);
        ok &= size.is_some();
        sizes.extend(size.map(|size| (label, size)));
        for e in own.errors {
            match label {
                Some(l) => c.fail(e.key, format!("{l}: {}", e.reason)),
                None => c.errors.push(e),
            }
        }
    }
    if !ok {
        return;
    }
    settings(s, c, &key, f);
    c.up_to(
        &format!("{key}.headland_passes"),
        f64::from(f.headland_passes),
        f64::from(field::MAX_HEADLAND_PASSES),
        "passes",
    );
    c.up_to(
        &format!("{key}.turn_weight_m"),
        f.turn_weight_m,
        field::MAX_TURN_WEIGHT_M,
        "m",
    );
    if c.up_to(
        &format!("{key}.turn_radius_m"),
        f.turn_radius_m,
        field::MAX_TURN_RADIUS_M,
        "m",
    ) {
        for (label, size) in sizes {
            if f.turn_radius_m > size {
                c.fail(
                    format!("{key}.turn_radius_m"),
                    format!(
                        "{}a turn radius of {} m is larger than the field ({:.1} m across): every turn would leave it far behind",
                        label.as_ref().map_or(String::new(), |l| format!("{l}: ")),
                        num(f.turn_radius_m),
                        size
                    ),
                );
            }
        }
    }
}

/// One polygon of field `key`: its vertex cap, shape, holes, swath width and work bound;
/// its size across (the diagonal of its box) when its shape is sound.
fn geometry(
    s: &Scenario,
    c: &mut Checker,
    key: &str,
    f: &FieldSpec,
    (outline, holes, okey): &Rings,
) -> Option<f64> {
    let from_file = f.file.is_some();
    // The same cap for an outline given inline and one read from a file, before any work
    // that grows with the vertices (the simple-polygon test is quadratic).
    let vertices = outline.len() + holes.iter().map(Vec::len).sum::<usize>();
    if vertices > field::MAX_FIELD_VERTICES {
        c.fail(
            if from_file {
                format!("{key}.file")
            } else {
                key.to_string()
            },
            format!(
                "at most {} vertices (outline and holes), got {vertices}",
                field::MAX_FIELD_VERTICES
            ),
        );
        return None;
    }
    if !shape_ok(s, outline, okey, c) {
        return None;
    }
    for (h, hole) in holes.iter().enumerate() {
        let hkey = if from_file {
            format!("{key}.file")
        } else {
            format!("{key}.holes[{h}]")
        };
        if shape_ok(s, hole, &hkey, c) && !hole.iter().all(|p| plane::inside(*p, outline)) {
            c.fail(hkey, "lies (partly) outside the field's outline");
        }
    }
    let (w, h) = extent(outline);
    if c.positive_to(
        &format!("{key}.swath_m"),
        f.swath_m,
        field::MAX_SWATH_WIDTH_M,
        "m",
    ) && f.swath_m > w.min(h)
    {
        c.fail(
            format!("{key}.swath_m"),
            format!(
                "a swath of {} m is wider than the field ({:.1} x {:.1} m across its outline's box): one pass would spray more outside it than in; give the boom's true width, at most {:.1} m",
                num(f.swath_m),
                w,
                h,
                w.min(h)
            ),
        );
    }
    work_bound(c, key, f, outline, vertices);
    Some(w.hypot(h))
}

/// An outline, its holes, and the key that gave them.
type Rings = (Vec<[f64; 2]>, Vec<Vec<[f64; 2]>>, String);

/// The polygons field `i` covers, each an outline with its holes in the local frame and the
/// key it was given by (the polygon, the longitude/latitude polygon through `[geo]`, or the
/// file's rings), with a label naming it when its file holds several (`"polygon 2 of 3
/// (farm 2)"`); `None` (with the reason) when the outline is given twice, not at all, or
/// cannot be had, or `parts` picks what is not there.
fn outline_of(
    s: &Scenario,
    d: &Data,
    c: &mut Checker,
    i: usize,
    f: &FieldSpec,
    frame: Option<&GeoFrame>,
) -> Option<Vec<(Option<String>, Rings)>> {
    let key = format!("fields[{i}]");
    let given = [
        !f.polygon.is_empty(),
        !f.polygon_lonlat.is_empty(),
        f.file.is_some(),
    ];
    if given.iter().filter(|&&g| g).count() != 1 {
        c.fail(
            format!("{key}.polygon"),
            "give the outline once: polygon = [[x, y], ...], polygon_lonlat = [[lon, lat], ...] or file = \"outline.geojson\"",
        );
        return None;
    }
    if !given[2] && !f.parts.is_empty() {
        c.fail(
            format!("{key}.parts"),
            "picks polygons of an outline file: give fields[i].file, or leave parts out",
        );
        return None;
    }
    type Lonlat = (Option<String>, Vec<[f64; 2]>, Vec<Vec<[f64; 2]>>, String);
    let lonlat: Option<Vec<Lonlat>> = if given[1] {
        Some(vec![(
            None,
            f.polygon_lonlat.clone(),
            f.holes.clone(),
            format!("{key}.polygon_lonlat"),
        )])
    } else if given[2] {
        let fkey = format!("{key}.file");
        if !f.holes.is_empty() {
            c.fail(
                format!("{key}.holes"),
                "with a file, the holes are the file's inner rings",
            );
            return None;
        }
        let Some(o) = d.field_outlines.get(i).and_then(Option::as_ref) else {
            c.fail(
                fkey,
                "the outline file was not read (load the scenario from its file)",
            );
            return None;
        };
        let n = o.parts.len();
        if !parts_ok(c, &key, &f.parts, n) {
            return None;
        }
        Some(
            field::chosen_parts(f, n)
                .into_iter()
                .map(|k| {
                    let p = &o.parts[k];
                    let label = (n > 1).then(|| {
                        format!(
                            "polygon {} of {n} ({})",
                            k + 1,
                            field::part_name(&f.name, k, n, p.name.as_deref())
                        )
                    });
                    (label, p.outer.clone(), p.holes.clone(), fkey.clone())
                })
                .collect(),
        )
    } else {
        None
    };
    match lonlat {
        None => Some(vec![(
            None,
            (f.polygon.clone(), f.holes.clone(), format!("{key}.polygon")),
        )]),
        Some(polygons) => {
            let Some(fr) = frame else {
                let okey = polygons.into_iter().next().map(|p| p.3).unwrap_or(key);
                c.fail(okey, "longitude/latitude outlines need a [geo] table");
                return None;
            };
            let local = |pts: &[[f64; 2]]| -> Vec<[f64; 2]> {
                pts.iter()
                    .map(|p| {
                        let l = fr.to_local([p[1], p[0], 0.0]);
                        [l[0], l[1]]
                    })
                    .collect()
            };
            // Longitude and latitude swapped land far away; say so where the other order
            // lands inside the space.
            let inside = |pts: &[[f64; 2]]| {
                pts.iter().all(|p| {
                    (s.space.x[0]..=s.space.x[1]).contains(&p[0])
                        && (s.space.y[0]..=s.space.y[1]).contains(&p[1])
                })
            };
            for (_, outer, _, okey) in &polygons {
                let swapped: Vec<[f64; 2]> = outer.iter().map(|p| [p[1], p[0]]).collect();
                if !inside(&local(outer)) && inside(&local(&swapped)) {
                    c.fail(
                        okey.clone(),
                        "lies outside the planning space, but inside it with longitude and latitude swapped: give each point as [longitude, latitude] (GeoJSON's order), not [latitude, longitude]",
                    );
                    return None;
                }
            }
            Some(
                polygons
                    .into_iter()
                    .map(|(label, outer, holes, okey)| {
                        (
                            label,
                            (
                                local(&outer),
                                holes.iter().map(|h| local(h)).collect(),
                                okey,
                            ),
                        )
                    })
                    .collect(),
            )
        }
    }
}

/// Whether `parts` (field `key`'s) picks polygons of a file of `count`: each numbered from
/// 1 to `count`, none twice; the reason when not.
fn parts_ok(c: &mut Checker, key: &str, parts: &[u32], count: usize) -> bool {
    let pkey = format!("{key}.parts");
    for (j, &k) in parts.iter().enumerate() {
        if k == 0 || k as usize > count {
            c.fail(
                format!("{pkey}[{j}]"),
                format!(
                    "the file holds {count} polygon{}, numbered from 1 to {count}; got {k}",
                    if count == 1 { "" } else { "s" }
                ),
            );
            return false;
        }
        if parts[..j].contains(&k) {
            c.fail(
                format!("{pkey}[{j}]"),
                format!("polygon {k} is picked twice"),
            );
            return false;
        }
    }
    true
}

/// Whether `poly` (given by `key`) is a simple polygon of at least 3 finite vertices inside
/// the planning space that encloses an area; the reason when not.
fn shape_ok(s: &Scenario, poly: &[[f64; 2]], key: &str, c: &mut Checker) -> bool {
    if poly.len() < 3 {
        c.fail(
            key,
            format!("needs at least 3 vertices, got {}", poly.len()),
        );
        return false;
    }
    for (j, p) in poly.iter().enumerate() {
        if !c.all_finite(&format!("{key}[{j}]"), p) {
            return false;
        }
        if !(p[0] >= s.space.x[0]
            && p[0] <= s.space.x[1]
            && p[1] >= s.space.y[0]
            && p[1] <= s.space.y[1])
        {
            c.fail(
                format!("{key}[{j}]"),
                format!(
                    "({}, {}) lies outside the planning space",
                    num((p[0] * 10.0).round() / 10.0),
                    num((p[1] * 10.0).round() / 10.0)
                ),
            );
            return false;
        }
    }
    let n = poly.len();
    if let Some(j) = (0..n).find(|&j| poly[j] == poly[(j + 1) % n]) {
        c.fail(
            key,
            format!(
                "vertices {j} and {} are the same point: give each corner once (a closing vertex repeating the first is not needed)",
                (j + 1) % n
            ),
        );
        return false;
    }
    if let Some((a, b)) = plane::self_crossing(poly) {
        c.fail(
            key,
            format!("edges {a} and {b} cross: not a simple polygon"),
        );
        return false;
    }
    if plane::signed_area(poly).abs() < 1.0 {
        c.fail(key, "encloses no area");
        return false;
    }
    true
}

/// Width and height of the box around `poly`, metres.
fn extent(poly: &[[f64; 2]]) -> (f64, f64) {
    let (lo, hi) = plane::bounds(poly);
    (hi[0] - lo[0], hi[1] - lo[1])
}

/// Bounded work: the swaths' length and the sweep lines times the vertices.
fn work_bound(c: &mut Checker, key: &str, f: &FieldSpec, outline: &[[f64; 2]], vertices: usize) {
    let spacing = f.spacing_m();
    if !(spacing.is_finite() && spacing > 0.0) {
        return;
    }
    let area = plane::signed_area(outline).abs();
    let extent = {
        let (w, h) = extent(outline);
        w.hypot(h)
    };
    let swaths = area / spacing;
    let work = extent / spacing * vertices as f64;
    if swaths > field::MAX_SWATH_M || work > field::MAX_LINE_VERTICES {
        c.fail(
            format!("{key}.swath_m"),
            format!(
                "{:.0} km of swaths over {vertices} vertices: more than a field may hold (at most {:.0} km, and sweep lines times vertices at most {:.0}); use a wider swath or split the field",
                swaths / 1000.0,
                field::MAX_SWATH_M / 1000.0,
                field::MAX_LINE_VERTICES
            ),
        );
    }
}

/// A field's overlap, tolerance, margin, turn radius, rate, density, speed, heading and
/// height band.
fn settings(s: &Scenario, c: &mut Checker, key: &str, f: &FieldSpec) {
    if c.finite(&format!("{key}.overlap"), f.overlap) && !(0.0..=0.9).contains(&f.overlap) {
        c.fail(
            format!("{key}.overlap"),
            format!("must be between 0 and 0.9, got {}", num(f.overlap)),
        );
    }
    c.between(
        &format!("{key}.tolerance_m"),
        f.tolerance_m,
        0.1,
        100.0,
        "m",
    );
    c.up_to(&format!("{key}.margin_m"), f.margin_m, 1_000.0, "m");
    c.up_to(
        &format!("{key}.rate_l_per_ha"),
        f.rate_l_per_ha,
        1_000.0,
        "L/ha",
    );
    c.positive_to(
        &format!("{key}.density_kg_per_l"),
        f.density_kg_per_l,
        3.0,
        "kg/L",
    );
    if let Some(v) = f.speed_mps {
        c.between(&format!("{key}.speed_mps"), v, 0.1, 50.0, "m/s");
    }
    match &f.heading_deg {
        Heading::Degrees(d) => {
            // Any finite angle; reduced modulo 360 where it is used and reported.
            c.finite(&format!("{key}.heading_deg"), *d);
        }
        Heading::Named(n) if n == "auto" => {}
        Heading::Named(n) => c.fail(
            format!("{key}.heading_deg"),
            format!("must be degrees clockwise from north or \"auto\", got \"{n}\""),
        ),
    }
    if c.up_to(&format!("{key}.agl_m"), f.agl_m, super::MAX_HEIGHT_M, "m")
        && f.tolerance_m.is_finite()
    {
        let low = f.agl_m - f.tolerance_m;
        if low < s.uav.min_agl_m {
            c.fail(
                format!("{key}.agl_m"),
                format!(
                    "{} m less the {} m tolerance is below uav.min_agl_m ({} m)",
                    num(f.agl_m),
                    num(f.tolerance_m),
                    num(s.uav.min_agl_m)
                ),
            );
        }
        if let Some(m) = s.uav.max_agl_m {
            if f.agl_m + f.tolerance_m > m {
                c.fail(
                    format!("{key}.agl_m"),
                    format!(
                        "{} m plus the {} m tolerance is above uav.max_agl_m ({} m)",
                        num(f.agl_m),
                        num(f.tolerance_m),
                        num(m)
                    ),
                );
            }
        }
    }
    if f.rate_l_per_ha > 0.0 && f.rate_l_per_ha.is_finite() && s.uav.cargo_kg <= 0.0 {
        c.fail(
            format!("{key}.rate_l_per_ha"),
            "spraying needs a tank: uav.cargo_kg is 0",
        );
    }
}
