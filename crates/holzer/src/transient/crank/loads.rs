//! The loads of the 3D run, evaluated at each step's predicted state: the cylinders' forces on the pins
//! at each pin's angle and speed, the `[[excitation]]` torques at their nodes' angles and speeds, and the
//! centrifugal body force of the rotating masses.

use super::operators::Operators;
use super::outputs::angle_weights;
use super::CrankRun;
use crate::frame::Frame;
use crate::modal::coupled::Coupled;
use crate::model::engine::{Engine, ExcitationOptions};
use crate::model::TorqueSource;
use crate::system::System;

/// A cylinder's pin: the cylinder, the q indices of the pin's y and z, its position (y, z), m, and its
/// throw's angle, rad.
struct Pin {
    cylinder: usize,
    dofs: [usize; 2],
    position: [f64; 2],
    throw_angle: f64,
}

/// An overhung load on q: the end journal's and its neighbour's (y, z), the end journal's twist, the
/// lever-rule shares (1 + a/s, -a/s) and the force in the block frame, N.
struct Overhung {
    end: [usize; 2],
    next: [usize; 2],
    twist: usize,
    shares: [f64; 2],
    force: [f64; 2],
}

/// Everything that loads the run.
pub(super) struct Loads<'a> {
    engine: Option<(&'a Engine, ExcitationOptions)>,
    pins: Vec<Pin>,
    /// Per source: its node's angle weights on q, the node's speed ratio, the source.
    sources: Vec<(Vec<(usize, f64)>, f64, &'a TorqueSource)>,
    /// The centrifugal load per unit omega^2 on q, and the q index whose speed it is taken at.
    pub centrifugal: Vec<f64>,
    drive: usize,
    overhung: Vec<Overhung>,
}

impl<'a> Loads<'a> {
    pub fn new(system: &'a System, c: &Coupled, ops: &Operators, run: &CrankRun, drive: usize) -> Loads<'a> {
        let crank = system.crankshaft.as_ref().expect("built");
        let engine = system.engine.as_ref().filter(|_| run.engine).map(|e| (e, run.options));
        let pins = match engine {
            Some((e, _)) => e
                .spec()
                .cylinders
                .iter()
                .enumerate()
                .filter_map(|(j, &cyl)| {
                    let throw =
                        (0..crank.throw_count()).find(|&t| system.node_index(&crank.pin_name(t)) == Some(cyl))?;
                    let pin = c.crank.pins[throw];
                    let p = c.frame.positions[pin];
                    Some(Pin {
                        cylinder: j,
                        dofs: [ops.of(Frame::dof(pin, 1)), ops.of(Frame::dof(pin, 2))],
                        position: [p[1], p[2]],
                        throw_angle: crank.throws[throw].angle,
                    })
                })
                .collect(),
            None => Vec::new(),
        };
        let weights = angle_weights(system, c, ops);
        let sources = match run.excitations {
            true => system
                .sources()
                .iter()
                .map(|s| {
                    let nd = &system.nodes[s.at];
                    (weights[nd.dof].clone(), nd.ratio, s)
                })
                .collect(),
            false => Vec::new(),
        };
        // The centrifugal body force in the rotating frame at the drive's speed squared (the load an
        // unbalance puts on the bearings; its modulation by the torsional speed fluctuation, a parametric
        // term, is left out as in the frequency domain).
        let centrifugal = ops.project(&c.centrifugal_load(system));
        let overhung = run.overhung.iter().map(|o| overhung(o, c, ops)).collect();
        Loads { engine, pins, sources, centrifugal, drive, overhung }
    }

    /// The loads on q at the state (x, v), into `f` (overwritten).
    pub fn apply(&self, x: &[f64], v: &[f64], f: &mut [f64]) {
        let w2 = v[self.drive] * v[self.drive];
        f.iter_mut().zip(&self.centrifugal).for_each(|(z, g)| *z = w2 * g);
        for (w, ratio, s) in &self.sources {
            let theta = ratio * w.iter().map(|&(i, r)| r * x[i]).sum::<f64>();
            let speed = ratio * w.iter().map(|&(i, r)| r * v[i]).sum::<f64>();
            let torque = ratio * s.amplitude_at(speed.abs()) * (s.order * theta + s.phase).cos();
            for &(i, r) in w {
                f[i] += r * torque;
            }
        }
        for o in &self.overhung {
            // Fixed in the block: turned back by the crank's angle into its frame.
            let (sn, cs) = x[o.twist].sin_cos();
            let fc = [cs * o.force[0] + sn * o.force[1], -sn * o.force[0] + cs * o.force[1]];
            for (dofs, share) in [(o.end, o.shares[0]), (o.next, o.shares[1])] {
                f[dofs[0]] += share * fc[0];
                f[dofs[1]] += share * fc[1];
            }
        }
        let Some((e, options)) = &self.engine else { return };
        for pin in &self.pins {
            let ([y, z], p, a) = (pin.dofs, pin.position, pin.throw_angle);
            let r2 = p[0] * p[0] + p[1] * p[1];
            let angle = (p[0] * x[z] - p[1] * x[y]) / r2;
            let speed = (p[0] * v[z] - p[1] * v[y]) / r2;
            let j = pin.cylinder;
            let force = e.local_pin_force(angle - e.spec().firing_angles[j], speed, e.state(j, options));
            let (er, et) = ([a.cos(), a.sin()], [-a.sin(), a.cos()]);
            f[y] += force[0] * er[0] + force[1] * et[0];
            f[z] += force[0] * er[1] + force[1] * et[1];
        }
    }
}

/// An overhung load's DOFs and lever-rule shares on the frame (the end journal and its neighbour, their
/// distance from the frame's positions).
fn overhung(o: &crate::model::crank_loads::OverhungLoad, c: &Coupled, ops: &Operators) -> Overhung {
    use crate::model::crank_loads::End;
    let js = &c.crank.journals;
    let (end, next) = match o.end {
        End::Front => (js[0], js[1]),
        End::Rear => (js[js.len() - 1], js[js.len() - 2]),
    };
    let span = (c.frame.positions[next][0] - c.frame.positions[end][0]).abs();
    let q = o.overhang / span;
    Overhung {
        end: [ops.of(Frame::dof(end, 1)), ops.of(Frame::dof(end, 2))],
        next: [ops.of(Frame::dof(next, 1)), ops.of(Frame::dof(next, 2))],
        twist: ops.of(Frame::dof(end, crate::model::crankshaft::TWIST)),
        shares: [1.0 + q, -q],
        force: o.force,
    }
}
