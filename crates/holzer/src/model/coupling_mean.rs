//! A coupling's mean torque over speed (`mean_torque_speeds`, `mean_torques` in `[[coupling]]`): what
//! makes a progressive coupling's stiffness depend on speed. A propeller or a fan loads the line with a
//! torque that rises with speed, so the coupling works at a larger twist where a progressive
//! characteristic is stiffer. The linear analyses at one speed (`holzer campbell --speed-dependent`) use
//! the tangent stiffness at the twist that carries the mean torque of that speed, and the damping table's
//! value at that speed.

use toml::Spanned;

use super::coupling::{Characteristic, Coupling, CouplingDamping, CouplingLaw};
use super::coupling_input::{list, RawCoupling};
use super::file::RawValue;
use super::validate::{span, Rule, Validator};
use crate::units::Quantity;

/// Mean torque over the coupling's speed: linear between the points, constant beyond them.
#[derive(Clone, Debug, PartialEq)]
pub struct MeanTorque {
    /// Speeds of the coupling, rad/s, strictly ascending.
    pub speeds: Vec<f64>,
    /// Mean torque at each speed, N m.
    pub torques: Vec<f64>,
}

impl MeanTorque {
    /// Mean torque at speed `w` (rad/s, its magnitude), N m.
    pub fn at(&self, w: f64) -> f64 {
        interpolate(&self.speeds, &self.torques, w.abs())
    }
}

/// Linear interpolation in an ascending table, clamped at its ends.
pub(crate) fn interpolate(x: &[f64], y: &[f64], at: f64) -> f64 {
    let k = x.partition_point(|&s| s <= at);
    if k == 0 {
        y[0]
    } else if k == x.len() {
        y[k - 1]
    } else {
        let t = (at - x[k - 1]) / (x[k] - x[k - 1]);
        y[k - 1] + t * (y[k] - y[k - 1])
    }
}

impl Characteristic {
    /// The twist at which the characteristic carries `torque` (N m), rad: the inverse of
    /// [`Characteristic::torque`] on a monotonic characteristic (the first such twist on a flat stretch);
    /// `None` when no twist carries it (a flat end).
    pub fn twist_at(&self, torque: f64) -> Option<f64> {
        let n = self.twist.len();
        if torque < self.torque[0] {
            return (self.left_slope > 0.0).then(|| self.twist[0] + (torque - self.torque[0]) / self.left_slope);
        }
        for k in 1..n {
            if torque <= self.torque[k] {
                let (t0, t1) = (self.torque[k - 1], self.torque[k]);
                let s = if t1 > t0 { (torque - t0) / (t1 - t0) } else { 0.0 };
                return Some(self.twist[k - 1] + s * (self.twist[k] - self.twist[k - 1]));
            }
        }
        (self.right_slope > 0.0).then(|| self.twist[n - 1] + (torque - self.torque[n - 1]) / self.right_slope)
    }
}

impl Coupling {
    /// True when its linearisation changes with speed: a progressive law or a flexible coupling's load
    /// table with a mean torque, or a damping table.
    pub fn speed_dependent(&self) -> bool {
        let loaded = matches!(self.law, CouplingLaw::Progressive(_))
            || self.rating.as_ref().is_some_and(|r| r.load_table.is_some());
        matches!(self.damping, CouplingDamping::SpeedTable { .. }) || (self.mean_torque.is_some() && loaded)
    }

    /// The stiffness a linear analysis at the coupling's speed `w` (rad/s) uses, N m/rad: a progressive
    /// law's tangent at the twist carrying the mean torque of that speed (at zero twist without a mean
    /// torque, or where no twist carries it); a flexible coupling's C_Tdyn times its load table's factor
    /// at that mean torque; the other laws as [`Coupling::linear_stiffness`].
    pub fn linear_stiffness_at(&self, w: f64) -> f64 {
        if let (Some(r), Some(m)) = (&self.rating, &self.mean_torque) {
            if let Some(t) = &r.load_table {
                return r.dynamic_stiffness * t.at(m.at(w).abs()).0;
            }
        }
        match (&self.law, &self.mean_torque) {
            (CouplingLaw::Progressive(c), Some(m)) => match c.twist_at(m.at(w)) {
                Some(x) if x != 0.0 => c.slope(x),
                _ => c.slope_at_zero(),
            },

            _ => self.linear_stiffness(),
        }
    }

    /// The damping a linear analysis at the coupling's speed `w` (rad/s) uses, N m s/rad.
    pub fn linear_damping_at(&self, w: f64) -> f64 {
        self.damping.at(w)
    }

    /// This coupling as a linear spring at speed `w`: the law and damping the linear analyses at that
    /// speed see.
    pub fn linearised_at(&self, w: f64) -> Coupling {
        Coupling {
            law: CouplingLaw::Spring { stiffness: self.linear_stiffness_at(w) },
            damping: CouplingDamping::Constant(self.linear_damping_at(w)),
            mean_torque: None,
            ..self.clone()
        }
    }
}

/// Reads `mean_torque_speeds` and `mean_torques` (both or neither); only a progressive coupling's
/// stiffness and a flexible coupling's load table and nominal-torque check use it (`takes`), so other
/// kinds refuse it.
pub(super) fn read(v: &mut Validator, r: &RawCoupling, el: &str, takes: bool) -> Option<MeanTorque> {
    let (s, t) = match (&r.mean_torque_speeds, &r.mean_torques) {
        (None, None) => return None,
        (Some(s), Some(t)) => (s, t),
        (s, t) => {
            let at = s.as_ref().map(|x| x.span()).or(t.as_ref().map(|x| x.span()));
            v.push(
                el,
                "mean_torques",
                "a mean torque over speed needs both `mean_torque_speeds` and `mean_torques`",
                at,
            );
            return None;
        }
    };
    if !takes {
        v.push(
            el,
            "mean_torque_speeds",
            "only a progressive or a flexible coupling uses its mean torque: not a key of this kind",
            span(s),
        );
        return None;
    }
    table(v, s, t, el)
}

fn table(
    v: &mut Validator,
    s: &Spanned<Vec<Spanned<RawValue>>>,
    t: &Spanned<Vec<Spanned<RawValue>>>,
    el: &str,
) -> Option<MeanTorque> {
    let speeds = list(v, s, Quantity::Speed, Rule::NonNegative, el, "mean_torque_speeds")?;
    let torques = list(v, t, Quantity::Torque, Rule::Any, el, "mean_torques")?;
    if speeds.is_empty() || speeds.len() != torques.len() {
        let msg = format!("needs one torque per speed ({} speeds, {} torques)", speeds.len(), torques.len());
        v.push(el, "mean_torques", msg, span(t));
        return None;
    }
    if speeds.windows(2).any(|w| w[1] <= w[0]) {
        v.push(el, "mean_torque_speeds", "must be strictly ascending", span(s));
        return None;
    }
    Some(MeanTorque { speeds, torques })
}
