//! The central tabs: frequency responses, time responses, indexes, trade-off, checks.
//!
//! Plots only draw prepared results; no physics is computed here.

use std::collections::BTreeMap;

use egui::{Color32, RichText, Ui};
use egui_plot::{
    Bar, BarChart, Corner, GridInput, GridMark, HLine, HoverPosition, Legend, Line, LineStyle,
    MarkerShape, Plot, PlotPoint, PlotPoints, Points, Text,
};

use super::commands::Tab;
use super::engine::{Analysis, Signal};
use super::panels::color32;
use super::results::{self, INDEX_NAMES, Results};
use crate::project::{Integrand, Project};

/// Display options of the plots (persisted as preferences).
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct ViewOptions {
    /// Frequency gains in dB (`10·log10 F`) or linear (`sqrt F`).
    pub db: bool,
    /// Overlay Algorithm 2 (random road) on the frequency responses.
    pub alg2: bool,
    /// Signals shown in the time tabs, by `Signal::ALL` index.
    pub time_signals: [bool; 9],
    /// Also show the suspension deflection response in the road-holding tab.
    pub show_zdef: bool,
}

impl Default for ViewOptions {
    fn default() -> Self {
        let mut time_signals = [false; 9];
        time_signals[0] = true; // zr
        time_signals[2] = true; // z''
        time_signals[4] = true; // zdeft
        ViewOptions {
            db: true,
            alg2: false,
            time_signals,
            show_zdef: false,
        }
    }
}

/// What one tab drew, for export, tests and the frame-time loop.
#[derive(Clone, Debug, Default)]
pub struct TabOutput {
    /// Screen rect of the plot area (for a single-plot PNG export).
    pub rect: Option<egui::Rect>,
    /// Names of the plot items drawn, e.g. "skyhook" or "passive sweep".
    pub items: Vec<String>,
    /// Variants whose shown result is stale.
    pub stale: Vec<String>,
    /// Ids of the plots drawn (their memories hold zoom and hidden legend entries).
    pub plot_ids: Vec<egui::Id>,
}

impl TabOutput {
    fn grow(&mut self, r: egui::Rect) {
        self.rect = Some(match self.rect {
            Some(x) => x.union(r),
            None => r,
        });
    }
}

/// Make a legend click hide or show the variant in every plot of a tab, not only in the
/// plot whose legend was clicked: the plot whose hidden set changed since the last frame
/// gives its set to the others.
fn sync_hidden(ui: &Ui, group: &str, ids: &[egui::Id]) {
    use egui_plot::{ItemIdSet, PlotMemory};
    if ids.len() < 2 {
        return;
    }
    let ctx = ui.ctx();
    let key = egui::Id::unique(("hidden-sync", group));
    let prev: ItemIdSet = ctx.data(|d| d.get_temp(key)).unwrap_or_default();
    let sets: Vec<Option<ItemIdSet>> = ids
        .iter()
        .map(|id| PlotMemory::load(ctx, *id).map(|m| m.hidden_items))
        .collect();
    let Some(new) = sets.iter().flatten().find(|s| **s != prev).cloned() else {
        return;
    };
    for (id, set) in ids.iter().zip(&sets) {
        if set.as_ref() != Some(&new)
            && let Some(mut m) = PlotMemory::load(ctx, *id)
        {
            m.hidden_items = new.clone();
            m.store(ctx, *id);
        }
    }
    ctx.data_mut(|d| d.insert_temp(key, new));
    ctx.request_repaint();
}

/// A plot id independent of where the plot sits in the UI tree, so that exports drawn in
/// another context find the same plot memory.
fn plot_id(to: &mut TabOutput, name: impl std::hash::Hash + std::fmt::Debug) -> egui::Id {
    let id = egui::Id::unique(("sw-plot", name));
    to.plot_ids.push(id);
    id
}

fn stale_color(c: Color32) -> Color32 {
    c.gamma_multiply(0.45)
}

// ---------------------------------------------------------------------------------------
// Log frequency axis

/// Decade lines, plus minor lines at 2..9 of each decade, in `log10(f)` coordinates.
pub fn log_grid(input: GridInput) -> Vec<GridMark> {
    let (lo, hi) = input.bounds;
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo || hi - lo > 30.0 {
        return Vec::new();
    }
    let mut marks = Vec::new();
    let show_minor = input.base_step_size < 0.2;
    for d in (lo.floor() as i64)..=(hi.ceil() as i64) {
        let d = d as f64;
        if d >= lo && d <= hi {
            marks.push(GridMark {
                value: d,
                step_size: 1.0,
            });
        }
        if show_minor {
            for k in 2..=9 {
                let v = d + (k as f64).log10();
                if v >= lo && v <= hi {
                    marks.push(GridMark {
                        value: v,
                        step_size: 0.1,
                    });
                }
            }
        }
    }
    marks
}

/// Linear axis marks on a 1-2-5 sequence, about six labelled steps across the view
/// (egui_plot's default decade spacer can leave a plot with a single labelled line).
pub fn nice_grid(input: GridInput) -> Vec<GridMark> {
    let (lo, hi) = input.bounds;
    let span = hi - lo;
    if !(lo.is_finite() && hi.is_finite()) || span <= 0.0 {
        return Vec::new();
    }
    let step = nice_step(span);
    let minor = step / 5.0;
    let mut marks = Vec::new();
    let first = (lo / minor).ceil() as i64;
    let last = (hi / minor).floor() as i64;
    if last - first > 400 {
        return marks;
    }
    for k in first..=last {
        let v = k as f64 * minor;
        let major = (k % 5) == 0;
        marks.push(GridMark {
            value: v,
            step_size: if major { step } else { minor },
        });
    }
    marks
}

