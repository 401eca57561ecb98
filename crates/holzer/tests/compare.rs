//! Measured modes against the model (`modal::compare`): pairing by MAC and by frequency order, the
//! errors, and the measured file's errors.

use holzer::modal::compare::{compare_modes, read_measured_modes};
use holzer::modal::ModalOptions;
use holzer::Study;

fn cold_test() -> Study {
    Study::from_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/cold-test.toml")).unwrap()
}

#[test]
fn the_models_own_shapes_pair_back_to_their_modes_whatever_the_order_scale_and_sign() {
    // The model's elastic modes written as a measurement (shapes at every node, scaled by -3, rows in a
    // shuffled order): each pairs with its own mode, frequency error 0 and MAC 1 to rounding (1e-9).
    let s = cold_test();
    let modes = s.modes(&ModalOptions::default()).unwrap();
    let elastic: Vec<_> = modes.modes.iter().filter(|m| !m.rigid_body).take(6).collect();
    let mut text = String::from("mode,frequency_hz");
    for n in &modes.nodes {
        text.push_str(&format!(",shape@{n}"));
    }
    text.push('\n');
    for (row, k) in [3usize, 0, 5, 1, 4, 2].into_iter().enumerate() {
        let m = elastic[k];
        text.push_str(&format!("{},{}", row + 1, m.frequency_hz));
        for v in &m.shape {
            text.push_str(&format!(",{}", -3.0 * v));
        }
        text.push('\n');
    }
    let measured = read_measured_modes(&text).unwrap();
    let c = compare_modes(&modes, &measured).unwrap();
    for (p, k) in c.modes.iter().zip([3usize, 0, 5, 1, 4, 2]) {
        assert_eq!(p.model_mode, elastic[k].number);
        assert!(p.error_percent.abs() < 1e-9, "{p:?}");
        assert!((p.mac.unwrap() - 1.0).abs() < 1e-9, "{p:?}");
    }
    let mac = c.mac.unwrap();
    assert_eq!((mac.len(), mac[0].len()), (6, modes.modes.iter().filter(|m| !m.rigid_body).count()));
}

#[test]
fn without_shapes_the_modes_pair_in_frequency_order_with_the_relative_error() {
    // Frequencies 5 % above the model's, no shapes: paired in frequency order, error -100 * 0.05 / 1.05 %.
    let s = cold_test();
    let modes = s.modes(&ModalOptions::default()).unwrap();
    let elastic: Vec<_> = modes.modes.iter().filter(|m| !m.rigid_body).take(3).collect();
    let text = format!(
        "mode,frequency_hz,damping_ratio\n2,{}\n1,{},0.02\n3,{},\n",
        elastic[1].frequency_hz * 1.05,
        elastic[0].frequency_hz * 1.05,
        elastic[2].frequency_hz * 1.05
    );
    let c = compare_modes(&modes, &read_measured_modes(&text).unwrap()).unwrap();
    let want = -100.0 * 0.05 / 1.05;
    for (p, k) in c.modes.iter().zip([1usize, 0, 2]) {
        assert_eq!(p.model_mode, elastic[k].number);
        assert!((p.error_percent - want).abs() < 1e-9, "{p:?}");
        assert!(p.mac.is_none());
    }
}

#[test]
fn bad_measured_files_are_refused_with_line_and_column() {
    let s = cold_test();
    let modes = s.modes(&ModalOptions::default()).unwrap();
    let e = read_measured_modes("mode,freq\n1,10\n").unwrap_err();
    assert!(e.contains("frequency_hz"), "{e}");
    let e = read_measured_modes("mode,frequency_hz\n1,10\n2,ten\n").unwrap_err();
    assert!(e.contains("line 3") && e.contains("frequency_hz") && e.contains("ten"), "{e}");
    let e = read_measured_modes("mode,frequency_hz\n1,-4\n").unwrap_err();
    assert!(e.contains("positive"), "{e}");
    let e = read_measured_modes("mode,frequency_hz,damping_ratio\n1,4,1.5\n").unwrap_err();
    assert!(e.contains("damping_ratio"), "{e}");
    let m = read_measured_modes("mode,frequency_hz,shape@nowhere\n1,40,1\n").unwrap();
    let e = compare_modes(&modes, &m).unwrap_err();
    assert!(e.contains("nowhere"), "{e}");
    assert!(read_measured_modes("mode,frequency_hz\n").unwrap_err().contains("no measured modes"));
}

