//! The dynamic stiffness D(w) = K (1 + i eta) + i w C - w^2 J and its solution D X = T, exactly.
//!
//! - Trees of elements (every chain and branched driveline): complex Gaussian elimination from the leaves
//!   on the system's forest ([`crate::tree`]), no fill-in, O(N) per frequency.
//! - Loops of elements, or modal damping (whose matrix is dense): faer's dense LU, O(N^3) per frequency.
//!   Modal damping adds C_modal = (J Phi) diag(2 zeta w_k) (J Phi)^T, with Phi the J-normalised elastic
//!   modes, to the element dampers, so that every mode gets the modal damping ratio zeta on top of what
//!   the elements give: C = C_modal + C_elements, solved in physical coordinates without approximation.
//! - Springs with a [`SpringLaw`] (a coupling's stiffness over frequency, a pendulum absorber's
//!   centrifugal spring over speed) are kept out of the prepared sums and added at each frequency and speed
//!   ([`DynamicStiffness::solve_at`]); the tree path then takes one frequency at a time.
//! - Modal damping alone (no element or absolute damper, no loss factor, every DOF with inertia): the
//!   system is classically damped, Phi^T D(w) Phi = diag(w_k^2 - w^2 + i 2 zeta w_k w) over the complete
//!   J-normalised basis (rigid-body modes included), so X = sum_k phi_k (phi_k . T) / (w_k^2 - w^2 +
//!   i 2 zeta w_k w): the same solution, O(N^2) per frequency instead of the dense LU's O(N^3).

use faer::linalg::solvers::Solve;
use faer::{c64, Mat};
use rayon::prelude::*;

use super::lanes::{Lanes, LANES};
use crate::error::Error;
use crate::system::{SpringLaw, System};
use crate::tree::{Forest, Scalar, TreeFactor, GROUND};

/// One element between two DOFs (or a DOF and the ground), reduced to the reference frame.
#[derive(Clone, Copy, Debug)]
struct Edge {
    a: usize,
    b: usize,
    k: f64,
    c: f64,
    eta: f64,
}

/// A pivot smaller than this fraction of its diagonal entry would cost about as many digits; such
/// frequencies are solved with pivoting instead.
const PIVOT_GUARD: f64 = 1e-8;

/// Prepared once per system; [`DynamicStiffness::solve`] then costs O(N) on trees.
#[derive(Clone, Debug)]
pub struct DynamicStiffness {
    n: usize,
    j: Vec<f64>,
    c_abs: Vec<f64>,
    edges: Vec<Edge>,
    /// The O(N) path, `None` with a loop of elements or modal damping.
    tree: Option<Tree>,
    /// Dense modal damping matrix, when `[damping] modal_ratio` is set.
    c_modal: Option<Mat<f64>>,
    /// The complete modal basis, when modal damping is the only damping (the modal path).
    basis: Option<Basis>,
    /// Springs whose stiffness depends on the frequency or the running speed ([`SpringLaw`]): kept out of
    /// `edges` and the tree's sums, added per frequency.
    laws: Vec<LawEdge>,
}

/// A spring with a [`SpringLaw`], reduced to the reference frame.
#[derive(Clone, Debug)]
struct LawEdge {
    a: usize,
    b: usize,
    /// The DOF whose parent the other end is, on the tree path.
    child: Option<usize>,
    law: SpringLaw,
    /// Speed of its frame over the reference's.
    r: f64,
    /// Viscous damping, reference frame, N m s/rad.
    c: f64,
}

impl LawEdge {
    /// Its complex stiffness in the reference frame at w (rad/s) with the reference turning at `omega`.
    #[inline]
    fn z(&self, w: f64, omega: f64) -> c64 {
        let (k, ke) = self.law.at(w, self.r.abs() * omega);
        let r2 = self.r * self.r;
        c64::new(k * r2, ke * r2 + w * self.c)
    }
}

/// A complete J-normalised modal basis: shapes (one row per mode), w_k^2 and 2 zeta w_k.
#[derive(Clone, Debug)]
struct Basis {
    phi: Vec<Vec<f64>>,
    w2: Vec<f64>,
    g: Vec<f64>,
}

/// Largest system the modal path takes: its one-off check of the basis' orthonormality costs O(N^3).
const MODAL_PATH_DOFS: usize = 600;

