//! Assembly: from a [`crate::Model`] to the degrees of freedom of the equations of motion ([`System::new`],
//! in `assemble.rs`), with the element table (`elements.rs`) and the graph's structure (`topology.rs`).
//!
//! - Split shafts get internal nodes `<shaft>#1`, `<shaft>#2`, ...; each shaft element lumps half of its own
//!   inertia on each of its two end nodes (none on the ground).
//! - Every node gets its speed ratio n = speed / speed of the reference node, by walking shafts (ratio kept)
//!   and gears (divided by the gear ratio). A loop whose ratios disagree is an error.
//! - Nodes joined by rigid gear meshes share one degree of freedom (DOF). In the reference speed frame a
//!   node's angle is n * phi for the DOF coordinate phi, so inertia and stiffness reduce with n^2:
//!   J_dof = sum J_i n_i^2, k_red = k n^2, c_red = c n^2. Energies are the same in both frames.
//! - The DOF graph of springs is analysed once: components, whether it is a tree (no fill-in when eliminating
//!   from the leaves: the O(N) kernel of [`crate::tree`]) or a chain (tridiagonal).
//!
//! Cost: O(N) in the number of nodes and elements (plus a hash map of node names).

mod assemble;
pub mod conditioning;
mod elements;
mod topology;

use crate::model::engine::Engine;
use crate::model::TorqueSource;
pub use elements::{Element, ElementKind};

/// Relative tolerance for two speed ratios of a loop to agree.
const RATIO_TOLERANCE: f64 = 1e-9;

/// A node of the assembled system: a model inertia or an internal node of a split shaft.
#[derive(Clone, Debug, PartialEq)]
pub struct Node {
    /// Name: the inertia's, or `<shaft>#k` for internal nodes.
    pub name: String,
    /// Own inertia including lumped shaft inertia, kg m^2, in the node's own speed frame.
    pub inertia: f64,
    /// Absolute damping in the own frame, N m s/rad.
    pub damping: f64,
    /// The DOF this node moves with.
    pub dof: usize,
    /// Speed of this node / speed of the reference node.
    pub ratio: f64,
    /// Index of the model inertia, `None` for internal nodes.
    pub inertia_index: Option<usize>,
}

/// A spring-damper element between two DOFs (or a DOF and the ground), reduced to the reference frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Spring {
    /// The DOFs at its ends; `None` is the ground.
    pub dofs: [Option<usize>; 2],
    /// The nodes at its ends; `None` is the ground.
    pub nodes: [Option<usize>; 2],
    /// Stiffness reduced to the reference frame, N m/rad.
    pub stiffness: f64,
    /// Damping reduced to the reference frame, N m s/rad.
    pub damping: f64,
    /// Speed ratio of this element's frame to the reference.
    pub ratio: f64,
    /// Hysteretic loss factor (forced response: stiffness k (1 + i eta)).
    pub loss_factor: f64,
    /// Index of the element it belongs to in [`System::elements`] (and [`System::shaft_names`]).
    pub element: usize,
    /// Index of the piece along a split shaft (0 for the first or only one).
    pub segment: usize,
    /// Index into [`crate::Model::couplings`] when this is a coupling's linearisation.
    pub coupling: Option<usize>,
    /// How its stiffness depends on the driving frequency or the running speed, when it does (the forced
    /// response evaluates it per frequency and speed; `stiffness` and `loss_factor` are then the values
    /// the other analyses use).
    pub law: Option<SpringLaw>,
}

pub use crate::model::law::SpringLaw;

/// Structure of the DOF graph of springs.
#[derive(Clone, Debug, PartialEq)]
pub struct Topology {
    /// Parent of each DOF in a spanning forest (roots: `None`).
    pub parent: Vec<Option<usize>>,
    /// DOFs with every child before its parent (leaves first, roots last).
    pub order: Vec<usize>,
    /// Sum of the stiffnesses of the springs from each DOF to its parent, N m/rad.
    pub parent_stiffness: Vec<f64>,
    /// Sum of the damping of the springs from each DOF to its parent, N m s/rad.
    pub parent_damping: Vec<f64>,
    /// True when the springs between DOFs form a forest (no loop): the tree kernel is exact.
    pub is_tree: bool,
    /// The DOFs in order along the chain, when the system is one unbranched chain.
    pub chain: Option<Vec<usize>>,
    /// Component of each DOF (connected by springs, not counting the ground).
    pub component: Vec<usize>,
    /// Whether each component has a spring to the ground (else it has a rigid-body mode).
    pub grounded: Vec<bool>,
}

