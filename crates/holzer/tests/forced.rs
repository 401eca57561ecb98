//! Forced response against closed forms, an independent dense solve, a long time-domain integration, energy
//! balance and Den Hartog's optimum absorber.

use std::f64::consts::PI;

use approx::assert_relative_eq;
use faer::c64;
use holzer::forced::{self, ForcedOptions, ForcedResponse, OrderKey, TorqueSources};
use holzer::{Model, System};

fn run(text: &str, speeds: Vec<f64>) -> (Model, System, ForcedResponse) {
    let model = Model::from_toml(text, "test").unwrap_or_else(|e| panic!("{e}"));
    let system = System::new(&model, None).unwrap();
    let r = forced::forced_response(
        &system,
        &TorqueSources(&model.excitations),
        &ForcedOptions::default().speed_list_rpm(&speeds),
    )
    .unwrap();
    (model, system, r)
}

fn values<'a>(r: &'a ForcedResponse, q: &str, at: &str, order: OrderKey) -> &'a [f64] {
    &r.find(q, at, order).unwrap_or_else(|| panic!("no {q} at {at}")).values
}

const SDOF: &str = r#"
[[inertia]]
name = "mass"
inertia = 0.5
[[shaft]]
name = "spring"
between = ["ground", "mass"]
stiffness = 2.0e4
damping = 3.0
[[excitation]]
at = "mass"
order = 1.0
amplitude = 100.0
"#;

#[test]
fn single_dof_closed_form() {
    // X = T / (k - w^2 J + i w c); twist = X; torque = (k + i w c) X.
    let speeds: Vec<f64> = (1..200).map(|i| i as f64 * 10.0).collect();
    let (_, _, r) = run(SDOF, speeds.clone());
    let angle = values(&r, "angle", "mass", OrderKey::Order(1.0));
    let torque = values(&r, "torque", "spring", OrderKey::Order(1.0));
    let synth = values(&r, "angle", "mass", OrderKey::Synthesis);
    for (i, rpm) in speeds.iter().enumerate() {
        let w = rpm * 2.0 * PI / 60.0;
        let x = c64::new(100.0, 0.0) / c64::new(2.0e4 - w * w * 0.5, w * 3.0);
        assert_relative_eq!(angle[i], x.norm(), max_relative = 1e-12);
        assert_relative_eq!(torque[i], (x * c64::new(2.0e4, w * 3.0)).norm(), max_relative = 1e-12);
        // One order: the half-range of the synthesis is the amplitude.
        assert_relative_eq!(synth[i], x.norm(), max_relative = 1e-10);
    }
}

#[test]
fn loss_factor_and_modal_damping_closed_forms() {
    // Hysteretic: k (1 + i eta).
    let text = SDOF.replace("damping = 3.0", "loss_factor = 0.05");
    let (_, _, r) = run(&text, vec![1500.0, 1909.86]);
    for (i, rpm) in [1500.0f64, 1909.86].iter().enumerate() {
        let w = rpm * 2.0 * PI / 60.0;
        let x = 100.0 / c64::new(2.0e4 - w * w * 0.5, 2.0e4 * 0.05).norm();
        assert_relative_eq!(values(&r, "angle", "mass", OrderKey::Order(1.0))[i], x, max_relative = 1e-12);
    }
    // Modal damping zeta on the one mode: c = 2 zeta w_n J, on top of nothing else.
    let text = SDOF.replace("damping = 3.0", "") + "[damping]\nmodal_ratio = 0.02\n";
    let (_, _, r) = run(&text, vec![1000.0, 1909.86, 2500.0]);
    let wn = (2.0e4f64 / 0.5).sqrt();
    for (i, rpm) in [1000.0f64, 1909.86, 2500.0].iter().enumerate() {
        let w = rpm * 2.0 * PI / 60.0;
        let x = 100.0 / c64::new(2.0e4 - w * w * 0.5, w * 2.0 * 0.02 * wn * 0.5).norm();
        assert_relative_eq!(values(&r, "angle", "mass", OrderKey::Order(1.0))[i], x, max_relative = 1e-10);
    }
}

