//! The journal's path in its bearing over the cycle: Booker's quasi-static mobility method.
//!
//! d eps/dt = nu(eps, W(t)) + w_bar z x eps (w_bar = w / 2: journal at the crank speed, bearing fixed), with nu
//! the squeeze velocity at which the film carries the load (`short::squeeze_for_load`, or with the FD
//! table's K for the table model); for the mobility model the balance is explicit
//! (`finite::rate_for_load`). The peak pressure is the short bearing's at the orbit's eccentricity and
//! load (the mobility model has no pressure field), or the table's. Classical RK4 in the crank
//! angle, each step two load samples (1 deg with the loads at 0.5 deg), cycle after cycle from the last
//! state until the start of a cycle repeats to [`PERIODIC_TOLERANCE`].

use super::short::{k_vector, peak_pressure, Inversion};
use super::table::ImpedanceTable;
use crate::model::bearing::{BearingModel, MainBearing};

/// Periodicity: the start of two successive cycles agree to this, in units of the radial clearance.
pub const PERIODIC_TOLERANCE: f64 = 1e-6;
/// Most cycles integrated before the orbit is reported as not periodic.
pub const MAX_CYCLES: usize = 60;
/// Largest eccentricity the integration lets the journal reach (the film is then 0.1 % of the clearance);
/// beyond it the short-bearing film cannot carry the load.
pub const MAX_ECCENTRICITY: f64 = 0.999;

/// One bearing's periodic orbit over a cycle.
#[derive(Clone, Debug, PartialEq)]
pub struct Orbit {
    /// eps at every second load sample's crank angle (units of the radial clearance, block frame).
    pub eps: Vec<[f64; 2]>,
    /// Peak film pressure at each sample, Pa.
    pub peak_pressure: Vec<f64>,
    /// Cycles integrated.
    pub cycles: usize,
    /// Whether the start of the last two cycles agreed to [`PERIODIC_TOLERANCE`].
    pub periodic: bool,
    /// Whether the journal reached [`MAX_ECCENTRICITY`] (and was held there).
    pub touched: bool,
}

/// The periodic orbit of `bearing` under `loads` (N, block frame, equally spaced over `cycle` rad of crank
/// angle; an even number) at crank speed `omega` (rad/s), from `start`. The orbit is reported at every
/// second load sample (the integration's steps; the samples between are its half steps). `table` is the
/// bearing's impedance table for the table model (ignored by the others).
///
/// # Panics
/// For the table model without a table.
pub fn periodic_orbit(
    bearing: &MainBearing,
    loads: &[[f64; 2]],
    cycle: f64,
    omega: f64,
    start: [f64; 2],
    table: Option<&ImpedanceTable>,
) -> Orbit {
    let r = bearing.diameter / 2.0;
    let scale = bearing.film_scale();
    let w_bar = 0.5 * omega;
    let n = loads.len();
    // Steps span two samples; the middle sample is the RK4 half step.
    let h = 2.0 * cycle / n as f64 / omega;
    let mut guess = Inversion::new(0.0);
    let mut touched = false;
    // With a groove the lands carry the load side by side: one land's film, times their number.
    let (b, psi) = (bearing.land_l_over_d(), 2.0 * bearing.clearance / bearing.diameter);
    let k = bearing.lands() as f64 * bearing.land_length() * bearing.diameter * bearing.viscosity / (psi * psi);
    let film = super::finite::Film::new(b);
    // d eps / dt, and the squeeze velocity nu that carries the load (short and table models; the mobility
    // model's balance is explicit and has none).
    let rate = |e: [f64; 2], w: [f64; 2], guess: &mut Inversion| match bearing.model {
        BearingModel::Short => {
            let nu = guess.squeeze(&k_vector, e, w, scale);
            ([nu[0] - w_bar * e[1], nu[1] + w_bar * e[0]], Some(nu))
        }
        BearingModel::Mobility => (film.rate_for_load(e, w, omega, k), None),
        BearingModel::Table => {
            let t = table.expect("the table model has its table");
            let at = t.at(e[0], e[1]);
            let nu = guess.squeeze(&|_, _, p| at.k_vector(p), e, w, scale);
            ([nu[0] - w_bar * e[1], nu[1] + w_bar * e[0]], Some(nu))
        }
    };
    let mut eps = start;
    let mut path = Vec::with_capacity(n / 2);
    // The squeeze at each step's start (the first RK4 stage: the path's point under its own load).
    let mut squeeze: Vec<Option<[f64; 2]>> = Vec::with_capacity(n / 2);
    let mut cycles = 0;
    let mut periodic = false;
    while cycles < MAX_CYCLES {
        let first = eps;
        path.clear();
        squeeze.clear();
        for k in 0..n / 2 {
            path.push(eps);
            let (w0, w1, w2) = (loads[2 * k], loads[2 * k + 1], loads[(2 * k + 2) % n]);
            let (k1, nu) = rate(eps, w0, &mut guess);
            squeeze.push(nu);
            let k2 = rate(add(eps, k1, h / 2.0), w1, &mut guess).0;
            let k3 = rate(add(eps, k2, h / 2.0), w1, &mut guess).0;
            let k4 = rate(add(eps, k3, h), w2, &mut guess).0;
            let next = [
                eps[0] + h / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
                eps[1] + h / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]),
            ];
            let size = (next[0] * next[0] + next[1] * next[1]).sqrt();
            eps = if size > MAX_ECCENTRICITY {
                touched = true;
                [next[0] * MAX_ECCENTRICITY / size, next[1] * MAX_ECCENTRICITY / size]
            } else {
                next
            };
        }
        cycles += 1;
        if (eps[0] - first[0]).hypot(eps[1] - first[1]) < PERIODIC_TOLERANCE {
            periodic = true;
            break;
        }
    }
    let pressure = path
        .iter()
        .enumerate()
        .map(|(k, &e)| match (bearing.model, table) {
            (BearingModel::Table, Some(t)) => {
                let nu = squeeze[k].expect("the table model's squeeze");
                let size = nu[0].hypot(nu[1]);
                let p = if size > 0.0 { t.peak(e[0], e[1], nu[1].atan2(nu[0])) } else { 0.0 };
                bearing.viscosity * size * (r / bearing.clearance).powi(2) * p
            }
            _ => {
                let nu = squeeze[k].unwrap_or_else(|| guess.squeeze(&k_vector, e, loads[2 * k], scale));
                peak_pressure(e, nu, bearing.viscosity, bearing.land_length(), bearing.clearance)
            }
        })
        .collect();
    Orbit { eps: path, peak_pressure: pressure, cycles, periodic, touched }
}

/// The RK4 stage point a + t b, held inside [`MAX_ECCENTRICITY`] as the steps are: near the wall the film's
/// rate is steep and a stage may overshoot where no film exists (eps >= 1).
fn add(a: [f64; 2], b: [f64; 2], t: f64) -> [f64; 2] {
    let p = [a[0] + t * b[0], a[1] + t * b[1]];
    let size2 = p[0] * p[0] + p[1] * p[1];
    if size2 > MAX_ECCENTRICITY * MAX_ECCENTRICITY {
        let scale = MAX_ECCENTRICITY / size2.sqrt();
        [p[0] * scale, p[1] * scale]
    } else {
        p
    }
}
