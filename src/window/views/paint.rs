//! The window's painter of a figure: what `figure::build` made of the results (panels,
//! axes, series with their dash and marker, bars, heat-map cells, reference lines, notes,
//! tables, legend entries) drawn with egui_plot. The print painter draws the same figure
//! as SVG, so the screen and the exported figure cannot disagree; a view adds only its
//! controls.

use egui::{Color32, RichText, Ui};
use egui_plot::{
    Bar, BarChart, HLine, HoverPosition, Line, LineStyle, MarkerShape, Plot, PlotPoint, PlotPoints,
    Points, Polygon, Text, VLine,
};

use super::axes::{log_grid, log_tick, log_value_grid, log_value_tick, nice_grid, nice_tick};
use super::shared::{
    Built, LEGEND_WIDTH, Painted, PanelFacts, TabOutput, ViewCtx, color32, empty_hint, from_plot,
    legend_with, plot_id, stale_banner, stale_color, to_plot,
};
use suspension_print::figure::thin::thin_known;
use suspension_print::figure::ticks::four_digits;
use suspension_print::figure::views::View;
use suspension_print::figure::{
    Dash, Figure, FigureKind, FigureView, Marker, Panel, Scale, Series, heat_rgb,
};

/// How a figure is laid out on screen.
#[derive(Clone, Copy, Debug)]
pub struct Layout {
    /// Panels side by side (the damper loops) instead of stacked.
    pub side_by_side: bool,
    /// Height left for the plots, points.
    pub height: f32,
    /// The legend beside the plots.
    pub legend: bool,
}

/// The id of panel `i` of a figure `kind` (the *Figure…* export reads each plot's zoom by it).
pub fn panel_plot_id(kind: FigureKind, i: usize) -> egui::Id {
    plot_id(("figure", kind.slug(), i))
}

/// The unit of an axis label: what its last brackets hold ("frequency [Hz]" → "Hz").
fn unit_of(label: &str) -> &str {
    match (label.rfind('['), label.rfind(']')) {
        // A dimensionless "[-]" reads as no unit.
        (Some(a), Some(b)) if b > a && &label[a + 1..b] != "-" => &label[a + 1..b],
        _ => "",
    }
}

fn shape_of(m: Marker) -> MarkerShape {
    match m {
        Marker::Circle => MarkerShape::Circle,
        Marker::Square => MarkerShape::Square,
        Marker::TriangleUp => MarkerShape::Up,
        Marker::Diamond => MarkerShape::Diamond,
        Marker::TriangleDown => MarkerShape::Down,
        Marker::Cross => MarkerShape::Cross,
        Marker::Plus => MarkerShape::Plus,
        Marker::Pentagon | Marker::Star => MarkerShape::Asterisk,
        Marker::TriangleLeft => MarkerShape::Left,
        Marker::TriangleRight => MarkerShape::Right,
    }
}

/// A figure's colour on screen: the print black is the text colour (light on the dark
/// theme).
fn screen(rgb: [u8; 3], fg: Color32) -> Color32 {
    if rgb == [0, 0, 0] { fg } else { color32(rgb) }
}

/// A series' colour on screen and its legend name, faded and marked when stale.
fn look(s: &Series, fg: Color32) -> (Color32, String) {
    let c = screen(s.colour, fg);
    if s.stale {
        (stale_color(c), format!("{} (stale)", s.name))
    } else {
        (c, s.name.clone())
    }
}

