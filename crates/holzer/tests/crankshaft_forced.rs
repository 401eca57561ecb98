//! The forced response of the 3D crankshaft frame: pin forces, modal truncation with residual, and
//! consistency with the equivalent torsional chain.

use holzer::forced::{crank, ForcedOptions, OrderKey, TorqueSources};
use holzer::Study;

mod common;

fn example() -> Study {
    Study::from_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/virtual-engine-i4.toml")).unwrap()
}

fn options(speeds: &[f64]) -> ForcedOptions {
    ForcedOptions::default().speed_list_rpm(speeds)
}

#[test]
fn truncated_modes_with_residual_match_the_complete_modal_solution() {
    // The direct dense solve of (K + iH + iwC - w^2 M) X = F is the reference. The default keeps the modes
    // to 5 x the highest excitation frequency and the static residual vector of every loaded DOF: every
    // value within 1e-3 of the largest value of its quantity (a value the cylinders cancel, like the 5th
    // order in the stiff nose journal, is a difference of large modal terms and is not held to its own
    // size; docs/cranktrain.md).
    let s = example();
    let system = s.system();
    let engine = s.model().engine.as_ref().unwrap();
    let sources = TorqueSources(&[]);
    let o = options(&[1100.0, 1700.0, 2250.0]);
    let eng = Some((engine, Default::default(), None));
    let cut = crank::crank_forced_response(system, &sources, eng, &o).unwrap();
    let all = crank::crank_forced_response_cut(system, &sources, eng, &o, f64::INFINITY).unwrap();
    assert_eq!(cut.series.len(), all.series.len());
    let mut checked = 0;
    let largest = |q: &str| {
        all.series.iter().filter(|s| s.quantity == q).flat_map(|s| &s.values).fold(0.0_f64, |m, v| m.max(v.abs()))
    };
    for (a, b) in cut.series.iter().zip(&all.series) {
        assert_eq!((a.quantity, &a.at, a.order), (b.quantity, &b.at, b.order));
        let big = largest(b.quantity);
        for (x, y) in a.values.iter().zip(&b.values) {
            assert!((x - y).abs() <= 1e-3 * big + 1e-300, "{}@{} {:?}: {x} vs {y}", a.quantity, a.at, a.order);
        }
        checked += 1;
    }
    assert!(checked > 1000, "{checked} series");
}

#[test]
fn low_orders_agree_with_the_equivalent_torsional_chain() {
    // Far below the crank's own modes the frame moves as its chain: the tangential pin forces times the
    // radius are the cylinder torques (an identity of the slider crank), so the driveline's response to
    // the 2nd order must agree with the chain's within 0.5 % (the frame's distributed mass and bending
    // coupling are what differs).
    let s = example();
    let o = options(&[1200.0, 1600.0]);
    let frame = s.forced(&o).unwrap();
    let mut chain_options = o.clone();
    chain_options.torsional_only = true;
    let chain = s.forced(&chain_options).unwrap();
    for (q, at) in [("angle", "dyno"), ("angle", "flywheel"), ("twist", "rubber_coupling")] {
        let a = frame.find(q, at, OrderKey::Order(2.0)).unwrap();
        let b = chain.find(q, at, OrderKey::Order(2.0)).unwrap();
        for (x, y) in a.values.iter().zip(&b.values) {
            assert!((x / y - 1.0).abs() < 5e-3, "{q}@{at}: 3D {x} vs chain {y}");
        }
    }
    assert!(frame.find("axial", "pulley", OrderKey::Synthesis).is_some());
    assert!(chain.find("axial", "pulley", OrderKey::Synthesis).is_none());
}

/// A flat I4 crank between two inertias, driven by a torque at the rear only (no engine), or by an engine.
fn flat(engine: bool) -> Study {
    let engine_table = if engine {
        r#"
[engine]
strokes = 4
bore = "105 mm"
stroke = "88 mm"
connecting_rod = "150 mm"
firing_order = [1, 3, 4, 2]
reciprocating_mass = "1.0 kg"
rotating_mass = "1.0 kg"
compression_ratio = 17
imep = "12 bar"
"#
    } else {
        r#"
[[excitation]]
at = "rear"
order = 2
amplitude = "200 N m"
"#
    };
    let text = format!(
        r#"
[[inertia]]
name = "front"
inertia = 0.02
[[inertia]]
name = "rear"
inertia = 0.5
[[inertia]]
name = "load"
inertia = 1.0
[[shaft]]
between = ["rear", "load"]
stiffness = 5000
[crankshaft]
material = "steel"
journal_diameter = "60 mm"
journal_length = "24 mm"
pin_diameter = "50 mm"
pin_length = "26 mm"
web_thickness = "20 mm"
web_width = "90 mm"
throw_radius = "44 mm"
throw_angles = ["0 deg", "180 deg", "180 deg", "0 deg"]
front = "front"
rear = "rear"
loss_factor = 0.02
thrust_damping = "1e4 N s/m"
[damping]
modal_ratio = 0.01
{engine_table}
"#
    );
    Study::from_toml(&text, "flat.toml").unwrap()
}

