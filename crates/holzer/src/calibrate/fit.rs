//! The least-squares problem behind [`super::calibrate`]: residuals and their Jacobian at a trial point,
//! identifiability, the trust-region run and the uncertainty of the result.

use std::cell::RefCell;

use argmin::core::{CostFunction, Executor, Gradient, Hessian, State};
use argmin::solver::trustregion::{Steihaug, TrustRegion};
use faer::linalg::solvers::Solve;
use faer::{Mat, Side};

use super::sensitivity::{eigen_derivative, entry, Entry};
use super::{Bound, CalibrateOptions, Calibration, ExtraResiduals, FittedParameter, Residual, IDENTIFIABLE};
use crate::error::Error;
use crate::modal::compare::{compare_modes, MeasuredModes};
use crate::modal::{self, ModalOptions, Modes};
use crate::model::parameter::Parameter;
use crate::model::Model;
use crate::system::System;

/// Relative step of the central differences for the parameters without a closed form.
const STEP: f64 = 1e-6;

/// Relative step of the central differences of the caller's residuals (forced responses: smooth in the
/// parameters; truncation about 1e-10 relative).
const EXTRA_STEP: f64 = 1e-5;

/// Natural frequencies of `model` and their derivatives: `[mode][parameter]` = d f / d p (Hz per SI unit
/// of the parameter) of every elastic mode, analytic where the closed form holds (`sensitivity`),
/// else by central differences.
///
/// # Errors
/// As [`super::calibrate`] for an unknown parameter; [`Error::Model`] / [`Error::Analysis`] when the
/// model does not assemble or its modal analysis fails.
pub fn frequency_sensitivities(
    model: &Model,
    reference: Option<&str>,
    parameters: &[Parameter],
) -> Result<(Vec<f64>, Vec<Vec<f64>>), Error> {
    let values: Vec<f64> =
        parameters.iter().map(|p| model.parameter(p).map_err(Error::Input)).collect::<Result<_, _>>()?;
    let system = System::new(model, reference)?;
    let modes = elastic_modes(&system)?;
    let numbers: Vec<usize> = modes.modes.iter().map(|m| m.number).collect();
    let columns: Vec<Vec<f64>> = parameters
        .iter()
        .zip(&values)
        .map(|(p, &v)| column(model, &system, &modes, &numbers, reference, p, v))
        .collect::<Result<_, _>>()?;
    let frequencies = modes.modes.iter().map(|m| m.frequency_hz).collect();
    Ok((frequencies, (0..numbers.len()).map(|i| columns.iter().map(|c| c[i]).collect()).collect()))
}

/// The elastic modes, undamped.
fn elastic_modes(system: &System) -> Result<Modes, Error> {
    let mut modes = modal::modes(system, &ModalOptions::default().skip_damped(true))?;
    modes.modes.retain(|m| !m.rigid_body);
    Ok(modes)
}

/// d f / d p of the modes numbered `numbers` (elastic numbering) for one parameter at value `v`.
fn column(
    model: &Model,
    system: &System,
    modes: &Modes,
    numbers: &[usize],
    reference: Option<&str>,
    p: &Parameter,
    v: f64,
) -> Result<Vec<f64>, Error> {
    let e = entry(model, system, p);
    if e != Entry::Numeric {
        return Ok(numbers
            .iter()
            .map(|&n| {
                let m = modes.modes.iter().find(|m| m.number == n).expect("the mode exists");
                let w = 2.0 * std::f64::consts::PI * m.frequency_hz;
                // f = w / 2 pi: df/dp = d(w^2)/dp / (4 pi w).
                eigen_derivative(system, &e, w * w, &m.dof_shape, v).expect("closed form")
                    / (4.0 * std::f64::consts::PI * w)
            })
            .collect());
    }
    let at = |x: f64| -> Result<Modes, Error> {
        let mut trial = model.clone();
        trial.set_parameter(p, x).map_err(Error::Input)?;
        elastic_modes(&System::new(&trial, reference)?)
    };
    let step = STEP * v;
    let (up, down) = (at(v + step)?, at(v - step)?);
    let f = |m: &Modes, n: usize| m.modes.iter().find(|m| m.number == n).map_or(0.0, |m| m.frequency_hz);
    Ok(numbers.iter().map(|&n| (f(&up, n) - f(&down, n)) / (2.0 * step)).collect())
}