/// Paint `fig` (the figure `kind` of the view), the variants' legend beside it (a click
/// hides a variant everywhere: `opts.hidden`) with the figure's style keys under it.
pub fn paint(
    ui: &mut Ui,
    cx: &ViewCtx,
    built: &Built,
    kind: FigureKind,
    opts: &mut FigureView,
    layout: Layout,
    to: &mut TabOutput,
) {
    let fig = &*built.figure;
    let n = fig.panels.len();
    if n == 0 {
        // A table figure (the checks, the modes): each row is an item of the tab.
        for (k, t) in fig.tables.iter().enumerate() {
            paint_table(ui, cx, (kind, k), t, Some(&mut *to));
        }
        return;
    }
    // Panels side by side take the whole width; their legend goes under them.
    let beside = layout.legend && !layout.side_by_side;
    // A legend with a figure after each name ("skyhook — 0.842 m/s² RMS") is wider.
    let wide = fig
        .legend
        .iter()
        .any(|e| e.variant.is_some() && e.name.contains(" — "));
    let legend_inner = if wide {
        LEGEND_WIDTH + 50.0
    } else {
        LEGEND_WIDTH
    };
    let legend_w = if beside { legend_inner + 16.0 } else { 0.0 };

    let width = (cx.size.x - legend_w - 12.0).max(240.0);
    // Stacked panels share the x axis when they plot the same quantity (a gain and its
    // phase, the signals of a time test): linked, with one y-axis width so the x values
    // line up.
    let same_x = fig
        .panels
        .windows(2)
        .all(|w| w[0].x.label == w[1].x.label && w[0].x.scale == w[1].x.scale);
    let link =
        (!layout.side_by_side && n > 1 && same_x).then(|| egui::Id::unique(("link", kind.slug())));
    let title_h = 22.0;
    let total_weight: f64 = fig.panels.iter().map(|p| p.weight).sum::<f64>().max(1e-9);
    let heights: Vec<f32> = fig
        .panels
        .iter()
        .map(|p| {
            if layout.side_by_side {
                (layout.height - title_h).max(160.0)
            } else {
                let share = (p.weight / total_weight) as f32;
                ((layout.height - title_h * n as f32) * share).max(150.0)
            }
        })
        .collect();
    let plot_w = if layout.side_by_side {
        ((width - 12.0 * (n as f32 - 1.0)) / n as f32).max(200.0)
    } else {
        width
    };
    let r = ui.horizontal_top(|ui| {
        let mut panels = |ui: &mut Ui| {
            for (i, panel) in fig.panels.iter().enumerate() {
                let section = ui.vertical(|ui| {
                    ui.set_width(plot_w);
                    // The y axis's title is set level beside the panel's title, not rotated
                    // along the axis: egui's rotated text drops combining marks (the dots
                    // of z̈), and a narrow plot keeps its width for the data.
                    ui.horizontal(|ui| {
                        if panel.title.is_empty() {
                            ui.label(RichText::new(&panel.y.label).weak());
                        } else {
                            ui.label(RichText::new(&panel.title).strong());
                            ui.label(RichText::new(format!("· {}", panel.y.label)).weak());
                        }
                    });
                    if let Some(h) = &panel.heat {
                        heat_scale(ui, h);
                    }
                    let facts = &built.panels[i];
                    paint_panel(
                        ui, kind, i, panel, facts, cx.record, heights[i], plot_w, link, to,
                    );
                });
                to.grow(section.response.rect);
            }
        };
        if layout.side_by_side {
            ui.horizontal_top(|ui| panels(ui));
        } else {
            ui.vertical(|ui| {
                ui.set_width(width);
                panels(ui);
            });
        }
        if beside {
            ui.vertical(|ui| {
                if !fig.legend.iter().any(|e| e.variant.is_some()) {
                    style_keys(ui, fig);
                    return;
                }
                // What the figure writes after a variant's name ("skyhook — 0.842 m/s² RMS").
                let extra = |i: usize| {
                    let v = cx.project.variants.get(i)?;
                    let e = fig.legend.iter().find(|e| e.variant == Some(i))?;
                    e.name
                        .strip_prefix(&format!("{} — ", v.name))
                        .map(str::to_string)
                };
                legend_with(ui, cx.project, opts, to, legend_inner, &extra);
                style_keys(ui, fig);
            });
        }
    });
    to.grow(r.response.rect);
    if layout.legend && !beside {
        let r = ui.vertical(|ui| style_keys(ui, fig));
        to.grow(r.response.rect);
    }
    for (k, t) in fig.tables.iter().enumerate() {
        ui.add_space(6.0);
        paint_table(ui, cx, (kind, k), t, None);
    }
}

/// The colour scale of a heat map: swatches from its lowest through its centre to its
/// highest value, each with its number.
fn heat_scale(ui: &mut Ui, h: &suspension_print::figure::HeatMap) {
    ui.horizontal(|ui| {
        ui.label(RichText::new(format!("{}:", h.label)).small().weak());
        let [lo, hi] = h.range;
        for k in 0..=4 {
            let v = lo + (hi - lo) * k as f64 / 4.0;
            let (rect, _) = ui.allocate_exact_size(egui::vec2(18.0, 10.0), egui::Sense::hover());
            ui.painter()
                .rect_filled(rect, 0.0, color32(heat_rgb(h.centre, h.range, v)));
            ui.label(RichText::new(four_digits(v)).small());
        }
    });
}

