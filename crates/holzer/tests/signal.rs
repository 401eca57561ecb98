//! Order analysis against closed forms: synthetic multi-order signals on a crank angle whose speed ramps and
//! fluctuates, encoder speeds against the speed law, order tracking of a resonance, the zero-phase filter.
//!
//! Tolerances come from the interpolation error bounds (see `holzer::signal::Interpolation`): a sample of
//! x = sum A_q cos(q theta + phi_q) interpolated between nodes h rad apart is off by at most
//! e = h^2 / 8 sum A_q q^2 (linear) or 3/128 h^4 sum A_q q^4 (cubic; 1/24 at the end intervals). A DFT
//! coefficient of L samples each off by at most e is off by at most L e, so an amplitude 2 |X_k| / L by at
//! most 2 e, a mean by e, and a phase by asin(2 e / A_q).

use std::f64::consts::PI;

use holzer::signal::{
    encoder_speed, integrate_speed, interpolate, order_analysis, unwrap_angle, zero_phase_lowpass, Interpolation,
    OrderOptions,
};
use holzer::Error;

/// Speed law: a ramp of +50 % over a second with a +-20 % fluctuation at 7 Hz (not locked to the crank).
const W0: f64 = 2.0 * PI * 25.0; // 1500 rpm
const RAMP: f64 = 0.5; // 1/s
const FLUCT: f64 = 0.2;
const OMEGA: f64 = 2.0 * PI * 7.0;

fn speed(t: f64) -> f64 {
    W0 * (1.0 + RAMP * t) + FLUCT * W0 * (OMEGA * t).sin()
}
fn angle(t: f64) -> f64 {
    W0 * (t + 0.5 * RAMP * t * t) + FLUCT * W0 * (1.0 - (OMEGA * t).cos()) / OMEGA
}
/// Bounds of the speed law's derivatives over t in [0, 1].
const W_MAX: f64 = W0 * (1.0 + RAMP + FLUCT);
const W_MIN: f64 = W0 * (1.0 - FLUCT);
fn w2_max() -> f64 {
    FLUCT * W0 * OMEGA * OMEGA
}

/// (order, amplitude, phase in degrees) of the synthetic signal, plus its mean.
const ORDERS: [(f64, f64, f64); 4] = [(0.5, 2.0, 30.0), (1.0, 1.5, -70.0), (2.0, 1.0, 120.0), (4.5, 0.5, -150.0)];
const MEAN: f64 = 3.0;

fn signal(theta: f64) -> f64 {
    MEAN + ORDERS.iter().map(|&(q, a, p)| a * (q * theta + p.to_radians()).cos()).sum::<f64>()
}

fn sum_aq(power: i32) -> f64 {
    ORDERS.iter().map(|&(q, a, _)| a * q.powi(power)).sum()
}

fn phase_diff(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(360.0);
    d.min(360.0 - d)
}

/// Checks every window of the analysis against the synthetic signal with a per-sample error bound `e`.
fn check_windows(a: &holzer::signal::OrderAnalysis, e: f64) {
    assert!(a.windows.len() >= 10, "{} windows", a.windows.len());
    for w in &a.windows {
        assert!((w.mean - MEAN).abs() <= e, "mean {} vs {MEAN} (bound {e})", w.mean);
        for (i, &q) in a.orders.iter().enumerate() {
            let expected = ORDERS.iter().find(|o| (o.0 - q).abs() < 1e-9);
            match expected {
                Some(&(_, amp, ph)) => {
                    assert!(
                        (w.amplitude[i] - amp).abs() <= 2.0 * e,
                        "order {q}: {} vs {amp} (bound {})",
                        w.amplitude[i],
                        2.0 * e
                    );
                    let dp = phase_diff(w.phase_deg[i], ph);
                    assert!(dp <= (2.0 * e / amp).asin().to_degrees(), "order {q}: phase {} vs {ph}", w.phase_deg[i]);
                }
                None => assert!(w.amplitude[i] <= 2.0 * e, "order {q} should be absent: {}", w.amplitude[i]),
            }
        }
    }
}

