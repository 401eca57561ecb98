//! Phase-correct synthesis of harmonic components over one cycle.
//!
//! A quantity with complex amplitudes z_q at orders q (per revolution of the reference) is
//! x(phi) = sum_q Re(z_q exp(i q phi)). Orders are gathered into groups that share a window of R revolutions
//! (R the smallest whole number that makes every q R whole to 1e-9: R = 2 for the half orders of a
//! four-stroke engine, R = 7 for orders 8/7 and 16/7 behind a 3.5 : 1 gear). Within a group x is periodic
//! over its window; it is sampled at P points (8 per period of the highest harmonic, by one inverse real
//! FFT), and the largest sampled local maxima and minima are refined by Newton steps on the exact
//! trigonometric sum. Orders that fit no common window (at most [`MAX_POINTS`] samples) form separate
//! groups; being incommensurate they drift through every relative phase, so over a long run the half-range
//! of their sum is the sum of the groups' half-ranges, which is what is reported (the supremum).

use std::sync::Arc;

use faer::c64;
use realfft::{ComplexToReal, RealFftPlanner};

/// Largest window tried, in revolutions of the reference.
const MAX_REVOLUTIONS: usize = 720;
/// Largest number of samples of one group's window.
pub const MAX_POINTS: usize = 1 << 16;
/// Samples per period of the highest harmonic (at least; the count is rounded up to a power of two).
const SAMPLES_PER_PERIOD: usize = 8;
/// Newton steps on each extreme.
const NEWTON_STEPS: usize = 3;
/// Newton stops when its step is below this (rad of the window): the extreme is then exact to rounding.
const NEWTON_DONE: f64 = 1e-9;
/// Sampled local extremes refined on each side (the true extreme lies near one of the largest few).
const CANDIDATES: usize = 3;
/// Tolerance for q R to be whole.
const WHOLE: f64 = 1e-9;

/// One window: the orders it holds and their harmonic indices in it.
#[derive(Clone)]
struct Group {
    /// Indices into the synthesizer's orders.
    members: Vec<usize>,
    harmonics: Vec<usize>,
    top: usize,
    fft: Arc<dyn ComplexToReal<f64>>,
}

/// Sampling plan for a set of orders, built once and used for every quantity and speed (like an FFT
/// plan).
#[derive(Clone)]
pub struct Synthesizer {
    orders: usize,
    groups: Vec<Group>,
}

impl std::fmt::Debug for Synthesizer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let g: Vec<(&Vec<usize>, usize)> = self.groups.iter().map(|g| (&g.harmonics, g.fft.len())).collect();
        f.debug_struct("Synthesizer").field("groups", &g).finish()
    }
}

/// Work buffers of a [`Synthesizer`], one per thread.
pub struct SynthesisScratch {
    spectra: Vec<Vec<c64>>,
    signals: Vec<Vec<f64>>,
    fft: Vec<Vec<c64>>,
    powers: Vec<c64>,
    z: Vec<c64>,
}

/// The smallest window R <= MAX_REVOLUTIONS in which all `orders` are whole harmonics, sampled in at most
/// MAX_POINTS points.
fn window(orders: &[f64]) -> Option<usize> {
    let top = orders.iter().copied().fold(0.0, f64::max);
    (1..=MAX_REVOLUTIONS).take_while(|&r| SAMPLES_PER_PERIOD as f64 * top * r as f64 <= MAX_POINTS as f64).find(|&r| {
        orders.iter().all(|q| {
            let h = q * r as f64;
            h.round() >= 1.0 && (h - h.round()).abs() <= WHOLE * h.max(1.0)
        })
    })
}

