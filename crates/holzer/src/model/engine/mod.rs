//! The reciprocating engine as a model component: geometry, masses, firing order and cylinder pressure,
//! and the exact slider-crank that turns them into a torque at the crank angle and speed.
//!
//! An `[engine]` table in the model file (format: `docs/engine.md`) or an [`EngineSpec`] built in Rust ->
//! [`Engine`] (validated, SI units, pressure tables prepared) -> [`Engine::cylinder_torque`]: the torque of
//! one cylinder at the actual crank angle and speed (the time domain uses it as it is). The harmonic analysis
//! of these torques (orders, vector sums) is the analysis [`crate::excitation`].
//!
//! Conventions (all SI inside: m, kg, Pa, rad, rad/s, N m):
//! - The *local* angle `theta` of a cylinder is the crank angle measured from that cylinder's firing top dead
//!   centre (TDC), in the direction of rotation; one working cycle is `theta` in [0, 4 pi) for a four-stroke
//!   (2 pi for a two-stroke). For a four-stroke, 0..pi is expansion, pi..2 pi exhaust, 2 pi..3 pi intake,
//!   3 pi..4 pi compression.
//! - The *crank angle* `phi` of the crankshaft is measured from cylinder 1's firing TDC. Cylinder `j` fires at
//!   `phi = alpha_j` (its firing angle, [`EngineSpec::firing_angles`], with `alpha_1 = 0`), so its local angle
//!   is `theta_j = phi - alpha_j`.
//! - Torques are positive when they drive the crankshaft in its direction of rotation.
//! - Piston kinematics are those of the exact slider-crank (no series): crank radius `r = stroke / 2`, rod
//!   length `l`, `lambda = r / l`, piston displacement from TDC
//!   `x(theta) = r (1 - cos theta) + l (1 - sqrt(1 - lambda^2 sin^2 theta))`.
//! - V engines: bank A's cylinder axis is the reference; bank B's axis lies `bank_angle` further on in the
//!   direction of rotation, bank C's `2 bank_angle`, and so on. A crank throw at angle `psi` therefore brings
//!   a bank-B piston to TDC at crank angle `psi + bank_angle` ("its TDC is at crank angle = bank offset" for
//!   a throw at 0). The firing angles are the crank angles of the firing TDCs, so the bank offset is already
//!   in them; [`Engine::throw_angles`] gives the throw angles `alpha_j - offset_j` (mod 360 deg), and
//!   cylinders that share a node (one throw) must agree on it.

mod check;
mod input;
mod pressure;

use std::f64::consts::PI;

use serde::Serialize;

use crate::error::{Diagnostic, Error};

// For the model file's `[engine]` table (hooked into the model by its validator).
pub use input::parse_engine_section;
pub(crate) use input::{validate_engine, RawEngine};
pub use pressure::{parse_pressure_csv, PressureCurve};

use pressure::ClosedCycle;

/// One bar, Pa: the default crankcase and intake pressure.
pub const BAR: f64 = 1e5;

/// Element name of every diagnostic about the engine.
pub const ELEMENT: &str = "[engine]";

/// Where the cylinder pressure comes from.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PressureSource {
    /// Measured (or otherwise given) curves of absolute pressure over one cycle, one per speed; linear in
    /// angle (periodic) and linear in speed between curves, clamped outside their speed range.
    Measured(Vec<PressureCurve>),
    /// The built-in single-zone combustion model (Wiebe heat release, polytropic compression and expansion).
    Combustion(Combustion),
    /// Compression and expansion only, no heat release: what a cold (motored) test sees.
    Motored,
}

/// Parameters of the built-in combustion model.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Combustion {
    /// Start of heat release, rad of local angle; negative before firing TDC. In [-pi, pi).
    pub start: f64,
    /// Duration of heat release (Wiebe `dtheta`), rad, > 0.
    pub duration: f64,
    /// Wiebe efficiency parameter `a` (6.9: 99.9 % burnt at `start + duration`), > 0.
    pub wiebe_a: f64,
    /// Wiebe form factor `m`, > -1.
    pub wiebe_m: f64,
    /// What the heat released is scaled to.
    pub target: CombustionTarget,
}

