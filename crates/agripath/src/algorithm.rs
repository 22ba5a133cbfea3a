//! What plans a leg: one of the optimizers of [`crate::optim`], or the `auto` pipeline
//! ([`crate::leg::auto`]). The optimizer registry knows only optimizers; the choice between
//! an optimizer and `auto` is made here, at the planner's level.

use serde::{Deserialize, Serialize};

use crate::optim::{self, Method, Settings};

/// Which planner runs a leg: an optimizer, or `auto`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Algorithm {
    /// Standard PSO (eq. 10-12).
    Pso,
    /// Cauchy-Gaussian PSO (eq. 13-17).
    Cgpso,
    /// Spherical-vector PSO (Phung and Ha 2021): PSO on nodes encoded as spherical vectors.
    Spso,
    /// Differential evolution, DE/rand/1/bin.
    De,
    /// The planner a user gets by default ([`crate::leg::auto`]): a lattice search over the
    /// real cost model, its path fitted with control points, then a warm-started global
    /// stage and a local polish under feasibility rules.
    Auto,
    /// JADE (Zhang and Sanderson 2009): DE/current-to-pbest/1 with an archive and adaptive
    /// F and CR.
    Jade,
    /// L-SHADE (Tanabe and Fukunaga 2014): success-history adaptation, an archive and a
    /// linearly shrinking population; the winner of CEC 2014.
    Lshade,
    /// CMA-ES with IPOP restarts (Hansen 2016; Auger and Hansen 2005).
    Cmaes,
}

impl Algorithm {
    /// Every algorithm, in a stable order.
    pub const ALL: [Algorithm; 8] = [
        Algorithm::Pso,
        Algorithm::Cgpso,
        Algorithm::Spso,
        Algorithm::De,
        Algorithm::Auto,
        Algorithm::Jade,
        Algorithm::Lshade,
        Algorithm::Cmaes,
    ];

    /// The optimizer that runs this algorithm; `None` for `auto`, a pipeline of stages.
    pub fn optimizer(self) -> Option<Method> {
        match self {
            Algorithm::Pso => Some(Method::Pso),
            Algorithm::Cgpso => Some(Method::Cgpso),
            Algorithm::Spso => Some(Method::Spso),
            Algorithm::De => Some(Method::De),
            Algorithm::Auto => None,
            Algorithm::Jade => Some(Method::Jade),
            Algorithm::Lshade => Some(Method::Lshade),
            Algorithm::Cmaes => Some(Method::Cmaes),
        }
    }

    /// The name used in files and on the command line.
    pub fn name(self) -> &'static str {
        self.optimizer().map_or("auto", Method::name)
    }

    /// Parses a name as written by [`Algorithm::name`].
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|a| a.name() == name)
    }

    /// Every name, comma-separated, in [`Algorithm::ALL`]'s order (for help texts).
    pub fn names() -> String {
        let names: Vec<&str> = Self::ALL.iter().map(|a| a.name()).collect();
        names.join(", ")
    }

    /// The optimizer whose evaluation counts stand for this algorithm's: its own, or PSO's
    /// for `auto`, which spends its budget as it decides.
    fn counted_as(self) -> Method {
        self.optimizer().unwrap_or(Method::Pso)
    }

    /// Evaluations the algorithm spends on its initial population and on each iteration
    /// ([`optim::evaluation_plan`]; `auto` counted like PSO).
    pub fn evaluation_plan(self, settings: &Settings) -> (u64, u64) {
        optim::evaluation_plan(self.counted_as(), settings)
    }

    /// Whether the algorithm always runs to an evaluation budget
    /// ([`optim::budget_driven`]).
    pub fn budget_driven(self) -> bool {
        optim::budget_driven(self.counted_as())
    }

    /// The iterations that fit `budget` ([`optim::iterations_for_budget`]).
    pub fn iterations_for_budget(self, settings: &Settings, budget: u64) -> usize {
        optim::iterations_for_budget(self.counted_as(), settings, budget)
    }
}

impl std::fmt::Display for Algorithm {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_optimizer_is_an_algorithm_and_auto_is_none() {
        for m in Method::ALL {
            let a = Algorithm::from_name(m.name()).expect("an algorithm");
            assert_eq!(a.optimizer(), Some(m));
        }
        assert_eq!(Algorithm::Auto.optimizer(), None);
        assert!(Method::named("auto").is_err());
        assert_eq!(Algorithm::ALL.len(), Method::ALL.len() + 1);
    }

    #[test]
    fn budgets_agree_with_the_optimizer_registry() {
        let s = Settings::published(20, 9);
        for a in Algorithm::ALL {
            let want = match a.optimizer() {
                Some(m) => optim::iterations_for_budget(m, &s, 1000),
                None => optim::iterations_for_budget(Method::Pso, &s, 1000),
            };
            assert_eq!(a.iterations_for_budget(&s, 1000), want, "{a}");
        }
    }
}
