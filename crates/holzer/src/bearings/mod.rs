//! Main bearings of a rigid crankshaft: loads from the crank mechanism, the journal's orbit in its oil film
//! (short bearing, Booker's mobility method) and what follows from it, at every speed of a range.
//!
//! - `loads.rs`: pin forces through the exact slider crank, counterweights and overhung loads, the
//!   statically determinate split to the mains (`beam.rs`: the continuous beam's, `frame_split.rs`: the
//!   crankshaft's own);
//! - `short.rs`: the short-bearing film force for any journal motion and the squeeze that carries a load;
//!   `finite.rs`: Butenschoen's finite-length fits; `reynolds.rs` and `table.rs`: the FD film and its
//!   impedance table; `elrod.rs`: the steady FD film with mass-conserving (JFO) cavitation;
//! - `orbit.rs`: the periodic orbit over the engine cycle.
//!
//! Cost per bearing and speed: 1440 load samples, then O(cycles x 720 x 4) film solves of a few closed-form
//! evaluations each (two or three cycles).

pub mod beam;
pub mod elrod;
pub mod finite;
pub mod frame_split;
pub mod loads;
pub mod orbit;
pub mod reynolds;
pub mod short;
pub mod table;

use serde::Serialize;

use crate::error::Error;
use crate::model::Model;
use crate::units::RPM_TO_RAD_S;

/// Reported points over one engine cycle (1 deg for a four-stroke: the orbit's steps; halving them moves the
/// example's largest eccentricity by 3e-6); the loads are tabulated twice as densely, for the half steps.
pub const SAMPLES_PER_CYCLE: usize = 720;

/// How the loads are split between the mains.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum LoadSplit {
    /// Statically determinate: each throw's force half to each of its two mains.
    #[default]
    Static,
    /// A continuous beam of uniform section on rigid supports at the mains (statically indeterminate).
    Beam,
    /// The model's `[crankshaft]` itself: its static 3D frame on the linear supports, with its
    /// counterweights and masses ([`frame_split`]).
    Frame,
}

/// What to compute.
#[derive(Clone, Debug, Default, PartialEq)]
#[non_exhaustive]
pub struct BearingOptions {
    /// Crank speeds, rpm.
    pub speeds_rpm: Vec<f64>,
    /// The load split.
    pub loads: LoadSplit,
    /// Keep the cycle (loads, eccentricity, orbit) of every bearing; the command asks for it at one speed.
    pub cycles: bool,
    /// The film model of every bearing instead of each bearing's own.
    pub model: Option<crate::model::bearing::BearingModel>,
}

impl BearingOptions {
    /// Speeds, rpm.
    pub fn speeds_rpm(mut self, speeds: &[f64]) -> Self {
        self.speeds_rpm = speeds.to_vec();
        self
    }

    /// How the loads are split between the mains.
    pub fn loads(mut self, split: LoadSplit) -> Self {
        self.loads = split;
        self
    }

    /// Keep each bearing's cycle.
    pub fn cycles(mut self, keep: bool) -> Self {
        self.cycles = keep;
        self
    }
}

/// One bearing's cycle at one speed.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BearingCycle {
    /// Crank angle from cylinder 1's firing TDC, deg.
    pub crank_angle_deg: Vec<f64>,
    /// Load on the bearing, block frame (x along bank A's cylinder axis toward the head), N.
    pub load_x_n: Vec<f64>,
    /// Load on the bearing, block frame (y in the direction the pin moves at TDC), N.
    pub load_y_n: Vec<f64>,
    /// The same load relative to the journal (the frame turning with the crank, x along throw 1's crank
    /// at cylinder 1's firing TDC), N: where on the journal's surface the load bears.
    pub journal_load_x_n: Vec<f64>,
    /// As [`BearingCycle::journal_load_x_n`], a quarter turn on in the direction of rotation, N.
    pub journal_load_y_n: Vec<f64>,
    /// 2 e / (D_bore - D) at each angle.
    pub relative_eccentricity: Vec<f64>,
    /// Journal centre, block frame, units of the radial clearance.
    pub orbit_x: Vec<f64>,
    /// Journal centre, block frame, units of the radial clearance.
    pub orbit_y: Vec<f64>,
    /// Peak film pressure, Pa.
    pub peak_pressure_pa: Vec<f64>,
}

