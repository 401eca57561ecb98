//! What excites the system: harmonic loads per order, the [`Excitation`] trait, and the model's
//! `[[excitation]]` torque sources.

use faer::c64;

use super::ORDER_TOLERANCE;
use crate::error::Error;
use crate::model::TorqueSource;
use crate::system::System;

/// Harmonic excitation at one order: a torque on every DOF (reference frame, N m).
#[derive(Clone, Debug, PartialEq)]
pub struct Load {
    /// Order per revolution of the reference node.
    pub order: f64,
    /// Complex torque amplitude on each DOF, N m, such that T(t) = Re(torque e^{i order Omega t}).
    pub torque: Vec<c64>,
}

/// Anything that excites the system: gives its loads at a speed of the reference node (rad/s).
pub trait Excitation {
    /// Loads at reference speed `speed` (rad/s); orders may repeat (they are summed).
    fn loads(&self, system: &System, speed: f64) -> Result<Vec<Load>, Error>;

    /// The same excitation as one that may be shared between threads, when it is (then a sweep forms
    /// the loads of its speeds in parallel); `None`, the default, keeps them on the calling thread.
    fn as_sync(&self) -> Option<&(dyn Excitation + Sync)> {
        None
    }

    /// [`Excitation::loads`] with the orders that repeat summed, in the order they come (to a relative
    /// 1e-9): what a sweep solves. An excitation of many sources per order can form them without a
    /// vector per source.
    fn merged_loads(&self, system: &System, speed: f64) -> Result<Vec<Load>, Error> {
        Ok(merge(self.loads(system, speed)?, None))
    }
}

/// The `[[excitation]]` torque sources of a model.
pub struct TorqueSources<'a>(pub &'a [TorqueSource]);

impl TorqueSources<'_> {
    /// Source `s` at reference speed `speed` (rad/s): its DOF, its order per revolution of the reference
    /// and its torque on the DOF (virtual work: a torque T on a node of speed ratio n acts as n T on its
    /// DOF).
    fn on_dof(system: &System, s: &TorqueSource, speed: f64) -> (usize, f64, c64) {
        let node = &system.nodes[s.at];
        let t = c64::from_polar(s.amplitude_at(speed * node.ratio.abs()) * node.ratio, s.phase);
        (node.dof, s.order * node.ratio.abs(), t)
    }
}

impl Excitation for TorqueSources<'_> {
    fn loads(&self, system: &System, speed: f64) -> Result<Vec<Load>, Error> {
        Ok(self
            .0
            .iter()
            .map(|s| {
                let (dof, order, t) = Self::on_dof(system, s, speed);
                let mut torque = vec![c64::new(0.0, 0.0); system.dofs()];
                torque[dof] = t;
                Load { order, torque }
            })
            .collect())
    }

    fn as_sync(&self) -> Option<&(dyn Excitation + Sync)> {
        Some(self)
    }

    fn merged_loads(&self, system: &System, speed: f64) -> Result<Vec<Load>, Error> {
        let mut merged: Vec<Load> = Vec::new();
        for s in self.0 {
            let (dof, order, t) = Self::on_dof(system, s, speed);
            let i = match merged.iter().rposition(|m| (m.order - order).abs() <= ORDER_TOLERANCE * order) {
                Some(i) => i,
                None => {
                    merged.push(Load { order, torque: vec![c64::new(0.0, 0.0); system.dofs()] });
                    merged.len() - 1
                }
            };
            merged[i].torque[dof] += t;
        }
        Ok(merged)
    }
}

/// The loads of one speed with the orders that repeat summed (in the order they come) and, with `keep`,
/// only the orders in it.
pub(super) fn merge(loads: Vec<Load>, keep: Option<&[f64]>) -> Vec<Load> {
    let mut merged: Vec<Load> = Vec::new();
    for l in loads {
        if let Some(keep) = keep {
            if !keep.iter().any(|q| (q - l.order).abs() <= ORDER_TOLERANCE * q) {
                continue;
            }
        }
        // The last order matched first: sources of one order often come together.
        match merged.iter_mut().rfind(|m| (m.order - l.order).abs() <= ORDER_TOLERANCE * l.order) {
            Some(m) => m.torque.iter_mut().zip(&l.torque).for_each(|(a, b)| *a += b),
            None => merged.push(l),
        }
    }
    merged
}
