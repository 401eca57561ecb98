//! Main bearings (issue 11, first layers): crank-mechanism forces, the static load split, the short-bearing
//! film against quadrature and the Ocvirk closed form, and the mobility orbit against the steady solutions.

use std::f64::consts::PI;

use holzer::bearings::{self, loads, orbit, short, BearingOptions};
use holzer::excitation::ExcitationOptions;
use holzer::model::bearing::{BearingModel, MainBearing};
use holzer::Model;

fn inline_four() -> Model {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/inline-four.toml");
    Model::from_toml(&std::fs::read_to_string(path).unwrap(), path).unwrap()
}

/// K by composite Simpson over the active half circle (nu_hat . n > 0), 20,000 intervals: the integrand is
/// smooth there, so the error is ~h^4 max|f''''| / 180 < 1e-11 for eps <= 0.9.
fn k_quadrature(x: f64, y: f64, psi: f64) -> [f64; 2] {
    let n = 20_000;
    let (a, b) = (psi - PI / 2.0, psi + PI / 2.0);
    let h = (b - a) / n as f64;
    let mut k = [0.0; 2];
    for i in 0..=n {
        let t = a + i as f64 * h;
        let w = if i == 0 || i == n {
            1.0
        } else if i % 2 == 1 {
            4.0
        } else {
            2.0
        };
        let (s, c) = t.sin_cos();
        let f = (psi.cos() * c + psi.sin() * s) / (1.0 - x * c - y * s).powi(3);
        k[0] += w * f * c;
        k[1] += w * f * s;
    }
    [k[0] * h / 3.0, k[1] * h / 3.0]
}

#[test]
fn short_bearing_closed_form_equals_quadrature() {
    let mut seed = 7u64;
    let mut rand = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    for _ in 0..200 {
        let (e, th, psi) = (0.9 * rand(), 2.0 * PI * rand(), 2.0 * PI * rand());
        let (x, y) = (e * th.cos(), e * th.sin());
        let closed = short::k_vector(x, y, psi);
        let quad = k_quadrature(x, y, psi);
        let size = quad[0].hypot(quad[1]);
        assert!(
            (closed[0] - quad[0]).hypot(closed[1] - quad[1]) <= 1e-9 * size,
            "{closed:?} vs {quad:?} at {x},{y},{psi}"
        );
    }
}

/// Journal at rest at eps in a fixed bearing, turning at w: nu = -(w/2) z x eps. Load capacity and attitude in
/// units of mu w R L^3 / C^2 against Ocvirk's W = eps sqrt(16 eps^2 + pi^2 (1 - eps^2)) / (4 (1 - eps^2)^2),
/// tan beta = pi sqrt(1 - eps^2) / (4 eps), and the notes' quadrature table (0.750381 at eps 0.5).
#[test]
fn steady_ocvirk_load_and_attitude() {
    for (eps, table) in [(0.1, 0.080383), (0.5, 0.750381), (0.7, 2.414048), (0.9, 24.006143), (0.95, 98.049861)] {
        let e = [eps, 0.0];
        let nu: [f64; 2] = [0.0, -0.5 * eps]; // w = 1: -(1/2) z x (eps, 0) = (0, -eps/2)
        let psi = nu[1].atan2(nu[0]);
        let k = short::k_vector(e[0], e[1], psi);
        let f = [-0.5 * eps * k[0], -0.5 * eps * k[1]];
        let w = eps * (16.0 * eps * eps + PI * PI * (1.0 - eps * eps)).sqrt() / (4.0 * (1.0 - eps * eps).powi(2));
        let size = f[0].hypot(f[1]);
        assert!((size - w).abs() <= 1e-10 * w, "eps {eps}: {size} vs {w}");
        assert!((size - table).abs() <= 1e-6 * table, "eps {eps}: {size} vs table {table}");
        // The load is -F; the attitude is the angle between the load and the line of centres.
        let load = [-f[0], -f[1]];
        let beta = load[1].atan2(load[0]).abs();
        let exact = (PI * (1.0 - eps * eps).sqrt() / (4.0 * eps)).atan();
        assert!((beta - exact).abs() < 1e-10, "eps {eps}: attitude {beta} vs {exact}");
    }
}