/// One bearing over the speeds (arrays aligned with [`BearingReport::speeds_rpm`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BearingResult {
    /// The bearing's name.
    pub name: String,
    /// Its main journal, from 1 (front).
    pub journal: usize,
    /// Largest relative eccentricity over the cycle.
    pub max_relative_eccentricity: Vec<f64>,
    /// Smallest film thickness over the cycle, C (1 - eps_max), m.
    pub min_film_thickness_m: Vec<f64>,
    /// Largest load magnitude over the cycle, N.
    pub max_load_n: Vec<f64>,
    /// Mean load magnitude over the cycle, N.
    pub mean_load_n: Vec<f64>,
    /// Largest film pressure over the cycle, Pa.
    pub peak_pressure_pa: Vec<f64>,
    /// Crank angle of the largest eccentricity, deg.
    pub max_eccentricity_angle_deg: Vec<f64>,
    /// The cycle at each speed, when asked for ([`BearingOptions::cycles`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cycle: Option<Vec<BearingCycle>>,
}

/// Every main bearing over the speeds.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BearingReport {
    /// Crank speeds, rpm.
    pub speeds_rpm: Vec<f64>,
    /// One per `[[main_bearing]]`, in file order.
    pub bearings: Vec<BearingResult>,
    /// How loads and films were computed.
    pub method: String,
    /// Remarks: orbits that did not become periodic, films that collapsed, what is not modelled.
    pub notes: Vec<String>,
}

/// The main bearings of `model` at `options.speeds_rpm`.
///
/// # Errors
/// [`Error::Input`] when the model has no `[engine]` or no `[[main_bearing]]`, or a speed is not a positive
/// number of rpm up to [`crate::units::MAX_SPEED_RPM`].
pub fn main_bearings(model: &Model, options: &BearingOptions) -> Result<BearingReport, Error> {
    main_bearings_with(model, None, options)
}

