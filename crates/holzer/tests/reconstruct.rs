//! Engine-torque reconstruction: the engine side's inertia against hand sums, and the recovery of a known
//! engine torque simulated through the seed-000 two-mass models with measurement noise.

use std::f64::consts::PI;

use holzer::model::{End, Gear, Inertia, Model, Shaft};
use holzer::signal::{engine_side, order_analysis, reconstruct, zero_phase_lowpass, ReconstructOptions, TorqueReading};
use holzer::transient::{self, Traces};
use holzer::{Error, System};

fn root() -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn load(name: &str) -> (Model, System) {
    let path = root().join("examples").join(name);
    let text = std::fs::read_to_string(&path).unwrap();
    let model = Model::from_toml(&text, &path.display().to_string()).unwrap();
    let system = System::new(&model, None).unwrap();
    (model, system)
}

/// A deterministic Gaussian noise source: splitmix64 and the Box-Muller transform.
struct Noise(u64);

impl Noise {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        ((z >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    fn gauss(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (2.0 * PI * v).cos()
    }
    fn add(&mut self, x: &[f64], sigma: f64) -> Vec<f64> {
        x.iter().map(|v| v + sigma * self.gauss()).collect()
    }
}

fn simulate(model: &Model, system: &System) -> Traces {
    let mut spec = model.simulation.clone().unwrap();
    spec.record = ["applied@engine", "torque@coupling", "twist@coupling", "speed@engine", "speed@receiver"]
        .map(String::from)
        .to_vec();
    transient::simulate(system, &spec).unwrap()
}

fn series<'a>(t: &'a Traces, q: &str, at: &str) -> &'a [f64] {
    &t.find(q, at).unwrap().values
}

fn rms(x: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = x.fold((0.0, 0usize), |(s, n), v| (s + v * v, n + 1));
    (s / n as f64).sqrt()
}

/// RMS of a - b over the samples whose time is at least `edge` from both ends.
fn rms_diff(t: &[f64], a: &[f64], b: &[f64], edge: f64) -> f64 {
    let (t0, t1) = (t[0] + edge, t[t.len() - 1] - edge);
    rms((0..t.len()).filter(|&i| t[i] >= t0 && t[i] <= t1).map(|i| a[i] - b[i]))
}

#[test]
fn engine_side_inertia_of_the_seed_model() {
    // The coupling is a steel shaft 50 mm x 0.5 m: own inertia rho pi d^4 / 32 L, half of it on each end.
    let (_model, system) = load("two-mass-engine.toml");
    let side = engine_side(&system, "coupling", None).unwrap();
    let own = 7850.0 * PI * 0.05f64.powi(4) / 32.0 * 0.5;
    assert!((side.inertia - (0.001 + 0.5 * own)).abs() < 1e-12, "{}", side.inertia);
    assert_eq!(side.engine_end, "engine");
    assert_eq!(side.receiver_end, "receiver");
    assert!(side.engine_is_first);
    assert_eq!(side.nodes, vec!["engine".to_string()]);
    assert_eq!(side.damping, 0.0);
    let k = 80e9 * PI * 0.05f64.powi(4) / 32.0 / 0.5;
    assert!((side.shaft_stiffness - k).abs() < 1e-6 * k);
    let (_model, system) = load("two-mass-engine-damped.toml");
    assert!((engine_side(&system, "coupling", None).unwrap().shaft_damping - 10.0).abs() < 1e-12);
    // The engine named at the other end turns the sign.
    let side = engine_side(&system, "coupling", Some("receiver")).unwrap();
    assert!(!side.engine_is_first);
    assert_eq!(side.engine_end, "receiver");
}

