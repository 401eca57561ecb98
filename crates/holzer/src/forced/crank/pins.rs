//! The pin-force harmonics of the engine's cylinders over a sweep, made once like an FFT plan: the pin
//! force F_K g(theta) of a cylinder, with F_K = (p - p_cc) A - m_rec w^2 x''(theta) and g the rod's
//! directions ([`Engine::pin_directions`]), is a weighted sum of speed-independent gas shapes
//! ([`Engine::gas_shapes`]; the weights sum to 1, so the crankcase pressure goes with each) plus w^2 times
//! the reciprocating mass' part at 1 rad/s. Each shape is transformed the first time it is met, so a
//! sweep costs a few FFTs in all, then O(orders) per speed and cylinder state.

use std::sync::Arc;

use faer::c64;
use realfft::{RealFftPlanner, RealToComplex};

use crate::model::engine::{CylinderState, Engine, GasShape};

/// Samples per working cycle for the pin-force harmonics.
const SAMPLES: usize = 2048;

/// The spectra of one function of the local angle, radial and tangential: index 0 the mean (real), k the
/// complex amplitude C_k of order k times the engine's order step (value Re(C_k e^{i k step theta})).
type PinSpectrum = [Vec<c64>; 2];

/// Pin-force spectra of one engine for a sweep (see the module documentation).
pub(super) struct PinSpectra<'a> {
    engine: &'a Engine,
    fft: Arc<dyn RealToComplex<f64>>,
    k_max: usize,
    /// The reciprocating mass' part at 1 rad/s.
    unit_inertia: PinSpectrum,
    /// The gas shapes met so far with their parts.
    shapes: Vec<(GasShape, PinSpectrum)>,
}

