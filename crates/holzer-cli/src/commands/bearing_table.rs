//! `holzer bearing-table MODEL --bearing NAME --output table.json`: the FD Reynolds impedance table of a
//! main bearing's L/D (the `model = "table"` film's force database), written for reuse with
//! `table = "table.json"` in its `[[main_bearing]]`.

use std::path::PathBuf;

use clap::Args;
use holzer::bearings::reynolds::Grid;
use holzer::bearings::table::{ImpedanceTable, DEFAULT_SIZE};

use crate::{load, render, Failure, ModelArgs};

/// Options of `holzer bearing-table`.
#[derive(Args)]
pub struct BearingTableArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// The `[[main_bearing]]` whose L/D is tabulated.
    #[arg(long, value_name = "NAME")]
    pub bearing: String,
    /// The table file to write (.json).
    #[arg(long, value_name = "FILE")]
    pub output: PathBuf,
    /// Eccentricities from 0 to 0.99 (crowded toward the top), at least 3.
    #[arg(long, value_name = "N", default_value_t = DEFAULT_SIZE.0)]
    pub eccentricities: usize,
    /// Squeeze directions over the circle (made even), at least 8.
    #[arg(long, value_name = "N", default_value_t = DEFAULT_SIZE.1)]
    pub angles: usize,
    /// FD grid: nodes around x cells over the whole length (even), e.g. 60x30.
    #[arg(long, value_name = "AROUNDxALONG", default_value = "60x30")]
    pub grid: String,
}

/// Runs the command.
pub fn run(a: &BearingTableArgs) -> Result<(), Failure> {
    let study = load::study(&a.model)?;
    if !a.output.extension().is_some_and(|e| e.eq_ignore_ascii_case("json")) {
        return Err(Failure::Input(format!("error: --output '{}': expected a .json file", a.output.display())));
    }
    load::check_outputs(&a.model, &study, &[Some(a.output.as_path())], Vec::new())?;
    let bearings = &study.model().main_bearings;
    let Some(b) = bearings.iter().find(|b| b.name == a.bearing) else {
        let known: Vec<&str> = bearings.iter().map(|b| b.name.as_str()).collect();
        return Err(Failure::Input(format!(
            "error: --bearing '{}': no such [[main_bearing]]; the model has: {}",
            a.bearing,
            if known.is_empty() { "none".to_string() } else { known.join(", ") }
        )));
    };
    let grid = parse_grid(&a.grid)?;
    if a.eccentricities < 3 || a.eccentricities > 400 || a.angles < 8 || a.angles > 720 {
        return Err(Failure::Input(format!(
            "error: --eccentricities must be 3 .. 400 and --angles 8 .. 720, got {} and {}",
            a.eccentricities, a.angles
        )));
    }
    let l_over_d = b.land_l_over_d();
    let start = std::time::Instant::now();
    let table = ImpedanceTable::build(l_over_d, a.eccentricities, a.angles, &grid);
    let text = serde_json::to_string(&table).map_err(|e| Failure::Run(format!("error: {e}")))?;
    render::report::write_file(&a.output, &text)?;
    eprintln!(
        "bearing '{}': L/D = {l_over_d:.4}, {} eccentricities x {} squeeze angles on a {} x {} grid, {:.2} s",
        b.name,
        table.eccentricity.len(),
        table.squeeze_angle.len(),
        table.grid[0],
        2 * table.grid[1],
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

/// `60x30`: nodes around, cells over the whole length (halved: the solver works on one half).
fn parse_grid(text: &str) -> Result<Grid, Failure> {
    let bad =
        || Failure::Input(format!("error: --grid '{text}': expected AROUNDxALONG, e.g. 60x30 (8 .. 2000, 4 .. 1000)"));
    let (t, z) = text.split_once(['x', 'X']).ok_or_else(bad)?;
    let (t, z): (usize, usize) = (t.trim().parse().map_err(|_| bad())?, z.trim().parse().map_err(|_| bad())?);
    if !(8..=2000).contains(&t) || !(4..=1000).contains(&z) {
        return Err(bad());
    }
    Ok(Grid { theta: t, zeta: z.div_ceil(2), ..Grid::default() })
}
