//! `[[main_bearing]]`: a hydrodynamic main bearing of the engine's crankshaft (the journal between two
//! throws, or at an end), read into [`MainBearing`] in SI units.

use serde::Deserialize;
use toml::Spanned;

use super::file::RawValue;
use super::validate::{span, Rule, Validator};
use crate::error::Diagnostic;
use crate::units::Quantity;

/// `[[main_bearing]]` as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawMainBearing {
    pub name: Option<Spanned<String>>,
    pub journal: Option<Spanned<i64>>,
    pub diameter: Option<Spanned<RawValue>>,
    pub length: Option<Spanned<RawValue>>,
    pub clearance: Option<Spanned<RawValue>>,
    pub diametral_clearance: Option<Spanned<RawValue>>,
    pub viscosity: Option<Spanned<RawValue>>,
    pub oil_temperatures: Option<Spanned<Vec<Spanned<RawValue>>>>,
    pub oil_viscosities: Option<Spanned<Vec<Spanned<RawValue>>>>,
    pub temperature: Option<Spanned<RawValue>>,
    pub model: Option<Spanned<String>>,
    pub table: Option<Spanned<String>>,
}

/// The film's viscosity, Pa s: `viscosity`, or Vogel's law through `oil_temperatures` and
/// `oil_viscosities` (three each) at the film's `temperature`.
fn viscosity(v: &mut Validator, r: &RawMainBearing, el: &str, at: Option<std::ops::Range<usize>>) -> Option<f64> {
    let oil = [r.oil_temperatures.as_ref().map(|x| x.span()), r.oil_viscosities.as_ref().map(|x| x.span())];
    let temperature = r.temperature.as_ref().map(|x| x.span());
    match (&r.viscosity, oil, temperature) {
        (Some(x), [None, None], None) => v.quantity(x, Quantity::Viscosity, Rule::Positive, el, "viscosity"),
        (None, [Some(_), Some(_)], Some(_)) => {
            let (Some(ts), Some(es)) = (&r.oil_temperatures, &r.oil_viscosities) else { return None };
            let list = |v: &mut Validator, l: &Spanned<Vec<Spanned<RawValue>>>, q, rule, field| -> Option<Vec<f64>> {
                let vals: Vec<Option<f64>> = l.get_ref().iter().map(|x| v.quantity(x, q, rule, el, field)).collect();
                vals.into_iter().collect()
            };
            let t = list(v, ts, Quantity::Temperature, Rule::Any, "oil_temperatures")?;
            let e = list(v, es, Quantity::Viscosity, Rule::Positive, "oil_viscosities")?;
            let film = v.optional(&r.temperature, Quantity::Temperature, Rule::Any, el, "temperature")?;
            let ([t1, t2, t3], [e1, e2, e3]) = (t.as_slice(), e.as_slice()) else {
                v.push(el, "oil_viscosities", "Vogel's law needs three temperatures and three viscosities", span(es));
                return None;
            };
            let law = match super::oil::Vogel::through([(*t1, *e1), (*t2, *e2), (*t3, *e3)]) {
                Ok(l) => l,
                Err(m) => {
                    v.push(el, "oil_viscosities", m, span(es));
                    return None;
                }
            };
            let mu = law.at(film);
            if mu.is_none() {
                v.push(
                    el,
                    "temperature",
                    format!("{film} degC lies below where the oil's Vogel law holds"),
                    r.temperature.as_ref().and_then(span),
                );
            }
            mu
        }
        (Some(x), _, _) => {
            v.push(el, "viscosity", "give `viscosity` or the oil's `oil_temperatures`, `oil_viscosities` and the film's `temperature`, not both", span(x));
            None
        }
        (None, [None, None], None) => {
            v.push(el, "viscosity", "missing; expected the oil's viscosity in Pa s (\"10 mPa s\"), or `oil_temperatures`, `oil_viscosities` (three each) and the film's `temperature`", at);
            None
        }
        _ => {
            v.push(
                el,
                "oil_temperatures",
                "Vogel's law needs `oil_temperatures`, `oil_viscosities` (three each) and the film's `temperature`",
                at,
            );
            None
        }
    }
}

/// How the oil film's force is computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum BearingModel {
    /// The short (Ocvirk) bearing with half-Sommerfeld cavitation, exact for arbitrary journal motion.
    Short,
    /// Finite length: Butenschoen's closed-form fits of rotation and squeeze (valid for L/D 1/8 .. 1),
    /// with Booker's quasi-static orbit.
    Mobility,
    /// Finite length: the FD Reynolds solution tabulated over eccentricity and squeeze direction
    /// (`holzer bearing-table`), interpolated; any L/D.
    Table,
}