#[test]
fn the_squeeze_found_for_a_load_carries_it() {
    let scale = 2.5;
    let mut guess = 0.0;
    for (eps, w) in [([0.3, 0.1], [1000.0, -200.0]), ([-0.6, 0.5], [-50.0, 4000.0]), ([0.0, 0.0], [0.0, 7.0])] {
        let nu = short::squeeze_for_load(eps, w, scale, &mut guess);
        let k = short::k_vector(eps[0], eps[1], nu[1].atan2(nu[0]));
        let size = nu[0].hypot(nu[1]);
        let film = [-scale * size * k[0], -scale * size * k[1]];
        let wn = w[0].hypot(w[1]);
        assert!((film[0] + w[0]).hypot(film[1] + w[1]) <= 1e-9 * wn, "{film:?} vs {w:?}");
    }
}

fn bearing() -> MainBearing {
    MainBearing {
        name: "b".into(),
        journal: 0,
        diameter: 0.08,
        length: 0.025,
        clearance: 40e-6,
        viscosity: 0.01,
        model: BearingModel::Short,
        groove: holzer::model::bearing::Groove::None,
        table: None,
        span: None,
    }
}

/// Ocvirk's eccentricity for a steady load: the root of W(eps) = load / (mu w R L^3 / C^2).
fn ocvirk_eps(load: f64, b: &MainBearing, omega: f64) -> f64 {
    let unit = b.viscosity * omega * (b.diameter / 2.0) * b.length.powi(3) / b.clearance.powi(2);
    let target = load / unit;
    let w = |e: f64| e * (16.0 * e * e + PI * PI * (1.0 - e * e)).sqrt() / (4.0 * (1.0 - e * e).powi(2));
    let (mut lo, mut hi) = (0.0, 0.999_999);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if w(mid) < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn a_constant_load_gives_the_steady_ocvirk_point() {
    let b = bearing();
    let omega = 200.0;
    let loads = vec![[-3000.0, 0.0]; 1440];
    let o = orbit::periodic_orbit(&b, &loads, 4.0 * PI, omega, [0.0, 0.0], None);
    assert!(o.periodic && !o.touched, "{} cycles", o.cycles);
    let exact = ocvirk_eps(3000.0, &b, omega);
    for e in &o.eps {
        assert!((e[0].hypot(e[1]) - exact).abs() < 1e-5, "{} vs {exact}", e[0].hypot(e[1]));
    }
}

/// A load of constant size turning with the journal: in the load's frame the bearing turns at -w, so the
/// journal rests at the steady eccentricity for the same |w| (mirrored attitude): a circular orbit.
#[test]
fn a_load_turning_with_the_journal_gives_a_circular_orbit() {
    let b = bearing();
    let omega = 200.0;
    let n = 1440;
    let loads: Vec<[f64; 2]> = (0..n)
        .map(|i| {
            let phi = 4.0 * PI * i as f64 / n as f64;
            [2000.0 * phi.cos(), 2000.0 * phi.sin()]
        })
        .collect();
    let o = orbit::periodic_orbit(&b, &loads, 4.0 * PI, omega, [0.0, 0.0], None);
    assert!(o.periodic, "{} cycles", o.cycles);
    let exact = ocvirk_eps(2000.0, &b, omega);
    for e in &o.eps {
        assert!((e[0].hypot(e[1]) - exact).abs() < 1e-5, "{} vs {exact}", e[0].hypot(e[1]));
    }
}

/// The tangential part of each pin force times the crank radius is the cylinder's torque (gas and inertia,
/// exact slider crank) at every angle; the mains carry exactly what the throws do.
#[test]
fn pin_forces_give_the_cylinder_torque_and_the_split_sums_to_the_throws() {
    let model = inline_four();
    let e = model.engine.as_ref().unwrap();
    let omega = 2000.0 * holzer::units::RPM_TO_RAD_S;
    let r = e.crank_radius();
    for k in 0..720 {
        let phi = k as f64 * PI / 180.0;
        for j in 0..e.cylinder_count() {
            let f = loads::pin_force(e, j, phi, omega);
            let theta = phi - e.firing_angles()[j];
            let tangential = -f[0] * theta.sin() + f[1] * theta.cos();
            let torque = e.cylinder_torque(j, phi, omega, &ExcitationOptions::default()).unwrap().total();
            assert!((tangential * r - torque).abs() <= 1e-10 * (1.0 + torque.abs()) + 1e-9, "{j} at {k} deg");
        }
    }
    let cycle = loads::cycle_loads(e, omega, 720, bearings::LoadSplit::Static);
    for (i, &phi) in cycle.crank_angle.iter().enumerate() {
        let throws = loads::throw_forces(e, phi, omega);
        for c in 0..2 {
            let mains: f64 = cycle.journals.iter().map(|j| j[i][c]).sum();
            let total: f64 = throws.iter().map(|t| t[c]).sum();
            assert!((mains - total).abs() <= 1e-9 * (1.0 + total.abs()));
        }
    }
}

#[test]
fn main_bearings_of_the_inline_four_over_speeds() {
    let model = inline_four();
    let r = bearings::main_bearings(&model, &BearingOptions::default().speeds_rpm(&[1200.0, 2200.0])).unwrap();
    // The mains of a speed run in parallel: one thread and two give the same report, bit for bit.
    let on = |n: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(n).build().unwrap();
        let options = BearingOptions::default().speeds_rpm(&[1200.0, 2200.0]).cycles(true);
        pool.install(|| bearings::main_bearings(&model, &options).unwrap())
    };
    assert_eq!(on(1), on(2));
    assert_eq!(r.bearings.len(), 5);
    for b in &r.bearings {
        for (k, &e) in b.max_relative_eccentricity.iter().enumerate() {
            assert!(e > 0.0 && e < 1.0, "{}: {e}", b.name);
            assert!((b.min_film_thickness_m[k] - 40e-6 * (1.0 - e)).abs() < 1e-15, "h_min = C (1 - e_max)");
            assert!(b.max_load_n[k] >= b.mean_load_n[k] && b.peak_pressure_pa[k] > 0.0);
        }
    }
    // Symmetric crank (1-3-4-2, equal throws): the first and last mains, the second and fourth, see the same
    // load sizes.
    let (m1, m5) = (&r.bearings[0], &r.bearings[4]);
    assert!((m1.max_load_n[1] - m5.max_load_n[1]).abs() < 1e-6 * m1.max_load_n[1]);
}

