//! Free vibration: natural frequencies, mode shapes, energy distribution, damped frequencies.
//!
//! Solves K phi = w^2 J phi of the assembled [`System`] (reduced to the reference speed). Three exact paths,
//! chosen by [`Method::Auto`] from the structure:
//!
//! | path | when | cost |
//! |---|---|---|
//! | [`Method::Tridiagonal`] | one unbranched chain, every DOF with inertia | O(N^2) for all modes with shapes (faer's tridiagonal divide and conquer on J^-1/2 K J^-1/2) |
//! | [`Method::Bisection`] | a tree (no loop of springs), large N or few modes wanted | O(N m log(1/tol)) for the lowest m modes: Sturm counts on the tree kernel, then inverse iteration |
//! | [`Method::Dense`] | anything else (loops, branched small systems) | O(N^3): massless DOFs condensed statically, then faer's dense symmetric solver |
//!
//! Rigid-body modes (one per part of the system with no spring to the ground) are not computed
//! numerically: they are known exactly (frequency 0, the part turns as one), and reported with
//! `rigid_body = true`. Mode shapes are reported per node in the node's own speed frame, scaled so that the
//! largest |amplitude| is +1. With damping present, the damped frequency and damping ratio of each mode come
//! from the eigenvalues of the first-order (state-space) form, O(N^3) (see [`damped`]).

mod bisection;
pub mod compare;
pub mod coupled;
pub mod damped;
mod dense;
pub mod holzer;
pub mod label;

use serde::ser::{SerializeMap, SerializeStruct};
use serde::{Serialize, Serializer};

use crate::error::Error;
use crate::system::System;
use crate::tree::GROUND;

/// Which eigen solver to use.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Choose from the structure and the number of modes wanted.
    #[default]
    Auto,
    /// Dense symmetric eigen solver, any topology.
    Dense,
    /// Tridiagonal solver, unbranched chains whose DOFs all have inertia.
    Tridiagonal,
    /// Sturm bisection and inverse iteration on the tree kernel; trees only.
    Bisection,
}

/// What to compute: every mode with the automatic solver by default.
///
/// ```
/// let options = holzer::modal::ModalOptions::default().modes(6).max_frequency_hz(500.0);
/// assert_eq!(options.max_modes, Some(6));
/// ```
#[derive(Clone, Debug, Default, PartialEq)]
#[non_exhaustive]
pub struct ModalOptions {
    /// Keep at most this many modes (the lowest, rigid-body modes included).
    pub max_modes: Option<usize>,
    /// Keep only modes with frequency at or below this, Hz.
    pub max_frequency_hz: Option<f64>,
    /// Solver.
    pub method: Method,
    /// Skip the damped (state-space, O(N^3)) frequencies even when the system has damping.
    pub skip_damped: bool,
    /// With a `[crankshaft]`: the modes of its equivalent torsional chain instead of the coupled 3D
    /// modes ([`coupled`]), which [`crate::Study::modes`] gives by default.
    pub torsional_only: bool,
}

impl ModalOptions {
    /// Keep at most the lowest `n` modes (rigid-body modes included).
    pub fn modes(mut self, n: usize) -> Self {
        self.max_modes = Some(n);
        self
    }

    /// Keep only modes at or below `hz` (Hz).
    pub fn max_frequency_hz(mut self, hz: f64) -> Self {
        self.max_frequency_hz = Some(hz);
        self
    }

    /// Use this eigen solver.
    pub fn method(mut self, method: Method) -> Self {
        self.method = method;
        self
    }

    /// The equivalent torsional chain's modes (`true`) instead of a crankshaft's coupled 3D modes.
    pub fn torsional_only(mut self, yes: bool) -> Self {
        self.torsional_only = yes;
        self
    }

    /// Skip (`true`) or compute the damped frequencies.
    pub fn skip_damped(mut self, skip: bool) -> Self {
        self.skip_damped = skip;
        self
    }
}

