//! Runs from the window: an edit re-runs only what it changed (also with auto-run), Run
//! selected runs the variant and the reference, cancel stops the workers at once, a new run
//! keeps the work it still wants and undo stops the run its edit started.

use std::time::{Duration, Instant};

use egui_kittest::kittest::Queryable;
use suspension_engine::project::{self, Damper, Project};
use suspension_print::figure::views::View;
use suspension_window::Startup;
use suspension_window::commands::{Command, Edit};

use crate::harness::{
    coarse_project, harness_on, harness_with, open_tab, run_all_and_wait, started_since,
    step_until, write_project,
};

#[test]
fn editing_one_variant_reruns_only_that_variant() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = write_project(dir.path(), "p.ron", &coarse_project());
    let mut h = harness_on(&path);
    run_all_and_wait(&mut h);
    let before = h.state().jobs_started().len();
    let i = h
        .state()
        .project()
        .variants
        .iter()
        .position(|v| v.name == "skyhook")
        .expect("skyhook variant");
    let Damper::SemiActive {
        c_min,
        c_max,
        actuator_hz,
        controller_rate_hz,
        law,
        ..
    } = h.state().project().variants[i].damper.clone()
    else {
        panic!("skyhook is semi-active")
    };
    h.state_mut().push(Command::Edit(Edit::SetDamper(
        i,
        Damper::SemiActive {
            mr: None,
            c_min: c_min * 1.2,
            c_max,
            actuator_hz,
            controller_rate_hz,
            law,
        },
    )));
    h.step();
    assert!(h.state().is_dirty());
    assert!(h.state().title().contains('*'));
    // Until it re-runs, its plots show the old result marked stale.
    open_tab(&mut h, View::ComfortFr);
    assert_eq!(h.state().tab_output().stale, vec!["skyhook".to_string()]);
    open_tab(&mut h, View::Indexes);
    assert_eq!(h.state().tab_output().stale, vec!["skyhook".to_string()]);
    open_tab(&mut h, View::ComfortFr);
    let shown = &h.state().results().variants[i];
    assert!(
        shown.alg1.is_some() && shown.alg1_stale,
        "old result shown, stale"
    );

    run_all_and_wait(&mut h);
    let log = started_since(&h, before);
    assert!(!log.is_empty());
    // Only the edited variant's jobs: not the others', not the passive sweep.
    assert!(
        log.iter().all(|(name, _)| name == "skyhook"),
        "re-ran {log:?}"
    );
    open_tab(&mut h, View::ComfortFr);
    assert!(h.state().tab_output().stale.is_empty());

    // Undo brings the old inputs back, whose results are still cached: nothing to run.
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.step();
    h.step();
    assert!(!h.state().is_dirty(), "undo restores the saved project");
    let n = h.state().jobs_started().len();
    run_all_and_wait(&mut h);
    assert_eq!(h.state().jobs_started().len(), n);
    assert_eq!(h.state().status(), "Every result is up to date.");
}

#[test]
fn run_selected_runs_that_variant_and_the_reference() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = write_project(dir.path(), "p.ron", &coarse_project());
    let mut h = harness_on(&path);
    let p = h.state().project().clone();
    let i = p
        .variants
        .iter()
        .position(|v| v.name == "skyhook")
        .expect("skyhook");
    h.get_by_label("skyhook").click();
    h.step();
    h.key_press_modifiers(egui::Modifiers::SHIFT, egui::Key::F5);
    h.step();
    h.step();
    step_until(&mut h, Duration::from_secs(120), |a| !a.is_running());
    let names: std::collections::BTreeSet<String> =
        started_since(&h, 0).into_iter().map(|(n, _)| n).collect();
    let expected: std::collections::BTreeSet<String> =
        ["skyhook".to_string(), p.settings.reference.clone()].into();
    assert_eq!(names, expected);
    let r = &h.state().results().variants[i];
    let ix = r.indexes;
    assert!(
        [
            ix.jt_comfort,
            ix.jt_roadholding,
            ix.j_comfort,
            ix.j_roadholding
        ]
        .iter()
        .all(|v| v.is_some()),
        "{ix:?}"
    );
    assert!(!r.indexes_stale);
}

