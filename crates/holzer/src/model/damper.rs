//! What a `[[damper]]` adds beyond its ring, spring and coefficient: a viscous (Houdaille) damper's
//! damping from its gap geometry and silicone, and the heat data its checks use.

use toml::Spanned;

use super::file::{RawDamper, RawValue};
use super::validate::{span, Rule, Validator};
use super::DamperKind;
use crate::units::Quantity;

/// Density of damper silicone (PDMS), kg/m^3: the default that turns a kinematic viscosity into a dynamic
/// one (0.96..0.98 g/cm^3 for the grades used in dampers).
pub const SILICONE_DENSITY: f64 = 970.0;

/// The silicone film of a viscous damper: a cylindrical gap around the ring and, optionally, the two
/// annular gaps at its faces. Newtonian laminar Couette flow in each.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ViscousGap {
    /// Radius of the cylindrical gap (the ring's outer radius), m.
    pub radius: f64,
    /// Axial width of the ring at that radius, m.
    pub width: f64,
    /// Radial clearance of the cylindrical gap, m.
    pub radial_clearance: f64,
    /// The face gaps, each (inner radius m, outer radius m, axial clearance m) on both faces; `None`: faces
    /// not counted.
    pub faces: Option<(f64, f64, f64)>,
    /// Dynamic viscosity of the silicone, Pa s.
    pub viscosity: f64,
}

impl ViscousGap {
    /// The damping coefficient between ring and housing, N m s/rad: 2 pi mu R^3 b / h_r for the cylinder
    /// plus, for each of the two faces, pi mu (R_o^4 - R_i^4) / (2 h_a).
    pub fn damping(&self) -> f64 {
        use std::f64::consts::PI;
        let mu = self.viscosity;
        let cylinder = 2.0 * PI * mu * self.radius.powi(3) * self.width / self.radial_clearance;
        let faces = self.faces.map_or(0.0, |(ri, ro, h)| 2.0 * PI * mu * (ro.powi(4) - ri.powi(4)) / (2.0 * h));
        cylinder + faces
    }
}

/// A centrifugal pendulum absorber's inertia about the axis and tuning order: (`ring_inertia`, `order`)
/// as given, or from a point mass `mass` on a pendulum of `length` r pivoted at `pivot_radius` c:
/// J_a = m (c + r)^2, n = sqrt(c / r). `Err(())` after a reported problem.
pub(super) fn pendulum(
    v: &mut Validator,
    r: &RawDamper,
    el: &str,
    at: Option<std::ops::Range<usize>>,
) -> Result<(f64, f64), ()> {
    let given = (r.mass.is_some(), r.pivot_radius.is_some(), r.length.is_some());
    match (&r.ring_inertia, &r.order, given) {
        (Some(j), Some(n), (false, false, false)) => {
            let j = v.quantity(j, Quantity::Inertia, Rule::Positive, el, "ring_inertia");
            let n = v.quantity(n, Quantity::Dimensionless, Rule::Positive, el, "order");
            j.zip(n).ok_or(())
        }
        (None, None, (true, true, true)) => {
            let m = v.required(&r.mass, Quantity::Mass, Rule::Positive, el, "mass", at.clone());
            let c = v.required(&r.pivot_radius, Quantity::Length, Rule::Positive, el, "pivot_radius", at.clone());
            let l = v.required(&r.length, Quantity::Length, Rule::Positive, el, "length", at.clone());
            match (m, c, l) {
                (Some(m), Some(c), Some(l)) => Ok((m * (c + l).powi(2), (c / l).sqrt())),
                _ => Err(()),
            }
        }
        _ => {
            v.push(
                el,
                "order",
                "a pendulum absorber needs `ring_inertia` (kg m^2, its inertia about the axis) and `order` (its \
                 tuning order, > 0), or `mass`, `pivot_radius` and `length` of its pendulum",
                at,
            );
            Err(())
        }
    }
}

/// A viscous damper's silicone elasticity: `maxwell_stiffness` (N m/rad) as given, or from the silicone's
/// `shear_modulus` G with a gap: the gap's geometric factor kappa = c / mu gives k = kappa G (the same
/// shear flow carries the elastic stress). `Ok(None)` for a plain dashpot; `Err(())` after a reported
/// problem.
pub(super) fn maxwell(v: &mut Validator, r: &RawDamper, el: &str, gap: Option<&ViscousGap>) -> Result<Option<f64>, ()> {
    match (&r.maxwell_stiffness, &r.shear_modulus, gap) {
        (None, None, _) => Ok(None),
        (Some(k), None, _) => {
            v.quantity(k, Quantity::Stiffness, Rule::Positive, el, "maxwell_stiffness").map(Some).ok_or(())
        }
        (None, Some(g), Some(gap)) => {
            let g = v.quantity(g, Quantity::Modulus, Rule::Positive, el, "shear_modulus").ok_or(())?;
            Ok(Some(gap.damping() / gap.viscosity * g))
        }
        (None, Some(g), None) => {
            v.push(
                el,
                "shear_modulus",
                "the silicone's shear modulus needs the gap it fills (gap_radius, ...)",
                span(g),
            );
            Err(())
        }
        (Some(k), Some(_), _) => {
            v.push(
                el,
                "maxwell_stiffness",
                "give `maxwell_stiffness` or the silicone's `shear_modulus`, not both",
                span(k),
            );
            Err(())
        }
    }
}

