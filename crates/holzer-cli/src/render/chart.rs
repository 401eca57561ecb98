//! The frame every plot shares: picture size and font, the white drawing area, caption, axes and mesh
//! styling, the legend box, the colour palette, and the choice of backend (SVG or PNG) with the file
//! written via a temporary file.
//!
//! The font (DejaVu Sans, bundled) is registered once, so PNG text does not depend on system fonts.

use std::cell::Cell;
use std::error::Error;
use std::io::Write;
use std::ops::Range;
use std::path::Path;
use std::sync::Once;

use plotters::chart::MeshStyle;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::element::PathElement;
use plotters::prelude::*;
use plotters::style::FontStyle;

use super::output::{write_via_temporary, PlotKind};
use crate::Failure;

const SIZE: (u32, u32) = (1280, 760);
/// The font family of every text (the bundled font is registered under this name).
pub const FONT: &str = "sans-serif";
static FONT_BYTES: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The bundled font is valid; if registration failed, text would be missing, not wrong.
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, FONT_BYTES);
    });
}

const COLOURS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

/// The colour of the `k`-th series (the palette repeats after eight).
pub fn palette(k: usize) -> RGBColor {
    COLOURS[k % COLOURS.len()]
}

/// What drawing returns: plotters' errors differ by backend, so they are boxed.
pub type DrawResult = Result<(), Box<dyn Error>>;

/// A chart with numeric axes.
pub type Plane<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A picture that can be drawn on either backend.
pub trait Figure {
    /// Draws on `root`, which is white already; [`render`] presents it.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static;
}

/// SVG pictures are drawn this many times larger and shown at [`SIZE`] through their viewBox: plotters
/// rounds coordinates to whole pixels, so curves keep a quarter pixel instead of stair-stepping.
const SVG_SCALE: u32 = 4;

thread_local! {
    static SCALE: Cell<u32> = const { Cell::new(1) };
}

/// `v` pixels of the picture as shown, in the pixels it is drawn in (every size a figure uses passes here).
pub fn px(v: u32) -> u32 {
    v * SCALE.get()
}

/// As [`px`] for offsets.
pub fn pxi(v: i32) -> i32 {
    v * SCALE.get() as i32
}

/// Draws `figure` into `path` (SVG or PNG by `kind`), written whole or not at all, and says so on standard
/// error.
pub fn render(path: &Path, kind: PlotKind, figure: &impl Figure) -> Result<(), Failure> {
    register_font();
    write_via_temporary(path, |tmp, file| match kind {
        PlotKind::Svg => {
            let (w, h) = (SIZE.0 * SVG_SCALE, SIZE.1 * SVG_SCALE);
            let mut svg = String::new();
            SCALE.set(SVG_SCALE);
            let drawn = paint(&SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area(), figure);
            SCALE.set(1);
            drawn?;
            let shown = format!("<svg width=\"{}\" height=\"{}\"", SIZE.0, SIZE.1);
            let svg = svg.replacen(&format!("<svg width=\"{w}\" height=\"{h}\""), &shown, 1);
            let _ = tmp;
            file.write_all(svg.as_bytes()).map_err(|e| e.to_string())
        }
        PlotKind::Png => paint(&BitMapBackend::new(tmp, SIZE).into_drawing_area(), figure),
    })?;
    eprintln!("wrote {}", path.display());
    Ok(())
}

fn paint<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, figure: &impl Figure) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let drawn: DrawResult = (|| {
        root.fill(&WHITE)?;
        figure.draw(root)?;
        root.present()?;
        Ok(())
    })();
    drawn.map_err(|e| e.to_string())
}

/// Margins and label areas of a chart, and its caption.
pub struct Frame {
    caption: Option<(String, u32)>,
    margin: u32,
    x_area: u32,
    y_area: u32,
}

impl Frame {
    /// A whole-picture chart: caption in 24 px, margin 16, 55 px for the x labels, `y_area` for the y labels.
    pub fn titled(caption: impl Into<String>, y_area: u32) -> Frame {
        Frame { caption: Some((caption.into(), 24)), margin: 16, x_area: 55, y_area }
    }

    /// One panel of several: no caption, margin 10, 45 px for the x labels.
    pub fn panel(y_area: u32) -> Frame {
        Frame { caption: None, margin: 10, x_area: 45, y_area }
    }

    /// A larger caption (the model-wide pictures: mode shapes, Campbell diagram).
    pub fn caption_size(mut self, px: u32) -> Frame {
        if let Some((_, size)) = &mut self.caption {
            *size = px;
        }
        self
    }

