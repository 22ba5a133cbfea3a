//! The vectorised hot path against a plain reference: every term of the cost, bit for bit.
//!
//! The reference below is the cost pass written the simplest way, one segment after
//! another, every radar and every cylinder tested at every sample and segment, no bounding
//! boxes, no blocks, no lanes: what the cost model computed before it was vectorised (a
//! single radar's exposure and a single segment's cylinder depth are the library's own
//! functions, checked by hand in `world::threat`). The
//! fast pass (culling by block, branch-free lanes, sums in segment order) must give the same
//! bits on any path: random decision vectors over the whole box, on analytic terrain and on a
//! DEM, with and without a height limit.

use agripath::report::{Breakdown, RawTerms};

use agripath::model::cost::{CostModel, REF_DEPTH_M};
use agripath::optim::Objective;
use agripath::path::Point;
use agripath::Planner;
use proptest::prelude::*;

/// The cost of `path` computed the plain way.
fn reference(c: &CostModel, path: &[Point]) -> (Breakdown, RawTerms) {
    let w = &c.world;
    let f = &w.field;
    let u = &c.uav;
    let (min_agl, ceiling) = (u.min_agl_m, u.max_alt_m);
    let max_agl = u.max_agl_m.unwrap_or(f64::INFINITY);
    let tan = u.max_pitch_rad.tan();
    let curvature = w.terrain.analytic().curvature_bound();
    let err = f.error_bound();
    let agl: Vec<f64> = path.iter().map(|p| p[2] - f.height(p[0], p[1])).collect();
    let exposure: Vec<f64> = path
        .iter()
        .map(|&p| w.radars.iter().fold(0.0, |s, r| s + r.exposure(p)))
        .collect();
    let (mut length, mut collision, mut clearance, mut agl_ex) = (0.0, 0.0, 0.0, 0.0);
    let (mut ceil_ex, mut pitch_ex, mut elevation, mut threat) = (0.0, 0.0, 0.0, 0.0);
    let mut lens = Vec::new();
    for j in 0..path.len() - 1 {
        let (a, b) = (path[j], path[j + 1]);
        let (ga, gb) = (agl[j], agl[j + 1]);
        let (dx, dy, dz) = (b[0] - a[0], b[1] - a[1], b[2] - a[2]);
        let h2 = dx * dx + dy * dy;
        let l = (h2 + dz * dz).sqrt();
        let (clr, high) = match f.range_under(a, b) {
            None => {
                let bend = curvature * h2 / 8.0 + err;
                (ga.min(gb) - bend, ga.max(gb) + bend)
            }
            Some((lo, hi)) => (a[2].min(b[2]) - hi - err, a[2].max(b[2]) - lo + err),
        };
        length += l;
        collision += l * (-clr).max(0.0);
        clearance += l * (min_agl - clr.max(0.0)).max(0.0);
        agl_ex += l * (high - max_agl).max(0.0);
        ceil_ex += l * (a[2].max(b[2]) - ceiling).max(0.0);
        if dz * dz > tan * tan * h2 {
            pitch_ex += dz.abs() - tan * h2.sqrt();
        }
        elevation += l * 0.5 * ((ga - min_agl).max(0.0) + (gb - min_agl).max(0.0));
        lens.push(l);
    }
    for (j, l) in lens.iter().enumerate() {
        threat += l * 0.5 * (exposure[j] + exposure[j + 1]);
    }
    for (j, l) in lens.iter().enumerate() {
        for cyl in &w.cylinders {
            let d = cyl.segment_penetration(path[j], path[j + 1]);
            if d > 0.0 {
                collision += l * d;
            }
        }
    }
    let sp = &c.space;
    let out = |p: Point| {
        let o = |v: f64, r: [f64; 2]| (r[0] - v).max(v - r[1]).max(0.0);
        o(p[0], sp.x).max(o(p[1], sp.y)).max(o(p[2], sp.z))
    };
    let mut outside = 0.0;
    for (j, l) in lens.iter().enumerate() {
        outside += l * out(path[j]).max(out(path[j + 1]));
    }
    let length_ex = if length > u.max_path_m {
        (length - u.max_path_m) / u.max_path_m
    } else {
        0.0
    };
    let l0 = c.straight_m;
    let depth = l0 * REF_DEPTH_M;
    let z_extent = (sp.z[1] - sp.z[0]).max(1.0);
    let raw_collision = collision / depth;
    let violation = clearance / depth
        + agl_ex / depth
        + ceil_ex / depth
        + outside / depth
        + pitch_ex / REF_DEPTH_M
        + length_ex;
    let infeasible = raw_collision > 0.0 || violation > 0.0;
    let raw = RawTerms {
        length_ratio: length / l0,
        collision: raw_collision,
        threat: threat / l0,
        elevation: elevation / (l0 * z_extent),
        violation,
        infeasible,
    };
    let wt = &c.weights;
    let mut bd = Breakdown {
        total: 0.0,
        length: wt.length * raw.length_ratio,
        collision: wt.collision * raw.collision,
        threat: wt.threat * raw.threat,
        elevation: wt.elevation * raw.elevation,
        penalty: wt.penalty * raw.violation + if infeasible { wt.infeasible } else { 0.0 },
    };
    bd.total = bd.length + bd.collision + bd.threat + bd.elevation + bd.penalty;
    (bd, raw)
}

