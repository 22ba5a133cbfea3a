//! The scenario: plain data describing a planning problem (space, start, goal, UAV, terrain,
//! threats, planner settings, cost weights), and its validation.
//!
//! This module knows no file format. The field names are those of the scenario file described
//! in `DESIGN.md`; the `agripath-scenario` crate reads and writes them as TOML and maps the key
//! paths of [`Invalid`] errors to file lines.

use serde::{Deserialize, Serialize};

use crate::error::{Invalid, InvalidScenario};
use crate::world::{Cylinder, Mountain, Radar};

/// A complete planning problem as a user describes it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Short name, reported in every plan.
    pub name: String,
    /// Free text shown by `scenario check`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// The planning box in the local frame (metres).
    pub space: Space,
    /// Where the flight starts.
    pub start: Endpoint,
    /// Where the flight ends.
    pub goal: Endpoint,
    /// The vehicle and its limits.
    pub uav: UavSpec,
    /// Ground model.
    #[serde(default)]
    pub terrain: TerrainSpec,
    /// Radar domes and keep-out cylinders.
    #[serde(default)]
    pub threats: ThreatSpec,
    /// Optimizer settings (defaults: the paper's Table 1).
    #[serde(default)]
    pub planner: PlannerSpec,
    /// Cost weights (defaults documented in `docs/cost.md`).
    #[serde(default)]
    pub weights: Weights,
    /// Which cost model scores paths.
    #[serde(default)]
    pub cost: CostSpec,
    /// Where the local frame sits on the Earth (needed by geographic exports).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub geo: Option<crate::geo::GeoSpec>,
    /// Obstacles detected by a radar pre-inspection scan.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub obstacles: Option<ObstacleSpec>,
    /// Places the flight must visit between start and goal; none: a single leg.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub inspection_points: Vec<InspectionPoint>,
    /// How a flight over inspection points is ordered and split.
    #[serde(default, skip_serializing_if = "is_default")]
    pub mission: MissionSpec,
}

/// Obstacles from radar pre-inspection scans: the detections of every scan binned into one
/// occupancy grid (see [`crate::world::VoxelGrid`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleSpec {
    /// Voxel edge, metres.
    #[serde(default = "default_voxel_m")]
    pub voxel_m: f64,
    /// Fewest detections that make a voxel occupied (fewer: noise).
    #[serde(default = "default_min_hits")]
    pub min_hits: u32,
    /// Detections weaker than this are dropped (scans with a strength column).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_strength: Option<f64>,
    /// Safety margin around occupied voxels, metres.
    #[serde(default = "default_inflate_m")]
    pub inflate_m: f64,
    /// Returns less than this above the terrain model are ground, not obstacles, and are
    /// dropped (0: keep them all). Set it to at least the terrain model's vertical error.
    #[serde(default = "default_ground_filter_m")]
    pub ground_filter_m: f64,
    /// The scan files.
    pub scans: Vec<ScanSpec>,
    /// Every scan's detections in the local frame, attached by the loader.
    #[serde(skip)]
    pub detections: Option<std::sync::Arc<Vec<crate::world::Detection>>>,
    /// The grid built from the detections, attached by the loader.
    #[serde(skip)]
    pub grid: Option<std::sync::Arc<crate::world::VoxelGrid>>,
}

/// Largest margin, in voxels (the inflation stencil grows as its cube).
pub const MAX_INFLATE_VOXELS: f64 = 8.0;
/// Most voxels the planning space may hold at the chosen size (bounds the grid's memory).
pub const MAX_SPACE_VOXELS: f64 = 1.6e10;

impl ObstacleSpec {
    /// What is wrong with the grid settings over `space` (empty: a grid can be built); the
    /// loader builds the grid only then, and validation reports these.
    pub fn grid_problems(&self, space: &Space) -> Vec<Invalid> {
        let mut out = Vec::new();
        let mut fail = |key: &str, reason: String| {
            out.push(Invalid {
                key: key.into(),
                reason,
            })
        };
        let v = self.voxel_m;
        if !v.is_finite() || !(0.1..=1000.0).contains(&v) {
            fail(
                "obstacles.voxel_m",
                format!("must be between 0.1 and 1000 m, got {v}"),
            );
        }
        if self.min_hits == 0 {
            fail("obstacles.min_hits", "must be at least 1".into());
        }
        if let Some(m) = self.min_strength.filter(|m| !m.is_finite()) {
            fail(
                "obstacles.min_strength",
                format!("must be a finite number, got {m}"),
            );
        }
        let inflate = self.inflate_m;
        if !inflate.is_finite() || inflate < 0.0 {
            fail(
                "obstacles.inflate_m",
                format!("must be 0 m or more, got {inflate}"),
            );
        } else if v > 0.0 && inflate > MAX_INFLATE_VOXELS * v {
            fail(
                "obstacles.inflate_m",
                format!(
                    "{inflate} m is more than {MAX_INFLATE_VOXELS} voxels of {v} m; use larger voxels"
                ),
            );
        }
        let g = self.ground_filter_m;
        if !g.is_finite() || !(0.0..=1000.0).contains(&g) {
            fail(
                "obstacles.ground_filter_m",
                format!("must be between 0 and 1000 m, got {g}"),
            );
        }
        let voxels = ((space.x[1] - space.x[0]) / v)
            * ((space.y[1] - space.y[0]) / v)
            * ((space.z[1] - space.z[0]) / v);
        // (An unordered space is reported by its own keys.)
        if voxels.is_finite() && voxels > MAX_SPACE_VOXELS {
            fail(
                "obstacles.voxel_m",
                format!(
                    "{v} m voxels make {voxels:.2e} over the space (at most {MAX_SPACE_VOXELS:.1e}); use larger voxels"
                ),
            );
        }
        out
    }