fn record(dt: f64, duration: f64) -> (Vec<f64>, Vec<f64>) {
    let n = (duration / dt).round() as usize + 1;
    let t: Vec<f64> = (0..n).map(|i| i as f64 * dt).collect();
    let th: Vec<f64> = t.iter().map(|&t| angle(t)).collect();
    (t, th)
}

#[test]
fn multi_order_signal_with_varying_speed_is_recovered_linear_and_cubic() {
    let dt = 1e-4;
    let (t, th) = record(dt, 1.0);
    let x: Vec<f64> = th.iter().map(|&a| signal(a)).collect();
    // Node spacing in angle: at most the fastest speed times dt.
    let h = W_MAX * dt;
    for (how, e) in
        [(Interpolation::Linear, h * h / 8.0 * sum_aq(2)), (Interpolation::Cubic, h.powi(4) / 24.0 * sum_aq(4))]
    {
        let opts = OrderOptions { cycle_revolutions: 2.0, interpolation: how, ..Default::default() };
        let a = order_analysis(&t, &th, &x, &opts).unwrap();
        // No cycle decimated: at least the most samples in a cycle, and a 2^a 3^b at most a fifth above.
        let cycle = 4.0 * PI;
        let most = (0..=(th[th.len() - 1] / cycle) as usize)
            .map(|c| th.iter().filter(|&&x| x >= c as f64 * cycle && x < (c + 1) as f64 * cycle).count())
            .max()
            .unwrap();
        let n = a.samples_per_cycle;
        assert!(n >= most && (n as f64) < 1.2 * most as f64, "{n} for {most}");
        let mut m = n;
        for p in [2, 3] {
            while m % p == 0 {
                m /= p;
            }
        }
        assert_eq!(m, 1, "{n} is 2^a 3^b");
        assert!((a.orders[0] - 0.5).abs() < 1e-12 && (a.orders[1] - 1.0).abs() < 1e-12);
        check_windows(&a, e);
        assert!(e < if how == Interpolation::Linear { 2e-3 } else { 1e-5 }, "the bound itself is tight: {e}");
        // The coherent average of identical windows is the same spectrum.
        for &(q, amp, ph) in &ORDERS {
            let i = a.order_index(q).unwrap();
            assert!((a.average.amplitude[i] - amp).abs() <= 2.0 * e);
            assert!(phase_diff(a.average.phase_deg[i], ph) <= (2.0 * e / amp).asin().to_degrees());
        }
        // Mean speed of a window: its angle over its duration, against the speed law's mean over it.
        for w in &a.windows {
            let exact = (angle(w.end_time) - angle(w.start_time)) / (w.end_time - w.start_time);
            assert!((w.speed - exact).abs() < 1e-6 * exact, "{} vs {exact}", w.speed);
            assert!((w.speed_rpm - w.speed * 30.0 / PI).abs() < 1e-9 * w.speed_rpm);
            // Boundaries are whole cycles of 4 pi from angle 0. The boundary time is interpolated like the
            // signal: linearly, off by h^2 / 8 max|d2t/dtheta2| = h^2 / 8 max|w'| / min(w)^3 ~ 7e-8 s, i.e.
            // 2e-5 rad at the speed; cubic far less.
            let c = w.first_cycle as f64 * 4.0 * PI;
            assert!((angle(w.start_time) - c).abs() < 5e-5, "{} vs {c}", angle(w.start_time));
        }
    }
}

