//! The validated model: named inertias joined by shafts and rigid gear meshes, in SI units.
//!
//! Read one from a TOML model file with [`Model::from_toml`] (format: `docs/model-format.md`), or build one in
//! Rust and check it with [`Model::check`]. Either way a [`Model`] that exists has finite values of the right
//! sign; structural rules (connected, consistent gear ratios, not singular) are checked when it is assembled
//! into a [`crate::System`], and what only the assembled system can tell (record places, drives) when a
//! [`crate::Study`] is made: `Study::from_file` does all three.

pub mod bearing;
pub mod case;
mod catalogue;
pub mod coupling;
mod coupling_input;
pub mod coupling_mean;
pub mod crank_loads;
pub mod crankshaft;
pub mod damper;
mod damper_temperature;
mod dynamics;
pub mod engine;
pub mod factors;
pub(crate) mod file;
pub mod flexible;
mod flexible_input;
pub mod law;
pub mod material;
pub mod motor;
pub mod oil;
pub mod orders;
pub mod parameter;
mod plausible;
mod shaft;
pub mod simulation;
mod suggest;
mod validate;

use std::ops::Range;
use std::sync::Arc;

use crate::error::{Diagnostic, ModelError};
pub use coupling::{Characteristic, Coupling, CouplingDamping, CouplingLaw};
pub use material::Material;

/// Name reserved for the fixed frame.
pub const GROUND: &str = "ground";

/// The text a model was read from, kept to point errors at lines.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelSource {
    /// File name or other label.
    pub name: String,
    /// The full text.
    pub text: String,
}

/// A rigid body: a mass moment of inertia on the shaft line.
#[derive(Clone, Debug, PartialEq)]
pub struct Inertia {
    /// Unique name.
    pub name: String,
    /// Mass moment of inertia, kg m^2; zero for a massless node (a flange between springs, a gear merged
    /// with another inertia).
    pub inertia: f64,
    /// Absolute viscous damping to the fixed frame, N m s/rad.
    pub damping: f64,
    /// Where it is written in the model file.
    pub span: Option<Range<usize>>,
}

/// One end of a shaft.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum End {
    /// The fixed frame.
    Ground,
    /// An inertia, by index into [`Model::inertias`].
    Node(usize),
}

/// A cylindrical section of a shaft, in series with the others.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Section {
    /// Length, m.
    pub length: f64,
    /// Outer diameter, m.
    pub outer_diameter: f64,
    /// Inner (bore) diameter, m; 0 for a solid section.
    pub inner_diameter: f64,
}

impl Section {
    /// Polar second moment of area pi (do^4 - di^4) / 32, m^4.
    pub fn polar_moment(&self) -> f64 {
        std::f64::consts::PI * (self.outer_diameter.powi(4) - self.inner_diameter.powi(4)) / 32.0
    }
}

/// Shaft geometry and material, from which stiffness and own inertia follow.
#[derive(Clone, Debug, PartialEq)]
pub struct ShaftGeometry {
    /// Shear modulus G, Pa.
    pub shear_modulus: f64,
    /// Density, kg/m^3.
    pub density: f64,
    /// Sections from the first end to the second.
    pub sections: Vec<Section>,
}

impl ShaftGeometry {
    /// Total length, m.
    pub fn length(&self) -> f64 {
        self.sections.iter().map(|s| s.length).sum()
    }

    /// Torsional compliance of the stretch `[x0, x1]` from the first end, rad/(N m): the integral of
    /// 1 / (G Ip(x)).
    pub fn compliance_between(&self, x0: f64, x1: f64) -> f64 {
        self.integrate(x0, x1, |s| 1.0 / (self.shear_modulus * s.polar_moment()))
    }

    /// Own polar mass moment of inertia of the stretch `[x0, x1]`, kg m^2: the integral of rho Ip(x).
    pub fn inertia_between(&self, x0: f64, x1: f64) -> f64 {
        self.integrate(x0, x1, |s| self.density * s.polar_moment())
    }

    fn integrate(&self, x0: f64, x1: f64, per_length: impl Fn(&Section) -> f64) -> f64 {
        let mut start = 0.0;
        let mut total = 0.0;
        for s in &self.sections {
            let end = start + s.length;
            let overlap = end.min(x1) - start.max(x0);
            if overlap > 0.0 {
                total += overlap * per_length(s);
            }
            start = end;
        }
        total
    }
}

