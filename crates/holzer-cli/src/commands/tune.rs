//! `holzer tune MODEL --damper NAME --speed A:B:S --objective twist:a:b|stress:SHAFT|torque:SHAFT`: the
//! damper's ring inertia, stiffness and damping that minimise the objective's largest synthesised value over
//! the speeds (docs/tuning.md); before and after, `--plot` of both curves, `--output` the tuned model.

use std::path::PathBuf;

use clap::Args;
use holzer::forced::{self, ForcedOptions};
use holzer::model::parameter::Parameter;
use holzer::tune::{Objective, TuneOptions, TuneParameter, TuneResult};
use serde::Serialize;

use crate::render::report::{JsonLayout, Report};
use crate::render::table::{sig, Table};
use crate::{load, render, Failure, ModelArgs};

/// Options of `holzer tune`.
#[derive(Args)]
pub struct TuneArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// The [[damper]] to design.
    #[arg(long, value_name = "NAME")]
    pub damper: String,
    /// What to keep small: twist:<node>:<node>, stress:<shaft> or torque:<shaft> (its synthesis).
    #[arg(long, value_name = "OBJECTIVE")]
    pub objective: String,
    /// Speeds of the reference node in rpm: start:stop:step (default: [analysis] speed_range, 200 steps).
    #[arg(long, value_name = "START:STOP:STEP")]
    pub speed: Option<String>,
    /// Keep only these orders: start:stop:step or a comma list.
    #[arg(long, value_name = "ORDERS")]
    pub orders: Option<String>,
    /// Hold a parameter at the model's value: ring_inertia, stiffness or damping (repeatable).
    #[arg(long, value_name = "PARAM")]
    pub keep: Vec<String>,
    /// Bounds of the ring inertia as factors of the model's, LOW:HIGH.
    #[arg(long, value_name = "LOW:HIGH", default_value = "0.5:2")]
    pub ring_range: String,
    /// Write the model with the tuned damper here (TOML; comments and units kept).
    #[arg(long, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Draw the objective against speed, before and after (.svg or .png).
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
    /// Unit of angles and twists in the plot.
    #[arg(long, value_enum, value_name = "UNIT", default_value_t = crate::render::chart::PlotAngle::Rad)]
    pub angle_unit: crate::render::chart::PlotAngle,
}

/// Runs the command.
pub fn run(a: &TuneArgs) -> Result<(), Failure> {
    let study = load::study(&a.model)?;
    let kind = a.plot.as_deref().map(render::output::plot_kind).transpose()?;
    if let Some(out) = &a.output {
        if !out.extension().is_some_and(|e| e.eq_ignore_ascii_case("toml")) {
            return Err(Failure::Input(format!("error: --output '{}': expected a .toml file", out.display())));
        }
    }
    load::check_outputs(&a.model, &study, &[a.plot.as_deref(), a.output.as_deref()], Vec::new())?;
    let input = |flag: &str, e: String| Failure::Input(format!("error: {flag}: {e}"));
    let objective = Objective::parse(&a.objective).map_err(|e| input("--objective", e))?;
    let mut forced = ForcedOptions::default();
    if let Some(text) = &a.speed {
        forced.speeds_rpm = forced::parse_speeds(text).map_err(|e| input("--speed", e))?;
    }
    forced.orders =
        a.orders.as_deref().map(holzer::campbell::parse_orders).transpose().map_err(|e| input("--orders", e))?;
    let mut options = TuneOptions::new(&a.damper, objective, forced);
    options.keep =
        a.keep.iter().map(|k| TuneParameter::parse(k)).collect::<Result<_, _>>().map_err(|e| input("--keep", e))?;
    options.ring_range = a
        .ring_range
        .split_once(':')
        .and_then(|(l, h)| Some((l.trim().parse().ok()?, h.trim().parse().ok()?)))
        .ok_or_else(|| input("--ring-range", format!("'{}': expected LOW:HIGH factors, e.g. 0.5:2", a.ring_range)))?;
    let result = holzer::tune::tune(&study, &options)?;
    // The design is printed first, so that a model file that cannot be written back loses nothing.
    let heading = render::table::header(study.model(), study.system(), &a.model.model);
    render::report::emit(a.model.format, &TuneReport { r: &result, heading })?;
    if let Some(out) = &a.output {
        write_model(a, study.model(), &result, out)?;
    }
    if let (Some(path), Some(kind)) = (&a.plot, kind) {
        render::tune_plot::tune(study.model(), &result, a.angle_unit, path, kind)?;
    }
    Ok(())
}