    /// Room for longer x labels.
    pub fn x_area(mut self, px: u32) -> Frame {
        self.x_area = px;
        self
    }

    /// The chart on `area` over `x` by `y`.
    pub fn build<'a, DB: DrawingBackend>(
        &self,
        area: &'a DrawingArea<DB, Shift>,
        x: Range<f64>,
        y: Range<f64>,
    ) -> Result<Plane<'a, DB>, Box<dyn Error>>
    where
        DB::ErrorType: 'static,
    {
        let mut builder = ChartBuilder::on(area);
        if let Some((text, size)) = &self.caption {
            builder.caption(text, (FONT, px(*size)));
        }
        builder.margin(px(self.margin)).x_label_area_size(px(self.x_area)).y_label_area_size(px(self.y_area));
        Ok(builder.build_cartesian_2d(x, y)?)
    }
}

/// The axes with their descriptions, labels in 15 px, descriptions in 17 px and a faint light mesh; the caller
/// adds its label formatters (and any other change) and draws.
pub fn axes<'a, 'b, DB: DrawingBackend>(
    chart: &'b mut Plane<'a, DB>,
    x_desc: impl Into<String>,
    y_desc: impl Into<String>,
) -> MeshStyle<'a, 'b, RangedCoordf64, RangedCoordf64, DB> {
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(x_desc)
        .y_desc(y_desc)
        .label_style((FONT, px(15)))
        .axis_desc_style((FONT, px(17)))
        .light_line_style(BLACK.mix(0.05).stroke_width(px(1)))
        .bold_line_style(BLACK.mix(0.2).stroke_width(px(1)))
        .axis_style(BLACK.stroke_width(px(1)))
        .set_all_tick_mark_size(px(5));
    mesh
}

/// The legend box at `position`: labels in 15 px on a nearly opaque white box.
pub fn legend<'a, DB: DrawingBackend + 'a>(chart: &mut Plane<'a, DB>, position: SeriesLabelPosition) -> DrawResult
where
    DB::ErrorType: 'static,
{
    legend_styled(chart, position, 15, 0.9)
}

/// The legend box with another label size or box opacity.
pub fn legend_styled<'a, DB: DrawingBackend + 'a>(
    chart: &mut Plane<'a, DB>,
    position: SeriesLabelPosition,
    font_px: u32,
    background: f64,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(background))
        .border_style(BLACK.mix(0.5).stroke_width(px(1)))
        .label_font((FONT, px(font_px)))
        .margin(px(10))
        .legend_area_size(px(30))
        .position(position)
        .draw()?;
    Ok(())
}

/// The legend's key of a line: a 20 px stroke in `style`.
pub fn line_key(style: impl Into<ShapeStyle>) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    let style = style.into();
    move |(x, y)| PathElement::new(vec![(x, y), (x + pxi(20), y)], style)
}

/// A labelled series line: 2 px in `colour`, keyed in the legend by a 3 px stroke.
pub fn line<'a, DB: DrawingBackend + 'a>(
    chart: &mut Plane<'a, DB>,
    points: impl IntoIterator<Item = (f64, f64)>,
    colour: RGBColor,
    label: impl Into<String>,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    chart
        .draw_series(LineSeries::new(points, colour.stroke_width(px(2))))?
        .label(label)
        .legend(line_key(colour.stroke_width(px(3))));
    Ok(())
}

/// Axis numbers: plain decimals for everyday magnitudes (enough decimals for the axis span `top`), powers
/// of ten beyond.
pub fn axis_number(y: f64, top: f64) -> String {
    if y == 0.0 {
        return "0".into();
    }
    if !(1e-2..1e5).contains(&top) {
        return format!("{y:.2e}");
    }
    let decimals = (2 - top.log10().floor() as i32).max(0) as usize;
    format!("{y:.decimals$}")
}

/// The unit angles (and twists) are drawn in (`--angle-unit`); data stay in rad.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum PlotAngle {
    /// rad, with mrad or urad for small values.
    #[default]
    Rad,
    /// Degrees.
    Deg,
    /// Milliradians.
    Mrad,
}

/// How an axis shows a quantity: the values times `factor`, in `unit`.
pub struct AxisUnit {
    pub factor: f64,
    pub unit: String,
}