/// The largest (nu . n)/(1 - eps . n)^3 over `n` equally spaced angles.
fn scan(eps: [f64; 2], nu: [f64; 2], n: usize) -> f64 {
    (0..n)
        .map(|i| {
            let t = 2.0 * PI * i as f64 / n as f64;
            let s = nu[0] * t.cos() + nu[1] * t.sin();
            if s > 0.0 {
                s / (1.0 - eps[0] * t.cos() - eps[1] * t.sin()).powi(3)
            } else {
                0.0
            }
        })
        .fold(0.0, f64::max)
}

/// The peak film pressure against a brute-force scan of (3/2) mu (L/C)^2 (nu . n)/(1 - eps . n)^3 on 10^6
/// angles (its resolution, 6e-6 rad, bounds the scan's error to ~1e-9 relative).
#[test]
fn peak_pressure_equals_a_dense_scan() {
    for (eps, nu) in [([0.5, 0.2], [1.0, -3.0]), ([-0.8, 0.1], [-2.0, 0.5]), ([0.0, 0.9], [0.3, 0.3])] {
        let (mu, l, c) = (0.01, 0.025, 40e-6);
        let got = short::peak_pressure(eps, nu, mu, l, c);
        let best = scan(eps, nu, 1_000_000);
        let exact = 1.5 * mu * (l / c).powi(2) * best;
        assert!((got - exact).abs() <= 1e-8 * exact && got >= exact * (1.0 - 1e-12), "{got} vs {exact}");
    }
}

/// The same against a scan of 2e5 angles for 300 pseudo-random films up to eps 0.97 (the scan's resolution
/// bounds its own error to ~2e-7 relative at the sharpest peaks; the result is at least the scan's).
#[test]
fn peak_pressure_equals_a_scan_for_many_films() {
    let mut seed = 12345u64;
    let mut next = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    for _ in 0..300 {
        let (r, a) = (0.97 * next().sqrt(), 2.0 * PI * next());
        let eps = [r * a.cos(), r * a.sin()];
        let b = 2.0 * PI * next();
        let size = 10f64.powf(4.0 * next() - 2.0);
        let nu = [size * b.cos(), size * b.sin()];
        let got = short::peak_pressure(eps, nu, 1.0, 1.0, 1.0);
        let scan = 1.5 * scan(eps, nu, 200_000);
        assert!(got >= scan * (1.0 - 1e-12) && got <= scan * (1.0 + 1e-6), "eps {eps:?} nu {nu:?}: {got} vs {scan}");
    }
}

