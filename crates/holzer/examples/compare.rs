//! The holzer side of the side-by-side comparison with openTorsion (`bench/compare/run`).
//!
//! ```sh
//! cargo run --release -p holzer --example compare -- MODEL.toml modal|forced|transient [--budget SECONDS]
//! ```
//!
//! Loads the model file (not timed), runs the analysis once as a warm-up, then repeatedly for about
//! `--budget` seconds (at least 5 timed runs), and prints one JSON object on stdout: the median and all
//! timed runs (seconds of process CPU time, `time_s`, and of wall clock, `wall_time_s`; one thread: holzer
//! runs single-threaded) and the results the Python driver compares with openTorsion's. What is timed:
//!
//! - `modal`: `modal::modes` with the default options: every natural frequency with its mode shape at every
//!   node and the kinetic- and strain-energy shares. Result: the elastic natural frequencies, Hz.
//! - `forced`: the complex amplitudes at every node for the model's one `[[excitation]]` at 1000
//!   frequencies spread evenly over `[analysis] speed_range` (rad/s; order 1 at the reference node, so the
//!   speed is the frequency): `forced::kernel::DynamicStiffness::new` and `solve_many_flat` (one buffer), the job
//!   openTorsion's `ss_response` does (`time_s`). Also timed, separately: the whole `forced::forced_response`
//!   at the same 1000 speeds, which also forms every twist and torque and their synthesis
//!   (`forced_response_time_s`). Results: node amplitudes (rad) from both.
//! - `transient`: `transient::simulate` of the model's `[simulation]`. Result: the recorded traces. For the
//!   accuracy check it also runs (untimed) the same simulation at half the step and reports those traces at
//!   the same times, so the driver can estimate the Newmark discretisation error by Richardson.

use std::hint::black_box;
use std::time::{Duration, Instant};

use faer::c64;
use holzer::forced::kernel::DynamicStiffness;
use holzer::forced::{self, Excitation, ForcedOptions, OrderKey, TorqueSources};
use holzer::modal::{self, ModalOptions};
use holzer::transient;
use holzer::{Model, System};
use serde_json::{json, Value};

/// Frequencies of the forced case.
const FREQUENCIES: usize = 1000;

/// CPU time of this process, seconds (`CLOCK_PROCESS_CPUTIME_ID`): unlike the wall clock it does not count
/// the time the process waits while other programs run on a shared machine.
#[cfg(target_os = "linux")]
fn cpu_time() -> f64 {
    #[repr(C)]
    struct Timespec {
        sec: i64,
        nsec: i64,
    }
    extern "C" {
        fn clock_gettime(clock: i32, ts: *mut Timespec) -> i32;
    }
    const CLOCK_PROCESS_CPUTIME_ID: i32 = 2;
    let mut ts = Timespec { sec: 0, nsec: 0 };
    // SAFETY: clock_gettime writes one timespec (two 64-bit fields on 64-bit Linux) to the pointer.
    let rc = unsafe { clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &mut ts) };
    assert_eq!(rc, 0, "clock_gettime");
    ts.sec as f64 + ts.nsec as f64 * 1e-9
}

/// Elsewhere: the wall clock since the first call.
#[cfg(not(target_os = "linux"))]
fn cpu_time() -> f64 {
    static START: std::sync::OnceLock<Instant> = std::sync::OnceLock::new();
    START.get_or_init(Instant::now).elapsed().as_secs_f64()
}

/// Timed runs of `f` after one untimed warm-up run: CPU and wall seconds of each.
struct Runs {
    cpu: Vec<f64>,
    wall: Vec<f64>,
}

fn median(v: &[f64]) -> f64 {
    let mut sorted = v.to_vec();
    sorted.sort_by(f64::total_cmp);
    sorted[sorted.len() / 2]
}

impl Runs {
    fn json(&self, prefix: &str) -> Value {
        json!({
            format!("{prefix}time_s"): median(&self.cpu),
            format!("{prefix}runs_s"): self.cpu,
            format!("{prefix}wall_time_s"): median(&self.wall),
            format!("{prefix}wall_runs_s"): self.wall,
        })
    }
}

fn time<T>(budget: Duration, mut f: impl FnMut() -> T) -> Runs {
    black_box(f());
    let mut runs = Runs { cpu: Vec::new(), wall: Vec::new() };
    let start = Instant::now();
    while runs.cpu.len() < 5 || (start.elapsed() < budget && runs.cpu.len() < 10_000) {
        let (c, t) = (cpu_time(), Instant::now());
        black_box(f());
        runs.wall.push(t.elapsed().as_secs_f64());
        runs.cpu.push(cpu_time() - c);
    }
    runs
}

/// `a` with the keys of `b` added.
fn merge(mut a: Value, b: Value) -> Value {
    if let (Some(a), Value::Object(b)) = (a.as_object_mut(), b) {
        a.extend(b);
    }
    a
}

fn fail(msg: impl std::fmt::Display) -> ! {
    eprintln!("compare: {msg}");
    std::process::exit(1);
}

fn modal_case(system: &System, budget: Duration) -> Value {
    let options = ModalOptions::default();
    let modes = modal::modes(system, &options).unwrap_or_else(|e| fail(e));
    let runs = time(budget, || modal::modes(system, &options).unwrap());
    let elastic: Vec<f64> = modes.modes.iter().filter(|m| !m.rigid_body).map(|m| m.frequency_hz).collect();
    merge(
        runs.json(""),
        json!({
            "timed": "modal::modes, default options: all modes with shapes at every node and energy shares",
            "method": modes.method,
            "rigid_body_modes": modes.modes.len() - elastic.len(),
            "frequencies_hz": elastic,
        }),
    )
}

