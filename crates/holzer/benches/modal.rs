//! Modal benchmarks: `cargo bench -p holzer` (or `cargo bench -p holzer -- FILTER`).
//!
//! A plain harness (median of repeated runs after a warm-up) keeps the build lean; the numbers go into
//! docs/benchmarks.md. Models are built in memory: free-free chains of N DOF and seeded random trees.

use std::hint::black_box;
use std::time::{Duration, Instant};

use holzer::modal::{self, ModalOptions};
use holzer::model::{End, Inertia, Model, Shaft};
use holzer::System;

mod common;

use common::Harness;

fn shaft(a: usize, b: usize, k: f64) -> Shaft {
    Shaft {
        name: format!("s{a}-{b}"),
        ends: [End::Node(a), End::Node(b)],
        stiffness: k,
        damping: 0.0,
        own_inertia: 0.0,
        geometry: None,
        segments: 1,
        loss_factor: 0.0,
        span: None,
    }
}

fn inertias(n: usize, seed: &mut u64) -> Vec<Inertia> {
    (0..n).map(|i| Inertia { name: format!("n{i}"), inertia: 0.5 + rand(seed), damping: 0.0, span: None }).collect()
}

/// A small deterministic generator (xorshift) so that every run times the same model.
fn rand(state: &mut u64) -> f64 {
    *state ^= *state << 13;
    *state ^= *state >> 7;
    *state ^= *state << 17;
    (*state >> 11) as f64 / (1u64 << 53) as f64
}

fn chain(n: usize) -> System {
    let mut seed = 0x9E37_79B9_7F4A_7C15;
    let inertia = inertias(n, &mut seed);
    let shafts = (1..n).map(|i| shaft(i - 1, i, 1e5 * (1.0 + rand(&mut seed)))).collect();
    let model = Model { inertias: inertia, shafts, ..Default::default() };
    System::new(&model, None).expect("valid chain")
}

/// Random tree: each node hangs on one of the ten before it, so branches of all lengths occur.
fn tree(n: usize) -> System {
    let mut seed = 0x2545_F491_4F6C_DD1D;
    let inertia = inertias(n, &mut seed);
    let shafts = (1..n)
        .map(|i| {
            let back = 1 + (rand(&mut seed) * 10.0) as usize;
            shaft(i.saturating_sub(back), i, 1e5 * (1.0 + rand(&mut seed)))
        })
        .collect();
    let model = Model { inertias: inertia, shafts, ..Default::default() };
    System::new(&model, None).expect("valid tree")
}

fn cold_test() -> System {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/cold-test.toml");
    let text = std::fs::read_to_string(path).expect("example");
    System::new(&Model::from_toml(&text, path).expect("valid"), None).expect("assembles")
}

/// One timed run, no warm-up: for the cases that take seconds and gigabytes (all modes of 10,000 DOF).
fn once(name: &str, f: impl FnOnce()) {
    let t = Instant::now();
    f();
    println!("{name:<48} {:>12}   (1 run, no warm-up)", HARNESS.shown(t.elapsed()));
}

const HARNESS: Harness =
    Harness { width: 48, min_runs: 5, max_runs: 10_000, budget: Duration::from_secs(2), ms_decimals: 2, seconds: true };

