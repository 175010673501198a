//! The passive trade-off curve, its landmarks (the project's passive variants, exact points
//! of the curve) and every variant on the comfort/road-holding plane, from the engine.

use egui::{Color32, RichText, Ui};
use egui_plot::{HoverPosition, Line, MarkerShape, Plot, PlotPoint, PlotPoints, Points, Text};

use super::axes::{nice_grid, nice_tick};
use super::{
    LEGEND_WIDTH, TabOutput, ViewCtx, empty_hint, integrand_note, legend, plot_id, styled,
};
use suspension_print::figure::FigureView;

/// Light-to-dark ramp for the damping along the passive curve.
fn damping_color(t: f64, dark_mode: bool) -> Color32 {
    let t = t.clamp(0.0, 1.0) as f32;
    let (a, b) = if dark_mode {
        ([90.0, 200.0, 255.0], [255.0, 80.0, 40.0])
    } else {
        ([100.0, 180.0, 255.0], [150.0, 0.0, 30.0])
    };
    let mix = |i: usize| (a[i] + (b[i] - a[i]) * t) as u8;
    Color32::from_rgb(mix(0), mix(1), mix(2))
}

/// A text label attached to a plotted point.
struct PointLabel {
    /// Legend entry the label belongs to (hidden with it).
    series: String,
    text: String,
    color: Color32,
    at: PlotPoint,
    size: f32,
}

/// Place each label beside its point at the first of a few candidate positions (right
/// below, right above, left below, left above, then further out) whose box overlaps neither
/// a label already placed nor another point's marker, so clustered points stay readable.
/// Box sizes are estimated in screen points from the font size.
fn place_labels(pui: &mut egui_plot::PlotUi, labels: Vec<PointLabel>) {
    let gap = 8.0_f32;
    let markers: Vec<egui::Rect> = labels
        .iter()
        .map(|l| egui::Rect::from_center_size(pui.screen_from_plot(l.at), egui::vec2(12.0, 12.0)))
        .collect();
    let mut placed: Vec<egui::Rect> = Vec::new();
    for (i, l) in labels.into_iter().enumerate() {
        let size = egui::vec2(0.56 * l.size * l.text.chars().count() as f32, 1.25 * l.size);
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
            !placed.iter().any(|q| q.intersects(*r))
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
                l.series,
                pui.plot_from_screen(rect.min),
                RichText::new(l.text).size(l.size),
            )
            .color(l.color)
            .anchor(egui::Align2::LEFT_TOP),
        );
    }
}

/// The chapter's plane of the frequency indexes, or (when the project has an optimal bound
/// and the user picks it) the plane of the time indexes with the bound and its frontier.
pub fn tradeoff_tab(ui: &mut Ui, cx: &ViewCtx, opts: &mut FigureView) -> TabOutput {
    let Some(plane) = &cx.results.bound else {
        return frequency_plane(ui, cx, opts, 0.0);
    };
    ui.horizontal(|ui| {
        ui.label("Plane:");
        ui.selectable_value(&mut opts.time_plane, false, "frequency J̃c, J̃rh (chapter)")
            .on_hover_text("Algorithm 1 energies in the bands, against the reference");
        ui.selectable_value(
            &mut opts.time_plane,
            true,
            "time Jc, Jrh with the optimal bound",
        )
        .on_hover_text(format!(
            "Every point simulated on the {} and summed over the bound's window, against \
                 the reference on the same road and window",
            plane.test
        ));
    });
    if opts.time_plane {
        time_plane(ui, cx, opts, plane)
    } else {
        frequency_plane(ui, cx, opts, 28.0)
    }
}

/// Draw the passive sweep `(c, x, y)` as a line shaded by damping (light = soft).
fn passive_line(pui: &mut egui_plot::PlotUi, pts: &[(f64, f64, f64)], dark: bool) {
    let (c_lo, c_hi) = (
        pts.first().map_or(1.0, |q| q.0).max(1e-9).ln(),
        pts.last().map_or(1.0, |q| q.0).max(1e-9).ln(),
    );
    for w in pts.windows(2) {
        let t = ((w[0].0.ln() + w[1].0.ln()) / 2.0 - c_lo) / (c_hi - c_lo).max(1e-9);
        pui.line(
            Line::new(
                "passive sweep",
                PlotPoints::from(vec![[w[0].1, w[0].2], [w[1].1, w[1].2]]),
            )
            .color(damping_color(t, dark))
            .width(3.0),
        );
    }
}