/// The assembled equations of motion J phi'' + C phi' + K phi = T in the reference speed frame.
#[derive(Clone, Debug, PartialEq)]
pub struct System {
    /// All nodes: model inertias in file order, then internal shaft nodes.
    pub nodes: Vec<Node>,
    /// Reduced inertia of each DOF, kg m^2.
    pub inertia: Vec<f64>,
    /// Reduced absolute damping of each DOF, N m s/rad.
    pub damping: Vec<f64>,
    /// Spring-damper elements.
    pub springs: Vec<Spring>,
    /// Names of the elements that carry springs (model shafts, then dampers, then couplings), indexed by
    /// [`Spring::element`]: the first entries of [`System::elements`].
    pub shaft_names: Vec<String>,
    /// Every element: shafts, dampers, couplings (in this order, so that [`Spring::element`] indexes both
    /// this table and [`System::shaft_names`]), then gears, engine throws and torque sources.
    pub elements: Vec<Element>,
    /// The reciprocating engine, whose cylinders act on the throw nodes (indices into [`System::nodes`]).
    pub engine: Option<Engine>,
    /// The crankshaft from geometry, whose equivalent chain is part of the nodes and springs; the coupled
    /// 3D analyses ([`crate::modal::coupled`]) build its frame.
    pub crankshaft: Option<crate::model::crankshaft::Crankshaft>,
    /// Harmonic torque sources (`[[excitation]]`).
    pub(crate) sources: Vec<TorqueSource>,
    /// Modal damping ratio of every elastic mode in the forced response (`[damping] modal_ratio`).
    pub modal_damping: f64,
    /// The node whose speed the system is reduced to.
    pub reference: usize,
    /// Graph structure.
    pub topology: Topology,
    /// Spanning forest of every element with a stiffness or damping (and every coupling), DOF numbering,
    /// centre-rooted: the sparsity every O(N) kernel eliminates on (see [`crate::tree`]).
    pub forest: crate::tree::Forest,
    /// Nodes in an order along the driveline (depth first from the first inertia), for plots and tables.
    pub display_order: Vec<usize>,
}

impl System {
    /// Number of degrees of freedom.
    pub fn dofs(&self) -> usize {
        self.inertia.len()
    }

    /// Index of the node called `name`.
    pub fn node_index(&self, name: &str) -> Option<usize> {
        self.nodes.iter().position(|n| n.name == name)
    }

    /// Diagonal of the reduced stiffness matrix (including springs to the ground), N m/rad.
    pub fn stiffness_diagonal(&self) -> Vec<f64> {
        let mut d = vec![0.0; self.dofs()];
        for s in &self.springs {
            for x in s.dofs.iter().flatten() {
                d[*x] += s.stiffness;
            }
        }
        d
    }

    /// Dense reduced stiffness matrix K (N x N), N m/rad.
    pub fn stiffness_matrix(&self) -> faer::Mat<f64> {
        self.dense(|s| s.stiffness, &vec![0.0; self.dofs()])
    }

    /// Dense reduced damping matrix C (N x N): relative and absolute dampers, N m s/rad.
    pub fn damping_matrix(&self) -> faer::Mat<f64> {
        self.dense(|s| s.damping, &self.damping)
    }

    fn dense(&self, value: impl Fn(&Spring) -> f64, diagonal: &[f64]) -> faer::Mat<f64> {
        let n = self.dofs();
        let mut m = faer::Mat::<f64>::zeros(n, n);
        for (i, d) in diagonal.iter().enumerate() {
            m[(i, i)] = *d;
        }
        for s in &self.springs {
            let v = value(s);
            match s.dofs {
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
        m
    }

    /// Whether any damper (absolute or relative) is present.
    pub fn has_damping(&self) -> bool {
        self.damping.iter().any(|&c| c > 0.0) || self.springs.iter().any(|s| s.damping > 0.0)
    }

    /// Angles of every node in its own frame, rad, from DOF coordinates in the reference frame.
    pub fn node_values(&self, phi: &[f64]) -> Vec<f64> {
        self.nodes.iter().map(|n| n.ratio * phi[n.dof]).collect()
    }
}
