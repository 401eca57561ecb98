//! The engine as a source of forced excitation: its cylinder torques, order by order, on the throw nodes.

use std::cell::RefCell;

use faer::c64;

use super::{Excitation, Load};
use crate::error::Error;
use crate::excitation::{Engine, ExcitationOptions, OrderAnalyzer};
use crate::system::System;

/// Engine orders as loads: at each speed the cylinder torques are analysed once (FFT plan reused), and
/// order q of the engine (per crankshaft revolution) becomes order q |n_crank| of the reference, with the
/// complex amplitude A_jq of cylinder j on its throw's DOF (times the throw's speed ratio: virtual work).
pub struct EngineExcitation<'a> {
    engine: &'a Engine,
    options: ExcitationOptions,
    analyzer: RefCell<OrderAnalyzer<'a>>,
}

impl<'a> EngineExcitation<'a> {
    /// The excitation of `engine` with `options` (misfire, cut-out).
    ///
    /// # Errors
    /// [`Error::Input`] when the options do not fit the engine (e.g. a cylinder it does not have).
    pub fn new(engine: &'a Engine, options: ExcitationOptions) -> Result<Self, Error> {
        engine.check_options(&options)?;
        if let (Some(m), Some(c)) = (options.misfire, options.cut_out) {
            if m == c {
                return Err(Error::Input(format!("cylinder {m} cannot both misfire and be cut out")));
            }
        }
        Ok(EngineExcitation { engine, options, analyzer: RefCell::new(engine.analyzer()) })
    }
}

impl Excitation for EngineExcitation<'_> {
    fn loads(&self, system: &System, speed: f64) -> Result<Vec<Load>, Error> {
        let nodes = self.engine.cylinder_nodes();
        let crank = &system.nodes[nodes[0]];
        let crank_speed = speed * crank.ratio.abs();
        let (orders, a) = self.analyzer.borrow_mut().amplitudes(crank_speed, &self.options)?;
        let n = system.dofs();
        Ok(orders
            .iter()
            .enumerate()
            .map(|(k, &q)| {
                let mut torque = vec![c64::new(0.0, 0.0); n];
                for (aj, &at) in a.iter().zip(nodes) {
                    let node = &system.nodes[at];
                    torque[node.dof] += aj[k] * node.ratio;
                }
                Load { order: q * crank.ratio.abs(), torque }
            })
            .collect())
    }
}

/// Several excitations together (the engine and `[[excitation]]` sources).
pub struct Combined<'a>(pub Vec<&'a dyn Excitation>);

impl Excitation for Combined<'_> {
    fn loads(&self, system: &System, speed: f64) -> Result<Vec<Load>, Error> {
        let mut all = Vec::new();
        for e in &self.0 {
            all.extend(e.loads(system, speed)?);
        }
        Ok(all)
    }
}

/// The loads of another excitation whose order is in a list (to `ORDER_TOLERANCE`): the model's
/// `[analysis] orders` applied to the engine's harmonics.
pub struct OnlyOrders<'a> {
    /// The excitation filtered.
    pub inner: &'a dyn Excitation,
    /// Orders kept, per revolution of the reference.
    pub orders: &'a [f64],
}

impl Excitation for OnlyOrders<'_> {
    fn loads(&self, system: &System, speed: f64) -> Result<Vec<Load>, Error> {
        let mut loads = self.inner.loads(system, speed)?;
        loads.retain(|l| self.orders.iter().any(|q| (q - l.order).abs() <= super::ORDER_TOLERANCE * q));
        Ok(loads)
    }
}
