//! The impedance table of a finite bearing (the seed's "pre-calculated force database"): the FD Reynolds
//! solution ([`super::reynolds`]) of a unit squeeze tabulated over the eccentricity and the squeeze
//! direction for one L/D, then interpolated. With it the film force of any journal motion is
//! F_film = -(mu R L^3 / C^2) |nu| K(eps, nu_hat), as for the short bearing, but without the short
//! bearing's neglect of the circumferential flow and without superposing rotation and squeeze.
//!
//! Built once (plan), then cheap to evaluate (RustFFT's pattern): the cost is one FD solve per
//! (eps, psi) point on half the circle of psi (K(eps, -psi) mirrors K(eps, psi)), each warm-started from
//! its neighbour. Interpolation: of the ratio (as complex numbers) of the table's K to the short
//! bearing's closed-form K at the same point, which removes the film's concentration toward the thinnest
//! gap (K changes by 40 % per 5 deg of squeeze direction at eps 0.86; the ratio by little), then times the
//! short bearing's K at the query; in psi a periodic Catmull-Rom cubic, in eps a cubic through the four
//! nearest. Above the table's largest eccentricity the ratio is held and K follows the short bearing.

use std::f64::consts::PI;

use serde::{Deserialize, Serialize};

use super::reynolds::{solve, Drive, Grid};

/// The impedance table of one L/D.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ImpedanceTable {
    /// Width ratio L/D it was built for.
    pub l_over_d: f64,
    /// FD grid: nodes around, cells over the half-length.
    pub grid: [usize; 2],
    /// Eccentricities, increasing from 0.
    pub eccentricity: Vec<f64>,
    /// Squeeze directions from the line of centres, rad, equally spaced over [0, 2 pi).
    pub squeeze_angle: Vec<f64>,
    /// K (along, across the line of centres) per eccentricity, per squeeze angle.
    pub k: Vec<Vec<[f64; 2]>>,
    /// Largest P (in units of mu |nu| (R/C)^2) per eccentricity, per squeeze angle.
    pub peak: Vec<Vec<f64>>,
    /// K and the peak over the short bearing's at the table's points (what is interpolated), row after
    /// row of eccentricity (stride: the squeeze angles), made by [`ImpedanceTable::prepare`].
    #[serde(skip)]
    ratio: Vec<[f64; 3]>,
    /// Per eccentricity interval: the rows of its cubic (three at the ends) and the inverses of their
    /// Lagrange denominators, made by [`ImpedanceTable::prepare`].
    #[serde(skip)]
    windows: Vec<Window>,
}

/// The eccentricity rows of the cubic for one interval and 1 / prod(e_i - e_m) of each.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Window {
    index: [usize; 4],
    inverse: [f64; 4],
    count: usize,
}

/// Default table size: eccentricities (clustered toward the largest) and squeeze angles.
pub const DEFAULT_SIZE: (usize, usize) = (50, 36);
/// Largest tabulated eccentricity.
pub const MAX_ECCENTRICITY: f64 = 0.99;

impl ImpedanceTable {
    /// Builds the table for `l_over_d` with `n_eps` eccentricities 0 .. [`MAX_ECCENTRICITY`] (spaced as
    /// sin, so that they crowd where the film changes fastest) and `n_psi` (even) squeeze angles.
    pub fn build(l_over_d: f64, n_eps: usize, n_psi: usize, grid: &Grid) -> ImpedanceTable {
        let (n_eps, n_psi) = (n_eps.max(3), n_psi.max(8).div_ceil(2) * 2);
        let eccentricity: Vec<f64> =
            (0..n_eps).map(|i| MAX_ECCENTRICITY * (0.5 * PI * i as f64 / (n_eps - 1) as f64).sin()).collect();
        let squeeze_angle: Vec<f64> = (0..n_psi).map(|j| 2.0 * PI * j as f64 / n_psi as f64).collect();
        let mut k = vec![vec![[0.0; 2]; n_psi]; n_eps];
        let mut peak = vec![vec![0.0; n_psi]; n_eps];
        let mut start: Option<Vec<f64>> = None;
        for (i, &eps) in eccentricity.iter().enumerate() {
            for j in 0..=n_psi / 2 {
                let film =
                    solve(eps, l_over_d, Drive::Squeeze { psi: squeeze_angle[j] }, grid, false, start.as_deref());
                k[i][j] = film.force;
                peak[i][j] = film.peak;
                // The mirror image: the film of -psi is the film of psi reflected about the line of centres.
                let m = (n_psi - j) % n_psi;
                k[i][m] = [film.force[0], -film.force[1]];
                peak[i][m] = film.peak;
                start = Some(film.pressure);
            }
            // The next eccentricity starts from this one's psi = 0 neighbourhood again.
            start = None;
        }
        let mut t = ImpedanceTable {
            l_over_d,
            grid: [grid.theta.max(8).div_ceil(2) * 2, grid.zeta.max(2)],
            eccentricity,
            squeeze_angle,
            k,
            peak,
            ratio: Vec::new(),
            windows: Vec::new(),
        };
        t.prepare();
        t
    }

