//! The linear quarter car's modes per variant (body and wheel hop: natural frequency and
//! damping ratio), at the passive coefficient or at c_min and c_max, from the engine.

use egui::{RichText, Ui};

use super::paint::figure_tab;
use super::shared::{TabOutput, ViewCtx};
use suspension_print::figure::FigureView;
use suspension_print::figure::views::View;

pub fn modes_tab(ui: &mut Ui, cx: &ViewCtx) -> TabOutput {
    ui.add(
        egui::Label::new(
            RichText::new(
                "Modes of the linear quarter car at a constant damping (end-stops and tire \
                 lift-off left out), from the eigenvalues of its state matrix: a passive variant \
                 at its c, a semi-active one at c_min and at c_max (the bounds its law switches \
                 between; for an MR damper the equivalent linear damping its commands map onto, \
                 its own force being nonlinear). f_n is the undamped natural frequency |λ|/2π; ζ ≥ 1 is an \
                 overdamped (real) pair.",
            )
            .weak(),
        )
        .wrap(),
    );
    figure_tab(
        ui,
        cx,
        &mut FigureView::default(),
        View::Modes,
        false,
        "modes",
    )
}