/// engine (0.3, damping 0.2) -- crank -- pinion (0.01) =gear 3= wheel (0.05) -- meter -- brake (2),
/// plus an auxiliary (0.04, damping 0.1) geared 1:2 off the engine, reduced to the brake's speed.
fn geared() -> Model {
    let i = |name: &str, j: f64, c: f64| Inertia { name: name.into(), inertia: j, damping: c, span: None };
    let gear = |name: &str, a: usize, b: usize, ratio: f64| Gear { name: name.into(), ends: [a, b], ratio, span: None };
    let mut meter = Shaft::with_stiffness("meter", End::Node(3), End::Node(4), 5e4);
    meter.damping = 4.0;
    Model {
        inertias: vec![
            i("engine", 0.3, 0.2),
            i("pinion", 0.01, 0.0),
            i("aux", 0.04, 0.1),
            i("wheel", 0.05, 0.0),
            i("brake", 2.0, 0.0),
        ],
        shafts: vec![Shaft::with_stiffness("crank", End::Node(0), End::Node(1), 1e5), meter],
        gears: vec![gear("g1", 1, 3, 3.0), gear("g2", 0, 2, 2.0)],
        ..Default::default()
    }
}

#[test]
fn engine_side_through_gears_is_reduced_to_the_engine_end() {
    let model = geared();
    let system = System::new(&model, Some("brake")).unwrap();
    let side = engine_side(&system, "meter", Some("engine")).unwrap();
    assert_eq!(side.engine_end, "wheel");
    // The wheel turns at 1/3 of the pinion and the engine (rigid crank), the auxiliary at 1/2 of the engine:
    // J = J_wheel + (J_pinion + J_engine) 3^2 + J_aux (3/2)^2, likewise the absolute damping.
    let j = 0.05 + (0.01 + 0.3) * 9.0 + 0.04 * 2.25;
    assert!((side.inertia - j).abs() < 1e-12 * j, "{} vs {j}", side.inertia);
    let c = 0.2 * 9.0 + 0.1 * 2.25;
    assert!((side.damping - c).abs() < 1e-12, "{} vs {c}", side.damping);
    assert!((side.shaft_damping - 4.0).abs() < 1e-12 && (side.shaft_stiffness - 5e4).abs() < 1e-6);
    let mut names = side.nodes.clone();
    names.sort();
    assert_eq!(names, ["aux", "engine", "pinion", "wheel"]);
    // Bad choices.
    let err = |r: Result<holzer::signal::EngineSide, Error>| match r {
        Err(Error::Input(m)) => m,
        other => panic!("expected an input error, got {other:?}"),
    };
    assert!(err(engine_side(&system, "nowhere", None)).contains("unknown shaft 'nowhere'"));
    assert!(err(engine_side(&system, "meter", Some("ghost"))).contains("unknown engine node"));
    let mut grounded = geared();
    grounded.shafts.push(Shaft::with_stiffness("mount", End::Node(0), End::Ground, 1e3));
    let gs = System::new(&grounded, None).unwrap();
    assert!(err(engine_side(&gs, "meter", Some("engine"))).contains("tied to the ground by 'mount'"));
    let mut looped = geared();
    looped.shafts.push(Shaft::with_stiffness("bypass", End::Node(2), End::Node(4), 1e3));
    let mut looped_gears = looped.gears.clone();
    looped_gears[1].ratio = 3.0;
    looped.gears = looped_gears;
    let ls = System::new(&looped, None).unwrap();
    assert!(err(engine_side(&ls, "meter", None)).contains("loop"));
    let mut split = geared();
    split.shafts[1].segments = 3;
    let ss = System::new(&split, None).unwrap();
    assert!(err(engine_side(&ss, "meter", None)).contains("meter/k, k = 1..3"));
    let side = engine_side(&ss, "meter/2", Some("engine")).unwrap();
    assert_eq!(side.element, "meter/2");
    assert!(side.nodes.contains(&"meter#1".to_string()));
}

/// Applied torque, its low-passed version and the reconstruction agree; returns the relative RMS errors
/// (against the low-passed and the raw engine torque) over the interior.
struct Outcome {
    against_filtered: f64,
    against_raw: f64,
    rms_torque: f64,
}