/// The figure's legend entries that stand for no variant (line styles, the road).
fn style_keys(ui: &mut Ui, fig: &Figure) {
    for e in fig.legend.iter().filter(|e| e.variant.is_none()) {
        ui.horizontal(|ui| {
            let (rect, _) = ui.allocate_exact_size(egui::vec2(16.0, 10.0), egui::Sense::hover());
            // Black in print is the text colour on screen, as for the series themselves.
            let c = screen(e.colour, ui.visuals().text_color());
            let y = rect.center().y;
            let stroke = egui::Stroke::new(1.5, c);
            match e.dash {
                Dash::Solid => {
                    ui.painter()
                        .line_segment([rect.left_center(), rect.right_center()], stroke);
                }
                Dash::Dashed | Dash::Dotted => {
                    let step = if e.dash == Dash::Dashed { 5.0 } else { 2.5 };
                    let mut x = rect.left();
                    while x < rect.right() {
                        let end = (x + step * 0.6).min(rect.right());
                        ui.painter()
                            .line_segment([egui::pos2(x, y), egui::pos2(end, y)], stroke);
                        x += step;
                    }
                }
                Dash::None if e.marker == Some(Marker::Diamond) => {
                    let m = rect.center();
                    let r = 4.0;
                    ui.painter().add(egui::Shape::convex_polygon(
                        vec![
                            m + egui::vec2(0.0, -r),
                            m + egui::vec2(r, 0.0),
                            m + egui::vec2(0.0, r),
                            m + egui::vec2(-r, 0.0),
                        ],
                        c,
                        egui::Stroke::NONE,
                    ));
                }
                Dash::None => {
                    ui.painter().circle_stroke(rect.center(), 3.0, stroke);
                }
            }
            ui.add(egui::Label::new(RichText::new(&e.name).small()).wrap());
        });
    }
}

