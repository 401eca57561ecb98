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
    pub journal: Option<Spanned<JournalRef>>,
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
    pub groove: Option<Spanned<String>>,
    pub groove_width: Option<Spanned<RawValue>>,
    pub oil: Option<Spanned<String>>,
}

/// `journal = 3` or `journal = "crank:journal3"` (a node of the flexible crank).
#[derive(Debug)]
pub(super) enum JournalRef {
    Index(i64),
    Node(String),
}

impl<'de> Deserialize<'de> for JournalRef {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Journal;
        impl serde::de::Visitor<'_> for Journal {
            type Value = JournalRef;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str(
                    "the main journal's number (1 .. throws + 1) or its node of the crankshaft (\"crank:journal3\")",
                )
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<JournalRef, E> {
                Ok(JournalRef::Index(v))
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<JournalRef, E> {
                Ok(JournalRef::Node(v.to_string()))
            }
        }
        d.deserialize_any(Journal)
    }
}

/// The film's viscosity, Pa s: `viscosity`, or Vogel's law at the film's `temperature` of a named `oil`
/// (an `[[oil]]`) or of the bearing's own `oil_temperatures` and `oil_viscosities` (three each).
fn viscosity(
    v: &mut Validator,
    r: &RawMainBearing,
    oils: &[super::oil::Oil],
    el: &str,
    at: Option<std::ops::Range<usize>>,
) -> Option<f64> {
    let own = (&r.oil_temperatures, &r.oil_viscosities);
    let law = match (&r.viscosity, &r.oil, own) {
        (Some(x), None, (None, None)) if r.temperature.is_none() => {
            return v.quantity(x, Quantity::Viscosity, Rule::Positive, el, "viscosity");
        }
        (None, Some(name), (None, None)) => match oils.iter().find(|o| &o.name == name.get_ref()) {
            Some(o) => o.law,
            None => {
                let known: Vec<&str> = oils.iter().map(|o| o.name.as_str()).collect();
                let msg = format!(
                    "no [[oil]] named '{}'; the model has {}",
                    name.get_ref(),
                    if known.is_empty() { "none".to_string() } else { known.join(", ") }
                );
                v.push(el, "oil", msg, span(name));
                return None;
            }
        },
        (None, None, (Some(ts), Some(es))) => {
            super::oil::law_through(v, (ts, es), el, ["oil_temperatures", "oil_viscosities"])?
        }
        (None, None, (None, None)) => {
            v.push(el, "viscosity", "missing; expected the oil's viscosity in Pa s (\"10 mPa s\"), or a named `oil` (an [[oil]]) or `oil_temperatures`, `oil_viscosities` (three each) with the film's `temperature`", at);
            return None;
        }
        (Some(x), _, _) => {
            v.push(el, "viscosity", "give `viscosity` alone, or the oil (`oil`, or `oil_temperatures` and `oil_viscosities`) with the film's `temperature`, not both", span(x));
            return None;
        }
        (None, Some(name), _) => {
            v.push(
                el,
                "oil",
                "give a named `oil` or the bearing's own `oil_temperatures` and `oil_viscosities`, not both",
                span(name),
            );
            return None;
        }
        (None, None, _) => {
            v.push(
                el,
                "oil_temperatures",
                "Vogel's law needs `oil_temperatures`, `oil_viscosities` (three each) and the film's `temperature`",
                at,
            );
            return None;
        }
    };
    let Some(t) = &r.temperature else {
        v.push(
            el,
            "temperature",
            "missing; expected the film's effective temperature in degC, where the oil's Vogel law gives the viscosity",
            at,
        );
        return None;
    };
    let film = v.quantity(t, Quantity::Temperature, Rule::Any, el, "temperature")?;
    let mu = law.at(film);
    if mu.is_none() {
        v.push(el, "temperature", format!("{film} degC lies below where the oil's Vogel law holds"), span(t));
    }
    mu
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
    /// An oil supply groove that divides the film.
    pub groove: Groove,
    /// For the table model: a table file written by `holzer bearing-table` (its path as written, and its
    /// text, read when the model is loaded); without one the analysis builds the table.
    pub table: Option<(String, String)>,
    /// Where it is written in the model file.
    pub span: Option<std::ops::Range<usize>>,
}

