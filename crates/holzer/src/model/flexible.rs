//! `[[coupling]] type = "flexible"`: a highly flexible (rubber) coupling described by its catalogue data
//! in the symbols of DIN 740-2, inline or from a parts catalogue (`catalogue = "couplings.toml"`,
//! `part = "RATO-DS 2200 Q5"`, see `model::catalogue`).
//!
//! The linear analyses see a spring of the dynamic stiffness C_Tdyn with the hysteretic loss factor
//! eta = psi / (2 pi) of its relative damping psi (the damping work per cycle over the elastic work:
//! W_d = pi eta C theta^2, W_el = C theta^2 / 2, so psi = W_d / W_el = 2 pi eta; the dynamic magnifier
//! is M = 1 / eta = 2 pi / psi). Catalogues give C_Tdyn and psi twice, `nominal` (the rubber at its
//! reference temperature) and `warm` (in service, typically 0.7 of nominal for both); `temperature` selects
//! the pair. The rating (T_KN, T_Kmax, T_KW, P_KV) is what the checks compare the response with. Its
//! reading (the data keys shared with a catalogue part, the rules between them) is in `flexible_input`.

use super::factors::FactorTable;

/// Which of a catalogue's sets of stiffness and damping is used.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Condition {
    /// The catalogue's reference values (the rubber at its reference temperature).
    Nominal,
    /// The values warm, in service.
    Warm,
    /// The nominal values times the temperature table's factors at this rubber temperature, degC.
    #[serde(rename = "temperature_degc")]
    Temperature(f64),
}

/// A flexible coupling's catalogue data in SI units (DIN 740-2 symbols in brackets).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Rating {
    /// The catalogue part it came from, if any.
    pub part: Option<String>,
    /// The catalogue file it was read from (as written, relative to the model file), if any.
    pub catalogue: Option<String>,
    /// Which set of values the analyses use.
    pub condition: Condition,
    /// Dynamic torsional stiffness used (C_Tdyn of `condition`), N m/rad.
    pub dynamic_stiffness: f64,
    /// Relative damping used (psi of `condition`), > 0.
    pub relative_damping: f64,
    /// Nominal torque (T_KN), N m.
    pub nominal_torque: Option<f64>,
    /// Maximum torque for normal transients such as passing a resonance (T_Kmax1), N m.
    pub max_torque: Option<f64>,
    /// Maximum torque for rare events such as a short circuit (T_Kmax2), N m.
    pub max_torque_rare: Option<f64>,
    /// Permissible continuous vibratory torque amplitude up to 10 Hz (T_KW), N m.
    pub vibratory_torque: Option<f64>,
    /// Maximum torque range, peak to peak, for transients (Delta T_Kmax), N m.
    pub max_torque_range: Option<f64>,
    /// Permissible power loss (P_KV) at `power_loss_ambient`, W.
    pub power_loss_allowed: Option<f64>,
    /// Ambient temperature `power_loss_allowed` holds for, degC.
    pub power_loss_ambient: Option<f64>,
    /// Highest speed (n_Kmax), rad/s.
    pub max_speed: Option<f64>,
    /// Temperature factor S_t >= 1 on the vibratory torque (DIN 740-2: T_KW >= T_W S_t S_f); 1 by default.
    pub temperature_factor: f64,
    /// The catalogue's nominal (C_Tdyn N m/rad, psi).
    pub nominal: (f64, f64),
    /// Its warm (C_Tdyn N m/rad, psi), when given.
    pub warm: Option<(f64, f64)>,
    /// C_Tdyn and psi over the frequency, as factors on the values above; `None`: constant.
    pub frequency_table: Option<FrequencyTable>,
    /// C_Tdyn and psi over the rubber temperature (degC), as factors on the nominal values; what
    /// `temperature = "80 degC"` selects.
    pub temperature_table: Option<FactorTable>,
    /// C_Tdyn and psi over the mean (load) torque the coupling carries (N m, its magnitude), as factors on
    /// the values used: a progressive rubber stiffens under load. The mean torque is the coupling's
    /// `mean_torques` over speed.
    pub load_table: Option<FactorTable>,
    /// Permissible continuous rubber temperature, degC: with `power_loss_ambient` it turns P_KV into the
    /// value at another ambient temperature.
    pub max_temperature: Option<f64>,
    /// The temperature of the coupling's surroundings in service, degC; `None`: that of P_KV.
    pub ambient_temperature: Option<f64>,
}

