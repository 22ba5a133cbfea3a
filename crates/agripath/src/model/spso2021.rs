//! The cost model of the SPSO authors' code (Phung and Ha 2021), reproduced so that results
//! on its scenario compare with its published numbers.
//!
//! Everything is in the SPSO code's units: x is the DEM column and y the DEM row (both from
//! 1, rows counted from the top), z of a node is its height above the ground in metres, and
//! the ground under a node is `H(round(y), round(x))`. The path is start, `n` free nodes and
//! goal joined by straight segments, and its cost is `5 J1 + J2 + 10 J3 + J4`:
//!
//! - J1, length: the sum of 3D segment lengths with absolute heights (height above ground
//!   plus the ground at the node), pixels and metres mixed as the SPSO code mixes them;
//! - J2, threats: for each segment and each threat cylinder `(x, y, R)`, with `d` the
//!   horizontal distance from the axis to the segment: 0 if `d > R + 11`, infinite if
//!   `d < R + 1`, else `R + 11 - d`;
//! - J3, height: over the free nodes, `|h - (z_min + z_max) / 2|`, infinite if `h < 0`;
//! - J4, smoothness: at each interior node, the horizontal turn angle in degrees if it
//!   exceeds 45, plus the change of climb angle in degrees (absolute heights over pixels) if
//!   it exceeds 45. Where a segment's horizontal projection has zero length (a repeated
//!   node), the turn and the climb angle use the nearest non-zero projection before it (for
//!   the incoming segment) or after it (for the outgoing one), as `MyCost.m` does, so a
//!   repeated node cannot hide a turn.
//!
//! The SPSO code's infinities become [`INFEASIBLE`], a finite constant, so that optimizers
//! can compare costs; every infeasible path costs the same, as every infinite one does there.
//! Decoded nodes are clamped to `[1, cols] x [1, rows] x [z_min, z_max]`, as the SPSO code
//! clamps its positions. Terrain is checked only at nodes, as in the SPSO code: this model
//! exists to compare with it, not to fly.

use std::f64::consts::FRAC_PI_4;

use crate::error::{Invalid, InvalidScenario};
use crate::model::problem::Encoding;
use crate::optim::{Bounds, Objective};
use crate::path::Point;
use crate::report::Measured;
use crate::report::{Breakdown, RawTerms, Violation, ViolationKind};
use crate::scenario::{CostKind, Loaded};
use crate::world::DemGrid;

/// The cost given to a path the SPSO code would score as infinite.
pub const INFEASIBLE: f64 = 1e15;

/// A threat cylinder of the SPSO code: horizontal centre and radius, in pixels.
pub type Threat = [f64; 3];

/// The SPSO problem on one DEM.
#[derive(Debug, Clone)]
pub struct Spso2021Model {
    cols: usize,
    rows: usize,
    /// Heights row by row from the top (row 1 first), as the SPSO code indexes them.
    heights: Vec<f32>,
    start: Point,
    goal: Point,
    threats: Vec<Threat>,
    z_band: [f64; 2],
    nodes: usize,
    encoding: Encoding,
    bounds: Bounds,
}

/// The four terms of one path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Terms {
    /// Length.
    pub j1: f64,
    /// Threats.
    pub j2: f64,
    /// Height.
    pub j3: f64,
    /// Smoothness.
    pub j4: f64,
}

impl Terms {
    /// `5 J1 + J2 + 10 J3 + J4`, or [`INFEASIBLE`] when a term is infinite.
    pub fn total(&self) -> f64 {
        let t = 5.0 * self.j1 + self.j2 + 10.0 * self.j3 + self.j4;
        if t.is_finite() {
            t
        } else {
            INFEASIBLE
        }
    }
}

impl Spso2021Model {
    /// The SPSO problem over `dem` (any placement: only its samples are used) with
    /// `nodes` free nodes; `start` and `goal` are `[column, row, height above ground]`.
    pub fn new(
        dem: &DemGrid,
        start: Point,
        goal: Point,
        threats: Vec<Threat>,
        z_band: [f64; 2],
        nodes: usize,
        encoding: Encoding,
    ) -> Self {
        let mut heights = Vec::with_capacity(dem.heights.len());
        for j in (0..dem.rows).rev() {
            heights.extend_from_slice(&dem.heights[j * dem.cols..(j + 1) * dem.cols]);
        }
        let mut s = Self {
            cols: dem.cols,
            rows: dem.rows,
            heights,
            start,
            goal,
            threats,
            z_band,
            nodes,
            encoding,
            bounds: Bounds::new(Vec::new(), Vec::new()),
        };
        s.bounds = s.bounds_for(encoding);
        s
    }

