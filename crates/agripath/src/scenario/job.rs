//! One planning job on a scenario: which algorithm, which seed, what budget, and warm-start
//! paths.

use crate::algorithm::Algorithm;
use crate::path::Point;
use crate::scenario::Scenario;

/// One planning job on a planner's scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct Job {
    /// The optimizer.
    pub algorithm: Algorithm,
    /// Seed of all randomness.
    pub seed: u64,
    /// Evaluations a run may spend (each leg's run, on a mission): the iterations that fit
    /// it, and never more evaluations. `None`: the scenario's iterations.
    pub budget: Option<u64>,
    /// Warm start: paths (start first, goal last) whose control points become the first
    /// members of the initial population (single legs only).
    pub initial_paths: Vec<Vec<Point>>,
}

impl Job {
    /// `algorithm` from `seed`, at the scenario's iterations, cold.
    pub fn new(algorithm: Algorithm, seed: u64) -> Self {
        Self {
            algorithm,
            seed,
            budget: None,
            initial_paths: Vec::new(),
        }
    }

    /// The job a scenario names: its algorithm and seed.
    pub fn of(scenario: &Scenario) -> Self {
        Self::new(scenario.planner.algorithm, scenario.planner.seed)
    }

    /// The same job within `budget` evaluations per run.
    pub fn with_budget(mut self, budget: u64) -> Self {
        self.budget = Some(budget);
        self
    }
}
