//! Damper laws over frequency. A viscous damper with the silicone's elasticity (a Maxwell element: spring in series with the dashpot)
//! against the closed form of a ring on a prescribed housing motion (Andre & Spurk 1982: at w lambda = 1
//! the best damping is sqrt(2) I w and dissipates 1.207 I w^2 |theta|^2 w / 2 against 0.5 for a Newtonian
//! fluid at c = I w), and its limit of a stiff silicone, the plain viscous ring.

use holzer::forced::{ForcedOptions, OrderKey};
use holzer::Study;

const W: f64 = 100.0; // rad/s: order 1 at 954.93 rpm
const RING: f64 = 1.0; // kg m^2

/// A housing of 1e7 kg m^2 (its motion prescribed by the torque to 1e-7) with the damper on it; `maxwell`
/// the extra damper keys. Returns Im(H) / (I w^2) = 2 P / (w |theta_h|^2 I w^2) from the damper's power.
fn dissipation(c: f64, maxwell: &str) -> f64 {
    let text = format!(
        r#"
[[inertia]]
name = "housing"
inertia = 1.0e7
[[damper]]
name = "d"
type = "viscous"
at = "housing"
ring_inertia = {RING}
damping = {c}
{maxwell}
[[excitation]]
at = "housing"
order = 1.0
amplitude = 1.0e7
"#
    );
    let s = Study::from_toml(&text, "t").unwrap_or_else(|e| panic!("{e}"));
    let r = s.forced(&ForcedOptions::default().speed_list_rpm(&[W * 30.0 / std::f64::consts::PI])).unwrap();
    let theta = r.find("angle", "housing", OrderKey::Order(1.0)).unwrap().values[0];
    let p = r.find("damper_power", "d", OrderKey::Order(1.0)).unwrap().values[0];
    2.0 * p / (W * theta * theta * RING * W * W)
}

