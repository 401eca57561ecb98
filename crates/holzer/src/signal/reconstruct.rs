//! Engine-torque reconstruction from a measured shaft torque and the speeds at both ends of the shaft.
//!
//! # The relation
//!
//! Take the driveline apart at the measured shaft element. Everything on the engine side of it (all nodes
//! reachable from its engine end without crossing it: crank throws, pulley, flywheel, dampers' rings, geared
//! auxiliaries) is taken as **one rigid body** turning with the engine end's speed w_e (own frame; geared
//! nodes at their speed ratio). Its reduced inertia and absolute damping in that frame are
//! J_e = sum_i J_i (n_i / n_e)^2 and C_e = sum_i c_i (n_i / n_e)^2. The balance of torques on it is
//!
//! T_e = J_e dw_e/dt + C_e w_e + T_c,
//!
//! with T_c the torque the engine side passes into the shaft. When the torque meter reads only the elastic
//! (strain) torque k twist of a shaft that also has a viscous damping c_s between its ends
//! ([`TorqueReading::Elastic`]), the damping torque c_s (w_e - w_r) is added: that is what the speed of the
//! receiver end w_r is needed for. `torque@<shaft>` of `holzer simulate` is k twist + c twist rate
//! ([`TorqueReading::Total`]).
//!
//! The rigid-body assumption holds for frequencies well below the first natural frequency of the engine side
//! held at the measured shaft (the crankshaft's own modes): there the inertia torque of the side is J_e dw_e/dt.
//! Near and above them, parts of the side move against each other and the reconstruction gives the torque
//! reduced to the engine end as a rigid body would need it. The crank mechanism's angle-dependent inertia is
//! taken at its mean (as in [`crate::System`]); its variation appears in T_e as the inertia torque it is.
//!
//! # The derivative
//!
//! dw_e/dt is taken by central differences (no phase shift) of the engine speed after an optional zero-phase
//! low-pass (a fourth-order Butterworth filter run forwards and backwards, [`super::zero_phase_lowpass`]).
//! The **same filter is applied to every term** (torque, speeds), so that, the filter being linear and
//! time-invariant, the result is exactly the low-passed engine torque `L[T_e]`: content below about half the
//! cut-off passes unchanged (gain > 0.996), content above twice the cut-off is removed (gain < 0.004), and
//! nothing is delayed. In particular a shaft resonance that makes T_c ring (the point of seed 000) cancels
//! against J_e dw_e/dt at any cut-off, above or below its frequency. The cut-off trades bandwidth against
//! noise: white speed noise of standard deviation s_w sampled at fs gives a derivative noise of about
//! J_e s_w 2 pi fc sqrt(2 fc / (3 fs)) in the torque.
//!
//! Records that are not uniformly sampled (relative deviation of an interval from the mean above 1e-6) are
//! first interpolated linearly onto a uniform grid with the median interval.

use std::collections::VecDeque;

use serde::Serialize;

use super::filter::{derivative, zero_phase_lowpass};
use super::orders::{order_analysis, OrderOptions, Spectrum};
use super::resample::{interpolate, Interpolation};
use super::{check_finite, check_increasing, check_same_length, integrate_speed};
use crate::error::Error;
use crate::places::split_segment;
use crate::system::ElementKind;
use crate::system::System;

/// What the torque meter on the shaft reads.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TorqueReading {
    /// The whole torque in the shaft, elastic and viscous: k twist + c_s twist rate (`torque@<shaft>` of a
    /// simulation; a meter that measures the reaction of the whole element).
    #[default]
    Total,
    /// The elastic torque k twist only (a strain-gauge shaft in parallel with a separate damper): the damping
    /// torque c_s (w_e - w_r) is added from the two speeds.
    Elastic,
}

