//! The main-bearing pictures: over a speed range the largest relative eccentricity per bearing against speed
//! (seed 002's Fig. 7); at one speed each journal's orbit inside its clearance circle and the polar diagrams of
//! its load in the block frame and relative to the journal.

use std::path::Path;

use holzer::bearings::BearingReport;
use holzer::Model;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::chart::{
    axes, axis_number, legend, line, palette, px, quiet_corner, render, DrawResult, Figure, Frame, FONT,
};
use super::output::PlotKind;
use super::plot::title;
use crate::Failure;

struct Eccentricity<'a> {
    title: String,
    r: &'a BearingReport,
}

struct Cycle<'a> {
    title: String,
    r: &'a BearingReport,
}

/// Draws `r`: against speed when it has several speeds, else the orbits and load diagrams at its speed.
pub fn bearings(model: &Model, r: &BearingReport, path: &Path, kind: PlotKind) -> Result<(), Failure> {
    let title = title(model, "Main bearings");
    if r.speeds_rpm.len() > 1 {
        render(path, kind, &Eccentricity { title, r })
    } else {
        render(path, kind, &Cycle { title, r })
    }
}

impl Figure for Eccentricity<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let r = self.r;
        let (x0, x1) = (r.speeds_rpm[0], r.speeds_rpm[r.speeds_rpm.len() - 1]);
        let lo = r.bearings.iter().flat_map(|b| b.max_relative_eccentricity.iter()).copied().fold(1.0, f64::min);
        let y0 = (lo - 0.05).max(0.0);
        let caption = format!("Largest relative eccentricity over the cycle: {}", self.title);
        let mut chart = Frame::titled(caption, 80).build(root, x0..x1, y0..1.0)?;
        axes(&mut chart, "crank speed, rpm", "max relative eccentricity 2e/(D - d), -")
            .x_label_formatter(&|x| format!("{x:.0}"))
            .y_label_formatter(&|y| axis_number(*y, 1.0 - y0))
            .draw()?;
        let mut all = Vec::new();
        for (k, b) in r.bearings.iter().enumerate() {
            let pts: Vec<(f64, f64)> =
                r.speeds_rpm.iter().copied().zip(b.max_relative_eccentricity.iter().copied()).collect();
            all.extend_from_slice(&pts);
            line(&mut chart, pts, palette(k), b.name.clone())?;
        }
        legend(&mut chart, quiet_corner(&all, x0..x1, y0..1.0, 0.12, 0.05 + 0.035 * r.bearings.len() as f64))
    }
}

impl Figure for Cycle<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let r = self.r;
        let caption = format!("Main bearings at {} rpm: {}", r.speeds_rpm[0], self.title);
        let root = root.titled(&caption, (FONT, px(24)))?;
        let (left, right) = root.split_horizontally(root.dim_in_pixel().0 / 2);
        // Orbits in units of the clearance, inside the unit circle, on a square plot (the label areas differ
        // by the y labels' 60 px and the x labels' 45 px).
        let (w, h) = left.dim_in_pixel();
        let side = w.min(h + px(15));
        let (left, _) = left.split_horizontally(side);
        let mut chart = Frame::panel(60).build(&left, -1.05..1.05, -1.05..1.05)?;
        axes(&mut chart, "journal centre x / C (along the cylinder axis)", "y / C")
            .y_label_formatter(&|y| format!("{y:.1}"))
            .x_label_formatter(&|x| format!("{x:.1}"))
            .draw()?;
        let circle: Vec<(f64, f64)> = (0..=360).map(|i| (i as f64).to_radians()).map(|t| (t.cos(), t.sin())).collect();
        chart.draw_series(LineSeries::new(circle, BLACK.stroke_width(px(1))))?;
        for (k, b) in r.bearings.iter().enumerate() {
            let Some(c) = b.cycle.as_ref().and_then(|c| c.first()) else { continue };
            let pts: Vec<(f64, f64)> = c.orbit_x.iter().copied().zip(c.orbit_y.iter().copied()).collect();
            line(&mut chart, pts, palette(k), format!("{} orbit", b.name))?;
        }
        legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
        // Polar load diagrams, kN: in the block frame above, relative to the journal below.
        let top = r
            .bearings
            .iter()
            .filter_map(|b| b.cycle.as_ref().and_then(|c| c.first()))
            .flat_map(|c| c.load_x_n.iter().zip(&c.load_y_n).map(|(x, y)| x.hypot(*y) / 1e3))
            .fold(1e-9, f64::max)
            * 1.05;
        let (upper, lower) = right.split_vertically(right.dim_in_pixel().1 / 2);
        let block = |c: &holzer::bearings::BearingCycle| (c.load_x_n.clone(), c.load_y_n.clone());
        let journal = |c: &holzer::bearings::BearingCycle| (c.journal_load_x_n.clone(), c.journal_load_y_n.clone());
        polar(&upper, r, top, ("load x, kN (block, toward the head)", "load y, kN"), &block)?;
        polar(&lower, r, top, ("load x, kN (on the journal)", "load y, kN"), &journal)
    }
}

/// One polar load diagram of every bearing's cycle, its two components chosen by `parts`.
fn polar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    r: &BearingReport,
    top: f64,
    (x_label, y_label): (&str, &str),
    parts: &dyn Fn(&holzer::bearings::BearingCycle) -> (Vec<f64>, Vec<f64>),
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let mut chart = Frame::panel(70).build(area, -top..top, -top..top)?;
    axes(&mut chart, x_label, y_label)
        .x_label_formatter(&|x| axis_number(*x, top))
        .y_label_formatter(&|y| axis_number(*y, top))
        .draw()?;
    for (k, b) in r.bearings.iter().enumerate() {
        let Some(c) = b.cycle.as_ref().and_then(|c| c.first()) else { continue };
        let (x, y) = parts(c);
        let pts: Vec<(f64, f64)> = x.iter().zip(&y).map(|(x, y)| (x / 1e3, y / 1e3)).collect();
        line(&mut chart, pts, palette(k), format!("{} load", b.name))?;
    }
    legend(&mut chart, SeriesLabelPosition::UpperLeft)
}
