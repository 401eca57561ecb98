//! The reduced basis of the 3D forced response: the kept modes and the loaded DOFs' static residual
//! vectors, M-orthonormal, with the frame's matrices projected on it.

use faer::linalg::solvers::Solve;
use faer::{c64, Mat};

use super::MIN_MODES;
use crate::error::Error;
use crate::frame::{self, Frame};
use crate::modal::coupled::{self, Coupled};
use crate::system::{SpringLaw, System};

/// The frame in a reduced basis, ready for many (speed, order) solves: the undamped modes up to the
/// cut-off and, for every DOF a load acts on, its static residual vector (modal truncation
/// augmentation): V = [Phi, P K_s^-1 P^T B] with P = I - Phi Phi^T M and B the unit loads,
/// M-orthonormalised. Galerkin on V keeps every coupling the damping makes between them, and the static
/// response of the left-out modes to any load on those DOFs exactly.
pub(super) struct Reduced {
    pub(super) c: Coupled,
    /// The basis (n x r), M-orthonormal: the kept modes first.
    pub(super) basis: Mat<f64>,
    /// Eigenvalues of the kept modes (the first `lambda.len()` columns).
    lambda: Vec<f64>,
    /// V^T K V, V^T M V, V^T C V, V^T H V.
    kr: Mat<f64>,
    mr: Mat<f64>,
    cr: Mat<f64>,
    hr: Mat<f64>,
    /// Modal damping ratio of `[damping] modal_ratio` (on the kept modes).
    zeta: f64,
    /// K + iH, M and C for a direct solve instead (the reference, `cutoff_factor` infinite).
    direct: Option<(Mat<c64>, Mat<f64>, Mat<f64>)>,
    /// The springs whose stiffness follows the frequency or the speed (see [`LawSpring`]).
    laws: Vec<LawSpring>,
}

/// A driveline spring with a [`SpringLaw`] in the frame. The matrices hold it at its constant values (a
/// pendulum's spring at 0, a catalogue coupling at its C_Tdyn); each solve adds the difference to the
/// law at (w, Omega) as a rank-one term z b b^T, b the unit twist of its two DOFs (in the basis: u = V^T b,
/// and its DOFs' static residual vectors are in the basis, so the correction's static part is exact).
struct LawSpring {
    dofs: [Option<usize>; 2],
    law: SpringLaw,
    /// Speed of its frame over the reference's.
    r: f64,
    /// Its viscous damping (reference frame, N m s/rad) that the law keeps (0 when the law holds it).
    c_law: f64,
    /// The constant terms the matrices hold: stiffness, k eta, viscous c (reference frame).
    constant: (f64, f64, f64),
    /// V^T b.
    u: Vec<f64>,
}

impl LawSpring {
    /// The law's complex stiffness at w with the reference at `omega`, minus what the matrices hold.
    fn excess(&self, w: f64, omega: f64) -> c64 {
        let (k, ke) = self.law.at(w, self.r.abs() * omega);
        let r2 = self.r * self.r;
        let (k0, h0, c0) = self.constant;
        c64::new(k * r2 - k0, ke * r2 + w * self.c_law - h0 - w * c0)
    }
}

/// The springs of `system` with a law, on their frame DOFs (u left empty).
fn law_springs(system: &System, c: &Coupled) -> Vec<LawSpring> {
    system
        .springs
        .iter()
        .filter_map(|s| {
            let law = s.law.clone()?;
            let dofs = [s.dofs[0].and_then(|d| c.map[d]), s.dofs[1].and_then(|d| c.map[d])];
            let c_law = if law.holds_damping() { 0.0 } else { s.damping };
            let constant = (s.stiffness, s.stiffness * s.loss_factor, s.damping);
            Some(LawSpring { dofs, law, r: s.ratio, c_law, constant, u: Vec::new() })
        })
        .collect()
}

