//! The time domain of the 3D crankshaft frame: energy, rigid rotation, and the forced response.

use holzer::forced::{ForcedOptions, OrderKey};
use holzer::frame::Frame;
use holzer::transient::crank::{crank_run, CrankRun};
use holzer::Study;

mod common;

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
        ..Default::default()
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
        ..Default::default()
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
        record: [
            "axial@pulley",
            "twist@pulley-flywheel",
            "force_x@mb2",
            "force_y@mb2",
            "force@mb4",
            "torque@dumb_bell",
        ]
        .map(String::from)
        .to_vec(),
        ..Default::default()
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
    // The block-frame bearing loads: the run turns each sample by the journal's angle, the forced response
    // shifts the crank-frame orders by one (all orders, so that orders q +- 1 are there); orders 1 (the
    // rotating mean load: counterweights, centrifugal forces), 2 and 4, within 2 % of the largest.
    let all = held.forced(&ForcedOptions::default().speed_list_rpm(&[rpm])).unwrap();
    for at in ["mb2"] {
        for q in ["force_x", "force_y"] {
            let trace = t.find(q, at).unwrap();
            let tail = &trace.values[trace.values.len() - samples..];
            let largest =
                (1..=8).map(|k| all.find(q, at, OrderKey::Order(k as f64)).unwrap().values[0]).fold(0.0, f64::max);
            for order in [1.0, 2.0, 4.0] {
                let got = order_amplitude(&angle, tail, order);
                let want = all.find(q, at, OrderKey::Order(order)).unwrap().values[0];
                eprintln!("{q}@{at} order {order}: run {got:e}, forced {want:e}");
                assert!((got - want).abs() < 0.02 * largest, "{q}@{at} order {order}: run {got} vs forced {want}");
            }
        }
    }
    let torque = t.find("torque", "dumb_bell").unwrap();
    let got = order_amplitude(&angle, &torque.values[torque.values.len() - samples..], 2.0);
    let want = all.find("torque", "dumb_bell", OrderKey::Order(2.0)).unwrap().values[0];
    assert!((got / want - 1.0).abs() < 0.02, "torque@dumb_bell order 2: run {got} vs forced {want}");
    let peak = t.find("force", "mb4").unwrap().values[t.time.len() - samples..].iter().fold(0.0_f64, |m, v| m.max(*v));
    let want = all.find("force", "mb4", OrderKey::Synthesis).unwrap().values[0];
    assert!((peak / want - 1.0).abs() < 0.02, "force@mb4 peak: run {peak} vs forced {want}");
    let twist = t.find("twist", "pulley-flywheel").unwrap();
    for q in [2.0, 4.0] {
        let got = order_amplitude(&angle, &twist.values[twist.values.len() - samples..], q);
        let want = f.find("twist", "pulley-flywheel", OrderKey::Order(q)).unwrap().values[0];
        eprintln!("twist order {q}: run {got:e}, forced {want:e}");
        assert!((got / want - 1.0).abs() < 0.02, "twist order {q}: run {got} vs forced {want}");
    }
}

