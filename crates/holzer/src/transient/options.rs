//! [`SimulateOptions`]: what a caller changes on the model file's `[simulation]` for one run.

use crate::error::Error;
use crate::model::simulation::SimulationSpec;
use crate::model::Model;

/// Changes to the model's `[simulation]` for one run, as `holzer simulate`'s flags make them. Each `Some`
/// or non-empty field replaces the file's value; the default runs the file's `[simulation]` as it is.
///
/// ```
/// let options = holzer::transient::SimulateOptions::default().duration(0.01).step(3e-6).record("torque@coupling");
/// assert_eq!(options.record, vec!["torque@coupling".to_string()]);
/// ```
#[derive(Clone, Debug, Default, PartialEq)]
#[non_exhaustive]
pub struct SimulateOptions {
    /// A whole spec to run instead of the file's `[simulation]`.
    pub spec: Option<SimulationSpec>,
    /// Duration, s.
    pub duration: Option<f64>,
    /// Time step, s.
    pub step: Option<f64>,
    /// `quantity@place` names to record (replaces the file's `record`; the traces of the comparisons are
    /// added).
    pub record: Vec<String>,
    /// Pairs of recorded traces to compare (replaces the file's `compare`).
    pub compare: Vec<(String, String)>,
    /// Start of the comparison window, s.
    pub compare_from: Option<f64>,
    /// Misfiring cylinder (from 1).
    pub misfire: Option<usize>,
    /// Cut-out cylinder (from 1).
    pub cut_out: Option<usize>,
    /// Speed of the reference node at t = 0, rad/s (replaces the file's `initial_speed`).
    pub initial_speed: Option<f64>,
    /// Record every k-th step (replaces the file's `record_every`), >= 1.
    pub record_every: Option<usize>,
    /// With a `[crankshaft]`: integrate its equivalent torsional chain instead of the 3D frame.
    pub torsional_only: bool,
}

impl SimulateOptions {
    /// Run this spec instead of the file's `[simulation]`.
    pub fn spec(mut self, spec: SimulationSpec) -> Self {
        self.spec = Some(spec);
        self
    }

    /// Duration, s.
    pub fn duration(mut self, seconds: f64) -> Self {
        self.duration = Some(seconds);
        self
    }

    /// Time step, s.
    pub fn step(mut self, seconds: f64) -> Self {
        self.step = Some(seconds);
        self
    }

    /// Also record `quantity@place` (the first call replaces the file's list).
    pub fn record(mut self, name: &str) -> Self {
        self.record.push(name.to_string());
        self
    }

    /// Compare trace `other` against `reference` (both recorded).
    pub fn compare(mut self, reference: &str, other: &str) -> Self {
        self.compare.push((reference.to_string(), other.to_string()));
        self
    }

    /// Start of the comparison window, s.
    pub fn compare_from(mut self, seconds: f64) -> Self {
        self.compare_from = Some(seconds);
        self
    }

    /// Cylinder `n` (from 1) misfires.
    pub fn misfire(mut self, n: usize) -> Self {
        self.misfire = Some(n);
        self
    }

    /// Cylinder `n` (from 1) is cut out.
    pub fn cut_out(mut self, n: usize) -> Self {
        self.cut_out = Some(n);
        self
    }

    /// Record every `k`-th step (and the last).
    pub fn record_every(mut self, k: usize) -> Self {
        self.record_every = Some(k);
        self
    }

    /// Start turning at `speed` (rad/s of the reference node).
    pub fn initial_speed(mut self, speed: f64) -> Self {
        self.initial_speed = Some(speed);
        self
    }

    /// The spec of the run: the file's `[simulation]` (or [`SimulateOptions::spec`]) with these changes.
    /// Without either, a duration and a step make a run with the engine firing and the sources acting.
    ///
    /// # Errors
    /// [`Error::Input`] when there is no spec and no duration and step, when misfire or cut-out is asked for
    /// without an engine that fires in the run, or when the step is larger than the duration.
    pub fn resolve(&self, model: &Model) -> Result<SimulationSpec, Error> {
        let base = self.spec.as_ref().or(model.simulation.as_ref());
        let mut spec = match (base, self.duration, self.step) {
            (Some(s), _, _) => s.clone(),
            (None, Some(_), Some(_)) => {
                let mut s = SimulationSpec::new(1.0, 1.0);
                s.engine = model.engine.as_ref().map(|_| Default::default());
                s.excitations = true;
                s
            }
            (None, _, _) => {
                let file = model.source.as_ref().map_or("model", |s| s.name.as_str());
                return Err(Error::Input(format!(
                    "{file}: no [simulation] table; add one (see docs/model-format.md) or give --duration and --step"
                )));
            }
        };
        if let Some(d) = self.duration {
            spec.duration = d;
        }
        if let Some(h) = self.step {
            spec.step = h;
        }
        if let Some(ad) = spec.adaptive.as_mut() {
            // The limits follow the step and the duration as in the model file (docs/model-format.md).
            ad.min_step = spec.step * 1e-3;
            ad.max_step = spec.duration / 10.0;
            ad.max_step = ad.max_step.max(spec.step);
        }

        if !self.record.is_empty() {
            spec.record = self.record.clone();
        }
        if let Some(k) = self.record_every {
            spec.record_every = k;
        }
        if !self.compare.is_empty() {
            spec.compare = self.compare.clone();
        }
        if let Some(f) = self.compare_from {
            spec.compare_from = f;
        }
        if let Some(w) = self.initial_speed {
            if !w.is_finite() {
                return Err(Error::Input(format!("the initial speed must be finite, got {w} rad/s")));
            }
            spec.initial.speed = w;
        }
        // A chosen record list keeps the compared traces: `--record x` on a file that compares y and z
        // records x, y and z rather than failing on the file's comparison.
        if !spec.record.is_empty() {
            for name in spec.compare.iter().flat_map(|(a, b)| [a, b]) {
                if !spec.record.contains(name) {
                    spec.record.push(name.clone());
                }
            }
        }
        if self.misfire.is_some() || self.cut_out.is_some() {
            let Some(opts) = spec.engine.as_mut() else {
                return Err(Error::Input(
                    "--misfire and --cut-out need an [engine] that fires in the simulation".into(),
                ));
            };
            opts.misfire = self.misfire;
            opts.cut_out = self.cut_out;
        }
        if spec.step > spec.duration {
            return Err(Error::Input(format!(
                "the step ({} s) is larger than the duration ({} s)",
                spec.step, spec.duration
            )));
        }
        Ok(spec)
    }
}

/// A note for a run that starts at rest, untwisted, with nothing to set it turning (no drive, no load torque): its
/// traces are the engine's and the sources' torques at zero speed, often next to nothing, which looks like
/// a result. `None` for any other run.
pub fn at_rest_note(spec: &SimulationSpec) -> Option<String> {
    let still =
        |n: &crate::model::simulation::NodeState| n.speed.unwrap_or(0.0) == 0.0 && n.angle.unwrap_or(0.0) == 0.0;
    let at_rest = spec.initial.speed == 0.0 && spec.initial.nodes.iter().all(still) && !spec.periodic_start;
    (at_rest && spec.drives.is_empty() && spec.torques.is_empty()).then(|| {
        "the run starts at rest and nothing drives it (initial speed 0, no drive, no load torque): give an \
         initial speed (--initial-speed, [simulation] initial_speed) or a [[simulation.drive]]"
            .to_string()
    })
}
