//! The cost model: a weighted sum of track length, collision, radar threat, elevation and
//! constraint penalties, evaluated on the segments of the sampled path.
//!
//! `docs/cost.md` gives every formula. The one pass over the segments serves both the hot path
//! (a no-op [`ViolationSink`]) and the report of a finished plan (a [`ViolationLog`](crate::model::violations::ViolationLog)), so what
//! the optimizer minimised and what the plan reports can never disagree.

use serde::Serialize;

mod gradient;
pub use gradient::{Penalty, SampleGradient};

use crate::lanes;
use crate::model::uav::Uav;
use crate::model::violations::ViolationSink;
use crate::path::{Point, Samples};
use crate::report::{Breakdown, RawTerms, ViolationKind};
use crate::world::World;

/// Depth-like integrals (metres times metres of path) are divided by the straight-line
/// distance and by this reference depth to make them unit-free.
pub const REF_DEPTH_M: f64 = 100.0;

/// Per-path measurements gathered in the same pass.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct PathStats {
    /// 3D length, metres (eq. 1).
    pub length_m: f64,
    /// Guaranteed lower bound of the clearance above the exact terrain along every
    /// segment, metres.
    pub min_clearance_bound_m: f64,
    /// Steepest segment, degrees (eq. 6).
    pub max_pitch_deg: f64,
    /// Highest sample, metres.
    pub max_altitude_m: f64,
}

/// Weights, limits and the world: everything needed to score a sampled path.
#[derive(Debug, Clone)]
pub struct CostModel {
    /// The environment, shared by the cost models of a mission's legs.
    pub world: std::sync::Arc<World>,
    /// The vehicle's limits.
    pub uav: Uav,
    /// Term weights.
    pub weights: crate::scenario::Weights,
    /// The planning box.
    pub space: crate::scenario::Space,
    /// Straight-line start-goal distance L0, metres.
    pub straight_m: f64,
    curvature: f64,
    tan_pitch: f64,
    tan2_pitch: f64,
}

impl CostModel {
    /// A cost model for paths from `start` to `goal`.
    pub fn new(
        world: impl Into<std::sync::Arc<World>>,
        uav: Uav,
        weights: crate::scenario::Weights,
        space: crate::scenario::Space,
        start: Point,
        goal: Point,
    ) -> Self {
        let straight_m = ((goal[0] - start[0]).powi(2)
            + (goal[1] - start[1]).powi(2)
            + (goal[2] - start[2]).powi(2))
        .sqrt()
        .max(1.0);
        let world = world.into();
        let curvature = world.terrain.analytic().curvature_bound();
        let tan_pitch = uav.max_pitch_rad.tan();
        Self {
            tan_pitch,
            tan2_pitch: tan_pitch * tan_pitch,
            world,
            uav,
            weights,
            space,
            straight_m,
            curvature,
        }
    }

    /// Scores the polyline `path`, reporting each violation to `sink`.
    pub fn evaluate<S: ViolationSink>(
        &self,
        path: &[Point],
        sink: &mut S,
    ) -> (Breakdown, RawTerms, PathStats) {
        self.evaluate_in(path, &mut Scratch::default(), sink)
    }

    /// [`CostModel::evaluate`] with caller-owned buffers.
    #[inline(always)]
    pub fn evaluate_in<S: ViolationSink>(
        &self,
        path: &[Point],
        scratch: &mut Scratch,
        sink: &mut S,
    ) -> (Breakdown, RawTerms, PathStats) {
        let mut samples = std::mem::take(&mut scratch.samples);
        samples.set_points(path);
        let out = self.evaluate_samples(&samples, scratch, sink);
        scratch.samples = samples;
        out
    }

    /// [`CostModel::evaluate`] of samples already in coordinate arrays: the hot path.
    #[inline(always)]
    pub fn evaluate_samples<S: ViolationSink>(
        &self,
        path: &Samples,
        scratch: &mut Scratch,
        sink: &mut S,
    ) -> (Breakdown, RawTerms, PathStats) {
        let t = self.totals(path, scratch, sink);
        self.finish(path, t, sink)
    }

