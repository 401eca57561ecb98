//! A start from the periodic steady state: the run begins on the vibration it would settle to at its
//! initial speed, so a study of steady running needs no settling time.
//!
//! At the reference speed Omega of the rigid start, the time-domain model is linearised about the rigid
//! rotation and solved in the frequency domain: D(w) X = T with D = K + i w C - w^2 J, where C holds the
//! same viscous damping the run integrates (loss factors as c = eta k / w_ref), plus the loads' -dT/domega
//! at the start speed; couplings enter with their linearisation, ideal drives hold their DOFs (X = 0
//! there) and a PI controller adds ki + i w kp. First the static twist X0 under the mean torques (engine
//! mean, loads at the start speed, absolute dampers' -c Omega) where the system is held (by the ground, a
//! drive or a controller's integral action; a system free to turn has no static twist, a note says so).
//! Then every excitation order q (the engine's at its crank speed, the `[[excitation]]` sources), with the
//! phase factor e^{i q theta0} of its node's static offset theta0 (the run evaluates them at the actual
//! angle). The deviations at t = 0 are Re X (angles) and Re(i w X) (speeds); a controller's integral
//! starts at the value that holds the static offset.
//!
//! Exact for linear models with damping (the run then stays periodic to the integrator's error); for
//! nonlinear couplings it is the linearised steady state, a close start. Cost: one dense complex LU per
//! order, O(orders N^3): meant for the small and medium models that time-domain studies use.

use faer::linalg::solvers::Solve;
use faer::{c64, Mat};

use crate::tree::GROUND;

use super::kernel::Element;
use super::nonlinear::Controller;
use super::{SimulationSpec, TorqueLaw};
use crate::error::Error;
use crate::forced::{Excitation, TorqueSources};
use crate::model::CouplingLaw;
use crate::system::System;

/// Checks that `spec` can start periodic: no initial values per node (the start sets them all) and a
/// positive initial speed. O(1).
///
/// # Errors
/// [`Error::Input`] saying which.
pub(crate) fn check_start(spec: &SimulationSpec) -> Result<(), Error> {
    if !spec.initial.nodes.is_empty() {
        return Err(Error::Input(
            "a periodic start sets every node's angle and speed: it cannot be combined with initial values per node"
                .into(),
        ));
    }
    if !(spec.initial.speed > 0.0) {
        return Err(Error::Input(
            "start = \"periodic\" needs a positive initial speed (initial_speed, rad/s of the reference)".into(),
        ));
    }
    Ok(())
}

