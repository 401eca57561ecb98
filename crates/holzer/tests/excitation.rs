//! Engine excitation: the physics of the cylinder pressure, the gas and inertia torques and their orders, the
//! vector sums, and the errors for bad engine data. Every tolerance is justified where it is used.

use std::f64::consts::PI;

use holzer::excitation::{order_classes, parse_engine_section, vector_sums, Engine, EngineOrders, ExcitationOptions};

mod common;
use common::{node_index, RPM};

fn no_files(name: &str) -> Result<String, String> {
    Err(format!("no file '{name}' in this test"))
}

fn engine(text: &str) -> Engine {
    parse_engine_section(text, &node_index, &no_files).unwrap_or_else(|d| panic!("engine should be valid: {d:#?}"))
}

fn engine_with_files(text: &str, files: &[(&str, String)]) -> Engine {
    let load = |name: &str| {
        files.iter().find(|(n, _)| *n == name).map(|(_, t)| t.clone()).ok_or_else(|| format!("no file '{name}'"))
    };
    parse_engine_section(text, &node_index, &load).unwrap_or_else(|d| panic!("engine should be valid: {d:#?}"))
}

/// A 105 x 120 mm direct-injection diesel, in-line four, CR 17.8, turbocharged.
const I4: &str = r#"
[engine]
strokes = 4
bore = "105 mm"
stroke = "120 mm"
connecting_rod = "192 mm"
cylinders = ["n2", "n3", "n4", "n5"]
firing_order = [1, 3, 4, 2]
reciprocating_mass = "2.2 kg"
rotating_mass = "1.8 kg"
compression_ratio = 17.8
intake_pressure = "2 bar"
imep = "15 bar"
combustion = { start = "-8 deg", duration = "60 deg", wiebe_a = 6.9, wiebe_m = 2.0 }
"#;

fn i4_with(replace: &str, by: &str) -> String {
    assert!(I4.contains(replace), "{replace}");
    I4.replacen(replace, by, 1)
}

fn orders_0_5_to_12() -> Vec<f64> {
    (1..=24).map(|k| 0.5 * k as f64).collect()
}

fn is_multiple(q: f64, of: f64) -> bool {
    let r = q / of;
    (r - r.round()).abs() < 1e-9
}

/// Unit (rigid, in-phase) vector sums: the number of cylinders at the major orders, zero elsewhere.
/// Sums of n unit phasors: rounding is ~n * 1e-16, so 1e-12 is a safe bound for "equal" and "zero".
fn check_majors(e: &Engine, major_every: f64) {
    let n = e.cylinder_count() as f64;
    let orders = orders_0_5_to_12();
    for c in order_classes(e, &orders) {
        if is_multiple(c.order, major_every) {
            assert!(c.major, "order {} should be major", c.order);
            assert!((c.unit_vector_sum - n).abs() < 1e-12, "{c:?}");
        } else {
            assert!(!c.major, "order {} should be minor", c.order);
            assert!(c.unit_vector_sum.abs() < 1e-12, "{c:?}");
        }
    }
    // The same through vector_sums with a rigid shape (1 at every node, including nodes without a cylinder).
    let shape = vec![1.0; 12];
    let sums = vector_sums(e, &[(0, &shape)], &orders);
    for (s, c) in sums.iter().zip(order_classes(e, &orders)) {
        assert!((s.value - c.unit_vector_sum).abs() < 1e-12);
    }
}

#[test]
fn vector_sums_inline_four_majors_2_4_6() {
    check_majors(&engine(I4), 2.0);
}

#[test]
fn vector_sums_inline_six_majors_3_6() {
    let text = i4_with(
        "cylinders = [\"n2\", \"n3\", \"n4\", \"n5\"]\nfiring_order = [1, 3, 4, 2]",
        "cylinders = [\"n2\", \"n3\", \"n4\", \"n5\", \"n6\", \"n7\"]\nfiring_order = [1, 5, 3, 6, 2, 4]",
    );
    let e = engine(&text);
    check_majors(&e, 3.0);
    // Cylinder 5 fires second: 120 deg after cylinder 1.
    assert!((e.firing_angles()[4].to_degrees() - 120.0).abs() < 1e-12);
}

/// A cross-plane V8 with a 90 deg bank angle, firing order 1-8-4-3-6-5-7-2 (throws shared by cylinders 1-2,
/// 3-4, 5-6, 7-8). It fires every 90 deg, so the orders that are multiples of 4 are major (vector sum 8)
/// and every other half order of 0.5..12 has vector sum 0 for a rigid shape. (A flat-plane V8 also fires
/// every 90 deg and has the same major orders; an engine with uneven firing intervals, given by
/// firing_angles, would not.) With these cylinder numbers the even cylinders' axis comes first in the
/// direction of rotation, so it is bank A.
const V8: &str = r#"
[engine]
strokes = 4
bore = "101.6 mm"
stroke = "92 mm"
connecting_rod = "155 mm"
cylinders = ["n1", "n1", "n2", "n2", "n3", "n3", "n4", "n4"]
banks = ["B", "A", "B", "A", "B", "A", "B", "A"]
bank_angle = "90 deg"
firing_order = [1, 8, 4, 3, 6, 5, 7, 2]
reciprocating_mass = "0.9 kg"
rotating_mass = "0.7 kg"
compression_ratio = 10.5
peak_pressure = "70 bar"
"#;