/// Two unit inertias on ground springs, k1 swept past k2 = 1e4, joined by a weak spring of 10 N m/rad:
/// their frequencies veer within about 2 x 10 N m/rad of k1 = k2, far less than the sweep's step.
fn veering(k1: f64) -> holzer::modal::Modes {
    let text = format!(
        r#"
        [[inertia]]
        name = "a"
        inertia = 1.0
        [[inertia]]
        name = "b"
        inertia = 1.0
        [[shaft]]
        name = "ka"
        between = ["ground", "a"]
        stiffness = {k1}
        [[shaft]]
        name = "kb"
        between = ["ground", "b"]
        stiffness = 1e4
        [[shaft]]
        name = "kc"
        between = ["a", "b"]
        stiffness = 10.0
    "#
    );
    Study::from_toml(&text, "veering").unwrap().modes(&ModalOptions::default()).unwrap()
}

#[test]
fn tracking_by_mac_keeps_the_modes_identity_through_a_near_crossing() {
    // Sorted by frequency, the lowest mode is "a swinging" below k1 = k2 and "b swinging" above; the
    // tracked line that starts as "a swinging" ends as the upper mode, still "a swinging" (MAC), and
    // its frequency follows sqrt(k1) (the local frequency of a) to 0.1 %.
    let steps: Vec<_> = (0..9).map(|i| veering(0.8e4 + 130.0 + 500.0 * i as f64)).collect();
    let lines = holzer::modal::label::track(&steps);
    assert_eq!(lines.len(), 2);
    let a_line = &lines[0];
    for (i, (s, at)) in steps.iter().zip(a_line).enumerate() {
        let m = &s.modes[at.unwrap()];
        assert!(m.shape[0].abs() > 5.0 * m.shape[1].abs(), "step {i}: {:?}", m.shape);
        let local = (0.8e4 + 130.0 + 500.0 * i as f64).sqrt() / (2.0 * std::f64::consts::PI);
        assert!((m.frequency_hz / local - 1.0).abs() < 1e-3, "step {i}");
    }
    // Frequency order swaps: the lowest mode at the last step is "b swinging", and the a-line is not it.
    let last = steps.last().unwrap();
    assert!(last.modes[0].shape[1].abs() > 5.0 * last.modes[0].shape[0].abs());
    assert_eq!(a_line[8], Some(1));
    assert_eq!(a_line[0], Some(0));
    // The labels say which inertia swings.
    assert!(last.modes[1].label.contains("largest motion at a"), "{}", last.modes[1].label);
}

#[test]
fn labels_name_the_nodes_the_strain_and_the_motion() {
    // The cold test's first elastic mode: the motor swings against the rest, one vibration node, in the
    // spring between meter_b (+0.07) and coupling_a (-0.02); most strain in the clutch.
    let s = cold_test();
    let modes = s.modes(&ModalOptions::default()).unwrap();
    let m = &modes.modes[1];
    assert_eq!(m.nodes_in, vec!["meter_adapter_2".to_string()]);
    assert_eq!(m.label, "1 node (in meter_adapter_2); strain mostly in clutch (32 %); largest motion at motor");
    assert_eq!(modes.modes[0].label, "rigid body");
    for (k, m) in modes.modes.iter().enumerate().skip(1) {
        // A chain's k-th elastic mode has k vibration nodes (Sturm: the sign changes of its shape).
        assert!(m.label.starts_with(&format!("{k} node")), "{k}: {}", m.label);
    }
}

