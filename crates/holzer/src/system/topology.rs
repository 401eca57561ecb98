//! The structure of the assembled DOF graph: components, grounding, tree or chain, and an order of the
//! nodes along the driveline for tables and plots.

use std::collections::HashMap;

use super::{Node, Spring, System, Topology};
use crate::tree::{Forest, TreeKernel, GROUND};

pub(super) fn topology(ndof: usize, springs: &[Spring]) -> Topology {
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

pub(super) fn display_order(nodes: &[Node], adj: &[Vec<(usize, f64, String)>], reference: usize) -> Vec<usize> {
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

/// Names in quotes, at most eight and a count of the rest.
pub(super) fn quote_list(names: &[&str]) -> String {
    let mut shown: Vec<String> = names.iter().take(8).map(|n| format!("'{n}'")).collect();
    if names.len() > 8 {
        shown.push(format!("and {} more", names.len() - 8));
    }
    shown.join(", ")
}

impl Forest {
    /// The forest of a system's elements: every spring or damper with a stiffness or a damping, and every
    /// coupling even when its linearisation is zero (the time domain gives it a stiffness, so the
    /// transient kernel needs its edge).
    pub fn of_springs(n: usize, springs: &[Spring]) -> Forest {
        let shaping = |s: &&Spring| s.stiffness != 0.0 || s.damping != 0.0 || s.coupling.is_some() || s.law.is_some();
        Forest::new(n, springs.iter().filter(shaping).map(spring_ends))
    }
}

impl TreeKernel {
    /// Prepares the kernel; `None` when the springs between DOFs have a loop.
    pub fn new(system: &System) -> Option<TreeKernel> {
        let n = system.dofs();
        let forest = if system.forest.is_tree() {
            system.forest.clone()
        } else if system.topology.is_tree {
            // Dampers without stiffness close a loop of elements that the springs alone do not: the
            // undamped pencil still has the sparsity of the springs' forest.
            Forest::new(n, system.springs.iter().filter(|s| s.stiffness > 0.0).map(spring_ends))
        } else {
            return None;
        };
        let mut offdiag = vec![0.0; n];
        for s in &system.springs {
            if let [Some(a), Some(b)] = s.dofs {
                match forest.child(a, b) {
                    Some(c) => offdiag[c] -= s.stiffness,
                    None => debug_assert!(s.stiffness == 0.0, "a spring outside the forest"),
                }
            }
        }
        Some(TreeKernel::from_parts(forest, offdiag, system.stiffness_diagonal(), system.inertia.clone()))
    }
}

/// The DOFs at the ends of a spring, [`GROUND`] for the ground.
pub(crate) fn spring_ends(s: &Spring) -> (usize, usize) {
    (s.dofs[0].unwrap_or(GROUND), s.dofs[1].unwrap_or(GROUND))
}