/// Continuous beam on rigid supports, unit load at mid-span: two spans 13/32, 22/32, -3/32 (closed form);
/// four spans against the notes' Euler-Bernoulli values (4 digits given); every column sums to 1.
#[test]
fn continuous_beam_reactions() {
    let two = bearings::beam::continuous_beam_shares(2);
    for (got, exact) in two.iter().map(|r| r[0]).zip([13.0 / 32.0, 22.0 / 32.0, -3.0 / 32.0]) {
        assert!((got - exact).abs() < 1e-12, "{got} vs {exact}");
    }
    let four = bearings::beam::continuous_beam_shares(4);
    let span1 = [0.3996, 0.7277, -0.1607, 0.0402, -0.0067];
    let span2 = [-0.0737, 0.5670, 0.6071, -0.1205, 0.0201];
    for j in 0..5 {
        assert!((four[j][0] - span1[j]).abs() < 6e-5, "R{} = {}", j + 1, four[j][0]);
        assert!((four[j][1] - span2[j]).abs() < 6e-5, "R{} = {}", j + 1, four[j][1]);
    }
    for t in 0..4 {
        assert!(((0..5).map(|j| four[j][t]).sum::<f64>() - 1.0).abs() < 1e-12);
    }
    let model = inline_four();
    let options = BearingOptions::default().speeds_rpm(&[2200.0]).loads(bearings::LoadSplit::Beam);
    let r = bearings::main_bearings(&model, &options).unwrap();
    assert!(r.method.contains("beam") && r.bearings.iter().all(|b| b.max_relative_eccentricity[0] < 1.0));
}

/// Butenschoen's fits against the values the notes computed from MBDyn's formulas (given to 6 decimals, 4 for
/// beta: half a unit of the last decimal).
#[test]
fn butenschoen_fit_values() {
    use holzer::bearings::finite;
    for (b, eps, so_d, beta_deg, so_v_plus, so_v_minus) in [
        (1.0, 0.5, 0.866984, 57.8527, 9.579070, 0.949181),
        (1.0, 0.9, 8.836883, 26.0492, 166.753668, 0.553754),
        (0.5, 0.8, 1.784463, 31.1505, 27.334213, 0.167350),
        (1.0 / 3.0, 0.9, 3.370889, 21.5841, 70.256323, 0.065616),
    ] {
        let (so, beta) = finite::rotation(b, eps);
        assert!((so - so_d).abs() < 6e-7, "So_D({b}, {eps}) = {so}");
        assert!((beta.to_degrees() - beta_deg).abs() < 6e-5, "beta({b}, {eps}) = {}", beta.to_degrees());
        assert!((finite::squeeze(b, eps) - so_v_plus).abs() < 6e-7, "So_V {}", finite::squeeze(b, eps));
        assert!((finite::squeeze(b, -eps) - so_v_minus).abs() < 6e-7, "So_V- {}", finite::squeeze(b, -eps));
    }
}

