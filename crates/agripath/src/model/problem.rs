//! The planning problem: decision vector <-> smooth path, bounds, and evaluation.
//!
//! A decision vector holds `control_points` free 3D points `[x0, y0, z0, x1, y1, z1, ...]`
//! (pointNum in the paper). The flown path is the sampled spline through start, the control
//! points and goal.

use std::cell::RefCell;
use std::f64::consts::FRAC_PI_4;
use std::sync::Arc;

use crate::report::{Breakdown, RawTerms, Violation};

use crate::error::InvalidScenario;
use crate::model::cost::{CostModel, PathStats, Scratch};
use crate::model::uav::Uav;
use crate::model::violations::ViolationLog;
use crate::optim::{Bounds, Objective};
use crate::path::{Point, Sampler};
use crate::scenario::Loaded;
use crate::world::World;

/// Whether `a` and `b` describe the same world (space, terrain and its elevation model,
/// threats, scanned obstacles, height-field grid and sample spacing), so that one built
/// world serves both: they may differ in UAV, endpoints, weights and optimizer settings.
pub fn same_world(a: &Loaded, b: &Loaded) -> bool {
    let ptr =
        |x: &Option<Arc<crate::world::DemGrid>>, y: &Option<Arc<crate::world::DemGrid>>| match (
            x, y,
        ) {
            (None, None) => true,
            (Some(x), Some(y)) => Arc::ptr_eq(x, y),
            _ => false,
        };
    let grids = match (&a.data.obstacles, &b.data.obstacles) {
        (None, None) => true,
        (Some(x), Some(y)) => Arc::ptr_eq(x, y),
        _ => false,
    };
    a.space == b.space
        && a.terrain == b.terrain
        && a.threats == b.threats
        && a.obstacles == b.obstacles
        && a.planner.sample_spacing_m.to_bits() == b.planner.sample_spacing_m.to_bits()
        && ptr(&a.data.dem, &b.data.dem)
        && grids
}

mod gradient;
pub use gradient::Gradient;

/// How a decision vector describes the control points.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Encoding {
    /// `[x, y, z]` of each control point, bounded by the space (and the ceiling).
    Cartesian,
    /// SPSO's encoding (Phung and Ha 2021): each control point as `[r, elevation, azimuth]`
    /// relative to the previous point, `r` in `[0, 2 |SG| / n]`, elevation within 45 degrees
    /// of horizontal, azimuth within 45 degrees of the start-goal direction; each decoded
    /// point is clamped to the space, as the SPSO code does.
    Spherical,
}

/// How far the ends of a polyline scored by [`Problem::measure_polyline`] may lie from the
/// start and goal, metres.
pub const POLYLINE_END_TOLERANCE_M: f64 = 0.01;

/// A scenario turned into something an optimizer can minimise.
#[derive(Debug, Clone)]
pub struct Problem {
    /// The cost model (world, limits, weights), shared by the problem's encodings.
    pub cost: Arc<CostModel>,
    start: Point,
    goal: Point,
    control_points: usize,
    spacing: f64,
    encoding: Encoding,
    /// Box of the Cartesian points, for clamping decoded spherical points.
    point_lo: Point,
    point_hi: Point,
    bounds: Bounds,
}

/// A full evaluation of one decision vector, for reports.
#[derive(Debug, Clone)]
pub struct Evaluation {
    /// Weighted terms.
    pub breakdown: Breakdown,
    /// Unweighted terms.
    pub raw: RawTerms,
    /// Length, clearance bound, pitch, altitude.
    pub stats: PathStats,
    /// Smallest clearance above the exact terrain (eq. 8) over the samples, metres.
    pub min_clearance_m: f64,
    /// Largest height above the exact terrain over the samples, metres.
    pub max_agl_m: f64,
    /// Every broken rule.
    pub violations: Vec<Violation>,
    /// The control points.
    pub control_points: Vec<Point>,
    /// The sampled flown path, start first, goal last.
    pub path: Vec<Point>,
}

/// Per-thread buffers of the hot path.
#[derive(Default)]
struct Workspace {
    sampler: Sampler,
    scratch: Scratch,
}

thread_local! {
    static WORKSPACE: RefCell<Workspace> = RefCell::new(Workspace::default());
}

impl Problem {
    /// Validates `scenario` and builds its world, height field and cost model.
    pub fn new(scenario: &Loaded) -> Result<Self, InvalidScenario> {
        Self::sharing(scenario, None)
    }