#[test]
fn two_mass_closed_form() {
    // Free-free J1 -k,c- J2 with T on J1: D = [[k' - w^2 J1, -k'], [-k', k' - w^2 J2]], k' = k + i w c.
    let text = r#"
        [[inertia]]
        name = "engine"
        inertia = 0.001
        [[inertia]]
        name = "receiver"
        inertia = 0.002
        [[shaft]]
        name = "coupling"
        between = ["engine", "receiver"]
        compliance = 4e-5
        damping = 2.0
        [[excitation]]
        at = "engine"
        order = 2.0
        amplitude = 10.0
        phase = 30.0
    "#;
    let speeds: Vec<f64> = (1..100).map(|i| i as f64 * 300.0).collect();
    let (_, _, r) = run(text, speeds.clone());
    for (i, rpm) in speeds.iter().enumerate() {
        let w = 2.0 * rpm * 2.0 * PI / 60.0;
        let kc = c64::new(2.5e4, w * 2.0);
        let (a, b, d) = (kc - w * w * 0.001, -kc, kc - w * w * 0.002);
        let t = c64::from_polar(10.0, 30f64.to_radians());
        let det = a * d - b * b;
        let (x1, x2) = (d * t / det, -b * t / det);
        assert_relative_eq!(values(&r, "angle", "engine", OrderKey::Order(2.0))[i], x1.norm(), max_relative = 1e-10);
        assert_relative_eq!(values(&r, "angle", "receiver", OrderKey::Order(2.0))[i], x2.norm(), max_relative = 1e-10);
        assert_relative_eq!(
            values(&r, "twist", "coupling", OrderKey::Order(2.0))[i],
            (x1 - x2).norm(),
            max_relative = 1e-10
        );
        // The coupling torque accelerates the receiver: |T_c| = w^2 J2 |x2|.
        assert_relative_eq!(
            values(&r, "torque", "coupling", OrderKey::Order(2.0))[i],
            w * w * 0.002 * x2.norm(),
            max_relative = 1e-9
        );
    }
}

#[test]
fn tree_kernel_matches_dense_solve_with_damping_and_gears() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/geared-branch.toml");
    let model = Model::from_toml(&std::fs::read_to_string(path).unwrap(), path).unwrap();
    let system = System::new(&model, None).unwrap();
    let ds = forced::kernel::DynamicStiffness::new(&system, 0.0).unwrap();
    assert!(ds.is_tree());
    let n = system.dofs();
    for w in [10.0, 123.4, 777.0, 3000.0] {
        let t: Vec<c64> = (0..n).map(|i| c64::new(1.0 + i as f64, -0.5 * i as f64)).collect();
        let mut x = t.clone();
        let mut scratch = vec![c64::new(0.0, 0.0); n];
        ds.solve(w, &mut x, &mut scratch).unwrap();
        let y = forced::kernel::dense_reference(&system, w, &t);
        let scale = y.iter().map(|v| v.norm()).fold(0.0, f64::max);
        for (a, b) in x.iter().zip(&y) {
            assert!((a - b).norm() <= 1e-10 * scale, "{a} vs {b}");
        }
    }
}

