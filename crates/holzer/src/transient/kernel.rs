//! The effective stiffness of a Newmark step, K_eff = K + a1 C + a0 J, factored once per step size.
//!
//! On a forest of elements (no loop, dampers included) the elimination from the leaves to the roots creates
//! no fill-in: factorisation and each solve cost O(N) (the real counterpart of [`crate::tree`], with the
//! damping of the elements on the off-diagonals). With a loop the matrix is inverted densely once (faer's
//! Cholesky), and each solve is a dense O(N^2) product.
//!
//! Constrained DOFs (speed sources) are eliminated exactly: their row and column become the identity, so
//! the solution keeps the prescribed increment there, and the couplings of their elements to free DOFs are
//! moved to the right-hand side before the solve.

use faer::linalg::solvers::DenseSolveCore;
use faer::{Mat, Side};

use crate::error::Error;

/// The ground end of an element.
pub(crate) const GROUND: usize = usize::MAX;

/// A spring-damper between two DOFs (or a DOF and [`GROUND`]), in the reference frame.
#[derive(Clone, Debug)]
pub(crate) struct Element {
    /// DOF at the first end, or [`GROUND`].
    pub a: usize,
    /// DOF at the second end, or [`GROUND`].
    pub b: usize,
    /// Reduced stiffness, N m/rad.
    pub k: f64,
    /// Reduced viscous damping (including any equivalent viscous damping of a loss factor), N m s/rad.
    pub c: f64,
}

/// The matrices J, C, K of the reduced system and the shape of their sparsity.
#[derive(Clone, Debug)]
pub(crate) struct Structure {
    /// Inertia per DOF, kg m^2.
    pub inertia: Vec<f64>,
    /// Absolute damping per DOF, N m s/rad.
    pub damping: Vec<f64>,
    /// Elements.
    pub elements: Vec<Element>,
    /// Elements between two DOFs: (a, b, k, c).
    inner: Vec<(usize, usize, f64, f64)>,
    /// Elements from a DOF to the ground: (dof, k, c).
    grounded: Vec<(usize, f64, f64)>,
    /// A spanning forest of the elements between DOFs (and the links) when they have no loop.
    forest: Option<Forest>,
}

#[derive(Clone, Debug)]
struct Forest {
    /// DOFs, children before parents.
    order: Vec<usize>,
    /// Parent of each DOF, [`GROUND`] for roots.
    parent: Vec<usize>,
}

impl Structure {
    #[cfg(test)]
    pub fn new(inertia: Vec<f64>, damping: Vec<f64>, elements: Vec<Element>) -> Structure {
        Structure::with_links(inertia, damping, elements, &[])
    }

    /// As [`Structure::new`], with the edges `links` (DOF pairs, [`GROUND`] allowed) of elements whose
    /// stiffness changes from step to step (nonlinear couplings): they shape the elimination order, and
    /// [`Structure::factor_with`] adds their current tangents.
    pub fn with_links(
        inertia: Vec<f64>,
        damping: Vec<f64>,
        elements: Vec<Element>,
        links: &[(usize, usize)],
    ) -> Structure {
        let mut edges = elements.clone();
        edges.extend(links.iter().map(|&(a, b)| Element { a, b, k: 1.0, c: 0.0 }));
        let forest = forest(inertia.len(), &edges);
        let mut inner = Vec::new();
        let mut grounded = Vec::new();
        for e in &elements {
            match (e.a, e.b) {
                (GROUND, GROUND) => {}
                (GROUND, d) | (d, GROUND) => grounded.push((d, e.k, e.c)),
                (a, b) => inner.push((a, b, e.k, e.c)),
            }
        }
        Structure { inertia, damping, elements, inner, grounded, forest }
    }

    /// Adds the element torques to `out`: for each element, m = kw k (phi_a - phi_b) + cw c (v_a - v_b) is
    /// added at a and subtracted at b, with DOF angles `base + u` (the ground at 0) and speeds `v`. With
    /// kw = cw = 1 this is (K phi + C v) of the elements.
    pub fn add_element_torques(&self, kw: f64, cw: f64, base: f64, u: &[f64], v: &[f64], out: &mut [f64]) {
        for &(a, b, k, c) in &self.inner {
            let m = kw * k * (u[a] - u[b]) + cw * c * (v[a] - v[b]);
            out[a] += m;
            out[b] -= m;
        }
        for &(d, k, c) in &self.grounded {
            // Element ends in either order give the same torque on the DOF: the ground is at -base in u.
            out[d] += kw * k * (u[d] + base) + cw * c * v[d];
        }
    }