impl Basis {
    /// True when Phi^T J Phi = I to 1e-9: the expansion is exact only on an orthonormal basis (inverse
    /// iteration on a cluster of close modes could leave it otherwise; the dense path then takes over).
    fn orthonormal(&self, j: &[f64]) -> bool {
        self.phi.iter().enumerate().all(|(a, pa)| {
            self.phi[a..].iter().enumerate().all(|(k, pb)| {
                let dot: f64 = pa.iter().zip(pb).zip(j).map(|((x, y), m)| x * y * m).sum();
                (dot - if k == 0 { 1.0 } else { 0.0 }).abs() < 1e-9
            })
        })
    }

    /// x = sum_k phi_k (phi_k . t) / (w_k^2 - w^2 + i g_k w), in place (`x` a work buffer of t's length).
    /// The projections run over the nonzero torques only: an engine loads a few throws of many DOFs.
    fn solve(&self, w: f64, t: &mut [c64], x: &mut [c64]) {
        x.iter_mut().for_each(|v| *v = c64::new(0.0, 0.0));
        let loaded: Vec<(usize, c64)> =
            t.iter().enumerate().filter(|(_, v)| v.re != 0.0 || v.im != 0.0).map(|(i, v)| (i, *v)).collect();
        for ((phi, &w2), &g) in self.phi.iter().zip(&self.w2).zip(&self.g) {
            let f: c64 = loaded.iter().map(|&(i, t)| t * phi[i]).sum();
            let q = f / c64::new(w2 - w * w, g * w);
            x.iter_mut().zip(phi).for_each(|(x, p)| *x += q * *p);
        }
        t.copy_from_slice(x);
    }
}

/// The tree path: the system's forest and the element sums on it.
#[derive(Clone, Debug)]
struct Tree {
    forest: Forest,
    /// Sum over the elements from each DOF to its parent (parallel elements add): k, k eta, c; zero at roots.
    to_parent: Vec<(f64, f64, f64)>,
    /// Diagonal sums over all elements at each DOF: k, k eta, c (absolute dampers included).
    diag: Vec<(f64, f64, f64)>,
    /// Inertia per DOF, kg m^2.
    j: Vec<f64>,
}

impl DynamicStiffness {
    /// Prepares the solver. `modal_ratio` > 0 adds modal damping on every elastic mode (dense path).
    ///
    /// # Errors
    /// [`Error::Analysis`] when the modes needed for modal damping cannot be computed.
    pub fn new(system: &System, modal_ratio: f64) -> Result<DynamicStiffness, Error> {
        let n = system.dofs();
        let laws: Vec<LawEdge> = system
            .springs
            .iter()
            .filter_map(|s| {
                let (a, b) = (s.dofs[0].unwrap_or(GROUND), s.dofs[1].unwrap_or(GROUND));
                let child = system.forest.child(a, b);
                let law = s.law.clone()?;
                let c = if law.holds_damping() { 0.0 } else { s.damping };
                Some(LawEdge { a, b, child, law, r: s.ratio, c })
            })
            .collect();
        let edges: Vec<Edge> = system
            .springs
            .iter()
            .filter(|s| s.law.is_none())
            .map(|s| Edge {
                a: s.dofs[0].unwrap_or(GROUND),
                b: s.dofs[1].unwrap_or(GROUND),
                k: s.stiffness,
                c: s.damping,
                eta: s.loss_factor,
            })
            .collect();
        let mut basis = None;
        let c_modal = if modal_ratio > 0.0 {
            let modes =
                crate::modal::modes(system, &crate::modal::ModalOptions { skip_damped: true, ..Default::default() })?;
            let undamped = edges.iter().all(|e| e.c == 0.0 && e.eta == 0.0)
                && system.damping.iter().all(|&c| c == 0.0)
                && laws.is_empty();
            if undamped && n <= MODAL_PATH_DOFS && system.inertia.iter().all(|&j| j > 0.0) && modes.modes.len() == n {
                basis =
                    Some(Basis {
                        phi: modes.modes.iter().map(|m| m.dof_shape.clone()).collect(),
                        w2: modes.modes.iter().map(|m| (2.0 * std::f64::consts::PI * m.frequency_hz).powi(2)).collect(),
                        g: modes
                            .modes
                            .iter()
                            .map(|m| {
                                if m.rigid_body {
                                    0.0
                                } else {
                                    4.0 * std::f64::consts::PI * modal_ratio * m.frequency_hz
                                }
                            })
                            .collect(),
                    })
                    .filter(|b| b.orthonormal(&system.inertia));
            }
            let mut c = Mat::<f64>::zeros(n, n);
            for m in modes.modes.iter().filter(|m| !m.rigid_body) {
                let w = 2.0 * std::f64::consts::PI * m.frequency_hz;
                let jphi: Vec<f64> = (0..n).map(|d| system.inertia[d] * m.dof_shape[d]).collect();
                let g = 2.0 * modal_ratio * w;
                for r in 0..n {
                    for s in 0..n {
                        c[(r, s)] += g * jphi[r] * jphi[s];
                    }
                }
            }
            Some(c)
        } else {
            None
        };
        let tree = if c_modal.is_none() { Tree::new(system, &edges) } else { None };
        Ok(DynamicStiffness {
            n,
            j: system.inertia.clone(),
            c_abs: system.damping.clone(),
            edges,
            tree,
            c_modal,
            basis,
            laws,
        })
    }

