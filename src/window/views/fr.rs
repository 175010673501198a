//! Comfort and road-holding frequency responses (Algorithm 1 solid, Algorithm 2 dashed, the
//! passive variants' analytic response dotted), with an optional phase plot under each gain
//! plot (Bode style, the frequency axes linked).

use egui::{RichText, Ui};
use egui_plot::{HoverPosition, Line, LineStyle, Plot, PlotPoints};

use super::axes::{log_grid, log_tick, nice_grid, nice_tick};
use super::{
    LEGEND_WIDTH, TabOutput, ViewCtx, empty_hint, legend, plot_height, plot_id, stale_banner,
    styled,
};
use suspension_print::figure::FigureView;
use suspension_print::figure::ticks::format_hz;
use suspension_print::figure::{FR_OUTPUTS, gain_y};

struct FrOutput {
    title: &'static str,
    /// Symbol of the ratio for the phase axis, e.g. "z/zr".
    ratio: &'static str,
    /// Index in `FR_OUTPUTS`.
    index: usize,
    db_label: &'static str,
    lin_label: &'static str,
}

/// The window's outputs, labelled as the print figures label them.
const fn output(index: usize) -> FrOutput {
    let (title, ratio, db_label, lin_label) = FR_OUTPUTS[index];
    FrOutput {
        title,
        ratio,
        index,
        db_label,
        lin_label,
    }
}

const FR_Z: FrOutput = output(0);
const FR_ZDD: FrOutput = output(1);
const FR_ZDEFT: FrOutput = output(2);
const FR_ZDEF: FrOutput = output(3);

fn fr_options(ui: &mut Ui, opts: &mut FigureView, extra: Option<&mut bool>) {
    ui.horizontal_wrapped(|ui| {
        ui.label("Gain:");
        ui.selectable_value(&mut opts.db, true, "dB")
            .on_hover_text("10·log10 of the variance gain F");
        ui.selectable_value(&mut opts.db, false, "linear")
            .on_hover_text("Magnitude sqrt(F)");
        ui.separator();
        ui.checkbox(&mut opts.alg2, "Algorithm 2 overlay")
            .on_hover_text("Dashed: Welch estimate from the random-road test (needs that run)");
        ui.checkbox(&mut opts.analytic, "analytic |H|")
            .on_hover_text(
                "Dotted: the exact response of the linear model of each passive variant \
             (end-stops and lift-off left out), on the same scale as Algorithm 1",
            );
        ui.checkbox(&mut opts.phase, "phase").on_hover_text(
            "A phase plot under each gain plot: the first-harmonic estimate of Algorithm 1, \
             degrees, unwrapped along frequency",
        );
        if let Some(e) = extra {
            ui.separator();
            ui.checkbox(e, "suspension deflection");
        }
        ui.separator();
        ui.label(
            RichText::new(
                "Algorithm 1 solid, Algorithm 2 dashed, analytic dotted; double-click resets",
            )
            .weak(),
        );
    });
}

/// Names of the variants whose shown curves are stale.
fn stale_names(cx: &ViewCtx, opts: &FigureView) -> Vec<String> {
    let mut out = Vec::new();
    for i in cx.drawn(opts) {
        let r = &cx.results.variants[i];
        let name = &cx.project.variants[i].name;
        if r.alg1.is_some() && r.alg1_stale {
            out.push(name.clone());
        } else if opts.alg2 && r.noise.is_some() && r.noise_stale {
            out.push(format!("{name} (Algorithm 2)"));
        }
    }
    out
}

