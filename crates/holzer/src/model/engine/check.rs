//! The value rules of an engine spec: sizes, masses, firing, banks and throws, pressure settings.

use std::f64::consts::PI;

use super::*;

/// Every rule of an engine spec that does not need the pressure tables.
pub(super) fn check_spec(s: &EngineSpec) -> Vec<Problem> {
    let mut ps = Vec::new();
    let positive = |field: &'static str, v: f64, unit: &str, ps: &mut Vec<Problem>| {
        if !(v.is_finite() && v > 0.0) {
            ps.push(problem(field, None, format!("must be positive, got {} {unit}", num(v))));
            false
        } else {
            true
        }
    };
    if s.strokes != 2 && s.strokes != 4 {
        ps.push(problem("strokes", None, format!("must be 2 or 4, got {}", s.strokes)));
    }
    positive("bore", s.bore, "m", &mut ps);
    let stroke_ok = positive("stroke", s.stroke, "m", &mut ps);
    if positive("connecting_rod", s.connecting_rod, "m", &mut ps) && stroke_ok && s.connecting_rod <= 0.5 * s.stroke {
        ps.push(problem(
            "connecting_rod",
            None,
            format!(
                "must be longer than the crank radius stroke/2 = {} mm, got {} mm",
                num(500.0 * s.stroke),
                num(1000.0 * s.connecting_rod)
            ),
        ));
    }
    for (field, v) in [("reciprocating_mass", s.reciprocating_mass), ("rotating_mass", s.rotating_mass)] {
        if !(v.is_finite() && v >= 0.0) {
            ps.push(problem(field, None, format!("must be zero or positive, got {} kg", num(v))));
        }
    }
    if !(s.crankcase_pressure.is_finite() && s.crankcase_pressure >= 0.0) {
        ps.push(problem(
            "crankcase_pressure",
            None,
            format!("must be an absolute pressure >= 0, got {} Pa", num(s.crankcase_pressure)),
        ));
    }
    if let Some(v) = s.rated_speed {
        positive("rated_speed", v, "rad/s", &mut ps);
    }
    if let Some(v) = s.rated_power {
        positive("rated_power", v, "W", &mut ps);
    }
    let n = s.cylinders.len();
    if n == 0 {
        ps.push(problem("cylinders", None, "at least one cylinder is needed"));
    }
    let cycle = cycle_of(s.strokes);
    if s.firing_angles.len() != n {
        ps.push(problem(
            "firing_angles",
            None,
            format!("{} firing angles for {n} cylinders; give one per cylinder", s.firing_angles.len()),
        ));
    } else {
        for (k, a) in s.firing_angles.iter().enumerate() {
            if !(a.is_finite() && *a >= 0.0 && *a < cycle) {
                ps.push(problem(
                    "firing_angles",
                    Some(k),
                    format!(
                        "cylinder {}: firing angle {} deg is outside [0, {}) deg",
                        k + 1,
                        num(deg(*a)),
                        num(deg(cycle))
                    ),
                ));
            }
        }
    }
    if !(s.bank_angle.is_finite() && s.bank_angle.abs() < 2.0 * PI) {
        ps.push(problem(
            "bank_angle",
            None,
            format!("must be within (-360, 360) deg, got {} deg", num(deg(s.bank_angle))),
        ));
    }
    if let Some(b) = &s.banks {
        if b.len() != n {
            ps.push(problem("banks", None, format!("{} banks for {n} cylinders; give one per cylinder", b.len())));
        } else if b.iter().any(|&k| k > 0) && s.bank_angle == 0.0 {
            ps.push(problem("bank_angle", None, "missing: cylinders on banks other than A need the bank angle"));
        } else if s.firing_angles.len() == n && ps.is_empty() {
            shared_throws(s, b, &mut ps);
        }
    }
    if let Some(cr) = s.compression_ratio {
        if !(cr.is_finite() && cr > 1.0) {
            ps.push(problem("compression_ratio", None, format!("must be greater than 1, got {}", num(cr))));
        }
    }
    if let Some(p) = s.intake_pressure {
        positive("intake_pressure", p, "Pa", &mut ps);
    }
    let k = s.polytropic_exponent;
    if !(k.is_finite() && k > 1.0 && k < 2.0) {
        ps.push(problem("polytropic_exponent", None, format!("must lie in (1, 2), got {}", num(k))));
    }
    match &s.pressure {
        PressureSource::Measured(curves) => pressure::check_curves(curves, cycle, &mut ps),
        PressureSource::Combustion(c) => {
            if s.compression_ratio.is_none() {
                ps.push(problem(
                    "compression_ratio",
                    None,
                    "missing: the built-in combustion model needs the compression ratio",
                ));
            }
            if !(c.start.is_finite() && c.start >= -PI && c.start < PI) {
                ps.push(problem(
                    "combustion",
                    None,
                    format!("start must lie in [-180, 180) deg from firing TDC, got {} deg", num(deg(c.start))),
                ));
            }
            if !(c.duration.is_finite() && c.duration > 0.0 && c.duration <= 2.0 * PI) {
                ps.push(problem(
                    "combustion",
                    None,
                    format!("duration must lie in (0, 360] deg, got {} deg", num(deg(c.duration))),
                ));
            }
            if !(c.wiebe_a.is_finite() && c.wiebe_a > 0.0) {
                ps.push(problem("combustion", None, format!("wiebe_a must be positive, got {}", num(c.wiebe_a))));
            }
            if !(c.wiebe_m.is_finite() && c.wiebe_m > -1.0 && c.wiebe_m <= 10.0) {
                ps.push(problem("combustion", None, format!("wiebe_m must lie in (-1, 10], got {}", num(c.wiebe_m))));
            }
            match c.target {
                CombustionTarget::Imep(p) => {
                    positive("imep", p, "Pa", &mut ps);
                }
                CombustionTarget::PeakPressure(p) => {
                    positive("peak_pressure", p, "Pa", &mut ps);
                }
            }
        }
        PressureSource::Motored => {
            if s.compression_ratio.is_none() {
                ps.push(problem(
                    "compression_ratio",
                    None,
                    "missing: the motored pressure curve needs the compression ratio",
                ));
            }
        }
    }
    ps
}

/// Cylinders on one node (one throw) must have the same throw angle.
fn shared_throws(s: &EngineSpec, banks: &[usize], ps: &mut Vec<Problem>) {
    let a1 = s.firing_angles[0];
    let throw = |j: usize| wrap_positive(s.firing_angles[j] - a1 - banks[j] as f64 * s.bank_angle, 2.0 * PI);
    for j in 0..s.cylinders.len() {
        for i in 0..j {
            if s.cylinders[i] != s.cylinders[j] {
                continue;
            }
            let d = wrap_positive(throw(j) - throw(i) + PI, 2.0 * PI) - PI;
            if d.abs() > 1e-6 {
                ps.push(problem(
                    "banks",
                    Some(j),
                    format!(
                        "cylinders {} (bank {}) and {} (bank {}) share one throw (node) but their \
                         firing angles put it at {} and {} deg: on one throw a cylinder on the next \
                         bank reaches TDC bank_angle later (check the firing order, the banks, or the \
                         sign of bank_angle)",
                        i + 1,
                        bank_letter(banks[i]),
                        j + 1,
                        bank_letter(banks[j]),
                        num(deg(throw(i))),
                        num(deg(throw(j)))
                    ),
                ));
                return;
            }
        }
    }
}
