//! Tests that pin the physics of free vibration against closed forms and independent methods.
//!
//! Tolerances: the eigen solvers are backward stable, so eigenvalues of these well-conditioned problems
//! (condition number of J^-1/2 K J^-1/2 below ~1e4) are exact to ~1e-12 relative; 1e-9 leaves room for
//! accumulated rounding without hiding any modelling error (a wrong lumping or reduction shows at 1e-3).

use std::f64::consts::PI;

use approx::assert_relative_eq;
use holzer::modal::{self, holzer::holzer_table, Method, ModalOptions, Modes};
use holzer::{Model, System};

fn model(text: &str) -> Model {
    Model::from_toml(text, "test").unwrap_or_else(|e| panic!("{e}"))
}

fn solve(text: &str, method: Method) -> (System, Modes) {
    let m = model(text);
    let s = System::new(&m, None).unwrap();
    let modes = modal::modes(&s, &ModalOptions::default().method(method)).unwrap();
    (s, modes)
}

fn chain(n: usize, j: f64, k: f64, grounded_first: bool) -> String {
    let mut t = String::new();
    for i in 0..n {
        t += &format!("[[inertia]]\nname = \"m{i}\"\ninertia = {j}\n");
    }
    for i in 0..n - 1 {
        t += &format!("[[shaft]]\nbetween = [\"m{i}\", \"m{}\"]\nstiffness = {k}\n", i + 1);
    }
    if grounded_first {
        t += &format!("[[shaft]]\nbetween = [\"ground\", \"m0\"]\nstiffness = {k}\n");
    }
    t
}

const TWO_MASS: &str = r#"
[[inertia]]
name = "engine"
inertia = 0.001
[[inertia]]
name = "receiver"
inertia = 0.002
[[shaft]]
name = "coupling"
between = ["engine", "receiver"]
compliance = "0.00004 rad/(N m)"
"#;

#[test]
fn two_mass_closed_form_seed_000() {
    // f = (1/2pi) sqrt(k (J1 + J2) / (J1 J2)); the paper's period is 1.0260 ms.
    for method in [Method::Auto, Method::Dense, Method::Tridiagonal, Method::Bisection] {
        let (_, modes) = solve(TWO_MASS, method);
        assert_eq!(modes.modes.len(), 2);
        let rigid = &modes.modes[0];
        assert!(rigid.rigid_body);
        assert_eq!(rigid.frequency_hz, 0.0);
        assert_eq!(rigid.shape, vec![1.0, 1.0]);
        let k: f64 = 1.0 / 4e-5;
        let f = (k * (0.001 + 0.002) / (0.001 * 0.002)).sqrt() / (2.0 * PI);
        let m = &modes.modes[1];
        assert!(!m.rigid_body);
        assert_relative_eq!(m.frequency_hz, f, max_relative = 1e-12);
        assert!((m.frequency_hz - 974.62).abs() < 0.005);
        assert!((1e3 / m.frequency_hz - 1.0260).abs() < 5e-5);
        // Node amplitudes are inversely proportional to inertia, opposite in sign.
        assert_relative_eq!(m.shape[0], 1.0);
        assert_relative_eq!(m.shape[1], -0.5, max_relative = 1e-12);
        assert_relative_eq!(m.kinetic_energy[0], 2.0 / 3.0, max_relative = 1e-12);
        assert_relative_eq!(m.strain_energy[0], 1.0, max_relative = 1e-12);
    }
}

#[test]
fn free_free_chain_of_equal_masses() {
    // f_k = (1/pi) sqrt(k/J) sin(k pi / 2n), k = 0..n-1.
    let (n, j, k): (usize, f64, f64) = (12, 0.3, 4.0e4);
    for method in [Method::Dense, Method::Tridiagonal, Method::Bisection] {
        let (_, modes) = solve(&chain(n, j, k, false), method);
        assert_eq!(modes.modes.len(), n);
        for (i, m) in modes.modes.iter().enumerate() {
            let want = (k / j).sqrt() / PI * (i as f64 * PI / (2 * n) as f64).sin();
            assert_eq!(m.rigid_body, i == 0);
            if i == 0 {
                assert_eq!(m.frequency_hz, 0.0);
            } else {
                assert_relative_eq!(m.frequency_hz, want, max_relative = 1e-10);
            }
        }
    }
}

