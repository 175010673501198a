//! The central tabs, one module each. Views draw what the engine assembled
//! (`pipeline::RunResults`); they compute no index, ratio or landmark of their own.

pub mod axes;
pub mod checks;
pub mod fr;
pub mod indexes;
pub mod loops;
pub mod modes;
pub mod paint;
pub mod spectra;
pub mod study;
pub mod time;
pub mod tradeoff;

use egui::{Color32, RichText, Ui};

use suspension_engine::output;
use suspension_engine::pipeline::RunResults;
use suspension_engine::project::{Integrand, Project};
use suspension_print::figure::FigureView;
use suspension_print::figure::views::{View, choice_of_road, road_of_choice};

/// What one tab drew, for export, tests and the frame-time loop.
#[derive(Clone, Debug, Default)]
pub struct TabOutput {
    /// Screen rect of the plot area (for a single-plot PNG export).
    pub rect: Option<egui::Rect>,
    /// Names of the plot items drawn, e.g. "skyhook" or "passive sweep".
    pub items: Vec<String>,
    /// Variants whose shown result is stale.
    pub stale: Vec<String>,
    /// Edits the view's controls made (applied after the frame's drawing).
    pub commands: Vec<crate::commands::Command>,
    /// Every series the figure painter drew, as drawn.
    pub painted: Vec<paint::Painted>,
}

impl TabOutput {
    pub fn grow(&mut self, r: egui::Rect) {
        self.rect = Some(match self.rect {
            Some(x) => x.union(r),
            None => r,
        });
    }
}

/// What every view reads.
pub struct ViewCtx<'a> {
    pub project: &'a Project,
    pub results: &'a std::sync::Arc<RunResults>,
    /// The project's validation issues (a view's fields show theirs).
    pub issues: &'a [suspension_engine::project::ValidationIssue],
    /// The figure last built (views paint figures built once per change).
    pub figures: &'a std::cell::RefCell<paint::FigureCache>,
    /// Keep a copy of every painted series in the tab's output (tests compare it with the
    /// figure; off in normal use, where it would only cost time).
    pub record: bool,
    /// The variant selected in the project panel, if any.
    pub selected_variant: Option<usize>,
    /// Size of the visible central area (the tab scrolls when its content is larger).
    pub size: egui::Vec2,
}

impl ViewCtx<'_> {
    /// Variants drawn: shown in plots and not hidden by a legend click, with their index.
    pub fn drawn<'b>(&'b self, opts: &'b FigureView) -> impl Iterator<Item = usize> + 'b {
        self.project
            .variants
            .iter()
            .enumerate()
            .filter(move |(_, v)| v.visible && !opts.hidden.contains(&v.name))
            .map(|(i, _)| i)
    }
}

/// A plot id independent of where the plot sits in the UI tree, so that an export drawn in
/// another context (with the window's memory) finds the same plot view.
pub fn plot_id(name: impl std::hash::Hash + std::fmt::Debug) -> egui::Id {
    egui::Id::unique(("sw-plot", name))
}

pub fn color32(c: [u8; 3]) -> Color32 {
    Color32::from_rgb(c[0], c[1], c[2])
}

pub fn stale_color(c: Color32) -> Color32 {
    c.gamma_multiply(0.45)
}

/// Colour and label of a variant, faded and marked when its result is stale.
pub fn styled(name: &str, color: [u8; 3], stale: bool) -> (String, Color32) {
    if stale {
        (format!("{name} (stale)"), stale_color(color32(color)))
    } else {
        (name.to_string(), color32(color))
    }
}

pub fn empty_hint(ui: &mut Ui, what: &str) {
    ui.add_space(20.0);
    ui.vertical_centered(|ui| {
        ui.label(
            RichText::new(format!("No {what} yet. Press Run all (F5)."))
                .weak()
                .size(16.0),
        );
    });
}

pub fn stale_banner(ui: &mut Ui, stale: &[String]) {
    if !stale.is_empty() {
        ui.add(
            egui::Label::new(
                RichText::new(format!(
                    "Stale (inputs changed, not re-run yet): {}",
                    stale.join(", ")
                ))
                .color(Color32::from_rgb(200, 140, 0)),
            )
            .truncate(),
        );
    }
}