impl Rating {
    /// The loss factor eta = psi / (2 pi) the linear analyses use.
    pub fn loss_factor(&self) -> f64 {
        loss_factor_of(self.relative_damping)
    }

    /// (C_Tdyn N m/rad, psi) at frequency `f` (Hz): the table's factors interpolated linearly in f and held
    /// beyond its ends, or the constants.
    pub fn at(&self, f: f64) -> (f64, f64) {
        match &self.frequency_table {
            None => (self.dynamic_stiffness, self.relative_damping),
            Some(t) => {
                let i = |y: &[f64]| crate::model::coupling_mean::interpolate(&t.hz, y, f);
                (self.dynamic_stiffness * i(&t.stiffness), self.relative_damping * i(&t.damping))
            }
        }
    }

    /// (C_Tdyn N m/rad, psi) at frequency `f` (Hz) under the mean torque `mean_torque` (N m): [`Rating::at`]
    /// times the load table's factors at |mean_torque| (none without a load table).
    pub fn at_load(&self, f: f64, mean_torque: f64) -> (f64, f64) {
        let (c, psi) = self.at(f);
        match &self.load_table {
            None => (c, psi),
            Some(t) => {
                let (a, b) = t.at(mean_torque.abs());
                (c * a, psi * b)
            }
        }
    }

    /// The permissible power loss at the ambient temperature in service, W: P_KV as catalogued, or, with an
    /// `ambient_temperature`, P_KV (T_max - T_amb) / (T_max - T_ref) (the heat the rubber at its limit
    /// temperature T_max gives off to surroundings at T_amb, with the same heat transfer as at the
    /// catalogue's ambient T_ref); `None` without P_KV.
    pub fn power_loss_limit(&self) -> Option<f64> {
        let p = self.power_loss_allowed?;
        match (self.ambient_temperature, self.power_loss_ambient, self.max_temperature) {
            (Some(t), Some(t_ref), Some(t_max)) => Some(p * ((t_max - t) / (t_max - t_ref)).max(0.0)),
            _ => Some(p),
        }
    }

    /// The spring law the forced response uses: the frequency table's, and with a load table the mean
    /// torque over speed `mean_torque` too; `None` when C_Tdyn and psi are constants.
    pub fn law(&self, mean_torque: Option<&super::coupling_mean::MeanTorque>) -> Option<super::law::SpringLaw> {
        let (Some(load), Some(m)) = (&self.load_table, mean_torque) else { return self.frequency_law() };
        let (hz, stiffness, loss_factor) = match self.frequency_law() {
            Some(super::law::SpringLaw::FrequencyTable { hz, stiffness, loss_factor }) => (hz, stiffness, loss_factor),
            _ => (vec![0.0], vec![self.dynamic_stiffness], vec![self.loss_factor()]),
        };
        Some(super::law::SpringLaw::Loaded { hz, stiffness, loss_factor, mean_torque: m.clone(), load: load.clone() })
    }

    /// The spring law of a frequency table (stiffness and loss factor over f), for the forced response.
    pub fn frequency_law(&self) -> Option<super::law::SpringLaw> {
        let t = self.frequency_table.as_ref()?;
        let pts: Vec<(f64, f64)> = t.hz.iter().map(|&f| self.at(f)).collect();
        Some(super::law::SpringLaw::FrequencyTable {
            hz: t.hz.clone(),
            stiffness: pts.iter().map(|p| p.0).collect(),
            loss_factor: pts.iter().map(|p| loss_factor_of(p.1)).collect(),
        })
    }