    /// The passes over the path; see `docs/cost.md` for each term.
    ///
    /// Vectorised over samples in blocks of [`BLOCK`] segments. Every sum is taken in the
    /// order of the segments, one segment after another, so the result does not depend on
    /// the vector width: what is skipped (a block no radar or cylinder can reach) would have
    /// added exact zeros.
    #[inline(always)]
    fn totals<S: ViolationSink>(
        &self,
        path: &Samples,
        scratch: &mut Scratch,
        sink: &mut S,
    ) -> Totals {
        let field = &self.world.field;
        let sp = &self.space;
        let n = path.len();
        let mut t = Totals::default();
        if n == 0 {
            return t;
        }

        let Scratch {
            agl,
            exposure,
            seg_len,
            boxes,
            exposed,
            samples: _,
        } = scratch;
        let segments = n - 1;
        let blocks = segments.div_ceil(BLOCK);
        // The path's bounding box decides which threats can matter at all, and whether the
        // per-sample space check is needed; each block's box, which of those it can meet.
        boxes.clear();
        for b in 0..blocks {
            let j0 = b * BLOCK;
            boxes.push(bounding_box(path, j0, (j0 + BLOCK).min(segments) + 1));
        }
        let (lo, hi) = if blocks == 0 {
            bounding_box(path, 0, n)
        } else {
            boxes.iter().fold(
                ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]),
                |(lo, hi), (blo, bhi)| {
                    (
                        [0, 1, 2].map(|k| lanes::min(lo[k], blo[k])),
                        [0, 1, 2].map(|k| lanes::max(hi[k], bhi[k])),
                    )
                },
            )
        };
        let inside_space = box_inside(sp, lo, hi);
        let cylinders = &self.world.cylinders;
        let cyl_reaches = |c: &crate::world::Cylinder, lo: Point, hi: Point| {
            let r = c.radius_m;
            c.center[0] + r >= lo[0]
                && c.center[0] - r <= hi[0]
                && c.center[1] + r >= lo[1]
                && c.center[1] - r <= hi[1]
                && c.top_m.is_none_or(|t| t >= lo[2])
        };
        let radars = &self.world.radars;
        let radar_reaches = |r: &crate::world::Radar, lo: Point, hi: Point| {
            r.center[0] + r.range_m >= lo[0]
                && r.center[0] - r.range_m <= hi[0]
                && r.center[1] + r.range_m >= lo[1]
                && r.center[1] - r.range_m <= hi[1]
                && r.peak() > lo[2]
        };
        let mut cyl = Shortlist::default();
        for (i, c) in cylinders.iter().enumerate() {
            if cyl_reaches(c, lo, hi) {
                cyl.push(i);
            }
        }
        let mut rad = Shortlist::default();
        for (i, r) in radars.iter().enumerate() {
            if radar_reaches(r, lo, hi) {
                rad.push(i);
            }
        }

        // Pass 1, per sample: height above the terrain, and radar exposure if any radar
        // can see the path.
        // (Every element is written before it is read: no clearing.)
        agl.resize(n, 0.0);
        field.agl_into(&path.x, &path.y, &path.z, agl);
        let any_radar = rad.len > 0 || rad.overflow;
        exposed.clear();
        exposed.resize(blocks, false);
        if any_radar {
            exposure.resize(n, 0.0);
            for (b, &(blo, bhi)) in boxes.iter().enumerate() {
                let mut near = Shortlist::default();
                let mut consider = |i: usize| {
                    if radar_reaches(&radars[i], blo, bhi) {
                        near.push(i);
                    }
                };
                match rad.slice() {
                    Some(ids) => ids.iter().for_each(|&i| consider(i as usize)),
                    None => (0..radars.len()).for_each(consider),
                }
                if near.len == 0 && !near.overflow {
                    continue;
                }
                exposed[b] = true;
                let (i0, i1) = (b * BLOCK, ((b + 1) * BLOCK).min(segments) + 1);
                let e = &mut exposure[i0..i1];
                e.fill(0.0);
                let (x, y, z) = (&path.x[i0..i1], &path.y[i0..i1], &path.z[i0..i1]);
                let mut add = |r: &crate::world::Radar| {
                    for k in 0..e.len() {
                        e[k] += r.exposure_branchless(x[k], y[k], z[k]);
                    }
                };
                match near.slice() {
                    Some(ids) => ids.iter().for_each(|&i| add(&radars[i as usize])),
                    None => radars.iter().for_each(add),
                }
            }
        }

        // Pass 2, per segment, in blocks: every term that needs only the two ends, each
        // block's terms side by side, then summed in segment order.
        seg_len.resize(segments, 0.0);
        let (mut length, mut min_clr, mut collision, mut clearance_def) =
            (0.0, f64::INFINITY, 0.0, 0.0);
        let (mut agl_excess, mut ceiling_excess, mut pitch_excess, mut elevation) =
            (0.0, 0.0, 0.0, 0.0);
        let mut threat = 0.0;
        for (b, &reached) in exposed.iter().enumerate() {
            let j0 = b * BLOCK;
            let m = (j0 + BLOCK).min(segments) - j0;
            // The block's samples; the last block is padded with copies of the path's last
            // sample, segments of length zero whose every term is an exact zero.
            fn whole(v: &[f64], j0: usize) -> Option<&[f64; B1]> {
                v.get(j0..j0 + B1)?.try_into().ok()
            }
            let bt = if let (Some(x), Some(y), Some(z), Some(g)) = (
                whole(&path.x, j0),
                whole(&path.y, j0),
                whole(&path.z, j0),
                whole(agl, j0),
            ) {
                self.block_terms(x, y, z, g)
            } else {
                let view = |v: &[f64]| -> [f64; B1] {
                    let tail = &v[j0..];
                    let mut a = [tail[tail.len() - 1]; B1];
                    a[..tail.len()].copy_from_slice(tail);
                    a
                };
                self.block_terms(&view(&path.x), &view(&path.y), &view(&path.z), &view(agl))
            };
            min_clr = lanes::min(min_clr, bt.min_clr);
            seg_len[j0..j0 + m].copy_from_slice(&bt.len[..m]);
            for k in 0..m {
                length += bt.len[k];
                elevation += bt.elev[k];
            }
            {
                for k in 0..m {
                    collision += bt.viol[0][k];
                    clearance_def += bt.viol[1][k];
                    agl_excess += bt.viol[2][k];
                    ceiling_excess += bt.viol[3][k];
                    pitch_excess += bt.viol[4][k];
                }
            }
            // A block no radar reaches has exposure 0 at each of its samples.
            if reached {
                let e = &exposure[j0..j0 + m + 1];
                if e.iter().any(|&v| v != 0.0) {
                    for k in 0..m {
                        threat += bt.len[k] * 0.5 * (e[k] + e[k + 1]);
                    }
                }
            }
        }
        t.length = length;
        t.min_clr = min_clr;
        t.collision = collision;
        t.clearance_def = clearance_def;
        t.agl_excess = agl_excess;
        t.ceiling_excess = ceiling_excess;
        t.pitch_excess = pitch_excess;
        t.elevation = elevation;
        if any_radar {
            t.threat = threat;
        }
        // Objects and the space boundary, only where the boxes say they can matter.
        if cyl.len > 0 || cyl.overflow {
            let mut along = 0.0;
            for (b, &(blo, bhi)) in boxes.iter().enumerate() {
                let j0 = b * BLOCK;
                let j1 = (j0 + BLOCK).min(segments);
                let mut near = Shortlist::default();
                if let Some(ids) = cyl.slice() {
                    for &ci in ids {
                        if cyl_reaches(&cylinders[ci as usize], blo, bhi) {
                            near.push(ci as usize);
                        }
                    }
                    if !S::DETAILED && near.len == 0 {
                        continue;
                    }
                }
                if cyl.overflow {
                    // Many cylinders near the path: only those in each segment's cells.
                    for (j, &l) in seg_len.iter().enumerate().take(j1).skip(j0) {
                        let (a, bp) = (path.point(j), path.point(j + 1));
                        self.world.cylinder_index.near(a, bp, |ci| {
                            let d = cylinders[ci].segment_penetration(a, bp);
                            if d > 0.0 {
                                t.collision += l * d;
                                sink.record(
                                    ViolationKind::CylinderCollision,
                                    j,
                                    along,
                                    a,
                                    d,
                                    Some(ci),
                                );
                            }
                        });
                        along += l;
                    }
                    continue;
                }
                // The block's depths for each cylinder near it, side by side; then summed in
                // segment order, cylinder by cylinder, as one segment after another would.
                let near = near.slice().unwrap_or_default();
                let (x, y, z) = (
                    block_view(&path.x, j0),
                    block_view(&path.y, j0),
                    block_view(&path.z, j0),
                );
                let mut depth = [[0.0f64; BLOCK]; 16];
                for (d, &ci) in depth.iter_mut().zip(near) {
                    *d = cylinder_block(&cylinders[ci as usize], &x, &y, &z);
                }
                for k in 0..j1 - j0 {
                    let (j, l) = (j0 + k, seg_len[j0 + k]);
                    for (d, &ci) in depth.iter().zip(near) {
                        let d = d[k];
                        if d > 0.0 {
                            t.collision += l * d;
                            sink.record(
                                ViolationKind::CylinderCollision,
                                j,
                                along,
                                path.point(j),
                                d,
                                Some(ci as usize),
                            );
                        }
                    }
                    along += l;
                }
            }
        }
        // Scanned obstacles, only where the path's box meets theirs.
        if let Some(g) = &self.world.obstacles {
            let (glo, ghi) = g.bounds();
            let meets = (0..3).all(|k| lo[k] <= ghi[k] && hi[k] >= glo[k]);
            if meets {
                let mut along = 0.0;
                for (j, l) in seg_len.iter().enumerate() {
                    let (a, bp) = (path.point(j), path.point(j + 1));
                    let (pen, worst) = g.segment_penetration(a, bp);
                    if pen > 0.0 {
                        t.collision += pen;
                        sink.record(ViolationKind::ObstacleCollision, j, along, a, worst, None);
                    }
                    along += l;
                }
            }
        }
        if !inside_space {
            // Block by block: a block whose box lies inside the space adds exact zeros; the
            // others get their samples' distances side by side, then the sum in order.
            for (b, &(blo, bhi)) in boxes.iter().enumerate() {
                if box_inside(sp, blo, bhi) {
                    continue;
                }
                let j0 = b * BLOCK;
                let m = (j0 + BLOCK).min(segments) - j0;
                let mut d = [0.0f64; B1];
                for (k, d) in d.iter_mut().enumerate().take(m + 1) {
                    let i = j0 + k;
                    *d = outside_distance(sp, path.x[i], path.y[i], path.z[i]);
                }
                for k in 0..m {
                    t.outside += seg_len[j0 + k] * lanes::max(d[k], d[k + 1]);
                }
            }
        }
        if S::DETAILED {
            self.record(path, agl, sink, &mut t);
        }
        t
    }

    /// The per-segment terms of one block of [`BLOCK`] segments (samples `x[k]`-`x[k + 1]`),
    /// from the same helpers as [`CostModel::segment`] (`bounds_along`, `bent_bounds`,
    /// `climb_excess`): constant trip counts and no branches, so that the compiler
    /// vectorises them.
    #[inline(always)]
    fn block_terms(
        &self,
        x: &[f64; B1],
        y: &[f64; B1],
        z: &[f64; B1],
        g: &[f64; B1],
    ) -> BlockTerms {
        if self.uav.transit.is_some() {
            self.block_terms_in::<true>(x, y, z, g)
        } else {
            self.block_terms_in::<false>(x, y, z, g)
        }
    }

    /// [`CostModel::block_terms`] with a transit's own floor (`FLOOR`), or `min_agl_m`
    /// everywhere (every other leg's hot path, as it was before transits had a floor).
    #[inline(always)]
    fn block_terms_in<const FLOOR: bool>(
        &self,
        x: &[f64; B1],
        y: &[f64; B1],
        z: &[f64; B1],
        g: &[f64; B1],
    ) -> BlockTerms {
        let min_agl = self.uav.min_agl_m;
        let max_agl = self.uav.max_agl_m.unwrap_or(f64::INFINITY);
        let ceiling = self.uav.max_alt_m;
        let mut h2s = [0.0f64; BLOCK];
        for k in 0..BLOCK {
            let (dx, dy) = (x[k + 1] - x[k], y[k + 1] - y[k]);
            h2s[k] = dx * dx + dy * dy;
        }
        // Guaranteed clearance and highest possible height above the terrain along each
        // segment (see `bounds_along`).
        let mut clr = [0.0f64; BLOCK];
        let mut high = [0.0f64; BLOCK];
        if self.world.field.has_blocks() {
            for k in 0..BLOCK {
                let (a, b) = ([x[k], y[k], z[k]], [x[k + 1], y[k + 1], z[k + 1]]);
                (clr[k], high[k]) = self.bounds_along(a, b, g[k], g[k + 1], h2s[k]);
            }
        } else {
            for k in 0..BLOCK {
                (clr[k], high[k]) = self.bent_bounds(g[k], g[k + 1], h2s[k]);
            }
        }
        let mut t = BlockTerms {
            len: [0.0; BLOCK],
            elev: [0.0; BLOCK],
            viol: [[0.0; BLOCK]; 5],
            min_clr: f64::INFINITY,
        };
        // The height floor at each sample: `min_agl_m`, or a transit's own floor; a
        // segment's is the lower of its ends'.
        let mut floor = [min_agl; B1];
        if FLOOR {
            for k in 0..B1 {
                floor[k] = self.uav.floor_at(x[k], y[k]);
            }
        }
        for k in 0..BLOCK {
            let h2 = h2s[k];
            let dz = z[k + 1] - z[k];
            let l = (h2 + dz * dz).sqrt();
            let (f, fa, fb) = if FLOOR {
                (lanes::min(floor[k], floor[k + 1]), floor[k], floor[k + 1])
            } else {
                (min_agl, min_agl, min_agl)
            };
            t.len[k] = l;
            t.viol[4][k] = self.climb_excess(dz, h2);
            t.viol[0][k] = l * lanes::pos(-clr[k]);
            t.viol[1][k] = l * lanes::pos(f - lanes::pos(clr[k]));
            t.viol[2][k] = l * lanes::pos(high[k] - max_agl);
            t.viol[3][k] = l * lanes::pos(lanes::max(z[k], z[k + 1]) - ceiling);
            t.elev[k] = l * 0.5 * (lanes::pos(g[k] - fa) + lanes::pos(g[k + 1] - fb));
        }
        // Extremes lane by lane (the same value in any order), then across the lanes.
        let mut low = [f64::INFINITY; 4];
        for k in 0..BLOCK {
            low[k % 4] = lanes::min(low[k % 4], clr[k]);
        }
        t.min_clr = lanes::min(lanes::min(low[0], low[1]), lanes::min(low[2], low[3]));
        t
    }

    /// Clearance bound and highest possible height above the terrain along `a`-`b` from
    /// the blocks' extremes under it (DEM terrain), or from the curvature bound.
    #[inline(always)]
    fn bounds_along(&self, a: Point, b: Point, agl_a: f64, agl_b: f64, h2: f64) -> (f64, f64) {
        let err = self.world.field.error_bound();
        match self.world.field.range_under(a, b) {
            None => self.bent_bounds(agl_a, agl_b, h2),
            Some((lo, hi)) => (
                lanes::min(a[2], b[2]) - hi - err,
                lanes::max(a[2], b[2]) - lo + err,
            ),
        }
    }

    /// The end-to-end quantities of one segment, shared by the hot pass and the report.
    #[inline(always)]
    fn segment(&self, a: Point, b: Point, agl_a: f64, agl_b: f64) -> Segment {
        let (dx, dy, dz) = (b[0] - a[0], b[1] - a[1], b[2] - a[2]);
        let h2 = dx * dx + dy * dy;
        let l = (h2 + dz * dz).sqrt();
        // Analytic terrain may depart from the chord between the ends by the curvature
        // bound, and the height field from the terrain by its error bound; DEM terrain stays
        // within the extremes of the blocks under the segment (docs/cost.md).
        let (clr, agl_hi) = self.bounds_along(a, b, agl_a, agl_b, h2);
        Segment {
            l,
            h2,
            dz,
            clr,
            agl_hi,
            top: lanes::max(a[2], b[2]),
            climb_excess: self.climb_excess(dz, h2),
        }
    }

    /// Eq. 6 without an arctangent: metres climbed beyond what the pitch limit allows over
    /// a segment of horizontal length `sqrt(h2)` and climb `dz` (the root only where the
    /// limit is broken), else 0.
    #[inline(always)]
    fn climb_excess(&self, dz: f64, h2: f64) -> f64 {
        if dz * dz > self.tan2_pitch * h2 {
            dz.abs() - self.tan_pitch * h2.sqrt()
        } else {
            0.0
        }
    }

    /// Clearance bound and highest possible height above the terrain along a segment of
    /// analytic terrain with end heights `agl_a`, `agl_b` above the field: the terrain may
    /// depart from the chord between the ends by the curvature bound, the field from the
    /// terrain by its error bound.
    #[inline(always)]
    fn bent_bounds(&self, agl_a: f64, agl_b: f64, h2: f64) -> (f64, f64) {
        let bend = self.curvature * h2 / 8.0 + self.world.field.error_bound();
        (
            lanes::min(agl_a, agl_b) - bend,
            lanes::max(agl_a, agl_b) + bend,
        )
    }

    /// The report pass: every violation with where and by how much, and the statistics
    /// only reports need. Reads the same [`Segment`] values as the hot pass.
    fn record<S: ViolationSink>(&self, path: &Samples, agl: &[f64], sink: &mut S, t: &mut Totals) {
        let min_agl = self.uav.min_agl_m;
        let max_agl = self.uav.max_agl_m.unwrap_or(f64::INFINITY);
        let ceiling = self.uav.max_alt_m;
        let mut along = 0.0;
        for j in 0..path.len().saturating_sub(1) {
            let (a, b) = (path.point(j), path.point(j + 1));
            let seg = self.segment(a, b, agl[j], agl[j + 1]);
            let low = if agl[j] < agl[j + 1] { a } else { b };
            if seg.clr < 0.0 {
                sink.record(
                    ViolationKind::TerrainCollision,
                    j,
                    along,
                    low,
                    -seg.clr,
                    None,
                );
            }
            let floor = if self.uav.transit.is_some() {
                lanes::min(self.uav.floor_at(a[0], a[1]), self.uav.floor_at(b[0], b[1]))
            } else {
                min_agl
            };
            if seg.clr < floor {
                let def = floor - seg.clr.max(0.0);
                sink.record(ViolationKind::Clearance, j, along, low, def, None);
            }
            if seg.agl_hi > max_agl {
                let high = if agl[j] > agl[j + 1] { a } else { b };
                sink.record(
                    ViolationKind::MaxAgl,
                    j,
                    along,
                    high,
                    seg.agl_hi - max_agl,
                    None,
                );
            }
            if seg.top > ceiling {
                let at = if a[2] > b[2] { a } else { b };
                sink.record(
                    ViolationKind::Ceiling,
                    j,
                    along,
                    at,
                    seg.top - ceiling,
                    None,
                );
            }
            let out = lanes::max(
                outside_distance(&self.space, a[0], a[1], a[2]),
                outside_distance(&self.space, b[0], b[1], b[2]),
            );
            if out > 0.0 {
                sink.record(ViolationKind::OutsideSpace, j, along, a, out, None);
            }
            let pitch = seg.dz.abs().atan2(seg.h2.sqrt());
            if seg.climb_excess > 0.0 {
                let excess = (pitch - self.uav.max_pitch_rad).to_degrees().max(0.0);
                sink.record(ViolationKind::Pitch, j, along, a, excess, None);
            }
            t.max_pitch = t.max_pitch.max(pitch);
            along += seg.l;
        }
        t.max_alt = path.z.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    }
}