/// An oil supply groove in the bearing shell.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
#[serde(rename_all = "lowercase", tag = "kind")]
pub enum Groove {
    /// A plain bearing: one film over the whole length.
    #[default]
    None,
    /// A full (360 deg) groove at mid-length: two lands of (L - width) / 2, each a film of its own with
    /// ambient pressure at the groove (the supply pressure is neglected, as Booker's method does).
    Circumferential {
        /// Axial width of the groove, m (0 < width < L).
        width: f64,
    },
}

impl MainBearing {
    /// The films side by side: 1, or 2 with a circumferential groove.
    pub fn lands(&self) -> usize {
        match self.groove {
            Groove::None => 1,
            Groove::Circumferential { .. } => 2,
        }
    }

    /// The axial length of each film, m: the bearing's, or (L - width) / 2 with a circumferential groove.
    pub fn land_length(&self) -> f64 {
        match self.groove {
            Groove::None => self.length,
            Groove::Circumferential { width } => 0.5 * (self.length - width),
        }
    }

    /// L/D of each film (the ratio the film models and their validity ranges use).
    pub fn land_l_over_d(&self) -> f64 {
        self.land_length() / self.diameter
    }

    /// mu R L^3 / C^2 summed over the lands, N s (the short bearing's and the table's force scale: the film
    /// force is this times |nu| K for a squeeze velocity nu in 1/s).
    pub fn film_scale(&self) -> f64 {
        let r = 0.5 * self.diameter;
        self.lands() as f64 * self.viscosity * r * self.land_length().powi(3) / (self.clearance * self.clearance)
    }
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
    (journals, crank, oils): (Option<usize>, Option<&super::crankshaft::Crankshaft>, &[super::oil::Oil]),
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
        let journal = journal(v, r, (journals, crank), &el, at.clone());
        let diameter = v.required(&r.diameter, Quantity::Length, Rule::Positive, &el, "diameter", at.clone());
        let length = v.required(&r.length, Quantity::Length, Rule::Positive, &el, "length", at.clone());
        let clearance = clearance(v, r, diameter, &el, at.clone());
        let viscosity = viscosity(v, r, oils, &el, at.clone());
        let model = film_model(v, r, &el);
        let groove = groove(v, r, length, &el);
        // The film models see one land.
        let land_ld = match (length, diameter, groove) {
            (Some(l), Some(d), Some(Groove::Circumferential { width })) => Some(0.5 * (l - width) / d),
            (Some(l), Some(d), Some(Groove::None)) => Some(l / d),
            _ => None,
        };
        let table = table(v, r, model, land_ld, &el, load);
        if let (Some(ld), Some(m)) = (land_ld, model) {
            validity_warnings(r, ld, m, &el, warnings);
        }
        let name = r.name.as_ref().map(|n| n.get_ref().clone());
        if let (
            Some(journal),
            Some(diameter),
            Some(length),
            Some(clearance),
            Some(viscosity),
            Some(model),
            Some(groove),
        ) = (journal, diameter, length, clearance, viscosity, model, groove)
        {
            let name = name.unwrap_or_else(|| format!("mb{}", journal + 1));
            if out.iter().any(|b| b.name == name) {
                v.push(&el, "name", format!("'{name}' is used by another main bearing"), at.clone());
                continue;
            }
            if let Some(other) = out.iter().find(|b| b.journal == journal) {
                let msg = format!(
                    "journal {} already has main bearing '{}' (one bearing per journal)",
                    journal + 1,
                    other.name
                );
                v.push(&el, "journal", msg, r.journal.as_ref().and_then(span));
                continue;
            }
            out.push(MainBearing {
                name,
                journal,
                diameter,
                length,
                clearance,
                viscosity,
                model,
                groove,
                table,
                span: at,
            });
        }
    }
    out
}

