//! `holzer check MODEL`: validates the model and shows what was assembled from it.

use std::path::Path;

use holzer::model::{CouplingLaw, End};
use holzer::{Model, System};
use serde::Serialize;

use crate::render::report::{columns, Report, Rows};
use crate::render::table::{sig, Table};
use crate::{load, render, CheckArgs, Failure};

/// Runs the command.
pub fn run(a: &CheckArgs) -> Result<(), Failure> {
    let study = load::study(&a.model)?;
    let (model, system) = (study.model(), study.system());
    let report = CheckReport { doc: document(model, system), model, system, file: &a.model.model };
    render::report::emit(a.model.format, &report)
}

/// The assembled model; the JSON document is built from the same parts as the table.
#[derive(Serialize)]
#[serde(transparent)]
struct CheckReport<'a> {
    doc: serde_json::Value,
    #[serde(skip)]
    model: &'a Model,
    #[serde(skip)]
    system: &'a System,
    #[serde(skip)]
    file: &'a Path,
}

fn rigid_body_modes(system: &System) -> usize {
    system.topology.grounded.iter().filter(|g| !**g).count()
}

fn document(model: &Model, system: &System) -> serde_json::Value {
    let nodes: Vec<_> = system
        .nodes
        .iter()
        .map(|n| serde_json::json!({"name": n.name, "inertia": n.inertia, "speed_ratio": n.ratio, "dof": n.dof}))
        .collect();
    let shafts: Vec<_> = model
        .shafts
        .iter()
        .map(|s| {
            serde_json::json!({"name": s.name, "between": [model.end_name(s.ends[0]), model.end_name(s.ends[1])],
            "stiffness": s.stiffness, "damping": s.damping, "own_inertia": s.own_inertia, "segments": s.segments})
        })
        .collect();
    let couplings: Vec<_> = model
        .couplings
        .iter()
        .map(|c| {
            let mut j = serde_json::json!({"name": c.name, "type": coupling_kind(c),
            "between": [model.end_name(c.ends[0]), model.end_name(c.ends[1])],
            "linear_stiffness": c.linear_stiffness(), "linear_damping": c.linear_damping(), "law": law(&c.law)});
            if let Some(r) = &c.rating {
                j["rating"] = serde_json::to_value(r).unwrap_or_default();
            }
            j
        })
        .collect();
    let dampers: Vec<_> = model
        .dampers
        .iter()
        .map(|d| {
            let mut j = serde_json::json!({"name": d.name, "type": damper_kind(d), "at": model.inertias[d.at].name,
                "ring_inertia": d.ring_inertia, "damping": d.damping, "stiffness": d.stiffness,
                "loss_factor": d.loss_factor});
            if let Some(g) = &d.gap {
                j["gap"] = serde_json::to_value(g).unwrap_or_default();
            }
            if let Some(n) = d.order {
                j["order"] = n.into();
            }
            if let Some(k) = d.maxwell_stiffness {
                j["maxwell_stiffness"] = k.into();
            }
            if let Some((hz, k, eta)) = &d.rubber_table {
                j["rubber_table"] =
                    serde_json::json!({"frequencies_hz": hz, "stiffness_factors": k, "loss_factors": eta});
            }
            if let Some(h) = &d.heat {
                j["heat"] = serde_json::to_value(h).unwrap_or_default();
            }
            j
        })
        .collect();
    let mut doc = serde_json::json!({"valid": true, "dofs": system.dofs(), "rigid_body_modes": rigid_body_modes(system),
        "reference": system.nodes[system.reference].name, "nodes": nodes, "shafts": shafts,
        "couplings": couplings, "dampers": dampers});
    if let Some(c) = &model.crankshaft {
        doc["crankshaft"] = crankshaft(c);
    }
    doc
}

