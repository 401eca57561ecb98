//! A catalogue coupling's data over rubber temperature and mean (load) torque, P_KV at another ambient
//! temperature, and the checks that come with them (T_KN in the forced response, Delta T_Kmax in the time
//! domain); a damper's rubber and silicone at their operating temperature. Each table is checked against
//! the interpolated values worked by hand or a model with them written as constants (an independent build
//! of the same physics), each check at exactly its limit and just beyond.

use std::f64::consts::PI;

use holzer::forced::{ForcedOptions, ForcedResponse, OrderKey};
use holzer::model::case::OperatingCase;
use holzer::model::flexible::Condition;
use holzer::{Model, Study, System};

fn study(text: &str) -> Study {
    Study::from_toml(text, "test.toml").unwrap_or_else(|e| panic!("{e}"))
}

fn forced(s: &Study, speeds: &[f64]) -> ForcedResponse {
    s.forced(&ForcedOptions::default().speed_list_rpm(speeds)).unwrap_or_else(|e| panic!("{e}"))
}

fn error(text: &str) -> String {
    match Model::from_toml(text, "test.toml") {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

/// Two inertias joined by a flexible coupling (the one damping), driven at the first by orders 1 and 2;
/// `{extra}` goes into the coupling.
fn two_mass(extra: &str) -> String {
    format!(
        r#"
[[inertia]]
name = "engine"
inertia = 10.0
[[inertia]]
name = "load"
inertia = 20.0
[[excitation]]
at = "engine"
order = 1.0
amplitude = "1 kN m"
[[excitation]]
at = "engine"
order = 2.0
amplitude = "0.5 kN m"
phase = 30.0
[[coupling]]
name = "flex"
type = "flexible"
between = ["engine", "load"]
dynamic_stiffness = "262.5 kN m/rad"
relative_damping = 1.13
power_loss_allowed = "620 W"
{extra}
"#
    )
}

fn spring(text: &str) -> (f64, f64) {
    let m = Model::from_toml(text, "t").unwrap_or_else(|e| panic!("{e}"));
    let s = System::new(&m, None).unwrap();
    (s.springs[0].stiffness, s.springs[0].loss_factor)
}

const TEMPERATURES: &str = "temperatures = [30, \"60 degC\", \"373.15 K\"]\nstiffness_temperature_factors = [1.0, 0.8, 0.6]\ndamping_temperature_factors = [1.0, 0.9, 0.7]";

#[test]
fn a_rubber_temperature_takes_the_nominal_values_times_the_table() {
    // 80 degC lies halfway between 60 and 100 degC: factors 0.7 on C_Tdyn and 0.8 on psi.
    for t in ["\"80 degC\"", "80", "\"353.15 K\""] {
        let (k, eta) = spring(&two_mass(&format!("{TEMPERATURES}\ntemperature = {t}")));
        assert!((k - 262.5e3 * 0.7).abs() < 1e-9 * k, "{t}: {k}");
        assert!((eta - 1.13 * 0.8 / (2.0 * PI)).abs() < 1e-14, "{t}: {eta}");
    }
    // At a point exactly, below the first (held) and the nominal values without a temperature.
    let (k, _) = spring(&two_mass(&format!("{TEMPERATURES}\ntemperature = 60")));
    assert_eq!(k, 262.5e3 * 0.8);
    let (k, _) = spring(&two_mass(&format!("{TEMPERATURES}\ntemperature = -20")));
    assert_eq!(k, 262.5e3);
    let (k, _) = spring(&two_mass(TEMPERATURES));
    assert_eq!(k, 262.5e3);
    // An operating case at a temperature uses the same table.
    let m = Model::from_toml(&two_mass(TEMPERATURES), "t").unwrap();
    let case = OperatingCase { temperature: Some(Condition::Temperature(80.0)), ..OperatingCase::as_modelled() };
    let r = case.apply(&m).unwrap().couplings[0].rating.clone().unwrap();
    assert!((r.dynamic_stiffness - 262.5e3 * 0.7).abs() < 1e-9 * 262.5e3);
    assert!((r.relative_damping - 1.13 * 0.8).abs() < 1e-14);
    let plain = Model::from_toml(&two_mass(""), "t").unwrap();
    assert!(case.apply(&plain).unwrap_err().contains("no temperature table"));
    // A temperature without a table, a word that is neither, a table not increasing or too short.
    let e = error(&two_mass("temperature = \"80 degC\""));
    assert!(e.contains("temperature") && e.contains("`temperatures`"), "{e}");
    let e = error(&two_mass("temperature = \"hot\""));
    assert!(e.contains("expected \"nominal\" or \"warm\"") && e.contains("80 degC"), "{e}");
    let e = error(&two_mass(&TEMPERATURES.replace("\"60 degC\"", "\"20 degC\"")));
    assert!(e.contains("temperatures") && e.contains("increase strictly"), "{e}");
    let e = error(&two_mass(&TEMPERATURES.replace("[1.0, 0.9, 0.7]", "[1.0, 0.9]")));
    assert!(e.contains("damping_temperature_factors") && e.contains("one value per temperature"), "{e}");
    let e = error(&two_mass("stiffness_temperature_factors = [1.0]"));
    assert!(e.contains("needs both `temperatures`"), "{e}");
}

const LOAD: &str = "load_torques = [0, \"20 kN m\", \"50 kN m\"]\nstiffness_load_factors = [1.0, 1.3, 1.8]\ndamping_load_factors = [1.0, 0.9, 0.8]\nmean_torque_speeds = [\"500 rpm\", \"1500 rpm\"]\nmean_torques = [\"10 kN m\", \"40 kN m\"]";

#[test]
fn a_load_table_follows_the_mean_torque_of_each_speed() {
    let s = study(&two_mass(LOAD));
    // At 900 rpm the mean torque is 10 + 0.4 x 30 = 22 kN m: factors 1.3 + 2/30 x 0.5 on C_Tdyn and
    // 0.9 - 2/30 x 0.1 on psi, the same response as a constant coupling of those values.
    let (kf, pf) = (1.3 + 0.5 * 2.0 / 30.0, 0.9 - 0.1 * 2.0 / 30.0);
    let constant = two_mass("")
        .replace("dynamic_stiffness = \"262.5 kN m/rad\"", &format!("dynamic_stiffness = {:?}", 262.5e3 * kf))
        .replace("relative_damping = 1.13", &format!("relative_damping = {:?}", 1.13 * pf));
    let (a, b) = (forced(&s, &[900.0]), forced(&study(&constant), &[900.0]));
    for q in [1.0, 2.0] {
        let x = |r: &ForcedResponse| r.find("twist", "flex", OrderKey::Order(q)).unwrap().values[0];
        assert!((x(&a) - x(&b)).abs() <= 1e-12 * x(&b), "order {q}: {} vs {}", x(&a), x(&b));
    }
    let (p, p0) = (&a.checks[0], &b.checks[0]);
    assert_eq!(p.criterion, "power_loss");
    assert!((p.value - p0.value).abs() <= 1e-12 * p0.value, "{} vs {}", p.value, p0.value);
    // The speed-dependent linearisation (Campbell, modes at a speed) sees the same stiffness.
    let c = &s.model().couplings[0];
    assert!(c.speed_dependent());
    assert!((c.linear_stiffness_at(900.0 * PI / 30.0) - 262.5e3 * kf).abs() < 1e-9 * 262.5e3);
    // A load table needs the mean torque.
    let e = error(&two_mass(
        &LOAD
            .replace("mean_torque_speeds = [\"500 rpm\", \"1500 rpm\"]\nmean_torques = [\"10 kN m\", \"40 kN m\"]", ""),
    ));
    assert!(e.contains("load_torques") && e.contains("mean_torques"), "{e}");
    let e = error(&two_mass(&LOAD.replace("[0, \"20 kN m\"", "[\"-5 kN m\", \"20 kN m\"")));
    assert!(e.contains("load_torques"), "{e}");
}

#[test]
fn the_nominal_torque_check_is_the_mean_torque_against_t_kn_over_s_t() {
    let speeds = [300.0, 900.0, 2000.0];
    let run = |t_kn: f64| {
        let r = forced(
            &study(&two_mass(&format!("{LOAD}\nnominal_torque = {t_kn:?}\ntemperature_factor = 1.25"))),
            &speeds,
        );
        r.checks.into_iter().find(|c| c.criterion == "nominal_torque").expect("a nominal_torque check")
    };
    // The mean torque is largest (40 kN m, held) at 2000 rpm: at the limit T_KN = 40 kN m x S_t.
    let c = run(40e3 * 1.25);
    assert_eq!((c.value, c.speed_rpm), (40e3, 2000.0));
    assert!((c.utilisation - 1.0).abs() < 1e-12 && c.pass, "{}", c.utilisation);
    assert!((c.utilisations[1] - 22e3 / 40e3).abs() < 1e-12);
    assert!(!run(40e3 * 1.25 * (1.0 - 1e-6)).pass);
    // Without a mean torque there is nothing to check.
    let r = forced(&study(&two_mass("nominal_torque = \"50 kN m\"")), &speeds);
    assert!(r.checks.iter().all(|c| c.criterion != "nominal_torque"));
}

#[test]
fn p_kv_at_another_ambient_scales_with_the_temperature_rise_left() {
    // P_KV 620 W at 50 degC, rubber limit 90 degC: at 70 degC half the rise is left, 310 W.
    let text = two_mass("power_loss_ambient = \"50 degC\"\nmax_temperature = \"90 degC\"\nambient_temperature = 70");
    let m = Model::from_toml(&text, "t").unwrap_or_else(|e| panic!("{e}"));
    assert!((m.couplings[0].rating.as_ref().unwrap().power_loss_limit().unwrap() - 310.0).abs() < 1e-12);
    let hot = forced(&study(&text), &[900.0]);
    let cold = forced(&study(&two_mass("")), &[900.0]);
    assert!((hot.checks[0].limit - 310.0).abs() < 1e-12 && cold.checks[0].limit == 620.0);
    assert!((hot.checks[0].utilisation - 2.0 * cold.checks[0].utilisation).abs() < 1e-12);
    // The temperatures must be given together and in order.
    let e = error(&two_mass("ambient_temperature = 70"));
    assert!(e.contains("ambient_temperature") && e.contains("max_temperature"), "{e}");
    let e = error(&two_mass("power_loss_ambient = 50\nmax_temperature = 60\nambient_temperature = 70"));
    assert!(e.contains("max_temperature") && e.contains("must be above"), "{e}");
}

#[test]
fn a_simulation_checks_the_torque_range_against_delta_t_kmax() {
    let run = |limit: f64| {
        let text = format!(
            "{}\n[simulation]\nduration = \"0.2 s\"\nstep = \"50 us\"\ninitial_speed = \"1500 rpm\"\nrecord = [\"torque@flex\", \"speed@engine\"]\n",
            two_mass(&format!("max_torque_range = {limit:?}"))
        );
        study(&text).simulate(&holzer::transient::SimulateOptions::default()).unwrap_or_else(|e| panic!("{e}"))
    };
    let t = run(1e9);
    let torque = &t.find("torque", "flex").unwrap().values;
    let (lo, hi) = torque.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
    assert_eq!(t.checks.len(), 1, "{:?}", t.checks);
    let c = &t.checks[0];
    assert_eq!((c.criterion, c.value), ("torque_range", hi - lo));
    assert!(c.time_s.is_some() && c.value > 0.0);
    let exact = run(hi - lo);
    assert_eq!((exact.checks[0].utilisation, exact.checks[0].pass), (1.0, true));
    assert!(!run((hi - lo) * (1.0 - 1e-9)).checks[0].pass);
}

/// A hub with a damper of `kind` and `keys`, on a shaft to an engine inertia.
fn with_damper(keys: &str) -> String {
    format!(
        r#"
[[inertia]]
name = "hub"
inertia = 0.5
[[inertia]]
name = "engine"
inertia = 2.0
[[shaft]]
name = "crank"
between = ["hub", "engine"]
stiffness = 4.0e5
[[damper]]
name = "tvd"
at = "hub"
ring_inertia = 0.2
{keys}
"#
    )
}

fn damper(text: &str) -> holzer::model::Damper {
    Model::from_toml(text, "t").unwrap_or_else(|e| panic!("{e}")).dampers[0].clone()
}

const RUBBER: &str = "type = \"tuned\"\nstiffness = 1e5\nloss_factor = 0.2\ntemperatures = [20, 80]\nstiffness_temperature_factors = [1.0, 0.6]\nloss_temperature_factors = [1.0, 1.5]";

#[test]
fn a_rubber_damper_at_its_temperature() {
    // 50 degC, halfway: stiffness x 0.8, loss factor x 1.25; the reference values without a temperature.
    let d = damper(&with_damper(&format!("{RUBBER}\ntemperature = \"50 degC\"")));
    assert!((d.stiffness - 0.8e5).abs() < 1e-9 && (d.loss_factor - 0.25).abs() < 1e-15, "{d:?}");
    assert_eq!(d.temperature, Some(50.0));
    let d = damper(&with_damper(RUBBER));
    assert_eq!((d.stiffness, d.loss_factor, d.temperature), (1e5, 0.2, None));
    // With a table over frequency the temperature scales its values too (separable).
    let freq = "frequencies = [10, 100]\nstiffness_factors = [1.0, 1.4]\nloss_factors = [0.2, 0.3]";
    let d = damper(&with_damper(&format!("{RUBBER}\n{freq}\ntemperature = 50")));
    let (hz, k, eta) = d.rubber_table.unwrap();
    assert_eq!((hz, k), (vec![10.0, 100.0], vec![1.0, 1.4]));
    assert!((eta[0] - 0.25).abs() < 1e-15 && (eta[1] - 0.375).abs() < 1e-15, "{eta:?}");
    let e = error(&with_damper("type = \"tuned\"\nstiffness = 1e5\ntemperature = 50"));
    assert!(e.contains("temperature") && e.contains("stiffness_temperature_factors"), "{e}");
    let e = error(&with_damper(&format!("{RUBBER}\nviscosity_factors = [1.0, 0.5]")));
    assert!(e.contains("viscosity_factors") && e.contains("viscous damper only"), "{e}");
}

const GAP: &str =
    "type = \"viscous\"\ngap_radius = \"120 mm\"\ngap_width = \"40 mm\"\nradial_clearance = \"1 mm\"\nviscosity = 30.0";

#[test]
fn a_silicone_thins_with_temperature_by_its_table_or_its_vtc() {
    use holzer::model::damper::ViscousGap;
    let cold = damper(&with_damper(GAP)).damping;
    let by_hand = ViscousGap { radius: 0.12, width: 0.04, radial_clearance: 1e-3, faces: None, viscosity: 30.0 };
    assert!((cold - by_hand.damping()).abs() < 1e-12 * cold);
    // Factors 1 at 25 degC and 0.25 at 85 degC: at 55 degC the geometric mean, 0.5.
    let table = "temperatures = [25, 85]\nviscosity_factors = [1.0, 0.25]\ntemperature = 55";
    let d = damper(&with_damper(&format!("{GAP}\n{table}")));
    assert!((d.damping - 0.5 * cold).abs() < 1e-12 * cold, "{} vs {}", d.damping, 0.5 * cold);
    assert!((d.gap.unwrap().viscosity - 15.0).abs() < 1e-12);
    // VTC 0.6 from 25 degC: nu(98.9) / nu(37.8) = 0.4, on a damping given directly as well.
    let at = |t: f64| {
        damper(&with_damper(&format!(
            "type = \"viscous\"\ndamping = 10.0\nviscosity_temperature_coefficient = 0.6\ntemperature = {t:?}"
        )))
        .damping
    };
    assert!((at(98.9) / at(37.8) - 0.4).abs() < 1e-12);
    assert!((at(25.0) - 10.0).abs() < 1e-12 && at(80.0) < 10.0);
    let shifted = damper(&with_damper(
        "type = \"viscous\"\ndamping = 10.0\nviscosity_temperature_coefficient = 0.6\nreference_temperature = 40\ntemperature = 40",
    ));
    assert_eq!(shifted.damping, 10.0);
    // Bad: a VTC of 1 or more, both laws, a temperature with neither, a pendulum with a temperature.
    let e = error(&with_damper(&format!("{GAP}\nviscosity_temperature_coefficient = 1.2\ntemperature = 60")));
    assert!(e.contains("viscosity_temperature_coefficient") && e.contains("between 0 and 1"), "{e}");
    let e = error(&with_damper(&format!("{GAP}\n{table}\nviscosity_temperature_coefficient = 0.6")));
    assert!(e.contains("not both"), "{e}");
    let e = error(&with_damper(&format!("{GAP}\ntemperature = 60")));
    assert!(e.contains("temperature") && e.contains("viscosity_temperature_coefficient"), "{e}");
    let e = error(&with_damper("type = \"pendulum\"\norder = 2.0\ntemperature = 60"));
    assert!(e.contains("temperature") && e.contains("pendulum"), "{e}");
}
