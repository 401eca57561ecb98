//! Time-domain simulation: run-ups, start-ups, load steps, misfires, free vibration.
//!
//! Integrates J phi'' + C phi' + K phi = T(t, phi, phi') in the reduced coordinates of a [`System`] (one
//! angle per DOF, in the reference speed frame; a node's own angle is n phi_dof).
//!
//! # Method
//!
//! - **Newmark's average acceleration** (trapezoidal rule; gamma = 1/2, beta = 1/4): implicit, second order,
//!   unconditionally stable and without numerical dissipation: for the linear undamped part the energy
//!   1/2 v^T J v + 1/2 phi^T K phi is conserved exactly (to rounding); its only error is a period
//!   elongation of (w h)^2 / 12 per mode of frequency w. Each step solves
//!   K_eff dphi = T(t+h) + J (4/h v + a) + C v - K phi with K_eff = K + (2/h) C + (4/h^2) J for the increment
//!   dphi of the angles.
//! - **O(N) per step.** K_eff has the sparsity of the elements; on a forest (no loop; dampers count as
//!   elements) it is factored once per step size by elimination from the leaves (no fill-in) and each solve
//!   is two O(N) sweeps. With a loop it is inverted densely once (O(N^3)) and each solve is O(N^2).
//! - **State-dependent torques** (engine cylinders at the actual crank angle and speed, `[[excitation]]`
//!   sources at the actual angle, loads that depend on speed) are iterated to a fixed point in every step:
//!   evaluate the torques at the current iterate of the end-of-step state (first: the predictor
//!   dphi = h v + h^2/2 a), solve, repeat until the largest change of the increment between two iterates is
//!   at most [`SimulationSpec::tolerance`] times the largest |increment| (relative; the increment includes the
//!   rigid rotation). The contraction factor is about |dT/dphi| h^2 / (4 J) + |dT/domega| h / (2 J), tiny for
//!   practical steps: 2 or 3 solves per step. No convergence within [`SimulationSpec::max_iterations`] is an
//!   error that asks for a smaller step. Torques that depend on time only are evaluated once per step.
//! - **Absolute angles.** The coordinates include the rigid rotation, so the crank angle is part of the
//!   state and run-ups need no assumption of constant speed. Internally the angles are stored as a common
//!   offset plus small deviations (re-based whenever the reference DOF has turned by more than 1 rad), so
//!   twists are differences of numbers of order 1 rad and do not lose digits after many revolutions.
//! - **Speed sources** ([`Drive`]) are exact constraints: the driven DOF is eliminated (its row and column of
//!   K_eff become the identity, the couplings of its elements go to the right-hand side), its angle, speed
//!   and acceleration follow the law exactly, and the reaction torque the drive must apply,
//!   J a + C v + K phi - T on its DOF divided by the node's ratio, is reported in the node's own frame.
//! - **Loss factors** (hysteretic damping k (1 + i eta)) have no exact time-domain form. They are replaced by
//!   the equivalent viscous damping c = eta k / w_ref of each element, which dissipates the same energy per
//!   cycle at w_ref ([`Hysteresis`]; default: per shaft, damper or coupling, w_ref = the natural frequency
//!   of the lowest mode in which it holds at least 10 % of the strain energy, so the mode it damps most is
//!   damped as in the forced response, higher modes more (c grows with w) and lower
//!   excitations less). **Modal damping** (`[damping] modal_ratio`) is not applied (a note in
//!   [`Traces::notes`] says so).
//! - **Nonlinear couplings** (`[[coupling]]`: backlash, progressive table, friction clutch, speed-dependent
//!   damping) enter each step with their mean torque over the twist increment (a discrete gradient) and are
//!   solved by Newton's method with their tangents added to K_eff, refactored (O(N) on trees) only when a
//!   tangent changes: energy-consistent, so impacts never create energy, and a clutch slips exactly above
//!   its capacity without event detection. See `nonlinear.rs`.
//! - **Dynamometers** ([`SpeedControl`]): a PI speed controller with a torque limit acting on its node
//!   (conditional integration against wind-up), also iterated by Newton.
//! - **Periodic start** ([`SimulationSpec::periodic_start`]): the initial deviations are the frequency-domain
//!   steady state of the time-domain model at the initial speed (see `periodic.rs`).
//! - **Massless DOFs** (J = 0) have no acceleration; their equations are static. Where they carry no damping,
//!   their initial angles and speeds are made consistent with the others (a static solve on K) before the
//!   first step, so that the trapezoidal rule does not start with a jump.
//! - **Step**: fixed (the last step is shortened to end at the duration), or adaptive ([`AdaptiveStep`]) on
//!   the local error estimate of the Newmark scheme, (beta - 1/6) h^2 |a(t+h) - a(t)| = h^2 / 12 |da|
//!   (Zienkiewicz and Xie 1991), largest over the DOFs with inertia, in rad; K_eff is refactored (O(N))
//!   whenever the step changes.
//!
//! # Conventions
//!
//! SI inside (s, rad, rad/s, N m). Torques are positive in the positive direction of the node's own angle.
//! The engine's cylinder j acts on its throw node with `Engine::cylinder_torque(j, theta, omega)` at that
//! node's own angle theta (crank angle from cylinder 1's firing TDC) and speed omega: the engine runs in the
//! positive direction of its own frame. An `[[excitation]]` source acts as
//! T = A(|omega|) cos(q theta + phase) with theta and omega the actual angle and speed of its node (for a
//! node turning at a positive ratio this is the forced response's convention).
//!
//! # Outputs
//!
//! [`Traces`]: at every `record_every`-th step (and the first and last), the selected `quantity@place`
//! series: `angle@<node>` (rad) and `speed@<node>` (rad/s) in the node's own frame, `twist@<shaft>` (rad, end
//! to end, also `twist@<damper>` ring to hub), `torque@<shaft>` (N m; `torque@<shaft>/k` for the k-th
//! element of a split shaft, `torque@<damper>` for a damper coupling), `reaction@<node>` (N m, the torque of
//! a drive). Names and frames are those of [`crate::forced`].
//!
//! [`compare`] gives the RMS difference of two recorded traces (a torque meter's reading against the engine
//! torque).
//!
//! Cost: O(N) per step and iteration on trees, plus the torque evaluations, plus O(outputs) per recorded
//! step.

