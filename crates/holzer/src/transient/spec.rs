//! What a time-domain run returns ([`Traces`]) and the checks of its spec ([`SimulationSpec`], a model type).

use serde::Serialize;

use crate::error::Error;
use crate::model::simulation::{Hysteresis, SimulationSpec, SpeedControl, SpeedLaw, TorqueLaw};

/// One recorded quantity at one place.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Trace {
    /// `angle`, `speed`, `twist`, `torque` or `reaction`.
    pub quantity: &'static str,
    /// Node, shaft, shaft element (`<shaft>/k`) or damper.
    pub at: String,
    /// Unit of the values.
    pub unit: &'static str,
    /// Values aligned with [`Traces::time`].
    pub values: Vec<f64>,
}

/// The result of a time-domain run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Traces {
    /// Reference node of the system.
    pub reference: String,
    /// Recorded times, s.
    pub time: Vec<f64>,
    /// The recorded series, in the order asked for.
    pub series: Vec<Trace>,
    /// Accepted steps.
    pub steps: usize,
    /// Rejected steps (adaptive only).
    pub rejected_steps: usize,
    /// Most solves in one step (1 without state-dependent torques).
    pub max_iterations: usize,
    /// Smallest and largest accepted step, s.
    pub step_range: (f64, f64),
    /// The equivalent-viscous reference frequency used for loss factors, rad/s, when one serves every
    /// element ([`Hysteresis::FirstMode`], [`Hysteresis::Frequency`]).
    pub hysteresis_frequency: Option<f64>,
    /// The reference frequency (rad/s) of each shaft, damper or coupling with a loss factor.
    pub hysteresis_frequencies: Vec<(String, f64)>,
    /// Remarks (what was approximated or left out).
    pub notes: Vec<String>,
    /// Peaks of rated couplings against their maximum torques (T_Kmax1, T_Kmax2); none without one.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub checks: Vec<crate::forced::checks::Check>,
}

impl Traces {
    /// The series of `quantity` at `at`, if recorded.
    pub fn find(&self, quantity: &str, at: &str) -> Option<&Trace> {
        self.series.iter().find(|s| s.quantity == quantity && s.at == at)
    }
}

pub(super) fn check_spec(spec: &SimulationSpec) -> Result<(), Error> {
    let bad = |m: String| Err(Error::Input(m));
    if !(spec.duration > 0.0 && spec.duration.is_finite()) {
        return bad(format!("simulation duration must be a finite time > 0 s, got {}", spec.duration));
    }
    if !(spec.step > 0.0 && spec.step.is_finite()) {
        return bad(format!("time step must be > 0 s, got {}", spec.step));
    }
    if spec.step > spec.duration {
        return bad(format!("time step {} s is larger than the duration {} s", spec.step, spec.duration));
    }
    if spec.adaptive.is_none() && spec.duration / spec.step > 1e10 {
        return bad(format!("{:.3e} steps of {} s: at most 1e10", spec.duration / spec.step, spec.step));
    }
    if spec.record_every == 0 {
        return bad("record_every must be at least 1".into());
    }
    if !(spec.tolerance > 0.0 && spec.tolerance < 1.0) {
        return bad(format!("iteration tolerance must be in (0, 1), got {}", spec.tolerance));
    }
    if spec.max_iterations < 2 {
        return bad(format!("max_iterations must be at least 2, got {}", spec.max_iterations));
    }
    if let Hysteresis::Frequency(w) = spec.hysteresis {
        if !(w > 0.0 && w.is_finite()) {
            return bad(format!("hysteresis reference frequency must be > 0 rad/s, got {w}"));
        }
    }
    if let Some(ad) = spec.adaptive {
        if !(ad.tolerance > 0.0 && ad.tolerance.is_finite()) {
            return bad(format!("adaptive step tolerance must be > 0 rad, got {}", ad.tolerance));
        }
        if !(ad.min_step > 0.0 && ad.min_step <= spec.step && spec.step <= ad.max_step && ad.max_step.is_finite()) {
            return bad(format!(
                "adaptive step: need 0 < min_step <= step <= max_step, got {} <= {} <= {}",
                ad.min_step, spec.step, ad.max_step
            ));
        }
    }
    Ok(())
}

pub(super) fn check_control(c: &SpeedControl, node: &str) -> Result<(), Error> {
    let ok = c.proportional_gain > 0.0
        && c.proportional_gain.is_finite()
        && c.integral_gain >= 0.0
        && c.integral_gain.is_finite()
        && c.torque_limit > 0.0;
    if ok {
        Ok(())
    } else {
        Err(Error::Input(format!(
            "drive at '{node}': the speed controller needs proportional_gain > 0, integral_gain >= 0 (finite) \
             and torque_limit > 0, got {}, {}, {}",
            c.proportional_gain, c.integral_gain, c.torque_limit
        )))
    }
}

pub(super) fn check_law(law: &SpeedLaw, node: &str) -> Result<(), Error> {
    let ok = match *law {
        SpeedLaw::Constant { speed } => speed.is_finite(),
        SpeedLaw::Ramp { start_speed, rate, end_speed } => {
            start_speed.is_finite()
                && rate.is_finite()
                && end_speed.is_none_or(|e| e.is_finite() && (e == start_speed || (e - start_speed) * rate > 0.0))
        }
    };
    if ok {
        Ok(())
    } else {
        Err(Error::Input(format!(
            "drive at '{node}': speeds and rate must be finite, and a ramp with an end speed must move towards it"
        )))
    }
}

pub(super) fn check_table(xs: &[f64], ys: &[f64], node: &str, what: &str, unit: &str) -> Result<(), Error> {
    if xs.is_empty() || xs.len() != ys.len() {
        return Err(Error::Input(format!(
            "torque at '{node}': the {what} table needs as many torques as {what}s, at least one ({} and {})",
            xs.len(),
            ys.len()
        )));
    }
    if let Some(x) = xs.iter().chain(ys).find(|x| !x.is_finite()) {
        return Err(Error::Input(format!("torque at '{node}': {what} table has a value that is not finite: {x}")));
    }
    if let Some(k) = (1..xs.len()).find(|&k| xs[k] <= xs[k - 1]) {
        return Err(Error::Input(format!(
            "torque at '{node}': the {what}s must increase strictly, but {what} {} is {} {unit} after {} {unit}",
            k + 1,
            xs[k],
            xs[k - 1]
        )));
    }
    Ok(())
}

pub(super) fn check_torque_law(law: &TorqueLaw, node: &str) -> Result<(), Error> {
    match law {
        TorqueLaw::Constant { torque } if !torque.is_finite() => {
            Err(Error::Input(format!("torque at '{node}': not finite: {torque}")))
        }
        TorqueLaw::Quadratic { coefficient } if !(*coefficient >= 0.0 && coefficient.is_finite()) => {
            Err(Error::Input(format!("torque at '{node}': the quadratic coefficient must be >= 0, got {coefficient}")))
        }
        TorqueLaw::SpeedTable { speeds, torques } => check_table(speeds, torques, node, "speed", "rad/s"),
        TorqueLaw::TimeSeries { times, torques } => check_table(times, torques, node, "time", "s"),
        _ => Ok(()),
    }
}