/// The engine side of a measured shaft element, as a rigid body.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EngineSide {
    /// The measured element: the shaft's name, or `<shaft>/k` for the k-th element of a split shaft.
    pub element: String,
    /// The node at the engine end of the element.
    pub engine_end: String,
    /// The node at the other (receiver) end.
    pub receiver_end: String,
    /// Whether the engine end is the element's first end (`between[0]`). The measured torque follows the
    /// convention of `torque@<shaft>` (positive when the first end leads the second); when the engine is at
    /// the second end it is negated so that T_c > 0 drives the receiver.
    pub engine_is_first: bool,
    /// The nodes of the engine side.
    pub nodes: Vec<String>,
    /// Reduced inertia J_e of the engine side in the engine end's frame, kg m^2.
    pub inertia: f64,
    /// Reduced absolute damping C_e of the engine side in the engine end's frame, N m s/rad.
    pub damping: f64,
    /// Viscous damping of the measured element between its ends, own frame, N m s/rad (a loss factor is not
    /// included; for a nonlinear `[[coupling]]`, its linearisation's).
    pub shaft_damping: f64,
    /// Stiffness of the measured element, own frame, N m/rad.
    pub shaft_stiffness: f64,
}

/// Finds the engine side of the element `shaft` (a model shaft's or `[[coupling]]`'s name, or `<shaft>/k`,
/// k from 1, for an element of a split shaft). The engine end is the end from which `engine` is reachable without crossing the
/// element (default: the first cylinder's node of the model's `[engine]`, else the element's first end).
///
/// # Errors
/// [`Error::Input`] for an unknown shaft or element, a split shaft named without its element, a shaft to the
/// ground, an unknown engine node or one on neither side, an engine side that is connected to the receiver
/// side other than through this element (a loop), or one that is tied to the ground by a spring (no rigid
/// body).
pub fn engine_side(system: &System, shaft: &str, engine: Option<&str>) -> Result<EngineSide, Error> {
    let (name, spring, split) = measured_spring(system, shaft)?;
    let s = &system.springs[spring];
    let (Some(na), Some(nb)) = (s.nodes[0], s.nodes[1]) else {
        return Err(Error::Input(format!(
            "shaft '{name}' ends at the ground; the reconstruction needs a shaft between the engine and a receiver"
        )));
    };
    let (Some(da), Some(db)) = (s.dofs[0], s.dofs[1]) else {
        return Err(Error::Input(format!("shaft '{name}' ends at the ground")));
    };
    // DOF graph without this element.
    let ndof = system.dofs();
    let mut adj = vec![Vec::new(); ndof];
    let mut grounded = vec![None::<usize>; ndof];
    for (i, e) in system.springs.iter().enumerate() {
        if i == spring {
            continue;
        }
        match e.dofs {
            [Some(a), Some(b)] => {
                adj[a].push(b);
                adj[b].push(a);
            }
            [Some(a), None] | [None, Some(a)] => grounded[a] = Some(i),
            [None, None] => {}
        }
    }
    let reach = |start: usize| {
        let mut seen = vec![false; ndof];
        seen[start] = true;
        let mut queue = VecDeque::from([start]);
        while let Some(u) = queue.pop_front() {
            for &v in &adj[u] {
                if !seen[v] {
                    seen[v] = true;
                    queue.push_back(v);
                }
            }
        }
        seen
    };
    let side_a = reach(da);
    if side_a[db] {
        return Err(Error::Input(format!(
            "the two ends of shaft '{name}' are also connected through other elements (a loop): its torque is not \
             the whole torque between the engine side and the receiver side"
        )));
    }
    let engine_node = match engine {
        Some(e) => Some(system.node_index(e).ok_or_else(|| Error::Input(format!("unknown engine node '{e}'")))?),
        None => system.engine.as_ref().and_then(|e| e.cylinder_nodes().first().copied()),
    };
    let engine_is_first = match engine_node {
        None => true,
        Some(i) => {
            let d = system.nodes[i].dof;
            if side_a[d] {
                true
            } else if reach(db)[d] {
                false
            } else {
                return Err(Error::Input(format!(
                    "engine node '{}' is on neither side of shaft '{name}'",
                    system.nodes[i].name
                )));
            }
        }
    };
    let (ne, nr) = if engine_is_first { (na, nb) } else { (nb, na) };
    let side = if engine_is_first { side_a } else { reach(db) };
    if let Some(g) = (0..ndof).filter(|&d| side[d]).find_map(|d| grounded[d]) {
        return Err(Error::Input(format!(
            "the engine side of shaft '{name}' is tied to the ground by '{}': it is not a free rigid body",
            system.elements[system.springs[g].element].name
        )));
    }
    let n_e = system.nodes[ne].ratio;
    let inertia = (0..ndof).filter(|&d| side[d]).map(|d| system.inertia[d]).sum::<f64>() / (n_e * n_e);
    let damping = (0..ndof).filter(|&d| side[d]).map(|d| system.damping[d]).sum::<f64>() / (n_e * n_e);
    let r2 = s.ratio * s.ratio;
    Ok(EngineSide {
        element: if split { format!("{name}/{}", s.segment + 1) } else { name.to_string() },
        engine_end: system.nodes[ne].name.clone(),
        receiver_end: system.nodes[nr].name.clone(),
        engine_is_first,
        nodes: system.nodes.iter().filter(|n| side[n.dof]).map(|n| n.name.clone()).collect(),
        inertia,
        damping,
        shaft_damping: s.damping / r2,
        shaft_stiffness: s.stiffness / r2,
    })
}