/// The unit an axis shows an SI `unit` in when its largest magnitude is `top`: angles as `angle` asks,
/// speeds in rpm, torques, stresses and powers with the SI prefix that puts `top` between 1 and 1000
/// (`0.0090 rad` reads `9.0 mrad`, `2.3e7 Pa` reads `23 MPa`); anything else as it is.
pub fn axis_unit(unit: &str, top: f64, angle: PlotAngle) -> AxisUnit {
    let top = top.abs();
    let plain = |factor: f64, unit: &str| AxisUnit { factor, unit: unit.to_string() };
    match unit {
        "rad" => match angle {
            PlotAngle::Deg => plain(180.0 / std::f64::consts::PI, "deg"),
            PlotAngle::Mrad => plain(1e3, "mrad"),
            PlotAngle::Rad if top > 0.0 && top < 1e-3 => plain(1e6, "urad"),
            PlotAngle::Rad if top > 0.0 && top < 1.0 => plain(1e3, "mrad"),
            PlotAngle::Rad => plain(1.0, "rad"),
        },
        "rad/s" => plain(crate::units::RAD_S_TO_RPM, "rpm"),
        "N m" | "Pa" | "W" | "N" | "J" => {
            let prefixes = [(-6, "u"), (-3, "m"), (0, ""), (3, "k"), (6, "M"), (9, "G")];
            let e = if top > 0.0 { (top.log10() / 3.0).floor() as i32 * 3 } else { 0 };
            let (e, p) = prefixes.iter().copied().find(|&(x, _)| x == e.clamp(-6, 9)).unwrap_or((0, ""));
            plain(10f64.powi(-e), &format!("{p}{unit}"))
        }
        other => plain(1.0, other),
    }
}

/// The corner of the plot area where a legend box of `width` x `height` (fractions of the area) covers
/// the fewest of `points` (data coordinates in `x` by `y`); upper right on a tie.
pub fn quiet_corner(
    points: &[(f64, f64)],
    x: Range<f64>,
    y: Range<f64>,
    width: f64,
    height: f64,
) -> SeriesLabelPosition {
    let (sx, sy) = ((x.end - x.start).max(f64::MIN_POSITIVE), (y.end - y.start).max(f64::MIN_POSITIVE));
    let corners = [
        (SeriesLabelPosition::UpperRight, 1.0 - width, 1.0 - height),
        (SeriesLabelPosition::UpperLeft, 0.0, 1.0 - height),
        (SeriesLabelPosition::LowerRight, 1.0 - width, 0.0),
        (SeriesLabelPosition::LowerLeft, 0.0, 0.0),
    ];
    let covered = |(u0, v0): (f64, f64)| {
        points
            .iter()
            .map(|&(px, py)| ((px - x.start) / sx, (py - y.start) / sy))
            .filter(|&(u, v)| u >= u0 && u <= u0 + width && v >= v0 && v <= v0 + height)
            .count()
    };
    let mut best = (usize::MAX, SeriesLabelPosition::UpperRight);
    for (pos, u0, v0) in corners {
        let n = covered((u0, v0));
        if n < best.0 {
            best = (n, pos);
        }
    }
    best.1
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axis_units_put_the_top_between_1_and_1000() {
        let u = axis_unit("rad", 0.009, PlotAngle::Rad);
        assert_eq!((u.factor, u.unit.as_str()), (1e3, "mrad"));
        let u = axis_unit("Pa", 2.3e7, PlotAngle::Rad);
        assert_eq!((u.factor, u.unit.as_str()), (1e-6, "MPa"));
        let u = axis_unit("N m", 450.0, PlotAngle::Rad);
        assert_eq!((u.factor, u.unit.as_str()), (1.0, "N m"));
        let u = axis_unit("N m", 4500.0, PlotAngle::Rad);
        assert_eq!(u.unit, "kN m");
        assert_eq!(axis_unit("rad", 0.009, PlotAngle::Deg).unit, "deg");
        assert_eq!(axis_unit("rad/s", 300.0, PlotAngle::Rad).unit, "rpm");
        assert_eq!(axis_unit("-", 3.0, PlotAngle::Rad).unit, "-");
    }

    #[test]
    fn the_legend_goes_where_the_data_are_not() {
        // A rising line: empty at the upper left and the lower right; upper left is found first.
        let pts: Vec<(f64, f64)> = (0..=100).map(|i| (i as f64, i as f64)).collect();
        let corner = quiet_corner(&pts, 0.0..100.0, 0.0..100.0, 0.2, 0.2);
        assert!(matches!(corner, SeriesLabelPosition::UpperLeft));
    }
}
