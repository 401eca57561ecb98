//! Output files never destroy anything: targets that are not regular files, read-only files and the
//! command's own inputs are refused and left as they were; the temporary file cannot be redirected; an
//! interrupted run leaves no temporary behind. Unix only: links, FIFOs, devices, inodes and signals.
#![cfg(unix)]

use std::os::unix::fs::{FileTypeExt, PermissionsExt};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

mod common;

use common::{holzer, json, root};

/// A fresh folder for one test.
fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("holzer-output-safety-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Runs `holzer`, which must fail with `code` and a message containing every one of `parts`.
fn fails_with(args: &[&str], code: i32, parts: &[&str]) -> Output {
    let out = holzer(args);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(code), "{args:?}: {err}");
    for p in parts {
        assert!(err.contains(p), "{args:?}: '{p}' not in: {err}");
    }
    out
}

/// The names in `d`, sorted.
fn names(d: &Path) -> Vec<String> {
    let mut v: Vec<String> =
        std::fs::read_dir(d).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    v.sort();
    v
}

/// Temporary files (`.<stem>.<...>.tmp.<ext>`) in `d`.
fn temporaries(d: &Path) -> Vec<String> {
    names(d).into_iter().filter(|n| n.contains(".tmp")).collect()
}

/// Starts `holzer` in the workspace root without waiting for it.
fn spawn(args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_holzer"))
        .args(args)
        .current_dir(root())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start holzer")
}

fn kill(child: &Child, signal: &str) {
    let ok = Command::new("kill").args([signal, &child.id().to_string()]).status().expect("run kill");
    assert!(ok.success());
}

#[test]
fn a_symbolic_link_is_refused_and_neither_it_nor_its_target_changes() {
    let d = dir("symlink");
    let real = d.join("real.csv");
    std::fs::write(&real, "keep me\n").unwrap();
    let link = d.join("link.csv");
    std::os::unix::fs::symlink("real.csv", &link).unwrap();
    let dangling = d.join("dangling.svg");
    std::os::unix::fs::symlink("nowhere.svg", &dangling).unwrap();
    fails_with(&["simulate", "examples/two-mass.toml", "--output", s(&link)], 2, &[s(&link), "symbolic link"]);
    fails_with(&["modes", "examples/two-mass.toml", "--plot", s(&dangling)], 2, &[s(&dangling), "symbolic link"]);
    assert_eq!(std::fs::read_link(&link).unwrap(), Path::new("real.csv"));
    assert_eq!(std::fs::read_link(&dangling).unwrap(), Path::new("nowhere.svg"));
    assert_eq!(std::fs::read_to_string(&real).unwrap(), "keep me\n");
    assert_eq!(names(&d), ["dangling.svg", "link.csv", "real.csv"]);
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_fifo_a_device_and_a_folder_are_refused() {
    let d = dir("special");
    let fifo = d.join("pipe.csv");
    assert!(Command::new("mkfifo").arg(&fifo).status().expect("run mkfifo").success());
    fails_with(&["simulate", "examples/two-mass.toml", "--output", s(&fifo)], 2, &[s(&fifo), "named pipe (FIFO)"]);
    assert!(std::fs::symlink_metadata(&fifo).unwrap().file_type().is_fifo(), "the FIFO stays a FIFO");
    // Every output's name needs an extension, which /dev/null lacks; the device check itself is a unit test.
    fails_with(&["simulate", "examples/two-mass.toml", "--output", "/dev/null"], 2, &["/dev/null"]);
    assert!(std::fs::metadata("/dev/null").unwrap().file_type().is_char_device());
    let sub = d.join("folder.svg");
    std::fs::create_dir(&sub).unwrap();
    fails_with(&["modes", "examples/two-mass.toml", "--plot", s(&sub)], 2, &[s(&sub), "a folder"]);
    assert!(sub.is_dir());
    assert!(temporaries(&d).is_empty());
    std::fs::remove_dir_all(&d).ok();
}

/// A read-only file is a target the file system does not let us write: exit 1, like any failed output.
#[test]
fn a_read_only_file_is_kept() {
    let d = dir("read-only");
    let file = d.join("traces.csv");
    std::fs::write(&file, "old\n").unwrap();
    std::fs::set_permissions(&file, std::fs::Permissions::from_mode(0o444)).unwrap();
    fails_with(&["simulate", "examples/two-mass.toml", "--output", s(&file)], 1, &[s(&file), "read-only"]);
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "old\n");
    assert_eq!(std::fs::metadata(&file).unwrap().permissions().mode() & 0o777, 0o444);
    assert!(temporaries(&d).is_empty());
    std::fs::remove_dir_all(&d).ok();
}

