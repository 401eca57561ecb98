//! The crankshaft from geometry: its frame, its equivalent torsional chain and the throw-stiffness
//! formulas; symmetry of torsion and axial motion.

use holzer::frame::{static_solve, Frame};
use holzer::model::crankshaft::{chain, Crankshaft};
use holzer::Model;

/// The notes' hypothetical throw (cranktrain.md section 1.3): R 44, D_j 60, D_p 50, l_j 24, l_p 26,
/// h 20, w 90 mm, G 81.4 GPa; here as a flat I4 between a small front and rear inertia.
fn notes_model(extra: &str) -> String {
    format!(
        r#"
[[inertia]]
name = "front"
inertia = 0.01
[[inertia]]
name = "rear"
inertia = 0.5
[crankshaft]
youngs_modulus = "211.6 GPa"
shear_modulus = "81.4 GPa"
density = 7850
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
{extra}
"#
    )
}

fn crank(extra: &str) -> Crankshaft {
    Model::from_toml(&notes_model(extra), "notes.toml").unwrap().crankshaft.unwrap()
}

#[test]
fn carter_and_ker_wilson_reproduce_the_notes_numbers() {
    let c = crank("");
    let t = c.throws[0];
    // Notes table: L_e 139.1 mm (Carter) and 162.9 mm (Ker Wilson); k 0.745 and 0.636 MN m/rad.
    assert!((chain::carter_length(&c, &t) * 1e3 - 139.1).abs() < 0.05);
    assert!((chain::ker_wilson_length(&c, &t) * 1e3 - 162.9).abs() < 0.05);
    let eq = c.equivalent_chain().unwrap();
    for th in &eq.throws {
        assert!((th.carter / 1e6 - 0.745).abs() < 0.0005, "{th:?}");
        assert!((th.ker_wilson / 1e6 - 0.636).abs() < 0.0005, "{th:?}");
    }
}

#[test]
fn frame_throw_stiffness_matches_the_notes_independent_frame() {
    // The notes' own 3D Timoshenko frame (numpy, written apart from this code), throw 1 of the same
    // geometry: 0.591 MN m/rad with flexible webs and the far end free, 0.637 with the far journal
    // laterally supported, 0.632 / 0.678 / 0.731 with rigid zones 0.25 / 0.5 / 0.75 (far end free).
    // Free here = bearings of 1 kN/m (nothing), supported = every journal on 1e9 N/m. Tolerance 0.5 % free
    // (the notes print three digits), 1 % supported (the notes hold the far journal only, here every
    // journal sits on a bearing).
    let k = |extra: &str| crank(extra).equivalent_chain().unwrap().throws[1].frame / 1e6;
    let free = "bearing_stiffness = 1e3\n";
    for (extra, want) in [
        (format!("{free}rigid_zone = 0"), 0.591),
        (format!("{free}rigid_zone = 0.25"), 0.632),
        (format!("{free}rigid_zone = 0.5"), 0.678),
        (format!("{free}rigid_zone = 0.75"), 0.731),
    ] {
        let got = k(&extra);
        assert!((got / want - 1.0).abs() < 0.005, "{extra:?}: {got:.4} vs {want}");
    }
    let supported = k("rigid_zone = 0");
    assert!((supported / 0.637 - 1.0).abs() < 0.01, "supported {supported}");
}

/// Static displacements of the notes' I4 frame under loads at the pins: `tangential` and `radial` force
/// (N) on every pin, and a torque pair at the ends.
fn solve(
    c: &Crankshaft,
    tangential: f64,
    radial: f64,
    end_torque: f64,
) -> (holzer::model::crankshaft::CrankFrame, Vec<f64>) {
    let cf = c.frame();
    let mut frame = cf.frame.clone();
    let n = frame.dofs();
    // Hold the rigid rotation at the front (the loads below are balanced by it when not self-equilibrated).
    frame.springs.push(holzer::frame::DofSpring {
        dofs: [Some(Frame::dof(cf.front, 3)), None],
        stiffness: 1e12,
        damping: 0.0,
    });
    let mut f = faer::Mat::<f64>::zeros(n, 1);
    for (k, &p) in cf.pins.iter().enumerate() {
        let a = c.throws[k].angle;
        let (er, et) = ([a.cos(), a.sin()], [-a.sin(), a.cos()]);
        f[(Frame::dof(p, 1), 0)] += radial * er[0] + tangential * et[0];
        f[(Frame::dof(p, 2), 0)] += radial * er[1] + tangential * et[1];
    }
    f[(Frame::dof(cf.rear, 3), 0)] += end_torque;
    f[(Frame::dof(cf.front, 3), 0)] -= end_torque;
    let x = static_solve(&frame.stiffness_matrix(), &f).unwrap();
    (cf, (0..n).map(|i| x[(i, 0)]).collect())
}

