//! Steady-state forced response over a speed range, per order and in phase-correct synthesis.
//!
//! At each speed Omega of the reference node and each excitation order q (per revolution of the reference),
//! the harmonic torque vector T solves D(w) X = T with w = q Omega and D = K (1 + i eta) + i w C - w^2 J
//! ([`kernel`], O(N) per solve on trees). From X follow, in each node's own speed frame:
//!
//! | quantity | at | unit | meaning |
//! |---|---|---|---|
//! | `angle` | every node | rad | vibratory angle |
//! | `twist` | every shaft (end to end), every damper (ring to hub), every coupling (linearised), every `[analysis] twists` pair | rad | relative angle |
//! | `torque` | every shaft element, damper and coupling (linearised) | N m | (k (1 + i eta) + i w c) x twist of the element |
//! | `stress` | every element of a geometric shaft | Pa | tau = 16 T do / (pi (do^4 - di^4)) in its most stressed section |
//! | `damper_power` | every damper | W | mean dissipated power (w^2 c + w eta k) |dtheta|^2 / 2 |
//!
//! A shaft split into n > 1 segments reports `torque` and `stress` per element at `<shaft>/1` ..
//! `<shaft>/n` (torque varies along a shaft with inertia) and `twist` end to end at `<shaft>`.
//! Per order the value is the single amplitude |X|; the synthesis of all orders over one cycle is reported
//! as its half-range (max - min) / 2 ([`synthesis`]); for `damper_power` the synthesis is the total power.
//!
//! Cost: O(N) per speed and order on trees (O(N^3) with loops or modal damping), plus the synthesis,
//! O(P Q) per output per speed for P samples of the cycle and Q orders.

pub mod checks;
pub mod compare;
pub mod crank;
pub mod engine;
pub mod kernel;
mod lanes;
mod loads;
mod probe;
pub mod synthesis;

use faer::c64;
use serde::ser::SerializeStruct;
use serde::{Serialize, Serializer};

use crate::error::Error;
use crate::places::Places;
use crate::system::System;
use kernel::DynamicStiffness;
use loads::merge;
pub use loads::{Excitation, Load, TorqueSources};
use probe::{outputs, shares, Output};
use rayon::prelude::*;
use synthesis::{SynthesisScratch, Synthesizer};

/// What to compute. [`forced_response`] needs the speeds; [`crate::Study::forced`] takes the model file's
/// `[analysis] speed_range` (201 speeds) when none are given and puts its `[analysis] twists` first.
///
/// ```
/// let options = holzer::forced::ForcedOptions::default().speeds_rpm(1100.0, 2400.0, 10.0).orders(&[2.0, 4.0]);
/// assert_eq!(options.speeds_rpm.len(), 131);
/// ```
#[derive(Clone, Debug, Default, PartialEq)]
#[non_exhaustive]
pub struct ForcedOptions {
    /// Speeds of the reference node, rpm.
    pub speeds_rpm: Vec<f64>,
    /// Keep only these orders (per revolution of the reference); all when `None`.
    pub orders: Option<Vec<f64>>,
    /// Pairs of nodes whose relative twist is reported.
    pub twists: Vec<(String, String)>,
    /// Misfiring or cut-out cylinder of the engine.
    pub engine: crate::model::engine::ExcitationOptions,
    /// With a `[crankshaft]`: the response of its equivalent torsional chain to the cylinder torques
    /// instead of the 3D frame's to the pin forces ([`crank`]), which [`crate::Study::forced`] gives by
    /// default.
    pub torsional_only: bool,
    /// Compute only these `(quantity, place)` outputs (the torsional sweep; all when `None`): a study that
    /// wants a few peaks need not synthesise every place.
    pub only: Option<Vec<(String, String)>>,
}

impl ForcedOptions {
    /// Speeds `start..=stop` in steps of `step`, rpm (as [`parse_speeds`] makes them: the last speed is
    /// `stop` even when the step does not divide the range). An invalid range gives no speeds, which
    /// [`forced_response`] rejects.
    pub fn speeds_rpm(mut self, start: f64, stop: f64, step: f64) -> Self {
        self.speeds_rpm = parse_speeds(&format!("{start}:{stop}:{step}")).unwrap_or_default();
        self
    }

    /// These speeds, rpm.
    pub fn speed_list_rpm(mut self, speeds: &[f64]) -> Self {
        self.speeds_rpm = speeds.to_vec();
        self
    }

