//! Cylinder pressure: measured curves (CSV), the built-in single-zone combustion model and the motored curve.
//!
//! Built-in models (local angle `theta` from firing TDC, closed part of the cycle `theta` in [-pi, pi]):
//! the single-zone first law with a polytropic exponent `n` in place of the ratio of specific heats,
//! `dp/dtheta = (n - 1)/V dQ/dtheta - n p/V dV/dtheta`, integrates exactly to
//! `p V^n = p_in V_bdc^n + (n - 1) Q I(theta)`, `I(theta) = int_{-pi}^{theta} V^(n-1) dx_b/dtheta`,
//! with `Q` the heat released and `x_b` the Wiebe burnt fraction. `I` is tabulated (0.25 deg cells, 5-point
//! Gauss-Legendre per cell) and interpolated by cubic Hermite with its exact derivative; `V^n` is evaluated
//! exactly at every angle. Outside the closed part (four-stroke exhaust and intake) the pressure is the
//! intake pressure (blow-down at BDC is instantaneous; the lever dx/dtheta is zero there, so the gas
//! torque stays continuous).

use std::f64::consts::PI;

use serde::Serialize;

use super::{deg, num, problem, wrap_positive, Combustion, CombustionTarget, Engine, Problem, BAR};

/// One pressure curve over a whole working cycle.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PressureCurve {
    /// Engine speed the curve was taken at, rad/s; `None` for a single curve used at every speed.
    pub speed: Option<f64>,
    /// Local crank angles from firing TDC, rad, strictly increasing, spanning less than one cycle, with no
    /// gap across the end of the cycle larger than the largest step inside.
    pub angles: Vec<f64>,
    /// Absolute pressure at each angle, Pa, >= 0.
    pub pressures: Vec<f64>,
    /// Where the curve came from (file name), for messages.
    pub source: String,
}

/// Width of one cell of the closed-cycle table, rad.
const CELL: f64 = 0.25 * PI / 180.0;

/// Gauss-Legendre nodes and weights on [-1, 1], 5 points.
const GAUSS: [(f64, f64); 5] = [
    (0.0, 0.568_888_888_888_888_9),
    (-0.538_469_310_105_683, 0.478_628_670_499_366_47),
    (0.538_469_310_105_683, 0.478_628_670_499_366_47),
    (-0.906_179_845_938_664, 0.236_926_885_056_189_08),
    (0.906_179_845_938_664, 0.236_926_885_056_189_08),
];

/// Tabulated `I(theta)` over the closed part [-pi, pi] for a heat release of 1 J.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct ClosedCycle {
    /// I at theta_k = -pi + k h, J^-1 m^(3(n-1)) (per J of heat).
    integral: Vec<f64>,
    /// dI/dtheta at theta_k.
    rate: Vec<f64>,
    h: f64,
}

impl ClosedCycle {
    fn eval(&self, theta: f64) -> f64 {
        let k_max = self.integral.len() - 1;
        let s = ((theta + PI) / self.h).clamp(0.0, k_max as f64);
        let k = (s.floor() as usize).min(k_max - 1);
        let t = s - k as f64;
        let (t2, t3) = (t * t, t * t * t);
        let h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
        let h10 = t3 - 2.0 * t2 + t;
        let h01 = -2.0 * t3 + 3.0 * t2;
        let h11 = t3 - t2;
        h00 * self.integral[k]
            + h10 * self.h * self.rate[k]
            + h01 * self.integral[k + 1]
            + h11 * self.h * self.rate[k + 1]
    }
}

/// Wiebe burn rate dx_b/dtheta, 1/rad.
fn wiebe_rate(c: &Combustion, theta: f64) -> f64 {
    let u = (theta - c.start) / c.duration;
    if u <= 0.0 {
        return 0.0;
    }
    let m1 = c.wiebe_m + 1.0;
    c.wiebe_a * m1 * u.powf(c.wiebe_m) * (-c.wiebe_a * u.powf(m1)).exp() / c.duration
}