/// A torsional spring between two inertias (or an inertia and the ground), possibly with mass.
#[derive(Clone, Debug, PartialEq)]
pub struct Shaft {
    /// Unique among shafts and gears; defaults to `"<a>-<b>"`.
    pub name: String,
    /// The two ends.
    pub ends: [End; 2],
    /// Torsional stiffness end to end, N m/rad.
    pub stiffness: f64,
    /// Relative viscous damping between the ends, N m s/rad.
    pub damping: f64,
    /// Own polar inertia, kg m^2 (from geometry, or given); lumped half to each end of each segment.
    pub own_inertia: f64,
    /// Geometry, when stiffness and inertia were computed from it.
    pub geometry: Option<ShaftGeometry>,
    /// Number of elements it is split into (internal nodes `<name>#1` ... `<name>#<segments-1>`).
    pub segments: usize,
    /// Hysteretic loss factor eta: in forced response the stiffness is k (1 + i eta) (equivalently a viscous
    /// c = eta k / w); 0 for none. A dynamic magnifier M is eta = 1 / M.
    pub loss_factor: f64,
    /// Where it is written in the model file.
    pub span: Option<Range<usize>>,
}

impl Shaft {
    /// A massless, undamped shaft of stiffness `k` (N m/rad) between two ends: the common case in Rust.
    pub fn with_stiffness(name: impl Into<String>, a: End, b: End, k: f64) -> Shaft {
        Shaft {
            name: name.into(),
            ends: [a, b],
            stiffness: k,
            damping: 0.0,
            own_inertia: 0.0,
            geometry: None,
            segments: 1,
            loss_factor: 0.0,
            span: None,
        }
    }

    /// The elements of the split shaft: (stiffness N m/rad, damping N m s/rad, own inertia kg m^2) of
    /// each of the `segments` pieces, first end to second. Geometric shafts are split into pieces of equal
    /// length, each with the exact stiffness and inertia of its stretch; others into equal parts.
    pub fn elements(&self) -> Vec<(f64, f64, f64)> {
        let n = self.segments.max(1);
        let c = self.damping * n as f64;
        match &self.geometry {
            Some(g) => {
                let l = g.length();
                (0..n)
                    .map(|i| {
                        let (x0, x1) = (l * i as f64 / n as f64, l * (i + 1) as f64 / n as f64);
                        (1.0 / g.compliance_between(x0, x1), c, g.inertia_between(x0, x1))
                    })
                    .collect()
            }
            None => vec![(self.stiffness * n as f64, c, self.own_inertia / n as f64); n],
        }
    }
}

/// A rigid gear mesh: the two nodes turn at a fixed speed ratio.
#[derive(Clone, Debug, PartialEq)]
pub struct Gear {
    /// Unique among shafts and gears; defaults to `"<a>-<b>"`.
    pub name: String,
    /// The two inertias, by index into [`Model::inertias`].
    pub ends: [usize; 2],
    /// Speed of the first / speed of the second; negative for opposite directions of rotation.
    pub ratio: f64,
    /// Where it is written in the model file.
    pub span: Option<Range<usize>>,
}

/// Kind of torsional damper.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DamperKind {
    /// An inertia ring coupled to its hub by a viscous film (no spring).
    Viscous,
    /// A ring on a rubber (or spring) element with damping: a tuned absorber.
    Tuned,
    /// A centrifugal pendulum absorber: its "ring" is the pendulum mass's inertia about the axis,
    /// J_a = m (c + r)^2, held by the centrifugal spring J_a n^2 Omega^2 of its tuning order n.
    Pendulum,
}

