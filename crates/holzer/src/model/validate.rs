//! From the file as written to a [`Model`] in SI units: every rule broken becomes a [`Diagnostic`] pointing at
//! the offending value. All problems are collected, not just the first.

use std::collections::HashMap;
use std::ops::Range;
use std::sync::Arc;

use toml::Spanned;

use serde::Deserialize;

use super::file::{
    RawAnalysis, RawDamper, RawDamping, RawExcitation, RawGear, RawInertia, RawMaterial, RawShaft, RawSimulation,
    RawValue,
};
use super::{Damper, GROUND};
use super::{End, Gear, Inertia, Material, Model, ModelSource, Shaft};
use crate::error::{Diagnostic, ModelError};
use crate::units::{parse_quantity, Quantity};

/// Sign rule of a field.
#[derive(Clone, Copy)]
pub(crate) enum Rule {
    /// Any finite value.
    Any,
    Positive,
    NonNegative,
    /// A speed ratio: nonzero, magnitude within [1e-6, 1e6] (beyond that a typo, and n^2 reduction would
    /// lose all precision).
    Ratio,
}

/// Checks `v` against `rule`, with the message if it fails.
pub(crate) fn rule_message(v: f64, rule: Rule) -> Option<String> {
    if !v.is_finite() {
        return Some(format!("must be a finite number, got {v}"));
    }
    match rule {
        Rule::Positive if v <= 0.0 => Some(format!("must be positive, got {v}")),
        Rule::NonNegative if v < 0.0 => Some(format!("must be zero or positive, got {v}")),
        Rule::Ratio if v == 0.0 => Some("must not be zero".to_string()),
        Rule::Ratio if !(1e-6..=1e6).contains(&v.abs()) => {
            Some(format!("must have a magnitude between 1e-6 and 1e6, got {v}"))
        }
        _ => None,
    }
}

/// Largest number of segments a shaft may be split into (a guard against typos that would build a
/// million-node model).
pub(super) const MAX_SEGMENTS: i64 = 10_000;

pub(super) struct Validator {
    diags: Vec<Diagnostic>,
    text: String,
}

pub(super) fn span<T>(s: &Spanned<T>) -> Option<Range<usize>> {
    Some(s.span())
}

impl Validator {
    /// A validator of values written in `text` (a model file, or a file it names).
    pub(super) fn new(text: &str) -> Validator {
        Validator { diags: Vec::new(), text: text.to_string() }
    }

    /// How many problems were found so far (to tell a key missing from one already reported wrong).
    pub(super) fn count(&self) -> usize {
        self.diags.len()
    }

    /// The problems found.
    pub(super) fn into_diagnostics(self) -> Vec<Diagnostic> {
        self.diags
    }

    pub(super) fn push(&mut self, element: &str, field: &str, message: impl Into<String>, at: Option<Range<usize>>) {
        self.diags.push(Diagnostic::new(element, field, message).at(at));
    }

    /// A quantity that must be present.
    pub(super) fn required(
        &mut self,
        v: &Option<Spanned<RawValue>>,
        q: Quantity,
        rule: Rule,
        element: &str,
        field: &str,
        element_span: Option<Range<usize>>,
    ) -> Option<f64> {
        match v {
            Some(v) => self.quantity(v, q, rule, element, field),
            None => {
                self.push(element, field, format!("missing; expected {} in {}", q.name(), q.si_unit()), element_span);
                None
            }
        }
    }

    pub(super) fn quantity(
        &mut self,
        v: &Spanned<RawValue>,
        q: Quantity,
        rule: Rule,
        element: &str,
        field: &str,
    ) -> Option<f64> {
        let value = match v.get_ref() {
            RawValue::Number(x) => *x,
            RawValue::Text(t) => match parse_quantity(t, q) {
                Ok(x) => x,
                Err(e) => {
                    self.push(element, field, e.to_string(), span(v));
                    return None;
                }
            },
        };
        if let Some(m) = rule_message(value, rule) {
            self.push(element, field, m, span(v));
            return None;
        }
        Some(value)
    }