/// The main journal, from 0: its number, or its node of the flexible crank.
fn journal(
    v: &mut Validator,
    r: &RawMainBearing,
    (journals, crank): (Option<usize>, Option<&super::crankshaft::Crankshaft>),
    el: &str,
    at: Option<std::ops::Range<usize>>,
) -> Option<usize> {
    let given = match &r.journal {
        None => {
            v.push(el, "journal", "missing; expected the main journal it carries, 1 .. throws + 1", at);
            return None;
        }
        Some(j) => j,
    };
    let Some(n) = journals else {
        v.push(el, "journal", "a main bearing needs an [engine]: its journals lie between the throws", at);
        return None;
    };
    match given.get_ref() {
        JournalRef::Index(i) if *i >= 1 && (*i as usize) <= n => Some(*i as usize - 1),
        JournalRef::Index(i) => {
            v.push(el, "journal", format!("must be 1 .. {n} (the engine has {} throws), got {i}", n - 1), span(given));
            None
        }
        JournalRef::Node(name) => {
            let Some(c) = crank else {
                let msg =
                    format!("'{name}': a journal named by its node needs a [crankshaft]; give its number, 1 .. {n}");
                v.push(el, "journal", msg, span(given));
                return None;
            };
            let found = (0..=c.throw_count()).find(|&k| c.journal_name(k) == *name);
            if found.is_none() {
                let msg = format!(
                    "'{name}' is not a main journal of the crankshaft; its journals are {} .. {}",
                    c.journal_name(0),
                    c.journal_name(c.throw_count())
                );
                v.push(el, "journal", msg, span(given));
            }
            found
        }
    }
}

/// The radial clearance, m: `clearance` or half the `diametral_clearance`, below the journal radius.
fn clearance(
    v: &mut Validator,
    r: &RawMainBearing,
    diameter: Option<f64>,
    el: &str,
    at: Option<std::ops::Range<usize>>,
) -> Option<f64> {
    let clearance = match (&r.clearance, &r.diametral_clearance) {
        (Some(_), Some(d)) => {
            v.push(el, "diametral_clearance", "give `clearance` (radial) or `diametral_clearance`, not both", span(d));
            None
        }
        (Some(c), None) => v.quantity(c, Quantity::Length, Rule::Positive, el, "clearance"),
        (None, Some(d)) => v.quantity(d, Quantity::Length, Rule::Positive, el, "diametral_clearance").map(|s| s / 2.0),
        (None, None) => {
            v.push(el, "clearance", "missing; give `clearance` (radial, m) or `diametral_clearance` (m)", at);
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
            v.push(el, field, msg, given);
            return None;
        }
    }
    clearance
}

fn film_model(v: &mut Validator, r: &RawMainBearing, el: &str) -> Option<BearingModel> {
    match r.model.as_ref().map(|m| (m.get_ref().as_str(), span(m))) {
        None | Some(("short", _)) => Some(BearingModel::Short),
        Some(("mobility", _)) => Some(BearingModel::Mobility),
        Some(("table", _)) => Some(BearingModel::Table),
        Some((other, sp)) => {
            v.push(el, "model", format!("unknown model '{other}'; expected \"short\", \"mobility\" or \"table\""), sp);
            None
        }
    }
}

