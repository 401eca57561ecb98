//! The dynamic stiffness D(w) = K (1 + i eta) + i w C - w^2 J and its solution D X = T, exactly.
//!
//! - Trees of elements (every chain and branched driveline): complex Gaussian elimination from the leaves,
//!   no fill-in, O(N) per frequency, no allocation per solve.
//! - Loops of elements, or modal damping (whose matrix is dense): faer's dense LU, O(N^3) per frequency.
//!   Modal damping adds C_modal = (J Phi) diag(2 zeta w_k) (J Phi)^T, with Phi the J-normalised elastic
//!   modes, to the element dampers, so that every mode gets the modal damping ratio zeta on top of what
//!   the elements give: C = C_modal + C_elements, solved in physical coordinates without approximation.

use faer::linalg::solvers::Solve;
use faer::{c64, Mat};

use crate::error::Error;
use crate::system::System;

/// One element between two DOFs (or a DOF and the ground), reduced to the reference frame.
#[derive(Clone, Copy, Debug)]
struct Edge {
    a: usize,
    b: usize,
    k: f64,
    c: f64,
    eta: f64,
}

const GROUND: usize = usize::MAX;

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
    /// Tree path: elimination order (children first), parent, and the merged edge to the parent.
    tree: Option<Tree>,
    /// Dense modal damping matrix, when `[damping] modal_ratio` is set.
    c_modal: Option<Mat<f64>>,
}

#[derive(Clone, Debug)]
struct Tree {
    order: Vec<usize>,
    parent: Vec<usize>,
    /// Sum over the elements from each DOF to its parent (parallel elements add): k, k eta, c.
    to_parent: Vec<(f64, f64, f64)>,
    /// Diagonal sums over all elements at each DOF: k, k eta, c (absolute dampers included).
    diag: Vec<(f64, f64, f64)>,
}

