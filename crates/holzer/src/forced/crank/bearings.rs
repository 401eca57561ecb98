//! The main bearings' loads in the 3D forced response: the mean load from a static solve, per order the
//! load vector at the journal centres, and the largest magnitude over the cycle.

use faer::linalg::solvers::Solve;
use faer::{c64, Mat};

use super::pins::PinSpectra;
use super::{engine_loads, states};
use crate::error::Error;
use crate::frame::Frame;
use crate::modal::coupled::{self, Coupled};
use crate::model::engine::ExcitationOptions;
use crate::system::System;

/// The mean (order 0) load of each main bearing at `speed` (rad/s), N, in the crank's frame `[y, z]`
/// (y toward throw 1's pin): the static frame under the mean pin forces of the engine's cylinders (under
/// `options`) and the centrifugal forces of the crank's masses and the rods' rotating masses, the mean
/// torque held at the rear.
///
/// # Errors
/// As [`coupled::build`].
pub fn mean_bearing_loads(system: &System, options: ExcitationOptions, speed: f64) -> Result<Vec<[f64; 2]>, Error> {
    let c = coupled::build(system)?;
    let crank = system.crankshaft.as_ref().expect("built");
    let bearings = Bearings::new(system, &c)?;
    let n = c.frame.dofs();
    let mut mean = vec![0.0; n];
    if let Some(e) = &system.engine {
        let mut loads: Vec<Vec<c64>> = Vec::new();
        let pins = PinSpectra::new(e, 0, &[speed], &states(e, &options));
        engine_loads(e, options, speed, &[], crank, &c, system, &mut loads, &mut mean, &pins);
    }
    Ok(bearings.mean_loads(&mean, speed))
}

/// The main bearings' loads: the linear supports at the journal centres.
pub(super) struct Bearings {
    pub(super) names: Vec<String>,
    journals: Vec<usize>,
    stiffness: f64,
    damping: f64,
    /// The centrifugal load per unit omega^2 ([`Coupled::centrifugal_load`]), and the static operator with the
    /// twist held at the rear (where the driveline takes the mean torque).
    centrifugal: Vec<f64>,
    held: faer::linalg::solvers::Llt<f64>,
}

impl Bearings {
    pub(super) fn new(system: &System, c: &Coupled) -> Result<Bearings, Error> {
        let crank = system.crankshaft.as_ref().expect("built");
        let held = crate::modal::coupled::held_static(c)?;
        Ok(Bearings {
            names: crank.bearing_names.clone(),
            journals: c.crank.journals.clone(),
            stiffness: crank.bearing_stiffness,
            damping: crank.bearing_damping,
            centrifugal: c.centrifugal_load(system),
            held,
        })
    }

    /// Each bearing's mean load in the crank's frame, N: the static frame under the mean pin forces and
    /// the centrifugal forces of the crank's own masses (webs, pins, counterweights) and of the rods'
    /// rotating masses at `omega`.
    pub(super) fn mean_loads(&self, pin_mean: &[f64], omega: f64) -> Vec<[f64; 2]> {
        let w2 = omega * omega;
        let f = Mat::<f64>::from_fn(pin_mean.len(), 1, |i, _| pin_mean[i] + w2 * self.centrifugal[i]);
        let x = self.held.solve(&f);
        self.journals
            .iter()
            .map(|&j| [self.stiffness * x[(Frame::dof(j, 1), 0)], self.stiffness * x[(Frame::dof(j, 2), 0)]])
            .collect()
    }

    /// The load of bearing `b` at one order from the frame amplitudes `x` at w (crank frame, N).
    pub(super) fn load(&self, x: &[c64], b: usize, w: f64) -> [c64; 2] {
        let j = self.journals[b];
        let k = c64::new(self.stiffness, w * self.damping);
        [x[Frame::dof(j, 1)] * k, x[Frame::dof(j, 2)] * k]
    }
}

/// The crank-frame load (y, z) at crank angle theta written in the block frame: x along the direction
/// throw 1 points at theta = 0 (cylinder 1's axis at its firing TDC), y a quarter turn on in the direction
/// of rotation (where the pin moves at TDC); the crank frame has turned by theta.
pub(crate) fn to_block(y: f64, z: f64, theta: f64) -> [f64; 2] {
    let (s, c) = theta.sin_cos();
    turned(y, z, (c, s))
}

/// As [`to_block`] with theta given as (cos theta, sin theta).
pub(super) fn turned(y: f64, z: f64, (c, s): (f64, f64)) -> [f64; 2] {
    [y * c - z * s, y * s + z * c]
}

/// The block-frame load's harmonics at `targets` (orders per revolution) from the crank-frame mean and
/// harmonics: with u = y + i z the crank-frame load as a complex number, the block frame's is e^{i theta}
/// u, so a crank-frame order q appears at orders q + 1 and |q - 1| (the mean at order 1). Returns per
/// target the amplitudes [x, y] (value = Re(a e^{i q theta})); block orders not among `targets` (q + 1
/// beyond the highest) are left out here and kept in the synthesis.
pub(super) fn block_harmonics(mean: [f64; 2], amps: &[[c64; 2]], orders: &[f64], targets: &[f64]) -> Vec<[c64; 2]> {
    let i = c64::new(0.0, 1.0);
    // Terms c e^{i p theta} of e^{i theta} u with p of either sign.
    let mut terms: Vec<(f64, c64)> = vec![(1.0, c64::new(mean[0], mean[1]))];
    for (a, &q) in amps.iter().zip(orders) {
        terms.push((q + 1.0, (a[0] + i * a[1]) * 0.5));
        terms.push((1.0 - q, (a[0].conj() + i * a[1].conj()) * 0.5));
    }
    let near = |a: f64, b: f64| (a - b).abs() <= super::ORDER_TOLERANCE * b.abs().max(1.0);
    targets
        .iter()
        .map(|&p| {
            let plus: c64 = terms.iter().filter(|t| near(t.0, p)).map(|t| t.1).sum();
            let minus: c64 = terms.iter().filter(|t| near(t.0, -p)).map(|t| t.1.conj()).sum();
            // x = Re(e^{i theta} u), y = Im(e^{i theta} u): amplitudes of the real signals at +p.
            [plus + minus, (plus - minus) * (-i)]
        })
        .collect()
}

/// The largest magnitude over a period of the harmonic vector Re((a, b) e^{i tau}): the ellipse's
/// semi-major axis, sqrt((|a|^2 + |b|^2 + |a^2 + b^2|) / 2).
pub(super) fn ellipse(v: &[c64; 2]) -> f64 {
    let (a, b) = (v[0], v[1]);
    (0.5 * (a.norm_sqr() + b.norm_sqr() + (a * a + b * b).norm())).sqrt()
}
