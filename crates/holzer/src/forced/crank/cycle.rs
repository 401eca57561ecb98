//! The bearing loads over one working cycle: sampled once per speed by inverse FFTs of their harmonics
//! (a plan built once per sweep, like an FFT plan), the largest value refined by Newton steps on the
//! exact sums in every lobe that could hold it.

use std::sync::Arc;

use faer::c64;
use realfft::{ComplexToReal, RealFftPlanner};

/// Tolerance for an order's harmonic of the cycle to be whole.
const WHOLE: f64 = 1e-9;
/// Newton steps on each lobe.
const NEWTON_STEPS: usize = 6;

/// The samples of one cycle and how they are formed.
pub(super) struct Cycle {
    orders: Vec<f64>,
    step: f64,
    /// e^{i theta} at the samples, (cos, sin).
    turns: Vec<(f64, f64)>,
    /// Each order's harmonic of the cycle and the inverse FFT of the samples, when every order is a
    /// whole harmonic; else the samples are summed order by order.
    fft: Option<(Vec<usize>, Arc<dyn ComplexToReal<f64>>)>,
}

/// Work buffers of a [`Cycle`].
pub(super) struct CycleScratch {
    spectrum: Vec<c64>,
    scratch: Vec<c64>,
    y: Vec<f64>,
    z: Vec<f64>,
    /// The value at each sample.
    values: Vec<f64>,
    /// Candidate lobes: (sample value, Newton's start, the sample's angle).
    lobes: Vec<(f64, f64, f64)>,
}

impl Cycle {
    /// A plan for loads with harmonics at `orders` (per revolution) over a cycle of `cycle` rad of crank
    /// angle: 16 samples per period of the highest order plus one, at least 64, a multiple of 16.
    pub(super) fn new(orders: &[f64], cycle: f64) -> Cycle {
        let q_max = orders.iter().fold(1.0_f64, |a, &b| a.max(b)) + 1.0;
        // Rounded up to a multiple of 16 (a count with a large prime factor, as 801 for 4 pi and 24 orders,
        // would make the FFTs slow).
        let per_rev = cycle / (2.0 * std::f64::consts::PI);
        let samples = ((16.0 * q_max * per_rev - 1e-9).ceil() as usize).max(64).next_multiple_of(16);
        Cycle::with_samples(orders, cycle, samples)
    }

    /// As [`Cycle::new`] with `samples` samples over the cycle.
    fn with_samples(orders: &[f64], cycle: f64, samples: usize) -> Cycle {
        let per_rev = cycle / (2.0 * std::f64::consts::PI);
        let step = cycle / samples as f64;
        let turns = (0..samples).map(|i| (i as f64 * step).sin_cos()).map(|(s, c)| (c, s)).collect();
        let harmonics: Option<Vec<usize>> = orders
            .iter()
            .map(|&q| {
                let h = q * per_rev;
                (h.round() >= 1.0 && (h - h.round()).abs() <= WHOLE * h).then_some(h.round() as usize)
            })
            .collect();
        // Bins 1 .. samples/2 - 1 hold the harmonics (the last bin of an even length must stay real).
        let fft = harmonics
            .filter(|h| h.iter().all(|&h| 2 * h + 2 <= samples))
            .map(|h| (h, RealFftPlanner::<f64>::new().plan_fft_inverse(samples)));
        Cycle { orders: orders.to_vec(), step, turns, fft }
    }

    /// Fresh work buffers.
    pub(super) fn scratch(&self) -> CycleScratch {
        let n = self.turns.len();
        let (spectrum, scratch) = match &self.fft {
            Some((_, f)) => (f.make_input_vec(), f.make_scratch_vec()),
            None => (Vec::new(), Vec::new()),
        };
        CycleScratch { spectrum, scratch, y: vec![0.0; n], z: vec![0.0; n], values: Vec::new(), lobes: Vec::new() }
    }

