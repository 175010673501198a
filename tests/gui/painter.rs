//! The window paints the figure the print path builds: for every view drawn by the figure
//! painter, each series on screen is the figure's series of the same view state — its
//! panel, name, colour, dash and staleness, and its points (all of them for a short series,
//! a thinned selection in order for a long one, exactly what the figure's own thinning
//! keeps at the plot's width) — and no series is missing or added.

use egui_kittest::Harness;
use suspension_print::figure::thin::thin_columns;
use suspension_print::figure::views::View;
use suspension_print::figure::{Dash, build};
use suspension_window::WorkbenchApp;

use crate::harness::{
    coarse_harness, coarse_iso_project, harness_with, open_tab, run_all_and_wait,
};

/// Whether `small` is `big` with points left out (every point of `small` in `big`, in order).
fn is_selection_of(small: &[[f64; 2]], big: &[[f64; 2]]) -> bool {
    let mut it = big.iter();
    small.iter().all(|p| it.any(|q| q == p))
}

fn check_view(h: &mut Harness<'_, WorkbenchApp>, view: View) {
    open_tab(h, view);
    h.step();
    let p = h.state().project().clone();
    let opts = h.state_mut().view_options_mut().clone();
    let results = h.state().results().clone();
    let kind = view.figure(&p, &results, &opts).expect("a figure");
    let fig = build(kind, &p, &results, &opts);
    let painted = h.state().tab_output().painted.clone();
    let expected: Vec<(usize, &suspension_print::figure::Series)> = fig
        .panels
        .iter()
        .enumerate()
        .flat_map(|(i, panel)| panel.series.iter().map(move |s| (i, s)))
        .collect();
    assert_eq!(painted.len(), expected.len(), "{view:?}: series painted");
    assert!(!painted.is_empty(), "{view:?}: nothing painted");
    for (got, (panel, want)) in painted.iter().zip(&expected) {
        let what = format!("{view:?} panel {panel} '{}'", want.name);
        assert_eq!(got.panel, *panel, "{what}");
        assert_eq!(got.name, want.name, "{what}");
        assert_eq!(got.colour, want.colour, "{what}");
        assert_eq!(got.dash, want.dash, "{what}");
        assert_eq!(got.stale, want.stale, "{what}");
        // Thinned to the plot's width by the figure's own thinning, nothing else.
        assert_eq!(
            got.points,
            thin_columns(&want.points, got.x_range, got.columns),
            "{what}: points"
        );
        if want.points.len() <= 400 {
            // Too short to thin at any plot width: every point, as the figure has it.
            assert_eq!(got.points, want.points, "{what}");
        } else {
            assert!(
                is_selection_of(&got.points, &want.points),
                "{what}: points not the figure's"
            );
            // At most four points per pixel column over twice the view: a few thousand.
            assert!(
                !got.points.is_empty() && got.points.len() <= 8 * 1400,
                "{what}: {} points",
                got.points.len()
            );
        }
    }
    // The legend's style keys are the figure's.
    for e in fig
        .legend
        .iter()
        .filter(|e| e.variant.is_none() && !e.name.is_empty())
    {
        assert!(
            egui_kittest::kittest::Queryable::query_by_label(&*h, &e.name).is_some(),
            "{view:?}: legend lacks '{}'",
            e.name
        );
    }
    let _ = Dash::Solid;
}

#[test]
fn every_painted_view_draws_exactly_its_figure_s_series() {
    let mut h = coarse_harness(false);
    h.state_mut().record_painted(true);
    run_all_and_wait(&mut h);
    {
        let o = h.state_mut().view_options_mut();
        o.alg2 = true;
        o.analytic = true;
        o.phase = true;
    }
    for view in [
        View::ComfortFr,
        View::RoadHoldingFr,
        View::TimeBump,
        View::TimeRoad,
        View::Spectra,
        View::Indexes,
        View::Tradeoff,
        View::Loops,
    ] {
        check_view(&mut h, view);
    }
    // A hidden variant is in neither.
    let hidden = h.state().project().variants[1].name.clone();
    h.state_mut()
        .view_options_mut()
        .hidden
        .insert(hidden.clone());
    check_view(&mut h, View::ComfortFr);
    assert!(
        h.state()
            .tab_output()
            .painted
            .iter()
            .all(|s| !s.name.starts_with(&hidden)),
        "hidden variant painted"
    );
}

#[test]
fn a_study_s_curves_are_their_figure_s_too() {
    let mut h = harness_with(suspension_window::Startup {
        project: Some(crate::harness::study_project()),
        fresh_prefs: true,
        ..Default::default()
    });
    h.state_mut().record_painted(true);
    run_all_and_wait(&mut h);
    check_view(&mut h, View::Studies);
    check_view(&mut h, View::Tradeoff);
}

#[test]
fn an_iso_road_s_time_view_and_spectra_are_their_figures_too() {
    let mut h = harness_with(suspension_window::Startup {
        project: Some(coarse_iso_project()),
        fresh_prefs: true,
        ..Default::default()
    });
    h.state_mut().record_painted(true);
    run_all_and_wait(&mut h);
    h.state_mut().view_options_mut().time_road = 1;
    h.state_mut().view_options_mut().spectra_test = 1;
    h.state_mut().view_options_mut().spectra_road = true;
    check_view(&mut h, View::TimeRoad);
    check_view(&mut h, View::Spectra);
}
