//! The Campbell diagram: mode lines, the order lines of every source (the engine's major orders solid,
//! its minor orders dashed, each `[[excitation]]` in a colour of its own), the speed range and the
//! crossings.

use std::path::Path;

use holzer::campbell::{Campbell, OrderSource};
use holzer::Model;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::chart::{
    axes, legend, line, line_key, palette, px, pxi, quiet_corner, render, DrawResult, Figure, Frame, Plane, FONT,
};
use super::output::PlotKind;
use super::plot::title;
use crate::render::table::order_label;
use crate::Failure;

struct CampbellDiagram<'a> {
    title: String,
    c: &'a Campbell,
}

/// Draws the Campbell diagram into `path`.
pub fn campbell(model: &Model, c: &Campbell, path: &Path, kind: PlotKind) -> Result<(), Failure> {
    render(path, kind, &CampbellDiagram { title: title(model, "Campbell diagram"), c })
}

/// How one group of order lines is drawn and named in the legend.
struct Group {
    label: String,
    colour: RGBColor,
    dashed: bool,
    /// Label every line (else whole orders only, so that dense half orders stay readable).
    label_all: bool,
    orders: Vec<f64>,
}

/// The order lines grouped by source; an engine's (or an explicit list's) orders split into major and
/// minor, since a major order is the one every cylinder excites in phase.
fn groups(sources: &[OrderSource]) -> Vec<Group> {
    let mut out: Vec<Group> = Vec::new();
    let mut colours = 0;
    let dense = sources.len() > 12;
    for o in sources {
        let (label, dashed) = match o.major {
            Some(true) => (format!("{} orders, major", short(&o.source)), false),
            Some(false) => (format!("{} orders, minor", short(&o.source)), true),
            None => (name(&o.source), false),
        };
        if let Some(g) = out.iter_mut().find(|g| g.label == label) {
            g.orders.push(o.order);
            continue;
        }
        let engine_like = o.major.is_some() || o.source == "orders";
        let colour = if engine_like {
            RGBColor(90, 90, 90)
        } else {
            colours += 1;
            // From the end of the palette, away from the first mode lines' colours.
            palette(8 - colours % 8)
        };
        let label_all = !dense || !engine_like;
        out.push(Group { label, colour, dashed, label_all, orders: vec![o.order] });
    }
    out
}

/// "engine" or "orders" as the start of a legend label.
fn short(source: &str) -> &str {
    if source == "orders" {
        "listed"
    } else {
        source
    }
}

/// The legend label of a line group that has no major/minor split.
fn name(source: &str) -> String {
    match source {
        "orders" => "orders".into(),
        "engine" => "engine orders".into(),
        s => s.into(),
    }
}

impl CampbellDiagram<'_> {
    /// One group's lines f = q n / 60, clipped to the plot, each labelled with its order at its end.
    fn draw_group<'a, DB: DrawingBackend + 'a>(
        &self,
        chart: &mut Plane<'a, DB>,
        g: &Group,
        (xmax, ymax): (f64, f64),
    ) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let style = g.colour.mix(if g.dashed { 0.45 } else { 0.6 }).stroke_width(px(if g.dashed { 1 } else { 2 }));
        for (k, &q) in g.orders.iter().enumerate() {
            let x_end = xmax.min(60.0 * ymax / q);
            let end = (x_end, q * x_end / 60.0);
            let series = if g.dashed {
                chart.draw_series(DashedLineSeries::new([(0.0, 0.0), end], px(6), px(4), style))?
            } else {
                chart.draw_series(LineSeries::new([(0.0, 0.0), end], style))?
            };
            if k == 0 {
                series.label(g.label.as_str()).legend(line_key(style));
            }
            if g.label_all || q.fract() == 0.0 {
                let text = order_label(q);
                // A line that ends at the right edge needs its label inside the plot (~0.6 % of the
                // width per character at 13 px).
                let width = if x_end < xmax { 0.012 } else { 0.012 + 0.006 * text.len() as f64 };
                let pos = (end.0 - xmax * width, (end.1 - ymax * 0.035).max(ymax * 0.01));
                let font = (FONT, px(13)).into_font().color(&g.colour.mix(0.9));
                chart.draw_series([Text::new(text, pos, font)])?;
            }
        }
        Ok(())
    }
}

