//! Plausibility: values that are valid but far outside what real machines have, most often because a bare
//! number (always SI) was meant in another unit (`imep = 11` meant bar, `bore = 82` meant mm). Each becomes
//! a warning that names the field, the value as read with its unit, the plausible range, and the unit that
//! would put it inside the range. Warnings never stop a run; `holzer --strict` turns them into errors.

use std::ops::Range;

use toml::Spanned;

use super::engine::RawEngine;
use super::file::RawValue;
use super::Model;
use crate::error::Diagnostic;
use crate::units::{num, parse_quantity, Quantity};

/// A plausible range of one field, with the unit it is shown in.
struct Plausible {
    field: &'static str,
    quantity: Quantity,
    /// Lower and upper bound, SI.
    range: (f64, f64),
    /// The unit the message shows values in, and its size in SI.
    unit: (&'static str, f64),
    /// Units a bare number was likely meant in, tried in this order.
    likely: &'static [&'static str],
}

const BAR: f64 = 1e5;

/// The `[engine]` fields with a range: sizes from small-engine (20 mm bore) to marine two-stroke (1.2 m bore,
/// 3.5 m stroke); pressures of running engines.
const ENGINE: [Plausible; 8] = [
    Plausible {
        field: "bore",
        quantity: Quantity::Length,
        range: (0.02, 1.2),
        unit: ("mm", 1e-3),
        likely: &["mm", "cm"],
    },
    Plausible {
        field: "stroke",
        quantity: Quantity::Length,
        range: (0.02, 3.5),
        unit: ("mm", 1e-3),
        likely: &["mm", "cm"],
    },
    Plausible {
        field: "connecting_rod",
        quantity: Quantity::Length,
        range: (0.04, 9.0),
        unit: ("mm", 1e-3),
        likely: &["mm", "cm"],
    },
    Plausible {
        field: "imep",
        quantity: Quantity::Pressure,
        range: (1.0 * BAR, 40.0 * BAR),
        unit: ("bar", BAR),
        likely: &["bar", "MPa", "kPa"],
    },
    Plausible {
        field: "peak_pressure",
        quantity: Quantity::Pressure,
        range: (5.0 * BAR, 300.0 * BAR),
        unit: ("bar", BAR),
        likely: &["bar", "MPa", "kPa"],
    },
    Plausible {
        field: "intake_pressure",
        quantity: Quantity::Pressure,
        range: (0.2 * BAR, 10.0 * BAR),
        unit: ("bar", BAR),
        likely: &["bar", "MPa", "kPa"],
    },
    Plausible {
        field: "crankcase_pressure",
        quantity: Quantity::Pressure,
        range: (0.5 * BAR, 3.0 * BAR),
        unit: ("bar", BAR),
        likely: &["bar", "MPa", "kPa"],
    },
    Plausible {
        field: "rated_speed",
        quantity: Quantity::Speed,
        range: (10.0 * RPM, 25_000.0 * RPM),
        unit: ("rpm", RPM),
        likely: &["rpm"],
    },
];

const RPM: f64 = crate::units::RPM_TO_RAD_S;

/// The SI value of a raw value, if it reads.
fn si(raw: &RawValue, quantity: Quantity) -> Option<f64> {
    match raw {
        RawValue::Number(x) => Some(*x),
        RawValue::Text(t) => parse_quantity(t, quantity).ok(),
    }
    .filter(|x| x.is_finite())
}

/// A warning when `raw` lies outside `p`'s range; for a bare number, with the unit that would fit.
fn check(p: &Plausible, element: &str, raw: &Spanned<RawValue>) -> Option<Diagnostic> {
    let x = si(raw.get_ref(), p.quantity)?;
    let (lo, hi) = p.range;
    if (lo..=hi).contains(&x) {
        return None;
    }
    let (unit, size) = p.unit;
    let read = match raw.get_ref() {
        RawValue::Number(n) => format!("{} (a bare number is SI: {} {unit})", num(*n), num(x / size)),
        RawValue::Text(t) => format!("\"{t}\" ({} {unit})", num(x / size)),
    };
    let mut message = format!("{read} is outside the plausible range {} .. {} {unit}", num(lo / size), num(hi / size));
    if let RawValue::Number(n) = raw.get_ref() {
        let fits = p
            .likely
            .iter()
            .find(|u| parse_quantity(&format!("{n} {u}"), p.quantity).is_ok_and(|y| (lo..=hi).contains(&y)));
        if let Some(u) = fits {
            message.push_str(&format!("; did you mean \"{} {u}\"?", num(*n)));
        }
    }
    Some(Diagnostic::new(element, p.field, message).at(Some(raw.span())))
}

