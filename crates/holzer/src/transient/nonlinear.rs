//! Nonlinear elements of a time-domain run: the `[[coupling]]`s (backlash, progressive, clutch,
//! speed-dependent damping) and dynamometer speed controllers.
//!
//! # Energy-consistent stepping of couplings
//!
//! The trapezoidal rule averages the torques of the two ends of a step. For a nonlinear spring that
//! average is not the work it does over the step divided by the twist increment, so impacts (backlash)
//! could create energy. Here the element enters the step with its exact **mean torque over the twist
//! increment**, A = (V(theta1) - V(theta0)) / (theta1 - theta0) (a discrete gradient, computed segment by
//! segment of the piecewise-linear characteristic, without cancellation), plus its damping torque at the
//! mean twist rate (theta1 - theta0) / h. Because the scheme averages the start and end torques, the end
//! torque it uses is G = 2 A - T0 with T0 the true start torque; after the step the accelerations are
//! corrected to the true end torque, so the next step starts consistent. The work the element takes from
//! the rest of the system over a step is then exactly V(theta1) - V(theta0) plus a damping work
//! c (dtheta)^2 / h >= 0: the discrete energy (kinetic + elastic, linear parts included, for which the
//! trapezoidal rule is already exact) never grows. A clutch takes the stick-slip path (elastic up to the
//! capacity, then slipping at it, like a rigid-plastic return map) along the increment: stored energy plus
//! friction work, so it dissipates but never creates energy, and it slips exactly when the torque it would
//! carry exceeds the capacity, with no stick/slip events to detect (and none to chatter).
//!
//! The Newton iteration of a step uses the exact derivative of G with respect to the end twist,
//! 2 (T1 - A) / (theta1 - theta0) (the tangent stiffness within a linear segment), plus 2 c / h.
//!
//! # Speed controllers
//!
//! A PI controller acts on its node with T = kp e + ki int(e) dt, e = omega_set(t) - omega, limited to
//! +-torque_limit; while the limit holds the integral is frozen (conditional integration, so no wind-up).
//! The integral follows the trapezoidal rule over each step; the torque is that of the end of the step.

use crate::model::{Characteristic, CouplingDamping};
use crate::tree::GROUND;

use super::SpeedLaw;

/// A coupling's torque law in its own frame.
#[derive(Clone, Debug)]
pub(crate) enum LinkLaw {
    Elastic(Characteristic),
    Clutch {
        stiffness: f64,
        capacity: f64,
        engagement: Option<(f64, f64)>,
    },
    /// A centrifugal pendulum absorber's restoring spring, k = kappa omega^2 with omega the link's running
    /// speed (N m s^2/rad, own frame). Within a step k is that of the mid-step speed (a linear spring over
    /// the step, so its mean torque is exact); the Newton tangent leaves out dk/domega (small: the
    /// absorber's torque over the hub's inertia).
    Centrifugal {
        kappa: f64,
    },
}

/// The springs of the system that run as [`Link`]s: couplings and pendulum absorbers, in this order of
/// `system.springs` (recorded torques are numbered so).
pub(crate) fn is_link(s: &crate::system::Spring) -> bool {
    s.coupling.is_some() || matches!(s.law, Some(crate::system::SpringLaw::Centrifugal { .. }))
}

/// One coupling between two DOFs (or a DOF and [`GROUND`]).
#[derive(Clone, Debug)]
pub(crate) struct Link {
    pub a: usize,
    pub b: usize,
    /// Speed ratio of the coupling's frame to the reference.
    pub r: f64,
    pub law: LinkLaw,
    pub damping: CouplingDamping,
    /// Backlash: damping only in contact (|theta| > gap/2), never pulling.
    pub contact_gap: Option<f64>,
    /// eta / w_ref, s: hysteresis as a viscous c = this x the tangent stiffness.
    pub hysteresis: f64,
    /// Slip of a clutch (own frame, rad) at the accepted state, and at the trial end of the step.
    pub slip: f64,
    slip_trial: f64,
    /// True torque (N m, own frame) at the accepted state.
    pub torque0: f64,
    /// The end torque the current trial step uses (N m) and its derivative by the end twist (N m/rad).
    pub g: f64,
    pub tangent: f64,
    /// The piece of the law the trial lies in when G is affine in the end twist there (both ends of the
    /// increment in one linear segment, constant damping; a sticking clutch), and that of the trial before.
    region: Option<u32>,
    prev_region: Option<u32>,
}

