//! One speed of the 3D forced response: the loads of every order (the engine's pin forces, the torque
//! sources), the reduced solves, and every output's amplitudes and synthesis. Speeds are independent, so
//! a sweep computes them in parallel, each alone (the same values on any number of threads).

use faer::c64;

use super::basis::Reduced;
use super::bearings::{block_harmonics, ellipse, Bearings};
use super::cycle::{Cycle, CycleScratch, Value};
use super::pins::PinSpectra;
use super::{engine_loads, system_dofs, torque_load, Point};
use crate::error::Error;
use crate::forced::probe::Output;
use crate::forced::synthesis::{magnitude, SynthesisScratch, Synthesizer};
use crate::forced::{Load, ORDER_TOLERANCE};
use crate::frame::Frame;
use crate::model::crankshaft::AXIAL;
use crate::model::engine::{Engine, ExcitationOptions};
use crate::system::System;

/// What every speed of a 3D sweep shares.
pub(super) struct CrankSweep<'a> {
    pub(super) system: &'a System,
    pub(super) red: &'a Reduced,
    pub(super) engine: Option<(&'a Engine, ExcitationOptions, &'a PinSpectra<'a>)>,
    pub(super) orders: &'a [f64],
    pub(super) torsional: &'a [Output],
    pub(super) points: &'a [Point],
    pub(super) bearings: &'a Bearings,
    pub(super) synth: &'a Synthesizer,
    pub(super) cycle: &'a Cycle,
    /// The frame DOFs of each system DOF ([`crate::modal::coupled::Coupled::angle_weights`]).
    pub(super) weights: &'a [Vec<(usize, f64)>],
}

/// Work buffers of one thread.
pub(super) type SweepScratch = (SynthesisScratch, CycleScratch);

impl CrankSweep<'_> {
    /// Rows of the results: the torsional outputs, two per crank point, three per bearing.
    pub(super) fn rows(&self) -> usize {
        self.outputs() + 3 * self.bearings.names.len()
    }

    fn outputs(&self) -> usize {
        self.torsional.len() + 2 * self.points.len()
    }

    /// The values at speed `omega` (rad/s) with the torque sources' `loads` there: `[row][order or
    /// synthesis]` flattened (rows x (orders + 1)).
    pub(super) fn column(&self, omega: f64, sources: &[Load], w: &mut SweepScratch) -> Result<Vec<f64>, Error> {
        let (orders, nq) = (self.orders, self.orders.len());
        let c = &self.red.c;
        let n = c.frame.dofs();
        let mut loads: Vec<Vec<c64>> = vec![vec![c64::new(0.0, 0.0); n]; nq];
        let mut mean = vec![0.0; n];
        if let Some((e, opts, pins)) = self.engine {
            let crank = self.system.crankshaft.as_ref().expect("built");
            engine_loads(e, opts, omega, orders, crank, c, self.system, &mut loads, &mut mean, pins);
        }
        for l in sources {
            if let Some(qi) = orders.iter().position(|q| (q - l.order).abs() <= ORDER_TOLERANCE * q) {
                torque_load(self.weights, &l.torque, &mut loads[qi]);
            }
        }
        let nout = self.outputs();
        let mut amplitudes = vec![vec![c64::new(0.0, 0.0); nq]; nout];
        let mut bearing_amplitudes = vec![vec![[c64::new(0.0, 0.0); 2]; nq]; self.bearings.names.len()];
        for (qi, f) in loads.iter().enumerate() {
            let wq = orders[qi] * omega;
            if wq == 0.0 || f.iter().all(|z| z.norm_sqr() == 0.0) {
                continue;
            }
            let x = self.red.solve(f, wq, omega)?;
            let xs = system_dofs(self.weights, &x);
            for (oi, o) in self.torsional.iter().enumerate() {
                amplitudes[oi][qi] = o.probe.read(&xs, wq, omega);
            }
            for (b, slot) in bearing_amplitudes.iter_mut().enumerate() {
                slot[qi] = self.bearings.load(&x, b, wq);
            }
            for (pi, p) in self.points.iter().enumerate() {
                let at = self.torsional.len() + 2 * pi;
                amplitudes[at][qi] = x[Frame::dof(p.frame, AXIAL)];
                amplitudes[at + 1][qi] =
                    x[Frame::dof(p.frame, 1)] * p.plane[0] + x[Frame::dof(p.frame, 2)] * p.plane[1];
            }
        }
        let mut out = vec![0.0; self.rows() * (nq + 1)];
        let (synth_buf, cycle_buf) = w;
        for (oi, amps) in amplitudes.iter().enumerate() {
            let row = &mut out[oi * (nq + 1)..(oi + 1) * (nq + 1)];
            let power = oi < self.torsional.len() && self.torsional[oi].probe.is_power();
            for (v, z) in row.iter_mut().zip(amps) {
                *v = if power { z.re } else { magnitude(*z) };
            }
            row[nq] = if power { amps.iter().map(|z| z.re).sum() } else { self.synth.half_range(amps, synth_buf) };
        }
        let static_loads = self.bearings.mean_loads(&mean, omega);
        for (b, amps) in bearing_amplitudes.iter().enumerate() {
            let at = |r: usize, qi: usize| (nout + 3 * b + r) * (nq + 1) + qi;
            let mean = static_loads[b];
            for (qi, a) in amps.iter().enumerate() {
                out[at(0, qi)] = ellipse(a);
            }
            out[at(0, nq)] = self.cycle.max(mean, amps, cycle_buf, Value::Magnitude);
            for (qi, a) in block_harmonics(mean, amps, orders, orders).iter().enumerate() {
                out[at(1, qi)] = a[0].norm();
                out[at(2, qi)] = a[1].norm();
            }
            for part in 0..2 {
                out[at(1 + part, nq)] = self.cycle.max(mean, amps, cycle_buf, Value::Block(part));
            }
        }
        Ok(out)
    }
}
