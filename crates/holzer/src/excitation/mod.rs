//! Engine excitation analysis: the orders (harmonics per revolution) of the cylinders' gas and inertia
//! torques and the vector sums that weigh them against a mode shape.
//!
//! The engine itself (geometry, pressure, slider-crank torque) is a model component,
//! [`crate::model::engine`]; its types are re-exported here so that `holzer::excitation::Engine` keeps
//! working. This module adds:
//! - [`Engine::orders`] / [`OrderAnalyzer`]: the complex order amplitudes of every cylinder at a speed;
//! - [`vector_sums`], [`order_classes`]: how strongly each order drives a mode; major and minor orders;
//! - [`Engine::torque_curves`]: each cylinder's and the engine's torque over the working cycle;
//! - [`ExcitationReport`]: all of it at one speed, as `holzer excitation` prints it.

mod curves;
mod orders;
mod report;

pub use crate::model::engine::*;
pub use curves::{TorqueCurves, CURVE_POINTS};
pub use orders::{
    order_classes, vector_sums, CylinderOrders, EngineOrders, Harmonic, OrderAnalyzer, OrderClass, OrderSpectrum,
    VectorSum, DEFAULT_MAX_ORDER,
};
pub use report::{ExcitationReport, OrderRow};

use crate::error::Error;

impl Engine {
    /// Complex order amplitudes of every cylinder at `speed` (rad/s), with a fresh [`OrderAnalyzer`]
    /// (default sampling, orders up to [`DEFAULT_MAX_ORDER`]). To analyse many speeds, make one analyzer
    /// with [`Engine::analyzer`] and reuse it: it keeps the FFT plan.
    ///
    /// # Errors
    /// [`Error::Input`] for a negative or non-finite speed or options that do not fit.
    pub fn orders(&self, speed: f64, options: &ExcitationOptions) -> Result<EngineOrders, Error> {
        self.analyzer().orders(speed, options)
    }

    /// An order analyzer for this engine (FFT planned once, reused for every speed).
    pub fn analyzer(&self) -> OrderAnalyzer<'_> {
        OrderAnalyzer::new(self)
    }
}