impl Reduced {
    pub(super) fn new(system: &System, w_max: f64, cutoff_factor: f64, load_dofs: &[usize]) -> Result<Reduced, Error> {
        let c = coupled::build(system)?;
        let mut laws = law_springs(system, &c);
        let mut load_dofs = load_dofs.to_vec();
        load_dofs.extend(laws.iter().flat_map(|l| l.dofs.into_iter().flatten()));
        load_dofs.sort_unstable();
        load_dofs.dedup();
        let k = c.frame.stiffness_matrix();
        let m = c.frame.mass_matrix();
        let fail = || Error::Analysis("the crankshaft frame has no positive-definite mass or stiffness matrix".into());
        let (vals, shapes) = frame::eigen(&k, &m).ok_or_else(fail)?;
        let cut = (cutoff_factor * w_max).powi(2);
        let kept = vals
            .iter()
            .take_while(|&&v| v.is_finite())
            .enumerate()
            .filter(|(i, &v)| *i < MIN_MODES || v <= cut)
            .count();
        let n = c.frame.dofs();
        let damping = c.frame.damping_matrix();
        let hyst = hysteresis(system, &c);
        let mut columns: Vec<Vec<f64>> = (0..kept).map(|j| (0..n).map(|i| shapes[(i, j)]).collect()).collect();
        if let Some(&first_out) = vals.get(kept).filter(|v| v.is_finite()) {
            // The shift only regularises the rigid-body mode, which P removes from load and result: 1e-6
            // of the lowest mode left out changes their flexibility by 1e-6.
            let sr = 1e-6 * first_out;
            let ks = Mat::from_fn(n, n, |i, j| k[(i, j)] + sr * m[(i, j)]);
            let llt = ks.llt(faer::Side::Lower).map_err(|_| fail())?;
            let phi = Mat::from_fn(n, kept, |i, j| shapes[(i, j)]);
            let mphi = &m * &phi;
            let b = Mat::from_fn(n, load_dofs.len(), |i, j| {
                let e = if i == load_dofs[j] { 1.0 } else { 0.0 };
                e - (0..kept).map(|r| mphi[(i, r)] * phi[(load_dofs[j], r)]).sum::<f64>()
            });
            let x = llt.solve(&b);
            for j in 0..x.ncols() {
                columns.push((0..n).map(|i| x[(i, j)]).collect());
            }
        }
        let basis = orthonormal(&columns, &m, kept);
        let project = |a: &Mat<f64>| basis.transpose() * a * &basis;
        let (kr, mr, cr, hr) = (project(&k), project(&m), project(&damping), project(&hyst));
        let lambda = vals[..kept].iter().map(|v| v.max(0.0)).collect();
        for l in laws.iter_mut() {
            let b = |i: usize| -> f64 {
                let at = |k: usize| if l.dofs[k] == Some(i) { 1.0 } else { 0.0 };
                at(0) - at(1)
            };
            l.u =
                (0..basis.ncols()).map(|j| l.dofs.into_iter().flatten().map(|i| b(i) * basis[(i, j)]).sum()).collect();
        }
        let direct = cutoff_factor
            .is_infinite()
            .then(|| (Mat::<c64>::from_fn(n, n, |i, j| c64::new(k[(i, j)], hyst[(i, j)])), m.clone(), damping.clone()));
        if direct.is_some() && system.modal_damping > 0.0 {
            return Err(Error::Input("the direct solve has no modal damping ([damping] modal_ratio)".into()));
        }
        Ok(Reduced { c, basis, lambda, kr, mr, cr, hr, zeta: system.modal_damping, direct, laws })
    }

