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
    /// K and the peak over the short bearing's at the table's points (what is interpolated), made by
    /// [`ImpedanceTable::prepare`].
    #[serde(skip)]
    ratio: Vec<Vec<[f64; 3]>>,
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
        self.ratio = (0..self.eccentricity.len())
            .map(|i| {
                (0..self.squeeze_angle.len())
                    .map(|j| {
                        let (e, psi) = (self.eccentricity[i], self.squeeze_angle[j]);
                        let r = divide(self.k[i][j], super::short::k_vector(e, 0.0, psi));
                        [r[0], r[1], self.peak[i][j] / short_peak(e, psi, self.l_over_d).max(1e-300)]
                    })
                    .collect()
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
        let ratio = self.lookup(e, rel, |t, i, j| [t.ratio[i][j][2], 0.0]);
        ratio[0] * short(e.min(0.9999), rel)
    }

    /// Interpolates `value` at eccentricity `e` (held at the table's largest beyond it) and relative
    /// angle `rel`: periodic Catmull-Rom in the angle, a cubic through the four nearest eccentricities.
    fn lookup(&self, e: f64, rel: f64, value: impl Fn(&Self, usize, usize) -> [f64; 2]) -> [f64; 2] {
        self.lookup_rows(&self.rows(e), rel, value)
    }

    /// The eccentricity rows of a look-up at `e` and their cubic Lagrange weights (three at the ends:
    /// quadratic).
    fn rows(&self, e: f64) -> Rows {
        let last = self.eccentricity.len() - 1;
        let e = e.min(self.eccentricity[last]);
        let i0 = self.eccentricity.partition_point(|&x| x <= e).clamp(1, last) - 1;
        let (lo, hi) = (i0.saturating_sub(1), (i0 + 2).min(last));
        let mut rows = Rows { index: [0; 4], weight: [0.0; 4], count: 0 };
        for i in lo..=hi {
            let basis: f64 = (lo..=hi)
                .filter(|&m| m != i)
                .map(|m| (e - self.eccentricity[m]) / (self.eccentricity[i] - self.eccentricity[m]))
                .product();
            rows.index[rows.count] = i;
            rows.weight[rows.count] = basis;
            rows.count += 1;
        }
        rows
    }

    fn lookup_rows(&self, rows: &Rows, rel: f64, value: impl Fn(&Self, usize, usize) -> [f64; 2]) -> [f64; 2] {
        let n_psi = self.squeeze_angle.len();
        let step = 2.0 * PI / n_psi as f64;
        let u = rel.rem_euclid(2.0 * PI) / step;
        let j0 = u.floor() as usize;
        let t = u - j0 as f64;
        let along = |i: usize| {
            let p: [[f64; 2]; 4] = std::array::from_fn(|k| value(self, i, (j0 + n_psi + k - 1) % n_psi));
            let mut out = [0.0; 2];
            for (k, o) in out.iter_mut().enumerate() {
                let (p0, p1, p2, p3) = (p[0][k], p[1][k], p[2][k], p[3][k]);
                *o = p1
                    + 0.5 * t * (p2 - p0 + t * (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3 + t * (3.0 * (p1 - p2) + p3 - p0)));
            }
            out
        };
        let mut v = [0.0; 2];
        for r in 0..rows.count {
            let a = along(rows.index[r]);
            v[0] += rows.weight[r] * a[0];
            v[1] += rows.weight[r] * a[1];
        }
        v
    }

    /// The table at one journal position eps = (x, y): what a film inversion, which holds eps and varies
    /// the squeeze angle, evaluates many times (the line of centres and the eccentricity rows found once).
    pub fn at(&self, x: f64, y: f64) -> TableAt<'_> {
        let (e, phi) = (x.hypot(y), y.atan2(x));
        let (s, c) = phi.sin_cos();
        TableAt { table: self, e, phi, s, c, rows: self.rows(e) }
    }
}

/// Rows of a look-up: indices and weights (`count` of them).
#[derive(Clone, Copy, Debug)]
struct Rows {
    index: [usize; 4],
    weight: [f64; 4],
    count: usize,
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
        let ratio = self.table.lookup_rows(&self.rows, rel, |t, i, j| [t.ratio[i][j][0], t.ratio[i][j][1]]);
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
