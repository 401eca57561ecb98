//! Nonlinear couplings (`[[coupling]]`): backlash, progressive (table) couplings, friction clutches and
//! springs with speed-dependent damping. The time domain integrates their true characteristics; the linear
//! analyses (modes, Campbell, forced response) use the linearisation [`Coupling::linear_stiffness`] /
//! [`Coupling::linear_damping`] documented per kind.

use std::collections::HashMap;
use std::ops::Range;

use serde::Deserialize;
use toml::Spanned;

use super::file::RawValue;
use super::validate::{name_ok, span, Rule, Validator};
use super::End;
use crate::units::Quantity;

/// A piecewise-linear torque-twist characteristic T(theta), N m over rad: linear interpolation between
/// the points, continued with the first and last slopes outside them.
#[derive(Clone, Debug, PartialEq)]
pub struct Characteristic {
    /// Twists, rad, strictly increasing (at least one).
    pub twist: Vec<f64>,
    /// Torques, N m, one per twist.
    pub torque: Vec<f64>,
    /// Slope below the first point, N m/rad.
    pub left_slope: f64,
    /// Slope above the last point, N m/rad.
    pub right_slope: f64,
}

impl Characteristic {
    /// A linear spring T = k theta.
    pub fn linear(k: f64) -> Characteristic {
        Characteristic { twist: vec![0.0], torque: vec![0.0], left_slope: k, right_slope: k }
    }

    /// Free play of total width `gap` (rad) with contact stiffness `k` beyond +-gap/2.
    pub fn backlash(k: f64, gap: f64) -> Characteristic {
        Characteristic { twist: vec![-0.5 * gap, 0.5 * gap], torque: vec![0.0, 0.0], left_slope: k, right_slope: k }
    }

    /// A table with the end slopes of its first and last segments (zero slope for a single point).
    pub fn table(twist: Vec<f64>, torque: Vec<f64>) -> Characteristic {
        let n = twist.len();
        let slope = |i: usize| (torque[i + 1] - torque[i]) / (twist[i + 1] - twist[i]);
        let (left_slope, right_slope) = if n >= 2 { (slope(0), slope(n - 2)) } else { (0.0, 0.0) };
        Characteristic { twist, torque, left_slope, right_slope }
    }

    /// Index of the segment holding `x`: 0 is below the first point, k in 1..n between points k-1 and k,
    /// n above the last.
    pub(crate) fn segment(&self, x: f64) -> usize {
        self.twist.partition_point(|&p| p <= x)
    }

    /// Torque at twist `x`, N m.
    pub fn torque(&self, x: f64) -> f64 {
        let n = self.twist.len();
        match self.segment(x) {
            0 => self.torque[0] + self.left_slope * (x - self.twist[0]),
            k if k == n => self.torque[n - 1] + self.right_slope * (x - self.twist[n - 1]),
            k => {
                let (x0, x1) = (self.twist[k - 1], self.twist[k]);
                self.torque[k - 1] + (self.torque[k] - self.torque[k - 1]) * (x - x0) / (x1 - x0)
            }
        }
    }

    /// Tangent stiffness dT/dtheta at `x` (the segment to the right at a breakpoint), N m/rad.
    pub fn slope(&self, x: f64) -> f64 {
        let n = self.twist.len();
        match self.segment(x) {
            0 => self.left_slope,
            k if k == n => self.right_slope,
            k => (self.torque[k] - self.torque[k - 1]) / (self.twist[k] - self.twist[k - 1]),
        }
    }

    /// Tangent stiffness at zero twist: the mean of the two sides at a breakpoint, N m/rad.
    pub fn slope_at_zero(&self) -> f64 {
        let right = self.slope(0.0);
        let left = self.slope(-f64::MIN_POSITIVE);
        0.5 * (left + right)
    }

    /// Mean torque over the twists between `x0` and `x1`: (V(x1) - V(x0)) / (x1 - x0) with V the
    /// potential energy, computed exactly segment by segment (no cancellation for close ends); T(x0) when
    /// they coincide.
    pub fn mean_torque(&self, x0: f64, x1: f64) -> f64 {
        let (lo, hi) = if x0 <= x1 { (x0, x1) } else { (x1, x0) };
        if hi - lo <= 0.0 {
            return self.torque(x0);
        }
        let (s0, s1) = (self.segment(lo), self.segment(hi));
        if s0 == s1 {
            return 0.5 * (self.torque(lo) + self.torque(hi));
        }
        // Breakpoints strictly inside (lo, hi): twist[s0 .. s1].
        let mut work = 0.0;
        let mut x = lo;
        let mut t = self.torque(lo);
        for &p in &self.twist[s0..s1] {
            let tp = self.torque(p);
            work += 0.5 * (t + tp) * (p - x);
            x = p;
            t = tp;
        }
        let th = self.torque(hi);
        work += 0.5 * (t + th) * (hi - x);
        work / (hi - lo)
    }
}

