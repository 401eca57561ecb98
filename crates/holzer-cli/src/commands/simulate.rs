//! `holzer simulate MODEL`: a time-domain run (`[simulation]`), traces to CSV and plots.

use std::io::IsTerminal;

use clap::Args;
use holzer::transient::{self, SimulateOptions, SimulationSpec, Traces};
use holzer::units::{parse_quantity, Quantity};

use serde::ser::Error as _;
use serde::{Serialize, Serializer};

use crate::render::report::{JsonLayout, Report, Rows};
use crate::render::table::{sig, Table};
use crate::{load, render, Failure, Format, ModelArgs};

/// `--main-bearings`.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum MainBearingsArg {
    /// The crank's linear supports (`bearing_stiffness`, `bearing_damping`).
    Linear,
    /// Each [[main_bearing]]'s oil film on its journal (short or table model).
    Film,
}

/// Options of `holzer simulate`.
#[derive(Args)]
pub struct SimulateArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// Duration, e.g. "10 ms" (overrides [simulation] duration; a bare number is seconds).
    #[arg(long, value_name = "TIME")]
    pub duration: Option<String>,
    /// Time step, e.g. "3 us" (overrides [simulation] step).
    #[arg(long, value_name = "TIME")]
    pub step: Option<String>,
    /// Record this quantity@place (repeatable; replaces [simulation] record), e.g. torque@coupling.
    #[arg(long, value_name = "QUANTITY@PLACE")]
    pub record: Vec<String>,
    /// Unit of angles and twists in the plot (speeds are drawn in rpm; CSV and JSON stay SI).
    #[arg(long, value_enum, value_name = "UNIT", default_value_t = crate::render::chart::PlotAngle::Rad)]
    pub angle_unit: crate::render::chart::PlotAngle,
    /// With a [crankshaft]: integrate its equivalent torsional chain instead of the 3D frame.
    #[arg(long)]
    pub torsional: bool,
    /// With a [crankshaft]: its main bearings in the 3D run, the [[main_bearing]] oil films or the
    /// crank's linear supports (overrides [simulation] main_bearings).
    #[arg(long, value_enum, value_name = "KIND")]
    pub main_bearings: Option<MainBearingsArg>,
    /// Record every N-th step (and the last; overrides [simulation] record_every).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
    pub record_every: Option<u64>,
    /// Write the traces to this file: .csv for time_s, then one column per quantity@place (as --format csv
    /// prints it), .json for the whole run as --format json prints it.
    #[arg(long, value_name = "FILE")]
    pub output: Option<std::path::PathBuf>,
    /// Draw the traces against time (.svg or .png), one panel per quantity.
    #[arg(long, value_name = "FILE")]
    pub plot: Option<std::path::PathBuf>,
    /// Speed of the reference node at t = 0: rpm when bare, e.g. 1500, or with a unit, "157 rad/s"
    /// (overrides [simulation] initial_speed).
    #[arg(long, value_name = "SPEED")]
    pub initial_speed: Option<String>,
    /// Cylinder N (from 1) misfires.
    #[arg(long, value_name = "N")]
    pub misfire: Option<usize>,
    /// Cylinder N (from 1) is cut out.
    #[arg(long, value_name = "N")]
    pub cut_out: Option<usize>,
    /// Report the RMS difference of two recorded traces and overlay them in the plot, e.g.
    /// applied@engine,torque@coupling (repeatable; replaces [simulation] compare).
    #[arg(long, value_name = "REFERENCE,OTHER")]
    pub compare: Vec<String>,
    /// Start of the comparison window, e.g. "40 ms" (overrides [simulation] compare_from).
    #[arg(long, value_name = "TIME")]
    pub compare_from: Option<String>,
    /// Plot against the crank angle of this node (degrees from its angle at t = 0 plus that angle) and add
    /// a last CSV column crank_angle_deg; records angle@NODE if not recorded.
    #[arg(long, value_name = "NODE")]
    pub crank_angle: Option<String>,
}

fn time_arg(text: &str, what: &str) -> Result<f64, Failure> {
    let t = text.trim();
    let v = match t.parse::<f64>() {
        Ok(v) => v,
        Err(_) => {
            parse_quantity(t, Quantity::Time).map_err(|e| Failure::Input(format!("error: --{what} '{text}': {e}")))?
        }
    };
    if !(v.is_finite() && v > 0.0) {
        return Err(Failure::Input(format!("error: --{what} must be a positive time, got '{text}'")));
    }
    Ok(v)
}

/// `--initial-speed`: rpm when bare, else a speed with its unit.
fn speed_arg(text: &str) -> Result<f64, Failure> {
    let t = text.trim();
    let v = match t.parse::<f64>() {
        Ok(rpm) => rpm * crate::units::RPM_TO_RAD_S,
        Err(_) => parse_quantity(t, Quantity::Speed)
            .map_err(|e| Failure::Input(format!("error: --initial-speed '{text}': {e}")))?,
    };
    if let Some(why) = holzer::units::speed_problem((v * crate::units::RAD_S_TO_RPM).abs()) {
        return Err(Failure::Input(format!("error: --initial-speed '{text}': {why}")));
    }
    Ok(v)
}