mod compare;
mod forces;
mod kernel;
mod nonlinear;
mod options;
mod periodic;
mod record;
mod spec;
mod stepper;

use crate::error::Error;
use crate::places::Places;
use crate::system::System;
use crate::tree::GROUND;

pub use crate::model::simulation::{
    AdaptiveStep, Drive, Hysteresis, InitialState, NodeState, NodeTorque, SimulationSpec, SpeedControl, SpeedLaw,
    TorqueLaw,
};
pub use compare::{compare, TraceComparison};
use forces::{Cylinders, Forces, Harmonic, NodeLoad};
use kernel::{Element, Structure};
use nonlinear::{Controller, Link, LinkLaw, Nonlinear};
pub use options::{at_rest_note, SimulateOptions};
pub use record::QUANTITIES;
use spec::{check_control, check_law, check_spec, check_torque_law};
pub use spec::{Trace, Traces};
use stepper::{rebase, residual, Stepper};

/// Checks `spec` against `system` without running it: unknown record places, nodes or drives, drives on
/// one DOF, tables, an engine the model lacks, a comparison of traces that are not recorded. It sets the run
/// up (and, for a periodic start, solves the steady state) and takes one step, which costs about one
/// step of the run, so that every error the run would meet at its start is met here.
///
/// # Errors
/// The [`Error::Input`] that [`simulate`] would return; analysis failures of the probe step are not errors
/// here (the run itself reports them).
pub fn check(system: &System, spec: &SimulationSpec) -> Result<(), Error> {
    let mut probe = spec.clone();
    probe.duration = probe.step;
    probe.adaptive = None;
    probe.compare_from = 0.0;
    match simulate(system, &probe) {
        Err(e @ Error::Input(_)) => Err(e),
        _ => Ok(()),
    }
}

