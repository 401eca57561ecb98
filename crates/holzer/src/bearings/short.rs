//! The short (Ocvirk) journal bearing with half-Sommerfeld cavitation, exact for arbitrary journal motion.
//!
//! Journal centre e = C eps (eps dimensionless, bearing-fixed frame), film h = C (1 - eps . n(theta)).
//! With the mean surface speed w_bar = (w_journal + w_bearing) / 2, the Reynolds equation's right-hand side
//! is pure squeeze in a frame turning at w_bar, with the squeeze velocity nu = d eps/dt - w_bar z x eps
//! (1/s). Dropping the circumferential pressure flow (short bearing, L/D small) and setting negative
//! pressures to zero (the film is active where nu . n > 0):
//!   p(theta, z) = 6 mu (nu . n) (L^2/4 - z^2) / (C^2 (1 - eps . n)^3),
//!   F_film = -(mu R L^3 / C^2) |nu| K(eps, nu_hat),  K = int_{nu_hat . n > 0} (nu_hat . n) n / (1 - eps . n)^3.
//! K is evaluated in closed form (Capone 1991, in the atan2 form of the reference notes; checked against
//! quadrature in the tests). Sources: ../shared/notes/bearings.md sections 2.1-2.3.
//!
//! Mobility (quasi-static, massless journal; Booker): the film force balances the applied load W,
//! F_film(eps, nu) = -W. F is positively homogeneous of degree 1 in nu, so nu_hat is the root of one angle
//! (K parallel to W) and |nu| = |W| C^2 / (mu R L^3 |K|).

use std::f64::consts::PI;

/// K(eps, nu_hat) for eps = (x, y), |eps| < 1, and the squeeze direction at angle `psi` (rad).
pub fn k_vector(x: f64, y: f64, psi: f64) -> [f64; 2] {
    // Capone's a, b for a unit squeeze velocity (a = nu_x / w_bar = cos psi, b = -nu_y / w_bar = -sin psi
    // at w_bar = 1) give his angle alpha = atan2(-a, -b): of a unit vector, so its sine and cosine are -a
    // and -b themselves.
    let (sp, cp) = psi.sin_cos();
    let (sa, ca) = (-cp, sp);
    let s2 = (1.0 - x * x - y * y).max(1e-300);
    let s = s2.sqrt();
    let u = y * ca - x * sa;
    let q = x * ca + y * sa;
    let g = (2.0 / s) * (PI / 2.0 + (u / s).atan());
    let v = (2.0 + u * g) / s2;
    let sq = q / (1.0 - q * q);
    let f = 1.0 / (2.0 * s2);
    [f * (3.0 * x * v - g * sa - 2.0 * sq * ca), f * (3.0 * y * v + g * ca - 2.0 * sq * sa)]
}

/// The squeeze velocity nu (1/s) at which the film carries the load `w` (N) with the journal at `eps`:
/// F_film(eps, nu) = -w. `scale` = mu R L^3 / C^2 (N s). `guess` is the angle of nu at the previous call
/// (rad), updated. Zero load: nu = 0.
pub fn squeeze_for_load(eps: [f64; 2], w: [f64; 2], scale: f64, guess: &mut f64) -> [f64; 2] {
    squeeze_for_load_with(&k_vector, eps, w, scale, guess)
}

/// As [`squeeze_for_load`] with the film's K(x, y, psi) given (the short bearing's, or a finite bearing's
/// table in the same normalisation).
pub fn squeeze_for_load_with(
    k_vector: &dyn Fn(f64, f64, f64) -> [f64; 2],
    eps: [f64; 2],
    w: [f64; 2],
    scale: f64,
    guess: &mut f64,
) -> [f64; 2] {
    let mut state = Inversion { psi: *guess, slope: None };
    let nu = state.squeeze(k_vector, eps, w, scale);
    *guess = state.psi;
    nu
}

/// The film inversion's state between calls along an orbit: the last squeeze angle and the slope of the
/// angle miss there. The next call starts with a Newton step on that slope (the slope changes little from
/// one call to the next), which saves the secant's second start point and about two steps.
#[derive(Clone, Copy, Debug, Default)]
pub struct Inversion {
    /// Angle of the last squeeze velocity, rad.
    pub psi: f64,
    slope: Option<f64>,
}

