//! The lowest modes of a tree: Sturm bisection on the O(N) kernel, then shifted inverse iteration.
//!
//! Each Sturm count costs O(N). Bisection brackets are shared: every count tightens the brackets of all
//! wanted eigenvalues at once. Each eigenvalue is bracketed to [`super::BISECTION_TOLERANCE`], then two or
//! three steps of inverse iteration with that shift give its vector (convergence factor |lambda - sigma| /
//! gap, tiny) and the Rayleigh quotient the eigenvalue to rounding. Vectors are J-orthogonalised against
//! the rigid-body modes and against earlier vectors of the same cluster, so repeated eigenvalues (symmetric
//! branches) get independent shapes. Cost O(N m log(1/tol)).

use super::BISECTION_TOLERANCE;
use crate::error::Error;
use crate::system::System;
use crate::tree::TreeKernel;

const INVERSE_STEPS: usize = 3;
/// More halvings than a finite double bracket can take (2^-1074 .. 2^1024).
const MAX_HALVINGS: usize = 2200;

/// The lowest `wanted` elastic eigenpairs (at most those below `limit` = omega^2, if given).
pub(crate) fn lowest(
    system: &System,
    rigid: &[Vec<f64>],
    wanted: usize,
    limit: Option<f64>,
) -> Result<Vec<(f64, Vec<f64>)>, Error> {
    let kernel = TreeKernel::new(system).ok_or_else(|| Error::Input("bisection needs a tree".into()))?;
    let n = kernel.len();
    let r = rigid.len();
    let mut scratch = vec![0.0; n];
    let finite = kernel.inertia().iter().filter(|&&j| j > 0.0).count();
    let mut hi = kernel.upper_bound(&mut scratch).ok_or_else(|| {
        Error::Analysis(
            "no finite bound of the highest natural frequency: a stiffness over an inertia exceeds the \
             floating-point range (see the plausibility warnings)"
                .into(),
        )
    })?;
    let mut m = wanted.min(finite - r);
    if let Some(s) = limit {
        let s = s * (1.0 + 1e-12);
        if s < hi {
            hi = s;
            m = m.min(kernel.count_below(s, &mut scratch).saturating_sub(r));
        }
    }
    let mut lo_b = vec![0.0; m];
    let mut hi_b = vec![hi; m];
    for k in 0..m {
        // Bounded: halving a finite bracket reaches the spacing of doubles in < 2100 steps; a bracket
        // whose midpoint no longer moves is as tight as f64 allows.
        for _ in 0..MAX_HALVINGS {
            if hi_b[k] - lo_b[k] <= BISECTION_TOLERANCE * hi_b[k] {
                break;
            }
            let mid = 0.5 * (lo_b[k] + hi_b[k]);
            if mid <= lo_b[k] || mid >= hi_b[k] {
                break;
            }
            let below = kernel.count_below(mid, &mut scratch).saturating_sub(r);
            for j in k..m {
                if below > j {
                    hi_b[j] = hi_b[j].min(mid);
                } else {
                    lo_b[j] = lo_b[j].max(mid);
                }
            }
        }
    }

    let jd = kernel.inertia().to_vec();
    let dot_j = |a: &[f64], b: &[f64]| -> f64 { a.iter().zip(b).zip(&jd).map(|((x, y), j)| x * y * j).sum() };
    let mut pivots = vec![0.0; n];
    let mut kx = vec![0.0; n];
    let mut out: Vec<(f64, Vec<f64>)> = Vec::with_capacity(m);
    for k in 0..m {
        let sigma = 0.5 * (lo_b[k] + hi_b[k]);
        kernel.factor(sigma, &mut pivots);
        // Start from a deterministic vector with components in every mode.
        let mut x = super::dense::start_vector(n, k);
        let cluster: Vec<usize> = (0..out.len())
            .filter(|&j| (out[j].0 - sigma).abs() <= 1e3 * BISECTION_TOLERANCE * sigma.max(out[j].0))
            .collect();
        for _ in 0..INVERSE_STEPS {
            let mut b: Vec<f64> = x.iter().zip(&jd).map(|(v, j)| v * j).collect();
            kernel.solve(&pivots, &mut b);
            x = b;
            for v in rigid.iter().chain(cluster.iter().map(|&j| &out[j].1)) {
                let c = dot_j(&x, v) / dot_j(v, v);
                x.iter_mut().zip(v).for_each(|(a, b)| *a -= c * b);
            }
            let norm = dot_j(&x, &x).sqrt();
            if !(norm.is_finite() && norm > 0.0) {
                return Err(Error::Analysis(format!("inverse iteration failed near {sigma} rad^2/s^2")));
            }
            x.iter_mut().for_each(|v| *v /= norm);
        }
        kernel.stiffness_times(&x, &mut kx);
        let lambda: f64 = x.iter().zip(&kx).map(|(a, b)| a * b).sum::<f64>() / dot_j(&x, &x);
        out.push((lambda, x));
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(out)
}
