//! The time domain of a driveline whose crankshaft is a 3D frame (`[crankshaft]`): the frame and the
//! driveline integrated together, the cylinders' forces on the pins evaluated at each pin's own angle and
//! speed, one node driven at a prescribed speed (a dynamometer holding or ramping the speed).
//!
//! The frame's equations are written in the crank's rotating frame and linear: its DOFs hold the rigid
//! rotation (the twist DOFs the angles, the pins' lateral DOFs R times them), which the stiffness does not
//! see (K r = 0) and the mass turns into the tangential inertia of the angular acceleration. Centrifugal
//! stiffening, Coriolis and gyroscopic terms are left out (as in the frequency domain). Hysteresis (the
//! crank's and the springs' loss factors) becomes viscous damping eta k / w_ref with w_ref the lowest
//! mode in which that part (the crank's beams, each spring) holds 10 % of the strain energy (as
//! `[simulation] hysteresis = "per_element"` does for the chain).
//!
//! Integrator: Newmark's average acceleration (unconditionally stable, no numerical damping, energy exact
//! for the linear undamped system), the effective matrix factored once; the pin forces at the step's end
//! from the predicted angles and speeds. Cost per step: two sparse products and one dense triangular
//! solve pair of the model's size (about 170 DOFs for the example).

use faer::linalg::solvers::Solve;
use faer::Mat;

use super::{Trace, Traces};
use crate::error::Error;
use crate::frame::{DofSpring, Frame, Sparse};
use crate::modal::coupled;
use crate::model::crankshaft::{AXIAL, TWIST};
use crate::model::engine::ExcitationOptions;
use crate::system::System;

/// A run: its length, step, the driven node and its speed law.
#[derive(Clone, Debug, PartialEq)]
pub struct CrankRun {
    /// Duration, s.
    pub duration: f64,
    /// Time step, s.
    pub step: f64,
    /// The node held at the prescribed speed (a driveline node or a crank point).
    pub drive: String,
    /// Its speed at t = 0 and at the end, rad/s (a linear ramp; equal for a constant speed).
    pub speed: (f64, f64),
    /// Record every this many steps.
    pub record_every: usize,
    /// Whether the engine's cylinder forces act (off: a free or driven run of the structure alone).
    pub engine: bool,
    /// An initial velocity added to one frame DOF (a hammer blow: free-vibration checks), m/s or rad/s.
    pub kick: Option<(usize, f64)>,
    /// Misfiring or cut-out cylinder.
    pub options: ExcitationOptions,
}

impl CrankRun {
    /// The run a `[simulation]` spec describes, if the 3D time domain can do it: one ideal drive with a
    /// constant speed or an unbounded ramp, a fixed step, the rigid start at the drive's speed, the engine
    /// on or off; anything else is refused with what to change. The recorded set is fixed (see
    /// [`crank_run`]); `notes` says what of the spec was not used.
    ///
    /// # Errors
    /// [`Error::Input`] naming the part of the spec the 3D time domain does not do (yet).
    pub fn from_spec(
        spec: &crate::model::simulation::SimulationSpec,
        notes: &mut Vec<String>,
    ) -> Result<CrankRun, Error> {
        use crate::model::simulation::SpeedLaw;
        let refuse = |what: &str| {
            Err(Error::Input(format!(
                "the 3D time domain of a [crankshaft] does not do {what} yet; run the equivalent chain with --torsional"
            )))
        };
        let [drive] = spec.drives.as_slice() else {
            return refuse("a run without exactly one [[simulation.drive]]");
        };
        if drive.control.is_some() {
            return refuse("a PI-controlled drive");
        }
        if spec.adaptive.is_some() {
            return refuse("adaptive steps");
        }
        if !spec.torques.is_empty() {
            return refuse("[[simulation.load]] torques");
        }
        if spec.initial.speed != 0.0 || !spec.initial.nodes.is_empty() || spec.periodic_start {
            return refuse("initial states other than the rigid start at the drive's speed");
        }
        if !spec.compare.is_empty() {
            return refuse("compare");
        }
        let speed = match drive.law {
            SpeedLaw::Constant { speed } => (speed, speed),
            SpeedLaw::Ramp { start_speed, rate, end_speed } => {
                let end = start_speed + rate * spec.duration;
                if end_speed.is_some_and(|e| (e - start_speed) / rate < spec.duration) {
                    return refuse("a ramp that reaches its end_speed before the end");
                }
                (start_speed, end)
            }
        };
        if !spec.record.is_empty() {
            notes.push("the 3D run records its fixed set (speed, twist and axial motion of the crank's ends, the drive's speed); `record` is not used".into());
        }
        Ok(CrankRun {
            duration: spec.duration,
            step: spec.step,
            drive: drive.node.clone(),
            speed,
            record_every: spec.record_every,
            engine: spec.engine.is_some(),
            kick: None,
            options: spec.engine.unwrap_or_default(),
        })
    }
}

