//! The two-node, twelve-DOF Timoshenko beam: stiffness and consistent mass in local axes, the rotation to
//! global axes and rigid end offsets.
//!
//! Local DOFs per node, in this order: `[u, v, w, theta_x, theta_y, theta_z]`, local x along the beam.
//! Bending in the x-y plane (v, theta_z) uses I_z and Phi_y = 12 E I_z / (kappa_y G A L^2); bending in
//! x-z (w, theta_y) uses I_y and Phi_z, with theta_y = -dw/dx, so its translation-rotation terms change
//! sign. The matrices are Przemieniecki's (Theory of Matrix Structural Analysis, 1968, ch. 5 and 11), the
//! same coefficients as ROSS `ShaftElement6DoF`; `../shared/notes/cranktrain.md` section 2 lists them.

/// A 12 x 12 element matrix.
pub type Mat12 = [[f64; 12]; 12];

/// Section and material of a prismatic beam, SI units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BeamSection {
    /// Young's modulus E, Pa.
    pub youngs_modulus: f64,
    /// Shear modulus G, Pa.
    pub shear_modulus: f64,
    /// Density, kg/m^3.
    pub density: f64,
    /// Area A, m^2.
    pub area: f64,
    /// Second moment about local y, m^4 (bending in the x-z plane).
    pub iy: f64,
    /// Second moment about local z, m^4 (bending in the x-y plane).
    pub iz: f64,
    /// Saint-Venant torsion constant J, m^4 (the polar moment for a circle).
    pub torsion: f64,
    /// Shear coefficient for shear along local y (bending in x-y), dimensionless; `f64::INFINITY` for an
    /// Euler-Bernoulli beam.
    pub shear_y: f64,
    /// Shear coefficient for shear along local z (bending in x-z).
    pub shear_z: f64,
    /// Whether rotary inertia of bending is kept (Timoshenko: yes).
    pub rotary_inertia: bool,
}

impl BeamSection {
    /// A solid or hollow circle of outer diameter `d` and bore `di` (m), Cowper's shear coefficient.
    pub fn circle(e: f64, g: f64, density: f64, d: f64, di: f64) -> BeamSection {
        let pi = std::f64::consts::PI;
        let area = pi * (d * d - di * di) / 4.0;
        let i = pi * (d.powi(4) - di.powi(4)) / 64.0;
        let nu = poisson(e, g);
        let m = di / d;
        let m2 = (1.0 + m * m).powi(2);
        let kappa = 6.0 * (1.0 + nu) * m2 / ((7.0 + 6.0 * nu) * m2 + (20.0 + 12.0 * nu) * m * m);
        BeamSection {
            youngs_modulus: e,
            shear_modulus: g,
            density,
            area,
            iy: i,
            iz: i,
            torsion: 2.0 * i,
            shear_y: kappa,
            shear_z: kappa,
            rotary_inertia: true,
        }
    }

    /// A rectangle `depth_y` along local y by `width_z` along local z (m), Cowper's coefficient
    /// 10 (1 + nu) / (12 + 11 nu) and Roark's torsion constant a b^3 (16/3 - 3.36 (b/a)(1 - b^4 / (12 a^4)))
    /// with a, b the half sides, a >= b (Roark's Formulas for Stress and Strain, table 10.7, case 4).
    pub fn rectangle(e: f64, g: f64, density: f64, depth_y: f64, width_z: f64) -> BeamSection {
        let nu = poisson(e, g);
        let kappa = 10.0 * (1.0 + nu) / (12.0 + 11.0 * nu);
        let (a, b) = (0.5 * depth_y.max(width_z), 0.5 * depth_y.min(width_z));
        let torsion = a * b.powi(3) * (16.0 / 3.0 - 3.36 * (b / a) * (1.0 - b.powi(4) / (12.0 * a.powi(4))));
        BeamSection {
            youngs_modulus: e,
            shear_modulus: g,
            density,
            area: depth_y * width_z,
            iy: depth_y * width_z.powi(3) / 12.0,
            iz: width_z * depth_y.powi(3) / 12.0,
            torsion,
            shear_y: kappa,
            shear_z: kappa,
            rotary_inertia: true,
        }
    }

    /// The same section without shear deformation and rotary inertia (Euler-Bernoulli).
    pub fn euler_bernoulli(mut self) -> BeamSection {
        self.shear_y = f64::INFINITY;
        self.shear_z = f64::INFINITY;
        self.rotary_inertia = false;
        self
    }
}