    /// Number of DOFs.
    pub fn len(&self) -> usize {
        self.inertia.len()
    }

    /// True when the O(N) path applies.
    pub fn is_tree(&self) -> bool {
        self.forest.is_some()
    }

    /// Factors K + a1 C + a0 J with the DOFs marked in `fixed` eliminated (identity rows).
    ///
    /// # Errors
    /// [`Error::Analysis`] when the matrix is not positive definite on the free DOFs (a free part with no
    /// inertia, damping or spring: cannot happen for an assembled [`crate::System`] with a0 > 0).
    pub fn factor(&self, a0: f64, a1: f64, fixed: &[bool]) -> Result<Factor, Error> {
        self.factor_with(a0, a1, fixed, &[])
    }

    /// As [`Structure::factor`], plus the stiffnesses `extra` (a, b, w) between DOFs (or a DOF and the
    /// ground): the tangents of the links, which must be among the links given to
    /// [`Structure::with_links`] when they join two DOFs.
    pub fn factor_with(
        &self,
        a0: f64,
        a1: f64,
        fixed: &[bool],
        extra: &[(usize, usize, f64)],
    ) -> Result<Factor, Error> {
        let n = self.len();
        let mut diag: Vec<f64> = (0..n).map(|i| a0 * self.inertia[i] + a1 * self.damping[i]).collect();
        let mut couplings = Vec::new();
        let all = self.elements.iter().map(|e| (e.a, e.b, e.k + a1 * e.c)).chain(extra.iter().copied());
        for (ea, eb, w) in all.clone() {
            let e = Element { a: ea, b: eb, k: w, c: 0.0 };
            for x in [e.a, e.b] {
                if x != GROUND {
                    diag[x] += w;
                }
            }
            if e.a != GROUND && e.b != GROUND && w != 0.0 {
                match (fixed[e.a], fixed[e.b]) {
                    (false, true) => couplings.push((e.a, e.b, w)),
                    (true, false) => couplings.push((e.b, e.a, w)),
                    _ => {}
                }
            }
        }
        for (d, f) in diag.iter_mut().zip(fixed) {
            if *f {
                *d = 1.0;
            }
        }
        let singular = || {
            Error::Analysis(
                "the effective stiffness of the time step is singular: a free part of the system has no inertia, \
                 damping or spring"
                    .to_string(),
            )
        };
        let kind = match &self.forest {
            Some(f) => {
                // Off-diagonal to the parent: minus the sum of the (k + a1 c) of the elements between them.
                let mut off = vec![0.0; n];
                for (a, b, w) in all.clone() {
                    if a == GROUND || b == GROUND {
                        continue;
                    }
                    let child = if f.parent[a] == b { a } else { b };
                    off[child] -= w;
                }
                for i in 0..n {
                    if fixed[i] || (f.parent[i] != GROUND && fixed[f.parent[i]]) {
                        off[i] = 0.0;
                    }
                }
                for &i in &f.order {
                    let p = diag[i];
                    if !(p > 0.0 && p.is_finite()) {
                        return Err(singular());
                    }
                    let inv = 1.0 / p;
                    diag[i] = inv;
                    let up = f.parent[i];
                    if up != GROUND {
                        diag[up] -= off[i] * off[i] * inv;
                    }
                }
                let sweep = f
                    .order
                    .iter()
                    .map(|&i| Pivot { dof: i, parent: f.parent[i], l: off[i] * diag[i], inv: diag[i] })
                    .collect();
                Kind::Tree { sweep }
            }
            None => {
                let mut a = Mat::<f64>::zeros(n, n);
                for i in 0..n {
                    a[(i, i)] = diag[i];
                }
                for (ea, eb, w) in all {
                    if ea == GROUND || eb == GROUND || fixed[ea] || fixed[eb] {
                        continue;
                    }
                    a[(ea, eb)] -= w;
                    a[(eb, ea)] -= w;
                }
                let llt = a.llt(Side::Lower).map_err(|_| singular())?;
                let inverse = llt.inverse();
                if (0..n).any(|i| !inverse[(i, i)].is_finite()) {
                    return Err(singular());
                }
                Kind::Dense { inverse, scratch: std::cell::RefCell::new(vec![0.0; n]) }
            }
        };
        Ok(Factor { couplings, kind })
    }
}

