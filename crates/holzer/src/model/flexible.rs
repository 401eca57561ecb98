//! `[[coupling]] type = "flexible"`: a highly flexible (rubber) coupling described by its catalogue data
//! in the symbols of DIN 740-2, inline or from a parts catalogue (`catalogue = "couplings.toml"`,
//! `part = "RATO-DS 2200 Q5"`, see [`super::catalogue`]).
//!
//! The linear analyses see a spring of the dynamic stiffness C_Tdyn with the hysteretic loss factor
//! eta = psi / (2 pi) of its relative damping psi (the damping work per cycle over the elastic work:
//! W_d = pi eta C theta^2, W_el = C theta^2 / 2, so psi = W_d / W_el = 2 pi eta; the dynamic magnifier
//! is M = 1 / eta = 2 pi / psi). Catalogues give C_Tdyn and psi twice, `nominal` (the rubber at its
//! reference temperature) and `warm` (in service, typically 0.7 of nominal for both); `temperature` selects
//! the pair. The rating (T_KN, T_Kmax, T_KW, P_KV) is what the checks compare the response with.

use toml::Spanned;

use super::file::RawValue;
use super::validate::{span, Rule, Validator};
use crate::units::Quantity;

/// Which of a catalogue's two sets of stiffness and damping is used.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Condition {
    /// The catalogue's reference values (the rubber at its reference temperature).
    Nominal,
    /// The values warm, in service.
    Warm,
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

/// `max_torque` as written: T_Kmax1, or the pair [T_Kmax1, T_Kmax2].
#[derive(Debug, serde::Deserialize)]
#[serde(untagged)]
pub(crate) enum RawMaxTorque {
    One(RawValue),
    Two(Vec<RawValue>),
}

/// The data keys a flexible coupling shares with a catalogue part, borrowed from either.
pub(crate) struct DataKeys<'a> {
    pub dynamic_stiffness: &'a Option<Spanned<RawValue>>,
    pub dynamic_stiffness_warm: &'a Option<Spanned<RawValue>>,
    pub relative_damping: &'a Option<Spanned<RawValue>>,
    pub relative_damping_warm: &'a Option<Spanned<RawValue>>,
    pub nominal_torque: &'a Option<Spanned<RawValue>>,
    pub max_torque: &'a Option<Spanned<RawMaxTorque>>,
    pub vibratory_torque: &'a Option<Spanned<RawValue>>,
    pub power_loss_allowed: &'a Option<Spanned<RawValue>>,
    pub power_loss_ambient: &'a Option<Spanned<RawValue>>,
    pub max_speed: &'a Option<Spanned<RawValue>>,
    pub warm_stiffer: &'a Option<Spanned<bool>>,
    pub frequencies: &'a Option<Spanned<Vec<Spanned<RawValue>>>>,
    pub stiffness_factors: &'a Option<Spanned<Vec<Spanned<RawValue>>>>,
    pub damping_factors: &'a Option<Spanned<Vec<Spanned<RawValue>>>>,
}

/// The data of [`DataKeys`] in SI units, each where it was given.
#[derive(Clone, Debug, Default)]
pub(crate) struct Data {
    pub dynamic_stiffness: Option<f64>,
    pub dynamic_stiffness_warm: Option<f64>,
    pub relative_damping: Option<f64>,
    pub relative_damping_warm: Option<f64>,
    pub nominal_torque: Option<f64>,
    pub max_torque: Option<f64>,
    pub max_torque_rare: Option<f64>,
    pub vibratory_torque: Option<f64>,
    pub power_loss_allowed: Option<f64>,
    pub power_loss_ambient: Option<f64>,
    pub max_speed: Option<f64>,
    pub warm_stiffer: Option<bool>,
    pub table: Option<FrequencyTable>,
}

impl Data {
    /// `self` where given, else `fallback` (the model's values over the catalogue's).
    pub fn or(self, fallback: Data) -> Data {
        Data {
            dynamic_stiffness: self.dynamic_stiffness.or(fallback.dynamic_stiffness),
            dynamic_stiffness_warm: self.dynamic_stiffness_warm.or(fallback.dynamic_stiffness_warm),
            relative_damping: self.relative_damping.or(fallback.relative_damping),
            relative_damping_warm: self.relative_damping_warm.or(fallback.relative_damping_warm),
            nominal_torque: self.nominal_torque.or(fallback.nominal_torque),
            max_torque: self.max_torque.or(fallback.max_torque),
            max_torque_rare: self.max_torque_rare.or(fallback.max_torque_rare),
            vibratory_torque: self.vibratory_torque.or(fallback.vibratory_torque),
            power_loss_allowed: self.power_loss_allowed.or(fallback.power_loss_allowed),
            power_loss_ambient: self.power_loss_ambient.or(fallback.power_loss_ambient),
            max_speed: self.max_speed.or(fallback.max_speed),
            warm_stiffer: self.warm_stiffer.or(fallback.warm_stiffer),
            table: self.table.or(fallback.table),
        }
    }
}

