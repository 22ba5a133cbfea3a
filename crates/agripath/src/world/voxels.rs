//! Obstacles from a radar pre-inspection scan: detections binned into a 3D occupancy grid,
//! noise rejected, inflated for safety, and queried per path segment.
//!
//! Voxels lie on one lattice anchored at the planning space's lower corner, so detections
//! of the same object land in the same voxels whatever sensor or coordinate form reported
//! them. A voxel is *occupied* when at least `min_hits` accepted detections fall in it;
//! *blocked* voxels are the occupied ones plus every voxel whose box comes closer than
//! `inflate_m` to an occupied voxel's box. So a point in a free voxel is at least
//! `inflate_m` from every accepted detection. Segments are walked voxel by voxel (exactly,
//! not sampled); a query costs the voxels the segment crosses, whatever the number of
//! detections, and nothing for a segment outside the blocked voxels' bounding box.

use std::collections::{BTreeMap, BTreeSet, VecDeque};

use serde::Serialize;

use crate::path::Point;

mod walk;

/// One radar return in the local frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Detection {
    /// Where, metres.
    pub position: Point,
    /// Signal strength, in the sensor's units; `None` if the scan has none.
    pub strength: Option<f64>,
}

/// How detections become obstacles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridSettings {
    /// Voxel edge, metres.
    pub voxel_m: f64,
    /// Fewest accepted detections that make a voxel occupied.
    pub min_hits: u32,
    /// Detections weaker than this are dropped (when the scan has strengths).
    pub min_strength: Option<f64>,
    /// Safety margin around occupied voxels, metres.
    pub inflate_m: f64,
    /// Detections less than this above the ground are ground returns, dropped (see
    /// [`VoxelGrid::build_above`]).
    pub ground_filter_m: f64,
}

/// What a scan was turned into, for `scenario check` and the plan report.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct ScanReport {
    /// Detections read.
    pub detections: usize,
    /// Dropped for a strength below `min_strength`.
    pub rejected_weak: usize,
    /// Dropped as ground: less than `ground_filter_m` above the terrain.
    pub rejected_ground: usize,
    /// Dropped as noise: in voxels with fewer than `min_hits` detections.
    pub rejected_sparse: usize,
    /// Dropped for lying outside the planning space.
    pub rejected_outside: usize,
    /// Voxels with at least `min_hits` detections.
    pub occupied_voxels: usize,
    /// Occupied plus inflated voxels: what paths must avoid.
    pub blocked_voxels: usize,
    /// Connected groups of occupied voxels, each summarised as a cylinder.
    pub clusters: Vec<Cluster>,
}

/// A connected group of occupied voxels (26-neighbourhood) and the vertical cylinder that
/// holds it with the inflation margin: usable as a keep-out zone in mission exports.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Cluster {
    /// Occupied voxels in the group.
    pub voxels: usize,
    /// Axis of the enclosing cylinder, metres.
    pub center: [f64; 2],
    /// Radius enclosing every voxel of the group plus the inflation, metres.
    pub radius_m: f64,
    /// Top of the highest voxel plus the inflation, metres.
    pub top_m: f64,
}

/// Voxels per side of one storage block.
const BLOCK: usize = 16;

/// The blocked voxels, with each one's depth inside the obstacle (in voxels, 1 at the
/// surface), stored in sparse 16 x 16 x 16 blocks over their bounding box.
#[derive(Debug, Clone, PartialEq)]
pub struct VoxelGrid {
    origin: Point,
    voxel: f64,
    /// Lowest voxel index of the bounding box, per axis.
    lo: [i64; 3],
    /// Size of the bounding box in voxels, per axis (0 when nothing is blocked).
    n: [usize; 3],
    /// Blocks per axis.
    nb: [usize; 3],
    blocks: Vec<Option<Box<[u8]>>>,
    /// Centres of the occupied voxels (for figures and the 3D viewer).
    occupied: Vec<Point>,
    report: ScanReport,
}

type Key = [i64; 3];

/// Most voxels a scan may block, inflation included: its sets take about 250 bytes a
/// voxel while built, so this bounds a grid's memory near 500 MB.
pub const MAX_BLOCKED_VOXELS: usize = 2_000_000;

/// A scan that would block more than [`MAX_BLOCKED_VOXELS`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("the scans' {occupied} occupied voxels, inflated, block more than {limit} voxels; use larger voxels (obstacles.voxel_m), a smaller margin (obstacles.inflate_m) or filter the scans (obstacles.min_hits, min_strength)")]
pub struct TooManyVoxels {
    /// Occupied voxels before inflation.
    pub occupied: usize,
    /// The limit.
    pub limit: usize,
}