#[test]
fn planar_crank_under_end_torque_has_no_axial_motion_but_radial_pin_forces_make_it_breathe() {
    let c = crank("");
    let (cf, x) = solve(&c, 0.0, 0.0, 1000.0);
    let twist = cf.angle(&x, cf.rear) - cf.angle(&x, cf.front);
    assert!(twist > 1e-4, "1 kN m twists the crank: {twist}");
    let axial = |x: &[f64]| (0..cf.frame.positions.len()).map(|i| x[6 * i].abs()).fold(0.0, f64::max);
    // Symmetry (notes 1.5): every throw sees a pure torque, which cannot change its length; rounding
    // only: axial motion below 1e-9 of the pin's tangential motion (twist x R).
    assert!(axial(&x) < 1e-9 * twist * 0.044, "axial {} under pure torque", axial(&x));
    // A radial force on every pin (towards the axis, as gas pressure pushes) bends the webs in the
    // axial-radial plane: the crank's length changes. Notes: about 1 um/kN of throw length change.
    let (cf, x) = solve(&c, 0.0, -10_000.0, 0.0);
    let rear = x[6 * cf.rear].abs();
    assert!(rear > 1e-7 && rear < 1e-4, "10 kN radial per pin moves the rear axially by {rear} m");
}

#[test]
fn lumped_chain_inertia_adds_up_to_the_frames_rigid_rotation_inertia() {
    let c = crank("counterweights = [{ web = 1, mass = 1.0, radius = 0.05, angle = \"180 deg\" }]");
    let eq = c.equivalent_chain().unwrap();
    let cf = c.frame();
    let m = cf.frame.mass_matrix();
    let r = cf.rigid_rotation();
    let n = r.len();
    let total: f64 = (0..n).map(|i| (0..n).map(|j| r[i] * m[(i, j)] * r[j]).sum::<f64>()).sum();
    let lumped: f64 = eq.inertias.iter().sum();
    assert!((lumped - total).abs() < 1e-12 * total, "{lumped} vs {total}");
    // Against the handbook lumping of one throw (notes 1.4: journal, pin at R, two webs as plates from
    // the axis to R) within 25 %: the frame's webs are beams and its journals run web to web.
    let rho = 7850.0;
    let pi = std::f64::consts::PI;
    let (dj, lj, dp, lp, h, w, rr) = (0.06f64, 0.024, 0.05f64, 0.026, 0.02, 0.09, 0.044);
    let throw = rho
        * (pi / 32.0 * dj.powi(4) * lj
            + pi / 4.0 * dp * dp * lp * (rr * rr + dp * dp / 8.0)
            + 2.0 * h * w * rr * (rr * rr / 3.0 + w * w / 12.0));
    let per_throw = (total - 1.0 * 0.05f64.powi(2)) / 4.0;
    assert!((per_throw / throw - 1.0).abs() < 0.25, "{per_throw} vs handbook {throw}");
    // The counterweight adds m r^2.
    let bare = crank("").equivalent_chain().unwrap().inertias.iter().sum::<f64>();
    assert!((lumped - bare - 0.0025).abs() < 1e-12, "{}", lumped - bare);
}

fn study(extra: &str) -> holzer::Study {
    holzer::Study::from_toml(&notes_model(extra), "notes.toml").unwrap()
}