    /// The largest `value` over the cycle of the crank-frame load (y, z): the mean plus every order
    /// (amplitudes `amps` aligned with the orders, value Re(a e^{i q theta})) at crank angle theta. Every
    /// sampled lobe that could hold the maximum (its sample within the sampling's error bound
    /// |f''|max (step/2)^2 / 2 of the largest) is refined by Newton steps on the exact sums, so the result
    /// is exact to rounding, not to the sampling.
    pub(super) fn max(&self, mean: [f64; 2], amps: &[[c64; 2]], w: &mut CycleScratch, value: Value) -> f64 {
        self.sample(mean, amps, w);
        let n = self.turns.len();
        w.values.clear();
        w.values.extend((0..n).map(|k| value.of(w.y[k], w.z[k], self.turns[k])));
        let f = |k: usize| w.values[k];
        let best = w.values.iter().copied().fold(f64::MIN, f64::max);
        // Bounds of |w|, |w'| and |w''| for w = (y, z): the mean and the orders' amplitudes summed.
        let (mut b0, mut b1, mut b2) = (mean[0].abs() + mean[1].abs(), 0.0, 0.0);
        for (a, &q) in amps.iter().zip(&self.orders) {
            let m = a[0].norm() + a[1].norm();
            (b0, b1, b2) = (b0 + m, b1 + q * m, b2 + q * q * m);
        }
        let curvature = match value {
            // |w|'' <= |w''| + |w'|^2 / |w|, with |w| at least half the largest sample near the maximum.
            Value::Magnitude => b2 + b1 * b1 / (0.5 * best).max(f64::MIN_POSITIVE),
            // The block frame turns with theta: (R w)'' = R (w'' + 2 J w' - w).
            Value::Block(_) => b2 + 2.0 * b1 + b0,
        };
        let slack = 0.5 * curvature * (0.5 * self.step).powi(2);
        w.lobes.clear();
        for k in 0..n {
            let (l, c, r) = (f(if k == 0 { n - 1 } else { k - 1 }), f(k), f(if k + 1 == n { 0 } else { k + 1 }));
            if c >= l && c >= r && c + slack >= best {
                let d = l - 2.0 * c + r;
                let vertex = if d < 0.0 { (0.5 * (l - r) / d).clamp(-0.5, 0.5) } else { 0.0 };
                w.lobes.push((c, (k as f64 + vertex) * self.step, k as f64 * self.step));
            }
        }
        w.lobes.sort_by(|a, b| b.0.total_cmp(&a.0));
        // After the first, a lobe is refined only if its sample raised by the slack could beat the best so
        // far (a flat load, slack 0 and every sample a "lobe", refines one).
        let mut top = best;
        for (n, &(sample, start, at)) in w.lobes.iter().enumerate() {
            if n > 0 && sample + slack <= top {
                break;
            }
            top = top.max(self.refine(mean, amps, value, start, at));
        }
        top
    }

    /// The lobe's maximum by Newton steps on f' = 0 from `start` (rad), the lobe's sample at `at`: a step
    /// that does not raise f is not taken; once the next step times the highest order is below 1e-5 rad,
    /// that step's own prediction f - f'^2 / (2 f'') is the maximum (the Taylor remainder is below
    /// rounding).
    fn refine(&self, mean: [f64; 2], amps: &[[c64; 2]], value: Value, start: f64, at: f64) -> f64 {
        let top_order = self.orders.iter().fold(1.0_f64, |a, &b| a.max(b)) + 1.0;
        let (mut theta, mut f) = (start, value.derivatives(self.load(mean, amps, start), start));
        let sample = value.derivatives(self.load(mean, amps, at), at);
        if sample[0] > f[0] {
            (theta, f) = (at, sample);
        }
        for _ in 0..NEWTON_STEPS {
            if f[2] >= 0.0 {
                break;
            }
            let step = -f[1] / f[2];
            if step.abs() * top_order <= 1e-5 {
                return f[0] - 0.5 * f[1] * f[1] / f[2];
            }
            let next = value.derivatives(self.load(mean, amps, theta + step), theta + step);
            if next[0] <= f[0] {
                break;
            }
            (theta, f) = (theta + step, next);
        }
        f[0]
    }