#[allow(clippy::too_many_arguments)]
fn paint_panel(
    ui: &mut Ui,
    kind: FigureKind,
    i: usize,
    panel: &Panel,
    facts: &PanelFacts,
    record: bool,
    height: f32,
    width: f32,
    link: Option<egui::Id>,
    to: &mut TabOutput,
) {
    let (xs, ys) = (panel.x.scale, panel.y.scale);
    let (x_unit, y_unit) = (
        unit_of(&panel.x.label).to_string(),
        unit_of(&panel.y.label).to_string(),
    );
    let categories = panel.x.categories.clone();
    let labelled = &facts.labelled;
    let mut plot = Plot::new(("figure", kind.slug(), i))
        .id(panel_plot_id(kind, i))
        .height(height)
        .width(width)
        .allow_double_click_reset(true)
        .y_grid_spacer(if ys == Scale::Log10 {
            log_value_grid
        } else {
            nice_grid
        })
        .y_axis_formatter(if ys == Scale::Log10 {
            log_value_tick
        } else {
            nice_tick
        })
        .label_formatter(move |pos: &HoverPosition| {
            let (mut name, p) = super::shared::hovered(pos);
            // A series of a swept quantity names the point nearest the pointer.
            if let Some((_, pts, labels)) =
                labelled.iter().find(|(n, _, _)| name == format!("{n}\n"))
            {
                let nearest = pts
                    .iter()
                    .map(|q| (q[0] - p.x).powi(2) + (q[1] - p.y).powi(2))
                    .enumerate()
                    .min_by(|a, b| a.1.total_cmp(&b.1))
                    .map(|(k, _)| k);
                if let Some(label) = nearest.and_then(|k| labels.get(k)) {
                    name = format!("{label}\n");
                }
            }
            let (x, y) = (from_plot(xs, p.x), from_plot(ys, p.y));
            let x_text = match categories.get(x.round().max(0.0) as usize) {
                Some(c) if !categories.is_empty() => c.clone(),
                _ => format!("{} {x_unit}", four_digits(x)),
            };
            Some(format!("{name}{x_text}\n{} {y_unit}", four_digits(y)))
        });
    // The x axis: its label, its ticks, and labels as close as 30 points (a narrow plot
    // keeps its numbers).
    let x_hints = egui_plot::AxisHints::new_x()
        .label(panel.x.label.clone())
        .label_spacing(30.0..=45.0);
    if !panel.x.categories.is_empty() {
        let names = panel.x.categories.clone();
        plot = plot
            .x_grid_spacer(|input| {
                let (lo, hi) = input.bounds;
                ((lo.ceil() as i64).max(0)..=(hi.floor() as i64))
                    .map(|k| egui_plot::GridMark {
                        value: k as f64,
                        step_size: 1.0,
                    })
                    .collect()
            })
            .custom_x_axes(vec![x_hints.formatter(move |mark, _| {
                let k = mark.value.round();
                if (mark.value - k).abs() < 1e-9 && k >= 0.0 {
                    names.get(k as usize).cloned().unwrap_or_default()
                } else {
                    String::new()
                }
            })]);
    } else if xs == Scale::Log10 {
        plot = plot
            .x_grid_spacer(log_grid)
            .custom_x_axes(vec![x_hints.formatter(log_tick)]);
    } else {
        plot = plot
            .x_grid_spacer(nice_grid)
            .custom_x_axes(vec![x_hints.formatter(nice_tick)]);
    }
    // The axes open on the figure's range, else on its data (5 % either side): never on
    // the labels, which would widen the plot a little more every frame. When that framing
    // changes (results coming in), the plot takes it; a zoom lasts until then, and a
    // double-click returns to it.
    let (fit_x, fit_y) = facts.fit;
    let frame_x = panel
        .x
        .range
        .map(|r| [to_plot(xs, r[0]), to_plot(xs, r[1])])
        .or(fit_x);
    let frame_y = panel
        .y
        .range
        .map(|r| [to_plot(ys, r[0]), to_plot(ys, r[1])])
        .or(fit_y);
    if let Some(r) = frame_x {
        plot = plot.default_x_bounds(r[0], r[1]);
    }
    if let Some(r) = frame_y {
        plot = plot.default_y_bounds(r[0], r[1]);
    }
    let framing = [frame_x, frame_y];
    let framing_id = panel_plot_id(kind, i).with("framing");
    let framed_before: Option<[Option<[f64; 2]>; 2]> = ui.data(|d| d.get_temp(framing_id));
    let reframe = framed_before.is_some() && framed_before != Some(framing);
    if framed_before != Some(framing) {
        ui.data_mut(|d| d.insert_temp(framing_id, framing));
    }
    if let Some(link) = link {
        plot = plot
            .link_axis(link, [true, false])
            .link_cursor(link, [true, false])
            .y_axis_min_width(58.0);
    }
    let mut painted = Vec::new();
    let fg = ui.visuals().text_color();
    plot.show(ui, |pui| {
        if reframe {
            if let Some(r) = frame_x {
                pui.set_plot_bounds_x(r[0]..=r[1]);
            }
            if let Some(r) = frame_y {
                pui.set_plot_bounds_y(r[0]..=r[1]);
            }
        }
        let bounds = pui.plot_bounds();
        let columns = pui.response().rect.width().max(1.0) as usize;
        // The visible x range in data units, and half of it either side (a pan shows data
        // at once); twice the span, twice the columns.
        let (lo, hi) = (bounds.min()[0], bounds.max()[0]);
        let span = hi - lo;
        let x_range = [
            from_plot(xs, lo - span / 2.0),
            from_plot(xs, hi + span / 2.0),
        ];
        if let Some(h) = &panel.heat {
            to.items.push(format!("map: {}", h.label));
            for c in &h.cells {
                let rgb = heat_rgb(h.centre, h.range, c.value);
                let pts = vec![
                    [to_plot(xs, c.x[0]), to_plot(ys, c.y[0])],
                    [to_plot(xs, c.x[1]), to_plot(ys, c.y[0])],
                    [to_plot(xs, c.x[1]), to_plot(ys, c.y[1])],
                    [to_plot(xs, c.x[0]), to_plot(ys, c.y[1])],
                ];
                pui.polygon(
                    Polygon::new(
                        format!("{} = {}", h.label, four_digits(c.value)),
                        PlotPoints::from(pts),
                    )
                    .fill_color(color32(rgb))
                    .stroke(egui::Stroke::NONE),
                );
            }
        }
        if !panel.bars.is_empty() {
            // One chart per slot (a variant), its bars side by side within each category.
            let slots = panel.bars.iter().map(|b| b.slots).max().unwrap_or(1).max(1);
            let w = 0.8 / slots as f64;
            for slot in 0..slots {
                let colour = |b: &suspension_print::figure::Bar| {
                    let c = color32(b.colour);
                    if b.stale { stale_color(c) } else { c }
                };
                let bars: Vec<Bar> = panel
                    .bars
                    .iter()
                    .filter(|b| b.slot == slot && b.value.is_finite())
                    .map(|b| {
                        let x = b.category as f64 - 0.4 + w * (b.slot as f64 + 0.5);
                        Bar::new(x, b.value)
                            .width(w * 0.9)
                            .fill(colour(b))
                            .name(if b.stale {
                                format!("{} (stale)", b.name)
                            } else {
                                b.name.clone()
                            })
                    })
                    .collect();
                if let Some(first) = panel.bars.iter().find(|b| b.slot == slot) {
                    let name = first.name.split(':').next().unwrap_or_default().to_string();
                    to.items.push(name.clone());
                    pui.bar_chart(
                        BarChart::new(name, bars)
                            .color(colour(first))
                            .element_formatter(Box::new(|b, _| {
                                format!("{}\n{}", b.name, four_digits(b.value))
                            })),
                    );
                }
            }
        }
        for (s, &is_sorted) in panel.series.iter().zip(&facts.sorted) {
            let (colour, name) = look(s, fg);
            let pts = thin_known(&s.points, x_range, 2 * columns, is_sorted);
            if record {
                painted.push(Painted {
                    panel: i,
                    name: s.name.clone(),
                    colour: s.colour,
                    dash: s.dash,
                    stale: s.stale,
                    points: pts.clone(),
                    x_range,
                    columns: 2 * columns,
                });
            }
            let plotted: Vec<[f64; 2]> = if xs == Scale::Linear && ys == Scale::Linear {
                pts
            } else {
                pts.iter()
                    .map(|p| [to_plot(xs, p[0]), to_plot(ys, p[1])])
                    .filter(|p| p[0].is_finite() && p[1].is_finite())
                    .collect()
            };
            let width = (s.width_pt * 1.6) as f32;
            match s.dash {
                Dash::None => {
                    // A series without a marker only widens the axes (an index plot's 0
                    // and 1.2).
                    let radius = match s.marker {
                        None => 0.0,
                        // A best point stands out.
                        Some(Marker::Star) => (s.marker_pt * 4.0) as f32,
                        Some(_) => (s.marker_pt * 1.6) as f32,
                    };
                    pui.points(
                        Points::new(name, PlotPoints::from(plotted))
                            .shape(shape_of(s.marker.unwrap_or(Marker::Circle)))
                            .filled(true)
                            .radius(radius)
                            .color(colour),
                    );
                }
                dash => {
                    let style = match dash {
                        Dash::Dashed => LineStyle::dashed_dense(),
                        Dash::Dotted => LineStyle::dotted_dense(),
                        _ => LineStyle::Solid,
                    };
                    // A key line marked at every point (the passive sweep's dampings).
                    if let Some(m) = s
                        .marker
                        .filter(|_| s.marker_every == 1 && s.variant.is_none())
                    {
                        pui.points(
                            Points::new(name.clone(), PlotPoints::from(plotted.clone()))
                                .shape(shape_of(m))
                                .filled(true)
                                .radius((s.marker_pt * 1.4) as f32)
                                .color(colour),
                        );
                    }
                    pui.line(
                        Line::new(name, PlotPoints::from(plotted))
                            .color(colour)
                            .width(width)
                            .style(style),
                    );
                }
            }
        }
        for l in &panel.lines {
            let grey = Color32::from_gray(140);
            if l.horizontal {
                pui.hline(HLine::new(l.name.clone(), to_plot(ys, l.value)).color(grey));
            } else {
                pui.vline(VLine::new(l.name.clone(), to_plot(xs, l.value)).color(grey));
            }
        }
        let labels = panel
            .notes
            .iter()
            .map(|n| PointLabel {
                text: n.text.clone(),
                color: screen(n.colour, fg),
                at: PlotPoint::new(to_plot(xs, n.at[0]), to_plot(ys, n.at[1])),
                size: 13.5,
            })
            .collect();
        place_labels(pui, labels);
    });
    for s in &panel.series {
        if !to.items.contains(&s.name) {
            to.items.push(s.name.clone());
        }
    }
    to.painted.extend(painted);
}

