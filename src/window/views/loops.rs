//! Damper loops: the force of the selected variant's damper driven by `x = X·sin(2πft)`,
//! against velocity and against displacement, side by side — for an MR damper at 0, a
//! third, two thirds and all of `v_max`, for an ideal semi-active damper at `c_min` and
//! `c_max`, for a passive one at its `c`. The loops are the pipeline's (the damper loop
//! test of `settings.loops`, run, keyed and cached like every analysis); this view only
//! draws them and edits the test's frequency and amplitude.

use super::paint::figure_tab;
use super::shared::{TabOutput, ViewCtx};
use crate::commands::{Command, Edit};
use egui::{RichText, Ui};
use suspension_engine::mr::{self, LOOP_DURATION_S};
use suspension_engine::project::fields::{Field, FieldPath, num};
use suspension_engine::project::{Damper, LoopTest, Project};
use suspension_print::figure::FigureView;
use suspension_print::figure::views::View;

/// The variant the tab shows when none is selected: the first MR variant, else the first
/// semi-active one, else the first.
pub fn default_variant(p: &Project) -> Option<usize> {
    let first = |f: &dyn Fn(&Damper) -> bool| p.variants.iter().position(|v| f(&v.damper));
    first(&|d| d.mr().is_some())
        .or_else(|| first(&|d| d.bounds().is_some()))
        .or((!p.variants.is_empty()).then_some(0))
}

/// The variant whose loops the tab (and its CSV) shows: the one named in the options (the
/// tab's last), else the default.
pub fn shown_variant(p: &Project, opts: &FigureView) -> Option<usize> {
    opts.loops_variant
        .as_ref()
        .and_then(|n| p.variants.iter().position(|v| &v.name == n))
        .or_else(|| default_variant(p))
}

pub fn loops_tab(ui: &mut Ui, cx: &ViewCtx, opts: &mut FigureView) -> TabOutput {
    let p = cx.project;
    let mut to = TabOutput::default();
    // The variant selected in the project panel, else the tab's last one.
    if let Some(v) = cx.selected_variant.and_then(|i| p.variants.get(i)) {
        opts.loops_variant = Some(v.name.clone());
    }
    let Some(i) = shown_variant(p, opts) else {
        ui.label(RichText::new("No variant: add one in the project panel.").weak());
        return to;
    };
    let v = &p.variants[i];
    ui.horizontal_wrapped(|ui| {
        ui.label(
            RichText::new(&v.name)
                .strong()
                .color(super::shared::color32(v.color)),
        )
        .on_hover_text("Select a variant in the project panel to see its damper");
        ui.separator();
        let loops = cx.project.settings.loops;
        for (field, value) in [
            (Field::LoopFHz, loops.f_hz),
            (Field::LoopAmplitude, loops.amplitude_m),
        ] {
            let at = FieldPath::settings(field);
            let mut x = value;
            if crate::widgets::inline_field(ui, cx.issues, at, &mut x) {
                crate::widgets::commit(
                    ui,
                    Edit::SetField {
                        path: at,
                        value: x,
                        typed: true,
                    },
                    &mut to.commands,
                );
            }
        }
        if ui
            .add_enabled(
                loops != LoopTest::default(),
                egui::Button::new("2.5 Hz, 1.5 cm"),
            )
            .on_hover_text("The loop test of the MR papers (Help › Methods §12)")
            .clicked()
        {
            let mut s = cx.project.settings.clone();
            s.loops = LoopTest::default();
            to.commands
                .push(Command::Edit(Edit::SetSettings(Box::new(s))));
        }
    });
    let Some(res) = cx.results.variants.get(i) else {
        return to;
    };
    let Some(loops) = res.loops.as_deref() else {
        ui.label(RichText::new("The damper loops are computed with the next run.").weak());
        return to;
    };

    let how = match v.damper.mr() {
        Some(_) => format!(
            "{}: x = X·sin(2πft) from rest, the filtered voltage starting at the command \
             (u(0) = v); the last of {} cycles ({} s). The force leaves out the accumulator \
             preload (F + k1·x0 of the paper).",
            loops.kind,
            mr::loop_cycles(loops.f_hz),
            num(LOOP_DURATION_S.max(mr::loop_cycles(loops.f_hz) as f64 / loops.f_hz)),
        ),
        None => format!(
            "{}: F = c·ẋ, a line against velocity and an ellipse against displacement.",
            loops.kind
        ),
    };
    ui.add(egui::Label::new(RichText::new(how).weak()).wrap());
    if loops.curves.iter().any(|c| !c.lp.peak_force.is_finite()) {
        ui.label(
            RichText::new(
                "The loops could not be integrated: the damper's parameters give a non-finite \
                 force (the validation says which).",
            )
            .color(crate::widgets::error_color(ui)),
        );
        return to;
    }
    let commands = std::mem::take(&mut to.commands);
    let mut to = figure_tab(ui, cx, opts, View::Loops, true, "damper loops");
    to.commands = commands;
    to
}