    /// The load and its first two derivatives in theta at `theta`: [y, y', y''] and [z, z', z''].
    fn load(&self, mean: [f64; 2], amps: &[[c64; 2]], theta: f64) -> [[f64; 3]; 2] {
        let mut out = [[mean[0], 0.0, 0.0], [mean[1], 0.0, 0.0]];
        for (a, &q) in amps.iter().zip(&self.orders) {
            let e = c64::from_polar(1.0, q * theta);
            for (o, a) in out.iter_mut().zip(a) {
                let v = a * e;
                o[0] += v.re;
                o[1] -= q * v.im;
                o[2] -= q * q * v.re;
            }
        }
        out
    }

    /// The loads at every sample into `w.y`, `w.z`.
    fn sample(&self, mean: [f64; 2], amps: &[[c64; 2]], w: &mut CycleScratch) {
        let Some((harmonics, fft)) = &self.fft else {
            for k in 0..self.turns.len() {
                (w.y[k], w.z[k]) = self.sum(mean, amps, k as f64 * self.step);
            }
            return;
        };
        for part in 0..2 {
            // x_j = sum_k X_k e^{2 pi i j k / n} over the Hermitian spectrum: Re(a e^{i h theta}) puts a/2
            // in bin h, the mean in bin 0.
            w.spectrum.iter_mut().for_each(|x| *x = c64::new(0.0, 0.0));
            w.spectrum[0] = c64::new(mean[part], 0.0);
            for (a, &h) in amps.iter().zip(harmonics) {
                w.spectrum[h] += a[part] * 0.5;
            }
            let out = if part == 0 { &mut w.y } else { &mut w.z };
            // The spectrum is Hermitian-valid (bins 0 and n/2 real), so this cannot fail.
            let _ = fft.process_with_scratch(&mut w.spectrum, out, &mut w.scratch);
        }
    }

    /// The load summed order by order at crank angle `theta`.
    fn sum(&self, mean: [f64; 2], amps: &[[c64; 2]], theta: f64) -> (f64, f64) {
        let l = self.load(mean, amps, theta);
        (l[0][0], l[1][0])
    }
}

/// What [`Cycle::max`] maximises.
#[derive(Clone, Copy, Debug)]
pub(super) enum Value {
    /// The load's magnitude |(y, z)|.
    Magnitude,
    /// The absolute value of a component in the block frame (0: x, 1: y; see [`super::to_block`]).
    Block(usize),
}

impl Value {
    /// The value at a sample from the load (y, z) and (cos theta, sin theta).
    fn of(self, y: f64, z: f64, turn: (f64, f64)) -> f64 {
        match self {
            Value::Magnitude => (y * y + z * z).sqrt(),
            Value::Block(part) => super::bearings::turned(y, z, turn)[part].abs(),
        }
    }

