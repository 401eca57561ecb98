//! The centrifugal pendulum absorber (`[[damper]] type = "pendulum"`): its forced response against an
//! independent time-domain integration of the exact (nonlinear) rotor-pendulum equations, its effective
//! inertia J_a n^2 / (n^2 - q^2), and the cancellation of its tuning order at the hub.

use std::f64::consts::PI;

use holzer::forced::{ForcedOptions, OrderKey};
use holzer::Study;

const J: f64 = 1.0; // rotor, kg m^2
const K: f64 = 2.0e4; // rotor to the frame turning at Omega, N m/rad
const C_HUB: f64 = 20.0; // rotor's absolute damping, N m s/rad
const M: f64 = 0.5; // pendulum mass, kg
const PIVOT: f64 = 0.1; // c, m
const LENGTH: f64 = 0.025; // r, m: n = sqrt(c / r) = 2
const C_PHI: f64 = 2.0e-3; // damping on the pendulum angle, N m s/rad
const OMEGA: f64 = 100.0; // rad/s

fn model(order: f64) -> Study {
    model_damped(order, C_PHI)
}

fn model_damped(order: f64, c_phi: f64) -> Study {
    // The pendulum's damping on phi is c_phi ((c + r) / r)^2 on the ring angle theta_a = psi + r phi / (c + r).
    let c_ring = c_phi * ((PIVOT + LENGTH) / LENGTH).powi(2);
    let text = format!(
        r#"
[[inertia]]
name = "hub"
inertia = {J}
damping = {C_HUB}
[[shaft]]
name = "spring"
between = ["ground", "hub"]
stiffness = {K}
[[damper]]
name = "cpva"
type = "pendulum"
at = "hub"
mass = {M}
pivot_radius = {PIVOT}
length = {LENGTH}
damping = {c_ring}
[[excitation]]
at = "hub"
order = {order}
amplitude = 1.0
"#
    );
    Study::from_toml(&text, "test").unwrap_or_else(|e| panic!("{e}"))
}

fn hub_amplitude(s: &Study, order: f64) -> f64 {
    let rpm = OMEGA * 30.0 / PI;
    let r = s.forced(&ForcedOptions::default().speed_list_rpm(&[rpm])).unwrap_or_else(|e| panic!("{e}"));
    r.find("angle", "hub", OrderKey::Order(order)).unwrap().values[0]
}

