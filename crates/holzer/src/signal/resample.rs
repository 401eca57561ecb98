//! Interpolation and resampling from time to equal crank-angle increments.

use serde::Serialize;

use super::{check_finite, check_increasing, check_same_length};
use crate::error::Error;

/// How values between samples are found.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Interpolation {
    /// The straight line through the two neighbours. Error at most h^2 / 8 max|x''| for node spacing h; a
    /// harmonic A cos(q theta) sampled every h rad is off by at most A (q h)^2 / 8.
    Linear,
    /// The cubic through the four nearest samples (Lagrange, non-uniform nodes; the two nearest on either
    /// side, shifted inwards at the ends). Error at most 3/128 h^4 max|x''''| inside (a harmonic: 0.0234 A
    /// (q h)^4); at the first and last interval 1/24 h^4 max|x''''|. Needs four samples, else linear.
    #[default]
    Cubic,
}

/// Interpolates in the samples (xs, ys), caching the coefficients of the current interval (linear) or node
/// set (cubic: the values divided by the Lagrange denominators), so that several points in one interval
/// cost a few multiplications each.
struct Interpolator<'a> {
    xs: &'a [f64],
    ys: &'a [f64],
    cubic: bool,
    start: usize,
    x: [f64; 4],
    c: [f64; 4],
}

impl<'a> Interpolator<'a> {
    fn new(xs: &'a [f64], ys: &'a [f64], how: Interpolation) -> Self {
        let cubic = how == Interpolation::Cubic && xs.len() >= 4;
        Interpolator { xs, ys, cubic, start: usize::MAX, x: [0.0; 4], c: [0.0; 4] }
    }

    /// The value at `t` in the interval [xs[j], xs[j + 1]].
    #[inline]
    fn at(&mut self, j: usize, t: f64) -> f64 {
        let (xs, ys) = (self.xs, self.ys);
        if !self.cubic {
            if j != self.start {
                self.start = j;
                self.x[0] = xs[j];
                self.c[0] = ys[j];
                self.c[1] = (ys[j + 1] - ys[j]) / (xs[j + 1] - xs[j]);
            }
            return self.c[0] + (t - self.x[0]) * self.c[1];
        }
        let s = j.saturating_sub(1).min(xs.len() - 4);
        if s != self.start {
            self.start = s;
            let x = [xs[s], xs[s + 1], xs[s + 2], xs[s + 3]];
            self.x = x;
            self.c = [
                ys[s] / ((x[0] - x[1]) * (x[0] - x[2]) * (x[0] - x[3])),
                ys[s + 1] / ((x[1] - x[0]) * (x[1] - x[2]) * (x[1] - x[3])),
                ys[s + 2] / ((x[2] - x[0]) * (x[2] - x[1]) * (x[2] - x[3])),
                ys[s + 3] / ((x[3] - x[0]) * (x[3] - x[1]) * (x[3] - x[2])),
            ];
        }
        let (d0, d1, d2, d3) = (t - self.x[0], t - self.x[1], t - self.x[2], t - self.x[3]);
        let (p01, p23) = (d0 * d1, d2 * d3);
        d1 * p23 * self.c[0] + d0 * p23 * self.c[1] + p01 * d3 * self.c[2] + p01 * d2 * self.c[3]
    }
}

/// Moves `j` to the interval [xs[j], xs[j + 1]] holding `t` (xs[0] <= t <= xs[last]), walking forward from
/// the current `j` (O(1) amortised for increasing queries) or searching when `t` lies behind it.
#[inline]
fn locate(xs: &[f64], t: f64, j: &mut usize) {
    let last = xs.len() - 2;
    if t < xs[*j] {
        *j = xs.partition_point(|&x| x <= t).saturating_sub(1).min(last);
        return;
    }
    while *j < last && xs[*j + 1] <= t {
        *j += 1;
    }
}

