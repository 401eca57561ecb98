//! The time domain of a driveline whose crankshaft is a 3D frame (`[crankshaft]`): the frame and the
//! driveline integrated together, the cylinders' forces on the pins evaluated at each pin's own angle and
//! speed, one node driven at a prescribed speed (a dynamometer holding or ramping the speed).
//!
//! The frame's equations are written in the crank's rotating frame and linear: its DOFs hold the rigid
//! rotation (the twist DOFs the angles, the pins' lateral DOFs R times them), which the stiffness does not
//! see (K r = 0) and the mass turns into the tangential inertia of the angular acceleration. The
//! centrifugal forces of the crank's masses and the rods' rotating masses are body forces at the drive's
//! speed; centrifugal stiffening, Coriolis and gyroscopic terms are left out (as in the frequency
//! domain). Hysteresis (the crank's and the springs' loss factors) becomes viscous damping eta k / w_ref
//! with w_ref the lowest mode in which that part (the crank's beams, each spring) holds 10 % of the strain
//! energy (as `[simulation] hysteresis = "per_element"` does for the chain).
//!
//! The crank is reduced by Craig-Bampton (`operators`) to the DOFs the run reads and loads (journals,
//! pins, ends, driveline) and a few fixed-interface modes, or kept in full.
//!
//! Integrator: Newmark's average acceleration (unconditionally stable, no numerical damping, energy exact
//! for the linear undamped system), the effective matrix factored once; the pin forces and the
//! `[[excitation]]` torques at the step's end from the predicted angles and speeds. Cost per step: two
//! products with K and C and one dense triangular solve pair of the run's size (93 DOFs for the example
//! reduced, 165 in full).

use faer::linalg::solvers::Solve;
use faer::Mat;

mod films;
mod loads;
mod operators;
mod outputs;
mod step;

pub use outputs::FRAME_QUANTITIES;

use super::{Trace, Traces};
use crate::error::Error;
use crate::frame::{DofSpring, Frame, Sparse};
use crate::modal::coupled;
use crate::model::crankshaft::TWIST;
use crate::model::engine::ExcitationOptions;
use crate::system::System;
use loads::Loads;
use operators::{viscous_damping, Operators};
use outputs::{Recorder, State};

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
    /// `Some(n)`: the crank reduced by Craig-Bampton with `n` fixed-interface modes; `None`: in full.
    pub reduction: Option<usize>,
    /// What to record (`quantity@place`); empty: the default set of [`crank_run`].
    pub record: Vec<String>,
    /// Whether the model's `[[excitation]]` torque sources act (each at its node's own angle and speed).
    pub excitations: bool,
    /// Main bearings whose oil films carry their journals instead of the linear supports (empty: the
    /// `[crankshaft]`'s linear bearings everywhere).
    pub films: Vec<crate::model::bearing::MainBearing>,
    /// Constant loads beyond the end mains (`[[overhung_load]]`, fixed in the block): each as the
    /// statically equivalent pair of forces on the end journal and its neighbour (lever rule at the
    /// frame's journal spacing), turned into the crank's frame every step.
    pub overhung: Vec<crate::model::crank_loads::OverhungLoad>,
}

impl Default for CrankRun {
    /// The template a run's fields are set on (a run needs at least its `drive`): 0.1 s at 1e-5 s, every
    /// step recorded, the engine on, the default Craig-Bampton reduction, the default record set.
    fn default() -> Self {
        CrankRun {
            duration: 0.1,
            step: 1e-5,
            drive: String::new(),
            speed: (0.0, 0.0),
            record_every: 1,
            engine: true,
            kick: None,
            options: ExcitationOptions::default(),
            reduction: Some(crate::model::simulation::DEFAULT_CRANK_MODES),
            record: Vec::new(),
            excitations: true,
            films: Vec::new(),
            overhung: Vec::new(),
        }
    }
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
        if spec.hysteresis != crate::model::simulation::Hysteresis::PerElement {
            notes.push(
                "the 3D run turns loss factors into viscous damping per element (hysteresis = \"per_element\"); the \
                 [simulation] hysteresis setting is not used"
                    .into(),
            );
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
        Ok(CrankRun {
            duration: spec.duration,
            step: spec.step,
            drive: drive.node.clone(),
            speed,
            record_every: spec.record_every,
            engine: spec.engine.is_some(),
            kick: None,
            options: spec.engine.unwrap_or_default(),
            reduction: spec.crank_reduction,
            record: spec.record.clone(),
            excitations: spec.excitations,
            films: Vec::new(),
            overhung: Vec::new(),
        })
    }
}

