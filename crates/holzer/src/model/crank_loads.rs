//! What the main-bearing loads (`holzer bearings`) take besides the cylinders, in SI units:
//! `[[overhung_load]]`, a constant force beyond an end main (a belt's pull on the pulley, the weight of a
//! flywheel or damper), and `[[counterweight]]`, a rigid crank's counterweights ([`ThrowCounterweight`];
//! a `[crankshaft]` gives its own).

use serde::Deserialize;
use toml::Spanned;

use super::file::RawValue;
use super::validate::{span, Rule, Validator};
use crate::units::Quantity;

/// Standard gravity, m/s^2: a `mass` weighs m g.
pub const GRAVITY: f64 = 9.80665;

/// `[[overhung_load]]` as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawOverhungLoad {
    pub name: Option<Spanned<String>>,
    pub end: Option<Spanned<String>>,
    pub overhang: Option<Spanned<RawValue>>,
    pub span: Option<Spanned<RawValue>>,
    pub force_x: Option<Spanned<RawValue>>,
    pub force_y: Option<Spanned<RawValue>>,
    pub mass: Option<Spanned<RawValue>>,
}

/// Which end of the crankshaft a load hangs beyond.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum End {
    /// Beyond the first main (the nose: pulley, damper).
    Front,
    /// Beyond the last main (the flange: flywheel).
    Rear,
}

/// A constant force beyond an end main, block frame, SI units.
#[derive(Clone, Debug, PartialEq)]
pub struct OverhungLoad {
    /// Unique among the overhung loads; default `overhung<k>`.
    pub name: String,
    /// The end it hangs beyond.
    pub end: End,
    /// Axial distance from the end main's centre outward to the load's plane, m (>= 0).
    pub overhang: f64,
    /// Distance from the end main to its neighbour, m; `None`: the `[crankshaft]`'s own span.
    pub span: Option<f64>,
    /// The force on the crankshaft, block frame (x along bank A's cylinder axis toward the head, y in the
    /// direction the pin moves at TDC), N: `force_x`, `force_y` plus the weight m g along -x of `mass`
    /// (an upright engine).
    pub force: [f64; 2],
}

/// Reads the overhung loads; `crankshaft` says whether the model has a `[crankshaft]` (which gives the
/// span), `engine` whether it has an `[engine]` (whose mains they load).
pub(super) fn overhung_loads(
    v: &mut Validator,
    raw: &[Spanned<RawOverhungLoad>],
    engine: bool,
    crankshaft: bool,
) -> Vec<OverhungLoad> {
    let mut out: Vec<OverhungLoad> = Vec::new();
    for (k, item) in raw.iter().enumerate() {
        let r = item.get_ref();
        let name = r.name.as_ref().map_or(format!("overhung{}", k + 1), |n| n.get_ref().clone());
        let el = format!("overhung_load '{name}'");
        let at = span(item);
        if !engine {
            v.push(&el, "end", "an overhung load needs an [engine]: it loads the main bearings", at.clone());
            continue;
        }
        let end = match r.end.as_ref().map(|e| (e.get_ref().as_str(), span(e))) {
            Some(("front", _)) => Some(End::Front),
            Some(("rear", _)) => Some(End::Rear),
            Some((other, sp)) => {
                v.push(&el, "end", format!("unknown end '{other}'; expected \"front\" or \"rear\""), sp);
                None
            }
            None => {
                v.push(
                    &el,
                    "end",
                    "missing; expected \"front\" (beyond main 1) or \"rear\" (beyond the last)",
                    at.clone(),
                );
                None
            }
        };
        let overhang = v.required(&r.overhang, Quantity::Length, Rule::NonNegative, &el, "overhang", at.clone());
        let span_m = match (&r.span, crankshaft) {
            (Some(s), _) => v.quantity(s, Quantity::Length, Rule::Positive, &el, "span").map(Some),
            (None, true) => Some(None),
            (None, false) => {
                let msg = "missing; expected the distance from the end main to its neighbour in m (a [crankshaft] \
                           gives it)";
                v.push(&el, "span", msg, at.clone());
                None
            }
        };
        let fx = v.optional(&r.force_x, Quantity::Force, Rule::Any, &el, "force_x");
        let fy = v.optional(&r.force_y, Quantity::Force, Rule::Any, &el, "force_y");
        let mass = v.optional(&r.mass, Quantity::Mass, Rule::NonNegative, &el, "mass");
        if r.force_x.is_none() && r.force_y.is_none() && r.mass.is_none() {
            v.push(
                &el,
                "force_x",
                "no load; give `force_x`, `force_y` (N, block frame) and/or `mass` (kg)",
                at.clone(),
            );
            continue;
        }
        let given = |raw: &Option<Spanned<RawValue>>, x: Option<f64>| raw.is_none() || x.is_some();
        if !(given(&r.force_x, fx) && given(&r.force_y, fy) && given(&r.mass, mass)) {
            continue;
        }
        let force = [fx.unwrap_or(0.0) - mass.unwrap_or(0.0) * GRAVITY, fy.unwrap_or(0.0)];
        if let (Some(end), Some(overhang), Some(span)) = (end, overhang, span_m) {
            if out.iter().any(|o| o.name == name) {
                v.push(&el, "name", format!("'{name}' is used by another overhung load"), at.clone());
                continue;
            }
            out.push(OverhungLoad { name, end, overhang, span, force });
        }
    }
    out
}

