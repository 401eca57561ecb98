//! Phase-correct synthesis of harmonic components over one cycle.
//!
//! A quantity with complex amplitudes z_q at orders q (per revolution of the reference) is
//! x(phi) = sum_q Re(z_q exp(i q phi)). Orders are gathered into groups that share a window of R revolutions
//! (R the smallest whole number that makes every q R whole to 1e-9: R = 2 for the half orders of a
//! four-stroke engine, R = 7 for orders 8/7 and 16/7 behind a 3.5 : 1 gear). Within a group x is periodic
//! over its window; it is sampled at P points (8 per period of the highest harmonic, by one inverse real
//! FFT), and the largest sampled local maxima and minima are refined by Newton steps on the exact
//! trigonometric sum (every lobe whose sample is within the sampling's error bound of the best).
//! Orders that fit no common window (at most [`MAX_POINTS`] samples) form separate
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
/// Newton stops when its next step times the highest harmonic would be below this (rad): the step's
/// predicted extreme is then exact to rounding.
const NEWTON_DONE: f64 = 1e-5;
/// Samples per chunk of the candidate search.
const CHUNK: usize = 16;
/// Powers of e^{i phi} computed in a chain before the rest follow block by block.
const BLOCK: usize = 4;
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
    /// e^{i k step} at the samples, (cos, sin): Newton starts from them without a `sin_cos`.
    twiddle: Vec<(f64, f64)>,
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
    z: Vec<c64>,
    chunks: Vec<(f64, f64)>,
    maxima: Vec<(f64, f64, f64)>,
    minima: Vec<(f64, f64, f64)>,
    /// The group's amplitudes by harmonic, h = 1 ..= a multiple of [`BLOCK`]: real and imaginary parts.
    dense: (Vec<f64>, Vec<f64>),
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
                let points = (SAMPLES_PER_PERIOD * top).clamp(64, MAX_POINTS).next_multiple_of(CHUNK);
                let step = 2.0 * std::f64::consts::PI / points as f64;
                let twiddle = (0..points).map(|k| (k as f64 * step).sin_cos()).map(|(s, c)| (c, s)).collect();
                Group { members, harmonics, top, fft: planner.plan_fft_inverse(points), twiddle }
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
            z: Vec::new(),
            chunks: Vec::new(),
            maxima: Vec::new(),
            minima: Vec::new(),
            dense: (Vec::new(), Vec::new()),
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
            let z = std::mem::take(&mut w.z);
            total += group.half_range(&z, g, w);
            w.z = z;
        }
        total
    }
}

