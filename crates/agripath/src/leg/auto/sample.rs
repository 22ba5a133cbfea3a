//! The sampling stage of `auto`: a first feasible path in milliseconds, before the lattice.
//!
//! RRT-Connect (Kuffner and LaValle, 2000) over the model's exact segment test (the same
//! [`Segments`] the lattice searches: a segment is allowed exactly when the cost model finds
//! it breaks no rule), then shortcut ([`shortcut`]): from each kept corner, on to later
//! corners while the straight segment is allowed. Two trees, one from the start and one
//! from the goal, take turns: one extends a step (at most [`STEP_FRACTION`] of the box's
//! diagonal) from its nearest node towards a uniform random point of the lattice's box,
//! then the other steps towards that new node until it reaches it (the trees are joined)
//! or is blocked. Deterministic: every draw comes from the job's seed, on one thread.
//! Bounded: at most [`MAX_NODES`] nodes and the deadline. It is a candidate like any other
//! stage's path; the lattice stays as the completeness backstop and what the fit follows.

use std::time::Instant;

use rand::{Rng as _, SeedableRng};

use crate::model::segments::Segments;
use crate::optim;
use crate::path::Point;

/// Most nodes of both trees together.
pub const MAX_NODES: usize = 4_000;
/// Longest extension, as a fraction of the box's diagonal.
pub const STEP_FRACTION: f64 = 0.05;

/// What the sampling stage found.
pub(super) struct Sampled {
    /// The path's corners (the trees' nodes), start first, goal last, if one was found.
    pub waypoints: Option<Vec<Point>>,
    /// Nodes of both trees.
    pub nodes: usize,
    /// Segments tested (the straight line, extensions and connections).
    pub segments: usize,
}

fn distance(a: Point, b: Point) -> f64 {
    crate::path::length(&[a, b])
}

/// A tree of points, each with its parent's index.
struct Tree {
    points: Vec<Point>,
    parent: Vec<usize>,
}

impl Tree {
    fn new(root: Point) -> Self {
        Tree {
            points: vec![root],
            parent: vec![usize::MAX],
        }
    }
    fn nearest(&self, q: Point) -> usize {
        let mut best = (f64::INFINITY, 0);
        for (i, p) in self.points.iter().enumerate() {
            let d = (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2);
            if d < best.0 {
                best = (d, i);
            }
        }
        best.1
    }
    /// The points from the root to node `i`.
    fn branch(&self, mut i: usize) -> Vec<Point> {
        let mut out = vec![self.points[i]];
        while self.parent[i] != usize::MAX {
            i = self.parent[i];
            out.push(self.points[i]);
        }
        out.reverse();
        out
    }
}

/// A first feasible path from `start` to `goal` through `seg` (every segment allowed), or
/// none by `deadline` or [`MAX_NODES`]; [`shortcut`] shortens it.
pub(super) fn rrt_connect(
    seg: &mut dyn Segments,
    start: Point,
    goal: Point,
    seed: u64,
    deadline: Instant,
) -> Sampled {
    let mut segments = 0usize;
    let mut allowed = |seg: &mut dyn Segments, a: Point, b: Point| {
        segments += 1;
        seg.segment(a, b).is_some()
    };
    if allowed(seg, start, goal) {
        return Sampled {
            waypoints: Some(vec![start, goal]),
            nodes: 2,
            segments: 1,
        };
    }
    let (lo, hi) = seg.frame();
    let step = STEP_FRACTION * distance(lo, hi).max(1e-9);
    let mut rng = optim::Rng::seed_from_u64(seed ^ 0x7272_7463_6f6e_6e65);
    let mut trees = [Tree::new(start), Tree::new(goal)];
    let mut found = None;
    let mut k = 0usize;
    // Grows tree `t` one step from its nearest node towards `q`: the new node's index and
    // whether it is `q` itself, or none when the step is blocked.
    let mut extend = |seg: &mut dyn Segments, tree: &mut Tree, q: Point| -> Option<(usize, bool)> {
        let near = tree.nearest(q);
        let from = tree.points[near];
        let d = distance(from, q);
        if d <= 1e-9 {
            return Some((near, true));
        }
        let reached = d <= step;
        let t = if reached { 1.0 } else { step / d };
        let new = [
            from[0] + t * (q[0] - from[0]),
            from[1] + t * (q[1] - from[1]),
            from[2] + t * (q[2] - from[2]),
        ];
        if !seg.clear(new) || !allowed(seg, from, new) {
            return None;
        }
        tree.points.push(new);
        tree.parent.push(near);
        Some((tree.points.len() - 1, reached))
    };
    while trees[0].points.len() + trees[1].points.len() < MAX_NODES {
        if k.is_multiple_of(16) && Instant::now() >= deadline {
            break;
        }
        k += 1;
        // The trees take turns: tree `a` extends towards a random point, then tree `b`
        // steps towards the new node until it reaches it or is blocked.
        let a = k % 2;
        let b = 1 - a;
        let target = [
            rng.gen_range(lo[0]..=hi[0]),
            rng.gen_range(lo[1]..=hi[1]),
            rng.gen_range(lo[2]..=hi[2]),
        ];
        let Some((new, _)) = extend(seg, &mut trees[a], target) else {
            continue;
        };
        let q = trees[a].points[new];
        let mut joined = None;
        while trees[0].points.len() + trees[1].points.len() < MAX_NODES {
            match extend(seg, &mut trees[b], q) {
                Some((i, true)) => {
                    joined = Some(i);
                    break;
                }
                Some(_) => {}
                None => break,
            }
        }
        if let Some(other) = joined {
            let mine = trees[a].branch(new);
            let mut theirs = trees[b].branch(other);
            theirs.reverse();
            // Both branches end at the same point; keep it once.
            theirs.remove(0);
            let mut path = mine;
            path.extend(theirs);
            if a == 1 {
                path.reverse();
            }
            found = Some(path);
            break;
        }
    }
    let nodes = trees[0].points.len() + trees[1].points.len();
    Sampled {
        waypoints: found,
        nodes,
        segments,
    }
}

