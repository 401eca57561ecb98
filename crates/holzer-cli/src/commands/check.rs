//! `holzer check MODEL`: validates the model and shows what was assembled from it.

use holzer::model::{CouplingLaw, End};

use crate::render::table::{sig, Table};
use crate::{load, CheckArgs, Failure, Format};

/// Runs the command.
pub fn run(a: &CheckArgs) -> Result<(), Failure> {
    let study = load::study(&a.model)?;
    let (model, system) = (study.model(), study.system());
    let rigid = system.topology.grounded.iter().filter(|g| !**g).count();
    if a.model.format == Format::Csv {
        return Err(Failure::Input("error: check prints a table or JSON (--format table|json)".into()));
    }
    if a.model.format == Format::Json {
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
                serde_json::json!({"name": c.name, "type": kind(&c.law),
                "between": [model.end_name(c.ends[0]), model.end_name(c.ends[1])],
                "linear_stiffness": c.linear_stiffness(), "linear_damping": c.linear_damping(), "law": law(&c.law)})
            })
            .collect();
        let doc = serde_json::json!({"valid": true, "dofs": system.dofs(), "rigid_body_modes": rigid,
            "reference": system.nodes[system.reference].name, "nodes": nodes, "shafts": shafts,
            "couplings": couplings});
        crate::outln!("{}", serde_json::to_string_pretty(&doc).map_err(|e| Failure::Run(e.to_string()))?);
        return Ok(());
    }
    crate::out!("{}", super::modes::header(&model, &system, &a.model.model));
    crate::outln!("valid; {rigid} rigid-body mode(s)\n");
    let mut t = Table::new(["node", "inertia [kg m^2]", "speed ratio", "dof"]);
    for &i in &system.display_order {
        let n = &system.nodes[i];
        t.row([n.name.clone(), sig(n.inertia, 5), sig(n.ratio, 6), n.dof.to_string()]);
    }
    crate::out!("{}", t.render());
    crate::outln!();
    let mut t = Table::new(["shaft", "between", "stiffness [N m/rad]", "own inertia [kg m^2]", "segments"]);
    for s in &model.shafts {
        let between = format!("{} - {}", model.end_name(s.ends[0]), model.end_name(s.ends[1]));
        t.row([s.name.clone(), between, sig(s.stiffness, 5), sig(s.own_inertia, 4), s.segments.to_string()]);
    }
    crate::out!("{}", t.render());
    if !model.couplings.is_empty() {
        crate::outln!();
        let mut t = Table::new(["coupling", "type", "between", "linearised [N m/rad]", "law"]);
        for c in &model.couplings {
            let between = format!("{} - {}", model.end_name(c.ends[0]), model.end_name(c.ends[1]));
            t.row([c.name.clone(), kind(&c.law).into(), between, sig(c.linear_stiffness(), 5), law(&c.law)]);
        }
        crate::out!("{}", t.render());
    }
    if !model.gears.is_empty() {
        crate::outln!();
        let mut t = Table::new(["gear", "between", "ratio"]);
        for g in &model.gears {
            let between =
                format!("{} - {}", model.end_name(End::Node(g.ends[0])), model.end_name(End::Node(g.ends[1])));
            t.row([g.name.clone(), between, g.ratio.to_string()]);
        }
        crate::out!("{}", t.render());
    }
    Ok(())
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