#[test]
fn vector_sums_cross_plane_v8_majors_4_8() {
    let e = engine(V8);
    check_majors(&e, 4.0);
    // Cross-plane crank: the four throws 90 deg apart (at 270, 180, 0, 90 deg from bank A's axis).
    let throws: Vec<f64> = e.throw_angles().iter().map(|a| a.to_degrees()).collect();
    for (j, want) in [270.0, 270.0, 180.0, 180.0, 0.0, 0.0, 90.0, 90.0].iter().enumerate() {
        assert!((throws[j] - want).abs() < 1e-9, "throw of cylinder {}: {}", j + 1, throws[j]);
    }
    // Two pistons per throw: the rotating mass once, the reciprocating mass twice.
    let r = 0.046;
    let lam: f64 = r / 0.155;
    let want = 0.7 * r * r + 2.0 * 0.9 * r * r * (0.5 + lam * lam / 8.0);
    let ni = e.node_inertias();
    assert_eq!(ni.len(), 4);
    for (k, (node, j)) in ni.iter().enumerate() {
        assert_eq!(*node, k + 1);
        assert!((j - want).abs() < 1e-15, "{j} {want}");
    }
}

#[test]
fn v8_banks_that_contradict_the_shared_throws_are_an_error() {
    let text = V8.replace(
        "banks = [\"B\", \"A\", \"B\", \"A\", \"B\", \"A\", \"B\", \"A\"]",
        "banks = [\"A\", \"B\", \"A\", \"B\", \"A\", \"B\", \"A\", \"B\"]",
    );
    let d = parse_engine_section(&text, &node_index, &no_files).unwrap_err();
    assert_eq!(d[0].field, "banks");
    assert!(d[0].message.contains("share one throw"), "{}", d[0].message);
}

#[test]
fn vector_sums_of_a_mode_shape_by_node() {
    let e = engine(I4);
    // Nodes 0 and 1 (damper, pulley) move most but carry no cylinder: the throws' largest |a| is the scale.
    let shape = [3.0, 2.0, 1.0, 0.6, -0.2, -1.0];
    // Order 1: cylinders 1..4 fire at 0, 540, 180, 360 deg -> phasors 1, -1, -1, 1:
    // 1 - 0.6 + 0.2 - 1 = -0.4. Order 2: all phasors 1: 1 + 0.6 - 0.2 - 1 = 0.4.
    let scaled: Vec<f64> = shape.iter().map(|x| -3.0 * x).collect();
    let s = vector_sums(&e, &[(1, &shape), (7, &scaled)], &[1.0, 2.0]);
    assert_eq!(s.len(), 4);
    assert_eq!((s[0].mode, s[0].order), (1, 1.0));
    assert_eq!((s[3].mode, s[3].order), (7, 2.0));
    // Rounding of four products: 1e-14.
    for v in &s {
        assert!((v.value - 0.4).abs() < 1e-14, "{v:?}");
    }
    let json = serde_json::to_string(&s[0]).unwrap();
    assert!(json.starts_with("{\"mode\":1,\"number\":1,\"order\":1.0,\"value\":"), "{json}");
}

#[test]
fn gas_torque_is_pressure_times_displacement_derivative() {
    let e = engine(I4);
    let area = PI / 4.0 * 0.105 * 0.105;
    let p = 80e5;
    // Central difference of x with h = 1e-5 rad: truncation h^2/6 |x'''| <= 1e-11 m, rounding
    // 1e-16 * 0.12 m / 1e-5 = 1e-12 m; so |x'_num - x'| < 1e-10 m against x' up to 0.06 m.
    let h = 1e-5;
    for k in 0..720 {
        let theta = (k as f64 + 0.3) * PI / 180.0;
        let dx = (e.piston_displacement(theta + h) - e.piston_displacement(theta - h)) / (2.0 * h);
        let want = (p - 1e5) * area * dx;
        let got = e.gas_torque(theta, p);
        assert!((got - want).abs() < 1e-10 * (p - 1e5) * area, "theta {k} deg: {got} {want}");
        // And the second derivative the inertia torque uses, against a difference of the first.
        let ddx = (e.piston_lever(theta + h) - e.piston_lever(theta - h)) / (2.0 * h);
        assert!((e.piston_acceleration_factor(theta) - ddx).abs() < 1e-10);
    }
    // Slider-crank end points: x(0) = 0, x(pi) = stroke.
    assert!(e.piston_displacement(0.0).abs() < 1e-15);
    assert!((e.piston_displacement(PI) - 0.12).abs() < 1e-15);
}

#[test]
fn inertia_torque_is_the_rate_of_change_of_kinetic_energy() {
    // -m w^2 x' x'' = -d/dtheta (m w^2 x'^2 / 2): differences as above, bound 1e-9 of m r^2 w^2.
    let e = engine(I4);
    let w = 2000.0 * RPM;
    let scale = 2.2 * 0.06 * 0.06 * w * w;
    let h = 1e-5;
    let ke = |t: f64| 0.5 * 2.2 * w * w * e.piston_lever(t).powi(2);
    for k in 0..360 {
        let t = (k as f64 + 0.7) * PI / 180.0;
        let want = -(ke(t + h) - ke(t - h)) / (2.0 * h);
        assert!((e.inertia_torque(t, w) - want).abs() < 1e-9 * scale);
    }
}

/// An engine with given lambda (crank radius 50 mm), unit reciprocating mass, no gas torque (motored at
/// zero pressure difference is not possible, so the inertia spectrum is read on its own).
fn lambda_engine(lambda: f64) -> Engine {
    engine(&format!(
        r#"
[engine]
strokes = 4
bore = "100 mm"
stroke = "100 mm"
connecting_rod = {}
cylinders = ["n0"]
firing_angles = [0]
reciprocating_mass = 1.0
rotating_mass = 0.0
compression_ratio = 16
motored = true
"#,
        0.05 / lambda
    ))
}

