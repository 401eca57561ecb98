//! Time-domain integration against closed forms, energy conservation, the order of convergence, the
//! frequency-domain steady state, and the torque balance of a speed source.
//!
//! The integrator is Newmark's average acceleration (trapezoidal rule). Its known errors set the tolerances:
//! for a mode of frequency w and step h the period is elongated by (w h)^2 / 12 and there is no amplitude
//! error; the energy of the linear undamped part is conserved exactly up to rounding.

use std::f64::consts::PI;

use holzer::forced::{self, ForcedOptions, OrderKey, TorqueSources};
use holzer::transient::{
    self, AdaptiveStep, Drive, Hysteresis, InitialState, NodeState, NodeTorque, SimulationSpec, SpeedLaw, TorqueLaw,
    Traces,
};
use holzer::{Error, Model, System};

mod common;
use common::{model, values};

/// Times where `x` crosses zero upwards, by linear interpolation between samples.
fn upward_crossings(t: &[f64], x: &[f64]) -> Vec<f64> {
    (1..x.len())
        .filter(|&i| x[i - 1] < 0.0 && x[i] >= 0.0)
        .map(|i| t[i - 1] + (t[i] - t[i - 1]) * (-x[i - 1]) / (x[i] - x[i - 1]))
        .collect()
}

fn two_mass(damping: f64) -> String {
    format!(
        r#"
[[inertia]]
name = "engine"
inertia = "0.001 kg m^2"
[[inertia]]
name = "receiver"
inertia = "0.002 kg m^2"
[[shaft]]
name = "coupling"
between = ["engine", "receiver"]
compliance = "0.00004 rad/(N m)"
damping = {damping}
"#
    )
}

/// Free vibration of the two-mass system from a twist of `twist0` (engine turned, receiver at 0, at rest).
fn free_two_mass(damping: f64, duration: f64, step: f64, twist0: f64) -> Traces {
    let (_m, s) = model(&two_mass(damping));
    let spec = SimulationSpec {
        record: vec!["twist@coupling".into(), "speed@engine".into(), "speed@receiver".into()],
        initial: InitialState {
            speed: 0.0,
            nodes: vec![NodeState { node: "engine".into(), angle: Some(twist0), speed: None }],
        },
        ..SimulationSpec::new(duration, step)
    };
    transient::simulate(&s, &spec).unwrap()
}

const CHAIN3: &str = r#"
[[inertia]]
name = "a"
inertia = 0.3
[[inertia]]
name = "b"
inertia = 0.1
[[inertia]]
name = "c"
inertia = 0.05
[[shaft]]
name = "ab"
between = ["a", "b"]
stiffness = 2.0e4
[[shaft]]
name = "bc"
between = ["b", "c"]
stiffness = 1.0e4
[[shaft]]
name = "cg"
between = ["c", "ground"]
stiffness = 5.0e3
"#;

#[test]
fn energy_of_undamped_linear_system_is_conserved() {
    // 10^5 steps of a grounded 3-DOF chain started from twists and speeds in all modes. The trapezoidal
    // rule conserves 1/2 v'Jv + 1/2 phi'K phi exactly for linear undamped systems; what remains is rounding,
    // ~1e-16 per step, so a drift below 1e-6 over 10^5 steps is a wide margin (measured 5e-11).
    let (_m, s) = model(CHAIN3);
    let spec = SimulationSpec {
        record_every: 100,
        initial: InitialState {
            speed: 0.0,
            nodes: vec![
                NodeState { node: "a".into(), angle: Some(0.01), speed: Some(-1.0) },
                NodeState { node: "b".into(), angle: Some(-0.02), speed: Some(3.0) },
                NodeState { node: "c".into(), angle: Some(0.005), speed: None },
            ],
        },
        ..SimulationSpec::new(1e5 * 1e-4, 1e-4)
    };
    let r = transient::simulate(&s, &spec).unwrap();
    assert_eq!(r.steps, 100_000);
    let energy = |i: usize| {
        let kinetic: f64 = [("a", 0.3), ("b", 0.1), ("c", 0.05)]
            .iter()
            .map(|(n, j)| 0.5 * j * values(&r, "speed", n)[i].powi(2))
            .sum();
        let strain: f64 = [("ab", 2.0e4), ("bc", 1.0e4), ("cg", 5.0e3)]
            .iter()
            .map(|(n, k)| 0.5 * k * values(&r, "twist", n)[i].powi(2))
            .sum();
        kinetic + strain
    };
    let e0 = energy(0);
    let drift = (0..r.time.len()).map(|i| ((energy(i) - e0) / e0).abs()).fold(0.0, f64::max);
    assert!(drift < 1e-6, "relative energy drift {drift:e}");
    assert!(drift < 1e-9, "rounding only expected: {drift:e}");
}

#[test]
fn second_order_convergence() {
    // Free vibration twist(t) = theta0 cos(w t) of the two-mass system; max error over 5 periods at steps
    // T/40, T/80, T/160. Second order: halving h divides the error by 4 (the leading term is the phase error
    // (w h)^2 / 12 w t, so the ratio is 4 to within ~1 %; we allow 3.8..4.2).
    let (j1, j2, k): (f64, f64, f64) = (0.001, 0.002, 1.0 / 4e-5);
    let w: f64 = (k * (j1 + j2) / (j1 * j2)).sqrt();
    let period = 2.0 * PI / w;
    let theta0 = 1e-3;
    let errors: Vec<f64> = [40.0, 80.0, 160.0]
        .iter()
        .map(|&per| {
            let r = free_two_mass(0.0, 5.0 * period, period / per, theta0);
            let x = values(&r, "twist", "coupling");
            r.time.iter().zip(x).map(|(t, x)| (x - theta0 * (w * t).cos()).abs()).fold(0.0, f64::max)
        })
        .collect();
    for pair in errors.windows(2) {
        let ratio = pair[0] / pair[1];
        assert!((3.8..4.2).contains(&ratio), "error ratio {ratio} ({errors:?})");
    }
}