impl Figure for CampbellDiagram<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let c = self.c;
        let xmax = c.speed_max_rpm * 1.08;
        let top_crossing = c.critical_speeds.iter().map(|k| k.frequency_hz).fold(0.0, f64::max);
        let first_mode = c.modes.first().map_or(100.0, |m| m.frequency_hz);
        let qmax = c.orders.iter().copied().fold(0.0, f64::max);
        let ymax =
            if top_crossing > 0.0 { top_crossing * 1.2 } else { (first_mode * 1.2).min(qmax * xmax / 60.0).max(1.0) };
        let mut chart = Frame::titled(format!("Campbell diagram: {}", self.title), 75).caption_size(26).build(
            root,
            0f64..xmax,
            0f64..ymax,
        )?;
        axes(&mut chart, format!("speed of '{}', rpm", c.reference), "frequency, Hz")
            .x_label_formatter(&|x| format!("{x:.0}"))
            .y_label_formatter(&|y| format!("{y:.0}"))
            .draw()?;
        let band = RGBColor(120, 170, 230).mix(0.15);
        chart
            .draw_series([Rectangle::new([(c.speed_min_rpm, 0.0), (c.speed_max_rpm, ymax)], band.filled())])?
            .label(format!("speed range {}..{} rpm", c.speed_min_rpm, c.speed_max_rpm))
            .legend(move |(x, y)| Rectangle::new([(x, y - pxi(6)), (x + pxi(20), y + pxi(6))], band.filled()));
        for g in groups(&c.order_sources) {
            self.draw_group(&mut chart, &g, (xmax, ymax))?;
        }
        for (k, m) in c.modes.iter().filter(|m| m.frequency_hz <= ymax).enumerate() {
            let label = format!("mode {}: {:.2} Hz", m.number, m.frequency_hz);
            match &m.frequencies_hz {
                // A speed-dependent line, drawn where it is tracked.
                Some(f) => {
                    let pts = c.speeds_rpm.iter().zip(f).filter_map(|(&n, f)| f.map(|f| (n, f.min(ymax))));
                    line(&mut chart, pts, palette(k), label)?
                }
                None => line(&mut chart, [(0.0, m.frequency_hz), (xmax, m.frequency_hz)], palette(k), label)?,
            }
        }
        let red = RGBColor(200, 0, 0);
        chart
            .draw_series(
                c.critical_speeds
                    .iter()
                    .map(|k| Circle::new((k.speed_rpm, k.frequency_hz), px(5), red.stroke_width(px(2)))),
            )?
            .label("critical speeds")
            .legend(move |(x, y)| Circle::new((x + pxi(10), y), px(5), red.stroke_width(px(2))));
        // The legend where the fewest order and mode lines run.
        let mut pts: Vec<(f64, f64)> = Vec::new();
        for &q in &c.orders {
            let x_end = xmax.min(60.0 * ymax / q);
            pts.extend((0..=40).map(|i| {
                let x = x_end * i as f64 / 40.0;
                (x, q * x / 60.0)
            }));
        }
        for m in c.modes.iter().filter(|m| m.frequency_hz <= ymax) {
            pts.extend((0..=40).map(|i| (xmax * i as f64 / 40.0, m.frequency_hz)));
        }
        let entries = 2 + c.modes.len() + 4;
        let corner = quiet_corner(&pts, 0.0..xmax, 0.0..ymax, 0.25, (0.05 + 0.03 * entries as f64).min(0.9));
        legend(&mut chart, corner)
    }
}