impl Group {
    fn half_range(&self, z: &[c64], g: usize, w: &mut SynthesisScratch) -> f64 {
        let (spectrum, signal, scratch) = (&mut w.spectra[g], &mut w.signals[g], &mut w.fft[g]);
        let (chunks, maxima, minima) = (&mut w.chunks, &mut w.maxima, &mut w.minima);
        spectrum.iter_mut().for_each(|x| *x = c64::new(0.0, 0.0));
        // Re(z e^{i h phi}) = (z/2) e^{i h phi} + conj: bin h of the Hermitian spectrum holds z/2.
        for (zq, &h) in z.iter().zip(&self.harmonics) {
            spectrum[h] += zq * 0.5;
        }
        // Bins 0 and N/2 are empty (1 <= h < N/8), so the spectrum is valid and this cannot fail.
        let _ = self.fft.process_with_scratch(spectrum, signal, scratch);
        let (re, im) = &mut w.dense;
        let padded = self.top.div_ceil(BLOCK) * BLOCK;
        re.clear();
        re.resize(padded, 0.0);
        im.clear();
        im.resize(padded, 0.0);
        for (zq, &h) in z.iter().zip(&self.harmonics) {
            re[h - 1] += zq.re;
            im[h - 1] += zq.im;
        }
        let dense = (&re[..], &im[..]);
        let step = 2.0 * std::f64::consts::PI / signal.len() as f64;
        // A sample is at most |x''|max (step/2)^2 / 2 below the top of its lobe: only the lobes whose
        // sample comes within that slack of the largest sample can hold the maximum (and likewise the
        // minimum). Chunk extremes first (a loop that vectorises), then only the chunks that can hold a
        // candidate are looked at sample by sample.
        let curvature: f64 = z.iter().zip(&self.harmonics).map(|(zq, &h)| (h * h) as f64 * magnitude(*zq)).sum();
        let slack = 0.5 * curvature * (0.5 * step).powi(2);
        chunks.clear();
        chunks.extend(signal.chunks(CHUNK).map(extremes));
        let (top, bottom) = chunks.iter().fold((f64::MIN, f64::MAX), |(hi, lo), c| (hi.max(c.0), lo.min(c.1)));
        maxima.clear();
        minima.clear();
        let p = signal.len();
        for (k, &(chi, clo)) in chunks.iter().enumerate() {
            let (look_hi, look_lo) = (chi + slack >= top, clo - slack <= bottom);
            if !(look_hi || look_lo) {
                continue;
            }
            for i in k * CHUNK..((k + 1) * CHUNK).min(p) {
                // Neighbours on the circle, without an integer division per sample.
                let (a, b, c) =
                    (signal[if i == 0 { p - 1 } else { i - 1 }], signal[i], signal[if i + 1 == p { 0 } else { i + 1 }]);
                // The vertex of the parabola through the three samples, in samples from i: a start nearer
                // the extreme than the sample (about one Newton step saved).
                let vertex = || {
                    let d = a - 2.0 * b + c;
                    if d != 0.0 {
                        (0.5 * (a - c) / d).clamp(-0.5, 0.5)
                    } else {
                        0.0
                    }
                };
                if look_hi && b + slack >= top && b >= a && b >= c {
                    maxima.push((b, i as f64, vertex()));
                }
                if look_lo && b - slack <= bottom && b <= a && b <= c {
                    minima.push((b, i as f64, vertex()));
                }
            }
        }
        // Refine the best sample first, then every other lobe whose sample, raised by the slack, could
        // still beat the refined value (however many: a cap on their number can miss the extreme).
        maxima.sort_by(|a, b| b.0.total_cmp(&a.0));
        minima.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut hi = f64::MIN;
        for &(x, at, start) in maxima.iter() {
            if hi != f64::MIN && x + slack <= hi {
                break;
            }
            hi = hi.max(self.refine(dense, (at as usize, x), start * step, true));
        }
        let mut lo = f64::MAX;
        for &(x, at, start) in minima.iter() {
            if lo != f64::MAX && x - slack >= lo {
                break;
            }
            lo = lo.min(self.refine(dense, (at as usize, x), start * step, false));
        }
        if hi >= lo {
            0.5 * (hi - lo)
        } else {
            0.0
        }
    }

    /// The exact extreme near a sample (`sample` = (index, x)): Newton steps on x'(phi) = 0 from `start`
    /// (rad from the sample); a step that does not improve the extreme is not taken. When the next step
    /// dphi times the highest harmonic would be below [`NEWTON_DONE`] (and the curvature has the
    /// extreme's sign), that step's own prediction x - x'^2 / (2 x'') is the extreme, without evaluating
    /// it: the Taylor series leaves x''' dphi^3 / 6 <= (1e-5)^3 / 6 of sum |z_h| (|x'''| <= top^3 sum
    /// |z_h|), below rounding.
    fn refine(&self, dense: (&[f64], &[f64]), sample: (usize, f64), start: f64, maximum: bool) -> f64 {
        let better = |x: f64, than: f64| if maximum { x >= than } else { x <= than };
        // The points as e^{i phi}: each from the last by a small turn.
        let (mut phi, mut best) = (self.twiddle[sample.0], sample.1);
        let from = times(phi, turn(start));
        let (x, mut d1, mut d2) = eval(dense, from);
        if better(x, best) {
            (phi, best) = (from, x);
        } else {
            (_, d1, d2) = eval(dense, phi);
        }
        for _ in 0..NEWTON_STEPS {
            if d2 == 0.0 {
                break;
            }
            let dphi = d1 / d2;
            if dphi.abs() * self.top as f64 <= NEWTON_DONE && (d2 < 0.0) == maximum {
                return best - 0.5 * d1 * dphi;
            }
            let next = times(phi, turn(-dphi));
            let (x, n1, n2) = eval(dense, next);
            if !better(x, best) {
                break;
            }
            (best, phi, d1, d2) = (x, next, n1, n2);
        }
        best
    }
}

/// e^{i x} as (cos, sin): by its Taylor series for the small turns of Newton's steps (|x| <= 0.05: the
/// first term left out is below 3e-20), `sin_cos` otherwise.
#[inline]
fn turn(x: f64) -> (f64, f64) {
    if x.abs() > 0.05 {
        let (s, c) = x.sin_cos();
        return (c, s);
    }
    let x2 = x * x;
    let c = 1.0 - x2 / 2.0 * (1.0 - x2 / 12.0 * (1.0 - x2 / 30.0 * (1.0 - x2 / 56.0)));
    let s = x * (1.0 - x2 / 6.0 * (1.0 - x2 / 20.0 * (1.0 - x2 / 42.0 * (1.0 - x2 / 72.0))));
    (c, s)
}

