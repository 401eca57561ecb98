//! Damper design: the ring inertia, stiffness and damping of one `[[damper]]` that minimise the largest
//! synthesised value of an objective (a twist, a shaft's stress or torque) over a speed range, subject to
//! the damper's heat limit (`power_allowed`).
//!
//! Method (docs/tuning.md): (1) the objective over the speeds as modelled. (2) Den Hartog's optimum for the
//! mode the damper works on in the system without it (of the modes that move its hub, the one nearest the
//! dominant frequency at the objective's peak): with the mass-normalised mode phi, the modal inertia at
//! the hub is J_m = 1 / phi_hub^2 and mu = J_ring / J_m; a tuned damper gets f = 1 / (1 + mu) of the mode
//! (k = J_ring (f w_n)^2) and c = 2 J_ring w_n sqrt(3 mu / (8 (1 + mu)^3)), a viscous one
//! c = 2 J_ring w_n / sqrt(2 (1 + mu)(2 + mu)). (3) Nelder-Mead (argmin) on the logarithms of the free
//! parameters minimises the largest value over the speeds, times (1 + 10 x the relative excess) where
//! the damper's mean power exceeds its `power_allowed`; the ring inertia stays within `ring_range` of the
//! model's. The rubber's loss factor is kept; `damping` is the viscous coefficient.
//!
//! Cost: one assembly and forced sweep of the objective's places per evaluation (a few hundred).

use argmin::core::{CostFunction, Executor, State};
use argmin::solver::neldermead::NelderMead;
use serde::Serialize;

use crate::error::Error;
use crate::forced::{ForcedOptions, OrderKey};
use crate::model::{DamperKind, Model};
use crate::study::Study;

/// What the damper should keep small.
#[derive(Clone, Debug, PartialEq)]
pub enum Objective {
    /// The twist between two nodes (`twist:pulley:flywheel`), rad.
    Twist(String, String),
    /// The largest stress in a shaft's elements (`stress:crank_12`), Pa.
    Stress(String),
    /// The largest torque in a shaft's elements, a damper or a coupling (`torque:nose`), N m.
    Torque(String),
}

impl Objective {
    /// Reads `twist:A:B`, `stress:SHAFT` or `torque:SHAFT`.
    ///
    /// # Errors
    /// A message with the accepted forms.
    pub fn parse(text: &str) -> Result<Objective, String> {
        let parts: Vec<&str> = text.split(':').map(str::trim).collect();
        match parts.as_slice() {
            ["twist", a, b] if !a.is_empty() && !b.is_empty() => Ok(Objective::Twist(a.to_string(), b.to_string())),
            ["stress", s] if !s.is_empty() => Ok(Objective::Stress(s.to_string())),
            ["torque", s] if !s.is_empty() => Ok(Objective::Torque(s.to_string())),
            _ => Err(format!("'{text}': expected twist:<node>:<node>, stress:<shaft> or torque:<shaft>")),
        }
    }

    /// As written: `twist:a:b`, `stress:s`, `torque:s`.
    pub fn name(&self) -> String {
        match self {
            Objective::Twist(a, b) => format!("twist:{a}:{b}"),
            Objective::Stress(s) => format!("stress:{s}"),
            Objective::Torque(s) => format!("torque:{s}"),
        }
    }

    /// The `(quantity, place)` outputs whose largest value is the objective.
    fn places(&self, model: &Model) -> (&'static str, Vec<String>) {
        let elements = |s: &str| match model.shafts.iter().find(|x| x.name == s) {
            Some(sh) if sh.segments > 1 => (1..=sh.segments).map(|k| format!("{s}/{k}")).collect(),
            _ => vec![s.to_string()],
        };
        match self {
            Objective::Twist(a, b) => ("twist", vec![format!("{a}-{b}")]),
            Objective::Stress(s) => ("stress", elements(s)),
            Objective::Torque(s) => ("torque", elements(s)),
        }
    }
}

/// A damper parameter the design may change.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TuneParameter {
    /// The ring's inertia, kg m^2.
    RingInertia,
    /// The spring between ring and hub, N m/rad (tuned dampers).
    Stiffness,
    /// The viscous coefficient between ring and hub, N m s/rad.
    Damping,
}

