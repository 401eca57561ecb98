//! The command-line contract: commands, flags, JSON and CSV fields, exit codes, plots.

use std::process::Command;

mod common;

use common::{holzer, json, root};

#[test]
fn modes_json_contract() {
    let v = json(&["modes", "examples/two-mass.toml", "--format", "json"]);
    let modes = v["modes"].as_array().unwrap();
    assert_eq!(modes.len(), 2);
    assert_eq!(modes[0]["index"], 0);
    assert_eq!(modes[0]["frequency_hz"], 0.0);
    assert_eq!(modes[0]["rigid_body"], true);
    assert_eq!(modes[0]["shape"]["engine"], 1.0);
    assert_eq!(modes[1]["rigid_body"], false);
    let f = modes[1]["frequency_hz"].as_f64().unwrap();
    assert!((f - 974.62).abs() < 0.005, "{f}");
    assert_eq!(modes[1]["shape"]["engine"], 1.0);
    assert!((modes[1]["shape"]["receiver"].as_f64().unwrap() + 0.5).abs() < 1e-12);
    assert!((modes[1]["strain_energy"]["coupling"].as_f64().unwrap() - 1.0).abs() < 1e-12);
}

#[test]
fn modes_selection_flags() {
    let v = json(&["modes", "examples/cold-test.toml", "--format", "json", "--modes", "3"]);
    assert_eq!(v["modes"].as_array().unwrap().len(), 3);
    let v = json(&["modes", "examples/cold-test.toml", "--format", "json", "--max-frequency", "300"]);
    let list = v["modes"].as_array().unwrap();
    assert!(!list.is_empty());
    assert!(list.iter().all(|m| m["frequency_hz"].as_f64().unwrap() <= 300.0));
    let all = json(&["modes", "examples/cold-test.toml", "--format", "json"]);
    let below =
        all["modes"].as_array().unwrap().iter().filter(|m| m["frequency_hz"].as_f64().unwrap() <= 300.0).count();
    assert_eq!(list.len(), below);
    // Internal nodes of split shafts are reported by name.
    assert!(all["modes"][1]["shape"].get("spindle#1").is_some());
}

#[test]
fn solvers_agree_through_the_command_line() {
    let a = json(&["modes", "examples/cold-test.toml", "--format", "json", "--method", "dense"]);
    let b = json(&["modes", "examples/cold-test.toml", "--format", "json", "--method", "bisection"]);
    let c = json(&["modes", "examples/cold-test.toml", "--format", "json", "--method", "tridiagonal"]);
    for i in 1..19 {
        let fa = a["modes"][i]["frequency_hz"].as_f64().unwrap();
        for other in [&b, &c] {
            let fb = other["modes"][i]["frequency_hz"].as_f64().unwrap();
            assert!((fa - fb).abs() <= 1e-9 * fa, "mode {i}: {fa} vs {fb}");
        }
    }
}

