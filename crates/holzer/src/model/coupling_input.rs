//! `[[coupling]]` as written and its reading into a [`Coupling`]: the kinds' keys, the progressive table,
//! the damping, and (for `type = "flexible"`) the catalogue data of [`super::flexible`].

use std::collections::HashMap;
use std::ops::Range;

use serde::Deserialize;
use toml::Spanned;

use super::coupling::{Characteristic, Coupling, CouplingDamping, CouplingLaw};
use super::file::RawValue;
use super::validate::{name_ok, span, Rule, Validator};
use super::End;
use crate::units::Quantity;
/// `[[coupling]]` as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawCoupling {
    pub name: Option<Spanned<String>>,
    #[serde(rename = "type")]
    pub kind: Option<Spanned<String>>,
    pub between: Option<Spanned<Vec<Spanned<String>>>>,
    pub stiffness: Option<Spanned<RawValue>>,
    pub backlash: Option<Spanned<RawValue>>,
    pub twist: Option<Spanned<Vec<Spanned<RawValue>>>>,
    pub torque: Option<Spanned<Vec<Spanned<RawValue>>>>,
    pub capacity: Option<Spanned<RawValue>>,
    pub engage_start: Option<Spanned<RawValue>>,
    pub engage_duration: Option<Spanned<RawValue>>,
    pub damping: Option<Spanned<RawValue>>,
    pub damping_speeds: Option<Spanned<Vec<Spanned<RawValue>>>>,
    pub damping_values: Option<Spanned<Vec<Spanned<RawValue>>>>,
    pub loss_factor: Option<Spanned<RawValue>>,
    pub mean_torque_speeds: Option<Spanned<Vec<Spanned<RawValue>>>>,
    pub mean_torques: Option<Spanned<Vec<Spanned<RawValue>>>>,
    // type = "flexible" (see super::flexible)
    pub catalogue: Option<Spanned<String>>,
    pub part: Option<Spanned<String>>,
    pub temperature: Option<Spanned<RawValue>>,
    pub temperature_factor: Option<Spanned<RawValue>>,
    pub dynamic_stiffness: Option<Spanned<RawValue>>,
    pub dynamic_stiffness_warm: Option<Spanned<RawValue>>,
    pub relative_damping: Option<Spanned<RawValue>>,
    pub relative_damping_warm: Option<Spanned<RawValue>>,
    pub nominal_torque: Option<Spanned<RawValue>>,
    pub max_torque: Option<Spanned<super::flexible_input::RawMaxTorque>>,
    pub vibratory_torque: Option<Spanned<RawValue>>,
    pub max_torque_range: Option<Spanned<RawValue>>,
    pub power_loss_allowed: Option<Spanned<RawValue>>,
    pub power_loss_ambient: Option<Spanned<RawValue>>,
    pub max_speed: Option<Spanned<RawValue>>,
    pub warm_stiffer: Option<Spanned<bool>>,
    pub frequencies: Option<Spanned<Vec<Spanned<RawValue>>>>,
    pub stiffness_factors: Option<Spanned<Vec<Spanned<RawValue>>>>,
    pub damping_factors: Option<Spanned<Vec<Spanned<RawValue>>>>,
    pub temperatures: Option<Spanned<Vec<Spanned<RawValue>>>>,
    pub stiffness_temperature_factors: Option<Spanned<Vec<Spanned<RawValue>>>>,
    pub damping_temperature_factors: Option<Spanned<Vec<Spanned<RawValue>>>>,
    pub load_torques: Option<Spanned<Vec<Spanned<RawValue>>>>,
    pub stiffness_load_factors: Option<Spanned<Vec<Spanned<RawValue>>>>,
    pub damping_load_factors: Option<Spanned<Vec<Spanned<RawValue>>>>,
    pub max_temperature: Option<Spanned<RawValue>>,
    pub ambient_temperature: Option<Spanned<RawValue>>,
}

