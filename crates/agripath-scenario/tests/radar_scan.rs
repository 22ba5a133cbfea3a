//! Radar pre-inspection scans: a synthetic scan of a known tower and tree row becomes the
//! obstacle grid it should, in Cartesian and polar form alike; noise and broken files.

use agripath::world::{Detection, GridSettings, VoxelGrid};
use agripath_scenario::parse_scan;
use proptest::prelude::*;

const SENSOR: [f64; 3] = [0.0, 0.0, 10.0];
const HEADING: f64 = 30.0;

/// A lattice-friendly pseudo-random value in [0.2, 1.8): never within 0.2 m of a 2 m voxel
/// boundary when added to an even coordinate.
fn jitter(state: &mut u64) -> f64 {
    *state ^= *state << 13;
    *state ^= *state >> 7;
    *state ^= *state << 17;
    0.2 + (*state % 1600) as f64 / 1000.0
}

/// A tower (a 4 x 4 m lattice mast, 40 m tall, at x 200..204, y 100..104) and a tree row
/// (12 m tall, 2 m thick, x 100..160 at y 300..302), each voxel of 2 m hit 4 times; plus
/// 30 lone noise returns far from both.
fn scene() -> (Vec<[f64; 3]>, Vec<[f64; 3]>) {
    let mut s = 99u64;
    let mut objects = Vec::new();
    for iz in 0..20 {
        for (ix, iy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
            for _ in 0..4 {
                let x = 200.0 + 2.0 * ix as f64 + jitter(&mut s);
                let y = 100.0 + 2.0 * iy as f64 + jitter(&mut s);
                objects.push([x, y, 2.0 * iz as f64 + jitter(&mut s)]);
            }
        }
    }
    for ix in 0..30 {
        for iz in 0..6 {
            for _ in 0..4 {
                let x = 100.0 + 2.0 * ix as f64 + jitter(&mut s);
                objects.push([x, 300.0 + jitter(&mut s), 2.0 * iz as f64 + jitter(&mut s)]);
            }
        }
    }
    let noise = (0..30)
        .map(|i| {
            let x = 400.0 + 10.0 * i as f64 + jitter(&mut s);
            [x, 500.0 + jitter(&mut s), 20.0 + jitter(&mut s)]
        })
        .collect();
    (objects, noise)
}

fn cartesian_csv(points: &[[f64; 3]]) -> String {
    let mut s = String::from("# synthetic scan, local frame\nx_m,y_m,z_m,strength\n");
    for p in points {
        s.push_str(&format!("{:.17},{:.17},{:.17},0.9\n", p[0], p[1], p[2]));
    }
    s
}

fn polar_csv(points: &[[f64; 3]]) -> String {
    let mut s = String::from("range_m, azimuth_deg, elevation_deg, strength\n");
    for p in points {
        let d = [p[0] - SENSOR[0], p[1] - SENSOR[1], p[2] - SENSOR[2]];
        let r = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        let bearing = d[0].atan2(d[1]).to_degrees();
        let elevation = (d[2] / r).asin().to_degrees();
        s.push_str(&format!(
            "{r:.17}, {:.17}, {elevation:.17}, 0.9\n",
            bearing - HEADING
        ));
    }
    s
}

fn grid(d: &[Detection]) -> VoxelGrid {
    let settings = GridSettings {
        voxel_m: 2.0,
        min_hits: 3,
        min_strength: Some(0.5),
        inflate_m: 0.0,
        ground_filter_m: 0.0,
    };
    VoxelGrid::build(d, settings, [0.0, 0.0, 0.0], [1000.0, 1000.0, 200.0])
        .expect("within the limit")
}

#[test]
fn tower_and_tree_row_are_where_they_are_and_nowhere_else() {
    let (objects, noise) = scene();
    let all: Vec<[f64; 3]> = objects.iter().chain(&noise).copied().collect();
    let d = parse_scan(&cartesian_csv(&all), "scan.csv", None, 0.0).expect("parses");
    assert_eq!(d.len(), all.len());
    let g = grid(&d);
    let r = g.report();
    // 2 x 2 x 20 voxels of tower, 30 x 1 x 6 of trees; every noise return rejected.
    assert_eq!(r.occupied_voxels, 80 + 180);
    assert_eq!(r.rejected_sparse, 30);
    assert_eq!(r.clusters.len(), 2, "{:?}", r.clusters);
    for c in g.blocked_centres() {
        let tower = (200.0..204.0).contains(&c[0]) && (100.0..104.0).contains(&c[1]) && c[2] < 40.0;
        let trees = (100.0..160.0).contains(&c[0]) && (300.0..302.0).contains(&c[1]) && c[2] < 12.0;
        assert!(tower || trees, "occupied voxel at {c:?}");
    }
    // Every voxel of both objects is there, and the noise left nothing.
    for z in (1..40).step_by(2) {
        assert!(g.blocks([201.0, 101.0, z as f64]) && g.blocks([203.0, 103.0, z as f64]));
    }
    for x in (101..160).step_by(2) {
        assert!(g.blocks([x as f64, 301.0, 11.0]));
    }
    assert!(!g.blocks([201.0, 101.0, 41.0]) && !g.blocks([99.0, 301.0, 1.0]));
    for n in &noise {
        assert!(!g.blocks(*n));
    }
    // The tower summarised as a cylinder holding it.
    let tower = r
        .clusters
        .iter()
        .find(|c| c.voxels == 80)
        .expect("tower cluster");
    assert!((tower.center[0] - 202.0).abs() < 1e-9 && (tower.center[1] - 102.0).abs() < 1e-9);
    assert!((tower.radius_m - 8f64.sqrt()).abs() < 1e-9 && (tower.top_m - 40.0).abs() < 1e-9);
}

