//! The set-up of a time-domain run: everything built from the spec before the initial state, and every
//! check of the spec against the system that it meets on the way.

use crate::error::Error;
use crate::model::CouplingDamping;
use crate::places::Places;
use crate::system::System;
use crate::tree::GROUND;

use super::forces::{Cylinders, Forces, Harmonic, NodeLoad};
use super::kernel::{Element, Structure};
use super::nonlinear::{Controller, Link, LinkLaw, Nonlinear};
use super::record::{self, Output};
use super::spec::{check_control, check_law, check_spec, check_torque_law};
use super::{Hysteresis, SimulationSpec, SpeedLaw};

/// An ideal drive resolved to its DOF: (node index, DOF, speed ratio, law).
pub(super) type IdealDrive = (usize, usize, f64, SpeedLaw);

/// The reference frequencies of the equivalent viscous damping that replaces loss factors.
pub(super) struct LossFrequencies {
    /// Per element of `system.shaft_names`, rad/s; `None` leaves its loss factor out.
    pub per_element: Vec<Option<f64>>,
    /// The one frequency that serves every element, rad/s, when the spec asks for one.
    pub single: Option<f64>,
    /// (name, rad/s) of each shaft, damper or coupling with a loss factor and a frequency.
    pub used: Vec<(String, f64)>,
}

impl LossFrequencies {
    /// As `spec.hysteresis` says; costs a modal analysis (up to 60 modes) when the system has loss factors
    /// and the frequency comes from its modes.
    ///
    /// # Errors
    /// Those of [`crate::modal::modes`].
    fn new(system: &System, spec: &SimulationSpec) -> Result<LossFrequencies, Error> {
        let mut per_element: Vec<Option<f64>> = vec![None; system.shaft_names.len()];
        let mut single = None;
        if system.springs.iter().any(|s| s.loss_factor > 0.0) {
            match spec.hysteresis {
                Hysteresis::Ignore => {}
                Hysteresis::Frequency(w) => single = Some(w),
                Hysteresis::FirstMode => single = first_elastic_frequency(system)?,
                Hysteresis::PerElement => per_element = element_frequencies(system)?,
            }
            if let Some(w) = single {
                per_element.iter_mut().for_each(|x| *x = Some(w));
            }
        }
        let mut lossy: Vec<usize> = system.springs.iter().filter(|s| s.loss_factor > 0.0).map(|s| s.element).collect();
        lossy.dedup();
        let used = lossy.iter().filter_map(|&i| per_element[i].map(|w| (system.shaft_names[i].clone(), w))).collect();
        Ok(LossFrequencies { per_element, single, used })
    }

    /// No frequencies: loss factors left out. Enough to check a spec, whose errors do not depend on them.
    fn none(system: &System) -> LossFrequencies {
        LossFrequencies { per_element: vec![None; system.shaft_names.len()], single: None, used: Vec::new() }
    }

    /// The note that says how loss factors were treated, if the system has any.
    fn note(&self, system: &System) -> Option<String> {
        if !system.springs.iter().any(|s| s.loss_factor > 0.0) {
            return None;
        }
        if self.used.is_empty() {
            return Some("loss factors left out (no elastic mode or hysteresis = ignore)".into());
        }
        let list: Vec<String> =
            self.used.iter().map(|(n, w)| format!("{n} {:.4} Hz", w / (2.0 * std::f64::consts::PI))).collect();
        Some(format!("loss factors as equivalent viscous damping c = eta k / w_ref, w_ref: {}", list.join(", ")))
    }
}

