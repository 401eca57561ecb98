//! What a time-domain run is given: [`SimulationSpec`] (drives, loads, initial state, step), in SI units, as
//! the model file's `[simulation]` table or built in Rust. The run itself is [`crate::transient`].

use serde::Serialize;

use super::engine::ExcitationOptions;

mod input;

pub(super) use input::simulation;

/// How a speed source's speed follows time (own frame of its node).
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "law")]
pub enum SpeedLaw {
    /// Constant speed, rad/s.
    Constant {
        /// rad/s.
        speed: f64,
    },
    /// omega(t) = start_speed + rate t, held at `end_speed` once reached (if given). 1 rpm/s = 2 pi / 60
    /// rad/s^2.
    Ramp {
        /// Speed at t = 0, rad/s.
        start_speed: f64,
        /// Angular acceleration, rad/s^2 (negative for a run-down).
        rate: f64,
        /// Speed held after it is reached, rad/s; `None`: the ramp goes on to the end.
        end_speed: Option<f64>,
    },
}

impl SpeedLaw {
    /// Time at which a ramp reaches its end speed (infinite when it never does).
    fn ramp_end(&self) -> f64 {
        match *self {
            SpeedLaw::Ramp { start_speed, rate, end_speed: Some(e) } if rate != 0.0 => (e - start_speed) / rate,
            _ => f64::INFINITY,
        }
    }

    /// Speed (rad/s) and acceleration (rad/s^2) at time `t`.
    pub fn speed_at(&self, t: f64) -> (f64, f64) {
        match *self {
            SpeedLaw::Constant { speed } => (speed, 0.0),
            SpeedLaw::Ramp { start_speed, rate, end_speed } => {
                if t >= self.ramp_end() {
                    (end_speed.unwrap_or(start_speed), 0.0)
                } else {
                    (start_speed + rate * t, rate)
                }
            }
        }
    }

    /// Angle turned between `t0` and `t1` (rad): the exact integral of the speed.
    pub fn travel(&self, t0: f64, t1: f64) -> f64 {
        let piece =
            |a: f64, b: f64| if b > a { (b - a) * 0.5 * (self.speed_at(a).0 + self.speed_at(b).0) } else { 0.0 };
        let te = self.ramp_end();
        if te > t0 && te < t1 {
            piece(t0, te) + piece(te, t1)
        } else {
            piece(t0, t1)
        }
    }
}

/// A speed source on a node. Ideal (`control: None`): the node's speed follows `law` whatever the torque
/// (a stiff speed-controlled dynamometer, a grid-locked machine); its angle at t = 0 is the node's initial
/// angle. Controlled: a motor whose torque a PI controller sets to follow `law`, within a torque limit
/// (the node keeps its inertia and its own dynamics).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Drive {
    /// Node name (an inertia or an internal node).
    pub node: String,
    /// Speed law (the set point, for a controlled drive) in the node's own frame.
    pub law: SpeedLaw,
    /// The speed controller of a real dynamometer; `None` for an ideal source.
    pub control: Option<SpeedControl>,
}

impl Drive {
    /// An ideal speed source.
    pub fn ideal(node: impl Into<String>, law: SpeedLaw) -> Drive {
        Drive { node: node.into(), law, control: None }
    }
}

/// A PI speed controller with a motor torque limit: T = kp e + ki int(e) dt, e = omega_set - omega, limited
/// to +-`torque_limit` (the integral is frozen while the limit holds: no wind-up). The integral starts at 0.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SpeedControl {
    /// kp, N m s/rad (N m per rad/s of speed error), > 0.
    pub proportional_gain: f64,
    /// ki, N m/rad (N m per rad of accumulated angle error), >= 0.
    pub integral_gain: f64,
    /// Largest motor torque magnitude, N m, > 0 (infinite: no limit).
    pub torque_limit: f64,
}

/// A torque law on a node (own frame; positive in the direction of positive angle).
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "law")]
pub enum TorqueLaw {
    /// A constant torque, N m (negative to brake a positive rotation).
    Constant {
        /// N m.
        torque: f64,
    },
    /// A load proportional to the speed squared that opposes the motion: T = -coefficient omega |omega|
    /// (fans, propellers, water brakes).
    Quadratic {
        /// N m s^2/rad^2, >= 0.
        coefficient: f64,
    },
    /// T(omega) interpolated linearly in a table over the node's signed speed, held constant outside it.
    SpeedTable {
        /// rad/s, strictly increasing.
        speeds: Vec<f64>,
        /// N m, one per speed.
        torques: Vec<f64>,
    },
    /// T(t) interpolated linearly in a time series, held at the first value before it and the last after it.
    TimeSeries {
        /// s, strictly increasing.
        times: Vec<f64>,
        /// N m, one per time.
        torques: Vec<f64>,
    },
}

/// A torque law acting on a node.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct NodeTorque {
    /// Node name.
    pub node: String,
    /// The law.
    pub law: TorqueLaw,
}

/// The initial state of one node, own frame. Values not given come from [`InitialState`]'s rigid rotation.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct NodeState {
    /// Node name.
    pub node: String,
    /// Angle, rad (default 0).
    pub angle: Option<f64>,
    /// Speed, rad/s (default: the rigid rotation's).
    pub speed: Option<f64>,
}