    pub(super) fn optional(
        &mut self,
        v: &Option<Spanned<RawValue>>,
        q: Quantity,
        rule: Rule,
        el: &str,
        field: &str,
    ) -> Option<f64> {
        v.as_ref().and_then(|v| self.quantity(v, q, rule, el, field))
    }

    /// An optional angle in rad whose bare number is in degrees (phases are written in degrees in
    /// practice); a text carries its unit (`"30 deg"`, `"0.5 rad"`).
    pub(super) fn optional_degrees(&mut self, v: &Option<Spanned<RawValue>>, el: &str, field: &str) -> Option<f64> {
        let v = v.as_ref()?;
        match v.get_ref() {
            RawValue::Number(_) => self.quantity(v, Quantity::Dimensionless, Rule::Any, el, field).map(f64::to_radians),
            RawValue::Text(_) => self.quantity(v, Quantity::Angle, Rule::Any, el, field),
        }
    }
}

/// The top level of a model file: its tables. A new element type adds its table here and its reading in
/// [`from_toml`].
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawModel {
    pub title: Option<Spanned<String>>,
    #[serde(default)]
    pub inertia: Vec<Spanned<RawInertia>>,
    #[serde(default)]
    pub shaft: Vec<Spanned<RawShaft>>,
    #[serde(default)]
    pub gear: Vec<Spanned<RawGear>>,
    #[serde(default)]
    pub material: Vec<Spanned<RawMaterial>>,
    #[serde(default)]
    pub damper: Vec<Spanned<RawDamper>>,
    #[serde(default)]
    pub excitation: Vec<Spanned<RawExcitation>>,
    #[serde(default)]
    pub coupling: Vec<Spanned<super::coupling_input::RawCoupling>>,
    pub damping: Option<Spanned<RawDamping>>,
    pub engine: Option<Spanned<super::engine::RawEngine>>,
    pub simulation: Option<Spanned<RawSimulation>>,
    pub analysis: Option<Spanned<RawAnalysis>>,
    #[serde(default)]
    pub main_bearing: Vec<Spanned<super::bearing::RawMainBearing>>,
    pub crankshaft: Option<Spanned<super::crankshaft::RawCrankshaft>>,
    #[serde(default)]
    pub case: Vec<Spanned<super::case::RawCase>>,
    #[serde(default)]
    pub overhung_load: Vec<Spanned<super::crank_loads::RawOverhungLoad>>,
    #[serde(default)]
    pub counterweight: Vec<Spanned<super::crank_loads::RawCounterweight>>,
    #[serde(default)]
    pub oil: Vec<Spanned<super::oil::RawOil>>,
}

/// Parses and validates model text.
pub(crate) fn from_toml(text: &str, source_name: &str) -> Result<Model, ModelError> {
    // Parser errors come first (in file order), then the value checks of what parsed.
    from_toml_collecting(text, source_name, 0).map_err(|mut e| {
        e.source_text = text.to_string();
        let parser = |d: &Diagnostic| d.message.starts_with("unknown field") || d.message.starts_with("invalid type");
        let (mut first, rest): (Vec<_>, Vec<_>) = e.diagnostics.into_iter().partition(parser);
        first.sort_by_key(|d| d.span.as_ref().map_or(usize::MAX, |s| s.start));
        first.extend(rest);
        e.diagnostics = first;
        e
    })
}

/// Most parser errors collected from one file (each costs a parse of the file).
const MAX_PARSE_ERRORS: usize = 50;