/// Builds the closed-cycle table of the combustion model and scales its heat release to the target.
pub(crate) fn prepare_combustion(e: &Engine, c: &Combustion) -> Result<(ClosedCycle, f64), Problem> {
    let n = e.spec.polytropic_exponent;
    let vc = e.clearance_volume().expect("checked: compression ratio given");
    let area = e.piston_area();
    let vol = |t: f64| vc + area * e.piston_displacement(t);
    let f = |t: f64| vol(t).powf(n - 1.0) * wiebe_rate(c, t);
    let cells = (2.0 * PI / CELL).round() as usize;
    let h = 2.0 * PI / cells as f64;
    let mut integral = Vec::with_capacity(cells + 1);
    let mut rate = Vec::with_capacity(cells + 1);
    let mut acc = 0.0;
    for k in 0..=cells {
        let t0 = -PI + k as f64 * h;
        integral.push(acc);
        rate.push(f(t0));
        if k < cells {
            let mid = t0 + 0.5 * h;
            acc += GAUSS.iter().map(|(x, w)| w * f(mid + 0.5 * h * x)).sum::<f64>() * 0.5 * h;
        }
    }
    let table = ClosedCycle { integral, rate, h };
    let p_in = e.spec.intake_pressure.unwrap_or(BAR);
    let v_bdc = vc + e.swept_volume();
    let heat = match c.target {
        CombustionTarget::Imep(imep) => {
            // Cycle work per J of heat: the motored part has none (symmetric compression and expansion,
            // gas exchange at constant pressure).
            let mut w1 = 0.0;
            for k in 0..cells {
                let mid = -PI + (k as f64 + 0.5) * h;
                w1 += GAUSS
                    .iter()
                    .map(|(x, w)| {
                        let t = mid + 0.5 * h * x;
                        w * (n - 1.0) * table.eval(t) / vol(t).powf(n) * area * e.piston_lever(t)
                    })
                    .sum::<f64>()
                    * 0.5
                    * h;
            }
            if w1 <= 1e-6 {
                return Err(problem(
                    "combustion",
                    None,
                    format!(
                        "heat released from {} deg on does almost no work before BDC; start the \
                         combustion nearer firing TDC",
                        num(deg(c.start))
                    ),
                ));
            }
            imep * e.swept_volume() / w1
        }
        CombustionTarget::PeakPressure(peak) => {
            let p_at = |heat: f64| {
                (0..=cells)
                    .map(|k| {
                        let t = -PI + k as f64 * h;
                        (p_in * v_bdc.powf(n) + (n - 1.0) * heat * table.integral[k]) / vol(t).powf(n)
                    })
                    .fold(0.0, f64::max)
            };
            let motored = p_in * (v_bdc / vc).powf(n);
            if peak <= motored * (1.0 + 1e-9) {
                return Err(problem(
                    "peak_pressure",
                    None,
                    format!(
                        "{} bar is not above the motored peak p_in CR^n = {} bar; combustion can only \
                         raise the pressure",
                        num(peak / BAR),
                        num(motored / BAR)
                    ),
                ));
            }
            let mut hi = e.swept_volume() * peak;
            let mut grow = 0;
            while p_at(hi) < peak {
                hi *= 2.0;
                grow += 1;
                if grow > 200 {
                    return Err(problem(
                        "peak_pressure",
                        None,
                        "cannot be reached by any heat release; start the combustion nearer firing TDC",
                    ));
                }
            }
            let mut lo = 0.0;
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if p_at(mid) < peak {
                    lo = mid;
                } else {
                    hi = mid;
                }
                if hi - lo <= 1e-14 * hi {
                    break;
                }
            }
            0.5 * (lo + hi)
        }
    };
    Ok((table, heat))
}

/// Pressure of the built-in closed cycle (with the heat release of `firing`, or motored without), Pa.
pub(crate) fn closed_cycle_pressure(e: &Engine, firing: Option<(&ClosedCycle, f64)>, theta: f64, speed: f64) -> f64 {
    closed_cycle_pressure_from(e, firing, theta, e.effective_intake_pressure(speed))
}

/// [`closed_cycle_pressure`] from a given intake pressure `p_in` (Pa) at BDC: affine in `p_in`.
pub(crate) fn closed_cycle_pressure_from(
    e: &Engine,
    firing: Option<(&ClosedCycle, f64)>,
    theta: f64,
    p_in: f64,
) -> f64 {
    let cycle = e.cycle_angle();
    let t = wrap_positive(theta + 0.5 * cycle, cycle) - 0.5 * cycle;
    if t.abs() > PI {
        return p_in;
    }
    let n = e.spec.polytropic_exponent;
    let vc = e.clearance_volume().expect("checked: compression ratio given");
    let v = vc + e.piston_area() * e.piston_displacement(t);
    let v_bdc = vc + e.swept_volume();
    let mut p = p_in * (v_bdc / v).powf(n);
    if let Some((table, heat)) = firing {
        p += (n - 1.0) * heat * table.eval(t) / v.powf(n);
    }
    p
}

