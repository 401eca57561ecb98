//! Plots: mode shapes along the driveline and the Campbell diagram, as SVG or PNG.
//!
//! The font (DejaVu Sans, bundled) is registered once, so PNG text does not depend on system fonts.
//! Plotters clamps points outside the axis ranges instead of clipping them, so every line is clipped to the
//! plot area here before it is drawn.

use std::path::Path;
use std::sync::Once;

use holzer::campbell::Campbell;
use holzer::modal::Modes;
use holzer::{Model, System};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;

use super::output::{write_via_temporary, PlotKind};
use crate::Failure;

const SIZE: (u32, u32) = (1280, 760);
pub(super) const FONT: &str = "sans-serif";
static FONT_BYTES: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The bundled font is valid; if registration failed, text would be missing, not wrong.
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, FONT_BYTES);
    });
}

pub(super) const COLOURS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

pub(super) type DrawResult = Result<(), Box<dyn std::error::Error>>;

pub(super) fn render(
    path: &Path,
    kind: PlotKind,
    draw: impl Fn(DrawingArea<SVGBackend, Shift>) -> DrawResult,
    draw_png: impl Fn(DrawingArea<BitMapBackend, Shift>) -> DrawResult,
) -> Result<(), Failure> {
    register_font();
    write_via_temporary(path, |tmp| match kind {
        PlotKind::Svg => {
            let root = SVGBackend::new(tmp, SIZE).into_drawing_area();
            draw(root).map_err(|e| e.to_string())
        }
        PlotKind::Png => {
            let root = BitMapBackend::new(tmp, SIZE).into_drawing_area();
            draw_png(root).map_err(|e| e.to_string())
        }
    })
}

/// Draws the mode shapes (elastic modes, at most 6) along the driveline.
pub fn modes(model: &Model, system: &System, modes: &Modes, path: &Path, kind: PlotKind) -> Result<(), Failure> {
    let title = model.title.clone().unwrap_or_else(|| "Mode shapes".into());
    render(
        path,
        kind,
        |root| modes_chart(&root, &title, system, modes),
        |root| modes_chart(&root, &title, system, modes),
    )
}

fn modes_chart<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    system: &System,
    modes: &Modes,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let order = &system.display_order;
    let n = order.len();
    let shown: Vec<_> = {
        let elastic: Vec<_> = modes.modes.iter().filter(|m| !m.rigid_body).take(6).collect();
        if elastic.is_empty() {
            modes.modes.iter().take(1).collect()
        } else {
            elastic
        }
    };
    let names: Vec<String> = order.iter().map(|&i| modes.nodes[i].clone()).collect();
    let label_area = 30 + 7 * names.iter().map(|s| s.chars().count()).max().unwrap_or(4).min(24) as u32;
    let mut chart = ChartBuilder::on(root)
        .caption(format!("Mode shapes: {title}"), (FONT, 26))
        .margin(16)
        .x_label_area_size(label_area)
        .y_label_area_size(70)
        .build_cartesian_2d(-0.5f64..(n as f64 - 0.5).max(0.5), -1.15f64..1.15f64)?;
    let names_for_labels = names.clone();
    chart
        .configure_mesh()
        .x_desc("node along the driveline")
        .y_desc("relative angle (own speed frame), -")
        .x_labels(n.max(2))
        .x_label_formatter(&move |x| {
            let i = x.round();
            if (x - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < names_for_labels.len() {
                names_for_labels[i as usize].clone()
            } else {
                String::new()
            }
        })
        .x_label_style(TextStyle::from((FONT, 13).into_font()).transform(FontTransform::Rotate90))
        .y_label_style((FONT, 15))
        .y_label_formatter(&|y| format!("{:.1}", if y.abs() < 1e-9 { 0.0 } else { *y }))
        .axis_desc_style((FONT, 17))
        .light_line_style(WHITE.mix(0.0))
        .draw()?;
    chart.draw_series(LineSeries::new([(-0.5, 0.0), (n as f64 - 0.5, 0.0)], BLACK.mix(0.4)))?;
    for (k, m) in shown.iter().enumerate() {
        let colour = COLOURS[k % COLOURS.len()];
        let pts: Vec<(f64, f64)> = order.iter().enumerate().map(|(x, &i)| (x as f64, m.shape[i])).collect();
        let label = if m.rigid_body {
            format!("mode {}: rigid body", m.index)
        } else {
            format!("mode {}: {:.2} Hz", m.index, m.frequency_hz)
        };
        chart
            .draw_series(LineSeries::new(pts.clone(), colour.stroke_width(2)))?
            .label(label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(3)));
        chart.draw_series(pts.iter().map(|&p| Circle::new(p, 3, colour.filled())))?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.5))
        .label_font((FONT, 15))
        .position(SeriesLabelPosition::UpperRight)
        .draw()?;
    root.present()?;
    Ok(())
}