    /// Number of DOFs.
    pub fn len(&self) -> usize {
        self.n
    }

    /// True when there are no DOFs.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// True when solves take the modal path (modal damping alone, see the module documentation).
    pub fn is_modal(&self) -> bool {
        self.basis.is_some()
    }

    /// True when solves take the O(N) tree path.
    pub fn is_tree(&self) -> bool {
        self.tree.is_some()
    }

    /// Solves D(w) x = t in place (`t` in, x out), w in rad/s. `scratch` has length N.
    ///
    /// # Errors
    /// [`Error::Analysis`] when D(w) is singular (an undamped system driven exactly at a natural
    /// frequency, or a free system at w = 0).
    pub fn solve(&self, w: f64, t: &mut [c64], scratch: &mut [c64]) -> Result<(), Error> {
        self.solve_at(w, 0.0, t, scratch)
    }

    /// As [`DynamicStiffness::solve`] with the reference turning at `omega` (rad/s): what a speed-dependent
    /// spring ([`SpringLaw::Centrifugal`]) needs; [`DynamicStiffness::solve`] is at standstill.
    ///
    /// # Errors
    /// As [`DynamicStiffness::solve`].
    pub fn solve_at(&self, w: f64, omega: f64, t: &mut [c64], scratch: &mut [c64]) -> Result<(), Error> {
        if let Some(b) = &self.basis {
            b.solve(w, t, scratch);
            return finite_or_singular(t, w);
        }
        let Some(tree) = &self.tree else {
            self.solve_dense(w, omega, t)?;
            return finite_or_singular(t, w);
        };
        let rhs = t.to_vec();
        if self.solve_tree(tree, w, omega, t, scratch) && finite(t) {
            return Ok(());
        }
        // Elimination without pivoting meets a zero pivot where w is a natural frequency of a subtree
        // clamped at its parent (an anti-resonance): D itself is regular there, so pivot densely.
        t.copy_from_slice(&rhs);
        self.solve_dense(w, omega, t)?;
        finite_or_singular(t, w)
    }

    /// Solves D(w_k) x_k = t_k for several frequencies at once (`t[k]` in, x out; each of length N). On
    /// the tree path four frequencies are eliminated side by side (one [`Scalar`] of four lanes): their chains
    /// of dependent operations interleave, which hides their latency (the single solve is latency-bound).
    ///
    /// Many frequencies (at least [`PARALLEL_FREQUENCIES`]) are split into blocks of [`FREQUENCY_BLOCK`]
    /// solved in parallel on rayon's pool; the blocks are multiples of the four lanes, so every
    /// frequency is eliminated beside the same others and the result is the same for any number of threads.
    ///
    /// # Errors
    /// As [`DynamicStiffness::solve`]; of several failing frequencies, the first in `ws`.
    pub fn solve_many(&self, ws: &[f64], t: &mut [Vec<c64>]) -> Result<(), Error> {
        self.solve_many_at(ws, 0.0, t)
    }

    /// As [`DynamicStiffness::solve_many`] with the reference turning at `omega` (rad/s), as
    /// [`DynamicStiffness::solve_at`].
    ///
    /// # Errors
    /// As [`DynamicStiffness::solve`].
    pub fn solve_many_at(&self, ws: &[f64], omega: f64, t: &mut [Vec<c64>]) -> Result<(), Error> {
        self.solve_rows(ws, omega, t)
    }

