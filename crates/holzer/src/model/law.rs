//! Springs whose stiffness follows the driving frequency or the running speed (a catalogue coupling's
//! frequency table, a pendulum absorber's centrifugal spring): the forced response evaluates them per
//! frequency and speed.

/// A spring whose complex stiffness depends on the driving frequency w or the running speed, in the
/// element's own frame (N m/rad); its viscous `damping` adds i w c as for every spring.
#[derive(Clone, Debug, PartialEq)]
pub enum SpringLaw {
    /// A centrifugal pendulum absorber's restoring spring: k = kappa Omega^2 with Omega the element's own
    /// running speed (rad/s) and kappa = J_a n^2 (N m s^2/rad: its inertia m (c + r)^2 times its tuning
    /// order squared, n^2 = c / r); zero at standstill.
    Centrifugal {
        /// J_a n^2, N m s^2/rad.
        kappa: f64,
    },
    /// Catalogue tables over the frequency: k(f) = `stiffness` interpolated linearly in f (Hz), held
    /// beyond the ends, and the loss factor likewise.
    FrequencyTable {
        /// Hz, strictly increasing.
        hz: Vec<f64>,
        /// N m/rad at each frequency.
        stiffness: Vec<f64>,
        /// Loss factor at each frequency.
        loss_factor: Vec<f64>,
    },
}

impl SpringLaw {
    /// (k, k eta) in the element's own frame at driving frequency `w` (rad/s) and own running speed
    /// `omega` (rad/s).
    pub fn at(&self, w: f64, omega: f64) -> (f64, f64) {
        match self {
            SpringLaw::Centrifugal { kappa } => (kappa * omega * omega, 0.0),
            SpringLaw::FrequencyTable { hz, stiffness, loss_factor } => {
                let f = w.abs() / (2.0 * std::f64::consts::PI);
                let k = super::coupling_mean::interpolate(hz, stiffness, f);
                (k, k * super::coupling_mean::interpolate(hz, loss_factor, f))
            }
        }
    }
}
