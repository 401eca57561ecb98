//! The forced response of a driveline whose crankshaft is a 3D frame (`[crankshaft]`): the cylinders'
//! gas and inertia forces act on the pins as radial and tangential forces, so that the webs' breathing
//! under the radial force drives the crank's axial motion while the tangential force twists it.
//!
//! Per speed Omega and order q (w = q Omega) the frame solves (K + i H + i w C - w^2 M) X = F, with H the
//! hysteretic part (the crank's `loss_factor` on its beams, each driveline spring's own) and C the
//! dashpots (bearings, the driveline's dampers). It is solved by Galerkin in a small basis: the undamped
//! modes up to [`CUTOFF_FACTOR`] times the highest excitation frequency, augmented by the static residual
//! vector of every loaded DOF (modal truncation augmentation: the left-out modes'
//! static response to any load there is in the basis exactly), with the damping projected in full (so
//! non-proportional damping couples them all). The cost is one dense eigen solve and one static solve
//! per loaded DOF, then per speed and order an r x r complex solve (r = modes + loaded DOFs, about 30).
//! Accuracy: every output within about 1e-3 of the largest value of its quantity (tested against the
//! direct solve); a value that is small because the cylinders' contributions cancel (the 5th order of an
//! I4 in the stiff nose journal) can be off by more relative to itself: its left-out modes' dynamic share,
//! (w / w_cut)^2 of their large static parts, does not cancel.
//!
//! Outputs: every torsional place of the chain (angles, twists, torques from the chain's stiffness of the
//! stretch, the `[analysis] twists` pairs), read from the frame's angles about the axis; and per crank
//! point (front, journals, pins, rear) `axial@<node>` (m, along the axis) and `bending@<node>` (m, the
//! lateral deflection in the plane of the node's throw: radial for a pin, along the crank frame's y axis,
//! the plane of throw 1, for the journals and ends); per main bearing `force@<bearing>` (N): per order the
//! largest magnitude of its load vector over a period, and for the synthesis the largest magnitude over
//! the cycle of the mean load (the static frame under the mean pin forces and the centrifugal forces of
//! the crank's masses and the rods' rotating masses) plus every order. Magnitudes are the same in the
//! block and the crank frame. `force_x@<bearing>` and `force_y@<bearing>` (N) are the load's two
//! components in the block frame (x along cylinder 1's axis toward the head when its throw is at TDC, y
//! where the pin moves then, as `holzer bearings` writes them): the crank frame turns by the crank angle,
//! so a crank-frame order q shows in the block at orders q + 1 and |q - 1| and the mean at order 1; per
//! order their amplitudes, and for the synthesis each component's largest absolute value over the cycle
//! (mean included).

use faer::c64;

pub(crate) mod basis;
mod bearings;
mod cycle;
mod pins;
mod sweep;

use basis::Reduced;
pub use bearings::mean_bearing_loads;
pub(crate) use bearings::to_block;
use bearings::Bearings;
use cycle::Cycle;
use pins::PinSpectra;
use rayon::prelude::*;
use sweep::CrankSweep;

use super::synthesis::Synthesizer;
use super::{outputs, Excitation, ForcedOptions, ForcedResponse, Load, OrderKey, Series, ORDER_TOLERANCE};
use crate::error::Error;
use crate::frame::Frame;
use crate::modal::coupled::{self, Coupled};
use crate::model::engine::{CylinderState, Engine, ExcitationOptions};
use crate::places::Places;
use crate::system::System;

/// Modes kept: those up to this many times the highest excitation frequency (at least [`MIN_MODES`]).
pub const CUTOFF_FACTOR: f64 = 5.0;
/// Fewest modes kept (rigid-body modes included).
pub const MIN_MODES: usize = 12;
/// The 3D forced response (see the module documentation). `sources` are the torque loads of the model's
/// `[[excitation]]` entries (applied to the nodes' twist; on a pin as a tangential force); `engine` the
/// engine with its options and the orders of it to keep (`[analysis] orders`; every source order is kept).
///
/// # Errors
/// As [`coupled::build`]; [`Error::Input`] for no speeds; [`Error::Analysis`] for an undamped resonance.
pub fn crank_forced_response(
    system: &System,
    sources: &dyn Excitation,
    engine: Option<(&Engine, ExcitationOptions, Option<&[f64]>)>,
    options: &ForcedOptions,
) -> Result<ForcedResponse, Error> {
    crank_forced_response_cut(system, sources, engine, options, CUTOFF_FACTOR)
}