/// Runs the simulation without progress reports. See [`simulate_with_progress`].
///
/// # Errors
/// As [`simulate_with_progress`].
pub fn simulate(system: &System, spec: &SimulationSpec) -> Result<Traces, Error> {
    simulate_with_progress(system, spec, &mut |_| {})
}

/// Simulates `system` as `spec` says; `progress` is called with the fraction of the
/// duration done (0..1) about every 1 % and with 1.0 at the end.
///
/// # Errors
/// [`Error::Input`] for a bad spec: step <= 0 or larger than the duration, unknown nodes or record places,
/// tables that do not increase, an engine asked for where the model has none, conflicting initial values;
/// [`Error::Analysis`] when the fixed-point iteration does not converge or the adaptive step falls below its
/// minimum.
pub fn simulate_with_progress(
    system: &System,
    spec: &SimulationSpec,
    progress: &mut dyn FnMut(f64),
) -> Result<Traces, Error> {
    check_spec(spec)?;
    let n = system.dofs();
    let node = |name: &str, what: &str| {
        system.node_index(name).ok_or_else(|| Error::Input(format!("{what}: unknown node '{name}'")))
    };
    let mut notes = Vec::new();

    // Elements, with loss factors as equivalent viscous damping at a reference frequency per element
    // (index into system.shaft_names).
    let has_loss = system.springs.iter().any(|s| s.loss_factor > 0.0);
    let mut w_shaft: Vec<Option<f64>> = vec![None; system.shaft_names.len()];
    let mut w_single = None;
    if has_loss {
        match spec.hysteresis {
            Hysteresis::Ignore => {}
            Hysteresis::Frequency(w) => w_single = Some(w),
            Hysteresis::FirstMode => w_single = first_elastic_frequency(system)?,
            Hysteresis::PerElement => w_shaft = element_frequencies(system)?,
        }
        if let Some(w) = w_single {
            w_shaft.iter_mut().for_each(|x| *x = Some(w));
        }
    }
    let mut lossy: Vec<usize> = system.springs.iter().filter(|s| s.loss_factor > 0.0).map(|s| s.element).collect();
    lossy.dedup();
    let hysteresis_frequencies: Vec<(String, f64)> =
        lossy.iter().filter_map(|&i| w_shaft[i].map(|w| (system.shaft_names[i].clone(), w))).collect();
    if has_loss {
        if hysteresis_frequencies.is_empty() {
            notes.push("loss factors left out (no elastic mode or hysteresis = ignore)".into());
        } else {
            let list: Vec<String> = hysteresis_frequencies
                .iter()
                .map(|(n, w)| format!("{n} {:.4} Hz", w / (2.0 * std::f64::consts::PI)))
                .collect();
            notes.push(format!(
                "loss factors as equivalent viscous damping c = eta k / w_ref, w_ref: {}",
                list.join(", ")
            ));
        }
    }
    let w_ref_of = |s: &crate::system::Spring| w_shaft[s.element];
    if system.modal_damping > 0.0 {
        notes.push("modal damping ([damping] modal_ratio) is not applied in the time domain".into());
    }
    let dof_of = |x: Option<usize>| x.map_or(GROUND, |i| system.nodes[i].dof);
    // Couplings are links with their true characteristic; their linear element stays empty (it keeps the
    // alignment of `elements` with `system.springs`).
    let mut nl = Nonlinear::default();
    let elements: Vec<Element> = system
        .springs
        .iter()
        .map(|s| {
            let (a, b) = (dof_of(s.nodes[0]), dof_of(s.nodes[1]));
            if let Some(coupling) = system.elements[s.element].coupling() {
                nl.links.push(link(coupling, a, b, s.ratio, w_ref_of(s)));
                return Element { a, b, k: 0.0, c: 0.0 };
            }
            Element {
                a,
                b,
                k: s.stiffness,
                c: s.damping + w_ref_of(s).map_or(0.0, |w| s.loss_factor * s.stiffness / w),
            }
        })
        .collect();
    // The system's forest holds the links: couplings are springs there.
    let structure =
        Structure::on_forest(system.inertia.clone(), system.damping.clone(), elements.clone(), system.forest.clone());
    if !structure.is_tree() {
        notes.push("the elements form a loop: dense effective stiffness, O(N^2) per step".into());
    }

    // Drives: ideal ones are constraints, controlled ones torques.
    let mut fixed = vec![false; n];
    let mut driven = vec![false; n];
    let mut drives = Vec::new(); // (node, dof, ratio, law)
    let mut reaction_of = Vec::new(); // per spec drive: Ok(index into drives) or Err(index into controllers)
    for d in &spec.drives {
        let i = node(&d.node, "drive")?;
        check_law(&d.law, &d.node)?;
        let nd = &system.nodes[i];
        if driven[nd.dof] {
            return Err(Error::Input(format!(
                "drive at '{}': its node already turns with another drive (one DOF, rigid gears)",
                d.node
            )));
        }
        driven[nd.dof] = true;
        match d.control {
            None => {
                fixed[nd.dof] = true;
                reaction_of.push(Ok(drives.len()));
                drives.push((i, nd.dof, nd.ratio, d.law.clone()));
            }
            Some(c) => {
                check_control(&c, &d.node)?;
                reaction_of.push(Err(nl.controllers.len()));
                nl.controllers.push(Controller::new(
                    nd.dof,
                    nd.ratio,
                    d.law.clone(),
                    c.proportional_gain,
                    c.integral_gain,
                    c.torque_limit,
                ));
            }
        }
    }
    let drive_nodes: Vec<usize> = spec.drives.iter().filter_map(|d| system.node_index(&d.node)).collect();

    // Torques.
    let mut loads = Vec::new();
    for t in &spec.torques {
        let i = node(&t.node, "torque")?;
        check_torque_law(&t.law, &t.node)?;
        loads.push(NodeLoad {
            dof: system.nodes[i].dof,
            ratio: system.nodes[i].ratio,
            law: t.law.clone(),
            hint: Default::default(),
        });
    }
    let harmonics = if spec.excitations {
        system
            .sources()
            .iter()
            .map(|s| Harmonic { dof: system.nodes[s.at].dof, ratio: system.nodes[s.at].ratio, source: s.clone() })
            .collect()
    } else {
        Vec::new()
    };
    let cylinders = match (&spec.engine, &system.engine) {
        (None, _) => None,
        (Some(_), None) => return Err(Error::Input("engine torque asked for, but the model has no [engine]".into())),
        (Some(opts), Some(engine)) => {
            engine.check_options(opts)?;
            let nodes = engine.cylinder_nodes().iter().map(|&i| (system.nodes[i].dof, system.nodes[i].ratio)).collect();
            Some(Cylinders { engine, options: *opts, nodes })
        }
    };
    let forces = Forces { loads, harmonics, cylinders };
    let iterate = forces.state_dependent() || !nl.is_empty();

    // Outputs.
    let outputs =
        record::select(record::all_outputs(system, &Places::new(system), &elements, &drive_nodes), &spec.record)?;
    let want_reaction = outputs.iter().any(|o| o.quantity == "reaction");
    for name in spec.compare.iter().flat_map(|(a, b)| [a, b]) {
        let recorded = name
            .split_once('@')
            .is_some_and(|(q, at)| outputs.iter().any(|o| o.quantity == q.trim() && o.at == at.trim()));
        if !recorded {
            return Err(Error::Input(format!("compare: '{name}' is not recorded; add it to record")));
        }
    }
    if !(spec.compare_from >= 0.0 && spec.compare_from < spec.duration) {
        return Err(Error::Input(format!(
            "compare_from must be in [0, duration), got {} s for a duration of {} s",
            spec.compare_from, spec.duration
        )));
    }

    // Initial state, DOF coordinates.
    let mut u = vec![0.0; n];
    let mut v = vec![spec.initial.speed; n];
    let mut given_angle = vec![None::<(f64, &str)>; n];
    let mut given_speed = vec![None::<(f64, &str)>; n];
    for s in &spec.initial.nodes {
        let i = node(&s.node, "initial state")?;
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
    for (_, dof, ratio, law) in &drives {
        v[*dof] = law.speed_at(0.0).0 / ratio;
    }
    if spec.periodic_start {
        if !spec.initial.nodes.is_empty() {
            return Err(Error::Input(
                "a periodic start sets every node's angle and speed: it cannot be combined with initial values per node"
                    .into(),
            ));
        }
        let (du, dv, note) =
            periodic::deviations(system, spec, &elements, &w_shaft, &fixed, &nl.controllers, spec.initial.speed)?;
        for i in (0..n).filter(|&i| !fixed[i]) {
            u[i] += du[i];
            v[i] += dv[i];
        }
        // A controller in steady state holds the integral that makes its torque balance the mean load.
        for c in &mut nl.controllers {
            c.set_integral(-c.n * du[c.dof]);
        }
        notes.push(note);
    }
    let mut base = 0.0;
    let reference = system.nodes[system.reference].dof;
    rebase(&mut base, &mut u, reference);

    let mut f = vec![0.0; n];
    let mut scratch = vec![0.0; n];
    // Massless undamped DOFs: consistent angles and speeds from their static equations.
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
    let massless: Vec<bool> = (0..n).map(|i| structure.inertia[i] == 0.0).collect();
    let algebraic: Vec<bool> =
        (0..n).map(|i| massless[i] && !damped[i] && structure.damping[i] == 0.0 && !fixed[i]).collect();
    nl.set_state(0.0, base, &u, &v);
    if algebraic.iter().any(|&x| x) {
        let keep: Vec<bool> = algebraic.iter().map(|x| !x).collect();
        let static_factor = structure.factor(0.0, 0.0, &keep)?;
        forces.time_part(0.0, &mut f);
        forces.add_state_part(0.0, base, &u, &v, &mut f)?;
        let zero = vec![0.0; n];
        // Angles: K_MM dphi_M = T_M - (K phi)_M with the other DOFs held.
        residual(&structure, &nl, base, &u, &zero, &zero, &f, &mut scratch);
        for i in 0..n {
            scratch[i] = if keep[i] { 0.0 } else { -scratch[i] };
        }
        static_factor.solve(&mut scratch);
        for i in 0..n {
            u[i] += scratch[i];
        }
        // Speeds: K_MM dv_M = -(K v)_M (the speeds as angles of the same static equations).
        residual(&structure, &Nonlinear::default(), 0.0, &v, &zero, &zero, &zero, &mut scratch);
        for i in 0..n {
            scratch[i] = if keep[i] { 0.0 } else { -scratch[i] };
        }
        static_factor.solve(&mut scratch);
        for i in 0..n {
            v[i] += scratch[i];
        }
    }

    // Initial acceleration: J a = T - C v - K phi on DOFs with inertia; the drive's law on driven DOFs.
    let mut a = vec![0.0; n];
    forces.time_part(0.0, &mut f);
    forces.add_state_part(0.0, base, &u, &v, &mut f)?;
    nl.set_state(0.0, base, &u, &v);
    residual(&structure, &nl, base, &u, &v, &a, &f, &mut scratch);
    for i in 0..n {
        if !massless[i] {
            a[i] = -scratch[i] / structure.inertia[i];
        }
    }
    for (_, dof, ratio, law) in &drives {
        a[*dof] = law.speed_at(0.0).1 / ratio;
    }

    // Recording.
    let expected_records = match spec.adaptive {
        // Reserve up to 2^24 values in all, so that a long run does not reserve memory it may never use.
        None => ((spec.duration / spec.step).ceil() as usize / spec.record_every)
            .saturating_add(2)
            .min((1 << 24) / (outputs.len() + 1)),
        Some(_) => 0,
    };
    let mut traces: Vec<Trace> = outputs
        .iter()
        .map(|o| Trace {
            quantity: o.quantity,
            at: o.at.clone(),
            unit: o.unit,
            values: Vec::with_capacity(expected_records),
        })
        .collect();
    let mut times = Vec::with_capacity(expected_records);
    let mut reactions = vec![0.0; spec.drives.len()];
    let mut link_torques = vec![0.0; nl.links.len()];
    #[allow(clippy::too_many_arguments)]
    let mut record =
        |t: f64, nl: &Nonlinear, base: f64, u: &[f64], v: &[f64], a: &[f64], f: &[f64], scratch: &mut [f64]| {
            if want_reaction {
                residual(&structure, nl, base, u, v, a, f, scratch);
                for (r, which) in reactions.iter_mut().zip(&reaction_of) {
                    *r = match *which {
                        Ok(k) => scratch[drives[k].1] / drives[k].2,
                        Err(k) => nl.controllers[k].torque0,
                    };
                }
            }
            for (x, l) in link_torques.iter_mut().zip(&nl.links) {
                *x = l.torque0;
            }
            times.push(t);
            for (tr, o) in traces.iter_mut().zip(&outputs) {
                tr.values.push(o.read(base, u, v, &reactions, f, &link_torques));
            }
        };
    record(0.0, &nl, base, &u, &v, &a, &f, &mut scratch);
    progress(0.0);

    // Stepping.
    let mut stepper = Stepper {
        structure: &structure,
        forces: &forces,
        fixed: &fixed,
        drives: &drives,
        iterate,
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
        has_inertia: massless.iter().map(|&m| if m { 0.0 } else { 1.0 }).collect(),
        nl,
        tangents: Vec::new(),
        factored_tangents: Vec::new(),
    };
    let duration = spec.duration;
    let fixed_steps = if spec.adaptive.is_none() { (duration / spec.step * (1.0 - 1e-12)).ceil() as usize } else { 0 };
    let mut t = 0.0;
    let mut h = spec.step;
    let mut steps = 0usize;
    let mut rejected = 0usize;
    let mut max_iterations = 0usize;
    let mut step_range = (f64::INFINITY, 0.0_f64);
    let mut next_report = 0.01 * duration;
    let mut until_record = spec.record_every;
    loop {
        // (end time, step, last?): the step is the nominal one (not t1 - t, which carries the rounding of the
        // times) so that the factor is reused, except for a shortened last step.
        let (t1, hs, last) = match spec.adaptive {
            None => {
                let k = steps + 1;
                if k >= fixed_steps {
                    let rest = duration - (k - 1) as f64 * spec.step;
                    (duration, if (rest - spec.step).abs() <= 1e-9 * spec.step { spec.step } else { rest }, true)
                } else {
                    (k as f64 * spec.step, spec.step, false)
                }
            }
            Some(ad) => {
                h = h.min(ad.max_step);
                if t + h >= duration * (1.0 - 1e-12) || duration - (t + h) < 1e-3 * h {
                    (duration, duration - t, true)
                } else {
                    (t + h, h, false)
                }
            }
        };
        let iters = stepper.step(t1, hs, base, &u, &v, &a)?;
        if let Some(ad) = spec.adaptive {
            let mut err: f64 = 0.0;
            for i in 0..n {
                if !massless[i] && !fixed[i] {
                    err = err.max(hs * hs / 12.0 * (stepper.a1[i] - a[i]).abs());
                }
            }
            let grow = if err > 0.0 { (0.9 * (ad.tolerance / err).cbrt()).clamp(0.2, 2.0) } else { 2.0 };
            if err > ad.tolerance {
                rejected += 1;
                h = hs * grow.min(0.9);
                if h < ad.min_step {
                    return Err(Error::Analysis(format!(
                        "the adaptive step would fall below min_step = {:e} s at t = {t:.9} s (local error \
                         {err:.3e} rad over a tolerance of {:.3e} rad)",
                        ad.min_step, ad.tolerance
                    )));
                }
                continue;
            }
            // Grow only by 20 % or more, so that the factor is not renewed at every step.
            if !(1.0..1.2).contains(&grow) {
                h = (hs * grow).clamp(ad.min_step, ad.max_step);
            }
        }
        max_iterations = max_iterations.max(iters);
        step_range = (step_range.0.min(hs), step_range.1.max(hs));
        std::mem::swap(&mut u, &mut stepper.u1);
        std::mem::swap(&mut v, &mut stepper.v1);
        std::mem::swap(&mut a, &mut stepper.a1);
        std::mem::swap(&mut f, &mut stepper.f1);
        rebase(&mut base, &mut u, reference);
        stepper.nl.commit();
        stepper.nl.set_state(t1, base, &u, &v);
        if !(u[reference].is_finite() && v[reference].is_finite()) {
            return Err(Error::Analysis(format!("the solution is no longer finite at t = {t1:.9} s")));
        }
        t = t1;
        steps += 1;
        until_record -= 1;
        if last || until_record == 0 {
            record(t, &stepper.nl, base, &u, &v, &a, &f, &mut scratch);
            until_record = spec.record_every;
        }
        if last {
            break;
        }
        if t >= next_report {
            progress(t / duration);
            next_report = t + 0.01 * duration;
        }
    }
    progress(1.0);
    Ok(Traces {
        reference: system.nodes[system.reference].name.clone(),
        time: times,
        series: traces,
        steps,
        rejected_steps: rejected,
        max_iterations,
        step_range,
        hysteresis_frequency: w_single,
        hysteresis_frequencies,
        notes,
    })
}

/// The time-domain element of a coupling between DOFs `a`, `b` (frame ratio `r`); loss factors become
/// c = eta k_t / w_ref (left out without a reference frequency).
fn link(c: &crate::model::Coupling, a: usize, b: usize, r: f64, w_ref: Option<f64>) -> Link {
    use crate::model::CouplingLaw;
    let law = match (&c.law, c.characteristic()) {
        (CouplingLaw::Clutch { stiffness, capacity, engagement }, _) => {
            LinkLaw::Clutch { stiffness: *stiffness, capacity: *capacity, engagement: *engagement }
        }
        (_, Some(ch)) => LinkLaw::Elastic(ch),
        (_, None) => unreachable!("every coupling but the clutch has a characteristic"),
    };
    let gap = match c.law {
        CouplingLaw::Backlash { backlash, .. } => Some(backlash),
        _ => None,
    };
    let mut l = Link::new(a, b, r, law, c.damping.clone(), gap);
    l.hysteresis = w_ref.map_or(0.0, |w| c.loss_factor / w);
    l
}

/// Per shaft, damper and coupling (index of `system.shaft_names`): the natural frequency (rad/s) of the
/// lowest elastic mode in which it holds at least 10 % of the strain energy, else of the mode of its largest
/// share; `None` without elastic modes. Modes up to the 60th are looked at (the lowest ones matter).
fn element_frequencies(system: &System) -> Result<Vec<Option<f64>>, Error> {
    let opts = crate::modal::ModalOptions { max_modes: Some(60), skip_damped: true, ..Default::default() };
    let modes = crate::modal::modes(system, &opts)?;
    let elastic: Vec<&crate::modal::Mode> = modes.modes.iter().filter(|m| !m.rigid_body).collect();
    Ok((0..system.shaft_names.len())
        .map(|i| {
            let w = |m: &crate::modal::Mode| 2.0 * std::f64::consts::PI * m.frequency_hz;
            elastic.iter().find(|m| m.strain_energy[i] >= 0.1).map(|m| w(m)).or_else(|| {
                elastic.iter().max_by(|a, b| a.strain_energy[i].total_cmp(&b.strain_energy[i])).map(|m| w(m))
            })
        })
        .collect())
}

/// The lowest nonzero natural frequency, rad/s; `None` when there is no elastic mode.
fn first_elastic_frequency(system: &System) -> Result<Option<f64>, Error> {
    let rigid = system.topology.grounded.iter().filter(|g| !**g).count();
    let opts = crate::modal::ModalOptions { max_modes: Some(rigid + 1), ..Default::default() };
    let modes = crate::modal::modes(system, &opts)?;
    Ok(modes.modes.iter().find(|m| !m.rigid_body).map(|m| 2.0 * std::f64::consts::PI * m.frequency_hz))
}
