//! A coverage report tells what the sprayer does: on many field shapes, the covered and
//! sprayed-twice shares of `coverage.fields[i]` against this test's own raster of the
//! exported files' sprayer-on stretches (WPL: a `DO_SPRAYER` on after a waypoint sprays
//! the way to the next one), read back into the local frame.

use std::path::Path;

use serde_json::Value;

use crate::common::plan_json;

type P2 = [f64; 2];

/// A scenario of one field (`field`: its TOML keys after `name`) on gently rolling ground.
fn scenario(field: &str) -> String {
    format!(
        r#"name = "shapes"
[space]
x = [0.0, 2500.0]
y = [0.0, 2500.0]
z = [0.0, 400.0]
[start]
position = [150.0, 900.0, 70.0]
[goal]
position = [150.0, 900.0, 70.0]
[uav]
mass_kg = 25.0
cargo_kg = 30.0
max_cargo_kg = 40.0
max_path_m = 30000.0
min_agl_m = 2.0
max_agl_m = 120.0
max_alt_m = 400.0
max_pitch_deg = 30.0
[uav.energy]
battery_wh = 2000.0
[mission]
cruise_speed_mps = 8.0
[terrain]
base_m = 40.0
grid_m = 5.0
[[terrain.mountains]]
center = [600.0, 1300.0]
height_m = 12.0
spread_m = [400.0, 300.0]
[[fields]]
name = "shape"
swath_m = 10.0
overlap = 0.1
agl_m = 4.0
speed_mps = 6.0
rate_l_per_ha = 3.0
{field}
[planner]
algorithm = "auto"
seed = 1
sample_spacing_m = 5.0
[geo]
home = [52.3, 10.4, 40.0]
"#
    )
}

fn polygon(points: &[P2]) -> String {
    let p: Vec<String> = points
        .iter()
        .map(|q| format!("[{:.3}, {:.3}]", q[0], q[1]))
        .collect();
    format!("[{}]", p.join(", "))
}

/// A comb: a 150 x 60 m back and three 30 m teeth 600 m long, 30 m apart; with `round`,
/// each tooth ends in a half circle.
fn comb(round: bool) -> Vec<P2> {
    let mut p = vec![[200.0, 1000.0], [350.0, 1000.0]];
    for (k, x0) in [320.0, 260.0, 200.0].into_iter().enumerate() {
        let (x1, top) = (x0 + 30.0, 1660.0);
        p.push([x1, if round { top - 15.0 } else { top }]);
        if round {
            for s in 1..12 {
                let a = std::f64::consts::PI * s as f64 / 12.0;
                p.push([x0 + 15.0 + 15.0 * a.cos(), top - 15.0 + 15.0 * a.sin()]);
            }
        }
        p.push([x0, if round { top - 15.0 } else { top }]);
        if k < 2 {
            p.push([x0, 1060.0]);
            p.push([x0 - 30.0, 1060.0]);
        }
    }
    p
}

fn star() -> Vec<P2> {
    (0..10)
        .map(|k| {
            let a = std::f64::consts::PI * k as f64 / 5.0;
            let r = if k % 2 == 0 { 160.0 } else { 65.0 };
            [600.0 + r * a.sin(), 1300.0 + r * a.cos()]
        })
        .collect()
}

fn square(x: f64, y: f64, w: f64) -> Vec<P2> {
    vec![[x, y], [x + w, y], [x + w, y + w], [x, y + w]]
}

/// Whether `p` lies inside `poly` (even-odd).
fn inside(p: P2, poly: &[P2]) -> bool {
    let mut c = false;
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
        if (a[1] > p[1]) != (b[1] > p[1])
            && p[0] < a[0] + (p[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1])
        {
            c = !c;
        }
    }
    c
}

/// The sprayer-on stretches of an exported WPL file (each from the sprayer's switching on
/// to its switching off, a polyline), in the local frame.
fn sprayed(text: &str, frame: &agripath::geo::GeoFrame) -> Vec<Vec<P2>> {
    let mut out: Vec<Vec<P2>> = Vec::new();
    let (mut on, mut prev): (bool, Option<P2>) = (false, None);
    for l in text.lines().skip(2) {
        let c: Vec<&str> = l.split('\t').collect();
        assert_eq!(c.len(), 12, "{l}");
        let n = |i: usize| c[i].parse::<f64>().expect("number");
        match c[3] {
            "16" | "22" => {
                let q = frame.to_local([n(8), n(9), n(10)]);
                let q = [q[0], q[1]];
                if on {
                    if let Some(run) = out.last_mut() {
                        run.push(q);
                    }
                }
                prev = Some(q);
            }
            "216" => {
                on = n(4) == 1.0;
                if on {
                    out.push(prev.into_iter().collect());
                }
            }
            _ => {}
        }
    }
    out.retain(|r| !r.is_empty());
    out
}