    /// The grid settings of this table.
    pub fn settings(&self) -> crate::world::GridSettings {
        crate::world::GridSettings {
            voxel_m: self.voxel_m,
            min_hits: self.min_hits,
            min_strength: self.min_strength,
            inflate_m: self.inflate_m,
            ground_filter_m: self.ground_filter_m,
        }
    }
}

fn default_ground_filter_m() -> f64 {
    2.0
}

fn default_voxel_m() -> f64 {
    5.0
}
fn default_min_hits() -> u32 {
    3
}
fn default_inflate_m() -> f64 {
    10.0
}

/// One radar scan file: CSV with a header, either `x_m, y_m, z_m` in the local frame or
/// `range_m, azimuth_deg, elevation_deg` from `sensor`, each optionally with `strength`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScanSpec {
    /// The file, relative to the scenario file.
    pub path: String,
    /// Sensor position `[x, y, z]`, local frame (needed by polar scans).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensor: Option<[f64; 3]>,
    /// Compass bearing of the sensor's boresight, degrees clockwise from north (y); polar
    /// azimuths are measured from it, clockwise.
    #[serde(default)]
    pub heading_deg: f64,
}

/// A place to visit: `position = [x, y, z]` (z absolute), or `position = [x, y]` with
/// `agl_m`, the required height above the ground there.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InspectionPoint {
    /// Label in reports.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// `[x, y, z]` or `[x, y]`, metres.
    pub position: Vec<f64>,
    /// Height above the ground, metres, with a 2-element position.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub agl_m: Option<f64>,
    /// Time spent at the point, seconds (counted against the range at cruise speed).
    #[serde(default, skip_serializing_if = "is_default")]
    pub loiter_s: f64,
    /// Fixed place in the visiting order (1 = first after the start); none: free.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub order: Option<usize>,
}

impl InspectionPoint {
    /// The absolute position over `terrain`.
    pub fn resolve(&self, terrain: &crate::world::Terrain) -> [f64; 3] {
        match (self.position.as_slice(), self.agl_m) {
            ([x, y, z], _) => [*x, *y, *z],
            ([x, y], Some(agl)) => [*x, *y, terrain.height(*x, *y) + agl],
            _ => [f64::NAN; 3],
        }
    }
}

/// How a mission over inspection points is flown.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MissionSpec {
    /// Return to the start after the last point (the goal is then not used).
    #[serde(default = "yes")]
    pub return_to_start: bool,
    /// Up to this many free points the order is found by exact search (Held-Karp); beyond,
    /// by nearest neighbour improved with 2-opt and Or-opt.
    #[serde(default = "default_exact_max")]
    pub exact_max: usize,
    /// Cruise speed, m/s: converts loiter time into range used.
    #[serde(default = "default_cruise")]
    pub cruise_speed_mps: f64,
    /// Range with no cargo on a full battery, metres; none: `uav.max_path_m` whatever the
    /// cargo. With it, the range is `range_empty_m (m / (m + n))^1.5` (docs/missions.md).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub range_empty_m: Option<f64>,
    /// Start each leg's optimizer with one member on the leg's estimate path (the feasible
    /// straight line or the A* reference), so that no planned leg costs more than it.
    #[serde(default = "yes")]
    pub warm_start: bool,
}

fn yes() -> bool {
    true
}
fn default_exact_max() -> usize {
    10
}
fn default_cruise() -> f64 {
    10.0
}

impl Default for MissionSpec {
    fn default() -> Self {
        Self {
            return_to_start: true,
            exact_max: default_exact_max(),
            cruise_speed_mps: default_cruise(),
            range_empty_m: None,
            warm_start: true,
        }
    }
}

/// The cost model of a scenario.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CostSpec {
    /// `agripath` (this project's, docs/cost.md) or `spso2021` (the SPSO reference code's,
    /// in its pixel units; see `agripath::spso2021`).
    #[serde(default)]
    pub model: CostKind,
}