#[test]
fn seed_000_two_mass_period() {
    // J1 = 0.001, J2 = 0.002 kg m^2, compliance 4e-5 rad/(N m): T = 2 pi sqrt(J1 J2 / (k (J1 + J2)))
    // = 1.02604 ms; with the paper's 3 us step the trapezoidal rule lengthens it by (w h)^2 / 12 = 2.8e-5,
    // well inside 0.05 %. Period from upward zero crossings of the twist over 20 periods.
    let r = free_two_mass(0.0, 0.021, 3e-6, 1e-3);
    let z = upward_crossings(&r.time, values(&r, "twist", "coupling"));
    assert!(z.len() >= 20, "{} crossings", z.len());
    let period = (z[z.len() - 1] - z[0]) / (z.len() - 1) as f64;
    assert!((period / 1.02604e-3 - 1.0).abs() < 5e-4, "period {period:e} s");
    // The exact closed form is matched to the predicted elongation.
    let w = (2.5e4f64 * 0.003 / 2e-6).sqrt();
    let elongation = (w * 3e-6).powi(2) / 12.0;
    assert!((period / (2.0 * PI / w) - 1.0 - elongation).abs() < 2e-6, "period {period:e} s");
}

#[test]
fn viscous_damping_decay_rate() {
    // zeta = c / (2 sqrt(k mu)), mu = J1 J2 / (J1 + J2): c = 2 gives zeta = 0.245 (underdamped), c = 10
    // zeta = 1.22 (overdamped).
    let (j1, j2, k) = (0.001f64, 0.002f64, 2.5e4f64);
    let mu = j1 * j2 / (j1 + j2);
    let wn = (k / mu).sqrt();
    let h = 1e-6;

    // c = 2: logarithmic decrement between successive maxima (located by a parabola through three
    // samples): delta = 2 pi zeta / sqrt(1 - zeta^2). Discretisation errors are O((w h)^2) = 4e-5; the peak
    // fit adds less; 1e-3 relative on zeta is a safe bound (measured ~1e-5).
    let zeta = 2.0 / (2.0 * (k * mu).sqrt());
    let r = free_two_mass(2.0, 4e-3, h, 1e-3);
    let x = values(&r, "twist", "coupling");
    let mut peaks = Vec::new();
    for i in 1..x.len() - 1 {
        if x[i] > x[i - 1] && x[i] >= x[i + 1] && x[i] > 0.0 {
            let (a, b, c) = (x[i - 1], x[i], x[i + 1]);
            let d = 0.5 * (a - c) / (a - 2.0 * b + c);
            peaks.push(b - 0.25 * (a - c) * d);
        }
    }
    assert!(peaks.len() >= 3, "peaks {peaks:?}");
    for p in peaks.windows(2).take(3) {
        let delta = (p[0] / p[1]).ln();
        let measured = delta / (4.0 * PI * PI + delta * delta).sqrt();
        assert!((measured / zeta - 1.0).abs() < 1e-3, "zeta {measured} vs {zeta}");
    }
    // The damped period 2 pi / (wn sqrt(1 - zeta^2)), from upward zero crossings.
    let z = upward_crossings(&r.time, x);
    let td = 2.0 * PI / (wn * (1.0 - zeta * zeta).sqrt());
    assert!(((z[1] - z[0]) / td - 1.0).abs() < 1e-4);

    // c = 10, overdamped: from a twist at rest the twist never crosses zero (no crossing after the start),
    // and decays with the slow root s = -wn (zeta - sqrt(zeta^2 - 1)) once the fast one has died out
    // (their ratio is exp(-8700 t): 1e-11 after 3 ms). Slope of ln(twist) between 3 and 5 ms to 1e-4
    // (the trapezoidal rule's error in s is (s h)^2 / 12 ~ 1e-6).
    let zeta = 10.0 / (2.0 * (k * mu).sqrt());
    assert!(zeta > 1.0);
    let r = free_two_mass(10.0, 5e-3, h, 1e-3);
    let x = values(&r, "twist", "coupling");
    assert!(x.iter().all(|&v| v > 0.0), "a zero crossing in the overdamped case");
    let s_slow = -wn * (zeta - (zeta * zeta - 1.0).sqrt());
    let i3 = r.time.iter().position(|&t| t >= 3e-3).unwrap();
    let i5 = r.time.len() - 1;
    let slope = (x[i5] / x[i3]).ln() / (r.time[i5] - r.time[i3]);
    assert!((slope / s_slow - 1.0).abs() < 1e-4, "slope {slope} vs {s_slow}");
}