impl TuneParameter {
    /// Reads `ring_inertia`, `stiffness` or `damping`.
    ///
    /// # Errors
    /// A message listing the three.
    pub fn parse(text: &str) -> Result<TuneParameter, String> {
        match text.trim() {
            "ring_inertia" => Ok(TuneParameter::RingInertia),
            "stiffness" => Ok(TuneParameter::Stiffness),
            "damping" => Ok(TuneParameter::Damping),
            other => Err(format!("'{other}': expected ring_inertia, stiffness or damping")),
        }
    }
}

/// What `holzer tune` is asked.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct TuneOptions {
    /// The damper's name.
    pub damper: String,
    /// What it should keep small.
    pub objective: Objective,
    /// Speeds (rpm) and orders of the sweep; the torsional chain always (a `[crankshaft]`'s 3D frame is
    /// checked afterwards with `holzer forced`).
    pub forced: ForcedOptions,
    /// Parameters held at the model's values.
    pub keep: Vec<TuneParameter>,
    /// The ring inertia's bounds as factors of the model's (default 0.5 .. 2).
    pub ring_range: (f64, f64),
    /// Most Nelder-Mead iterations.
    pub max_iterations: u64,
}

impl TuneOptions {
    /// Tune `damper` against `objective` over the speeds of `forced`.
    pub fn new(damper: &str, objective: Objective, forced: ForcedOptions) -> TuneOptions {
        TuneOptions {
            damper: damper.to_string(),
            objective,
            forced,
            keep: Vec::new(),
            ring_range: (0.5, 2.0),
            max_iterations: 400,
        }
    }
}

/// A damper's three parameters, SI.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct DamperParameters {
    /// kg m^2.
    pub ring_inertia: f64,
    /// N m/rad; `None` for a viscous damper.
    pub stiffness: Option<f64>,
    /// N m s/rad.
    pub damping: f64,
}

/// The largest value of the objective over the speeds and where it is.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Peak {
    /// In the objective's unit.
    pub peak: f64,
    /// rpm of the reference.
    pub speed_rpm: f64,
}

/// The design and the objective before and after.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TuneResult {
    /// The damper's name.
    pub damper: String,
    /// As written (`twist:pulley:flywheel`).
    pub objective: String,
    /// rad, Pa or N m.
    pub unit: &'static str,
    /// The parameters found.
    pub parameters: DamperParameters,
    /// The model's.
    pub initial: DamperParameters,
    /// Den Hartog's optimum the search started from.
    pub den_hartog: DamperParameters,
    /// The mode it was tuned to (without the damper), Hz, and the mass ratio mu = J_ring / J_modal.
    pub mode_hz: f64,
    /// mu at the model's ring inertia.
    pub mass_ratio: f64,
    /// As modelled.
    pub before: Peak,
    /// With the parameters found.
    pub after: Peak,
    /// The speeds, rpm, and the objective over them before and after.
    pub speeds_rpm: Vec<f64>,
    /// Before, aligned with `speeds_rpm`.
    pub before_values: Vec<f64>,
    /// After, aligned with `speeds_rpm`.
    pub after_values: Vec<f64>,
    /// The damper's largest mean power after, W, and its allowed power (when given).
    pub damper_power_w: f64,
    /// `power_allowed`, W.
    pub power_allowed_w: Option<f64>,
    /// Cost evaluations of the search.
    pub evaluations: u64,
    /// What to know about the design (a ring inertia at a bound of `--ring-range`, the peak at an end of
    /// the speed range).
    pub notes: Vec<String>,
}

/// The objective over the speeds for one model.
struct Curve {
    speeds: Vec<f64>,
    values: Vec<f64>,
    /// Frequency of the largest order of the objective at each speed, Hz.
    dominant_hz: Vec<f64>,
    /// The damper's mean power at each speed, W.
    power: Vec<f64>,
    /// The lowest and highest excitation frequency of the sweep, Hz.
    band: (f64, f64),
}