    /// Keep only these orders (per revolution of the reference node).
    pub fn orders(mut self, orders: &[f64]) -> Self {
        self.orders = Some(orders.to_vec());
        self
    }

    /// Also report the twist of node `a` against node `b` (place `<a>-<b>`).
    pub fn twist(mut self, a: &str, b: &str) -> Self {
        self.twists.push((a.to_string(), b.to_string()));
        self
    }

    /// Cylinder `n` (from 1) misfires.
    pub fn misfire(mut self, n: usize) -> Self {
        self.engine.misfire = Some(n);
        self
    }

    /// Cylinder `n` (from 1) is cut out.
    pub fn cut_out(mut self, n: usize) -> Self {
        self.engine.cut_out = Some(n);
        self
    }
}

/// The order of a series: one order, or the synthesis of all.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum OrderKey {
    /// A single order.
    Order(f64),
    /// All orders together.
    Synthesis,
}

impl Serialize for OrderKey {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            OrderKey::Order(q) => s.serialize_f64(*q),
            OrderKey::Synthesis => s.serialize_str("synthesis"),
        }
    }
}

/// One quantity at one place for one order (or the synthesis), over the speeds.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Series {
    /// `angle`, `twist`, `torque`, `stress` or `damper_power`.
    pub quantity: &'static str,
    /// Node, shaft (element), damper or node pair.
    pub at: String,
    /// Order or synthesis.
    pub order: OrderKey,
    /// Unit of the values.
    pub unit: &'static str,
    /// Values aligned with [`ForcedResponse::speeds_rpm`]: single amplitudes; the synthesis' half-range.
    pub values: Vec<f64>,
}

/// The forced response over the speed range.
#[derive(Clone, Debug, PartialEq)]
pub struct ForcedResponse {
    /// Reference node.
    pub reference: String,
    /// Speeds of the reference node, rpm.
    pub speeds_rpm: Vec<f64>,
    /// Orders present (per revolution of the reference).
    pub orders: Vec<f64>,
    /// All series.
    pub series: Vec<Series>,
    /// The checks of rated couplings and dampers (see [`checks`]); empty when no element is rated.
    pub checks: Vec<checks::Check>,
}

impl Serialize for ForcedResponse {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut st = s.serialize_struct("ForcedResponse", 5)?;
        st.serialize_field("reference", &self.reference)?;
        st.serialize_field("speeds_rpm", &self.speeds_rpm)?;
        st.serialize_field("orders", &self.orders)?;
        st.serialize_field("series", &self.series)?;
        st.serialize_field("checks", &self.checks)?;
        st.end()
    }
}

impl ForcedResponse {
    /// The series of `quantity` at `at` for `order`, if present.
    pub fn find(&self, quantity: &str, at: &str, order: OrderKey) -> Option<&Series> {
        self.series.iter().find(|s| s.quantity == quantity && s.at == at && s.order == order)
    }
}

/// Steps of a speed range given as MIN:MAX only (the `[analysis] speed_range` default and `--speed MIN:MAX`).
pub const DEFAULT_SPEED_STEPS: usize = 200;

/// Most speeds in one sweep (results are held in memory: speeds x orders x outputs values).
pub const MAX_SPEEDS: usize = 20_000;

/// Relative tolerance for two orders to be the same.
const ORDER_TOLERANCE: f64 = 1e-9;