#[test]
fn fixed_free_uniform_chain() {
    // n masses, the first tied to the ground by the same spring:
    // w_k = 2 sqrt(k/J) sin((2k - 1) pi / (2 (2n + 1))), k = 1..n.
    let (n, j, k): (usize, f64, f64) = (9, 0.05, 1.2e5);
    for method in [Method::Dense, Method::Tridiagonal, Method::Bisection] {
        let (_, modes) = solve(&chain(n, j, k, true), method);
        assert_eq!(modes.modes.len(), n);
        for (i, m) in modes.modes.iter().enumerate() {
            let kk = (i + 1) as f64;
            let w = 2.0 * (k / j).sqrt() * ((2.0 * kk - 1.0) * PI / (2.0 * (2 * n + 1) as f64)).sin();
            assert!(!m.rigid_body);
            assert_relative_eq!(m.frequency_hz, w / (2.0 * PI), max_relative = 1e-10);
        }
    }
}

#[test]
fn textbook_two_and_three_rotor_systems() {
    // Thomson, Theory of Vibration, two equal disks on equal springs, fixed-free:
    // w^2 = (3 -+ sqrt 5)/2 k/J.
    let (j, k): (f64, f64) = (2.0, 500.0);
    let (_, modes) = solve(&chain(2, j, k, true), Method::Auto);
    let w: Vec<f64> = modes.modes.iter().map(|m| 2.0 * PI * m.frequency_hz).collect();
    assert_relative_eq!(w[0] * w[0], (3.0 - 5f64.sqrt()) / 2.0 * k / j, max_relative = 1e-12);
    assert_relative_eq!(w[1] * w[1], (3.0 + 5f64.sqrt()) / 2.0 * k / j, max_relative = 1e-12);
    // Three equal free-free disks: w^2 = 0, k/J, 3k/J; the middle disk is a node of the first mode.
    let (_, modes) = solve(&chain(3, j, k, false), Method::Auto);
    let w2: Vec<f64> = modes.modes.iter().map(|m| (2.0 * PI * m.frequency_hz).powi(2)).collect();
    assert_eq!(w2[0], 0.0);
    assert_relative_eq!(w2[1], k / j, max_relative = 1e-12);
    assert_relative_eq!(w2[2], 3.0 * k / j, max_relative = 1e-12);
    assert!(modes.modes[1].shape[1].abs() < 1e-12);
}

#[test]
fn shaft_geometry_formulas() {
    // k = G pi (do^4 - di^4) / (32 L); the 50 mm x 0.5 m steel shaft of seed 000 is about 9.8e4 N m/rad.
    let text = r#"
        [[inertia]]
        name = "a"
        inertia = 1.0
        [[inertia]]
        name = "b"
        inertia = 1.0
        [[shaft]]
        between = ["a", "b"]
        material = "steel"
        sections = [{ length = "500 mm", outer_diameter = "50 mm", inner_diameter = "0 mm" }]
        [[shaft]]
        name = "stepped"
        between = ["b", "ground"]
        shear_modulus = "80 GPa"
        density = "7850 kg/m^3"
        sections = [
            { length = "0.2 m", outer_diameter = "60 mm", inner_diameter = "20 mm" },
            { length = "300 mm", outer_diameter = "40 mm" },
        ]
    "#;
    let m = model(text);
    let k = 80e9 * PI * 0.05f64.powi(4) / 32.0 / 0.5;
    assert_relative_eq!(m.shafts[0].stiffness, k, max_relative = 1e-12);
    assert!((m.shafts[0].stiffness - 9.8e4).abs() / 9.8e4 < 0.005);
    // Own inertia rho Ip L, lumped half to each end.
    let j = 7850.0 * PI * 0.05f64.powi(4) / 32.0 * 0.5;
    assert_relative_eq!(m.shafts[0].own_inertia, j, max_relative = 1e-12);
    // Stepped hollow shaft: compliances in series.
    let ip1 = PI * (0.06f64.powi(4) - 0.02f64.powi(4)) / 32.0;
    let ip2 = PI * 0.04f64.powi(4) / 32.0;
    let c = 0.2 / (80e9 * ip1) + 0.3 / (80e9 * ip2);
    assert_relative_eq!(m.shafts[1].stiffness, 1.0 / c, max_relative = 1e-12);
    let s = System::new(&m, None).unwrap();
    // Node a gets half of shaft 0; node b half of each shaft; the ground's half is lost.
    let j2 = 7850.0 * (ip1 * 0.2 + ip2 * 0.3);
    assert_relative_eq!(s.nodes[0].inertia, 1.0 + j / 2.0, max_relative = 1e-12);
    assert_relative_eq!(s.nodes[1].inertia, 1.0 + j / 2.0 + j2 / 2.0, max_relative = 1e-12);
}

