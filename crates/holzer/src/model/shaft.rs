//! `[[shaft]]`: stiffness from a value, a compliance or sections of a material; own inertia, segments,
//! loss factor; read into [`Shaft`] in SI units.

use std::collections::HashMap;

use toml::Spanned;

use super::file::RawShaft;
use super::validate::{element_label, ends, name_ok, span, Rule, Validator, MAX_SEGMENTS};
use super::{material, End, Material, Section, Shaft, ShaftGeometry, GROUND};
use crate::units::Quantity;

pub(super) fn shaft(
    v: &mut Validator,
    s: &Spanned<RawShaft>,
    k: usize,
    names: &HashMap<&str, usize>,
    materials: &HashMap<String, Material>,
) -> Option<Shaft> {
    let r = s.get_ref();
    let el = element_label("shaft", k, &r.name, &r.between);
    let el_span = span(s);
    if let Some(n) = &r.name {
        name_ok(v, n, &el);
    }
    let ends = ends(v, &r.between, &el, el_span.clone(), names, true);
    let damping = v.optional(&r.damping, Quantity::Damping, Rule::NonNegative, &el, "damping").unwrap_or(0.0);
    let segments = match &r.segments {
        None => 1,
        Some(n) if (1..=MAX_SEGMENTS).contains(n.get_ref()) => *n.get_ref() as usize,
        Some(n) => {
            v.push(
                &el,
                "segments",
                format!("must be an integer from 1 to {MAX_SEGMENTS}, got {}", n.get_ref()),
                span(n),
            );
            1
        }
    };

    let given = [r.stiffness.is_some(), r.compliance.is_some(), r.sections.is_some()];
    if given.iter().filter(|&&g| g).count() != 1 {
        let msg = if given.iter().any(|&g| g) {
            "give only one of `stiffness`, `compliance` or `sections` (geometry)"
        } else {
            "missing stiffness: give `stiffness` (N m/rad), `compliance` (rad/(N m)) or `sections` with a material"
        };
        // Point at the last of those given (the one in excess), else at the shaft.
        let last = [
            r.stiffness.as_ref().map(|x| x.span()),
            r.compliance.as_ref().map(|x| x.span()),
            r.sections.as_ref().map(|x| x.span()),
        ]
        .into_iter()
        .flatten()
        .max_by_key(|sp| sp.start);
        v.push(&el, "stiffness", msg, last.or(el_span));
        return None;
    }

    let (stiffness, own_inertia, geometry) = if let Some(secs) = &r.sections {
        for (field, val) in [("stiffness", &r.stiffness), ("inertia", &r.inertia)] {
            if let Some(x) = val {
                v.push(&el, field, "not allowed with `sections`: it follows from the geometry", span(x));
            }
        }
        let geometry = geometry(v, r, secs, &el, materials)?;
        let l = geometry.length();
        (1.0 / geometry.compliance_between(0.0, l), geometry.inertia_between(0.0, l), Some(geometry))
    } else {
        for (field, present) in [
            ("material", r.material.as_ref().map(|m| m.span())),
            ("shear_modulus", r.shear_modulus.as_ref().map(|m| m.span())),
            ("density", r.density.as_ref().map(|m| m.span())),
        ] {
            if let Some(sp) = present {
                v.push(&el, field, "only used with `sections` (a shaft from geometry)", Some(sp));
            }
        }
        let k = match (&r.stiffness, &r.compliance) {
            (Some(x), _) => v.quantity(x, Quantity::Stiffness, Rule::Positive, &el, "stiffness"),
            (_, Some(x)) => v.quantity(x, Quantity::Compliance, Rule::Positive, &el, "compliance").map(|c| 1.0 / c),
            _ => None,
        };
        let j = v.optional(&r.inertia, Quantity::Inertia, Rule::NonNegative, &el, "inertia").unwrap_or(0.0);
        (k?, j, None)
    };
    if !stiffness.is_finite() || stiffness <= 0.0 {
        v.push(
            &el,
            "stiffness",
            format!("the resulting stiffness {stiffness} N m/rad is not positive and finite"),
            el_span,
        );
        return None;
    }
    let loss_factor = super::dynamics::loss_factor(v, &r.loss_factor, &r.dynamic_magnifier, &el);
    let ends = ends?;
    let name = match &r.name {
        Some(n) => n.get_ref().clone(),
        None => format!("{}-{}", end_label(ends[0], names), end_label(ends[1], names)),
    };
    Some(Shaft { name, ends, stiffness, damping, own_inertia, geometry, segments, loss_factor, span: span(s) })
}

