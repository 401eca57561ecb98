//! Phase-correct synthesis of harmonic components over one cycle.
//!
//! A quantity with complex amplitudes z_q at orders q (per revolution of the reference) is
//! x(phi) = sum_q Re(z_q exp(i q phi)). Over a window of R revolutions, with R the smallest whole number that
//! makes every q R whole (R = 2 for the half orders of a four-stroke engine), x is periodic; it is sampled at
//! P points (8 per period of the highest harmonic, so that the sampled extremes lie in the right lobes),
//! then each extreme is refined by Newton steps on the exact trigonometric sum: the half-range is exact to
//! rounding, not to the sampling.

use std::sync::Arc;

use faer::c64;
use realfft::{ComplexToReal, RealFftPlanner};

/// Largest window tried, in revolutions of the reference; orders that do not fit any smaller window are
/// treated over this one (documented approximation for incommensurate geared orders).
const MAX_REVOLUTIONS: usize = 16;
/// Samples per period of the highest harmonic (at least; the count is rounded up to a power of two).
const SAMPLES_PER_PERIOD: usize = 8;
/// Newton steps on each extreme.
const NEWTON_STEPS: usize = 2;

/// Sampling plan for a set of orders, built once and used for every quantity and speed (like an FFT
/// plan): harmonic index of each order in the window, and the inverse real FFT that samples the cycle.
#[derive(Clone)]
pub struct Synthesizer {
    harmonics: Vec<usize>,
    top: usize,
    fft: Arc<dyn ComplexToReal<f64>>,
}

impl std::fmt::Debug for Synthesizer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Synthesizer").field("harmonics", &self.harmonics).field("points", &self.fft.len()).finish()
    }
}

/// Work buffers of a [`Synthesizer`], one per thread.
pub struct SynthesisScratch {
    spectrum: Vec<c64>,
    signal: Vec<f64>,
    fft: Vec<c64>,
    powers: Vec<c64>,
}

impl Synthesizer {
    /// A synthesizer for these orders (per revolution of the reference).
    pub fn new(orders: &[f64]) -> Synthesizer {
        let revolutions = (1..=MAX_REVOLUTIONS)
            .find(|&r| orders.iter().all(|q| ((q * r as f64) - (q * r as f64).round()).abs() < 1e-6))
            .unwrap_or(MAX_REVOLUTIONS);
        let harmonics: Vec<usize> = orders.iter().map(|q| (q * revolutions as f64).round().max(0.0) as usize).collect();
        let top = harmonics.iter().copied().max().unwrap_or(1).max(1);
        let points = (SAMPLES_PER_PERIOD * top).max(64).next_power_of_two();
        let fft = RealFftPlanner::<f64>::new().plan_fft_inverse(points);
        Synthesizer { harmonics, top, fft }
    }

    /// Fresh work buffers.
    pub fn scratch(&self) -> SynthesisScratch {
        SynthesisScratch {
            spectrum: self.fft.make_input_vec(),
            signal: self.fft.make_output_vec(),
            fft: self.fft.make_scratch_vec(),
            powers: vec![c64::new(1.0, 0.0); self.top + 1],
        }
    }

    /// Number of orders.
    pub fn len(&self) -> usize {
        self.harmonics.len()
    }

    /// True for no orders.
    pub fn is_empty(&self) -> bool {
        self.harmonics.is_empty()
    }

    /// (max - min) / 2 of the synthesised signal over the window; `z[q]` aligned with the orders.
    pub fn half_range(&self, z: &[c64], w: &mut SynthesisScratch) -> f64 {
        w.spectrum.iter_mut().for_each(|x| *x = c64::new(0.0, 0.0));
        // Re(z e^{i h phi}) = (z/2) e^{i h phi} + conj: bin h of the Hermitian spectrum holds z/2.
        for (zq, &h) in z.iter().zip(&self.harmonics) {
            if h > 0 {
                w.spectrum[h] += zq * 0.5;
            }
        }
        // Bins 0 and N/2 are real by construction (no order has h = 0 or N/2), so this cannot fail.
        let _ = self.fft.process_with_scratch(&mut w.spectrum, &mut w.signal, &mut w.fft);
        let p = w.signal.len();
        let (mut imax, mut imin) = (0, 0);
        for i in 1..p {
            if w.signal[i] > w.signal[imax] {
                imax = i;
            }
            if w.signal[i] < w.signal[imin] {
                imin = i;
            }
        }
        let step = 2.0 * std::f64::consts::PI / p as f64;
        let (xmax, xmin) = (w.signal[imax], w.signal[imin]);
        let hi = self.refine(z, imax as f64 * step, xmax, true, &mut w.powers);
        let lo = self.refine(z, imin as f64 * step, xmin, false, &mut w.powers);
        0.5 * (hi - lo)
    }

    /// The exact extreme near a sampled one: Newton steps on x'(phi) = 0 with the exact trigonometric sum
    /// (e^{i h phi} by powers of e^{i phi}); a step that does not improve the extreme is not taken.
    fn refine(&self, z: &[c64], phi0: f64, x0: f64, maximum: bool, powers: &mut [c64]) -> f64 {
        let eval = |phi: f64, powers: &mut [c64]| -> (f64, f64, f64) {
            let base = c64::from_polar(1.0, phi);
            for h in 1..=self.top {
                powers[h] = powers[h - 1] * base;
            }
            let (mut x, mut d1, mut d2) = (0.0, 0.0, 0.0);
            for (zq, &h) in z.iter().zip(&self.harmonics) {
                let v = zq * powers[h];
                let hf = h as f64;
                x += v.re;
                d1 -= hf * v.im;
                d2 -= hf * hf * v.re;
            }
            (x, d1, d2)
        };
        let (mut phi, mut best) = (phi0, x0);
        let (_, mut d1, mut d2) = eval(phi, powers);
        for _ in 0..NEWTON_STEPS {
            if d2 == 0.0 {
                break;
            }
            let next = phi - d1 / d2;
            let (x, n1, n2) = eval(next, powers);
            if (maximum && x >= best) || (!maximum && x <= best) {
                best = x;
                phi = next;
                d1 = n1;
                d2 = n2;
            } else {
                break;
            }
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn half_range_of_known_signals() {
        let s = Synthesizer::new(&[1.0]);
        let mut buf = s.scratch();

        assert!((s.half_range(&[c64::new(3.0, 4.0)], &mut buf) - 5.0).abs() < 1e-12);
        // Two orders with a phase shift: compare with brute-force dense sampling (error ~ (2 pi / 2e5)^2).
        let s = Synthesizer::new(&[0.5, 1.5]);
        let mut buf = s.scratch();
        let z = [c64::new(1.0, 0.0), c64::new(0.7, -0.4)];
        let (mut lo, mut hi) = (f64::MAX, f64::MIN);
        for k in 0..200_000 {
            let t = 4.0 * std::f64::consts::PI * k as f64 / 200_000.0;
            let x = (z[0] * c64::from_polar(1.0, 0.5 * t)).re + (z[1] * c64::from_polar(1.0, 1.5 * t)).re;
            lo = lo.min(x);
            hi = hi.max(x);
        }
        assert!((s.half_range(&z, &mut buf) - 0.5 * (hi - lo)).abs() < 1e-8);
    }
}