    /// The same problem in another encoding.
    pub fn with_encoding(&self, encoding: Encoding) -> Self {
        let mut s = self.clone();
        s.encoding = encoding;
        s.bounds = s.bounds_for(encoding);
        s
    }

    fn bounds_for(&self, encoding: Encoding) -> Bounds {
        let n = self.nodes;
        let (mut lo, mut hi) = (Vec::with_capacity(3 * n), Vec::with_capacity(3 * n));
        match encoding {
            Encoding::Cartesian => {
                for _ in 0..n {
                    lo.extend_from_slice(&[1.0, 1.0, self.z_band[0]]);
                    hi.extend_from_slice(&[self.cols as f64, self.rows as f64, self.z_band[1]]);
                }
            }
            Encoding::Spherical => {
                let (s, g) = (self.start, self.goal);
                let sg =
                    ((g[0] - s[0]).powi(2) + (g[1] - s[1]).powi(2) + (g[2] - s[2]).powi(2)).sqrt();
                let az = (g[1] - s[1]).atan2(g[0] - s[0]);
                for _ in 0..n {
                    lo.extend_from_slice(&[0.0, -FRAC_PI_4, az - FRAC_PI_4]);
                    hi.extend_from_slice(&[2.0 * sg / n as f64, FRAC_PI_4, az + FRAC_PI_4]);
                }
            }
        }
        Bounds::new(lo, hi)
    }

    /// The ground under pixel position (x, y): `H(round(y), round(x))`, clamped to the grid.
    pub fn ground(&self, x: f64, y: f64) -> f64 {
        let c = (x.round().max(1.0) as usize).min(self.cols) - 1;
        let r = (y.round().max(1.0) as usize).min(self.rows) - 1;
        self.heights[r * self.cols + c] as f64
    }

    /// Start, the decoded free nodes and goal, as `[column, row, height above ground]`.
    pub fn nodes(&self, x: &[f64]) -> Vec<Point> {
        let mut out = Vec::with_capacity(self.nodes + 2);
        out.push(self.start);
        let clamp = |p: Point| -> Point {
            [
                p[0].clamp(1.0, self.cols as f64),
                p[1].clamp(1.0, self.rows as f64),
                p[2].clamp(self.z_band[0], self.z_band[1]),
            ]
        };
        let mut prev = self.start;
        for c in x.chunks_exact(3) {
            let p = match self.encoding {
                Encoding::Cartesian => clamp([c[0], c[1], c[2]]),
                Encoding::Spherical => {
                    let (r, elev, az) = (c[0], c[1], c[2]);
                    let h = r * elev.cos();
                    clamp([
                        prev[0] + h * az.cos(),
                        prev[1] + h * az.sin(),
                        prev[2] + r * elev.sin(),
                    ])
                }
            };
            out.push(p);
            prev = p;
        }
        out.push(self.goal);
        out
    }

    /// The four terms of the path through `nodes`.
    pub fn terms(&self, nodes: &[Point]) -> Terms {
        self.terms_of(nodes, false).0
    }

    /// [`Spso2021Model::terms`], or with `finite` each infinite part replaced by the value
    /// its finite zone's formula takes there (a segment closer than `R + 1` to a threat's
    /// axis adds `R + 11 - d`, a node under the ground its distance from the band's middle):
    /// what the optimizers follow under a constraint method other than `penalty`. With the
    /// terms, in the same pass, the violation degree of [`Spso2021Model::graded`].
    fn terms_of(&self, nodes: &[Point], finite: bool) -> (Terms, f64) {
        let abs: Vec<Point> = nodes
            .iter()
            .map(|p| [p[0], p[1], p[2] + self.ground(p[0], p[1])])
            .collect();
        let mut j1 = 0.0;
        let mut j2 = 0.0;
        // How far segments come inside `R + 1` of threat axes, and nodes below the ground.
        let (mut inside, mut below) = (0.0, 0.0);
        for w in abs.windows(2) {
            let (a, b) = (w[0], w[1]);
            j1 += ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + (b[2] - a[2]).powi(2)).sqrt();
            for t in &self.threats {
                let d = crate::path::horizontal_distance(a, b, [t[0], t[1]]);
                let r = t[2];
                inside += (r + 1.0 - d).max(0.0);
                if d < r + 1.0 && !finite {
                    j2 = f64::INFINITY;
                } else if d <= r + 11.0 {
                    j2 += r + 11.0 - d;
                }
            }
        }
        let mid = 0.5 * (self.z_band[0] + self.z_band[1]);
        let mut j3 = 0.0;
        for p in &nodes[1..nodes.len() - 1] {
            below += (-p[2]).max(0.0);
            j3 += if p[2] < 0.0 && !finite {
                f64::INFINITY
            } else {
                (p[2] - mid).abs()
            };
        }
        // J4 as `MyCost.m` computes it: at each interior node the horizontal projections of
        // the segments before and after it, where one has zero length (a repeated node),
        // are replaced by the nearest non-zero one before (respectively after) it; the climb
        // angles divide each segment's own height change by that projection's length.
        let horizontal = |j: usize| [abs[j + 1][0] - abs[j][0], abs[j + 1][1] - abs[j][1]];
        let nonzero = |v: [f64; 2]| v[0] != 0.0 || v[1] != 0.0;
        let last = abs.len().saturating_sub(2);
        let mut j4 = 0.0;
        for i in 0..abs.len().saturating_sub(2) {
            let mut u = horizontal(i);
            for j in (0..=i).rev() {
                u = horizontal(j);
                if nonzero(u) {
                    break;
                }
            }
            let mut v = horizontal(i + 1);
            for j in i + 1..=last {
                v = horizontal(j);
                if nonzero(v) {
                    break;
                }
            }
            let turn = (u[0] * v[1] - u[1] * v[0])
                .abs()
                .atan2(u[0] * v[0] + u[1] * v[1])
                .to_degrees();
            if turn > 45.0 {
                j4 += turn;
            }
            let norm = |w: [f64; 2]| (w[0] * w[0] + w[1] * w[1]).sqrt();
            let climb1 = (abs[i + 1][2] - abs[i][2]).atan2(norm(u)).to_degrees();
            let climb2 = (abs[i + 2][2] - abs[i + 1][2]).atan2(norm(v)).to_degrees();
            let change = (climb2 - climb1).abs();
            if change > 45.0 {
                j4 += change;
            }
        }
        (Terms { j1, j2, j3, j4 }, inside + below)
    }
}

