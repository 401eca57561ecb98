//! The stepping of a time-domain run from its initial state, and the recording of its outputs.

use crate::error::Error;
use crate::model::simulation::{AdaptiveStep, SimulationSpec};
use crate::system::System;

use super::initial::State;
use super::kernel::Structure;
use super::nonlinear::Nonlinear;
use super::record::Output;
use super::setup::{IdealDrive, Setup};
use super::spec::{Trace, Traces};
use super::stepper::{rebase, residual, Stepper};

/// The recorded series and what the recording needs beyond the state.
struct Recorder<'r> {
    outputs: &'r [Output],
    want_reaction: bool,
    structure: &'r Structure,
    drives: &'r [IdealDrive],
    reaction_of: &'r [Result<usize, usize>],
    times: Vec<f64>,
    traces: Vec<Trace>,
    /// Per spec drive, N m on its node.
    reactions: Vec<f64>,
    /// Per coupling, N m in its own frame.
    link_torques: Vec<f64>,
}

impl<'r> Recorder<'r> {
    /// The recorder of the run `setup` with `links` couplings (their elements are out of `setup` by now).
    fn new(setup: &'r Setup, links: usize, spec: &SimulationSpec) -> Recorder<'r> {
        let outputs = &setup.outputs;
        let expected_records = match spec.adaptive {
            // Reserve up to 2^24 values in all, so that a long run does not reserve memory it may never use.
            None => ((spec.duration / spec.step).ceil() as usize / spec.record_every)
                .saturating_add(2)
                .min((1 << 24) / (outputs.len() + 1)),
            Some(_) => 0,
        };
        let traces = outputs
            .iter()
            .map(|o| Trace {
                quantity: o.quantity,
                at: o.at.clone(),
                unit: o.unit,
                values: Vec::with_capacity(expected_records),
            })
            .collect();
        Recorder {
            outputs,
            want_reaction: outputs.iter().any(|o| o.quantity == "reaction"),
            structure: &setup.structure,
            drives: &setup.drives,
            reaction_of: &setup.reaction_of,
            times: Vec::with_capacity(expected_records),
            traces,
            reactions: vec![0.0; spec.drives.len()],
            link_torques: vec![0.0; links],
        }
    }

    /// Records the outputs at time `t` of the state (`f`: its external torques; `scratch`: a buffer of N).
    #[allow(clippy::too_many_arguments)]
    fn record(
        &mut self,
        t: f64,
        nl: &Nonlinear,
        base: f64,
        u: &[f64],
        v: &[f64],
        a: &[f64],
        f: &[f64],
        scratch: &mut [f64],
    ) {
        if self.want_reaction {
            residual(self.structure, nl, base, u, v, a, f, scratch);
            for (r, which) in self.reactions.iter_mut().zip(self.reaction_of) {
                *r = match *which {
                    Ok(k) => scratch[self.drives[k].1] / self.drives[k].2,
                    Err(k) => nl.controllers[k].torque0,
                };
            }
        }
        for (x, l) in self.link_torques.iter_mut().zip(&nl.links) {
            *x = l.torque0;
        }
        self.times.push(t);
        for (tr, o) in self.traces.iter_mut().zip(self.outputs) {
            tr.values.push(o.read(base, u, v, &self.reactions, f, &self.link_torques));
        }
    }
}

/// What the run counts as it steps.
struct Counts {
    steps: usize,
    rejected: usize,
    max_iterations: usize,
    step_range: (f64, f64),
}

/// The next step from `t`: (end time, step, last?). The step is the nominal one (not t1 - t, which carries
/// the rounding of the times) so that the factor is reused, except for a shortened last step. `h` is the
/// adaptive step, capped here at its maximum.
fn plan(spec: &SimulationSpec, fixed_steps: usize, steps: usize, t: f64, h: &mut f64) -> (f64, f64, bool) {
    let duration = spec.duration;
    match spec.adaptive {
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
            *h = h.min(ad.max_step);
            if t + *h >= duration * (1.0 - 1e-12) || duration - (t + *h) < 1e-3 * *h {
                (duration, duration - t, true)
            } else {
                (t + *h, *h, false)
            }
        }
    }
}

/// Accepts or rejects the step `hs` from `t` of local error `err` (rad) and sets the next step `h`.
/// Returns whether the step is accepted.
///
/// # Errors
/// [`Error::Analysis`] when the step would fall below its minimum.
fn adapt(ad: AdaptiveStep, t: f64, hs: f64, err: f64, h: &mut f64) -> Result<bool, Error> {
    let grow = if err > 0.0 { (0.9 * (ad.tolerance / err).cbrt()).clamp(0.2, 2.0) } else { 2.0 };
    if err > ad.tolerance {
        *h = hs * grow.min(0.9);
        if *h < ad.min_step {
            return Err(Error::Analysis(format!(
                "the adaptive step would fall below min_step = {:e} s at t = {t:.9} s (local error \
                 {err:.3e} rad over a tolerance of {:.3e} rad)",
                ad.min_step, ad.tolerance
            )));
        }
        return Ok(false);
    }
    // Grow only by 20 % or more, so that the factor is not renewed at every step.
    if !(1.0..1.2).contains(&grow) {
        *h = (hs * grow).clamp(ad.min_step, ad.max_step);
    }
    Ok(true)
}