    /// [`Problem::new`], taking `world` instead of building one when given: the caller
    /// vouches that it is the world `scenario` describes (see [`same_world`]).
    pub(crate) fn sharing(
        scenario: &Loaded,
        world: Option<Arc<World>>,
    ) -> Result<Self, InvalidScenario> {
        scenario.validate()?;
        let world = match world {
            Some(w) => w,
            None => Arc::new(
                World::new(
                    scenario.terrain_model(),
                    scenario.threats.radars.clone(),
                    scenario.threats.cylinders.clone(),
                    scenario.space.x,
                    scenario.space.y,
                    scenario.terrain.grid_m,
                    scenario.planner.sample_spacing_m,
                )
                .with_obstacles(scenario.data.obstacles.clone()),
            ),
        };
        let uav = Uav::from_spec(&scenario.uav);
        let start = scenario.start.position;
        let goal = scenario.goal.position;
        let cost = CostModel::new(world, uav, scenario.weights, scenario.space, start, goal);
        let n = scenario.planner.control_points;
        let sp = scenario.space;
        let z_hi = sp.z[1].min(scenario.uav.max_alt_m);
        let point_lo = [sp.x[0], sp.y[0], sp.z[0]];
        let point_hi = [sp.x[1], sp.y[1], z_hi];
        let mut p = Self {
            cost: Arc::new(cost),
            start,
            goal,
            control_points: n,
            spacing: scenario.planner.sample_spacing_m,
            encoding: Encoding::Cartesian,
            point_lo,
            point_hi,
            bounds: Bounds::new(Vec::new(), Vec::new()),
        };
        p.bounds = p.bounds_for(Encoding::Cartesian);
        Ok(p)
    }

    /// The same world and limits between other endpoints, with the longest path
    /// `max_path_m` (a leg of a mission). The world is shared, neither copied nor rebuilt.
    pub fn with_endpoints(&self, start: Point, goal: Point, max_path_m: f64) -> Self {
        let c = &self.cost;
        let mut uav = c.uav;
        uav.max_path_m = max_path_m;
        let cost = CostModel::new(c.world.clone(), uav, c.weights, c.space, start, goal);
        let mut p = Self {
            cost: Arc::new(cost),
            start,
            goal,
            ..self.clone()
        };
        p.bounds = p.bounds_for(p.encoding);
        p
    }

    /// The same problem with a transit's own height floor: `top_agl_m` above the terrain
    /// away from its ends ([`crate::model::uav::TransitFloor`]); shares the world.
    pub fn with_transit_floor(&self, top_agl_m: f64) -> Self {
        let c = &self.cost;
        let mut uav = c.uav;
        uav.transit = Some(crate::model::uav::TransitFloor::new(
            [self.start[0], self.start[1]],
            [self.goal[0], self.goal[1]],
            top_agl_m,
            uav.max_pitch_rad,
        ));
        self.with_uav(uav)
    }

    /// The same problem with the limits `uav`; shares the world.
    pub(crate) fn with_uav(&self, uav: crate::model::uav::Uav) -> Self {
        let c = &self.cost;
        let cost = CostModel::new(
            c.world.clone(),
            uav,
            c.weights,
            c.space,
            self.start,
            self.goal,
        );
        Self {
            cost: Arc::new(cost),
            ..self.clone()
        }
    }

    /// The same problem with control points encoded as `encoding`; shares the world.
    pub fn with_encoding(&self, encoding: Encoding) -> Self {
        let mut p = self.clone();
        p.encoding = encoding;
        p.bounds = p.bounds_for(encoding);
        p
    }

    /// The same problem with `n` control points (at most
    /// [`crate::scenario::MAX_CONTROL_POINTS`]); shares the world.
    pub fn with_control_points(&self, n: usize) -> Self {
        let mut p = self.clone();
        p.control_points = n.clamp(1, crate::scenario::MAX_CONTROL_POINTS);
        p.bounds = p.bounds_for(p.encoding);
        p
    }

    /// Free control points of a decision vector.
    pub fn control_points(&self) -> usize {
        self.control_points
    }

    /// Start and goal.
    pub fn endpoints(&self) -> (Point, Point) {
        (self.start, self.goal)
    }

