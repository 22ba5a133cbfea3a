//! The cost model: a weighted sum of track length, collision, radar threat, elevation and
//! constraint penalties, evaluated on the segments of the sampled path.
//!
//! `docs/cost.md` gives every formula. The one pass over the segments serves both the hot path
//! (a no-op [`ViolationSink`]) and the report of a finished plan (a [`ViolationLog`]), so what
//! the optimizer minimised and what the plan reports can never disagree.

use serde::Serialize;

use crate::path::Point;
use crate::uav::Uav;
use crate::world::World;

/// Depth-like integrals (metres times metres of path) are divided by the straight-line
/// distance and by this reference depth to make them unit-free.
pub const REF_DEPTH_M: f64 = 100.0;

/// Weighted cost terms; `total` is their sum.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Breakdown {
    /// Sum of the other five.
    pub total: f64,
    /// `w_length * length / straight-line distance`.
    pub length: f64,
    /// `w_collision *` terrain, cylinder and scanned-obstacle penetration integral.
    pub collision: f64,
    /// `w_threat *` radar exposure integral.
    pub threat: f64,
    /// `w_elevation *` mean height above the minimum clearance.
    pub elevation: f64,
    /// `w_penalty *` constraint-violation magnitudes `+ w_infeasible` if infeasible.
    pub penalty: f64,
}

/// The unweighted terms behind a [`Breakdown`], each unit-free.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct RawTerms {
    /// Path length over the straight start-goal distance (>= 1 for any path).
    pub length_ratio: f64,
    /// Integral of penetration depth into terrain and cylinders along the path,
    /// over (straight distance x 100 m).
    pub collision: f64,
    /// Integral of radar exposure density (0..1) along the path over the straight distance.
    pub threat: f64,
    /// Integral of the height above the minimum clearance, over (straight distance x
    /// vertical extent of the space).
    pub elevation: f64,
    /// Sum of the normalised constraint-violation magnitudes (clearance, height band,
    /// ceiling, space, pitch, length).
    pub violation: f64,
    /// Whether any hard rule is broken.
    pub infeasible: bool,
}

impl RawTerms {
    /// How far the path breaks the rules, as one number: 0 when feasible, else the
    /// collision integral plus the violation magnitudes (then > 0). The measure by which
    /// `auto`'s feasibility rules rank infeasible paths.
    pub fn violation_degree(&self) -> f64 {
        if self.infeasible {
            (self.collision + self.violation).max(f64::MIN_POSITIVE)
        } else {
            0.0
        }
    }
}

/// What kind of rule a violation breaks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ViolationKind {
    /// Below the terrain surface.
    TerrainCollision,
    /// Inside a keep-out cylinder.
    CylinderCollision,
    /// Through an obstacle of the radar scan (or its safety margin).
    ObstacleCollision,
    /// Above the terrain but closer than the minimum clearance.
    Clearance,
    /// Higher above the terrain than the optional maximum.
    MaxAgl,
    /// Above the absolute ceiling.
    Ceiling,
    /// Outside the planning space.
    OutsideSpace,
    /// Steeper than the pitch limit.
    Pitch,
    /// Longer than the longest path.
    Length,
}

impl ViolationKind {
    /// Unit of the violation's amount.
    pub fn unit(self) -> &'static str {
        match self {
            ViolationKind::Pitch => "deg",
            _ => "m",
        }
    }
}

/// Receives violations as the cost pass finds them.
pub trait ViolationSink {
    /// Whether this sink wants violations and path statistics; the hot path (`()`) does not,
    /// and skips the work that only reports need.
    const DETAILED: bool = true;

    /// Segment `segment` (from sample `segment` to `segment + 1`, starting `along_m` metres
    /// into the path, at point `at`) breaks `kind` by `amount`; `object` names the cylinder.
    fn record(
        &mut self,
        kind: ViolationKind,
        segment: usize,
        along_m: f64,
        at: Point,
        amount: f64,
        object: Option<usize>,
    );
}

/// The hot path: violations are not recorded.
impl ViolationSink for () {
    const DETAILED: bool = false;
    #[inline(always)]
    fn record(&mut self, _: ViolationKind, _: usize, _: f64, _: Point, _: f64, _: Option<usize>) {}
}

