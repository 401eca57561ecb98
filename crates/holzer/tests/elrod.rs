//! Mass-conserving (JFO) cavitation in the steady FD film (`bearings::elrod`, issue 11): against the long
//! bearing's JFO and Reynolds solutions found independently (quadrature and root finding), mass
//! conservation of the discrete flows, agreement with the Reynolds condition where the groove is at the
//! thickest film, and the grid order.

use std::f64::consts::PI;

use holzer::bearings::elrod::{solve_steady, Cavitation, SteadyFilm, SupplyGroove};
use holzer::bearings::reynolds::{self, Drive, Grid};

fn grid(theta: usize, zeta: usize) -> Grid {
    Grid { theta, zeta, tolerance: 1e-10, max_iterations: 200_000 }
}

/// int_a^b f by composite Simpson, 4000 intervals (smooth integrands: error far below the 1 % compared).
fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    let n = 4000;
    let dx = (b - a) / n as f64;
    let mut s = f(a) + f(b);
    for k in 1..n {
        s += f(a + k as f64 * dx) * if k % 2 == 1 { 4.0 } else { 2.0 };
    }
    s * dx / 3.0
}

/// The root of `f` on [lo, hi] by bisection (f changes sign there).
fn bisect(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    let rising = f(lo) < 0.0;
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if (f(mid) < 0.0) == rising {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The long bearing (no axial flow) fed at ambient pressure by a groove at `g` (rad from the thinnest film,
/// in the converging half pi < g < 2 pi), turning steadily: H^3 P' = 6 (H - H*) in the full film.
/// From the groove the film is full to its rupture theta_r past the thinnest film, where P = P' = 0
/// (H* = H(theta_r)); both cavitation models agree on that region. Then:
/// - JFO: the ruptured film carries f H = H(theta_r); it fills the gap again only where H falls to H(theta_r),
///   which lies past the groove when H(g) > H(theta_r): no pressure from the rupture to the groove.
/// - Reynolds (P >= 0 only): P may vanish only where the gap diverges, so a second full region starts at
///   theta_a in the diverging half with P = P' = 0 (H* = H(theta_a)) and ends at the groove, P = 0:
///   int_{theta_a}^{g} (H - H(theta_a)) / H^3 = 0. A pressure hump the film had no oil for.
/// Returns P at `thetas` for (JFO, Reynolds).
fn long_bearing(eps: f64, g: f64, thetas: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let h = |t: f64| 1.0 - eps * t.cos();
    let lift = |a: f64, b: f64, hs: f64| simpson(|x| 6.0 * (h(x) - hs) / h(x).powi(3), a, b);
    // Rupture: the full film from g returns to zero pressure with zero slope at theta_r in (2 pi, 3 pi).
    let tr = bisect(|t| lift(g, t, h(t)), 2.0 * PI + 1e-6, 3.0 * PI - 1e-6);
    assert!(h(g) > h(tr), "the JFO film must not re-form before the groove in this case");
    // Reynolds' second region: theta_a in (theta_r - 2 pi, pi).
    let ta = bisect(|t| lift(t, g, h(t)), tr - 2.0 * PI + 1e-6, PI - 1e-6);
    let unwrap = |t: f64, from: f64| from + (t - from).rem_euclid(2.0 * PI);
    let jfo: Vec<f64> = thetas
        .iter()
        .map(|&t| {
            let u = unwrap(t, g);
            if u <= tr {
                lift(g, u, h(tr)).max(0.0)
            } else {
                0.0
            }
        })
        .collect();
    let rey: Vec<f64> = thetas
        .iter()
        .zip(&jfo)
        .map(|(&t, &p)| {
            let u = unwrap(t, ta);
            if u <= g {
                lift(ta, u, h(ta)).max(0.0)
            } else {
                p
            }
        })
        .collect();
    (jfo, rey)
}

fn mid_plane(f: &SteadyFilm, nt: usize, nz: usize) -> Vec<f64> {
    (0..nt).map(|i| f.pressure[i * nz + nz - 1]).collect()
}

/// At L/D = 8 the mid-plane is the long bearing's: with the groove 90 deg before the thinnest film
/// (eps 0.6), the JFO solver's mid-plane P equals the long bearing's JFO solution, and the same solver
/// with the Reynolds condition the long bearing's Reynolds solution with its hump, within 0.2 % of the
/// peak at every node (measured 0.008 %: the grid's error and the ends' reach at L/D 8); the JFO film has
/// no pressure between the thickest film and the groove and is partly filled there (f = H(theta_r) / H),
/// the Reynolds one builds a hump of 13 % of the peak there.
#[test]
fn long_bearing_fed_in_the_converging_half_jfo_and_reynolds() {
    let (eps, g, nt, nz) = (0.6, 1.5 * PI, 360, 40);
    let thetas: Vec<f64> = (0..nt).map(|i| 2.0 * PI * i as f64 / nt as f64).collect();
    let (p_jfo, p_rey) = long_bearing(eps, g, &thetas);
    let groove = SupplyGroove { angle: g, pressure: 0.0 };
    let jfo = solve_steady(eps, 8.0, groove, Cavitation::Jfo, &grid(nt, nz));
    let rey = solve_steady(eps, 8.0, groove, Cavitation::Reynolds, &grid(nt, nz));
    let peak = p_jfo.iter().fold(0.0_f64, |m, v| m.max(*v));
    for (name, film, want) in [("JFO", &jfo, &p_jfo), ("Reynolds", &rey, &p_rey)] {
        let mid = mid_plane(film, nt, nz);
        let worst = mid.iter().zip(want.iter()).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(worst < 0.002 * peak, "{name}: worst {worst} of peak {peak}");
    }
    // Between the thickest film and the groove (180 .. 260 deg): JFO empty and partly filled, Reynolds
    // with its hump.
    let hump = (180..260).map(|d| p_rey[d * nt / 360]).fold(0.0, f64::max);
    assert!(hump > 0.1 * peak, "the Reynolds hump {hump} of {peak}");
    for d in 180..260 {
        let i = d * nt / 360;
        assert!(jfo.pressure[i * nz + nz - 1] == 0.0 && jfo.fill[i * nz + nz - 1] < 0.95, "{d} deg");
        assert!(rey.pressure[i * nz + nz - 1] > 0.0, "{d} deg");
    }
}

/// Mass: in a steady film the oil the groove gives equals what leaks at the ends. The JFO film conserves
/// it (1e-6 of the flow: the iteration's tolerance); the Reynolds condition does not where its film
/// re-forms before the groove (it creates oil: the groove gives less than leaks, by percent).
#[test]
fn the_jfo_film_conserves_mass() {
    for (eps, deg) in [(0.7, 270.0), (0.5, 200.0), (0.8, 300.0)] {
        let groove = SupplyGroove { angle: f64::to_radians(deg), pressure: 0.0 };
        let f = solve_steady(eps, 1.0, groove, Cavitation::Jfo, &grid(120, 20));
        assert!(f.groove_flow > 0.0);
        assert!((f.groove_flow - f.side_leakage).abs() < 1e-6 * f.groove_flow, "eps {eps}, {deg} deg: {f:?}");
    }
    let groove = SupplyGroove { angle: 1.5 * PI, pressure: 0.0 };
    let r = solve_steady(0.7, 1.0, groove, Cavitation::Reynolds, &grid(120, 20));
    assert!(r.side_leakage > 1.02 * r.groove_flow, "{} vs {}", r.side_leakage, r.groove_flow);
}

/// With the groove at the thickest film (Raimondi and Boyd's case) the ruptured film reaches the groove
/// still partly empty, so JFO and the Reynolds condition give the same film: the JFO force equals the
/// Reynolds one of the same scheme (1e-9, the iteration), and that of `reynolds::solve` (its own stencil
/// and iteration) within 1e-3 (measured 3e-5). A supply pressure feeds more oil.
#[test]
fn at_the_thickest_film_jfo_is_the_reynolds_condition() {
    for (eps, ld) in [(0.4, 1.0), (0.8, 0.5)] {
        let groove = SupplyGroove { angle: PI, pressure: 0.0 };
        let g = grid(240, 30);
        let jfo = solve_steady(eps, ld, groove, Cavitation::Jfo, &g);
        let rey = solve_steady(eps, ld, groove, Cavitation::Reynolds, &g);
        let central = reynolds::solve(eps, ld, Drive::Rotation, &g, true, None);
        let size = |k: [f64; 2]| k[0].hypot(k[1]);
        assert!((size(jfo.force) / size(rey.force) - 1.0).abs() < 1e-9, "{:?} vs {:?}", jfo.force, rey.force);
        assert!((size(jfo.force) / size(central.force) - 1.0).abs() < 1e-3, "{:?} vs {:?}", jfo.force, central.force);
        let fed = solve_steady(eps, ld, SupplyGroove { angle: PI, pressure: 0.2 }, Cavitation::Jfo, &g);
        assert!(fed.groove_flow > jfo.groove_flow);
    }
}

/// Grid convergence of the JFO film's load (L/D 1, eps 0.7, groove at 270 deg), 60 -> 120 -> 240 nodes
/// around: the observed order log2(|F60 - F120| / |F120 - F240|) lies between 0.7 and 2.5 (measured
/// 1.3: second order in the full film, less at the cavity's edges, where the fill is carried upstream).
#[test]
fn jfo_grid_order() {
    let groove = SupplyGroove { angle: 1.5 * PI, pressure: 0.0 };
    let load = |n: usize| {
        let f = solve_steady(0.7, 1.0, groove, Cavitation::Jfo, &grid(n, 20));
        f.force[0].hypot(f.force[1])
    };
    let (a, b, c) = (load(60), load(120), load(240));
    let order = ((a - b).abs() / (b - c).abs()).log2();
    assert!((0.7..2.5).contains(&order), "order {order}: {a} {b} {c}");
}
