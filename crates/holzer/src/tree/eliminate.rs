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
    /// Whether a solve's sweeps on chains carry the values just written in registers: a gain for a real
    /// scalar, a loss for wide ones (a complex or a four-lane value), whose copies cost more registers
    /// than the reload they save.
    const CARRY: bool = false;
    /// 1 / self.
    fn recip(self) -> Self;
}

impl Scalar for f64 {
    const ZERO: f64 = 0.0;
    const CARRY: bool = true;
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
    /// The forest is a set of chains (the sweeps carry values in registers).
    chains: bool,
}

impl<T> Default for TreeFactor<T> {
    fn default() -> TreeFactor<T> {
        TreeFactor { steps: Vec::new(), chains: false }
    }
}

impl<T: Scalar> TreeFactor<T> {
    /// Solves A x = b in place (`b` in, x out). O(N).
    pub fn solve(&self, b: &mut [T]) {
        if T::CARRY && self.chains {
            sweeps_carried(self.steps.iter().copied(), b);
        } else {
            sweeps(self.steps.iter().copied(), b);
        }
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
        let steps = self.order.iter().map(|&i| Step { dof: i, parent: parent[i], l: off(i) * inv[i], inv: inv[i] });
        if T::CARRY && self.is_chains() {
            sweeps_carried(steps, b);
        } else {
            sweeps(steps, b);
        }
    }

    /// As [`Forest::eliminate`] with `d` as scratch, packed for solves: `None` when `pivot` rejects one.
    pub fn factor<T: Scalar>(
        &self,
        d: &mut [T],
        off: impl Fn(usize) -> T,
        pivot: impl FnMut(usize, T) -> Option<T>,
    ) -> Option<TreeFactor<T>> {
        let mut f = TreeFactor { steps: Vec::with_capacity(self.len()), chains: self.is_chains() };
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
        f.chains = self.is_chains();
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

/// [`sweeps`] for a real scalar ([`Scalar::CARRY`]) on a forest of chains: the two values written last
/// are carried in registers to the steps that read them (a chain rooted at its centre alternates between
/// its two halves, so each step reads what the step before the last wrote), so that the chain waits on
/// the arithmetic, not on a store and a reload (the time domain's 19-DOF step: 20 % less). On branched
/// trees the order is irregular and the carry's tests would cost more than they save.
#[inline(always)]
fn sweeps_carried<T: Scalar>(steps: impl DoubleEndedIterator<Item = Step<T>> + Clone, b: &mut [T]) {
    // The latest write first (a parent with two children in a row is written twice).
    let carried = |c: &[(usize, T); 2], i: usize, b: &[T]| {
        if c[1].0 == i {
            c[1].1
        } else if c[0].0 == i {
            c[0].1
        } else {
            b[i]
        }
    };
    let mut c = [(GROUND, T::ZERO); 2];
    for s in steps.clone() {
        if s.parent != GROUND {
            let x = carried(&c, s.dof, b);
            let y = carried(&c, s.parent, b) - s.l * x;
            b[s.parent] = y;
            c = [c[1], (s.parent, y)];
        }
    }
    let mut c = [(GROUND, T::ZERO); 2];
    for s in steps.rev() {
        let x = if s.parent != GROUND { carried(&c, s.parent, b) } else { T::ZERO };
        let y = b[s.dof] * s.inv - s.l * x;
        b[s.dof] = y;
        c = [c[1], (s.dof, y)];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A x = b by Gaussian elimination with partial pivoting on the dense matrix (the independent method).
    fn dense_solve(mut a: Vec<Vec<f64>>, mut b: Vec<f64>) -> Vec<f64> {
        let n = b.len();
        for k in 0..n {
            let p = (k..n).max_by(|&i, &j| a[i][k].abs().total_cmp(&a[j][k].abs())).unwrap();
            a.swap(k, p);
            b.swap(k, p);
            for i in k + 1..n {
                let f = a[i][k] / a[k][k];
                for j in k..n {
                    a[i][j] -= f * a[k][j];
                }
                b[i] -= f * b[k];
            }
        }
        let mut x = vec![0.0; n];
        for k in (0..n).rev() {
            x[k] = (b[k] - (k + 1..n).map(|j| a[k][j] * x[j]).sum::<f64>()) / a[k][k];
        }
        x
    }

    #[test]
    fn tree_solves_equal_dense_solves_on_chains_stars_and_random_trees() {
        // The sweeps carry the last two values written in registers; a parent written by two children in
        // a row, a star (every DOF a child of one hub), chains of odd and even length rooted at their
        // centre and seeded random trees must all give the dense solution. Tolerance 1e-12: diagonally
        // dominant matrices, condition below 1e2.
        let mut seed = 12345_u64;
        let mut rand = move || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut trees: Vec<Vec<(usize, usize)>> = vec![
            (1..7).map(|i| (i - 1, i)).collect(),
            (1..8).map(|i| (i - 1, i)).collect(),
            (1..9).map(|i| (0, i)).collect(),
            vec![(0, 1), (0, 2), (2, 3), (2, 4), (2, 5), (5, 6)],
        ];
        for n in [5, 12, 40] {
            trees.push((1..n).map(|i| ((rand() * i as f64) as usize, i)).collect());
        }
        for edges in trees {
            let n = edges.len() + 1;
            let forest = Forest::new(n, edges.iter().copied());
            let mut a = vec![vec![0.0; n]; n];
            for &(i, j) in &edges {
                let k = 1.0 + rand();
                a[i][j] -= k;
                a[j][i] -= k;
                a[i][i] += k;
                a[j][j] += k;
            }
            for (i, row) in a.iter_mut().enumerate() {
                row[i] += 0.5 + rand();
            }
            let b: Vec<f64> = (0..n).map(|_| rand() - 0.5).collect();
            let parents = forest.parents().to_vec();
            let mut d: Vec<f64> = (0..n).map(|i| a[i][i]).collect();
            let off = |i: usize| if parents[i] == GROUND { 0.0 } else { a[i][parents[i]] };
            let factor = forest.factor(&mut d, off, |_, p| Some(p)).unwrap();
            let mut x = b.clone();
            factor.solve(&mut x);
            let want = dense_solve(a.clone(), b.clone());
            for (got, want) in x.iter().zip(&want) {
                assert!((got - want).abs() <= 1e-12 * want.abs().max(1.0), "{edges:?}: {got} vs {want}");
            }
            // The same through `Forest::solve` with the reciprocal pivots.
            let mut inv: Vec<f64> = (0..n).map(|i| a[i][i]).collect();
            assert!(forest.eliminate(&mut inv, off, |_, p| Some(p)));
            let mut y = b.clone();
            forest.solve(&inv, off, &mut y);
            assert_eq!(x, y);
        }
    }
}
