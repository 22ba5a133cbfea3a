//! Where a scenario came from: recorded in every plan, so that the plan alone is enough to
//! export it later (the loader fills it in; the core only carries it).

use serde::{Deserialize, Serialize};

/// Where a scenario came from, recorded in every plan so that the plan alone is enough to
/// export it later (the loader fills it in; the core only carries it).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct ScenarioSource {
    /// What `location` is.
    pub kind: SourceKind,
    /// The file's absolute path, the built-in's name, or where an inline scenario was
    /// given (`jobs.jsonl:3`).
    pub location: String,
    /// SHA-256 (hex) of the scenario's text followed by every data file it read (elevation
    /// model, radar scans, field outlines), in the order read; with `overrides`, the SHA-256
    /// of that and each override (`agripath_scenario::digest_with`).
    pub digest: String,
    /// The `KEY=VALUE` edits applied after loading (`--set` and the flags that stand for
    /// keys), in order.
    #[serde(default)]
    pub overrides: Vec<String>,
}

/// The kinds of [`ScenarioSource`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SourceKind {
    /// A scenario file on disk.
    File,
    /// A built-in scenario, by name.
    Builtin,
    /// A scenario given inline (a batch job's object); it cannot be read again.
    Inline,
}