impl BearingModel {
    /// The name as the model file writes it.
    pub fn name(self) -> &'static str {
        match self {
            BearingModel::Short => "short",
            BearingModel::Mobility => "mobility",
            BearingModel::Table => "table",
        }
    }
}

/// A main bearing, SI units.
#[derive(Clone, Debug, PartialEq)]
pub struct MainBearing {
    /// Unique among the main bearings; default `mb<journal>`.
    pub name: String,
    /// The main journal it carries, from 0 (journal 1 in the file: in front of the first throw); an engine
    /// with n throws has n + 1.
    pub journal: usize,
    /// Journal diameter D, m.
    pub diameter: f64,
    /// Bearing length L (axial), m.
    pub length: f64,
    /// Radial clearance C = (D_bore - D) / 2, m.
    pub clearance: f64,
    /// Dynamic viscosity of the oil at the film's effective temperature, Pa s.
    pub viscosity: f64,
    /// The film model.
    pub model: BearingModel,
    /// For the table model: a table file written by `holzer bearing-table` (its path as written, and its
    /// text, read when the model is loaded); without one the analysis builds the table.
    pub table: Option<(String, String)>,
    /// Where it is written in the model file.
    pub span: Option<std::ops::Range<usize>>,
}

/// L/D above which the short-bearing theory over-predicts the load capacity by more than ~20 % at
/// moderate eccentricity (Butenschoen's exact tables: ratio 1.20 at eps 0.5, L/D 0.5).
pub const SHORT_BEARING_MAX_L_OVER_D: f64 = 0.5;

/// The L/D range of Butenschoen's fits (the mobility model).
pub const MOBILITY_L_OVER_D: (f64, f64) = (0.125, 1.0);

