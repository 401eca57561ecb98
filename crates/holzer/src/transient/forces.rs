//! External torques of a time-domain run, evaluated at the actual state: the engine's cylinders at the
//! actual crank angle and speed of their throws, `[[excitation]]` sources at the actual angle of their
//! node, load laws at the actual node speed, and torque time series.
//!
//! A torque T on a node of speed ratio n does the virtual work T n dphi on its DOF, so it enters the
//! equations of the DOF as n T.

use std::cell::Cell;

use crate::error::Error;
use crate::excitation::{Engine, ExcitationOptions};
use crate::model::TorqueSource;

use super::TorqueLaw;

/// Linear interpolation in a table with strictly ascending `xs`, clamped at the ends. The search starts at
/// interval `hint` (the one found last time, updated): O(1) when `x` moves little between calls, as time
/// does.
pub(crate) fn interpolate(xs: &[f64], ys: &[f64], x: f64, hint: &Cell<usize>) -> f64 {
    let n = xs.len();
    // k = the number of xs <= x.
    let fits = |k: usize| (k == 0 || xs[k - 1] <= x) && (k == n || xs[k] > x);
    let mut k = hint.get().min(n);
    if !fits(k) {
        k = if k < n && fits(k + 1) { k + 1 } else { xs.partition_point(|&s| s <= x) };
        hint.set(k);
    }
    if k == 0 {
        ys[0]
    } else if k == xs.len() {
        ys[k - 1]
    } else {
        let t = (x - xs[k - 1]) / (xs[k] - xs[k - 1]);
        ys[k - 1] + t * (ys[k] - ys[k - 1])
    }
}

/// A torque law on one node, resolved to its DOF.
pub(crate) struct NodeLoad {
    pub dof: usize,
    pub ratio: f64,
    pub law: TorqueLaw,
    /// Last table interval used.
    pub hint: Cell<usize>,
}

impl NodeLoad {
    fn state_dependent(&self) -> bool {
        matches!(self.law, TorqueLaw::Quadratic { .. } | TorqueLaw::SpeedTable { .. })
    }

    /// Torque on the node, N m, at time `t` and node speed `speed` (own frame).
    fn torque(&self, t: f64, speed: f64) -> f64 {
        match &self.law {
            TorqueLaw::Constant { torque } => *torque,
            TorqueLaw::Quadratic { coefficient } => -coefficient * speed * speed.abs(),
            TorqueLaw::SpeedTable { speeds, torques } => interpolate(speeds, torques, speed, &self.hint),
            TorqueLaw::TimeSeries { times, torques } => interpolate(times, torques, t, &self.hint),
        }
    }
}

/// A harmonic source T = A(|omega|) cos(q theta + phase) on a node.
pub(crate) struct Harmonic {
    pub dof: usize,
    pub ratio: f64,
    pub source: TorqueSource,
}

/// The engine's cylinders on their throw nodes.
pub(crate) struct Cylinders<'a> {
    pub engine: &'a Engine,
    pub options: ExcitationOptions,
    /// (DOF, speed ratio) of each cylinder's node.
    pub nodes: Vec<(usize, f64)>,
}

/// All external torques.
pub(crate) struct Forces<'a> {
    pub loads: Vec<NodeLoad>,
    pub harmonics: Vec<Harmonic>,
    pub cylinders: Option<Cylinders<'a>>,
}

impl Forces<'_> {
    /// Whether any torque depends on the state (angles, speeds): then each step iterates.
    pub fn state_dependent(&self) -> bool {
        !self.harmonics.is_empty() || self.cylinders.is_some() || self.loads.iter().any(NodeLoad::state_dependent)
    }

    /// The generalised torques (N m per DOF) that depend on time only, at time `t`, into `f` (overwritten).
    pub fn time_part(&self, t: f64, f: &mut [f64]) {
        f.iter_mut().for_each(|x| *x = 0.0);
        for l in self.loads.iter().filter(|l| !l.state_dependent()) {
            f[l.dof] += l.ratio * l.torque(t, 0.0);
        }
    }

    /// Adds the generalised torques that depend on the state to `f`: DOF angles `base + u`, speeds `v`.
    ///
    /// # Errors
    /// Those of [`Engine::cylinder_torque`] (options checked beforehand, so none in practice).
    pub fn add_state_part(&self, t: f64, base: f64, u: &[f64], v: &[f64], f: &mut [f64]) -> Result<(), Error> {
        for l in self.loads.iter().filter(|l| l.state_dependent()) {
            f[l.dof] += l.ratio * l.torque(t, l.ratio * v[l.dof]);
        }
        for h in &self.harmonics {
            let theta = h.ratio * (base + u[h.dof]);
            let speed = h.ratio * v[h.dof];
            let s = &h.source;
            f[h.dof] += h.ratio * s.amplitude_at(speed.abs()) * (s.order * theta + s.phase).cos();
        }
        if let Some(c) = &self.cylinders {
            for (j, &(dof, ratio)) in c.nodes.iter().enumerate() {
                let theta = ratio * (base + u[dof]);
                let speed = ratio * v[dof];
                f[dof] += ratio * c.engine.cylinder_torque(j, theta, speed, &c.options)?.total();
            }
        }
        Ok(())
    }
}
