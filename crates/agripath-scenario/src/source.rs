//! Where a scenario came from: its location and the SHA-256 of its text and the data files
//! it reads, recorded in every plan ([`ScenarioSource`]).

use sha2::{Digest, Sha256};

use agripath::{ScenarioSource, SourceKind};

use std::path::Path;

use crate::{LoadError, BUILTINS, MAX_SCENARIO_BYTES};

/// Where `arg` (a scenario file, else a built-in name) comes from, with the SHA-256 of its
/// text followed by every data file it names (`terrain.dem.path`, then each
/// `obstacles.scans[i].path`, then each `fields[i].file`, read relative to the scenario's
/// folder).
pub fn source_of(arg: &str) -> Result<ScenarioSource, LoadError> {
    let path = Path::new(arg);
    if path.exists() {
        let io = |p: &Path, source: std::io::Error| LoadError::Io {
            path: p.display().to_string(),
            source,
        };
        let text = agripath_dem::read_limited(path, MAX_SCENARIO_BYTES, "a scenario file")?;
        let absolute = std::fs::canonicalize(path).map_err(|e| io(path, e))?;
        let base = absolute.parent().map(Path::to_path_buf).unwrap_or_default();
        let mut hasher = Sha256::new();
        hasher.update(&text);
        for name in data_files(&String::from_utf8_lossy(&text)) {
            let file = base.join(&name);
            // Streamed, bounded as the readers bound these files.
            let (f, _) = agripath_dem::open_plain(&file)?;
            let mut reader = std::io::Read::take(f, agripath_dem::MAX_GEOTIFF_BYTES);
            std::io::copy(&mut reader, &mut hasher).map_err(|e| io(&file, e))?;
        }
        return Ok(ScenarioSource {
            kind: SourceKind::File,
            location: absolute.display().to_string(),
            digest: hex(&hasher.finalize()),
            overrides: Vec::new(),
        });
    }
    let b = BUILTINS
        .iter()
        .find(|b| b.name == arg)
        .ok_or_else(|| LoadError::NotFound(arg.to_string()))?;
    let mut hasher = Sha256::new();
    hasher.update(b.text.as_bytes());
    for name in data_files(b.text) {
        if let Some((_, bytes)) = b.files.iter().find(|(n, _)| *n == name) {
            hasher.update(bytes);
        }
    }
    Ok(ScenarioSource {
        kind: SourceKind::Builtin,
        location: b.name.to_string(),
        digest: hex(&hasher.finalize()),
        overrides: Vec::new(),
    })
}

/// The source of a scenario given as text (a batch job's inline object), named `at`.
pub fn inline_source(text: &str, at: &str) -> ScenarioSource {
    ScenarioSource {
        kind: SourceKind::Inline,
        location: at.to_string(),
        digest: hex(&Sha256::digest(text.as_bytes())),
        overrides: Vec::new(),
    }
}

/// The data files a scenario's text names, in reading order (none if it does not parse).
fn data_files(text: &str) -> Vec<String> {
    let Ok(doc) = text.parse::<toml::Table>() else {
        return Vec::new();
    };
    let mut out = Vec::new();
    if let Some(p) = doc
        .get("terrain")
        .and_then(|t| t.get("dem"))
        .and_then(|d| d.get("path"))
        .and_then(|p| p.as_str())
    {
        out.push(p.to_string());
    }
    if let Some(scans) = doc
        .get("obstacles")
        .and_then(|o| o.get("scans"))
        .and_then(|s| s.as_array())
    {
        out.extend(
            scans
                .iter()
                .filter_map(|s| s.get("path").and_then(|p| p.as_str()))
                .map(str::to_string),
        );
    }
    if let Some(fields) = doc.get("fields").and_then(|f| f.as_array()) {
        out.extend(
            fields
                .iter()
                .filter_map(|f| f.get("file").and_then(|p| p.as_str()))
                .map(str::to_string),
        );
    }
    out
}

/// The digest a source records for a scenario of digest `digest` (its text and data files)
/// edited by `overrides`: `digest` itself without edits, else the SHA-256 of `digest` and
/// each edit, a line each, so that a saved plan whose recorded edits were changed no
/// longer matches its scenario.
pub fn digest_with(digest: &str, overrides: &[String]) -> String {
    if overrides.is_empty() {
        return digest.to_string();
    }
    let mut hasher = Sha256::new();
    hasher.update(digest.as_bytes());
    for o in overrides {
        hasher.update(b"\n");
        hasher.update(o.as_bytes());
    }
    hex(&hasher.finalize())
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}