/// A tuned damper's rubber over frequency: `frequencies` (Hz, strictly increasing), `stiffness_factors`
/// (on `stiffness`, > 0) and optionally `loss_factors` (tan delta at each frequency, >= 0; default the
/// damper's `loss_factor`). `Ok(None)` without a table, `Err(())` after a reported problem.
pub(super) fn rubber(
    v: &mut Validator,
    r: &RawDamper,
    el: &str,
    eta: f64,
) -> Result<Option<(Vec<f64>, Vec<f64>, Vec<f64>)>, ()> {
    let (f, s) = match (&r.frequencies, &r.stiffness_factors) {
        (None, None) => {
            if let Some(l) = &r.loss_factors {
                v.push(el, "loss_factors", "needs `frequencies` and `stiffness_factors`", span(l));
                return Err(());
            }
            return Ok(None);
        }
        (Some(f), Some(s)) => (f, s),
        (f, s) => {
            let at = f.as_ref().map(|x| x.span()).or(s.as_ref().map(|x| x.span()));
            v.push(el, "frequencies", "a rubber table needs both `frequencies` (Hz) and `stiffness_factors`", at);
            return Err(());
        }
    };
    let list = |v: &mut Validator, l: &Spanned<Vec<Spanned<RawValue>>>, q, rule, field| -> Option<Vec<f64>> {
        let vals: Vec<Option<f64>> = l.get_ref().iter().map(|x| v.quantity(x, q, rule, el, field)).collect();
        vals.into_iter().collect()
    };
    let hz = list(v, f, Quantity::Frequency, Rule::Positive, "frequencies").ok_or(())?;
    let k = list(v, s, Quantity::Dimensionless, Rule::Positive, "stiffness_factors").ok_or(())?;
    let eta = match &r.loss_factors {
        Some(l) => list(v, l, Quantity::Dimensionless, Rule::NonNegative, "loss_factors").ok_or(())?,
        None => vec![eta; hz.len()],
    };
    if let Some(i) = (1..hz.len()).find(|&i| hz[i] <= hz[i - 1]) {
        v.push(
            el,
            "frequencies",
            format!("must increase strictly, but {} Hz follows {} Hz", hz[i], hz[i - 1]),
            span(f),
        );
        return Err(());
    }
    if k.len() != hz.len() || eta.len() != hz.len() {
        v.push(
            el,
            "stiffness_factors",
            format!(
                "needs one value per frequency ({} frequencies, {} stiffness factors, {} loss factors)",
                hz.len(),
                k.len(),
                eta.len()
            ),
            span(s),
        );
        return Err(());
    }
    Ok(Some((hz, k, eta)))
}

/// What a damper's kind adds beyond ring, spring and coefficient, each `Err(())` after a reported
/// problem; the keys of the other kinds are refused.
pub(super) struct KindData {
    /// A pendulum's (J_a, n).
    pub pendulum: Option<Result<(f64, f64), ()>>,
    /// A viscous damper's silicone gap.
    pub gap: Result<Option<ViscousGap>, ()>,
    /// A viscous damper's Maxwell stiffness, N m/rad.
    pub maxwell: Result<Option<f64>, ()>,
    /// A tuned damper's rubber table.
    pub rubber: Result<Option<(Vec<f64>, Vec<f64>, Vec<f64>)>, ()>,
}