/// One measured curve at local angle `theta` (periodic linear interpolation), Pa.
fn curve_at(c: &PressureCurve, cycle: f64, theta: f64) -> f64 {
    let a0 = c.angles[0];
    let t = a0 + wrap_positive(theta - a0, cycle);
    let i = c.angles.partition_point(|&a| a <= t) - 1;
    let (a1, p1) = (c.angles[i], c.pressures[i]);
    let (a2, p2) =
        if i + 1 < c.angles.len() { (c.angles[i + 1], c.pressures[i + 1]) } else { (a0 + cycle, c.pressures[0]) };
    p1 + (p2 - p1) * (t - a1) / (a2 - a1)
}

/// Measured pressure at local angle `theta` and `speed`: linear in speed between the curves, clamped.
pub(crate) fn measured(curves: &[PressureCurve], e: &Engine, theta: f64, speed: f64) -> f64 {
    let cycle = e.cycle_angle();
    curve_weights(curves, speed)
        .into_iter()
        .map(|(i, w)| if w == 0.0 { 0.0 } else { w * curve_at(&curves[i], cycle, theta) })
        .sum()
}

/// The curves that make the pressure at `speed` and their weights (summing to 1): one curve at weight 1
/// outside the speed range or with a single curve, the two neighbours linearly in speed between.
pub(crate) fn curve_weights(curves: &[PressureCurve], speed: f64) -> [(usize, f64); 2] {
    let last = curves.len() - 1;
    let sp = |c: &PressureCurve| c.speed.unwrap_or(0.0);
    if curves.len() == 1 || speed <= sp(&curves[0]) {
        return [(0, 1.0), (0, 0.0)];
    }
    if speed >= sp(&curves[last]) {
        return [(last, 1.0), (last, 0.0)];
    }
    let i = curves.partition_point(|c| sp(c) <= speed) - 1;
    let w = (speed - sp(&curves[i])) / (sp(&curves[i + 1]) - sp(&curves[i]));
    [(i, 1.0 - w), (i + 1, w)]
}

/// Rules of measured curves given in Rust (the CSV reader checks them with line numbers first).
pub(crate) fn check_curves(curves: &[PressureCurve], cycle: f64, ps: &mut Vec<Problem>) {
    if curves.is_empty() {
        ps.push(problem("pressure", None, "no pressure curve given"));
        return;
    }
    for (k, c) in curves.iter().enumerate() {
        if let Err(m) = check_samples(&c.angles, &c.pressures, cycle) {
            ps.push(problem("pressure", Some(k), format!("{}: {m}", label(c, k))));
        }
    }
    if curves.len() > 1 {
        for (k, c) in curves.iter().enumerate() {
            match c.speed {
                Some(s) if s.is_finite() && s >= 0.0 => {}
                Some(s) => ps.push(problem(
                    "pressure",
                    Some(k),
                    format!("{}: speed must be >= 0, got {} rad/s", label(c, k), num(s)),
                )),
                None => ps.push(problem(
                    "pressure",
                    Some(k),
                    format!(
                        "{}: with several curves each needs its speed, e.g. {{ file = \"p.csv\", \
                         speed = \"1200 rpm\" }}",
                        label(c, k)
                    ),
                )),
            }
        }
        for k in 1..curves.len() {
            if let (Some(a), Some(b)) = (curves[k - 1].speed, curves[k].speed) {
                if b <= a {
                    ps.push(problem(
                        "pressure",
                        Some(k),
                        format!(
                            "{}: the speeds of the curves must increase ({} rpm after {} rpm)",
                            label(&curves[k], k),
                            num(b * 30.0 / PI),
                            num(a * 30.0 / PI)
                        ),
                    ));
                }
            }
        }
    }
}

