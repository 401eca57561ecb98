//! [`System::new`]: from a [`Model`] to the reduced equations of motion, in steps that each do one thing:
//! lay the spring elements out on nodes, find every node's speed ratio, merge gear groups into DOFs, reduce
//! inertias and springs to the reference frame, and check that the result can move.

use std::collections::{HashMap, VecDeque};

use super::elements::{spring_kinds, LayoutEnd};
use super::topology::{display_order, quote_list, topology};
use super::{Element, ElementKind, Node, Spring, System, RATIO_TOLERANCE};
use crate::error::{Diagnostic, Error};
use crate::model::Model;
use crate::tree::GROUND;

/// One spring of an element between two nodes ([`GROUND`] for the fixed frame), in its own frame.
struct Piece {
    a: usize,
    b: usize,
    k: f64,
    c: f64,
    eta: f64,
    element: usize,
    segment: usize,
    coupling: Option<usize>,
    /// Speed of `b` over speed of `a` (the last piece of an element carries its speed ratio).
    speed_ratio: f64,
    law: Option<super::SpringLaw>,
}

/// Neighbours over springs and gears: (node, factor n_neighbour / n_this, what joins them).
type Adjacency = Vec<Vec<(usize, f64, String)>>;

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
        let kinds = spring_kinds(model);
        let (mut nodes, pieces) = lay_out(model, &kinds);
        let (adj, grounded_node) = adjacency(model, &kinds, &pieces, nodes.len());
        speed_ratios(model, &mut nodes, &adj, &grounded_node, reference)?;
        check_engine_speed(model, &nodes, reference)?;
        let ndof = gear_groups(model, &mut nodes);
        let mut inertia = vec![0.0; ndof];
        let mut damping = vec![0.0; ndof];
        for n in &nodes {
            inertia[n.dof] += n.inertia * n.ratio * n.ratio;
            damping[n.dof] += n.damping * n.ratio * n.ratio;
        }
        let springs = reduce(&nodes, &pieces);
        let topology = topology(ndof, &springs);
        let forest = crate::tree::Forest::of_springs(ndof, &springs);
        check_singular(model, &nodes, &inertia, &topology)?;
        let display_order = display_order(&nodes, &adj, reference);
        let elements = element_table(model, kinds, &nodes, &springs);
        let system = System {
            nodes,
            inertia,
            damping,
            springs,
            shaft_names: elements.iter().filter(|e| e.is_spring()).map(|e| e.name.clone()).collect(),
            elements,
            engine: model.engine.clone(),
            crankshaft: model.crankshaft.clone(),
            sources: model.excitations.clone(),
            modal_damping: model.modal_damping,
            reference,
            topology,
            forest,
            display_order,
        };
        super::conditioning::check_range(&system).map_err(|m| fail(model, String::new(), m, None))?;
        Ok(system)
    }
}

fn fail(model: &Model, element: String, message: String, span: Option<std::ops::Range<usize>>) -> Error {
    Error::Model(model.error(vec![Diagnostic::new(element, "", message).at(span)]))
}

