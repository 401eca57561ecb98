//! The Campbell diagram draws the orders that excite the model, in the reference frame, and names modes by
//! a number that does not depend on the rigid-body modes.

use approx::assert_relative_eq;
use holzer::campbell::CampbellOptions;
use holzer::modal::ModalOptions;
use holzer::Study;

/// `drive` (the reference) on a shaft to `pinion`, which drives `wheel` at half its speed; a four-bladed
/// `propeller` on the wheel's shaft. `ground` adds a spring from `drive` to the ground.
fn geared(ground: bool) -> String {
    let mut t = String::from(
        r#"
        [[inertia]]
        name = "drive"
        inertia = 2.0
        [[inertia]]
        name = "pinion"
        inertia = 0.5
        [[inertia]]
        name = "wheel"
        inertia = 1.0
        [[inertia]]
        name = "propeller"
        inertia = 8.0
        [[shaft]]
        between = ["drive", "pinion"]
        stiffness = 4.0e5
        [[gear]]
        between = ["pinion", "wheel"]
        ratio = 2.0
        [[shaft]]
        between = ["wheel", "propeller"]
        stiffness = 1.0e6
        [[excitation]]
        name = "blades"
        at = "propeller"
        order = 4.0
        amplitude = 100.0
        [analysis]
        speed_range = ["0 rpm", "100000 rpm"]
        "#,
    );
    if ground {
        t += "[[shaft]]\nbetween = [\"ground\", \"drive\"]\nstiffness = 1.0e5\n";
    }
    t
}

