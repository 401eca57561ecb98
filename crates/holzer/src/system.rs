//! Assembly: from a [`Model`] to the degrees of freedom of the equations of motion.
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

use std::collections::{HashMap, VecDeque};

use crate::error::{Diagnostic, Error};
use crate::model::{End, Model};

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
    /// Index of the element it belongs to in [`System::shaft_names`]: model shafts first, then the
    /// dampers' ring couplings, then the `[[coupling]]`s.
    pub shaft: usize,
    /// Index of the piece along a split shaft (0 for the first or only one).
    pub segment: usize,
    /// Index into [`Model::couplings`] when this is a coupling's linearisation.
    pub coupling: Option<usize>,
}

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
    /// Names of the model shafts, then of the dampers, then of the couplings, indexed by [`Spring::shaft`].
    pub shaft_names: Vec<String>,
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
    /// Assembles `model`, reduced to the speed of `reference` (default: the model's `[analysis]
    /// reference`, else its first inertia).
    ///
    /// # Errors
    /// [`Error::Model`] when the model is disconnected, a loop of gears has inconsistent ratios, the system
    /// is singular (a free part without inertia), or the reference is unknown; value rules are checked
    /// too (see [`Model::check`]).
    pub fn new(model: &Model, reference: Option<&str>) -> Result<System, Error> {
        model.check()?;
        let reference_name = reference.or(model.analysis.reference.as_deref());
        let reference = match reference_name {
            None => 0,
            Some(name) => model
                .inertia_index(name)
                .ok_or_else(|| Error::Input(format!("unknown reference node '{name}': not an inertia of the model")))?,
        };
        let fail =
            |el: String, msg: String, span| Error::Model(model.error(vec![Diagnostic::new(el, "", msg).at(span)]));

        // Nodes and shaft elements (node indices; usize::MAX for the ground).
        const G: usize = usize::MAX;
        let mut nodes: Vec<Node> = model
            .inertias
            .iter()
            .enumerate()
            .map(|(i, m)| Node {
                name: m.name.clone(),
                inertia: m.inertia,
                damping: m.damping,
                dof: 0,
                ratio: f64::NAN,
                inertia_index: Some(i),
            })
            .collect();
        let idx = |e: End| match e {
            End::Ground => G,
            End::Node(i) => i,
        };
        struct Elem {
            a: usize,
            b: usize,
            k: f64,
            c: f64,
            eta: f64,
            shaft: usize,
            segment: usize,
        }
        let mut elems = Vec::new();
        for (si, s) in model.shafts.iter().enumerate() {
            let pieces = s.elements();
            let mut prev = idx(s.ends[0]);
            for (p, &(k, c, j)) in pieces.iter().enumerate() {
                let next = if p + 1 == pieces.len() {
                    idx(s.ends[1])
                } else {
                    nodes.push(Node {
                        name: format!("{}#{}", s.name, p + 1),
                        inertia: 0.0,
                        damping: 0.0,
                        dof: 0,
                        ratio: f64::NAN,
                        inertia_index: None,
                    });
                    nodes.len() - 1
                };
                for end in [prev, next] {
                    if end != G {
                        nodes[end].inertia += 0.5 * j;
                    }
                }
                elems.push(Elem { a: prev, b: next, k, c, eta: s.loss_factor, shaft: si, segment: p });
                prev = next;
            }
        }

        // The engine's crank mechanism: rotating m r^2 + reciprocating m r^2 (1/2 + lambda^2/8) per throw.
        if let Some(engine) = &model.engine {
            for (node, j) in engine.node_inertias() {
                nodes[node].inertia += j;
            }
        }

        // Dampers: a ring node on its own, coupled to the hub by a (possibly zero-stiffness) element.
        for (di, d) in model.dampers.iter().enumerate() {
            nodes.push(Node {
                name: format!("{}#ring", d.name),
                inertia: d.ring_inertia,
                damping: 0.0,
                dof: 0,
                ratio: f64::NAN,
                inertia_index: None,
            });
            elems.push(Elem {
                a: d.at,
                b: nodes.len() - 1,
                k: d.stiffness,
                c: d.damping,
                eta: d.loss_factor,
                shaft: model.shafts.len() + di,
                segment: 0,
            });
        }

        // Couplings: their linearisation (see `Coupling::linear_stiffness`); the time domain replaces it by
        // the true characteristic.
        let first_coupling = model.shafts.len() + model.dampers.len();
        for (ci, c) in model.couplings.iter().enumerate() {
            elems.push(Elem {
                a: idx(c.ends[0]),
                b: idx(c.ends[1]),
                k: c.linear_stiffness(),
                c: c.linear_damping(),
                eta: c.loss_factor,
                shaft: first_coupling + ci,
                segment: 0,
            });
        }

        // Adjacency over shafts and gears for ratios and connectivity: (neighbour, factor n_nb / n_this, what).
        let nn = nodes.len();
        let mut adj: Vec<Vec<(usize, f64, String)>> = vec![Vec::new(); nn];
        let mut grounded_node = vec![false; nn];
        for e in &elems {
            let what = match model.shafts.get(e.shaft) {
                Some(s) => format!("shaft '{}'", s.name),
                None if e.shaft < first_coupling => {
                    format!("damper '{}'", model.dampers[e.shaft - model.shafts.len()].name)
                }
                None => format!("coupling '{}'", model.couplings[e.shaft - first_coupling].name),
            };
            match (e.a, e.b) {
                (G, b) => grounded_node[b] = true,
                (a, G) => grounded_node[a] = true,
                (a, b) => {
                    adj[a].push((b, 1.0, what.clone()));
                    adj[b].push((a, 1.0, what));
                }
            }
        }
        for g in &model.gears {
            let [a, b] = g.ends;
            let what = format!("gear '{}'", g.name);
            adj[a].push((b, 1.0 / g.ratio, what.clone()));
            adj[b].push((a, g.ratio, what));
        }

        // Speed ratios by breadth-first search, reference component first.
        let mut starts: Vec<usize> = vec![reference];
        starts.extend(0..nn);
        let mut ratio_component = vec![usize::MAX; nn];
        let mut ncomp = 0;
        for s in starts {
            if ratio_component[s] != usize::MAX {
                continue;
            }
            nodes[s].ratio = 1.0;
            ratio_component[s] = ncomp;
            let mut queue = VecDeque::from([s]);
            while let Some(u) = queue.pop_front() {
                for (v, f, what) in &adj[u] {
                    let want = nodes[u].ratio * f;
                    if ratio_component[*v] == usize::MAX {
                        ratio_component[*v] = ncomp;
                        nodes[*v].ratio = want;
                        queue.push_back(*v);
                    } else if (nodes[*v].ratio - want).abs() > RATIO_TOLERANCE * want.abs() {
                        let span = model
                            .gears
                            .iter()
                            .find(|g| format!("gear '{}'", g.name) == *what)
                            .and_then(|g| g.span.clone());
                        let span = span.or_else(|| {
                            model
                                .shafts
                                .iter()
                                .find(|s| format!("shaft '{}'", s.name) == *what)
                                .and_then(|s| s.span.clone())
                        });
                        return Err(fail(
                            what.clone(),
                            format!(
                                "closes a loop of gears with inconsistent ratios: node '{}' would turn at {:.6} and at {:.6} times the speed of '{}'",
                                nodes[*v].name, nodes[*v].ratio, want, nodes[reference].name
                            ),
                            span,
                        ));
                    }
                }
            }
            ncomp += 1;
        }
        // Connected through the ground counts as connected; anything else is an error.
        if ncomp > 1 {
            let comp_grounded: Vec<bool> =
                (0..ncomp).map(|c| (0..nn).any(|i| ratio_component[i] == c && grounded_node[i])).collect();
            let all_grounded = comp_grounded.iter().all(|&g| g);
            if !all_grounded {
                let c =
                    (0..ncomp).find(|&c| c != 0 && !comp_grounded[c]).unwrap_or_else(|| (1..ncomp).next().unwrap_or(0));
                let names: Vec<&str> =
                    (0..nn).filter(|&i| ratio_component[i] == c).map(|i| nodes[i].name.as_str()).collect();
                let first =
                    names.first().and_then(|n| model.inertia_index(n)).and_then(|i| model.inertias[i].span.clone());
                return Err(fail(
                    String::new(),
                    format!(
                        "the model is disconnected: {} {} {} not connected to '{}' by any shaft or gear",
                        if names.len() == 1 { "node" } else { "nodes" },
                        quote_list(&names),
                        if names.len() == 1 { "is" } else { "are" },
                        nodes[reference].name
                    ),
                    first,
                ));
            }
        }

        // An engine's throws turn together: one crankshaft, one speed.
        if let Some(engine) = &model.engine {
            let nodes_of = engine.cylinder_nodes();
            let first = nodes_of[0];
            if let Some(&odd) = nodes_of
                .iter()
                .find(|&&i| (nodes[i].ratio - nodes[first].ratio).abs() > RATIO_TOLERANCE * nodes[first].ratio.abs())
            {
                return Err(Error::Model(model.error(vec![Diagnostic::new(
                    "[engine]",
                    "cylinders",
                    format!(
                        "the throws must turn at one speed, but '{}' turns at {} and '{}' at {} times the speed of '{}' (a gear between them?)",
                        nodes[first].name, nodes[first].ratio, nodes[odd].name, nodes[odd].ratio, nodes[reference].name
                    ),
                )])));
            }
        }

        // DOFs: gear groups (union-find over gears).
        let mut uf: Vec<usize> = (0..nn).collect();
        fn find(uf: &mut [usize], mut x: usize) -> usize {
            while uf[x] != x {
                uf[x] = uf[uf[x]];
                x = uf[x];
            }
            x
        }
        for g in &model.gears {
            let (a, b) = (find(&mut uf, g.ends[0]), find(&mut uf, g.ends[1]));
            uf[a.max(b)] = a.min(b);
        }
        let mut dof_of_root = HashMap::new();
        for (i, node) in nodes.iter_mut().enumerate() {
            let r = find(&mut uf, i);
            let next = dof_of_root.len();
            node.dof = *dof_of_root.entry(r).or_insert(next);
        }
        let ndof = dof_of_root.len();
        let mut inertia = vec![0.0; ndof];
        let mut damping = vec![0.0; ndof];
        for n in &nodes {
            inertia[n.dof] += n.inertia * n.ratio * n.ratio;
            damping[n.dof] += n.damping * n.ratio * n.ratio;
        }
        let springs: Vec<Spring> = elems
            .iter()
            .filter_map(|e| {
                let node = |x: usize| (x != G).then_some(x);
                let (na, nb) = (node(e.a), node(e.b));
                let r = nodes[na.or(nb)?].ratio;
                let dofs = [na.map(|x| nodes[x].dof), nb.map(|x| nodes[x].dof)];
                // A shaft both of whose ends are locked together by gears carries no load.
                if dofs[0].is_some() && dofs[0] == dofs[1] {
                    return None;
                }
                Some(Spring {
                    dofs,
                    nodes: [na, nb],
                    stiffness: e.k * r * r,
                    damping: e.c * r * r,
                    ratio: r,
                    loss_factor: e.eta,
                    shaft: e.shaft,
                    segment: e.segment,
                    coupling: e.shaft.checked_sub(first_coupling),
                })
            })
            .collect();

        let topology = topology(ndof, &springs);
        let forest = crate::tree::Forest::of_springs(ndof, &springs);
        // Singular: a free component (no spring to the ground) with no inertia at all.
        let ncomp = topology.grounded.len();
        for c in 0..ncomp {
            let total: f64 = (0..ndof).filter(|&d| topology.component[d] == c).map(|d| inertia[d]).sum();
            if total <= 0.0 && !topology.grounded[c] {
                let members: Vec<&Node> = nodes.iter().filter(|n| topology.component[n.dof] == c).collect();
                let names: Vec<&str> = members.iter().map(|n| n.name.as_str()).collect();
                // Point at the first model inertia of the free part.
                let first = members.iter().find_map(|n| n.inertia_index).and_then(|i| model.inertias[i].span.clone());
                return Err(fail(
                    String::new(),
                    format!("the system is singular: {} can turn freely but carry no inertia", quote_list(&names)),
                    first,
                ));
            }
        }
        let display_order = display_order(&nodes, &adj, reference);
        Ok(System {
            nodes,
            inertia,
            damping,
            springs,
            shaft_names: model
                .shafts
                .iter()
                .map(|s| s.name.clone())
                .chain(model.dampers.iter().map(|d| d.name.clone()))
                .chain(model.couplings.iter().map(|c| c.name.clone()))
                .collect(),
            reference,
            topology,
            forest,
            display_order,
        })
    }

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