/// One natural mode.
#[derive(Clone, Debug, PartialEq)]
pub struct Mode {
    /// Position in ascending frequency order, from 0; the same number everywhere in holzer.
    pub index: usize,
    /// 1 for the first elastic mode, 2 for the next, ...; 0 for rigid-body modes. Unlike `index` it does
    /// not change when a ground spring removes a rigid-body mode.
    pub number: usize,
    /// Undamped natural frequency, Hz; exactly 0 for rigid-body modes.
    pub frequency_hz: f64,
    /// True for a rigid-body mode.
    pub rigid_body: bool,
    /// Amplitude of each node in its own speed frame, largest |value| = +1 (order of [`Modes::nodes`]).
    pub shape: Vec<f64>,
    /// Share of the kinetic energy in each node (sums to 1), order of [`Modes::nodes`].
    pub kinetic_energy: Vec<f64>,
    /// Share of the strain energy in each shaft (sums to 1; all 0 for rigid-body modes), order of
    /// [`Modes::shafts`].
    pub strain_energy: Vec<f64>,
    /// Damped natural frequency, Hz, when the system has damping; `Some(0.0)` for an overdamped mode.
    pub damped_frequency_hz: Option<f64>,
    /// Damping ratio (fraction of critical), when the system has damping.
    pub damping_ratio: Option<f64>,
    /// Shape in the DOF coordinates of the reduced system (reference frame), J-normalised.
    pub dof_shape: Vec<f64>,
    /// Kinetic-energy shares by direction, for the coupled 3D model of a `[crankshaft]` ([`coupled`]).
    pub direction_energy: Option<coupled::DirectionEnergy>,
    /// The direction with the largest share, for the coupled 3D model.
    pub kind: Option<coupled::ModeKind>,
    /// What the shape says about the mode ([`label::label`]): where its vibration nodes lie, the element
    /// with most strain energy, the inertia that swings most.
    pub label: String,
    /// The spring elements (shafts, dampers, couplings) that hold a vibration node, by name, in the
    /// system's order ([`label::vibration_nodes`]).
    pub nodes_in: Vec<String>,
}

/// The result of a modal analysis.
#[derive(Clone, Debug, PartialEq)]
pub struct Modes {
    /// Node names, in the order of [`Mode::shape`].
    pub nodes: Vec<String>,
    /// Shaft names, in the order of [`Mode::strain_energy`].
    pub shafts: Vec<String>,
    /// Name of the reference node.
    pub reference: String,
    /// The solver used.
    pub method: Method,
    /// Modes in ascending frequency.
    pub modes: Vec<Mode>,
    /// Remarks on what could not be computed (e.g. damped frequencies skipped).
    pub notes: Vec<String>,
}

/// Memory a modal analysis may take for its matrices and results, bytes (4 GiB): above it the analysis
/// is refused before it allocates, with the option to change named.
pub const MEMORY_LIMIT_BYTES: f64 = 4.0 * 1024.0 * 1024.0 * 1024.0;

/// `Err` naming the method, the DOF count and the way out when `bytes` exceeds [`MEMORY_LIMIT_BYTES`].
fn affordable(method: &str, dofs: usize, bytes: f64) -> Result<(), Error> {
    if bytes <= MEMORY_LIMIT_BYTES {
        return Ok(());
    }
    Err(Error::Input(format!(
        "the {method} modal solver needs about {:.1} GB for {dofs} DOFs (limit {:.0} GB): use the default method \
         (auto) or bisection with a number of modes (--modes), or fewer DOFs (segments)",
        bytes / 1e9,
        MEMORY_LIMIT_BYTES / 1e9
    )))
}

/// Relative tolerance of the computed eigenvalues of the bisection path before refinement.
const BISECTION_TOLERANCE: f64 = 1e-9;
/// Above this many DOFs, `Auto` prefers bisection on trees when not all modes are wanted.
const LARGE: usize = 600;
/// Up to this many DOFs with mass, all modes are computed by default.
pub const ALL_MODES_UP_TO: usize = 2000;
/// Modes computed by default above [`ALL_MODES_UP_TO`].
pub const LARGE_DEFAULT_MODES: usize = 50;
/// Above this many DOFs, the damped (state-space) analysis is skipped.
const DAMPED_LIMIT: usize = 1500;