#[test]
fn steady_state_matches_forced_response() {
    // A 3-DOF chain behind a speed source at constant speed Omega, driven by two harmonic sources
    // (order 2 on m1, order 3 on m3). Relative to the rotation Omega t, the chain obeys the equations of
    // the same chain grounded at the drive: the forced response of that grounded model gives the
    // steady-state half-range of the twist. Step: 1/2000 of the shortest period (of the modes and the
    // excitation); after 1.6 s the transient (slowest mode: zeta w = 20 /s) is down by exp(-32).
    // Error budget for 1e-4: the trapezoidal rule warps the excitation frequency by (w h)^2 / 12 < 1e-7
    // (times a resonance magnification < 20); sampling the extremes every h misses < (w h)^2 / 8 < 1e-7;
    // the sources act at the actual angle Omega t + x (x ~ 1e-7 rad here), a relative change of q x < 1e-6.
    let chain = |first: &str| {
        format!(
            r#"
{first}
[[inertia]]
name = "m1"
inertia = 0.1
[[inertia]]
name = "m2"
inertia = 0.1
[[inertia]]
name = "m3"
inertia = 0.1
[[shaft]]
name = "s1"
between = ["{drive}", "m1"]
stiffness = 1.0e5
damping = 20.0
[[shaft]]
name = "s2"
between = ["m1", "m2"]
stiffness = 1.0e5
damping = 20.0
[[shaft]]
name = "s3"
between = ["m2", "m3"]
stiffness = 1.0e5
damping = 20.0
[[excitation]]
at = "m1"
order = 2.0
amplitude = 0.01
phase = 0.4
[[excitation]]
at = "m3"
order = 3.0
amplitude = 0.02
phase = -1.1
"#,
            drive = if first.is_empty() { "ground" } else { "drive" }
        )
    };
    let omega = 130.0;
    // Forced response of the grounded chain.
    let (fm, fs) = model(&chain(""));
    let fr = forced::forced_response(
        &fs,
        &TorqueSources(&fm.excitations),
        &ForcedOptions::default().speed_list_rpm(&[omega * 60.0 / (2.0 * PI)]),
    )
    .unwrap();
    // Time domain: the chain behind a drive at Omega.
    let (_tm, ts) = model(&chain("[[inertia]]\nname = \"drive\"\ninertia = 1.0"));
    let wmax = 2.0 * 1e3 * (5.0 * PI / 14.0).sin(); // highest mode of the grounded chain, rad/s
    let h = (2.0 * PI / wmax).min(2.0 * PI / (3.0 * omega)) / 2000.0;
    let spec = SimulationSpec {
        record: vec!["twist@s1".into(), "twist@s2".into(), "twist@s3".into(), "speed@drive".into()],
        initial: InitialState { speed: omega, nodes: vec![] },
        drives: vec![Drive::ideal("drive", SpeedLaw::Constant { speed: omega })],
        excitations: true,
        ..SimulationSpec::new(1.6, h)
    };
    let r = transient::simulate(&ts, &spec).unwrap();
    assert!(values(&r, "speed", "drive").iter().all(|&w| (w - omega).abs() < 1e-9 * omega));
    let cycle = 2.0 * PI / omega;
    let t_end = *r.time.last().unwrap();
    let from = r.time.iter().position(|&t| t >= t_end - cycle).unwrap();
    for shaft in ["s1", "s2", "s3"] {
        let x = &values(&r, "twist", shaft)[from..];
        let half_range =
            0.5 * (x.iter().cloned().fold(f64::MIN, f64::max) - x.iter().cloned().fold(f64::MAX, f64::min));
        let expected = fr.find("twist", shaft, OrderKey::Synthesis).unwrap().values[0];
        assert!((half_range / expected - 1.0).abs() < 1e-4, "{shaft}: {half_range:e} vs forced {expected:e}");
    }
}

#[test]
fn speed_source_reaction_balances_engine_torque() {
    // examples/inline-four.toml with the dynamometer as an ideal speed source at 1500 rpm and the engine
    // firing. In a periodic steady state the mean of every inertia torque is zero, internal (shaft) torques
    // cancel, so the drive's mean reaction balances the engine's mean torque less the absolute friction:
    // R = -(T_engine - sum c_i Omega). The engine's mean is the rigid-crank one; at the actual angles it
    // differs by the correlation of the torque with the crank vibration (~1e-3 rad); measured: the balance
    // holds to 1.5e-4 of the engine's mean torque.
    // The start (rigid rotation, no twist) excites the 11 Hz mode of the engine on the rubber coupling:
    // with its equivalent viscous loss factor it has decayed by exp(-16) after 4 s; the mean is taken
    // over the last 12 engine cycles. Tolerance 1e-3 of the engine's mean torque.
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/inline-four.toml");
    let text = std::fs::read_to_string(path).unwrap();
    let model = Model::from_toml(&text, path).unwrap_or_else(|e| panic!("{e}"));
    let system = System::new(&model, None).unwrap();
    let omega = 1500.0 * 2.0 * PI / 60.0;
    let spec = SimulationSpec {
        record: vec!["reaction@dyno".into(), "speed@pulley".into()],
        initial: InitialState { speed: omega, nodes: vec![] },
        drives: vec![Drive::ideal("dyno", SpeedLaw::Constant { speed: omega })],
        engine: Some(Default::default()),
        ..SimulationSpec::new(4.0, 2e-5)
    };
    let r = transient::simulate(&system, &spec).unwrap();
    assert!(r.max_iterations <= 5, "iterations {}", r.max_iterations);
    let cycle = 4.0 * PI / omega;
    let t_end = *r.time.last().unwrap();
    let reaction = values(&r, "reaction", "dyno");
    let from = r.time.iter().position(|&t| t >= t_end - 12.0 * cycle).unwrap();
    // Trapezoidal mean over whole cycles.
    let mut integral = 0.0;
    for i in from + 1..r.time.len() {
        integral += 0.5 * (reaction[i] + reaction[i - 1]) * (r.time[i] - r.time[i - 1]);
    }
    let mean_reaction = integral / (t_end - r.time[from]);
    let engine = model.engine.as_ref().unwrap();
    let engine_mean = engine.orders(omega, &Default::default()).unwrap().total.mean;
    let friction: f64 = model.inertias.iter().map(|i| i.damping * omega).sum();
    let expected = -(engine_mean - friction);
    assert!(engine_mean > 100.0, "engine mean torque {engine_mean}");
    assert!(
        (mean_reaction - expected).abs() < 1e-3 * engine_mean,
        "mean reaction {mean_reaction} vs {expected} (engine {engine_mean}, friction {friction})"
    );
}

