//! Campbell diagram and critical speeds.
//!
//! Torsional natural frequencies do not change with speed, so each mode is a horizontal line f_k; an
//! excitation of order q (cycles per revolution of the reference node) at speed n (rpm) has frequency
//! q n / 60. They cross at the critical speed n = 60 f_k / q. Cost O(modes x orders). A model whose
//! couplings stiffen with the torque they carry, or damp by speed, has lines that bend: [`speed_dependent`]
//! recomputes and tracks them.

use serde::Serialize;

use crate::error::Error;
use crate::modal::Modes;
pub use crate::model::orders::{check_orders, default_orders, parse_orders};

mod speed;
pub use speed::{speed_dependent, SPEED_STEPS};

/// A speed at which an order excites a mode.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CriticalSpeed {
    /// The mode's `index` (as in [`crate::modal::Mode::index`]).
    pub mode: usize,
    /// The mode's `number` (as in [`crate::modal::Mode::number`]: 1 = the first elastic mode).
    pub number: usize,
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
    /// The mode's number (1 = the first elastic mode).
    pub number: usize,
    /// Natural frequency, Hz.
    pub frequency_hz: f64,
    /// The mode's kind (torsion, bending, axial) for the coupled 3D model of a `[crankshaft]`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kind: Option<crate::modal::coupled::ModeKind>,
    /// What its shape says ([`crate::modal::Mode::label`]; at the lowest speed for a speed-dependent
    /// diagram).
    pub label: String,
    /// A speed-dependent diagram's line: the frequency at each of [`Campbell::speeds_rpm`], Hz, the mode
    /// tracked by MAC from speed to speed (`None` where it is lost).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub frequencies_hz: Option<Vec<Option<f64>>>,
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
    /// What gives each order of `orders` (same order, same length).
    pub order_sources: Vec<OrderSource>,
    /// The speeds of a speed-dependent diagram (`--speed-dependent`), rpm; empty otherwise.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub speeds_rpm: Vec<f64>,
}

/// An order of the diagram and what excites the model at it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct OrderSource {
    /// Order per revolution of the reference node.
    pub order: f64,
    /// `"engine"`, `"excitation '<name>'"`, or `"orders"` for a list given by the caller or the model's
    /// `[analysis] orders`; several that share the order are joined by `" + "`.
    pub source: String,
    /// For a model with an engine, whether the order is one of its major orders (every cylinder in
    /// phase, [`crate::excitation::order_classes`]); absent for an order only an excitation gives.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub major: Option<bool>,
}

impl OrderSource {
    /// `order` given by `source`, not an engine order.
    pub fn new(order: f64, source: impl Into<String>) -> OrderSource {
        OrderSource { order, source: source.into(), major: None }
    }
}

/// Orders closer than this (relative) are one line: a source's order converted to the reference frame
/// carries rounding (4 / 3.5 and 8 / 7 must meet).
const SAME_ORDER: f64 = 1e-9;

/// Sorts `list` by order and merges the entries of one order (sources joined, major if any is).
///
/// # Errors
/// [`Error::Input`] for an empty list or an order that is not finite and positive.
pub(super) fn merge(mut list: Vec<OrderSource>) -> Result<Vec<OrderSource>, Error> {
    check_orders(list.iter().map(|o| o.order).collect()).map_err(Error::Input)?;
    list.sort_by(|a, b| a.order.total_cmp(&b.order));
    let mut out: Vec<OrderSource> = Vec::with_capacity(list.len());
    for o in list {
        match out.last_mut() {
            Some(last) if (o.order - last.order).abs() <= SAME_ORDER * last.order => {
                if !last.source.split(" + ").any(|s| s == o.source) {
                    last.source = format!("{} + {}", last.source, o.source);
                }
                last.major = match (last.major, o.major) {
                    (None, None) => None,
                    (a, b) => Some(a.unwrap_or(false) || b.unwrap_or(false)),
                };
            }
            _ => out.push(o),
        }
    }
    Ok(out)
}

/// Critical speeds of the elastic `modes` for `orders` inside `[min, max]` rpm of the reference node; every
/// order's source is `"orders"`.
///
/// # Errors
/// [`Error::Input`] for an empty or inverted speed range, or invalid orders.
pub fn campbell(modes: &Modes, orders: &[f64], speed_rpm: (f64, f64)) -> Result<Campbell, Error> {
    campbell_of(modes, orders.iter().map(|&q| OrderSource::new(q, "orders")).collect(), speed_rpm)
}

/// As [`campbell`] for orders that say where they come from; entries of one order are merged.
///
/// # Errors
/// As [`campbell`].
pub fn campbell_of(modes: &Modes, orders: Vec<OrderSource>, speed_rpm: (f64, f64)) -> Result<Campbell, Error> {
    let (lo, hi) = speed_rpm;
    if let Some(why) = crate::units::speed_problem(lo).or_else(|| crate::units::speed_problem(hi)) {
        return Err(Error::Input(format!("speed range: {why}")));
    }
    if hi <= lo {
        return Err(Error::Input(format!("speed range {lo}:{hi} rpm: need 0 <= min < max")));
    }
    let order_sources = merge(orders)?;
    let orders: Vec<f64> = order_sources.iter().map(|o| o.order).collect();
    let lines: Vec<ModeLine> = modes
        .modes
        .iter()
        .filter(|m| !m.rigid_body)
        .map(|m| ModeLine {
            mode: m.index,
            number: m.number,
            frequency_hz: m.frequency_hz,
            kind: m.kind,
            label: m.label.clone(),
            frequencies_hz: None,
        })
        .collect();
    let mut critical = Vec::new();
    for l in &lines {
        for &q in &orders {
            let n = 60.0 * l.frequency_hz / q;
            if n >= lo && n <= hi {
                critical.push(CriticalSpeed {
                    mode: l.mode,
                    number: l.number,
                    order: q,
                    speed_rpm: n,
                    frequency_hz: l.frequency_hz,
                });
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
        order_sources,
        speeds_rpm: Vec::new(),
    })
}

/// What a [`crate::Study::campbell`] draws: orders and speed range, and which modes.
///
/// Without orders: the model file's `[analysis] orders`, else the orders that excite the model: the
/// engine's (half orders 0.5..12, whole orders 1..12 for a two-stroke) and each `[[excitation]]`'s, in
/// the reference frame; a model with neither gets half orders 0.5..12. Without a speed range: `[analysis] speed_range`, else 0..3000 rpm.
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
    /// Only the modes of this kind (coupled 3D modes of a `[crankshaft]`; every mode of a torsional model
    /// is torsion).
    pub kind: Option<crate::modal::coupled::ModeKind>,
    /// Recompute the modes at each of `speed_steps + 1` speeds with the couplings linearised there
    /// ([`speed_dependent`]), instead of one modal analysis.
    pub speed_dependent: bool,
    /// Intervals of the speed range for a speed-dependent diagram (default [`SPEED_STEPS`]).
    pub speed_steps: Option<usize>,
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

    /// Only modes of this kind.
    pub fn kind(mut self, kind: crate::modal::coupled::ModeKind) -> Self {
        self.kind = Some(kind);
        self
    }

    /// With these modal options.
    pub fn modal(mut self, modal: crate::modal::ModalOptions) -> Self {
        self.modal = modal;
        self
    }
}