/// As [`main_bearings`], with the assembled `system` that [`LoadSplit::Frame`] needs.
///
/// # Errors
/// As [`main_bearings`]; [`Error::Input`] for the frame split without a system or a `[crankshaft]`.
pub fn main_bearings_with(
    model: &Model,
    system: Option<&crate::system::System>,
    options: &BearingOptions,
) -> Result<BearingReport, Error> {
    let engine = requested(model, options)?;
    let mut results: Vec<BearingResult> =
        model.main_bearings.iter().map(|b| BearingResult::empty(b, options)).collect();
    let extras = loads::Extras::of(model);
    let frame = match options.loads {
        LoadSplit::Frame => Some(frame_split::FrameSplit::with_overhung(
            system.ok_or_else(|| Error::Input("--loads frame needs the assembled model".into()))?,
            &extras.overhung,
        )?),
        _ => None,
    };
    let mut notes = vec![split_note(options.loads, &extras)];
    let chosen: Vec<crate::model::bearing::MainBearing> = model
        .main_bearings
        .iter()
        .map(|b| crate::model::bearing::MainBearing { model: options.model.unwrap_or(b.model), ..b.clone() })
        .collect();
    notes.extend(chosen.iter().filter_map(groove_note));
    let tables = tables(&chosen, &mut notes)?;
    let mut starts = vec![[0.0, 0.0]; chosen.len()];
    for &rpm in &options.speeds_rpm {
        let omega = rpm * RPM_TO_RAD_S;
        let cycle = match &frame {
            Some(f) => f.cycle_loads(engine, omega, 2 * SAMPLES_PER_CYCLE),
            None => loads::cycle_loads_with(engine, &extras, omega, 2 * SAMPLES_PER_CYCLE, options.loads),
        };
        let angles: Vec<f64> = cycle.crank_angle.iter().step_by(2).copied().collect();
        // The bearings are independent at a speed (each starts from its own orbit at the speed before):
        // in parallel, collected in order, so any number of threads gives the same result.
        let orbits: Vec<orbit::Orbit> = {
            use rayon::prelude::*;
            chosen
                .par_iter()
                .enumerate()
                .map(|(i, b)| {
                    let loads = &cycle.journals[b.journal];
                    orbit::periodic_orbit(b, loads, engine.cycle_angle(), omega, starts[i], tables[i].as_deref())
                })
                .collect()
        };
        for (i, (b, o)) in chosen.iter().zip(orbits).enumerate() {
            starts[i] = o.eps[0];
            notes.extend(orbit_notes(b, &o, rpm));
            let w: Vec<[f64; 2]> = cycle.journals[b.journal].iter().step_by(2).copied().collect();
            record(&mut results[i], b, &o, &w, &angles);
        }
    }
    finite(&results)?;
    Ok(BearingReport {
        speeds_rpm: options.speeds_rpm.clone(),
        bearings: results,
        method: format!(
            "{}, Booker's quasi-static orbit, {} load split",
            film_method(&chosen),
            match options.loads {
                LoadSplit::Static => "static",
                LoadSplit::Beam => "beam",
                LoadSplit::Frame => "frame",
            }
        ),
        notes,
    })
}

/// The model's engine, once the request is one the analysis can answer.
fn requested<'a>(model: &'a Model, options: &BearingOptions) -> Result<&'a crate::model::engine::Engine, Error> {
    let engine = model
        .engine
        .as_ref()
        .ok_or_else(|| Error::Input("main bearings need an [engine] (its crank mechanism)".into()))?;
    if model.main_bearings.is_empty() {
        return Err(Error::Input("the model has no [[main_bearing]] (see docs/model-format.md)".into()));
    }
    if options.speeds_rpm.is_empty() {
        return Err(Error::Input("no speeds to compute".into()));
    }
    if let Some(why) = options
        .speeds_rpm
        .iter()
        .find_map(|&n| crate::units::speed_problem(n).or((n == 0.0).then(|| "a speed must be above 0 rpm".to_string())))
    {
        return Err(Error::Input(format!("speeds: {why}")));
    }
    Ok(engine)
}

impl BearingResult {
    /// Bearing `b`'s result before any speed.
    fn empty(b: &crate::model::bearing::MainBearing, options: &BearingOptions) -> BearingResult {
        BearingResult {
            name: b.name.clone(),
            journal: b.journal + 1,
            max_relative_eccentricity: Vec::new(),
            min_film_thickness_m: Vec::new(),
            max_load_n: Vec::new(),
            mean_load_n: Vec::new(),
            peak_pressure_pa: Vec::new(),
            max_eccentricity_angle_deg: Vec::new(),
            cycle: options.cycles.then(Vec::new),
        }
    }
}

/// What a groove does to the film, for the notes.
fn groove_note(b: &crate::model::bearing::MainBearing) -> Option<String> {
    let crate::model::bearing::Groove::Circumferential { width } = b.groove else { return None };
    Some(format!(
        "{}: a circumferential groove of {:.1} mm, two lands of {:.1} mm (L/D {:.3}) side by side, each its own \
         film; the supply pressure is neglected",
        b.name,
        width * 1e3,
        b.land_length() * 1e3,
        b.land_l_over_d()
    ))
}

