//! Coupled torsion-bending-axial modes of a driveline whose crankshaft is a 3D frame
//! (`[crankshaft]`): the crank's frame with the rest of the driveline's torsional DOFs attached to its
//! front and rear twist, solved densely ([`crate::frame::eigen`]).
//!
//! Each mode reports the angle about the axis of every node of the torsional system (crank journals:
//! theta_x of the journal centre; pins: tangential displacement over the radius), so shapes, plots and
//! Campbell diagrams read as for the torsional chain, and its kinetic energy split by direction
//! ([`DirectionEnergy`]): torsion (rotation about the axis, and the tangential motion of off-axis nodes),
//! axial (along the axis) and bending (the rest: lateral motion of the axis, rocking, radial motion of
//! the pins). Each direction's share is the part x_d^T (M x) of the kinetic energy x^T M x that its
//! DOFs carry, in each node's cylindrical basis (the row split every FE code uses for energy
//! distributions: the shares add up to the whole; the consistent mass's small cross terms between
//! directions are split between them, and a share that rounding leaves below zero counts as zero).
//!
//! Cost: O(N^3) for N = 6 x frame nodes + the other DOFs (about 330 for an I4 at two elements per part).

use serde::Serialize;

use super::{Method, ModalOptions, Mode, Modes};
use crate::error::Error;
use crate::frame::{self, DofSpring, Frame, Sparse};
use crate::model::crankshaft::{CrankFrame, Crankshaft, TWIST};
use crate::system::System;

/// Kinetic-energy shares of a mode by direction (sum 1).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct DirectionEnergy {
    /// Rotation about the crank axis.
    pub torsion: f64,
    /// Lateral and rocking motion.
    pub bending: f64,
    /// Motion along the axis.
    pub axial: f64,
}

/// The direction that holds the largest share of a mode's kinetic energy.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ModeKind {
    /// Torsion.
    Torsion,
    /// Bending.
    Bending,
    /// Axial.
    Axial,
}

impl ModeKind {
    /// The name as written in options and JSON.
    pub fn name(self) -> &'static str {
        match self {
            ModeKind::Torsion => "torsion",
            ModeKind::Bending => "bending",
            ModeKind::Axial => "axial",
        }
    }
}

impl DirectionEnergy {
    /// The largest share.
    pub fn kind(&self) -> ModeKind {
        if self.torsion >= self.bending && self.torsion >= self.axial {
            ModeKind::Torsion
        } else if self.bending >= self.axial {
            ModeKind::Bending
        } else {
            ModeKind::Axial
        }
    }
}

/// The coupled model: the crank frame with the driveline attached.
pub struct Coupled {
    /// The crank's frame and its named nodes.
    pub crank: CrankFrame,
    /// Each crank beam's stiffness in global axes (for the strain energy of modes).
    beam_stiffness: Vec<frame::beam::Mat12>,
    /// Global DOF of each system DOF (journals: their centre's twist; pins: `None`, read by angle).
    pub map: Vec<Option<usize>>,
    /// The whole frame (crank + extra torsional DOFs).
    pub frame: Frame,
    /// For each system node: the frame node whose angle it reads, if it is a crank point.
    pub crank_node: Vec<Option<usize>>,
    /// Hysteretic loss factor of each of `frame.springs` (bearings 0, the driveline's springs theirs).
    pub spring_loss: Vec<f64>,
    /// The system element (index into `System::shaft_names`) of each of `frame.springs`, `None` for the
    /// bearings and absolute dampers.
    pub spring_element: Vec<Option<usize>>,
}

