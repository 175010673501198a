//! The settings of the clairvoyant optimal bound, in the analysis settings editor.

use egui::{RichText, Ui};

use super::widgets::{group_rows, issue_rows};
use suspension_engine::analysis::bound::ACCURATE_FINE_ITERATIONS;
use suspension_engine::project::fields::{Group, Owner};
use suspension_engine::project::{BoundTest, OptimalBound, Project, Settings, ValidationIssue};

/// The bound's rows; true when `s` changed.
pub fn bound_settings(
    ui: &mut Ui,
    p: &Project,
    issues: &[ValidationIssue],
    s: &mut Settings,
) -> bool {
    let mut ch = false;
    let mut on = s.optimal_bound.is_some();
    if ui
        .checkbox(&mut on, "compute the optimal bound and its frontier")
        .on_hover_text(
            "The best damping sequence c(t) in [c_min, c_max] for w·Jc + (1 − w)·Jrh with the \
             whole road known in advance, for a sweep of the weight w. Non-causal: a limit for \
             every semi-active law with the same bounds, not a controller. Drawn on the \
             trade-off tab's time-index plane; a few seconds on two cores for 11 weights on \
             a 60 s road.",
        )
        .changed()
    {
        s.optimal_bound = on.then(OptimalBound::default);
        ch = true;
    }
    let tests: Vec<String> = s.iso_tests.iter().map(|t| t.name.clone()).collect();
    let Some(b) = s.optimal_bound.as_mut() else {
        return ch;
    };
    egui::Grid::new("settings-bound")
        .num_columns(2)
        .striped(true)
        .show(ui, |ui| {
            let l = ui
                .label("Road")
                .on_hover_text("The time test whose road the bound is computed on");
            let text = |t: &BoundTest| match t {
                BoundTest::RandomRoad => "random road".to_string(),
                BoundTest::Bump => "bump".to_string(),
                BoundTest::Iso(name) => format!("ISO 8608 '{name}'"),
            };
            egui::ComboBox::from_id_salt("settings-bound-test")
                .selected_text(text(&b.test))
                .show_ui(ui, |ui| {
                    let choices = [BoundTest::RandomRoad, BoundTest::Bump]
                        .into_iter()
                        .chain(tests.iter().cloned().map(BoundTest::Iso));
                    for t in choices {
                        let label = text(&t);
                        ch |= ui.selectable_value(&mut b.test, t, label).changed();
                    }
                })
                .response
                .labelled_by(l.id);
            ui.end_row();
            issue_rows(ui, issues, "settings.optimal_bound.test");
            let l = ui.label("Bounds of").on_hover_text(
                "The ideal semi-active variant (not an MR damper) whose vehicle and [c_min, c_max] the bound has",
            );
            let first = p
                .variants
                .iter()
                .find(|v| v.damper.ideal_bounds().is_some())
                .map_or("(none)".to_string(), |v| {
                    format!("first semi-active ({})", v.name)
                });
            egui::ComboBox::from_id_salt("settings-bound-variant")
                .selected_text(if b.variant.is_empty() {
                    first.clone()
                } else {
                    b.variant.clone()
                })
                .show_ui(ui, |ui| {
                    ch |= ui
                        .selectable_value(&mut b.variant, String::new(), first)
                        .changed();
                    for v in p.variants.iter().filter(|v| v.damper.ideal_bounds().is_some()) {
                        ch |= ui
                            .selectable_value(&mut b.variant, v.name.clone(), &v.name)
                            .changed();
                    }
                })
                .response
                .labelled_by(l.id);
            ui.end_row();
            issue_rows(ui, issues, "settings.optimal_bound.variant");
            ui.label("Accurate").on_hover_text(
                "After the coarse optimisation, go on for up to 30 iterations on the \
                 simulator's own grid (the reported costs within about 0.1 % of a fully \
                 converged solve instead of 0.5 %; several times longer)",
            );
            let mut accurate = b.fine_iterations > 0;
            if ui
                .checkbox(&mut accurate, "refine on the simulator's grid")
                .changed()
            {
                b.fine_iterations = if accurate { ACCURATE_FINE_ITERATIONS } else { 0 };
                ch = true;
            }
            ui.end_row();
            ch |= group_rows(ui, p, issues, Owner::Settings, Group::Bound);
        });
    ui.label(
        RichText::new("Non-causal: it knows the whole road in advance. A limit, not a controller.")
            .weak(),
    );
    ch
}
