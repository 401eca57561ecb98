//! `[[excitation]] kind = "motor"`: an inverter-fed induction motor's torque ripple at 6k times the supply
//! frequency (and twice the slip frequency), as orders of the rotor, against the closed forms.

use holzer::campbell::CampbellOptions;
use holzer::forced::{ForcedOptions, OrderKey};
use holzer::Study;

const J1: f64 = 0.3;
const J2: f64 = 0.1;
const K: f64 = 2.0e5;

fn test_cell(extra: &str) -> Study {
    let text = format!(
        r#"
        [[inertia]]
        name = "motor"
        inertia = {J1}
        [[inertia]]
        name = "load"
        inertia = {J2}
        [[shaft]]
        name = "shaft"
        between = ["motor", "load"]
        stiffness = {K}
        [[excitation]]
        name = "drive"
        kind = "motor"
        at = "motor"
        pole_pairs = 2
        slip = 0.02
        harmonics = [6, 12]
        harmonic_amplitudes = ["5 N m", "2 N m"]
        {extra}
    "#
    );
    Study::from_toml(&text, "test-cell").unwrap()
}

#[test]
fn the_ripple_orders_are_the_supply_harmonics_per_rotor_revolution() {
    // f_s = p n / (60 (1 - s)): the 6 f_s and 12 f_s pulsations are the orders 6 p / (1 - s) and
    // 12 p / (1 - s) of the rotor; 2 s f_s is 2 s p / (1 - s). Exact (1e-12).
    let s = test_cell("slip_amplitude = \"1 N m\"");
    let orders: Vec<(String, f64, f64)> =
        s.model().excitations.iter().map(|e| (e.name.clone(), e.order, e.amplitude)).collect();
    let per_rev = 2.0 / 0.98;
    assert_eq!(orders.len(), 3);
    for ((name, q, a), (want_name, want_q, want_a)) in orders.iter().zip([
        ("drive:6f", 6.0 * per_rev, 5.0),
        ("drive:12f", 12.0 * per_rev, 2.0),
        ("drive:2sf", 0.04 * per_rev, 1.0),
    ]) {
        assert_eq!(name, want_name);
        assert!((q / want_q - 1.0).abs() < 1e-12 && *a == want_a, "{name}: {q} {a}");
    }
}

#[test]
fn the_forced_twist_is_the_two_mass_closed_form_and_the_crossing_is_where_6_fs_meets_the_mode() {
    // Free-free two-mass under T cos(q W t) at the motor: the twist x = theta_motor - theta_load obeys
    // x'' + k (1/J1 + 1/J2) x = T / J1, so |x| = (T / J1) / |w0^2 - (q W)^2| (undamped; 1e-9). The
    // Campbell diagram's 6f line crosses the mode where 6 f_s = f0: n = 60 f0 (1 - s) / (6 p) (1e-9).
    let s = test_cell("");
    let w0 = (K * (1.0 / J1 + 1.0 / J2)).sqrt();
    let speeds = [300.0, 900.0, 1500.0, 2100.0];
    let r = s.forced(&ForcedOptions::default().speed_list_rpm(&speeds)).unwrap();
    for (h, t) in [(6.0, 5.0), (12.0, 2.0)] {
        let q = *r.orders.iter().find(|&&q| (q / (h * 2.0 / 0.98) - 1.0).abs() < 1e-12).expect("the order");
        let twist = r.find("twist", "shaft", OrderKey::Order(q)).unwrap_or_else(|| panic!("order {q}: {:?}", r.orders));
        for (k, n) in speeds.iter().enumerate() {
            let w = q * n * std::f64::consts::PI / 30.0;
            let want = (t / J1) / (w0 * w0 - w * w).abs();
            assert!((twist.values[k] / want - 1.0).abs() < 1e-9, "order {q} at {n} rpm: {} vs {want}", twist.values[k]);
        }
    }
    let c = s.campbell(&CampbellOptions::default().speed_rpm(0.0, 6000.0)).unwrap();
    let f0 = w0 / (2.0 * std::f64::consts::PI);
    let six = c.critical_speeds.iter().find(|k| (k.order / (12.0 / 0.98) - 1.0).abs() < 1e-12).unwrap();
    assert!((six.speed_rpm / (60.0 * f0 * 0.98 / 12.0) - 1.0).abs() < 1e-9);
    assert!(c.order_sources.iter().any(|o| o.source == "excitation 'drive:6f'"), "{:?}", c.order_sources);
}

#[test]
fn bad_motor_excitations_name_the_field() {
    let bad = |extra: &str, kind_keys: &str| {
        let text = format!(
            r#"
            [[inertia]]
            name = "motor"
            inertia = 0.3
            [[excitation]]
            kind = "motor"
            at = "motor"
            {kind_keys}
            {extra}
        "#
        );
        holzer::Model::from_toml(&text, "bad").unwrap_err().to_string()
    };
    let ok = "pole_pairs = 2\nharmonic_amplitudes = [1.0, 1.0]";
    assert!(bad("", "pole_pairs = 2").contains("harmonic_amplitudes"));
    assert!(bad("", "pole_pairs = 2.5\nharmonic_amplitudes = [1.0, 1.0]").contains("whole number"));
    assert!(bad("harmonics = [6]", ok).contains("one amplitude per harmonic"));
    assert!(bad("order = 3", ok).contains("not a key of a motor excitation"));
    assert!(bad("slip_amplitude = 1.0", ok).contains("needs a slip > 0"));
    assert!(bad("slip = 0.7", ok).contains("below 0.5"));
}

#[test]
fn a_phase_is_in_degrees_unless_its_text_names_the_unit() {
    // Both kinds of `[[excitation]]`: a bare number is degrees (the documented contract), "30 deg" and
    // "0.5 rad" carry their unit, a length is refused naming the field.
    let phase_of = |kind: &str, phase: &str| -> Result<Vec<f64>, String> {
        let text = format!(
            r#"
            [[inertia]]
            name = "motor"
            inertia = 0.3
            [[excitation]]
            at = "motor"
            {kind}
            phase = {phase}
        "#
        );
        holzer::Model::from_toml(&text, "phase")
            .map(|m| m.excitations.iter().map(|e| e.phase).collect())
            .map_err(|e| e.to_string())
    };
    for kind in ["order = 2.0\namplitude = 1.0", "kind = \"motor\"\npole_pairs = 2\nharmonic_amplitudes = [1.0, 1.0]"] {
        let degrees = phase_of(kind, "30.0").unwrap();
        assert!(!degrees.is_empty());
        assert!(degrees.iter().all(|&p| (p - 30f64.to_radians()).abs() < 1e-15), "{degrees:?}");
        assert_eq!(phase_of(kind, "\"30 deg\"").unwrap(), degrees);
        let rad = phase_of(kind, "\"0.5 rad\"").unwrap();
        assert!(rad.iter().all(|&p| p == 0.5), "{rad:?}");
        let e = phase_of(kind, "\"30 m\"").unwrap_err();
        assert!(e.contains("phase"), "{e}");
    }
}