/// The nodes (model inertias in file order, then each element's internal and own nodes in element order)
/// and the springs of every spring element between them. Each piece lumps half of its own inertia on each
/// of its end nodes (none on the ground); the engine's crank mechanism adds its mean inertia to the throws.
fn lay_out(model: &Model, kinds: &[(String, ElementKind)]) -> (Vec<Node>, Vec<Piece>) {
    let node = |name: String, inertia: f64, damping: f64, inertia_index: Option<usize>| Node {
        name,
        inertia,
        damping,
        dof: 0,
        ratio: f64::NAN,
        inertia_index,
    };
    let mut nodes: Vec<Node> =
        model.inertias.iter().enumerate().map(|(i, m)| node(m.name.clone(), m.inertia, m.damping, Some(i))).collect();
    let mut pieces = Vec::new();
    let mut couplings = 0;
    for (element, (name, kind)) in kinds.iter().enumerate() {
        let Some(layout) = kind.layout() else { continue };
        let end = |e: LayoutEnd, nodes: &mut Vec<Node>| match e {
            LayoutEnd::Ground => GROUND,
            LayoutEnd::Node(i) => i,
            LayoutEnd::Own { suffix, inertia } => {
                nodes.push(node(format!("{name}#{suffix}"), inertia, 0.0, None));
                nodes.len() - 1
            }
        };
        let coupling = matches!(kind, ElementKind::Coupling(_)).then(|| {
            couplings += 1;
            couplings - 1
        });
        let mut prev = end(layout.ends[0].clone(), &mut nodes);
        let last = layout.pieces.len().saturating_sub(1);
        for (p, &(k, c, j)) in layout.pieces.iter().enumerate() {
            let next = if p == last {
                end(layout.ends[1].clone(), &mut nodes)
            } else {
                nodes.push(node(format!("{name}#{}", p + 1), 0.0, 0.0, None));
                nodes.len() - 1
            };
            for x in [prev, next] {
                if x != GROUND {
                    nodes[x].inertia += 0.5 * j;
                }
            }
            let speed_ratio = if p == last { layout.speed_ratio } else { 1.0 };
            let eta = layout.loss_factor;
            let law = layout.law.clone();
            pieces.push(Piece { a: prev, b: next, k, c, eta, element, segment: p, coupling, speed_ratio, law });
            prev = next;
        }
    }
    // Rotating m r^2 + reciprocating m r^2 (1/2 + lambda^2/8) per throw.
    if let Some(engine) = &model.engine {
        for (n, j) in engine.node_inertias() {
            nodes[n].inertia += j;
        }
    }
    (nodes, pieces)
}

/// Neighbours of every node over springs (factor 1) and gears (the gear ratio), and which nodes have a
/// spring to the ground.
fn adjacency(model: &Model, kinds: &[(String, ElementKind)], pieces: &[Piece], n: usize) -> (Adjacency, Vec<bool>) {
    let mut adj: Adjacency = vec![Vec::new(); n];
    let mut grounded = vec![false; n];
    for e in pieces {
        let (name, kind) = &kinds[e.element];
        let what = format!("{} '{name}'", kind.label());
        match (e.a, e.b) {
            (GROUND, b) => grounded[b] = true,
            (a, GROUND) => grounded[a] = true,
            (a, b) => {
                adj[a].push((b, e.speed_ratio, what.clone()));
                adj[b].push((a, 1.0 / e.speed_ratio, what));
            }
        }
    }
    for g in &model.gears {
        let [a, b] = g.ends;
        let what = format!("gear '{}'", g.name);
        adj[a].push((b, 1.0 / g.ratio, what.clone()));
        adj[b].push((a, g.ratio, what));
    }
    (adj, grounded)
}

