//! Comfort and road-holding frequency responses (Algorithm 1 solid, Algorithm 2 dashed).

use egui::{RichText, Ui};
use egui_plot::{HoverPosition, Line, LineStyle, Plot, PlotPoints};

use super::axes::{format_hz, log_grid, log_tick, nice_grid, nice_tick};
use super::{
    LEGEND_WIDTH, TabOutput, ViewCtx, ViewOptions, empty_hint, legend, plot_height, plot_id,
    stale_banner, styled,
};

struct FrOutput {
    title: &'static str,
    /// Index in `FR_OUTPUTS`.
    index: usize,
    db_label: &'static str,
    lin_label: &'static str,
}

const FR_Z: FrOutput = FrOutput {
    title: "Chassis displacement",
    index: 0,
    db_label: "|z/zr|² [dB]",
    lin_label: "|z/zr| [m/m]",
};
const FR_ZDD: FrOutput = FrOutput {
    title: "Chassis acceleration",
    index: 1,
    db_label: "|z̈/zr|² [dB re 1 s⁻⁴]",
    lin_label: "|z̈/zr| [(m/s²)/m]",
};
const FR_ZDEFT: FrOutput = FrOutput {
    title: "Tire deflection",
    index: 2,
    db_label: "|zdeft/zr|² [dB]",
    lin_label: "|zdeft/zr| [m/m]",
};
const FR_ZDEF: FrOutput = FrOutput {
    title: "Suspension deflection",
    index: 3,
    db_label: "|zdef/zr|² [dB]",
    lin_label: "|zdef/zr| [m/m]",
};

/// Gain as plotted: dB of the variance gain, or the magnitude `sqrt F`.
fn gain_y(f: f64, db: bool) -> Option<f64> {
    if !(f.is_finite() && f > 0.0) {
        return None;
    }
    Some(if db { 10.0 * f.log10() } else { f.sqrt() })
}

fn fr_options(ui: &mut Ui, opts: &mut ViewOptions, extra: Option<&mut bool>) {
    ui.horizontal_wrapped(|ui| {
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
            RichText::new("Algorithm 1 solid, Algorithm 2 dashed; double-click resets").weak(),
        );
    });
}

/// Names of the variants whose shown curves are stale.
fn stale_names(cx: &ViewCtx, opts: &ViewOptions) -> Vec<String> {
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
    opts: &ViewOptions,
    height: f32,
    to: &mut TabOutput,
) {
    let db = opts.db;
    let y_label = if db { out.db_label } else { out.lin_label };
    let est = cx.project.settings.estimator;
    let unit = if db { "dB" } else { "" };
    let section = ui.scope(|ui| {
        ui.label(RichText::new(out.title).strong());
        let id_name = format!("fr-{}", out.index);
        let plot = Plot::new(&id_name)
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
}

/// The frequency-response tab with `outputs` stacked, the legend beside them.
fn fr_tab(ui: &mut Ui, cx: &ViewCtx, opts: &mut ViewOptions, outputs: &[&FrOutput]) -> TabOutput {
    let mut to = TabOutput {
        stale: stale_names(cx, opts),
        ..TabOutput::default()
    };
    stale_banner(ui, &to.stale);
    let any = cx
        .results
        .variants
        .iter()
        .any(|r| r.alg1.is_some() || (opts.alg2 && r.noise.is_some()));
    if !any {
        empty_hint(ui, "frequency response");
        return to;
    }
    let h = plot_height(cx.size.y - 40.0, outputs.len(), 30.0);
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

pub fn comfort_tab(ui: &mut Ui, cx: &ViewCtx, opts: &mut ViewOptions) -> TabOutput {
    fr_options(ui, opts, None);
    fr_tab(ui, cx, opts, &[&FR_Z, &FR_ZDD])
}

pub fn roadholding_tab(ui: &mut Ui, cx: &ViewCtx, opts: &mut ViewOptions) -> TabOutput {
    let mut zdef = opts.show_zdef;
    fr_options(ui, opts, Some(&mut zdef));
    opts.show_zdef = zdef;
    if opts.show_zdef {
        fr_tab(ui, cx, opts, &[&FR_ZDEFT, &FR_ZDEF])
    } else {
        fr_tab(ui, cx, opts, &[&FR_ZDEFT])
    }
}