/// What the sprayed stretches `runs` do to the field (outline less holes), the footprint a
/// disc `swath` across swept along each: the share covered, the share of the footprints'
/// area in the field sprayed again, the share two or more stretches reach, and the area
/// sprayed outside (m²): a 0.5 m raster over the outline and half a swath round it.
fn raster(outer: &[P2], holes: &[Vec<P2>], runs: &[Vec<P2>], swath: f64) -> [f64; 4] {
    let cell = 0.5;
    let half = swath / 2.0;
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in outer {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k] - half);
            hi[k] = hi[k].max(p[k] + half);
        }
    }
    let (nx, ny) = (
        ((hi[0] - lo[0]) / cell).ceil() as usize,
        ((hi[1] - lo[1]) / cell).ceil() as usize,
    );
    let mut count = vec![0u32; nx * ny];
    let ix = |v: f64| (((v - lo[0]) / cell).floor().max(0.0) as usize).min(nx);
    let iy = |v: f64| (((v - lo[1]) / cell).floor().max(0.0) as usize).min(ny);
    for run in runs {
        let mut hit = vec![false; nx * ny];
        let segs: Vec<(P2, P2)> = if run.len() == 1 {
            vec![(run[0], run[0])]
        } else {
            run.windows(2).map(|w| (w[0], w[1])).collect()
        };
        for (a, b) in segs {
            let d = [b[0] - a[0], b[1] - a[1]];
            let l2 = d[0] * d[0] + d[1] * d[1];
            for j in iy(a[1].min(b[1]) - half)..(iy(a[1].max(b[1]) + half) + 1).min(ny) {
                for i in ix(a[0].min(b[0]) - half)..(ix(a[0].max(b[0]) + half) + 1).min(nx) {
                    let c = [
                        lo[0] + (i as f64 + 0.5) * cell - a[0],
                        lo[1] + (j as f64 + 0.5) * cell - a[1],
                    ];
                    let t = if l2 > 0.0 {
                        ((c[0] * d[0] + c[1] * d[1]) / l2).clamp(0.0, 1.0)
                    } else {
                        0.0
                    };
                    if (c[0] - t * d[0]).hypot(c[1] - t * d[1]) <= half {
                        hit[j * nx + i] = true;
                    }
                }
            }
        }
        for (n, h) in count.iter_mut().zip(hit) {
            *n += u32::from(h);
        }
    }
    let (mut area, mut covered, mut strips, mut twice, mut outside) =
        (0u64, 0u64, 0u64, 0u64, 0u64);
    for j in 0..ny {
        for i in 0..nx {
            let p = [
                lo[0] + (i as f64 + 0.5) * cell,
                lo[1] + (j as f64 + 0.5) * cell,
            ];
            let k = u64::from(count[j * nx + i]);
            if inside(p, outer) && !holes.iter().any(|h| inside(p, h)) {
                area += 1;
                covered += u64::from(k > 0);
                twice += u64::from(k > 1);
                strips += k;
            } else {
                outside += u64::from(k > 0);
            }
        }
    }
    [
        covered as f64 / area as f64,
        1.0 - covered as f64 / strips.max(1) as f64,
        twice as f64 / area as f64,
        outside as f64 * cell * cell,
    ]
}

