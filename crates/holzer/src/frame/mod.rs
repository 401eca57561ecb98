//! Spatial frames of beams: nodes with six DOFs each, Timoshenko beams between them, point masses and
//! springs, assembled into dense stiffness and mass matrices; static solves and the undamped eigenproblem.
//!
//! Numerics of elastic structures without a model: the crankshaft (`model::crankshaft`) builds one of
//! these from its geometry. Global DOFs: node `i` owns `6 i .. 6 i + 6` = `[u_x, u_y, u_z, theta_x,
//! theta_y, theta_z]`; `extra` scalar DOFs (torsional nodes of the rest of a driveline) follow them.
//!
//! Cost: assembly O(elements); the dense solves O(N^3) for N = 6 nodes + extra (a few hundred for a
//! crankshaft, so a few milliseconds).

pub mod beam;
pub mod reduce;

use faer::linalg::solvers::Solve;
use faer::{Mat, Side};

pub use beam::BeamSection;

/// One beam between two frame nodes.
#[derive(Clone, Debug, PartialEq)]
pub struct Beam {
    /// Its two nodes.
    pub nodes: [usize; 2],
    /// Section and material.
    pub section: BeamSection,
    /// Rigid end offsets: the beam's elastic part starts at node position + `offsets[i]` (m, global).
    pub offsets: [[f64; 3]; 2],
    /// A direction (global) in the beam's local x-y plane; not parallel to the beam.
    pub reference: [f64; 3],
}

/// A spring (and dashpot) between two global DOFs, or one DOF and the ground (`None`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DofSpring {
    /// The two DOFs.
    pub dofs: [Option<usize>; 2],
    /// Stiffness, N/m or N m/rad.
    pub stiffness: f64,
    /// Damping, N s/m or N m s/rad.
    pub damping: f64,
}

/// A frame: nodes, beams, lumped masses and springs.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Frame {
    /// Node positions, m.
    pub positions: Vec<[f64; 3]>,
    /// Scalar DOFs after the node DOFs.
    pub extra: usize,
    /// Beams.
    pub beams: Vec<Beam>,
    /// Lumped mass matrices: a 6 x 6 block at a node (kg, kg m, kg m^2).
    pub node_masses: Vec<(usize, [[f64; 6]; 6])>,
    /// Lumped diagonal masses on single DOFs (kg or kg m^2).
    pub dof_masses: Vec<(usize, f64)>,
    /// Springs between DOFs.
    pub springs: Vec<DofSpring>,
}

impl Frame {
    /// Number of DOFs.
    pub fn dofs(&self) -> usize {
        6 * self.positions.len() + self.extra
    }

    /// Adds a node at `p` (m) and returns its index.
    pub fn node(&mut self, p: [f64; 3]) -> usize {
        self.positions.push(p);
        self.positions.len() - 1
    }

    /// Global DOF `k` (0..6) of node `n`.
    pub fn dof(n: usize, k: usize) -> usize {
        6 * n + k
    }

    /// Index of the first extra DOF.
    pub fn first_extra(&self) -> usize {
        6 * self.positions.len()
    }

    /// A point mass `m` (kg) with mass moments `inertia` (kg m^2 about the global x, y, z axes through
    /// the mass) at `offset` (m) from node `n`, rigidly attached.
    pub fn point_mass(&mut self, n: usize, m: f64, inertia: [f64; 3], offset: [f64; 3]) {
        // Kinetic energy of u + theta x r: the block [[m I, -m [r]x], [m [r]x, diag(I) - m [r]x^2]].
        let r = offset;
        let skew = [[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]];
        let mut b = [[0.0; 6]; 6];
        for i in 0..3 {
            b[i][i] = m;
            b[3 + i][3 + i] = inertia[i];
            for j in 0..3 {
                b[i][3 + j] = -m * skew[i][j];
                b[3 + j][i] = -m * skew[i][j];
                let sq: f64 = (0..3).map(|k| skew[i][k] * skew[k][j]).sum();
                b[3 + i][3 + j] -= m * sq;
            }
        }
        self.node_masses.push((n, b));
    }

    /// Dense stiffness matrix (N x N).
    pub fn stiffness_matrix(&self) -> Mat<f64> {
        self.assemble(true)
    }

    /// Dense mass matrix (N x N).
    pub fn mass_matrix(&self) -> Mat<f64> {
        self.assemble(false)
    }

    /// Dense damping matrix of the springs' dashpots (N x N).
    pub fn damping_matrix(&self) -> Mat<f64> {
        let mut c = Mat::zeros(self.dofs(), self.dofs());
        for s in &self.springs {
            add_spring(&mut c, s.dofs, s.damping);
        }
        c
    }

    fn assemble(&self, stiffness: bool) -> Mat<f64> {
        let n = self.dofs();
        let mut out = Mat::<f64>::zeros(n, n);
        for b in &self.beams {
            let (p1, p2) = (self.positions[b.nodes[0]], self.positions[b.nodes[1]]);
            let (k, m) = beam::global_matrices(&b.section, p1, p2, b.offsets, b.reference);
            let e = if stiffness { k } else { m };
            let idx = |i: usize| 6 * b.nodes[i / 6] + i % 6;
            for (i, row) in e.iter().enumerate() {
                for (j, v) in row.iter().enumerate() {
                    out[(idx(i), idx(j))] += v;
                }
            }
        }
        if stiffness {
            for s in &self.springs {
                add_spring(&mut out, s.dofs, s.stiffness);
            }
        } else {
            for (node, blk) in &self.node_masses {
                for (i, row) in blk.iter().enumerate() {
                    for (j, v) in row.iter().enumerate() {
                        out[(6 * node + i, 6 * node + j)] += v;
                    }
                }
            }
            for &(d, m) in &self.dof_masses {
                out[(d, d)] += m;
            }
        }
        out
    }
}

