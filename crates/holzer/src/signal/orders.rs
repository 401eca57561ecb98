//! Order analysis: FFT per window of whole cycles in the crank-angle domain, order tracking and the
//! speed-order map.

use std::f64::consts::PI;

use realfft::num_complex::Complex;
use realfft::RealFftPlanner;
use serde::Serialize;

use super::resample::{cycle_span, most_samples_per_cycle, resample_checked, Interpolation};
use super::{check_finite, check_increasing, check_same_length, RPM_PER_RAD_S};
use crate::error::Error;

/// Largest number of samples per cycle the default will choose (2^16).
const MAX_DEFAULT_SAMPLES: usize = 1 << 16;

/// How to analyse a signal.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct OrderOptions {
    /// Revolutions per cycle, > 0: 2 for a four-stroke engine (half orders), 1 for a two-stroke or per
    /// revolution.
    pub cycle_revolutions: f64,
    /// Equal angle steps per cycle; `None`: the smallest 2^a 3^b (at least 64, at most 2^16) that is at least
    /// the most samples the record has in one cycle, so that no cycle is decimated.
    pub samples_per_cycle: Option<usize>,
    /// Interpolation of the signal over the crank angle.
    pub interpolation: Interpolation,
    /// Whole cycles per FFT window (>= 1): the order resolution is 1 / (window_cycles cycle_revolutions).
    pub window_cycles: usize,
    /// Cycles from one window's start to the next (>= 1; less than `window_cycles` overlaps them).
    pub hop_cycles: usize,
    /// Keep orders up to this one (`None`: up to the Nyquist order samples_per_cycle / (2 cycle_revolutions)).
    pub max_order: Option<f64>,
}

impl Default for OrderOptions {
    fn default() -> Self {
        OrderOptions {
            cycle_revolutions: 2.0,
            samples_per_cycle: None,
            interpolation: Interpolation::Cubic,
            window_cycles: 1,
            hop_cycles: 1,
            max_order: None,
        }
    }
}

/// Mean and orders of a signal over a window (or averaged over windows).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Spectrum {
    /// Mean value, signal unit.
    pub mean: f64,
    /// Orders (per revolution).
    pub orders: Vec<f64>,
    /// Single-sided amplitude per order, signal unit.
    pub amplitude: Vec<f64>,
    /// Phase per order, degrees in (-180, 180]: x = mean + sum A cos(q theta + phase), theta from angle 0.
    pub phase_deg: Vec<f64>,
}

/// One FFT window of whole cycles.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Window {
    /// Index of its first cycle (it starts at the angle first_cycle 2 pi cycle_revolutions).
    pub first_cycle: i64,
    /// Time at its start and end, s.
    pub start_time: f64,
    /// Time at its end, s.
    pub end_time: f64,
    /// Mean speed over the window, rad/s: its angle divided by its duration.
    pub speed: f64,
    /// The same in rpm.
    pub speed_rpm: f64,
    /// Mean value, signal unit.
    pub mean: f64,
    /// Largest minus smallest resampled value in the window, signal unit.
    pub peak_to_peak: f64,
    /// Amplitude per order of [`OrderAnalysis::orders`], signal unit.
    pub amplitude: Vec<f64>,
    /// Phase per order, degrees (see [`Spectrum::phase_deg`]).
    pub phase_deg: Vec<f64>,
}

/// The order analysis of one signal.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct OrderAnalysis {
    /// Revolutions per cycle.
    pub cycle_revolutions: f64,
    /// Equal angle steps per cycle used.
    pub samples_per_cycle: usize,
    /// Cycles per window.
    pub window_cycles: usize,
    /// Cycles between window starts.
    pub hop_cycles: usize,
    /// Interpolation used.
    pub interpolation: Interpolation,
    /// Complete cycles in the record.
    pub cycles: usize,
    /// Orders resolved, k / (window_cycles cycle_revolutions) for k = 1 .. (up to the largest kept).
    pub orders: Vec<f64>,
    /// The windows, in time order.
    pub windows: Vec<Window>,
    /// The coherent average over the windows (complex mean of the order phasors, referred to angle 0): the
    /// steady-state spectrum of a record at constant operating point; noise that is not locked to the crank
    /// angle averages out.
    pub average: Spectrum,
}