#[test]
fn inertia_torque_orders_match_the_small_lambda_series() {
    // Series (derived by expanding -x' x'' in lambda to lambda^4 and projecting on sin k theta):
    // T / (m r^2 w^2) = (lambda/4 + lambda^3/16) sin t - (1/2 + lambda^4/32) sin 2t
    //   - (3 lambda/4 + 9 lambda^3/32) sin 3t - (lambda^2/4 + lambda^4/8) sin 4t + 5 lambda^3/32 sin 5t
    //   + 3 lambda^4/32 sin 6t + O(lambda^5).
    // The next terms are at most 81/512 lambda^5 (order 3) plus lambda^6/16, so each coefficient must
    // agree to 0.25 lambda^5 (FFT aliasing of these fast-decaying harmonics is below 1e-12).
    let w = 1000.0 * RPM;
    for lambda in [0.1, 0.25, 0.35] {
        let e = lambda_engine(lambda);
        let o = e.orders(w, &ExcitationOptions::default()).unwrap();
        let m_r2_w2 = 1.0 * 0.05 * 0.05 * w * w;
        let l = lambda;
        let series = [
            l / 4.0 + l.powi(3) / 16.0,
            -0.5 - l.powi(4) / 32.0,
            -0.75 * l - 9.0 * l.powi(3) / 32.0,
            -l * l / 4.0 - l.powi(4) / 8.0,
            5.0 * l.powi(3) / 32.0,
            3.0 * l.powi(4) / 32.0,
        ];
        let tol = 0.25 * l.powi(5);
        for (k, b) in series.iter().enumerate() {
            let q = (k + 1) as f64;
            let h = o.single_cylinder_inertia.harmonics[o.order_index(q).unwrap()];
            // b sin(q t) = Re(A e^{i q t}) with A = -i b.
            let got_b = -h.im / m_r2_w2;
            assert!((got_b - b).abs() < tol, "lambda {l}, order {q}: {got_b} vs series {b}");
            assert!(h.re.abs() / m_r2_w2 < 1e-12, "cosine part of order {q}");
        }
        // A reciprocating mass at constant speed repeats every revolution: no half orders, zero mean.
        for h in &o.single_cylinder_inertia.harmonics {
            if !is_multiple(h.order, 1.0) {
                assert!(h.amplitude / m_r2_w2 < 1e-12);
            }
        }
        assert!(o.single_cylinder_inertia.mean.abs() / m_r2_w2 < 1e-12);
    }
}

#[test]
fn mean_mechanism_inertia_is_the_mean_of_m_x_prime_squared() {
    // The exact mean of m_rec x'^2 over a revolution is m_rec r^2 (1/2 + lambda^2/8 + lambda^4/16
    // + 5 lambda^6/128 + 7 lambda^8/256 + ...) (series of x'^2 in lambda, averaged): the closed form
    // m_rec r^2 (1/2 + lambda^2/8) falls short of a fine quadrature (1e5 points, spectrally accurate for this
    // smooth periodic function) by the lambda^4, lambda^6 and lambda^8 terms; what is left (lambda^10 and
    // on, ~2e-4 of them at lambda = 0.31) is inside 1e-3.
    let e = engine(I4);
    let r: f64 = 0.06;
    let lam = r / 0.192;
    let n = 100_000;
    let mean: f64 = (0..n).map(|k| e.piston_lever(2.0 * PI * k as f64 / n as f64).powi(2)).sum::<f64>() / n as f64;
    let exact = 1.8 * r * r + 2.2 * mean;
    let diff = exact - e.mean_mechanism_inertia();
    let lead = 2.2 * r * r * (lam.powi(4) / 16.0 + 5.0 * lam.powi(6) / 128.0 + 7.0 * lam.powi(8) / 256.0);
    assert!((diff - lead).abs() < 1e-3 * lead, "{diff} {lead}");
}

/// The cycle work of one cylinder from the engine's pressure, by the trapezoid rule on 0.01 deg steps
/// (independent of the model's own tables and quadrature).
fn cycle_work(e: &Engine, speed: f64) -> f64 {
    let n = 72_000;
    let cycle = e.cycle_angle();
    (0..n)
        .map(|k| {
            let t = cycle * k as f64 / n as f64;
            let p = e.pressure(t, speed);
            p * e.piston_area() * e.piston_lever(t) * cycle / n as f64
        })
        .sum()
}