#[test]
fn run_up_ramp_and_load_laws() {
    // A rigid-ish two-mass system run up by a ramp on the engine node: the reaction is J_total alpha plus
    // the coupling's vibration (which the smooth ramp barely excites). 1e-3 relative after the start.
    let (_m, s) = model(&two_mass(0.5));
    let alpha = 100.0;
    let spec = SimulationSpec {
        record: vec!["reaction@engine".into(), "speed@receiver".into()],
        drives: vec![Drive::ideal("engine", SpeedLaw::Ramp { start_speed: 0.0, rate: alpha, end_speed: Some(50.0) })],
        ..SimulationSpec::new(0.6, 1e-5)
    };
    let r = transient::simulate(&s, &spec).unwrap();
    let reaction = values(&r, "reaction", "engine");
    let speed = values(&r, "speed", "receiver");
    let at = |t: f64| r.time.iter().position(|&x| x >= t).unwrap();
    let i = at(0.3);
    assert!((reaction[i] / (0.003 * alpha) - 1.0).abs() < 1e-3, "reaction {}", reaction[i]);
    // After the ramp ends (0.5 s) the speed is held: the reaction returns to zero, the receiver follows.
    let i = r.time.len() - 1;
    assert!(reaction[i].abs() < 1e-3 * 0.003 * alpha, "reaction {}", reaction[i]);
    assert!((speed[i] - 50.0).abs() < 1e-2, "speed {}", speed[i]);

    // One free inertia from rest under a constant torque: the trapezoidal rule is exact for constant
    // acceleration (to rounding).
    let one = "[[inertia]]\nname = \"a\"\ninertia = 0.5\n";
    let (_m, s) = model(one);
    let spec = SimulationSpec {
        torques: vec![NodeTorque { node: "a".into(), law: TorqueLaw::Constant { torque: 2.0 } }],
        ..SimulationSpec::new(1.0, 1e-3)
    };
    let r = transient::simulate(&s, &spec).unwrap();
    let n = r.time.len() - 1;
    assert!((values(&r, "angle", "a")[n] - 2.0).abs() < 1e-12);
    assert!((values(&r, "speed", "a")[n] - 4.0).abs() < 1e-12);

    // A torque series T = 10 t (linear in time): speed 10 t^2 / (2 J), exact for the trapezoidal rule.
    let spec = SimulationSpec {
        torques: vec![NodeTorque {
            node: "a".into(),
            law: TorqueLaw::TimeSeries { times: vec![0.0, 2.0], torques: vec![0.0, 20.0] },
        }],
        ..SimulationSpec::new(1.0, 1e-3)
    };
    let r = transient::simulate(&s, &spec).unwrap();
    assert!((values(&r, "speed", "a")[n] - 10.0).abs() < 1e-10);

    // Spin-down against T = -c w |w| from w0: w(t) = w0 / (1 + c w0 t / J). Second order: with h = 1e-3 and
    // the time scale J / (c w0) = 0.05 s the relative error is ~ (h / 0.05)^2 / 12 = 3e-5; allow 1e-4.
    let spec = SimulationSpec {
        initial: InitialState { speed: 100.0, nodes: vec![] },
        torques: vec![NodeTorque { node: "a".into(), law: TorqueLaw::Quadratic { coefficient: 0.1 } }],
        ..SimulationSpec::new(0.2, 1e-3)
    };
    let r = transient::simulate(&s, &spec).unwrap();
    let exact = 100.0 / (1.0 + 0.1 * 100.0 * 0.2 / 0.5);
    let w = values(&r, "speed", "a")[r.time.len() - 1];
    assert!((w / exact - 1.0).abs() < 1e-4, "{w} vs {exact}");
    assert!(r.max_iterations >= 2);

    // The same spin-down by a speed table T(w) = -c w^2 sampled finely (interpolation error ~1e-5).
    let speeds: Vec<f64> = (0..=400).map(|i| i as f64 * 0.25).collect();
    let torques: Vec<f64> = speeds.iter().map(|w| -0.1 * w * w).collect();
    let spec = SimulationSpec {
        initial: InitialState { speed: 100.0, nodes: vec![] },
        torques: vec![NodeTorque { node: "a".into(), law: TorqueLaw::SpeedTable { speeds, torques } }],
        ..SimulationSpec::new(0.2, 1e-3)
    };
    let r = transient::simulate(&s, &spec).unwrap();
    let w = values(&r, "speed", "a")[r.time.len() - 1];
    assert!((w / exact - 1.0).abs() < 2e-4, "{w} vs {exact}");
}

