//! Calibration (`holzer::calibrate`): analytic sensitivities against central differences, recovery of
//! known parameters from their own frequencies (exact and with noise), parameters the data cannot
//! identify, and the errors of bad requests.

use holzer::calibrate::{calibrate, frequency_sensitivities, Bound, CalibrateOptions};
use holzer::modal::compare::{MeasuredMode, MeasuredModes};
use holzer::model::parameter::Parameter;
use holzer::{modal, Model, System};

fn cold_test() -> Model {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/cold-test.toml");
    Model::from_toml(&std::fs::read_to_string(path).unwrap(), path).unwrap()
}

fn damped_four() -> Model {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/virtual-engine-i4-damper.toml");
    Model::from_toml(&std::fs::read_to_string(path).unwrap(), path).unwrap()
}

fn p(name: &str) -> Parameter {
    Parameter::parse(name).unwrap()
}

/// The elastic natural frequencies of `model`, Hz.
fn frequencies(model: &Model) -> Vec<f64> {
    let system = System::new(model, None).unwrap();
    let modes = modal::modes(&system, &modal::ModalOptions::default().skip_damped(true)).unwrap();
    modes.modes.iter().filter(|m| !m.rigid_body).map(|m| m.frequency_hz).collect()
}

fn measured(f: &[f64]) -> MeasuredModes {
    MeasuredModes {
        nodes: vec![],
        modes: f
            .iter()
            .enumerate()
            .map(|(k, &f)| MeasuredMode { mode: k + 1, frequency_hz: f, damping_ratio: None, shape: vec![] })
            .collect(),
    }
}

fn bounds(names: &[&str], low: f64, high: f64) -> Vec<Bound> {
    names.iter().map(|n| Bound { parameter: p(n), low, high }).collect()
}

const FIVE: [&str; 5] = [
    "shaft.clutch.stiffness",
    "shaft.main_coupling.stiffness",
    "shaft.spindle.stiffness",
    "shaft.crank_65.stiffness",
    "shaft.crank_nose.stiffness",
];

#[test]
fn analytic_sensitivities_equal_central_differences() {
    // d f / d p from phi^T (dK/dp - w^2 dJ/dp) phi against central differences of the full modal
    // analysis with a relative step of 1e-5: the difference's truncation error is about (1e-5)^2 times
    // the second derivative, below 1e-6 relative for every mode (measured < 1e-8 on the larger ones).
    for (model, names) in [
        (
            cold_test(),
            vec![
                "shaft.clutch.stiffness",
                "shaft.spindle.stiffness",
                "inertia.flywheel.inertia",
                "inertia.motor.inertia",
                "damping.modal_ratio",
                "shaft.spindle.inertia",
            ],
        ),
        (damped_four(), vec!["damper.tvd.stiffness", "damper.tvd.ring_inertia", "damper.tvd.loss_factor"]),
    ] {
        let params: Vec<Parameter> = names.iter().map(|n| p(n)).collect();
        let (f0, d) = frequency_sensitivities(&model, None, &params).unwrap();
        for (j, q) in params.iter().enumerate() {
            let v = model.parameter(q).unwrap();
            let h = 1e-5 * v;
            let at = |x: f64| {
                let mut m = model.clone();
                m.set_parameter(q, x).unwrap();
                frequencies(&m)
            };
            let (up, down) = (at(v + h), at(v - h));
            let scale: f64 = f0.iter().map(|f| f / v).fold(0.0, f64::max);
            for i in 0..f0.len() {
                let numeric = (up[i] - down[i]) / (2.0 * h);
                assert!(
                    (d[i][j] - numeric).abs() <= 1e-6 * scale,
                    "{q} mode {}: analytic {} numeric {numeric}",
                    i + 1,
                    d[i][j]
                );
            }
        }
    }
}

fn perturbed(model: &Model, names: &[&str], factors: &[f64]) -> Model {
    let mut m = model.clone();
    for (n, f) in names.iter().zip(factors) {
        let q = p(n);
        let v = m.parameter(&q).unwrap();
        m.set_parameter(&q, v * f).unwrap();
    }
    m
}

