//! Main-bearing loads of a rigid crankshaft: each cylinder's gas and inertia force through the exact slider
//! crank to its pin, the throws' rotating masses, and the statically determinate split to the mains.
//!
//! Block frame (of bank A): X along bank A's cylinder axis toward the head, Y at right angles in the
//! direction the crank pin moves at TDC (so the crank turns from X to Y). A cylinder of another bank has its
//! own frame rotated by its bank offset; its pin force is turned into bank A's frame.
//!
//! Pin force of one cylinder at local angle theta (from its TDC), in its own frame (rod compressive force
//! F_K / cos beta along the rod, sin beta = lambda sin theta):
//!   F_K = (p - p_crankcase) A - m_rec omega^2 x''(theta),   F_pin = (-F_K, F_K tan beta),
//! so that F_pin . t = F_K sin(theta + beta) / cos beta with the tangent t = (-sin theta, cos theta): times
//! the crank radius, the cylinder's torque. Each throw adds its rotating mass' centrifugal force
//! m_rot r omega^2 along the crank, once (a V engine's two cylinders share it).
//!
//! Counterweights ([`Extras::counterweights`]) add their centrifugal forces m r omega^2 to their throws (in
//! the throw's mid-plane). Split: statically determinate (each throw midway between its two mains: main j
//! carries half of throw j - 1 and half of throw j), or the continuous beam of `beam.rs`. An overhung load
//! F at a beyond an end main whose span to the next main is s: the lever rule gives the end main F (1 + a/s)
//! and its neighbour -F a/s; the beam, its three-moment values.

use std::f64::consts::PI;

use crate::model::crank_loads::{End, ThrowCounterweight};
use crate::model::engine::Engine;
use crate::model::Model;

/// Loads over one engine cycle at one speed.
#[derive(Clone, Debug, PartialEq)]
pub struct CycleLoads {
    /// Crank angles from cylinder 1's firing TDC, rad, equally spaced over the cycle (the last one is one
    /// step short of the cycle).
    pub crank_angle: Vec<f64>,
    /// Per main journal (front to rear), the load the crank puts on the bearing in the block frame, N, as
    /// (x, y) per crank angle.
    pub journals: Vec<Vec<[f64; 2]>>,
}

/// The force cylinder `j`'s rod puts on its crank pin at crank angle `phi` (rad, from cylinder 1's firing
/// TDC) and constant speed `omega` (rad/s), N, in bank A's block frame; without the rotating mass.
pub fn pin_force(engine: &Engine, j: usize, phi: f64, omega: f64) -> [f64; 2] {
    let spec = engine.spec();
    let theta = phi - spec.firing_angles[j];
    let p = engine.pressure(theta, omega);
    let fk = (p - spec.crankcase_pressure) * engine.piston_area()
        - spec.reciprocating_mass * omega * omega * engine.piston_acceleration_factor(theta);
    let lam = engine.lambda();
    let s = lam * theta.sin();
    let tan_beta = s / (1.0 - s * s).sqrt();
    let own = [-fk, fk * tan_beta];
    rotate(own, engine.bank_offsets()[j])
}

/// `v` turned by `angle` (rad) in the direction of rotation (X toward Y).
pub(crate) fn rotate(v: [f64; 2], angle: f64) -> [f64; 2] {
    let (s, c) = angle.sin_cos();
    [c * v[0] - s * v[1], s * v[0] + c * v[1]]
}

/// The force on each throw (front to rear, as [`Engine::throw_nodes`]) at crank angle `phi` and speed
/// `omega`, N, block frame: its cylinders' pin forces and its rotating mass' centrifugal force.
pub fn throw_forces(engine: &Engine, phi: f64, omega: f64) -> Vec<[f64; 2]> {
    throw_forces_with(engine, &[], phi, omega)
}

/// As [`throw_forces`], with the centrifugal forces of `counterweights` on their throws.
pub fn throw_forces_with(
    engine: &Engine,
    counterweights: &[ThrowCounterweight],
    phi: f64,
    omega: f64,
) -> Vec<[f64; 2]> {
    let spec = engine.spec();
    let throws = engine.throw_nodes();
    let offsets = engine.bank_offsets();
    let centrifugal = spec.rotating_mass * engine.crank_radius() * omega * omega;
    let mut out = vec![[0.0; 2]; throws.len()];
    let mut has_mass = vec![false; throws.len()];
    for (j, node) in spec.cylinders.iter().enumerate() {
        let t = throws.iter().position(|n| n == node).expect("every cylinder is on a throw");
        let f = pin_force(engine, j, phi, omega);
        out[t][0] += f[0];
        out[t][1] += f[1];
        if !has_mass[t] {
            // The throw points at angle theta_j + offset_j from bank A's axis.
            let angle = phi - spec.firing_angles[j] + offsets[j];
            out[t][0] += centrifugal * angle.cos();
            out[t][1] += centrifugal * angle.sin();
            has_mass[t] = true;
            for c in counterweights.iter().filter(|c| c.throw == t) {
                let f = c.mass_radius * omega * omega;
                out[t][0] += f * (angle + c.angle).cos();
                out[t][1] += f * (angle + c.angle).sin();
            }
        }
    }
    out
}