#[test]
fn massless_node_loop_and_gears() {
    // Two inertias joined by two springs in series through a massless node: the period is that of the
    // series stiffness; the massless node's initial angle is made consistent (here: left at 0 while the
    // ends are twisted; it must start half-way by stiffness).
    let text = r#"
[[inertia]]
name = "a"
inertia = 0.001
[[inertia]]
name = "mid"
inertia = 0.0
[[inertia]]
name = "b"
inertia = 0.002
[[shaft]]
name = "s1"
between = ["a", "mid"]
stiffness = 5.0e4
[[shaft]]
name = "s2"
between = ["mid", "b"]
stiffness = 5.0e4
"#;
    let (_m, s) = model(text);
    let spec = SimulationSpec {
        record: vec!["twist@s1".into(), "twist@s2".into(), "angle@mid".into()],
        initial: InitialState {
            speed: 0.0,
            nodes: vec![NodeState { node: "a".into(), angle: Some(1e-3), speed: None }],
        },
        ..SimulationSpec::new(0.021, 3e-6)
    };
    let r = transient::simulate(&s, &spec).unwrap();
    assert!((values(&r, "angle", "mid")[0] - 0.5e-3).abs() < 1e-15);
    let z = upward_crossings(&r.time, values(&r, "twist", "s1"));
    let period = (z[z.len() - 1] - z[0]) / (z.len() - 1) as f64;
    assert!((period / 1.02604e-3 - 1.0).abs() < 5e-4, "period {period:e}");
    let (t1, t2) = (values(&r, "twist", "s1"), values(&r, "twist", "s2"));
    assert!(t1.iter().zip(t2).all(|(a, b)| (a - b).abs() < 1e-12));

    // A loop of three shafts (dense path), started in its first elastic mode shape: the period is the
    // modal one lengthened by (w h)^2 / 12.
    let text = r#"
[[inertia]]
name = "a"
inertia = 0.2
[[inertia]]
name = "b"
inertia = 0.1
[[inertia]]
name = "c"
inertia = 0.3
[[shaft]]
name = "ab"
between = ["a", "b"]
stiffness = 1.0e4
[[shaft]]
name = "bc"
between = ["b", "c"]
stiffness = 2.0e4
[[shaft]]
name = "ca"
between = ["c", "a"]
stiffness = 3.0e4
"#;
    let (_m, s) = model(text);
    let modes = holzer::modal::modes(&s, &Default::default()).unwrap();
    let mode = modes.modes.iter().find(|m| !m.rigid_body).unwrap();
    let w = 2.0 * PI * mode.frequency_hz;
    let h = 2.0 * PI / w / 200.0;
    let nodes = modes
        .nodes
        .iter()
        .zip(&mode.shape)
        .map(|(n, x)| NodeState { node: n.clone(), angle: Some(1e-3 * x), speed: None })
        .collect();
    let spec = SimulationSpec {
        record: vec!["angle@a".into()],
        initial: InitialState { speed: 0.0, nodes },
        ..SimulationSpec::new(20.0 * 2.0 * PI / w, h)
    };
    let r = transient::simulate(&s, &spec).unwrap();
    assert!(r.notes.iter().any(|n| n.contains("loop")), "{:?}", r.notes);
    let z = upward_crossings(&r.time, values(&r, "angle", "a"));
    let period = (z[z.len() - 1] - z[0]) / (z.len() - 1) as f64;
    let expected = 2.0 * PI / w * (1.0 + (w * h).powi(2) / 12.0);
    assert!((period / expected - 1.0).abs() < 1e-6, "period {period} vs {expected}");

    // Rigid gears: a pinion driving a wheel at ratio 3; a constant torque on the wheel from rest. The
    // reduced inertia is J_p + J_w / 9 (reference: the pinion); the wheel turns a third as fast.
    let text = r#"
[[inertia]]
name = "pinion"
inertia = 0.01
[[inertia]]
name = "wheel"
inertia = 0.09
[[gear]]
between = ["pinion", "wheel"]
ratio = 3.0
"#;
    let (_m, s) = model(text);
    let spec = SimulationSpec {
        torques: vec![NodeTorque { node: "wheel".into(), law: TorqueLaw::Constant { torque: 3.0 } }],
        ..SimulationSpec::new(1.0, 1e-3)
    };
    let r = transient::simulate(&s, &spec).unwrap();
    let n = r.time.len() - 1;
    // Pinion: J_red = 0.01 + 0.09 / 9 = 0.02; generalised torque 3 / 3 = 1: speed 50 rad/s after 1 s.
    assert!((values(&r, "speed", "pinion")[n] - 50.0).abs() < 1e-10);
    assert!((values(&r, "speed", "wheel")[n] - 50.0 / 3.0).abs() < 1e-10);
}

#[test]
fn adaptive_step_follows_its_tolerance() {
    // Free vibration of the two-mass system over 50 periods with an error-controlled step. The local error
    // estimate h^2/12 |da| is the scheme's local truncation error (beta - 1/6) h^3 da/dt; the step settles at
    // h ~ tol^(1/3), so the global (phase) error, the sum of the local ones, scales as tol^(2/3): tightening
    // the tolerance 8 times doubles the steps and divides the error by 4 (3..5 allowed), and the error stays
    // within a few times steps x tolerance (measured 2.4; allowed 5).
    let (_m, s) = model(&two_mass(0.0));
    let w = (2.5e4f64 * 0.003 / 2e-6).sqrt();
    let theta0 = 1e-3;
    let run = |tol: f64| {
        let spec = SimulationSpec {
            record: vec!["twist@coupling".into()],
            initial: InitialState {
                speed: 0.0,
                nodes: vec![NodeState { node: "engine".into(), angle: Some(theta0), speed: None }],
            },
            adaptive: Some(AdaptiveStep { tolerance: tol, min_step: 1e-9, max_step: 1e-4 }),
            ..SimulationSpec::new(50.0 * 2.0 * PI / w, 1e-6)
        };
        let r = transient::simulate(&s, &spec).unwrap();
        let x = values(&r, "twist", "coupling");
        let err = r.time.iter().zip(x).map(|(t, x)| (x - theta0 * (w * t).cos()).abs()).fold(0.0, f64::max);
        assert!(err < 5.0 * r.steps as f64 * tol, "max error {err:e} with {} steps", r.steps);
        (err, r.steps)
    };
    let (e1, n1) = run(1e-9);
    let (e2, n2) = run(1.25e-10);
    assert!((3.0..5.0).contains(&(e1 / e2)), "errors {e1:e} {e2:e}");
    assert!((1.8..2.2).contains(&(n2 as f64 / n1 as f64)), "steps {n1} {n2}");
}