#[test]
fn angle_from_the_speed_trace_trapezoidal() {
    let dt = 1e-4;
    let (t, th) = record(dt, 1.0);
    let x: Vec<f64> = th.iter().map(|&a| signal(a)).collect();
    let w: Vec<f64> = t.iter().map(|&t| speed(t)).collect();
    let est = integrate_speed(&t, &w, 0.0).unwrap();
    // Trapezoidal rule: |error| <= t dt^2 / 12 max|w''| after time t.
    let dtheta = 1.0 * dt * dt / 12.0 * w2_max();
    let worst = est.iter().zip(&th).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(worst <= dtheta, "{worst} > {dtheta}");
    assert!(worst > 0.01 * dtheta, "the bound is realistic: {worst} vs {dtheta}");
    // The signal read at an angle off by at most dtheta is off by at most sum A q dtheta.
    let h = W_MAX * dt;
    let e = h.powi(4) / 24.0 * sum_aq(4) + dtheta * sum_aq(1);
    let a = order_analysis(&t, &est, &x, &OrderOptions::default()).unwrap();
    check_windows(&a, e);
}

/// Pulse times of an encoder with `teeth` teeth: theta(t) = 2 pi i / teeth, by Newton's method.
fn pulses(teeth: usize, duration: f64) -> Vec<f64> {
    let pitch = 2.0 * PI / teeth as f64;
    let mut out = Vec::new();
    let mut t = 0.0;
    for i in 0.. {
        let target = i as f64 * pitch;
        for _ in 0..50 {
            let step = (angle(t) - target) / speed(t);
            t -= step;
            if step.abs() < 1e-16 {
                break;
            }
        }
        if t > duration {
            break;
        }
        out.push(t);
    }
    out
}

#[test]
fn encoder_speed_matches_the_speed_law() {
    let teeth = 60;
    let p = pulses(teeth, 1.0);
    let enc = encoder_speed(&p, teeth).unwrap();
    assert_eq!(enc.speed.len(), p.len() - 1);
    assert_eq!(enc.time.len(), p.len() - 1);
    for (i, a) in enc.pulse_angle.iter().enumerate() {
        assert!((a - 2.0 * PI * i as f64 / 60.0).abs() < 1e-12);
        assert!((a - angle(p[i])).abs() < 1e-9, "pulse {i}");
    }
    // The mean speed over a pulse interval dt is w(t_mid) + w''(xi) dt^2 / 24 (midpoint rule).
    let dt_max = 2.0 * PI / 60.0 / W_MIN;
    let bound = w2_max() * dt_max * dt_max / 24.0 + 1e-9 * W_MAX;
    let mut worst = 0.0_f64;
    for (t, w) in enc.time.iter().zip(&enc.speed) {
        worst = worst.max((w - speed(*t)).abs());
    }
    assert!(worst <= bound, "{worst} > {bound}");
    assert!(worst > 0.05 * bound, "the bound is realistic: {worst} vs {bound}");
}

#[test]
fn order_analysis_on_an_encoder_angle() {
    // The signal is sampled on its own clock (10 kHz); the angle at those times comes from the pulses by
    // cubic interpolation (error 3/128 dt^4 max|theta''''| ~ 1e-8 rad, far below the bound used).
    let teeth = 60;
    let p = pulses(teeth, 1.0);
    let enc = encoder_speed(&p, teeth).unwrap();
    let t: Vec<f64> = (0..10_000).map(|i| p[0] + i as f64 * 1e-4).filter(|&t| t <= p[p.len() - 1]).collect();
    let th = interpolate(&enc.pulse_time, &enc.pulse_angle, &t, Interpolation::Cubic).unwrap();
    let dt_max = 2.0 * PI / 60.0 / W_MIN;
    let w3_max = FLUCT * W0 * OMEGA.powi(3) + 0.0;
    let dtheta = dt_max.powi(4) / 24.0 * w3_max;
    let worst = t.iter().zip(&th).map(|(t, a)| (a - angle(*t)).abs()).fold(0.0, f64::max);
    assert!(worst <= dtheta, "{worst} > {dtheta}");
    let x: Vec<f64> = t.iter().map(|&t| signal(angle(t))).collect();
    let h = W_MAX * 1e-4;
    let e = h.powi(4) / 24.0 * sum_aq(4) + dtheta * sum_aq(1);
    let a = order_analysis(&t, &th, &x, &OrderOptions::default()).unwrap();
    check_windows(&a, e);
}