/// What every evaluation shares.
struct Problem<'a> {
    base: &'a Model,
    reference: String,
    damper: usize,
    options: &'a TuneOptions,
    /// Free parameters and their values at z = 0.
    free: Vec<(TuneParameter, f64)>,
    fixed: DamperParameters,
    power_allowed: Option<f64>,
    /// Cost evaluations so far.
    evaluations: std::cell::Cell<u64>,
}

impl Problem<'_> {
    fn model(&self, p: DamperParameters) -> Model {
        let mut m = self.base.clone();
        let d = &mut m.dampers[self.damper];
        d.ring_inertia = p.ring_inertia;
        d.stiffness = p.stiffness.unwrap_or(0.0);
        d.damping = p.damping;
        m
    }

    fn curve(&self, model: Model) -> Result<Curve, Error> {
        let name = self.base.dampers[self.damper].name.clone();
        let (quantity, places) = self.options.objective.places(&model);
        let mut o = self.options.forced.clone();
        o.torsional_only = true;
        if let Objective::Twist(a, b) = &self.options.objective {
            o.twists.push((a.clone(), b.clone()));
        }
        let mut only: Vec<(String, String)> = places.iter().map(|p| (quantity.to_string(), p.clone())).collect();
        only.push(("damper_power".into(), name.clone()));
        o.only = Some(only);
        let r = Study::new(model, Some(&self.reference))?.forced(&o)?;
        let n = r.speeds_rpm.len();
        let (mut values, mut dominant_hz) = (vec![0.0; n], vec![0.0; n]);
        let mut found = false;
        for s in r.series.iter().filter(|s| s.quantity == quantity && places.contains(&s.at)) {
            found |= s.order == OrderKey::Synthesis;
            for i in 0..n {
                match s.order {
                    OrderKey::Synthesis => values[i] = f64::max(values[i], s.values[i]),
                    OrderKey::Order(q) => {
                        let best = r
                            .series
                            .iter()
                            .filter(|t| t.quantity == quantity && t.at == s.at && t.order != OrderKey::Synthesis)
                            .all(|t| t.values[i] <= s.values[i]);
                        if best {
                            dominant_hz[i] = q * r.speeds_rpm[i] / 60.0;
                        }
                    }
                }
            }
        }
        if !found {
            return Err(Error::Input(format!(
                "objective {}: no {quantity} at {} in the forced response",
                self.options.objective.name(),
                places.join(", ")
            )));
        }
        let power = r.find("damper_power", &name, OrderKey::Synthesis).map_or(vec![0.0; n], |s| s.values.clone());
        let (lo, hi) = r.orders.iter().fold((f64::INFINITY, 0.0_f64), |(a, b), q| (a.min(*q), b.max(*q)));
        let (n0, n1) = (r.speeds_rpm.first().copied().unwrap_or(0.0), r.speeds_rpm.last().copied().unwrap_or(0.0));
        let band = (lo * n0.min(n1) / 60.0, hi * n0.max(n1) / 60.0);
        Ok(Curve { speeds: r.speeds_rpm, values, dominant_hz, power, band })
    }

    fn parameters(&self, z: &[f64]) -> DamperParameters {
        let mut p = self.fixed;
        for (&(which, start), zk) in self.free.iter().zip(z) {
            let v = start * zk.exp();
            match which {
                TuneParameter::RingInertia => p.ring_inertia = v,
                TuneParameter::Stiffness => p.stiffness = Some(v),
                TuneParameter::Damping => p.damping = v,
            }
        }
        p
    }
}

impl CostFunction for Problem<'_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, z: &Vec<f64>) -> Result<f64, argmin::core::Error> {
        self.evaluations.set(self.evaluations.get() + 1);
        let p = self.parameters(z);
        let (lo, hi) = self.options.ring_range;
        let j0 = self.base.dampers[self.damper].ring_inertia;
        if p.ring_inertia < lo * j0 || p.ring_inertia > hi * j0 || z.iter().any(|x| x.abs() > 30.0) {
            return Ok(f64::INFINITY);
        }
        let c = self.curve(self.model(p)).map_err(|e| argmin::core::Error::msg(e.to_string()))?;
        let peak = c.values.iter().fold(0.0, |m: f64, v| m.max(*v));
        let excess = match self.power_allowed {
            Some(allowed) => c.power.iter().fold(0.0, |m: f64, p| m.max(p / allowed - 1.0)),
            None => 0.0,
        };
        Ok(peak * (1.0 + 10.0 * excess.max(0.0)))
    }
}

