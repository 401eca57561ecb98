//! `holzer study --plot`: per output (the peaks, then the lowest elastic natural frequencies) a histogram
//! over the variants and a scatter against the parameter it follows most (by rank correlation).

use std::path::Path;

use holzer::variants::{rank_correlation, DesignStudy};
use plotters::coord::Shift;
use plotters::prelude::*;

use super::chart::{axes, axis_number, palette, px, render, DrawResult, Figure, Frame};
use super::output::PlotKind;
use crate::Failure;

/// Outputs drawn at most (rows of panels).
const MAX_OUTPUTS: usize = 6;
/// Bins of each histogram.
const BINS: usize = 20;

/// One output: its name and its values over the variants that ran.
struct Column {
    name: String,
    /// (index into the rows, value).
    values: Vec<(usize, f64)>,
}

struct Panels<'a> {
    study: &'a DesignStudy,
    columns: Vec<Column>,
}

/// Draws the study to `path`.
///
/// # Errors
/// An input error when no variant ran (nothing to draw); a run error when the file cannot be written.
pub fn study(study: &DesignStudy, path: &Path, kind: PlotKind) -> Result<(), Failure> {
    let ok = |r: &holzer::variants::VariantRow| r.error.is_none();
    let mut columns: Vec<Column> = Vec::new();
    for (j, p) in study.peaks.iter().enumerate() {
        let values =
            study.rows.iter().enumerate().filter(|(_, r)| ok(r)).filter_map(|(i, r)| Some((i, r.peaks.get(j)?.0)));
        columns.push(Column { name: format!("peak {p}"), values: values.collect() });
    }
    let modes = study.rows.iter().map(|r| r.modes_hz.len()).max().unwrap_or(0);
    for k in 0..modes {
        let values: Vec<(usize, f64)> = (study.rows.iter().enumerate())
            .filter(|(_, r)| ok(r))
            .filter_map(|(i, r)| Some((i, *r.modes_hz.get(k)?)))
            .collect();
        // Rigid-body modes are 0 Hz in every variant: nothing to show.
        if values.iter().any(|&(_, v)| v > 0.0) {
            columns.push(Column { name: format!("mode{k}_hz"), values });
        }
    }
    columns.retain(|c| !c.values.is_empty());
    columns.truncate(MAX_OUTPUTS);
    if columns.is_empty() {
        return Err(Failure::Input("error: --plot: no variant ran, nothing to draw".into()));
    }
    render(path, kind, &Panels { study, columns })
}

/// The range of `v` widened where it is a single value, so that an axis can be drawn.
fn span(v: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = v.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)));
    if hi > lo {
        (lo, hi)
    } else {
        let pad = 0.01 * lo.abs().max(1e-12);
        (lo - pad, hi + pad)
    }
}

impl Figure for Panels<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let s = self.study;
        let rows = root.split_evenly((self.columns.len(), 2));
        for (c, pair) in self.columns.iter().zip(rows.chunks(2)) {
            let colour = palette(0);
            let (lo, hi) = span(c.values.iter().map(|v| v.1));
            let width = (hi - lo) / BINS as f64;
            let mut counts = [0usize; BINS];
            for &(_, v) in &c.values {
                counts[(((v - lo) / width) as usize).min(BINS - 1)] += 1;
            }
            let top = *counts.iter().max().unwrap_or(&1) as f64 * 1.1;
            let mut chart = Frame::panel(70).build(&pair[0], lo..hi, 0.0..top)?;
            axes(&mut chart, c.name.as_str(), "variants")
                .x_labels(5)
                .x_label_formatter(&|x| axis_number(*x, hi.abs().max(lo.abs())))
                .y_labels(4)
                .y_label_formatter(&|y| format!("{y:.0}"))
                .draw()?;
            chart.draw_series(counts.iter().enumerate().map(|(b, &n)| {
                let x0 = lo + b as f64 * width;
                Rectangle::new([(x0, 0.0), (x0 + width, n as f64)], colour.mix(0.6).filled())
            }))?;
            // Against the parameter the output follows most (|Spearman| largest).
            let y: Vec<f64> = c.values.iter().map(|v| v.1).collect();
            let best = (0..s.parameters.len())
                .map(|j| {
                    (j, rank_correlation(&c.values.iter().map(|&(i, _)| s.rows[i].values[j]).collect::<Vec<_>>(), &y))
                })
                .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()));
            let Some((j, r)) = best else { continue };
            let x: Vec<f64> = c.values.iter().map(|&(i, _)| s.rows[i].values[j]).collect();
            let (xlo, xhi) = span(x.iter().copied());
            let mut chart = Frame::panel(90).build(&pair[1], xlo..xhi, lo..hi)?;
            axes(
                &mut chart,
                format!("{}, {} (rank correlation {r:+.2})", s.parameters[j], s.units[j]),
                c.name.as_str(),
            )
            .x_labels(5)
            .x_label_formatter(&|v| axis_number(*v, xhi.abs().max(xlo.abs())))
            .y_labels(4)
            .y_label_formatter(&|v| axis_number(*v, hi.abs().max(lo.abs())))
            .draw()?;
            chart.draw_series(x.iter().zip(&y).map(|(&a, &b)| Circle::new((a, b), px(2), colour.filled())))?;
        }
        Ok(())
    }
}
