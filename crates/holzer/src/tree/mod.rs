//! The O(N) kernel: Gaussian elimination on a forest of elements, from the leaves to the roots.
//!
//! For a matrix with the sparsity of a forest (K - s J, K (1 + i eta) + i w C - w^2 J, or Newmark's effective
//! stiffness), eliminating each DOF into its parent creates no fill-in: factorisation and solve cost O(N).
//! One [`Forest`] per system (`System::forest`, over every element) and one elimination generic over
//! the [`Scalar`] ([`Forest::eliminate`], [`Forest::solve`], [`Forest::factor`]) serve every analysis:
//!
//! - [`TreeKernel`] (real, here): Sturm counts, factor and solve of K - s J. The pivots are a Sturm
//!   sequence: by Sylvester's law of inertia the number of negative pivots equals the number of eigenvalues
//!   of (K, J) below s (massless DOFs contribute none: their block of K is positive definite). A damper
//!   without stiffness is an edge whose off-diagonal is zero: the count stays exact.
//! - [`crate::forced::kernel::DynamicStiffness`] (complex, four frequencies side by side).
//! - The Newmark effective stiffness of the time domain (real, with fixed DOFs).

mod eliminate;
mod forest;

pub use eliminate::{Scalar, TreeFactor};
pub use forest::Forest;

/// The ground end of an element, and the parent of a root: no DOF has this index.
pub const GROUND: usize = usize::MAX;

/// Pivot used in place of an exact zero, relative to the diagonal's scale. A zero pivot means `s` is exactly
/// an eigenvalue of a subtree; nudging it changes the count only at that measure-zero point.
const ZERO_PIVOT: f64 = 1e-300;

/// The real pencil (K, J) of a system on its forest, prepared once for many shifted solves.
#[derive(Clone, Debug)]
pub struct TreeKernel {
    forest: Forest,
    /// Off-diagonal K entry to the parent (minus the sum of the stiffnesses between them), N m/rad; zero at
    /// roots.
    offdiag: Vec<f64>,
    /// Diagonal of K, N m/rad.
    kdiag: Vec<f64>,
    /// Diagonal of J, kg m^2.
    jdiag: Vec<f64>,
}

impl TreeKernel {
    /// The kernel of the pencil (K, J) on `forest`: `offdiag` the K entry of each DOF to its parent (zero at
    /// roots), `kdiag` and `jdiag` the diagonals of K (N m/rad) and J (kg m^2). `System`'s `TreeKernel::new`
    /// builds them from an assembled system.
    pub fn from_parts(forest: Forest, offdiag: Vec<f64>, kdiag: Vec<f64>, jdiag: Vec<f64>) -> TreeKernel {
        TreeKernel { forest, offdiag, kdiag, jdiag }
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
        self.shifted_diagonal(s, scratch);
        let mut negatives = 0;
        self.forest.eliminate(
            scratch,
            |i| self.offdiag[i],
            |_, p| {
                let p = nudged(p);
                negatives += usize::from(p < 0.0);
                Some(p)
            },
        );
        negatives
    }

    /// Factors K - s J: `inv_pivots` (length N) receives the reciprocals of the pivots, so that the solves
    /// multiply instead of divide. O(N).
    pub fn factor(&self, s: f64, inv_pivots: &mut [f64]) {
        self.shifted_diagonal(s, inv_pivots);
        self.forest.eliminate(inv_pivots, |i| self.offdiag[i], |_, p| Some(nudged(p)));
    }

    /// Solves (K - s J) x = b in place with the result of [`TreeKernel::factor`]. O(N).
    pub fn solve(&self, inv_pivots: &[f64], b: &mut [f64]) {
        self.forest.solve(inv_pivots, |i| self.offdiag[i], b);
    }

    fn shifted_diagonal(&self, s: f64, d: &mut [f64]) {
        for ((d, k), j) in d.iter_mut().zip(&self.kdiag).zip(&self.jdiag) {
            *d = k - s * j;
        }
    }

    /// y = K x. O(N).
    pub fn stiffness_times(&self, x: &[f64], y: &mut [f64]) {
        for i in 0..self.len() {
            y[i] = self.kdiag[i] * x[i];
        }
        for (i, &up) in self.forest.parents().iter().enumerate() {
            if up != GROUND {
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
    /// `None` when no finite bound exists (values beyond the floating-point range).
    pub fn upper_bound(&self, scratch: &mut [f64]) -> Option<f64> {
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
            if !s.is_finite() {
                return None;
            }
        }
        s.is_finite().then_some(s)
    }
}

/// An exact zero pivot moved off zero (see [`ZERO_PIVOT`]).
fn nudged(p: f64) -> f64 {
    if p == 0.0 {
        ZERO_PIVOT
    } else {
        p
    }
}