/// Builds the coupled model of `system`, which must have a crankshaft.
///
/// # Errors
/// [`Error::Input`] when the crank does not turn at the reference speed or a spring of the driveline
/// attaches to a crank pin.
pub fn build(system: &System) -> Result<Coupled, Error> {
    let crank: &Crankshaft =
        system.crankshaft.as_ref().ok_or_else(|| Error::Input("the model has no [crankshaft]".into()))?;
    let mut cf = crank.frame();
    let index = |name: &str| system.node_index(name);
    let front_name = &system.nodes[crank_node_index(system, crank.front)?].name;
    let rear_name = &system.nodes[crank_node_index(system, crank.rear)?].name;
    let points = crank.point_names(front_name, rear_name);
    let point_nodes: Vec<usize> =
        points.iter().map(|p| index(p).expect("the chain's nodes are the system's")).collect();
    for &p in &point_nodes {
        if (system.nodes[p].ratio - 1.0).abs() > 1e-12 {
            return Err(Error::Input(format!(
                "the coupled 3D modes need the crankshaft at the reference speed: '{}' turns at {} x the reference; \
                 set [analysis] reference to a crank node",
                system.nodes[p].name, system.nodes[p].ratio
            )));
        }
    }
    // Frame node of each chain point: front, journal 1, pin 1, ..., journal n + 1, rear.
    let mut frame_points = vec![cf.front];
    for (j, &jn) in cf.journals.iter().enumerate() {
        frame_points.push(jn);
        if let Some(&p) = cf.pins.get(j) {
            frame_points.push(p);
        }
    }
    frame_points.push(cf.rear);
    let front_dof = system.nodes[point_nodes[0]].dof;
    let rear_dof = system.nodes[*point_nodes.last().unwrap()].dof;
    cf.attach([system.inertia[front_dof], system.inertia[rear_dof]], crank.attachments);
    if let Some(engine) = &system.engine {
        for (node, j) in engine.node_inertias() {
            // The con-rod and piston at the pin: a point mass with the engine's mean mechanism inertia
            // J = m R^2 about the axis (the torsional chain's value), the same in every direction.
            let Some(k) = point_nodes.iter().position(|&p| p == node).filter(|k| k % 2 == 0 && *k > 0) else {
                continue;
            };
            let throw = k / 2 - 1;
            let r = crank.throws[throw].radius;
            cf.frame.point_mass(cf.pins[throw], j / (r * r), [0.0; 3], [0.0; 3]);
        }
    }
    let mut crank_node = vec![None; system.nodes.len()];
    for (k, &p) in point_nodes.iter().enumerate() {
        crank_node[p] = Some(frame_points[k]);
    }
    let mut map: Vec<Option<usize>> = vec![None; system.dofs()];
    let mut frame = cf.frame.clone();
    for (k, &p) in point_nodes.iter().enumerate() {
        let is_pin = k % 2 == 0 && k > 0 && k < point_nodes.len() - 1;
        if !is_pin {
            map[system.nodes[p].dof] = Some(Frame::dof(frame_points[k], TWIST));
        }
    }
    let crank_dofs: Vec<usize> = point_nodes.iter().map(|&p| system.nodes[p].dof).collect();
    for d in 0..system.dofs() {
        if map[d].is_none() && !crank_dofs.contains(&d) {
            map[d] = Some(frame.first_extra() + frame.extra);
            frame.dof_masses.push((frame.first_extra() + frame.extra, system.inertia[d]));
            frame.extra += 1;
        }
    }
    let segments: Vec<String> = crank.segment_names();
    let mut spring_loss = vec![0.0; frame.springs.len()];
    let mut spring_element = vec![None; frame.springs.len()];
    for s in &system.springs {
        if segments.contains(&system.shaft_names[s.element]) {
            continue;
        }
        let mut dofs = [None, None];
        for (i, d) in s.dofs.iter().enumerate() {
            if let Some(d) = d {
                dofs[i] = Some(map[*d].ok_or_else(|| {
                    Error::Input(format!(
                        "'{}' attaches to a crank pin: the coupled 3D model joins the driveline at the journals \
                         and the ends only",
                        system.shaft_names[s.element]
                    ))
                })?);
            }
        }
        frame.springs.push(DofSpring { dofs, stiffness: s.stiffness, damping: s.damping });
        spring_loss.push(s.loss_factor);
        spring_element.push(Some(s.element));
    }
    for (d, &c) in system.damping.iter().enumerate() {
        // Absolute dampers of the driveline's nodes (and of the ends); a crank point's own share, if any,
        // stays with the chain.
        if let (Some(g), true) = (map[d], c > 0.0) {
            frame.springs.push(DofSpring { dofs: [Some(g), None], stiffness: 0.0, damping: c });
            spring_loss.push(0.0);
            spring_element.push(None);
        }
    }
    let beam_stiffness = cf
        .frame
        .beams
        .iter()
        .map(|b| {
            let (p1, p2) = (cf.frame.positions[b.nodes[0]], cf.frame.positions[b.nodes[1]]);
            frame::beam::global_matrices(&b.section, p1, p2, b.offsets, b.reference).0
        })
        .collect();
    Ok(Coupled { crank: cf, beam_stiffness, map, frame, crank_node, spring_loss, spring_element })
}