/// Reads the [`KindData`] of a damper of `kind` (`eta` its loss factor, the rubber table's default).
pub(super) fn kind_data(
    v: &mut Validator,
    r: &RawDamper,
    el: &str,
    kind: Option<DamperKind>,
    at: Option<std::ops::Range<usize>>,
    eta: f64,
) -> KindData {
    let (el, d_span) = (el.to_string(), at);
    let pendulum = match kind {
        Some(DamperKind::Pendulum) => Some(pendulum(v, r, &el, d_span.clone())),
        _ => {
            for (key, x) in
                [("order", &r.order), ("mass", &r.mass), ("pivot_radius", &r.pivot_radius), ("length", &r.length)]
            {
                if let Some(x) = x {
                    v.push(&el, key, "a key of a pendulum absorber (type = \"pendulum\") only", span(x));
                }
            }
            None
        }
    };
    let gap = match kind {
        Some(DamperKind::Viscous) => gap(v, r, &el, d_span.clone()),
        _ => {
            if let Some(x) =
                [&r.gap_radius, &r.radial_clearance, &r.viscosity, &r.kinematic_viscosity].into_iter().flatten().next()
            {
                v.push(&el, "gap_radius", "the silicone gap keys belong to a viscous damper", span(x));
            }
            Ok(None)
        }
    };
    let maxwell = match kind {
        Some(DamperKind::Viscous) => maxwell(v, r, &el, gap.as_ref().ok().and_then(|g| g.as_ref())),
        _ => {
            for (key, x) in [("maxwell_stiffness", &r.maxwell_stiffness), ("shear_modulus", &r.shear_modulus)] {
                if let Some(x) = x {
                    v.push(&el, key, "the silicone's elasticity belongs to a viscous damper", span(x));
                }
            }
            Ok(None)
        }
    };
    let rubber = match kind {
        Some(DamperKind::Tuned) => rubber(v, r, &el, eta),
        _ => {
            for (key, x) in [
                ("frequencies", &r.frequencies),
                ("stiffness_factors", &r.stiffness_factors),
                ("loss_factors", &r.loss_factors),
            ] {
                if let Some(x) = x {
                    v.push(&el, key, "a rubber table belongs to a tuned damper", span(x));
                }
            }
            Ok(None)
        }
    };
    KindData { pendulum, gap, maxwell, rubber }
}

/// A damper's heat data: what it may dissipate, and how warm its ring gets.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct DamperHeat {
    /// Permissible continuous dissipated power, W.
    pub power_allowed: Option<f64>,
    /// Heat transfer coefficient from the damper's surface to its surroundings, W/(m^2 K).
    pub heat_transfer: Option<f64>,
    /// Surface that transfers the heat, m^2.
    pub surface_area: Option<f64>,
    /// Temperature of the surroundings, degC.
    pub ambient_temperature: Option<f64>,
    /// Permissible ring (silicone, rubber) temperature, degC.
    pub max_temperature: Option<f64>,
}

impl DamperHeat {
    /// (ambient degC, permissible degC, h A in W/K) when the steady ring temperature can be formed:
    /// T = T_amb + P / (h A).
    pub fn temperature_model(&self) -> Option<(f64, f64, f64)> {
        Some((self.ambient_temperature?, self.max_temperature?, self.heat_transfer? * self.surface_area?))
    }

    /// The steady ring temperature at mean dissipated power `p` (W), degC.
    pub fn ring_temperature(&self, p: f64) -> Option<f64> {
        self.temperature_model().map(|(t, _, ha)| t + p / ha)
    }
}

/// The heat keys of a damper (all optional; the temperature keys come as a set).
pub(super) fn heat(
    v: &mut Validator,
    r: &RawDamper,
    el: &str,
    at: Option<std::ops::Range<usize>>,
) -> Option<DamperHeat> {
    let h = DamperHeat {
        power_allowed: v.optional(&r.power_allowed, Quantity::Power, Rule::Positive, el, "power_allowed"),
        heat_transfer: v.optional(&r.heat_transfer, Quantity::HeatTransfer, Rule::Positive, el, "heat_transfer"),
        surface_area: v.optional(&r.surface_area, Quantity::Area, Rule::Positive, el, "surface_area"),
        ambient_temperature: v.optional(
            &r.ambient_temperature,
            Quantity::Temperature,
            Rule::Any,
            el,
            "ambient_temperature",
        ),
        max_temperature: v.optional(&r.max_temperature, Quantity::Temperature, Rule::Any, el, "max_temperature"),
    };
    let set = [&r.heat_transfer, &r.surface_area, &r.ambient_temperature, &r.max_temperature];
    let given = set.iter().filter(|x| x.is_some()).count();
    if given > 0 && given < set.len() {
        v.push(
            el,
            "heat_transfer",
            "the ring temperature needs all of `heat_transfer` (W/(m^2 K)), `surface_area` (m^2), \
             `ambient_temperature` and `max_temperature` (degC)",
            at,
        );
        return None;
    }
    if let (Some(a), Some(m)) = (h.ambient_temperature, h.max_temperature) {
        if m <= a {
            v.push(
                el,
                "max_temperature",
                format!("must be above the ambient temperature ({a} degC), got {m} degC"),
                r.max_temperature.as_ref().and_then(span),
            );
            return None;
        }
    }
    (h != DamperHeat::default()).then_some(h)
}