impl Synthesizer {
    /// A synthesizer for these orders (per revolution of the reference, each > 0).
    pub fn new(orders: &[f64]) -> Synthesizer {
        let mut sets: Vec<(Vec<usize>, usize)> = Vec::new();
        'next: for (i, &q) in orders.iter().enumerate() {
            for (members, r) in sets.iter_mut() {
                let mut trial: Vec<f64> = members.iter().map(|&m| orders[m]).collect();
                trial.push(q);
                if let Some(nr) = window(&trial) {
                    members.push(i);
                    *r = nr;
                    continue 'next;
                }
            }
            // Alone, an order always has a window unless it is so high or so small that none fits the
            // sample budget; then take the budget's window and the nearest whole harmonic.
            let r = window(&[q]).unwrap_or_else(|| {
                ((MAX_POINTS as f64 / (SAMPLES_PER_PERIOD as f64 * q)).floor() as usize).clamp(1, MAX_REVOLUTIONS)
            });
            sets.push((vec![i], r));
        }
        let mut planner = RealFftPlanner::<f64>::new();
        let groups = sets
            .into_iter()
            .map(|(members, r)| {
                let harmonics: Vec<usize> =
                    members.iter().map(|&m| ((orders[m] * r as f64).round() as usize).max(1)).collect();
                let top = harmonics.iter().copied().max().unwrap_or(1);
                let points = (SAMPLES_PER_PERIOD * top).clamp(64, MAX_POINTS).next_power_of_two();
                Group { members, harmonics, top, fft: planner.plan_fft_inverse(points) }
            })
            .collect();
        Synthesizer { orders: orders.len(), groups }
    }

    /// Fresh work buffers.
    pub fn scratch(&self) -> SynthesisScratch {
        SynthesisScratch {
            spectra: self.groups.iter().map(|g| g.fft.make_input_vec()).collect(),
            signals: self.groups.iter().map(|g| g.fft.make_output_vec()).collect(),
            fft: self.groups.iter().map(|g| g.fft.make_scratch_vec()).collect(),
            powers: vec![c64::new(1.0, 0.0); self.groups.iter().map(|g| g.top).max().unwrap_or(0) + 1],
            z: Vec::new(),
        }
    }

    /// Number of orders.
    pub fn len(&self) -> usize {
        self.orders
    }

    /// True for no orders.
    pub fn is_empty(&self) -> bool {
        self.orders == 0
    }

    /// Number of separate (mutually incommensurate) windows.
    pub fn groups(&self) -> usize {
        self.groups.len()
    }

    /// (max - min) / 2 of the synthesised signal; `z[q]` aligned with the orders.
    pub fn half_range(&self, z: &[c64], w: &mut SynthesisScratch) -> f64 {
        let mut total = 0.0;
        for (g, group) in self.groups.iter().enumerate() {
            w.z.clear();
            w.z.extend(group.members.iter().map(|&m| z[m]));
            if w.z.iter().all(|v| v.re == 0.0 && v.im == 0.0) {
                continue;
            }
            total += group.half_range(&w.z, &mut w.spectra[g], &mut w.signals[g], &mut w.fft[g], &mut w.powers);
        }
        total
    }
}

