//! The recording of a run: the state of each recorded step is copied into a small block of rows, and each
//! full block is turned into the outputs' values one output at a time.
//!
//! Why not read every output at every recorded step: that is a branch per output and a push into as many
//! growing vectors per step, which cost twice the step itself when every step of a 19-DOF chain records 37
//! outputs. Copying the state is a few `memcpy`s; a block of [`BLOCK`] rows stays in the L1/L2 cache, and
//! reading one output from it is a tight loop with its probe decided once. The values are the same
//! expressions of the same numbers as a read at the step: bit for bit. When the state is much wider than
//! what is recorded (two outputs of a long chain), the rows hold the outputs' values instead, read at the
//! step.

use crate::tree::GROUND;

use super::kernel::Structure;
use super::nonlinear::Nonlinear;
use super::record::{Output, Probe};
use super::setup::{IdealDrive, Setup};
use super::spec::Trace;
use super::stepper::residual;
use super::SimulationSpec;

/// Recorded steps per block.
const BLOCK: usize = 64;

/// Where a row holds each part of the state: `[base, u (n), v (n), f (n, only when an applied torque is
/// recorded), the drives' reactions, the couplings' torques]`.
#[derive(Clone, Copy, Debug)]
struct Layout {
    /// Start of u (then v at `u + n`).
    n: usize,
    /// Start of f (unused when no applied torque is recorded).
    f: usize,
    reactions: usize,
    links: usize,
    width: usize,
}

/// The recorded series and what the recording needs beyond the state.
pub(super) struct Recorder<'r> {
    outputs: &'r [Output],
    want_reaction: bool,
    want_applied: bool,
    structure: &'r Structure,
    drives: &'r [IdealDrive],
    reaction_of: &'r [Result<usize, usize>],
    layout: Layout,
    /// Rows of the outputs' values read at the step (not of the state): the state is much wider.
    direct: bool,
    /// Up to [`BLOCK`] rows of `layout.width` values (`outputs.len()` when `direct`).
    block: Vec<f64>,
    /// Per spec drive, N m on its node; per coupling, N m in its own frame (for `direct` rows).
    reactions: Vec<f64>,
    links: Vec<f64>,
    /// Times of the recorded steps, s.
    pub(super) times: Vec<f64>,
    traces: Vec<Trace>,
}

impl<'r> Recorder<'r> {
    /// The recorder of the run `setup` with `links` couplings (their elements are out of `setup` by now).
    pub(super) fn new(setup: &'r Setup, links: usize, spec: &SimulationSpec) -> Recorder<'r> {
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
        let n = setup.structure.len();
        let want_applied = outputs.iter().any(|o| matches!(o.probe, Probe::Applied { .. }));
        let f = 1 + 2 * n;
        let reactions = f + if want_applied { n } else { 0 };
        let links_at = reactions + setup.reaction_of.len();
        let layout = Layout { n, f, reactions, links: links_at, width: links_at + links };
        let direct = layout.width > 2 * outputs.len();
        Recorder {
            outputs,
            want_reaction: outputs.iter().any(|o| o.quantity == "reaction"),
            want_applied,
            structure: &setup.structure,
            drives: &setup.drives,
            reaction_of: &setup.reaction_of,
            layout,
            direct,
            block: Vec::with_capacity(BLOCK * if direct { outputs.len() } else { layout.width }),
            reactions: vec![0.0; setup.reaction_of.len()],
            links: vec![0.0; links],
            times: Vec::with_capacity(expected_records),
            traces,
        }
    }

    /// Records the outputs at time `t` of the state (`f`: its external torques; `scratch`: a buffer of N).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn record(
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
        self.times.push(t);
        if self.want_reaction {
            residual(self.structure, nl, base, u, v, a, f, scratch);
        }
        let reaction = |which: &Result<usize, usize>| match *which {
            _ if !self.want_reaction => 0.0,
            Ok(k) => scratch[self.drives[k].1] / self.drives[k].2,
            Err(k) => nl.controllers[k].torque0,
        };
        if self.direct {
            for (r, which) in self.reactions.iter_mut().zip(self.reaction_of) {
                *r = reaction(which);
            }
            for (x, l) in self.links.iter_mut().zip(&nl.links) {
                *x = l.torque0;
            }
            let (reactions, links) = (&self.reactions, &self.links);
            self.block.extend(self.outputs.iter().map(|o| o.probe.read(base, u, v, reactions, f, links)));
            if self.block.len() >= BLOCK * self.outputs.len() {
                self.flush();
            }
            return;
        }
        self.block.push(base);
        self.block.extend_from_slice(u);
        self.block.extend_from_slice(v);
        if self.want_applied {
            self.block.extend_from_slice(f);
        }
        self.block.extend(self.reaction_of.iter().map(reaction));
        self.block.extend(nl.links.iter().map(|l| l.torque0));
        if self.block.len() >= BLOCK * self.layout.width {
            self.flush();
        }
    }

    /// The block's rows into the traces.
    fn flush(&mut self) {
        if self.direct {
            let m = self.outputs.len();
            for (k, tr) in self.traces.iter_mut().enumerate() {
                tr.values.extend(self.block.chunks_exact(m).map(|r| r[k]));
            }
            self.block.clear();
            return;
        }
        for (tr, o) in self.traces.iter_mut().zip(self.outputs) {
            o.probe.extend_from_rows(&self.block, &self.layout, &mut tr.values);
        }
        self.block.clear();
    }

    /// The recorded times and traces.
    pub(super) fn finish(mut self) -> (Vec<f64>, Vec<Trace>) {
        self.flush();
        (self.times, self.traces)
    }
}

impl Probe {
    /// Appends this read-out of every row of `rows` (laid out as `l`) to `out`. The same expressions as a
    /// read of the state at the step; the match is decided once per block.
    fn extend_from_rows(&self, rows: &[f64], l: &Layout, out: &mut Vec<f64>) {
        let (n, rows) = (l.n, rows.chunks_exact(l.width));
        // Differences of u: the common base cancels without rounding (ground is at -base in u).
        let ang = |r: &[f64], d: usize| if d == GROUND { -r[0] } else { r[1 + d] };
        let spd = |r: &[f64], d: usize| if d == GROUND { 0.0 } else { r[1 + n + d] };
        match *self {
            Probe::Angle { dof, ratio } => out.extend(rows.map(|r| ratio * (r[0] + r[1 + dof]))),
            Probe::Speed { dof, ratio } => out.extend(rows.map(|r| ratio * r[1 + n + dof])),
            Probe::Twist { a, b, r: ra } => out.extend(rows.map(|r| ra * (ang(r, a) - ang(r, b)))),
            Probe::Torque { a, b, r: ra, k, c } => {
                out.extend(rows.map(|r| (k * (ang(r, a) - ang(r, b)) + c * (spd(r, a) - spd(r, b))) / ra))
            }
            Probe::Reaction { index } => out.extend(rows.map(|r| r[l.reactions + index])),
            Probe::Applied { dof, ratio } => out.extend(rows.map(|r| r[l.f + dof] / ratio)),
            Probe::Link { index } => out.extend(rows.map(|r| r[l.links + index])),
        }
    }
}