/// Reads the data keys (each in its unit, with its rule); `None` for a key not given or wrong.
pub(super) fn read(v: &mut Validator, k: &DataKeys, el: &str) -> Data {
    let opt = |v: &mut Validator, x: &Option<Spanned<RawValue>>, q, rule, field| v.optional(x, q, rule, el, field);
    let (max_torque, max_torque_rare) = match k.max_torque {
        None => (None, None),
        Some(m) => match m.get_ref() {
            RawMaxTorque::One(x) => (
                v.quantity(&Spanned::new(m.span(), x.clone()), Quantity::Torque, Rule::Positive, el, "max_torque"),
                None,
            ),
            RawMaxTorque::Two(pair) if pair.len() == 2 => {
                // Inside an untagged value the elements carry no spans of their own: the key's is used.
                let at = |x: &RawValue| Spanned::new(m.span(), x.clone());
                (
                    v.quantity(&at(&pair[0]), Quantity::Torque, Rule::Positive, el, "max_torque"),
                    v.quantity(&at(&pair[1]), Quantity::Torque, Rule::Positive, el, "max_torque"),
                )
            }
            RawMaxTorque::Two(_) => {
                v.push(el, "max_torque", "expected T_Kmax1 or the pair [T_Kmax1, T_Kmax2] in N m", span(m));
                (None, None)
            }
        },
    };
    Data {
        dynamic_stiffness: opt(v, k.dynamic_stiffness, Quantity::Stiffness, Rule::Positive, "dynamic_stiffness"),
        dynamic_stiffness_warm: opt(
            v,
            k.dynamic_stiffness_warm,
            Quantity::Stiffness,
            Rule::Positive,
            "dynamic_stiffness_warm",
        ),
        relative_damping: opt(v, k.relative_damping, Quantity::Dimensionless, Rule::Positive, "relative_damping"),
        relative_damping_warm: opt(
            v,
            k.relative_damping_warm,
            Quantity::Dimensionless,
            Rule::Positive,
            "relative_damping_warm",
        ),
        nominal_torque: opt(v, k.nominal_torque, Quantity::Torque, Rule::Positive, "nominal_torque"),
        max_torque,
        max_torque_rare,
        vibratory_torque: opt(v, k.vibratory_torque, Quantity::Torque, Rule::Positive, "vibratory_torque"),
        power_loss_allowed: opt(v, k.power_loss_allowed, Quantity::Power, Rule::Positive, "power_loss_allowed"),
        power_loss_ambient: opt(v, k.power_loss_ambient, Quantity::Temperature, Rule::Any, "power_loss_ambient"),
        max_speed: opt(v, k.max_speed, Quantity::Speed, Rule::Positive, "max_speed"),
        warm_stiffer: k.warm_stiffer.as_ref().map(|b| *b.get_ref()),
        table: table(v, k, el),
    }
}