/// What a coupling transmits.
#[derive(Clone, Debug, PartialEq)]
pub enum CouplingLaw {
    /// Free play `backlash` (total, rad) then contact stiffness `stiffness` (N m/rad). Damping acts only
    /// in contact and never pulls the contact faces together.
    Backlash {
        /// Contact stiffness, N m/rad, > 0.
        stiffness: f64,
        /// Total free play, rad, >= 0 (+-backlash/2 about zero twist).
        backlash: f64,
    },
    /// A progressive (or any monotonic) torque-twist characteristic from a table.
    Progressive(Characteristic),
    /// A friction clutch: elastic (`stiffness`) while it sticks, slipping at the torque `capacity`.
    Clutch {
        /// Torsional stiffness of the engaged clutch (its spring pack, lining and hub), N m/rad, > 0.
        stiffness: f64,
        /// Friction torque capacity when fully engaged, N m, > 0.
        capacity: f64,
        /// Engagement: the capacity rises linearly from 0 at `start` (s) to full at `start + duration`;
        /// before `start` the clutch is open. `None`: engaged from t = 0.
        engagement: Option<(f64, f64)>,
    },
    /// A linear spring (with speed-dependent damping, the reason to write it as a coupling).
    Spring {
        /// N m/rad, > 0.
        stiffness: f64,
    },
}

/// The viscous damping of a coupling, in parallel with its law.
#[derive(Clone, Debug, PartialEq)]
pub enum CouplingDamping {
    /// A constant coefficient, N m s/rad.
    Constant(f64),
    /// c(omega) interpolated linearly over the running speed |omega| of the coupling (its first end, own
    /// frame), clamped outside the table.
    SpeedTable {
        /// rad/s, strictly increasing, >= 0.
        speeds: Vec<f64>,
        /// N m s/rad, >= 0, one per speed.
        values: Vec<f64>,
    },
}

impl CouplingDamping {
    /// The coefficient at running speed `omega` (rad/s), N m s/rad.
    pub fn at(&self, omega: f64) -> f64 {
        match self {
            CouplingDamping::Constant(c) => *c,
            CouplingDamping::SpeedTable { speeds, values } => {
                let w = omega.abs();
                let k = speeds.partition_point(|&s| s <= w);
                if k == 0 {
                    values[0]
                } else if k == speeds.len() {
                    values[k - 1]
                } else {
                    let t = (w - speeds[k - 1]) / (speeds[k] - speeds[k - 1]);
                    values[k - 1] + t * (values[k] - values[k - 1])
                }
            }
        }
    }
}

/// A nonlinear coupling between two nodes (or a node and the ground).
#[derive(Clone, Debug, PartialEq)]
pub struct Coupling {
    /// Unique among shafts, gears, dampers and couplings; default `"<a>-<b>"`.
    pub name: String,
    /// The two ends; both turn at the same speed (like a shaft's).
    pub ends: [End; 2],
    /// The torque law.
    pub law: CouplingLaw,
    /// Viscous damping in parallel.
    pub damping: CouplingDamping,
    /// Hysteretic loss factor of the elastic part (progressive and spring couplings): forced response
    /// k (1 + i eta); time domain c = eta k_t(theta) / w_ref with the tangent stiffness k_t.
    pub loss_factor: f64,
    /// The mean torque it carries over speed (a progressive coupling's speed-dependent stiffness, see
    /// [`super::coupling_mean`]); `None`: the linear analyses use zero twist.
    pub mean_torque: Option<super::coupling_mean::MeanTorque>,
    /// Where it is written in the model file.
    pub span: Option<Range<usize>>,
}

impl Coupling {
    /// The stiffness the linear analyses use, N m/rad: backlash in contact (the contact stiffness),
    /// progressive at zero twist (tangent), clutch engaged and sticking, spring as given.
    pub fn linear_stiffness(&self) -> f64 {
        match &self.law {
            CouplingLaw::Backlash { stiffness, .. }
            | CouplingLaw::Clutch { stiffness, .. }
            | CouplingLaw::Spring { stiffness } => *stiffness,
            CouplingLaw::Progressive(c) => c.slope_at_zero(),
        }
    }

    /// The damping the linear analyses use, N m s/rad: the constant, or the table's value at its lowest
    /// speed.
    pub fn linear_damping(&self) -> f64 {
        match &self.damping {
            CouplingDamping::Constant(c) => *c,
            CouplingDamping::SpeedTable { values, .. } => values[0],
        }
    }