/// One DOF of the tree elimination.
#[derive(Clone, Copy, Debug)]
struct Pivot {
    dof: usize,
    /// Parent DOF, [`GROUND`] for a root.
    parent: usize,
    /// Off-diagonal to the parent divided by the pivot.
    l: f64,
    /// 1 / pivot.
    inv: f64,
}

/// A factored effective stiffness.
#[derive(Debug)]
pub(crate) struct Factor {
    /// (free DOF, fixed DOF, k + a1 c): the fixed DOF's increment times this is added to the free row.
    couplings: Vec<(usize, usize, f64)>,
    kind: Kind,
}

#[derive(Debug)]
enum Kind {
    /// The pivots in elimination order (children before parents).
    Tree {
        sweep: Vec<Pivot>,
    },
    Dense {
        inverse: Mat<f64>,
        scratch: std::cell::RefCell<Vec<f64>>,
    },
}

impl Factor {
    /// Solves K_eff x = b in place. On entry `b` holds the right-hand side on free DOFs and the prescribed
    /// values on fixed ones (which it keeps). O(N) on trees.
    pub fn solve(&self, b: &mut [f64]) {
        for &(i, d, w) in &self.couplings {
            b[i] += w * b[d];
        }
        match &self.kind {
            Kind::Tree { sweep } => {
                // L D L^T: forward to the roots, then back to the leaves; one multiply-subtract per DOF on
                // the dependent chain of each sweep.
                for p in sweep {
                    if p.parent != GROUND {
                        b[p.parent] -= p.l * b[p.dof];
                    }
                }
                for p in sweep.iter().rev() {
                    let x = if p.parent != GROUND { b[p.parent] } else { 0.0 };
                    b[p.dof] = b[p.dof] * p.inv - p.l * x;
                }
            }
            Kind::Dense { inverse, scratch } => {
                let mut y = scratch.borrow_mut();
                let n = b.len();
                // The inverse is symmetric: row i is column i (contiguous).
                for i in 0..n {
                    let col = inverse.col(i);
                    let mut s = 0.0;
                    for j in 0..n {
                        s += col[j] * b[j];
                    }
                    y[i] = s;
                }
                b.copy_from_slice(&y);
            }
        }
    }
}