/// See [`CostModel::segment`].
struct Segment {
    l: f64,
    h2: f64,
    dz: f64,
    /// Guaranteed clearance along the segment.
    clr: f64,
    /// Largest possible height above the terrain along the segment.
    agl_hi: f64,
    top: f64,
    climb_excess: f64,
}

/// Running sums of one evaluation.
struct Totals {
    length: f64,
    collision: f64,
    threat: f64,
    elevation: f64,
    clearance_def: f64,
    agl_excess: f64,
    ceiling_excess: f64,
    outside: f64,
    pitch_excess: f64,
    min_clr: f64,
    max_pitch: f64,
    max_alt: f64,
}

impl Default for Totals {
    fn default() -> Self {
        Self {
            length: 0.0,
            collision: 0.0,
            threat: 0.0,
            elevation: 0.0,
            clearance_def: 0.0,
            agl_excess: 0.0,
            ceiling_excess: 0.0,
            outside: 0.0,
            pitch_excess: 0.0,
            min_clr: f64::INFINITY,
            max_pitch: 0.0,
            max_alt: f64::NEG_INFINITY,
        }
    }
}

/// Buffers of the per-sample passes, reused across evaluations on one thread.
#[derive(Debug, Default, Clone)]
pub struct Scratch {
    agl: Vec<f64>,
    exposure: Vec<f64>,
    seg_len: Vec<f64>,
    /// Bounding box of each block of segments.
    boxes: Vec<(Point, Point)>,
    /// Whether a radar reaches each block.
    exposed: Vec<bool>,
    /// A polyline given as points, in coordinate arrays.
    samples: Samples,
}