    /// The elastic characteristic, for the kinds that have one (not the clutch).
    pub fn characteristic(&self) -> Option<Characteristic> {
        match &self.law {
            CouplingLaw::Backlash { stiffness, backlash } => Some(Characteristic::backlash(*stiffness, *backlash)),
            CouplingLaw::Progressive(c) => Some(c.clone()),
            CouplingLaw::Spring { stiffness } => Some(Characteristic::linear(*stiffness)),
            CouplingLaw::Clutch { .. } => None,
        }
    }
}

/// The value rules of a coupling built in Rust (the file path checks the same with spans).
pub(crate) fn value_problems(c: &Coupling) -> Vec<String> {
    let mut out = Vec::new();
    let mut shape = Vec::new();
    let mut rule = |what: &str, x: f64, r: Rule| {
        if let Some(m) = super::validate::rule_message(x, r) {
            out.push(format!("{what}: {m}"));
        }
    };
    match &c.law {
        CouplingLaw::Backlash { stiffness, backlash } => {
            rule("stiffness", *stiffness, Rule::Positive);
            rule("backlash", *backlash, Rule::NonNegative);
        }
        CouplingLaw::Clutch { stiffness, capacity, engagement } => {
            rule("stiffness", *stiffness, Rule::Positive);
            rule("capacity", *capacity, Rule::Positive);
            if let Some((s, d)) = engagement {
                rule("engage_start", *s, Rule::NonNegative);
                rule("engage_duration", *d, Rule::NonNegative);
            }
        }
        CouplingLaw::Spring { stiffness } => rule("stiffness", *stiffness, Rule::Positive),
        CouplingLaw::Progressive(ch) => {
            let ok = !ch.twist.is_empty()
                && ch.twist.len() == ch.torque.len()
                && ch.twist.windows(2).all(|w| w[1] > w[0])
                && ch.torque.windows(2).all(|w| w[1] >= w[0])
                && ch.twist.iter().chain(&ch.torque).all(|x| x.is_finite())
                && ch.left_slope >= 0.0
                && ch.right_slope >= 0.0
                && ch.slope_at_zero() > 0.0;
            if !ok {
                shape.push("the table needs strictly increasing twists, non-decreasing torques, non-negative end slopes and a stiffness at zero twist".to_string());
            }
        }
    }
    rule("loss_factor", c.loss_factor, Rule::NonNegative);
    match &c.damping {
        CouplingDamping::Constant(x) => rule("damping", *x, Rule::NonNegative),
        CouplingDamping::SpeedTable { speeds, values } => {
            if speeds.is_empty() || speeds.len() != values.len() || speeds.windows(2).any(|w| w[1] <= w[0]) {
                shape.push("damping table: needs strictly ascending speeds and one value per speed".to_string());
            }
            for x in speeds.iter().chain(values) {
                rule("damping table", *x, Rule::NonNegative);
            }
        }
    }
    out.extend(shape);
    out
}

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
}

const KINDS: &str = "\"backlash\", \"progressive\", \"clutch\" or \"spring\"";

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

