//! Drawing a [`Figure`] with plotters' SVG backend, in print style: white ground, black
//! axes and text, light grid, the legend below the panels (outside the data), the caption
//! last. Sizes are in points of the printed figure; the SVG counts [`UNITS_PER_PT`] units
//! per point (plotters places everything on whole units) and declares its size in mm.

use std::sync::Once;

use plotters::coord::Shift;
use plotters::coord::ranged1d::{KeyPointHint, NoDefaultFormatting, ValueFormatter};
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::{FontDesc, FontFamily, FontStyle};

use super::convert::{DEJAVU_SANS, DEJAVU_SANS_BOLD, FONT_FAMILY};
use super::model::{
    Axis, Dash, Figure, FigureError, HeatMap, LegendEntry, Marker, Panel, PrintStyle, Scale,
    Series, Table,
};
use super::ticks::{format_hz, linear_label, linear_marks, log_marks};

/// SVG units per printed point.
pub const UNITS_PER_PT: f64 = 10.0;
const MM_PER_PT: f64 = 25.4 / 72.0;

type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;

/// A linear coordinate with the given marks (plotters' own key points, which choose their
/// own ticks, would differ from the window's).
#[derive(Clone)]
struct Marked {
    lo: f64,
    hi: f64,
    major: Vec<f64>,
    light: Vec<f64>,
}

impl Ranged for Marked {
    type FormatOption = NoDefaultFormatting;
    type ValueType = f64;
    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        let t = (v - self.lo) / (self.hi - self.lo);
        let len = f64::from(limit.1 - limit.0);
        if !t.is_finite() {
            return limit.0;
        }
        limit.0 + (len * t).round().clamp(-1e7, 1e7) as i32
    }
    fn key_points<H: KeyPointHint>(&self, hint: H) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            self.light.clone()
        } else {
            self.major.clone()
        }
    }
    fn range(&self) -> std::ops::Range<f64> {
        self.lo..self.hi
    }
}

impl ValueFormatter<f64> for Marked {
    fn format(v: &f64) -> String {
        format!("{v}")
    }
}

fn draw_err(e: impl std::fmt::Display) -> FigureError {
    FigureError::Draw(e.to_string())
}

fn register_fonts() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The bundled fonts are valid OpenType files: a failure here would only leave
        // plotters measuring with its fallback, not break a figure.
        let _ = plotters::style::register_font(FONT_FAMILY, FontStyle::Normal, DEJAVU_SANS);
        let _ = plotters::style::register_font(FONT_FAMILY, FontStyle::Bold, DEJAVU_SANS_BOLD);
    });
}

/// Sizes of one drawing, in SVG units.
struct Ctx {
    /// Axis and legend text size.
    font: f64,
    width: f64,
}

impl Ctx {
    fn pt(&self, v: f64) -> f64 {
        v * UNITS_PER_PT
    }
    fn px(&self, v: f64) -> i32 {
        (v * UNITS_PER_PT).round() as i32
    }
    fn stroke(&self, v_pt: f64) -> u32 {
        (v_pt * UNITS_PER_PT).round().max(1.0) as u32
    }
    fn desc(&self, scale: f64, bold: bool) -> FontDesc<'static> {
        FontDesc::new(
            FontFamily::Name(FONT_FAMILY),
            // plotters writes `font-size` as the size over 1.24.
            self.font * scale * 1.24,
            if bold {
                FontStyle::Bold
            } else {
                FontStyle::Normal
            },
        )
    }
    fn text(&self, scale: f64, bold: bool) -> TextStyle<'static> {
        self.desc(scale, bold).color(&BLACK)
    }
    /// Width of `s` in units, as drawn at `scale`.
    fn measure(&self, s: &str, scale: f64, bold: bool) -> f64 {
        match self.desc(scale, bold).box_size(s) {
            Ok((w, _)) => f64::from(w),
            // Without font metrics: DejaVu's average advance.
            Err(_) => s.chars().count() as f64 * self.font * scale * 0.6,
        }
    }
    fn line_height(&self, scale: f64) -> f64 {
        self.font * scale * 1.4
    }
}

/// Words of `s` wrapped to `width` units at `scale`.
fn wrap(c: &Ctx, s: &str, width: f64, scale: f64) -> Vec<String> {
    let mut lines = Vec::new();
    let mut line = String::new();
    for word in s.split_whitespace() {
        let candidate = if line.is_empty() {
            word.to_string()
        } else {
            format!("{line} {word}")
        };
        if !line.is_empty() && c.measure(&candidate, scale, false) > width {
            lines.push(std::mem::replace(&mut line, word.to_string()));
        } else {
            line = candidate;
        }
    }
    if !line.is_empty() {
        lines.push(line);
    }
    lines
}

fn rgb(c: [u8; 3]) -> RGBColor {
    RGBColor(c[0], c[1], c[2])
}

const SAMPLE_PT: f64 = 18.0;

