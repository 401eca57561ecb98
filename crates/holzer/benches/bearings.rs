//! Main-bearing benchmarks: `cargo bench -p holzer --bench bearings` (or `-- FILTER`).
//!
//! The in-line four of `examples/inline-four.toml` (five mains, 85 x 28 mm): one bearing's periodic orbit
//! at 2200 rpm from rest and for one cycle from its periodic start, and the issue-11 sweep of five
//! bearings over 14 speeds (1100:2400:100) with each film model; the FD table is built before the timing
//! (written to a temporary file the model names), as the table model's target asks.

use std::hint::black_box;
use std::time::Duration;

use holzer::bearings::{self, orbit, BearingOptions};
use holzer::model::bearing::BearingModel;
use holzer::Model;

mod common;

use common::Harness;

const HARNESS: Harness =
    Harness { width: 72, min_runs: 5, max_runs: 1_000, budget: Duration::from_secs(3), ms_decimals: 2, seconds: false };

fn example(text: &str) -> Model {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/inline-four.toml");
    Model::from_toml(text, path).expect("the example loads")
}

fn main() {
    common::one_thread();
    let run = common::selection();
    HARNESS.header();
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/inline-four.toml"))
        .expect("the example");
    let model = example(&text);
    let engine = model.engine.as_ref().expect("an engine");
    let omega = 2200.0 * holzer::units::RPM_TO_RAD_S;
    let cycle = bearings::loads::cycle_loads(engine, omega, 2 * bearings::SAMPLES_PER_CYCLE, Default::default());
    for film in [BearingModel::Mobility, BearingModel::Short] {
        let b = holzer::model::bearing::MainBearing { model: film, ..model.main_bearings[1].clone() };
        let loads = &cycle.journals[b.journal];
        let periodic = orbit::periodic_orbit(&b, loads, engine.cycle_angle(), omega, [0.0, 0.0], None);
        let name = format!("bearings/mb2 at 2200 rpm, {film:?}: periodic orbit from rest ({} cycles)", periodic.cycles);
        if run(&name) {
            HARNESS.time(&name, || {
                black_box(orbit::periodic_orbit(&b, loads, engine.cycle_angle(), omega, [0.0, 0.0], None));
            });
        }
        let name = format!("bearings/mb2 at 2200 rpm, {film:?}: from its periodic start (1 cycle)");
        if run(&name) {
            HARNESS.time(&name, || {
                black_box(orbit::periodic_orbit(&b, loads, engine.cycle_angle(), omega, periodic.eps[0], None));
            });
        }
    }
    let speeds: Vec<f64> = (0..14).map(|k| 1100.0 + 100.0 * k as f64).collect();
    let table_file = std::env::temp_dir().join(format!("holzer-bench-table-{}.json", std::process::id()));
    let b = &model.main_bearings[0];
    let grid = bearings::reynolds::Grid::default();
    let (n_eps, n_psi) = bearings::table::DEFAULT_SIZE;
    let table = bearings::table::ImpedanceTable::build(b.length / b.diameter, n_eps, n_psi, &grid);
    std::fs::write(&table_file, serde_json::to_string(&table).expect("json")).expect("a temporary file");
    let with_table = example(&text.replace(
        "viscosity = \"10 mPa s\"",
        &format!("viscosity = \"10 mPa s\"\nmodel = \"table\"\ntable = {:?}", table_file.display().to_string()),
    ));
    for (label, m, film) in [
        ("mobility", &model, Some(BearingModel::Mobility)),
        ("short", &model, Some(BearingModel::Short)),
        ("FD table (built before)", &with_table, None),
    ] {
        let mut options = BearingOptions::default().speeds_rpm(&speeds);
        options.model = film;
        for threads in [1, 2] {
            let name = format!(
                "bearings/5 mains x 14 speeds, {label}, {threads} thread{}",
                if threads > 1 { "s" } else { "" }
            );
            if run(&name) {
                let pool = common::pool(threads);
                HARNESS.time(&name, || {
                    pool.install(|| black_box(bearings::main_bearings(m, &options).expect("runs")));
                });
            }
        }
    }
    let _ = std::fs::remove_file(&table_file);
}
