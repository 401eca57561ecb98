//! The speed-dependent Campbell diagram: at each speed of a grid the couplings are linearised where they
//! work (a progressive coupling's tangent at its mean torque, a damping table's value,
//! [`crate::model::Coupling::linearised_at`]), the undamped modes recomputed and tracked from speed to
//! speed by MAC ([`crate::modal::label::track`]), so each line keeps its mode where lines approach or
//! cross. A critical speed is where a line f(n) meets an order line q n / 60: a sign change of
//! f(n) - q n / 60 between two grid speeds, placed by linear interpolation (error O(step^2 f'')).
//!
//! Cost: (steps + 1) x (assembly + modal analysis) + tracking O(steps x modes^2 x DOFs).

use super::{merge, Campbell, CriticalSpeed, ModeLine, OrderSource};
use crate::error::Error;
use crate::modal::{self, label, ModalOptions, Modes};
use crate::model::Model;
use crate::system::System;
use crate::units::RAD_S_TO_RPM;

/// Intervals of the speed range when not given.
pub const SPEED_STEPS: usize = 200;

/// The model as the linear analyses see it at reference speed `w` (rad/s): every speed-dependent
/// coupling a linear spring at its own speed (|speed ratio| x w).
fn linearised(model: &Model, system: &System, w: f64) -> Model {
    let mut out = model.clone();
    for c in out.couplings.iter_mut().filter(|c| c.speed_dependent()) {
        let ratio = c
            .ends
            .iter()
            .find_map(|e| match *e {
                crate::model::End::Node(i) => system.nodes.iter().find(|n| n.inertia_index == Some(i)),
                crate::model::End::Ground => None,
            })
            .map_or(1.0, |n| n.ratio.abs());
        *c = c.linearised_at(ratio * w);
    }
    out
}

/// The speed-dependent diagram of `model` (assembled as `system`, reduced to `reference`) over
/// `speed_rpm` in `steps` intervals, for `orders`; the modes of `modal` (undamped, the torsional chain of
/// a `[crankshaft]`).
///
/// # Errors
/// [`Error::Input`] for a bad speed range or fewer than 1 step; as [`modal::modes`] at any speed.
pub fn speed_dependent(
    model: &Model,
    system: &System,
    reference: Option<&str>,
    orders: Vec<OrderSource>,
    speed_rpm: (f64, f64),
    steps: usize,
    modal: &ModalOptions,
) -> Result<Campbell, Error> {
    let (lo, hi) = speed_rpm;
    let mut diagram = super::campbell_of(&modal::modes(system, modal)?, orders.clone(), speed_rpm)?;
    if steps == 0 || steps > 100_000 {
        return Err(Error::Input(format!("speed-dependent Campbell: {steps} speed steps; expected 1 .. 100000")));
    }
    let speeds: Vec<f64> = (0..=steps).map(|i| lo + (hi - lo) * i as f64 / steps as f64).collect();
    let options = modal.clone().skip_damped(true);
    let analyses: Vec<Modes> = speeds
        .iter()
        .map(|&n| modal::modes(&System::new(&linearised(model, system, n / RAD_S_TO_RPM), reference)?, &options))
        .collect::<Result<_, _>>()?;
    let tracks = label::track(&analyses);
    let first = &analyses[0];
    diagram.modes = tracks
        .iter()
        .map(|t| {
            let m = &first.modes[t[0].expect("a line starts at the first speed")];
            let f: Vec<Option<f64>> =
                t.iter().zip(&analyses).map(|(i, a)| i.map(|i| a.modes[i].frequency_hz)).collect();
            ModeLine {
                mode: m.index,
                number: m.number,
                frequency_hz: m.frequency_hz,
                kind: m.kind,
                label: m.label.clone(),
                frequencies_hz: Some(f),
            }
        })
        .collect();
    let orders: Vec<f64> = merge(orders)?.iter().map(|o| o.order).collect();
    diagram.critical_speeds = crossings(&diagram.modes, &speeds, &orders);
    diagram.speeds_rpm = speeds;
    Ok(diagram)
}

/// Where each tracked line meets each order line.
fn crossings(lines: &[ModeLine], speeds: &[f64], orders: &[f64]) -> Vec<CriticalSpeed> {
    let mut out = Vec::new();
    for l in lines {
        let f = l.frequencies_hz.as_ref().expect("a tracked line");
        for &q in orders {
            for k in 1..speeds.len() {
                let (Some(f0), Some(f1)) = (f[k - 1], f[k]) else { continue };
                let g0 = f0 - q * speeds[k - 1] / 60.0;
                let g1 = f1 - q * speeds[k] / 60.0;
                // A sign change either way (a stiffening line can rise through an order line); a zero at
                // a grid speed counts in the interval it ends (or at the first speed).
                if (g0 > 0.0 && g1 <= 0.0) || (g0 < 0.0 && g1 >= 0.0) || (k == 1 && g0 == 0.0) {
                    let t = if g0 == g1 { 0.0 } else { g0 / (g0 - g1) };
                    let n = speeds[k - 1] + t * (speeds[k] - speeds[k - 1]);
                    out.push(CriticalSpeed {
                        mode: l.mode,
                        number: l.number,
                        order: q,
                        speed_rpm: n,
                        frequency_hz: q * n / 60.0,
                    });
                }
            }
        }
    }
    out.sort_by(|a, b| a.speed_rpm.total_cmp(&b.speed_rpm));
    out
}
