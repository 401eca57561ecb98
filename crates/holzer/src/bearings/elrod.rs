//! The steadily loaded journal bearing by finite differences with mass-conserving (JFO) cavitation:
//! the journal turning in a fixed bearing fed by an axial groove at any angle, the film's pressure and,
//! where it has ruptured, its fill fraction (Jakobsson-Floberg-Olsson, solved as Elrod and Adams's
//! p-theta problem with the Gauss-Seidel iteration of Ausas, Jai and Buscaglia 2009).
//!
//! Why beside [`super::reynolds`]: the Reynolds condition (P >= 0) lets the film re-form wherever the
//! pressure would rise, creating oil it never had; JFO carries the ruptured film's content theta H with
//! the surfaces (Couette flow at half the surface speed, no pressure flow) and re-forms it only where
//! that content fills the gap. Where the groove sits at the thickest film (Raimondi and Boyd's case) the
//! two agree; with the groove in the converging half they do not: the Reynolds solution builds a pressure
//! hump between the cavity and the groove that JFO does not. Why not in the impedance table: the table
//! holds a film that responds at once to the journal's state (eccentricity and squeeze), while a JFO film's
//! cavity holds what it carried from earlier: it has no value without its history, so the table and the
//! orbit keep the Reynolds condition (docs/bearings.md).
//!
//! Frame and scales as [`super::reynolds`] with the [`super::reynolds::Drive::Rotation`] drive: theta from
//! the thinnest film in the direction of rotation, H = 1 - eps cos(theta), p = mu w (R/C)^2 P, and per cell
//!
//!   d/dtheta(H^3 dP/dtheta) + (R/L)^2 d/dzeta(H^3 dP/dzeta) = 6 d(f H)/dtheta,
//!
//! with f = 1 where P > 0 and P = 0 where f < 1. The Couette flux through a cell face is 6 f H with H at
//! the face and f from the cell upstream (so the full film's Couette term is central, the cavity's content
//! is carried downstream; the tests state the order), the pressure terms as the Reynolds solver's. The groove (one node column over the whole length) holds P =
//! the supply pressure and a full film; the ends P = 0.

use std::f64::consts::PI;

use super::reynolds::Grid;

/// How the film cavitates.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Cavitation {
    /// The Reynolds (Swift-Stieber) condition: P >= 0 everywhere, the film full (projected SOR).
    #[default]
    Reynolds,
    /// Jakobsson-Floberg-Olsson: mass-conserving rupture and re-formation (Elrod-Adams p-theta).
    Jfo,
}

/// An axial supply groove.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SupplyGroove {
    /// Its angle from the thinnest film, in the direction of rotation, rad.
    pub angle: f64,
    /// Its pressure in units of mu w (R/C)^2 (0: ambient).
    pub pressure: f64,
}

/// A steady film with its fill.
#[derive(Clone, Debug, PartialEq)]
pub struct SteadyFilm {
    /// K = (R/L)^2 int int P n (x along the line of centres toward the thinnest film, y a quarter turn on in
    /// the direction of rotation), over the whole length: the film's force on the journal is
    /// -(mu w R L^3 / C^2) K, as [`super::reynolds::Film::force`] with w for |nu|.
    pub force: [f64; 2],
    /// Largest P.
    pub peak: f64,
    /// Iterations used.
    pub iterations: usize,
    /// P at the nodes, theta-major over the half-length (end first, mid-plane last).
    pub pressure: Vec<f64>,
    /// The fill fraction f (1 in the full film), as `pressure`.
    pub fill: Vec<f64>,
    /// The oil the groove gives the film, in units of w R C L (a centred full film carries 1/2 around):
    /// the net flow out of its node column.
    pub groove_flow: f64,
    /// The oil that leaves at both ends, same units: in a steady film equal to [`SteadyFilm::groove_flow`]
    /// when the cavitation conserves mass.
    pub side_leakage: f64,
}

