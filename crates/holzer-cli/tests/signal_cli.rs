//! `holzer orders` and `holzer reconstruct`: JSON and CSV contracts, against independent results (the engine
//! excitation, the Campbell diagram), and bad CSV input named by file, line and column.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

mod common;

use common::{holzer, json, root};

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("holzer-signal-cli-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Fails with exit code 2 and a message containing every one of `parts`.
fn fails_with(args: &[&str], parts: &[&str]) {
    let out = holzer(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    for p in parts {
        assert!(err.contains(p), "{args:?}: '{p}' not in: {err}");
    }
}

/// The engine torque recorded by `holzer simulate` (receiver held at 3000 rpm, so the engine turns at 3000
/// rpm within 0.3 %) analysed by `holzer orders` on the recorded crank angle has the orders and phases of
/// `holzer excitation` at 3000 rpm.
#[test]
fn orders_of_a_simulated_engine_torque_match_the_excitation() {
    let d = dir("sim");
    let traces = d.join("traces.csv");
    let out = holzer(&[
        "simulate",
        "examples/two-mass-engine.toml",
        "--record",
        "applied@engine",
        "--record",
        "angle@engine",
        "--record",
        "torque@coupling",
        "--duration",
        "170 ms",
        "--output",
        s(&traces),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v = json(&["orders", s(&traces), "--angle", "angle@engine", "--signal", "applied@engine", "--format", "json"]);
    assert_eq!(v["cycle_revolutions"], 2.0);
    assert_eq!(v["cycles"], 4);
    assert_eq!(v["angle_from"], "angle@engine");
    let sig = &v["signals"][0];
    assert_eq!(sig["column"], "applied@engine");
    let ex = json(&["excitation", "examples/two-mass-engine.toml", "--speed", "3000", "--format", "json"]);
    let mean = sig["average"]["mean"].as_f64().unwrap();
    let m = ex["mean_torque_nm"].as_f64().unwrap();
    assert!((mean - m).abs() < 2e-3 * m, "{mean} vs {m}");
    let orders = sig["average"]["orders"].as_array().unwrap();
    for o in ex["orders"].as_array().unwrap().iter().take(12) {
        let q = o["order"].as_f64().unwrap();
        let i = orders.iter().position(|x| (x.as_f64().unwrap() - q).abs() < 1e-9).unwrap();
        let (a, b) = (sig["average"]["amplitude"][i].as_f64().unwrap(), o["engine_amplitude_nm"].as_f64().unwrap());
        assert!((a - b).abs() < 5e-3 * b + 1e-3, "order {q}: {a} vs {b}");
        let (p, r) = (sig["average"]["phase_deg"][i].as_f64().unwrap(), o["phase_deg"].as_f64().unwrap());
        let dp = (p - r).rem_euclid(360.0).min((r - p).rem_euclid(360.0));
        assert!(dp < 0.5, "order {q}: phase {p} vs {r}");
    }
    // Defaults: every column but the time and the angle; the table names them.
    let out = holzer(&["orders", s(&traces), "--angle", "angle@engine"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("applied@engine: mean") && text.contains("torque@coupling: mean"), "{text}");
    assert!(!text.contains("angle@engine: mean"));
    // The same from the speed: `--speed` integrates it.
    let out = holzer(&[
        "simulate",
        "examples/two-mass-engine.toml",
        "--record",
        "applied@engine",
        "--record",
        "torque@coupling",
        "--record",
        "speed@engine",
        "--duration",
        "170 ms",
        "--output",
        s(&traces),
    ]);
    assert!(out.status.success());
    let w = json(&["orders", s(&traces), "--speed", "speed@engine", "--signal", "applied@engine", "--format", "json"]);
    let a = &w["signals"][0]["average"]["amplitude"];
    for i in 0..12 {
        let (x, y) = (a[i].as_f64().unwrap(), sig["average"]["amplitude"][i].as_f64().unwrap());
        assert!((x - y).abs() < 1e-3 * y + 1e-6, "order {}: {x} vs {y}", i + 1);
    }
    std::fs::remove_dir_all(&d).ok();
}

/// Writes a synthetic run-up (1000 -> 3000 rpm in 20 s) whose 8th order has a resonance at 300 Hz: angle in
/// degrees, speed in rpm, the signal, and encoder pulses (60 teeth) in a second file.
fn synthetic_run_up(d: &Path) -> (PathBuf, PathBuf, f64) {
    let (w0, rate, duration) = (1000.0 * PI / 30.0, 2000.0 * PI / 30.0 / 20.0, 20.0);
    let (wn, zeta) = (2.0 * PI * 300.0, 0.05);
    let amp = |w: f64| {
        let r = 8.0 * w / wn;
        1.0 / ((1.0 - r * r).powi(2) + (2.0 * zeta * r).powi(2)).sqrt()
    };
    let mut text = String::from("time_s,crank_deg,speed_rpm,x\n");
    let dt = 2e-4;
    for i in 0..=(duration / dt) as usize {
        let t = i as f64 * dt;
        let th = w0 * t + 0.5 * rate * t * t;
        let w = w0 + rate * t;
        let x = amp(w) * (8.0 * th).cos() + 0.3 * (2.0 * th).cos();
        text.push_str(&format!("{t},{},{},{x}\n", th.to_degrees(), w * 30.0 / PI));
    }
    let traces = d.join("run-up.csv");
    std::fs::write(&traces, text).unwrap();
    // Pulses: theta(t) = 2 pi k / 60 solved exactly for the quadratic angle.
    let mut p = String::from("pulse_s\n");
    for k in 0.. {
        let th = 2.0 * PI * k as f64 / 60.0;
        let t = (-w0 + (w0 * w0 + 2.0 * rate * th).sqrt()) / rate;
        if t > duration {
            break;
        }
        p.push_str(&format!("{t}\n"));
    }
    let pulses = d.join("pulses.csv");
    std::fs::write(&pulses, p).unwrap();
    (traces, pulses, 60.0 * 300.0 / 8.0 * (1.0 - 2.0 * zeta * zeta).sqrt())
}

#[test]
fn order_tracking_of_a_run_up_from_angle_speed_or_encoder() {
    let d = dir("runup");
    let (traces, pulses, peak_rpm) = synthetic_run_up(&d);
    let t = s(&traces);
    let sources: [&[&str]; 3] = [
        &["--angle", "crank_deg", "--angle-unit", "deg"],
        &["--speed", "speed_rpm", "--speed-unit", "rpm"],
        &["--pulses", s(&pulses), "--teeth", "60"],
    ];
    for src in sources {
        let mut args = vec!["orders", t, "--signal", "x", "--orders", "2,8", "--format", "json"];
        args.extend_from_slice(src);
        let v = json(&args);
        let tr = &v["signals"][0]["tracking"];
        let speeds: Vec<f64> = tr["speed_rpm"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
        let a8: Vec<f64> =
            tr["tracks"][1]["amplitude"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
        assert_eq!(tr["tracks"][1]["order"], 8.0);
        let i = (0..a8.len()).max_by(|&i, &j| a8[i].total_cmp(&a8[j])).unwrap();
        // One cycle spans 5.3 rpm at the peak.
        assert!((speeds[i] - peak_rpm).abs() < 5.3, "{src:?}: peak at {} rpm", speeds[i]);
        assert!((a8[i] - 10.0).abs() < 0.05, "{src:?}: {}", a8[i]);
        // The map holds every window once.
        let map = &v["signals"][0]["map"];
        let count: u64 = map["windows"].as_array().unwrap().iter().map(|c| c.as_u64().unwrap()).sum();
        assert_eq!(count as usize, speeds.len());
    }
    // CSV: one row per window and order; the plot files.
    let out = holzer(&[
        "orders",
        t,
        "--signal",
        "x",
        "--angle",
        "crank_deg",
        "--angle-unit",
        "deg",
        "--orders",
        "8",
        "--format",
        "csv",
    ]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "signal,window,first_cycle,start_time_s,end_time_s,speed_rad_s,speed_rpm,mean,peak_to_peak,order,amplitude,phase_deg"
    );
    let rows: Vec<&str> = lines.collect();
    assert!(rows.len() > 300 && rows.iter().all(|r| r.split(',').count() == 12 && r.starts_with("x,")));
    for (name, kind) in [("map.svg", "map"), ("map.png", "map"), ("track.svg", "tracking"), ("spec.svg", "spectrum")] {
        let path = d.join(name);
        let out = holzer(&[
            "orders",
            t,
            "--angle",
            "crank_deg",
            "--angle-unit",
            "deg",
            "--orders",
            "2,8",
            "--plot",
            s(&path),
            "--plot-kind",
            kind,
        ]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let bytes = std::fs::read(&path).unwrap();
        assert!(bytes.len() > 5000, "{name}");
    }
    let out_json = d.join("result.json");
    let out = holzer(&["orders", t, "--angle", "crank_deg", "--angle-unit", "deg", "--output", s(&out_json)]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&out_json).unwrap()).unwrap();
    assert!(v["signals"][0]["map"]["amplitude"].as_array().unwrap().len() > 10);
    std::fs::remove_dir_all(&d).ok();
}

/// Writes `text` to a file and returns its path.
fn file(d: &Path, name: &str, text: &str) -> PathBuf {
    let p = d.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn bad_csv_input_names_the_file_line_and_column() {
    let d = dir("bad");
    let good = "time_s,angle@x,y\n0,0,1\n0.1,1,2\n0.2,2,3\n";
    let ok = file(&d, "ok.csv", good);
    fails_with(&["orders", s(&ok), "--angle", "angle@x", "--signal", "nope"], &["ok.csv:1: no column 'nope'", "'y'"]);
    fails_with(&["orders", s(&ok), "--angle", "angle@z"], &["no column 'angle@z'"]);
    fails_with(&["orders", s(&ok)], &["give the crank angle", "angle@x"]);
    let p = file(&d, "notime.csv", "t,angle@x,y\n0,0,1\n1,1,2\n");
    fails_with(&["orders", s(&p), "--angle", "angle@x"], &["notime.csv:1: no column 'time_s'", "'t'"]);
    let p = file(&d, "mono.csv", "time_s,angle@x,y\n0,0,1\n0.1,1,2\n0.1,2,3\n0.3,3,4\n");
    fails_with(
        &["orders", s(&p), "--angle", "angle@x"],
        &["mono.csv:4: column 1 'time_s'", "not later than 0.1 on line 3"],
    );
    let p = file(&d, "nan.csv", "time_s,angle@x,y\n0,0,1\n0.1,1,NaN\n");
    fails_with(&["orders", s(&p), "--angle", "angle@x"], &["nan.csv:3: column 3 'y'", "'NaN' is not a finite number"]);
    let p = file(&d, "text.csv", "time_s,angle@x,y\n0,0,1\n0.1,abc,2\n");
    fails_with(&["orders", s(&p), "--angle", "angle@x"], &["text.csv:3: column 2 'angle@x'", "'abc' is not a number"]);
    let p = file(&d, "empty.csv", "time_s,angle@x,y\n0,0,1\n0.1,,2\n");
    fails_with(&["orders", s(&p), "--angle", "angle@x"], &["empty.csv:3: column 2", "missing"]);
    let p = file(&d, "short.csv", "time_s,angle@x,y\n0,0,1\n0.1,1\n");
    fails_with(&["orders", s(&p), "--angle", "angle@x"], &["short.csv:3:", "2 fields", "3 columns"]);
    // The angle must increase: the library's sample index comes back as the file line.
    let p = file(&d, "back.csv", "time_s,angle@x,y\n0,0,1\n0.1,1,2\n0.2,0.5,3\n0.3,3,4\n");
    fails_with(&["orders", s(&p), "--angle", "angle@x"], &["back.csv", "angle", "line 4"]);
    fails_with(&["orders", s(&ok), "--angle", "angle@x"], &["no complete cycle"]);
    fails_with(&["orders", "nowhere.csv", "--angle", "a"], &["cannot read 'nowhere.csv'"]);
    fails_with(
        &["orders", s(&ok), "--angle", "angle@x", "--output", s(&d.join("x.txt"))],
        &["must end in .json or .csv"],
    );
    std::fs::remove_dir_all(&d).ok();
}

/// `holzer reconstruct` on a simulated measurement: the mean and orders of the recovered engine torque are
/// those of `holzer excitation`; the series goes to a CSV file.
#[test]
fn reconstruct_recovers_the_engine_torque_of_a_simulation() {
    let d = dir("rec");
    let traces = d.join("m.csv");
    let out = holzer(&[
        "simulate",
        "examples/two-mass-engine-damped.toml",
        "--record",
        "applied@engine",
        "--record",
        "torque@coupling",
        "--record",
        "speed@engine",
        "--record",
        "speed@receiver",
        "--duration",
        "170 ms",
        "--output",
        s(&traces),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let model = "examples/two-mass-engine-damped.toml";
    let base = [
        "reconstruct",
        model,
        s(&traces),
        "--shaft",
        "coupling",
        "--torque",
        "torque@coupling",
        "--engine-speed",
        "speed@engine",
        "--receiver-speed",
        "speed@receiver",
    ];
    let mut args = base.to_vec();
    args.extend(["--format", "json"]);
    let v = json(&args);
    assert_eq!(v["side"]["engine_end"], "engine");
    assert_eq!(v["cycles"], 4);
    assert_eq!(v["reading"], "total");
    let fs = v["sample_rate"].as_f64().unwrap();
    assert!((v["cutoff_hz"].as_f64().unwrap() - fs / 20.0).abs() < 1e-6 * fs);
    let ex = json(&["excitation", model, "--speed", "3000", "--format", "json"]);
    let m = ex["mean_torque_nm"].as_f64().unwrap();
    let mean = v["mean_torque"].as_f64().unwrap();
    assert!((mean - m).abs() < 2e-3 * m, "{mean} vs {m}");
    for o in ex["orders"].as_array().unwrap().iter().take(8) {
        let q = o["order"].as_f64().unwrap();
        let orders = v["orders"]["orders"].as_array().unwrap();
        let i = orders.iter().position(|x| (x.as_f64().unwrap() - q).abs() < 1e-9).unwrap();
        let (a, b) = (v["orders"]["amplitude"][i].as_f64().unwrap(), o["engine_amplitude_nm"].as_f64().unwrap());
        assert!((a - b).abs() < 5e-3 * b, "order {q}: {a} vs {b}");
    }
    // --output by its extension: .json holds the result as --format json prints it; another is an error
    // that writes nothing.
    let out_json = d.join("te.json");
    let mut args = base.to_vec();
    args.extend(["--output", s(&out_json)]);
    assert!(holzer(&args).status.success());
    let written: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&out_json).unwrap()).unwrap();
    assert_eq!(written["mean_torque"], v["mean_torque"]);
    let bad = d.join("te.png");
    let mut args = base.to_vec();
    args.extend(["--output", s(&bad)]);
    fails_with(&args, &["--output", "must end in .csv or .json"]);
    assert!(!bad.exists());
    // The table and the series file.
    let out_csv = d.join("te.csv");
    let mut args = base.to_vec();
    args.extend(["--output", s(&out_csv), "--cutoff", "5000", "--plot", "PLOT"]);
    let plot = d.join("te.svg");
    *args.last_mut().unwrap() = s(&plot);
    let out = holzer(&args);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("mean engine torque") && text.contains("J_e = 0.00220417 kg m^2"), "{text}");
    let series = std::fs::read_to_string(&out_csv).unwrap();
    assert!(series.starts_with("time_s,engine_torque,shaft_torque,inertia_torque,damping_torque\n"));
    assert!(series.lines().count() > 50_000);
    assert!(std::fs::metadata(&plot).unwrap().len() > 5000);
    // Bad choices.
    let mut args = base.to_vec();
    args[4] = "shaft9";
    fails_with(&args, &["unknown shaft 'shaft9'", "coupling"]);
    let mut args = base.to_vec();
    args.extend(["--cutoff", "1e9"]);
    fails_with(&args, &["--cutoff", "half the sample rate"]);
    let mut args = base.to_vec();
    args.extend(["--cutoff", "fast"]);
    fails_with(&args, &["--cutoff 'fast'"]);
    let mut args = base.to_vec();
    args[6] = "torque@elsewhere";
    fails_with(&args, &["m.csv:1: no column 'torque@elsewhere'"]);
    // An elastic reading on the damped shaft needs the receiver speed.
    let mut args = base[..9].to_vec();
    args.extend(["--reading", "elastic"]);
    fails_with(&args, &["receiver end 'receiver'"]);
    std::fs::remove_dir_all(&d).ok();
}

/// The run-up of the four-cylinder example through its crankshaft resonance (library simulation written as
/// `holzer simulate` writes its CSV) shows the resonance in `holzer orders`' tracking of the pulley speed,
/// at the critical speed of `holzer campbell`.
#[test]
fn run_up_of_the_four_cylinder_shows_the_resonance_in_holzer_orders() {
    use holzer::transient::{self, Drive, InitialState, SimulationSpec, SpeedLaw};
    let path = root().join("examples/inline-four.toml");
    let model =
        holzer::Model::from_toml(&std::fs::read_to_string(&path).unwrap(), &path.display().to_string()).unwrap();
    let system = holzer::System::new(&model, None).unwrap();
    let rpm = PI / 30.0;
    let spec = SimulationSpec {
        record: vec!["angle@pulley".into(), "speed@pulley".into()],
        initial: InitialState { speed: 1900.0 * rpm, nodes: vec![] },
        drives: vec![Drive::ideal(
            "dyno",
            SpeedLaw::Ramp { start_speed: 1900.0 * rpm, rate: 200.0 * rpm, end_speed: None },
        )],
        engine: Some(Default::default()),
        ..SimulationSpec::new(2.0, 5e-5)
    };
    let t = transient::simulate(&system, &spec).unwrap();
    let mut text = String::from("time_s,angle@pulley,speed@pulley\n");
    for (i, time) in t.time.iter().enumerate() {
        text.push_str(&format!("{time},{},{}\n", t.series[0].values[i], t.series[1].values[i]));
    }
    let d = dir("four");
    let traces = d.join("run-up.csv");
    std::fs::write(&traces, text).unwrap();
    let v = json(&["orders", s(&traces), "--angle", "angle@pulley", "--orders", "8", "--format", "json"]);
    let tr = &v["signals"][0]["tracking"];
    let speeds: Vec<f64> = tr["speed_rpm"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    let a8: Vec<f64> = tr["tracks"][0]["amplitude"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    let i = (0..a8.len()).max_by(|&i, &j| a8[i].total_cmp(&a8[j])).unwrap();
    let c =
        json(&["campbell", "examples/inline-four.toml", "--orders", "8", "--speed", "1900:2300", "--format", "json"]);
    let critical = c["critical_speeds"][0]["speed_rpm"].as_f64().unwrap();
    assert!((speeds[i] - critical).abs() < 0.03 * critical, "peak at {} rpm, critical {critical}", speeds[i]);
    assert!(a8[i] > 1.5 * a8[0] && a8[i] > 1.5 * a8[a8.len() - 1], "{a8:?}");
    std::fs::remove_dir_all(&d).ok();
}

/// A synthetic record at 3000 rpm: time, speed (rad/s), angle (rad) and a torque, `rows` rows 0.1 ms apart.
fn record(rows: usize, edit: impl Fn(usize, &mut [String; 4])) -> String {
    let w = 3000.0 * PI / 30.0;
    let mut t = String::from("time_s,speed@engine,angle@engine,torque@shaft\n");
    for i in 0..rows {
        let time = i as f64 * 1e-4;
        let mut row = [time.to_string(), w.to_string(), (w * time).to_string(), (100.0 * (w * time).sin()).to_string()];
        edit(i, &mut row);
        t.push_str(&row.join(","));
        t.push('\n');
    }
    t
}

/// Non-physical samples are refused with the line and the column before anything is allocated for them
/// (issue 15: one speed of 1e12 rad/s allocated 27 GB; one cell of 1e308 gave null amplitudes).
#[test]
fn non_physical_samples_are_refused_with_line_and_column() {
    let d = dir("extreme");
    let speed = d.join("speed.csv");
    std::fs::write(
        &speed,
        record(2000, |i, r| {
            if i == 1000 {
                r[1] = "1e12".into()
            }
        }),
    )
    .unwrap();
    fails_with(&["orders", s(&speed), "--speed-column", "speed@engine"], &[":1002:", "'speed@engine'", "1000000 rpm"]);
    let cell = d.join("cell.csv");
    std::fs::write(
        &cell,
        record(2000, |i, r| {
            if i == 500 {
                r[3] = "1e308".into()
            }
        }),
    )
    .unwrap();
    fails_with(&["orders", s(&cell), "--angle", "angle@engine"], &["line 502", "'torque@shaft'", "physical"]);
    let jump = d.join("jump.csv");
    std::fs::write(
        &jump,
        record(2000, |i, r| {
            if i >= 1000 {
                r[2] = format!("{}", 1e9 + i as f64)
            }
        }),
    )
    .unwrap();
    fails_with(&["orders", s(&jump), "--angle", "angle@engine"], &["resampled points", "line 1001", "line 1002"]);
}

/// A file of 20,000 columns is read in linear time (the columns were looked up by a scan each).
#[test]
fn many_columns_read_at_once() {
    let d = dir("wide");
    let wide = d.join("wide.csv");
    let n = 20_000;
    let mut t =
        format!("time_s,speed@engine,{}\n", (0..n).map(|i| format!("torque@c{i}")).collect::<Vec<_>>().join(","));
    for i in 0..3 {
        t.push_str(&format!("{},314.159,{}\n", i as f64 * 1e-4, vec!["1"; n].join(",")));
    }
    std::fs::write(&wide, t).unwrap();
    fails_with(&["orders", s(&wide), "--speed", "speed@engine"], &["no complete cycle"]);
}