/// The RMS noise (N m) left in T_e by white noise of standard deviation `s_t` on the torque and `s_w` on the
/// speeds through the forward-backward fourth-order Butterworth filter, |H|^4 = (1 + (f / fc)^8)^-2, with
/// the derivative's (2 pi f)^2: the integrals int (1 + x^8)^-2 dx = 7/8 (pi/8) / sin(pi/8) and
/// int x^2 (1 + x^8)^-2 dx = 5/8 (pi/8) / sin(3 pi/8), noise density s^2 / (fs / 2). `c_rel` is the relative
/// damping whose term c (w_e - w_r) carries the noise of both speeds.
fn noise_left(r: &holzer::signal::Reconstruction, s_t: f64, s_w: f64, c_rel: f64) -> f64 {
    let fc = r.cutoff_hz.unwrap();
    let nyq = 0.5 * r.sample_rate;
    let i0 = 7.0 / 8.0 * (PI / 8.0) / (PI / 8.0).sin();
    let i2 = 5.0 / 8.0 * (PI / 8.0) / (3.0 * PI / 8.0).sin();
    let torque = s_t * s_t * i0 * fc / nyq;
    let derivative = (r.side.inertia * s_w * 2.0 * PI).powi(2) * i2 * fc.powi(3) / nyq;
    let damping = (c_rel * s_w).powi(2) * 2.0 * i0 * fc / nyq;
    (torque + derivative + damping).sqrt()
}

fn compare(t: &Traces, r: &holzer::signal::Reconstruction, cutoff: Option<f64>, edge: f64) -> Outcome {
    let applied = series(t, "applied", "engine");
    assert_eq!(r.time.len(), applied.len() - 1, "the shortened last step is dropped from the uniform grid");
    let applied = &applied[..r.time.len()];
    let filtered = match cutoff {
        Some(fc) => zero_phase_lowpass(applied, r.sample_rate, fc).unwrap(),
        None => applied.to_vec(),
    };
    let mean = applied.iter().sum::<f64>() / applied.len() as f64;
    let rms_torque = rms(applied.iter().map(|v| v - mean));
    Outcome {
        against_filtered: rms_diff(&r.time, &r.engine_torque, &filtered, edge) / rms_torque,
        against_raw: rms_diff(&r.time, &r.engine_torque, applied, edge) / rms_torque,
        rms_torque,
    }
}

