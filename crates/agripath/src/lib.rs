//! # agripath
//!
//! The planning core of agripath: safe, short, flyable 3D paths for agricultural UAVs over
//! terrain (Gaussian mountains or elevation models), radar domes, keep-out cylinders and
//! scanned obstacles, under the UAV's limits (longest path, cargo, clearance and ceiling,
//! pitch, battery and tank). One leg is planned by an optimizer of [`optim`] (PSO, the
//! paper's CGPSO, SPSO, DE, JADE, L-SHADE, CMA-ES) or by `auto`, the default (a lattice
//! search, a fit, a compass search and a local CMA-ES); missions visit inspection points or
//! cover fields with a swath pattern, leg by leg, split into flights by range, battery and
//! tank.
//!
//! The data flow: a [`Scenario`] (plain data, with its files' [`Data`] in a [`Loaded`]) is
//! validated by [`Planner::new`], which builds its cost model once; [`Planner::run`] turns a
//! [`Job`] (algorithm, seed, budget) into an [`Outcome`]: one [`Plan`], or a mission with
//! its legs and flights. Every constraint is checked along every segment of the flown path,
//! and every cost term is reported.
//!
//! The modules are layers, bottom to top, and none imports from a layer above it:
//! [`world`] (terrain, threats, obstacles, fields, energy) < [`scenario`] (the document) <
//! [`report`] (plans as data) < [`model`] (cost models) < [`leg`] (one leg) < [`mission`]
//! (tours and coverage) < [`planner`] (the front door) < [`compare`] (experiments).
//!
//! This crate does no I/O and knows no file format: the `agripath-scenario` crate reads
//! scenario files and holds the built-in scenarios.
//!
//! ```
//! use agripath::{Algorithm, Endpoint, Job, Planner, Scenario, Space, UavSpec};
//! use agripath::world::Mountain;
//!
//! let mut scenario = Scenario {
//!     name: "hill".into(),
//!     description: None,
//!     space: Space { x: [0.0, 4000.0], y: [0.0, 4000.0], z: [0.0, 1000.0] },
//!     start: Endpoint { position: [200.0, 2000.0, 100.0] },
//!     goal: Endpoint { position: [3800.0, 2000.0, 100.0] },
//!     uav: UavSpec {
//!         mass_kg: 20.0, cargo_kg: 5.0, max_cargo_kg: 10.0, max_path_m: 10_000.0,
//!         min_agl_m: 30.0, max_alt_m: 1000.0, max_agl_m: None, max_pitch_deg: 35.0,
//!         energy: None,
//!     },
//!     terrain: Default::default(),
//!     threats: Default::default(),
//!     planner: Default::default(),
//!     weights: Default::default(),
//!     cost: Default::default(),
//!     geo: None,
//!     obstacles: None,
//!     inspection_points: Vec::new(),
//!     mission: Default::default(),
//!     wind: None,
//!     fields: Vec::new(),
//! };
//! // A 600 m hill right on the straight line.
//! scenario.terrain.mountains.push(Mountain {
//!     center: [2000.0, 2000.0], height_m: 600.0, spread_m: [500.0, 500.0],
//! });
//! scenario.planner.particles = 30;
//! scenario.planner.iterations = 40;
//!
//! let planner = Planner::new(scenario).expect("valid scenario");
//! let outcome = planner.run(&Job::new(Algorithm::Cgpso, 7), &mut ());
//! let plan = outcome.plan();
//! let m = &plan.measured;
//! assert!(m.feasible, "{:?}", m.violations);
//! assert!(m.min_clearance_m >= 30.0);
//! println!("{:.0} m, cost {:.3}", m.length_m, m.cost.total);
//! ```

#![warn(missing_docs)]
#![cfg_attr(
    not(test),
    deny(clippy::unwrap_used, clippy::expect_used, clippy::panic)
)]

// The layers, bottom to top; a module imports only from its own layer or below
// (`tests/layers.rs` checks it). Foundation: errors, numbers in messages, the algorithm
// choice, geodesy, curves.
pub mod algorithm;
pub mod error;
pub mod fmt;
pub mod geo;
mod lanes;
pub use agripath_optim as optim;
pub mod path;
pub mod plane;
// The physical world: terrain, threats, obstacles, fields, air and flight energy.
pub mod world;
// The scenario document, its data, where it came from, and jobs on it.
pub mod scenario;
// What planning reports, as plain data.
pub mod report;
// The cost models and their encodings.
pub mod model;
// Planning one leg: an optimizer or `auto`, and the lattice search.
pub mod leg;
// Missions: inspection tours and field coverage, made of legs.
pub mod mission;
// The front door, and experiments over it.
pub mod compare;
pub mod planner;

pub use error::{Invalid, InvalidScenario};

/// Most worker threads a run may ask for (the command line's `--threads`, the Python
/// package's `threads=`): more only adds start-up time and memory, never speed.
pub const MAX_THREADS: usize = 256;
pub use leg::auto::{plan_model, ModelPlan, PathModel};
pub use model::problem::{Evaluation, Problem};
pub use model::segments::Segments;
pub use planner::Planner;
pub use report::{
    Breakdown, Measured, Outcome, Plan, RawTerms, RunSummary, Violation, ViolationKind,
};
pub use scenario::{
    Algorithm, Constraints, CostKind, CostSpec, Data, DemSpec, Endpoint, Job, Loaded, MutationMode,
    MutationTarget, PlannerSpec, Scenario, ScenarioSource, SourceKind, Space, TerrainSpec,
    ThreatSpec, UavSpec, VoidFill, Weights,
};