/// As [`from_toml`]; `depth` parser errors have been collected already and their lines blanked in `text`.
///
/// The parser stops at its first error. So that one unknown field does not hide every other problem, the
/// line of an unknown field or of a value of the wrong type is blanked (same length, so every span stays
/// valid) and the text parsed again: the next such error, or the value checks of the rest, come out too.
/// Other parser errors (syntax) end the collection: after a blanked line they may be artefacts of it.
fn from_toml_collecting(text: &str, source_name: &str, depth: usize) -> Result<Model, ModelError> {
    let source = Arc::new(ModelSource { name: source_name.to_string(), text: text.to_string() });
    let fail = |diagnostics: Vec<Diagnostic>| ModelError {
        source_name: source_name.to_string(),
        source_text: text.to_string(),
        diagnostics,
    };
    let raw: RawModel = match toml::from_str(text) {
        Ok(raw) => raw,
        Err(e) => {
            let local = e.message().starts_with("unknown field") || e.message().starts_with("invalid type");
            if depth > 0 && !local {
                return Err(fail(Vec::new()));
            }
            let element = e.span().map(|sp| super::suggest::enclosing_table(text, sp.start)).unwrap_or_default();
            let mut diags = vec![Diagnostic::new(element, "", super::suggest::toml_message(e.message())).at(e.span())];
            if let (true, Some(sp)) = (local && depth + 1 < MAX_PARSE_ERRORS, e.span()) {
                if let Some(blanked) = super::suggest::blank_lines(text, sp) {
                    if let Err(more) = from_toml_collecting(&blanked, source_name, depth + 1) {
                        // A field reported missing from this element is the blanked line's echo.
                        let echo = |d: &Diagnostic| d.element == diags[0].element && d.message.contains("missing");
                        let more: Vec<Diagnostic> = more.diagnostics.into_iter().filter(|d| !echo(d)).collect();
                        diags.extend(more);
                    }
                }
            }
            return Err(fail(diags));
        }
    };
    let mut v = Validator { diags: Vec::new(), text: text.to_string() };

    let mut inertias = inertias(&mut v, &raw.inertia);
    if raw.inertia.is_empty() {
        v.push("", "inertia", "the model has no [[inertia]]; at least one is needed", None);
    }
    let materials = user_materials(&mut v, &raw);
    let crank = raw
        .crankshaft
        .as_ref()
        .and_then(|c| super::crankshaft::crank_and_chain(&mut v, &raw, c, &mut inertias, &materials));
    let names: HashMap<&str, usize> = inertias.iter().enumerate().map(|(i, n)| (n.name.as_str(), i)).collect();
    let mut shafts = Vec::new();
    for (k, s) in raw.shaft.iter().enumerate() {
        if let Some(sh) = super::shaft::shaft(&mut v, s, k, &names, &materials.torsion) {
            shafts.push(sh);
        }
    }
    if let Some((_, generated)) = &crank {
        shafts.extend(generated.iter().cloned());
    }
    let mut gears = Vec::new();
    for (k, g) in raw.gear.iter().enumerate() {
        if let Some(gr) = gear(&mut v, g, k, &names) {
            gears.push(gr);
        }
    }
    let dampers = super::dynamics::dampers(&mut v, &raw.damper, &names);
    let base = std::path::Path::new(source_name).parent().map(|p| p.to_path_buf()).unwrap_or_default();
    let load = |name: &str| -> Result<String, String> {
        let path = base.join(name);
        std::fs::read_to_string(&path).map_err(|err| format!("{err} (looked for {})", path.display()))
    };
    let couplings = super::coupling_input::couplings(
        &mut v,
        &raw.coupling,
        &names,
        &mut |v, between, el, at| ends(v, between, el, at, &names, true),
        &load,
    );
    unique_connection_names(&mut v, &shafts, &gears, &dampers, &couplings);
    let excitations = super::dynamics::excitations(&mut v, &raw.excitation, &names);
    let modal_damping = raw.damping.as_ref().map_or(0.0, |d| super::dynamics::damping(&mut v, d));
    let mut warnings = raw.engine.as_ref().map(|e| super::plausible::engine(e.get_ref())).unwrap_or_default();
    warnings.extend(super::crankshaft::unused_bodies(&raw, crank.as_ref().map(|(c, _)| c), &inertias));
    let engine = raw.engine.as_ref().and_then(|e| {
        let index = |n: &str| names.get(n).copied();
        let pins = crank.as_ref().map(|(c, _)| {
            (0..c.throw_count()).filter_map(|k| names.get(c.pin_name(k).as_str()).copied()).collect::<Vec<_>>()
        });
        super::engine::validate_engine(e, &index, &load, pins.as_deref()).map_err(|d| v.diags.extend(d)).ok()
    });
    let mut simulation = raw.simulation.as_ref().and_then(|s| super::simulation::simulation(&mut v, s, &names, &load));
    if let (Some(sim), None) = (&mut simulation, &engine) {
        sim.engine = None;
    }
    let analysis = raw.analysis.as_ref().map(|a| super::dynamics::analysis(&mut v, a, &names)).unwrap_or_default();
    let journals = engine.as_ref().map(|e| e.throw_nodes().len() + 1);
    let damper_names: Vec<String> = dampers.iter().map(|d| d.name.clone()).collect();
    let cylinders = engine.as_ref().map_or(0, |e| e.throw_nodes().len());
    let cases = super::case::cases(&mut v, &raw.case, &damper_names, cylinders);
    let crank_ref = crank.as_ref().map(|(c, _)| c);
    let oils = super::oil::oils(&mut v, &raw.oil);
    let main_bearings =
        super::bearing::main_bearings(&mut v, &raw.main_bearing, (journals, crank_ref, &oils), &load, &mut warnings);
    let has_crank = raw.crankshaft.is_some();
    let overhung_loads = super::crank_loads::overhung_loads(&mut v, &raw.overhung_load, engine.is_some(), has_crank);
    let mut counterweights =
        super::crank_loads::counterweights(&mut v, &raw.counterweight, journals.map(|j| j - 1), has_crank);
    if let Some((c, _)) = &crank {
        counterweights = super::crank_loads::from_crankshaft(c);
    }
    if let (Some((c, _)), Some(e)) = (&crank, &engine) {
        warnings.extend(super::crankshaft::timing_warnings(c, e, &|k| names.get(c.pin_name(k).as_str()).copied()));
    }

    if !v.diags.is_empty() {
        v.diags.sort_by_key(|d| d.span.as_ref().map_or(usize::MAX, |s| s.start));
        return Err(fail(v.diags));
    }
    let crankshaft = crank.map(|(mut c, _)| {
        c.bearing_names = (0..=c.throw_count())
            .map(|j| main_bearings.iter().find(|b| b.journal == j).map_or(format!("mb{}", j + 1), |b| b.name.clone()))
            .collect();
        c
    });
    let mut model = Model {
        title: raw.title.map(|t| t.into_inner()),
        inertias,
        shafts,
        gears,
        dampers,
        couplings,
        excitations,
        modal_damping,
        engine,
        simulation,
        analysis,
        main_bearings,
        crankshaft,
        cases,
        overhung_loads,
        counterweights,
        source: Some(source),
        warnings: Vec::new(),
    };
    warnings.extend(super::plausible::spread(&model));
    warnings.sort_by_key(|d| d.span.as_ref().map_or(usize::MAX, |s| s.start));
    model.warnings = warnings;
    Ok(model)
}