/// What the main-bearing loads take besides the cylinders and their rotating masses.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Extras {
    /// Counterweights on the throws.
    pub counterweights: Vec<ThrowCounterweight>,
    /// Constant forces beyond the end mains.
    pub overhung: Vec<Overhung>,
}

/// An overhung load as the split uses it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Overhung {
    /// Beyond which end main.
    pub end: End,
    /// Axial distance from the end main outward, m.
    pub overhang: f64,
    /// The overhang over the span from the end main to its neighbour.
    pub ratio: f64,
    /// The force on the crank, block frame, N.
    pub force: [f64; 2],
}

impl Extras {
    /// The model's `[[overhung_load]]` and counterweights; an overhung load without its own `span` takes
    /// the `[crankshaft]`'s (journal length + two webs + pin length of the end throw).
    pub fn of(model: &Model) -> Extras {
        let overhung = model
            .overhung_loads
            .iter()
            .map(|o| {
                let crank_span = model.crankshaft.as_ref().map(|c| {
                    let t = match o.end {
                        End::Front => &c.throws[0],
                        End::Rear => &c.throws[c.throws.len() - 1],
                    };
                    c.journal_length + 2.0 * t.web_thickness + t.pin_length
                });
                let span = o.span.or(crank_span).unwrap_or(f64::NAN);
                Overhung { end: o.end, overhang: o.overhang, ratio: o.overhang / span, force: o.force }
            })
            .collect();
        Extras { counterweights: model.counterweights.clone(), overhung }
    }

    /// Whether there is nothing beyond the cylinders.
    pub fn is_empty(&self) -> bool {
        self.counterweights.is_empty() && self.overhung.is_empty()
    }
}

/// The part of each main's load (of `mains`) that an overhung load carries to it, split as `split` says.
fn overhang_shares(o: &Overhung, mains: usize, split: super::LoadSplit) -> Vec<f64> {
    let mut s = match split {
        super::LoadSplit::Beam => super::beam::overhang_shares(mains - 1, o.ratio),
        _ => {
            let mut s = vec![0.0; mains];
            s[0] = 1.0 + o.ratio;
            s[1] = -o.ratio;
            s
        }
    };
    if o.end == End::Rear {
        s.reverse();
    }
    s
}

/// The loads of every main journal over one cycle at `steps` equal crank-angle steps, split as `split` says.
pub fn cycle_loads(engine: &Engine, omega: f64, steps: usize, split: super::LoadSplit) -> CycleLoads {
    cycle_loads_with(engine, &Extras::default(), omega, steps, split)
}

/// As [`cycle_loads`], with counterweights and overhung loads (`extras`).
pub fn cycle_loads_with(
    engine: &Engine,
    extras: &Extras,
    omega: f64,
    steps: usize,
    split: super::LoadSplit,
) -> CycleLoads {
    let n = engine.throw_nodes().len();
    let shares = match split {
        super::LoadSplit::Static => {
            let mut s = vec![vec![0.0; n]; n + 1];
            for t in 0..n {
                s[t][t] = 0.5;
                s[t + 1][t] = 0.5;
            }
            s
        }
        super::LoadSplit::Beam => super::beam::continuous_beam_shares(n),
        // The frame split has its own cycle (`frame_split`); here the static shares stand in.
        super::LoadSplit::Frame => return cycle_loads_with(engine, extras, omega, steps, super::LoadSplit::Static),
    };
    // Constant over the cycle.
    let mut constant = vec![[0.0; 2]; n + 1];
    for o in &extras.overhung {
        for (c, share) in constant.iter_mut().zip(overhang_shares(o, n + 1, split)) {
            c[0] += share * o.force[0];
            c[1] += share * o.force[1];
        }
    }
    let cycle = engine.cycle_angle();
    let crank_angle: Vec<f64> = (0..steps).map(|i| cycle * i as f64 / steps as f64).collect();
    let mut journals = vec![Vec::with_capacity(steps); n + 1];
    for &phi in &crank_angle {
        let throws = throw_forces_with(engine, &extras.counterweights, phi, omega);
        for (j, journal) in journals.iter_mut().enumerate() {
            let mut w = constant[j];
            for (t, f) in throws.iter().enumerate() {
                w[0] += shares[j][t] * f[0];
                w[1] += shares[j][t] * f[1];
            }
            journal.push(w);
        }
    }
    CycleLoads { crank_angle, journals }
}

/// Degrees of a crank angle in rad, rounded to 1e-9 deg.
pub(crate) fn degrees(phi: f64) -> f64 {
    (phi * 180.0 / PI * 1e9).round() / 1e9
}