#[test]
fn mean_gas_torque_times_speed_is_the_indicated_power_from_imep() {
    // Indicated power of the engine: P_i = imep V_s n_cyl N / (60 strokes/2) with N in rpm (one working
    // stroke per cylinder every strokes/2 revolutions). The built-in model scales its heat release so that
    // the cycle work is imep V_s; the mean torque of the FFT (4096 samples per cycle, trapezoid rule of a
    // periodic function with kinks at BDC and the Wiebe start) differs from the exact mean by ~1e-7, so
    // 1e-5 relative.
    let e = engine(I4);
    let imep = 15e5;
    let vs = PI / 4.0 * 0.105 * 0.105 * 0.12;
    for rpm in [800.0, 1500.0, 2200.0] {
        let w = rpm * RPM;
        let o = e.orders(w, &ExcitationOptions::default()).unwrap();
        let p_i = imep * vs * 4.0 * rpm / (60.0 * 2.0);
        let p = o.total.mean * w;
        assert!((p - p_i).abs() < 1e-5 * p_i, "{rpm} rpm: {p} W vs {p_i} W");
        // The inertia torque adds nothing on average, and the crankcase pressure does no cycle work.
        assert!((o.single_cylinder.mean - o.single_cylinder_gas.mean).abs() < 1e-9 * o.single_cylinder_gas.mean);
    }
    // A two-stroke works every revolution: P_i = imep V_s n_cyl N / 60; orders are whole numbers, and the
    // four cylinders at 90 deg make 4, 8, 12 the major orders.
    let two = engine(&i4_with("strokes = 4", "strokes = 2"));
    let w = 1500.0 * RPM;
    let o = two.orders(w, &ExcitationOptions::default()).unwrap();
    let p_i = imep * vs * 4.0 * 1500.0 / 60.0;
    assert!((o.total.mean * w - p_i).abs() < 1e-5 * p_i);
    assert_eq!(o.orders[..3], [1.0, 2.0, 3.0]);
    assert!((two.firing_angles()[2].to_degrees() - 90.0).abs() < 1e-12);
    let classes = order_classes(&two, &o.orders);
    for c in classes.iter().take(12) {
        assert_eq!(c.major, is_multiple(c.order, 4.0), "{c:?}");
    }
    // Independently: the cycle work of the pressure curve is imep V_s (0.01 deg trapezoid: 1e-6).
    let w = cycle_work(&e, 1500.0 * RPM);
    assert!((w / vs - imep).abs() < 1e-5 * imep, "imep {}", w / vs);
}

#[test]
fn mean_of_the_fft_is_the_mean_of_the_torque() {
    // The FFT mean (4096 samples) against the mean of T(theta) on 0.005 deg steps (144000 samples), for a
    // firing cylinder at 1800 rpm: both are trapezoid rules of one periodic function; the difference comes
    // from the kinks (O(h^2)): 1e-6 of the largest torque amplitude bounds it.
    let e = engine(I4);
    let w = 1800.0 * RPM;
    let o = e.orders(w, &ExcitationOptions::default()).unwrap();
    let n = 144_000;
    let opts = ExcitationOptions::default();
    let mean: f64 =
        (0..n).map(|k| e.cylinder_torque(0, 4.0 * PI * k as f64 / n as f64, w, &opts).unwrap().total()).sum::<f64>()
            / n as f64;
    let scale = o.single_cylinder.harmonics[0].amplitude;
    assert!((o.cylinders[0].torque.mean - mean).abs() < 1e-6 * scale, "{} {mean}", o.cylinders[0].torque.mean);
    // The total is the sum of the cylinders.
    let sum: f64 = o.cylinders.iter().map(|c| c.torque.mean).sum();
    assert!((o.total.mean - sum).abs() < 1e-12 * sum.abs());
}

#[test]
fn order_phases_follow_the_firing_angles_and_rebuild_the_torque() {
    // A motored engine (smooth curve) with orders up to 200: the series mean + sum Re(A_jq e^{i q phi})
    // rebuilds T_j(phi) from cylinder_torque; truncation beyond order 200 and the 4096-point sampling leave
    // < 1e-4 of the peak torque. A_jq = A_1q exp(-i q alpha_j) for identical cylinders (rounding 1e-12).
    let text = i4_with(
        "imep = \"15 bar\"\ncombustion = { start = \"-8 deg\", duration = \"60 deg\", wiebe_a = 6.9, wiebe_m = 2.0 }",
        "motored = true",
    );
    let e = engine(&text);
    let w = 1200.0 * RPM;
    let o = e.analyzer().max_order(200.0).orders(w, &ExcitationOptions::default()).unwrap();
    assert_eq!(o.orders.len(), 400);
    let opts = ExcitationOptions::default();
    let peak = (0..720)
        .map(|k| e.cylinder_torque(0, (k as f64).to_radians(), w, &opts).unwrap().total().abs())
        .fold(0.0, f64::max);
    for (j, c) in o.cylinders.iter().enumerate() {
        let alpha = e.firing_angles()[j];
        for (k, &q) in o.orders.iter().enumerate() {
            let want = o.amplitude(0, k) * faer::c64::from_polar(1.0, -q * alpha);
            assert!((c.torque.harmonics[k].complex() - want).norm() < 1e-12 * peak);
        }
        for step in 0..72 {
            let phi = (step as f64 * 10.0 + 3.0).to_radians();
            let series: f64 = c.torque.mean
                + c.torque
                    .harmonics
                    .iter()
                    .map(|h| (h.complex() * faer::c64::from_polar(1.0, h.order * phi)).re)
                    .sum::<f64>();
            let direct = e.cylinder_torque(j, phi, w, &opts).unwrap().total();
            assert!(
                (series - direct).abs() < 1e-4 * peak,
                "cylinder {} at {} deg: {series} vs {direct}",
                j + 1,
                phi.to_degrees()
            );
        }
    }
}

fn half_order_amplitudes(o: &EngineOrders) -> Vec<(f64, f64, f64)> {
    [0.5, 1.0, 1.5]
        .iter()
        .map(|&q| {
            let k = o.order_index(q).unwrap();
            (q, o.total.harmonics[k].amplitude, o.single_cylinder_gas.harmonics[k].amplitude)
        })
        .collect()
}

