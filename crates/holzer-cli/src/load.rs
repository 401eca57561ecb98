//! Reading a model file and rendering its errors for a person: file:line:col, the element and field, the
//! reason, and the offending line with a caret.

use std::path::{Path, PathBuf};

use holzer::model::engine::PressureSource;
use holzer::{Model, ModelError, Study};

use crate::render::output::Input;
use crate::{Failure, ModelArgs, SelectArgs};

/// Reads, validates and assembles the model named on the command line (reduced to `--reference`). Its
/// plausibility warnings go to standard error, or fail the command with `--strict`.
pub fn study(args: &ModelArgs) -> Result<Study, Failure> {
    let study = Study::from_file(&args.model)?;
    if let Some(w) = study.model().warning_report() {
        if args.strict {
            return Err(Failure::Input(render_model_error(&w) + " (plausibility warnings are errors with --strict)"));
        }
        eprintln!("{}", render_diagnostics(&w, "warning"));
    }
    Ok(match args.reference.as_deref() {
        Some(node) => study.with_reference(node)?,
        None => study,
    })
}

/// Refuses, before the analysis, outputs that are no place for a file or that would replace one of the
/// files the model `study` was read from (see [`crate::render::output::check_outputs`]); `more` are the
/// command's other inputs.
pub fn check_outputs(
    args: &ModelArgs,
    study: &Study,
    outputs: &[Option<&Path>],
    more: Vec<Input>,
) -> Result<(), Failure> {
    let mut inputs = model_inputs(&args.model, study.model());
    inputs.extend(more);
    crate::render::output::check_outputs(outputs, &inputs)
}

/// The model file and the files it names: pressure curves and load torque series, relative to its folder
/// as the library reads them.
fn model_inputs(path: &Path, model: &Model) -> Vec<Input> {
    let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let mut inputs = vec![Input { what: "model file", path: path.to_path_buf() }];
    if let Some(PressureSource::Measured(curves)) = model.engine.as_ref().map(|e| &e.spec().pressure) {
        inputs.extend(curves.iter().map(|c| Input { what: "pressure curve", path: base.join(&c.source) }));
    }
    inputs.extend(
        model
            .couplings
            .iter()
            .filter_map(|c| c.rating.as_ref().and_then(|r| r.catalogue.as_ref()))
            .map(|f| Input { what: "coupling catalogue", path: base.join(f) }),
    );
    inputs.extend(
        model
            .main_bearings
            .iter()
            .filter_map(|b| b.table.as_ref())
            .map(|(p, _)| Input { what: "bearing table", path: base.join(p) }),
    );
    let text = model.source.as_ref().map(|s| s.text.as_str()).unwrap_or_default();
    inputs.extend(load_files(text).into_iter().map(|f| Input { what: "load torque file", path: base.join(f) }));
    inputs
}

/// The `file` of every `[[simulation.load]]`: the validated model keeps the series but not the file's name,
/// so it is read from the model's text (valid TOML, since the model was read from it).
fn load_files(text: &str) -> Vec<PathBuf> {
    let Ok(doc) = text.parse::<toml::Table>() else { return Vec::new() };
    let loads = doc.get("simulation").and_then(|s| s.get("load")).and_then(|l| l.as_array());
    loads.into_iter().flatten().filter_map(|l| l.get("file")?.as_str().map(PathBuf::from)).collect()
}

/// All diagnostics, each with the line it points at, and a count.
pub fn render_model_error(e: &ModelError) -> String {
    let mut out = render_diagnostics(e, "error");
    let n = e.diagnostics.len();
    out.push_str(&format!("\n{n} problem{} in {}", if n == 1 { "" } else { "s" }, e.source_name));
    out
}

/// Each diagnostic as `<kind>: file:line:col: element: field: message`, with the line and a caret.
fn render_diagnostics(e: &ModelError, kind: &str) -> String {
    let mut out = String::new();
    for d in e.diagnostics.iter().take(SHOWN) {
        out.push_str(kind);
        out.push_str(": ");
        out.push_str(&e.render_line(d));
        out.push('\n');
        if let (Some(loc), Some(line)) = (e.location(d), e.line_text(d)) {
            let gutter = format!("{:>5} | ", loc.line);
            out.push_str(&format!("{gutter}{line}\n"));
            out.push_str(&format!("{}^\n", " ".repeat(gutter.len() + loc.column - 1)));
        }
    }
    if e.diagnostics.len() > SHOWN {
        out.push_str(&format!("... and {} more {kind}s\n", e.diagnostics.len() - SHOWN));
    }
    out.pop();
    out
}

/// Diagnostics shown with their lines; the rest are counted (a generated model can have thousands).
const SHOWN: usize = 25;

/// Modal options from the command line.
pub fn modal_options(s: &SelectArgs) -> Result<holzer::modal::ModalOptions, Failure> {
    use holzer::modal::Method;
    if let Some(f) = s.max_frequency {
        if !(f.is_finite() && f > 0.0) {
            return Err(Failure::Input(format!("error: --max-frequency must be a positive number of Hz, got {f}")));
        }
    }
    if s.modes == Some(0) {
        return Err(Failure::Input("error: --modes must be at least 1".into()));
    }
    let mut options = holzer::modal::ModalOptions::default().method(match s.method {
        crate::MethodArg::Auto => Method::Auto,
        crate::MethodArg::Dense => Method::Dense,
        crate::MethodArg::Tridiagonal => Method::Tridiagonal,
        crate::MethodArg::Bisection => Method::Bisection,
    });
    options.max_modes = s.modes;
    options.max_frequency_hz = s.max_frequency;
    options.torsional_only = s.torsional;
    Ok(options)
}
