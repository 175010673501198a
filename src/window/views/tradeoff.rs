//! The trade-off planes: the chapter's plane of the frequency indexes (the passive sweep,
//! every variant, the studies' families) or the time-index plane of the optimal bound. The
//! figure is the print figure's, painted; this view adds the plane choice, the families
//! switch and the description.

use egui::{RichText, Ui};

use super::paint::figure_tab;
use super::shared::{TabOutput, ViewCtx, empty_hint, integrand_note};
use suspension_print::figure::FigureView;
use suspension_print::figure::views::View;

/// The chapter's plane of the frequency indexes, or (when the project has an optimal bound
/// and the user picks it) the plane of the time indexes with the bound and its frontier.
pub fn tradeoff_tab(ui: &mut Ui, cx: &ViewCtx, opts: &mut FigureView) -> TabOutput {
    let Some(plane) = &cx.results.bound else {
        return frequency_plane(ui, cx, opts);
    };
    ui.horizontal(|ui| {
        ui.label("Plane:");
        ui.selectable_value(&mut opts.time_plane, false, "frequency J̃c, J̃rh (chapter)")
            .on_hover_text("Algorithm 1 energies in the bands, against the reference");
        ui.selectable_value(
            &mut opts.time_plane,
            true,
            "time Jc, Jrh with the optimal bound",
        )
        .on_hover_text(format!(
            "Every point simulated on the {} and summed over the bound's window, against \
                 the reference on the same road and window",
            plane.test
        ));
    });
    if opts.time_plane {
        time_plane(ui, cx, opts, plane)
    } else {
        frequency_plane(ui, cx, opts)
    }
}

fn frequency_plane(ui: &mut Ui, cx: &ViewCtx, opts: &mut FigureView) -> TabOutput {
    let mut to = TabOutput::default();
    let p = cx.project;
    let Some(curve) = &cx.results.tradeoff else {
        empty_hint(ui, "trade-off curve (it needs the reference's Algorithm 1)");
        return to;
    };
    if curve.stale {
        to.stale.push("passive sweep".into());
    }
    ui.add(
        egui::Label::new(
            RichText::new(format!(
                "Passive damping swept from {:.0} to {:.0} N·s/m on \"{}\"; {}.{}",
                p.settings.tradeoff.c_low,
                p.settings.tradeoff.c_high,
                curve.vehicle,
                integrand_note(p),
                if curve.stale {
                    " Stale: inputs changed."
                } else {
                    ""
                }
            ))
            .weak(),
        )
        .wrap(),
    );
    let one_axis = cx.results.studies.iter().any(|s| s.axes.len() == 1);
    if one_axis {
        ui.checkbox(&mut opts.families, "study families")
            .on_hover_text(
                "Each one-parameter study as a line through its points in parameter order, in \
                 its variant's colour, the best point as a star: the law's own trade-off",
            );
    }
    let stale = std::mem::take(&mut to.stale);
    let mut to = figure_tab(ui, cx, opts, View::Tradeoff, false, "trade-off curve");
    to.stale.extend(stale);
    to
}

/// The plane of the time indexes on the optimal bound's road: the passive sweep, every
/// variant and the bound's frontier with the three named bounds.
fn time_plane(
    ui: &mut Ui,
    cx: &ViewCtx,
    opts: &mut FigureView,
    plane: &suspension_engine::pipeline::TimePlane,
) -> TabOutput {
    let mut to = TabOutput::default();
    let p = cx.project;
    if plane.stale {
        to.stale.push("optimal bound".into());
    }
    let progress = if plane.complete {
        String::new()
    } else {
        format!(
            " Computed so far: {} of {} weights{}.",
            plane.bound.len(),
            plane.weights,
            if plane.stale {
                " (stale: inputs changed)"
            } else {
                ""
            }
        )
    };
    ui.add(
        egui::Label::new(
            RichText::new(format!(
                "Jc, Jrh on the {}, window {:.1}–{:.1} s, against the reference '{}' on the same \
                 road and window; passive damping swept on \"{}\" (drawn where it shares the \
                 variants' scale; every point in the CSV). Optimal bound: the best \
                 c(t) in [{:.0}, {:.0}] N·s/m (of '{}') for w·Jc + (1 − w)·Jrh with the whole \
                 road known in advance. It is non-causal: a limit for every semi-active damper \
                 with these bounds, not a controller.{progress}",
                plane.test,
                plane.window_s.0,
                plane.window_s.1,
                p.settings.reference,
                plane.vehicle,
                plane.c_min,
                plane.c_max,
                plane.bound_variant,
            ))
            .weak(),
        )
        .wrap(),
    );
    for e in &plane.errors {
        ui.colored_label(ui.visuals().error_fg_color, e);
    }
    let stale = std::mem::take(&mut to.stale);
    let mut to = figure_tab(ui, cx, opts, View::Tradeoff, false, "time-index plane");
    to.stale.extend(stale);
    to
}