/// Steps the run `setup` from `state` to the duration and records; `progress` as in
/// [`super::simulate_with_progress`].
///
/// # Errors
/// [`Error::Analysis`] when a step fails, the adaptive step falls below its minimum or the solution stops
/// being finite.
/// Memory the recorded traces of a run may take, bytes (4 GiB); beyond it the run is refused before it
/// starts (fixed step) or stopped when it gets there (adaptive step), naming the options to change.
pub const MEMORY_LIMIT_BYTES: f64 = 4.0 * 1024.0 * 1024.0 * 1024.0;

fn memory_error(spec: &SimulationSpec, records: f64, per_record: f64) -> Error {
    Error::Input(format!(
        "the run would record about {records:.3e} samples of {} traces ({:.1} GB; limit {:.0} GB): record fewer \
         samples (--record-every or [simulation] record_every, now {}), fewer traces (--record), a shorter duration ({} s) or a \
         longer step ({} s)",
        (per_record / 8.0) as usize - 1,
        records * per_record / 1e9,
        MEMORY_LIMIT_BYTES / 1e9,
        spec.record_every,
        crate::units::num(spec.duration),
        crate::units::num(spec.step)
    ))
}

pub(super) fn run(
    system: &System,
    spec: &SimulationSpec,
    mut setup: Setup,
    state: State,
    progress: &mut dyn FnMut(f64),
) -> Result<Traces, Error> {
    let State { mut base, mut u, mut v, mut a, mut f } = state;
    let n = u.len();
    let reference = system.nodes[system.reference].dof;
    let nl = std::mem::take(&mut setup.nl);
    let per_record = 8.0 * (setup.outputs.len() + 1) as f64;
    let records = (spec.duration / spec.step) / spec.record_every as f64 + 2.0;
    if records * per_record > MEMORY_LIMIT_BYTES {
        return Err(memory_error(spec, records, per_record));
    }
    let mut recorder = Recorder::new(&setup, nl.links.len(), spec);
    let mut scratch = vec![0.0; n];
    recorder.record(0.0, &nl, base, &u, &v, &a, &f, &mut scratch);
    progress(0.0);
    let mut stepper = Stepper::new(&setup, nl, spec);
    let duration = spec.duration;
    let fixed_steps = if spec.adaptive.is_none() { (duration / spec.step * (1.0 - 1e-12)).ceil() as usize } else { 0 };
    let mut t = 0.0;
    let mut h = spec.step;
    let mut counts = Counts { steps: 0, rejected: 0, max_iterations: 0, step_range: (f64::INFINITY, 0.0_f64) };
    let mut next_report = 0.01 * duration;
    let mut until_record = spec.record_every;
    loop {
        let (t1, hs, last) = plan(spec, fixed_steps, counts.steps, t, &mut h);
        let iters = stepper.step(t1, hs, base, &u, &v, &a)?;
        if let Some(ad) = spec.adaptive {
            let mut err: f64 = 0.0;
            for i in 0..n {
                if !setup.massless[i] && !setup.fixed[i] {
                    err = err.max(hs * hs / 12.0 * (stepper.a1[i] - a[i]).abs());
                }
            }
            if !adapt(ad, t, hs, err, &mut h)? {
                counts.rejected += 1;
                continue;
            }
        }
        counts.max_iterations = counts.max_iterations.max(iters);
        counts.step_range = (counts.step_range.0.min(hs), counts.step_range.1.max(hs));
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
        counts.steps += 1;
        until_record -= 1;
        if last || until_record == 0 {
            recorder.record(t, &stepper.nl, base, &u, &v, &a, &f, &mut scratch);
            until_record = spec.record_every;
            // An adaptive run can take more steps than duration / step foresaw.
            if recorder.times.len() as f64 * per_record > MEMORY_LIMIT_BYTES {
                return Err(memory_error(spec, duration / (t / recorder.times.len() as f64), per_record));
            }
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
    let Recorder { times, traces, .. } = recorder;
    Ok(Traces {
        reference: system.nodes[system.reference].name.clone(),
        time: times,
        series: traces,
        steps: counts.steps,
        rejected_steps: counts.rejected,
        max_iterations: counts.max_iterations,
        step_range: counts.step_range,
        hysteresis_frequency: setup.loss.single,
        hysteresis_frequencies: setup.loss.used,
        notes: setup.notes,
        checks: Vec::new(),
    })
}
