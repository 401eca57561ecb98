//! `holzer compare MODEL --measured FILE`: measured natural frequencies (and shapes) against the model's:
//! each measured mode paired with a model mode (MAC where shapes are given, else frequency order), the
//! frequency error per mode and the MAC matrix.

use std::path::PathBuf;

use clap::Args;
use holzer::forced::compare::OrderComparison;
use holzer::modal::compare::{compare_modes, ModeComparison};

use super::measured::{measured_error, MeasuredArgs};
use holzer::modal::ModalOptions;
use serde::Serialize;

use crate::render::report::{columns, Report, Rows};
use crate::render::table::{order_label, sig, Table};
use crate::{load, render, Failure, ModelArgs};

/// Options of `holzer compare`.
#[derive(Args)]
pub struct CompareArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub data: MeasuredArgs,
    /// Overlay the measured (points) and computed (lines) order responses (.svg or .png).
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
}

/// Runs the command.
pub fn run(a: &CompareArgs) -> Result<(), Failure> {
    let study = load::study(&a.model)?;
    let kind = a.plot.as_deref().map(render::output::plot_kind).transpose()?;
    load::check_outputs(&a.model, &study, &[a.plot.as_deref()], Vec::new())?;
    let mut comparison = ModeComparison { modes: Vec::new(), mac: None, notes: Vec::new() };
    let mut orders = Vec::new();
    let mut notes = Vec::new();
    let data = a.data.read()?;
    if let Some((path, measured)) = &data.modes {
        let mut options = ModalOptions::default();
        options.torsional_only = a.data.torsional;
        let modes = study.modes(&options)?;
        comparison = compare_modes(&modes, measured).map_err(|e| measured_error(path, e))?;
    }
    for (path, points) in &data.orders {
        let (found, missing) = study.compare_orders(points, a.data.torsional)?;
        if !missing.is_empty() {
            let why = format!("{}; places: `holzer check` lists the model's nodes and elements", missing.join("; "));
            return Err(measured_error(path, why));
        }
        orders.extend(found);
    }
    if let (Some(path), Some(kind)) = (&a.plot, kind) {
        if orders.is_empty() {
            return Err(Failure::Input("error: --plot draws order responses: give an order-response file".into()));
        }
        render::compare_plot::orders(&orders, path, kind)?;
    }
    let heading = render::table::header(study.model(), study.system(), &a.model.model);
    notes.splice(0..0, comparison.notes.iter().cloned());
    let report = CompareReport {
        comparison: &comparison,
        modes: &comparison.modes,
        mac: comparison.mac.as_ref(),
        orders: &orders,
        notes,
        heading,
    };
    render::report::emit(a.model.format, &report)
}

#[derive(Serialize)]
struct CompareReport<'a> {
    #[serde(skip)]
    comparison: &'a ModeComparison,
    modes: &'a [holzer::modal::compare::ModePair],
    #[serde(skip_serializing_if = "Option::is_none")]
    mac: Option<&'a Vec<Vec<f64>>>,
    orders: &'a [OrderComparison],
    notes: Vec<String>,
    #[serde(skip)]
    heading: String,
}

impl CompareReport<'_> {
    fn modes_table(&self) -> String {
        let mut out = String::from("\nMeasured against model modes\n");
        let mut t = Table::new(["measured mode", "measured [Hz]", "model mode", "model [Hz]", "error [%]", "MAC"]);
        for p in &self.comparison.modes {
            t.row([
                p.measured_mode.to_string(),
                sig(p.measured, 6),
                p.model_mode.to_string(),
                sig(p.model, 6),
                format!("{:+.2}", p.error_percent),
                p.mac.map_or("-".into(), |m| format!("{m:.3}")),
            ]);
        }
        out.push_str(&t.render());
        out
    }
}

impl Report for CompareReport<'_> {
    fn table(&self) -> String {
        let mut out = self.heading.clone();
        if !self.comparison.modes.is_empty() {
            out.push_str(&self.modes_table());
        }
        if !self.orders.is_empty() {
            out.push_str("\nMeasured against model order responses (peaks over the measured speeds)\n");
            let mut t = Table::new([
                "signal",
                "order",
                "unit",
                "measured peak",
                "at [rpm]",
                "model peak",
                "at [rpm]",
                "peak error [%]",
                "RMS diff [%]",
            ]);
            for o in self.orders {
                t.row([
                    o.signal.clone(),
                    order_label(o.order),
                    o.unit.clone(),
                    sig(o.measured_peak, 4),
                    format!("{:.0}", o.measured_peak_speed_rpm),
                    sig(o.model_peak, 4),
                    format!("{:.0}", o.model_peak_speed_rpm),
                    format!("{:+.1}", o.peak_error_percent),
                    format!("{:.1}", o.rms_difference_percent),
                ]);
            }
            out.push_str(&t.render());
        }
        for n in &self.notes {
            out.push_str(&format!("note: {n}\n"));
        }
        out
    }

    /// Modes, one row each; a comparison of order responses only: one row per signal, order and speed.
    fn csv_header(&self) -> Vec<String> {
        if self.comparison.modes.is_empty() && !self.orders.is_empty() {
            return columns(&["signal", "order", "speed_rpm", "measured", "model", "unit"]);
        }
        columns(&["measured_mode", "measured_hz", "model_mode", "model_hz", "error_percent", "mac"])
    }

    fn csv_rows(&self) -> Rows<'_> {
        if self.comparison.modes.is_empty() && !self.orders.is_empty() {
            return Box::new(self.orders.iter().flat_map(|o| {
                (0..o.speeds_rpm.len()).map(move |k| {
                    vec![
                        o.signal.clone(),
                        o.order.to_string(),
                        o.speeds_rpm[k].to_string(),
                        o.measured[k].to_string(),
                        o.model[k].to_string(),
                        o.unit.clone(),
                    ]
                })
            }));
        }
        Box::new(self.comparison.modes.iter().map(|p| {
            vec![
                p.measured_mode.to_string(),
                p.measured.to_string(),
                p.model_mode.to_string(),
                p.model.to_string(),
                p.error_percent.to_string(),
                p.mac.map_or(String::new(), |m| m.to_string()),
            ]
        }))
    }
}