#[test]
fn auto_run_re_runs_what_an_edit_changed() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = write_project(dir.path(), "p.ron", &coarse_project());
    let mut h = harness_on(&path);
    run_all_and_wait(&mut h);
    h.state_mut().set_auto_run(true);
    let before = h.state().jobs_started().len();
    let Damper::Passive { c } = h.state().project().variants[0].damper else {
        panic!("first variant is passive")
    };
    h.state_mut().push(Command::Edit(Edit::SetDamper(
        0,
        Damper::Passive { c: c * 1.1 },
    )));
    // A committed edit starts the run in the same frame.
    h.step();
    assert!(h.state().is_running(), "{}", h.state().status());
    step_until(&mut h, Duration::from_secs(120), |a| !a.is_running());
    let name = h.state().project().variants[0].name.clone();
    let log = started_since(&h, before);
    // Variant 0 is the reference and passive: its own jobs, and the sweep's only if a
    // passive input of the swept vehicle changed (it did not: the sweep is by damping).
    assert!(
        !log.is_empty() && log.iter().all(|(n, _)| n == &name),
        "{log:?}"
    );
}

#[test]
fn cancel_stops_the_workers_quickly() {
    // The full-size study: far more work than the test waits for.
    let mut h = harness_with(Startup {
        fresh_prefs: true,
        ..Default::default()
    });
    h.key_press(egui::Key::F5);
    h.step();
    step_until(&mut h, Duration::from_secs(30), |a| a.active_workers() > 0);
    assert!(h.state().is_running());
    h.key_press(egui::Key::Escape);
    h.step();
    let t0 = Instant::now();
    assert!(!h.state().is_running());
    assert!(
        h.state().status().contains("cancelled"),
        "{}",
        h.state().status()
    );
    while h.state().active_workers() > 0 {
        assert!(
            t0.elapsed() < Duration::from_millis(500),
            "workers still busy after cancel"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
    println!("workers stopped {:?} after cancel", t0.elapsed());
}

#[test]
fn a_new_run_keeps_the_work_it_still_wants() {
    // Long random-road tests, so that they are still running when the second run starts.
    let mut p = coarse_project();
    p.settings.noise.duration_s = 400.0;
    let mut h = harness_with(Startup {
        project: Some(p),
        fresh_prefs: true,
        ..Default::default()
    });
    h.state_mut().push(Command::RunAll);
    h.step();
    h.step();
    let project = h.state().project().clone();
    let noise_key = |p: &Project, i: usize| {
        suspension_engine::pipeline::variant_key(
            p,
            i,
            suspension_engine::pipeline::ResultKind::Noise,
        )
        .expect("key")
    };
    let kept = noise_key(&project, 0);
    assert!(
        h.state().in_flight(kept),
        "variant 0's random-road test is not running"
    );
    // Edit variant 1 only and run again: variant 0's test goes on, variant 1's old one stops.
    let edited = noise_key(&project, 1);
    let mut damper = project.variants[1].damper.clone();
    if let project::Damper::Passive { c } = &mut damper {
        *c += 100.0;
    }
    h.state_mut()
        .push(Command::Edit(Edit::SetDamper(1, damper)));
    h.step();
    h.state_mut().push(Command::RunAll);
    h.step();
    assert!(
        h.state().in_flight(kept),
        "the unchanged variant's work was cancelled"
    );
    assert!(
        !h.state().in_flight(edited),
        "the edited variant's old work still runs"
    );
    let now = noise_key(h.state().project(), 1);
    assert!(
        h.state().in_flight(now),
        "the edited variant's new work did not start"
    );
    h.state_mut().push(Command::Cancel);
    h.step();
    assert!(!h.state().in_flight(kept));
    step_until(&mut h, Duration::from_secs(30), |a| a.active_workers() == 0);
}

#[test]
fn undoing_an_edit_stops_the_run_it_started() {
    let mut p = coarse_project();
    p.settings.noise.duration_s = 2000.0;
    let mut h = harness_with(Startup {
        project: Some(p),
        fresh_prefs: true,
        ..Default::default()
    });
    run_all_and_wait(&mut h);
    h.state_mut().set_auto_run(true);
    let Damper::Passive { c } = h.state().project().variants[0].damper else {
        panic!("first variant is passive")
    };
    h.state_mut().push(Command::Edit(Edit::SetDamper(
        0,
        Damper::Passive { c: c * 1.1 },
    )));
    h.step();
    let key = |p: &Project| {
        suspension_engine::pipeline::variant_key(
            p,
            0,
            suspension_engine::pipeline::ResultKind::Noise,
        )
        .expect("key")
    };
    let edited = key(h.state().project());
    assert!(
        h.state().in_flight(edited),
        "the edit did not start its run"
    );
    // Undo: every result of the old inputs is cached, so nothing is left to run.
    h.state_mut().push(Command::Undo);
    h.step();
    assert!(!h.state().in_flight(edited), "the undone value still runs");
    assert!(!h.state().is_running());
    step_until(&mut h, Duration::from_secs(30), |a| a.active_workers() == 0);
}