/// `groove` (`"none"` or `"circumferential"`) with its `groove_width` (m, below the bearing's length).
fn groove(v: &mut Validator, r: &RawMainBearing, length: Option<f64>, el: &str) -> Option<Groove> {
    match r.groove.as_ref().map(|g| (g.get_ref().as_str(), span(g))) {
        None | Some(("none", _)) => {
            if let Some(w) = &r.groove_width {
                v.push(el, "groove_width", "a groove width needs `groove = \"circumferential\"`", span(w));
                return None;
            }
            Some(Groove::None)
        }
        Some(("circumferential", sp)) => {
            let width = v.required(&r.groove_width, Quantity::Length, Rule::Positive, el, "groove_width", sp)?;
            match length {
                Some(l) if width >= l => {
                    let msg = format!("the groove ({width} m) must be narrower than the bearing's length ({l} m)");
                    v.push(el, "groove_width", msg, r.groove_width.as_ref().and_then(span_of));
                    None
                }
                _ => Some(Groove::Circumferential { width }),
            }
        }
        Some(("partial" | "half" | "axial", sp)) => {
            let msg = "a partial or axial groove is not modelled (it ties the film to the block frame, which the \
                       film models' turning frame cannot hold); expected \"none\" or \"circumferential\"";
            v.push(el, "groove", msg, sp);
            None
        }
        Some((other, sp)) => {
            v.push(el, "groove", format!("unknown groove '{other}'; expected \"none\" or \"circumferential\""), sp);
            None
        }
    }
}

/// A table file for the table model (read now; its L/D must be a land's, `land_ld`).
fn table(
    v: &mut Validator,
    r: &RawMainBearing,
    model: Option<BearingModel>,
    land_ld: Option<f64>,
    el: &str,
    load: &dyn Fn(&str) -> Result<String, String>,
) -> Option<(String, String)> {
    let t = r.table.as_ref()?;
    if model != Some(BearingModel::Table) {
        v.push(el, "table", "a table file is used by model = \"table\" only", span(t));
        return None;
    }
    let text = match load(t.get_ref()) {
        Ok(text) => text,
        Err(e) => {
            v.push(el, "table", format!("cannot read '{}': {e}", t.get_ref()), span(t));
            return None;
        }
    };
    match (table_l_over_d(&text), land_ld) {
        (Err(e), _) => {
            v.push(el, "table", format!("'{}' is not an impedance table: {e}", t.get_ref()), span(t));
            None
        }
        (Ok(ld), Some(own)) if (ld / own - 1.0).abs() > 1e-6 => {
            let msg = format!(
                "'{}' is for L/D = {ld}, the bearing has L/D = {own} (a land's, with a groove): write its own with `holzer \
                 bearing-table`",
                t.get_ref()
            );
            v.push(el, "table", msg, span(t));
            None
        }
        _ => Some((t.get_ref().clone(), text)),
    }
}

/// Warnings where the film model leaves its L/D range (`ld`: a land's).
fn validity_warnings(r: &RawMainBearing, ld: f64, model: BearingModel, el: &str, warnings: &mut Vec<Diagnostic>) {
    let message = match model {
        BearingModel::Mobility if !(MOBILITY_L_OVER_D.0..=MOBILITY_L_OVER_D.1).contains(&ld) => format!(
            "L/D = {ld:.3} is outside {} .. {}, where Butenschoen's fits of the mobility model hold",
            MOBILITY_L_OVER_D.0, MOBILITY_L_OVER_D.1
        ),
        BearingModel::Short if ld > SHORT_BEARING_MAX_L_OVER_D => format!(
            "L/D = {ld:.2} is above {SHORT_BEARING_MAX_L_OVER_D}, where the short-bearing theory over-predicts the \
             load capacity (by 1.4x at eps 0.5, 2.4x at 0.9 for L/D = 1), so the eccentricities come out too small"
        ),
        _ => return,
    };
    warnings.push(Diagnostic::new(el, "length", message).at(r.length.as_ref().and_then(span)));
}

/// The L/D an impedance table file (JSON, `holzer bearing-table`) was built for.
fn table_l_over_d(text: &str) -> Result<f64, String> {
    let doc: serde_json::Value = serde_json::from_str(text).map_err(|e| e.to_string())?;
    doc.get("l_over_d").and_then(|x| x.as_f64()).filter(|x| *x > 0.0).ok_or_else(|| "no positive l_over_d".into())
}

fn span_of(v: &Spanned<RawValue>) -> Option<std::ops::Range<usize>> {
    span(v)
}