/// Legend entries packed into rows that fit `width`: per row, the entries' indexes.
fn legend_rows(c: &Ctx, entries: &[LegendEntry], width: f64) -> Vec<Vec<usize>> {
    let mut rows: Vec<Vec<usize>> = Vec::new();
    let mut used = 0.0;
    for (i, e) in entries.iter().enumerate() {
        let w = entry_width(c, e);
        match rows.last_mut() {
            Some(row) if used + w <= width => {
                row.push(i);
                used += w;
            }
            _ => {
                rows.push(vec![i]);
                used = w;
            }
        }
    }
    rows
}

fn entry_width(c: &Ctx, e: &LegendEntry) -> f64 {
    c.pt(SAMPLE_PT + 4.0 + 10.0) + c.measure(&e.name, 1.0, false)
}

/// The figure as an SVG document `style.width_mm` wide, of `style.height_mm` or, without
/// it, as tall as its panels need.
pub fn render_svg(f: &Figure, style: &PrintStyle) -> Result<String, FigureError> {
    style.validate()?;
    register_fonts();
    let c = Ctx {
        font: style.font_pt * UNITS_PER_PT,
        width: style.width_mm / MM_PER_PT * UNITS_PER_PT,
    };
    let margin = c.pt(4.0);
    let inner = c.width - 2.0 * margin;
    let title_h = if f.title.is_empty() {
        0.0
    } else {
        c.line_height(1.2) + c.pt(2.0)
    };
    let rows = legend_rows(&c, &f.legend, inner);
    let legend_h = if rows.is_empty() {
        0.0
    } else {
        rows.len() as f64 * c.line_height(1.0) + c.pt(4.0)
    };
    let caption = wrap(&c, &f.caption, inner, 0.9);
    let caption_h = caption.len() as f64 * c.line_height(0.9) + c.pt(2.0);
    let title_line = |t: &Table| {
        if t.title.is_empty() {
            0.0
        } else {
            c.line_height(1.0) + c.pt(2.0)
        }
    };
    let table_hs: Vec<f64> = f
        .tables
        .iter()
        .map(|t| title_line(t) + table_height(&c, t, inner))
        .collect();
    let table_h: f64 = table_hs.iter().sum();
    let weights: f64 = f.panels.iter().map(|p| p.weight.max(0.1)).sum();
    let fixed = title_h + legend_h + caption_h + table_h + 2.0 * margin;
    let width_pt = c.width / UNITS_PER_PT;
    let height = match style.height_mm {
        Some(h) => (h / MM_PER_PT * UNITS_PER_PT).max(fixed + weights * c.pt(60.0)),
        None => fixed + weights * c.pt((width_pt * 0.5).clamp(115.0, 200.0)),
    };
    let panels_h = (height - fixed).max(0.0);

    let mut svg = String::new();
    {
        let size = (c.width.round() as u32, height.round() as u32);
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let root = root.margin(margin as i32, margin as i32, margin as i32, margin as i32);
        let mut y = 0.0;
        if title_h > 0.0 {
            let st = c
                .text(1.2, true)
                .pos(plotters::style::text_anchor::Pos::new(
                    plotters::style::text_anchor::HPos::Center,
                    plotters::style::text_anchor::VPos::Top,
                ));
            root.draw_text(&f.title, &st, ((inner / 2.0) as i32, 0))
                .map_err(draw_err)?;
            y += title_h;
        }
        let y_area = f
            .panels
            .iter()
            .map(|p| y_area_of(&c, p))
            .fold(0.0, f64::max);
        for p in &f.panels {
            let h = panels_h * p.weight.max(0.1) / weights;
            let area = sub(&root, y, h, inner);
            draw_panel(&c, &area, p, y_area)?;
            y += h;
        }
        for (t, h) in f.tables.iter().zip(&table_hs) {
            let head = title_line(t);
            if head > 0.0 {
                root.draw_text(&t.title, &c.text(1.0, true), (0, (y + c.pt(2.0)) as i32))
                    .map_err(draw_err)?;
            }
            let area = sub(&root, y + head, h - head, inner);
            draw_table(&c, &area, t, inner)?;
            y += h;
        }
        if legend_h > 0.0 {
            let area = sub(&root, y + c.pt(3.0), legend_h, inner);
            draw_legend(&c, &area, &f.legend, &rows)?;
            y += legend_h;
        }
        let st = c.text(0.9, false);
        for (k, line) in caption.iter().enumerate() {
            let ty = y + c.pt(2.0) + k as f64 * c.line_height(0.9);
            root.draw_text(line, &st, (0, ty as i32))
                .map_err(draw_err)?;
        }
        root.present().map_err(draw_err)?;
    }
    Ok(finish(svg, c.width, height, &f.title, style.width_mm))
}

/// The part of `root` from `y` down, `h` tall and `w` wide (units).
fn sub<'a>(root: &Area<'a>, y: f64, h: f64, w: f64) -> Area<'a> {
    root.clone().shrink(
        (0, y.round() as i32),
        (w.round() as u32, h.round().max(1.0) as u32),
    )
}