impl Coupled {
    /// The centrifugal load on the frame's DOFs per unit omega^2 (rad/s)^2, N s^2:
    /// M_crank r of the crank's own masses (webs, pins, counterweights; no rod, no end bodies) at their
    /// positions r off the axis, and m_rot R of each throw's rotating rod mass at its pin. The frame is
    /// written in the rotating crank frame, where this is a body force; it holds the mean load a rotating
    /// unbalance puts on the bearings (the stiffening it also causes is not modelled).
    pub fn centrifugal_load(&self, system: &System) -> Vec<f64> {
        let c = self;
        let crank = system.crankshaft.as_ref().expect("built");
        let mass = crank.frame().frame.mass_matrix();
        let positions = &c.frame.positions;
        let mut g = vec![0.0; c.frame.dofs()];
        for (i, slot) in g.iter_mut().enumerate().take(mass.nrows()) {
            *slot = (0..positions.len())
                .map(|p| mass[(i, 6 * p + 1)] * positions[p][1] + mass[(i, 6 * p + 2)] * positions[p][2])
                .sum();
        }
        if let Some(e) = &system.engine {
            let mut done: Vec<usize> = Vec::new();
            for &node in &e.spec().cylinders {
                let Some(k) = (0..crank.throw_count()).find(|&k| system.node_index(&crank.pin_name(k)) == Some(node))
                else {
                    continue;
                };
                let pin = c.crank.pins[k];
                if !done.contains(&pin) {
                    let p = positions[pin];
                    g[Frame::dof(pin, 1)] += e.spec().rotating_mass * p[1];
                    g[Frame::dof(pin, 2)] += e.spec().rotating_mass * p[2];
                    done.push(pin);
                }
            }
        }
        g
    }

    /// Per DOF of the torsional system its angle as a weighted sum of frame DOFs: a crank point on the
    /// axis its twist, a pin its tangential displacement over the radius, a driveline DOF itself. The same
    /// weights turn a torque on the DOF into frame loads (work-conjugate: a pin's torque T is the
    /// tangential force T / R).
    pub fn angle_weights(&self, system: &System) -> Vec<Vec<(usize, f64)>> {
        let mut out = vec![Vec::new(); system.dofs()];
        for (i, nd) in system.nodes.iter().enumerate() {
            out[nd.dof] = match self.crank_node[i] {
                Some(f) => {
                    let p = self.frame.positions[f];
                    let r2 = p[1] * p[1] + p[2] * p[2];
                    if r2 == 0.0 {
                        vec![(Frame::dof(f, crate::model::crankshaft::TWIST), 1.0)]
                    } else {
                        vec![(Frame::dof(f, 2), p[1] / r2), (Frame::dof(f, 1), -p[2] / r2)]
                    }
                }
                None => self.map[nd.dof].map(|g| vec![(g, 1.0)]).unwrap_or_default(),
            };
        }
        out
    }

