//! A damper's silicone or rubber at its operating `temperature` (degC): a tuned damper's rubber softens
//! and damps differently when warm, a viscous damper's silicone thins. The catalogue data come as tables
//! over temperature (factors on the values given, which hold at the reference temperature) or, for the
//! silicone, as its viscosity-temperature coefficient.
//!
//! - Rubber: `temperatures` with `stiffness_temperature_factors` and optionally `loss_temperature_factors`,
//!   linear between the points and held beyond them (on `stiffness`, `loss_factor` and a rubber table's
//!   values alike: frequency and temperature are taken as separable).
//! - Silicone: `temperatures` with `viscosity_factors` (on the viscosity, or on `damping` when it is given
//!   directly), interpolated linearly in ln(factor) (viscosity falls about exponentially with temperature)
//!   and held beyond the ends; or `viscosity_temperature_coefficient` VTC = 1 - nu(98.9 degC) / nu(37.8 degC)
//!   (ASTM D341's points, about 0.6 for damper silicones), taken as an exponential law
//!   nu(T) = nu_ref (1 - VTC)^((T - T_ref) / 61.1 K) from `reference_temperature` (default 25 degC, where
//!   silicone grades are named).

use super::file::RawDamper;
use super::validate::{span, Rule, Validator};
use super::DamperKind;
use crate::units::Quantity;

/// Temperature span of the VTC's two points (98.9 - 37.8 degC), K.
const VTC_SPAN: f64 = 61.1;

/// Where silicone grades are named, degC.
const SILICONE_REFERENCE: f64 = 25.0;

/// What a damper's operating temperature changes: factors on its stiffness, loss factor and viscosity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Warmth {
    /// The operating temperature, degC.
    pub temperature: f64,
    /// Factor on the rubber's stiffness.
    pub stiffness: f64,
    /// Factor on the rubber's loss factor.
    pub loss: f64,
    /// Factor on the silicone's viscosity (and so on the damping).
    pub viscosity: f64,
}

/// Reads the temperature keys of a damper of `kind`: `Ok(None)` when it has no `temperature`,
/// `Err(())` after a reported problem (a temperature without a table or law, keys of another kind).
pub(super) fn read(v: &mut Validator, r: &RawDamper, el: &str, kind: Option<DamperKind>) -> Result<Option<Warmth>, ()> {
    refuse_other_kinds(v, r, el, kind)?;
    let t = v.optional(&r.temperature, Quantity::Temperature, Rule::Any, el, "temperature");
    if r.temperature.is_some() && t.is_none() {
        return Err(());
    }
    let mut w = Warmth { temperature: t.unwrap_or(f64::NAN), stiffness: 1.0, loss: 1.0, viscosity: 1.0 };
    let points = super::factors::Variable {
        key: ("temperatures", &r.temperatures),
        point: "temperature",
        quantity: Quantity::Temperature,
        rule: Rule::Any,
    };
    let given = match kind {
        Some(DamperKind::Tuned) => {
            let table = super::factors::table(
                v,
                el,
                points,
                ("stiffness_temperature_factors", &r.stiffness_temperature_factors),
                ("loss_temperature_factors", &r.loss_temperature_factors),
            )?;
            if let (Some(table), Some(t)) = (&table, t) {
                (w.stiffness, w.loss) = table.at(t);
            }
            table.is_some()
        }
        Some(DamperKind::Viscous) => silicone(v, r, el, points, t, &mut w)?,
        _ => false,
    };
    match (t, given) {
        (None, _) => Ok(None),
        (Some(_), true) => Ok(Some(w)),
        (Some(_), false) => {
            let what = match kind {
                Some(DamperKind::Viscous) => {
                    "`temperatures` with `viscosity_factors`, or the silicone's `viscosity_temperature_coefficient`"
                }
                _ => "`temperatures` with `stiffness_temperature_factors` (and `loss_temperature_factors`)",
            };
            v.push(el, "temperature", format!("a temperature needs {what}"), r.temperature.as_ref().and_then(span));
            Err(())
        }
    }
}

