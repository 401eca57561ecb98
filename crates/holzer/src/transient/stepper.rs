//! One Newmark step and its helpers: the fixed point or Newton iteration of the end-of-step state.

use crate::error::Error;

use super::forces::Forces;
use super::kernel::{Factor, Structure};
use super::nonlinear::Nonlinear;
use super::setup::{IdealDrive, Setup};
use super::SimulationSpec;

/// Moves the reference DOF's angle into `base` once it exceeds 1 rad, so that the deviations `u` stay small.
pub(super) fn rebase(base: &mut f64, u: &mut [f64], reference: usize) {
    let s = u[reference];
    if s.abs() > 1.0 {
        *base += s;
        u.iter_mut().for_each(|x| *x -= s);
    }
}

/// out = J acc + C v + K phi - f, with DOF angles `base + u` (ground at 0): the torque an external agent
/// would have to add on each DOF for this motion (a drive's reaction on its DOF).
/// The accepted torques of the nonlinear elements `nl` are included (set with [`Nonlinear::set_state`]).
#[allow(clippy::too_many_arguments)]
pub(super) fn residual(
    s: &Structure,
    nl: &Nonlinear,
    base: f64,
    u: &[f64],
    v: &[f64],
    acc: &[f64],
    f: &[f64],
    out: &mut [f64],
) {
    for i in 0..out.len() {
        out[i] = s.inertia[i] * acc[i] + s.damping[i] * v[i] - f[i];
    }
    s.add_element_torques(1.0, 1.0, base, u, v, out);
    nl.add_accepted(out);
}

/// One Newmark step, with its buffers.
pub(super) struct Stepper<'a> {
    pub(super) structure: &'a Structure,
    pub(super) forces: &'a Forces<'a>,
    pub(super) fixed: &'a [bool],
    pub(super) drives: &'a [IdealDrive],
    pub(super) iterate: bool,
    pub(super) tolerance: f64,
    pub(super) max_iterations: usize,
    /// The factor and the step it was made for.
    pub(super) factor: Option<(f64, Factor)>,
    pub(super) u1: Vec<f64>,
    pub(super) v1: Vec<f64>,
    pub(super) a1: Vec<f64>,
    /// Torques at the end of the step (last iterate).
    pub(super) f1: Vec<f64>,
    /// Torques that depend on time only, at the end of the step.
    pub(super) ft: Vec<f64>,
    pub(super) r0: Vec<f64>,
    pub(super) b: Vec<f64>,
    /// 1 for DOFs with inertia, 0 for massless ones (whose acceleration is kept 0).
    pub(super) has_inertia: Vec<f64>,
    /// Couplings and controllers.
    pub(super) nl: Nonlinear,
    /// Their tangents at the current iterate, and those the factor was made with.
    pub(super) tangents: Vec<(usize, usize, f64)>,
    pub(super) factored_tangents: Vec<f64>,
}