impl Link {
    pub fn new(a: usize, b: usize, r: f64, law: LinkLaw, damping: CouplingDamping, contact_gap: Option<f64>) -> Link {
        Link {
            a,
            b,
            r,
            law,
            damping,
            contact_gap,
            hysteresis: 0.0,
            slip: 0.0,
            slip_trial: 0.0,
            torque0: 0.0,
            g: 0.0,
            tangent: 0.0,
            region: None,
            prev_region: None,
        }
    }

    /// Twist in the own frame at DOF angles `base + u` (ground at 0), rad.
    pub fn twist(&self, base: f64, u: &[f64]) -> f64 {
        let ang = |d: usize| if d == GROUND { -base } else { u[d] };
        self.r * (ang(self.a) - ang(self.b))
    }

    /// Twist rate in the own frame, rad/s.
    pub fn rate(&self, v: &[f64]) -> f64 {
        let spd = |d: usize| if d == GROUND { 0.0 } else { v[d] };
        self.r * (spd(self.a) - spd(self.b))
    }

    /// Running speed |omega| of the coupling (its first end that is not the ground), rad/s.
    pub fn running_speed(&self, v: &[f64]) -> f64 {
        let d = if self.a != GROUND { self.a } else { self.b };
        (self.r * v[d]).abs()
    }

    fn capacity(&self, t: f64) -> f64 {
        match self.law {
            LinkLaw::Clutch { capacity, engagement: Some((start, duration)), .. } => {
                if t <= start {
                    0.0
                } else if t >= start + duration {
                    capacity
                } else {
                    capacity * (t - start) / duration
                }
            }
            LinkLaw::Clutch { capacity, .. } => capacity,
            LinkLaw::Elastic(_) | LinkLaw::Centrifugal { .. } => f64::INFINITY,
        }
    }

    /// Elastic torque and tangent stiffness at twist `x` with slip `slip` and running speed `omega`.
    fn elastic(&self, x: f64, slip: f64, omega: f64) -> (f64, f64) {
        match &self.law {
            LinkLaw::Elastic(c) => (c.torque(x), c.slope(x)),
            LinkLaw::Clutch { stiffness, .. } => (stiffness * (x - slip), *stiffness),
            LinkLaw::Centrifugal { kappa } => (kappa * omega * omega * x, kappa * omega * omega),
        }
    }

    /// Viscous coefficient (N m s/rad) at running speed `omega` and tangent stiffness `kt`, and whether
    /// the damping acts at twist `x`.
    fn viscous(&self, x: f64, omega: f64, kt: f64) -> Option<f64> {
        match self.contact_gap {
            Some(g) if x.abs() <= 0.5 * g => None,
            _ => Some(self.damping.at(omega) + self.hysteresis * kt),
        }
    }

    /// Damping torque `c rate`, limited for backlash so that the total keeps the sign of the elastic
    /// torque `el` (contact faces push, never pull).
    fn damping_torque(&self, c: f64, rate: f64, el: f64) -> (f64, bool) {
        let d = c * rate;
        if self.contact_gap.is_none() {
            return (d, false);
        }
        if el > 0.0 && d < -el {
            (-el, true)
        } else if el < 0.0 && d > -el {
            (-el, true)
        } else {
            (d, false)
        }
    }

    /// The true torque (N m, own frame) at twist `x`, twist rate `rate`, running speed `omega`, with the
    /// accepted slip.
    pub fn torque(&self, x: f64, rate: f64, omega: f64) -> f64 {
        self.torque_with_slip(x, rate, omega, self.slip)
    }

