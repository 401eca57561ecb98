//! `holzer tune` against the closed-form optima of a single-inertia system: Den Hartog's tuned absorber
//! (tuning 1/(1+mu), equal peaks) and the untuned viscous (Lanchester/Houdaille) damper's optimum
//! c = mu / sqrt(2 (1+mu)(2+mu)) in units of 2 J w_n, each to 1 %.

use holzer::forced::ForcedOptions;
use holzer::tune::{tune, Objective, TuneOptions, TuneParameter};
use holzer::Study;

/// J = 1 kg m^2 on k = 1e4 N m/rad (w_n = 100 rad/s), driven by 1 N m of order 1; a damper on it.
fn primary(damper: &str) -> Study {
    let text = format!(
        r#"
[[inertia]]
name = "mass"
inertia = 1.0
[[shaft]]
name = "spring"
between = ["ground", "mass"]
stiffness = 1.0e4
[[excitation]]
at = "mass"
order = 1.0
amplitude = 1.0
[[damper]]
name = "tvd"
at = "mass"
{damper}
"#
    );
    Study::from_toml(&text, "test").unwrap_or_else(|e| panic!("{e}"))
}

/// Speeds covering lo..hi times the natural frequency, in steps of 1/4000 of it.
fn speeds(lo: f64, hi: f64) -> ForcedOptions {
    let n = 100.0 * 30.0 / std::f64::consts::PI;
    let k = ((hi - lo) * 4000.0) as usize;
    ForcedOptions::default().speed_list_rpm(&(0..=k).map(|i| n * (lo + i as f64 / 4000.0)).collect::<Vec<_>>())
}

/// The local maxima of a curve.
fn maxima(v: &[f64]) -> Vec<f64> {
    (1..v.len() - 1).filter(|&i| v[i] > v[i - 1] && v[i] >= v[i + 1]).map(|i| v[i]).collect()
}

#[test]
fn a_tuned_absorber_gets_den_hartogs_tuning_and_equal_peaks() {
    let mu = 0.1;
    let s = primary("type = \"tuned\"\nring_inertia = 0.1\nstiffness = 700.0\ndamping = 1.0");
    let mut o = TuneOptions::new("tvd", Objective::parse("torque:spring").unwrap(), speeds(0.7, 1.3));
    o.keep = vec![TuneParameter::RingInertia];
    let r = tune(&s, &o).unwrap_or_else(|e| panic!("{e}"));
    let (j, k, c) = (r.parameters.ring_inertia, r.parameters.stiffness.unwrap(), r.parameters.damping);
    assert_eq!(j, 0.1);
    assert!((r.mode_hz - 100.0 / (2.0 * std::f64::consts::PI)).abs() < 1e-9 && (r.mass_ratio - mu).abs() < 1e-12);
    let f = (k / j).sqrt() / 100.0;
    assert!((f - 1.0 / (1.0 + mu)).abs() < 0.01 / (1.0 + mu), "tuning {f}");
    let z = c / (2.0 * j * 100.0);
    let z_dh = (3.0 * mu / (8.0 * (1.0 + mu).powi(3))).sqrt();
    assert!((z - z_dh).abs() < 0.01 * z_dh, "damping ratio {z} vs {z_dh}");
    // Equal peaks, each about sqrt(1 + 2/mu) times the static torque (1 N m): 4.59 numerically.
    let peaks = maxima(&r.after_values);
    assert_eq!(peaks.len(), 2, "{peaks:?}");
    assert!((peaks[0] - peaks[1]).abs() < 0.01 * peaks[0], "{peaks:?}");
    assert!((r.after.peak - (1.0 + 2.0 / mu).sqrt()).abs() < 0.01 * r.after.peak, "{}", r.after.peak);
    assert!(r.after.peak < r.before.peak);
}

#[test]
fn a_viscous_damper_gets_the_untuned_optimum() {
    for mu in [0.25f64, 1.0] {
        let s = primary(&format!("type = \"viscous\"\nring_inertia = {mu}\ndamping = 3.0"));
        let mut o = TuneOptions::new("tvd", Objective::parse("torque:spring").unwrap(), speeds(0.3, 1.3));
        o.keep = vec![TuneParameter::RingInertia];
        let r = tune(&s, &o).unwrap_or_else(|e| panic!("{e}"));
        assert!(r.parameters.stiffness.is_none());
        // In units of 2 J_primary w_n.
        let c = r.parameters.damping / (2.0 * 1.0 * 100.0);
        let want = mu / (2.0 * (1.0 + mu) * (2.0 + mu)).sqrt();
        assert!((c - want).abs() < 0.01 * want, "mu {mu}: {c} vs {want}");
        // The start was Den Hartog's value itself; the peak is (2 + mu) / mu at the fixed point.
        assert!((r.den_hartog.damping / 200.0 - want).abs() < 1e-9 * want);
        assert!((r.after.peak - (2.0 + mu) / mu).abs() < 0.01 * r.after.peak, "{}", r.after.peak);
    }
}

#[test]
fn a_ring_at_the_bound_of_its_range_is_noted() {
    // A heavier ring always helps a viscous damper: free, it ends at the upper bound, and says so; the peak
    // lies inside the range (no note about the range's end).
    let s = primary("type = \"viscous\"\nring_inertia = 0.25\ndamping = 3.0");
    let mut o = TuneOptions::new("tvd", Objective::parse("torque:spring").unwrap(), speeds(0.3, 1.3));
    o.ring_range = (0.5, 1.5);
    let r = tune(&s, &o).unwrap_or_else(|e| panic!("{e}"));
    assert!((r.parameters.ring_inertia / 0.25 - 1.5).abs() < 0.01, "{}", r.parameters.ring_inertia);
    assert_eq!(r.notes.len(), 1, "{:?}", r.notes);
    assert!(r.notes[0].contains("upper bound of --ring-range 0.5:1.5"), "{:?}", r.notes);
    o.keep = vec![TuneParameter::RingInertia];
    assert!(tune(&s, &o).unwrap().notes.is_empty());
}

#[test]
fn bad_requests_are_refused() {
    let s = primary("type = \"viscous\"\nring_inertia = 0.25\ndamping = 3.0");
    let err = |o: TuneOptions| tune(&s, &o).map(|_| ()).unwrap_err().to_string();
    let o = TuneOptions::new("nope", Objective::parse("torque:spring").unwrap(), speeds(0.9, 1.1));
    assert!(err(o).contains("no damper 'nope'; the model has tvd"));
    let o = TuneOptions::new("tvd", Objective::parse("torque:axle").unwrap(), speeds(0.9, 1.1));
    assert!(err(o).contains("no torque at axle"));
    let mut o = TuneOptions::new("tvd", Objective::parse("torque:spring").unwrap(), speeds(0.9, 1.1));
    o.ring_range = (2.0, 3.0);
    assert!(err(o).contains("ring range"));
    assert!(Objective::parse("twist:a").is_err() && Objective::parse("power:x").is_err());
    assert!(TuneParameter::parse("mass").is_err());
}
