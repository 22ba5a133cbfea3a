//! What a face asks to plan ([`Request`]): a scenario by name, path or inline document, the
//! `KEY=VALUE` edits on it, the planner settings given as flags or keyword arguments, and
//! the algorithm and seed. The command line, `batch` and the Python package all turn their
//! arguments into a request and get the loaded scenario or the [`Planner`] from it, so a
//! scenario is resolved, edited and recorded one way whichever face asked.

use std::path::PathBuf;

use agripath::{Algorithm, InvalidScenario, Loaded, Planner};

use crate::LoadError;

/// Where a request's scenario comes from.
#[derive(Debug, Clone)]
pub enum Input {
    /// A built-in scenario's name or a scenario file's path, as the command line takes it.
    Named(String),
    /// A scenario document given inline as TOML text (a batch job's object, a Python dict):
    /// `name` names it in errors, `at` says where it was given (recorded as its source),
    /// relative data paths are read from `base`.
    Inline {
        /// The document.
        toml: String,
        /// Its name in error messages.
        name: String,
        /// Where it was given (`jobs.jsonl:3`, `<dict>`).
        at: String,
        /// The folder its relative paths start from.
        base: Option<PathBuf>,
    },
    /// A scenario already loaded (a batch run shares its named scenarios).
    Loaded(Box<Loaded>),
}

/// Planner settings that stand for scenario keys (`--particles` is
/// `planner.particles=N`), applied after the `set` edits and recorded with them.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Settings {
    /// `planner.particles`.
    pub particles: Option<usize>,
    /// `planner.iterations`.
    pub iterations: Option<usize>,
    /// `planner.control_points`.
    pub control_points: Option<usize>,
    /// `planner.sample_spacing_m`.
    pub sample_spacing_m: Option<f64>,
    /// `planner.time_limit_s`.
    pub time_limit_s: Option<f64>,
}

/// A scenario to plan, the edits on it, and what to run.
#[derive(Debug, Clone)]
pub struct Request {
    /// The scenario.
    pub input: Input,
    /// `KEY=VALUE` edits (`--set`, a batch job's `set`), applied in order.
    pub set: Vec<String>,
    /// Settings applied after `set`.
    pub settings: Settings,
    /// The algorithm instead of the scenario's.
    pub algorithm: Option<Algorithm>,
    /// The seed instead of the scenario's.
    pub seed: Option<u64>,
}

/// Why a request gives no scenario or no planner.
#[derive(Debug, thiserror::Error)]
pub enum RequestError {
    /// The scenario could not be read or is not valid.
    #[error(transparent)]
    Scenario(LoadError),
    /// An edit of `set` is malformed or makes the scenario invalid.
    #[error(transparent)]
    Set(LoadError),
    /// The edited scenario (with its settings) is not valid; `name` is the scenario asked
    /// for.
    #[error("{name}: {}", lines(.error))]
    Invalid {
        /// The scenario as asked for.
        name: String,
        /// Every problem.
        error: InvalidScenario,
    },
}

fn lines(e: &InvalidScenario) -> String {
    let lines: Vec<String> = e.errors.iter().map(|x| x.to_string()).collect();
    lines.join("\n")
}

impl Request {
    /// The request for `input` as it is: no edits, the scenario's algorithm and seed.
    pub fn new(input: Input) -> Self {
        Self {
            input,
            set: Vec::new(),
            settings: Settings::default(),
            algorithm: None,
            seed: None,
        }
    }

    /// The scenario's name as asked for (in error messages).
    pub fn name(&self) -> &str {
        match &self.input {
            Input::Named(name) => name,
            Input::Inline { name, .. } => name,
            Input::Loaded(l) => &l.name,
        }
    }