/// Segments per block of the vectorised passes: what one bounding box culls.
pub const BLOCK: usize = 16;
/// Samples per block.
const B1: usize = BLOCK + 1;

/// See [`CostModel::block_terms`].
struct BlockTerms {
    len: [f64; BLOCK],
    elev: [f64; BLOCK],
    /// Collision, clearance deficit, height excess, ceiling excess, climb excess.
    viol: [[f64; BLOCK]; 5],
    min_clr: f64,
}

impl CostModel {
    /// Combines the sums of one evaluation into the breakdown.
    #[inline(always)]
    fn finish<S: ViolationSink>(
        &self,
        path: &Samples,
        t: Totals,
        sink: &mut S,
    ) -> (Breakdown, RawTerms, PathStats) {
        let (length, collision, threat, elevation) = (t.length, t.collision, t.threat, t.elevation);
        let (clearance_def, agl_excess, ceiling_excess, outside, pitch_excess) = (
            t.clearance_def,
            t.agl_excess,
            t.ceiling_excess,
            t.outside,
            t.pitch_excess,
        );
        let sp = &self.space;
        let z_extent = (sp.z[1] - sp.z[0]).max(1.0);
        let mut length_excess = 0.0;
        if length > self.uav.max_path_m {
            length_excess = (length - self.uav.max_path_m) / self.uav.max_path_m;
            let last = path.point(path.len().saturating_sub(1));
            sink.record(
                ViolationKind::Length,
                path.len(),
                length,
                last,
                length - self.uav.max_path_m,
                None,
            );
        }

        let l0 = self.straight_m;
        let depth_norm = l0 * REF_DEPTH_M;
        let raw_collision = collision / depth_norm;
        let violation = clearance_def / depth_norm
            + agl_excess / depth_norm
            + ceiling_excess / depth_norm
            + outside / depth_norm
            + pitch_excess / REF_DEPTH_M
            + length_excess;
        let infeasible = raw_collision > 0.0 || violation > 0.0;
        let raw = RawTerms {
            length_ratio: length / l0,
            collision: raw_collision,
            threat: threat / l0,
            elevation: elevation / (l0 * z_extent),
            violation,
            infeasible,
        };
        let w = &self.weights;
        let mut bd = Breakdown {
            total: 0.0,
            length: w.length * raw.length_ratio,
            collision: w.collision * raw.collision,
            threat: w.threat * raw.threat,
            elevation: w.elevation * raw.elevation,
            penalty: w.penalty * raw.violation + if infeasible { w.infeasible } else { 0.0 },
        };
        bd.total = bd.length + bd.collision + bd.threat + bd.elevation + bd.penalty;
        let stats = PathStats {
            length_m: length,
            min_clearance_bound_m: t.min_clr,
            max_pitch_deg: t.max_pitch.to_degrees(),
            max_altitude_m: t.max_alt,
        };
        (bd, raw, stats)
    }
}