#[test]
fn windows_of_two_cycles_refer_phases_to_angle_zero() {
    let dt = 1e-4;
    let (t, th) = record(dt, 1.0);
    let x: Vec<f64> = th.iter().map(|&a| signal(a)).collect();
    let h = W_MAX * dt;
    let e = h.powi(4) / 24.0 * sum_aq(4);
    let opts = OrderOptions { window_cycles: 2, hop_cycles: 1, ..Default::default() };
    let a = order_analysis(&t, &th, &x, &opts).unwrap();
    assert!((a.resolution() - 0.25).abs() < 1e-15);
    assert_eq!(a.windows.len(), a.cycles - 1);
    // Windows starting at odd and even cycles agree on every phase (q theta_start is not a multiple of
    // 2 pi for odd k), and the quarter orders are empty.
    check_windows(&a, e);
    assert!(a.windows.iter().any(|w| w.first_cycle % 2 == 1));
    assert!(a.order_index(0.25).is_ok());
    assert!(a.order_index(0.3).is_err());
}

#[test]
fn order_tracking_finds_a_resonance_in_a_run_up() {
    // Speed ramps 1000 -> 3000 rpm in 20 s; order 8 has the amplitude of a damped resonance at 300 Hz
    // (zeta = 0.05): A8 = 1 / sqrt((1 - r^2)^2 + (2 zeta r)^2), r = 8 w / w_n, largest at
    // n = 60 f_n / 8 sqrt(1 - 2 zeta^2) = 2244.4 rpm; order 2 has a constant 0.3.
    let (n0, n1, duration) = (1000.0, 3000.0, 20.0);
    let w0 = n0 * PI / 30.0;
    let rate = (n1 - n0) * PI / 30.0 / duration;
    let (wn, zeta) = (2.0 * PI * 300.0, 0.05);
    let amp = |w: f64| {
        let r = 8.0 * w / wn;
        1.0 / ((1.0 - r * r).powi(2) + (2.0 * zeta * r).powi(2)).sqrt()
    };
    let dt = 1e-4;
    let count = (duration / dt) as usize + 1;
    let t: Vec<f64> = (0..count).map(|i| i as f64 * dt).collect();
    let th: Vec<f64> = t.iter().map(|&t| w0 * t + 0.5 * rate * t * t).collect();
    let x: Vec<f64> = t
        .iter()
        .zip(&th)
        .map(|(&t, &a)| amp(w0 + rate * t) * (8.0 * a + 0.4).cos() + 0.3 * (2.0 * a - 1.0).cos())
        .collect();
    let a = order_analysis(&t, &th, &x, &OrderOptions::default()).unwrap();
    let track = a.tracking(&[2.0, 8.0]).unwrap();
    let peak = (0..track.time.len())
        .max_by(|&i, &j| track.tracks[1].amplitude[i].total_cmp(&track.tracks[1].amplitude[j]))
        .unwrap();
    let expected = 60.0 * 300.0 / 8.0 * (1.0 - 2.0 * zeta * zeta).sqrt();
    // A cycle spans 100 rpm/s x 53 ms = 5.3 rpm at the peak.
    assert!(
        (track.speed_rpm[peak] - expected).abs() < 5.3,
        "peak at {} rpm, expected {expected}",
        track.speed_rpm[peak]
    );
    let top = amp(expected * PI / 30.0);
    assert!((track.tracks[1].amplitude[peak] - top).abs() < 1e-3 * top, "{} vs {top}", track.tracks[1].amplitude[peak]);
    // Every window against the resonance curve at its mean speed (the amplitude changes by < 0.1 % within a
    // cycle), and order 2 constant.
    for i in 0..track.time.len() {
        let exact = amp(track.speed[i]);
        assert!((track.tracks[1].amplitude[i] - exact).abs() < 2e-3 * exact + 1e-4, "window {i}");
        // Order 2 holds 0.3 plus the leakage of order 8's change over the window: a linear change dA of the
        // amplitude of order bin 16 (k = 2 q for a cycle of two revolutions) leaks dA / (2 pi) (1 / |16 - 4| + 1 / (16 + 4))
        // into bin 4.
        let w = &a.windows[i];
        let da = (amp(w0 + rate * w.end_time) - amp(w0 + rate * w.start_time)).abs();
        let leak = da / (2.0 * PI) * (1.0 / 12.0 + 1.0 / 20.0);
        assert!(
            (track.tracks[0].amplitude[i] - 0.3).abs() < 1.1 * leak + 1e-5,
            "window {i}: {} (leak {leak})",
            track.tracks[0].amplitude[i]
        );
    }
    // The speed-order map: the bin holding the peak speed has the largest order-8 amplitude.
    let map = a.speed_order_map(25.0).unwrap();
    let k8 = a.order_index(8.0).unwrap();
    let best = (0..map.speed_rpm.len())
        .filter(|&b| map.windows[b] > 0)
        .max_by(|&i, &j| map.amplitude[i][k8].unwrap().total_cmp(&map.amplitude[j][k8].unwrap()))
        .unwrap();
    assert!((map.speed_rpm[best] - expected).abs() <= 12.5 + 5.3, "map peak at {}", map.speed_rpm[best]);
    assert_eq!(map.windows.iter().sum::<usize>(), a.windows.len());
    assert!(map.speed_rpm[0] < 1025.0 && *map.speed_rpm.last().unwrap() > 2975.0);
}

