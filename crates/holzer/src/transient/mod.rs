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
pub mod crank;
mod forces;
mod initial;
mod kernel;
mod nonlinear;
mod options;
mod periodic;
mod record;
mod run;
mod setup;
mod spec;
mod stepper;

use crate::error::Error;
use crate::system::System;

pub use crate::model::simulation::{
    AdaptiveStep, Drive, Hysteresis, InitialState, NodeState, NodeTorque, SimulationSpec, SpeedControl, SpeedLaw,
    TorqueLaw,
};
pub use compare::{compare, TraceComparison};
pub use options::{at_rest_note, SimulateOptions};
pub use record::QUANTITIES;
use setup::Setup;
pub use spec::{Trace, Traces};

/// Checks `spec` against `system` without running it, for [`crate::Study::new`]: the spec's own numbers
/// (step and duration, tolerances, record_every, the adaptive step's bounds), the nodes of drives, torques
/// and initial values, two drives on one DOF, speed laws, controllers and torque tables, an engine the
/// model lacks and its misfire or cut-out options, every `record` name against the place catalogue
/// ([`crate::places::Places`]), compared traces that are not recorded, `compare_from` outside
/// [0, duration), initial values that are not finite or disagree on one DOF, a periodic start with
/// initial values per node or without a positive initial speed.
///
/// Cost: the run's set-up without its loss-factor frequencies (no modal analysis), O(N + places + table
/// lengths); no periodic steady state, no static solve, no time step.
///
/// # Errors
/// The first [`Error::Input`] that [`simulate`] would return, with the same message. Failures of the
/// analysis (modal analysis, steady state, steps) are left to the run.
pub fn check(system: &System, spec: &SimulationSpec) -> Result<(), Error> {
    // The same checks in the same order as the run's set-up and initial state, so the first error agrees.
    Setup::for_check(system, spec)?;
    initial::given(system, spec)?;
    if spec.periodic_start {
        periodic::check_start(spec)?;
    }
    Ok(())
}

/// The transient peaks of rated couplings (`type = "flexible"` with `max_torque`): the largest |torque| of
/// each recorded `torque@<coupling>` against T_Kmax1 (`max_torque`, normal transients such as passing a
/// resonance) and T_Kmax2 (`max_torque_rare`), and its range max - min over the record against
/// Delta T_Kmax (`torque_range`). A rated coupling whose torque is not recorded gets a note.
pub fn peak_checks(system: &System, traces: &mut Traces) {
    use crate::forced::checks::Check;
    let speed = traces.find("speed", &traces.reference).map(|s| s.values.clone());
    let mut out = Vec::new();
    for e in &system.elements {
        let crate::system::ElementKind::Coupling(c) = &e.kind else { continue };
        let Some(r) = c
            .rating
            .as_ref()
            .filter(|r| r.max_torque.is_some() || r.max_torque_rare.is_some() || r.max_torque_range.is_some())
        else {
            continue;
        };
        let Some(t) = traces.find("torque", &e.name) else {
            traces.notes.push(format!("coupling '{}': record torque@{} to check its T_Kmax", e.name, e.name));
            continue;
        };
        let Some((i, peak)) = t.values.iter().map(|v| v.abs()).enumerate().max_by(|a, b| a.1.total_cmp(&b.1)) else {
            continue;
        };
        let rpm_at = |i: usize| speed.as_ref().and_then(|s| s.get(i)).map_or(0.0, |w| w * crate::units::RAD_S_TO_RPM);
        // The range is reported where it closes: at the later of its two extremes.
        let (lo, hi) = extremes(&t.values);
        let range = (t.values[hi] - t.values[lo], lo.max(hi));
        for (criterion, limit, (value, at)) in [
            ("max_torque", r.max_torque, (peak, i)),
            ("max_torque_rare", r.max_torque_rare, (peak, i)),
            ("torque_range", r.max_torque_range, range),
        ] {
            let Some(limit) = limit else { continue };
            out.push(Check {
                element: e.name.clone(),
                kind: "coupling",
                criterion,
                value,
                limit,
                unit: "N m",
                speed_rpm: rpm_at(at),
                utilisation: value / limit,
                pass: value <= limit,
                utilisations: Vec::new(),
                time_s: Some(traces.time[at]),
            });
        }
    }
    traces.checks = out;
}

/// Indices of the smallest and the largest value (the first of equals), of a non-empty slice.
fn extremes(x: &[f64]) -> (usize, usize) {
    let mut lo = 0;
    let mut hi = 0;
    for (k, &v) in x.iter().enumerate() {
        if v < x[lo] {
            lo = k;
        }
        if v > x[hi] {
            hi = k;
        }
    }
    (lo, hi)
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
    let mut setup = Setup::new(system, spec)?;
    let state = initial::initial_state(system, spec, &mut setup)?;
    run::run(system, spec, setup, state, progress)
}
