//! The SPSO reference cost of fixed node lists against values worked out by hand.

use agripath::model::problem::Encoding;
use agripath::model::spso2021::{Spso2021Model, INFEASIBLE};
use agripath::optim::Objective;
use agripath::world::DemGrid;

/// 10 columns x 8 rows with H(row, col) = 10 col + row (rows from the top, from 1).
fn dem() -> DemGrid {
    let (cols, rows) = (10usize, 8usize);
    let mut heights = Vec::new();
    for j in 0..rows {
        let r = rows - j; // row from the top
        for c in 1..=cols {
            heights.push((10 * c + r) as f32);
        }
    }
    DemGrid {
        cols,
        rows,
        x0: 0.0,
        y0: 0.0,
        dx: 1.0,
        dy: 1.0,
        heights,
        resample_error_m: 0.0,
    }
}

fn problem(threats: Vec<[f64; 3]>) -> Spso2021Model {
    Spso2021Model::new(
        &dem(),
        [1.0, 1.0, 150.0],
        [10.0, 8.0, 150.0],
        threats,
        [100.0, 200.0],
        1,
        Encoding::Cartesian,
    )
}

#[test]
fn one_node_by_hand() {
    let p = problem(vec![[5.0, 7.0, 1.0]]);
    assert_eq!(p.ground(1.0, 1.0), 11.0);
    assert_eq!(p.ground(5.4, 3.6), 54.0, "H(round(y), round(x))");
    let nodes = p.nodes(&[5.0, 4.0, 160.0]);
    let t = p.terms(&nodes);
    // Absolute heights: 150 + 11, 160 + 54, 150 + 108.
    let j1 = (16.0f64 + 9.0 + 53.0 * 53.0).sqrt() + (25.0f64 + 16.0 + 44.0 * 44.0).sqrt();
    assert!((t.j1 - j1).abs() < 1e-9, "{} vs {j1}", t.j1);
    // Threat at (5, 7), R = 1: 3 px from the first segment's end (5, 4), and from the
    // second segment at its closest point t = 12/41.
    let s = 12.0 / 41.0;
    let d2 = ((5.0 + 5.0 * s - 5.0f64).powi(2) + (4.0 + 4.0 * s - 7.0f64).powi(2)).sqrt();
    let j2 = (12.0 - 3.0) + (12.0 - d2);
    assert!((t.j2 - j2).abs() < 1e-9, "{} vs {j2}", t.j2);
    assert_eq!(t.j3, 10.0);
    // Turn atan(1/32) = 1.8 degrees, climb change 84.6 - 81.7 = 2.9 degrees: both under 45.
    assert_eq!(t.j4, 0.0);
    let total = 5.0 * j1 + j2 + 10.0 * 10.0;
    assert!((p.cost(&[5.0, 4.0, 160.0]) - total).abs() < 1e-9);
}

#[test]
fn sharp_turns_and_collisions() {
    let p = problem(vec![]);
    // Node at (10, 1): a right-angle turn towards the goal (10, 8) from the start (1, 1).
    let nodes = p.nodes(&[10.0, 1.0, 150.0]);
    let t = p.terms(&nodes);
    // Climb angles: first segment climbs 100 m (11 -> 111) over 9 px, the second
    // 7 m over 7 px (111 -> 118): 84.86 and 45 degrees, a change of 39.86 (under 45).
    let c1 = 100.0f64.atan2(9.0).to_degrees();
    let c2 = 7.0f64.atan2(7.0).to_degrees();
    assert!((c1 - c2) < 45.0);
    assert!((t.j4 - 90.0).abs() < 1e-9, "{}", t.j4);
    // A segment through a threat's core is infinite in the reference: INFEASIBLE here.
    let q = problem(vec![[5.0, 1.0, 2.0]]);
    assert_eq!(q.cost(&[10.0, 1.0, 150.0]), INFEASIBLE);
    // Nodes are clamped to the map and the height band, as the reference does.
    let n = p.nodes(&[-5.0, 99.0, 250.0]);
    assert_eq!(n[1], [1.0, 8.0, 200.0]);
}

/// A flat DEM (all heights 0), 10 columns x 8 rows.
fn flat() -> DemGrid {
    DemGrid {
        heights: vec![0.0; 80],
        ..dem()
    }
}

/// Two free nodes on the flat DEM between `start` and `goal`.
fn two_nodes(start: [f64; 3], goal: [f64; 3]) -> Spso2021Model {
    Spso2021Model::new(
        &flat(),
        start,
        goal,
        vec![],
        [100.0, 200.0],
        2,
        Encoding::Cartesian,
    )
}

#[test]
fn a_repeated_node_does_not_hide_a_turn() {
    // Start (1, 1), nodes (5, 1) twice, goal (5, 5), all 150 m up: a right-angle turn at
    // (5, 1). `MyCost.m` measures it at both copies of the node against the nearest
    // non-zero segment before and after: 90 + 90 degrees. Scoring the zero-length segment
    // as a turn of 0 would report none.
    let p = two_nodes([1.0, 1.0, 150.0], [5.0, 5.0, 150.0]);
    let nodes = p.nodes(&[5.0, 1.0, 150.0, 5.0, 1.0, 150.0]);
    let t = p.terms(&nodes);
    assert!((t.j4 - 180.0).abs() < 1e-9, "{}", t.j4);
}

#[test]
fn a_repeated_node_climbs_over_the_neighbouring_segment() {
    // Start (1, 1), nodes (5, 1) at 150 m and again at 190 m, goal (9, 1) at 150 m: no turn.
    // At the first copy the climb 0 -> 40 m is measured over the next non-zero projection,
    // 4 px: atan(40 / 4) = 84.29 degrees of change. At the second, 84.29 up then 84.29 down
    // over 4 px each: 168.58. J4 = 3 atan(10) in degrees = 252.86 (not 90 + 174.29, the
    // vertical climb over a zero projection).
    let p = two_nodes([1.0, 1.0, 150.0], [9.0, 1.0, 150.0]);
    let nodes = p.nodes(&[5.0, 1.0, 150.0, 5.0, 1.0, 190.0]);
    let t = p.terms(&nodes);
    let want = 3.0 * 10.0f64.atan().to_degrees();
    assert!((t.j4 - want).abs() < 1e-9, "{} vs {want}", t.j4);
}

#[test]
fn nodes_on_the_start_stay_finite() {
    // Every projection before the first node is empty: the reference then keeps the empty
    // one (turn atan2(0, 0) = 0), and nothing is NaN.
    let p = two_nodes([1.0, 1.0, 150.0], [9.0, 1.0, 150.0]);
    let nodes = p.nodes(&[1.0, 1.0, 150.0, 1.0, 1.0, 150.0]);
    let t = p.terms(&nodes);
    assert_eq!(t.j4, 0.0);
    assert!(p.cost(&[1.0, 1.0, 150.0, 1.0, 1.0, 150.0]).is_finite());
}
