//! Dense and tridiagonal paths: the standard symmetric problem A u = lambda u with A = J^-1/2 K J^-1/2.

use faer::diag::{DiagMut, DiagRef};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd::{self, ComputeEigenvectors};
use faer::linalg::solvers::Solve;
use faer::{Mat, Par, Side};
use rayon::prelude::*;

use crate::error::Error;
use crate::system::System;
use crate::tree::TreeKernel;

/// Condensed problem: massive DOFs `r`, massless DOFs `m`, reduced stiffness of the massive ones, and the
/// map from massive to massless displacements x_m = -K_mm^-1 K_mr x_r.
pub(crate) struct Condensed {
    pub r: Vec<usize>,
    pub m: Vec<usize>,
    pub k: Mat<f64>,
    /// -K_mm^-1 K_mr (m x r); empty when there are no massless DOFs.
    pub recover: Mat<f64>,
}

/// Static condensation of the massless DOFs of a dense K (Guyan reduction, exact for them).
pub(crate) fn condense(system: &System, k: &Mat<f64>) -> Result<Condensed, Error> {
    let n = system.dofs();
    let r: Vec<usize> = (0..n).filter(|&i| system.inertia[i] > 0.0).collect();
    let m: Vec<usize> = (0..n).filter(|&i| system.inertia[i] <= 0.0).collect();
    let pick = |rows: &[usize], cols: &[usize]| Mat::from_fn(rows.len(), cols.len(), |i, j| k[(rows[i], cols[j])]);
    let krr = pick(&r, &r);
    if m.is_empty() {
        return Ok(Condensed { r, m, k: krr, recover: Mat::zeros(0, 0) });
    }
    let kmm = pick(&m, &m);
    let kmr = pick(&m, &r);
    let llt = kmm
        .llt(Side::Lower)
        .map_err(|_| Error::Analysis("singular system: massless nodes that are not held by any spring".into()))?;
    let recover = -llt.solve(&kmr);
    let kred = &krr + kmr.transpose() * &recover;
    Ok(Condensed { r, m, k: kred, recover })
}

/// Expands a massive-DOF vector to all DOFs.
pub(crate) fn expand(system: &System, c: &Condensed, xr: &[f64]) -> Vec<f64> {
    let mut x = vec![0.0; system.dofs()];
    for (i, &d) in c.r.iter().enumerate() {
        x[d] = xr[i];
    }
    for (i, &d) in c.m.iter().enumerate() {
        x[d] = (0..c.r.len()).map(|j| c.recover[(i, j)] * xr[j]).sum();
    }
    x
}

/// All elastic modes (eigenvalue omega^2, DOF shape) by the dense solver; the lowest `rigid` eigenvalues,
/// which are the exactly known rigid-body modes, are dropped.
pub(crate) fn dense(system: &System, rigid: usize) -> Result<Vec<(f64, Vec<f64>)>, Error> {
    // K, its condensed copy, A, the vectors and faer's scratch: about five N x N matrices.
    super::affordable("dense", system.dofs(), 5.0 * (system.dofs() as f64).powi(2) * 8.0)?;
    let k = system.stiffness_matrix();
    let c = condense(system, &k)?;
    let nr = c.r.len();
    let s: Vec<f64> = c.r.iter().map(|&d| 1.0 / system.inertia[d].sqrt()).collect();
    let a = Mat::from_fn(nr, nr, |i, j| s[i] * c.k[(i, j)] * s[j]);
    let evd =
        a.self_adjoint_eigen(Side::Lower).map_err(|e| Error::Analysis(format!("dense eigen solver failed: {e:?}")))?;
    let (vals, vecs) = (evd.S(), evd.U());
    Ok((rigid..nr)
        .map(|j| {
            let xr: Vec<f64> = (0..nr).map(|i| s[i] * vecs[(i, j)]).collect();
            (vals[j], expand(system, &c, &xr))
        })
        .collect())
}

/// Below this size the chain path takes faer's divide and conquer for the vectors too (it is fastest there).
const INVERSE_ITERATION_FROM: usize = 128;
/// Smallest eigenvalue gap, relative to the largest eigenvalue, for which inverse iteration alone gives
/// orthogonal vectors (their error is about eps |A| / gap, here at most ~1e-8); closer pairs use D&C.
const MIN_RELATIVE_GAP: f64 = 1e-8;

