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
    /// A catalogue coupling under a mean torque that follows the running speed: the frequency table's
    /// k(f) and loss factor (a single point at 0 Hz when they are constants) times the load table's factors
    /// at the mean torque |T_m(Omega)| of the element's own speed (a progressive rubber stiffens under
    /// load).
    Loaded {
        /// Hz, strictly increasing.
        hz: Vec<f64>,
        /// N m/rad at each frequency (no load).
        stiffness: Vec<f64>,
        /// Loss factor at each frequency (no load).
        loss_factor: Vec<f64>,
        /// The mean torque over the element's speed.
        mean_torque: super::coupling_mean::MeanTorque,
        /// Factors on stiffness and loss factor over the mean torque (N m).
        load: super::factors::FactorTable,
    },
    /// A Maxwell element: a spring `stiffness` (N m/rad) in series with a dashpot `damping` (N m s/rad),
    /// a viscous damper's silicone with its elasticity (relaxation time damping / stiffness). It replaces
    /// the spring's own viscous damping: Z = k i w c / (k + i w c).
    Maxwell {
        /// N m/rad, > 0.
        stiffness: f64,
        /// N m s/rad, >= 0.
        damping: f64,
    },
}

impl SpringLaw {
    /// True when the law holds the element's whole damping (its viscous `damping` is not added again).
    pub fn holds_damping(&self) -> bool {
        matches!(self, SpringLaw::Maxwell { .. })
    }

    /// (k, k eta) in the element's own frame at driving frequency `w` (rad/s) and own running speed
    /// `omega` (rad/s).
    pub fn at(&self, w: f64, omega: f64) -> (f64, f64) {
        match self {
            SpringLaw::Centrifugal { kappa } => (kappa * omega * omega, 0.0),
            SpringLaw::Maxwell { stiffness: k, damping: c } => {
                let wc = w * c;
                let d = k * k + wc * wc;
                if d == 0.0 {
                    (0.0, 0.0)
                } else {
                    (k * wc * wc / d, k * k * wc / d)
                }
            }
            SpringLaw::FrequencyTable { hz, stiffness, loss_factor } => table(hz, stiffness, loss_factor, w),
            SpringLaw::Loaded { hz, stiffness, loss_factor, mean_torque, load } => {
                let (k, k_eta) = table(hz, stiffness, loss_factor, w);
                let (a, b) = load.at(mean_torque.at(omega).abs());
                (k * a, k_eta * a * b)
            }
        }
    }
}

/// (k, k eta) of a frequency table at `w` rad/s.
fn table(hz: &[f64], stiffness: &[f64], loss_factor: &[f64], w: f64) -> (f64, f64) {
    let f = w.abs() / (2.0 * std::f64::consts::PI);
    let k = super::coupling_mean::interpolate(hz, stiffness, f);
    (k, k * super::coupling_mean::interpolate(hz, loss_factor, f))
}
