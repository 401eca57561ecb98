//! The `[engine]` table of a model file: serde structs that keep spans, and their validation into an
//! [`Engine`]. Format: `docs/engine.md`.

use std::f64::consts::PI;
use std::ops::Range;

use serde::Deserialize;
use toml::Spanned;

use super::pressure::parse_pressure_csv;
use super::{
    num, Combustion, CombustionTarget, Engine, EngineSpec, PressureCurve, PressureSource, Problem, BAR, ELEMENT,
};
use crate::error::Diagnostic;
use crate::units::{parse_quantity, Quantity};

/// A value that may be a bare number or a string with a unit (the model file's own type).
pub(crate) use crate::model::file::RawValue;

/// `[engine]` as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawEngine {
    pub strokes: Option<Spanned<i64>>,
    pub bore: Option<Spanned<RawValue>>,
    pub stroke: Option<Spanned<RawValue>>,
    pub connecting_rod: Option<Spanned<RawValue>>,
    pub cylinders: Option<Spanned<Vec<Spanned<String>>>>,
    pub firing_order: Option<Spanned<Vec<Spanned<i64>>>>,
    /// Degrees when bare.
    pub firing_angles: Option<Spanned<Vec<Spanned<RawValue>>>>,
    pub reciprocating_mass: Option<Spanned<RawValue>>,
    pub rotating_mass: Option<Spanned<RawValue>>,
    /// A file name, or an array of `{ file, speed }` tables (interpreted by hand for clear messages).
    pub pressure: Option<Spanned<toml::Value>>,
    pub crankcase_pressure: Option<Spanned<RawValue>>,
    /// Degrees when bare.
    pub bank_angle: Option<Spanned<RawValue>>,
    pub banks: Option<Spanned<Vec<Spanned<String>>>>,
    pub rated_speed: Option<Spanned<RawValue>>,
    pub rated_power: Option<Spanned<RawValue>>,
    pub compression_ratio: Option<Spanned<RawValue>>,
    pub intake_pressure: Option<Spanned<RawValue>>,
    pub polytropic_exponent: Option<Spanned<RawValue>>,
    pub imep: Option<Spanned<RawValue>>,
    pub peak_pressure: Option<Spanned<RawValue>>,
    pub combustion: Option<Spanned<RawCombustion>>,
    pub motored: Option<Spanned<bool>>,
}

/// `combustion = { start, duration, wiebe_a, wiebe_m }`; angles in degrees when bare.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawCombustion {
    pub start: Option<Spanned<RawValue>>,
    pub duration: Option<Spanned<RawValue>>,
    pub wiebe_a: Option<Spanned<RawValue>>,
    pub wiebe_m: Option<Spanned<RawValue>>,
}

/// Default combustion: start 8 deg before firing TDC, 60 deg long, a = 6.9 (99.9 % burnt), m = 2.
const DEFAULT_START_DEG: f64 = -8.0;
const DEFAULT_DURATION_DEG: f64 = 60.0;
const DEFAULT_WIEBE_A: f64 = 6.9;
const DEFAULT_WIEBE_M: f64 = 2.0;
/// Default polytropic exponent.
const DEFAULT_EXPONENT: f64 = 1.35;

fn span<T>(s: &Spanned<T>) -> Option<Range<usize>> {
    Some(s.span())
}

struct V {
    diags: Vec<Diagnostic>,
}

impl V {
    fn push(&mut self, field: &str, message: impl Into<String>, at: Option<Range<usize>>) {
        self.diags.push(Diagnostic::new(ELEMENT, field, message).at(at));
    }

    fn quantity(&mut self, v: &Spanned<RawValue>, q: Quantity, field: &str) -> Option<f64> {
        let x = match v.get_ref() {
            RawValue::Number(x) => *x,
            RawValue::Text(t) => match parse_quantity(t, q) {
                Ok(x) => x,
                Err(e) => {
                    self.push(field, e.to_string(), span(v));
                    return None;
                }
            },
        };
        if !x.is_finite() {
            self.push(field, "must be a finite number", span(v));
            return None;
        }
        Some(x)
    }

    /// An angle: a bare number is in degrees (crank angles are written in degrees in practice).
    fn angle(&mut self, v: &Spanned<RawValue>, field: &str) -> Option<f64> {
        match v.get_ref() {
            RawValue::Number(x) if x.is_finite() => Some(x.to_radians()),
            _ => self.quantity(v, Quantity::Angle, field),
        }
    }

