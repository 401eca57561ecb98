//! The time domain of the 3D crankshaft frame: energy, rigid rotation, and the forced response.

use holzer::forced::{ForcedOptions, OrderKey};
use holzer::frame::Frame;
use holzer::transient::crank::{crank_run, CrankRun};
use holzer::Study;

fn model(extra: &str) -> Study {
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/virtual-engine-i4.toml")).unwrap();
    // Viscous damping only, so that the time and frequency domains damp alike: no loss factors.
    let text = text
        .replace("loss_factor = 0.01", "bearing_damping = \"3e4 N s/m\"")
        .replace("dynamic_magnifier = 8.0", "damping = \"30 N m s/rad\"");
    let text = format!("{text}\n{extra}");
    Study::from_toml(&text, concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/virtual-engine-i4.toml")).unwrap()
}

#[test]
fn newmark_conserves_the_energy_of_the_undamped_frame() {
    // No damping anywhere, the dynamometer held still, a blow on pin 2: kinetic + strain energy stays
    // constant (average acceleration is energy-exact for linear systems; 1e-9 for rounding over 2000 steps).
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/virtual-engine-i4.toml")).unwrap();
    let text = text
        .replace("loss_factor = 0.01", "")
        .replace("dynamic_magnifier = 8.0", "")
        .replace("thrust_damping = \"2e4 N s/m\"", "");
    let s =
        Study::from_toml(&text, concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/virtual-engine-i4.toml")).unwrap();
    let c = holzer::modal::coupled::build(s.system()).unwrap();
    let kick = Frame::dof(c.crank.pins[1], 1);
    let run = CrankRun {
        duration: 0.02,
        step: 1e-5,
        drive: "dyno".into(),
        speed: (0.0, 0.0),
        record_every: 1,
        engine: false,
        kick: Some((kick, 0.1)),
        options: Default::default(),
    };
    let t = crank_run(s.system(), &run).unwrap();
    let axial = t.find("axial", "pulley").unwrap();
    assert!(axial.values.iter().any(|v| v.abs() > 1e-9), "the blow moves the crank");
    let e = t.find("energy", "model").unwrap();
    let e0 = e.values[0];
    assert!(e0 > 0.0);
    for v in &e.values {
        assert!((v / e0 - 1.0).abs() < 1e-9, "{v} vs {e0}");
    }
}

#[test]
fn a_driven_crank_without_loads_turns_rigidly() {
    // Started in rigid rotation at the drive's constant speed, with nothing to excite it, the frame must
    // stay a rigid rotation: no twist, no axial motion (to rounding).
    let s = model("");
    let w = 1500.0 * std::f64::consts::PI / 30.0;
    let run = CrankRun {
        duration: 0.05,
        step: 2e-5,
        drive: "dyno".into(),
        speed: (w, w),
        record_every: 10,
        engine: false,
        kick: None,
        options: Default::default(),
    };
    let t = crank_run(s.system(), &run).unwrap();
    let twist = t.find("twist", "pulley-flywheel").unwrap();
    assert!(twist.values.iter().all(|v| v.abs() < 1e-12), "{:?}", &twist.values[..5]);
    let speed = t.find("speed", "pulley").unwrap();
    assert!(speed.values.iter().all(|v| (v - w).abs() < 1e-9 * w));
}

/// Amplitude of order q of a signal sampled at the crank angles `angle` over whole cycles.
fn order_amplitude(angle: &[f64], values: &[f64], q: f64) -> f64 {
    let n = values.len() as f64;
    let (mut re, mut im) = (0.0, 0.0);
    for (a, v) in angle.iter().zip(values) {
        re += v * (q * a).cos();
        im += v * (q * a).sin();
    }
    2.0 * (re * re + im * im).sqrt() / n
}

#[test]
fn steady_state_of_a_long_run_matches_the_forced_response() {
    // At a constant 1500 rpm the run settles to the periodic response the forced response computes
    // (the dynamometer held at constant speed there too: grounded by a stiff spring). Orders 2 and 4 of
    // the nose's axial motion and the pulley-flywheel twist over the last two cycles, within 2 % (measured
    // 0.01 .. 0.9 %: the Newmark period error at 2e-5 s, the explicit pin forces, the spring standing in for the drive).
    let rpm = 1500.0;
    let w = rpm * std::f64::consts::PI / 30.0;
    let s = model("");
    let run = CrankRun {
        duration: 1.2,
        step: 2e-5,
        drive: "dyno".into(),
        speed: (w, w),
        record_every: 1,
        engine: true,
        kick: None,
        options: Default::default(),
    };
    let t = crank_run(s.system(), &run).unwrap();
    let held = model("[[shaft]]\nname = \"drive\"\nbetween = [\"dyno\", \"ground\"]\nstiffness = 1e11");
    let f = held.forced(&ForcedOptions::default().speed_list_rpm(&[rpm]).orders(&[2.0, 4.0])).unwrap();
    let cycle = 4.0 * std::f64::consts::PI / w; // two revolutions
    let samples = (2.0 * cycle / run.step).round() as usize; // the last two cycles
    let time = &t.time[t.time.len() - samples..];
    let angle: Vec<f64> = time.iter().map(|t| w * t).collect();
    for (q, at, forced_q, forced_at) in [(2.0, "pulley", "axial", "pulley"), (4.0, "pulley", "axial", "pulley")] {
        let trace = t.find(forced_q, at).unwrap();
        let got = order_amplitude(&angle, &trace.values[trace.values.len() - samples..], q);
        let want = f.find(forced_q, forced_at, OrderKey::Order(q)).unwrap().values[0];
        eprintln!("{forced_q}@{at} order {q}: run {got:e}, forced {want:e}");
        assert!((got / want - 1.0).abs() < 0.02, "{forced_q}@{at} order {q}: run {got} vs forced {want}");
    }
    let twist = t.find("twist", "pulley-flywheel").unwrap();
    for q in [2.0, 4.0] {
        let got = order_amplitude(&angle, &twist.values[twist.values.len() - samples..], q);
        let want = f.find("twist", "pulley-flywheel", OrderKey::Order(q)).unwrap().values[0];
        eprintln!("twist order {q}: run {got:e}, forced {want:e}");
        assert!((got / want - 1.0).abs() < 0.02, "twist order {q}: run {got} vs forced {want}");
    }
}
