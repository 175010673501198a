//! The optimal (clairvoyant) bound: its frontier on the trade-off tab's time plane and its
//! rows on the index tab, and its settings editor (a run of it can be cancelled).

use std::time::{Duration, Instant};

use egui_kittest::kittest::Queryable;
use suspension_engine::project;
use suspension_print::figure::views::View;

use crate::harness::{
    bound_project, click_in_view, coarse_project, harness_on, open_tab, run_all_and_wait, select,
    step_until, write_project,
};

#[test]
fn the_trade_off_tab_shows_the_optimal_bound_and_its_frontier_on_the_time_plane() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = write_project(dir.path(), "bound.ron", &bound_project());
    let mut h = harness_on(&path);
    run_all_and_wait(&mut h);
    let plane = h
        .state()
        .results()
        .bound
        .clone()
        .expect("the bound's plane");
    assert!(plane.complete, "the bound is not complete");
    assert_eq!(plane.bound.len(), 5);
    open_tab(&mut h, View::Tradeoff);
    // The chapter's plane first; the time plane on a click.
    assert!(
        h.state()
            .tab_output()
            .items
            .iter()
            .all(|i| !i.contains("optimal bound"))
    );
    h.get_by_label("time Jc, Jrh with the optimal bound")
        .click();
    h.step();
    h.step();
    let items = h.state().tab_output().items.clone();
    for want in [
        "passive sweep",
        "optimal bound frontier (non-causal)",
        "optimal bound (comfort)",
        "optimal bound (balanced)",
        "optimal bound (road holding)",
    ] {
        assert!(items.iter().any(|i| i == want), "no {want} in {items:?}");
    }
    for v in &h.state().project().variants {
        assert!(items.contains(&v.name), "no {} on the time plane", v.name);
    }
    assert!(h.query_by_label_contains("It is non-causal").is_some());
    // The index tab lists the named bounds on the bound's road.
    open_tab(&mut h, View::Indexes);
    for name in [
        "optimal bound (comfort)",
        "optimal bound (balanced)",
        "optimal bound (road holding)",
    ] {
        assert!(h.query_by_label(name).is_some(), "no {name} row");
    }
    assert!(h.query_by_label_contains("non-causal").is_some());
    // The CSV of the time plane holds every bound.
    h.state_mut().view_options_mut().time_plane = true;
    let opts = h.state_mut().view_options_mut().clone();
    let csv = suspension_window::views::tab_csv_for(
        View::Tradeoff,
        h.state().project(),
        h.state().results(),
        &opts,
    )
    .expect("csv");
    assert_eq!(csv.lines().filter(|l| l.starts_with("bound,")).count(), 5);

    // The bound's own tab: the balanced bound's damping between c_min and c_max by
    // default, the others on a click, and the weights' table as CSV.
    open_tab(&mut h, View::Bound);
    let items = h.state().tab_output().items.clone();
    assert!(h.state().tab_output().rect.is_some(), "no plot rect");
    for want in ["optimal bound (balanced)", "road zr"] {
        assert!(items.iter().any(|i| i == want), "no {want} in {items:?}");
    }
    // The damping panel of the figure the tab paints has the c_min and c_max lines.
    let opts = h.state_mut().view_options_mut().clone();
    let (p, r) = (h.state().project().clone(), h.state().results().clone());
    let kind = View::Bound
        .figure(&p, &r, &opts)
        .expect("the bound's figure");
    let fig = suspension_print::figure::build(kind, &p, &r, &opts);
    let lines: Vec<&str> = fig.panels[0]
        .lines
        .iter()
        .map(|l| l.name.as_str())
        .collect();
    assert_eq!(lines, ["c_min", "c_max"]);
    assert!(!items.iter().any(|i| i == "optimal bound (comfort)"));
    assert!(
        h.query_by_label_contains("5 of 5 weights computed")
            .is_some()
    );
    h.get_by_label("(comfort)").click();
    h.step();
    h.step();
    let items = h.state().tab_output().items.clone();
    assert!(
        items.iter().any(|i| i == "optimal bound (comfort)"),
        "{items:?}"
    );
    let csv =
        suspension_window::views::tab_csv(View::Bound, h.state().project(), h.state().results())
            .expect("csv");
    let rows = csv.lines().filter(|l| !l.starts_with('#')).count();
    assert_eq!(rows, 1 + 5, "{csv}");
}

#[test]
fn the_bound_settings_editor_turns_the_bound_on_and_a_run_can_cancel_it() {
    use suspension_window::commands::Selection;
    let dir = tempfile::tempdir().expect("temp dir");
    let path = write_project(dir.path(), "book.ron", &coarse_project());
    let mut h = harness_on(&path);
    select(&mut h, Selection::Settings);
    assert!(h.state().project().settings.optimal_bound.is_none());
    click_in_view(&mut h, "compute the optimal bound and its frontier");
    let b = h
        .state()
        .project()
        .settings
        .optimal_bound
        .clone()
        .expect("turned on");
    assert_eq!(b, project::OptimalBound::default());
    for label in [
        "Bounds of",
        "Frontier weights",
        "Iterations",
        "Tolerance",
        "Coarsening",
        "Fine iterations",
    ] {
        assert!(
            h.query_all_by_label(label).next().is_some(),
            "no {label} row"
        );
    }
    // The accurate setting: fine iterations after the coarse solve, and back.
    click_in_view(&mut h, "refine on the simulator's grid");
    let fine = |h: &egui_kittest::Harness<suspension_window::WorkbenchApp>| {
        h.state()
            .project()
            .settings
            .optimal_bound
            .as_ref()
            .map(|b| b.fine_iterations)
    };
    assert_eq!(
        fine(&h),
        Some(suspension_engine::analysis::bound::ACCURATE_FINE_ITERATIONS)
    );
    click_in_view(&mut h, "refine on the simulator's grid");
    assert_eq!(fine(&h), Some(0));
    click_in_view(&mut h, "refine on the simulator's grid");
    // Run all, and cancel while the bound's optimisations run: the run stops at once.
    h.get_by_label("Run all").click();
    h.step();
    step_until(&mut h, Duration::from_secs(120), |a| {
        a.results()
            .bound
            .as_ref()
            .is_some_and(|b| !b.passive.is_empty())
    });
    assert!(h.state().is_running());
    let t = Instant::now();
    h.get_by_label("Cancel").click();
    h.step();
    step_until(&mut h, Duration::from_secs(5), |a| !a.is_running());
    assert!(t.elapsed() < Duration::from_secs(5));
    assert!(
        h.state().status().contains("cancelled"),
        "{}",
        h.state().status()
    );
    let plane = h.state().results().bound.clone().expect("plane");
    assert!(!plane.complete);
}
