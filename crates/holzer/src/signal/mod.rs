//! Signals: order analysis of any trace, simulated or measured, and engine-torque reconstruction.
//!
//! Everything here works on plain slices (the `holzer` command reads the CSV files), in SI units: time in s,
//! angle in rad, speed in rad/s; a signal keeps its own unit (N m, rad, rad/s, ...) and its amplitudes are in
//! that unit. Results are plain serialisable structs.
//!
//! # Pieces
//!
//! - **Crank angle** from a recorded angle (strictly increasing; [`unwrap_angle`] for a wrapped one), from a
//!   speed ([`integrate_speed`], trapezoidal rule) or from encoder pulses ([`encoder_speed`]: angle at each
//!   pulse and speed at the midpoints); [`interpolate`] carries an angle trace to the times of another signal.
//! - **Resampling** from time to equal crank-angle increments ([`resample_to_angle`]): the signal is taken as a
//!   function of the crank angle through the pairs (angle_j, x_j) and interpolated, linearly or with local
//!   cubics ([`Interpolation`]), at whole-cycle grids counted from the angle trace's zero.
//! - **Order analysis** ([`order_analysis`]): one real FFT per window of whole cycles; amplitude and phase per
//!   order, mean and peak-to-peak per window, the mean speed of the window, and the coherent average over the
//!   windows. [`OrderAnalysis::tracking`] gives chosen orders against speed (a run-up),
//!   [`OrderAnalysis::speed_order_map`] the amplitude of every order in speed bins (a colour map).
//! - **Engine-torque reconstruction** (`reconstruct`): T_e = J_e dw_e/dt + C_e w_e + T_c (+ c_s (w_e - w_r)
//!   when the torque meter reads the elastic torque only), with a zero-phase derivative.
//!
//! # Conventions
//!
//! A signal x is analysed as x(theta) = mean + sum_q A_q cos(q theta + phi_q) over a window, with theta the
//! crank angle in rad from the angle trace's zero (not from the window's start), q the order (per revolution),
//! A_q >= 0 the single-sided amplitude in the signal's unit and phi_q in degrees in (-180, 180]. A cycle is
//! `cycle_revolutions` revolutions (2 for a four-stroke engine, 1 for a two-stroke or for orders of a shaft);
//! cycle c covers the angles [c Theta, (c + 1) Theta) with Theta = 2 pi cycle_revolutions, so the orders
//! resolved in a window of m cycles are k / (m cycle_revolutions), k = 1, 2, ...
//!
//! # Failure modes
//!
//! [`crate::Error::Input`] for data that cannot be analysed as given, always naming the sample (index from 0):
//! lengths that differ, values that are not finite, times or angles that do not increase strictly, a record
//! shorter than one window, orders that the window does not resolve or above the Nyquist order.

mod filter;
mod orders;
pub mod reconstruct;
mod resample;

pub use filter::{derivative, zero_phase_lowpass};
pub use orders::{
    order_analysis, OrderAnalysis, OrderOptions, OrderTrack, OrderTracking, Spectrum, SpeedOrderMap, Window,
};
pub use reconstruct::{engine_side, reconstruct, EngineSide, ReconstructOptions, Reconstruction, TorqueReading};
pub use resample::{interpolate, resample_to_angle, AngleSignal, Interpolation};

use serde::Serialize;

use crate::error::Error;

/// 60 / (2 pi): rad/s to rpm.
pub const RPM_PER_RAD_S: f64 = 60.0 / (2.0 * std::f64::consts::PI);

/// Checks that every value of `values` (named `what` in messages) is finite.
///
/// # Errors
/// [`Error::Input`] naming the first sample that is NaN or infinite.
pub fn check_finite(what: &str, values: &[f64]) -> Result<(), Error> {
    match values.iter().position(|v| !(v.abs() <= MAX_SAMPLE)) {
        Some(i) if values[i].is_finite() => Err(Error::Input(format!(
            "{what}: sample {i} ({:e}) is beyond any physical signal in SI units (|x| <= {MAX_SAMPLE:e}); its sums \
             would overflow",
            values[i]
        ))),
        Some(i) => Err(Error::Input(format!("{what}: sample {i} is not a finite number ({})", values[i]))),
        None => Ok(()),
    }
}

/// Largest magnitude a measured sample may have (SI): far above any torque, stress or speed a machine has,
/// far below where a sum of 10^6 samples or their squares would overflow.
pub const MAX_SAMPLE: f64 = 1e30;

/// Checks that `values` (named `what`) are finite and strictly increasing.
///
/// # Errors
/// [`Error::Input`] naming the first sample that is not finite or not larger than the one before.
pub fn check_increasing(what: &str, values: &[f64]) -> Result<(), Error> {
    // One pass; a NaN fails `v > prev` too, so the slow path below tells which it is.
    let mut prev = f64::NEG_INFINITY;
    let mut bad = None;
    for (i, &v) in values.iter().enumerate() {
        if !(v > prev && v < f64::INFINITY) {
            bad = Some(i);
            break;
        }
        prev = v;
    }
    let Some(i) = bad else { return Ok(()) };
    check_finite(what, &values[..=i])?;
    Err(Error::Input(format!(
        "{what}: sample {i} ({}) is not larger than sample {} ({}); it must increase strictly",
        values[i],
        i - 1,
        values[i - 1]
    )))
}

