//! Damped natural frequencies: eigenvalues s of J s^2 + C s + K = 0, from the first-order form
//! A = [[0, I], [-J^-1 K, -J^-1 C]] (2N x 2N, faer's general eigen solver, O(N^3)).
//!
//! An underdamped mode gives a pair s = -zeta w_n +- i w_d, so w_n = |s|, zeta = -Re(s) / |s| and the damped
//! frequency is Im(s) / 2 pi. Massless DOFs are condensed statically first, which is exact when no damper
//! touches them; otherwise their dynamics is first order and the analysis is declined with a note.

use faer::Mat;

use super::dense::condense;
use super::Mode;
use crate::system::System;

/// A damped eigenvalue: natural frequency |s| / 2 pi (Hz), damped frequency Im(s) / 2 pi (Hz), ratio.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DampedEigen {
    /// |s| / 2 pi, Hz.
    pub natural_hz: f64,
    /// Im(s) / 2 pi, Hz (0 for a real root).
    pub damped_hz: f64,
    /// -Re(s) / |s|.
    pub ratio: f64,
}

/// The roots of the damped system, without the rigid-body zeros.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DampedRoots {
    /// Oscillatory roots (one of each conjugate pair, Im s > 0), ascending in |s|.
    pub oscillatory: Vec<DampedEigen>,
    /// Real (overdamped) roots s < 0, rad/s, ascending.
    pub real: Vec<f64>,
}

/// The damped roots of `system`.
///
/// # Errors
/// A reason as text when a damper touches a massless node or the eigen solver fails.
pub fn damped_eigenvalues(system: &System) -> Result<DampedRoots, String> {
    let k = system.stiffness_matrix();
    let c = system.damping_matrix();
    let n = system.dofs();
    let massless: Vec<usize> = (0..n).filter(|&i| system.inertia[i] <= 0.0).collect();
    if let Some(&m) = massless.iter().find(|&&m| (0..n).any(|j| c[(m, j)] != 0.0)) {
        let names: Vec<&str> = system.nodes.iter().filter(|x| x.dof == m).map(|x| x.name.as_str()).collect();
        return Err(format!(
            "damping (a damped shaft, coupling or damper, or absolute damping) acts on the massless node '{}': \
             its dynamics are first-order, which the damped-mode analysis does not cover",
            names.join("', '")
        ));
    }
    let cond = condense(system, &k).map_err(|e| e.to_string())?;
    let r = &cond.r;
    let nr = r.len();
    let mut a = Mat::<f64>::zeros(2 * nr, 2 * nr);
    for i in 0..nr {
        a[(i, nr + i)] = 1.0;
        let ji = system.inertia[r[i]];
        for j in 0..nr {
            a[(nr + i, j)] = -cond.k[(i, j)] / ji;
            a[(nr + i, nr + j)] = -c[(r[i], r[j])] / ji;
        }
    }
    let eig = a.eigenvalues().map_err(|e| format!("eigen solver failed: {e:?}"))?;
    let two_pi = 2.0 * std::f64::consts::PI;
    // Rigid-body modes give s = 0 (twice); rounding scatters those roots to ~sqrt(eps) of the largest.
    let scale = eig.iter().map(|s| s.norm()).fold(0.0, f64::max);
    let roots = eig.iter().filter(|s| s.norm() > 1e-6 * scale);
    // Passive elements give Re s <= 0: a positive real part is the eigen solver's rounding (it showed as
    // zeta = -3.5e-13), so the ratio is clamped at 0.
    let mut oscillatory: Vec<DampedEigen> = roots
        .clone()
        .filter(|s| s.im > 1e-9 * s.norm())
        .map(|s| DampedEigen {
            natural_hz: s.norm() / two_pi,
            damped_hz: s.im / two_pi,
            ratio: (-s.re / s.norm()).max(0.0),
        })
        .collect();
    oscillatory.sort_by(|a, b| a.natural_hz.total_cmp(&b.natural_hz));
    let mut real: Vec<f64> = roots.filter(|s| s.im.abs() <= 1e-9 * s.norm()).map(|s| s.re).collect();
    real.sort_by(f64::total_cmp);
    Ok(DampedRoots { oscillatory, real })
}

/// Attaches damped roots to the elastic modes. With as many oscillatory roots as elastic modes (the
/// usual case) they pair in ascending order. Otherwise each mode takes the unused oscillatory root nearest
/// in natural frequency within a factor of 2; a mode left without one is overdamped: it takes the pair of
/// real roots s1, s2 whose sqrt(s1 s2) is nearest its frequency, reports damped frequency 0 and
/// zeta = -(s1 + s2) / (2 sqrt(s1 s2)) (> 1). `elastic_total` is the number of elastic modes of the whole
/// system (the list may be truncated).
pub fn assign(modes: &mut [Mode], roots: &DampedRoots, elastic_total: usize) {
    let eigs = &roots.oscillatory;
    let elastic: Vec<usize> = (0..modes.len()).filter(|&i| !modes[i].rigid_body).collect();
    if eigs.len() == elastic_total {
        for (&i, e) in elastic.iter().zip(eigs) {
            modes[i].damped_frequency_hz = Some(e.damped_hz);
            modes[i].damping_ratio = Some(e.ratio);
        }
        return;
    }
    let two_pi = 2.0 * std::f64::consts::PI;
    let mut used = vec![false; eigs.len()];
    let mut used_real = vec![false; roots.real.len()];
    for &i in &elastic {
        let f = modes[i].frequency_hz;
        let best = (0..eigs.len())
            .filter(|&j| !used[j])
            .map(|j| (j, (eigs[j].natural_hz / f).ln().abs()))
            .filter(|&(_, d)| d < 2f64.ln())
            .min_by(|a, b| a.1.total_cmp(&b.1));
        if let Some((j, _)) = best {
            used[j] = true;
            modes[i].damped_frequency_hz = Some(eigs[j].damped_hz);
            modes[i].damping_ratio = Some(eigs[j].ratio);
            continue;
        }
        modes[i].damped_frequency_hz = Some(0.0);
        let w = two_pi * f;
        let r = &roots.real;
        let mut pair: Option<(usize, usize, f64)> = None;
        for a in 0..r.len() {
            for b in a + 1..r.len() {
                if used_real[a] || used_real[b] {
                    continue;
                }
                let d = ((r[a] * r[b]).sqrt() / w).ln().abs();
                if pair.is_none_or(|p| d < p.2) {
                    pair = Some((a, b, d));
                }
            }
        }
        if let Some((a, b, _)) = pair {
            used_real[a] = true;
            used_real[b] = true;
            let wn = (r[a] * r[b]).sqrt();
            modes[i].damping_ratio = Some(-(r[a] + r[b]) / (2.0 * wn));
        }
    }
}