    fn power(&mut self, v: &Spanned<RawValue>, field: &str) -> Option<f64> {
        let x = match v.get_ref() {
            RawValue::Number(x) => Some(*x),
            RawValue::Text(t) => parse_power(t),
        };
        match x {
            Some(x) if x.is_finite() => Some(x),
            _ => {
                self.push(
                    field,
                    "expected a power: a bare number in W, or e.g. \"150 kW\", \"2 MW\", \"200 hp\"",
                    span(v),
                );
                None
            }
        }
    }

    fn missing(&mut self, field: &str, what: &str, at: Option<Range<usize>>) {
        self.push(field, format!("missing; expected {what}"), at);
    }
}

/// `"150 kW"` -> 150e3 W.
fn parse_power(t: &str) -> Option<f64> {
    const UNITS: [(&str, f64); 5] =
        [("MW", 1e6), ("kW", 1e3), ("W", 1.0), ("hp", 745.699_871_582_270_2), ("PS", 735.498_75)];
    let t = t.trim();
    UNITS.iter().find_map(|(u, s)| {
        let n = t.strip_suffix(u)?.trim();
        n.parse::<f64>().ok().map(|x| x * s)
    })
}

/// Validates `[engine]` into an [`Engine`]: `node_index` maps a node name to its index in the model's
/// inertias, `load_file` returns the text of a file named relative to the model file.
///
/// # Errors
/// Every problem, as diagnostics of element `[engine]` with the field and the span of the value.
pub(crate) fn validate_engine(
    raw: &Spanned<RawEngine>,
    node_index: &dyn Fn(&str) -> Option<usize>,
    load_file: &dyn Fn(&str) -> Result<String, String>,
    default_cylinders: Option<&[usize]>,
) -> Result<Engine, Vec<Diagnostic>> {
    let table = span(raw);
    let r = raw.get_ref();
    let mut v = V { diags: Vec::new() };

    let strokes = match &r.strokes {
        Some(s) if *s.get_ref() == 2 || *s.get_ref() == 4 => Some(*s.get_ref() as u32),
        Some(s) => {
            v.push("strokes", format!("must be 2 or 4, got {}", s.get_ref()), span(s));
            None
        }
        None => {
            v.missing("strokes", "2 or 4", table.clone());
            None
        }
    };
    let cycle = strokes.map(|s| if s == 2 { 2.0 * PI } else { 4.0 * PI });

    let length = |f: &Option<Spanned<RawValue>>, name: &str, v: &mut V| match f {
        Some(x) => v.quantity(x, Quantity::Length, name),
        None => {
            v.missing(name, "a length, e.g. \"120 mm\"", table.clone());
            None
        }
    };
    let bore = length(&r.bore, "bore", &mut v);
    let stroke = length(&r.stroke, "stroke", &mut v);
    let rod = length(&r.connecting_rod, "connecting_rod", &mut v);

    let mass = |f: &Option<Spanned<RawValue>>, name: &str, v: &mut V| match f {
        Some(x) => v.quantity(x, Quantity::Mass, name),
        None => {
            v.missing(name, "a mass in kg (0 allowed), e.g. \"1.9 kg\"", table.clone());
            None
        }
    };
    let m_rec = mass(&r.reciprocating_mass, "reciprocating_mass", &mut v);
    let m_rot = mass(&r.rotating_mass, "rotating_mass", &mut v);

    // Cylinders.
    let mut nodes: Option<Vec<usize>> = None;
    match &r.cylinders {
        None if default_cylinders.is_some() => nodes = default_cylinders.map(|d| d.to_vec()),
        None => {
            v.missing("cylinders", "the node of each cylinder's throw, e.g. [\"throw1\", \"throw2\"]", table.clone())
        }
        Some(list) => {
            let mut out = Vec::new();
            let mut ok = true;
            for name in list.get_ref() {
                match node_index(name.get_ref()) {
                    Some(i) => out.push(i),
                    None => {
                        ok = false;
                        v.push(
                            "cylinders",
                            format!(
                                "unknown node '{}'; each cylinder names the [[inertia]] of its throw",
                                name.get_ref()
                            ),
                            span(name),
                        );
                    }
                }
            }
            if list.get_ref().is_empty() {
                ok = false;
                v.push("cylinders", "at least one cylinder is needed", span(list));
            }
            if ok {
                nodes = Some(out);
            }
        }
    }
    let n_cyl = r.cylinders.as_ref().map(|c| c.get_ref().len()).or(default_cylinders.map(|d| d.len()));

    // Firing.
    let firing = match (&r.firing_order, &r.firing_angles) {
        (Some(_), Some(fa)) => {
            v.push("firing_angles", "give either firing_order or firing_angles, not both", span(fa));
            None
        }
        (None, None) => {
            v.missing(
                "firing_order",
                "firing_order = [1, 3, 4, 2] (equal intervals) or firing_angles in deg per cylinder",
                table.clone(),
            );
            None
        }
        (Some(fo), None) => match (n_cyl, cycle) {
            (Some(n), Some(cycle)) => firing_order(&mut v, fo, n, cycle),
            _ => None,
        },
        (None, Some(fa)) => {
            let mut out = Vec::new();
            let mut ok = true;
            for a in fa.get_ref() {
                match v.angle(a, "firing_angles") {
                    Some(x) => out.push(x),
                    None => ok = false,
                }
            }
            ok.then_some(out)
        }
    };

    // Banks.
    let bank_angle = match &r.bank_angle {
        Some(b) => v.angle(b, "bank_angle"),
        None => Some(0.0),
    };
    let banks = match &r.banks {
        None => Some(None),
        Some(list) => {
            let mut out = Vec::new();
            let mut ok = true;
            for b in list.get_ref() {
                let s = b.get_ref().trim();
                let mut chars = s.chars();
                match (chars.next(), chars.next()) {
                    (Some(c), None) if c.is_ascii_alphabetic() => {
                        out.push((c.to_ascii_uppercase() as u8 - b'A') as usize)
                    }
                    _ => {
                        ok = false;
                        v.push("banks", format!("'{s}' is not a bank; banks are letters \"A\", \"B\", ..."), span(b));
                    }
                }
            }
            ok.then_some(Some(out))
        }
    };

    // Optional values.
    let crankcase = match &r.crankcase_pressure {
        Some(x) => v.quantity(x, Quantity::Pressure, "crankcase_pressure"),
        None => Some(BAR),
    };
    let rated_speed = r.rated_speed.as_ref().map(|x| v.quantity(x, Quantity::Speed, "rated_speed"));
    let rated_power = r.rated_power.as_ref().map(|x| v.power(x, "rated_power"));
    let cr = r.compression_ratio.as_ref().map(|x| v.quantity(x, Quantity::Dimensionless, "compression_ratio"));
    let p_in = r.intake_pressure.as_ref().map(|x| v.quantity(x, Quantity::Pressure, "intake_pressure"));
    let exponent = match &r.polytropic_exponent {
        Some(x) => v.quantity(x, Quantity::Dimensionless, "polytropic_exponent"),
        None => Some(DEFAULT_EXPONENT),
    };

    let source = pressure_source(&mut v, r, table.clone(), cycle, load_file);

    if !v.diags.is_empty() {
        return Err(sorted(v.diags));
    }
    let (
        Some(strokes),
        Some(bore),
        Some(stroke),
        Some(rod),
        Some(nodes),
        Some(firing),
        Some(m_rec),
        Some(m_rot),
        Some(bank_angle),
        Some(banks),
        Some(crankcase),
        Some(exponent),
        Some(source),
    ) = (strokes, bore, stroke, rod, nodes, firing, m_rec, m_rot, bank_angle, banks, crankcase, exponent, source)
    else {
        // Every None above has pushed a diagnostic.
        return Err(vec![Diagnostic::new(ELEMENT, "", "invalid engine").at(table)]);
    };
    let spec = EngineSpec {
        strokes,
        bore,
        stroke,
        connecting_rod: rod,
        cylinders: nodes,
        firing_angles: firing,
        reciprocating_mass: m_rec,
        rotating_mass: m_rot,
        bank_angle,
        banks,
        rated_speed: rated_speed.flatten(),
        rated_power: rated_power.flatten(),
        crankcase_pressure: crankcase,
        compression_ratio: cr.flatten(),
        intake_pressure: p_in.flatten(),
        polytropic_exponent: exponent,
        pressure: source,
    };
    Engine::build(spec).map_err(|ps| {
        sorted(
            ps.into_iter()
                .map(|p| {
                    let at = problem_span(r, &p).or(table.clone());
                    Diagnostic::new(ELEMENT, p.field, p.message).at(at)
                })
                .collect(),
        )
    })
}