impl Inversion {
    /// A start at angle `psi` (rad).
    pub fn new(psi: f64) -> Inversion {
        Inversion { psi, slope: None }
    }

    /// As [`squeeze_for_load_with`], from this state (updated).
    pub fn squeeze(
        &mut self,
        k_vector: &dyn Fn(f64, f64, f64) -> [f64; 2],
        eps: [f64; 2],
        w: [f64; 2],
        scale: f64,
    ) -> [f64; 2] {
        // Loads and K are far from overflow when squared: sqrt, not the slower hypot.
        let wn = (w[0] * w[0] + w[1] * w[1]).sqrt();
        if wn == 0.0 {
            return [0.0, 0.0];
        }
        // The angle d from the load to K, as 2 tan(d/2) = 2 (w x K) / (|w||K| + w . K): through 0 at the
        // root with slope 1 there (as d itself), monotone in d over (-pi, pi), and without the atan2 the
        // secant would otherwise pay on every step; infinite where K points against the load (d = pi),
        // which sends the secant to the scan. The last K evaluated is kept: the root is usually the last
        // point tried, and its K gives |nu|.
        let last = std::cell::Cell::new((f64::NAN, [0.0; 2]));
        let miss = |psi: f64| {
            let k = k_vector(eps[0], eps[1], psi);
            last.set((psi, k));
            let (cross, dot) = (w[0] * k[1] - w[1] * k[0], w[0] * k[0] + w[1] * k[1]);
            let den = wn * (k[0] * k[0] + k[1] * k[1]).sqrt() + dot;
            if den > 0.0 {
                2.0 * cross / den
            } else {
                f64::INFINITY
            }
        };
        // The angle itself, in (-pi, pi], for the scan: its jump at d = pi is told from the root by size.
        let angle = |psi: f64| {
            let k = k_vector(eps[0], eps[1], psi);
            last.set((psi, k));
            (w[0] * k[1] - w[1] * k[0]).atan2(w[0] * k[0] + w[1] * k[1])
        };
        let psi = root(&miss, self.psi, &mut self.slope).unwrap_or_else(|| {
            // Scan the circle for the bracket (the map psi -> angle of K turns once around).
            let n = 72;
            let mut found = w[1].atan2(w[0]);
            for i in 0..n {
                let (p0, p1) = (2.0 * PI * i as f64 / n as f64, 2.0 * PI * (i + 1) as f64 / n as f64);
                let (m0, m1) = (angle(p0), angle(p1));
                if (m0 <= 0.0) != (m1 <= 0.0) && (m1 - m0).abs() < PI {
                    found = bisect(&angle, p0, p1);
                    break;
                }
            }
            found
        });
        self.psi = psi;
        let k = match last.get() {
            (p, k) if p == psi => k,
            _ => k_vector(eps[0], eps[1], psi),
        };
        let size = wn / (scale * (k[0] * k[0] + k[1] * k[1]).sqrt());
        [size * psi.cos(), size * psi.sin()]
    }
}

/// Secant steps from `start` while they stay near it (the angle moves little between calls); `None` when
/// they do not converge, so the caller scans.
fn root(f: &impl Fn(f64) -> f64, start: f64, slope: &mut Option<f64>) -> Option<f64> {
    let x0 = start;
    let f0 = f(x0);
    if f0.abs() < 1e-13 {
        return Some(x0);
    }
    // A Newton step on the remembered slope (bounded), else a small probe.
    let x1 = match *slope {
        Some(s) if s != 0.0 && s.is_finite() => x0 - (f0 / s).clamp(-0.3, 0.3),
        _ => x0 + 1e-3,
    };
    let (mut x0, mut f0, mut x1) = (x0, f0, x1);
    let mut f1 = f(x1);
    for _ in 0..30 {
        if x1 != x0 && f1 != f0 {
            *slope = Some((f1 - f0) / (x1 - x0));
        }
        // Converged: the angle is right, or the step has shrunk to rounding (a tabulated K's angle is
        // only smooth to its own rounding).
        if f1.abs() < 1e-13 || (x1 - x0).abs() < 1e-13 && f1.abs() < 1e-9 {
            return Some(x1);
        }
        let d = f1 - f0;
        if d == 0.0 || !d.is_finite() {
            return (f1.abs() < 1e-9).then_some(x1);
        }
        let x2 = x1 - f1 * (x1 - x0) / d;
        if !x2.is_finite() || (x2 - start).abs() > 1.0 {
            return None;
        }
        // A step this small is the secant's last: its error is of the order of its square.
        if (x2 - x1).abs() < 1e-12 {
            return Some(x2);
        }
        (x0, f0, x1) = (x1, f1, x2);
        f1 = f(x1);
    }
    None
}