/// What the heat release of the combustion model is scaled to.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CombustionTarget {
    /// Indicated mean effective pressure, Pa: the cycle work of one cylinder / swept volume.
    Imep(f64),
    /// Peak cylinder pressure, Pa (absolute).
    PeakPressure(f64),
}

/// An engine as described: geometry, masses, firing and pressure, in SI units. Check and prepare it with
/// [`Engine::new`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EngineSpec {
    /// 2 or 4.
    pub strokes: u32,
    /// Cylinder bore B, m.
    pub bore: f64,
    /// Piston stroke S, m; the crank radius is S / 2.
    pub stroke: f64,
    /// Connecting rod length l (centre to centre), m; longer than the crank radius.
    pub connecting_rod: f64,
    /// Node (index into the model's inertias) of each cylinder's throw, in cylinder order (cylinder 1
    /// first). Cylinders of a V engine that share a throw share its node.
    pub cylinders: Vec<usize>,
    /// Crank angle of each cylinder's firing TDC, rad, in cylinder order, in [0, cycle) with cycle = 4 pi
    /// (four-stroke) or 2 pi (two-stroke). [`Engine::new`] shifts them so that cylinder 1 fires at 0.
    pub firing_angles: Vec<f64>,
    /// Reciprocating mass per cylinder (piston, pin, rings, share of the rod), kg, >= 0.
    pub reciprocating_mass: f64,
    /// Rotating mass per throw at the crank pin radius (pin, share of the rod), kg, >= 0.
    pub rotating_mass: f64,
    /// Angle between the cylinder axes of neighbouring banks, rad (0 for an in-line engine).
    pub bank_angle: f64,
    /// Bank of each cylinder (0 = A, 1 = B, ...), in cylinder order; `None` for an in-line engine (all on A).
    pub banks: Option<Vec<usize>>,
    /// Rated speed, rad/s (information for reports and speed ranges).
    pub rated_speed: Option<f64>,
    /// Rated power, W (information).
    pub rated_power: Option<f64>,
    /// Pressure under the piston, Pa (absolute); default 1 bar.
    pub crankcase_pressure: f64,
    /// Compression ratio (V_s + V_c) / V_c, > 1; required by the built-in models, optional with measured
    /// curves (then it enables the motored curve of a misfiring cylinder).
    pub compression_ratio: Option<f64>,
    /// Pressure at the start of compression (BDC), Pa, absolute; default 1 bar for the built-in models; with
    /// measured curves the measured pressure at the BDC before firing TDC.
    pub intake_pressure: Option<f64>,
    /// Polytropic exponent of compression and expansion (the `gamma` of the single-zone first law), > 1;
    /// default 1.35.
    pub polytropic_exponent: f64,
    /// The cylinder pressure.
    pub pressure: PressureSource,
}

/// A speed-independent gas-torque shape of one cylinder (see [`Engine::gas_shapes`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum GasShape {
    /// Firing on measured curve `i` (in speed order), or on the built-in model (`0`).
    Firing(usize),
    /// Motored (misfiring) from an intake pressure of `k` bar (0 or 1).
    Motored(usize),
}

/// The torque of one cylinder at one crank angle and speed, N m.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct CylinderTorque {
    /// Gas torque (p - p_crankcase) A dx/dtheta, N m.
    pub gas: f64,
    /// Torque of the reciprocating mass at constant speed, -m_rec omega^2 x' x'', N m.
    pub inertia: f64,
}

impl CylinderTorque {
    /// Gas plus inertia torque, N m.
    pub fn total(&self) -> f64 {
        self.gas + self.inertia
    }
}

/// What happens in the cylinders for an excitation analysis.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct ExcitationOptions {
    /// This cylinder (1-based) misfires: its pressure is the motored curve (compression and expansion, no
    /// heat release).
    pub misfire: Option<usize>,
    /// This cylinder (1-based) is cut out: its gas torque is removed; the inertia torque of its piston stays.
    pub cut_out: Option<usize>,
}