/// Checks that two series have the same length.
pub(crate) fn check_same_length(a: (&str, usize), b: (&str, usize)) -> Result<(), Error> {
    if a.1 != b.1 {
        return Err(Error::Input(format!("{} has {} samples but {} has {}", a.0, a.1, b.0, b.1)));
    }
    Ok(())
}

/// The crank angle from a speed trace: theta_0 = `start_angle`, theta_{i+1} = theta_i + (t_{i+1} - t_i)
/// (w_i + w_{i+1}) / 2 (trapezoidal rule; error per step -(dt^3 / 12) w'', so O(dt^2) over a record).
/// `time` in s, `speed` in rad/s, result in rad, one value per sample.
///
/// # Errors
/// [`Error::Input`] when the lengths differ, time does not increase strictly, a value is not finite, or the
/// resulting angle does not increase strictly (the speed is not positive there).
pub fn integrate_speed(time: &[f64], speed: &[f64], start_angle: f64) -> Result<Vec<f64>, Error> {
    check_same_length(("time", time.len()), ("speed", speed.len()))?;
    check_increasing("time", time)?;
    check_finite("speed", speed)?;
    if !start_angle.is_finite() {
        return Err(Error::Input(format!("start angle {start_angle} is not finite")));
    }
    let mut angle = Vec::with_capacity(time.len());
    let mut theta = start_angle;
    for i in 0..time.len() {
        if i > 0 {
            let step = 0.5 * (time[i] - time[i - 1]) * (speed[i] + speed[i - 1]);
            if step <= 0.0 {
                return Err(Error::Input(format!(
                    "speed: the angle integrated from the speed does not increase between sample {} and sample {i} \
                     (speeds {} and {} rad/s); the crank must turn in the positive direction",
                    i - 1,
                    speed[i - 1],
                    speed[i]
                )));
            }
            theta += step;
        }
        angle.push(theta);
    }
    Ok(angle)
}

/// Unwraps an angle that jumps back by about `period` (rad, e.g. 2 pi, or 4 pi for a crank angle measured
/// over 0..720 deg): every drop of more than half a period adds one period. The result must increase
/// strictly.
///
/// # Errors
/// [`Error::Input`] when `period` is not positive, a value is not finite, or the unwrapped angle does not
/// increase strictly (naming the sample).
pub fn unwrap_angle(angle: &[f64], period: f64) -> Result<Vec<f64>, Error> {
    if !(period.is_finite() && period > 0.0) {
        return Err(Error::Input(format!("unwrap period must be a positive angle, got {period}")));
    }
    check_finite("angle", angle)?;
    let mut offset = 0.0;
    let mut out = Vec::with_capacity(angle.len());
    for (i, &a) in angle.iter().enumerate() {
        if i > 0 && a - angle[i - 1] < -0.5 * period {
            offset += period;
        }
        out.push(a + offset);
    }
    check_increasing("unwrapped angle", &out)?;
    Ok(out)
}

/// The speed of a shaft from the timestamps of an encoder's pulses.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EncoderSpeed {
    /// Pulses per revolution.
    pub teeth: usize,
    /// The pulse timestamps, s (as given).
    pub pulse_time: Vec<f64>,
    /// Angle at each pulse, rad: 2 pi i / teeth from the first pulse (an angle trace for
    /// [`order_analysis`]).
    pub pulse_angle: Vec<f64>,
    /// Midpoints between consecutive pulses, s (one fewer than the pulses).
    pub time: Vec<f64>,
    /// Mean speed between consecutive pulses, (2 pi / teeth) / dt, rad/s, at [`EncoderSpeed::time`]. It is the
    /// speed at the midpoint to second order: the mean of w over an interval dt is w(t_mid) + w'' dt^2 / 24 + ...
    pub speed: Vec<f64>,
}

/// Angular speed from encoder pulse timestamps (`teeth` equally spaced pulses per revolution, no missing
/// tooth): speed (2 pi / teeth) / (t_{i+1} - t_i) at the midpoints, and the angle 2 pi i / teeth at each pulse.
///
/// # Errors
/// [`Error::Input`] for `teeth` = 0, fewer than two pulses, a timestamp that is not finite or not later than
/// the one before (naming its index).
pub fn encoder_speed(pulse_times: &[f64], teeth: usize) -> Result<EncoderSpeed, Error> {
    if teeth == 0 {
        return Err(Error::Input("encoder: teeth per revolution must be at least 1".into()));
    }
    if pulse_times.len() < 2 {
        return Err(Error::Input(format!("encoder: {} pulse(s); at least two are needed", pulse_times.len())));
    }
    check_increasing("encoder pulse timestamps", pulse_times)?;
    let pitch = 2.0 * std::f64::consts::PI / teeth as f64;
    let pulse_angle = (0..pulse_times.len()).map(|i| pitch * i as f64).collect();
    let time = pulse_times.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect();
    let speed = pulse_times.windows(2).map(|w| pitch / (w[1] - w[0])).collect();
    Ok(EncoderSpeed { teeth, pulse_time: pulse_times.to_vec(), pulse_angle, time, speed })
}
