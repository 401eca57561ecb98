//! `holzer forced MODEL --speed 1100:2400:10`: steady-state forced response over the speed range.

use clap::Args;
use holzer::forced::{self, ForcedOptions, ForcedResponse, OrderKey, Series};

use serde::Serialize;

use crate::render::report::{columns, JsonLayout, Report, Rows};
use crate::render::table::{sig, Table};
use crate::{load, render, Failure, ModelArgs};

/// Options of `holzer forced`.
#[derive(Args)]
pub struct ForcedArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// Speeds of the reference node in rpm: start:stop:step (both ends included), min:max (200 equal
    /// steps) or one speed (default: [analysis] speed_range in 200 steps).
    #[arg(long, value_name = "START:STOP:STEP")]
    pub speed: Option<String>,
    /// Keep only these orders: start:stop:step or a comma list.
    #[arg(long, value_name = "ORDERS")]
    pub orders: Option<String>,
    /// Also report the twist between two nodes, e.g. --twist pulley:flywheel (repeatable).
    #[arg(long, value_name = "A:B")]
    pub twist: Vec<String>,
    /// Cylinder N (from 1) misfires: its pressure is the motored curve.
    #[arg(long, value_name = "N")]
    pub misfire: Option<usize>,
    /// Cylinder N (from 1) is cut out: no gas torque (its piston's inertia torque stays).
    #[arg(long, value_name = "N")]
    pub cut_out: Option<usize>,
    /// With a [crankshaft]: the response of its equivalent torsional chain to the cylinder torques, instead
    /// of the 3D frame's to the pin forces (which adds axial@ and bending@ at the crank's nodes).
    #[arg(long)]
    pub torsional: bool,
    /// Draw the order response (each significant order and the synthesis) against speed (.svg or .png).
    #[arg(long, value_name = "FILE")]
    pub plot: Option<std::path::PathBuf>,
    /// Quantity to plot: angle, twist, torque, stress, damper_power, axial or bending (default: the first --twist or
    /// [analysis] twists pair, else the torque with the largest synthesis).
    #[arg(long, value_name = "QUANTITY")]
    pub plot_quantity: Option<String>,
    /// Place to plot (node, shaft, damper or a twist pair `a-b`).
    #[arg(long, value_name = "PLACE")]
    pub plot_at: Option<String>,
    /// Run operating cases together and report the worst of every check: `all` (as modelled, couplings
    /// nominal and warm, stiffness and psi at +-tolerance, each damper seized and removed, each cylinder
    /// misfiring, then the model's [[case]]s) or a comma list of [[case]] names. Prints the checks, not
    /// the series.
    #[arg(long, value_name = "all|NAMES")]
    pub cases: Option<String>,
    /// With --cases all: the flexible couplings' stiffness tolerance (fraction).
    #[arg(long, value_name = "FRACTION", default_value_t = 0.15)]
    pub stiffness_tolerance: f64,
    /// With --cases all: the flexible couplings' relative damping tolerance (fraction).
    #[arg(long, value_name = "FRACTION", default_value_t = 0.2)]
    pub damping_tolerance: f64,
    /// Unit of angles and twists in the plot (tables, JSON and CSV stay in rad).
    #[arg(long, value_enum, value_name = "UNIT", default_value_t = crate::render::chart::PlotAngle::Rad)]
    pub angle_unit: crate::render::chart::PlotAngle,
}