/// Options of [`reconstruct`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ReconstructOptions {
    /// What the torque meter reads.
    pub reading: TorqueReading,
    /// Cut-off of the zero-phase low-pass applied to every term, Hz; `None`: no filter (clean data).
    pub cutoff_hz: Option<f64>,
    /// Order analysis of the result (cycle, samples, orders kept).
    pub orders: OrderOptions,
}

impl Default for ReconstructOptions {
    fn default() -> Self {
        ReconstructOptions { reading: TorqueReading::Total, cutoff_hz: None, orders: OrderOptions::default() }
    }
}

/// The reconstructed engine torque.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Reconstruction {
    /// The engine side used.
    pub side: EngineSide,
    /// What the torque meter was taken to read.
    pub reading: TorqueReading,
    /// Times of the series, s (uniform).
    pub time: Vec<f64>,
    /// Sample rate, Hz.
    pub sample_rate: f64,
    /// The low-pass cut-off applied, Hz.
    pub cutoff_hz: Option<f64>,
    /// Whether the record was interpolated onto a uniform grid first.
    pub regridded: bool,
    /// T_e, N m, engine end's frame (positive in its direction of rotation).
    pub engine_torque: Vec<f64>,
    /// The measured shaft torque, signed so that > 0 drives the receiver, filtered, N m.
    pub shaft_torque: Vec<f64>,
    /// J_e dw_e/dt, N m.
    pub inertia_torque: Vec<f64>,
    /// C_e w_e (+ c_s (w_e - w_r) for an elastic reading), N m.
    pub damping_torque: Vec<f64>,
    /// Mean engine torque over the complete cycles (over the record if it holds none), N m.
    pub mean_torque: f64,
    /// Mean shaft torque over the same span, N m.
    pub mean_shaft_torque: f64,
    /// Complete cycles analysed.
    pub cycles: usize,
    /// Orders of T_e: coherent average over the complete cycles (`None` when the record holds none).
    pub orders: Option<Spectrum>,
    /// Orders of the shaft torque, likewise.
    pub shaft_orders: Option<Spectrum>,
    /// Remarks.
    pub notes: Vec<String>,
}

/// Series on a uniform grid: times, step, whether they were interpolated, the series.
type Grid = (Vec<f64>, f64, bool, Vec<Vec<f64>>);

/// The series on a uniform grid.
fn uniform(time: &[f64], series: &[&[f64]]) -> Result<Grid, Error> {
    let n = time.len();
    let step = (time[n - 1] - time[0]) / (n - 1) as f64;
    if time.windows(2).all(|w| ((w[1] - w[0]) - step).abs() <= 1e-6 * step) {
        return Ok((time.to_vec(), step, false, series.iter().map(|s| s.to_vec()).collect()));
    }
    let mut dt: Vec<f64> = time.windows(2).map(|w| w[1] - w[0]).collect();
    let mid = dt.len() / 2;
    let h = *dt.select_nth_unstable_by(mid, f64::total_cmp).1;
    let count = ((time[n - 1] - time[0]) / h * (1.0 + 1e-12)).floor() as usize + 1;
    let grid: Vec<f64> = (0..count).map(|k| (time[0] + k as f64 * h).min(time[n - 1])).collect();
    let out = series.iter().map(|s| interpolate(time, s, &grid, Interpolation::Linear)).collect::<Result<_, _>>()?;
    Ok((grid, h, true, out))
}