/// A label of a point of a plane.
struct PointLabel {
    text: String,
    color: Color32,
    at: PlotPoint,
    size: f32,
}

/// Place each label beside its point at the first of a few candidate positions (right
/// below, right above, left below, left above, then further out) that stays inside the plot
/// and overlaps neither a label already placed nor another point's marker, so clustered
/// points stay readable.
/// Box sizes are estimated in screen points from the font size.
fn place_labels(pui: &mut egui_plot::PlotUi, labels: Vec<PointLabel>) {
    let gap = 8.0_f32;
    let markers: Vec<egui::Rect> = labels
        .iter()
        .map(|l| egui::Rect::from_center_size(pui.screen_from_plot(l.at), egui::vec2(12.0, 12.0)))
        .collect();
    let mut placed: Vec<egui::Rect> = Vec::new();
    let frame = pui.response().rect;
    for (i, l) in labels.into_iter().enumerate() {
        let size = egui::vec2(0.62 * l.size * l.text.chars().count() as f32, 1.25 * l.size);
        let p = pui.screen_from_plot(l.at);
        let (w, h) = (size.x, size.y);
        let candidates = [
            egui::pos2(p.x + gap, p.y - 0.1 * h),
            egui::pos2(p.x + gap, p.y - 0.9 * h),
            egui::pos2(p.x - gap - w, p.y - 0.1 * h),
            egui::pos2(p.x - gap - w, p.y - 0.9 * h),
            egui::pos2(p.x + gap, p.y + 0.9 * h),
            egui::pos2(p.x + gap, p.y - 1.9 * h),
            egui::pos2(p.x - gap - w, p.y + 0.9 * h),
            egui::pos2(p.x - gap - w, p.y - 1.9 * h),
            egui::pos2(p.x - 0.5 * w, p.y + gap),
            egui::pos2(p.x - 0.5 * w, p.y - gap - h),
        ];
        let free = |r: &egui::Rect| {
            frame.contains_rect(*r)
                && !placed.iter().any(|q| q.intersects(*r))
                && !markers
                    .iter()
                    .enumerate()
                    .any(|(j, m)| j != i && m.intersects(*r))
        };
        let rect = candidates
            .iter()
            .map(|c| egui::Rect::from_min_size(*c, size))
            .find(|r| free(r))
            .unwrap_or_else(|| egui::Rect::from_min_size(candidates[0], size));
        placed.push(rect);
        pui.text(
            Text::new(
                l.text.clone(),
                pui.plot_from_screen(rect.min),
                RichText::new(l.text).size(l.size),
            )
            .color(l.color)
            .anchor(egui::Align2::LEFT_TOP),
        );
    }
}