/// As [`crank_forced_response`] with the modes kept up to `cutoff_factor` times the highest excitation
/// frequency; `f64::INFINITY` solves the full dynamic stiffness directly instead (one dense complex LU
/// per speed and order: the reference the modal solution is tested against; no modal damping).
///
/// # Errors
/// As [`crank_forced_response`].
pub fn crank_forced_response_cut(
    system: &System,
    sources: &dyn Excitation,
    engine: Option<(&Engine, ExcitationOptions, Option<&[f64]>)>,
    options: &ForcedOptions,
    cutoff_factor: f64,
) -> Result<ForcedResponse, Error> {
    if options.speeds_rpm.is_empty() {
        return Err(Error::Input("no speeds to compute".into()));
    }
    let rpm = crate::units::RPM_TO_RAD_S;
    let max_speed = options.speeds_rpm.iter().fold(0.0_f64, |a, &b| a.max(b)) * rpm;
    let (order_step, k_max) = match engine {
        Some((e, _, _)) => (e.order_step(), (crate::excitation::DEFAULT_MAX_ORDER / e.order_step()).round() as usize),
        None => (1.0, 0),
    };
    let within = |list: &[f64], q: f64| list.iter().any(|k| (k - q).abs() <= ORDER_TOLERANCE * k);
    let keep = |q: f64| options.orders.as_ref().is_none_or(|list| within(list, q));
    let mut source_orders: Vec<f64> = sources.loads(system, max_speed.max(1.0))?.iter().map(|l| l.order).collect();
    let engine_list = engine.and_then(|(_, _, list)| list);
    let mut orders: Vec<f64> =
        (1..=k_max).map(|k| k as f64 * order_step).filter(|&q| engine_list.is_none_or(|l| within(l, q))).collect();
    orders.append(&mut source_orders);
    orders.retain(|&q| keep(q));
    orders.sort_by(f64::total_cmp);
    orders.dedup_by(|a, b| (*a - *b).abs() <= ORDER_TOLERANCE * b.abs());
    if orders.is_empty() {
        return Err(Error::Input("none of the requested orders is excited".into()));
    }
    let w_max = orders.last().copied().unwrap_or(1.0) * max_speed;
    let load_dofs = load_dofs(system, sources, options.speeds_rpm.iter().map(|&n| n * rpm), engine.is_some())?;
    let red = Reduced::new(system, w_max, cutoff_factor, &load_dofs)?;
    let c = &red.c;
    let torsional = outputs(system, &Places::new(system), &options.twists)?;
    let points = crank_points(system, c);
    let synth = Synthesizer::new(&orders);
    let (nq, ns) = (orders.len(), options.speeds_rpm.len());
    let bearings = Bearings::new(system, c)?;
    let cycle = Cycle::new(&orders, engine.map_or(2.0 * std::f64::consts::PI, |(e, _, _)| e.cycle_angle()));
    let omegas: Vec<f64> = options.speeds_rpm.iter().map(|&n| n * rpm).collect();
    let pins = engine.map(|(e, opts, _)| PinSpectra::new(e, k_of(e, &orders), &omegas, &states(e, &opts)));
    let weights = c.angle_weights(system);
    let sweep = CrankSweep {
        system,
        red: &red,
        engine: engine.zip(pins.as_ref()).map(|((e, opts, _), p)| (e, opts, p)),
        orders: &orders,
        torsional: &torsional,
        points: &points,
        bearings: &bearings,
        synth: &synth,
        cycle: &cycle,
        weights: &weights,
    };
    // The sources' loads per speed (in parallel when they can be shared), then the speeds in parallel,
    // each alone; the first error in speed order, whatever the number of threads.
    let source_loads: Vec<Vec<Load>> = match sources.as_sync() {
        Some(s) => {
            omegas.par_iter().map(|&w| s.loads(system, w)).collect::<Vec<_>>().into_iter().collect::<Result<_, _>>()
        }
        None => omegas.iter().map(|&w| sources.loads(system, w)).collect(),
    }?;
    let columns: Vec<Result<Vec<f64>, Error>> = omegas
        .par_iter()
        .zip(&source_loads)
        .map_init(|| (synth.scratch(), cycle.scratch()), |buf, (&w, l)| sweep.column(w, l, buf))
        .collect();
    let columns = columns.into_iter().collect::<Result<Vec<_>, Error>>()?;
    let values: Vec<Vec<Vec<f64>>> = (0..sweep.rows())
        .map(|r| (0..=nq).map(|qi| columns.iter().map(|col| col[r * (nq + 1) + qi]).collect()).collect())
        .collect();
    let mut names: Vec<(&'static str, String, &'static str)> =
        torsional.iter().map(|o| (o.quantity, o.at.clone(), o.unit)).collect();
    for p in &points {
        names.push(("axial", p.name.clone(), "m"));
        names.push(("bending", p.name.clone(), "m"));
    }
    for b in &bearings.names {
        names.push(("force", b.clone(), "N"));
        names.push(("force_x", b.clone(), "N"));
        names.push(("force_y", b.clone(), "N"));
    }
    let mut series = Vec::with_capacity(names.len() * (nq + 1));
    for ((quantity, at, unit), vals) in names.into_iter().zip(values) {
        if let Some(si) = (0..ns).find(|&si| vals.iter().any(|v| !v[si].is_finite())) {
            return Err(Error::Analysis(format!("{quantity}@{at} is not finite at {} rpm", options.speeds_rpm[si])));
        }
        for (qi, v) in vals.into_iter().enumerate() {
            let order = if qi < nq { OrderKey::Order(orders[qi]) } else { OrderKey::Synthesis };
            series.push(Series { quantity, at: at.clone(), order, unit, values: v });
        }
    }
    let mut response = ForcedResponse {
        reference: system.nodes[system.reference].name.clone(),
        speeds_rpm: options.speeds_rpm.clone(),
        orders,
        series,
        checks: Vec::new(),
    };
    response.checks = super::checks::checks(system, &response);
    Ok(response)
}