impl<'a> Stepper<'a> {
    /// The stepper of the run `setup`, whose couplings and controllers `nl` (taken out of it) it moves on.
    pub(super) fn new(setup: &'a Setup<'a>, nl: Nonlinear, spec: &SimulationSpec) -> Stepper<'a> {
        let n = setup.structure.len();
        Stepper {
            structure: &setup.structure,
            forces: &setup.forces,
            fixed: &setup.fixed,
            drives: &setup.drives,
            iterate: setup.iterate,
            tolerance: spec.tolerance,
            max_iterations: spec.max_iterations,
            factor: None,
            u1: vec![0.0; n],
            v1: vec![0.0; n],
            a1: vec![0.0; n],
            f1: vec![0.0; n],
            ft: vec![0.0; n],
            r0: vec![0.0; n],
            b: vec![0.0; n],
            has_inertia: setup.massless.iter().map(|&m| if m { 0.0 } else { 1.0 }).collect(),
            nl,
            tangents: Vec::new(),
            factored_tangents: Vec::new(),
        }
    }

    /// From (u, v, a) at `t1 - h` to (u1, v1, a1) at `t1` (deviations from the same `base`). Returns the
    /// number of solves.
    pub(super) fn step(&mut self, t1: f64, h: f64, base: f64, u: &[f64], v: &[f64], a: &[f64]) -> Result<usize, Error> {
        let t0 = t1 - h;
        let n = u.len();
        let nonlinear = !self.nl.is_empty();
        if self.factor.as_ref().is_none_or(|(hf, _)| *hf != h) && !nonlinear {
            self.factor = Some((h, self.structure.factor(4.0 / (h * h), 2.0 / h, self.fixed)?));
        }
        let (c2, c4, c4h2) = (2.0 / h, 4.0 / h, 4.0 / (h * h));
        // r0 = J (4/h v + a) + C v - K phi + T(t1) of the time-only torques.
        let s = self.structure;
        self.forces.time_part(t1, &mut self.ft);
        for ((((r, j), c), f), (v, a)) in
            self.r0.iter_mut().zip(&s.inertia).zip(&s.damping).zip(&self.ft).zip(v.iter().zip(a))
        {
            *r = j * (c4 * v + a) + c * v + f;
        }
        s.add_element_torques(-1.0, 1.0, base, u, v, &mut self.r0);
        let mut solves = 1;
        if !self.iterate {
            // Linear in the state: one solve. The increment lands in u1.
            let du = &mut self.u1;
            du.copy_from_slice(&self.r0);
            for (_, dof, ratio, law) in self.drives {
                du[*dof] = law.travel(t0, t1) / ratio;
            }
            let Some((_, factor)) = &self.factor else { unreachable!() };
            factor.solve(du);
            std::mem::swap(&mut self.f1, &mut self.ft);
        } else {
            // Fixed point on the state-dependent torques, from the predictor h v + h^2/2 a; increment in u1.
            let du = &mut self.u1;
            for i in 0..n {
                du[i] = h * v[i] + 0.5 * h * h * a[i];
            }
            for (_, dof, ratio, law) in self.drives {
                du[*dof] = law.travel(t0, t1) / ratio;
            }
            let mut solved = false;
            loop {
                // The end-of-step state of the current iterate (angles kept in a1 for the moment).
                self.f1.copy_from_slice(&self.ft);
                for i in 0..n {
                    self.v1[i] = c2 * du[i] - v[i];
                    self.a1[i] = u[i] + du[i];
                }
                self.forces.add_state_part(t1, base, &self.a1, &self.v1, &mut self.f1)?;
                for (b, (r0, (f1, ft))) in self.b.iter_mut().zip(self.r0.iter().zip(self.f1.iter().zip(&self.ft))) {
                    *b = r0 + f1 - ft;
                }
                if nonlinear {
                    // Newton on the couplings and controllers: their end torques and tangents at this iterate.
                    self.nl.trial(t1, h, base, u, v, &self.a1, &self.v1);
                    // Piecewise-linear laws: when this iterate lies in the pieces the last Newton step was
                    // made in, and nothing else depends on the state, that step was exact.
                    if solved && !self.forces.state_dependent() && self.nl.same_linear_regions() {
                        break;
                    }
                    self.nl.add_newton_rhs(du, &mut self.b);
                    self.nl.tangents(&mut self.tangents);
                    let stale = self.factor.as_ref().is_none_or(|(hf, _)| *hf != h)
                        || self
                            .tangents
                            .iter()
                            .zip(&self.factored_tangents)
                            .any(|(t, w)| (t.2 - w).abs() > 1e-9 * (t.2.abs() + w.abs()) + f64::MIN_POSITIVE);
                    if stale {
                        self.factor = Some((h, self.structure.factor_with(c4h2, c2, self.fixed, &self.tangents)?));
                        self.factored_tangents.clear();
                        self.factored_tangents.extend(self.tangents.iter().map(|t| t.2));
                    }
                }
                for (i, b) in self.b.iter_mut().enumerate() {
                    if self.fixed[i] {
                        *b = du[i];
                    }
                }
                let Some((_, factor)) = &self.factor else { unreachable!() };
                factor.solve(&mut self.b);
                solved = true;
                let mut change: f64 = 0.0;
                let mut scale: f64 = 0.0;
                for (b, d) in self.b.iter().zip(du.iter()) {
                    change = change.max((b - d).abs());
                    scale = scale.max(b.abs());
                }
                du.copy_from_slice(&self.b);
                if change <= self.tolerance * scale {
                    break;
                }
                if solves >= self.max_iterations {
                    return Err(Error::Analysis(format!(
                        "the state-dependent torques did not converge in {solves} iterations at t = {t1:.9} s \
                         (change {change:.3e} of an increment of {scale:.3e} rad): use a smaller step"
                    )));
                }
                solves += 1;
            }
        }
        // Newmark's updates; u1 turns from the increment into the deviation angle.
        for ((((u1, v1), a1), m), ((u, v), a)) in self
            .u1
            .iter_mut()
            .zip(self.v1.iter_mut())
            .zip(self.a1.iter_mut())
            .zip(&self.has_inertia)
            .zip(u.iter().zip(v).zip(a))
        {
            let d = *u1;
            *v1 = c2 * d - v;
            *a1 = m * (c4h2 * (d - h * v) - a);
            *u1 = u + d;
        }
        if nonlinear {
            // The end state's torques: the scheme used G for the couplings; the next step starts from the truth.
            self.nl.trial(t1, h, base, u, v, &self.u1, &self.v1);
            self.nl.correct_accelerations(base, &self.u1, &self.v1, &self.structure.inertia, &mut self.a1);
        }
        for (_, dof, ratio, law) in self.drives {
            let (w, acc) = law.speed_at(t1);
            self.v1[*dof] = w / ratio;
            self.a1[*dof] = acc / ratio;
        }
        Ok(solves)
    }
}
