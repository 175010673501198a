//! The chapter's specification checks, with units and margins, from the engine.

use egui::{RichText, Ui};

use super::paint::figure_tab;
use super::shared::{TabOutput, ViewCtx};
use suspension_print::figure::FigureView;
use suspension_print::figure::views::View;

pub fn checks_tab(ui: &mut Ui, cx: &ViewCtx) -> TabOutput {
    ui.add(
        egui::Label::new(
            RichText::new(
                "Specification checks of the chapter's section 4.1 (comfort peak from Algorithm 1, \
                 tire contact and stroke from the time tests). Margin: how far a check passes \
                 (positive) or fails (negative) — of the limit for the comfort gain, of the static \
                 tire load for the load (1 − kt·max|zdeft| / static load), of the free stroke.",
            )
            .weak(),
        )
        .wrap(),
    );
    let any = cx.results.variants.iter().any(|r| !r.checks.is_empty());
    let mut to = figure_tab(
        ui,
        cx,
        &mut FigureView::default(),
        View::Checks,
        false,
        "checks",
    );
    if !any {
        to.items.clear();
    }
    to
}
