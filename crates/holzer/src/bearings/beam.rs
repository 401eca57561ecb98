//! The statically indeterminate split: the crankshaft as a continuous beam of uniform bending stiffness on
//! rigid supports at the mains, equally spaced, each throw's force at mid-span.
//!
//! With rigid supports, a uniform section and equal spans the support reactions are pure numbers (the
//! three-moment equation): they do not depend on EI or the span. Here they come from Euler-Bernoulli beam
//! elements (cubic Hermite, exact for point loads at nodes): nodes at every support and mid-span, the
//! deflection held at the supports, a unit load at one mid-span; the reactions are the support rows of K u.
//! Two spans, load in the first: 13/32, 22/32, -3/32 (the classical result).

use faer::linalg::solvers::Solve;
use faer::{Mat, Side};

/// `shares[j][t]`: the part of a unit force on throw `t` (mid-span of span t) that main `j` carries, for
/// `spans` throws (spans + 1 mains). Each column sums to 1.
pub fn continuous_beam_shares(spans: usize) -> Vec<Vec<f64>> {
    if spans == 1 {
        return vec![vec![0.5], vec![0.5]];
    }
    // Nodes 0..=2 spans (even: supports, odd: mid-spans), element length 1/2 (any: the result is scale-free).
    let nodes = 2 * spans + 1;
    let n = 2 * nodes;
    let h: f64 = 0.5;
    let mut k = Mat::<f64>::zeros(n, n);
    let ke = [
        [12.0, 6.0 * h, -12.0, 6.0 * h],
        [6.0 * h, 4.0 * h * h, -6.0 * h, 2.0 * h * h],
        [-12.0, -6.0 * h, 12.0, -6.0 * h],
        [6.0 * h, 2.0 * h * h, -6.0 * h, 4.0 * h * h],
    ];
    for e in 0..nodes - 1 {
        let dofs = [2 * e, 2 * e + 1, 2 * e + 2, 2 * e + 3];
        for a in 0..4 {
            for b in 0..4 {
                k[(dofs[a], dofs[b])] += ke[a][b] / h.powi(3);
            }
        }
    }
    // Free DOFs: every rotation and the mid-span deflections.
    let free: Vec<usize> = (0..n).filter(|&d| d % 2 == 1 || (d / 2) % 2 == 1).collect();
    let kff = Mat::from_fn(free.len(), free.len(), |i, j| k[(free[i], free[j])]);
    let llt = kff.llt(Side::Lower).expect("a beam on two or more supports is stable");
    let mut shares = vec![vec![0.0; spans]; spans + 1];
    for t in 0..spans {
        let load_dof = 2 * (2 * t + 1);
        let f = Mat::from_fn(free.len(), 1, |i, _| if free[i] == load_dof { 1.0 } else { 0.0 });
        let u = llt.solve(&f);
        for (j, row) in shares.iter_mut().enumerate() {
            let support = 2 * (2 * j);
            // Reaction at the support = (K u)[support]; the applied load is not there.
            let r: f64 = free.iter().enumerate().map(|(i, &d)| k[(support, d)] * u[(i, 0)]).sum();
            row[t] = -r;
        }
    }
    shares
}