fn peak(c: &Curve) -> Peak {
    let i = (0..c.values.len()).max_by(|&a, &b| c.values[a].total_cmp(&c.values[b])).unwrap_or(0);
    Peak { peak: c.values.get(i).copied().unwrap_or(0.0), speed_rpm: c.speeds.get(i).copied().unwrap_or(0.0) }
}

/// Den Hartog's optimum for the damper on the mode of `model` without it that it works on (see below;
/// `band` the sweep's excitation frequencies, Hz, `f_hz` the peak's): (parameters, mode Hz, mu).
fn den_hartog(
    model: &Model,
    reference: &str,
    damper: usize,
    band: (f64, f64),
    f_hz: f64,
) -> Result<(DamperParameters, f64, f64), Error> {
    let d = &model.dampers[damper];
    let mut bare = model.clone();
    bare.dampers.remove(damper);
    let s = Study::new(bare, Some(reference))?;
    // The torsional modes (a [crankshaft]'s equivalent chain), as the sweep of the search sees them.
    let modes = s.modes(&crate::modal::ModalOptions { torsional_only: true, ..Default::default() })?;
    let hub = s.system().nodes[s.system().node_index(&model.inertias[d.at].name).unwrap_or(0)].dof;
    // The mode the damper works on: of the elastic modes that move the hub at least a tenth as much as the
    // one that moves it most (phi_hub^2: the inverse modal inertia there), the one nearest the dominant
    // frequency at the objective's peak (by frequency ratio); modes outside the sweep's band of excitation
    // frequencies (band.0 / 2 .. 2 band.1) only when none is inside.
    let moving: Vec<_> = modes.modes.iter().filter(|m| !m.rigid_body && m.dof_shape[hub].abs() > 1e-9).collect();
    let most = moving.iter().fold(0.0_f64, |a, m| a.max(m.dof_shape[hub].powi(2)));
    let able: Vec<_> = moving.iter().filter(|m| m.dof_shape[hub].powi(2) >= 0.1 * most).collect();
    let inside: Vec<_> =
        able.iter().filter(|m| m.frequency_hz >= 0.5 * band.0 && m.frequency_hz <= 2.0 * band.1).collect();
    let distance = |m: &&&&crate::modal::Mode| (m.frequency_hz / f_hz.max(1e-12)).ln().abs();
    let mode = if inside.is_empty() { able.iter().collect::<Vec<_>>() } else { inside }
        .into_iter()
        .min_by(|a, b| distance(a).total_cmp(&distance(b)))
        .ok_or_else(|| Error::Analysis("no elastic mode moves the damper's hub: nothing to tune".into()))?;
    let wn = 2.0 * std::f64::consts::PI * mode.frequency_hz;
    let j_modal = 1.0 / mode.dof_shape[hub].powi(2);
    let mu = d.ring_inertia / j_modal;
    let j = d.ring_inertia;
    let p = match d.kind {
        DamperKind::Tuned => {
            let f = 1.0 / (1.0 + mu);
            DamperParameters {
                ring_inertia: j,
                stiffness: Some(j * (f * wn).powi(2)),
                damping: 2.0 * j * wn * (3.0 * mu / (8.0 * (1.0 + mu).powi(3))).sqrt(),
            }
        }
        DamperKind::Viscous | DamperKind::Pendulum => DamperParameters {
            ring_inertia: j,
            stiffness: None,
            damping: 2.0 * j * wn / (2.0 * (1.0 + mu) * (2.0 + mu)).sqrt(),
        },
    };
    Ok((p, mode.frequency_hz, mu))
}