#[test]
fn craig_bampton_reduced_run_matches_the_full_frame() {
    // The reduced crank (journals, pins, ends, driveline and the default 24 fixed-interface modes)
    // against the full frame, the example as it is (loss factors), 0.2 s at 1800 rpm with the engine
    // firing from a rigid start, the same step: every recorded trace within 0.5 % of its largest
    // deviation from its mean over the whole run (measured 0.15 %, the bearing loads; 18 modes leave 9 %
    // there and 5 % in a pin's bending, 36 no better than 24: the kept set must hold the webs' mode
    // families the pin loads drive, docs/cranktrain.md).
    let s = Study::from_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/virtual-engine-i4.toml")).unwrap();
    let w = 1800.0 * std::f64::consts::PI / 30.0;
    let record: Vec<String> =
        ["twist@pulley-flywheel", "axial@pulley", "bending@crank:pin2", "force_y@mb3", "speed@pulley", "force@mb1"]
            .map(String::from)
            .to_vec();
    let run = |reduction| CrankRun {
        duration: 0.2,
        step: 2e-5,
        drive: "dyno".into(),
        speed: (w, w),
        record: record.clone(),
        reduction,
        ..Default::default()
    };
    let full = crank_run(s.system(), &run(None)).unwrap();
    let reduced = crank_run(s.system(), &run(Some(holzer::model::simulation::DEFAULT_CRANK_MODES))).unwrap();
    assert!(reduced.notes[0].contains("Craig-Bampton: 93 DOFs of 165"), "{}", reduced.notes[0]);
    for (a, b) in full.series.iter().zip(&reduced.series) {
        let mean = a.values.iter().sum::<f64>() / a.values.len() as f64;
        let big = a.values.iter().fold(0.0_f64, |m, v| m.max((v - mean).abs()));
        let worst = a.values.iter().zip(&b.values).fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()));
        eprintln!("{}@{}: worst {:.2e} of {big:.3e}", a.quantity, a.at, worst / big);
        assert!(worst <= 5e-3 * big, "{}@{}: {worst} of {big}", a.quantity, a.at);
    }
}

#[test]
fn unknown_record_names_are_refused_with_the_known_places() {
    let s = model("");
    let run = CrankRun { drive: "dyno".into(), record: vec!["force_x@mb9".into()], ..Default::default() };
    let e = crank_run(s.system(), &run).unwrap_err().to_string();
    assert!(e.contains("mb9") && e.contains("mb1"), "{e}");
    let run = CrankRun { drive: "dyno".into(), record: vec!["wobble@pulley".into()], ..Default::default() };
    let e = crank_run(s.system(), &run).unwrap_err().to_string();
    assert!(e.contains("wobble") && e.contains("axial"), "{e}");
}

#[test]
fn excitation_sources_act_in_the_run_as_in_the_forced_response() {
    // An [[excitation]] torque of order 3 on the engine-side flange and one of order 5 on the pulley, the engine
    // off, at a constant 1500 rpm: the settled run's orders of the twist pulley-flywheel equal the forced
    // response to the same sources within 2 % (measured 0.04 %; as the engine's pin forces above).
    let s = model(
        "[[excitation]]\nat = \"flange_engine\"\norder = 3.0\namplitude = \"200 N m\"\n\
         [[excitation]]\nat = \"pulley\"\norder = 5.0\namplitude = \"50 N m\"\nphase = 0.5",
    );
    let rpm = 1500.0;
    let w = rpm * std::f64::consts::PI / 30.0;
    let run = CrankRun {
        duration: 1.0,
        step: 2e-5,
        drive: "dyno".into(),
        speed: (w, w),
        engine: false,
        record: vec!["twist@pulley-flywheel".into(), "twist@flange_engine-dyno".into()],
        ..Default::default()
    };
    let t = crank_run(s.system(), &run).unwrap();
    let held = model(
        "[[excitation]]\nat = \"flange_engine\"\norder = 3.0\namplitude = \"200 N m\"\n\
         [[excitation]]\nat = \"pulley\"\norder = 5.0\namplitude = \"50 N m\"\nphase = 0.5\n\
         [[shaft]]\nname = \"drive\"\nbetween = [\"dyno\", \"ground\"]\nstiffness = 1e11",
    );
    let sources = holzer::forced::TorqueSources(held.system().sources());
    let mut options = ForcedOptions::default().speed_list_rpm(&[rpm]);
    options.twists = vec![("pulley".into(), "flywheel".into()), ("flange_engine".into(), "dyno".into())];
    let f = holzer::forced::crank::crank_forced_response(held.system(), &sources, None, &options).unwrap();
    let cycle = 4.0 * std::f64::consts::PI / w;
    let samples = (2.0 * cycle / run.step).round() as usize;
    let time = &t.time[t.time.len() - samples..];
    let angle: Vec<f64> = time.iter().map(|t| w * t).collect();
    for (q, at) in [(3.0, "pulley-flywheel"), (5.0, "pulley-flywheel"), (3.0, "flange_engine-dyno")] {
        let quantity = "twist";
        let trace = t.find(quantity, at).unwrap();
        let got = order_amplitude(&angle, &trace.values[trace.values.len() - samples..], q);
        let want = f.find(quantity, at, OrderKey::Order(q)).unwrap().values[0];
        eprintln!("{quantity}@{at} order {q}: run {got:e}, forced {want:e}");
        assert!((got / want - 1.0).abs() < 0.02, "{quantity}@{at} order {q}: run {got} vs forced {want}");
    }
}

