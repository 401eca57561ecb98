//! Reading a flexible coupling's catalogue data (`[[coupling]] type = "flexible"` and a catalogue's
//! `[[part]]`): the data keys both share, their units and rules, and the rating they make
//! ([`super::flexible::Rating`]).

use toml::Spanned;

use super::factors::{FactorTable, Variable};
use super::file::RawValue;
use super::flexible::{Condition, FrequencyTable, Rating};
use super::validate::{span, Rule, Validator};
use crate::units::Quantity;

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
    pub max_torque_range: &'a Option<Spanned<RawValue>>,
    pub power_loss_allowed: &'a Option<Spanned<RawValue>>,
    pub power_loss_ambient: &'a Option<Spanned<RawValue>>,
    pub max_speed: &'a Option<Spanned<RawValue>>,
    pub warm_stiffer: &'a Option<Spanned<bool>>,
    pub frequencies: &'a Option<Spanned<Vec<Spanned<RawValue>>>>,
    pub stiffness_factors: &'a Option<Spanned<Vec<Spanned<RawValue>>>>,
    pub damping_factors: &'a Option<Spanned<Vec<Spanned<RawValue>>>>,
    pub temperatures: &'a Option<Spanned<Vec<Spanned<RawValue>>>>,
    pub stiffness_temperature_factors: &'a Option<Spanned<Vec<Spanned<RawValue>>>>,
    pub damping_temperature_factors: &'a Option<Spanned<Vec<Spanned<RawValue>>>>,
    pub load_torques: &'a Option<Spanned<Vec<Spanned<RawValue>>>>,
    pub stiffness_load_factors: &'a Option<Spanned<Vec<Spanned<RawValue>>>>,
    pub damping_load_factors: &'a Option<Spanned<Vec<Spanned<RawValue>>>>,
    pub max_temperature: &'a Option<Spanned<RawValue>>,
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
    pub max_torque_range: Option<f64>,
    pub power_loss_allowed: Option<f64>,
    pub power_loss_ambient: Option<f64>,
    pub max_speed: Option<f64>,
    pub warm_stiffer: Option<bool>,
    pub table: Option<FrequencyTable>,
    pub temperature_table: Option<FactorTable>,
    pub load_table: Option<FactorTable>,
    pub max_temperature: Option<f64>,
    /// The surroundings in service (a model key only, never a catalogue's).
    pub ambient_temperature: Option<f64>,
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
            max_torque_range: self.max_torque_range.or(fallback.max_torque_range),
            power_loss_allowed: self.power_loss_allowed.or(fallback.power_loss_allowed),
            power_loss_ambient: self.power_loss_ambient.or(fallback.power_loss_ambient),
            max_speed: self.max_speed.or(fallback.max_speed),
            warm_stiffer: self.warm_stiffer.or(fallback.warm_stiffer),
            table: self.table.or(fallback.table),
            temperature_table: self.temperature_table.or(fallback.temperature_table),
            load_table: self.load_table.or(fallback.load_table),
            max_temperature: self.max_temperature.or(fallback.max_temperature),
            ambient_temperature: self.ambient_temperature.or(fallback.ambient_temperature),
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
        max_torque_range: opt(v, k.max_torque_range, Quantity::Torque, Rule::Positive, "max_torque_range"),
        power_loss_allowed: opt(v, k.power_loss_allowed, Quantity::Power, Rule::Positive, "power_loss_allowed"),
        power_loss_ambient: opt(v, k.power_loss_ambient, Quantity::Temperature, Rule::Any, "power_loss_ambient"),
        max_speed: opt(v, k.max_speed, Quantity::Speed, Rule::Positive, "max_speed"),
        warm_stiffer: k.warm_stiffer.as_ref().map(|b| *b.get_ref()),
        table: table(v, k, el),
        temperature_table: over(
            v,
            el,
            ("temperatures", k.temperatures),
            "temperature",
            Quantity::Temperature,
            Rule::Any,
        )
        .table(
            ("stiffness_temperature_factors", k.stiffness_temperature_factors),
            ("damping_temperature_factors", k.damping_temperature_factors),
        ),
        load_table: over(v, el, ("load_torques", k.load_torques), "load torque", Quantity::Torque, Rule::NonNegative)
            .table(
                ("stiffness_load_factors", k.stiffness_load_factors),
                ("damping_load_factors", k.damping_load_factors),
            ),
        max_temperature: opt(v, k.max_temperature, Quantity::Temperature, Rule::Any, "max_temperature"),
        ambient_temperature: None,
    }
}

/// A table over one variable about to be read: the validator, the element and the variable.
struct Over<'v, 'k> {
    v: &'v mut Validator,
    el: &'k str,
    x: Variable<'k>,
}

fn over<'v, 'k>(
    v: &'v mut Validator,
    el: &'k str,
    key: super::factors::ListKey<'k>,
    point: &'static str,
    quantity: Quantity,
    rule: Rule,
) -> Over<'v, 'k> {
    Over { v, el, x: Variable { key, point, quantity, rule } }
}

impl Over<'_, '_> {
    /// The factors on C_Tdyn and psi over the variable; `None` when not given or wrong (reported).
    fn table(self, stiffness: super::factors::ListKey, damping: super::factors::ListKey) -> Option<FactorTable> {
        super::factors::table(self.v, self.el, self.x, stiffness, damping).unwrap_or(None)
    }
}