/// Lowest elastic mode in which `share` (of the strain energy) is at least 10 %: the mode a loss factor
/// there damps most, whose frequency makes its equivalent viscous damping right (the chain's
/// `hysteresis = "per_element"` rule).
fn reference_frequency(modes: &crate::modal::Modes, share: impl Fn(&crate::modal::Mode) -> f64) -> Option<f64> {
    modes.modes.iter().find(|m| !m.rigid_body && share(m) >= 0.1).map(|m| 2.0 * std::f64::consts::PI * m.frequency_hz)
}

/// The frame's dashpots plus the loss factors as viscous damping: the crank's eta K_beams / w_crank and
/// each driveline spring's eta k / w_spring, each w the lowest mode in which that part holds 10 % of the
/// strain energy; with the reference frequencies used, for the notes.
fn viscous_damping(system: &System, c: &coupled::Coupled) -> Result<(Mat<f64>, Vec<(String, f64)>), Error> {
    let crank = system.crankshaft.as_ref().expect("built");
    let mut damp = c.frame.damping_matrix();
    let mut used = Vec::new();
    if crank.loss_factor == 0.0 && c.spring_loss.iter().all(|&l| l == 0.0) {
        return Ok((damp, used));
    }
    let modes = coupled::modes(system, &crate::modal::ModalOptions::default().modes(60))?;
    let segments: Vec<usize> =
        crank.segment_names().iter().filter_map(|n| modes.shafts.iter().position(|s| s == n)).collect();
    let mut add = |d: &Mat<f64>, f: f64| {
        for i in 0..d.nrows() {
            for j in 0..d.ncols() {
                damp[(i, j)] += f * d[(i, j)];
            }
        }
    };
    if crank.loss_factor > 0.0 {
        if let Some(w) = reference_frequency(&modes, |m| segments.iter().map(|&i| m.strain_energy[i]).sum()) {
            let mut beams = c.frame.clone();
            beams.springs.clear();
            add(&beams.stiffness_matrix(), crank.loss_factor / w);
            used.push((crank.name.clone(), w));
        }
    }
    for ((fs, &loss), element) in c.frame.springs.iter().zip(&c.spring_loss).zip(&c.spring_element) {
        let (Some(e), true) = (element, loss > 0.0) else { continue };
        if let Some(w) = reference_frequency(&modes, |m| m.strain_energy[*e]) {
            let mut one = Frame { positions: c.frame.positions.clone(), extra: c.frame.extra, ..Default::default() };
            one.springs.push(DofSpring { stiffness: fs.stiffness, damping: 0.0, ..*fs });
            add(&one.stiffness_matrix(), loss / w);
            if !used.iter().any(|(n, _)| n == &system.shaft_names[*e]) {
                used.push((system.shaft_names[*e].clone(), w));
            }
        }
    }
    Ok((damp, used))
}