/// The largest of f over [a, b] by golden sections: (argmax, max).
fn golden(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> (f64, f64) {
    let g = (5f64.sqrt() - 1.0) / 2.0;
    while b - a > 1e-7 {
        let (x1, x2) = (b - g * (b - a), a + g * (b - a));
        if f(x1) > f(x2) {
            b = x2;
        } else {
            a = x1;
        }
    }
    let x = 0.5 * (a + b);
    (x, f(x))
}

#[test]
fn the_silicones_elasticity_doubles_what_the_ring_can_dissipate() {
    // Newtonian: best c = I w, dissipation 0.5.
    let (c, d) = golden(|x| dissipation(x * RING * W, ""), 0.3, 3.0);
    assert!((c - 1.0).abs() < 1e-3 && (d - 0.5).abs() < 1e-5, "{c} {d}");
    // Maxwell with w lambda = 1 (k = w c): best c = sqrt(2) I w, dissipation (1 + sqrt 2) / 2 = 1.2071.
    let (c, d) = golden(|x| dissipation(x * RING * W, &format!("maxwell_stiffness = {}", x * RING * W * W)), 0.3, 3.0);
    assert!((c - 2f64.sqrt()).abs() < 1e-3 && (d - 1.2071068).abs() < 1e-5, "{c} {d}");
    // w lambda = 0.3: 1.044 and 0.6720 (../shared/notes/cranktrain.md section 4.3).
    let (c, d) =
        golden(|x| dissipation(x * RING * W, &format!("maxwell_stiffness = {}", x * RING * W * W / 0.3)), 0.3, 3.0);
    assert!((c - 1.044).abs() < 1e-3 && (d - 0.67202).abs() < 1e-4, "{c} {d}");
}

#[test]
fn a_stiff_silicone_is_the_plain_viscous_ring() {
    for c in [10.0, 100.0, 300.0] {
        let plain = dissipation(c, "");
        let stiff = dissipation(c, "maxwell_stiffness = 1e13");
        assert!((stiff - plain).abs() < 1e-7 * plain, "{c}: {stiff} vs {plain}");
    }
    // From the gap: k = (c / mu) G.
    let text = "[[inertia]]\nname = \"h\"\ninertia = 1.0\n[[damper]]\nname = \"d\"\ntype = \"viscous\"\nat = \"h\"\nring_inertia = 0.1\ngap_radius = 0.1\ngap_width = 0.03\nradial_clearance = 0.001\nviscosity = 50.0\nshear_modulus = \"20 kPa\"\n";
    let m = holzer::Model::from_toml(text, "t").unwrap_or_else(|e| panic!("{e}"));
    let d = &m.dampers[0];
    assert!((d.maxwell_stiffness.unwrap() - d.damping / 50.0 * 2e4).abs() < 1e-9 * d.damping);
    let bad = text.replace("shear_modulus = \"20 kPa\"\n", "shear_modulus = \"20 kPa\"\nmaxwell_stiffness = 5.0\n");
    assert!(holzer::Model::from_toml(&bad, "t").unwrap_err().to_string().contains("not both"));
}

/// One inertia on a spring with a tuned rubber damper; `rubber` its stiffness/loss keys.
fn tuned(rubber: &str) -> Study {
    let text = format!(
        "[[inertia]]\nname = \"hub\"\ninertia = 1.0\n[[shaft]]\nname = \"s\"\nbetween = [\"ground\", \"hub\"]\nstiffness = 1e4\n\
         [[damper]]\nname = \"tvd\"\ntype = \"tuned\"\nat = \"hub\"\nring_inertia = 0.1\n{rubber}\n\
         [[excitation]]\nat = \"hub\"\norder = 1.0\namplitude = 1.0\n"
    );
    Study::from_toml(&text, "t").unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn a_rubber_table_acts_at_each_frequency_as_the_constant_damper_of_its_values() {
    let table = "stiffness = 900.0\nloss_factor = 0.2\nfrequencies = [\"10 Hz\", \"15 Hz\", \"25 Hz\"]\nstiffness_factors = [0.8, 1.0, 1.3]\nloss_factors = [0.3, 0.25, 0.15]";
    let s = tuned(table);
    let at = |s: &Study, hz: f64| {
        let rpm = hz * 60.0;
        let r = s.forced(&ForcedOptions::default().speed_list_rpm(&[rpm])).unwrap();
        r.find("angle", "hub", OrderKey::Order(1.0)).unwrap().values[0]
    };
    // At a point (15 Hz), between points (20 Hz: halfway), beyond the ends (5 and 40 Hz: held).
    for (hz, k, eta) in [(15.0, 900.0, 0.25), (20.0, 900.0 * 1.15, 0.2), (5.0, 720.0, 0.3), (40.0, 1170.0, 0.15)] {
        let constant = tuned(&format!("stiffness = {k:?}\nloss_factor = {eta:?}"));
        let (a, b) = (at(&s, hz), at(&constant, hz));
        assert!((a - b).abs() <= 1e-12 * b, "{hz} Hz: {a} vs {b}");
    }
    let bad = |t: &str| {
        match holzer::Model::from_toml(
        &format!("[[inertia]]\nname = \"hub\"\ninertia = 1.0\n[[damper]]\nname = \"tvd\"\ntype = \"tuned\"\nat = \"hub\"\nring_inertia = 0.1\nstiffness = 900.0\n{t}\n"),
        "t",
    ) {
        Ok(_) => panic!("accepted {t}"),
        Err(e) => e.to_string(),
    }
    };
    assert!(bad("frequencies = [20.0, 10.0]\nstiffness_factors = [1.0, 1.0]").contains("increase strictly"));
    assert!(bad("frequencies = [10.0, 20.0]\nstiffness_factors = [1.0]").contains("one value per frequency"));
    assert!(bad("loss_factors = [0.1]").contains("needs `frequencies`"));
}