#[test]
fn reconstruction_recovers_the_simulated_engine_torque_under_noise() {
    // Seed 000's engine and receiver, undamped coupling: the shaft torque rings at the coupling's natural
    // frequency (about 1.9 kHz) on top of the engine torque, so T_c alone is far from T_e.
    let (model, system) = load("two-mass-engine.toml");
    let t = simulate(&model, &system);
    let side = engine_side(&system, "coupling", None).unwrap();
    let time = &t.time;
    let (tc, we, wr) =
        (series(&t, "torque", "coupling"), series(&t, "speed", "engine"), series(&t, "speed", "receiver"));
    let applied = series(&t, "applied", "engine");
    let mean = applied.iter().sum::<f64>() / applied.len() as f64;
    let rms_torque = rms(applied.iter().map(|v| v - mean));
    let ring = rms((0..tc.len()).map(|i| tc[i] - applied[i])) / rms_torque;
    assert!(ring > 0.1, "the coupling torque differs from the engine torque: {ring}");

    // Clean data, no filter: T_e = J dw/dt + T_c to the discretisation (central differences of the
    // trapezoidal rule's speeds, relative error (w h)^2 / 4 ~ 3e-4 at the ringing frequency).
    let opts = ReconstructOptions::default();
    let r = reconstruct(&side, time, tc, we, Some(wr), None, &opts).unwrap();
    let o = compare(&t, &r, None, 0.0);
    assert!(o.against_raw < 2e-3, "clean: {}", o.against_raw);
    assert!(r.regridded, "the last step of the run is shorter");

    // The same with the 5 kHz low-pass: the result is L[T_e] (one filter on every term), up to the ends.
    let fc = 5000.0;
    let opts = ReconstructOptions { cutoff_hz: Some(fc), ..Default::default() };
    let r = reconstruct(&side, time, tc, we, Some(wr), None, &opts).unwrap();
    let o = compare(&t, &r, Some(fc), 1e-3);
    assert!(o.against_filtered < 2e-3, "clean, filtered: {}", o.against_filtered);
    // What the cut-off removes of the engine torque itself (content above about 100th order).
    assert!(o.against_raw < 0.01, "clean, filtered, against the raw torque: {}", o.against_raw);

    // Noise: torque meter 0.5 N m (2 % of the torque's RMS), speeds 0.05 rad/s (0.016 % of the speed), white,
    // sampled at fs = 333 kHz; low-pass at 5 kHz (orders up to 100 at 3000 rpm).
    let (s_t, s_w) = (0.5, 0.05);
    let mut noise = Noise(2006);
    let (tcn, wen, wrn) = (noise.add(tc, s_t), noise.add(we, s_w), noise.add(wr, s_w));
    let r = reconstruct(&side, time, &tcn, &wen, Some(&wrn), None, &opts).unwrap();
    let o = compare(&t, &r, Some(fc), 1e-3);
    let expected = noise_left(&r, s_t, s_w, 0.0);
    eprintln!(
        "noisy: against L[T_e] {:.4}, against T_e {:.4}, rms {:.3}, expected {:.4}",
        o.against_filtered,
        o.against_raw,
        o.rms_torque,
        expected / o.rms_torque
    );
    // The error is the noise the filter lets through, as predicted, and under 2 % of the torque's RMS.
    let err = o.against_filtered * o.rms_torque;
    assert!(err > 0.8 * expected && err < 1.2 * expected, "noise left {err} N m, predicted {expected} N m");
    assert!(o.against_filtered < 0.02, "noisy vs filtered: {}", o.against_filtered);
    assert!(o.against_raw < 0.02, "noisy vs raw: {}", o.against_raw);
    // Mean and orders: the reconstruction's against the applied torque's on the same crank angle.
    let applied = &applied[..r.time.len()];
    let angle = holzer::signal::integrate_speed(&r.time, &we[..r.time.len()], 0.0).unwrap();
    let exact = order_analysis(&r.time, &angle, applied, &opts.orders).unwrap().average;
    let got = r.orders.as_ref().unwrap();
    assert_eq!(r.cycles, 1, "80 ms at 3000 rpm hold one complete four-stroke cycle from angle 0");
    assert!((r.mean_torque - exact.mean).abs() < 0.01 * exact.mean.abs(), "{} vs {}", r.mean_torque, exact.mean);
    for q in [0.5, 1.0, 1.5, 2.0, 3.0, 4.0] {
        let i = exact.orders.iter().position(|&o| (o - q).abs() < 1e-9).unwrap();
        let (a, b) = (got.amplitude[i], exact.amplitude[i]);
        assert!((a - b).abs() < 0.02 * b + 0.05, "order {q}: {a} vs {b}");
    }
}

