//! Radar detection domes (eq. 9) and keep-out cylinders.

use serde::{Deserialize, Serialize};

/// A radar detection dome, eq. 9: `z_R(x, y) = K_h (R_max^2 - (x - x_i)^2 - (y - y_i)^2)`
/// for horizontal distance below `R_max`. A point is exposed when its altitude is below the
/// dome.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Radar {
    /// `[x_i, y_i]`, metres.
    pub center: [f64; 2],
    /// `R_max`, metres.
    pub range_m: f64,
    /// `K_h`, the detection performance coefficient, 1/metre.
    pub k_h: f64,
}

impl Radar {
    /// Dome altitude at horizontal squared distance `d2` from the centre; `None` beyond range.
    #[inline]
    pub fn dome_altitude_sq(&self, d2: f64) -> Option<f64> {
        let r2 = self.range_m * self.range_m;
        (d2 < r2).then_some(self.k_h * (r2 - d2))
    }

    /// Dome altitude above (x, y), eq. 9; `None` outside the detection range.
    pub fn dome_altitude(&self, x: f64, y: f64) -> Option<f64> {
        let dx = x - self.center[0];
        let dy = y - self.center[1];
        self.dome_altitude_sq(dx * dx + dy * dy)
    }

    /// Peak altitude of the dome, `K_h R_max^2`.
    pub fn peak(&self) -> f64 {
        self.k_h * self.range_m * self.range_m
    }

    /// How deep a point is inside the dome: `(z_R - z) / peak`, in `[0, 1]` for points at
    /// or above altitude 0; 0 outside.
    #[inline(always)]
    pub fn exposure(&self, p: [f64; 3]) -> f64 {
        self.exposure_branchless(p[0], p[1], p[2])
    }
}

impl Radar {
    /// [`Radar::exposure`] of `(x, y, z)`, without branches (a select at the end) so that
    /// it vectorises in the cost model's loops.
    #[inline(always)]
    pub fn exposure_branchless(&self, x: f64, y: f64, z: f64) -> f64 {
        let dx = x - self.center[0];
        let dy = y - self.center[1];
        let r2 = self.range_m * self.range_m;
        let d2 = dx * dx + dy * dy;
        let dome = self.k_h * (r2 - d2);
        let peak = self.peak();
        let outside = z >= peak || dx.abs() >= self.range_m || dy.abs() >= self.range_m;
        if !outside && d2 < r2 && z < dome {
            (dome - z) / peak
        } else {
            0.0
        }
    }

    /// [`Radar::exposure_branchless`] and its gradient with respect to the point (0 where
    /// the exposure is 0).
    pub fn exposure_gradient(&self, x: f64, y: f64, z: f64) -> (f64, [f64; 3]) {
        let e = self.exposure_branchless(x, y, z);
        if e == 0.0 {
            return (0.0, [0.0; 3]);
        }
        let peak = self.peak();
        let (dx, dy) = (x - self.center[0], y - self.center[1]);
        // e = (k_h (r^2 - dx^2 - dy^2) - z) / peak.
        (
            e,
            [
                -2.0 * self.k_h * dx / peak,
                -2.0 * self.k_h * dy / peak,
                -1.0 / peak,
            ],
        )
    }
}

/// A vertical keep-out cylinder from the ground up to `top_m` (unbounded if `None`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Cylinder {
    /// `[x, y]` of the axis, metres.
    pub center: [f64; 2],
    /// Radius, metres.
    pub radius_m: f64,
    /// Top altitude, metres; `None` means no top.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub top_m: Option<f64>,
}

impl Cylinder {
    /// Whether a point is inside (or on) the cylinder.
    pub fn contains(&self, p: [f64; 3]) -> bool {
        let dx = p[0] - self.center[0];
        let dy = p[1] - self.center[1];
        dx * dx + dy * dy <= self.radius_m * self.radius_m && self.below_top(p[2])
    }