    /// The boundary DOFs of a Craig-Bampton reduction: every DOF of the journal centres (the bearings),
    /// the pins (the loads), the front and rear (the attachments), and every DOF of the driveline.
    pub fn boundary_dofs(&self) -> Vec<usize> {
        let mut nodes: Vec<usize> = self.crank.journals.iter().chain(&self.crank.pins).copied().collect();
        nodes.extend([self.crank.front, self.crank.rear]);
        nodes.sort_unstable();
        let mut out: Vec<usize> = nodes.iter().flat_map(|&n| (0..6).map(move |k| Frame::dof(n, k))).collect();
        out.extend(self.frame.first_extra()..self.frame.dofs());
        out
    }
}

fn crank_node_index(system: &System, inertia: usize) -> Result<usize, Error> {
    system
        .nodes
        .iter()
        .position(|n| n.inertia_index == Some(inertia))
        .ok_or_else(|| Error::Input("the crankshaft's front or rear is not a node of the system".into()))
}

/// The frame's static operator with the twist held at the rear (where the driveline takes the mean
/// torque), factored: what the static bearing loads solve with. A ring that nothing holds statically (a
/// viscous damper's, a pendulum's: no spring to the hub) carries no static load and is held in place.
///
/// # Errors
/// [`Error::Analysis`] when the frame is not held statically.
pub(crate) fn held_static(c: &Coupled) -> Result<faer::linalg::solvers::Llt<f64>, Error> {
    let n = c.frame.dofs();
    let mut k = c.frame.stiffness_matrix();
    let hold = (0..n).map(|i| k[(i, i)]).fold(0.0, f64::max);
    let rear = Frame::dof(c.crank.rear, TWIST);
    k[(rear, rear)] += hold;
    for i in 0..n {
        if k[(i, i)] == 0.0 {
            k[(i, i)] = hold;
        }
    }
    k.llt(faer::Side::Lower).map_err(|_| Error::Analysis("the crankshaft frame is not held statically".into()))
}

/// The coupled modes of `system` (see the module documentation).
///
/// # Errors
/// As [`build`]; [`Error::Analysis`] when the eigen solver fails.
pub fn modes(system: &System, options: &ModalOptions) -> Result<Modes, Error> {
    if !matches!(options.method, Method::Auto | Method::Dense) {
        let method = format!("{:?}", options.method).to_lowercase();
        return Err(Error::Input(format!(
            "the coupled 3D modes of a [crankshaft] are solved densely; the {method} solver applies to its torsional \
             chain (--torsional)"
        )));
    }
    let c = build(system)?;
    let k = c.frame.stiffness_matrix();
    let m = c.frame.mass_matrix();
    let (vals, shapes) = frame::eigen(&k, &m)
        .ok_or_else(|| Error::Analysis("the coupled crankshaft model has no positive-definite mass matrix".into()))?;
    let n = c.frame.dofs();
    // Rigid-body modes: as many as the torsional system has free components (the frame's bearings hold
    // every other motion); their eigenvalues are zero to rounding.
    let rigid = system.topology.grounded.iter().filter(|g| !**g).count();
    let scale = vals.iter().copied().filter(|v| v.is_finite()).fold(0.0, f64::max).max(1.0);
    let sparse = Sparse::of(&m);
    let mut out = Vec::new();
    for j in 0..n {
        let lambda = vals[j];
        if !lambda.is_finite() {
            break;
        }
        let x: Vec<f64> = (0..n).map(|i| shapes[(i, j)]).collect();
        let rigid_body = j < rigid && lambda.abs() < 1e-9 * scale;
        let f = if rigid_body { 0.0 } else { lambda.max(0.0).sqrt() / (2.0 * std::f64::consts::PI) };
        if options.max_frequency_hz.is_some_and(|fmax| f > fmax) {
            break;
        }
        out.push(mode(system, &c, &sparse, &x, f, rigid_body));
        if options.max_modes.is_some_and(|k| out.len() >= k) {
            break;
        }
    }
    let mut elastic = 0;
    for (i, md) in out.iter_mut().enumerate() {
        md.index = i;
        elastic += usize::from(!md.rigid_body);
        md.number = if md.rigid_body { 0 } else { elastic };
    }
    let notes = vec![format!(
        "coupled torsion, bending and axial modes of the crankshaft '{}' as a 3D frame ({} DOFs with the driveline); \
         shapes are angles about the axis, `kind` the direction with most kinetic energy; damped frequencies not \
         computed for the 3D model",
        system.crankshaft.as_ref().map_or("", |c| c.name.as_str()),
        n
    )];
    Ok(super::labelled(
        system,
        Modes {
            nodes: system.nodes.iter().map(|n| n.name.clone()).collect(),
            shafts: system.shaft_names.clone(),
            reference: system.nodes[system.reference].name.clone(),
            method: Method::Dense,
            modes: out,
            notes,
        },
    ))
}