impl Spso2021Model {
    /// The cost of `x` and how far its path breaks the SPSO code's rules: 0 when its cost
    /// is finite, else by how much its segments come closer than `R + 1` to threat axes
    /// plus how far its nodes lie under the ground, in pixels and metres (> 0 then). The
    /// measure `auto`'s feasibility rules rank infeasible paths by; the cost stays the
    /// reference's.
    pub fn graded(&self, x: &[f64]) -> (f64, f64) {
        let (terms, v) = self.terms_of(&self.nodes(x), false);
        let total = terms.total();
        if total < INFEASIBLE {
            return (total, 0.0);
        }
        (total, v.max(f64::MIN_POSITIVE))
    }

    /// Free nodes of a decision vector.
    pub fn node_count(&self) -> usize {
        self.nodes
    }

    /// Start and goal, `[column, row, height above ground]`.
    pub fn endpoints(&self) -> (Point, Point) {
        (self.start, self.goal)
    }

    /// The middle of the height band, where J3 is zero.
    pub fn mid_height(&self) -> f64 {
        0.5 * (self.z_band[0] + self.z_band[1])
    }
}

/// The SPSO model's segments for the lattice search: nodes at the middle of the height band
/// (J3 = 0), a segment allowed when it keeps `R + 1` from every threat axis, costing
/// `5 J1 + J2` of that segment (J4, of turns, is left to the later stages).
pub(crate) struct SpsoSegments<'a>(pub &'a Spso2021Model);

impl crate::model::segments::Segments for SpsoSegments<'_> {
    fn frame(&self) -> (Point, Point) {
        let m = self.0;
        let h = m.mid_height();
        ([1.0, 1.0, h], [m.cols as f64, m.rows as f64, h])
    }

    fn clear(&mut self, p: Point) -> bool {
        self.0
            .threats
            .iter()
            .all(|t| ((p[0] - t[0]).powi(2) + (p[1] - t[1]).powi(2)).sqrt() >= t[2] + 1.0)
    }

    fn segment(&mut self, a: Point, b: Point) -> Option<f64> {
        let m = self.0;
        let mut j2 = 0.0;
        for t in &m.threats {
            let d = crate::path::horizontal_distance(a, b, [t[0], t[1]]);
            if d < t[2] + 1.0 {
                return None;
            }
            if d <= t[2] + 11.0 {
                j2 += t[2] + 11.0 - d;
            }
        }
        let za = a[2] + m.ground(a[0], a[1]);
        let zb = b[2] + m.ground(b[0], b[1]);
        let j1 = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + (zb - za).powi(2)).sqrt();
        Some(5.0 * j1 + j2)
    }

    fn lower_bound(&self, a: Point, b: Point) -> f64 {
        5.0 * ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt()
    }
}

/// The model's cost with its infinite parts made finite, and the violation degree of
/// [`Spso2021Model::graded`]: what the optimizers follow under `feasibility` or `epsilon`
/// (the plan's reported cost stays the reference's, [`INFEASIBLE`] for such a path).
impl crate::optim::Constrained for Spso2021Model {
    fn bounds(&self) -> &Bounds {
        &self.bounds
    }