#[test]
fn a_torque_alone_moves_a_flat_crank_axially_not_at_all_the_pin_forces_do() {
    // Symmetry (notes 1.5): every throw of a planar crank under a torque sees a pure torque, which cannot
    // change its length; the radial part of the pin forces bends the webs and moves the crank axially.
    let o = options(&[1500.0, 3000.0]);
    let torque = flat(false).forced(&o).unwrap();
    let twist = torque.find("twist", "crank:throw2a", OrderKey::Order(2.0)).unwrap().values[0];
    assert!(twist > 0.0);
    for s in torque.series.iter().filter(|s| s.quantity == "axial") {
        for v in &s.values {
            // Rounding only: below 1e-9 of the pins' tangential motion (twist x R).
            assert!(*v < 1e-9 * twist * 0.044, "{}@{}: {v} m", s.quantity, s.at);
        }
    }
    let pins = flat(true).forced(&o).unwrap();
    let axial = pins.find("axial", "rear", OrderKey::Synthesis).unwrap();
    assert!(axial.values.iter().all(|&v| v > 1e-7), "{:?}", axial.values);
}

#[test]
fn tangential_pin_force_times_radius_is_the_cylinder_torque() {
    // The slider-crank identity the 3D excitation rests on, at every degree of a cycle, firing, at two
    // speeds: F_t r = T (gas + inertia) to 1e-10 of the largest torque.
    let s = example();
    let e = s.model().engine.as_ref().unwrap();
    let r = e.crank_radius();
    let opts = holzer::excitation::ExcitationOptions::default();
    for rpm in [1100.0, 2400.0] {
        let w = rpm * std::f64::consts::PI / 30.0;
        let torques: Vec<f64> =
            (0..720).map(|d| e.cylinder_torque(0, (d as f64).to_radians(), w, &opts).unwrap().total()).collect();
        let big = torques.iter().fold(0.0_f64, |m, t| m.max(t.abs()));
        for (d, t) in torques.iter().enumerate() {
            let f = e.pin_force_local(0, (d as f64).to_radians(), w, &opts).unwrap();
            assert!((f[1] * r - t).abs() <= 1e-10 * big, "{d} deg: {} vs {t}", f[1] * r);
        }
    }
}