fn sorted(mut d: Vec<Diagnostic>) -> Vec<Diagnostic> {
    d.sort_by_key(|d| d.span.as_ref().map_or(usize::MAX, |s| s.start));
    d
}

/// The span of the value a problem is about.
fn problem_span(r: &RawEngine, p: &Problem) -> Option<Range<usize>> {
    fn s<T>(x: &Option<Spanned<T>>) -> Option<Range<usize>> {
        x.as_ref().map(|x| x.span())
    }
    fn item<T>(x: &Option<Spanned<Vec<Spanned<T>>>>, k: Option<usize>) -> Option<Range<usize>> {
        let x = x.as_ref()?;
        match k.and_then(|k| x.get_ref().get(k)) {
            Some(i) => Some(i.span()),
            None => Some(x.span()),
        }
    }
    match p.field {
        "strokes" => s(&r.strokes),
        "bore" => s(&r.bore),
        "stroke" => s(&r.stroke),
        "connecting_rod" => s(&r.connecting_rod),
        "cylinders" => item(&r.cylinders, p.index),
        "firing_angles" => item(&r.firing_angles, p.index).or_else(|| s(&r.firing_order)),
        "firing_order" => s(&r.firing_order),
        "reciprocating_mass" => s(&r.reciprocating_mass),
        "rotating_mass" => s(&r.rotating_mass),
        "pressure" => s(&r.pressure),
        "crankcase_pressure" => s(&r.crankcase_pressure),
        "bank_angle" => s(&r.bank_angle),
        "banks" => item(&r.banks, p.index),
        "rated_speed" => s(&r.rated_speed),
        "rated_power" => s(&r.rated_power),
        "compression_ratio" => s(&r.compression_ratio),
        "intake_pressure" => s(&r.intake_pressure),
        "polytropic_exponent" => s(&r.polytropic_exponent),
        "imep" => s(&r.imep),
        "peak_pressure" => s(&r.peak_pressure),
        "combustion" => s(&r.combustion).or_else(|| s(&r.imep)).or_else(|| s(&r.peak_pressure)),
        _ => None,
    }
}

