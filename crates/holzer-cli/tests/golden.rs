//! Golden outputs: every command on every bundled example, compared with the recorded output in
//! `tests/golden/` (numbers to 1e-9 relative, text exactly). A refactoring must leave them unchanged.
//!
//! `HOLZER_BLESS=1 cargo test -p holzer-cli --test golden` records the current outputs (review the diff).

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Shell-like words: spaces separate, single quotes group.
fn words(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut quoted = false;
    let mut any = false;
    for ch in line.chars() {
        match ch {
            '\'' => {
                quoted = !quoted;
                any = true;
            }
            ' ' if !quoted => {
                if any {
                    out.push(std::mem::take(&mut cur));
                    any = false;
                }
            }
            c => {
                cur.push(c);
                any = true;
            }
        }
    }
    if any {
        out.push(cur);
    }
    out
}

fn run(args: &[String]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_holzer")).args(args).current_dir(root()).output().expect("run holzer");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn close(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() <= 1e-9 * a.abs().max(b.abs()) || (a - b).abs() < 1e-300
}

fn same_json(a: &serde_json::Value, b: &serde_json::Value, path: &str) -> Result<(), String> {
    use serde_json::Value as V;
    match (a, b) {
        (V::Number(x), V::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            if close(x, y) {
                Ok(())
            } else {
                Err(format!("{path}: {x} vs recorded {y}"))
            }
        }
        (V::Array(x), V::Array(y)) => {
            if x.len() != y.len() {
                return Err(format!("{path}: {} items vs recorded {}", x.len(), y.len()));
            }
            x.iter().zip(y).enumerate().try_for_each(|(i, (p, q))| same_json(p, q, &format!("{path}[{i}]")))
        }
        (V::Object(x), V::Object(y)) => {
            let kx: Vec<_> = x.keys().collect();
            let ky: Vec<_> = y.keys().collect();
            if kx != ky {
                return Err(format!("{path}: keys {kx:?} vs recorded {ky:?}"));
            }
            x.iter().try_for_each(|(k, v)| same_json(v, &y[k], &format!("{path}.{k}")))
        }
        _ => {
            if a == b {
                Ok(())
            } else {
                Err(format!("{path}: {a} vs recorded {b}"))
            }
        }
    }
}

/// Text with numbers compared to 1e-9: tokens split at separators, numeric tokens compared as numbers.
fn same_text(a: &str, b: &str) -> Result<(), String> {
    let la: Vec<&str> = a.lines().collect();
    let lb: Vec<&str> = b.lines().collect();
    if la.len() != lb.len() {
        return Err(format!("{} lines vs recorded {}", la.len(), lb.len()));
    }
    for (n, (x, y)) in la.iter().zip(&lb).enumerate() {
        if x == y {
            continue;
        }
        let tx: Vec<&str> = x.split([',', ' ']).collect();
        let ty: Vec<&str> = y.split([',', ' ']).collect();
        let ok = tx.len() == ty.len()
            && tx
                .iter()
                .zip(&ty)
                .all(|(p, q)| p == q || matches!((p.parse::<f64>(), q.parse::<f64>()), (Ok(u), Ok(v)) if close(u, v)));
        if !ok {
            return Err(format!("line {}:\n  now:      {x}\n  recorded: {y}", n + 1));
        }
    }
    Ok(())
}

#[test]
fn outputs_match_the_recorded_ones() {
    let dir = root().join("crates/holzer-cli/tests/golden");
    let cases = std::fs::read_to_string(dir.join("cases.txt")).expect("cases.txt");
    let tmp = std::env::temp_dir().join(format!("holzer-golden-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let bless = std::env::var_os("HOLZER_BLESS").is_some();
    let mut failures = Vec::new();
    let mut count = 0;
    for line in cases.lines().map(str::trim).filter(|l| !l.is_empty() && !l.starts_with('#')) {
        let line = line.replace("{tmp}", &tmp.display().to_string());
        if let Some(setup) = line.strip_prefix('!') {
            let (ok, _, err) = run(&words(setup));
            assert!(ok, "setup `{setup}` failed: {err}");
            continue;
        }
        let (name, args) = line.split_once('|').expect("name | args");
        let (name, args) = (name.trim(), words(args.trim()));
        let (ok, stdout, stderr) = run(&args);
        // The temporary folder's name changes from run to run.
        let stdout = stdout.replace(&tmp.display().to_string(), "{tmp}");
        if !ok {
            failures.push(format!("{name}: exit failure: {stderr}"));
            continue;
        }
        count += 1;
        let file: &Path = &dir.join(name);
        if bless {
            std::fs::write(file, &stdout).unwrap();
            continue;
        }
        let Ok(recorded) = std::fs::read_to_string(file) else {
            failures.push(format!("{name}: no recorded output (run with HOLZER_BLESS=1)"));
            continue;
        };
        let result = if name.ends_with(".json") {
            let now: serde_json::Value = serde_json::from_str(&stdout).map_err(|e| e.to_string()).unwrap_or_default();
            let rec: serde_json::Value = serde_json::from_str(&recorded).expect("recorded JSON");
            same_json(&now, &rec, "$")
        } else {
            same_text(&stdout, &recorded)
        };
        if let Err(e) = result {
            failures.push(format!("{name}: {e}"));
        }
    }
    let _ = std::fs::remove_dir_all(&tmp);
    assert!(count > 100, "only {count} cases ran");
    assert!(failures.is_empty(), "{} of {count} outputs changed:\n{}", failures.len(), failures.join("\n"));
}
