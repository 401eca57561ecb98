//! Nonlinear couplings and speed controllers in the time domain, against conservation laws, closed forms
//! and the linear path.
//!
//! Tolerances: the coupling step is energy-consistent by construction (a discrete gradient, see
//! `transient::nonlinear`), so energy is conserved to the Newton tolerance (1e-10 relative per step,
//! accumulating to ~1e-9 over thousands of steps); comparisons with the linear path differ only by rounding.

use std::f64::consts::PI;

use holzer::transient::{
    self, Drive, InitialState, NodeState, NodeTorque, SimulationSpec, SpeedControl, SpeedLaw, TorqueLaw, Traces,
};
use holzer::{Model, System};

mod common;
use common::{model, values};

/// Three inertias: a - shaft - b - backlash - c.
fn gear_rattle(contact_damping: f64) -> String {
    format!(
        r#"
[[inertia]]
name = "a"
inertia = 0.02
[[inertia]]
name = "b"
inertia = 0.01
[[inertia]]
name = "c"
inertia = 0.015
[[shaft]]
name = "ab"
between = ["a", "b"]
stiffness = 4.0e3
[[coupling]]
name = "mesh"
type = "backlash"
between = ["b", "c"]
stiffness = "2e5 N m/rad"
backlash = "2 deg"
damping = {contact_damping}
"#
    )
}

/// Kinetic + elastic energy along a run of the rattle model.
fn rattle_energy(r: &Traces) -> Vec<f64> {
    let (ja, jb, jc, k, kc, g) = (0.02, 0.01, 0.015, 4.0e3, 2e5, 2.0 * PI / 180.0);
    let (va, vb, vc) = (values(r, "speed", "a"), values(r, "speed", "b"), values(r, "speed", "c"));
    let (tab, tm) = (values(r, "twist", "ab"), values(r, "twist", "mesh"));
    (0..r.time.len())
        .map(|i| {
            let pen = (tm[i].abs() - 0.5 * g).max(0.0);
            0.5 * (ja * va[i] * va[i] + jb * vb[i] * vb[i] + jc * vc[i] * vc[i])
                + 0.5 * k * tab[i] * tab[i]
                + 0.5 * kc * pen * pen
        })
        .collect()
}

fn rattle(contact_damping: f64, step: f64) -> Traces {
    let (_m, s) = model(&gear_rattle(contact_damping));
    let spec = SimulationSpec {
        initial: InitialState {
            speed: 10.0,
            nodes: vec![NodeState { node: "a".into(), angle: Some(0.01), speed: Some(14.0) }],
        },
        ..SimulationSpec::new(0.5, step)
    };
    transient::simulate(&s, &spec).unwrap()
}

#[test]
fn backlash_never_creates_energy() {
    // Undamped: many impacts, energy conserved to the Newton tolerance even with a coarse step that
    // resolves a contact with only a few steps.
    for step in [2e-5, 1e-4] {
        let r = rattle(0.0, step);
        let e = rattle_energy(&r);
        let impacts = values(&r, "twist", "mesh")
            .windows(2)
            .filter(|w| w[0].abs() <= PI / 180.0 && w[1].abs() > PI / 180.0)
            .count();
        assert!(impacts > 20, "the model rattles: {impacts} impacts");
        let drift = e.iter().map(|x| (x - e[0]).abs()).fold(0.0, f64::max) / e[0];
        assert!(drift < 1e-8, "step {step}: relative energy drift {drift:e}");
        // The mesh torque is the contact law of the twist.
        let (tq, tw) = (values(&r, "torque", "mesh"), values(&r, "twist", "mesh"));
        for (q, x) in tq.iter().zip(tw) {
            let expect = 2e5 * (x.abs() - PI / 180.0).max(0.0) * x.signum();
            assert!((q - expect).abs() <= 1e-9 * 2e5 * 0.02, "{q} vs {expect}");
        }
        // Momentum of the free system is conserved.
        let p = |i: usize| {
            0.02 * values(&r, "speed", "a")[i]
                + 0.01 * values(&r, "speed", "b")[i]
                + 0.015 * values(&r, "speed", "c")[i]
        };
        let last = r.time.len() - 1;
        assert!((p(last) - p(0)).abs() < 1e-9 * p(0).abs());
    }
    // Damped contact: energy never increases from one step to the next, and it does decrease.
    let r = rattle(20.0, 2e-5);
    let e = rattle_energy(&r);
    for w in e.windows(2) {
        assert!(w[1] <= w[0] * (1.0 + 1e-10), "energy grew from {} to {}", w[0], w[1]);
    }
    assert!(e[e.len() - 1] < 0.999 * e[0]);
    // Contact faces never pull: the mesh torque has the sign of the twist (or is zero).
    for (q, x) in values(&r, "torque", "mesh").iter().zip(values(&r, "twist", "mesh")) {
        assert!(q * x >= 0.0, "pulling contact: torque {q} at twist {x}");
    }
}