/// Firing angles from a firing order: cylinder `order[k]` fires at `k cycle / n`.
fn firing_order(v: &mut V, fo: &Spanned<Vec<Spanned<i64>>>, n: usize, cycle: f64) -> Option<Vec<f64>> {
    let list = fo.get_ref();
    let mut seen = vec![0usize; n];
    let mut bad = false;
    for c in list {
        let k = *c.get_ref();
        if k < 1 || k as usize > n {
            v.push("firing_order", format!("cylinder {k} does not exist: the cylinders are numbered 1..{n}"), span(c));
            bad = true;
        } else {
            seen[k as usize - 1] += 1;
        }
    }
    if bad {
        return None;
    }
    let twice: Vec<String> = (0..n).filter(|&i| seen[i] > 1).map(|i| (i + 1).to_string()).collect();
    let missing: Vec<String> = (0..n).filter(|&i| seen[i] == 0).map(|i| (i + 1).to_string()).collect();
    if list.len() != n || !twice.is_empty() || !missing.is_empty() {
        let mut m =
            format!("must be a permutation of 1..{n} (each of the {n} cylinders once), got {} entries", list.len());
        if !twice.is_empty() {
            m.push_str(&format!("; repeated: {}", twice.join(", ")));
        }
        if !missing.is_empty() {
            m.push_str(&format!("; missing: {}", missing.join(", ")));
        }
        v.push("firing_order", m, span(fo));
        return None;
    }
    let mut angles = vec![0.0; n];
    for (k, c) in list.iter().enumerate() {
        angles[*c.get_ref() as usize - 1] = k as f64 * cycle / n as f64;
    }
    Some(angles)
}

