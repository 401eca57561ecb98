//! Extreme but valid models answer correctly, and values beyond double precision are refused or warned
//! about with the element named (issue 15). Each case has a closed form.
//!
//! Tolerances: the solvers are backward stable, so an eigenvalue's absolute error is about eps times the
//! largest eigenvalue; each tolerance below is that bound for the case's spread, with margin.

use holzer::modal::{Method, ModalOptions};
use holzer::{Error, Study};
use std::f64::consts::PI;
use std::fmt::Write;

fn study(text: &str) -> Study {
    Study::from_toml(text, "extreme.toml").unwrap_or_else(|e| panic!("{e}"))
}

fn fails(text: &str) -> String {
    match Study::from_toml(text, "extreme.toml") {
        Ok(_) => panic!("accepted: {text}"),
        Err(e) => e.to_string(),
    }
}

fn chain(inertias: &[f64], stiffnesses: &[f64]) -> String {
    let mut t = String::new();
    for (i, j) in inertias.iter().enumerate() {
        writeln!(t, "[[inertia]]\nname = \"n{i}\"\ninertia = {j:e}\n").unwrap();
    }
    for (i, k) in stiffnesses.iter().enumerate() {
        writeln!(t, "[[shaft]]\nname = \"s{i}\"\nbetween = [\"n{i}\", \"n{}\"]\nstiffness = {k:e}\n", i + 1).unwrap();
    }
    t
}

fn omega2(f_hz: f64) -> f64 {
    (2.0 * PI * f_hz).powi(2)
}

fn elastic(study: &Study, options: &ModalOptions) -> Vec<f64> {
    let modes = study.modes(options).unwrap_or_else(|e| panic!("{e}"));
    modes.modes.iter().filter(|m| !m.rigid_body).map(|m| omega2(m.frequency_hz)).collect()
}

/// Free-free three-mass chain: J1 J2 J3 l^2 - (k1 J3 (J1 + J2) + k2 J1 (J2 + J3)) l + k1 k2 (J1 + J2 + J3) = 0,
/// roots without cancellation.
fn three_mass(j: [f64; 3], k: [f64; 2]) -> [f64; 2] {
    let a = j[0] * j[1] * j[2];
    let b = -(k[0] * j[2] * (j[0] + j[1]) + k[1] * j[0] * (j[1] + j[2]));
    let c = k[0] * k[1] * (j[0] + j[1] + j[2]);
    let q = -0.5 * (b - (b * b - 4.0 * a * c).sqrt());
    let (l1, l2) = (c / q, q / a);
    [l1.min(l2), l1.max(l2)]
}

#[test]
fn inertia_ratios_of_1e9_either_way_by_every_method() {
    let (j, k) = ([1e-9, 1.0, 1e9], [1e3, 2e3]);
    let exact = three_mass(j, k);
    let s = study(&chain(&j, &k));
    // Spread l2 / l1 ~ 1e9: eps * 1e9 ~ 2e-7 bounds the lowest eigenvalue's error.
    for method in [Method::Dense, Method::Tridiagonal, Method::Bisection] {
        let got = elastic(&s, &ModalOptions::default().method(method));
        for (g, e) in got.iter().zip(exact) {
            assert!((g - e).abs() <= 1e-6 * e, "{method:?}: {g} vs {e}");
        }
    }
}

#[test]
fn gear_ratios_of_1e4_either_way() {
    for n in [1e-4, 1e4] {
        // J1 --k-- J2 =gear n= J3: J3 reduced to J1's speed is J3 / n^2 = 1, so the pair is 2 kg m^2.
        let text = format!(
            "[[inertia]]\nname = \"a\"\ninertia = 1.0\n[[inertia]]\nname = \"b\"\ninertia = 1.0\n\
             [[inertia]]\nname = \"c\"\ninertia = {:e}\n[[shaft]]\nbetween = [\"a\", \"b\"]\nstiffness = 1e4\n\
             [[gear]]\nbetween = [\"b\", \"c\"]\nratio = {n:e}\n",
            n * n
        );
        let got = elastic(&study(&text), &ModalOptions::default());
        let exact = 1e4 * (1.0 + 2.0) / 2.0;
        assert_eq!(got.len(), 1);
        assert!((got[0] - exact).abs() <= 1e-10 * exact, "ratio {n}: {} vs {exact}", got[0]);
    }
}

