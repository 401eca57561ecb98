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