#[test]
fn modes_csv_is_flat() {
    let out = holzer(&["modes", "examples/two-mass.toml", "--format", "csv"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "mode,frequency_hz,rigid_body,damped_frequency_hz,damping_ratio,quantity,place,value,number"
    );
    let rows: Vec<&str> = lines.collect();
    // 2 modes x (2 shape + 2 kinetic + 1 strain).
    assert_eq!(rows.len(), 10);
    assert!(rows.iter().all(|r| r.split(',').count() == 9));
}

#[test]
fn campbell_json_contract() {
    let v = json(&["campbell", "examples/two-mass.toml", "--speed", "0:6000", "--orders", "10,12", "--format", "json"]);
    let cs = v["critical_speeds"].as_array().unwrap();
    // f = 974.62 Hz: order 10 at 5847.7 rpm, order 12 at 4873.1 rpm.
    assert_eq!(cs.len(), 2);
    assert_eq!(cs[0]["mode"], 1);
    assert_eq!(cs[0]["order"], 12.0);
    let n = cs[0]["speed_rpm"].as_f64().unwrap();
    let f = cs[0]["frequency_hz"].as_f64().unwrap();
    assert!((n - 60.0 * f / 12.0).abs() < 1e-9);
    assert!((n - 4873.1).abs() < 0.1);
}

#[test]
fn campbell_defaults_and_range() {
    // The model's [analysis] gives 0.5:12:0.5 over 0..3000 rpm.
    let v = json(&["campbell", "examples/cold-test.toml", "--format", "json"]);
    assert_eq!(v["orders"].as_array().unwrap().len(), 24);
    assert_eq!(v["speed_max_rpm"], 3000.0);
    for c in v["critical_speeds"].as_array().unwrap() {
        let n = c["speed_rpm"].as_f64().unwrap();
        assert!((0.0..=3000.0).contains(&n));
        let q = c["order"].as_f64().unwrap();
        assert!((n - 60.0 * c["frequency_hz"].as_f64().unwrap() / q).abs() < 1e-9);
    }
    let v = json(&[
        "campbell",
        "examples/cold-test.toml",
        "--format",
        "json",
        "--speed",
        "1000:1100",
        "--orders",
        "0.5:12:0.5",
    ]);
    assert!(v["critical_speeds"].as_array().unwrap().iter().all(|c| {
        let n = c["speed_rpm"].as_f64().unwrap();
        (1000.0..=1100.0).contains(&n)
    }));
}

#[test]
fn plots_are_written_whole_as_svg_and_png() {
    let dir = std::env::temp_dir().join(format!("holzer-cli-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (cmd, name) in [("modes", "m.svg"), ("modes", "m.png"), ("campbell", "c.svg"), ("campbell", "c.png")] {
        let path = dir.join(name);
        let out = holzer(&[cmd, "examples/cold-test.toml", "--plot", path.to_str().unwrap()]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let bytes = std::fs::read(&path).unwrap();
        if name.ends_with(".png") {
            assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
            assert!(bytes.len() > 20_000, "PNG suspiciously small");
        } else {
            let text = String::from_utf8(bytes).unwrap();
            assert!(text.contains("<svg"));
            assert!(text.contains("Hz"), "axis label with unit");
            // Drawn 4x larger and shown at 1280 x 760: coordinates keep a quarter pixel.
            assert!(
                text.starts_with("<svg width=\"1280\" height=\"760\" viewBox=\"0 0 5120 3040\""),
                "{}",
                &text[..120]
            );
        }
    }
    // No temporary files left behind.
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp."))
        .collect();
    assert!(left.is_empty());
    let out = holzer(&["modes", "examples/two-mass.toml", "--plot", dir.join("m.pdf").to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    std::fs::remove_dir_all(&dir).ok();
}

/// The geared branch is drawn as a branch: its nodes are named where they are drawn, the caption names the
/// branch point; --plot-modes chooses the panels (issue 15).
#[test]
fn mode_shapes_draw_branches_and_the_chosen_modes() {
    let dir = std::env::temp_dir().join(format!("holzer-cli-branch-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("gb.svg");
    let p = path.to_str().unwrap();
    let out = holzer(&["modes", "examples/geared-branch.toml", "--plot", p, "--plot-modes", "1,3:4"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let svg = std::fs::read_to_string(&path).unwrap();
    assert!(svg.contains("branches: red from &apos;pinion&apos;") || svg.contains("branches: red from 'pinion'"));
    for text in ["mode 1: 19.81 Hz", "mode 3:", "mode 4:", "pto_gear", "generator", "propeller"] {
        assert!(svg.contains(text), "{text} not in the picture");
    }
    assert!(!svg.contains("mode 2:"), "only the chosen modes");
    let out = holzer(&["modes", "examples/geared-branch.toml", "--plot", p, "--plot-modes", "99"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no mode 99"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_input_exits_2_with_file_and_line() {
    let dir = std::env::temp_dir().join(format!("holzer-cli-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bad.toml");
    std::fs::write(&path, "[[inertia]]\nname = \"a\"\ninertia = \"5 kg\"\n").unwrap();
    let out = holzer(&["modes", path.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("bad.toml:3:"), "{err}");
    assert!(err.contains("inertia 'a'"), "{err}");
    assert!(out.stdout.is_empty());
    let out = holzer(&["modes", dir.join("missing.toml").to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let out = holzer(&["campbell", "examples/two-mass.toml", "--speed", "3000:0"]);
    assert_eq!(out.status.code(), Some(2));
    let out = holzer(&["campbell", "examples/two-mass.toml", "--orders", "x"]);
    assert_eq!(out.status.code(), Some(2));
    let out = holzer(&["modes", "examples/two-mass.toml", "--reference", "nowhere"]);
    assert_eq!(out.status.code(), Some(2));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn geared_reference_changes_frames_not_frequencies() {
    let a = json(&["modes", "examples/geared-branch.toml", "--format", "json"]);
    let b = json(&["modes", "examples/geared-branch.toml", "--format", "json", "--reference", "propeller"]);
    for i in 0..a["modes"].as_array().unwrap().len() {
        let fa = a["modes"][i]["frequency_hz"].as_f64().unwrap();
        let fb = b["modes"][i]["frequency_hz"].as_f64().unwrap();
        assert!((fa - fb).abs() <= 1e-9 * fa.max(1.0));
        // Shapes are in each node's own frame, so they do not depend on the reference either.
        let sa = a["modes"][i]["shape"]["propeller"].as_f64().unwrap();
        let sb = b["modes"][i]["shape"]["propeller"].as_f64().unwrap();
        assert!((sa - sb).abs() < 1e-8, "mode {i}: {sa} vs {sb}");
    }
    // Critical speeds are in rpm of the reference: the propeller turns 3.5 times slower.
    let ca =
        json(&["campbell", "examples/geared-branch.toml", "--format", "json", "--orders", "1", "--speed", "0:100000"]);
    let cb = json(&[
        "campbell",
        "examples/geared-branch.toml",
        "--format",
        "json",
        "--orders",
        "1",
        "--speed",
        "0:100000",
        "--reference",
        "propeller",
    ]);
    let na = ca["critical_speeds"][0]["speed_rpm"].as_f64().unwrap();
    let nb = cb["critical_speeds"][0]["speed_rpm"].as_f64().unwrap();
    assert!((na - nb).abs() < 1e-6 * na);
}

#[test]
fn check_and_table_outputs() {
    let out = holzer(&["check", "examples/geared-branch.toml"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("valid"));
    assert!(text.contains("propeller_shaft#1"));
    let out = holzer(&["modes", "examples/cold-test.toml"]);
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stdout).contains("frequency [Hz]"));
}

#[test]
fn forced_json_and_csv_contract() {
    let v = json(&[
        "forced",
        "examples/geared-branch.toml",
        "--speed",
        "200:400:100",
        "--format",
        "json",
        "--twist",
        "engine:flywheel",
    ]);
    let speeds = v["speeds_rpm"].as_array().unwrap();
    assert_eq!(speeds.len(), 3);
    assert_eq!(speeds[0], 200.0);
    let series = v["series"].as_array().unwrap();
    for s in series {
        assert_eq!(s["values"].as_array().unwrap().len(), 3);
        for key in ["quantity", "at", "order", "unit", "values"] {
            assert!(s.get(key).is_some(), "missing {key}");
        }
        assert!(s["order"].is_number() || s["order"] == "synthesis");
        assert!(s["values"].as_array().unwrap().iter().all(|x| x.as_f64().unwrap().is_finite()));
    }
    let has =
        |q: &str, at: &str| series.iter().any(|s| s["quantity"] == q && s["at"] == at && s["order"] == "synthesis");
    assert!(has("angle", "propeller"));
    assert!(has("twist", "coupling"));
    assert!(has("torque", "coupling"));
    assert!(has("stress", "propeller_shaft/1"));
    assert!(has("twist", "engine-flywheel"));
    let out = holzer(&["forced", "examples/geared-branch.toml", "--speed", "200:400:100", "--format", "csv"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.starts_with("quantity,at,order,unit,speed_rpm,value\n"));
    // Bad speeds and twists are input errors.
    assert_eq!(holzer(&["forced", "examples/geared-branch.toml", "--speed", "400:200:10"]).status.code(), Some(2));
    assert_eq!(
        holzer(&["forced", "examples/geared-branch.toml", "--speed", "200:400:10", "--twist", "engine:propeller"])
            .status
            .code(),
        Some(2)
    );
    assert_eq!(holzer(&["forced", "examples/two-mass.toml", "--speed", "200:400:10"]).status.code(), Some(2));
}

#[test]
fn excitation_json_contract() {
    let v = json(&["excitation", "examples/inline-four.toml", "--speed", "2000", "--format", "json"]);
    let orders = v["orders"].as_array().unwrap();
    assert_eq!(orders[0]["order"], 0.5);
    for o in orders {
        assert!(o["amplitude_nm"].as_f64().unwrap() >= 0.0);
        assert!(o["phase_deg"].as_f64().unwrap().abs() <= 180.0);
    }
    // In-line four: orders 2, 4, 6 are major (all cylinders in phase), half orders cancel in the total.
    let row = |q: f64| orders.iter().find(|o| o["order"].as_f64().unwrap() == q).unwrap();
    assert_eq!(row(2.0)["major"], true);
    assert_eq!(row(1.5)["major"], false);
    assert!(
        row(1.5)["engine_amplitude_nm"].as_f64().unwrap() < 1e-6 * row(2.0)["engine_amplitude_nm"].as_f64().unwrap()
    );
    let vs = v["vector_sums"].as_array().unwrap();
    assert!(!vs.is_empty());
    assert!(vs.iter().all(|s| s.get("mode").is_some() && s.get("order").is_some() && s.get("value").is_some()));
    // Mean power is indicated power: within the range of the curves (12..16 bar at 1200..2200 rpm).
    let p = v["mean_power_w"].as_f64().unwrap();
    assert!(p > 50e3 && p < 150e3, "{p}");
    // Misfire brings up the half orders of the engine total.
    let m = json(&["excitation", "examples/inline-four.toml", "--speed", "2000", "--format", "json", "--misfire", "2"]);
    let half = m["orders"].as_array().unwrap().iter().find(|o| o["order"] == 1.5).unwrap()["engine_amplitude_nm"]
        .as_f64()
        .unwrap();
    assert!(half > 50.0, "{half}");
    assert_eq!(
        holzer(&["excitation", "examples/inline-four.toml", "--speed", "2000", "--misfire", "9"]).status.code(),
        Some(2)
    );
    assert_eq!(holzer(&["excitation", "examples/two-mass.toml", "--speed", "2000"]).status.code(), Some(2));
}

#[test]
fn damper_lowers_the_eighth_order_resonance() {
    let peak = |file: &str| {
        let v = json(&["forced", file, "--speed", "1900:2300:10", "--format", "json", "--orders", "8"]);
        let s = v["series"]
            .as_array()
            .unwrap()
            .iter()
            .find(|s| s["quantity"] == "twist" && s["at"] == "pulley-flywheel" && s["order"] == 8.0)
            .unwrap()
            .clone();
        s["values"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).fold(0.0, f64::max)
    };
    let (bare, damped) = (peak("examples/inline-four.toml"), peak("examples/inline-four-damper.toml"));
    assert!(damped < 0.5 * bare, "{damped} vs {bare}");
}

#[test]
fn simulate_csv_contract_and_seed_000_period() {
    let dir = std::env::temp_dir().join(format!("holzer-sim-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("traces.csv");
    let out = holzer(&[
        "simulate",
        "examples/two-mass.toml",
        "--output",
        csv.to_str().unwrap(),
        "--plot",
        dir.join("t.svg").to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), "time_s,twist@coupling,torque@coupling,speed@engine,speed@receiver");
    // Period from the upward zero crossings of the twist: 1.0260 ms (seed 000), to 0.05 %.
    let rows: Vec<(f64, f64)> = lines
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            (v[0], v[1])
        })
        .collect();
    let ups: Vec<f64> = rows
        .windows(2)
        .filter(|w| w[0].1 < 0.0 && w[1].1 >= 0.0)
        .map(|w| w[0].0 + (w[1].0 - w[0].0) * (-w[0].1) / (w[1].1 - w[0].1))
        .collect();
    let period = (ups[ups.len() - 1] - ups[0]) / (ups.len() - 1) as f64;
    assert!((period - 1.0260e-3).abs() < 0.0005 * 1.0260e-3, "{period}");
    // Bad input: unknown place, step larger than duration.
    assert_eq!(holzer(&["simulate", "examples/two-mass.toml", "--record", "torque@nowhere"]).status.code(), Some(2));
    assert_eq!(
        holzer(&["simulate", "examples/two-mass.toml", "--step", "1 s", "--duration", "1 ms"]).status.code(),
        Some(2)
    );
    assert_eq!(holzer(&["simulate", "examples/cold-test.toml"]).status.code(), Some(2));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn readme_model_snippet_is_a_valid_model() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let start = readme.find("```toml\n").expect("a toml block") + 8;
    let end = start + readme[start..].find("```").unwrap();
    let model = holzer_model(&readme[start..end]);
    assert!(model.contains("valid"), "{model}");
}

fn holzer_model(text: &str) -> String {
    let path = std::env::temp_dir().join(format!("holzer-readme-{}.toml", std::process::id()));
    std::fs::write(&path, text).unwrap();
    let out = holzer(&["check", path.to_str().unwrap()]);
    std::fs::remove_file(&path).ok();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8_lossy(&out.stdout).into_owned()
}

#[test]
fn piped_output_still_writes_files() {
    // A reader that goes away (`| head`) must not cost the plot: files are written, exit 0.
    use std::io::Read;
    use std::process::Stdio;
    let dir = std::env::temp_dir().join(format!("holzer-pipe-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let plot = dir.join("c.svg");
    let mut child = Command::new(env!("CARGO_BIN_EXE_holzer"))
        .args(["campbell", "examples/cold-test.toml", "--format", "csv", "--plot", plot.to_str().unwrap()])
        .current_dir(root())
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut first = [0u8; 8];
    child.stdout.take().unwrap().read_exact(&mut first).unwrap();
    // stdout is dropped here: the pipe is closed.
    let status = child.wait().unwrap();
    assert!(status.success());
    assert!(plot.exists());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn seed_000_engine_study_records_engine_and_coupling_torque() {
    // Mean engine torque of a four-stroke single cylinder: imep V_s / (4 pi) = 8e5 * (pi/4 0.05^2 0.05) / (4 pi).
    let v = json(&["simulate", "examples/two-mass-engine.toml", "--format", "json"]);
    let series = v["series"].as_array().unwrap();
    let mean = |q: &str, at: &str| {
        let s = series.iter().find(|s| s["quantity"] == q && s["at"] == at).unwrap();
        let vals: Vec<f64> = s["values"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
        // The run covers exactly two cycles: the trapezoid mean of the samples is the cycle mean.
        vals.iter().sum::<f64>() / vals.len() as f64
    };
    let want = 8e5 * (std::f64::consts::PI / 4.0 * 0.05f64.powi(2) * 0.05) / (4.0 * std::f64::consts::PI);
    assert!((mean("applied", "engine") - want).abs() < 0.01 * want);
    // In the mean the shaft passes the engine torque on (its vibration averages out over the cycles).
    assert!((mean("torque", "coupling") - want).abs() < 0.02 * want);
    // The paper's figures 6 and 7: the meter's torque departs from the engine torque by the shaft's
    // vibration at its natural frequency (sqrt(k / J1) = 1.58 kHz, undamped: ~20 % RMS of the engine torque);
    // the 10 N m s/rad damper (zeta = c / (2 sqrt(k J1)) = 0.5) brings them together.
    let relative = |v: &serde_json::Value| {
        let c = &v["comparisons"][0];
        assert_eq!(c["reference"], "applied@engine");
        assert_eq!(c["other"], "torque@coupling");
        c["relative"].as_f64().unwrap()
    };
    let damped = json(&["simulate", "examples/two-mass-engine-damped.toml", "--format", "json"]);
    let (r0, r1) = (relative(&v), relative(&damped));
    assert!(r0 > 0.1 && r1 < 0.03 && r1 < r0 / 5.0, "RMS differences {r0} undamped, {r1} damped");
    // The command-line comparison and the overlay plot.
    let dir = std::env::temp_dir().join(format!("holzer-compare-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let plot = dir.join("fig6.svg");
    let out = holzer(&[
        "simulate",
        "examples/two-mass-engine.toml",
        "--compare",
        "applied@engine,torque@coupling",
        "--compare-from",
        "40 ms",
        "--crank-angle",
        "engine",
        "--output",
        dir.join("t.csv").to_str().unwrap(),
        "--plot",
        plot.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("rms difference") && text.contains("applied@engine"), "{text}");
    let svg = std::fs::read_to_string(&plot).unwrap();
    assert!(svg.contains("crank angle, deg"));
    let csv = std::fs::read_to_string(dir.join("t.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(header.starts_with("time_s,") && header.ends_with(",crank_angle_deg"), "{header}");
    // Two four-stroke cycles: 1440 degrees of crank angle at the end.
    let last: f64 = csv.lines().last().unwrap().rsplit(',').next().unwrap().parse().unwrap();
    assert!((last - 1440.0).abs() < 5.0, "crank angle at the end {last}");
    let bad = holzer(&["simulate", "examples/two-mass-engine.toml", "--compare", "applied@engine,torque@nowhere"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("torque@nowhere"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn every_example_runs_every_command_that_applies() {
    // What .ci/run does, so that a new example that lacks, say, a speed range fails here first.
    for entry in std::fs::read_dir(root().join("examples")).unwrap() {
        let path = entry.unwrap().path();
        // Hidden files are other tests' temporary copies (removed while this runs), not examples; the
        // glob examples/*.toml of .ci/run skips them too.
        let hidden = path.file_name().is_some_and(|n| n.to_string_lossy().starts_with('.'));
        if hidden || path.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        let p = path.to_str().unwrap();
        let has = |header: &str| text.lines().any(|l| l.trim_start().starts_with(header));
        let mut commands: Vec<Vec<&str>> = vec![vec!["modes", p], vec!["campbell", p]];
        if has("[engine]") || has("[[excitation]]") {
            commands.push(vec!["forced", p]);
        }
        if has("[engine]") {
            commands.push(vec!["excitation", p, "--speed", "2000"]);
        }
        if has("[simulation]") {
            commands.push(vec!["simulate", p]);
        }
        for args in commands {
            let out = holzer(&args);
            assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
        }
    }
}

#[test]
fn plausibility_warnings_and_strict() {
    let dir = std::env::temp_dir().join(format!("holzer-strict-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(root().join("examples/two-mass-engine.toml")).unwrap();
    let bad = regex_free_replace(&text, "bore = \"", "bore = 82 # ");
    let path = dir.join("bore.toml");
    std::fs::write(&path, bad).unwrap();
    let p = path.to_str().unwrap();
    let out = holzer(&["check", p]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "a warning does not stop the run: {err}");
    assert!(
        err.contains("warning:") && err.contains("field 'bore'") && err.contains("did you mean \"82 mm\""),
        "{err}"
    );
    let out = holzer(&["check", p, "--strict"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("error:") && err.contains("with --strict"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `text` with the first `from` replaced by `to`.
fn regex_free_replace(text: &str, from: &str, to: &str) -> String {
    assert!(text.contains(from), "the example has no {from:?}");
    text.replacen(from, to, 1)
}

#[test]
fn a_record_list_keeps_the_files_comparison() {
    // two-mass-engine.toml compares applied@engine with torque@coupling; --record names neither.
    let v = json(&[
        "simulate",
        "examples/two-mass-engine.toml",
        "--duration",
        "50 ms",
        "--record",
        "angle@engine",
        "--format",
        "json",
    ]);
    let names: Vec<String> = v["series"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| format!("{}@{}", s["quantity"].as_str().unwrap(), s["at"].as_str().unwrap()))
        .collect();
    assert_eq!(names, ["angle@engine", "applied@engine", "torque@coupling"]);
}

#[test]
fn a_run_at_rest_says_so_and_initial_speed_sets_it_turning() {
    let args = ["simulate", "examples/cold-test.toml", "--duration", "5 ms", "--step", "20 us", "--format", "json"];
    let v = json(&args);
    let notes = v["notes"].as_array().unwrap();
    assert!(notes.iter().any(|n| n.as_str().unwrap().contains("starts at rest")), "{notes:?}");
    let mut turning = args.to_vec();
    turning.extend(["--initial-speed", "1500"]);
    let v = json(&turning);
    assert!(!v["notes"].as_array().unwrap().iter().any(|n| n.as_str().unwrap().contains("starts at rest")));
    let speed =
        v["series"].as_array().unwrap().iter().find(|s| s["quantity"] == "speed" && s["at"] == "motor").unwrap();
    let w0 = speed["values"][0].as_f64().unwrap();
    assert!((w0 - 1500.0 * std::f64::consts::PI / 30.0).abs() < 1e-9, "{w0}");
}

/// `holzer bearings`: the contract's JSON keys (arrays aligned with the speeds), one speed adds each cycle,
/// plots over speed and at one speed, a model without bearings is refused (issue 11).
#[test]
fn bearings_contract() {
    let v = json(&["bearings", "examples/inline-four.toml", "--speed", "1100:2400:100", "--format", "json"]);
    let speeds = v["speeds_rpm"].as_array().unwrap().len();
    assert_eq!(speeds, 14);
    assert!(v["method"].as_str().unwrap().contains("short"));
    assert!(v["notes"].is_array());
    let b = &v["bearings"][0];
    assert_eq!(b["name"], "mb1");
    for key in ["max_relative_eccentricity", "min_film_thickness_m", "max_load_n", "mean_load_n", "peak_pressure_pa"] {
        assert_eq!(b[key].as_array().unwrap().len(), speeds, "{key}");
    }
    assert!(b.get("cycle").is_none());
    let one = json(&["bearings", "examples/inline-four.toml", "--speed", "2200", "--format", "json"]);
    let c = &one["bearings"][2]["cycle"][0];
    let n = c["crank_angle_deg"].as_array().unwrap().len();
    for key in ["load_x_n", "load_y_n", "relative_eccentricity", "orbit_x", "orbit_y"] {
        assert_eq!(c[key].as_array().unwrap().len(), n, "{key}");
    }
    let dir = std::env::temp_dir().join(format!("holzer-cli-bearings-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (speed, name) in [("1100:2400:100", "e.svg"), ("2200", "o.png")] {
        let path = dir.join(name);
        let out =
            holzer(&["bearings", "examples/inline-four.toml", "--speed", speed, "--plot", path.to_str().unwrap()]);
        assert!(out.status.success() && path.exists(), "{}", String::from_utf8_lossy(&out.stderr));
    }
    std::fs::remove_dir_all(&dir).ok();
    let out = holzer(&["bearings", "examples/two-mass-engine.toml", "--speed", "2000"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("[[main_bearing]]"));
}

#[test]
fn crankshaft_contract() {
    let model = "examples/virtual-engine-i4.toml";
    // Coupled modes carry direction_energy (shares summing to 1) and kind.
    let v = json(&["modes", model, "--modes", "8", "--format", "json"]);
    for m in v["modes"].as_array().unwrap() {
        let d = &m["direction_energy"];
        let sum: f64 = ["torsion", "bending", "axial"].iter().map(|k| d[k].as_f64().unwrap()).sum();
        assert!((sum - 1.0).abs() < 1e-9, "{m}");
        assert!(["torsion", "bending", "axial"].contains(&m["kind"].as_str().unwrap()));
        assert!(m["shape"]["crank:pin1"].is_number());
    }
    let chain = json(&["modes", model, "--modes", "8", "--torsional", "--format", "json"]);
    assert!(chain["modes"][1].get("kind").is_none());
    // Campbell keeps the kind asked for.
    let c = json(&["campbell", model, "--kind", "axial", "--speed", "1100:2400", "--format", "json"]);
    let modes = c["modes"].as_array().unwrap();
    assert!(!modes.is_empty() && modes.iter().all(|m| m["kind"] == "axial"));
    // check: the throw stiffness three ways.
    let k = json(&["check", model, "--format", "json"]);
    let t = &k["crankshaft"]["throws"][0];
    assert_eq!(t["name"], "crank:throw1");
    for key in ["frame", "carter", "ker_wilson"] {
        assert!(t[key].as_f64().unwrap() > 1e5, "{key}");
    }
    // forced: the 3D places beside the torsional ones; the chain has none of them.
    let f = json(&["forced", model, "--speed", "1100:2400:650", "--format", "json"]);
    let series = f["series"].as_array().unwrap();
    for (q, at, unit) in [
        ("axial", "pulley", "m"),
        ("bending", "crank:pin2", "m"),
        ("force", "mb3", "N"),
        ("force_x", "mb3", "N"),
        ("force_y", "mb1", "N"),
        ("twist", "pulley-flywheel", "rad"),
    ] {
        let s = series.iter().find(|s| s["quantity"] == q && s["at"] == at && s["order"] == "synthesis");
        let s = s.unwrap_or_else(|| panic!("{q}@{at}"));
        assert_eq!(s["unit"], unit);
        assert_eq!(s["values"].as_array().unwrap().len(), 3);
    }
    let t = json(&["forced", model, "--speed", "1100:2400:650", "--torsional", "--format", "json"]);
    assert!(t["series"].as_array().unwrap().iter().all(|s| s["quantity"] != "axial"));
}

#[test]
fn bearing_table_contract_and_reuse() {
    // `holzer bearing-table` writes the impedance table of a bearing's L/D; a [[main_bearing]] with
    // model = "table" and that file gives exactly what the table built on the fly gives.
    let dir = std::env::temp_dir().join(format!("holzer-table-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("mb3.json");
    let model = "examples/virtual-engine-i4.toml";
    let out = holzer(&["bearing-table", model, "--bearing", "mb3", "--output", file.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let t: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
    assert!((t["l_over_d"].as_f64().unwrap() - 28.0 / 85.0).abs() < 1e-12);
    assert_eq!(t["eccentricity"].as_array().unwrap().len(), 50);
    assert_eq!(t["squeeze_angle"].as_array().unwrap().len(), 36);
    assert_eq!(t["k"].as_array().unwrap().len(), 50);
    assert_eq!(t["k"][0].as_array().unwrap().len(), 36);
    // The model with the file: every bearing on the table model, mb3 reading it.
    let text = std::fs::read_to_string(root().join(model))
        .unwrap()
        .replace("name = \"mb3\"", &format!("name = \"mb3\"\nmodel = \"table\"\ntable = {:?}", file.to_str().unwrap()));
    let copy = root().join("examples").join(format!(".table-test-{}.toml", std::process::id()));
    std::fs::write(&copy, text).unwrap();
    let with_file = json(&["bearings", copy.to_str().unwrap(), "--speed", "1800:2200:200", "--format", "json"]);
    let built = json(&["bearings", model, "--speed", "1800:2200:200", "--model", "table", "--format", "json"]);
    std::fs::remove_file(&copy).ok();
    let mb3 =
        |r: &serde_json::Value| r["bearings"].as_array().unwrap().iter().find(|b| b["name"] == "mb3").unwrap().clone();
    assert_eq!(mb3(&with_file)["max_relative_eccentricity"], mb3(&built)["max_relative_eccentricity"]);
    assert_eq!(mb3(&with_file)["peak_pressure_pa"], mb3(&built)["peak_pressure_pa"]);
    assert!(built["method"].as_str().unwrap().contains("FD Reynolds"));
    // Bad requests: an unknown bearing, a non-JSON output.
    let out = holzer(&["bearing-table", model, "--bearing", "mb9", "--output", file.to_str().unwrap()]);
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("mb1, mb2"));
    let out = holzer(&["bearing-table", model, "--bearing", "mb1", "--output", "t.csv"]);
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains(".json"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn simulate_on_oil_films_records_the_eccentricity() {
    // `--main-bearings film` runs the 3D frame on the [[main_bearing]] films; the journals' relative
    // eccentricity is a place of the run.
    let model = "examples/virtual-engine-i4.toml";
    let args = ["simulate", model, "--duration", "20 ms", "--main-bearings", "film", "--format", "json"];
    let t = json(&[&args[..], &["--record", "eccentricity@mb3", "--record", "force_y@mb3"]].concat());
    let series = t["series"].as_array().unwrap();
    let e = series.iter().find(|s| s["quantity"] == "eccentricity" && s["at"] == "mb3").expect("eccentricity@mb3");
    let values: Vec<f64> = e["values"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    assert!(values.iter().all(|v| (0.0..1.0).contains(v)) && values.last().unwrap() > &0.05, "{:?}", &values[..3]);
    // Without films there is no eccentricity to record.
    let out = holzer(&["simulate", model, "--duration", "5 ms", "--record", "eccentricity@mb3"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("eccentricity"), "{}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn compare_json_contract() {
    // `holzer compare MODEL --measured FILE`: {"modes": [{"measured", "model", "error_percent", "mac"}],
    // "orders": [...]}.
    let dir = std::env::temp_dir().join(format!("holzer-compare-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("measured.csv");
    std::fs::write(&file, "mode,frequency_hz\n1,50\n2,120\n").unwrap();
    let c = json(&["compare", "examples/cold-test.toml", "--measured", file.to_str().unwrap(), "--format", "json"]);
    let modes = c["modes"].as_array().unwrap();
    assert_eq!(modes.len(), 2);
    for m in modes {
        for key in ["measured", "model", "error_percent"] {
            assert!(m[key].is_number(), "{key}: {m}");
        }
    }
    assert!(c["orders"].is_array());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn calibrate_json_contract_and_the_calibrated_model() {
    // `holzer calibrate MODEL --measured FILE --vary P=LOW:HIGH --output calibrated.toml`: the fitted
    // parameters, residuals before and after, the sensitivities; the written model loads, has the
    // fitted frequencies and keeps the original's comments; the original is untouched.
    let dir = std::env::temp_dir().join(format!("holzer-calibrate-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("calibrated.toml");
    let model = root().join("examples/cold-test.toml");
    let before = std::fs::read_to_string(&model).unwrap();
    let measured = root().join("examples/data/cold-test-hammer.csv");
    let c = json(&[
        "calibrate",
        model.to_str().unwrap(),
        "--measured",
        measured.to_str().unwrap(),
        "--vary",
        "shaft.clutch.stiffness=0.7:1.3",
        "--vary",
        "shaft.spindle.stiffness=0.7:1.3",
        "--vary",
        "damping.modal_ratio=0.5:2",
        "--output",
        out.to_str().unwrap(),
        "--format",
        "json",
    ]);
    let params = c["parameters"].as_array().unwrap();
    assert_eq!(params.len(), 3);
    for key in ["initial", "value", "factor", "low", "high"] {
        assert!(params[0][key].is_number(), "{key}: {}", params[0]);
    }
    assert_eq!(params[0]["name"], "shaft.clutch.stiffness");
    assert!(c["residuals"].as_array().unwrap().iter().all(|r| r["before_percent"].is_number()));
    assert!(c["rms_after_percent"].as_f64().unwrap() < c["rms_before_percent"].as_f64().unwrap());
    assert_eq!(c["sensitivity"].as_array().unwrap().len(), 6);
    assert_eq!(std::fs::read_to_string(&model).unwrap(), before);
    let written = std::fs::read_to_string(&out).unwrap();
    assert!(written.starts_with("# Calibrated by holzer calibrate"));
    assert!(written.contains("# Cold-test driveline in the spirit of seed 001"));
    // The spindle's material became its fitted shear modulus and density; the other steel shafts stay.
    let steel = |t: &str| t.matches("material = \"steel\"").count();
    assert_eq!(steel(&written) + 1, steel(&before));
    assert!(written.contains("shear_modulus = "));
    let m = json(&["modes", out.to_str().unwrap(), "--format", "json"]);
    let f1 = m["modes"][1]["frequency_hz"].as_f64().unwrap();
    let after = c["residuals"][0]["after_hz"].as_f64().unwrap();
    assert!((f1 / after - 1.0).abs() < 1e-8, "{f1} vs {after}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn calibrate_bad_requests_exit_2_with_the_reason() {
    let model = root().join("examples/cold-test.toml");
    let measured = root().join("examples/data/cold-test-hammer.csv");
    for (vary, expect) in [
        ("shaft.nope.stiffness=0.5:2", "no shaft 'nope'"),
        ("shaft.clutch.colour=0.5:2", "has no field 'colour'"),
        ("shaft.clutch.stiffness=1.2:2", "0 < LOW < 1 < HIGH"),
        ("shaft.clutch.stiffness=2:1", "LOW must be below HIGH"),
        ("shaft.clutch.stiffness", "expected NAME=LOW:HIGH"),
        ("shaft.clutch.stiffness=N(1, 0.1)", "needs a range"),
    ] {
        let o =
            holzer(&["calibrate", model.to_str().unwrap(), "--measured", measured.to_str().unwrap(), "--vary", vary]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{vary}: {err}");
        assert!(err.contains(expect), "{vary}: {err}");
    }
}

#[test]
fn compare_reads_what_holzer_orders_writes() {
    // simulate -> orders --output -> compare: the order file feeds straight back; JSON "orders" has one
    // entry per signal and order with the contract's fields, and --plot overlays them. (The simulation
    // drives the receiver at constant speed, the forced response is free-free: their amplitudes differ,
    // which is what the comparison is for.)
    let dir = std::env::temp_dir().join(format!("holzer-compare-orders-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (traces, orders, plot) = (dir.join("traces.csv"), dir.join("orders.csv"), dir.join("cmp.svg"));
    let model = root().join("examples/two-mass-engine.toml");
    let m = model.to_str().unwrap();
    assert!(holzer(&["simulate", m, "--output", traces.to_str().unwrap()]).status.success());
    let o = holzer(&[
        "orders",
        traces.to_str().unwrap(),
        "--speed-column",
        "speed@engine",
        "--signal",
        "torque@coupling",
        "--orders",
        "1,2",
        "--output",
        orders.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let c = json(&[
        "compare",
        m,
        "--measured",
        orders.to_str().unwrap(),
        "--plot",
        plot.to_str().unwrap(),
        "--format",
        "json",
    ]);
    let list = c["orders"].as_array().unwrap();
    assert_eq!(list.len(), 2);
    for o in list {
        assert_eq!(o["signal"], "torque@coupling");
        for key in [
            "order",
            "measured_peak",
            "measured_peak_speed_rpm",
            "model_peak",
            "model_peak_speed_rpm",
            "rms_difference",
        ] {
            assert!(o[key].is_number(), "{key}: {o}");
        }
        assert_eq!(o["speeds_rpm"].as_array().unwrap().len(), o["model"].as_array().unwrap().len());
    }
    assert!(c["modes"].as_array().unwrap().is_empty());
    assert!(std::fs::read_to_string(&plot).unwrap().contains("</svg>"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn compare_refuses_an_order_file_with_a_place_the_model_lacks() {
    let dir = std::env::temp_dir().join(format!("holzer-compare-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("orders.csv");
    std::fs::write(&file, "signal,speed_rpm,order,amplitude\ntorque@nope,1500,2,10\n").unwrap();
    let model = root().join("examples/inline-four.toml");
    let o = holzer(&["compare", model.to_str().unwrap(), "--measured", file.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("torque@nope") && err.contains("orders.csv"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn study_csv_contract_and_shards() {
    // `holzer study`: CSV columns variant, each --vary name (SI values), mode<k>_hz, peak:<q>:<place>,
    // peak_speed_rpm:<q>:<place>, error; two shards concatenate to the whole study's rows.
    let dir = std::env::temp_dir().join(format!("holzer-study-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let model = root().join("examples/cold-test.toml");
    let m = model.to_str().unwrap();
    let run = |shard: Option<&str>, file: &str| -> String {
        let out = dir.join(file);
        let mut args = vec![
            "study",
            m,
            "--vary",
            "shaft.clutch.stiffness=0.9:1.1",
            "--samples",
            "6",
            "--peak",
            "twist:crank_nose",
            "--speed",
            "500:3000:250",
            "--output",
            out.to_str().unwrap(),
        ];
        if let Some(s) = shard {
            args.extend(["--shard", s]);
        }
        let o = holzer(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        std::fs::read_to_string(out).unwrap()
    };
    let all = run(None, "all.csv");
    let header: Vec<&str> = all.lines().next().unwrap().split(',').collect();
    assert_eq!(header[0], "variant");
    assert_eq!(header[1], "shaft.clutch.stiffness");
    assert_eq!(header[2], "mode0_hz");
    assert_eq!(header[20], "mode18_hz");
    assert_eq!(&header[21..], ["peak:twist:crank_nose", "peak_speed_rpm:twist:crank_nose", "error"]);
    assert_eq!(all.lines().count(), 7);
    let (a, b) = (run(Some("1/2"), "a.csv"), run(Some("2/2"), "b.csv"));
    let joined: Vec<&str> = a.lines().chain(b.lines().skip(1)).collect();
    assert_eq!(joined, all.lines().collect::<Vec<_>>());
    let o = holzer(&["study", m, "--vary", "shaft.clutch.stiffness=0.9:1.1", "--shard", "3/2"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--shard '3/2'"));
    // --plot draws the histograms and scatters (on 2 threads, as --threads asks); a plot must be .svg or
    // .png, checked before anything runs; a study whose every variant failed has nothing to draw.
    let plot = dir.join("study.svg");
    let vary = ["--vary", "shaft.clutch.stiffness=0.9:1.1", "--samples", "8"];
    let o = holzer(&[&["study", m, "--threads", "2", "--plot", plot.to_str().unwrap()][..], &vary[..]].concat());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let svg = std::fs::read_to_string(&plot).unwrap();
    assert!(svg.contains("mode1_hz") && svg.contains("rank correlation"), "{}", &svg[..200.min(svg.len())]);
    let o = holzer(&[&["study", m, "--plot", "study.pdf"][..], &vary[..]].concat());
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains(".svg or .png"));
    let o = holzer(&["study", m, "--vary", "shaft.clutch.stiffness=0,0", "--plot", plot.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("nothing to draw"));
    std::fs::remove_dir_all(&dir).ok();
}