/// Integrates J x'' + C x' + K x = T(t) with classical RK4 (an integrator independent of holzer's solvers).
fn rk4_steady_extremes(
    system: &System,
    torque: impl Fn(f64) -> Vec<f64>,
    period: f64,
    periods: usize,
    probe: impl Fn(&[f64]) -> f64,
) -> (f64, f64) {
    let n = system.dofs();
    let k = system.stiffness_matrix();
    let c = system.damping_matrix();
    let j = system.inertia.clone();
    let steps_per_period = 4000;
    let h = period / steps_per_period as f64;
    let accel = |t: f64, x: &[f64], v: &[f64]| -> Vec<f64> {
        let f = torque(t);
        (0..n).map(|i| (f[i] - (0..n).map(|m| k[(i, m)] * x[m] + c[(i, m)] * v[m]).sum::<f64>()) / j[i]).collect()
    };
    let (mut x, mut v) = (vec![0.0; n], vec![0.0; n]);
    let (mut lo, mut hi) = (f64::MAX, f64::MIN);
    let mut t = 0.0;
    for step in 0..periods * steps_per_period {
        let a1 = accel(t, &x, &v);
        let (x2, v2): (Vec<f64>, Vec<f64>) = (0..n).map(|i| (x[i] + 0.5 * h * v[i], v[i] + 0.5 * h * a1[i])).unzip();
        let a2 = accel(t + 0.5 * h, &x2, &v2);
        let (x3, v3): (Vec<f64>, Vec<f64>) = (0..n).map(|i| (x[i] + 0.5 * h * v2[i], v[i] + 0.5 * h * a2[i])).unzip();
        let a3 = accel(t + 0.5 * h, &x3, &v3);
        let (x4, v4): (Vec<f64>, Vec<f64>) = (0..n).map(|i| (x[i] + h * v3[i], v[i] + h * a3[i])).unzip();
        let a4 = accel(t + h, &x4, &v4);
        for i in 0..n {
            x[i] += h / 6.0 * (v[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i]);
            v[i] += h / 6.0 * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i]);
        }
        t += h;
        if step >= (periods - 1) * steps_per_period {
            let p = probe(&x);
            lo = lo.min(p);
            hi = hi.max(p);
        }
    }
    (lo, hi)
}

#[test]
fn steady_state_equals_a_long_time_integration() {
    // Three grounded inertias, damped, two orders at once (0.5 and 1.5 per revolution): after the transient
    // has decayed (decay time ~ 2 J / c = 0.1 s; we run 60 cycles of 0.2 s), the last cycle of the time
    // integration has the half-range of the frequency-domain synthesis. RK4 with 4000 steps per cycle is
    // accurate to ~1e-9; the tolerance 1e-5 covers the leftover transient (e^-120).
    let text = r#"
        [[inertia]]
        name = "a"
        inertia = 0.02
        [[inertia]]
        name = "b"
        inertia = 0.05
        [[inertia]]
        name = "c"
        inertia = 0.03
        [[shaft]]
        between = ["ground", "a"]
        stiffness = 800.0
        damping = 0.4
        [[shaft]]
        name = "ab"
        between = ["a", "b"]
        stiffness = 1500.0
        damping = 0.6
        [[shaft]]
        between = ["b", "c"]
        stiffness = 900.0
        damping = 0.9
        [[excitation]]
        at = "a"
        order = 0.5
        amplitude = 3.0
        [[excitation]]
        at = "c"
        order = 1.5
        amplitude = 2.0
        phase = 40.0
    "#;
    let rpm = 600.0;
    let (_, system, r) = run(text, vec![rpm]);
    let omega = rpm * 2.0 * PI / 60.0;
    let cycle = 2.0 * 2.0 * PI / omega; // two revolutions: orders 0.5 and 1.5 repeat
    let torque = |t: f64| vec![3.0 * (0.5 * omega * t).cos(), 0.0, 2.0 * (1.5 * omega * t + 40f64.to_radians()).cos()];
    let (lo, hi) = rk4_steady_extremes(&system, torque, cycle, 60, |x| x[0] - x[1]);
    let synth = values(&r, "twist", "ab", OrderKey::Synthesis)[0];
    assert_relative_eq!(synth, 0.5 * (hi - lo), max_relative = 1e-5);
    // Per order: the last cycle's Fourier content is the single amplitude; checked through the synthesis of
    // each order alone on the angle of c.
    let (lo, hi) = rk4_steady_extremes(&system, torque, cycle, 60, |x| x[2]);
    assert_relative_eq!(values(&r, "angle", "c", OrderKey::Synthesis)[0], 0.5 * (hi - lo), max_relative = 1e-5);
}

