//! Main-bearing loads split by the crankshaft itself (`--loads frame`): with a `[crankshaft]`, the static
//! 3D frame on its linear supports carries the pin forces and the centrifugal forces of its masses
//! (counterweights included), statically indeterminate, as its webs, journals and supports really share
//! them. Quasi-static (constant speed; the crank's own vibration is the forced response's business).
//!
//! The frame is linear, so the reactions are a fixed matrix times the loads: per bearing the support
//! forces k x at the journal for a unit force on each pin's two lateral DOFs and for the centrifugal load
//! at unit omega^2, found once by static solves with the twist held at the rear (where the driveline
//! takes the mean torque). Per crank angle the cost is then a few multiplications per bearing.

use faer::linalg::solvers::Solve;
use faer::Mat;

use super::loads::{rotate, CycleLoads, Overhung};
use crate::error::Error;
use crate::frame::Frame;
use crate::modal::coupled;
use crate::model::crank_loads::End;
use crate::system::System;

/// The reactions of the crank's frame to its loads, prepared once per model.
pub struct FrameSplit {
    /// Per bearing (journal), per column (pin y, pin z for each loaded pin, then the centrifugal load at
    /// unit omega^2): the support force [y, z] in the crank frame, N per N (or per (rad/s)^2).
    reactions: Vec<Vec<[f64; 2]>>,
    /// Per cylinder: its pin's column pair and the throw's angle (rad, from throw 1 in the direction of
    /// rotation).
    cylinders: Vec<(usize, f64)>,
    /// Per overhung load: its column pair (a unit force along crank y and z at the end journal, with its
    /// moment about it) and its force (N, block frame).
    overhung: Vec<(usize, [f64; 2])>,
}

impl FrameSplit {
    /// The split of `system`'s crankshaft.
    ///
    /// # Errors
    /// [`Error::Input`] without a `[crankshaft]` or an engine; [`Error::Analysis`] when the frame is not
    /// held statically.
    pub fn new(system: &System) -> Result<FrameSplit, Error> {
        FrameSplit::with_overhung(system, &[])
    }

    /// As [`FrameSplit::new`], with constant loads beyond the end mains: each a force F at its end journal
    /// and the moment of F about it at the overhang (the nose or flange between them taken as rigid).
    ///
    /// # Errors
    /// As [`FrameSplit::new`].
    pub fn with_overhung(system: &System, overhung: &[Overhung]) -> Result<FrameSplit, Error> {
        let (Some(crank), Some(engine)) = (&system.crankshaft, &system.engine) else {
            return Err(Error::Input("--loads frame needs a [crankshaft] and an [engine]".into()));
        };
        let c = coupled::build(system)?;
        let n = c.frame.dofs();
        let llt = crate::modal::coupled::held_static(&c)?;
        let mut pins: Vec<usize> = Vec::new();
        let mut cylinders = Vec::new();
        for &node in &engine.spec().cylinders {
            let throw = (0..crank.throw_count())
                .find(|&t| system.node_index(&crank.pin_name(t)) == Some(node))
                .ok_or_else(|| Error::Input("--loads frame needs every cylinder on a crank pin".into()))?;
            let pin = c.crank.pins[throw];
            let col = match pins.iter().position(|&p| p == pin) {
                Some(i) => i,
                None => {
                    pins.push(pin);
                    pins.len() - 1
                }
            };
            cylinders.push((col, crank.throws[throw].angle));
        }
        let cols = 2 * pins.len() + 2 * overhung.len() + 1;
        let mut rhs = Mat::<f64>::zeros(n, cols);
        for (i, &p) in pins.iter().enumerate() {
            rhs[(Frame::dof(p, 1), 2 * i)] = 1.0;
            rhs[(Frame::dof(p, 2), 2 * i + 1)] = 1.0;
        }
        let mut columns = Vec::new();
        for (i, o) in overhung.iter().enumerate() {
            let col = 2 * pins.len() + 2 * i;
            // The force at x = x_j -+ a: its moment r x F about the journal is (0, -r_x F_z, r_x F_y).
            let (j, r_x) = match o.end {
                End::Front => (c.crank.journals[0], -o.overhang),
                End::Rear => (c.crank.journals[c.crank.journals.len() - 1], o.overhang),
            };
            rhs[(Frame::dof(j, 1), col)] = 1.0;
            rhs[(Frame::dof(j, 5), col)] = r_x;
            rhs[(Frame::dof(j, 2), col + 1)] = 1.0;
            rhs[(Frame::dof(j, 4), col + 1)] = -r_x;
            columns.push((col, o.force));
        }
        for (d, g) in c.centrifugal_load(system).iter().enumerate() {
            rhs[(d, cols - 1)] = *g;
        }
        let x = llt.solve(&rhs);
        let reactions = c
            .crank
            .journals
            .iter()
            .map(|&j| {
                (0..cols)
                    .map(|col| {
                        let s = crank.bearing_stiffness;
                        [s * x[(Frame::dof(j, 1), col)], s * x[(Frame::dof(j, 2), col)]]
                    })
                    .collect()
            })
            .collect();
        Ok(FrameSplit { reactions, cylinders, overhung: columns })
    }

    /// The loads of every main journal over one cycle at `steps` equal crank-angle steps and speed
    /// `omega` (rad/s), block frame (as [`super::loads::cycle_loads`]): the crank-frame reactions to the
    /// cylinders' pin forces (gas and inertia, each cylinder's radial and tangential force at its own
    /// angle) and to the centrifugal forces, turned by the crank angle.
    pub fn cycle_loads(&self, engine: &crate::model::engine::Engine, omega: f64, steps: usize) -> CycleLoads {
        let cycle = engine.cycle_angle();
        let crank_angle: Vec<f64> = (0..steps).map(|i| cycle * i as f64 / steps as f64).collect();
        let cols = self.reactions.first().map_or(0, Vec::len);
        let mut journals = vec![Vec::with_capacity(steps); self.reactions.len()];
        let options = crate::model::engine::ExcitationOptions::default();
        let mut load = vec![0.0; cols];
        for &phi in &crank_angle {
            load.iter_mut().for_each(|v| *v = 0.0);
            for (j, &(col, a)) in self.cylinders.iter().enumerate() {
                let local = phi - engine.spec().firing_angles[j];
                let f = engine.local_pin_force(local, omega, engine.state(j, &options));
                let (er, et) = ([a.cos(), a.sin()], [-a.sin(), a.cos()]);
                load[2 * col] += f[0] * er[0] + f[1] * et[0];
                load[2 * col + 1] += f[0] * er[1] + f[1] * et[1];
            }
            for &(col, f) in &self.overhung {
                // Fixed in the block, so turning backwards in the crank's frame.
                let fc = rotate(f, -phi);
                load[col] = fc[0];
                load[col + 1] = fc[1];
            }
            load[cols - 1] = omega * omega;
            for (b, journal) in journals.iter_mut().enumerate() {
                let mut r = [0.0; 2];
                for (col, &l) in load.iter().enumerate() {
                    r[0] += self.reactions[b][col][0] * l;
                    r[1] += self.reactions[b][col][1] * l;
                }
                journal.push(rotate(r, phi));
            }
        }
        CycleLoads { crank_angle, journals }
    }
}
