//! `holzer modes MODEL`: natural frequencies, mode shapes, energy distribution.

use holzer::modal::{Mode, Modes};
use holzer::{Model, System};

use serde::Serialize;

use crate::render::report::{columns, Report, Rows};
use crate::render::table::{mode_name, sig, Table};
use crate::{load, render, Failure, ModesArgs};

/// Runs the command.
pub fn run(a: &ModesArgs) -> Result<(), Failure> {
    let study = load::study(&a.model)?;
    let (model, system) = (study.model(), study.system());
    let options = load::modal_options(&a.select)?;
    let kind = a.plot.as_deref().map(render::output::plot_kind).transpose()?;
    load::check_outputs(&a.model, &study, &[a.plot.as_deref()], Vec::new())?;
    let modes = study.modes(&options)?;
    render::report::emit(a.model.format, &ModesReport { modes: &modes, model, system })?;
    if let (Some(path), Some(kind)) = (&a.plot, kind) {
        let chosen = a.plot_modes.as_deref().map(render::mode_plot::parse_mode_list).transpose()?;
        render::mode_plot::modes(model, system, &modes, chosen.as_deref(), path, kind)?;
    }
    Ok(())
}

/// Name and share of the largest entry.
fn largest<'a>(names: &'a [String], shares: &[f64]) -> (&'a str, f64) {
    let mut best = (0, 0.0);
    for (i, &v) in shares.iter().enumerate() {
        if v > best.1 {
            best = (i, v);
        }
    }
    (names.get(best.0).map(String::as_str).unwrap_or(""), best.1)
}

fn pct(x: f64) -> String {
    format!("{:.1} %", 100.0 * x)
}

/// The modes, and for the table the model they belong to.
#[derive(Serialize)]
#[serde(transparent)]
struct ModesReport<'a> {
    modes: &'a Modes,
    #[serde(skip)]
    model: &'a Model,
    #[serde(skip)]
    system: &'a System,
}

impl Report for ModesReport<'_> {
    fn table(&self) -> String {
        table(self.model, self.system, self.modes)
    }

    fn csv_header(&self) -> Vec<String> {
        columns(&[
            "mode",
            "frequency_hz",
            "rigid_body",
            "damped_frequency_hz",
            "damping_ratio",
            "quantity",
            "place",
            "value",
            "number",
        ])
    }

    /// One row per mode, quantity (shape, kinetic and strain energy) and place.
    fn csv_rows(&self) -> Rows<'_> {
        let modes = self.modes;
        let opt = |x: Option<f64>| x.map_or(String::new(), |v| v.to_string());
        Box::new(modes.modes.iter().flat_map(move |m| {
            let lead = vec![
                m.index.to_string(),
                m.frequency_hz.to_string(),
                m.rigid_body.to_string(),
                opt(m.damped_frequency_hz),
                opt(m.damping_ratio),
            ];
            let direction = m.direction_energy.map(|d| vec![d.torsion, d.bending, d.axial]).unwrap_or_default();
            let directions: &'static [String] = if direction.is_empty() { &[] } else { direction_names() };
            [
                ("shape", &modes.nodes[..], m.shape.clone()),
                ("kinetic_energy", &modes.nodes[..], m.kinetic_energy.clone()),
                ("strain_energy", &modes.shafts[..], m.strain_energy.clone()),
                ("direction_energy", directions, direction),
            ]
            .into_iter()
            .flat_map(move |(quantity, names, values)| {
                let lead = lead.clone();
                names.iter().zip(values.into_iter()).map(move |(n, v)| {
                    let mut row = lead.clone();
                    row.extend([quantity.to_string(), n.clone(), v.to_string(), m.number.to_string()]);
                    row
                })
            })
        }))
    }
}

/// The places of the `direction_energy` rows.
fn direction_names() -> &'static [String] {
    static NAMES: std::sync::OnceLock<Vec<String>> = std::sync::OnceLock::new();
    NAMES.get_or_init(|| ["torsion", "bending", "axial"].map(String::from).to_vec())
}

fn table(model: &Model, system: &System, modes: &Modes) -> String {
    let file = std::path::Path::new(model.source.as_ref().map(|s| s.name.as_str()).unwrap_or("model"));
    let mut out = render::table::header(model, system, file);
    out.push_str(&format!("solver: {:?}\n\n", modes.method).to_lowercase());
    let damped = modes.modes.iter().any(|m| m.damping_ratio.is_some() || m.damped_frequency_hz.is_some());
    let mut head = vec!["mode", "frequency [Hz]"];
    if damped {
        head.extend(["damped [Hz]", "zeta"]);
    }
    head.extend(["most kinetic energy", "most strain energy", "vibration nodes in"]);
    let coupled = modes.modes.iter().any(|m| m.direction_energy.is_some());
    if coupled {
        head.extend(["kind", "torsion / bending / axial"]);
    }
    let mut t = Table::new(head);
    for m in &modes.modes {
        let mut row =
            vec![m.number.to_string(), if m.rigid_body { "0 (rigid body)".into() } else { sig(m.frequency_hz, 6) }];
        if damped {
            row.push(m.damped_frequency_hz.map_or("-".into(), |f| sig(f, 6)));
            row.push(m.damping_ratio.map_or("-".into(), |z| sig(z, 3)));
        }
        let (kn, ks) = largest(&modes.nodes, &m.kinetic_energy);
        row.push(format!("{kn} {}", pct(ks)));
        if m.rigid_body {
            row.push("-".into());
        } else {
            let (sn, ss) = largest(&modes.shafts, &m.strain_energy);
            row.push(format!("{sn} {}", pct(ss)));
        }
        row.push(match m.nodes_in.len() {
            0 => "-".into(),
            1..=3 => m.nodes_in.join(", "),
            _ => format!("{}, ... ({} elements)", m.nodes_in[..2].join(", "), m.nodes_in.len()),
        });
        if let (Some(d), Some(k)) = (&m.direction_energy, m.kind) {
            row.push(k.name().to_string());
            row.push(format!("{:.0} / {:.0} / {:.0} %", 100.0 * d.torsion, 100.0 * d.bending, 100.0 * d.axial));
        }
        t.row(row);
    }
    out.push_str(&t.render());
    out.push_str("\nMode shapes (angle in each node's own speed frame, largest |value| = 1):\n");
    for chunk in modes.modes.chunks(8) {
        let mut head = vec!["node".to_string()];
        head.extend(chunk.iter().map(|m| mode_name(modes, m)));
        let mut t = Table::new(head);
        for &i in &system.display_order {
            let mut row = vec![modes.nodes[i].clone()];
            row.extend(chunk.iter().map(|m: &Mode| format!("{:.4}", m.shape[i])));
            t.row(row);
        }
        out.push('\n');
        out.push_str(&t.render());
    }
    for n in &modes.notes {
        out.push_str(&format!("\nnote: {n}\n"));
    }
    out
}
