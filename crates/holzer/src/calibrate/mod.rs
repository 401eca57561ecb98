//! Calibration: model parameters fitted to measured natural frequencies by bounded nonlinear least
//! squares.
//!
//! The residuals are the relative frequency errors (f_model - f_measured) / f_measured of the measured
//! modes, each paired with a model mode as [`crate::modal::compare::compare_modes`] pairs them (by MAC
//! where the measurement has shapes, else in frequency order), re-paired at every evaluation so that a
//! mode that changes places keeps its partner. Each parameter varies as a factor x of its value in the
//! model within `LOW:HIGH` (LOW < 1 < HIGH); the box is kept by x = c + h sin z (c, h the box's centre and half-width), and
//! argmin's trust-region Newton (Steihaug's conjugate gradients) minimises 1/2 |r|^2 in z with the
//! Gauss-Newton Hessian J^T J. The Jacobian is analytic (`sensitivity`) wherever the closed form holds.
//!
//! Before fitting, the columns of the Jacobian are pivoted (largest first, each projected on the ones
//! taken): a parameter whose column is zero (damping, for undamped frequencies) or whose remainder is
//! below [`IDENTIFIABLE`] of its norm (a combination of the others) cannot be told from the data; it is
//! held at its value and flagged. The standard uncertainty of the fitted values is s^2 (J^T J)^-1 with s
//! the given relative frequency uncertainty, else the residual scatter |r|^2 / (m - n).
//!
//! ```
//! use holzer::calibrate::{calibrate, Bound, CalibrateOptions};
//! use holzer::modal::compare::{MeasuredMode, MeasuredModes};
//! use holzer::model::parameter::Parameter;
//! let model = holzer::Model::from_toml(r#"
//!     [[inertia]]
//!     name = "a"
//!     inertia = 0.001
//!     [[inertia]]
//!     name = "b"
//!     inertia = 0.002
//!     [[shaft]]
//!     name = "coupling"
//!     between = ["a", "b"]
//!     stiffness = "2.5e4 N m/rad"
//! "#, "two-mass").unwrap();
//! // The two-mass frequency is sqrt(k (1/Ja + 1/Jb)) / 2 pi: 1.1 times it means k 1.21 times larger.
//! let f = (2.5e4_f64 * 1.21 * (1000.0 + 500.0)).sqrt() / (2.0 * std::f64::consts::PI);
//! let measured = MeasuredModes {
//!     nodes: vec![],
//!     modes: vec![MeasuredMode { mode: 1, frequency_hz: f, damping_ratio: None, shape: vec![] }],
//! };
//! let bound = Bound { parameter: Parameter::parse("shaft.coupling.stiffness").unwrap(), low: 0.5, high: 2.0 };
//! let fit = calibrate(&model, &measured, &[bound], &CalibrateOptions::default()).unwrap();
//! assert!((fit.parameters[0].value / 3.025e4 - 1.0).abs() < 1e-9);
//! # Ok::<(), holzer::Error>(())
//! ```

mod fit;
pub(crate) mod sensitivity;

use serde::Serialize;

use crate::error::Error;
use crate::modal::compare::MeasuredModes;
use crate::model::parameter::Parameter;
use crate::model::Model;

pub use fit::frequency_sensitivities;

/// Smallest part of a Jacobian column, relative to its norm, that must remain after projecting out the
/// columns of the parameters already taken for the parameter to count as identifiable: below it the data
/// tell it from the others only with its uncertainty amplified more than a thousandfold.
pub const IDENTIFIABLE: f64 = 1e-3;

/// Iterations of the trust-region solver when not given.
pub const DEFAULT_ITERATIONS: u64 = 60;

/// A parameter to fit and its bounds, as factors of its value in the model (`LOW:HIGH`, which must
/// include 1).
#[derive(Clone, Debug, PartialEq)]
pub struct Bound {
    /// The model field.
    pub parameter: Parameter,
    /// Lowest factor, > 0.
    pub low: f64,
    /// Highest factor, > `low`.
    pub high: f64,
}

/// Options of [`calibrate`].
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct CalibrateOptions {
    /// Node the model is reduced to (default: the model's reference).
    pub reference: Option<String>,
    /// Standard uncertainty of each measured frequency, relative (0.005 = 0.5 %); without it the
    /// uncertainty of the fitted values comes from the residual scatter.
    pub frequency_uncertainty: Option<f64>,
    /// Most trust-region iterations.
    pub max_iterations: u64,
}

impl Default for CalibrateOptions {
    fn default() -> Self {
        CalibrateOptions { reference: None, frequency_uncertainty: None, max_iterations: DEFAULT_ITERATIONS }
    }
}

/// One fitted parameter.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FittedParameter {
    /// As given to `--vary`.
    pub name: String,
    /// SI unit of the values.
    pub unit: &'static str,
    /// Value in the model.
    pub initial: f64,
    /// Fitted value (the initial one when not identifiable).
    pub value: f64,
    /// `value / initial`.
    pub factor: f64,
    /// Lowest value allowed.
    pub low: f64,
    /// Highest value allowed.
    pub high: f64,
    /// Standard uncertainty of the fitted value, SI; `None` when the data leave no scatter to estimate it
    /// from (as many residuals as parameters and no frequency uncertainty given) or it is not identifiable.
    pub uncertainty: Option<f64>,
    /// False when the data cannot determine it (held at its value).
    pub identifiable: bool,
    /// True when the fit ends on a bound (the data ask for a value outside the range).
    pub at_bound: bool,
}