/// Chosen orders against the windows' speed (order tracking).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct OrderTracking {
    /// Midpoint time of each window, s.
    pub time: Vec<f64>,
    /// Mean speed of each window, rad/s.
    pub speed: Vec<f64>,
    /// The same in rpm.
    pub speed_rpm: Vec<f64>,
    /// Mean value of each window.
    pub mean: Vec<f64>,
    /// Peak-to-peak of each window.
    pub peak_to_peak: Vec<f64>,
    /// One track per chosen order.
    pub tracks: Vec<OrderTrack>,
}

/// One order over the windows.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct OrderTrack {
    /// Order, per revolution.
    pub order: f64,
    /// Amplitude in each window, signal unit.
    pub amplitude: Vec<f64>,
    /// Phase in each window, degrees.
    pub phase_deg: Vec<f64>,
}

/// The amplitude of every order in bins of speed: the speed-order colour map of a run-up.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SpeedOrderMap {
    /// Width of a speed bin, rpm; bin b covers [b w, (b + 1) w).
    pub bin_width_rpm: f64,
    /// Centre of each bin, rpm, from the slowest window's bin to the fastest's.
    pub speed_rpm: Vec<f64>,
    /// Number of windows whose mean speed falls in each bin.
    pub windows: Vec<usize>,
    /// Orders (columns).
    pub orders: Vec<f64>,
    /// `amplitude[bin][order]`: mean amplitude of the windows in the bin; `None` where no window is.
    pub amplitude: Vec<Vec<Option<f64>>>,
}

fn check_options(o: &OrderOptions) -> Result<(), Error> {
    if !(o.cycle_revolutions.is_finite() && o.cycle_revolutions > 0.0) {
        return Err(Error::Input(format!("revolutions per cycle must be positive, got {}", o.cycle_revolutions)));
    }
    if o.window_cycles == 0 || o.hop_cycles == 0 {
        return Err(Error::Input("cycles per window and cycles between windows must be at least 1".into()));
    }
    if let Some(n) = o.samples_per_cycle {
        if n < 4 {
            return Err(Error::Input(format!("samples per cycle must be at least 4, got {n}")));
        }
    }
    if let Some(q) = o.max_order {
        if !(q.is_finite() && q > 0.0) {
            return Err(Error::Input(format!("the largest order must be positive, got {q}")));
        }
    }
    Ok(())
}

/// The smallest 2^a 3^b >= n: FFT sizes that the mixed-radix FFT handles as fast as powers of two, and at
/// most 4/3 above n for n >= 64 (a power of two alone can be twice as much).
fn next_smooth(n: usize) -> usize {
    let mut best = n.next_power_of_two();
    let mut three = 1;
    while three < best {
        let mut m = three;
        while m < n {
            m *= 2;
        }
        best = best.min(m);
        three *= 3;
    }
    best
}

/// Degrees in (-180, 180] of an angle from `atan2` (in [-pi, pi]).
#[inline]
fn wrap_deg(phase_rad: f64) -> f64 {
    let d = phase_rad.to_degrees();
    if d <= -180.0 {
        d + 360.0
    } else {
        d
    }
}