#[test]
fn coupled_torsion_modes_approach_the_equivalent_chain_with_stiff_bearings() {
    use holzer::modal::{coupled::ModeKind, ModalOptions};
    // Stiff bearings and a stiff thrust leave torsion as the only soft motion of the lowest modes, and
    // the chain is the frame's own static condensation, so the first torsion mode must agree closely:
    // within 1 % (what remains is the chain's lumping of the distributed mass, which the frame keeps
    // consistent, and the journals' tilt that the chain cannot have).
    let s = study("bearing_stiffness = 1e12\nthrust_stiffness = 1e12");
    let coupled = s.modes(&ModalOptions::default().modes(40)).unwrap();
    let chain = s.modes(&ModalOptions::default().torsional_only(true)).unwrap();
    let torsion: Vec<f64> = coupled
        .modes
        .iter()
        .filter(|m| !m.rigid_body && m.kind == Some(ModeKind::Torsion))
        .map(|m| m.frequency_hz)
        .collect();
    let chain_f: Vec<f64> = chain.modes.iter().filter(|m| !m.rigid_body).map(|m| m.frequency_hz).collect();
    assert!((torsion[0] / chain_f[0] - 1.0).abs() < 0.01, "3D {} Hz vs chain {} Hz", torsion[0], chain_f[0]);
    for m in &coupled.modes {
        let d = m.direction_energy.unwrap();
        assert!((d.torsion + d.bending + d.axial - 1.0).abs() < 1e-12);
        assert!(m.frequency_hz.is_finite());
    }
    // The rigid rotation is mode 0 and pure torsion.
    assert!(coupled.modes[0].rigid_body && coupled.modes[0].direction_energy.unwrap().torsion > 1.0 - 1e-9);
}

#[test]
fn coupled_modes_find_an_axial_mode_on_the_thrust_bearing() {
    use holzer::modal::{coupled::ModeKind, ModalOptions};
    // With a soft thrust bearing (1e6 N/m) the crank and its ends move axially as one body on it:
    // f = sqrt(k / m) / 2 pi with m the crank's whole mass (the end inertias have no `mass` here).
    let s = study("thrust_stiffness = 1e6");
    let modes = s.modes(&ModalOptions::default().modes(12)).unwrap();
    let axial = modes.modes.iter().find(|m| m.kind == Some(ModeKind::Axial)).expect("an axial mode");
    let c = s.model().crankshaft.as_ref().unwrap();
    let cf = c.frame();
    let m = cf.frame.mass_matrix();
    let mass: f64 = (0..cf.frame.positions.len())
        .map(|i| (0..cf.frame.positions.len()).map(|j| m[(6 * i, 6 * j)]).sum::<f64>())
        .sum();
    let want = (1e6 / mass).sqrt() / (2.0 * std::f64::consts::PI);
    // The crank is stiff axially against 1e6 N/m: the rigid-body value within 0.5 %.
    assert!((axial.frequency_hz / want - 1.0).abs() < 0.005, "{} Hz vs {want} Hz (mass {mass} kg)", axial.frequency_hz);
    assert!(axial.direction_energy.unwrap().axial > 0.99);
}

#[test]
fn campbell_keeps_only_the_kind_asked_for() {
    use holzer::campbell::CampbellOptions;
    use holzer::modal::{coupled::ModeKind, ModalOptions};
    let s = study("thrust_stiffness = 1e6");
    let all = s.campbell(&CampbellOptions::default().modal(ModalOptions::default().modes(20))).unwrap();
    let axial =
        s.campbell(&CampbellOptions::default().modal(ModalOptions::default().modes(20)).kind(ModeKind::Axial)).unwrap();
    assert!(all.modes.iter().any(|m| m.kind == Some(ModeKind::Torsion)));
    assert!(!axial.modes.is_empty() && axial.modes.iter().all(|m| m.kind == Some(ModeKind::Axial)));
    assert!(axial.critical_speeds.iter().all(|c| axial.modes.iter().any(|m| m.number == c.number)));
}