/// See [`CostSpec`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CostKind {
    /// This project's cost model.
    #[default]
    Agripath,
    /// The SPSO reference code's cost, 5 J1 + J2 + 10 J3 + J4, in pixel units.
    Spso2021,
}

/// The planning box: x east, y north, z altitude, metres.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Space {
    /// `[x_min, x_max]`.
    pub x: [f64; 2],
    /// `[y_min, y_max]`.
    pub y: [f64; 2],
    /// `[z_min, z_max]`, absolute altitude.
    pub z: [f64; 2],
}

/// A start or goal point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Endpoint {
    /// `[x, y, z]`, z is absolute altitude.
    pub position: [f64; 3],
}

/// The UAV's mass, cargo and flight limits (paper section 3.1, eq. 1-6).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UavSpec {
    /// Empty mass m (eq. 3), kg.
    pub mass_kg: f64,
    /// Cargo carried n (eq. 3), kg.
    pub cargo_kg: f64,
    /// Largest cargo n_max (eq. 4), kg.
    pub max_cargo_kg: f64,
    /// Longest path d_max (eq. 2), metres.
    pub max_path_m: f64,
    /// Minimum clearance above the terrain (h_min of eq. 5, above ground), metres.
    pub min_agl_m: f64,
    /// Absolute ceiling (h_max of eq. 5), metres.
    pub max_alt_m: f64,
    /// Optional largest height above the terrain, metres.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_agl_m: Option<f64>,
    /// Largest pitch angle b (eq. 6), degrees.
    pub max_pitch_deg: f64,
}

/// Ground model: a base elevation plus Gaussian mountains (eq. 8).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TerrainSpec {
    /// Base elevation, metres.
    #[serde(default)]
    pub base_m: f64,
    /// Spacing of the precomputed height field the cost model samples, metres.
    #[serde(default = "default_grid_m")]
    pub grid_m: f64,
    /// The mountains.
    #[serde(default)]
    pub mountains: Vec<Mountain>,
    /// An elevation model under the mountains (the two add up).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dem: Option<DemSpec>,
}

/// An elevation file and how it maps onto the local frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DemSpec {
    /// The file, relative to the scenario file.
    pub path: String,
    /// Projected coordinates (easting, northing) of the local origin; default: the DEM's
    /// south-west node, so the DEM spans `x` from 0 east and `y` from 0 north.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub origin: Option<[f64; 2]>,
    /// What to do with voids (nodata): `none` refuses a void under the planning space,
    /// `highest` fills voids with the DEM's highest height.
    #[serde(default, skip_serializing_if = "is_default")]
    pub fill: VoidFill,
    /// The vertical datum of the DEM's heights, for the record (SRTM: EGM96).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vertical_datum: Option<String>,
    /// Node spacing when a geographic DEM (an SRTM tile) is resampled onto the local frame,
    /// metres; default half the tile's spacing.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub resample_m: Option<f64>,
    /// The grid as read and placed in the local frame, attached by the loader.
    #[serde(skip)]
    pub grid: Option<std::sync::Arc<crate::world::DemGrid>>,
}

fn is_default<T: Default + PartialEq>(v: &T) -> bool {
    *v == T::default()
}

/// See [`DemSpec::fill`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum VoidFill {
    /// Voids under the planning space are an error.
    #[default]
    None,
    /// Voids take the DEM's highest height.
    Highest,
}

fn default_grid_m() -> f64 {
    20.0
}

impl Default for TerrainSpec {
    fn default() -> Self {
        Self {
            base_m: 0.0,
            grid_m: default_grid_m(),
            mountains: Vec::new(),
            dem: None,
        }
    }
}

/// Radar domes (eq. 9) and keep-out cylinders.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThreatSpec {
    /// Radar detection domes.
    #[serde(default)]
    pub radars: Vec<Radar>,
    /// Keep-out cylinders (towers, shelterbelts, buildings).
    #[serde(default)]
    pub cylinders: Vec<Cylinder>,
}

pub use crate::optim::{Algorithm, MutationMode};

/// Optimizer settings. Defaults are the paper's Table 1 where it gives a value.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlannerSpec {
    /// Default algorithm for `plan`.
    pub algorithm: Algorithm,
    /// Swarm size m.
    pub particles: usize,
    /// Iterations k_max.
    pub iterations: usize,
    /// Free 3D control points between start and goal (pointNum).
    pub control_points: usize,
    /// Seed of all randomness.
    pub seed: u64,
    /// Largest inertia weight.
    pub w_max: f64,
    /// Smallest inertia weight.
    pub w_min: f64,
    /// Initial inertia weight (CGPSO's first iteration).
    pub w0: f64,
    /// Velocity limit as a fraction of each variable's range.
    pub velocity_limit: f64,
    /// Cognitive weight c1.
    pub c1: f64,
    /// Social weight c2.
    pub c2: f64,
    /// Stagnation threshold alpha (eq. 17).
    pub alpha: f64,
    /// Generations n of eq. 17.
    pub stagnation_window: usize,
    /// Scale sigma of the Cauchy and Gaussian mutation draws, in normalised units.
    pub mutation_sigma: f64,
    /// How the mutation is applied.
    pub mutation: MutationMode,
    /// Scale of the Gaussian local-search step of stagnant particles, normalised units.
    pub local_search_sigma: f64,
    /// Largest spacing between samples of the flown path, metres.
    pub sample_spacing_m: f64,
    /// Relative tolerance that defines convergence.
    pub convergence_tol: f64,
    /// Wall-clock limit of one run, seconds: no iteration starts after it, and the best
    /// plan found so far is returned with termination `time_limit`. None: no limit.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub time_limit_s: Option<f64>,
}