    /// The cost of `x` and how far its path breaks the rules
    /// ([`RawTerms::violation_degree`]).
    pub fn graded(&self, x: &[f64]) -> (f64, f64) {
        WORKSPACE.with(|w| {
            let w = &mut *w.borrow_mut();
            let (total, raw) = hot_eval(self, &mut w.sampler, &mut w.scratch, x);
            (total, raw.violation_degree())
        })
    }

    /// How decision vectors encode control points.
    pub fn encoding(&self) -> Encoding {
        self.encoding
    }

    fn bounds_for(&self, encoding: Encoding) -> Bounds {
        let n = self.control_points;
        let mut lo = Vec::with_capacity(3 * n);
        let mut hi = Vec::with_capacity(3 * n);
        match encoding {
            Encoding::Cartesian => {
                for _ in 0..n {
                    lo.extend_from_slice(&self.point_lo);
                    hi.extend_from_slice(&self.point_hi);
                }
            }
            Encoding::Spherical => {
                let (s, g) = (self.start, self.goal);
                let sg =
                    ((g[0] - s[0]).powi(2) + (g[1] - s[1]).powi(2) + (g[2] - s[2]).powi(2)).sqrt();
                let azimuth = (g[1] - s[1]).atan2(g[0] - s[0]);
                for _ in 0..n {
                    lo.extend_from_slice(&[0.0, -FRAC_PI_4, azimuth - FRAC_PI_4]);
                    hi.extend_from_slice(&[2.0 * sg / n as f64, FRAC_PI_4, azimuth + FRAC_PI_4]);
                }
            }
        }
        Bounds::new(lo, hi)
    }

    /// Writes start, the decoded control points and goal into `knots` (length
    /// `control_points + 2`).
    #[inline(always)]
    fn decode_into(&self, x: &[f64], knots: &mut [Point]) {
        let n = knots.len();
        knots[0] = self.start;
        match self.encoding {
            Encoding::Cartesian => {
                for (k, c) in knots[1..].iter_mut().zip(x.chunks_exact(3)) {
                    *k = [c[0], c[1], c[2]];
                }
            }
            Encoding::Spherical => {
                let mut prev = self.start;
                for (k, c) in knots[1..n - 1].iter_mut().zip(x.chunks_exact(3)) {
                    let (r, elev, az) = (c[0], c[1], c[2]);
                    let h = r * elev.cos();
                    let mut p = [
                        prev[0] + h * az.cos(),
                        prev[1] + h * az.sin(),
                        prev[2] + r * elev.sin(),
                    ];
                    for ((v, lo), hi) in p.iter_mut().zip(self.point_lo).zip(self.point_hi) {
                        *v = v.max(lo).min(hi);
                    }
                    *k = p;
                    prev = p;
                }
            }
        }
        knots[n - 1] = self.goal;
    }

    /// Refuses a decision vector from outside (a file, Python) that cannot be evaluated with
    /// bounded work: the wrong length, a number not finite, or control points that make a
    /// path longer than [`crate::path::MAX_PATH_SAMPLES`] samples.
    pub fn check_vector(&self, x: &[f64]) -> Result<(), String> {
        check_shape(self.bounds.dim(), x)?;
        crate::path::check_knots(&self.knots(x), self.spacing).map_err(|e| e.to_string())
    }

    /// Start, control points, goal.
    pub fn knots(&self, x: &[f64]) -> Vec<Point> {
        let mut k = vec![[0.0; 3]; self.control_points + 2];
        self.decode_into(x, &mut k);
        k
    }

    /// The sampled flown path of a decision vector.
    pub fn path(&self, x: &[f64]) -> Vec<Point> {
        Sampler::new().sample(&self.knots(x), self.spacing).to_vec()
    }

    /// Largest spacing between path samples, metres.
    pub fn sample_spacing(&self) -> f64 {
        self.spacing
    }

    /// Evaluates a decision vector fully: breakdown, exact clearance and every violation.
    pub fn evaluate_full(&self, x: &[f64]) -> Evaluation {
        let control_points = self.knots(x)[1..=self.control_points].to_vec();
        self.evaluate_path(self.path(x), control_points)
    }