/// Designs the damper of `options` on `study`'s model.
///
/// # Errors
/// [`Error::Input`] for an unknown damper or objective place, a bad ring range; the errors of the forced
/// response and the modal analysis.
pub fn tune(study: &Study, options: &TuneOptions) -> Result<TuneResult, Error> {
    let base = study.model();
    let damper = which_damper(base, options)?;
    let d = &base.dampers[damper];
    let viscous = d.kind == DamperKind::Viscous;
    let initial = DamperParameters {
        ring_inertia: d.ring_inertia,
        stiffness: (!viscous).then_some(d.stiffness),
        damping: d.damping,
    };
    let reference = study.system().nodes[study.system().reference].name.clone();
    let mut problem = Problem {
        base,
        reference: reference.clone(),
        damper,
        options,
        free: Vec::new(),
        fixed: initial,
        power_allowed: d.heat.as_ref().and_then(|h| h.power_allowed),
        evaluations: std::cell::Cell::new(0),
    };
    let before = problem.curve(base.clone())?;
    let at = peak(&before);
    let i = before.speeds.iter().position(|&n| n == at.speed_rpm).unwrap_or(0);
    let (dh, mode_hz, mu) = den_hartog(base, &reference, damper, before.band, before.dominant_hz[i])?;
    let (start, free) = start(initial, dh, viscous, &options.keep);
    problem.fixed = start;
    problem.free = free.clone();
    let mut best = search(&problem, options.max_iterations)?;
    // The peak over a speed range can have several local minima (a resonance inside the range against one
    // just outside it): a second search from the model's own values, where they differ, and the better.
    if free.iter().any(|&(w, v)| v != value_of(initial, w) && value_of(initial, w) > 0.0) {
        problem.fixed = initial;
        problem.free =
            free.iter().map(|&(w, v)| (w, if value_of(initial, w) > 0.0 { value_of(initial, w) } else { v })).collect();
        let other = search(&problem, options.max_iterations)?;
        if other.1 < best.1 {
            best = other;
        }
    }
    let best = best.0;
    let evaluations = problem.evaluations.get();
    let after = problem.curve(problem.model(best))?;
    let notes = notes(options, &free, initial, best, &after);
    Ok(TuneResult {
        damper: d.name.clone(),
        objective: options.objective.name(),
        unit: match options.objective {
            Objective::Twist(..) => "rad",
            Objective::Stress(_) => "Pa",
            Objective::Torque(_) => "N m",
        },
        parameters: best,
        initial,
        den_hartog: dh,
        mode_hz,
        mass_ratio: mu,
        before: at,
        after: peak(&after),
        damper_power_w: after.power.iter().fold(0.0, |m: f64, p| m.max(*p)),
        power_allowed_w: problem.power_allowed,
        speeds_rpm: before.speeds.clone(),
        before_values: before.values,
        after_values: after.values,
        evaluations,
        notes,
    })
}

/// The damper of `options` (not a pendulum) and a valid ring range.
fn which_damper(base: &Model, options: &TuneOptions) -> Result<usize, Error> {
    let damper = base.dampers.iter().position(|d| d.name == options.damper).ok_or_else(|| {
        let names: Vec<&str> = base.dampers.iter().map(|d| d.name.as_str()).collect();
        Error::Input(format!(
            "no damper '{}'; the model has {}",
            options.damper,
            if names.is_empty() { "none".to_string() } else { names.join(", ") }
        ))
    })?;
    let (lo, hi) = options.ring_range;
    if !(lo > 0.0 && lo <= 1.0 && hi >= 1.0 && hi.is_finite()) {
        return Err(Error::Input(format!("ring range {lo}..{hi}: expected factors with 0 < low <= 1 <= high")));
    }
    let d = &base.dampers[damper];
    if d.kind == DamperKind::Pendulum {
        return Err(Error::Input(format!(
            "damper '{}' is a pendulum absorber: it is tuned by its order (n = sqrt(c / r)), not by holzer tune",
            d.name
        )));
    }
    Ok(damper)
}

