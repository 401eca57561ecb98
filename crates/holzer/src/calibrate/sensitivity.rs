//! Sensitivities of natural frequencies to model parameters.
//!
//! For a J-normalised mode phi of K phi = w^2 J phi (a simple eigenvalue), the derivative of the eigenvalue
//! with respect to a parameter p is d(w^2)/dp = phi^T (dK/dp - w^2 dJ/dp) phi (Fox and Kapoor 1968). A
//! stiffness enters K linearly, so d(w^2)/dp = phi^T K_e phi / p with K_e the element's own springs; an
//! inertia enters J linearly, so d(w^2)/dp = -w^2 phi_d^2 J_part / p. Damping does not change the undamped
//! frequencies: its derivative is exactly 0. Other fields (a shaft's own inertia, lumped over its segment
//! nodes) are differentiated numerically.

use crate::model::parameter::Parameter;
use crate::model::Model;
use crate::system::{ElementKind, System};

/// How a parameter enters the undamped eigenproblem of an assembled system.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Entry {
    /// Scales the springs of this element of [`System::elements`] (their stiffness).
    Springs(usize),
    /// Adds to the inertia of a DOF, `ratio2` (the node's speed ratio squared) per kg m^2 of the parameter.
    Inertia { dof: usize, ratio2: f64 },
    /// Does not enter the undamped problem (damping, loss factors).
    None,
    /// Enters in a way the closed form does not cover: differentiate numerically.
    Numeric,
}

/// How `p` enters `system` (assembled from `model`).
pub(crate) fn entry(model: &Model, system: &System, p: &Parameter) -> Entry {
    match (p.table.as_str(), p.field.as_str()) {
        ("shaft" | "damper", "stiffness") => system
            .elements
            .iter()
            .position(|e| e.name == p.element && matches!(e.kind, ElementKind::Shaft(_) | ElementKind::Damper(_)))
            .map_or(Entry::Numeric, Entry::Springs),
        ("inertia", "inertia") => {
            let Some(i) = model.inertia_index(&p.element) else { return Entry::Numeric };
            match system.nodes.iter().find(|n| n.inertia_index == Some(i)) {
                Some(n) => Entry::Inertia { dof: n.dof, ratio2: n.ratio * n.ratio },
                None => Entry::Numeric,
            }
        }
        ("damper", "ring_inertia") => {
            let ring = format!("{}#ring", p.element);
            match system.nodes.iter().find(|n| n.name == ring) {
                Some(n) => Entry::Inertia { dof: n.dof, ratio2: n.ratio * n.ratio },
                None => Entry::Numeric,
            }
        }
        (_, "damping" | "loss_factor" | "modal_ratio") => Entry::None,
        _ => Entry::Numeric,
    }
}

/// d(w^2)/dp of a mode (`omega2` = w^2, rad^2/s^2, `phi` its J-normalised DOF shape) for a parameter of
/// value `p` (SI), or `None` for [`Entry::Numeric`].
pub(crate) fn eigen_derivative(system: &System, e: &Entry, omega2: f64, phi: &[f64], p: f64) -> Option<f64> {
    match *e {
        // K is linear in a stiffness (positive): dK/dp = K_e / p.
        Entry::Springs(k) => Some(
            system.springs[system.elements[k].springs.clone()]
                .iter()
                .map(|s| {
                    let at = |d: Option<usize>| d.map_or(0.0, |d| phi[d]);
                    let twist = at(s.dofs[0]) - at(s.dofs[1]);
                    s.stiffness * twist * twist
                })
                .sum::<f64>()
                / p,
        ),
        Entry::Inertia { dof, ratio2 } => Some(-omega2 * phi[dof] * phi[dof] * ratio2),
        Entry::None => Some(0.0),
        Entry::Numeric => None,
    }
}