    /// As [`DynamicStiffness::solve_many`] with the right-hand sides in one flat buffer, frequency after
    /// frequency: `t[k n..(k + 1) n]` is frequency k's (n = [`DynamicStiffness::dofs`]), in and out. One
    /// allocation for a sweep's results instead of one per frequency.
    ///
    /// ```
    /// # use holzer::{Model, System};
    /// # use holzer::forced::kernel::DynamicStiffness;
    /// # use faer::c64;
    /// let text = "[[inertia]]\nname = \"a\"\ninertia = 1.0\n[[inertia]]\nname = \"b\"\ninertia = 2.0\n\
    ///             [[shaft]]\nname = \"s\"\nbetween = [\"a\", \"b\"]\nstiffness = 1e4\n";
    /// let system = System::new(&Model::from_toml(text, "doc").unwrap(), None).unwrap();
    /// let ds = DynamicStiffness::new(&system, 0.0).unwrap();
    /// let ws = [10.0, 20.0, 30.0];
    /// let mut t = vec![c64::new(0.0, 0.0); ws.len() * ds.dofs()];
    /// t.chunks_exact_mut(ds.dofs()).for_each(|row| row[0] = c64::new(1.0, 0.0));
    /// ds.solve_many_flat(&ws, &mut t).unwrap();
    /// let mut one = vec![c64::new(1.0, 0.0), c64::new(0.0, 0.0)];
    /// ds.solve(20.0, &mut one, &mut vec![c64::new(0.0, 0.0); 2]).unwrap();
    /// assert!((t[2] - one[0]).norm() < 1e-15 * one[0].norm());
    /// ```
    ///
    /// # Errors
    /// As [`DynamicStiffness::solve`]; [`Error::Input`] when `t` does not hold `ws.len()` rows of n.
    pub fn solve_many_flat(&self, ws: &[f64], t: &mut [c64]) -> Result<(), Error> {
        self.solve_many_flat_at(ws, 0.0, t)
    }

    /// As [`DynamicStiffness::solve_many_flat`] with the reference turning at `omega` (rad/s), as
    /// [`DynamicStiffness::solve_at`].
    ///
    /// # Errors
    /// As [`DynamicStiffness::solve_many_flat`].
    pub fn solve_many_flat_at(&self, ws: &[f64], omega: f64, t: &mut [c64]) -> Result<(), Error> {
        if t.len() != ws.len() * self.n {
            return Err(Error::Input(format!(
                "solve_many_flat: {} values for {} frequencies of {} DOFs (expected {})",
                t.len(),
                ws.len(),
                self.n,
                ws.len() * self.n
            )));
        }
        if self.n == 0 {
            return Ok(());
        }
        let mut rows: Vec<&mut [c64]> = t.chunks_exact_mut(self.n).collect();
        self.solve_rows(ws, omega, &mut rows)
    }

    /// Number of DOFs (the length of a right-hand side).
    pub fn dofs(&self) -> usize {
        self.n
    }

    /// The solves of [`DynamicStiffness::solve_many_at`] on rows of any storage.
    fn solve_rows<R: AsMut<[c64]> + Send>(&self, ws: &[f64], omega: f64, t: &mut [R]) -> Result<(), Error> {
        if ws.len() < PARALLEL_FREQUENCIES || rayon::current_num_threads() == 1 {
            return self.solve_block(ws, omega, t);
        }
        let results: Vec<Result<(), Error>> = ws
            .par_chunks(FREQUENCY_BLOCK)
            .zip(t.par_chunks_mut(FREQUENCY_BLOCK))
            .map(|(wc, tc)| self.solve_block(wc, omega, tc))
            .collect();
        results.into_iter().collect()
    }

