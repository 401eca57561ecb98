//! Flexible catalogue couplings, viscous dampers from their gap, and the checks of the forced response:
//! the power loss against the power the excitation puts in (energy balance) and against a quadrature of
//! the hysteretic element's power, the catalogue's psi as the resonant magnifier, nominal/warm selection,
//! the catalogue file, and every check at exactly its limit (utilisation 1) and just beyond it (fails).

use std::f64::consts::PI;

use faer::c64;
use holzer::forced::checks::Check;
use holzer::forced::kernel::DynamicStiffness;
use holzer::forced::{ForcedOptions, ForcedResponse};
use holzer::model::flexible::{frequency_factor, loss_factor_of, power_loss};
use holzer::{Model, Study, System};

fn study(text: &str) -> Study {
    Study::from_toml(text, "test.toml").unwrap_or_else(|e| panic!("{e}"))
}

fn forced(s: &Study, speeds: &[f64]) -> ForcedResponse {
    s.forced(&ForcedOptions::default().speed_list_rpm(speeds)).unwrap_or_else(|e| panic!("{e}"))
}

fn check<'a>(r: &'a ForcedResponse, element: &str, criterion: &str) -> &'a Check {
    r.checks
        .iter()
        .find(|c| c.element == element && c.criterion == criterion)
        .unwrap_or_else(|| panic!("no check {criterion} of {element}: {:?}", r.checks))
}

