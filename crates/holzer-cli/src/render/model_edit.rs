//! The model file with changed parameter values, written as the user wrote it: comments, order, layout
//! and units kept (toml_edit), only the changed values replaced. A value written with a unit keeps its
//! unit (`"1.4e5 N m/rad"` becomes `"1.61e5 N m/rad"`); a stiffness given as a compliance is written as
//! the compliance, one from sections as their shear modulus (a named material becomes its shear modulus
//! and density, the calibrated ones).

use std::collections::HashSet;

use holzer::model::parameter::Parameter;
use holzer::Model;
use toml_edit::{DocumentMut, Item, Value};

/// `text` (a model file) with each parameter multiplied by its factor, and a comment line `note` on top;
/// `fitted` is the model with the new values (for a shaft of a named material: its shear modulus and
/// density).
///
/// # Errors
/// A message naming the parameter when the file does not write the value (a derived element such as a
/// crankshaft's chain).
pub fn scaled(text: &str, fitted: &Model, changes: &[(Parameter, f64)], note: &str) -> Result<String, String> {
    let mut doc: DocumentMut = text.parse().map_err(|e| format!("the model file does not parse again: {e}"))?;
    // Shafts whose material was replaced by the fitted modulus and density: written once, final values.
    let mut materials = HashSet::new();
    for (p, factor) in changes {
        if materials.contains(&p.element) && p.table == "shaft" {
            continue;
        }
        if scale_one(&mut doc, p, *factor, fitted)? {
            materials.insert(p.element.clone());
        }
    }
    let prefix = doc.decor().prefix().and_then(|r| r.as_str()).unwrap_or("").to_string();
    doc.decor_mut().set_prefix(format!("# {note}\n{prefix}"));
    Ok(doc.to_string())
}

/// Scales one value; true when a shaft's `material` was replaced by its fitted shear modulus and density.
fn scale_one(doc: &mut DocumentMut, p: &Parameter, factor: f64, fitted: &Model) -> Result<bool, String> {
    let table = if p.table == "damping" {
        doc.get_mut("damping").and_then(Item::as_table_like_mut)
    } else {
        doc.get_mut(&p.table)
            .and_then(Item::as_array_of_tables_mut)
            .and_then(|a| a.iter_mut().find(|t| t.get("name").and_then(Item::as_str) == Some(p.element.as_str())))
            .map(|t| t as &mut dyn toml_edit::TableLike)
    };
    let Some(table) = table else {
        return Err(format!(
            "{p}: the model file has no [[{}]] named '{}' (an element derived from another table, such as a \
             [crankshaft]'s chain, cannot be written back)",
            p.table, p.element
        ));
    };
    // The file's fields that hold the value, and whether they scale with the factor or its inverse.
    let candidates: &[(&str, bool)] = match (p.table.as_str(), p.field.as_str()) {
        ("shaft", "stiffness") => &[("stiffness", true), ("compliance", false), ("shear_modulus", true)],
        ("shaft", "inertia") => &[("inertia", true), ("density", true)],
        ("shaft", "loss_factor") => &[("loss_factor", true), ("dynamic_magnifier", false)],
        _ => &[],
    };
    let own = [(p.field.as_str(), true)];
    let candidates = if candidates.is_empty() { &own[..] } else { candidates };
    for &(field, direct) in candidates {
        if let Some(item) = table.get_mut(field) {
            let f = if direct { factor } else { 1.0 / factor };
            return scale_item(item, f).map(|()| false).map_err(|e| format!("{p}: field '{field}': {e}"));
        }
    }
    let geometry = fitted.shafts.iter().find(|s| s.name == p.element).and_then(|s| s.geometry.as_ref());
    if let (Some(g), true, "shaft") = (geometry, table.contains_key("material"), p.table.as_str()) {
        let decor = table.get("material").and_then(Item::as_value).map(|v| v.decor().clone());
        table.remove("material");
        let mut modulus = Value::from(format!("{} Pa", round(g.shear_modulus)));
        if let Some(d) = decor {
            *modulus.decor_mut() = d;
        }
        table.insert("shear_modulus", Item::Value(modulus));
        table.insert("density", Item::Value(Value::from(format!("{} kg/m^3", round(g.density)))));
        return Ok(true);
    }
    let names: Vec<&str> = candidates.iter().map(|c| c.0).collect();
    Err(format!(
        "{p}: the file gives it through none of {} (e.g. a shaft's material): write the value in the file to \
         calibrate it",
        names.join(", ")
    ))
}

/// Multiplies a number, or the number in front of a unit in a string, keeping the item's comments.
fn scale_item(item: &mut Item, factor: f64) -> Result<(), String> {
    let Some(v) = item.as_value_mut() else { return Err("not a value".into()) };
    let decor = v.decor().clone();
    let new: Value = match &*v {
        Value::Float(x) => Value::from(round(*x.value() * factor)),
        Value::Integer(x) => Value::from(round(*x.value() as f64 * factor)),
        Value::String(s) => {
            let s = s.value().trim();
            let end = s.find(|c: char| c.is_whitespace()).unwrap_or(s.len());
            let x: f64 = s[..end].parse().map_err(|_| format!("'{s}' does not start with a number"))?;
            Value::from(format!("{}{}", round(x * factor), &s[end..]))
        }
        _ => return Err("not a number or a quantity string".into()),
    };
    *v = new;
    *v.decor_mut() = decor;
    Ok(())
}

/// Ten significant digits: the fit's precision, without the noise of the last bits.
fn round(x: f64) -> f64 {
    format!("{x:.9e}").parse().unwrap_or(x)
}