/// A brake: node `a` tied to the ground by a clutch, loaded by a slowly rising torque.
const BRAKE: &str = r#"
[[inertia]]
name = "a"
inertia = 0.05
[[coupling]]
name = "brake"
type = "clutch"
between = ["a", "ground"]
stiffness = "1e5 N m/rad"
capacity = "300 N m"
damping = 30
"#;

#[test]
fn clutch_slips_exactly_above_its_capacity() {
    let (_m, s) = model(BRAKE);
    // T(t) = 1000 t N m for 0.5 s: it reaches the capacity of 300 N m at 0.3 s.
    let spec = SimulationSpec {
        torques: vec![NodeTorque {
            node: "a".into(),
            law: TorqueLaw::TimeSeries { times: vec![0.0, 0.5], torques: vec![0.0, 500.0] },
        }],
        ..SimulationSpec::new(0.5, 1e-4)
    };
    let r = transient::simulate(&s, &spec).unwrap();
    let (angle, torque, applied) =
        (values(&r, "angle", "a"), values(&r, "torque", "brake"), values(&r, "applied", "a"));
    let speed = values(&r, "speed", "a");
    let (mut stuck, mut slipping) = (0, 0);
    for i in 0..r.time.len() {
        // The clutch torque is friction (elastic while it sticks) plus the viscous drag 30 omega in parallel.
        let friction = torque[i] - 30.0 * speed[i];
        let slip = angle[i] - friction / 1e5;
        assert!(friction.abs() <= 300.0 * (1.0 + 1e-12), "t = {}: friction {friction} above the capacity", r.time[i]);
        if applied[i] < 300.0 * (1.0 - 1e-3) {
            // Sticking: the clutch carries the applied torque (quasi-static) and has not slipped at all.
            assert!(slip.abs() < 1e-12, "t = {}: slip {slip:e} below the capacity", r.time[i]);
            if r.time[i] > 0.03 {
                // After the start transient (decay rate zeta w_n = 300 /s).
                assert!(
                    (torque[i] - applied[i]).abs() < 0.5,
                    "t = {}: {} vs applied {}",
                    r.time[i],
                    torque[i],
                    applied[i]
                );
            }
            stuck += 1;
        } else if applied[i] > 300.0 * (1.0 + 1e-2) {
            // Slipping: the friction torque is the capacity.
            assert!((friction - 300.0).abs() < 1e-9 * 300.0, "t = {}: friction {friction} while slipping", r.time[i]);
            assert!(slip > 0.0, "t = {}: it slips", r.time[i]);
            slipping += 1;
        }
    }
    assert!(stuck > 2000 && slipping > 1000, "{stuck} stuck, {slipping} slipping samples");
    // Slipping with the speed omega: J omega' = T - 300 - 30 omega, from rest at t = 0.3 s:
    // omega(t) = (1000 / 30) (tau - (1 - exp(-30 tau / J)) J / 30) with tau = t - 0.3 (after the elastic
    // transient, which lasts ~ J / 30 s).
    let j = 0.05;
    let last = r.time.len() - 1;
    let tau = r.time[last] - 0.3;
    let w_exact = 1000.0 / 30.0 * (tau - (1.0 - (-30.0 * tau / j).exp()) * j / 30.0);
    let w = values(&r, "speed", "a")[last];
    assert!((w - w_exact).abs() < 2e-3 * w_exact, "slip speed {w} vs {w_exact}");
}