#[test]
fn a_source_on_a_geared_node_gives_its_order_in_the_reference_frame() {
    let study = Study::from_toml(&geared(false), "geared").unwrap();
    let c = study.campbell(&CampbellOptions::default()).unwrap();
    // Order 4 per propeller revolution; the propeller turns at half the reference speed.
    assert_eq!(c.orders, vec![2.0]);
    assert_eq!(c.order_sources.len(), 1);
    assert_eq!(c.order_sources[0].source, "excitation 'blades'");
    assert_eq!(c.order_sources[0].major, None);
    let modes = study.modes(&ModalOptions::default()).unwrap();
    let elastic: Vec<_> = modes.modes.iter().filter(|m| !m.rigid_body).collect();
    assert_eq!(c.critical_speeds.len(), elastic.len());
    for (k, m) in c.critical_speeds.iter().zip(elastic) {
        assert_relative_eq!(k.speed_rpm, 60.0 * m.frequency_hz / 2.0, max_relative = 1e-12);
        assert_eq!((k.mode, k.number), (m.index, m.number));
    }
    let json = serde_json::to_string(&c).unwrap();
    assert!(json.contains(r#""order_sources":[{"order":2.0,"source":"excitation 'blades'"}]"#), "{json}");
}

#[test]
fn explicit_orders_win_and_a_model_without_sources_keeps_the_default_orders() {
    let study = Study::from_toml(&geared(false), "geared").unwrap();
    let c = study.campbell(&CampbellOptions::default().orders(&[3.0, 1.0])).unwrap();
    assert_eq!(c.orders, vec![1.0, 3.0]);
    assert!(c.order_sources.iter().all(|o| o.source == "orders" && o.major.is_none()));
    let bare = geared(false).replace("[[excitation]]", "[[unused]]");
    let bare = &bare[..bare.find("[[unused]]").unwrap()];
    let c = Study::from_toml(bare, "bare").unwrap().campbell(&CampbellOptions::default()).unwrap();
    assert_eq!(c.orders, holzer::campbell::default_orders());
}

#[test]
fn number_is_one_for_the_first_elastic_mode_free_or_grounded() {
    for ground in [false, true] {
        let modes = Study::from_toml(&geared(ground), "geared").unwrap().modes(&ModalOptions::default()).unwrap();
        let rigid = usize::from(!ground);
        assert_eq!(modes.modes.iter().filter(|m| m.rigid_body).count(), rigid);
        for m in &modes.modes {
            let want = if m.rigid_body { 0 } else { m.index + 1 - rigid };
            assert_eq!(m.number, want, "ground {ground}, index {}", m.index);
        }
        assert_eq!(modes.modes[rigid].number, 1);
        let json = serde_json::to_string(&modes).unwrap();
        assert!(json.contains(&format!(r#""index":{rigid},"number":1,"#)), "{json}");
    }
}

/// A two-mass line (1/J1 + 1/J2 = 150 /kg m^2) on a progressive coupling, 2e3 N m/rad up to 0.01 rad
/// (20 N m), 8e3 N m/rad beyond, carrying a mean torque that rises linearly to 100 N m at 3000 rpm: the
/// mode is 87.17 Hz below 600 rpm and 174.35 Hz above.
fn stiffening() -> Study {
    Study::from_toml(
        r#"
        [[inertia]]
        name = "engine"
        inertia = 0.01
        [[inertia]]
        name = "load"
        inertia = 0.02
        [[coupling]]
        name = "c"
        type = "progressive"
        between = ["engine", "load"]
        twist = [0.0, 0.01, 0.02]
        torque = [0.0, 20.0, 100.0]
        mean_torque_speeds = ["0 rpm", "3000 rpm"]
        mean_torques = ["0 N m", "100 N m"]
    "#,
        "stiffening",
    )
    .unwrap()
}

#[test]
fn speed_dependent_lines_follow_the_tangent_stiffness_at_the_mean_torque() {
    // Each grid speed's frequency is the closed form sqrt(k_t 150) / 2 pi with k_t the tangent where the
    // mean torque n / 30 N m is carried (1e-9). Order 10 crosses 87.17 Hz at 523.0 rpm and 174.35 Hz at
    // 1046.1 rpm; order 4 crosses 174.35 Hz at 2615.3 rpm: exact (the line is flat between grid speeds
    // and the order line straight, so the interpolation is exact); the rise at 600 rpm through the order
    // 10 line is found within one grid step (10 rpm).
    let s = stiffening();
    let mut o = CampbellOptions::default().orders(&[4.0, 10.0]).speed_rpm(0.0, 3000.0);
    o.speed_dependent = true;
    o.speed_steps = Some(300);
    let c = s.campbell(&o).unwrap();
    let f = |k: f64| (k * 150.0_f64).sqrt() / (2.0 * std::f64::consts::PI);
    let (soft, stiff) = (f(2e3), f(8e3));
    assert_eq!(c.speeds_rpm.len(), 301);
    let line = c.modes[0].frequencies_hz.as_ref().unwrap();
    for (n, fl) in c.speeds_rpm.iter().zip(line) {
        // At 600 rpm the twist sits on the breakpoint (to rounding): either side's tangent.
        if (n - 600.0).abs() < 1e-6 {
            continue;
        }
        let want = if *n < 600.0 { soft } else { stiff };
        assert_relative_eq!(fl.unwrap(), want, max_relative = 1e-9);
    }
    let at = |q: f64| -> Vec<f64> { c.critical_speeds.iter().filter(|k| k.order == q).map(|k| k.speed_rpm).collect() };
    let ten = at(10.0);
    assert_eq!(ten.len(), 3, "{ten:?}");
    assert_relative_eq!(ten[0], 6.0 * soft, max_relative = 1e-9);
    assert!((ten[1] - 600.0).abs() <= 10.0, "{ten:?}");
    assert_relative_eq!(ten[2], 6.0 * stiff, max_relative = 1e-9);
    let four = at(4.0);
    assert_eq!(four.len(), 1, "{four:?}");
    assert_relative_eq!(four[0], 15.0 * stiff, max_relative = 1e-9);
    // Without --speed-dependent the line is the zero-twist tangent, flat.
    let flat = s.campbell(&CampbellOptions::default().orders(&[4.0]).speed_rpm(0.0, 3000.0)).unwrap();
    assert_relative_eq!(flat.modes[0].frequency_hz, soft, max_relative = 1e-9);
    assert!(flat.modes[0].frequencies_hz.is_none() && flat.speeds_rpm.is_empty());
}