/// Plans `field` through the binary, exports it to WPL and compares the report with the
/// raster of the exported spray; returns the report's field entry.
fn check(dir: &Path, what: &str, outer: &[P2], holes: &[Vec<P2>], keys: &str) -> Value {
    let mut field = format!("polygon = {}\n", polygon(outer));
    if !holes.is_empty() {
        let h: Vec<String> = holes.iter().map(|h| polygon(h)).collect();
        field.push_str(&format!("holes = [{}]\n", h.join(", ")));
    }
    field.push_str(keys);
    let toml = dir.join(format!("{what}.toml"));
    std::fs::write(&toml, scenario(&field)).expect("write");
    let wpl = dir.join(format!("{what}.wpl"));
    let v = plan_json(&[
        toml.to_str().expect("utf-8"),
        "-q",
        "--export",
        "wpl",
        "--export-file",
        wpl.to_str().expect("utf-8"),
    ]);
    assert_eq!(v["feasible"], true, "{what}: {}", v["violations"]);
    let frame = agripath::geo::GeoFrame::new(agripath::geo::GeoSpec {
        home: [52.3, 10.4, 40.0],
        datum_amsl_m: 0.0,
        vertical_datum: "EGM96".into(),
    });
    let flights = v["mission"]["flights"].as_array().expect("flights").len();
    let mut segs = Vec::new();
    for k in 1..=flights {
        let file = if flights == 1 {
            wpl.clone()
        } else {
            dir.join(format!("{what}-flight-{k}.wpl"))
        };
        let text = std::fs::read_to_string(&file).expect("exported");
        segs.extend(sprayed(&text, &frame));
    }
    let f = v["coverage"]["fields"][0].clone();
    let [covered, again, twice, outside] = raster(outer, holes, &segs, 10.0);
    let said = |k: &str| f[k].as_f64().expect("a share");
    eprintln!(
        "{what}: report {:.4} covered, {:.4} again, {:.4} twice, {:.0} m² outside; \
         exported spray {covered:.4}, {again:.4}, {twice:.4}, {outside:.0} m²",
        said("covered_fraction"),
        said("overlap_fraction"),
        said("sprayed_twice_fraction"),
        said("sprayed_outside_m2"),
    );
    for (key, theirs) in [
        ("covered_fraction", covered),
        ("overlap_fraction", again),
        ("sprayed_twice_fraction", twice),
    ] {
        assert!(
            (said(key) - theirs).abs() <= 0.005,
            "{what}: the report says {key} {}, the exported spray {theirs}",
            said(key)
        );
    }
    // Outside: within a few cells of the two rasters' edges per metre of outline.
    assert!(
        (said("sprayed_outside_m2") - outside).abs() <= 5.0 + 0.01 * outside,
        "{what}: the report says {} m² sprayed outside, the exported spray {outside}",
        said("sprayed_outside_m2")
    );
    f
}

#[test]
fn the_coverage_report_is_what_the_exported_sprayer_does_on_every_shape() {
    let dir = tempfile::tempdir().expect("temp dir");
    let d = dir.path();
    let ring = "headland_passes = 1\n";
    // The comb with its outer headland ring crossed by a swath's line: the ring is flown
    // (it was planned and reported, but not flown).
    let f = check(
        d,
        "comb",
        &comb(false),
        &[],
        &format!("{ring}heading_deg = 90\n"),
    );
    assert!(f["covered_fraction"].as_f64().expect("share") > 0.99, "{f}");
    check(d, "comb-auto", &comb(false), &[], ring);
    check(d, "comb-plain", &comb(false), &[], "headland_passes = 0\n");
    // The former defaults spray past the teeth's ends: the report counts it as the file.
    let old = check(
        d,
        "comb-old",
        &comb(false),
        &[],
        "headland_passes = 0\nline_ends = \"cover\"\n",
    );
    assert!(
        old["sprayed_outside_m2"].as_f64().expect("m²") > 100.0,
        "{old}"
    );
    check(d, "round-comb", &comb(true), &[], ring);
    check(d, "star", &star(), &[], ring);
    let ponds = vec![square(520.0, 1220.0, 40.0), square(640.0, 1330.0, 30.0)];
    check(d, "ponds", &square(450.0, 1150.0, 300.0), &ponds, ring);
    let l = [
        [400.0, 1100.0],
        [800.0, 1100.0],
        [800.0, 1250.0],
        [550.0, 1250.0],
        [550.0, 1500.0],
        [400.0, 1500.0],
    ];
    check(d, "l-pond", &l, &[square(440.0, 1300.0, 50.0)], "");
    let u = [
        [400.0, 1100.0],
        [800.0, 1100.0],
        [800.0, 1500.0],
        [740.0, 1500.0],
        [740.0, 1160.0],
        [460.0, 1160.0],
        [460.0, 1500.0],
        [400.0, 1500.0],
    ];
    check(
        d,
        "u-turns",
        &u,
        &[],
        &format!("{ring}turn_radius_m = 5.0\n"),
    );
}
