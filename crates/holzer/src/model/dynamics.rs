//! Validation of what the forced response adds to a model: dampers, excitation sources, damping settings,
//! and the `[analysis]` table.

use std::collections::HashMap;

use toml::Spanned;

use super::file::{RawAnalysis, RawDamper, RawDamping, RawExcitation, RawOrders, RawValue};
use super::validate::{name_ok, span, Rule, Validator};
use super::{AnalysisSettings, Damper, DamperKind, Scaling, TorqueSource};
use crate::units::Quantity;

const DAMPER_KINDS: &str = "\"viscous\", \"tuned\" or \"pendulum\"";

/// Highest excitation order accepted (per revolution of its node): far above any torsional interest, and a
/// guard against typos that would ask the synthesis for millions of samples.
const MAX_ORDER: f64 = 1000.0;

/// Loss factor of a shaft or damper spring from `loss_factor` or `dynamic_magnifier` (eta = 1/M).
pub(super) fn loss_factor(
    v: &mut Validator,
    eta: &Option<Spanned<RawValue>>,
    magnifier: &Option<Spanned<RawValue>>,
    el: &str,
) -> f64 {
    match (eta, magnifier) {
        (Some(_), Some(m)) => {
            v.push(el, "dynamic_magnifier", "give `loss_factor` or `dynamic_magnifier`, not both", span(m));
            0.0
        }
        (Some(e), None) => v.quantity(e, Quantity::Dimensionless, Rule::NonNegative, el, "loss_factor").unwrap_or(0.0),
        (None, Some(m)) => {
            v.quantity(m, Quantity::Dimensionless, Rule::Positive, el, "dynamic_magnifier").map_or(0.0, |m| 1.0 / m)
        }
        (None, None) => 0.0,
    }
}

fn node(
    v: &mut Validator,
    at: &Option<Spanned<String>>,
    el: &str,
    el_span: Option<std::ops::Range<usize>>,
    names: &HashMap<&str, usize>,
) -> Option<usize> {
    let Some(at) = at else {
        v.push(el, "at", "missing; expected the name of the inertia it acts on", el_span);
        return None;
    };
    match names.get(at.get_ref().as_str()) {
        Some(&i) => Some(i),
        None => {
            v.push(el, "at", format!("unknown inertia '{}'", at.get_ref()), span(at));
            None
        }
    }
}

