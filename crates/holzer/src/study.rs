//! [`Study`]: the library's front door. Parse and validate a model file, assemble it once, then run any
//! analysis on it; every result is plain data that serialises to the JSON the `holzer` command prints.
//!
//! ```
//! let study = holzer::Study::from_toml(r#"
//!     [[inertia]]
//!     name = "engine"
//!     inertia = 0.001
//!     [[inertia]]
//!     name = "receiver"
//!     inertia = 0.002
//!     [[shaft]]
//!     name = "coupling"
//!     between = ["engine", "receiver"]
//!     compliance = "4e-5 rad/(N m)"
//! "#, "two-mass")?;
//! let modes = study.modes(&holzer::modal::ModalOptions::default())?;
//! assert!((modes.modes[1].frequency_hz - 974.62).abs() < 0.01);
//! let json = serde_json::to_string(&modes).unwrap();
//! assert!(json.contains(r#""frequency_hz":0.0,"rigid_body":true"#));
//! # Ok::<(), holzer::Error>(())
//! ```

use std::path::Path;

use crate::bearings::{self, BearingOptions, BearingReport};
use crate::calibrate::{self, ExtraResiduals as _};
use crate::campbell::{self, Campbell, CampbellOptions, OrderSource};
use crate::error::{Diagnostic, Error};
use crate::excitation::{order_classes, ExcitationOptions, ExcitationReport};
use crate::forced::engine::{Combined, EngineExcitation, OnlyOrders};
use crate::forced::{self, Excitation, ForcedOptions, ForcedResponse, TorqueSources};
use crate::modal::compare::MeasuredModes;
use crate::modal::{self, ModalOptions, Modes};
use crate::model::Model;
use crate::places::Places;
use crate::system::System;
use crate::transient::{self, SimulateOptions, Traces};
use crate::units::RAD_S_TO_RPM;

/// Speeds of a Campbell diagram when neither the options nor the model give any, rpm.
pub const DEFAULT_SPEED_RPM: (f64, f64) = (0.0, 3000.0);

pub use crate::forced::DEFAULT_SPEED_STEPS;

/// Steps of the `[analysis] speed_range` for [`Study::bearings`] when no speeds are given (each speed costs
/// a periodic orbit per bearing).
pub const BEARING_SPEED_STEPS: usize = 13;

/// A validated model, assembled once, ready for every analysis.
#[derive(Clone, Debug)]
pub struct Study {
    model: Model,
    system: System,
    places: Places,
}