/// The deviations (DOF angles, rad, and speeds, rad/s, reference frame) of the periodic steady state at
/// t = 0 for a rigid rotation at `omega` (rad/s of the reference), and a note on what was included.
///
/// `elements` are the run's linear elements aligned with `system.springs` (couplings zeroed there: their
/// linearisation is taken from `system.springs`); `w_ref` the loss-factor reference per element of
/// `system.shaft_names`. `omega` must be > 0 ([`check_start`] checks the spec's).
#[allow(clippy::too_many_arguments)]
pub(crate) fn deviations(
    system: &System,
    spec: &SimulationSpec,
    elements: &[Element],
    w_ref: &[Option<f64>],
    fixed: &[bool],
    controllers: &[Controller],
    omega: f64,
) -> Result<(Vec<f64>, Vec<f64>, String), Error> {
    let n = system.dofs();
    // (a, b, k, c) of every element in the reference frame, couplings linearised.
    let mut springs: Vec<(usize, usize, f64, f64)> = Vec::with_capacity(elements.len());
    for (e, s) in elements.iter().zip(&system.springs) {
        if let Some(crate::system::SpringLaw::Centrifugal { kappa }) = s.law {
            // A pendulum's spring at the start speed (own frame kappa (r omega)^2, times r^2).
            let w = s.ratio * omega;
            springs.push((e.a, e.b, kappa * w * w * s.ratio * s.ratio, s.damping));
        } else if s.coupling.is_some() {
            let c = s.damping + w_ref[s.element].map_or(0.0, |w| s.loss_factor * s.stiffness / w);
            springs.push((e.a, e.b, s.stiffness, c));
        } else {
            springs.push((e.a, e.b, e.k, e.c));
        }
    }
    // Loads that depend on speed act, about the start speed, as absolute damping -dT/domega (own frame;
    // n^2 in the reference frame).
    let mut load_damping = vec![0.0; n];
    for l in &spec.torques {
        let Some(i) = system.node_index(&l.node) else { continue };
        let node = &system.nodes[i];
        let speed = node.ratio * omega;
        let slope = match &l.law {
            TorqueLaw::Quadratic { coefficient } => -2.0 * coefficient * speed.abs(),
            TorqueLaw::SpeedTable { speeds, torques } => {
                let dw = 1e-6 * (1.0 + speed.abs());
                (interpolate(speeds, torques, speed + dw) - interpolate(speeds, torques, speed - dw)) / (2.0 * dw)
            }
            _ => 0.0,
        };
        load_damping[node.dof] -= slope * node.ratio * node.ratio;
    }
    let build = |w: f64| {
        let mut d = Mat::<c64>::zeros(n, n);
        for i in 0..n {
            d[(i, i)] = c64::new(-w * w * system.inertia[i], w * (system.damping[i] + load_damping[i]));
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
    let mut add = |w: f64, x: &[c64]| {
        for i in 0..n {
            u[i] += x[i].re;
            v[i] -= w * x[i].im;
        }
    };

    // Mean torques: the engine's, the loads' at the start speed, the absolute dampers' (c Omega on every
    // DOF of the rigid rotation).
    let mut mean: Vec<f64> = system.damping.iter().map(|c| -c * omega).collect();
    let engine = match (&spec.engine, &system.engine) {
        (Some(opts), Some(engine)) => {
            let crank = &system.nodes[engine.cylinder_nodes()[0]];
            let eo = engine.analyzer().orders(omega * crank.ratio.abs(), opts)?;
            for cyl in &eo.cylinders {
                let node = &system.nodes[cyl.node];
                mean[node.dof] += node.ratio * cyl.torque.mean;
            }
            Some((eo, crank.ratio.abs()))
        }
        _ => None,
    };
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
    let mut note = String::new();
    let mut offset = vec![0.0; n];
    if has_mean && held {
        let t: Vec<c64> = mean.iter().map(|&m| c64::new(m, 0.0)).collect();
        let x = solve(0.0, &t)?;
        offset = x.iter().map(|z| z.re).collect();
        add(0.0, &x);
        note.push_str(", static twist under the mean torques");
    } else if has_mean {
        note.push_str("; no static twist: nothing holds the system against its mean torques");
    }

    // The orders. A torque that depends on a node's angle sees the rigid rotation plus the node's static
    // offset theta0: order q of it carries the phase factor e^{i q theta0}.
    let mut orders = 0;
    if spec.excitations {
        let loads = TorqueSources(system.sources()).loads(system, omega)?;
        for (source, mut load) in system.sources().iter().zip(loads) {
            let node = &system.nodes[source.at];
            let shift = c64::from_polar(1.0, source.order * node.ratio * offset[node.dof]);
            load.torque.iter_mut().for_each(|t| *t *= shift);
            let w = load.order * omega;
            add(w, &solve(w, &load.torque)?);
            orders += 1;
        }
    }
    if let Some((eo, crank_ratio)) = &engine {
        for (k, &q) in eo.orders.iter().enumerate() {
            let mut t = vec![c64::new(0.0, 0.0); n];
            for (j, cyl) in eo.cylinders.iter().enumerate() {
                let node = &system.nodes[cyl.node];
                let shift = c64::from_polar(1.0, q * node.ratio * offset[node.dof]);
                t[node.dof] += eo.amplitude(j, k) * shift * node.ratio;
            }
            let w = q * crank_ratio * omega;
            add(w, &solve(w, &t)?);
            orders += 1;
        }
    }
    // Couplings that the linearisation takes as engaged although they may not be at the start.
    for c in system.elements.iter().filter_map(|e| e.coupling()) {
        match c.law {
            CouplingLaw::Backlash { backlash, .. } if backlash > 0.0 => {
                note.push_str(&format!("; backlash '{}' taken in contact", c.name))
            }
            CouplingLaw::Clutch { engagement: Some((start, _)), .. } if start > 0.0 => {
                note.push_str(&format!("; clutch '{}' taken as stuck although it is open at t = 0", c.name))
            }
            CouplingLaw::Progressive(_) => {
                note.push_str(&format!("; progressive '{}' linearised at zero twist", c.name))
            }
            _ => {}
        }
    }
    let note = format!("started on the periodic steady state at {omega:.6} rad/s ({orders} orders{note})");
    Ok((u, v, note))
}

fn interpolate(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    super::forces::interpolate(xs, ys, x, &std::cell::Cell::new(0))
}