#[test]
fn clutch_engagement_accelerates_the_load_with_the_capacity() {
    // A motor at a fixed speed engages a clutch to a load at rest: while it slips, the load sees exactly
    // the capacity, which ramps from 0 to 200 N m over 0.1 s; then it locks up and turns with the motor.
    let text = r#"
[[inertia]]
name = "motor"
inertia = 1.0
[[inertia]]
name = "load"
inertia = 0.2
[[coupling]]
name = "clutch"
type = "clutch"
between = ["motor", "load"]
stiffness = 5e4
capacity = "200 N m"
engage_start = "0.01 s"
engage_duration = "0.1 s"
"#;
    let (_m, s) = model(text);
    let w0 = 100.0;
    let spec = SimulationSpec {
        drives: vec![Drive::ideal("motor", SpeedLaw::Constant { speed: w0 })],
        initial: InitialState {
            speed: 0.0,
            nodes: vec![NodeState { node: "load".into(), angle: None, speed: Some(0.0) }],
        },
        ..SimulationSpec::new(0.4, 2e-5)
    };
    let r = transient::simulate(&s, &spec).unwrap();
    let (wl, tq) = (values(&r, "speed", "load"), values(&r, "torque", "clutch"));
    // Capacity ramp: the load's speed is 200 (t - 0.01)^2 / (2 0.1 J) while it slips (t < 0.11 s).
    for (i, &t) in r.time.iter().enumerate() {
        if t > 0.012 && t < 0.1 {
            let cap = 200.0 * (t - 0.01) / 0.1;
            assert!((tq[i] - cap).abs() < 1e-9 * 200.0, "t = {t}: torque {} vs capacity {cap}", tq[i]);
            let w = 200.0 * (t - 0.01).powi(2) / (2.0 * 0.1 * 0.2);
            assert!((wl[i] - w).abs() < 1e-6 * w0, "t = {t}: load speed {} vs {w}", wl[i]);
        }
    }
    // Locked up at the end: same speed (within the small vibration), torque below the capacity.
    // Locked up: the load turns with the motor (mean speed over the last 0.1 s, about 8 periods of the
    // undamped lock-up vibration at sqrt(k / J) = 500 rad/s), and the clutch torque stays below the capacity.
    let tail: Vec<usize> = (0..r.time.len()).filter(|&i| r.time[i] >= 0.3).collect();
    let mean = tail.iter().map(|&i| wl[i]).sum::<f64>() / tail.len() as f64;
    assert!((mean - w0).abs() < 0.05, "load at {mean} rad/s");
    assert!(tail.iter().all(|&i| tq[i].abs() < 200.0));
}

#[test]
fn a_linear_table_is_the_linear_shaft() {
    // The link path with a linear characteristic reproduces the linear element path exactly (rounding).
    let shaft = r#"
[[inertia]]
name = "a"
inertia = 0.3
[[inertia]]
name = "b"
inertia = 0.1
[[shaft]]
name = "k"
between = ["a", "b"]
stiffness = 2.0e4
damping = 3.0
"#;
    let table = r#"
[[inertia]]
name = "a"
inertia = 0.3
[[inertia]]
name = "b"
inertia = 0.1
[[coupling]]
name = "k"
type = "progressive"
between = ["a", "b"]
twist = [-0.1, 0.0, 0.05, 0.1]
torque = [-2000.0, 0.0, 1000.0, 2000.0]
damping_speeds = ["0 rpm", "6000 rpm"]
damping_values = [3.0, 3.0]
"#;
    let spec = SimulationSpec {
        initial: InitialState {
            speed: 5.0,
            nodes: vec![NodeState { node: "a".into(), angle: Some(0.02), speed: None }],
        },
        torques: vec![NodeTorque { node: "b".into(), law: TorqueLaw::Constant { torque: -40.0 } }],
        ..SimulationSpec::new(0.2, 1e-4)
    };
    let (_m1, s1) = model(shaft);
    let (_m2, s2) = model(table);
    let r1 = transient::simulate(&s1, &spec).unwrap();
    let r2 = transient::simulate(&s2, &spec).unwrap();
    for q in [("twist", "k"), ("torque", "k"), ("speed", "a"), ("angle", "b")] {
        let (x, y) = (values(&r1, q.0, q.1), values(&r2, q.0, q.1));
        let scale = x.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        for (p, q2) in x.iter().zip(y) {
            assert!((p - q2).abs() < 1e-9 * scale, "{q:?}: {p} vs {q2}");
        }
    }
}