/// The state at t = 0.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct InitialState {
    /// Speed of the reference node, rad/s: every node starts at its speed ratio times this (a rigid
    /// rotation; 0 is rest). All angles start at 0.
    pub speed: f64,
    /// Angles and speeds of single nodes at t = 0 (own frame): each given value replaces the rigid start's
    /// (angle 0, speed ratio x `speed`) for that node. Nodes that share a DOF (rigid gears) must agree. A
    /// drive's node takes its speed from the drive's law.
    pub nodes: Vec<NodeState>,
}

/// How loss factors (hysteretic damping) enter the time domain.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Hysteresis {
    /// Equivalent viscous damping c = eta k / w_ref per shaft, coupling or damper, with w_ref the natural
    /// frequency of the lowest elastic mode in which that element holds at least 10 % of the strain energy
    /// (of the system as assembled, drives not held; the mode it damps most, so that mode is damped as in
    /// the forced response and higher ones more); the mode of its largest share when it reaches 10 % in
    /// none.
    #[default]
    PerElement,
    /// Equivalent viscous damping c = eta k / w_ref at w_ref = the first elastic natural frequency of the
    /// system as assembled (drives not held), for every element.
    FirstMode,
    /// Equivalent viscous damping c = eta k / w_ref at this w_ref, rad/s.
    Frequency(f64),
    /// Loss factors are left out.
    Ignore,
}

/// Error control of an adaptive step.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct AdaptiveStep {
    /// Largest local error estimate per step, rad (reference frame): h^2/12 |a(t+h) - a(t)|.
    pub tolerance: f64,
    /// Smallest step, s; a step that would have to be smaller is an error.
    pub min_step: f64,
    /// Largest step, s.
    pub max_step: f64,
}

/// Fixed-interface modes a Craig-Bampton reduced crank keeps in the 3D time domain by default.
pub const DEFAULT_CRANK_MODES: usize = 24;

/// What to simulate.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SimulationSpec {
    /// Simulated time, s, > 0.
    pub duration: f64,
    /// Time step, s (the first step when adaptive); 0 < step <= duration.
    pub step: f64,
    /// Error-controlled step instead of a fixed one.
    pub adaptive: Option<AdaptiveStep>,
    /// Record every k-th step (k >= 1); the first and last states are always recorded.
    pub record_every: usize,
    /// What to record, as `quantity@place` (`QUANTITIES`); empty: everything.
    pub record: Vec<String>,
    /// State at t = 0.
    pub initial: InitialState,
    /// Speed sources.
    pub drives: Vec<Drive>,
    /// Load and drive torque laws.
    pub torques: Vec<NodeTorque>,
    /// The model's engine fires with these options (misfire, cut-out); `None`: no engine torque.
    pub engine: Option<ExcitationOptions>,
    /// The model's `[[excitation]]` sources act.
    pub excitations: bool,
    /// Treatment of loss factors.
    pub hysteresis: Hysteresis,
    /// Relative tolerance of the fixed-point iteration of state-dependent torques (see the module docs).
    pub tolerance: f64,
    /// Most iterations per step.
    pub max_iterations: usize,
    /// Pairs (reference, other) of recorded `quantity@place` traces whose RMS difference is to be
    /// reported (`compare`), e.g. the engine torque `applied@engine` and the meter's `torque@coupling`.
    /// The run checks that both are recorded.
    pub compare: Vec<(String, String)>,
    /// Start of the comparison window, s (to skip the start-up transient).
    pub compare_from: f64,
    /// Start on the periodic steady state at the initial speed (see the module docs) instead of a rigid
    /// rotation; not combined with [`InitialState::nodes`].
    pub periodic_start: bool,
    /// A `[crankshaft]`'s 3D frame in the run: `Some(n)` reduced by Craig-Bampton to its journals, pins,
    /// ends and the driveline plus `n` fixed-interface modes (default [`DEFAULT_CRANK_MODES`]); `None` the full frame.
    pub crank_reduction: Option<usize>,
    /// A `[crankshaft]`'s main bearings in the 3D run: the `[[main_bearing]]` oil films (`true`,
    /// `main_bearings = "film"`) or the crank's linear supports.
    pub film_bearings: bool,
}

impl Default for SimulationSpec {
    fn default() -> Self {
        SimulationSpec {
            duration: 0.0,
            step: 0.0,
            adaptive: None,
            record_every: 1,
            record: Vec::new(),
            initial: InitialState::default(),
            drives: Vec::new(),
            torques: Vec::new(),
            engine: None,
            excitations: false,
            hysteresis: Hysteresis::default(),
            tolerance: 1e-10,
            max_iterations: 30,
            compare: Vec::new(),
            compare_from: 0.0,
            periodic_start: false,
            crank_reduction: Some(DEFAULT_CRANK_MODES),
            film_bearings: false,
        }
    }
}

impl SimulationSpec {
    /// A run of `duration` (s) with fixed `step` (s) from rest, nothing acting, everything recorded.
    pub fn new(duration: f64, step: f64) -> Self {
        SimulationSpec { duration, step, ..Default::default() }
    }
}
