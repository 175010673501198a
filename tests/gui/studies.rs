//! Parameter studies: the Studies tab's curves, map and families, and the editor (a range
//! typed key by key commits once and reuses the points already computed).

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use suspension_engine::pipeline::Analysis;
use suspension_print::figure::views::View;
use suspension_window::commands::Command;
use suspension_window::{Startup, WorkbenchApp};

use crate::harness::{
    click_in_view, harness_with, open_tab, run_all_and_wait, select, started_since, study_project,
    type_into,
};

#[test]
fn the_studies_tab_draws_curves_a_map_and_families_and_the_editor_edits_them() {
    use suspension_window::commands::Selection;
    let mut h = harness_with(Startup {
        project: Some(study_project()),
        fresh_prefs: true,
        auto_run: Some(false),
        ..Default::default()
    });
    run_all_and_wait(&mut h);
    let studies = h.state().results().studies.clone();
    assert_eq!(studies.len(), 2);
    assert!(studies.iter().all(|s| s.complete()), "every point computed");
    open_tab(&mut h, View::Studies);
    let out = h.state().tab_output().clone();
    assert!(
        out.items.iter().any(|i| i.starts_with("J̃c")),
        "{:?}",
        out.items
    );
    assert!(
        out.items.iter().any(|i| i == "best point"),
        "{:?}",
        out.items
    );
    assert!(h.query_by_label_contains("best for 0.5·J̃c").is_some());
    // The second study is a map.
    h.state_mut().view_options_mut().study = 1;
    h.step();
    h.step();
    let out = h.state().tab_output().clone();
    assert!(
        out.items.iter().any(|i| i.starts_with("map: ")),
        "{:?}",
        out.items
    );
    assert!(h.query_by_label("Map of:").is_some());
    // The tab's CSV is study.csv: a row per point of both studies.
    let csv =
        suspension_window::views::tab_csv(View::Studies, h.state().project(), h.state().results())
            .expect("csv");
    assert_eq!(csv.lines().count(), 1 + 3 + 6);
    // The one-parameter study is a family on the trade-off plane.
    open_tab(&mut h, View::Tradeoff);
    let out = h.state().tab_output().clone();
    assert!(
        out.items.iter().any(|i| i == "study: alpha"),
        "{:?}",
        out.items
    );
    assert!(!out.items.iter().any(|i| i == "study: alpha x c_max"));
    // The editor: a family for every law that has no study, undone in one step.
    select(&mut h, Selection::Studies);
    assert!(h.query_by_label("Parameter studies").is_some());
    click_in_view(&mut h, "Add a family for every law");
    let n = h.state().project().studies.len();
    let semi_active = h
        .state()
        .project()
        .variants
        .iter()
        .filter(|v| v.damper.bounds().is_some())
        .count();
    // skyhook-la already has studies; every other semi-active variant gets one.
    assert_eq!(n, 2 + semi_active - 1);
    assert!(suspension_engine::validation::validate(h.state().project()).is_empty());
    h.state_mut().push(Command::Undo);
    h.step();
    assert_eq!(h.state().project().studies.len(), 2);
    // Removing a study is one edit, and undo brings it back.
    let before = h.state().project().studies.clone();
    click_in_view(&mut h, "Remove study");
    assert_eq!(h.state().project().studies.len(), 1);
    h.state_mut().push(Command::Undo);
    h.step();
    assert_eq!(h.state().project().studies, before);
}

#[test]
fn typing_a_study_range_key_by_key_commits_once_and_reuses_the_points_already_computed() {
    use suspension_engine::project::StudyValues;
    use suspension_window::commands::Selection;
    let mut p = study_project();
    p.studies.truncate(1);
    p.studies[0].axes[0].values = StudyValues::Linear {
        from: 0.0,
        to: 1.0,
        points: 3,
    };
    let mut h = harness_with(Startup {
        project: Some(p),
        fresh_prefs: true,
        auto_run: Some(false),
        ..Default::default()
    });
    run_all_and_wait(&mut h);
    select(&mut h, Selection::Studies);
    let started = h.state().jobs_started().len();
    type_into(&mut h, "Points", "5");
    // Nothing committed while typing.
    let points = |h: &Harness<'_, WorkbenchApp>| match h.state().project().studies[0].axes[0].values
    {
        StudyValues::Linear { points, .. } => points,
        _ => 0,
    };
    assert_eq!(points(&h), 3);
    h.key_press(egui::Key::Enter);
    h.step();
    h.step();
    assert_eq!(points(&h), 5);
    run_all_and_wait(&mut h);
    // 0, 0.5 and 1 were computed: only 0.25 and 0.75 run (12 frequencies each).
    let new: Vec<(String, Analysis)> = started_since(&h, started);
    assert_eq!(new.len(), 2 * 12, "{new:?}");
    assert!(
        new.iter()
            .all(|(v, _)| v.contains("0.25") || v.contains("0.75")),
        "{new:?}"
    );
    assert_eq!(h.state().results().studies[0].done, 5);
}