/// One broken rule over a run of consecutive segments, with where it was worst.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Violation {
    /// The rule.
    pub kind: ViolationKind,
    /// Index of the cylinder, for cylinder collisions.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub object: Option<usize>,
    /// Distance along the path where the run starts, metres.
    pub from_m: f64,
    /// Distance along the path where the run ends, metres.
    pub to_m: f64,
    /// Where the violation is worst.
    pub at: Point,
    /// By how much, at its worst (metres or degrees, see `unit`).
    pub amount: f64,
    /// `m` or `deg`.
    pub unit: &'static str,
    /// Sentence for a person.
    pub message: String,
}

/// Collects violations and merges consecutive segments of the same kind into runs.
#[derive(Debug, Default)]
pub struct ViolationLog {
    runs: Vec<(Violation, usize)>,
}

impl ViolationSink for ViolationLog {
    fn record(
        &mut self,
        kind: ViolationKind,
        segment: usize,
        along_m: f64,
        at: Point,
        amount: f64,
        object: Option<usize>,
    ) {
        if let Some((v, last)) = self
            .runs
            .iter_mut()
            .rev()
            .find(|(v, _)| v.kind == kind && v.object == object)
        {
            if *last + 1 == segment || *last == segment {
                *last = segment;
                v.to_m = along_m;
                if amount > v.amount {
                    v.amount = amount;
                    v.at = at;
                }
                return;
            }
        }
        self.runs.push((
            Violation {
                kind,
                object,
                from_m: along_m,
                to_m: along_m,
                at,
                amount,
                unit: kind.unit(),
                message: String::new(),
            },
            segment,
        ));
    }
}