/// Reads the main bearings; `journals` is the engine's number of main journals (throws + 1), `None` without
/// an engine; `load` reads a file named relative to the model. Value rules go to `v`, the short-bearing
/// validity warning to `warnings`.
pub(super) fn main_bearings(
    v: &mut Validator,
    raw: &[Spanned<RawMainBearing>],
    journals: Option<usize>,
    load: &dyn Fn(&str) -> Result<String, String>,
    warnings: &mut Vec<Diagnostic>,
) -> Vec<MainBearing> {
    let mut out: Vec<MainBearing> = Vec::new();
    for (k, b) in raw.iter().enumerate() {
        let r = b.get_ref();
        let el = match &r.name {
            Some(n) => format!("main_bearing '{}'", n.get_ref()),
            None => format!("main_bearing #{}", k + 1),
        };
        let at = span(b);
        let journal = match (&r.journal, journals) {
            (None, _) => {
                v.push(&el, "journal", "missing; expected the main journal it carries, 1 .. throws + 1", at.clone());
                None
            }
            (Some(_), None) => {
                v.push(
                    &el,
                    "journal",
                    "a main bearing needs an [engine]: its journals lie between the throws",
                    at.clone(),
                );
                None
            }
            (Some(j), Some(n)) => {
                let i = *j.get_ref();
                if i >= 1 && (i as usize) <= n {
                    Some(i as usize - 1)
                } else {
                    v.push(
                        &el,
                        "journal",
                        format!("must be 1 .. {n} (the engine has {} throws), got {i}", n - 1),
                        span(j),
                    );
                    None
                }
            }
        };
        let diameter = v.required(&r.diameter, Quantity::Length, Rule::Positive, &el, "diameter", at.clone());
        let length = v.required(&r.length, Quantity::Length, Rule::Positive, &el, "length", at.clone());
        let clearance = match (&r.clearance, &r.diametral_clearance) {
            (Some(_), Some(d)) => {
                v.push(
                    &el,
                    "diametral_clearance",
                    "give `clearance` (radial) or `diametral_clearance`, not both",
                    span(d),
                );
                None
            }
            (Some(c), None) => v.quantity(c, Quantity::Length, Rule::Positive, &el, "clearance"),
            (None, Some(d)) => {
                v.quantity(d, Quantity::Length, Rule::Positive, &el, "diametral_clearance").map(|s| s / 2.0)
            }
            (None, None) => {
                v.push(
                    &el,
                    "clearance",
                    "missing; give `clearance` (radial, m) or `diametral_clearance` (m)",
                    at.clone(),
                );
                None
            }
        };
        if let (Some(c), Some(d)) = (clearance, diameter) {
            if c >= d / 2.0 {
                let (field, given) = match (&r.clearance, &r.diametral_clearance) {
                    (Some(c), _) => ("clearance", span(c)),
                    (None, d) => ("diametral_clearance", d.as_ref().and_then(span_of)),
                };
                let msg = format!("the radial clearance {c} m must be smaller than the journal radius {} m", d / 2.0);
                v.push(&el, field, msg, given);
            }
        }
        let viscosity = viscosity(v, r, &el, at.clone());
        let model = match r.model.as_ref().map(|m| (m.get_ref().as_str(), span(m))) {
            None | Some(("short", _)) => Some(BearingModel::Short),
            Some(("mobility", _)) => Some(BearingModel::Mobility),
            Some(("table", _)) => Some(BearingModel::Table),
            Some((other, sp)) => {
                v.push(
                    &el,
                    "model",
                    format!("unknown model '{other}'; expected \"short\", \"mobility\" or \"table\""),
                    sp,
                );
                None
            }
        };
        let table = match (&r.table, model) {
            (None, _) => None,
            (Some(t), Some(BearingModel::Table)) => match load(t.get_ref()) {
                Ok(text) => match (table_l_over_d(&text), length.zip(diameter)) {
                    (Err(e), _) => {
                        v.push(&el, "table", format!("'{}' is not an impedance table: {e}", t.get_ref()), span(t));
                        None
                    }
                    (Ok(ld), Some((l, d))) if (ld / (l / d) - 1.0).abs() > 1e-6 => {
                        let msg = format!(
                            "'{}' is for L/D = {ld}, the bearing has L/D = {}: write its own with `holzer \
                             bearing-table`",
                            t.get_ref(),
                            l / d
                        );
                        v.push(&el, "table", msg, span(t));
                        None
                    }
                    _ => Some((t.get_ref().clone(), text)),
                },
                Err(e) => {
                    v.push(&el, "table", format!("cannot read '{}': {e}", t.get_ref()), span(t));
                    None
                }
            },
            (Some(t), _) => {
                v.push(&el, "table", "a table file is used by model = \"table\" only", span(t));
                None
            }
        };
        if let (Some(l), Some(d), Some(BearingModel::Mobility)) = (length, diameter, model) {
            if !(MOBILITY_L_OVER_D.0..=MOBILITY_L_OVER_D.1).contains(&(l / d)) {
                warnings.push(
                    Diagnostic::new(
                        &el,
                        "length",
                        format!(
                            "L/D = {:.3} is outside {} .. {}, where Butenschoen's fits of the mobility model hold",
                            l / d,
                            MOBILITY_L_OVER_D.0,
                            MOBILITY_L_OVER_D.1
                        ),
                    )
                    .at(span(r.length.as_ref().expect("length read"))),
                );
            }
        }
        if let (Some(l), Some(d), Some(BearingModel::Short)) = (length, diameter, model) {
            if l / d > SHORT_BEARING_MAX_L_OVER_D {
                warnings.push(
                    Diagnostic::new(
                        &el,
                        "length",
                        format!(
                            "L/D = {:.2} is above {SHORT_BEARING_MAX_L_OVER_D}, where the short-bearing theory \
                             over-predicts the load capacity (by 1.4x at eps 0.5, 2.4x at 0.9 for L/D = 1), so \
                             the eccentricities come out too small",
                            l / d
                        ),
                    )
                    .at(span(r.length.as_ref().expect("length read"))),
                );
            }
        }
        let name = r.name.as_ref().map(|n| n.get_ref().clone());
        if let (Some(journal), Some(diameter), Some(length), Some(clearance), Some(viscosity), Some(model)) =
            (journal, diameter, length, clearance, viscosity, model)
        {
            let name = name.unwrap_or_else(|| format!("mb{}", journal + 1));
            if out.iter().any(|b| b.name == name) {
                v.push(&el, "name", format!("'{name}' is used by another main bearing"), at.clone());
                continue;
            }
            out.push(MainBearing { name, journal, diameter, length, clearance, viscosity, model, table, span: at });
        }
    }
    out
}

/// The L/D an impedance table file (JSON, `holzer bearing-table`) was built for.
fn table_l_over_d(text: &str) -> Result<f64, String> {
    let doc: serde_json::Value = serde_json::from_str(text).map_err(|e| e.to_string())?;
    doc.get("l_over_d").and_then(|x| x.as_f64()).filter(|x| *x > 0.0).ok_or_else(|| "no positive l_over_d".into())
}

fn span_of(v: &Spanned<RawValue>) -> Option<std::ops::Range<usize>> {
    span(v)
}
