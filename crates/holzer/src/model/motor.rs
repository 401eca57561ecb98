//! `[[excitation]] kind = "motor"`: the torque ripple of an inverter-fed induction motor, expanded into
//! harmonic [`TorqueSource`]s on its rotor.
//!
//! A motor of `pole_pairs` p turning at n with slip s is fed at the supply frequency f_s = p n / (60 (1 -
//! s)). A six-pulse inverter's 5th and 7th (generally 6k -+ 1) current harmonics make torque pulsations
//! at 6k f_s; an asymmetric rotor (a broken bar, eccentricity) pulsates at twice the slip frequency,
//! 2 s f_s (both as in the drive and motor-diagnostics literature, e.g. Mohan, Undeland and Robbins,
//! Power Electronics, ch. 14; Thomson and Fenger, IEEE Industry Applications Magazine 7 (4), 2001:
//! recalled, not checked against the texts here). Per revolution of the rotor these are the orders
//! h p / (1 - s) (h = 6, 12, ...) and 2 s p / (1 - s). holzer takes the slip as constant (its rated value
//! for a loaded motor; 0 for a synchronous or field-oriented drive that holds f_s = p n / 60), so the
//! orders do not move with load; the amplitudes are given per harmonic, constant over speed. The sources
//! act like any `[[excitation]]` in the forced response, the Campbell diagram and `holzer simulate`.

use toml::Spanned;

use super::file::{RawExcitation, RawValue};
use super::validate::{span, Rule, Validator};
use super::{Scaling, TorqueSource};
use crate::units::Quantity;

/// Multiples of the supply frequency when `harmonics` is not given.
pub const DEFAULT_HARMONICS: [f64; 2] = [6.0, 12.0];

/// The harmonic sources of one motor excitation `r` (called `el`, named `name`) at node `at`; `None` after
/// a reported error.
pub(super) fn sources(
    v: &mut Validator,
    r: &RawExcitation,
    el: &str,
    name: &str,
    at: usize,
    whole: Option<std::ops::Range<usize>>,
) -> Option<Vec<TorqueSource>> {
    refuse_harmonic_keys(v, r, el);
    let p = v.required(&r.pole_pairs, Quantity::Dimensionless, Rule::Positive, el, "pole_pairs", whole.clone())?;
    if p.fract() != 0.0 || p > 100.0 {
        v.push(
            el,
            "pole_pairs",
            format!("must be a whole number 1 .. 100, got {p}"),
            r.pole_pairs.as_ref().and_then(span),
        );
        return None;
    }
    let s = v.optional(&r.slip, Quantity::Dimensionless, Rule::NonNegative, el, "slip").unwrap_or(0.0);
    if s >= 0.5 {
        v.push(
            el,
            "slip",
            format!("must be below 0.5 (a running motor's slip is a few %), got {s}"),
            r.slip.as_ref().and_then(span),
        );
        return None;
    }
    let harmonics = match &r.harmonics {
        Some(h) => list(v, h, Quantity::Dimensionless, Rule::Positive, el, "harmonics")?,
        None => DEFAULT_HARMONICS.to_vec(),
    };
    let Some(amps) = &r.harmonic_amplitudes else {
        v.push(el, "harmonic_amplitudes", "missing; expected one torque amplitude (N m) per harmonic", whole);
        return None;
    };
    let amplitudes = list(v, amps, Quantity::Torque, Rule::NonNegative, el, "harmonic_amplitudes")?;
    if amplitudes.len() != harmonics.len() {
        let msg = format!(
            "needs one amplitude per harmonic ({} harmonics, {} amplitudes)",
            harmonics.len(),
            amplitudes.len()
        );
        v.push(el, "harmonic_amplitudes", msg, span(amps));
        return None;
    }
    let phase = v.optional_degrees(&r.phase, el, "phase").unwrap_or(0.0);
    let per_rev = p / (1.0 - s);
    let source = |label: String, order: f64, amplitude: f64| TorqueSource {
        name: label,
        at,
        order,
        amplitude,
        phase,
        scaling: Scaling::Constant,
        span: whole.clone(),
    };
    let mut out: Vec<TorqueSource> =
        harmonics.iter().zip(&amplitudes).map(|(&h, &a)| source(format!("{name}:{h}f"), h * per_rev, a)).collect();
    let slip_amplitude = v.optional(&r.slip_amplitude, Quantity::Torque, Rule::NonNegative, el, "slip_amplitude");
    match (slip_amplitude, s > 0.0) {
        (Some(a), true) => out.push(source(format!("{name}:2sf"), 2.0 * s * per_rev, a)),
        (Some(_), false) => {
            v.push(
                el,
                "slip_amplitude",
                "needs a slip > 0 (the pulsation is at 2 s f_s)",
                r.slip_amplitude.as_ref().and_then(span),
            );
            return None;
        }
        _ => {}
    }
    Some(out)
}

/// The keys of a harmonic excitation have no meaning here: each one given is an error at its value.
fn refuse_harmonic_keys(v: &mut Validator, r: &RawExcitation, el: &str) {
    for (field, at) in [
        ("order", r.order.as_ref().map(|x| x.span())),
        ("amplitude", r.amplitude.as_ref().map(|x| x.span())),
        ("scaling", r.scaling.as_ref().map(|x| x.span())),
        ("speeds", r.speeds.as_ref().map(|x| x.span())),
        ("amplitudes", r.amplitudes.as_ref().map(|x| x.span())),
        ("reference_speed", r.reference_speed.as_ref().map(|x| x.span())),
    ] {
        if let Some(at) = at {
            let msg = "not a key of a motor excitation (its orders follow from pole_pairs, slip and harmonics)";
            v.push(el, field, msg, Some(at));
        }
    }
}

fn list(
    v: &mut Validator,
    l: &Spanned<Vec<Spanned<RawValue>>>,
    q: Quantity,
    rule: Rule,
    el: &str,
    field: &str,
) -> Option<Vec<f64>> {
    let vals = super::coupling_input::list(v, l, q, rule, el, field)?;
    if vals.is_empty() {
        v.push(el, field, "must not be empty", span(l));
        return None;
    }
    Some(vals)
}