/// What one cylinder does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum CylinderState {
    Firing,
    Misfire,
    CutOut,
}

/// A validated engine, ready to give pressures, torques and orders.
#[derive(Clone, Debug, PartialEq)]
pub struct Engine {
    spec: EngineSpec,
    /// Closed-cycle table of the built-in combustion model (firing) with its heat release, J.
    firing: Option<(ClosedCycle, f64)>,
}

/// A problem with an engine spec: the field (as in the model file), the list position where one item is
/// wrong, and the message.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Problem {
    pub field: &'static str,
    pub index: Option<usize>,
    pub message: String,
}

fn problem(field: &'static str, index: Option<usize>, message: impl Into<String>) -> Problem {
    Problem { field, index, message: message.into() }
}

/// Degrees of an angle in rad, for messages.
pub(crate) fn deg(x: f64) -> f64 {
    x.to_degrees()
}

/// Shortest formatting of a number for messages.
pub(crate) fn num(x: f64) -> String {
    let s = format!("{x:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s.is_empty() || s == "-" {
        "0".to_string()
    } else {
        s.to_string()
    }
}

impl Engine {
    /// Checks `spec` and prepares the pressure tables of the built-in models.
    ///
    /// # Errors
    /// Every rule broken, as diagnostics of element `[engine]` with the field as in the model file (no
    /// spans: the spec has none).
    pub fn new(spec: EngineSpec) -> Result<Engine, Vec<Diagnostic>> {
        Engine::build(spec).map_err(|ps| ps.into_iter().map(|p| Diagnostic::new(ELEMENT, p.field, p.message)).collect())
    }

    pub(crate) fn build(mut spec: EngineSpec) -> Result<Engine, Vec<Problem>> {
        let mut ps = check::check_spec(&spec);
        if !ps.is_empty() {
            return Err(ps);
        }
        let cycle = cycle_of(spec.strokes);
        let a1 = spec.firing_angles[0];
        for a in &mut spec.firing_angles {
            *a = (*a - a1).rem_euclid(cycle);
            if *a >= cycle {
                *a = 0.0;
            }
        }
        let mut engine = Engine { spec, firing: None };
        if let PressureSource::Combustion(c) = &engine.spec.pressure {
            let c = c.clone();
            match pressure::prepare_combustion(&engine, &c) {
                Ok(t) => engine.firing = Some(t),
                Err(p) => ps.push(p),
            }
        }
        if !ps.is_empty() {
            return Err(ps);
        }
        Ok(engine)
    }

    /// The engine as described (firing angles shifted so that cylinder 1 fires at 0).
    pub fn spec(&self) -> &EngineSpec {
        &self.spec
    }

    /// Number of cylinders.
    pub fn cylinder_count(&self) -> usize {
        self.spec.cylinders.len()
    }

    /// Node (index into the model's inertias) of each cylinder, in cylinder order.
    pub fn cylinder_nodes(&self) -> &[usize] {
        &self.spec.cylinders
    }

    /// Crank angle of each cylinder's firing TDC, rad, cylinder 1 at 0, in [0, cycle).
    pub fn firing_angles(&self) -> &[f64] {
        &self.spec.firing_angles
    }

    /// Crank angle of one working cycle, rad: 4 pi for a four-stroke, 2 pi for a two-stroke.
    pub fn cycle_angle(&self) -> f64 {
        cycle_of(self.spec.strokes)
    }

    /// Smallest order (per revolution) the engine excites: 0.5 for a four-stroke, 1 for a two-stroke.
    pub fn order_step(&self) -> f64 {
        2.0 * PI / self.cycle_angle()
    }

    /// Crank radius r = stroke / 2, m.
    pub fn crank_radius(&self) -> f64 {
        0.5 * self.spec.stroke
    }

    /// Crank radius / rod length, lambda = r / l (< 1).
    pub fn lambda(&self) -> f64 {
        self.crank_radius() / self.spec.connecting_rod
    }

    /// Piston area pi B^2 / 4, m^2.
    pub fn piston_area(&self) -> f64 {
        0.25 * PI * self.spec.bore * self.spec.bore
    }