/// The pressure source: exactly one of `pressure`, `imep`, `peak_pressure`, `motored = true`.
fn pressure_source(
    v: &mut V,
    r: &RawEngine,
    table: Option<Range<usize>>,
    cycle: Option<f64>,
    load_file: &dyn Fn(&str) -> Result<String, String>,
) -> Option<PressureSource> {
    let motored = r.motored.as_ref().filter(|m| *m.get_ref());
    let given: Vec<(&str, Option<Range<usize>>)> = [
        ("pressure", r.pressure.as_ref().map(|x| x.span())),
        ("imep", r.imep.as_ref().map(|x| x.span())),
        ("peak_pressure", r.peak_pressure.as_ref().map(|x| x.span())),
        ("motored", motored.map(|x| x.span())),
    ]
    .into_iter()
    .filter_map(|(f, s)| s.map(|s| (f, Some(s))))
    .collect();
    const CHOICES: &str = "`pressure` (measured curves), `imep` or `peak_pressure` (built-in \
                           combustion model), or `motored = true`";
    match given.as_slice() {
        [] => {
            v.push("pressure", format!("missing the cylinder pressure: give one of {CHOICES}"), table);
            return None;
        }
        [_] => {}
        [(first, _), rest @ ..] => {
            for (f, s) in rest {
                v.push(f, format!("give only one of {CHOICES}; `{first}` is given already"), s.clone());
            }
            return None;
        }
    }
    let (which, _) = given[0];
    if which != "imep" && which != "peak_pressure" {
        if let Some(c) = &r.combustion {
            v.push("combustion", "is used only by the built-in combustion model (with imep or peak_pressure)", span(c));
            return None;
        }
    }
    match which {
        "pressure" => {
            let p = r.pressure.as_ref().expect("given");
            let cycle = cycle?;
            measured(v, p, cycle, load_file).map(PressureSource::Measured)
        }
        "motored" => Some(PressureSource::Motored),
        _ => {
            let target = if which == "imep" {
                let x = r.imep.as_ref().expect("given");
                CombustionTarget::Imep(v.quantity(x, Quantity::Pressure, "imep")?)
            } else {
                let x = r.peak_pressure.as_ref().expect("given");
                CombustionTarget::PeakPressure(v.quantity(x, Quantity::Pressure, "peak_pressure")?)
            };
            let c = r.combustion.as_ref().map(|c| c.get_ref());
            let angle = |v: &mut V, x: Option<&Spanned<RawValue>>, d: f64| match x {
                Some(x) => v.angle(x, "combustion"),
                None => Some(d.to_radians()),
            };
            let plain = |v: &mut V, x: Option<&Spanned<RawValue>>, d: f64| match x {
                Some(x) => v.quantity(x, Quantity::Dimensionless, "combustion"),
                None => Some(d),
            };
            let start = angle(v, c.and_then(|c| c.start.as_ref()), DEFAULT_START_DEG);
            let duration = angle(v, c.and_then(|c| c.duration.as_ref()), DEFAULT_DURATION_DEG);
            let a = plain(v, c.and_then(|c| c.wiebe_a.as_ref()), DEFAULT_WIEBE_A);
            let m = plain(v, c.and_then(|c| c.wiebe_m.as_ref()), DEFAULT_WIEBE_M);
            Some(PressureSource::Combustion(Combustion {
                start: start?,
                duration: duration?,
                wiebe_a: a?,
                wiebe_m: m?,
                target,
            }))
        }
    }
}

