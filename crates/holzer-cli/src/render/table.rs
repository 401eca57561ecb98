//! Plain-text tables with aligned columns, and the heading that names the model.

use holzer::{Model, System};

/// A table: header and rows of cells; numbers right-aligned, text left-aligned.
pub struct Table {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Table {
    /// A table with these column headings.
    pub fn new<S: Into<String>>(header: impl IntoIterator<Item = S>) -> Table {
        Table { header: header.into_iter().map(Into::into).collect(), rows: Vec::new() }
    }

    /// Appends a row.
    pub fn row<S: Into<String>>(&mut self, cells: impl IntoIterator<Item = S>) {
        self.rows.push(cells.into_iter().map(Into::into).collect());
    }

    /// Renders with two spaces between columns.
    pub fn render(&self) -> String {
        let ncol = self.header.len();
        let mut width: Vec<usize> = self.header.iter().map(|h| h.chars().count()).collect();
        for r in &self.rows {
            for (i, c) in r.iter().enumerate().take(ncol) {
                width[i] = width[i].max(c.chars().count());
            }
        }
        let numeric = |c: &str| c.parse::<f64>().is_ok() || c.ends_with('%') || c == "-";
        let line = |cells: &[String], out: &mut String| {
            let mut parts = Vec::new();
            for (i, w) in width.iter().enumerate() {
                let c = cells.get(i).map(String::as_str).unwrap_or("");
                let pad = w - c.chars().count();
                parts.push(if numeric(c) {
                    format!("{}{c}", " ".repeat(pad))
                } else {
                    format!("{c}{}", " ".repeat(pad))
                });
            }
            out.push_str(parts.join("  ").trim_end());
            out.push('\n');
        };
        let mut out = String::new();
        line(&self.header, &mut out);
        let total: usize = width.iter().sum::<usize>() + 2 * ncol.saturating_sub(1);
        out.push_str(&"-".repeat(total));
        out.push('\n');
        for r in &self.rows {
            line(r, &mut out);
        }
        out
    }
}

/// A number with `digits` significant digits, without exponent for everyday magnitudes.
pub fn sig(x: f64, digits: usize) -> String {
    if x == 0.0 {
        return "0".into();
    }
    let mag = x.abs().log10().floor() as i32;
    if !(-4..=8).contains(&mag) {
        return format!("{:.*e}", digits.saturating_sub(1), x);
    }
    let decimals = (digits as i32 - 1 - mag).max(0) as usize;
    format!("{x:.decimals$}")
}

/// An order for people: at most 6 decimals, trailing zeros removed (8/7 reads 1.142857).
pub fn order_label(q: f64) -> String {
    let s = format!("{q:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}

/// What people call a mode: "mode 1" for the first elastic mode in every model (its `number`), "rigid
/// body" for a rigid-body mode (numbered from 1 when the model has several).
pub fn mode_name(modes: &holzer::modal::Modes, m: &holzer::modal::Mode) -> String {
    if !m.rigid_body {
        return format!("mode {}", m.number);
    }
    let rigid = modes.modes.iter().filter(|x| x.rigid_body).count();
    if rigid > 1 {
        format!("rigid body {}", m.index + 1)
    } else {
        "rigid body".into()
    }
}

/// A header line naming the model.
pub fn header(model: &Model, system: &System, file: &std::path::Path) -> String {
    let title = model.title.as_deref().unwrap_or("(untitled)");
    let shape = if system.topology.chain.is_some() {
        "chain"
    } else if system.topology.is_tree {
        "tree"
    } else {
        "with loops"
    };
    format!(
        "{title}\n{}: {} nodes, {} DOF ({shape}), reference '{}'\n",
        file.display(),
        system.nodes.len(),
        system.dofs(),
        system.nodes[system.reference].name
    )
}