impl PlannerSpec {
    /// `iterations` iterations under these settings' tolerance and time limit, with an
    /// optional evaluation budget.
    pub fn run_limits(
        &self,
        iterations: usize,
        max_evaluations: Option<u64>,
    ) -> crate::optim::RunLimits {
        crate::optim::RunLimits {
            iterations,
            max_evaluations,
            convergence_tol: self.convergence_tol,
            time_limit_s: self.time_limit_s,
        }
    }

    /// Every optimizer's parameters, as these settings give them.
    pub fn optimizer_settings(&self) -> crate::optim::Settings {
        use crate::optim::{CgpsoParams, DeParams, PsoParams, Settings, SpsoParams};
        let pso = PsoParams {
            particles: self.particles,
            w_max: self.w_max,
            w_min: self.w_min,
            c1: self.c1,
            c2: self.c2,
            velocity_limit: self.velocity_limit,
        };
        Settings {
            pso,
            cgpso: CgpsoParams {
                pso,
                w0: self.w0,
                alpha: self.alpha,
                stagnation_window: self.stagnation_window,
                mutation_sigma: self.mutation_sigma,
                mutation: self.mutation,
                local_search_sigma: self.local_search_sigma,
            },
            spso: SpsoParams {
                particles: self.particles,
            },
            de: DeParams {
                size: self.particles,
            },
        }
    }
}

impl Default for PlannerSpec {
    fn default() -> Self {
        Self {
            algorithm: Algorithm::Cgpso,
            particles: 100,
            iterations: 100,
            control_points: 3,
            seed: 1,
            w_max: 1.1,
            w_min: 0.4,
            w0: 1.0,
            velocity_limit: 0.2,
            c1: 2.2,
            c2: 1.8,
            alpha: 1e-4,
            stagnation_window: 5,
            mutation_sigma: 0.1,
            mutation: MutationMode::Additive,
            local_search_sigma: 0.02,
            sample_spacing_m: 50.0,
            convergence_tol: 1e-3,
            time_limit_s: None,
        }
    }
}

/// Weights of the cost terms (see `docs/cost.md`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Weights {
    /// Weight of the track length ratio.
    pub length: f64,
    /// Weight of the collision integral (terrain and cylinders).
    pub collision: f64,
    /// Weight of the radar exposure integral.
    pub threat: f64,
    /// Weight of the elevation term (mean height above the minimum clearance).
    pub elevation: f64,
    /// Weight of the constraint-violation magnitudes.
    pub penalty: f64,
    /// Fixed cost added to any infeasible path.
    pub infeasible: f64,
}

impl Default for Weights {
    fn default() -> Self {
        Self {
            length: 1.0,
            collision: 100.0,
            threat: 10.0,
            elevation: 1.0,
            penalty: 100.0,
            infeasible: 100.0,
        }
    }
}

/// Largest swarm, iteration count and control-point count accepted.
pub const MAX_PARTICLES: usize = 100_000;
/// See [`MAX_PARTICLES`].
pub const MAX_ITERATIONS: usize = 1_000_000;
/// See [`MAX_PARTICLES`].
pub const MAX_CONTROL_POINTS: usize = 64;
/// Smallest sample spacing accepted, metres (finer would only multiply the work).
pub const MIN_SAMPLE_SPACING_M: f64 = 1.0;
/// Largest number of height-field cells the terrain grid may need.
pub const MAX_GRID_CELLS: f64 = 64.0e6;

/// Collects validation failures, each with its key path.
struct Checker {
    errors: Vec<Invalid>,
}

impl Checker {
    fn fail(&mut self, key: impl Into<String>, reason: impl Into<String>) {
        self.errors.push(Invalid {
            key: key.into(),
            reason: reason.into(),
        });
    }

    /// A finite number; returns whether it was.
    fn finite(&mut self, key: &str, v: f64) -> bool {
        if v.is_finite() {
            true
        } else {
            self.fail(key, format!("must be a finite number, got {v}"));
            false
        }
    }

    fn all_finite(&mut self, key: &str, vs: &[f64]) -> bool {
        for (i, v) in vs.iter().enumerate() {
            if !v.is_finite() {
                self.fail(key, format!("element {i} must be a finite number, got {v}"));
                return false;
            }
        }
        true
    }