impl DynamicStiffness {
    /// Prepares the solver. `modal_ratio` > 0 adds modal damping on every elastic mode (dense path).
    ///
    /// # Errors
    /// [`Error::Analysis`] when the modes needed for modal damping cannot be computed.
    pub fn new(system: &System, modal_ratio: f64) -> Result<DynamicStiffness, Error> {
        let n = system.dofs();
        let edges: Vec<Edge> = system
            .springs
            .iter()
            .map(|s| Edge {
                a: s.dofs[0].unwrap_or(GROUND),
                b: s.dofs[1].unwrap_or(GROUND),
                k: s.stiffness,
                c: s.damping,
                eta: s.loss_factor,
            })
            .collect();
        let c_modal = if modal_ratio > 0.0 {
            let modes =
                crate::modal::modes(system, &crate::modal::ModalOptions { skip_damped: true, ..Default::default() })?;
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
        let mut tree = if c_modal.is_none() { build_tree(n, &edges) } else { None };
        if let Some(t) = &mut tree {
            t.diag = (0..n).map(|i| (0.0, 0.0, system.damping[i])).collect();
            for e in &edges {
                for end in [e.a, e.b] {
                    if end != GROUND {
                        let d = &mut t.diag[end];
                        d.0 += e.k;
                        d.1 += e.k * e.eta;
                        d.2 += e.c;
                    }
                }
            }
        }
        Ok(DynamicStiffness { n, j: system.inertia.clone(), c_abs: system.damping.clone(), edges, tree, c_modal })
    }

    /// Number of DOFs.
    pub fn len(&self) -> usize {
        self.n
    }

    /// True when there are no DOFs.
    pub fn is_empty(&self) -> bool {
        self.n == 0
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
        let Some(tree) = &self.tree else {
            self.solve_dense(w, t)?;
            return finite_or_singular(t, w);
        };
        let rhs = t.to_vec();
        if self.solve_tree(tree, w, t, scratch)? && finite(t) {
            return Ok(());
        }
        // Elimination without pivoting meets a zero pivot where w is a natural frequency of a subtree
        // clamped at its parent (an anti-resonance): D itself is regular there, so pivot densely.
        t.copy_from_slice(&rhs);
        self.solve_dense(w, t)?;
        finite_or_singular(t, w)
    }

    /// Solves D(w_k) x_k = t_k for several frequencies at once (`t[k]` in, x out; each of length N). On
    /// the tree path four frequencies are eliminated side by side: the chains of dependent divisions
    /// interleave, which hides their latency (the single solve is latency-bound).
    ///
    /// # Errors
    /// As [`DynamicStiffness::solve`].
    pub fn solve_many(&self, ws: &[f64], t: &mut [Vec<c64>]) -> Result<(), Error> {
        const LANES: usize = 4;
        let Some(tree) = &self.tree else {
            let mut scratch = vec![c64::new(0.0, 0.0); self.n];
            for (w, x) in ws.iter().zip(t.iter_mut()) {
                self.solve(*w, x, &mut scratch)?;
            }
            return Ok(());
        };
        let zero = c64::new(0.0, 0.0);
        let mut d = vec![[zero; LANES]; self.n];
        let mut x = vec![[zero; LANES]; self.n];
        for (wc, tc) in ws.chunks(LANES).zip(t.chunks_mut(LANES)) {
            let m = wc.len();
            let mut w = [0.0; LANES];
            w[..m].copy_from_slice(wc);
            for (i, &(k, ke, c)) in tree.diag.iter().enumerate() {
                for l in 0..LANES {
                    d[i][l] = c64::new(k - w[l] * w[l] * self.j[i], ke + w[l] * c);
                    x[i][l] = if l < m { tc[l][i] } else { zero };
                }
                // Unused lanes solve a harmless copy of lane 0.
                for l in m..LANES {
                    d[i][l] = d[i][0];
                }
            }
            let mut stable = [true; LANES];
            for &i in &tree.order {
                let (dk, dke, dc) = tree.diag[i];
                for l in 0..LANES {
                    let scale = dk.abs() + w[l] * w[l] * self.j[i] + (dke + w[l] * dc).abs();
                    stable[l] &= d[i][l].norm_sqr() >= (PIVOT_GUARD * scale).powi(2);
                }
                let up = tree.parent[i];
                if up == GROUND {
                    continue;
                }
                let (k, ke, c) = tree.to_parent[i];
                for l in 0..LANES {
                    let off = c64::new(-k, -(ke + w[l] * c));
                    let f = off / d[i][l];
                    d[up][l] -= f * off;
                    let xi = x[i][l];
                    x[up][l] -= f * xi;
                }
            }
            for &i in tree.order.iter().rev() {
                let up = tree.parent[i];
                for l in 0..LANES {
                    let coupling = if up == GROUND {
                        zero
                    } else {
                        let (k, ke, c) = tree.to_parent[i];
                        c64::new(-k, -(ke + w[l] * c)) * x[up][l]
                    };
                    x[i][l] = (x[i][l] - coupling) / d[i][l];
                }
            }
            for l in 0..m {
                if stable[l] && (0..self.n).all(|i| x[i][l].re.is_finite() && x[i][l].im.is_finite()) {
                    for i in 0..self.n {
                        tc[l][i] = x[i][l];
                    }
                } else {
                    // A zero pivot (anti-resonance of a subtree): pivot densely, as `solve` does.
                    self.solve_dense(w[l], &mut tc[l])?;
                    finite_or_singular(&tc[l], w[l])?;
                }
            }
        }
        Ok(())
    }

    fn element(&self, e: &Edge, w: f64) -> c64 {
        c64::new(e.k, e.k * e.eta + w * e.c)
    }

    fn diagonal(&self, w: f64, d: &mut [c64]) {
        for ((d, j), c) in d.iter_mut().zip(&self.j).zip(&self.c_abs) {
            *d = c64::new(-w * w * j, w * c);
        }
        for e in &self.edges {
            let z = self.element(e, w);
            if e.a != GROUND {
                d[e.a] += z;
            }
            if e.b != GROUND {
                d[e.b] += z;
            }
        }
    }

    /// Tree elimination; `Ok(false)` when a pivot fell below [`PIVOT_GUARD`] of its diagonal (the driving
    /// frequency is at, or within rounding of, an anti-resonance of a subtree), so the caller pivots densely.
    fn solve_tree(&self, tree: &Tree, w: f64, t: &mut [c64], d: &mut [c64]) -> Result<bool, Error> {
        let w2 = w * w;
        for (i, &(k, ke, c)) in tree.diag.iter().enumerate() {
            d[i] = c64::new(k - w2 * self.j[i], ke + w * c);
        }
        let scale = |i: usize| {
            let (k, ke, c) = tree.diag[i];
            k.abs() + w2 * self.j[i] + (ke + w * c).abs()
        };
        // Forward elimination: fold each DOF into its parent.
        for &i in &tree.order {
            if d[i].norm_sqr() < (PIVOT_GUARD * scale(i)).powi(2) {
                return Ok(false);
            }
            let up = tree.parent[i];
            if up == GROUND {
                continue;
            }
            let (k, ke, c) = tree.to_parent[i];
            let off = c64::new(-k, -(ke + w * c));
            let l = off / d[i];
            d[up] -= l * off;
            let ti = t[i];
            t[up] -= l * ti;
        }
        // Back substitution from the roots.
        for &i in tree.order.iter().rev() {
            let up = tree.parent[i];
            let coupling = if up == GROUND {
                c64::new(0.0, 0.0)
            } else {
                let (k, ke, c) = tree.to_parent[i];
                c64::new(-k, -(ke + w * c)) * t[up]
            };
            t[i] = (t[i] - coupling) / d[i];
        }
        Ok(true)
    }

    fn solve_dense(&self, w: f64, t: &mut [c64]) -> Result<(), Error> {
        let n = self.n;
        let mut a = Mat::<c64>::zeros(n, n);
        let mut d = vec![c64::new(0.0, 0.0); n];
        self.diagonal(w, &mut d);
        for i in 0..n {
            a[(i, i)] = d[i];
        }
        for e in &self.edges {
            if e.a != GROUND && e.b != GROUND {
                let z = self.element(e, w);
                a[(e.a, e.b)] -= z;
                a[(e.b, e.a)] -= z;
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

/// A spanning forest of all elements; `None` when they form a loop.
fn build_tree(n: usize, edges: &[Edge]) -> Option<Tree> {
    let mut adj: Vec<Vec<(usize, usize)>> = vec![Vec::new(); n];
    for (k, e) in edges.iter().enumerate() {
        if e.a != GROUND && e.b != GROUND {
            adj[e.a].push((e.b, k));
            adj[e.b].push((e.a, k));
        }
    }
    let mut parent = vec![GROUND; n];
    let mut to_parent = vec![(0.0, 0.0, 0.0); n];
    let mut seen = vec![false; n];
    let mut bfs = Vec::with_capacity(n);
    let mut tree_edges = 0;
    let mut pairs = std::collections::HashSet::new();
    for e in edges.iter().filter(|e| e.a != GROUND && e.b != GROUND) {
        pairs.insert((e.a.min(e.b), e.a.max(e.b)));
    }
    for root in 0..n {
        if seen[root] {
            continue;
        }
        seen[root] = true;
        let start = bfs.len();
        bfs.push(root);
        let mut head = start;
        while head < bfs.len() {
            let u = bfs[head];
            head += 1;
            for &(v, k) in &adj[u] {
                if !seen[v] {
                    seen[v] = true;
                    parent[v] = u;
                    tree_edges += 1;
                    bfs.push(v);
                }
                if parent[v] == u {
                    let e = &edges[k];
                    let p: &mut (f64, f64, f64) = &mut to_parent[v];
                    p.0 += e.k;
                    p.1 += e.k * e.eta;
                    p.2 += e.c;
                }
            }
        }
    }
    if tree_edges != pairs.len() {
        return None;
    }
    // Parallel elements between the same pair are summed on the child (only u -> v with parent[v] == u is
    // recorded, so nothing is counted twice).
    bfs.reverse();
    Some(Tree { order: bfs, parent, to_parent, diag: Vec::new() })
}

/// Dense complex solve used by tests as an independent method.
#[doc(hidden)]
pub fn dense_reference(system: &System, w: f64, t: &[c64]) -> Vec<c64> {
    let ds = DynamicStiffness { tree: None, ..DynamicStiffness::new(system, 0.0).expect("no modal damping") };
    let mut x = t.to_vec();
    ds.solve_dense(w, &mut x).expect("dense solve");
    x
}
