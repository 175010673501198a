//! SVG → usvg tree → PDF (svg2pdf) or PNG (resvg), with the bundled DejaVu Sans as the only
//! font: a figure converts the same on every machine, whatever fonts it has installed.

use std::sync::{Arc, OnceLock};

use resvg::tiny_skia;
use resvg::usvg;

use super::model::{FigureError, MAX_PNG_PIXELS};

/// The font every figure is drawn and measured with.
/// DejaVu Sans, bundled: the figures measure and draw their text with it, the window shows it.
pub static DEJAVU_SANS: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");
pub(crate) static DEJAVU_SANS_BOLD: &[u8] =
    include_bytes!("../../../assets/fonts/DejaVuSans-Bold.ttf");
/// Its family name, as the SVG names it.
pub(crate) const FONT_FAMILY: &str = "DejaVu Sans";

fn options() -> &'static usvg::Options<'static> {
    static OPTIONS: OnceLock<usvg::Options<'static>> = OnceLock::new();
    OPTIONS.get_or_init(|| {
        let mut db = usvg::fontdb::Database::new();
        db.load_font_data(DEJAVU_SANS.to_vec());
        db.load_font_data(DEJAVU_SANS_BOLD.to_vec());
        db.set_sans_serif_family(FONT_FAMILY);
        usvg::Options {
            font_family: FONT_FAMILY.to_string(),
            fontdb: Arc::new(db),
            ..usvg::Options::default()
        }
    })
}

/// Parse an SVG document (the test of a figure's validity, and the first step of both
/// conversions).
pub fn parse_svg(svg: &str) -> Result<usvg::Tree, FigureError> {
    usvg::Tree::from_str(svg, options()).map_err(|e| FigureError::Svg(e.to_string()))
}

/// The figure as a one-page PDF of the SVG's size in millimetres, the text embedded as a
/// font subset (selectable, searchable).
pub fn svg_to_pdf(svg: &str) -> Result<Vec<u8>, FigureError> {
    let tree = parse_svg(svg)?;
    // usvg sizes the tree in CSS pixels (96 per inch): so does the page.
    let page = svg2pdf::PageOptions { dpi: 96.0 };
    svg2pdf::to_pdf(&tree, svg2pdf::ConversionOptions::default(), page)
        .map_err(|e| FigureError::Pdf(e.to_string()))
}

/// The figure rasterised at `dpi` on white, as PNG bytes.
pub fn svg_to_png(svg: &str, dpi: f64) -> Result<Vec<u8>, FigureError> {
    raster(svg, dpi)?
        .encode_png()
        .map_err(|e| FigureError::Png(e.to_string()))
}

/// The figure rasterised at `dpi` on white: width, height and RGBA pixels (opaque).
pub fn svg_to_pixels(svg: &str, dpi: f64) -> Result<(u32, u32, Vec<u8>), FigureError> {
    let p = raster(svg, dpi)?;
    Ok((p.width(), p.height(), p.take()))
}

fn raster(svg: &str, dpi: f64) -> Result<tiny_skia::Pixmap, FigureError> {
    super::model::check_dpi(dpi)?;
    let tree = parse_svg(svg)?;
    let scale = dpi / 96.0;
    let size = tree.size();
    let w = (f64::from(size.width()) * scale).ceil();
    let h = (f64::from(size.height()) * scale).ceil();
    if w * h > MAX_PNG_PIXELS {
        return Err(FigureError::Style(format!(
            "a PNG of {w} × {h} pixels at {dpi} dpi is larger than {} megapixels: lower the dpi",
            MAX_PNG_PIXELS / 1e6
        )));
    }
    let mut pixmap = tiny_skia::Pixmap::new(w as u32, h as u32)
        .ok_or_else(|| FigureError::Png(format!("no {w} × {h} pixel image")))?;
    pixmap.fill(tiny_skia::Color::WHITE);
    let s = scale as f32;
    resvg::render(
        &tree,
        tiny_skia::Transform::from_scale(s, s),
        &mut pixmap.as_mut(),
    );
    Ok(pixmap)
}
