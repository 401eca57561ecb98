//! Forced-response benchmarks: `cargo bench -p holzer --bench forced`.

use std::hint::black_box;
use std::time::Duration;

use faer::c64;
use holzer::forced::kernel::DynamicStiffness;
use holzer::forced::{self, ForcedOptions, TorqueSources};
use holzer::model::{End, Inertia, Model, Scaling, Shaft, TorqueSource};
use holzer::System;

mod common;

use common::Harness;

fn chain(n: usize, sources: Vec<TorqueSource>) -> Model {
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
    Model { inertias, shafts, excitations: sources, ..Default::default() }
}

const HARNESS: Harness = Harness {
    width: 56,
    min_runs: 5,
    max_runs: 10_000,
    budget: Duration::from_secs(2),
    ms_decimals: 2,
    seconds: false,
};

fn main() {
    common::one_thread();
    let run = common::selection();
    HARNESS.header();
    // Issue 10: the virtual engine's 3D crank, 48 orders x 131 speeds, every output synthesised.
    let name = "forced/crankshaft-i4 (3D frame, 48 orders x 131 speeds)";
    if run(name) {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/virtual-engine-i4.toml");
        let study = holzer::Study::from_file(path).unwrap();
        let options = ForcedOptions::default().speeds_rpm(1100.0, 2400.0, 10.0);
        HARNESS.time(name, || {
            black_box(study.forced(&options).unwrap());
        });
        let two = common::pool(2);
        HARNESS.time(&format!("{name}, 2 threads"), || {
            two.install(|| black_box(study.forced(&options).unwrap()));
        });
    }
    for n in [19, 100] {
        let name = format!("forced/1000-frequencies/chain-{n} (one solve each)");
        if run(&name) {
            let model = chain(n, Vec::new());
            let system = System::new(&model, None).unwrap();
            let ds = DynamicStiffness::new(&system, 0.0).unwrap();
            let mut x = vec![c64::new(0.0, 0.0); n];
            let mut scratch = x.clone();
            HARNESS.time(&name, || {
                for k in 0..1000 {
                    x.iter_mut().for_each(|v| *v = c64::new(0.0, 0.0));
                    x[0] = c64::new(1.0, 0.0);
                    ds.solve(1.0 + k as f64, &mut x, &mut scratch).unwrap();
                    black_box(&x);
                }
            });
        }
    }
    for n in [19, 100] {
        let name = format!("forced/1000-frequencies/chain-{n} (solve_many, 4 interleaved)");
        if run(&name) {
            let model = chain(n, Vec::new());
            let system = System::new(&model, None).unwrap();
            let ds = DynamicStiffness::new(&system, 0.0).unwrap();
            let ws: Vec<f64> = (0..1000).map(|k| 1.0 + k as f64).collect();
            let mut rhs = vec![vec![c64::new(0.0, 0.0); n]; 1000];
            HARNESS.time(&name, || {
                for r in rhs.iter_mut() {
                    r.iter_mut().for_each(|v| *v = c64::new(0.0, 0.0));
                    r[0] = c64::new(1.0, 0.0);
                }
                ds.solve_many(&ws, &mut rhs).unwrap();
                black_box(&rhs);
            });
            let two = common::pool(2);
            HARNESS.time(&format!("{name}, 2 threads"), || {
                for r in rhs.iter_mut() {
                    r.iter_mut().for_each(|v| *v = c64::new(0.0, 0.0));
                    r[0] = c64::new(1.0, 0.0);
                }
                two.install(|| ds.solve_many(&ws, &mut rhs)).unwrap();
                black_box(&rhs);
            });
        }
    }
    let name = "forced/sweep/19-dof 48 orders x 1000 speeds, all outputs";
    if run(name) {
        // 48 half orders on six "throws" (nodes 10..16), as an engine would load them.
        let sources = (1..=48)
            .flat_map(|q| {
                (10..16).map(move |node| TorqueSource {
                    name: format!("q{q}n{node}"),
                    at: node,
                    order: q as f64 * 0.5,
                    amplitude: 100.0 / q as f64,
                    phase: (node * q) as f64,
                    scaling: Scaling::Constant,
                    span: None,
                })
            })
            .collect();
        let model = chain(19, sources);
        let system = System::new(&model, None).unwrap();
        let opts =
            ForcedOptions::default().speed_list_rpm(&(0..1000).map(|i| 500.0 + 2.0 * i as f64).collect::<Vec<_>>());
        HARNESS.time(name, || {
            black_box(forced::forced_response(&system, &TorqueSources(&model.excitations), &opts).unwrap());
        });
        let two = common::pool(2);
        HARNESS.time(&format!("{name}, 2 threads"), || {
            two.install(|| {
                black_box(forced::forced_response(&system, &TorqueSources(&model.excitations), &opts).unwrap())
            });
        });
    }
    // The cold test's full sweep (engine excitation, undamped shafts, stresses), every output synthesised.
    let name = "forced/cold-test (48 orders x 1000 speeds, all outputs)";
    if run(name) {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/cold-test.toml");
        let study = holzer::Study::from_file(path).unwrap();
        let options =
            ForcedOptions::default().speed_list_rpm(&(0..1000).map(|i| 300.0 + 2.7 * i as f64).collect::<Vec<_>>());
        HARNESS.time(name, || {
            black_box(study.forced(&options).unwrap());
        });
    }
    // Issue 14: a design study of the cold test, 100 Latin-hypercube variants of two stiffnesses, each
    // modes + Campbell + the forced sweep (48 orders x 200 speeds, every output synthesised) and one peak;
    // on two threads and on one.
    let name = "study/cold-test (100 variants, 48 orders x 200 speeds each)";
    if run(name) {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/cold-test.toml");
        let study = holzer::Study::from_file(path).unwrap();
        let mut o = holzer::variants::DesignOptions::default();
        o.variations = ["shaft.clutch.stiffness=0.85:1.15", "shaft.main_coupling.stiffness=0.8:1.2"]
            .iter()
            .map(|v| holzer::model::parameter::Variation::parse(v).unwrap())
            .collect();
        o.samples = 100;
        o.peaks = vec![("twist".into(), "crank_nose".into())];
        o.forced =
            ForcedOptions::default().speed_list_rpm(&(0..200).map(|i| 300.0 + 13.5 * i as f64).collect::<Vec<_>>());
        let two = common::pool(2);
        HARNESS.time(&format!("{name}, 2 threads"), || {
            two.install(|| black_box(holzer::variants::design_study(&study, &o, &|| {}).unwrap()));
        });
        HARNESS.time(&format!("{name}, 1 thread"), || {
            black_box(holzer::variants::design_study(&study, &o, &|| {}).unwrap());
        });
    }
}
