//! The planning problem: decision vector <-> smooth path, bounds, and evaluation.
//!
//! A decision vector holds `control_points` free 3D points `[x0, y0, z0, x1, y1, z1, ...]`
//! (pointNum in the paper). The flown path is the sampled spline through start, the control
//! points and goal.

use std::cell::RefCell;

use crate::cost::{Breakdown, CostModel, PathStats, RawTerms, Scratch, Violation, ViolationLog};
use crate::error::InvalidScenario;
use crate::optim::{Bounds, Objective};
use crate::path::{Point, Sampler};
use crate::scenario::Scenario;
use crate::uav::Uav;
use crate::world::{AnalyticTerrain, World};

/// A scenario turned into something an optimizer can minimise.
#[derive(Debug, Clone)]
pub struct Problem {
    /// The cost model (world, limits, weights).
    pub cost: CostModel,
    start: Point,
    goal: Point,
    control_points: usize,
    spacing: f64,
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
    pub fn new(scenario: &Scenario) -> Result<Self, InvalidScenario> {
        scenario.validate()?;
        let terrain =
            AnalyticTerrain::new(scenario.terrain.base_m, scenario.terrain.mountains.clone());
        let world = World::new(
            terrain,
            scenario.threats.radars.clone(),
            scenario.threats.cylinders.clone(),
            scenario.space.x,
            scenario.space.y,
            scenario.terrain.grid_m,
        );
        let uav = Uav::from_spec(&scenario.uav);
        let start = scenario.start.position;
        let goal = scenario.goal.position;
        let cost = CostModel::new(world, uav, scenario.weights, scenario.space, start, goal);
        let n = scenario.planner.control_points;
        let sp = scenario.space;
        let z_hi = sp.z[1].min(scenario.uav.max_alt_m);
        let mut lo = Vec::with_capacity(3 * n);
        let mut hi = Vec::with_capacity(3 * n);
        for _ in 0..n {
            lo.extend_from_slice(&[sp.x[0], sp.y[0], sp.z[0]]);
            hi.extend_from_slice(&[sp.x[1], sp.y[1], z_hi]);
        }
        Ok(Self {
            cost,
            start,
            goal,
            control_points: n,
            spacing: scenario.planner.sample_spacing_m,
            bounds: Bounds::new(lo, hi),
        })
    }

    /// Start, control points, goal.
    pub fn knots(&self, x: &[f64]) -> Vec<Point> {
        let mut k = Vec::with_capacity(self.control_points + 2);
        self.push_knots(x, &mut k);
        k
    }

    fn push_knots(&self, x: &[f64], k: &mut Vec<Point>) {
        k.push(self.start);
        k.extend(x.chunks_exact(3).map(|c| [c[0], c[1], c[2]]));
        k.push(self.goal);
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
        let path = self.path(x);
        let mut log = ViolationLog::default();
        let (breakdown, raw, stats) = self.cost.evaluate(&path, &mut log);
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
            control_points: x.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
            path,
        }
    }

    /// The straight start-goal line as a decision vector (control points evenly spaced on it).
    pub fn straight_line(&self) -> Vec<f64> {
        let n = self.control_points;
        let mut x = Vec::with_capacity(3 * n);
        for i in 1..=n {
            let t = i as f64 / (n + 1) as f64;
            for k in 0..3 {
                x.push(self.start[k] + t * (self.goal[k] - self.start[k]));
            }
        }
        x
    }
}

impl Objective for Problem {
    fn bounds(&self) -> &Bounds {
        &self.bounds
    }

    fn cost(&self, x: &[f64]) -> f64 {
        WORKSPACE.with(|w| {
            let w = &mut *w.borrow_mut();
            hot_cost(self, &mut w.sampler, &mut w.scratch, x)
        })
    }
}

/// The hot path: sample the spline of `x` and score it. Compiled twice, for the baseline
/// CPU and for x86-64 with AVX2 and FMA, and dispatched at run time, so one portable binary
/// uses the wider instruction set where the CPU has it. The results are bit-identical:
/// Rust never contracts `a * b + c` into a fused multiply-add on its own, so both clones
/// perform the same IEEE operations (plans from a baseline-only build and from this one were
/// compared byte for byte).
#[multiversion::multiversion(targets("x86_64+avx2+fma"))]
fn hot_cost(problem: &Problem, sampler: &mut Sampler, scratch: &mut Scratch, x: &[f64]) -> f64 {
    let mut knots: [Point; crate::scenario::MAX_CONTROL_POINTS + 2] =
        [[0.0; 3]; crate::scenario::MAX_CONTROL_POINTS + 2];
    let n = problem.control_points + 2;
    knots[0] = problem.start;
    for (k, c) in knots[1..].iter_mut().zip(x.chunks_exact(3)) {
        *k = [c[0], c[1], c[2]];
    }
    knots[n - 1] = problem.goal;
    let path = sampler.sample(&knots[..n], problem.spacing);
    problem.cost.evaluate_in(path, scratch, &mut ()).0.total
}
