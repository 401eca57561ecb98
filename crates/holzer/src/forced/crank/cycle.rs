//! The bearing loads over one working cycle: sampled once per speed by inverse FFTs of their harmonics
//! (a plan built once per sweep, like an FFT plan), the largest value refined at the vertex of the
//! parabola through the largest sample and its neighbours.

use std::sync::Arc;

use faer::c64;
use realfft::{ComplexToReal, RealFftPlanner};

/// Tolerance for an order's harmonic of the cycle to be whole.
const WHOLE: f64 = 1e-9;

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
        CycleScratch { spectrum, scratch, y: vec![0.0; n], z: vec![0.0; n] }
    }

    /// The largest value over the cycle of `value(y, z, (cos theta, sin theta))`, (y, z) the crank-frame
    /// load of the mean plus every order (amplitudes `amps` aligned with the orders) at crank angle theta.
    pub(super) fn max(
        &self,
        mean: [f64; 2],
        amps: &[[c64; 2]],
        w: &mut CycleScratch,
        value: impl Fn(f64, f64, (f64, f64)) -> f64,
    ) -> f64 {
        self.sample(mean, amps, w);
        let n = self.turns.len();
        let (i, best) = (0..n)
            .map(|i| (i, value(w.y[i], w.z[i], self.turns[i])))
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .expect("at least 64 samples");
        let at = |k: usize| value(w.y[k], w.z[k], self.turns[k]);
        let (l, r) = (at((i + n - 1) % n), at((i + 1) % n));
        let den = l - 2.0 * best + r;
        if den < 0.0 {
            let t = 0.5 * (l - r) / den;
            best.max(self.exact(mean, amps, (i as f64 + t) * self.step, &value))
        } else {
            best
        }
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
        let (mut y, mut z) = (mean[0], mean[1]);
        for (a, &q) in amps.iter().zip(&self.orders) {
            let e = c64::from_polar(1.0, q * theta);
            y += (a[0] * e).re;
            z += (a[1] * e).re;
        }
        (y, z)
    }

    /// `value` of the load summed order by order at `theta`.
    fn exact(
        &self,
        mean: [f64; 2],
        amps: &[[c64; 2]],
        theta: f64,
        value: &impl Fn(f64, f64, (f64, f64)) -> f64,
    ) -> f64 {
        let (y, z) = self.sum(mean, amps, theta);
        let (s, c) = theta.sin_cos();
        value(y, z, (c, s))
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
    fn sampled_by_inverse_ffts_as_summed_order_by_order() {
        // The 48 half orders of a four-stroke (cycle 4 pi): the samples from the inverse FFTs equal the
        // order-by-order sums at the same angles (1e-12 of the amplitude sum: rounding of two ways of
        // adding 48 terms), so the peak and the block-frame components are the same; the peak is at least
        // the largest of 20,000 exact evaluations over the cycle and above it by no more than the parabola's
        // error (1e-4 relative here, 16 samples per period of the highest order).
        let orders: Vec<f64> = (1..=48).map(|k| 0.5 * k as f64).collect();
        let cycle = 4.0 * std::f64::consts::PI;
        let fast = Cycle::new(&orders, cycle);
        assert!(fast.fft.is_some());
        let mut slow = Cycle::new(&orders, cycle);
        slow.fft = None;
        let (mut wf, mut ws) = (fast.scratch(), slow.scratch());
        let mut seed = 0x9e37_79b9_7f4a_7c15_u64;
        for case in 0..20 {
            let mean = [uniform(&mut seed) - 0.5, uniform(&mut seed) - 0.5];
            let amps: Vec<[c64; 2]> = (1..=48)
                .map(|h| {
                    let mut z = || c64::from_polar((0.1 + uniform(&mut seed)) / h as f64, 6.3 * uniform(&mut seed));
                    [z(), z()]
                })
                .collect();
            let total: f64 = amps.iter().map(|a| a[0].norm() + a[1].norm()).sum::<f64>() + 1.0;
            fast.sample(mean, &amps, &mut wf);
            slow.sample(mean, &amps, &mut ws);
            for k in 0..wf.y.len() {
                assert!((wf.y[k] - ws.y[k]).abs() <= 1e-12 * total && (wf.z[k] - ws.z[k]).abs() <= 1e-12 * total);
            }
            let magnitude = |y: f64, z: f64, _: (f64, f64)| (y * y + z * z).sqrt();
            let block_x = |y: f64, z: f64, (c, s): (f64, f64)| (y * c - z * s).abs();
            for value in [&magnitude as &dyn Fn(f64, f64, (f64, f64)) -> f64, &block_x] {
                let (a, b) = (fast.max(mean, &amps, &mut wf, value), slow.max(mean, &amps, &mut ws, value));
                assert!((a - b).abs() <= 1e-12 * total, "case {case}: {a} vs {b}");
                let brute = (0..20_000)
                    .map(|i| fast.exact(mean, &amps, cycle * i as f64 / 20_000.0, &value))
                    .fold(f64::MIN, f64::max);
                assert!(a >= brute - 1e-4 * brute && a <= brute + 1e-4 * brute, "case {case}: {a} vs {brute}");
            }
        }
        // An order that is not a whole harmonic of the cycle: summed order by order.
        assert!(Cycle::new(&[1.0, 8.0 / 7.0], cycle).fft.is_none());
    }
}