#[test]
fn progress_is_reported() {
    let (_m, s) = model(&two_mass(0.0));
    let mut seen = Vec::new();
    transient::simulate_with_progress(&s, &SimulationSpec::new(1e-3, 1e-6), &mut |f| seen.push(f)).unwrap();
    assert_eq!(seen.first(), Some(&0.0));
    assert_eq!(seen.last(), Some(&1.0));
    assert!(seen.windows(2).all(|w| w[1] >= w[0]));
    assert!(seen.len() > 50 && seen.len() < 200, "{} reports", seen.len());
}

#[test]
fn bad_input_is_rejected() {
    let (_m, s) = model(&two_mass(0.0));
    // The check without a run (Study::new's) must find the run's error, word for word.
    let input = |spec: SimulationSpec| match transient::simulate(&s, &spec) {
        Err(Error::Input(msg)) => {
            match transient::check(&s, &spec) {
                Err(Error::Input(m)) => assert_eq!(m, msg),
                other => panic!("check: expected the run's input error {msg:?}, got {other:?}"),
            }
            msg
        }
        other => panic!("expected an input error, got {other:?}"),
    };
    assert!(input(SimulationSpec::new(1.0, 0.0)).contains("step"));
    assert!(input(SimulationSpec::new(1.0, -1e-3)).contains("step"));
    assert!(input(SimulationSpec::new(1e-3, 1e-2)).contains("larger than the duration"));
    let msg = input(SimulationSpec { record: vec!["torque@shaft9".into()], ..SimulationSpec::new(1e-3, 1e-5) });
    assert!(msg.contains("shaft9") && msg.contains("coupling"), "{msg}");
    let msg = input(SimulationSpec { record: vec!["stress@coupling".into()], ..SimulationSpec::new(1e-3, 1e-5) });
    assert!(msg.contains("stress") && msg.contains("twist"), "{msg}");
    let msg = input(SimulationSpec { record: vec!["coupling".into()], ..SimulationSpec::new(1e-3, 1e-5) });
    assert!(msg.contains("quantity@place"), "{msg}");
    let series = TorqueLaw::TimeSeries { times: vec![0.0, 0.2, 0.1], torques: vec![1.0, 2.0, 3.0] };
    let msg = input(SimulationSpec {
        torques: vec![NodeTorque { node: "engine".into(), law: series }],
        ..SimulationSpec::new(1e-3, 1e-5)
    });
    assert!(msg.contains("increase"), "{msg}");
    let msg = input(SimulationSpec {
        torques: vec![NodeTorque { node: "nowhere".into(), law: TorqueLaw::Constant { torque: 1.0 } }],
        ..SimulationSpec::new(1e-3, 1e-5)
    });
    assert!(msg.contains("nowhere"), "{msg}");
    let msg = input(SimulationSpec { engine: Some(Default::default()), ..SimulationSpec::new(1e-3, 1e-5) });
    assert!(msg.contains("[engine]"), "{msg}");
    let msg = input(SimulationSpec {
        drives: vec![Drive::ideal("engine", SpeedLaw::Ramp { start_speed: 10.0, rate: 5.0, end_speed: Some(0.0) })],
        ..SimulationSpec::new(1e-3, 1e-5)
    });
    assert!(msg.contains("ramp"), "{msg}");
    let msg = input(SimulationSpec { hysteresis: Hysteresis::Frequency(0.0), ..SimulationSpec::new(1e-3, 1e-5) });
    assert!(msg.contains("frequency"), "{msg}");
    let adaptive = AdaptiveStep { tolerance: 0.0, min_step: 1e-6, max_step: 1e-4 };
    let msg = input(SimulationSpec { adaptive: Some(adaptive), ..SimulationSpec::new(1e-3, 1e-5) });
    assert!(msg.contains("adaptive"), "{msg}");
    let msg = input(SimulationSpec {
        record: vec!["torque@coupling".into()],
        compare: vec![("torque@coupling".into(), "speed@engine".into())],
        ..SimulationSpec::new(1e-3, 1e-5)
    });
    assert!(msg.contains("speed@engine") && msg.contains("not recorded"), "{msg}");
    let msg = input(SimulationSpec { compare_from: 2e-3, ..SimulationSpec::new(1e-3, 1e-5) });
    assert!(msg.contains("compare_from"), "{msg}");
    let at = |node: &str, angle: f64| InitialState {
        speed: 10.0,
        nodes: vec![NodeState { node: node.into(), angle: Some(angle), speed: None }],
    };
    let msg = input(SimulationSpec { initial: at("nowhere", 0.0), ..SimulationSpec::new(1e-3, 1e-5) });
    assert!(msg.contains("initial state") && msg.contains("nowhere"), "{msg}");
    let msg = input(SimulationSpec { initial: at("engine", f64::NAN), ..SimulationSpec::new(1e-3, 1e-5) });
    assert!(msg.contains("not finite"), "{msg}");
    let periodic = SimulationSpec { periodic_start: true, ..SimulationSpec::new(1e-3, 1e-5) };
    let msg = input(SimulationSpec { initial: at("engine", 0.0), ..periodic.clone() });
    assert!(msg.contains("initial values per node"), "{msg}");
    let msg = input(periodic);
    assert!(msg.contains("positive initial speed"), "{msg}");
    // A failure of the analysis (here the first step) is the run's, not the check's.
    let tight = AdaptiveStep { tolerance: 1e-300, min_step: 1e-5, max_step: 1e-4 };
    let spec = SimulationSpec { adaptive: Some(tight), initial: at("engine", 1e-3), ..SimulationSpec::new(1e-3, 1e-5) };
    assert!(matches!(transient::simulate(&s, &spec), Err(Error::Analysis(_))));
    assert!(transient::check(&s, &spec).is_ok());
}

