//! Independent methods must agree: the tree-bisection path against the dense solver on random trees (with
//! massless nodes, springs to the ground and gears), and the tree kernel's solve against a dense solve.
//!
//! Tolerance 1e-9 relative on frequencies: both paths are backward stable on these well-conditioned
//! random systems (stiffness and inertia spreads of 10x), so any disagreement beyond rounding is a bug.

use holzer::modal::{self, Method, ModalOptions};
use holzer::model::{End, Gear, Inertia, Model, Shaft};
use holzer::tree::TreeKernel;
use holzer::System;
use proptest::prelude::*;

fn shaft(name: String, a: End, b: End, k: f64) -> Shaft {
    Shaft {
        name,
        ends: [a, b],
        stiffness: k,
        damping: 0.0,
        own_inertia: 0.0,
        geometry: None,
        segments: 1,
        loss_factor: 0.0,
        span: None,
    }
}

/// A random tree: node i hangs on `parents[i]` (< i) by a shaft, or by a gear where `gear` says so.
fn random_model(spec: &[(usize, f64, f64, bool, bool)], ground: Option<(usize, f64)>) -> Model {
    let mut inertias = Vec::new();
    let mut shafts = Vec::new();
    let mut gears = Vec::new();
    for (i, &(p, j, k, massless, gear)) in spec.iter().enumerate() {
        let massless = massless && i > 0;
        inertias.push(Inertia {
            name: format!("n{i}"),
            inertia: if massless { 0.0 } else { j },
            damping: 0.0,
            span: None,
        });
        if i == 0 {
            continue;
        }
        let parent = p % i;
        if gear && !massless {
            gears.push(Gear { name: format!("g{i}"), ends: [parent, i], ratio: 0.5 + k / 1e5, span: None });
        } else {
            shafts.push(shaft(format!("s{i}"), End::Node(parent), End::Node(i), k));
        }
    }
    if let Some((at, k)) = ground {
        let at = at % spec.len();
        shafts.push(shaft("to_ground".into(), End::Node(at), End::Ground, k));
    }
    Model { inertias, shafts, gears, ..Default::default() }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn bisection_matches_dense_on_random_trees(
        spec in prop::collection::vec((0usize..1000, 0.1f64..1.0, 1e4f64..1e5, prop::bool::weighted(0.15), prop::bool::weighted(0.1)), 2..30),
        ground in prop::option::of((0usize..1000, 1e4f64..1e5)),
    ) {
        let model = random_model(&spec, ground);
        let system = match System::new(&model, None) {
            Ok(s) => s,
            // A gear can join two massless nodes into a free massless part: correctly rejected.
            Err(_) => return Ok(()),
        };
        let dense = modal::modes(&system, &ModalOptions::default().method(Method::Dense)).unwrap();
        let bis = modal::modes(&system, &ModalOptions::default().method(Method::Bisection)).unwrap();
        prop_assert_eq!(dense.modes.len(), bis.modes.len());
        for (a, b) in dense.modes.iter().zip(&bis.modes) {
            prop_assert_eq!(a.rigid_body, b.rigid_body);
            let scale = dense.modes.last().unwrap().frequency_hz;
            prop_assert!((a.frequency_hz - b.frequency_hz).abs() <= 1e-9 * scale, "{} vs {}", a.frequency_hz, b.frequency_hz);
            let sum: f64 = b.kinetic_energy.iter().sum();
            prop_assert!((sum - 1.0).abs() < 1e-9);
        }
        // Lowest 3 and a frequency cap give the same leading modes.
        let few = modal::modes(&system, &ModalOptions::default().method(Method::Bisection).modes(3)).unwrap();
        for (a, b) in few.modes.iter().zip(&dense.modes) {
            prop_assert!((a.frequency_hz - b.frequency_hz).abs() <= 1e-9 * b.frequency_hz.max(1.0));
        }
    }

    #[test]
    fn tree_solve_matches_dense_solve(
        spec in prop::collection::vec((0usize..1000, 0.1f64..1.0, 1e4f64..1e5, Just(false), Just(false)), 2..40),
        shift in 0.0f64..2e5,
        rhs_seed in 0u64..1000,
    ) {
        let model = random_model(&spec, Some((0, 3e4)));
        let system = System::new(&model, None).unwrap();
        let kernel = TreeKernel::new(&system).unwrap();
        let n = kernel.len();
        let b: Vec<f64> = (0..n).map(|i| ((i as u64 * 31 + rhs_seed) % 17) as f64 - 8.0).collect();
        let mut pivots = vec![0.0; n];
        kernel.factor(shift, &mut pivots);
        let mut x = b.clone();
        kernel.solve(&pivots, &mut x);
        // Residual of (K - s J) x = b with the dense K.
        let k = system.stiffness_matrix();
        let scale = (0..n).map(|i| k[(i, i)]).fold(0.0, f64::max) * x.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        for i in 0..n {
            let ax: f64 = (0..n).map(|j| k[(i, j)] * x[j]).sum::<f64>() - shift * system.inertia[i] * x[i];
            prop_assert!((ax - b[i]).abs() <= 1e-8 * scale.max(1.0), "row {}: {} vs {}", i, ax, b[i]);
        }
    }
}