/// Every variant's point `(name, colour, x, y)` as a labelled dot (the labels are placed
/// with the others by [`place_labels`]).
fn variant_points(
    pui: &mut egui_plot::PlotUi,
    pts: &[(String, Color32, f64, f64)],
    labels: &mut Vec<PointLabel>,
) {
    for (name, color, x, y) in pts {
        pui.points(
            Points::new(name.clone(), vec![[*x, *y]])
                .shape(MarkerShape::Circle)
                .filled(true)
                .radius(6.0)
                .color(*color),
        );
        labels.push(PointLabel {
            series: name.clone(),
            text: name.clone(),
            color: *color,
            at: PlotPoint::new(*x, *y),
            size: 13.5,
        });
    }
}

/// Hover text: the item's name (for the passive sweep, the damping of the nearest point)
/// and the position.
fn hover_text(
    pos: &HoverPosition,
    passive: &[(f64, f64, f64)],
    x_name: &str,
    y_name: &str,
) -> Option<String> {
    let (name, position) = match pos {
        HoverPosition::NearDataPoint {
            plot_name,
            position,
            ..
        } => (*plot_name, *position),
        HoverPosition::Elsewhere { position } => ("", *position),
    };
    let nearest = passive.iter().min_by(|a, b| {
        let da = (a.1 - position.x).powi(2) + (a.2 - position.y).powi(2);
        let db = (b.1 - position.x).powi(2) + (b.2 - position.y).powi(2);
        da.total_cmp(&db)
    });
    let head = match (name, nearest) {
        ("passive sweep", Some(n)) => format!("passive c = {:.0} N·s/m\n", n.0),
        ("", _) => String::new(),
        (other, _) => format!("{other}\n"),
    };
    Some(format!(
        "{head}{x_name} = {:.3}\n{y_name} = {:.3}",
        position.x, position.y
    ))
}

fn frequency_plane(ui: &mut Ui, cx: &ViewCtx, opts: &mut FigureView, above: f32) -> TabOutput {
    let mut to = TabOutput::default();
    let p = cx.project;
    let Some(curve) = &cx.results.tradeoff else {
        empty_hint(ui, "trade-off curve (it needs the reference's Algorithm 1)");
        return to;
    };
    if curve.stale {
        to.stale.push("passive sweep".into());
    }
    let line = curve.line();
    ui.add(
        egui::Label::new(
            RichText::new(format!(
                "Passive damping swept from {:.0} to {:.0} N·s/m on \"{}\" (colour: light = soft, dark = stiff); {}.{}",
                p.settings.tradeoff.c_low,
                p.settings.tradeoff.c_high,
                curve.vehicle,
                integrand_note(p),
                if curve.stale { " Stale: inputs changed." } else { "" }
            ))
            .weak(),
        )
        .wrap(),
    );
    let dark = ui.visuals().dark_mode;
    let variant_pts: Vec<(String, Color32, f64, f64)> = cx
        .drawn(opts)
        .filter_map(|i| {
            let v = &p.variants[i];
            let r = &cx.results.variants[i];
            let (name, color) = styled(&v.name, v.color, r.indexes_stale);
            Some((
                name,
                color,
                r.indexes.jt_comfort?,
                r.indexes.jt_roadholding?,
            ))
        })
        .collect();
    let hover_pts: Vec<(f64, f64, f64)> = line
        .iter()
        .map(|q| (q.c, q.jt_comfort, q.jt_roadholding))
        .collect();
    let families = family_lines(cx, opts);
    let one_axis = cx.results.studies.iter().any(|s| s.axes.len() == 1);
    if one_axis {
        ui.checkbox(&mut opts.families, "study families")
            .on_hover_text(
                "Each one-parameter study as a line through its points in parameter order, in \
                 its variant's colour, the best point as a star: the law's own trade-off",
            );
    }
    let above = above + if one_axis { 24.0 } else { 0.0 };
    let h = (cx.size.y - 60.0 - above).max(260.0);
    ui.horizontal_top(|ui| {
        let w = (cx.size.x - LEGEND_WIDTH - 24.0).max(240.0);
        let id = plot_id("tradeoff");
        let section = ui.scope(|ui| {
            Plot::new("tradeoff")
                .id(id)
                .width(w)
                .height(h)
                .x_axis_label("comfort index J̃c [-]")
                .y_axis_label("road-holding index J̃rh [-]")
                .x_grid_spacer(nice_grid)
                .x_axis_formatter(nice_tick)
                .y_grid_spacer(nice_grid)
                .y_axis_formatter(nice_tick)
                .label_formatter({
                    let hover = hover_pts.clone();
                    move |pos: &HoverPosition| hover_text(pos, &hover, "J̃c", "J̃rh")
                })
                .show(ui, |pui| {
                    passive_line(pui, &hover_pts, dark);
                    for f in &families {
                        pui.line(
                            Line::new(f.name.clone(), PlotPoints::from(f.points.clone()))
                                .color(f.color)
                                .width(1.5)
                                .style(egui_plot::LineStyle::dashed_dense()),
                        );
                        pui.points(
                            Points::new(f.name.clone(), f.points.clone())
                                .radius(2.5)
                                .color(f.color),
                        );
                        if let Some(b) = f.best {
                            pui.points(
                                Points::new(f.name.clone(), vec![b])
                                    .shape(MarkerShape::Asterisk)
                                    .radius(8.0)
                                    .color(f.color),
                            );
                        }
                    }
                    let mut labels = Vec::new();
                    variant_points(pui, &variant_pts, &mut labels);
                    // Landmarks are the passive variants themselves: marked with a diamond
                    // and their damping under the variant's dot.
                    for l in &curve.landmarks {
                        pui.points(
                            Points::new(
                                "passive landmarks",
                                vec![[l.point.jt_comfort, l.point.jt_roadholding]],
                            )
                            .shape(MarkerShape::Diamond)
                            .radius(8.0)
                            .filled(false)
                            .color(Color32::GRAY),
                        );
                    }
                    place_labels(pui, labels);
                })
        });
        to.items.push("passive sweep".into());
        to.items.extend(variant_pts.iter().map(|v| v.0.clone()));
        to.items.extend(families.iter().map(|f| f.name.clone()));
        to.grow(section.response.rect);
        legend(ui, p, opts, &mut to);
    });
    to
}