    fn graded(&self, x: &[f64]) -> (f64, f64) {
        let (terms, v) = self.terms_of(&self.nodes(x), true);
        (terms.total(), v)
    }
}

impl Objective for Spso2021Model {
    fn bounds(&self) -> &Bounds {
        &self.bounds
    }

    fn cost(&self, x: &[f64]) -> f64 {
        self.terms(&self.nodes(x)).total()
    }
}

impl Spso2021Model {
    /// Validates a scenario whose `cost.model` is `spso2021` and builds its model (the
    /// Cartesian encoding of nodes).
    pub fn of(scenario: &Loaded) -> Result<Self, InvalidScenario> {
        scenario.validate()?;
        let invalid = |key: &str, reason: &str| InvalidScenario {
            errors: vec![Invalid {
                key: key.into(),
                reason: reason.into(),
            }],
        };
        if scenario.cost.model != CostKind::Spso2021 {
            return Err(invalid("cost.model", "this model needs `spso2021`"));
        }
        let grid = scenario
            .data
            .dem
            .clone()
            .ok_or_else(|| invalid("terrain.dem", "`spso2021` needs an elevation model"))?;
        let threats = scenario
            .threats
            .cylinders
            .iter()
            .map(|c| [c.center[0], c.center[1], c.radius_m])
            .collect();
        let band = [
            scenario.uav.min_agl_m,
            scenario.uav.max_agl_m.unwrap_or(scenario.uav.min_agl_m),
        ];
        Ok(Spso2021Model::new(
            &grid,
            scenario.start.position,
            scenario.goal.position,
            threats,
            band,
            scenario.planner.control_points,
            Encoding::Cartesian,
        ))
    }

    /// The path of decision vector `x`: the nodes as `[column, row, absolute height]`.
    pub fn path(&self, x: &[f64]) -> Vec<Point> {
        self.absolute(&self.nodes(x))
    }

    fn absolute(&self, nodes: &[Point]) -> Vec<Point> {
        nodes
            .iter()
            .map(|p| [p[0], p[1], p[2] + self.ground(p[0], p[1])])
            .collect()
    }

    /// What the path of `x` measures, in the SPSO code's units: `path` and
    /// `control_points` are `[column, row, absolute height]`, `length_m` is J1, and the
    /// cost terms map as length = 5 J1, threat = J2, elevation = 10 J3, penalty = J4.
    pub fn measure(&self, x: &[f64]) -> Measured {
        let nodes = self.nodes(x);
        let t = self.terms(&nodes);
        let feasible = t.total() < INFEASIBLE;
        let abs = self.absolute(&nodes);
        let finite = |v: f64| if v.is_finite() { v } else { INFEASIBLE };
        let cost = Breakdown {
            total: t.total(),
            length: 5.0 * t.j1,
            collision: 0.0,
            threat: finite(t.j2),
            elevation: finite(10.0 * t.j3),
            penalty: t.j4,
        };
        let (s, g) = (self.start, self.goal);
        let straight = ((g[0] - s[0]).powi(2) + (g[1] - s[1]).powi(2)).sqrt();
        let violations = if feasible {
            Vec::new()
        } else {
            vec![Violation {
                kind: ViolationKind::CylinderCollision,
                object: None,
                from_m: 0.0,
                to_m: t.j1,
                at: abs[0],
                amount: 0.0,
                unit: "m",
                message: "a segment passes within R + 1 of a threat, or a node is under the ground (an infinite term in the SPSO cost)".into(),
            }]
        };
        let max_pitch = abs
            .windows(2)
            .map(|w| crate::path::pitch_deg(w[0], w[1]))
            .fold(0.0, f64::max);
        let agl: Vec<f64> = nodes.iter().map(|p| p[2]).collect();
        let min_agl = agl.iter().copied().fold(f64::INFINITY, f64::min);
        Measured {
            feasible,
            violations,
            cost,
            cost_terms: RawTerms {
                length_ratio: t.j1 / straight.max(1.0),
                collision: 0.0,
                threat: finite(t.j2),
                elevation: finite(t.j3),
                violation: t.j4,
                infeasible: !feasible,
            },
            length_m: t.j1,
            straight_line_m: straight,
            min_clearance_m: min_agl,
            min_clearance_bound_m: min_agl,
            max_agl_m: agl.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            max_pitch_deg: max_pitch,
            max_altitude_m: abs.iter().map(|p| p[2]).fold(f64::NEG_INFINITY, f64::max),
            sample_spacing_m: 0.0,
            terrain_error_bound_m: 0.0,
            control_points: abs[1..abs.len() - 1].to_vec(),
            path: abs,
        }
    }
}
