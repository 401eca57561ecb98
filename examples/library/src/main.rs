//! `cargo run --release -- MODEL.toml`: every analysis of a model through `holzer::Study`, as a user's
//! program would call it; prints the natural frequencies (Hz) as JSON on the first line, then one line per
//! analysis with what it found.

use holzer::campbell::CampbellOptions;
use holzer::forced::ForcedOptions;
use holzer::modal::ModalOptions;
use holzer::transient::SimulateOptions;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args().nth(1).ok_or("usage: holzer-library-example MODEL.toml")?;
    let study = holzer::Study::from_file(&path)?; // parse, validate, assemble once
    let text = std::fs::read_to_string(&path)?;
    let again = holzer::Study::from_toml(&text, &path)?; // the same from text
    assert_eq!(again.system().dofs(), study.system().dofs());

    let modes = study.modes(&ModalOptions::default())?;
    let json = serde_json::to_string(&modes)?; // the same document as `holzer modes --format json`
    let doc: serde_json::Value = serde_json::from_str(&json)?;
    let frequencies: Vec<f64> =
        doc["modes"].as_array().ok_or("no modes")?.iter().filter_map(|m| m["frequency_hz"].as_f64()).collect();
    println!("{}", serde_json::to_string(&frequencies)?);

    let campbell = study.campbell(&CampbellOptions::default())?;
    println!("campbell: {} critical speeds", campbell.critical_speeds.len());
    if study.model().engine.is_some() {
        let excitation = study.excitation(2000.0)?; // engine speed in rpm
        println!("excitation at 2000 rpm: mean torque {:.3} N m", excitation.mean_torque_nm);
    }
    match study.forced(&ForcedOptions::default()) {
        Ok(forced) => println!("forced: {} series over {} speeds", forced.series.len(), forced.speeds_rpm.len()),
        Err(e) => println!("forced: {e}"),
    }
    match study.simulate(&SimulateOptions::default()) {
        Ok(traces) => println!("simulate: {} traces of {} samples", traces.series.len(), traces.time.len()),
        Err(e) => println!("simulate: {e}"),
    }
    println!("model '{}', {} nodes", study.model().title.as_deref().unwrap_or("untitled"), study.system().nodes.len());
    Ok(())
}
