//! The effective stiffness of a Newmark step, K_eff = K + a1 C + a0 J, factored once per step size.
//!
//! On a forest of elements (no loop, dampers included: the system's [`Forest`]) the elimination from the
//! leaves to the roots creates no fill-in: factorisation and each solve cost O(N) ([`Forest::factor`], with
//! the damping of the elements on the off-diagonals). With a loop the matrix is inverted densely once
//! (faer's Cholesky), and each solve is a dense O(N^2) product.
//!
//! Constrained DOFs (speed sources) are eliminated exactly: their row and column become the identity, so
//! the solution keeps the prescribed increment there, and the couplings of their elements to free DOFs are
//! moved to the right-hand side before the solve.

use faer::linalg::solvers::DenseSolveCore;
use faer::{Mat, Side};
use std::cell::RefCell;

use crate::error::Error;
use crate::tree::{Forest, TreeFactor, GROUND};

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
    /// The forest of the elements and the links; the O(N) path when it is a tree.
    forest: Forest,
}

impl Structure {
    #[cfg(test)]
    pub fn new(inertia: Vec<f64>, damping: Vec<f64>, elements: Vec<Element>) -> Structure {
        let edges = elements.iter().filter(|e| e.k != 0.0 || e.c != 0.0).map(|e| (e.a, e.b));
        let forest = Forest::new(inertia.len(), edges);
        Structure::on_forest(inertia, damping, elements, forest)
    }

    /// The structure of `elements` on `forest`, which must hold every element with a stiffness or a
    /// damping and the links (DOF pairs, [`GROUND`] allowed) of the elements whose stiffness changes from
    /// step to step (nonlinear couplings, whose tangents [`Structure::factor_with`] adds). A system's
    /// `System::forest` holds both: couplings are springs there (their linearisation), kept even when it
    /// is zero, so the time domain needs no second forest.
    pub fn on_forest(inertia: Vec<f64>, damping: Vec<f64>, elements: Vec<Element>, forest: Forest) -> Structure {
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
        self.forest.is_tree()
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
    /// ground): the tangents of the links, which must be edges of the forest given to
    /// [`Structure::on_forest`] when they join two DOFs.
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
        for (a, b, w) in all.clone() {
            for x in [a, b] {
                if x != GROUND {
                    diag[x] += w;
                }
            }
            if a != GROUND && b != GROUND && w != 0.0 {
                match (fixed[a], fixed[b]) {
                    (false, true) => couplings.push((a, b, w)),
                    (true, false) => couplings.push((b, a, w)),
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
        let kind = if self.forest.is_tree() {
            self.factor_tree(diag, all, fixed).map(Kind::Tree)
        } else {
            factor_dense(diag, all, fixed).map(|inverse| Kind::Dense { inverse, scratch: RefCell::new(vec![0.0; n]) })
        };
        Ok(Factor { couplings, kind: kind.ok_or_else(singular)? })
    }

    /// The tree path of [`Structure::factor_with`] on the diagonal `diag` and the element weights `all`
    /// (k + a1 c per element, then the tangents); `None` on a pivot that is not positive.
    fn factor_tree(
        &self,
        mut diag: Vec<f64>,
        all: impl Iterator<Item = (usize, usize, f64)>,
        fixed: &[bool],
    ) -> Option<TreeFactor<f64>> {
        // Off-diagonal to the parent: minus the sum of the weights of the elements between them; none
        // across a fixed DOF, whose couplings go to the right-hand side.
        let mut off = vec![0.0; diag.len()];
        for (a, b, w) in all {
            match self.forest.child(a, b) {
                Some(child) => off[child] -= w,
                None => debug_assert!(a == GROUND || b == GROUND || w == 0.0, "an element outside the forest"),
            }
        }
        let parent = self.forest.parents();
        for (i, o) in off.iter_mut().enumerate() {
            if fixed[i] || (parent[i] != GROUND && fixed[parent[i]]) {
                *o = 0.0;
            }
        }
        let positive = |_, p: f64| (p > 0.0 && p.is_finite()).then_some(p);
        self.forest.factor(&mut diag, |i| off[i], positive)
    }
}

/// The dense path of [`Structure::factor_with`]: the inverse of the effective stiffness, `None` when it
/// is not positive definite.
fn factor_dense(diag: Vec<f64>, all: impl Iterator<Item = (usize, usize, f64)>, fixed: &[bool]) -> Option<Mat<f64>> {
    let n = diag.len();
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
    let inverse = a.llt(Side::Lower).ok()?.inverse();
    (0..n).all(|i| inverse[(i, i)].is_finite()).then_some(inverse)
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
    Tree(TreeFactor<f64>),
    Dense { inverse: Mat<f64>, scratch: RefCell<Vec<f64>> },
}

impl Factor {
    /// Solves K_eff x = b in place. On entry `b` holds the right-hand side on free DOFs and the prescribed
    /// values on fixed ones (which it keeps). O(N) on trees.
    pub fn solve(&self, b: &mut [f64]) {
        for &(i, d, w) in &self.couplings {
            b[i] += w * b[d];
        }
        match &self.kind {
            Kind::Tree(tree) => tree.solve(b),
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