/// Natural frequencies and mode shapes of `system`.
///
/// # Errors
/// [`Error::Input`] when the chosen `method` does not fit the system (e.g. tridiagonal for a tree);
/// [`Error::Analysis`] when the eigen solver fails.
///
/// ```
/// use holzer::{Model, System, modal};
/// let model = Model::from_toml(r#"
///     [[inertia]]
///     name = "engine"
///     inertia = 0.001
///     [[inertia]]
///     name = "receiver"
///     inertia = 0.002
///     [[shaft]]
///     between = ["engine", "receiver"]
///     compliance = "4e-5 rad/(N m)"
/// "#, "two-mass").unwrap();
/// let system = System::new(&model, None).unwrap();
/// let modes = modal::modes(&system, &modal::ModalOptions::default()).unwrap();
/// assert!(modes.modes[0].rigid_body);
/// assert!((modes.modes[1].frequency_hz - 974.62).abs() < 0.01);
/// ```
pub fn modes(system: &System, options: &ModalOptions) -> Result<Modes, Error> {
    let n = system.dofs();
    let rigid = rigid_shapes(system);
    let finite = system.inertia.iter().filter(|&&j| j > 0.0).count();
    let massless = finite < n;
    let is_chain = system.topology.chain.is_some();
    let is_tree = system.topology.is_tree;

    let mut notes = Vec::new();
    // All modes of a big model are N^2 numbers nobody reads: the lowest ones unless asked otherwise.
    let max_modes = match (options.max_modes, options.max_frequency_hz) {
        (None, None) if finite > ALL_MODES_UP_TO => {
            notes.push(format!(
                "{finite} DOFs: only the lowest {LARGE_DEFAULT_MODES} modes computed (ask for more with \
                 modes = N, --modes N, or a frequency limit)"
            ));
            Some(LARGE_DEFAULT_MODES)
        }
        (m, _) => m,
    };
    // Each mode keeps a shape, a DOF shape, kinetic and strain energy shares: about 4 N numbers.
    let kept = max_modes.unwrap_or(finite).min(finite);
    if 32.0 * kept as f64 * n as f64 > MEMORY_LIMIT_BYTES {
        return Err(Error::Input(format!(
            "{kept} modes of {n} DOFs would hold about {:.1} GB of shapes and energies (limit {:.0} GB): ask \
             for fewer modes (--modes) or a frequency limit",
            32.0 * kept as f64 * n as f64 / 1e9,
            MEMORY_LIMIT_BYTES / 1e9
        )));
    }
    // How many elastic modes are wanted, for the partial (bisection) path.
    let wanted_total = max_modes.unwrap_or(usize::MAX).min(finite);
    let partial = wanted_total < finite || options.max_frequency_hz.is_some();
    let method = match options.method {
        Method::Auto => {
            if is_tree && n > LARGE && (partial || !is_chain || massless) {
                Method::Bisection
            } else if is_chain && !massless {
                Method::Tridiagonal
            } else {
                Method::Dense
            }
        }
        Method::Tridiagonal if !is_chain || massless => {
            return Err(Error::Input(
                "the tridiagonal solver needs one unbranched chain whose nodes all have inertia".into(),
            ))
        }
        Method::Bisection if !is_tree => {
            return Err(Error::Input("the bisection solver needs a tree (no loop of shafts)".into()))
        }
        m => m,
    };

    let r = rigid.len();
    let limit_s = options.max_frequency_hz.map(|f| (2.0 * std::f64::consts::PI * f).powi(2));
    let mut method = method;
    let pairs: Vec<(f64, Vec<f64>)> = match method {
        Method::Bisection => bisection::lowest(system, &rigid, wanted_total.saturating_sub(r), limit_s)?,
        Method::Tridiagonal => match dense::tridiagonal(system, r) {
            Ok(pairs) => pairs,
            // QR can fail to converge on values that span many orders of magnitude; Sturm bisection
            // on the same chain has no iteration to fail.
            Err(Error::Analysis(why)) if options.method == Method::Auto => {
                notes.push(format!("{why}; bisection used instead"));
                method = Method::Bisection;
                bisection::lowest(system, &rigid, wanted_total.saturating_sub(r), limit_s)?
            }
            Err(e) => return Err(e),
        },
        _ => dense::dense(system, r)?,
    };

    let layout = Layout::new(system);
    let mut modes = Vec::with_capacity(r + pairs.len());
    for phi in &rigid {
        modes.push(layout.mode(0.0, phi.clone(), true));
    }
    // Shapes in own frames and energy shares, O(N) per mode and independent: in parallel when many.
    let elastic =
        |(lambda, phi): (f64, Vec<f64>)| layout.mode(lambda.max(0.0).sqrt() / (2.0 * std::f64::consts::PI), phi, false);
    if pairs.len() >= 256 && rayon::current_num_threads() > 1 {
        use rayon::prelude::*;
        modes.par_extend(pairs.into_par_iter().with_min_len(16).map(elastic));
    } else {
        modes.extend(pairs.into_iter().map(elastic));
    }
    if let Some(fmax) = options.max_frequency_hz {
        modes.retain(|m| m.frequency_hz <= fmax);
    }
    if let Some(k) = max_modes {
        modes.truncate(k);
    }
    let mut elastic = 0;
    for (i, m) in modes.iter_mut().enumerate() {
        m.index = i;
        elastic += usize::from(!m.rigid_body);
        m.number = if m.rigid_body { 0 } else { elastic };
    }

    if system.has_damping() && !options.skip_damped {
        if n > DAMPED_LIMIT {
            notes.push(format!(
                "damped frequencies not computed: {n} DOFs is above the state-space limit of {DAMPED_LIMIT}"
            ));
        } else {
            match damped::damped_eigenvalues(system) {
                Ok(eigs) => damped::assign(&mut modes, &eigs, finite - r),
                Err(why) => notes.push(format!("damped frequencies not computed: {why}")),
            }
        }
    }
    Ok(labelled(
        system,
        Modes {
            nodes: system.nodes.iter().map(|n| n.name.clone()).collect(),
            shafts: system.shaft_names.clone(),
            reference: system.nodes[system.reference].name.clone(),
            method,
            modes,
            notes,
        },
    ))
}