/// The gap keys of a viscous damper, or `Ok(None)` when none is given; `Err(())` after a reported problem.
pub(super) fn gap(
    v: &mut Validator,
    r: &RawDamper,
    el: &str,
    at: Option<std::ops::Range<usize>>,
) -> Result<Option<ViscousGap>, ()> {
    let keys: [(&str, &Option<Spanned<RawValue>>); 9] = [
        ("gap_radius", &r.gap_radius),
        ("gap_width", &r.gap_width),
        ("radial_clearance", &r.radial_clearance),
        ("face_inner_radius", &r.face_inner_radius),
        ("face_outer_radius", &r.face_outer_radius),
        ("axial_clearance", &r.axial_clearance),
        ("viscosity", &r.viscosity),
        ("kinematic_viscosity", &r.kinematic_viscosity),
        ("density", &r.density),
    ];
    if keys.iter().all(|(_, x)| x.is_none()) {
        return Ok(None);
    }
    let len = |v: &mut Validator, x, f| v.required(x, Quantity::Length, Rule::Positive, el, f, at.clone());
    let radius = len(v, &r.gap_radius, "gap_radius");
    let width = len(v, &r.gap_width, "gap_width");
    let clearance = len(v, &r.radial_clearance, "radial_clearance");
    let faces = match (&r.face_inner_radius, &r.face_outer_radius, &r.axial_clearance) {
        (None, None, None) => Some(None),
        (Some(_), Some(_), Some(_)) => {
            let ri = v.optional(&r.face_inner_radius, Quantity::Length, Rule::NonNegative, el, "face_inner_radius");
            let ro = len(v, &r.face_outer_radius, "face_outer_radius");
            let h = len(v, &r.axial_clearance, "axial_clearance");
            match (ri, ro, h) {
                (Some(ri), Some(ro), Some(h)) if ri < ro => Some(Some((ri, ro, h))),
                (Some(ri), Some(ro), Some(_)) => {
                    v.push(
                        el,
                        "face_inner_radius",
                        format!("must be below face_outer_radius ({ro} m), got {ri} m"),
                        at.clone(),
                    );
                    None
                }
                _ => None,
            }
        }
        _ => {
            v.push(
                el,
                "axial_clearance",
                "the face gaps need all of `face_inner_radius`, `face_outer_radius` and `axial_clearance`",
                at.clone(),
            );
            None
        }
    };
    let viscosity = match (&r.viscosity, &r.kinematic_viscosity) {
        (Some(mu), None) => {
            if let Some(d) = &r.density {
                v.push(el, "density", "only with `kinematic_viscosity`", span(d));
            }
            v.quantity(mu, Quantity::Viscosity, Rule::Positive, el, "viscosity")
        }
        (None, Some(nu)) => {
            let nu = v.quantity(nu, Quantity::KinematicViscosity, Rule::Positive, el, "kinematic_viscosity");
            let rho = v.optional(&r.density, Quantity::Density, Rule::Positive, el, "density");
            nu.map(|nu| nu * rho.unwrap_or(SILICONE_DENSITY))
        }
        (Some(mu), Some(_)) => {
            v.push(el, "viscosity", "give `viscosity` (Pa s) or `kinematic_viscosity` (cSt), not both", span(mu));
            None
        }
        (None, None) => {
            v.push(
                el,
                "viscosity",
                "the gap needs the silicone's `viscosity` (Pa s) or `kinematic_viscosity` (cSt, with `density`)",
                at.clone(),
            );
            None
        }
    };
    match (radius, width, clearance, faces, viscosity) {
        (Some(radius), Some(width), Some(radial_clearance), Some(faces), Some(viscosity)) => {
            Ok(Some(ViscousGap { radius, width, radial_clearance, faces, viscosity }))
        }
        _ => Err(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_gap_damping_is_the_couette_shear_of_cylinder_and_faces() {
        // Hand values: R 0.15 m, b 0.05 m, h 1 mm, 10,000 cSt silicone (9.7 Pa s):
        // cylinder 2 pi 9.7 0.15^3 0.05 / 1e-3 = 10.28479 N m s/rad; faces 0.10..0.15 m at 1 mm:
        // 2 x pi 9.7 (0.15^4 - 0.10^4) / 2e-3 = 12.37984 N m s/rad.
        let mut g = ViscousGap { radius: 0.15, width: 0.05, radial_clearance: 1e-3, faces: None, viscosity: 9.7 };
        assert!((g.damping() - 10.28479).abs() < 1e-5, "{}", g.damping());
        g.faces = Some((0.10, 0.15, 1e-3));
        assert!((g.damping() - 10.28479 - 12.37984).abs() < 1e-5, "{}", g.damping());
        let h = DamperHeat {
            heat_transfer: Some(50.0),
            surface_area: Some(0.2),
            ambient_temperature: Some(60.0),
            max_temperature: Some(100.0),
            ..Default::default()
        };
        assert_eq!(h.ring_temperature(300.0), Some(90.0));
    }
}