/// The search's start and free parameters: Den Hartog's values for what is free, the model's for what is
/// kept (a viscous damper has no stiffness; a damping of 0 stays 0).
fn start(
    initial: DamperParameters,
    dh: DamperParameters,
    viscous: bool,
    keep: &[TuneParameter],
) -> (DamperParameters, Vec<(TuneParameter, f64)>) {
    let mut start = initial;
    if !viscous && !keep.contains(&TuneParameter::Stiffness) {
        start.stiffness = dh.stiffness;
    }
    if !keep.contains(&TuneParameter::Damping) {
        start.damping = dh.damping;
    }
    let mut free = Vec::new();
    if !keep.contains(&TuneParameter::RingInertia) {
        free.push((TuneParameter::RingInertia, start.ring_inertia));
    }
    if !viscous && !keep.contains(&TuneParameter::Stiffness) {
        free.push((TuneParameter::Stiffness, start.stiffness.unwrap_or(0.0)));
    }
    if !keep.contains(&TuneParameter::Damping) && start.damping > 0.0 {
        free.push((TuneParameter::Damping, start.damping));
    }
    (start, free)
}

/// What the engineer should know about the design: a ring inertia at a bound of its range (a wider range
/// or a larger damper would do better), the peak at an end of the speed range (the resonance may lie
/// beyond it).
fn notes(
    options: &TuneOptions,
    free: &[(TuneParameter, f64)],
    initial: DamperParameters,
    best: DamperParameters,
    after: &Curve,
) -> Vec<String> {
    let mut out = Vec::new();
    let (lo, hi) = options.ring_range;
    if free.iter().any(|(w, _)| *w == TuneParameter::RingInertia) {
        let f = best.ring_inertia / initial.ring_inertia;
        for (bound, name) in [(lo, "lower"), (hi, "upper")] {
            if (f / bound - 1.0).abs() < 0.01 {
                out.push(format!(
                    "the ring inertia ({:.4} kg m^2, {f:.3} x the model's) ends at the {name} bound of --ring-range \
                     {lo}:{hi}: a wider range may do better",
                    best.ring_inertia
                ));
            }
        }
    }
    let p = peak(after);
    let (first, last) = (after.speeds.first().copied(), after.speeds.last().copied());
    if after.speeds.len() > 2 && (Some(p.speed_rpm) == first || Some(p.speed_rpm) == last) {
        out.push(format!(
            "after tuning the peak lies at the end of the speed range ({} rpm): the resonance that sets it may lie \
             beyond the range",
            p.speed_rpm
        ));
    }
    out
}

fn value_of(p: DamperParameters, which: TuneParameter) -> f64 {
    match which {
        TuneParameter::RingInertia => p.ring_inertia,
        TuneParameter::Stiffness => p.stiffness.unwrap_or(0.0),
        TuneParameter::Damping => p.damping,
    }
}

/// Nelder-Mead from z = 0 with a simplex of +20 % steps; the best parameters and their cost.
fn search(problem: &Problem, iterations: u64) -> Result<(DamperParameters, f64), Error> {
    let n = problem.free.len();
    if n == 0 {
        let p = problem.parameters(&[]);
        return Ok((p, problem.cost(&Vec::new()).map_err(|e| Error::Analysis(e.to_string()))?));
    }
    let mut simplex = vec![vec![0.0; n]];
    for k in 0..n {
        let mut z = vec![0.0; n];
        z[k] = 0.2;
        simplex.push(z);
    }
    let solver = NelderMead::new(simplex)
        .with_sd_tolerance(1e-9)
        .map_err(|e| Error::Analysis(format!("the damper search could not start: {e}")))?;
    let result = Executor::new(ProblemRef(problem), solver)
        .configure(|s| s.max_iters(iterations))
        .run()
        .map_err(|e| Error::Analysis(format!("the damper search failed: {e}")))?;
    let state = result.state();
    let z = state.get_best_param().cloned().unwrap_or_else(|| vec![0.0; n]);
    Ok((problem.parameters(&z), state.get_best_cost()))
}

/// The problem by reference (argmin takes its problem by value).
struct ProblemRef<'a, 'b>(&'a Problem<'b>);

impl CostFunction for ProblemRef<'_, '_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, z: &Vec<f64>) -> Result<f64, argmin::core::Error> {
        self.0.cost(z)
    }
}