    fn positive(&mut self, key: &str, v: f64) {
        if self.finite(key, v) && v <= 0.0 {
            self.fail(key, format!("must be greater than 0, got {v}"));
        }
    }

    fn non_negative(&mut self, key: &str, v: f64) {
        if self.finite(key, v) && v < 0.0 {
            self.fail(key, format!("must be 0 or more, got {v}"));
        }
    }

    fn range(&mut self, key: &str, r: [f64; 2]) -> bool {
        if !self.all_finite(key, &r) {
            return false;
        }
        if r[0] >= r[1] {
            self.fail(
                key,
                format!(
                    "is an inverted or empty range: {} is not below {}",
                    r[0], r[1]
                ),
            );
            return false;
        }
        true
    }

    fn count(&mut self, key: &str, v: usize, lo: usize, hi: usize) {
        if v < lo || v > hi {
            self.fail(key, format!("must be between {lo} and {hi}, got {v}"));
        }
    }
}

impl Scenario {
    /// Checks every value. On failure returns all problems found, each naming its key path
    /// (`uav.max_pitch_deg`, `terrain.mountains[2].spread_m`).
    pub fn validate(&self) -> Result<(), InvalidScenario> {
        let mut c = Checker { errors: Vec::new() };
        if self.name.trim().is_empty() {
            c.fail("name", "must not be empty");
        }
        let sx = c.range("space.x", self.space.x);
        let sy = c.range("space.y", self.space.y);
        let sz = c.range("space.z", self.space.z);
        let space_ok = sx && sy && sz;

        let u = &self.uav;
        c.positive("uav.mass_kg", u.mass_kg);
        c.non_negative("uav.cargo_kg", u.cargo_kg);
        c.non_negative("uav.max_cargo_kg", u.max_cargo_kg);
        if u.cargo_kg.is_finite() && u.max_cargo_kg.is_finite() && u.cargo_kg > u.max_cargo_kg {
            c.fail(
                "uav.cargo_kg",
                format!(
                    "cargo of {} kg exceeds the UAV's maximum cargo of {} kg (eq. 4: n <= n_max)",
                    u.cargo_kg, u.max_cargo_kg
                ),
            );
        }
        c.positive("uav.max_path_m", u.max_path_m);
        c.non_negative("uav.min_agl_m", u.min_agl_m);
        if c.finite("uav.max_alt_m", u.max_alt_m) && space_ok && u.max_alt_m <= self.space.z[0] {
            c.fail(
                "uav.max_alt_m",
                format!(
                    "ceiling {} m is not above the bottom of the space ({} m)",
                    u.max_alt_m, self.space.z[0]
                ),
            );
        }
        if let Some(m) = u.max_agl_m {
            if c.finite("uav.max_agl_m", m) && m <= u.min_agl_m {
                c.fail(
                    "uav.max_agl_m",
                    format!("must be above uav.min_agl_m ({} m), got {m}", u.min_agl_m),
                );
            }
        }
        if c.finite("uav.max_pitch_deg", u.max_pitch_deg)
            && !(u.max_pitch_deg > 0.0 && u.max_pitch_deg < 90.0)
        {
            c.fail(
                "uav.max_pitch_deg",
                format!(
                    "must be between 0 and 90 degrees (exclusive), got {}",
                    u.max_pitch_deg
                ),
            );
        }

        let t = &self.terrain;
        c.finite("terrain.base_m", t.base_m);
        c.positive("terrain.grid_m", t.grid_m);
        if space_ok && t.grid_m.is_finite() && t.grid_m > 0.0 {
            let cells = ((self.space.x[1] - self.space.x[0]) / t.grid_m + 2.0)
                * ((self.space.y[1] - self.space.y[0]) / t.grid_m + 2.0);
            if cells > MAX_GRID_CELLS {
                c.fail(
                    "terrain.grid_m",
                    format!(
                        "a {} m grid over this space needs {cells:.3e} cells, more than the limit of {MAX_GRID_CELLS:.0e}",
                        t.grid_m
                    ),
                );
            }
        }
        if let Some(d) = &t.dem {
            match &d.grid {
                None => c.fail(
                    "terrain.dem.path",
                    format!(
                        "`{}` was not read: load scenarios with a DEM through agripath-scenario",
                        d.path
                    ),
                ),
                Some(g) if !g.is_well_formed() => {
                    c.fail("terrain.dem.path", "the elevation grid is malformed")
                }
                Some(g) if space_ok && self.cost.model == CostKind::Agripath => {
                    let eps = 1e-6;
                    let (sx, sy) = (self.space.x, self.space.y);
                    if sx[0] < g.x0 - eps
                        || sx[1] > g.x1() + eps
                        || sy[0] < g.y0 - eps
                        || sy[1] > g.y1() + eps
                    {
                        c.fail(
                            "space",
                            format!(
                                "reaches outside the elevation model `{}`, which covers x [{:.1}, {:.1}], y [{:.1}, {:.1}] in the local frame",
                                d.path, g.x0, g.x1(), g.y0, g.y1()
                            ),
                        );
                    } else {
                        let voids = g.voids_in(sx, sy);
                        if voids > 0 {
                            c.fail(
                                "terrain.dem.path",
                                format!("`{}` has {voids} void (nodata) nodes inside the planning space", d.path),
                            );
                        }
                    }
                }
                Some(_) => {}
            }
        }
        for (i, m) in t.mountains.iter().enumerate() {
            let k = format!("terrain.mountains[{i}]");
            c.all_finite(&format!("{k}.center"), &m.center);
            c.finite(&format!("{k}.height_m"), m.height_m);
            for (j, s) in m.spread_m.iter().enumerate() {
                if !(s.is_finite() && *s > 0.0) {
                    c.fail(
                        format!("{k}.spread_m"),
                        format!("element {j} must be a finite number greater than 0, got {s}"),
                    );
                }
            }
        }
        for (i, r) in self.threats.radars.iter().enumerate() {
            let k = format!("threats.radars[{i}]");
            c.all_finite(&format!("{k}.center"), &r.center);
            c.positive(&format!("{k}.range_m"), r.range_m);
            c.positive(&format!("{k}.k_h"), r.k_h);
        }
        for (i, cy) in self.threats.cylinders.iter().enumerate() {
            let k = format!("threats.cylinders[{i}]");
            c.all_finite(&format!("{k}.center"), &cy.center);
            c.positive(&format!("{k}.radius_m"), cy.radius_m);
            if let Some(top) = cy.top_m {
                c.finite(&format!("{k}.top_m"), top);
            }
        }

        if let Some(g) = &self.geo {
            if c.all_finite("geo.home", &g.home) {
                if !(-85.0..=85.0).contains(&g.home[0]) {
                    c.fail(
                        "geo.home",
                        format!("latitude {} is outside -85 .. 85 degrees", g.home[0]),
                    );
                }
                if !(-180.0..=180.0).contains(&g.home[1]) {
                    c.fail(
                        "geo.home",
                        format!("longitude {} is outside -180 .. 180 degrees", g.home[1]),
                    );
                }
            }
            c.finite("geo.datum_amsl_m", g.datum_amsl_m);
        }
        let p = &self.planner;
        c.count("planner.particles", p.particles, 2, MAX_PARTICLES);
        c.count("planner.iterations", p.iterations, 1, MAX_ITERATIONS);
        c.count(
            "planner.control_points",
            p.control_points,
            1,
            MAX_CONTROL_POINTS,
        );
        c.count("planner.stagnation_window", p.stagnation_window, 1, 10_000);
        let w_ok = c.finite("planner.w_max", p.w_max) & c.finite("planner.w_min", p.w_min);
        if w_ok && p.w_min > p.w_max {
            c.fail(
                "planner.w_min",
                format!(
                    "must not exceed planner.w_max ({}), got {}",
                    p.w_max, p.w_min
                ),
            );
        }
        c.non_negative("planner.w_min", p.w_min);
        c.finite("planner.w0", p.w0);
        if c.finite("planner.velocity_limit", p.velocity_limit)
            && !(p.velocity_limit > 0.0 && p.velocity_limit <= 1.0)
        {
            c.fail(
                "planner.velocity_limit",
                format!(
                    "must be a fraction of the range in (0, 1], got {}",
                    p.velocity_limit
                ),
            );
        }
        c.non_negative("planner.c1", p.c1);
        c.non_negative("planner.c2", p.c2);
        c.non_negative("planner.alpha", p.alpha);
        c.positive("planner.mutation_sigma", p.mutation_sigma);
        c.positive("planner.local_search_sigma", p.local_search_sigma);
        if c.finite("planner.sample_spacing_m", p.sample_spacing_m)
            && p.sample_spacing_m < MIN_SAMPLE_SPACING_M
        {
            c.fail(
                "planner.sample_spacing_m",
                format!(
                    "must be at least {MIN_SAMPLE_SPACING_M} m, got {}",
                    p.sample_spacing_m
                ),
            );
        }
        c.positive("planner.convergence_tol", p.convergence_tol);
        if let Some(t) = p.time_limit_s {
            c.positive("planner.time_limit_s", t);
        }

        let w = &self.weights;
        for (k, v) in [
            ("weights.length", w.length),
            ("weights.collision", w.collision),
            ("weights.threat", w.threat),
            ("weights.elevation", w.elevation),
            ("weights.penalty", w.penalty),
            ("weights.infeasible", w.infeasible),
        ] {
            c.non_negative(k, v);
        }

        if self.cost.model == CostKind::Spso2021 {
            self.check_reference(&mut c);
            return if c.errors.is_empty() {
                Ok(())
            } else {
                Err(InvalidScenario { errors: c.errors })
            };
        }
        self.check_mission(&mut c);
        // Endpoints: inside the space, under the ceiling, clear of terrain and cylinders.
        // These need a sane space and terrain, so only run them when nothing above failed.
        if c.errors.is_empty() {
            self.check_endpoints(&mut c);
        }
        // A mission that returns to the start never flies to the goal.
        let goal_flown = self.inspection_points.is_empty() || !self.mission.return_to_start;
        if c.errors.is_empty() && goal_flown {
            let s = self.start.position;
            let g = self.goal.position;
            let straight =
                ((g[0] - s[0]).powi(2) + (g[1] - s[1]).powi(2) + (g[2] - s[2]).powi(2)).sqrt();
            if straight > u.max_path_m {
                c.fail(
                    "uav.max_path_m",
                    format!(
                        "goal unreachable: the straight line from start to goal is {straight:.1} m, longer than the maximum path of {} m",
                        u.max_path_m
                    ),
                );
            }
            if straight < 1.0 {
                c.fail(
                    "goal.position",
                    "start and goal coincide (less than 1 m apart)",
                );
            }
        }
        if c.errors.is_empty() {
            Ok(())
        } else {
            Err(InvalidScenario { errors: c.errors })
        }
    }