/// Residuals and Jacobian at one point.
#[derive(Clone, Debug)]
struct Eval {
    /// Relative frequency errors, one per measured mode.
    r: Vec<f64>,
    /// d r_i / d x_j, x the factors of all parameters.
    jx: Vec<Vec<f64>>,
    /// Model frequency and elastic mode number paired with each measured mode.
    pairs: Vec<(f64, usize)>,
    /// How many of `r` are frequencies (the caller's residuals follow).
    frequencies: usize,
}

/// The problem: the model, the measurement and the parameters' values in it.
struct Problem<'a> {
    model: &'a Model,
    measured: Option<&'a MeasuredModes>,
    extra: Option<&'a dyn ExtraResiduals>,
    parameters: Vec<Parameter>,
    initial: Vec<f64>,
    reference: Option<&'a str>,
    /// Indices of the parameters that are fitted; the others stay at factor 1.
    free: Vec<usize>,
    /// Centre and half-width of each free parameter's box of factors.
    box_: Vec<(f64, f64)>,
    cache: RefCell<Option<(Vec<f64>, Eval)>>,
}

impl Problem<'_> {
    fn factors(&self, z: &[f64]) -> Vec<f64> {
        let mut x = vec![1.0; self.parameters.len()];
        for (k, &j) in self.free.iter().enumerate() {
            let (c, h) = self.box_[k];
            x[j] = c + h * z[k].sin();
        }
        x
    }

    /// The model at the factors `x`.
    fn model_at(&self, x: &[f64]) -> Result<Model, Error> {
        let mut model = self.model.clone();
        for ((p, &v), &f) in self.parameters.iter().zip(&self.initial).zip(x) {
            model.set_parameter(p, v * f).map_err(Error::Input)?;
        }
        Ok(model)
    }

    /// Residuals and Jacobian at the factors `x`: the frequencies' (analytic where the closed form holds),
    /// then the caller's (central differences in the factors, relative step [`EXTRA_STEP`]).
    fn evaluate(&self, x: &[f64]) -> Result<Eval, Error> {
        let model = self.model_at(x)?;
        let mut e = match self.measured {
            Some(measured) => self.frequencies(&model, measured, x)?,
            None => Eval { r: Vec::new(), jx: Vec::new(), pairs: Vec::new(), frequencies: 0 },
        };
        if let Some(extra) = self.extra {
            let r = extra.residuals(&model)?;
            let mut jx = vec![vec![0.0; x.len()]; r.len()];
            for j in 0..x.len() {
                let at = |f: f64| -> Result<Vec<f64>, Error> {
                    let mut y = x.to_vec();
                    y[j] *= f;
                    extra.residuals(&self.model_at(&y)?)
                };
                let (up, down) = (at(1.0 + EXTRA_STEP)?, at(1.0 - EXTRA_STEP)?);
                if up.len() != r.len() || down.len() != r.len() {
                    return Err(Error::Analysis("calibration: the response residuals changed in number".into()));
                }
                for (i, row) in jx.iter_mut().enumerate() {
                    row[j] = (up[i] - down[i]) / (2.0 * EXTRA_STEP * x[j]);
                }
            }
            e.r.extend(r);
            e.jx.extend(jx);
        }
        Ok(e)
    }

    /// The measured frequencies' residuals and their analytic Jacobian.
    fn frequencies(&self, model: &Model, measured: &MeasuredModes, x: &[f64]) -> Result<Eval, Error> {
        let system = System::new(model, self.reference)?;
        let modes = modal::modes(&system, &ModalOptions::default().skip_damped(true))?;
        let pairs = compare_modes(&modes, measured).map_err(Error::Input)?;
        let pairs: Vec<(f64, usize)> = pairs.modes.iter().map(|p| (p.model, p.model_mode)).collect();
        let r = pairs.iter().zip(&measured.modes).map(|(p, m)| (p.0 - m.frequency_hz) / m.frequency_hz).collect();
        let numbers: Vec<usize> = pairs.iter().map(|p| p.1).collect();
        let mut elastic = modes;
        elastic.modes.retain(|m| !m.rigid_body);
        let mut jx = vec![vec![0.0; x.len()]; numbers.len()];
        for (j, p) in self.parameters.iter().enumerate() {
            let v = self.initial[j] * x[j];
            let c = column(model, &system, &elastic, &numbers, self.reference, p, v)?;
            for (i, d) in c.iter().enumerate() {
                jx[i][j] = d * self.initial[j] / measured.modes[i].frequency_hz;
            }
        }
        Ok(Eval { r, jx, pairs, frequencies: numbers.len() })
    }

    /// The evaluation at `z`, cached (the solver asks for cost, gradient and Hessian at the same point).
    fn at(&self, z: &[f64]) -> Result<Eval, argmin::core::Error> {
        if let Some((zc, e)) = self.cache.borrow().as_ref() {
            if zc.as_slice() == z {
                return Ok(e.clone());
            }
        }
        let e = self.evaluate(&self.factors(z)).map_err(|e| argmin::core::Error::msg(e.to_string()))?;
        *self.cache.borrow_mut() = Some((z.to_vec(), e.clone()));
        Ok(e)
    }

    /// d r / d z of the free parameters.
    fn jz(&self, z: &[f64], e: &Eval) -> Vec<Vec<f64>> {
        e.jx.iter()
            .map(|row| self.free.iter().enumerate().map(|(k, &j)| row[j] * self.box_[k].1 * z[k].cos()).collect())
            .collect()
    }
}