#[test]
fn mean_bearing_loads_balance_the_mean_pin_force_and_the_centrifugal_forces() {
    // One throw between two mains: the bearings together carry the mean pin force and the centrifugal
    // forces of the throw's masses and the rod's rotating mass (1e-9), half each (the throw sits midway,
    // so the split is the lever rule).
    let text = r#"
[[inertia]]
name = "front"
inertia = 0.01
[[inertia]]
name = "rear"
inertia = 0.3
[crankshaft]
material = "steel"
journal_diameter = "60 mm"
journal_length = "24 mm"
pin_diameter = "50 mm"
pin_length = "26 mm"
web_thickness = "20 mm"
web_width = "90 mm"
throw_angles = ["0 deg"]
counterweights = [{ web = 1, mass = "0.5 kg", radius = "40 mm", angle = "180 deg" }, { web = 2, mass = "0.5 kg", radius = "40 mm", angle = "180 deg" }]
front = "front"
rear = "rear"
[engine]
strokes = 4
bore = "85 mm"
stroke = "88 mm"
connecting_rod = "150 mm"
firing_order = [1]
reciprocating_mass = "0.8 kg"
rotating_mass = "0.6 kg"
compression_ratio = 17
imep = "12 bar"
"#;
    let s = Study::from_toml(text, "one.toml").unwrap();
    let w = 3000.0 * std::f64::consts::PI / 30.0;
    let loads = crank::mean_bearing_loads(s.system(), Default::default(), w).unwrap();
    assert_eq!(loads.len(), 2);
    let e = s.model().engine.as_ref().unwrap();
    let opts = holzer::excitation::ExcitationOptions::default();
    let steps = 4096;
    let mut pin = [0.0; 2];
    for i in 0..steps {
        let f = e.pin_force_local(0, 4.0 * std::f64::consts::PI * i as f64 / steps as f64, w, &opts).unwrap();
        pin[0] += f[0] / steps as f64; // radial (throw 1 points along +y)
        pin[1] += f[1] / steps as f64; // tangential (+z at throw 1)
    }
    // Centrifugal force of the crank's own masses: w^2 sum of m y (the frame's consistent mass times the
    // positions), and the rod's rotating mass at the radius.
    let c = s.model().crankshaft.as_ref().unwrap();
    let cf = c.frame();
    let m = cf.frame.mass_matrix();
    let nodes = cf.frame.positions.len();
    let unbalance: f64 =
        (0..nodes).map(|i| (0..nodes).map(|j| m[(6 * i + 1, 6 * j + 1)] * cf.frame.positions[j][1]).sum::<f64>()).sum();
    let want_y = pin[0] + w * w * (unbalance + 0.6 * 0.044);
    let want_z = pin[1];
    let (sy, sz) = (loads[0][0] + loads[1][0], loads[0][1] + loads[1][1]);
    let scale = want_y.abs().max(want_z.abs());
    assert!((sy - want_y).abs() < 1e-9 * scale && (sz - want_z).abs() < 1e-9 * scale, "{sy} {sz} vs {want_y} {want_z}");
    // The lever rule: the throw is midway between the two mains, whose supports are equal.
    assert!((loads[0][0] - loads[1][0]).abs() < 1e-6 * scale, "{loads:?}");
}

#[test]
fn block_frame_bearing_loads_match_the_rigid_lever_rule_of_a_single_throw() {
    // Two mains carry a single throw statically determinately: with the crank's own mass negligible each
    // carries half the throw's force at every instant, which `bearings::loads` computes in the block frame
    // directly by the slider crank. The frame works in the rotating crank frame and turns its harmonics
    // into the block frame (orders q +- 1): per order and for the peaks both must agree. Tolerance 1 % of
    // the largest order: what differs is the rotating mass' tangential inertia in the speed fluctuation
    // (with a 0.8 kg m^2 flywheel it lowers force_y by 5 %; here by 0.05 %) and the frame's vibration.
    // A large flywheel (80 kg m^2): the speed hardly fluctuates, as the rigid split assumes.
    let s = common::single_throw(10.0, 80.0, None);
    let rpm = 600.0;
    let r = s.forced(&options(&[rpm])).unwrap();
    let engine = s.model().engine.as_ref().unwrap();
    let omega = rpm * holzer::units::RPM_TO_RAD_S;
    let steps = 4096;
    let loads = holzer::bearings::loads::cycle_loads(engine, omega, steps, Default::default());
    for (b, name) in ["mb1", "mb2"].iter().enumerate() {
        for part in 0..2 {
            let q = if part == 0 { "force_x" } else { "force_y" };
            let signal: Vec<f64> = loads.journals[b].iter().map(|f| f[part]).collect();
            // Orders per revolution of a 720-degree cycle: harmonic k is order k / 2.
            let amp = |k: usize| {
                let (mut re, mut im) = (0.0, 0.0);
                for (i, v) in signal.iter().enumerate() {
                    let a = 2.0 * std::f64::consts::PI * (k * i) as f64 / steps as f64;
                    re += v * a.cos();
                    im -= v * a.sin();
                }
                2.0 * (re * re + im * im).sqrt() / steps as f64
            };
            let largest = (1..=24).map(amp).fold(0.0, f64::max);
            for k in 1..=24 {
                let got = r.find(q, name, OrderKey::Order(k as f64 / 2.0)).unwrap().values[0];
                let want = amp(k);
                assert!((got - want).abs() <= 0.01 * largest, "{q}@{name} order {}: {got} vs {want}", k as f64 / 2.0);
            }
            let peak = signal.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            let got = r.find(q, name, OrderKey::Synthesis).unwrap().values[0];
            assert!((got - peak).abs() <= 0.01 * peak, "{q}@{name} peak: {got} vs {peak}");
        }
        let mag = loads.journals[b].iter().fold(0.0_f64, |m, f| m.max(f[0].hypot(f[1])));
        let got = r.find("force", name, OrderKey::Synthesis).unwrap().values[0];
        assert!((got - mag).abs() <= 0.01 * mag, "force@{name} peak: {got} vs {mag}");
    }
}