impl Group {
    fn half_range(
        &self,
        z: &[c64],
        spectrum: &mut [c64],
        signal: &mut [f64],
        scratch: &mut [c64],
        powers: &mut [c64],
    ) -> f64 {
        spectrum.iter_mut().for_each(|x| *x = c64::new(0.0, 0.0));
        // Re(z e^{i h phi}) = (z/2) e^{i h phi} + conj: bin h of the Hermitian spectrum holds z/2.
        for (zq, &h) in z.iter().zip(&self.harmonics) {
            spectrum[h] += zq * 0.5;
        }
        // Bins 0 and N/2 are empty (1 <= h < N/8), so the spectrum is valid and this cannot fail.
        let _ = self.fft.process_with_scratch(spectrum, signal, scratch);
        let p = signal.len();
        let step = 2.0 * std::f64::consts::PI / p as f64;
        // The few largest local maxima and smallest local minima of the samples.
        let mut maxima: Vec<(f64, usize)> = Vec::with_capacity(CANDIDATES + 1);
        let mut minima: Vec<(f64, usize)> = Vec::with_capacity(CANDIDATES + 1);
        let mut visit = |i: usize, a: f64, b: f64, c: f64| {
            if b >= a && b >= c {
                keep(&mut maxima, (b, i), |x, y| x > y);
            }
            if b <= a && b <= c {
                keep(&mut minima, (b, i), |x, y| x < y);
            }
        };
        visit(0, signal[p - 1], signal[0], signal[1]);
        for (i, w) in signal.windows(3).enumerate() {
            visit(i + 1, w[0], w[1], w[2]);
        }
        visit(p - 1, signal[p - 2], signal[p - 1], signal[0]);
        // A sample is at most |x''|max (step/2)^2 / 2 below the top of its lobe. Refine the best sample
        // first; another lobe is refined only if its sample, raised by that slack, could still beat it.
        let curvature: f64 = z.iter().zip(&self.harmonics).map(|(zq, &h)| (h * h) as f64 * zq.norm()).sum();
        let slack = 0.5 * curvature * (0.5 * step).powi(2);
        maxima.sort_by(|a, b| b.0.total_cmp(&a.0));
        minima.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut hi = f64::MIN;
        for &(x, i) in &maxima {
            if hi == f64::MIN || x + slack > hi {
                hi = hi.max(self.refine(z, i as f64 * step, x, true, powers));
            }
        }
        let mut lo = f64::MAX;
        for &(x, i) in &minima {
            if lo == f64::MAX || x - slack < lo {
                lo = lo.min(self.refine(z, i as f64 * step, x, false, powers));
            }
        }
        if hi >= lo {
            0.5 * (hi - lo)
        } else {
            0.0
        }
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
            let dphi = d1 / d2;
            let next = phi - dphi;
            let (x, n1, n2) = eval(next, powers);
            let done = dphi.abs() < NEWTON_DONE;
            if (maximum && x >= best) || (!maximum && x <= best) {
                best = x;
                phi = next;
                d1 = n1;
                d2 = n2;
                if done {
                    break;
                }
            } else {
                break;
            }
        }
        best
    }
}

/// Keeps the `CANDIDATES` best entries (by `better`) in `list`.
fn keep(list: &mut Vec<(f64, usize)>, item: (f64, usize), better: impl Fn(f64, f64) -> bool) {
    if list.len() < CANDIDATES {
        list.push(item);
        return;
    }
    let (worst, _) = list
        .iter()
        .enumerate()
        .fold((0, list[0].0), |(wi, wv), (i, e)| if better(wv, e.0) { (i, e.0) } else { (wi, wv) });
    if better(item.0, list[worst].0) {
        list[worst] = item;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn incommensurate_and_small_orders() {
        // 8/7 and 16/7 share a window of 7 revolutions; 8.99955 fits none with them: two groups, and the
        // half-range is the sum of the groups'.
        let s = Synthesizer::new(&[8.0 / 7.0, 16.0 / 7.0, 8.99955]);
        assert_eq!(s.groups(), 2);
        let mut buf = s.scratch();
        let z = [c64::new(1.0, 0.0), c64::new(0.3, 0.2), c64::new(0.5, 0.0)];
        let pair = s.half_range(&[z[0], z[1], c64::new(0.0, 0.0)], &mut buf);
        assert!((s.half_range(&z, &mut buf) - (pair + 0.5)).abs() < 1e-12);
        // A slow order behind a 40:1 gear still synthesises (window of 40 revolutions).
        let s = Synthesizer::new(&[0.025]);
        let mut buf = s.scratch();
        assert!((s.half_range(&[c64::new(0.02, 0.0)], &mut buf) - 0.02).abs() < 1e-15);
        // Orders 0.5 and 24 with a phase: the largest sample is not always next to the true extreme.
        let s = Synthesizer::new(&[0.5, 24.0]);
        let mut buf = s.scratch();
        let z = [c64::new(1.0, 0.0), c64::from_polar(0.45, 133f64.to_radians())];
        let (mut lo, mut hi) = (f64::MAX, f64::MIN);
        for k in 0..2_000_000 {
            let t = 4.0 * std::f64::consts::PI * k as f64 / 2_000_000.0;
            let x = (z[0] * c64::from_polar(1.0, 0.5 * t)).re + (z[1] * c64::from_polar(1.0, 24.0 * t)).re;
            lo = lo.min(x);
            hi = hi.max(x);
        }
        assert!((s.half_range(&z, &mut buf) - 0.5 * (hi - lo)).abs() < 1e-6);
    }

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