/// The SVG's size in millimetres (its units stay the drawing's), a font fallback for
/// viewers without DejaVu Sans, and the figure's title as the document's title.
fn finish(svg: String, w: f64, h: f64, title: &str, width_mm: f64) -> String {
    let (wu, hu) = (w.round() as u32, h.round() as u32);
    // Exactly the width asked; the height in the drawing's proportion.
    let h_mm = f64::from(hu) * width_mm / f64::from(wu);
    let svg = svg.replacen(
        &format!("width=\"{wu}\" height=\"{hu}\""),
        &format!("width=\"{width_mm:.2}mm\" height=\"{h_mm:.2}mm\""),
        1,
    );
    let svg = svg.replace(
        &format!("font-family=\"{FONT_FAMILY}\""),
        &format!("font-family=\"{FONT_FAMILY}, Verdana, sans-serif\""),
    );
    // The title right after the root element's opening tag.
    match svg
        .find("<svg")
        .and_then(|s| svg[s..].find('>').map(|e| s + e + 1))
    {
        Some(at) if !title.is_empty() => {
            format!(
                "{}\n<title>{}</title>{}",
                &svg[..at],
                escape(title),
                &svg[at..]
            )
        }
        _ => svg,
    }
}

/// `text` with `&`, `<`, `>`, `"` and `'` replaced by their character references: safe in
/// element content and in quoted attribute values.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len() + text.len() / 8);
    for ch in text.chars() {
        match ch {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// A value on an axis in the axis' drawing coordinate (`log10` on a log axis).
fn to_axis(a: &Axis, v: f64) -> Option<f64> {
    match a.scale {
        Scale::Linear => v.is_finite().then_some(v),
        Scale::Log10 => (v.is_finite() && v > 0.0).then(|| v.log10()),
    }
}

/// The drawn range of an axis: its zoom, or the data's extent (padded on linear axes).
fn axis_range(a: &Axis, data: impl Iterator<Item = f64>, pad: bool) -> [f64; 2] {
    if let Some([lo, hi]) = a.range
        && let (Some(lo), Some(hi)) = (to_axis(a, lo), to_axis(a, hi))
        && hi > lo
    {
        return [lo, hi];
    }
    if !a.categories.is_empty() {
        return [-0.5, a.categories.len() as f64 - 0.5];
    }
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in data.filter_map(|v| to_axis(a, v)) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !(lo.is_finite() && hi.is_finite()) {
        return [0.0, 1.0];
    }
    if hi - lo < 1e-12 * (1.0 + lo.abs()) {
        let d = if lo == 0.0 { 1.0 } else { 0.05 * lo.abs() };
        return [lo - d, hi + d];
    }
    if pad && a.scale == Scale::Linear {
        let d = 0.04 * (hi - lo);
        [lo - d, hi + d]
    } else {
        [lo, hi]
    }
}

/// Major and minor marks of an axis in drawing coordinates, and the labelling step.
fn marks(a: &Axis, r: [f64; 2]) -> (Vec<f64>, Vec<f64>, f64) {
    if !a.categories.is_empty() {
        return (
            (0..a.categories.len()).map(|k| k as f64).collect(),
            Vec::new(),
            1.0,
        );
    }
    match a.scale {
        Scale::Log10 => {
            let (major, light) = log_marks(r[0], r[1]);
            (major, light, 1.0)
        }
        Scale::Linear => linear_marks(r[0], r[1]),
    }
}

fn label_of(a: &Axis, v: f64, step: f64) -> String {
    if !a.categories.is_empty() {
        let k = v.round();
        return if (v - k).abs() < 1e-9 && k >= 0.0 {
            a.categories.get(k as usize).cloned().unwrap_or_default()
        } else {
            String::new()
        };
    }
    match a.scale {
        Scale::Log10 => format_hz(10f64.powf(v)),
        Scale::Linear => linear_label(v, step),
    }
}

/// Every point of a panel, for its extent: series, bars (from 0), cells, reference lines.
fn extent(p: &Panel) -> (Vec<f64>, Vec<f64>) {
    let mut xs = Vec::new();
    let mut ys = Vec::new();
    // With an x range, the y axis fits what is inside it.
    let in_x = |x: f64| p.x.range.is_none_or(|r| x >= r[0] && x <= r[1]);
    for s in &p.series {
        for q in s.points.iter().filter(|q| in_x(q[0])) {
            xs.push(q[0]);
            ys.push(q[1]);
        }
    }
    for b in &p.bars {
        ys.push(b.value);
        ys.push(0.0);
    }
    if let Some(h) = &p.heat {
        for cell in &h.cells {
            xs.extend(cell.x);
            ys.extend(cell.y);
        }
    }
    for l in &p.lines {
        if l.horizontal {
            ys.push(l.value);
        } else {
            xs.push(l.value);
        }
    }
    (xs, ys)
}

/// A polyline in drawing coordinates clipped to the box `[x, y]`: the pieces inside it.
fn clip(points: &[[f64; 2]], x: [f64; 2], y: [f64; 2]) -> Vec<Vec<(f64, f64)>> {
    let inside = |p: [f64; 2]| p[0] >= x[0] && p[0] <= x[1] && p[1] >= y[0] && p[1] <= y[1];
    // Liang–Barsky on one segment: the part of a→b inside, as parameters.
    let segment = |a: [f64; 2], b: [f64; 2]| -> Option<(f64, f64)> {
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        for (p, q) in [
            (-dx, a[0] - x[0]),
            (dx, x[1] - a[0]),
            (-dy, a[1] - y[0]),
            (dy, y[1] - a[1]),
        ] {
            if p == 0.0 {
                if q < 0.0 {
                    return None;
                }
            } else {
                let r = q / p;
                if p < 0.0 {
                    t0 = t0.max(r);
                } else {
                    t1 = t1.min(r);
                }
            }
        }
        (t0 <= t1).then_some((t0, t1))
    };
    let at =
        |a: [f64; 2], b: [f64; 2], t: f64| (a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]));
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut cur: Vec<(f64, f64)> = Vec::new();
    if points.len() == 1 && inside(points[0]) {
        return vec![vec![(points[0][0], points[0][1])]];
    }
    for w in points.windows(2) {
        let (a, b) = (w[0], w[1]);
        match segment(a, b) {
            Some((t0, t1)) => {
                if cur.is_empty() || t0 > 0.0 {
                    if !cur.is_empty() {
                        out.push(std::mem::take(&mut cur));
                    }
                    cur.push(at(a, b, t0));
                }
                cur.push(at(a, b, t1));
                if t1 < 1.0 {
                    out.push(std::mem::take(&mut cur));
                }
            }
            None => {
                if !cur.is_empty() {
                    out.push(std::mem::take(&mut cur));
                }
            }
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

/// Vertices of a marker of radius `r` around the origin (closed shapes) or its strokes.
fn marker_shape(m: Marker, r: f64) -> (bool, Vec<Vec<(i32, i32)>>) {
    let p = |x: f64, y: f64| ((x * r).round() as i32, (y * r).round() as i32);
    let polygon = |n: usize, phase: f64, scale: f64| -> Vec<(i32, i32)> {
        (0..=n)
            .map(|k| {
                let a = phase + std::f64::consts::TAU * k as f64 / n as f64;
                p(scale * a.cos(), scale * a.sin())
            })
            .collect()
    };
    use std::f64::consts::FRAC_PI_2;
    match m {
        Marker::Circle => (true, vec![polygon(16, 0.0, 1.0)]),
        Marker::Square => (
            true,
            vec![vec![
                p(-0.85, -0.85),
                p(0.85, -0.85),
                p(0.85, 0.85),
                p(-0.85, 0.85),
                p(-0.85, -0.85),
            ]],
        ),
        Marker::TriangleUp => (true, vec![polygon(3, -FRAC_PI_2, 1.2)]),
        Marker::TriangleDown => (true, vec![polygon(3, FRAC_PI_2, 1.2)]),
        Marker::Diamond => (true, vec![polygon(4, 0.0, 1.2)]),
        Marker::Pentagon => (true, vec![polygon(5, -FRAC_PI_2, 1.1)]),
        Marker::TriangleLeft => (true, vec![polygon(3, std::f64::consts::PI, 1.2)]),
        Marker::TriangleRight => (true, vec![polygon(3, 0.0, 1.2)]),
        Marker::Star => {
            let pts = (0..=10)
                .map(|k| {
                    let a = -FRAC_PI_2 + std::f64::consts::PI * k as f64 / 5.0;
                    let s = if k % 2 == 0 { 1.5 } else { 0.6 };
                    p(s * a.cos(), s * a.sin())
                })
                .collect();
            (true, vec![pts])
        }
        Marker::Cross => (
            false,
            vec![
                vec![p(-1.0, -1.0), p(1.0, 1.0)],
                vec![p(-1.0, 1.0), p(1.0, -1.0)],
            ],
        ),
        Marker::Plus => (
            false,
            vec![
                vec![p(-1.2, 0.0), p(1.2, 0.0)],
                vec![p(0.0, -1.2), p(0.0, 1.2)],
            ],
        ),
    }
}

/// Draw marker `m` at backend point `at` of `area` (hollow: white inside, coloured edge; a
/// star is filled).
fn draw_marker(
    c: &Ctx,
    area: &Area,
    m: Marker,
    radius_pt: f64,
    at: (i32, i32),
    colour: RGBColor,
) -> Result<(), FigureError> {
    let r = c.pt(radius_pt);
    let (closed, paths) = marker_shape(m, r);
    let shift = |v: &Vec<(i32, i32)>| -> Vec<(i32, i32)> {
        v.iter().map(|(x, y)| (x + at.0, y + at.1)).collect()
    };
    let edge = ShapeStyle::from(&colour).stroke_width(c.stroke(0.7));
    for path in &paths {
        let pts = shift(path);
        if closed {
            let fill = if m == Marker::Star { colour } else { WHITE };
            area.draw(&Polygon::new(pts.clone(), fill.filled()))
                .map_err(draw_err)?;
        }
        area.draw(&PathElement::new(pts, edge)).map_err(draw_err)?;
    }
    Ok(())
}

/// Draw a line through backend points in `dash` style.
fn draw_line(
    c: &Ctx,
    area: &Area,
    pts: Vec<(i32, i32)>,
    dash: Dash,
    style: ShapeStyle,
) -> Result<(), FigureError> {
    match dash {
        Dash::Solid => area.draw(&PathElement::new(pts, style)),
        Dash::Dashed => area.draw(&DashedPathElement::new(pts, c.px(4.0), c.px(2.2), style)),
        Dash::Dotted => area.draw(&DashedPathElement::new(pts, c.px(0.9), c.px(1.6), style)),
        Dash::None => Ok(()),
    }
    .map_err(draw_err)
}

/// The drawn ranges of a panel's axes.
fn ranges(p: &Panel) -> ([f64; 2], [f64; 2]) {
    let (xs, ys) = extent(p);
    (
        axis_range(&p.x, xs.into_iter(), false),
        axis_range(&p.y, ys.into_iter(), true),
    )
}

/// Room left of a panel for its widest y label and the rotated axis title, units.
fn y_area_of(c: &Ctx, p: &Panel) -> f64 {
    let (_, yr) = ranges(p);
    let (ymaj, _, ystep) = marks(&p.y, yr);
    let widest = ymaj
        .iter()
        .map(|v| c.measure(&label_of(&p.y, *v, ystep), 1.0, false))
        .fold(0.0, f64::max);
    widest + c.line_height(1.0) + c.pt(5.0)
}

/// Draw panel `p` into `area`, `y_area` units left of the plot for the y axis (the same for
/// every panel of a figure, so stacked panels share their x positions).
fn draw_panel(c: &Ctx, area: &Area, p: &Panel, y_area: f64) -> Result<(), FigureError> {
    let (xr, yr) = ranges(p);
    let (xmaj, xlight, xstep) = marks(&p.x, xr);
    let (ymaj, ylight, ystep) = marks(&p.y, yr);
    let x_area = 2.0 * c.line_height(1.0);
    let (area, bar_area) = if p.heat.is_some() {
        let w = area.dim_in_pixel().0 as f64;
        let bar_w = (c.pt(14.0) + 4.0 * c.font).min(0.3 * w);
        let (a, b) = area.split_horizontally((w - bar_w).round() as i32);
        (a, Some(b))
    } else {
        (area.clone(), None)
    };
    let mut builder = ChartBuilder::on(&area);
    if !p.title.is_empty() {
        builder.caption(&p.title, c.text(1.0, true));
    }
    let mut chart = builder
        .margin_top(c.px(2.0))
        .margin_right(c.px(6.0))
        .x_label_area_size(x_area as i32)
        .y_label_area_size(y_area as i32)
        .build_cartesian_2d(
            Marked {
                lo: xr[0],
                hi: xr[1],
                major: xmaj,
                light: xlight,
            },
            Marked {
                lo: yr[0],
                hi: yr[1],
                major: ymaj,
                light: ylight,
            },
        )
        .map_err(draw_err)?;
    let xfmt = |v: &f64| label_of(&p.x, *v, xstep);
    let yfmt = |v: &f64| label_of(&p.y, *v, ystep);
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(p.x.label.as_str())
        .y_desc(p.y.label.as_str())
        .x_label_formatter(&xfmt)
        .y_label_formatter(&yfmt)
        .label_style(c.text(1.0, false))
        .axis_desc_style(c.text(1.0, false))
        .bold_line_style(RGBColor(200, 200, 200).stroke_width(c.stroke(0.35)))
        .light_line_style(RGBColor(232, 232, 232).stroke_width(c.stroke(0.3)))
        .axis_style(BLACK.stroke_width(c.stroke(0.6)))
        .set_all_tick_mark_size(c.px(2.0));
    if !p.x.categories.is_empty() {
        mesh.disable_x_mesh();
    }
    mesh.draw().map_err(draw_err)?;

    let data = chart.plotting_area();
    let base = data.get_base_pixel();
    let to_px = |x: f64, y: f64| {
        let (a, b) = data.map_coordinate(&(x, y));
        (a - base.0, b - base.1)
    };
    let plot = &data.strip_coord_spec();
    let cols = ((plot.dim_in_pixel().0 as f64) / c.pt(0.5)).max(8.0) as usize;

    if let (Some(h), Some(bar)) = (&p.heat, &bar_area) {
        for cell in &h.cells {
            let (Some(x0), Some(x1), Some(y0), Some(y1)) = (
                to_axis(&p.x, cell.x[0]),
                to_axis(&p.x, cell.x[1]),
                to_axis(&p.y, cell.y[0]),
                to_axis(&p.y, cell.y[1]),
            ) else {
                continue;
            };
            let colour = heat_colour(h, cell.value);
            let (a, b) = (to_px(x0, y0), to_px(x1, y1));
            plot.draw(&Rectangle::new([a, b], colour.filled()))
                .map_err(draw_err)?;
        }
        draw_colour_bar(c, bar, h, x_area)?;
    }

    for b in &p.bars {
        let slots = b.slots.max(1) as f64;
        let width = 0.8 / slots;
        let x0 = b.category as f64 - 0.4 + width * b.slot as f64;
        let (Some(v), true) = (to_axis(&p.y, b.value), b.value.is_finite()) else {
            continue;
        };
        let base = yr[0].max(0.0).min(yr[1]);
        let v = v.clamp(yr[0], yr[1]);
        let (a, bb) = (to_px(x0, base), to_px(x0 + width, v));
        let colour = rgb(b.colour);
        plot.draw(&Rectangle::new([a, bb], colour.filled()))
            .map_err(draw_err)?;
        plot.draw(&Rectangle::new([a, bb], BLACK.stroke_width(c.stroke(0.4))))
            .map_err(draw_err)?;
        if let Some(m) = b.marker {
            draw_marker(c, plot, m, 2.0, to_px(x0 + width / 2.0, v), BLACK)?;
        }
    }

    for l in &p.lines {
        let pts = if l.horizontal {
            match to_axis(&p.y, l.value) {
                Some(v) if v >= yr[0] && v <= yr[1] => vec![to_px(xr[0], v), to_px(xr[1], v)],
                _ => continue,
            }
        } else {
            match to_axis(&p.x, l.value) {
                Some(v) if v >= xr[0] && v <= xr[1] => vec![to_px(v, yr[0]), to_px(v, yr[1])],
                _ => continue,
            }
        };
        draw_line(
            c,
            plot,
            pts,
            Dash::Dashed,
            BLACK.stroke_width(c.stroke(0.6)),
        )?;
    }

    for (k, s) in p.series.iter().enumerate() {
        draw_series(c, plot, p, s, k, xr, yr, cols, &to_px)?;
    }

    draw_notes(c, plot, p, xr, yr, &to_px)?;
    Ok(())
}

/// The notes (point labels) beside their points: each at the first of a few positions
/// around its point whose box overlaps no label placed before, no labelled point and
/// stays inside the plot; where none is free, the first position.
fn draw_notes(
    c: &Ctx,
    plot: &Area,
    p: &Panel,
    xr: [f64; 2],
    yr: [f64; 2],
    to_px: &dyn Fn(f64, f64) -> (i32, i32),
) -> Result<(), FigureError> {
    type Box = [f64; 4];
    let overlap = |a: &Box, b: &Box| a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3];
    let at: Vec<Option<(f64, f64)>> = p
        .notes
        .iter()
        .map(|n| {
            let (x, y) = (to_axis(&p.x, n.at[0])?, to_axis(&p.y, n.at[1])?);
            (x >= xr[0] && x <= xr[1] && y >= yr[0] && y <= yr[1]).then(|| {
                let (a, b) = to_px(x, y);
                (f64::from(a), f64::from(b))
            })
        })
        .collect();
    let r = c.pt(3.5);
    let markers: Vec<Box> = at
        .iter()
        .flatten()
        .map(|(x, y)| [x - r, y - r, x + r, y + r])
        .collect();
    let (w_plot, h_plot) = plot.dim_in_pixel();
    let (w_plot, h_plot) = (f64::from(w_plot), f64::from(h_plot));
    let h = c.line_height(0.9);
    let gap = c.pt(4.0);
    let mut placed: Vec<Box> = Vec::new();
    for (n, pos) in p.notes.iter().zip(&at) {
        let Some((x, y)) = *pos else { continue };
        let w = c.measure(&n.text, 0.9, false);
        let candidates = [
            (x + gap, y - 0.1 * h),
            (x + gap, y - 0.9 * h),
            (x - gap - w, y - 0.1 * h),
            (x - gap - w, y - 0.9 * h),
            (x - 0.5 * w, y + gap),
            (x - 0.5 * w, y - gap - h),
            (x + gap, y + 0.9 * h),
            (x + gap, y - 1.9 * h),
            (x - gap - w, y + 0.9 * h),
            (x - gap - w, y - 1.9 * h),
        ];
        let boxed = |(bx, by): (f64, f64)| [bx, by, bx + w, by + h];
        let free = |b: &Box| {
            b[0] >= 0.0
                && b[1] >= 0.0
                && b[2] <= w_plot
                && b[3] <= h_plot
                && !placed.iter().any(|q| overlap(q, b))
                && !markers.iter().any(|q| overlap(q, b))
        };
        let chosen = candidates
            .iter()
            .map(|q| boxed(*q))
            .find(|b| free(b))
            .unwrap_or_else(|| boxed(candidates[0]));
        plot.draw_text(
            &n.text,
            &c.text(0.9, false),
            (chosen[0] as i32, chosen[1] as i32),
        )
        .map_err(draw_err)?;
        placed.push(chosen);
    }
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn draw_series(
    c: &Ctx,
    plot: &Area,
    p: &Panel,
    s: &Series,
    k: usize,
    xr: [f64; 2],
    yr: [f64; 2],
    cols: usize,
    to_px: &dyn Fn(f64, f64) -> (i32, i32),
) -> Result<(), FigureError> {
    let pts: Vec<[f64; 2]> = s
        .points
        .iter()
        .filter_map(|q| Some([to_axis(&p.x, q[0])?, to_axis(&p.y, q[1])?]))
        .collect();
    let colour = rgb(s.colour);
    let style = ShapeStyle::from(&colour).stroke_width(c.stroke(s.width_pt));
    if s.dash != Dash::None {
        for piece in clip(&super::thin::thin_columns(&pts, xr, cols), xr, yr) {
            let px: Vec<(i32, i32)> = piece.iter().map(|(x, y)| to_px(*x, *y)).collect();
            draw_line(c, plot, px, s.dash, style)?;
        }
    }
    if let Some(m) = s.marker {
        let inside: Vec<[f64; 2]> = pts
            .into_iter()
            .filter(|q| q[0] >= xr[0] && q[0] <= xr[1] && q[1] >= yr[0] && q[1] <= yr[1])
            .collect();
        let every = s.marker_every.max(1);
        // Markers of successive series start at different points so they do not overlap.
        let phase = if every > 1 {
            (k * every / 3 + every / 2) % every
        } else {
            0
        };
        for q in inside.iter().skip(phase).step_by(every) {
            draw_marker(c, plot, m, s.marker_pt, to_px(q[0], q[1]), colour)?;
        }
    }
    Ok(())
}

/// Colour of a heat-map value: blue below the centre, red above, white at it (a diverging
/// scale readable in grey as darker away from the centre).
pub(crate) fn heat_colour(h: &HeatMap, v: f64) -> RGBColor {
    let rgb = heat_rgb(h.centre, h.range, v);
    RGBColor(rgb[0], rgb[1], rgb[2])
}

/// The diverging scale of the heat maps (the window's too) as RGB: white (247) at
/// `centre`, a deep blue at `range[0]` and below, a deep red at `range[1]` and above; grey
/// for a non-finite value.
pub fn heat_rgb(centre: f64, range: [f64; 2], v: f64) -> [u8; 3] {
    if !v.is_finite() {
        return [190, 190, 190];
    }
    let t = if v < centre {
        -((centre - v) / (centre - range[0]).max(1e-9)).clamp(0.0, 1.0)
    } else {
        ((v - centre) / (range[1] - centre).max(1e-9)).clamp(0.0, 1.0)
    } as f32;
    let (cold, hot, white) = ([33.0, 102.0, 172.0], [178.0, 24.0, 43.0], 247.0_f32);
    let mix = |a: [f32; 3], s: f32| a.map(|x| (white + (x - white) * s) as u8);
    if t < 0.0 { mix(cold, -t) } else { mix(hot, t) }
}

fn draw_colour_bar(c: &Ctx, area: &Area, h: &HeatMap, x_area: f64) -> Result<(), FigureError> {
    let lo = h.range[0].min(h.centre);
    let hi = h.range[1].max(h.centre);
    let (hi, lo) = if hi > lo { (hi, lo) } else { (lo + 1.0, lo) };
    let (maj, _, step) = linear_marks(lo, hi);
    let mut chart = ChartBuilder::on(area)
        .margin_top(c.px(14.0))
        .margin_right(c.px(2.0))
        .x_label_area_size(x_area as i32)
        .right_y_label_area_size((3.2 * c.font) as i32)
        .build_cartesian_2d(
            0.0..1.0,
            Marked {
                lo,
                hi,
                major: maj,
                light: Vec::new(),
            },
        )
        .map_err(draw_err)?;
    let n = 64;
    for k in 0..n {
        let a = lo + (hi - lo) * k as f64 / n as f64;
        let b = lo + (hi - lo) * (k + 1) as f64 / n as f64;
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(0.0, a), (1.0, b)],
                heat_colour(h, 0.5 * (a + b)).filled(),
            )))
            .map_err(draw_err)?;
    }
    let yfmt = |v: &f64| linear_label(*v, step);
    chart
        .configure_mesh()
        .disable_x_mesh()
        .disable_y_mesh()
        .x_labels(0)
        .y_label_formatter(&yfmt)
        .label_style(c.text(0.9, false))
        .axis_style(BLACK.stroke_width(c.stroke(0.5)))
        .draw()
        .map_err(draw_err)?;
    area.draw_text(&h.label, &c.text(0.9, false), (0, 0))
        .map_err(draw_err)?;
    Ok(())
}