/// Order analysis of `signal` sampled at `time` (s) with the crank angle `angle` (rad, at the same samples,
/// strictly increasing; see [`super::integrate_speed`], [`super::unwrap_angle`], [`super::interpolate`]).
///
/// The signal is resampled at equal angle steps over every complete cycle ([`super::resample_to_angle`]),
/// then each window of `window_cycles` cycles (one every `hop_cycles` cycles) is transformed with one real
/// FFT of L = window_cycles samples_per_cycle points: X_k = sum_n x_n e^(-2 pi i k n / L), mean X_0 / L,
/// amplitude 2 |X_k| / L (|X_k| / L at k = L/2), phase arg X_k - q theta_start (theta_start the window's
/// start angle; referred to angle 0), order q = k / (window_cycles cycle_revolutions). A signal that is
/// periodic in the crank angle is recovered exactly up to the interpolation error (see [`Interpolation`]);
/// content that is not (resonances ringing at their own frequency, noise) leaks into neighbouring orders.
///
/// Cost: O(M) for the resampling (M samples) plus O(L log L) per window.
///
/// # Errors
/// [`Error::Input`] for bad options, lengths that differ, values that are not finite, time or angle not
/// strictly increasing (naming the sample), or a record shorter than one window.
pub fn order_analysis(
    time: &[f64],
    angle: &[f64],
    signal: &[f64],
    options: &OrderOptions,
) -> Result<OrderAnalysis, Error> {
    check_options(options)?;
    check_same_length(("time", time.len()), ("angle", angle.len()))?;
    check_same_length(("angle", angle.len()), ("signal", signal.len()))?;
    if time.len() < 2 {
        return Err(Error::Input(format!("the record has {} sample(s); at least two are needed", time.len())));
    }
    check_increasing("time", time)?;
    check_increasing("angle", angle)?;
    check_finite("signal", signal)?;
    let r = options.cycle_revolutions;
    let cycle_angle = 2.0 * PI * r;
    let m = options.window_cycles;
    let n = match options.samples_per_cycle {
        Some(n) => n,
        None => {
            let (first, cycles) = cycle_span(angle, cycle_angle);
            let most = most_samples_per_cycle(angle, cycle_angle, first, cycles);
            next_smooth(most.max(64)).min(MAX_DEFAULT_SAMPLES)
        }
    };
    let resampled = resample_checked(time, angle, signal, r, n, options.interpolation)?;
    let cycles = resampled.cycles;
    if cycles < m {
        return Err(Error::Input(format!(
            "the record holds {cycles} complete cycle(s) of {r} revolutions; a window needs {m}"
        )));
    }
    let len = m * n;
    let nyquist_k = len / 2;
    let kmax = match options.max_order {
        Some(q) => ((q * r * m as f64 + 1e-9).floor() as usize).min(nyquist_k),
        None => nyquist_k,
    };
    let orders: Vec<f64> = (1..=kmax).map(|k| k as f64 / (r * m as f64)).collect();

    let fft = RealFftPlanner::<f64>::new().plan_fft_forward(len);
    let mut input = fft.make_input_vec();
    let mut spectrum = fft.make_output_vec();
    let mut scratch = fft.make_scratch_vec();
    let mut sum = vec![Complex::new(0.0, 0.0); kmax + 1];
    let mut windows = Vec::new();
    let scale = 1.0 / len as f64;
    // Phase of e^(-i q theta_start) for q theta_start = 2 pi k c / m: a table over (k c) mod m.
    let shift: Vec<Complex<f64>> = (0..m).map(|j| Complex::from_polar(1.0, -2.0 * PI * j as f64 / m as f64)).collect();
    let mut start = 0;
    while start + m <= cycles {
        let seg = &resampled.values[start * n..(start + m) * n];
        input.copy_from_slice(seg);
        let (lo, hi) = seg.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
        fft.process_with_scratch(&mut input, &mut spectrum, &mut scratch)
            .map_err(|e| Error::Analysis(format!("FFT failed: {e}")))?;
        let c = resampled.first_cycle + start as i64;
        let cm = c.rem_euclid(m as i64) as usize;
        let mut amplitude = Vec::with_capacity(kmax);
        let mut phase_deg = Vec::with_capacity(kmax);
        sum[0] += spectrum[0];
        let mut turn = 0; // (k c) mod m
        for k in 1..=kmax {
            turn += cm;
            if turn >= m {
                turn -= m;
            }
            let z = if m == 1 { spectrum[k] } else { spectrum[k] * shift[turn] };
            sum[k] += z;
            let norm = (z.re * z.re + z.im * z.im).sqrt();
            let a = if 2 * k == len { norm * scale } else { 2.0 * norm * scale };
            amplitude.push(a);
            phase_deg.push(wrap_deg(z.im.atan2(z.re)));
        }
        let (t0, t1) = (resampled.cycle_times[start], resampled.cycle_times[start + m]);
        let speed = m as f64 * cycle_angle / (t1 - t0);
        windows.push(Window {
            first_cycle: c,
            start_time: t0,
            end_time: t1,
            speed,
            speed_rpm: speed * RPM_PER_RAD_S,
            mean: spectrum[0].re * scale,
            peak_to_peak: hi - lo,
            amplitude,
            phase_deg,
        });
        start += options.hop_cycles;
    }
    let count = windows.len() as f64;
    let average = Spectrum {
        mean: sum[0].re * scale / count,
        orders: orders.clone(),
        amplitude: (1..=kmax).map(|k| if 2 * k == len { 1.0 } else { 2.0 } * sum[k].norm() * scale / count).collect(),
        phase_deg: (1..=kmax).map(|k| wrap_deg(sum[k].im.atan2(sum[k].re))).collect(),
    };
    Ok(OrderAnalysis {
        cycle_revolutions: r,
        samples_per_cycle: n,
        window_cycles: m,
        hop_cycles: options.hop_cycles,
        interpolation: options.interpolation,
        cycles,
        orders,
        windows,
        average,
    })
}