#[test]
fn progressive_coupling_conserves_energy_and_hardens() {
    // A hardening characteristic (stiffness 1e3 up to 0.05 rad, 1e4 beyond): free vibration of one inertia
    // on it conserves energy, and a large amplitude oscillates faster than the small-amplitude period.
    let text = r#"
[[inertia]]
name = "a"
inertia = 0.01
[[coupling]]
name = "c"
type = "progressive"
between = ["a", "ground"]
twist = ["0 deg", 0.05, 0.1]
torque = [0.0, 50.0, 550.0]
"#;
    let (_m, s) = model(text);
    let run = |amp: f64| {
        let spec = SimulationSpec {
            initial: InitialState {
                speed: 0.0,
                nodes: vec![NodeState { node: "a".into(), angle: Some(amp), speed: None }],
            },
            ..SimulationSpec::new(0.5, 2e-5)
        };
        transient::simulate(&s, &spec).unwrap()
    };
    let potential = |x: f64| {
        let x = x.abs();
        if x <= 0.05 {
            0.5 * 1e3 * x * x
        } else {
            0.5 * 1e3 * 0.05 * 0.05 + 50.0 * (x - 0.05) + 0.5 * 1e4 * (x - 0.05).powi(2)
        }
    };
    let period = |r: &Traces| {
        let x = values(r, "angle", "a");
        let ups: Vec<f64> = (1..x.len()).filter(|&i| x[i - 1] < 0.0 && x[i] >= 0.0).map(|i| r.time[i]).collect();
        (ups[ups.len() - 1] - ups[0]) / (ups.len() - 1) as f64
    };
    let small = run(0.01);
    let large = run(0.09);
    let e: Vec<f64> = (0..large.time.len())
        .map(|i| 0.5 * 0.01 * values(&large, "speed", "a")[i].powi(2) + potential(values(&large, "angle", "a")[i]))
        .collect();
    let drift = e.iter().map(|x| (x - e[0]).abs()).fold(0.0, f64::max) / e[0];
    assert!(drift < 1e-8, "energy drift {drift:e}");
    let t_small = 2.0 * PI * (0.01_f64 / 1e3).sqrt();
    assert!(
        (period(&small) - t_small).abs() < 2e-3 * t_small,
        "small amplitude period {} vs {t_small}",
        period(&small)
    );
    assert!(period(&large) < 0.8 * t_small, "hardening: {} vs {t_small}", period(&large));
}