    /// Swept volume of one cylinder V_s = pi/4 B^2 S, m^3.
    pub fn swept_volume(&self) -> f64 {
        self.piston_area() * self.spec.stroke
    }

    /// Clearance volume V_c = V_s / (CR - 1), m^3, where the compression ratio is known.
    pub fn clearance_volume(&self) -> Option<f64> {
        self.spec.compression_ratio.map(|cr| self.swept_volume() / (cr - 1.0))
    }

    /// Cylinder volume V_c + A x(theta) at local angle `theta` (rad), m^3, where the compression ratio is known.
    pub fn cylinder_volume(&self, theta: f64) -> Option<f64> {
        self.clearance_volume().map(|vc| vc + self.piston_area() * self.piston_displacement(theta))
    }

    /// The throw nodes along the crankshaft, front to rear: each cylinder's node in cylinder order, a node
    /// shared by the cylinders of a V engine's throw once.
    pub fn throw_nodes(&self) -> Vec<usize> {
        let mut out: Vec<usize> = Vec::new();
        for &n in &self.spec.cylinders {
            if !out.contains(&n) {
                out.push(n);
            }
        }
        out
    }

    /// Bank offset of each cylinder, rad: bank index times the bank angle (0 for an in-line engine).
    pub fn bank_offsets(&self) -> Vec<f64> {
        match &self.spec.banks {
            Some(b) => b.iter().map(|&k| k as f64 * self.spec.bank_angle).collect(),
            None => vec![0.0; self.cylinder_count()],
        }
    }

    /// Crank throw angle of each cylinder, rad in [0, 2 pi): the crank angle at which its throw points along
    /// bank A's cylinder axis, `alpha_j - bank offset_j` (mod 2 pi).
    pub fn throw_angles(&self) -> Vec<f64> {
        self.spec.firing_angles.iter().zip(self.bank_offsets()).map(|(a, o)| wrap_positive(a - o, 2.0 * PI)).collect()
    }

    /// Piston displacement from TDC x(theta) = r (1 - cos theta) + l (1 - sqrt(1 - lambda^2 sin^2 theta)), m,
    /// at local angle `theta` (rad). Exact slider-crank.
    pub fn piston_displacement(&self, theta: f64) -> f64 {
        let r = self.crank_radius();
        let l = self.spec.connecting_rod;
        let lam = r / l;
        let s = theta.sin();
        r * (1.0 - theta.cos()) + l * (1.0 - (1.0 - lam * lam * s * s).sqrt())
    }

    /// dx/dtheta = r [sin theta + lambda sin 2 theta / (2 sqrt(1 - lambda^2 sin^2 theta))], m/rad: the
    /// effective lever arm of the piston force.
    pub fn piston_lever(&self, theta: f64) -> f64 {
        let r = self.crank_radius();
        let lam = self.lambda();
        let (s, c) = theta.sin_cos();
        let root = (1.0 - lam * lam * s * s).sqrt();
        r * (s + lam * s * c / root)
    }

    /// d^2x/dtheta^2 = r [cos theta + lambda (cos 2 theta + lambda^2 sin^4 theta) / (1 - lambda^2 sin^2
    /// theta)^(3/2)], m/rad^2: the piston acceleration per omega^2 at constant speed.
    pub fn piston_acceleration_factor(&self, theta: f64) -> f64 {
        let r = self.crank_radius();
        let lam = self.lambda();
        let (s, c) = theta.sin_cos();
        let q = 1.0 - lam * lam * s * s;
        let s2 = s * s;
        r * (c + lam * ((2.0 * theta).cos() + lam * lam * s2 * s2) / (q * q.sqrt()))
    }

    /// Gas torque of one cylinder, N m, at local angle `theta` (rad) with absolute cylinder pressure `p` (Pa):
    /// (p - p_crankcase) A dx/dtheta (the exact lever, no series).
    pub fn gas_torque(&self, theta: f64, p: f64) -> f64 {
        (p - self.spec.crankcase_pressure) * self.piston_area() * self.piston_lever(theta)
    }

