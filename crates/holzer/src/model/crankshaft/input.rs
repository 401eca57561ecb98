//! Reading `[crankshaft]` into a [`Crankshaft`], every rule a diagnostic naming the field.

use std::collections::HashMap;

use serde::Deserialize;
use toml::Spanned;

use super::{Attachment, Counterweight, Crankshaft, Throw};
use crate::model::file::RawValue;
use crate::model::material::{self, Elastic};
use crate::model::validate::{span, Rule, UserMaterials, Validator};
use crate::units::Quantity;

/// The element label of diagnostics.
const EL: &str = "[crankshaft]";

/// Most beam elements per part (a guard against a typo building a huge frame).
const MAX_ELEMENTS_PER_PART: i64 = 50;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawCrankshaft {
    pub name: Option<Spanned<String>>,
    pub material: Option<Spanned<String>>,
    pub youngs_modulus: Option<Spanned<RawValue>>,
    pub shear_modulus: Option<Spanned<RawValue>>,
    pub poisson_ratio: Option<Spanned<RawValue>>,
    pub density: Option<Spanned<RawValue>>,
    pub journal_diameter: Option<Spanned<RawValue>>,
    pub journal_bore: Option<Spanned<RawValue>>,
    pub journal_length: Option<Spanned<RawValue>>,
    pub pin_diameter: Option<Spanned<RawValue>>,
    pub pin_bore: Option<Spanned<RawValue>>,
    pub pin_length: Option<Spanned<RawValue>>,
    pub web_thickness: Option<Spanned<RawValue>>,
    pub web_width: Option<Spanned<RawValue>>,
    pub throw_radius: Option<Spanned<RawValue>>,
    pub throw_angles: Option<Spanned<Vec<Spanned<RawValue>>>>,
    pub throws: Option<Spanned<Vec<Spanned<RawThrow>>>>,
    pub counterweights: Option<Spanned<Vec<Spanned<RawCounterweight>>>>,
    pub front: Option<Spanned<String>>,
    pub rear: Option<Spanned<String>>,
    pub elements_per_part: Option<Spanned<i64>>,
    pub rigid_zone: Option<Spanned<RawValue>>,
    pub bearing_stiffness: Option<Spanned<RawValue>>,
    pub bearing_damping: Option<Spanned<RawValue>>,
    pub thrust_journal: Option<Spanned<i64>>,
    pub thrust_stiffness: Option<Spanned<RawValue>>,
    pub thrust_damping: Option<Spanned<RawValue>>,
    pub loss_factor: Option<Spanned<RawValue>>,
}

/// `throws = [{ throw = 2, pin_diameter = "..." }]`: one throw's own values.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawThrow {
    pub throw: Option<Spanned<i64>>,
    pub pin_diameter: Option<Spanned<RawValue>>,
    pub pin_bore: Option<Spanned<RawValue>>,
    pub pin_length: Option<Spanned<RawValue>>,
    pub web_thickness: Option<Spanned<RawValue>>,
    pub web_width: Option<Spanned<RawValue>>,
    pub throw_radius: Option<Spanned<RawValue>>,
}

/// `counterweights = [{ web = 1, mass = "2.1 kg", radius = "48 mm", angle = "180 deg" }]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawCounterweight {
    pub web: Option<Spanned<i64>>,
    pub mass: Option<Spanned<RawValue>>,
    pub radius: Option<Spanned<RawValue>>,
    pub angle: Option<Spanned<RawValue>>,
}

/// Default radial stiffness of a main bearing, N/m: the order of an oil film plus housing under running
/// load (1e8 .. 1e10 N/m in the literature the notes collect, [R]); give `bearing_stiffness` for a design.
pub const DEFAULT_BEARING_STIFFNESS: f64 = 1e9;
/// Default axial stiffness of the thrust bearing, N/m ([R], as above).
pub const DEFAULT_THRUST_STIFFNESS: f64 = 1e8;
/// Default rigid-zone factor of the webs (see the module documentation of [`super`]).
pub const DEFAULT_RIGID_ZONE: f64 = 0.5;
/// Default beam elements per part (half journal, web, half pin). One is enough: the parts are short, and
/// the Timoshenko element is exact statically; the example's lowest 20 modes (to 1.7 kHz) move by less
/// than 0.02 % from 1 to 8 elements per part (tests/crankshaft.rs checks 0.1 %).
pub const DEFAULT_ELEMENTS_PER_PART: usize = 1;

