//! The mode-shape picture: one panel per mode, each drawing the driveline as the tree it is.
//!
//! Layout: x is a node's distance from the first node in elements (shaft segments count one each), so
//! every element is one step. The longest path from the first node is the main line (solid, blue, its
//! nodes named on the x axis); every branch starts at the main-line node it hangs on and is drawn in a
//! colour of its own with its node names written beside its points. Elements are drawn as segments between
//! the nodes they join, so nodes that are not joined are never connected by a line.

use std::collections::VecDeque;
use std::path::Path;

use holzer::modal::{Mode, Modes};
use holzer::system::ElementKind;
use holzer::{Model, System};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::chart::{axes, palette, px, pxi, render, DrawResult, Figure, Frame, FONT};
use super::output::PlotKind;
use super::plot::title;
use crate::render::table::mode_name;
use crate::Failure;

/// Names of the palette's colours, for the caption.
const COLOUR_NAMES: [&str; 8] = ["blue", "red", "green", "orange", "purple", "brown", "pink", "cyan"];

/// Panels drawn when the caller does not choose the modes.
pub const DEFAULT_PANELS: usize = 6;
/// Most panels in one picture (a 4 x 4 grid).
pub const MAX_PANELS: usize = 16;

/// The driveline as a drawable tree: each node's x, its line (0 = main line, k = k-th branch) and the
/// segments (node pairs) to draw.
struct Layout {
    x: Vec<f64>,
    line: Vec<usize>,
    edges: Vec<(usize, usize)>,
    /// Main-line nodes in order (their names go on the x axis).
    main: Vec<usize>,
    /// Per branch: the main-line node it starts from.
    branch_from: Vec<usize>,
}

impl Layout {
    fn new(system: &System) -> Layout {
        let n = system.nodes.len();
        let mut adj: Vec<Vec<usize>> = vec![Vec::new(); n];
        let mut edges = Vec::new();
        let mut join = |a: usize, b: usize, edges: &mut Vec<(usize, usize)>| {
            if a != b && !adj[a].contains(&b) {
                adj[a].push(b);
                adj[b].push(a);
                edges.push((a, b));
            }
        };
        for s in &system.springs {
            if let [Some(a), Some(b)] = s.nodes {
                join(a, b, &mut edges);
            }
        }
        for e in &system.elements {
            if let ElementKind::Gear(g) = &e.kind {
                join(g.ends[0], g.ends[1], &mut edges);
            }
        }
        // Breadth first from the first node of the display order (then from any node not reached).
        let mut depth = vec![usize::MAX; n];
        let mut parent = vec![usize::MAX; n];
        let mut starts: Vec<usize> = system.display_order.iter().copied().take(1).collect();
        starts.extend(0..n);
        for s in starts {
            if depth[s] != usize::MAX {
                continue;
            }
            depth[s] = 0;
            let mut queue = VecDeque::from([s]);
            while let Some(u) = queue.pop_front() {
                for &v in &adj[u] {
                    if depth[v] == usize::MAX {
                        depth[v] = depth[u] + 1;
                        parent[v] = u;
                        queue.push_back(v);
                    }
                }
            }
        }
        let deepest = (0..n).max_by_key(|&i| (depth[i], std::cmp::Reverse(i))).unwrap_or(0);
        let mut main = vec![deepest];
        while let Some(&p) = main.last().map(|&u| &parent[u]) {
            if p == usize::MAX {
                break;
            }
            main.push(p);
        }
        main.reverse();
        let mut line = vec![usize::MAX; n];
        for &u in &main {
            line[u] = 0;
        }
        let mut branch_from = Vec::new();
        // Nodes in breadth-first order, so that a parent's line is known before its children's.
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by_key(|&i| depth[i]);
        for &u in &order {
            if line[u] != usize::MAX {
                continue;
            }
            let p = parent[u];
            line[u] = if p == usize::MAX {
                branch_from.push(u);
                branch_from.len()
            } else if line[p] == 0 {
                branch_from.push(p);
                branch_from.len()
            } else {
                line[p]
            };
        }
        Layout { x: depth.iter().map(|&d| d as f64).collect(), line, edges, main, branch_from }
    }

    fn width(&self) -> f64 {
        self.x.iter().copied().fold(0.0, f64::max)
    }
}

struct ModeShapes<'a> {
    title: String,
    system: &'a System,
    modes: &'a Modes,
    shown: Vec<&'a Mode>,
}

/// Draws the chosen `modes` (numbers as `mode_number` counts them; default the first [`DEFAULT_PANELS`]
/// elastic ones), one panel each. Says on standard error which modes were left out.
pub fn modes(
    model: &Model,
    system: &System,
    modes: &Modes,
    chosen: Option<&[usize]>,
    path: &Path,
    kind: PlotKind,
) -> Result<(), Failure> {
    let elastic: Vec<&Mode> = modes.modes.iter().filter(|m| !m.rigid_body).collect();
    let shown: Vec<&Mode> = match chosen {
        Some(numbers) => {
            let mut out = Vec::new();
            for &k in numbers {
                let m = elastic.iter().find(|m| m.number == k).ok_or_else(|| {
                    Failure::Input(format!(
                        "error: --plot-modes: there is no mode {k}; the elastic modes computed are 1..{}",
                        elastic.len()
                    ))
                })?;
                out.push(*m);
            }
            if out.len() > MAX_PANELS {
                return Err(Failure::Input(format!("error: --plot-modes: at most {MAX_PANELS} modes in one picture")));
            }
            out
        }
        None if elastic.is_empty() => modes.modes.iter().take(1).collect(),
        None => {
            if elastic.len() > DEFAULT_PANELS {
                eprintln!(
                    "note: the plot shows modes 1..{DEFAULT_PANELS} of {}; choose others with --plot-modes, e.g. \
                     --plot-modes 1,4,7:9",
                    elastic.len()
                );
            }
            elastic.into_iter().take(DEFAULT_PANELS).collect()
        }
    };
    render(path, kind, &ModeShapes { title: title(model, "Mode shapes"), system, modes, shown })
}

