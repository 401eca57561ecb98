//! `holzer forced` checks and `--cases`, `holzer check` ratings, `holzer tune`, through the command line.

mod common;

use common::{holzer, json};

const GENSET: &str = "examples/genset.toml";

#[test]
fn forced_json_carries_the_checks_contract() {
    let r = json(&["forced", GENSET, "--speed", "300:800:50", "--format", "json"]);
    let checks = r["checks"].as_array().expect("checks");
    let criteria: Vec<&str> = checks.iter().map(|c| c["criterion"].as_str().unwrap()).collect();
    assert_eq!(
        criteria,
        ["damper_power", "ring_temperature", "vibratory_torque", "power_loss", "nominal_torque", "max_speed"]
    );
    for c in checks {
        for key in ["element", "criterion", "value", "limit", "unit", "speed_rpm", "utilisation", "pass"] {
            assert!(!c[key].is_null(), "{key} missing in {c}");
        }
        assert_eq!(c["utilisations"].as_array().unwrap().len(), 11);
    }
    let table = String::from_utf8(holzer(&["forced", GENSET, "--speed", "300:800:50"]).stdout).unwrap();
    assert!(table.contains("Checks over the speed range") && table.contains("all pass"), "{table}");
    let check = json(&["check", GENSET, "--format", "json"]);
    assert_eq!(check["couplings"][0]["type"], "flexible");
    assert_eq!(check["couplings"][0]["rating"]["part"], "RATO-DS 2200 Q5");
    assert_eq!(check["couplings"][0]["rating"]["condition"], "warm");
    assert!((check["dampers"][0]["damping"].as_f64().unwrap() - 7679.7).abs() < 0.1);
}

#[test]
fn cases_report_the_worst_case_of_every_check() {
    let r = json(&["forced", GENSET, "--speed", "300:800:25", "--cases", "all", "--format", "json"]);
    assert_eq!(r["cases"].as_array().unwrap().len(), 15);
    let worst = r["worst"].as_array().unwrap();
    assert_eq!(worst.len(), 6);
    let vt = worst.iter().find(|w| w["criterion"] == "vibratory_torque").unwrap();
    assert!(vt["case"].as_str().unwrap().contains("misfiring"), "{vt}");
    assert_eq!(vt["pass"], false);
    let out = holzer(&["forced", GENSET, "--speed", "300:800:25", "--cases", "all"]);
    let table = String::from_utf8(out.stdout).unwrap();
    assert!(table.contains("15 operating cases") && table.contains("FAIL"), "{table}");
    let csv = String::from_utf8(holzer(&["forced", GENSET, "--cases", "all", "--format", "csv"]).stdout).unwrap();
    assert!(csv.starts_with("case,element,criterion,value,limit,unit,speed_rpm,utilisation,pass\n"), "{csv}");
    // Named cases, 'as modelled', and the errors.
    let r = json(&["forced", GENSET, "--cases", "as modelled", "--format", "json"]);
    assert_eq!(r["cases"].as_array().unwrap().len(), 1);
    for (args, want) in [
        (vec!["--cases", "hot"], "no case 'hot'"),
        (vec!["--cases", "all", "--stiffness-tolerance", "1.5"], "--stiffness-tolerance"),
        (vec!["--cases", "all", "--plot", "/tmp/holzer-cases.svg"], "--cases reports checks"),
    ] {
        let out = holzer(&[&["forced", GENSET][..], &args].concat());
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(want), "{args:?}: {err}");
    }
}