fn draw_legend(
    c: &Ctx,
    area: &Area,
    entries: &[LegendEntry],
    rows: &[Vec<usize>],
) -> Result<(), FigureError> {
    let lh = c.line_height(1.0);
    let mid = plotters::style::text_anchor::Pos::new(
        plotters::style::text_anchor::HPos::Left,
        plotters::style::text_anchor::VPos::Center,
    );
    for (r, row) in rows.iter().enumerate() {
        let y = (r as f64 * lh + lh / 2.0) as i32;
        let mut x = 0.0;
        for &i in row {
            let e = &entries[i];
            let colour = rgb(e.colour);
            let style = ShapeStyle::from(&colour).stroke_width(c.stroke(1.2));
            let x0 = x as i32;
            let x1 = (x + c.pt(SAMPLE_PT)) as i32;
            if e.dash != Dash::None {
                draw_line(c, area, vec![(x0, y), (x1, y)], e.dash, style)?;
            }
            if let Some(m) = e.marker {
                draw_marker(c, area, m, 2.0, ((x0 + x1) / 2, y), colour)?;
            }
            area.draw_text(&e.name, &c.text(1.0, false).pos(mid), (x1 + c.px(4.0), y))
                .map_err(draw_err)?;
            x += entry_width(c, e);
        }
    }
    Ok(())
}

