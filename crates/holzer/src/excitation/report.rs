//! The excitation report at one speed: what `holzer excitation` prints and `Study::excitation` returns.

use serde::Serialize;

use super::{order_classes, vector_sums, Engine, ExcitationOptions, TorqueCurves, VectorSum};
use crate::error::Error;
use crate::modal::Modes;
use crate::units::RPM_TO_RAD_S;

/// One order of the excitation table.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct OrderRow {
    /// Order per crankshaft revolution.
    pub order: f64,
    /// Single amplitude of one firing cylinder's total (gas + inertia) torque, N m.
    pub amplitude_nm: f64,
    /// Phase of that cosine, deg (from the cylinder's firing TDC).
    pub phase_deg: f64,
    /// Gas torque part, N m.
    pub gas_amplitude_nm: f64,
    /// Inertia torque part, N m.
    pub inertia_amplitude_nm: f64,
    /// Amplitude of the sum over all cylinders (rigid crankshaft), N m.
    pub engine_amplitude_nm: f64,
    /// Major order: every cylinder in phase (unit vector sum = number of cylinders).
    pub major: bool,
}

/// The engine's excitation at one speed: mean torque and power, the order table, the vector sums of the
/// elastic modes, and the torque over one cycle. Serialises to the `holzer excitation --format json`
/// document.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ExcitationReport {
    /// Engine speed, rpm.
    pub speed_rpm: f64,
    /// Mean torque of the engine (all cylinders), N m.
    pub mean_torque_nm: f64,
    /// Mean (indicated, less the inertia torque's zero mean) power, W.
    pub mean_power_w: f64,
    /// The order table.
    pub orders: Vec<OrderRow>,
    /// Vector sums per elastic mode and order.
    pub vector_sums: Vec<VectorSum>,
    /// T(theta) over one cycle.
    pub curves: TorqueCurves,
}

impl ExcitationReport {
    /// The report for `engine` at `speed_rpm` (rpm, > 0), with the vector sums of the elastic modes of
    /// `modes` (shapes in the nodes' own frames, as [`crate::modal::modes`] gives them).
    ///
    /// # Errors
    /// [`Error::Input`] for a speed that is not positive and finite, or options that do not fit the engine.
    pub fn new(
        engine: &Engine,
        modes: &Modes,
        speed_rpm: f64,
        options: &ExcitationOptions,
    ) -> Result<ExcitationReport, Error> {
        if !(speed_rpm.is_finite() && speed_rpm > 0.0) {
            return Err(Error::Input(format!("--speed must be a positive number of rpm, got {speed_rpm}")));
        }
        if options.misfire.is_some() && options.misfire == options.cut_out {
            return Err(Error::Input(format!(
                "cylinder {} cannot both misfire and be cut out",
                options.misfire.unwrap_or(0)
            )));
        }
        let w = speed_rpm * RPM_TO_RAD_S;
        let eo = engine.orders(w, options)?;
        let classes = order_classes(engine, &eo.orders);
        let orders = eo
            .orders
            .iter()
            .enumerate()
            .map(|(k, &q)| OrderRow {
                order: q,
                amplitude_nm: eo.single_cylinder.harmonics[k].amplitude,
                phase_deg: eo.single_cylinder.harmonics[k].phase_deg,
                gas_amplitude_nm: eo.single_cylinder_gas.harmonics[k].amplitude,
                inertia_amplitude_nm: eo.single_cylinder_inertia.harmonics[k].amplitude,
                engine_amplitude_nm: eo.total.harmonics[k].amplitude,
                major: classes[k].major,
            })
            .collect();
        let shapes: Vec<(usize, &[f64])> =
            modes.modes.iter().filter(|m| !m.rigid_body).map(|m| (m.index, m.shape.as_slice())).collect();
        let report = ExcitationReport {
            speed_rpm,
            mean_torque_nm: eo.total.mean,
            mean_power_w: eo.total.mean * w,
            orders,
            vector_sums: vector_sums(engine, &shapes, &eo.orders)
                .into_iter()
                .map(|v| VectorSum { number: modes.modes[v.mode].number, ..v })
                .collect(),
            curves: engine.torque_curves(w, options)?,
        };
        // Valid but extreme values (a stroke of 1e-300 m) overflow or underflow inside the slider-crank: a
        // result that is not finite is refused rather than printed as null.
        let finite = report.mean_torque_nm.is_finite()
            && report.orders.iter().all(|o| o.amplitude_nm.is_finite() && o.phase_deg.is_finite())
            && report.curves.total.iter().all(|t| t.is_finite());
        if !finite {
            return Err(Error::Analysis(format!(
                "the engine torque at {speed_rpm} rpm is not finite: a value of [engine] overflows or underflows \
                 (see the plausibility warnings for bore, stroke, connecting_rod, masses and pressures)"
            )));
        }
        Ok(report)
    }
}