fn error(text: &str) -> String {
    match Model::from_toml(text, "test.toml") {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

/// Two inertias joined by a flexible coupling only (the one damping in the system), driven at the first
/// by orders 1 and 2.
const TWO_MASS: &str = r#"
[[inertia]]
name = "engine"
inertia = 10.0
[[inertia]]
name = "load"
inertia = 20.0
[[coupling]]
name = "flex"
type = "flexible"
between = ["engine", "load"]
dynamic_stiffness = "262.5 kN m/rad"
relative_damping = 1.13
power_loss_allowed = "620 W"
vibratory_torque = "15 kN m"
[[excitation]]
at = "engine"
order = 1.0
amplitude = "1 kN m"
[[excitation]]
at = "engine"
order = 2.0
amplitude = "0.5 kN m"
phase = 30.0
"#;

#[test]
fn the_power_loss_is_the_power_the_excitation_puts_in() {
    // The coupling is the only damping, so over a cycle it dissipates what the sources put in:
    // P_in = sum_k 1/2 w_k Im(T_k conj(X_k)) at the loaded node, from an independent complex solve.
    let s = study(TWO_MASS);
    let speeds = [300.0, 900.0, 1377.0, 2000.0, 2750.0];
    let r = forced(&s, &speeds);
    let c = check(&r, "flex", "power_loss");
    let system = s.system();
    let ds = DynamicStiffness::new(system, 0.0).unwrap();
    let engine = system.node_index("engine").unwrap();
    for (i, &rpm) in speeds.iter().enumerate() {
        let mut p_in = 0.0;
        for (q, amp, phase) in [(1.0, 1000.0, 0.0), (2.0, 500.0, 30f64.to_radians())] {
            let w = q * rpm * PI / 30.0;
            let t0 = c64::new(amp * phase.cos(), amp * phase.sin());
            let mut x = vec![c64::new(0.0, 0.0); system.dofs()];
            x[system.nodes[engine].dof] = t0;
            let mut scratch = x.clone();
            ds.solve(w, &mut x, &mut scratch).unwrap();
            p_in += 0.5 * w * (t0 * x[system.nodes[engine].dof].conj()).im;
        }
        let p = c.utilisations[i] * 620.0;
        assert!((p - p_in).abs() <= 1e-10 * p_in, "{rpm} rpm: {p} W vs {p_in} W put in");
    }
    assert!(c.value > 0.0 && c.pass == (c.utilisation <= 1.0));
}

#[test]
fn the_power_loss_formula_is_the_cycle_integral_of_the_hysteretic_element() {
    // T(t) = Re(C (1 + i eta) theta e^{iwt}), mean of T theta' over a period by the midpoint rule (exact
    // for trigonometric polynomials of degree < n).
    for (psi, c, theta, f) in [(1.13, 262.5e3, 0.002, 10.0), (0.79, 183.75e3, 0.05, 3.3), (0.3, 5e4, 1e-4, 250.0)] {
        let eta = loss_factor_of(psi);
        let w = 2.0 * PI * f;
        let n = 64;
        let mean: f64 = (0..n)
            .map(|k| {
                let t = (k as f64 + 0.5) / n as f64 / f;
                let torque = c * theta * (w * t).cos() - c * eta * theta * (w * t).sin();
                let rate = -w * theta * (w * t).sin();
                torque * rate
            })
            .sum::<f64>()
            / n as f64;
        let p = power_loss(psi, c * theta, f, c);
        assert!((p - mean).abs() <= 1e-10 * p, "{p} vs {mean}");
    }
}

#[test]
fn the_catalogue_psi_is_the_resonant_magnifier() {
    // One inertia on a flexible coupling to the ground, driven at w_n = sqrt(C / J): the twist is
    // M T / C with M = 2 pi / psi (a hysteretic element: |C (1 + i eta) - w_n^2 J| = C eta).
    let text = r#"
[[inertia]]
name = "rotor"
inertia = 4.0
[[coupling]]
name = "flex"
type = "flexible"
between = ["ground", "rotor"]
dynamic_stiffness = 1.0e5
relative_damping = 0.9
[[excitation]]
at = "rotor"
order = 1.0
amplitude = 100.0
"#;
    let s = study(text);
    let rpm = (1.0e5f64 / 4.0).sqrt() * 30.0 / PI;
    let r = forced(&s, &[rpm]);
    let twist = r.find("twist", "flex", holzer::forced::OrderKey::Order(1.0)).unwrap().values[0];
    let m = 2.0 * PI / 0.9;
    assert!((twist - m * 100.0 / 1.0e5).abs() <= 1e-10 * twist, "{twist} vs {}", m * 1e-3);
}

const WARM: &str = r#"
[[inertia]]
name = "a"
inertia = 1.0
[[inertia]]
name = "b"
inertia = 1.0
[[coupling]]
name = "flex"
type = "flexible"
between = ["a", "b"]
dynamic_stiffness = "262.5 kN m/rad"
dynamic_stiffness_warm = "183.75 kN m/rad"
relative_damping = 1.13
relative_damping_warm = 0.79
"#;

#[test]
fn the_temperature_selects_the_nominal_or_the_warm_values() {
    let spring = |text: &str| {
        let m = Model::from_toml(text, "t").unwrap_or_else(|e| panic!("{e}"));
        let s = System::new(&m, None).unwrap();
        (s.springs[0].stiffness, s.springs[0].loss_factor)
    };
    let (k, eta) = spring(WARM);
    assert_eq!((k, eta), (262.5e3, 1.13 / (2.0 * PI)));
    let (k, eta) = spring(&format!("{WARM}temperature = \"warm\"\n"));
    assert_eq!((k, eta), (183.75e3, 0.79 / (2.0 * PI)));
    let (k, _) = spring(&format!("{WARM}temperature = \"nominal\"\n"));
    assert_eq!(k, 262.5e3);
    // Warm asked for but not given.
    let nominal_only = WARM.replace("dynamic_stiffness_warm = \"183.75 kN m/rad\"\n", "");
    let e = error(&format!("{nominal_only}temperature = \"warm\"\n"));
    assert!(e.contains("temperature") && e.contains("dynamic_stiffness_warm"), "{e}");
    let e = error(&format!("{WARM}temperature = \"hot\"\n"));
    assert!(e.contains("expected \"nominal\" or \"warm\""), "{e}");
    // A warm value above nominal needs the flag.
    let stiffer = WARM.replace("183.75 kN m/rad", "300 kN m/rad");
    let e = error(&stiffer);
    assert!(e.contains("dynamic_stiffness_warm") && e.contains("warm_stiffer"), "{e}");
    let (k, _) = spring(&format!("{stiffer}warm_stiffer = true\ntemperature = \"warm\"\n"));
    assert_eq!(k, 300e3);
    // psi <= 0, a missing stiffness, keys of other kinds, S_t below 1.
    let e = error(&WARM.replace("relative_damping = 1.13", "relative_damping = 0.0"));
    assert!(e.contains("relative_damping") && e.contains("positive"), "{e}");
    let e = error(&WARM.replace("dynamic_stiffness = \"262.5 kN m/rad\"\n", ""));
    assert!(e.contains("needs `dynamic_stiffness`"), "{e}");
    let e = error(&format!("{WARM}loss_factor = 0.1\n"));
    assert!(e.contains("loss_factor") && e.contains("flexible"), "{e}");
    let e = error(&format!("{WARM}temperature_factor = 0.8\n"));
    assert!(e.contains("S_t is at least 1"), "{e}");
    let spring_kind = WARM.replace("type = \"flexible\"", "type = \"spring\"\nstiffness = 1e5");
    let e = error(&spring_kind);
    assert!(e.contains("dynamic_stiffness") && e.contains("flexible coupling"), "{e}");
}

/// A model beside a catalogue file in a fresh directory; returns the model's path.
fn with_catalogue(dir: &str, catalogue: &str, coupling: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("holzer-catalogue-{dir}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    std::fs::write(d.join("parts.toml"), catalogue).unwrap();
    let model = format!(
        "[[inertia]]\nname = \"a\"\ninertia = 1.0\n[[inertia]]\nname = \"b\"\ninertia = 1.0\n[[coupling]]\n\
         name = \"flex\"\ntype = \"flexible\"\nbetween = [\"a\", \"b\"]\ncatalogue = \"parts.toml\"\n{coupling}"
    );
    std::fs::write(d.join("model.toml"), model).unwrap();
    d.join("model.toml")
}

const CATALOGUE: &str = r#"
[[part]]
name = "RATO-DS 2200 Q5"
maker = "Vulkan"
nominal_torque = "50 kN m"
max_torque = ["55.5 kN m", "225 kN m"]
vibratory_torque = "15 kN m"
power_loss_allowed = "0.62 kW"
power_loss_ambient = "50 degC"
max_speed = "1250 rpm"
dynamic_stiffness = "262.5 kN m/rad"
dynamic_stiffness_warm = "183.75 kN m/rad"
relative_damping = 1.13
relative_damping_warm = 0.79

[[part]]
name = "RATO-DS 2600 Q5"
dynamic_stiffness = "400 kN m/rad"
relative_damping = 1.13
"#;

#[test]
fn a_part_comes_from_the_catalogue_and_the_model_overrides_it() {
    let path = with_catalogue("ok", CATALOGUE, "part = \"RATO-DS 2200 Q5\"\ntemperature = \"warm\"\n");
    let s = Study::from_file(&path).unwrap_or_else(|e| panic!("{e}"));
    let c = &s.model().couplings[0];
    let r = c.rating.as_ref().unwrap();
    assert_eq!(r.part.as_deref(), Some("RATO-DS 2200 Q5"));
    assert_eq!((r.dynamic_stiffness, r.relative_damping), (183.75e3, 0.79));
    assert_eq!((r.max_torque, r.max_torque_rare, r.vibratory_torque), (Some(55.5e3), Some(225e3), Some(15e3)));
    assert_eq!((r.power_loss_allowed, r.power_loss_ambient), (Some(620.0), Some(50.0)));
    assert!((r.max_speed.unwrap() - 1250.0 * PI / 30.0).abs() < 1e-12);
    assert_eq!(c.linear_stiffness(), 183.75e3);
    // A value in the model overrides the part's.
    let path = with_catalogue("override", CATALOGUE, "part = \"RATO-DS 2200 Q5\"\ndynamic_stiffness = 2.0e5\n");
    let s = Study::from_file(&path).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.model().couplings[0].linear_stiffness(), 2.0e5);
}

#[test]
fn catalogue_problems_name_the_part_the_file_and_its_line() {
    let err = |dir: &str, cat: &str, coupling: &str| match Study::from_file(with_catalogue(dir, cat, coupling)) {
        Ok(_) => panic!("accepted"),
        Err(e) => e.to_string(),
    };
    let e = err("unknown", CATALOGUE, "part = \"RATO-DS 220 Q5\"\n");
    assert!(e.contains("no part 'RATO-DS 220 Q5'") && e.contains("nearest: 'RATO-DS 2200 Q5'"), "{e}");
    let bad = CATALOGUE.replace("vibratory_torque = \"15 kN m\"", "vibratory_torque = \"15 kN\"");
    let e = err("unit", &bad, "part = \"RATO-DS 2200 Q5\"\n");
    assert!(e.contains("parts.toml' line 7") && e.contains("vibratory_torque"), "{e}");
    let e =
        err("twice", &format!("{CATALOGUE}\n[[part]]\nname = \"RATO-DS 2600 Q5\"\n"), "part = \"RATO-DS 2600 Q5\"\n");
    assert!(e.contains("listed twice"), "{e}");
    let e = err("key", &CATALOGUE.replace("maker = \"Vulkan\"", "colour = \"red\""), "part = \"RATO-DS 2200 Q5\"\n");
    assert!(e.contains("parts.toml' line") && e.contains("colour"), "{e}");
    let e = err("nopart", CATALOGUE, "");
    assert!(e.contains("needs the `part`"), "{e}");
    let e = err("missing", CATALOGUE, "part = \"RATO-DS 2600 Q5\"\ntemperature = \"warm\"\n");
    assert!(e.contains("catalogue part 'RATO-DS 2600 Q5'"), "{e}");
    let e = match Model::from_toml(
        &std::fs::read_to_string(with_catalogue("nofile", CATALOGUE, "part = \"x\"\n")).unwrap(),
        "/nonexistent/m.toml",
    ) {
        Ok(_) => panic!("accepted"),
        Err(e) => e.to_string(),
    };
    assert!(e.contains("cannot read 'parts.toml'"), "{e}");
}

/// A shaft line with a flexible coupling and a viscous damper with heat data; `limits` appended to the
/// coupling, `heat` to the damper.
fn rated(coupling_limits: &str, damper_heat: &str) -> String {
    format!(
        r#"
[[inertia]]
name = "hub"
inertia = 0.5
[[inertia]]
name = "engine"
inertia = 2.0
[[inertia]]
name = "load"
inertia = 6.0
[[shaft]]
name = "crank"
between = ["hub", "engine"]
stiffness = 4.0e5
[[damper]]
name = "tvd"
type = "viscous"
at = "hub"
ring_inertia = 0.2
gap_radius = "120 mm"
gap_width = "40 mm"
radial_clearance = "1 mm"
kinematic_viscosity = "30000 cSt"
{damper_heat}
[[excitation]]
at = "engine"
order = 3.0
amplitude = "400 N m"
[[excitation]]
at = "engine"
order = 1.5
amplitude = "200 N m"
[[coupling]]
name = "flex"
type = "flexible"
between = ["engine", "load"]
dynamic_stiffness = "20 kN m/rad"
relative_damping = 0.8
{coupling_limits}
"#
    )
}

const SPEEDS: [f64; 7] = [200.0, 400.0, 600.0, 800.0, 1000.0, 1500.0, 2000.0];

#[test]
fn every_check_is_at_utilisation_one_at_its_limit_and_fails_beyond_it() {
    let generous = rated(
        "vibratory_torque = 1e9\npower_loss_allowed = 1e9\nmax_speed = \"1e5 rpm\"\ntemperature_factor = 1.2",
        "power_allowed = 1e9\nheat_transfer = 50\nsurface_area = 0.1\nambient_temperature = 40\nmax_temperature = 1e9",
    );
    let r = forced(&study(&generous), &SPEEDS);
    assert_eq!(r.checks.len(), 5, "{:?}", r.checks);
    let (vt, pl, ms) =
        (check(&r, "flex", "vibratory_torque"), check(&r, "flex", "power_loss"), check(&r, "flex", "max_speed"));
    let (dp, rt) = (check(&r, "tvd", "damper_power"), check(&r, "tvd", "ring_temperature"));
    // The frequency factor of the dominant order at the worst speed.
    let i = SPEEDS.iter().position(|&n| n == vt.speed_rpm).unwrap();
    let dominant = [3.0, 1.5]
        .into_iter()
        .max_by(|a, b| {
            let t = |q: f64| r.find("torque", "flex", holzer::forced::OrderKey::Order(q)).unwrap().values[i];
            t(*a).total_cmp(&t(*b))
        })
        .unwrap();
    let t_kw = vt.value * 1.2 * frequency_factor(dominant * vt.speed_rpm / 60.0);
    let at_limit = |scale: f64| {
        rated(
            &format!(
                "vibratory_torque = {:?}\npower_loss_allowed = {:?}\nmax_speed = \"{:?} rpm\"\ntemperature_factor = 1.2",
                t_kw * scale,
                pl.value * scale,
                ms.value * scale
            ),
            &format!(
                "power_allowed = {:?}\nheat_transfer = 50\nsurface_area = 0.1\nambient_temperature = 40\nmax_temperature = {:?}",
                dp.value * scale,
                40.0 + (rt.value - 40.0) * scale
            ),
        )
    };
    let exact = forced(&study(&at_limit(1.0)), &SPEEDS);
    for c in &exact.checks {
        assert!((c.utilisation - 1.0).abs() < 1e-9, "{} {}: {}", c.element, c.criterion, c.utilisation);
    }
    let beyond = forced(&study(&at_limit(1.0 - 1e-6)), &SPEEDS);
    for c in &beyond.checks {
        assert!(!c.pass && c.utilisation > 1.0, "{} {} passes at {}", c.element, c.criterion, c.utilisation);
    }
    // The worst speed of the speed check is the top speed; the others where the response peaks.
    assert_eq!(ms.speed_rpm, 2000.0);
    assert_eq!(rt.value, 40.0 + dp.value / (50.0 * 0.1));
}

#[test]
fn a_viscous_damper_takes_its_damping_from_the_gap() {
    let m = Model::from_toml(&rated("", ""), "t").unwrap_or_else(|e| panic!("{e}"));
    let d = &m.dampers[0];
    // 30,000 cSt at the default 970 kg/m^3: mu = 29.1 Pa s; 2 pi mu R^3 b / h.
    let want = 2.0 * PI * 29.1 * 0.12f64.powi(3) * 0.04 / 1e-3;
    assert!((d.damping - want).abs() < 1e-12 * want, "{} vs {want}", d.damping);
    let e = error(&rated("", "damping = 10.0"));
    assert!(e.contains("not both"), "{e}");
    let e = error(&rated("", "viscosity = 10.0"));
    assert!(e.contains("not both"), "{e}");
    let e = error(&rated("", "heat_transfer = 50"));
    assert!(e.contains("ring temperature needs all"), "{e}");
    let e = error(&rated("", "face_inner_radius = 0.1"));
    assert!(e.contains("face gaps need all"), "{e}");
    let e = error(&rated("", "ambient_temperature = 80\nmax_temperature = 60\nheat_transfer = 5\nsurface_area = 1"));
    assert!(e.contains("above the ambient"), "{e}");
}

fn genset() -> (String, String) {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/genset.toml").to_string();
    (std::fs::read_to_string(&path).unwrap(), path)
}

fn checks_of(text: &str, path: &str, misfire: Option<usize>, speeds: &[f64]) -> Vec<Check> {
    let s = Study::new(Model::from_toml(text, path).unwrap_or_else(|e| panic!("{e}")), Some("damper_hub")).unwrap();
    let mut o = ForcedOptions::default().speed_list_rpm(speeds);
    o.engine.misfire = misfire;
    s.forced(&o).unwrap().checks
}

#[test]
fn each_operating_case_equals_the_model_changed_by_hand() {
    use holzer::model::case;
    let (text, path) = genset();
    let speeds: Vec<f64> = (0..=20).map(|i| 300.0 + 25.0 * i as f64).collect();
    let s = Study::new(Model::from_toml(&text, &path).unwrap(), None).unwrap();
    let cases = case::standard(s.model(), 0.15, 0.2);
    let names: Vec<&str> = cases.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names.len(), 1 + 2 + 4 + 2 + 6, "{names:?}");
    let r = holzer::cases::run(&s, &cases, &ForcedOptions::default().speed_list_rpm(&speeds)).unwrap();
    let of = |name: &str| &r.cases.iter().find(|c| c.case == name).unwrap_or_else(|| panic!("{name}")).checks;
    let coupling = |extra: &str| text.replace("temperature = \"warm\"\n", extra);
    // The damper seized by hand: its ring on the hub, the damper table gone.
    let (start, end) = (text.find("\n[[damper]]").unwrap(), text.find("\n[engine]").unwrap());
    let seized =
        format!("{}{}", &text[..start], &text[end..]).replace("inertia = \"30 kg m^2\"", "inertia = \"90 kg m^2\"");
    let removed = format!("{}{}", &text[..start], &text[end..]);
    let by_hand: Vec<(&str, String, Option<usize>)> = vec![
        ("as modelled", text.clone(), None),
        ("couplings nominal", coupling("temperature = \"nominal\"\n"), None),
        ("couplings warm", text.clone(), None),
        (
            "stiffness +15 %",
            coupling(&format!("temperature = \"warm\"\ndynamic_stiffness_warm = {:?}\n", 183.75e3 * 1.15)),
            None,
        ),
        ("psi -20 %", coupling(&format!("temperature = \"warm\"\nrelative_damping_warm = {:?}\n", 0.79 * 0.8)), None),
        ("damper 'damper' seized", seized, None),
        ("damper 'damper' removed", removed, None),
        ("cylinder 3 misfiring", text.clone(), Some(3)),
    ];
    for (name, model, misfire) in by_hand {
        let want = checks_of(&model, &path, misfire, &speeds);
        let got = of(name);
        assert_eq!(got.len(), want.len(), "{name}");
        for (g, w) in got.iter().zip(&want) {
            assert_eq!((g.criterion, g.speed_rpm), (w.criterion, w.speed_rpm), "{name}");
            assert!(
                (g.value - w.value).abs() <= 1e-12 * w.value.abs(),
                "{name} {}: {} vs {}",
                g.criterion,
                g.value,
                w.value
            );
        }
    }
    // The worst of each check is the largest utilisation over the cases.
    for w in &r.worst {
        let max = r
            .cases
            .iter()
            .flat_map(|c| c.checks.iter())
            .filter(|c| c.element == w.check.element && c.criterion == w.check.criterion)
            .map(|c| c.utilisation)
            .fold(0.0, f64::max);
        assert_eq!(w.check.utilisation, max, "{} {}", w.check.element, w.check.criterion);
    }
    // The same on one thread and two.
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let serial =
        one.install(|| holzer::cases::run(&s, &cases, &ForcedOptions::default().speed_list_rpm(&speeds)).unwrap());
    assert_eq!(serial, r);
}

#[test]
fn case_tables_are_read_and_checked() {
    let (text, path) = genset();
    let with = |case: &str| format!("{text}\n[[case]]\n{case}\n");
    let m = Model::from_toml(&with("name = \"cold, seized\"\ntemperature = \"nominal\"\nseized = [\"damper\"]\nmisfire = 2\nstiffness_factor = 1.1"), &path)
        .unwrap_or_else(|e| panic!("{e}"));
    let c = &m.cases[0];
    assert_eq!(
        (c.name.as_str(), c.seized.clone(), c.misfire, c.stiffness_factor),
        ("cold, seized", vec!["damper".to_string()], Some(2), 1.1)
    );
    let err = |case: &str| match Model::from_toml(&with(case), &path) {
        Ok(_) => panic!("accepted {case}"),
        Err(e) => e.to_string(),
    };
    assert!(err("name = \"x\"\nseized = [\"tvd\"]").contains("no damper 'tvd'"));
    assert!(err("name = \"x\"\nmisfire = 7").contains("cylinder 7 is not one of the engine's 1..6"));
    assert!(err("name = \"x\"\nstiffness_factor = -1").contains("positive"));
    assert!(err("misfire = 1").contains("every case needs a name"));
    assert!(err("name = \"as modelled\"").contains("reserved"));
    assert!(err("name = \"x\"\ncolour = 1").contains("colour"));
}

#[test]
fn a_frequency_table_acts_per_order() {
    // C_Tdyn and psi factors over frequency; orders 1 and 2 at 900 rpm are 15 and 30 Hz.
    let table = "frequencies = [\"5 Hz\", \"20 Hz\", \"50 Hz\"]\nstiffness_factors = [1.0, 1.2, 1.5]\ndamping_factors = [1.0, 0.9, 0.8]\n";
    let text =
        TWO_MASS.replace("vibratory_torque = \"15 kN m\"\n", &format!("vibratory_torque = \"15 kN m\"\n{table}"));
    let s = study(&text);
    let speeds = [300.0, 900.0, 2000.0];
    let r = forced(&s, &speeds);
    // Energy balance holds with the table's stiffness and damping at each order's frequency.
    let c = check(&r, "flex", "power_loss");
    let system = s.system();
    let ds = DynamicStiffness::new(system, 0.0).unwrap();
    let engine = system.nodes[system.node_index("engine").unwrap()].dof;
    for (i, &rpm) in speeds.iter().enumerate() {
        let mut p_in = 0.0;
        for (q, amp) in [(1.0, 1000.0), (2.0, 500.0)] {
            let w = q * rpm * PI / 30.0;
            let mut x = vec![c64::new(0.0, 0.0); system.dofs()];
            x[engine] = c64::new(amp, 0.0);
            let mut scratch = x.clone();
            ds.solve(w, &mut x, &mut scratch).unwrap();
            p_in += 0.5 * w * (c64::new(amp, 0.0) * x[engine].conj()).im;
        }
        assert!((c.utilisations[i] * 620.0 - p_in).abs() <= 1e-10 * p_in, "{rpm} rpm");
    }
    // At 900 rpm order 1 (15 Hz) sees C x (1 + 10/15 x 0.2) and psi x (1 - 10/15 x 0.1): the same twist
    // as a constant coupling of those values.
    let (kf, pf) = (1.0 + 0.2 * 10.0 / 15.0, 1.0 - 0.1 * 10.0 / 15.0);
    let constant = TWO_MASS
        .replace("dynamic_stiffness = \"262.5 kN m/rad\"", &format!("dynamic_stiffness = {:?}", 262.5e3 * kf))
        .replace("relative_damping = 1.13", &format!("relative_damping = {:?}", 1.13 * pf));
    let one =
        |s: &Study| forced(s, &[900.0]).find("twist", "flex", holzer::forced::OrderKey::Order(1.0)).unwrap().values[0];
    let (a, b) = (one(&s), one(&study(&constant)));
    assert!((a - b).abs() <= 1e-12 * b, "{a} vs {b}");
    // A table that does not increase, or of the wrong length, is refused.
    let e = error(&text.replace("\"20 Hz\", \"50 Hz\"", "\"50 Hz\", \"20 Hz\""));
    assert!(e.contains("frequencies") && e.contains("increase strictly"), "{e}");
    let e = error(&text.replace("[1.0, 1.2, 1.5]", "[1.0, 1.2]"));
    assert!(e.contains("one value per frequency"), "{e}");
    let e = error(&text.replace("[1.0, 1.2, 1.5]", "[1.0, -1.2, 1.5]"));
    assert!(e.contains("stiffness_factors") && e.contains("positive"), "{e}");
}

#[test]
fn a_simulation_checks_the_coupling_peak_against_t_kmax() {
    // The two masses run up from rest under the sources; the coupling's largest |torque| over the run
    // against T_Kmax1 and T_Kmax2, exactly at the limit and below it.
    let run = |limits: &str| {
        let coupling = TWO_MASS
            .replace("vibratory_torque = \"15 kN m\"\n", &format!("vibratory_torque = \"15 kN m\"\n{limits}\n"));
        let text = format!(
            "{coupling}\n[simulation]\nduration = \"0.2 s\"\nstep = \"50 us\"\ninitial_speed = \"1500 rpm\"\nrecord = [\"torque@flex\", \"speed@engine\"]\n"
        );
        study(&text).simulate(&holzer::transient::SimulateOptions::default()).unwrap_or_else(|e| panic!("{e}"))
    };
    let t = run("max_torque = [\"10 kN m\", \"20 kN m\"]");
    let peak = t.find("torque", "flex").unwrap().values.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    assert_eq!(t.checks.len(), 2, "{:?}", t.checks);
    let (k1, k2) = (&t.checks[0], &t.checks[1]);
    assert_eq!((k1.criterion, k2.criterion), ("max_torque", "max_torque_rare"));
    assert_eq!((k1.value, k1.limit, k2.limit), (peak, 10e3, 20e3));
    assert!(k1.time_s.is_some() && k1.speed_rpm > 0.0);
    let exact = run(&format!("max_torque = {peak:?}"));
    assert_eq!((exact.checks[0].utilisation, exact.checks[0].pass), (1.0, true));
    let below = run(&format!("max_torque = {:?}", peak * (1.0 - 1e-9)));
    assert!(!below.checks[0].pass);
    // Not recorded: a note instead of a check.
    let coupling =
        TWO_MASS.replace("vibratory_torque = \"15 kN m\"\n", "vibratory_torque = \"15 kN m\"\nmax_torque = 1e4\n");
    let text =
        format!("{coupling}\n[simulation]\nduration = \"0.01 s\"\nstep = \"50 us\"\nrecord = [\"speed@engine\"]\n");
    let t = study(&text).simulate(&holzer::transient::SimulateOptions::default()).unwrap();
    assert!(t.checks.is_empty() && t.notes.iter().any(|n| n.contains("record torque@flex")), "{:?}", t.notes);
}
