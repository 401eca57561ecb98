//! Time-domain benchmarks: `cargo bench -p holzer --bench transient`.

use std::hint::black_box;
use std::time::Duration;

use holzer::model::{End, Inertia, Model, Shaft};
use holzer::transient::{self, Drive, InitialState, NodeState, NodeTorque, SimulationSpec, SpeedLaw, TorqueLaw};
use holzer::System;

mod common;

use common::Harness;

/// A 19-DOF chain like the forced-response bench's: inertias 0.05..0.11 kg m^2, 2e5.. N m/rad, damped.
fn chain(n: usize) -> Model {
    let inertias = (0..n)
        .map(|i| Inertia { name: format!("n{i}"), inertia: 0.05 + 0.01 * (i % 7) as f64, damping: 0.02, span: None })
        .collect();
    let shafts = (1..n)
        .map(|i| {
            let mut s =
                Shaft::with_stiffness(format!("s{i}"), End::Node(i - 1), End::Node(i), 2e5 + 1e4 * (i % 5) as f64);
            s.damping = 1.0;
            s
        })
        .collect();
    Model { inertias, shafts, ..Default::default() }
}

/// The same chain as a model file, with its shafts s6 and s12 replaced by two nonlinear `[[coupling]]`s
/// (docs/model-format.md): a backlash (0.1 mrad free play, contact stiffness and damping of the shaft it
/// replaces) and a progressive (hardening, mirrored) torque-twist table.
fn chain_with_couplings(n: usize) -> Model {
    let mut text = String::new();
    for i in 0..n {
        text += &format!("[[inertia]]\nname = \"n{i}\"\ninertia = {}\ndamping = 0.02\n", 0.05 + 0.01 * (i % 7) as f64);
    }
    for i in 1..n {
        let k = 2e5 + 1e4 * (i % 5) as f64;
        let between = format!("between = [\"n{}\", \"n{i}\"]", i - 1);
        text += &match i {
            6 => format!("[[coupling]]\nname = \"s{i}\"\ntype = \"backlash\"\n{between}\nstiffness = {k}\nbacklash = 1e-4\ndamping = 1.0\n"),
            12 => format!(
                "[[coupling]]\nname = \"s{i}\"\ntype = \"progressive\"\n{between}\ntwist = [0.0, 2e-4, 1e-3]\ntorque = [0.0, 40.0, 360.0]\ndamping = 1.0\n"
            ),
            _ => format!("[[shaft]]\nname = \"s{i}\"\n{between}\nstiffness = {k}\ndamping = 1.0\n"),
        };
    }
    Model::from_toml(&text, "chain-with-couplings").expect("valid model")
}

const HARNESS: Harness =
    Harness { width: 64, min_runs: 5, max_runs: 1_000, budget: Duration::from_secs(3), ms_decimals: 2, seconds: false };

fn main() {
    common::one_thread();
    let run = common::selection();
    HARNESS.header();
    let model = chain(19);
    let system = System::new(&model, None).unwrap();
    let h = 1e-5;
    // A torque series on the middle node and a twisted start: linear, one solve per step.
    let series = TorqueLaw::TimeSeries {
        times: (0..=100).map(|i| i as f64 * 0.01).collect(),
        torques: (0..=100).map(|i| 100.0 * (i as f64 * 0.7).sin()).collect(),
    };
    let linear = SimulationSpec {
        record_every: 10,
        initial: InitialState {
            speed: 100.0,
            nodes: vec![NodeState { node: "n0".into(), angle: Some(1e-3), speed: None }],
        },
        torques: vec![NodeTorque { node: "n9".into(), law: series }],
        ..SimulationSpec::new(1e5 * h, h)
    };
    for (label, record) in [("all 93 outputs", vec![]), ("2 outputs", vec!["torque@s9".into(), "speed@n18".into()])] {
        let name = format!("transient/1e5 steps/chain-19 linear, every 10th step, {label}");
        if run(&name) {
            let spec = SimulationSpec { record, ..linear.clone() };
            HARNESS.time(&name, || {
                black_box(transient::simulate(&system, &spec).unwrap());
            });
        }
    }
    let name = "transient/1e5 steps/chain-19 linear, drive at n0, every step, 2 outputs";
    if run(name) {
        let spec = SimulationSpec {
            record_every: 1,
            record: vec!["reaction@n0".into(), "twist@s9".into()],
            drives: vec![Drive::ideal("n0", SpeedLaw::Ramp { start_speed: 100.0, rate: 50.0, end_speed: None })],
            ..linear.clone()
        };
        HARNESS.time(name, || {
            black_box(transient::simulate(&system, &spec).unwrap());
        });
    }
    let name = "transient/1e5 steps/chain-19, two nonlinear couplings (backlash, progressive), 2 outputs";
    if run(name) {
        let nonlinear = chain_with_couplings(19);
        let system = System::new(&nonlinear, None).unwrap();
        let spec = SimulationSpec { record: vec!["torque@s9".into(), "speed@n18".into()], ..linear.clone() };
        HARNESS.time(name, || {
            black_box(transient::simulate(&system, &spec).unwrap());
        });
    }
    let name = "transient/1e5 steps/chain-19, quadratic load (state-dependent: iterated)";
    if run(name) {
        let spec = SimulationSpec {
            record: vec!["speed@n18".into()],
            torques: vec![NodeTorque { node: "n18".into(), law: TorqueLaw::Quadratic { coefficient: 0.01 } }],
            ..linear.clone()
        };
        HARNESS.time(name, || {
            black_box(transient::simulate(&system, &spec).unwrap());
        });
    }
}