pub(super) fn name_ok(v: &mut Validator, name: &Spanned<String>, element: &str) -> bool {
    let n = name.get_ref();
    let msg = if n.trim().is_empty() {
        Some("must not be empty".to_string())
    } else if n == GROUND {
        Some(format!("'{GROUND}' is reserved for the fixed frame"))
    } else if n.contains('#') {
        Some("must not contain '#' (reserved for the internal nodes of split shafts)".to_string())
    } else {
        None
    };
    if let Some(m) = msg {
        v.push(element, "name", m, span(name));
        return false;
    }
    true
}

fn inertias(v: &mut Validator, raw: &[Spanned<RawInertia>]) -> Vec<Inertia> {
    let mut out: Vec<Inertia> = Vec::new();
    let mut first: HashMap<String, Range<usize>> = HashMap::new();
    for (k, r) in raw.iter().enumerate() {
        let el_span = span(r);
        let ri = r.get_ref();
        let Some(name) = &ri.name else {
            v.push(&format!("inertia #{}", k + 1), "name", "missing; every inertia needs a unique name", el_span);
            continue;
        };
        let element = format!("inertia '{}'", name.get_ref());
        if !name_ok(v, name, &element) {
            continue;
        }
        if let Some(prev) = first.get(name.get_ref()) {
            let line = crate::error::locate(&v.text, prev.start).line;
            v.push(&element, "name", format!("duplicate name: already defined on line {line}"), span(name));
            continue;
        }
        first.insert(name.get_ref().clone(), name.span());
        let inertia = v.required(&ri.inertia, Quantity::Inertia, Rule::NonNegative, &element, "inertia", el_span);
        let damping = v.optional(&ri.damping, Quantity::Damping, Rule::NonNegative, &element, "damping");
        if let Some(j) = inertia {
            out.push(Inertia {
                name: name.get_ref().clone(),
                inertia: j,
                damping: damping.unwrap_or(0.0),
                span: span(r),
            });
        } else {
            // Keep the node so that references to it do not raise a second, misleading error.
            out.push(Inertia { name: name.get_ref().clone(), inertia: 0.0, damping: 0.0, span: span(r) });
        }
    }
    out
}