/// Values that are valid but extreme can still overflow inside the film formulas: refuse, never print NaN.
fn finite(results: &[BearingResult]) -> Result<(), Error> {
    let ok = |v: &[f64]| v.iter().all(|x| x.is_finite());
    match results.iter().find(|b| {
        !(ok(&b.max_relative_eccentricity)
            && ok(&b.min_film_thickness_m)
            && ok(&b.max_load_n)
            && ok(&b.mean_load_n)
            && ok(&b.peak_pressure_pa))
    }) {
        Some(b) => Err(Error::Analysis(format!(
            "main bearing '{}': a load, eccentricity or pressure is not finite; check the bearing's and the \
             engine's values (see the plausibility warnings)",
            b.name
        ))),
        None => Ok(()),
    }
}

/// How the loads were split and what they include.
fn split_note(split: LoadSplit, extras: &loads::Extras) -> String {
    let cw = if extras.counterweights.is_empty() { "no counterweights" } else { "counterweights at their throws" };
    let overhung = match extras.overhung.len() {
        0 => "no overhung pulley or flywheel loads".to_string(),
        n => format!("{n} overhung load(s) beyond the end mains"),
    };
    match split {
        LoadSplit::Static => format!(
            "rigid crankshaft; loads split statically (each throw half to each of its mains, overhung loads by \
             the lever rule); {cw}; {overhung}; steady speed"
        ),
        LoadSplit::Beam => format!(
            "rigid crankshaft; loads split by a continuous beam of uniform section on rigid, equally spaced \
             mains; {cw}; {overhung}; steady speed"
        ),
        LoadSplit::Frame => format!(
            "loads split by the [crankshaft]'s static 3D frame on its linear supports (statically \
             indeterminate; counterweights and the crank's masses' centrifugal forces included; {overhung}; \
             quasi-static, steady speed)"
        ),
    }
}

/// What to say about an orbit: not periodic, or at the film's limit.
fn orbit_notes(b: &crate::model::bearing::MainBearing, o: &orbit::Orbit, rpm: f64) -> Vec<String> {
    let mut notes = Vec::new();
    if !o.periodic {
        notes.push(format!(
            "{} at {rpm} rpm: the orbit did not repeat to {:e} of the clearance within {} cycles",
            b.name,
            orbit::PERIODIC_TOLERANCE,
            o.cycles
        ));
    }
    if o.touched {
        notes.push(format!(
            "{} at {rpm} rpm: the journal reached {} of the clearance (the short-bearing film cannot carry the \
             load there); values at that limit",
            b.name,
            orbit::MAX_ECCENTRICITY
        ));
    }
    notes
}

/// Appends one speed's values of bearing `b` (orbit `o` under the loads `w` at the crank angles `angles`).
fn record(
    r: &mut BearingResult,
    b: &crate::model::bearing::MainBearing,
    o: &orbit::Orbit,
    w: &[[f64; 2]],
    angles: &[f64],
) {
    let rel: Vec<f64> = o.eps.iter().map(|e| e[0].hypot(e[1])).collect();
    // A NaN must reach the caller's finiteness check, not vanish in a fold of maxima.
    let nan = |v: &[f64]| v.iter().any(|x| !x.is_finite());
    let (imax, emax) = rel.iter().copied().enumerate().fold((0, 0.0), |a, (k, e)| if e > a.1 { (k, e) } else { a });
    let emax = if nan(&rel) { f64::NAN } else { emax };
    let magnitude: Vec<f64> = w.iter().map(|f| f[0].hypot(f[1])).collect();
    r.max_relative_eccentricity.push(emax);
    r.min_film_thickness_m.push(b.clearance * (1.0 - emax));
    r.max_load_n.push(magnitude.iter().copied().fold(0.0, f64::max));
    r.mean_load_n.push(magnitude.iter().sum::<f64>() / magnitude.len() as f64);
    r.peak_pressure_pa.push(if nan(&o.peak_pressure) {
        f64::NAN
    } else {
        o.peak_pressure.iter().copied().fold(0.0, f64::max)
    });
    r.max_eccentricity_angle_deg.push(loads::degrees(angles[imax]));
    if let Some(cycles) = &mut r.cycle {
        cycles.push(BearingCycle {
            crank_angle_deg: angles.iter().map(|&p| loads::degrees(p)).collect(),
            load_x_n: w.iter().map(|f| f[0]).collect(),
            load_y_n: w.iter().map(|f| f[1]).collect(),
            journal_load_x_n: w.iter().zip(angles).map(|(f, &p)| loads::rotate(*f, -p)[0]).collect(),
            journal_load_y_n: w.iter().zip(angles).map(|(f, &p)| loads::rotate(*f, -p)[1]).collect(),
            relative_eccentricity: rel,
            orbit_x: o.eps.iter().map(|e| e[0]).collect(),
            orbit_y: o.eps.iter().map(|e| e[1]).collect(),
            peak_pressure_pa: o.peak_pressure.clone(),
        });
    }
}