impl RawCoupling {
    /// The flexible coupling's data keys as written in the model.
    fn data_keys(&self) -> super::flexible_input::DataKeys<'_> {
        super::flexible_input::DataKeys {
            dynamic_stiffness: &self.dynamic_stiffness,
            dynamic_stiffness_warm: &self.dynamic_stiffness_warm,
            relative_damping: &self.relative_damping,
            relative_damping_warm: &self.relative_damping_warm,
            nominal_torque: &self.nominal_torque,
            max_torque: &self.max_torque,
            vibratory_torque: &self.vibratory_torque,
            max_torque_range: &self.max_torque_range,
            power_loss_allowed: &self.power_loss_allowed,
            power_loss_ambient: &self.power_loss_ambient,
            max_speed: &self.max_speed,
            warm_stiffer: &self.warm_stiffer,
            frequencies: &self.frequencies,
            stiffness_factors: &self.stiffness_factors,
            damping_factors: &self.damping_factors,
            temperatures: &self.temperatures,
            stiffness_temperature_factors: &self.stiffness_temperature_factors,
            damping_temperature_factors: &self.damping_temperature_factors,
            load_torques: &self.load_torques,
            stiffness_load_factors: &self.stiffness_load_factors,
            damping_load_factors: &self.damping_load_factors,
            max_temperature: &self.max_temperature,
        }
    }

    /// Spans of the keys only a flexible coupling has, by name (those given).
    fn flexible_keys(&self) -> Vec<(&'static str, Range<usize>)> {
        let v = |x: &Option<Spanned<RawValue>>| x.as_ref().map(|x| x.span());
        let s = |x: &Option<Spanned<String>>| x.as_ref().map(|x| x.span());
        let l = |x: &Option<Spanned<Vec<Spanned<RawValue>>>>| x.as_ref().map(|x| x.span());
        [
            ("catalogue", s(&self.catalogue)),
            ("part", s(&self.part)),
            ("temperature", v(&self.temperature)),
            ("temperature_factor", v(&self.temperature_factor)),
            ("dynamic_stiffness", v(&self.dynamic_stiffness)),
            ("dynamic_stiffness_warm", v(&self.dynamic_stiffness_warm)),
            ("relative_damping", v(&self.relative_damping)),
            ("relative_damping_warm", v(&self.relative_damping_warm)),
            ("nominal_torque", v(&self.nominal_torque)),
            ("max_torque", self.max_torque.as_ref().map(|x| x.span())),
            ("vibratory_torque", v(&self.vibratory_torque)),
            ("max_torque_range", v(&self.max_torque_range)),
            ("power_loss_allowed", v(&self.power_loss_allowed)),
            ("power_loss_ambient", v(&self.power_loss_ambient)),
            ("max_speed", v(&self.max_speed)),
            ("warm_stiffer", self.warm_stiffer.as_ref().map(|x| x.span())),
            ("frequencies", self.frequencies.as_ref().map(|x| x.span())),
            ("stiffness_factors", self.stiffness_factors.as_ref().map(|x| x.span())),
            ("damping_factors", l(&self.damping_factors)),
            ("temperatures", l(&self.temperatures)),
            ("stiffness_temperature_factors", l(&self.stiffness_temperature_factors)),
            ("damping_temperature_factors", l(&self.damping_temperature_factors)),
            ("load_torques", l(&self.load_torques)),
            ("stiffness_load_factors", l(&self.stiffness_load_factors)),
            ("damping_load_factors", l(&self.damping_load_factors)),
            ("max_temperature", v(&self.max_temperature)),
            ("ambient_temperature", v(&self.ambient_temperature)),
        ]
        .into_iter()
        .filter_map(|(k, at)| at.map(|at| (k, at)))
        .collect()
    }
}

