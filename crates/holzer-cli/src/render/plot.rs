//! Plots of the model analyses (the mode shapes are in `mode_plot.rs`): the forced order response, the engine torque over a cycle and time-domain traces, as SVG or PNG.
//!
//! Plotters clamps points outside the axis ranges instead of clipping them, so every line is clipped to the
//! plot area here before it is drawn.

use std::path::Path;

use holzer::Model;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::chart::{
    axes, axis_number, legend, legend_styled, line, line_key, palette, render, DrawResult, Figure, Frame, FONT,
};
use super::output::PlotKind;
use crate::render::table::order_label;
use crate::Failure;

/// The title of a picture: the model's, else what the picture shows.
pub(crate) fn title(model: &Model, otherwise: &str) -> String {
    model.title.clone().unwrap_or_else(|| otherwise.into())
}

struct OrderResponse<'a> {
    title: String,
    r: &'a holzer::forced::ForcedResponse,
    quantity: &'a str,
    at: &'a str,
}

/// Draws one quantity at one place against speed: the synthesis (half-range) and the significant orders
/// (at least 5 % of the synthesis' peak; at most 8, the largest).
pub fn order_response(
    model: &Model,
    r: &holzer::forced::ForcedResponse,
    quantity: &str,
    at: &str,
    path: &Path,
    kind: PlotKind,
) -> Result<(), Failure> {
    render(path, kind, &OrderResponse { title: title(model, "Forced response"), r, quantity, at })
}

impl Figure for OrderResponse<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        use holzer::forced::OrderKey;
        let (r, quantity, at) = (self.r, self.quantity, self.at);
        let synth = r.find(quantity, at, OrderKey::Synthesis).ok_or("no such series")?;
        // Stress in MPa reads better than Pa.
        let (scale, unit) = if synth.unit == "Pa" { (1e-6, "MPa") } else { (1.0, synth.unit) };
        let top = synth.values.iter().fold(0.0_f64, |a, &b| a.max(b)) * scale;
        let mut orders: Vec<(&holzer::forced::Series, f64)> = r
            .series
            .iter()
            .filter(|s| s.quantity == quantity && s.at == at && s.order != OrderKey::Synthesis)
            .map(|s| (s, s.values.iter().fold(0.0_f64, |a, &b| a.max(b)) * scale))
            .filter(|(_, m)| *m >= 0.05 * top)
            .collect();
        orders.sort_by(|a, b| b.1.total_cmp(&a.1));
        orders.truncate(8);
        let (x0, x1) = (r.speeds_rpm[0], *r.speeds_rpm.last().unwrap_or(&r.speeds_rpm[0]));
        let x1 = if x1 > x0 { x1 } else { x0 + 1.0 };
        let ymax = if top > 0.0 { top * 1.1 } else { 1.0 };
        let what = if quantity == "damper_power" { "mean power" } else { "amplitude (synthesis: half range)" };
        let caption = format!("{quantity} at '{at}': {}", self.title);
        let mut chart = Frame::titled(caption, 95).build(root, x0..x1, 0f64..ymax)?;
        axes(&mut chart, format!("speed of '{}', rpm", r.reference), format!("{quantity} {what}, {unit}"))
            .x_label_formatter(&|x| format!("{x:.0}"))
            .y_label_formatter(&|y| axis_number(*y, ymax))
            .draw()?;
        let pts = |s: &holzer::forced::Series| -> Vec<(f64, f64)> {
            r.speeds_rpm.iter().zip(&s.values).map(|(&n, &v)| (n, v * scale)).collect()
        };
        chart
            .draw_series(LineSeries::new(pts(synth), BLACK.stroke_width(3)))?
            .label(if quantity == "damper_power" { "total" } else { "synthesis" })
            .legend(line_key(BLACK.stroke_width(3)));
        for (k, (s, _)) in orders.iter().enumerate() {
            let label = match s.order {
                OrderKey::Order(q) => format!("order {}", order_label(q)),
                OrderKey::Synthesis => String::new(),
            };
            line(&mut chart, pts(s), palette(k), label)?;
        }
        legend(&mut chart, SeriesLabelPosition::UpperLeft)
    }
}

struct TorqueCurves<'a> {
    title: String,
    c: &'a holzer::excitation::TorqueCurves,
    speed_rpm: f64,
}

/// Draws the torque of every cylinder and the engine's total over one cycle.
pub fn torque_curves(
    model: &Model,
    c: &holzer::excitation::TorqueCurves,
    speed_rpm: f64,
    path: &Path,
    kind: PlotKind,
) -> Result<(), Failure> {
    render(path, kind, &TorqueCurves { title: title(model, "Engine torque"), c, speed_rpm })
}

