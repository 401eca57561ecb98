//! What double precision cannot carry: values whose sums or quotients leave the floating-point range are
//! refused with the element named (`check_range`); springs so unequal where they meet that the softer one
//! is lost in the rounding of the stiffer become warnings ([`warnings`]).
//!
//! Where two springs meet at a DOF, the stiffness matrix holds their sum there: a softer spring k_s next to
//! a stiffer k_b keeps about 16 - log10(k_b / k_s) significant digits, and none above 1e16. Every method
//! (dense, tridiagonal, tree elimination) works on that sum, so the modes that the soft spring governs are
//! then wrong whatever the solver. The usual intent is a rigid joint (a [`crate::model::Gear`] of ratio 1)
//! or a massless node.

use super::{Spring, System};
use crate::error::Diagnostic;
use crate::units::num;

/// Stiffness ratio at a DOF above which a warning is given: the softer spring keeps < 6 digits.
pub const STIFFNESS_RATIO_WARNING: f64 = 1e10;

/// The element's label as the model names it: `shaft 'nose'`.
fn label(system: &System, s: &Spring) -> String {
    let e = &system.elements[s.element];
    format!("{} '{}'", e.kind.label(), e.name)
}

/// `Err(message)` naming the node or element whose values overflow or underflow in the equations of motion:
/// a stiffness sum at a DOF that is not finite, an inertia that is subnormal (below 2.2e-308 kg m^2), or a
/// stiffness over an inertia (omega^2) beyond the range.
pub(super) fn check_range(system: &System) -> Result<(), String> {
    let n = system.dofs();
    let mut kdiag = vec![0.0; n];
    let mut stiffest: Vec<Option<usize>> = vec![None; n];
    for (i, s) in system.springs.iter().enumerate() {
        if !s.stiffness.is_finite() || !s.damping.is_finite() {
            return Err(format!(
                "{}: its stiffness or damping reduced to the reference speed ({} N m/rad, {} N m s/rad) is \
                 beyond the floating-point range",
                label(system, s),
                num(s.stiffness),
                num(s.damping)
            ));
        }
        for &d in s.dofs.iter().flatten() {
            kdiag[d] += s.stiffness;
            if stiffest[d].is_none_or(|j| system.springs[j].stiffness < s.stiffness) {
                stiffest[d] = Some(i);
            }
        }
    }
    let node_of = |d: usize| system.nodes.iter().find(|n| n.dof == d).map_or("?", |n| n.name.as_str());
    for d in 0..n {
        let j = system.inertia[d];
        let spring = stiffest[d].map(|i| label(system, &system.springs[i])).unwrap_or_default();
        if !kdiag[d].is_finite() {
            return Err(format!(
                "node '{}': the stiffness of its springs adds up beyond the floating-point range (stiffest: {spring})",
                node_of(d)
            ));
        }
        if !j.is_finite() || (j > 0.0 && j < f64::MIN_POSITIVE) {
            return Err(format!(
                "node '{}': its inertia reduced to the reference speed ({} kg m^2) is outside the floating-point \
                 range (2.2e-308 .. 1.8e308); give 0 for a massless node",
                node_of(d),
                num(j)
            ));
        }
        // Twice the diagonal over the inertia bounds the highest omega^2 (Gershgorin).
        if j > 0.0 && !(2.0 * kdiag[d] / j).is_finite() {
            return Err(format!(
                "node '{}': stiffness {} N m/rad ({spring}) over inertia {} kg m^2 puts omega^2 beyond the \
                 floating-point range",
                node_of(d),
                num(kdiag[d]),
                num(j)
            ));
        }
    }
    Ok(())
}

/// One warning per DOF where the stiffest and the softest spring differ by more than
/// [`STIFFNESS_RATIO_WARNING`], naming both and the node.
pub fn warnings(system: &System) -> Vec<Diagnostic> {
    let n = system.dofs();
    let mut soft: Vec<Option<usize>> = vec![None; n];
    let mut stiff: Vec<Option<usize>> = vec![None; n];
    for (i, s) in system.springs.iter().enumerate() {
        if s.stiffness <= 0.0 {
            continue;
        }
        for &d in s.dofs.iter().flatten() {
            if soft[d].is_none_or(|j| system.springs[j].stiffness > s.stiffness) {
                soft[d] = Some(i);
            }
            if stiff[d].is_none_or(|j| system.springs[j].stiffness < s.stiffness) {
                stiff[d] = Some(i);
            }
        }
    }
    let mut out = Vec::new();
    for d in 0..n {
        let (Some(a), Some(b)) = (soft[d], stiff[d]) else { continue };
        let (ks, kb) = (system.springs[a].stiffness, system.springs[b].stiffness);
        let ratio = kb / ks;
        if ratio <= STIFFNESS_RATIO_WARNING {
            continue;
        }
        let node = system.nodes.iter().find(|n| n.dof == d).map_or("?", |n| n.name.as_str());
        let digits = 16.0 - ratio.log10();
        let kept = if digits < 1.0 {
            "is lost entirely in its rounding: results that depend on it are wrong".to_string()
        } else {
            format!("keeps only about {digits:.0} significant digits in double precision")
        };
        out.push(Diagnostic::new(
            label(system, &system.springs[a]),
            "stiffness",
            format!(
                "{} N m/rad meets {} ({} N m/rad, {ratio:.1e} times stiffer) at node '{node}' and {kept}; if {} \
                 is meant to be rigid, join its ends by a [[gear]] with ratio = 1 instead",
                num(ks),
                label(system, &system.springs[b]),
                num(kb),
                label(system, &system.springs[b]),
            ),
        ));
    }
    out
}