/// The explicit balance: the film force of the returned motion (rotation part at w_res, squeeze part at the
/// radial rate) is the load; a constant load gives the steady point So_D(eps) B d eta w / psi^2 = |W|.
#[test]
fn finite_bearing_balance_and_steady_point() {
    use holzer::bearings::finite;
    let (b, k, omega) = (0.3, 2.0e5, 200.0);
    for (eps, w) in [([0.4, 0.2], [-3000.0, 500.0]), ([-0.1, 0.7], [800.0, -4000.0])] {
        let rate = finite::rate_for_load(eps, w, omega, k, b);
        let (e, delta) = (eps[0].hypot(eps[1]), eps[1].atan2(eps[0]));
        let (sd, cd) = delta.sin_cos();
        let e_dot = rate[0] * cd + rate[1] * sd;
        let delta_dot = (-rate[0] * sd + rate[1] * cd) / e;
        let w_res = omega - 2.0 * delta_dot;
        let (so_d, beta) = finite::rotation(b, e);
        let f_d = so_d * k * w_res.abs();
        let angle = delta - beta * w_res.signum();
        let f_v = finite::squeeze(b, e.copysign(e_dot)) * k * e_dot;
        let f = [f_d * angle.cos() + f_v * cd, f_d * angle.sin() + f_v * sd];
        assert!((f[0] - w[0]).hypot(f[1] - w[1]) < 1e-9 * w[0].hypot(w[1]), "{f:?} vs {w:?}");
    }
    let mut bearing = bearing();
    bearing.model = BearingModel::Mobility;
    let loads = vec![[-3000.0, 0.0]; 1440];
    let o = orbit::periodic_orbit(&bearing, &loads, 4.0 * PI, omega, [0.0, 0.0], None);
    assert!(o.periodic, "{} cycles", o.cycles);
    let e = o.eps[0][0].hypot(o.eps[0][1]);
    let psi = 2.0 * bearing.clearance / bearing.diameter;
    let kk = bearing.length * bearing.diameter * bearing.viscosity / (psi * psi);
    let (so_d, _) = finite::rotation(bearing.length / bearing.diameter, e);
    assert!((so_d * kk * omega - 3000.0).abs() < 1e-4 * 3000.0, "{}", so_d * kk * omega);
}

#[test]
fn table_model_constant_load_rests_where_the_fd_film_carries_it() {
    // The FD table's orbit under a constant load comes to rest at the eccentricity where the steady FD
    // film (a direct rotation solve there, fine grid) carries the load: within 1.5 % of the load (the
    // table's interpolation and its grid, about 1 %), along the load's line within 1.5 deg.
    use holzer::bearings::reynolds::{solve, Drive, Grid};
    use holzer::bearings::table::{ImpedanceTable, DEFAULT_SIZE};
    let mut b = bearing();
    b.model = BearingModel::Table;
    let ld = b.length / b.diameter;
    let t = ImpedanceTable::build(ld, DEFAULT_SIZE.0, DEFAULT_SIZE.1, &Grid::default());
    let omega = 200.0;
    let loads = vec![[-3000.0, 0.0]; 1440];
    let o = orbit::periodic_orbit(&b, &loads, 4.0 * PI, omega, [0.0, 0.0], Some(&t));
    assert!(o.periodic && !o.touched, "{} cycles", o.cycles);
    let e = o.eps[0];
    let f =
        solve(e[0].hypot(e[1]), ld, Drive::Rotation, &Grid { theta: 240, zeta: 60, ..Grid::default() }, false, None);
    let unit = b.viscosity * omega * (b.diameter / 2.0) * b.length.powi(3) / b.clearance.powi(2);
    let carried = unit * f.force[0].hypot(f.force[1]);
    assert!((carried / 3000.0 - 1.0).abs() < 0.015, "the film at eps {e:?} carries {carried} N");
    // The film pushes the journal back along the load: the force on the journal, turned by the line of
    // centres' angle, is opposite to the load.
    let phi = e[1].atan2(e[0]);
    let angle = f.force[1].atan2(f.force[0]) + phi;
    let miss = ((angle - 0.0 + PI).rem_euclid(2.0 * PI) - PI).abs();
    assert!(miss.to_degrees() < 1.5 || (PI - miss).to_degrees() < 1.5, "film force at {} deg", angle.to_degrees());
}

