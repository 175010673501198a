//! The optimal bound's own view: the damping c(t) of the named bounds between c_min and
//! c_max over the bound's window with the road and the deflection's velocity (zoomable,
//! the panels sharing the time axis), and the table of every weight's optimisation, so a
//! real limit can be told from an optimiser that stopped. The figure is the print
//! figure's, painted.

use egui::{RichText, Ui};

use super::paint::figure_tab;
use super::shared::{TabOutput, ViewCtx, empty_hint};
use suspension_engine::analysis::bound::NAMED;
use suspension_print::figure::FigureView;
use suspension_print::figure::views::View;

/// Rows of the weights' table the plots leave room for under them.
const TABLE_ROWS: f32 = 12.0;

pub fn bound_tab(ui: &mut Ui, cx: &ViewCtx, opts: &mut FigureView) -> TabOutput {
    let Some(plane) = &cx.results.bound else {
        if cx.project.settings.optimal_bound.is_some() {
            empty_hint(ui, "optimal bound");
        } else {
            ui.add_space(20.0);
            ui.vertical_centered(|ui| {
                ui.label(
                    RichText::new(
                        "This project asks for no optimal bound: turn it on under Analysis \
                         settings → Optimal bound (non-causal limit).",
                    )
                    .weak()
                    .size(16.0),
                );
            });
        }
        return TabOutput::default();
    };
    let not_converged = plane.bound.iter().filter(|b| !b.converged).count();
    ui.add(
        egui::Label::new(
            RichText::new(format!(
                "The optimal (non-causal) damping c(t) in [{:.0}, {:.0}] N·s/m on the {}, \
                 window {:.1}–{:.1} s: {} of {} weights computed{}. Drag or scroll to zoom \
                 the time axis; double-click to fit.",
                plane.c_min,
                plane.c_max,
                plane.test,
                plane.window_s.0,
                plane.window_s.1,
                plane.bound.len(),
                plane.weights,
                match not_converged {
                    0 => String::new(),
                    n => format!(
                        "; {n} stopped at the iteration limit (not converged: bold in the \
                         table)"
                    ),
                }
            ))
            .weak(),
        )
        .wrap(),
    );
    ui.horizontal(|ui| {
        ui.label("Draw:");
        for (k, (_, name)) in NAMED.iter().enumerate() {
            let short = name.trim_start_matches("optimal bound ");
            ui.checkbox(&mut opts.bound_named[k], short)
                .on_hover_text(format!("c(t) and żdef(t) of the {name}"));
        }
    });
    for e in &plane.errors {
        ui.colored_label(ui.visuals().error_fg_color, e);
    }
    // The plots leave room for the weights' table under them.
    let row = ui.text_style_height(&egui::TextStyle::Body) + 6.0;
    let room = (TABLE_ROWS.min(plane.weights as f32 + 2.0)) * row;
    let narrow = ViewCtx {
        size: egui::vec2(cx.size.x, (cx.size.y - room).max(260.0)),
        ..*cx
    };
    figure_tab(ui, &narrow, opts, View::Bound, false, "optimal bound")
}