/// Draws the Campbell diagram: mode lines, order lines, the speed range and the crossings.
pub fn campbell(model: &Model, c: &Campbell, path: &Path, kind: PlotKind) -> Result<(), Failure> {
    let title = model.title.clone().unwrap_or_else(|| "Campbell diagram".into());
    render(path, kind, |root| campbell_chart(&root, &title, c), |root| campbell_chart(&root, &title, c))
}

fn campbell_chart<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, title: &str, c: &Campbell) -> DrawResult
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let xmax = c.speed_max_rpm * 1.08;
    let top_crossing = c.critical_speeds.iter().map(|k| k.frequency_hz).fold(0.0, f64::max);
    let first_mode = c.modes.first().map_or(100.0, |m| m.frequency_hz);
    let qmax = c.orders.iter().copied().fold(0.0, f64::max);
    let ymax =
        if top_crossing > 0.0 { top_crossing * 1.2 } else { (first_mode * 1.2).min(qmax * xmax / 60.0).max(1.0) };
    let mut chart = ChartBuilder::on(root)
        .caption(format!("Campbell diagram: {title}"), (FONT, 26))
        .margin(16)
        .x_label_area_size(55)
        .y_label_area_size(75)
        .build_cartesian_2d(0f64..xmax, 0f64..ymax)?;
    chart
        .configure_mesh()
        .x_desc(format!("speed of '{}', rpm", c.reference))
        .y_desc("frequency, Hz")
        .x_label_formatter(&|x| format!("{x:.0}"))
        .y_label_formatter(&|y| format!("{y:.0}"))
        .label_style((FONT, 15))
        .axis_desc_style((FONT, 17))
        .light_line_style(BLACK.mix(0.05))
        .draw()?;
    // Speed range.
    let band = RGBColor(120, 170, 230).mix(0.15);
    chart
        .draw_series([Rectangle::new([(c.speed_min_rpm, 0.0), (c.speed_max_rpm, ymax)], band.filled())])?
        .label(format!("speed range {}..{} rpm", c.speed_min_rpm, c.speed_max_rpm))
        .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 20, y + 6)], band.filled()));
    // Order lines f = q n / 60, clipped to the plot.
    let grey = BLACK.mix(0.35);
    let label_all = c.orders.len() <= 12;
    for (k, &q) in c.orders.iter().enumerate() {
        let x_end = xmax.min(60.0 * ymax / q);
        let series =
            chart.draw_series(LineSeries::new([(0.0, 0.0), (x_end, q * x_end / 60.0)], grey.stroke_width(1)))?;
        if k == 0 {
            series.label("engine orders").legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], grey));
        }
        if label_all || q.fract() == 0.0 {
            let (lx, ly) = (x_end, q * x_end / 60.0);
            let pos = (lx - xmax * 0.012, (ly - ymax * 0.035).max(ymax * 0.01));
            let text = if q.fract() == 0.0 { format!("{q:.0}") } else { format!("{q}") };
            chart.draw_series([Text::new(text, pos, (FONT, 13).into_font().color(&BLACK.mix(0.7)))])?;
        }
    }
    // Mode lines.
    for (k, m) in c.modes.iter().filter(|m| m.frequency_hz <= ymax).enumerate() {
        let colour = COLOURS[k % COLOURS.len()];
        chart
            .draw_series(LineSeries::new([(0.0, m.frequency_hz), (xmax, m.frequency_hz)], colour.stroke_width(2)))?
            .label(format!("mode {}: {:.2} Hz", m.mode, m.frequency_hz))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(3)));
    }
    // Crossings inside the speed range.
    let red = RGBColor(200, 0, 0);
    chart
        .draw_series(
            c.critical_speeds.iter().map(|k| Circle::new((k.speed_rpm, k.frequency_hz), 5, red.stroke_width(2))),
        )?
        .label("critical speeds")
        .legend(move |(x, y)| Circle::new((x + 10, y), 5, red.stroke_width(2)));
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK.mix(0.5))
        .label_font((FONT, 15))
        .position(SeriesLabelPosition::UpperLeft)
        .draw()?;
    root.present()?;
    Ok(())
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
    let title = model.title.clone().unwrap_or_else(|| "Forced response".into());
    render(
        path,
        kind,
        |root| order_chart(&root, &title, r, quantity, at),
        |root| order_chart(&root, &title, r, quantity, at),
    )
}

