//! The element table: what each element of the assembled system is, what it is called, and which springs
//! of [`System::springs`] it maps to. Analyses ask the table instead of counting model lists.

use std::ops::Range;

use super::System;
use crate::model::{Coupling, Damper, End, Gear, Model, Shaft, TorqueSource};

/// What an element is, with its model data (SI units).
#[derive(Clone, Debug, PartialEq)]
pub enum ElementKind {
    /// A shaft, possibly split into segments (`<name>/1` .. `<name>/n` for its springs).
    Shaft(Shaft),
    /// A torsional damper: its ring node `<name>#ring` is coupled to the hub by one spring-damper.
    Damper(Damper),
    /// A nonlinear coupling; its spring is the linearisation ([`Coupling::linear_stiffness`]).
    Coupling(Coupling),
    /// A rigid gear mesh: no spring, it merges its two nodes into one DOF.
    Gear(Gear),
    /// A cylinder of the engine acting on its throw node (`cylinder` from 0 in the engine's spec order).
    Throw {
        /// Cylinder index, from 0.
        cylinder: usize,
        /// The throw node, index into [`System::nodes`].
        node: usize,
    },
    /// A harmonic torque source (`[[excitation]]`), index into [`System::sources`].
    Source(usize),
}

impl ElementKind {
    /// The kind as the model file names its table: `shaft`, `damper`, `coupling`, `gear`, `throw`,
    /// `excitation`.
    pub fn label(&self) -> &'static str {
        match self {
            ElementKind::Shaft(_) => "shaft",
            ElementKind::Damper(_) => "damper",
            ElementKind::Coupling(_) => "coupling",
            ElementKind::Gear(_) => "gear",
            ElementKind::Throw { .. } => "throw",
            ElementKind::Source(_) => "excitation",
        }
    }
}

/// Where an end of a spring element is.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum LayoutEnd {
    /// The fixed frame.
    Ground,
    /// A model inertia, index into [`Model::inertias`].
    Node(usize),
    /// A node of the element's own, `<name>#<suffix>`, with this inertia (kg m^2): a damper's ring.
    Own { suffix: &'static str, inertia: f64 },
}

impl From<End> for LayoutEnd {
    fn from(e: End) -> Self {
        match e {
            End::Ground => LayoutEnd::Ground,
            End::Node(i) => LayoutEnd::Node(i),
        }
    }
}

/// How a spring element joins its ends: springs in series (internal nodes `<name>#1` .. between them),
/// each (stiffness N m/rad, viscous damping N m s/rad, own inertia kg m^2 lumped half on each end), with
/// one hysteretic loss factor, in the frame of its first end. `speed_ratio` is the speed of the second end
/// over that of the first (1 for a shaft; an elastic gear mesh would give its ratio, its spring then being
/// the mesh stiffness seen from the first end: in DOF coordinates it is still k n^2 (phi_a - phi_b)).
pub(crate) struct Layout {
    pub ends: [LayoutEnd; 2],
    pub pieces: Vec<(f64, f64, f64)>,
    pub loss_factor: f64,
    pub speed_ratio: f64,
    /// A stiffness that depends on frequency or speed (one piece only).
    pub law: Option<super::SpringLaw>,
}