/// `frequencies` with `stiffness_factors` (and optionally `damping_factors`): factors on C_Tdyn and psi
/// over the frequency, strictly increasing frequencies, positive factors, one per frequency.
fn table(v: &mut Validator, k: &DataKeys, el: &str) -> Option<FrequencyTable> {
    let x = Variable {
        key: ("frequencies", k.frequencies),
        point: "frequency",
        quantity: Quantity::Frequency,
        rule: Rule::Positive,
    };
    let t = super::factors::table(
        v,
        el,
        x,
        ("stiffness_factors", k.stiffness_factors),
        ("damping_factors", k.damping_factors),
    );
    t.ok().flatten().map(|t| FrequencyTable { hz: t.at, stiffness: t.stiffness, damping: t.damping })
}

/// The rating from the merged data: the pair `condition` selects, and the rules between the keys (warm
/// values not above nominal unless `warm_stiffer = true`; T_Kmax1 <= T_Kmax2; the temperatures of the
/// power loss in order). `at` is the coupling's span for messages about keys missing altogether.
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
    if !warm_below_nominal(v, &d, el, at.clone()) || !ambient_in_order(v, &d, el, at.clone()) {
        return None;
    }
    if let (Some(t1), Some(t2)) = (d.max_torque, d.max_torque_rare) {
        if t2 < t1 {
            v.push(el, "max_torque", format!("T_Kmax2 ({t2} N m) is below T_Kmax1 ({t1} N m)"), at);
            return None;
        }
    }
    let needs = |v: &mut Validator, what: &str| {
        v.push(el, "temperature", from(what), at.clone());
    };
    let (c, psi) = match condition {
        Condition::Nominal => (c, psi),
        Condition::Warm => match (d.dynamic_stiffness_warm, d.relative_damping_warm) {
            (Some(cw), Some(pw)) => (cw, pw),
            _ => {
                needs(v, "\"warm\" needs `dynamic_stiffness_warm` and `relative_damping_warm`");
                return None;
            }
        },
        Condition::Temperature(t) => match &d.temperature_table {
            Some(table) => super::flexible::at_temperature((c, psi), table, t),
            None => {
                needs(
                    v,
                    "a rubber temperature needs the table `temperatures` (degC) with \
                     `stiffness_temperature_factors` (and `damping_temperature_factors`) on the nominal values",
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
        max_torque_range: d.max_torque_range,
        power_loss_allowed: d.power_loss_allowed,
        power_loss_ambient: d.power_loss_ambient,
        max_speed: d.max_speed,
        temperature_factor,
        nominal: (d.dynamic_stiffness.unwrap_or(c), d.relative_damping.unwrap_or(psi)),
        warm: d.dynamic_stiffness_warm.zip(d.relative_damping_warm),
        frequency_table: d.table,
        temperature_table: d.temperature_table,
        load_table: d.load_table,
        max_temperature: d.max_temperature,
        ambient_temperature: d.ambient_temperature,
    })
}

/// Warm values not above the nominal ones unless `warm_stiffer = true` (false after reporting).
fn warm_below_nominal(v: &mut Validator, d: &Data, el: &str, at: Option<std::ops::Range<usize>>) -> bool {
    if d.warm_stiffer.unwrap_or(false) {
        return true;
    }
    for (field, warm, nominal) in [
        ("dynamic_stiffness_warm", d.dynamic_stiffness_warm, d.dynamic_stiffness),
        ("relative_damping_warm", d.relative_damping_warm, d.relative_damping),
    ] {
        if let (Some(w), Some(nominal)) = (warm, nominal) {
            if w > nominal {
                v.push(
                    el,
                    field,
                    format!(
                        "the warm value {w} is above the nominal {nominal}: rubber softens and damps less when \
                         warm; set `warm_stiffer = true` if the catalogue really says so"
                    ),
                    at,
                );
                return false;
            }
        }
    }
    true
}

/// An `ambient_temperature` needs P_KV's own ambient and the rubber's `max_temperature`, both ambients
/// below it (false after reporting).
fn ambient_in_order(v: &mut Validator, d: &Data, el: &str, at: Option<std::ops::Range<usize>>) -> bool {
    let Some(t) = d.ambient_temperature else { return true };
    let (Some(t_ref), Some(t_max)) = (d.power_loss_ambient, d.max_temperature) else {
        v.push(
            el,
            "ambient_temperature",
            "P_KV at another ambient needs the catalogue's `power_loss_ambient` and the rubber's \
             `max_temperature` (degC)",
            at,
        );
        return false;
    };
    for (what, x) in [("the ambient temperature", t), ("power_loss_ambient", t_ref)] {
        if x >= t_max {
            v.push(el, "max_temperature", format!("must be above {what} ({x} degC), got {t_max} degC"), at);
            return false;
        }
    }
    true
}

/// `temperature = "nominal" | "warm"` (default nominal), or a rubber temperature (`"80 degC"`, a bare
/// number in degC) that the temperature table turns into C_Tdyn and psi.
pub(super) fn condition(v: &mut Validator, t: &Option<Spanned<RawValue>>, el: &str) -> Condition {
    let Some(t) = t else { return Condition::Nominal };
    match t.get_ref() {
        RawValue::Text(x) if x == "nominal" => Condition::Nominal,
        RawValue::Text(x) if x == "warm" => Condition::Warm,
        RawValue::Text(x) if crate::units::parse_quantity(x, Quantity::Temperature).is_err() => {
            v.push(
                el,
                "temperature",
                format!(
                    "unknown '{x}'; expected \"nominal\" or \"warm\" (which catalogue values to use) or a rubber \
                     temperature such as \"80 degC\""
                ),
                span(t),
            );
            Condition::Nominal
        }
        _ => v
            .quantity(t, Quantity::Temperature, Rule::Any, el, "temperature")
            .map_or(Condition::Nominal, Condition::Temperature),
    }
}
