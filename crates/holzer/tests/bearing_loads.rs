//! Main-bearing loads beyond the cylinders (issue 11, layer 1): overhung loads by the lever rule, the
//! continuous beam and the crank's frame, and counterweights, each against equilibrium or a closed form.

use holzer::bearings::{self, beam, loads, BearingOptions, LoadSplit};
use holzer::Model;
use holzer::Study;

fn example(name: &str, extra: &str) -> (String, String) {
    let path = format!("{}/../../examples/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap();
    (format!("{text}\n{extra}"), path)
}

fn model(name: &str, extra: &str) -> Model {
    let (text, path) = example(name, extra);
    Model::from_toml(&text, &path).unwrap_or_else(|e| panic!("{e}"))
}

/// The three-moment equation for two equal spans L on rigid supports with a unit load on a cantilever q L
/// beyond the first: M_A = -q L, M_C = 0, M_A + 4 M_B + M_C = 0, so R_C = M_B / L = q / 4, and force and
/// moment balance give R_B = -3q/2, R_A = 1 + 5q/4. Longer beams: the shares sum to 1 and their moment about
/// the front main is -q (1e-12, round-off of the elimination).
#[test]
fn overhang_shares_of_the_continuous_beam() {
    for q in [0.3, 1.0, 2.5] {
        let s = beam::overhang_shares(2, q);
        let expected = [1.0 + 1.25 * q, -1.5 * q, 0.25 * q];
        for (a, b) in s.iter().zip(expected) {
            assert!((a - b).abs() < 1e-12, "q {q}: {s:?} vs {expected:?}");
        }
        for spans in [1, 3, 4, 6] {
            let s = beam::overhang_shares(spans, q);
            let sum: f64 = s.iter().sum();
            let moment: f64 = s.iter().enumerate().map(|(j, r)| r * j as f64).sum();
            assert!((sum - 1.0).abs() < 1e-12 && (moment + q).abs() < 1e-12, "{spans} spans, q {q}: {s:?}");
        }
    }
    // One span is determinate: the lever rule.
    assert_eq!(beam::overhang_shares(1, 0.5), vec![1.5, -0.5]);
}

const BELT: &str = r#"
[[overhung_load]]
name = "belt"
end = "front"
overhang = "120 mm"
span = "100 mm"
force_x = "1.5 kN"
force_y = "-2.5 kN"

[[overhung_load]]
name = "flywheel"
end = "rear"
overhang = "60 mm"
span = "100 mm"
mass = "30 kg"
"#;

/// An overhung load adds the same constant to every crank angle's loads; what it adds must balance it:
/// the mains' extra loads sum to the forces and their moment about main 1 is that of the forces (mains
/// 100 mm apart), for the static lever rule and the beam (1e-9 of the force). The lever rule puts it on
/// the end main and its neighbour only.
#[test]
fn overhung_loads_balance_in_the_static_and_beam_splits() {
    let plain = model("inline-four.toml", "");
    let loaded = model("inline-four.toml", BELT);
    let weight = 30.0 * holzer::model::crank_loads::GRAVITY;
    let forces = [([1500.0, -2500.0], -0.12), ([-weight, 0.0], 0.4 + 0.06)];
    let extras = loads::Extras::of(&loaded);
    let engine = plain.engine.as_ref().unwrap();
    let omega = 1900.0 * holzer::units::RPM_TO_RAD_S;
    for split in [LoadSplit::Static, LoadSplit::Beam] {
        let a = loads::cycle_loads(engine, omega, 72, split);
        let b = loads::cycle_loads_with(engine, &extras, omega, 72, split);
        for k in [0, 17, 50] {
            let extra: Vec<[f64; 2]> = (0..5)
                .map(|j| [b.journals[j][k][0] - a.journals[j][k][0], b.journals[j][k][1] - a.journals[j][k][1]])
                .collect();
            for c in 0..2 {
                let sum: f64 = extra.iter().map(|f| f[c]).sum();
                let moment: f64 = extra.iter().enumerate().map(|(j, f)| f[c] * 0.1 * j as f64).sum();
                let (f_sum, m_sum) = forces.iter().fold((0.0, 0.0), |(s, m), (f, x)| (s + f[c], m + f[c] * x));
                assert!((sum - f_sum).abs() < 1e-9 * 2500.0, "{split:?} component {c}: {sum} vs {f_sum}");
                assert!((moment - m_sum).abs() < 1e-9 * 2500.0, "{split:?} component {c}: {moment} vs {m_sum}");
            }
            if split == LoadSplit::Static {
                assert!(extra[2][0].abs() < 1e-9 && extra[2][1].abs() < 1e-9, "{extra:?}");
            }
        }
    }
    let r = bearings::main_bearings(&loaded, &BearingOptions::default().speeds_rpm(&[1900.0])).unwrap();
    assert!(r.notes[0].contains("2 overhung load(s)"), "{:?}", r.notes);
}

/// The crank's own frame (`--loads frame`) with an overhung load: the force at the end journal and its
/// moment. Whatever the crank's stiffness, the extra support forces balance the loads: they sum to the
/// forces and their moment about journal 1 is that of the forces, with the journals where the frame has
/// them (the loads turned into the crank frame and back: 1e-6 of the force, the static solve's accuracy).
#[test]
fn overhung_loads_balance_on_the_crank_frame() {
    let front = "[[overhung_load]]\nend = \"front\"\noverhang = \"90 mm\"\nforce_x = \"2 kN\"\nforce_y = \"1 kN\"\n";
    let (text, path) = example("virtual-engine-i4.toml", "");
    let plain = Study::from_toml(&text, &path).unwrap();
    let (text, path) = example("virtual-engine-i4.toml", front);
    let loaded = Study::from_toml(&text, &path).unwrap();
    let opts = BearingOptions::default().speeds_rpm(&[2200.0]).loads(LoadSplit::Frame).cycles(true);
    let (a, b) = (plain.bearings(&opts).unwrap(), loaded.bearings(&opts).unwrap());
    let crank = loaded.model().crankshaft.as_ref().unwrap();
    // Journal centres: lj/2 from the nose, then journal + two webs + pin per throw.
    let mut x = vec![crank.journal_length / 2.0];
    for t in &crank.throws {
        x.push(x[x.len() - 1] + crank.journal_length + 2.0 * t.web_thickness + t.pin_length);
    }
    let f = [2000.0, 1000.0];
    let ca =
        |r: &bearings::BearingReport, j: usize| r.bearings.iter().find(|b| b.journal == j + 1).unwrap().cycle.clone();
    for k in [0, 100, 333] {
        let mut sum = [0.0; 2];
        let mut moment = [0.0; 2];
        for j in 0..x.len() {
            let (p, q) = (ca(&a, j).unwrap().remove(0), ca(&b, j).unwrap().remove(0));
            let d = [q.load_x_n[k] - p.load_x_n[k], q.load_y_n[k] - p.load_y_n[k]];
            for c in 0..2 {
                sum[c] += d[c];
                moment[c] += d[c] * (x[j] - x[0]);
            }
        }
        for c in 0..2 {
            assert!((sum[c] - f[c]).abs() < 1e-6 * 2000.0, "angle {k}: {sum:?}");
            assert!((moment[c] + 0.09 * f[c]).abs() < 1e-6 * 2000.0, "angle {k}: {moment:?}");
        }
    }
}

/// A counterweight whose m r equals the throw's rotating mass times the crank radius, opposite the pin,
/// balances that mass exactly: the loads equal those of the engine without a rotating mass (1e-9 of the
/// largest load). And a `[crankshaft]`'s counterweights (on webs, in the crank frame) reach the rigid
/// crank's split at their throws: the sum over the mains of what they add is the sum of their centrifugal
/// forces m r omega^2, placed by the crank frame turned by the crank angle (1e-9).
#[test]
fn counterweights_balance_the_rotating_mass_and_follow_the_crank_frame() {
    let mr = 1.6 * 0.06; // the example's rotating mass (1.6 kg) at half its 120 mm stroke
    let cws: String = (1..=4)
        .map(|t| {
            format!("[[counterweight]]\nthrow = {t}\nmass = \"1.6 kg\"\nradius = \"60 mm\"\nangle = \"180 deg\"\n")
        })
        .collect();
    let (text, path) = example("inline-four.toml", &cws);
    assert!(text.contains("stroke = \"120 mm\"") && text.contains("rotating_mass = \"1.6 kg\""));
    let balanced = Model::from_toml(&text, &path).unwrap();
    assert!((balanced.counterweights[0].mass_radius - mr).abs() < 1e-15);
    let no_mass = Model::from_toml(
        &text.replace("rotating_mass = \"1.6 kg\"", "rotating_mass = \"0 kg\"").replace(&cws, ""),
        &path,
    )
    .unwrap();
    let omega = 2400.0 * holzer::units::RPM_TO_RAD_S;
    let a = loads::cycle_loads_with(
        balanced.engine.as_ref().unwrap(),
        &loads::Extras::of(&balanced),
        omega,
        144,
        LoadSplit::Static,
    );
    let b = loads::cycle_loads(no_mass.engine.as_ref().unwrap(), omega, 144, LoadSplit::Static);
    let largest = b.journals.iter().flatten().fold(0.0_f64, |m, f| m.max(f[0].hypot(f[1])));
    for (p, q) in a.journals.iter().flatten().zip(b.journals.iter().flatten()) {
        assert!((p[0] - q[0]).hypot(p[1] - q[1]) < 1e-9 * largest, "{p:?} vs {q:?}");
    }

    let crank_model = model("virtual-engine-i4.toml", "");
    let crank = crank_model.crankshaft.as_ref().unwrap();
    assert_eq!(crank_model.counterweights.len(), crank.counterweights.len());
    let engine = crank_model.engine.as_ref().unwrap();
    let with = loads::cycle_loads_with(engine, &loads::Extras::of(&crank_model), omega, 144, LoadSplit::Static);
    let without = loads::cycle_loads(engine, omega, 144, LoadSplit::Static);
    for k in [0, 31, 100] {
        let phi = with.crank_angle[k];
        let mut expected = [0.0; 2];
        for w in &crank.counterweights {
            // Crank frame (y, z) at the counterweight's angle, turned by the crank angle into the block.
            let f = w.mass * w.radius * omega * omega;
            expected[0] += f * (w.angle + phi - crank.throws[0].angle).cos();
            expected[1] += f * (w.angle + phi - crank.throws[0].angle).sin();
        }
        let mut sum = [0.0; 2];
        for j in 0..with.journals.len() {
            sum[0] += with.journals[j][k][0] - without.journals[j][k][0];
            sum[1] += with.journals[j][k][1] - without.journals[j][k][1];
        }
        assert!((sum[0] - expected[0]).hypot(sum[1] - expected[1]) < 1e-9 * largest, "{sum:?} vs {expected:?}");
    }
}

/// The load relative to the journal: the rotating mass' centrifugal force turns with the crank, so in the
/// journal's frame it is fixed: main 1 carries half of throw 1's m r omega^2 along +x (throw 1's crank)
/// at every crank angle (the difference of the engine with and without its rotating mass, 1e-9).
#[test]
fn the_rotating_mass_stands_still_on_the_journal() {
    let (text, path) = example("inline-four.toml", "");
    let with = Model::from_toml(&text, &path).unwrap();
    let without =
        Model::from_toml(&text.replace("rotating_mass = \"1.6 kg\"", "rotating_mass = \"0 kg\""), &path).unwrap();
    let rpm = 1800.0;
    let opts = BearingOptions::default().speeds_rpm(&[rpm]).cycles(true);
    let (a, b) = (bearings::main_bearings(&with, &opts).unwrap(), bearings::main_bearings(&without, &opts).unwrap());
    let (ca, cb) = (&a.bearings[0].cycle.as_ref().unwrap()[0], &b.bearings[0].cycle.as_ref().unwrap()[0]);
    let omega = rpm * holzer::units::RPM_TO_RAD_S;
    let half = 0.5 * 1.6 * 0.06 * omega * omega;
    for k in 0..ca.crank_angle_deg.len() {
        let dx = ca.journal_load_x_n[k] - cb.journal_load_x_n[k];
        let dy = ca.journal_load_y_n[k] - cb.journal_load_y_n[k];
        assert!((dx - half).abs() < 1e-9 * half && dy.abs() < 1e-9 * half, "{} deg: {dx}, {dy}", ca.crank_angle_deg[k]);
        let (bx, by) = (ca.load_x_n[k], ca.load_y_n[k]);
        let (jx, jy) = (ca.journal_load_x_n[k], ca.journal_load_y_n[k]);
        assert!((bx.hypot(by) - jx.hypot(jy)).abs() < 1e-9 * bx.hypot(by).max(1.0));
    }
}

/// A bearing's journal by its node of the flexible crank: `"crank:journal3"` is journal 3; a node that is
/// not a main journal (a pin, another inertia) is refused naming the journals, and a node name without a
/// `[crankshaft]` asks for the number.
#[test]
fn a_journal_named_by_its_crank_node() {
    let bearing = |journal: &str| {
        format!(
            "[[main_bearing]]\nname = \"x\"\njournal = {journal}\ndiameter = \"85 mm\"\nlength = \"28 mm\"\n\
             clearance = \"40 um\"\nviscosity = \"10 mPa s\"\n"
        )
    };
    let (text, path) = example("virtual-engine-i4.toml", "");
    let mb3 = "name = \"mb3\"\njournal = 3";
    assert!(text.contains(mb3));
    let by_node = Model::from_toml(&text.replace(mb3, "name = \"mb3\"\njournal = \"crank:journal3\""), &path).unwrap();
    let by_index = Model::from_toml(&text, &path).unwrap();
    assert_eq!(
        by_node.main_bearings,
        by_index
            .main_bearings
            .iter()
            .map(|b| holzer::model::bearing::MainBearing {
                span: by_node.main_bearings[b.journal].span.clone(),
                ..b.clone()
            })
            .collect::<Vec<_>>()
    );
    // One bearing per journal.
    let e = Model::from_toml(&format!("{text}\n{}", bearing("\"crank:journal3\"")), &path).unwrap_err().to_string();
    assert!(e.contains("already has main bearing 'mb3'"), "{e}");
    for (node, want) in [("\"crank:pin2\"", "not a main journal"), ("\"flywheel\"", "crank:journal1 .. crank:journal5")]
    {
        let e = Model::from_toml(&format!("{text}\n{}", bearing(node)), &path).unwrap_err().to_string();
        assert!(e.contains("journal") && e.contains(want), "{e}");
    }
    let (text, path) = example("inline-four.toml", "");
    let e = Model::from_toml(&format!("{text}\n{}", bearing("\"crank:journal3\"")), &path).unwrap_err().to_string();
    assert!(e.contains("needs a [crankshaft]"), "{e}");
}

/// The crank mechanism's inertia alone does no work over a cycle at constant speed (its torque is the
/// derivative of the reciprocating mass' kinetic energy with the crank angle): the mean of each cylinder's
/// inertia torque over 720 deg is zero (1e-9 of its peak; the trapezoidal mean of a periodic function is
/// exact to rounding). And the static split balances moments as well as forces: with the mains at 0, 1, ..
/// and each throw at mid-span, sum R_j j = sum F_t (t + 1/2) (1e-9).
#[test]
fn inertia_does_no_work_and_the_lever_rule_balances_moments() {
    let m = model("inline-four.toml", "");
    let e = m.engine.as_ref().unwrap();
    let omega = 2400.0 * holzer::units::RPM_TO_RAD_S;
    let n = 1440;
    for j in 0..e.cylinder_count() {
        let t: Vec<f64> = (0..n)
            .map(|k| {
                let phi = 4.0 * std::f64::consts::PI * k as f64 / n as f64;
                e.cylinder_torque(j, phi, omega, &Default::default()).unwrap().inertia
            })
            .collect();
        let peak = t.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
        let mean = t.iter().sum::<f64>() / n as f64;
        assert!(peak > 0.0 && mean.abs() < 1e-9 * peak, "cylinder {j}: mean {mean} of peak {peak}");
    }
    let cycle = loads::cycle_loads(e, omega, 144, LoadSplit::Static);
    for (i, &phi) in cycle.crank_angle.iter().enumerate() {
        let throws = loads::throw_forces(e, phi, omega);
        for c in 0..2 {
            let mains: f64 = cycle.journals.iter().enumerate().map(|(j, f)| f[i][c] * j as f64).sum();
            let applied: f64 = throws.iter().enumerate().map(|(t, f)| f[c] * (t as f64 + 0.5)).sum();
            assert!((mains - applied).abs() <= 1e-9 * (1.0 + applied.abs()), "{mains} vs {applied}");
        }
    }
}
