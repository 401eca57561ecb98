//! `holzer compare --plot`: measured order responses (points) over the model's (lines), one panel per
//! signal, each order in its own colour.

use std::path::Path;

use holzer::forced::compare::OrderComparison;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::chart::{axes, axis_number, legend, line, palette, px, render, DrawResult, Figure, Frame};
use super::output::PlotKind;
use crate::render::table::order_label;
use crate::Failure;

struct Overlay<'a>(&'a [OrderComparison]);

/// Draws `orders` to `path`.
pub fn orders(orders: &[OrderComparison], path: &Path, kind: PlotKind) -> Result<(), Failure> {
    render(path, kind, &Overlay(orders))
}

impl Figure for Overlay<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let mut signals: Vec<&str> = Vec::new();
        for o in self.0 {
            if !signals.contains(&o.signal.as_str()) {
                signals.push(&o.signal);
            }
        }
        let panels = root.split_evenly((signals.len(), 1));
        for (signal, area) in signals.iter().zip(&panels) {
            let these: Vec<&OrderComparison> = self.0.iter().filter(|o| o.signal == *signal).collect();
            let speeds = these.iter().flat_map(|o| o.speeds_rpm.iter().copied());
            let (lo, hi) = speeds.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
            // Points at one steady speed (a few windows of a run at constant speed): a 10 % wide axis.
            let (lo, hi) = if hi - lo > 0.01 * hi.abs() { (lo, hi) } else { (0.95 * lo - 1.0, 1.05 * hi + 1.0) };
            let top = these.iter().map(|o| o.measured_peak.max(o.model_peak)).fold(0.0_f64, f64::max);
            let ymax = if top > 0.0 { 1.1 * top } else { 1.0 };
            let caption = format!("{signal}: measured (points) and model (lines)");
            let mut chart = Frame::titled(caption, 90).build(area, lo..hi, 0f64..ymax)?;
            axes(&mut chart, "speed, rpm", format!("amplitude, {}", these[0].unit))
                .x_label_formatter(&|x| format!("{x:.0}"))
                .y_label_formatter(&|y| axis_number(*y, ymax))
                .draw()?;
            for (k, o) in these.iter().enumerate() {
                let colour = palette(k);
                let pts = o.speeds_rpm.iter().copied().zip(o.model.iter().copied());
                line(&mut chart, pts, colour, format!("order {}: model", order_label(o.order)))?;
                chart
                    .draw_series(
                        o.speeds_rpm
                            .iter()
                            .zip(&o.measured)
                            .map(|(&n, &v)| Circle::new((n, v), px(3), colour.stroke_width(px(1)))),
                    )?
                    .label(format!("order {}: measured", order_label(o.order)))
                    .legend(move |(x, y)| Circle::new((x + 10, y), px(3), colour.stroke_width(px(1))));
            }
            legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
        }
        Ok(())
    }
}