#[test]
fn a_misfire_brings_up_the_half_orders_of_an_inline_four() {
    let e = engine(I4);
    let w = 1800.0 * RPM;
    let normal = e.orders(w, &ExcitationOptions::default()).unwrap();
    // Firing normally, orders 0.5, 1, 1.5 cancel between the cylinders (to rounding: 1e-12 of one
    // cylinder's amplitude).
    for (q, total, single) in half_order_amplitudes(&normal) {
        assert!(total < 1e-12 * single, "order {q}: {total} vs {single}");
    }
    let mis = e.orders(w, &ExcitationOptions { misfire: Some(3), cut_out: None }).unwrap();
    assert_eq!(mis.cylinders[2].state, "misfire");
    // With cylinder 3 misfiring the half orders of the total are the difference between its firing and its
    // motored torque: comparable to one cylinder's gas torque (the motored curve keeps part of it, so at
    // 1.5 it is half of it; we ask for 0.3..1.5 times).
    let motored = {
        let text = i4_with(
            "imep = \"15 bar\"\ncombustion = { start = \"-8 deg\", duration = \"60 deg\", wiebe_a = 6.9, wiebe_m = 2.0 }",
            "motored = true",
        );
        engine(&text).orders(w, &ExcitationOptions::default()).unwrap()
    };
    for (q, total, single) in half_order_amplitudes(&mis) {
        let k = mis.order_index(q).unwrap();
        let diff = (normal.single_cylinder_gas.harmonics[k].complex()
            - motored.single_cylinder_gas.harmonics[k].complex())
        .norm();
        assert!((total - diff).abs() < 1e-9 * diff, "order {q}: {total} vs {diff}");
        assert!(total > 0.3 * single && total < 1.5 * single, "order {q}: {total} vs one cylinder {single}");
    }
    // A cylinder cut out removes its whole gas torque: the half orders are exactly one cylinder's gas orders.
    let cut = e.orders(w, &ExcitationOptions { misfire: None, cut_out: Some(2) }).unwrap();
    for (q, total, single) in half_order_amplitudes(&cut) {
        assert!((total - single).abs() < 1e-9 * single, "order {q}");
    }
    // The mean torque falls by one cylinder's share.
    assert!((cut.total.mean - 0.75 * normal.total.mean).abs() < 1e-9 * normal.total.mean);
    // No such cylinder.
    let err = e.orders(w, &ExcitationOptions { misfire: Some(5), cut_out: None }).unwrap_err();
    assert!(err.to_string().contains("cylinders 1..4"), "{err}");
}

#[test]
fn peak_pressure_target_is_met() {
    // The heat release is bisected on the 0.25 deg table nodes; between nodes the exact curve can rise by
    // ~ p'' h^2 / 8 near the peak: 1e-4 relative bounds it.
    let e = engine(V8);
    let max = (0..72_000).map(|k| e.pressure(4.0 * PI * k as f64 / 72_000.0, 0.0)).fold(0.0, f64::max);
    assert!((max - 70e5).abs() < 1e-4 * 70e5, "{max}");
    // Motored: peak p_in CR^n at TDC exactly (closed form, rounding only).
    let text = i4_with(
        "imep = \"15 bar\"\ncombustion = { start = \"-8 deg\", duration = \"60 deg\", wiebe_a = 6.9, wiebe_m = 2.0 }",
        "motored = true",
    );
    let m = engine(&text);
    let want = 2e5 * 17.8f64.powf(1.35);
    assert!((m.pressure(0.0, 0.0) - want).abs() < 1e-12 * want);
    // Symmetric about TDC, intake pressure during gas exchange.
    assert!((m.pressure(0.7, 0.0) - m.pressure(-0.7, 0.0)).abs() < 1e-9 * want);
    assert_eq!(m.pressure(1.5 * PI, 0.0), 2e5);
}

/// A CSV of the engine's own pressure on 0.5 deg steps from `start` deg.
fn csv_of(e: &Engine, start: f64, column: &str, scale: f64) -> String {
    let mut s = format!("crank_angle_deg,{column}\n");
    for k in 0..1440 {
        let a = start + 0.5 * k as f64;
        s.push_str(&format!("{a},{}\n", e.pressure(a.to_radians(), 0.0) / scale));
    }
    s
}

const MEASURED: &str =
    "imep = \"15 bar\"\ncombustion = { start = \"-8 deg\", duration = \"60 deg\", wiebe_a = 6.9, wiebe_m = 2.0 }";