/// The frame DOFs loads act on: every pin's lateral DOFs (the engine), and the DOFs the torque sources
/// reach at the first and last speed.
fn load_dofs(
    system: &System,
    sources: &dyn Excitation,
    speeds: impl Iterator<Item = f64>,
    engine: bool,
) -> Result<Vec<usize>, Error> {
    let c = coupled::build(system)?;
    let weights = c.angle_weights(system);
    let mut out = Vec::new();
    if engine {
        for &p in &c.crank.pins {
            out.extend([Frame::dof(p, 1), Frame::dof(p, 2)]);
        }
    }
    let speeds: Vec<f64> = speeds.collect();
    for &w in [speeds.first(), speeds.last()].into_iter().flatten() {
        for l in sources.loads(system, w)? {
            let mut f = vec![c64::new(0.0, 0.0); c.frame.dofs()];
            torque_load(&weights, &l.torque, &mut f);
            out.extend(f.iter().enumerate().filter(|(_, z)| z.norm_sqr() > 0.0).map(|(i, _)| i));
        }
    }
    out.sort_unstable();
    out.dedup();
    Ok(out)
}

/// A crank point's read-out: its name, frame node and the lateral direction `bending` is taken along.
pub(crate) struct Point {
    pub name: String,
    pub frame: usize,
    pub plane: [f64; 2],
}

/// Every crank point (front, journals, pins, rear) with its read-out.
pub(crate) fn crank_points(system: &System, c: &Coupled) -> Vec<Point> {
    let mut out = Vec::new();
    for (i, f) in c.crank_node.iter().enumerate() {
        let Some(f) = *f else { continue };
        let p = c.frame.positions[f];
        let r = (p[1] * p[1] + p[2] * p[2]).sqrt();
        let plane = if r > 0.0 { [p[1] / r, p[2] / r] } else { [1.0, 0.0] };
        out.push(Point { name: system.nodes[i].name.clone(), frame: f, plane });
    }
    out
}