/// The engine's stroke as written in `[engine]`, for the default throw radius; `None` if absent or bad
/// (the engine's own reading reports that).
pub(crate) type Stroke = Option<f64>;

/// Reads `[crankshaft]`. `names` maps inertia names to indices; `bodies` holds the `mass` and
/// `tilt_inertia` of each inertia that has them; `elastic` the user's materials with a Young's modulus.
pub(in crate::model) fn crankshaft(
    v: &mut Validator,
    raw: &Spanned<RawCrankshaft>,
    names: &HashMap<&str, usize>,
    bodies: &HashMap<String, Attachment>,
    materials: &UserMaterials,
    stroke: Stroke,
    cylinders: Option<usize>,
) -> Option<Crankshaft> {
    let at = span(raw);
    let r = raw.get_ref();
    let name = r.name.as_ref().map_or_else(|| "crank".to_string(), |n| n.get_ref().clone());
    if name.trim().is_empty() || name.contains('#') || name.contains('@') || name.contains('/') {
        v.push(EL, "name", "must be non-empty without '#', '@' or '/'", r.name.as_ref().and_then(span));
    }
    let material = elastic_material(v, r, materials, at.clone());
    let len = |v: &mut Validator, x: &Option<Spanned<RawValue>>, field: &str| {
        v.required(x, Quantity::Length, Rule::Positive, EL, field, at.clone())
    };
    let bore = |v: &mut Validator, x: &Option<Spanned<RawValue>>, field: &str| {
        v.optional(x, Quantity::Length, Rule::NonNegative, EL, field).unwrap_or(0.0)
    };
    let dj = len(v, &r.journal_diameter, "journal_diameter");
    let lj = len(v, &r.journal_length, "journal_length");
    let dj_bore = bore(v, &r.journal_bore, "journal_bore");
    let dp = len(v, &r.pin_diameter, "pin_diameter");
    let lp = len(v, &r.pin_length, "pin_length");
    let dp_bore = bore(v, &r.pin_bore, "pin_bore");
    let h = len(v, &r.web_thickness, "web_thickness");
    let w = len(v, &r.web_width, "web_width");
    let radius = match &r.throw_radius {
        Some(x) => v.quantity(x, Quantity::Length, Rule::Positive, EL, "throw_radius"),
        None => match stroke {
            Some(s) => Some(s / 2.0),
            None => {
                v.push(
                    EL,
                    "throw_radius",
                    "missing; give throw_radius (m) or an [engine] stroke (radius = stroke / 2)",
                    at.clone(),
                );
                None
            }
        },
    };
    let angles = throw_angles(v, r, cylinders, at.clone());
    let rigid_zone = v.optional(&r.rigid_zone, Quantity::Dimensionless, Rule::NonNegative, EL, "rigid_zone");
    if let (Some(z), Some(s)) = (rigid_zone, &r.rigid_zone) {
        if z >= 1.0 {
            v.push(
                EL,
                "rigid_zone",
                format!("must be below 1 (a fraction of the journal and pin radii), got {z}"),
                span(s),
            );
        }
    }
    let rigid_zone = rigid_zone.unwrap_or(DEFAULT_RIGID_ZONE).min(0.999);
    let elements_per_part = match &r.elements_per_part {
        None => DEFAULT_ELEMENTS_PER_PART,
        Some(e) if (1..=MAX_ELEMENTS_PER_PART).contains(e.get_ref()) => *e.get_ref() as usize,
        Some(e) => {
            v.push(
                EL,
                "elements_per_part",
                format!("must be 1 .. {MAX_ELEMENTS_PER_PART}, got {}", e.get_ref()),
                span(e),
            );
            DEFAULT_ELEMENTS_PER_PART
        }
    };
    let bearing_stiffness = v
        .optional(&r.bearing_stiffness, Quantity::LinearStiffness, Rule::Positive, EL, "bearing_stiffness")
        .unwrap_or(DEFAULT_BEARING_STIFFNESS);
    let bearing_damping = v
        .optional(&r.bearing_damping, Quantity::LinearDamping, Rule::NonNegative, EL, "bearing_damping")
        .unwrap_or(0.0);
    let thrust_stiffness = v
        .optional(&r.thrust_stiffness, Quantity::LinearStiffness, Rule::Positive, EL, "thrust_stiffness")
        .unwrap_or(DEFAULT_THRUST_STIFFNESS);
    let thrust_damping =
        v.optional(&r.thrust_damping, Quantity::LinearDamping, Rule::NonNegative, EL, "thrust_damping").unwrap_or(0.0);
    let loss_factor =
        v.optional(&r.loss_factor, Quantity::Dimensionless, Rule::NonNegative, EL, "loss_factor").unwrap_or(0.0);
    let front = end(v, &r.front, "front", "pulley", names, at.clone());
    let rear = end(v, &r.rear, "rear", "flywheel", names, at.clone());
    if let (Some(f), Some(b), Some(s)) = (front, rear, &r.rear) {
        if f == b {
            v.push(EL, "rear", "front and rear must be different inertias", span(s));
        }
    }
    let (dj, lj, dp, lp, h, w, radius, angles) = (dj?, lj?, dp?, lp?, h?, w?, radius?, angles?);
    let n = angles.len();
    let base = Throw {
        pin_diameter: dp,
        pin_bore: dp_bore,
        pin_length: lp,
        web_thickness: h,
        web_width: w,
        radius,
        angle: 0.0,
    };
    let mut throws: Vec<Throw> = angles.iter().map(|&a| Throw { angle: a, ..base }).collect();
    overrides(v, r, &mut throws);
    let mut ok = geometry_rules(v, r, dj, dj_bore, &throws, rigid_zone);
    let counterweights = counterweights(v, r, n, &mut ok);
    let thrust_journal = match &r.thrust_journal {
        None => n / 2,
        Some(j) if (1..=n as i64 + 1).contains(j.get_ref()) => *j.get_ref() as usize - 1,
        Some(j) => {
            v.push(
                EL,
                "thrust_journal",
                format!("must be 1 .. {} (the main journals), got {}", n + 1, j.get_ref()),
                span(j),
            );
            ok = false;
            0
        }
    };
    let (front, rear, material) = (front?, rear?, material?);
    let body = |i: usize| -> Attachment {
        let name = names.iter().find(|(_, &k)| k == i).map(|(n, _)| n.to_string()).unwrap_or_default();
        bodies.get(&name).copied().unwrap_or_default()
    };
    ok.then(|| Crankshaft {
        name,
        material,
        journal_diameter: dj,
        journal_bore: dj_bore,
        journal_length: lj,
        throws,
        counterweights,
        front,
        rear,
        attachments: [body(front), body(rear)],
        elements_per_part,
        rigid_zone,
        bearing_stiffness,
        bearing_damping,
        thrust_journal,
        thrust_stiffness,
        thrust_damping,
        loss_factor,
        bearing_names: (1..=n + 1).map(|j| format!("mb{j}")).collect(),
        span: at,
    })
}

