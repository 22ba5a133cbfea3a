//! The core's layers, bottom to top: no module imports from a layer above its own.
//!
//! | layer | modules | what it holds |
//! |---|---|---|
//! | 0 | `error`, `fmt`, `algorithm`, `geo`, `lanes`, `path`, `plane`, `optim` | errors, numbers in messages, the algorithm choice, geodesy, curves, geometry in the plane, the optimizer crate |
//! | 1 | `world` | terrain, threats, obstacles, field outlines, air and flight energy |
//! | 2 | `scenario` | the document, its data, its source, jobs on it |
//! | 3 | `report` | plans, missions and their reports as plain data |
//! | 4 | `model` | the cost models and their encodings |
//! | 5 | `leg` | planning one leg: an optimizer or `auto`, the lattice search |
//! | 6 | `mission` | inspection tours and field coverage |
//! | 7 | `planner` | the front door |
//! | 8 | `compare` | experiments over the front door |

use std::path::Path;

const LAYERS: &[(&str, usize)] = &[
    ("error", 0),
    ("fmt", 0),
    ("algorithm", 0),
    ("geo", 0),
    ("lanes", 0),
    ("path", 0),
    ("plane", 0),
    ("optim", 0),
    ("world", 1),
    ("scenario", 2),
    ("report", 3),
    ("model", 4),
    ("leg", 5),
    ("mission", 6),
    ("planner", 7),
    ("compare", 8),
];

fn layer(module: &str) -> Option<usize> {
    LAYERS.iter().find(|(m, _)| *m == module).map(|&(_, l)| l)
}

/// Every `crate::MODULE` a source text names in code (comments and doc comments aside),
/// with its line number.
fn imports(text: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let code = line.split("//").next().unwrap_or("");
        let mut rest = code;
        while let Some(at) = rest.find("crate::") {
            let before = rest[..at].chars().last();
            rest = &rest[at + "crate::".len()..];
            if before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == ':') {
                continue;
            }
            let name: String = rest
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            if !name.is_empty() {
                out.push((i + 1, name));
            }
        }
        // `use crate::{a, b}` names several modules at once.
        if let Some(group) = code.trim_start().strip_prefix("use crate::{") {
            for part in group.split([',', '}']) {
                let name = part.trim().split("::").next().unwrap_or("");
                if !name.is_empty() && name.chars().all(|c| c.is_alphanumeric() || c == '_') {
                    let name = name.to_string();
                    out.push((i + 1, name));
                }
            }
        }
    }
    out
}

/// The upward imports of a file of `module`: `file:line: module (layer) imports other
/// (layer)`.
fn upward(file: &str, module: &str, text: &str) -> Vec<String> {
    let Some(own) = layer(module) else {
        return vec![format!("{file}: module `{module}` has no layer")];
    };
    imports(text)
        .into_iter()
        .filter_map(|(line, name)| match layer(&name) {
            Some(l) if l > own => Some(format!(
                "{file}:{line}: `{module}` (layer {own}) imports `{name}` (layer {l})"
            )),
            Some(_) => None,
            None => Some(format!("{file}:{line}: `crate::{name}` has no layer")),
        })
        .collect()
}

fn rust_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("readable source folder") {
        let path = entry.expect("entry").path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

#[test]
fn no_module_imports_from_a_higher_layer() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files.sort();
    let mut problems = Vec::new();
    let mut seen = 0;
    for path in &files {
        let rel = path.strip_prefix(&src).expect("under src");
        let first = rel.components().next().expect("a component");
        let module = first
            .as_os_str()
            .to_str()
            .expect("UTF-8")
            .trim_end_matches(".rs")
            .to_string();
        if module == "lib" {
            continue;
        }
        let text = std::fs::read_to_string(path).expect("readable");
        seen += 1;
        problems.extend(upward(&rel.display().to_string(), &module, &text));
    }
    assert!(seen > 30, "only {seen} files read");
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn the_check_sees_an_upward_import() {
    let text = "//! Uses [`crate::planner`] in a doc link only.\nuse crate::path::Point;\nuse crate::{geo, leg::auto};\nfn f() { crate::mission::inspection::plan(); }\n";
    let found = upward("world/x.rs", "world", text);
    assert_eq!(found.len(), 2, "{found:?}");
    assert!(found[0].contains("imports `leg`"), "{found:?}");
    assert!(
        found[1].contains("x.rs:4: `world` (layer 1) imports `mission`"),
        "{found:?}"
    );
    assert!(upward("planner.rs", "planner", text).is_empty());
}
