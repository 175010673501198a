//! Response spectra of the broad-band tests: the engine's one-sided Welch PSDs of z̈, W·z̈,
//! zdeft and zdef, log-log, one curve per variant, the band RMS in the legend; the road's
//! PSD optionally, dashed grey.

use egui::Ui;

use super::paint::figure_tab;
use super::shared::{TabOutput, ViewCtx, road_test_selector};
use suspension_engine::analysis::PSD_SIGNALS;
use suspension_engine::project::Project;
use suspension_print::figure::FigureView;
use suspension_print::figure::views::View;

/// Symbol of a `PSD_SIGNALS` entry, with the project's weighting for `W·z̈`.
fn symbol(p: &Project, k: usize) -> &'static str {
    match k {
        0 => "z̈",
        1 => p.settings.ride.weighting.weighted_zdd(),
        2 => "zdeft",
        _ => "zdef",
    }
}

pub fn spectra_tab(ui: &mut Ui, cx: &ViewCtx, opts: &mut FigureView) -> TabOutput {
    let p = cx.project;
    road_test_selector(ui, p, &mut opts.spectra_test);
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
    figure_tab(ui, cx, opts, View::Spectra, false, "spectra")
}