fn bisect(f: &impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    let rising = f(lo) <= 0.0;
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if (f(mid) <= 0.0) == rising {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Peak film pressure, Pa, at mid-length: (3/2) mu (L/C)^2 max over theta of g = (nu . n) / (1 - eps . n)^3,
/// with `nu` in 1/s. A 12-point scan of the active half (nu . n > 0; the points by rotating one unit
/// vector, one sine and cosine in all), then Newton's method on (ln g)' in closed form inside the scan's
/// bracket, bisecting when a step would leave it (the function has one maximum there: the film's thinnest
/// place weighted by the squeeze). Converges to ~1e-16 of the value in 3 to 5 steps.
pub fn peak_pressure(eps: [f64; 2], nu: [f64; 2], mu: f64, length: f64, clearance: f64) -> f64 {
    let value = |c: f64, s: f64| {
        let squeeze = nu[0] * c + nu[1] * s;
        if squeeze <= 0.0 {
            0.0
        } else {
            squeeze / (1.0 - eps[0] * c - eps[1] * s).powi(3)
        }
    };
    let centre = nu[1].atan2(nu[0]);
    let n = 12;
    let step = PI / n as f64;
    let first = centre - PI / 2.0 + 0.5 * step;
    let (mut s, mut c) = first.sin_cos();
    let (ss, cs) = step.sin_cos();
    let (mut best, mut g_best) = (0, -1.0);
    for k in 0..n {
        let g = value(c, s);
        if g > g_best {
            (best, g_best) = (k, g);
        }
        (c, s) = (c * cs - s * ss, s * cs + c * ss);
    }
    // The bracket stays inside the active half, where ln g is defined.
    let t_best = first + best as f64 * step;
    let (mut lo, mut hi) =
        ((t_best - step).max(centre - PI / 2.0 + 1e-9), (t_best + step).min(centre + PI / 2.0 - 1e-9));
    let mut t = t_best;
    for _ in 0..40 {
        let (s, c) = t.sin_cos();
        let (sq, sq_t) = (nu[0] * c + nu[1] * s, nu[1] * c - nu[0] * s);
        let (d, d_t) = (1.0 - eps[0] * c - eps[1] * s, eps[0] * s - eps[1] * c);
        let (a, b) = (sq_t / sq, d_t / d);
        let f1 = a - 3.0 * b;
        if f1 > 0.0 {
            lo = t;
        } else {
            hi = t;
        }
        // (ln g)'' with S'' = -S and D'' = 1 - D.
        let f2 = -1.0 - a * a - 3.0 * ((1.0 - d) / d - b * b);
        // At the maximum g is flat: an angle 1e-9 rad off changes it by ~1e-17 relative, while (ln g)' has
        // rounding noise of ~1e-10 there that a tighter stop would chase.
        let newton = if f2 < 0.0 { -f1 / f2 } else { f64::INFINITY };
        if newton.abs() <= 1e-9 {
            t += newton;
            break;
        }
        t = if t + newton > lo && t + newton < hi { t + newton } else { 0.5 * (lo + hi) };
        if hi - lo <= 1e-9 {
            break;
        }
    }
    let (s, c) = t.sin_cos();
    1.5 * mu * (length / clearance).powi(2) * value(c, s).max(g_best)
}