    /// The rules of the `spso2021` cost model: pixel coordinates on a DEM, heights above the
    /// ground within `[uav.min_agl_m, uav.max_agl_m]`, cylinders as its threats.
    fn check_reference(&self, c: &mut Checker) {
        let Some(grid) = self.terrain.dem.as_ref().and_then(|d| d.grid.as_ref()) else {
            if self.terrain.dem.is_none() {
                c.fail(
                    "cost.model",
                    "`spso2021` needs an elevation model: add [terrain] dem",
                );
            }
            return;
        };
        if !self.terrain.mountains.is_empty() {
            c.fail(
                "terrain.mountains",
                "`spso2021` reads its terrain from the DEM alone",
            );
        }
        if !self.threats.radars.is_empty() {
            c.fail("threats.radars", "`spso2021` has no radar term");
        }
        let Some(top) = self.uav.max_agl_m else {
            c.fail("uav.max_agl_m", "`spso2021` needs the height band's top");
            return;
        };
        for (key, p) in [
            ("start.position", self.start.position),
            ("goal.position", self.goal.position),
        ] {
            if !c.all_finite(key, &p) {
                continue;
            }
            let inside =
                p[0] >= 1.0 && p[0] <= grid.cols as f64 && p[1] >= 1.0 && p[1] <= grid.rows as f64;
            if !inside {
                c.fail(
                    key,
                    format!(
                        "({}, {}) is not a pixel of the {} x {} DEM (spso2021 works in columns and rows from 1)",
                        p[0], p[1], grid.cols, grid.rows
                    ),
                );
            }
            if p[2] < self.uav.min_agl_m || p[2] > top {
                c.fail(
                    key,
                    format!(
                        "height above ground {} m is outside the band {} .. {top} m",
                        p[2], self.uav.min_agl_m
                    ),
                );
            }
        }
    }