/// Reconstructs the engine torque T_e = J_e dw_e/dt + C_e w_e + T_c (+ c_s (w_e - w_r) for
/// [`TorqueReading::Elastic`]) from the shaft torque `torque` (N m, the convention of `torque@<shaft>`), the
/// engine end's speed `engine_speed` and the receiver end's `receiver_speed` (rad/s, own frames), all
/// sampled at `time` (s). `engine_angle` (rad, same samples) refers the orders to a crank angle; without it
/// the angle is the integral of the engine speed from 0 at the first sample. See the module docs for the
/// method and its assumptions.
///
/// # Errors
/// [`Error::Input`] when the lengths differ, fewer than 3 samples are given, a value is not finite, time does
/// not increase strictly, the cut-off is outside (0, fs/2), the receiver speed is missing where the reading
/// needs it, or the order options are bad; the angle must increase strictly.
pub fn reconstruct(
    side: &EngineSide,
    time: &[f64],
    torque: &[f64],
    engine_speed: &[f64],
    receiver_speed: Option<&[f64]>,
    engine_angle: Option<&[f64]>,
    options: &ReconstructOptions,
) -> Result<Reconstruction, Error> {
    check_same_length(("time", time.len()), ("torque", torque.len()))?;
    check_same_length(("time", time.len()), ("engine speed", engine_speed.len()))?;
    if let Some(w) = receiver_speed {
        check_same_length(("time", time.len()), ("receiver speed", w.len()))?;
        check_finite("receiver speed", w)?;
    }
    if let Some(a) = engine_angle {
        check_same_length(("time", time.len()), ("engine angle", a.len()))?;
        check_increasing("engine angle", a)?;
    }
    if time.len() < 3 {
        return Err(Error::Input(format!("the record has {} sample(s); at least three are needed", time.len())));
    }
    check_increasing("time", time)?;
    check_finite("torque", torque)?;
    check_finite("engine speed", engine_speed)?;
    let needs_receiver = options.reading == TorqueReading::Elastic && side.shaft_damping > 0.0;
    if needs_receiver && receiver_speed.is_none() {
        return Err(Error::Input(format!(
            "the torque meter reads the elastic torque only and shaft '{}' has damping {} N m s/rad: the speed of \
             the receiver end '{}' is needed for the damping torque",
            side.element, side.shaft_damping, side.receiver_end
        )));
    }
    let mut notes = Vec::new();
    let mut series: Vec<&[f64]> = vec![torque, engine_speed];
    if let Some(w) = receiver_speed {
        series.push(w);
    }
    if let Some(a) = engine_angle {
        series.push(a);
    }
    let (grid, h, regridded, mut s) = uniform(time, &series)?;
    if regridded {
        notes.push(format!(
            "the record is not uniformly sampled: interpolated linearly onto {} points every {h:.9e} s",
            grid.len()
        ));
    }
    let angle = engine_angle.map(|_| s.pop().unwrap_or_default());
    let fs = 1.0 / h;
    if let Some(fc) = options.cutoff_hz {
        // The forward-backward filter needs a few of its own periods to settle at each end.
        let span = h * (grid.len().saturating_sub(1)) as f64;
        if span * fc < 10.0 {
            notes.push(format!(
                "the record ({span:.3e} s) is shorter than 10 periods of the {fc} Hz cut-off: the filter's start-up                  and end effects cover much of it"
            ));
        }
    }
    let filt = |x: &[f64]| match options.cutoff_hz {
        Some(fc) => zero_phase_lowpass(x, fs, fc),
        None => Ok(x.to_vec()),
    };
    let sign = if side.engine_is_first { 1.0 } else { -1.0 };
    let tc: Vec<f64> = filt(&s[0])?.into_iter().map(|v| sign * v).collect();
    let we = filt(&s[1])?;
    let wr = if receiver_speed.is_some() { Some(filt(&s[2])?) } else { None };
    let dw = derivative(&we, h)?;
    let inertia_torque: Vec<f64> = dw.iter().map(|d| side.inertia * d).collect();
    let mut damping_torque: Vec<f64> = we.iter().map(|w| side.damping * w).collect();
    if options.reading == TorqueReading::Elastic && side.shaft_damping > 0.0 {
        if let Some(wr) = &wr {
            for ((d, a), b) in damping_torque.iter_mut().zip(&we).zip(wr) {
                *d += side.shaft_damping * (a - b);
            }
        }
    } else if receiver_speed.is_some() {
        notes.push(match options.reading {
            TorqueReading::Total => "the receiver speed is not needed: the meter reads the total shaft torque".into(),
            TorqueReading::Elastic => {
                format!("the receiver speed is not needed: shaft '{}' has no damping", side.element)
            }
        });
    }
    let engine_torque: Vec<f64> =
        tc.iter().zip(&inertia_torque).zip(&damping_torque).map(|((t, j), c)| t + j + c).collect();

    // Orders over complete cycles.
    let angle = match angle {
        Some(a) => a,
        None => integrate_speed(&grid, &s[1], 0.0)?,
    };
    let (orders, shaft_orders, cycles, mean_torque, mean_shaft_torque) =
        match order_analysis(&grid, &angle, &engine_torque, &options.orders) {
            Ok(a) => {
                let b = order_analysis(&grid, &angle, &tc, &options.orders)?;
                (Some(a.average.clone()), Some(b.average.clone()), a.cycles, a.average.mean, b.average.mean)
            }
            Err(Error::Input(msg)) if msg.contains("complete cycle") => {
                notes.push(format!("no order content: {msg}"));
                let mean = |x: &[f64]| x.iter().sum::<f64>() / x.len() as f64;
                (None, None, 0, mean(&engine_torque), mean(&tc))
            }
            Err(e) => return Err(e),
        };
    Ok(Reconstruction {
        side: side.clone(),
        reading: options.reading,
        time: grid,
        sample_rate: fs,
        cutoff_hz: options.cutoff_hz,
        regridded,
        engine_torque,
        shaft_torque: tc,
        inertia_torque,
        damping_torque,
        mean_torque,
        mean_shaft_torque,
        cycles,
        orders,
        shaft_orders,
        notes,
    })
}

