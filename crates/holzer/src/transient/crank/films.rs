//! Hydrodynamic main bearings in the 3D run: each `[[main_bearing]]`'s oil film acts on its journal as a
//! nonlinear force of the journal's displacement and velocity, in place of the linear support.
//!
//! In the rotating crank frame the bearing shell turns at -w about the journal, so the mean surface speed
//! is -w/2 and the squeeze velocity of Booker's form is nu = d eps/dt + (w/2) z x eps (eps = u / C, u the
//! journal's lateral displacement); an isotropic film's force turns with the frame, so
//! F = -(mu R L^3 / C^2) |nu| K(eps, nu_hat) holds there as in the block frame, K the short bearing's
//! closed form or the FD table's (`bearings::short`, `bearings::table`).
//!
//! The film is stiff (its squeeze damping grows as (1 - eps)^-2.5), so it is implicit: Newmark's step is
//! condensed to the journals' lateral accelerations a_J = a0_J + G phi(a_J), with G = P^T S^-1 P (the
//! effective matrix's flexibility at the journals, once) and phi the film forces at the state a_J gives;
//! Newton on these 2 x bearings unknowns with each film's 2 x 4 derivative by differences.

use std::sync::Arc;

use faer::linalg::solvers::Solve;
use faer::Mat;

use super::operators::Operators;
use crate::bearings::table::ImpedanceTable;
use crate::error::Error;
use crate::frame::Frame;
use crate::modal::coupled::Coupled;
use crate::model::bearing::{BearingModel, MainBearing};
use crate::model::crankshaft::TWIST;

/// Largest eccentricity the film force is evaluated at (the film is then 0.5 % of the clearance); a
/// journal driven beyond it meets the force there (reported through the eccentricity output).
pub const MAX_ECCENTRICITY: f64 = 0.995;

/// One film.
#[derive(Clone)]
pub(super) struct Film {
    /// The main journal it carries, from 0.
    pub journal: usize,
    /// q indices of the journal's y, z and twist.
    pub dofs: [usize; 3],
    clearance: f64,
    /// mu R L^3 / C^2, N s.
    scale: f64,
    table: Option<Arc<ImpedanceTable>>,
}

impl Film {
    /// The film's force on the journal, N (crank frame), at displacement `u` (m), velocity `du` (m/s) and
    /// journal speed `w` (rad/s).
    pub fn force(&self, u: [f64; 2], du: [f64; 2], w: f64) -> [f64; 2] {
        let c = self.clearance;
        let mut eps = [u[0] / c, u[1] / c];
        let size = eps[0].hypot(eps[1]);
        let nu = [du[0] / c - 0.5 * w * eps[1], du[1] / c + 0.5 * w * eps[0]];
        let speed = nu[0].hypot(nu[1]);
        if speed == 0.0 {
            return [0.0, 0.0];
        }
        if size > MAX_ECCENTRICITY {
            eps = [eps[0] * MAX_ECCENTRICITY / size, eps[1] * MAX_ECCENTRICITY / size];
        }
        let psi = nu[1].atan2(nu[0]);
        let k = match &self.table {
            Some(t) => t.k_vector(eps[0], eps[1], psi),
            None => crate::bearings::short::k_vector(eps[0], eps[1], psi),
        };
        [-self.scale * speed * k[0], -self.scale * speed * k[1]]
    }

    /// The journal's relative eccentricity e / C at displacement `u`.
    pub fn eccentricity(&self, u: [f64; 2]) -> f64 {
        u[0].hypot(u[1]) / self.clearance
    }
}

/// The films of the model's main bearings on the crank's journals, with what the implicit step needs.
pub(super) struct Films {
    pub films: Vec<Film>,
    /// Positions of the journals' y, z among the free DOFs, per film.
    at_free: Vec<[usize; 2]>,
    /// S^-1 P (free DOFs x 2 films) and G = P^T S^-1 P.
    h: Mat<f64>,
    g: Mat<f64>,
    /// Newmark's beta dt^2 and gamma dt.
    bx: f64,
    gv: f64,
    /// The largest relative eccentricity each film has reached.
    pub reached: std::cell::RefCell<Vec<f64>>,
}