/// The steady-state response of `system` to `excitation` at every speed.
///
/// # Errors
/// [`Error::Input`] for an empty speed list, unknown twist nodes or twist across speed frames;
/// [`Error::Analysis`] when an undamped system is driven exactly at a natural frequency.
pub fn forced_response(
    system: &System,
    excitation: &dyn Excitation,
    options: &ForcedOptions,
) -> Result<ForcedResponse, Error> {
    if options.speeds_rpm.is_empty() {
        return Err(Error::Input("no speeds to compute".into()));
    }
    let ds = DynamicStiffness::new(system, system.modal_damping)?;
    let mut outs = outputs(system, &Places::new(system), &options.twists)?;
    if let Some(only) = &options.only {
        outs.retain(|o| only.iter().any(|(q, at)| o.quantity == q && o.at == *at));
    }
    let rpm_to_rad = crate::units::RPM_TO_RAD_S;

    // Loads per speed (in parallel when the excitation can be shared); the set of orders is the union
    // over speeds.
    let keep = options.orders.as_deref();
    let per_speed: Vec<Vec<Load>> = match excitation.as_sync() {
        Some(e) => options
            .speeds_rpm
            .par_iter()
            .with_min_len(SPEEDS_PER_TASK)
            .map(|&rpm| Ok(merge(e.merged_loads(system, rpm * rpm_to_rad)?, keep)))
            // All results first, then the first error in speed order: the same on any thread count.
            .collect::<Vec<Result<_, Error>>>()
            .into_iter()
            .collect::<Result<_, Error>>()?,
        None => options
            .speeds_rpm
            .iter()
            .map(|&rpm| Ok(merge(excitation.merged_loads(system, rpm * rpm_to_rad)?, keep)))
            .collect::<Result<_, Error>>()?,
    };
    let mut orders: Vec<f64> = Vec::new();
    for l in per_speed.iter().flatten() {
        if !orders.iter().any(|q| (q - l.order).abs() <= ORDER_TOLERANCE * l.order) {
            orders.push(l.order);
        }
    }
    orders.sort_by(f64::total_cmp);
    if orders.is_empty() {
        let mut excited: Vec<f64> =
            excitation.loads(system, options.speeds_rpm[0] * rpm_to_rad)?.iter().map(|l| l.order).collect();
        excited.sort_by(f64::total_cmp);
        excited.dedup_by(|a, b| (*a - *b).abs() <= ORDER_TOLERANCE * b.abs());
        let list: Vec<String> = excited
            .iter()
            .map(|q| format!("{:.6}", q).trim_end_matches('0').trim_end_matches('.').to_string())
            .collect();
        return Err(Error::Input(format!(
            "none of the requested orders is excited; the excitation has orders {} (per revolution of the reference)",
            if list.is_empty() { "none".to_string() } else { list.join(", ") }
        )));
    }
    if let Some(why) = options.speeds_rpm.iter().find_map(|&n| crate::units::speed_problem(n)) {
        return Err(Error::Input(format!("speeds: {why}")));
    }
    if options.speeds_rpm.len() > MAX_SPEEDS {
        return Err(Error::Input(format!("{} speeds; at most {MAX_SPEEDS}", options.speeds_rpm.len())));
    }
    let synth = Synthesizer::new(&orders);
    let nq = orders.len();
    let ns = options.speeds_rpm.len();
    // Speeds are independent: each row is computed alone (in parallel on rayon's pool, with per-thread
    // work buffers), so the rows do not depend on the number of threads.
    let shared = shares(&outs);
    let sweep = Sweep { system, ds: &ds, outs: &outs, shared: &shared, orders: &orders, synth: &synth };
    let rows: Vec<Result<Vec<f64>, Error>> = per_speed
        .par_iter()
        .zip(&options.speeds_rpm)
        .with_min_len(SPEEDS_PER_TASK)
        .map_init(|| synth.scratch(), |buf, (loads, &rpm)| sweep.row(loads, rpm, buf))
        .collect();
    let rows = rows.into_iter().collect::<Result<Vec<_>, Error>>()?;
    // values[output][order or synthesis (index nq)][speed], filled a block of speeds at a time: one
    // speed's row at a time would write each value to another cache line.
    // Outputs in parallel (each its own series: the same values on any thread count).
    let values: Vec<Vec<Vec<f64>>> = (0..outs.len())
        .into_par_iter()
        .map(|oi| {
            let mut v = vec![vec![0.0; ns]; nq + 1];
            for (b, block) in rows.chunks(TRANSPOSE_BLOCK).enumerate() {
                let at = b * TRANSPOSE_BLOCK;
                for (qi, v) in v.iter_mut().enumerate() {
                    for (x, row) in v[at..at + block.len()].iter_mut().zip(block) {
                        *x = row[oi * (nq + 1) + qi];
                    }
                }
            }
            v
        })
        .collect();
    // Valid but extreme values overflow or underflow: a result that is not finite is refused, not printed.
    for (o, vals) in outs.iter().zip(&values) {
        if let Some(si) = (0..ns).find(|&si| vals.iter().any(|v| !v[si].is_finite())) {
            return Err(Error::Analysis(format!(
                "{}@{} is not finite at {} rpm: the model's values overflow or underflow (see its plausibility \
                 warnings)",
                o.quantity, o.at, options.speeds_rpm[si]
            )));
        }
    }
    let mut series = Vec::with_capacity(outs.len() * (nq + 1));
    for (o, vals) in outs.iter().zip(values) {
        for (qi, v) in vals.into_iter().enumerate() {
            let order = if qi < nq { OrderKey::Order(orders[qi]) } else { OrderKey::Synthesis };
            series.push(Series { quantity: o.quantity, at: o.at.clone(), order, unit: o.unit, values: v });
        }
    }
    let mut response = ForcedResponse {
        reference: system.nodes[system.reference].name.clone(),
        speeds_rpm: options.speeds_rpm.clone(),
        orders,
        series,
        checks: Vec::new(),
    };
    response.checks = checks::checks(system, &response);
    Ok(response)
}

