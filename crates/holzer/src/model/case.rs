//! Operating cases (`[[case]]`): the model as built, but with its flexible couplings warm or nominal and
//! off their catalogue values by a tolerance, dampers seized or removed, a cylinder misfiring. A case
//! changes a copy of the model ([`OperatingCase::apply`]); `holzer forced --cases` runs several and reports
//! the worst of every check.

use toml::Spanned;

use super::file::RawValue;
use super::flexible::Condition;
use super::validate::{name_ok, span, Rule, Validator};
use super::{CouplingLaw, Model};
use crate::units::Quantity;

/// One operating case: what it changes in the model.
#[derive(Clone, Debug, PartialEq)]
pub struct OperatingCase {
    /// Its name, unique among the cases.
    pub name: String,
    /// The values every flexible coupling uses; `None`: as in the model.
    pub temperature: Option<Condition>,
    /// Factor on every flexible coupling's dynamic stiffness (1: as catalogued).
    pub stiffness_factor: f64,
    /// Factor on every flexible coupling's relative damping psi (1: as catalogued).
    pub damping_factor: f64,
    /// Dampers whose ring is locked to the hub (its inertia joins the hub's, no damping).
    pub seized: Vec<String>,
    /// Dampers taken off (ring and coupling gone; the hub stays).
    pub removed: Vec<String>,
    /// Cylinder (from 1) that misfires.
    pub misfire: Option<usize>,
}

impl OperatingCase {
    /// The model as it is: the case every other is compared with.
    pub fn as_modelled() -> OperatingCase {
        OperatingCase {
            name: "as modelled".into(),
            temperature: None,
            stiffness_factor: 1.0,
            damping_factor: 1.0,
            seized: Vec::new(),
            removed: Vec::new(),
            misfire: None,
        }
    }

    /// `model` changed by this case (misfire aside: it is an option of the excitation).
    ///
    /// # Errors
    /// A message when a named damper is not in the model, or warm values are asked of a coupling whose
    /// catalogue gives none.
    pub fn apply(&self, model: &Model) -> Result<Model, String> {
        let mut m = model.clone();
        for c in m.couplings.iter_mut() {
            let Some(r) = &c.rating else { continue };
            let condition = self.temperature.unwrap_or(r.condition);
            let r = r.under(condition, self.stiffness_factor, self.damping_factor).ok_or_else(|| {
                let lacks = match condition {
                    Condition::Temperature(_) => "no temperature table",
                    _ => "no warm values",
                };
                format!("case '{}': coupling '{}' has {lacks}", self.name, c.name)
            })?;
            c.law = CouplingLaw::Spring { stiffness: r.dynamic_stiffness };
            c.loss_factor = r.loss_factor();
            c.rating = Some(r);
        }
        for name in self.seized.iter().chain(&self.removed) {
            if !m.dampers.iter().any(|d| &d.name == name) {
                return Err(format!("case '{}': no damper '{name}'", self.name));
            }
        }
        for d in m.dampers.iter().filter(|d| self.seized.contains(&d.name)) {
            m.inertias[d.at].inertia += d.ring_inertia;
        }
        m.dampers.retain(|d| !self.seized.contains(&d.name) && !self.removed.contains(&d.name));
        Ok(m)
    }
}

/// `[[case]]` as written.
#[derive(Debug, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawCase {
    pub name: Option<Spanned<String>>,
    pub temperature: Option<Spanned<RawValue>>,
    pub stiffness_factor: Option<Spanned<RawValue>>,
    pub damping_factor: Option<Spanned<RawValue>>,
    #[serde(default)]
    pub seized: Vec<Spanned<String>>,
    #[serde(default)]
    pub removed: Vec<Spanned<String>>,
    pub misfire: Option<Spanned<i64>>,
}