/// The user's `[[material]]` entries: for shafts (G and density), and with their Young's modulus for beams
/// (any two of E, G, nu give the third).
pub(in crate::model) struct UserMaterials {
    pub torsion: HashMap<String, Material>,
    pub elastic: HashMap<String, super::material::Elastic>,
    /// Every name declared, valid or not (a reference to a broken one is not reported twice).
    pub declared: std::collections::HashSet<String>,
}

fn user_materials(v: &mut Validator, raw: &RawModel) -> UserMaterials {
    let mut out = UserMaterials { torsion: HashMap::new(), elastic: HashMap::new(), declared: Default::default() };
    for (k, m) in raw.material.iter().enumerate() {
        let rm = m.get_ref();
        let Some(name) = &rm.name else {
            v.push(&format!("material #{}", k + 1), "name", "missing", span(m));
            continue;
        };
        let el = format!("material '{}'", name.get_ref());
        if !out.declared.insert(name.get_ref().clone()) {
            v.push(&el, "name", "duplicate name", span(name));
            continue;
        }
        let g = v.optional(&rm.shear_modulus, Quantity::Modulus, Rule::Positive, &el, "shear_modulus");
        let e = v.optional(&rm.youngs_modulus, Quantity::Modulus, Rule::Positive, &el, "youngs_modulus");
        let nu = v.optional(&rm.poisson_ratio, Quantity::Dimensionless, Rule::Any, &el, "poisson_ratio");
        if let (Some(nu), Some(p)) = (nu, &rm.poisson_ratio) {
            if !(-1.0 < nu && nu <= 0.5) {
                v.push(&el, "poisson_ratio", format!("must lie in (-1, 0.5], got {nu}"), span(p));
                continue;
            }
        }
        let rho = v.required(&rm.density, Quantity::Density, Rule::Positive, &el, "density", span(m));
        let (g, e) = match (g, e, nu) {
            (Some(g), Some(e), Some(nu)) => {
                let implied = e / (2.0 * (1.0 + nu));
                if (implied - g).abs() > 0.01 * g {
                    let at = rm.poisson_ratio.as_ref().and_then(span);
                    let msg = format!(
                        "E = {e:.4e} Pa and nu = {nu} give G = {implied:.4e} Pa, not the shear_modulus {g:.4e} Pa; \
                         give two of the three"
                    );
                    v.push(&el, "poisson_ratio", msg, at);
                    continue;
                }
                (Some(g), Some(e))
            }
            (Some(g), Some(e), None) => (Some(g), Some(e)),
            (Some(g), None, Some(nu)) => (Some(g), Some(2.0 * g * (1.0 + nu))),
            (None, Some(e), Some(nu)) => (Some(e / (2.0 * (1.0 + nu))), Some(e)),
            (Some(g), None, None) => (Some(g), None),
            (None, e, nu) => {
                // A value that failed to parse was reported already.
                let failed = rm.shear_modulus.is_some()
                    || (rm.youngs_modulus.is_some() && e.is_none())
                    || (rm.poisson_ratio.is_some() && nu.is_none());
                if !failed {
                    let msg = "missing; give shear_modulus (Pa), or youngs_modulus (Pa) with poisson_ratio";
                    v.push(&el, "shear_modulus", msg, span(m));
                }
                (None, None)
            }
        };
        if let (Some(g), Some(rho)) = (g, rho) {
            out.torsion.insert(name.get_ref().clone(), Material { shear_modulus: g, density: rho });
            if let Some(e) = e {
                let elastic = super::material::Elastic { youngs_modulus: e, shear_modulus: g, density: rho };
                out.elastic.insert(name.get_ref().clone(), elastic);
            }
        }
    }
    out
}