    /// X for the harmonic load `f` at w with the reference turning at `omega` (rad/s; it sets the springs
    /// of a law).
    pub(super) fn solve(&self, f: &[c64], w: f64, omega: f64) -> Result<Vec<c64>, Error> {
        let (n, r) = (self.basis.nrows(), self.basis.ncols());
        let excess: Vec<c64> = self.laws.iter().map(|l| l.excess(w, omega)).collect();
        if let Some((kh, m, c)) = &self.direct {
            let mut d = Mat::<c64>::from_fn(n, n, |i, j| kh[(i, j)] + c64::new(-w * w * m[(i, j)], w * c[(i, j)]));
            for (l, z) in self.laws.iter().zip(&excess) {
                for (a, sa) in l.dofs.iter().zip([1.0, -1.0]) {
                    for (b, sb) in l.dofs.iter().zip([1.0, -1.0]) {
                        if let (Some(a), Some(b)) = (a, b) {
                            d[(*a, *b)] += *z * (sa * sb);
                        }
                    }
                }
            }
            let x = d.partial_piv_lu().solve(Mat::<c64>::from_fn(n, 1, |i, _| f[i]));
            return Ok((0..n).map(|i| x[(i, 0)]).collect());
        }
        // The loads touch few DOFs (the pins', the sources'): V^T f over those only.
        let loaded: Vec<(usize, c64)> = f.iter().copied().enumerate().filter(|(_, z)| z.norm_sqr() > 0.0).collect();
        let rhs = Mat::<c64>::from_fn(r, 1, |j, _| loaded.iter().map(|&(i, z)| z * self.basis[(i, j)]).sum());
        let a = Mat::<c64>::from_fn(r, r, |i, j| {
            let mut z = c64::new(self.kr[(i, j)] - w * w * self.mr[(i, j)], self.hr[(i, j)] + w * self.cr[(i, j)]);
            if i == j && i < self.lambda.len() {
                z += c64::new(0.0, 2.0 * self.zeta * self.lambda[i].sqrt() * w);
            }
            for (l, e) in self.laws.iter().zip(&excess) {
                z += *e * (l.u[i] * l.u[j]);
            }
            z
        });
        let q = a.partial_piv_lu().solve(&rhs);
        if (0..r).any(|i| !(q[(i, 0)].re.is_finite() && q[(i, 0)].im.is_finite())) {
            return Err(Error::Analysis(format!(
                "the crankshaft frame's response is unbounded at {} Hz: an undamped mode is excited at resonance; \
                 add damping (loss_factor, [damping] modal_ratio)",
                crate::units::num(w / (2.0 * std::f64::consts::PI))
            )));
        }
        // X = V q as one real product of V with q's real and imaginary parts (a matrix kernel, not n sums).
        let parts = Mat::<f64>::from_fn(r, 2, |j, k| if k == 0 { q[(j, 0)].re } else { q[(j, 0)].im });
        let x = &self.basis * &parts;
        Ok((0..n).map(|i| c64::new(x[(i, 0)], x[(i, 1)])).collect())
    }
}

/// The columns M-orthonormalised by modified Gram-Schmidt (twice, for the residual vectors), the first
/// `fixed` (already orthonormal modes) kept as they are; a column that is (numerically) a combination of
/// the ones before is dropped.
fn orthonormal(columns: &[Vec<f64>], m: &Mat<f64>, fixed: usize) -> Mat<f64> {
    let n = m.nrows();
    let times = |v: &[f64]| -> Vec<f64> { (0..n).map(|i| (0..n).map(|j| m[(i, j)] * v[j]).sum()).collect() };
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    let mut out: Vec<Vec<f64>> = columns[..fixed].to_vec();
    let mut mout: Vec<Vec<f64>> = out.iter().map(|v| times(v)).collect();
    for col in &columns[fixed..] {
        let mut v = col.clone();
        let start = dot(&v, &times(&v)).sqrt();
        for _ in 0..2 {
            for (u, mu) in out.iter().zip(&mout) {
                let c = dot(&v, mu);
                v.iter_mut().zip(u).for_each(|(x, y)| *x -= c * y);
            }
        }
        let mv = times(&v);
        let norm = dot(&v, &mv).sqrt();
        if norm > 1e-8 * start && norm > 0.0 {
            v.iter_mut().for_each(|x| *x /= norm);
            mout.push(mv.iter().map(|x| x / norm).collect());
            out.push(v);
        }
    }
    Mat::from_fn(n, out.len(), |i, j| out[j][i])
}

/// H: the crank beams' stiffness times the crank's loss factor, and each driveline spring's k eta.
pub(crate) fn hysteresis(system: &System, c: &Coupled) -> Mat<f64> {
    let eta = system.crankshaft.as_ref().map_or(0.0, |k| k.loss_factor);
    let mut beams = c.frame.clone();
    beams.springs.clear();
    let hb = beams.stiffness_matrix();
    let h = Mat::from_fn(hb.nrows(), hb.ncols(), |i, j| eta * hb[(i, j)]);
    let mut springs = Frame { positions: c.frame.positions.clone(), extra: c.frame.extra, ..Default::default() };
    for (s, &loss) in c.frame.springs.iter().zip(&c.spring_loss) {
        springs.springs.push(frame::DofSpring { stiffness: s.stiffness * loss, ..*s });
    }
    let hs = springs.stiffness_matrix();
    h + hs
}