/// Warnings for the `[engine]` table as written.
pub(crate) fn engine(raw: &RawEngine) -> Vec<Diagnostic> {
    let el = super::engine::ELEMENT;
    let field = |name: &str| -> Option<&Spanned<RawValue>> {
        match name {
            "bore" => raw.bore.as_ref(),
            "stroke" => raw.stroke.as_ref(),
            "connecting_rod" => raw.connecting_rod.as_ref(),
            "imep" => raw.imep.as_ref(),
            "peak_pressure" => raw.peak_pressure.as_ref(),
            "intake_pressure" => raw.intake_pressure.as_ref(),
            "crankcase_pressure" => raw.crankcase_pressure.as_ref(),
            "rated_speed" => raw.rated_speed.as_ref(),
            _ => None,
        }
    };
    let mut out: Vec<Diagnostic> =
        ENGINE.iter().filter_map(|p| field(p.field).and_then(|raw| check(p, el, raw))).collect();
    if let Some(cr) = raw.compression_ratio.as_ref() {
        if let Some(x) = si(cr.get_ref(), Quantity::Dimensionless).filter(|x| !(4.0..=30.0).contains(x)) {
            out.push(
                Diagnostic::new(el, "compression_ratio", format!("{} is outside the plausible range 4 .. 30", num(x)))
                    .at(Some(cr.span())),
            );
        }
    }
    out.extend(masses(raw));
    out
}

/// Piston and rod masses against the size of the engine: 0.02 .. 3 times a steel cylinder of bore^3.
fn masses(raw: &RawEngine) -> Vec<Diagnostic> {
    // Against an implausible bore the masses say nothing new.
    let bore = raw.bore.as_ref().and_then(|b| si(b.get_ref(), Quantity::Length)).filter(|b| (0.02..=1.2).contains(b));
    let Some(bore) = bore else { return Vec::new() };
    let scale = 7800.0 * bore.powi(3);
    let (lo, hi) = (0.02 * scale, 3.0 * scale);
    let mut out = Vec::new();
    for (name, m) in [("reciprocating_mass", &raw.reciprocating_mass), ("rotating_mass", &raw.rotating_mass)] {
        let Some(m) = m.as_ref() else { continue };
        let Some(x) = si(m.get_ref(), Quantity::Mass) else { continue };
        if x == 0.0 || (lo..=hi).contains(&x) {
            continue;
        }
        let mut message = format!(
            "{} kg is outside the plausible range {} .. {} kg for a {} mm bore",
            num(x),
            num(lo),
            num(hi),
            num(bore * 1e3)
        );
        if matches!(m.get_ref(), RawValue::Number(_)) && (lo..=hi).contains(&(x * 1e-3)) {
            message.push_str(&format!("; did you mean \"{} g\"?", num(x)));
        }
        out.push(Diagnostic::new(super::engine::ELEMENT, name, message).at(Some(m.span())));
    }
    out
}

/// How far an inertia or a stiffness may lie from the geometric mean of the model's others before it is
/// suspicious: five orders of magnitude (real drivelines span about three: a damper ring to a flywheel).
const SPREAD: f64 = 1e5;

/// Warnings for inertias and shaft stiffnesses orders of magnitude off the others of the model.
pub(crate) fn spread(model: &Model) -> Vec<Diagnostic> {
    let mut out = Vec::new();
    let inertias: Vec<(String, f64, Option<Range<usize>>)> = model
        .inertias
        .iter()
        .filter(|i| i.inertia > 0.0)
        .map(|i| (format!("inertia '{}'", i.name), i.inertia, i.span.clone()))
        .collect();
    out.extend(outliers(&inertias, "inertia", "kg m^2"));
    let shafts: Vec<(String, f64, Option<Range<usize>>)> =
        model.shafts.iter().map(|s| (format!("shaft '{}'", s.name), s.stiffness, s.span.clone())).collect();
    out.extend(outliers(&shafts, "stiffness", "N m/rad"));
    out
}

/// The entries more than [`SPREAD`] from the geometric mean of the others (at least three values).
fn outliers(values: &[(String, f64, Option<Range<usize>>)], field: &str, unit: &str) -> Vec<Diagnostic> {
    if values.len() < 3 {
        return Vec::new();
    }
    let total: f64 = values.iter().map(|v| v.1.ln()).sum();
    let n = values.len() as f64;
    values
        .iter()
        .filter_map(|(el, x, span)| {
            let mean = ((total - x.ln()) / (n - 1.0)).exp();
            let ratio = x / mean;
            (!(1.0 / SPREAD..=SPREAD).contains(&ratio)).then(|| {
                Diagnostic::new(
                    el.clone(),
                    field,
                    format!(
                        "{} {unit} is {} times the geometric mean of the model's other values ({} {unit}): is its unit right?",
                        num(*x),
                        num(ratio),
                        num(mean)
                    ),
                )
                .at(span.clone())
            })
        })
        .collect()
}
