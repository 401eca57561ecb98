//! `holzer forced MODEL --cases all|NAME,...`: the operating cases run together, the worst of every check.

use holzer::cases::CasesResult;
use holzer::model::case::{self, OperatingCase};
use holzer::Model;
use serde::Serialize;

use crate::render::report::{columns, Report, Rows};
use crate::render::table::Table;
use crate::Failure;

/// The cases `--cases` names: `all` (the standard set, then the model's `[[case]]`s) or a comma list of
/// `[[case]]` names (`as modelled` among them allowed).
pub fn select(model: &Model, spec: &str, stiffness: f64, damping: f64) -> Result<Vec<OperatingCase>, Failure> {
    for (flag, x) in [("--stiffness-tolerance", stiffness), ("--damping-tolerance", damping)] {
        if !(0.0..1.0).contains(&x) {
            return Err(Failure::Input(format!("error: {flag} {x}: expected a fraction in [0, 1), e.g. 0.15")));
        }
    }
    if spec.trim() == "all" {
        let mut out = case::standard(model, stiffness, damping);
        out.extend(model.cases.iter().cloned());
        return Ok(out);
    }
    let mut out = Vec::new();
    for name in spec.split(',').map(str::trim).filter(|n| !n.is_empty()) {
        if name == "as modelled" {
            out.push(OperatingCase::as_modelled());
            continue;
        }
        match model.cases.iter().find(|c| c.name == name) {
            Some(c) => out.push(c.clone()),
            None => {
                let known: Vec<String> = model.cases.iter().map(|c| format!("'{}'", c.name)).collect();
                let list = if known.is_empty() { "the model has no [[case]]".to_string() } else { known.join(", ") };
                return Err(Failure::Input(format!(
                    "error: --cases: no case '{name}'; expected all, 'as modelled' or a [[case]] name: {list}"
                )));
            }
        }
    }
    if out.is_empty() {
        return Err(Failure::Input("error: --cases: expected all or case names".into()));
    }
    Ok(out)
}

/// The result, and for the table the heading naming the model.
#[derive(Serialize)]
#[serde(transparent)]
pub struct CasesReport<'a> {
    pub result: &'a CasesResult,
    #[serde(skip)]
    pub heading: String,
}

impl Report for CasesReport<'_> {
    fn table(&self) -> String {
        let r = self.result;
        let mut out = self.heading.clone();
        out.push_str(&format!(
            "\n{} operating cases at {} speeds, {}..{} rpm; every check at its worst case and speed (docs/checks.md)\n\n",
            r.cases.len(),
            r.speeds_rpm.len(),
            r.speeds_rpm.first().copied().unwrap_or(0.0),
            r.speeds_rpm.last().copied().unwrap_or(0.0)
        ));
        let mut t = Table::new([
            "element",
            "check",
            "worst case",
            "value",
            "limit",
            "unit",
            "at [rpm]",
            "utilisation",
            "result",
        ]);
        for w in &r.worst {
            t.row(super::forced::check_row(&w.check, Some(&w.case)));
        }
        out.push_str(&t.render());
        let failed: Vec<&str> = r.cases.iter().filter(|c| c.error.is_some()).map(|c| c.case.as_str()).collect();
        for c in r.cases.iter().filter(|c| c.error.is_some()) {
            out.push_str(&format!("\ncase '{}' did not run: {}", c.case, c.error.as_deref().unwrap_or_default()));
        }
        if !failed.is_empty() {
            out.push('\n');
        }
        if r.worst.is_empty() {
            out.push_str("\n(no rated coupling or damper: nothing to check; see docs/checks.md)\n");
        }
        out
    }

    fn csv_header(&self) -> Vec<String> {
        columns(&["case", "element", "criterion", "value", "limit", "unit", "speed_rpm", "utilisation", "pass"])
    }

    /// One row per case and check, then none for a case that did not run.
    fn csv_rows(&self) -> Rows<'_> {
        Box::new(self.result.cases.iter().flat_map(|k| {
            k.checks.iter().map(move |c| {
                vec![
                    k.case.clone(),
                    c.element.clone(),
                    c.criterion.to_string(),
                    c.value.to_string(),
                    c.limit.to_string(),
                    c.unit.to_string(),
                    c.speed_rpm.to_string(),
                    c.utilisation.to_string(),
                    c.pass.to_string(),
                ]
            })
        }))
    }
}