fn elastic_material(
    v: &mut Validator,
    r: &RawCrankshaft,
    materials: &UserMaterials,
    table: Option<std::ops::Range<usize>>,
) -> Option<Elastic> {
    let elastic = &materials.elastic;
    let direct =
        r.youngs_modulus.is_some() || r.shear_modulus.is_some() || r.poisson_ratio.is_some() || r.density.is_some();
    match (&r.material, direct) {
        (Some(m), true) => {
            v.push(EL, "material", "give either `material` or the moduli and density, not both", span(m));
            None
        }
        (Some(m), false) => {
            let name = m.get_ref();
            if let Some(e) = elastic.get(name).copied().or_else(|| material::built_in_elastic(name)) {
                return Some(e);
            }
            let msg = if materials.torsion.contains_key(name) {
                format!(
                    "material '{name}' has no Young's modulus: add youngs_modulus or poisson_ratio to its [[material]]"
                )
            } else if materials.declared.contains(name) {
                return None; // its own [[material]] error says why
            } else {
                let known: Vec<&str> = material::BUILT_IN_YOUNGS.iter().map(|m| m.0).collect();
                format!(
                    "unknown material '{name}' or one without `youngs_modulus` (a crankshaft needs E and G); known: {}{}",
                    known.join(", "),
                    if elastic.is_empty() { String::new() } else { format!(", {}", elastic.keys().cloned().collect::<Vec<_>>().join(", ")) }
                )
            };
            v.push(EL, "material", msg, span(m));
            None
        }
        (None, _) => {
            let at = table;
            let e = v.optional(&r.youngs_modulus, Quantity::Modulus, Rule::Positive, EL, "youngs_modulus");
            let g = v.optional(&r.shear_modulus, Quantity::Modulus, Rule::Positive, EL, "shear_modulus");
            let nu = v.optional(&r.poisson_ratio, Quantity::Dimensionless, Rule::Any, EL, "poisson_ratio");
            let rho = v.optional(&r.density, Quantity::Density, Rule::Positive, EL, "density");
            let g = match (e, g, nu) {
                (Some(_), Some(g), None) => Some(g),
                (Some(e), None, Some(nu)) if -1.0 < nu && nu <= 0.5 => Some(e / (2.0 * (1.0 + nu))),
                _ => None,
            };
            match (e, g, rho) {
                (Some(e), Some(g), Some(rho)) => Some(Elastic { youngs_modulus: e, shear_modulus: g, density: rho }),
                _ => {
                    v.push(
                        EL,
                        "youngs_modulus",
                        "missing material modulus: give `material` (e.g. \"steel\") or youngs_modulus with shear_modulus \
                         or poisson_ratio (-1 < nu <= 0.5), and density",
                        r.youngs_modulus.as_ref().and_then(span).or(at),
                    );
                    None
                }
            }
        }
    }
}