pub(super) fn end_label(e: End, names: &HashMap<&str, usize>) -> String {
    match e {
        End::Ground => GROUND.to_string(),
        End::Node(i) => names.iter().find(|(_, &j)| j == i).map(|(n, _)| n.to_string()).unwrap_or_default(),
    }
}

fn geometry(
    v: &mut Validator,
    r: &RawShaft,
    secs: &Spanned<Vec<Spanned<super::file::RawSection>>>,
    el: &str,
    materials: &HashMap<String, Material>,
) -> Option<ShaftGeometry> {
    let material = match (&r.material, &r.shear_modulus, &r.density) {
        (Some(m), None, None) => {
            let name = m.get_ref();
            match materials.get(name).copied().or_else(|| material::built_in(name)) {
                Some(mat) => Some(mat),
                None => {
                    let mut known: Vec<&str> = material::BUILT_IN.iter().map(|m| m.0).collect();
                    known.extend(materials.keys().map(|s| s.as_str()));
                    v.push(el, "material", format!("unknown material '{name}'; known: {}", known.join(", ")), span(m));
                    None
                }
            }
        }
        (None, Some(g), Some(rho)) => {
            let g = v.quantity(g, Quantity::Modulus, Rule::Positive, el, "shear_modulus");
            let rho = v.quantity(rho, Quantity::Density, Rule::NonNegative, el, "density");
            Some(Material { shear_modulus: g?, density: rho? })
        }
        (None, _, _) => {
            v.push(
                el,
                "material",
                "a shaft from `sections` needs `material` or both `shear_modulus` and `density`",
                Some(secs.span()),
            );
            None
        }
        (Some(m), _, _) => {
            v.push(el, "material", "give either `material` or `shear_modulus` and `density`, not both", span(m));
            None
        }
    };
    if secs.get_ref().is_empty() {
        v.push(el, "sections", "must list at least one section", span(secs));
        return None;
    }
    let mut sections = Vec::new();
    for (i, s) in secs.get_ref().iter().enumerate() {
        let rs = s.get_ref();
        let f = |name: &str| format!("sections[{i}].{name}");
        let length = v.required(&rs.length, Quantity::Length, Rule::Positive, el, &f("length"), span(s));
        let outer = v.required(&rs.outer_diameter, Quantity::Length, Rule::Positive, el, &f("outer_diameter"), span(s));
        let inner = v.optional(&rs.inner_diameter, Quantity::Length, Rule::NonNegative, el, &f("inner_diameter"));
        if let (Some(length), Some(outer)) = (length, outer) {
            let inner = inner.unwrap_or(0.0);
            if inner >= outer {
                let at = rs.inner_diameter.as_ref().map(|x| x.span());
                v.push(
                    el,
                    &f("inner_diameter"),
                    format!("must be less than the outer diameter ({inner} m >= {outer} m)"),
                    at,
                );
                continue;
            }
            sections.push(Section { length, outer_diameter: outer, inner_diameter: inner });
        }
    }
    let m = material?;
    (sections.len() == secs.get_ref().len()).then_some(ShaftGeometry {
        shear_modulus: m.shear_modulus,
        density: m.density,
        sections,
    })
}