/// A one-parameter study drawn on the frequency plane.
struct Family {
    name: String,
    color: Color32,
    points: Vec<[f64; 2]>,
    best: Option<[f64; 2]>,
}

/// The families of the one-parameter studies whose variant is drawn (none when switched
/// off).
fn family_lines(cx: &ViewCtx, opts: &FigureView) -> Vec<Family> {
    if !opts.families {
        return Vec::new();
    }
    let drawn: Vec<&str> = cx
        .drawn(opts)
        .map(|i| cx.project.variants[i].name.as_str())
        .collect();
    cx.results
        .studies
        .iter()
        .filter(|st| st.axes.len() == 1 && drawn.contains(&st.variant.as_str()))
        .filter_map(|st| {
            let color = cx
                .project
                .variant(&st.variant)
                .map(|v| super::color32(v.color))?;
            let at = |i: usize| {
                let x = &st.points.get(i)?.indexes;
                Some([x.jt_comfort?, x.jt_roadholding?])
            };
            let points: Vec<[f64; 2]> = (0..st.points.len()).filter_map(at).collect();
            (!points.is_empty()).then(|| Family {
                name: format!("study: {}", st.name),
                color,
                points,
                best: st.best.and_then(at),
            })
        })
        .collect()
}

/// The plane of the time indexes on the optimal bound's road: the passive sweep, every
/// variant and the bound's frontier with the three named bounds.
fn time_plane(
    ui: &mut Ui,
    cx: &ViewCtx,
    opts: &mut FigureView,
    plane: &suspension_engine::pipeline::TimePlane,
) -> TabOutput {
    let mut to = TabOutput::default();
    let p = cx.project;
    if plane.stale {
        to.stale.push("optimal bound".into());
    }
    let progress = if plane.complete {
        String::new()
    } else {
        format!(
            " Computed so far: {} of {} weights{}.",
            plane.bound.len(),
            plane.weights,
            if plane.stale {
                " (stale: inputs changed)"
            } else {
                ""
            }
        )
    };
    ui.add(
        egui::Label::new(
            RichText::new(format!(
                "Jc, Jrh on the {}, window {:.1}–{:.1} s, against the reference '{}' on the same \
                 road and window; passive damping swept on \"{}\" (drawn where it shares the \
                 variants' scale; every point in the CSV). Optimal bound: the best \
                 c(t) in [{:.0}, {:.0}] N·s/m (of '{}') for w·Jc + (1 − w)·Jrh with the whole \
                 road known in advance. It is non-causal: a limit for every semi-active damper \
                 with these bounds, not a controller.{progress}",
                plane.test,
                plane.window_s.0,
                plane.window_s.1,
                p.settings.reference,
                plane.vehicle,
                plane.c_min,
                plane.c_max,
                plane.bound_variant,
            ))
            .weak(),
        )
        .wrap(),
    );
    for e in &plane.errors {
        ui.colored_label(ui.visuals().error_fg_color, e);
    }
    let dark = ui.visuals().dark_mode;
    let variant_pts: Vec<(String, Color32, f64, f64)> = cx
        .drawn(opts)
        .filter_map(|i| {
            let v = &p.variants[i];
            let q = plane.variants.get(i).copied().flatten()?;
            let (name, color) = styled(&v.name, v.color, plane.stale || plane.stale_variants[i]);
            Some((name, color, q.j_comfort, q.j_roadholding))
        })
        .collect();
    let frontier: Vec<[f64; 2]> = plane
        .bound
        .iter()
        .map(|b| [b.j_comfort, b.j_roadholding])
        .collect();
    // The passive sweep reaches far beyond the laws (a tenth or ten times c_nom): drawn
    // only where it shares the scale of the variants and the bound.
    let (x_max, y_max) = variant_pts
        .iter()
        .map(|v| (v.2, v.3))
        .chain(frontier.iter().map(|f| (f[0], f[1])))
        .fold((1.0_f64, 1.0_f64), |(x, y), (a, b)| (x.max(a), y.max(b)));
    let passive: Vec<(f64, f64, f64)> = plane
        .passive
        .iter()
        .map(|q| (q.c, q.j_comfort, q.j_roadholding))
        .filter(|q| q.1 <= 1.5 * x_max && q.2 <= 1.5 * y_max)
        .collect();
    let ink = if dark { Color32::WHITE } else { Color32::BLACK };
    // What the note took (it wraps to more lines in a narrow window).
    let used = ui.min_rect().height();
    let h = (cx.size.y - used - 40.0).max(260.0);
    ui.horizontal_top(|ui| {
        let w = (cx.size.x - LEGEND_WIDTH - 24.0).max(240.0);
        let id = plot_id("time-plane");
        let hover = passive.clone();
        let section = ui.scope(|ui| {
            Plot::new("time-plane")
                .id(id)
                .width(w)
                .height(h)
                .x_axis_label("comfort index Jc [-] (time)")
                .y_axis_label("road-holding index Jrh [-] (time)")
                .x_grid_spacer(nice_grid)
                .x_axis_formatter(nice_tick)
                .y_grid_spacer(nice_grid)
                .y_axis_formatter(nice_tick)
                .label_formatter(move |pos: &HoverPosition| hover_text(pos, &hover, "Jc", "Jrh"))
                .show(ui, |pui| {
                    passive_line(pui, &passive, dark);
                    if frontier.len() >= 2 {
                        pui.line(
                            Line::new(FRONTIER, PlotPoints::from(frontier.clone()))
                                .color(ink)
                                .style(egui_plot::LineStyle::dashed_loose())
                                .width(2.0),
                        );
                    }
                    pui.points(
                        Points::new(FRONTIER, frontier.clone())
                            .shape(MarkerShape::Square)
                            .radius(3.0)
                            .filled(true)
                            .color(ink),
                    );
                    let mut labels = Vec::new();
                    for b in &plane.bound {
                        let Some(name) = suspension_engine::analysis::bound::name_of(b.weight)
                        else {
                            continue;
                        };
                        pui.points(
                            Points::new(name, vec![[b.j_comfort, b.j_roadholding]])
                                .shape(MarkerShape::Asterisk)
                                .radius(9.0)
                                .color(ink),
                        );
                        labels.push(PointLabel {
                            series: name.to_string(),
                            text: name.to_string(),
                            color: ink,
                            at: PlotPoint::new(b.j_comfort, b.j_roadholding),
                            size: 12.5,
                        });
                    }
                    variant_points(pui, &variant_pts, &mut labels);
                    place_labels(pui, labels);
                })
        });
        to.items.push("passive sweep".into());
        if !frontier.is_empty() {
            to.items.push(FRONTIER.into());
        }
        to.items.extend(
            plane
                .bound
                .iter()
                .filter_map(|b| suspension_engine::analysis::bound::name_of(b.weight))
                .map(str::to_string),
        );
        to.items.extend(variant_pts.iter().map(|v| v.0.clone()));
        to.grow(section.response.rect);
        legend(ui, p, opts, &mut to);
    });
    to
}

/// Legend name of the bound's frontier.
const FRONTIER: &str = "optimal bound frontier (non-causal)";
