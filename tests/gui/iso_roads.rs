//! ISO 8608 road tests and ISO 2631-1 comfort: a test added and edited in the settings
//! editor runs for every variant, the time tabs show the comfort figures and reactions,
//! and a refused value stays with its own test.

use egui_kittest::kittest::Queryable;
use suspension_engine::pipeline::Analysis;
use suspension_engine::project;
use suspension_print::figure::views::View;
use suspension_window::commands::{Command, Edit};

use crate::harness::{
    click_in_view, coarse_harness, iso_harness, open_tab, run_all_and_wait, select, type_into,
};

#[test]
fn an_iso_test_added_in_the_editor_is_validated_and_runs_for_every_variant() {
    use suspension_engine::project::RoadClass;
    use suspension_window::commands::Selection;
    let mut h = coarse_harness(false);
    select(&mut h, Selection::Settings);
    assert!(h.state().project().settings.iso_tests.is_empty());
    click_in_view(&mut h, "Add ISO 8608 test");
    let tests = &h.state().project().settings.iso_tests;
    assert_eq!(tests.len(), 1, "no test added");
    assert_eq!(tests[0], project::IsoTest::default());
    // A second one gets a name of its own; removing it leaves the first.
    click_in_view(&mut h, "Add ISO 8608 test");
    let names: Vec<String> = h
        .state()
        .project()
        .settings
        .iso_tests
        .iter()
        .map(|t| t.name.clone())
        .collect();
    assert_eq!(names.len(), 2);
    assert_ne!(names[0], names[1], "two tests with one name");
    let remove = h
        .query_all_by_label("Remove")
        .last()
        .expect("a Remove button per test");
    remove.scroll_to_me();
    for _ in 0..30 {
        h.step();
    }
    h.query_all_by_label("Remove")
        .last()
        .expect("a Remove button per test")
        .click();
    h.step();
    h.step();
    let left: Vec<String> = h
        .state()
        .project()
        .settings
        .iso_tests
        .iter()
        .map(|t| t.name.clone())
        .collect();
    assert_eq!(left, [names[0].clone()], "the last test is the one removed");

    // The class combo: the convention is in the entries, D is chosen.
    click_in_view(&mut h, "Road class");
    h.get_by_label("D: Gd(n0) = 1024·10⁻⁶ m³").click();
    h.step();
    h.step();
    assert_eq!(
        h.state().project().settings.iso_tests[0].road.class,
        RoadClass::D
    );
    assert!(h.state().is_dirty());

    // An invalid speed is refused at its field with the validator's message.
    type_into(&mut h, "Speed v", "0");
    h.key_press(egui::Key::Enter);
    h.step();
    h.step();
    assert_eq!(
        h.state().project().settings.iso_tests[0].road.speed_m_s,
        20.0
    );
    let mut bad = h.state().project().clone();
    bad.settings.iso_tests[0].road.speed_m_s = 0.0;
    let issue = suspension_engine::validation::validate(&bad)
        .into_iter()
        .find(|x| x.path == "settings.iso_tests[0].road.speed_m_s")
        .expect("the validator refuses a speed of 0");
    assert!(
        h.query_all_by_label_contains(&issue.message).count() > 0,
        "message not shown: {}",
        issue.message
    );
    // A valid one is applied.
    type_into(&mut h, "Speed v", "15");
    h.key_press(egui::Key::Enter);
    h.step();
    h.step();
    assert_eq!(
        h.state().project().settings.iso_tests[0].road.speed_m_s,
        15.0
    );

    // Short enough to run in a test, then run: every variant runs the ISO test.
    let mut s = h.state().project().settings.clone();
    s.iso_tests[0].duration_s = 5.0;
    s.iso_tests[0].skip_s = 1.0;
    h.state_mut()
        .push(Command::Edit(Edit::SetSettings(Box::new(s))));
    h.step();
    assert!(h.state().issues().is_empty(), "{:?}", h.state().issues());
    run_all_and_wait(&mut h);
    let n = h.state().project().variants.len();
    let iso_jobs = h
        .state()
        .jobs_started()
        .iter()
        .filter(|(_, a)| *a == Analysis::Iso)
        .count();
    assert_eq!(iso_jobs, n, "one ISO job per variant");
    for (i, r) in h.state().results().variants.iter().enumerate() {
        assert!(
            matches!(r.iso.first(), Some(Some((_, false)))),
            "variant {i} has no fresh ISO result"
        );
    }
    // The random-road tab shows the test's figures when it is chosen.
    open_tab(&mut h, View::TimeRoad);
    let name = h.state().project().settings.iso_tests[0].name.clone();
    h.get_by_label(&name).click();
    h.step();
    h.step();
    assert_eq!(h.state_mut().prefs_mut().view.time_road, 1);
    assert!(
        h.query_by_label_contains("ISO 8608 class D at 15 m/s")
            .is_some(),
        "the road of the test is not named"
    );
    assert!(
        h.query_by_label_contains("Jc [-]").is_some(),
        "no Jc column"
    );
    let r = h.state().results().reference.expect("reference");
    let (jc, jrh) = h.state().results().variants[r].iso_indexes[0];
    assert!((jc.expect("Jc of the reference") - 1.0).abs() < 1e-12);
    assert!((jrh.expect("Jrh of the reference") - 1.0).abs() < 1e-12);
}

