//! Plots of signal analyses: the speed-order colour map, order tracking, the order spectrum, and the
//! reconstructed engine torque.

use std::path::Path;

use holzer::signal::{OrderTracking, Reconstruction, Spectrum, SpeedOrderMap};
use plotters::coord::Shift;
use plotters::prelude::*;

use super::chart::{axes, axis_number, legend, line, palette, px, render, DrawResult, Figure, Frame, FONT};
use super::output::PlotKind;
use crate::render::table::order_label;
use crate::Failure;

/// A perceptually ordered colour scale (viridis anchors), t in [0, 1].
fn viridis(t: f64) -> RGBColor {
    const ANCHORS: [(u8, u8, u8); 6] =
        [(68, 1, 84), (65, 68, 135), (42, 120, 142), (34, 168, 132), (122, 209, 81), (253, 231, 37)];
    let t = t.clamp(0.0, 1.0) * (ANCHORS.len() - 1) as f64;
    let i = (t.floor() as usize).min(ANCHORS.len() - 2);
    let f = t - i as f64;
    let (a, b) = (ANCHORS[i], ANCHORS[i + 1]);
    let mix = |x: u8, y: u8| (x as f64 + f * (y as f64 - x as f64)).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

struct MapFigure<'a> {
    map: &'a SpeedOrderMap,
    signal: &'a str,
}

/// The speed-order colour map: amplitude of every order (vertical) in every speed bin (horizontal).
pub fn speed_order_map(map: &SpeedOrderMap, signal: &str, path: &Path, kind: PlotKind) -> Result<(), Failure> {
    render(path, kind, &MapFigure { map, signal })
}

impl Figure for MapFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let map = self.map;
        let (w, _) = root.dim_in_pixel();
        let (left, right) = root.split_horizontally(w.saturating_sub(px(150)));
        let top = map.amplitude.iter().flatten().flatten().copied().fold(0.0_f64, f64::max);
        let scale = if top > 0.0 { top } else { 1.0 };
        let res = if map.orders.len() > 1 {
            map.orders[1] - map.orders[0]
        } else {
            map.orders.first().copied().unwrap_or(1.0)
        };
        let half = 0.5 * map.bin_width_rpm;
        let x0 = map.speed_rpm.first().copied().unwrap_or(0.0) - half;
        let x1 = map.speed_rpm.last().copied().unwrap_or(1.0) + half;
        let qmax = map.orders.last().copied().unwrap_or(1.0) + 0.5 * res;
        let caption = format!("Speed-order map of {}", self.signal);
        let mut chart = Frame::titled(caption, 70).build(&left, x0..x1, (0.5 * res)..qmax)?;
        axes(&mut chart, "speed (mean of the window), rpm", "order (per revolution)")
            .x_label_formatter(&|x| format!("{x:.0}"))
            .y_label_formatter(&|y| order_label(*y))
            .disable_mesh()
            .draw()?;
        let cells = map.speed_rpm.iter().zip(&map.amplitude).flat_map(|(&n, row)| {
            map.orders.iter().zip(row).filter_map(move |(&q, a)| {
                a.map(|a| {
                    Rectangle::new([(n - half, q - 0.5 * res), (n + half, q + 0.5 * res)], viridis(a / scale).filled())
                })
            })
        });
        chart.draw_series(cells)?;
        colour_bar(&right, scale)
    }
}

/// The map's colour scale, beside it.
fn colour_bar<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, scale: f64) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let mut bar = ChartBuilder::on(area)
        .margin_top(px(60))
        .margin_bottom(px(70))
        .margin_right(px(16))
        .y_label_area_size(px(80))
        .build_cartesian_2d(0f64..1f64, 0f64..scale)?;
    bar.configure_mesh()
        .disable_x_axis()
        .disable_mesh()
        .y_desc("amplitude")
        .y_label_formatter(&|y| axis_number(*y, scale))
        .label_style((FONT, px(13)))
        .axis_desc_style((FONT, px(15)))
        .axis_style(BLACK.stroke_width(px(1)))
        .set_all_tick_mark_size(px(5))
        .draw()?;
    let steps = 100;
    bar.draw_series((0..steps).map(|i| {
        let (a, b) = (scale * i as f64 / steps as f64, scale * (i + 1) as f64 / steps as f64);
        Rectangle::new([(0.0, a), (1.0, b)], viridis((i as f64 + 0.5) / steps as f64).filled())
    }))?;
    Ok(())
}

struct TrackingFigure<'a> {
    t: &'a OrderTracking,
    signal: &'a str,
}

/// The tracked orders' amplitude against the windows' speed.
pub fn tracking(t: &OrderTracking, signal: &str, path: &Path, kind: PlotKind) -> Result<(), Failure> {
    render(path, kind, &TrackingFigure { t, signal })
}