fn mode(system: &System, c: &Coupled, m: &Sparse, x: &[f64], frequency_hz: f64, rigid_body: bool) -> Mode {
    let angle = |node: usize| -> f64 {
        match c.crank_node[node] {
            Some(f) => c.crank.angle(x, f),
            None => {
                let nd = &system.nodes[node];
                nd.ratio * c.map[nd.dof].map_or(0.0, |g| x[g])
            }
        }
    };
    let mut shape: Vec<f64> = (0..system.nodes.len()).map(angle).collect();
    let dof_shape: Vec<f64> = {
        let mut d = vec![0.0; system.dofs()];
        for (i, nd) in system.nodes.iter().enumerate() {
            d[nd.dof] = shape[i] / nd.ratio;
        }
        d
    };
    let big = shape.iter().fold(0.0_f64, |a, v| if v.abs() > a.abs() * (1.0 + 1e-12) { *v } else { a });
    if big != 0.0 {
        shape.iter_mut().for_each(|v| *v /= big);
    }
    let mx = m.times(x);
    let direction = direction_energy(c, &mx, x);
    let kinetic = kinetic_by_node(system, c, &mx, x);
    let strain = if rigid_body { vec![0.0; system.shaft_names.len()] } else { strain_by_shaft(system, c, x) };
    Mode {
        index: 0,
        number: 0,
        frequency_hz,
        rigid_body,
        shape,
        kinetic_energy: kinetic,
        strain_energy: strain,
        damped_frequency_hz: None,
        damping_ratio: None,
        dof_shape,
        direction_energy: Some(direction),
        kind: Some(if rigid_body { ModeKind::Torsion } else { direction.kind() }),
        label: String::new(),
        nodes_in: Vec::new(),
    }
}

/// The row split x_i (M x)_i of the kinetic energy into torsion, bending and axial, in each node's
/// cylindrical basis (axial; radial and tangential translation; rotation about the axis and about the
/// two others); the extra DOFs are torsion.
fn direction_energy(c: &Coupled, mx: &[f64], x: &[f64]) -> DirectionEnergy {
    let (mut t, mut b, mut a) = (0.0, 0.0, 0.0);
    for (i, p) in c.frame.positions.iter().enumerate() {
        let d = 6 * i;
        a += x[d] * mx[d];
        t += x[d + 3] * mx[d + 3];
        b += x[d + 4] * mx[d + 4] + x[d + 5] * mx[d + 5];
        let r = (p[1] * p[1] + p[2] * p[2]).sqrt();
        if r > 0.0 {
            let et = [-p[2] / r, p[1] / r];
            let (ut, ft) = (x[d + 1] * et[0] + x[d + 2] * et[1], mx[d + 1] * et[0] + mx[d + 2] * et[1]);
            let (ur, fr) = (x[d + 1] * et[1] - x[d + 2] * et[0], mx[d + 1] * et[1] - mx[d + 2] * et[0]);
            t += ut * ft;
            b += ur * fr;
        } else {
            b += x[d + 1] * mx[d + 1] + x[d + 2] * mx[d + 2];
        }
    }
    for d in c.frame.first_extra()..x.len() {
        t += x[d] * mx[d];
    }
    let (t, b, a) = (t.max(0.0), b.max(0.0), a.max(0.0));
    let total = (t + b + a).max(f64::MIN_POSITIVE);
    DirectionEnergy { torsion: t / total, bending: b / total, axial: a / total }
}

