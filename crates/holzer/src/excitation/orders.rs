//! Orders of the engine torque (FFT of one cycle), vector sums against mode shapes, major and minor orders.
//!
//! Phase convention: with `phi` the crank angle from cylinder 1's firing TDC (`phi = Omega t` at constant
//! speed), the torque of cylinder `j` is `T_j(phi) = mean_j + sum_q Re(A_jq exp(i q phi))`; a cylinder that
//! fires `alpha_j` later than cylinder 1 and is otherwise identical has `A_jq = A_1q exp(-i q alpha_j)`.
//! In real form `Re(A e^{i q phi}) = |A| cos(q phi + arg A)`: the phase is that of a cosine.

use std::f64::consts::PI;
use std::sync::Arc;

use faer::c64;
use realfft::{RealFftPlanner, RealToComplex};
use serde::Serialize;

use super::{CylinderState, Engine, ExcitationOptions, GasShape};
use crate::error::Error;

/// Highest order (per revolution) the analysis gives by default.
pub const DEFAULT_MAX_ORDER: f64 = 24.0;

/// Samples per revolution of the crank (so 4096 per four-stroke cycle, 0.18 deg apart).
const SAMPLES_PER_REV: usize = 2048;

/// One order of a torque: complex amplitude `A` with `T(phi) = mean + sum Re(A e^{i q phi})`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Harmonic {
    /// Order q, per revolution.
    pub order: f64,
    /// Re A, N m.
    pub re: f64,
    /// Im A, N m.
    pub im: f64,
    /// |A|, N m.
    pub amplitude: f64,
    /// arg A, deg, in (-180, 180]: the order is |A| cos(q phi + phase).
    pub phase_deg: f64,
}

impl Harmonic {
    fn new(order: f64, a: c64) -> Harmonic {
        Harmonic { order, re: a.re, im: a.im, amplitude: a.norm(), phase_deg: a.arg().to_degrees() }
    }

    /// The complex amplitude A, N m.
    pub fn complex(&self) -> c64 {
        c64::new(self.re, self.im)
    }
}

/// Mean and orders of one torque.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct OrderSpectrum {
    /// Mean over the cycle, N m.
    pub mean: f64,
    /// One per order of [`EngineOrders::orders`], in that order.
    pub harmonics: Vec<Harmonic>,
}

/// The orders of one cylinder's torque in the crankshaft's angle (firing phase applied).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CylinderOrders {
    /// Cylinder number, from 1.
    pub cylinder: usize,
    /// Node (index into the model's inertias) the torque acts on.
    pub node: usize,
    /// Crank angle of its firing TDC, deg.
    pub firing_angle_deg: f64,
    /// `"firing"`, `"misfire"` or `"cut_out"`.
    pub state: &'static str,
    /// Mean and orders of its total (gas + inertia) torque, phases relative to cylinder 1's firing TDC.
    pub torque: OrderSpectrum,
}

/// The excitation of an engine at one speed.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EngineOrders {
    /// Speed, rad/s.
    pub speed: f64,
    /// Speed, rpm.
    pub speed_rpm: f64,
    /// The orders analysed, per revolution: 0.5, 1, 1.5, ... (four-stroke) or 1, 2, ... (two-stroke).
    pub orders: Vec<f64>,
    /// Every cylinder, in cylinder order.
    pub cylinders: Vec<CylinderOrders>,
    /// Sum over the cylinders (a rigid crankshaft's total), N m.
    pub total: OrderSpectrum,
    /// Gas torque of a single firing cylinder in its own angle (from its firing TDC), N m.
    pub single_cylinder_gas: OrderSpectrum,
    /// Inertia torque of a single cylinder in its own angle, N m.
    pub single_cylinder_inertia: OrderSpectrum,
    /// Gas plus inertia torque of a single firing cylinder in its own angle, N m.
    pub single_cylinder: OrderSpectrum,
}

impl EngineOrders {
    /// Complex amplitude A_jq of cylinder `j` (0-based) at order index `k` (into [`EngineOrders::orders`]),
    /// N m.
    pub fn amplitude(&self, j: usize, k: usize) -> c64 {
        self.cylinders[j].torque.harmonics[k].complex()
    }

    /// Index of order `q` in [`EngineOrders::orders`], if analysed (to 1e-9).
    pub fn order_index(&self, q: f64) -> Option<usize> {
        self.orders.iter().position(|&o| (o - q).abs() <= 1e-9)
    }
}