/// Speeds of a sweep handed to one parallel task at least (a row takes microseconds).
const SPEEDS_PER_TASK: usize = 8;

/// Speeds whose rows are moved into the series together.
const TRANSPOSE_BLOCK: usize = 16;

/// What every speed of a sweep shares.
struct Sweep<'a> {
    system: &'a System,
    ds: &'a DynamicStiffness,
    outs: &'a [Output],
    /// Per output, the earlier output whose synthesis times a factor is its own ([`shares`]).
    shared: &'a [Option<(usize, f64)>],
    orders: &'a [f64],
    synth: &'a Synthesizer,
}

impl Sweep<'_> {
    /// The values of one speed: `[output][order or synthesis]` flattened (outputs x (orders + 1)).
    fn row(&self, loads: &[Load], rpm: f64, buf: &mut SynthesisScratch) -> Result<Vec<f64>, Error> {
        let nq = self.orders.len();
        let omega = rpm * crate::units::RPM_TO_RAD_S;
        let active: Vec<&Load> = loads.iter().filter(|l| l.order * omega != 0.0).collect();
        let ws: Vec<f64> = active.iter().map(|l| l.order * omega).collect();
        let mut xs: Vec<c64> = active.iter().flat_map(|l| l.torque.iter().copied()).collect();
        if let Err(e) = self.ds.solve_many_flat_at(&ws, omega, &mut xs) {
            return Err(explain_failure(self.system, self.ds, &active, &ws, rpm, e));
        }
        let at: Vec<usize> = active
            .iter()
            .map(|l| self.orders.iter().position(|q| (q - l.order).abs() <= ORDER_TOLERANCE * l.order).unwrap_or(0))
            .collect();
        let mut row = vec![0.0; self.outs.len() * (nq + 1)];
        let mut z = vec![c64::new(0.0, 0.0); nq];
        // Output by output: its amplitudes at every order, then its synthesis (or a multiple of an earlier
        // output's).
        for (oi, (o, &shared)) in self.outs.iter().zip(self.shared).enumerate() {
            let power = o.probe.is_power();
            let values = &mut row[oi * (nq + 1)..(oi + 1) * (nq + 1)];
            for ((x, &w), &qi) in xs.chunks_exact(self.ds.dofs().max(1)).zip(&ws).zip(&at) {
                z[qi] = o.probe.read(x, w, omega);
                values[qi] = if power { z[qi].re } else { synthesis::magnitude(z[qi]) };
            }
            let synthesis = match shared {
                Some((base, factor)) => factor * row[base * (nq + 1) + nq],
                None if power => z.iter().map(|z| z.re).sum(),
                None => self.synth.half_range(&z, buf),
            };
            row[oi * (nq + 1) + nq] = synthesis;
        }
        Ok(row)
    }
}

