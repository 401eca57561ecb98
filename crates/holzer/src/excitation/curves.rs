//! One working cycle of the engine's torque, sampled: what `holzer excitation --plot` draws.

use serde::Serialize;

use super::{Engine, ExcitationOptions};
use crate::error::Error;

/// Samples of a working cycle in [`Engine::torque_curves`], both ends included (0.5 deg steps for a
/// four-stroke).
pub const CURVE_POINTS: usize = 721;

/// Torque curves over one working cycle at constant speed.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TorqueCurves {
    /// Crank angle from cylinder 1's firing TDC, deg (0 .. 720 for a four-stroke, 0 .. 360 for a two-stroke).
    pub crank_angle_deg: Vec<f64>,
    /// Gas plus inertia torque of each cylinder, N m (outer index: cylinder, in the order of the spec).
    pub cylinders: Vec<Vec<f64>>,
    /// Sum over the cylinders (rigid crankshaft), N m.
    pub total: Vec<f64>,
}

impl Engine {
    /// The torque of every cylinder and their sum over one working cycle at `speed` (rad/s), at
    /// [`CURVE_POINTS`] equally spaced crank angles. Cost: cylinders x [`CURVE_POINTS`] torque evaluations.
    ///
    /// # Errors
    /// [`Error::Input`] when the options do not fit the engine (see [`Engine::check_options`]).
    pub fn torque_curves(&self, speed: f64, options: &ExcitationOptions) -> Result<TorqueCurves, Error> {
        let cycle = self.cycle_angle();
        let points = CURVE_POINTS;
        let angles: Vec<f64> = (0..points).map(|i| cycle * i as f64 / (points - 1) as f64).collect();
        let mut cylinders = vec![Vec::with_capacity(points); self.cylinder_count()];
        let mut total = vec![0.0; points];
        for (j, cyl) in cylinders.iter_mut().enumerate() {
            for (p, &phi) in angles.iter().enumerate() {
                let t = self.cylinder_torque(j, phi, speed, options)?.total();
                cyl.push(t);
                total[p] += t;
            }
        }
        Ok(TorqueCurves { crank_angle_deg: angles.iter().map(|a| a.to_degrees()).collect(), cylinders, total })
    }
}