/// Runs the command.
pub fn run(a: &ForcedArgs) -> Result<(), Failure> {
    let study = load::study(&a.model)?;
    let (model, system) = (study.model(), study.system());
    let kind = a.plot.as_deref().map(render::output::plot_kind).transpose()?;
    load::check_outputs(&a.model, &study, &[a.plot.as_deref()], Vec::new())?;
    let mut options = ForcedOptions::default();
    if let Some(text) = &a.speed {
        options.speeds_rpm = forced::parse_speeds(text).map_err(|e| Failure::Input(format!("error: --speed: {e}")))?;
    }
    options.orders = a
        .orders
        .as_deref()
        .map(holzer::campbell::parse_orders)
        .transpose()
        .map_err(|e| Failure::Input(format!("error: --orders: {e}")))?;
    let mut twists = Vec::new();
    for t in &a.twist {
        let Some((p, q)) = t.split_once(':') else {
            return Err(Failure::Input(format!("error: --twist '{t}': expected two node names as A:B")));
        };
        twists.push((p.trim().to_string(), q.trim().to_string()));
    }
    options.twists = twists.clone();
    options.engine = holzer::excitation::ExcitationOptions { misfire: a.misfire, cut_out: a.cut_out };
    options.torsional_only = a.torsional;
    if let Some(spec) = &a.cases {
        if a.plot.is_some() {
            return Err(Failure::Input(
                "error: --cases reports checks; --plot draws one case: run without --cases".into(),
            ));
        }
        let cases = super::cases::select(model, spec, a.stiffness_tolerance, a.damping_tolerance)?;
        let result = holzer::cases::run(&study, &cases, &options)?;
        let heading = render::table::header(model, system, &a.model.model);
        return render::report::emit(a.model.format, &super::cases::CasesReport { result: &result, heading });
    }
    let response = study.forced(&options)?;
    let heading = render::table::header(model, system, &a.model.model);
    render::report::emit(a.model.format, &ForcedReport { response: &response, heading })?;
    if let (Some(path), Some(kind)) = (&a.plot, kind) {
        let (quantity, at) = plot_choice(a, model, &twists, &response)?;
        render::plot::order_response(model, &response, &quantity, &at, a.angle_unit, path, kind)?;
    }
    Ok(())
}

/// Largest value of a series and the speed where it occurs.
fn peak(r: &ForcedResponse, s: &Series) -> (f64, f64) {
    let mut best = (0.0, r.speeds_rpm.first().copied().unwrap_or(0.0));
    for (v, n) in s.values.iter().zip(&r.speeds_rpm) {
        if *v > best.0 {
            best = (*v, *n);
        }
    }
    best
}

fn summary(r: &ForcedResponse) -> String {
    let mut out = format!(
        "\nForced response at {} speeds, {}..{} rpm of '{}', {} orders; synthesis as half-range (max - min)/2, peak-to-peak = 2 x half-range\n\n",
        r.speeds_rpm.len(),
        r.speeds_rpm.first().copied().unwrap_or(0.0),
        r.speeds_rpm.last().copied().unwrap_or(0.0),
        r.reference,
        r.orders.len()
    );
    let mut t = Table::new(["place", "quantity", "largest synthesis", "unit", "at [rpm]", "dominant order"]);
    for s in r.series.iter().filter(|s| s.order == OrderKey::Synthesis && s.quantity != "angle") {
        let (v, n) = peak(r, s);
        // The order with the largest amplitude at that speed.
        let i = r.speeds_rpm.iter().position(|x| *x == n).unwrap_or(0);
        let dominant = r
            .series
            .iter()
            .filter(|o| o.quantity == s.quantity && o.at == s.at && o.order != OrderKey::Synthesis)
            .max_by(|a, b| a.values[i].total_cmp(&b.values[i]))
            .map(|o| match o.order {
                OrderKey::Order(q) => crate::render::table::order_label(q),
                OrderKey::Synthesis => String::new(),
            })
            .unwrap_or_default();
        let dominant = if v > 0.0 { dominant } else { "-".to_string() };
        let (v, unit) = if s.unit == "Pa" { (v / 1e6, "MPa") } else { (v, s.unit) };
        t.row([s.at.clone(), s.quantity.to_string(), sig(v, 5), unit.to_string(), format!("{n}"), dominant]);
    }
    out.push_str(&t.render());
    out.push_str(&checks(r));
    out
}

