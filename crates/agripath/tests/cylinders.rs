//! Many keep-out cylinders go through a spatial index; it must find exactly what a check of
//! every cylinder finds.

use agripath::model::cost::REF_DEPTH_M;
use agripath::world::Cylinder;
use agripath::Planner;

#[test]
fn the_index_misses_no_cylinder() {
    let base = agripath_scenario::builtin("paper").expect("built-in");
    let mut many = base.clone();
    let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    while many.threats.cylinders.len() < 400 {
        let c = Cylinder {
            center: [2000.0 + 17000.0 * next(), 1000.0 + 18000.0 * next()],
            radius_m: 30.0 + 300.0 * next(),
            top_m: if next() < 0.5 {
                None
            } else {
                Some(200.0 + 1500.0 * next())
            },
        };
        // Keep start and goal outside every cylinder.
        let clear = |p: [f64; 3]| !c.contains(p);
        if clear(base.start.position) && clear(base.goal.position) {
            many.threats.cylinders.push(c);
        }
    }
    let with = Planner::new(many.clone()).expect("valid");
    let mut none = many.clone();
    none.threats.cylinders.clear();
    let without = Planner::new(none).expect("valid");
    let l0 = with.problem().expect("flight model").cost.straight_m;
    let mut hits = 0;
    for k in 0..60 {
        let x: Vec<f64> = (0..9)
            .map(|i| {
                let b = with.problem().expect("flight model");
                let (lo, hi) = (
                    agripath::optim::Objective::bounds(b).lo()[i],
                    agripath::optim::Objective::bounds(b).hi()[i],
                );
                lo + (hi - lo) * ((k * 7 + i * 13) % 60) as f64 / 60.0
            })
            .collect();
        let e = with.problem().expect("flight model").evaluate_full(&x);
        let bare = without.problem().expect("flight model").evaluate_full(&x);
        let mut brute = 0.0;
        for w in e.path.windows(2) {
            let l = ((w[1][0] - w[0][0]).powi(2)
                + (w[1][1] - w[0][1]).powi(2)
                + (w[1][2] - w[0][2]).powi(2))
            .sqrt();
            for c in &many.threats.cylinders {
                brute += l * c.segment_penetration(w[0], w[1]);
            }
        }
        let indexed = (e.raw.collision - bare.raw.collision) * l0 * REF_DEPTH_M;
        assert!(
            (indexed - brute).abs() <= 1e-6 * brute.max(1.0),
            "vector {k}: {indexed} vs {brute}"
        );
        if brute > 0.0 {
            hits += 1;
        }
    }
    assert!(hits > 10, "the test paths must cross cylinders ({hits})");
}