#[test]
fn speed_dependent_damping_takes_the_running_speed() {
    // A node on a spring to a driven hub: the damping table gives c = 2 N m s/rad at 0 and 10 at 200 rad/s;
    // at a hub speed of 100 rad/s the free decay is that of c = 6, and equals a shaft with c = 6.
    let coupling = r#"
[[inertia]]
name = "hub"
inertia = 1.0
[[inertia]]
name = "ring"
inertia = 0.01
[[coupling]]
name = "k"
type = "spring"
between = ["hub", "ring"]
stiffness = 1e4
damping_speeds = [0.0, 200.0]
damping_values = [2.0, 10.0]
"#;
    let shaft = r#"
[[inertia]]
name = "hub"
inertia = 1.0
[[inertia]]
name = "ring"
inertia = 0.01
[[shaft]]
name = "k"
between = ["hub", "ring"]
stiffness = 1e4
damping = 6.0
"#;
    let spec = SimulationSpec {
        drives: vec![Drive::ideal("hub", SpeedLaw::Constant { speed: 100.0 })],
        initial: InitialState {
            speed: 100.0,
            nodes: vec![NodeState { node: "ring".into(), angle: Some(0.01), speed: None }],
        },
        ..SimulationSpec::new(0.05, 1e-5)
    };
    let (_m1, s1) = model(coupling);
    let (_m2, s2) = model(shaft);
    let r1 = transient::simulate(&s1, &spec).unwrap();
    let r2 = transient::simulate(&s2, &spec).unwrap();
    let (x, y) = (values(&r1, "twist", "k"), values(&r2, "twist", "k"));
    for (p, q) in x.iter().zip(y) {
        assert!((p - q).abs() < 1e-9 * 0.01, "{p} vs {q}");
    }
    // And the decay is exp(-c t / (2 J)) for c = 6 (envelope of the twist over its first and last peaks).
    let peaks: Vec<(f64, f64)> =
        (1..x.len() - 1).filter(|&i| x[i] > x[i - 1] && x[i] >= x[i + 1]).map(|i| (r1.time[i], x[i])).collect();
    let (a, b) = (peaks[0], peaks[peaks.len() - 1]);
    let rate = (a.1 / b.1).ln() / (b.0 - a.0);
    assert!((rate - 6.0 / (2.0 * 0.01)).abs() < 0.01 * 300.0, "decay rate {rate} vs 300");
}

#[test]
fn dynamometer_pi_controller_holds_speed_within_its_torque_limit() {
    // A dynamometer rotor J = 0.5 at 150 rad/s under a PI controller; a load step of -200 N m at t = 0
    // (the rotor is braked). Closed form for x = int(e): J x'' + kp x' + ki x = -T_L with x(0) = x'(0) = 0.
    let text = r#"
[[inertia]]
name = "dyno"
inertia = 0.5
[[inertia]]
name = "tail"
inertia = 0.001
[[shaft]]
between = ["dyno", "tail"]
stiffness = 1e5
"#;
    let (_m, s) = model(text);
    let (j, kp, ki, w0, tl) = (0.501, 20.0, 300.0, 150.0, -200.0);
    let spec = |limit: f64| SimulationSpec {
        drives: vec![Drive {
            node: "dyno".into(),
            law: SpeedLaw::Constant { speed: w0 },
            control: Some(SpeedControl { proportional_gain: kp, integral_gain: ki, torque_limit: limit }),
        }],
        torques: vec![NodeTorque { node: "dyno".into(), law: TorqueLaw::Constant { torque: tl } }],
        initial: InitialState { speed: w0, nodes: vec![] },
        record: vec!["speed@dyno".into(), "reaction@dyno".into()],
        ..SimulationSpec::new(1.0, 1e-4)
    };
    let r = transient::simulate(&s, &spec(f64::INFINITY)).unwrap();
    // Roots of J s^2 + kp s + ki (underdamped here): x(t) = -T_L/ki (1 - e^{-a t}(cos b t + a/b sin b t)).
    let a = kp / (2.0 * j);
    let b = (ki / j - a * a).sqrt();
    let (w, tq) = (values(&r, "speed", "dyno"), values(&r, "reaction", "dyno"));
    for (i, &t) in r.time.iter().enumerate().step_by(50) {
        // e = x' = -T_L/ki e^{-a t} (a^2/b + b) sin b t; speed = w0 - e.
        let e = -tl / ki * (-a * t).exp() * (a * a / b + b) * (b * t).sin();
        assert!((w[i] - (w0 - e)).abs() < 2e-3 * (-tl / ki) * (a * a / b + b), "t = {t}: {} vs {}", w[i], w0 - e);
    }
    let last = r.time.len() - 1;
    assert!((w[last] - w0).abs() < 1e-3, "the integral action removes the speed error");
    assert!((tq[last] + tl).abs() < 0.05, "motor torque {} balances the load", tq[last]);
    // With a 150 N m limit the motor cannot hold 200 N m: it saturates and the rotor decelerates at
    // (200 - 150) / J.
    let r = transient::simulate(&s, &spec(150.0)).unwrap();
    let (w, tq) = (values(&r, "speed", "dyno"), values(&r, "reaction", "dyno"));
    let last = r.time.len() - 1;
    assert!((tq[last] - 150.0).abs() < 1e-9, "saturated at {}", tq[last]);
    let i = r.time.iter().position(|&t| t >= 0.5).unwrap();
    let decel = (w[i] - w[last]) / (r.time[last] - r.time[i]);
    assert!((decel - 50.0 / j).abs() < 1e-3 * 50.0 / j, "deceleration {decel} vs {}", 50.0 / j);
}

