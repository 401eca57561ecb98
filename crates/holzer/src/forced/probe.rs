//! The forced response's outputs: each a linear read-out (a probe) of the complex DOF amplitudes.

use faer::c64;

use crate::error::Error;
use crate::places::{Place, Places, Quantity, Read};
use crate::system::{SpringLaw, System};
use crate::tree::GROUND;

/// A linear read-out of the DOF amplitudes.
#[derive(Clone, Debug)]
pub(super) enum Probe {
    /// n x[dof].
    Angle { dof: usize, ratio: f64 },
    /// own-frame twist r (x[a] - x[b]); the ground is [`GROUND`].
    Twist { a: usize, b: usize, r: f64 },
    /// Element torque, own frame: (k (1 + i eta) + i w c) r (x[a] - x[b]), scaled by `stress` for stress.
    Torque { a: usize, b: usize, r: f64, k: f64, c: f64, eta: f64, scale: f64 },
    /// Mean power: (w^2 c + w eta k) |r (x[a] - x[b])|^2 / 2.
    Power { a: usize, b: usize, r: f64, k: f64, c: f64, eta: f64 },
    /// As `Torque` (`power` false) or `Power` for a spring with a law: k and k eta from it at w and its
    /// speed (boxed and apart, so that the common probes stay small).
    Law { a: usize, b: usize, r: f64, c: f64, power: bool, law: Box<SpringLaw> },
}

impl Probe {
    /// A mean power (summed over the orders), not an amplitude.
    pub(super) fn is_power(&self) -> bool {
        matches!(self, Probe::Power { .. } | Probe::Law { power: true, .. })
    }

    #[inline(always)]
    pub(super) fn read(&self, x: &[c64], w: f64, omega: f64) -> c64 {
        let at = |d: usize| {
            if d == GROUND {
                c64::new(0.0, 0.0)
            } else {
                x[d]
            }
        };
        match *self {
            Probe::Angle { dof, ratio } => x[dof] * ratio,
            Probe::Twist { a, b, r } => (at(a) - at(b)) * r,
            Probe::Torque { a, b, r, k, c, eta, scale } => (at(a) - at(b)) * r * c64::new(k, k * eta + w * c) * scale,
            Probe::Power { a, b, r, k, c, eta } => {
                let d = ((at(a) - at(b)) * r).norm_sqr();
                c64::new(0.5 * (w * w * c + w * eta * k) * d, 0.0)
            }
            Probe::Law { a, b, r, c, power, ref law } => {
                read_law((at(a) - at(b)) * r, c, power, law, w, r.abs() * omega)
            }
        }
    }
}

/// A law spring's torque or mean power from its own-frame twist `d` (kept out of line: rare).
#[inline(never)]
fn read_law(d: c64, c: f64, power: bool, law: &SpringLaw, w: f64, omega: f64) -> c64 {
    let (k, ke) = law.at(w, omega);
    if power {
        c64::new(0.5 * (w * w * c + w * ke) * d.norm_sqr(), 0.0)
    } else {
        d * c64::new(k, ke + w * c)
    }
}

pub(super) struct Output {
    pub(super) quantity: &'static str,
    pub(super) at: String,
    pub(super) unit: &'static str,
    pub(super) probe: Probe,
}

/// The quantities of the forced response, in the order of their series.
const QUANTITIES: [Quantity; 5] =
    [Quantity::Angle, Quantity::Twist, Quantity::Torque, Quantity::Stress, Quantity::DamperPower];

/// The outputs: the catalogue's places of [`QUANTITIES`], then the twist of each node pair.
pub(super) fn outputs(system: &System, places: &Places, twists: &[(String, String)]) -> Result<Vec<Output>, Error> {
    let mut out: Vec<Output> = places
        .of(&QUANTITIES)
        .map(|p| Output {
            quantity: p.quantity.name(),
            at: p.at.clone(),
            unit: p.quantity.unit(),
            probe: probe(system, p),
        })
        .collect();
    let mut pairs: Vec<&(String, String)> = Vec::new();
    for pair in twists {
        if !pairs.contains(&pair) {
            pairs.push(pair);
        }
    }
    for (p, q) in pairs {
        let find = |name: &str| {
            system.node_index(name).ok_or_else(|| Error::Input(format!("twist {p}:{q}: unknown node '{name}'")))
        };
        let (ia, ib) = (find(p)?, find(q)?);
        let (na, nb) = (&system.nodes[ia], &system.nodes[ib]);
        if (na.ratio - nb.ratio).abs() > 1e-9 * na.ratio.abs() {
            return Err(Error::Input(format!(
                "twist {p}:{q}: the nodes turn at different speeds (ratios {} and {}); a twist needs one speed frame",
                na.ratio, nb.ratio
            )));
        }
        out.push(Output {
            quantity: Quantity::Twist.name(),
            at: format!("{p}-{q}"),
            unit: Quantity::Twist.unit(),
            probe: Probe::Twist { a: na.dof, b: nb.dof, r: na.ratio },
        });
    }
    Ok(out)
}

