//! `holzer calibrate MODEL --measured FILE --vary PARAM=LOW:HIGH ...`: the model's parameters fitted to
//! measured natural frequencies (bounded least squares), the residuals before and after, the
//! sensitivities, the uncertainty, the parameters the data cannot identify; `--output` writes the
//! calibrated model (the original file untouched, its comments kept).

use std::path::PathBuf;

use clap::Args;
use holzer::calibrate::{Bound, CalibrateOptions, Calibration};
use holzer::model::parameter::{Spread, Variation};
use serde::Serialize;

use super::measured::MeasuredArgs;
use crate::render::report::{columns, Report, Rows};
use crate::render::table::{sig, Table};
use crate::{load, render, Failure, ModelArgs};

/// Options of `holzer calibrate`.
#[derive(Args)]
pub struct CalibrateArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub data: MeasuredArgs,
    /// A parameter to fit and its range as factors of the model's value, e.g.
    /// shaft.coupling.stiffness=0.7:1.3 (tables: inertia, shaft, damper, damping); repeat for more.
    #[arg(long, value_name = "PARAM=LOW:HIGH", required = true)]
    pub vary: Vec<String>,
    /// Write the calibrated model here (TOML; the model file itself is never overwritten).
    #[arg(long, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Standard uncertainty of each measured frequency, relative (0.005 or 0.5%); without it the
    /// parameters' uncertainty comes from the residual scatter.
    #[arg(long, value_name = "REL")]
    pub frequency_uncertainty: Option<String>,
    /// Most trust-region iterations.
    #[arg(long, value_name = "N", default_value_t = holzer::calibrate::DEFAULT_ITERATIONS)]
    pub iterations: u64,
}

/// Runs the command.
pub fn run(a: &CalibrateArgs) -> Result<(), Failure> {
    let study = load::study(&a.model)?;
    if let Some(out) = &a.output {
        if !out.extension().is_some_and(|e| e.eq_ignore_ascii_case("toml")) {
            return Err(Failure::Input(format!("error: --output '{}': expected a .toml file", out.display())));
        }
    }
    load::check_outputs(&a.model, &study, &[a.output.as_deref()], Vec::new())?;
    let bounds = a
        .vary
        .iter()
        .map(|v| {
            let var = Variation::parse(v).map_err(|e| Failure::Input(format!("error: --vary {e}")))?;
            match var.spread {
                Spread::Range { low, high } => Ok(Bound { parameter: var.parameter, low, high }),
                _ => Err(Failure::Input(format!("error: --vary '{v}': calibration needs a range LOW:HIGH of factors"))),
            }
        })
        .collect::<Result<Vec<_>, _>>()?;
    let data = a.data.read()?;
    let orders: Vec<_> = data.orders.into_iter().flat_map(|(_, p)| p).collect();
    let mut options = CalibrateOptions::default();
    options.reference = a.model.reference.clone();
    options.max_iterations = a.iterations;
    options.frequency_uncertainty = a.frequency_uncertainty.as_deref().map(relative).transpose()?;
    let fit = study.calibrate(data.modes.as_ref().map(|(_, m)| m), &orders, a.data.torsional, &bounds, &options)?;
    if let Some(out) = &a.output {
        write_model(a, &fit, out)?;
    }
    let heading = render::table::header(study.model(), study.system(), &a.model.model);
    render::report::emit(a.model.format, &CalibrationReport { fit: &fit, heading })
}

/// `0.005` or `0.5%`.
fn relative(text: &str) -> Result<f64, Failure> {
    let t = text.trim();
    let (num, scale) = match t.strip_suffix('%') {
        Some(n) => (n, 0.01),
        None => (t, 1.0),
    };
    num.trim().parse::<f64>().ok().map(|v| v * scale).filter(|v| v.is_finite() && *v > 0.0 && *v < 1.0).ok_or_else(
        || Failure::Input(format!("error: --frequency-uncertainty '{text}': expected a relative value 0 .. 1 or a %")),
    )
}