#[test]
fn frame_split_of_a_single_throw_is_the_lever_rule_and_of_the_example_the_forced_peaks() {
    // `--loads frame`: the crank's static frame carries the loads. A single symmetric throw on two mains
    // (light crank) is statically determinate: the frame split equals the static split at every crank
    // angle within 1e-4 of the largest load (the light crank's own centrifugal force is what differs).
    // On the example (five mains, counterweights) the frame split's largest loads at 1100 rpm equal the
    // 3D forced response's `force@` peaks within 5 % (measured 0.3 .. 2.6 %, and 4.7 % at mb5 next to the
    // flywheel: the forced response adds the frame's vibration, and the flywheel's rocking modes near
    // 250 Hz are within reach of the orders 12 .. 14 at this speed).
    use holzer::bearings::{frame_split::FrameSplit, loads, LoadSplit};
    let s = common::single_throw(10.0, 80.0, None);
    let engine = s.model().engine.as_ref().unwrap();
    let omega = 1800.0 * holzer::units::RPM_TO_RAD_S;
    let split = FrameSplit::new(s.system()).unwrap();
    let frame = split.cycle_loads(engine, omega, 720);
    let rigid = loads::cycle_loads(engine, omega, 720, LoadSplit::Static);
    let largest = rigid.journals.iter().flatten().fold(0.0_f64, |m, f| m.max(f[0].hypot(f[1])));
    for (a, b) in frame.journals.iter().flatten().zip(rigid.journals.iter().flatten()) {
        assert!((a[0] - b[0]).hypot(a[1] - b[1]) < 1e-4 * largest, "{a:?} vs {b:?}");
    }
    let s = example();
    let rpm = 1100.0;
    let r =
        s.bearings(&holzer::bearings::BearingOptions::default().speeds_rpm(&[rpm]).loads(LoadSplit::Frame)).unwrap();
    let f = s.forced(&options(&[rpm])).unwrap();
    for b in &r.bearings {
        let peak = f.find("force", &b.name, OrderKey::Synthesis).unwrap().values[0];
        assert!((b.max_load_n[0] / peak - 1.0).abs() < 0.05, "{}: {} vs {peak}", b.name, b.max_load_n[0]);
    }
}

/// The virtual engine with its rubber damper, `from` replaced by `to` in the model text.
fn damper_engine(from: &str, to: &str) -> Study {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/virtual-engine-i4-damper.toml");
    let text = std::fs::read_to_string(path).unwrap();
    assert!(text.contains(from), "{from}");
    Study::from_toml(&text.replace(from, to), path).unwrap_or_else(|e| panic!("{e}"))
}

/// Every series of `a` against `b`, within `tol` of the largest value of its quantity.
fn same(a: &holzer::forced::ForcedResponse, b: &holzer::forced::ForcedResponse, tol: f64) -> usize {
    assert_eq!(a.series.len(), b.series.len());
    let largest = |q: &str| {
        b.series.iter().filter(|s| s.quantity == q).flat_map(|s| &s.values).fold(0.0_f64, |m, v| m.max(v.abs()))
    };
    for (x, y) in a.series.iter().zip(&b.series) {
        assert_eq!((x.quantity, &x.at, x.order), (y.quantity, &y.at, y.order));
        let big = largest(y.quantity);
        for (u, v) in x.values.iter().zip(&y.values) {
            assert!((u - v).abs() <= tol * big + 1e-300, "{}@{} {:?}: {u} vs {v}", x.quantity, x.at, x.order);
        }
    }
    a.series.len()
}

fn crank_run(s: &Study, o: &ForcedOptions, cut: f64) -> holzer::forced::ForcedResponse {
    let eng = Some((s.model().engine.as_ref().unwrap(), Default::default(), None));
    crank::crank_forced_response_cut(s.system(), &TorqueSources(&[]), eng, o, cut).unwrap_or_else(|e| panic!("{e}"))
}

const TUNED: &str = "type = \"tuned\"\nat = \"pulley\"\nring_inertia = \"0.012 kg m^2\"\nstiffness = \"6.5e4 N m/rad\"\nloss_factor = 0.25";