#[test]
fn couplings_in_the_linear_analyses_use_their_linearisation() {
    // Modes see a backlash in contact, a clutch locked, a progressive coupling's tangent at zero.
    let text = gear_rattle(0.0);
    let (_, s) = model(&text);
    let modes = holzer::modal::modes(&s, &Default::default()).unwrap();
    let with_shaft = text
        .replace("[[coupling]]", "[[shaft]]")
        .replace("type = \"backlash\"\n", "")
        .replace("backlash = \"2 deg\"\n", "");
    let (_, s2) = model(&with_shaft);
    let modes2 = holzer::modal::modes(&s2, &Default::default()).unwrap();
    for (a, b) in modes.modes.iter().zip(&modes2.modes) {
        assert!((a.frequency_hz - b.frequency_hz).abs() <= 1e-12 * (1.0 + b.frequency_hz));
    }
}

#[test]
fn couplings_behind_a_gear_do_not_depend_on_the_reference() {
    // A motor drives a load through a 3:1 gear, a backlash coupling and a clutch behind it. Reducing the
    // model to the motor's speed or to the load's must give the same torques and speeds in each element's
    // own frame (reduction with n^2 is exact).
    let text = r#"
[[inertia]]
name = "motor"
inertia = 0.2
[[inertia]]
name = "pinion"
inertia = 0.01
[[inertia]]
name = "wheel"
inertia = 0.09
[[inertia]]
name = "hub"
inertia = 0.05
[[inertia]]
name = "load"
inertia = 0.6
[[shaft]]
between = ["motor", "pinion"]
stiffness = 3e4
damping = 0.5
[[gear]]
between = ["pinion", "wheel"]
ratio = 3.0
[[coupling]]
name = "spline"
type = "backlash"
between = ["wheel", "hub"]
stiffness = 2e5
backlash = "1 deg"
damping = 4.0
[[coupling]]
name = "clutch"
type = "clutch"
between = ["hub", "load"]
stiffness = 1e5
capacity = "150 N m"
"#;
    let model = Model::from_toml(text, "test").unwrap();
    let spec = SimulationSpec {
        drives: vec![Drive {
            node: "motor".into(),
            law: SpeedLaw::Ramp { start_speed: 0.0, rate: 2000.0, end_speed: Some(300.0) },
            control: Some(SpeedControl { proportional_gain: 5.0, integral_gain: 50.0, torque_limit: 80.0 }),
        }],
        torques: vec![NodeTorque { node: "load".into(), law: TorqueLaw::Quadratic { coefficient: 0.01 } }],
        record: vec![
            "torque@spline".into(),
            "twist@spline".into(),
            "torque@clutch".into(),
            "speed@load".into(),
            "speed@motor".into(),
            "reaction@motor".into(),
        ],
        ..SimulationSpec::new(0.5, 5e-5)
    };
    let a = transient::simulate(&System::new(&model, Some("motor")).unwrap(), &spec).unwrap();
    let b = transient::simulate(&System::new(&model, Some("load")).unwrap(), &spec).unwrap();
    // The clutch slips (the load is heavy, the capacity low) and the spline rattles: a real test.
    let slip = values(&a, "torque", "clutch").iter().any(|t| (t.abs() - 150.0).abs() < 1e-6);
    assert!(slip, "the clutch slips at some time");
    for (sa, sb) in a.series.iter().zip(&b.series) {
        let scale = sa.values.iter().fold(0.0_f64, |m, v| m.max(v.abs())).max(1e-12);
        for (x, y) in sa.values.iter().zip(&sb.values) {
            assert!((x - y).abs() < 1e-7 * scale, "{}@{}: {x} vs {y}", sa.quantity, sa.at);
        }
    }
}