    /// Torque of one cylinder's reciprocating mass at local angle `theta` (rad) and constant speed `speed`
    /// (rad/s), N m: -m_rec omega^2 x'(theta) x''(theta) (exact kinematics). Its mean over a revolution is zero;
    /// the part proportional to the angular acceleration is represented by
    /// [`Engine::mean_mechanism_inertia`].
    pub fn inertia_torque(&self, theta: f64, speed: f64) -> f64 {
        -self.spec.reciprocating_mass
            * speed
            * speed
            * self.piston_lever(theta)
            * self.piston_acceleration_factor(theta)
    }

    /// Mean inertia of the crank mechanism of one throw with one cylinder, kg m^2:
    /// m_rot r^2 + m_rec r^2 (1/2 + lambda^2/8). (The exact mean of m_rec x'^2 differs by
    /// m_rec r^2 lambda^4/16.)
    pub fn mean_mechanism_inertia(&self) -> f64 {
        let r2 = self.crank_radius().powi(2);
        let lam = self.lambda();
        self.spec.rotating_mass * r2 + self.spec.reciprocating_mass * r2 * (0.5 + lam * lam / 8.0)
    }

    /// The mean mechanism inertia to add to each cylinder node, kg m^2, as (node, inertia) in order of first
    /// appearance: the rotating mass once per distinct node (one throw), the reciprocating mass once per
    /// cylinder on it (so a V engine's shared throw gets two pistons).
    pub fn node_inertias(&self) -> Vec<(usize, f64)> {
        let r2 = self.crank_radius().powi(2);
        let lam = self.lambda();
        let rec = self.spec.reciprocating_mass * r2 * (0.5 + lam * lam / 8.0);
        let rot = self.spec.rotating_mass * r2;
        let mut out: Vec<(usize, f64)> = Vec::new();
        for &n in &self.spec.cylinders {
            match out.iter_mut().find(|(m, _)| *m == n) {
                Some((_, j)) => *j += rec,
                None => out.push((n, rot + rec)),
            }
        }
        out
    }

    /// Absolute cylinder pressure of a firing cylinder, Pa, at local angle `theta` (rad, any value: taken
    /// modulo the cycle) and speed `speed` (rad/s; used by measured curves only).
    pub fn pressure(&self, theta: f64, speed: f64) -> f64 {
        match &self.spec.pressure {
            PressureSource::Measured(curves) => pressure::measured(curves, self, theta, speed),
            PressureSource::Combustion(_) => {
                let (table, heat) = self.firing.as_ref().expect("prepared by Engine::new");
                pressure::closed_cycle_pressure(self, Some((table, *heat)), theta, speed)
            }
            PressureSource::Motored => pressure::closed_cycle_pressure(self, None, theta, speed),
        }
    }

    /// Absolute pressure of a motored (misfiring) cylinder, Pa, at local angle `theta` (rad) and speed (rad/s):
    /// polytropic compression from the intake pressure at BDC and expansion back, no heat release. `None`
    /// where the compression ratio is not known (measured curves without `compression_ratio`).
    pub fn motored_pressure(&self, theta: f64, speed: f64) -> Option<f64> {
        self.spec.compression_ratio?;
        Some(pressure::closed_cycle_pressure(self, None, theta, speed))
    }

    /// Intake pressure (at BDC before firing TDC) used by the motored curve at this speed, Pa.
    pub fn effective_intake_pressure(&self, speed: f64) -> f64 {
        if let Some(p) = self.spec.intake_pressure {
            return p;
        }
        match &self.spec.pressure {
            PressureSource::Measured(curves) => pressure::measured(curves, self, -PI, speed),
            _ => BAR,
        }
    }

    /// Checks misfire and cut-out options against this engine.
    ///
    /// # Errors
    /// [`Error::Input`] for a cylinder number outside 1..=n, or a misfire without a motored curve (measured
    /// pressure and no `compression_ratio`).
    pub fn check_options(&self, options: &ExcitationOptions) -> Result<(), Error> {
        let n = self.cylinder_count();
        for (what, c) in [("misfire", options.misfire), ("cut-out", options.cut_out)] {
            if let Some(c) = c {
                if c == 0 || c > n {
                    return Err(Error::Input(format!(
                        "{what} cylinder {c} does not exist: the engine has cylinders 1..{n}"
                    )));
                }
            }
        }
        if options.misfire.is_some() && self.spec.compression_ratio.is_none() {
            return Err(Error::Input(
                "a misfire needs the motored pressure curve: give `compression_ratio` in [engine] \
                 (with measured pressure curves it is optional otherwise)"
                    .to_string(),
            ));
        }
        Ok(())
    }