/// The columns' widths of a table at full size, the padding between them, and the scale a
/// table wider than `width` is drawn at.
fn table_layout(c: &Ctx, t: &Table, width: f64) -> (Vec<f64>, f64, f64) {
    let ncol = t
        .header
        .len()
        .max(t.rows.iter().map(Vec::len).max().unwrap_or(0));
    let pad = c.pt(6.0);
    let mut widths = vec![0.0f64; ncol];
    for (j, h) in t.header.iter().enumerate() {
        widths[j] = widths[j].max(c.measure(h, 1.0, true));
    }
    for row in &t.rows {
        for (j, v) in row.iter().enumerate() {
            widths[j] = widths[j].max(c.measure(v, 1.0, false));
        }
    }
    let total: f64 = widths.iter().sum::<f64>() + pad * ncol as f64;
    // A table wider than the figure is drawn smaller.
    (widths, pad, (width / total).min(1.0))
}

/// The height a table takes: its rows at the line height of its scale.
fn table_height(c: &Ctx, t: &Table, width: f64) -> f64 {
    let (_, _, scale) = table_layout(c, t, width);
    (t.rows.len() + 1) as f64 * c.line_height(1.0) * 1.15 * scale.max(0.6) + c.pt(6.0)
}

fn draw_table(c: &Ctx, area: &Area, t: &Table, width: f64) -> Result<(), FigureError> {
    let (widths, pad, scale) = table_layout(c, t, width);
    let ncol = widths.len();
    if ncol == 0 {
        return Ok(());
    }
    let total: f64 = widths.iter().sum::<f64>() + pad * ncol as f64;
    let lh = c.line_height(1.0) * 1.15 * scale.max(0.6);
    let mid = plotters::style::text_anchor::Pos::new(
        plotters::style::text_anchor::HPos::Left,
        plotters::style::text_anchor::VPos::Center,
    );
    let rule = |y: f64, w: f64| {
        area.draw(&PathElement::new(
            vec![(0, y as i32), ((total * scale) as i32, y as i32)],
            BLACK.stroke_width(c.stroke(w)),
        ))
        .map_err(draw_err)
    };
    let mut y = c.pt(2.0);
    rule(y, 0.8)?;
    // Columns of numbers are right-aligned.
    let numeric: Vec<bool> = (0..ncol)
        .map(|j| {
            let mut cells = t
                .rows
                .iter()
                .filter_map(|r| r.get(j))
                .filter(|v| !v.is_empty() && *v != "-");
            let first = cells.next();
            first.is_some()
                && first.into_iter().chain(cells).all(|v| {
                    v.trim_start_matches(['+', '-', '−'])
                        .starts_with(|ch: char| ch.is_ascii_digit())
                })
        })
        .collect();
    let right = plotters::style::text_anchor::Pos::new(
        plotters::style::text_anchor::HPos::Right,
        plotters::style::text_anchor::VPos::Center,
    );
    let draw_row = |cells: &[String], y: f64, bold_at: &dyn Fn(usize) -> bool| {
        let mut x = 0.0;
        for (j, v) in cells.iter().enumerate() {
            let (st, tx) = if numeric[j] {
                (c.text(scale, bold_at(j)).pos(right), x + widths[j] * scale)
            } else {
                (c.text(scale, bold_at(j)).pos(mid), x)
            };
            area.draw_text(v, &st, (tx as i32, (y + lh / 2.0) as i32))
                .map_err(draw_err)?;
            x += (widths[j] + pad) * scale;
        }
        Ok::<(), FigureError>(())
    };
    draw_row(&t.header, y, &|_| true)?;
    y += lh;
    rule(y, 0.5)?;
    for (i, row) in t.rows.iter().enumerate() {
        // A hairline before each group (a row whose first cell names it).
        if i > 0 && row.first().is_some_and(|v| !v.is_empty()) {
            area.draw(&PathElement::new(
                vec![(0, y as i32), ((total * scale) as i32, y as i32)],
                RGBColor(190, 190, 190).stroke_width(c.stroke(0.3)),
            ))
            .map_err(draw_err)?;
        }
        draw_row(row, y, &|j| t.bold.contains(&(i, j)))?;
        y += lh;
    }
    rule(y, 0.8)?;
    Ok(())
}
