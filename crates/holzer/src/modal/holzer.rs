//! The Holzer table: the classic recursion along a chain at a trial frequency.
//!
//! Start with unit angle at one end; at each DOF add its inertia torque w^2 J theta (less the torque of any
//! spring to the ground) to the torque carried on, and twist the next shaft by that torque over its
//! stiffness. The torque left at the far end, the residual, is zero exactly at a natural frequency. It is
//! an independent check of an eigen solver and the table engineers read. Cost O(N) per frequency.

use serde::Serialize;

use crate::system::System;

/// One line of a Holzer table (reference frame of the reduced system).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HolzerRow {
    /// The DOF.
    pub dof: usize,
    /// Angle, rad (unit at the first DOF).
    pub angle: f64,
    /// w^2 J theta - k_ground theta, N m.
    pub inertia_torque: f64,
    /// Torque in the shaft to the next DOF (the residual on the last row), N m.
    pub torque: f64,
}

/// A Holzer table at one circular frequency.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HolzerTable {
    /// Circular frequency, rad/s.
    pub omega: f64,
    /// Rows along the chain.
    pub rows: Vec<HolzerRow>,
    /// Torque left at the far end, N m.
    pub residual: f64,
    /// Sum of |inertia torque| over the chain, N m: the scale to judge the residual against.
    pub scale: f64,
}

/// The Holzer table of an unbranched chain at `omega` (rad/s); `None` for branched systems.
pub fn holzer_table(system: &System, omega: f64) -> Option<HolzerTable> {
    let chain = system.topology.chain.as_ref()?;
    let t = &system.topology;
    let kd = system.stiffness_diagonal();
    let link = |a: usize, b: usize| {
        if t.parent[a] == Some(b) {
            t.parent_stiffness[a]
        } else {
            t.parent_stiffness[b]
        }
    };
    let mut rows = Vec::with_capacity(chain.len());
    let (mut angle, mut torque, mut scale) = (1.0, 0.0, 0.0);
    for (i, &d) in chain.iter().enumerate() {
        let prev = if i > 0 { link(chain[i - 1], d) } else { 0.0 };
        let next = if i + 1 < chain.len() { link(d, chain[i + 1]) } else { 0.0 };
        let k_ground = kd[d] - prev - next;
        let inertia_torque = (omega * omega * system.inertia[d] - k_ground) * angle;
        torque += inertia_torque;
        scale += inertia_torque.abs();
        rows.push(HolzerRow { dof: d, angle, inertia_torque, torque });
        if i + 1 < chain.len() {
            angle -= torque / next;
        }
    }
    Some(HolzerTable { omega, rows, residual: torque, scale })
}