    /// [`DynamicStiffness::solve_many`] on one thread.
    fn solve_block<R: AsMut<[c64]>>(&self, ws: &[f64], omega: f64, t: &mut [R]) -> Result<(), Error> {
        let Some(tree) = self.tree.as_ref().filter(|_| self.laws.is_empty()) else {
            // No tree, or springs with a law (their terms differ per frequency): one frequency at a time.
            let mut scratch = vec![c64::new(0.0, 0.0); self.n];
            for (w, x) in ws.iter().zip(t.iter_mut()) {
                self.solve_at(*w, omega, x.as_mut(), &mut scratch)?;
            }
            return Ok(());
        };
        let mut d = vec![Lanes::ZERO; self.n];
        let mut x = vec![Lanes::ZERO; self.n];
        let mut factor = TreeFactor::default();
        for (wc, tc) in ws.chunks(LANES).zip(t.chunks_mut(LANES)) {
            let m = wc.len();
            // Unused lanes solve a harmless copy of lane 0's matrix.
            let mut w = [wc[0]; LANES];
            w[..m].copy_from_slice(wc);
            for i in 0..self.n {
                d[i] = Lanes::from_fn(|l| tree.diagonal(i, w[l]));
                x[i] = Lanes::from_fn(|l| if l < m { tc[l].as_mut()[i] } else { c64::new(0.0, 0.0) });
            }
            let off = |i: usize| Lanes::from_fn(|l| tree.off(i, w[l]));
            let mut stable = [true; LANES];
            let stability = |i, p: Lanes| {
                for l in 0..LANES {
                    stable[l] &= tree.stable(i, w[l], p.lane(l));
                }
                Some(p)
            };
            tree.forest.factor_into(&mut d, off, stability, &mut factor);
            factor.solve(&mut x);
            for l in 0..m {
                if stable[l] && x.iter().all(|v| v.re[l].is_finite() && v.im[l].is_finite()) {
                    for i in 0..self.n {
                        tc[l].as_mut()[i] = x[i].lane(l);
                    }
                } else {
                    // A zero pivot (anti-resonance of a subtree): pivot densely, as `solve` does.
                    self.solve_dense(w[l], omega, tc[l].as_mut())?;
                    finite_or_singular(tc[l].as_mut(), w[l])?;
                }
            }
        }
        Ok(())
    }

    fn element(&self, e: &Edge, w: f64) -> c64 {
        c64::new(e.k, e.k * e.eta + w * e.c)
    }

    fn diagonal(&self, w: f64, omega: f64, d: &mut [c64]) {
        for ((d, j), c) in d.iter_mut().zip(&self.j).zip(&self.c_abs) {
            *d = c64::new(-w * w * j, w * c);
        }
        let laws = self.laws.iter().map(|e| (e.a, e.b, e.z(w, omega)));
        for (a, b, z) in self.edges.iter().map(|e| (e.a, e.b, self.element(e, w))).chain(laws) {
            if a != GROUND {
                d[a] += z;
            }
            if b != GROUND {
                d[b] += z;
            }
        }
    }

    /// Tree elimination; false when a pivot fell below [`PIVOT_GUARD`] of its diagonal (the driving
    /// frequency is at, or within rounding of, an anti-resonance of a subtree), so the caller pivots densely.
    fn solve_tree(&self, tree: &Tree, w: f64, omega: f64, t: &mut [c64], d: &mut [c64]) -> bool {
        for (i, d) in d.iter_mut().enumerate() {
            *d = tree.diagonal(i, w);
        }
        if !self.laws.is_empty() {
            return self.solve_tree_with_laws(tree, w, omega, t, d);
        }
        let off = |i: usize| tree.off(i, w);
        if !tree.forest.eliminate(d, off, |i, p| tree.stable(i, w, p).then_some(p)) {
            return false;
        }
        tree.forest.solve(d, off, t);
        true
    }

    /// The tree elimination with the springs of a law added at w and `omega` (`d` holds the rest).
    fn solve_tree_with_laws(&self, tree: &Tree, w: f64, omega: f64, t: &mut [c64], d: &mut [c64]) -> bool {
        let mut extra = vec![c64::new(0.0, 0.0); self.n];
        for e in &self.laws {
            let z = e.z(w, omega);
            for x in [e.a, e.b].into_iter().filter(|&x| x != GROUND) {
                d[x] += z;
            }
            if let Some(child) = e.child {
                extra[child] -= z;
            }
        }
        let off = |i: usize| tree.off(i, w) + extra[i];
        if !tree.forest.eliminate(d, off, |i, p| tree.stable(i, w, p).then_some(p)) {
            return false;
        }
        tree.forest.solve(d, off, t);
        true
    }