/// `modes` with every mode's [`Mode::label`] set.
pub(crate) fn labelled(system: &System, mut modes: Modes) -> Modes {
    let one = |m: &Mode| {
        let nodes = label::vibration_nodes(system, m);
        let names: Vec<String> = nodes.1.iter().map(|&e| system.shaft_names[e].clone()).collect();
        (label::describe(system, &modes, m, &nodes), names)
    };
    let labels: Vec<(String, Vec<String>)> = if modes.modes.len() >= 256 && rayon::current_num_threads() > 1 {
        use rayon::prelude::*;
        modes.modes.par_iter().with_min_len(16).map(one).collect()
    } else {
        modes.modes.iter().map(one).collect()
    };
    for (m, (l, names)) in modes.modes.iter_mut().zip(labels) {
        m.label = l;
        m.nodes_in = names;
    }
    modes
}

/// Exact rigid-body shapes: one per free component, that component turning as one (J-normalised).
fn rigid_shapes(system: &System) -> Vec<Vec<f64>> {
    let t = &system.topology;
    (0..t.grounded.len())
        .filter(|&c| !t.grounded[c])
        .map(|c| {
            let mass: f64 = (0..system.dofs()).filter(|&d| t.component[d] == c).map(|d| system.inertia[d]).sum();
            let v = 1.0 / mass.sqrt();
            (0..system.dofs()).map(|d| if t.component[d] == c { v } else { 0.0 }).collect()
        })
        .collect()
}

/// The system's nodes and springs in flat arrays, built once per analysis: turning N DOF vectors into
/// shapes and energy shares is then a few passes over contiguous memory (O(N) per mode).
struct Layout {
    dof: Vec<usize>,
    ratio: Vec<f64>,
    inertia: Vec<f64>,
    springs: Vec<(usize, usize, f64, usize)>,
    shafts: usize,
}

impl Layout {
    fn new(system: &System) -> Layout {
        Layout {
            dof: system.nodes.iter().map(|n| n.dof).collect(),
            ratio: system.nodes.iter().map(|n| n.ratio).collect(),
            inertia: system.nodes.iter().map(|n| n.inertia).collect(),
            springs: system
                .springs
                .iter()
                .map(|s| (s.dofs[0].unwrap_or(GROUND), s.dofs[1].unwrap_or(GROUND), s.stiffness, s.element))
                .collect(),
            shafts: system.shaft_names.len(),
        }
    }