/// Rows and columns of a grid for `k` panels.
fn grid(k: usize) -> (usize, usize) {
    match k {
        0 | 1 => (1, 1),
        2 => (1, 2),
        3 | 4 => (2, 2),
        5 | 6 => (2, 3),
        7..=9 => (3, 3),
        _ => (4, 4),
    }
}

impl Figure for ModeShapes<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let layout = Layout::new(self.system);
        let names: Vec<&str> = self.system.nodes.iter().map(|n| n.name.as_str()).collect();
        let branches = layout.branch_from.len();
        let mut subtitle =
            "angle of each node in its own speed frame, largest |value| = 1; x: elements from the first node"
                .to_string();
        if branches > 0 {
            let list: Vec<String> = layout
                .branch_from
                .iter()
                .enumerate()
                .map(|(k, &b)| format!("{} from '{}'", COLOUR_NAMES[(k + 1) % COLOUR_NAMES.len()], names[b]))
                .collect();
            subtitle.push_str(&format!("; main line blue, branches: {}", list.join(", ")));
        }
        let root = root.titled(&format!("Mode shapes: {}", self.title), (FONT, px(24)))?;
        let root = root.titled(&subtitle, (FONT, px(14)))?;
        let (rows, cols) = grid(self.shown.len());
        let areas = root.split_evenly((rows, cols));
        let main_names: Vec<(f64, String)> = layout
            .main
            .iter()
            .filter(|&&u| !names[u].contains('#'))
            .map(|&u| (layout.x[u], names[u].to_string()))
            .collect();
        let longest = main_names.iter().map(|(_, s)| s.chars().count()).max().unwrap_or(4).min(24) as u32;
        let width = layout.width().max(1.0);
        for (k, (area, m)) in areas.iter().zip(&self.shown).enumerate() {
            let bottom = k / cols == rows - 1 || k + cols >= self.shown.len();
            let heading = if m.rigid_body {
                mode_name(self.modes, m)
            } else {
                format!("{}: {:.2} Hz", mode_name(self.modes, m), m.frequency_hz)
            };
            let area = area.titled(&heading, (FONT, px(16)))?;
            let x_area = if bottom { 12 + 6 * longest } else { 8 };
            let mut chart = Frame::panel(46).x_area(x_area).build(&area, -0.3..width + 0.3, -1.2f64..1.2f64)?;
            axes(&mut chart, "", "")
                .x_labels((width as usize + 1).min(60))
                .x_label_formatter(&|_| String::new())
                .label_style((FONT, px(11)))
                .y_labels(5)
                .y_label_formatter(&|y| format!("{:.1}", if y.abs() < 1e-9 { 0.0 } else { *y }))
                .light_line_style(WHITE.mix(0.0))
                .draw()?;
            chart
                .draw_series(LineSeries::new([(-0.3, 0.0), (width + 0.3, 0.0)], BLACK.mix(0.4).stroke_width(px(1))))?;
            if bottom {
                // Written downward from just below the axis, so that no name crosses it.
                let base = area.get_base_pixel();
                let style = TextStyle::from((FONT, px(11)).into_font())
                    .transform(FontTransform::Rotate90)
                    .pos(Pos::new(HPos::Left, VPos::Center));
                for (x, name) in &main_names {
                    let (bx, by) = chart.backend_coord(&(*x, -1.2));
                    area.draw(&Text::new(name.clone(), (bx - base.0, by - base.1 + pxi(6)), style.clone()))?;
                }
            }
            let y = |u: usize| m.shape[u];
            for &(a, b) in &layout.edges {
                let l = layout.line[a].max(layout.line[b]);
                let style = palette(l).stroke_width(px(2));
                chart.draw_series(LineSeries::new([(layout.x[a], y(a)), (layout.x[b], y(b))], style))?;
            }
            for (u, name) in names.iter().enumerate() {
                let colour = palette(layout.line[u]);
                let r = px(if self.system.nodes[u].inertia > 0.0 { 3 } else { 2 });
                chart.draw_series([Circle::new((layout.x[u], y(u)), r, colour.filled())])?;
                // Branch nodes are named where they are drawn; main-line nodes on the x axis.
                if layout.line[u] != 0 && !name.contains('#') {
                    let style = TextStyle::from((FONT, px(11)).into_font()).color(&colour);
                    let dy = if y(u) >= 0.0 { 0.12 } else { -0.06 };
                    chart.draw_series([Text::new(name.to_string(), (layout.x[u] + 0.08, y(u) + dy), style)])?;
                }
            }
        }
        Ok(())
    }
}

/// Mode numbers from `1,4,7:9` (ranges inclusive).
pub fn parse_mode_list(text: &str) -> Result<Vec<usize>, Failure> {
    let bad = || Failure::Input(format!("error: --plot-modes '{text}': expected mode numbers, e.g. 1,2,5 or 1:6"));
    let mut out = Vec::new();
    for part in text.split(',') {
        let part = part.trim();
        match part.split_once(':') {
            Some((a, b)) => {
                let (a, b): (usize, usize) =
                    (a.trim().parse().map_err(|_| bad())?, b.trim().parse().map_err(|_| bad())?);
                if a == 0 || b < a || b - a >= MAX_PANELS {
                    return Err(bad());
                }
                out.extend(a..=b);
            }
            None => out.push(part.parse().ok().filter(|&k| k > 0).ok_or_else(bad)?),
        }
    }
    Ok(out)
}
