//! The pattern's unit tests: intervals, runs, cells, headlands, turns and following.

use super::*;
use crate::mission::coverage::flying::{detour, follow};
use crate::plane::inside;
use crate::plane::{cross, self_crossing, signed_area};
use crate::world::field::FieldSpec;

fn spec() -> FieldSpec {
    crate::world::field::fixtures::spec()
}

fn field(outer: Vec<P2>) -> Field {
    Field {
        spec: spec(),
        outer,
        holes: Vec::new(),
        cutouts: Vec::new(),
    }
}

#[test]
fn polygon_basics() {
    let sq = vec![[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]];
    assert_eq!(signed_area(&sq), 100.0);
    assert!(inside([5.0, 5.0], &sq) && !inside([15.0, 5.0], &sq));
    assert_eq!(self_crossing(&sq), None);
    let bow = vec![[0.0, 0.0], [10.0, 10.0], [10.0, 0.0], [0.0, 10.0]];
    assert!(self_crossing(&bow).is_some());
}

#[test]
fn a_row_answers_as_the_point_test() {
    // A jagged outline (every other vertex out, some on the rows), a hole, a cut-out.
    let n = 200;
    let mut f = field(
        (0..n)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / n as f64;
                let r = if k % 2 == 1 { 60.0 } else { 50.0 };
                [(100.0 + r * a.cos()).round(), (100.0 + r * a.sin()).round()]
            })
            .collect(),
    );
    f.holes.push(vec![
        [90.0, 90.0],
        [110.0, 90.0],
        [110.0, 110.0],
        [90.0, 110.0],
    ]);
    f.cutouts.push(([70.0, 100.0], 8.0));
    for j in 0..=80 {
        let y = 40.0 + 1.5 * j as f64;
        let row = f.row(y);
        for i in 0..=160 {
            let x = 38.0 + 0.77 * i as f64;
            assert_eq!(f.sprayable_on(&row, x), f.sprayable([x, y]), "({x}, {y})");
        }
    }
}

#[test]
fn a_rectangle_is_one_cell_of_evenly_spaced_swaths() {
    // 200 m along x, 95 m across: swaths heading east (90 degrees).
    let f = field(vec![[0.0, 0.0], [200.0, 0.0], [200.0, 95.0], [0.0, 95.0]]);
    let p = pattern_at(&f, 90.0, [0.0, 0.0]);
    assert_eq!(p.cells, 1);
    // ceil((95 - 10) / 9) + 1 = 11 lines, 9 m apart.
    assert_eq!(p.swaths.len(), 11);
    for w in p.swaths.windows(2) {
        assert!(((w[1].run.v - w[0].run.v).abs() - 9.0).abs() < 1e-9);
        assert_ne!(w[0].reversed, w[1].reversed, "back and forth");
    }
    // Each swath spans the field along.
    for s in &p.swaths {
        assert!((s.length() - 200.0).abs() < 1e-6, "{}", s.length());
    }
    // Auto picks the long direction: fewer turns.
    let a = pattern(&f, [0.0, 0.0]);
    assert_eq!(a.turns, 10);
    assert!((a.heading_deg - 90.0).abs() < 1e-9 || (a.heading_deg - 270.0).abs() < 1e-9);
}