#[test]
fn table_model_orbits_against_the_short_bearing_and_the_mobility_fits() {
    // Along the inline four's cycle at 2000 rpm (its centre main): with L/D = 0.05 the FD table's orbit
    // is the short bearing's (largest eccentricity within 0.005, measured 0.0007: the FD film tends to
    // the short one, tests/reynolds.rs). At the file's L/D (0.33) the short bearing over-predicts the
    // film's capacity (notes 2.1: 1.1 .. 1.7x at L/D 0.33), and Butenschoen's superposition of rotation
    // and squeeze over-predicts the approaching film by 13 .. 25 % (notes 2.4, against FD): so the
    // eccentricities order short < mobility < table (measured 0.901, 0.910, 0.924), and the mobility
    // model's smallest film exceeds the table's by less than 30 % (measured 18 %).
    use holzer::bearings::reynolds::Grid;
    use holzer::bearings::table::{ImpedanceTable, DEFAULT_SIZE};
    let model = inline_four();
    let engine = model.engine.as_ref().unwrap();
    let omega = 2000.0 * holzer::units::RPM_TO_RAD_S;
    let cycle = holzer::bearings::loads::cycle_loads(engine, omega, 1440, Default::default());
    let loads = &cycle.journals[2];
    let max_e = |b: &MainBearing, t: Option<&ImpedanceTable>| {
        let o = orbit::periodic_orbit(b, loads, engine.cycle_angle(), omega, [0.0, 0.0], t);
        assert!(o.periodic, "{:?}", b.model);
        o.eps.iter().map(|e| e[0].hypot(e[1])).fold(0.0, f64::max)
    };
    let mut narrow = model.main_bearings[2].clone();
    narrow.length = 0.05 * narrow.diameter;
    narrow.viscosity *= 40.0; // the same order of eccentricity with the narrow film
    let t = ImpedanceTable::build(0.05, DEFAULT_SIZE.0, DEFAULT_SIZE.1, &Grid::default());
    let short = max_e(&MainBearing { model: BearingModel::Short, ..narrow.clone() }, None);
    let table = max_e(&MainBearing { model: BearingModel::Table, ..narrow.clone() }, Some(&t));
    assert!((short - table).abs() < 0.005, "L/D 0.05: short {short} vs table {table}");
    let b = model.main_bearings[2].clone();
    let t = ImpedanceTable::build(b.length / b.diameter, DEFAULT_SIZE.0, DEFAULT_SIZE.1, &Grid::default());
    let (s, m, f) = (
        max_e(&MainBearing { model: BearingModel::Short, ..b.clone() }, None),
        max_e(&MainBearing { model: BearingModel::Mobility, ..b.clone() }, None),
        max_e(&MainBearing { model: BearingModel::Table, ..b.clone() }, Some(&t)),
    );
    assert!(s < m && m < f, "short {s}, mobility {m}, table {f}");
    assert!((1.0 - m) / (1.0 - f) < 1.3, "smallest films: mobility {}, table {}", 1.0 - m, 1.0 - f);
}

/// The film's viscosity from Vogel's law through three of the oil's viscosities, at the film temperature:
/// the same report as the model with that viscosity written out; the law's three points reproduced.
#[test]
fn an_oil_by_vogels_law_gives_the_viscosity_at_the_film_temperature() {
    use holzer::model::oil::Vogel;
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/inline-four.toml");
    let text = std::fs::read_to_string(path).unwrap();
    // A 10W-40-like oil: 90 mPa s at 40 degC, 12 at 100 degC, 3.7 (HTHS) at 150 degC.
    let pts = [(40.0, 0.090), (100.0, 0.012), (150.0, 0.0037)];
    let law = Vogel::through(pts).unwrap();
    for (t, e) in pts {
        assert!((law.at(t).unwrap() - e).abs() < 1e-12 * e);
    }
    let mu = law.at(110.0).unwrap();
    let oil = "oil_temperatures = [40, 100, 150]\noil_viscosities = [\"90 mPa s\", \"12 mPa s\", \"3.7 mPa s\"]\ntemperature = \"110 degC\"";
    let by_law =
        Model::from_toml(&text.replace("viscosity = \"10 mPa s\"", oil), path).unwrap_or_else(|e| panic!("{e}"));
    let given =
        Model::from_toml(&text.replace("viscosity = \"10 mPa s\"", &format!("viscosity = {mu:?}")), path).unwrap();
    assert!((by_law.main_bearings[0].viscosity - mu).abs() < 1e-15);
    let o = BearingOptions::default().speeds_rpm(&[2200.0]);
    assert_eq!(bearings::main_bearings(&by_law, &o).unwrap(), bearings::main_bearings(&given, &o).unwrap());
    // Both ways, a part missing, points that no Vogel law passes through.
    let bad = |with: &str| match Model::from_toml(&text.replacen("viscosity = \"10 mPa s\"", with, 1), path) {
        Ok(_) => panic!("accepted {with}"),
        Err(e) => e.to_string(),
    };
    assert!(bad(&format!("viscosity = 0.01\n{oil}")).contains("not both"));
    assert!(bad("oil_temperatures = [40, 100, 150]\ntemperature = 110").contains("oil_temperatures"));
    let straight = "oil_temperatures = [40, 100, 160]\noil_viscosities = [0.1, 0.01, 0.001]\ntemperature = 110";
    assert!(bad(straight).contains("Vogel"));
    assert!(bad("oil_temperatures = [40, 100]\noil_viscosities = [0.1, 0.01]\ntemperature = 110").contains("three"));
    // A named oil ([[oil]], once for all bearings) is the same law: the same report, exactly; each main at
    // its own film temperature.
    let named = format!(
        "{}\n[[oil]]\nname = \"10W-40\"\ntemperatures = [40, 100, 150]\nviscosities = [\"90 mPa s\", \"12 mPa s\", \
         \"3.7 mPa s\"]\n",
        text.replace("viscosity = \"10 mPa s\"", "oil = \"10W-40\"\ntemperature = \"110 degC\"")
    );
    let by_name = Model::from_toml(&named, path).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(bearings::main_bearings(&by_name, &o).unwrap(), bearings::main_bearings(&by_law, &o).unwrap());
    let fail = |t: &str| Model::from_toml(t, path).map(|_| ()).unwrap_err().to_string();
    assert!(fail(&named.replace("oil = \"10W-40\"", "oil = \"SAE 30\"")).contains("no [[oil]] named 'SAE 30'"));
    assert!(fail(&named.replacen("temperature = \"110 degC\"", "", 1)).contains("temperature"));
    assert!(fail(&named.replacen("oil = \"10W-40\"", "oil = \"10W-40\"\nviscosity = 0.01", 1)).contains("not both"));
}