#[test]
fn dissipated_power_equals_input_power() {
    // Energy balance: mean input power of the excitation, (1/2) Re(conj(T) i w X), equals the power the
    // damper dissipates, when the damper is the only damping.
    let text = r#"
        [[inertia]]
        name = "hub"
        inertia = 0.2
        [[shaft]]
        between = ["ground", "hub"]
        stiffness = 5.0e4
        [[damper]]
        name = "viscous"
        type = "viscous"
        at = "hub"
        ring_inertia = 0.05
        damping = 4.0
        [[excitation]]
        at = "hub"
        order = 1.0
        amplitude = 50.0
    "#;
    let speeds: Vec<f64> = (1..60).map(|i| i as f64 * 50.0).collect();
    let model = Model::from_toml(text, "t").unwrap();
    let system = System::new(&model, None).unwrap();
    let r = forced::forced_response(
        &system,
        &TorqueSources(&model.excitations),
        &ForcedOptions::default().speed_list_rpm(&speeds),
    )
    .unwrap();
    let ds = forced::kernel::DynamicStiffness::new(&system, 0.0).unwrap();
    let hub = system.nodes[0].dof;
    for (i, rpm) in speeds.iter().enumerate() {
        let w = rpm * 2.0 * PI / 60.0;
        let mut x = vec![c64::new(0.0, 0.0); system.dofs()];
        x[hub] = c64::new(50.0, 0.0);
        let mut s = x.clone();
        ds.solve(w, &mut x, &mut s).unwrap();
        let input = 0.5 * (c64::new(50.0, 0.0).conj() * c64::new(0.0, w) * x[hub]).re;
        let p = values(&r, "damper_power", "viscous", OrderKey::Synthesis)[i];
        assert_relative_eq!(p, input, max_relative = 1e-10);
        assert_relative_eq!(values(&r, "damper_power", "viscous", OrderKey::Order(1.0))[i], p, max_relative = 1e-12);
    }
}

#[test]
fn den_hartog_optimum_absorber() {
    // Main system M, k (undamped); absorber m = mu M tuned to f = 1/(1 + mu) with
    // zeta = c / (2 m w_n), zeta^2 = 3 mu / (8 (1 + mu)^3). Den Hartog: peak |X| k / T = sqrt(1 + 2/mu).
    // His damping optimum is itself approximate (the two fixed points are made maxima on average), so the
    // computed peak lies within 2 % of it; a mistuned absorber is clearly worse.
    let (big_m, k, mu): (f64, f64, f64) = (1.0, 1.0e4, 0.1);
    let m = mu * big_m;
    let wn = (k / big_m).sqrt();
    let f = 1.0 / (1.0 + mu);
    let ka = m * (f * wn).powi(2);
    let zeta = (3.0 * mu / (8.0 * (1.0 + mu).powi(3))).sqrt();
    let c = 2.0 * m * wn * zeta;
    let peak = |ka: f64, c: f64| {
        let text = format!(
            r#"
            [[inertia]]
            name = "main"
            inertia = {big_m}
            [[shaft]]
            between = ["ground", "main"]
            stiffness = {k}
            [[damper]]
            name = "absorber"
            type = "tuned"
            at = "main"
            ring_inertia = {m}
            stiffness = {ka}
            damping = {c}
            [[excitation]]
            at = "main"
            order = 1.0
            amplitude = 1.0
        "#
        );
        // Sweep 0.6 .. 1.4 w_n finely (the peaks are broad with optimum damping).
        let speeds: Vec<f64> = (0..4001).map(|i| (0.6 + 0.8 * i as f64 / 4000.0) * wn * 60.0 / (2.0 * PI)).collect();
        let (_, _, r) = run(&text, speeds);
        values(&r, "angle", "main", OrderKey::Order(1.0)).iter().fold(0.0_f64, |a, &b| a.max(b)) * k
    };
    let best = peak(ka, c);
    let want = (1.0 + 2.0 / mu).sqrt();
    assert!((best - want).abs() / want < 0.02, "peak {best} vs Den Hartog {want}");
    assert!(peak(ka * 1.3, c) > 1.2 * best);
}

