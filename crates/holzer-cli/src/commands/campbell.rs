//! `holzer campbell MODEL`: critical speeds where the orders that excite the model (the engine's, each
//! `[[excitation]]`'s) cross natural frequencies.

use holzer::campbell::{self, Campbell};
use holzer::units::{parse_quantity, Quantity};

use serde::Serialize;

use crate::render::report::{columns, Report, Rows};
use crate::render::table::{order_label, sig, Table};
use crate::units::RAD_S_TO_RPM;
use crate::{load, render, CampbellArgs, Failure};

/// rad/s to rpm, rounded to 1e-9 rpm so that a model's "3000 rpm" prints as 3000 again.
fn to_rpm(w: f64) -> f64 {
    (w * RAD_S_TO_RPM * 1e9).round() / 1e9
}

/// Parses `MIN:MAX` or `MIN:MAX:STEP` (the step, which forced uses, is accepted and not needed: the lines
/// are exact), each value rpm when bare or with its unit (`0 rpm:300 rad/s`).
fn speed_range(text: &str) -> Result<(f64, f64), Failure> {
    let bad = |why: String| {
        Failure::Input(format!(
            "error: --speed '{text}': {why}; expected MIN:MAX (or MIN:MAX:STEP) in rpm, e.g. 0:3000"
        ))
    };
    let parts: Vec<&str> = text.split(':').collect();
    let (a, b) = match parts[..] {
        [a, b] => (a, b),
        [a, b, step] => {
            let ok = step.trim().parse::<f64>().is_ok_and(|v| v.is_finite() && v > 0.0);
            if !ok {
                return Err(bad(format!("step '{}' is not a positive number of rpm", step.trim())));
            }
            (a, b)
        }
        _ => return Err(bad("need two values".into())),
    };
    let value = |s: &str| -> Result<f64, Failure> {
        let s = s.trim();
        let v = match s.parse::<f64>() {
            Ok(v) => v,
            Err(_) => parse_quantity(s, Quantity::Speed).map(to_rpm).map_err(|e| bad(e.to_string()))?,
        };
        match holzer::units::speed_problem(v) {
            Some(why) => Err(bad(why)),
            None => Ok(v),
        }
    };
    let (lo, hi) = (value(a)?, value(b)?);
    if hi <= lo {
        return Err(bad("need 0 <= min < max".into()));
    }
    Ok((lo, hi))
}

/// Runs the command.
pub fn run(a: &CampbellArgs) -> Result<(), Failure> {
    let study = load::study(&a.model)?;
    let (model, system) = (study.model(), study.system());
    let options = load::modal_options(&a.select)?;
    let kind = a.plot.as_deref().map(render::output::plot_kind).transpose()?;
    load::check_outputs(&a.model, &study, &[a.plot.as_deref()], Vec::new())?;
    let mut options = holzer::campbell::CampbellOptions::default().modal(options);
    if let Some(text) = &a.orders {
        options.orders =
            Some(campbell::parse_orders(text).map_err(|e| Failure::Input(format!("error: --orders: {e}")))?);
    }
    if let Some(text) = &a.speed {
        options.speed_rpm = Some(speed_range(text)?);
    }
    options.speed_dependent = a.speed_dependent;
    if a.speed_dependent {
        // With a step, the speed-dependent grid takes it (else SPEED_STEPS intervals).
        if let (Some(text), Some((lo, hi))) = (&a.speed, options.speed_rpm) {
            if let Some(step) = text.split(':').nth(2).and_then(|s| s.trim().parse::<f64>().ok()) {
                options.speed_steps = Some((((hi - lo) / step).round() as usize).clamp(1, 100_000));
            }
        }
    }
    if let Some(k) = a.kind {
        use holzer::modal::coupled::ModeKind;
        options.kind = Some(match k {
            crate::KindArg::Torsion => ModeKind::Torsion,
            crate::KindArg::Bending => ModeKind::Bending,
            crate::KindArg::Axial => ModeKind::Axial,
        });
    }
    let diagram = study.campbell(&options)?;
    let heading = render::table::header(model, system, a.model.model.as_path());
    render::report::emit(a.model.format, &CampbellReport { diagram: &diagram, heading })?;
    if let (Some(path), Some(kind)) = (&a.plot, kind) {
        render::campbell_plot::campbell(model, &diagram, path, kind)?;
    }
    Ok(())
}

fn orders_text(orders: &[f64]) -> String {
    if orders.len() > 3 {
        let step = orders[1] - orders[0];
        let even = orders.windows(2).all(|w| ((w[1] - w[0]) - step).abs() < 1e-9);
        if even {
            return format!("{}..{} step {}", orders[0], orders[orders.len() - 1], (step * 1e9).round() / 1e9);
        }
    }
    orders.iter().map(|&q| order_label(q)).collect::<Vec<_>>().join(", ")
}

/// The diagram, and for the table the heading naming the model.
#[derive(Serialize)]
#[serde(transparent)]
struct CampbellReport<'a> {
    diagram: &'a Campbell,
    #[serde(skip)]
    heading: String,
}

impl Report for CampbellReport<'_> {
    fn table(&self) -> String {
        self.heading.clone() + &table(self.diagram)
    }

    fn csv_header(&self) -> Vec<String> {
        columns(&["mode", "order", "speed_rpm", "frequency_hz", "number"])
    }

    /// One row per critical speed.
    fn csv_rows(&self) -> Rows<'_> {
        Box::new(self.diagram.critical_speeds.iter().map(|k| {
            let (mode, number) = (k.mode.to_string(), k.number.to_string());
            vec![mode, k.order.to_string(), k.speed_rpm.to_string(), k.frequency_hz.to_string(), number]
        }))
    }
}

fn table(c: &Campbell) -> String {
    let mut out = String::from("\nNatural frequencies:\n");
    let kinds = c.modes.iter().any(|m| m.kind.is_some());
    let mut t = Table::new(if kinds { vec!["mode", "frequency [Hz]", "kind"] } else { vec!["mode", "frequency [Hz]"] });
    for m in &c.modes {
        let mut row = vec![m.number.to_string(), sig(m.frequency_hz, 6)];
        if let Some(k) = m.kind {
            row.push(k.name().to_string());
        }
        t.row(row);
    }
    out.push_str(&t.render());
    out.push_str(&format!(
        "\nCritical speeds of '{}' in {}..{} rpm, orders {}:\n",
        c.reference,
        c.speed_min_rpm,
        c.speed_max_rpm,
        orders_text(&c.orders)
    ));
    if c.critical_speeds.is_empty() {
        out.push_str("none: no order line crosses a natural frequency in this speed range\n");
        return out;
    }
    let mut t = Table::new(["speed [rpm]", "order", "mode", "frequency [Hz]", "order source"]);
    for k in &c.critical_speeds {
        let source = c.order_sources.iter().find(|o| o.order == k.order).map_or("", |o| o.source.as_str());
        let speed = format!("{:.1}", k.speed_rpm);
        t.row([speed, order_label(k.order), k.number.to_string(), sig(k.frequency_hz, 6), source.into()]);
    }
    out.push_str(&t.render());
    out
}