fn bits(b: &Breakdown, r: &RawTerms) -> [u64; 11] {
    [
        b.total,
        b.length,
        b.collision,
        b.threat,
        b.elevation,
        b.penalty,
        r.length_ratio,
        r.collision,
        r.threat,
        r.elevation,
        r.violation,
    ]
    .map(f64::to_bits)
}

/// Planners of the built-in scenarios the test draws from: analytic terrain with radars and
/// cylinders (`paper`, also with a height limit), and a DEM (`spso-christmas-metres`: the
/// height field's block bounds).
fn planners() -> &'static [Planner] {
    static P: std::sync::OnceLock<Vec<Planner>> = std::sync::OnceLock::new();
    P.get_or_init(|| {
        let paper = agripath_scenario::builtin("paper").expect("built-in");
        let mut limited = paper.clone();
        limited.uav.max_agl_m = Some(600.0);
        let dem = agripath_scenario::load(std::path::Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../scenarios/spso-christmas-metres.toml"
        )))
        .expect("scenario file");
        [paper, limited, dem]
            .into_iter()
            .map(|s| Planner::new(s).expect("valid"))
            .collect()
    })
}

fn check(which: usize, unit: &[f64]) {
    let problem = planners()[which].problem().expect("flight model");
    let b = problem.bounds();
    let x: Vec<f64> = unit
        .iter()
        .zip(b.lo().iter().zip(b.hi()))
        .map(|(u, (lo, hi))| lo + u * (hi - lo))
        .collect();
    let path = problem.path(&x);
    let (fast_b, fast_r, _) = problem.cost.evaluate(&path, &mut ());
    let (ref_b, ref_r) = reference(&problem.cost, &path);
    assert_eq!(fast_r.infeasible, ref_r.infeasible);
    assert_eq!(
        bits(&fast_b, &fast_r),
        bits(&ref_b, &ref_r),
        "scenario {which}: fast {fast_b:?} {fast_r:?} vs reference {ref_b:?} {ref_r:?}"
    );
    // The optimizers' entry point gives the same total.
    assert_eq!(problem.cost(&x).to_bits(), fast_b.total.to_bits());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn the_fast_pass_gives_the_reference_bits(
        which in 0usize..3,
        unit in proptest::collection::vec(0.0..1.0f64, 9),
    ) {
        let n = planners()[which].problem().expect("flight model").control_points() * 3;
        let mut u = unit;
        u.resize(n, 0.5);
        check(which, &u);
    }
}

#[test]
fn the_benchmark_detour_and_the_straight_line() {
    let problem = planners()[0].problem().expect("flight model");
    let detour = [
        9869.2, 7565.0, 793.6, 11658.3, 3569.0, 1207.2, 15894.7, 5416.8, 1290.3,
    ];
    for x in [detour.to_vec(), problem.straight_line()] {
        let path = problem.path(&x);
        let (fast_b, fast_r, _) = problem.cost.evaluate(&path, &mut ());
        let (ref_b, ref_r) = reference(&problem.cost, &path);
        assert_eq!(bits(&fast_b, &fast_r), bits(&ref_b, &ref_r));
    }
}

/// Paths straight through each keep-out cylinder, level, climbing across its top and
/// descending into it: the branch-free cylinder test against the plain one.
#[test]
fn paths_through_every_cylinder() {
    let problem = planners()[0].problem().expect("flight model");
    let cylinders = problem.cost.world.cylinders.clone();
    assert!(cylinders.iter().any(|c| c.top_m.is_some()));
    let mut crossed = 0;
    for c in &cylinders {
        let top = c.top_m.unwrap_or(1000.0);
        for (z0, z1, z2) in [
            (top - 300.0, top - 300.0, top - 300.0),
            (top - 400.0, top, top + 400.0),
            (top + 400.0, top, top - 400.0),
            (top + 10.0, top + 10.0, top + 10.0),
        ] {
            let x = [
                c.center[0] - 1500.0,
                c.center[1] + 100.0,
                z0,
                c.center[0],
                c.center[1],
                z1,
                c.center[0] + 1500.0,
                c.center[1] - 100.0,
                z2,
            ];
            let path = problem.path(&x);
            let (fast_b, fast_r, _) = problem.cost.evaluate(&path, &mut ());
            let (ref_b, ref_r) = reference(&problem.cost, &path);
            assert_eq!(bits(&fast_b, &fast_r), bits(&ref_b, &ref_r), "{c:?} {x:?}");
            crossed += usize::from(fast_r.collision > 0.0);
        }
    }
    assert!(
        crossed >= cylinders.len(),
        "the paths must hit the cylinders: {crossed}"
    );
}