#[test]
fn cold_test_run_up_with_motored_engine() {
    // examples/cold-test.toml (19 DOF): the motor as a speed source ramps from 300 to 900 rpm in 0.5 s,
    // the engine motored (compression at the actual crank angle, no combustion). Over the ramp the motor's
    // mean reaction is the torque that accelerates all inertias, sum J_i alpha, plus the absolute friction
    // sum c_i omega(t); the motored gas torque and the reciprocating inertia torque have (nearly) zero mean
    // over whole revolutions. The window (0.2..0.45 s) spans about 2.6 revolutions (8 compressions of the
    // six cylinders), not a whole number of cycles, so the fluctuating torques leave a remainder of a
    // fraction of a percent of the mean (measured 0.2 %; allowed 1 %).
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/cold-test.toml");
    let text = std::fs::read_to_string(path).unwrap();
    let model = Model::from_toml(&text, path).unwrap_or_else(|e| panic!("{e}"));
    let system = System::new(&model, None).unwrap();
    let rpm = 2.0 * PI / 60.0;
    let (w0, w1, ramp) = (300.0 * rpm, 900.0 * rpm, 0.5);
    let alpha = (w1 - w0) / ramp;
    let motor = &system.nodes[system.node_index("motor").unwrap()];
    let spec = SimulationSpec {
        record: vec!["reaction@motor".into(), "speed@pulley".into()],
        initial: InitialState { speed: w0 / motor.ratio, nodes: vec![] },
        drives: vec![Drive::ideal("motor", SpeedLaw::Ramp { start_speed: w0, rate: alpha, end_speed: Some(w1) })],
        engine: Some(Default::default()),
        ..SimulationSpec::new(0.6, 2e-5)
    };
    let r = transient::simulate(&system, &spec).unwrap();
    let reaction = values(&r, "reaction", "motor");
    let (i0, i1) = (r.time.iter().position(|&t| t >= 0.2).unwrap(), r.time.iter().position(|&t| t >= 0.45).unwrap());
    let mean = reaction[i0..i1].iter().sum::<f64>() / (i1 - i0) as f64;
    // sum J_i n_i^2 alpha / n_motor on the motor, friction at the mean speed of the window.
    let w_mid = (w0 + alpha * 0.325) / motor.ratio;
    let inertia: f64 = system.inertia.iter().sum();
    let friction: f64 = system.damping.iter().sum::<f64>() * w_mid;
    let expected = (inertia * alpha / motor.ratio + friction) / motor.ratio;
    assert!((mean / expected - 1.0).abs() < 1e-2, "mean reaction {mean} vs {expected}");
    // The crank follows the motor (speed ratio 1 here) to within its vibration.
    let pulley = values(&r, "speed", "pulley");
    let last = r.time.len() - 1;
    assert!((pulley[last] / w1 - 1.0).abs() < 1e-2, "pulley {} vs {w1}", pulley[last]);
}

#[test]
fn periodic_start_is_periodic_from_the_first_cycle() {
    // Seed 000's engine and receiver (damped shaft, receiver held at 3000 rpm): started on the periodic
    // steady state, the state after one engine cycle (40 ms) is the state at t = 0; a rigid start is not.
    // Tolerance: the start neglects only the engine torque's dependence on the small speed fluctuation
    // (0.3 %) and the step's period error ((w h)^2 / 12 = 7e-5 at the shaft's 1.6 kHz).
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/two-mass-engine-damped.toml");
    let model = Model::from_toml(&std::fs::read_to_string(path).unwrap(), path).unwrap();
    let system = System::new(&model, None).unwrap();
    let run = |periodic: bool| {
        let mut spec = model.simulation.clone().unwrap();
        spec.duration = 0.04;
        spec.record = vec!["twist@coupling".into(), "speed@engine".into()];
        spec.compare.clear();
        spec.compare_from = 0.0;
        spec.periodic_start = periodic;
        transient::simulate(&system, &spec).unwrap()
    };
    let mismatch = |r: &Traces| {
        let (tw, sp) = (values(r, "twist", "coupling"), values(r, "speed", "engine"));
        let range = |x: &[f64]| x.iter().fold(f64::MIN, |m, v| m.max(*v)) - x.iter().fold(f64::MAX, |m, v| m.min(*v));
        let last = tw.len() - 1;
        ((tw[last] - tw[0]).abs() / range(tw)).max((sp[last] - sp[0]).abs() / range(sp))
    };
    let periodic = run(true);
    assert!(periodic.notes.iter().any(|n| n.contains("periodic steady state") && n.contains("static twist")));
    let (m1, m0) = (mismatch(&periodic), mismatch(&run(false)));
    assert!(m1 < 5e-3, "periodic start: state after one cycle differs by {m1:e} of its range");
    assert!(m0 > 10.0 * m1, "rigid start {m0:e} vs periodic {m1:e}");
    // The mean twist is the static twist under the mean engine torque: T_mean / k.
    let tw = values(&periodic, "twist", "coupling");
    let k = 1.0 / system.springs[0].stiffness.recip();
    let mean_twist = tw.iter().sum::<f64>() / tw.len() as f64;
    let t_mean = 8e5 * (PI / 4.0 * 0.05f64.powi(2) * 0.05) / (4.0 * PI);
    assert!((mean_twist - t_mean / k).abs() < 0.02 * t_mean / k, "mean twist {mean_twist} vs {}", t_mean / k);
}