/// The product of two unit complex numbers (cos, sin).
#[inline]
fn times(a: (f64, f64), b: (f64, f64)) -> (f64, f64) {
    (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0)
}

/// x, x' and x'' at `e` = e^{i phi} = (cos, sin) of x = sum_h Re(z_h e^{i h phi}), h = 1, 2, ... with
/// `dense` = (Re z_h, Im z_h)
/// (length a multiple of [`BLOCK`]). Lane j of block b holds harmonic BLOCK b + j + 1 and steps to the next
/// block by one product with e^{i BLOCK phi}: the lanes are independent, so the loop vectorises and no long chain of
/// products waits on itself.
fn eval(dense: (&[f64], &[f64]), e: (f64, f64)) -> (f64, f64, f64) {
    let (c, s) = e;
    let (mut pr, mut pi, mut h) = ([0.0; BLOCK], [0.0; BLOCK], [0.0; BLOCK]);
    let (mut r, mut i) = (c, s);
    for j in 0..BLOCK {
        (pr[j], pi[j], h[j]) = (r, i, (j + 1) as f64);
        (r, i) = (r * c - i * s, r * s + i * c);
    }
    let (sr, si) = (pr[BLOCK - 1], pi[BLOCK - 1]);
    let (mut x, mut d1, mut d2) = ([0.0; BLOCK], [0.0; BLOCK], [0.0; BLOCK]);
    for (zr, zi) in dense.0.chunks_exact(BLOCK).zip(dense.1.chunks_exact(BLOCK)) {
        let zr: &[f64; BLOCK] = zr.try_into().expect("chunks of BLOCK");
        let zi: &[f64; BLOCK] = zi.try_into().expect("chunks of BLOCK");
        for j in 0..BLOCK {
            let vr = zr[j] * pr[j] - zi[j] * pi[j];
            let vi = zr[j] * pi[j] + zi[j] * pr[j];
            x[j] += vr;
            d1[j] -= h[j] * vi;
            d2[j] -= h[j] * h[j] * vr;
            (pr[j], pi[j]) = (pr[j] * sr - pi[j] * si, pr[j] * si + pi[j] * sr);
            h[j] += BLOCK as f64;
        }
    }
    let sum = |v: [f64; BLOCK]| v.iter().sum::<f64>();
    (sum(x), sum(d1), sum(d2))
}

/// (max, min) of a chunk, in four independent lanes (one running max would wait on itself at every
/// sample).
#[inline]
fn extremes(c: &[f64]) -> (f64, f64) {
    let (mut hi, mut lo) = ([f64::MIN; 4], [f64::MAX; 4]);
    let quads = c.chunks_exact(4);
    for &x in quads.remainder() {
        hi[0] = if x > hi[0] { x } else { hi[0] };
        lo[0] = if x < lo[0] { x } else { lo[0] };
    }
    for q in quads {
        for j in 0..4 {
            hi[j] = if q[j] > hi[j] { q[j] } else { hi[j] };
            lo[j] = if q[j] < lo[j] { q[j] } else { lo[j] };
        }
    }
    (hi[0].max(hi[1]).max(hi[2].max(hi[3])), lo[0].min(lo[1]).min(lo[2].min(lo[3])))
}

/// |z| without `hypot`'s care for overflow where none can occur (both parts within 1e150 and at least
/// 1e-150 when not zero); `hypot` otherwise. Within an ulp of `hypot`.
pub(crate) fn magnitude(z: c64) -> f64 {
    let m = z.re.abs().max(z.im.abs());
    if m < 1e150 && m > 1e-150 {
        (z.re * z.re + z.im * z.im).sqrt()
    } else {
        z.norm()
    }
}