fn label(c: &PressureCurve, k: usize) -> String {
    if c.source.is_empty() {
        format!("curve {}", k + 1)
    } else {
        format!("'{}'", c.source)
    }
}

fn cycle_name(cycle: f64) -> &'static str {
    if cycle > 3.0 * PI {
        "four-stroke"
    } else {
        "two-stroke"
    }
}

/// Angles strictly increasing, spanning less than a cycle, no bigger gap at the wrap than inside; pressures
/// finite and >= 0.
fn check_samples(angles: &[f64], pressures: &[f64], cycle: f64) -> Result<(), String> {
    if angles.len() != pressures.len() {
        return Err(format!("{} angles but {} pressures", angles.len(), pressures.len()));
    }
    if angles.len() < 4 {
        return Err(format!(
            "{} samples; a curve over one cycle needs at least 4 (typically one per 0.1..1 deg)",
            angles.len()
        ));
    }
    let mut max_step: f64 = 0.0;
    for k in 0..angles.len() {
        if !angles[k].is_finite() || !pressures[k].is_finite() {
            return Err(format!("sample {} is not a finite number", k + 1));
        }
        if pressures[k] < 0.0 {
            return Err(format!(
                "sample {}: pressure {} bar is negative; pressures are absolute",
                k + 1,
                num(pressures[k] / BAR)
            ));
        }
        if k > 0 {
            let step = angles[k] - angles[k - 1];
            if step <= 0.0 {
                return Err(format!(
                    "sample {}: angle {} deg does not increase from {} deg",
                    k + 1,
                    num(deg(angles[k])),
                    num(deg(angles[k - 1]))
                ));
            }
            max_step = max_step.max(step);
        }
    }
    span_ok(angles[0], angles[angles.len() - 1], max_step, cycle)
}

fn span_ok(first: f64, last: f64, max_step: f64, cycle: f64) -> Result<(), String> {
    let span = last - first;
    let gap = first + cycle - last;
    let tol = 1e-9 * cycle;
    if gap <= tol {
        return Err(format!(
            "the angles {}..{} deg span {} deg, more than the {} deg cycle of a {} engine",
            num(deg(first)),
            num(deg(last)),
            num(deg(span)),
            num(deg(cycle)),
            cycle_name(cycle)
        ));
    }
    if gap > max_step + tol {
        return Err(format!(
            "the angles {}..{} deg cover {} deg of the {} deg cycle of a {} engine; give a whole cycle \
             from firing TDC, e.g. 0..{} or {}..{} deg",
            num(deg(first)),
            num(deg(last)),
            num(deg(span)),
            num(deg(cycle)),
            cycle_name(cycle),
            num(deg(cycle) - 1.0),
            num(-deg(cycle) / 2.0),
            num(deg(cycle) / 2.0 - 1.0)
        ));
    }
    Ok(())
}

/// The pressure columns accepted, with their scale to Pa.
const PRESSURE_COLUMNS: [(&str, f64); 3] = [("pressure_bar", 1e5), ("pressure_pa", 1.0), ("pressure_mpa", 1e6)];
const ANGLE_COLUMN: &str = "crank_angle_deg";

fn expected_columns() -> String {
    format!(
        "expected '{ANGLE_COLUMN}' and exactly one of {}",
        PRESSURE_COLUMNS.iter().map(|(c, _)| format!("'{c}'")).collect::<Vec<_>>().join(", ")
    )
}

