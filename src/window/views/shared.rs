//! What every view shares: the context a view draws in, what it reports back, the
//! variants' legend, colours, hints and the road selector.

use std::sync::Arc;

use egui::{Color32, RichText, Ui};
use suspension_print::figure::thin::is_sorted_by_x;
use suspension_print::figure::{Dash, Figure, FigureKind, Panel, Scale, build};

use suspension_engine::pipeline::RunResults;
use suspension_engine::project::{Integrand, Project};
use suspension_print::figure::FigureView;
use suspension_print::figure::views::{choice_of_road, road_of_choice};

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
    pub painted: Vec<Painted>,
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
    pub figures: &'a std::cell::RefCell<FigureCache>,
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

/// For the half cars the project's variants use: which corner the figures show (a view
/// choice: both corners are in every run's results) and, per car, where the comfort
/// acceleration is read (an edit of the vehicle, one undo step: the comfort indexes
/// depend on it, so its variants re-run). Nothing for a project of quarter cars.
pub fn half_car_selector(
    ui: &mut Ui,
    p: &Project,
    opts: &mut FigureView,
    out: &mut Vec<crate::commands::Command>,
) {
    use crate::commands::{Command, Edit};
    use suspension_engine::project::{ComfortPoint, Corner, VehicleKind};
    let halves: Vec<(usize, &suspension_engine::project::Vehicle)> = p
        .vehicles
        .iter()
        .enumerate()
        .filter(|(_, v)| v.half().is_some() && p.variants.iter().any(|x| x.vehicle == v.name))
        .collect();
    let Some(first) = halves.first().and_then(|(_, v)| v.half()) else {
        return;
    };
    ui.horizontal_wrapped(|ui| {
        ui.label("Half car: show").on_hover_text(
            "The corner whose body, wheel, tire and suspension the plots show (both \
             corners are simulated in every run: switching does not re-run). The indexes \
             and checks are of each car's own corner (Vehicle → Reported corner).",
        );
        let shown = opts.corner.unwrap_or(first.corner);
        for c in [Corner::Front, Corner::Rear] {
            if ui
                .selectable_label(shown == c, format!("{} corner", c.label()))
                .clicked()
            {
                opts.corner = Some(c);
            }
        }
        for &(i, v) in &halves {
            let Some(h) = v.half() else {
                continue;
            };
            ui.separator();
            let who = if halves.len() > 1 {
                format!("\"{}\": comfort at", v.name)
            } else {
                "comfort at".to_string()
            };
            ui.label(who).on_hover_text(
                "Where the comfort acceleration is read (its curves, ISO 2631-1 and the \
                 comfort indexes): an edit of the vehicle, which re-runs its variants",
            );
            for (c, text) in [
                (ComfortPoint::Seat, "the seat"),
                (ComfortPoint::Heave, "the heave"),
            ] {
                let on = h.comfort_at == c;
                if ui.selectable_label(on, text).clicked() && !on {
                    let mut w = v.clone();
                    if let VehicleKind::Half(x) = &mut w.kind {
                        x.comfort_at = c;
                    }
                    out.push(Command::Edit(Edit::SetVehicle(i, Box::new(w))));
                }
            }
        }
    });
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

/// What the painter drew of one series: enough for a test to hold it against the figure.
#[derive(Clone, Debug, PartialEq)]
pub struct Painted {
    pub panel: usize,
    pub name: String,
    pub colour: [u8; 3],
    pub dash: Dash,
    pub stale: bool,
    /// The points drawn (data units, after thinning to the plot's pixel columns).
    pub points: Vec<[f64; 2]>,
    /// The x range and the number of columns the points were thinned to.
    pub x_range: [f64; 2],
    pub columns: usize,
}

/// The figure last built, by what it was built from: the results (a new `Arc` after every
/// change of the project or the results), the figure kind and the view options.
#[derive(Default)]
pub struct FigureCache {
    last: Option<(Arc<RunResults>, FigureKind, FigureView, Built)>,
}

/// A built figure and, per panel and series, whether its points are sorted by x (found
/// once: the painter thins every frame).
#[derive(Clone)]
pub struct Built {
    pub figure: Arc<Figure>,
    /// Per panel, what the painter reads every frame, found once.
    pub panels: Arc<Vec<PanelFacts>>,
}

/// What the painter needs of a panel every frame and the figure decides once: whether each
/// series is sorted by x (so it is cut to the view before it is thinned), the data's range
/// on each axis (what the plot opens on) and the series whose points carry labels, in plot
/// coordinates.
pub struct PanelFacts {
    pub sorted: Vec<bool>,
    pub fit: (Option<[f64; 2]>, Option<[f64; 2]>),
    pub labelled: Vec<(String, Vec<[f64; 2]>, Vec<String>)>,
}

impl PanelFacts {
    fn of(panel: &Panel) -> PanelFacts {
        let (xs, ys) = (panel.x.scale, panel.y.scale);
        PanelFacts {
            sorted: panel
                .series
                .iter()
                .map(|s| is_sorted_by_x(&s.points))
                .collect(),
            fit: extent(panel),
            labelled: panel
                .series
                .iter()
                .filter(|s| !s.point_labels.is_empty())
                .map(|s| {
                    let pts = s
                        .points
                        .iter()
                        .map(|q| [to_plot(xs, q[0]), to_plot(ys, q[1])])
                        .collect();
                    (s.name.clone(), pts, s.point_labels.clone())
                })
                .collect(),
        }
    }
}

impl FigureCache {
    /// The figure `kind` of the context's results with `view` (zoom left out: the window's
    /// zoom lives in the plots), built once per change.
    pub fn get(&mut self, cx: &ViewCtx, kind: FigureKind, view: &FigureView) -> Built {
        let mut view = view.clone();
        view.zoom.clear();
        if let Some((r, k, v, b)) = &self.last
            && Arc::ptr_eq(r, cx.results)
            && *k == kind
            && *v == view
        {
            return b.clone();
        }
        let figure = build(kind, cx.project, cx.results, &view);
        let panels = figure.panels.iter().map(PanelFacts::of).collect();
        let b = Built {
            figure: Arc::new(figure),
            panels: Arc::new(panels),
        };
        self.last = Some((cx.results.clone(), kind, view, b.clone()));
        b
    }
}

/// A data value on a plot axis: its log10 on a log axis.
pub fn to_plot(scale: Scale, v: f64) -> f64 {
    match scale {
        Scale::Linear => v,
        Scale::Log10 => v.log10(),
    }
}

/// A plot coordinate back in data units.
pub fn from_plot(scale: Scale, v: f64) -> f64 {
    match scale {
        Scale::Linear => v,
        Scale::Log10 => 10f64.powf(v),
    }
}

/// The range of a panel's data on each axis in plot coordinates (log10 on a log axis),
/// 5 % wider either side; within the x range only, when the panel has one, for y.
fn extent(panel: &Panel) -> (Option<[f64; 2]>, Option<[f64; 2]>) {
    let (xs, ys) = (panel.x.scale, panel.y.scale);
    let in_x = |x: f64| panel.x.range.is_none_or(|r| x >= r[0] && x <= r[1]);
    let mut x = [f64::INFINITY, f64::NEG_INFINITY];
    let mut y = [f64::INFINITY, f64::NEG_INFINITY];
    let add = |a: &mut [f64; 2], v: f64| {
        if v.is_finite() {
            a[0] = a[0].min(v);
            a[1] = a[1].max(v);
        }
    };
    for s in &panel.series {
        for q in &s.points {
            add(&mut x, to_plot(xs, q[0]));
            if in_x(q[0]) {
                add(&mut y, to_plot(ys, q[1]));
            }
        }
    }
    for b in &panel.bars {
        add(&mut x, b.category as f64 - 0.5);
        add(&mut x, b.category as f64 + 0.5);
        add(&mut y, b.value);
        add(&mut y, 0.0);
    }
    if let Some(h) = &panel.heat {
        for c in &h.cells {
            c.x.iter().for_each(|v| add(&mut x, to_plot(xs, *v)));
            c.y.iter().for_each(|v| add(&mut y, to_plot(ys, *v)));
        }
    }
    for l in &panel.lines {
        if l.horizontal {
            add(&mut y, to_plot(ys, l.value));
        } else if in_x(l.value) {
            add(&mut x, to_plot(xs, l.value));
        }
    }
    let widen = |a: [f64; 2]| {
        if !(a[0].is_finite() && a[1].is_finite()) {
            return None;
        }
        let pad = if a[1] > a[0] {
            0.05 * (a[1] - a[0])
        } else {
            0.5_f64.max(0.05 * a[0].abs())
        };
        Some([a[0] - pad, a[1] + pad])
    };
    (widen(x), widen(y))
}