fn fr_plot(
    ui: &mut Ui,
    cx: &ViewCtx,
    out: &FrOutput,
    opts: &FigureView,
    height: f32,
    to: &mut TabOutput,
) {
    let link = egui::Id::unique(("fr-link", out.index));
    let db = opts.db;
    let y_label = if db { out.db_label } else { out.lin_label };
    let est = cx.project.settings.estimator;
    let unit = if db { "dB" } else { "" };
    let section = ui.scope(|ui| {
        ui.label(RichText::new(out.title).strong());
        let id_name = format!("fr-{}", out.index);
        let mut plot = Plot::new(&id_name)
            .id(plot_id(&id_name))
            .height(height)
            .x_axis_label("frequency [Hz]")
            .y_axis_label(y_label)
            .x_grid_spacer(log_grid)
            .x_axis_formatter(log_tick)
            .y_grid_spacer(nice_grid)
            .y_axis_formatter(nice_tick)
            .allow_double_click_reset(true)
            .label_formatter(move |pos: &HoverPosition| {
                let (name, p) = super::hovered(pos);
                Some(format!(
                    "{name}f = {} Hz\n{:.3} {unit}",
                    format_hz(10f64.powf(p.x)),
                    p.y
                ))
            });
        if opts.phase {
            // The same y-axis width as the phase plot below, so the frequencies line up.
            plot = plot
                .y_axis_min_width(BODE_Y_AXIS_WIDTH)
                .link_axis(link, [true, false])
                .link_cursor(link, [true, false]);
        }
        let mut names = Vec::new();
        plot.show(ui, |pui| {
            for i in cx.drawn(opts) {
                let v = &cx.project.variants[i];
                let r = &cx.results.variants[i];
                if let Some(points) = &r.alg1 {
                    let (label, color) = styled(&v.name, v.color, r.alg1_stale);
                    let pts: Vec<[f64; 2]> = points
                        .iter()
                        .filter(|p| p.f_hz > 0.0)
                        .filter_map(|p| {
                            gain_y(p.gain(est, out.index), db).map(|y| [p.f_hz.log10(), y])
                        })
                        .collect();
                    if !pts.is_empty() {
                        pui.line(
                            Line::new(label, PlotPoints::from(pts))
                                .color(color)
                                .width(1.8),
                        );
                        names.push(v.name.clone());
                    }
                }
                if opts.analytic
                    && let Some(a) = r.linear.as_ref().and_then(|l| l.response.as_ref())
                {
                    let (_, color) = styled(&v.name, v.color, false);
                    let pts: Vec<[f64; 2]> = a
                        .f_hz
                        .iter()
                        .zip(&a.gain[out.index])
                        .filter(|(f, _)| **f > 0.0)
                        .filter_map(|(f, g)| gain_y(*g, db).map(|y| [f.log10(), y]))
                        .collect();
                    pui.line(
                        Line::new(format!("{} (analytic)", v.name), PlotPoints::from(pts))
                            .color(color)
                            .width(1.6)
                            .style(LineStyle::dotted_dense()),
                    );
                    names.push(format!("{} (analytic)", v.name));
                }
                if opts.alg2
                    && let Some(n) = &r.noise
                {
                    let (label, color) = styled(&v.name, v.color, r.noise_stale);
                    let c = &n.alg2;
                    let pts: Vec<[f64; 2]> = c
                        .f_hz
                        .iter()
                        .zip(&c.gain[out.index])
                        .filter(|(f, _)| **f > 0.0)
                        .filter_map(|(f, g)| gain_y(*g, db).map(|y| [f.log10(), y]))
                        .collect();
                    pui.line(
                        Line::new(format!("{label} (Algorithm 2)"), PlotPoints::from(pts))
                            .color(color)
                            .width(1.0)
                            .style(LineStyle::dashed_dense()),
                    );
                    names.push(format!("{} (Algorithm 2)", v.name));
                }
            }
        });
        to.items.extend(names);
    });
    to.grow(section.response.rect);
    if opts.phase {
        phase_plot(ui, cx, out, opts, (0.6 * height).max(140.0), link, to);
    }
}

/// Width of the y axes of a gain plot and its phase plot, points.
const BODE_Y_AXIS_WIDTH: f32 = 58.0;