fn throw_angles(
    v: &mut Validator,
    r: &RawCrankshaft,
    cylinders: Option<usize>,
    at: Option<std::ops::Range<usize>>,
) -> Option<Vec<f64>> {
    let Some(list) = &r.throw_angles else {
        v.push(
            EL,
            "throw_angles",
            "missing; one angle per throw, e.g. [\"0 deg\", \"180 deg\", \"180 deg\", \"0 deg\"]",
            at,
        );
        return None;
    };
    let mut out = Vec::new();
    for a in list.get_ref() {
        out.push(v.quantity(a, Quantity::Angle, Rule::Any, EL, "throw_angles")?);
    }
    if out.is_empty() {
        v.push(EL, "throw_angles", "at least one throw is needed", span(list));
        return None;
    }
    if let Some(c) = cylinders {
        if c != out.len() {
            v.push(
                EL,
                "throw_angles",
                format!("{} throw angles for an engine with {c} throws: give one angle per throw", out.len()),
                span(list),
            );
            return None;
        }
    }
    Some(out)
}

fn end(
    v: &mut Validator,
    field: &Option<Spanned<String>>,
    key: &str,
    example: &str,
    names: &HashMap<&str, usize>,
    at: Option<std::ops::Range<usize>>,
) -> Option<usize> {
    let Some(f) = field else {
        v.push(EL, key, format!("missing; the [[inertia]] bolted there, e.g. \"{example}\""), at);
        return None;
    };
    let found = names.get(f.get_ref().as_str()).copied();
    if found.is_none() {
        v.push(
            EL,
            key,
            format!("'{}' is not an [[inertia]]; {key} names the inertia bolted to the crank there", f.get_ref()),
            span(f),
        );
    }
    found
}

fn overrides(v: &mut Validator, r: &RawCrankshaft, throws: &mut [Throw]) {
    let Some(list) = &r.throws else { return };
    let n = throws.len();
    for o in list.get_ref() {
        let ro = o.get_ref();
        let Some(k) = &ro.throw else {
            v.push(EL, "throws", "each entry needs `throw` (1 .. throws)", span(o));
            continue;
        };
        let i = *k.get_ref();
        if !(1..=n as i64).contains(&i) {
            v.push(EL, "throws", format!("throw must be 1 .. {n}, got {i}"), span(k));
            continue;
        }
        let t = &mut throws[i as usize - 1];
        let mut set = |x: &Option<Spanned<RawValue>>, field: &str, rule: Rule, slot: &mut f64| {
            if let Some(val) = x.as_ref().and_then(|x| v.quantity(x, Quantity::Length, rule, EL, field)) {
                *slot = val;
            }
        };
        set(&ro.pin_diameter, "throws.pin_diameter", Rule::Positive, &mut t.pin_diameter);
        set(&ro.pin_bore, "throws.pin_bore", Rule::NonNegative, &mut t.pin_bore);
        set(&ro.pin_length, "throws.pin_length", Rule::Positive, &mut t.pin_length);
        set(&ro.web_thickness, "throws.web_thickness", Rule::Positive, &mut t.web_thickness);
        set(&ro.web_width, "throws.web_width", Rule::Positive, &mut t.web_width);
        set(&ro.throw_radius, "throws.throw_radius", Rule::Positive, &mut t.radius);
    }
}