#[test]
fn film_bearings_on_a_light_single_throw_follow_the_rigid_crank_orbits() {
    // The 3D run with the short-bearing films on both journals (implicit, condensed Newton each step)
    // against `holzer bearings`' quasi-static mobility orbits of the rigid crank (Booker, RK4 at 1 deg):
    // after six cycles at 1500 rpm the largest relative eccentricity and load of the last cycle within 1 %
    // (measured 0.03 % and 0.01 %; what differs: the light journals' inertia, the crank's flexibility,
    // the two integrators, the film picking the load up from rest at the start).
    // The same with the FD table film on both sides (model = "table").
    for film_model in ["short", "table"] {
        film_run_matches_rigid_orbits(&common::single_throw(100.0, 0.8, Some(film_model)), film_model);
    }
}

fn film_run_matches_rigid_orbits(s: &Study, film_model: &str) {
    let rpm = 1500.0;
    let w = rpm * std::f64::consts::PI / 30.0;
    let cycle = 4.0 * std::f64::consts::PI / w;
    let run = CrankRun {
        duration: 6.0 * cycle,
        step: 2e-5,
        drive: "flywheel".into(),
        speed: (w, w),
        record: ["eccentricity@mb1", "force@mb1", "eccentricity@mb2"].map(String::from).to_vec(),
        films: s.model().main_bearings.clone(),
        ..Default::default()
    };
    let t = crank_run(s.system(), &run).unwrap();
    let rigid = s.bearings(&holzer::bearings::BearingOptions::default().speeds_rpm(&[rpm])).unwrap();
    let last = (cycle / run.step).round() as usize;
    let tail_max = |q: &str, at: &str| {
        let v = &t.find(q, at).unwrap().values;
        v[v.len() - last..].iter().fold(0.0_f64, |m, x| m.max(*x))
    };
    for (i, name) in ["mb1", "mb2"].iter().enumerate() {
        let got = tail_max("eccentricity", name);
        let want = rigid.bearings[i].max_relative_eccentricity[0];
        eprintln!("{film_model} {name}: 3D films e_max {got}, rigid orbit {want}");
        assert!((got / want - 1.0).abs() < 0.01, "{film_model} {name}: {got} vs {want}");
    }
    let load = tail_max("force", "mb1");
    let want = rigid.bearings[0].max_load_n[0];
    eprintln!("{film_model} mb1 load {load} vs {want}");
    assert!((load / want - 1.0).abs() < 0.01, "{film_model} mb1 load {load} vs {want}");
}

#[test]
fn film_run_of_the_example_keeps_every_spring_s_loss_factor() {
    // Taking the journals' linear supports out must leave the other springs' loss factors with their
    // springs (parallel lists): the rubber coupling's reference frequency is still reported.
    let s = Study::from_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/virtual-engine-i4.toml")).unwrap();
    let w = 2200.0 * std::f64::consts::PI / 30.0;
    let run = CrankRun {
        duration: 0.01,
        step: 2e-5,
        drive: "dyno".into(),
        speed: (w, w),
        record: vec!["eccentricity@mb3".into()],
        films: s.model().main_bearings.clone(),
        ..Default::default()
    };
    let t = crank_run(s.system(), &run).unwrap();
    assert!(t.notes[0].contains("rubber_coupling"), "{}", t.notes[0]);
    let e = &t.find("eccentricity", "mb3").unwrap().values;
    assert!(e.iter().all(|v| (0.0..1.0).contains(v)) && e.last().unwrap() > &0.1, "{:?}", &e[e.len() - 3..]);
}