/// `[[counterweight]]` as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawCounterweight {
    pub throw: Option<Spanned<i64>>,
    pub mass: Option<Spanned<RawValue>>,
    pub radius: Option<Spanned<RawValue>>,
    pub angle: Option<Spanned<RawValue>>,
}

/// A counterweight of a throw, as the main-bearing loads see it: its centrifugal force m r omega^2 at an
/// angle from the throw's pin, in the throw's mid-plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThrowCounterweight {
    /// The throw, from 0 (front to rear, as the engine's throws).
    pub throw: usize,
    /// Mass times the radius of its centre of gravity, kg m.
    pub mass_radius: f64,
    /// Angle of its centre of gravity from the throw's pin, in the direction of rotation, rad (pi: opposite
    /// the pin).
    pub angle: f64,
}

/// Reads `[[counterweight]]`; `throws` is the engine's number of throws (`None` without an engine).
pub(super) fn counterweights(
    v: &mut Validator,
    raw: &[Spanned<RawCounterweight>],
    throws: Option<usize>,
    crankshaft: bool,
) -> Vec<ThrowCounterweight> {
    let mut out = Vec::new();
    for (k, item) in raw.iter().enumerate() {
        let (r, at) = (item.get_ref(), span(item));
        let el = format!("counterweight #{}", k + 1);
        if crankshaft {
            let msg = "the model has a [crankshaft]: give its counterweights there (`counterweights`, on a web)";
            v.push(&el, "throw", msg, at);
            continue;
        }
        let throw = match (&r.throw, throws) {
            (_, None) => {
                v.push(&el, "throw", "a counterweight needs an [engine]: it sits on one of its throws", at.clone());
                None
            }
            (None, Some(_)) => {
                v.push(&el, "throw", "missing; expected the throw it sits on, 1 .. throws", at.clone());
                None
            }
            (Some(t), Some(n)) => {
                let i = *t.get_ref();
                if i >= 1 && i as usize <= n {
                    Some(i as usize - 1)
                } else {
                    v.push(&el, "throw", format!("must be 1 .. {n} (the engine's throws), got {i}"), span(t));
                    None
                }
            }
        };
        let mass = v.required(&r.mass, Quantity::Mass, Rule::Positive, &el, "mass", at.clone());
        let radius = v.required(&r.radius, Quantity::Length, Rule::NonNegative, &el, "radius", at.clone());
        let angle = v.required(&r.angle, Quantity::Angle, Rule::Any, &el, "angle", at.clone());
        if let (Some(throw), Some(m), Some(rad), Some(angle)) = (throw, mass, radius, angle) {
            out.push(ThrowCounterweight { throw, mass_radius: m * rad, angle });
        }
    }
    out
}

/// A `[crankshaft]`'s counterweights as the rigid crank's loads see them: each at its throw's mid-plane
/// (webs 2k and 2k + 1 belong to throw k), its angle taken from the throw's pin.
pub fn from_crankshaft(c: &super::crankshaft::Crankshaft) -> Vec<ThrowCounterweight> {
    c.counterweights
        .iter()
        .map(|w| {
            let throw = w.web / 2;
            ThrowCounterweight { throw, mass_radius: w.mass * w.radius, angle: w.angle - c.throws[throw].angle }
        })
        .collect()
}