/// `pressure = "file.csv"` or `pressure = [{ file = "...", speed = "1200 rpm" }, ...]`.
fn measured(
    v: &mut V,
    p: &Spanned<toml::Value>,
    cycle: f64,
    load_file: &dyn Fn(&str) -> Result<String, String>,
) -> Option<Vec<PressureCurve>> {
    let at = span(p);
    const FORM: &str = "expected a CSV file name, e.g. pressure = \"pressure.csv\", or a list of \
                        curves by speed, e.g. pressure = [{ file = \"p1200.csv\", speed = \"1200 rpm\" }, \
                        { file = \"p2200.csv\", speed = \"2200 rpm\" }]";
    let load = |v: &mut V, file: &str| -> Option<PressureCurve> {
        let text = match load_file(file) {
            Ok(t) => t,
            Err(e) => {
                v.push("pressure", format!("cannot read '{file}': {e}"), at.clone());
                return None;
            }
        };
        match parse_pressure_csv(&text, cycle) {
            Ok(mut c) => {
                c.source = file.to_string();
                Some(c)
            }
            Err(e) => {
                v.push("pressure", format!("'{file}': {e}"), at.clone());
                None
            }
        }
    };
    match p.get_ref() {
        toml::Value::String(file) => load(v, file).map(|c| vec![c]),
        toml::Value::Array(items) if !items.is_empty() => {
            let mut curves = Vec::new();
            let mut ok = true;
            for (k, item) in items.iter().enumerate() {
                let Some(t) = item.as_table() else {
                    v.push("pressure", format!("entry {}: {FORM}", k + 1), at.clone());
                    ok = false;
                    continue;
                };
                if let Some(key) = t.keys().find(|key| *key != "file" && *key != "speed") {
                    v.push(
                        "pressure",
                        format!("entry {}: unknown key '{key}'; expected 'file' and 'speed'", k + 1),
                        at.clone(),
                    );
                    ok = false;
                    continue;
                }
                let Some(file) = t.get("file").and_then(|f| f.as_str()) else {
                    v.push(
                        "pressure",
                        format!("entry {}: missing file = \"...\" (a CSV file name)", k + 1),
                        at.clone(),
                    );
                    ok = false;
                    continue;
                };
                let speed = match t.get("speed") {
                    None if items.len() == 1 => None,
                    None => {
                        v.push(
                            "pressure",
                            format!(
                                "entry {} ('{file}'): missing speed; with several curves each \
                                 needs its speed, e.g. speed = \"1200 rpm\"",
                                k + 1
                            ),
                            at.clone(),
                        );
                        ok = false;
                        continue;
                    }
                    Some(s) => {
                        let x = match s {
                            toml::Value::Float(x) => Ok(*x),
                            toml::Value::Integer(i) => Ok(*i as f64),
                            toml::Value::String(s) => parse_quantity(s, Quantity::Speed).map_err(|e| e.to_string()),
                            _ => Err("expected a speed, e.g. \"1200 rpm\"".to_string()),
                        };
                        match x {
                            Ok(x) if x.is_finite() && x >= 0.0 => Some(x),
                            Ok(x) => {
                                v.push(
                                    "pressure",
                                    format!("entry {} ('{file}'): speed must be >= 0, got {} rad/s", k + 1, num(x)),
                                    at.clone(),
                                );
                                ok = false;
                                continue;
                            }
                            Err(e) => {
                                v.push("pressure", format!("entry {} ('{file}'): speed: {e}", k + 1), at.clone());
                                ok = false;
                                continue;
                            }
                        }
                    }
                };
                match load(v, file) {
                    Some(mut c) => {
                        c.speed = speed;
                        curves.push(c);
                    }
                    None => ok = false,
                }
            }
            if !ok {
                return None;
            }
            curves.sort_by(|a, b| a.speed.partial_cmp(&b.speed).expect("finite speeds"));
            Some(curves)
        }
        _ => {
            v.push("pressure", FORM, at);
            None
        }
    }
}

/// Reads a text holding an `[engine]` table (and nothing else) into an [`Engine`], exactly as a model file's
/// `[engine]` is read: `node_index` maps a node name to its inertia index, `load_file` returns the text of a
/// pressure file named relative to the model file.
///
/// # Errors
/// Every problem, as diagnostics of element `[engine]` with the field and the byte span in `text`.
pub fn parse_engine_section(
    text: &str,
    node_index: &dyn Fn(&str) -> Option<usize>,
    load_file: &dyn Fn(&str) -> Result<String, String>,
) -> Result<Engine, Vec<Diagnostic>> {
    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Section {
        engine: Option<Spanned<RawEngine>>,
    }
    let s: Section = toml::from_str(text).map_err(|e| {
        let m = e.message().trim();
        let m = if m.contains("untagged enum RawValue") {
            "expected a number (in SI units, angles in deg) or a string with a unit, e.g. \"120 mm\""
        } else {
            m
        };
        vec![Diagnostic::new(ELEMENT, "", m).at(e.span())]
    })?;
    match s.engine {
        Some(raw) => validate_engine(&raw, node_index, load_file, None),
        None => Err(vec![Diagnostic::new(ELEMENT, "", "no [engine] table")]),
    }
}
