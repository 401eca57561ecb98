//! `holzer reconstruct MODEL MEASURED.csv`: the engine torque from a measured shaft torque and the speeds of
//! both shaft ends, with the engine side's inertia and damping from the model.

use std::path::PathBuf;

use clap::{Args, ValueEnum};
use holzer::signal::{self, Interpolation, OrderOptions, ReconstructOptions, Reconstruction, TorqueReading};

use super::measured::{self, locate_error};
use super::orders::{AngleUnit, SpeedUnit};
use serde::Serialize;

use crate::render::output::Input;
use crate::render::report::{columns, JsonLayout, Report, Rows};
use crate::render::table::{order_label, sig, Table};
use crate::{load, render, Failure, ModelArgs};

/// What the torque meter reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ReadingArg {
    /// Elastic plus viscous torque of the shaft (what `holzer simulate` records as torque@<shaft>).
    Total,
    /// Elastic torque only (k twist): the shaft's damping torque c (w_e - w_r) is added from both speeds.
    Elastic,
}

/// Options of `holzer reconstruct`.
#[derive(Args)]
pub struct ReconstructArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// The measurement: a CSV file with a header line, a time column (s) and the columns named below.
    pub measured: PathBuf,
    /// The shaft the torque meter is on (a shaft or coupling of the model; <shaft>/k for an element of a
    /// split shaft). Its torque follows torque@<shaft>: positive when its first end leads the second.
    #[arg(long, value_name = "SHAFT")]
    pub shaft: String,
    /// Column of the measured shaft torque, N m.
    #[arg(long, value_name = "COLUMN")]
    pub torque: String,
    /// Column of the speed of the shaft's engine end (own frame).
    #[arg(long, value_name = "COLUMN")]
    pub engine_speed: String,
    /// Column of the speed of the shaft's receiver end (needed for --reading elastic with a damped shaft).
    #[arg(long, value_name = "COLUMN")]
    pub receiver_speed: Option<String>,
    /// A node on the engine side (default: the [engine]'s first cylinder, else the shaft's first end).
    #[arg(long, value_name = "NODE")]
    pub engine: Option<String>,
    /// What the torque meter reads.
    #[arg(long, value_enum, default_value_t = ReadingArg::Total)]
    pub reading: ReadingArg,
    /// Cut-off of the zero-phase low-pass applied to every term, Hz, or "none" (default: a 20th of the
    /// sample rate).
    #[arg(long, value_name = "HZ")]
    pub cutoff: Option<String>,
    /// Revolutions per cycle for the orders (default: from the model's [engine], else 2).
    #[arg(long, value_name = "REV")]
    pub cycle: Option<f64>,
    /// Column with the crank angle, to refer the phases to (default: the engine speed integrated from 0 at the
    /// first row).
    #[arg(long, value_name = "COLUMN")]
    pub angle: Option<String>,
    /// Unit of the --angle column.
    #[arg(long, value_enum, value_name = "UNIT", default_value_t = AngleUnit::Rad)]
    pub angle_unit: AngleUnit,
    /// Unit of the speed columns.
    #[arg(long, value_enum, value_name = "UNIT", default_value_t = SpeedUnit::RadPerS)]
    pub speed_unit: SpeedUnit,
    /// Name of the time column (s).
    #[arg(long, value_name = "COLUMN", default_value = "time_s")]
    pub time: String,
    /// Report orders up to this one.
    #[arg(long, value_name = "ORDER", default_value_t = 24.0)]
    pub max_order: f64,
    /// Write the series (time_s, engine_torque, shaft_torque, inertia_torque, damping_torque) to this file:
    /// .csv for that table, .json for the whole result as --format json prints it.
    #[arg(long, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Draw the reconstructed engine torque and the shaft torque against time (.svg or .png).
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
}

/// Runs the command.
pub fn run(a: &ReconstructArgs) -> Result<(), Failure> {
    let study = load::study(&a.model)?;
    let (model, system) = (study.model(), study.system());
    let plot_kind = a.plot.as_deref().map(render::output::plot_kind).transpose()?;
    let output_json = (a.output.as_deref())
        .map(|p| render::output::by_extension(p, "--output", &[("csv", false), ("json", true)]))
        .transpose()?
        .unwrap_or(false);
    let measured = Input { what: "measured CSV", path: a.measured.clone() };
    load::check_outputs(&a.model, &study, &[a.output.as_deref(), a.plot.as_deref()], vec![measured])?;
    let side = signal::engine_side(system, &a.shaft, a.engine.as_deref())?;
    let mut names: Vec<&str> = vec![&a.torque, &a.engine_speed];
    if let Some(w) = &a.receiver_speed {
        names.push(w);
    }
    if let Some(c) = &a.angle {
        names.push(c);
    }
    let columns = measured::read(&a.measured, &a.time, &names)?;
    let w_scale = a.speed_unit.to_rad_s();
    let speed = |k: usize| -> Vec<f64> { columns.values[k].iter().map(|v| v * w_scale).collect() };
    let engine_speed = speed(1);
    let receiver_speed = a.receiver_speed.as_ref().map(|_| speed(2));
    let angle = a.angle.as_ref().map(|_| {
        let s = a.angle_unit.to_rad();
        columns.values[names.len() - 1].iter().map(|v| v * s).collect::<Vec<f64>>()
    });
    let n = columns.time.len();
    let fs = (n - 1) as f64 / (columns.time[n - 1] - columns.time[0]);
    let cutoff = cutoff(a.cutoff.as_deref(), fs)?;
    let cycle = match (a.cycle, &model.engine) {
        (Some(c), _) => c,
        (None, Some(e)) => e.cycle_angle() / (2.0 * std::f64::consts::PI),
        (None, None) => 2.0,
    };
    let options = ReconstructOptions {
        reading: match a.reading {
            ReadingArg::Total => TorqueReading::Total,
            ReadingArg::Elastic => TorqueReading::Elastic,
        },
        cutoff_hz: cutoff,
        orders: OrderOptions {
            cycle_revolutions: cycle,
            interpolation: Interpolation::Cubic,
            max_order: Some(a.max_order),
            ..Default::default()
        },
    };
    let r = signal::reconstruct(
        &side,
        &columns.time,
        &columns.values[0],
        &engine_speed,
        receiver_speed.as_deref(),
        angle.as_deref(),
        &options,
    )
    .map_err(|e| match e {
        holzer::Error::Input(m) if m.contains("cut-off") => Failure::Input(format!("error: --cutoff: {m}")),
        other => locate_error(other, &columns),
    })?;
    let heading = render::table::header(model, system, &a.model.model);
    let report = ReconstructReport { r: &r, heading, file: &columns.file };
    render::report::emit(a.model.format, &report)?;
    if let Some(path) = &a.output {
        // The file's JSON ends without a line break, unlike standard output's.
        let text = if output_json { render::report::json(&report)? } else { render::report::csv(&report)? };
        render::report::write_file(path, &text)?;
    }
    if let (Some(path), Some(kind)) = (&a.plot, plot_kind) {
        render::orders_plot::reconstruction(&r, path, kind)?;
    }
    Ok(())
}