pub(super) fn dampers(v: &mut Validator, raw: &[Spanned<RawDamper>], names: &HashMap<&str, usize>) -> Vec<Damper> {
    let mut out = Vec::new();
    for (k, d) in raw.iter().enumerate() {
        let r = d.get_ref();
        let el = match &r.name {
            Some(n) => format!("damper '{}'", n.get_ref()),
            None => format!("damper #{}", k + 1),
        };
        if let Some(n) = &r.name {
            name_ok(v, n, &el);
        }
        let kind = match r.kind.as_ref().map(|t| (t.get_ref().as_str(), t.span())) {
            Some(("viscous", _)) => Some(DamperKind::Viscous),
            Some(("tuned", _)) => Some(DamperKind::Tuned),
            Some(("pendulum", _)) => Some(DamperKind::Pendulum),
            Some((other, sp)) => {
                v.push(&el, "type", format!("unknown damper type '{other}'; expected {DAMPER_KINDS}"), Some(sp));
                None
            }
            None => {
                v.push(&el, "type", format!("missing; expected {DAMPER_KINDS}"), span(d));
                None
            }
        };
        let eta =
            v.optional(&r.loss_factor, Quantity::Dimensionless, Rule::NonNegative, &el, "loss_factor").unwrap_or(0.0);
        let super::damper::KindData { pendulum, mut gap, maxwell, mut rubber } =
            super::damper::kind_data(v, r, &el, kind, span(d), eta);
        let warmth = super::damper_temperature::read(v, r, &el, kind);
        let w = warmth.ok().flatten();
        let (kf, lf, vf) = w.map_or((1.0, 1.0, 1.0), |w| (w.stiffness, w.loss, w.viscosity));
        // The gap holds the silicone as it is at the temperature, so that its damping is the operating one.
        if let Ok(Some(g)) = &mut gap {
            g.viscosity *= vf;
        }
        if let Ok(Some((_, _, table_eta))) = &mut rubber {
            table_eta.iter_mut().for_each(|e| *e *= lf);
        }
        let at = node(v, &r.at, &el, span(d), names);
        let ring = match &pendulum {
            Some(p) => p.ok().map(|(j, _)| j),
            None => v.required(&r.ring_inertia, Quantity::Inertia, Rule::Positive, &el, "ring_inertia", span(d)),
        };
        let heat = super::damper::heat(v, r, &el, span(d));
        let c = match (&gap, &r.damping) {
            (Ok(Some(g)), None) => g.damping(),
            (Ok(Some(_)), Some(x)) => {
                v.push(&el, "damping", "give `damping` or the silicone gap it follows from, not both", span(x));
                0.0
            }
            _ => vf * v.optional(&r.damping, Quantity::Damping, Rule::NonNegative, &el, "damping").unwrap_or(0.0),
        };
        let stiffness = match kind {
            Some(DamperKind::Viscous) => {
                if let Some(s) = &r.stiffness {
                    v.push(&el, "stiffness", "a viscous damper has no spring; use type = \"tuned\"", span(s));
                }
                if r.damping.is_none() && !matches!(gap, Ok(Some(_)) | Err(())) {
                    v.push(
                        &el,
                        "damping",
                        "missing; a viscous damper needs its film damping in N m s/rad (or its silicone gap: \
                         gap_radius, gap_width, radial_clearance, viscosity)",
                        span(d),
                    );
                }
                Some(0.0)
            }
            Some(DamperKind::Tuned) => {
                v.required(&r.stiffness, Quantity::Stiffness, Rule::Positive, &el, "stiffness", span(d)).map(|k| k * kf)
            }
            Some(DamperKind::Pendulum) => {
                for (key, x) in [("stiffness", &r.stiffness), ("loss_factor", &r.loss_factor)] {
                    if let Some(x) = x {
                        v.push(&el, key, "a pendulum's spring is centrifugal (J_a n^2 Omega^2): not given", span(x));
                    }
                }
                Some(0.0)
            }
            None => None,
        };
        if let (Some(kind), Some(at), Some(ring), Some(stiffness)) = (kind, at, ring, stiffness) {
            let name = r.name.as_ref().map_or_else(|| format!("damper{}", k + 1), |n| n.get_ref().clone());
            out.push(Damper {
                name,
                kind,
                at,
                ring_inertia: ring,
                damping: c,
                stiffness,
                loss_factor: eta * lf,
                order: pendulum.and_then(Result::ok).map(|(_, n)| n),
                maxwell_stiffness: maxwell.ok().flatten(),
                rubber_table: rubber.ok().flatten(),
                gap: gap.ok().flatten(),
                heat,
                temperature: w.map(|w| w.temperature),
                span: span(d),
            });
        }
    }
    out
}