/// The values of the function sampled as (xs, ys) at the points `at`, interpolated as `how` says.
///
/// `xs` must increase strictly; every point of `at` must lie in `[xs[0], xs[last]]` (no extrapolation). Cost
/// O(len) for increasing `at`, O(log len) per point otherwise.
///
/// # Errors
/// [`Error::Input`] when the lengths of `xs` and `ys` differ, fewer than two samples are given, `xs` does not
/// increase strictly, a value is not finite, or a point lies outside the samples (naming it).
pub fn interpolate(xs: &[f64], ys: &[f64], at: &[f64], how: Interpolation) -> Result<Vec<f64>, Error> {
    check_same_length(("abscissae", xs.len()), ("values", ys.len()))?;
    if xs.len() < 2 {
        return Err(Error::Input(format!("interpolation needs at least two samples, got {}", xs.len())));
    }
    check_increasing("abscissae", xs)?;
    check_finite("values", ys)?;
    check_finite("interpolation points", at)?;
    let (lo, hi) = (xs[0], xs[xs.len() - 1]);
    let mut j = 0;
    let mut f = Interpolator::new(xs, ys, how);
    let mut out = Vec::with_capacity(at.len());
    for (i, &t) in at.iter().enumerate() {
        if t < lo || t > hi {
            return Err(Error::Input(format!("interpolation point {i} ({t}) lies outside the samples [{lo}, {hi}]")));
        }
        locate(xs, t, &mut j);
        out.push(f.at(j, t));
    }
    Ok(out)
}

/// A signal resampled at equal crank-angle increments over whole cycles.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AngleSignal {
    /// Revolutions per cycle.
    pub cycle_revolutions: f64,
    /// Samples per cycle.
    pub samples_per_cycle: usize,
    /// Index of the first complete cycle: it starts at the angle `first_cycle` 2 pi cycle_revolutions.
    pub first_cycle: i64,
    /// Number of complete cycles.
    pub cycles: usize,
    /// Angle between samples, rad.
    pub angle_step: f64,
    /// `cycles * samples_per_cycle` values: value n at the angle first_cycle Theta + n angle_step.
    pub values: Vec<f64>,
    /// Time at each cycle boundary, s (`cycles + 1` values): cycle c of this record runs from
    /// `cycle_times[c]` to `cycle_times[c + 1]`.
    pub cycle_times: Vec<f64>,
}

/// Complete cycles in the angle record: (first cycle index, number of cycles).
pub(crate) fn cycle_span(angle: &[f64], cycle_angle: f64) -> (i64, usize) {
    let first = (angle[0] / cycle_angle).ceil();
    let last = (angle[angle.len() - 1] / cycle_angle).floor();
    (first as i64, (last - first).max(0.0) as usize)
}

/// The most samples of the record in any complete cycle.
pub(crate) fn most_samples_per_cycle(angle: &[f64], cycle_angle: f64, first: i64, cycles: usize) -> usize {
    let mut most = 0;
    let mut lo = angle.partition_point(|&a| a < first as f64 * cycle_angle);
    for c in 0..cycles {
        let end = (first + c as i64 + 1) as f64 * cycle_angle;
        let hi = lo + angle[lo..].partition_point(|&a| a < end);
        most = most.max(hi - lo);
        lo = hi;
    }
    most
}