fn order_chart<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    r: &holzer::forced::ForcedResponse,
    quantity: &str,
    at: &str,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    use holzer::forced::OrderKey;
    root.fill(&WHITE)?;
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
    let mut chart = ChartBuilder::on(root)
        .caption(format!("{quantity} at '{at}': {title}"), (FONT, 24))
        .margin(16)
        .x_label_area_size(55)
        .y_label_area_size(95)
        .build_cartesian_2d(x0..x1, 0f64..ymax)?;
    chart
        .configure_mesh()
        .x_desc(format!("speed of '{}', rpm", r.reference))
        .y_desc(format!("{quantity} {what}, {unit}"))
        .x_label_formatter(&|x| format!("{x:.0}"))
        .y_label_formatter(&|y| axis_number(*y, ymax))
        .label_style((FONT, 15))
        .axis_desc_style((FONT, 17))
        .light_line_style(BLACK.mix(0.05))
        .draw()?;
    let pts = |s: &holzer::forced::Series| -> Vec<(f64, f64)> {
        r.speeds_rpm.iter().zip(&s.values).map(|(&n, &v)| (n, v * scale)).collect()
    };
    chart
        .draw_series(LineSeries::new(pts(synth), BLACK.stroke_width(3)))?
        .label(if quantity == "damper_power" { "total" } else { "synthesis" })
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(3)));
    for (k, (s, _)) in orders.iter().enumerate() {
        let colour = COLOURS[k % COLOURS.len()];
        let label = match s.order {
            OrderKey::Order(q) => format!("order {}", crate::render::table::order_label(q)),
            OrderKey::Synthesis => String::new(),
        };
        chart
            .draw_series(LineSeries::new(pts(s), colour.stroke_width(2)))?
            .label(label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(3)));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK.mix(0.5))
        .label_font((FONT, 15))
        .position(SeriesLabelPosition::UpperLeft)
        .draw()?;
    root.present()?;
    Ok(())
}

/// Axis numbers: plain decimals for everyday magnitudes (enough decimals for the axis span `top`), powers
/// of ten beyond.
pub(super) fn axis_number(y: f64, top: f64) -> String {
    if y == 0.0 {
        return "0".into();
    }
    if !(1e-2..1e5).contains(&top) {
        return format!("{y:.2e}");
    }
    let decimals = (2 - top.log10().floor() as i32).max(0) as usize;
    format!("{y:.decimals$}")
}

/// Draws the torque of every cylinder and the engine's total over one cycle.
pub fn torque_curves(
    model: &Model,
    c: &holzer::excitation::TorqueCurves,
    speed_rpm: f64,
    path: &Path,
    kind: PlotKind,
) -> Result<(), Failure> {
    let title = model.title.clone().unwrap_or_else(|| "Engine torque".into());
    render(
        path,
        kind,
        |root| torque_chart(&root, &title, c, speed_rpm),
        |root| torque_chart(&root, &title, c, speed_rpm),
    )
}

