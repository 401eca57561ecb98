//! Signal benchmarks: `cargo bench -p holzer --bench signal` (optionally a filter word, e.g. `run-up`).
//!
//! Order analysis of 10^7 samples (target: <= 1 s), resampling alone, and the engine-torque reconstruction.

use std::f64::consts::PI;
use std::hint::black_box;
use std::time::Duration;

use holzer::signal::{self, Interpolation, OrderOptions};

mod common;

use common::Harness;

/// `n` samples every `dt` of a multi-order signal on a crank angle whose speed follows `speed(t)` (angle by
/// the trapezoidal rule on a fine grid is not needed: the laws are integrated in closed form).
fn record(n: usize, dt: f64, angle: impl Fn(f64) -> f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let t: Vec<f64> = (0..n).map(|i| i as f64 * dt).collect();
    let th: Vec<f64> = t.iter().map(|&t| angle(t)).collect();
    let x: Vec<f64> = th
        .iter()
        .map(|&a| {
            3.0 + 2.0 * (0.5 * a + 0.5).cos() + (2.0 * a).cos() + 0.5 * (4.5 * a - 1.0).cos() + 0.2 * (8.0 * a).cos()
        })
        .collect();
    (t, th, x)
}

const HARNESS: Harness =
    Harness { width: 72, min_runs: 3, max_runs: 1_000, budget: Duration::from_secs(5), ms_decimals: 1, seconds: false };

fn main() {
    common::one_thread();
    let run = common::selection();
    HARNESS.header();
    let n = 10_000_000;

    // Steady running with a +-5 % speed fluctuation at 11 Hz: 3000 rpm sampled at 100 kHz for 100 s,
    // 2500 four-stroke cycles of about 4000 samples (up to 4200: 4374 = 2 3^7 per cycle after resampling).
    let w0 = 100.0 * PI;
    let steady = record(n, 1e-5, |t| w0 * t + 0.05 * w0 * (1.0 - (22.0 * PI * t).cos()) / (22.0 * PI));
    // A run-up 1000 -> 3000 rpm in 100 s at 100 kHz: 1667 cycles, up to 12,000 samples a cycle (12288 = 2^12 3
    // after resampling, so the resampled record is twice as long as the input).
    let (a0, rate) = (1000.0 * PI / 30.0, 2000.0 * PI / 30.0 / 100.0);
    let run_up = record(n, 1e-5, |t| a0 * t + 0.5 * rate * t * t);

    for (label, (t, th, x)) in [("steady 3000 rpm +-5 %", &steady), ("run-up 1000 -> 3000 rpm", &run_up)] {
        let a = signal::order_analysis(t, th, x, &OrderOptions { max_order: Some(1.0), ..Default::default() }).unwrap();
        println!("  {label}: {} samples per cycle, {} cycles", a.samples_per_cycle, a.cycles);
        for (how, hname) in [(Interpolation::Cubic, "cubic"), (Interpolation::Linear, "linear")] {
            for (max_order, oname) in [(Some(24.0), "orders <= 24"), (None, "all orders")] {
                let name = format!("signal/order analysis/1e7 samples/{label}, {hname}, {oname}");
                if run(&name) {
                    let opts = OrderOptions { interpolation: how, max_order, ..Default::default() };
                    HARNESS.time(&name, || {
                        black_box(signal::order_analysis(t, th, x, &opts).unwrap());
                    });
                }
            }
        }
        let name = format!("signal/order analysis/1e7 samples/{label}, cubic, tracking + map (orders <= 24)");
        if run(&name) {
            let opts = OrderOptions { max_order: Some(24.0), ..Default::default() };
            HARNESS.time(&name, || {
                let a = signal::order_analysis(t, th, x, &opts).unwrap();
                black_box(a.tracking(&[2.0, 4.5, 8.0]).unwrap());
                black_box(a.speed_order_map(25.0).unwrap());
            });
        }
    }
    let (t, th, x) = &steady;
    let name = "signal/resample to angle only/1e7 samples/steady, cubic, 4374 per cycle";
    if run(name) {
        HARNESS.time(name, || {
            black_box(signal::resample_to_angle(t, th, x, 2.0, 4374, Interpolation::Cubic).unwrap());
        });
    }
    let name = "signal/angle from speed (trapezoidal)/1e7 samples";
    if run(name) {
        let w: Vec<f64> = t.iter().map(|&t| w0 * (1.0 + 0.05 * (22.0 * PI * t).sin())).collect();
        HARNESS.time(name, || {
            black_box(signal::integrate_speed(t, &w, 0.0).unwrap());
        });
    }
    let name = "signal/zero-phase low-pass (4th-order Butterworth, forward-backward)/1e7 samples";
    if run(name) {
        HARNESS.time(name, || {
            black_box(signal::zero_phase_lowpass(x, 1e5, 5e3).unwrap());
        });
    }
}