/// The run as the model file's [simulation] gives it, changed by the command-line options; with the name
/// of the crank-angle trace (`angle@NODE`) when --crank-angle asks for one.
fn simulation_spec(
    a: &SimulateArgs,
    model: &holzer::Model,
    system: &holzer::System,
) -> Result<(SimulationSpec, Option<String>), Failure> {
    let mut options = SimulateOptions::default();
    options.duration = a.duration.as_deref().map(|d| time_arg(d, "duration")).transpose()?;
    options.step = a.step.as_deref().map(|h| time_arg(h, "step")).transpose()?;
    options.record = a.record.clone();
    options.record_every = a.record_every.map(|k| k as usize);
    options.torsional_only = a.torsional;
    options.initial_speed = a.initial_speed.as_deref().map(speed_arg).transpose()?;
    options.compare = a
        .compare
        .iter()
        .map(|c| match c.split_once(',') {
            Some((x, y)) => Ok((x.trim().to_string(), y.trim().to_string())),
            None => Err(Failure::Input(format!(
                "error: --compare '{c}': expected REFERENCE,OTHER, e.g. applied@engine,torque@coupling"
            ))),
        })
        .collect::<Result<_, _>>()?;
    if let Some(f) = &a.compare_from {
        options.compare_from = Some(if f.trim() == "0" { 0.0 } else { time_arg(f, "compare-from")? });
    }
    let angle_name = a.crank_angle.as_ref().map(|n| format!("angle@{n}"));
    if let Some(name) = &angle_name {
        if system.node_index(a.crank_angle.as_deref().unwrap_or_default()).is_none() {
            return Err(Failure::Input(format!(
                "error: --crank-angle: unknown node '{}'",
                a.crank_angle.as_deref().unwrap_or_default()
            )));
        }
        // Record the crank angle too when only some traces are recorded.
        let file_record = model.simulation.as_ref().map(|s| s.record.clone()).unwrap_or_default();
        let record = if options.record.is_empty() { file_record } else { options.record.clone() };
        if !record.is_empty() && !record.contains(name) {
            options.record = record;
            options.record.push(name.clone());
        }
    }
    options.misfire = a.misfire;
    options.cut_out = a.cut_out;
    let mut spec = options.resolve(model)?;
    if let Some(kind) = a.main_bearings {
        spec.film_bearings = matches!(kind, MainBearingsArg::Film);
    }
    Ok((spec, angle_name))
}

/// Runs the command.
pub fn run(a: &SimulateArgs) -> Result<(), Failure> {
    let study = load::study(&a.model)?;
    let (model, system) = (study.model(), study.system());
    let plot_kind = a.plot.as_deref().map(render::output::plot_kind).transpose()?;
    let output_kind = (a.output.as_deref())
        .map(|p| render::output::by_extension(p, "--output", &[("csv", Format::Csv), ("json", Format::Json)]))
        .transpose()?;
    load::check_outputs(&a.model, &study, &[a.output.as_deref(), a.plot.as_deref()], Vec::new())?;
    let (spec, angle_name) = simulation_spec(a, model, system)?;
    let show = std::io::stderr().is_terminal() && spec.duration / spec.step > 2e4;
    let mut last = -1.0;
    let mut progress = |f: f64| {
        if show && (f - last >= 0.01 || f >= 1.0) {
            last = f;
            eprint!("\rsimulating {:5.1} %", 100.0 * f);
            if f >= 1.0 {
                eprintln!();
            }
        }
    };
    let mut traces = study.simulate_spec(&spec, a.torsional, &mut progress)?;
    traces.notes.extend(transient::at_rest_note(&spec));
    let comparisons = spec
        .compare
        .iter()
        .map(|(x, y)| transient::compare(&traces, x, y, spec.compare_from))
        .collect::<Result<Vec<_>, _>>()?;
    let crank = angle_name.as_ref().map(|name| {
        let (q, at) = name.split_once('@').unwrap_or_default();
        traces.find(q, at).map(|s| s.values.iter().map(|x| x.to_degrees()).collect::<Vec<f64>>()).unwrap_or_default()
    });
    let heading = render::table::header(model, system, &a.model.model);
    let report = SimulationReport { traces: &traces, comparisons: &comparisons, crank: crank.as_deref(), heading };
    render::report::emit(a.model.format, &report)?;
    if let (Some(path), Some(kind)) = (&a.output, output_kind) {
        // The file holds what --format would print.
        render::report::write_file(path, &render::report::text(kind, &report)?)?;
    }
    if let (Some(path), Some(kind)) = (&a.plot, plot_kind) {
        let index = |name: &str| {
            let (q, at) = name.split_once('@').unwrap_or_default();
            traces.series.iter().position(|s| s.quantity == q.trim() && s.at == at.trim())
        };
        let overlays = spec.compare.iter().filter_map(|(x, y)| Some((index(x)?, index(y)?))).collect();
        let opts = render::plot::TracePlot { overlays, crank_angle: crank.clone(), angle: a.angle_unit };
        render::plot::traces(model, &traces, path, kind, &opts)?;
    }
    Ok(())
}

