//! Phase-correct synthesis of harmonic components over one cycle.
//!
//! A quantity with complex amplitudes z_q at orders q (per revolution of the reference) is
//! x(phi) = sum_q Re(z_q exp(i q phi)). Over a window of R revolutions, with R the smallest whole number that
//! makes every q R whole (R = 2 for the half orders of a four-stroke engine), x is periodic; it is sampled at
//! P points (at least 16 per period of the highest harmonic, so the sampled extremes are the right ones),
//! then each extreme is refined by Newton steps on the exact trigonometric sum: the half-range is exact to
//! rounding, not to the sampling.

use faer::c64;

/// Largest window tried, in revolutions of the reference; orders that do not fit any smaller window are
/// treated over this one (documented approximation for incommensurate geared orders).
const MAX_REVOLUTIONS: usize = 16;
/// Samples per period of the highest harmonic.
const SAMPLES_PER_PERIOD: usize = 16;

/// A precomputed table of exp(i h_q phi_p) for a set of orders: built once, used for every quantity and
/// speed (like an FFT plan).
#[derive(Clone, Debug)]
pub struct Synthesizer {
    /// Harmonic index of each order in the window.
    harmonics: Vec<usize>,
    points: usize,
    /// cos and sin tables, harmonics x points.
    cos: Vec<f64>,
    sin: Vec<f64>,
}

impl Synthesizer {
    /// A synthesizer for these orders (per revolution of the reference).
    pub fn new(orders: &[f64]) -> Synthesizer {
        let revolutions = (1..=MAX_REVOLUTIONS)
            .find(|&r| {
                orders
                    .iter()
                    .all(|q| ((q * r as f64) - (q * r as f64).round()).abs() < 1e-6)
            })
            .unwrap_or(MAX_REVOLUTIONS);
        let harmonics: Vec<usize> = orders
            .iter()
            .map(|q| (q * revolutions as f64).round().max(0.0) as usize)
            .collect();
        let top = harmonics.iter().copied().max().unwrap_or(1).max(1);
        let points = (SAMPLES_PER_PERIOD * top).max(64);
        let mut cos = Vec::with_capacity(harmonics.len() * points);
        let mut sin = Vec::with_capacity(harmonics.len() * points);
        for &h in &harmonics {
            for p in 0..points {
                let phi = 2.0 * std::f64::consts::PI * ((h * p) % points) as f64 / points as f64;
                cos.push(phi.cos());
                sin.push(phi.sin());
            }
        }
        Synthesizer {
            harmonics,
            points,
            cos,
            sin,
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
    /// `buf` is scratch of any length (resized).
    pub fn half_range(&self, z: &[c64], buf: &mut Vec<f64>) -> f64 {
        let p = self.points;
        buf.clear();
        buf.resize(p, 0.0);
        for (q, zq) in z.iter().enumerate() {
            if zq.re == 0.0 && zq.im == 0.0 {
                continue;
            }
            let (c, s) = (&self.cos[q * p..(q + 1) * p], &self.sin[q * p..(q + 1) * p]);
            for i in 0..p {
                buf[i] += zq.re * c[i] - zq.im * s[i];
            }
        }
        let (mut imax, mut imin) = (0, 0);
        for i in 1..p {
            if buf[i] > buf[imax] {
                imax = i;
            }
            if buf[i] < buf[imin] {
                imin = i;
            }
        }
        let step = 2.0 * std::f64::consts::PI / p as f64;
        0.5 * (self.refine(z, imax as f64 * step, buf[imax], true)
            - self.refine(z, imin as f64 * step, buf[imin], false))
    }

    /// The exact extreme near a sampled one: Newton steps on x'(phi) = 0 with the exact trigonometric sum
    /// (e^{i h phi} by powers of e^{i phi}); keeps the sample if a step does not improve it.
    fn refine(&self, z: &[c64], phi0: f64, x0: f64, maximum: bool) -> f64 {
        let top = self.harmonics.iter().copied().max().unwrap_or(0);
        let mut powers = vec![c64::new(1.0, 0.0); top + 1];
        let eval = |phi: f64, powers: &mut Vec<c64>| -> (f64, f64, f64) {
            let base = c64::from_polar(1.0, phi);
            for h in 1..=top {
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
        for _ in 0..3 {
            let (_, d1, d2) = eval(phi, &mut powers);
            if d2 == 0.0 {
                break;
            }
            let next = phi - d1 / d2;
            let (x, _, _) = eval(next, &mut powers);
            // Newton on a maximum lands on a larger value, on a minimum on a smaller one.
            if (maximum && x >= best) || (!maximum && x <= best) {
                best = x;
                phi = next;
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
        let mut buf = Vec::new();
        assert!((s.half_range(&[c64::new(3.0, 4.0)], &mut buf) - 5.0).abs() < 1e-12);
        // Two orders with a phase shift: compare with brute-force dense sampling (error ~ (2 pi / 2e5)^2).
        let s = Synthesizer::new(&[0.5, 1.5]);
        let z = [c64::new(1.0, 0.0), c64::new(0.7, -0.4)];
        let (mut lo, mut hi) = (f64::MAX, f64::MIN);
        for k in 0..200_000 {
            let t = 4.0 * std::f64::consts::PI * k as f64 / 200_000.0;
            let x = (z[0] * c64::from_polar(1.0, 0.5 * t)).re
                + (z[1] * c64::from_polar(1.0, 1.5 * t)).re;
            lo = lo.min(x);
            hi = hi.max(x);
        }
        assert!((s.half_range(&z, &mut buf) - 0.5 * (hi - lo)).abs() < 1e-8);
    }
}
