//! `holzer tune --plot`: the objective against speed, as modelled and with the damper found.

use std::path::Path;

use holzer::tune::TuneResult;
use holzer::Model;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::chart::{
    axes, axis_number, axis_unit, legend, line, palette, quiet_corner, render, DrawResult, Figure, Frame, PlotAngle,
};
use super::output::PlotKind;
use crate::Failure;

struct TunePlot<'a> {
    title: String,
    r: &'a TuneResult,
    angle: PlotAngle,
}

/// Draws the objective before and after against the reference speed.
pub fn tune(model: &Model, r: &TuneResult, angle: PlotAngle, path: &Path, kind: PlotKind) -> Result<(), Failure> {
    let title = super::plot::title(model, "Damper design");
    render(path, kind, &TunePlot { title, r, angle })
}

impl Figure for TunePlot<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let r = self.r;
        let top = r.before_values.iter().chain(&r.after_values).fold(0.0_f64, |m, v| m.max(*v));
        let shown = axis_unit(r.unit, top, self.angle);
        let f = shown.factor;
        let (x0, x1) = (r.speeds_rpm.first().copied().unwrap_or(0.0), r.speeds_rpm.last().copied().unwrap_or(1.0));
        let (x0, x1) = if x1 > x0 { (x0, x1) } else { (x0 - 1.0, x0 + 1.0) };
        let y1 = (top * f * 1.08).max(f64::MIN_POSITIVE);
        let caption = format!("{}: damper '{}', {} (synthesis)", self.title, r.damper, r.objective);
        let mut chart = Frame::titled(caption, 85).build(root, x0..x1, 0.0..y1)?;
        axes(&mut chart, "speed, rpm", format!("{}, {}", r.objective, shown.unit))
            .x_label_formatter(&|x| format!("{x:.0}"))
            .y_label_formatter(&|y| axis_number(*y, y1))
            .draw()?;
        let mut all = Vec::new();
        for (k, (values, label)) in
            [(&r.before_values, "as modelled"), (&r.after_values, "tuned")].into_iter().enumerate()
        {
            let colour = palette(k);
            let pts: Vec<(f64, f64)> = r.speeds_rpm.iter().zip(values.iter()).map(|(n, v)| (*n, v * f)).collect();
            all.extend_from_slice(&pts);
            line(&mut chart, pts, colour, label)?;
        }
        legend(&mut chart, quiet_corner(&all, x0..x1, 0.0..y1, 0.16, 0.12))
    }
}