#[test]
fn elastic_reading_needs_the_receiver_speed_and_the_shaft_damping() {
    // Damped coupling (10 N m s/rad), the meter reading only the elastic torque k twist: the damping torque
    // c (w_e - w_r) comes from the two speeds.
    let (model, system) = load("two-mass-engine-damped.toml");
    let t = simulate(&model, &system);
    let side = engine_side(&system, "coupling", None).unwrap();
    let k = model.shafts[0].stiffness;
    let elastic: Vec<f64> = series(&t, "twist", "coupling").iter().map(|x| k * x).collect();
    let (we, wr) = (series(&t, "speed", "engine"), series(&t, "speed", "receiver"));
    let mut noise = Noise(42);
    let (el, wen, wrn) = (noise.add(&elastic, 0.5), noise.add(we, 0.05), noise.add(wr, 0.05));
    let fc = 5000.0;
    let opts = ReconstructOptions { cutoff_hz: Some(fc), reading: TorqueReading::Elastic, ..Default::default() };
    let r = reconstruct(&side, &t.time, &el, &wen, Some(&wrn), None, &opts).unwrap();
    let good = compare(&t, &r, Some(fc), 1e-3);
    let expected = noise_left(&r, 0.5, 0.05, 10.0);
    eprintln!("elastic: against L[T_e] {:.4}, expected {:.4}", good.against_filtered, expected / good.rms_torque);
    let err = good.against_filtered * good.rms_torque;
    assert!(err > 0.8 * expected && err < 1.2 * expected, "noise left {err} N m, predicted {expected} N m");
    assert!(good.against_filtered < 0.02, "{}", good.against_filtered);
    // Without the damping term (taking the elastic torque for the total) the error is the damping torque.
    let wrong = ReconstructOptions { reading: TorqueReading::Total, ..opts.clone() };
    let r2 = reconstruct(&side, &t.time, &el, &wen, Some(&wrn), None, &wrong).unwrap();
    let bad = compare(&t, &r2, Some(fc), 1e-3);
    let n = r.time.len();
    let rel: Vec<f64> = (0..n).map(|i| 10.0 * (we[i] - wr[i])).collect();
    let damping = rms_diff(&r.time, &zero_phase_lowpass(&rel, r.sample_rate, fc).unwrap(), &vec![0.0; n], 1e-3);
    eprintln!(
        "elastic without the damping term: {:.4} (damping torque {:.4})",
        bad.against_filtered,
        damping / bad.rms_torque
    );
    assert!(bad.against_filtered > 0.8 * damping / bad.rms_torque, "{} vs {damping}", bad.against_filtered);
    assert!(
        bad.against_filtered > 3.0 * good.against_filtered,
        "{} vs {}",
        bad.against_filtered,
        good.against_filtered
    );
    // The receiver speed is required for it.
    match reconstruct(&side, &t.time, &el, &wen, None, None, &opts) {
        Err(Error::Input(m)) => assert!(m.contains("receiver end 'receiver'"), "{m}"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn bad_records_are_named() {
    let (_model, system) = load("two-mass-engine.toml");
    let side = engine_side(&system, "coupling", None).unwrap();
    let t: Vec<f64> = (0..100).map(|i| i as f64 * 1e-4).collect();
    let x = vec![1.0; 100];
    let w = vec![300.0; 100];
    let o = ReconstructOptions::default();
    let mut bad = t.clone();
    bad[40] = bad[39];
    match reconstruct(&side, &bad, &x, &w, None, None, &o) {
        Err(Error::Input(m)) => assert!(m.contains("time") && m.contains("sample 40"), "{m}"),
        other => panic!("{other:?}"),
    }
    let mut nan = w.clone();
    nan[3] = f64::NAN;
    match reconstruct(&side, &t, &x, &nan, None, None, &o) {
        Err(Error::Input(m)) => assert!(m.contains("engine speed") && m.contains("sample 3"), "{m}"),
        other => panic!("{other:?}"),
    }
    let high = ReconstructOptions { cutoff_hz: Some(6000.0), ..Default::default() };
    assert!(reconstruct(&side, &t, &x, &w, None, None, &high).is_err());
    // Shorter than a cycle: the series, but no orders.
    let r = reconstruct(&side, &t, &x, &w, None, None, &o).unwrap();
    assert!(r.orders.is_none() && r.notes.iter().any(|n| n.contains("no order content")));
    assert!((r.mean_torque - 1.0).abs() < 1e-12);
}

#[test]
fn a_record_shorter_than_the_filter_settles_is_noted() {
    // 40 samples every 10 us (0.39 ms) with a 5 kHz cut-off: fewer than 10 filter periods.
    let (_model, system) = load("two-mass-engine.toml");
    let side = engine_side(&system, "coupling", None).unwrap();
    let time: Vec<f64> = (0..40).map(|i| i as f64 * 1e-5).collect();
    let torque: Vec<f64> = time.iter().map(|t| 10.0 + (3000.0 * t).sin()).collect();
    let speed = vec![314.0; time.len()];
    let opts = ReconstructOptions { cutoff_hz: Some(5000.0), ..Default::default() };
    let r = reconstruct(&side, &time, &torque, &speed, None, None, &opts).unwrap();
    assert!(r.notes.iter().any(|n| n.contains("shorter than 10 periods")), "{:?}", r.notes);
    let opts = ReconstructOptions { cutoff_hz: Some(4e4), ..Default::default() };
    let r = reconstruct(&side, &time, &torque, &speed, None, None, &opts).unwrap();
    assert!(!r.notes.iter().any(|n| n.contains("shorter than 10 periods")), "{:?}", r.notes);
}
