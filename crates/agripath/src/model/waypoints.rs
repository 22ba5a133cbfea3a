//! From the densely sampled flown path to the few waypoints a ground station flies between
//! in straight lines, without losing what made the path feasible.
//!
//! 3D Douglas-Peucker keeps every sample farther than a tolerance from the simplified line;
//! then every straight segment between consecutive waypoints is scored by the cost model
//! exactly as a flown path is (sampled at the path spacing: clearance and height band with
//! their proven bounds, ceiling, space, cylinders, pitch), and where one breaks a rule the
//! sample of its span farthest from it becomes a waypoint too, until none does. A single
//! segment between two consecutive samples is a segment of the feasible flown path, so this
//! ends.

use crate::model::cost::{CostModel, Scratch};
use crate::path::Point;

/// How to thin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThinSpec {
    /// Largest distance of a dropped sample from the waypoint line, metres.
    pub tolerance_m: f64,
    /// Most waypoints allowed, start and goal included.
    pub max_waypoints: usize,
}

impl Default for ThinSpec {
    fn default() -> Self {
        Self {
            tolerance_m: 5.0,
            max_waypoints: 500,
        }
    }
}

/// Why a path could not be thinned.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ThinError {
    /// The path itself breaks a rule between two consecutive samples.
    #[error(
        "the path is not feasible between samples {0} and {1}; only feasible plans are exported"
    )]
    Infeasible(usize, usize),
    /// More waypoints are needed than allowed.
    #[error("the path needs {needed} waypoints to stay feasible, more than the maximum of {max}")]
    TooMany {
        /// Waypoints needed.
        needed: usize,
        /// The limit.
        max: usize,
    },
}

/// The waypoints, and how many were added to keep segments feasible.
#[derive(Debug, Clone, PartialEq)]
pub struct Thinned {
    /// Indices into the path of the kept samples, in order, first and last included.
    pub indices: Vec<usize>,
    /// The kept samples.
    pub points: Vec<Point>,
    /// Waypoints added by the feasibility check beyond Douglas-Peucker's.
    pub added_for_safety: usize,
}

fn point_segment_distance(p: Point, a: Point, b: Point) -> f64 {
    let ab = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let ap = [p[0] - a[0], p[1] - a[1], p[2] - a[2]];
    let len2 = ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2];
    let t = if len2 > 0.0 {
        ((ap[0] * ab[0] + ap[1] * ab[1] + ap[2] * ab[2]) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let d = [ap[0] - t * ab[0], ap[1] - t * ab[1], ap[2] - t * ab[2]];
    (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
}

/// The sample of `path[a..=b]` farthest from the chord `a`-`b`, and its distance.
fn farthest(path: &[Point], a: usize, b: usize) -> (usize, f64) {
    (a + 1..b)
        .map(|i| (i, point_segment_distance(path[i], path[a], path[b])))
        .fold((a + 1, -1.0), |best, c| if c.1 > best.1 { c } else { best })
}

/// Whether the straight segment `a`-`b` keeps every rule of `cost` when flown.
pub fn segment_ok(
    cost: &CostModel,
    a: Point,
    b: Point,
    spacing: f64,
    scratch: &mut Scratch,
) -> bool {
    let d = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + (b[2] - a[2]).powi(2)).sqrt();
    let n = ((d / spacing).ceil() as usize).max(1);
    let pts: Vec<Point> = (0..=n)
        .map(|s| {
            let t = s as f64 / n as f64;
            [
                a[0] + t * (b[0] - a[0]),
                a[1] + t * (b[1] - a[1]),
                a[2] + t * (b[2] - a[2]),
            ]
        })
        .collect();
    !cost.evaluate_in(&pts, scratch, &mut ()).1.infeasible
}

/// Thins the flown `path` (samples at most `spacing` apart) to waypoints; see the module
/// documentation.
pub fn thin(
    cost: &CostModel,
    path: &[Point],
    spacing: f64,
    spec: ThinSpec,
) -> Result<Thinned, ThinError> {
    thin_keeping(cost, path, spacing, spec, &[])
}

/// [`thin`], always keeping the samples at `pinned` indices as waypoints (a mission's
/// inspection points and returns to the start).
pub fn thin_keeping(
    cost: &CostModel,
    path: &[Point],
    spacing: f64,
    spec: ThinSpec,
    pinned: &[usize],
) -> Result<Thinned, ThinError> {
    let n = path.len();
    let mut keep = vec![false; n];
    if n == 0 {
        return Ok(Thinned {
            indices: Vec::new(),
            points: Vec::new(),
            added_for_safety: 0,
        });
    }
    keep[0] = true;
    keep[n - 1] = true;
    for &i in pinned {
        if i < n {
            keep[i] = true;
        }
    }
    let anchors: Vec<usize> = (0..n).filter(|&i| keep[i]).collect();
    let mut stack: Vec<(usize, usize)> = anchors.windows(2).map(|w| (w[0], w[1])).collect();
    while let Some((a, b)) = stack.pop() {
        if b <= a + 1 {
            continue;
        }
        let (m, d) = farthest(path, a, b);
        if d > spec.tolerance_m {
            keep[m] = true;
            stack.push((a, m));
            stack.push((m, b));
        }
    }
    let mut scratch = Scratch::default();
    let mut added = 0;
    loop {
        let idx: Vec<usize> = (0..n).filter(|&i| keep[i]).collect();
        let mut changed = false;
        for w in idx.windows(2) {
            let (a, b) = (w[0], w[1]);
            if segment_ok(cost, path[a], path[b], spacing, &mut scratch) {
                continue;
            }
            if b == a + 1 {
                return Err(ThinError::Infeasible(a, b));
            }
            keep[farthest(path, a, b).0] = true;
            added += 1;
            changed = true;
        }
        if !changed {
            break;
        }
    }
    let indices: Vec<usize> = (0..n).filter(|&i| keep[i]).collect();
    if indices.len() > spec.max_waypoints {
        return Err(ThinError::TooMany {
            needed: indices.len(),
            max: spec.max_waypoints,
        });
    }
    Ok(Thinned {
        points: indices.iter().map(|&i| path[i]).collect(),
        indices,
        added_for_safety: added,
    })
}
