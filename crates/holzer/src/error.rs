//! Errors: bad input (with the place in the model file) and analyses that cannot be carried out.

use std::fmt;
use std::ops::Range;

/// One problem found in a model: what is wrong, in which element and field, and where in the file.
#[derive(Clone, Debug, PartialEq)]
pub struct Diagnostic {
    /// The element, e.g. `shaft 'coupling'` or `inertia #3`; empty for the file as a whole.
    pub element: String,
    /// The field, e.g. `stiffness`; empty where the problem is not one field's.
    pub field: String,
    /// What is wrong and what was expected.
    pub message: String,
    /// Byte range in the model text, where the parser knows it.
    pub span: Option<Range<usize>>,
}

impl Diagnostic {
    pub(crate) fn new(element: impl Into<String>, field: impl Into<String>, message: impl Into<String>) -> Self {
        Diagnostic { element: element.into(), field: field.into(), message: message.into(), span: None }
    }
    pub(crate) fn at(mut self, span: Option<Range<usize>>) -> Self {
        self.span = span;
        self
    }
}

/// A line and column (both from 1) in a text.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Location {
    /// Line, from 1.
    pub line: usize,
    /// Column in characters, from 1.
    pub column: usize,
}

/// The line and column of a byte offset in `text`.
pub fn locate(text: &str, offset: usize) -> Location {
    let offset = boundary(text, offset);
    // Bytes, not chars: a model with thousands of diagnostics locates each in one vectorised pass.
    let before = &text.as_bytes()[..offset];
    let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
    let line_start = before.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
    Location { line, column: text[line_start..offset].chars().count() + 1 }
}

/// `offset` clamped to `text` and moved back to a char boundary.
fn boundary(text: &str, offset: usize) -> usize {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    offset
}

/// A model that could not be read: every problem found, with the text to locate them in.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelError {
    /// The file name (or other label) the model came from.
    pub source_name: String,
    /// The model text, for locating spans.
    pub source_text: String,
    /// The problems, in file order where known.
    pub diagnostics: Vec<Diagnostic>,
}

impl ModelError {
    /// Line and column of a diagnostic, where its span is known.
    pub fn location(&self, d: &Diagnostic) -> Option<Location> {
        d.span.as_ref().map(|s| locate(&self.source_text, s.start))
    }

    /// The text of the line a diagnostic points at, where known.
    pub fn line_text(&self, d: &Diagnostic) -> Option<&str> {
        let text = &self.source_text;
        let offset = boundary(text, d.span.as_ref()?.start);
        let start = text[..offset].rfind('\n').map_or(0, |i| i + 1);
        let end = text[offset..].find('\n').map_or(text.len(), |i| offset + i);
        Some(text[start..end].trim_end_matches('\r'))
    }

    /// One line per diagnostic: `file:line:col: element: field: message`.
    pub fn render_line(&self, d: &Diagnostic) -> String {
        let mut s = self.source_name.clone();
        if let Some(loc) = self.location(d) {
            s.push_str(&format!(":{}:{}", loc.line, loc.column));
        }
        s.push_str(": ");
        if !d.element.is_empty() {
            s.push_str(&d.element);
            s.push_str(": ");
        }
        if !d.field.is_empty() {
            s.push_str(&format!("field '{}': ", d.field));
        }
        s.push_str(&d.message);
        s
    }
}

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, d) in self.diagnostics.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            write!(f, "{}", self.render_line(d))?;
        }
        Ok(())
    }
}

impl std::error::Error for ModelError {}

/// Every error the library returns.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The model (or an option given with it) is invalid.
    #[error("{0}")]
    Model(#[from] ModelError),
    /// An option of an analysis is invalid (e.g. an unknown reference node).
    #[error("{0}")]
    Input(String),
    /// The analysis cannot be carried out for this system (e.g. singular, no convergence).
    #[error("{0}")]
    Analysis(String),
}
