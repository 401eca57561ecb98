//! One way from a command's result to its output: `--format table` (readable text), `json` (the result's
//! serde form) and `csv` (one header line, then long-form rows), on standard output or into a file.

use std::borrow::Cow;
use std::io::Write as _;
use std::path::Path;

use serde::Serialize;

use super::output::write_via_temporary;
use crate::{Failure, Format};

/// How a result's JSON is laid out: part of each command's recorded contract.
pub enum JsonLayout {
    /// Indented, one value a line.
    Pretty,
    /// One line.
    Compact,
}

/// CSV rows: one field per column of the header, not yet quoted.
pub type Rows<'a> = Box<dyn Iterator<Item = Vec<String>> + 'a>;

/// A command's result in every output format.
pub trait Report: Serialize {
    /// The layout of `--format json`.
    const JSON: JsonLayout = JsonLayout::Pretty;

    /// The readable text of `--format table`.
    fn table(&self) -> String;

    /// The CSV column names; none for a result without a flat form (its command refuses `--format csv`).
    fn csv_header(&self) -> Vec<String> {
        Vec::new()
    }

    /// The CSV rows, in the header's columns.
    fn csv_rows(&self) -> Rows<'_> {
        Box::new(std::iter::empty())
    }
}

/// Prints `report` on standard output in `format`.
pub fn emit(format: Format, report: &impl Report) -> Result<(), Failure> {
    crate::emit(&text(format, report)?);
    Ok(())
}

/// The text `emit` prints: JSON ends with a line break like the other formats.
pub fn text<R: Report>(format: Format, report: &R) -> Result<String, Failure> {
    match format {
        Format::Table => Ok(report.table()),
        Format::Json => Ok(json(report)? + "\n"),
        Format::Csv => csv(report),
    }
}

/// The JSON document, without a final line break.
pub fn json<R: Report>(report: &R) -> Result<String, Failure> {
    let text = match R::JSON {
        JsonLayout::Pretty => serde_json::to_string_pretty(report),
        JsonLayout::Compact => serde_json::to_string(report),
    };
    text.map_err(|e| Failure::Run(e.to_string()))
}

/// The CSV table: the header line, then a line per row, fields quoted where they need it.
pub fn csv(report: &impl Report) -> Result<String, Failure> {
    let header = report.csv_header();
    if header.is_empty() {
        return Err(Failure::Input("error: this result has no CSV form (--format table|json)".into()));
    }
    let mut out = String::new();
    csv_line(&mut out, &header);
    for row in report.csv_rows() {
        csv_line(&mut out, &row);
    }
    Ok(out)
}

fn csv_line(out: &mut String, fields: &[String]) {
    for (i, f) in fields.iter().enumerate() {
        if i > 0 {
            out.push(',');
        }
        out.push_str(&csv_field(f));
    }
    out.push('\n');
}

/// A CSV header from fixed column names.
pub fn columns(names: &[&str]) -> Vec<String> {
    names.iter().map(|n| n.to_string()).collect()
}

/// Quotes a CSV field when it needs it.
pub fn csv_field(s: &str) -> Cow<'_, str> {
    if s.contains([',', '"', '\n']) {
        Cow::Owned(format!("\"{}\"", s.replace('"', "\"\"")))
    } else {
        Cow::Borrowed(s)
    }
}

/// Writes `text` to the file `path` (whole or not at all) and says so on standard error.
pub fn write_file(path: &Path, text: &str) -> Result<(), Failure> {
    write_via_temporary(path, |_, file| file.write_all(text.as_bytes()).map_err(|e| e.to_string()))?;
    eprintln!("wrote {}", path.display());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Serialize)]
    struct Two {
        names: Vec<&'static str>,
    }

    impl Report for Two {
        fn table(&self) -> String {
            self.names.join(" ") + "\n"
        }
        fn csv_header(&self) -> Vec<String> {
            columns(&["n", "name"])
        }
        fn csv_rows(&self) -> Rows<'_> {
            Box::new(self.names.iter().enumerate().map(|(i, n)| vec![i.to_string(), n.to_string()]))
        }
    }

    #[test]
    fn every_format_from_one_result() {
        let r = Two { names: vec!["plain", "a,b", "say \"hi\""] };
        assert_eq!(text(Format::Csv, &r).unwrap(), "n,name\n0,plain\n1,\"a,b\"\n2,\"say \"\"hi\"\"\"\n");
        assert_eq!(text(Format::Table, &r).unwrap(), "plain a,b say \"hi\"\n");
        assert_eq!(
            text(Format::Json, &r).unwrap(),
            "{\n  \"names\": [\n    \"plain\",\n    \"a,b\",\n    \"say \\\"hi\\\"\"\n  ]\n}\n"
        );
    }

    #[derive(Serialize)]
    struct NoCsv;

    impl Report for NoCsv {
        const JSON: JsonLayout = JsonLayout::Compact;
        fn table(&self) -> String {
            String::new()
        }
    }

    #[test]
    fn compact_json_and_no_csv() {
        assert_eq!(json(&NoCsv).unwrap(), "null");
        assert!(csv(&NoCsv).is_err());
    }
}