/// What a run is made of, before its initial state: the structure, the drives, the torques and the
/// outputs, all resolved to DOFs.
pub(super) struct Setup<'s> {
    /// Remarks for [`super::Traces::notes`], in the order met.
    pub notes: Vec<String>,
    pub loss: LossFrequencies,
    /// The linear elements, aligned with `system.springs` (couplings are empty here, links in `nl`).
    pub elements: Vec<Element>,
    pub structure: Structure,
    /// Couplings and speed controllers.
    pub nl: Nonlinear,
    /// Per DOF: held by an ideal drive.
    pub fixed: Vec<bool>,
    /// Per DOF: no inertia (static equations).
    pub massless: Vec<bool>,
    pub drives: Vec<IdealDrive>,
    /// Per spec drive: `Ok(index into drives)` or `Err(index into nl.controllers)`.
    pub reaction_of: Vec<Result<usize, usize>>,
    pub forces: Forces<'s>,
    /// Whether each step iterates (state-dependent torques or nonlinear elements).
    pub iterate: bool,
    /// The recorded outputs, in the order of `spec.record`.
    pub outputs: Vec<Output>,
}

impl<'s> Setup<'s> {
    /// Checks `spec` and builds the run on `system`. Cost: O(N + outputs + table lengths), plus a modal
    /// analysis for loss factors with a modal reference frequency.
    ///
    /// # Errors
    /// [`Error::Input`] for a bad spec (see [`super::simulate_with_progress`]); those of the modal analysis.
    pub fn new(system: &'s System, spec: &SimulationSpec) -> Result<Setup<'s>, Error> {
        check_spec(spec)?;
        let loss = LossFrequencies::new(system, spec)?;
        Setup::with_loss(system, spec, loss)
    }

    /// As [`Setup::new`] without the loss-factor frequencies (no modal analysis), for a check of the spec:
    /// the same errors of the spec, in the same order.
    pub fn for_check(system: &'s System, spec: &SimulationSpec) -> Result<Setup<'s>, Error> {
        check_spec(spec)?;
        Setup::with_loss(system, spec, LossFrequencies::none(system))
    }

    fn with_loss(system: &'s System, spec: &SimulationSpec, loss: LossFrequencies) -> Result<Setup<'s>, Error> {
        let n = system.dofs();
        let mut notes: Vec<String> = loss.note(system).into_iter().collect();
        if system.modal_damping > 0.0 {
            notes.push("modal damping ([damping] modal_ratio) is not applied in the time domain".into());
        }
        let mut nl = Nonlinear::default();
        let elements = elements(system, &loss.per_element, &mut nl.links);
        // The system's forest holds the links: couplings are springs there.
        let structure = Structure::on_forest(
            system.inertia.clone(),
            system.damping.clone(),
            elements.clone(),
            system.forest.clone(),
        );
        if !structure.is_tree() {
            notes.push("the elements form a loop: dense effective stiffness, O(N^2) per step".into());
        }
        let (fixed, drives, reaction_of) = drives(system, spec, &mut nl.controllers)?;
        let forces = forces(system, spec)?;
        let iterate = forces.state_dependent() || !nl.is_empty();
        let outputs = outputs(system, spec, &elements)?;
        let massless = (0..n).map(|i| structure.inertia[i] == 0.0).collect();
        Ok(Setup {
            notes,
            loss,
            elements,
            structure,
            nl,
            fixed,
            massless,
            drives,
            reaction_of,
            forces,
            iterate,
            outputs,
        })
    }
}

/// The index of node `name`.
///
/// # Errors
/// [`Error::Input`] "`what`: unknown node" when there is none.
pub(super) fn node(system: &System, name: &str, what: &str) -> Result<usize, Error> {
    system.node_index(name).ok_or_else(|| Error::Input(format!("{what}: unknown node '{name}'")))
}

/// The linear elements aligned with `system.springs`, with loss factors as equivalent viscous damping at
/// `w_ref` (per element of `system.shaft_names`). Couplings become `links` with their true
/// characteristic; their linear element stays empty (it keeps the alignment with `system.springs`).
fn elements(system: &System, w_ref: &[Option<f64>], links: &mut Vec<Link>) -> Vec<Element> {
    let dof_of = |x: Option<usize>| x.map_or(GROUND, |i| system.nodes[i].dof);
    system
        .springs
        .iter()
        .map(|s| {
            let (a, b) = (dof_of(s.nodes[0]), dof_of(s.nodes[1]));
            let w = w_ref[s.element];
            if let Some(coupling) = system.elements[s.element].coupling() {
                links.push(link(coupling, a, b, s.ratio, w));
                return Element { a, b, k: 0.0, c: 0.0 };
            }
            if let Some(crate::system::SpringLaw::Centrifugal { kappa }) = s.law {
                // The damping in the link's own frame, as a coupling's is given.
                let c = CouplingDamping::Constant(s.damping / (s.ratio * s.ratio));
                links.push(Link::new(a, b, s.ratio, LinkLaw::Centrifugal { kappa }, c, None));
                return Element { a, b, k: 0.0, c: 0.0 };
            }
            Element { a, b, k: s.stiffness, c: s.damping + w.map_or(0.0, |w| s.loss_factor * s.stiffness / w) }
        })
        .collect()
}

/// The drives: ideal ones are constraints (their DOFs `fixed`), controlled ones torques (pushed to
/// `controllers`). Returns (fixed per DOF, the ideal drives, per spec drive where its reaction is).
///
/// # Errors
/// [`Error::Input`] for an unknown node, a bad law or controller, two drives on one DOF.
#[allow(clippy::type_complexity)]
fn drives(
    system: &System,
    spec: &SimulationSpec,
    controllers: &mut Vec<Controller>,
) -> Result<(Vec<bool>, Vec<IdealDrive>, Vec<Result<usize, usize>>), Error> {
    let n = system.dofs();
    let mut fixed = vec![false; n];
    let mut driven = vec![false; n];
    let mut drives = Vec::new();
    let mut reaction_of = Vec::new();
    for d in &spec.drives {
        let i = node(system, &d.node, "drive")?;
        check_law(&d.law, &d.node)?;
        let nd = &system.nodes[i];
        if driven[nd.dof] {
            return Err(Error::Input(format!(
                "drive at '{}': its node already turns with another drive (one DOF, rigid gears)",
                d.node
            )));
        }
        driven[nd.dof] = true;
        match d.control {
            None => {
                fixed[nd.dof] = true;
                reaction_of.push(Ok(drives.len()));
                drives.push((i, nd.dof, nd.ratio, d.law.clone()));
            }
            Some(c) => {
                check_control(&c, &d.node)?;
                reaction_of.push(Err(controllers.len()));
                let (kp, ki) = (c.proportional_gain, c.integral_gain);
                controllers.push(Controller::new(nd.dof, nd.ratio, d.law.clone(), kp, ki, c.torque_limit));
            }
        }
    }
    Ok((fixed, drives, reaction_of))
}

/// The external torques: the spec's loads, the `[[excitation]]` sources and the engine's cylinders.
///
/// # Errors
/// [`Error::Input`] for an unknown node, a bad torque law, an engine the model lacks or bad engine options.
fn forces<'s>(system: &'s System, spec: &SimulationSpec) -> Result<Forces<'s>, Error> {
    let mut loads = Vec::new();
    for t in &spec.torques {
        let i = node(system, &t.node, "torque")?;
        check_torque_law(&t.law, &t.node)?;
        let (dof, ratio) = (system.nodes[i].dof, system.nodes[i].ratio);
        loads.push(NodeLoad { dof, ratio, law: t.law.clone(), hint: Default::default() });
    }
    let harmonics = if spec.excitations {
        system
            .sources()
            .iter()
            .map(|s| Harmonic { dof: system.nodes[s.at].dof, ratio: system.nodes[s.at].ratio, source: s.clone() })
            .collect()
    } else {
        Vec::new()
    };
    let cylinders = match (&spec.engine, &system.engine) {
        (None, _) => None,
        (Some(_), None) => return Err(Error::Input("engine torque asked for, but the model has no [engine]".into())),
        (Some(opts), Some(engine)) => {
            engine.check_options(opts)?;
            let nodes = engine.cylinder_nodes().iter().map(|&i| (system.nodes[i].dof, system.nodes[i].ratio)).collect();
            Some(Cylinders { engine, options: *opts, nodes })
        }
    };
    Ok(Forces { loads, harmonics, cylinders })
}

/// The recorded outputs, selected from the place catalogue by `spec.record`, and the check that every
/// compared trace is among them and `compare_from` lies in the run.
///
/// # Errors
/// [`Error::Input`] for an unknown record name or place, a compared trace not recorded, a bad
/// `compare_from`.
fn outputs(system: &System, spec: &SimulationSpec, elements: &[Element]) -> Result<Vec<Output>, Error> {
    let drive_nodes: Vec<usize> = spec.drives.iter().filter_map(|d| system.node_index(&d.node)).collect();
    let outputs =
        record::select(record::all_outputs(system, &Places::new(system), elements, &drive_nodes), &spec.record)?;
    for name in spec.compare.iter().flat_map(|(a, b)| [a, b]) {
        let recorded = name
            .split_once('@')
            .is_some_and(|(q, at)| outputs.iter().any(|o| o.quantity == q.trim() && o.at == at.trim()));
        if !recorded {
            return Err(Error::Input(format!("compare: '{name}' is not recorded; add it to record")));
        }
    }
    if !(spec.compare_from >= 0.0 && spec.compare_from < spec.duration) {
        return Err(Error::Input(format!(
            "compare_from must be in [0, duration), got {} s for a duration of {} s",
            spec.compare_from, spec.duration
        )));
    }
    Ok(outputs)
}

/// The time-domain element of a coupling between DOFs `a`, `b` (frame ratio `r`); loss factors become
/// c = eta k_t / w_ref (left out without a reference frequency).
fn link(c: &crate::model::Coupling, a: usize, b: usize, r: f64, w_ref: Option<f64>) -> Link {
    use crate::model::CouplingLaw;
    let law = match (&c.law, c.characteristic()) {
        (CouplingLaw::Clutch { stiffness, capacity, engagement }, _) => {
            LinkLaw::Clutch { stiffness: *stiffness, capacity: *capacity, engagement: *engagement }
        }
        (_, Some(ch)) => LinkLaw::Elastic(ch),
        (_, None) => unreachable!("every coupling but the clutch has a characteristic"),
    };
    let gap = match c.law {
        CouplingLaw::Backlash { backlash, .. } => Some(backlash),
        _ => None,
    };
    let mut l = Link::new(a, b, r, law, c.damping.clone(), gap);
    l.hysteresis = w_ref.map_or(0.0, |w| c.loss_factor / w);
    l
}

/// Per shaft, damper and coupling (index of `system.shaft_names`): the natural frequency (rad/s) of the
/// lowest elastic mode in which it holds at least 10 % of the strain energy, else of the mode of its largest
/// share; `None` without elastic modes. Modes up to the 60th are looked at (the lowest ones matter).
fn element_frequencies(system: &System) -> Result<Vec<Option<f64>>, Error> {
    let opts = crate::modal::ModalOptions { max_modes: Some(60), skip_damped: true, ..Default::default() };
    let modes = crate::modal::modes(system, &opts)?;
    let elastic: Vec<&crate::modal::Mode> = modes.modes.iter().filter(|m| !m.rigid_body).collect();
    Ok((0..system.shaft_names.len())
        .map(|i| {
            let w = |m: &crate::modal::Mode| 2.0 * std::f64::consts::PI * m.frequency_hz;
            elastic.iter().find(|m| m.strain_energy[i] >= 0.1).map(|m| w(m)).or_else(|| {
                elastic.iter().max_by(|a, b| a.strain_energy[i].total_cmp(&b.strain_energy[i])).map(|m| w(m))
            })
        })
        .collect())
}

/// The lowest nonzero natural frequency, rad/s; `None` when there is no elastic mode.
fn first_elastic_frequency(system: &System) -> Result<Option<f64>, Error> {
    let rigid = system.topology.grounded.iter().filter(|g| !**g).count();
    let opts = crate::modal::ModalOptions { max_modes: Some(rigid + 1), ..Default::default() };
    let modes = crate::modal::modes(system, &opts)?;
    Ok(modes.modes.iter().find(|m| !m.rigid_body).map(|m| 2.0 * std::f64::consts::PI * m.frequency_hz))
}