/// The --cutoff: a frequency in Hz, "none", or by default a 20th of the sample rate `fs`.
fn cutoff(text: Option<&str>, fs: f64) -> Result<Option<f64>, Failure> {
    Ok(match text.map(str::trim) {
        None => Some(fs / 20.0),
        Some("none") => None,
        Some(t) => match t.parse::<f64>() {
            Ok(v) if v.is_finite() && v > 0.0 => Some(v),
            _ => {
                return Err(Failure::Input(format!(
                    "error: --cutoff '{t}': expected a positive frequency in Hz or 'none'"
                )))
            }
        },
    })
}

/// The reconstruction, and for the table the heading naming the model and the measurement file.
#[derive(Serialize)]
#[serde(transparent)]
struct ReconstructReport<'a> {
    r: &'a Reconstruction,
    #[serde(skip)]
    heading: String,
    #[serde(skip)]
    file: &'a str,
}

impl Report for ReconstructReport<'_> {
    const JSON: JsonLayout = JsonLayout::Compact;

    fn table(&self) -> String {
        self.heading.clone() + &summary(self.r, self.file)
    }

    /// The series, N m.
    fn csv_header(&self) -> Vec<String> {
        columns(&["time_s", "engine_torque", "shaft_torque", "inertia_torque", "damping_torque"])
    }

    /// One row per sample.
    fn csv_rows(&self) -> Rows<'_> {
        let r = self.r;
        Box::new((0..r.time.len()).map(move |i| {
            let time = (r.time[i] * 1e15).round() / 1e15;
            [time, r.engine_torque[i], r.shaft_torque[i], r.inertia_torque[i], r.damping_torque[i]]
                .map(|x| x.to_string())
                .to_vec()
        }))
    }
}

fn summary(r: &Reconstruction, file: &str) -> String {
    let s = &r.side;
    let mut out = format!(
        "\nEngine torque from shaft '{}' ({} -> {}), measured in {file}\nengine side (rigid): {} node(s) ({}), \
         J_e = {} kg m^2, C_e = {} N m s/rad; shaft damping {} N m s/rad; meter reads the {} torque\n",
        s.element,
        s.engine_end,
        s.receiver_end,
        s.nodes.len(),
        s.nodes.iter().take(8).cloned().collect::<Vec<_>>().join(", ") + if s.nodes.len() > 8 { ", ..." } else { "" },
        sig(s.inertia, 6),
        sig(s.damping, 6),
        sig(s.shaft_damping, 6),
        match r.reading {
            TorqueReading::Total => "total",
            TorqueReading::Elastic => "elastic",
        },
    );
    out.push_str(&format!(
        "{} samples at {} Hz; zero-phase low-pass {} on every term; {} complete cycle(s)\n\n",
        r.time.len(),
        sig(r.sample_rate, 6),
        match r.cutoff_hz {
            Some(fc) => format!("at {} Hz (content below ~{} Hz unchanged)", sig(fc, 5), sig(0.5 * fc, 4)),
            None => "none".into(),
        },
        r.cycles
    ));
    out.push_str(&format!(
        "mean engine torque {} N m (shaft torque {} N m)\n",
        sig(r.mean_torque, 6),
        sig(r.mean_shaft_torque, 6)
    ));
    if let (Some(e), Some(c)) = (&r.orders, &r.shaft_orders) {
        let mut idx: Vec<usize> = (0..e.orders.len()).collect();
        idx.sort_by(|&i, &j| e.amplitude[j].total_cmp(&e.amplitude[i]));
        idx.truncate(16);
        idx.sort();
        let mut tab = Table::new(["order", "engine torque [N m]", "phase [deg]", "shaft torque [N m]", "phase [deg]"]);
        for i in idx {
            tab.row([
                order_label(e.orders[i]),
                sig(e.amplitude[i], 5),
                format!("{:.1}", e.phase_deg[i]),
                sig(c.amplitude[i], 5),
                format!("{:.1}", c.phase_deg[i]),
            ]);
        }
        out.push_str("\nLargest orders (coherent average over the cycles):\n");
        out.push_str(&tab.render());
    }
    for n in &r.notes {
        out.push_str(&format!("\nnote: {n}\n"));
    }
    out
}