/// Each bearing's impedance table for the table model: read from its `table` file (its L/D must be the
/// bearing's), else built once per distinct L/D at the default size and grid.
///
/// # Errors
/// [`Error::Input`] for a table file that is not a table or is for another L/D.
pub(crate) fn tables(
    bearings: &[crate::model::bearing::MainBearing],
    notes: &mut Vec<String>,
) -> Result<Vec<Option<std::sync::Arc<table::ImpedanceTable>>>, Error> {
    use crate::model::bearing::BearingModel;
    let mut built: Vec<std::sync::Arc<table::ImpedanceTable>> = Vec::new();
    let mut out = Vec::with_capacity(bearings.len());
    for b in bearings {
        if b.model != BearingModel::Table {
            out.push(None);
            continue;
        }
        let ld = b.land_l_over_d();
        let t = match &b.table {
            Some((path, text)) => {
                let t = table::ImpedanceTable::from_json(text).map_err(|e| {
                    Error::Input(format!("main_bearing '{}': table '{path}' is not an impedance table: {e}", b.name))
                })?;
                if (t.l_over_d / ld - 1.0).abs() > 1e-6 {
                    return Err(Error::Input(format!(
                        "main_bearing '{}': table '{path}' is for L/D = {}, the bearing has L/D = {ld}; write one \
                         with `holzer bearing-table MODEL --bearing {}`",
                        b.name, t.l_over_d, b.name
                    )));
                }
                std::sync::Arc::new(t)
            }
            None => match built.iter().find(|t| (t.l_over_d / ld - 1.0).abs() <= 1e-12) {
                Some(t) => t.clone(),
                None => {
                    let (n_eps, n_psi) = table::DEFAULT_SIZE;
                    let grid = reynolds::Grid::default();
                    let t = std::sync::Arc::new(table::ImpedanceTable::build(ld, n_eps, n_psi, &grid));
                    notes.push(format!(
                        "FD impedance table built for L/D = {ld:.4} ({n_eps} eccentricities x {n_psi} squeeze \
                         angles, {} x {} grid); `holzer bearing-table` writes it for reuse",
                        t.grid[0],
                        2 * t.grid[1]
                    ));
                    built.push(t.clone());
                    t
                }
            },
        };
        out.push(Some(t));
    }
    Ok(out)
}

/// The film models used, for the report.
fn film_method(bearings: &[crate::model::bearing::MainBearing]) -> String {
    use crate::model::bearing::BearingModel;
    let mut names: Vec<&str> = Vec::new();
    for b in bearings {
        let name = match b.model {
            BearingModel::Short => "short bearing (Ocvirk, half-Sommerfeld)",
            BearingModel::Mobility => "finite length (Butenschoen's fits, rotation and squeeze superposed)",
            BearingModel::Table => "finite length (FD Reynolds impedance table, Reynolds cavitation)",
        };
        if !names.contains(&name) {
            names.push(name);
        }
    }
    names.join(" and ")
}