/// Checks that every name in `record` is something the 3D run of `system` can record (the torsional
/// places, the frame's quantities, a twist between two nodes; with `films`, the bearings'
/// eccentricities), without running it.
///
/// # Errors
/// [`Error::Input`] as [`crank_run`] gives for the record; as [`coupled::build`].
pub fn check_record(system: &System, record: &[String], films: bool) -> Result<(), Error> {
    let crank = system.crankshaft.as_ref().expect("a crankshaft model");
    // A film's eccentricity is recorded only on films; its bearings are the crank's (by name).
    let film_place = |name: &String| {
        films
            && name
                .split_once('@')
                .is_some_and(|(q, at)| q.trim() == "eccentricity" && crank.bearing_names.iter().any(|b| b == at.trim()))
    };
    let record: Vec<String> = record.iter().filter(|n| !film_place(n)).cloned().collect();
    if record.is_empty() {
        return Ok(());
    }
    let c = coupled::build(system)?;
    let n = c.frame.dofs();
    let ops = Operators::full(Mat::zeros(n, n), Mat::zeros(n, n), Mat::zeros(n, n));
    let drive = system.reference;
    let q = c.crank_node[drive]
        .map_or_else(|| c.map[system.nodes[drive].dof].expect("a driveline DOF is mapped"), |f| Frame::dof(f, TWIST));
    Recorder::new(system, &c, &ops, &record, (drive, q), &[], &[]).map(|_| ())
}

/// The run (see the module documentation). Records what `run.record` names (see `outputs`'s
/// catalogue: every torsional place and the frame's `axial@`, `bending@`, `force@`, `force_x@`,
/// `force_y@`, `energy@model`), by default `speed@` and `axial@` of the crank's front and rear,
/// `twist@<front>-<rear>`, `speed@<drive>` and `energy@model` (J: kinetic plus strain energy).
///
/// # Errors
/// [`Error::Input`] for a bad step, duration, drive node or record name; as [`coupled::build`].
pub fn crank_run(system: &System, run: &CrankRun) -> Result<Traces, Error> {
    if !(run.step > 0.0 && run.duration > run.step && run.duration / run.step <= 1e8) || run.record_every == 0 {
        return Err(Error::Input(format!(
            "a run needs 0 < step < duration with at most 1e8 steps and record_every >= 1, got step {} s, duration {} s",
            run.step, run.duration
        )));
    }
    if system.modal_damping > 0.0 {
        return Err(Error::Input(
            "[damping] modal_ratio has no counterpart in the 3D time domain: give loss factors or dashpots".into(),
        ));
    }
    if let Some(s) = system.springs.iter().find(|s| matches!(s.law, Some(crate::system::SpringLaw::Centrifugal { .. })))
    {
        return Err(Error::Input(format!(
            "damper '{}' is a pendulum absorber, whose spring follows the speed: the 3D time domain (linear, \
             factored once) does not model it; run the equivalent chain with --torsional",
            system.shaft_names[s.element]
        )));
    }
    let mut c = coupled::build(system)?;
    drop_film_supports(&mut c, &run.films);
    let (node, drive_full) = drive_dof(system, &c, &run.drive)?;
    let (damp, w_refs) = viscous_damping(system, &c)?;
    let (k, m) = (c.frame.stiffness_matrix(), c.frame.mass_matrix());
    let ops = match run.reduction {
        Some(modes) => Operators::craig_bampton(&c, k, m, damp, modes)?,
        None => Operators::full(k, m, damp),
    };
    let n = ops.dofs();
    let drive = ops.of(drive_full);
    let film_list = match run.films.is_empty() {
        true => Vec::new(),
        false => films::films(&run.films, &c, &ops)?,
    };
    let mut recorder = Recorder::new(system, &c, &ops, &run.record, (node, drive), &w_refs, &film_list)?;
    let dt = run.step;
    let alpha = (run.speed.1 - run.speed.0) / run.duration;
    let loads = Loads::new(system, &c, &ops, run, drive);
    let mut stepper = step::Stepper::new(&ops, loads, drive, alpha, dt)?;
    if !film_list.is_empty() {
        let films = films::Films::new(film_list, stepper.effective(), &stepper.free, (step::BETA, step::GAMMA, dt));
        stepper.films = Some(films);
    }
    let mut f = vec![0.0; n];
    let (mut x, mut v, mut a) = start(&c, &ops, &stepper.loads, run, (drive, &stepper.free), alpha, &mut f)?;
    if let Some(films) = &stepper.films {
        // A film carries nothing at rest (no squeeze yet): the journals' explicit start acceleration would
        // be the load over their own small mass. They start at rest instead; the first implicit step
        // lets the film pick the load up.
        for film in &films.films {
            a[film.dofs[0]] = 0.0;
            a[film.dofs[1]] = 0.0;
        }
    }
    let steps = (run.duration / dt).round() as usize;
    let mut time = Vec::with_capacity(steps / run.record_every + 2);
    let mut rec: Vec<Vec<f64>> = vec![Vec::with_capacity(steps / run.record_every + 2); recorder.outputs.len()];
    time.push(0.0);
    recorder.read(&ops, &State { x: &x, v: &v, a: &a, f: &f }, &mut rec);
    for step in 1..=steps {
        stepper.step(&mut x, &mut v, &mut a, &mut f)?;
        if step % run.record_every == 0 || step == steps {
            time.push(step as f64 * dt);
            recorder.read(&ops, &State { x: &x, v: &v, a: &a, f: &f }, &mut rec);
        }
    }
    if let Some(bad) = rec.iter().flatten().find(|v| !v.is_finite()) {
        return Err(Error::Analysis(format!("the 3D run diverged ({bad}): check the step and the model")));
    }
    let series = recorder
        .outputs
        .iter()
        .zip(rec)
        .map(|(o, values)| Trace { quantity: o.quantity, at: o.at.clone(), unit: o.unit, values })
        .collect();
    let mut notes = run_notes(system, &c, &ops, dt, &w_refs);
    if let Some(films) = &stepper.films {
        for (film, &e) in run.films.iter().zip(films.reached.borrow().iter()) {
            if e > films::MAX_ECCENTRICITY {
                notes.push(format!(
                    "main bearing '{}': the journal reached e/C = {e:.3}, beyond {} where the film's force is held: \
                     the film cannot carry the load there, and the values near it are not physical",
                    film.name,
                    films::MAX_ECCENTRICITY
                ));
            }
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
        notes,
        hysteresis_frequencies: w_refs,
        checks: Vec::new(),
    })
}