#[test]
fn unwrapping_a_wrapped_crank_angle() {
    let (t, th) = record(1e-4, 0.5);
    let wrapped: Vec<f64> = th.iter().map(|a| a.rem_euclid(4.0 * PI)).collect();
    let un = unwrap_angle(&wrapped, 4.0 * PI).unwrap();
    assert_eq!(un.len(), t.len());
    for (a, b) in un.iter().zip(&th) {
        assert!((a - b).abs() < 1e-9);
    }
    assert!(unwrap_angle(&wrapped, 0.0).is_err());
}

fn input_error(r: Result<impl std::fmt::Debug, Error>) -> String {
    match r {
        Err(Error::Input(m)) => m,
        other => panic!("expected an input error, got {other:?}"),
    }
}

#[test]
fn bad_inputs_are_named() {
    let (t, th) = record(1e-4, 0.2);
    let x: Vec<f64> = th.iter().map(|&a| signal(a)).collect();
    let o = OrderOptions::default();
    let mut bad_t = t.clone();
    bad_t[100] = bad_t[99];
    let m = input_error(order_analysis(&bad_t, &th, &x, &o));
    assert!(m.contains("time") && m.contains("sample 100"), "{m}");
    let mut bad_x = x.clone();
    bad_x[7] = f64::NAN;
    let m = input_error(order_analysis(&t, &th, &bad_x, &o));
    assert!(m.contains("signal") && m.contains("sample 7"), "{m}");
    let mut bad_a = th.clone();
    bad_a[50] = bad_a[40];
    let m = input_error(order_analysis(&t, &bad_a, &x, &o));
    assert!(m.contains("angle") && m.contains("sample 50"), "{m}");
    let m = input_error(order_analysis(&t[..10], &th[..10], &x[..10], &o));
    assert!(m.contains("no complete cycle"), "{m}");
    let m = input_error(order_analysis(&t, &th[1..], &x, &o));
    assert!(m.contains("samples"), "{m}");
    let a = order_analysis(&t, &th, &x, &o).unwrap();
    assert!(input_error(a.tracking(&[0.7])).contains("not resolved"));
    assert!(input_error(a.tracking(&[1e6])).contains("above"));
    assert!(input_error(a.speed_order_map(0.0)).contains("positive"));
    let m = input_error(encoder_speed(&[0.0, 1.0, 0.5, 2.0], 60));
    assert!(m.contains("sample 2"), "{m}");
    assert!(encoder_speed(&[0.0, 1.0], 0).is_err());
    let m = input_error(integrate_speed(&[0.0, 1.0, 2.0], &[1.0, -3.0, 1.0], 0.0));
    assert!(m.contains("sample 0 and sample 1"), "{m}");
    assert!(input_error(zero_phase_lowpass(&x, 1e4, 6e3)).contains("half the sample rate"));
}