#[test]
fn measured_curves_reproduce_the_model_they_were_taken_from() {
    let model = engine(I4);
    let csv = csv_of(&model, 0.0, "pressure_bar", 1e5);
    let measured = engine_with_files(&i4_with(MEASURED, "pressure = \"p.csv\""), &[("p.csv", csv)]);
    // The same curve from -360 deg in MPa.
    let csv2 = csv_of(&model, -360.0, "pressure_mpa", 1e6);
    let measured2 = engine_with_files(&i4_with(MEASURED, "pressure = \"q.csv\""), &[("q.csv", csv2)]);
    let w = 1500.0 * RPM;
    let a = model.orders(w, &ExcitationOptions::default()).unwrap();
    let b = measured.orders(w, &ExcitationOptions::default()).unwrap();
    let c = measured2.orders(w, &ExcitationOptions::default()).unwrap();
    // Linear interpolation of 0.5 deg samples: error ~ p'' h^2 / 8, ~0.1 % of the pressure rise near the
    // peak and far less of the low orders' amplitudes: 2e-3 of the first order's amplitude.
    let scale = a.single_cylinder.harmonics[0].amplitude;
    for k in 0..a.orders.len() {
        let d = (a.single_cylinder.harmonics[k].complex() - b.single_cylinder.harmonics[k].complex()).norm();
        assert!(d < 2e-3 * scale, "order {}: {d}", a.orders[k]);
        // The two files hold the same samples: equal to rounding of the text (1e-9).
        let d2 = (b.single_cylinder.harmonics[k].complex() - c.single_cylinder.harmonics[k].complex()).norm();
        assert!(d2 < 1e-9 * scale, "order {}: {d2}", a.orders[k]);
    }
    assert!((a.total.mean - b.total.mean).abs() < 1e-3 * a.total.mean);
    // No compression ratio with measured curves: the misfire has no motored curve to use.
    let no_cr = engine_with_files(
        &i4_with(MEASURED, "pressure = \"p.csv\"").replace("compression_ratio = 17.8\n", ""),
        &[("p.csv", csv_of(&model, 0.0, "pressure_bar", 1e5))],
    );
    let err = no_cr.orders(w, &ExcitationOptions { misfire: Some(1), cut_out: None }).unwrap_err();
    assert!(err.to_string().contains("compression_ratio"), "{err}");
    // With it, the motored curve starts from the measured pressure at BDC before firing TDC (2 bar here).
    assert!((measured.effective_intake_pressure(w) - 2e5).abs() < 1e-6);
    assert!(measured.orders(w, &ExcitationOptions { misfire: Some(1), cut_out: None }).is_ok());
}

#[test]
fn measured_curves_are_interpolated_in_speed() {
    let lo = engine(&i4_with("imep = \"15 bar\"", "imep = \"10 bar\""));
    let hi = engine(&i4_with("imep = \"15 bar\"", "imep = \"20 bar\""));
    let files = [("lo.csv", csv_of(&lo, 0.0, "pressure_bar", 1e5)), ("hi.csv", csv_of(&hi, 0.0, "pressure_pa", 1.0))];
    // Given in descending speed order: sorted on reading.
    let e = engine_with_files(
        &i4_with(
            MEASURED,
            "pressure = [{ file = \"hi.csv\", speed = \"2200 rpm\" }, { file = \"lo.csv\", speed = \"1200 rpm\" }]",
        ),
        &files,
    );
    for deg in [-30.0, 0.0, 10.0, 45.0, 200.0] {
        let t = f64::to_radians(deg);
        let p_lo = e.pressure(t, 1200.0 * RPM);
        let p_hi = e.pressure(t, 2200.0 * RPM);
        // Halfway in speed: the mean of the two (rounding 1e-12); clamped outside the speed range.
        assert!((e.pressure(t, 1700.0 * RPM) - 0.5 * (p_lo + p_hi)).abs() < 1e-12 * p_hi);
        assert_eq!(e.pressure(t, 500.0 * RPM), p_lo);
        assert_eq!(e.pressure(t, 3000.0 * RPM), p_hi);
    }
    // The mean torque at 1700 rpm is halfway between 10 and 20 bar imep (interpolation of 0.5 deg samples,
    // as above: 1e-3).
    let w = 1700.0 * RPM;
    let o = e.orders(w, &ExcitationOptions::default()).unwrap();
    let vs = PI / 4.0 * 0.105 * 0.105 * 0.12;
    let want = 15e5 * vs / (4.0 * PI);
    assert!((o.single_cylinder_gas.mean - want).abs() < 1e-3 * want);
}

// ---- Bad engine data ----

/// The diagnostics of a bad engine text (with the given pressure files).
fn errors(text: &str, files: &[(&str, &str)]) -> Vec<holzer::error::Diagnostic> {
    let load = |name: &str| {
        files
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, t)| t.to_string())
            .ok_or_else(|| "No such file or directory".to_string())
    };
    match parse_engine_section(text, &node_index, &load) {
        Ok(_) => panic!("should be rejected:\n{text}"),
        Err(d) => d,
    }
}

/// The one diagnostic of a bad text: its field, that its message has every `needle`, and that its span
/// points at `at`.
fn one_error(text: &str, files: &[(&str, &str)], field: &str, needles: &[&str], at: &str) {
    let d = errors(text, files);
    assert_eq!(d.len(), 1, "{d:#?}");
    let d = &d[0];
    assert_eq!(d.element, "[engine]");
    assert_eq!(d.field, field, "{d:#?}");
    for n in needles {
        assert!(d.message.contains(n), "'{n}' not in: {}", d.message);
    }
    let span = d.span.clone().expect("a span");
    assert!(text[span.clone()].contains(at), "span points at '{}', not '{at}'", &text[span]);
}

#[test]
fn firing_order_not_a_permutation() {
    one_error(
        &i4_with("firing_order = [1, 3, 4, 2]", "firing_order = [1, 3, 3, 2]"),
        &[],
        "firing_order",
        &["permutation of 1..4", "repeated: 3", "missing: 4"],
        "[1, 3, 3, 2]",
    );
    one_error(
        &i4_with("firing_order = [1, 3, 4, 2]", "firing_order = [1, 3, 4]"),
        &[],
        "firing_order",
        &["permutation", "got 3 entries"],
        "[1, 3, 4]",
    );
    one_error(
        &i4_with("firing_order = [1, 3, 4, 2]", "firing_order = [1, 3, 5, 2]"),
        &[],
        "firing_order",
        &["cylinder 5 does not exist"],
        "5",
    );
    one_error(
        &i4_with("firing_order = [1, 3, 4, 2]", "firing_angles = [0, 540, 180]"),
        &[],
        "firing_angles",
        &["3 firing angles for 4 cylinders"],
        "[0, 540, 180]",
    );
    one_error(
        &i4_with("firing_order = [1, 3, 4, 2]", "firing_angles = [0, 540, 180, 720]"),
        &[],
        "firing_angles",
        &["cylinder 4", "outside [0, 720) deg"],
        "720",
    );
}

