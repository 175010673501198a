//! Print figures drawn from the engine's assembled results (never from the screen): every
//! plot of the workbench as a vector figure in a print style (white background, black axes
//! and text, the variants' colours with line styles and markers that survive grey-scale
//! printing, the unit on every axis, a title and a caption line), sized in millimetres.
//!
//! The data flows in three steps, each usable on its own:
//! 1. [`build`] turns a [`FigureKind`] of a project's [`RunResults`] into a [`Figure`]: plain
//!    data (panels, axes, series, bars, cells, tables, legend entries) with the view choices
//!    of [`FigureView`] applied (hidden variants, zoom, toggles);
//! 2. [`render_svg`] draws a [`Figure`] with `plotters` into an SVG document of the size and
//!    font of a [`PrintStyle`];
//! 3. [`svg_to_pdf`] and [`svg_to_png`] convert that SVG (through `usvg`) with the bundled
//!    DejaVu Sans, so a PDF or a PNG of a figure is the same drawing as its SVG.
//!
//! The window's "Export figure…", the command line and the HTML report all call these, so a
//! figure is the same wherever it is made.

mod build;
mod convert;
mod draw;
pub mod model;
pub mod thin;
pub mod ticks;
pub mod views;

pub use build::{
    FR_OUTPUTS, INDEX_NAMES, MODES_HEADER, build, gain_y, rms_text, signal_symbol, study_value,
};
pub use convert::{DEJAVU_SANS, parse_svg, svg_to_pdf, svg_to_pixels, svg_to_png};
pub use draw::{escape, heat_rgb, render_svg};
pub use model::{
    Axis, Bar, Cell, DPI, Dash, FONT_PT, Figure, FigureError, FigureKind, FigureView, Format,
    HEIGHT_MM, HeatMap, LegendEntry, MAX_PNG_PIXELS, Marker, Note, Panel, PrintStyle, RefLine,
    RenderedFigure, Scale, Series, Table, WIDTH_MM, Zoom, check_dpi,
};

use suspension_engine::pipeline::RunResults;
use suspension_engine::project::Project;

/// A drawn figure (its SVG text) in `format`'s bytes; `dpi` is the PNG's resolution.
pub fn encode(svg: String, format: Format, dpi: f64) -> Result<Vec<u8>, FigureError> {
    match format {
        Format::Svg => Ok(svg.into_bytes()),
        Format::Pdf => svg_to_pdf(&svg),
        Format::Png => svg_to_png(&svg, dpi),
    }
}

/// Every figure of [`FigureKind::all`], built with the default view and drawn in `style`;
/// with `embedded_text` false, the SVG leaves out the title and caption (a document that
/// sets them as its own text, such as the HTML report).
pub fn render_all(
    p: &Project,
    r: &RunResults,
    style: &PrintStyle,
    embedded_text: bool,
) -> Result<Vec<RenderedFigure>, FigureError> {
    let view = FigureView::default();
    FigureKind::all(p, r)
        .into_iter()
        .map(|kind| {
            let f = build(kind, p, r, &view);
            let svg = if embedded_text {
                render_svg(&f, style)?
            } else {
                render_svg(
                    &Figure {
                        title: String::new(),
                        caption: String::new(),
                        ..f.clone()
                    },
                    style,
                )?
            };
            Ok(RenderedFigure {
                kind,
                title: f.title,
                caption: f.caption,
                svg,
            })
        })
        .collect()
}