/// The silicone's viscosity factor at `t` into `w`; true when a table or a VTC is given.
fn silicone(
    v: &mut Validator,
    r: &RawDamper,
    el: &str,
    points: super::factors::Variable,
    t: Option<f64>,
    w: &mut Warmth,
) -> Result<bool, ()> {
    let table = super::factors::read(v, el, points, ("viscosity_factors", &r.viscosity_factors), None)?;
    let vtc = v.optional(
        &r.viscosity_temperature_coefficient,
        Quantity::Dimensionless,
        Rule::Positive,
        el,
        "viscosity_temperature_coefficient",
    );
    if r.viscosity_temperature_coefficient.is_some() && vtc.is_none() {
        return Err(());
    }
    let reference = v.optional(&r.reference_temperature, Quantity::Temperature, Rule::Any, el, "reference_temperature");
    match (table, vtc) {
        (Some(_), Some(_)) => {
            v.push(
                el,
                "viscosity_temperature_coefficient",
                "give the viscosity over temperature as `viscosity_factors` or as the VTC, not both",
                r.viscosity_temperature_coefficient.as_ref().and_then(span),
            );
            Err(())
        }
        (Some((at, factors, _)), None) => {
            if let Some(x) = &r.reference_temperature {
                v.push(
                    el,
                    "reference_temperature",
                    "only with `viscosity_temperature_coefficient` (the table's factors say where they are 1)",
                    span(x),
                );
                return Err(());
            }
            if let Some(t) = t {
                let ln: Vec<f64> = factors.iter().map(|f| f.ln()).collect();
                w.viscosity = super::coupling_mean::interpolate(&at, &ln, t).exp();
            }
            Ok(true)
        }
        (None, Some(vtc)) if vtc >= 1.0 => {
            v.push(
                el,
                "viscosity_temperature_coefficient",
                format!("VTC = 1 - nu(98.9 degC) / nu(37.8 degC) lies between 0 and 1, got {vtc}"),
                r.viscosity_temperature_coefficient.as_ref().and_then(span),
            );
            Err(())
        }
        (None, Some(vtc)) => {
            if let Some(t) = t {
                w.viscosity = viscosity_factor(vtc, reference.unwrap_or(SILICONE_REFERENCE), t);
            }
            Ok(true)
        }
        (None, None) => {
            if let Some(x) = &r.reference_temperature {
                v.push(el, "reference_temperature", "only with `viscosity_temperature_coefficient`", span(x));
                return Err(());
            }
            Ok(false)
        }
    }
}

/// nu(t) / nu(t_ref) of a silicone of viscosity-temperature coefficient `vtc` (degC both):
/// (1 - VTC)^((t - t_ref) / 61.1 K).
pub(crate) fn viscosity_factor(vtc: f64, t_ref: f64, t: f64) -> f64 {
    (1.0 - vtc).powf((t - t_ref) / VTC_SPAN)
}

/// The keys of one kind given on another.
fn refuse_other_kinds(v: &mut Validator, r: &RawDamper, el: &str, kind: Option<DamperKind>) -> Result<(), ()> {
    let rubber = [
        ("stiffness_temperature_factors", r.stiffness_temperature_factors.as_ref().map(|x| x.span())),
        ("loss_temperature_factors", r.loss_temperature_factors.as_ref().map(|x| x.span())),
    ];
    let silicone = [
        ("viscosity_factors", r.viscosity_factors.as_ref().map(|x| x.span())),
        ("viscosity_temperature_coefficient", r.viscosity_temperature_coefficient.as_ref().map(|x| x.span())),
        ("reference_temperature", r.reference_temperature.as_ref().map(|x| x.span())),
    ];
    let all = [
        ("temperature", r.temperature.as_ref().map(|x| x.span())),
        ("temperatures", r.temperatures.as_ref().map(|x| x.span())),
    ];
    let (refused, why): (Vec<_>, &str) = match kind {
        Some(DamperKind::Tuned) => (silicone.to_vec(), "a silicone's key: of a viscous damper only"),
        Some(DamperKind::Viscous) => (rubber.to_vec(), "a rubber's key: of a tuned damper only"),
        Some(DamperKind::Pendulum) => (
            rubber.iter().chain(&silicone).chain(&all).cloned().collect(),
            "a pendulum absorber has no silicone or rubber",
        ),
        None => (Vec::new(), ""),
    };
    let mut ok = true;
    for (key, at) in refused {
        if let Some(at) = at {
            v.push(el, key, why, Some(at));
            ok = false;
        }
    }
    ok.then_some(()).ok_or(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_vtc_law_passes_through_its_two_astm_points() {
        // VTC 0.6: nu(98.9) / nu(37.8) = 0.4 whatever the reference; 1 at the reference.
        let r = viscosity_factor(0.6, 25.0, 98.9) / viscosity_factor(0.6, 25.0, 37.8);
        assert!((r - 0.4).abs() < 1e-12, "{r}");
        assert_eq!(viscosity_factor(0.6, 25.0, 25.0), 1.0);
        assert!(viscosity_factor(0.6, 25.0, 80.0) < 1.0 && viscosity_factor(0.6, 25.0, 0.0) > 1.0);
    }
}