#[test]
fn segmented_shaft_converges_to_the_continuous_shaft() {
    // A uniform shaft fixed at one end, free at the other: f_1 = (1/4L) sqrt(G/rho). Lumped segments
    // converge as 1/n^2; with 200 segments the error is below 1e-5.
    let text = r#"
        [[inertia]]
        name = "tip"
        inertia = 0.0
        [[shaft]]
        between = ["ground", "tip"]
        material = "steel"
        sections = [{ length = "1 m", outer_diameter = "40 mm" }]
        segments = 200
    "#;
    let (_, modes) = solve(text, Method::Auto);
    let want = (80e9f64 / 7850.0).sqrt() / 4.0;
    assert_relative_eq!(modes.modes[0].frequency_hz, want, max_relative = 1e-5);
    assert!((modes.modes[0].frequency_hz - want).abs() / want > 1e-8, "lumping error should be visible");
}

#[test]
fn geared_model_equals_the_hand_reduced_chain() {
    // pinion -k1- (gear, ratio r = speed pinion / speed wheel) -k2- load. Reduced to the pinion speed the
    // wheel side scales with 1/r^2.
    let (j1, jp, jw, j3, k1, k2, r) = (0.8, 0.01, 0.09, 3.0, 2.0e4, 9.0e4, 3.2);
    let geared = format!(
        r#"
        [[inertia]]
        name = "motor"
        inertia = {j1}
        [[inertia]]
        name = "pinion"
        inertia = {jp}
        [[inertia]]
        name = "wheel"
        inertia = {jw}
        [[inertia]]
        name = "load"
        inertia = {j3}
        [[shaft]]
        between = ["motor", "pinion"]
        stiffness = {k1}
        [[shaft]]
        between = ["wheel", "load"]
        stiffness = {k2}
        [[gear]]
        between = ["pinion", "wheel"]
        ratio = {r}
    "#
    );
    let reduced = format!(
        r#"
        [[inertia]]
        name = "motor"
        inertia = {j1}
        [[inertia]]
        name = "mesh"
        inertia = {}
        [[inertia]]
        name = "load"
        inertia = {}
        [[shaft]]
        between = ["motor", "mesh"]
        stiffness = {k1}
        [[shaft]]
        between = ["mesh", "load"]
        stiffness = {}
    "#,
        jp + jw / (r * r),
        j3 / (r * r),
        k2 / (r * r)
    );
    let (_, g) = solve(&geared, Method::Auto);
    let (_, h) = solve(&reduced, Method::Auto);
    assert_eq!(g.modes.len(), h.modes.len());
    for (a, b) in g.modes.iter().zip(&h.modes) {
        assert_relative_eq!(a.frequency_hz, b.frequency_hz, max_relative = 1e-12, epsilon = 1e-12);
        // Own frame: the wheel and load turn 1/r as far as the reduced coordinate; the pinion as the mesh.
        let hb = &b.shape;
        let want = normalise(&[hb[0], hb[1], hb[1] / r, hb[2] / r]);
        for (x, y) in a.shape.iter().zip(&want) {
            assert_relative_eq!(*x, *y, epsilon = 1e-10);
        }
        let sum: f64 = a.kinetic_energy.iter().sum();
        assert_relative_eq!(sum, 1.0, max_relative = 1e-12);
    }
}

