//! Campbell diagram and critical speeds.
//!
//! Torsional natural frequencies do not change with speed, so each mode is a horizontal line f_k; an
//! excitation of order q (cycles per revolution of the reference node) at speed n (rpm) has frequency
//! q n / 60. They cross at the critical speed n = 60 f_k / q. Cost O(modes x orders).

use serde::Serialize;

use crate::error::Error;
use crate::modal::Modes;

/// A speed at which an order excites a mode.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CriticalSpeed {
    /// The mode's `index` (as in [`crate::modal::Mode::index`]).
    pub mode: usize,
    /// Excitation order, per revolution of the reference node.
    pub order: f64,
    /// Critical speed of the reference node, rpm.
    pub speed_rpm: f64,
    /// Natural frequency of the mode, Hz.
    pub frequency_hz: f64,
}

/// A mode line of the diagram.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ModeLine {
    /// The mode's index.
    pub mode: usize,
    /// Natural frequency, Hz.
    pub frequency_hz: f64,
}

/// The Campbell diagram: mode lines, order lines and their crossings inside the speed range.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Campbell {
    /// Node whose speed the speeds and orders refer to.
    pub reference: String,
    /// Lower end of the speed range, rpm.
    pub speed_min_rpm: f64,
    /// Upper end of the speed range, rpm.
    pub speed_max_rpm: f64,
    /// Orders drawn.
    pub orders: Vec<f64>,
    /// The elastic modes (rigid-body modes have no crossing).
    pub modes: Vec<ModeLine>,
    /// Every crossing with min <= speed <= max, ascending in speed.
    pub critical_speeds: Vec<CriticalSpeed>,
}

/// Orders 0.5, 1, ..., 12: the half orders of a four-stroke engine.
pub fn default_orders() -> Vec<f64> {
    (1..=24).map(|i| i as f64 * 0.5).collect()
}

/// Checks a list of orders: each finite and positive; duplicates removed, sorted.
///
/// # Errors
/// A message naming the offending order.
pub fn check_orders(mut list: Vec<f64>) -> Result<Vec<f64>, String> {
    if list.is_empty() {
        return Err("the list of orders is empty".into());
    }
    if let Some(bad) = list.iter().find(|q| !(q.is_finite() && **q > 0.0)) {
        return Err(format!("orders must be positive numbers, got {bad}"));
    }
    list.sort_by(f64::total_cmp);
    list.dedup();
    Ok(list)
}

/// Parses `start:stop:step` (both ends included) or a comma list `1,2,4.5`.
///
/// # Errors
/// A message saying what was expected.
///
/// ```
/// assert_eq!(holzer::campbell::parse_orders("0.5:2:0.5").unwrap(), vec![0.5, 1.0, 1.5, 2.0]);
/// assert_eq!(holzer::campbell::parse_orders("1,2,4.5").unwrap(), vec![1.0, 2.0, 4.5]);
/// ```
pub fn parse_orders(text: &str) -> Result<Vec<f64>, String> {
    let num = |s: &str| -> Result<f64, String> {
        s.trim().parse::<f64>().map_err(|_| format!("'{}' is not a number in orders '{text}'", s.trim()))
    };
    if text.contains(':') {
        let parts: Vec<&str> = text.split(':').collect();
        let [a, b, c] = parts[..] else {
            return Err(format!("orders '{text}': expected start:stop:step, e.g. 0.5:12:0.5"));
        };
        let (start, stop, step) = (num(a)?, num(b)?, num(c)?);
        if !(step > 0.0 && step.is_finite() && start > 0.0 && stop >= start && stop.is_finite()) {
            return Err(format!("orders '{text}': need 0 < start <= stop and step > 0"));
        }
        let count = ((stop - start) / step + 1e-9).floor() as usize + 1;
        if count > 100_000 {
            return Err(format!("orders '{text}' gives {count} orders; at most 100000"));
        }
        // Multiply, do not accumulate, so 0.1:1:0.1 ends on 1.0, then round off the last bits.
        let round = |x: f64| (x * 1e9).round() / 1e9;
        check_orders((0..count).map(|i| round(start + i as f64 * step)).collect())
    } else {
        check_orders(text.split(',').map(num).collect::<Result<Vec<_>, _>>()?)
    }
}

/// Critical speeds of the elastic `modes` for `orders` inside `[min, max]` rpm of the reference node.
///
/// # Errors
/// [`Error::Input`] for an empty or inverted speed range, or invalid orders.
pub fn campbell(modes: &Modes, orders: &[f64], speed_rpm: (f64, f64)) -> Result<Campbell, Error> {
    let (lo, hi) = speed_rpm;
    if !(lo.is_finite() && hi.is_finite() && lo >= 0.0 && hi > lo) {
        return Err(Error::Input(format!("speed range {lo}:{hi} rpm: need 0 <= min < max")));
    }
    let orders = check_orders(orders.to_vec()).map_err(Error::Input)?;
    let lines: Vec<ModeLine> = modes
        .modes
        .iter()
        .filter(|m| !m.rigid_body)
        .map(|m| ModeLine { mode: m.index, frequency_hz: m.frequency_hz })
        .collect();
    let mut critical = Vec::new();
    for l in &lines {
        for &q in &orders {
            let n = 60.0 * l.frequency_hz / q;
            if n >= lo && n <= hi {
                critical.push(CriticalSpeed { mode: l.mode, order: q, speed_rpm: n, frequency_hz: l.frequency_hz });
            }
        }
    }
    critical.sort_by(|a, b| a.speed_rpm.total_cmp(&b.speed_rpm));
    Ok(Campbell {
        reference: modes.reference.clone(),
        speed_min_rpm: lo,
        speed_max_rpm: hi,
        orders,
        modes: lines,
        critical_speeds: critical,
    })
}