#[test]
fn interleaved_solves_equal_single_solves() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/cold-test.toml");
    let model = Model::from_toml(&std::fs::read_to_string(path).unwrap(), path).unwrap();
    let system = System::new(&model, None).unwrap();
    let ds = forced::kernel::DynamicStiffness::new(&system, 0.0).unwrap();
    let n = system.dofs();
    // 7 frequencies: one full group of four and a partial group of three.
    let ws: Vec<f64> = (0..7).map(|k| 50.0 + 311.0 * k as f64).collect();
    let rhs: Vec<Vec<c64>> = (0..7).map(|k| (0..n).map(|i| c64::new((i + k) as f64, 1.0)).collect()).collect();
    let mut many = rhs.clone();
    ds.solve_many(&ws, &mut many).unwrap();
    for (k, w) in ws.iter().enumerate() {
        let mut x = rhs[k].clone();
        let mut s = x.clone();
        ds.solve(*w, &mut x, &mut s).unwrap();
        assert_eq!(x, many[k]);
    }
}

#[test]
fn anti_resonance_of_a_subtree_is_not_a_singularity() {
    // An undamped absorber (k/J = (100 pi)^2) on a damped hub, driven at 50 Hz (order 1 at 3000 rpm): the
    // elimination from the leaves meets a zero pivot, yet D is regular; the ring then turns at T/k (the
    // absorber holds the hub still).
    let text = r#"
        [[inertia]]
        name = "hub"
        inertia = 0.5
        damping = 2.0
        [[shaft]]
        between = ["ground", "hub"]
        stiffness = 1.0e5
        [[inertia]]
        name = "ring"
        inertia = 0.01
        [[shaft]]
        name = "absorber"
        between = ["hub", "ring"]
        stiffness = 986.960440108936
        [[excitation]]
        at = "hub"
        order = 1.0
        amplitude = 1.0
    "#;
    let (_, _, r) = run(text, vec![3000.0]);
    let ring = values(&r, "angle", "ring", OrderKey::Order(1.0))[0];
    assert_relative_eq!(ring, 1.0 / 986.960440108936, max_relative = 1e-6);
    assert!(values(&r, "angle", "hub", OrderKey::Order(1.0))[0] < 1e-9);
}

#[test]
fn engine_throws_must_turn_at_one_speed() {
    let text = r#"
        [[inertia]]
        name = "t1"
        inertia = 0.03
        [[inertia]]
        name = "t2"
        inertia = 0.03
        [[shaft]]
        between = ["t1", "ground"]
        stiffness = 1e6
        [[gear]]
        between = ["t1", "t2"]
        ratio = 0.5
        [engine]
        strokes = 4
        bore = "105 mm"
        stroke = "120 mm"
        connecting_rod = "200 mm"
        cylinders = ["t1", "t2"]
        firing_order = [1, 2]
        reciprocating_mass = "1.9 kg"
        rotating_mass = "1.6 kg"
        compression_ratio = 17.8
        imep = "14 bar"
    "#;
    let err = holzer::Study::from_toml(text, "t").unwrap_err().to_string();
    assert!(err.contains("must turn at one speed"), "{err}");
}

#[test]
fn requested_orders_that_are_not_excited_are_an_input_error() {
    let model = Model::from_toml(SDOF, "t").unwrap();
    let system = System::new(&model, None).unwrap();
    let opts = ForcedOptions::default().speed_list_rpm(&[100.0]).orders(&[0.25]);
    let err = forced::forced_response(&system, &TorqueSources(&model.excitations), &opts).unwrap_err();
    assert!(err.to_string().contains("orders 1"), "{err}");
}