#[test]
fn tune_prints_the_contract_writes_the_model_and_draws_both_curves() {
    let dir = std::env::temp_dir().join(format!("holzer-tune-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (out, plot) = (dir.join("tuned.toml"), dir.join("tune.svg"));
    let args = [
        "tune",
        "examples/inline-four-damper.toml",
        "--damper",
        "pulley_damper",
        "--speed",
        "1100:2400:10",
        "--objective",
        "twist:pulley:flywheel",
        "--format",
        "json",
        "--output",
        out.to_str().unwrap(),
        "--plot",
        plot.to_str().unwrap(),
    ];
    let r = json(&args);
    assert_eq!(r["damper"], "pulley_damper");
    assert_eq!(r["objective"], "twist:pulley:flywheel");
    assert!(r["parameters"]["stiffness"].is_null(), "a viscous damper has no stiffness");
    for key in ["ring_inertia", "damping"] {
        assert!(r["parameters"][key].as_f64().unwrap() > 0.0);
    }
    let (before, after) = (r["before"]["peak"].as_f64().unwrap(), r["after"]["peak"].as_f64().unwrap());
    assert!(after < before && r["after"]["speed_rpm"].is_number(), "{before} -> {after}");
    assert!(std::fs::read_to_string(&plot).unwrap().contains("<svg"));
    // The written model has the tuned values and gives the tuned peak.
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.starts_with("# Damper 'pulley_damper' tuned by holzer tune"), "{text}");
    // Read where it was written: its pressure curves are named from there (relative to the original,
    // they would not be found in the temporary folder).
    assert!(!text.contains("\"data/diesel"), "{text}");
    let m = holzer::Model::from_toml(&text, out.to_str().unwrap()).unwrap_or_else(|e| panic!("{e}"));
    let d = &m.dampers[0];
    let rel = |a: f64, b: f64| (a - b).abs() <= 1e-8 * b.abs();
    assert!(rel(d.damping, r["parameters"]["damping"].as_f64().unwrap()), "{}", d.damping);
    assert!(rel(d.ring_inertia, r["parameters"]["ring_inertia"].as_f64().unwrap()));
    // --keep holds the ring.
    let kept = json(&[&args[..10], &["--keep", "ring_inertia"]].concat());
    assert_eq!(kept["parameters"]["ring_inertia"], 0.025);
    for (extra, want) in [
        (vec!["--objective", "power:pulley"], "--objective"),
        (vec!["--keep", "mass"], "--keep"),
        (vec!["--ring-range", "2"], "--ring-range"),
    ] {
        let mut a: Vec<&str> = args[..10].to_vec();
        a.extend(extra.iter());
        let o = holzer(&a);
        assert_eq!(o.status.code(), Some(2), "{a:?}");
        assert!(String::from_utf8_lossy(&o.stderr).contains(want), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let o = holzer(&[
        "tune",
        "examples/inline-four-damper.toml",
        "--damper",
        "tvd",
        "--objective",
        "twist:pulley:flywheel",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no damper 'tvd'"));
}

#[test]
fn a_pendulum_absorber_is_listed_and_solved() {
    let dir = std::env::temp_dir().join(format!("holzer-pendulum-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let model = dir.join("cpva.toml");
    std::fs::write(
        &model,
        "[[inertia]]\nname = \"hub\"\ninertia = 1.0\ndamping = 5.0\n[[shaft]]\nname = \"s\"\nbetween = [\"ground\", \"hub\"]\n\
         stiffness = 2e4\n[[damper]]\nname = \"cpva\"\ntype = \"pendulum\"\nat = \"hub\"\nmass = \"0.5 kg\"\n\
         pivot_radius = \"100 mm\"\nlength = \"25 mm\"\ndamping = 0.01\n[[excitation]]\nat = \"hub\"\norder = 2.0\namplitude = 1.0\n",
    )
    .unwrap();
    let m = model.to_str().unwrap();
    let check = json(&["check", m, "--format", "json"]);
    assert_eq!(check["dampers"][0]["type"], "pendulum");
    assert!((check["dampers"][0]["order"].as_f64().unwrap() - 2.0).abs() < 1e-12);
    assert!((check["dampers"][0]["ring_inertia"].as_f64().unwrap() - 0.5 * 0.125 * 0.125).abs() < 1e-15);
    let r = json(&["forced", m, "--speed", "500:1500:500", "--format", "json"]);
    let angle = r["series"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["quantity"] == "angle" && s["at"] == "hub" && s["order"] == 2.0)
        .unwrap();
    // Below the hub's response without the absorber at every speed (it holds its tuning order).
    for (v, rpm) in angle["values"].as_array().unwrap().iter().zip([500.0, 1000.0, 1500.0]) {
        let w: f64 = 2.0 * rpm * std::f64::consts::PI / 30.0;
        let without = 1.0 / ((2e4 - w * w).powi(2) + (5.0 * w).powi(2)).sqrt();
        assert!(v.as_f64().unwrap() < 0.9 * without, "{rpm} rpm: {v} vs {without}");
    }
}
