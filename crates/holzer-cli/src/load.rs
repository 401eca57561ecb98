//! Reading a model file and rendering its errors for a person: file:line:col, the element and field, the
//! reason, and the offending line with a caret.

use holzer::{ModelError, Study};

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
    for d in &e.diagnostics {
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
    out.pop();
    out
}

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
    Ok(options)
}