/// The 1-2-5 step giving about six steps across `span`.
fn nice_step(span: f64) -> f64 {
    let raw = span / 6.0;
    let mag = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag)
}

/// Tick label of a `nice_grid` mark: only the major steps get one, with the decimals the
/// step needs.
pub fn nice_tick(mark: GridMark, range: &std::ops::RangeInclusive<f64>) -> String {
    let span = range.end() - range.start();
    if !(span.is_finite() && span > 0.0) {
        return String::new();
    }
    let step = nice_step(span);
    let k = mark.value / step;
    if (k - k.round()).abs() > 1e-6 {
        return String::new();
    }
    let decimals = (-(step.log10().floor())).clamp(0.0, 9.0) as usize;
    let v = if mark.value.abs() < step * 1e-6 {
        0.0
    } else {
        mark.value
    };
    format!("{v:.decimals$}")
}

pub fn format_hz(f: f64) -> String {
    if f >= 100.0 {
        format!("{f:.0}")
    } else if f >= 1.0 {
        let s = format!("{f:.2}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        let s = format!("{f:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

/// Tick labels: every decade; 2 and 5 of each decade when zoomed in to a decade or two.
pub fn log_tick(mark: GridMark, range: &std::ops::RangeInclusive<f64>) -> String {
    let v = mark.value;
    let frac = v - v.floor();
    let narrow = range.end() - range.start() < 2.2;
    let is_decade = frac.abs() < 1e-9 || (1.0 - frac).abs() < 1e-9;
    let is_2_5 = (frac - 2f64.log10()).abs() < 1e-9 || (frac - 5f64.log10()).abs() < 1e-9;
    if is_decade || (narrow && is_2_5) {
        format_hz(10f64.powf(v))
    } else {
        String::new()
    }
}

/// Gain as plotted: dB of the variance gain, or the magnitude `sqrt F`.
fn gain_y(f: f64, db: bool) -> Option<f64> {
    if !(f.is_finite() && f > 0.0) {
        return None;
    }
    Some(if db { 10.0 * f.log10() } else { f.sqrt() })
}

struct FrOutput {
    title: &'static str,
    /// Where the curves usually leave room for the legend.
    legend: Corner,
    /// Index in `FR_OUTPUTS`.
    index: usize,
    db_label: &'static str,
    lin_label: &'static str,
}

const FR_Z: FrOutput = FrOutput {
    title: "Chassis displacement",
    legend: Corner::LeftBottom,
    index: 0,
    db_label: "|z/zr|² [dB]",
    lin_label: "|z/zr| [m/m]",
};
const FR_ZDD: FrOutput = FrOutput {
    title: "Chassis acceleration",
    legend: Corner::LeftTop,
    index: 1,
    db_label: "|z̈/zr|² [dB re 1 s⁻⁴]",
    lin_label: "|z̈/zr| [(m/s²)/m]",
};
const FR_ZDEFT: FrOutput = FrOutput {
    title: "Tire deflection",
    legend: Corner::LeftTop,
    index: 2,
    db_label: "|zdeft/zr|² [dB]",
    lin_label: "|zdeft/zr| [m/m]",
};
const FR_ZDEF: FrOutput = FrOutput {
    title: "Suspension deflection",
    legend: Corner::LeftBottom,
    index: 3,
    db_label: "|zdef/zr|² [dB]",
    lin_label: "|zdef/zr| [m/m]",
};

/// One variant's frequency response, ready to draw.
pub struct FrSeries {
    pub name: String,
    pub color: Color32,
    pub stale: bool,
    pub f_hz: Vec<f64>,
    /// Variance gains F per output of `FR_OUTPUTS`.
    pub gain: [Vec<f64>; 4],
    pub alg2: Option<(Vec<f64>, [Vec<f64>; 4])>,
    /// The Algorithm 2 curve comes from inputs that have changed since.
    pub alg2_stale: bool,
}

pub fn fr_series(p: &Project, r: &Results) -> Vec<FrSeries> {
    let est = p.settings.estimator;
    let mut out = Vec::new();
    for (i, v) in p.variants.iter().enumerate() {
        if !v.visible {
            continue;
        }
        let alg1 = r.fr_points(p, i);
        let noise = r.shown(p, i, Analysis::Noise);
        let alg2_stale = noise.as_ref().is_some_and(|s| s.stale);
        let alg2 = noise
            .and_then(|s| r.noise.get(&s.key))
            .map(|n| (n.outcome.alg2.f_hz.clone(), n.outcome.alg2.gain.clone()));
        if alg1.is_none() && alg2.is_none() {
            continue;
        }
        let (points, stale) = match alg1 {
            Some((pts, s)) => (pts, s.stale),
            None => (
                Vec::new(),
                r.shown(p, i, Analysis::Noise).is_some_and(|s| s.stale),
            ),
        };
        let mut gain: [Vec<f64>; 4] = Default::default();
        for (k, g) in gain.iter_mut().enumerate() {
            *g = points.iter().map(|pt| pt.gain(est, k)).collect();
        }
        out.push(FrSeries {
            name: v.name.clone(),
            color: color32(v.color),
            stale,
            f_hz: points.iter().map(|pt| pt.f_hz).collect(),
            gain,
            alg2,
            alg2_stale,
        });
    }
    out
}

fn fr_plot(
    ui: &mut Ui,
    id: &str,
    out: &FrOutput,
    series: &[FrSeries],
    opts: &ViewOptions,
    height: f32,
    to: &mut TabOutput,
) {
    let r = ui
        .scope(|ui| fr_plot_inner(ui, id, out, series, opts, height, to))
        .response
        .rect;
    to.grow(r);
}

fn fr_plot_inner(
    ui: &mut Ui,
    id: &str,
    out: &FrOutput,
    series: &[FrSeries],
    opts: &ViewOptions,
    height: f32,
    to: &mut TabOutput,
) {
    let db = opts.db;
    let y_label = if db { out.db_label } else { out.lin_label };
    ui.label(RichText::new(out.title).strong());
    let unit = if db { "dB" } else { "" };
    let plot = Plot::new(id)
        .id(plot_id(to, id))
        .height(height)
        .legend(
            Legend::default()
                .position(out.legend)
                .follow_insertion_order(true),
        )
        .x_axis_label("frequency [Hz]")
        .y_axis_label(y_label)
        .x_grid_spacer(log_grid)
        .x_axis_formatter(log_tick)
        .y_grid_spacer(nice_grid)
        .y_axis_formatter(nice_tick)
        .allow_double_click_reset(true)
        .label_formatter(move |pos: &HoverPosition| match pos {
            HoverPosition::NearDataPoint {
                plot_name,
                position,
                ..
            } => Some(format!(
                "{plot_name}\nf = {} Hz\n{:.3} {unit}",
                format_hz(10f64.powf(position.x)),
                position.y
            )),
            HoverPosition::Elsewhere { position } => Some(format!(
                "f = {} Hz\n{:.3} {unit}",
                format_hz(10f64.powf(position.x)),
                position.y
            )),
        });
    let mut names = Vec::new();
    // A legend in a bottom corner grows upwards: feed it in reverse to keep project order.
    let bottom = matches!(out.legend, Corner::LeftBottom | Corner::RightBottom);
    let ordered: Vec<&FrSeries> = if bottom {
        series.iter().rev().collect()
    } else {
        series.iter().collect()
    };
    let resp = plot.show(ui, |pui| {
        for s in ordered {
            let color = if s.stale {
                stale_color(s.color)
            } else {
                s.color
            };
            let label = if s.stale {
                format!("{} (stale)", s.name)
            } else {
                s.name.clone()
            };
            let pts: Vec<[f64; 2]> = s
                .f_hz
                .iter()
                .zip(&s.gain[out.index])
                .filter(|(f, _)| **f > 0.0)
                .filter_map(|(f, g)| gain_y(*g, db).map(|y| [f.log10(), y]))
                .collect();
            if !pts.is_empty() {
                pui.line(
                    Line::new(label.clone(), PlotPoints::from(pts))
                        .color(color)
                        .width(1.8)
                        .id(&s.name),
                );
                names.push(s.name.clone());
            }
            if opts.alg2
                && let Some((f, g)) = &s.alg2
            {
                let color = if s.alg2_stale {
                    stale_color(s.color)
                } else {
                    s.color
                };
                let pts: Vec<[f64; 2]> = f
                    .iter()
                    .zip(&g[out.index])
                    .filter(|(f, _)| **f > 0.0)
                    .filter_map(|(f, g)| gain_y(*g, db).map(|y| [f.log10(), y]))
                    .collect();
                pui.line(
                    Line::new(label.clone(), PlotPoints::from(pts))
                        .color(color)
                        .width(1.0)
                        .style(LineStyle::dashed_dense())
                        // Same id as the Algorithm 1 line: one legend click hides both.
                        .id(&s.name),
                );
                names.push(format!("{} (Algorithm 2)", s.name));
            }
        }
    });
    let _ = resp;
    to.items.extend(names);
}

fn empty_hint(ui: &mut Ui, what: &str) {
    ui.add_space(20.0);
    ui.vertical_centered(|ui| {
        ui.label(
            RichText::new(format!("No {what} yet. Press Run all (F5)."))
                .weak()
                .size(16.0),
        );
    });
}

fn fr_options(ui: &mut Ui, opts: &mut ViewOptions, extra: Option<&mut bool>) {
    ui.horizontal(|ui| {
        ui.label("Gain:");
        ui.selectable_value(&mut opts.db, true, "dB")
            .on_hover_text("10·log10 of the variance gain F");
        ui.selectable_value(&mut opts.db, false, "linear")
            .on_hover_text("Magnitude sqrt(F)");
        ui.separator();
        ui.checkbox(&mut opts.alg2, "Algorithm 2 overlay")
            .on_hover_text("Dashed: Welch estimate from the random-road test (needs that run)");
        if let Some(e) = extra {
            ui.separator();
            ui.checkbox(e, "suspension deflection");
        }
        ui.separator();
        ui.label(
            RichText::new(
                "Algorithm 1 solid, Algorithm 2 dashed; double-click a plot to reset its view",
            )
            .weak(),
        );
    });
}

fn stale_banner(ui: &mut Ui, stale: &[String]) {
    if !stale.is_empty() {
        ui.label(
            RichText::new(format!(
                "Stale (inputs changed, not re-run yet): {}",
                stale.join(", ")
            ))
            .color(Color32::from_rgb(200, 140, 0)),
        );
    }
}

/// The frequency-response series of the visible variants, with the stale ones listed in
/// `to` and a banner; `None` (and a hint) when nothing has run yet.
fn fr_series_shown(
    ui: &mut Ui,
    p: &Project,
    r: &Results,
    to: &mut TabOutput,
    alg2_shown: bool,
) -> Option<Vec<FrSeries>> {
    let series = fr_series(p, r);
    to.stale = series
        .iter()
        .filter(|s| s.stale)
        .map(|s| s.name.clone())
        .chain(
            series
                .iter()
                .filter(|s| alg2_shown && s.alg2.is_some() && s.alg2_stale)
                .map(|s| format!("{} (Algorithm 2)", s.name)),
        )
        .collect();
    stale_banner(ui, &to.stale);
    if series.is_empty() {
        empty_hint(ui, "frequency response");
        return None;
    }
    Some(series)
}

pub fn comfort_tab(ui: &mut Ui, p: &Project, r: &Results, opts: &mut ViewOptions) -> TabOutput {
    let mut to = TabOutput::default();
    fr_options(ui, opts, None);
    let Some(series) = fr_series_shown(ui, p, r, &mut to, opts.alg2) else {
        return to;
    };
    let h = ((ui.available_height() - 50.0) / 2.0).max(120.0);
    fr_plot(ui, "fr-z", &FR_Z, &series, opts, h, &mut to);
    fr_plot(ui, "fr-zdd", &FR_ZDD, &series, opts, h, &mut to);
    sync_hidden(ui, "comfort", &to.plot_ids);
    to
}

pub fn roadholding_tab(ui: &mut Ui, p: &Project, r: &Results, opts: &mut ViewOptions) -> TabOutput {
    let mut to = TabOutput::default();
    let mut zdef = opts.show_zdef;
    fr_options(ui, opts, Some(&mut zdef));
    opts.show_zdef = zdef;
    let Some(series) = fr_series_shown(ui, p, r, &mut to, opts.alg2) else {
        return to;
    };
    let n = if opts.show_zdef { 2.0 } else { 1.0 };
    let h = ((ui.available_height() - 25.0 * n) / n).max(120.0);
    fr_plot(ui, "fr-zdeft", &FR_ZDEFT, &series, opts, h, &mut to);
    if opts.show_zdef {
        fr_plot(ui, "fr-zdef", &FR_ZDEF, &series, opts, h, &mut to);
    }
    sync_hidden(ui, "roadholding", &to.plot_ids);
    to
}

// ---------------------------------------------------------------------------------------
// Time responses

/// Display scale of a signal: metres are shown in mm.
pub fn display_scale(s: Signal) -> (f64, &'static str) {
    match s.unit() {
        "m" => (1e3, "mm"),
        u => (1.0, u),
    }
}

/// Symbol of a signal for axis titles.
pub fn symbol(s: Signal) -> &'static str {
    match s {
        Signal::Zr => "zr",
        Signal::Z => "z",
        Signal::Zdd => "z̈",
        Signal::Zt => "zt",
        Signal::Zdeft => "zdeft",
        Signal::Zdef => "zdef",
        Signal::Force => "Fd",
        Signal::C => "c",
        Signal::Fn => "Fn",
    }
}

pub fn time_tab(
    ui: &mut Ui,
    p: &Project,
    r: &Results,
    opts: &mut ViewOptions,
    a: Analysis,
) -> TabOutput {
    let mut to = TabOutput::default();
    ui.horizontal_wrapped(|ui| {
        ui.label("Signals:");
        for (k, s) in Signal::ALL.iter().enumerate() {
            ui.toggle_value(&mut opts.time_signals[k], s.label())
                .on_hover_text(format!("unit: {}", s.unit()));
        }
    });
    let mut series = Vec::new();
    for (i, v) in p.variants.iter().enumerate() {
        if !v.visible {
            continue;
        }
        let Some(shown) = r.shown(p, i, a) else {
            continue;
        };
        let prepared = match a {
            Analysis::Bump => r.bump.get(&shown.key).map(|b| b.prepared.clone()),
            _ => r.noise.get(&shown.key).map(|n| n.prepared.clone()),
        };
        if let Some(pr) = prepared {
            if shown.stale {
                to.stale.push(v.name.clone());
            }
            series.push((v.name.clone(), color32(v.color), shown.stale, pr));
        }
    }
    stale_banner(ui, &to.stale);
    if series.is_empty() {
        empty_hint(ui, "time response");
        return to;
    }
    let chosen: Vec<Signal> = Signal::ALL
        .iter()
        .zip(opts.time_signals)
        .filter(|(_, on)| *on)
        .map(|(s, _)| *s)
        .collect();
    if chosen.is_empty() {
        ui.label("Choose at least one signal.");
        return to;
    }
    let n = chosen.len() as f32;
    let h = ((ui.available_height() - 22.0 * n) / n).max(90.0);
    let link = egui::Id::unique(("time-link", a == Analysis::Bump));
    egui::ScrollArea::vertical().show(ui, |ui| {
        for (k, sig) in chosen.into_iter().enumerate() {
            let (scale, unit) = display_scale(sig);
            let section = ui.scope(|ui| {
                ui.label(RichText::new(sig.label()).strong());
                let y_label = format!("{} [{unit}]", symbol(sig));
                let plot_id_name = format!("time-{a:?}-{}", sig.csv_name());
                let id = plot_id(&mut to, &plot_id_name);
                // One legend, on the first plot: a click there hides the variant in all.
                let mut plot = Plot::new(&plot_id_name).id(id).height(h);
                if k == 0 {
                    plot = plot.legend(
                        Legend::default()
                            .position(Corner::RightTop)
                            .follow_insertion_order(true),
                    );
                }
                plot.x_axis_label("time [s]")
                    .y_axis_label(y_label)
                    .x_grid_spacer(nice_grid)
                    .x_axis_formatter(nice_tick)
                    .y_grid_spacer(nice_grid)
                    .y_axis_formatter(nice_tick)
                    .link_axis(link, [true, false])
                    .link_cursor(link, [true, false])
                    .label_formatter(move |pos: &HoverPosition| match pos {
                        HoverPosition::NearDataPoint {
                            plot_name,
                            position,
                            ..
                        } => Some(format!(
                            "{plot_name}\nt = {:.4} s\n{:.4} {unit}",
                            position.x, position.y
                        )),
                        HoverPosition::Elsewhere { position } => {
                            Some(format!("t = {:.4} s\n{:.4} {unit}", position.x, position.y))
                        }
                    })
                    .show(ui, |pui| {
                        for (name, color, stale, pr) in &series {
                            let y = pr.get(sig);
                            let pts: Vec<[f64; 2]> = pr
                                .t_s
                                .iter()
                                .zip(y)
                                .filter(|(_, y)| y.is_finite())
                                .map(|(t, y)| [*t, y * scale])
                                .collect();
                            let label = if *stale {
                                format!("{name} (stale)")
                            } else {
                                name.clone()
                            };
                            let color = if *stale { stale_color(*color) } else { *color };
                            pui.line(
                                Line::new(label, PlotPoints::from(pts))
                                    .color(color)
                                    .width(1.3)
                                    .id(name),
                            );
                        }
                    });
            });
            to.grow(section.response.rect);
            to.items
                .extend(series.iter().map(|s| format!("{} {}", s.0, sig.csv_name())));
        }
    });
    let group = if a == Analysis::Bump {
        "time-bump"
    } else {
        "time-noise"
    };
    sync_hidden(ui, group, &to.plot_ids);
    to
}

// ---------------------------------------------------------------------------------------
// Indexes

pub fn integrand_note(p: &Project) -> &'static str {
    match p.settings.integrand {
        Integrand::GainSquared => "frequency indexes integrate F = |H|² (gain squared)",
        Integrand::VarianceGainSquared => "frequency indexes integrate F² (variance gain squared)",
    }
}

pub fn indexes_tab(ui: &mut Ui, p: &Project, r: &Results) -> TabOutput {
    let mut to = TabOutput::default();
    let rows: Vec<(String, Color32, [Option<f64>; 4])> = p
        .variants
        .iter()
        .enumerate()
        .filter(|(_, v)| v.visible)
        .map(|(i, v)| {
            let ix = results::indexes(r, p, i);
            if ix.stale {
                (
                    format!("{} (stale)", v.name),
                    stale_color(color32(v.color)),
                    ix.values(),
                )
            } else {
                (v.name.clone(), color32(v.color), ix.values())
            }
        })
        .collect();
    to.stale = rows
        .iter()
        .filter_map(|r| r.0.strip_suffix(" (stale)").map(str::to_string))
        .collect();
    ui.label(
        RichText::new(format!(
            "Relative to \"{}\" (below 1 is better); {}.",
            p.settings.reference,
            integrand_note(p)
        ))
        .weak(),
    );
    if rows.iter().all(|(_, _, v)| v.iter().all(|x| x.is_none())) {
        empty_hint(
            ui,
            "indexes (they need Algorithm 1 and the random-road test of the reference too)",
        );
        return to;
    }
    let n = rows.len().max(1) as f64;
    let width = 0.8 / n;
    ui.horizontal_top(|ui| {
        let plot_w = (ui.available_width() - 380.0).max(300.0);
        let id = plot_id(&mut to, "indexes");
        let section = ui.scope(|ui| {
            Plot::new("indexes")
                .id(id)
                .width(plot_w)
                .height(ui.available_height().max(200.0))
                .legend(
                    Legend::default()
                        .position(Corner::LeftTop)
                        .follow_insertion_order(true),
                )
                .x_axis_label("index")
                .y_axis_label("index relative to the reference [-]")
                .x_grid_spacer(|input: GridInput| {
                    (0..4)
                        .filter(|k| {
                            (*k as f64) >= input.bounds.0 - 0.5
                                && (*k as f64) <= input.bounds.1 + 0.5
                        })
                        .map(|k| GridMark {
                            value: k as f64,
                            step_size: 1.0,
                        })
                        .collect()
                })
                .x_axis_formatter(|mark, _| {
                    let k = mark.value.round();
                    if (mark.value - k).abs() < 1e-6 && (0.0..4.0).contains(&k) {
                        INDEX_NAMES[k as usize].to_string()
                    } else {
                        String::new()
                    }
                })
                .include_y(0.0)
                .include_y(1.2)
                .y_grid_spacer(nice_grid)
                .y_axis_formatter(nice_tick)
                .show(ui, |pui| {
                    pui.hline(
                        HLine::new("reference = 1", 1.0)
                            .color(Color32::GRAY)
                            .style(LineStyle::dashed_loose()),
                    );
                    for (j, (name, color, vals)) in rows.iter().enumerate() {
                        let offset = (j as f64 - (n - 1.0) / 2.0) * width;
                        let bars: Vec<Bar> = vals
                            .iter()
                            .enumerate()
                            .filter_map(|(k, v)| {
                                v.map(|v| {
                                    Bar::new(k as f64 + offset, v)
                                        .width(width * 0.9)
                                        .name(format!("{name}: {}", INDEX_NAMES[k]))
                                })
                            })
                            .collect();
                        pui.bar_chart(
                            BarChart::new(name.clone(), bars)
                                .color(*color)
                                .element_formatter(Box::new(|b, _| {
                                    format!("{}\n{:.3}", b.name, b.value)
                                })),
                        );
                    }
                })
        });
        to.items.extend(rows.iter().map(|r| r.0.clone()));
        to.grow(section.response.rect);
        ui.vertical(|ui| {
            egui::ScrollArea::vertical()
                .id_salt("index-table")
                .show(ui, |ui| {
                    egui::Grid::new("index-table-grid")
                        .striped(true)
                        .num_columns(5)
                        .show(ui, |ui| {
                            ui.label(RichText::new("variant").strong());
                            for n in INDEX_NAMES {
                                ui.label(RichText::new(n).strong());
                            }
                            ui.end_row();
                            for (name, color, vals) in &rows {
                                ui.label(RichText::new(name).color(*color));
                                for v in vals {
                                    match v {
                                        Some(v) => {
                                            let c = if *v < 1.0 - 1e-9 {
                                                Color32::from_rgb(40, 160, 60)
                                            } else {
                                                ui.visuals().text_color()
                                            };
                                            ui.label(
                                                RichText::new(format!("{v:.3}"))
                                                    .color(c)
                                                    .monospace(),
                                            )
                                        }
                                        None => ui.label(RichText::new("-").weak()),
                                    };
                                }
                                ui.end_row();
                            }
                        });
                });
        });
    });
    to
}

// ---------------------------------------------------------------------------------------
// Trade-off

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

pub fn tradeoff_tab(ui: &mut Ui, p: &Project, r: &Results) -> TabOutput {
    let mut to = TabOutput::default();
    let reference = results::reference_energies(r, p);
    let curve = r.tradeoff_shown(p);
    let Some(((ecr, erhr), (tr, stale))) = reference.zip(curve) else {
        empty_hint(ui, "trade-off curve (it needs the reference's Algorithm 1)");
        return to;
    };
    if stale {
        to.stale.push("passive sweep".into());
    }
    // The landmarks are exact points of the same sweep: the curve passes through them.
    let mut pts: Vec<(f64, f64, f64)> =
        tr.c.iter()
            .zip(&tr.energies)
            .filter_map(|(c, e)| e.map(|(a, b)| (*c, a / ecr, b / erhr)))
            .collect();
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    ui.label(
        RichText::new(format!(
            "Passive damping swept from {:.0} to {:.0} N·s/m on \"{}\" (colour: light = soft, dark = stiff); {}.{}",
            p.settings.tradeoff.c_low,
            p.settings.tradeoff.c_high,
            tr.vehicle,
            integrand_note(p),
            if stale { " Stale: inputs changed." } else { "" }
        ))
        .weak(),
    );
    let dark = ui.visuals().dark_mode;
    let (c_lo, c_hi) = (
        p.settings.tradeoff.c_low.max(1e-9).ln(),
        p.settings.tradeoff.c_high.max(1e-9).ln(),
    );
    let variant_pts: Vec<(String, Color32, f64, f64)> = p
        .variants
        .iter()
        .enumerate()
        .filter(|(_, v)| v.visible)
        .filter_map(|(i, v)| {
            let ix = results::indexes(r, p, i);
            let (name, color) = if ix.stale {
                (format!("{} (stale)", v.name), stale_color(color32(v.color)))
            } else {
                (v.name.clone(), color32(v.color))
            };
            Some((name, color, ix.jc_freq?, ix.jrh_freq?))
        })
        .collect();
    let marks: Vec<(String, f64, f64)> = tr
        .marks
        .iter()
        .filter_map(|(name, k)| {
            let c = tr.c.get(*k)?;
            let (a, b) = (*tr.energies.get(*k)?)?;
            Some((format!("{name} = {c:.0}"), a / ecr, b / erhr))
        })
        .collect();
    let hover_pts = pts.clone();
    // Open on the region of the variants and the landmarks (the soft end of the sweep
    // runs far up and would squeeze them); double-click returns here.
    let mut xs: Vec<f64> = variant_pts
        .iter()
        .map(|v| v.2)
        .chain(marks.iter().map(|m| m.1))
        .collect();
    let mut ys: Vec<f64> = variant_pts
        .iter()
        .map(|v| v.3)
        .chain(marks.iter().map(|m| m.2))
        .collect();
    if xs.is_empty() {
        xs = pts.iter().map(|p| p.1).collect();
        ys = pts.iter().map(|p| p.2).collect();
    }
    let span = |v: &[f64]| {
        let lo = v
            .iter()
            .copied()
            .filter(|x| x.is_finite())
            .fold(f64::INFINITY, f64::min);
        let hi = v
            .iter()
            .copied()
            .filter(|x| x.is_finite())
            .fold(f64::NEG_INFINITY, f64::max);
        if !(lo.is_finite() && hi.is_finite()) {
            return (0.0, 2.0);
        }
        let pad = ((hi - lo) * 0.25).max(0.1);
        ((lo - pad).max(0.0), hi + pad)
    };
    let (bx, by) = (span(&xs), span(&ys));
    let id = plot_id(&mut to, "tradeoff");
    let section = ui.scope(|ui| {
        Plot::new("tradeoff")
            .id(id)
            .height(ui.available_height().max(200.0))
            .legend(
                Legend::default()
                    .position(Corner::RightTop)
                    .follow_insertion_order(true),
            )
            .x_axis_label("comfort index J̃c [-]")
            .y_axis_label("road-holding index J̃rh [-]")
            .default_x_bounds(bx.0, bx.1)
            .default_y_bounds(by.0, by.1)
            .x_grid_spacer(nice_grid)
            .x_axis_formatter(nice_tick)
            .y_grid_spacer(nice_grid)
            .y_axis_formatter(nice_tick)
            .label_formatter(move |pos: &HoverPosition| {
                let (name, position) = match pos {
                    HoverPosition::NearDataPoint {
                        plot_name,
                        position,
                        ..
                    } => (*plot_name, *position),
                    HoverPosition::Elsewhere { position } => ("", *position),
                };
                let nearest = hover_pts.iter().min_by(|a, b| {
                    let da = (a.1 - position.x).powi(2) + (a.2 - position.y).powi(2);
                    let db = (b.1 - position.x).powi(2) + (b.2 - position.y).powi(2);
                    da.total_cmp(&db)
                });
                let mut s = String::new();
                if name == "passive sweep"
                    && let Some(n) = nearest
                {
                    s = format!("passive c = {:.0} N·s/m\n", n.0);
                } else if !name.is_empty() {
                    s = format!("{name}\n");
                }
                Some(format!(
                    "{s}J̃c = {:.3}\nJ̃rh = {:.3}",
                    position.x, position.y
                ))
            })
            .show(ui, |pui| {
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
                let mut labels = Vec::new();
                for (name, x, y) in &marks {
                    pui.points(
                        Points::new("passive landmarks", vec![[*x, *y]])
                            .shape(MarkerShape::Diamond)
                            .radius(6.0)
                            .color(Color32::GRAY),
                    );
                    labels.push(PointLabel {
                        series: "passive landmarks".into(),
                        text: name.clone(),
                        color: Color32::GRAY,
                        at: PlotPoint::new(*x, *y),
                        size: 12.5,
                    });
                }
                for (name, color, x, y) in &variant_pts {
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
                place_labels(pui, labels);
            })
    });
    to.items.push("passive sweep".into());
    to.items.extend(variant_pts.iter().map(|v| v.0.clone()));
    to.grow(section.response.rect);
    to
}

// ---------------------------------------------------------------------------------------
// Checks

pub fn checks_tab(ui: &mut Ui, p: &Project, r: &Results) -> TabOutput {
    let mut to = TabOutput::default();
    ui.label(RichText::new("Specification checks of the chapter's section 4.1 (comfort peak from Algorithm 1, tire contact and stroke from the time tests).").weak());
    let mut any = false;
    egui::ScrollArea::vertical().show(ui, |ui| {
        egui::Grid::new("checks-grid")
            .striped(true)
            .num_columns(6)
            .min_col_width(60.0)
            .show(ui, |ui| {
                for h in [
                    "variant",
                    "check",
                    "what is measured",
                    "measured",
                    "limit",
                    "result",
                ] {
                    ui.label(RichText::new(h).strong());
                }
                ui.end_row();
                for (i, v) in p.variants.iter().enumerate() {
                    let Some(list) = results::checks(r, p, i) else {
                        ui.label(RichText::new(&v.name).color(color32(v.color)));
                        ui.label(RichText::new("not run").weak());
                        ui.label(RichText::new("needs Algorithm 1 or the time tests").weak());
                        ui.end_row();
                        continue;
                    };
                    any = true;
                    for (k, c) in list.iter().enumerate() {
                        if k == 0 {
                            ui.label(RichText::new(&v.name).color(color32(v.color)));
                        } else {
                            ui.label("");
                        }
                        ui.label(c.name);
                        ui.label(&c.description);
                        if c.value.is_finite() {
                            ui.label(RichText::new(format!("{:.4}", c.value)).monospace());
                        } else {
                            ui.label(RichText::new("-").weak());
                        }
                        ui.label(RichText::new(format!("{:.4}", c.limit)).monospace());
                        if !c.applicable {
                            ui.label(RichText::new("n/a").weak()).on_hover_text(
                                "The results of this variant do not allow the check",
                            );
                        } else if c.pass {
                            ui.label(
                                RichText::new("pass")
                                    .color(Color32::from_rgb(40, 160, 60))
                                    .strong(),
                            );
                        } else {
                            ui.label(
                                RichText::new("FAIL")
                                    .color(Color32::from_rgb(220, 50, 40))
                                    .strong(),
                            );
                        }
                        ui.end_row();
                        to.items.push(format!("{} {}", v.name, c.name));
                    }
                }
            });
    });
    if !any {
        to.items.clear();
    }
    to
}

/// Draw `tab`.
pub fn tab(ui: &mut Ui, tab: Tab, p: &Project, r: &Results, opts: &mut ViewOptions) -> TabOutput {
    match tab {
        Tab::ComfortFr => comfort_tab(ui, p, r, opts),
        Tab::RoadHoldingFr => roadholding_tab(ui, p, r, opts),
        Tab::TimeBump => time_tab(ui, p, r, opts, Analysis::Bump),
        Tab::TimeNoise => time_tab(ui, p, r, opts, Analysis::Noise),
        Tab::Indexes => indexes_tab(ui, p, r),
        Tab::Tradeoff => tradeoff_tab(ui, p, r),
        Tab::Checks => checks_tab(ui, p, r),
    }
}

/// Columns of CSV text of the data behind `tab`, in SI units.
pub fn tab_csv(tab: Tab, p: &Project, r: &Results, opts: &ViewOptions) -> String {
    let mut out = String::new();
    let esc = |s: &str| {
        if s.contains(',') || s.contains('"') {
            format!("\"{}\"", s.replace('"', "\"\""))
        } else {
            s.to_string()
        }
    };
    match tab {
        Tab::ComfortFr | Tab::RoadHoldingFr => {
            let outputs: Vec<&FrOutput> = if tab == Tab::ComfortFr {
                vec![&FR_Z, &FR_ZDD]
            } else if opts.show_zdef {
                vec![&FR_ZDEFT, &FR_ZDEF]
            } else {
                vec![&FR_ZDEFT]
            };
            let names = ["z", "zdd", "zdeft", "zdef"];
            out.push_str("variant,algorithm,f_hz");
            for o in &outputs {
                out.push_str(&format!(",F_{}", names[o.index]));
            }
            out.push('\n');
            for s in fr_series(p, r) {
                for (k, f) in s.f_hz.iter().enumerate() {
                    out.push_str(&format!("{},1,{f}", esc(&s.name)));
                    for o in &outputs {
                        out.push_str(&format!(
                            ",{}",
                            s.gain[o.index].get(k).copied().unwrap_or(f64::NAN)
                        ));
                    }
                    out.push('\n');
                }
                if opts.alg2
                    && let Some((f2, g2)) = &s.alg2
                {
                    for (k, f) in f2.iter().enumerate() {
                        out.push_str(&format!("{},2,{f}", esc(&s.name)));
                        for o in &outputs {
                            out.push_str(&format!(
                                ",{}",
                                g2[o.index].get(k).copied().unwrap_or(f64::NAN)
                            ));
                        }
                        out.push('\n');
                    }
                }
            }
        }
        Tab::TimeBump | Tab::TimeNoise => {
            let a = if tab == Tab::TimeBump {
                Analysis::Bump
            } else {
                Analysis::Noise
            };
            out.push_str("variant,t_s");
            for s in Signal::ALL {
                out.push_str(&format!(",{}", s.csv_name()));
            }
            out.push('\n');
            for (i, v) in p.variants.iter().enumerate() {
                if !v.visible {
                    continue;
                }
                let Some(sh) = r.shown(p, i, a) else { continue };
                let series = match a {
                    Analysis::Bump => r.bump.get(&sh.key).map(|b| &b.test.series),
                    _ => r.noise.get(&sh.key).map(|n| &n.outcome.test.series),
                };
                let Some(series) = series else { continue };
                for (k, t) in series.t_s.iter().enumerate() {
                    out.push_str(&format!("{},{t}", esc(&v.name)));
                    for s in Signal::ALL {
                        out.push_str(&format!(
                            ",{}",
                            series.get(s).get(k).copied().unwrap_or(f64::NAN)
                        ));
                    }
                    out.push('\n');
                }
            }
        }
        Tab::Indexes => {
            out.push_str(&format!(
                "# reference: {}; {}\n",
                p.settings.reference,
                integrand_note(p)
            ));
            out.push_str("variant,Jc_freq,Jrh_freq,Jc_time,Jrh_time\n");
            for (i, v) in p.variants.iter().enumerate() {
                let vals = results::indexes(r, p, i).values();
                let cells: Vec<String> = vals
                    .iter()
                    .map(|x| x.map(|x| x.to_string()).unwrap_or_default())
                    .collect();
                out.push_str(&format!("{},{}\n", esc(&v.name), cells.join(",")));
            }
        }
        Tab::Tradeoff => {
            out.push_str("c_ns_per_m,Jc_freq,Jrh_freq\n");
            if let (Some((ecr, erhr)), Some((tr, _))) =
                (results::reference_energies(r, p), r.tradeoff_shown(p))
            {
                let mut rows: BTreeMap<u64, (f64, f64, f64)> = BTreeMap::new();
                for (c, e) in tr.c.iter().zip(&tr.energies) {
                    if let Some((a, b)) = e {
                        rows.insert(c.to_bits(), (*c, a / ecr, b / erhr));
                    }
                }
                let mut rows: Vec<_> = rows.into_values().collect();
                rows.sort_by(|a, b| a.0.total_cmp(&b.0));
                for (c, x, y) in rows {
                    out.push_str(&format!("{c},{x},{y}\n"));
                }
            }
        }
        Tab::Checks => {
            out.push_str("variant,check,description,value,limit,pass,applicable\n");
            for (i, v) in p.variants.iter().enumerate() {
                for c in results::checks(r, p, i).unwrap_or_default() {
                    out.push_str(&format!(
                        "{},{},{},{},{},{},{}\n",
                        esc(&v.name),
                        esc(c.name),
                        esc(&c.description),
                        c.value,
                        c.limit,
                        c.pass,
                        c.applicable
                    ));
                }
            }
        }
    }
    out
}