/// The checks of rated couplings and dampers, each at its worst speed.
fn checks(r: &ForcedResponse) -> String {
    if r.checks.is_empty() {
        return String::new();
    }
    let mut t = Table::new(["element", "check", "value", "limit", "unit", "at [rpm]", "utilisation", "result"]);
    for c in &r.checks {
        t.row(check_row(c, None));
    }
    let failed = r.checks.iter().filter(|c| !c.pass).count();
    let verdict = if failed == 0 { "all pass".to_string() } else { format!("{failed} FAIL") };
    format!("\nChecks over the speed range (worst speed; docs/checks.md): {verdict}\n\n{}", t.render())
}

/// A check's table cells: element, check, (the case, when given), value, limit, unit, speed, utilisation,
/// result.
pub(crate) fn check_row(c: &holzer::forced::checks::Check, case: Option<&str>) -> Vec<String> {
    let mut row = vec![format!("{} '{}'", c.kind, c.element), c.criterion.to_string()];
    row.extend(case.map(str::to_string));
    row.extend([
        sig(c.value, 5),
        sig(c.limit, 5),
        c.unit.to_string(),
        format!("{}", c.speed_rpm),
        format!("{:.3}", c.utilisation),
        if c.pass { "pass" } else { "FAIL" }.to_string(),
    ]);
    row
}

/// The response, and for the table the heading naming the model.
#[derive(Serialize)]
#[serde(transparent)]
struct ForcedReport<'a> {
    response: &'a ForcedResponse,
    #[serde(skip)]
    heading: String,
}

impl Report for ForcedReport<'_> {
    const JSON: JsonLayout = JsonLayout::Compact;

    fn table(&self) -> String {
        self.heading.clone() + &summary(self.response)
    }

    fn csv_header(&self) -> Vec<String> {
        columns(&["quantity", "at", "order", "unit", "speed_rpm", "value"])
    }

    /// One row per series and speed.
    fn csv_rows(&self) -> Rows<'_> {
        let r = self.response;
        Box::new(r.series.iter().flat_map(move |s| {
            let order = match s.order {
                OrderKey::Order(q) => q.to_string(),
                OrderKey::Synthesis => "synthesis".into(),
            };
            s.values.iter().zip(&r.speeds_rpm).map(move |(v, n)| {
                vec![
                    s.quantity.to_string(),
                    s.at.clone(),
                    order.clone(),
                    s.unit.to_string(),
                    n.to_string(),
                    v.to_string(),
                ]
            })
        }))
    }
}

fn plot_choice(
    a: &ForcedArgs,
    model: &holzer::Model,
    twists: &[(String, String)],
    r: &ForcedResponse,
) -> Result<(String, String), Failure> {
    let pair = twists.first().or(model.analysis.twists.first()).map(|(p, q)| format!("{p}-{q}"));
    let (quantity, at) = match (&a.plot_quantity, &a.plot_at, pair) {
        (Some(q), Some(at), _) => (q.clone(), at.clone()),
        (None, Some(at), _) => {
            let q = ["twist", "torque", "angle", "damper_power", "stress"]
                .into_iter()
                .find(|q| r.find(q, at, OrderKey::Synthesis).is_some())
                .unwrap_or("angle");
            (q.to_string(), at.clone())
        }
        (q, None, Some(pair)) if q.as_deref().is_none_or(|q| q == "twist") => ("twist".into(), pair),
        (q, None, _) => {
            let quantity = q.clone().unwrap_or_else(|| "torque".into());
            let best = r
                .series
                .iter()
                .filter(|s| s.quantity == quantity && s.order == OrderKey::Synthesis)
                .max_by(|x, y| peak(r, x).0.total_cmp(&peak(r, y).0))
                .map(|s| s.at.clone())
                .ok_or_else(|| {
                    Failure::Input(format!("error: --plot-quantity '{quantity}': no such quantity in the results"))
                })?;
            (quantity, best)
        }
    };
    if r.find(&quantity, &at, OrderKey::Synthesis).is_none() {
        return Err(Failure::Input(format!("error: nothing to plot: no '{quantity}' at '{at}'")));
    }
    Ok((quantity, at))
}