    /// Horizontal depth of a point inside the cylinder (radius minus distance to the
    /// axis), 0 outside or above the top.
    pub fn penetration(&self, p: [f64; 3]) -> f64 {
        if !self.below_top(p[2]) {
            return 0.0;
        }
        let dx = p[0] - self.center[0];
        let dy = p[1] - self.center[1];
        (self.radius_m - (dx * dx + dy * dy).sqrt()).max(0.0)
    }

    #[inline]
    fn below_top(&self, z: f64) -> bool {
        self.top_m.is_none_or(|t| z <= t)
    }

    /// Depth to which the straight segment `a`-`b` enters the cylinder: radius minus the
    /// horizontal distance from the axis to the part of the segment below the top; 0 when
    /// it stays outside. Exact, not sampled. Written without branches (every early exit is
    /// a select at the end), so that the cost model's loop over a block of segments
    /// vectorises it.
    #[inline(always)]
    pub fn segment_penetration(&self, a: [f64; 3], b: [f64; 3]) -> f64 {
        use crate::lanes;
        let r = self.radius_m;
        let (cx, cy) = (self.center[0], self.center[1]);
        let (has_top, top) = match self.top_m {
            Some(t) => (true, t),
            None => (false, 0.0),
        };
        // Outside the bounding box.
        let off = lanes::min(a[0], b[0]) > cx + r
            || lanes::max(a[0], b[0]) < cx - r
            || lanes::min(a[1], b[1]) > cy + r
            || lanes::max(a[1], b[1]) < cy - r;
        // The part of the segment at or below the top: parameters t0..t1.
        let dz = b[2] - a[2];
        let flat = dz.abs() < 1e-12;
        let t_top = (top - a[2]) / dz;
        let sloped = has_top && !flat;
        let rising = dz > 0.0;
        let t1 = if sloped && rising {
            lanes::min(1.0, t_top)
        } else {
            1.0
        };
        let t0 = if sloped && !rising {
            lanes::max(0.0, t_top)
        } else {
            0.0
        };
        let above = (has_top && flat && a[2] > top) || (sloped && t0 > t1);
        // The point of that part nearest the axis.
        let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
        let (fx, fy) = (cx - a[0], cy - a[1]);
        let len2 = ex * ex + ey * ey;
        // `clamp(t0, t1)` as two selects (no assertion; t0 > t1 is selected away below).
        let along = lanes::min(lanes::max((fx * ex + fy * ey) / len2, t0), t1);
        let t = if len2 > 0.0 { along } else { t0 };
        let (px, py) = (a[0] + t * ex - cx, a[1] + t * ey - cy);
        let d = lanes::pos(r - (px * px + py * py).sqrt());
        if off || above {
            0.0
        } else {
            d
        }
    }

