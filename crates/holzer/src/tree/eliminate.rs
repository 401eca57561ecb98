//! Gaussian elimination of a symmetric matrix with the sparsity of a [`Forest`], generic over the scalar.
//!
//! A (real or complex symmetric, not Hermitian) has diagonal `d` and, for each DOF i with a parent p, the
//! off-diagonal `off(i)` = A[i, p] = A[p, i]. Eliminating children before parents folds each DOF into its
//! parent only, so A = L D L^T costs O(N) and creates no fill-in, and so does each solve.
//!
//! Plan, then call: the [`Forest`] is the plan (built once per system); [`Forest::eliminate`] factors in
//! place for a given set of values, [`Forest::solve`] solves with that result, as often as needed.
//! [`Forest::factor`] packs the factors into a [`TreeFactor`] whose solves stream through one array: the
//! form for many solves with one factorisation (time steps).

use std::ops::{Mul, Sub, SubAssign};

use super::{Forest, GROUND};

/// What the elimination needs of a scalar: a field's products, differences and reciprocal.
pub trait Scalar: Copy + Mul<Output = Self> + Sub<Output = Self> + SubAssign {
    /// The additive identity.
    const ZERO: Self;
    /// 1 / self.
    fn recip(self) -> Self;
}

impl Scalar for f64 {
    const ZERO: f64 = 0.0;
    #[inline(always)]
    fn recip(self) -> f64 {
        1.0 / self
    }
}

impl Scalar for faer::c64 {
    const ZERO: faer::c64 = faer::c64::new(0.0, 0.0);
    #[inline(always)]
    fn recip(self) -> faer::c64 {
        // conj(z) / |z|^2: one real division instead of a full complex one.
        let s = 1.0 / (self.re * self.re + self.im * self.im);
        faer::c64::new(self.re * s, -self.im * s)
    }
}

/// One DOF of the sweeps: its parent ([`GROUND`] for a root), the off-diagonal to the parent divided by
/// the pivot (L's entry), and the reciprocal pivot.
#[derive(Clone, Copy, Debug)]
struct Step<T> {
    dof: usize,
    parent: usize,
    l: T,
    inv: T,
}

/// The factors L D L^T of a forest matrix, packed in elimination order for repeated solves.
#[derive(Clone, Debug)]
pub struct TreeFactor<T> {
    steps: Vec<Step<T>>,
}

impl<T> Default for TreeFactor<T> {
    fn default() -> TreeFactor<T> {
        TreeFactor { steps: Vec::new() }
    }
}

impl<T: Scalar> TreeFactor<T> {
    /// Solves A x = b in place (`b` in, x out). O(N).
    pub fn solve(&self, b: &mut [T]) {
        sweeps(self.steps.iter().copied(), b);
    }
}

impl Forest {
    /// Factors A in place: on entry `d` holds A's diagonal, on return the reciprocals of the pivots (so
    /// that solves multiply). `off(i)` is A[i, parent(i)] (any value at roots). Each pivot passes through
    /// `pivot(dof, value)`, which may replace it (a zero nudged off zero), count it (Sturm) or reject it
    /// (`None`: the elimination stops and returns false, `d` then half-eliminated). O(N).
    #[inline(always)]
    pub fn eliminate<T: Scalar>(
        &self,
        d: &mut [T],
        off: impl Fn(usize) -> T,
        pivot: impl FnMut(usize, T) -> Option<T>,
    ) -> bool {
        // The steps are not kept: their L entries are dead code once inlined.
        self.eliminate_steps(d, off, pivot, |_| {})
    }

    /// The elimination itself: [`Forest::eliminate`], handing each DOF's step to `step` as it is done.
    #[inline(always)]
    fn eliminate_steps<T: Scalar>(
        &self,
        d: &mut [T],
        off: impl Fn(usize) -> T,
        mut pivot: impl FnMut(usize, T) -> Option<T>,
        mut step: impl FnMut(Step<T>),
    ) -> bool {
        for &i in &self.order {
            let Some(p) = pivot(i, d[i]) else { return false };
            let inv = p.recip();
            d[i] = inv;
            let up = self.parent[i];
            let mut l = T::ZERO;
            if up != GROUND {
                // o (o / p), not o^2 / p: the square of a stiffness of 1e155 overflows, the ratio does not.
                let o = off(i);
                l = o * inv;
                d[up] -= o * l;
            }
            step(Step { dof: i, parent: up, l, inv });
        }
        true
    }

    /// Solves A x = b in place with the reciprocal pivots `inv` of [`Forest::eliminate`] and the same
    /// `off`, which must be zero at roots. O(N).
    #[inline(always)]
    pub fn solve<T: Scalar>(&self, inv: &[T], off: impl Fn(usize) -> T, b: &mut [T]) {
        let parent = &self.parent;
        let off = &off;
        sweeps(self.order.iter().map(|&i| Step { dof: i, parent: parent[i], l: off(i) * inv[i], inv: inv[i] }), b);
    }

    /// As [`Forest::eliminate`] with `d` as scratch, packed for solves: `None` when `pivot` rejects one.
    pub fn factor<T: Scalar>(
        &self,
        d: &mut [T],
        off: impl Fn(usize) -> T,
        pivot: impl FnMut(usize, T) -> Option<T>,
    ) -> Option<TreeFactor<T>> {
        let mut f = TreeFactor { steps: Vec::with_capacity(self.len()) };
        self.factor_into(d, off, pivot, &mut f).then_some(f)
    }

    /// As [`Forest::factor`] into the storage of `f` (no allocation after the first): false when `pivot`
    /// rejects one, `f` then incomplete.
    #[inline(always)]
    pub fn factor_into<T: Scalar>(
        &self,
        d: &mut [T],
        off: impl Fn(usize) -> T,
        pivot: impl FnMut(usize, T) -> Option<T>,
        f: &mut TreeFactor<T>,
    ) -> bool {
        f.steps.clear();
        self.eliminate_steps(d, off, pivot, |s| f.steps.push(s))
    }
}

/// L D L^T x = b: forward to the roots, then back to the leaves; one multiply-subtract per DOF on the
/// dependent chain of each sweep.
#[inline(always)]
fn sweeps<T: Scalar>(steps: impl DoubleEndedIterator<Item = Step<T>> + Clone, b: &mut [T]) {
    for s in steps.clone() {
        if s.parent != GROUND {
            let x = b[s.dof];
            b[s.parent] -= s.l * x;
        }
    }
    for s in steps.rev() {
        let x = if s.parent != GROUND { b[s.parent] } else { T::ZERO };
        b[s.dof] = b[s.dof] * s.inv - s.l * x;
    }
}