#[test]
fn one_element_per_part_is_converged_for_the_lowest_modes() {
    use holzer::modal::ModalOptions;
    // The default discretisation against four elements per part: modes below 3 kHz within 0.1 %, the
    // lowest 20 (to 6 kHz for this small crank) within 0.5 % (the element is exact statically and the
    // parts are short; the example's first 20 modes, to 1.7 kHz, move by 0.02 %).
    let f = |extra: &str| -> Vec<f64> {
        let s = study(extra);
        s.modes(&ModalOptions::default().modes(21)).unwrap().modes.iter().skip(1).map(|m| m.frequency_hz).collect()
    };
    let (coarse, fine) = (f(""), f("elements_per_part = 4"));
    for (a, b) in coarse.iter().zip(&fine) {
        let tol = if *b < 3000.0 { 1e-3 } else { 5e-3 };
        assert!((a / b - 1.0).abs() < tol, "{a} vs {b}");
    }
}

#[test]
fn craig_bampton_reproduces_the_first_ten_flexible_modes() {
    // Boundary: journals, pins, ends and the driveline (their 6 DOFs each); 12 fixed-interface modes of
    // the rest (the webs and journal halves). The notes' independent check gives <= 0.26 % for an I4 with
    // 12 modes; the issue asks 0.3 %. Reduced eigenvalues lie above the full ones (Rayleigh-Ritz).
    let s = holzer::Study::from_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/virtual-engine-i4.toml"))
        .unwrap();
    let c = holzer::modal::coupled::build(s.system()).unwrap();
    let (k, m) = (c.frame.stiffness_matrix(), c.frame.mass_matrix());
    let (full, _) = holzer::frame::eigen(&k, &m).unwrap();
    let cb = holzer::frame::reduce::craig_bampton(&k, &m, &c.boundary_dofs(), 12).unwrap();
    let (reduced, _) = holzer::frame::eigen(&cb.stiffness, &cb.mass).unwrap();
    assert!(cb.transform.ncols() < k.nrows(), "{} of {}", cb.transform.ncols(), k.nrows());
    for i in 1..=10 {
        let (a, b) = (full[i].sqrt(), reduced[i].sqrt());
        assert!(b >= a * (1.0 - 1e-9) && (b / a - 1.0) < 3e-3, "mode {i}: full {a} reduced {b}");
    }
}

#[test]
fn throw_angles_against_the_firing_order_are_warned_about() {
    // An I3 firing 1-3-2 (every 240 deg): cylinder 2 fires at 480 deg, so its throw must reach the top
    // 120 deg after throw 1 (mod 360), i.e. lie 240 deg ahead of it in the direction of rotation.
    let model = |angles: &str| {
        let text = format!(
            r#"
[[inertia]]
name = "front"
inertia = 0.01
[[inertia]]
name = "rear"
inertia = 0.5
[crankshaft]
material = "steel"
journal_diameter = "60 mm"
journal_length = "24 mm"
pin_diameter = "50 mm"
pin_length = "26 mm"
web_thickness = "20 mm"
web_width = "90 mm"
throw_angles = {angles}
front = "front"
rear = "rear"
[engine]
strokes = 4
bore = "85 mm"
stroke = "88 mm"
connecting_rod = "150 mm"
firing_order = [1, 3, 2]
reciprocating_mass = "0.8 kg"
rotating_mass = "0.8 kg"
compression_ratio = 17
imep = "12 bar"
"#
        );
        Model::from_toml(&text, "i3.toml").unwrap()
    };
    let good = model(r#"["0 deg", "240 deg", "120 deg"]"#);
    assert!(good.warnings.iter().all(|w| w.field != "throw_angles"), "{:?}", good.warnings);
    let bad = model(r#"["0 deg", "120 deg", "240 deg"]"#);
    let w: Vec<_> = bad.warnings.iter().filter(|w| w.field == "throw_angles").collect();
    assert_eq!(w.len(), 2, "{:?}", bad.warnings);
    assert!(w[0].message.contains("direction of rotation"));
}

#[test]
fn a_chain_solver_on_the_coupled_modes_is_refused_not_ignored() {
    use holzer::modal::{Method, ModalOptions};
    let s = study("");
    let err = s.modes(&ModalOptions::default().method(Method::Tridiagonal)).unwrap_err().to_string();
    assert!(err.contains("--torsional"), "{err}");
    assert!(s.modes(&ModalOptions::default().method(Method::Tridiagonal).torsional_only(true)).is_ok());
}