#[test]
fn a_pendulum_absorber_on_the_3d_crank_is_the_tuned_ring_of_its_speed() {
    // At one speed the pendulum's spring is J_a n^2 Omega^2: the 3D response (direct solve) equals that of
    // a tuned ring of this stiffness, every output (1e-9 of the largest of its quantity); the reduced
    // basis (the ring free in its modes, the correction a rank-one term) stays within its 1e-3.
    let pendulum =
        damper_engine(TUNED, "type = \"pendulum\"\nat = \"pulley\"\nring_inertia = 0.012\norder = 4.0\ndamping = 0.3");
    let omega = 1700.0 * std::f64::consts::PI / 30.0;
    let k = 0.012 * 16.0 * omega * omega;
    let tuned = damper_engine(
        TUNED,
        &format!("type = \"tuned\"\nat = \"pulley\"\nring_inertia = 0.012\nstiffness = {k:?}\ndamping = 0.3"),
    );
    let o = options(&[1700.0]);
    let direct = crank_run(&pendulum, &o, f64::INFINITY);
    assert!(same(&direct, &crank_run(&tuned, &o, f64::INFINITY), 1e-9) > 100);
    same(&crank_run(&pendulum, &o, crank::CUTOFF_FACTOR), &direct, 1e-3);
    // And through the study's forced response (no refusal any more).
    assert!(pendulum.forced(&o).is_ok());
    // A viscous ring has no spring either: the static bearing loads hold it in place (it carries none).
    let viscous = damper_engine(TUNED, "type = \"viscous\"\nat = \"pulley\"\nring_inertia = 0.012\ndamping = 2.0");
    same(&crank_run(&viscous, &o, crank::CUTOFF_FACTOR), &crank_run(&viscous, &o, f64::INFINITY), 1e-3);
}

#[test]
fn a_catalogue_table_on_the_3d_crank_acts_at_each_orders_frequency() {
    // The rubber coupling as a flexible coupling whose C_Tdyn and psi rise and fall over frequency: order 2
    // at 1700 rpm (56.67 Hz) sees the factors interpolated there, the same response as a constant coupling
    // of those values (direct solve, 1e-9).
    let shaft = "[[shaft]]\nname = \"rubber_coupling\"\nbetween = [\"flywheel\", \"flange_engine\"]\nstiffness = \"8.0e3 N m/rad\"\ndynamic_magnifier = 8.0";
    let flexible = |c: f64, psi: f64, table: &str| {
        format!(
            "[[coupling]]\nname = \"rubber_coupling\"\ntype = \"flexible\"\nbetween = [\"flywheel\", \"flange_engine\"]\ndynamic_stiffness = {c:?}\nrelative_damping = {psi:?}\n{table}"
        )
    };
    let psi = 2.0 * std::f64::consts::PI / 8.0;
    let table = "frequencies = [20, 100]\nstiffness_factors = [1.0, 1.5]\ndamping_factors = [1.0, 0.8]";
    let f = 2.0 * 1700.0 / 60.0;
    let (kf, pf) = (1.0 + 0.5 * (f - 20.0) / 80.0, 1.0 - 0.2 * (f - 20.0) / 80.0);
    let with_table = damper_engine(shaft, &flexible(8e3, psi, table));
    let constant = damper_engine(shaft, &flexible(8e3 * kf, psi * pf, ""));
    let mut o = options(&[1700.0]);
    o.orders = Some(vec![2.0]);
    let a = crank_run(&with_table, &o, f64::INFINITY);
    assert!(same(&a, &crank_run(&constant, &o, f64::INFINITY), 1e-9) > 50);
    same(&crank_run(&with_table, &o, crank::CUTOFF_FACTOR), &a, 1e-3);
}

#[test]
fn a_3d_sweep_is_the_same_on_one_and_two_threads() {
    // The speeds of the 3D forced response run in parallel, each alone: every series (torsional, axial,
    // bending, bearing forces and their syntheses) equal bit for bit on one and two threads, with the
    // virtual engine's pin forces.
    let study = example();
    let opts = options(&(0..40).map(|i| 1100.0 + 33.0 * i as f64).collect::<Vec<_>>());
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| study.forced(&opts).unwrap())
    };
    let (one, two) = (run(1), run(2));
    assert_eq!(one.series.len(), two.series.len());
    assert!(one.series.iter().any(|s| s.quantity == "force_y"));
    for (a, b) in one.series.iter().zip(&two.series) {
        assert_eq!((a.quantity, &a.at, a.order), (b.quantity, &b.at, b.order));
        assert!(a.values.iter().zip(&b.values).all(|(x, y)| x.to_bits() == y.to_bits()), "{}@{}", a.quantity, a.at);
    }
}