impl CostFunction for Problem<'_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, z: &Vec<f64>) -> Result<f64, argmin::core::Error> {
        Ok(0.5 * self.at(z)?.r.iter().map(|r| r * r).sum::<f64>())
    }
}

impl Gradient for Problem<'_> {
    type Param = Vec<f64>;
    type Gradient = Vec<f64>;
    fn gradient(&self, z: &Vec<f64>) -> Result<Vec<f64>, argmin::core::Error> {
        let e = self.at(z)?;
        let j = self.jz(z, &e);
        Ok((0..z.len()).map(|k| j.iter().zip(&e.r).map(|(row, r)| row[k] * r).sum()).collect())
    }
}

impl Hessian for Problem<'_> {
    type Param = Vec<f64>;
    type Hessian = Vec<Vec<f64>>;
    fn hessian(&self, z: &Vec<f64>) -> Result<Vec<Vec<f64>>, argmin::core::Error> {
        let e = self.at(z)?;
        let j = self.jz(z, &e);
        let n = z.len();
        Ok((0..n).map(|a| (0..n).map(|b| j.iter().map(|row| row[a] * row[b]).sum()).collect()).collect())
    }
}

/// The parameters the Jacobian `jx` (rows residuals, columns parameters) can determine: pivoted
/// Gram-Schmidt, largest remaining column first; for each parameter left out, why.
fn identifiable(jx: &[Vec<f64>], names: &[Parameter]) -> (Vec<usize>, Vec<String>) {
    let n = names.len();
    let col = |j: usize| -> Vec<f64> { jx.iter().map(|row| row[j]).collect() };
    let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let own: Vec<f64> = (0..n).map(|j| norm(&col(j))).collect();
    let mut rest: Vec<Vec<f64>> = (0..n).map(col).collect();
    let mut basis: Vec<Vec<f64>> = Vec::new();
    let mut taken = Vec::new();
    loop {
        let best = (0..n)
            .filter(|j| !taken.contains(j))
            .filter(|&j| own[j] > 1e-12 && norm(&rest[j]) > IDENTIFIABLE * own[j])
            .max_by(|&a, &b| norm(&rest[a]).total_cmp(&norm(&rest[b])));
        let Some(j) = best else { break };
        let q: Vec<f64> = rest[j].iter().map(|x| x / norm(&rest[j])).collect();
        for v in rest.iter_mut() {
            let d: f64 = v.iter().zip(&q).map(|(a, b)| a * b).sum();
            v.iter_mut().zip(&q).for_each(|(a, b)| *a -= d * b);
        }
        basis.push(q);
        taken.push(j);
    }
    taken.sort_unstable();
    let notes = (0..n)
        .filter(|j| !taken.contains(j))
        .map(|j| match own[j] > 1e-12 {
            false => format!("{}: the measured data do not depend on it; held at its value", names[j]),
            true => format!(
                "{}: the measured data cannot tell it from the other parameters (it changes them as a \
                 combination of the others does); held at its value",
                names[j]
            ),
        })
        .collect();
    (taken, notes)
}