/// The main bearings `bearings` as films on the frame's journals (`c`), in the run's coordinates (`ops`).
/// Tables for the table model are built once per L/D.
///
/// # Errors
/// [`Error::Input`] for no `[[main_bearing]]`, the mobility model (its superposed fits have no force for
/// an arbitrary motion here), or a table file that does not load.
pub(super) fn films(bearings: &[MainBearing], c: &Coupled, ops: &Operators) -> Result<Vec<Film>, Error> {
    if bearings.is_empty() {
        return Err(Error::Input(
            "main_bearings = \"film\" needs [[main_bearing]] entries (their journal, size, clearance, oil)".into(),
        ));
    }
    let mut notes = Vec::new();
    let tables = crate::bearings::tables(bearings, &mut notes)?;
    let mut out = Vec::with_capacity(bearings.len());
    for (b, table) in bearings.iter().zip(tables) {
        if b.model == BearingModel::Mobility {
            return Err(Error::Input(format!(
                "main_bearing '{}': the 3D run's film takes model = \"short\" or \"table\" (the mobility fits \
                 superpose rotation and squeeze for a quasi-static balance only)",
                b.name
            )));
        }
        let j = *c.crank.journals.get(b.journal).ok_or_else(|| {
            Error::Input(format!("main_bearing '{}': the crank has no journal {}", b.name, b.journal + 1))
        })?;
        out.push(Film {
            journal: b.journal,
            dofs: [ops.of(Frame::dof(j, 1)), ops.of(Frame::dof(j, 2)), ops.of(Frame::dof(j, TWIST))],
            clearance: b.clearance,
            scale: b.film_scale(),
            table,
        });
    }
    Ok(out)
}

impl Films {
    /// The condensation of the effective matrix `s` (factored, over `free`) to the journals.
    pub fn new(
        films: Vec<Film>,
        s: &faer::linalg::solvers::Llt<f64>,
        free: &[usize],
        (beta, gamma, dt): (f64, f64, f64),
    ) -> Films {
        let pos = |q: usize| free.iter().position(|&f| f == q).expect("a journal is a free DOF");
        let at_free: Vec<[usize; 2]> = films.iter().map(|f| [pos(f.dofs[0]), pos(f.dofs[1])]).collect();
        let m = 2 * films.len();
        let mut p = Mat::<f64>::zeros(free.len(), m);
        for (k, a) in at_free.iter().enumerate() {
            p[(a[0], 2 * k)] = 1.0;
            p[(a[1], 2 * k + 1)] = 1.0;
        }
        let h = s.solve(&p);
        let g = Mat::from_fn(m, m, |i, j| {
            let (k, d) = (i / 2, i % 2);
            h[(at_free[k][d], j)]
        });
        let reached = std::cell::RefCell::new(vec![0.0; films.len()]);
        Films { films, at_free, h, g, bx: beta * dt * dt, gv: gamma * dt, reached }
    }