    /// A table from its JSON (as `holzer bearing-table` writes it), checked and prepared.
    ///
    /// # Errors
    /// A message when the text is not a table, or its arrays do not fit together.
    pub fn from_json(text: &str) -> Result<ImpedanceTable, String> {
        let mut t: ImpedanceTable = serde_json::from_str(text).map_err(|e| e.to_string())?;
        let (ne, np) = (t.eccentricity.len(), t.squeeze_angle.len());
        let fits = ne >= 3
            && np >= 8
            && t.k.len() == ne
            && t.peak.len() == ne
            && t.k.iter().all(|r| r.len() == np)
            && t.peak.iter().all(|r| r.len() == np)
            && t.eccentricity.windows(2).all(|w| w[0] < w[1])
            && t.eccentricity[0] >= 0.0
            && t.eccentricity[ne - 1] < 1.0
            && t.l_over_d > 0.0
            && t.k.iter().flatten().flatten().chain(t.peak.iter().flatten()).all(|v| v.is_finite());
        if !fits {
            return Err("its eccentricities, squeeze angles, K and peak do not fit together".into());
        }
        t.prepare();
        Ok(t)
    }

    /// Computes what the look-ups interpolate: per point K / K_short (as complex numbers) and
    /// peak / peak_short.
    fn prepare(&mut self) {
        let (ne, np) = (self.eccentricity.len(), self.squeeze_angle.len());
        self.ratio = (0..ne * np)
            .map(|n| {
                let (i, j) = (n / np, n % np);
                let (e, psi) = (self.eccentricity[i], self.squeeze_angle[j]);
                let r = divide(self.k[i][j], super::short::k_vector(e, 0.0, psi));
                [r[0], r[1], self.peak[i][j] / short_peak(e, psi, self.l_over_d).max(1e-300)]
            })
            .collect();
        let last = ne - 1;
        self.windows = (0..last)
            .map(|i0| {
                let (lo, hi) = (i0.saturating_sub(1), (i0 + 2).min(last));
                let mut w = Window::default();
                for i in lo..=hi {
                    let den: f64 =
                        (lo..=hi).filter(|&m| m != i).map(|m| self.eccentricity[i] - self.eccentricity[m]).product();
                    w.index[w.count] = i;
                    w.inverse[w.count] = 1.0 / den;
                    w.count += 1;
                }
                w
            })
            .collect();
    }

    /// K in the bearing frame for the journal at eps = (x, y) squeezing at angle `psi` (rad, bearing
    /// frame): in the line of centres' frame the table's ratio to the short bearing's K, interpolated,
    /// times the short bearing's K there (closed form), turned back.
    pub fn k_vector(&self, x: f64, y: f64, psi: f64) -> [f64; 2] {
        self.at(x, y).k_vector(psi)
    }

    /// The largest film pressure in units of mu |nu| (R/C)^2 at eps = (x, y) squeezing at `psi`: the
    /// table's ratio to the short bearing's peak, interpolated, times the short bearing's peak.
    pub fn peak(&self, x: f64, y: f64, psi: f64) -> f64 {
        let (e, rel) = (x.hypot(y), psi - y.atan2(x));
        let short = |eps: f64, psi: f64| short_peak(eps, psi, self.l_over_d);
        // The ratio at the grid points is formed once, by `prepare`.
        self.lookup(e, rel, 2) * short(e.min(0.9999), rel)
    }

    /// Interpolates component `c` of the ratios (0, 1: K's; 2: the peak's) at eccentricity `e` (held at
    /// the table's largest beyond it) and relative angle `rel`: periodic Catmull-Rom in the angle, a cubic
    /// through the four nearest eccentricities.
    fn lookup(&self, e: f64, rel: f64, c: usize) -> f64 {
        let rows = self.rows(e);
        let (at, t) = self.columns(rel);
        let mut p = [0.0; 4];
        for (k, pk) in p.iter_mut().enumerate() {
            for r in 0..rows.count {
                *pk += rows.weight[r] * self.ratio[rows.base[r] + at[k]][c];
            }
        }
        catmull_rom(p, t)
    }

