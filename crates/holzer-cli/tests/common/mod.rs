//! Helpers shared by the command-line tests: run the `holzer` binary from the workspace root.

use std::path::PathBuf;
use std::process::{Command, Output};

/// Runs `holzer` with `args` in the workspace root (the examples' paths are relative to it).
pub fn holzer(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_holzer")).args(args).current_dir(root()).output().expect("run holzer")
}

/// The workspace root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Runs `holzer`, which must succeed, and parses its standard output as JSON.
pub fn json(args: &[&str]) -> serde_json::Value {
    let out = holzer(args);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).expect("valid JSON")
}