fn write_model(a: &TuneArgs, model: &holzer::Model, r: &TuneResult, out: &std::path::Path) -> Result<(), Failure> {
    let text = std::fs::read_to_string(&a.model.model)
        .map_err(|e| Failure::Input(format!("error: cannot read '{}': {e}", a.model.model.display())))?;
    let (p, q) = (r.initial, r.parameters);
    let mut changes = Vec::new();
    let mut fitted = model.clone();
    for (field, old, new) in [
        ("ring_inertia", p.ring_inertia, q.ring_inertia),
        ("stiffness", p.stiffness.unwrap_or(0.0), q.stiffness.unwrap_or(0.0)),
        ("damping", p.damping, q.damping),
    ] {
        if old != new && old > 0.0 {
            let param = Parameter::parse(&format!("damper.{}.{field}", r.damper))
                .map_err(|e| Failure::Input(format!("error: {e}")))?;
            fitted.set_parameter(&param, new).map_err(|e| Failure::Input(format!("error: {e}")))?;
            changes.push((param, new / old));
        }
    }
    let note = format!(
        "Damper '{}' tuned by holzer tune from {} against {}: peak {} -> {} {}",
        r.damper,
        a.model.model.display(),
        r.objective,
        sig(r.before.peak, 5),
        sig(r.after.peak, 5),
        r.unit
    );
    let edited = render::model_edit::scaled(
        &text,
        &fitted,
        &changes,
        &note,
        &render::model_edit::Relocation::new(&a.model.model, out),
    )
    .map_err(|e| Failure::Input(format!("error: --output '{}': {e}", out.display())))?;
    render::report::write_file(out, &edited)
}

/// The contract's JSON: damper, objective, parameters, before, after (and the rest of the result).
#[derive(Serialize)]
struct TuneReport<'a> {
    #[serde(flatten)]
    r: &'a TuneResult,
    #[serde(skip)]
    heading: String,
}

impl Report for TuneReport<'_> {
    const JSON: JsonLayout = JsonLayout::Pretty;

    fn table(&self) -> String {
        let r = self.r;
        let mut out = self.heading.clone();
        out.push_str(&format!(
            "\nDamper '{}' against {} over {} speeds: mode {} Hz without it, mass ratio mu {}; {} evaluations\n\n",
            r.damper,
            r.objective,
            r.speeds_rpm.len(),
            sig(r.mode_hz, 5),
            sig(r.mass_ratio, 4),
            r.evaluations
        ));
        let mut t = Table::new(["", "ring [kg m^2]", "stiffness [N m/rad]", "damping [N m s/rad]", "peak", "at [rpm]"]);
        let k = |x: Option<f64>| x.map_or("-".to_string(), |v| sig(v, 5));
        let unit = r.unit;
        t.row([
            "as modelled".into(),
            sig(r.initial.ring_inertia, 5),
            k(r.initial.stiffness),
            sig(r.initial.damping, 5),
            format!("{} {unit}", sig(r.before.peak, 5)),
            format!("{}", r.before.speed_rpm),
        ]);
        t.row([
            "Den Hartog".into(),
            sig(r.den_hartog.ring_inertia, 5),
            k(r.den_hartog.stiffness),
            sig(r.den_hartog.damping, 5),
            "-".into(),
            "-".into(),
        ]);
        t.row([
            "tuned".into(),
            sig(r.parameters.ring_inertia, 5),
            k(r.parameters.stiffness),
            sig(r.parameters.damping, 5),
            format!("{} {unit}", sig(r.after.peak, 5)),
            format!("{}", r.after.speed_rpm),
        ]);
        out.push_str(&t.render());
        let heat = match r.power_allowed_w {
            Some(p) => format!("damper power after: {} W of {} W allowed\n", sig(r.damper_power_w, 4), sig(p, 4)),
            None => format!("damper power after: {} W (no power_allowed given)\n", sig(r.damper_power_w, 4)),
        };
        out.push('\n');
        out.push_str(&heat);
        for n in &r.notes {
            out.push_str(&format!("note: {n}\n"));
        }
        out
    }
}