/// Order analysis of one engine: the FFT is planned once and reused for every speed. The inertia torque
/// of a cylinder at constant speed is m_rec w^2 times a function of the angle, so its spectrum is
/// transformed once at 1 rad/s and scaled by w^2; the gas torque at a speed is a weighted sum of
/// speed-independent shapes (a measured curve or two, the built-in model, the
/// motored curve at two intake pressures), each transformed once; a cylinder's total is gas + inertia (the
/// FFT is linear). A sweep over speeds thus costs a few FFTs in all, then O(orders) per speed.
pub struct OrderAnalyzer<'a> {
    engine: &'a Engine,
    fft: Arc<dyn RealToComplex<f64>>,
    input: Vec<f64>,
    spectrum: Vec<c64>,
    scratch: Vec<c64>,
    max_order: f64,
    /// The `k_max` the cached spectra were made for.
    cached_k_max: usize,
    /// The inertia torque's spectrum at 1 rad/s.
    unit_inertia: Option<(f64, Vec<c64>)>,
    /// e^{-i q alpha_j} per cylinder j and order q.
    phases: Vec<Vec<c64>>,
    /// The spectra of the gas shapes met so far (see [`Engine::gas_shapes`]): speed-independent.
    gas_shapes: Vec<(GasShape, (f64, Vec<c64>))>,
}