#[cfg(test)]
mod tests {
    use std::f64::consts::PI;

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
    fn random_spectra_against_dense_sampling() {
        // 120 seeded random spectra of the 48 half orders of a four-stroke (window of 2 revolutions,
        // harmonics 1..48) with amplitudes decaying as h^-p (p from 0 to 3) and random phases, some with
        // only every second or fourth harmonic: the half-range against brute-force sampling at 2^16
        // points. The sampled extremes lie below the true ones by at most |x''|max (dt/2)^2 / 2, so the
        // synthesis must be >= the brute force (to 1e-12) and exceed it by no more than that bound.
        let orders: Vec<f64> = (1..=48).map(|k| 0.5 * k as f64).collect();
        let s = Synthesizer::new(&orders);
        let mut buf = s.scratch();
        let mut seed = 0x2545_f491_4f6c_dd1d_u64;
        let mut uniform = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let dense = 1 << 16;
        let table: Vec<c64> = (0..dense).map(|k| c64::from_polar(1.0, 2.0 * PI * k as f64 / dense as f64)).collect();
        for case in 0..120 {
            let power = 3.0 * uniform();
            let every = [1, 1, 2, 4][case % 4];
            let z: Vec<c64> = (1..=48)
                .map(|h| {
                    if h % every != 0 {
                        return c64::new(0.0, 0.0);
                    }
                    c64::from_polar((0.2 + uniform()) * (h as f64).powf(-power), 2.0 * PI * uniform())
                })
                .collect();
            let (mut lo, mut hi) = (f64::MAX, f64::MIN);
            for k in 0..dense {
                // x at 2 pi k / dense of the window: harmonic h advances h k steps of the table.
                let x: f64 = z.iter().enumerate().map(|(i, zq)| (zq * table[((i + 1) * k) % dense]).re).sum();
                lo = lo.min(x);
                hi = hi.max(x);
            }
            let brute = 0.5 * (hi - lo);
            let curvature: f64 = z.iter().enumerate().map(|(i, zq)| ((i + 1) * (i + 1)) as f64 * zq.norm()).sum();
            let bound = 0.5 * curvature * (PI / dense as f64).powi(2);
            let got = s.half_range(&z, &mut buf);
            assert!(
                got >= brute - 1e-12 * brute && got <= brute + bound + 1e-12 * brute,
                "case {case}: {got} vs {brute} (+{bound})"
            );
        }
    }

    #[test]
    fn the_fourth_largest_sampled_lobe_can_hold_the_maximum() {
        // The twist of the in-line four's crank nose at 1600 rpm with cylinder 2 misfiring (orders 0.5 ..
        // 12): sampled at 192 points, four maxima lie within the sampling's error bound and the true
        // maximum (sampling 200,000 points gives a half-range of 1.8565797779e-4, below the truth by at most 1e-11) is in
        // the fourth. A cap of three refined lobes gave 1.85294e-4.
        let orders: Vec<f64> = (1..=24).map(|k| 0.5 * k as f64).collect();
        let z = [
            c64::new(1.6971944562672175e-06, 3.4759952762981883e-06),
            c64::new(-6.3890071883895144e-06, 5.443671141166888e-06),
            c64::new(-4.5491838885965835e-06, -3.7850272889463493e-06),
            c64::new(-8.650828261022451e-07, 1.834632033719842e-05),
            c64::new(3.106813051658179e-06, -5.253859339910197e-06),
            c64::new(2.646247350597654e-07, 8.634632159658509e-07),
            c64::new(-4.310744353932974e-06, -6.796793246141998e-06),
            c64::new(2.1916415624417456e-07, 7.085843005793363e-07),
            c64::new(-1.1471902380575264e-06, -8.880332535528637e-06),
            c64::new(-1.6035574390073189e-06, -8.305791582573127e-07),
            c64::new(-7.264987803666436e-06, -1.0137717255195953e-05),
            c64::new(-6.123272895742647e-06, -1.3634189392058892e-05),
            c64::new(-3.976988639747952e-06, -7.385087683872178e-06),
            c64::new(-4.381308104648888e-06, 6.445955958926388e-07),
            c64::new(-1.2449023006954674e-05, -1.1545068171201173e-05),
            c64::new(-1.4586411734020981e-05, -1.9941914189862365e-05),
            c64::new(-4.965900940018936e-06, -3.608118787944396e-06),
            c64::new(-8.576262250282546e-06, 6.694820468576624e-06),
            c64::new(-3.207523430353692e-05, -1.5753494623646643e-05),
            c64::new(-6.660221469698558e-05, -4.523708510227668e-05),
            c64::new(4.179977253062467e-05, -1.3371119187064709e-05),
            c64::new(1.658316194795739e-05, -1.8870186575752597e-05),
            c64::new(1.9463474082932172e-05, 6.6237596484373555e-06),
            c64::new(1.0172711288328777e-05, 5.3904285516837614e-06),
        ];
        let s = Synthesizer::new(&orders);
        let mut buf = s.scratch();
        let got = s.half_range(&z, &mut buf);
        assert!((1.856_579_777_9e-4..1.856_579_777_9e-4 + 1e-11).contains(&got), "{got}");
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