#[test]
fn five_stiffnesses_come_back_from_five_exact_frequencies() {
    // The cold test with five stiffnesses off by +-20 %: its lowest five frequencies, calibrated from the
    // nominal model within 0.5 .. 1.5, give the perturbed stiffnesses back to 1e-6.
    let model = cold_test();
    let factors = [1.2, 0.8, 1.15, 0.85, 1.2];
    let truth = perturbed(&model, &FIVE, &factors);
    let f = frequencies(&truth);
    let fit = calibrate(&model, &measured(&f[..5]), &bounds(&FIVE, 0.5, 1.5), &CalibrateOptions::default()).unwrap();
    for (q, k) in fit.parameters.iter().zip(factors) {
        assert!(q.identifiable, "{q:?}");
        assert!((q.factor / k - 1.0).abs() < 1e-6, "{q:?} should be {k}");
    }
    assert!(fit.rms_after_percent.unwrap() < 1e-6 && fit.rms_before_percent.unwrap() > 1.0, "{fit:?}");
    // The calibrated model is the perturbed one: its frequencies agree with every measured one.
    for (a, b) in frequencies(&fit.model).iter().zip(&f[..5]) {
        assert!((a / b - 1.0).abs() < 1e-9);
    }
}

#[test]
fn with_noise_the_parameters_land_within_their_uncertainty() {
    // All 18 elastic frequencies with a fixed pseudo-random error of standard deviation 0.3 %: each fitted
    // stiffness lies within 3 of its standard uncertainties of the truth (a 99.7 % bound per parameter,
    // for a fixed draw so the test cannot flicker), and the uncertainty is of the size the noise implies
    // (not zero, not larger than the range).
    let model = cold_test();
    let factors = [0.85, 1.2, 0.9, 1.1, 0.8];
    let truth = perturbed(&model, &FIVE, &factors);
    let mut state = 12345u64;
    let mut normal = || {
        // Box-Muller from a 64-bit LCG (Knuth's MMIX constants).
        let mut u = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((state >> 11) as f64 + 0.5) / (1u64 << 53) as f64
        };
        let (a, b) = (u(), u());
        (-2.0 * a.ln()).sqrt() * (2.0 * std::f64::consts::PI * b).cos()
    };
    let f: Vec<f64> = frequencies(&truth).iter().map(|f| f * (1.0 + 0.003 * normal())).collect();
    let fit = calibrate(&model, &measured(&f), &bounds(&FIVE, 0.5, 1.5), &CalibrateOptions::default()).unwrap();
    for (q, k) in fit.parameters.iter().zip(factors) {
        let sd = q.uncertainty.expect("18 frequencies for 5 parameters leave a scatter") / q.initial;
        assert!(sd > 1e-5 && sd < 0.5, "{q:?}");
        assert!((q.factor - k).abs() < 3.0 * sd, "{q:?}: truth {k}, {} sd off", (q.factor - k) / sd);
    }
    let rms = fit.rms_after_percent.unwrap();
    assert!(rms > 0.1 && rms < 0.5, "{rms}");
}

#[test]
fn parameters_the_frequencies_cannot_determine_are_flagged_and_held() {
    // A damping does not move an undamped frequency; with one frequency of a two-mass model, its
    // stiffness and one inertia change it the same way: one is fitted, the other flagged and kept.
    let model = Model::from_toml(
        r#"
        [[inertia]]
        name = "a"
        inertia = 0.001
        [[inertia]]
        name = "b"
        inertia = 0.002
        [[shaft]]
        name = "k"
        between = ["a", "b"]
        stiffness = 2.5e4
        damping = 0.5
    "#,
        "two-mass",
    )
    .unwrap();
    let f = frequencies(&perturbed(&model, &["shaft.k.stiffness"], &[1.1]));
    let fit = calibrate(
        &model,
        &measured(&f),
        &bounds(&["shaft.k.stiffness", "inertia.a.inertia", "shaft.k.damping"], 0.5, 2.0),
        &CalibrateOptions::default(),
    )
    .unwrap();
    let held: Vec<&str> = fit.parameters.iter().filter(|q| !q.identifiable).map(|q| q.name.as_str()).collect();
    assert_eq!(held.len(), 2, "{fit:?}");
    assert!(held.contains(&"shaft.k.damping"));
    for q in fit.parameters.iter().filter(|q| !q.identifiable) {
        assert_eq!(q.value, q.initial);
        assert!(q.uncertainty.is_none());
    }
    assert!(fit.rms_after_percent.unwrap() < 1e-8, "{fit:?}");
    assert!(fit.notes.iter().any(|n| n.contains("do not depend on it")), "{:?}", fit.notes);
    assert!(fit.notes.iter().any(|n| n.contains("cannot tell it from")), "{:?}", fit.notes);
}

