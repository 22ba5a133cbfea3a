//! The scenario: the document a user writes (space, start, goal, UAV, terrain, threats,
//! planner settings, cost weights; [`Scenario`], this module), the data its files hold
//! ([`Data`]: elevation model, radar-scan detections and their occupancy grid, kept beside
//! the document in a [`Loaded`] scenario, never inside it; `loaded.rs`), and its validation
//! (`validate.rs`, one checker per section).
//!
//! This module knows no file format and reads no file. The field names are those of the
//! scenario file (docs/scenarios.md); the `agripath-scenario` crate reads and writes them as
//! TOML, reads the files they name into [`Data`], and maps the key paths of [`Invalid`]
//! errors to file lines.

mod job;
mod loaded;
mod source;
mod validate;

pub use job::Job;
pub use loaded::{Data, Loaded};
pub use source::{ScenarioSource, SourceKind};
pub use validate::{
    MAX_CONTROL_POINTS, MAX_CYLINDERS, MAX_GRID_CELLS, MAX_ITERATIONS, MAX_MOUNTAINS,
    MAX_PARTICLES, MAX_RADARS, MIN_SAMPLE_SPACING_M,
};

use serde::{Deserialize, Serialize};

use crate::error::Invalid;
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
    /// Where the flight ends. A coverage mission, which returns to its start, may leave it
    /// out: the loader then sets it to the start ([`Endpoint::unset`] until then).
    #[serde(default = "Endpoint::unset")]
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
    /// A constant wind (energy only: with `[uav.energy]` it sets what each leg costs).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wind: Option<crate::world::energy::WindSpec>,
    /// Fields to cover with parallel swaths (docs/coverage.md); none: no coverage.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub fields: Vec<crate::world::field::FieldSpec>,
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
    /// A dose sprayed or dropped here while the UAV holds (`loiter_s`), kg of the cargo.
    #[serde(default, skip_serializing_if = "is_default")]
    pub payload_kg: f64,
    /// Spray rate on the leg flown to this point (from wherever the UAV comes), kg of the
    /// cargo per km.
    #[serde(default, skip_serializing_if = "is_default")]
    pub spray_kg_per_km: f64,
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
    /// Cruise speed, m/s: converts loiter time into range used; with `[uav.energy]`, the
    /// ground speed every segment is flown at (what its energy is computed for).
    #[serde(default = "default_cruise")]
    pub cruise_speed_mps: f64,
    /// Range with no cargo on a full battery, metres; none: `uav.max_path_m` whatever the
    /// cargo. With it, the range is `range_empty_m (m / (m + n))^1.5` (docs/missions.md).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub range_empty_m: Option<f64>,
    /// Start each leg's optimizer with one member on the leg's estimate path (the feasible
    /// straight line or the A* grid reference), so that no planned leg costs more than it.
    #[serde(default = "yes")]
    pub warm_start: bool,
    /// On a coverage mission, the height above the terrain its transits (to and from the
    /// start, and between fields) keep, metres, except where they climb out of and down to
    /// their ends within half the pitch limit's slope; none: down to `uav.min_agl_m`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub transit_agl_m: Option<f64>,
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
            transit_agl_m: None,
        }
    }
}

/// The cost model of a scenario.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CostSpec {
    /// `agripath` (this project's, docs/cost.md) or `spso2021` (the SPSO authors' code's,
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
    /// The SPSO authors' code's cost, 5 J1 + J2 + 10 J3 + J4, in pixel units.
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

impl Endpoint {
    /// An end not given (every coordinate NaN), which the loader replaces or refuses.
    pub fn unset() -> Self {
        Self {
            position: [f64::NAN; 3],
        }
    }

    /// Whether this is [`Endpoint::unset`].
    pub fn is_unset(&self) -> bool {
        self.position.iter().all(|v| v.is_nan())
    }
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
    /// The battery and the rotorcraft's power model; none: range by length only.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub energy: Option<crate::world::energy::EnergySpec>,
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

impl Scenario {
    /// The range of one flight with the scenario's cargo, metres: `uav.max_path_m`, or
    /// with `mission.range_empty_m` the smaller of that and `range_empty_m (m / (m +
    /// n))^1.5` (rotor power grows as the take-off mass to the 1.5: heavier cargo, shorter
    /// range).
    pub fn flight_range_m(&self) -> f64 {
        let u = &self.uav;
        match self.mission.range_empty_m {
            Some(r) => u
                .max_path_m
                .min(r * (u.mass_kg / (u.mass_kg + u.cargo_kg)).powf(1.5)),
            None => u.max_path_m,
        }
    }
}

pub use crate::algorithm::Algorithm;
pub use crate::optim::{Constraints, MutationMode, MutationTarget};

/// Optimizer settings. Defaults are the paper's Table 1 where it gives a value.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlannerSpec {
    /// Default algorithm for `plan`: `auto` unless the scenario names one.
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
    /// Which position CGPSO's mutation perturbs: `global-best` or `each-particle`.
    pub mutation_target: MutationTarget,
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
    /// How the optimizers other than `auto` (which always ranks by Deb's rules) treat the
    /// model's rules: `penalty` (the model's one number), `feasibility` (Deb's rules) or
    /// `epsilon` (the ε-constrained method); see docs/algorithms.md.
    pub constraints: Constraints,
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

    /// The evaluation budget of a run when the job gives none: `particles x (iterations +
    /// 1)`, the initial population and every iteration of a PSO (the one place this rule is
    /// written).
    pub fn default_budget(&self) -> u64 {
        (self.particles as u64).saturating_mul(self.iterations as u64 + 1)
    }

    /// Every optimizer's parameters under these keys.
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
                mutation_target: self.mutation_target,
                local_search_sigma: self.local_search_sigma,
            },
            spso: SpsoParams {
                particles: self.particles,
            },
            de: DeParams {
                size: self.particles,
            },
            jade: crate::optim::JadeParams::with_size(self.particles),
            lshade: crate::optim::LShadeParams::published(3 * self.control_points),
            cmaes: crate::optim::CmaesParams::published(3 * self.control_points),
        }
    }
}

impl Default for PlannerSpec {
    fn default() -> Self {
        // The optimizers' own defaults (Table 1 of the paper).
        let cg = crate::optim::CgpsoParams::default();
        Self {
            algorithm: Algorithm::Auto,
            particles: cg.pso.particles,
            iterations: 100,
            control_points: 3,
            seed: 1,
            w_max: cg.pso.w_max,
            w_min: cg.pso.w_min,
            w0: cg.w0,
            velocity_limit: cg.pso.velocity_limit,
            c1: cg.pso.c1,
            c2: cg.pso.c2,
            alpha: cg.alpha,
            stagnation_window: cg.stagnation_window,
            mutation_sigma: cg.mutation_sigma,
            mutation: cg.mutation,
            mutation_target: cg.mutation_target,
            local_search_sigma: cg.local_search_sigma,
            sample_spacing_m: 50.0,
            convergence_tol: 1e-3,
            time_limit_s: None,
            constraints: Constraints::default(),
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