#[test]
fn polar_and_cartesian_scans_give_the_same_grid() {
    let (objects, noise) = scene();
    let all: Vec<[f64; 3]> = objects.iter().chain(&noise).copied().collect();
    let c = parse_scan(&cartesian_csv(&all), "c.csv", None, 0.0).expect("cartesian");
    let p = parse_scan(&polar_csv(&all), "p.csv", Some(SENSOR), HEADING).expect("polar");
    for (a, b) in c.iter().zip(&p) {
        for k in 0..3 {
            assert!((a.position[k] - b.position[k]).abs() < 1e-9, "{a:?} {b:?}");
        }
    }
    assert_eq!(grid(&c), grid(&p));
    // Polar without a sensor position is refused.
    let e = parse_scan(&polar_csv(&all), "p.csv", None, 0.0).expect_err("no sensor");
    assert!(e.contains("sensor"), "{e}");
}

#[test]
fn weak_returns_are_dropped() {
    let (objects, _) = scene();
    let text = cartesian_csv(&objects).replace(",0.9\n", ",0.1\n");
    let d = parse_scan(&text, "weak.csv", None, 0.0).expect("parses");
    let r = grid(&d).report().clone();
    assert_eq!((r.rejected_weak, r.occupied_voxels), (objects.len(), 0));
}

#[test]
fn malformed_lines_name_their_line() {
    for (text, needle) in [
        (
            "x_m,y_m,z_m\n1,2,3\n4,five,6\n",
            "bad.csv:3: y `five` is not a number",
        ),
        ("x_m,y_m,z_m\n1,2,3\n4,5\n", "bad.csv:3:"),
        ("x_m,y_m,z_m\n1,2,nan\n", "bad.csv:2: z must be finite"),
        (
            "range_m,azimuth_deg,elevation_deg\n-5,0,0\n",
            "bad.csv:2: range must be 0 or more",
        ),
        (
            "range_m,azimuth_deg,elevation_deg\n5,0,95\n",
            "bad.csv:2: elevation must be between",
        ),
        ("east,north,up\n1,2,3\n", "bad.csv:1: the header"),
    ] {
        let e = parse_scan(text, "bad.csv", Some([0.0; 3]), 0.0).expect_err(needle);
        assert!(e.starts_with(needle), "{e} (wanted {needle})");
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(500))]

    #[test]
    fn mutated_scans_never_panic(
        edits in proptest::collection::vec((0usize..400, 0u8..3, "[-0-9a-z.,e# \\n]{0,6}"), 1..5),
        polar in any::<bool>(),
    ) {
        let (objects, _) = scene();
        let base = if polar { polar_csv(&objects[..12]) } else { cartesian_csv(&objects[..12]) };
        let mut text = base;
        for (pos, kind, s) in edits {
            let at = pos % text.len().max(1);
            match kind {
                0 => text.insert_str(at, &s),
                1 => {
                    let end = (at + s.len() + 1).min(text.len());
                    text.replace_range(at..end, "");
                }
                _ => {
                    let end = (at + s.len()).min(text.len());
                    text.replace_range(at..end, &s);
                }
            }
        }
        match parse_scan(&text, "m.csv", Some(SENSOR), HEADING) {
            Ok(d) => {
                prop_assert!(d.iter().all(|x| x.position.iter().all(|v| v.is_finite())));
                let _ = grid(&d);
            }
            Err(e) => prop_assert!(e.starts_with("m.csv"), "{}", e),
        }
    }
}

#[test]
fn the_built_in_scans_ground_clutter_is_dropped_as_ground() {
    let sc = agripath_scenario::builtin("inspection").expect("built-in");
    let o = sc.obstacles.as_ref().expect("obstacles");
    let r = sc.data.obstacles.as_ref().expect("a grid").report().clone();
    // The 1,600 clutter returns lie 0.5 m below to 1.5 m above the ground; 2 m filter.
    assert!(r.rejected_ground >= 1600, "{r:?}");
    assert_eq!(
        r.clusters.len(),
        4,
        "3 towers and the shelterbelt: {:?}",
        r.clusters
    );
    // Without the filter the clutter patches become obstacles of their own.
    let terrain = sc.terrain_model();
    let sp = sc.space;
    let off = GridSettings {
        ground_filter_m: 0.0,
        ..o.settings()
    };
    let raw = VoxelGrid::build_above(
        sc.data.detections.as_ref().expect("detections"),
        off,
        [sp.x[0], sp.y[0], sp.z[0]],
        [sp.x[1], sp.y[1], sp.z[1]],
        &|x, y| terrain.height(x, y),
    )
    .expect("within the limit");
    let raw = raw.report();
    assert_eq!(raw.rejected_ground, 0);
    assert!(raw.clusters.len() > 30, "{}", raw.clusters.len());
    assert!(raw.occupied_voxels > r.occupied_voxels);
}
