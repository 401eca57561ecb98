//! Nonlinear couplings (`[[coupling]]`): backlash, progressive (table) couplings, friction clutches and
//! springs with speed-dependent damping. The time domain integrates their true characteristics; the linear
//! analyses (modes, Campbell, forced response) use the linearisation [`Coupling::linear_stiffness`] /
//! [`Coupling::linear_damping`] documented per kind.

use std::ops::Range;

use super::validate::Rule;
use super::End;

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
    /// A flexible coupling's catalogue data (`type = "flexible"`): its law is a spring of the selected
    /// dynamic stiffness and its loss factor psi / (2 pi); `None` for the other kinds.
    pub rating: Option<super::flexible::Rating>,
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