/// Solves the steady film of a journal at eccentricity `eps` (0 <= eps < 1), width ratio `l_over_d`,
/// fed by `groove`, cavitating as `cavitation` says.
///
/// # Panics
/// Never for the arguments documented.
pub fn solve_steady(eps: f64, l_over_d: f64, groove: SupplyGroove, cavitation: Cavitation, grid: &Grid) -> SteadyFilm {
    let (nt, nz) = (grid.theta.max(8), grid.zeta.max(2));
    let dt = 2.0 * PI / nt as f64;
    let dz = 0.5 / nz as f64;
    let ratio = 1.0 / (2.0 * l_over_d);
    let theta = |i: usize| i as f64 * dt;
    let h_at = |t: f64| 1.0 - eps * t.cos();
    let h: Vec<f64> = (0..nt).map(|i| h_at(theta(i))).collect();
    // The film at the faces i + 1/2: the Couette flux through a face is 6 f H there, f from upstream.
    let h_face: Vec<f64> = (0..nt).map(|i| h_at(theta(i) + 0.5 * dt)).collect();
    let h3_face: Vec<f64> = h_face.iter().map(|x| x.powi(3)).collect();
    let (ax, az) = (1.0 / (dt * dt), ratio * ratio / (dz * dz));
    let couette = 6.0 / dt;
    let g = ((groove.angle / dt).round() as i64).rem_euclid(nt as i64) as usize;
    let mut p = vec![0.0; nt * nz];
    let mut fill = vec![1.0; nt * nz];
    for j in 0..nz {
        p[g * nz + j] = groove.pressure;
    }
    let omega = (2.0 / (1.0 + (PI / nt.max(2 * nz) as f64).sin())).clamp(1.0, 1.9);
    let mut iterations = 0;
    for it in 0..grid.max_iterations {
        iterations = it + 1;
        let (mut change, mut largest) = (0.0_f64, 0.0_f64);
        // From the groove in the direction of rotation, so that the upwind content travels in one sweep.
        for step in 1..nt {
            let i = (g + step) % nt;
            let (e, w) = ((i + 1) % nt, (i + nt - 1) % nt);
            let (ce, cw) = (ax * h3_face[i], ax * h3_face[w]);
            let cz = az * h[i].powi(3);
            for j in 0..nz {
                let (south, cs) = if j == 0 { (0.0, 2.0 * cz) } else { (p[i * nz + j - 1], cz) };
                let (north, cn) = if j == nz - 1 { (0.0, 0.0) } else { (p[i * nz + j + 1], cz) };
                let around = ce * p[e * nz + j] + cw * p[w * nz + j] + cs * south + cn * north;
                let diag = ce + cw + cs + cn;
                let upstream = couette * fill[w * nz + j] * h_face[w];
                let (old_p, old_f) = (p[i * nz + j], fill[i * nz + j]);
                // Full film: the pressure that balances the flows (over-relaxed).
                let full = (around - couette * h_face[i] + upstream) / diag;
                let trial = old_p + omega * (full - old_p);
                let (new_p, new_f) = if trial >= 0.0 || cavitation == Cavitation::Reynolds {
                    (trial.max(0.0), 1.0)
                } else {
                    // Ruptured: P = 0, and the content that balances the flows.
                    (0.0, ((upstream + around) / (couette * h_face[i])).clamp(0.0, 1.0))
                };
                change = change.max((new_p - old_p).abs()).max((new_f - old_f).abs() * largest.max(1e-3));
                largest = largest.max(new_p);
                p[i * nz + j] = new_p;
                fill[i * nz + j] = new_f;
            }
        }
        if it > 0 && change <= grid.tolerance * largest.max(1e-12) {
            break;
        }
    }
    let mut force = [0.0; 2];
    let mut peak = 0.0_f64;
    for i in 0..nt {
        let (s, c) = theta(i).sin_cos();
        let column: f64 = (0..nz).map(|j| p[i * nz + j]).sum::<f64>() * dz * 2.0;
        force[0] += column * c * dt;
        force[1] += column * s * dt;
        peak = peak.max(p[i * nz + nz - 1]);
    }
    let (groove_flow, side_leakage) = flows(&p, &fill, (&h, &h_face), g, (nt, nz), (dt, dz, ratio));
    let scale = ratio * ratio;
    SteadyFilm {
        force: [force[0] * scale, force[1] * scale],
        peak,
        iterations,
        pressure: p,
        fill,
        groove_flow,
        side_leakage,
    }
}

/// The groove's net outflow and the leakage at both ends, in units of w R C L, from the scheme's discrete
/// fluxes. Per unit length the circumferential flow through face i + 1/2 is (w R C / 12) m with
/// m = 6 f_i H_{i+1/2} - H^3 dP/dtheta; through an end, per unit of circumference, (w R^2 C / 12 L) H^3 (-dP/dzeta).
/// The film is even in zeta: one half's sums, doubled.
fn flows(
    p: &[f64],
    fill: &[f64],
    (h, h_face): (&[f64], &[f64]),
    g: usize,
    (nt, nz): (usize, usize),
    (dt, dz, ratio): (f64, f64, f64),
) -> (f64, f64) {
    let m = |i: usize, j: usize| {
        let e = (i + 1) % nt;
        6.0 * fill[i * nz + j] * h_face[i] - h_face[i].powi(3) * (p[e * nz + j] - p[i * nz + j]) / dt
    };
    let w = (g + nt - 1) % nt;
    let groove: f64 = (0..nz).map(|j| (m(g, j) - m(w, j)) * dz).sum();
    // P = 0 half a cell outside the end: -dP/dzeta = 2 P_0 / dz.
    let end: f64 = (0..nt).filter(|&i| i != g).map(|i| ratio * ratio * h[i].powi(3) * 2.0 * p[i * nz] / dz * dt).sum();
    (2.0 * groove / 12.0, 2.0 * end / 12.0)
}