/// All elastic modes of an unbranched chain whose DOFs all have inertia.
///
/// Eigenvalues come from faer's tridiagonal QR (O(N^2)). For large chains with well separated eigenvalues,
/// each vector then comes from one O(N) inverse iteration on the tree kernel, shifted by its eigenvalue,
/// and the eigenvalue is refined by the Rayleigh quotient: O(N^2) in all, instead of the O(N^3) of forming
/// the vectors by divide and conquer. Otherwise faer's divide and conquer gives vectors too.
pub(crate) fn tridiagonal(system: &System, rigid: usize) -> Result<Vec<(f64, Vec<f64>)>, Error> {
    let chain = system.topology.chain.as_ref().expect("tridiagonal path needs a chain");
    let n = chain.len();
    let kd = system.stiffness_diagonal();
    let j = &system.inertia;
    let t = &system.topology;
    let diag: Vec<f64> = chain.iter().map(|&d| kd[d] / j[d]).collect();
    let mut sub = vec![0.0; n];
    for i in 0..n.saturating_sub(1) {
        let (a, b) = (chain[i], chain[i + 1]);
        // The spring between neighbours is the tree edge of whichever is the child.
        let k = if t.parent[a] == Some(b) { t.parent_stiffness[a] } else { t.parent_stiffness[b] };
        sub[i] = -k / (j[a] * j[b]).sqrt();
    }
    let mut vals = vec![0.0; n];
    let params = Default::default();
    let fail = |e| {
        Error::Analysis(format!(
            "the tridiagonal eigen solver did not converge ({e:?}): the stiffness and inertia values span too \
             many orders of magnitude for double precision (see the warnings); try --method bisection"
        ))
    };
    let (d, s) = (DiagRef::from_slice(&diag), DiagRef::from_slice(&sub));
    if n >= INVERSE_ITERATION_FROM {
        // Eigenvalues first; faer's scratch is N x N even then, so it is checked before it is taken.
        let req = evd::self_adjoint_evd_scratch::<f64>(n, ComputeEigenvectors::No, Par::Seq, params);
        super::affordable("tridiagonal", n, req.size_bytes() as f64)?;
        let mut buf = MemBuffer::new(req);
        evd::tridiagonal_self_adjoint_evd(
            d,
            s,
            DiagMut::from_slice_mut(&mut vals),
            None,
            Par::Seq,
            MemStack::new(&mut buf),
            params,
        )
        .map_err(fail)?;
        let top = vals[n - 1].abs().max(f64::MIN_POSITIVE);
        let separated = vals[rigid..].windows(2).all(|w| w[1] - w[0] > MIN_RELATIVE_GAP * top);
        if separated {
            if let Some(kernel) = TreeKernel::new(system) {
                return Ok(inverse_iteration(&kernel, &vals[rigid..]));
            }
        }
    }
    // The vectors by divide and conquer: N x N vectors and about as much scratch.
    let req = evd::self_adjoint_evd_scratch::<f64>(n, ComputeEigenvectors::Yes, Par::Seq, params);
    super::affordable("tridiagonal", n, req.size_bytes() as f64 + (n as f64).powi(2) * 8.0)?;
    let mut buf = MemBuffer::new(req);
    let mut u = Mat::<f64>::zeros(n, n);
    evd::tridiagonal_self_adjoint_evd(
        d,
        s,
        DiagMut::from_slice_mut(&mut vals),
        Some(u.as_mut()),
        Par::Seq,
        MemStack::new(&mut buf),
        params,
    )
    .map_err(fail)?;
    Ok((rigid..n)
        .map(|col| {
            let mut x = vec![0.0; n];
            for (i, &d) in chain.iter().enumerate() {
                x[d] = u[(i, col)] / j[d].sqrt();
            }
            (vals[col], x)
        })
        .collect())
}

/// Vectors of known, well separated eigenvalues: two steps of shifted inverse iteration each, then the
/// Rayleigh quotient.
///
/// Modes are independent: many of them (at least [`PARALLEL_MODES`]) run in parallel on rayon's pool, each
/// with its own buffers and start vector, so the result is the same on any number of threads.
fn inverse_iteration(kernel: &TreeKernel, lambdas: &[f64]) -> Vec<(f64, Vec<f64>)> {
    let n = kernel.len();
    let jd = kernel.inertia();
    let one = |(pivots, kx): &mut (Vec<f64>, Vec<f64>), (k, &lambda): (usize, &f64)| {
        kernel.factor(lambda, pivots);
        let mut x = start_vector(n, k);
        for _ in 0..2 {
            x.iter_mut().zip(jd).for_each(|(v, j)| *v *= j);
            kernel.solve(pivots, &mut x);
            let norm = x.iter().zip(jd).map(|(v, j)| v * v * j).sum::<f64>().sqrt();
            x.iter_mut().for_each(|v| *v /= norm);
        }
        kernel.stiffness_times(&x, kx);
        let rq = x.iter().zip(kx.iter()).map(|(a, b)| a * b).sum::<f64>();
        (rq, x)
    };
    let buffers = || (vec![0.0; n], vec![0.0; n]);
    if lambdas.len() < PARALLEL_MODES || rayon::current_num_threads() == 1 {
        let mut b = buffers();
        return lambdas.iter().enumerate().map(|m| one(&mut b, m)).collect();
    }
    lambdas.par_iter().enumerate().with_min_len(16).map_init(buffers, one).collect()
}

/// Modes from which [`inverse_iteration`] runs in parallel.
const PARALLEL_MODES: usize = 256;

/// A fixed pseudo-random start vector in [-1, 1) for inverse iteration (a multiplicative hash: cheap, no
/// integer division). Signs must vary: a nearly constant vector barely contains the alternating modes at
/// the top of a chain's spectrum.
pub(crate) fn start_vector(n: usize, k: usize) -> Vec<f64> {
    let seed = (k as u64).wrapping_mul(0xD1B5_4A32_D192_ED03);
    (0..n as u64)
        .map(|i| {
            let mut h = (i ^ seed).wrapping_add(0x9E37_79B9_7F4A_7C15).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            h ^= h >> 31;
            (h >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        })
        .collect()
}
