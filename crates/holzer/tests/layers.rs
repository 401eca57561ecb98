//! The layer rule of docs/architecture.md: a library module uses only modules of its own layer or below.
//!
//! units, error -> tree -> model -> system, places -> analyses -> study, where the analyses are ordered
//! too: modal -> campbell, excitation, signal -> forced -> transient. A `crate::<module>` path in code (a
//! `use` line or a path in an expression; comments and doc links aside) to a higher module is a violation.

use std::path::{Path, PathBuf};

/// Rank of each top-level module; a module may name modules of lower or equal rank only.
const LAYERS: &[(&str, u32)] = &[
    ("units", 0),
    ("error", 0),
    ("tree", 1),
    ("frame", 1),
    ("model", 2),
    ("system", 3),
    ("places", 4),
    ("modal", 5),
    ("bearings", 6),
    ("campbell", 6),
    ("excitation", 6),
    ("signal", 6),
    ("forced", 7),
    ("transient", 8),
    ("calibrate", 8),
    ("study", 9),
    ("variants", 10),
    ("cases", 10),
    ("tune", 10),
];

fn rank(module: &str) -> Option<u32> {
    LAYERS.iter().find(|(m, _)| *m == module).map(|(_, r)| *r)
}

fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            sources(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

#[test]
fn no_module_uses_a_higher_layer() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    sources(&src, &mut files);
    let mut violations = Vec::new();
    let mut checked = 0;
    for file in &files {
        let rel = file.strip_prefix(&src).unwrap();
        let first = rel.components().next().unwrap().as_os_str().to_string_lossy().trim_end_matches(".rs").to_string();
        if first == "lib" {
            continue;
        }
        let own = rank(&first).unwrap_or_else(|| panic!("{}: module '{first}' has no layer in LAYERS", rel.display()));
        let text = std::fs::read_to_string(file).unwrap();
        // Comments (doc links included) may point anywhere; code may not.
        for (n, line) in text.lines().enumerate().filter(|(_, l)| !l.trim_start().starts_with("//")) {
            let mut rest = line;
            while let Some(i) = rest.find("crate::") {
                rest = &rest[i + "crate::".len()..];
                let name: String = rest.chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect();
                checked += 1;
                // Re-exports at the crate root (crate::Error, crate::System, ...) are of their own module.
                let target = match name.as_str() {
                    "Error" | "ModelError" => "error",
                    "Model" => "model",
                    "System" => "system",
                    "Study" => "study",
                    other => other,
                };
                if let Some(r) = rank(target) {
                    if r > own {
                        violations.push(format!("{}:{}: {first} uses crate::{name}", rel.display(), n + 1));
                    }
                }
            }
        }
    }
    assert!(checked > 100, "only {checked} crate:: paths found: is the source tree where expected?");
    assert!(violations.is_empty(), "modules that use a higher layer:\n{}", violations.join("\n"));
}