impl<'a> OrderAnalyzer<'a> {
    /// An analyzer for `engine` with 2048 samples per revolution and orders up to [`DEFAULT_MAX_ORDER`].
    pub fn new(engine: &'a Engine) -> OrderAnalyzer<'a> {
        OrderAnalyzer::with_samples(engine, SAMPLES_PER_REV * engine.spec().strokes as usize / 2)
    }

    /// An analyzer with `samples` samples per working cycle (at least 16; a power of two is fastest).
    pub fn with_samples(engine: &'a Engine, samples: usize) -> OrderAnalyzer<'a> {
        let samples = samples.max(16);
        let fft = RealFftPlanner::<f64>::new().plan_fft_forward(samples);
        let input = fft.make_input_vec();
        let spectrum = fft.make_output_vec();
        let scratch = fft.make_scratch_vec();
        OrderAnalyzer {
            engine,
            fft,
            input,
            spectrum,
            scratch,
            max_order: DEFAULT_MAX_ORDER,
            cached_k_max: 0,
            unit_inertia: None,
            phases: Vec::new(),
            gas_shapes: Vec::new(),
        }
    }

    /// Sets the highest order analysed (per revolution); capped below the Nyquist order of the sampling.
    pub fn max_order(mut self, max_order: f64) -> OrderAnalyzer<'a> {
        self.max_order = max_order;
        self
    }

    /// Samples per working cycle.
    pub fn samples(&self) -> usize {
        self.input.len()
    }

    /// FFT of one sampled function of the local angle over the cycle: (mean, C_k for k = 1..=k_max).
    fn spectrum_of(&mut self, k_max: usize, f: impl Fn(f64) -> f64) -> (f64, Vec<c64>) {
        let n = self.input.len();
        let step = self.engine.cycle_angle() / n as f64;
        for (i, x) in self.input.iter_mut().enumerate() {
            *x = f(i as f64 * step);
        }
        self.fft
            .process_with_scratch(&mut self.input, &mut self.spectrum, &mut self.scratch)
            .expect("buffers made by the plan");
        let scale = 2.0 / n as f64;
        let mean = self.spectrum[0].re / n as f64;
        let c = (1..=k_max).map(|k| self.spectrum[k] * scale).collect();
        (mean, c)
    }

    /// The gas torque's spectrum of a cylinder in `state` at `speed`: the weighted sum of its shapes'
    /// spectra, each transformed the first time it is met.
    fn gas_spectrum(&mut self, speed: f64, state: CylinderState, k_max: usize) -> (f64, Vec<c64>) {
        let mut mean = 0.0;
        let mut c = vec![c64::new(0.0, 0.0); k_max];
        for (shape, w) in self.engine.gas_shapes(speed, state) {
            if w == 0.0 {
                continue;
            }
            let at = match self.gas_shapes.iter().position(|(s, _)| *s == shape) {
                Some(at) => at,
                None => {
                    let e = self.engine;
                    let spectrum = self.spectrum_of(k_max, |theta| e.gas_of(shape, theta));
                    self.gas_shapes.push((shape, spectrum));
                    self.gas_shapes.len() - 1
                }
            };
            let (m, s) = &self.gas_shapes[at].1;
            mean += w * m;
            for (ck, sk) in c.iter_mut().zip(s) {
                *ck += sk * w;
            }
        }
        (mean, c)
    }

    /// The spectra of one speed: the orders, and per cylinder state (firing, misfire, cut-out when
    /// present under `options`) the local (mean, C_k) of its total torque.
    fn state_spectra(&mut self, speed: f64, options: &ExcitationOptions) -> Result<Spectra, Error> {
        if !(speed.is_finite() && speed >= 0.0) {
            return Err(Error::Input(format!("the engine speed must be finite and >= 0, got {speed} rad/s")));
        }
        let e = self.engine;
        e.check_options(options)?;
        let step = e.order_step();
        let n = self.input.len();
        let nyquist = (n / 2).saturating_sub(1);
        let k_max = ((self.max_order / step + 1e-9).floor().max(0.0) as usize).min(nyquist);
        let orders: Vec<f64> = (1..=k_max).map(|k| k as f64 * step).collect();
        if self.cached_k_max != k_max || self.unit_inertia.is_none() {
            self.gas_shapes.clear();
            self.unit_inertia = Some(self.spectrum_of(k_max, |theta| e.inertia_torque(theta, 1.0)));
            // The firing phase e^{-i q alpha_j} of every cylinder and order: independent of speed.
            self.phases = (e.spec().firing_angles.iter())
                .map(|&alpha| orders.iter().map(|&q| c64::from_polar(1.0, -q * alpha)).collect())
                .collect();
            self.cached_k_max = k_max;
        }
        let (m1, c1) = self.unit_inertia.as_ref().expect("made above");
        let w2 = speed * speed;
        let inertia = (m1 * w2, c1.iter().map(|c| c * w2).collect::<Vec<c64>>());
        let plus = |(gm, gc): (f64, Vec<c64>)| -> (f64, Vec<c64>) {
            (gm + inertia.0, gc.iter().zip(&inertia.1).map(|(g, i)| g + i).collect())
        };
        let gas = self.gas_spectrum(speed, CylinderState::Firing, k_max);
        let firing = plus(gas.clone());
        let misfire = options.misfire.map(|_| plus(self.gas_spectrum(speed, CylinderState::Misfire, k_max)));
        let cut_out = options.cut_out.map(|_| inertia.clone());
        Ok(Spectra { orders, gas, inertia, firing, misfire, cut_out })
    }

    /// The complex order amplitudes A_jq of every cylinder at `speed` (rad/s) under `options`, in the
    /// crankshaft's angle (firing phase applied): `(orders, a)` with `a[j][k]` cylinder j's at order k, N m.
    /// What [`OrderAnalyzer::orders`] reports without the magnitudes, phases and sums: the cheap path for
    /// a forced response over many speeds (O(cylinders x orders) per speed after the first).
    ///
    /// # Errors
    /// As [`OrderAnalyzer::orders`].
    pub fn amplitudes(&mut self, speed: f64, options: &ExcitationOptions) -> Result<(Vec<f64>, Vec<Vec<c64>>), Error> {
        let s = self.state_spectra(speed, options)?;
        let e = self.engine;
        let a = (0..e.cylinder_count())
            .map(|j| {
                let (_, c) = s.of(e.state(j, options));
                c.iter().zip(&self.phases[j]).map(|(ck, p)| ck * p).collect()
            })
            .collect();
        Ok((s.orders, a))
    }

    /// Complex order amplitudes of every cylinder at `speed` (rad/s) under `options`.
    ///
    /// # Errors
    /// [`Error::Input`] for a negative or non-finite speed, or options that do not fit the engine.
    pub fn orders(&mut self, speed: f64, options: &ExcitationOptions) -> Result<EngineOrders, Error> {
        let Spectra { orders, gas, inertia, firing, misfire, cut_out } = self.state_spectra(speed, options)?;
        let e = self.engine;
        let k_max = orders.len();
        let mut total_mean = 0.0;
        let mut total = vec![c64::new(0.0, 0.0); k_max];
        let mut cylinders = Vec::with_capacity(e.cylinder_count());
        for j in 0..e.cylinder_count() {
            let state = e.state(j, options);
            let (mean, c) = match state {
                CylinderState::Firing => &firing,
                CylinderState::Misfire => misfire.as_ref().expect("computed for the misfire"),
                CylinderState::CutOut => cut_out.as_ref().expect("computed for the cut-out"),
            };
            let alpha = e.spec().firing_angles[j];
            let harmonics: Vec<Harmonic> = c
                .iter()
                .zip(&orders)
                .zip(total.iter_mut())
                .zip(&self.phases[j])
                .map(|(((ck, &q), tot), p)| {
                    let a = ck * p;
                    *tot += a;
                    Harmonic::new(q, a)
                })
                .collect();
            total_mean += mean;
            cylinders.push(CylinderOrders {
                cylinder: j + 1,
                node: e.spec().cylinders[j],
                firing_angle_deg: alpha.to_degrees(),
                state: match state {
                    CylinderState::Firing => "firing",
                    CylinderState::Misfire => "misfire",
                    CylinderState::CutOut => "cut_out",
                },
                torque: OrderSpectrum { mean: *mean, harmonics },
            });
        }
        let spectrum = |(mean, c): &(f64, Vec<c64>)| OrderSpectrum {
            mean: *mean,
            harmonics: c.iter().zip(&orders).map(|(a, &q)| Harmonic::new(q, *a)).collect(),
        };
        Ok(EngineOrders {
            speed,
            speed_rpm: speed * 30.0 / PI,
            total: OrderSpectrum {
                mean: total_mean,
                harmonics: total.iter().zip(&orders).map(|(a, &q)| Harmonic::new(q, *a)).collect(),
            },
            single_cylinder_gas: spectrum(&gas),
            single_cylinder_inertia: spectrum(&inertia),
            single_cylinder: spectrum(&firing),
            cylinders,
            orders,
        })
    }
}

/// The spectra of one speed, per cylinder state: (mean, C_k) in the cylinder's own angle.
struct Spectra {
    orders: Vec<f64>,
    gas: (f64, Vec<c64>),
    inertia: (f64, Vec<c64>),
    firing: (f64, Vec<c64>),
    misfire: Option<(f64, Vec<c64>)>,
    cut_out: Option<(f64, Vec<c64>)>,
}

impl Spectra {
    fn of(&self, state: CylinderState) -> &(f64, Vec<c64>) {
        match state {
            CylinderState::Firing => &self.firing,
            CylinderState::Misfire => self.misfire.as_ref().expect("computed for the misfire"),
            CylinderState::CutOut => self.cut_out.as_ref().expect("computed for the cut-out"),
        }
    }
}

/// How strongly one order drives one mode: |sum_j a_j exp(-i q alpha_j)|.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct VectorSum {
    /// Mode index (as given).
    pub mode: usize,
    /// Mode number, 1 = the first elastic mode (as [`crate::modal::Mode::number`]); [`vector_sums`] sets it to
    /// the index given, [`crate::excitation::ExcitationReport`] to the modal analysis' number.
    pub number: usize,
    /// Order q, per revolution.
    pub order: f64,
    /// |sum_j a_j exp(-i q alpha_j)|, with a_j the mode amplitude at cylinder j's node relative to the largest
    /// |amplitude| among the cylinder nodes (dimensionless, at most the number of cylinders).
    pub value: f64,
}