#[test]
fn rod_shorter_than_crank_radius() {
    one_error(
        &i4_with("connecting_rod = \"192 mm\"", "connecting_rod = \"55 mm\""),
        &[],
        "connecting_rod",
        &["longer than the crank radius stroke/2 = 60 mm", "got 55 mm"],
        "\"55 mm\"",
    );
}

#[test]
fn other_bad_engine_values() {
    one_error(&i4_with("strokes = 4", "strokes = 3"), &[], "strokes", &["must be 2 or 4"], "3");
    one_error(
        &i4_with("reciprocating_mass = \"2.2 kg\"", "reciprocating_mass = -2.2"),
        &[],
        "reciprocating_mass",
        &["zero or positive"],
        "-2.2",
    );
    one_error(
        &i4_with("\"n4\", \"n5\"]", "\"n4\", \"crank5\"]"),
        &[],
        "cylinders",
        &["unknown node 'crank5'"],
        "crank5",
    );
    one_error(&i4_with("bore = \"105 mm\"", "bore = \"105 kg\""), &[], "bore", &["not a unit of a length"], "105 kg");
    one_error(
        &i4_with("imep = \"15 bar\"", "imep = \"15 bar\"\nmotored = true"),
        &[],
        "motored",
        &["give only one of"],
        "true",
    );
    one_error(&i4_with(MEASURED, ""), &[], "pressure", &["missing the cylinder pressure"], "[engine]");
    one_error(
        &i4_with("imep = \"15 bar\"", "peak_pressure = \"80 bar\""),
        &[],
        "peak_pressure",
        &["not above the motored peak"],
        "80 bar",
    );
    one_error(
        &i4_with("compression_ratio = 17.8", "compression_ratio = 0.9"),
        &[],
        "compression_ratio",
        &["greater than 1"],
        "0.9",
    );
    // Unknown keys are errors (the parser's own message).
    let d = errors(&i4_with("bore =", "bores = \"1 m\"\nbore ="), &[]);
    assert!(d[0].message.contains("unknown field `bores`"), "{}", d[0].message);
}

fn with_file(name: &str) -> String {
    i4_with(MEASURED, &format!("pressure = \"{name}\""))
}

#[test]
fn pressure_file_with_wrong_columns_or_units() {
    one_error(
        &with_file("p.csv"),
        &[("p.csv", "angle,pressure_bar\n0,1\n")],
        "pressure",
        &[
            "'p.csv'",
            "unknown column 'angle'",
            "columns found: 'angle', 'pressure_bar'",
            "expected 'crank_angle_deg' and exactly one of 'pressure_bar', 'pressure_pa', 'pressure_mpa'",
        ],
        "p.csv",
    );
    one_error(
        &with_file("p.csv"),
        &[("p.csv", "crank_angle_deg,pressure_psi\n0,1\n")],
        "pressure",
        &["unknown column 'pressure_psi'", "bar, Pa or MPa"],
        "p.csv",
    );
    one_error(
        &with_file("p.csv"),
        &[("p.csv", "crank_angle_deg\n0\n")],
        "pressure",
        &["missing pressure column", "columns found: 'crank_angle_deg'"],
        "p.csv",
    );
    one_error(
        &with_file("p.csv"),
        &[("p.csv", "crank_angle_deg,pressure_bar,pressure_pa\n0,1,1\n")],
        "pressure",
        &["more than one pressure column"],
        "p.csv",
    );
    one_error(&with_file("nope.csv"), &[], "pressure", &["cannot read 'nope.csv'", "No such file"], "nope.csv");
}

/// A 1 deg curve over 0..719 with the given replacement of one line.
fn curve_with(line: usize, text: &str) -> String {
    let mut s = String::from("crank_angle_deg,pressure_bar\n");
    for k in 0..720 {
        if k + 2 == line {
            s.push_str(text);
        } else {
            s.push_str(&format!("{k},{}", 2.0 + (k as f64).to_radians().cos()));
        }
        s.push('\n');
    }
    s
}