pub(super) fn excitations(
    v: &mut Validator,
    raw: &[Spanned<RawExcitation>],
    names: &HashMap<&str, usize>,
) -> Vec<TorqueSource> {
    let mut out = Vec::new();
    for (k, e) in raw.iter().enumerate() {
        let r = e.get_ref();
        let el = match &r.name {
            Some(n) => format!("excitation '{}'", n.get_ref()),
            None => format!("excitation #{}", k + 1),
        };
        let at = node(v, &r.at, &el, span(e), names);
        let name = r.name.as_ref().map_or_else(|| format!("excitation{}", k + 1), |n| n.get_ref().clone());
        match r.kind.as_ref().map(|t| (t.get_ref().as_str(), t.span())) {
            None | Some(("harmonic", _)) => {}
            Some(("motor", _)) => {
                if let Some(at) = at {
                    out.extend(super::motor::sources(v, r, &el, &name, at, span(e)).unwrap_or_default());
                }
                continue;
            }
            Some((other, sp)) => {
                v.push(&el, "kind", format!("unknown kind '{other}'; expected \"harmonic\" or \"motor\""), Some(sp));
                continue;
            }
        }
        for (field, given) in [
            ("pole_pairs", r.pole_pairs.as_ref().map(|x| x.span())),
            ("slip", r.slip.as_ref().map(|x| x.span())),
            ("harmonics", r.harmonics.as_ref().map(|x| x.span())),
            ("harmonic_amplitudes", r.harmonic_amplitudes.as_ref().map(|x| x.span())),
            ("slip_amplitude", r.slip_amplitude.as_ref().map(|x| x.span())),
        ] {
            if let Some(sp) = given {
                v.push(&el, field, "only a key of kind = \"motor\"", Some(sp));
            }
        }
        let mut order = v.required(&r.order, Quantity::Dimensionless, Rule::Positive, &el, "order", span(e));
        if let (Some(q), Some(sp)) = (order, r.order.as_ref()) {
            if q > MAX_ORDER {
                v.push(&el, "order", format!("must be at most {MAX_ORDER} (per revolution), got {q}"), span(sp));
                order = None;
            }
        }
        let phase = v.optional_degrees(&r.phase, &el, "phase").unwrap_or(0.0);
        let scaling_name = r.scaling.as_ref().map(|s| (s.get_ref().as_str(), s.span()));
        let scaling = match scaling_name {
            None | Some(("constant", _)) => Some(Scaling::Constant),
            Some(("speed_squared", _)) => v
                .required(&r.reference_speed, Quantity::Speed, Rule::Positive, &el, "reference_speed", span(e))
                .map(|w| Scaling::SpeedSquared { reference_speed: w }),
            Some(("table", sp)) => table(v, r, &el, Some(sp)),
            Some((other, sp)) => {
                v.push(
                    &el,
                    "scaling",
                    format!("unknown scaling '{other}'; expected \"constant\", \"speed_squared\" or \"table\""),
                    Some(sp),
                );
                None
            }
        };
        let is_table = matches!(scaling, Some(Scaling::Table { .. }));
        let amplitude = if is_table {
            if let Some(a) = &r.amplitude {
                v.push(&el, "amplitude", "not used with scaling = \"table\" (give `amplitudes`)", span(a));
            }
            Some(0.0)
        } else {
            for (field, x) in [
                ("speeds", r.speeds.as_ref().map(|x| x.span())),
                ("amplitudes", r.amplitudes.as_ref().map(|x| x.span())),
            ] {
                if let Some(sp) = x {
                    v.push(&el, field, "only used with scaling = \"table\"", Some(sp));
                }
            }
            v.required(&r.amplitude, Quantity::Torque, Rule::NonNegative, &el, "amplitude", span(e))
        };
        if let (Some(at), Some(order), Some(amplitude), Some(scaling)) = (at, order, amplitude, scaling) {
            out.push(TorqueSource { name, at, order, amplitude, phase, scaling, span: span(e) });
        }
    }
    out
}

