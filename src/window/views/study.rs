//! The parameter studies: the indexes against the swept parameter (one axis) or a map of
//! one index over two parameters, with the best point for the study's weighting marked.
//! Everything drawn comes from the engine's `StudyResults`.

use egui::{RichText, Ui};

use super::paint::figure_tab;
use super::shared::{TabOutput, ViewCtx, empty_hint, integrand_note};
use suspension_engine::pipeline::StudyResults;
use suspension_engine::project::fields::num;
use suspension_print::figure::FigureView;
use suspension_print::figure::views::View;

/// The indexes a study can show, as (label, CSV name).
pub const STUDY_INDEXES: [(&str, &str); 5] = [
    ("J̃c (comfort, Algorithm 1)", "jt_comfort"),
    ("J̃rh (road holding, Algorithm 1)", "jt_roadholding"),
    ("score w·J̃c + (1 − w)·J̃rh", "score"),
    ("Jc (comfort, random road)", "j_comfort"),
    ("Jrh (road holding, random road)", "j_roadholding"),
];

/// The value of a point as the window shows it ("α = 0.3, c_max = 2000 N·s/m").
pub fn point_text(st: &StudyResults, i: usize) -> String {
    let Some(p) = st.points.get(i) else {
        return String::new();
    };
    st.parameters
        .iter()
        .zip(&p.values)
        .map(|(q, v)| {
            let s = q.field.spec();
            format!("{} = {} {}", s.label, num(v * s.scale), s.shown_unit)
                .trim_end()
                .to_string()
        })
        .collect::<Vec<_>>()
        .join(", ")
}

pub fn studies_tab(ui: &mut Ui, cx: &ViewCtx, opts: &mut FigureView) -> TabOutput {
    let mut to = TabOutput::default();
    let p = cx.project;
    let studies = &cx.results.studies;
    if studies.is_empty() {
        ui.add_space(20.0);
        ui.vertical_centered(|ui| {
            ui.label(
                RichText::new(
                    "No parameter study in this project. Add one under \"Parameter studies\" in \
                     the project tree (or \"Add a family for every law\"), then Run all (F5).",
                )
                .weak()
                .size(15.0),
            );
        });
        return to;
    }
    let k = opts.study.min(studies.len() - 1);
    let st = &studies[k];
    ui.horizontal_wrapped(|ui| {
        ui.label("Study:");
        let mut choice = k;
        egui::ComboBox::from_id_salt("study-choice")
            .selected_text(&st.name)
            .show_ui(ui, |ui| {
                for (i, s) in studies.iter().enumerate() {
                    ui.selectable_value(&mut choice, i, &s.name);
                }
            });
        opts.study = choice;
        if st.axes.len() == 2 {
            ui.label("Map of:");
            egui::ComboBox::from_id_salt("study-map-index")
                .selected_text(STUDY_INDEXES[opts.study_index.min(4)].0)
                .show_ui(ui, |ui| {
                    for (i, (label, _)) in STUDY_INDEXES.iter().enumerate() {
                        if i >= 3 && !st.time_indexes {
                            continue;
                        }
                        ui.selectable_value(&mut opts.study_index, i, *label);
                    }
                });
        }
    });
    let best = st.best.map_or("none yet".to_string(), |b| {
        format!(
            "{} (score {})",
            point_text(st, b),
            st.score(b).map_or("-".into(), |x| format!("{x:.3}"))
        )
    });
    let progress = if st.complete() {
        String::new()
    } else {
        format!(
            " Computed so far: {} of {} points.",
            st.done,
            st.points.len()
        )
    };
    ui.add(
        egui::Label::new(
            RichText::new(format!(
                "Variant \"{}\", {} point(s), against the reference \"{}\" (below 1 = better); \
                 best for {}·J̃c + {}·J̃rh: {best}; {}.{progress}",
                st.variant,
                st.points.len(),
                p.settings.reference,
                num(st.comfort_weight),
                num(1.0 - st.comfort_weight),
                integrand_note(p),
            ))
            .weak(),
        )
        .wrap(),
    );
    if let Some(problem) = &st.problem {
        ui.label(RichText::new(problem).color(super::super::widgets::error_color(ui)));
        return to;
    }
    let errors: Vec<&String> = st.points.iter().flat_map(|x| &x.errors).collect();
    if let Some(e) = errors.first() {
        ui.label(
            RichText::new(format!("{} point(s) failed: {e}", errors.len()))
                .color(super::super::widgets::error_color(ui)),
        );
    }
    if st.done == 0 && st.points.iter().all(|x| x.indexes.j_comfort.is_none()) {
        empty_hint(ui, "study results");
        return to;
    }
    let stale = std::mem::take(&mut to.stale);
    let mut to = figure_tab(ui, cx, opts, View::Studies, false, "study results");
    to.stale.extend(stale);
    to
}
