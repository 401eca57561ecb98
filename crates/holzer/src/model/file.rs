//! The model file's tables as written: serde structs that keep the source span of every value, so that
//! validation can point at the line and column of what is wrong. Nothing here is checked beyond its TOML
//! type; the top level (which tables a file has) is `RawModel` in [`super::validate`], next to the code that
//! reads each table.

use serde::Deserialize;
use toml::Spanned;

/// A value that may be a bare number (SI) or a string with a unit.
#[derive(Clone, Debug, Deserialize)]
#[serde(untagged)]
pub(crate) enum RawValue {
    Number(f64),
    Text(String),
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawInertia {
    pub name: Option<Spanned<String>>,
    pub inertia: Option<Spanned<RawValue>>,
    pub damping: Option<Spanned<RawValue>>,
    /// Mass, kg: read only for a `[crankshaft]`'s front and rear (they move laterally and axially there).
    pub mass: Option<Spanned<RawValue>>,
    /// Mass moment about a diameter, kg m^2 (rocking): read only for a `[crankshaft]`'s front and rear.
    pub tilt_inertia: Option<Spanned<RawValue>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawShaft {
    pub name: Option<Spanned<String>>,
    pub between: Option<Spanned<Vec<Spanned<String>>>>,
    pub stiffness: Option<Spanned<RawValue>>,
    pub compliance: Option<Spanned<RawValue>>,
    pub damping: Option<Spanned<RawValue>>,
    /// Own inertia of a shaft given by stiffness or compliance, kg m^2.
    pub inertia: Option<Spanned<RawValue>>,
    pub material: Option<Spanned<String>>,
    pub shear_modulus: Option<Spanned<RawValue>>,
    pub density: Option<Spanned<RawValue>>,
    pub sections: Option<Spanned<Vec<Spanned<RawSection>>>>,
    pub segments: Option<Spanned<i64>>,
    /// Hysteretic loss factor eta (complex stiffness k (1 + i eta)).
    pub loss_factor: Option<Spanned<RawValue>>,
    /// Dynamic magnifier M = 1 / eta.
    pub dynamic_magnifier: Option<Spanned<RawValue>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawSection {
    pub length: Option<Spanned<RawValue>>,
    pub outer_diameter: Option<Spanned<RawValue>>,
    pub inner_diameter: Option<Spanned<RawValue>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawGear {
    pub name: Option<Spanned<String>>,
    pub between: Option<Spanned<Vec<Spanned<String>>>>,
    pub ratio: Option<Spanned<RawValue>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawMaterial {
    pub name: Option<Spanned<String>>,
    pub shear_modulus: Option<Spanned<RawValue>>,
    pub density: Option<Spanned<RawValue>>,
    pub youngs_modulus: Option<Spanned<RawValue>>,
    pub poisson_ratio: Option<Spanned<RawValue>>,
}

/// `[[damper]]`: a ring coupled to a hub node.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawDamper {
    pub name: Option<Spanned<String>>,
    #[serde(rename = "type")]
    pub kind: Option<Spanned<String>>,
    pub at: Option<Spanned<String>>,
    pub ring_inertia: Option<Spanned<RawValue>>,
    pub damping: Option<Spanned<RawValue>>,
    pub stiffness: Option<Spanned<RawValue>>,
    pub loss_factor: Option<Spanned<RawValue>>,
    // A tuned (rubber) damper over frequency (see super::damper)
    pub frequencies: Option<Spanned<Vec<Spanned<RawValue>>>>,
    pub stiffness_factors: Option<Spanned<Vec<Spanned<RawValue>>>>,
    pub loss_factors: Option<Spanned<Vec<Spanned<RawValue>>>>,
    // A viscous damper's silicone elasticity (see super::damper)
    pub maxwell_stiffness: Option<Spanned<RawValue>>,
    pub shear_modulus: Option<Spanned<RawValue>>,
    // A pendulum absorber (see super::damper)
    pub order: Option<Spanned<RawValue>>,
    pub mass: Option<Spanned<RawValue>>,
    pub pivot_radius: Option<Spanned<RawValue>>,
    pub length: Option<Spanned<RawValue>>,
    // A viscous damper's gap (see super::damper)
    pub gap_radius: Option<Spanned<RawValue>>,
    pub gap_width: Option<Spanned<RawValue>>,
    pub radial_clearance: Option<Spanned<RawValue>>,
    pub face_inner_radius: Option<Spanned<RawValue>>,
    pub face_outer_radius: Option<Spanned<RawValue>>,
    pub axial_clearance: Option<Spanned<RawValue>>,
    pub viscosity: Option<Spanned<RawValue>>,
    pub kinematic_viscosity: Option<Spanned<RawValue>>,
    pub density: Option<Spanned<RawValue>>,
    // Heat
    pub power_allowed: Option<Spanned<RawValue>>,
    pub heat_transfer: Option<Spanned<RawValue>>,
    pub surface_area: Option<Spanned<RawValue>>,
    pub ambient_temperature: Option<Spanned<RawValue>>,
    pub max_temperature: Option<Spanned<RawValue>>,
    // The silicone or rubber over temperature (see super::damper_temperature)
    pub temperature: Option<Spanned<RawValue>>,
    pub temperatures: Option<Spanned<Vec<Spanned<RawValue>>>>,
    pub stiffness_temperature_factors: Option<Spanned<Vec<Spanned<RawValue>>>>,
    pub loss_temperature_factors: Option<Spanned<Vec<Spanned<RawValue>>>>,
    pub viscosity_factors: Option<Spanned<Vec<Spanned<RawValue>>>>,
    pub viscosity_temperature_coefficient: Option<Spanned<RawValue>>,
    pub reference_temperature: Option<Spanned<RawValue>>,
}

/// `[[excitation]]`: a harmonic torque at a node.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawExcitation {
    pub name: Option<Spanned<String>>,
    pub at: Option<Spanned<String>>,
    pub order: Option<Spanned<RawValue>>,
    pub amplitude: Option<Spanned<RawValue>>,
    pub phase: Option<Spanned<RawValue>>,
    pub scaling: Option<Spanned<String>>,
    pub reference_speed: Option<Spanned<RawValue>>,
    pub speeds: Option<Spanned<Vec<Spanned<RawValue>>>>,
    pub amplitudes: Option<Spanned<Vec<Spanned<RawValue>>>>,
    /// `"harmonic"` (default) or `"motor"` (see `model::motor`).
    pub kind: Option<Spanned<String>>,
    pub pole_pairs: Option<Spanned<RawValue>>,
    pub slip: Option<Spanned<RawValue>>,
    pub harmonics: Option<Spanned<Vec<Spanned<RawValue>>>>,
    pub harmonic_amplitudes: Option<Spanned<Vec<Spanned<RawValue>>>>,
    pub slip_amplitude: Option<Spanned<RawValue>>,
}

/// `[damping]`: damping that is not an element's.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawDamping {
    pub modal_ratio: Option<Spanned<RawValue>>,
}

/// `[simulation]`: a time-domain run.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawSimulation {
    pub duration: Option<Spanned<RawValue>>,
    pub step: Option<Spanned<RawValue>>,
    pub record: Option<Spanned<Vec<Spanned<String>>>>,
    pub record_every: Option<Spanned<i64>>,
    pub adaptive_tolerance: Option<Spanned<RawValue>>,
    pub initial_speed: Option<Spanned<RawValue>>,
    pub engine: Option<Spanned<bool>>,
    pub excitations: Option<Spanned<bool>>,
    pub initial: Option<Spanned<std::collections::BTreeMap<String, Spanned<RawInitial>>>>,
    #[serde(default)]
    pub drive: Vec<Spanned<RawDrive>>,
    #[serde(default)]
    pub load: Vec<Spanned<RawLoad>>,
    /// Pairs of recorded traces to compare: `compare = [["applied@engine", "torque@coupling"]]`.
    pub compare: Option<Spanned<Vec<Spanned<Vec<Spanned<String>>>>>>,
    pub compare_from: Option<Spanned<RawValue>>,
    /// `"rigid"` (default) or `"periodic"`.
    pub start: Option<Spanned<String>>,
    /// `"craig-bampton"` (default) or `"none"`: the 3D crank frame reduced or in full.
    pub crank_reduction: Option<Spanned<String>>,
    /// Fixed-interface modes the Craig-Bampton reduction keeps (default 24).
    pub crank_modes: Option<Spanned<i64>>,
    /// `"linear"` (default: the crank's supports) or `"film"` (the `[[main_bearing]]` oil films).
    pub main_bearings: Option<Spanned<String>>,
}

/// `[simulation.initial] node = { angle = ..., speed = ... }`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawInitial {
    pub angle: Option<Spanned<RawValue>>,
    pub speed: Option<Spanned<RawValue>>,
}