#[test]
fn ten_thousand_segments_match_the_continuous_shaft() {
    // Fixed-free steel shaft: omega_k = (2k - 1) pi / (2 L) sqrt(G / rho); lumping errs by O(1/n^2) ~ 1e-9.
    let text = "[[inertia]]\nname = \"tip\"\ninertia = 0.0\n[[shaft]]\nbetween = [\"ground\", \"tip\"]\n\
                sections = [{ length = \"1 m\", outer_diameter = \"50 mm\" }]\nshear_modulus = \"80 GPa\"\n\
                density = \"7850 kg/m^3\"\nsegments = 10000\n";
    let s = study(text);
    assert_eq!(s.system().dofs(), 10000);
    let got = elastic(&s, &ModalOptions::default().modes(3));
    let c = (80e9_f64 / 7850.0).sqrt();
    for (k, g) in got.iter().enumerate() {
        let exact = ((2 * k + 1) as f64 * PI / 2.0 * c).powi(2);
        assert!((g - exact).abs() <= 1e-7 * exact, "mode {}: {g} vs {exact}", k + 1);
    }
}

#[test]
fn lowest_modes_of_a_hundred_thousand_dofs() {
    // Ten shafts of 10,000 segments: a uniform free-free lumped chain of N = 100,000 elements with half
    // masses at its ends, omega_k^2 = (4 k / m) sin^2(k pi / 2N) exactly.
    let mut t = String::new();
    for i in 0..=10 {
        writeln!(t, "[[inertia]]\nname = \"n{i}\"\ninertia = 0.0\n").unwrap();
    }
    for i in 0..10 {
        writeln!(
            t,
            "[[shaft]]\nbetween = [\"n{i}\", \"n{}\"]\nstiffness = 1e5\ninertia = 1e4\nsegments = 10000\n",
            i + 1
        )
        .unwrap();
    }
    let s = study(&t);
    assert_eq!(s.system().dofs(), 100_001);
    let options = ModalOptions::default().modes(5);
    let modes = s.modes(&options).unwrap();
    assert_eq!(modes.method, Method::Bisection, "the O(N) memory path");
    let (k, m, n) = (1e5 * 1e4, 1.0, 100_000.0);
    for (i, g) in elastic(&s, &options).iter().enumerate() {
        let exact = 4.0 * k / m * ((i + 1) as f64 * PI / (2.0 * n)).sin().powi(2);
        // Spread ~ 4N^2/pi^2 ~ 4e9: eps * 4e9 ~ 1e-6.
        assert!((g - exact).abs() <= 1e-5 * exact, "mode {}: {g} vs {exact}", i + 1);
    }
}

#[test]
fn dense_and_tridiagonal_on_a_hundred_thousand_dofs_are_refused_before_allocating() {
    let mut t = String::new();
    writeln!(t, "[[inertia]]\nname = \"a\"\ninertia = 1.0\n[[inertia]]\nname = \"b\"\ninertia = 1.0\n").unwrap();
    for i in 0..10 {
        let (a, b) =
            if i == 0 { ("a".to_string(), "m1".to_string()) } else { (format!("m{i}"), format!("m{}", i + 1)) };
        if i > 0 {
            writeln!(t, "[[inertia]]\nname = \"{a}\"\ninertia = 0.0\n").unwrap();
        }
        let b = if i == 9 { "b".to_string() } else { b };
        writeln!(t, "[[shaft]]\nbetween = [\"{a}\", \"{b}\"]\nstiffness = 1e5\ninertia = 1.0\nsegments = 10000\n")
            .unwrap();
    }
    let s = study(&t);
    for (method, name) in [(Method::Dense, "dense"), (Method::Tridiagonal, "tridiagonal")] {
        let e = s.modes(&ModalOptions::default().method(method).modes(10)).unwrap_err().to_string();
        assert!(e.contains(name) && e.contains("100001 DOFs") && e.contains("GB"), "{e}");
    }
}