/// A circumferential groove halves the film into two lands side by side: the bearing of length L with a
/// groove of width w and oil mu is exactly one plain land of (L - w) / 2 with 2 mu (every film model's force
/// is linear in mu and summed over the lands), so the orbits agree to round-off, and each land carries half
/// the load, so the grooved film's peak pressure is half the plain one's (1e-9, round-off of the different
/// scales). All three film models.
#[test]
fn a_circumferential_groove_is_two_lands() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/inline-four.toml");
    let text = std::fs::read_to_string(path).unwrap();
    let plain_part = "length = \"28 mm\"\ndiametral_clearance = \"0.08 mm\"\nviscosity = \"10 mPa s\"";
    assert_eq!(text.matches(plain_part).count(), 5);
    for model in ["short", "mobility", "table"] {
        let grooved = text.replace(
            plain_part,
            &format!(
                "length = \"40 mm\"\ndiametral_clearance = \"0.08 mm\"\nviscosity = \"10 mPa s\"\ngroove = \
                 \"circumferential\"\ngroove_width = \"4 mm\"\nmodel = \"{model}\""
            ),
        );
        let land = text.replace(
            plain_part,
            &format!(
                "length = \"18 mm\"\ndiametral_clearance = \"0.08 mm\"\nviscosity = \"20 mPa s\"\nmodel = \"{model}\""
            ),
        );
        let run = |t: &str| {
            let m = Model::from_toml(t, path).unwrap();
            bearings::main_bearings(&m, &BearingOptions::default().speeds_rpm(&[1500.0, 2300.0])).unwrap()
        };
        let (g, l) = (run(&grooved), run(&land));
        for (bg, bl) in g.bearings.iter().zip(&l.bearings) {
            for k in 0..2 {
                let (eg, el) = (bg.max_relative_eccentricity[k], bl.max_relative_eccentricity[k]);
                assert!((eg - el).abs() < 1e-9, "{model} {}: {eg} vs {el}", bg.name);
                let (pg, pl) = (bg.peak_pressure_pa[k], bl.peak_pressure_pa[k]);
                assert!((pg - 0.5 * pl).abs() < 1e-9 * pl, "{model} {}: {pg} vs {pl} / 2", bg.name);
            }
        }
        for b in &g.bearings {
            assert!(b.max_relative_eccentricity.iter().all(|e| (0.5..0.99).contains(e)), "{model}: {b:?}");
        }
        // Two 18 mm lands carry less than one 28 mm film (2 x 18^3 < 28^3).
        let plain = run(&text.replace(plain_part, &format!("{plain_part}\nmodel = \"{model}\"")));
        assert!(g.bearings[2].max_relative_eccentricity[0] > plain.bearings[2].max_relative_eccentricity[0]);
    }
}