/// Vector sums of every mode and order: for each `(mode, shape)` (shape indexed by node, node i = model
/// inertia i) and each order q, `| sum_j a_j exp(-i q alpha_j) |` with `a_j = shape[node_j] / max_j
/// |shape[node_j]|`. A mode with no motion at any cylinder node gets 0.
///
/// # Panics
/// When a shape is shorter than the largest cylinder node index + 1 (not a shape of this model).
pub fn vector_sums(engine: &Engine, modes: &[(usize, &[f64])], orders: &[f64]) -> Vec<VectorSum> {
    let nodes = engine.cylinder_nodes();
    let alpha = engine.firing_angles();
    let mut out = Vec::with_capacity(modes.len() * orders.len());
    for &(mode, shape) in modes {
        let a: Vec<f64> = nodes
            .iter()
            .map(|&n| {
                *shape.get(n).unwrap_or_else(|| {
                    panic!("mode {mode}: shape has {} nodes but a cylinder sits on node {n}", shape.len())
                })
            })
            .collect();
        let largest = a.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        for &q in orders {
            let value = if largest > 0.0 {
                a.iter().zip(alpha).map(|(&aj, &al)| c64::from_polar(aj / largest, -q * al)).sum::<c64>().norm()
            } else {
                0.0
            };
            out.push(VectorSum { mode, number: mode, order: q, value });
        }
    }
    out
}

/// Whether an order is a major order of the engine.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct OrderClass {
    /// Order q, per revolution.
    pub order: f64,
    /// |sum_j exp(-i q alpha_j)|: the vector sum of a rigid, in-phase shape.
    pub unit_vector_sum: f64,
    /// True when the unit vector sum equals the number of cylinders (to 1e-9 relative): every cylinder
    /// excites in phase.
    pub major: bool,
}

/// Major and minor orders: the unit-amplitude vector sum of each order and whether it equals the number of
/// cylinders.
pub fn order_classes(engine: &Engine, orders: &[f64]) -> Vec<OrderClass> {
    let n = engine.cylinder_count() as f64;
    orders
        .iter()
        .map(|&q| {
            let s = engine.firing_angles().iter().map(|&al| c64::from_polar(1.0, -q * al)).sum::<c64>().norm();
            OrderClass { order: q, unit_vector_sum: s, major: s >= n * (1.0 - 1e-9) }
        })
        .collect()
}
