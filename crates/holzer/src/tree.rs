//! The O(N) kernel: Gaussian elimination on a tree of springs, from the leaves to the root.
//!
//! For a matrix with the sparsity of a tree (K - s J, K + i w C - w^2 J, or Newmark's effective stiffness),
//! eliminating each DOF into its parent creates no fill-in: factorisation and solve cost O(N). The pivots of
//! K - s J are also a Sturm sequence: by Sylvester's law of inertia, the number of negative pivots equals the
//! number of eigenvalues of (K, J) below s (massless DOFs contribute none: their block of K is positive
//! definite).

use crate::system::System;

/// The fixed frame as the end of an element or the parent of a root: the one ground sentinel of the crate.
pub const GROUND: usize = usize::MAX;

/// Pivot used in place of an exact zero, relative to the diagonal's scale. A zero pivot means `s` is exactly
/// an eigenvalue of a subtree; nudging it changes the count only at that measure-zero point.
const ZERO_PIVOT: f64 = 1e-300;

/// The tree structure of a [`System`], prepared once for many shifted solves.
#[derive(Clone, Debug)]
pub struct TreeKernel {
    /// DOFs, children before parents.
    order: Vec<usize>,
    /// Parent of each DOF, `usize::MAX` for roots.
    parent: Vec<usize>,
    /// Off-diagonal K entry to the parent (minus the spring stiffness), N m/rad.
    offdiag: Vec<f64>,
    /// Diagonal of K, N m/rad.
    kdiag: Vec<f64>,
    /// Diagonal of J, kg m^2.
    jdiag: Vec<f64>,
}

impl TreeKernel {
    /// Prepares the kernel; `None` when the springs between DOFs have a loop.
    pub fn new(system: &System) -> Option<TreeKernel> {
        let t = &system.topology;
        if !t.is_tree {
            return None;
        }
        Some(TreeKernel {
            order: t.order.clone(),
            parent: t.parent.iter().map(|p| p.unwrap_or(usize::MAX)).collect(),
            offdiag: t.parent_stiffness.iter().map(|k| -k).collect(),
            kdiag: system.stiffness_diagonal(),
            jdiag: system.inertia.clone(),
        })
    }

    /// Number of DOFs.
    pub fn len(&self) -> usize {
        self.kdiag.len()
    }

    /// True when there are no DOFs.
    pub fn is_empty(&self) -> bool {
        self.kdiag.is_empty()
    }

    /// Number of eigenvalues (omega^2) of (K, J) strictly below `s`, counting rigid-body zeros. O(N).
    /// `scratch` must have length N.
    pub fn count_below(&self, s: f64, scratch: &mut [f64]) -> usize {
        for ((d, k), j) in scratch.iter_mut().zip(&self.kdiag).zip(&self.jdiag) {
            *d = k - s * j;
        }
        let mut negatives = 0;
        for &i in &self.order {
            let mut p = scratch[i];
            if p == 0.0 {
                p = ZERO_PIVOT;
            }
            if p < 0.0 {
                negatives += 1;
            }
            let up = self.parent[i];
            if up != usize::MAX {
                scratch[up] -= self.offdiag[i] * self.offdiag[i] / p;
            }
        }
        negatives
    }

    /// Factors K - s J: `inv_pivots` (length N) receives the reciprocals of the pivots, so that the solves
    /// multiply instead of divide. O(N).
    pub fn factor(&self, s: f64, inv_pivots: &mut [f64]) {
        for ((d, k), j) in inv_pivots.iter_mut().zip(&self.kdiag).zip(&self.jdiag) {
            *d = k - s * j;
        }
        for &i in &self.order {
            let p = if inv_pivots[i] == 0.0 { ZERO_PIVOT } else { inv_pivots[i] };
            let inv = 1.0 / p;
            inv_pivots[i] = inv;
            let up = self.parent[i];
            if up != usize::MAX {
                inv_pivots[up] -= self.offdiag[i] * self.offdiag[i] * inv;
            }
        }
    }

    /// Solves (K - s J) x = b in place with the result of [`TreeKernel::factor`]. O(N).
    pub fn solve(&self, inv_pivots: &[f64], b: &mut [f64]) {
        for &i in &self.order {
            let up = self.parent[i];
            if up != usize::MAX {
                b[up] -= self.offdiag[i] * inv_pivots[i] * b[i];
            }
        }
        for &i in self.order.iter().rev() {
            let up = self.parent[i];
            let coupling = if up != usize::MAX { self.offdiag[i] * b[up] } else { 0.0 };
            b[i] = (b[i] - coupling) * inv_pivots[i];
        }
    }

    /// y = K x. O(N).
    pub fn stiffness_times(&self, x: &[f64], y: &mut [f64]) {
        for i in 0..self.len() {
            y[i] = self.kdiag[i] * x[i];
        }
        for (i, &up) in self.parent.iter().enumerate() {
            if up != usize::MAX {
                y[i] += self.offdiag[i] * x[up];
                y[up] += self.offdiag[i] * x[i];
            }
        }
    }

    /// Diagonal of J.
    pub fn inertia(&self) -> &[f64] {
        &self.jdiag
    }

    /// An upper bound of the largest finite eigenvalue, for bisection: Gershgorin on the massive DOFs
    /// with massless ones condensed bounded by their springs. Found by doubling on the Sturm count.
    pub fn upper_bound(&self, scratch: &mut [f64]) -> f64 {
        let mut s = self
            .kdiag
            .iter()
            .zip(&self.jdiag)
            .filter(|(_, &j)| j > 0.0)
            .map(|(&k, &j)| 2.0 * k / j)
            .fold(1.0_f64, f64::max);
        let finite = self.jdiag.iter().filter(|&&j| j > 0.0).count();
        while self.count_below(s, scratch) < finite {
            s *= 2.0;
        }
        s
    }
}