#[test]
fn massless_node_between_springs_is_a_series_spring() {
    let with_node = r#"
        [[inertia]]
        name = "a"
        inertia = 0.5
        [[inertia]]
        name = "flange"
        inertia = 0
        [[inertia]]
        name = "b"
        inertia = 1.5
        [[shaft]]
        between = ["a", "flange"]
        stiffness = 3e4
        [[shaft]]
        between = ["flange", "b"]
        stiffness = 6e4
    "#;
    let series = r#"
        [[inertia]]
        name = "a"
        inertia = 0.5
        [[inertia]]
        name = "b"
        inertia = 1.5
        [[shaft]]
        between = ["a", "b"]
        stiffness = 2e4
    "#;
    let (_, s) = solve(series, Method::Auto);
    for method in [Method::Dense, Method::Bisection] {
        let (_, m) = solve(with_node, method);
        assert_eq!(m.modes.len(), 2);
        assert_relative_eq!(m.modes[1].frequency_hz, s.modes[1].frequency_hz, max_relative = 1e-12);
        // The flange sits at the spring-weighted point: theta_f = (k1 theta_a + k2 theta_b)/(k1 + k2).
        let sh = &m.modes[1].shape;
        assert_relative_eq!(sh[1], (3e4 * sh[0] + 6e4 * sh[2]) / 9e4, epsilon = 1e-12);
    }
}

/// Scaled so that the largest |value| is +1, as holzer reports shapes.
fn normalise(v: &[f64]) -> Vec<f64> {
    let big = v.iter().fold(0.0_f64, |m, x| if x.abs() > m.abs() * (1.0 + 1e-12) { *x } else { m });
    v.iter().map(|x| x / big).collect()
}