    fn mode(&self, frequency_hz: f64, dof_shape: Vec<f64>, rigid_body: bool) -> Mode {
        let mut shape: Vec<f64> = self.dof.iter().zip(&self.ratio).map(|(&d, &r)| r * dof_shape[d]).collect();
        let (mut big, mut at) = (0.0_f64, 0);
        for (i, v) in shape.iter().enumerate() {
            if v.abs() > big * (1.0 + 1e-12) {
                big = v.abs();
                at = i;
            }
        }
        if big > 0.0 {
            let scale = 1.0 / shape[at];
            shape.iter_mut().for_each(|v| *v *= scale);
            shape[at] = 1.0;
        }
        // Kinetic energy per node in its own frame, J_i (n_i phi)^2 / 2 (the 1/2 and w^2 cancel in shares).
        let mut kinetic: Vec<f64> = self
            .dof
            .iter()
            .zip(&self.ratio)
            .zip(&self.inertia)
            .map(|((&d, &r), &j)| j * (r * dof_shape[d]).powi(2))
            .collect();
        normalise_shares(&mut kinetic);
        let mut strain = vec![0.0; self.shafts];
        if !rigid_body {
            let at = |d: usize| if d == GROUND { 0.0 } else { dof_shape[d] };
            for &(a, b, k, shaft) in &self.springs {
                strain[shaft] += k * (at(a) - at(b)).powi(2);
            }
            normalise_shares(&mut strain);
        }
        Mode {
            index: 0,
            number: 0,
            frequency_hz,
            rigid_body,
            shape,
            kinetic_energy: kinetic,
            strain_energy: strain,
            damped_frequency_hz: None,
            damping_ratio: None,
            dof_shape,
            direction_energy: None,
            kind: None,
            label: String::new(),
            nodes_in: Vec::new(),
        }
    }
}

fn normalise_shares(v: &mut [f64]) {
    let total: f64 = v.iter().sum();
    if total > 0.0 {
        v.iter_mut().for_each(|x| *x /= total);
    }
}

/// Serialises a list of values as a JSON object keyed by name, in order.
struct Named<'a>(&'a [String], &'a [f64]);

impl Serialize for Named<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(self.0.len()))?;
        for (k, v) in self.0.iter().zip(self.1) {
            m.serialize_entry(k, v)?;
        }
        m.end()
    }
}

struct ModeJson<'a>(&'a Modes, &'a Mode);

impl Serialize for ModeJson<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let (all, m) = (self.0, self.1);
        let mut st = s.serialize_struct("Mode", 11)?;
        st.serialize_field("index", &m.index)?;
        st.serialize_field("number", &m.number)?;
        st.serialize_field("frequency_hz", &m.frequency_hz)?;
        st.serialize_field("rigid_body", &m.rigid_body)?;
        st.serialize_field("shape", &Named(&all.nodes, &m.shape))?;
        st.serialize_field("kinetic_energy", &Named(&all.nodes, &m.kinetic_energy))?;
        st.serialize_field("strain_energy", &Named(&all.shafts, &m.strain_energy))?;
        st.serialize_field("damped_frequency_hz", &m.damped_frequency_hz)?;
        st.serialize_field("damping_ratio", &m.damping_ratio)?;
        st.serialize_field("label", &m.label)?;
        st.serialize_field("nodes_in", &m.nodes_in)?;
        if let (Some(d), Some(k)) = (&m.direction_energy, &m.kind) {
            st.serialize_field("direction_energy", d)?;
            st.serialize_field("kind", k)?;
        }
        st.end()
    }
}

/// JSON form: `{"reference": ..., "method": ..., "modes": [{"index": 0, "number": 0, "frequency_hz": 0.0, "rigid_body":
/// true, "shape": {"engine": 1.0, ...}, "kinetic_energy": {...}, "strain_energy": {...},
/// "damped_frequency_hz": null, "damping_ratio": null}, ...], "notes": [...]}`.
impl Serialize for Modes {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut st = s.serialize_struct("Modes", 4)?;
        st.serialize_field("reference", &self.reference)?;
        st.serialize_field("method", &self.method)?;
        let list: Vec<ModeJson> = self.modes.iter().map(|m| ModeJson(self, m)).collect();
        st.serialize_field("modes", &list)?;
        st.serialize_field("notes", &self.notes)?;
        st.end()
    }
}
