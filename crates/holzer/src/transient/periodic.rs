//! A start from the periodic steady state: the run begins on the vibration it would settle to at its
//! initial speed, so a study of steady running needs no settling time.
//!
//! At the reference speed Omega of the rigid start, every excitation order q (the engine's at its crank
//! speed, the `[[excitation]]` sources) is solved in the frequency domain on the **time-domain model**:
//! D(w) X = T with w = q Omega and D = K + i w C - w^2 J, where C holds the same viscous damping the run
//! integrates (loss factors as c = eta k / w_ref), couplings enter with their linearisation, ideal drives
//! hold their DOFs (X = 0 there) and a PI controller adds ki + i w kp. The static twist under the mean
//! torques (engine mean, loads at the start speed) is added where the system is held (by the ground, a drive
//! or a controller's integral action); a system free to turn has no static twist (its mean torque
//! accelerates it, a note says so). The deviations at t = 0 are Re X (angles) and Re(i w X) (speeds).
//!
//! Exact for linear models with damping (the run then stays periodic to the integrator's error); for
//! nonlinear couplings it is the linearised steady state, a close start. Cost: one dense complex LU per
//! order, O(orders N^3): meant for the small and medium models that time-domain studies use.

use faer::linalg::solvers::Solve;
use faer::{c64, Mat};

use super::kernel::{Element, GROUND};
use super::nonlinear::Controller;
use super::{SimulationSpec, TorqueLaw};
use crate::error::Error;
use crate::forced::{Excitation, TorqueSources};
use crate::model::Model;
use crate::system::System;