/// `[[simulation.drive]]`: a speed source.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawDrive {
    pub node: Option<Spanned<String>>,
    pub speed: Option<Spanned<RawValue>>,
    pub start_speed: Option<Spanned<RawValue>>,
    pub rate: Option<Spanned<RawValue>>,
    pub end_speed: Option<Spanned<RawValue>>,
    /// PI speed controller (a real dynamometer): kp in N m s/rad.
    pub proportional_gain: Option<Spanned<RawValue>>,
    /// ki in N m/rad.
    pub integral_gain: Option<Spanned<RawValue>>,
    /// Motor torque limit, N m.
    pub torque_limit: Option<Spanned<RawValue>>,
}

/// `[[simulation.load]]`: a load torque on a node.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawLoad {
    pub node: Option<Spanned<String>>,
    pub torque: Option<Spanned<RawValue>>,
    pub coefficient: Option<Spanned<RawValue>>,
    pub speeds: Option<Spanned<Vec<Spanned<RawValue>>>>,
    pub torques: Option<Spanned<Vec<Spanned<RawValue>>>>,
    pub file: Option<Spanned<String>>,
}

/// Two node names, as written.
pub(crate) type NodePair = Vec<Spanned<String>>;

/// `orders = [1, 2, 4.5]` or `orders = "0.5:12:0.5"`.
#[derive(Debug, Deserialize)]
#[serde(untagged)]
pub(crate) enum RawOrders {
    List(Vec<f64>),
    Range(String),
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawAnalysis {
    pub orders: Option<Spanned<RawOrders>>,
    pub speed_range: Option<Spanned<Vec<Spanned<RawValue>>>>,
    pub reference: Option<Spanned<String>>,
    /// Pairs of nodes whose relative twist is reported: `twists = [["pulley", "flywheel"]]`.
    pub twists: Option<Spanned<Vec<Spanned<NodePair>>>>,
}