fn main() {
    common::one_thread();
    let run = common::selection();
    let all = ModalOptions::default();
    let lowest20 = ModalOptions::default().modes(20);
    HARNESS.header();

    // Issue 10: assembly + all coupled modes of the example's I4 crank (318 frame DOFs + the driveline)
    // at the default discretisation: the frame built from the model, its K and M, the dense solve.
    if run("modes/all/crankshaft-i4") {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/virtual-engine-i4.toml");
        let study = holzer::Study::from_file(path).unwrap();
        HARNESS.time("modes/all/crankshaft-i4 (3D frame, coupled)", || {
            black_box(study.modes(&all).unwrap());
        });
    }
    // Issue 13: five stiffnesses of the cold test (each off by 10-20 %) fitted to five exact frequencies:
    // every trust-region iteration is one modal analysis with analytic sensitivities.
    if run("calibrate/cold-test-5x5") {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/cold-test.toml");
        let model = holzer::Model::from_toml(&std::fs::read_to_string(path).unwrap(), path).unwrap();
        let names = [
            "shaft.clutch.stiffness",
            "shaft.main_coupling.stiffness",
            "shaft.spindle.stiffness",
            "shaft.crank_65.stiffness",
            "shaft.crank_nose.stiffness",
        ];
        let params: Vec<_> = names.iter().map(|n| holzer::model::parameter::Parameter::parse(n).unwrap()).collect();
        let mut truth = model.clone();
        for (p, f) in params.iter().zip([1.2, 0.8, 1.15, 0.85, 1.2]) {
            let v = truth.parameter(p).unwrap();
            truth.set_parameter(p, v * f).unwrap();
        }
        let modes = modal::modes(&System::new(&truth, None).unwrap(), &all).unwrap();
        let measured = holzer::modal::compare::MeasuredModes {
            nodes: vec![],
            modes: modes
                .modes
                .iter()
                .filter(|m| !m.rigid_body)
                .take(5)
                .map(|m| holzer::modal::compare::MeasuredMode {
                    mode: m.number,
                    frequency_hz: m.frequency_hz,
                    damping_ratio: None,
                    shape: vec![],
                })
                .collect(),
        };
        let bounds: Vec<_> =
            params.iter().map(|p| holzer::calibrate::Bound { parameter: p.clone(), low: 0.5, high: 1.5 }).collect();
        let options = holzer::calibrate::CalibrateOptions::default();
        HARNESS.time("calibrate/cold-test-5x5 (5 stiffnesses, 5 freqs)", || {
            black_box(holzer::calibrate::calibrate(&model, &measured, &bounds, &options).unwrap());
        });
    }
    // Issue 13: the cold test with its clutch as a progressive coupling carrying a mean torque that rises
    // with speed: 1000 speeds, each an assembly and a modal analysis, the modes tracked by MAC.
    if run("campbell/speed-dependent") {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/cold-test.toml");
        let text = std::fs::read_to_string(path).unwrap().replace(
            "[[shaft]]\nname = \"clutch\"\nbetween = [\"clutch_a\", \"clutch_b\"]\nstiffness = \"1.4e5 N m/rad\"",
            "[[coupling]]\nname = \"clutch\"\ntype = \"progressive\"\nbetween = [\"clutch_a\", \"clutch_b\"]\n\
             twist = [\"0 deg\", \"1 deg\", \"2 deg\", \"3 deg\"]\ntorque = [0.0, 1500.0, 4000.0, 8000.0]\n\
             mean_torque_speeds = [\"0 rpm\", \"3000 rpm\"]\nmean_torques = [\"0 N m\", \"6000 N m\"]",
        );
        assert!(text.contains("mean_torques"), "the clutch block of the cold test changed");
        let study = holzer::Study::from_toml(&text, "cold-test-progressive").unwrap();
        let mut options = holzer::campbell::CampbellOptions::default().modal(ModalOptions::default().modes(20));
        options.speed_dependent = true;
        options.speed_steps = Some(999);
        options.speed_rpm = Some((0.0, 3000.0));
        HARNESS.time("campbell/speed-dependent (19 DOF, 20 modes, 1000 speeds)", || {
            black_box(study.campbell(&options).unwrap());
        });
    }
    if run("modes/all/cold-test-19") {
        let s = cold_test();
        HARNESS.time("modes/all/cold-test-19 (chain, tridiagonal)", || {
            black_box(modal::modes(&s, &all).unwrap());
        });
    }
    for n in [19, 100, 1000] {
        let name = format!("modes/all/chain-{n}");
        if run(&name) {
            let s = chain(n);
            HARNESS.time(&name, || {
                black_box(modal::modes(&s, &all).unwrap());
            });
        }
        let name = format!("modes/all/tree-{n}");
        if run(&name) {
            let s = tree(n);
            HARNESS.time(&name, || {
                black_box(modal::modes(&s, &all).unwrap());
            });
        }
    }
    // All modes of 10,000 DOF: O(N^2) work on both paths (chain: tridiagonal QR for the values, inverse
    // iteration per mode; tree: Sturm bisection and inverse iteration per mode), and the result alone holds
    // 4 N^2 doubles (shape, energies, DOF shape of every mode): 3.2 GB. One run each.
    for (kind, build) in [("chain", chain as fn(usize) -> System), ("tree", tree)] {
        let name = format!("modes/all/{kind}-10000");
        if run(&name) {
            let s = build(10_000);
            // Explicitly all: without a count, models above 2000 DOFs get their lowest 50 modes.
            let all = ModalOptions::default().modes(10_000);
            let mut method = None;
            once(&name, || method = Some(modal::modes(&s, &all).unwrap().method));
            println!("{:<48} {:>12}", "", format!("({:?})", method.unwrap()).to_lowercase());
        }
    }
    // A chain is a tree: the bisection path on the same 10,000-DOF chain, for comparison with the above.
    let name = "modes/all/chain-10000 (bisection)";
    if run(name) {
        let s = chain(10_000);
        let opts = ModalOptions::default().method(modal::Method::Bisection).modes(10_000);
        once(name, || {
            black_box(modal::modes(&s, &opts).unwrap());
        });
    }
    if run("modes/all/chain-100000") || run("modes/all/tree-100000") {
        println!("{:<48} {:>12}", "modes/all/{chain,tree}-100000", "excluded");
        println!("    (O(N^2): ~100x the 10,000 case, and 4 N^2 doubles = 320 GB of mode shapes and energies)");
    }
    for n in [19, 100, 1000, 10_000, 100_000] {
        for (kind, build) in [("chain", chain as fn(usize) -> System), ("tree", tree)] {
            let name = format!("modes/lowest-20/{kind}-{n}");
            if run(&name) {
                let s = build(n);
                HARNESS.time(&name, || {
                    black_box(modal::modes(&s, &lowest20).unwrap());
                });
            }
        }
    }
    if run("assemble/chain-100000") {
        let mut seed = 1;
        let inertia = inertias(100_000, &mut seed);
        let shafts = (1..100_000).map(|i| shaft(i - 1, i, 1e5)).collect();
        let model = Model { inertias: inertia, shafts, ..Default::default() };
        HARNESS.time("assemble/chain-100000", || {
            black_box(System::new(&model, None).unwrap());
        });
    }
}
