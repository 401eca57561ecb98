//! Operating cases run together: each [`OperatingCase`] changes a copy of the model (couplings warm or
//! off-tolerance, dampers seized or removed, a cylinder misfiring), runs the forced sweep with its checks,
//! and the worst of every check over the cases is reported with the case it comes from.
//!
//! Cost: one assembly and forced sweep per case; cases run in parallel (rayon), each on its own, so the
//! result does not depend on the number of threads.

use rayon::prelude::*;
use serde::Serialize;

use crate::error::Error;
use crate::forced::checks::Check;
use crate::forced::ForcedOptions;
use crate::model::case::OperatingCase;
use crate::study::Study;

/// The checks of one case (or why it could not run).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CaseChecks {
    /// The case's name.
    pub case: String,
    /// Its checks, each at its worst speed.
    pub checks: Vec<Check>,
    /// Why the case could not run (then `checks` is empty); `None` when it ran.
    pub error: Option<String>,
}

/// The worst of one check (element and criterion) over the cases.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct WorstCheck {
    /// The case it comes from.
    pub case: String,
    /// The check in that case.
    #[serde(flatten)]
    pub check: Check,
}

/// Every case's checks and the worst of each.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CasesResult {
    /// Speeds of the reference node, rpm (as every case ran them).
    pub speeds_rpm: Vec<f64>,
    /// Per case, in the order given.
    pub cases: Vec<CaseChecks>,
    /// Per element and criterion, the case of the largest utilisation.
    pub worst: Vec<WorstCheck>,
}

/// Runs `cases` on `study`'s model with `options` (a case's misfire replaces the options' own).
///
/// # Errors
/// [`Error::Input`] for an empty list or when no case ran (the first case's error); a single failing case
/// reports its error in its entry and the others go on.
pub fn run(study: &Study, cases: &[OperatingCase], options: &ForcedOptions) -> Result<CasesResult, Error> {
    if cases.is_empty() {
        return Err(Error::Input("no operating cases to run".into()));
    }
    let reference = study.system().nodes[study.system().reference].name.clone();
    let runs: Vec<Result<(Vec<f64>, Vec<Check>), String>> = cases
        .par_iter()
        .map(|case| {
            let model = case.apply(study.model())?;
            let s = Study::new(model, Some(&reference)).map_err(|e| e.to_string())?;
            let mut o = options.clone();
            if case.misfire.is_some() {
                o.engine.misfire = case.misfire;
            }
            let r = s.forced(&o).map_err(|e| e.to_string())?;
            Ok((r.speeds_rpm, r.checks))
        })
        .collect();
    let speeds = runs.iter().find_map(|r| r.as_ref().ok().map(|(s, _)| s.clone()));
    let Some(speeds_rpm) = speeds else {
        let first = runs.into_iter().find_map(Result::err).unwrap_or_default();
        return Err(Error::Input(format!("no operating case ran; the first: {first}")));
    };
    let mut out = Vec::with_capacity(cases.len());
    let mut worst: Vec<WorstCheck> = Vec::new();
    for (case, run) in cases.iter().zip(runs) {
        match run {
            Ok((_, checks)) => {
                for c in &checks {
                    let same = |w: &&mut WorstCheck| w.check.element == c.element && w.check.criterion == c.criterion;
                    match worst.iter_mut().find(same) {
                        Some(w) if c.utilisation > w.check.utilisation => {
                            *w = WorstCheck { case: case.name.clone(), check: c.clone() }
                        }
                        Some(_) => {}
                        None => worst.push(WorstCheck { case: case.name.clone(), check: c.clone() }),
                    }
                }
                out.push(CaseChecks { case: case.name.clone(), checks, error: None });
            }
            Err(e) => out.push(CaseChecks { case: case.name.clone(), checks: Vec::new(), error: Some(e) }),
        }
    }
    Ok(CasesResult { speeds_rpm, cases: out, worst })
}