/// The crankshaft's throw stiffness three ways (journal centre to journal centre, N m/rad), so an
/// engineer sees what a lumped model would have used.
fn crankshaft(c: &holzer::model::crankshaft::Crankshaft) -> serde_json::Value {
    let throws: Vec<_> = match c.equivalent_chain() {
        Ok(chain) => chain
            .throws
            .iter()
            .enumerate()
            .map(|(k, t)| {
                serde_json::json!({"name": format!("{}:throw{}", c.name, k + 1), "frame": t.frame,
                    "carter": t.carter, "ker_wilson": t.ker_wilson})
            })
            .collect(),
        Err(_) => Vec::new(),
    };
    serde_json::json!({"name": c.name, "frame_dofs": c.frame().frame.dofs(), "elements_per_part": c.elements_per_part,
        "rigid_zone": c.rigid_zone, "bearing_stiffness": c.bearing_stiffness, "throws": throws})
}

impl Report for CheckReport<'_> {
    /// One row per value of a node, shaft or coupling, in the JSON's names: `element,name,field,value`.
    fn csv_header(&self) -> Vec<String> {
        columns(&["element", "name", "field", "value"])
    }

    fn csv_rows(&self) -> Rows<'_> {
        let mut rows = Vec::new();
        let throws = &self.doc["crankshaft"]["throws"];
        let lists = [
            ("node", &self.doc["nodes"]),
            ("shaft", &self.doc["shafts"]),
            ("coupling", &self.doc["couplings"]),
            ("damper", &self.doc["dampers"]),
        ];
        for (element, list) in lists.into_iter().chain([("throw", throws)]) {
            for item in list.as_array().into_iter().flatten() {
                let name = item["name"].as_str().unwrap_or_default().to_string();
                for (field, value) in item.as_object().into_iter().flatten().filter(|(k, _)| *k != "name") {
                    let value = match value {
                        serde_json::Value::String(t) => t.clone(),
                        serde_json::Value::Array(a) => a
                            .iter()
                            .map(|v| v.as_str().map_or(v.to_string(), str::to_string))
                            .collect::<Vec<_>>()
                            .join(" - "),
                        other => other.to_string(),
                    };
                    rows.push(vec![element.to_string(), name.clone(), field.clone(), value]);
                }
            }
        }
        Box::new(rows.into_iter())
    }

    fn table(&self) -> String {
        let (model, system) = (self.model, self.system);
        let mut out = render::table::header(model, system, self.file);
        out.push_str(&format!("valid; {} rigid-body mode(s)\n\n", rigid_body_modes(system)));
        let mut t = Table::new(["node", "inertia [kg m^2]", "speed ratio", "dof"]);
        for &i in &system.display_order {
            let n = &system.nodes[i];
            t.row([n.name.clone(), sig(n.inertia, 5), sig(n.ratio, 6), n.dof.to_string()]);
        }
        out.push_str(&t.render());
        out.push('\n');
        let mut t = Table::new(["shaft", "between", "stiffness [N m/rad]", "own inertia [kg m^2]", "segments"]);
        for s in &model.shafts {
            let between = format!("{} - {}", model.end_name(s.ends[0]), model.end_name(s.ends[1]));
            t.row([s.name.clone(), between, sig(s.stiffness, 5), sig(s.own_inertia, 4), s.segments.to_string()]);
        }
        out.push_str(&t.render());
        if !model.couplings.is_empty() {
            let mut t = Table::new(["coupling", "type", "between", "linearised [N m/rad]", "law"]);
            for c in &model.couplings {
                let between = format!("{} - {}", model.end_name(c.ends[0]), model.end_name(c.ends[1]));
                t.row([c.name.clone(), coupling_kind(c).into(), between, sig(c.linear_stiffness(), 5), law(&c.law)]);
            }
            out.push('\n');
            out.push_str(&t.render());
        }
        out.push_str(&ratings(model));
        out.push_str(&dampers(model));
        if let Some(throws) = self.doc["crankshaft"]["throws"].as_array() {
            let mut t = Table::new(["throw stiffness [N m/rad]", "3D frame", "Carter", "Ker Wilson"]);
            for th in throws {
                let v = |k: &str| sig(th[k].as_f64().unwrap_or(f64::NAN), 4);
                t.row([th["name"].as_str().unwrap_or_default().to_string(), v("frame"), v("carter"), v("ker_wilson")]);
            }
            out.push_str(&format!(
                "\ncrankshaft '{}': {} frame DOFs; throw stiffness journal centre to journal centre by the 3D frame \
                 (unit-torque static solve, rigid zones {}, bearings {} N/m) and by the formulas:\n",
                self.doc["crankshaft"]["name"].as_str().unwrap_or_default(),
                self.doc["crankshaft"]["frame_dofs"],
                self.doc["crankshaft"]["rigid_zone"],
                sig(self.doc["crankshaft"]["bearing_stiffness"].as_f64().unwrap_or(f64::NAN), 3),
            ));
            out.push_str(&t.render());
        }
        if !model.gears.is_empty() {
            let mut t = Table::new(["gear", "between", "ratio"]);
            for g in &model.gears {
                let between =
                    format!("{} - {}", model.end_name(End::Node(g.ends[0])), model.end_name(End::Node(g.ends[1])));
                t.row([g.name.clone(), between, g.ratio.to_string()]);
            }
            out.push('\n');
            out.push_str(&t.render());
        }
        out
    }
}