    fn torque_with_slip(&self, x: f64, rate: f64, omega: f64, slip: f64) -> f64 {
        let (el, kt) = self.elastic(x, slip, omega);
        match self.viscous(x, omega, kt) {
            Some(c) => el + self.damping_torque(c, rate, el).0,
            None => el,
        }
    }

    /// Sets [`Link::g`] and [`Link::tangent`] for a trial step of length `h` ending at `t1`, from twist
    /// `x0` (accepted) to `x1` with mid-step running speed `omega`; the clutch's trial slip too.
    pub fn trial(&mut self, t1: f64, h: f64, x0: f64, x1: f64, omega: f64) {
        let dx = x1 - x0;
        self.prev_region = self.region;
        let constant_damping = matches!(self.damping, CouplingDamping::Constant(_));
        let mut region = None;
        let (mean, tangent) = match &self.law {
            LinkLaw::Elastic(c) => {
                let mean = c.mean_torque(x0, x1);
                let end = c.torque(x1);
                // Within one linear segment the exact tangent is its slope: no rounding from the quotient.
                let same = c.segment(x0) == c.segment(x1);
                let tangent = if same { c.slope(x1) } else { 2.0 * (end - mean) / dx };
                if same && constant_damping {
                    region = Some(4 * c.segment(x1) as u32);
                }
                (mean, tangent)
            }
            LinkLaw::Centrifugal { kappa } => {
                let k = kappa * omega * omega;
                (0.5 * k * (x0 + x1), k)
            }
            LinkLaw::Clutch { stiffness: k, .. } => {
                // Along the step (s from 0 to 1) the twist and the capacity move linearly: elastic until the
                // trial torque meets the capacity, then slipping at it.
                let k = *k;
                let (cap0, cap1) = (self.capacity(t1 - h), self.capacity(t1));
                // Start on the capacity if it has fallen below the torque carried (opening clutch).
                let t_start = (k * (x0 - self.slip)).clamp(-cap0, cap0);
                let s0 = x0 - t_start / k;
                let trial = k * (x1 - s0);
                if trial.abs() <= cap1 {
                    // |trial(s)| - cap(s) is convex and <= 0 at both ends: sticks throughout.
                    self.slip_trial = s0;
                    if constant_damping && cap0 == cap1 && s0 == self.slip {
                        region = Some(0);
                    }
                    (0.5 * (t_start + trial), k)
                } else {
                    let sign = 1.0_f64.copysign(trial);
                    let s_star = ((cap0 - sign * t_start) / (sign * k * dx - (cap1 - cap0))).clamp(0.0, 1.0);
                    let cap_star = cap0 + (cap1 - cap0) * s_star;
                    let mean =
                        0.5 * (t_start + sign * cap_star) * s_star + sign * 0.5 * (cap_star + cap1) * (1.0 - s_star);
                    self.slip_trial = x1 - sign * cap1 / k;
                    (mean, 2.0 * (sign * cap1 - mean) / dx)
                }
            }
        };
        let xm = 0.5 * (x0 + x1);
        let kt = match &self.law {
            LinkLaw::Elastic(c) => c.slope(xm),
            LinkLaw::Clutch { .. } => 0.0,
            LinkLaw::Centrifugal { kappa } => kappa * omega * omega,
        };
        let (damp, dt, clamped) = match self.viscous(xm, omega, kt) {
            Some(c) => {
                let (d, clamped) = self.damping_torque(c, dx / h, mean);
                region = region.map(|r| r + if clamped { 2 } else { 1 });
                (d, 2.0 * c / h, clamped)
            }
            None => (0.0, 0.0, false),
        };
        self.region = region;
        self.g = 2.0 * (mean + damp) - self.torque0;
        // Clamped (separating faces): mean + damp = 0 whatever the end twist, so G does not depend on it.
        self.tangent = if clamped { 0.0 } else { (tangent + dt).max(0.0) };
    }