/// A figure's table as a grid: its header bold, a variant's name in its colour, the cells
/// the figure marks (a failed check) bold in red, a passed check green, a long last column
/// cut with the whole text on hover. For a table figure (`items`), each row is an item of the
/// tab ("skyhook comfort").
fn paint_table(
    ui: &mut Ui,
    cx: &ViewCtx,
    (kind, k): (FigureKind, usize),
    t: &suspension_print::figure::Table,
    mut items: Option<&mut TabOutput>,
) {
    if !t.title.is_empty() {
        ui.label(RichText::new(&t.title).strong());
    }
    let r = egui::ScrollArea::horizontal()
        .id_salt(("figure-table", kind.slug(), k))
        .show(ui, |ui| {
            egui::Grid::new(("figure-table-grid", kind.slug(), k))
                .striped(true)
                .num_columns(t.header.len())
                .min_col_width(40.0)
                .show(ui, |ui| {
                    for h in &t.header {
                        ui.label(RichText::new(h).strong());
                    }
                    ui.end_row();
                    let mut variant = String::new();
                    for (r, row) in t.rows.iter().enumerate() {
                        if !row.is_empty() && !row[0].is_empty() {
                            variant = row[0].clone();
                        }
                        for (c, cell) in row.iter().enumerate() {
                            let colour = (c == 0)
                                .then(|| cx.project.variants.iter().find(|v| &v.name == cell))
                                .flatten()
                                .map(|v| color32(v.color));
                            let mut text = RichText::new(cell);
                            if let Some(col) = colour {
                                text = text.color(col);
                            } else if c > 0 && cell.parse::<f64>().is_ok() {
                                text = text.monospace();
                            }
                            if t.bold.contains(&(r, c)) {
                                text = text.strong().color(Color32::from_rgb(220, 50, 40));
                            } else if cell == "pass" || t.better.contains(&(r, c)) {
                                text = text.strong().color(Color32::from_rgb(40, 160, 60));
                            } else if cell == "n/a" || cell == "-" || cell == "not run" {
                                text = text.weak();
                            }
                            if c + 1 == row.len() && cell.chars().count() > 40 {
                                ui.add(egui::Label::new(text.weak()).truncate())
                                    .on_hover_text(cell);
                            } else {
                                ui.label(text);
                            }
                        }
                        ui.end_row();
                        if let Some(to) = items.as_deref_mut() {
                            let what = row.get(1).cloned().unwrap_or_default();
                            to.items.push(format!("{variant} {what}"));
                        }
                    }
                });
        });
    // A table is not a plot: the plot PNG export stays for the plots.
    let _ = r;
}