impl Study {
    /// Reads, validates and assembles the model file at `path` (relative paths inside it, such as pressure
    /// curves, are read relative to its folder).
    ///
    /// # Errors
    /// [`Error::Input`] when the file cannot be read; [`Error::Model`] with every problem of the file, each
    /// with its line and column; see [`Study::new`].
    pub fn from_file(path: impl AsRef<Path>) -> Result<Study, Error> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path)
            .map_err(|e| Error::Input(format!("cannot read model file '{}': {e}", path.display())))?;
        Study::from_toml(&text, &path.display().to_string())
    }

    /// As [`Study::from_file`] from the text of a model; `name` labels errors (usually the file path).
    ///
    /// # Errors
    /// As [`Study::from_file`].
    pub fn from_toml(text: &str, name: &str) -> Result<Study, Error> {
        Study::new(Model::from_toml(text, name)?, None)
    }

    /// Assembles `model` reduced to the speed of `reference` (default: `[analysis] reference`, else the first
    /// inertia) and checks what only the assembled system can tell: connected, consistent gear ratios, not
    /// singular, and the `[simulation]`'s record places, nodes and drives.
    ///
    /// # Errors
    /// [`Error::Model`] for a structural fault or a `[simulation]` that cannot run (located in the file);
    /// [`Error::Input`] for an unknown reference node.
    pub fn new(mut model: Model, reference: Option<&str>) -> Result<Study, Error> {
        let system = System::new(&model, reference)?;
        model.warnings.extend(crate::system::conditioning::warnings(&system));
        if let Some(spec) = &model.simulation {
            // A [crankshaft]'s run records from the 3D catalogue (the chain's places and the frame's own);
            // the rest of the spec is checked as for the chain, which `--torsional` runs.
            let checked = match system.crankshaft.is_some() {
                true => transient::crank::check_record(&system, &spec.record, spec.film_bearings).and_then(|()| {
                    transient::check(&system, &transient::SimulationSpec { record: Vec::new(), ..spec.clone() })
                }),
                false => transient::check(&system, spec),
            };
            if let Err(Error::Input(msg)) = checked {
                return Err(Error::Model(model.error(vec![Diagnostic::new("[simulation]", "", msg)])));
            }
        }
        let places = Places::new(&system);
        Ok(Study { model, system, places })
    }

    /// The same model reduced to the speed of another node.
    ///
    /// # Errors
    /// [`Error::Input`] for an unknown node.
    pub fn with_reference(&self, reference: &str) -> Result<Study, Error> {
        let system = System::new(&self.model, Some(reference))?;
        let places = Places::new(&system);
        Ok(Study { model: self.model.clone(), system, places })
    }

    /// The validated model (SI units).
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The assembled system.
    pub fn system(&self) -> &System {
        &self.system
    }

    /// Every place a quantity can be read at.
    pub fn places(&self) -> &Places {
        &self.places
    }

    /// Natural frequencies, mode shapes and energy shares ([`modal::modes`]).
    ///
    /// # Errors
    /// As [`modal::modes`].
    pub fn modes(&self, options: &ModalOptions) -> Result<Modes, Error> {
        if self.system.crankshaft.is_some() && !options.torsional_only {
            return modal::coupled::modes(&self.system, options);
        }
        modal::modes(&self.system, options)
    }

    /// The Campbell diagram and its critical speeds, with the orders and speed range of `options` or the
    /// model's defaults (see [`CampbellOptions`]).
    ///
    /// # Errors
    /// As [`modal::modes`] and [`campbell::campbell`].
    pub fn campbell(&self, options: &CampbellOptions) -> Result<Campbell, Error> {
        let rpm = |w: f64| (w * RAD_S_TO_RPM * 1e9).round() / 1e9;
        let speed = options
            .speed_rpm
            .or(self.model.analysis.speed_range.map(|(lo, hi)| (rpm(lo), rpm(hi))))
            .unwrap_or(DEFAULT_SPEED_RPM);
        let orders = self.campbell_orders(options)?;
        let mut modes = self.modes(&options.modal)?;
        if let Some(kind) = options.kind {
            // A torsional model's modes are all torsion.
            modes.modes.retain(|m| m.kind.unwrap_or(modal::coupled::ModeKind::Torsion) == kind);
            modes.notes.push(format!("only {} modes (--kind)", kind.name()));
        }
        if options.speed_dependent {
            let steps = options.speed_steps.unwrap_or(campbell::SPEED_STEPS);
            let reference = self.system.nodes[self.system.reference].name.clone();
            let modal = options.modal.clone().torsional_only(true);
            return campbell::speed_dependent(
                &self.model,
                &self.system,
                Some(&reference),
                orders,
                speed,
                steps,
                &modal,
            );
        }
        campbell::campbell_of(&modes, orders, speed)
    }

    /// The orders of a Campbell diagram and their sources: those of `options` alone, else the engine's
    /// (`[analysis] orders`, else its default list) and every `[[excitation]]`'s in the reference frame,
    /// else the default orders.
    fn campbell_orders(&self, options: &CampbellOptions) -> Result<Vec<OrderSource>, Error> {
        let engine = self.model.engine.as_ref();
        // Major orders are the engine's property, so an explicit list on an engine model is classed too.
        let classed = |orders: Vec<f64>, source: &str| -> Vec<OrderSource> {
            let major = |q: f64| engine.map(|e| order_classes(e, &[q])[0].major);
            orders.into_iter().map(|q| OrderSource { major: major(q), ..OrderSource::new(q, source) }).collect()
        };
        if let Some(list) = options.orders.clone() {
            return Ok(classed(list, "orders"));
        }
        // `[analysis] orders` stands for the engine's orders (as in the forced response); the sources' orders
        // are added to it.
        let mut orders = match (engine, self.model.analysis.orders.clone()) {
            (_, Some(list)) => classed(list, "orders"),
            (Some(e), None) if e.order_step() > 0.75 => classed((1..=12).map(f64::from).collect(), "engine"),
            (Some(_), None) => classed(campbell::default_orders(), "engine"),
            (None, None) => Vec::new(),
        };
        // The forced response's loads carry each source's order converted to the reference frame (the
        // speed 0 only sets amplitudes, which are not used here).
        let sources = self.system.sources();
        let loads = TorqueSources(sources).loads(&self.system, 0.0)?;
        orders.extend(
            sources.iter().zip(loads).map(|(s, l)| OrderSource::new(l.order, format!("excitation '{}'", s.name))),
        );
        if orders.is_empty() {
            orders = classed(campbell::default_orders(), "orders");
        }
        Ok(orders)
    }

    /// The engine's excitation at `speed_rpm` (rpm): orders, vector sums of all elastic modes, torque over
    /// the cycle, every cylinder firing.
    ///
    /// # Errors
    /// As [`Study::excitation_with`].
    pub fn excitation(&self, speed_rpm: f64) -> Result<ExcitationReport, Error> {
        self.excitation_with(speed_rpm, &ExcitationOptions::default(), &ModalOptions::default())
    }

    /// As [`Study::excitation`] with a misfire or cut-out and the modes of `modal` for the vector sums.
    ///
    /// # Errors
    /// [`Error::Input`] when the model has no `[engine]`, the speed is not positive, or the options do not
    /// fit the engine; modal failures as [`modal::modes`].
    pub fn excitation_with(
        &self,
        speed_rpm: f64,
        options: &ExcitationOptions,
        modal: &ModalOptions,
    ) -> Result<ExcitationReport, Error> {
        let engine = self
            .model
            .engine
            .as_ref()
            .ok_or_else(|| Error::Input(format!("{}: the model has no [engine]", self.source_name())))?;
        if let Some(why) = crate::units::speed_problem(speed_rpm)
            .or((speed_rpm == 0.0).then(|| "the speed must be above 0 rpm".into()))
        {
            return Err(Error::Input(format!("--speed: {why}")));
        }
        let modes = self.modes(modal)?;
        ExcitationReport::new(engine, &modes, speed_rpm, options)
    }

    /// Measured order responses against the model's forced response at the measured speeds and orders
    /// ([`forced::compare`]); a `twist@<a>-<b>` signal adds the twist of that node pair. `torsional_only`
    /// as in [`ForcedOptions`].
    ///
    /// # Errors
    /// As [`Study::forced`].
    pub fn compare_orders(
        &self,
        measured: &[forced::compare::MeasuredPoint],
        torsional_only: bool,
    ) -> Result<(Vec<forced::compare::OrderComparison>, Vec<String>), Error> {
        let mut speeds: Vec<f64> = measured.iter().map(|p| p.speed_rpm).collect();
        speeds.sort_by(f64::total_cmp);
        speeds.dedup();
        let mut orders: Vec<f64> = measured.iter().map(|p| p.order).collect();
        orders.sort_by(f64::total_cmp);
        orders.dedup();
        let mut options = ForcedOptions::default().speed_list_rpm(&speeds).orders(&orders);
        options.torsional_only = torsional_only;
        for p in measured {
            let (quantity, at, _) = forced::compare::model_quantity(&p.signal);
            if quantity != "twist" || self.system.shaft_names.iter().any(|s| s == at) {
                continue;
            }
            let pair = at
                .match_indices('-')
                .map(|(i, _)| (&at[..i], &at[i + 1..]))
                .find(|(a, b)| self.system.node_index(a).is_some() && self.system.node_index(b).is_some());
            if let Some((a, b)) = pair {
                if !options.twists.iter().any(|(x, y)| x == a && y == b) {
                    options.twists.push((a.to_string(), b.to_string()));
                }
            }
        }
        let response = self.forced(&options)?;
        Ok(forced::compare::compare_orders(&response, measured))
    }

    /// Calibration ([`calibrate::calibrate_with`]) against measured natural frequencies, measured order
    /// responses, or both: each order response's residuals are (model - measured) / RMS of its measured
    /// series, so each series weighs the same whatever its unit; their Jacobian by central differences of
    /// the forced response ([`Study::compare_orders`]) of each trial model.
    ///
    /// # Errors
    /// As [`calibrate::calibrate_with`]; [`Error::Input`] when a measured signal or order is not in the
    /// model's forced response.
    pub fn calibrate(
        &self,
        modes: Option<&MeasuredModes>,
        orders: &[forced::compare::MeasuredPoint],
        torsional_only: bool,
        bounds: &[calibrate::Bound],
        options: &calibrate::CalibrateOptions,
    ) -> Result<calibrate::Calibration, Error> {
        let reference = self.system.nodes[self.system.reference].name.clone();
        let mut options = options.clone();
        options.reference.get_or_insert(reference.clone());
        let extra = OrderResiduals { points: orders, torsional_only, reference };
        if !orders.is_empty() {
            extra.residuals(&self.model)?;
        }
        let extra = (!orders.is_empty()).then_some(&extra as &dyn calibrate::ExtraResiduals);
        calibrate::calibrate_with(&self.model, modes, extra, bounds, &options)
    }

    /// The steady-state forced response to the engine and the `[[excitation]]` sources. Without speeds in
    /// `options`, the model's `[analysis] speed_range` in [`DEFAULT_SPEED_STEPS`] steps; the model's
    /// `[analysis] twists` come before those of `options`.
    ///
    /// # Errors
    /// [`Error::Input`] when nothing excites the model, misfire or cut-out is asked for without an engine,
    /// or there are no speeds; otherwise as [`forced::forced_response`].
    pub fn forced(&self, options: &ForcedOptions) -> Result<ForcedResponse, Error> {
        let model = &self.model;
        let mut options = options.clone();
        if options.speeds_rpm.is_empty() {
            let Some((lo, hi)) = model.analysis.speed_range else {
                return Err(Error::Input("give --speed START:STOP:STEP (rpm) or [analysis] speed_range".into()));
            };
            let (lo, hi) = ((lo * RAD_S_TO_RPM * 1e6).round() / 1e6, (hi * RAD_S_TO_RPM * 1e6).round() / 1e6);
            let n = DEFAULT_SPEED_STEPS;
            options.speeds_rpm = (0..=n).map(|i| lo + (hi - lo) * i as f64 / n as f64).collect();
        }
        if model.excitations.is_empty() && model.engine.is_none() {
            return Err(Error::Input(format!(
                "{}: nothing excites the model; add an [engine] or [[excitation]] entries (see docs/model-format.md)",
                self.source_name()
            )));
        }
        let misfire = options.engine.misfire.is_some() || options.engine.cut_out.is_some();
        if misfire && model.engine.is_none() {
            return Err(Error::Input("--misfire and --cut-out need an [engine] in the model".into()));
        }
        options.twists = model.analysis.twists.iter().chain(&options.twists).cloned().collect();
        let sources = TorqueSources(self.system.sources());
        if self.system.crankshaft.is_some() && !options.torsional_only {
            if let Some(e) = &model.engine {
                EngineExcitation::new(e, options.engine)?; // the same checks of misfire and cut-out
            }
            let listed = if options.orders.is_none() { model.analysis.orders.as_deref() } else { None };
            let engine = model.engine.as_ref().map(|e| (e, options.engine, listed));
            return forced::crank::crank_forced_response(&self.system, &sources, engine, &options);
        }
        let engine = model.engine.as_ref().map(|e| EngineExcitation::new(e, options.engine)).transpose()?;
        let mut parts: Vec<&dyn Excitation> = vec![&sources];
        // `[analysis] orders` chooses among the engine's harmonics; each source's order is named in the file
        // (and need not lie on the list's grid, e.g. blade orders through a gear), so it is always kept.
        let analysed = match (&engine, options.orders.is_none(), &model.analysis.orders) {
            (Some(e), true, Some(list)) => Some(OnlyOrders { inner: e, orders: list }),
            _ => None,
        };
        match (&analysed, &engine) {
            (Some(only), _) => parts.push(only),
            (None, Some(e)) => parts.push(e),
            (None, None) => {}
        }
        forced::forced_response(&self.system, &Combined(parts), &options)
    }

    /// The main bearings ([`bearings::main_bearings`]); without speeds in `options`, the model's
    /// `[analysis] speed_range` in [`BEARING_SPEED_STEPS`] steps.
    ///
    /// # Errors
    /// As [`bearings::main_bearings`]; [`Error::Input`] without speeds and without a speed range.
    pub fn bearings(&self, options: &BearingOptions) -> Result<BearingReport, Error> {
        let mut options = options.clone();
        if options.speeds_rpm.is_empty() {
            let Some((lo, hi)) = self.model.analysis.speed_range else {
                return Err(Error::Input("give --speed START:STOP:STEP (rpm) or [analysis] speed_range".into()));
            };
            let (lo, hi) = (lo * RAD_S_TO_RPM, hi * RAD_S_TO_RPM);
            let n = BEARING_SPEED_STEPS;
            options.speeds_rpm =
                (0..=n).map(|i| ((lo + (hi - lo) * i as f64 / n as f64) * 1e6).round() / 1e6).collect();
            options.speeds_rpm.retain(|&s| s > 0.0);
        }
        bearings::main_bearings_with(&self.model, Some(&self.system), &options)
    }

    /// A time-domain run of the model's `[simulation]` with the changes of `options`.
    ///
    /// # Errors
    /// As [`SimulateOptions::resolve`] and [`transient::simulate`].
    pub fn simulate(&self, options: &SimulateOptions) -> Result<Traces, Error> {
        self.simulate_with_progress(options, &mut |_| {})
    }

    /// As [`Study::simulate`], calling `progress` with the fraction done (0..1) about every 1 %.
    ///
    /// # Errors
    /// As [`Study::simulate`].
    pub fn simulate_with_progress(
        &self,
        options: &SimulateOptions,
        progress: &mut dyn FnMut(f64),
    ) -> Result<Traces, Error> {
        let spec = options.resolve(&self.model)?;
        let mut traces = self.simulate_spec(&spec, options.torsional_only, progress)?;
        traces.notes.extend(transient::at_rest_note(&spec));
        Ok(traces)
    }

    /// The run of a resolved spec ([`SimulateOptions::resolve`]): the 3D frame of a `[crankshaft]` unless
    /// `torsional_only` ([`transient::crank`]), else the torsional system.
    ///
    /// # Errors
    /// As [`transient::simulate`] and [`transient::crank::CrankRun::from_spec`].
    pub fn simulate_spec(
        &self,
        spec: &transient::SimulationSpec,
        torsional_only: bool,
        progress: &mut dyn FnMut(f64),
    ) -> Result<Traces, Error> {
        if self.system.crankshaft.is_some() && !torsional_only {
            let mut notes = Vec::new();
            let mut run = transient::crank::CrankRun::from_spec(spec, &mut notes)?;
            run.overhung = self.model.overhung_loads.clone();
            if spec.film_bearings {
                if self.model.main_bearings.is_empty() {
                    return Err(Error::Input(
                        "[simulation] main_bearings = \"film\" needs [[main_bearing]] entries".into(),
                    ));
                }
                run.films = self.model.main_bearings.clone();
            }
            let mut traces = transient::crank::crank_run(&self.system, &run)?;
            progress(1.0);
            traces.notes.extend(notes);
            transient::peak_checks(&self.system, &mut traces);
            return Ok(traces);
        }
        let mut traces = transient::simulate_with_progress(&self.system, spec, progress)?;
        if let Some(c) = &self.system.crankshaft {
            traces.notes.push(format!(
                "the crankshaft '{}' runs as its equivalent torsional chain here (--torsional: the cylinder torques on \
                 its pins)",
                c.name
            ));
        }
        transient::peak_checks(&self.system, &mut traces);
        Ok(traces)
    }

    /// The name the model was read under (its file path), or `model`.
    pub fn source_name(&self) -> &str {
        self.model.source.as_ref().map_or("model", |s| s.name.as_str())
    }
}

/// Measured order responses as calibration residuals (see [`Study::calibrate`]).
struct OrderResiduals<'a> {
    points: &'a [forced::compare::MeasuredPoint],
    torsional_only: bool,
    reference: String,
}

impl calibrate::ExtraResiduals for OrderResiduals<'_> {
    fn residuals(&self, model: &Model) -> Result<Vec<f64>, Error> {
        let study = Study::new(model.clone(), Some(&self.reference))?;
        let (series, missing) = study.compare_orders(self.points, self.torsional_only)?;
        if !missing.is_empty() {
            return Err(Error::Input(missing.join("; ")));
        }
        let mut r = Vec::new();
        for s in &series {
            let n = s.measured.len() as f64;
            let rms = (s.measured.iter().map(|a| a * a).sum::<f64>() / n).sqrt();
            let scale = if rms > 0.0 { rms } else { 1.0 };
            r.extend(s.model.iter().zip(&s.measured).map(|(m, a)| (m - a) / scale));
        }
        Ok(r)
    }
}