/// Up to 16 object indices without allocating; more than that falls back to "all".
#[derive(Default)]
struct Shortlist {
    ids: [u32; 16],
    len: usize,
    overflow: bool,
}

impl Shortlist {
    #[inline]
    fn push(&mut self, i: usize) {
        if self.len < self.ids.len() {
            self.ids[self.len] = i as u32;
            self.len += 1;
        } else {
            self.overflow = true;
        }
    }

    /// The listed indices, or `None` when there were too many to list.
    #[inline]
    fn slice(&self) -> Option<&[u32]> {
        (!self.overflow).then(|| &self.ids[..self.len])
    }
}

/// Smallest box holding samples `i0..i1`.
#[inline(always)]
fn bounding_box(path: &Samples, i0: usize, i1: usize) -> (Point, Point) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for (k, v) in [&path.x, &path.y, &path.z].into_iter().enumerate() {
        // Four lanes at a time: an extreme is the same in any order.
        let v = &v[i0..i1];
        let mut low = [f64::INFINITY; 4];
        let mut high = [f64::NEG_INFINITY; 4];
        let mut chunks = v.chunks_exact(4);
        for c in &mut chunks {
            for l in 0..4 {
                low[l] = lanes::min(low[l], c[l]);
                high[l] = lanes::max(high[l], c[l]);
            }
        }
        for &c in chunks.remainder() {
            low[0] = lanes::min(low[0], c);
            high[0] = lanes::max(high[0], c);
        }
        lo[k] = lanes::min(lanes::min(low[0], low[1]), lanes::min(low[2], low[3]));
        hi[k] = lanes::max(lanes::max(high[0], high[1]), lanes::max(high[2], high[3]));
    }
    (lo, hi)
}