#[test]
fn pressure_file_with_bad_cells_order_or_span() {
    one_error(
        &with_file("p.csv"),
        &[("p.csv", &curve_with(7, "5,abc"))],
        "pressure",
        &["line 7, column 'pressure_bar': 'abc' is not a number"],
        "p.csv",
    );
    one_error(
        &with_file("p.csv"),
        &[("p.csv", &curve_with(9, "6,2.0"))],
        "pressure",
        &["line 9: crank_angle_deg 6 does not increase from 6 on line 8"],
        "p.csv",
    );
    one_error(
        &with_file("p.csv"),
        &[("p.csv", &curve_with(12, "10"))],
        "pressure",
        &["line 12", "1 cells where the header has 2"],
        "p.csv",
    );
    one_error(
        &with_file("p.csv"),
        &[("p.csv", &curve_with(5, "3,-1"))],
        "pressure",
        &["line 5", "negative; pressures are absolute"],
        "p.csv",
    );
    let short: String = curve_with(0, "").lines().take(542).collect::<Vec<_>>().join("\n");
    one_error(
        &with_file("p.csv"),
        &[("p.csv", &short)],
        "pressure",
        &["cover 540 deg of the 720 deg cycle of a four-stroke engine"],
        "p.csv",
    );
    // A closing row one cycle after the first is accepted (dropped); more than a cycle is not.
    let closed = format!("{}720,3\n", curve_with(0, ""));
    let files = [("p.csv", closed)];
    engine_with_files(&with_file("p.csv"), &files);
    let over = format!("{}721,3\n", curve_with(0, ""));
    one_error(&with_file("p.csv"), &[("p.csv", &over)], "pressure", &["more than the 720 deg cycle"], "p.csv");
    // Several curves need their speeds.
    let ok = curve_with(0, "");
    one_error(
        &i4_with(MEASURED, "pressure = [{ file = \"a.csv\" }, { file = \"b.csv\", speed = \"2000 rpm\" }]"),
        &[("a.csv", &ok), ("b.csv", &ok)],
        "pressure",
        &["entry 1 ('a.csv'): missing speed"],
        "a.csv",
    );
    one_error(
        &i4_with(MEASURED, "pressure = [{ file = \"a.csv\", rpm = 1200 }]"),
        &[("a.csv", &ok)],
        "pressure",
        &["entry 1: unknown key 'rpm'"],
        "a.csv",
    );
}

#[test]
fn one_analyzer_over_many_speeds_equals_a_direct_transform_of_the_total_torque() {
    // The analyzer transforms the inertia torque once (at 1 rad/s, scaled by w^2) and the gas torque per
    // speed; reused over speeds (and with a misfire and a cut-out), each cylinder's harmonics equal a direct
    // DFT of its total torque T(theta, w) on the same samples, to 1e-10 of the largest harmonic (both sum
    // the same samples; the difference is the FFT's rounding).
    let e = engine(I4);
    check_against_direct_transform(
        &e,
        &[
            (800.0, ExcitationOptions::default()),
            (2400.0, ExcitationOptions { misfire: Some(2), ..Default::default() }),
            (1500.0, ExcitationOptions { cut_out: Some(3), ..Default::default() }),
        ],
    );
    // Measured curves at two speeds with different intake pressures (no `intake_pressure`, so the motored
    // curve of a misfire starts from the measured pressure at BDC, which moves with speed): below, at, between
    // and above the curves' speeds, where the analyzer combines per-curve and per-intake-pressure spectra.
    let lo = engine(&i4_with("imep = \"15 bar\"", "imep = \"10 bar\""));
    let hi = engine(&i4_with("imep = \"15 bar\"", "imep = \"20 bar\"").replace("\"2 bar\"", "\"2.6 bar\""));
    let files = [("lo.csv", csv_of(&lo, 0.0, "pressure_bar", 1e5)), ("hi.csv", csv_of(&hi, 0.0, "pressure_bar", 1e5))];
    let text = i4_with(
        MEASURED,
        "pressure = [{ file = \"lo.csv\", speed = \"1200 rpm\" }, { file = \"hi.csv\", speed = \"2200 rpm\" }]",
    )
    .replace("intake_pressure = \"2 bar\"\n", "");
    let m = engine_with_files(&text, &files);
    assert!(m.effective_intake_pressure(1700.0 * RPM) > 2.2e5, "the intake pressure moves with speed");
    let misfire = ExcitationOptions { misfire: Some(3), ..Default::default() };
    check_against_direct_transform(
        &m,
        &[
            (900.0, misfire),
            (1200.0, misfire),
            (1700.0, misfire),
            (1950.0, ExcitationOptions::default()),
            (2600.0, misfire),
        ],
    );
}

/// One analyzer used at every (speed, options) in turn against a direct DFT of each cylinder's total torque.
fn check_against_direct_transform(e: &Engine, cases: &[(f64, ExcitationOptions)]) {
    let mut a = e.analyzer();
    let n = a.samples();
    for &(rpm, options) in cases {
        let w = rpm * RPM;
        let o = a.orders(w, &options).unwrap();
        let step = o.orders[0];
        for (j, c) in o.cylinders.iter().enumerate() {
            let alpha = e.spec().firing_angles[j];
            let samples: Vec<f64> = (0..n)
                .map(|i| e.cylinder_torque(j, alpha + 4.0 * PI * i as f64 / n as f64, w, &options).unwrap().total())
                .collect();
            let scale = c.torque.harmonics.iter().map(|h| h.amplitude).fold(0.0, f64::max).max(1.0);
            for (k, h) in c.torque.harmonics.iter().enumerate().take(24) {
                // Order q = (k + 1) step per revolution: (k + 1) cycles of the local angle over the working cycle.
                let (mut re, mut im) = (0.0, 0.0);
                for (i, t) in samples.iter().enumerate() {
                    let phi = 2.0 * PI * (k + 1) as f64 * i as f64 / n as f64;
                    re += t * phi.cos();
                    im -= t * phi.sin();
                }
                let direct = faer::c64::new(2.0 * re / n as f64, 2.0 * im / n as f64);
                // The analyzer reports the harmonic in the crank's frame: the local one times exp(-i q alpha).
                let local = h.complex() * faer::c64::from_polar(1.0, h.order * alpha);
                assert!(
                    (local - direct).norm() < 1e-10 * scale,
                    "{rpm} rpm, cylinder {}, order {}: {local} vs {direct}",
                    j + 1,
                    h.order
                );
                assert!((h.order - (k + 1) as f64 * step).abs() < 1e-12);
            }
        }
    }
}