#[test]
fn the_time_tabs_show_iso_2631_comfort_figures_and_reactions() {
    let mut h = iso_harness();
    run_all_and_wait(&mut h);
    let p = h.state().project().clone();
    for tab in [View::TimeBump, View::TimeRoad] {
        open_tab(&mut h, tab);
        for text in [
            "stands in for the seat",
            "Wk-weighted",
            "a_w [m/s²]",
            "MTVV [m/s²]",
            "VDV [m/s¹·⁷⁵]",
            "crest",
            "tire load RMS / static [%]",
        ] {
            assert!(
                h.query_all_by_label_contains(text).count() > 0,
                "{tab:?} lacks {text:?}"
            );
        }
        // Every variant's a_w and its reactions (all that apply) are on screen.
        for (i, v) in p.variants.iter().enumerate() {
            let r = &h.state().results().variants[i];
            let t = match tab {
                View::TimeBump => r.bump.clone().expect("bump result"),
                _ => std::sync::Arc::new(r.noise.as_ref().expect("noise result").test.clone()),
            };
            let c = t.summary.comfort;
            let reactions = suspension_engine::analysis::weighting::reactions(c.a_w).join("; ");
            assert!(!reactions.is_empty());
            assert!(
                h.query_all_by_label(&reactions).count() > 0,
                "{tab:?}: {}'s reactions {reactions:?} not shown",
                v.name
            );
            assert!(
                h.query_all_by_label(&suspension_print::figure::ticks::four_digits(c.a_w))
                    .count()
                    > 0,
                "{tab:?}: {}'s a_w not shown",
                v.name
            );
        }
    }
}

#[test]
fn a_refused_value_does_not_move_to_the_next_iso_test_when_one_is_removed() {
    use suspension_window::commands::Selection;
    let mut h = iso_harness();
    select(&mut h, Selection::Settings);
    // Two new tests with the same values: a refused value must stay with its own.
    click_in_view(&mut h, "Add ISO 8608 test");
    click_in_view(&mut h, "Add ISO 8608 test");
    assert_eq!(h.state().project().settings.iso_tests.len(), 3);
    // The random road's "Duration T" comes first, then one per ISO test.
    let first_test = h
        .query_all_by_label("Duration T")
        .nth(2)
        .expect("the first ISO test's duration");
    first_test.scroll_to_me();
    for _ in 0..30 {
        h.step();
    }
    h.query_all_by_label("Duration T")
        .nth(2)
        .expect("duration")
        .focus();
    h.step();
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::A);
    h.step();
    h.query_all_by_label("Duration T")
        .nth(2)
        .expect("duration")
        .type_text("0");
    h.step();
    h.key_press(egui::Key::Enter);
    h.step();
    h.step();
    let before = h.state().project().settings.iso_tests.clone();
    assert_eq!(before[1].duration_s, 60.0, "a zero duration was applied");
    assert_eq!(before[1].duration_s, before[2].duration_s);
    assert!(
        h.query_by_label_contains("not applied").is_some(),
        "the refused value is not shown"
    );
    // Remove the second test: the third takes its place, with its own value, no message.
    h.query_all_by_label("Remove")
        .nth(1)
        .expect("a Remove button")
        .click();
    h.step();
    h.step();
    let after = &h.state().project().settings.iso_tests;
    assert_eq!(after.len(), 2);
    assert_eq!(after[1], before[2]);
    assert!(
        h.query_by_label_contains("not applied").is_none(),
        "the removed test's refused value moved to the next"
    );
}

/// A measured profile from the editor: the road switched to *Measured profile*, the file
/// typed key by key (an absolute path), what was read shown, the run on it, and the random
/// road tab naming the file and the ISO 8608 class fitted to it.
#[test]
fn a_measured_profile_typed_in_the_editor_runs_and_its_class_is_shown() {
    use suspension_window::commands::Selection;
    // A class-C road of the shipped kind, as a CSV table 2 cm apart (12 s at 20 m/s).
    let mut gen_p = crate::harness::coarse_iso_project();
    let t = &gen_p.settings.iso_tests[0];
    let road: Vec<f64> = suspension_engine::analysis::iso_road(&t.road, 12.0, 1e-3)
        .expect("road")
        .samples()
        .collect();
    let dir = tempfile::tempdir().expect("tempdir");
    let file = dir.path().join("measured.csv");
    let mut text = String::from("x_m,z_m\n");
    for (k, z) in road.iter().enumerate() {
        text += &format!("{},{}\n", 0.02 * k as f64, z + 120.0);
    }
    std::fs::write(&file, text).expect("write");
    gen_p.settings.iso_tests[0].duration_s = 5.0;
    let mut h = crate::harness::harness_with(suspension_window::Startup {
        project: Some(gen_p),
        fresh_prefs: true,
        auto_run: Some(false),
        ..Default::default()
    });
    select(&mut h, Selection::Settings);
    click_in_view(&mut h, "Road");
    h.get_by_label("Measured profile").click();
    h.step();
    h.step();
    assert!(h.state().project().settings.iso_tests[0].profile.is_some());
    assert!(
        h.query_all_by_label_contains("give the profile's file")
            .count()
            > 0,
        "the empty file is not refused at its field"
    );
    type_into(&mut h, "Profile file", &file.display().to_string());
    h.key_press(egui::Key::Enter);
    h.step();
    h.step();
    let spec = h.state().project().settings.iso_tests[0]
        .profile
        .clone()
        .expect("a profile");
    assert_eq!(spec.file, file.display().to_string());
    assert!(h.state().issues().is_empty(), "{:?}", h.state().issues());
    assert!(
        h.query_all_by_label_contains("CSV, track z_m").count() > 0,
        "what was read is not shown"
    );
    run_all_and_wait(&mut h);
    open_tab(&mut h, View::TimeRoad);
    let name = h.state().project().settings.iso_tests[0].name.clone();
    h.get_by_label(&name).click();
    h.step();
    h.step();
    assert!(
        h.query_by_label_contains("measured profile").is_some()
            && h.query_by_label_contains("fitted ISO 8608 class C")
                .is_some(),
        "the measured road and its class are not named"
    );
}