/// Samples `j0..j0 + B1` of one coordinate, padded past the path's end with its last value
/// (segments of length zero).
#[inline(always)]
fn block_view(v: &[f64], j0: usize) -> [f64; B1] {
    let tail = &v[j0..v.len().min(j0 + B1)];
    let mut a = [tail[tail.len() - 1]; B1];
    a[..tail.len()].copy_from_slice(tail);
    a
}

/// [`Cylinder::segment_penetration`](crate::world::Cylinder::segment_penetration) of each of
/// the block's segments `k`-`k + 1` (branch-free, so the loop vectorises).
#[inline(always)]
fn cylinder_block(
    c: &crate::world::Cylinder,
    x: &[f64; B1],
    y: &[f64; B1],
    z: &[f64; B1],
) -> [f64; BLOCK] {
    let mut out = [0.0f64; BLOCK];
    for (k, o) in out.iter_mut().enumerate() {
        *o = c.segment_penetration([x[k], y[k], z[k]], [x[k + 1], y[k + 1], z[k + 1]]);
    }
    out
}

/// Whether the box `lo`-`hi` lies inside the planning space.
#[inline(always)]
fn box_inside(sp: &crate::scenario::Space, lo: Point, hi: Point) -> bool {
    lo[0] >= sp.x[0]
        && hi[0] <= sp.x[1]
        && lo[1] >= sp.y[0]
        && hi[1] <= sp.y[1]
        && lo[2] >= sp.z[0]
        && hi[2] <= sp.z[1]
}

/// Horizontal or vertical distance of `(x, y, z)` outside the planning box, 0 inside; by
/// compare-and-select, so that loops over samples vectorise.
#[inline(always)]
fn outside_distance(sp: &crate::scenario::Space, x: f64, y: f64, z: f64) -> f64 {
    let ox = lanes::pos(lanes::max(sp.x[0] - x, x - sp.x[1]));
    let oy = lanes::pos(lanes::max(sp.y[0] - y, y - sp.y[1]));
    let oz = lanes::pos(lanes::max(sp.z[0] - z, z - sp.z[1]));
    lanes::max(lanes::max(ox, oy), oz)
}