fn coupling_kind(c: &holzer::model::Coupling) -> &'static str {
    if c.rating.is_some() {
        "flexible"
    } else {
        kind(&c.law)
    }
}

fn damper_kind(d: &holzer::model::Damper) -> &'static str {
    match d.kind {
        holzer::model::DamperKind::Viscous => "viscous",
        holzer::model::DamperKind::Tuned => "tuned",
        holzer::model::DamperKind::Pendulum => "pendulum",
    }
}

/// The flexible couplings' catalogue data, in the units of a catalogue.
fn ratings(model: &Model) -> String {
    let rated: Vec<_> = model.couplings.iter().filter_map(|c| c.rating.as_ref().map(|r| (c, r))).collect();
    if rated.is_empty() {
        return String::new();
    }
    let opt = |x: Option<f64>, scale: f64| x.map_or("-".to_string(), |x| sig(x * scale, 4));
    let mut t = Table::new([
        "flexible coupling",
        "part",
        "values",
        "C_Tdyn [kN m/rad]",
        "psi",
        "T_KN [kN m]",
        "T_Kmax1/2 [kN m]",
        "dT_Kmax [kN m]",
        "T_KW [kN m]",
        "P_KV [W]",
        "n_Kmax [rpm]",
    ]);
    for (c, r) in rated {
        let condition = match r.condition {
            holzer::model::flexible::Condition::Nominal => "nominal".to_string(),
            holzer::model::flexible::Condition::Warm => "warm".to_string(),
            holzer::model::flexible::Condition::Temperature(t) => format!("{} degC", sig(t, 4)),
        };
        let tables: Vec<&str> = [
            (r.frequency_table.is_some(), "frequency"),
            (r.temperature_table.is_some(), "temperature"),
            (r.load_table.is_some() && c.mean_torque.is_some(), "load"),
        ]
        .into_iter()
        .filter_map(|(given, name)| given.then_some(name))
        .collect();
        let condition = if tables.is_empty() { condition } else { format!("{condition}; over {}", tables.join(", ")) };
        let p_kv = match (r.power_loss_allowed, r.power_loss_limit(), r.ambient_temperature) {
            (Some(p), Some(l), Some(t)) if l != p => format!("{} ({} at {} degC)", sig(p, 4), sig(l, 4), sig(t, 4)),
            (p, _, _) => opt(p, 1.0),
        };
        t.row([
            c.name.clone(),
            r.part.clone().unwrap_or_else(|| "-".into()),
            condition,
            sig(r.dynamic_stiffness / 1e3, 5),
            sig(r.relative_damping, 4),
            opt(r.nominal_torque, 1e-3),
            match (r.max_torque, r.max_torque_rare) {
                (t1, Some(t2)) => format!("{} / {}", opt(t1, 1e-3), sig(t2 * 1e-3, 4)),
                (t1, None) => opt(t1, 1e-3),
            },
            opt(r.max_torque_range, 1e-3),
            opt(r.vibratory_torque, 1e-3),
            p_kv,
            opt(r.max_speed, holzer::units::RAD_S_TO_RPM),
        ]);
    }
    format!("\n{}", t.render())
}