impl Figure for TrackingFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let t = self.t;
        let (lo, hi) = t.speed_rpm.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
        let (lo, hi) = if hi > lo { (lo, hi) } else { (lo - 1.0, lo + 1.0) };
        let top = t.tracks.iter().flat_map(|k| k.amplitude.iter()).copied().fold(0.0_f64, f64::max);
        let ymax = if top > 0.0 { 1.1 * top } else { 1.0 };
        let caption = format!("Order tracking of {}", self.signal);
        let mut chart = Frame::titled(caption, 90).build(root, lo..hi, 0f64..ymax)?;
        axes(&mut chart, "speed (mean of the window), rpm", format!("amplitude{}", unit_of(self.signal)))
            .x_label_formatter(&|x| format!("{x:.0}"))
            .y_label_formatter(&|y| axis_number(*y, ymax))
            .draw()?;
        for (k, track) in t.tracks.iter().enumerate() {
            let pts = t.speed_rpm.iter().copied().zip(track.amplitude.iter().copied());
            line(&mut chart, pts, palette(k), format!("order {}", order_label(track.order)))?;
        }
        legend(&mut chart, SeriesLabelPosition::UpperLeft)
    }
}

struct SpectrumFigure<'a> {
    s: &'a Spectrum,
    signal: &'a str,
}

/// The order spectrum: one bar per order.
pub fn spectrum(s: &Spectrum, signal: &str, path: &Path, kind: PlotKind) -> Result<(), Failure> {
    render(path, kind, &SpectrumFigure { s, signal })
}

impl Figure for SpectrumFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let s = self.s;
        let top = s.amplitude.iter().copied().fold(0.0_f64, f64::max);
        let ymax = if top > 0.0 { 1.1 * top } else { 1.0 };
        let res = if s.orders.len() > 1 { s.orders[1] - s.orders[0] } else { 1.0 };
        let qmax = s.orders.last().copied().unwrap_or(1.0) + res;
        let caption =
            format!("Order spectrum of {} (mean {})", self.signal, axis_number(s.mean, s.mean.abs().max(1e-300)));
        let mut chart = Frame::titled(caption, 90).build(root, 0f64..qmax, 0f64..ymax)?;
        axes(&mut chart, "order (per revolution)", format!("amplitude (coherent average){}", unit_of(self.signal)))
            .x_label_formatter(&|x| order_label(*x))
            .y_label_formatter(&|y| axis_number(*y, ymax))
            .draw()?;
        let c = palette(0);
        chart.draw_series(
            s.orders
                .iter()
                .zip(&s.amplitude)
                .map(|(&q, &a)| Rectangle::new([(q - 0.3 * res, 0.0), (q + 0.3 * res, a)], c.filled())),
        )?;
        Ok(())
    }
}

struct ReconstructionFigure<'a>(&'a Reconstruction);

/// The reconstructed engine torque and the measured shaft torque against time.
pub fn reconstruction(r: &Reconstruction, path: &Path, kind: PlotKind) -> Result<(), Failure> {
    render(path, kind, &ReconstructionFigure(r))
}

impl Figure for ReconstructionFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let r = self.0;
        let (lo, hi) = r
            .engine_torque
            .iter()
            .chain(&r.shaft_torque)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
        let pad = 0.05 * (hi - lo).max(1e-9);
        let (t0, t1) = (r.time[0] * 1e3, r.time[r.time.len() - 1] * 1e3);
        let caption = format!("Engine torque reconstructed from shaft '{}'", r.side.element);
        let mut chart = Frame::titled(caption, 90).build(root, t0..t1.max(t0 + 1e-9), (lo - pad)..(hi + pad))?;
        axes(&mut chart, "time, ms", "torque, N m").y_label_formatter(&|y| axis_number(*y, hi - lo)).draw()?;
        let ms: Vec<f64> = r.time.iter().map(|t| t * 1e3).collect();
        let curves =
            [("shaft torque (measured)", &r.shaft_torque), ("engine torque (reconstructed)", &r.engine_torque)];
        for (k, (label, values)) in curves.into_iter().enumerate() {
            line(&mut chart, ms.iter().copied().zip(values.iter().copied()), palette(k), label)?;
        }
        legend(&mut chart, SeriesLabelPosition::UpperRight)
    }
}

/// `, <unit>` of a signal named `quantity@place` as holzer writes it (`torque@coupling`: N m), or nothing for
/// a column of another name (its unit is the file's).
fn unit_of(signal: &str) -> String {
    let quantity = signal.split('@').next().unwrap_or("");
    holzer::places::Quantity::parse(quantity).map_or(String::new(), |q| format!(", {}", q.unit()))
}