/// The exact equations in the rotor angle psi = Omega t + theta and the pendulum angle phi (relative to
/// the rotor's radius through its pivot), integrated by RK4; the amplitude of theta at w = q Omega over
/// the last whole number of periods.
fn time_domain(q: f64) -> f64 {
    let (m, c, r) = (M, PIVOT, LENGTH);
    let rhs = |t: f64, y: [f64; 4]| -> [f64; 4] {
        let [theta, phi, u, v] = y; // u = psi', v = psi' + phi'
        let phid = v - u;
        let (s, co) = phi.sin_cos();
        let torque = (q * OMEGA * t).cos() - K * theta - C_HUB * (u - OMEGA);
        let a11 = J + m * c * c + m * c * r * co;
        let a12 = m * r * r + m * c * r * co;
        let (a21, a22) = (m * c * r * co, m * r * r);
        let b1 = torque + m * c * r * (u + v) * phid * s;
        let b2 = -C_PHI * phid - m * c * r * u * u * s;
        let det = a11 * a22 - a12 * a21;
        let (ud, vd) = ((b1 * a22 - a12 * b2) / det, (a11 * b2 - a21 * b1) / det);
        [u - OMEGA, phid, ud, vd]
    };
    let dt = 2.0e-5;
    let period = 2.0 * PI / (q * OMEGA);
    // 8 s to settle (the slowest decay, the pendulum's, is about 3 /s), then 40 excitation periods.
    let settle = (8.0 / period).ceil() * period;
    let window = 40.0 * period;
    let steps = ((settle + window) / dt).round() as usize;
    let dt = (settle + window) / steps as f64;
    let mut y = [0.0, 0.0, OMEGA, OMEGA];
    let (mut re, mut im, mut t) = (0.0, 0.0, 0.0);
    for _ in 0..steps {
        let add = |y: [f64; 4], k: [f64; 4], h: f64| std::array::from_fn(|i| y[i] + h * k[i]);
        let k1 = rhs(t, y);
        let k2 = rhs(t + dt / 2.0, add(y, k1, dt / 2.0));
        let k3 = rhs(t + dt / 2.0, add(y, k2, dt / 2.0));
        let k4 = rhs(t + dt, add(y, k3, dt));
        let next: [f64; 4] = std::array::from_fn(|i| y[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
        // Trapezoidal projection of theta on the excitation over the window.
        if t + dt > settle + 1e-12 {
            let (w, t1) = (q * OMEGA, t + dt);
            re += 0.5 * dt * (y[0] * (w * t).cos() + next[0] * (w * t1).cos());
            im += 0.5 * dt * (y[0] * (w * t).sin() + next[0] * (w * t1).sin());
        }
        y = next;
        t += dt;
    }
    2.0 * (re * re + im * im).sqrt() / window
}

#[test]
fn the_forced_response_matches_the_exact_pendulum_in_time() {
    for q in [1.5, 3.0] {
        let holzer = hub_amplitude(&model(q), q);
        let direct = time_domain(q);
        // Found 3e-6 and 6e-6: nonlinear terms are O(phi^2) ~ 1e-5 here, RK4 and the leftover transient
        // far below.
        assert!((holzer - direct).abs() < 1e-4 * direct, "order {q}: {holzer} vs {direct}");
    }
}

#[test]
fn the_effective_inertia_is_j_n2_over_n2_minus_q2() {
    // Lightly damped absorber: theta = T / (k + i w c_h - w^2 (J + J_abs)) with the absorber's impedance
    // -w^2 J_a k_a / (k_a + i w c_a - w^2 J_a) -> J_abs = J_a n^2 / (n^2 - q^2) as c_a -> 0.
    let (ja, n) = (M * (PIVOT + LENGTH).powi(2), (PIVOT / LENGTH).sqrt());
    let c_ring = C_PHI * ((PIVOT + LENGTH) / LENGTH).powi(2);
    for q in [0.5, 1.0, 1.5, 2.5, 4.0] {
        let w = q * OMEGA;
        let ka = ja * n * n * OMEGA * OMEGA;
        let absorber = faer::c64::new(ka, w * c_ring) * faer::c64::new(-w * w * ja, 0.0)
            / faer::c64::new(ka - w * w * ja, w * c_ring);
        let d = faer::c64::new(K - w * w * J, w * C_HUB) + absorber;
        let want = 1.0 / d.norm();
        let got = hub_amplitude(&model(q), q);
        assert!((got - want).abs() < 1e-10 * want, "order {q}: {got} vs {want}");
        // The undamped limit's effective inertia is within the damping's effect of the formula.
        let j_abs = ja * n * n / (n * n - q * q);
        let plain = 1.0 / faer::c64::new(K - w * w * (J + j_abs), w * C_HUB).norm();
        assert!((got - plain).abs() < 0.02 * plain, "order {q}: {got} vs {plain}");
    }
}

#[test]
fn at_its_tuning_order_the_absorber_holds_the_hub() {
    // n = 2: the order-2 response at the hub falls to what the pendulum's damping lets through: with
    // c_phi = 1e-7 N m s the absorber's impedance at tuning, w J_a k_a / c_a, is ~1e4 times the hub's.
    let with = hub_amplitude(&model_damped(2.0, 1e-7), 2.0);
    let w = 2.0 * OMEGA;
    let without = 1.0 / faer::c64::new(K - w * w * J, w * C_HUB).norm();
    assert!(with < 1e-3 * without, "{with} vs {without} without the absorber");
    // Other orders are not cancelled.
    assert!(hub_amplitude(&model(1.5), 1.5) > 0.1 * 1.0 / faer::c64::new(K - 2.25e4, 150.0 * C_HUB).norm());
}

#[test]
fn pendulum_input_is_checked() {
    let base = "[[inertia]]\nname = \"hub\"\ninertia = 1.0\n[[shaft]]\nbetween = [\"ground\", \"hub\"]\nstiffness = 1e4\n[[damper]]\nname = \"cpva\"\ntype = \"pendulum\"\nat = \"hub\"\n";
    let err = |extra: &str| match holzer::Model::from_toml(&format!("{base}{extra}"), "t") {
        Ok(_) => panic!("accepted {extra}"),
        Err(e) => e.to_string(),
    };
    assert!(err("ring_inertia = 0.01\norder = 0.0").contains("order"));
    assert!(err("ring_inertia = 0.01\norder = -2").contains("positive"));
    assert!(err("ring_inertia = 0.01").contains("needs `ring_inertia`"));
    assert!(err("ring_inertia = 0.01\norder = 2\nstiffness = 5").contains("centrifugal"));
    assert!(err("mass = 1\npivot_radius = 0.1").contains("needs `ring_inertia`"));
    let m = holzer::Model::from_toml(&format!("{base}ring_inertia = 0.01\norder = 4.5"), "t").unwrap();
    assert_eq!((m.dampers[0].order, m.dampers[0].ring_inertia), (Some(4.5), 0.01));
    // A model with a pendulum and a [simulation] loads (the time domain runs it).
    let sim = format!("{base}ring_inertia = 0.01\norder = 4.5\n[simulation]\nduration = 0.01\nstep = 1e-4\n");
    assert!(Study::from_toml(&sim, "t").is_ok());
}

#[test]
fn the_time_domain_pendulum_matches_the_exact_equations() {
    // The rotor held by K and C_HUB to a frame driven at Omega (an ideal drive), the pendulum on it, the
    // order's torque on the rotor: holzer's run (the absorber's spring kappa omega^2 at each step's
    // running speed) against the RK4 of the exact nonlinear equations, the amplitude at q Omega over 40
    // periods after 8 s. The step 1e-4 s puts the trapezoidal rule's phase error (w h)^2 / 12 below 1e-4
    // at q = 3; the linearisation's O(phi^2) ~ 1e-5: 1e-3 holds both with margin (found 1.6e-4 and
    // 2.3e-4).
    let c_ring = C_PHI * ((PIVOT + LENGTH) / LENGTH).powi(2);
    for q in [1.5, 3.0] {
        let period = 2.0 * PI / (q * OMEGA);
        let settle = (8.0 / period).ceil() * period;
        let window = 40.0 * period;
        let text = format!(
            r#"
[[inertia]]
name = "frame"
inertia = 1.0
[[inertia]]
name = "hub"
inertia = {J}
[[coupling]]
name = "spring"
type = "spring"
between = ["frame", "hub"]
stiffness = {K}
damping = {C_HUB}
[[damper]]
name = "cpva"
type = "pendulum"
at = "hub"
mass = {M}
pivot_radius = {PIVOT}
length = {LENGTH}
damping = {c_ring}
[[excitation]]
at = "hub"
order = {q}
amplitude = 1.0
[simulation]
duration = {duration:?}
step = 1e-4
initial_speed = {OMEGA:?}
record = ["twist@spring"]
[[simulation.drive]]
node = "frame"
speed = {OMEGA:?}
"#,
            duration = settle + window
        );
        let s = Study::from_toml(&text, "t").unwrap_or_else(|e| panic!("{e}"));
        let t = s.simulate(&holzer::transient::SimulateOptions::default()).unwrap_or_else(|e| panic!("{e}"));
        let x = &t.find("twist", "spring").unwrap().values;
        let (mut re, mut im) = (0.0, 0.0);
        for k in 1..t.time.len() {
            let (t0, t1) = (t.time[k - 1], t.time[k]);
            if t0 >= settle - 1e-9 {
                let w = q * OMEGA;
                re += 0.5 * (t1 - t0) * (x[k - 1] * (w * t0).cos() + x[k] * (w * t1).cos());
                im += 0.5 * (t1 - t0) * (x[k - 1] * (w * t0).sin() + x[k] * (w * t1).sin());
            }
        }
        let holzer = 2.0 * (re * re + im * im).sqrt() / window;
        let direct = time_domain(q);
        assert!((holzer - direct).abs() < 1e-3 * direct, "order {q}: {holzer} vs {direct}");
    }
}