/// The dampers: ring, coefficients, where the damping came from and the heat data.
fn dampers(model: &Model) -> String {
    if model.dampers.is_empty() {
        return String::new();
    }
    let mut t = Table::new([
        "damper",
        "type",
        "at",
        "ring [kg m^2]",
        "damping [N m s/rad]",
        "stiffness [N m/rad]",
        "damping from",
        "heat",
    ]);
    for d in &model.dampers {
        let from = match (&d.gap, d.order, d.maxwell_stiffness) {
            (_, Some(n), _) => format!("pendulum, order {}", sig(n, 4)),
            (Some(g), _, None) => format!("silicone gap, {} Pa s", sig(g.viscosity, 4)),
            (Some(g), _, Some(k)) => {
                format!("silicone gap, {} Pa s, Maxwell {} N m/rad", sig(g.viscosity, 4), sig(k, 4))
            }
            (None, _, Some(k)) => format!("given, Maxwell {} N m/rad", sig(k, 4)),
            (None, None, None) if d.rubber_table.is_some() => "given, rubber table over frequency".into(),
            (None, None, None) => "given".into(),
        };
        let from = match d.temperature {
            Some(t) => format!("{from}, at {} degC", sig(t, 4)),
            None => from,
        };
        let heat = match &d.heat {
            Some(h) => {
                let mut parts = Vec::new();
                if let Some(p) = h.power_allowed {
                    parts.push(format!("{} W allowed", sig(p, 4)));
                }
                if let Some((_, t_max, ha)) = h.temperature_model() {
                    parts.push(format!("h A {} W/K, max {} degC", sig(ha, 4), sig(t_max, 4)));
                }
                parts.join(", ")
            }
            None => "-".into(),
        };
        t.row([
            d.name.clone(),
            damper_kind(d).into(),
            model.inertias[d.at].name.clone(),
            sig(d.ring_inertia, 5),
            sig(d.damping, 5),
            sig(d.stiffness, 5),
            from,
            heat,
        ]);
    }
    format!("\n{}", t.render())
}

fn kind(law: &CouplingLaw) -> &'static str {
    match law {
        CouplingLaw::Backlash { .. } => "backlash",
        CouplingLaw::Progressive(_) => "progressive",
        CouplingLaw::Clutch { .. } => "clutch",
        CouplingLaw::Spring { .. } => "spring",
    }
}

/// The law in a few words, SI units.
fn law(law: &CouplingLaw) -> String {
    match law {
        CouplingLaw::Backlash { stiffness, backlash } => {
            format!("free play {} deg, contact {} N m/rad", sig(backlash.to_degrees(), 4), sig(*stiffness, 4))
        }
        CouplingLaw::Progressive(c) => format!(
            "table of {} points, {} .. {} rad",
            c.twist.len(),
            sig(c.twist[0], 4),
            sig(c.twist[c.twist.len() - 1], 4)
        ),
        CouplingLaw::Clutch { capacity, engagement, .. } => match engagement {
            Some((start, duration)) => {
                format!(
                    "capacity {} N m, engaging from {} s over {} s",
                    sig(*capacity, 4),
                    sig(*start, 4),
                    sig(*duration, 4)
                )
            }
            None => format!("capacity {} N m", sig(*capacity, 4)),
        },
        CouplingLaw::Spring { stiffness } => format!("{} N m/rad", sig(*stiffness, 4)),
    }
}