/// Takes the linear supports of the journals that `films` carry out of the frame (the springs' loss
/// factors and elements are parallel lists: the same entries go from all three).
fn drop_film_supports(c: &mut coupled::Coupled, films: &[crate::model::bearing::MainBearing]) {
    let journals: Vec<usize> = films.iter().filter_map(|b| c.crank.journals.get(b.journal).copied()).collect();
    let supported = |s: &DofSpring| !matches!(s.dofs, [Some(d), None] if journals.iter().any(|&j| d == Frame::dof(j, 1) || d == Frame::dof(j, 2)));
    let keep: Vec<bool> = c.frame.springs.iter().map(supported).collect();
    c.frame.springs = kept(std::mem::take(&mut c.frame.springs), &keep);
    c.spring_loss = kept(std::mem::take(&mut c.spring_loss), &keep);
    c.spring_element = kept(std::mem::take(&mut c.spring_element), &keep);
}

/// The driven node and its frame DOF (a journal's or an end's twist, or a driveline DOF).
fn drive_dof(system: &System, c: &coupled::Coupled, drive: &str) -> Result<(usize, usize), Error> {
    let node = system.node_index(drive).ok_or_else(|| Error::Input(format!("drive: unknown node '{drive}'")))?;
    let dof = match c.crank_node[node] {
        Some(f) if c.frame.positions[f][1] == 0.0 && c.frame.positions[f][2] == 0.0 => Frame::dof(f, TWIST),
        Some(_) => {
            return Err(Error::Input(format!(
                "drive: '{drive}' is a crank pin; drive a journal, an end or the driveline"
            )))
        }
        None => c.map[system.nodes[node].dof].expect("a driveline DOF is mapped"),
    };
    Ok((node, dof))
}

