//! The crankshaft joins the model: its equivalent chain's nodes and shafts among the model's, the front
//! and rear bodies' `mass` and `tilt_inertia` read from their `[[inertia]]` tables.

use std::collections::HashMap;

use toml::Spanned;

use crate::error::Diagnostic;
use crate::model::file::{RawInertia, RawValue};
use crate::model::validate::{span, RawModel, Rule, UserMaterials, Validator};
use crate::model::{End, Inertia, Shaft};
use crate::units::{parse_quantity, Quantity};

/// Reads `[crankshaft]`, forms its equivalent chain, and adds the chain's nodes to `inertias`; returns the
/// crankshaft and the chain's shafts.
pub(in crate::model) fn crank_and_chain(
    v: &mut Validator,
    raw: &RawModel,
    c: &Spanned<super::RawCrankshaft>,
    inertias: &mut Vec<Inertia>,
    materials: &UserMaterials,
) -> Option<(super::Crankshaft, Vec<Shaft>)> {
    let bodies = bodies(v, &raw.inertia);
    let engine = raw.engine.as_ref().map(|e| e.get_ref());
    let stroke = engine.and_then(|e| e.stroke.as_ref()).and_then(|s| match s.get_ref() {
        RawValue::Number(x) => Some(*x),
        RawValue::Text(t) => parse_quantity(t, Quantity::Length).ok(),
    });
    let cylinders = engine.and_then(|e| e.cylinders.as_ref()).map(|c| {
        let mut names: Vec<&str> = c.get_ref().iter().map(|n| n.get_ref().as_str()).collect();
        names.sort_unstable();
        names.dedup();
        names.len()
    });
    let crank = {
        let names: HashMap<&str, usize> = inertias.iter().enumerate().map(|(i, n)| (n.name.as_str(), i)).collect();
        super::crankshaft(v, c, &names, &bodies, materials, stroke, cylinders)?
    };
    let chain = match crank.equivalent_chain() {
        Ok(chain) => chain,
        Err(e) => {
            v.push("[crankshaft]", "", format!("the crankshaft's frame gives no torsional chain: {e:?}"), span(c));
            return None;
        }
    };
    let front = inertias[crank.front].name.clone();
    let rear = inertias[crank.rear].name.clone();
    let points = crank.point_names(&front, &rear);
    let first_new = inertias.len();
    let mut index = vec![crank.front];
    for (p, name) in points.iter().enumerate().skip(1).take(points.len() - 2) {
        if inertias.iter().any(|i| &i.name == name) {
            v.push(
                "[crankshaft]",
                "name",
                format!("'{name}' is a node of the crankshaft and also an [[inertia]]; rename one"),
                span(c),
            );
            return None;
        }
        index.push(inertias.len());
        inertias.push(Inertia { name: name.clone(), inertia: chain.inertias[p], damping: 0.0, span: span(c) });
    }
    index.push(crank.rear);
    debug_assert_eq!(index.len(), points.len());
    let _ = first_new;
    let shafts = crank
        .segment_names()
        .into_iter()
        .enumerate()
        .map(|(s, name)| Shaft {
            name,
            ends: [End::Node(index[s]), End::Node(index[s + 1])],
            stiffness: chain.stiffness[s],
            damping: 0.0,
            own_inertia: 0.0,
            geometry: None,
            segments: 1,
            loss_factor: crank.loss_factor,
            span: span(c),
        })
        .collect();
    Some((crank, shafts))
}

/// The `mass` and `tilt_inertia` of each inertia that gives them.
fn bodies(v: &mut Validator, raw: &[Spanned<RawInertia>]) -> HashMap<String, super::Attachment> {
    let mut out = HashMap::new();
    for r in raw {
        let ri = r.get_ref();
        let Some(name) = &ri.name else { continue };
        if ri.mass.is_none() && ri.tilt_inertia.is_none() {
            continue;
        }
        let el = format!("inertia '{}'", name.get_ref());
        let mass = v.optional(&ri.mass, Quantity::Mass, Rule::NonNegative, &el, "mass").unwrap_or(0.0);
        let tilt =
            v.optional(&ri.tilt_inertia, Quantity::Inertia, Rule::NonNegative, &el, "tilt_inertia").unwrap_or(0.0);
        out.insert(name.get_ref().clone(), super::Attachment { mass, tilt_inertia: tilt });
    }
    out
}

/// Warnings for `mass` / `tilt_inertia` on an inertia that is not a crankshaft's front or rear: they are
/// read nowhere else.
pub(in crate::model) fn unused_bodies(
    raw: &RawModel,
    crank: Option<&super::Crankshaft>,
    inertias: &[Inertia],
) -> Vec<Diagnostic> {
    let ends: Vec<&str> =
        crank.map(|c| vec![inertias[c.front].name.as_str(), inertias[c.rear].name.as_str()]).unwrap_or_default();
    let mut out = Vec::new();
    for r in &raw.inertia {
        let ri = r.get_ref();
        let Some(name) = &ri.name else { continue };
        if ends.contains(&name.get_ref().as_str()) {
            continue;
        }
        for (field, value) in [("mass", &ri.mass), ("tilt_inertia", &ri.tilt_inertia)] {
            if let Some(x) = value {
                let msg = "used only by a [crankshaft]'s front or rear (the torsional model needs only `inertia`); ignored here";
                out.push(Diagnostic::new(format!("inertia '{}'", name.get_ref()), field, msg).at(span(x)));
            }
        }
    }
    out
}