#[test]
fn a_hole_or_an_obstacle_stops_the_spray_not_the_swath() {
    let mut f = field(vec![[0.0, 0.0], [300.0, 0.0], [300.0, 100.0], [0.0, 100.0]]);
    f.cutouts.push(([150.0, 50.0], 20.0));
    let p = pattern_at(&f, 90.0, [0.0, 0.0]);
    // No spray interval enters the cut-out; the lines through it spray on both sides.
    for s in &p.swaths {
        for (x, y) in s.spray_pieces() {
            for t in 0..=100 {
                let t = t as f64 / 100.0;
                let q = [x[0] + t * (y[0] - x[0]), x[1] + t * (y[1] - x[1])];
                assert!(dist(q, [150.0, 50.0]) >= 20.0 - 1e-6, "{q:?}");
            }
        }
    }
    assert_eq!(p.cells, 1, "flown around, not split");
    assert!(p.swaths.iter().any(|s| s.run.spray.len() == 2));
    // The way around: on the circle (within its chords' sagitta), never inside it.
    let around = detour([100.0, 55.0], [200.0, 55.0], &f.cutouts);
    assert_eq!(*around.last().unwrap(), [200.0, 55.0]);
    let mut prev = [100.0, 55.0];
    for q in &around {
        for k in 0..=20 {
            let t = k as f64 / 20.0;
            let m = [
                prev[0] + t * (q[0] - prev[0]),
                prev[1] + t * (q[1] - prev[1]),
            ];
            assert!(dist(m, [150.0, 50.0]) >= 20.0 * 0.996, "{m:?}");
        }
        prev = *q;
    }
    // A hole: the sprayer is off over it, the swath flies on across it.
    let mut g = field(vec![[0.0, 0.0], [300.0, 0.0], [300.0, 100.0], [0.0, 100.0]]);
    g.holes.push(vec![
        [140.0, 40.0],
        [195.0, 40.0],
        [195.0, 60.0],
        [140.0, 60.0],
    ]);
    let q = pattern_at(&g, 90.0, [0.0, 0.0]);
    assert_eq!(q.cells, 1, "a hole is crossed");
    assert!(q.swaths.iter().any(|s| s.run.spray.len() == 2));
    // A notch wider than two swaths outside the outline starts cells of their own.
    let u = field(crate::world::field::fixtures::u_outline());
    assert_eq!(pattern_at(&u, 90.0, [0.0, 0.0]).cells, 3);
}

#[test]
fn a_headland_ring_round_a_hole_is_flown_from_a_swath_that_crosses_it() {
    let mut g = field(vec![[0.0, 0.0], [300.0, 0.0], [300.0, 120.0], [0.0, 120.0]]);
    g.holes.push(vec![
        [140.0, 40.0],
        [195.0, 40.0],
        [195.0, 80.0],
        [140.0, 80.0],
    ]);
    g.spec.headland_passes = 1;
    let p = pattern_at(&g, 90.0, [0.0, 0.0]);
    // The outline's ring first; the hole's from the first swath that crosses it.
    assert_eq!((p.loops.len(), p.rings()), (1, 2));
    let (k, s) = p
        .swaths
        .iter()
        .enumerate()
        .find(|(_, s)| !s.rings.is_empty())
        .expect("a swath flies the hole's ring");
    assert!(
        p.swaths[..k].iter().all(|s| s.run.spray.len() == 1),
        "the first"
    );
    assert_eq!(s.run.spray.len(), 2, "it crosses the hole");
    assert_eq!(p.turns, p.loops.len() + p.swaths.len() - 1 + 2);
    // Flown from the line: where the gap crosses the ring, round it and back.
    let (a, b) = gaps(&s.run).next().expect("a gap");
    let at = first_crossing(a, b, &s.rings[0]).expect("crossed");
    let round = ring_from(a, b, at, &s.rings[0]);
    assert_eq!(round.first(), round.last());
    let c = round[0];
    assert!((c[1] - a[1]).abs() < 1e-6 && c[0] > a[0].min(b[0]) && c[0] < a[0].max(b[0]));
    // The pattern's length is the rings', the swaths' and the ways between them: the
    // hole's ring adds its perimeter, no way to it and back.
    let mut want = perimeter(&p.loops[0]) + perimeter(&s.rings[0]);
    want += dist(p.loops[0][0], p.swaths[0].ends().0);
    for (i, w) in p.swaths.iter().enumerate() {
        want += w.length();
        if i > 0 {
            want += dist(p.swaths[i - 1].ends().1, w.ends().0);
        }
    }
    assert!((p.length_m - want).abs() < 1e-6, "{} {want}", p.length_m);
}

