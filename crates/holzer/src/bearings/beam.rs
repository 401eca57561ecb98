//! The statically indeterminate split: the crankshaft as a continuous beam of uniform bending stiffness on
//! rigid supports at the mains, equally spaced, each throw's force at mid-span, an overhung load on a
//! cantilever beyond an end main.
//!
//! With rigid supports, a uniform section and equal spans the support reactions are pure numbers (the
//! three-moment equation): they do not depend on EI, only on the overhang's ratio to the span. Here they
//! come from Euler-Bernoulli beam elements (cubic Hermite, exact for point loads at nodes): nodes at every
//! support and mid-span (and the overhang's end), the deflection held at the supports, a unit load at one
//! node; the reactions are the support rows of K u. Two spans, load in the first: 13/32, 22/32, -3/32 (the
//! classical result); a load on an overhang q spans beyond the first of two spans: 1 + 5q/4, -3q/2, q/4.

use faer::linalg::solvers::Solve;
use faer::{Mat, Side};

/// `shares[j][t]`: the part of a unit force on throw `t` (mid-span of span t) that main `j` carries, for
/// `spans` throws (spans + 1 mains). Each column sums to 1.
pub fn continuous_beam_shares(spans: usize) -> Vec<Vec<f64>> {
    if spans == 1 {
        return vec![vec![0.5], vec![0.5]];
    }
    let x: Vec<f64> = (0..=2 * spans).map(|i| 0.5 * i as f64).collect();
    let supports: Vec<usize> = (0..=spans).map(|j| 2 * j).collect();
    let loads: Vec<usize> = (0..spans).map(|t| 2 * t + 1).collect();
    let r = reactions(&x, &supports, &loads);
    (0..=spans).map(|j| (0..spans).map(|t| r[t][j]).collect()).collect()
}

/// The part of a unit force at `q` spans beyond the front main (an overhung pulley) that each of the
/// `spans + 1` mains carries; they sum to 1 and their moment about the front main is -q. The rear end is
/// the mirror image (reverse the result).
pub fn overhang_shares(spans: usize, q: f64) -> Vec<f64> {
    if spans == 1 || q == 0.0 {
        // Statically determinate: the lever rule (a load at a support stays there).
        let mut s = vec![0.0; spans + 1];
        s[0] = 1.0 + q;
        s[1] = -q;
        return s;
    }
    let mut x = vec![-q];
    x.extend((0..=spans).map(|j| j as f64));
    let supports: Vec<usize> = (1..=spans + 1).collect();
    reactions(&x, &supports, &[0]).remove(0)
}

/// Per loaded node (a unit transverse force there), the reactions at the supports (as parts of the force)
/// of a uniform Euler-Bernoulli beam with nodes at `x` (increasing), deflection held at the `supports`
/// (two or more), free ends.
fn reactions(x: &[f64], supports: &[usize], loaded: &[usize]) -> Vec<Vec<f64>> {
    let n = 2 * x.len();
    let mut k = Mat::<f64>::zeros(n, n);
    for e in 0..x.len() - 1 {
        let h = x[e + 1] - x[e];
        let ke = [
            [12.0, 6.0 * h, -12.0, 6.0 * h],
            [6.0 * h, 4.0 * h * h, -6.0 * h, 2.0 * h * h],
            [-12.0, -6.0 * h, 12.0, -6.0 * h],
            [6.0 * h, 2.0 * h * h, -6.0 * h, 4.0 * h * h],
        ];
        let dofs = [2 * e, 2 * e + 1, 2 * e + 2, 2 * e + 3];
        for a in 0..4 {
            for b in 0..4 {
                k[(dofs[a], dofs[b])] += ke[a][b] / h.powi(3);
            }
        }
    }
    // Free DOFs: every rotation and the deflections away from the supports.
    let free: Vec<usize> = (0..n).filter(|&d| d % 2 == 1 || !supports.contains(&(d / 2))).collect();
    let kff = Mat::from_fn(free.len(), free.len(), |i, j| k[(free[i], free[j])]);
    let llt = kff.llt(Side::Lower).expect("a beam on two or more supports is stable");
    loaded
        .iter()
        .map(|&node| {
            let f = Mat::from_fn(free.len(), 1, |i, _| if free[i] == 2 * node { 1.0 } else { 0.0 });
            let u = llt.solve(&f);
            // The reaction at a support is -(K u) there (the applied load is not there): the part it carries.
            supports
                .iter()
                .map(|&s| -free.iter().enumerate().map(|(i, &d)| k[(2 * s, d)] * u[(i, 0)]).sum::<f64>())
                .collect()
        })
        .collect()
}