    /// What cylinder `j` (0-based) does under `options` (assumed checked).
    pub(crate) fn state(&self, j: usize, options: &ExcitationOptions) -> CylinderState {
        if options.cut_out == Some(j + 1) {
            CylinderState::CutOut
        } else if options.misfire == Some(j + 1) {
            CylinderState::Misfire
        } else {
            CylinderState::Firing
        }
    }

    /// The gas torque of a cylinder in `state` at `speed` (rad/s) as a weighted sum of speed-independent
    /// shapes: `gas(theta, speed) = sum w_i gas_of(shape_i, theta)`, exact because the gas torque is affine in
    /// the pressure and the weights sum to 1. A firing cylinder's pressure is one measured curve, two
    /// neighbouring curves linear in speed, or the built-in model (independent of speed); a misfiring
    /// cylinder's motored pressure is affine in the intake pressure, itself speed-dependent only with
    /// measured curves. A cut-out cylinder has none (both weights 0). Lets an order analysis transform
    /// each shape once for all speeds.
    pub(crate) fn gas_shapes(&self, speed: f64, state: CylinderState) -> [(GasShape, f64); 2] {
        match state {
            CylinderState::Firing => match &self.spec.pressure {
                PressureSource::Measured(curves) => {
                    pressure::curve_weights(curves, speed).map(|(i, w)| (GasShape::Firing(i), w))
                }
                _ => [(GasShape::Firing(0), 1.0), (GasShape::Firing(0), 0.0)],
            },
            CylinderState::Misfire => {
                let u = self.effective_intake_pressure(speed) / BAR;
                [(GasShape::Motored(0), 1.0 - u), (GasShape::Motored(1), u)]
            }
            CylinderState::CutOut => [(GasShape::Firing(0), 0.0), (GasShape::Firing(0), 0.0)],
        }
    }

    /// Gas torque of one [`GasShape`] at local angle `theta` (rad), N m.
    pub(crate) fn gas_of(&self, shape: GasShape, theta: f64) -> f64 {
        self.gas_torque(theta, self.pressure_of(shape, theta))
    }

    /// Absolute cylinder pressure of one [`GasShape`] at local angle `theta` (rad), Pa.
    pub(crate) fn pressure_of(&self, shape: GasShape, theta: f64) -> f64 {
        match shape {
            GasShape::Firing(i) => match &self.spec.pressure {
                PressureSource::Measured(curves) => {
                    let speed = curves[i].speed.unwrap_or(0.0);
                    pressure::measured(std::slice::from_ref(&curves[i]), self, theta, speed)
                }
                _ => self.pressure(theta, 0.0),
            },
            GasShape::Motored(k) => pressure::closed_cycle_pressure_from(self, None, theta, k as f64 * BAR),
        }
    }

    /// Torque of a cylinder in the given state at its local angle `theta` (rad) and speed (rad/s).
    pub(crate) fn local_torque(&self, theta: f64, speed: f64, state: CylinderState) -> CylinderTorque {
        let gas = match state {
            CylinderState::Firing => self.gas_torque(theta, self.pressure(theta, speed)),
            CylinderState::Misfire => self.gas_torque(theta, pressure::closed_cycle_pressure(self, None, theta, speed)),
            CylinderState::CutOut => 0.0,
        };
        CylinderTorque { gas, inertia: self.inertia_torque(theta, speed) }
    }