fn torque_chart<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    c: &holzer::excitation::TorqueCurves,
    speed_rpm: f64,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let all = c.cylinders.iter().flatten().chain(&c.total);
    let (lo, hi) = all.fold((0.0_f64, 0.0_f64), |(a, b), &v| (a.min(v), b.max(v)));
    let pad = 0.05 * (hi - lo).max(1.0);
    let xmax = c.crank_angle_deg.last().copied().unwrap_or(720.0);
    let mut chart = ChartBuilder::on(root)
        .caption(format!("Engine torque at {speed_rpm} rpm: {title}"), (FONT, 24))
        .margin(16)
        .x_label_area_size(55)
        .y_label_area_size(85)
        .build_cartesian_2d(0f64..xmax, (lo - pad)..(hi + pad))?;
    chart
        .configure_mesh()
        .x_desc("crank angle from cylinder 1 firing TDC, deg")
        .y_desc("torque, N m")
        .x_label_formatter(&|x| format!("{x:.0}"))
        .y_label_formatter(&|y| format!("{y:.0}"))
        .label_style((FONT, 15))
        .axis_desc_style((FONT, 17))
        .light_line_style(BLACK.mix(0.05))
        .draw()?;
    for (j, cyl) in c.cylinders.iter().enumerate() {
        let colour = COLOURS[j % COLOURS.len()];
        chart
            .draw_series(LineSeries::new(
                c.crank_angle_deg.iter().copied().zip(cyl.iter().copied()),
                colour.stroke_width(1),
            ))?
            .label(format!("cylinder {}", j + 1))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2)));
    }
    chart
        .draw_series(LineSeries::new(
            c.crank_angle_deg.iter().copied().zip(c.total.iter().copied()),
            BLACK.stroke_width(3),
        ))?
        .label("engine total")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(3)));
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK.mix(0.5))
        .label_font((FONT, 15))
        .position(SeriesLabelPosition::UpperRight)
        .draw()?;
    root.present()?;
    Ok(())
}

/// Draws the recorded traces against time, one panel per quantity (units differ between them).
/// What a trace plot shows besides one panel per quantity.
#[derive(Default)]
pub struct TracePlot {
    /// Pairs of series (indices into the traces) drawn together in a panel of their own, first.
    pub overlays: Vec<(usize, usize)>,
    /// Abscissa in crank-angle degrees (one per recorded time) instead of the time.
    pub crank_angle: Option<Vec<f64>>,
}

/// Traces against time (or crank angle): the overlay panels, then one panel per quantity, four panels at most.
pub fn traces(
    model: &Model,
    t: &holzer::transient::Traces,
    path: &Path,
    kind: PlotKind,
    opts: &TracePlot,
) -> Result<(), Failure> {
    let title = model.title.clone().unwrap_or_else(|| "Time-domain run".into());
    render(path, kind, |root| traces_chart(&root, &title, t, opts), |root| traces_chart(&root, &title, t, opts))
}

fn traces_chart<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    t: &holzer::transient::Traces,
    opts: &TracePlot,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    // Panels: (label of the y axis, series in it).
    let mut panels: Vec<(String, Vec<&holzer::transient::Trace>)> = Vec::new();
    for &(a, b) in &opts.overlays {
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
    let root = root.titled(&format!("Time-domain run: {title}"), (FONT, 24))?;
    let areas = root.split_evenly((panels.len().max(1), 1));
    let (xs, x_desc): (Vec<f64>, &str) = match &opts.crank_angle {
        Some(deg) => (deg.clone(), "crank angle, deg"),
        None => (t.time.iter().map(|x| x * 1e3).collect(), "time, ms"),
    };
    let (x0, x1) = xs.iter().fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
    let (x0, x1) = if x1 > x0 { (x0, x1) } else { (x0, x0 + 1e-9) };
    for (area, (label, series)) in areas.iter().zip(&panels) {
        let (lo, hi) =
            series.iter().flat_map(|s| s.values.iter()).fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
        let pad = 0.05 * (hi - lo).abs().max(hi.abs().max(lo.abs()) * 1e-6).max(1e-12);
        let mut chart = ChartBuilder::on(area)
            .margin(10)
            .x_label_area_size(45)
            .y_label_area_size(90)
            .build_cartesian_2d(x0..x1, (lo - pad)..(hi + pad))?;
        chart
            .configure_mesh()
            .x_desc(x_desc)
            .y_desc(label.as_str())
            .y_label_formatter(&|y| axis_number(*y, (hi - lo).abs().max(1e-300)))
            .label_style((FONT, 13))
            .axis_desc_style((FONT, 15))
            .light_line_style(BLACK.mix(0.05))
            .draw()?;
        for (k, s) in series.iter().enumerate() {
            let colour = COLOURS[k % COLOURS.len()];
            let pts: Vec<(f64, f64)> = xs.iter().copied().zip(s.values.iter().copied()).collect();
            chart
                .draw_series(LineSeries::new(pts, colour.stroke_width(2)))?
                .label(format!("{}@{}", s.quantity, s.at))
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(3)));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK.mix(0.5))
            .label_font((FONT, 13))
            .position(SeriesLabelPosition::UpperRight)
            .draw()?;
    }
    root.present()?;
    Ok(())
}
