//! Craig-Bampton reduction: a frame's DOFs reduced to its boundary DOFs (kept as they are) and a few
//! fixed-interface modes of the interior (Craig and Bampton, AIAA J. 6, 1968).
//!
//! With the DOFs split into boundary b and interior i, the constraint modes Psi = -K_ii^-1 K_ib carry the
//! interior along with unit boundary motions statically, and the lowest N modes Phi of K_ii x = w^2 M_ii x
//! (boundary held) add the interior's own dynamics: x = T [x_b; eta] with T = [[I, 0], [Psi, Phi]], and
//! K_r = T^T K T, M_r = T^T M T. Exact statically for any N; the modes of the reduced model converge to the
//! full model's from above as N grows.
//!
//! Cost: a Cholesky of K_ii and an eigen solve of the interior, O(n_i^3), once.

use faer::linalg::solvers::Solve;
use faer::{Mat, Side};

/// A Craig-Bampton reduced model.
#[derive(Clone, Debug)]
pub struct CraigBampton {
    /// x = T q (n x (b + N)): q holds the boundary DOFs (in the order given) then the modal coordinates.
    pub transform: Mat<f64>,
    /// T^T K T.
    pub stiffness: Mat<f64>,
    /// T^T M T.
    pub mass: Mat<f64>,
    /// Frequencies of the kept fixed-interface modes, rad/s.
    pub interface_frequencies: Vec<f64>,
}

/// Reduces (K, M) to the DOFs `boundary` and the `modes` lowest fixed-interface modes; `None` when the
/// interior is not held by the boundary (K_ii singular) or M_ii is not positive definite.
pub fn craig_bampton(k: &Mat<f64>, m: &Mat<f64>, boundary: &[usize], modes: usize) -> Option<CraigBampton> {
    let n = k.nrows();
    let mut is_boundary = vec![false; n];
    for &b in boundary {
        is_boundary[b] = true;
    }
    let interior: Vec<usize> = (0..n).filter(|&i| !is_boundary[i]).collect();
    let (nb, ni) = (boundary.len(), interior.len());
    let pick = |a: &Mat<f64>, rows: &[usize], cols: &[usize]| {
        Mat::from_fn(rows.len(), cols.len(), |i, j| a[(rows[i], cols[j])])
    };
    let kii = pick(k, &interior, &interior);
    let kib = pick(k, &interior, boundary);
    let mii = pick(m, &interior, &interior);
    let psi = -kii.llt(Side::Lower).ok()?.solve(&kib);
    let (vals, shapes) = super::eigen(&kii, &mii)?;
    let nm = modes.min(ni);
    let mut t = Mat::<f64>::zeros(n, nb + nm);
    for (c, &b) in boundary.iter().enumerate() {
        t[(b, c)] = 1.0;
        for (r, &i) in interior.iter().enumerate() {
            t[(i, c)] = psi[(r, c)];
        }
    }
    for j in 0..nm {
        for (r, &i) in interior.iter().enumerate() {
            t[(i, nb + j)] = shapes[(r, j)];
        }
    }
    let stiffness = t.transpose() * k * &t;
    let mass = t.transpose() * m * &t;
    let interface_frequencies = vals[..nm].iter().map(|v| v.max(0.0).sqrt()).collect();
    Some(CraigBampton { transform: t, stiffness, mass, interface_frequencies })
}
