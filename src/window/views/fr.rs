//! Comfort and road-holding frequency responses (Algorithm 1 solid, Algorithm 2 dashed, the
//! passive variants' analytic response dotted), with an optional phase plot under each gain
//! plot (Bode style, the frequency axes linked).

use egui::{RichText, Ui};

use super::paint::figure_tab;
use super::shared::{TabOutput, ViewCtx};
use suspension_print::figure::FigureView;
use suspension_print::figure::views::View;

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

pub fn comfort_tab(ui: &mut Ui, cx: &ViewCtx, opts: &mut FigureView) -> TabOutput {
    fr_options(ui, opts, None);
    figure_tab(ui, cx, opts, View::ComfortFr, false, "frequency response")
}

pub fn roadholding_tab(ui: &mut Ui, cx: &ViewCtx, opts: &mut FigureView) -> TabOutput {
    let mut zdef = opts.show_zdef;
    fr_options(ui, opts, Some(&mut zdef));
    opts.show_zdef = zdef;
    figure_tab(
        ui,
        cx,
        opts,
        View::RoadHoldingFr,
        false,
        "frequency response",
    )
}