/// One measured frequency before and after the fit.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Residual {
    /// Its number in the measured file.
    pub measured_mode: usize,
    /// The elastic model mode it is paired with after the fit (1 = first elastic mode).
    pub model_mode: usize,
    /// Measured frequency, Hz.
    pub measured_hz: f64,
    /// Model frequency before the fit, Hz.
    pub before_hz: f64,
    /// Model frequency after the fit, Hz.
    pub after_hz: f64,
    /// Relative error before, %.
    pub before_percent: f64,
    /// Relative error after, %.
    pub after_percent: f64,
}

/// The result of [`calibrate`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Calibration {
    /// The parameters, in the order given.
    pub parameters: Vec<FittedParameter>,
    /// The measured frequencies, in file order.
    pub residuals: Vec<Residual>,
    /// RMS of the relative frequency errors before the fit, % (`None` without measured frequencies).
    pub rms_before_percent: Option<f64>,
    /// RMS after, %.
    pub rms_after_percent: Option<f64>,
    /// RMS of the caller's residuals ([`ExtraResiduals`]: the order responses' misfit relative to each
    /// measured series' RMS) before the fit, % (`None` without them).
    pub response_rms_before_percent: Option<f64>,
    /// The same after the fit, %.
    pub response_rms_after_percent: Option<f64>,
    /// Sensitivities at the fit: `sensitivity[i][j]` = (p_j / f_i) d f_i / d p_j, the relative change of
    /// measured mode i's partner per relative change of parameter j (dimensionless).
    pub sensitivity: Vec<Vec<f64>>,
    /// Trust-region iterations taken.
    pub iterations: u64,
    /// What the fit could not do or assumed.
    pub notes: Vec<String>,
    /// The model with the fitted values.
    #[serde(skip)]
    pub model: Model,
}

/// Residuals beyond the natural frequencies that a caller computes from a trial model (the order
/// responses of [`crate::Study`]'s calibration, which need the forced response), dimensionless and of
/// comparable weight (e.g. differences relative to each measured series' RMS). Their Jacobian is taken by
/// central differences.
pub trait ExtraResiduals {
    /// The residuals of `model`; the same number at every trial model.
    ///
    /// # Errors
    /// Whatever the analysis behind them returns.
    fn residuals(&self, model: &Model) -> Result<Vec<f64>, Error>;
}

/// As [`calibrate`], with measured frequencies, the caller's residuals `extra`, or both.
///
/// # Errors
/// As [`calibrate`]; [`Error::Input`] when neither frequencies nor `extra` are given.
pub fn calibrate_with(
    model: &Model,
    measured: Option<&MeasuredModes>,
    extra: Option<&dyn ExtraResiduals>,
    bounds: &[Bound],
    options: &CalibrateOptions,
) -> Result<Calibration, Error> {
    if measured.is_none() && extra.is_none() {
        return Err(Error::Input("nothing measured to calibrate against".into()));
    }
    let initial = checked(model, measured, bounds)?;
    fit::run(model, measured, extra, bounds, &initial, options)
}

/// Fits the `bounds`' parameters of `model` to the `measured` natural frequencies (see the module
/// documentation).
///
/// # Errors
/// [`Error::Input`] for an unknown parameter, a parameter that is 0 in the model (a factor cannot move
/// it), bounds that are not 0 < LOW < 1 < HIGH, the same parameter twice, no measured modes or more
/// than the model has, a shape node the model does not have; [`Error::Analysis`] when a modal analysis
/// fails at a trial point.
pub fn calibrate(
    model: &Model,
    measured: &MeasuredModes,
    bounds: &[Bound],
    options: &CalibrateOptions,
) -> Result<Calibration, Error> {
    calibrate_with(model, Some(measured), None, bounds, options)
}

/// The parameters' values in the model, after checking the request.
fn checked(model: &Model, measured: Option<&MeasuredModes>, bounds: &[Bound]) -> Result<Vec<f64>, Error> {
    if bounds.is_empty() {
        return Err(Error::Input("nothing to calibrate: give at least one parameter (--vary NAME=LOW:HIGH)".into()));
    }
    if measured.is_some_and(|m| m.modes.is_empty()) {
        return Err(Error::Input("the measured file has no modes".into()));
    }
    let mut initial = Vec::with_capacity(bounds.len());
    for (k, b) in bounds.iter().enumerate() {
        let p = &b.parameter;
        if bounds[..k].iter().any(|o| o.parameter == *p) {
            return Err(Error::Input(format!("{p} is given twice")));
        }
        let v = model.parameter(p).map_err(Error::Input)?;
        if v == 0.0 {
            return Err(Error::Input(format!("{p} is 0 in the model: a factor cannot vary it")));
        }
        if !(b.low > 0.0 && b.low < 1.0 && b.high > 1.0 && b.high.is_finite()) {
            return Err(Error::Input(format!(
                "{p}={}:{}: the range of factors must satisfy 0 < LOW < 1 < HIGH (it must hold the model's \
                 value inside)",
                b.low, b.high
            )));
        }
        initial.push(v);
    }
    Ok(initial)
}