    /// The force of a cylinder in `state` on its crank pin at its local angle `theta` (rad from its TDC)
    /// and constant speed `speed` (rad/s), N, in the crank's rotating frame: `[radial (outward),
    /// tangential (in the direction of rotation)]`, from the rod force F_K / cos beta with F_K = (p - p_cc)
    /// A - m_rec omega^2 x''(theta): radial -F_K cos(theta + beta) / cos beta, tangential F_K sin(theta +
    /// beta) / cos beta. The tangential part times the crank radius is [`Engine::local_torque`]'s total;
    /// the rotating mass' centrifugal force (constant in this frame) is not included.
    pub(crate) fn local_pin_force(&self, theta: f64, speed: f64, state: CylinderState) -> [f64; 2] {
        let p = match state {
            CylinderState::Firing => self.pressure(theta, speed),
            CylinderState::Misfire => pressure::closed_cycle_pressure(self, None, theta, speed),
            CylinderState::CutOut => self.spec.crankcase_pressure,
        };
        let fk = (p - self.spec.crankcase_pressure) * self.piston_area()
            - self.spec.reciprocating_mass * speed * speed * self.piston_acceleration_factor(theta);
        let g = self.pin_directions(theta);
        [fk * g[0], fk * g[1]]
    }

    /// The pin force per newton of rod-axis piston force F_K at local angle `theta` (rad), in the crank's
    /// rotating frame `[radial, tangential]`: [-cos(theta + beta), sin(theta + beta)] / cos beta.
    pub(crate) fn pin_directions(&self, theta: f64) -> [f64; 2] {
        let s = self.lambda() * theta.sin();
        let tan_beta = s / (1.0 - s * s).sqrt();
        let (sn, cs) = theta.sin_cos();
        [-cs + tan_beta * sn, sn + tan_beta * cs]
    }

    /// The force of cylinder `j` (0-based) on its crank pin at crank angle `crank_angle` (rad, from cylinder
    /// 1's firing TDC) and speed `speed` (rad/s), N, in the crank's rotating frame: `[radial outward,
    /// tangential]` (see `Engine::local_pin_force`); the tangential part times the crank radius is
    /// [`Engine::cylinder_torque`].
    ///
    /// # Errors
    /// As [`Engine::cylinder_torque`].
    pub fn pin_force_local(
        &self,
        j: usize,
        crank_angle: f64,
        speed: f64,
        options: &ExcitationOptions,
    ) -> Result<[f64; 2], Error> {
        self.cylinder_torque(j, crank_angle, speed, options)?;
        let theta = crank_angle - self.spec.firing_angles[j];
        Ok(self.local_pin_force(theta, speed, self.state(j, options)))
    }

    /// Torque of cylinder `j` (0-based index into the cylinders; cylinder number j + 1) when the crankshaft
    /// at its node stands at crank angle `crank_angle` (rad, from cylinder 1's firing TDC, any value) and turns
    /// at `speed` (rad/s): gas torque from the pressure at the local angle `crank_angle - alpha_j`, and the
    /// inertia torque of its reciprocating mass at constant speed.
    ///
    /// # Errors
    /// [`Error::Input`] when `j` is not a cylinder, or the options do not fit (see
    /// [`Engine::check_options`]).
    pub fn cylinder_torque(
        &self,
        j: usize,
        crank_angle: f64,
        speed: f64,
        options: &ExcitationOptions,
    ) -> Result<CylinderTorque, Error> {
        if j >= self.cylinder_count() {
            return Err(Error::Input(format!(
                "cylinder index {j} is out of range: the engine has {} cylinders (indices from 0)",
                self.cylinder_count()
            )));
        }
        self.check_options(options)?;
        let theta = crank_angle - self.spec.firing_angles[j];
        Ok(self.local_torque(theta, speed, self.state(j, options)))
    }
}

fn cycle_of(strokes: u32) -> f64 {
    if strokes == 2 {
        2.0 * PI
    } else {
        4.0 * PI
    }
}

/// `x` modulo `period`, in [0, period).
pub(crate) fn wrap_positive(x: f64, period: f64) -> f64 {
    let y = x.rem_euclid(period);
    if y >= period {
        0.0
    } else {
        y
    }
}

pub(crate) fn bank_letter(k: usize) -> char {
    (b'A' + (k.min(25) as u8)) as char
}