/// `[analysis] orders` chooses the engine's harmonics in the forced response as in the Campbell diagram; a
/// source's order, named in the file, is kept even off the list's grid; `--orders` (options) is exact.
#[test]
fn analysis_orders_choose_the_engine_harmonics_and_keep_every_source() {
    let base =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/two-mass-engine.toml")).unwrap();
    let text =
        format!("{base}\n[[excitation]]\nname = \"ripple\"\nat = \"receiver\"\norder = 3.3\namplitude = \"1 N m\"\n");
    let study = holzer::Study::from_toml(&text, "two-mass-engine+ripple.toml").unwrap();
    let options = ForcedOptions::default().speeds_rpm(1000.0, 2000.0, 500.0);
    let orders = study.forced(&options).unwrap().orders;
    let grid: Vec<f64> = (1..=24).map(|k| 0.5 * k as f64).collect();
    assert_eq!(orders.len(), 25, "{orders:?}");
    assert!(orders.iter().all(|q| grid.contains(q) || *q == 3.3), "{orders:?}");
    let campbell = study.campbell(&holzer::campbell::CampbellOptions::default()).unwrap();
    assert!(campbell.orders.contains(&3.3) && campbell.orders.contains(&12.0) && !campbell.orders.contains(&12.5));
    let exact = study.forced(&options.orders(&[1.0, 3.3])).unwrap().orders;
    assert_eq!(exact, vec![1.0, 3.3]);
}

/// An undamped mode driven exactly at its frequency: the error names the order, the speed and the mode.
#[test]
fn an_exact_undamped_resonance_names_the_mode() {
    let w = 60.0 * holzer::units::RPM_TO_RAD_S;
    let text = format!(
        "[[inertia]]\nname = \"m\"\ninertia = 1.0\n[[shaft]]\nbetween = [\"ground\", \"m\"]\nstiffness = {:e}\n\
         [[excitation]]\nat = \"m\"\norder = 1.0\namplitude = 1.0\n",
        w * w
    );
    let study = holzer::Study::from_toml(&text, "resonance.toml").unwrap();
    let e = study.forced(&ForcedOptions::default().speed_list_rpm(&[60.0])).unwrap_err().to_string();
    assert!(e.contains("order 1 at 60 rpm") && e.contains("mode 1") && e.contains("exactly at resonance"), "{e}");
}

#[test]
fn modal_path_equals_the_dense_solve_with_modal_damping() {
    // Modal damping alone (the cold test: no element damping) takes the modal path, sum over the complete
    // J-normalised basis; it equals an independent dense complex LU of K - w^2 J + i w C_modal, with
    // C_modal = (J Phi) diag(2 zeta w_k) (J Phi)^T built here from the modes, to 1e-10 of the largest
    // amplitude (both exact; rounding of a 19-DOF solve). A geared tree with modal damping too.
    for file in ["cold-test.toml", "geared-branch.toml"] {
        let path = format!("{}/../../examples/{file}", env!("CARGO_MANIFEST_DIR"));
        let mut model = Model::from_toml(&std::fs::read_to_string(&path).unwrap(), &path).unwrap();
        model.modal_damping = 0.03;
        for s in &mut model.shafts {
            s.damping = 0.0;
            s.loss_factor = 0.0;
        }
        for i in &mut model.inertias {
            i.damping = 0.0;
        }
        let system = System::new(&model, None).unwrap();
        if system.inertia.iter().any(|&j| j == 0.0) {
            continue;
        }
        let n = system.dofs();
        let modes = holzer::modal::modes(&system, &holzer::modal::ModalOptions::default().skip_damped(true)).unwrap();
        let k = system.stiffness_matrix();
        let ds = forced::kernel::DynamicStiffness::new(&system, 0.03).unwrap();
        assert!(ds.is_modal(), "{file}");
        for w in [17.0, 300.0, 1234.5, 5000.0] {
            let mut a = faer::Mat::<c64>::from_fn(n, n, |r, c| c64::new(k[(r, c)], 0.0));
            for d in 0..n {
                a[(d, d)] -= c64::new(w * w * system.inertia[d], 0.0);
            }
            for m in modes.modes.iter().filter(|m| !m.rigid_body) {
                let g = 2.0 * 0.03 * 2.0 * PI * m.frequency_hz;
                let jphi: Vec<f64> = (0..n).map(|d| system.inertia[d] * m.dof_shape[d]).collect();
                for r in 0..n {
                    for c in 0..n {
                        a[(r, c)] += c64::new(0.0, w * g * jphi[r] * jphi[c]);
                    }
                }
            }
            let t: Vec<c64> = (0..n).map(|i| c64::new(1.0 + i as f64, -0.5 * i as f64)).collect();
            let rhs = faer::Mat::from_fn(n, 1, |i, _| t[i]);
            use faer::linalg::solvers::Solve;
            let y = a.partial_piv_lu().solve(&rhs);
            let mut x = t.clone();
            let mut scratch = vec![c64::new(0.0, 0.0); n];
            ds.solve(w, &mut x, &mut scratch).unwrap();
            let scale = (0..n).map(|i| y[(i, 0)].norm()).fold(0.0, f64::max);
            for i in 0..n {
                assert!((x[i] - y[(i, 0)]).norm() <= 1e-10 * scale, "{file} at {w}: {} vs {}", x[i], y[(i, 0)]);
            }
        }
    }
}