fn write_model(a: &CalibrateArgs, fit: &Calibration, out: &std::path::Path) -> Result<(), Failure> {
    let text = std::fs::read_to_string(&a.model.model)
        .map_err(|e| Failure::Input(format!("error: cannot read '{}': {e}", a.model.model.display())))?;
    let changes: Vec<_> = a
        .vary
        .iter()
        .zip(&fit.parameters)
        .filter(|(_, p)| p.identifiable)
        .map(|(v, p)| (Variation::parse(v).expect("parsed before").parameter, p.factor))
        .collect();
    let names: Vec<String> = fit
        .parameters
        .iter()
        .filter(|p| p.identifiable)
        .map(|p| format!("{} x {}", p.name, sig(p.factor, 6)))
        .collect();
    let note = format!(
        "Calibrated by holzer calibrate from {} against {}: {}",
        a.model.model.display(),
        a.data.measured.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", "),
        if names.is_empty() { "nothing identifiable changed".to_string() } else { names.join(", ") }
    );
    let edited = render::model_edit::scaled(
        &text,
        &fit.model,
        &changes,
        &note,
        &render::model_edit::Relocation::new(&a.model.model, out),
    )
    .map_err(|e| Failure::Input(format!("error: --output '{}': {e}", out.display())))?;
    render::report::write_file(out, &edited)
}

#[derive(Serialize)]
struct CalibrationReport<'a> {
    #[serde(flatten)]
    fit: &'a Calibration,
    #[serde(skip)]
    heading: String,
}

impl Report for CalibrationReport<'_> {
    fn table(&self) -> String {
        let f = self.fit;
        let mut out = self.heading.clone();
        out.push_str("\nFitted parameters (SI units)\n");
        let mut t = Table::new(["parameter", "unit", "model", "fitted", "factor", "+- (1 sd)", "identifiable"]);
        for p in &f.parameters {
            t.row([
                p.name.clone(),
                p.unit.to_string(),
                sig(p.initial, 6),
                sig(p.value, 6),
                format!("{:.4}", p.factor),
                p.uncertainty.map_or("-".into(), |u| sig(u, 3)),
                if p.identifiable { "yes".into() } else { "no (held)".to_string() },
            ]);
        }
        out.push_str(&t.render());
        if let (Some(b), Some(a)) = (f.rms_before_percent, f.rms_after_percent) {
            out.push_str(&format!(
                "\nMeasured frequencies: RMS error {b:.3} % before, {a:.3} % after ({} iterations)\n",
                f.iterations
            ));
        }
        if let (Some(b), Some(a)) = (f.response_rms_before_percent, f.response_rms_after_percent) {
            out.push_str(&format!(
                "Measured order responses: RMS difference {b:.3} % of each series' RMS before, {a:.3} % after\n"
            ));
        }
        let mut t = Table::new([
            "measured mode",
            "measured [Hz]",
            "model mode",
            "before [Hz]",
            "error [%]",
            "after [Hz]",
            "error [%]",
        ]);
        for r in &f.residuals {
            t.row([
                r.measured_mode.to_string(),
                sig(r.measured_hz, 6),
                r.model_mode.to_string(),
                sig(r.before_hz, 6),
                format!("{:+.3}", r.before_percent),
                sig(r.after_hz, 6),
                format!("{:+.3}", r.after_percent),
            ]);
        }
        out.push_str(&t.render());
        out.push_str("\nSensitivities at the fit: (p / f) df/dp per measured mode\n");
        let mut head = vec!["measured mode".to_string()];
        head.extend(f.parameters.iter().map(|p| p.name.clone()));
        let mut t = Table::new(head);
        for (r, row) in f.residuals.iter().zip(&f.sensitivity) {
            let mut cells = vec![r.measured_mode.to_string()];
            cells.extend(row.iter().map(|s| format!("{s:+.4}")));
            t.row(cells);
        }
        out.push_str(&t.render());
        for n in &f.notes {
            out.push_str(&format!("note: {n}\n"));
        }
        out
    }

    fn csv_header(&self) -> Vec<String> {
        columns(&[
            "parameter",
            "unit",
            "initial",
            "value",
            "factor",
            "low",
            "high",
            "uncertainty",
            "identifiable",
            "at_bound",
        ])
    }

    fn csv_rows(&self) -> Rows<'_> {
        Box::new(self.fit.parameters.iter().map(|p| {
            vec![
                p.name.clone(),
                p.unit.to_string(),
                p.initial.to_string(),
                p.value.to_string(),
                p.factor.to_string(),
                p.low.to_string(),
                p.high.to_string(),
                p.uncertainty.map_or(String::new(), |u| u.to_string()),
                p.identifiable.to_string(),
                p.at_bound.to_string(),
            ]
        }))
    }
}