/// Keys that belong to other kinds: each one given is an error naming the kind it belongs to.
fn reject(v: &mut Validator, el: &str, kind: &str, fields: &[(&str, Option<Option<Range<usize>>>)]) {
    for (name, at) in fields {
        if let Some(at) = at {
            v.push(el, name, format!("not a key of a {kind} coupling"), at.clone());
        }
    }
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
        let sp = |x: &Option<Spanned<RawValue>>| x.as_ref().map(|x| Some(x.span()));
        let spl = |x: &Option<Spanned<Vec<Spanned<RawValue>>>>| x.as_ref().map(|x| Some(x.span()));
        let kind = r.kind.as_ref().map(|t| (t.get_ref().as_str(), t.span()));
        let law = match kind {
            Some(("backlash", _)) => {
                reject(
                    v,
                    &el,
                    "backlash",
                    &[
                        ("twist", spl(&r.twist)),
                        ("torque", spl(&r.torque)),
                        ("capacity", sp(&r.capacity)),
                        ("engage_start", sp(&r.engage_start)),
                        ("engage_duration", sp(&r.engage_duration)),
                        ("loss_factor", sp(&r.loss_factor)),
                    ],
                );
                let k = v.required(&r.stiffness, Quantity::Stiffness, Rule::Positive, &el, "stiffness", at.clone());
                let g = v.required(&r.backlash, Quantity::Angle, Rule::NonNegative, &el, "backlash", at.clone());
                match (k, g) {
                    (Some(stiffness), Some(backlash)) => Some(CouplingLaw::Backlash { stiffness, backlash }),
                    _ => None,
                }
            }
            Some(("progressive", _)) => {
                reject(
                    v,
                    &el,
                    "progressive",
                    &[
                        ("stiffness", sp(&r.stiffness)),
                        ("backlash", sp(&r.backlash)),
                        ("capacity", sp(&r.capacity)),
                        ("engage_start", sp(&r.engage_start)),
                        ("engage_duration", sp(&r.engage_duration)),
                    ],
                );
                progressive(v, r, &el, at.clone()).map(CouplingLaw::Progressive)
            }
            Some(("clutch", _)) => {
                reject(
                    v,
                    &el,
                    "clutch",
                    &[
                        ("twist", spl(&r.twist)),
                        ("torque", spl(&r.torque)),
                        ("backlash", sp(&r.backlash)),
                        ("loss_factor", sp(&r.loss_factor)),
                    ],
                );
                let k = v.required(&r.stiffness, Quantity::Stiffness, Rule::Positive, &el, "stiffness", at.clone());
                let cap = v.required(&r.capacity, Quantity::Torque, Rule::Positive, &el, "capacity", at.clone());
                let start = v.optional(&r.engage_start, Quantity::Time, Rule::NonNegative, &el, "engage_start");
                let duration =
                    v.optional(&r.engage_duration, Quantity::Time, Rule::NonNegative, &el, "engage_duration");
                let engagement = match (&r.engage_start, &r.engage_duration) {
                    (None, None) => Some(None),
                    (Some(_), Some(_)) => start.zip(duration).map(Some),
                    _ => {
                        v.push(
                            &el,
                            "engage_start",
                            "an engagement needs both `engage_start` and `engage_duration` (s)",
                            at.clone(),
                        );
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
            Some(("spring", _)) => {
                reject(
                    v,
                    &el,
                    "spring",
                    &[
                        ("twist", spl(&r.twist)),
                        ("torque", spl(&r.torque)),
                        ("backlash", sp(&r.backlash)),
                        ("capacity", sp(&r.capacity)),
                        ("engage_start", sp(&r.engage_start)),
                        ("engage_duration", sp(&r.engage_duration)),
                    ],
                );
                v.required(&r.stiffness, Quantity::Stiffness, Rule::Positive, &el, "stiffness", at.clone())
                    .map(|stiffness| CouplingLaw::Spring { stiffness })
            }
            Some((other, s)) => {
                v.push(&el, "type", format!("unknown coupling type '{other}'; expected {KINDS}"), Some(s));
                None
            }
            None => {
                v.push(&el, "type", format!("missing; expected {KINDS}"), at.clone());
                None
            }
        };
        let damping = damping(v, r, &el);
        let loss_factor =
            v.optional(&r.loss_factor, Quantity::Dimensionless, Rule::NonNegative, &el, "loss_factor").unwrap_or(0.0);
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
            let mean_torque = super::coupling_mean::read(v, r, &el, matches!(law, CouplingLaw::Progressive(_)));
            out.push(Coupling { name, ends, law, damping, loss_factor, mean_torque, span: at });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_torque_is_the_exact_secant_of_the_potential() {
        let c = Characteristic::table(vec![-0.02, -0.005, 0.0, 0.01, 0.03], vec![-900.0, -100.0, 0.0, 200.0, 1500.0]);
        // Potential by fine midpoint quadrature of T.
        let v = |x: f64| {
            let n = 200_000;
            let h = x / n as f64;
            (0..n).map(|i| c.torque((i as f64 + 0.5) * h) * h).sum::<f64>()
        };
        for (a, b) in [(-0.03, 0.04), (-0.004, 0.002), (0.012, 0.011), (0.001, 0.009), (0.05, -0.05)] {
            let exact = (v(b) - v(a)) / (b - a);
            assert!((c.mean_torque(a, b) - exact).abs() < 1e-6 * 1500.0, "{a} {b}: {} vs {exact}", c.mean_torque(a, b));
        }
        assert_eq!(c.mean_torque(0.02, 0.02), c.torque(0.02));
        let b = Characteristic::backlash(1e4, 0.01);
        assert_eq!(b.torque(0.004), 0.0);
        assert!((b.torque(0.006) - 10.0).abs() < 1e-9);
        assert!((b.torque(-0.007) + 20.0).abs() < 1e-9);
        // Entering contact from the gap: V(0.007) = 1/2 k 0.002^2, over 0.007 - 0.001.
        assert!((b.mean_torque(0.001, 0.007) - 0.5 * 1e4 * 4e-6 / 0.006).abs() < 1e-12);
        assert!((c.slope_at_zero() - 0.5 * (100.0 / 0.005 + 200.0 / 0.01)).abs() < 1e-9);
    }
}