/// Phase axis marks: multiples of 15°, 45°, 90° or 180° with about four labelled steps (a
/// phase plot is short: finer labels would be hidden as too close).
fn phase_grid(input: egui_plot::GridInput) -> Vec<egui_plot::GridMark> {
    let (lo, hi) = input.bounds;
    let span = hi - lo;
    if !(lo.is_finite() && hi.is_finite()) || span <= 0.0 {
        return Vec::new();
    }
    let step = [15.0, 45.0, 90.0, 180.0, 360.0, 720.0]
        .into_iter()
        .find(|s| span / s <= 4.0)
        .unwrap_or(1440.0);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last)
        .map(|k| egui_plot::GridMark {
            value: k as f64 * step,
            step_size: step,
        })
        .collect()
}

/// `phase` (rad, each in (−π, π]) in degrees, unwrapped along the sequence: a step of more
/// than half a turn between neighbours is taken as a wrap.
/// The `y` of the point of `pts` nearest to `x`.
fn nearest_y(pts: &[[f64; 2]], x: f64) -> Option<f64> {
    pts.iter()
        .min_by(|a, b| (a[0] - x).abs().total_cmp(&(b[0] - x).abs()))
        .map(|p| p[1])
}

fn unwrapped_deg(phase: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut out = Vec::new();
    let mut offset = 0.0;
    let mut last: Option<f64> = None;
    for x in phase {
        if let Some(prev) = last {
            let step = x + offset - prev;
            offset -= 360.0 * (step / 360.0).round();
        }
        let y = x + offset;
        out.push(y);
        last = Some(y);
    }
    out
}

/// The phase of `out` under its gain plot: Algorithm 1's first-harmonic estimate, and the
/// analytic phase (dotted) when that overlay is on.
fn phase_plot(
    ui: &mut Ui,
    cx: &ViewCtx,
    out: &FrOutput,
    opts: &FigureView,
    height: f32,
    link: egui::Id,
    to: &mut TabOutput,
) {
    let section = ui.scope(|ui| {
        let id_name = format!("fr-phase-{}", out.index);
        let plot = Plot::new(&id_name)
            .id(plot_id(&id_name))
            .height(height)
            .x_axis_label("frequency [Hz]")
            .y_axis_label(format!("phase of {} [°]", out.ratio))
            .y_axis_min_width(BODE_Y_AXIS_WIDTH)
            .x_grid_spacer(log_grid)
            .x_axis_formatter(log_tick)
            .y_grid_spacer(phase_grid)
            .y_axis_formatter(|mark, _| format!("{:.0}", mark.value))
            .link_axis(link, [true, false])
            .link_cursor(link, [true, false])
            .allow_double_click_reset(true)
            .label_formatter(move |pos: &HoverPosition| {
                let (name, p) = super::hovered(pos);
                Some(format!(
                    "{name}f = {} Hz\n{:.1}°",
                    format_hz(10f64.powf(p.x)),
                    p.y
                ))
            });
        let mut names = Vec::new();
        plot.show(ui, |pui| {
            for i in cx.drawn(opts) {
                let v = &cx.project.variants[i];
                let r = &cx.results.variants[i];
                // The analytic phase of a passive variant, unwrapped (finite points only).
                let analytic: Option<Vec<[f64; 2]>> = r
                    .linear
                    .as_ref()
                    .and_then(|l| l.response.as_ref())
                    .map(|a| {
                        let kept: Vec<(f64, f64)> = a
                            .f_hz
                            .iter()
                            .zip(&a.phase_rad[out.index])
                            .filter(|(f, x)| **f > 0.0 && x.is_finite())
                            .map(|(f, x)| (*f, x.to_degrees()))
                            .collect();
                        let deg = unwrapped_deg(kept.iter().map(|k| k.1));
                        kept.iter()
                            .zip(deg)
                            .map(|(k, d)| [k.0.log10(), d])
                            .collect()
                    });
                if let Some(points) = &r.alg1 {
                    let (label, color) = styled(&v.name, v.color, r.alg1_stale);
                    let kept: Vec<&suspension_engine::analysis::FrPoint> = points
                        .iter()
                        .filter(|p| p.f_hz > 0.0 && p.phase_rad[out.index].is_finite())
                        .collect();
                    let mut deg =
                        unwrapped_deg(kept.iter().map(|p| p.phase_rad[out.index].to_degrees()));
                    // The measured curve starts on the analytic curve's branch when there is
                    // one (a curve still filling in may start at any frequency).
                    if let (Some(first), Some(a)) = (kept.first(), analytic.as_deref())
                        && let Some(at) = nearest_y(a, first.f_hz.log10())
                        && let Some(d0) = deg.first().copied()
                    {
                        let shift = 360.0 * ((at - d0) / 360.0).round();
                        deg.iter_mut().for_each(|d| *d += shift);
                    }
                    let pts: Vec<[f64; 2]> = kept
                        .iter()
                        .zip(deg)
                        .map(|(p, d)| [p.f_hz.log10(), d])
                        .collect();
                    if !pts.is_empty() {
                        pui.line(
                            Line::new(format!("{label} phase"), PlotPoints::from(pts))
                                .color(color)
                                .width(1.8),
                        );
                        names.push(format!("{} phase", v.name));
                    }
                }
                if opts.analytic
                    && let Some(pts) = analytic
                    && !pts.is_empty()
                {
                    let (_, color) = styled(&v.name, v.color, false);
                    pui.line(
                        Line::new(
                            format!("{} (analytic) phase", v.name),
                            PlotPoints::from(pts),
                        )
                        .color(color)
                        .width(1.4)
                        .style(LineStyle::dotted_dense()),
                    );
                    names.push(format!("{} (analytic) phase", v.name));
                }
            }
        });
        to.items.extend(names);
    });
    to.grow(section.response.rect);
}