/// The states of the engine's cylinders under `options`, each once.
fn states(e: &Engine, options: &ExcitationOptions) -> Vec<CylinderState> {
    let mut out: Vec<CylinderState> = Vec::new();
    for j in 0..e.cylinder_count() {
        let s = e.state(j, options);
        if !out.contains(&s) {
            out.push(s);
        }
    }
    out
}

/// The highest harmonic of the engine's order step among `orders`.
fn k_of(e: &Engine, orders: &[f64]) -> usize {
    orders.iter().map(|q| (q / e.order_step()).round() as usize).max().unwrap_or(0)
}

/// The engine's pin forces at order q of every cylinder, on its pin's lateral DOFs (the spectra from
/// `pins`, made for these orders).
#[allow(clippy::too_many_arguments)]
fn engine_loads<'e>(
    e: &'e Engine,
    opts: ExcitationOptions,
    omega: f64,
    orders: &[f64],
    crank: &crate::model::crankshaft::Crankshaft,
    c: &Coupled,
    system: &System,
    loads: &mut [Vec<c64>],
    mean: &mut [f64],
    pins: &PinSpectra<'e>,
) {
    let step = e.order_step();
    let mut spectra: Vec<(crate::model::engine::CylinderState, [Vec<c64>; 2])> = Vec::new();
    for j in 0..e.cylinder_count() {
        let state = e.state(j, &opts);
        if !spectra.iter().any(|(s, _)| *s == state) {
            spectra.push((state, pins.at(omega, state)));
        }
        let spec = &spectra.iter().find(|(s, _)| *s == state).expect("just added").1;
        let node = e.spec().cylinders[j];
        let Some(throw) = (0..crank.throw_count()).find(|&k| system.node_index(&crank.pin_name(k)) == Some(node))
        else {
            continue;
        };
        let pin = c.crank.pins[throw];
        let a = crank.throws[throw].angle;
        let (er, et) = ([a.cos(), a.sin()], [-a.sin(), a.cos()]);
        let alpha = e.spec().firing_angles[j];
        let (fr0, ft0) = (spec[0][0].re, spec[1][0].re);
        mean[Frame::dof(pin, 1)] += fr0 * er[0] + ft0 * et[0];
        mean[Frame::dof(pin, 2)] += fr0 * er[1] + ft0 * et[1];
        for (qi, &q) in orders.iter().enumerate() {
            let k = (q / step).round() as usize;
            if k == 0 || (q - k as f64 * step).abs() > ORDER_TOLERANCE * q || k >= spec[0].len() {
                continue;
            }
            let phase = c64::from_polar(1.0, -q * alpha);
            let (fr, ft) = (spec[0][k] * phase, spec[1][k] * phase);
            loads[qi][Frame::dof(pin, 1)] += fr * er[0] + ft * et[0];
            loads[qi][Frame::dof(pin, 2)] += fr * er[1] + ft * et[1];
        }
    }
}

/// A torque vector on the system's DOFs as frame loads: on a node's twist, or on a pin as the tangential
/// force T / R (the angle weights `weights`, transposed).
fn torque_load(weights: &[Vec<(usize, f64)>], torque: &[c64], load: &mut [c64]) {
    for (weights, &t) in weights.iter().zip(torque) {
        if t.norm_sqr() == 0.0 {
            continue;
        }
        for &(d, r) in weights {
            load[d] += t * r;
        }
    }
}

/// The frame solution as the torsional system's DOF amplitudes (crank points by their angle), with the
/// DOFs' angle weights ([`Coupled::angle_weights`]).
fn system_dofs(weights: &[Vec<(usize, f64)>], x: &[c64]) -> Vec<c64> {
    weights.iter().map(|w| w.iter().map(|&(d, r)| x[d] * r).sum()).collect()
}