impl VoxelGrid {
    /// Bins `detections` into voxels of the lattice anchored at `space_lo`, keeps those
    /// inside the box `space_lo`-`space_hi`, rejects noise, inflates and clusters; no
    /// ground (nothing is dropped as a ground return).
    pub fn build(
        detections: &[Detection],
        settings: GridSettings,
        space_lo: Point,
        space_hi: Point,
    ) -> Result<Self, TooManyVoxels> {
        Self::build_above(detections, settings, space_lo, space_hi, &|_, _| {
            f64::NEG_INFINITY
        })
    }

    /// [`VoxelGrid::build`] over a ground whose height at `(x, y)` is `ground(x, y)`:
    /// detections less than `settings.ground_filter_m` above it (or below it) are ground
    /// returns and dropped, so that the terrain is not duplicated as obstacles.
    pub fn build_above(
        detections: &[Detection],
        settings: GridSettings,
        space_lo: Point,
        space_hi: Point,
        ground: &dyn Fn(f64, f64) -> f64,
    ) -> Result<Self, TooManyVoxels> {
        let v = settings.voxel_m;
        let key =
            |p: Point| -> Key { [0, 1, 2].map(|k| ((p[k] - space_lo[k]) / v).floor() as i64) };
        let mut report = ScanReport {
            detections: detections.len(),
            ..ScanReport::default()
        };
        let mut hits: BTreeMap<Key, u32> = BTreeMap::new();
        for d in detections {
            if settings
                .min_strength
                .is_some_and(|m| d.strength.is_some_and(|s| s < m))
            {
                report.rejected_weak += 1;
                continue;
            }
            let p = d.position;
            if settings.ground_filter_m > 0.0
                && p[2] - ground(p[0], p[1]) < settings.ground_filter_m
            {
                report.rejected_ground += 1;
                continue;
            }
            if (0..3).any(|k| !(p[k] >= space_lo[k] && p[k] <= space_hi[k])) {
                report.rejected_outside += 1;
                continue;
            }
            *hits.entry(key(p)).or_insert(0) += 1;
        }
        let mut occupied: BTreeSet<Key> = BTreeSet::new();
        for (k, &h) in &hits {
            if h >= settings.min_hits {
                occupied.insert(*k);
            } else {
                report.rejected_sparse += h as usize;
            }
        }
        report.occupied_voxels = occupied.len();

        // Inflation: every voxel whose box comes within inflate_m of an occupied box.
        let reach = (settings.inflate_m / v).ceil() as i64 + 1;
        let mut stencil = Vec::new();
        for dz in -reach..=reach {
            for dy in -reach..=reach {
                for dx in -reach..=reach {
                    let gap = |d: i64| ((d.abs() - 1).max(0) as f64) * v;
                    let dist = (gap(dx).powi(2) + gap(dy).powi(2) + gap(dz).powi(2)).sqrt();
                    if dist < settings.inflate_m || (dx, dy, dz) == (0, 0, 0) {
                        stencil.push([dx, dy, dz]);
                    }
                }
            }
        }
        let mut blocked: BTreeSet<Key> = BTreeSet::new();
        for o in &occupied {
            for s in &stencil {
                blocked.insert([o[0] + s[0], o[1] + s[1], o[2] + s[2]]);
            }
            if blocked.len() > MAX_BLOCKED_VOXELS {
                return Err(TooManyVoxels {
                    occupied: occupied.len(),
                    limit: MAX_BLOCKED_VOXELS,
                });
            }
        }
        report.blocked_voxels = blocked.len();
        report.clusters = clusters(&occupied, space_lo, v, settings.inflate_m);

        // Depth of each blocked voxel: 1 next to a free voxel, then layer by layer inwards.
        let mut depth: BTreeMap<Key, u8> = BTreeMap::new();
        let mut queue = VecDeque::new();
        const FACES: [Key; 6] = [
            [1, 0, 0],
            [-1, 0, 0],
            [0, 1, 0],
            [0, -1, 0],
            [0, 0, 1],
            [0, 0, -1],
        ];
        let add = |a: Key, b: Key| [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
        for b in &blocked {
            if FACES.iter().any(|f| !blocked.contains(&add(*b, *f))) {
                depth.insert(*b, 1);
                queue.push_back(*b);
            }
        }
        while let Some(b) = queue.pop_front() {
            let d = depth.get(&b).copied().unwrap_or(1);
            for f in &FACES {
                let nb = add(b, *f);
                if blocked.contains(&nb) && !depth.contains_key(&nb) {
                    depth.insert(nb, d.saturating_add(1));
                    queue.push_back(nb);
                }
            }
        }

        let mut lo = [i64::MAX; 3];
        let mut hi = [i64::MIN; 3];
        for b in &blocked {
            for k in 0..3 {
                lo[k] = lo[k].min(b[k]);
                hi[k] = hi[k].max(b[k]);
            }
        }
        let (n, nb) = if blocked.is_empty() {
            ([0; 3], [0; 3])
        } else {
            let n = [0, 1, 2].map(|k| (hi[k] - lo[k] + 1) as usize);
            (n, n.map(|x| x.div_ceil(BLOCK)))
        };
        let mut blocks: Vec<Option<Box<[u8]>>> = vec![None; nb[0] * nb[1] * nb[2]];
        for (b, d) in &depth {
            let local = [0, 1, 2].map(|k| (b[k] - lo[k]) as usize);
            let bi = block_index(local, nb);
            let block = blocks[bi].get_or_insert_with(|| vec![0u8; BLOCK * BLOCK * BLOCK].into());
            block[cell_index(local)] = *d;
        }
        let occupied = occupied
            .iter()
            .map(|o| [0, 1, 2].map(|k| space_lo[k] + (o[k] as f64 + 0.5) * v))
            .collect();
        Ok(Self {
            origin: space_lo,
            voxel: v,
            lo: if blocked.is_empty() { [0; 3] } else { lo },
            n,
            nb,
            blocks,
            occupied,
            report,
        })
    }

    /// What the scan was turned into.
    pub fn report(&self) -> &ScanReport {
        &self.report
    }

    /// Voxel edge, metres.
    pub fn voxel_m(&self) -> f64 {
        self.voxel
    }

    /// Whether nothing is blocked.
    pub fn is_empty(&self) -> bool {
        self.n[0] == 0
    }

    /// Lower and upper corners of the blocked voxels' bounding box, metres.
    pub fn bounds(&self) -> (Point, Point) {
        let lo = [0, 1, 2].map(|k| self.origin[k] + self.lo[k] as f64 * self.voxel);
        let hi = [0, 1, 2].map(|k| lo[k] + self.n[k] as f64 * self.voxel);
        (lo, hi)
    }

    /// Depth of the voxel at index `key` inside an obstacle, in voxels (0: free).
    #[inline(always)]
    fn depth_at(&self, key: Key) -> u8 {
        let mut local = [0usize; 3];
        for k in 0..3 {
            let d = key[k] - self.lo[k];
            if d < 0 || d as usize >= self.n[k] {
                return 0;
            }
            local[k] = d as usize;
        }
        match self.blocks.get(block_index(local, self.nb)) {
            Some(Some(b)) => b[cell_index(local)],
            _ => 0,
        }
    }

    /// Depth inside an obstacle at a point, metres (0 in a free voxel).
    pub fn depth(&self, p: Point) -> f64 {
        let key = [0, 1, 2].map(|k| ((p[k] - self.origin[k]) / self.voxel).floor() as i64);
        self.depth_at(key) as f64 * self.voxel
    }

    /// Whether a point lies in a blocked voxel.
    pub fn blocks(&self, p: Point) -> bool {
        self.depth(p) > 0.0
    }

    /// The occupied voxels' centres: where the scan saw something, before the margin.
    pub fn occupied_centres(&self) -> &[Point] {
        &self.occupied
    }

    /// The blocked voxels' centres (for figures).
    pub fn blocked_centres(&self) -> Vec<Point> {
        let mut out = Vec::new();
        for (bi, b) in self.blocks.iter().enumerate() {
            let Some(b) = b else { continue };
            let bz = bi / (self.nb[0] * self.nb[1]);
            let by = (bi / self.nb[0]) % self.nb[1];
            let bx = bi % self.nb[0];
            for (ci, &d) in b.iter().enumerate() {
                if d == 0 {
                    continue;
                }
                let (cz, cy, cx) = (ci / (BLOCK * BLOCK), (ci / BLOCK) % BLOCK, ci % BLOCK);
                let idx = [bx * BLOCK + cx, by * BLOCK + cy, bz * BLOCK + cz];
                out.push([0, 1, 2].map(|k| {
                    self.origin[k] + ((self.lo[k] + idx[k] as i64) as f64 + 0.5) * self.voxel
                }));
            }
        }
        out
    }
}

#[inline(always)]
fn block_index(local: [usize; 3], nb: [usize; 3]) -> usize {
    let b = local.map(|x| x / BLOCK);
    (b[2] * nb[1] + b[1]) * nb[0] + b[0]
}

#[inline(always)]
fn cell_index(local: [usize; 3]) -> usize {
    let c = local.map(|x| x % BLOCK);
    (c[2] * BLOCK + c[1]) * BLOCK + c[0]
}

/// Connected groups (26-neighbourhood) of occupied voxels, each summarised as the vertical
/// cylinder holding its voxels plus `inflate` metres; ordered by their lowest voxel.
fn clusters(occupied: &BTreeSet<Key>, origin: Point, v: f64, inflate: f64) -> Vec<Cluster> {
    let mut seen: BTreeSet<Key> = BTreeSet::new();
    let mut out = Vec::new();
    for start in occupied {
        if seen.contains(start) {
            continue;
        }
        let mut group = Vec::new();
        let mut stack = vec![*start];
        seen.insert(*start);
        while let Some(c) = stack.pop() {
            group.push(c);
            for dz in -1..=1 {
                for dy in -1..=1 {
                    for dx in -1..=1 {
                        let n = [c[0] + dx, c[1] + dy, c[2] + dz];
                        if occupied.contains(&n) && seen.insert(n) {
                            stack.push(n);
                        }
                    }
                }
            }
        }
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for g in &group {
            for k in 0..3 {
                let a = origin[k] + g[k] as f64 * v;
                lo[k] = lo[k].min(a);
                hi[k] = hi[k].max(a + v);
            }
        }
        let center = [(lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0];
        // The farthest voxel corner from the axis.
        let mut r: f64 = 0.0;
        for g in &group {
            for (cx, cy) in [(0.0, 0.0), (v, 0.0), (0.0, v), (v, v)] {
                let x = origin[0] + g[0] as f64 * v + cx - center[0];
                let y = origin[1] + g[1] as f64 * v + cy - center[1];
                r = r.max((x * x + y * y).sqrt());
            }
        }
        out.push(Cluster {
            voxels: group.len(),
            center,
            radius_m: r + inflate,
            top_m: hi[2] + inflate,
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings(min_hits: u32, inflate_m: f64) -> GridSettings {
        GridSettings {
            voxel_m: 2.0,
            min_hits,
            min_strength: None,
            inflate_m,
            ground_filter_m: 0.0,
        }
    }

    fn hits(p: Point, n: usize) -> Vec<Detection> {
        (0..n)
            .map(|i| Detection {
                position: [p[0] + 0.1 * i as f64, p[1], p[2]],
                strength: Some(1.0),
            })
            .collect()
    }

    #[test]
    fn threshold_inflation_and_segments() {
        let mut d = hits([11.0, 11.0, 5.0], 3);
        d.extend(hits([41.0, 41.0, 5.0], 1)); // noise: one hit
        let g =
            VoxelGrid::build(&d, settings(2, 0.0), [0.0; 3], [100.0; 3]).expect("within the limit");
        let r = g.report();
        assert_eq!(
            (r.occupied_voxels, r.blocked_voxels, r.rejected_sparse),
            (1, 1, 1)
        );
        assert!(g.blocks([11.5, 11.5, 5.5]) && !g.blocks([13.5, 11.5, 5.5]));
        assert_eq!(g.occupied_centres(), [[11.0, 11.0, 5.0]]);
        assert!(!g.blocks([41.0, 41.0, 5.0]));
        // Through the voxel [10, 12)^2 x [4, 6): 2 m inside at depth 2 m.
        let (pen, worst) = g.segment_penetration([0.0, 11.0, 5.0], [30.0, 11.0, 5.0]);
        assert!(
            (pen - 4.0).abs() < 1e-9 && (worst - 2.0).abs() < 1e-12,
            "{pen}"
        );
        // Beside it, and above it: free.
        assert_eq!(
            g.segment_penetration([0.0, 12.5, 5.0], [30.0, 12.5, 5.0]).0,
            0.0
        );
        assert_eq!(
            g.segment_penetration([11.0, 11.0, 6.5], [11.0, 11.0, 30.0])
                .0,
            0.0
        );
        // A diagonal through its corner region and a segment ending inside.
        assert!(g.segment_penetration([9.0, 9.0, 3.0], [13.0, 13.0, 7.0]).0 > 0.0);
        assert!(g.segment_penetration([11.0, 0.0, 5.0], [11.0, 11.0, 5.0]).0 > 0.0);
        // Inflated by 3 m: voxels whose boxes come closer than 3 m to [10, 12)^2 x [4, 6).
        let g =
            VoxelGrid::build(&d, settings(2, 3.0), [0.0; 3], [100.0; 3]).expect("within the limit");
        assert!(g.blocks([14.5, 11.0, 5.0]) && g.blocks([7.0, 11.0, 5.0]));
        assert!(!g.blocks([16.5, 11.0, 5.0]) && !g.blocks([5.5, 11.0, 5.0]));
        // Depth grows inwards: the occupied voxel is 3 voxels deep (6 m).
        assert!((g.depth([11.0, 11.0, 5.0]) - 6.0).abs() < 1e-12);
        assert!((g.depth([7.0, 11.0, 5.0]) - 2.0).abs() < 1e-12);
        assert_eq!(g.report().clusters.len(), 1);
        let c = &g.report().clusters[0];
        assert!(
            (c.center[0] - 11.0).abs() < 1e-12 && (c.radius_m - (2f64.sqrt() + 3.0)).abs() < 1e-9
        );
    }

    #[test]
    fn weak_and_outside_detections_are_dropped() {
        let mut d = hits([11.0, 11.0, 5.0], 3);
        d.push(Detection {
            position: [11.0, 11.0, 5.0],
            strength: Some(0.01),
        });
        d.push(Detection {
            position: [500.0, 11.0, 5.0],
            strength: None,
        });
        let s = GridSettings {
            min_strength: Some(0.5),
            ..settings(1, 0.0)
        };
        let g = VoxelGrid::build(&d, s, [0.0; 3], [100.0; 3]).expect("within the limit");
        let r = g.report();
        assert_eq!(
            (r.rejected_weak, r.rejected_outside, r.occupied_voxels),
            (1, 1, 1)
        );
    }

    #[test]
    fn ground_returns_are_dropped_above_a_sloping_ground() {
        // Ground rising 0.1 m per metre east; returns 0-1.9 m above it are ground, the
        // mast standing on it from 2 m up is not.
        let ground = |x: f64, _y: f64| 10.0 + 0.1 * x;
        let mut d = Vec::new();
        for i in 0..50 {
            let x = 2.0 * i as f64;
            d.extend(hits([x, 31.0, ground(x, 31.0) + 0.038 * i as f64], 3));
        }
        d.extend(hits([60.5, 61.0, ground(60.5, 61.0) - 0.5], 3)); // below the model
        d.extend(hits([51.0, 51.0, ground(51.0, 51.0) + 2.5], 3)); // the mast's foot
        let s = GridSettings {
            ground_filter_m: 2.0,
            ..settings(2, 0.0)
        };
        let g =
            VoxelGrid::build_above(&d, s, [0.0; 3], [100.0; 3], &ground).expect("within the limit");
        let r = g.report();
        assert_eq!((r.rejected_ground, r.occupied_voxels), (153, 1), "{r:?}");
        assert!(g.blocks([51.0, 51.0, ground(51.0, 51.0) + 2.5]));
        // Off, or over no ground: every return counts.
        let off = GridSettings {
            ground_filter_m: 0.0,
            ..s
        };
        let kept = VoxelGrid::build_above(&d, off, [0.0; 3], [100.0; 3], &ground)
            .expect("within the limit");
        assert_eq!(kept.report().rejected_ground, 0);
        assert_eq!(
            VoxelGrid::build(&d, s, [0.0; 3], [100.0; 3])
                .expect("within the limit")
                .report()
                .rejected_ground,
            0
        );
    }

    #[test]
    fn traversal_matches_dense_sampling() {
        // A ring of occupied voxels; random segments: the exact walk finds an obstacle
        // exactly when dense sampling along the segment does (away from grazing contacts).
        let mut d = Vec::new();
        for i in 0..40 {
            let a = i as f64 * std::f64::consts::TAU / 40.0;
            d.extend(hits(
                [50.0 + 20.0 * a.cos(), 50.0 + 20.0 * a.sin(), 10.0],
                2,
            ));
        }
        let g =
            VoxelGrid::build(&d, settings(2, 1.0), [0.0; 3], [100.0; 3]).expect("within the limit");
        let mut state: u64 = 7;
        let mut rnd = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state % 10_000) as f64 / 100.0
        };
        for _ in 0..3000 {
            let a = [rnd(), rnd(), rnd() * 0.3];
            let b = [rnd(), rnd(), rnd() * 0.3];
            let walked = g.segment_penetration(a, b).0 > 0.0;
            let sampled = (0..=4000).any(|i| {
                let t = i as f64 / 4000.0;
                g.blocks([0, 1, 2].map(|k| a[k] + t * (b[k] - a[k])))
            });
            if sampled {
                assert!(walked, "{a:?} {b:?}");
            }
            if walked && !sampled {
                // Only a graze shorter than the sampling step may be missed by sampling.
                assert!(g.segment_penetration(a, b).0 < 0.05 * 4.0, "{a:?} {b:?}");
            }
        }
    }
}