/// The run: traces and comparisons, the crank angle for the CSV, the heading naming the model for the table.
struct SimulationReport<'a> {
    traces: &'a Traces,
    comparisons: &'a [transient::TraceComparison],
    crank: Option<&'a [f64]>,
    heading: String,
}

impl Serialize for SimulationReport<'_> {
    /// The traces' fields and `comparisons` in one object, through serde_json's map as the contract has it.
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut v = serde_json::to_value(self.traces).map_err(S::Error::custom)?;
        if let Some(obj) = v.as_object_mut() {
            obj.insert("comparisons".into(), serde_json::to_value(self.comparisons).map_err(S::Error::custom)?);
        }
        v.serialize(serializer)
    }
}

impl Report for SimulationReport<'_> {
    const JSON: JsonLayout = JsonLayout::Compact;

    fn table(&self) -> String {
        self.heading.clone() + &summary(self.traces) + &comparison_table(self.comparisons) + &checks(self.traces)
    }

    /// `time_s`, then one column per trace named `<quantity>@<place>`, then `crank_angle_deg` if asked for.
    fn csv_header(&self) -> Vec<String> {
        let traces = self.traces.series.iter().map(|s| format!("{}@{}", s.quantity, s.at));
        let crank = self.crank.map(|_| "crank_angle_deg".to_string());
        std::iter::once("time_s".to_string()).chain(traces).chain(crank).collect()
    }

    /// One row per recorded time.
    fn csv_rows(&self) -> Rows<'_> {
        let t = self.traces;
        Box::new(t.time.iter().enumerate().map(move |(i, time)| {
            // k h carries rounding in its last bit (5 x 1e-6 = 4.9999999999999996e-6): print to the femtosecond.
            let time = ((time * 1e15).round() / 1e15).to_string();
            let values = t.series.iter().map(|s| s.values[i].to_string());
            let crank = self.crank.map(|c| c[i].to_string());
            std::iter::once(time).chain(values).chain(crank).collect()
        }))
    }
}

fn comparison_table(c: &[transient::TraceComparison]) -> String {
    if c.is_empty() {
        return String::new();
    }
    let mut out = format!("\nComparison from {} s to the end of the run:\n\n", sig(c[0].from_s, 6));
    let mut tab = Table::new([
        "reference",
        "other",
        "unit",
        "mean ref",
        "mean other",
        "rms ref",
        "rms difference",
        "relative",
        "max difference",
    ]);
    for x in c {
        tab.row([
            x.reference.clone(),
            x.other.clone(),
            x.unit.clone(),
            sig(x.mean_reference, 5),
            sig(x.mean_other, 5),
            sig(x.rms_reference, 5),
            sig(x.rms_difference, 5),
            format!("{:.2} %", 100.0 * x.relative),
            sig(x.max_difference, 5),
        ]);
    }
    out.push_str(&tab.render());
    out
}

fn summary(t: &Traces) -> String {
    let (h0, h1) = t.step_range;
    let mut out = format!(
        "\nTime-domain run: {} s in {} steps (step {} .. {} s), {} recorded points\n\n",
        t.time.last().copied().unwrap_or(0.0),
        t.steps,
        sig(h0, 4),
        sig(h1, 4),
        t.time.len()
    );
    let mut tab = Table::new(["trace", "unit", "min", "max", "mean", "last"]);
    for s in &t.series {
        let (lo, hi) = s.values.iter().fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
        let mean = s.values.iter().sum::<f64>() / s.values.len().max(1) as f64;
        let last = s.values.last().copied().unwrap_or(0.0);
        tab.row([
            format!("{}@{}", s.quantity, s.at),
            s.unit.to_string(),
            sig(lo, 5),
            sig(hi, 5),
            sig(mean, 5),
            sig(last, 5),
        ]);
    }
    out.push_str(&tab.render());
    for n in &t.notes {
        out.push_str(&format!("\nnote: {n}\n"));
    }
    out
}

/// Rated couplings' transient peaks against T_Kmax1 and T_Kmax2.
fn checks(t: &Traces) -> String {
    if t.checks.is_empty() {
        return String::new();
    }
    let mut table = Table::new(["coupling", "check", "peak [N m]", "limit [N m]", "at [s]", "utilisation", "result"]);
    for c in &t.checks {
        table.row([
            c.element.clone(),
            c.criterion.to_string(),
            sig(c.value, 5),
            sig(c.limit, 5),
            sig(c.time_s.unwrap_or(0.0), 5),
            format!("{:.3}", c.utilisation),
            if c.pass { "pass" } else { "FAIL" }.to_string(),
        ]);
    }
    format!("\nTransient peaks against the catalogue's maximum torques (docs/checks.md)\n\n{}", table.render())
}