    /// The same rating with the values of `condition`, the stiffness and psi then scaled by the factors
    /// (an operating case's tolerances); `None` for warm values the catalogue does not give.
    pub fn under(&self, condition: Condition, stiffness_factor: f64, damping_factor: f64) -> Option<Rating> {
        let (c, psi) = match condition {
            Condition::Nominal => self.nominal,
            Condition::Warm => self.warm?,
            Condition::Temperature(t) => at_temperature(self.nominal, self.temperature_table.as_ref()?, t),
        };
        Some(Rating {
            condition,
            dynamic_stiffness: c * stiffness_factor,
            relative_damping: psi * damping_factor,
            ..self.clone()
        })
    }

    /// The permissible vibratory torque amplitude at frequency `f` (Hz), N m: T_KW / (S_t S_f) with the
    /// frequency factor S_f = 1 up to 10 Hz and sqrt(f / 10 Hz) above (DIN 740-2); `None` without T_KW.
    pub fn vibratory_limit(&self, f: f64) -> Option<f64> {
        self.vibratory_torque.map(|t| t / (self.temperature_factor * frequency_factor(f)))
    }
}

/// The nominal (C_Tdyn, psi) times the temperature table's factors at `t` degC.
pub(super) fn at_temperature(nominal: (f64, f64), table: &FactorTable, t: f64) -> (f64, f64) {
    let (a, b) = table.at(t);
    (nominal.0 * a, nominal.1 * b)
}

/// DIN 740-2's frequency factor S_f: 1 for f <= 10 Hz, sqrt(f / 10 Hz) above.
pub fn frequency_factor(f: f64) -> f64 {
    if f <= 10.0 {
        1.0
    } else {
        (f / 10.0).sqrt()
    }
}

/// Loss factor eta = tan(delta) of a relative damping psi: psi / (2 pi).
pub fn loss_factor_of(psi: f64) -> f64 {
    psi / (2.0 * std::f64::consts::PI)
}

/// Relative damping psi of a loss factor eta: 2 pi eta.
pub fn relative_damping_of(eta: f64) -> f64 {
    2.0 * std::f64::consts::PI * eta
}

/// Dynamic magnifier (resonance factor) M = 2 pi / psi of a relative damping psi.
pub fn magnifier_of(psi: f64) -> f64 {
    2.0 * std::f64::consts::PI / psi
}

/// The mean power a coupling of dynamic stiffness `c` (N m/rad) and relative damping `psi` dissipates
/// under an elastic vibratory torque amplitude `t_w` (N m) at frequency `f` (Hz), W:
/// P = psi T_W^2 f / (2 C) (= pi eta C theta^2 f with T_W = C theta).
pub fn power_loss(psi: f64, t_w: f64, f: f64, c: f64) -> f64 {
    psi * t_w * t_w * f / (2.0 * c)
}

/// C_Tdyn and psi over the frequency as factors on the catalogue values (rubber stiffens with frequency).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct FrequencyTable {
    /// Hz, strictly increasing.
    pub hz: Vec<f64>,
    /// Factor on C_Tdyn at each frequency, > 0.
    pub stiffness: Vec<f64>,
    /// Factor on psi at each frequency, > 0 (1 when not given).
    pub damping: Vec<f64>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn psi_eta_and_the_magnifier_convert_both_ways() {
        // Vulkan RATO-DS 2200 Q5 (notes 3.3): psi 1.13 -> eta 0.180, M 5.56; warm 0.79 -> M 7.95.
        assert!((loss_factor_of(1.13) - 0.179845).abs() < 1e-6);
        assert!((magnifier_of(1.13) - 5.5603).abs() < 1e-4);
        assert!((magnifier_of(0.79) - 7.9533).abs() < 1e-4);
        for psi in [0.1, 0.79, 1.13, 2.0] {
            assert!((relative_damping_of(loss_factor_of(psi)) - psi).abs() < 1e-15);
            assert!((magnifier_of(psi) - 1.0 / loss_factor_of(psi)).abs() < 1e-12);
        }
        // T_W = T_KW = 15 kN m at 10 Hz with C 262.5 kN m/rad: 4.84 kW (notes 3.3).
        assert!((power_loss(1.13, 15e3, 10.0, 262.5e3) - 4842.857).abs() < 1e-3);
        assert_eq!(frequency_factor(10.0), 1.0);
        assert!((frequency_factor(40.0) - 2.0).abs() < 1e-15);
    }
}