impl OrderAnalysis {
    /// The order resolution, 1 / (window_cycles cycle_revolutions).
    pub fn resolution(&self) -> f64 {
        1.0 / (self.window_cycles as f64 * self.cycle_revolutions)
    }

    /// Index of `order` in [`OrderAnalysis::orders`].
    ///
    /// # Errors
    /// [`Error::Input`] when the windows do not resolve it (not a multiple of the resolution) or it is not
    /// kept (above the largest order).
    pub fn order_index(&self, order: f64) -> Result<usize, Error> {
        let k = order / self.resolution();
        let top = self.orders.last().copied().unwrap_or(0.0);
        if !(k.is_finite() && (k - k.round()).abs() < 1e-6 && k.round() >= 1.0) {
            return Err(Error::Input(format!(
                "order {order} is not resolved: orders are multiples of {} ({} revolutions per cycle, {} cycle(s) \
                 per window), from {} to {top}",
                self.resolution(),
                self.cycle_revolutions,
                self.window_cycles,
                self.resolution()
            )));
        }
        let i = k.round() as usize - 1;
        if i >= self.orders.len() {
            return Err(Error::Input(format!(
                "order {order} is above the largest order kept ({top}; {} samples per cycle)",
                self.samples_per_cycle
            )));
        }
        Ok(i)
    }

    /// The chosen orders against the windows' speed.
    ///
    /// # Errors
    /// As [`OrderAnalysis::order_index`] for each order.
    pub fn tracking(&self, orders: &[f64]) -> Result<OrderTracking, Error> {
        let idx = orders.iter().map(|&q| self.order_index(q)).collect::<Result<Vec<_>, _>>()?;
        let w = &self.windows;
        Ok(OrderTracking {
            time: w.iter().map(|w| 0.5 * (w.start_time + w.end_time)).collect(),
            speed: w.iter().map(|w| w.speed).collect(),
            speed_rpm: w.iter().map(|w| w.speed_rpm).collect(),
            mean: w.iter().map(|w| w.mean).collect(),
            peak_to_peak: w.iter().map(|w| w.peak_to_peak).collect(),
            tracks: idx
                .iter()
                .map(|&i| OrderTrack {
                    order: self.orders[i],
                    amplitude: w.iter().map(|w| w.amplitude[i]).collect(),
                    phase_deg: w.iter().map(|w| w.phase_deg[i]).collect(),
                })
                .collect(),
        })
    }

    /// The mean amplitude of every kept order in speed bins `bin_width_rpm` wide (rpm).
    ///
    /// # Errors
    /// [`Error::Input`] when the width is not positive or the speed range would need more than 100,000 bins.
    pub fn speed_order_map(&self, bin_width_rpm: f64) -> Result<SpeedOrderMap, Error> {
        if !(bin_width_rpm.is_finite() && bin_width_rpm > 0.0) {
            return Err(Error::Input(format!("the speed bin width must be positive, got {bin_width_rpm} rpm")));
        }
        let bin = |w: &Window| (w.speed_rpm / bin_width_rpm).floor() as i64;
        let lo = self.windows.iter().map(bin).min().unwrap_or(0);
        let hi = self.windows.iter().map(bin).max().unwrap_or(0);
        let bins = (hi - lo + 1) as usize;
        if bins > 100_000 {
            return Err(Error::Input(format!(
                "speed bins of {bin_width_rpm} rpm would need {bins} bins over the record's speed range; use wider bins"
            )));
        }
        let q = self.orders.len();
        let mut sums = vec![vec![0.0; q]; bins];
        let mut counts = vec![0usize; bins];
        for w in &self.windows {
            let b = (bin(w) - lo) as usize;
            counts[b] += 1;
            for (s, a) in sums[b].iter_mut().zip(&w.amplitude) {
                *s += a;
            }
        }
        Ok(SpeedOrderMap {
            bin_width_rpm,
            speed_rpm: (0..bins).map(|b| (lo as f64 + b as f64 + 0.5) * bin_width_rpm).collect(),
            windows: counts.clone(),
            orders: self.orders.clone(),
            amplitude: sums
                .into_iter()
                .zip(&counts)
                .map(|(s, &c)| s.into_iter().map(|v| (c > 0).then(|| v / c as f64)).collect())
                .collect(),
        })
    }
}