pub fn integrand_note(p: &Project) -> String {
    let integrand = match p.settings.integrand {
        Integrand::GainSquared => "frequency indexes integrate F = |H|² (gain squared)",
        Integrand::VarianceGainSquared => "frequency indexes integrate F² (variance gain squared)",
    };
    format!(
        "{integrand}; comfort indexes on {}",
        suspension_engine::analysis::comfort_integrand(&p.settings)
    )
}

use suspension_engine::pipeline::RoadTest;

/// What a test drives, as the window says it: the shaped noise with its level, or the
/// ISO 8608 road.
pub fn road_label(t: RoadTest, p: &Project) -> String {
    let n = &p.settings.noise;
    match t {
        RoadTest::Noise if n.iso_road.is_none() => format!(
            "shaped noise, {} mm RMS",
            suspension_engine::project::fields::num(n.rms_m * 1e3)
        ),
        t => t.road_label(p),
    }
}

/// A row of buttons choosing the random road or one of the ISO tests; `choice` as in
/// `FigureView::time_road`. Returns the test chosen.
pub fn road_test_selector(ui: &mut Ui, p: &Project, choice: &mut usize) -> RoadTest {
    // The stored choice stays as it is when its test is gone (an undo brings it back); the
    // random road is shown meanwhile.
    let mut shown = choice_of_road(road_of_choice(p, *choice));
    ui.horizontal_wrapped(|ui| {
        ui.label("Road:");
        for t in RoadTest::all(p) {
            if ui
                .selectable_value(&mut shown, choice_of_road(t), t.name(p))
                .on_hover_text(road_label(t, p))
                .clicked()
            {
                *choice = shown;
            }
        }
    });
    road_of_choice(p, *choice)
}

/// Width of the legend column beside the plots.
pub const LEGEND_WIDTH: f32 = 150.0;

/// The legend of a tab, beside its plots (never over the data): one entry per variant of
/// the project shown in plots; a click hides or shows the variant in every plot.
/// Its rect joins the tab's plot rect, so a plot export carries the legend.
pub fn legend(ui: &mut Ui, p: &Project, opts: &mut FigureView, to: &mut TabOutput) {
    legend_with(ui, p, opts, to, LEGEND_WIDTH, &|_| None);
}

/// [`legend`] `width` wide, with `extra(i)` after the name of variant `i` ("name — extra").
pub fn legend_with(
    ui: &mut Ui,
    p: &Project,
    opts: &mut FigureView,
    to: &mut TabOutput,
    width: f32,
    extra: &dyn Fn(usize) -> Option<String>,
) {
    let stale = to.stale.clone();
    let r = ui.vertical(|ui| {
        ui.set_width(width);
        ui.label(RichText::new("Variants").strong())
            .on_hover_text("Click a name to hide or show it in every plot");
        egui::ScrollArea::vertical()
            .id_salt("legend-scroll")
            .max_height(ui.available_height().max(120.0))
            .show(ui, |ui| {
                for (i, v) in p.variants.iter().enumerate().filter(|(_, v)| v.visible) {
                    let hidden = opts.hidden.contains(&v.name);
                    let is_stale = stale.iter().any(|s| s == &v.name);
                    let (label, color) = styled(&v.name, v.color, is_stale);
                    let more = extra(i);
                    let label = match &more {
                        Some(x) => format!("{label} — {x}"),
                        None => label,
                    };
                    let color = if hidden { Color32::GRAY } else { color };
                    let mut text = RichText::new(label).color(color);
                    if hidden {
                        text = text.strikethrough();
                    }
                    let r = ui
                        .horizontal(|ui| {
                            // A short line in the variant's colour, as in the plots.
                            let (rect, _) = ui
                                .allocate_exact_size(egui::vec2(16.0, 10.0), egui::Sense::hover());
                            ui.painter().line_segment(
                                [rect.left_center(), rect.right_center()],
                                egui::Stroke::new(2.5, color),
                            );
                            let l = egui::Label::new(text).sense(egui::Sense::click());
                            // An entry with a figure wraps rather than hide the figure.
                            ui.add(if more.is_some() {
                                l.wrap()
                            } else {
                                l.truncate()
                            })
                        })
                        .inner
                        .on_hover_text(if hidden {
                            "Click to show"
                        } else {
                            "Click to hide"
                        });
                    if r.clicked() {
                        if hidden {
                            opts.hidden.remove(&v.name);
                        } else {
                            opts.hidden.insert(v.name.clone());
                        }
                    }
                }
            });
    });
    to.grow(r.response.rect);
}