    /// Evaluates a flown path (start first, goal last) fully, as [`Problem::evaluate_full`]
    /// does the path of a decision vector; `control_points` are reported as they are.
    pub fn evaluate_path(&self, path: Vec<Point>, control_points: Vec<Point>) -> Evaluation {
        let mut log = ViolationLog::default();
        let (mut breakdown, mut raw, stats) = self.cost.evaluate(&path, &mut log);
        if !breakdown.total.is_finite() {
            // Never reaches an output as NaN: the optimizers saw it as NON_FINITE_COST.
            breakdown.total = crate::optim::NON_FINITE_COST;
            raw.infeasible = true;
        }
        let terrain = &self.cost.world.terrain;
        let mut min_clearance_m = f64::INFINITY;
        let mut max_agl_m = f64::NEG_INFINITY;
        for p in &path {
            let agl = p[2] - terrain.height(p[0], p[1]);
            min_clearance_m = min_clearance_m.min(agl);
            max_agl_m = max_agl_m.max(agl);
        }
        Evaluation {
            breakdown,
            raw,
            stats,
            min_clearance_m,
            max_agl_m,
            violations: log.finish(),
            control_points,
            path,
        }
    }

    /// What the path of `x` measures: [`Problem::evaluate_full`] in the shape of a plan.
    pub fn measure(&self, x: &[f64]) -> crate::report::Measured {
        self.measured(self.evaluate_full(x))
    }

    /// What a given polyline measures under this model: the path of another planner,
    /// say, scored by every term and rule as a plan of ours would be. It must run from the
    /// start to the goal (its ends within [`POLYLINE_END_TOLERANCE_M`] of them, then taken
    /// as exactly them) and is sampled at the scenario's spacing with its corners kept;
    /// refused with the reason when an end is elsewhere, a point is not finite, or the
    /// path is too long to sample ([`crate::path::check_knots`]).
    pub fn measure_polyline(&self, polyline: &[Point]) -> Result<crate::report::Measured, String> {
        if polyline.len() < 2 {
            return Err(format!(
                "has {} point(s); a polyline runs from the start to the goal",
                polyline.len()
            ));
        }
        crate::path::check_knots(polyline, self.spacing).map_err(|e| e.to_string())?;
        let point = |p: Point| {
            format!(
                "({}, {}, {})",
                crate::fmt::num(p[0]),
                crate::fmt::num(p[1]),
                crate::fmt::num(p[2])
            )
        };
        let (first, last) = (polyline[0], polyline[polyline.len() - 1]);
        for (end, at, want) in [("starts", first, self.start), ("ends", last, self.goal)] {
            let d = crate::path::length(&[at, want]);
            if d > POLYLINE_END_TOLERANCE_M {
                return Err(format!(
                    "{end} at {}, {} m from the scenario's {} {}",
                    point(at),
                    crate::fmt::num(d),
                    if end == "starts" { "start" } else { "goal" },
                    point(want)
                ));
            }
        }
        let mut corners = polyline.to_vec();
        corners[0] = self.start;
        let n = corners.len();
        corners[n - 1] = self.goal;
        let path = crate::path::sample_polyline(&corners, self.spacing);
        Ok(self.measure_path(path, corners[1..n - 1].to_vec()))
    }

    /// What a flown path measures (see [`Problem::evaluate_path`]).
    pub fn measure_path(
        &self,
        path: Vec<Point>,
        control_points: Vec<Point>,
    ) -> crate::report::Measured {
        self.measured(self.evaluate_path(path, control_points))
    }

    fn measured(&self, e: Evaluation) -> crate::report::Measured {
        crate::report::Measured {
            feasible: !e.raw.infeasible,
            violations: e.violations,
            cost: e.breakdown,
            cost_terms: e.raw,
            length_m: e.stats.length_m,
            straight_line_m: self.cost.straight_m,
            min_clearance_m: e.min_clearance_m,
            min_clearance_bound_m: e.stats.min_clearance_bound_m,
            max_agl_m: e.max_agl_m,
            max_pitch_deg: e.stats.max_pitch_deg,
            max_altitude_m: e.stats.max_altitude_m,
            sample_spacing_m: self.spacing,
            terrain_error_bound_m: self.cost.world.field.error_bound(),
            control_points: e.control_points,
            path: e.path,
        }
    }