/// The run (see the module documentation). Records `speed@` and `axial@` of the crank's front and rear
/// nodes, `twist@<front>-<rear>`, `speed@<drive>` and `energy@model` (J: kinetic plus strain energy).
///
/// # Errors
/// [`Error::Input`] for a bad step, duration or drive node; as [`coupled::build`].
pub fn crank_run(system: &System, run: &CrankRun) -> Result<Traces, Error> {
    if !(run.step > 0.0 && run.duration > run.step && run.duration / run.step <= 1e8) || run.record_every == 0 {
        return Err(Error::Input(format!(
            "a run needs 0 < step < duration with at most 1e8 steps and record_every >= 1, got step {} s, duration {} s",
            run.step, run.duration
        )));
    }
    let c = coupled::build(system)?;
    let crank = system.crankshaft.as_ref().expect("built");
    let n = c.frame.dofs();
    let k = c.frame.stiffness_matrix();
    let m = c.frame.mass_matrix();
    let (damp, w_refs) = viscous_damping(system, &c)?;
    let node =
        system.node_index(&run.drive).ok_or_else(|| Error::Input(format!("drive: unknown node '{}'", run.drive)))?;
    let drive = match c.crank_node[node] {
        Some(f) if c.frame.positions[f][1] == 0.0 && c.frame.positions[f][2] == 0.0 => Frame::dof(f, TWIST),
        Some(_) => {
            return Err(Error::Input(format!(
                "drive: '{}' is a crank pin; drive a journal, an end or the driveline",
                run.drive
            )))
        }
        None => c.map[system.nodes[node].dof].expect("a driveline DOF is mapped"),
    };
    let free: Vec<usize> = (0..n).filter(|&i| i != drive).collect();
    let (beta, gamma, dt) = (0.25, 0.5, run.step);
    let s_ff = Mat::from_fn(free.len(), free.len(), |i, j| {
        let (a, b) = (free[i], free[j]);
        m[(a, b)] + gamma * dt * damp[(a, b)] + beta * dt * dt * k[(a, b)]
    });
    let s_lu =
        s_ff.llt(faer::Side::Lower).map_err(|_| Error::Analysis("the time-domain operator is singular".into()))?;
    let (ks, cs) = (Sparse::of(&k), Sparse::of(&damp));
    let (w0, w1) = run.speed;
    let alpha = (w1 - w0) / run.duration;
    // The rigid rotation (every DOF turns with the reference, the pins' lateral DOFs R times it).
    let mut rigid = c.crank.rigid_rotation();
    rigid.resize(n, 1.0);
    let mut x = vec![0.0; n];
    let mut v: Vec<f64> = rigid.iter().map(|r| r * w0).collect();
    if let Some((d, dv)) = run.kick {
        if d >= n || d == drive {
            return Err(Error::Input(format!("kick: DOF {d} is not a free DOF of the {n}-DOF model")));
        }
        v[d] += dv;
    }
    if system.modal_damping > 0.0 {
        return Err(Error::Input(
            "[damping] modal_ratio has no counterpart in the 3D time domain: give loss factors or dashpots".into(),
        ));
    }
    let mut f = vec![0.0; n];
    let loads = |x: &[f64], v: &[f64], f: &mut [f64]| {
        f.iter_mut().for_each(|z| *z = 0.0);
        if !run.engine {
            return;
        }
        let Some(e) = &system.engine else { return };
        let opts = run.options;
        for (j, &cyl_node) in e.spec().cylinders.iter().enumerate() {
            let Some(throw) =
                (0..crank.throw_count()).find(|&t| system.node_index(&crank.pin_name(t)) == Some(cyl_node))
            else {
                continue;
            };
            let pin = c.crank.pins[throw];
            let (angle, speed) = (c.crank.angle(x, pin), c.crank.angle(v, pin));
            let local = angle - e.spec().firing_angles[j];
            let force = e.local_pin_force(local, speed, e.state(j, &opts));
            let a = crank.throws[throw].angle;
            let (er, et) = ([a.cos(), a.sin()], [-a.sin(), a.cos()]);
            f[Frame::dof(pin, 1)] += force[0] * er[0] + force[1] * et[0];
            f[Frame::dof(pin, 2)] += force[0] * er[1] + force[1] * et[1];
        }
    };
    // Initial acceleration from M a = F - C v - K x on the free DOFs, the drive's given.
    let mut a = vec![0.0; n];
    a[drive] = alpha;
    {
        loads(&x, &v, &mut f);
        let (mut kx, mut cv) = (vec![0.0; n], vec![0.0; n]);
        ks.times_into(&x, &mut kx);
        cs.times_into(&v, &mut cv);
        let m_ff = Mat::from_fn(free.len(), free.len(), |i, j| m[(free[i], free[j])]);
        let rhs = Mat::from_fn(free.len(), 1, |i, _| {
            let r = free[i];
            f[r] - cv[r] - kx[r] - m[(r, drive)] * alpha
        });
        let a0 =
            m_ff.llt(faer::Side::Lower).map_err(|_| Error::Analysis("the mass matrix is singular".into()))?.solve(&rhs);
        for (i, &r) in free.iter().enumerate() {
            a[r] = a0[(i, 0)];
        }
    }
    let steps = (run.duration / dt).round() as usize;
    let (front, rear) = (c.crank.front, c.crank.rear);
    let names =
        |f: usize| system.nodes[c.crank_node.iter().position(|&x| x == Some(f)).expect("a crank point")].name.clone();
    let (fname, rname) = (names(front), names(rear));
    let mut time = Vec::new();
    let mut rec: Vec<Vec<f64>> = vec![Vec::new(); 7];
    let ms = Sparse::of(&m);
    let (mut mv, mut kxr) = (vec![0.0; n], vec![0.0; n]);
    let mut record = |t: f64, x: &[f64], v: &[f64], time: &mut Vec<f64>| {
        time.push(t);
        ms.times_into(v, &mut mv);
        ks.times_into(x, &mut kxr);
        let energy = 0.5 * v.iter().zip(&mv).map(|(a, b)| a * b).sum::<f64>()
            + 0.5 * x.iter().zip(&kxr).map(|(a, b)| a * b).sum::<f64>();
        let vals = [
            v[Frame::dof(front, TWIST)],
            v[Frame::dof(rear, TWIST)],
            x[Frame::dof(front, TWIST)] - x[Frame::dof(rear, TWIST)],
            x[Frame::dof(front, AXIAL)],
            x[Frame::dof(rear, AXIAL)],
            v[drive],
            energy,
        ];
        for (r, val) in rec.iter_mut().zip(vals) {
            r.push(val);
        }
    };
    record(0.0, &x, &v, &mut time);
    let (mut xt, mut vt, mut kx, mut cv) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut rhs = Mat::<f64>::zeros(free.len(), 1);
    for step in 1..=steps {
        let t = step as f64 * dt;
        for i in 0..n {
            xt[i] = x[i] + dt * v[i] + (0.5 - beta) * dt * dt * a[i];
            vt[i] = v[i] + (1.0 - gamma) * dt * a[i];
        }
        // The drive's state at t is prescribed; Newmark integrates its constant acceleration exactly.
        let a_drive = alpha;
        // Loads at the predicted end of step (angles and speeds with the last acceleration).
        let xp: Vec<f64> = (0..n).map(|i| xt[i] + beta * dt * dt * a[i]).collect();
        let vp: Vec<f64> = (0..n).map(|i| vt[i] + gamma * dt * a[i]).collect();
        loads(&xp, &vp, &mut f);
        ks.times_into(&xt, &mut kx);
        cs.times_into(&vt, &mut cv);
        for (i, &r) in free.iter().enumerate() {
            let coupling = m[(r, drive)] + gamma * dt * damp[(r, drive)] + beta * dt * dt * k[(r, drive)];
            rhs[(i, 0)] = f[r] - cv[r] - kx[r] - coupling * a_drive;
        }
        let af = s_lu.solve(&rhs);
        for (i, &r) in free.iter().enumerate() {
            a[r] = af[(i, 0)];
        }
        a[drive] = a_drive;
        for i in 0..n {
            x[i] = xt[i] + beta * dt * dt * a[i];
            v[i] = vt[i] + gamma * dt * a[i];
        }
        if step % run.record_every == 0 {
            record(t, &x, &v, &mut time);
        }
    }
    if let Some(bad) = rec.iter().flatten().find(|v| !v.is_finite()) {
        return Err(Error::Analysis(format!("the 3D run diverged ({bad}): check the step and the model")));
    }
    let mut series = Vec::new();
    let labels = [
        ("speed", fname.clone(), "rad/s"),
        ("speed", rname.clone(), "rad/s"),
        ("twist", format!("{fname}-{rname}"), "rad"),
        ("axial", fname.clone(), "m"),
        ("axial", rname.clone(), "m"),
        ("speed", run.drive.clone(), "rad/s"),
        ("energy", "model".to_string(), "J"),
    ];
    for ((quantity, at, unit), values) in labels.into_iter().zip(rec) {
        if !series.iter().any(|s: &Trace| s.quantity == quantity && s.at == at) {
            series.push(Trace { quantity, at, unit, values });
        }
    }
    Ok(Traces {
        reference: system.nodes[system.reference].name.clone(),
        time,
        series,
        steps,
        rejected_steps: 0,
        max_iterations: 1,
        step_range: (dt, dt),
        hysteresis_frequency: None,
        notes: vec![format!(
            "3D frame of '{}' with the driveline, Newmark average acceleration, step {dt} s{}",
            crank.name,
            if w_refs.is_empty() {
                String::new()
            } else {
                let list: Vec<String> =
                    w_refs.iter().map(|(n, w)| format!("{n} {:.4} Hz", w / (2.0 * std::f64::consts::PI))).collect();
                format!("; loss factors as viscous damping c = eta k / w_ref, w_ref: {}", list.join(", "))
            }
        )],
        hysteresis_frequencies: w_refs,
    })
}
