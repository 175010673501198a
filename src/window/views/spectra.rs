//! Response spectra of the broad-band tests: the engine's one-sided Welch PSDs of z̈, W·z̈,
//! zdeft and zdef, log-log, one curve per variant, the band RMS in the legend; the road's
//! PSD optionally, dashed grey.

use egui::{Color32, RichText, Ui};
use egui_plot::{HoverPosition, Line, LineStyle, Plot, PlotPoints};

use super::axes::{log_grid, log_tick, log_value_grid, log_value_tick};
use super::{
    TabOutput, ViewCtx, empty_hint, legend_with, plot_height, plot_id, road_test_selector,
    stale_banner, styled,
};
use suspension_engine::analysis::PSD_SIGNALS;
use suspension_engine::project::Project;
use suspension_print::figure::FigureView;
use suspension_print::figure::ticks::format_hz;

/// Legend column of this tab: wide enough for "name — 0.842 m/s² RMS".
const SPECTRA_LEGEND_WIDTH: f32 = 200.0;

/// Symbol of a `PSD_SIGNALS` entry, with the project's weighting for `W·z̈`.
fn symbol(p: &Project, k: usize) -> &'static str {
    match k {
        0 => "z̈",
        1 => p.settings.ride.weighting.weighted_zdd(),
        2 => "zdeft",
        _ => "zdef",
    }
}

/// Display scale and unit of an RMS of a `PSD_SIGNALS` entry (deflections in mm).
fn rms_unit(k: usize) -> (f64, &'static str) {
    match PSD_SIGNALS[k.min(3)].2 {
        "m" => (1e3, "mm"),
        u => (1.0, u),
    }
}

/// "0.842 m/s² RMS" or "3.51 mm RMS".
pub fn rms_text(k: usize, rms: f64) -> String {
    let (scale, unit) = rms_unit(k);
    format!("{:.3} {unit} RMS", rms * scale)
}

/// `log10` of the points of a PSD that can be drawn on log axes.
fn log_points(f: &[f64], g: &[f64]) -> Vec<[f64; 2]> {
    f.iter()
        .zip(g)
        .filter(|(f, g)| **f > 0.0 && g.is_finite() && **g > 1e-40)
        .map(|(f, g)| [f.log10(), g.log10()])
        .collect()
}

pub fn spectra_tab(ui: &mut Ui, cx: &ViewCtx, opts: &mut FigureView) -> TabOutput {
    let p = cx.project;
    let mut to = TabOutput::default();
    let test = road_test_selector(ui, p, &mut opts.spectra_test);
    opts.spectra_signal = opts.spectra_signal.min(PSD_SIGNALS.len() - 1);
    ui.horizontal_wrapped(|ui| {
        ui.label("Signal:");
        for (k, (_, label, _)) in PSD_SIGNALS.iter().enumerate() {
            ui.selectable_value(&mut opts.spectra_signal, k, symbol(p, k))
                .on_hover_text(*label);
        }
        ui.separator();
        ui.checkbox(&mut opts.spectra_road, "road PSD")
            .on_hover_text("The road height's PSD zr, m²/Hz (dashed grey)");
    });
    let sig = opts.spectra_signal;
    let series: Vec<(usize, &suspension_engine::analysis::NoiseOutcome, bool)> = cx
        .drawn(opts)
        .filter_map(|i| {
            test.outcome(&cx.results.variants[i])
                .map(|(o, st)| (i, o, st))
        })
        .collect();
    to.stale = series
        .iter()
        .filter(|s| s.2)
        .map(|s| p.variants[s.0].name.clone())
        .collect();
    stale_banner(ui, &to.stale);
    // Any variant's result (hidden ones too): with every variant hidden the plot and its
    // legend stay, so they can be shown again from here.
    let any = (0..p.variants.len()).find_map(|i| test.outcome(&cx.results.variants[i]));
    let Some((road_source, _)) = any else {
        empty_hint(ui, &format!("spectra of the {}", test.name(p)));
        return to;
    };
    let (skip, duration) = test.window(p);
    let unit = PSD_SIGNALS[sig].2;
    let psd_unit = if unit == "m" {
        "m²/Hz".to_string()
    } else {
        format!("({unit})²/Hz")
    };
    ui.add(
        egui::Label::new(
            RichText::new(format!(
                "{} ({}): one-sided Welch PSD (Hann, 50 % overlap, {} Hz resolution) over the \
                 {} s after the {} s transient; RMS over the reported band, up to {} Hz.",
                test.name(p),
                super::road_label(test, p),
                p.settings.noise.welch_resolution_hz,
                duration - skip,
                skip,
                p.settings.noise.f_max_hz,
            ))
            .weak(),
        )
        .wrap(),
    );
    let rms: Vec<(usize, String)> = series
        .iter()
        .map(|(i, o, _)| (*i, rms_text(sig, o.psd.band_rms(sig))))
        .collect();
    let h = plot_height(cx.size.y - 110.0, 1, 30.0);
    let y_label = format!("PSD of {} [{psd_unit}]", symbol(p, sig));
    ui.horizontal_top(|ui| {
        let w = (cx.size.x - SPECTRA_LEGEND_WIDTH - 24.0).max(240.0);
        let name = format!("spectra-{sig}");
        let section = ui.scope(|ui| {
            let hover_unit = psd_unit.clone();
            Plot::new(&name)
                .id(plot_id(&name))
                .width(w)
                .height(h)
                .x_axis_label("frequency [Hz]")
                .y_axis_label(y_label)
                .x_grid_spacer(log_grid)
                .x_axis_formatter(log_tick)
                .y_grid_spacer(log_value_grid)
                .y_axis_formatter(log_value_tick)
                .allow_double_click_reset(true)
                .label_formatter(move |pos: &HoverPosition| {
                    let (name, q) = super::hovered(pos);
                    // The road's curve is a height PSD whatever signal is shown.
                    let unit = if name.starts_with("road zr") {
                        "m²/Hz"
                    } else {
                        hover_unit.as_str()
                    };
                    Some(format!(
                        "{name}f = {} Hz\n{:.3e} {unit}",
                        format_hz(10f64.powf(q.x)),
                        10f64.powf(q.y)
                    ))
                })
                .show(ui, |pui| {
                    if opts.spectra_road {
                        let o = road_source;
                        pui.line(
                            Line::new(
                                "road zr [m²/Hz]",
                                PlotPoints::from(log_points(&o.psd.f_hz, &o.psd.road)),
                            )
                            .color(Color32::GRAY)
                            .width(1.2)
                            .style(LineStyle::dashed_dense()),
                        );
                    }
                    for (i, o, stale) in &series {
                        let v = &p.variants[*i];
                        let (label, color) = styled(&v.name, v.color, *stale);
                        pui.line(
                            Line::new(
                                label,
                                PlotPoints::from(log_points(&o.psd.f_hz, &o.psd.psd[sig])),
                            )
                            .color(color)
                            .width(1.6),
                        );
                    }
                });
        });
        to.grow(section.response.rect);
        if opts.spectra_road {
            to.items.push("road zr".into());
        }
        to.items.extend(
            rms.iter()
                .map(|(i, r)| format!("{} — {r}", p.variants[*i].name)),
        );
        legend_with(ui, p, opts, &mut to, SPECTRA_LEGEND_WIDTH, &|i| {
            rms.iter().find(|(j, _)| *j == i).map(|(_, r)| r.clone())
        });
    });
    to
}