fn table(v: &mut Validator, r: &RawExcitation, el: &str, at: Option<std::ops::Range<usize>>) -> Option<Scaling> {
    let (Some(speeds), Some(amps)) = (&r.speeds, &r.amplitudes) else {
        v.push(
            el,
            "speeds",
            "scaling = \"table\" needs `speeds` (e.g. [\"500 rpm\", \"1500 rpm\"]) and `amplitudes` (N m)",
            at,
        );
        return None;
    };
    let s: Vec<Option<f64>> =
        speeds.get_ref().iter().map(|x| v.quantity(x, Quantity::Speed, Rule::NonNegative, el, "speeds")).collect();
    let a: Vec<Option<f64>> =
        amps.get_ref().iter().map(|x| v.quantity(x, Quantity::Torque, Rule::NonNegative, el, "amplitudes")).collect();
    let s: Vec<f64> = s.into_iter().collect::<Option<_>>()?;
    let a: Vec<f64> = a.into_iter().collect::<Option<_>>()?;
    if s.is_empty() || s.len() != a.len() {
        v.push(
            el,
            "amplitudes",
            format!("needs one amplitude per speed ({} speeds, {} amplitudes)", s.len(), a.len()),
            span(amps),
        );
        return None;
    }
    if s.windows(2).any(|w| w[1] <= w[0]) {
        v.push(el, "speeds", "must be strictly ascending", span(speeds));
        return None;
    }
    Some(Scaling::Table { speeds: s, amplitudes: a })
}

pub(super) fn damping(v: &mut Validator, d: &Spanned<RawDamping>) -> f64 {
    let r = d.get_ref();
    let zeta = v
        .optional(&r.modal_ratio, Quantity::Dimensionless, Rule::NonNegative, "[damping]", "modal_ratio")
        .unwrap_or(0.0);
    if zeta >= 1.0 {
        let sp = r.modal_ratio.as_ref().map(|x| x.span());
        v.push(
            "[damping]",
            "modal_ratio",
            format!("must be below 1 (a fraction of critical damping, e.g. 0.004), got {zeta}"),
            sp,
        );
        return 0.0;
    }
    zeta
}

pub(super) fn analysis(v: &mut Validator, a: &Spanned<RawAnalysis>, names: &HashMap<&str, usize>) -> AnalysisSettings {
    let r = a.get_ref();
    let el = "[analysis]";
    let orders = r.orders.as_ref().and_then(|o| {
        let parsed = match o.get_ref() {
            RawOrders::List(list) => super::orders::check_orders(list.clone()),
            RawOrders::Range(text) => super::orders::parse_orders(text),
        };
        parsed.map_err(|e| v.push(el, "orders", e, span(o))).ok()
    });
    let speed_range = r.speed_range.as_ref().and_then(|sr| {
        let list = sr.get_ref();
        if list.len() != 2 {
            v.push(el, "speed_range", format!("expected [min, max], got {} values", list.len()), span(sr));
            return None;
        }
        let lo = v.quantity(&list[0], Quantity::Speed, Rule::NonNegative, el, "speed_range");
        let hi = v.quantity(&list[1], Quantity::Speed, Rule::Positive, el, "speed_range");
        let (lo, hi) = (lo?, hi?);
        if hi <= lo {
            v.push(el, "speed_range", "max must be greater than min", span(sr));
            return None;
        }
        if let Some(why) = crate::units::speed_problem(hi * crate::units::RAD_S_TO_RPM) {
            v.push(el, "speed_range", why, span(&list[1]));
            return None;
        }
        Some((lo, hi))
    });
    let reference = r.reference.as_ref().and_then(|n| {
        if names.contains_key(n.get_ref().as_str()) {
            Some(n.get_ref().clone())
        } else {
            v.push(el, "reference", format!("unknown inertia '{}'", n.get_ref()), span(n));
            None
        }
    });
    let mut twists = Vec::new();
    for pair in r.twists.as_ref().map(|t| t.get_ref().as_slice()).unwrap_or_default() {
        let p = pair.get_ref();
        if p.len() != 2 {
            v.push(el, "twists", format!("each entry is a pair of node names, got {} names", p.len()), span(pair));
            continue;
        }
        let mut ok = true;
        for n in p {
            if !names.contains_key(n.get_ref().as_str()) {
                v.push(el, "twists", format!("unknown inertia '{}'", n.get_ref()), span(n));
                ok = false;
            }
        }
        if ok {
            twists.push((p[0].get_ref().clone(), p[1].get_ref().clone()));
        }
    }
    AnalysisSettings { orders, speed_range, reference, twists }
}