#[test]
fn the_cells_of_a_u_are_swept_each_its_own_way() {
    // A U: a 400 x 60 m base and two 60 m wide arms 400 m up. One direction either
    // sweeps the arms across (many short lines) or the base across; each cell its own
    // way sweeps all three along.
    let mut u = field(vec![
        [0.0, 0.0],
        [400.0, 0.0],
        [400.0, 460.0],
        [340.0, 460.0],
        [340.0, 60.0],
        [60.0, 60.0],
        [60.0, 460.0],
        [0.0, 460.0],
    ]);
    u.spec.turn_weight_m = 30.0;
    let p = pattern(&u, [0.0, 0.0]);
    let score = |p: &Pattern| p.length_m + 30.0 * p.turns as f64;
    let single = (0..180)
        .map(|d| pattern_at(&u, d as f64, [0.0, 0.0]))
        .min_by(|a, b| score(a).total_cmp(&score(b)))
        .expect("a direction");
    assert!(
        score(&p) < score(&single) - 100.0,
        "{} against {} at {} degrees",
        score(&p),
        score(&single),
        single.heading_deg
    );
    // The arms along their length, the base along its own.
    let mut dirs: Vec<i64> = p
        .cell_headings
        .iter()
        .map(|h| (h.rem_euclid(180.0)).round() as i64)
        .collect();
    dirs.sort_unstable();
    dirs.dedup();
    assert!(dirs.len() >= 2, "{:?}", p.cell_headings);
    // The whole U covered, nothing sprayed outside it.
    let pieces: Vec<Vec<P2>> = p.spray_pieces().iter().map(|&(a, b)| vec![a, b]).collect();
    let covered = crate::mission::coverage::coverage_stats(&u, &pieces).covered;
    assert!(covered > 0.999, "{covered}");
    for (a, b) in p.spray_pieces() {
        for t in [0.0, 0.5, 1.0] {
            let q = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
            assert!(
                inside(q, &u.outer) || crate::plane::ring_distance(q, &u.outer) < u.spec.swath_m,
                "{q:?}"
            );
        }
    }
    // A rectangle is one cell: nothing to sweep its own way.
    let r = field(vec![[0.0, 0.0], [300.0, 0.0], [300.0, 100.0], [0.0, 100.0]]);
    let q = pattern(&r, [0.0, 0.0]);
    assert!(q
        .cell_headings
        .iter()
        .all(|h| (h - q.heading_deg).abs() < 1e-6));
}

#[test]
fn the_exact_cell_order_is_never_longer_than_nearest_first() {
    let u = field(crate::world::field::fixtures::u_outline());
    let from = [150.0, 250.0];
    for deg in [0.0, 30.0, 90.0, 135.0] {
        let frame = Frame::new(deg);
        let cs = cells(&runs(&u, &frame));
        let way = |sw: &[Swath]| -> f64 {
            let mut l = dist(from, sw[0].ends().0);
            for (i, s) in sw.iter().enumerate() {
                l += s.length();
                if i > 0 {
                    l += dist(sw[i - 1].ends().1, s.ends().0);
                }
            }
            l
        };
        let (exact, near) = (order_cells_shortest(&cs, from), order_cells(&cs, from));
        assert_eq!(exact.len(), cs.iter().map(Vec::len).sum::<usize>());
        assert!(
            way(&exact) <= way(&near) + 1e-9,
            "{deg}: {} > {}",
            way(&exact),
            way(&near)
        );
    }
}

#[test]
fn centre_line_ends_stop_where_the_line_crosses_the_edge() {
    // A parallelogram whose ends slant at 45 degrees to the swaths (heading east).
    let mut f = field(vec![
        [0.0, 0.0],
        [200.0, 0.0],
        [300.0, 100.0],
        [100.0, 100.0],
    ]);
    let cover = pattern_at(&f, 90.0, [0.0, 0.0]);
    f.spec.line_ends = LineEnds::Centre;
    let centre = pattern_at(&f, 90.0, [0.0, 0.0]);
    assert_eq!(cover.swaths.len(), centre.swaths.len());
    for (a, b) in cover.swaths.iter().zip(&centre.swaths) {
        let v = b.run.v;
        // The line y = v crosses the slanted ends at x = v and x = 200 + v.
        let (s, e) = (b.run.spray[0].0, b.run.spray[b.run.spray.len() - 1].1);
        let frame = Frame::new(centre.heading_deg);
        let (x0, x1) = (frame_x(&frame, s, v), frame_x(&frame, e, v));
        let (lo, hi) = (x0.min(x1), x0.max(x1));
        let y = frame_y(&frame, s, v);
        assert!(
            (lo - y).abs() < 1e-6 && (hi - 200.0 - y).abs() < 1e-6,
            "{lo} {hi} at {y}"
        );
        // Cover reaches half a swath further at each end (the strip's far corner),
        // where the strip lies wholly between the field's bottom and top.
        let extra = a.length() - b.length();
        if (5.0..=95.0).contains(&y) {
            assert!((extra - 10.0).abs() < 0.2, "{extra} at {y}");
        } else {
            assert!((-1e-9..=10.2).contains(&extra), "{extra} at {y}");
        }
    }
}