/// The old temporary name (`.<stem>.<pid>.tmp.<ext>`) was predictable: a link planted there redirected the
/// write. Now the name is random and created exclusively: the planted link is never opened.
#[test]
fn a_link_planted_at_the_old_temporary_name_has_no_effect() {
    let d = dir("planted");
    let victim = d.join("victim.txt");
    std::fs::write(&victim, "precious\n").unwrap();
    let out = d.join("t.csv");
    let mut child =
        spawn(&["simulate", "examples/two-mass.toml", "--duration", "0.3", "--step", "2 us", "--output", s(&out)]);
    // The write comes after the run (a few tenths of a second): the link is there long before.
    let planted = d.join(format!(".t.{}.tmp.csv", child.id()));
    std::os::unix::fs::symlink(&victim, &planted).unwrap();
    let status = child.wait().unwrap();
    assert!(status.success());
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious\n");
    assert_eq!(std::fs::read_link(&planted).unwrap(), victim);
    assert!(std::fs::read_to_string(&out).unwrap().starts_with("time_s,"));
    // Nothing else appeared: no file under the old scheme, no temporary left.
    let planted_name = planted.file_name().unwrap().to_string_lossy().into_owned();
    assert_eq!(names(&d), [planted_name, "t.csv".into(), "victim.txt".into()]);
    // The output has the mode a plain create gives, not a temporary file's private one.
    let plain = d.join("plain");
    std::fs::write(&plain, "").unwrap();
    let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode(&out), mode(&plain));
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn an_output_that_is_an_input_is_refused() {
    let d = dir("inputs");
    // A model file may have any name: one ending in .csv passes --output's extension check.
    let model = d.join("model.csv");
    std::fs::copy(root().join("examples/two-mass.toml"), &model).unwrap();
    let original = std::fs::read(&model).unwrap();
    fails_with(&["simulate", s(&model), "--output", s(&model)], 2, &["model file", "an input"]);
    let hard = d.join("hard.csv");
    std::fs::hard_link(&model, &hard).unwrap();
    fails_with(&["simulate", s(&model), "--output", s(&hard)], 2, &[s(&hard), "model file", s(&model)]);
    let other_path = d.join("../").join(d.file_name().unwrap()).join("model.csv");
    fails_with(&["simulate", s(&model), "--output", s(&other_path)], 2, &["model file"]);
    assert_eq!(std::fs::read(&model).unwrap(), original);
    // The pressure curves a model names.
    std::fs::copy(root().join("examples/inline-four.toml"), d.join("inline-four.toml")).unwrap();
    std::fs::create_dir(d.join("data")).unwrap();
    for f in ["diesel-105x120-1200rpm.csv", "diesel-105x120-2200rpm.csv"] {
        std::fs::copy(root().join("examples/data").join(f), d.join("data").join(f)).unwrap();
    }
    let curve = d.join("data/diesel-105x120-2200rpm.csv");
    let curve_text = std::fs::read(&curve).unwrap();
    fails_with(&["simulate", s(&d.join("inline-four.toml")), "--output", s(&curve)], 2, &["pressure curve"]);
    assert_eq!(std::fs::read(&curve).unwrap(), curve_text);
    // The load torque series a [[simulation.load]] names.
    let loaded = "[[inertia]]\nname = \"a\"\ninertia = 1\n[[inertia]]\nname = \"b\"\ninertia = 1\n[[shaft]]\n\
                  name = \"s\"\nbetween = [\"a\", \"b\"]\nstiffness = 1000\n[simulation]\nduration = 0.01\n\
                  step = 0.0001\n[[simulation.load]]\nnode = \"b\"\nfile = \"load.csv\"\n";
    std::fs::write(d.join("loaded.toml"), loaded).unwrap();
    std::fs::write(d.join("load.csv"), "time_s,torque_nm\n0,1\n1,1\n").unwrap();
    let load = d.join("load.csv");
    fails_with(&["simulate", s(&d.join("loaded.toml")), "--output", s(&load)], 2, &["load torque file"]);
    assert_eq!(std::fs::read_to_string(&load).unwrap(), "time_s,torque_nm\n0,1\n1,1\n");
    // The measured CSV of orders and reconstruct.
    let traces = d.join("traces.csv");
    let out = holzer(&["simulate", "examples/two-mass-engine-damped.toml", "--output", s(&traces)]);
    assert!(out.status.success(), "{}", stderr(&out));
    let recorded = std::fs::read(&traces).unwrap();
    fails_with(&["orders", s(&traces), "--output", s(&traces)], 2, &["traces CSV", "an input"]);
    let reconstruct = [
        "reconstruct",
        "examples/two-mass-engine-damped.toml",
        s(&traces),
        "--shaft",
        "coupling",
        "--torque",
        "torque@coupling",
        "--engine-speed",
        "speed@engine",
        "--output",
        s(&traces),
    ];
    fails_with(&reconstruct, 2, &["measured CSV", "an input"]);
    assert_eq!(std::fs::read(&traces).unwrap(), recorded);
    assert!(temporaries(&d).is_empty());
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn simulate_output_by_extension() {
    let d = dir("extension");
    let txt = d.join("x.txt");
    fails_with(
        &["simulate", "examples/two-mass.toml", "--output", s(&txt)],
        2,
        &["--output", "must end in .csv or .json"],
    );
    assert!(!txt.exists());
    let file = d.join("x.json");
    let printed = json(&["simulate", "examples/two-mass.toml", "--output", s(&file), "--format", "json"]);
    let written: serde_json::Value = serde_json::from_slice(&std::fs::read(&file).unwrap()).unwrap();
    assert_eq!(written, printed, "the file holds what --format json prints");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_plot_into_a_missing_folder_is_a_one_line_error() {
    let d = dir("missing");
    let folder = d.join("no-such-folder");
    let plot = folder.join("m.svg");
    let out = fails_with(&["modes", "examples/two-mass.toml", "--plot", s(&plot)], 1, &[]);
    let err = stderr(&out);
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains(&format!("the folder '{}' does not exist", folder.display())), "{err}");
    assert!(!folder.exists());
    std::fs::remove_dir_all(&d).ok();
}

/// Waits for `child` to end, at most `limit`.
fn wait_for(child: &mut Child, limit: Duration) -> std::process::ExitStatus {
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            return status;
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            panic!("holzer did not end within {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(2));
    }
}

/// SIGINT while a temporary file exists (the plot being drawn): the temporary is removed, exit 130. A run
/// that ends before its temporary is seen is tried again, longer.
#[test]
fn an_interrupted_write_leaves_no_temporary() {
    let d = dir("interrupt");
    let (csv, png) = (d.join("t.csv"), d.join("t.png"));
    for duration in ["0.5", "1", "2"] {
        let args = [
            "simulate",
            "examples/two-mass.toml",
            "--duration",
            duration,
            "--step",
            "1 us",
            "--record",
            "twist@coupling",
        ];
        let mut child = spawn(&[&args[..], &["--output", s(&csv), "--plot", s(&png)]].concat());
        let start = Instant::now();
        let seen = loop {
            if !temporaries(&d).is_empty() {
                break true;
            }
            if child.try_wait().unwrap().is_some() || start.elapsed() > Duration::from_secs(60) {
                break false;
            }
            std::thread::sleep(Duration::from_millis(1));
        };
        if !seen {
            let _ = child.kill();
            let _ = child.wait();
            continue;
        }
        kill(&child, "-INT");
        let status = wait_for(&mut child, Duration::from_secs(30));
        if status.success() {
            continue; // it finished between the look and the signal
        }
        assert_eq!(status.code(), Some(130));
        assert!(temporaries(&d).is_empty(), "left behind: {:?}", temporaries(&d));
        std::fs::remove_dir_all(&d).ok();
        return;
    }
    panic!("no run was caught with its temporary file");
}

/// SIGTERM during the run (no file yet): exit 143, nothing written.
#[test]
fn a_terminated_run_exits_143() {
    let d = dir("terminate");
    let csv = d.join("t.csv");
    let args =
        ["simulate", "examples/two-mass.toml", "--duration", "5", "--step", "1 us", "--record", "twist@coupling"];
    let mut child = spawn(&[&args[..], &["--output", s(&csv)]].concat());
    std::thread::sleep(Duration::from_millis(300));
    kill(&child, "-TERM");
    let status = wait_for(&mut child, Duration::from_secs(30));
    assert_eq!(status.code(), Some(143));
    assert!(names(&d).is_empty(), "{:?}", names(&d));
    std::fs::remove_dir_all(&d).ok();
}