    /// Accepts the trial step: the slip moves on; `torque0` is set by the caller at the new state.
    pub fn commit(&mut self) {
        if matches!(self.law, LinkLaw::Clutch { .. }) {
            self.slip = self.slip_trial;
        }
    }
}

/// A dynamometer speed controller: PI on the node's speed with a torque limit.
#[derive(Clone, Debug)]
pub(crate) struct Controller {
    pub dof: usize,
    /// Speed ratio of the node.
    pub n: f64,
    pub law: SpeedLaw,
    pub kp: f64,
    pub ki: f64,
    pub limit: f64,
    /// Integral of the speed error at the accepted state, rad; its trial value.
    integral: f64,
    integral_trial: f64,
    /// Torque (N m, own frame) at the accepted state; of the trial end; d(generalised force)/d(increment).
    pub torque0: f64,
    pub torque: f64,
    pub tangent: f64,
    /// Branch of the trial (free, integral held, limited) and of the trial before.
    region: u32,
    prev_region: u32,
}

impl Controller {
    pub fn new(dof: usize, n: f64, law: SpeedLaw, kp: f64, ki: f64, limit: f64) -> Controller {
        Controller {
            dof,
            n,
            law,
            kp,
            ki,
            limit,
            integral: 0.0,
            integral_trial: 0.0,
            torque0: 0.0,
            torque: 0.0,
            tangent: 0.0,
            region: 0,
            prev_region: u32::MAX,
        }
    }

    /// Torque (N m) at time `t` and node speed `omega` with the accepted integral.
    pub fn torque_at(&self, t: f64, omega: f64) -> f64 {
        let e = self.law.speed_at(t).0 - omega;
        (self.kp * e + self.ki * self.integral).clamp(-self.limit, self.limit)
    }

    /// Trial end of a step from `t0` to `t1` = `t0 + h`: DOF speed `v0` at the start, `v1` at the end.
    pub fn trial(&mut self, t0: f64, h: f64, v0: f64, v1: f64) {
        let t1 = t0 + h;
        let e0 = self.law.speed_at(t0).0 - self.n * v0;
        let e1 = self.law.speed_at(t1).0 - self.n * v1;
        let integral = self.integral + 0.5 * h * (e0 + e1);
        let free = self.kp * e1 + self.ki * integral;
        // d(generalised force n T)/d(increment) through v1 = 2 du / h - v0: -n^2 dT/domega 2 / h.
        let per = self.n * self.n * 2.0 / h;
        self.prev_region = self.region;
        if free.abs() <= self.limit {
            self.region = 0;
            self.integral_trial = integral;
            self.torque = free;
            self.tangent = per * (self.kp + 0.5 * h * self.ki);
        } else {
            self.integral_trial = self.integral;
            let held = self.kp * e1 + self.ki * self.integral;
            self.torque = held.clamp(-self.limit, self.limit);
            self.tangent = if held.abs() <= self.limit { per * self.kp } else { 0.0 };
            self.region = if held.abs() <= self.limit { 1 } else { 2 };
        }
    }

    /// Sets the integral of the speed error (rad) at the start.
    pub fn set_integral(&mut self, integral: f64) {
        self.integral = integral;
        self.integral_trial = integral;
    }

    pub fn commit(&mut self) {
        self.integral = self.integral_trial;
        self.torque0 = self.torque;
    }
}

/// All nonlinear elements of a run.
#[derive(Clone, Debug, Default)]
pub(crate) struct Nonlinear {
    pub links: Vec<Link>,
    pub controllers: Vec<Controller>,
}

impl Nonlinear {
    pub fn is_empty(&self) -> bool {
        self.links.is_empty() && self.controllers.is_empty()
    }

    /// Sets the true torques of the accepted state (`torque0` of every element).
    pub fn set_state(&mut self, t: f64, base: f64, u: &[f64], v: &[f64]) {
        for l in &mut self.links {
            l.torque0 = l.torque(l.twist(base, u), l.rate(v), l.running_speed(v));
        }
        for c in &mut self.controllers {
            c.torque0 = c.torque_at(t, c.n * v[c.dof]);
            c.torque = c.torque0;
        }
    }

