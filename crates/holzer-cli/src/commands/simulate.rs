//! `holzer simulate MODEL`: a time-domain run (`[simulation]`), traces to CSV and plots.

use std::io::IsTerminal;

use clap::Args;
use holzer::transient::{self, SimulationSpec, Traces};
use holzer::units::{parse_quantity, Quantity};

use crate::render::table::{sig, Table};
use crate::{load, render, Failure, Format, ModelArgs};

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
    /// Write the traces to this CSV file: time_s, then one column per quantity@place.
    #[arg(long, value_name = "FILE")]
    pub output: Option<std::path::PathBuf>,
    /// Draw the traces against time (.svg or .png), one panel per quantity.
    #[arg(long, value_name = "FILE")]
    pub plot: Option<std::path::PathBuf>,
    /// Cylinder N (from 1) misfires.
    #[arg(long, value_name = "N")]
    pub misfire: Option<usize>,
    /// Cylinder N (from 1) is cut out.
    #[arg(long, value_name = "N")]
    pub cut_out: Option<usize>,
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

/// Runs the command.
pub fn run(a: &SimulateArgs) -> Result<(), Failure> {
    let (model, system) = load::model_and_system(&a.model)?;
    let plot_kind = a.plot.as_deref().map(render::output::plot_kind).transpose()?;
    let mut spec: SimulationSpec = match (&model.simulation, &a.duration, &a.step) {
        (Some(s), _, _) => s.clone(),
        (None, Some(_), Some(_)) => SimulationSpec::new(1.0, 1.0),
        (None, _, _) => {
            return Err(Failure::Input(format!(
                "error: {}: no [simulation] table; add one (see docs/model-format.md) or give --duration and --step",
                a.model.model.display()
            )))
        }
    };
    if model.simulation.is_none() {
        spec.engine = model.engine.as_ref().map(|_| Default::default());
        spec.excitations = true;
    }
    if let Some(d) = &a.duration {
        spec.duration = time_arg(d, "duration")?;
    }
    if let Some(h) = &a.step {
        spec.step = time_arg(h, "step")?;
    }
    if !a.record.is_empty() {
        spec.record = a.record.clone();
    }
    if a.misfire.is_some() || a.cut_out.is_some() {
        let Some(opts) = spec.engine.as_mut() else {
            return Err(Failure::Input(
                "error: --misfire and --cut-out need an [engine] that fires in the simulation".into(),
            ));
        };
        opts.misfire = a.misfire;
        opts.cut_out = a.cut_out;
    }
    if spec.step > spec.duration {
        return Err(Failure::Input(format!(
            "error: the step ({} s) is larger than the duration ({} s)",
            spec.step, spec.duration
        )));
    }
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
    let traces = transient::simulate_with_progress(&model, &system, &spec, &mut progress)?;
    match a.model.format {
        Format::Table => {
            crate::out!("{}", super::modes::header(&model, &system, &a.model.model));
            crate::out!("{}", summary(&traces));
        }
        Format::Json => crate::outln!("{}", serde_json::to_string(&traces).map_err(|e| Failure::Run(e.to_string()))?),
        Format::Csv => crate::out!("{}", csv(&traces)),
    }
    if let Some(path) = &a.output {
        let text = csv(&traces);
        render::output::write_via_temporary(path, |tmp| {
            std::fs::write(tmp, text.as_bytes()).map_err(|e| e.to_string())
        })?;
        eprintln!("wrote {}", path.display());
    }
    if let (Some(path), Some(kind)) = (&a.plot, plot_kind) {
        render::plot::traces(&model, &traces, path, kind)?;
        eprintln!("wrote {}", path.display());
    }
    Ok(())
}

/// `time_s`, then one column per trace named `<quantity>@<place>`.
pub fn csv(t: &Traces) -> String {
    let mut out = String::from("time_s");
    for s in &t.series {
        out.push(',');
        out.push_str(&super::modes::csv_field(&format!("{}@{}", s.quantity, s.at)));
    }
    out.push('\n');
    for (i, time) in t.time.iter().enumerate() {
        // k h carries rounding in its last bit (5 x 1e-6 = 4.9999999999999996e-6): print to the femtosecond.
        out.push_str(&format!("{}", (time * 1e15).round() / 1e15));
        for s in &t.series {
            out.push_str(&format!(",{}", s.values[i]));
        }
        out.push('\n');
    }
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