    /// Solves the step for the journals: given the linear solution `af` (free DOFs' accelerations without
    /// the films), the predictors `xt`, `vt` (which hold the journals' speeds) and the last step's
    /// accelerations `previous` (q), finds the film forces phi with a_J = af_J + G phi(a_J) and adds
    /// H phi to `af`. Returns the forces.
    ///
    /// # Errors
    /// [`Error::Analysis`] when Newton does not converge (a step too long for the film).
    pub fn solve_step(
        &self,
        af: &mut [f64],
        (xt, vt, previous): (&[f64], &[f64], &[f64]),
        free: &[usize],
    ) -> Result<Vec<f64>, Error> {
        let m = 2 * self.films.len();
        let base: Vec<f64> = (0..m).map(|i| af[self.at_free[i / 2][i % 2]]).collect();
        let state = |a: &[f64], k: usize| {
            let film = &self.films[k];
            let [y, z, t] = film.dofs;
            let u = [xt[y] + self.bx * a[2 * k], xt[z] + self.bx * a[2 * k + 1]];
            let du = [vt[y] + self.gv * a[2 * k], vt[z] + self.gv * a[2 * k + 1]];
            (u, du, vt[t])
        };
        let phi_of = |a: &[f64]| -> Vec<f64> {
            (0..self.films.len())
                .flat_map(|k| {
                    let (u, du, w) = state(a, k);
                    self.films[k].force(u, du, w)
                })
                .collect()
        };
        // Start from the last step's accelerations: the film holds the journal near where it was (the
        // linear solution without the film would throw it across the clearance).
        let mut a: Vec<f64> = (0..m).map(|i| previous[self.films[i / 2].dofs[i % 2]]).collect();
        let mut phi = vec![0.0; m];
        let scale = a.iter().chain(&base).fold(1e-30_f64, |s, v| s.max(v.abs()));
        let mut converged = false;
        for _ in 0..60 {
            phi = phi_of(&a);
            let residual: Vec<f64> =
                (0..m).map(|i| a[i] - base[i] - (0..m).map(|j| self.g[(i, j)] * phi[j]).sum::<f64>()).collect();
            if residual.iter().all(|r| r.abs() <= 1e-10 * scale) {
                converged = true;
                break;
            }
            // J = I - G dphi/da, dphi/da block diagonal per film (2 x 2), by central differences.
            let mut dphi = Mat::<f64>::zeros(m, m);
            for k in 0..self.films.len() {
                for d in 0..2 {
                    let i = 2 * k + d;
                    let h = 1e-7 * a[i].abs().max(1e-6 * scale);
                    let mut plus = a.clone();
                    plus[i] += h;
                    let mut minus = a.clone();
                    minus[i] -= h;
                    let (up, dup, w) = state(&plus, k);
                    let (um, dum, _) = state(&minus, k);
                    let (fp, fm) = (self.films[k].force(up, dup, w), self.films[k].force(um, dum, w));
                    dphi[(2 * k, i)] = (fp[0] - fm[0]) / (2.0 * h);
                    dphi[(2 * k + 1, i)] = (fp[1] - fm[1]) / (2.0 * h);
                }
            }
            let jac = Mat::from_fn(m, m, |i, j| {
                (if i == j { 1.0 } else { 0.0 }) - (0..m).map(|l| self.g[(i, l)] * dphi[(l, j)]).sum::<f64>()
            });
            let rhs = Mat::from_fn(m, 1, |i, _| -residual[i]);
            let step = jac.partial_piv_lu().solve(&rhs);
            if (0..m).any(|i| !step[(i, 0)].is_finite()) {
                break;
            }
            // Damped: no journal moves more than a tenth of its clearance per iteration (the film's force
            // changes by orders of magnitude across the clearance).
            let mut shrink = 1.0_f64;
            for k in 0..self.films.len() {
                let move_ = self.bx * step[(2 * k, 0)].hypot(step[(2 * k + 1, 0)]);
                let limit = 0.1 * self.films[k].clearance;
                if move_ > limit {
                    shrink = shrink.min(limit / move_);
                }
            }
            for i in 0..m {
                a[i] += shrink * step[(i, 0)];
            }
        }
        if !converged {
            let worst = (0..self.films.len())
                .map(|k| (self.films[k].journal + 1, self.films[k].eccentricity(state(&a, k).0)))
                .fold((0, 0.0_f64), |b, x| if x.1 > b.1 { x } else { b });
            return Err(Error::Analysis(format!(
                "the main bearings' films did not converge in a step (journal {} at e/C = {:.3}): the film may not \
                 carry the load there (oil too thin, clearance too large for the load), or shorten the step",
                worst.0, worst.1
            )));
        }
        let mut reached = self.reached.borrow_mut();
        for (k, slot) in reached.iter_mut().enumerate() {
            *slot = slot.max(self.films[k].eccentricity(state(&a, k).0));
        }
        for (r, _) in free.iter().enumerate() {
            af[r] += (0..m).map(|j| self.h[(r, j)] * phi[j]).sum::<f64>();
        }
        Ok(phi)
    }
}