#[test]
fn an_overloaded_film_is_reported_not_hidden() {
    // An oil a thousand times too thin cannot carry the gas load: the journal is driven to the edge of
    // the clearance, where the film force is held: the run says so in a note, or stops with an error that
    // says why (never a silent result).
    let s = common::single_throw(100.0, 0.8, Some("short"));
    let w = 1500.0 * std::f64::consts::PI / 30.0;
    let mut films = s.model().main_bearings.clone();
    films.iter_mut().for_each(|b| b.viscosity *= 1e-3);
    let run = CrankRun {
        duration: 0.08,
        step: 2e-5,
        drive: "flywheel".into(),
        speed: (w, w),
        record: vec!["eccentricity@mb1".into()],
        films,
        ..Default::default()
    };
    match crank_run(s.system(), &run) {
        Ok(t) => assert!(t.notes.iter().any(|n| n.contains("mb1") && n.contains("cannot carry")), "{:?}", t.notes),
        Err(e) => assert!(e.to_string().contains("may not carry the load"), "{e}"),
    }
}

/// An overhung load (fixed in the block) in the 3D run: over whole revolutions the crank's own
/// centrifugal forces average out, so what the load adds to the mains' mean block-frame forces must
/// balance it: the sum equals the force and the moment about journal 1 is -F a (within 1 % of F, measured
/// 0.3 %: the vibration the suddenly applied load starts, averaged over two revolutions).
#[test]
fn an_overhung_load_is_carried_by_the_mains_in_the_3d_run() {
    let s = Study::from_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/virtual-engine-i4.toml")).unwrap();
    let w = 3000.0 * std::f64::consts::PI / 30.0;
    let belt = holzer::model::crank_loads::OverhungLoad {
        name: "belt".into(),
        end: holzer::model::crank_loads::End::Front,
        overhang: 0.1,
        span: None,
        force: [3000.0, -2000.0],
    };
    let record: Vec<String> = (1..=5).flat_map(|j| [format!("force_x@mb{j}"), format!("force_y@mb{j}")]).collect();
    let run = |overhung: Vec<holzer::model::crank_loads::OverhungLoad>| {
        let r = CrankRun {
            duration: 0.06,
            step: 2e-5,
            drive: "dyno".into(),
            speed: (w, w),
            engine: false,
            record: record.clone(),
            overhung,
            ..Default::default()
        };
        crank_run(s.system(), &r).unwrap()
    };
    let (plain, loaded) = (run(Vec::new()), run(vec![belt]));
    // The last two revolutions (0.04 s at 3000 rpm).
    let mean = |t: &holzer::transient::Traces, q: &str, b: usize| {
        let v = &t.find(q, &format!("mb{b}")).unwrap().values;
        let from = v.len() - 2001;
        v[from..v.len() - 1].iter().sum::<f64>() / 2000.0
    };
    let crank = s.model().crankshaft.as_ref().unwrap();
    let mut x = vec![0.0];
    for t in &crank.throws {
        x.push(x[x.len() - 1] + crank.journal_length + 2.0 * t.web_thickness + t.pin_length);
    }
    for (c, q) in ["force_x", "force_y"].iter().enumerate() {
        let d: Vec<f64> = (1..=5).map(|b| mean(&loaded, q, b) - mean(&plain, q, b)).collect();
        let sum: f64 = d.iter().sum();
        let moment: f64 = d.iter().zip(&x).map(|(f, x)| f * x).sum();
        let f = [3000.0, -2000.0][c];
        assert!((sum - f).abs() < 0.01 * 3000.0, "{q}: {d:?}");
        assert!((moment + 0.1 * f).abs() < 0.01 * 3000.0 * 0.1, "{q}: moment {moment} vs {}", -0.1 * f);
    }
}
