//! The model file with changed parameter values, written as the user wrote it: comments, order, layout
//! and units kept (toml_edit), only the changed values replaced. A value written with a unit keeps its
//! unit (`"1.4e5 N m/rad"` becomes `"1.61e5 N m/rad"`); a stiffness given as a compliance is written as
//! the compliance, one from sections as their shear modulus (a named material becomes its shear modulus
//! and density, the calibrated ones).

use std::collections::HashSet;
use std::path::{Component, Path, PathBuf};

use holzer::model::parameter::Parameter;
use holzer::Model;
use toml_edit::{DocumentMut, Item, Value};

/// `text` (a model file) with each parameter multiplied by its factor, and a comment line `note` on top;
/// `fitted` is the model with the new values (for a shaft of a named material: its shear modulus and
/// density). The files the model names (pressure curves, catalogues, bearing tables, load series) are named
/// from where the new file goes (`files`), so that it reads the same data there.
///
/// # Errors
/// A message naming the parameter when the file does not write the value (a derived element such as a
/// crankshaft's chain).
pub fn scaled(
    text: &str,
    fitted: &Model,
    changes: &[(Parameter, f64)],
    note: &str,
    files: &Relocation,
) -> Result<String, String> {
    let mut doc: DocumentMut = text.parse().map_err(|e| format!("the model file does not parse again: {e}"))?;
    files.rebase(&mut doc);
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

/// Where a model file was read from and where its edited copy goes: its relative file names are written
/// from the new folder (relative again where both folders resolve, absolute otherwise).
pub struct Relocation {
    from: Option<PathBuf>,
    to: Option<PathBuf>,
}

impl Relocation {
    /// From the model file `model` to the file `out`.
    pub fn new(model: &Path, out: &Path) -> Relocation {
        let folder = |p: &Path| {
            let parent = p.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
            parent.canonicalize().ok()
        };
        Relocation { from: folder(model), to: folder(out) }
    }

    /// Rewrites the file names of every table that names a file, keeping their comments.
    fn rebase(&self, doc: &mut DocumentMut) {
        if self.from.is_some() && self.from == self.to {
            return;
        }
        let name = |f: &str| self.moved(f);
        if let Some(engine) = doc.get_mut("engine").and_then(Item::as_table_like_mut) {
            if let Some(p) = engine.get_mut("pressure") {
                rename(p, &name);
                each_table(p, &mut |t| t.get_mut("file").into_iter().for_each(|f| rename(f, &name)));
            }
        }
        for (table, key) in [("coupling", "catalogue"), ("main_bearing", "table")] {
            if let Some(item) = doc.get_mut(table) {
                each_table(item, &mut |t| t.get_mut(key).into_iter().for_each(|f| rename(f, &name)));
            }
        }
        if let Some(loads) = doc.get_mut("simulation").and_then(Item::as_table_like_mut).and_then(|s| s.get_mut("load"))
        {
            each_table(loads, &mut |t| t.get_mut("file").into_iter().for_each(|f| rename(f, &name)));
        }
    }

    /// The name of file `f` (relative to the model's folder) from the new folder; None when it is absolute
    /// or cannot be resolved (left as written: reading the new file then names the missing file).
    fn moved(&self, f: &str) -> Option<String> {
        let path = Path::new(f);
        if path.is_absolute() {
            return None;
        }
        let target = self.from.as_ref()?.join(path).canonicalize().ok()?;
        let relative = self.to.as_ref().and_then(|to| relative_to(&target, to));
        Some(relative.unwrap_or(target).to_string_lossy().into_owned())
    }
}

/// `target` named from folder `base` (both canonical), None when they share no root.
fn relative_to(target: &Path, base: &Path) -> Option<PathBuf> {
    let (t, b): (Vec<Component>, Vec<Component>) = (target.components().collect(), base.components().collect());
    let common = t.iter().zip(&b).take_while(|(x, y)| x == y).count();
    if common == 0 {
        return None;
    }
    let mut out = PathBuf::new();
    (common..b.len()).for_each(|_| out.push(".."));
    t[common..].iter().for_each(|c| out.push(c));
    Some(out)
}

/// A string item replaced by `name` of it, keeping its decor.
fn rename(item: &mut Item, name: &dyn Fn(&str) -> Option<String>) {
    let Some(v) = item.as_value_mut() else { return };
    let Some(new) = v.as_str().and_then(name) else { return };
    let decor = v.decor().clone();
    *v = Value::from(new);
    *v.decor_mut() = decor;
}

/// Every table of an array of tables or of an array of inline tables.
fn each_table(item: &mut Item, f: &mut dyn FnMut(&mut dyn toml_edit::TableLike)) {
    if let Some(a) = item.as_array_of_tables_mut() {
        a.iter_mut().for_each(|t| f(t));
    } else if let Some(a) = item.as_array_mut() {
        a.iter_mut().filter_map(Value::as_inline_table_mut).for_each(|t| f(t));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_named_file_is_named_from_the_new_folder() {
        let root = std::env::temp_dir().join(format!("holzer-relocate-{}", std::process::id()));
        let (model, out) = (root.join("model"), root.join("out/deeper"));
        std::fs::create_dir_all(model.join("data")).unwrap();
        std::fs::create_dir_all(&out).unwrap();
        for f in ["p.csv", "c.toml", "b.json", "l.csv"] {
            std::fs::write(model.join("data").join(f), "").unwrap();
        }
        let text = r#"
[engine]
pressure = [{ file = "data/p.csv", speed = "1200 rpm" }]
[[coupling]]
catalogue = "data/c.toml" # the parts
[[main_bearing]]
table = "data/b.json"
[simulation]
[[simulation.load]]
file = "data/l.csv"
[[simulation.load]]
file = "/absolute/stays.csv"
"#;
        let mut doc: DocumentMut = text.parse().unwrap();
        Relocation::new(&model.join("m.toml"), &out.join("fitted.toml")).rebase(&mut doc);
        let moved = doc.to_string();
        for f in ["p.csv", "c.toml", "b.json", "l.csv"] {
            assert!(moved.contains(&format!("\"../../model/data/{f}\"")), "{f}: {moved}");
        }
        assert!(moved.contains("\"/absolute/stays.csv\"") && moved.contains("# the parts"), "{moved}");
        // Beside the original nothing changes; a pressure given as one file name moves too.
        let mut same: DocumentMut = text.parse().unwrap();
        Relocation::new(&model.join("m.toml"), &model.join("fitted.toml")).rebase(&mut same);
        assert_eq!(same.to_string(), text);
        let mut one: DocumentMut = "[engine]\npressure = \"data/p.csv\"\n".parse().unwrap();
        Relocation::new(&model.join("m.toml"), &out.join("fitted.toml")).rebase(&mut one);
        assert!(one.to_string().contains("\"../../model/data/p.csv\""), "{one}");
        std::fs::remove_dir_all(&root).unwrap();
    }
}