fn frame_x(frame: &Frame, u: f64, v: f64) -> f64 {
    frame.to_xy(u, v)[0]
}

fn frame_y(frame: &Frame, u: f64, v: f64) -> f64 {
    frame.to_xy(u, v)[1]
}

/// The radius of the circle through three points (infinite when they are in line).
fn circumradius(a: P2, b: P2, c: P2) -> f64 {
    let (ab, bc, ca) = (dist(a, b), dist(b, c), dist(c, a));
    let area2 = cross(a, b, c).abs();
    if area2 < 1e-12 {
        f64::INFINITY
    } else {
        ab * bc * ca / (2.0 * area2)
    }
}

#[test]
fn turns_keep_their_radius_and_join_the_swaths() {
    // Swaths heading east; the next one 10.8 m (bulb) or 40 m (U-turn) north, its start
    // 7 m short of or 12 m past this one's end.
    for (d, shift) in [
        (10.8, -7.0),
        (10.8, 12.0),
        (40.0, 0.0),
        (40.0, 5.0),
        (-25.0, 3.0),
    ] {
        let e = [100.0, 50.0];
        let s = [100.0 + shift, 50.0 + d];
        let r = 15.0;
        let pts = turn(e, [1.0, 0.0], s, r);
        let mut all = vec![[e[0] - 1.0, e[1]], e];
        all.extend(pts.iter().copied());
        all.push([s[0] - 1.0, s[1]]);
        assert_eq!(*pts.last().unwrap(), s);
        for w in all.windows(3) {
            let rad = circumradius(w[0], w[1], w[2]);
            assert!(
                rad >= r * 0.99,
                "radius {rad} at {w:?} (d {d}, shift {shift})"
            );
        }
        // Never closer to the swath's side than the turn needs: the apex beyond both ends.
        let apex = pts.iter().map(|p| p[0]).fold(f64::NEG_INFINITY, f64::max);
        assert!(apex >= e[0].max(s[0]) + r * 0.99, "{apex}");
    }
    assert_eq!(
        turn([0.0, 0.0], [1.0, 0.0], [0.0, 10.0], 0.0),
        vec![[0.0, 10.0]]
    );
}

#[test]
fn following_keeps_the_band_at_every_sample() {
    let h = |x: f64, y: f64| 20.0 * (x / 50.0).sin() + 0.1 * y;
    let pts = follow([0.0, 0.0], [400.0, 30.0], 5.0, 0.5, &h);
    let mut prev = [0.0, 0.0, h(0.0, 0.0) + 5.0];
    for p in &pts {
        for k in 0..=40 {
            let t = k as f64 / 40.0;
            let q = [
                prev[0] + t * (p[0] - prev[0]),
                prev[1] + t * (p[1] - prev[1]),
                prev[2] + t * (p[2] - prev[2]),
            ];
            let agl = q[2] - h(q[0], q[1]);
            assert!((agl - 5.0).abs() <= 0.5 + 0.01, "{agl} at {q:?}");
        }
        prev = *p;
    }
    // Far fewer points than dense samples on gentle stretches.
    assert!(pts.len() < 200, "{}", pts.len());
    let flat = follow([0.0, 0.0], [400.0, 0.0], 5.0, 0.5, &|_, _| 10.0);
    assert_eq!(flat, vec![[400.0, 0.0, 15.0]]);
}