/// A flexible coupling's rating: its data from the model and its catalogue part (the model's keys first).
fn flexible(
    v: &mut Validator,
    r: &RawCoupling,
    el: &str,
    at: Option<Range<usize>>,
    load: &dyn Fn(&str) -> Result<String, String>,
) -> Option<super::flexible::Rating> {
    let before = v.count();
    let mut own = super::flexible_input::read(v, &r.data_keys(), el);
    own.ambient_temperature =
        v.optional(&r.ambient_temperature, Quantity::Temperature, Rule::Any, el, "ambient_temperature");
    let (data, part) = match (&r.catalogue, &r.part) {
        (None, None) => (own, (None, None)),
        (Some(c), Some(p)) => {
            let from = super::catalogue::part(v, c.get_ref(), p.get_ref(), load, el, span(p))?;
            (own.or(from), (Some(p.get_ref().clone()), Some(c.get_ref().clone())))
        }
        (Some(c), None) => {
            v.push(el, "part", "a `catalogue` needs the `part` to take from it", span(c));
            return None;
        }
        (None, Some(p)) => {
            v.push(el, "catalogue", "a `part` needs the `catalogue` file it is listed in", span(p));
            return None;
        }
    };
    let condition = super::flexible_input::condition(v, &r.temperature, el);
    let factor = v.optional(&r.temperature_factor, Quantity::Dimensionless, Rule::Positive, el, "temperature_factor");
    if let Some(f) = factor.filter(|&f| f < 1.0) {
        v.push(el, "temperature_factor", format!("S_t is at least 1 (DIN 740-2), got {f}"), at.clone());
        return None;
    }
    if v.count() > before {
        // A key given but wrong is reported already; the rating would only add "missing" on top.
        return None;
    }
    super::flexible_input::rating(v, data, condition, factor.unwrap_or(1.0), part, el, at)
}

const KINDS: &str = "\"backlash\", \"progressive\", \"clutch\", \"spring\" or \"flexible\"";

pub(super) fn list(
    v: &mut Validator,
    l: &Spanned<Vec<Spanned<RawValue>>>,
    q: Quantity,
    rule: Rule,
    el: &str,
    field: &str,
) -> Option<Vec<f64>> {
    let vals: Vec<Option<f64>> = l.get_ref().iter().map(|x| v.quantity(x, q, rule, el, field)).collect();
    vals.into_iter().collect()
}

fn progressive(v: &mut Validator, r: &RawCoupling, el: &str, at: Option<Range<usize>>) -> Option<Characteristic> {
    let (Some(tw), Some(tq)) = (&r.twist, &r.torque) else {
        v.push(el, "twist", "a progressive coupling needs `twist` (rad or \"deg\") and `torque` (N m) arrays", at);
        return None;
    };
    let twist = list(v, tw, Quantity::Angle, Rule::Any, el, "twist")?;
    let torque = list(v, tq, Quantity::Torque, Rule::Any, el, "torque")?;
    if twist.len() != torque.len() || twist.len() < 2 {
        v.push(
            el,
            "torque",
            format!(
                "needs one torque per twist, at least two points ({} twists, {} torques)",
                twist.len(),
                torque.len()
            ),
            span(tq),
        );
        return None;
    }
    if let Some(k) = (1..twist.len()).find(|&k| twist[k] <= twist[k - 1]) {
        v.push(
            el,
            "twist",
            format!("must increase strictly, but point {} ({} rad) follows {} rad", k + 1, twist[k], twist[k - 1]),
            span(tw),
        );
        return None;
    }
    if let Some(k) = (1..torque.len()).find(|&k| torque[k] < torque[k - 1]) {
        v.push(
            el,
            "torque",
            format!(
                "must not decrease with the twist (a passive coupling), but point {} ({} N m) follows {} N m",
                k + 1,
                torque[k],
                torque[k - 1]
            ),
            span(tq),
        );
        return None;
    }
    // Only twists >= 0 given: the characteristic is odd, T(-x) = -T(x).
    let (twist, torque) = if twist[0] >= 0.0 {
        if twist[0] != 0.0 || torque[0] != 0.0 {
            v.push(el, "twist", "a table of twists >= 0 is mirrored (T(-x) = -T(x)) and must start at 0 rad, 0 N m; else give negative twists too", span(tw));
            return None;
        }
        let mut x: Vec<f64> = twist.iter().skip(1).rev().map(|x| -x).collect();
        let mut y: Vec<f64> = torque.iter().skip(1).rev().map(|y| -y).collect();
        x.extend(&twist);
        y.extend(&torque);
        (x, y)
    } else {
        (twist, torque)
    };
    let c = Characteristic::table(twist, torque);
    let scale = c.torque.iter().fold(0.0_f64, |m, t| m.max(t.abs()));
    if *c.twist.last().unwrap_or(&0.0) < 0.0 || c.torque(0.0).abs() > 1e-9 * scale {
        v.push(
            el,
            "torque",
            format!("the characteristic must pass through zero torque at zero twist, got {} N m", c.torque(0.0)),
            span(tq),
        );
        return None;
    }
    if c.slope_at_zero() <= 0.0 {
        v.push(
            el,
            "torque",
            "the characteristic has no stiffness at zero twist (the linear analyses need one)",
            span(tq),
        );
        return None;
    }
    Some(c)
}

