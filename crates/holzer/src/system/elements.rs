//! The element table: what each element of the assembled system is, what it is called, and which springs
//! of [`System::springs`] it maps to. Analyses ask the table instead of counting model lists.

use std::ops::Range;

use super::System;
use crate::model::{Coupling, Damper, Gear, Shaft, TorqueSource};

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