/// The frequency-response tab with `outputs` stacked, the legend beside them.
fn fr_tab(ui: &mut Ui, cx: &ViewCtx, opts: &mut FigureView, outputs: &[&FrOutput]) -> TabOutput {
    let mut to = TabOutput {
        stale: stale_names(cx, opts),
        ..TabOutput::default()
    };
    stale_banner(ui, &to.stale);
    let any = cx.results.variants.iter().any(|r| {
        r.alg1.is_some()
            || (opts.alg2 && r.noise.is_some())
            || (opts.analytic && r.linear.as_ref().is_some_and(|l| l.response.is_some()))
    });
    if !any {
        empty_hint(ui, "frequency response");
        return to;
    }
    // With the phase, each output takes a gain plot and a phase plot 0.6 as tall.
    let h = if opts.phase {
        let n = outputs.len() as f32;
        ((cx.size.y - 40.0 - 60.0 * n) / (1.6 * n)).max(160.0)
    } else {
        plot_height(cx.size.y - 40.0, outputs.len(), 30.0)
    };
    ui.horizontal_top(|ui| {
        let w = (cx.size.x - LEGEND_WIDTH - 24.0).max(240.0);
        ui.vertical(|ui| {
            ui.set_width(w);
            for o in outputs {
                fr_plot(ui, cx, o, opts, h, &mut to);
            }
        });
        legend(ui, cx.project, opts, &mut to);
    });
    to
}

pub fn comfort_tab(ui: &mut Ui, cx: &ViewCtx, opts: &mut FigureView) -> TabOutput {
    fr_options(ui, opts, None);
    fr_tab(ui, cx, opts, &[&FR_Z, &FR_ZDD])
}

pub fn roadholding_tab(ui: &mut Ui, cx: &ViewCtx, opts: &mut FigureView) -> TabOutput {
    let mut zdef = opts.show_zdef;
    fr_options(ui, opts, Some(&mut zdef));
    opts.show_zdef = zdef;
    if opts.show_zdef {
        fr_tab(ui, cx, opts, &[&FR_ZDEFT, &FR_ZDEF])
    } else {
        fr_tab(ui, cx, opts, &[&FR_ZDEFT])
    }
}