/// Resolves `between = [a, b]`; `allow_ground` for shafts.
pub(super) fn ends(
    v: &mut Validator,
    between: &Option<Spanned<Vec<Spanned<String>>>>,
    element: &str,
    el_span: Option<Range<usize>>,
    names: &HashMap<&str, usize>,
    allow_ground: bool,
) -> Option<[End; 2]> {
    let Some(b) = between else {
        v.push(element, "between", "missing; expected two node names, e.g. between = [\"engine\", \"dyno\"]", el_span);
        return None;
    };
    if b.get_ref().len() != 2 {
        v.push(element, "between", format!("expected exactly two node names, got {}", b.get_ref().len()), span(b));
        return None;
    }
    let mut out = [End::Ground; 2];
    let mut ok = true;
    for (slot, n) in out.iter_mut().zip(b.get_ref()) {
        let name = n.get_ref().as_str();
        if name == GROUND {
            if !allow_ground {
                v.push(element, "between", "a gear cannot mesh with the ground; use a shaft to \"ground\"", span(n));
                ok = false;
            }
            *slot = End::Ground;
        } else if let Some(&i) = names.get(name) {
            *slot = End::Node(i);
        } else {
            let mut known: Vec<&str> = names.keys().copied().collect();
            known.sort();
            let hint = super::suggest::nearest(name, known.iter().copied())
                .map(|k| format!("did you mean '{k}'? "))
                .unwrap_or_default();
            v.push(
                element,
                "between",
                format!(
                    "unknown node '{name}'; {hint}known: {}{}",
                    known.join(", "),
                    if allow_ground { ", ground" } else { "" }
                ),
                span(n),
            );
            ok = false;
        }
    }
    if ok && out[0] == out[1] {
        let what = if out[0] == End::Ground { "both ends are the ground" } else { "both ends are the same node" };
        v.push(element, "between", what, span(b));
        return None;
    }
    ok.then_some(out)
}

pub(super) fn element_label(
    kind: &str,
    k: usize,
    name: &Option<Spanned<String>>,
    between: &Option<Spanned<Vec<Spanned<String>>>>,
) -> String {
    match (name, between) {
        (Some(n), _) => format!("{kind} '{}'", n.get_ref()),
        (None, Some(b)) if b.get_ref().len() == 2 => {
            format!("{kind} '{}-{}'", b.get_ref()[0].get_ref(), b.get_ref()[1].get_ref())
        }
        _ => format!("{kind} #{}", k + 1),
    }
}

fn gear(v: &mut Validator, g: &Spanned<RawGear>, k: usize, names: &HashMap<&str, usize>) -> Option<Gear> {
    let r = g.get_ref();
    let el = element_label("gear", k, &r.name, &r.between);
    if let Some(n) = &r.name {
        name_ok(v, n, &el);
    }
    let ends = ends(v, &r.between, &el, span(g), names, false);
    let ratio = v.required(&r.ratio, Quantity::Dimensionless, Rule::Ratio, &el, "ratio", span(g));
    let ends = ends?;
    let [End::Node(a), End::Node(b)] = ends else {
        return None;
    };
    let name = match &r.name {
        Some(n) => n.get_ref().clone(),
        None => format!("{}-{}", super::shaft::end_label(ends[0], names), super::shaft::end_label(ends[1], names)),
    };
    Some(Gear { name, ends: [a, b], ratio: ratio?, span: span(g) })
}