#[test]
fn zero_phase_lowpass_has_the_butterworth_magnitude_and_no_delay() {
    let fs = 10_000.0;
    let fc = 500.0;
    let n = 20_000;
    for f in [50.0, 250.0, 400.0, 500.0, 700.0, 1000.0] {
        let x: Vec<f64> = (0..n).map(|i| (2.0 * PI * f * i as f64 / fs + 0.3).sin()).collect();
        let y = zero_phase_lowpass(&x, fs, fc).unwrap();
        // |H|^2 of the forward-backward pass, with the bilinear transform's frequency warping.
        let ratio = (PI * f / fs).tan() / (PI * fc / fs).tan();
        let gain = 1.0 / (1.0 + ratio.powi(8));
        // Interior (away from the padded ends): y = gain x exactly, no phase shift.
        let worst = (4000..n - 4000).map(|i| (y[i] - gain * x[i]).abs()).fold(0.0, f64::max);
        assert!(worst < 1e-6, "f = {f}: {worst}");
    }
    // A straight line (and so a slowly varying signal) passes unchanged up to the ends.
    let line: Vec<f64> = (0..3000).map(|i| 3.0 + 0.01 * i as f64).collect();
    let y = zero_phase_lowpass(&line, fs, fc).unwrap();
    assert!(y.iter().zip(&line).all(|(a, b)| (a - b).abs() < 1e-9));
}

#[test]
fn central_differences_have_the_sinc_gain() {
    let h = 1e-4;
    let w = 2.0 * PI * 300.0;
    let x: Vec<f64> = (0..1000).map(|i| (w * i as f64 * h).sin()).collect();
    let d = holzer::signal::derivative(&x, h).unwrap();
    let gain = (w * h).sin() / (w * h);
    for (i, di) in d.iter().enumerate().take(999).skip(1) {
        assert!((di - gain * w * (w * i as f64 * h).cos()).abs() < 1e-9 * w);
    }
    // Second-order ends.
    assert!((d[0] - w).abs() < (w * h).powi(2) * w);
}