#[test]
fn bad_requests_are_refused_with_the_reason() {
    let model = cold_test();
    let m = measured(&[80.0]);
    let err = |names: &[&str], low: f64, high: f64| {
        let b: Vec<Bound> = names.iter().map(|n| Bound { parameter: p(n), low, high }).collect();
        calibrate(&model, &m, &b, &CalibrateOptions::default()).unwrap_err().to_string()
    };
    assert!(err(&["shaft.nope.stiffness"], 0.5, 2.0).contains("no shaft 'nope'"));
    assert!(err(&["shaft.clutch.stiffness"], 1.1, 2.0).contains("0 < LOW < 1 < HIGH"));
    assert!(err(&["shaft.clutch.stiffness", "shaft.clutch.stiffness"], 0.5, 2.0).contains("twice"));
    assert!(err(&["shaft.clutch.damping"], 0.5, 2.0).contains("is 0 in the model"));
    assert!(Parameter::parse("shaft.clutch.colour").unwrap_err().contains("fields: stiffness"));
    assert!(Parameter::parse("pulley.x.inertia").unwrap_err().contains("tables: inertia"));
    let too_many = measured(&vec![100.0; 19]);
    let b = bounds(&["shaft.clutch.stiffness"], 0.5, 2.0);
    let e = calibrate(&model, &too_many, &b, &CalibrateOptions::default()).unwrap_err().to_string();
    assert!(e.contains("19 measured modes"), "{e}");
}

#[test]
fn a_damping_comes_back_from_measured_order_responses() {
    // The in-line four with its viscous damper 1.6x as strong and crank_23 0.9x as stiff: its pulley-flywheel
    // twist and rubber-coupling torque in orders 2 and 4 over 1500..6000 rpm as the measurement. The
    // frequencies cannot see the damping (flagged); the order responses identify both, to 1e-6 (the
    // residuals vanish at the truth; their central-difference Jacobian only slows the convergence).
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/inline-four-damper.toml");
    let study = holzer::Study::from_file(path).unwrap();
    let names = ["damper.pulley_damper.damping", "shaft.crank_23.stiffness"];
    let factors = [1.6, 0.9];
    let truth = holzer::Study::new(perturbed(study.model(), &names, &factors), None).unwrap();
    let options = holzer::forced::ForcedOptions::default()
        .speeds_rpm(1500.0, 6000.0, 150.0)
        .orders(&[2.0, 4.0])
        .twist("pulley", "flywheel");
    let r = truth.forced(&options).unwrap();
    let mut points = Vec::new();
    for q in [2.0, 4.0] {
        for (signal, quantity, at) in [
            ("twist@pulley-flywheel", "twist", "pulley-flywheel"),
            ("torque@rubber_coupling", "torque", "rubber_coupling"),
        ] {
            let s = r.find(quantity, at, holzer::forced::OrderKey::Order(q)).unwrap();
            for (n, a) in r.speeds_rpm.iter().zip(&s.values) {
                points.push(holzer::forced::compare::MeasuredPoint {
                    signal: signal.into(),
                    speed_rpm: *n,
                    order: q,
                    amplitude: *a,
                });
            }
        }
    }
    let b = bounds(&names, 0.4, 3.0);
    let fit = study.calibrate(None, &points, false, &b, &CalibrateOptions::default()).unwrap();
    for (q, k) in fit.parameters.iter().zip(factors) {
        assert!(q.identifiable, "{q:?}");
        assert!((q.factor / k - 1.0).abs() < 1e-6, "{q:?} should be {k}");
    }
    assert!(fit.response_rms_before_percent.unwrap() > 1.0 && fit.response_rms_after_percent.unwrap() < 1e-6);
    assert!(fit.rms_after_percent.is_none() && fit.residuals.is_empty());
    // The same with the natural frequencies only: the damping is flagged and held.
    let f = frequencies(truth.model());
    let fit = study.calibrate(Some(&measured(&f[..4])), &[], false, &b, &CalibrateOptions::default()).unwrap();
    assert!(!fit.parameters[0].identifiable && fit.parameters[1].identifiable, "{:?}", fit.parameters);
}