fn damping(v: &mut Validator, r: &RawCoupling, el: &str) -> CouplingDamping {
    match (&r.damping, &r.damping_speeds, &r.damping_values) {
        (Some(d), None, None) => {
            CouplingDamping::Constant(v.quantity(d, Quantity::Damping, Rule::NonNegative, el, "damping").unwrap_or(0.0))
        }
        (None, Some(s), Some(c)) => {
            let speeds = list(v, s, Quantity::Speed, Rule::NonNegative, el, "damping_speeds");
            let values = list(v, c, Quantity::Damping, Rule::NonNegative, el, "damping_values");
            let (Some(speeds), Some(values)) = (speeds, values) else { return CouplingDamping::Constant(0.0) };
            if speeds.len() != values.len() || speeds.is_empty() {
                v.push(
                    el,
                    "damping_values",
                    format!("needs one value per speed ({} speeds, {} values)", speeds.len(), values.len()),
                    span(c),
                );
            } else if speeds.windows(2).any(|w| w[1] <= w[0]) {
                v.push(el, "damping_speeds", "must be strictly ascending", span(s));
            } else {
                return CouplingDamping::SpeedTable { speeds, values };
            }
            CouplingDamping::Constant(0.0)
        }
        (None, None, None) => CouplingDamping::Constant(0.0),
        (Some(d), _, _) => {
            v.push(
                el,
                "damping",
                "give `damping` (constant) or `damping_speeds` with `damping_values`, not both",
                span(d),
            );
            CouplingDamping::Constant(0.0)
        }
        (None, s, c) => {
            let at = s.as_ref().map(|x| x.span()).or(c.as_ref().map(|x| x.span()));
            v.push(
                el,
                "damping_speeds",
                "speed-dependent damping needs both `damping_speeds` and `damping_values`",
                at,
            );
            CouplingDamping::Constant(0.0)
        }
    }
}

