//! Time-domain benchmarks: `cargo bench -p holzer --bench transient`.

use std::hint::black_box;
use std::time::{Duration, Instant};

use holzer::model::{End, Inertia, Model, Shaft};
use holzer::transient::{self, Drive, InitialState, NodeState, NodeTorque, SimulationSpec, SpeedLaw, TorqueLaw};
use holzer::System;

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

fn time(name: &str, mut f: impl FnMut()) {
    f();
    let mut runs = Vec::new();
    let start = Instant::now();
    while runs.len() < 5 || (start.elapsed() < Duration::from_secs(3) && runs.len() < 1000) {
        let t = Instant::now();
        f();
        runs.push(t.elapsed());
    }
    runs.sort();
    let med = runs[runs.len() / 2].as_secs_f64();
    let shown = if med < 1e-3 { format!("{:.1} us", med * 1e6) } else { format!("{:.2} ms", med * 1e3) };
    println!("{name:<64} {shown:>12}   ({} runs)", runs.len());
}

fn main() {
    let filter: Option<String> = std::env::args().skip(1).find(|a| !a.starts_with('-'));
    let run = |name: &str| filter.as_deref().is_none_or(|f| name.contains(f));
    println!("{:<64} {:>12}", "case", "median");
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
            time(&name, || {
                black_box(transient::simulate(&model, &system, &spec).unwrap());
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
        time(name, || {
            black_box(transient::simulate(&model, &system, &spec).unwrap());
        });
    }
    let name = "transient/1e5 steps/chain-19, quadratic load (state-dependent: iterated)";
    if run(name) {
        let spec = SimulationSpec {
            record: vec!["speed@n18".into()],
            torques: vec![NodeTorque { node: "n18".into(), law: TorqueLaw::Quadratic { coefficient: 0.01 } }],
            ..linear.clone()
        };
        time(name, || {
            black_box(transient::simulate(&model, &system, &spec).unwrap());
        });
    }
}