/// The hovered item's name (with a line break, empty away from data) and position.
pub fn hovered(pos: &egui_plot::HoverPosition) -> (String, egui_plot::PlotPoint) {
    match pos {
        egui_plot::HoverPosition::NearDataPoint {
            plot_name,
            position,
            ..
        } => (format!("{plot_name}\n"), *position),
        egui_plot::HoverPosition::Elsewhere { position } => (String::new(), *position),
    }
}

/// Draw `tab`.
pub fn tab(ui: &mut Ui, tab: View, cx: &ViewCtx, opts: &mut FigureView) -> TabOutput {
    match tab {
        View::ComfortFr => fr::comfort_tab(ui, cx, opts),
        View::RoadHoldingFr => fr::roadholding_tab(ui, cx, opts),
        View::TimeBump => time::time_tab(ui, cx, opts, time::Test::Bump),
        View::TimeRoad => time::road_tab(ui, cx, opts),
        View::Spectra => spectra::spectra_tab(ui, cx, opts),
        View::Indexes => indexes::indexes_tab(ui, cx, opts),
        View::Tradeoff => tradeoff::tradeoff_tab(ui, cx, opts),
        View::Checks => checks::checks_tab(ui, cx),
        View::Modes => modes::modes_tab(ui, cx),
        View::Studies => study::studies_tab(ui, cx, opts),
        View::Loops => loops::loops_tab(ui, cx, opts),
    }
}

/// The data behind `tab` as CSV with the default view options (the random road in the
/// random-road tab): the same tables (and bytes) the command line writes.
pub fn tab_csv(tab: View, p: &Project, r: &RunResults) -> Result<String, String> {
    tab_csv_for(tab, p, r, &FigureView::default())
}

/// The data behind `tab` as shown with `opts`: the random-road tab exports the series of
/// the road it shows (`noise.csv`, or the ISO test's `iso_<i>.csv` rows).
pub fn tab_csv_for(
    tab: View,
    p: &Project,
    r: &RunResults,
    opts: &FigureView,
) -> Result<String, String> {
    let name = tab.table(p, r, opts);
    let file = output::file(&name).ok_or_else(|| format!("{name}: not a table"))?;
    match (file.render, tab.series(p, opts)) {
        (output::Render::Table(render), _) => render(p, r),
        (output::Render::Series(render), Some(of)) => render(p, r, of),
        _ => Err(format!("{name}: not a table")),
    }
}

/// The data behind `tab` as shown with `opts` ([`tab_csv_for`]) and its sidecar
/// (`output::sidecar_json`): the program, the project (`file`: its file, if any), the tab
/// and table, what the view chose, the settings and every column's unit and meaning.
pub fn tab_export(
    tab: View,
    p: &Project,
    r: &RunResults,
    opts: &FigureView,
    file: Option<&std::path::Path>,
) -> Result<(String, String), String> {
    let csv = tab_csv_for(tab, p, r, opts)?;
    let table = tab.table(p, r, opts);
    let view = match tab {
        View::TimeRoad => {
            let t = road_of_choice(p, opts.time_road);
            serde_json::json!({ "test": t.csv_name(p), "road": road_label(t, p) })
        }
        View::TimeBump => serde_json::json!({ "test": "bump" }),
        View::Loops => serde_json::json!({
            "variant": loops::shown_variant(p, opts).and_then(|i| p.variants.get(i)).map(|v| &v.name),
            "f_hz": p.settings.loops.f_hz,
            "amplitude_m": p.settings.loops.amplitude_m,
        }),
        _ => serde_json::json!({}),
    };
    let source = format!("the window's {} tab", tab.label());
    let json = output::sidecar_json(&output::Sidecar {
        project: p,
        project_file: file,
        source: &source,
        table: &table,
        view,
    })?;
    Ok((csv, json))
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
    }) && fig.table.is_none();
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
    let layout = paint::Layout {
        side_by_side,
        height: (cx.size.y - top - 30.0 - under).max(200.0),
        legend: true,
    };
    paint::paint(ui, cx, &built, kind, opts, layout, &mut to);
    if !cx.record {
        to.painted.clear();
    }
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