fn unique_connection_names(
    v: &mut Validator,
    shafts: &[Shaft],
    gears: &[Gear],
    dampers: &[Damper],
    couplings: &[super::Coupling],
) {
    let mut seen: HashMap<&str, &Option<Range<usize>>> = HashMap::new();
    let all = shafts
        .iter()
        .map(|s| (&s.name, &s.span, "shaft"))
        .chain(gears.iter().map(|g| (&g.name, &g.span, "gear")))
        .chain(dampers.iter().map(|d| (&d.name, &d.span, "damper")))
        .chain(couplings.iter().map(|c| (&c.name, &c.span, "coupling")));
    for (name, sp, kind) in all {
        if let Some(prev) = seen.get(name.as_str()) {
            let line = prev
                .as_ref()
                .map(|p| format!(": already used on line {}", crate::error::locate(&v.text, p.start).line))
                .unwrap_or_default();
            v.push(
                &format!("{kind} '{name}'"),
                "name",
                format!("duplicate name among shafts, gears, dampers and couplings{line} (two unnamed elements between the same nodes need a `name`)"),
                sp.clone(),
            );
        } else {
            seen.insert(name.as_str(), sp);
        }
    }
}

/// Value rules for a model built in Rust; the file path checks the same rules with field spans.
pub(crate) fn check_values(m: &Model) -> Vec<Diagnostic> {
    let mut d = Vec::new();
    let mut push = |el: String, field: &str, msg: String, sp: &Option<Range<usize>>| {
        d.push(Diagnostic::new(el, field, msg).at(sp.clone()));
    };
    let mut names = HashMap::new();
    if m.inertias.is_empty() {
        push(String::new(), "inertia", "the model has no inertia".into(), &None);
    }
    for i in &m.inertias {
        let el = format!("inertia '{}'", i.name);
        if i.name.is_empty() || i.name == GROUND || i.name.contains('#') {
            push(el.clone(), "name", "empty, reserved ('ground') or containing '#'".into(), &i.span);
        }
        if names.insert(i.name.as_str(), ()).is_some() {
            push(el.clone(), "name", "duplicate name".into(), &i.span);
        }
        for (f, x) in [("inertia", i.inertia), ("damping", i.damping)] {
            if let Some(msg) = rule_message(x, Rule::NonNegative) {
                push(el.clone(), f, msg, &i.span);
            }
        }
    }
    let n = m.inertias.len();
    let valid = |e: End| match e {
        End::Ground => true,
        End::Node(i) => i < n,
    };
    for s in &m.shafts {
        let el = format!("shaft '{}'", s.name);
        if !valid(s.ends[0]) || !valid(s.ends[1]) || s.ends[0] == s.ends[1] {
            push(el.clone(), "between", "ends must be two different nodes of the model".into(), &s.span);
        }
        if s.segments == 0 {
            push(el.clone(), "segments", "must be at least 1".into(), &s.span);
        }
        let rules = [
            ("stiffness", s.stiffness, Rule::Positive),
            ("damping", s.damping, Rule::NonNegative),
            ("inertia", s.own_inertia, Rule::NonNegative),
        ];
        for (f, x, rule) in rules {
            if let Some(msg) = rule_message(x, rule) {
                push(el.clone(), f, msg, &s.span);
            }
        }
    }
    for g in &m.gears {
        let el = format!("gear '{}'", g.name);
        if g.ends[0] >= n || g.ends[1] >= n || g.ends[0] == g.ends[1] {
            push(el.clone(), "between", "ends must be two different inertias of the model".into(), &g.span);
        }
        if let Some(msg) = rule_message(g.ratio, Rule::Ratio) {
            push(el, "ratio", msg, &g.span);
        }
    }
    for c in &m.couplings {
        let el = format!("coupling '{}'", c.name);
        if !valid(c.ends[0]) || !valid(c.ends[1]) || c.ends[0] == c.ends[1] {
            push(el.clone(), "between", "ends must be two different nodes of the model".into(), &c.span);
        }
        for msg in super::coupling::value_problems(c) {
            push(el.clone(), "", msg, &c.span);
        }
    }
    d
}