/// Kinetic energy per system node: the row-split x_i (M x)_i of the frame nodes lumped to their chain
/// point (the end nodes to the front and rear bodies), the torsional DOFs' J (n phi)^2 for the rest.
fn kinetic_by_node(system: &System, c: &Coupled, mx: &[f64], x: &[f64]) -> Vec<f64> {
    let mut by_frame_node = vec![0.0; c.frame.positions.len()];
    for i in 0..c.frame.first_extra() {
        by_frame_node[i / 6] += x[i] * mx[i];
    }
    // Frame node -> system node: chain points own their frame node; every other frame node lumps to the
    // chain point the crank's lumping gives it, the end nodes to the bodies.
    let mut point_of_frame_node: Vec<Option<usize>> = vec![None; c.frame.positions.len()];
    let mut node_of_point = Vec::new();
    for (sys, f) in c.crank_node.iter().enumerate() {
        if let Some(f) = f {
            point_of_frame_node[*f] = Some(sys);
            node_of_point.push((*f, sys));
        }
    }
    let mut out = vec![0.0; system.nodes.len()];
    let crank_points: Vec<usize> = {
        // System node of each chain point index, in chain order (front, journal 1, pin 1, ..., rear).
        let crank = system.crankshaft.as_ref().expect("coupled");
        let front = &system.nodes[c.crank_node.iter().position(|f| *f == Some(c.crank.front)).unwrap()].name;
        let rear = &system.nodes[c.crank_node.iter().position(|f| *f == Some(c.crank.rear)).unwrap()].name;
        crank.point_names(front, rear).iter().map(|p| system.node_index(p).unwrap()).collect()
    };
    for (f, e) in by_frame_node.iter().enumerate() {
        let sys = match point_of_frame_node[f] {
            Some(s) => s,
            None => crank_points[c.crank.lump[f]],
        };
        out[sys] += e.max(0.0);
    }
    for (i, nd) in system.nodes.iter().enumerate() {
        if c.crank_node[i].is_none() {
            let v = c.map[nd.dof].map_or(0.0, |g| x[g]) * nd.ratio;
            out[i] += nd.inertia * v * v;
        }
    }
    super::normalise_shares(&mut out);
    out
}

/// Strain energy per system shaft: the crank's beams by their chain segment, the driveline's springs as
/// in the torsional model; the bearings' share is left out.
fn strain_by_shaft(system: &System, c: &Coupled, x: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; system.shaft_names.len()];
    let crank = system.crankshaft.as_ref().expect("coupled");
    let segment_shaft: Vec<Option<usize>> =
        crank.segment_names().iter().map(|s| system.shaft_names.iter().position(|n| n == s)).collect();
    for (bi, b) in c.crank.frame.beams.iter().enumerate() {
        let k = &c.beam_stiffness[bi];
        let idx = |i: usize| 6 * b.nodes[i / 6] + i % 6;
        let mut e = 0.0;
        for i in 0..12 {
            for j in 0..12 {
                e += x[idx(i)] * k[i][j] * x[idx(j)];
            }
        }
        if let Some(s) = segment_shaft[c.crank.segment[bi]] {
            out[s] += e.max(0.0);
        }
    }
    let segments = crank.segment_names();
    for s in &system.springs {
        if segments.contains(&system.shaft_names[s.element]) {
            continue;
        }
        let at = |d: Option<usize>| d.and_then(|d| c.map[d]).map_or(0.0, |g| x[g]);
        out[s.element] += s.stiffness * (at(s.dofs[0]) - at(s.dofs[1])).powi(2);
    }
    super::normalise_shares(&mut out);
    out
}