/// Reads a pressure curve from CSV text: a header row with `crank_angle_deg` (local angle from firing TDC,
/// degrees) and exactly one of `pressure_bar`, `pressure_pa`, `pressure_mpa` (absolute), in any order; one
/// row per sample; angles strictly increasing over one whole cycle (`cycle`, rad: 4 pi or 2 pi). A last row
/// exactly one cycle after the first repeats it and is dropped. Lines starting with `#` are comments.
///
/// # Errors
/// A message naming the columns found and expected, or the CSV line of a cell that is not a number, of an
/// angle that does not increase, or what part of the cycle is missing.
pub fn parse_pressure_csv(text: &str, cycle: f64) -> Result<PressureCurve, String> {
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_reader(text.as_bytes());
    let headers = reader.headers().map_err(|e| format!("cannot read the header row: {e}"))?.clone();
    let names: Vec<String> = headers.iter().map(|h| h.to_string()).collect();
    let found = names.iter().map(|n| format!("'{n}'")).collect::<Vec<_>>().join(", ");
    let unknown: Vec<&String> =
        names.iter().filter(|n| n.as_str() != ANGLE_COLUMN && !PRESSURE_COLUMNS.iter().any(|(c, _)| c == n)).collect();
    if !unknown.is_empty() {
        let hint = if unknown.iter().any(|u| u.starts_with("pressure")) {
            " (pressure units: bar, Pa or MPa, absolute)"
        } else {
            ""
        };
        return Err(format!(
            "unknown column{} {}{hint}; columns found: {found}; {}",
            if unknown.len() > 1 { "s" } else { "" },
            unknown.iter().map(|u| format!("'{u}'")).collect::<Vec<_>>().join(", "),
            expected_columns()
        ));
    }
    let angle_col = names.iter().position(|n| n == ANGLE_COLUMN);
    let pressure_cols: Vec<(usize, &str, f64)> = names
        .iter()
        .enumerate()
        .filter_map(|(i, n)| PRESSURE_COLUMNS.iter().find(|(c, _)| c == n).map(|(c, s)| (i, *c, *s)))
        .collect();
    let angle_col = angle_col
        .ok_or_else(|| format!("missing column '{ANGLE_COLUMN}'; columns found: {found}; {}", expected_columns()))?;
    if names.iter().filter(|n| n.as_str() == ANGLE_COLUMN).count() > 1 {
        return Err(format!("column '{ANGLE_COLUMN}' appears twice; columns found: {found}"));
    }
    let (p_col, p_name, scale) = match pressure_cols.as_slice() {
        [one] => *one,
        [] => return Err(format!("missing pressure column; columns found: {found}; {}", expected_columns())),
        _ => return Err(format!("more than one pressure column; columns found: {found}; {}", expected_columns())),
    };
    let mut angles: Vec<f64> = Vec::new();
    let mut pressures: Vec<f64> = Vec::new();
    let mut lines: Vec<u64> = Vec::new();
    let mut max_step: f64 = 0.0;
    for rec in reader.records() {
        let rec = rec.map_err(|e| match e.position() {
            Some(p) => format!("line {}: {}", p.line(), csv_reason(&e)),
            None => csv_reason(&e),
        })?;
        let line = rec.position().map_or(0, |p| p.line());
        let cell = |col: usize, name: &str| -> Result<f64, String> {
            let s = rec.get(col).unwrap_or("");
            match s.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => Err(format!("line {line}, column '{name}': '{s}' is not a number")),
            }
        };
        let a = cell(angle_col, ANGLE_COLUMN)?.to_radians();
        let p = cell(p_col, p_name)? * scale;
        if p < 0.0 {
            return Err(format!(
                "line {line}, column '{p_name}': {} is negative; pressures are absolute",
                rec.get(p_col).unwrap_or("")
            ));
        }
        if let Some(&prev) = angles.last() {
            if a <= prev {
                return Err(format!(
                    "line {line}: crank_angle_deg {} does not increase from {} on line {}; the angles \
                     must increase",
                    num(deg(a)),
                    num(deg(prev)),
                    lines.last().copied().unwrap_or(0)
                ));
            }
            max_step = max_step.max(a - prev);
        }
        angles.push(a);
        pressures.push(p);
        lines.push(line);
    }
    if angles.len() < 4 {
        return Err(format!(
            "{} data rows; a curve over one cycle needs at least 4 (typically one per 0.1..1 deg)",
            angles.len()
        ));
    }
    // A closing row one cycle after the first repeats it.
    let n = angles.len();
    if ((angles[n - 1] - angles[0]) - cycle).abs() <= 1e-9 * cycle {
        angles.pop();
        pressures.pop();
        max_step = angles.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max);
    }
    span_ok(angles[0], angles[angles.len() - 1], max_step, cycle)?;
    Ok(PressureCurve { speed: None, angles, pressures, source: String::new() })
}

fn csv_reason(e: &csv::Error) -> String {
    match e.kind() {
        csv::ErrorKind::UnequalLengths { expected_len, len, .. } => {
            format!("{len} cells where the header has {expected_len}")
        }
        csv::ErrorKind::Utf8 { .. } => "not valid UTF-8 text".to_string(),
        _ => e.to_string(),
    }
}