    /// The scenario, loaded with its files' data (a named one with its source; an inline
    /// one with an inline source), `set` applied, then the settings, the algorithm and the
    /// seed; the source records `set` and the settings as `KEY=VALUE` edits in that order.
    pub fn loaded(&self) -> Result<Loaded, RequestError> {
        let set =
            |base: &Loaded| crate::apply_overrides(base, &self.set).map_err(RequestError::Set);
        let mut scenario = match &self.input {
            Input::Named(name) => {
                set(&crate::resolve_sourced(name).map_err(RequestError::Scenario)?)?
            }
            Input::Inline {
                toml,
                name,
                at,
                base,
            } => {
                let mut l =
                    crate::parse_in(toml, name, base.as_deref()).map_err(RequestError::Scenario)?;
                l.source = Some(crate::inline_source(toml, at));
                set(&l)?
            }
            Input::Loaded(l) => set(l)?,
        };
        let mut recorded = self.set.clone();
        let p = &mut scenario.planner;
        let s = self.settings;
        if let Some(n) = s.particles {
            p.particles = n;
            recorded.push(format!("planner.particles={n}"));
        }
        if let Some(n) = s.iterations {
            p.iterations = n;
            recorded.push(format!("planner.iterations={n}"));
        }
        if let Some(n) = s.control_points {
            p.control_points = n;
            recorded.push(format!("planner.control_points={n}"));
        }
        if let Some(v) = s.sample_spacing_m {
            p.sample_spacing_m = v;
            recorded.push(format!("planner.sample_spacing_m={v:?}"));
        }
        if let Some(t) = s.time_limit_s {
            p.time_limit_s = Some(t);
            recorded.push(format!("planner.time_limit_s={t:?}"));
        }
        if let Some(a) = self.algorithm {
            p.algorithm = a;
        }
        if let Some(seed) = self.seed {
            p.seed = seed;
        }
        if let Some(source) = &mut scenario.source {
            // The digest of the text and files as loaded (a source with no edits yet: a
            // named scenario's, an inline one's, a batch's shared one), then of the edits.
            source.digest = crate::source::digest_with(&source.digest, &recorded);
            source.overrides = recorded;
        }
        Ok(scenario)
    }

    /// The planner of [`Request::loaded`]'s scenario (validated, its cost model built).
    pub fn planner(&self) -> Result<Planner, RequestError> {
        let scenario = self.loaded()?;
        Planner::new(scenario).map_err(|error| RequestError::Invalid {
            name: self.name().to_string(),
            error,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edits_are_applied_and_recorded_in_order() {
        let mut r = Request::new(Input::Named("paper".into()));
        r.set = vec!["planner.c1=2.0".into()];
        r.settings.particles = Some(7);
        r.settings.sample_spacing_m = Some(40.0);
        r.algorithm = Some(Algorithm::Pso);
        r.seed = Some(9);
        let l = r.loaded().expect("loads");
        assert_eq!(l.planner.particles, 7);
        assert_eq!(l.planner.c1, 2.0);
        assert_eq!(l.planner.sample_spacing_m, 40.0);
        assert_eq!((l.planner.algorithm, l.planner.seed), (Algorithm::Pso, 9));
        let source = l.source.as_ref().expect("a source");
        assert_eq!(
            source.overrides,
            [
                "planner.c1=2.0",
                "planner.particles=7",
                "planner.sample_spacing_m=40.0"
            ]
        );
    }

    #[test]
    fn an_inline_scenario_carries_an_inline_source() {
        let toml = crate::builtin_text("paper").expect("built-in");
        let r = Request::new(Input::Inline {
            toml: toml.into(),
            name: "<dict>".into(),
            at: "<dict>".into(),
            base: None,
        });
        let source = r.loaded().expect("loads").source.expect("a source");
        assert_eq!(source.kind, agripath::SourceKind::Inline);
        assert_eq!(source.location, "<dict>");
    }

    #[test]
    fn errors_say_which_part_failed() {
        let missing = Request::new(Input::Named("no-such-scenario".into()));
        assert!(matches!(missing.loaded(), Err(RequestError::Scenario(_))));
        let mut bad_set = Request::new(Input::Named("paper".into()));
        bad_set.set = vec!["planner.particles".into()];
        assert!(matches!(bad_set.loaded(), Err(RequestError::Set(_))));
        let mut bad = Request::new(Input::Named("paper".into()));
        bad.settings.particles = Some(0);
        let e = bad.planner().expect_err("0 particles");
        assert_eq!(
            e.to_string(),
            "paper: `planner.particles` must be between 2 and 100000, got 0"
        );
    }
}
