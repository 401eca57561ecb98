//! Campbell diagram and critical speeds.
//!
//! Torsional natural frequencies do not change with speed, so each mode is a horizontal line f_k; an
//! excitation of order q (cycles per revolution of the reference node) at speed n (rpm) has frequency
//! q n / 60. They cross at the critical speed n = 60 f_k / q. Cost O(modes x orders).

use serde::Serialize;

use crate::error::Error;
use crate::modal::Modes;
pub use crate::model::orders::{check_orders, default_orders, parse_orders};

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

/// What a [`crate::Study::campbell`] draws: orders and speed range, and which modes.
///
/// Without orders: the model file's `[analysis] orders`, else the engine's (whole orders 1..12 for a
/// two-stroke), else half orders 0.5..12. Without a speed range: `[analysis] speed_range`, else 0..3000 rpm.
///
/// ```
/// let options = holzer::campbell::CampbellOptions::default().orders(&[1.0, 2.0]).speed_rpm(0.0, 6000.0);
/// assert_eq!(options.speed_rpm, Some((0.0, 6000.0)));
/// ```
#[derive(Clone, Debug, Default, PartialEq)]
#[non_exhaustive]
pub struct CampbellOptions {
    /// Orders per revolution of the reference node.
    pub orders: Option<Vec<f64>>,
    /// Speed range of the reference node, rpm.
    pub speed_rpm: Option<(f64, f64)>,
    /// Which modes.
    pub modal: crate::modal::ModalOptions,
}

impl CampbellOptions {
    /// Draw these orders.
    pub fn orders(mut self, orders: &[f64]) -> Self {
        self.orders = Some(orders.to_vec());
        self
    }

    /// Over `min..max` rpm of the reference node.
    pub fn speed_rpm(mut self, min: f64, max: f64) -> Self {
        self.speed_rpm = Some((min, max));
        self
    }

    /// With these modal options.
    pub fn modal(mut self, modal: crate::modal::ModalOptions) -> Self {
        self.modal = modal;
        self
    }
}
