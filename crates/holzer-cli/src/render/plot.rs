//! Plots of the model analyses (the mode shapes are in `mode_plot.rs`): the forced order response, the engine torque over a cycle and time-domain traces, as SVG or PNG.
//!
//! Plotters clamps points outside the axis ranges instead of clipping them, so every line is clipped to the
//! plot area here before it is drawn.

use std::path::Path;

use holzer::Model;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::chart::{
    axes, axis_number, axis_unit, legend, legend_styled, line, line_key, palette, px, quiet_corner, render, DrawResult,
    Figure, Frame, PlotAngle, FONT,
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
    angle: PlotAngle,
}

/// Draws one quantity at one place against speed: the synthesis (half-range) and the significant orders
/// (at least 5 % of the synthesis' peak; at most 8, the largest).
pub fn order_response(
    model: &Model,
    r: &holzer::forced::ForcedResponse,
    quantity: &str,
    at: &str,
    angle: PlotAngle,
    path: &Path,
    kind: PlotKind,
) -> Result<(), Failure> {
    render(path, kind, &OrderResponse { title: title(model, "Forced response"), r, quantity, at, angle })
}

impl Figure for OrderResponse<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        use holzer::forced::OrderKey;
        let (r, quantity, at) = (self.r, self.quantity, self.at);
        let synth = r.find(quantity, at, OrderKey::Synthesis).ok_or("no such series")?;
        let raw_top = synth.values.iter().fold(0.0_f64, |a, &b| a.max(b));
        let shown = axis_unit(synth.unit, raw_top, self.angle);
        let (scale, unit) = (shown.factor, shown.unit.as_str());
        let top = raw_top * scale;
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
            .draw_series(LineSeries::new(pts(synth), BLACK.stroke_width(px(3))))?
            .label(if quantity == "damper_power" { "total" } else { "synthesis" })
            .legend(line_key(BLACK.stroke_width(px(3))));
        for (k, (s, _)) in orders.iter().enumerate() {
            let label = match s.order {
                OrderKey::Order(q) => format!("order {}", order_label(q)),
                OrderKey::Synthesis => String::new(),
            };
            line(&mut chart, pts(s), palette(k), label)?;
        }
        let all: Vec<(f64, f64)> = orders.iter().flat_map(|(s, _)| pts(s)).chain(pts(synth)).collect();
        let corner = quiet_corner(&all, x0..x1, 0.0..ymax, 0.18, 0.05 + 0.035 * (orders.len() + 1) as f64);
        legend(&mut chart, corner)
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
        let shown = axis_unit("N m", lo.abs().max(hi.abs()), PlotAngle::Rad);
        let f = shown.factor;
        let (y0, y1) = ((lo - pad) * f, (hi + pad) * f);
        let mut chart = Frame::titled(caption, 85).build(root, 0f64..xmax, y0..y1)?;
        axes(&mut chart, "crank angle from cylinder 1 firing TDC, deg", format!("torque, {}", shown.unit))
            .x_label_formatter(&|x| format!("{x:.0}"))
            .y_label_formatter(&|y| axis_number(*y, (y1 - y0).abs()))
            .draw()?;
        let angles = || c.crank_angle_deg.iter().copied();
        let mut all = Vec::new();
        for (j, cyl) in c.cylinders.iter().enumerate() {
            let colour = palette(j);
            let pts: Vec<(f64, f64)> = angles().zip(cyl.iter().map(|v| v * f)).collect();
            all.extend_from_slice(&pts);
            chart
                .draw_series(LineSeries::new(pts, colour.stroke_width(px(1))))?
                .label(format!("cylinder {}", j + 1))
                .legend(line_key(colour.stroke_width(px(2))));
        }
        let total: Vec<(f64, f64)> = angles().zip(c.total.iter().map(|v| v * f)).collect();
        all.extend_from_slice(&total);
        chart
            .draw_series(LineSeries::new(total, BLACK.stroke_width(px(3))))?
            .label("engine total")
            .legend(line_key(BLACK.stroke_width(px(3))));
        let entries = c.cylinders.len() + 1;
        legend(&mut chart, quiet_corner(&all, 0.0..xmax, y0..y1, 0.16, 0.05 + 0.035 * entries as f64))
    }
}