/// A view drawn as its figure: the stale line (one row, always there, so the plots do not
/// move when it fills), the figure of `view` painted with the legend, or the hint when
/// there is nothing to draw yet. `above` is the height the view's controls took.
pub fn figure_tab(
    ui: &mut Ui,
    cx: &ViewCtx,
    opts: &mut FigureView,
    view: View,
    side_by_side: bool,
    what: &str,
) -> TabOutput {
    let mut to = TabOutput::default();
    if view.shows_half_car_outputs() {
        super::shared::half_car_selector(ui, cx.project, opts, &mut to.commands);
    }
    let Some(kind) = view.figure(cx.project, cx.results, opts) else {
        empty_hint(ui, what);
        return to;
    };
    let built = cx.figures.borrow_mut().get(cx, kind, opts);
    let fig = &*built.figure;
    let mut stale: Vec<String> = Vec::new();
    for s in fig
        .panels
        .iter()
        .flat_map(|p| &p.series)
        .filter(|s| s.stale)
    {
        let name = s
            .variant
            .and_then(|i| cx.project.variants.get(i))
            .map_or_else(|| s.name.clone(), |v| v.name.clone());
        if !stale.contains(&name) {
            stale.push(name);
        }
    }
    to.stale = stale;
    stale_row(ui, &to.stale);
    let empty = fig.panels.iter().all(|p| {
        p.series.iter().all(|s| s.points.is_empty()) && p.bars.is_empty() && p.heat.is_none()
    }) && fig.tables.is_empty();
    if empty {
        empty_hint(ui, what);
        return to;
    }
    let top = ui.cursor().top() - ui.max_rect().top();
    // Side by side, the legend goes under the plots: room for its entries.
    let under = if side_by_side {
        20.0 * fig.legend.iter().filter(|e| e.variant.is_none()).count() as f32
    } else {
        0.0
    };
    let layout = Layout {
        side_by_side,
        height: (cx.size.y - top - 30.0 - under).max(200.0),
        legend: true,
    };
    paint(ui, cx, &built, kind, opts, layout, &mut to);
    to
}

/// The stale line of a view: one row high whether or not anything is stale.
pub fn stale_row(ui: &mut Ui, stale: &[String]) {
    let h = ui.text_style_height(&egui::TextStyle::Body);
    ui.allocate_ui(egui::vec2(ui.available_width(), h), |ui| {
        ui.set_min_height(h);
        stale_banner(ui, stale);
    });
}

#[cfg(test)]
mod tests {
    use super::{four_digits, unit_of};

    #[test]
    fn units_come_from_the_axis_label_and_read_outs_keep_four_digits() {
        assert_eq!(unit_of("frequency [Hz]"), "Hz");
        assert_eq!(unit_of("|z̈/zr|² [dB re 1 s⁻⁴]"), "dB re 1 s⁻⁴");
        assert_eq!(unit_of("J̃c"), "");
        assert_eq!(unit_of("comfort index J̃c [-]"), "");
        assert_eq!(four_digits(1.234567), "1.235");
        assert_eq!(four_digits(1234.567), "1235");
        assert_eq!(four_digits(0.00123456), "0.001235");
        assert_eq!(four_digits(-45.4531), "-45.45");
    }
}