#[test]
fn all_modes_of_a_big_model_default_to_the_lowest_ones_with_a_note() {
    let n = 5000;
    let s = study(&chain(&vec![1.0; n], &vec![1e4; n - 1]));
    let modes = s.modes(&ModalOptions::default()).unwrap();
    assert_eq!(modes.modes.len(), holzer::modal::LARGE_DEFAULT_MODES);
    assert!(modes.notes.iter().any(|m| m.contains("--modes")), "{:?}", modes.notes);
    assert_eq!(s.modes(&ModalOptions::default().modes(60)).unwrap().modes.len(), 60);
}

#[test]
fn stiffness_1e155_is_exact_by_every_tree_method() {
    // The square of 1e155 overflows; the elimination forms k (k / pivot) instead.
    let s = study(&chain(&[1.0, 1.0], &[1e155]));
    for method in [Method::Auto, Method::Bisection, Method::Dense] {
        let got = elastic(&s, &ModalOptions::default().method(method));
        assert!((got[0] - 2e155).abs() <= 1e-12 * 2e155, "{method:?}: {got:?}");
    }
}

#[test]
fn values_beyond_the_floating_point_range_are_refused_with_the_element_named() {
    let e = fails(&chain(&[1.0, 1.0], &[1e308]));
    assert!(e.contains("shaft 's0'") && e.contains("floating-point range"), "{e}");
    let e = fails(&chain(&[1e-320, 1.0], &[1.0]));
    assert!(e.contains("node 'n0'") && e.contains("floating-point range"), "{e}");
}

#[test]
fn springs_too_unequal_to_share_a_node_are_warned_about() {
    // 1 N m/rad next to 1e25 at node n1: the soft spring vanishes in the sum, so every method gives the wrong
    // first mode (exact: omega^2 = 1.5, as if n1 and n2 were one 2 kg m^2 mass). Warn, naming both.
    let s = study(&chain(&[1.0, 1.0, 1.0], &[1.0, 1e25]));
    let w: Vec<String> = s.model().warnings.iter().map(|d| format!("{}: {}", d.element, d.message)).collect();
    assert!(w.iter().any(|m| m.contains("shaft 's0'") && m.contains("shaft 's1'") && m.contains("[[gear]]")), "{w:?}");
    // A rubber coupling 1e4 times softer than the steel next to it is ordinary.
    let s = study(&chain(&[1.0, 1.0, 1.0], &[1e2, 1e6]));
    assert!(s.model().warnings.is_empty(), "{:?}", s.model().warnings);
}

#[test]
fn the_error_type_of_a_refused_value_is_a_located_model_error() {
    assert!(matches!(Study::from_toml(&chain(&[1.0, 1.0], &[1e308]), "x"), Err(Error::Model(_))));
}

#[test]
fn a_run_whose_traces_exceed_the_memory_limit_is_refused_before_it_starts() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/two-mass.toml");
    let s = Study::from_file(path).unwrap();
    let long = holzer::transient::SimulateOptions::default().duration(5000.0);
    let e = s.simulate(&long).unwrap_err().to_string();
    assert!(e.contains("record_every") && e.contains("GB"), "{e}");
    // Every 10^4th step of the first 0.1 s: 3.3e4 steps, 5 records.
    let sparse = holzer::transient::SimulateOptions::default().duration(0.1).record_every(10_000);
    assert_eq!(s.simulate(&sparse).unwrap().time.len(), 5);
}