fn quote_list(names: &[&str]) -> String {
    let mut shown: Vec<String> = names.iter().take(8).map(|n| format!("'{n}'")).collect();
    if names.len() > 8 {
        shown.push(format!("and {} more", names.len() - 8));
    }
    shown.join(", ")
}

fn topology(ndof: usize, springs: &[Spring]) -> Topology {
    // Merged adjacency between DOFs: parallel springs add.
    let mut adj: Vec<HashMap<usize, (f64, f64)>> = vec![HashMap::new(); ndof];
    let mut to_ground = vec![false; ndof];
    // Only springs shape the modal topology; a pure damper (zero stiffness) leaves its ring free.
    for s in springs.iter().filter(|s| s.stiffness > 0.0) {
        match s.dofs {
            [Some(a), Some(b)] => {
                for (x, y) in [(a, b), (b, a)] {
                    let e = adj[x].entry(y).or_insert((0.0, 0.0));
                    e.0 += s.stiffness;
                    e.1 += s.damping;
                }
            }
            [Some(a), None] | [None, Some(a)] => to_ground[a] = true,
            [None, None] => {}
        }
    }
    let mut parent = vec![None; ndof];
    let mut parent_stiffness = vec![0.0; ndof];
    let mut parent_damping = vec![0.0; ndof];
    let mut component = vec![usize::MAX; ndof];
    let mut grounded = Vec::new();
    let mut bfs = Vec::with_capacity(ndof);
    for root in 0..ndof {
        if component[root] != usize::MAX {
            continue;
        }
        let c = grounded.len();
        grounded.push(false);
        component[root] = c;
        let start = bfs.len();
        bfs.push(root);
        let mut head = start;
        while head < bfs.len() {
            let u = bfs[head];
            head += 1;
            grounded[c] |= to_ground[u];
            let mut nbrs: Vec<_> = adj[u].iter().map(|(&v, &kc)| (v, kc)).collect();
            nbrs.sort_by_key(|x| x.0);
            for (v, (k, cc)) in nbrs {
                if component[v] == usize::MAX {
                    component[v] = c;
                    parent[v] = Some(u);
                    parent_stiffness[v] = k;
                    parent_damping[v] = cc;
                    bfs.push(v);
                }
            }
        }
    }
    let pairs: usize = adj.iter().map(|a| a.len()).sum::<usize>() / 2;
    let is_tree = pairs == ndof - grounded.len();
    let chain = (is_tree && grounded.len() == 1 && adj.iter().all(|a| a.len() <= 2)).then(|| {
        let start = (0..ndof).find(|&d| adj[d].len() <= 1).unwrap_or(0);
        let mut path = vec![start];
        let mut prev = usize::MAX;
        let mut cur = start;
        while let Some(&next) = adj[cur].keys().find(|&&v| v != prev) {
            path.push(next);
            prev = cur;
            cur = next;
        }
        path
    });
    bfs.reverse();
    Topology { parent, order: bfs, parent_stiffness, parent_damping, is_tree, chain, component, grounded }
}

fn display_order(nodes: &[Node], adj: &[Vec<(usize, f64, String)>], reference: usize) -> Vec<usize> {
    let n = nodes.len();
    let mut seen = vec![false; n];
    let mut out = Vec::with_capacity(n);
    let mut starts = vec![0, reference];
    starts.extend(0..n);
    for s in starts {
        if seen[s] {
            continue;
        }
        let mut stack = vec![s];
        while let Some(u) = stack.pop() {
            if seen[u] {
                continue;
            }
            seen[u] = true;
            out.push(u);
            // Push in reverse so that the first-listed connection is walked first.
            for (v, _, _) in adj[u].iter().rev() {
                if !seen[*v] {
                    stack.push(*v);
                }
            }
        }
    }
    out
}
