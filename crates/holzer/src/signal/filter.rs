//! Zero-phase low-pass filtering and differentiation of uniformly sampled signals.

use std::f64::consts::PI;

use super::check_finite;
use crate::error::Error;

/// Length of the padding at each end, in periods of the cut-off: the start-up transient of a ramp decays to
/// about 1e-10 of the filter's lag in that time.
const PAD_PERIODS: f64 = 10.0;

/// One second-order section, direct form II transposed.
#[derive(Clone, Copy)]
struct Biquad {
    b0: f64,
    b1: f64,
    b2: f64,
    a1: f64,
    a2: f64,
}

impl Biquad {
    /// A low-pass section with quality factor `q` by the bilinear transform, pre-warped at the cut-off
    /// (`k` = tan(pi fc / fs)): unit gain at 0, zero at the Nyquist frequency.
    fn lowpass(k: f64, q: f64) -> Biquad {
        let norm = 1.0 / (1.0 + k / q + k * k);
        let b0 = k * k * norm;
        Biquad { b0, b1: 2.0 * b0, b2: b0, a1: 2.0 * (k * k - 1.0) * norm, a2: (1.0 - k / q + k * k) * norm }
    }

    /// Filters `x` in place, starting from the steady state of a constant input equal to `x[0]`.
    fn run(&self, x: &mut [f64]) {
        let Some(&x0) = x.first() else { return };
        let mut z2 = (self.b2 - self.a2) * x0;
        let mut z1 = (self.b1 - self.a1) * x0 + z2;
        for v in x.iter_mut() {
            let input = *v;
            let y = self.b0 * input + z1;
            z1 = self.b1 * input - self.a1 * y + z2;
            z2 = self.b2 * input - self.a2 * y;
            *v = y;
        }
    }
}

/// A zero-phase low-pass: a fourth-order Butterworth filter (two second-order sections, bilinear transform
/// pre-warped at the cut-off) run forwards and then backwards over the record.
///
/// The forward-backward pass has no phase shift (no delay) at any frequency and the squared magnitude of the
/// Butterworth filter, |H(f)|^2 = 1 / (1 + (tan(pi f / fs) / tan(pi fc / fs))^8): 0.5 (-6 dB) at the
/// cut-off `cutoff_hz`, above 0.996 below half of it, below 0.004 above twice it. The ends are padded with
/// the record's odd reflection (2 x_0 - x_i, over 10 periods of the cut-off or the whole record if shorter)
/// and each pass starts from the steady state of its first value, so that the ends carry no start-up
/// transient for signals that are locally linear there. `sample_rate` in Hz.
///
/// # Errors
/// [`Error::Input`] when a value is not finite, the record has fewer than 2 samples, or the cut-off is not
/// inside (0, sample_rate / 2).
pub fn zero_phase_lowpass(values: &[f64], sample_rate: f64, cutoff_hz: f64) -> Result<Vec<f64>, Error> {
    check_finite("signal", values)?;
    if values.len() < 2 {
        return Err(Error::Input(format!("filtering needs at least two samples, got {}", values.len())));
    }
    if !(sample_rate.is_finite() && sample_rate > 0.0) {
        return Err(Error::Input(format!("the sample rate must be positive, got {sample_rate} Hz")));
    }
    if !(cutoff_hz.is_finite() && cutoff_hz > 0.0 && cutoff_hz < 0.5 * sample_rate) {
        return Err(Error::Input(format!(
            "the cut-off frequency must lie between 0 and half the sample rate ({} Hz), got {cutoff_hz} Hz",
            0.5 * sample_rate
        )));
    }
    let k = (PI * cutoff_hz / sample_rate).tan();
    // Fourth-order Butterworth: poles at angles 5/8 pi and 7/8 pi, Q = 1 / (2 cos(pi/8)), 1 / (2 cos(3 pi/8)).
    let sections =
        [Biquad::lowpass(k, 1.0 / (2.0 * (PI / 8.0).cos())), Biquad::lowpass(k, 1.0 / (2.0 * (3.0 * PI / 8.0).cos()))];
    let n = values.len();
    let pad = ((PAD_PERIODS * sample_rate / cutoff_hz).ceil() as usize).clamp(1, n - 1);
    let mut x = Vec::with_capacity(n + 2 * pad);
    let (first, last) = (values[0], values[n - 1]);
    x.extend((1..=pad).rev().map(|i| 2.0 * first - values[i]));
    x.extend_from_slice(values);
    x.extend((1..=pad).map(|i| 2.0 * last - values[n - 1 - i]));
    for s in &sections {
        s.run(&mut x);
    }
    x.reverse();
    for s in &sections {
        s.run(&mut x);
    }
    x.reverse();
    Ok(x[pad..pad + n].to_vec())
}

/// The derivative of a signal sampled every `step` (s): central differences (x_{i+1} - x_{i-1}) / (2 step)
/// inside, the second-order one-sided formulas (-3 x_0 + 4 x_1 - x_2) / (2 step) and its mirror at the ends.
/// Central differences have no phase shift; their gain at frequency f is sin(2 pi f step) / (2 pi f step),
/// 1 - (2 pi f step)^2 / 6 for f well below the sample rate.
///
/// # Errors
/// [`Error::Input`] when a value is not finite, `step` is not positive, or fewer than 3 samples are given.
pub fn derivative(values: &[f64], step: f64) -> Result<Vec<f64>, Error> {
    check_finite("signal", values)?;
    if !(step.is_finite() && step > 0.0) {
        return Err(Error::Input(format!("the time step must be positive, got {step} s")));
    }
    let n = values.len();
    if n < 3 {
        return Err(Error::Input(format!("differentiation needs at least three samples, got {n}")));
    }
    let h2 = 0.5 / step;
    let mut d = Vec::with_capacity(n);
    d.push((-3.0 * values[0] + 4.0 * values[1] - values[2]) * h2);
    d.extend(values.windows(3).map(|w| (w[2] - w[0]) * h2));
    d.push((3.0 * values[n - 1] - 4.0 * values[n - 2] + values[n - 3]) * h2);
    Ok(d)
}