    /// A decision vector whose control points lie on `polyline` (start first, goal last) at
    /// even fractions of its length, as [`Problem::straight_line`] places them on the line:
    /// how a path found another way (the A* grid reference, say) seeds an optimizer. Values
    /// outside the box are left for the optimizer to clamp.
    pub fn encode_polyline(&self, polyline: &[Point]) -> Vec<f64> {
        let n = self.control_points;
        let seg = |a: &Point, b: &Point| {
            ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + (b[2] - a[2]).powi(2)).sqrt()
        };
        let points = if polyline.len() >= 2 {
            crate::path::points_along(polyline, n)
        } else {
            crate::path::points_along(&[self.start, self.goal], n)
        };
        match self.encoding {
            Encoding::Cartesian => points.concat(),
            Encoding::Spherical => {
                let mut prev = self.start;
                let mut x = Vec::with_capacity(3 * n);
                for p in points {
                    let d = [p[0] - prev[0], p[1] - prev[1], p[2] - prev[2]];
                    let h = (d[0] * d[0] + d[1] * d[1]).sqrt();
                    x.extend_from_slice(&[seg(&prev, &p), d[2].atan2(h), d[1].atan2(d[0])]);
                    prev = p;
                }
                x
            }
        }
    }

    /// The straight start-goal line as a decision vector (control points evenly spaced on it).
    pub fn straight_line(&self) -> Vec<f64> {
        let n = self.control_points;
        let (s, g) = (self.start, self.goal);
        let mut x = Vec::with_capacity(3 * n);
        match self.encoding {
            Encoding::Cartesian => {
                for i in 1..=n {
                    let t = i as f64 / (n + 1) as f64;
                    for k in 0..3 {
                        x.push(s[k] + t * (g[k] - s[k]));
                    }
                }
            }
            Encoding::Spherical => {
                let d = [g[0] - s[0], g[1] - s[1], g[2] - s[2]];
                let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                let elev = d[2].atan2((d[0] * d[0] + d[1] * d[1]).sqrt());
                for _ in 0..n {
                    x.extend_from_slice(&[len / (n + 1) as f64, elev, d[1].atan2(d[0])]);
                }
            }
        }
        x
    }
}

/// A decision vector of `dim` finite numbers, or the reason not (either model's encoding).
pub fn check_shape(dim: usize, x: &[f64]) -> Result<(), String> {
    if x.len() != dim {
        return Err(format!(
            "needs {dim} numbers (3 x planner.control_points), got {}",
            x.len()
        ));
    }
    match x.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(format!("element {i} must be a finite number, got {}", x[i])),
        None => Ok(()),
    }
}

/// The flight model's cost (its penalties included) and violation degree
/// ([`Problem::graded`]).
impl crate::optim::Constrained for Problem {
    fn bounds(&self) -> &Bounds {
        &self.bounds
    }

    fn graded(&self, x: &[f64]) -> (f64, f64) {
        Problem::graded(self, x)
    }
}

impl Objective for Problem {
    fn bounds(&self) -> &Bounds {
        &self.bounds
    }

    fn cost(&self, x: &[f64]) -> f64 {
        WORKSPACE.with(|w| {
            let w = &mut *w.borrow_mut();
            hot_eval(self, &mut w.sampler, &mut w.scratch, x).0
        })
    }
}

/// The hot path: sample the spline of `x` and score it. Each stage is compiled twice, for
/// the baseline CPU and for x86-64 with AVX2 and FMA, and dispatched at run time, so one
/// portable binary uses the wider instruction set where the CPU has it. The results are
/// bit-identical: Rust never contracts `a * b + c` into a fused multiply-add on its own, so
/// both clones perform the same IEEE operations (plans from a baseline-only build and from
/// this one were compared byte for byte).
fn hot_eval(
    problem: &Problem,
    sampler: &mut Sampler,
    scratch: &mut Scratch,
    x: &[f64],
) -> (f64, RawTerms) {
    let mut knots: [Point; crate::scenario::MAX_CONTROL_POINTS + 2] =
        [[0.0; 3]; crate::scenario::MAX_CONTROL_POINTS + 2];
    let n = problem.control_points + 2;
    problem.decode_into(x, &mut knots[..n]);
    sample_stage(sampler, &knots[..n], problem.spacing);
    let (bd, raw, _) = cost_stage(&problem.cost, sampler.samples(), scratch);
    (bd.total, raw)
}

#[multiversion::multiversion(targets("x86_64+avx2+fma"))]
#[inline(never)]
fn sample_stage(sampler: &mut Sampler, knots: &[Point], spacing: f64) {
    sampler.sample_arrays(knots, spacing);
}

#[multiversion::multiversion(targets("x86_64+avx2+fma"))]
#[inline(never)]
fn cost_stage(
    cost: &CostModel,
    samples: &crate::path::Samples,
    scratch: &mut Scratch,
) -> (Breakdown, RawTerms, crate::model::cost::PathStats) {
    cost.evaluate_samples(samples, scratch, &mut ())
}
