//! The parameter studies: the indexes against the swept parameter (one axis) or a map of
//! one index over two parameters, with the best point for the study's weighting marked.
//! Everything drawn comes from the engine's `StudyResults`.

use egui::{Color32, RichText, Ui};
use egui_plot::{HLine, Line, MarkerShape, Plot, PlotPoints, Points, Polygon, VLine};

use super::axes::{log_grid, log_tick, nice_grid, nice_tick};
use super::{TabOutput, ViewCtx, color32, empty_hint, integrand_note, plot_id};
use suspension_engine::pipeline::StudyResults;
use suspension_engine::project::fields::num;
use suspension_print::figure::FigureView;

/// The indexes a study can show, as (label, CSV name).
pub const STUDY_INDEXES: [(&str, &str); 5] = [
    ("J̃c (comfort, Algorithm 1)", "jt_comfort"),
    ("J̃rh (road holding, Algorithm 1)", "jt_roadholding"),
    ("score w·J̃c + (1 − w)·J̃rh", "score"),
    ("Jc (comfort, random road)", "j_comfort"),
    ("Jrh (road holding, random road)", "j_roadholding"),
];

/// Index `k` of [`STUDY_INDEXES`] at point `i`.
pub fn index_value(st: &StudyResults, i: usize, k: usize) -> Option<f64> {
    suspension_print::figure::study_value(st, i, k)
}

/// The axis coordinate of a parameter value: its log10 on a log axis, else the value in
/// the editor's unit.
fn coord(st: &StudyResults, axis: usize, v: f64) -> f64 {
    let scale = st
        .parameters
        .get(axis)
        .map_or(1.0, |p| p.field.spec().scale);
    if st.log.get(axis).copied().unwrap_or(false) {
        (v * scale).max(1e-300).log10()
    } else {
        v * scale
    }
}

fn axis_label(st: &StudyResults, axis: usize) -> String {
    match st.parameters.get(axis) {
        Some(p) => {
            let s = p.field.spec();
            let unit = if s.shown_unit.is_empty() {
                "-"
            } else {
                s.shown_unit
            };
            format!("{} ({}) [{unit}]", s.label, p.path())
        }
        None => "parameter".into(),
    }
}