/// Bores inside their diameters, webs at least as wide as the pins, and a web left between the rigid
/// zones; `false` when a rule is broken.
fn geometry_rules(v: &mut Validator, r: &RawCrankshaft, dj: f64, dj_bore: f64, throws: &[Throw], zone: f64) -> bool {
    let mut ok = true;
    let field_span = |f: &Option<Spanned<RawValue>>| f.as_ref().and_then(span);
    if dj_bore >= dj {
        v.push(
            EL,
            "journal_bore",
            format!("{dj_bore} m is not smaller than journal_diameter {dj} m"),
            field_span(&r.journal_bore),
        );
        ok = false;
    }
    for (k, t) in throws.iter().enumerate() {
        let which = if throws.len() > 1 { format!(" (throw {})", k + 1) } else { String::new() };
        if t.pin_bore >= t.pin_diameter {
            v.push(
                EL,
                "pin_bore",
                format!("{} m is not smaller than pin_diameter {} m{which}", t.pin_bore, t.pin_diameter),
                field_span(&r.pin_bore),
            );
            ok = false;
        }
        if t.web_width < t.pin_diameter {
            v.push(
                EL,
                "web_width",
                format!(
                    "the web ({} m) is narrower than the pin it carries ({} m){which}",
                    t.web_width, t.pin_diameter
                ),
                field_span(&r.web_width),
            );
            ok = false;
        }
        let flexible = t.radius - zone * (dj + t.pin_diameter) / 2.0;
        if flexible <= 0.0 {
            v.push(
                EL,
                "throw_radius",
                format!(
                    "no web material between journal and pin{which}: the rigid zones (rigid_zone {zone} x (journal + pin \
                     radius) = {:.4} m) reach past the throw radius {} m; lower rigid_zone or check the radius",
                    zone * (dj + t.pin_diameter) / 2.0,
                    t.radius
                ),
                field_span(&r.throw_radius),
            );
            ok = false;
        }
    }
    ok
}

fn counterweights(v: &mut Validator, r: &RawCrankshaft, n: usize, ok: &mut bool) -> Vec<Counterweight> {
    let Some(list) = &r.counterweights else { return Vec::new() };
    let mut out = Vec::new();
    for c in list.get_ref() {
        let rc = c.get_ref();
        let at = span(c);
        let web = match &rc.web {
            Some(w) if (1..=2 * n as i64).contains(w.get_ref()) => Some(*w.get_ref() as usize - 1),
            Some(w) => {
                v.push(
                    EL,
                    "counterweights.web",
                    format!("must be 1 .. {} (two webs per throw), got {}", 2 * n, w.get_ref()),
                    span(w),
                );
                None
            }
            None => {
                v.push(
                    EL,
                    "counterweights.web",
                    "missing; the web (1 .. 2 x throws, front to rear) it sits on",
                    at.clone(),
                );
                None
            }
        };
        let mass = v.required(&rc.mass, Quantity::Mass, Rule::Positive, EL, "counterweights.mass", at.clone());
        let radius =
            v.required(&rc.radius, Quantity::Length, Rule::NonNegative, EL, "counterweights.radius", at.clone());
        let angle = v.required(&rc.angle, Quantity::Angle, Rule::Any, EL, "counterweights.angle", at.clone());
        match (web, mass, radius, angle) {
            (Some(web), Some(mass), Some(radius), Some(angle)) => out.push(Counterweight { web, mass, radius, angle }),
            _ => *ok = false,
        }
    }
    out
}