/// The failed solve named: which order at which speed, and whether a natural frequency is there (an
/// undamped resonance) or not (then a value overflowed). Runs only after a failure.
fn explain_failure(system: &System, ds: &DynamicStiffness, loads: &[&Load], ws: &[f64], rpm: f64, e: Error) -> Error {
    let mut scratch = vec![c64::new(0.0, 0.0); system.dofs()];
    let failed = loads.iter().zip(ws).find(|(l, &w)| {
        let mut t = l.torque.clone();
        ds.solve(w, &mut t, &mut scratch).is_err()
    });
    let Some((load, &w)) = failed else { return e };
    let f = w / (2.0 * std::f64::consts::PI);
    let at = format!(
        "order {} at {} rpm ({} Hz)",
        crate::units::num(load.order),
        crate::units::num(rpm),
        crate::units::num(f)
    );
    let modes = crate::modal::modes(system, &crate::modal::ModalOptions::default().skip_damped(true));
    let nearest = modes.ok().and_then(|m| {
        m.modes
            .into_iter()
            .filter(|m| !m.rigid_body)
            .min_by(|a, b| (a.frequency_hz - f).abs().total_cmp(&(b.frequency_hz - f).abs()))
    });
    Error::Analysis(match nearest {
        Some(m) if (m.frequency_hz - f).abs() <= 1e-6 * f => format!(
            "the response is unbounded at {at}: mode {} ({} Hz) has no damping and is excited exactly at \
             resonance; add damping (loss_factor, [damping] modal_ratio or a damper) or step past this speed",
            m.number,
            crate::units::num(m.frequency_hz)
        ),
        Some(m) => format!(
            "the dynamic stiffness cannot be solved at {at}, and this is no resonance: the nearest natural \
             frequency is {} Hz (mode {}); a value of the model overflows double precision (see the warnings)",
            crate::units::num(m.frequency_hz),
            m.number
        ),
        None => format!("the dynamic stiffness cannot be solved at {at}: {e}"),
    })
}

/// Speeds of a sweep, rpm, from text: `V` (one speed), `MIN:MAX` ([`DEFAULT_SPEED_STEPS`] equal steps, both
/// ends included) or `START:STOP:STEP` (STOP included, also when the step does not divide the range). Each
/// value is rpm when bare, or carries its unit (`1100 rpm`, `200 rad/s`).
///
/// # Errors
/// A message naming the text when it does not read, the range is empty or reversed, a speed is above
/// [`crate::units::MAX_SPEED_RPM`], or there would be more than [`MAX_SPEEDS`] speeds.
///
/// ```
/// use holzer::forced::parse_speeds;
/// assert_eq!(parse_speeds("1000:2000:500").unwrap(), vec![1000.0, 1500.0, 2000.0]);
/// assert_eq!(parse_speeds("0:1000").unwrap().len(), 201);
/// assert_eq!(parse_speeds("60 rad/s").unwrap().len(), 1);
/// assert!(parse_speeds("1e160").is_err());
/// ```
pub fn parse_speeds(text: &str) -> Result<Vec<f64>, String> {
    let parts: Vec<&str> = text.split(':').collect();
    let within = if parts.len() > 1 { format!(" in '{text}'") } else { String::new() };
    let num = |s: &str| -> Result<f64, String> {
        let s = s.trim();
        let v = match s.parse::<f64>() {
            Ok(v) => v,
            Err(_) => crate::units::parse_quantity(s, crate::units::Quantity::Speed)
                .map(|w| w * crate::units::RAD_S_TO_RPM)
                .map_err(|e| format!("'{s}'{within} is not a speed: {e}"))?,
        };
        match crate::units::speed_problem(v) {
            Some(why) => Err(format!("'{s}'{within}: {why}")),
            None => Ok(v),
        }
    };
    let (start, stop, step) = match parts[..] {
        [a] => {
            let v = num(a)?;
            (v, v, 1.0)
        }
        [a, b] => {
            let (a, b) = (num(a)?, num(b)?);
            (a, b, (b - a) / DEFAULT_SPEED_STEPS as f64)
        }
        [a, b, c] => (
            num(a)?,
            num(b)?,
            c.trim().parse::<f64>().map_err(|_| format!("step '{}' in '{text}' is not a number of rpm", c.trim()))?,
        ),
        _ => {
            return Err(format!(
                "speeds '{text}': expected SPEED, MIN:MAX or START:STOP:STEP in rpm, e.g. 1100:2400:10"
            ))
        }
    };
    let single = parts.len() == 1;
    if !(stop >= start && (single || stop > start) && step > 0.0 && step.is_finite()) {
        return Err(format!("speeds '{text}': need 0 <= start < stop and step > 0"));
    }
    let count = ((stop - start) / step + 1e-9).floor();
    if count >= MAX_SPEEDS as f64 {
        return Err(format!("speeds '{text}' gives {} speeds; at most {MAX_SPEEDS}", count + 1.0));
    }
    let count = count as usize + 1;
    let mut v: Vec<f64> = (0..count).map(|i| ((start + i as f64 * step) * 1e9).round() / 1e9).collect();
    if (v[count - 1] - stop).abs() > 1e-9 * stop.max(1.0) {
        v.push(stop);
    }
    Ok(v)
}
