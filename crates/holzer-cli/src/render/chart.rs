//! The frame every plot shares: picture size and font, the white drawing area, caption, axes and mesh
//! styling, the legend box, the colour palette, and the choice of backend (SVG or PNG) with the file
//! written via a temporary file.
//!
//! The font (DejaVu Sans, bundled) is registered once, so PNG text does not depend on system fonts.

use std::error::Error;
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

/// Draws `figure` into `path` (SVG or PNG by `kind`), written whole or not at all, and says so on standard
/// error.
pub fn render(path: &Path, kind: PlotKind, figure: &impl Figure) -> Result<(), Failure> {
    register_font();
    write_via_temporary(path, |tmp, _| match kind {
        PlotKind::Svg => paint(&SVGBackend::new(tmp, SIZE).into_drawing_area(), figure),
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
            builder.caption(text, (FONT, *size));
        }
        builder.margin(self.margin).x_label_area_size(self.x_area).y_label_area_size(self.y_area);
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
        .label_style((FONT, 15))
        .axis_desc_style((FONT, 17))
        .light_line_style(BLACK.mix(0.05));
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
        .border_style(BLACK.mix(0.5))
        .label_font((FONT, font_px))
        .position(position)
        .draw()?;
    Ok(())
}

/// The legend's key of a line: a 20 px stroke in `style`.
pub fn line_key(style: impl Into<ShapeStyle>) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    let style = style.into();
    move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style)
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
        .draw_series(LineSeries::new(points, colour.stroke_width(2)))?
        .label(label)
        .legend(line_key(colour.stroke_width(3)));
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