/// `path` shortcut through `seg`: from each kept corner, on to the farthest later corner
/// in sight when scanning forward (the scan stops at the first corner out of sight, so
/// that few long segments are tested); with the number of segments tested.
pub(super) fn shortcut(seg: &mut dyn Segments, path: &[Point]) -> (Vec<Point>, usize) {
    let mut tests = 0;
    let mut kept = vec![path[0]];
    let mut i = 0;
    while i + 1 < path.len() {
        let mut best = i + 1;
        for j in i + 2..path.len() {
            tests += 1;
            if seg.segment(path[i], path[j]).is_none() {
                break;
            }
            best = j;
        }
        kept.push(path[best]);
        i = best;
    }
    (kept, tests)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A box with a wall across it at x = 50, open only for 80 <= y <= 90.
    struct Wall;

    impl Wall {
        fn crosses(a: Point, b: Point) -> bool {
            if (a[0] - 50.0) * (b[0] - 50.0) > 0.0 || a[0] == b[0] {
                return (a[0] - 50.0).abs() < 1e-12 && !(80.0..=90.0).contains(&a[1]);
            }
            let t = (50.0 - a[0]) / (b[0] - a[0]);
            let y = a[1] + t * (b[1] - a[1]);
            !(80.0..=90.0).contains(&y)
        }
    }

    impl Segments for Wall {
        fn frame(&self) -> (Point, Point) {
            ([0.0; 3], [100.0, 100.0, 10.0])
        }
        fn clear(&mut self, p: Point) -> bool {
            p[0] != 50.0 || (80.0..=90.0).contains(&p[1])
        }
        fn segment(&mut self, a: Point, b: Point) -> Option<f64> {
            (!Wall::crosses(a, b)).then(|| distance(a, b))
        }
        fn lower_bound(&self, a: Point, b: Point) -> f64 {
            distance(a, b)
        }
    }

    #[test]
    fn finds_the_gap_with_every_segment_allowed_and_the_same_path_for_a_seed() {
        let (start, goal) = ([10.0, 10.0, 5.0], [90.0, 10.0, 5.0]);
        let far = Instant::now() + std::time::Duration::from_secs(30);
        let mut found = 0;
        for seed in 0..20 {
            let s = rrt_connect(&mut Wall, start, goal, seed, far);
            let Some(w) = s.waypoints else { continue };
            found += 1;
            assert_eq!((w[0], w[w.len() - 1]), (start, goal));
            for p in w.windows(2) {
                assert!(
                    !Wall::crosses(p[0], p[1]),
                    "seed {seed}: {p:?} crosses the wall"
                );
            }
            // Through the gap: the path rises to y >= 80 somewhere.
            assert!(w.iter().any(|p| p[1] >= 80.0 - 1e-9), "seed {seed}");
            // Its shortcut keeps the ends, drops corners and still keeps every rule.
            let (short, _) = shortcut(&mut Wall, &w);
            assert_eq!((short[0], short[short.len() - 1]), (start, goal));
            assert!(
                short.len() <= w.len() && short.len() >= 3,
                "seed {seed}: {short:?}"
            );
            for p in short.windows(2) {
                assert!(
                    !Wall::crosses(p[0], p[1]),
                    "seed {seed}: {p:?} crosses the wall"
                );
            }
            let again = rrt_connect(&mut Wall, start, goal, seed, far);
            assert_eq!(again.waypoints, Some(w), "seed {seed}");
        }
        assert!(found >= 18, "{found} of 20");
        // A straight line in sight is the path at once.
        let s = rrt_connect(&mut Wall, start, [40.0, 90.0, 1.0], 1, far);
        assert_eq!(s.waypoints, Some(vec![start, [40.0, 90.0, 1.0]]));
        assert_eq!(s.segments, 1);
    }
}