    fn solve_dense(&self, w: f64, omega: f64, t: &mut [c64]) -> Result<(), Error> {
        let n = self.n;
        let mut a = Mat::<c64>::zeros(n, n);
        let mut d = vec![c64::new(0.0, 0.0); n];
        self.diagonal(w, omega, &mut d);
        for i in 0..n {
            a[(i, i)] = d[i];
        }
        let laws = self.laws.iter().map(|e| (e.a, e.b, e.z(w, omega)));
        for (ea, eb, z) in self.edges.iter().map(|e| (e.a, e.b, self.element(e, w))).chain(laws) {
            if ea != GROUND && eb != GROUND {
                a[(ea, eb)] -= z;
                a[(eb, ea)] -= z;
            }
        }
        if let Some(cm) = &self.c_modal {
            for r in 0..n {
                for s in 0..n {
                    a[(r, s)] += c64::new(0.0, w * cm[(r, s)]);
                }
            }
        }
        let rhs = Mat::from_fn(n, 1, |i, _| t[i]);
        let x = a.partial_piv_lu().solve(&rhs);
        for i in 0..n {
            t[i] = x[(i, 0)];
        }
        Ok(())
    }
}

fn finite(x: &[c64]) -> bool {
    x.iter().all(|v| v.re.is_finite() && v.im.is_finite())
}

fn finite_or_singular(x: &[c64], w: f64) -> Result<(), Error> {
    if finite(x) {
        Ok(())
    } else {
        Err(Error::Analysis(format!(
            "the dynamic stiffness is singular at {:.6} Hz: an undamped mode is excited exactly at resonance (add damping)",
            w / (2.0 * std::f64::consts::PI)
        )))
    }
}

impl Tree {
    /// The element sums on the system's forest; `None` when the elements form a loop.
    fn new(system: &System, edges: &[Edge]) -> Option<Tree> {
        let forest = &system.forest;
        if !forest.is_tree() {
            return None;
        }
        let n = system.dofs();
        let mut to_parent = vec![(0.0, 0.0, 0.0); n];
        let mut diag: Vec<(f64, f64, f64)> = (0..n).map(|i| (0.0, 0.0, system.damping[i])).collect();
        for e in edges {
            let add = |sum: &mut (f64, f64, f64)| {
                sum.0 += e.k;
                sum.1 += e.k * e.eta;
                sum.2 += e.c;
            };
            for x in [e.a, e.b].into_iter().filter(|&x| x != GROUND) {
                add(&mut diag[x]);
            }
            // Parallel elements between the same pair add on the child.
            if let Some(child) = forest.child(e.a, e.b) {
                add(&mut to_parent[child]);
            }
        }
        Some(Tree { forest: forest.clone(), to_parent, diag, j: system.inertia.clone() })
    }

    /// D(w)[i, i].
    #[inline(always)]
    fn diagonal(&self, i: usize, w: f64) -> c64 {
        let (k, ke, c) = self.diag[i];
        c64::new(k - w * w * self.j[i], ke + w * c)
    }

    /// D(w)[i, parent(i)], zero at roots.
    #[inline(always)]
    fn off(&self, i: usize, w: f64) -> c64 {
        let (k, ke, c) = self.to_parent[i];
        c64::new(-k, -(ke + w * c))
    }

    /// Whether pivot `p` of DOF i keeps its digits: at least [`PIVOT_GUARD`] of the diagonal's scale.
    #[inline(always)]
    fn stable(&self, i: usize, w: f64, p: c64) -> bool {
        let (k, ke, c) = self.diag[i];
        let scale = k.abs() + w * w * self.j[i] + (ke + w * c).abs();
        p.norm_sqr() >= (PIVOT_GUARD * scale).powi(2)
    }
}

/// Frequencies from which [`DynamicStiffness::solve_many`] runs in parallel.
pub const PARALLEL_FREQUENCIES: usize = 256;

/// Frequencies per parallel task of [`DynamicStiffness::solve_many`] (a multiple of the lanes).
pub const FREQUENCY_BLOCK: usize = 64;

/// Dense complex solve used by tests as an independent method.
#[doc(hidden)]
pub fn dense_reference(system: &System, w: f64, t: &[c64]) -> Vec<c64> {
    let ds = DynamicStiffness { tree: None, ..DynamicStiffness::new(system, 0.0).expect("no modal damping") };
    let mut x = t.to_vec();
    ds.solve_dense(w, 0.0, &mut x).expect("dense solve");
    x
}