    /// The eccentricity rows of a look-up at `e` and their cubic Lagrange weights (three at the ends:
    /// quadratic): the interval by bisection, its denominators from `prepare`.
    fn rows(&self, e: f64) -> Rows {
        let last = self.eccentricity.len() - 1;
        let e = e.min(self.eccentricity[last]);
        let i0 = self.eccentricity.partition_point(|&x| x <= e).clamp(1, last) - 1;
        let w = &self.windows[i0];
        let d: [f64; 4] = std::array::from_fn(|k| if k < w.count { e - self.eccentricity[w.index[k]] } else { 1.0 });
        let mut rows = Rows { base: [0; 4], weight: [0.0; 4], count: w.count };
        let np = self.squeeze_angle.len();
        for r in 0..w.count {
            let others: f64 = (0..w.count).filter(|&m| m != r).map(|m| d[m]).product();
            rows.base[r] = w.index[r] * np;
            rows.weight[r] = others * w.inverse[r];
        }
        rows
    }

    /// The four squeeze-angle columns of the cubic at relative angle `rel` and the fraction between the
    /// middle two.
    fn columns(&self, rel: f64) -> ([usize; 4], f64) {
        let n_psi = self.squeeze_angle.len();
        let n = n_psi as f64;
        // The angle in steps, wrapped to [0, n) by a floor (not the slower fmod of rem_euclid).
        let u = rel * (n / (2.0 * PI));
        let u = u - (u / n).floor() * n;
        let j0 = (u as usize).min(n_psi - 1);
        (std::array::from_fn(|k| (j0 + n_psi + k - 1) % n_psi), u - j0 as f64)
    }

    /// The table at one journal position eps = (x, y): what a film inversion, which holds eps and varies
    /// the squeeze angle, evaluates many times (the line of centres and the eccentricity rows found once).
    pub fn at(&self, x: f64, y: f64) -> TableAt<'_> {
        let e = (x * x + y * y).sqrt();
        let phi = y.atan2(x);
        // The line of centres' direction without sin_cos (at the centre: along x, as atan2(0, 0) = 0).
        let (s, c) = if e > 0.0 { (y / e, x / e) } else { (0.0, 1.0) };
        TableAt { table: self, e, phi, s, c, rows: self.rows(e) }
    }
}

/// Rows of a look-up: offsets into the ratios and weights (`count` of them).
#[derive(Clone, Copy, Debug)]
struct Rows {
    base: [usize; 4],
    weight: [f64; 4],
    count: usize,
}

/// The periodic Catmull-Rom cubic through p1, p2 (p0, p3 their neighbours) at fraction `t`.
fn catmull_rom([p0, p1, p2, p3]: [f64; 4], t: f64) -> f64 {
    p1 + 0.5 * t * (p2 - p0 + t * (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3 + t * (3.0 * (p1 - p2) + p3 - p0)))
}

/// [`ImpedanceTable::k_vector`] at a fixed journal position ([`ImpedanceTable::at`]).
#[derive(Clone, Copy, Debug)]
pub struct TableAt<'a> {
    table: &'a ImpedanceTable,
    e: f64,
    phi: f64,
    s: f64,
    c: f64,
    rows: Rows,
}

impl TableAt<'_> {
    /// K in the bearing frame squeezing at angle `psi` (rad): as [`ImpedanceTable::k_vector`].
    pub fn k_vector(&self, psi: f64) -> [f64; 2] {
        let rel = psi - self.phi;
        let (at, t) = self.table.columns(rel);
        let (rows, ratios) = (&self.rows, &self.table.ratio);
        let mut p = [[0.0; 4]; 2];
        for k in 0..4 {
            for r in 0..rows.count {
                let v = ratios[rows.base[r] + at[k]];
                p[0][k] += rows.weight[r] * v[0];
                p[1][k] += rows.weight[r] * v[1];
            }
        }
        let ratio = [catmull_rom(p[0], t), catmull_rom(p[1], t)];
        let [a, b] = multiply(ratio, super::short::k_vector(self.e.min(0.9999), 0.0, rel));
        [a * self.c - b * self.s, a * self.s + b * self.c]
    }
}

/// a / b as complex numbers (a 2-vector as re, im): the turn and stretch from b to a.
fn divide(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    let d = (b[0] * b[0] + b[1] * b[1]).max(1e-300);
    [(a[0] * b[0] + a[1] * b[1]) / d, (a[1] * b[0] - a[0] * b[1]) / d]
}

fn multiply(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] * b[0] - a[1] * b[1], a[0] * b[1] + a[1] * b[0]]
}

/// The short bearing's largest P (units mu |nu| (R/C)^2) at mid-length, eps along x, squeezing at psi:
/// (3/2) (L/R)^2 max over theta of (nu_hat . n) / H^3.
fn short_peak(eps: f64, psi: f64, l_over_d: f64) -> f64 {
    let nu = [psi.cos(), psi.sin()];
    // short::peak_pressure in SI with mu = 1, L = 2 l_over_d, C = 1 (R = 1): (3/2) mu (L/C)^2 max(..).
    super::short::peak_pressure([eps, 0.0], nu, 1.0, 2.0 * l_over_d, 1.0)
}
