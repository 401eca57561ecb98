//! `holzer forced` checks and `--cases`, `holzer check` ratings, through the command line.

mod common;

use common::{holzer, json};

const GENSET: &str = "examples/genset.toml";

#[test]
fn forced_json_carries_the_checks_contract() {
    let r = json(&["forced", GENSET, "--speed", "300:800:50", "--format", "json"]);
    let checks = r["checks"].as_array().expect("checks");
    let criteria: Vec<&str> = checks.iter().map(|c| c["criterion"].as_str().unwrap()).collect();
    assert_eq!(criteria, ["damper_power", "ring_temperature", "vibratory_torque", "power_loss", "max_speed"]);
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
    assert_eq!(worst.len(), 5);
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