fn forced_case(model: &Model, system: &System, budget: Duration) -> Value {
    let [lo, hi] = match model.analysis.speed_range {
        Some((lo, hi)) => [lo, hi],
        None => fail("the forced case needs [analysis] speed_range (the frequency band, rad/s)"),
    };
    if model.excitations.len() != 1 || model.excitations[0].order != 1.0 {
        fail("the forced case needs exactly one [[excitation]] of order 1");
    }
    let ws: Vec<f64> = (0..FREQUENCIES).map(|i| lo + (hi - lo) * i as f64 / (FREQUENCIES - 1) as f64).collect();
    let sources = TorqueSources(&model.excitations);
    // The loads are the same at every frequency (constant amplitude): the right-hand side of each solve.
    let loads = sources.loads(system, ws[0]).unwrap_or_else(|e| fail(e));
    let rhs = &loads[0].torque;
    // One buffer for all frequencies' amplitudes, as openTorsion's one array.
    let kernel = || {
        let ds = DynamicStiffness::new(system, model.modal_damping).unwrap();
        let mut xs: Vec<c64> = rhs.repeat(ws.len());
        ds.solve_many_flat(&ws, &mut xs).unwrap();
        xs
    };
    let runs = time(budget, kernel);
    let flat = kernel();
    let xs: Vec<&[c64]> = flat.chunks_exact(rhs.len()).collect();
    // Amplitudes of the model's inertias, in file order, own frame.
    let nodes: Vec<&holzer::system::Node> = system.nodes.iter().filter(|n| n.inertia_index.is_some()).collect();
    let amplitudes: Vec<Vec<f64>> =
        xs.iter().map(|x| nodes.iter().map(|n| (x[n.dof] * n.ratio).norm()).collect()).collect();

    let rad_to_rpm = 60.0 / (2.0 * std::f64::consts::PI);
    let options = ForcedOptions::default().speed_list_rpm(&ws.iter().map(|w| w * rad_to_rpm).collect::<Vec<_>>());
    let full = || forced::forced_response(system, &sources, &options).unwrap();
    let full_runs = time(budget, full);
    let response = full();
    let order = OrderKey::Order(response.orders[0]);
    let angle_series: Vec<&Vec<f64>> = nodes
        .iter()
        .map(|n| {
            &response
                .find("angle", &n.name, order)
                .unwrap_or_else(|| fail(format!("no angle series at {}", n.name)))
                .values
        })
        .collect();
    let full_amplitudes: Vec<Vec<f64>> = (0..ws.len()).map(|k| angle_series.iter().map(|s| s[k]).collect()).collect();
    let timings = merge(runs.json(""), full_runs.json("forced_response_"));
    merge(
        timings,
        json!({
            "timed": "forced::kernel::DynamicStiffness::new + solve_many_flat: complex amplitudes at every node, 1000 frequencies (one buffer)",
            "forced_response_series": response.series.len(),
            "tree_kernel": DynamicStiffness::new(system, model.modal_damping).unwrap().is_tree(),
            "nodes": nodes.iter().map(|n| n.name.clone()).collect::<Vec<_>>(),
            "frequencies_rad_s": ws,
            "amplitudes": amplitudes,
            "forced_response_amplitudes": full_amplitudes,
        }),
    )
}

fn transient_case(model: &Model, system: &System, budget: Duration) -> Value {
    let spec = model.simulation.clone().unwrap_or_else(|| fail("the transient case needs a [simulation] table"));
    let traces = transient::simulate(system, &spec).unwrap_or_else(|e| fail(e));
    let runs = time(budget, || transient::simulate(system, &spec).unwrap());
    // The same run at half the step, recorded at the same times (not timed).
    let half = transient::SimulationSpec { step: spec.step / 2.0, record_every: spec.record_every * 2, ..spec.clone() };
    let fine = transient::simulate(system, &half).unwrap_or_else(|e| fail(e));
    if fine.time.len() != traces.time.len() {
        fail(format!("half-step run recorded {} times, the run {}", fine.time.len(), traces.time.len()));
    }
    let series = |t: &transient::Traces| -> Vec<Value> {
        t.series
            .iter()
            .map(|s| json!({"quantity": s.quantity, "at": s.at, "unit": s.unit, "values": s.values}))
            .collect()
    };
    merge(
        runs.json(""),
        json!({
            "timed": "transient::simulate of [simulation] (Newmark average acceleration), every recorded trace",
            "steps": traces.steps,
            "time": traces.time,
            "series": series(&traces),
            "half_step_series": series(&fine),
        }),
    )
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut budget = Duration::from_secs(2);
    let mut positional = Vec::new();
    let mut it = args.iter();
    while let Some(a) = it.next() {
        if a == "--budget" {
            let s: f64 = it.next().and_then(|v| v.parse().ok()).unwrap_or_else(|| fail("--budget SECONDS"));
            budget = Duration::from_secs_f64(s);
        } else {
            positional.push(a.as_str());
        }
    }
    let [path, case] = positional[..] else {
        fail("usage: compare MODEL.toml modal|forced|transient [--budget SECONDS]");
    };
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| fail(format!("{path}: {e}")));
    let model = Model::from_toml(&text, path).unwrap_or_else(|e| fail(e));
    let system = System::new(&model, None).unwrap_or_else(|e| fail(e));
    let mut out = match case {
        "modal" => modal_case(&system, budget),
        "forced" => forced_case(&model, &system, budget),
        "transient" => transient_case(&model, &system, budget),
        other => fail(format!("unknown case '{other}'")),
    };
    out["dofs"] = json!(system.dofs());
    out["threads"] = json!(1);
    println!("{out}");
}