/// Reads the `[[case]]` tables; `dampers` and `cylinders` are what their names and numbers may refer to.
pub(super) fn cases(
    v: &mut Validator,
    raw: &[Spanned<RawCase>],
    dampers: &[String],
    cylinders: usize,
) -> Vec<OperatingCase> {
    let mut out: Vec<OperatingCase> = Vec::new();
    for (k, c) in raw.iter().enumerate() {
        let r = c.get_ref();
        let Some(name) = &r.name else {
            v.push(&format!("case #{}", k + 1), "name", "missing; every case needs a name", span(c));
            continue;
        };
        let el = format!("case '{}'", name.get_ref());
        name_ok(v, name, &el);
        if out.iter().any(|o| &o.name == name.get_ref()) || name.get_ref() == "as modelled" {
            v.push(&el, "name", "already used (or reserved: \"as modelled\")", span(name));
        }
        let temperature = r.temperature.as_ref().map(|t| super::flexible_input::condition(v, &Some(t.clone()), &el));
        let factor = |v: &mut Validator, x: &Option<Spanned<RawValue>>, f| {
            v.optional(x, Quantity::Dimensionless, Rule::Positive, &el, f).unwrap_or(1.0)
        };
        let stiffness_factor = factor(v, &r.stiffness_factor, "stiffness_factor");
        let damping_factor = factor(v, &r.damping_factor, "damping_factor");
        let names = |v: &mut Validator, list: &[Spanned<String>], field| -> Vec<String> {
            for d in list.iter().filter(|d| !dampers.contains(d.get_ref())) {
                v.push(&el, field, format!("no damper '{}' in the model", d.get_ref()), span(d));
            }
            list.iter().map(|d| d.get_ref().clone()).collect()
        };
        let seized = names(v, &r.seized, "seized");
        let removed = names(v, &r.removed, "removed");
        let misfire = r.misfire.as_ref().and_then(|m| {
            let n = *m.get_ref();
            if n < 1 || n as usize > cylinders {
                v.push(&el, "misfire", format!("cylinder {n} is not one of the engine's 1..{cylinders}"), span(m));
                None
            } else {
                Some(n as usize)
            }
        });
        out.push(OperatingCase {
            name: name.get_ref().clone(),
            temperature,
            stiffness_factor,
            damping_factor,
            seized,
            removed,
            misfire,
        });
    }
    out
}

/// The standard set of `--cases all`: as modelled, every flexible coupling nominal and warm (when the
/// catalogue gives warm values), its stiffness +-`stiffness_tolerance` and psi +-`damping_tolerance`
/// (fractions, e.g. 0.15 and 0.2), every damper seized and removed, every cylinder misfiring.
pub fn standard(model: &Model, stiffness_tolerance: f64, damping_tolerance: f64) -> Vec<OperatingCase> {
    let base = OperatingCase::as_modelled();
    let mut out = vec![base.clone()];
    let rated: Vec<_> = model.couplings.iter().filter_map(|c| c.rating.as_ref()).collect();
    if !rated.is_empty() {
        out.push(OperatingCase {
            name: "couplings nominal".into(),
            temperature: Some(Condition::Nominal),
            ..base.clone()
        });
        if rated.iter().all(|r| r.warm.is_some()) {
            out.push(OperatingCase {
                name: "couplings warm".into(),
                temperature: Some(Condition::Warm),
                ..base.clone()
            });
        }
        let pct = |x: f64| format!("{}", (x * 100.0 * 1e6).round() / 1e6);
        for sign in [1.0, -1.0] {
            let s = if sign > 0.0 { "+" } else { "-" };
            out.push(OperatingCase {
                name: format!("stiffness {s}{} %", pct(stiffness_tolerance)),
                stiffness_factor: 1.0 + sign * stiffness_tolerance,
                ..base.clone()
            });
            out.push(OperatingCase {
                name: format!("psi {s}{} %", pct(damping_tolerance)),
                damping_factor: 1.0 + sign * damping_tolerance,
                ..base.clone()
            });
        }
    }
    for d in &model.dampers {
        out.push(OperatingCase {
            name: format!("damper '{}' seized", d.name),
            seized: vec![d.name.clone()],
            ..base.clone()
        });
        out.push(OperatingCase {
            name: format!("damper '{}' removed", d.name),
            removed: vec![d.name.clone()],
            ..base.clone()
        });
    }
    let cylinders = model.engine.as_ref().map_or(0, |e| e.throw_nodes().len());
    for k in 1..=cylinders {
        out.push(OperatingCase { name: format!("cylinder {k} misfiring"), misfire: Some(k), ..base.clone() });
    }
    out
}
