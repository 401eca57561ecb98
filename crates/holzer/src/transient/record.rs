//! What a time-domain run can record, named `quantity@place`, and the read-out of each from the state.

use crate::error::Error;
use crate::places::{Places, Quantity, Read};
use crate::system::System;
use crate::tree::GROUND;

use super::kernel::Element;

/// A linear read-out of the state, in the own frame of a node or element.
#[derive(Clone, Debug)]
pub(crate) enum Probe {
    /// Node angle n (base + u[dof]), rad.
    Angle { dof: usize, ratio: f64 },
    /// Node speed n v[dof], rad/s.
    Speed { dof: usize, ratio: f64 },
    /// Twist r (phi[a] - phi[b]), rad; ground is [`GROUND`].
    Twist { a: usize, b: usize, r: f64 },
    /// Element torque (k (phi[a] - phi[b]) + c (v[a] - v[b])) / r with reduced k, c: N m in the own frame.
    Torque { a: usize, b: usize, r: f64, k: f64, c: f64 },
    /// Reaction torque of drive `index`, N m on its node.
    Reaction { index: usize },
    /// External torque applied to the DOF (engine, sources, loads) in the node's own frame, f[dof] / n, N m.
    Applied { dof: usize, ratio: f64 },
    /// True torque of nonlinear coupling `index` (own frame), N m.
    Link { index: usize },
}

/// One recordable output.
#[derive(Clone, Debug)]
pub(crate) struct Output {
    pub quantity: &'static str,
    pub at: String,
    pub unit: &'static str,
    pub probe: Probe,
}

impl Output {
    /// The value at the state: DOF angles `base + u` (ground at 0), speeds `v`, drive reactions.
    /// `f` holds the external torques on the DOFs (reference frame).
    /// `links` holds the true torques of the couplings. Called per output per recorded step: always inlined
    /// into the recording loop (with a plain `#[inline]` rustc's heuristics drop it on small changes
    /// elsewhere, which cost 10 to 40 % of a run recording 93 outputs).
    #[inline(always)]
    pub fn read(&self, base: f64, u: &[f64], v: &[f64], reactions: &[f64], f: &[f64], links: &[f64]) -> f64 {
        self.probe.read(base, u, v, reactions, f, links)
    }
}

impl Probe {
    /// As [`Output::read`].
    #[inline(always)]
    pub fn read(&self, base: f64, u: &[f64], v: &[f64], reactions: &[f64], f: &[f64], links: &[f64]) -> f64 {
        // Differences of u: the common base cancels without rounding (ground is at -base in u).
        let ang = |d: usize| if d == GROUND { -base } else { u[d] };
        let spd = |d: usize| if d == GROUND { 0.0 } else { v[d] };
        match *self {
            Probe::Angle { dof, ratio } => ratio * (base + u[dof]),
            Probe::Speed { dof, ratio } => ratio * v[dof],
            Probe::Twist { a, b, r } => r * (ang(a) - ang(b)),
            Probe::Torque { a, b, r, k, c } => (k * (ang(a) - ang(b)) + c * (spd(a) - spd(b))) / r,
            Probe::Reaction { index } => reactions[index],
            Probe::Applied { dof, ratio } => f[dof] / ratio,
            Probe::Link { index } => links[index],
        }
    }
}

/// Every output of the system: the catalogue's places of the quantities a run records (angle and speed of
/// every node, twist and torque of every shaft, damper and coupling, `<shaft>/k` for split shafts, the
/// applied torque at every model inertia), then the reaction of every drive (`drives`: node index per
/// drive). `elements` align with `system.springs` (their damping includes any equivalent viscous damping of
/// a loss factor).
pub(crate) fn all_outputs(system: &System, places: &Places, elements: &[Element], drives: &[usize]) -> Vec<Output> {
    const RECORDED: [Quantity; 5] =
        [Quantity::Angle, Quantity::Speed, Quantity::Twist, Quantity::Torque, Quantity::Applied];
    // Links (the couplings' true torques) are numbered in the order of the springs that are couplings.
    let mut link_index = vec![usize::MAX; system.springs.len()];
    for (k, i) in (0..system.springs.len()).filter(|&i| super::nonlinear::is_link(&system.springs[i])).enumerate() {
        link_index[i] = k;
    }
    let mut out: Vec<Output> = places
        .of(&RECORDED)
        .map(|p| {
            let probe = match (p.quantity, p.read) {
                (Quantity::Angle, Read::Node { dof, ratio, .. }) => Probe::Angle { dof, ratio },
                (Quantity::Speed, Read::Node { dof, ratio, .. }) => Probe::Speed { dof, ratio },
                (_, Read::Node { dof, ratio, .. }) => Probe::Applied { dof, ratio },
                (_, Read::Span { a, b, ratio }) => Probe::Twist { a, b, r: ratio },
                (_, Read::Spring { spring: i, .. }) if super::nonlinear::is_link(&system.springs[i]) => {
                    Probe::Link { index: link_index[i] }
                }
                (_, Read::Spring { spring: i, .. }) => {
                    let s = &system.springs[i];
                    let dof = |node: Option<usize>| node.map_or(GROUND, |n| system.nodes[n].dof);
                    Probe::Torque {
                        a: dof(s.nodes[0]),
                        b: dof(s.nodes[1]),
                        r: s.ratio,
                        k: elements[i].k,
                        c: elements[i].c,
                    }
                }
            };
            Output { quantity: p.quantity.name(), at: p.at.clone(), unit: p.quantity.unit(), probe }
        })
        .collect();
    for (index, &node) in drives.iter().enumerate() {
        out.push(Output {
            quantity: Quantity::Reaction.name(),
            at: system.nodes[node].name.clone(),
            unit: Quantity::Reaction.unit(),
            probe: Probe::Reaction { index },
        });
    }
    out
}

/// The quantities a run can record.
pub const QUANTITIES: [&str; 6] = ["angle", "speed", "twist", "torque", "reaction", "applied"];

/// The outputs named by `record` (`quantity@place`), in that order; all of them when `record` is empty.
///
/// # Errors
/// [`Error::Input`] for a name without `@`, an unknown quantity or an unknown place (listing the known ones).
pub(crate) fn select(all: Vec<Output>, record: &[String]) -> Result<Vec<Output>, Error> {
    if record.is_empty() {
        return Ok(all);
    }
    let mut out = Vec::with_capacity(record.len());
    for name in record {
        let Some((q, place)) = name.split_once('@') else {
            return Err(Error::Input(format!(
                "record '{name}': expected quantity@place, e.g. torque@coupling; quantities: {}",
                QUANTITIES.join(", ")
            )));
        };
        let (q, place) = (q.trim(), place.trim());
        if !QUANTITIES.contains(&q) {
            return Err(Error::Input(format!(
                "record '{name}': unknown quantity '{q}'; known quantities: {}",
                QUANTITIES.join(", ")
            )));
        }
        match all.iter().find(|o| o.quantity == q && o.at == place) {
            Some(o) => out.push(o.clone()),
            None => {
                let known: Vec<&str> = all.iter().filter(|o| o.quantity == q).map(|o| o.at.as_str()).collect();
                let known = if known.is_empty() { "none".to_string() } else { known.join(", ") };
                return Err(Error::Input(format!("record '{name}': unknown place '{place}' for {q}; known: {known}")));
            }
        }
    }
    Ok(out)
}