fn add_spring(m: &mut Mat<f64>, dofs: [Option<usize>; 2], v: f64) {
    match dofs {
        [Some(a), Some(b)] => {
            m[(a, a)] += v;
            m[(b, b)] += v;
            m[(a, b)] -= v;
            m[(b, a)] -= v;
        }
        [Some(a), None] | [None, Some(a)] => m[(a, a)] += v,
        [None, None] => {}
    }
}

/// Solves K x = f for a symmetric positive definite K; `None` when K is singular (a mechanism: a DOF no
/// spring or support holds).
pub fn static_solve(k: &Mat<f64>, f: &Mat<f64>) -> Option<Mat<f64>> {
    let llt = k.llt(Side::Lower).ok()?;
    let x = llt.solve(f);
    let finite = (0..x.ncols()).all(|j| (0..x.nrows()).all(|i| x[(i, j)].is_finite()));
    finite.then_some(x)
}

/// The shift s = 1e-8 tr K / tr M of [`eigen`], 1/s^2; `None` when the traces are not usable.
pub fn eigen_shift(k: &Mat<f64>, m: &Mat<f64>) -> Option<f64> {
    let trace = |a: &Mat<f64>| (0..a.nrows()).map(|i| a[(i, i)]).sum::<f64>();
    let (tk, tm) = (trace(k), trace(m));
    (tk.is_finite() && tm > 0.0).then(|| (1e-8 * tk / tm).max(f64::MIN_POSITIVE))
}

/// Undamped modes of K x = omega^2 M x, ascending: (omega^2 in 1/s^2, shapes M-normalised in the
/// columns). K symmetric positive semi-definite, M positive definite; `None` otherwise.
///
/// Solved as the inverse problem L^-1 M L^-T y = y / (omega^2 + s) with K + s M = L L^T and a small shift
/// s = 1e-8 tr K / tr M: the lowest modes, the ones that matter, then carry an absolute error near
/// eps s in omega^2 (rigid-body modes come out at zero to rounding), where the direct form M = L L^T
/// would give them an error of eps times the largest eigenvalue (stiff supports and rotary DOFs make
/// that 1e16 and more).
pub fn eigen(k: &Mat<f64>, m: &Mat<f64>) -> Option<(Vec<f64>, Mat<f64>)> {
    let n = k.nrows();
    let shift = eigen_shift(k, m)?;
    let shifted = Mat::from_fn(n, n, |i, j| k[(i, j)] + shift * m[(i, j)]);
    let llt = shifted.llt(Side::Lower).ok()?;
    let l = llt.L();
    // A = L^-1 M L^-T = L^-1 (L^-1 M)^T by two triangular solves (M is symmetric).
    let mut y = m.clone();
    faer::linalg::triangular_solve::solve_lower_triangular_in_place(l, y.as_mut(), faer::Par::Seq);
    let mut a = y.transpose().to_owned();
    faer::linalg::triangular_solve::solve_lower_triangular_in_place(l, a.as_mut(), faer::Par::Seq);
    let a = Mat::from_fn(n, n, |i, j| 0.5 * (a[(i, j)] + a[(j, i)]));
    let evd = a.self_adjoint_eigen(Side::Lower).ok()?;
    let mut x = evd.U().to_owned();
    faer::linalg::triangular_solve::solve_upper_triangular_in_place(l.transpose(), x.as_mut(), faer::Par::Seq);
    // Ascending mu is descending omega^2: walk them backwards.
    let mut vals = Vec::with_capacity(n);
    let mut shapes = Mat::<f64>::zeros(n, n);
    for (c, j) in (0..n).rev().enumerate() {
        let mu = evd.S()[j];
        // A mode stiffer than the precision resolves (a penalty support): infinite frequency, last.
        vals.push(if mu > 0.0 { 1.0 / mu - shift } else { f64::INFINITY });
        let scale = 1.0 / mu.max(f64::MIN_POSITIVE).sqrt();
        for i in 0..n {
            shapes[(i, c)] = x[(i, j)] * scale;
        }
    }
    Some((vals, shapes))
}

/// A matrix by rows with its zeros dropped: the frame's K, M and C couple neighbours only, so products with
/// them cost O(nonzeros) instead of O(N^2).
#[derive(Clone, Debug)]
pub struct Sparse(Vec<Vec<(usize, f64)>>);

impl Sparse {
    /// The nonzeros of `m`.
    pub fn of(m: &Mat<f64>) -> Sparse {
        Sparse(
            (0..m.nrows())
                .map(|i| (0..m.ncols()).filter_map(|j| (m[(i, j)] != 0.0).then(|| (j, m[(i, j)]))).collect())
                .collect(),
        )
    }

    /// `out = A x`.
    pub fn times_into(&self, x: &[f64], out: &mut [f64]) {
        for (o, row) in out.iter_mut().zip(&self.0) {
            *o = row.iter().map(|&(j, v)| v * x[j]).sum();
        }
    }

    /// `A x`.
    pub fn times(&self, x: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; self.0.len()];
        self.times_into(x, &mut out);
        out
    }
}
