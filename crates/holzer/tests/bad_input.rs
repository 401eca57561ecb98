//! The bad-input catalogue: every file in `tests/bad/` is a model that must be rejected with a clear message.
//!
//! Each file starts with comment lines that state what is expected:
//!
//! ```toml
//! # expect: unknown field `stifness`
//! # line: 9
//! ```
//!
//! `expect:` is a substring of the rendered error (`err.to_string()`; may be given more than once, all must
//! appear); `line:` (optional) is the line the first diagnostic must point at. Loading must fail, name the
//! file, and never panic. Loading is `Study::from_toml`: parsing, validation, assembly and the checks of
//! `[simulation]` against the assembled system.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

use holzer::Study;

/// What a bad file's header promises.
struct Expectation {
    expect: Vec<String>,
    line: Option<usize>,
}

/// Reads the `# expect:` and `# line:` comments of the leading comment block.
fn expectation(path: &Path, text: &str) -> Expectation {
    let mut expect = Vec::new();
    let mut line = None;
    for l in text.lines() {
        let Some(comment) = l.trim_start().strip_prefix('#') else {
            break;
        };
        let comment = comment.trim();
        if let Some(e) = comment.strip_prefix("expect:") {
            expect.push(e.trim().to_string());
        } else if let Some(n) = comment.strip_prefix("line:") {
            let n = n.trim();
            line = Some(n.parse().unwrap_or_else(|_| panic!("{}: bad `# line: {n}`", path.display())));
        }
    }
    assert!(
        !expect.is_empty() && expect.iter().all(|e| !e.is_empty()),
        "{}: the header needs a non-empty `# expect:` line",
        path.display()
    );
    Expectation { expect, line }
}

fn bad_files() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/bad");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    files
}

/// Checks one file; `Err` says what is wrong with its handling.
fn check(path: &Path) -> Result<(), String> {
    // The full path, as the command line passes it: files a model names are found relative to it.
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read: {e}"))?;
    let want = expectation(path, &text);
    let result = catch_unwind(AssertUnwindSafe(|| Study::from_toml(&text, &name)))
        .map_err(|_| "Study::from_toml panicked".to_string())?;
    let err = match result {
        Ok(_) => return Err("accepted, but it is a bad model".to_string()),
        Err(holzer::Error::Model(e)) => e,
        Err(e) => return Err(format!("rejected without a location: {e}")),
    };
    let rendered = err.to_string();
    let mut problems = Vec::new();
    for e in &want.expect {
        if !rendered.contains(e.as_str()) {
            problems.push(format!("the error does not contain {e:?}"));
        }
    }
    if !rendered.starts_with(&name) || !rendered.lines().all(|l| l.starts_with(&name)) {
        problems.push(format!("not every line of the error names the file {name:?}"));
    }
    let first = err.diagnostics.first();
    if first.is_none() {
        problems.push("the error has no diagnostics".to_string());
    }
    if let (Some(line), Some(d)) = (want.line, first) {
        match err.location(d) {
            Some(loc) if loc.line == line => {}
            Some(loc) => problems.push(format!("the first diagnostic points at line {}, expected {line}", loc.line)),
            None => problems.push(format!("the first diagnostic has no location, expected line {line}")),
        }
    }
    if problems.is_empty() {
        Ok(())
    } else {
        Err(format!("{}\n  got:\n    {}", problems.join("; "), rendered.replace('\n', "\n    ")))
    }
}

#[test]
fn every_bad_model_is_rejected_with_a_clear_message() {
    let files = bad_files();
    assert!(files.len() >= 20, "the catalogue should hold at least 20 bad models, found {}", files.len());
    let failures: Vec<String> = files
        .iter()
        .filter_map(|p| check(p).err().map(|e| format!("{}: {e}", p.file_name().unwrap().to_string_lossy())))
        .collect();
    assert!(
        failures.is_empty(),
        "{} of {} bad models are not handled as expected:\n{}",
        failures.len(),
        files.len(),
        failures.join("\n")
    );
}

/// Unknown fields do not hide each other nor the value errors elsewhere, and each names its element by its
/// name where the table has one (issue 15).
#[test]
fn every_unknown_field_and_value_error_at_once() {
    let text = "[[inertia]]\nname = \"a\"\ninertia = 1.0\n[[inertia]]\nname = \"b\"\ninertai = 2.0\n\
                [[shaft]]\nname = \"nose\"\nbetween = [\"a\", \"b\"]\nstifness = 1e4\nlenght = 3\n\
                [[shaft]]\nbetween = [\"a\", \"b\"]\nstiffness = -4\n";
    let e = holzer::Model::from_toml(text, "all.toml").unwrap_err();
    let lines: Vec<String> = e.diagnostics.iter().map(|d| e.render_line(d)).collect();
    assert_eq!(lines.len(), 4, "{lines:#?}");
    assert!(lines[0].contains("all.toml:6:1: inertia 'b'") && lines[0].contains("did you mean `inertia`"));
    assert!(lines[1].contains(":10:1: shaft 'nose'") && lines[1].contains("did you mean `stiffness`"));
    assert!(lines[2].contains(":11:1: shaft 'nose'") && lines[2].contains("`lenght`"));
    assert!(lines[3].contains(":14:13: shaft 'a-b'") && lines[3].contains("must be positive"));
}