/// The read-out of a catalogue place from the complex DOF amplitudes.
fn probe(system: &System, p: &Place) -> Probe {
    match p.read {
        Read::Node { dof, ratio, .. } => Probe::Angle { dof, ratio },
        Read::Span { a, b, ratio } => Probe::Twist { a, b, r: ratio },
        Read::Spring { spring, scale } => {
            let s = &system.springs[spring];
            let dof = |node: Option<usize>| node.map_or(GROUND, |i| system.nodes[i].dof);
            let (a, b, r) = (dof(s.nodes[0]), dof(s.nodes[1]), s.ratio);
            let (k, c, eta) = (s.stiffness / (r * r), s.damping / (r * r), s.loss_factor);
            let power = p.quantity == Quantity::DamperPower;
            match &s.law {
                // A law that holds the damping (a Maxwell silicone) gives the whole impedance.
                Some(law) => {
                    let c = if law.holds_damping() { 0.0 } else { c };
                    Probe::Law { a, b, r, c, power, law: Box::new(law.clone()) }
                }
                None if power => Probe::Power { a, b, r, k, c, eta },
                None => Probe::Torque { a, b, r, k, c, eta, scale },
            }
        }
    }
}

/// What a probe reads up to a real factor: probes of one shape read amplitudes that are the same real
/// multiple of each other at every order and speed, so their syntheses are that multiple too.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Shape {
    /// x[dof].
    Dof(usize),
    /// (x[a] - x[b]) (1 + i eta + i w c/k), the bits of eta and c/k (a twist: both 0).
    Spring { a: usize, b: usize, eta: u64, c_over_k: u64 },
    /// (x[a] - x[b]) i w: a pure dashpot's torque.
    Dashpot { a: usize, b: usize },
}

impl Probe {
    /// The shape and the real factor of the read-out (None for powers and law springs, whose read-out
    /// is not linear with a fixed factor).
    fn shape(&self) -> Option<(Shape, f64)> {
        match *self {
            Probe::Angle { dof, ratio } => Some((Shape::Dof(dof), ratio)),
            Probe::Twist { a, b, r } => {
                Some((Shape::Spring { a, b, eta: 0f64.to_bits(), c_over_k: 0f64.to_bits() }, r))
            }
            Probe::Torque { a, b, r, k, c, eta, scale } if k != 0.0 => {
                let shape = Shape::Spring { a, b, eta: (eta + 0.0).to_bits(), c_over_k: (c / k + 0.0).to_bits() };
                Some((shape, r * k * scale))
            }
            Probe::Torque { a, b, r, c, eta, scale, .. } if eta == 0.0 => {
                Some((Shape::Dashpot { a, b }, r * c * scale))
            }
            _ => None,
        }
    }
}

/// For each output, an earlier output whose synthesis times a factor is its own (`(index, |factor|)`),
/// or None when it is synthesised itself: a shaft's torque is its stiffness times its twist when it has
/// no damping, a stress is a torque times the section's factor. Only outputs that are synthesised
/// themselves are referred to.
pub(super) fn shares(outs: &[Output]) -> Vec<Option<(usize, f64)>> {
    let mut bases: Vec<(Shape, f64, usize)> = Vec::new();
    outs.iter()
        .enumerate()
        .map(|(i, o)| {
            let (shape, f) = o.probe.shape().filter(|(_, f)| f.is_finite() && *f != 0.0)?;
            match bases.iter().find(|b| b.0 == shape) {
                Some(&(_, fb, j)) => Some((j, (f / fb).abs())),
                None => {
                    bases.push((shape, f, i));
                    None
                }
            }
        })
        .collect()
}