impl Figure for TorqueCurves<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let c = self.c;
        let all = c.cylinders.iter().flatten().chain(&c.total);
        let (lo, hi) = all.fold((0.0_f64, 0.0_f64), |(a, b), &v| (a.min(v), b.max(v)));
        let pad = 0.05 * (hi - lo).max(1.0);
        let xmax = c.crank_angle_deg.last().copied().unwrap_or(720.0);
        let caption = format!("Engine torque at {} rpm: {}", self.speed_rpm, self.title);
        let mut chart = Frame::titled(caption, 85).build(root, 0f64..xmax, (lo - pad)..(hi + pad))?;
        axes(&mut chart, "crank angle from cylinder 1 firing TDC, deg", "torque, N m")
            .x_label_formatter(&|x| format!("{x:.0}"))
            .y_label_formatter(&|y| format!("{y:.0}"))
            .draw()?;
        let angles = || c.crank_angle_deg.iter().copied();
        for (j, cyl) in c.cylinders.iter().enumerate() {
            let colour = palette(j);
            chart
                .draw_series(LineSeries::new(angles().zip(cyl.iter().copied()), colour.stroke_width(1)))?
                .label(format!("cylinder {}", j + 1))
                .legend(line_key(colour.stroke_width(2)));
        }
        chart
            .draw_series(LineSeries::new(angles().zip(c.total.iter().copied()), BLACK.stroke_width(3)))?
            .label("engine total")
            .legend(line_key(BLACK.stroke_width(3)));
        legend(&mut chart, SeriesLabelPosition::UpperRight)
    }
}

/// What a trace plot shows besides one panel per quantity.
#[derive(Default)]
pub struct TracePlot {
    /// Pairs of series (indices into the traces) drawn together in a panel of their own, first.
    pub overlays: Vec<(usize, usize)>,
    /// Abscissa in crank-angle degrees (one per recorded time) instead of the time.
    pub crank_angle: Option<Vec<f64>>,
}

struct TracePanels<'a> {
    title: String,
    t: &'a holzer::transient::Traces,
    opts: &'a TracePlot,
}

/// Traces against time (or crank angle): the overlay panels, then one panel per quantity, four panels at most.
pub fn traces(
    model: &Model,
    t: &holzer::transient::Traces,
    path: &Path,
    kind: PlotKind,
    opts: &TracePlot,
) -> Result<(), Failure> {
    render(path, kind, &TracePanels { title: title(model, "Time-domain run"), t, opts })
}

impl TracePanels<'_> {
    /// The panels: (label of the y axis, series in it); units differ between quantities.
    fn panels(&self) -> Vec<(String, Vec<&holzer::transient::Trace>)> {
        let t = self.t;
        let mut panels: Vec<(String, Vec<&holzer::transient::Trace>)> = Vec::new();
        for &(a, b) in &self.opts.overlays {
            let (sa, sb) = (&t.series[a], &t.series[b]);
            panels.push((format!("{} and {}, {}", sa.quantity, sb.quantity, sa.unit), vec![sa, sb]));
        }
        let mut quantities: Vec<&str> = Vec::new();
        for s in &t.series {
            if !quantities.contains(&s.quantity) {
                quantities.push(s.quantity);
            }
        }
        for q in quantities {
            let series: Vec<_> = t.series.iter().filter(|s| s.quantity == q).take(8).collect();
            let unit = series.first().map_or("", |s| s.unit);
            panels.push((format!("{q}, {unit}"), series));
        }
        panels.truncate(4);
        panels
    }
}

impl Figure for TracePanels<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let panels = self.panels();
        let root = root.titled(&format!("Time-domain run: {}", self.title), (FONT, 24))?;
        let areas = root.split_evenly((panels.len().max(1), 1));
        let (xs, x_desc): (Vec<f64>, &str) = match &self.opts.crank_angle {
            Some(deg) => (deg.clone(), "crank angle, deg"),
            None => (self.t.time.iter().map(|x| x * 1e3).collect(), "time, ms"),
        };
        let (x0, x1) = xs.iter().fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
        let (x0, x1) = if x1 > x0 { (x0, x1) } else { (x0, x0 + 1e-9) };
        for (area, (label, series)) in areas.iter().zip(&panels) {
            let (lo, hi) = series
                .iter()
                .flat_map(|s| s.values.iter())
                .fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
            let pad = 0.05 * (hi - lo).abs().max(hi.abs().max(lo.abs()) * 1e-6).max(1e-12);
            let mut chart = Frame::panel(90).build(area, x0..x1, (lo - pad)..(hi + pad))?;
            axes(&mut chart, x_desc, label.as_str())
                .y_label_formatter(&|y| axis_number(*y, (hi - lo).abs().max(1e-300)))
                .label_style((FONT, 13))
                .axis_desc_style((FONT, 15))
                .draw()?;
            for (k, s) in series.iter().enumerate() {
                let pts: Vec<(f64, f64)> = xs.iter().copied().zip(s.values.iter().copied()).collect();
                line(&mut chart, pts, palette(k), format!("{}@{}", s.quantity, s.at))?;
            }
            legend_styled(&mut chart, SeriesLabelPosition::UpperRight, 13, 0.9)?;
        }
        Ok(())
    }
}