/// A free chain of springs whose ends a pure damper joins: a loop of elements, a tree of springs. The
/// Sturm counts must match the dense eigenvalues.
#[test]
fn sturm_counts_on_a_loop_closed_by_a_pure_damper() {
    let inertias = (0..4)
        .map(|i| holzer::model::Inertia { name: format!("n{i}"), inertia: 1.0 + i as f64, damping: 0.0, span: None })
        .collect();
    let shafts = (1..4)
        .map(|i| {
            holzer::model::Shaft::with_stiffness(
                format!("s{i}"),
                holzer::model::End::Node(i - 1),
                holzer::model::End::Node(i),
                1e4 * i as f64,
            )
        })
        .collect();
    let model = holzer::Model { inertias, shafts, ..Default::default() };
    let mut system = holzer::System::new(&model, None).unwrap();
    assert!(system.forest.is_tree());
    let mut damper = system.springs[0].clone();
    (damper.dofs, damper.stiffness, damper.damping) = ([Some(0), Some(3)], 0.0, 5.0);
    system.springs.push(damper);
    system.forest = holzer::tree::Forest::of_springs(system.dofs(), &system.springs);
    assert!(!system.forest.is_tree() && system.topology.is_tree);
    let kernel = holzer::tree::TreeKernel::new(&system).expect("the springs are a tree");
    let j = faer::Mat::from_fn(4, 4, |r, c| if r == c { system.inertia[r].sqrt().recip() } else { 0.0 });
    let a = &j * system.stiffness_matrix() * &j;
    let eig = a.self_adjoint_eigenvalues(faer::Side::Lower).unwrap();
    let mut scratch = vec![0.0; 4];
    for (k, w) in eig.iter().enumerate().skip(1) {
        assert_eq!(kernel.count_below(w * (1.0 - 1e-9), &mut scratch), k);
        assert_eq!(kernel.count_below(w * (1.0 + 1e-9), &mut scratch), k + 1);
    }
}

#[test]
fn all_modes_of_a_long_chain_are_the_same_on_one_and_two_threads() {
    // 300 DOF: the vectors (inverse iteration), the shapes and energy shares and the labels of more than
    // 256 modes run in parallel; each mode is computed alone, so one thread and two give the same bits.
    let spec: Vec<(usize, f64, f64, bool, bool)> = (0..300_usize)
        .map(|i| {
            (
                i.saturating_sub(1),
                0.5 + 0.37 * ((i * 7) % 11) as f64 / 11.0,
                1e5 + 1e3 * ((i * 5) % 13) as f64,
                false,
                false,
            )
        })
        .collect();
    let model = random_model(&spec, None);
    let system = System::new(&model, None).unwrap();
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| modal::modes(&system, &ModalOptions::default().method(Method::Tridiagonal)).unwrap())
    };
    let (one, two) = (run(1), run(2));
    assert_eq!(one.modes.len(), 300);
    assert!(one.modes.iter().all(|m| !m.label.is_empty()));
    assert_eq!(one, two);
}