/// The value of a point as the window shows it ("α = 0.3, c_max = 2000 N·s/m").
pub fn point_text(st: &StudyResults, i: usize) -> String {
    let Some(p) = st.points.get(i) else {
        return String::new();
    };
    st.parameters
        .iter()
        .zip(&p.values)
        .map(|(q, v)| {
            let s = q.field.spec();
            format!("{} = {} {}", s.label, num(v * s.scale), s.shown_unit)
                .trim_end()
                .to_string()
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// Blue (low, better than the reference) through white at 1 to red (high): the indexes'
/// own scale, 1 being the reference.
fn diverging(v: f64, lo: f64, hi: f64) -> Color32 {
    let [r, g, b] = suspension_print::figure::heat_rgb(1.0, [lo, hi], v);
    Color32::from_rgb(r, g, b)
}

pub fn studies_tab(ui: &mut Ui, cx: &ViewCtx, opts: &mut FigureView) -> TabOutput {
    let mut to = TabOutput::default();
    let p = cx.project;
    let studies = &cx.results.studies;
    if studies.is_empty() {
        ui.add_space(20.0);
        ui.vertical_centered(|ui| {
            ui.label(
                RichText::new(
                    "No parameter study in this project. Add one under \"Parameter studies\" in \
                     the project tree (or \"Add a family for every law\"), then Run all (F5).",
                )
                .weak()
                .size(15.0),
            );
        });
        return to;
    }
    let k = opts.study.min(studies.len() - 1);
    let st = &studies[k];
    ui.horizontal_wrapped(|ui| {
        ui.label("Study:");
        let mut choice = k;
        egui::ComboBox::from_id_salt("study-choice")
            .selected_text(&st.name)
            .show_ui(ui, |ui| {
                for (i, s) in studies.iter().enumerate() {
                    ui.selectable_value(&mut choice, i, &s.name);
                }
            });
        opts.study = choice;
        if st.axes.len() == 2 {
            ui.label("Map of:");
            egui::ComboBox::from_id_salt("study-map-index")
                .selected_text(STUDY_INDEXES[opts.study_index.min(4)].0)
                .show_ui(ui, |ui| {
                    for (i, (label, _)) in STUDY_INDEXES.iter().enumerate() {
                        if i >= 3 && !st.time_indexes {
                            continue;
                        }
                        ui.selectable_value(&mut opts.study_index, i, *label);
                    }
                });
        }
    });
    let best = st.best.map_or("none yet".to_string(), |b| {
        format!(
            "{} (score {})",
            point_text(st, b),
            st.score(b).map_or("-".into(), |x| format!("{x:.3}"))
        )
    });
    let progress = if st.complete() {
        String::new()
    } else {
        format!(
            " Computed so far: {} of {} points.",
            st.done,
            st.points.len()
        )
    };
    ui.add(
        egui::Label::new(
            RichText::new(format!(
                "Variant \"{}\", {} point(s), against the reference \"{}\" (below 1 = better); \
                 best for {}·J̃c + {}·J̃rh: {best}; {}.{progress}",
                st.variant,
                st.points.len(),
                p.settings.reference,
                num(st.comfort_weight),
                num(1.0 - st.comfort_weight),
                integrand_note(p),
            ))
            .weak(),
        )
        .wrap(),
    );
    if let Some(problem) = &st.problem {
        ui.label(RichText::new(problem).color(super::super::widgets::error_color(ui)));
        return to;
    }
    let errors: Vec<&String> = st.points.iter().flat_map(|x| &x.errors).collect();
    if let Some(e) = errors.first() {
        ui.label(
            RichText::new(format!("{} point(s) failed: {e}", errors.len()))
                .color(super::super::widgets::error_color(ui)),
        );
    }
    if st.done == 0 && st.points.iter().all(|x| x.indexes.j_comfort.is_none()) {
        empty_hint(ui, "study results");
        return to;
    }
    let color = p
        .variant(&st.variant)
        .map_or(Color32::LIGHT_BLUE, |v| color32(v.color));
    let h = (cx.size.y - 90.0).max(260.0);
    let w = (cx.size.x - 16.0).max(300.0);
    if st.axes.len() == 1 {
        curves(ui, st, color, w, h, &mut to);
    } else {
        heat_map(ui, st, opts.study_index.min(4), w, h, &mut to);
    }
    to
}

/// Index-versus-parameter curves of a one-axis study.
fn curves(ui: &mut Ui, st: &StudyResults, color: Color32, w: f32, h: f32, to: &mut TabOutput) {
    let log = st.log.first().copied().unwrap_or(false);
    let series: Vec<(usize, Color32, Option<egui_plot::LineStyle>)> = {
        let mut v = vec![
            (0, color, None),
            (1, color, Some(egui_plot::LineStyle::dashed_loose())),
            (2, Color32::GRAY, Some(egui_plot::LineStyle::dotted_dense())),
        ];
        if st.time_indexes {
            v.push((
                3,
                color.gamma_multiply(0.6),
                Some(egui_plot::LineStyle::dotted_loose()),
            ));
            v.push((
                4,
                color.gamma_multiply(0.6),
                Some(egui_plot::LineStyle::dashed_dense()),
            ));
        }
        v
    };
    let legend_w = 200.0;
    let mut plot = Plot::new("study-curves")
        .id(plot_id("study-curves"))
        .width((w - legend_w - 12.0).max(240.0))
        .height(h)
        .x_axis_label(axis_label(st, 0))
        .y_axis_label("index against the reference [-]")
        .y_grid_spacer(nice_grid)
        .y_axis_formatter(nice_tick);
    plot = if log {
        plot.x_grid_spacer(log_grid).x_axis_formatter(log_tick)
    } else {
        plot.x_grid_spacer(nice_grid).x_axis_formatter(nice_tick)
    };
    let best_color = Color32::from_rgb(230, 180, 0);
    ui.horizontal_top(|ui| {
        let r = plot.show(ui, |pui| {
            pui.hline(HLine::new("reference", 1.0).color(Color32::GRAY).width(1.0));
            for (k, c, style) in &series {
                let pts: Vec<[f64; 2]> = (0..st.points.len())
                    .filter_map(|i| {
                        let y = index_value(st, i, *k)?;
                        Some([coord(st, 0, st.points[i].values[0]), y])
                    })
                    .collect();
                let name = STUDY_INDEXES[*k].0;
                let mut line = Line::new(name, PlotPoints::from(pts.clone()))
                    .color(*c)
                    .width(2.0);
                if let Some(s) = style {
                    line = line.style(*s);
                }
                pui.line(line);
                pui.points(Points::new(name, pts).radius(2.5).color(*c));
            }
            if let Some(b) = st.best {
                let x = coord(st, 0, st.points[b].values[0]);
                pui.vline(VLine::new("best point", x).color(best_color).width(1.5));
                if let Some(y) = st.score(b) {
                    pui.points(
                        Points::new("best point", vec![[x, y]])
                            .shape(MarkerShape::Asterisk)
                            .radius(9.0)
                            .color(best_color),
                    );
                }
            }
        });
        to.items
            .extend(series.iter().map(|s| STUDY_INDEXES[s.0].0.to_string()));
        if st.best.is_some() {
            to.items.push("best point".into());
        }
        to.grow(r.response.rect);
        // The legend beside the plot, never over the data.
        let l = ui.vertical(|ui| {
            ui.set_width(legend_w);
            ui.label(RichText::new("Indexes").strong());
            let entry = |ui: &mut Ui, color: Color32, dashed: bool, text: &str| {
                ui.horizontal(|ui| {
                    let (rect, _) =
                        ui.allocate_exact_size(egui::vec2(22.0, 10.0), egui::Sense::hover());
                    let y = rect.center().y;
                    if dashed {
                        for k in 0..3 {
                            let x = rect.left() + 8.0 * k as f32;
                            ui.painter().line_segment(
                                [egui::pos2(x, y), egui::pos2(x + 5.0, y)],
                                egui::Stroke::new(2.0, color),
                            );
                        }
                    } else {
                        ui.painter().line_segment(
                            [rect.left_center(), rect.right_center()],
                            egui::Stroke::new(2.0, color),
                        );
                    }
                    ui.add(egui::Label::new(RichText::new(text).color(color).small()).wrap());
                });
            };
            for (k, c, style) in &series {
                entry(ui, *c, style.is_some(), STUDY_INDEXES[*k].0);
            }
            entry(ui, Color32::GRAY, false, "reference (1)");
            if st.best.is_some() {
                entry(ui, best_color, false, "best point (score)");
            }
        });
        to.grow(l.response.rect);
    });
}

/// A map of index `k` over a two-axis study: one cell per point, coloured from blue (below
/// the reference) through white (1) to red, the best point marked.
fn heat_map(ui: &mut Ui, st: &StudyResults, k: usize, w: f32, h: f32, to: &mut TabOutput) {
    let xs: Vec<f64> = st.axes[0].iter().map(|v| coord(st, 0, *v)).collect();
    let ys: Vec<f64> = st.axes[1].iter().map(|v| coord(st, 1, *v)).collect();
    // Cell edges halfway between neighbouring values (in the axis' own coordinate).
    let edges = |c: &[f64]| -> Vec<(f64, f64)> {
        let n = c.len();
        (0..n)
            .map(|i| {
                let half = |a: f64, b: f64| 0.5 * (b - a);
                let lo = if i > 0 {
                    c[i] - half(c[i - 1], c[i])
                } else if n > 1 {
                    c[0] - half(c[0], c[1])
                } else {
                    c[0] - 0.5
                };
                let hi = if i + 1 < n {
                    c[i] + half(c[i], c[i + 1])
                } else if n > 1 {
                    c[i] + half(c[i - 1], c[i])
                } else {
                    c[0] + 0.5
                };
                (lo, hi)
            })
            .collect()
    };
    let (ex, ey) = (edges(&xs), edges(&ys));
    let values: Vec<Option<f64>> = (0..st.points.len())
        .map(|i| index_value(st, i, k))
        .collect();
    let finite = values.iter().flatten().copied();
    let lo = finite.clone().fold(f64::INFINITY, f64::min).min(1.0);
    let hi = finite.fold(f64::NEG_INFINITY, f64::max).max(1.0);
    let name = STUDY_INDEXES[k].0;
    let legend_w = 90.0;
    ui.horizontal_top(|ui| {
        let mut plot = Plot::new("study-map")
            .id(plot_id("study-map"))
            .width((w - legend_w - 12.0).max(240.0))
            .height(h)
            .x_axis_label(axis_label(st, 0))
            .y_axis_label(axis_label(st, 1))
            .show_grid(false)
            .label_formatter({
                let st_points: Vec<(f64, f64, String, Option<f64>)> = st
                    .points
                    .iter()
                    .enumerate()
                    .map(|(i, q)| {
                        (
                            coord(st, 0, q.values[0]),
                            coord(st, 1, q.values[1]),
                            point_text(st, i),
                            values[i],
                        )
                    })
                    .collect();
                move |hp: &egui_plot::HoverPosition| {
                    let pos = super::hovered(hp).1;
                    let near = st_points.iter().min_by(|a, b| {
                        let d = |q: &(f64, f64, String, Option<f64>)| {
                            (q.0 - pos.x).powi(2) + (q.1 - pos.y).powi(2)
                        };
                        d(a).total_cmp(&d(b))
                    });
                    near.map(|q| {
                        format!(
                            "{}\n{} = {}",
                            q.2,
                            name,
                            q.3.map_or("not computed".into(), |v| format!("{v:.3}"))
                        )
                    })
                }
            });
        plot = if st.log[0] {
            plot.x_grid_spacer(log_grid).x_axis_formatter(log_tick)
        } else {
            plot.x_grid_spacer(nice_grid).x_axis_formatter(nice_tick)
        };
        plot = if st.log[1] {
            plot.y_grid_spacer(log_grid).y_axis_formatter(log_tick)
        } else {
            plot.y_grid_spacer(nice_grid).y_axis_formatter(nice_tick)
        };
        let r = plot.show(ui, |pui| {
            for (i, q) in st.points.iter().enumerate() {
                let (Some(&(x0, x1)), Some(&(y0, y1))) = (ex.get(q.at[0]), ey.get(q.at[1])) else {
                    continue;
                };
                let fill = values[i].map_or(Color32::from_gray(60), |v| diverging(v, lo, hi));
                pui.polygon(
                    Polygon::new(
                        name,
                        PlotPoints::from(vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]]),
                    )
                    .fill_color(fill)
                    .stroke(egui::Stroke::new(0.5, Color32::from_gray(40))),
                );
            }
            if let Some(b) = st.best {
                let q = &st.points[b];
                pui.points(
                    Points::new(
                        "best point",
                        vec![[coord(st, 0, q.values[0]), coord(st, 1, q.values[1])]],
                    )
                    .shape(MarkerShape::Asterisk)
                    .radius(10.0)
                    .color(Color32::BLACK),
                );
            }
        });
        to.items.push(format!("map: {name}"));
        if st.best.is_some() {
            to.items.push("best point".into());
        }
        to.grow(r.response.rect);
        // The colour scale.
        let scale = ui.vertical(|ui| {
            ui.set_width(legend_w);
            ui.label(RichText::new(name).small().strong());
            let steps = 10;
            for s in (0..=steps).rev() {
                let v = lo + (hi - lo) * s as f64 / steps as f64;
                ui.horizontal(|ui| {
                    let (rect, _) =
                        ui.allocate_exact_size(egui::vec2(18.0, 14.0), egui::Sense::hover());
                    ui.painter().rect_filled(rect, 0.0, diverging(v, lo, hi));
                    ui.label(RichText::new(format!("{v:.2}")).small());
                });
            }
            ui.label(
                RichText::new("1 = reference; grey: not computed")
                    .small()
                    .weak(),
            );
        });
        to.grow(scale.response.rect);
    });
}