    /// Adds the true element torques of the accepted state to a residual J a + C v + K phi - f:
    /// a coupling's torque T (own frame) as +r T on its first DOF and -r T on its second, a controller's
    /// as -n T on its DOF (it is external).
    pub fn add_accepted(&self, out: &mut [f64]) {
        for l in &self.links {
            add_pair(out, l.a, l.b, l.r * l.torque0);
        }
        for c in &self.controllers {
            out[c.dof] -= c.n * c.torque0;
        }
    }

    /// Evaluates a trial end state: from `(u, v)` at `t1 - h` (accepted) to `(u1, v1)` at `t1`.
    pub fn trial(&mut self, t1: f64, h: f64, base: f64, u: &[f64], v: &[f64], u1: &[f64], v1: &[f64]) {
        for l in &mut self.links {
            let (x0, x1) = (l.twist(base, u), l.twist(base, u1));
            let omega = 0.5 * (l.running_speed(v) + l.running_speed(v1));
            l.trial(t1, h, x0, x1, omega);
        }
        for c in &mut self.controllers {
            c.trial(t1 - h, h, v[c.dof], v1[c.dof]);
        }
    }

    /// True when every element's last two trials lie in the same piece of its law where its end torque is
    /// affine in the state: a Newton step taken at the first of them is then exact at the second.
    pub fn same_linear_regions(&self) -> bool {
        self.links.iter().all(|l| l.region.is_some() && l.region == l.prev_region)
            && self.controllers.iter().all(|c| c.region == c.prev_region)
    }

    /// Adds the trial's Newton right-hand side: - (end torques) + tangent x current increment `du`.
    pub fn add_newton_rhs(&self, du: &[f64], b: &mut [f64]) {
        let get = |d: usize| if d == GROUND { 0.0 } else { du[d] };
        for l in &self.links {
            let w = l.r * l.r * l.tangent;
            let m = -l.r * l.g + w * (get(l.a) - get(l.b));
            add_pair(b, l.a, l.b, m);
        }
        for c in &self.controllers {
            b[c.dof] += c.n * c.torque + c.tangent * du[c.dof];
        }
    }

    /// The tangents of the trial as extra elements (a, b, w) of the effective stiffness, reduced frame.
    pub fn tangents(&self, out: &mut Vec<(usize, usize, f64)>) {
        out.clear();
        for l in &self.links {
            out.push((l.a, l.b, l.r * l.r * l.tangent));
        }
        for c in &self.controllers {
            out.push((c.dof, GROUND, c.tangent));
        }
    }

    /// Accelerations of the trial (from the scheme, with the end torques G) corrected to the true end
    /// torques, for DOFs with inertia (`inertia[d] > 0`).
    pub fn correct_accelerations(&self, base: f64, u1: &[f64], v1: &[f64], inertia: &[f64], a1: &mut [f64]) {
        for l in &self.links {
            let slip = if matches!(l.law, LinkLaw::Clutch { .. }) { l.slip_trial } else { l.slip };
            let true_end = l.torque_with_slip(l.twist(base, u1), l.rate(v1), l.running_speed(v1), slip);
            // J a1 had -r G at a and +r G at b; the truth is -r T.
            let m = l.r * (l.g - true_end);
            for (d, s) in [(l.a, 1.0), (l.b, -1.0)] {
                if d != GROUND && inertia[d] > 0.0 {
                    a1[d] += s * m / inertia[d];
                }
            }
        }
    }

    /// Accepts the trial.
    pub fn commit(&mut self) {
        self.links.iter_mut().for_each(Link::commit);
        self.controllers.iter_mut().for_each(Controller::commit);
    }
}

fn add_pair(out: &mut [f64], a: usize, b: usize, m: f64) {
    if a != GROUND {
        out[a] += m;
    }
    if b != GROUND {
        out[b] -= m;
    }
}