/// A torsional damper: a ring (own node `<name>#ring`) coupled to the hub node `at`.
#[derive(Clone, Debug, PartialEq)]
pub struct Damper {
    /// Unique among shafts, gears and dampers.
    pub name: String,
    /// Viscous or tuned.
    pub kind: DamperKind,
    /// Hub node, index into [`Model::inertias`].
    pub at: usize,
    /// Inertia of the ring, kg m^2, > 0.
    pub ring_inertia: f64,
    /// Viscous damping between ring and hub, N m s/rad.
    pub damping: f64,
    /// Stiffness between ring and hub, N m/rad (0 for a viscous damper).
    pub stiffness: f64,
    /// Hysteretic loss factor of the spring element.
    pub loss_factor: f64,
    /// A tuned damper's rubber over frequency: (Hz, factor on `stiffness`, loss factor) at each point,
    /// linear between them and held beyond; `None`: constant.
    pub rubber_table: Option<(Vec<f64>, Vec<f64>, Vec<f64>)>,
    /// A viscous damper's silicone elasticity: the spring (N m/rad) in series with its `damping` (a
    /// Maxwell element); `None`: a plain dashpot.
    pub maxwell_stiffness: Option<f64>,
    /// A pendulum absorber's tuning order n = sqrt(c / r) (per revolution of its hub); `None` otherwise.
    pub order: Option<f64>,
    /// A viscous damper's silicone gap when its `damping` was computed from it.
    pub gap: Option<damper::ViscousGap>,
    /// Heat data for the checks (permissible power, ring temperature).
    pub heat: Option<damper::DamperHeat>,
    /// The silicone's or rubber's temperature its coefficients hold at (its tables or law applied), degC;
    /// `None`: the reference values as given.
    pub temperature: Option<f64>,
    /// Where it is written in the model file.
    pub span: Option<Range<usize>>,
}

/// How the amplitude of a [`TorqueSource`] depends on speed.
#[derive(Clone, Debug, PartialEq)]
pub enum Scaling {
    /// The same at every speed.
    Constant,
    /// amplitude (n / n_ref)^2, with n the speed of the node it acts on (propeller-like).
    SpeedSquared {
        /// Speed at which the amplitude is the given one, rad/s.
        reference_speed: f64,
    },
    /// Linear interpolation in a table over the node's speed (rad/s, ascending), clamped at the ends.
    Table {
        /// Speeds, rad/s, strictly ascending.
        speeds: Vec<f64>,
        /// Amplitudes, N m.
        amplitudes: Vec<f64>,
    },
}

/// A harmonic excitation torque T = A(n) cos(q theta + phase) at a node, with theta the angle of that
/// node (so the order q counts per revolution of that node): electric-motor ripple, propeller orders.
#[derive(Clone, Debug, PartialEq)]
pub struct TorqueSource {
    /// Label.
    pub name: String,
    /// Node it acts on, index into [`Model::inertias`].
    pub at: usize,
    /// Order per revolution of the node.
    pub order: f64,
    /// Amplitude, N m (at the reference speed for [`Scaling::SpeedSquared`]; unused for a table).
    pub amplitude: f64,
    /// Phase, rad.
    pub phase: f64,
    /// Speed dependence.
    pub scaling: Scaling,
    /// Where it is written in the model file.
    pub span: Option<Range<usize>>,
}

impl TorqueSource {
    /// Amplitude, N m, when the node turns at `speed` (rad/s).
    pub fn amplitude_at(&self, speed: f64) -> f64 {
        match &self.scaling {
            Scaling::Constant => self.amplitude,
            Scaling::SpeedSquared { reference_speed } => self.amplitude * (speed / reference_speed).powi(2),
            Scaling::Table { speeds, amplitudes } => {
                let w = speed.abs();
                let k = speeds.partition_point(|&s| s <= w);
                if k == 0 {
                    amplitudes[0]
                } else if k == speeds.len() {
                    amplitudes[k - 1]
                } else {
                    let t = (w - speeds[k - 1]) / (speeds[k] - speeds[k - 1]);
                    amplitudes[k - 1] + t * (amplitudes[k] - amplitudes[k - 1])
                }
            }
        }
    }
}

/// Analysis defaults stored in the model file (`[analysis]`); command-line options override them.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct AnalysisSettings {
    /// Excitation orders (per revolution of the reference node).
    pub orders: Option<Vec<f64>>,
    /// Speed range of the reference node, rad/s.
    pub speed_range: Option<(f64, f64)>,
    /// Name of the node whose speed the model is reduced to.
    pub reference: Option<String>,
    /// Pairs of nodes whose relative twist the forced response reports.
    pub twists: Vec<(String, String)>,
}

