//! A parts catalogue of flexible couplings: a TOML file of `[[part]]` tables, each a `name` and the data
//! keys of a `type = "flexible"` coupling (`dynamic_stiffness`, `relative_damping`, their `_warm` values,
//! `nominal_torque`, `max_torque`, `vibratory_torque`, `power_loss_allowed`, `power_loss_ambient`,
//! `max_speed`, `warm_stiffer`, the tables over frequency, temperature and load torque, `max_temperature`),
//! plus an optional `maker` and `note`. A model names it with
//! `catalogue = "couplings.toml"` (relative to the model file) and `part = "..."`; a data key written in the
//! model as well overrides the part's (a measured stiffness, say). `examples/data/couplings.toml` is one.

use std::ops::Range;

use serde::Deserialize;
use toml::Spanned;

use super::file::RawValue;
use super::flexible_input::{Data, DataKeys, RawMaxTorque};
use super::validate::Validator;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCatalogue {
    #[serde(default)]
    part: Vec<Spanned<RawPart>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPart {
    name: Option<Spanned<String>>,
    #[allow(dead_code)]
    maker: Option<String>,
    #[allow(dead_code)]
    note: Option<String>,
    dynamic_stiffness: Option<Spanned<RawValue>>,
    dynamic_stiffness_warm: Option<Spanned<RawValue>>,
    relative_damping: Option<Spanned<RawValue>>,
    relative_damping_warm: Option<Spanned<RawValue>>,
    nominal_torque: Option<Spanned<RawValue>>,
    max_torque: Option<Spanned<RawMaxTorque>>,
    vibratory_torque: Option<Spanned<RawValue>>,
    max_torque_range: Option<Spanned<RawValue>>,
    power_loss_allowed: Option<Spanned<RawValue>>,
    power_loss_ambient: Option<Spanned<RawValue>>,
    max_speed: Option<Spanned<RawValue>>,
    warm_stiffer: Option<Spanned<bool>>,
    frequencies: Option<Spanned<Vec<Spanned<RawValue>>>>,
    stiffness_factors: Option<Spanned<Vec<Spanned<RawValue>>>>,
    damping_factors: Option<Spanned<Vec<Spanned<RawValue>>>>,
    temperatures: Option<Spanned<Vec<Spanned<RawValue>>>>,
    stiffness_temperature_factors: Option<Spanned<Vec<Spanned<RawValue>>>>,
    damping_temperature_factors: Option<Spanned<Vec<Spanned<RawValue>>>>,
    load_torques: Option<Spanned<Vec<Spanned<RawValue>>>>,
    stiffness_load_factors: Option<Spanned<Vec<Spanned<RawValue>>>>,
    damping_load_factors: Option<Spanned<Vec<Spanned<RawValue>>>>,
    max_temperature: Option<Spanned<RawValue>>,
}

/// The data of part `name` in catalogue `file` (read with `load`), or `None` with the problem reported on
/// the model's `part` key (`at`): the file unreadable, not a catalogue, the part missing (with the nearest
/// names) or one of its values wrong (with the catalogue's line).
pub(crate) fn part(
    v: &mut Validator,
    file: &str,
    name: &str,
    load: &dyn Fn(&str) -> Result<String, String>,
    el: &str,
    at: Option<Range<usize>>,
) -> Option<Data> {
    let text = match load(file) {
        Ok(t) => t,
        Err(e) => {
            v.push(el, "catalogue", format!("cannot read '{file}': {e}"), at);
            return None;
        }
    };
    let raw: RawCatalogue = match toml::from_str(&text) {
        Ok(r) => r,
        Err(e) => {
            let line = e.span().map(|s| crate::error::locate(&text, s.start).line);
            let msg = super::suggest::toml_message(e.message());
            let place = line.map_or(String::new(), |l| format!(" line {l}"));
            v.push(el, "catalogue", format!("'{file}'{place}: {msg}"), at);
            return None;
        }
    };
    let named: Vec<(&str, &Spanned<RawPart>)> =
        raw.part.iter().filter_map(|p| p.get_ref().name.as_ref().map(|n| (n.get_ref().as_str(), p))).collect();
    if let Some(p) = raw.part.iter().find(|p| p.get_ref().name.is_none()) {
        let line = crate::error::locate(&text, p.span().start).line;
        v.push(el, "catalogue", format!("'{file}' line {line}: a [[part]] without a `name`"), at);
        return None;
    }
    for (k, (n, p)) in named.iter().enumerate() {
        if named[..k].iter().any(|(m, _)| m == n) {
            let line = crate::error::locate(&text, p.span().start).line;
            v.push(el, "catalogue", format!("'{file}' line {line}: part '{n}' is listed twice"), at);
            return None;
        }
    }
    let Some((_, p)) = named.iter().find(|(n, _)| *n == name) else {
        v.push(el, "part", unknown(file, name, named.iter().map(|(n, _)| *n)), at);
        return None;
    };
    let r = p.get_ref();
    let keys = DataKeys {
        dynamic_stiffness: &r.dynamic_stiffness,
        dynamic_stiffness_warm: &r.dynamic_stiffness_warm,
        relative_damping: &r.relative_damping,
        relative_damping_warm: &r.relative_damping_warm,
        nominal_torque: &r.nominal_torque,
        max_torque: &r.max_torque,
        vibratory_torque: &r.vibratory_torque,
        max_torque_range: &r.max_torque_range,
        power_loss_allowed: &r.power_loss_allowed,
        power_loss_ambient: &r.power_loss_ambient,
        max_speed: &r.max_speed,
        warm_stiffer: &r.warm_stiffer,
        frequencies: &r.frequencies,
        stiffness_factors: &r.stiffness_factors,
        damping_factors: &r.damping_factors,
        temperatures: &r.temperatures,
        stiffness_temperature_factors: &r.stiffness_temperature_factors,
        damping_temperature_factors: &r.damping_temperature_factors,
        load_torques: &r.load_torques,
        stiffness_load_factors: &r.stiffness_load_factors,
        damping_load_factors: &r.damping_load_factors,
        max_temperature: &r.max_temperature,
    };
    // The part's values are checked in the catalogue's own text, then reported on the model's `part` key
    // with the catalogue's line (the model's spans cannot point into another file).
    let mut own = Validator::new(&text);
    let data = super::flexible_input::read(&mut own, &keys, &format!("part '{name}'"));
    let problems = own.into_diagnostics();
    if problems.is_empty() {
        return Some(data);
    }
    for d in problems {
        let line =
            d.span.as_ref().map_or(String::new(), |s| format!(" line {}", crate::error::locate(&text, s.start).line));
        v.push(el, "part", format!("'{file}'{line}, part '{name}', {}: {}", d.field, d.message), at.clone());
    }
    None
}

/// "no part 'X' in 'file'; nearest: A, B, C" (up to three by edit distance).
fn unknown<'a>(file: &str, name: &str, names: impl Iterator<Item = &'a str>) -> String {
    let mut by: Vec<(usize, &str)> = names.map(|n| (super::suggest::edit_distance(name, n), n)).collect();
    if by.is_empty() {
        return format!("no part '{name}': '{file}' lists no [[part]]");
    }
    by.sort();
    let near: Vec<String> = by.iter().take(3).map(|(_, n)| format!("'{n}'")).collect();
    format!("no part '{name}' in '{file}' ({} parts); nearest: {}", by.len(), near.join(", "))
}
