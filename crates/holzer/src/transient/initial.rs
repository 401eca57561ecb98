//! The initial state of a time-domain run: given values, a periodic start, consistent massless DOFs and
//! the initial accelerations.

use crate::error::Error;
use crate::system::System;
use crate::tree::GROUND;

use super::nonlinear::Nonlinear;
use super::periodic;
use super::setup::{node, Setup};
use super::stepper::{rebase, residual};
use super::SimulationSpec;

/// The state at t = 0 in DOF coordinates: angles `base + u` (rad), speeds `v` (rad/s), accelerations `a`
/// (rad/s^2) and the external torques `f` at that state (N m).
pub(super) struct State {
    pub base: f64,
    pub u: Vec<f64>,
    pub v: Vec<f64>,
    pub a: Vec<f64>,
    pub f: Vec<f64>,
}

/// The angles and speeds (DOF coordinates) the spec gives: `spec.initial.speed` on every DOF, the
/// per-node values over it. O(nodes given).
///
/// # Errors
/// [`Error::Input`] for an unknown node, a value that is not finite, or two nodes of one DOF that disagree.
pub(super) fn given(system: &System, spec: &SimulationSpec) -> Result<(Vec<f64>, Vec<f64>), Error> {
    let n = system.dofs();
    let mut u = vec![0.0; n];
    let mut v = vec![spec.initial.speed; n];
    let mut given_angle = vec![None::<(f64, &str)>; n];
    let mut given_speed = vec![None::<(f64, &str)>; n];
    for s in &spec.initial.nodes {
        let i = node(system, &s.node, "initial state")?;
        let nd = &system.nodes[i];
        for (value, given, what) in [(s.angle, &mut given_angle, "angle"), (s.speed, &mut given_speed, "speed")] {
            let Some(x) = value else { continue };
            if !x.is_finite() {
                return Err(Error::Input(format!("initial {what} of '{}' is not finite", s.node)));
            }
            let dofv = x / nd.ratio;
            if let Some((other, name)) = given[nd.dof] {
                if (other - dofv).abs() > 1e-12 * (1.0 + other.abs()) {
                    return Err(Error::Input(format!(
                        "initial {what}s of '{}' and '{name}' disagree: the nodes turn together (rigid gears)",
                        s.node
                    )));
                }
            }
            given[nd.dof] = Some((dofv, &s.node));
        }
    }
    for d in 0..n {
        if let Some((x, _)) = given_angle[d] {
            u[d] = x;
        }
        if let Some((x, _)) = given_speed[d] {
            v[d] = x;
        }
    }
    Ok((u, v))
}

/// The initial state of the run `setup` (whose controllers get their initial integral and whose notes
/// the periodic start's). Cost: O(N) on trees; a periodic start adds its steady-state solve.
///
/// # Errors
/// Those of [`given`] and [`periodic::check_start`] ([`Error::Input`]), then [`Error::Analysis`] from the
/// periodic steady state or the static equations of massless DOFs.
pub(super) fn initial_state(system: &System, spec: &SimulationSpec, setup: &mut Setup) -> Result<State, Error> {
    let n = system.dofs();
    let (mut u, mut v) = given(system, spec)?;
    for (_, dof, ratio, law) in &setup.drives {
        v[*dof] = law.speed_at(0.0).0 / ratio;
    }
    if spec.periodic_start {
        periodic::check_start(spec)?;
        let (w_ref, fixed) = (&setup.loss.per_element, &setup.fixed);
        let (du, dv, note) = periodic::deviations(
            system,
            spec,
            &setup.elements,
            w_ref,
            fixed,
            &setup.nl.controllers,
            spec.initial.speed,
        )?;
        for i in (0..n).filter(|&i| !fixed[i]) {
            u[i] += du[i];
            v[i] += dv[i];
        }
        // A controller in steady state holds the integral that makes its torque balance the mean load.
        for c in &mut setup.nl.controllers {
            c.set_integral(-c.n * du[c.dof]);
        }
        setup.notes.push(note);
    }
    let mut base = 0.0;
    rebase(&mut base, &mut u, system.nodes[system.reference].dof);
    setup.nl.set_state(0.0, base, &u, &v);
    consistent_massless(setup, base, &mut u, &mut v)?;
    let mut f = vec![0.0; n];
    let a = accelerations(setup, base, &u, &v, &mut f)?;
    Ok(State { base, u, v, a, f })
}

/// Makes the angles and speeds of massless undamped free DOFs consistent with their static equations, so
/// that the trapezoidal rule does not start with a jump.
fn consistent_massless(setup: &Setup, base: f64, u: &mut [f64], v: &mut [f64]) -> Result<(), Error> {
    let (structure, nl, forces) = (&setup.structure, &setup.nl, &setup.forces);
    let n = u.len();
    let mut damped = vec![false; n];
    for e in &structure.elements {
        if e.c > 0.0 {
            for x in [e.a, e.b] {
                if x != GROUND {
                    damped[x] = true;
                }
            }
        }
    }
    let algebraic: Vec<bool> =
        (0..n).map(|i| setup.massless[i] && !damped[i] && structure.damping[i] == 0.0 && !setup.fixed[i]).collect();
    if !algebraic.iter().any(|&x| x) {
        return Ok(());
    }
    let keep: Vec<bool> = algebraic.iter().map(|x| !x).collect();
    let static_factor = structure.factor(0.0, 0.0, &keep)?;
    let mut f = vec![0.0; n];
    let mut scratch = vec![0.0; n];
    forces.time_part(0.0, &mut f);
    forces.add_state_part(0.0, base, u, v, &mut f)?;
    let zero = vec![0.0; n];
    // Angles: K_MM dphi_M = T_M - (K phi)_M with the other DOFs held.
    residual(structure, nl, base, u, &zero, &zero, &f, &mut scratch);
    for i in 0..n {
        scratch[i] = if keep[i] { 0.0 } else { -scratch[i] };
    }
    static_factor.solve(&mut scratch);
    for i in 0..n {
        u[i] += scratch[i];
    }
    // Speeds: K_MM dv_M = -(K v)_M (the speeds as angles of the same static equations).
    residual(structure, &Nonlinear::default(), 0.0, v, &zero, &zero, &zero, &mut scratch);
    for i in 0..n {
        scratch[i] = if keep[i] { 0.0 } else { -scratch[i] };
    }
    static_factor.solve(&mut scratch);
    for i in 0..n {
        v[i] += scratch[i];
    }
    Ok(())
}

/// The initial accelerations: J a = T - C v - K phi on DOFs with inertia; the drive's law on driven DOFs.
/// Leaves the torques at the state in `f` and the nonlinear elements set to it.
fn accelerations(setup: &mut Setup, base: f64, u: &[f64], v: &[f64], f: &mut [f64]) -> Result<Vec<f64>, Error> {
    let n = u.len();
    let mut a = vec![0.0; n];
    let mut scratch = vec![0.0; n];
    setup.forces.time_part(0.0, f);
    setup.forces.add_state_part(0.0, base, u, v, f)?;
    setup.nl.set_state(0.0, base, u, v);
    let structure = &setup.structure;
    residual(structure, &setup.nl, base, u, v, &a, f, &mut scratch);
    for i in 0..n {
        if !setup.massless[i] {
            a[i] = -scratch[i] / structure.inertia[i];
        }
    }
    for (_, dof, ratio, law) in &setup.drives {
        a[*dof] = law.speed_at(0.0).1 / ratio;
    }
    Ok(a)
}