/// A spanning forest of the elements between DOFs (zero-stiffness dampers included); `None` with a loop.
fn forest(n: usize, elements: &[Element]) -> Option<Forest> {
    let mut adj: Vec<Vec<usize>> = vec![Vec::new(); n];
    for e in elements {
        if e.a != GROUND && e.b != GROUND && (e.k != 0.0 || e.c != 0.0) && !adj[e.a].contains(&e.b) {
            adj[e.a].push(e.b);
            adj[e.b].push(e.a);
        }
    }
    let pairs: usize = adj.iter().map(Vec::len).sum::<usize>() / 2;
    // Components, then a centre of each (the middle of a longest path) as its root: the elimination runs up
    // all branches side by side, so a chain's sweeps are half as long a chain of dependent operations.
    let mut component = vec![usize::MAX; n];
    let mut roots = Vec::new();
    let mut dist = vec![usize::MAX; n];
    let mut from = vec![GROUND; n];
    let mut queue = Vec::with_capacity(n);
    // Breadth-first search from `s` within its component: returns the last (farthest) DOF reached.
    let bfs = |s: usize, dist: &mut Vec<usize>, from: &mut Vec<usize>, queue: &mut Vec<usize>| {
        queue.clear();
        queue.push(s);
        dist[s] = 0;
        from[s] = GROUND;
        let mut head = 0;
        while head < queue.len() {
            let x = queue[head];
            head += 1;
            for &y in &adj[x] {
                if dist[y] == usize::MAX {
                    dist[y] = dist[x] + 1;
                    from[y] = x;
                    queue.push(y);
                }
            }
        }
        let last = *queue.last().unwrap_or(&s);
        for &x in queue.iter() {
            dist[x] = usize::MAX;
        }
        last
    };
    for s in 0..n {
        if component[s] != usize::MAX {
            continue;
        }
        let far = bfs(s, &mut dist, &mut from, &mut queue);
        for &x in queue.iter() {
            component[x] = roots.len();
        }
        let other = bfs(far, &mut dist, &mut from, &mut queue);
        // Walk half-way back along the path other -> far.
        let mut length = 0;
        let mut x = other;
        while from[x] != GROUND {
            x = from[x];
            length += 1;
        }
        let mut centre = other;
        for _ in 0..length / 2 {
            centre = from[centre];
        }
        roots.push(centre);
    }
    if pairs != n - roots.len() {
        return None;
    }
    let mut parent = vec![GROUND; n];
    let mut seen = vec![false; n];
    let mut order = Vec::with_capacity(n);
    for &root in &roots {
        seen[root] = true;
        let mut head = order.len();
        order.push(root);
        while head < order.len() {
            let x = order[head];
            head += 1;
            for &y in &adj[x] {
                if !seen[y] {
                    seen[y] = true;
                    parent[y] = x;
                    order.push(y);
                }
            }
        }
    }
    order.reverse();
    Some(Forest { order, parent })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dense_apply(s: &Structure, a0: f64, a1: f64, x: &[f64]) -> Vec<f64> {
        let mut y: Vec<f64> = (0..s.len()).map(|i| (a0 * s.inertia[i] + a1 * s.damping[i]) * x[i]).collect();
        for e in &s.elements {
            let w = e.k + a1 * e.c;
            let xa = if e.a == GROUND { 0.0 } else { x[e.a] };
            let xb = if e.b == GROUND { 0.0 } else { x[e.b] };
            if e.a != GROUND {
                y[e.a] += w * (xa - xb);
            }
            if e.b != GROUND {
                y[e.b] += w * (xb - xa);
            }
        }
        y
    }

    fn check(s: &Structure, fixed: &[bool]) {
        let (a0, a1) = (3.0e4, 2.0e2);
        let f = s.factor(a0, a1, fixed).unwrap();
        let n = s.len();
        // A solution x with prescribed values on fixed DOFs: K_eff x = b on free rows.
        let x: Vec<f64> = (0..n).map(|i| 0.3 + (i as f64 * 1.7).sin()).collect();
        let kx = dense_apply(s, a0, a1, &x);
        let mut b: Vec<f64> = (0..n).map(|i| if fixed[i] { x[i] } else { kx[i] }).collect();
        // The free rows are the full equations (the fixed DOFs' couplings included): the solve moves them.
        f.solve(&mut b);
        for i in 0..n {
            assert!((b[i] - x[i]).abs() < 1e-10, "dof {i}: {} vs {}", b[i], x[i]);
        }
    }

    fn el(a: usize, b: usize, k: f64, c: f64) -> Element {
        Element { a, b, k, c }
    }

    #[test]
    fn tree_and_dense_solve_with_constraints() {
        // A branched tree with a ground spring, a pure damper and a massless DOF.
        let inertia = vec![1.0, 0.5, 0.0, 0.2, 0.3];
        let damping = vec![0.1, 0.0, 0.0, 0.0, 0.2];
        let elements = vec![
            el(0, 1, 1e3, 1.0),
            el(1, 2, 2e3, 0.0),
            el(2, 3, 5e2, 0.5),
            el(1, 4, 0.0, 3.0),
            el(4, GROUND, 1e2, 0.0),
        ];
        let s = Structure::new(inertia.clone(), damping.clone(), elements.clone());
        assert!(s.is_tree());
        check(&s, &[false; 5]);
        check(&s, &[false, true, false, false, false]);
        check(&s, &[true, false, false, true, false]);
        // Close a loop: dense path.
        let mut looped = elements;
        looped.push(el(3, 0, 7e2, 0.2));
        let s = Structure::new(inertia, damping, looped);
        assert!(!s.is_tree());
        check(&s, &[false; 5]);
        check(&s, &[false, true, false, false, false]);
    }
}