impl ViolationLog {
    /// The merged violations, with messages.
    pub fn finish(self) -> Vec<Violation> {
        let mut out: Vec<Violation> = self.runs.into_iter().map(|(v, _)| v).collect();
        for v in &mut out {
            let what = match v.kind {
                ViolationKind::TerrainCollision => "below the terrain by".to_string(),
                ViolationKind::CylinderCollision => format!(
                    "inside keep-out cylinder {} by",
                    v.object.unwrap_or_default()
                ),
                ViolationKind::ObstacleCollision => {
                    "inside a scanned obstacle (or its margin), depth".to_string()
                }
                ViolationKind::Clearance => "short of the minimum clearance by".to_string(),
                ViolationKind::MaxAgl => "above the maximum height above ground by".to_string(),
                ViolationKind::Ceiling => "above the ceiling by".to_string(),
                ViolationKind::OutsideSpace => "outside the planning space by".to_string(),
                ViolationKind::Pitch => "steeper than the pitch limit by".to_string(),
                ViolationKind::Length => "longer than the longest path by".to_string(),
            };
            v.message = format!(
                "{what} {:.2} {} at ({:.0}, {:.0}, {:.0}), {:.0}-{:.0} m along the path",
                v.amount, v.unit, v.at[0], v.at[1], v.at[2], v.from_m, v.to_m
            );
        }
        out
    }
}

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

    /// [`CostModel::evaluate`] with caller-owned buffers, for the hot path.
    #[inline(always)]
    pub fn evaluate_in<S: ViolationSink>(
        &self,
        path: &[Point],
        scratch: &mut Scratch,
        sink: &mut S,
    ) -> (Breakdown, RawTerms, PathStats) {
        let t = self.totals(path, scratch, sink);
        self.finish(path, t, sink)
    }

    /// The passes over the path; see `docs/cost.md` for each term.
    #[inline(always)]
    fn totals<S: ViolationSink>(
        &self,
        path: &[Point],
        scratch: &mut Scratch,
        sink: &mut S,
    ) -> Totals {
        let field = &self.world.field;
        let min_agl = self.uav.min_agl_m;
        let max_agl = self.uav.max_agl_m.unwrap_or(f64::INFINITY);
        let ceiling = self.uav.max_alt_m;
        let sp = &self.space;

        // The path's bounding box decides which threats can matter at all, and whether the
        // per-sample space check is needed.
        let (lo, hi) = bounding_box(path);
        let inside_space = lo[0] >= sp.x[0]
            && hi[0] <= sp.x[1]
            && lo[1] >= sp.y[0]
            && hi[1] <= sp.y[1]
            && lo[2] >= sp.z[0]
            && hi[2] <= sp.z[1];
        let mut cyl = Shortlist::default();
        for (i, c) in self.world.cylinders.iter().enumerate() {
            let r = c.radius_m;
            let reach = c.center[0] + r >= lo[0]
                && c.center[0] - r <= hi[0]
                && c.center[1] + r >= lo[1]
                && c.center[1] - r <= hi[1]
                && c.top_m.is_none_or(|t| t >= lo[2]);
            if reach {
                cyl.push(i);
            }
        }
        let mut rad = Shortlist::default();
        for (i, r) in self.world.radars.iter().enumerate() {
            let reach = r.center[0] + r.range_m >= lo[0]
                && r.center[0] - r.range_m <= hi[0]
                && r.center[1] + r.range_m >= lo[1]
                && r.center[1] - r.range_m <= hi[1]
                && r.peak() > lo[2];
            if reach {
                rad.push(i);
            }
        }

        {
            let Scratch {
                agl,
                exposure,
                seg_len,
            } = scratch;
            // Pass 1, per sample: height above the terrain, and radar exposure if any radar
            // can see the path. Plain loops, so that they inline into the hot path's
            // CPU-specific clone.
            agl.clear();
            agl.resize(path.len(), 0.0);
            for (a, p) in agl.iter_mut().zip(path) {
                *a = p[2] - field.height(p[0], p[1]);
            }
            let radars = &self.world.radars;
            let any_radar = rad.len > 0 || rad.overflow;
            if any_radar {
                exposure.clear();
                exposure.resize(path.len(), 0.0);
                for (e, &p) in exposure.iter_mut().zip(path) {
                    let mut sum = 0.0;
                    match rad.slice() {
                        Some(ids) => {
                            for &i in ids {
                                sum += radars[i as usize].exposure(p);
                            }
                        }
                        None => {
                            for r in radars {
                                sum += r.exposure(p);
                            }
                        }
                    }
                    *e = sum;
                }
            }

            // Pass 2, per segment, without branches: every term that needs only the two ends.
            let mut t = Totals::default();
            seg_len.clear();
            seg_len.resize(path.len().saturating_sub(1), 0.0);
            // Local accumulators: kept in registers, written back once.
            let (mut length, mut min_clr, mut collision, mut clearance_def) =
                (0.0, f64::INFINITY, 0.0, 0.0);
            let (mut agl_excess, mut ceiling_excess, mut pitch_excess, mut elevation) =
                (0.0, 0.0, 0.0, 0.0);
            for (j, (w, len)) in path.windows(2).zip(seg_len.iter_mut()).enumerate() {
                let (agl_a, agl_b) = (agl[j], agl[j + 1]);
                let seg = self.segment(w[0], w[1], agl_a, agl_b);
                *len = seg.l;
                length += seg.l;
                min_clr = min_clr.min(seg.clr);
                collision += seg.l * (-seg.clr).max(0.0);
                clearance_def += seg.l * (min_agl - seg.clr.max(0.0)).max(0.0);
                agl_excess += seg.l * (seg.agl_hi - max_agl).max(0.0);
                ceiling_excess += seg.l * (seg.top - ceiling).max(0.0);
                pitch_excess += seg.climb_excess;
                elevation +=
                    seg.l * 0.5 * ((agl_a - min_agl).max(0.0) + (agl_b - min_agl).max(0.0));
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
                let mut threat = 0.0;
                for (l, e) in seg_len.iter().zip(exposure.windows(2)) {
                    threat += l * 0.5 * (e[0] + e[1]);
                }
                t.threat = threat;
            }
            // Objects and the space boundary, only where the bounding box says they can matter.
            let cylinders = &self.world.cylinders;
            if cyl.len > 0 || cyl.overflow {
                let mut along = 0.0;
                for (j, w) in path.windows(2).enumerate() {
                    let (a, b) = (w[0], w[1]);
                    let l = seg_len[j];
                    let mut check = |ci: usize| {
                        let d = cylinders[ci].segment_penetration(a, b);
                        if d > 0.0 {
                            t.collision += l * d;
                            sink.record(ViolationKind::CylinderCollision, j, along, a, d, Some(ci));
                        }
                    };
                    match cyl.slice() {
                        Some(ids) => ids.iter().for_each(|&ci| check(ci as usize)),
                        // Many cylinders near the path: only those in the segment's cells.
                        None => self.world.cylinder_index.near(a, b, check),
                    }
                    along += l;
                }
            }
            // Scanned obstacles, only where the path's box meets theirs.
            if let Some(g) = &self.world.obstacles {
                let (glo, ghi) = g.bounds();
                let meets = (0..3).all(|k| lo[k] <= ghi[k] && hi[k] >= glo[k]);
                if meets {
                    let mut along = 0.0;
                    for (j, (w, l)) in path.windows(2).zip(seg_len.iter()).enumerate() {
                        let (pen, worst) = g.segment_penetration(w[0], w[1]);
                        if pen > 0.0 {
                            t.collision += pen;
                            sink.record(
                                ViolationKind::ObstacleCollision,
                                j,
                                along,
                                w[0],
                                worst,
                                None,
                            );
                        }
                        along += l;
                    }
                }
            }
            if !inside_space {
                for (w, l) in path.windows(2).zip(seg_len.iter()) {
                    let out = outside_distance(sp, w[0]).max(outside_distance(sp, w[1]));
                    t.outside += l * out;
                }
            }
            if S::DETAILED {
                self.record(path, agl, sink, &mut t);
            }
            t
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
        let err = self.world.field.error_bound();
        let (clr, agl_hi) = match self.world.field.range_under(a, b) {
            None => {
                let bend = self.curvature * h2 / 8.0 + err;
                (agl_a.min(agl_b) - bend, agl_a.max(agl_b) + bend)
            }
            Some((lo, hi)) => (a[2].min(b[2]) - hi - err, a[2].max(b[2]) - lo + err),
        };
        Segment {
            l,
            h2,
            dz,
            clr,
            agl_hi,
            top: a[2].max(b[2]),
            // Eq. 6 without an arctangent: metres climbed beyond what the limit allows (the
            // root only where the limit is broken).
            climb_excess: if dz * dz > self.tan2_pitch * h2 {
                dz.abs() - self.tan_pitch * h2.sqrt()
            } else {
                0.0
            },
        }
    }

    /// The report pass: every violation with where and by how much, and the statistics
    /// only reports need. Reads the same [`Segment`] values as the hot pass.
    fn record<S: ViolationSink>(&self, path: &[Point], agl: &[f64], sink: &mut S, t: &mut Totals) {
        let min_agl = self.uav.min_agl_m;
        let max_agl = self.uav.max_agl_m.unwrap_or(f64::INFINITY);
        let ceiling = self.uav.max_alt_m;
        let mut along = 0.0;
        for (j, w) in path.windows(2).enumerate() {
            let (a, b) = (w[0], w[1]);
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
            if seg.clr < min_agl {
                let def = min_agl - seg.clr.max(0.0);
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
            let out = outside_distance(&self.space, a).max(outside_distance(&self.space, b));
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
        t.max_alt = path.iter().map(|p| p[2]).fold(f64::NEG_INFINITY, f64::max);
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
}

impl CostModel {
    /// Combines the sums of one evaluation into the breakdown.
    #[inline(always)]
    fn finish<S: ViolationSink>(
        &self,
        path: &[Point],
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
        let first = path[0];
        let sp = &self.space;
        let z_extent = (sp.z[1] - sp.z[0]).max(1.0);
        let mut length_excess = 0.0;
        if length > self.uav.max_path_m {
            length_excess = (length - self.uav.max_path_m) / self.uav.max_path_m;
            let last = *path.last().unwrap_or(&first);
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

/// Smallest box holding every point.
#[inline(always)]
fn bounding_box(path: &[Point]) -> (Point, Point) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in path {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    (lo, hi)
}

/// Horizontal or vertical distance of a point outside the planning box, 0 inside.
#[inline(always)]
fn outside_distance(sp: &crate::scenario::Space, p: Point) -> f64 {
    let ox = (sp.x[0] - p[0]).max(p[0] - sp.x[1]).max(0.0);
    let oy = (sp.y[0] - p[1]).max(p[1] - sp.y[1]).max(0.0);
    let oz = (sp.z[0] - p[2]).max(p[2] - sp.z[1]).max(0.0);
    ox.max(oy).max(oz)
}