/// The spring a torque meter on `shaft` measures: a shaft's or coupling's name, or `<shaft>/k` for the k-th
/// element of a split shaft. Returns the element's name, the spring's index and whether the shaft is split.
fn measured_spring<'a>(system: &System, shaft: &'a str) -> Result<(&'a str, usize, bool), Error> {
    let measurable = |e: &crate::system::Element| matches!(e.kind, ElementKind::Shaft(_) | ElementKind::Coupling(_));
    let is_shaft = |n: &str| system.elements.iter().any(|e| e.shaft().is_some() && e.name == n);
    let (name, segment) = match split_segment(shaft) {
        Some((n, k)) if is_shaft(n) => {
            let k: usize = k.trim().parse().map_err(|_| {
                Error::Input(format!("shaft element '{shaft}': expected <shaft>/k with k a whole number from 1"))
            })?;
            (n, Some(k))
        }
        _ => (shaft, None),
    };
    let Some(element) = system.elements.iter().find(|e| measurable(e) && e.name == name) else {
        let list: Vec<&str> = system.elements.iter().filter(|e| measurable(e)).map(|e| e.name.as_str()).collect();
        return Err(Error::Input(format!(
            "unknown shaft '{name}'; the model's shafts and couplings: {}",
            list.join(", ")
        )));
    };
    let springs = element.springs.clone();
    if springs.is_empty() {
        return Err(Error::Input(format!("shaft '{name}' carries no torque: both its ends turn with one gear group")));
    }
    let split = element.shaft().is_some_and(|s| s.segments > 1);
    let spring = match (segment, split) {
        (None, false) => springs.start,
        (None, true) => {
            return Err(Error::Input(format!(
                "shaft '{name}' is split into {} elements; name the one the torque meter is on as {name}/k, k = 1..{}",
                springs.len(),
                springs.len()
            )))
        }
        (Some(k), _) => match springs.clone().find(|&i| system.springs[i].segment + 1 == k) {
            Some(i) => i,
            None => {
                return Err(Error::Input(format!(
                    "shaft '{name}' has no element {k}; its elements are {name}/1 .. {name}/{}",
                    springs.len()
                )))
            }
        },
    };
    Ok((name, spring, split))
}