/// What the run did: the model's size, the reduction, the step, the loss factors' reference frequencies
/// and the couplings run linearised.
fn run_notes(system: &System, c: &coupled::Coupled, ops: &Operators, dt: f64, w_refs: &[(String, f64)]) -> Vec<String> {
    let crank = system.crankshaft.as_ref().expect("built");
    let n = ops.dofs();
    let size = match ops.cutoff_hz {
        Some(f) => format!(
            "Craig-Bampton: {n} DOFs of {}, {} fixed-interface modes up to {f:.0} Hz",
            c.frame.dofs(),
            ops.modes
        ),
        None => format!("full, {n} DOFs"),
    };
    let damping = if w_refs.is_empty() {
        String::new()
    } else {
        let list: Vec<String> =
            w_refs.iter().map(|(n, w)| format!("{n} {:.4} Hz", w / (2.0 * std::f64::consts::PI))).collect();
        format!("; loss factors as viscous damping c = eta k / w_ref, w_ref: {}", list.join(", "))
    };
    let mut notes = vec![format!(
        "3D frame of '{}' with the driveline ({size}), Newmark average acceleration, step {dt} s{damping}",
        crank.name
    )];
    for s in system.springs.iter().filter(|s| s.coupling.is_some()) {
        let name = &system.shaft_names[s.element];
        if !notes.iter().any(|n| n.contains(&format!("'{name}'"))) {
            notes.push(format!("coupling '{name}' runs linearised (its stiffness at the mean torque) in the 3D run"));
        }
    }
    notes
}

/// The state at t = 0: the rigid rotation at the drive's start speed (every DOF turns with the
/// reference, the pins' lateral DOFs R times it; in the reduced coordinates the boundary's share, the
/// interior following through the constraint modes exactly as K r = 0, the fixed-interface modes at
/// rest), any kick, deflected statically under the centrifugal load (so that the run does not begin with
/// the bearings' bounce under a suddenly applied unbalance), and the acceleration from
/// M a = F - C v - K x on the free DOFs with the drive's given. Returns (x, v, a); `f` holds the loads.
fn start(
    c: &coupled::Coupled,
    ops: &Operators,
    loads: &Loads,
    run: &CrankRun,
    (drive, free): (usize, &[usize]),
    alpha: f64,
    f: &mut [f64],
) -> Result<(Vec<f64>, Vec<f64>, Vec<f64>), Error> {
    let n = ops.dofs();
    let w0 = run.speed.0;
    let mut rigid_full = c.crank.rigid_rotation();
    rigid_full.resize(c.frame.dofs(), 1.0);
    let mut v = vec![0.0; n];
    for (d, r) in rigid_full.iter().enumerate() {
        if let Some(i) = ops.at[d] {
            v[i] = r * w0;
        }
    }
    if let Some((d, dv)) = run.kick {
        match ops.at.get(d).copied().flatten() {
            Some(i) if i != drive => v[i] += dv,
            _ => {
                return Err(Error::Input(format!(
                    "kick: DOF {d} is not a free boundary DOF of the {}-DOF frame",
                    c.frame.dofs()
                )))
            }
        }
    }
    let pick = |a: &Mat<f64>| Mat::from_fn(free.len(), free.len(), |i, j| a[(free[i], free[j])]);
    let mut x = vec![0.0; n];
    if let Ok(llt) = pick(&ops.k).llt(faer::Side::Lower) {
        let g = Mat::from_fn(free.len(), 1, |i, _| w0 * w0 * loads.centrifugal[free[i]]);
        let x0 = llt.solve(&g);
        for (i, &r) in free.iter().enumerate() {
            x[r] = x0[(i, 0)];
        }
    }
    let mut a = vec![0.0; n];
    a[drive] = alpha;
    loads.apply(&x, &v, f);
    let (mut kx, mut cv) = (vec![0.0; n], vec![0.0; n]);
    Sparse::of(&ops.k).times_into(&x, &mut kx);
    Sparse::of(&ops.c).times_into(&v, &mut cv);
    let rhs = Mat::from_fn(free.len(), 1, |i, _| {
        let r = free[i];
        f[r] - cv[r] - kx[r] - ops.m[(r, drive)] * alpha
    });
    let a0 = pick(&ops.m)
        .llt(faer::Side::Lower)
        .map_err(|_| Error::Analysis("the mass matrix is singular".into()))?
        .solve(&rhs);
    for (i, &r) in free.iter().enumerate() {
        a[r] = a0[(i, 0)];
    }
    Ok((x, v, a))
}

/// The entries of `v` whose `keep` is true.
fn kept<T>(v: Vec<T>, keep: &[bool]) -> Vec<T> {
    v.into_iter().zip(keep).filter(|(_, &k)| k).map(|(x, _)| x).collect()
}