/// The in-line four of seed 002 (examples/inline-four.toml) run up on its dynamometer, 2000 -> 2180 rpm at
/// 30 rpm/s, engine firing: the crankshaft mode (pulley against flywheel, mode 2) meets the 8th order at the
/// Campbell diagram's critical speed, and the order tracking of the pulley speed shows it.
#[test]
fn run_up_of_the_four_cylinder_shows_its_resonance_in_the_order_tracking() {
    use holzer::transient::{self, Drive, InitialState, SimulationSpec, SpeedLaw};
    let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/inline-four.toml");
    let model =
        holzer::Model::from_toml(&std::fs::read_to_string(&path).unwrap(), &path.display().to_string()).unwrap();
    let system = holzer::System::new(&model, None).unwrap();
    let modes = holzer::modal::modes(&system, &Default::default()).unwrap();
    let f2 = modes.modes.iter().filter(|m| !m.rigid_body).nth(1).unwrap().frequency_hz;
    let critical = 60.0 * f2 / 8.0;
    let rpm = PI / 30.0;
    let (n0, rate) = (2000.0, 30.0);
    let spec = SimulationSpec {
        record: vec!["angle@pulley".into(), "speed@pulley".into()],
        initial: InitialState { speed: n0 * rpm, nodes: vec![] },
        drives: vec![Drive::ideal("dyno", SpeedLaw::Ramp { start_speed: n0 * rpm, rate: rate * rpm, end_speed: None })],
        engine: Some(Default::default()),
        // On the steady state at the start speed: no start-up transient of the lightly damped modes.
        periodic_start: true,
        ..SimulationSpec::new(6.0, 5e-5)
    };
    let t = transient::simulate(&system, &spec).unwrap();
    let angle = &t.find("angle", "pulley").unwrap().values;
    let speed = &t.find("speed", "pulley").unwrap().values;
    let a = order_analysis(&t.time, angle, speed, &OrderOptions::default()).unwrap();
    let track = a.tracking(&[2.0, 8.0]).unwrap();
    let eighth = &track.tracks[1].amplitude;
    let peak = (0..eighth.len()).max_by(|&i, &j| eighth[i].total_cmp(&eighth[j])).unwrap();
    // Independent: the steady-state forced response at each window's mean speed, of the same model with each
    // loss factor replaced by the viscous damping the time domain uses for it (c = eta k / w_ref), and the
    // dynamometer free instead of speed-held (it is behind the soft coupling, far from the crankshaft mode):
    // the speed amplitude of order q is q w times the angle amplitude.
    let w_ref = |name: &str| t.hysteresis_frequencies.iter().find(|(n, _)| n == name).map_or(1.0, |x| x.1);
    let mut viscous = model.clone();
    for s in &mut viscous.shafts {
        s.damping += s.loss_factor * s.stiffness / w_ref(&s.name);
        s.loss_factor = 0.0;
    }
    let vsys = holzer::System::new(&viscous, None).unwrap();
    let engine =
        holzer::forced::engine::EngineExcitation::new(viscous.engine.as_ref().unwrap(), Default::default()).unwrap();
    let options = holzer::forced::ForcedOptions::default().speed_list_rpm(&track.speed_rpm).orders(&[8.0]);
    let forced = holzer::forced::forced_response(&vsys, &engine, &options).unwrap();
    let steady = &forced.find("angle", "pulley", holzer::forced::OrderKey::Order(8.0)).unwrap().values;
    // The peak: at the critical speed (the run-up lags a little), where the steady state has it, well above
    // both ends of the range.
    let steady: Vec<f64> = steady.iter().zip(&track.speed).map(|(x, w)| 8.0 * w * x).collect();
    let steady_peak = (0..steady.len()).max_by(|&i, &j| steady[i].total_cmp(&steady[j])).unwrap();
    assert!((track.speed_rpm[peak] - track.speed_rpm[steady_peak]).abs() < 20.0, "{}", track.speed_rpm[steady_peak]);
    assert!(eighth[peak] > 1.5 * eighth[0] && eighth[peak] > 1.5 * eighth[eighth.len() - 1]);
    // Every window away from the resonance against the steady state: within 6 %. The crank elements' loss
    // factor 0.01 gives the crankshaft mode zeta ~ 0.005: a time constant 1 / (zeta w) of ~0.1 s and a
    // half-power band of 2 zeta 2090 = 21 rpm, which the sweep crosses in ~0.7 s. Near the resonance the
    // run-up is not quasi-static (the response lags the sweep and overshoots after it: up to 25 % at
    // 2100 rpm here, the classic run-up distortion), so the windows within 60 rpm (three half-power bands)
    // of it are left out. The start is the periodic steady state at 2000 rpm, but the ramp's acceleration,
    // switched on at t = 0, sets the soft coupling's 22 Hz mode ringing (time constant ~0.12 s): the first
    // 0.5 s are left out too.
    let away: Vec<usize> =
        (0..eighth.len()).filter(|&i| (track.speed_rpm[i] - critical).abs() > 60.0 && track.time[i] > 0.5).collect();
    assert!(away.len() > 20, "{} windows away from the resonance", away.len());
    for i in away {
        let expected = steady[i];
        assert!(
            (eighth[i] - expected).abs() < 0.06 * expected,
            "{} rpm: {} vs {expected}",
            track.speed_rpm[i],
            eighth[i]
        );
    }
    assert!((track.speed_rpm[peak] - critical).abs() < 0.03 * critical, "peak at {} rpm", track.speed_rpm[peak]);
}