#[test]
fn a_sweep_is_the_same_on_one_and_two_threads() {
    // Speeds run in parallel, each on its own with its own work buffers: the response on one thread and
    // on two is identical bit for bit (engine orders with a misfire, a damper, every output synthesised;
    // and the cold test's modal path).
    for (file, speeds) in [("inline-four-damper.toml", (800.0, 2400.0, 7.0)), ("cold-test.toml", (300.0, 3000.0, 9.0))]
    {
        let path = format!("{}/../../examples/{file}", env!("CARGO_MANIFEST_DIR"));
        let study = holzer::Study::from_file(&path).unwrap();
        let options = ForcedOptions::default().speeds_rpm(speeds.0, speeds.1, speeds.2);
        let options = if file.starts_with("inline") { options.misfire(2) } else { options };
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| study.forced(&options).unwrap())
        };
        let (one, two) = (run(1), run(2));
        assert!(one.speeds_rpm.len() > 100 && one.series.len() > 100, "{file}");
        assert_eq!(one, two, "{file}");
    }
}

#[test]
fn many_frequencies_in_parallel_equal_single_solves_on_any_thread_count() {
    // 1001 frequencies (above the parallel threshold, a partial block at the end) of the damped in-line
    // four: on one thread and on two the same bits, and each equal to its own single solve (the blocks
    // keep the groups of four lanes).
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/inline-four-damper.toml");
    let model = Model::from_toml(&std::fs::read_to_string(path).unwrap(), path).unwrap();
    let system = System::new(&model, None).unwrap();
    let ds = forced::kernel::DynamicStiffness::new(&system, 0.0).unwrap();
    let n = system.dofs();
    let count = 1001;
    assert!(count > forced::kernel::PARALLEL_FREQUENCIES);
    let ws: Vec<f64> = (0..count).map(|k| 10.0 + 3.7 * k as f64).collect();
    let rhs: Vec<Vec<c64>> = (0..count).map(|k| (0..n).map(|i| c64::new((i + k % 5) as f64, 1.0)).collect()).collect();
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        let mut many = rhs.clone();
        pool.install(|| ds.solve_many(&ws, &mut many)).unwrap();
        many
    };
    let (one, two) = (run(1), run(2));
    assert_eq!(one, two);
    // The same rows in one flat buffer (`solve_many_flat`), on one thread and on two.
    let flat = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        let mut t: Vec<c64> = rhs.concat();
        pool.install(|| ds.solve_many_flat(&ws, &mut t)).unwrap();
        t
    };
    assert_eq!(flat(1), one.concat());
    assert_eq!(flat(2), one.concat());
    let mut short = vec![c64::new(1.0, 0.0); count * n - 1];
    assert!(matches!(ds.solve_many_flat(&ws, &mut short), Err(holzer::Error::Input(_))));
    let mut s = vec![c64::new(0.0, 0.0); n];
    for k in [0, 63, 64, 500, 999, 1000] {
        let mut x = rhs[k].clone();
        ds.solve(ws[k], &mut x, &mut s).unwrap();
        assert_eq!(x, one[k], "frequency {k}");
    }
}