    /// [`Cylinder::segment_penetration`] and its gradient with respect to `a` and `b`
    /// (0 where the depth is 0): minus the unit vector from the axis to the nearest point,
    /// carried to the ends, and through the top's crossing where that bounds the part below
    /// it.
    pub fn segment_penetration_gradient(&self, a: [f64; 3], b: [f64; 3]) -> (f64, [[f64; 3]; 2]) {
        let (cx, cy, r) = (self.center[0], self.center[1], self.radius_m);
        if a[0].min(b[0]) > cx + r
            || a[0].max(b[0]) < cx - r
            || a[1].min(b[1]) > cy + r
            || a[1].max(b[1]) < cy - r
        {
            return (0.0, [[0.0; 3]; 2]);
        }
        let d = self.segment_penetration(a, b);
        let zero = (d, [[0.0; 3]; 2]);
        if d <= 0.0 {
            return zero;
        }
        let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
        let (fx, fy) = (cx - a[0], cy - a[1]);
        let len2 = ex * ex + ey * ey;
        let dz = b[2] - a[2];
        // The part at or below the top, as `segment_penetration` finds it.
        let (mut t0, mut t1, mut t0_top, mut t1_top) = (0.0, 1.0, false, false);
        if let Some(top) = self.top_m {
            if dz.abs() >= 1e-12 {
                let t_top = (top - a[2]) / dz;
                if dz > 0.0 && t_top < 1.0 {
                    (t1, t1_top) = (t_top, true);
                } else if dz < 0.0 && t_top > 0.0 {
                    (t0, t0_top) = (t_top, true);
                }
            }
        }
        let proj = if len2 > 0.0 {
            (fx * ex + fy * ey) / len2
        } else {
            t0
        };
        // Which bound holds the nearest point, if one does: its parameter moves with the
        // ends' heights, t = (top - a_z) / dz.
        let (t, on_top) = if proj < t0 {
            (t0, t0_top)
        } else if proj > t1 {
            (t1, t1_top)
        } else if len2 > 0.0 {
            (proj, false)
        } else {
            (t0, t0_top)
        };
        let (px, py) = (a[0] + t * ex - cx, a[1] + t * ey - cy);
        let dist = (px * px + py * py).sqrt();
        if dist <= 0.0 {
            return zero;
        }
        let (nx, ny) = (px / dist, py / dist);
        // d = r - |p|, p = a + t (b - a): the nearest point on the line needs no dt term.
        let mut ga = [-(1.0 - t) * nx, -(1.0 - t) * ny, 0.0];
        let mut gb = [-t * nx, -t * ny, 0.0];
        if on_top {
            let dd_dt = -(nx * ex + ny * ey);
            ga[2] += dd_dt * (t - 1.0) / dz;
            gb[2] += dd_dt * (-t / dz);
        }
        (d, [ga, gb])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq9_by_hand() {
        let r = Radar {
            center: [1000.0, 2000.0],
            range_m: 500.0,
            k_h: 0.002,
        };
        // 300 m east of the centre: 0.002 * (250000 - 90000) = 320 m.
        assert!((r.dome_altitude(1300.0, 2000.0).unwrap() - 320.0).abs() < 1e-9);
        assert_eq!(r.dome_altitude(1000.0, 2600.0), None);
        assert!((r.peak() - 500.0).abs() < 1e-9);
        // Exposure: at 120 m under a 320 m dome: (320 - 120) / 500.
        assert!((r.exposure([1300.0, 2000.0, 120.0]) - 0.4).abs() < 1e-12);
        assert_eq!(r.exposure([1300.0, 2000.0, 321.0]), 0.0);
        assert_eq!(r.exposure([2000.0, 2000.0, 0.0]), 0.0);
    }

    #[test]
    fn cylinder_segments() {
        let c = Cylinder {
            center: [0.0, 0.0],
            radius_m: 10.0,
            top_m: Some(100.0),
        };
        // Passes through the axis below the top: full depth, although both ends are outside.
        assert!((c.segment_penetration([-50.0, 0.0, 10.0], [50.0, 0.0, 10.0]) - 10.0).abs() < 1e-9);
        // Passes 4 m from the axis.
        assert!((c.segment_penetration([-50.0, 4.0, 10.0], [50.0, 4.0, 10.0]) - 6.0).abs() < 1e-9);
        // Above the top.
        assert_eq!(
            c.segment_penetration([-50.0, 0.0, 101.0], [50.0, 0.0, 150.0]),
            0.0
        );
        // Climbing across the top: only the part below 100 m counts; it ends at x = 0.
        let d = c.segment_penetration([-50.0, 0.0, 50.0], [50.0, 0.0, 150.0]);
        assert!((d - 10.0).abs() < 1e-9);
        let d = c.segment_penetration([-50.0, 0.0, 75.0], [50.0, 0.0, 175.0]);
        assert!((d - 0.0).abs() < 1e-9, "{d}");
        assert!(c.contains([3.0, 3.0, 50.0]));
        assert!(!c.contains([3.0, 3.0, 150.0]));
        assert!(!c.contains([30.0, 3.0, 50.0]));
    }
}
