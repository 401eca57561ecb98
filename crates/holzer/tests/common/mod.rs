//! Helpers shared by the library's test files (each test file is its own crate and uses what it needs).
#![allow(dead_code)]

use std::f64::consts::PI;

use holzer::transient::Traces;
use holzer::{Model, System};

/// One rpm in rad/s.
pub const RPM: f64 = PI / 30.0;

/// The model of `text` and its system at the default reference; panics with the rendered error.
pub fn model(text: &str) -> (Model, System) {
    let model = Model::from_toml(text, "test").unwrap_or_else(|e| panic!("{e}"));
    let system = System::new(&model, None).unwrap_or_else(|e| panic!("{e}"));
    (model, system)
}

/// The values of a recorded trace; panics when it was not recorded.
pub fn values<'a>(r: &'a Traces, quantity: &str, at: &str) -> &'a [f64] {
    &r.find(quantity, at).unwrap_or_else(|| panic!("no {quantity}@{at}")).values
}

/// Node names `n0`, `n1`, ... map to 0, 1, ...
pub fn node_index(name: &str) -> Option<usize> {
    name.strip_prefix('n').and_then(|k| k.parse().ok())
}