/// `frequencies` with `stiffness_factors` (and optionally `damping_factors`): factors on C_Tdyn and psi
/// over the frequency, strictly increasing frequencies, positive factors, one per frequency.
fn table(v: &mut Validator, k: &DataKeys, el: &str) -> Option<FrequencyTable> {
    let (f, s) = match (k.frequencies, k.stiffness_factors) {
        (None, None) => {
            if let Some(d) = k.damping_factors {
                v.push(el, "damping_factors", "needs `frequencies` and `stiffness_factors`", span(d));
            }
            return None;
        }
        (Some(f), Some(s)) => (f, s),
        (f, s) => {
            let at = f.as_ref().map(|x| x.span()).or(s.as_ref().map(|x| x.span()));
            v.push(el, "frequencies", "a frequency table needs both `frequencies` (Hz) and `stiffness_factors`", at);
            return None;
        }
    };
    let list = |v: &mut Validator, l: &Spanned<Vec<Spanned<RawValue>>>, q, field| -> Option<Vec<f64>> {
        let vals: Vec<Option<f64>> = l.get_ref().iter().map(|x| v.quantity(x, q, Rule::Positive, el, field)).collect();
        vals.into_iter().collect()
    };
    let hz = list(v, f, Quantity::Frequency, "frequencies")?;
    let stiffness = list(v, s, Quantity::Dimensionless, "stiffness_factors")?;
    let damping = match k.damping_factors {
        Some(d) => Some((list(v, d, Quantity::Dimensionless, "damping_factors")?, d)),
        None => None,
    };
    if let Some(i) = (1..hz.len()).find(|&i| hz[i] <= hz[i - 1]) {
        v.push(
            el,
            "frequencies",
            format!("must increase strictly, but {} Hz follows {} Hz (point {})", hz[i], hz[i - 1], i + 1),
            span(f),
        );
        return None;
    }
    for (field, n, at) in [("stiffness_factors", stiffness.len(), span(s))]
        .into_iter()
        .chain(damping.as_ref().map(|(d, x)| ("damping_factors", d.len(), span(x))))
    {
        if n != hz.len() {
            v.push(el, field, format!("needs one value per frequency ({} frequencies, {n} values)", hz.len()), at);
            return None;
        }
    }
    let damping = damping.map_or_else(|| vec![1.0; hz.len()], |(d, _)| d);
    Some(FrequencyTable { hz, stiffness, damping })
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

/// The rating from the merged data: the pair `condition` selects, and the rules between the keys (warm
/// values not above nominal unless `warm_stiffer = true`; T_Kmax1 <= T_Kmax2). `at` is the coupling's
/// span for messages about keys missing altogether.
pub(super) fn rating(
    v: &mut Validator,
    d: Data,
    condition: Condition,
    temperature_factor: f64,
    (part, catalogue): (Option<String>, Option<String>),
    el: &str,
    at: Option<std::ops::Range<usize>>,
) -> Option<Rating> {
    let from = |what: &str| match &part {
        Some(p) => format!("{what} (neither in the model nor in catalogue part '{p}')"),
        None => what.to_string(),
    };
    let (Some(c), Some(psi)) = (d.dynamic_stiffness, d.relative_damping) else {
        v.push(
            el,
            if d.dynamic_stiffness.is_none() { "dynamic_stiffness" } else { "relative_damping" },
            from("a flexible coupling needs `dynamic_stiffness` (C_Tdyn, N m/rad) and `relative_damping` (psi)"),
            at,
        );
        return None;
    };
    if !d.warm_stiffer.unwrap_or(false) {
        for (field, warm, nominal) in [
            ("dynamic_stiffness_warm", d.dynamic_stiffness_warm, c),
            ("relative_damping_warm", d.relative_damping_warm, psi),
        ] {
            if let Some(w) = warm.filter(|&w| w > nominal) {
                v.push(
                    el,
                    field,
                    format!(
                        "the warm value {w} is above the nominal {nominal}: rubber softens and damps less when \
                         warm; set `warm_stiffer = true` if the catalogue really says so"
                    ),
                    at.clone(),
                );
                return None;
            }
        }
    }
    if let (Some(t1), Some(t2)) = (d.max_torque, d.max_torque_rare) {
        if t2 < t1 {
            v.push(el, "max_torque", format!("T_Kmax2 ({t2} N m) is below T_Kmax1 ({t1} N m)"), at);
            return None;
        }
    }
    let (c, psi) = match condition {
        Condition::Nominal => (c, psi),
        Condition::Warm => match (d.dynamic_stiffness_warm, d.relative_damping_warm) {
            (Some(cw), Some(pw)) => (cw, pw),
            _ => {
                v.push(
                    el,
                    "temperature",
                    from("\"warm\" needs `dynamic_stiffness_warm` and `relative_damping_warm`"),
                    at,
                );
                return None;
            }
        },
    };
    Some(Rating {
        part,
        catalogue,
        condition,
        dynamic_stiffness: c,
        relative_damping: psi,
        nominal_torque: d.nominal_torque,
        max_torque: d.max_torque,
        max_torque_rare: d.max_torque_rare,
        vibratory_torque: d.vibratory_torque,
        power_loss_allowed: d.power_loss_allowed,
        power_loss_ambient: d.power_loss_ambient,
        max_speed: d.max_speed,
        temperature_factor,
        nominal: (d.dynamic_stiffness.unwrap_or(c), d.relative_damping.unwrap_or(psi)),
        warm: d.dynamic_stiffness_warm.zip(d.relative_damping_warm),
        frequency_table: d.table,
    })
}

/// `temperature = "nominal" | "warm"` (default nominal).
pub(super) fn condition(v: &mut Validator, t: &Option<Spanned<String>>, el: &str) -> Condition {
    match t.as_ref().map(|t| (t.get_ref().as_str(), t.span())) {
        None | Some(("nominal", _)) => Condition::Nominal,
        Some(("warm", _)) => Condition::Warm,
        Some((other, s)) => {
            v.push(
                el,
                "temperature",
                format!("unknown '{other}'; expected \"nominal\" or \"warm\" (which catalogue values to use)"),
                Some(s),
            );
            Condition::Nominal
        }
    }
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
