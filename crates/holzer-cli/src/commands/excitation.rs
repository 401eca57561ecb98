//! `holzer excitation MODEL --speed 2000`: the engine's torques over a cycle, their orders, vector sums.

use clap::Args;
use holzer::excitation::{self, Engine, ExcitationOptions};
use serde::Serialize;

use crate::render::report::{columns, Rows};
use crate::render::table::{order_label, sig, Table};
use crate::units::RPM_TO_RAD_S;
use crate::{load, render, Failure, ModelArgs, SelectArgs};

/// Options of `holzer excitation`.
#[derive(Args)]
pub struct ExcitationArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub select: SelectArgs,
    /// Engine speed, rpm.
    #[arg(long, value_name = "RPM")]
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

/// One order of the excitation table.
#[derive(Serialize)]
pub struct OrderRow {
    /// Order per crankshaft revolution.
    pub order: f64,
    /// Single amplitude of one firing cylinder's total (gas + inertia) torque, N m.
    pub amplitude_nm: f64,
    /// Phase of that cosine, deg (from the cylinder's firing TDC).
    pub phase_deg: f64,
    /// Gas torque part, N m.
    pub gas_amplitude_nm: f64,
    /// Inertia torque part, N m.
    pub inertia_amplitude_nm: f64,
    /// Amplitude of the sum over all cylinders (rigid crankshaft), N m.
    pub engine_amplitude_nm: f64,
    /// Major order: every cylinder in phase (unit vector sum = number of cylinders).
    pub major: bool,
}

/// Torque curves over one cycle.
#[derive(Serialize)]
pub struct Curves {
    /// Crank angle from cylinder 1's firing TDC, deg.
    pub crank_angle_deg: Vec<f64>,
    /// Torque of each cylinder, N m (outer index: cylinder).
    pub cylinders: Vec<Vec<f64>>,
    /// Sum over the cylinders, N m.
    pub total: Vec<f64>,
}

/// The JSON document.
#[derive(Serialize)]
pub struct Report {
    /// Engine speed, rpm.
    pub speed_rpm: f64,
    /// Mean torque of the engine (all cylinders), N m.
    pub mean_torque_nm: f64,
    /// Mean (indicated, less the inertia torque's zero mean) power, W.
    pub mean_power_w: f64,
    /// The order table.
    pub orders: Vec<OrderRow>,
    /// Vector sums per elastic mode and order.
    pub vector_sums: Vec<excitation::VectorSum>,
    /// T(theta) over one cycle.
    pub curves: Curves,
}

/// Runs the command.
pub fn run(a: &ExcitationArgs) -> Result<(), Failure> {
    let (model, system) = load::model_and_system(&a.model)?;
    let kind = a.plot.as_deref().map(render::output::plot_kind).transpose()?;
    let engine: &Engine = model
        .engine
        .as_ref()
        .ok_or_else(|| Failure::Input(format!("error: {}: the model has no [engine]", a.model.model.display())))?;
    if !(a.speed.is_finite() && a.speed > 0.0) {
        return Err(Failure::Input(format!("error: --speed must be a positive number of rpm, got {}", a.speed)));
    }
    let opts = ExcitationOptions { misfire: a.misfire, cut_out: a.cut_out };
    if a.misfire.is_some() && a.misfire == a.cut_out {
        return Err(Failure::Input(format!(
            "error: cylinder {} cannot both misfire and be cut out",
            a.misfire.unwrap_or(0)
        )));
    }
    let w = a.speed * RPM_TO_RAD_S;
    let eo = engine.orders(w, &opts)?;
    let classes = excitation::order_classes(engine, &eo.orders);
    let orders: Vec<OrderRow> = eo
        .orders
        .iter()
        .enumerate()
        .map(|(k, &q)| OrderRow {
            order: q,
            amplitude_nm: eo.single_cylinder.harmonics[k].amplitude,
            phase_deg: eo.single_cylinder.harmonics[k].phase_deg,
            gas_amplitude_nm: eo.single_cylinder_gas.harmonics[k].amplitude,
            inertia_amplitude_nm: eo.single_cylinder_inertia.harmonics[k].amplitude,
            engine_amplitude_nm: eo.total.harmonics[k].amplitude,
            major: classes[k].major,
        })
        .collect();
    let modes = holzer::modal::modes(&system, &load::modal_options(&a.select)?)?;
    let shapes: Vec<(usize, &[f64])> =
        modes.modes.iter().filter(|m| !m.rigid_body).map(|m| (m.index, m.shape.as_slice())).collect();
    let vector_sums = excitation::vector_sums(engine, &shapes, &eo.orders);
    let curves = curves(engine, w, &opts)?;
    let report = Report {
        speed_rpm: a.speed,
        mean_torque_nm: eo.total.mean,
        mean_power_w: eo.total.mean * w,
        orders,
        vector_sums,
        curves,
    };
    let heading = render::table::header(&model, &system, &a.model.model);
    render::report::emit(a.model.format, &ExcitationReport { report: &report, engine, heading })?;
    if let (Some(path), Some(kind)) = (&a.plot, kind) {
        render::plot::torque_curves(&model, &report.curves, a.speed, path, kind)?;
    }
    Ok(())
}

fn curves(engine: &Engine, w: f64, opts: &ExcitationOptions) -> Result<Curves, Failure> {
    let cycle = engine.cycle_angle();
    let points = 721;
    let angles: Vec<f64> = (0..points).map(|i| cycle * i as f64 / (points - 1) as f64).collect();
    let mut cylinders = vec![Vec::with_capacity(points); engine.cylinder_count()];
    let mut total = vec![0.0; points];
    for (j, cyl) in cylinders.iter_mut().enumerate() {
        for (p, &phi) in angles.iter().enumerate() {
            let t = engine.cylinder_torque(j, phi, w, opts)?.total();
            cyl.push(t);
            total[p] += t;
        }
    }
    Ok(Curves { crank_angle_deg: angles.iter().map(|a| a.to_degrees()).collect(), cylinders, total })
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
        let modes: Vec<usize> = {
            let mut m: Vec<usize> = r.vector_sums.iter().map(|v| v.mode).collect();
            m.dedup();
            m.into_iter().take(5).collect()
        };
        out.push_str(
            "\nVector sums |sum_j a_j exp(-i q alpha_j)| (a_j: mode amplitude at throw j, largest throw = 1):\n",
        );
        let mut head = vec!["order".to_string()];
        head.extend(modes.iter().map(|m| format!("mode {m}")));
        let mut t = Table::new(head);
        for o in &r.orders {
            let mut row = vec![order_label(o.order)];
            for m in &modes {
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
