//! The torsional chain a crankshaft implies: the stiffness of each stretch by a unit-torque static solve
//! of the frame, the inertia of each point by lumping the frame's consistent mass, and the classical
//! throw-stiffness formulas beside them.

use faer::Mat;

use super::{Crankshaft, Throw};
use crate::frame::{static_solve, DofSpring, Frame};

/// The equivalent chain: points front, journal 1, pin 1, ..., journal n + 1, rear and the segments
/// between them.
#[derive(Clone, Debug, PartialEq)]
pub struct EquivalentChain {
    /// Polar inertia lumped at each point, kg m^2 (front and rear: the crank's own share only is at the
    /// end journals, so these are 0).
    pub inertias: Vec<f64>,
    /// Torsional stiffness of each segment (point s to s + 1), N m/rad.
    pub stiffness: Vec<f64>,
    /// Per throw: its stiffness journal centre to journal centre by the three methods.
    pub throws: Vec<ThrowStiffness>,
}

/// One throw's torsional stiffness, journal centre to journal centre, N m/rad.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThrowStiffness {
    /// From the frame (unit-torque static solve, bearings as built).
    pub frame: f64,
    /// Carter's formula.
    pub carter: f64,
    /// Ker Wilson's formula.
    pub ker_wilson: f64,
}

/// Why the chain could not be formed.
#[derive(Clone, Debug, PartialEq)]
pub enum ChainError {
    /// The frame is a mechanism (a DOF nothing holds): bearing stiffness zero, say.
    Singular,
    /// A stretch came out with a twist that does not grow along the torque path (a rigid zone larger than
    /// the web, say): the segment index.
    NotPositive(usize),
}

/// Journal and pin polar moments (outer^4 - bore^4) of a throw.
fn fourth_powers(c: &Crankshaft, t: &Throw) -> (f64, f64) {
    (c.journal_diameter.powi(4) - c.journal_bore.powi(4), t.pin_diameter.powi(4) - t.pin_bore.powi(4))
}

/// Stiffness of a plain journal shaft of equivalent length `le` (m), N m/rad.
fn journal_stiffness(c: &Crankshaft, le: f64) -> f64 {
    let (dj4, _) = fourth_powers(c, &c.throws[0]);
    c.material.shear_modulus * std::f64::consts::PI * dj4 / (32.0 * le)
}

/// Carter's (1928) equivalent length of a throw, m: (l_j + 0.8 h) + 0.75 l_p (D_j^4 - d_j^4) /
/// (D_p^4 - d_p^4) + 1.5 R (D_j^4 - d_j^4) / (h w^3). The form reproduced in Ker Wilson's and Nestorides'
/// handbooks, recalled (\[R\] in `../shared/notes/cranktrain.md` section 1.3), not checked against the
/// primary source.
pub fn carter_length(c: &Crankshaft, t: &Throw) -> f64 {
    let (dj4, dp4) = fourth_powers(c, t);
    let h = t.web_thickness;
    (c.journal_length + 0.8 * h) + 0.75 * t.pin_length * dj4 / dp4 + 1.5 * t.radius * dj4 / (h * t.web_width.powi(3))
}

/// Ker Wilson's equivalent length of a throw, m: (l_j + 0.4 D_j) + (l_p + 0.4 D_p) (D_j^4 - d_j^4) /
/// (D_p^4 - d_p^4) + (R - 0.2 (D_j + D_p)) (D_j^4 - d_j^4) / (h w^3). Recalled, lower confidence in the
/// coefficients (\[R\] in the notes).
pub fn ker_wilson_length(c: &Crankshaft, t: &Throw) -> f64 {
    let (dj4, dp4) = fourth_powers(c, t);
    let web = (t.radius - 0.2 * (c.journal_diameter + t.pin_diameter)).max(0.0);
    (c.journal_length + 0.4 * c.journal_diameter)
        + (t.pin_length + 0.4 * t.pin_diameter) * dj4 / dp4
        + web * dj4 / (t.web_thickness * t.web_width.powi(3))
}

impl Crankshaft {
    /// The equivalent torsional chain.
    ///
    /// Stiffness: a torque of 1 N m at the rear against -1 N m at the front of the frame (bearings and
    /// thrust as built, the front's twist held by a spring that carries nothing because the load is in
    /// equilibrium); the angle of each point (theta_x at journals and ends, tangential displacement over
    /// the radius at pins) rises along the crank, and each segment's compliance is the difference.
    /// Inertia: the row sums of the frame's consistent mass matrix times a rigid rotation, per point
    /// (exact in total: they add up to r^T M r).
    ///
    /// # Errors
    /// [`ChainError`] when the frame is singular or a segment's twist is not positive.
    pub fn equivalent_chain(&self) -> Result<EquivalentChain, ChainError> {
        let cf = self.frame();
        let mut frame = cf.frame.clone();
        let n = frame.dofs();
        let k0 = frame.stiffness_matrix();
        let hold = (0..n).map(|i| k0[(i, i)]).fold(0.0, f64::max);
        frame.springs.push(DofSpring { dofs: [Some(Frame::dof(cf.front, 3)), None], stiffness: hold, damping: 0.0 });
        let k = frame.stiffness_matrix();
        let mut f = Mat::<f64>::zeros(n, 1);
        f[(Frame::dof(cf.rear, 3), 0)] = 1.0;
        f[(Frame::dof(cf.front, 3), 0)] = -1.0;
        let x = static_solve(&k, &f).ok_or(ChainError::Singular)?;
        let x: Vec<f64> = (0..n).map(|i| x[(i, 0)]).collect();
        let mut points = vec![cf.front];
        for (j, &jn) in cf.journals.iter().enumerate() {
            points.push(jn);
            if let Some(&p) = cf.pins.get(j) {
                points.push(p);
            }
        }
        points.push(cf.rear);
        let angles: Vec<f64> = points.iter().map(|&p| cf.angle(&x, p)).collect();
        let mut stiffness = Vec::with_capacity(points.len() - 1);
        for s in 0..points.len() - 1 {
            let c = angles[s + 1] - angles[s];
            if !(c > 0.0 && c.is_finite()) {
                return Err(ChainError::NotPositive(s));
            }
            stiffness.push(1.0 / c);
        }
        let m = cf.frame.mass_matrix();
        let r = cf.rigid_rotation();
        let mut inertias = vec![0.0; points.len()];
        for i in 0..n {
            let mr: f64 = (0..n).map(|j| m[(i, j)] * r[j]).sum();
            inertias[cf.lump[i / 6]] += r[i] * mr;
        }
        let throws = self
            .throws
            .iter()
            .enumerate()
            .map(|(k, t)| ThrowStiffness {
                frame: 1.0 / (angles[2 * k + 3] - angles[2 * k + 1]),
                carter: journal_stiffness(self, carter_length(self, t)),
                ker_wilson: journal_stiffness(self, ker_wilson_length(self, t)),
            })
            .collect();
        Ok(EquivalentChain { inertias, stiffness, throws })
    }
}