/// Poisson's ratio from E and G, clamped to the physical range so a shear coefficient stays finite.
fn poisson(e: f64, g: f64) -> f64 {
    (e / (2.0 * g) - 1.0).clamp(-0.99, 0.5)
}

/// DOFs of the x-y bending block (v1, tz1, v2, tz2) and of the x-z block (w1, ty1, w2, ty2).
const XY: [usize; 4] = [1, 5, 7, 11];
const XZ: [usize; 4] = [2, 4, 8, 10];
/// theta_y = -dw/dx: the x-z block is the x-y block seen through S = diag(1, -1, 1, -1).
const FLIP: [f64; 4] = [1.0, -1.0, 1.0, -1.0];

fn two(m: &mut Mat12, dofs: [usize; 2], v: f64, off: f64) {
    m[dofs[0]][dofs[0]] += v;
    m[dofs[1]][dofs[1]] += v;
    m[dofs[0]][dofs[1]] += off;
    m[dofs[1]][dofs[0]] += off;
}

fn four(m: &mut Mat12, dofs: [usize; 4], block: [[f64; 4]; 4], flip: bool) {
    for i in 0..4 {
        for j in 0..4 {
            let s = if flip { FLIP[i] * FLIP[j] } else { 1.0 };
            m[dofs[i]][dofs[j]] += s * block[i][j];
        }
    }
}

/// Shear parameter Phi = 12 E I / (kappa G A L^2); 0 for an Euler-Bernoulli beam.
fn shear_parameter(s: &BeamSection, i: f64, kappa: f64, l: f64) -> f64 {
    if kappa.is_infinite() {
        0.0
    } else {
        12.0 * s.youngs_modulus * i / (kappa * s.shear_modulus * s.area * l * l)
    }
}

fn bending_stiffness(ei: f64, phi: f64, l: f64) -> [[f64; 4]; 4] {
    let c = ei / ((1.0 + phi) * l.powi(3));
    let (a, b, d) = (12.0 * c, 6.0 * l * c, (4.0 + phi) * l * l * c);
    let e = (2.0 - phi) * l * l * c;
    [[a, b, -a, b], [b, d, -b, e], [-a, -b, a, -b], [b, e, -b, d]]
}

/// Local stiffness matrix of a beam of length `l` (m), in N/m, N/rad, N m/rad.
pub fn local_stiffness(s: &BeamSection, l: f64) -> Mat12 {
    let mut k = [[0.0; 12]; 12];
    let ea = s.youngs_modulus * s.area / l;
    let gj = s.shear_modulus * s.torsion / l;
    two(&mut k, [0, 6], ea, -ea);
    two(&mut k, [3, 9], gj, -gj);
    let py = shear_parameter(s, s.iz, s.shear_y, l);
    let pz = shear_parameter(s, s.iy, s.shear_z, l);
    four(&mut k, XY, bending_stiffness(s.youngs_modulus * s.iz, py, l), false);
    four(&mut k, XZ, bending_stiffness(s.youngs_modulus * s.iy, pz, l), true);
    k
}

fn bending_mass(s: &BeamSection, i: f64, phi: f64, l: f64) -> [[f64; 4]; 4] {
    let p2 = phi * phi;
    let t = s.density * s.area * l / (1.0 + phi).powi(2);
    let a = t * (13.0 / 35.0 + 7.0 * phi / 10.0 + p2 / 3.0);
    let b = t * (11.0 / 210.0 + 11.0 * phi / 120.0 + p2 / 24.0) * l;
    let c = t * (9.0 / 70.0 + 3.0 * phi / 10.0 + p2 / 6.0);
    let d = -t * (13.0 / 420.0 + 3.0 * phi / 40.0 + p2 / 24.0) * l;
    let e = t * (1.0 / 105.0 + phi / 60.0 + p2 / 120.0) * l * l;
    let f = -t * (1.0 / 140.0 + phi / 60.0 + p2 / 120.0) * l * l;
    let mut m = [[a, b, c, d], [b, e, -d, f], [c, -d, a, -b], [d, f, -b, e]];
    if s.rotary_inertia {
        let r = s.density * i / ((1.0 + phi).powi(2) * l);
        let ra = r * 6.0 / 5.0;
        let rb = r * (1.0 / 10.0 - phi / 2.0) * l;
        let re = r * (2.0 / 15.0 + phi / 6.0 + p2 / 3.0) * l * l;
        let rf = r * (-1.0 / 30.0 - phi / 6.0 + p2 / 6.0) * l * l;
        let rot = [[ra, rb, -ra, rb], [rb, re, -rb, rf], [-ra, -rb, ra, -rb], [rb, rf, -rb, re]];
        for i in 0..4 {
            for j in 0..4 {
                m[i][j] += rot[i][j];
            }
        }
    }
    m
}