/// Fits (see [`super::calibrate`]); `initial` are the parameters' values in the model.
pub(super) fn run(
    model: &Model,
    measured: Option<&MeasuredModes>,
    extra: Option<&dyn ExtraResiduals>,
    bounds: &[Bound],
    initial: &[f64],
    options: &CalibrateOptions,
) -> Result<Calibration, Error> {
    let parameters: Vec<Parameter> = bounds.iter().map(|b| b.parameter.clone()).collect();
    let mut problem = Problem {
        model,
        measured,
        extra,
        parameters: parameters.clone(),
        initial: initial.to_vec(),
        reference: options.reference.as_deref(),
        free: Vec::new(),
        box_: Vec::new(),
        cache: RefCell::new(None),
    };
    let ones = vec![1.0; bounds.len()];
    let before = problem.evaluate(&ones)?;
    let (free, mut notes) = identifiable(&before.jx, &parameters);
    problem.box_ = free
        .iter()
        .map(|&j| ((bounds[j].low + bounds[j].high) / 2.0, (bounds[j].high - bounds[j].low) / 2.0))
        .collect();
    problem.free = free.clone();
    let z0: Vec<f64> = problem.box_.iter().map(|&(c, h)| ((1.0 - c) / h).asin()).collect();
    let (z, iterations) = match free.is_empty() {
        true => (z0, 0),
        false => solve(&problem, z0, options.max_iterations)?,
    };
    let x = problem.factors(&z);
    let after = problem.evaluate(&x)?;
    let sd = uncertainty(&after, &free, options.frequency_uncertainty, &mut notes);
    let mut fitted = model.clone();
    let mut out = Vec::with_capacity(bounds.len());
    for (j, b) in bounds.iter().enumerate() {
        let value = initial[j] * x[j];
        fitted.set_parameter(&b.parameter, value).map_err(Error::Input)?;
        let k = free.iter().position(|&f| f == j);
        let at_bound =
            k.is_some() && (x[j] - b.low < 1e-6 * (b.high - b.low) || b.high - x[j] < 1e-6 * (b.high - b.low));
        if at_bound {
            notes.push(format!(
                "{}: the fit ends on a bound ({}:{}); the data ask for a value outside it",
                b.parameter, b.low, b.high
            ));
        }
        out.push(FittedParameter {
            name: b.parameter.to_string(),
            unit: b.parameter.unit(),
            initial: initial[j],
            value,
            factor: x[j],
            low: initial[j] * b.low,
            high: initial[j] * b.high,
            uncertainty: k.and_then(|k| sd.as_ref().map(|s| s[k] * initial[j])),
            identifiable: k.is_some(),
            at_bound,
        });
    }
    if measured.is_some_and(|m| m.modes.iter().any(|m| m.damping_ratio.is_some())) {
        notes.push("measured damping ratios are not fitted (the residuals are the undamped frequencies)".into());
    }
    Ok(assemble(measured, &before, &after, &x, out, iterations, notes, fitted))
}

/// Runs the trust region from `z0`; the best point and the iterations taken.
fn solve(problem: &Problem<'_>, z0: Vec<f64>, iterations: u64) -> Result<(Vec<f64>, u64), Error> {
    // Steihaug's epsilon is both the gradient norm below which no step is taken and the relative
    // tolerance of its conjugate gradients: 1e-13 lets the fit go on to the eigen solver's rounding
    // (relative frequency errors of about 1e-14 times sensitivities of order 1).
    let steihaug = Steihaug::new().with_epsilon(1e-13).map_err(argmin_error)?.with_max_iters(50);
    let solver = TrustRegion::new(steihaug).with_radius(0.5).map_err(argmin_error)?;
    let result = Executor::new(ProblemRef(problem), solver)
        .configure(|s| s.param(z0).max_iters(iterations).target_cost(1e-30))
        .run()
        .map_err(argmin_error)?;
    let state = result.state();
    let z = state.get_best_param().cloned().ok_or_else(|| Error::Analysis("the fit found no point".into()))?;
    Ok((z, state.get_iter()))
}