impl ElementKind {
    /// The springs of a spring element; `None` for gears, throws and sources. A new spring element type
    /// adds its arm here and nothing in the assembly.
    pub(crate) fn layout(&self) -> Option<Layout> {
        match self {
            ElementKind::Shaft(s) => Some(Layout {
                ends: [s.ends[0].into(), s.ends[1].into()],
                pieces: s.elements(),
                loss_factor: s.loss_factor,
                speed_ratio: 1.0,
                law: None,
            }),
            ElementKind::Damper(d) => Some(Layout {
                ends: [LayoutEnd::Node(d.at), LayoutEnd::Own { suffix: "ring", inertia: d.ring_inertia }],
                pieces: vec![(d.stiffness, d.damping, 0.0)],
                loss_factor: d.loss_factor,
                speed_ratio: 1.0,
                law: damper_law(d),
            }),
            // The linearisation (see `Coupling::linear_stiffness`); the time domain uses the true law.
            ElementKind::Coupling(c) => Some(Layout {
                ends: [c.ends[0].into(), c.ends[1].into()],
                pieces: vec![(c.linear_stiffness(), c.linear_damping(), 0.0)],
                loss_factor: c.loss_factor,
                speed_ratio: 1.0,
                law: c.rating.as_ref().and_then(|r| r.law(c.mean_torque.as_ref())),
            }),
            ElementKind::Gear(_) | ElementKind::Throw { .. } | ElementKind::Source(_) => None,
        }
    }
}

/// A damper's spring law: a pendulum's centrifugal spring, a Maxwell silicone, a rubber table.
fn damper_law(d: &Damper) -> Option<super::SpringLaw> {
    if let Some(n) = d.order {
        return Some(super::SpringLaw::Centrifugal { kappa: d.ring_inertia * n * n });
    }
    if let Some(k) = d.maxwell_stiffness {
        return Some(super::SpringLaw::Maxwell { stiffness: k, damping: d.damping });
    }
    d.rubber_table.as_ref().map(|(hz, k, eta)| super::SpringLaw::FrequencyTable {
        hz: hz.clone(),
        stiffness: k.iter().map(|f| f * d.stiffness).collect(),
        loss_factor: eta.clone(),
    })
}

/// The spring elements of `model` with their names, in the order of [`super::Spring::element`]: shafts,
/// dampers, couplings.
pub(crate) fn spring_kinds(model: &Model) -> Vec<(String, ElementKind)> {
    let mut kinds: Vec<(String, ElementKind)> = Vec::new();
    kinds.extend(model.shafts.iter().map(|s| (s.name.clone(), ElementKind::Shaft(s.clone()))));
    kinds.extend(model.dampers.iter().map(|d| (d.name.clone(), ElementKind::Damper(d.clone()))));
    kinds.extend(model.couplings.iter().map(|c| (c.name.clone(), ElementKind::Coupling(c.clone()))));
    kinds
}

/// One element of the system.
#[derive(Clone, Debug, PartialEq)]
pub struct Element {
    /// Its name (unique among the elements that carry springs; throws are `cylinder <k>` from 1).
    pub name: String,
    /// What it is.
    pub kind: ElementKind,
    /// Its springs in [`System::springs`], first end to second (empty for gears, throws, sources and a shaft
    /// whose ends gears lock together).
    pub springs: Range<usize>,
}

impl Element {
    /// True for elements that carry torque through springs: shafts, dampers, couplings.
    pub fn is_spring(&self) -> bool {
        matches!(self.kind, ElementKind::Shaft(_) | ElementKind::Damper(_) | ElementKind::Coupling(_))
    }

    /// The shaft data, when the element is a shaft.
    pub fn shaft(&self) -> Option<&Shaft> {
        match &self.kind {
            ElementKind::Shaft(s) => Some(s),
            _ => None,
        }
    }

    /// The coupling data, when the element is a coupling.
    pub fn coupling(&self) -> Option<&Coupling> {
        match &self.kind {
            ElementKind::Coupling(c) => Some(c),
            _ => None,
        }
    }
}

impl System {
    /// The element called `name` among those that carry springs (shafts, dampers, couplings).
    pub fn spring_element(&self, name: &str) -> Option<usize> {
        self.elements.iter().position(|e| e.is_spring() && e.name == name)
    }

    /// The harmonic torque sources (`[[excitation]]`) acting on the system, their `at` indexing
    /// [`System::nodes`] (model inertias come first, so the model's indices hold).
    pub fn sources(&self) -> &[TorqueSource] {
        &self.sources
    }
}