/// The deviations (DOF angles, rad, and speeds, rad/s, reference frame) of the periodic steady state at
/// t = 0 for a rigid rotation at `omega` (rad/s of the reference), and a note on what was included.
///
/// `elements` are the run's linear elements aligned with `system.springs` (couplings zeroed there: their
/// linearisation is taken from `system.springs`); `w_ref` the loss-factor reference.
#[allow(clippy::too_many_arguments)]
pub(crate) fn deviations(
    model: &Model,
    system: &System,
    spec: &SimulationSpec,
    elements: &[Element],
    w_ref: Option<f64>,
    fixed: &[bool],
    controllers: &[Controller],
    omega: f64,
) -> Result<(Vec<f64>, Vec<f64>, String), Error> {
    if !(omega > 0.0) {
        return Err(Error::Input(
            "start = \"periodic\" needs a positive initial speed (initial_speed, rad/s of the reference)".into(),
        ));
    }
    let n = system.dofs();
    // (a, b, k, c) of every element in the reference frame, couplings linearised.
    let mut springs: Vec<(usize, usize, f64, f64)> = Vec::with_capacity(elements.len());
    for (e, s) in elements.iter().zip(&system.springs) {
        if s.coupling.is_some() {
            let c = s.damping + w_ref.map_or(0.0, |w| s.loss_factor * s.stiffness / w);
            springs.push((e.a, e.b, s.stiffness, c));
        } else {
            springs.push((e.a, e.b, e.k, e.c));
        }
    }
    let build = |w: f64| {
        let mut d = Mat::<c64>::zeros(n, n);
        for i in 0..n {
            d[(i, i)] = c64::new(-w * w * system.inertia[i], w * system.damping[i]);
        }
        for &(a, b, k, c) in &springs {
            let z = c64::new(k, w * c);
            for (x, y) in [(a, b), (b, a)] {
                if x != GROUND {
                    d[(x, x)] += z;
                    if y != GROUND {
                        d[(x, y)] -= z;
                    }
                }
            }
        }
        for c in controllers {
            d[(c.dof, c.dof)] += c64::new(c.ki * c.n * c.n, w * c.kp * c.n * c.n);
        }
        for i in (0..n).filter(|&i| fixed[i]) {
            for j in 0..n {
                d[(i, j)] = c64::new(0.0, 0.0);
                d[(j, i)] = c64::new(0.0, 0.0);
            }
            d[(i, i)] = c64::new(1.0, 0.0);
        }
        d
    };
    let solve = |w: f64, t: &[c64]| -> Result<Vec<c64>, Error> {
        let rhs = Mat::from_fn(n, 1, |i, _| if fixed[i] { c64::new(0.0, 0.0) } else { t[i] });
        let x = build(w).partial_piv_lu().solve(&rhs);
        let x: Vec<c64> = (0..n).map(|i| x[(i, 0)]).collect();
        if x.iter().any(|z| !(z.re.is_finite() && z.im.is_finite())) {
            return Err(Error::Analysis(format!(
                "periodic start: the steady state at {w:.6} rad/s is singular (undamped resonance at the start speed?)"
            )));
        }
        Ok(x)
    };

    let mut u = vec![0.0; n];
    let mut v = vec![0.0; n];
    let mut mean = vec![0.0; n];
    let mut orders = 0;
    let mut add = |w: f64, x: &[c64]| {
        for i in 0..n {
            u[i] += x[i].re;
            v[i] -= w * x[i].im;
        }
    };
    if spec.excitations {
        for load in TorqueSources(&model.excitations).loads(system, omega)? {
            let w = load.order * omega;
            add(w, &solve(w, &load.torque)?);
            orders += 1;
        }
    }
    if let (Some(opts), Some(engine)) = (&spec.engine, &model.engine) {
        let crank = &system.nodes[engine.cylinder_nodes()[0]];
        let eo = engine.analyzer().orders(omega * crank.ratio.abs(), opts)?;
        for (k, &q) in eo.orders.iter().enumerate() {
            let mut t = vec![c64::new(0.0, 0.0); n];
            for (j, cyl) in eo.cylinders.iter().enumerate() {
                let node = &system.nodes[cyl.node];
                t[node.dof] += eo.amplitude(j, k) * node.ratio;
            }
            let w = q * crank.ratio.abs() * omega;
            add(w, &solve(w, &t)?);
            orders += 1;
        }
        for cyl in &eo.cylinders {
            let node = &system.nodes[cyl.node];
            mean[node.dof] += node.ratio * cyl.torque.mean;
        }
    }
    for l in &spec.torques {
        let Some(i) = system.node_index(&l.node) else { continue };
        let node = &system.nodes[i];
        let speed = node.ratio * omega;
        let t = match &l.law {
            TorqueLaw::Constant { torque } => *torque,
            TorqueLaw::Quadratic { coefficient } => -coefficient * speed * speed.abs(),
            TorqueLaw::SpeedTable { speeds, torques } => interpolate(speeds, torques, speed),
            TorqueLaw::TimeSeries { times, torques } => interpolate(times, torques, 0.0),
        };
        mean[node.dof] += node.ratio * t;
    }

    // Static twist where every part is held: a component with a drive, a ground spring or an integral
    // controller. Otherwise the mean torques accelerate the system and there is no static part.
    let held = (0..system.topology.grounded.len()).all(|c| {
        system.topology.grounded[c]
            || (0..n).any(|d| {
                system.topology.component[d] == c && (fixed[d] || controllers.iter().any(|k| k.dof == d && k.ki > 0.0))
            })
    });
    let has_mean = mean.iter().any(|&m| m != 0.0);
    let mut note = format!("started on the periodic steady state at {omega:.6} rad/s ({orders} orders");
    if has_mean && held {
        let t: Vec<c64> = mean.iter().map(|&m| c64::new(m, 0.0)).collect();
        add(0.0, &solve(0.0, &t)?);
        note.push_str(", static twist under the mean torques");
    } else if has_mean {
        note.push_str("; no static twist: nothing holds the system against its mean torques");
    }
    note.push(')');
    Ok((u, v, note))
}

fn interpolate(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    let k = xs.partition_point(|&s| s <= x);
    if k == 0 {
        ys[0]
    } else if k == xs.len() {
        ys[k - 1]
    } else {
        ys[k - 1] + (x - xs[k - 1]) / (xs[k] - xs[k - 1]) * (ys[k] - ys[k - 1])
    }
}