fn argmin_error(e: argmin::core::Error) -> Error {
    Error::Analysis(format!("calibration: {e}"))
}

/// The problem by reference, so that it is not moved into the solver.
struct ProblemRef<'a, 'b>(&'a Problem<'b>);

impl CostFunction for ProblemRef<'_, '_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, z: &Vec<f64>) -> Result<f64, argmin::core::Error> {
        self.0.cost(z)
    }
}

impl Gradient for ProblemRef<'_, '_> {
    type Param = Vec<f64>;
    type Gradient = Vec<f64>;
    fn gradient(&self, z: &Vec<f64>) -> Result<Vec<f64>, argmin::core::Error> {
        self.0.gradient(z)
    }
}

impl Hessian for ProblemRef<'_, '_> {
    type Param = Vec<f64>;
    type Hessian = Vec<Vec<f64>>;
    fn hessian(&self, z: &Vec<f64>) -> Result<Vec<Vec<f64>>, argmin::core::Error> {
        self.0.hessian(z)
    }
}

/// Standard uncertainty of the free factors: s^2 (J^T J)^-1, s given or from the scatter.
fn uncertainty(e: &Eval, free: &[usize], sigma: Option<f64>, notes: &mut Vec<String>) -> Option<Vec<f64>> {
    let (m, n) = (e.r.len(), free.len());
    if n == 0 {
        return None;
    }
    let s2 = match sigma {
        Some(s) => s * s,
        None if m > n => e.r.iter().map(|r| r * r).sum::<f64>() / (m - n) as f64,
        None => {
            notes.push(format!(
                "{m} residuals for {n} parameters leave no scatter: give the measurement's uncertainty \
                 (--frequency-uncertainty) for the parameters' uncertainty"
            ));
            return None;
        }
    };
    let jtj = Mat::from_fn(n, n, |a, b| e.jx.iter().map(|row| row[free[a]] * row[free[b]]).sum::<f64>());
    let llt = jtj.llt(Side::Lower).ok()?;
    let inv = llt.solve(Mat::<f64>::identity(n, n));
    Some((0..n).map(|k| (s2 * inv[(k, k)]).max(0.0).sqrt()).collect())
}

#[allow(clippy::too_many_arguments)]
fn assemble(
    measured: Option<&MeasuredModes>,
    before: &Eval,
    after: &Eval,
    x: &[f64],
    parameters: Vec<FittedParameter>,
    iterations: u64,
    notes: Vec<String>,
    model: Model,
) -> Calibration {
    let nf = after.frequencies;
    let rms =
        |r: &[f64]| (!r.is_empty()).then(|| 100.0 * (r.iter().map(|r| r * r).sum::<f64>() / r.len() as f64).sqrt());
    let modes = measured.map_or(&[][..], |m| &m.modes[..]);
    let residuals = modes
        .iter()
        .enumerate()
        .map(|(i, m)| Residual {
            measured_mode: m.mode,
            model_mode: after.pairs[i].1,
            measured_hz: m.frequency_hz,
            before_hz: before.pairs[i].0,
            after_hz: after.pairs[i].0,
            before_percent: 100.0 * before.r[i],
            after_percent: 100.0 * after.r[i],
        })
        .collect();
    // d r / d x = (1 / f_m) d f / d x; (p / f) d f / d p = x (f_m / f) d r / d x.
    let sensitivity = after.jx[..nf]
        .iter()
        .enumerate()
        .map(|(i, row)| {
            let scale = modes[i].frequency_hz / after.pairs[i].0;
            row.iter().zip(x).map(|(d, xj)| d * xj * scale).collect()
        })
        .collect();
    Calibration {
        parameters,
        residuals,
        rms_before_percent: rms(&before.r[..nf]),
        rms_after_percent: rms(&after.r[..nf]),
        response_rms_before_percent: rms(&before.r[nf..]),
        response_rms_after_percent: rms(&after.r[nf..]),
        sensitivity,
        iterations,
        notes,
        model,
    }
}