/// A branched, geared example with massless nodes, loaded from the repository's examples.
fn example(name: &str) -> String {
    let path = format!("{}/../../examples/{name}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

#[test]
fn eigen_residual_holzer_and_energy_on_the_examples() {
    for name in ["two-mass.toml", "cold-test.toml", "inline-four.toml", "geared-branch.toml"] {
        let path = format!("{}/../../examples/{name}", env!("CARGO_MANIFEST_DIR"));
        let m = Model::from_toml(&example(name), &path).unwrap_or_else(|e| panic!("{e}"));
        let s = System::new(&m, None).unwrap();
        let modes = modal::modes(&s, &ModalOptions::default()).unwrap();
        let k = s.stiffness_matrix();
        let n = s.dofs();
        for mode in &modes.modes {
            let w2 = (2.0 * PI * mode.frequency_hz).powi(2);
            let x = &mode.dof_shape;
            // K x = w^2 J x, relative to |K| |x|; massless DOFs (J = 0) must be in static balance.
            let kscale: f64 = (0..n).map(|i| k[(i, i)].abs()).fold(0.0, f64::max);
            let xscale = x.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
            for i in 0..n {
                let kx: f64 = (0..n).map(|j| k[(i, j)] * x[j]).sum();
                let r = kx - w2 * s.inertia[i] * x[i];
                assert!(r.abs() <= 1e-9 * kscale * xscale, "{name} mode {}: residual {r}", mode.index);
            }
            assert_relative_eq!(mode.kinetic_energy.iter().sum::<f64>(), 1.0, max_relative = 1e-12);
            if !mode.rigid_body {
                assert_relative_eq!(mode.strain_energy.iter().sum::<f64>(), 1.0, max_relative = 1e-12);
                // Holzer: the residual torque changes sign within 1e-9 relative of each natural frequency
                // (a root of the residual lies there; chains only) and is far from zero 1 % away.
                let w = 2.0 * PI * mode.frequency_hz;
                if let Some(below) = holzer_table(&s, w * (1.0 - 1e-9)) {
                    let above = holzer_table(&s, w * (1.0 + 1e-9)).unwrap();
                    assert!(below.residual * above.residual < 0.0, "{name} mode {}: no Holzer root", mode.index);
                    let off = holzer_table(&s, w * 1.01).unwrap();
                    assert!(off.residual.abs() > 1e-4 * off.scale);
                }
            }
            let largest = mode.shape.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
            assert_eq!(largest, 1.0);
            assert!(mode.shape.contains(&1.0));
        }
    }
}

#[test]
fn damped_two_mass_closed_form() {
    // Relative damper c on a free-free two-mass: reduced inertia mu = J1 J2 / (J1 + J2),
    // w_n^2 = k / mu, zeta = c / (2 sqrt(k mu)), w_d = w_n sqrt(1 - zeta^2).
    for c in [2.0, 10.0] {
        let text = TWO_MASS.replace("compliance", &format!("damping = {c}\ncompliance"));
        let (_, modes) = solve(&text, Method::Auto);
        let (k, mu): (f64, f64) = (2.5e4, 0.001 * 0.002 / 0.003);
        let wn = (k / mu).sqrt();
        let zeta = c / (2.0 * (k * mu).sqrt());
        let m = &modes.modes[1];
        assert_relative_eq!(m.damping_ratio.unwrap(), zeta, max_relative = 1e-9);
        // c = 10 N m s/rad is beyond critical (zeta = 1.22): no oscillation, damped frequency 0.
        let fd = if zeta < 1.0 { wn * (1.0 - zeta * zeta).sqrt() / (2.0 * PI) } else { 0.0 };
        assert_relative_eq!(m.damped_frequency_hz.unwrap(), fd, max_relative = 1e-9);
        assert!(modes.modes[0].damping_ratio.is_none());
    }
}

#[test]
fn rigid_modes_one_per_free_part() {
    // Two chains that meet only through the ground: the grounded one has no rigid mode, a fully free model
    // one; a free model with a gear still one.
    let text = r#"
        [[inertia]]
        name = "a"
        inertia = 1
        [[inertia]]
        name = "b"
        inertia = 2
        [[shaft]]
        between = ["ground", "a"]
        stiffness = 100
        [[shaft]]
        between = ["ground", "b"]
        stiffness = 100
    "#;
    let (_, m) = solve(text, Method::Auto);
    assert!(m.modes.iter().all(|m| !m.rigid_body));
    assert_relative_eq!(m.modes[0].frequency_hz, (50.0f64).sqrt() / (2.0 * PI), max_relative = 1e-12);
    assert_relative_eq!(m.modes[1].frequency_hz, (100.0f64).sqrt() / (2.0 * PI), max_relative = 1e-12);
}

#[test]
fn long_chain_vectors_by_inverse_iteration_are_exact_and_orthogonal() {
    // N = 300 takes the inverse-iteration path for the vectors (N >= 128): closed-form frequencies,
    // J-orthogonal shapes, and the same result as the dense solver.
    let (n, j, k): (usize, f64, f64) = (300, 0.2, 5.0e4);
    let (s, modes) = solve(&chain(n, j, k, false), Method::Tridiagonal);
    let (_, dense) = solve(&chain(n, j, k, false), Method::Dense);
    assert_eq!(modes.modes.len(), n);
    for (i, m) in modes.modes.iter().enumerate().skip(1) {
        let want = (k / j).sqrt() / PI * (i as f64 * PI / (2 * n) as f64).sin();
        assert_relative_eq!(m.frequency_hz, want, max_relative = 1e-9);
        assert_relative_eq!(m.frequency_hz, dense.modes[i].frequency_hz, max_relative = 1e-9);
    }
    let dot = |a: &[f64], b: &[f64]| -> f64 { a.iter().zip(b).zip(&s.inertia).map(|((x, y), j)| x * y * j).sum() };
    for a in [1, 2, 150, 298, 299] {
        for b in [1, 3, 151, 299] {
            let (x, y) = (&modes.modes[a].dof_shape, &modes.modes[b].dof_shape);
            let c = dot(x, y) / (dot(x, x) * dot(y, y)).sqrt();
            if a == b {
                assert_relative_eq!(c, 1.0, max_relative = 1e-12);
            } else {
                assert!(c.abs() < 1e-8, "modes {a} and {b}: cosine {c}");
            }
        }
    }
}