impl<'a> PinSpectra<'a> {
    /// Spectra up to harmonic `k_max` of the order step (capped below the sampling's Nyquist order), with
    /// every gas shape that cylinders in `states` meet at `speeds` (rad/s) transformed.
    pub(super) fn new(engine: &'a Engine, k_max: usize, speeds: &[f64], states: &[CylinderState]) -> PinSpectra<'a> {
        let n = SAMPLES * engine.spec().strokes as usize / 2;
        let fft = RealFftPlanner::<f64>::new().plan_fft_forward(n);
        let m = engine.spec().reciprocating_mass;
        let mut out =
            PinSpectra { engine, fft, k_max: k_max.min(n / 2 - 1), unit_inertia: empty(), shapes: Vec::new() };
        out.unit_inertia = out.transform(|theta| -m * engine.piston_acceleration_factor(theta));
        for &speed in speeds {
            for &state in states {
                for (shape, weight) in engine.gas_shapes(speed, state) {
                    if weight != 0.0 && !out.shapes.iter().any(|(s, _)| *s == shape) {
                        let parts = out.gas(shape);
                        out.shapes.push((shape, parts));
                    }
                }
            }
        }
        out
    }

    /// The spectra of a cylinder in `state` at `speed` (rad/s).
    pub(super) fn at(&self, speed: f64, state: CylinderState) -> PinSpectrum {
        let w2 = speed * speed;
        let mut out = self.unit_inertia.clone().map(|v| v.into_iter().map(|c| c * w2).collect::<Vec<c64>>());
        for (shape, weight) in self.engine.gas_shapes(speed, state) {
            if weight == 0.0 {
                continue;
            }
            // Every shape of the sweep was transformed by `new`; another is transformed here.
            let own;
            let parts = match self.shapes.iter().find(|(s, _)| *s == shape) {
                Some((_, parts)) => parts,
                None => {
                    own = self.gas(shape);
                    &own
                }
            };
            for (o, s) in out.iter_mut().zip(parts) {
                o.iter_mut().zip(s).for_each(|(o, s)| *o += s * weight);
            }
        }
        out
    }

    /// The spectra of one gas shape's part, (p - p_cc) A g(theta).
    fn gas(&self, shape: GasShape) -> PinSpectrum {
        let e = self.engine;
        let (p_cc, area) = (e.spec().crankcase_pressure, e.piston_area());
        self.transform(|theta| (e.pressure_of(shape, theta) - p_cc) * area)
    }

    /// The spectra of F(theta) g(theta) for a rod-axis force F over the cycle.
    fn transform(&self, force: impl Fn(f64) -> f64) -> PinSpectrum {
        let e = self.engine;
        let fft = &self.fft;
        let n = fft.len();
        let step = e.cycle_angle() / n as f64;
        let sampled: Vec<(f64, [f64; 2])> =
            (0..n).map(|i| i as f64 * step).map(|t| (force(t), e.pin_directions(t))).collect();
        let mut out = empty();
        for (part, slot) in out.iter_mut().enumerate() {
            let mut input: Vec<f64> = sampled.iter().map(|(f, g)| f * g[part]).collect();
            let mut spectrum = fft.make_output_vec();
            fft.process(&mut input, &mut spectrum).expect("buffers made by the plan");
            *slot = std::iter::once(spectrum[0] / n as f64)
                .chain((1..=self.k_max).map(|k| spectrum[k] * (2.0 / n as f64)))
                .collect();
        }
        out
    }
}

fn empty() -> PinSpectrum {
    [Vec::new(), Vec::new()]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The pin force of a cylinder sampled at `speed` directly and transformed.
    fn direct(e: &Engine, speed: f64, state: CylinderState, k_max: usize) -> PinSpectrum {
        let n = SAMPLES * e.spec().strokes as usize / 2;
        let fft = RealFftPlanner::<f64>::new().plan_fft_forward(n);
        let step = e.cycle_angle() / n as f64;
        let mut out = empty();
        for (part, slot) in out.iter_mut().enumerate() {
            let mut input: Vec<f64> = (0..n).map(|i| e.local_pin_force(i as f64 * step, speed, state)[part]).collect();
            let mut spectrum = fft.make_output_vec();
            fft.process(&mut input, &mut spectrum).unwrap();
            *slot = std::iter::once(spectrum[0] / n as f64)
                .chain((1..=k_max.min(n / 2 - 1)).map(|k| spectrum[k] * (2.0 / n as f64)))
                .collect();
        }
        out
    }

    #[test]
    fn pin_spectra_from_shapes_equal_the_pin_force_transformed_at_each_speed() {
        // The in-line four's two measured curves (1200 and 2200 rpm): firing below, between and above
        // them, misfiring (motored from a speed-dependent intake pressure) and cut out; against the pin
        // force sampled at that speed (FFT linear: equal to rounding, 1e-12 of the largest amplitude).
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/inline-four.toml");
        let model = crate::Model::from_toml(&std::fs::read_to_string(path).unwrap(), path).unwrap();
        let e = model.engine.as_ref().expect("an engine");
        let states = [CylinderState::Firing, CylinderState::Misfire, CylinderState::CutOut];
        let met = PinSpectra::new(e, 48, &[1700.0 * crate::units::RPM_TO_RAD_S], &states).shapes.len();
        // Speeds not given to `new` (between the curves: both curves' shapes) are transformed on the fly.
        let cache = PinSpectra::new(e, 48, &[100.0], &states);
        assert!(met > cache.shapes.len());
        for rpm in [800.0, 1200.0, 1700.0, 2200.0, 3000.0] {
            let w = rpm * crate::units::RPM_TO_RAD_S;
            for state in states {
                let (got, want) = (cache.at(w, state), direct(e, w, state, 48));
                let top = want.iter().flatten().map(|c| c.norm()).fold(0.0, f64::max);
                assert!(top > 0.0);
                for (g, d) in got.iter().flatten().zip(want.iter().flatten()) {
                    assert!((g - d).norm() <= 1e-12 * top, "{rpm} rpm {state:?}: {g} vs {d}");
                }
                assert_eq!(got[0].len(), 49);
            }
        }
    }
}
