//! `holzer excitation MODEL --speed 2000`: the engine's torques over a cycle, their orders, vector sums.

use clap::Args;
use holzer::excitation::{Engine, ExcitationOptions, ExcitationReport as Report};
use serde::Serialize;

use crate::render::report::{columns, Rows};
use crate::render::table::{order_label, sig, Table};
use crate::{load, render, Failure, ModelArgs, SelectArgs};

/// Options of `holzer excitation`.
#[derive(Args)]
pub struct ExcitationArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub select: SelectArgs,
    /// Engine speed: rpm when bare, or with its unit (`200 rad/s`).
    #[arg(long, value_name = "RPM", value_parser = one_speed)]
    pub speed: f64,
    /// Cylinder N (from 1) misfires: its pressure is the motored curve.
    #[arg(long, value_name = "N")]
    pub misfire: Option<usize>,
    /// Cylinder N (from 1) is cut out: no gas torque.
    #[arg(long, value_name = "N")]
    pub cut_out: Option<usize>,
    /// Draw T(theta) of every cylinder and the total over one cycle (.svg or .png).
    #[arg(long, value_name = "FILE")]
    pub plot: Option<std::path::PathBuf>,
}

/// Runs the command.
pub fn run(a: &ExcitationArgs) -> Result<(), Failure> {
    let study = load::study(&a.model)?;
    let (model, system) = (study.model(), study.system());
    let kind = a.plot.as_deref().map(render::output::plot_kind).transpose()?;
    load::check_outputs(&a.model, &study, &[a.plot.as_deref()], Vec::new())?;
    let opts = ExcitationOptions { misfire: a.misfire, cut_out: a.cut_out };
    let report = study.excitation_with(a.speed, &opts, &load::modal_options(&a.select)?)?;
    let engine: &Engine = model.engine.as_ref().ok_or_else(|| Failure::Run("error: no [engine]".into()))?;
    let heading = render::table::header(model, system, &a.model.model);
    render::report::emit(a.model.format, &ExcitationReport { report: &report, engine, heading })?;
    if let (Some(path), Some(kind)) = (&a.plot, kind) {
        render::plot::torque_curves(model, &report.curves, a.speed, path, kind)?;
    }
    Ok(())
}

fn table(engine: &Engine, r: &Report) -> String {
    let mut out = format!(
        "\nEngine at {} rpm: {} cylinders, mean torque {} N m, mean power {} kW\n\nOrders of one cylinder's torque (gas + inertia; phase of the cosine from its firing TDC) and of the engine (rigid crankshaft):\n",
        r.speed_rpm,
        engine.cylinder_count(),
        sig(r.mean_torque_nm, 5),
        sig(r.mean_power_w / 1e3, 4)
    );
    let mut t =
        Table::new(["order", "cylinder [N m]", "phase [deg]", "gas [N m]", "inertia [N m]", "engine [N m]", "class"]);
    // Cancellations leave rounding noise (1e-14 of the largest order); show it as 0.
    let big = r.orders.iter().map(|o| o.amplitude_nm.max(o.engine_amplitude_nm)).fold(0.0, f64::max);
    let sig = |x: f64, d: usize| if x.abs() < 1e-9 * big { "0".to_string() } else { sig(x, d) };
    for o in &r.orders {
        t.row([
            order_label(o.order),
            sig(o.amplitude_nm, 5),
            format!("{:.1}", o.phase_deg),
            sig(o.gas_amplitude_nm, 5),
            sig(o.inertia_amplitude_nm, 5),
            sig(o.engine_amplitude_nm, 5),
            if o.major { "major".into() } else { "minor".to_string() },
        ]);
    }
    out.push_str(&t.render());
    if !r.vector_sums.is_empty() {
        let modes: Vec<(usize, usize)> = {
            let mut m: Vec<(usize, usize)> = r.vector_sums.iter().map(|v| (v.mode, v.number)).collect();
            m.dedup();
            m.into_iter().take(5).collect()
        };
        out.push_str(
            "\nVector sums |sum_j a_j exp(-i q alpha_j)| (a_j: mode amplitude at throw j, largest throw = 1):\n",
        );
        let mut head = vec!["order".to_string()];
        head.extend(modes.iter().map(|(_, number)| format!("mode {number}")));
        let mut t = Table::new(head);
        for o in &r.orders {
            let mut row = vec![order_label(o.order)];
            for (m, _) in &modes {
                let v = r.vector_sums.iter().find(|v| v.mode == *m && (v.order - o.order).abs() < 1e-9);
                row.push(v.map_or("-".into(), |v| format!("{:.3}", v.value)));
            }
            t.row(row);
        }
        out.push_str(&t.render());
    }
    out
}

/// The report, and for the table the engine and the heading naming the model.
#[derive(Serialize)]
#[serde(transparent)]
struct ExcitationReport<'a> {
    report: &'a Report,
    #[serde(skip)]
    engine: &'a Engine,
    #[serde(skip)]
    heading: String,
}

impl render::report::Report for ExcitationReport<'_> {
    fn table(&self) -> String {
        self.heading.clone() + &table(self.engine, self.report)
    }

    fn csv_header(&self) -> Vec<String> {
        columns(&[
            "order",
            "amplitude_nm",
            "phase_deg",
            "gas_amplitude_nm",
            "inertia_amplitude_nm",
            "engine_amplitude_nm",
            "major",
        ])
    }

    /// One row per order.
    fn csv_rows(&self) -> Rows<'_> {
        Box::new(self.report.orders.iter().map(|o| {
            [o.order, o.amplitude_nm, o.phase_deg, o.gas_amplitude_nm, o.inertia_amplitude_nm, o.engine_amplitude_nm]
                .iter()
                .map(f64::to_string)
                .chain([o.major.to_string()])
                .collect()
        }))
    }
}

/// `--speed`: one speed, rpm (a range belongs to `forced` and `campbell`).
fn one_speed(text: &str) -> Result<f64, String> {
    match holzer::forced::parse_speeds(text)?[..] {
        [v] => Ok(v),
        _ => Err(format!("'{text}' is a range; excitation takes one speed (forced and campbell take ranges)")),
    }
}