/// Validates the `[[coupling]]` tables; `ends` resolves `between` (ground allowed).
pub(super) fn couplings(
    v: &mut Validator,
    raw: &[Spanned<RawCoupling>],
    names: &HashMap<&str, usize>,
    ends: &mut dyn FnMut(
        &mut Validator,
        &Option<Spanned<Vec<Spanned<String>>>>,
        &str,
        Option<Range<usize>>,
    ) -> Option<[End; 2]>,
    load: &dyn Fn(&str) -> Result<String, String>,
) -> Vec<Coupling> {
    let mut out = Vec::new();
    for (k, c) in raw.iter().enumerate() {
        let r = c.get_ref();
        let el = match (&r.name, &r.between) {
            (Some(n), _) => format!("coupling '{}'", n.get_ref()),
            (None, Some(b)) if b.get_ref().len() == 2 => {
                format!("coupling '{}-{}'", b.get_ref()[0].get_ref(), b.get_ref()[1].get_ref())
            }
            _ => format!("coupling #{}", k + 1),
        };
        if let Some(n) = &r.name {
            name_ok(v, n, &el);
        }
        let at = span(c);
        let e = ends(v, &r.between, &el, at.clone());
        let (law, rating) = kind_law(v, r, &el, at.clone(), load);
        let damping = damping(v, r, &el);
        let loss_factor = match &rating {
            Some(x) => x.loss_factor(),
            None => v
                .optional(&r.loss_factor, Quantity::Dimensionless, Rule::NonNegative, &el, "loss_factor")
                .unwrap_or(0.0),
        };
        if let (Some(ends), Some(law)) = (e, law) {
            let name = r.name.as_ref().map_or_else(
                || {
                    let label = |e: End| match e {
                        End::Ground => super::GROUND.to_string(),
                        End::Node(i) => {
                            names.iter().find(|(_, &j)| j == i).map_or(String::new(), |(n, _)| n.to_string())
                        }
                    };
                    format!("{}-{}", label(ends[0]), label(ends[1]))
                },
                |n| n.get_ref().clone(),
            );
            let takes_mean = matches!(law, CouplingLaw::Progressive(_)) || rating.is_some();
            let mean_torque = super::coupling_mean::read(v, r, &el, takes_mean);
            if rating.as_ref().is_some_and(|x| x.load_table.is_some()) && mean_torque.is_none() {
                v.push(
                    &el,
                    "load_torques",
                    "C_Tdyn over the load torque needs the mean torque the coupling carries over speed \
                     (`mean_torque_speeds`, `mean_torques`)",
                    span(c),
                );
            }
            out.push(Coupling { name, ends, law, damping, loss_factor, mean_torque, rating, span: at });
        }
    }
    out
}

/// Which kinds take each of the kind-specific keys (the flexible coupling's own keys aside).
const TAKES: [(&str, &[&str]); 11] = [
    ("stiffness", &["backlash", "clutch", "spring"]),
    ("backlash", &["backlash"]),
    ("twist", &["progressive"]),
    ("torque", &["progressive"]),
    ("capacity", &["clutch"]),
    ("engage_start", &["clutch"]),
    ("engage_duration", &["clutch"]),
    ("loss_factor", &["progressive", "spring"]),
    ("damping", &["backlash", "progressive", "clutch", "spring"]),
    ("damping_speeds", &["backlash", "progressive", "clutch", "spring"]),
    ("damping_values", &["backlash", "progressive", "clutch", "spring"]),
];

impl RawCoupling {
    /// Spans of the kind-specific keys of [`TAKES`], by name (those given).
    fn kind_keys(&self) -> Vec<(&'static str, Range<usize>)> {
        let v = |x: &Option<Spanned<RawValue>>| x.as_ref().map(|x| x.span());
        let l = |x: &Option<Spanned<Vec<Spanned<RawValue>>>>| x.as_ref().map(|x| x.span());
        [
            ("stiffness", v(&self.stiffness)),
            ("backlash", v(&self.backlash)),
            ("twist", l(&self.twist)),
            ("torque", l(&self.torque)),
            ("capacity", v(&self.capacity)),
            ("engage_start", v(&self.engage_start)),
            ("engage_duration", v(&self.engage_duration)),
            ("loss_factor", v(&self.loss_factor)),
            ("damping", v(&self.damping)),
            ("damping_speeds", l(&self.damping_speeds)),
            ("damping_values", l(&self.damping_values)),
        ]
        .into_iter()
        .filter_map(|(k, at)| at.map(|at| (k, at)))
        .collect()
    }
}