/// Resamples `signal`, sampled at `time` with the crank angle `angle` (rad, one value per sample, strictly
/// increasing: the angle trace interpolated to these times if it was recorded elsewhere), at
/// `samples_per_cycle` equal angle steps per cycle of `cycle_revolutions` revolutions, over every complete
/// cycle (cycles counted from angle 0, see the module docs). The signal is interpolated as a function of the
/// angle through the pairs (angle_j, signal_j); with linear interpolation this is the same as interpolating
/// the angle and the signal linearly in time. The cycle boundary times are interpolated in the same way.
///
/// No anti-alias filter is applied: with fewer samples per cycle than the record has in a cycle, orders above
/// the new Nyquist order fold back. [`super::order_analysis`]'s default takes at least as many.
///
/// # Errors
/// [`Error::Input`] when the lengths differ, a value is not finite, time or angle do not increase strictly,
/// `cycle_revolutions` is not positive, `samples_per_cycle` < 4, or the record holds no complete cycle.
pub fn resample_to_angle(
    time: &[f64],
    angle: &[f64],
    signal: &[f64],
    cycle_revolutions: f64,
    samples_per_cycle: usize,
    how: Interpolation,
) -> Result<AngleSignal, Error> {
    check_same_length(("time", time.len()), ("angle", angle.len()))?;
    check_same_length(("angle", angle.len()), ("signal", signal.len()))?;
    if !(cycle_revolutions.is_finite() && cycle_revolutions > 0.0) {
        return Err(Error::Input(format!("revolutions per cycle must be positive, got {cycle_revolutions}")));
    }
    if samples_per_cycle < 4 {
        return Err(Error::Input(format!("samples per cycle must be at least 4, got {samples_per_cycle}")));
    }
    if time.len() < 2 {
        return Err(Error::Input(format!("the record has {} sample(s); at least two are needed", time.len())));
    }
    check_increasing("time", time)?;
    check_increasing("angle", angle)?;
    check_finite("signal", signal)?;
    resample_checked(time, angle, signal, cycle_revolutions, samples_per_cycle, how)
}

/// [`resample_to_angle`] for inputs already checked.
pub(crate) fn resample_checked(
    time: &[f64],
    angle: &[f64],
    signal: &[f64],
    cycle_revolutions: f64,
    samples_per_cycle: usize,
    how: Interpolation,
) -> Result<AngleSignal, Error> {
    let cycle_angle = 2.0 * std::f64::consts::PI * cycle_revolutions;
    let (first, cycles) = cycle_span(angle, cycle_angle);
    if cycles == 0 {
        return Err(Error::Input(format!(
            "the record turns {:.4} revolutions (angle {} .. {} rad) and holds no complete cycle of {} \
             revolutions counted from angle 0",
            (angle[angle.len() - 1] - angle[0]) / (2.0 * std::f64::consts::PI),
            angle[0],
            angle[angle.len() - 1],
            cycle_revolutions
        )));
    }
    let n = samples_per_cycle;
    // An honest record has samples in every cycle; far more resampled points than measured ones means an
    // angle that jumps (a wrong sample) or a record too coarse to resolve a cycle: refuse before allocating.
    let budget = 64 * angle.len() + (1 << 22);
    if cycles.saturating_mul(n) > budget {
        let i = (1..angle.len()).max_by(|&a, &b| (angle[a] - angle[a - 1]).total_cmp(&(angle[b] - angle[b - 1])));
        let i = i.unwrap_or(1);
        return Err(Error::Input(format!(
            "the angle advances {cycles} cycles of {cycle_revolutions} revolutions over {} samples, {} resampled points \
             where the data hold at most {budget}: the largest step is {:.4e} rad from sample {} to sample {i} in \
             {:.4e} s; check that sample (or the angle's unit)",
            angle.len(),
            cycles.saturating_mul(n),
            angle[i] - angle[i - 1],
            i - 1,
            time[i] - time[i - 1]
        )));
    }
    let step = cycle_angle / n as f64;
    let mut values = Vec::with_capacity(cycles * n);
    let mut cycle_times = Vec::with_capacity(cycles + 1);
    let last_angle = angle[angle.len() - 1];
    let mut j = 0;
    let mut jt = 0;
    let mut x_of = Interpolator::new(angle, signal, how);
    let mut t_of = Interpolator::new(angle, time, how);
    for c in 0..=cycles {
        let base = (first + c as i64) as f64 * cycle_angle;
        // The last boundary may exceed the last sample by rounding.
        let b = base.min(last_angle).max(angle[0]);
        locate(angle, b, &mut jt);
        cycle_times.push(t_of.at(jt, b));
        if c == cycles {
            break;
        }
        for i in 0..n {
            let t = (base + i as f64 * step).max(angle[0]);
            locate(angle, t, &mut j);
            values.push(x_of.at(j, t));
        }
    }
    Ok(AngleSignal {
        cycle_revolutions,
        samples_per_cycle: n,
        first_cycle: first,
        cycles,
        angle_step: step,
        values,
        cycle_times,
    })
}
