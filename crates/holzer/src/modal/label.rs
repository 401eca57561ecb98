//! Mode identity: a label from the shape (where its vibration nodes lie, which element holds most strain
//! energy, which inertia swings most), and tracking of modes over a parameter or speed by MAC so that a
//! line keeps its mode when frequencies approach, cross or veer.

use super::{Mode, Modes};
use crate::system::System;

/// The spring elements (indices into [`System::elements`], in order) that hold a vibration node of
/// `mode`, and the number of nodes: a node lies in a spring whose two ends turn in opposite senses (each
/// in its own speed frame, which a spring's two ends share).
pub fn vibration_nodes(system: &System, mode: &Mode) -> (usize, Vec<usize>) {
    let mut with_node: Vec<usize> = Vec::new();
    let mut count = 0;
    if mode.rigid_body {
        return (0, with_node);
    }
    // A flag per element, not a search of the list: the list grows with the mode number, which made all
    // modes of a long chain O(N^3).
    let mut seen = vec![false; system.elements.len().max(system.shaft_names.len())];
    for s in &system.springs {
        let (Some(a), Some(b)) = (s.nodes[0], s.nodes[1]) else { continue };
        if mode.shape[a] * mode.shape[b] < 0.0 {
            count += 1;
            if !std::mem::replace(&mut seen[s.element], true) {
                with_node.push(s.element);
            }
        }
    }
    (count, with_node)
}

/// The label of `mode` of `modes` (computed on `system`): `"rigid body"`, or e.g. `"1 node (in clutch);
/// strain mostly in clutch (32 %); largest motion at motor"`; a coupled 3D mode starts with its kind.
pub fn label(system: &System, modes: &Modes, mode: &Mode) -> String {
    describe(system, modes, mode, &vibration_nodes(system, mode))
}

/// [`label`] from the mode's [`vibration_nodes`], computed once by the caller.
pub(crate) fn describe(system: &System, modes: &Modes, mode: &Mode, nodes: &(usize, Vec<usize>)) -> String {
    if mode.rigid_body {
        return "rigid body".into();
    }
    let (count, with_node) = (nodes.0, &nodes.1);
    let names: Vec<&str> = with_node.iter().take(3).map(|&e| system.shaft_names[e].as_str()).collect();
    let more = if with_node.len() > 3 { ", ..." } else { "" };
    let nodes = match count {
        0 => "no node in a spring (against the ground)".to_string(),
        1 => format!("1 node (in {})", names[0]),
        n => format!("{n} nodes (in {}{more})", names.join(", ")),
    };
    let argmax = |v: &[f64]| v.iter().enumerate().fold((0, f64::MIN), |b, (i, &x)| if x > b.1 { (i, x) } else { b });
    let (s, share) = argmax(&mode.strain_energy);
    let (k, _) = argmax(&mode.kinetic_energy);
    let strain = match modes.shafts.get(s) {
        Some(name) if share > 0.0 => format!("; strain mostly in {name} ({:.0} %)", 100.0 * share),
        _ => String::new(),
    };
    let kind = mode.kind.map_or(String::new(), |k| format!("{}: ", k.name()));
    format!("{kind}{nodes}{strain}; largest motion at {}", modes.nodes[k])
}

/// MAC of two DOF shapes (0 when either is zero).
fn mac(a: &[f64], b: &[f64]) -> f64 {
    super::compare::mac_value(a, b)
}

/// Mode lines through a sequence of modal analyses of the same DOFs (a parameter or speed swept):
/// `lines[l][step]` is the index into `steps[step].modes` of line `l`. The lines start as the first
/// step's elastic modes in order; at each next step every line takes the unused mode whose DOF shape has
/// the highest MAC with the line's shape at the previous step (pairs of highest MAC first), so identities
/// survive where frequency sorting would swap them. A line whose mode is lost (fewer modes at a step) ends
/// there (`None`).
///
/// Cost: O(steps x modes^2 x DOFs).
pub fn track(steps: &[Modes]) -> Vec<Vec<Option<usize>>> {
    let Some(first) = steps.first() else { return Vec::new() };
    let start: Vec<usize> = (0..first.modes.len()).filter(|&i| !first.modes[i].rigid_body).collect();
    let mut lines: Vec<Vec<Option<usize>>> = start.iter().map(|&i| vec![Some(i)]).collect();
    for w in 1..steps.len() {
        let (prev, next) = (&steps[w - 1], &steps[w]);
        let candidates: Vec<usize> = (0..next.modes.len()).filter(|&i| !next.modes[i].rigid_body).collect();
        let mut pairs: Vec<(usize, usize, f64)> = Vec::new();
        for (l, line) in lines.iter().enumerate() {
            let Some(Some(at)) = line.last() else { continue };
            for &c in &candidates {
                pairs.push((l, c, mac(&prev.modes[*at].dof_shape, &next.modes[c].dof_shape)));
            }
        }
        pairs.sort_by(|a, b| b.2.total_cmp(&a.2));
        let mut taken: Vec<Option<usize>> = vec![None; lines.len()];
        let mut used = vec![false; next.modes.len()];
        for (l, c, _) in pairs {
            if taken[l].is_none() && !used[c] {
                taken[l] = Some(c);
                used[c] = true;
            }
        }
        for (line, t) in lines.iter_mut().zip(taken) {
            line.push(t);
        }
    }
    lines
}
