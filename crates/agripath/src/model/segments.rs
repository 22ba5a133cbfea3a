//! What the lattice search sees of a cost model (`Segments`: the lattice's box, which
//! nodes are clear, what a straight segment costs, an admissible bound), and the flight
//! model's view (`FlightSegments`), which may waive rule groups.

use crate::model::cost::{CostModel, Scratch};
use crate::model::violations::ViolationSink;
use crate::path::Point;
use crate::report::ViolationKind;

/// What the search sees of a cost model: the lattice's box, which nodes are clear and what
/// a straight segment costs (the lattice of `auto`, [`crate::leg::lattice`]; a model of
/// one's own implements it for [`crate::leg::auto::PathModel`]).
pub trait Segments {
    /// Lowest and highest corner of the lattice.
    fn frame(&self) -> (Point, Point);
    /// Whether a lattice node may be visited at all.
    fn clear(&mut self, p: Point) -> bool;
    /// Cost of the straight segment `a`-`b`, or `None` if it breaks a rule.
    fn segment(&mut self, a: Point, b: Point) -> Option<f64>;
    /// A lower bound of the cost of any path from `a` to `b` (the A* heuristic).
    fn lower_bound(&self, a: Point, b: Point) -> f64;
}

/// Which rules a search may break (a bit per [`ViolationKind`]).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(crate) struct Waived(u16);

impl Waived {
    /// Nothing waived.
    pub const NONE: Waived = Waived(0);

    /// The rules of `kinds`.
    pub fn of(kinds: &[ViolationKind]) -> Self {
        Waived(kinds.iter().fold(0, |m, &k| m | bit(k)))
    }

    /// Whether `kind` is waived.
    pub fn contains(self, kind: ViolationKind) -> bool {
        self.0 & bit(kind) != 0
    }
}

fn bit(kind: ViolationKind) -> u16 {
    1 << (kind as u16)
}

/// The rules a segment broke.
#[derive(Default)]
struct Broken(u16);

impl ViolationSink for Broken {
    fn record(
        &mut self,
        kind: ViolationKind,
        _: usize,
        _: f64,
        _: Point,
        _: f64,
        _: Option<usize>,
    ) {
        self.0 |= bit(kind);
    }
}

/// The flight model's segments: sampled at the path spacing and scored by the cost model;
/// a segment is allowed when it breaks no rule but the `waived` ones (whose penalties it
/// still pays, so a search that may break a rule breaks it as little as it can).
pub(crate) struct FlightSegments<'a> {
    cost: &'a CostModel,
    /// The model of segments that touch these endpoints, when it is not `cost`.
    endpoints: Option<(&'a CostModel, Point, Point)>,
    spacing: f64,
    waived: Waived,
    scratch: Scratch,
    buf: Vec<Point>,
}

impl<'a> FlightSegments<'a> {
    /// Segments of `cost` sampled every `spacing` metres, breaking none of the rules but
    /// the `waived` ones.
    pub fn new(cost: &'a CostModel, spacing: f64, waived: Waived) -> Self {
        Self {
            cost,
            endpoints: None,
            spacing,
            waived,
            scratch: Scratch::default(),
            buf: Vec::new(),
        }
    }

    /// Whether a whole sampled path breaks no rule of this model (waivers aside), scored
    /// in this view's own buffers: the verdict of [`CostModel::evaluate`].
    pub fn path_feasible(&mut self, path: &[Point]) -> bool {
        let (_, raw, _) = self.cost.evaluate_in(path, &mut self.scratch, &mut ());
        !raw.infeasible
    }

    /// The same segments, except that those with an end at `start` or `goal` are scored
    /// by `relaxed` instead (a search with a safety margin that the endpoints themselves
    /// may not keep).
    pub fn relaxed_at(mut self, relaxed: &'a CostModel, start: Point, goal: Point) -> Self {
        self.endpoints = Some((relaxed, start, goal));
        self
    }
}

impl Segments for FlightSegments<'_> {
    fn frame(&self) -> (Point, Point) {
        let sp = &self.cost.space;
        let mut top = sp.z[1].min(self.cost.uav.max_alt_m);
        if self.waived.contains(ViolationKind::Ceiling) {
            top = sp.z[1];
        }
        ([sp.x[0], sp.y[0], sp.z[0]], [sp.x[1], sp.y[1], top])
    }

    fn clear(&mut self, q: Point) -> bool {
        let c = self.cost;
        let w = self.waived;
        let ground = c.world.terrain.height(q[0], q[1]);
        (q[2] - ground >= c.uav.floor_at(q[0], q[1])
            || (w.contains(ViolationKind::Clearance)
                && w.contains(ViolationKind::TerrainCollision)))
            && (q[2] <= c.uav.max_alt_m || w.contains(ViolationKind::Ceiling))
            && (w.contains(ViolationKind::CylinderCollision)
                || !c.world.cylinders.iter().any(|cy| cy.contains(q)))
    }

    fn segment(&mut self, a: Point, b: Point) -> Option<f64> {
        let cost = match self.endpoints {
            Some((relaxed, s, g)) if a == s || a == g || b == s || b == g => relaxed,
            _ => self.cost,
        };
        let d = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + (b[2] - a[2]).powi(2)).sqrt();
        let n = ((d / self.spacing).ceil() as usize).max(1);
        self.buf.clear();
        for s in 0..=n {
            let t = s as f64 / n as f64;
            self.buf.push([
                a[0] + t * (b[0] - a[0]),
                a[1] + t * (b[1] - a[1]),
                a[2] + t * (b[2] - a[2]),
            ]);
        }
        if self.waived == Waived::NONE {
            let (bd, raw, _) = cost.evaluate_in(&self.buf, &mut self.scratch, &mut ());
            return (!raw.infeasible).then_some(bd.total);
        }
        let mut broken = Broken::default();
        let (bd, _, _) = cost.evaluate_in(&self.buf, &mut self.scratch, &mut broken);
        (broken.0 & !self.waived.0 == 0).then_some(bd.total)
    }

    fn lower_bound(&self, p: Point, goal: Point) -> f64 {
        let w_len = self.cost.weights.length / self.cost.straight_m;
        w_len
            * ((goal[0] - p[0]).powi(2) + (goal[1] - p[1]).powi(2) + (goal[2] - p[2]).powi(2))
                .sqrt()
    }
}