/// A validated torsional model in SI units.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Model {
    /// Optional title.
    pub title: Option<String>,
    /// Inertias, in file order.
    pub inertias: Vec<Inertia>,
    /// Shafts, in file order.
    pub shafts: Vec<Shaft>,
    /// Gear meshes, in file order.
    pub gears: Vec<Gear>,
    /// Torsional dampers.
    pub dampers: Vec<Damper>,
    /// Nonlinear couplings (`[[coupling]]`): backlash, progressive, clutch, speed-dependent damping.
    pub couplings: Vec<Coupling>,
    /// Harmonic torque sources (`[[excitation]]`).
    pub excitations: Vec<TorqueSource>,
    /// Modal damping ratio applied to every elastic mode in forced response (`[damping] modal_ratio`).
    pub modal_damping: f64,
    /// The reciprocating engine (`[engine]`), whose crank mechanism adds its mean inertia to the throws.
    pub engine: Option<engine::Engine>,
    /// The time-domain run (`[simulation]`), SI units; `engine` there is `Some` unless the file turns it off
    /// (it only acts when the model has an engine).
    pub simulation: Option<simulation::SimulationSpec>,
    /// `[analysis]` defaults.
    pub analysis: AnalysisSettings,
    /// The text it was read from, if any.
    pub source: Option<Arc<ModelSource>>,
    /// Values that are valid but implausible (a bare number probably meant in another unit), located like
    /// errors; see [`Model::warning_report`].
    pub warnings: Vec<Diagnostic>,
    /// The engine's hydrodynamic main bearings (`[[main_bearing]]`).
    pub main_bearings: Vec<bearing::MainBearing>,
    /// The crankshaft from geometry (`[crankshaft]`). Its equivalent torsional chain is part of
    /// `inertias` (nodes `<name>:journal<k>`, `<name>:pin<k>`) and `shafts` (`<name>:front`,
    /// `<name>:throw<k>a`, `<name>:throw<k>b`, `<name>:rear`), so every torsional analysis runs on it.
    pub crankshaft: Option<crankshaft::Crankshaft>,
    /// The operating cases of `[[case]]` (`holzer forced --cases`).
    pub cases: Vec<case::OperatingCase>,
    /// Constant forces beyond the end mains (`[[overhung_load]]`), for the main-bearing loads.
    pub overhung_loads: Vec<crank_loads::OverhungLoad>,
    /// The crank's counterweights as the rigid crank's bearing loads take them: `[[counterweight]]`, or the
    /// `[crankshaft]`'s (lumped at their throws).
    pub counterweights: Vec<crank_loads::ThrowCounterweight>,
}

impl Model {
    /// Reads and validates a model from TOML text; `source_name` labels errors and is usually the file path:
    /// files the model names (pressure curves) are read relative to its folder.
    ///
    /// # Errors
    /// [`ModelError`] listing every problem found, each with element, field and location.
    pub fn from_toml(text: &str, source_name: &str) -> Result<Model, ModelError> {
        validate::from_toml(text, source_name)
    }

    /// The warnings with the text to locate them in, or `None` when there are none.
    pub fn warning_report(&self) -> Option<ModelError> {
        (!self.warnings.is_empty()).then(|| self.error(self.warnings.clone()))
    }

    /// Index of the inertia called `name`.
    pub fn inertia_index(&self, name: &str) -> Option<usize> {
        self.inertias.iter().position(|i| i.name == name)
    }

    /// Checks the value rules for a model built in Rust (names unique, values finite and of the right
    /// sign, ends valid).
    ///
    /// # Errors
    /// [`ModelError`] with every violation.
    pub fn check(&self) -> Result<(), ModelError> {
        let d = validate::check_values(self);
        if d.is_empty() {
            Ok(())
        } else {
            Err(self.error(d))
        }
    }

    /// Wraps diagnostics into an error that can locate them in this model's source.
    pub(crate) fn error(&self, diagnostics: Vec<Diagnostic>) -> ModelError {
        let (name, text) = match &self.source {
            Some(s) => (s.name.clone(), s.text.clone()),
            None => ("model".to_string(), String::new()),
        };
        ModelError { source_name: name, source_text: text, diagnostics }
    }

    /// Display name of an end.
    pub fn end_name(&self, e: End) -> &str {
        match e {
            End::Ground => GROUND,
            End::Node(i) => &self.inertias[i].name,
        }
    }
}