    /// The ground the scenario describes (mountains plus DEM).
    pub fn terrain_model(&self) -> crate::world::Terrain {
        crate::world::Terrain::new(
            crate::world::AnalyticTerrain::new(self.terrain.base_m, self.terrain.mountains.clone()),
            self.terrain.dem.as_ref().and_then(|d| d.grid.clone()),
        )
    }

    /// The inspection points' absolute positions, in file order.
    pub fn inspection_positions(&self) -> Vec<[f64; 3]> {
        let terrain = self.terrain_model();
        self.inspection_points
            .iter()
            .map(|p| p.resolve(&terrain))
            .collect()
    }

    /// Obstacle grid settings, inspection-point shapes and mission settings.
    fn check_mission(&self, c: &mut Checker) {
        if let Some(o) = &self.obstacles {
            for e in o.grid_problems(&self.space) {
                c.fail(e.key, e.reason);
            }
            if o.scans.is_empty() {
                c.fail("obstacles.scans", "lists no scan file");
            }
            for (i, sc) in o.scans.iter().enumerate() {
                if let Some(p) = sc.sensor {
                    c.all_finite(&format!("obstacles.scans[{i}].sensor"), &p);
                }
                c.finite(&format!("obstacles.scans[{i}].heading_deg"), sc.heading_deg);
            }
            if o.grid.is_none() && c.errors.is_empty() {
                c.fail(
                    "obstacles.scans",
                    "the scans were not read (load the scenario from its file)",
                );
            }
            if self.cost.model == CostKind::Spso2021 {
                c.fail(
                    "obstacles",
                    "the `spso2021` cost model has no obstacle grid",
                );
            }
        }
        let m = &self.mission;
        c.positive("mission.cruise_speed_mps", m.cruise_speed_mps);
        if let Some(r) = m.range_empty_m {
            c.positive("mission.range_empty_m", r);
        }
        if m.exact_max > 13 {
            c.fail(
                "mission.exact_max",
                format!("exact search is limited to 13 points, got {}", m.exact_max),
            );
        }
        let n = self.inspection_points.len();
        if n > 500 {
            c.fail(
                "inspection_points",
                format!("at most 500 inspection points, got {n}"),
            );
        }
        let mut orders = std::collections::BTreeMap::new();
        for (i, p) in self.inspection_points.iter().enumerate() {
            let key = format!("inspection_points[{i}]");
            match (p.position.len(), p.agl_m) {
                (3, None) => {
                    c.all_finite(&format!("{key}.position"), &p.position);
                }
                (2, Some(agl)) => {
                    c.all_finite(&format!("{key}.position"), &p.position);
                    c.non_negative(&format!("{key}.agl_m"), agl);
                }
                (3, Some(_)) => c.fail(
                    format!("{key}.agl_m"),
                    "give either position = [x, y, z] or position = [x, y] with agl_m, not both",
                ),
                (2, None) => c.fail(
                    format!("{key}.position"),
                    "[x, y] needs agl_m, the height above the ground there",
                ),
                (k, _) => c.fail(
                    format!("{key}.position"),
                    format!("must be [x, y, z] or [x, y], got {k} numbers"),
                ),
            }
            c.non_negative(&format!("{key}.loiter_s"), p.loiter_s);
            if let Some(o) = p.order {
                if o == 0 || o > n {
                    c.fail(
                        format!("{key}.order"),
                        format!("must be between 1 and {n} (the number of points), got {o}"),
                    );
                } else if let Some(j) = orders.insert(o, i) {
                    c.fail(
                        format!("{key}.order"),
                        format!("place {o} is already taken by inspection_points[{j}]"),
                    );
                }
            }
        }
        if n > 0 && self.cost.model == CostKind::Spso2021 {
            c.fail(
                "inspection_points",
                "missions are planned with agripath's cost model, not `spso2021`",
            );
        }
    }