/// The keys given that a coupling of `kind` does not take: each an error naming the kind.
fn reject_foreign(v: &mut Validator, r: &RawCoupling, el: &str, kind: &str) {
    if kind != "flexible" {
        for (key, at) in r.flexible_keys() {
            v.push(el, key, "a key of a flexible coupling (type = \"flexible\") only", Some(at));
        }
    }
    for (key, at) in r.kind_keys() {
        let takes = TAKES.iter().find(|(k, _)| *k == key).is_some_and(|(_, kinds)| kinds.contains(&kind));
        if !takes {
            v.push(el, key, format!("not a key of a {kind} coupling"), Some(at));
        }
    }
}

/// The law of a coupling of the kind `type` names, and a flexible coupling's rating (`None`s after a
/// reported problem); the keys of other kinds are refused.
fn kind_law(
    v: &mut Validator,
    r: &RawCoupling,
    el: &str,
    at: Option<Range<usize>>,
    load: &dyn Fn(&str) -> Result<String, String>,
) -> (Option<CouplingLaw>, Option<super::flexible::Rating>) {
    let kind = r.kind.as_ref().map(|t| (t.get_ref().as_str(), t.span()));
    let required = |v: &mut Validator, x, q, rule, field| v.required(x, q, rule, el, field, at.clone());
    match kind {
        Some((k @ ("backlash" | "progressive" | "clutch" | "spring" | "flexible"), _)) => reject_foreign(v, r, el, k),
        Some((other, s)) => {
            v.push(el, "type", format!("unknown coupling type '{other}'; expected {KINDS}"), Some(s));
            return (None, None);
        }
        None => {
            v.push(el, "type", format!("missing; expected {KINDS}"), at);
            return (None, None);
        }
    }
    let law = match kind.map(|k| k.0) {
        Some("backlash") => {
            let k = required(v, &r.stiffness, Quantity::Stiffness, Rule::Positive, "stiffness");
            let g = required(v, &r.backlash, Quantity::Angle, Rule::NonNegative, "backlash");
            k.zip(g).map(|(stiffness, backlash)| CouplingLaw::Backlash { stiffness, backlash })
        }
        Some("progressive") => progressive(v, r, el, at.clone()).map(CouplingLaw::Progressive),
        Some("clutch") => clutch(v, r, el, at.clone()),
        Some("spring") => required(v, &r.stiffness, Quantity::Stiffness, Rule::Positive, "stiffness")
            .map(|stiffness| CouplingLaw::Spring { stiffness }),
        _ => {
            let rating = flexible(v, r, el, at.clone(), load);
            let law = rating.as_ref().map(|x| CouplingLaw::Spring { stiffness: x.dynamic_stiffness });
            return (law, rating);
        }
    };
    (law, None)
}

/// A clutch's stiffness, capacity and optional engagement.
fn clutch(v: &mut Validator, r: &RawCoupling, el: &str, at: Option<Range<usize>>) -> Option<CouplingLaw> {
    let k = v.required(&r.stiffness, Quantity::Stiffness, Rule::Positive, el, "stiffness", at.clone());
    let cap = v.required(&r.capacity, Quantity::Torque, Rule::Positive, el, "capacity", at.clone());
    let start = v.optional(&r.engage_start, Quantity::Time, Rule::NonNegative, el, "engage_start");
    let duration = v.optional(&r.engage_duration, Quantity::Time, Rule::NonNegative, el, "engage_duration");
    let engagement = match (&r.engage_start, &r.engage_duration) {
        (None, None) => Some(None),
        (Some(_), Some(_)) => start.zip(duration).map(Some),
        _ => {
            v.push(el, "engage_start", "an engagement needs both `engage_start` and `engage_duration` (s)", at.clone());
            None
        }
    };
    match (k, cap, engagement) {
        (Some(stiffness), Some(capacity), Some(engagement)) => {
            Some(CouplingLaw::Clutch { stiffness, capacity, engagement })
        }
        _ => None,
    }
}