/// What a trace plot shows besides one panel per quantity.
#[derive(Default)]
pub struct TracePlot {
    /// Pairs of series (indices into the traces) drawn together in a panel of their own, first.
    pub overlays: Vec<(usize, usize)>,
    /// Abscissa in crank-angle degrees (one per recorded time) instead of the time.
    pub crank_angle: Option<Vec<f64>>,
    /// Unit of angles and twists (speeds are drawn in rpm).
    pub angle: PlotAngle,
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
    /// The panels: (name of the y axis without its unit, series in it); units differ between quantities.
    fn panels(&self) -> Vec<(String, Vec<&holzer::transient::Trace>)> {
        let t = self.t;
        let mut panels: Vec<(String, Vec<&holzer::transient::Trace>)> = Vec::new();
        for &(a, b) in &self.opts.overlays {
            let (sa, sb) = (&t.series[a], &t.series[b]);
            panels.push((format!("{} and {}", sa.quantity, sb.quantity), vec![sa, sb]));
        }
        let mut quantities: Vec<&str> = Vec::new();
        for s in &t.series {
            if !quantities.contains(&s.quantity) {
                quantities.push(s.quantity);
            }
        }
        for q in quantities {
            let series: Vec<_> = t.series.iter().filter(|s| s.quantity == q).take(8).collect();
            panels.push((q.to_string(), series));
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
        let root = root.titled(&format!("Time-domain run: {}", self.title), (FONT, px(24)))?;
        let areas = root.split_evenly((panels.len().max(1), 1));
        let (xs, x_desc): (Vec<f64>, &str) = match &self.opts.crank_angle {
            Some(deg) => (deg.clone(), "crank angle, deg"),
            None => (self.t.time.iter().map(|x| x * 1e3).collect(), "time, ms"),
        };
        let (x0, x1) = xs.iter().fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
        let (x0, x1) = if x1 > x0 { (x0, x1) } else { (x0, x0 + 1e-9) };
        for (area, (name, series)) in areas.iter().zip(&panels) {
            let (lo, hi) = series
                .iter()
                .flat_map(|s| s.values.iter())
                .fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
            let shown = axis_unit(series.first().map_or("", |s| s.unit), lo.abs().max(hi.abs()), self.opts.angle);
            let (lo, hi) = (lo * shown.factor, hi * shown.factor);
            let pad = 0.05 * (hi - lo).abs().max(hi.abs().max(lo.abs()) * 1e-6).max(1e-12);
            let (y0, y1) = (lo - pad, hi + pad);
            let mut chart = Frame::panel(90).build(area, x0..x1, y0..y1)?;
            let label = format!("{name}, {}", shown.unit);
            axes(&mut chart, x_desc, label.as_str())
                .y_label_formatter(&|y| axis_number(*y, (hi - lo).abs().max(1e-300)))
                .label_style((FONT, px(13)))
                .axis_desc_style((FONT, px(15)))
                .draw()?;
            let mut all = Vec::new();
            for (k, s) in series.iter().enumerate() {
                let pts: Vec<(f64, f64)> = xs.iter().copied().zip(s.values.iter().map(|v| v * shown.factor)).collect();
                all.extend(pts.iter().step_by((pts.len() / 2000).max(1)).copied());
                line(&mut chart, pts, palette(k), format!("{}@{}", s.quantity, s.at))?;
            }
            let corner = quiet_corner(&all, x0..x1, y0..y1, 0.2, 0.12 + 0.12 * series.len() as f64);
            legend_styled(&mut chart, corner, 13, 0.9)?;
        }
        Ok(())
    }
}
