//! A straight segment through the blocked voxels: the exact voxel walk, the depth integral
//! it gives the cost model, and that integral's gradient.

use super::{Key, VoxelGrid};
use crate::path::Point;

impl VoxelGrid {
    /// The straight segment `a`-`b` against the blocked voxels: the integral of the depth
    /// (metres) along the part of the segment inside them (metres x metres), and the
    /// deepest voxel crossed (metres). Exact voxel traversal, (0, 0) when it stays free.
    #[inline]
    pub fn segment_penetration(&self, a: Point, b: Point) -> (f64, f64) {
        let (mut integral, mut worst) = (0.0f64, 0.0f64);
        self.walk(a, b, |enter, exit, len, depth| {
            // A segment that only touches a blocked voxel still counts (length 0 gets
            // the smallest positive weight), so feasibility never hinges on rounding.
            integral += ((exit.t - enter.t).max(0.0) * len).max(1e-9) * depth;
            worst = worst.max(depth);
        });
        (integral, worst)
    }

    /// The integral of [`VoxelGrid::segment_penetration`] and its gradient with respect
    /// to `a` and `b`: each blocked stretch's length moves with the planes it enters and
    /// leaves by (the depth is constant inside a voxel); a stretch too short to measure
    /// (the 1e-9 floor) has none.
    pub fn segment_penetration_gradient(&self, a: Point, b: Point) -> (f64, [Point; 2]) {
        let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let (mut integral, mut g) = (0.0f64, [[0.0f64; 3]; 2]);
        self.walk(a, b, |enter, exit, len, depth| {
            let piece = (exit.t - enter.t).max(0.0) * len;
            integral += piece.max(1e-9) * depth;
            if piece <= 1e-9 {
                return;
            }
            let span = exit.t - enter.t;
            for k in 0..3 {
                // d len / d b = d / len, d len / d a = -d / len.
                let dl = span * d[k] / len;
                g[1][k] += depth * dl;
                g[0][k] -= depth * dl;
            }
            // A crossing of a plane on axis k: t = (c - a_k) / d_k.
            for (c, sign) in [(exit, 1.0), (enter, -1.0)] {
                if let Some(k) = c.axis {
                    g[0][k] += sign * depth * len * (c.t - 1.0) / d[k];
                    g[1][k] += sign * depth * len * (-c.t / d[k]);
                }
            }
        });
        (integral, g)
    }

    /// Walks the straight segment `a`-`b` through the blocked voxels' box, calling `visit`
    /// with each voxel's entry and exit along the segment (parameters in `[0, 1]`), the
    /// segment's length and the voxel's depth (metres), for each voxel of positive depth.
    #[inline]
    fn walk(&self, a: Point, b: Point, mut visit: impl FnMut(Crossing, Crossing, f64, f64)) {
        if self.is_empty() {
            return;
        }
        let (lo, hi) = self.bounds();
        // Clip the segment to the bounding box (slab method).
        let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        let (mut axis0, mut axis1) = (None, None);
        for k in 0..3 {
            if d[k].abs() < 1e-12 {
                if a[k] < lo[k] || a[k] > hi[k] {
                    return;
                }
            } else {
                let (u, w) = ((lo[k] - a[k]) / d[k], (hi[k] - a[k]) / d[k]);
                if u.min(w) > t0 {
                    axis0 = Some(k);
                }
                if u.max(w) < t1 {
                    axis1 = Some(k);
                }
                t0 = t0.max(u.min(w));
                t1 = t1.min(u.max(w));
            }
        }
        if t0 > t1 {
            return;
        }
        let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        let inv = 1.0 / self.voxel;
        // Start in the voxel holding the clipped entry point (nudged inside the box).
        let entry = [0, 1, 2].map(|k| a[k] + d[k] * t0);
        let mut key: Key = [0, 1, 2].map(|k| {
            let i = ((entry[k] - self.origin[k]) * inv).floor() as i64;
            i.clamp(self.lo[k], self.lo[k] + self.n[k] as i64 - 1)
        });
        let mut step = [0i64; 3];
        let mut t_max = [f64::INFINITY; 3];
        let mut t_delta = [f64::INFINITY; 3];
        for k in 0..3 {
            if d[k] > 1e-12 {
                step[k] = 1;
                let edge = self.origin[k] + (key[k] + 1) as f64 * self.voxel;
                t_max[k] = (edge - a[k]) / d[k];
                t_delta[k] = self.voxel / d[k];
            } else if d[k] < -1e-12 {
                step[k] = -1;
                let edge = self.origin[k] + key[k] as f64 * self.voxel;
                t_max[k] = (edge - a[k]) / d[k];
                t_delta[k] = -self.voxel / d[k];
            }
        }
        let mut enter = Crossing { t: t0, axis: axis0 };
        // At most the voxels of the box's diagonal, plus slack.
        let limit = self.n[0] + self.n[1] + self.n[2] + 3;
        for _ in 0..limit {
            let axis = if t_max[0] <= t_max[1] && t_max[0] <= t_max[2] {
                0
            } else if t_max[1] <= t_max[2] {
                1
            } else {
                2
            };
            let next = t_max[0].min(t_max[1]).min(t_max[2]).min(t1);
            let exit = if t_max[axis] < t1 {
                Crossing {
                    t: next,
                    axis: Some(axis),
                }
            } else {
                Crossing {
                    t: next,
                    axis: axis1,
                }
            };
            let depth = self.depth_at(key) as f64 * self.voxel;
            if depth > 0.0 {
                visit(enter, exit, len, depth);
            }
            if next >= t1 {
                break;
            }
            key[axis] += step[axis];
            t_max[axis] += t_delta[axis];
            enter = exit;
        }
    }
}

/// Where a segment enters or leaves a voxel: its parameter `t`, and the axis of the plane
/// it crosses there (`None`: an end of the segment).
#[derive(Debug, Clone, Copy)]
struct Crossing {
    t: f64,
    axis: Option<usize>,
}