/// Every node's speed ratio to the reference by breadth-first search, the reference's component first.
/// Components joined only through the ground count as connected.
fn speed_ratios(
    model: &Model,
    nodes: &mut [Node],
    adj: &Adjacency,
    grounded_node: &[bool],
    reference: usize,
) -> Result<(), Error> {
    let nn = nodes.len();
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
                    let span =
                        model.gears.iter().find(|g| format!("gear '{}'", g.name) == *what).and_then(|g| g.span.clone());
                    let span = span.or_else(|| {
                        model
                            .shafts
                            .iter()
                            .find(|s| format!("shaft '{}'", s.name) == *what)
                            .and_then(|s| s.span.clone())
                    });
                    return Err(fail(
                        model,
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
    if ncomp > 1 {
        let comp_grounded: Vec<bool> =
            (0..ncomp).map(|c| (0..nn).any(|i| ratio_component[i] == c && grounded_node[i])).collect();
        if !comp_grounded.iter().all(|&g| g) {
            let c = (0..ncomp).find(|&c| c != 0 && !comp_grounded[c]).unwrap_or_else(|| (1..ncomp).next().unwrap_or(0));
            let names: Vec<&str> =
                (0..nn).filter(|&i| ratio_component[i] == c).map(|i| nodes[i].name.as_str()).collect();
            let first = names.first().and_then(|n| model.inertia_index(n)).and_then(|i| model.inertias[i].span.clone());
            return Err(fail(
                model,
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
    Ok(())
}

/// An engine's throws turn together: one crankshaft, one speed.
fn check_engine_speed(model: &Model, nodes: &[Node], reference: usize) -> Result<(), Error> {
    let Some(engine) = &model.engine else { return Ok(()) };
    let nodes_of = engine.cylinder_nodes();
    let first = nodes_of[0];
    let Some(&odd) = nodes_of
        .iter()
        .find(|&&i| (nodes[i].ratio - nodes[first].ratio).abs() > RATIO_TOLERANCE * nodes[first].ratio.abs())
    else {
        return Ok(());
    };
    Err(Error::Model(model.error(vec![Diagnostic::new(
        "[engine]",
        "cylinders",
        format!(
            "the throws must turn at one speed, but '{}' turns at {} and '{}' at {} times the speed of '{}' (a gear between them?)",
            nodes[first].name, nodes[first].ratio, nodes[odd].name, nodes[odd].ratio, nodes[reference].name
        ),
    )])))
}

/// Nodes joined by rigid gears share one DOF (union-find); returns the number of DOFs.
fn gear_groups(model: &Model, nodes: &mut [Node]) -> usize {
    let mut uf: Vec<usize> = (0..nodes.len()).collect();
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
    dof_of_root.len()
}

/// The springs in the reference frame (k n^2, c n^2); a spring both of whose ends gears lock together
/// carries no load and is left out.
fn reduce(nodes: &[Node], pieces: &[Piece]) -> Vec<Spring> {
    pieces
        .iter()
        .filter_map(|e| {
            let node = |x: usize| (x != GROUND).then_some(x);
            let (na, nb) = (node(e.a), node(e.b));
            let r = nodes[na.or(nb)?].ratio;
            let dofs = [na.map(|x| nodes[x].dof), nb.map(|x| nodes[x].dof)];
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
                element: e.element,
                segment: e.segment,
                coupling: e.coupling,
                law: e.law.clone(),
            })
        })
        .collect()
}

/// Singular: a free component (no spring to the ground) with no inertia at all.
fn check_singular(model: &Model, nodes: &[Node], inertia: &[f64], topology: &super::Topology) -> Result<(), Error> {
    for c in 0..topology.grounded.len() {
        let total: f64 = (0..inertia.len()).filter(|&d| topology.component[d] == c).map(|d| inertia[d]).sum();
        if total <= 0.0 && !topology.grounded[c] {
            let members: Vec<&Node> = nodes.iter().filter(|n| topology.component[n.dof] == c).collect();
            let names: Vec<&str> = members.iter().map(|n| n.name.as_str()).collect();
            // Point at the first model inertia of the free part.
            let first = members.iter().find_map(|n| n.inertia_index).and_then(|i| model.inertias[i].span.clone());
            return Err(fail(
                model,
                String::new(),
                format!("the system is singular: {} can turn freely but carry no inertia", quote_list(&names)),
                first,
            ));
        }
    }
    Ok(())
}

/// The element table: the spring elements (in the order of [`Spring::element`]), then gears, throws and
/// sources.
fn element_table(model: &Model, kinds: Vec<(String, ElementKind)>, nodes: &[Node], springs: &[Spring]) -> Vec<Element> {
    let spring_range = |e: usize| {
        let start = springs.partition_point(|s| s.element < e);
        start..springs.partition_point(|s| s.element <= e)
    };
    let mut table: Vec<Element> = kinds
        .into_iter()
        .enumerate()
        .map(|(i, (name, kind))| Element { name, kind, springs: spring_range(i) })
        .collect();
    let none = springs.len()..springs.len();
    let mut add = |name: String, kind: ElementKind| table.push(Element { name, kind, springs: none.clone() });
    for g in &model.gears {
        add(g.name.clone(), ElementKind::Gear(g.clone()));
    }
    if let Some(engine) = &model.engine {
        for (cylinder, &node) in engine.cylinder_nodes().iter().enumerate() {
            add(format!("cylinder {} on '{}'", cylinder + 1, nodes[node].name), ElementKind::Throw { cylinder, node });
        }
    }
    for (i, x) in model.excitations.iter().enumerate() {
        add(x.name.clone(), ElementKind::Source(i));
    }
    table
}