    fn check_endpoints(&self, c: &mut Checker) {
        let terrain = self.terrain_model();
        let mut points: Vec<(String, [f64; 3])> = vec![
            ("start.position".to_string(), self.start.position),
            ("goal.position".to_string(), self.goal.position),
        ];
        for (i, p) in self.inspection_points.iter().enumerate() {
            points.push((
                format!("inspection_points[{i}].position"),
                p.resolve(&terrain),
            ));
        }
        let grid = self.obstacles.as_ref().and_then(|o| o.grid.as_ref());
        for (key, p) in &points {
            let (key, p) = (key.as_str(), *p);
            if let Some(g) = grid {
                if g.blocks(p) {
                    c.fail(
                        key,
                        format!(
                            "({:.0}, {:.0}, {:.0}) lies in an obstacle of the radar scan (or its {} m margin)",
                            p[0], p[1], p[2], self.obstacles.as_ref().map_or(0.0, |o| o.inflate_m)
                        ),
                    );
                }
            }
            if !c.all_finite(key, &p) {
                continue;
            }
            let inside = p[0] >= self.space.x[0]
                && p[0] <= self.space.x[1]
                && p[1] >= self.space.y[0]
                && p[1] <= self.space.y[1]
                && p[2] >= self.space.z[0]
                && p[2] <= self.space.z[1];
            if !inside {
                c.fail(
                    key,
                    format!(
                        "({}, {}, {}) lies outside the space x {:?}, y {:?}, z {:?}",
                        p[0], p[1], p[2], self.space.x, self.space.y, self.space.z
                    ),
                );
                continue;
            }
            if p[2] > self.uav.max_alt_m {
                c.fail(
                    key,
                    format!(
                        "altitude {} m is above the ceiling uav.max_alt_m = {} m",
                        p[2], self.uav.max_alt_m
                    ),
                );
            }
            let ground = terrain.height(p[0], p[1]);
            if p[2] < ground {
                c.fail(
                    key,
                    format!(
                        "altitude {} m is under the terrain ({ground:.1} m at this point)",
                        p[2]
                    ),
                );
            } else if p[2] - ground < self.uav.min_agl_m {
                c.fail(
                    key,
                    format!(
                        "only {:.1} m above the terrain ({ground:.1} m), less than uav.min_agl_m = {} m",
                        p[2] - ground,
                        self.uav.min_agl_m
                    ),
                );
            }
            if let Some(max_agl) = self.uav.max_agl_m {
                if p[2] - ground > max_agl {
                    c.fail(
                        key,
                        format!(
                            "{:.1} m above the terrain, more than uav.max_agl_m = {max_agl} m",
                            p[2] - ground
                        ),
                    );
                }
            }
            for (i, cy) in self.threats.cylinders.iter().enumerate() {
                if cy.contains(p) {
                    c.fail(
                        key,
                        format!("lies inside keep-out cylinder threats.cylinders[{i}]"),
                    );
                }
            }
        }
    }
}