    /// [f, f', f''] at `theta` from the load's derivatives ([`Cycle::load`]).
    fn derivatives(self, l: [[f64; 3]; 2], theta: f64) -> [f64; 3] {
        let ([y, y1, y2], [z, z1, z2]) = (l[0], l[1]);
        match self {
            Value::Magnitude => {
                let f = (y * y + z * z).sqrt();
                if f == 0.0 {
                    return [0.0, 0.0, 0.0];
                }
                let f1 = (y * y1 + z * z1) / f;
                [f, f1, (y1 * y1 + z1 * z1 + y * y2 + z * z2 - f1 * f1) / f]
            }
            Value::Block(part) => {
                // b = R w, b' = R (w' + J w), b'' = R (w'' + 2 J w' - w), J (y, z) = (-z, y).
                let (s, c) = theta.sin_cos();
                let b = [
                    super::bearings::turned(y, z, (c, s)),
                    super::bearings::turned(y1 - z, z1 + y, (c, s)),
                    super::bearings::turned(y2 - 2.0 * z1 - y, z2 + 2.0 * y1 - z, (c, s)),
                ];
                let sign = if b[0][part] < 0.0 { -1.0 } else { 1.0 };
                [sign * b[0][part], sign * b[1][part], sign * b[2][part]]
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Seeded uniform numbers in [0, 1).
    fn uniform(seed: &mut u64) -> f64 {
        *seed ^= *seed << 13;
        *seed ^= *seed >> 7;
        *seed ^= *seed << 17;
        (*seed >> 11) as f64 / (1u64 << 53) as f64
    }

    #[test]
    fn sampled_by_inverse_ffts_as_summed_order_by_order_and_refined_exactly() {
        // The 48 half orders of a four-stroke (cycle 4 pi), random amplitudes decaying as 1/h and random
        // phases: the samples from the inverse FFTs equal the order-by-order sums at the same angles
        // (1e-12 of the amplitude sum: two ways of adding 48 terms). The refined maximum of the magnitude
        // and of each block-frame component does not depend on the sampling (800, 1000 or 3000 samples:
        // 1e-12 relative; the parabola through three samples it replaces moved by up to 1e-3), is at least
        // the largest of 100,000 exact evaluations (to 1e-12) and above it by no more than their spacing's
        // bound |f''|max (dtheta/2)^2 / 2.
        let orders: Vec<f64> = (1..=48).map(|k| 0.5 * k as f64).collect();
        let cycle = 4.0 * std::f64::consts::PI;
        let fast = Cycle::new(&orders, cycle);
        assert!(fast.fft.is_some());
        assert_eq!(fast.turns.len(), 800);
        let mut slow = Cycle::new(&orders, cycle);
        slow.fft = None;
        let others = [Cycle::with_samples(&orders, cycle, 1000), Cycle::with_samples(&orders, cycle, 3000)];
        let (mut wf, mut ws) = (fast.scratch(), slow.scratch());
        let mut seed = 0x9e37_79b9_7f4a_7c15_u64;
        for case in 0..6 {
            let mean = [2.0 * uniform(&mut seed) - 1.0, 2.0 * uniform(&mut seed) - 1.0];
            let amps: Vec<[c64; 2]> = (1..=48)
                .map(|h| {
                    let mut z = || c64::from_polar((0.1 + uniform(&mut seed)) / h as f64, 6.3 * uniform(&mut seed));
                    [z(), z()]
                })
                .collect();
            let total: f64 = amps.iter().map(|a| a[0].norm() + a[1].norm()).sum::<f64>() + 2.0;
            fast.sample(mean, &amps, &mut wf);
            slow.sample(mean, &amps, &mut ws);
            for k in 0..wf.y.len() {
                assert!((wf.y[k] - ws.y[k]).abs() <= 1e-12 * total && (wf.z[k] - ws.z[k]).abs() <= 1e-12 * total);
            }
            let dense = 100_000;
            let loads: Vec<(f64, [[f64; 3]; 2])> =
                (0..dense).map(|i| cycle * i as f64 / dense as f64).map(|t| (t, fast.load(mean, &amps, t))).collect();
            for value in [Value::Magnitude, Value::Block(0), Value::Block(1)] {
                let got = fast.max(mean, &amps, &mut wf, value);
                assert!((got - slow.max(mean, &amps, &mut ws, value)).abs() <= 1e-12 * got);
                for other in &others {
                    let again = other.max(mean, &amps, &mut other.scratch(), value);
                    assert!((got - again).abs() <= 1e-12 * got, "case {case} {value:?}: {got} vs {again}");
                }
                let (brute, curvature) = loads.iter().fold((f64::MIN, 0.0_f64), |(m, c), &(t, l)| {
                    let d = value.derivatives(l, t);
                    (m.max(d[0]), c.max(d[2].abs()))
                });
                let bound = 0.5 * curvature * (0.5 * cycle / dense as f64).powi(2);
                assert!(
                    got >= brute - 1e-12 * got && got <= brute + bound + 1e-12 * got,
                    "case {case} {value:?}: {got} vs {brute} (+{bound})"
                );
            }
        }
        // A load with no harmonics (only the mean): its magnitude, one lobe refined, no NaN.
        let none = vec![[c64::new(0.0, 0.0); 2]; 48];
        assert_eq!(fast.max([3.0, 4.0], &none, &mut wf, Value::Magnitude), 5.0);
        assert_eq!(fast.max([0.0, 0.0], &none, &mut wf, Value::Block(1)), 0.0);
        // An order that is not a whole harmonic of the cycle: summed order by order.
        assert!(Cycle::new(&[1.0, 8.0 / 7.0], cycle).fft.is_none());
    }
}