#[test]
fn the_models_own_order_response_compares_with_zero_error() {
    // The forced response of the in-line four written as a measurement (torque in the rubber coupling,
    // the pulley-flywheel twist, the pulley's speed = q w x its angle), orders 2 and 4 over 1000..4000 rpm:
    // model and measured agree to rounding (1e-12 relative), and the peaks are where the model has them.
    let s = Study::from_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/inline-four.toml")).unwrap();
    let options = holzer::forced::ForcedOptions::default()
        .speeds_rpm(1000.0, 4000.0, 50.0)
        .orders(&[2.0, 4.0])
        .twist("pulley", "flywheel");
    let r = s.forced(&options).unwrap();
    let mut text = String::from("signal,speed_rpm,order,amplitude,phase_deg\n");
    for q in [2.0, 4.0] {
        let key = holzer::forced::OrderKey::Order(q);
        for (k, n) in r.speeds_rpm.iter().enumerate() {
            let torque = r.find("torque", "rubber_coupling", key).unwrap().values[k];
            let twist = r.find("twist", "pulley-flywheel", key).unwrap().values[k];
            let speed = r.find("angle", "pulley", key).unwrap().values[k] * q * n * std::f64::consts::PI / 30.0;
            text.push_str(&format!("torque@rubber_coupling,{n},{q},{torque},0\n"));
            text.push_str(&format!("twist@pulley-flywheel,{n},{q},{twist},0\n"));
            text.push_str(&format!("speed@pulley,{n},{q},{speed},0\n"));
        }
    }
    let measured = holzer::forced::compare::read_measured_orders(&text, None).unwrap();
    let (c, notes) = s.compare_orders(&measured, false).unwrap();
    assert!(notes.is_empty(), "{notes:?}");
    assert_eq!(c.len(), 6);
    for o in &c {
        assert_eq!(o.speeds_rpm.len(), 61);
        assert!(o.rms_difference <= 1e-12 * o.measured_peak, "{}: {}", o.signal, o.rms_difference);
        assert!(o.peak_error_percent.abs() < 1e-10);
        assert_eq!(o.measured_peak_speed_rpm, o.model_peak_speed_rpm);
    }
    assert_eq!(c.iter().find(|o| o.signal == "speed@pulley").unwrap().unit, "rad/s");
    // 10 % more measured amplitude everywhere: the model is 9.09 % low at the peak and in RMS.
    let high: Vec<_> = measured
        .iter()
        .map(|p| holzer::forced::compare::MeasuredPoint { amplitude: 1.1 * p.amplitude, ..p.clone() })
        .collect();
    let (c, _) = s.compare_orders(&high, false).unwrap();
    for o in &c {
        assert!((o.peak_error_percent + 100.0 / 11.0).abs() < 1e-9, "{}", o.peak_error_percent);
        assert!((o.rms_difference_percent - 100.0 / 11.0).abs() < 1e-9);
    }
}

#[test]
fn bad_order_files_are_refused_with_the_reason() {
    use holzer::forced::compare::read_measured_orders;
    assert!(read_measured_orders("speed_rpm,amplitude\n1000,1\n", None).unwrap_err().contains("expected columns"));
    assert!(read_measured_orders("speed_rpm,order,amplitude\n1000,2,1\n", None).unwrap_err().contains("--quantity"));
    let e = read_measured_orders("signal,speed_rpm,order,amplitude\ntwist@a-b,1000,2,x\n", None).unwrap_err();
    assert!(e.contains("line 2, column 'amplitude'"), "{e}");
    let e = read_measured_orders("signal,speed_rpm,order,amplitude\ntwist@a-b,-5,2,1\n", None).unwrap_err();
    assert!(e.contains("line 2"), "{e}");
    let e = read_measured_orders("signal,speed_rpm,order,amplitude\ntwist,1000,2,1\n", None).unwrap_err();
    assert!(e.contains("QUANTITY@PLACE"), "{e}");
    // A place the model does not have is a note, not a silent zero.
    let s = Study::from_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/inline-four.toml")).unwrap();
    let m = read_measured_orders("signal,speed_rpm,order,amplitude\ntorque@nope,1000,2,1\n", None).unwrap();
    let (c, notes) = s.compare_orders(&m, false).unwrap();
    assert!(c.is_empty() && notes[0].contains("torque@nope"), "{notes:?}");
}