#[test]
fn merged_loads_of_sources_are_their_loads_summed_by_order() {
    // A sweep solves the sources' loads summed per order (`Excitation::merged_loads`, formed without a
    // vector per source): against the one-load-per-source `loads` summed here. The geared branch's three
    // sources plus copies of each on two other nodes (the propeller's order 4 copied to the generator is
    // another order in the reference frame) and a second source of the same order on the same node.
    use holzer::forced::Excitation;
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/geared-branch.toml");
    let text = std::fs::read_to_string(path).unwrap();
    let model = Model::from_toml(&text, path).unwrap_or_else(|e| panic!("{e}"));
    let system = System::new(&model, None).unwrap();
    let mut sources = model.excitations.clone();
    for s in model.excitations.iter() {
        for at in [0, 2] {
            let mut c = s.clone();
            c.at = at;
            c.phase += 0.3;
            sources.push(c);
        }
    }
    sources.push(model.excitations[0].clone());
    let e = TorqueSources(&sources);
    let omega = 70.0;
    let loads = e.loads(&system, omega).unwrap();
    assert_eq!(loads.len(), sources.len());
    let mut summed: Vec<(f64, Vec<c64>)> = Vec::new();
    for l in &loads {
        match summed.iter_mut().find(|(q, _)| (q - l.order).abs() <= 1e-9 * l.order) {
            Some((_, t)) => t.iter_mut().zip(&l.torque).for_each(|(a, b)| *a += b),
            None => summed.push((l.order, l.torque.clone())),
        }
    }
    let merged = e.merged_loads(&system, omega).unwrap();
    assert!(summed.len() >= 5 && summed.len() < sources.len(), "{} orders", summed.len());
    assert_eq!(merged.len(), summed.len());
    for (m, (q, t)) in merged.iter().zip(&summed) {
        assert_eq!(m.order, *q);
        for (a, b) in m.torque.iter().zip(t) {
            assert!((a - b).norm() <= 1e-15 * b.norm(), "order {q}: {a} vs {b}");
        }
    }
}

#[test]
fn a_synthesis_taken_as_a_multiple_of_another_output_equals_the_output_synthesised_alone() {
    // The sweep synthesises a torque of an undamped shaft as its stiffness times the twist's synthesis,
    // a stress as its section factor times the torque's (the same shape at every order, a real factor):
    // every output of the cold test (undamped shafts and damped couplings, stresses) and of the damped
    // in-line four (a damper: a pure dashpot's torque) against the same output computed alone
    // (`ForcedOptions::only`, where nothing is shared). Rounding differs only in the last bits: 1e-13.
    for (file, options) in [
        ("cold-test.toml", ForcedOptions::default().speeds_rpm(300.0, 3000.0, 90.0)),
        ("inline-four-damper.toml", ForcedOptions::default().speeds_rpm(1100.0, 2400.0, 100.0)),
    ] {
        let path = format!("{}/../../examples/{file}", env!("CARGO_MANIFEST_DIR"));
        let study = holzer::Study::from_file(&path).unwrap();
        let all = study.forced(&options).unwrap();
        let mut compared = 0;
        for s in all.series.iter().filter(|s| s.order == OrderKey::Synthesis) {
            let mut one = options.clone();
            one.only = Some(vec![(s.quantity.to_string(), s.at.clone())]);
            let alone = study.forced(&one).unwrap();
            let a = alone.find(s.quantity, &s.at, OrderKey::Synthesis).unwrap();
            for (x, y) in s.values.iter().zip(&a.values) {
                assert!((x - y).abs() <= 1e-13 * y.abs().max(1e-300), "{file}: {}@{}: {x} vs {y}", s.quantity, s.at);
            }
            compared += 1;
        }
        assert!(compared > 20, "{file}: {compared}");
    }
}
