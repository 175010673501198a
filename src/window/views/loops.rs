//! Damper loops: the force of the selected variant's damper driven by `x = X·sin(2πft)`,
//! against velocity and against displacement, side by side — for an MR damper at 0, a
//! third, two thirds and all of `v_max`, for an ideal semi-active damper at `c_min` and
//! `c_max`, for a passive one at its `c`. The loops are the pipeline's (the damper loop
//! test of `settings.loops`, run, keyed and cached like every analysis); this view only
//! draws them and edits the test's frequency and amplitude.

use egui::{Color32, RichText, Ui};
use egui_plot::{AxisHints, HoverPosition, Line, Plot, PlotPoints};

use super::axes::{nice_grid, nice_tick};
use super::{TabOutput, ViewCtx, plot_height, plot_id};
use crate::commands::{Command, Edit};
use suspension_engine::mr::{self, LOOP_DURATION_S};
use suspension_engine::project::fields::{Field, FieldPath, num};
use suspension_engine::project::{Damper, LoopTest, Project};
use suspension_print::figure::FigureView;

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

/// Colours of the curves, from the softest to the stiffest.
const COLOURS: [Color32; 4] = [
    Color32::from_rgb(31, 119, 180),
    Color32::from_rgb(44, 160, 44),
    Color32::from_rgb(255, 127, 14),
    Color32::from_rgb(214, 39, 40),
];

fn colour(k: usize, n: usize) -> Color32 {
    match n {
        1 => Color32::from_rgb(127, 127, 127),
        2 => COLOURS[if k == 0 { 0 } else { 3 }],
        _ => COLOURS[k.min(3)],
    }
}

/// "0.75 V — peak 911 N, ∮F dx 47.8 J".
fn legend_text(label: &str, lp: &mr::Loop) -> String {
    format!(
        "{label} — peak {} N, ∮F dx {} J",
        num(lp.peak_force),
        num(lp.energy_j)
    )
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
                .color(super::color32(v.color)),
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
    if res.loops_stale {
        to.stale.push(v.name.clone());
        super::stale_banner(ui, &to.stale);
    }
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
    let n = loops.curves.len();
    let h = plot_height(cx.size.y - 110.0 - 20.0 * n as f32, 1, 30.0);
    let w = ((cx.size.x - 24.0) / 2.0).max(200.0);
    let r = ui.horizontal_top(|ui| {
        for (name, x_label, scale, against) in [
            ("loops-velocity", "velocity ẋ [m/s]", 1.0, 0),
            ("loops-displacement", "displacement x [mm]", 1e3, 1),
        ] {
            let unit = if against == 0 { "m/s" } else { "mm" };
            let section = ui.scope(|ui| {
                Plot::new(name)
                    .id(plot_id(name))
                    .width(w)
                    .height(h)
                    // Narrow plots: labels closer than egui_plot's 60 points by default.
                    .custom_x_axes(vec![
                        AxisHints::new_x()
                            .label(x_label)
                            .formatter(nice_tick)
                            .label_spacing(30.0..=45.0),
                    ])
                    .y_axis_label("force F [N]")
                    .x_grid_spacer(nice_grid)
                    .y_grid_spacer(nice_grid)
                    .y_axis_formatter(nice_tick)
                    .allow_double_click_reset(true)
                    .label_formatter(move |pos: &HoverPosition| {
                        let (name, q) = super::hovered(pos);
                        Some(format!("{name}{:.4} {unit}\n{:.1} N", q.x, q.y))
                    })
                    .show(ui, |pui| {
                        for (k, c) in loops.curves.iter().enumerate() {
                            let xs = if against == 0 { &c.lp.x_dot } else { &c.lp.x };
                            let mut pts: Vec<[f64; 2]> = xs
                                .iter()
                                .zip(&c.lp.force)
                                .map(|(a, f)| [a * scale, *f])
                                .collect();
                            // Close the loop.
                            if let Some(first) = pts.first().copied() {
                                pts.push(first);
                            }
                            pui.line(
                                Line::new(c.label.clone(), PlotPoints::from(pts))
                                    .color(colour(k, n))
                                    .width(1.6),
                            );
                        }
                    });
            });
            to.grow(section.response.rect);
        }
    });
    to.grow(r.response.rect);
    let legend = ui.vertical(|ui| {
        for (k, c) in loops.curves.iter().enumerate() {
            ui.horizontal(|ui| {
                let (rect, _) =
                    ui.allocate_exact_size(egui::vec2(16.0, 10.0), egui::Sense::hover());
                ui.painter().line_segment(
                    [rect.left_center(), rect.right_center()],
                    egui::Stroke::new(2.5, colour(k, n)),
                );
                ui.label(legend_text(&c.label, &c.lp));
            });
            to.items.push(legend_text(&c.label, &c.lp));
        }
    });
    to.grow(legend.response.rect);
    to
}
