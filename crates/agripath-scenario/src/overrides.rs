//! `KEY=VALUE` edits of a loaded scenario (`--set`), the data of unchanged keys carried
//! over.

use std::path::Path;

use agripath::{Loaded, SourceKind};
use toml_edit::Value;

use crate::{parse_source, to_toml, Diagnostic, Files, LoadError, BUILTINS};

/// Applies `KEY=VALUE` overrides (`planner.c1=2.0`, `uav.min_agl_m=60`,
/// `planner.mutation="multiplicative"`, `terrain.dem.path="other.tif"`) to a scenario's
/// document and validates the result. `VALUE` is a TOML value; a bare word that is not one
/// is taken as a string. Errors name the override. The data of files whose keys did not
/// change is carried over; a DEM or scan whose keys changed is read again (relative to the
/// scenario file's folder, or from the program for a built-in's own files).
pub fn apply_overrides(scenario: &Loaded, overrides: &[String]) -> Result<Loaded, LoadError> {
    if overrides.is_empty() {
        return Ok(scenario.clone());
    }
    let fail = |i: usize, key: Option<String>, message: String| LoadError::Invalid {
        source_name: format!("--set {}", overrides[i]),
        diagnostics: vec![Diagnostic {
            line: None,
            column: None,
            key,
            message,
        }],
    };
    let text = to_toml(&scenario.scenario).map_err(|e| fail(0, None, e.to_string()))?;
    let mut doc: toml_edit::DocumentMut = text
        .parse()
        .map_err(|e: toml_edit::TomlError| fail(0, None, e.to_string()))?;
    // The tables the edits make anew (a key of a table the scenario lacks), for the message
    // when such a table then misses a key of its own.
    let mut created: Vec<String> = Vec::new();
    for (i, o) in overrides.iter().enumerate() {
        let Some((key, raw)) = o.split_once('=') else {
            return Err(fail(i, None, "expected KEY=VALUE".into()));
        };
        let key = key.trim();
        let raw = raw.trim();
        let value: Value = match raw.parse::<Value>() {
            Ok(v) => v,
            Err(_) => Value::from(raw),
        };
        let parts: Vec<&str> = key.split('.').collect();
        if parts.iter().any(|p| p.is_empty()) {
            return Err(fail(i, Some(key.into()), "is not a dotted key path".into()));
        }
        let mut table = doc.as_table_mut();
        for (k, part) in parts[..parts.len() - 1].iter().enumerate() {
            if !table.contains_key(part) {
                created.push(parts[..=k].join("."));
            }
            let entry = table
                .entry(part)
                .or_insert(toml_edit::Item::Table(toml_edit::Table::new()));
            table = match entry.as_table_mut() {
                Some(t) => t,
                None => {
                    return Err(fail(
                        i,
                        Some(key.into()),
                        format!("`{part}` is not a table (arrays of tables cannot be set here)"),
                    ))
                }
            };
        }
        table.insert(parts[parts.len() - 1], toml_edit::value(value));
    }
    let text = doc.to_string();
    let base = match &scenario.source {
        Some(src) if src.kind == SourceKind::File => {
            Path::new(&src.location).parent().map(Path::to_path_buf)
        }
        _ => None,
    };
    let embedded = match &scenario.source {
        Some(src) if src.kind == SourceKind::Builtin => BUILTINS
            .iter()
            .find(|b| b.name == src.location)
            .map_or(&[][..], |b| b.files),
        _ => &[],
    };
    let files = Files::Carried {
        old: scenario,
        base: base.as_deref(),
        embedded,
    };
    let mut loaded = parse_source(&text, "--set", &files).map_err(|e| match e {
        LoadError::Invalid { diagnostics, .. } => LoadError::Invalid {
            source_name: "--set".into(),
            diagnostics: diagnostics
                .into_iter()
                .map(|d| match (&d.key, created.last()) {
                    (None, Some(t)) if d.message.starts_with("missing field") => Diagnostic {
                        line: None,
                        column: None,
                        key: Some(t.clone()),
                        message: format!(
                            "{} in the table [{t}], which the scenario lacks and --set makes anew; set that key too (another --set) or add [{t}] to the scenario file",
                            d.message
                        ),
                    },
                    _ => Diagnostic {
                        line: None,
                        column: None,
                        ..d
                    },
                })
                .collect(),
        },
        other => other,
    })?;
    loaded.source = scenario.source.clone();
    Ok(loaded)
}
