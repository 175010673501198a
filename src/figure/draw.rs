//! Drawing a [`Figure`] with plotters' SVG backend.

use super::{Figure, FigureError, PrintStyle};

/// The figure as an SVG document `style.width_mm` wide.
pub fn render_svg(f: &Figure, style: &PrintStyle) -> Result<String, FigureError> {
    style.validate()?;
    let _ = f;
    Err(FigureError::Draw("not drawn yet".into()))
}