/// A driven shaft to a damped mass with two harmonic sources and a constant load: the mean twist
/// (20 N m load + 0.5 N m s/rad x 100 rad/s friction) / 1e4 = 7 mrad offsets the angle the sources see.
fn periodic_model(pi_drive: bool) -> String {
    let drive = if pi_drive { "proportional_gain = 20.0\nintegral_gain = 200.0\n" } else { "" };
    format!(
        r#"
[[inertia]]
name = "motor"
inertia = 0.3
[[inertia]]
name = "mass"
inertia = 0.1
damping = 0.5
[[shaft]]
name = "shaft"
between = ["motor", "mass"]
stiffness = 1e4
damping = 2.0
[[excitation]]
at = "mass"
order = 3.0
amplitude = 0.1
phase = 30.0
[[excitation]]
at = "mass"
order = 4.5
amplitude = 0.05
phase = -60.0
[simulation]
duration = 0.1
step = 2e-5
initial_speed = 100.0
record = ["twist@shaft", "speed@mass", "speed@motor"]
[[simulation.drive]]
node = "motor"
speed = 100.0
{drive}
[[simulation.load]]
node = "mass"
coefficient = 0.002
"#
    )
}

#[test]
fn periodic_start_equals_the_settled_run() {
    // Started on the periodic steady state, the run is the one a rigid start settles to after many
    // decay times (shaft mode 316 rad/s, zeta 0.03: 1/(zeta w) = 0.1 s; settled at 2.5 s to e^-25).
    // The common period of orders 3 and 4.5 at 100 rad/s is 2 pi / 150 s; 60 periods after t = 0 the
    // phase of the rotation is the same. Both with an ideal drive and with a PI dynamometer (whose
    // integral holds the motor's mean angle offset, which the sources see too).
    let period = 2.0 * PI / 150.0;
    for pi_drive in [false, true] {
        let (m, s) = model(&periodic_model(pi_drive));
        // A whole number of steps per period, so that the samples of the two runs fall at the same phases.
        let mut spec = m.simulation.clone().unwrap();
        spec.step = period / 2000.0;
        spec.periodic_start = true;
        spec.duration = 2.0 * period;
        let periodic = transient::simulate(&s, &spec).unwrap();
        let mut settled_spec = spec.clone();
        settled_spec.periodic_start = false;
        settled_spec.duration = 62.0 * period;
        let settled = transient::simulate(&s, &settled_spec).unwrap();
        let shift = settled.time.iter().position(|&t| t >= 60.0 * period - 1e-9).unwrap();
        for q in [("twist", "shaft"), ("speed", "mass"), ("speed", "motor")] {
            let (a, b) = (values(&periodic, q.0, q.1), values(&settled, q.0, q.1));
            let mean = a.iter().sum::<f64>() / a.len() as f64;
            let amplitude = a.iter().fold(0.0_f64, |m, x| m.max((x - mean).abs()));
            let worst = (0..a.len() - 1).map(|i| (a[i] - b[shift + i]).abs()).fold(0.0, f64::max);
            // The start is the linear steady state; the run evaluates the sources at the actual angle, which
            // the vibration moves (second order in the amplitude), and the settled run carries e^-25 of its
            // start. Before the start included the sources' phase at the mean offset, the friction torque in
            // the static twist and the load's damping, the difference was 5 to 15 % of the amplitude.
            // Measured: 5e-5 (ideal drive) and 2e-5 (PI) of the amplitude.
            assert!(worst <= 1e-4 * amplitude, "pi {pi_drive}, {q:?}: {worst:e} of an amplitude {amplitude:e}");
        }
    }
}

#[test]
fn a_trace_does_not_depend_on_what_else_is_recorded() {
    // Every trace is the same, bit for bit, whether it is recorded alone or with every other output (a
    // recording that shares work between outputs must not change a value). The clutch start has a
    // nonlinear clutch (link torques) and a controlled drive (reaction from its controller); the inline
    // four an ideal speed source (reaction from the residual) and the engine (applied torques). 211 records.
    let ideal = |model: &Model| SimulationSpec {
        record: vec![],
        initial: InitialState { speed: 150.0, nodes: vec![] },
        drives: vec![Drive::ideal("dyno", SpeedLaw::Constant { speed: 150.0 })],
        engine: Some(Default::default()),
        ..model.simulation.clone().unwrap_or_else(|| SimulationSpec::new(1.0, 2e-5))
    };
    for (file, with_drive) in [("clutch-start.toml", false), ("inline-four.toml", true)] {
        let path = format!("{}/../../examples/{file}", env!("CARGO_MANIFEST_DIR"));
        let text = std::fs::read_to_string(&path).unwrap();
        let model = Model::from_toml(&text, &path).unwrap_or_else(|e| panic!("{e}"));
        let system = System::new(&model, None).unwrap();
        let base = if with_drive { ideal(&model) } else { model.simulation.clone().unwrap() };
        let spec = SimulationSpec { record: vec![], duration: 210.0 * base.step, ..base };
        let all = transient::simulate(&system, &spec).unwrap();
        assert_eq!(all.time.len(), 211, "{file}");
        assert!(all.series.len() > 10, "{file}: {} outputs", all.series.len());
        for quantity in ["reaction", "applied", "torque"] {
            assert!(all.series.iter().any(|s| s.quantity == quantity), "{file}: no {quantity} recorded");
        }
        for s in &all.series {
            let name = format!("{}@{}", s.quantity, s.at);
            let one =
                transient::simulate(&system, &SimulationSpec { record: vec![name.clone()], ..spec.clone() }).unwrap();
            assert_eq!(one.series.len(), 1);
            let same = one.series[0].values.iter().zip(&s.values).all(|(a, b)| a.to_bits() == b.to_bits());
            assert!(same && one.series[0].values.len() == s.values.len(), "{file}: {name} differs");
        }
    }
}