/// Local consistent mass matrix of a beam of length `l` (m), in kg and kg m^2.
pub fn local_mass(s: &BeamSection, l: f64) -> Mat12 {
    let mut m = [[0.0; 12]; 12];
    let ma = s.density * s.area * l / 6.0;
    let mt = s.density * (s.iy + s.iz) * l / 6.0;
    two(&mut m, [0, 6], 2.0 * ma, ma);
    two(&mut m, [3, 9], 2.0 * mt, mt);
    let py = shear_parameter(s, s.iz, s.shear_y, l);
    let pz = shear_parameter(s, s.iy, s.shear_z, l);
    four(&mut m, XY, bending_mass(s, s.iz, py, l), false);
    four(&mut m, XZ, bending_mass(s, s.iy, pz, l), true);
    m
}

/// Rows: the local x, y, z unit vectors in global axes, for a beam along `axis` (any length) whose local
/// x-y plane contains `reference` (not parallel to the axis).
pub fn rotation(axis: [f64; 3], reference: [f64; 3]) -> [[f64; 3]; 3] {
    let ex = unit(axis);
    let ez = unit(cross(ex, reference));
    let ey = cross(ez, ex);
    [ex, ey, ez]
}

/// u_global -> u_local for the 12 DOFs: `rotation` on each of the four 3-vectors, then the rigid end
/// offsets: the beam's end i sits at `offsets[i]` (global, m) from the node it is attached to, so its
/// displacement is u_node + theta_node x offset (a rigid link; the rotation is the node's).
fn transform(r: &[[f64; 3]; 3], offsets: [[f64; 3]; 2]) -> Mat12 {
    let mut t = [[0.0; 12]; 12];
    for b in 0..4 {
        for i in 0..3 {
            for j in 0..3 {
                t[3 * b + i][3 * b + j] = r[i][j];
            }
        }
    }
    for (end, o) in offsets.iter().enumerate() {
        // u_end = u + theta x o = u - [o]x theta, so the translation rows pick -R [o]x from the rotations.
        let skew = [[0.0, -o[2], o[1]], [o[2], 0.0, -o[0]], [-o[1], o[0], 0.0]];
        for i in 0..3 {
            for j in 0..3 {
                let v: f64 = (0..3).map(|k| r[i][k] * skew[k][j]).sum();
                t[6 * end + i][6 * end + 3 + j] = -v;
            }
        }
    }
    t
}

/// T^T A T.
fn congruence(a: &Mat12, t: &Mat12) -> Mat12 {
    let mut at = [[0.0; 12]; 12];
    for i in 0..12 {
        for j in 0..12 {
            at[i][j] = (0..12).map(|k| a[i][k] * t[k][j]).sum();
        }
    }
    let mut out = [[0.0; 12]; 12];
    for i in 0..12 {
        for j in 0..12 {
            out[i][j] = (0..12).map(|k| t[k][i] * at[k][j]).sum();
        }
    }
    out
}

/// Stiffness and mass of a beam between two nodes, in global axes and the nodes' DOFs: the beam runs from
/// `p1 + offsets[0]` to `p2 + offsets[1]` (m), its x-y plane containing `reference`.
pub fn global_matrices(
    s: &BeamSection,
    p1: [f64; 3],
    p2: [f64; 3],
    offsets: [[f64; 3]; 2],
    reference: [f64; 3],
) -> (Mat12, Mat12) {
    let a = add(p1, offsets[0]);
    let b = add(p2, offsets[1]);
    let axis = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let l = norm(axis);
    let t = transform(&rotation(axis, reference), offsets);
    (congruence(&local_stiffness(s, l), &t), congruence(&local_mass(s, l), &t))
}

pub(crate) fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

pub(crate) fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

pub(crate) fn norm(a: [f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

pub(crate) fn unit(a: [f64; 3]) -> [f64; 3] {
    let n = norm(a);
    [a[0] / n, a[1] / n, a[2] / n]
}
